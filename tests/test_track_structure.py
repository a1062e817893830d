"""Flexible track structures (vtsim.track.structure): statics, resonances, state shift, interpolation, bad input.

Every reference value is a closed form or a hand calculation named in the test.
"""
import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse.linalg as spla
from scipy.signal import find_peaks

from vtsim.params.loader import load_track
from vtsim.track import TrackStructure, build_structure
from vtsim.track.structure import beam_element_matrices


@pytest.fixture(scope="module")
def ballasted():
    return load_track("ballast_uic54")


@pytest.fixture(scope="module")
def slab():
    return load_track("slab_floating")


def _with_structure(track, **parts):
    """The track set with some structure tables replaced (each value a dict of fields)."""
    st = track.structure
    new = {k: dataclasses.replace(getattr(st, k), **v) for k, v in parts.items()}
    return dataclasses.replace(track, structure=dataclasses.replace(st, **new))


def _spacing_set(track, spacing):
    """Ballasted set with sleeper spacing ``spacing`` and the same support stiffness per metre as the shipped one.

    The pad's roll stiffness is set to 0: otherwise the sleeper roll under a one-rail load twists the rail, whose
    torsional stiffness then adds a little (0.17 %) to the vertical support, which the closed form does not have.
    """
    st = track.structure
    scale = spacing / st.sleeper.spacing
    return _with_structure(track, sleeper={"spacing": spacing, "mass": st.sleeper.mass * scale},
                           pad={"stiffness": st.pad.stiffness * scale, "roll_stiffness": 0.0},
                           ballast={"stiffness": st.ballast.stiffness * scale})


# --- 1. statics against the beam on elastic foundation -------------------------------------------------------------


def _winkler_peak(track):
    # Closed form of an infinite Euler-Bernoulli beam on a Winkler foundation (Hetenyi 1946): w0 = F beta / (2 k),
    # beta = (k / (4 E I))^(1/4), k = pad and ballast in series per rail seat, divided by the sleeper spacing.
    st = track.structure
    kp, kb = st.pad.stiffness, st.ballast.stiffness
    k = kp * kb / (kp + kb) / st.sleeper.spacing
    beta = (k / (4 * track.rail.youngs_modulus * track.rail.second_moment_vertical)) ** 0.25
    return 1e5 * beta / (2 * k)


def _static_peaks(track):
    """Rail deflection under a 100 kN load in the middle of a 60 m window: load on a sleeper and midway."""
    ts = build_structure(track, length=60.0)
    out = []
    for x in ts.x_supports[ts.x_supports.size // 2] - np.array([0.0, ts.support_spacing / 2]):
        q = ts.static_deflection(-1e5, x, 0)
        out.append(-ts.channels(q, 0 * q, [x], [0])["rail_vertical"][0])
    return np.array(out)


def test_static_point_load_matches_beam_on_elastic_foundation(ballasted):
    fine = _spacing_set(ballasted, 0.2)
    w0 = _winkler_peak(fine)
    assert w0 == pytest.approx(9.55e-4, rel=2e-3)  # hand value: k = 72.5 MN/m^2, beta = 1.385 1/m
    np.testing.assert_allclose(_static_peaks(fine), w0, rtol=0.03)


def test_static_error_shrinks_with_the_support_spacing(ballasted):
    # The discrete supports make the deflection under a load on a sleeper smaller and midway larger than the
    # continuous closed form; the larger of the two errors shrinks roughly like the spacing squared.
    errors = []
    for s in (0.6, 0.3, 0.15):
        track = _spacing_set(ballasted, s)
        errors.append(np.abs(_static_peaks(track) / _winkler_peak(track) - 1).max())
    assert errors[0] > 2 * errors[1] > 4 * errors[2]
    assert errors[0] < 0.03 and errors[2] < 0.005


def test_static_equilibrium_of_supports(ballasted):
    # Statics: the pads carry the whole load on the rail and the ballast the whole load on the sleepers.
    ts = build_structure(ballasted, length=30.0)
    q = ts.static_deflection(-1e5, 15.1, 0)
    n = ts.x_supports.size
    ch = ts.channels(q, np.zeros_like(q), np.tile(ts.x_supports, 2), np.repeat([0, 1], n))
    assert ch["support_force_vertical"].sum() == pytest.approx(1e5, rel=1e-9)
    assert ch["foundation_force_vertical"].sum() == pytest.approx(1e5, rel=1e-9)
    assert np.all(ch["support_position"] == np.tile(ts.x_supports, 2))


# --- 2. pinned-pinned resonance ------------------------------------------------------------------------------------


def test_two_elements_per_bay_give_the_pinned_pinned_frequency():
    # A simply supported span L: exact f = (pi / L)^2 sqrt(E I / m) / (2 pi). Two Hermite elements per span (the
    # default mesh) are within 1 % (the pinned-pinned mode of a periodically supported rail is this mode).
    L, EI, m = 0.6, 210e9 * 2346e-8, 54.43
    exact = (math.pi / L) ** 2 * math.sqrt(EI / m) / (2 * math.pi)
    for n_el, tol in ((2, 0.01), (4, 0.001)):
        Me, Ke = beam_element_matrices(L / n_el, 1.0, EI, 1.0, m, 1.0)
        idx = [2, 3, 7, 8]  # w, w' of both nodes
        K = np.zeros((2 * n_el + 2,) * 2)
        M = np.zeros_like(K)
        for e in range(n_el):
            d = slice(2 * e, 2 * e + 4)
            K[d, d] += Ke[np.ix_(idx, idx)]
            M[d, d] += Me[np.ix_(idx, idx)]
        free = [i for i in range(K.shape[0]) if i not in (0, K.shape[0] - 2)]  # w = 0 at both ends
        f1 = math.sqrt(sla.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True)[0]) / (2 * math.pi)
        assert f1 == pytest.approx(exact, rel=tol)


def test_pinned_pinned_peak_of_ballasted_track(ballasted):
    # Grassie et al. (1982): the midspan receptance peaks at the pinned-pinned frequency of the rail between
    # sleepers, f_pp = (pi / L)^2 sqrt(E I / m) / (2 pi) = 1313 Hz for UIC54 on 0.6 m.
    r = ballasted.rail
    L = ballasted.structure.sleeper.spacing
    ei_over_m = r.youngs_modulus * r.second_moment_vertical / r.mass_per_length
    f_pp = (math.pi / L) ** 2 * math.sqrt(ei_over_m) / (2 * math.pi)
    ts = build_structure(ballasted, length=30.0)
    x = ts.x_supports[25] - L / 2
    f = np.arange(1150.0, 1500.0, 5.0)
    f = f[np.argmax(np.abs(ts.receptance(f, x, 0)))] + np.arange(-5.0, 5.01, 0.5)
    peak = f[np.argmax(np.abs(ts.receptance(f, x, 0)))]
    assert peak == pytest.approx(f_pp, rel=0.05)


# --- 3. full-track resonance ---------------------------------------------------------------------------------------


def test_full_track_resonance(ballasted):
    # Hand estimate per rail seat: the rail mass of one bay on the pad on the sleeper on the ballast (two DOFs). The
    # pad (1300 MN/m) is almost rigid beside the ballast (45 MN/m), so the lower mode is rail + sleeper bouncing on
    # the ballast; its damping ratio zeta = c_b / (2 sqrt(k_b m)) = 0.14 moves the displacement peak of a damped
    # oscillator down to f_n sqrt(1 - 2 zeta^2). Tolerance 3 %: the estimate leaves out the bending of the rail,
    # which spreads a point load over several sleepers (the receptance of the model at midspan peaks within 1 %).
    st, r = ballasted.structure, ballasted.rail
    s = st.sleeper.spacing
    mr, ms, kp, kb = r.mass_per_length * s, st.sleeper.mass, st.pad.stiffness, st.ballast.stiffness
    K = np.array([[kp, -kp], [-kp, kp + kb]])
    f_n = math.sqrt(sla.eigh(K, np.diag([mr, ms]), eigvals_only=True)[0]) / (2 * math.pi)
    zeta = st.ballast.damping / (2 * math.sqrt(kb * (mr + ms)))
    hand = f_n * math.sqrt(1 - 2 * zeta**2)
    assert hand == pytest.approx(62.85, abs=0.05)
    ts = build_structure(ballasted, length=30.0)
    f = np.arange(40.0, 90.0, 0.5)
    h = np.abs(ts.receptance(f, ts.x_supports[25] - s / 2, 0))
    peaks = find_peaks(h)[0]
    assert f[peaks[0]] == pytest.approx(hand, rel=0.03)


# --- 4. slab on mortar ---------------------------------------------------------------------------------------------


def test_slab_rigid_vertical_mode_on_mortar(slab):
    # One slab as a rigid body on the mortar: f = sqrt(k'' A / (rho A t)) / (2 pi) = sqrt(1250e6 / (2500 x 0.5))
    # / (2 pi) = 159.15 Hz. The fasteners are made negligible (1 N/m) so the slab DOFs alone carry it.
    soft = _with_structure(slab, fastener={"kz": 1.0, "ky": 1.0, "roll_stiffness": 0.0})
    ts = build_structure(soft, length=9.0)
    n_rail = ts.n_nodes * 10
    slab_dofs = np.arange(n_rail, ts.n_dof)
    K = ts.stiffness[slab_dofs][:, slab_dofs].tocsc()
    M = ts.mass[slab_dofs][:, slab_dofs].tocsc()
    vals, vecs = spla.eigsh(K, k=8, M=M, sigma=0.0, which="LM")
    rigid = np.zeros(slab_dofs.size)
    rigid[2::5] = 1.0  # w = 1 at every slab node, slopes 0
    share = np.abs(vecs.T @ (M @ rigid))
    f = math.sqrt(vals[np.argmax(share)]) / (2 * math.pi)
    m = slab.structure.mortar
    plate = slab.structure.slab
    hand = math.sqrt(m.stiffness_per_area / (plate.density * plate.thickness)) / (2 * math.pi)
    assert hand == pytest.approx(159.15, abs=0.01)
    assert f == pytest.approx(hand, rel=0.02)


# --- 5. shift and matrix properties --------------------------------------------------------------------------------


def _field(ts, fun):
    """A state whose every DOF follows the position of its node: w = fun(x) (and w' = fun'(x)) on rails and slabs,
    z = fun(x) on sleepers."""
    q = np.zeros(ts.n_dof)
    h = 1e-6
    x = ts.x_nodes
    for r in (0, 1):
        d = ts.rail_dofs(r)
        q[d[:, 2]] = fun(x)
        q[d[:, 3]] = (fun(x + h) - fun(x - h)) / (2 * h)
        q[d[:, 0]] = 0.1 * fun(x)
    n_rail = ts.n_nodes * 10
    if ts.kind == "ballasted":
        q[n_rail + 1::3] = fun(ts.x_supports)
    else:
        ns = ts.n_dof - n_rail
        per_slab = ns // ts.n_periods
        k = np.arange(per_slab // 5)
        for j in range(ts.n_periods):
            xs = j * ts.period + k * ts.node_spacing
            q[n_rail + j * per_slab + 5 * k + 2] = fun(xs)
    return q


@pytest.mark.parametrize("name", ["ballast_uic54", "slab_floating"])
def test_shift_moves_a_bump_by_whole_periods(name):
    ts = build_structure(load_track(name), length=40.0)
    x0 = 0.4 * ts.length

    def bump(x, c):
        return 1e-3 * np.exp(-(((x - c) / 1.5) ** 2))

    q = _field(ts, lambda x: bump(x, x0))
    for n in (1, 2):
        moved = ts.shift(q, n)
        expected = _field(ts, lambda x: bump(x, x0 - n * ts.period))
        np.testing.assert_allclose(moved, expected, atol=1e-12)
    # the DOFs entering at the front are at rest; shifting back and forth loses only what left the window
    front = ts.shift(_field(ts, lambda x: np.ones_like(x)), 1)
    d = ts.rail_dofs(0)[:, 2]
    npp = (ts.n_nodes - 1) // ts.n_periods  # rail nodes per period
    assert np.all(front[d[-npp:]] == 0.0) and np.all(front[d[:-npp]] == 1.0)
    np.testing.assert_allclose(ts.shift(ts.shift(q, -1), 1), q, atol=1e-12)
    # several states at once (last axis = DOFs)
    both = ts.shift(np.stack([q, 2 * q]), 1)
    np.testing.assert_allclose(both[1], 2 * ts.shift(q, 1))
    with pytest.raises(ValueError, match="whole number"):
        ts.shift(q, 0.5)


@pytest.mark.parametrize("name", ["ballast_uic54", "slab_floating"])
def test_matrices_are_symmetric_and_positive_definite(name):
    ts = build_structure(load_track(name), length=5.0)
    assert isinstance(ts, TrackStructure)
    for A in (ts.mass, ts.stiffness, ts.damping):
        assert A.shape == (ts.n_dof, ts.n_dof)
        assert abs(A - A.T).max() <= 1e-12 * abs(A).max()
    np.linalg.cholesky(ts.mass.toarray())  # raises unless positive definite
    np.linalg.cholesky(ts.stiffness.toarray())  # every rigid-body motion is restrained
    assert np.linalg.eigvalsh(ts.damping.toarray()).min() > -1e-9 * abs(ts.damping).max()
    # total mass: a rigid vertical translation of everything (rail w = 1, slopes 0) carries the masses
    u = _field(ts, lambda x: np.ones_like(x))
    u[ts.rail_dofs(0)[:, 0]] = u[ts.rail_dofs(1)[:, 0]] = 0.0
    tr = load_track(name)
    m_rail = 2 * tr.rail.mass_per_length * ts.length
    if name == "ballast_uic54":
        m_support = 2 * tr.structure.sleeper.mass * ts.n_periods
    else:
        m_support = tr.structure.slab.mass * ts.n_periods
    assert u @ (ts.mass @ u) == pytest.approx(m_rail + m_support, rel=1e-12)
    assert ts.length == pytest.approx(ts.period * math.ceil(5.0 / ts.period))  # rounded up to whole periods


# --- 6. rail interpolation -----------------------------------------------------------------------------------------


def test_shape_functions_reproduce_cubic_and_linear_fields(ballasted):
    ts = build_structure(ballasted, length=6.0, start=-3.0)
    rng = np.random.default_rng(1)
    cv, cw, cp = rng.normal(size=4), rng.normal(size=4), rng.normal(size=2)

    def cubic(c, x):
        return c[0] + c[1] * x + c[2] * x**2 + c[3] * x**3

    def dcubic(c, x):
        return c[1] + 2 * c[2] * x + 3 * c[3] * x**2

    q = np.zeros(ts.n_dof)
    for r in (0, 1):
        d = ts.rail_dofs(r)
        x = ts.x_nodes
        q[d[:, 0]], q[d[:, 1]] = cubic(cv, x), dcubic(cv, x)
        q[d[:, 2]], q[d[:, 3]] = cubic(cw, x), dcubic(cw, x)
        q[d[:, 4]] = cp[0] + cp[1] * x
    x = np.concatenate([rng.uniform(0, ts.length, 50), [0.0, ts.length]])
    rail = rng.integers(0, 2, x.size)
    dofs, N, dN = ts.rail_interpolation(x, rail)
    assert dofs.shape == (x.size, 10) and dofs.dtype == np.int64 and N.shape == dN.shape == (x.size, 3, 10)
    u = np.einsum("pia,pa->pi", N, q[dofs])
    du = np.einsum("pia,pa->pi", dN, q[dofs])
    np.testing.assert_allclose(u[:, 0], cubic(cv, x), atol=1e-9)
    np.testing.assert_allclose(u[:, 1], cubic(cw, x), atol=1e-9)
    np.testing.assert_allclose(u[:, 2], cp[0] + cp[1] * x, atol=1e-12)
    np.testing.assert_allclose(du[:, 0], dcubic(cv, x), atol=1e-9)
    np.testing.assert_allclose(du[:, 1], dcubic(cw, x), atol=1e-9)
    np.testing.assert_allclose(du[:, 2], cp[1], atol=1e-12)
    with pytest.raises(ValueError, match="outside the track window"):
        ts.rail_interpolation([ts.length + 0.01], [0])
    with pytest.raises(ValueError, match="outside the track window"):
        ts.rail_interpolation([-0.01], [1])


def test_compiled_rail_motion_equals_the_shape_functions(slab):
    # the engine's compiled rail motion at the wheels (the state at the end of a step: no compliance) against the
    # structure's interpolation, with part of the DOFs available (as in the coupled part of a window)
    from vtsim.track.rail_kernels import condensed_rail_kernel

    ts = build_structure(slab, length=18.0)
    rng = np.random.default_rng(2)
    q, q_t = rng.normal(size=ts.n_dof), rng.normal(size=ts.n_dof)
    x = np.concatenate([rng.uniform(0, ts.length, 20), [0.0, ts.length, 3 * ts.node_spacing]])
    rail = rng.integers(0, 2, x.size).astype(np.int64)
    dofs, N, dN = ts.rail_interpolation(x, rail)
    avail = np.unique(dofs)
    local = np.full(ts.n_dof, -1, dtype=np.int64)
    local[avail] = np.arange(avail.size)
    rows = np.arange(7, dtype=np.int64)[::-1].copy()     # any row order
    irr = rng.normal(size=(7, x.size))
    out = irr.copy()
    u = np.einsum("pia,pa->pi", N, q[dofs])
    X = u.ravel()                                        # the coordinates at the state: v, w, phi per wheel
    d2, N2, dN2 = np.zeros_like(dofs), np.zeros_like(N), np.zeros_like(dN)
    x0, g = np.zeros(X.size), np.zeros(X.size)
    none = np.zeros((X.size, X.size))
    bad = condensed_rail_kernel(x, rail, ts.node_spacing, ts.n_nodes, ts.head_height, np.zeros(len(x)), X, q[avail],
                                q_t[avail], none, none, 0.0, local, rows, out, d2, N2, dN2, x0, g)
    assert bad == -1
    np.testing.assert_array_equal(d2, dofs)
    np.testing.assert_allclose(N2, N, rtol=0, atol=1e-15)
    np.testing.assert_allclose(dN2, dN, rtol=0, atol=1e-12)
    np.testing.assert_allclose(x0, X, rtol=1e-12, atol=1e-12)
    assert np.all(g == 0.0)
    du = np.einsum("pia,pa->pi", dN, q[dofs])
    ut = np.einsum("pia,pa->pi", N, q_t[dofs])
    h = ts.head_height
    expected = [u[:, 0] - h * u[:, 2], u[:, 1], du[:, 0] - h * du[:, 2], du[:, 1], u[:, 2], ut[:, 0] - h * ut[:, 2],
                ut[:, 1]]
    for i, e in enumerate(expected):
        np.testing.assert_allclose(out[rows[i]] - irr[rows[i]], e, rtol=1e-12, atol=1e-12)
    # a DOF that is not available is reported with the first wheel that needs it
    local[dofs[5, 3]] = -1
    bad = condensed_rail_kernel(x, rail, ts.node_spacing, ts.n_nodes, ts.head_height, np.zeros(len(x)), X, q[avail],
                                q_t[avail], none, none, 0.0, local, rows, irr.copy(), d2, N2, dN2, x0, g)
    assert bad == int(np.flatnonzero((dofs == dofs[5, 3]).any(axis=1))[0])


def test_track_step_condenses_on_the_wheels(slab):
    """One step of the track integrator under wheel loads g, taken two ways: the condensed rail motion at the wheels,
    ``X = x0 + S g`` (compliance_kernel, condensed_rail_kernel), must be the rail's motion at the wheels after the
    full step (commit: the consistent nodal loads N^T g through the factorised matrix). Linear algebra, exact to
    round-off; and the loads that go with X are g again."""
    from vtsim.engine.track_integrator import TrackIntegrator
    from vtsim.track.rail_kernels import compliance_kernel, condensed_rail_kernel

    ts = build_structure(slab, length=18.0)
    rng = np.random.default_rng(5)
    coupled = np.arange(ts.n_dof)
    it = TrackIntegrator(ts, coupled)
    it.configure(1e-3, 0.9)
    it.set_state(rng.normal(size=ts.n_dof) * 1e-4, rng.normal(size=ts.n_dof) * 1e-3,
                 rng.normal(size=ts.n_dof) * 1e-1)
    x = np.array([4.1, 4.1, 6.6, 6.6])
    rail = np.array([0, 1, 0, 1], dtype=np.int64)
    h = 1e-3
    p = it.predict(h)
    local = np.arange(ts.n_dof, dtype=np.int64)
    nw = len(x)
    dofs, N, dN = np.zeros((nw, 10), dtype=np.int64), np.zeros((nw, 3, 10)), np.zeros((nw, 3, 10))
    S, dS = np.zeros((3 * nw, 3 * nw)), np.zeros((3 * nw, 3 * nw))
    assert compliance_kernel(x, rail, ts.node_spacing, ts.n_nodes, local, p["ainv"], h * h * it.method[2], dofs, N,
                             dN, S, dS) == -1
    np.testing.assert_allclose(S, S.T, rtol=0, atol=1e-12 * np.abs(S).max())
    g = np.tile([2e3, -5e4, 300.0], nw)                 # lateral and vertical force, moment on each rail
    x0 = np.einsum("wrj,wj->wr", N, p["q0c"][dofs]).ravel()
    X = x0 + S @ g
    it.commit(h, g, dofs, N)
    np.testing.assert_allclose(np.einsum("wrj,wj->wr", N, it.q[dofs]).ravel(), X, rtol=1e-9,
                               atol=1e-9 * np.abs(X).max())
    # the rates at the step's end: the predicted ones plus gamma / (h beta) times the displacement over the step
    x0_t = np.einsum("wrj,wj->wr", N, p["v0c"][dofs]).ravel()
    np.testing.assert_allclose(np.einsum("wrj,wj->wr", N, it.q_t[dofs]).ravel(), x0_t + it.rate(h) * (X - x0),
                               rtol=1e-9, atol=1e-9 * np.abs(x0_t).max())
    out, x0b, gb = np.zeros((7, nw)), np.zeros(3 * nw), np.zeros(3 * nw)
    assert condensed_rail_kernel(x, rail, ts.node_spacing, ts.n_nodes, ts.head_height, np.zeros(nw), X, p["q0c"],
                                 p["v0c"], np.linalg.inv(S), dS, it.rate(h), local, np.arange(7, dtype=np.int64),
                                 out, dofs, N, dN, x0b, gb) == -1
    np.testing.assert_allclose(gb, g, rtol=1e-6)


def test_track_integrator_settles_to_the_static_deflection(ballasted):
    """A constant point load on the ballasted window, stepped by the track integrator from rest: the damped track
    settles to the static solution of K q = f (the closed form's discrete counterpart), and the generalised-alpha
    method's equilibrium M q_tt + C q_t + K q = f holds at every step's end."""
    from vtsim.engine.track_integrator import TrackIntegrator

    ts = build_structure(ballasted, length=12.0)
    it = TrackIntegrator(ts, np.arange(ts.n_dof))
    it.configure(1e-3, 0.9)
    dofs, N, _ = ts.rail_interpolation(np.array([6.15]), np.array([0]))
    g = np.array([0.0, -5e4, 0.0])
    f = np.zeros(ts.n_dof)
    np.add.at(f, dofs[0], N[0].T @ g)
    for k in range(1, 1501):
        it.commit(k * 1e-3, g, dofs, N)
    residual = ts.mass @ it.q_tt + ts.damping @ it.q_t + ts.stiffness @ it.q - f
    assert np.abs(residual).max() < 1e-6 * np.abs(f).max()
    static = spla.spsolve(ts.stiffness.tocsc(), f)
    np.testing.assert_allclose(it.q, static, atol=1e-3 * np.abs(static).max())


def test_consistent_loads_balance_force_and_moment(ballasted):
    # A force Fz at x: the nodal forces (w DOFs) sum to Fz and, with the nodal moments (w' DOFs), balance the
    # moment Fz x about x = 0 (virtual work of a rigid rotation). The same for Fy, and Mx sums on the phi DOFs.
    ts = build_structure(ballasted, length=6.0)
    x = np.array([1.234, 2.5, 3.0001])
    dofs, N, _ = ts.rail_interpolation(x, np.array([0, 1, 0]))
    xn = ts.x_nodes
    for p in range(x.size):
        nodes = dofs[p, [0, 5]] // 10
        for row, (force_dof, moment_dof) in ((0, (0, 1)), (1, (2, 3))):
            f = np.zeros(3)
            f[row] = -7.0e4
            loads = N[p].T @ f
            forces = loads[[force_dof, force_dof + 5]]
            moments = loads[[moment_dof, moment_dof + 5]]
            assert forces.sum() == pytest.approx(f[row])
            assert (forces * xn[nodes]).sum() + moments.sum() == pytest.approx(f[row] * x[p])
        loads = N[p].T @ np.array([0.0, 0.0, 500.0])
        assert loads[[4, 9]].sum() == pytest.approx(500.0) and np.allclose(loads[[0, 1, 2, 3, 5, 6, 7, 8]], 0.0)


def test_lateral_head_receptance_includes_the_roll(ballasted):
    # At zero frequency the head receptance is the static flexibility B K^-1 B^T (B = [1, 0, -h] on v, w, phi):
    # compare with a static solve of the same load.
    ts = build_structure(ballasted, length=12.0)
    x = ts.x_supports[10]
    h = ts.receptance([0.0], x, 1, "lateral")[0]
    dofs, N, _ = ts.rail_interpolation([x], [1])
    f = np.zeros(ts.n_dof)
    row = np.array([1.0, 0.0, -ts.head_height])
    np.add.at(f, dofs[0], N[0].T @ row)
    q = spla.spsolve(ts.stiffness.tocsc(), f)
    assert h.real == pytest.approx(row @ (N[0] @ q[dofs[0]]), rel=1e-10)
    ch = ts.channels(q, q * 0, [x], [1])
    assert ch["rail_head_lateral"][0] == pytest.approx(h.real, rel=1e-10)
    assert h.real > ch["rail_lateral"][0] > 0  # the head moves more than the axis: the rail rolls outwards


# --- 7. bad input --------------------------------------------------------------------------------------------------


def test_rigid_track_is_refused():
    with pytest.raises(ValueError, match="structure.kind"):
        build_structure(load_track("rigid_cn60"), length=10.0)


def test_missing_rail_beam_values_are_named(ballasted, slab):
    no_i = dataclasses.replace(ballasted, rail=dataclasses.replace(ballasted.rail, second_moment_vertical=None))
    with pytest.raises(ValueError, match="rail.second_moment_vertical is needed by a flexible track"):
        build_structure(no_i, length=10.0)
    no_j = dataclasses.replace(slab, rail=dataclasses.replace(slab.rail, torsion_constant=None))
    with pytest.raises(ValueError, match="rail.torsion_constant"):
        build_structure(no_j, length=10.0)
    no_lat = _with_structure(ballasted, pad={"lateral_stiffness": None})
    with pytest.raises(ValueError, match="structure.pad.lateral_stiffness"):
        build_structure(no_lat, length=10.0)


def test_longitudinal_fastener_stiffness_is_refused(slab):
    with pytest.raises(ValueError, match="structure.fastener.kx"):
        build_structure(_with_structure(slab, fastener={"kx": 10e6}), length=10.0)
    with pytest.raises(ValueError, match="structure.fastener.cx"):
        build_structure(_with_structure(slab, fastener={"cx": 10e3}), length=10.0)


def test_bad_mesh_and_ballast_options(ballasted):
    with pytest.raises(ValueError, match="elements_per_bay"):
        build_structure(ballasted, length=10.0, elements_per_bay=3)
    with pytest.raises(ValueError, match="structure.subgrade"):
        build_structure(_with_structure(ballasted, ballast={"mass": 300.0}), length=10.0)


def test_ballast_mass_on_subgrade(ballasted):
    # With a ballast mass per rail seat on a subgrade, statics: pad, ballast and subgrade in series per rail seat;
    # the window adds two DOFs per sleeper.
    from vtsim.params.schemas_track import SpringDamper

    with_mass = dataclasses.replace(ballasted, structure=dataclasses.replace(
        ballasted.structure, ballast=dataclasses.replace(ballasted.structure.ballast, mass=300.0),
        subgrade=SpringDamper(stiffness=90e6, damping=60e3)))
    a = build_structure(ballasted, length=12.0)
    b = build_structure(with_mass, length=12.0)
    assert b.n_dof - a.n_dof == 2 * b.n_periods
    q = b.static_deflection(-1e5, b.x_supports[10], 0)
    n = b.x_supports.size
    ch = b.channels(q, 0 * q, np.tile(b.x_supports, 2), np.repeat([0, 1], n))
    assert ch["foundation_force_vertical"].sum() == pytest.approx(1e5, rel=1e-9)
    assert "sleeper_vertical" in ch and "slab_vertical" not in ch


def test_describe_and_dof_density(ballasted, slab):
    a = build_structure(ballasted, length=60.0, start=-20.0)
    b = build_structure(slab, length=60.0)
    # hand count: rails 2 x 5 DOFs per node every 0.3 m; sleepers 3 DOFs every 0.6 m; slabs 5 DOFs per node every
    # 0.3 m plus one extra node per 9 m slab
    assert a.n_dof == 10 * 201 + 3 * 100 and a.start == -20.0 and a.length == pytest.approx(60.0)
    assert b.length == pytest.approx(63.0) and b.n_dof == 10 * 211 + 7 * 31 * 5
    for ts in (a, b):
        text = ts.describe()
        assert str(ts.n_dof) in text and "Euler-Bernoulli" in text


@pytest.mark.parametrize("rho", [0.0, 0.3, 0.5, 0.9, 1.0])
def test_massless_coordinates_error_decays_by_the_spectral_radius(rho):
    """A coordinate without mass has its displacement fixed by its equation; the generalised-alpha method's
    velocity and acceleration of it follow from the integration formulas (Arnold and Brüls 2007, eqs. 8-10). For
    the errors with the displacement exact, ``h^2 e_a' = -(h e_v + h^2 (1/2 - beta) e_a) / beta`` and
    ``h e_v' = h e_v + h^2 ((1 - gamma) e_a + gamma e_a')``: hand calculation gives the double eigenvalue -rho of
    this recursion with Chung and Hulbert's parameters, so such an error decays by rho a step (why flexible track
    runs at a lower spectral radius than rigid track). Iterated here from a unit error in the acceleration."""
    from vtsim.engine.track_integrator import generalized_alpha_parameters

    _, _, beta, gamma = generalized_alpha_parameters(rho)
    ev, ea = 0.0, 1.0                       # h e_v, h^2 e_a
    norms = []
    for _ in range(40):
        ea_new = -(ev + (0.5 - beta) * ea) / beta
        ev = ev + (1.0 - gamma) * ea + gamma * ea_new
        ea = ea_new
        norms.append(np.hypot(ev, ea))
    if rho == 0.0:
        assert norms[2] < 1e-12
    else:
        # a double eigenvalue: the ratio of successive norms tends to rho (within (k + 1) / k at step k)
        assert norms[-1] / norms[-2] == pytest.approx(rho, rel=0.05)
