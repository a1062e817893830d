"""FaStrip and FaStrip-YAW: Carter's exact 2D solution, CONTACT's FaStrip example, linear theory, saturation,
continuity through |phi'| = 1; the compiled kernels against their wrappers and FASTSIM against a numpy march."""
from functools import lru_cache

import numpy as np
import pytest

from vtsim.contact import ContactInput, ContactModel, Material, creep_coefficients, hertz_from_force, kalker_linear
from vtsim.contact.fastrip import fastrip, fastrip_strips
from vtsim.contact.fastsim import _bound_amplitude, fastsim, fastsim_strips
from vtsim.contact.normal import cell_grid, uniform_strip_normal

STEEL = Material.from_shear(82e9, 0.28)

# Carter's 2D problem (F. W. Carter, "On the action of a locomotive driving wheel", Proc. R. Soc. A 112 (1926)): R = 0.5 m, G = 82 GPa, nu = 0.28, a = 1 mm, mu = 0.3, a'/a = 0.6,
# xi = -mu (a - a')/R = -2.4e-4, Fx/(mu Fn) = 1 - (a'/a)^2 = 0.64.
R, A_HALF, MU, RATIO = 0.5, 1e-3, 0.3, 0.6
P0 = A_HALF * STEEL.G / (2 * R * (1 - STEEL.nu))  # 2D Hertz: a = sqrt(4 R Fn'(1-nu)/(pi G)), p0 = 2 Fn'/(pi a)
XI = -MU * (A_HALF - RATIO * A_HALF) / R


def carter_traction(x):
    """Carter's traction (Carter 1926), force on the wheel for xi < 0 (positive)."""
    a, ap = A_HALF, RATIO * A_HALF
    d = a - ap
    q = MU * P0 * np.sqrt(np.clip(1 - x ** 2 / a ** 2, 0, None))
    stick = x >= d - ap
    q_st = q - MU * P0 * (ap / a) * np.sqrt(np.clip(1 - (x - d) ** 2 / ap ** 2, 0, None))
    return np.where(stick, q_st, q)


def strip_case(nx, width=1.0, ny=4):
    n = uniform_strip_normal(A_HALF, P0, width, ny)
    g = cell_grid(n, nx)
    C = creep_coefficients(n.semi_axis_a, n.semi_axis_b, STEEL.nu)
    return n, g, C


def test_carter_case_numbers():
    # hand check of the reference itself: xi = -mu (a - a')/R = -2.4e-4 (Carter 1926)
    assert XI == pytest.approx(-2.4e-4, rel=1e-12)


@pytest.mark.parametrize("yaw_variant", [False, True])
@pytest.mark.parametrize("nx", [4, 16, 64])
def test_fastrip_reproduces_carter_force_2d_limit(nx, yaw_variant):
    n, g, C = strip_case(nx)
    r = fastrip(n, g, np.array([XI]), np.zeros(1), np.zeros(1), MU, STEEL, C, yaw_variant=yaw_variant)
    # exact at any grid: the tractions are closed-form cell averages of Carter's distribution
    assert r["force_x"][0] / (MU * n.normal_force[0]) == pytest.approx(1 - RATIO ** 2, rel=1e-9)


def test_fastrip_reproduces_carter_traction_distribution():
    n, g, C = strip_case(400)
    r = fastrip(n, g, np.array([XI]), np.zeros(1), np.zeros(1), MU, STEEL, C, distributions=True)
    x = g.x[0, 0]
    q = r["traction_x"][0, 0]
    ref = carter_traction(x)
    # cell averages vs point values of Carter: differ by O(dx^2 q'') except in the two cells at the edges of the
    # stick zone and the patch where q has square-root behaviour; compare away from them
    inner = (np.abs(x) < 0.98 * A_HALF) & (np.abs(x - (A_HALF - 2 * RATIO * A_HALF)) > 0.02 * A_HALF)
    np.testing.assert_allclose(q[inner], ref[inner], atol=2e-3 * MU * P0)
    # stick zone at the leading edge, of length 2 a' (Carter)
    stick = r["stick"][0, 0]
    assert stick[-1] and not stick[0]
    assert np.mean(stick) == pytest.approx(RATIO, abs=2.0 / 400)


def test_fastsim_deviation_from_carter_is_stated():
    # FASTSIM on the same 2D strip (L1 = 8a/(3 C11 G) with the 2D C11): Fx/(mu Fn) = 0.710 with the
    # elliptic bound and 0.677 with the parabolic bound against Carter's 0.64 (docs/contact.md)
    n, g, C = strip_case(200)
    fe = fastsim(n, g, np.array([XI]), np.zeros(1), np.zeros(1), MU, STEEL, bound="elliptic", coefficients=C)
    fp = fastsim(n, g, np.array([XI]), np.zeros(1), np.zeros(1), MU, STEEL, bound="parabolic", coefficients=C)
    ratio_e = fe["force_x"][0] / (MU * n.normal_force[0])
    ratio_p = fp["force_x"][0] / (MU * n.normal_force[0])
    assert ratio_e == pytest.approx(0.710, abs=2e-3)
    assert ratio_p == pytest.approx(0.677, abs=2e-3)
    assert ratio_e > 0.64 and ratio_p > 0.64


@pytest.mark.parametrize("normal", ["hertz", "mkp_yaw"])
def test_fastrip_small_creepage_linear_theory(normal):
    # Kalker's linear theory (Kalker, "On the rolling contact of two elastic bodies in the presence of dry
    # friction", thesis, Delft 1967) as the reference at small creepage: FaStrip is built on it
    A, B, Fn = 1.015, 0.4215, 100e3
    P = 3
    hz = hertz_from_force(np.full(P, Fn), A, B, STEEL)
    sy = np.tile(np.linspace(-0.03, 0.03, 301), (P, 1))
    inp = ContactInput(penetration=hz.penetration, curvature_x=np.full(P, A), curvature_y=np.full(P, B),
                       strip_y=sy, strip_gap=B * sy ** 2, strip_radius=np.full_like(sy, 1 / (2 * A)),
                       creepage_x=np.array([1e-7, 0, 0]), creepage_y=np.array([0, 1e-7, 0]),
                       spin=np.array([0, 0, 1e-6]))
    tangs = ["fastrip"] + (["fastrip_yaw"] if normal != "hertz" else [])
    for tang in tangs:
        ps = ContactModel(normal, tang, STEEL, friction=MU).solve(inp)
        fx, fy, _ = kalker_linear(ps.semi_axis_a, ps.semi_axis_b, ps.creepage_x, ps.creepage_y, ps.spin, STEEL)
        # stated errors at the default grid: 0.5 % on Hertz strips, 0.5 % for spin on MKP strips
        assert ps.force_x[0] == pytest.approx(fx[0], rel=6e-3)
        assert ps.force_y[1] == pytest.approx(fy[1], rel=6e-3)
        assert ps.force_y[2] == pytest.approx(fy[2], rel=6e-3)
    if normal == "hertz":
        # FaStrip-YAW on Hertz patches (through the public kernel wrapper): Yang et al. (2022) quote no figure
        # against the exact theory, so Kalker's linear theory (the exact small-creepage limit) is the reference
        m = ContactModel("hertz", "fastrip", STEEL, friction=MU)
        n = m.normal_solution(inp)
        g = cell_grid(n, m.nx)
        C = creep_coefficients(n.semi_axis_a, n.semi_axis_b, STEEL.nu)
        r = fastrip(n, g, inp.creepage_x, inp.creepage_y, inp.spin, MU, STEEL, C, yaw_variant=True)
        fx, fy, _ = kalker_linear(n.semi_axis_a, n.semi_axis_b, inp.creepage_x, inp.creepage_y, inp.spin, STEEL)
        assert r["force_x"][0] == pytest.approx(fx[0], rel=6e-3)
        assert r["force_y"][1] == pytest.approx(fy[1], rel=6e-3)
        assert r["force_y"][2] == pytest.approx(fy[2], rel=6e-3)


@pytest.mark.parametrize("tang", ["fastrip", "fastrip_yaw"])
def test_fastrip_saturates_and_power_nonnegative(tang):
    A, B, Fn = 1.015, 0.4215, 100e3
    P = 4
    hz = hertz_from_force(np.full(P, Fn), A, B, STEEL)
    sy = np.tile(np.linspace(-0.03, 0.03, 301), (P, 1))
    inp = ContactInput(penetration=hz.penetration, curvature_x=np.full(P, A), curvature_y=np.full(P, B),
                       strip_y=sy, strip_gap=B * sy ** 2, strip_radius=np.full_like(sy, 1 / (2 * A)),
                       strip_x0=0.05 * sy, creepage_x=np.array([0.05, 0.0, -0.03, 2e-4]),
                       creepage_y=np.array([0.0, 0.05, 0.04, 1e-4]), spin=np.array([0.0, 0.0, 0.0, 0.2]),
                       speed=np.full(P, 15.0))
    ps = ContactModel("mkp_yaw", tang, STEEL, friction=MU).solve(inp, distributions=True)
    f = np.hypot(ps.force_x, ps.force_y)
    np.testing.assert_allclose(f[:3], MU * ps.normal_force[:3], rtol=1e-9)  # Coulomb limit at full sliding
    assert ps.force_x[0] < 0 and ps.force_y[1] < 0 and ps.force_x[2] > 0 and ps.force_y[2] < 0
    assert np.all(ps.power_density >= 0) and np.all(np.isfinite(ps.power_density))
    assert np.all(np.hypot(ps.traction_x, ps.traction_y) <= MU * ps.pressure * (1 + 1e-9))
    # partial slip case has both zones
    assert ps.stick[3].any() and (~ps.stick[3] & (ps.pressure[3] > 0)).any()


# ------------------------------------------------------------------ CONTACT's FaStrip example
# CONTACT (Vollebregt), examples/fastsim.inp: Hertz patch a = 8 mm, b = 4 mm, Fn = 82 kN, G = 82 GPa, nu = 0.28,
# mu = 0.3, creepages xi = 0, eta = -0.000625, phi = 0.000625 rad/mm; grid 44 x 44 over 1.1 times the patch.
# Curvatures A, B giving these semi-axes: Hertz (Kalker 1990 app. E), checked below.
EX_A, EX_B, EX_FN, EX_ETA, EX_PHI = 0.8464, 2.406, 82e3, -6.25e-4, 0.625
EX_AA, EX_BB = 8e-3, 4e-3


@lru_cache(maxsize=4)
def contact_fastrip_reference(a, b, Fn, xi, eta, phi, mu, G, nu, m):
    """FaStrip as CONTACT states it (src/m_solvpt.f90, ``modif_fastrip``; Sichani, Enblom, Berg 2016), on CONTACT's
    point grid of the example (``m x m`` elements over 1.1 times the ellipse, point values at element centres).

    CONTACT's output for this case is not published with its sources, so the reference is computed here from the
    published algorithm, transcribed line by line: a FASTSIM march per grid row (Kalker 1982, three
    flexibilities, bound mu p at the element centre, the march starting with a full step at the leading element),
    the strip half-length from the extent of the row's elements in contact, the slip length d_j and kappa,
    lambda, lambda' of Sichani et al. (2016) with the global p0 = 1.5 Fn/(pi a b), and the closed form at the
    element centres with x > 2 d_j - a_j. Two statements of the paper replace CONTACT's: in the slip zone the
    traction is mu p in the FASTSIM direction (CONTACT keeps FASTSIM's own traction where FASTSIM sticks), and the
    slip length is the published formula for every phi' (CONTACT's modified FaStrip sets d_j = a_j for
    |phi'| >= 1; this example has |phi'| = 1.0019).
    """
    C = creep_coefficients(np.array([a]), np.array([b]), nu)
    c11, c22, c23 = (float(C[k][0]) for k in ("C11", "C22", "C23"))
    L1, L2, L3 = 8 * a / (3 * c11 * G), 8 * a / (3 * c22 * G), np.pi * a * np.sqrt(a / b) / (4 * c23 * G)
    p0 = 1.5 * Fn / (np.pi * a * b)
    dx, dy = 2.2 * a / m, 2.2 * b / m
    x = -1.1 * a + (np.arange(m) + 0.5) * dx
    ys = -1.1 * b + (np.arange(m) + 0.5) * dy
    xi_p = -G * 4 * (1 - nu) * c11 * xi / (2 * mu * p0 * np.pi ** 2)
    eta_p = -G * 4 * (1 - nu) * c22 * eta / (2 * mu * p0 * np.pi ** 2)
    phi_p = -G * 3 * np.sqrt(a * b) * c23 * phi / (2 * mu * p0 * np.pi)
    fy = mz = 0.0
    for yj in ys:
        pn = p0 * np.sqrt(np.clip(1 - (x / a) ** 2 - (yj / b) ** 2, 0, None))
        inside = pn > 0
        if not inside.any():
            continue
        aa_j = 0.5 * ((x[inside] + 0.5 * dx).max() - (x[inside] - 0.5 * dx).min())
        px, py = np.zeros(m), np.zeros(m)
        qx = qy = 0.0
        for i in range(m - 1, -1, -1):  # rolling direction chi = 0: leading edge at +x
            if inside[i]:
                qx -= (xi / L1 - phi * yj / L3) * dx
                qy -= (eta / L2 + phi * x[i] / L3) * dx
                t = np.hypot(qx, qy)
                if t > mu * pn[i]:
                    qx, qy = qx * mu * pn[i] / t, qy * mu * pn[i] / t
                px[i], py[i] = qx, qy
        X = xi_p - phi_p * yj / a
        dd = (np.sqrt(eta_p ** 2 + (1 - phi_p ** 2) * X ** 2) + eta_p * phi_p) / (1 - phi_p ** 2) * a / (1 - nu)
        D = np.sqrt(max(1e-20, X ** 2 + (eta_p + phi_p * dd / a) ** 2))
        kap, lam = X / D, (eta_p + phi_p * dd / a) / D
        adh = inside & (x > -aa_j + 2 * dd)
        t = np.hypot(px, py)
        slip = inside & ~adh & (t > 0)
        px[slip], py[slip] = px[slip] * mu * pn[slip] / t[slip], py[slip] * mu * pn[slip] / t[slip]
        sq_c = np.sqrt(np.clip(aa_j ** 2 - x ** 2, 0, None))
        sq_a = np.sqrt(np.clip((aa_j - dd) ** 2 - (x - dd) ** 2, 0, None))
        px[adh] = (mu * p0 * kap * (sq_c - sq_a) / a)[adh]
        py[adh] = (mu * p0 * (lam * sq_c - (lam - phi_p) * sq_a) / a)[adh]
        fy += py.sum() * dx * dy
        mz += (x * py - yj * px).sum() * dx * dy
    return fy, mz, phi_p


def example_input(spin):
    spin = np.atleast_1d(np.asarray(spin, dtype=float))
    n = spin.shape[0]
    hz = hertz_from_force(np.array([EX_FN]), EX_A, EX_B, STEEL)
    return ContactInput(penetration=np.full(n, hz.penetration[0]), curvature_x=np.full(n, EX_A),
                        curvature_y=np.full(n, EX_B), creepage_x=np.zeros(n), creepage_y=np.full(n, EX_ETA),
                        spin=spin)


def test_contact_example_semi_axes():
    # the curvatures reproduce the example's a = 8 mm, b = 4 mm (Hertz, Kalker 1990 app. E)
    hz = hertz_from_force(np.array([EX_FN]), EX_A, EX_B, STEEL)
    assert hz.semi_axis_a[0] == pytest.approx(EX_AA, rel=1e-4)
    assert hz.semi_axis_b[0] == pytest.approx(EX_BB, rel=1e-4)


@pytest.mark.parametrize("yaw_variant", [False, True])
@pytest.mark.parametrize("n_grid,tol", [(16, 0.03), (64, 0.01)])
def test_fastrip_contact_example(n_grid, tol, yaw_variant):
    # reference: the published FaStrip on CONTACT's grid refined 8 times (352 x 352 elements; 44 x 44 gives
    # Fy = -15.73 kN, Mz = -48.6 N m, 352 x 352 Fy = -15.85 kN, Mz = -47.5 N m); measured at 16 x 16: +1.2 % in Fy,
    # -1.3 % in Mz; at 64 x 64: +0.5 %, -0.7 % (docs/contact.md)
    fy_ref, mz_ref, phi_p = contact_fastrip_reference(EX_AA, EX_BB, EX_FN, 0.0, EX_ETA, EX_PHI, MU, STEEL.G,
                                                      STEEL.nu, 352)
    assert abs(phi_p) == pytest.approx(1.0019, abs=1e-4)  # the example sits just beyond |phi'| = 1
    inp = example_input(EX_PHI)
    m = ContactModel("hertz", "fastrip", STEEL, friction=MU, nx=n_grid, ny=n_grid)
    n = m.normal_solution(inp)
    C = creep_coefficients(n.semi_axis_a, n.semi_axis_b, STEEL.nu)
    r = fastrip(n, cell_grid(n, n_grid), inp.creepage_x, inp.creepage_y, inp.spin, MU, STEEL, C,
                yaw_variant=yaw_variant)
    assert r["force_y"][0] == pytest.approx(fy_ref, rel=tol)
    assert r["spin_moment"][0] == pytest.approx(mz_ref, rel=tol)
    assert abs(r["force_x"][0]) < 1e-9 * abs(fy_ref)  # xi = 0 and a patch symmetric in y


def test_fastrip_continuous_through_unit_normalised_spin():
    # 200 spins from 0.9 to 1.1 of the one with |phi'| = 1 (phi' of Sichani et al. 2016 is linear in phi): the
    # force and moment are smooth functions of the spin, so no step may stand out against the typical one
    _, _, phi_p = contact_fastrip_reference(EX_AA, EX_BB, EX_FN, 0.0, EX_ETA, EX_PHI, MU, STEEL.G, STEEL.nu, 44)
    spins = np.linspace(0.9, 1.1, 200) * EX_PHI / abs(phi_p)
    ps = ContactModel("hertz", "fastrip", STEEL, friction=MU).solve(example_input(spins))
    for v in (ps.force_y, ps.spin_moment):
        steps = np.abs(np.diff(v))
        assert steps.max() < 3.0 * np.median(steps)
    assert np.all(np.diff(-ps.force_y) > 0)  # |Fy| grows with the spin here (eta and phi add up)


# ------------------------------------------------------------------ kernels against wrappers, FASTSIM reference
def fastsim_numpy_reference(normal, grid, xi, eta, phi, mu, material, bound, C):
    """Kalker's FASTSIM march (Kalker 1982), vectorised over patches and strips in numpy:
    the independent check of the compiled kernel (same discretisation: half a step from the leading edge to
    the first cell centre, then whole cells, spin term at the step midpoint)."""
    a, b, G = normal.semi_axis_a, normal.semi_axis_b, material.G
    L1, L2 = 8 * a / (3 * C["C11"] * G), 8 * a / (3 * C["C22"] * G)
    L3 = np.pi * a * np.sqrt(a / b) / (4 * C["C23"] * G)
    amp, kind = _bound_amplitude(normal, bound)
    shape = grid.shape_ell if kind == "ell" else grid.shape_par
    x0 = normal.x0 if normal.x0 is not None else np.zeros_like(normal.y)
    half, y = normal.half_length, normal.y
    P, ny, nx = grid.pressure.shape
    mu = np.broadcast_to(mu, (P, ny, nx))
    tr = np.zeros((P, ny, nx), dtype=complex)
    prev = np.zeros((P, ny), dtype=complex)
    for i in range(nx - 1, -1, -1):
        h = grid.h_fac[i] * half * (2.0 / nx)
        xm = grid.t_mid[i] * half + x0
        q = prev - ((xi / L1)[:, None] - (phi / L3)[:, None] * y + 1j * ((eta / L2)[:, None] + (phi / L3)[:, None] * xm)) * h
        gb = shape[i] * amp * mu[:, :, i]
        with np.errstate(divide="ignore", invalid="ignore"):
            fac = np.fmin(gb / np.abs(q), 1.0)
        prev = q * fac
        tr[:, :, i] = prev
    area = (half * (2.0 / nx) * normal.dy[:, None])[:, :, None]
    xc = grid.t * half[:, :, None] + x0[:, :, None]
    return ((tr.real * area).sum(axis=(1, 2)), (tr.imag * area).sum(axis=(1, 2)),
            ((xc * tr.imag - y[:, :, None] * tr.real) * area).sum(axis=(1, 2)))


def yawed_patches():
    A, B, Fn, P = 1.015, 0.4215, 100e3, 4
    hz = hertz_from_force(np.full(P, Fn), A, B, STEEL)
    sy = np.tile(np.linspace(-0.03, 0.03, 301), (P, 1))
    return ContactInput(penetration=hz.penetration, curvature_x=np.full(P, A), curvature_y=np.full(P, B),
                        strip_y=sy, strip_gap=B * sy ** 2, strip_radius=np.full_like(sy, 1 / (2 * A)),
                        strip_x0=0.05 * sy, creepage_x=np.array([1e-4, 1e-3, -2e-3, 0.0]),
                        creepage_y=np.array([0.0, 5e-4, 1e-3, 0.0]), spin=np.array([0.0, 0.3, -1.0, 2.0]))


@pytest.mark.parametrize("normal_model", ["hertz", "mkp_yaw"])
@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
def test_fastsim_kernel_matches_numpy_march(normal_model, bound):
    inp = yawed_patches()
    m = ContactModel(normal_model, "fastsim", STEEL, friction=MU)
    n = m.normal_solution(inp)
    g = cell_grid(n, m.nx)
    C = creep_coefficients(n.semi_axis_a, n.semi_axis_b, STEEL.nu)
    mu = 0.2 + 0.2 * np.random.default_rng(3).random(g.pressure.shape)
    r = fastsim(n, g, inp.creepage_x, inp.creepage_y, inp.spin, mu, STEEL, bound=bound, coefficients=C)
    ref = fastsim_numpy_reference(n, g, inp.creepage_x, inp.creepage_y, inp.spin, mu, STEEL, bound, C)
    for got, want in zip((r["force_x"], r["force_y"], r["spin_moment"]), ref):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


@pytest.mark.parametrize("normal_model", ["hertz", "mkp_yaw"])
def test_kernels_match_public_wrappers(normal_model):
    # the wrappers are loops over patches: one direct kernel call per patch gives the same numbers and grids
    inp = yawed_patches()
    m = ContactModel(normal_model, "fastrip", STEEL, friction=MU)
    n = m.normal_solution(inp)
    g = cell_grid(n, m.nx)
    C = creep_coefficients(n.semi_axis_a, n.semi_axis_b, STEEL.nu)
    P, ny, nx = g.pressure.shape
    mu = np.full((P, ny, nx), MU)
    x0 = n.x0 if n.x0 is not None else np.zeros_like(n.y)
    rs = fastsim(n, g, inp.creepage_x, inp.creepage_y, inp.spin, mu, STEEL, bound="elliptic", coefficients=C,
                 distributions=True)
    rr = fastrip(n, g, inp.creepage_x, inp.creepage_y, inp.spin, mu, STEEL, C, distributions=True)
    for k in range(P):
        o = np.zeros((5, ny, nx))
        f = fastsim_strips(n.semi_axis_a[k], n.semi_axis_b[k], inp.creepage_x[k], inp.creepage_y[k], inp.spin[k],
                           STEEL.G, C["C11"][k], C["C22"][k], C["C23"][k], n.y[k], x0[k], n.half_length[k],
                           n.amplitude[k], n.dy[k], g.shape_ell, mu[k], g.t, g.t_mid, g.h_fac, o[0], o[1], o[2],
                           o[3], o[4], True)
        np.testing.assert_allclose(f, (rs["force_x"][k], rs["force_y"][k], rs["spin_moment"][k]), rtol=1e-14)
        np.testing.assert_array_equal(o[0], rs["traction_x"][k])
        np.testing.assert_array_equal(o[4] > 0.5, rs["stick"][k])
        # forces only (the element's evaluations): the same march vectorised over the strips, summed per strip
        # first; it writes no cell and differs by the order of the summation only
        blank = np.zeros((5, ny, nx))
        f_only = fastsim_strips(n.semi_axis_a[k], n.semi_axis_b[k], inp.creepage_x[k], inp.creepage_y[k],
                                inp.spin[k], STEEL.G, C["C11"][k], C["C22"][k], C["C23"][k], n.y[k], x0[k],
                                n.half_length[k], n.amplitude[k], n.dy[k], g.shape_ell, mu[k], g.t, g.t_mid, g.h_fac,
                                blank[0], blank[1], blank[2], blank[3], blank[4], False)
        np.testing.assert_allclose(f_only, f, rtol=1e-13, atol=1e-13 * np.max(np.abs(f)))
        assert not blank.any()
        o = np.zeros((5, ny, nx))
        f = fastrip_strips(n.semi_axis_a[k], n.semi_axis_b[k], inp.creepage_x[k], inp.creepage_y[k], inp.spin[k],
                           STEEL.G, STEEL.nu, C["C11"][k], C["C22"][k], C["C23"][k], n.y[k], x0[k], n.half_length[k],
                           n.amplitude[k], n.dy[k], mu[k], False, g.edges, g.t, g.t_mid, g.h_fac, g.shape_ell, o[0],
                           o[1], o[2], o[3], o[4], np.zeros((4, ny, nx)), True)
        np.testing.assert_allclose(f, (rr["force_x"][k], rr["force_y"][k], rr["spin_moment"][k]), rtol=1e-14)
        np.testing.assert_array_equal(o[1], rr["traction_y"][k])
        np.testing.assert_array_equal(o[3], rr["slip_y"][k])
        # forces only (the element's evaluations): the same sums in the same order, the slips not written
        blank = np.zeros((5, ny, nx))
        f_only = fastrip_strips(n.semi_axis_a[k], n.semi_axis_b[k], inp.creepage_x[k], inp.creepage_y[k],
                                inp.spin[k], STEEL.G, STEEL.nu, C["C11"][k], C["C22"][k], C["C23"][k], n.y[k], x0[k],
                                n.half_length[k], n.amplitude[k], n.dy[k], mu[k], False, g.edges, g.t, g.t_mid,
                                g.h_fac, g.shape_ell, blank[0], blank[1], blank[2], blank[3], blank[4],
                                np.zeros((4, ny, nx)), False)
        assert f_only == f
        assert not blank[2:4].any()
    # FaStrip-YAW is the same computation (module docstring of vtsim.contact.fastrip)
    ry = fastrip(n, g, inp.creepage_x, inp.creepage_y, inp.spin, mu, STEEL, C, yaw_variant=True)
    np.testing.assert_array_equal(ry["force_y"], rr["force_y"])
