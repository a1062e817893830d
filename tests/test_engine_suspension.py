"""The suspension's translational springs and dampers in the force function (vtsim.engine.suspension).

The reference is Exudyn's own connector that carried them before: at random states of two bodies (a bogie frame on
Tait-Bryan angles, a wheelset on a Lie-group rotation vector, as the engine builds them) and of a body on the ground,
the generalised forces of the compiled springs and dampers equal those of a non-intrinsic RigidBodySpringDamper with
the same diagonal stiffness, damping and offset, and those of the global-axes ones a CartesianSpringDamper's.
"""
import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest
from exudyn.utilities import InertiaCuboid

from vtsim.engine import fast_element as fe
from vtsim.engine.suspension import LinearConnections, merged
from vtsim.vehicle.topology import BodySpec, ConnectionSpec, VehicleTopology

K = np.array([1.2e6, 3.4e6, 0.9e6])      # N/m
D = np.array([2.0e4, 0.0, 1.5e4])        # N s/m (one component without damping)
F_STATIC = np.array([3.0e3, -1.0e3, 4.0e4])  # N on body1 at the initial state


def _topology(ground):
    bodies = [BodySpec("frame", "bogie", 2500.0, (1500.0, 1800.0, 2900.0), (0.3, 0.0, 0.7)),
              BodySpec("axle", "wheelset", 1500.0, (800.0, 100.0, 800.0), (0.0, 0.0, 0.45))]
    conn = ConnectionSpec("spring", None if ground else "frame", "axle", (0.1, 0.9, 0.6), tuple(K) + (0.0,) * 3,
                          tuple(D) + (0.0,) * 3, kind="primary")
    return VehicleTopology("pair", bodies, [conn], [], 1.36)


def _exudyn(topology, global_axes, q, q_t):
    """Generalised forces of Exudyn's connector for the one connection of ``topology`` at ``q``, ``q_t`` (the
    difference of the right-hand side with the connector switched on and off)."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ref = np.array([b.position for b in topology.bodies])
    objs = []
    for b, node in zip(topology.bodies, (exu.NodeType.RotationRxyz, exu.NodeType.RotationRotationVector)):
        d = mbs.CreateRigidBody(inertia=InertiaCuboid(1000.0, [1.0, 1.0, 1.0]), referencePosition=list(b.position),
                                nodeType=node, returnDict=True, show=False)
        objs.append(d["bodyNumber"])
    c = topology.connections[0]
    p = np.array(c.position)
    local1 = p - ref[1]
    local1[[0, 2]] = 0.0                                  # on the axle's spin axis, as the engine puts it
    if c.body0 is None:
        body0, local0 = mbs.CreateGround(), p
    else:
        body0, local0 = objs[0], p - ref[0]
    delta0 = (ref[1] + local1) - p
    offset = delta0 + F_STATIC / K
    if global_axes:
        m0 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=body0, localPosition=list(local0)))
        m1 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=objs[1], localPosition=list(local1)))
        con = mbs.AddObject(eii.CartesianSpringDamper(markerNumbers=[m0, m1], stiffness=list(K), damping=list(D),
                                                       offset=list(offset)))
    else:
        con = mbs.CreateRigidBodySpringDamper(itemNumbers=[body0, objs[1]], localPosition0=list(local0),
                                              localPosition1=list(local1),
                                              stiffness=np.diag(np.concatenate([K, np.zeros(3)])),
                                              damping=np.diag(np.concatenate([D, np.zeros(3)])),
                                              offset=list(offset) + [0.0] * 3, useIntrinsicFormulation=False,
                                              show=False)
    mbs.Assemble()
    sd = mbs.systemData
    cur = exu.ConfigurationType.Current
    solver = exu.MainSolverImplicitSecondOrder()
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.timeIntegration.verboseMode = 0
    solver.InitializeSolver(mbs, settings)   # sets the initial state: the state is set after it
    sd.SetODE2Coordinates(list(q), configuration=cur)
    sd.SetODE2Coordinates_t(list(q_t), configuration=cur)
    solver.ComputeODE2RHS(mbs)
    on = np.array(solver.GetSystemResidual())[:12]
    mbs.SetObjectParameter(con, "activeConnector", False)
    solver.ComputeODE2RHS(mbs)
    off = np.array(solver.GetSystemResidual())[:12]
    return on - off


def _compiled(topology, global_axes, q, q_t):
    """Generalised forces of the compiled springs and dampers at ``q``, ``q_t`` (Exudyn's coordinates)."""
    ref = np.array([b.position for b in topology.bodies])
    parts = LinearConnections(topology, [0], K[None], D[None], F_STATIC[None], [global_axes], ref, np.zeros(3))
    kinds = fe.rotation_kinds(topology.bodies)
    position, rotation, velocity, omega = fe.state_kernel(q, q_t, ref, kinds)
    force, moment = parts.evaluate(position, rotation, velocity, omega)
    return fe.generalized_forces_kernel(force, moment, rotation, q, kinds), parts, (position, rotation, velocity,
                                                                                    omega)


def _state(seed):
    rng = np.random.default_rng(seed)
    q = np.concatenate([rng.normal(scale=2e-3, size=3), rng.normal(scale=0.05, size=3),
                        rng.normal(scale=2e-3, size=3), rng.normal(scale=0.05, size=3)])
    q[10] = 4.1       # the wheelset well into a turn about its axle
    q_t = rng.normal(scale=0.2, size=12)
    q_t[10] = 30.0    # spinning
    return q, q_t


@pytest.mark.parametrize("ground", [False, True])
@pytest.mark.parametrize("global_axes", [False, True])
@pytest.mark.parametrize("seed", [1, 2])
def test_compiled_springs_and_dampers_equal_exudyns_connector(ground, global_axes, seed):
    topology = _topology(ground)
    q, q_t = _state(seed)
    compiled, _, _ = _compiled(topology, global_axes, q, q_t)
    reference = _exudyn(topology, global_axes, q, q_t)
    scale = np.max(np.abs(reference))
    assert scale > 1e3                     # the springs are loaded (static force and the random displacements)
    np.testing.assert_allclose(compiled, reference, rtol=0.0, atol=1e-9 * scale)


def test_springs_carry_their_static_force_at_the_initial_state():
    # at the initial state (zero coordinates) the force on the axle is the static force, whatever the stiffness
    topology = _topology(False)
    compiled, _, _ = _compiled(topology, False, np.zeros(12), np.zeros(12))
    np.testing.assert_allclose(compiled[6:9], F_STATIC, rtol=1e-12)
    np.testing.assert_allclose(compiled[0:3], -F_STATIC, rtol=1e-12)


def test_jacobian_of_the_springs_and_dampers_matches_differences():
    # the Jacobian (stiffness and damping per component along the body0 axes between the attachment points) against
    # central differences of the generalised forces in the translational coordinates and velocities, where it is
    # exact up to the turning of the axes (left out: of the order of the force times a rotation)
    topology = _topology(False)
    q, q_t = _state(3)
    _, parts, state = _compiled(topology, False, q, q_t)
    jac_q = parts.jacobian(*state, q, 1.0, 0.0, np.zeros((12, 12)))
    jac_v = parts.jacobian(*state, q, 0.0, 1.0, np.zeros((12, 12)))
    for i in (0, 1, 2, 6, 7, 8):
        e = np.zeros(12)
        e[i] = 1e-6
        dq = (_compiled(topology, False, q + e, q_t)[0] - _compiled(topology, False, q - e, q_t)[0]) / 2e-6
        dv = (_compiled(topology, False, q, q_t + e)[0] - _compiled(topology, False, q, q_t - e)[0]) / 2e-6
        for j in (0, 1, 2, 6, 7, 8):
            assert -jac_q[j, i] == pytest.approx(dq[j], rel=1e-5, abs=1e-6 * K.max())
            assert -jac_v[j, i] == pytest.approx(dv[j], rel=1e-5, abs=1e-6 * D.max())


def test_merged_parts_sum_the_forces_of_both_sets():
    topology = _topology(False)
    q, q_t = _state(4)
    ref = np.array([b.position for b in topology.bodies])
    kinds = fe.rotation_kinds(topology.bodies)
    state = fe.state_kernel(q, q_t, ref, kinds)
    a = LinearConnections(topology, [0], K[None], D[None], F_STATIC[None], [False], ref, np.zeros(3))
    b = LinearConnections(topology, [0], 2 * K[None], np.zeros((1, 3)), F_STATIC[None], [True], ref, np.zeros(3))
    both = merged(a, b)
    assert both.count == 2 and merged(a, None) is a and merged(None, None) is None
    fa, ma = a.evaluate(*state)
    fb, mb = b.evaluate(*state)
    f, m = both.evaluate(*state)
    np.testing.assert_allclose(f, fa + fb, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(m, ma + mb, rtol=1e-12, atol=1e-9)


# ----------------------------------------------------------------------------------------------- wheel bearings
K_BEARING, D_BEARING = 2e8, 2e4      # N m/rad, N m s/rad (the tram's bearings are of this order)


def _bearing_state(spin, misalignment, seed=0):
    """Coordinates of an axle bridge (Tait-Bryan) and a wheel (rotation vector) whose axle is turned by ``spin``
    about the bridge's and tilted off it by ``misalignment`` (rad, about x and z), with random rates."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    bridge = np.array([0.01, -0.02, 0.3])                 # rolled, pitched and yawed (Tait-Bryan x-y-z)
    r0 = Rotation.from_euler("XYZ", bridge)
    r1 = r0 * Rotation.from_rotvec([misalignment[0], 0.0, misalignment[1]]) * Rotation.from_rotvec([0, spin, 0])
    q = np.concatenate([np.zeros(3), bridge, np.zeros(3), r1.as_rotvec()])
    q_t = rng.normal(scale=0.3, size=12)
    q_t[10] = 25.0
    return q, q_t


def _bearing_gf(q, q_t):
    from vtsim.engine.suspension import WheelBearings

    kinds = np.array([fe.ROT_XYZ, fe.ROT_VECTOR], dtype=np.int64)
    position, rotation, velocity, omega = fe.state_kernel(q, q_t, np.zeros((2, 3)), kinds)
    bearings = WheelBearings([0], [1], [K_BEARING], [D_BEARING])
    moment = bearings.add_moments(rotation, omega, np.zeros((2, 3)))
    return fe.generalized_forces_kernel(np.zeros((2, 3)), moment, rotation, q, kinds), bearings, rotation, omega, kinds


def _intrinsic(q, q_t):
    """Generalised forces of Exudyn's intrinsic RigidBodySpringDamper with the bearing's roll and yaw only."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    objs = [mbs.CreateRigidBody(inertia=InertiaCuboid(1000.0, [1.0, 1.0, 1.0]), referencePosition=[0.0, 0.0, 0.0],
                                nodeType=node, returnDict=True, show=False)["bodyNumber"]
            for node in (exu.NodeType.RotationRxyz, exu.NodeType.RotationRotationVector)]
    k = np.diag([0.0, 0.0, 0.0, K_BEARING, 0.0, K_BEARING])
    d = np.diag([0.0, 0.0, 0.0, D_BEARING, 0.0, D_BEARING])
    con = mbs.CreateRigidBodySpringDamper(itemNumbers=objs, localPosition0=[0.0] * 3, localPosition1=[0.0] * 3,
                                          stiffness=k, damping=d, offset=[0.0] * 6, useIntrinsicFormulation=True,
                                          show=False)
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.timeIntegration.verboseMode = 0
    solver = exu.MainSolverImplicitSecondOrder()
    solver.InitializeSolver(mbs, settings)
    cur = exu.ConfigurationType.Current
    mbs.systemData.SetODE2Coordinates(list(q), configuration=cur)
    mbs.systemData.SetODE2Coordinates_t(list(q_t), configuration=cur)
    solver.ComputeODE2RHS(mbs)
    on = np.array(solver.GetSystemResidual())[:12]
    mbs.SetObjectParameter(con, "activeConnector", False)
    solver.ComputeODE2RHS(mbs)
    return on - np.array(solver.GetSystemResidual())[:12]


def test_bearing_equals_exudyns_intrinsic_connector_without_spin():
    # at zero spin angle the misalignment e0 x e1 is the relative rotation vector across the axle, which Exudyn's
    # intrinsic formulation measures (to second order in the micro-radian angles): the same moments
    q, q_t = _bearing_state(0.0, (3e-5, -2e-5))
    mine = _bearing_gf(q, q_t)[0]
    ref = _intrinsic(q, q_t)
    assert np.max(np.abs(ref)) > 1e3
    np.testing.assert_allclose(mine, ref, rtol=0.0, atol=1e-4 * np.max(np.abs(ref)))


def test_bearing_holds_the_same_at_any_spin_angle():
    # the elastic moment depends on the misalignment only, not on how far the wheel has turned; Exudyn's intrinsic
    # connector measures it through the logarithm of the whole relative rotation, (phi/2)/sin(phi/2) times larger
    # across the axle (pi/2 at half a turn)
    still = np.zeros(12)
    q0, _ = _bearing_state(0.0, (3e-5, -2e-5))
    m0 = _bearing_gf(q0, still)[0]
    for spin in (0.7, 2.0, np.pi - 0.01):
        q, _ = _bearing_state(spin, (3e-5, -2e-5))
        m = _bearing_gf(q, still)[0]
        # the bridge's torque (its Tait-Bryan generalised forces) is that of zero spin
        np.testing.assert_allclose(m[3:6], m0[3:6], rtol=1e-6, atol=1e-6 * np.max(np.abs(m0)))
        ratio = np.linalg.norm(_intrinsic(q, still)[3:6]) / np.linalg.norm(m[3:6])
        assert ratio == pytest.approx((spin / 2) / np.sin(spin / 2), rel=1e-3)


def test_bearing_jacobian_matches_differences():
    # against central differences in the bridge's angles and the wheel's body-frame rotation increments
    # (composition, as Exudyn's implicit solvers move a Lie-group node) and in all rates. Left out of the stiffness:
    # the turning of the damper's mid axis with the wheel's tilt, which the spin rate (25 rad/s) makes a moment of
    # the order of d |omega| per radian (5e5 N m/rad against k = 2e8)
    from engine_support import coordinate_step

    q, q_t = _bearing_state(1.3, (3e-5, -2e-5))
    _, bearings, rotation, omega, kinds = _bearing_gf(q, q_t)
    jq = bearings.jacobian(rotation, q, kinds, 1.0, 0.0, np.zeros((12, 12)))
    jv = bearings.jacobian(rotation, q, kinds, 0.0, 1.0, np.zeros((12, 12)))
    for i in (3, 4, 5, 9, 10, 11):
        h = 1e-7
        dq = (_bearing_gf(coordinate_step(q, i, h, kinds), q_t)[0]
              - _bearing_gf(coordinate_step(q, i, -h, kinds), q_t)[0]) / (2 * h)
        e = np.zeros(12)
        e[i] = 1e-4
        dv = (_bearing_gf(q, q_t + e)[0] - _bearing_gf(q, q_t - e)[0]) / 2e-4
        np.testing.assert_allclose(-jq[:, i], dq, rtol=0.0, atol=1e-3 * K_BEARING + 2 * D_BEARING * abs(q_t[10]))
        np.testing.assert_allclose(-jv[:, i], dv, rtol=0.0, atol=1e-3 * D_BEARING)
