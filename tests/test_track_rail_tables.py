"""The compiled rail-offset lookup (TrackIrregularity.rail_offsets, vtsim.track.rail_tables).

Reference: the exact evaluation of the same irregularity (TrackIrregularity.rails: scipy's piecewise polynomial of
the gridded part and the closed forms of the defects), an independent computation of the same offsets; and, for the
slopes, central differences of the looked-up offsets themselves.
"""
import numpy as np
import pytest

from vtsim.track import Corrugation, DippedJoint, DippedWeld, Dimple, TrackIrregularity
from vtsim.track.rail_tables import NODES_PER_FEATURE, defect_spacing


def _exact(irr, s, side):
    values, slopes = irr.rails(s)
    left = side > 0
    return (np.where(left, values[0], values[2]), np.where(left, values[1], values[3]),
            np.where(left, slopes[0], slopes[2]), np.where(left, slopes[1], slopes[3]))


def _track(outside="zero"):
    irr = TrackIrregularity.from_spectra(200.0, "german_low", seed=4, wavelength_band=(1.0, 50.0), spacing=0.1,
                                         start=10.0, outside=outside)
    irr = irr.with_defect(Dimple(40.0, 0.03, 0.2e-3), rail="left")
    irr = irr.with_defect(DippedWeld(60.0, 0.8, 0.5e-3))
    irr = irr.with_defect(DippedJoint(80.0, 1.0, 0.01), rail="right")
    irr = irr.with_defect(Corrugation(100.0, 104.0, 0.05, 30e-6, 0.2), rail="left")
    irr = irr.with_defect(Corrugation(120.0, 121.0, 0.08, 20e-6), rail="right")   # no taper: slope jumps at the ends
    return irr.with_defect(Dimple(140.0, 0.05, 0.1e-3), rail="left", direction="lateral")


# (defect centre or span, amplitude) of the defects of _track, for the error relative to each one's amplitude
FEATURES = [((39.98, 40.02), 0.2e-3), ((59.6, 60.4), 0.5e-3), ((79.5, 80.5), 2.5e-3), ((100.0, 104.0), 30e-6),
            ((120.0, 121.0), 20e-6), ((139.97, 140.03), 0.1e-3)]


def test_values_and_slopes_match_the_exact_evaluation():
    irr = _track()
    rng = np.random.default_rng(2)
    for (lo, hi), amplitude in FEATURES:
        s = np.sort(rng.uniform(lo - 0.01, hi + 0.01, 4000))
        for sign in (1, -1):
            side = np.full(s.shape, sign)
            got = irr.rail_offsets(s, side)
            ref = _exact(irr, s, side)
            # values: the gridded part is the same spline (round-off); the defect tables are within 2.5e-5 of the
            # amplitude (the Hermite error bound at 20 nodes per feature, vtsim.track.rail_tables; measured 2.5e-5)
            for k in (0, 1):
                assert np.max(np.abs(got[k] - ref[k])) < 1e-4 * amplitude, (lo, sign, k)
            # slopes: within 1e-3 of the largest slope of the feature (measured 2.4e-4)
            for k in (2, 3):
                scale = np.max(np.abs(ref[k])) + 1e-12
                assert np.max(np.abs(got[k] - ref[k])) < 1e-3 * scale, (lo, sign, k)


def test_slopes_are_the_derivatives_of_the_looked_up_offsets():
    irr = _track()
    s = np.linspace(39.9, 40.1, 2001)
    s = np.concatenate([s, np.linspace(99.9, 104.1, 20001), np.linspace(55.0, 65.0, 2001)])
    side = np.ones(s.shape)
    h = 1e-6
    _, dz, _, dz_ds = irr.rail_offsets(s, side)
    up = irr.rail_offsets(s + h, side)[1]
    down = irr.rail_offsets(s - h, side)[1]
    # the Hermite table is C1: its central differences equal its own slopes (to the differencing error)
    np.testing.assert_allclose(dz_ds, (up - down) / (2 * h), rtol=0, atol=1e-4 * np.max(np.abs(dz_ds)))


def test_dipped_joint_ramps_are_reproduced():
    # the kinks fall on table nodes and each interval takes the slope of its own side: exact ramps, whose slope is
    # +-alpha (Jenkins et al. 1974: alpha = total_angle / 2)
    irr = TrackIrregularity.smooth().with_defect(DippedJoint(5.0, 1.0, 0.01))
    s = np.linspace(4.4, 5.6, 1201) + 1e-5
    dy, dz, dy_ds, dz_ds = irr.rail_offsets(s, np.ones(s.shape))
    ref = DippedJoint(5.0, 1.0, 0.01).evaluate(s)
    np.testing.assert_allclose(dz, ref[0], rtol=0, atol=1e-6 * 2.5e-3)
    inside = np.abs(s - 5.0) < 0.5 - 1e-4
    np.testing.assert_allclose(dz_ds[inside], ref[1][inside], rtol=1e-6)
    assert np.all(dy == 0.0) and np.all(dy_ds == 0.0)


def test_spacing_is_a_twentieth_of_the_shortest_feature():
    assert defect_spacing(Dimple(1.0, 0.03, 1e-4), (0.985, 1.015)) == pytest.approx(0.03 / NODES_PER_FEATURE)
    corr = Corrugation(0.0, 10.0, 0.05, 1e-5, 0.25)
    assert defect_spacing(corr, (0.0, 10.0)) == pytest.approx(0.05 / 20)
    short_taper = Corrugation(0.0, 10.0, 0.05, 1e-5, 0.02)
    assert defect_spacing(short_taper, (0.0, 10.0)) == pytest.approx(0.02 / 20)


def test_outside_the_grid_as_the_exact_evaluation():
    s = np.linspace(0.0, 10.0, 101)
    zero = TrackIrregularity.from_components(s, vertical=np.full_like(s, 1e-3), outside="zero")
    dy, dz, _, _ = zero.rail_offsets(np.array([-1.0, 5.0, 12.0]), np.array([1, -1, 1]))
    np.testing.assert_allclose(dz, [0.0, 1e-3, 0.0], atol=1e-15)
    error = TrackIrregularity.from_components(s, vertical=np.full_like(s, 1e-3))
    with pytest.raises(ValueError, match="outside the irregularity grid"):
        error.rail_offsets(np.array([5.0, 12.0]), np.array([1, 1]))
    with pytest.raises(ValueError, match="finite"):
        error.rail_offsets(np.array([5.0, np.nan]), np.array([1, 1]))
    # a defect outside the grid still acts where the grid is zero
    dented = zero.with_defect(Dimple(20.0, 0.04, 0.2e-3), rail="left")
    assert dented.rail_offsets(np.array([20.0]), np.array([1]))[1][0] == pytest.approx(-0.2e-3, rel=1e-4)


class _Everywhere:
    """A defect object without an extent (the interface allows any object with evaluate)."""

    def evaluate(self, s):
        s = np.asarray(s, dtype=float)
        return 1e-4 * np.sin(s), 1e-4 * np.cos(s)


def test_defects_without_extent_and_copies_with_more_defects():
    irr = TrackIrregularity.smooth().with_defect(Dimple(2.0, 0.04, 0.2e-3), rail="left")
    s = np.array([2.0, 2.0, 7.0])
    side = np.array([1, -1, 1])
    first = irr.rail_offsets(s, side)
    assert first[1][0] == pytest.approx(-0.2e-3, rel=1e-4) and first[1][1] == 0.0
    # a copy with one more defect sees it (the tables of the original are not reused)
    more = irr.with_defect(_Everywhere(), rail="right", direction="lateral")
    got = more.rail_offsets(s, side)
    ref = _exact(more, s, side)
    for k in range(4):
        np.testing.assert_allclose(got[k], ref[k], rtol=0, atol=1e-8)
    assert got[0][1] == pytest.approx(1e-4 * np.sin(2.0))
    assert np.all(irr.rail_offsets(s, side)[0] == 0.0)
