"""The cost of an evaluation by part: measured without changing the model it measures.

The rigid bogie of tests/test_engine_bogie.py (two coned wheelsets on four primary springs, Kalker's linear creep),
with a roll stiffness added to each spring so that Exudyn carries four connectors (the translations are in the
force function, vtsim.engine.suspension), runs for 0.05 s; its last state is then measured, and everything the next evaluation depends on must be as it was:
Exudyn's state and time (which Exudyn's solver initialisation resets to the initial conditions), the connectors
and the force function switched back on, the element's last results and the counts. The main job's metadata
carries the measurement.
"""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from engine_support import conical_wheel_table
from test_engine_bogie import B0, MATERIAL, R0, rigid_bogie
from vtsim.contact import ContactModel
from vtsim.engine import SolverSettings, build_and_run
from vtsim.engine.diagnostics import right_hand_side_cost
from vtsim.track import Layout

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _bogie_run():
    topology, _ = rigid_bogie()
    # a roll stiffness and damping on each primary spring: rotational components, which stay Exudyn connectors
    topology.connections[:] = [replace(c, stiffness=c.stiffness[:3] + (1e5, 0.0, 0.0),
                                       damping=c.damping[:3] + (1e2, 0.0, 0.0)) for c in topology.connections]
    layout = Layout([{"kind": "tangent", "length": 100.0}], extrapolate=True)
    return build_and_run(topology, layout, conical_wheel_table(R0, 0.1, B0),
                         ContactModel("hertz", "kalker_linear", MATERIAL, friction=0.3), 10.0, duration=0.05,
                         solver=SolverSettings(method="generalized_alpha", step=1e-3, output_step=1e-3),
                         nominal_half_spacing=B0)


def test_measuring_an_evaluation_leaves_the_model_as_it_was():
    outcome = _bogie_run()
    assert outcome.status == "completed", outcome.message
    model = outcome.assembly.model
    mbs = model.mbs
    q, q_t = (v.copy() for v in model._coordinates())
    t = mbs.systemData.GetTime()
    assert t > 0.04 and np.abs(q).max() > 0.1          # moved away from the initial conditions
    last = {k: np.array(v, copy=True) for k, v in model.element.last.items()
            if isinstance(v, np.ndarray)}
    guess = model.element._s_guess.copy()
    counts = (model.evaluations, model.jacobians, model.element_time)
    cost = right_hand_side_cost(model, repeat=20, rounds=2)
    q1, q_t1 = model._coordinates()
    assert np.array_equal(q1, q) and np.array_equal(q_t1, q_t)
    assert mbs.systemData.GetTime() == t
    assert np.array_equal(model.element._s_guess, guess)
    for k, v in last.items():
        assert np.array_equal(np.asarray(model.element.last[k]), v), k
    assert (model.evaluations, model.jacobians, model.element_time) == counts
    assert mbs.GetObject(model._ode2)["forceUserFunction"] != 0
    for i in range(mbs.systemData.NumberOfObjects()):
        obj = mbs.GetObject(i)
        if obj["objectType"].startswith("Connector"):
            assert obj["activeConnector"]
    assert cost["counts"]["ConnectorRigidBodySpringDamper"] == 4 and cost["counts"]["coordinates"] == 18
    # the element's evaluation of four Hertz contacts against a callback that returns zeros: tens of microseconds
    # against about one, well outside the machine's noise
    assert cost["force_function"] > cost["callback"]


def test_the_main_job_reports_its_evaluation_cost():
    from vtsim.simulation import simulate

    res = simulate(EXAMPLES / "metro_curve_R400.toml", duration="0.05 s", evaluation_cost=True)
    cost = res.metadata["evaluation_cost"]
    # the metro car of vehicles/metro_b.toml: 4 wheelsets on 8 primary springs (per axlebox), 2 bogies on 4
    # secondary springs (per bogie side), all of them translational, so in the force function and none an Exudyn
    # connector; 7 bodies
    assert cost["counts"]["ConnectorRigidBodySpringDamper"] == 0 and cost["connectors"] == {}
    assert cost["counts"]["coordinates"] == 6 * 7
    # the eight wheels' contacts with FASTSIM (about 100 us) against the callback of 42 coordinates (about 10 us)
    assert cost["force_function"] > cost["callback"]


def test_evaluation_cost_on_flexible_track_is_refused_before_the_run():
    from vtsim.simulation import simulate

    with pytest.raises(ValueError, match="rigid track only"):
        simulate(EXAMPLES / "metro_curve_R400_slab.toml", duration="0.01 s", evaluation_cost=True)
