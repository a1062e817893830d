"""Nonlinear parts of the suspension, evaluated for all elements at once in the force function.

The linear translational springs and dampers of every connection are parts of the same kind here (``SPRING``,
``DAMPER``; :mod:`vtsim.engine.suspension`), the rotational components Exudyn connectors. What is not linear is
computed here, for all the nonlinear parts of all connections in one compiled call (a connection may carry several:
one of each kind per direction):

* bump stop ``(component, clearance, k)``: ``f = -k sign(u) max(|u| - clearance, 0)`` added to the linear spring;
* characteristic ``(component, u_table, F_table)``: replaces the linear stiffness of that component; the force on
  ``body1`` is ``F_static - (F(u) - F(0))`` (the static preload stays, the table gives its change);
* damper blow-off ``(component, v_b, F_b)``: replaces the linear damping of that component; ``f = -c v`` up to
  ``v_b`` (``c = F_b / v_b``), beyond it ``F_b`` plus 5 % of the linear slope (a blow-off valve, Iwnicki (ed.),
  Handbook of Railway Vehicle Dynamics, 2006, ch. 4);
* damper characteristic ``(component, v_table, F_table)``: replaces the linear damping of that component; the force
  on ``body1`` is ``-F(v)``, ``F`` interpolated linearly in the table and extrapolated linearly beyond its ends (the
  piecewise-linear force-velocity curve of a hydraulic damper, Iwnicki (ed.), Handbook of Railway Vehicle
  Dynamics, 2006; the table passes through F(0) = 0, checked by the schema).

``u`` and ``v`` are the relative displacement and velocity of the attachment point on ``body1`` with respect to the
one on ``body0``, in ``body0``'s axes (the axes of the linear element).

All parts are evaluated by one compiled call (:func:`nonlinear_kernel`) on parameters packed once when the object is
built: one row per part (kind, connection, component, table offset and length; two floats) and the tables of the
characteristics concatenated. :meth:`NonlinearConnections.jacobian` adds the tangent stiffness and damping of the
parts to the Jacobian of the implicit solvers (:func:`nonlinear_jacobian_kernel`).
"""
from __future__ import annotations

import numpy as np

from vtsim._jit import kernel
from vtsim.engine.fast_element import ROT_XYZ, increment_map, rotation_kinds
from vtsim.vehicle.topology import SPINNING_KINDS

BLOW_OFF_RESIDUAL_SLOPE = 0.05

# Kinds of the packed parts (column 0 of the integer rows). Those below BLOW_OFF act on the displacement, the others
# on the velocity. SPRING and DAMPER are the linear springs and dampers (vtsim.engine.suspension).
BUMP_STOP, CHARACTERISTIC, SPRING, BLOW_OFF, DAMPER_TABLE, DAMPER = 0, 1, 2, 3, 4, 5


def attachments(topology, conns, reference_positions, origin):
    """Bodies and attachment points of the connections ``conns`` (of ``topology``): ``b0`` (-1 for ground) and
    ``b1``; ``r0`` the point in body0's axes from its centre (global for ground), ``r1`` in body1's (m; on a
    spinning body on its spin axis, as an axlebox sits on the axle); ``u0`` the relative displacement of the two
    points at the initial state (m, vehicle axes: non-zero where the axle point lies off the attachment point)."""
    index = {b.name: i for i, b in enumerate(topology.bodies)}
    m = len(conns)
    origin = np.asarray(origin, dtype=float)
    b0 = np.array([index[c.body0] if c.body0 is not None else -1 for c in conns], dtype=int)
    b1 = np.array([index[c.body1] for c in conns], dtype=int)
    p = np.array([c.position for c in conns], dtype=float).reshape(m, 3) + origin
    ref = np.asarray(reference_positions, dtype=float)
    r1 = p - ref[b1]
    spinning = np.array([topology.bodies[i].kind in SPINNING_KINDS for i in b1], dtype=bool)
    r1[spinning, 0] = 0.0
    r1[spinning, 2] = 0.0
    r0 = np.where(b0[:, None] >= 0, p - ref[np.maximum(b0, 0)], p)
    u0 = (ref[b1] + r1) - p
    return b0, b1, r0, r1, u0


class NonlinearConnections:
    """The nonlinear parts of a vehicle's connections.

    Parameters
    ----------
    topology : vtsim.vehicle.topology.VehicleTopology
    static_forces : ndarray, shape (n_connections, 6)
        Static connection forces (for the characteristics' preload).
    reference_positions : ndarray, shape (B, 3), m
        Global positions of the body centres at the start (the attachment points' local positions follow).
    origin : array of 3, m
        Global position of the vehicle-frame origin at the start.
    """

    def __init__(self, topology, static_forces, reference_positions, origin):
        self.items = [n for n, c in enumerate(topology.connections) if c.is_nonlinear]
        conns = [topology.connections[n] for n in self.items]
        m = len(conns)
        self.count = m
        #: kind of each body's rotation coordinates, as the model's nodes have them
        self.rotation_kinds = rotation_kinds(topology.bodies)
        self.b0, self.b1, self.r0, self.r1, self.u0 = attachments(topology, conns, reference_positions, origin)
        #: per connection: its displacement and velocity in global axes instead of body0's
        self.global_axes = np.zeros(m, dtype=bool)
        # One row per nonlinear part: (connection row, component, parameters).
        bumps = [(i, comp, clear, k) for i, c in enumerate(conns) for comp, clear, k in c.bump_stops]
        self.bump_row = np.array([b[0] for b in bumps], dtype=int)
        self.bump_comp = np.array([b[1] for b in bumps], dtype=int)
        self.bump_clear = np.array([b[2] for b in bumps], dtype=float)
        self.bump_k = np.array([b[3] for b in bumps], dtype=float)
        # Characteristics: each its own table (concatenated for the kernels by _pack).
        self.char = [(i, ch) for i, c in enumerate(conns) for ch in c.characteristics]
        self.char_static = np.array([static_forces[self.items[i], ch[0]] for i, ch in self.char]) if self.char \
            else np.zeros(0)
        blows = [(i, comp, vb, fb) for i, c in enumerate(conns) for comp, vb, fb in c.blow_offs]
        self.blow_row = np.array([b[0] for b in blows], dtype=int)
        self.blow_comp = np.array([b[1] for b in blows], dtype=int)
        self.blow_v = np.array([b[2] for b in blows], dtype=float)
        self.blow_f = np.array([b[3] for b in blows], dtype=float)
        self.damper_char = [(i, dc) for i, c in enumerate(conns) for dc in c.damper_characteristics]
        self._by_item = {n: k for k, n in enumerate(self.items)}
        self._conns = conns
        self._pack()

    def _pack(self):
        """The parameters of all parts as the arrays of the compiled kernels (done once)."""
        rows_i, rows_f, tab_x, tab_y = [], [], [], []
        # the order of the parts is that of the sums of the force (bump stops, characteristics, blow-offs, damper
        # tables), so that parts acting on the same component add up in a fixed order
        for i, comp, clear, k in zip(self.bump_row, self.bump_comp, self.bump_clear, self.bump_k):
            rows_i.append((BUMP_STOP, i, comp, 0, 0))
            rows_f.append((clear, k))
        offset = 0
        for (i, (comp, u_tab, f_tab)), f_static in zip(self.char, self.char_static):
            # F(0) with numpy's clamping at the table ends, as the preload is defined
            f0 = float(np.interp(0.0, u_tab, f_tab))
            rows_i.append((CHARACTERISTIC, i, comp, offset, len(u_tab)))
            rows_f.append((f_static, f0))
            tab_x.extend(u_tab)
            tab_y.extend(f_tab)
            offset += len(u_tab)
        for i, comp, vb, fb in zip(self.blow_row, self.blow_comp, self.blow_v, self.blow_f):
            rows_i.append((BLOW_OFF, i, comp, 0, 0))
            rows_f.append((vb, fb))
        for i, (comp, v_tab, f_tab) in self.damper_char:
            rows_i.append((DAMPER_TABLE, i, comp, offset, len(v_tab)))
            rows_f.append((0.0, 0.0))
            tab_x.extend(v_tab)
            tab_y.extend(f_tab)
            offset += len(v_tab)
        self._set_parts(rows_i, rows_f, tab_x, tab_y)

    def _set_parts(self, rows_i, rows_f, tab_x, tab_y):
        """The kernels' arrays from the packed part rows and the connections' attachments."""
        self._part_i = np.array(rows_i, dtype=np.int64).reshape(-1, 5)
        self._part_f = np.array(rows_f, dtype=float).reshape(-1, 2)
        self._tab_x = np.array(tab_x, dtype=float)
        self._tab_y = np.array(tab_y, dtype=float)
        self._conn_i = np.ascontiguousarray(
            np.stack([self.b0, self.b1, self.global_axes.astype(int)], axis=1).reshape(-1, 3), dtype=np.int64)
        self._conn_f = np.ascontiguousarray(np.stack([self.r0, self.r1, self.u0], axis=1).reshape(-1, 3, 3))
        m = self.count
        # workspace of the kernels, per connection: rotation of body0 (the identity in global axes); the two arms,
        # u and v
        self._work = (np.empty((m, 3, 3)), np.empty((m, 4, 3)))

    def linear_part(self, n: int, stiffness, damping):
        """Stiffness and damping left to Exudyn's linear element of connection ``n``."""
        k = np.array(stiffness, dtype=float)
        d = np.array(damping, dtype=float)
        j = self._by_item.get(n)
        if j is None:
            return k, d
        c = self._conns[j]
        for comp, _, _ in c.characteristics:
            k[comp] = 0.0
        for comp, _, _ in c.blow_offs + c.damper_characteristics:
            d[comp] = 0.0
        return k, d

    def evaluate(self, position, rotation, velocity, omega):
        """Forces and moments of the nonlinear parts on the bodies, in one compiled call.

        Parameters
        ----------
        position : ndarray, shape (B, 3)
            Global positions of the body centres (m).
        rotation : ndarray, shape (B, 3, 3)
            Rotation matrices body -> global.
        velocity : ndarray, shape (B, 3)
            Global velocities of the body centres (m/s).
        omega : ndarray, shape (B, 3)
            Global angular velocities (rad/s).

        Returns
        -------
        force, moment : ndarray, shape (B, 3)
            Global forces (N) and moments about each body's centre (N m).
        """
        nb = position.shape[0]
        if self.count == 0:
            return np.zeros((nb, 3)), np.zeros((nb, 3))
        rot0, kin = self._work
        return nonlinear_kernel(_f64(position), _f64(rotation), _f64(velocity), _f64(omega), self._conn_i,
                                self._conn_f, self._part_i, self._part_f, self._tab_x, self._tab_y, rot0, kin)

    def jacobian(self, position, rotation, velocity, omega, q, f_q, f_v, jac):
        """Add the parts' tangent stiffness and damping to the left-hand-side Jacobian ``jac`` of the solver.

        ``jac`` (6 B, 6 B) receives ``-(f_q dQ/dq + f_v dQ/dq_t)`` of the parts' generalised forces ``Q`` in
        Exudyn's coordinates: per body the global position offset and its rotation coordinates (a spinning body's
        rotation vector, with the body-frame angular velocity and torque; another body's Tait-Bryan angles, with
        their rates and the torque mapped onto them). Each part acts along
        its component direction ``e`` (body0 axes) between the attachment points, whose motion is ``A_b = [I,
        -[a_b]x R_b]`` of the body coordinates (``a_b`` the global arm): the block is ``k g g^T`` with ``g = [A_1^T
        e; -A_0^T e]`` and ``k`` the slope of the part's law (stiffness for bump stops and characteristics, damping
        for blow-offs and damper tables), the rotation columns mapped onto the rotation coordinates (the right
        Jacobian of a rotation vector, ``G`` of the angles, which also maps the angles' rows and rates). The
        turning of ``e`` with body0 and of the arms under the force (terms of the order of the force times the arm,
        small against the stiffness times the arm squared) are left out.

        Parameters
        ----------
        position, rotation, velocity, omega : ndarray
            The body state as in :meth:`evaluate` (m, -, m/s, rad/s; angular velocity global).
        q : ndarray, shape (6 B,)
            Exudyn's ODE2 coordinates (m, rad) for the rotation coordinates.
        f_q, f_v : float
            Factors of the coordinate and velocity derivatives (Exudyn's ``jacobianUserFunction``).
        jac : ndarray, shape (6 B, 6 B)
            Added into, and returned.
        """
        if self.count == 0:
            return jac
        rot0, kin = self._work
        return nonlinear_jacobian_kernel(_f64(position), _f64(rotation), _f64(velocity), _f64(omega), _f64(q),
                                         self.rotation_kinds, float(f_q), float(f_v), self._conn_i, self._conn_f,
                                         self._part_i, self._part_f, self._tab_x, self._tab_y, rot0, kin, jac)

    def part_forces(self, u, v):
        """Forces of the nonlinear parts on ``body1`` (N, body0 axes), shape (m, 3), from the relative displacements
        ``u`` (m) and velocities ``v`` (m/s) of the attachment points, shape (m, 3), both in body0 axes."""
        f = np.zeros((self.count, 3))
        _part_forces(_f64(u), _f64(v), self._part_i, self._part_f, self._tab_x, self._tab_y, f)
        return f


def _f64(a):
    return np.ascontiguousarray(a, dtype=np.float64)


@kernel
def _table(x, tx, ty, off, n):
    """Piecewise-linear interpolation in the table ``tx[off:off+n]``, ``ty[off:off+n]`` with linear extrapolation
    beyond its ends; returns the value and the slope of the segment used (the right one at a node)."""
    if x < tx[off]:
        j = off
    elif x >= tx[off + n - 1]:
        j = off + n - 2
    else:
        lo = off
        hi = off + n - 1
        # bisection for the last node at or left of x
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if tx[mid] <= x:
                lo = mid
            else:
                hi = mid
        j = lo
    slope = (ty[j + 1] - ty[j]) / (tx[j + 1] - tx[j])
    return ty[j] + (x - tx[j]) * slope, slope


@kernel
def _part_law(kind, x, p0, p1, off, n, tx, ty):
    """Force on body1 of one part (N) at its displacement or velocity ``x`` (m, m/s) and the tangent ``-df/dx``
    (stiffness N/m or damping N s/m); ``p0``, ``p1`` its packed parameters (module docstring for the laws)."""
    if kind == BUMP_STOP:
        clear, k = p0, p1
        a = abs(x)
        if a > clear:
            return (-k if x > 0.0 else k) * (a - clear), k
        return 0.0, 0.0
    if kind == CHARACTERISTIC:
        f_static, f0 = p0, p1
        value, slope = _table(x, tx, ty, off, n)
        return f_static - (value - f0), slope
    if kind == SPRING:
        k, f_static = p0, p1
        return f_static - k * x, k
    if kind == DAMPER:
        return -p0 * x, p0
    if kind == BLOW_OFF:
        vb, fb = p0, p1
        c = fb / vb
        a = abs(x)
        if a > vb:
            sign = 1.0 if x > 0.0 else -1.0
            return -sign * (fb + BLOW_OFF_RESIDUAL_SLOPE * c * (a - vb)), BLOW_OFF_RESIDUAL_SLOPE * c
        return -c * x, c
    value, slope = _table(x, tx, ty, off, n)
    return -value, slope


@kernel
def _part_forces(u, v, part_i, part_f, tx, ty, f):
    """Sum the parts' forces on body1 (body0 axes) into ``f`` (m, 3) from ``u``, ``v`` (m, 3)."""
    for p in range(part_i.shape[0]):
        kind, row, comp = part_i[p, 0], part_i[p, 1], part_i[p, 2]
        x = u[row, comp] if kind < BLOW_OFF else v[row, comp]
        fp, _ = _part_law(kind, x, part_f[p, 0], part_f[p, 1], part_i[p, 3], part_i[p, 4], tx, ty)
        f[row, comp] += fp


@kernel
def _connection_states(position, rotation, velocity, omega, conn_i, conn_f, rot0, kin):
    """Per connection: body0's rotation ``rot0`` (identity for ground) and ``kin`` = (arm on body0, arm on body1,
    relative displacement u, relative velocity v), the arms global (m), u and v in body0 axes (m, m/s), or in
    global axes where ``conn_i[j, 2]`` is 1 (``rot0`` then the identity; the arms still turn with the bodies)."""
    d = np.empty(3)
    dv = np.empty(3)
    for j in range(conn_i.shape[0]):
        b0, b1 = conn_i[j, 0], conn_i[j, 1]
        for a in range(3):
            for c in range(3):
                rot0[j, a, c] = rotation[b0, a, c] if b0 >= 0 else (1.0 if a == c else 0.0)
        for a in range(3):
            arm1 = rotation[b1, a, 0] * conn_f[j, 1, 0] + rotation[b1, a, 1] * conn_f[j, 1, 1] \
                + rotation[b1, a, 2] * conn_f[j, 1, 2]
            arm0 = rot0[j, a, 0] * conn_f[j, 0, 0] + rot0[j, a, 1] * conn_f[j, 0, 1] + rot0[j, a, 2] * conn_f[j, 0, 2]
            kin[j, 0, a] = arm0
            kin[j, 1, a] = arm1
        if conn_i[j, 2] == 1:
            # the axes of the displacement are the global ones; the rotation above served for the arm on body0
            for a in range(3):
                for c in range(3):
                    rot0[j, a, c] = 1.0 if a == c else 0.0
        a0, a1 = kin[j, 0], kin[j, 1]
        w1 = omega[b1]
        for a in range(3):
            p1 = position[b1, a] + a1[a]
            p0 = position[b0, a] + a0[a] if b0 >= 0 else conn_f[j, 0, a]
            d[a] = p1 - p0
        # omega x arm, component by component
        v1x = velocity[b1, 0] + (w1[1] * a1[2] - w1[2] * a1[1])
        v1y = velocity[b1, 1] + (w1[2] * a1[0] - w1[0] * a1[2])
        v1z = velocity[b1, 2] + (w1[0] * a1[1] - w1[1] * a1[0])
        if b0 >= 0:
            w0 = omega[b0]
            v0x = velocity[b0, 0] + (w0[1] * a0[2] - w0[2] * a0[1])
            v0y = velocity[b0, 1] + (w0[2] * a0[0] - w0[0] * a0[2])
            v0z = velocity[b0, 2] + (w0[0] * a0[1] - w0[1] * a0[0])
        else:
            v0x = v0y = v0z = 0.0
        dv[0], dv[1], dv[2] = v1x - v0x, v1y - v0y, v1z - v0z
        for c in range(3):
            kin[j, 2, c] = rot0[j, 0, c] * d[0] + rot0[j, 1, c] * d[1] + rot0[j, 2, c] * d[2] - conn_f[j, 2, c]
            kin[j, 3, c] = rot0[j, 0, c] * dv[0] + rot0[j, 1, c] * dv[1] + rot0[j, 2, c] * dv[2]


@kernel
def nonlinear_kernel(position, rotation, velocity, omega, conn_i, conn_f, part_i, part_f, tx, ty, rot0, kin):
    """Global forces (N) and moments about the body centres (N m), shapes (B, 3), of all nonlinear parts.

    ``conn_i`` (m, 2): body0 (-1 for ground) and body1 of each connection; ``conn_f`` (m, 3, 3): local attachment
    point on body0 (global for ground), on body1 (m) and the relative displacement at the initial state (m);
    ``part_i`` (P, 5): kind, connection, component, table offset and length; ``part_f`` (P, 2): the parameters;
    ``tx``, ``ty``: the concatenated tables; ``rot0``, ``kin``: workspace (:func:`_connection_states`).
    """
    nb = position.shape[0]
    m = conn_i.shape[0]
    force = np.zeros((nb, 3))
    moment = np.zeros((nb, 3))
    _connection_states(position, rotation, velocity, omega, conn_i, conn_f, rot0, kin)
    f = np.zeros((m, 3))
    _part_forces(kin[:, 2], kin[:, 3], part_i, part_f, tx, ty, f)
    fg = np.empty(3)
    for j in range(m):
        b0, b1 = conn_i[j, 0], conn_i[j, 1]
        for a in range(3):
            fg[a] = rot0[j, a, 0] * f[j, 0] + rot0[j, a, 1] * f[j, 1] + rot0[j, a, 2] * f[j, 2]
        a1 = kin[j, 1]
        force[b1, 0] += fg[0]
        force[b1, 1] += fg[1]
        force[b1, 2] += fg[2]
        moment[b1, 0] += a1[1] * fg[2] - a1[2] * fg[1]
        moment[b1, 1] += a1[2] * fg[0] - a1[0] * fg[2]
        moment[b1, 2] += a1[0] * fg[1] - a1[1] * fg[0]
        if b0 >= 0:
            a0 = kin[j, 0]
            force[b0, 0] -= fg[0]
            force[b0, 1] -= fg[1]
            force[b0, 2] -= fg[2]
            moment[b0, 0] -= a0[1] * fg[2] - a0[2] * fg[1]
            moment[b0, 1] -= a0[2] * fg[0] - a0[0] * fg[2]
            moment[b0, 2] -= a0[0] * fg[1] - a0[1] * fg[0]
    return force, moment


@kernel
def add_direction_block(jac, body, nbody, g, gq, q, rot_kind, Jr, factor, stiffness):
    """Add ``factor g g^T`` of one direction of a connection into ``jac`` (6 B, 6 B): ``g[s]`` (6,) the direction's
    rows on ``body[s]`` (``nbody`` of 1 or 2) in global translation and body-frame rotation, mapped here onto
    Exudyn's rotation coordinates (``increment_map``; the Tait-Bryan angles' rates and generalised forces go
    through the same ``G`` as their increments); the columns are the coordinates' (``stiffness``) or the
    velocities' (damping). ``gq``, ``Jr``: workspace; ``g`` is changed."""
    for s in range(nbody):
        b = body[s]
        o = 6 * b
        increment_map(rot_kind[b], q[o + 3], q[o + 4], q[o + 5], Jr)
        for a in range(3):
            gq[s, a] = g[s, a]
            gq[s, 3 + a] = Jr[0, a] * g[s, 3] + Jr[1, a] * g[s, 4] + Jr[2, a] * g[s, 5]
        if rot_kind[b] == ROT_XYZ:
            for a in range(3):
                g[s, 3 + a] = gq[s, 3 + a]
    cols = gq if stiffness else g
    for s in range(nbody):
        o_r = 6 * body[s]
        for t in range(nbody):
            o_c = 6 * body[t]
            for i in range(6):
                gi = factor * g[s, i]
                for k in range(6):
                    jac[o_r + i, o_c + k] += gi * cols[t, k]


@kernel
def nonlinear_jacobian_kernel(position, rotation, velocity, omega, q, rot_kind, f_q, f_v, conn_i, conn_f, part_i,
                              part_f, tx, ty, rot0, kin, jac):
    """Add ``-(f_q dQ/dq + f_v dQ/dq_t)`` of the nonlinear parts into ``jac`` (6 B, 6 B) and return it (see
    :meth:`NonlinearConnections.jacobian`; arguments as in :func:`nonlinear_kernel`, ``q`` the ODE2 coordinates,
    ``rot_kind`` the kind of each body's rotation coordinates, ``ROT_VECTOR`` or ``ROT_XYZ`` of
    :mod:`vtsim.engine.fast_element`)."""
    _connection_states(position, rotation, velocity, omega, conn_i, conn_f, rot0, kin)
    g = np.zeros((2, 6))    # g of body1 and body0 (the latter with its minus sign): rows, velocity columns
    gq = np.zeros((2, 6))   # the same with the rotation entries mapped to the rotation coordinates
    body = np.empty(2, dtype=np.int64)
    Jr = np.empty((3, 3))
    for p in range(part_i.shape[0]):
        kind, row, comp = part_i[p, 0], part_i[p, 1], part_i[p, 2]
        x = kin[row, 2, comp] if kind < BLOW_OFF else kin[row, 3, comp]
        _, tangent = _part_law(kind, x, part_f[p, 0], part_f[p, 1], part_i[p, 3], part_i[p, 4], tx, ty)
        if tangent == 0.0:
            continue
        # stiffness enters the coordinate derivative, damping the velocity derivative
        factor = f_q * tangent if kind < BLOW_OFF else f_v * tangent
        if factor == 0.0:
            continue
        body[0], body[1] = conn_i[row, 1], conn_i[row, 0]
        e0, e1, e2 = rot0[row, 0, comp], rot0[row, 1, comp], rot0[row, 2, comp]
        nbody = 2 if body[1] >= 0 else 1
        for s in range(nbody):
            b = body[s]
            arm = kin[row, 1 - s]
            sign = 1.0 if s == 0 else -1.0
            # A_b^T e = [e; R_b^T (arm x e)]
            cx = arm[1] * e2 - arm[2] * e1
            cy = arm[2] * e0 - arm[0] * e2
            cz = arm[0] * e1 - arm[1] * e0
            g[s, 0], g[s, 1], g[s, 2] = sign * e0, sign * e1, sign * e2
            for a in range(3):
                g[s, 3 + a] = sign * (rotation[b, 0, a] * cx + rotation[b, 1, a] * cy + rotation[b, 2, a] * cz)
        add_direction_block(jac, body, nbody, g, gq, q, rot_kind, Jr, factor, kind < BLOW_OFF)
    return jac
