"""How a run ends: the solver that actually ran, and failures named for what they are.

The single wheelset of tests/test_engine_wheelset.py (conical wheels on knife edges, Kalker's linear creep) keeps
these runs to a fraction of a second. The too-large step is a hand estimate: the Hertz contact of a 1813 kg wheelset
(about 1e9 N/m per wheel) has omega = sqrt(2e9 / 1813) ~ 1050 rad/s, and the creep damping
(f11 / V ~ 2e6 N s/m per wheel at 5 m/s) a rate of about 2200 1/s; RK4 is stable for h * rate < 2.8, so a 10 ms step
cannot run.
"""
import numpy as np
import pytest

from engine_support import conical_wheel_table
from test_engine_wheelset import B0, R0, linear_creep, single_wheelset
from vtsim.engine import SolverSettings, assemble, build_and_run
from vtsim.engine.model import exudyn_solver_type
from vtsim.track import Layout

LAYOUT = [{"kind": "tangent", "length": 100.0}]


def _run(method="rk44", step=5e-4, duration=0.05, progress=None):
    layout = Layout(LAYOUT, extrapolate=True)
    solver = SolverSettings(method=method, step=step, output_step=max(step, 1e-3))
    return build_and_run(single_wheelset(), layout, conical_wheel_table(R0, 0.05, B0), linear_creep(), 5.0,
                         duration=duration, solver=solver, nominal_half_spacing=B0, progress=progress)


@pytest.mark.parametrize("method, solver_type, newmark", [
    ("trapezoidal_index2", "TrapezoidalIndex2", True),
    ("generalized_alpha", "GeneralizedAlpha", False),
])
def test_the_implicit_solver_asked_for_is_the_one_exudyn_runs(method, solver_type, newmark):
    import exudyn as exu

    assert exudyn_solver_type(method) == getattr(exu.DynamicSolverType, solver_type)
    out = _run(method, step=1e-3, duration=0.004)
    assert out.status == "completed", out.message
    used = out.assembly.model.solver_used
    # read from Exudyn's settings during the run: the trapezoidal rule is Newmark (beta 1/4, gamma 1/2) with
    # index-2 constraints, generalised-alpha is not
    assert used["solver_type"] == f"DynamicSolverType.{solver_type}"
    assert used["use_newmark"] is newmark and used["use_index2_constraints"] is newmark


def test_a_too_large_step_is_a_numerical_divergence_not_a_derailment():
    out = _run(step=1e-2, duration=0.3)
    assert out.status == "diverged", out.message
    assert out.message.startswith("numerical divergence")
    assert "t = " in out.message and "s = " in out.message and "ws1" in out.message
    assert "derail" not in out.message
    # the samples until then are kept, and they are finite
    assert 2 <= len(out.time) < 30
    assert np.all(np.isfinite(out.channels["wheel.Q"]))


class _CtrlC:
    """A progress bar whose update raises KeyboardInterrupt once t passes 10 ms, as Ctrl-C does in a callback."""

    def update(self, t):
        if t > 0.01:
            raise KeyboardInterrupt

    def close(self):
        pass


def test_ctrl_c_in_the_post_step_is_an_interruption():
    out = _run(duration=0.1, progress=_CtrlC())
    assert out.status == "interrupted"
    assert out.message.startswith("interrupted (Ctrl-C) after t = 0.01")
    assert 5 < len(out.time) < 20


def test_ctrl_c_in_the_force_function_is_an_interruption(monkeypatch):
    from vtsim.engine import force_function

    layout = Layout(LAYOUT, extrapolate=True)
    solver = SolverSettings(step=5e-4, output_step=1e-3)
    asm = assemble(single_wheelset(), layout, conical_wheel_table(R0, 0.05, B0), linear_creep(), 5.0,
                   solver=solver, duration=0.1, nominal_half_spacing=B0)
    calls = []

    def interrupted_after_100_calls(evaluate):
        def call(*args, **kw):
            calls.append(1)
            if len(calls) > 100:
                raise KeyboardInterrupt
            return evaluate(*args, **kw)
        return call

    # the element's Python path and the one-call force function (rigid, smooth track) both count
    asm.element.evaluate = interrupted_after_100_calls(asm.element.evaluate)
    monkeypatch.setattr(force_function, "vehicle_forces", interrupted_after_100_calls(force_function.vehicle_forces))
    status, message = asm.model.run(0.1, solver)
    assert status == "interrupted" and "Ctrl-C" in message
    assert 0 < asm.recorder.n < 50
