"""The recorder: the failure watch on hand-made samples (limits and messages), and the channels of a real sample
against the element's own quantities and the track frame."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vtsim.engine.fast_element import WH_S
from vtsim.engine.model import FailureLimits
from vtsim.engine.recorder import B_S, B_Y, C_ACTIVE, W_LIFT, W_Q, W_Y_OVER_Q, Recorder

Q0 = 50e3


def _recorder():
    wheels = SimpleNamespace(labels=["ws1.left", "ws1.right"], side=np.array([1.0, -1.0]))
    element = SimpleNamespace(n_wheels=2, wheels=wheels)
    rec = Recorder(element, ["carbody", "ws1"], [Q0, Q0], 50, FailureLimits(), slots=3)
    rec._lay = np.array([0, 0, 0, 0, 2, 3], dtype=np.int64)  # the wheel rows at the start of the element output
    return rec


def _sample(rec, t, s, q=(Q0, Q0), lift=(0.0, 0.0), yq=(0.0, 0.0), contact=(True, True), body_s=None, y=0.0):
    """Write one sample by hand (wheels at track position s, bodies at body_s) and run the watch on it."""
    i = rec.n
    rec.n += 1
    out = np.zeros(7 * 2)
    out[WH_S * 2:WH_S * 2 + 2] = s
    rec._wbuf[i, W_Q] = q
    rec._wbuf[i, W_LIFT] = lift
    rec._wbuf[i, W_Y_OVER_Q] = yq
    for w, c in enumerate(contact):
        rec._cbuf[i, C_ACTIVE, 3 * w] = 1.0 if c else 0.0
    rec._bbuf[i, B_S] = s if body_s is None else body_s
    rec._bbuf[i, B_Y] = [0.0, y]
    return rec._watch(i, t, out)


def test_a_lifted_wheel_is_a_derailment():
    rec = _recorder()
    assert _sample(rec, 0.0, 10.0) is None
    # 25 mm in 10 ms is 2.5 m/s: a plausible lift rate (limit 5 m/s), above the 20 mm lift limit
    f = _sample(rec, 0.01, 10.1, lift=(0.025, 0.0))
    assert f.kind == "derailed"
    assert f.message == ("derailment: wheel ws1.left lifted 25.0 mm (limit 20 mm) at t = 0.010 s, s = 10.10 m "
                         "(flange climb or wheel lift)")
    assert rec.last_s == pytest.approx(10.1)


def test_a_sustained_high_y_over_q_is_flange_climb():
    rec = _recorder()
    # Y/Q = 1.5 > 1.2 on the right wheel while the wheels advance 0.5 m a sample: 0, 0.5, 1.0, 1.5, 2.0 m above
    # the limit (2.0 is not beyond the 2 m limit), 2.5 m at the sixth sample
    for k in range(5):
        assert _sample(rec, 0.05 * k, 10.0 + 0.5 * k, yq=(0.3, 1.5)) is None
    f = _sample(rec, 0.25, 12.5, yq=(0.3, 1.5))
    assert f.kind == "derailed"
    assert f.message == ("derailment risk (flange climb): wheel ws1.right had Y/Q > 1.2 for 2.50 m (limit 2.0 m), "
                         "Y/Q = 1.50 at t = 0.250 s, s = 12.50 m")


def test_a_wheel_without_contact_is_a_lost_contact():
    rec = _recorder()
    # no contact on the left wheel: 0, 0.5, 1.0 m (not beyond the 1 m limit), 1.5 m at the fourth sample
    for k in range(3):
        assert _sample(rec, 0.05 * k, 10.0 + 0.5 * k, contact=(False, True)) is None
    f = _sample(rec, 0.15, 11.5, contact=(False, True))
    assert f.kind == "lost_contact"
    assert f.message == ("loss of contact: wheel ws1.left ran 1.50 m without contact (limit 1.0 m) until "
                         "t = 0.150 s, s = 11.50 m")


def test_contact_regained_resets_the_distance():
    rec = _recorder()
    for k in range(8):
        # contact every third sample: at most 1.0 m without contact, never beyond the limit
        assert _sample(rec, 0.05 * k, 10.0 + 0.5 * k, contact=(k % 3 == 0, True)) is None


def test_non_finite_and_implausible_states_are_numerical_divergence():
    tail = " (a smaller time step or an implicit solver may run)"
    rec = _recorder()
    f = _sample(rec, 0.0, 10.0, q=(Q0, np.nan))
    assert f.kind == "diverged"
    assert f.message == ("numerical divergence at t = 0.0000 s, s = 10.00 m: the wheel load of wheel ws1.right is "
                         "not finite" + tail)
    # twelve times the static load, even with the wheel lifted: divergence is named first
    rec = _recorder()
    f = _sample(rec, 0.0, 10.0, q=(12 * Q0, Q0), lift=(0.03, 0.0))
    assert f.kind == "diverged"
    assert f.message == ("numerical divergence at t = 0.0000 s, s = 10.00 m: wheel ws1.left carries 600 kN, 12 "
                         "times its static load (plausible up to 10 times)" + tail)
    # a body 0.6 m beside where it started
    rec = _recorder()
    assert _sample(rec, 0.0, 10.0) is None
    f = _sample(rec, 0.01, 10.1, y=0.6)
    assert f.message.endswith("body ws1 moved 0.6 m laterally from its starting place (plausible up to 0.5 m)"
                              + tail)
    # a wheel rising 30 mm in 1 ms: 30 m/s
    rec = _recorder()
    assert _sample(rec, 0.0, 10.0) is None
    f = _sample(rec, 0.001, 10.01, lift=(0.0, 0.03))
    assert f.message.endswith("wheel ws1.right rose or fell at 30 m/s between two samples (plausible up to "
                              "5 m/s)" + tail)


def test_an_impossible_acceleration_is_numerical_divergence():
    rec = _recorder()
    # the bodies at 10, 10.1, 10.3 m at 10 ms intervals: 10 m/s then 20 m/s, (20 - 10) / 0.01 = 1000 m/s^2
    assert _sample(rec, 0.00, 10.0) is None
    assert _sample(rec, 0.01, 10.1) is None
    f = _sample(rec, 0.02, 10.3)
    assert f.kind == "diverged"
    assert ("the vehicle's centre of mass accelerated at 1e+03 m/s^2 along the track, body carbody at "
            "1e+03 m/s^2" in f.message)
    # steady motion: no second difference
    rec = _recorder()
    for k in range(5):
        assert _sample(rec, 0.01 * k, 10.0 + 0.1 * k) is None


def test_a_sample_holds_the_elements_quantities():
    # one real sample of the main job's car on straight track: the channels are the element's outputs, Y and Q in
    # the track axes, the bodies on the track centre line at their start
    from vtsim.params import load_scenario
    from vtsim.simulation import simulate

    res = simulate(load_scenario("metro_curve_R400"), duration=0.003)
    assert res.status == "completed" and res.n_steps >= 3
    labels = res.group_labels("contact")
    q = res["contact.Q"]
    wheel_q = res["wheel.Q"]
    for w, wheel in enumerate(res.group_labels("wheel")):
        cols = [j for j, lab in enumerate(labels) if lab.startswith(wheel + ".")]
        np.testing.assert_allclose(wheel_q[:, w], q[:, cols].sum(axis=1), rtol=1e-12)
    # the car starts in equilibrium on straight track: each wheel carries (Mc/4 + Mt/2 + Mw) g / 2 = 51 612 N
    # (Yang et al. (2022), Table 1: carbody 32 000 kg, bogie 2 500 kg, wheelset 1 276 kg)
    np.testing.assert_allclose(wheel_q, (32000 / 4 + 2500 / 2 + 1276) * 9.80665 / 2, rtol=1e-3)
    static = np.array(res.metadata["static_wheel_load"])
    np.testing.assert_allclose(res["wheel.unloading"], 1.0 - wheel_q / static, rtol=1e-12)
    np.testing.assert_allclose(res["wheel.Y_over_Q"], res["wheel.Y"] / wheel_q, rtol=1e-12)
    assert np.all(res["contact.active"] == 1.0) and np.all(res["contact.kind"] == 0.0)
    # bodies: centred, level, and their track positions advance at the speed of 60 km/h
    assert np.abs(res["body.y"]).max() < 1e-4 and np.abs(res["body.yaw"]).max() < 1e-4
    dt = np.diff(res.time)
    np.testing.assert_allclose(np.diff(res["body.s"], axis=0) / dt[:, None], 60 / 3.6, rtol=1e-3)
    np.testing.assert_allclose(np.diff(res["distance"]) / dt, 60 / 3.6, rtol=1e-3)
    assert res["distance"][0] == 0.0


def test_the_finite_check_finds_nan_and_inf_anywhere():
    from vtsim.engine.recorder import all_finite

    a = np.linspace(-1.0, 1.0, 90) * 1e308   # finite values near the end of the range (no overflow in the check)
    b = np.zeros(90)
    assert all_finite(a, b)
    for bad in (np.nan, np.inf, -np.inf):
        a_bad, b_bad = a.copy(), b.copy()
        a_bad[37] = bad
        b_bad[89] = bad
        assert not all_finite(a_bad, b)
        assert not all_finite(a, b_bad)
