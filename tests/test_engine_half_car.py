"""The vertical half car of "The dynamic stress state of the wheel-rail contact" (conference paper, Table 1 and
section 2) on its smooth ballasted UIC54 track at 140 km/h, run in the 3D engine as its symmetric twin
(examples/half_car_ballast_140kmh.toml).

The paper finds the vertical contact force oscillating by "around 6.7 % of the static load", "owing to the eigen
characteristics of the track-vehicle system" (its results section, Fig. 10; it does not name the frequency, and its
run starts from the wheel set on the track, Fig. 2); the steady excitation of a smooth track is the sleeper passing,
V / 0.6 m = 64.8 Hz. Measured on the whole example (0.05-0.51 s,
0.25 ms step): mean wheel load within 0.004 % of the static load; the force is periodic with the sleeper passing;
peak to peak 1.92 % of the static load, a third of the paper's 6.7 % (its model: a 7 m solid-element track started
with the wheel at rest on it); the lines at V / 0.6 m (64.5 Hz in the spectrum's bins) and its second harmonic
(129 Hz) have amplitudes of 0.35 % and 0.40 % (least-squares fits).
The second harmonic coincides with the passing of the rail beam elements (two per bay, 0.3 m: V / 0.3 m), so part
of it is the mesh, not the track.
"""
import numpy as np
import pytest

from vtsim import simulate
from vtsim.params import load_scenario
from vtsim.params.schemas_vehicle import GRAVITY
from vtsim.vehicle.build import build_topology

EXAMPLE = "half_car_ballast_140kmh"
SPEED = 140.0 / 3.6  # m/s, the paper's speed (section 2)
SLEEPER_SPACING = 0.6  # m, Table 1
#: Hand calculation: the one wheel carries the sprung mass and itself, (10 000 kg + 900 kg) g (Table 1; the 900 kg
#: wheel is assumed in the vehicle file).
STATIC_LOAD = (10000.0 + 900.0) * GRAVITY
#: The start transient (the vehicle starts on the statically deflected track and meets the discrete supports at
#: speed) is left out of the averages and spectra.
SETTLE = 0.05


def _run(duration):
    results = simulate(EXAMPLE, duration=duration)
    assert results.metadata["status"] == "completed", results.metadata["failure"]
    t, q = results.time, results["wheel.Q"]
    keep = t >= SETTLE
    # resample on a uniform grid (the recorder's samples follow the integrator's steps)
    dt = float(np.median(np.diff(t)))
    grid = np.arange(t[keep][0], t[keep][-1], dt)
    return grid, np.column_stack([np.interp(grid, t, q[:, j]) for j in range(q.shape[1])])


def _harmonic_share(t, q, f0, n=4):
    """Share of the variance of ``q`` carried by the harmonics 1..n of ``f0`` (least-squares fit), 0..1."""
    cols = [np.ones_like(t)]
    for k in range(1, n + 1):
        cols += [np.cos(2 * np.pi * k * f0 * t), np.sin(2 * np.pi * k * f0 * t)]
    basis = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(basis, q, rcond=None)
    residual = q - basis @ coef
    return 1.0 - residual.var() / q.var(), np.hypot(coef[1], coef[2])


def _check_load_and_frequency(t, q):
    f_sleeper = SPEED / SLEEPER_SPACING  # 64.8 Hz
    for j in range(q.shape[1]):  # both wheels of the twin carry the paper's one wheel
        qj = q[:, j]
        # (a) the mean wheel load is the static load of the hand calculation
        assert qj.mean() == pytest.approx(STATIC_LOAD, rel=0.01)
        # (b) the oscillation is at the sleeper passing: the largest peak of the spectrum between 20 and 200 Hz
        # is a harmonic of V / 0.6 m within one bin, the harmonics of V / 0.6 m carry most of the oscillation (a
        # periodic force with the sleeper period), and V / 0.6 m itself is a large part of it (measured: its
        # amplitude is 0.4 of sqrt(2) times the standard deviation)
        x = qj - qj.mean()
        freq = np.fft.rfftfreq(len(x), t[1] - t[0])
        amp = np.abs(np.fft.rfft(x))
        band = (freq > 20.0) & (freq < 200.0)
        peak = freq[np.argmax(np.where(band, amp, 0.0))]
        df = freq[1]
        harmonic = round(peak / f_sleeper)
        assert harmonic >= 1 and abs(peak - harmonic * f_sleeper) <= df
        share, fundamental = _harmonic_share(t, qj, f_sleeper)
        assert share > 0.8
        assert fundamental > 0.2 * np.sqrt(2.0) * x.std()
    return f_sleeper


def test_half_car_is_the_twin_of_the_paper_one_wheel_system():
    # the twin: one wheelset of two 900 kg wheels under one 20 t body on 2 x 1.15 MN/m, 2 x 2500 N s/m (Table 1)
    vehicle = load_scenario(EXAMPLE).vehicle
    topology = build_topology(vehicle)
    masses = {b.kind: b.mass for b in topology.bodies}
    assert masses == {"carbody": 20000.0, "wheelset": 1800.0}
    primaries = [c for c in topology.connections if c.kind == "primary"]
    assert all(c.body0 == "carbody" and c.body1 == "ws1" for c in primaries)
    assert sum(c.stiffness[2] for c in primaries) == pytest.approx(2 * 1.15e6)
    assert sum(c.damping[2] for c in primaries) == pytest.approx(2 * 2500.0)
    assert [w.side for w in topology.wheels] == [1, -1]
    assert all(w.nominal_radius == 0.6 for w in topology.wheels)


def test_half_car_wheel_load_at_sleeper_passing_short():
    """0.15 s (0.1 s after the start transient, about 6 sleeper passages): checks (a) and (b)."""
    t, q = _run(0.15)
    _check_load_and_frequency(t, q)


@pytest.mark.slow
def test_half_car_wheel_load_oscillation_whole_example():
    """The whole example (0.51 s): (a), (b) and the size of the oscillation against the paper's 6.7 %.

    Measured: peak to peak 1.92 % of the static load (paper: around 6.7 %, Fig. 10), amplitude of the V / 0.6 m
    harmonic 0.35 %. The paper does not say whether its figure is the peak-to-peak value or the amplitude, so only
    a defensible range is asserted: an oscillation between 1 % and 20 % of the static load peak to peak.
    """
    t, q = _run(None)
    f_sleeper = _check_load_and_frequency(t, q)
    for j in range(q.shape[1]):
        peak_to_peak = (q[:, j].max() - q[:, j].min()) / STATIC_LOAD
        assert 0.01 < peak_to_peak < 0.20
        _, amplitude = _harmonic_share(t, q[:, j], f_sleeper)
        assert 0.001 < amplitude / STATIC_LOAD < 0.05
    # the twin stays symmetric: each rail carries the same load (the paper's one wheel)
    assert np.max(np.abs(q[:, 0] - q[:, 1])) < 0.01 * STATIC_LOAD


def test_window_shifts_leave_the_force_periodic_on_a_finer_rail_mesh():
    """Periodicity (a smooth, periodic track in steady state gives a force with the sleeper period): with 4 rail
    elements per bay the window shifts every 1.2 m (every 31 ms at 140 km/h, three times in 0.1 s). Each shift
    restarts the integration; starting a segment from freshly solved accelerations kicked the rail's high modes
    (measured: 10 % of the static load off the periodic part, 20 % peak to peak; with 8 elements per bay the wheel
    lost contact). Carried over, the part that is not periodic with the sleeper passing is 0.5 % (measured)."""
    from vtsim.engine.assemble import TrackWindow

    results = simulate(EXAMPLE, duration=0.1, window=TrackWindow(elements_per_bay=4), progress=False)
    assert results.metadata["status"] == "completed", results.metadata["failure"]
    assert results.metadata["track_window"]["shifts"] >= 2
    t, q = results.time, np.asarray(results["wheel.Q"])[:, 0]
    keep = t > 0.02
    f0 = SPEED / SLEEPER_SPACING
    basis = np.column_stack([np.ones(keep.sum())] + [f(2 * np.pi * k * f0 * t[keep]) for k in range(1, 9)
                                                     for f in (np.cos, np.sin)])
    coef, *_ = np.linalg.lstsq(basis, q[keep], rcond=None)
    assert np.max(np.abs(q[keep] - basis @ coef)) < 0.015 * STATIC_LOAD
