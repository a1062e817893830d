"""Contact tables (vtsim.geometry.table.ContactTable) against the direct trace-line computation."""
import numpy as np
import pytest

from vtsim.geometry.table import ContactTable

from _geometry_cases import s1002_uic60_pair


@pytest.fixture(scope="module")
def pair():
    return s1002_uic60_pair()


@pytest.fixture(scope="module")
def table(pair):
    return pair.build_table((-0.012, 0.012), 97, (-0.02, 0.02), 9)


def test_table_reproduces_nodes(pair, table):
    i = np.array([0, 10, 48, 60, 96])
    j = np.array([0, 4, 8, 2, 5])
    dy, yaw = table.dy[i], table.yaw[j]
    a = pair.contact_points(dy, 0.0, 0.0, yaw)
    b = table.contact_points(dy, 0.0, 0.0, yaw)
    assert np.array_equal(a.active, b.active)
    for name in ("gap", "y_rail", "rolling_radius", "contact_angle", "x_shift", "strip_gap", "strip_x0"):
        assert np.allclose(getattr(a, name), getattr(b, name), atol=1e-12), name


def test_interpolation_error_within_linear_bound(pair):
    # Bilinear interpolation error bound (tensor-product linear interpolation):
    #   |f - I f| <= h_dy^2/8 max|f_dydy| + h_yaw^2/8 max|f_yawyaw|,
    # with the second derivatives estimated from second differences of the direct computation on a 4x finer grid.
    # Region dy in [-7, -1] mm, |yaw| <= 10 mrad: S1002 on UIC60 1:40 has no contact jump there, so the bound
    # applies (measured error / bound: 0.61..0.95; a jump would break the premise, not the code).
    n_dy, n_yaw = 25, 5
    tab = pair.build_table((-0.007, -0.001), n_dy, (-0.01, 0.01), n_yaw)
    hdy, hyaw = 0.006 / (n_dy - 1), 0.02 / (n_yaw - 1)
    fy = np.linspace(-0.007, -0.001, 4 * (n_dy - 1) + 1)
    fw = np.linspace(-0.01, 0.01, 4 * (n_yaw - 1) + 1)
    D, Y = np.meshgrid(fy, fw, indexing="ij")
    fine = pair.contact_points(D.ravel(), 0.0, 0.0, Y.ravel(), strips=False)
    rng = np.random.default_rng(3)
    dy, yaw = rng.uniform(-0.007, -0.001, 300), rng.uniform(-0.01, 0.01, 300)
    a = pair.contact_points(dy, 0.0, 0.0, yaw, strips=False)
    b = tab.contact_points(dy, 0.0, 0.0, yaw, strips=False)
    assert a.active[:, 0].all() and b.active[:, 0].all()
    for name in ("gap", "rolling_radius", "y_rail", "contact_angle", "x_shift"):
        F = getattr(fine, name)[:, 0].reshape(D.shape)
        f2y = np.abs(np.diff(F, 2, axis=0)).max() / (hdy / 4) ** 2
        f2w = np.abs(np.diff(F, 2, axis=1)).max() / (hyaw / 4) ** 2
        bound = hdy**2 / 8 * f2y + hyaw**2 / 8 * f2w
        err = np.abs(getattr(a, name)[:, 0] - getattr(b, name)[:, 0]).max()
        assert err <= 1.5 * bound + 1e-13, (name, err, bound)


def test_dz_correction_is_exact(pair, table):
    # gap(dz) = gap(0) + dz cos(delta) holds for the direct computation (Yang et al. 2022 eq. 8), so the table's dz
    # correction adds no error: table - direct is the same at dz = 0 and dz = 0.3 mm.
    rng = np.random.default_rng(5)
    dy, yaw = rng.uniform(-0.008, 0.008, 50), rng.uniform(-0.015, 0.015, 50)
    # Direct and table apply the same exact relation, each with its own contact angle.
    ta, tb = table.contact_points(dy, 0.0, 0.0, yaw), table.contact_points(dy, 3e-4, 0.0, yaw)
    da, db = pair.contact_points(dy, 0.0, 0.0, yaw), pair.contact_points(dy, 3e-4, 0.0, yaw)
    m = da.active & ta.active
    assert np.allclose(db.gap[m] - da.gap[m], 3e-4 * np.cos(da.contact_angle[m]), atol=1e-12)
    assert np.allclose(tb.gap[m] - ta.gap[m], 3e-4 * np.cos(ta.contact_angle[m]), atol=1e-15)
    assert np.allclose(tb.y_rail[m], ta.y_rail[m], atol=0)


def test_rail_roll_handled_exactly_on_nodes(pair):
    # Rail roll is a change of frame: with a roll axis in the table, a wheel rolled with its rail by phi_r and
    # placed on the rotated node reproduces the direct computation.
    tab = pair.build_table((-0.006, 0.006), 49, (0.0, 0.0), 1, roll_range=(-0.004, 0.004), n_roll=5)
    phi = 0.002
    dy0 = tab.dy[[5, 20, 40]]
    wy = pair.wheel_offset + dy0
    wz = pair.nominal_height
    dy = wy * np.cos(phi) - wz * np.sin(phi) - pair.wheel_offset
    dz = wy * np.sin(phi) + wz * np.cos(phi) - pair.nominal_height
    a = pair.contact_points(dy, dz, phi + 0.002, 0.0, rail_roll=phi)
    b = tab.contact_points(dy, dz, phi + 0.002, 0.0, rail_roll=phi)
    m = a.active & b.active
    assert m[:, 0].all()
    for name in ("gap", "y_rail", "contact_angle"):
        assert np.allclose(getattr(a, name)[m], getattr(b, name)[m], atol=1e-9), name


def test_roll_slices_remove_most_of_the_first_order_roll_error(pair):
    # A roll phi relative to the rail is taken to first order from a roll node (module docstring); the contact's
    # position, angle and radius then err like c |phi - phi_node| (the point does not move along the profile).
    # From roll 0 that is c |phi|; with slices h = 5 mrad apart and the nearer one read within h / 4 of its node
    # it is c |phi - phi_j|: at 4 and 6 mrad 1/4 and 1/6 of it (nodes 5 mrad), at 8 mrad about (0.9 x 2 - 0.1 x 3)
    # / 8 = 0.19 (the ramp at 0.104 towards the 5 mrad slice). Asserted: 0.3 of the first-order error for the
    # median error over tread and flange positions (the cells where the contact jumps along dy err alike in both
    # tables and are left to the median); the exact trace line is the reference. Each wheel is lowered onto the
    # rail (its deepest contact at zero gap) and compared at its deepest contact, which every table must find.
    sliced = pair.build_table((-0.016, 0.016), 129, (-0.01, 0.01), 6, roll_range=(-0.01, 0.015), n_roll=6)
    plain = pair.build_table((-0.016, 0.016), 129, (-0.01, 0.01), 6)
    dy = np.linspace(-0.008, 0.008, 65)
    yaw = 0.004
    rows = np.arange(dy.size)
    for phi in (0.004, 0.006, 0.008):
        lifted = pair.contact_points(dy, 0.0, phi, yaw)
        k0 = np.argmin(lifted.gap, axis=1)
        dz = -lifted.gap[rows, k0] / np.cos(lifted.contact_angle[rows, k0])
        exact = pair.contact_points(dy, dz, phi, yaw)
        a, b = sliced.contact_points(dy, dz, phi, yaw), plain.contact_points(dy, dz, phi, yaw)
        ke, ka, kb = (np.argmin(c.gap, axis=1) for c in (exact, a, b))
        assert exact.active[rows, ke].all() and a.active[rows, ka].all() and b.active[rows, kb].all()
        for name in ("contact_angle", "y_wheel", "rolling_radius"):
            e = getattr(exact, name)[rows, ke]
            err_sliced = np.median(np.abs(getattr(a, name)[rows, ka] - e))
            err_plain = np.median(np.abs(getattr(b, name)[rows, kb] - e))
            assert err_sliced < 0.3 * err_plain, (phi, name, err_sliced, err_plain)


def test_first_order_roll_error_is_second_order(pair):
    # Without a roll axis, roll is corrected to first order: the gap error must fall like phi^2 (halving phi
    # divides it by ~4). Flange contact (non-conformal, no jump nearby), with the wheel lifted by dz so that it
    # just touches at phi = 0: the neglected terms are O(phi^2) and O(gap * phi) (gap = sep cos(delta) and delta
    # moves with the roll), so a touching contact isolates the O(phi^2) part. The table is read at dy + phi r0:
    # that is put on a node so that only the roll correction is measured.
    tab = pair.build_table((0.0060, 0.0090), 61, (0.0, 0.0), 1)
    c0 = pair.contact_points(tab.dy[36], 0.0, 0.0, 0.0)
    dz = -c0.gap[0, 1] / np.cos(c0.contact_angle[0, 1])
    errs = []
    for phi in (4e-3, 2e-3, 1e-3):
        dy = tab.dy[36] - phi * tab.nominal_radius
        a = pair.contact_points(dy, dz, phi, 0.0)
        b = tab.contact_points(dy, dz, phi, 0.0)
        assert a.active[0, 1] and b.active[0, 1]
        errs.append(abs(a.gap[0, 1] - b.gap[0, 1]))
    r1, r2 = errs[0] / errs[1], errs[1] / errs[2]
    assert 3.5 < r1 < 4.5 and 3.5 < r2 < 4.5, errs
    assert errs[0] < 2e-6  # 4 mrad: 1.2 um


def test_save_load_roundtrip(table, tmp_path):
    path = tmp_path / "t.npz"
    table.save(path)
    t2 = ContactTable.load(path)
    dy = np.array([-0.003, 0.0011, 0.0067])
    a = table.contact_points(dy, 1e-5, 0.001, 0.004)
    b = t2.contact_points(dy, 1e-5, 0.001, 0.004)
    for name in ("gap", "y_rail", "strip_gap", "normal"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    bad = tmp_path / "bad.npz"
    np.savez(bad, x=np.zeros(3))
    with pytest.raises(ValueError, match="not a vtsim contact table"):
        ContactTable.load(bad)


def test_out_of_range_raises(table):
    with pytest.raises(ValueError, match="dy=0.02"):
        table.contact_points(0.02)
    with pytest.raises(ValueError, match="yaw"):
        table.contact_points(0.0, yaw=0.05)
    with pytest.raises(ValueError, match="finite"):
        table.contact_points(np.nan)
    with pytest.raises(ValueError, match="dz has 2 values"):
        table.contact_points(np.zeros(3), dz=np.zeros(2))


def test_bad_grid_raises(pair):
    with pytest.raises(ValueError, match="dy_range"):
        pair.build_table((0.01, -0.01), 5, (0.0, 0.0), 1)
    with pytest.raises(ValueError, match="n_yaw"):
        pair.build_table((-0.01, 0.01), 5, (0.0, 0.01), 0)
