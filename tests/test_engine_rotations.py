"""Rotation coordinates of the bodies: the compiled state and generalised forces against Exudyn's own nodes.

The spinning bodies (wheelsets, independent wheels) carry Exudyn's Lie-group rotation vectors, the others Tait-Bryan
angles x-y-z (docs/engine.md, "Bodies"). The reference for each convention is the Exudyn node itself.
"""
import exudyn as exu
import numpy as np
from exudyn.utilities import InertiaCuboid

from vtsim.engine import fast_element as fe
from vtsim.engine.wheel_rail import rotation_from_rotation_vector


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _xyz(psi):
    # Tait-Bryan x-y-z written out: R = Rx(psi0) Ry(psi1) Rz(psi2)
    return _rx(psi[0]) @ _ry(psi[1]) @ _rz(psi[2])


def _exudyn_node_state(node_type, rot, rot_t):
    """Rotation matrix and global angular velocity of an Exudyn rigid-body node at the given coordinates."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    d = mbs.CreateRigidBody(inertia=InertiaCuboid(1000.0, [1.0, 1.0, 1.0]), nodeType=node_type, returnDict=True)
    mbs.Assemble()
    sd = mbs.systemData
    sd.SetODE2Coordinates([0.0, 0.0, 0.0, *rot], configuration=exu.ConfigurationType.Current)
    sd.SetODE2Coordinates_t([0.0, 0.0, 0.0, *rot_t], configuration=exu.ConfigurationType.Current)
    cur = exu.ConfigurationType.Current
    r = np.array(mbs.GetNodeOutput(d["nodeNumber"], exu.OutputVariableType.RotationMatrix, configuration=cur))
    w = np.array(mbs.GetNodeOutput(d["nodeNumber"], exu.OutputVariableType.AngularVelocity, configuration=cur))
    return r.reshape(3, 3), w


def test_state_kernel_reads_both_kinds_of_rotation_coordinates():
    # the Tait-Bryan angles against Exudyn's NodeRigidBodyRxyz (its rotation matrix and global angular velocity at
    # the same coordinates and rates); the rotation vectors by Rodrigues' formula with the body-frame angular
    # velocity, the convention of Exudyn's Lie-group node
    rng = np.random.default_rng(3)
    kinds = np.array([fe.ROT_VECTOR, fe.ROT_XYZ, fe.ROT_XYZ, fe.ROT_VECTOR], dtype=np.int64)
    q = rng.normal(scale=0.6, size=24)
    q_t = rng.normal(size=24)
    q[4 + 18] = 7.3   # a wheel well past a full turn
    position, rotation, velocity, omega = fe.state_kernel(q, q_t, np.zeros((4, 3)), kinds)
    for b, kind in enumerate(kinds):
        rot, rot_t = q[6 * b + 3:6 * b + 6], q_t[6 * b + 3:6 * b + 6]
        if kind == fe.ROT_XYZ:
            r, w = _exudyn_node_state(exu.NodeType.RotationRxyz, rot, rot_t)
        else:
            r = rotation_from_rotation_vector(rot[None, :])[0]
            w = r @ rot_t
        assert np.allclose(rotation[b], r, atol=1e-13)
        assert np.allclose(omega[b], w, atol=1e-12)
        assert np.allclose(velocity[b], q_t[6 * b:6 * b + 3])
    for b in np.flatnonzero(kinds == fe.ROT_XYZ):   # and the angles' matrix written out
        assert np.allclose(_xyz(q[6 * b + 3:6 * b + 6]), rotation[b], atol=1e-15)


def test_generalised_forces_do_the_virtual_work_of_the_moments():
    # For the angles: Q . dq = M . dtheta for a small change dq, dtheta the global rotation increment
    # (R(q + dq) R(q)^T = I + [dtheta]x), the definition of generalised forces. For a rotation vector Exudyn's
    # Lie-group node takes the body-frame torque R^T M, the conjugate of the body-frame increment.
    rng = np.random.default_rng(5)
    kinds = np.array([fe.ROT_XYZ, fe.ROT_VECTOR], dtype=np.int64)
    q = rng.normal(scale=0.5, size=12)
    force, moment = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    _, rotation, _, _ = fe.state_kernel(q, np.zeros(12), np.zeros((2, 3)), kinds)
    out = fe.generalized_forces_kernel(force, moment, rotation, q, kinds)
    for k in range(3):
        dq = np.zeros(12)
        dq[3 + k] = 1e-7
        _, r1, _, _ = fe.state_kernel(q + dq, np.zeros(12), np.zeros((2, 3)), kinds)
        _, r0, _, _ = fe.state_kernel(q - dq, np.zeros(12), np.zeros((2, 3)), kinds)
        d = (r1[0] - r0[0]) @ rotation[0].T / 2e-7   # [dtheta/dq]x
        np.testing.assert_allclose(out[3 + k], moment[0] @ np.array([d[2, 1], d[0, 2], d[1, 0]]), rtol=1e-6)
    assert np.allclose(out[9:12], rotation[1].T @ moment[1])
    assert np.allclose(out[0:3], force[0]) and np.allclose(out[6:9], force[1])


def test_increment_map_is_the_local_rate_map_of_the_angles():
    # omega_local = G psi_t (the body-frame angular velocity of the rates, R^T times the global one of the
    # rotations written out: e_x psi0_t + Rx e_y psi1_t + Rx Ry e_z psi2_t), and the same G maps a change of the
    # angles onto the body-frame rotation increment
    psi = np.array([0.2, -0.4, 1.3])
    g = np.empty((3, 3))
    fe.increment_map(fe.ROT_XYZ, *psi, g)
    r = _xyz(psi)
    g_global = np.column_stack([[1.0, 0.0, 0.0], _rx(psi[0]) @ [0.0, 1.0, 0.0],
                                _rx(psi[0]) @ _ry(psi[1]) @ [0.0, 0.0, 1.0]])
    assert np.allclose(g, r.T @ g_global, atol=1e-15)
    dq = 1e-7
    for k in range(3):
        p1, p0 = psi.copy(), psi.copy()
        p1[k] += dq
        p0[k] -= dq
        d = r.T @ (_xyz(p1) - _xyz(p0)) / (2 * dq)   # [dtheta_local]x
        assert np.allclose([d[2, 1], d[0, 2], d[1, 0]], g[:, k], atol=1e-8)
