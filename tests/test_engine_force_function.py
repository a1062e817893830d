"""The vehicle's force function in one compiled call (vtsim.engine.force_function) against its Python path.

Both paths call the same kernels (body states, rail offsets of the irregularity, element, nonlinear suspension parts,
speed-holding drive, generalised forces) in the same order, so at a constant reference speed they must agree to the
last bit; with a speed table the reference speed is interpolated by numba's ``np.interp`` instead of numpy's, the
same formula (round-off at most).
"""
from __future__ import annotations

import numpy as np
import pytest

from vtsim.engine import force_function
from vtsim.engine.model import SpeedTable

from engine_support import compare_force_function_paths, metro_car_assembly


@pytest.fixture(scope="module")
def metro_model():
    asm, _, _ = metro_car_assembly(start_s=10.0)
    return asm.model


def _states(model, n, seed=3):
    """Perturbed states about the static one: lateral shifts, yaw and roll, speeds (the loaded slots change)."""
    q0, qt0 = (np.array(v) for v in model._object_state())
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q, qt = q0.copy(), qt0.copy()
        for b in range(model.n_bodies):
            q[6 * b + 1] += rng.uniform(-4e-3, 4e-3)        # lateral
            q[6 * b + 2] += rng.uniform(-2e-4, 1e-4)        # vertical
            qt[6 * b + 0] += rng.uniform(-0.5, 0.5)         # forward speed
            qt[6 * b + 1] += rng.uniform(-0.05, 0.05)
            if model.rotation_kinds[b] != 0:                # Tait-Bryan bodies: small roll and yaw
                q[6 * b + 3] += rng.uniform(-2e-3, 2e-3)
                q[6 * b + 5] += rng.uniform(-3e-3, 3e-3)
        out.append((q, qt))
    return out


def _both(model, q, qt):
    """Generalised forces by the one-call path and by the Python path from the same arc-length guess."""
    model.generalized_forces(0.0, q, qt)               # sets the guess (the first call takes the Python path)
    guess = model.element._s_guess.copy()
    fused = model.generalized_forces(0.0, list(q), list(qt))
    saved, model._one_call = model._one_call, None
    model.element._s_guess = guess.copy()
    try:
        python = model.generalized_forces(0.0, list(q), list(qt))
    finally:
        model._one_call = saved
    return fused, python


def test_one_call_force_function_is_the_python_path_to_the_bit(metro_model, monkeypatch):
    model = metro_model
    assert model._one_call is not None      # the metro car on rigid, smooth track takes the one-call path
    taken = []
    one_call = force_function.vehicle_forces

    def counted(*args):
        done = one_call(*args)
        taken.append(done)
        return done

    monkeypatch.setattr(force_function, "vehicle_forces", counted)
    for q, qt in _states(model, 12):
        fused, python = _both(model, q, qt)
        assert np.array_equal(fused, python)
        assert np.abs(python).max() > 1e4      # loaded contacts (a state that tests something)
    assert len(taken) == 24 and all(taken[1::2])   # each state's second call is the one compared


def test_one_call_force_function_with_a_speed_table(metro_model):
    model = metro_model
    loads = model.loads
    saved = (loads.speed_reference, model._one_call)
    try:
        # a speed that changes along the track: the drive force differs from that of a constant speed
        loads.speed_reference = SpeedTable([0.0, 5.0, 20.0], [18.0, 15.0, 16.0])
        model._one_call = force_function.one_call_inputs(model)
        assert model._one_call is not None
        for q, qt in _states(model, 6, seed=5):
            fused, python = _both(model, q, qt)
            np.testing.assert_allclose(fused, python, rtol=1e-13, atol=1e-9)
        # any other callable runs in Python, with the same result for the same speeds
        table = loads.speed_reference
        q, qt = _states(model, 1, seed=7)[0]
        fused, _ = _both(model, q, qt)
        guess = model.element._s_guess
        loads.speed_reference = lambda t, s: float(np.interp(s, table.s, table.v))
        model._one_call = force_function.one_call_inputs(model)
        assert model._one_call is None
        model.generalized_forces(0.0, q, qt)
        model.element._s_guess = guess
        np.testing.assert_allclose(model.generalized_forces(0.0, q, qt), fused, rtol=1e-13, atol=1e-9)
    finally:
        loads.speed_reference, model._one_call = saved


def test_speed_table_refuses_a_bad_table():
    with pytest.raises(ValueError, match="positions increasing"):
        SpeedTable([0.0, 0.0], [10.0, 11.0])
    with pytest.raises(ValueError, match="as many"):
        SpeedTable([0.0, 1.0], [10.0])
    assert SpeedTable([3.0], [12.5])(0.0, 100.0) == 12.5


def test_one_call_force_function_with_irregularity_and_nonlinear_parts(monkeypatch):
    """The tram of tram_curve_R50 (track irregularity, bump stops and nonlinear dampers): every evaluation of a
    short run by both paths from the same arc-length guess, equal to the last bit."""
    from vtsim.params import load_scenario
    from vtsim.simulation import simulate

    seen = compare_force_function_paths(monkeypatch, force_function, "vehicle_forces")
    res = simulate(load_scenario("tram_curve_R50"), duration=0.01)
    assert res.status == "completed"
    assert seen["irregularity"] and seen["nonlinear"]
    assert seen["compared"] > 20 and seen["one_call"] == seen["compared"]
    assert seen["worst"] == 0.0


def test_a_load_changed_after_assembly_is_not_ignored(metro_model):
    """The one-call path takes its inputs afresh when a load changes: a drive gain set after assembly acts. The
    drive force ``-gain m (v - v_ref)`` is linear in the gain (hand calculation), so the forces at gains 0, g and 3 g
    obey ``f(3 g) - f(0) = 3 (f(g) - f(0))``, and it is not zero at a state off the reference speed."""
    model = metro_model
    q, qt = _states(model, 1, seed=11)[0]
    gain = model.loads.drive_gain
    forces = {}
    try:
        for factor in (0.0, 1.0, 3.0):
            model.loads.drive_gain = factor * gain
            fused, python = _both(model, q, qt)
            assert np.array_equal(fused, python)
            forces[factor] = fused
    finally:
        model.loads.drive_gain = gain
    drive = forces[1.0] - forces[0.0]
    assert np.abs(drive).max() > 1.0
    np.testing.assert_allclose(forces[3.0] - forces[0.0], 3.0 * drive, rtol=1e-9, atol=1e-6)
