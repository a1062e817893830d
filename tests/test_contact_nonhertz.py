"""Kik-Piotrowski and MKP-YAW normal contact against Hertz, the yaw shift, and the inverse."""
import numpy as np
import pytest

from vtsim.contact import ContactInput, ContactModel, Material, hertz_from_force

STEEL = Material.from_shear(82e9, 0.28)


def quadratic_input(A, B, Fn, x0_slope=0.0, m=601, half_width=0.03):
    """Separation h = B y^2 across strips, wheel radius R = 1/(2A) (so the front edge is sqrt(g/A))."""
    Fn = np.atleast_1d(Fn).astype(float)
    P = Fn.shape[0]
    hz = hertz_from_force(Fn, A, B, STEEL)
    sy = np.tile(np.linspace(-half_width, half_width, m), (P, 1))
    inp = ContactInput(penetration=hz.penetration, strip_y=sy, strip_gap=B * sy ** 2,
                       strip_radius=np.full_like(sy, 1 / (2 * A)), strip_x0=x0_slope * sy,
                       creepage_x=np.zeros(P))
    return inp, hz


# Stated agreement with Hertz at the same penetration, default grid (16 x 16), epsilon = 0.55
# (docs/contact.md): load within 5.5 %, peak pressure within 7 %, equivalent semi-axes within 16 %
# (the interpenetration region has the axis ratio sqrt(B/A), not Hertz's).
@pytest.mark.parametrize("A,B", [(1.015, 0.4215), (1.0, 1.0), (0.8464, 2.406)])
@pytest.mark.parametrize("name", ["kik_piotrowski", "mkp_yaw"])
def test_quadratic_field_close_to_hertz(name, A, B):
    # reference: Hertz (Kalker 1990, App. E) with the same curvatures and penetration
    inp, hz = quadratic_input(A, B, 80e3)
    ns = ContactModel(name, "fastsim", STEEL).normal_solution(inp)
    assert ns.normal_force[0] == pytest.approx(hz.normal_force[0], rel=0.055)
    assert ns.peak_pressure[0] == pytest.approx(hz.peak_pressure[0], rel=0.07)
    assert ns.semi_axis_a[0] == pytest.approx(hz.semi_axis_a[0], rel=0.16)
    assert ns.semi_axis_b[0] == pytest.approx(hz.semi_axis_b[0], rel=0.16)


def test_circle_patch_radius_closed_form():
    # closed form: with h = A r^2 the virtual-penetration patch has radius sqrt(eps delta / A), and the
    # Hertz radius is sqrt(delta/(2A)), so the ratio is sqrt(2 eps) = sqrt(1.1) for eps = 0.55
    inp, hz = quadratic_input(1.0, 1.0, 50e3)
    ns = ContactModel("mkp_yaw", "fastsim", STEEL).normal_solution(inp)
    width = ns.meta["y_hi"][0] - ns.meta["y_lo"][0]
    assert width / (2 * hz.semi_axis_b[0]) == pytest.approx(np.sqrt(1.1), rel=1e-4)
    assert ns.half_length.max() / hz.semi_axis_a[0] == pytest.approx(np.sqrt(1.1), rel=2e-3)


def test_yaw_shifts_strips_as_yang2022_fig5():
    # Yang et al. (2022), eqs. 9-11 and Fig. 5: leading/rear edges x0(y) +- a(y), pressure centred on x0(y) on every
    # strip
    slope = 0.3
    inp0, hz = quadratic_input(1.015, 0.4215, 80e3)
    inp1, _ = quadratic_input(1.015, 0.4215, 80e3, x0_slope=slope)
    n0 = ContactModel("mkp_yaw", "fastrip_yaw", STEEL).normal_solution(inp0)
    n1 = ContactModel("mkp_yaw", "fastrip_yaw", STEEL).normal_solution(inp1)
    np.testing.assert_allclose(n1.x0, slope * n1.y, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(n1.half_length, n0.half_length, rtol=1e-12)  # same strip lengths
    ps = ContactModel("mkp_yaw", "fastrip_yaw", STEEL, friction=0.3).solve(inp1, distributions=True)
    w = ps.pressure * ps.area
    centroid = np.sum(w * ps.x, axis=2) / np.sum(w, axis=2)
    np.testing.assert_allclose(centroid[0], slope * n1.y[0], atol=1e-9)
    # the patch is skewed: the front edge moves forward on the y > 0 side and back on the y < 0 side
    front = n1.x0 + n1.half_length
    assert front[0, -1] > front[0, 0] + 1e-3
    # and longer overall, while the load changes only through the influence integrals (a few per cent)
    assert n1.semi_axis_a[0] > n0.semi_axis_a[0]
    assert n1.normal_force[0] == pytest.approx(n0.normal_force[0], rel=0.05)
    # Kik-Piotrowski has no yaw term: it ignores strip_x0
    k0 = ContactModel("kik_piotrowski", "fastsim", STEEL).normal_solution(inp0)
    k1 = ContactModel("kik_piotrowski", "fastsim", STEEL).normal_solution(inp1)
    np.testing.assert_allclose(k1.normal_force, k0.normal_force, rtol=1e-12)


@pytest.mark.parametrize("name", ["hertz", "kik_piotrowski", "mkp_yaw"])
def test_penetration_for_force_inverts_the_normal_model(name):
    inp, hz = quadratic_input(1.015, 0.4215, np.array([100e3, 40e3, 5e3]))
    inp.curvature_x = np.full(3, 1.015)
    inp.curvature_y = np.full(3, 0.4215)
    cm = ContactModel(name, "polach", STEEL)
    F = np.array([90e3, 30e3, 0.0])
    d = cm.penetration_for_force(inp, F)
    inp.penetration = d
    ns = cm.normal_solution(inp)
    np.testing.assert_allclose(ns.normal_force[:2], F[:2], rtol=1e-8)
    assert d[2] == 0 and ns.normal_force[2] == 0


def test_pressure_sums_to_load_and_separation_positive():
    inp, hz = quadratic_input(1.015, 0.4215, np.array([80e3, 1e3]))
    for name in ("kik_piotrowski", "mkp_yaw"):
        ps = ContactModel(name, "fastsim", STEEL).solve(inp, distributions=True)
        np.testing.assert_allclose(np.sum(ps.pressure * ps.area, axis=(1, 2)), ps.normal_force, rtol=1e-12)
        assert np.all(ps.pressure >= 0)


def test_no_contact_strips_give_empty_patch():
    inp, hz = quadratic_input(1.015, 0.4215, np.array([80e3, 80e3]))
    inp.penetration = np.array([inp.penetration[0], -1e-5])
    ps = ContactModel("mkp_yaw", "fastrip_yaw", STEEL).solve(inp, distributions=True)
    assert ps.normal_force[1] == 0 and ps.force_x[1] == 0
    assert np.all(np.isfinite(ps.pressure)) and np.all(np.isfinite(ps.traction_x))


def test_missing_strips_raise():
    inp = ContactInput(penetration=np.array([1e-4]))
    with pytest.raises(ValueError, match="strip_y"):
        ContactModel("mkp_yaw", "fastrip_yaw", STEEL).solve(inp)


def test_absolute_strip_gap_convention_of_geometry():
    # vtsim.geometry.ContactPoints gives the absolute separation (= gap = -penetration at the contact strip);
    # the result must equal that of gaps relative to the contact point
    inp, hz = quadratic_input(1.015, 0.4215, np.array([80e3, 20e3]))
    rel = ContactModel("mkp_yaw", "fastrip_yaw", STEEL).solve(inp)
    inp.strip_gap = inp.strip_gap - inp.penetration[:, None]
    ab = ContactModel("mkp_yaw", "fastrip_yaw", STEEL).solve(inp)
    np.testing.assert_allclose(ab.normal_force, rel.normal_force, rtol=1e-12)


def _exact_influence(y_t, x0_t, y, dy, xe, weight, a_j):
    """Influence sums with the closed-form integral of 1/r over every cell rectangle (numpy, no far-field rule):
    int int dx dy / r over [0, u] x [0, v] is H(u, v) = u asinh(v/u) + v asinh(u/v)."""
    def H(u, v):
        uu = np.where(u > 0, u, 1.0)
        vv = np.where(v > 0, v, 1.0)
        return np.where(u > 0, u * np.arcsinh(v / uu), 0.0) + np.where(v > 0, v * np.arcsinh(u / vv), 0.0)

    def Q(X, Y):
        return np.sign(X) * np.sign(Y) * H(np.abs(X), np.abs(Y))

    I = np.zeros(len(y_t))
    for i in range(len(y_t)):
        X = xe - x0_t[i]
        Yt = (y - y_t[i] + 0.5 * dy)[:, None]
        W = np.diff(Q(X, Yt) - Q(X, Yt - dy), axis=1)
        I[i] = np.sum(np.where(a_j[:, None] > 0, W * weight, 0.0))
    return I


@pytest.mark.parametrize("nx", [20, 15])
def test_influence_sums_match_the_exact_cell_integrals(nx):
    # The MKP-YAW influence sums take the exact 1/r cell integrals near each target and the cell average of the
    # fourth-order Taylor expansion of 1/r farther out (error about (h/r)^6/448 of a cell's integral, 2e-4 at the
    # boundary of 1.5 cell sizes); against the exact integral of every cell (closed form above) they agree within
    # 1e-5 on patches of length/width 0.2-5 with yaw-shifted strips and empty strips (odd nx puts a cell centre on
    # each target). Measured: 8.0e-6 (the second-order midpoint rule beyond 3 cell sizes gave 1.6e-5).
    from vtsim.contact.kik_piotrowski import strip_influence, work_size
    from vtsim.contact.normal import grid_constants

    rng = np.random.default_rng(7)
    ny = 20
    edges, _, shape_ell, *_ = grid_constants(nx)
    nf, ni, nk = work_size(nx, ny)
    worst = 0.0
    for _ in range(60):
        W = rng.uniform(1e-3, 2e-2)
        L = W * rng.uniform(0.2, 5.0)
        y = -W / 2 + W * (np.arange(ny) + 0.5) / ny
        a_j = 0.5 * L * np.sqrt(np.clip(1 - (2 * y / W) ** 2, 0, None)) ** rng.uniform(0.3, 1.5)
        a_j[rng.random(ny) < 0.05] = 0.0
        x0 = rng.uniform(-0.3, 0.3) * L * (2 * y / W) ** 2
        xe = x0[:, None] + a_j[:, None] * edges[None, :]
        weight = a_j[:, None] * shape_ell[None, :]
        I = np.zeros(ny)
        strip_influence(ny, y, x0, y, W / ny, xe, weight, a_j, np.empty(nf), np.empty(ni, dtype=np.int64),
                        np.empty(nk), I)
        ref = _exact_influence(y, x0, y, W / ny, xe, weight, a_j)
        ok = ref > 0
        assert np.all(np.isfinite(I))
        worst = max(worst, float(np.max(np.abs(I[ok] - ref[ok]) / ref[ok])))
    assert worst < 1e-5
