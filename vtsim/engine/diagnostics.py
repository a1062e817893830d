"""What one force evaluation costs inside Exudyn, by part.

An implicit step evaluates Exudyn's ODE2 right-hand side two to four times; each evaluation visits every rigid
body and its gravity load, every suspension connector and the vehicle object, whose force function is vtsim's
(the wheel–rail element, the nonlinear parts and the drive in one compiled call, reached through a Python callback).
:func:`right_hand_side_cost` times that evaluation on the assembled system at its current state, then again with
parts switched off in turn, and returns the cost of each part as the difference:

* ``force_function``: vtsim's force function, less a trivial one (a callback that returns zeros);
* ``connectors``: Exudyn's connectors by type (``ConnectorRigidBodySpringDamper``: the suspension's rotational
  components that Exudyn carries);
* ``callback``: the trivial callback against none (Exudyn's conversion of the coordinates to Python and of the
  forces back, and the call);
* ``bodies_and_loads``: what is left with all of these off (the bodies' inertia terms, the gravity loads, the
  assembly of the vector).

Timed outside a run (hot caches): inside a run every part costs more, the compiled element about twice as much
(docs/engine.md, "Solvers and speed"), so the parts' shares are what this measures, not the run's time per
evaluation.
"""
from __future__ import annotations

import time

import exudyn as exu
import numpy as np

#: Connector types switched off, one after the other, by :func:`right_hand_side_cost`.
CONNECTOR_TYPES = ("ConnectorRigidBodySpringDamper",)


def _best_time(solver, mbs, repeat: int, rounds: int) -> float:
    """Best over ``rounds`` of the mean time (s) of ``repeat`` right-hand side evaluations."""
    best = np.inf
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(repeat):
            solver.ComputeODE2RHS(mbs)
        best = min(best, (time.perf_counter() - t0) / repeat)
    return float(best)


def right_hand_side_cost(model, repeat: int = 500, rounds: int = 5) -> dict:
    """Cost (s) of one evaluation of Exudyn's ODE2 right-hand side of ``model``'s system, and of its parts.

    Parameters
    ----------
    model : vtsim.engine.model.VehicleModel
        Assembled, on rigid track, not running (after :meth:`~vtsim.engine.model.VehicleModel.run` returned, or
        before it); its system is evaluated at its current state and time and left as it was (state, time, every
        switched-off part switched on again, the force function, the element's last results and the counts).
    repeat, rounds : int
        Evaluations per timing and timings per variant (the best is kept).

    Returns
    -------
    dict
        ``total``, ``force_function``, ``callback``, ``bodies_and_loads`` (s) and ``connectors`` (type: s), each
        part the difference of two timings (module docstring; clamped at zero where the machine's noise made it
        negative), ``counts`` (how many objects of each connector type, and ``coordinates``), ``repeat``,
        ``rounds`` and ``wall_time`` (s, what the measurement took).
    """
    start = time.perf_counter()
    if model.track is not None:
        # the track's integrator steps with the time of each evaluation: evaluating at the end of the last step
        # would start a step of zero length
        raise ValueError("right_hand_side_cost: measured on rigid track only (this model runs on flexible track)")
    mbs = model.mbs
    generic = model._ode2
    user_function = mbs.GetObject(generic)["forceUserFunction"]
    n = model._n_object
    zeros = np.zeros(n)
    kinds: dict[str, list[int]] = {kind: [] for kind in CONNECTOR_TYPES}
    for i in range(mbs.systemData.NumberOfObjects()):
        obj = mbs.GetObject(i)
        if obj["objectType"] in kinds and obj.get("activeConnector", True):
            kinds[obj["objectType"]].append(i)
    el = model.element
    kept = (model.evaluations, model._evaluated, model.element_time, el.last, el._s_guess)
    current = exu.ConfigurationType.Current
    state, now = mbs.systemData.GetSystemState(configuration=current), mbs.systemData.GetTime(current)
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.timeIntegration.verboseMode = 0
    solver = exu.MainSolverImplicitSecondOrder()
    solver.InitializeSolver(mbs, settings)     # sets the initial conditions: the state is put back below
    mbs.systemData.SetSystemState(state, configuration=current)
    mbs.systemData.SetTime(now, current)
    timings = {}
    try:
        timings["total"] = _best_time(solver, mbs, repeat, rounds)
        mbs.SetObjectParameter(generic, "forceUserFunction", lambda mbs_, t, item, q, q_t: zeros)
        timings["trivial"] = _best_time(solver, mbs, repeat, rounds)
        left = timings["trivial"]
        connectors = {}
        for kind, items in kinds.items():
            if not items:
                continue
            for i in items:
                mbs.SetObjectParameter(i, "activeConnector", False)
            without = _best_time(solver, mbs, repeat, rounds)
            connectors[kind] = max(left - without, 0.0)
            left = without
        mbs.SetObjectParameter(generic, "forceUserFunction", 0)
        bare = _best_time(solver, mbs, repeat, rounds)
    finally:
        mbs.SetObjectParameter(generic, "forceUserFunction", user_function)
        for items in kinds.values():
            for i in items:
                mbs.SetObjectParameter(i, "activeConnector", True)
        solver.FinalizeSolver(mbs, settings)
        mbs.systemData.SetSystemState(state, configuration=current)
        mbs.systemData.SetTime(now, current)
        model.evaluations, model._evaluated, model.element_time, el.last, el._s_guess = kept
    return {"total": timings["total"], "force_function": max(timings["total"] - timings["trivial"], 0.0),
            "connectors": connectors, "callback": max(left - bare, 0.0), "bodies_and_loads": bare,
            "counts": {**{kind: len(items) for kind, items in kinds.items()}, "coordinates": n},
            "repeat": int(repeat), "rounds": int(rounds), "wall_time": time.perf_counter() - start}
