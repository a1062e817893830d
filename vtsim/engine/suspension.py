"""The suspension's linear springs and dampers in translation, evaluated in the force function.

Every connection of a vehicle is a spring-damper with diagonal stiffness ``K`` and damping ``D`` in the axes of its
``body0`` (:class:`vtsim.vehicle.topology.ConnectionSpec`). Its three translations are evaluated here, for all
connections in one compiled call, by the kernels of the nonlinear parts (:mod:`vtsim.engine.nonlinear`, part kinds
``SPRING`` and ``DAMPER``): with ``u`` and ``v`` the displacement and velocity of the attachment point on ``body1``
relative to the one on ``body0``, in ``body0``'s axes and ``u`` counted from the initial state, the force on
``body1`` is, component by component,

    f = F_static - k u - d v,

so that each connection carries its static force ``F_static`` (:mod:`vtsim.vehicle.statics`) at the initial state.
The force acts at the two attachment points (``-f`` on ``body0``, or on the ground), and the Jacobian of the implicit
solvers gets ``k g g^T`` and ``d g g^T`` per component (:meth:`NonlinearConnections.jacobian`). These are the
translational equations of Exudyn's non-intrinsic ``RigidBodySpringDamper``, which carried them before
(``tests/test_engine_suspension.py`` compares the two). A wheel bearing's translations act in global axes
instead (isotropic, so the axes do not matter for the stiffness; its static load then stays vertical when the axle
bridge rolls).

The roll and yaw of the bearing of an independent wheel are here too (:class:`WheelBearings`: a law that holds at
any spin angle). The other rotational components, where a connection has them (the articulations of a tram's
modules, an anti-roll bar), stay Exudyn connectors, which measure them by Tait-Bryan angles.
"""
from __future__ import annotations

import math

import numpy as np

from vtsim._jit import kernel
from vtsim.engine.nonlinear import (CHARACTERISTIC, DAMPER, DAMPER_TABLE, SPRING, NonlinearConnections,
                                    _connection_states, add_direction_block, attachments, nonlinear_kernel)
from vtsim.engine.fast_element import rotation_kinds


class LinearConnections(NonlinearConnections):
    """The linear translational springs and dampers of a vehicle's connections, as parts of the compiled kernels.

    Parameters
    ----------
    topology : vtsim.vehicle.topology.VehicleTopology
    items : list of int
        The connections (indices into ``topology.connections``) with a translational stiffness or damping.
    stiffness, damping : ndarray, shape (len(items), 3)
        Their translational stiffness (N/m) and damping (N s/m), after the nonlinear parts took theirs
        (:meth:`NonlinearConnections.linear_part`).
    static_forces : ndarray, shape (len(items), 3)
        The force each carries on its ``body1`` at the initial state (N, vehicle axes); used where its stiffness is
        not zero.
    global_axes : array of bool, shape (len(items),)
        Where the displacement and velocity are taken in global axes instead of ``body0``'s.
    reference_positions : ndarray, shape (B, 3), m
        Global positions of the body centres at the start.
    origin : array of 3, m
        Global position of the vehicle-frame origin at the start.
    """

    def __init__(self, topology, items, stiffness, damping, static_forces, global_axes, reference_positions,
                 origin):
        self.items = list(items)
        conns = [topology.connections[n] for n in self.items]
        m = len(conns)
        self.count = m
        self.rotation_kinds = rotation_kinds(topology.bodies)
        self.b0, self.b1, self.r0, self.r1, self.u0 = attachments(topology, conns, reference_positions, origin)
        self.global_axes = np.asarray(global_axes, dtype=bool).reshape(m)
        self._by_item = {}      # no nonlinear share: linear_part leaves every stiffness and damping as it is
        self.stiffness = np.asarray(stiffness, dtype=float).reshape(m, 3)
        self.damping = np.asarray(damping, dtype=float).reshape(m, 3)
        self.static = np.where(self.stiffness > 0.0, np.asarray(static_forces, dtype=float).reshape(m, 3), 0.0)
        rows_i, rows_f = [], []
        for i in range(m):
            for comp in range(3):
                if self.stiffness[i, comp] > 0.0:
                    rows_i.append((SPRING, i, comp, 0, 0))
                    rows_f.append((self.stiffness[i, comp], self.static[i, comp]))
        for i in range(m):
            for comp in range(3):
                if self.damping[i, comp] > 0.0:
                    rows_i.append((DAMPER, i, comp, 0, 0))
                    rows_f.append((self.damping[i, comp], 0.0))
        self._set_parts(rows_i, rows_f, [], [])

    def motion(self, position, rotation, velocity, omega):
        """Displacement ``u`` from the initial state (m) and velocity ``v`` (m/s) of each connection, shapes (m, 3),
        in the axes its springs act in."""
        rot0, kin = self._work
        _connection_states(_f64(position), _f64(rotation), _f64(velocity), _f64(omega), self._conn_i, self._conn_f,
                           rot0, kin)
        return kin[:, 2].copy(), kin[:, 3].copy()

    def energy(self, position, rotation, velocity, omega):
        """Elastic energy ``sum k (u - F_static / k)^2 / 2`` (J) and damping power ``sum d v^2`` (W) of all
        springs and dampers at this state."""
        u, v = self.motion(position, rotation, velocity, omega)
        stretch = u - np.divide(self.static, self.stiffness, out=np.zeros_like(u), where=self.stiffness > 0.0)
        return 0.5 * float(np.sum(self.stiffness * stretch ** 2)), float(np.sum(self.damping * v ** 2))


def merged(first, second):
    """One :class:`NonlinearConnections` that evaluates the parts of both (either may be None) in one compiled
    call: the force function's suspension, linear and nonlinear parts together."""
    sets = [s for s in (first, second) if s is not None and s.count > 0]
    if not sets:
        return None
    if len(sets) == 1:
        return sets[0]
    out = NonlinearConnections.__new__(NonlinearConnections)
    out.items = [n for s in sets for n in s.items]
    out.count = sum(s.count for s in sets)
    out.rotation_kinds = sets[0].rotation_kinds
    for name in ("b0", "b1", "r0", "r1", "u0", "global_axes"):
        setattr(out, name, np.concatenate([getattr(s, name) for s in sets]))
    rows_i, rows_f, tab_x, tab_y = [], [], [], []
    row0 = tab0 = 0
    for s in sets:
        part_i = s._part_i.copy()
        part_i[:, 1] += row0
        tabulated = (part_i[:, 0] == CHARACTERISTIC) | (part_i[:, 0] == DAMPER_TABLE)
        part_i[tabulated, 3] += tab0
        rows_i.extend(part_i.tolist())
        rows_f.extend(s._part_f.tolist())
        tab_x.extend(s._tab_x.tolist())
        tab_y.extend(s._tab_y.tolist())
        row0 += s.count
        tab0 += len(s._tab_x)
    out._set_parts(rows_i, rows_f, tab_x, tab_y)
    return out


class WheelBearings:
    """The roll and yaw of the bearings of independent wheels on their axle bridges, in the force function.

    A bearing leaves the wheel's spin free and holds its axle's direction by an isotropic penalty stiffness ``k``
    (N m/rad) and damping ``d`` (N m s/rad) about the two axes across it. With ``e0`` and ``e1`` the axle
    directions (the ``y`` axes) of the bridge and of the wheel, global, the moment on the wheel is

        M = -k (e0 x e1) - d (I - e e^T) (omega_1 - omega_0),

    ``e`` the mid axis (``e0 + e1`` normalised: the wheel's spin about its own axis then leaves the damper alone to
    the second order in the misalignment), and ``-M`` on the bridge. ``e0 x e1`` is the misalignment as a rotation
    vector (its sine: the bearing's angles are micro-radians) across the axle, whatever the spin angle; Exudyn's
    intrinsic RigidBodySpringDamper with stiffness only about the roll and yaw axes, which the bearing was before,
    measures the same at zero spin but through the logarithm of the whole relative rotation, whose part across the
    axle grows with the spin angle ``phi`` by up to ``(phi / 2) / sin(phi / 2)``, pi / 2 at half a turn
    (``tests/test_engine_suspension.py``). The Jacobian of the implicit solvers gets ``k`` and ``d`` about the
    bridge's x and z axes on both bodies' rotation coordinates (exact for an aligned bearing, without the turning of
    the damper's mid axis under the spin).

    Parameters
    ----------
    bridge, wheel : array of int
        Body indices of each bearing's axle bridge and wheel.
    stiffness, damping : array of float
        Roll and yaw stiffness (N m/rad) and damping (N m s/rad) of each bearing.
    """

    def __init__(self, bridge, wheel, stiffness, damping):
        self.pair = np.ascontiguousarray(np.stack([np.asarray(bridge, dtype=np.int64).reshape(-1),
                                                   np.asarray(wheel, dtype=np.int64).reshape(-1)], axis=1))
        self.count = self.pair.shape[0]
        self.kd = np.ascontiguousarray(np.stack([np.asarray(stiffness, dtype=float).reshape(-1),
                                                 np.asarray(damping, dtype=float).reshape(-1)], axis=1))

    def add_moments(self, rotation, omega, moment):
        """Add the bearings' moments (N m, global) into ``moment`` (B, 3) from the bodies' rotation matrices and
        global angular velocities; returns ``moment``."""
        if self.count:
            bearing_kernel(_f64(rotation), _f64(omega), self.pair, self.kd, moment)
        return moment

    def jacobian(self, rotation, q, rot_kind, f_q, f_v, jac):
        """Add ``-(f_q dQ/dq + f_v dQ/dq_t)`` of the bearings into ``jac`` (6 B, 6 B) and return it."""
        if self.count:
            bearing_jacobian_kernel(_f64(rotation), _f64(q), rot_kind, float(f_q), float(f_v), self.pair, self.kd,
                                    jac)
        return jac

    def energy(self, rotation, omega):
        """Elastic energy ``sum k |e0 x e1|^2 / 2`` (J) and damping power ``sum d |omega across|^2`` (W)."""
        if not self.count:
            return 0.0, 0.0
        b0, b1 = self.pair[:, 0], self.pair[:, 1]
        e0, e1 = rotation[b0, :, 1], rotation[b1, :, 1]
        phi = np.cross(e0, e1)
        dw = omega[b1] - omega[b0]
        mid = (e0 + e1) / np.linalg.norm(e0 + e1, axis=1)[:, None]
        across = dw - np.sum(dw * mid, axis=1)[:, None] * mid
        k, d = self.kd[:, 0], self.kd[:, 1]
        return 0.5 * float(np.sum(k * np.sum(phi ** 2, axis=1))), float(np.sum(d * np.sum(across ** 2, axis=1)))


#: Stand-ins for a run without wheel bearings (the kernels' argument types stay those of a run that has them).
NO_BEARINGS = (np.zeros((0, 2), dtype=np.int64), np.zeros((0, 2)))


def _f64(a):
    return np.ascontiguousarray(a, dtype=np.float64)


@kernel
def bearing_kernel(rotation, omega, pair, kd, moment):
    """Add the moments of the wheel bearings ``pair`` (m, 2: bridge, wheel) with ``kd`` (m, 2: stiffness, damping)
    into ``moment`` (B, 3, global; :class:`WheelBearings`)."""
    for j in range(pair.shape[0]):
        b0, b1 = pair[j, 0], pair[j, 1]
        k, d = kd[j, 0], kd[j, 1]
        a0, a1, a2 = rotation[b0, 0, 1], rotation[b0, 1, 1], rotation[b0, 2, 1]
        c0, c1, c2 = rotation[b1, 0, 1], rotation[b1, 1, 1], rotation[b1, 2, 1]
        # the mid axis, across which the damper acts (the wheel's spin, along its own axis, leaves it alone to the
        # second order in the misalignment)
        h0, h1, h2 = a0 + c0, a1 + c1, a2 + c2
        norm = math.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
        h0, h1, h2 = h0 / norm, h1 / norm, h2 / norm
        w0 = omega[b1, 0] - omega[b0, 0]
        w1 = omega[b1, 1] - omega[b0, 1]
        w2 = omega[b1, 2] - omega[b0, 2]
        along = w0 * h0 + w1 * h1 + w2 * h2
        m0 = -k * (a1 * c2 - a2 * c1) - d * (w0 - along * h0)
        m1 = -k * (a2 * c0 - a0 * c2) - d * (w1 - along * h1)
        m2 = -k * (a0 * c1 - a1 * c0) - d * (w2 - along * h2)
        moment[b1, 0] += m0
        moment[b1, 1] += m1
        moment[b1, 2] += m2
        moment[b0, 0] -= m0
        moment[b0, 1] -= m1
        moment[b0, 2] -= m2


@kernel
def bearing_jacobian_kernel(rotation, q, rot_kind, f_q, f_v, pair, kd, jac):
    """Add ``-(f_q dQ/dq + f_v dQ/dq_t)`` of the wheel bearings into ``jac`` (6 B, 6 B): per bearing and per axis
    ``n`` across it (the bridge's x and z), ``k`` and ``d`` times ``g g^T`` with ``g = [0, R_1^T n; 0, -R_0^T n]``
    on the wheel's and the bridge's coordinates (:func:`vtsim.engine.nonlinear.add_direction_block`)."""
    g = np.zeros((2, 6))
    gq = np.zeros((2, 6))
    body = np.empty(2, dtype=np.int64)
    Jr = np.empty((3, 3))
    for j in range(pair.shape[0]):
        b0, b1 = pair[j, 0], pair[j, 1]
        body[0], body[1] = b1, b0
        for axis in (0, 2):
            for law in range(2):
                factor = f_q * kd[j, 0] if law == 0 else f_v * kd[j, 1]
                if factor == 0.0:
                    continue
                for s in range(2):
                    b = body[s]
                    sign = 1.0 if s == 0 else -1.0
                    for a in range(3):
                        g[s, a] = 0.0
                        # R_b^T n, n the bridge's axis
                        g[s, 3 + a] = sign * (rotation[b, 0, a] * rotation[b0, 0, axis]
                                              + rotation[b, 1, a] * rotation[b0, 1, axis]
                                              + rotation[b, 2, a] * rotation[b0, 2, axis])
                add_direction_block(jac, body, 2, g, gq, q, rot_kind, Jr, factor, law == 0)
    return jac


@kernel
def add_suspension_loads(position, rotation, velocity, omega, has_nl, conn_i, conn_f, part_i, part_f, tab_x, tab_y,
                         rot0, kin, bearing_pair, bearing_kd, fm):
    """Add the suspension's compiled loads into ``fm`` (2, B, 3: global forces and moments about the body centres):
    with ``has_nl`` the parts ``conn_i`` ... ``kin`` (translational springs and dampers and nonlinear parts,
    :func:`vtsim.engine.nonlinear.nonlinear_kernel`), then the wheel bearings (:func:`bearing_kernel`), in the
    order of the Python path (:meth:`vtsim.engine.model.VehicleModel._body_loads`)."""
    if has_nl:
        f2, m2 = nonlinear_kernel(position, rotation, velocity, omega, conn_i, conn_f, part_i, part_f, tab_x, tab_y,
                                  rot0, kin)
        fm[0] += f2
        fm[1] += m2
    bearing_kernel(rotation, omega, bearing_pair, bearing_kd, fm[1])
