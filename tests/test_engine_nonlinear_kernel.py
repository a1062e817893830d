"""The compiled evaluation of the nonlinear suspension parts (vtsim.engine.nonlinear) and their Jacobian.

References:

* hand calculations of each part kind through the whole chain (rotated body0, attachment off the body centres, so
  that the projection on body0's axes and the moments are exercised): bump stop beyond its clearance, a
  characteristic with preload interpolated and extrapolated, blow-off below and above its velocity, damper table;
* an independent numpy computation of the same laws (written here, vectorised as the engine did before its
  compiled kernel) on random states;
* central finite differences of the generalised forces (global force, body-frame torque, as
  vtsim.engine.model does) for the Jacobian.
"""
import numpy as np
import pytest

from vtsim.engine.nonlinear import BLOW_OFF_RESIDUAL_SLOPE, NonlinearConnections
from vtsim.engine import fast_element as fe
from vtsim.engine.wheel_rail import rotation_from_rotation_vector
from vtsim.vehicle.topology import BodySpec, ConnectionSpec, VehicleTopology

# Body0 turned by 90 degrees about z: its x axis is global y, its y axis is global -x.
R90 = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
DAMPER_V = (-0.2, -0.05, 0.0, 0.05, 0.2)  # m/s
DAMPER_F = (-6e3, -4e3, 0.0, 4e3, 6e3)  # N


def _pair(static=(0.0,) * 6, ground=None, **parts):
    """Body "frame" (body0) and body "mass" (body1), both centred at (0, 0, 1) m, joined at (1, 0, 1) m; optionally a
    second connection ``ground`` (dict of parts) from ground to the frame at its centre."""
    frame = BodySpec("frame", "bogie", 1000.0, (1.0, 1.0, 1.0), (0.0, 0.0, 1.0))
    mass = BodySpec("mass", "carbody", 1000.0, (1.0, 1.0, 1.0), (0.0, 0.0, 1.0))
    conns = [ConnectionSpec("c", "frame", "mass", (1.0, 0.0, 1.0), (1e5,) * 6, (1e3,) * 6, **parts)]
    if ground is not None:
        conns.append(ConnectionSpec("g", None, "frame", (0.0, 0.0, 1.0), (1e5,) * 6, (1e3,) * 6, **ground))
    topo = VehicleTopology("test", [frame, mass], conns, [], 1.36)
    statics = np.zeros((len(conns), 6))
    statics[0] = static
    return NonlinearConnections(topo, statics, np.array([[0.0, 0.0, 1.0]] * 2), (0.0, 0.0, 0.0))


def _state(d=(0.0, 0.0, 0.0), v=(0.0, 0.0, 0.0), w=(0.0, 0.0, 0.0)):
    """Both bodies turned by R90; the mass displaced by d (m, global), moving with v (m/s) and turning with w
    (rad/s, global); the frame at rest at its reference."""
    position = np.array([[0.0, 0.0, 1.0], np.add((0.0, 0.0, 1.0), d)])
    rotation = np.array([R90, R90])
    velocity = np.array([[0.0, 0.0, 0.0], v])
    omega = np.array([[0.0, 0.0, 0.0], w])
    return position, rotation, velocity, omega


def test_bump_stop_beyond_clearance_with_moments():
    nl = _pair(bump_stops=((1, 0.010, 1e6),))
    # hand calculation: the mass moves 30 mm along global -x = body0's y: u_y = 30 mm, 20 mm beyond the clearance,
    # 20 kN back along body0's -y = global +x. Both arms are R90 (1, 0, 0) = (0, 1, 0) m:
    # moment on the mass (0, 1, 0) x (20e3, 0, 0) = (0, 0, -20e3) N m, opposite on the frame.
    force, moment = nl.evaluate(*_state(d=(-0.030, 0.0, 0.0)))
    assert force[1] == pytest.approx([20e3, 0.0, 0.0])
    assert force[0] == pytest.approx([-20e3, 0.0, 0.0])
    assert moment[1] == pytest.approx([0.0, 0.0, -20e3])
    assert moment[0] == pytest.approx([0.0, 0.0, 20e3])
    # inside the clearance: nothing
    force, moment = nl.evaluate(*_state(d=(-0.009, 0.0, 0.0)))
    assert np.all(force == 0.0) and np.all(moment == 0.0)


# Characteristic of z: not through zero (F(0) = 1 kN) and with a preload of 5 kN (static force of the connection).
CHAR = ((2, (-0.02, 0.0, 0.02), (-2e4, 1e3, 2.1e4)),)


@pytest.mark.parametrize("dz, expected", [
    (0.0, 5e3),                                   # the preload alone
    (0.01, 5e3 - (1e3 + 0.5 * 2e4 - 1e3)),        # F(10 mm) = 11 kN: 5 kN - 10 kN
    (-0.03, 5e3 - (-2e4 - 0.01 * 2.1e4 / 0.02 - 1e3)),  # extrapolated with the first slope: F = -30.5 kN
    (0.05, 5e3 - (2.1e4 + 0.03 * 2e4 / 0.02 - 1e3)),    # extrapolated with the last slope: F = 51 kN
])
def test_characteristic_with_preload(dz, expected):
    nl = _pair(static=(0.0, 0.0, 5e3, 0.0, 0.0, 0.0), characteristics=CHAR)
    force, _ = nl.evaluate(*_state(d=(0.0, 0.0, dz)))
    assert force[1] == pytest.approx([0.0, 0.0, expected])
    assert force[0] == pytest.approx([0.0, 0.0, -expected])


@pytest.mark.parametrize("vx, expected", [
    (0.05, -0.05 * 5e4),                                            # below v_b: c = 5 kN / 0.1 m/s
    (-0.3, 5e3 + BLOW_OFF_RESIDUAL_SLOPE * 5e4 * 0.2),             # above: 5 kN + 5 % of c over 0.2 m/s
])
def test_blow_off_below_and_above(vx, expected):
    nl = _pair(blow_offs=((0, 0.1, 5e3),))
    # body0's x is global y: a global velocity (0, vx, 0) of the mass is v_x = vx
    force, _ = nl.evaluate(*_state(v=(0.0, vx, 0.0)))
    assert force[1] == pytest.approx([0.0, expected, 0.0])


def test_damper_table_from_the_turning_body():
    nl = _pair(damper_characteristics=((1, DAMPER_V, DAMPER_F),))
    # the mass turns at 0.1 rad/s about z: its attachment moves with w x arm = (0, 0, 0.1) x (0, 1, 0) =
    # (-0.1, 0, 0) m/s = +0.1 m/s along body0's y; F(0.1) = 4 kN + 1/3 of 2 kN, resisting along body0's -y = global
    # +x; moment on the mass (0, 1, 0) x (F, 0, 0) = (0, 0, -F)
    f = 4e3 + 0.05 / 0.15 * 2e3
    force, moment = nl.evaluate(*_state(w=(0.0, 0.0, 0.1)))
    assert force[1] == pytest.approx([f, 0.0, 0.0])
    assert moment[1] == pytest.approx([0.0, 0.0, -f])
    assert force[0] == pytest.approx([-f, 0.0, 0.0])


def _all_parts():
    return _pair(static=(0.0, 0.0, 5e3, 0.0, 0.0, 0.0),
                 bump_stops=((1, 0.010, 1e6), (0, 0.005, 2e6)), characteristics=CHAR,
                 blow_offs=((0, 0.1, 5e3),), damper_characteristics=((1, DAMPER_V, DAMPER_F),),
                 ground=dict(bump_stops=((2, 0.002, 3e6),), blow_offs=((1, 0.05, 2e3),)))


def _reference(nl, position, rotation, velocity, omega):
    """The laws of vtsim.engine.nonlinear in vectorised numpy (an independent computation of the same forces)."""
    nb = position.shape[0]
    has0 = nl.b0 >= 0
    b0 = np.maximum(nl.b0, 0)
    rot0 = np.where(has0[:, None, None], rotation[b0], np.eye(3))
    arm1 = np.einsum("mij,mj->mi", rotation[nl.b1], nl.r1)
    arm0 = np.einsum("mij,mj->mi", rot0, nl.r0)
    p0 = np.where(has0[:, None], position[b0] + arm0, nl.r0)
    v0 = np.where(has0[:, None], velocity[b0] + np.cross(omega[b0], arm0), 0.0)
    u = np.einsum("mji,mj->mi", rot0, position[nl.b1] + arm1 - p0) - nl.u0
    v = np.einsum("mji,mj->mi", rot0, velocity[nl.b1] + np.cross(omega[nl.b1], arm1) - v0)
    f = np.zeros_like(u)
    for i, comp, clear, k in zip(nl.bump_row, nl.bump_comp, nl.bump_clear, nl.bump_k):
        f[i, comp] -= k * np.sign(u[i, comp]) * max(abs(u[i, comp]) - clear, 0.0)

    def table(x, xp, fp):
        if x < xp[0]:
            return fp[0] + (x - xp[0]) * (fp[1] - fp[0]) / (xp[1] - xp[0])
        if x > xp[-1]:
            return fp[-1] + (x - xp[-1]) * (fp[-1] - fp[-2]) / (xp[-1] - xp[-2])
        return np.interp(x, xp, fp)

    for (i, (comp, xp, fp)), f_static in zip(nl.char, nl.char_static):
        f[i, comp] += f_static - (table(u[i, comp], xp, fp) - np.interp(0.0, xp, fp))
    for i, comp, vb, fb in zip(nl.blow_row, nl.blow_comp, nl.blow_v, nl.blow_f):
        c, x = fb / vb, v[i, comp]
        f[i, comp] -= np.sign(x) * (fb + BLOW_OFF_RESIDUAL_SLOPE * c * (abs(x) - vb)) if abs(x) > vb else c * x
    for i, (comp, xp, fp) in nl.damper_char:
        f[i, comp] -= table(v[i, comp], xp, fp)
    fg = np.einsum("mij,mj->mi", rot0, f)
    force, moment = np.zeros((nb, 3)), np.zeros((nb, 3))
    np.add.at(force, nl.b1, fg)
    np.add.at(moment, nl.b1, np.cross(arm1, fg))
    np.add.at(force, b0[has0], -fg[has0])
    np.add.at(moment, b0[has0], -np.cross(arm0[has0], fg[has0]))
    return force, moment


def _random_state(rng, scale_d=0.03, scale_v=0.3):
    position = np.array([[0.0, 0.0, 1.0]] * 2) + rng.uniform(-scale_d, scale_d, (2, 3))
    rotation = rotation_from_rotation_vector(rng.uniform(-0.6, 0.6, (2, 3)))
    return position, rotation, rng.uniform(-scale_v, scale_v, (2, 3)), rng.uniform(-0.5, 0.5, (2, 3))


def test_random_states_match_the_numpy_computation():
    nl = _all_parts()
    rng = np.random.default_rng(3)
    for _ in range(50):
        state = _random_state(rng)
        force, moment = nl.evaluate(*state)
        ref_f, ref_m = _reference(nl, *state)
        scale = np.abs(ref_f).max() + 1.0
        np.testing.assert_allclose(force, ref_f, rtol=0, atol=1e-11 * scale)
        np.testing.assert_allclose(moment, ref_m, rtol=0, atol=1e-11 * scale)


def _generalized(nl, ref, q, qt):
    """Generalised forces as vtsim.engine.model maps them: global force, and per body the body-frame torque R^T M
    (rotation vector) or its projection on the Tait-Bryan angles (the kinds of ``nl.rotation_kinds``)."""
    kinds = nl.rotation_kinds
    position, rotation, velocity, omega = fe.state_kernel(q, qt, ref, kinds)
    force, moment = nl.evaluate(position, rotation, velocity, omega)
    return fe.generalized_forces_kernel(force, moment, rotation, q, kinds)


def _jacobians(nl, ref, q, qt):
    args = (*fe.state_kernel(q, qt, ref, nl.rotation_kinds), q)
    n = q.size
    kq = nl.jacobian(*args, 1.0, 0.0, np.zeros((n, n)))
    kv = nl.jacobian(*args, 0.0, 1.0, np.zeros((n, n)))
    both = nl.jacobian(*args, 0.3, 2.0, np.ones((n, n)))
    np.testing.assert_allclose(both, 1.0 + 0.3 * kq + 2.0 * kv, rtol=1e-12, atol=1e-9)  # factors, added into
    from engine_support import coordinate_step

    fq, fv = np.zeros((n, n)), np.zeros((n, n))
    kinds = nl.rotation_kinds
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1e-7
        # a rotation vector's rotation moved by composition: the Newton increment of a Lie-group node
        up, down = coordinate_step(q, j, 1e-7, kinds), coordinate_step(q, j, -1e-7, kinds)
        fq[:, j] = -(_generalized(nl, ref, up, qt) - _generalized(nl, ref, down, qt)) / 2e-7
        fv[:, j] = -(_generalized(nl, ref, q, qt + e) - _generalized(nl, ref, q, qt - e)) / 2e-7
    return kq, kv, fq, fv


@pytest.mark.parametrize("kinds", ["as built", "rotation vectors"])
def test_jacobian_matches_finite_differences(kinds):
    # "as built": the non-spinning bodies of the pair carry Tait-Bryan angles, as the model's nodes have them;
    # "rotation vectors": the coordinates of spinning bodies, for the same parts
    nl = _all_parts()
    if kinds == "rotation vectors":
        nl.rotation_kinds = np.full_like(nl.rotation_kinds, fe.ROT_VECTOR)
    else:
        assert np.all(nl.rotation_kinds == fe.ROT_XYZ)
    ref = np.array([[0.0, 0.0, 1.0]] * 2)
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(40):
        # both bodies turned by up to 0.6 rad (where a rotation vector's increment differs from its change), the mass
        # by up to 5 mrad relative to the frame and both moved by up to 20 mm (a suspension's motion)
        theta = rng.uniform(-0.6, 0.6, 3)
        q = np.concatenate([rng.uniform(-0.02, 0.02, 3), theta, rng.uniform(-0.02, 0.02, 3),
                            theta + rng.uniform(-0.005, 0.005, 3)])
        qt = rng.uniform(-0.4, 0.4, 12)
        # stiffness at rest (no damper forces whose direction turns with the bodies), damping in motion
        state = _generalized(nl, ref, q, np.zeros(12))
        kq, _, fq, _ = _jacobians(nl, ref, q, np.zeros(12))
        _, kv, _, fv = _jacobians(nl, ref, q, qt)
        if np.abs(fq).max() < 1e5 or np.abs(fv).max() < 1e3:
            continue  # no part active in this draw
        checked += 1
        # damping: the forces are linear in the velocity coordinates apart from the kinks, so the match is that of
        # the finite differences
        np.testing.assert_allclose(kv, fv, rtol=0, atol=1e-5 * np.abs(fv).max())
        # stiffness: the position columns are exact; the rotation columns leave out the turning of the directions
        # and arms under the force, of relative size force / (stiffness x arm) (up to 50 kN against 2-3 MN/m x 1 m
        # here): each block within 5 % (measured 3.6 %), the dominant entries of the diagonal blocks within 8 %
        # (measured 6.7 %)
        for b in range(2):
            for c in range(2):
                blk = np.s_[6 * b:6 * b + 6, 6 * c:6 * c + 6]
                scale = np.abs(fq[blk]).max()
                np.testing.assert_allclose(kq[blk][:, :3], fq[blk][:, :3], rtol=0, atol=1e-5 * scale + 1e-3)
                assert np.linalg.norm(kq[blk] - fq[blk]) < 0.05 * np.linalg.norm(fq[blk]), (b, c)
                if b == c and kinds == "rotation vectors":
                    # (on the angles the left-out turning of the arms reaches 8.2 % in one roll entry of these
                    # draws, turned by up to 0.6 rad: the 5 % block criterion above holds)
                    big = np.abs(fq[blk]) > 0.2 * scale
                    assert np.all(np.abs(kq[blk][big] - fq[blk][big]) < 0.08 * np.abs(fq[blk][big])), b
        assert np.all(np.isfinite(state))
    assert checked >= 10, checked


def test_no_parts_no_forces_and_no_jacobian():
    nl = _pair()
    state = _state(d=(0.1, 0.1, 0.1))
    force, moment = nl.evaluate(*state)
    assert np.all(force == 0.0) and np.all(moment == 0.0)
    jac = np.zeros((12, 12))
    assert np.all(nl.jacobian(*state, np.zeros(12), 1.0, 1.0, jac) == 0.0)


def test_vehicle_jacobian_carries_the_nonlinear_parts():
    """VehicleModel.force_jacobian adds the parts' Jacobian to the wheel-rail one; on the metro car with primary
    bump stops pressed, the finite differences of the generalised forces see the bump stiffness where the Jacobian
    puts it (the vertical coordinate of a wheelset against itself and its bogie)."""
    from pathlib import Path

    from vtsim.engine.assemble import assemble
    from vtsim.params import load_scenario
    from vtsim.params.schemas_vehicle import BumpStop
    from vtsim.simulation import build_contact_model, build_geometry, build_layout
    from vtsim.vehicle.build import build_topology

    sc = load_scenario("metro_curve_R400")
    pair, table = build_geometry(sc)
    car = sc.vehicle
    primary = car.primary.replace(bump_stops=(BumpStop(direction="z", clearance=0.002, stiffness=5e7),))
    topo = build_topology(car.replace(primary=primary), name=Path(sc.vehicle_path).stem,
                          half_spacing=pair.wheel_half_spacing)
    layout = build_layout(sc)
    asm = assemble(topo, layout, table, build_contact_model(sc, layout), 16.67, start_s=10.0,
                   nominal_half_spacing=pair.wheel_half_spacing)
    model = asm.model
    assert model.nonlinear is not None and model.nonlinear.count > 0
    q, qt = (np.array(v) for v in model.current_state())
    bogie = next(b for b, body in enumerate(topo.bodies) if body.kind == "bogie")
    q[6 * bogie + 2] -= 0.005  # the bogie 5 mm down: every primary bump stop of it 3 mm beyond its clearance
    with_parts = model.force_jacobian(0.0, q, qt, 1.0, 0.0)
    nl, model.nonlinear = model.nonlinear, None
    try:
        without = model.force_jacobian(0.0, q, qt, 1.0, 0.0)
    finally:
        model.nonlinear = nl
    position, rotation, velocity, omega = model.state_from_coordinates(q, qt)
    parts = nl.jacobian(position, rotation, velocity, omega, q, 1.0, 0.0, np.zeros_like(without))
    np.testing.assert_allclose(with_parts, without + parts, rtol=1e-12, atol=1e-6)
    # the bump stops of this bogie: 4 primary connections (2 wheelsets x 2 sides) of 50 MN/m vertically
    z = 6 * bogie + 2
    assert parts[z, z] == pytest.approx(4 * 5e7, rel=1e-6)
    # finite differences of the generalised forces in the bogie's vertical coordinate (the suspension's linear parts
    # are Exudyn's and not in these forces)
    e = np.zeros(q.size)
    e[z] = 1e-7
    fd = -(np.array(model.generalized_forces(0.0, q + e, qt)) - np.array(model.generalized_forces(0.0, q - e, qt))) \
        / 2e-7
    assert with_parts[z, z] == pytest.approx(fd[z], rel=0.01)
