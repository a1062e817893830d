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
bridge rolls; :meth:`vtsim.engine.model.VehicleModel._add_wheel_bearing`).

The rotational components, where a connection has them (the articulations of a tram's modules, the roll and yaw of a
wheel bearing), stay Exudyn connectors: they measure rotations by Tait-Bryan angles, or by the logarithm of the
relative rotation for a wheel that spins through any angle.
"""
from __future__ import annotations

import numpy as np

from vtsim.engine.nonlinear import DAMPER, SPRING, NonlinearConnections, attachments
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
        if m:
            self.b0, self.b1, self.r0, self.r1, self.u0 = attachments(topology, conns, reference_positions, origin)
        else:
            self.b0 = self.b1 = np.zeros(0, dtype=int)
            self.r0 = self.r1 = self.u0 = np.zeros((0, 3))
        self.global_axes = np.asarray(global_axes, dtype=bool).reshape(m)
        self.rows = np.arange(m)
        self._by_item = {n: k for k, n in enumerate(self.items)}
        self._conns = conns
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

    def linear_part(self, n, stiffness, damping):  # pragma: no cover - the linear parts have no nonlinear share
        raise TypeError("LinearConnections are the linear parts themselves")

    def motion(self, position, rotation, velocity, omega):
        """Displacement ``u`` from the initial state (m) and velocity ``v`` (m/s) of each connection, shapes (m, 3),
        in the axes its springs act in."""
        from vtsim.engine.nonlinear import _connection_states, _f64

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
        part_i[:, 3] += tab0
        rows_i.extend(part_i.tolist())
        rows_f.extend(s._part_f.tolist())
        tab_x.extend(s._tab_x.tolist())
        tab_y.extend(s._tab_y.tolist())
        row0 += s.count
        tab0 += len(s._tab_x)
    out._set_parts(rows_i, rows_f, tab_x, tab_y)
    return out
