"""Compiled kernels of the flexible track's rail beam: Hermite shape functions and the rail motion under the wheels.

One copy of the beam element's shape functions (:func:`beam_shape_kernel`): :mod:`vtsim.track.structure` integrates
its element matrices with them, and the engine evaluates the rail motion at the wheels with them
(:func:`condensed_rail_kernel`, once per evaluation of the vehicle's forces, where numpy's per-call overhead on
arrays of a few wheels cost more than the wheel-rail element itself; :func:`compliance_kernel`, once per step) and
the track channels under the wheels (:func:`track_channels_kernel`).

Element DOFs ``[v1, v1', w1, w1', phi1, v2, v2', w2, w2', phi2]`` (lateral and vertical displacement of the beam axis,
their slopes d/dx, roll), over an element of length ``le`` and local coordinate ``xi = (x - x1) / le`` in [0, 1]:
cubic Hermite polynomials for v and w, linear for phi.
"""
from __future__ import annotations

import math

import numpy as np

from vtsim._jit import kernel

#: DOFs per beam node: v, dv/dx, w, dw/dx, phi.
NODE_DOFS = 5


@kernel(inline="always")
def _fill_shape(xi, le, N, dN):
    """Shape functions ``N`` (3, 10) and their d/dx ``dN`` (1/m) at one local coordinate (``N``, ``dN`` zeroed)."""
    x2 = xi * xi
    x3 = x2 * xi
    h0 = 1.0 - 3.0 * x2 + 2.0 * x3
    h1 = le * (xi - 2.0 * x2 + x3)
    h2 = 3.0 * x2 - 2.0 * x3
    h3 = le * (x3 - x2)
    d0 = (6.0 * x2 - 6.0 * xi) / le
    d1 = 1.0 - 4.0 * xi + 3.0 * x2
    d2 = (6.0 * xi - 6.0 * x2) / le
    d3 = 3.0 * x2 - 2.0 * xi
    # v: columns 0, 1, 5, 6; w: columns 2, 3, 7, 8; phi (linear): columns 4, 9
    for row, c in ((0, 0), (1, 2)):
        N[row, c] = h0
        N[row, c + 1] = h1
        N[row, c + 5] = h2
        N[row, c + 6] = h3
        dN[row, c] = d0
        dN[row, c + 1] = d1
        dN[row, c + 5] = d2
        dN[row, c + 6] = d3
    N[2, 4] = 1.0 - xi
    N[2, 9] = xi
    dN[2, 4] = -1.0 / le
    dN[2, 9] = 1.0 / le


@kernel
def beam_shape_kernel(xi, le, N, dN):
    """Shape functions of one beam element at the local coordinates ``xi`` (P,), in [0, 1].

    Parameters
    ----------
    xi : ndarray (P,)
    le : float, m
        Element length.
    N, dN : ndarray (P, 3, 10), zeroed
        Filled with the rows v, w, phi over the element DOFs, and their d/dx (1/m).
    """
    for p in range(xi.shape[0]):
        _fill_shape(xi[p], le, N[p], dN[p])


@kernel(inline="always")
def _wheel_shapes(x, rail, le, n_nodes, local, dofs, N, dN):
    """Element DOFs and shape functions at each wheel; returns the first wheel with a DOF outside ``local``, or -1."""
    bad = -1
    for w in range(x.shape[0]):
        e = int(math.floor(x[w] / le))
        e = min(max(e, 0), n_nodes - 2)
        xi = min(max(x[w] / le - e, 0.0), 1.0)
        N[w, :, :] = 0.0
        dN[w, :, :] = 0.0
        _fill_shape(xi, le, N[w], dN[w])
        for j in range(2 * NODE_DOFS):
            node = e if j < NODE_DOFS else e + 1
            d = (2 * node + rail[w]) * NODE_DOFS + j % NODE_DOFS
            dofs[w, j] = d
            if local[d] < 0 and bad < 0:
                bad = w
    return bad


@kernel
def compliance_kernel(x, rail, le, n_nodes, local, ainv, hb, dofs, N, dN, S, dS):
    """The track's compliance over one step at the wheels, ``S = hb N A^-1 N^T`` (3 W, 3 W), and the slopes it
    gives, ``dS = hb dN A^-1 N^T``: the rail's v, w and phi at each wheel (rows) under the lateral and vertical force
    and the moment about the rail axis at each wheel (columns), for :func:`condensed_rail_kernel`.

    Parameters
    ----------
    x, rail, le, n_nodes, local, dofs, N, dN
        As for :func:`condensed_rail_kernel` (``dofs``, ``N``, ``dN`` are filled).
    ainv : ndarray (n, n)
        ``A^-1`` on the DOFs the wheels can reach (order of ``local``), ``A`` the track integrator's matrix.
    hb : float, s^2
        ``h^2 beta`` of the step.
    S, dS : ndarray (3 W, 3 W)
        Filled (m/N, rad/(N m); their slopes per metre).

    Returns
    -------
    int
        -1, or the first wheel whose element has a DOF outside ``ainv``.
    """
    bad = _wheel_shapes(x, rail, le, n_nodes, local, dofs, N, dN)
    if bad >= 0:
        return bad
    nw, nd = dofs.shape
    m = nw * nd
    K = np.empty(m, dtype=np.int64)
    for w in range(nw):
        for j in range(nd):
            K[w * nd + j] = local[dofs[w, j]]
    # A^-1 on the wheels' element DOFs, then times N^T
    T = np.zeros((m, 3 * nw))
    for i in range(m):
        row = ainv[K[i]]
        for v in range(nw):
            for p in range(3):
                acc = 0.0
                for j in range(nd):
                    acc += row[K[v * nd + j]] * N[v, p, j]
                T[i, 3 * v + p] = acc
    for w in range(nw):
        for r in range(3):
            for c in range(3 * nw):
                a = 0.0
                d = 0.0
                for i in range(nd):
                    a += N[w, r, i] * T[w * nd + i, c]
                    d += dN[w, r, i] * T[w * nd + i, c]
                S[3 * w + r, c] = hb * a
                dS[3 * w + r, c] = hb * d
    return -1


@kernel
def condensed_rail_kernel(x, rail, le, n_nodes, head_height, wheel_height, X, q0, v0, S_inv, dS, c, local, rows,
                          irr, dofs, N, dN, x0, g):
    """Rail motion at the wheels within one time step of the track's integrator, into the element's rail offsets.

    The track is linear and integrated by the generalised-alpha method (:mod:`vtsim.engine.track_integrator`):
    within a step its displacements are those predicted without this step's wheel loads, ``q0``, plus
    ``h^2 beta A^-1 f`` for the nodal loads ``f`` of the wheels (``A`` the method's constant iteration matrix), and
    its velocities ``v0`` plus ``c`` times that, ``c = gamma / (h beta)``. Condensed on the wheels' rail points, the
    rail's lateral and vertical displacement and roll of the beam axis at the wheels (``X``, three per wheel) are
    ``X = x0 + S g``, with ``S`` the track's compliance over the step (:func:`compliance_kernel`) and ``g`` the loads
    on the rails (lateral and vertical force, moment about the rail axis, per wheel). The vehicle's solver takes
    ``X`` as coordinates; this kernel forms ``x0`` at the wheels' positions, the loads ``g = S^-1 (X - x0)`` that go
    with ``X``, the rail's slopes (``dS g`` added to the predicted ones) and velocities there, and the rail offsets
    of the element.

    Parameters
    ----------
    x : ndarray (W,), m
        Wheel positions relative to the window start, in [0, length].
    rail : ndarray (W,) int64
        0 = left rail, 1 = right rail.
    le : float, m
        Rail element length (uniform node spacing).
    n_nodes : int
        Rail nodes per rail.
    head_height : float, m
        Running surface above the beam axis: the head's material moves laterally by ``v - head_height * phi``.
    wheel_height : ndarray (W,), m
        Height of each wheel's reference point above the running surface. A rail rolled by phi about its axis is,
        seen from the rail, a wheel rolled by -phi about that axis: a roll of the wheel about its own centre (the
        relative roll the contact table takes) and a lateral shift of the wheel by (head height + wheel height)
        phi; the lateral offset and its slope take that whole arm, the material velocity the head's (0: the head's
        own motion).
    X : ndarray (3 W,)
        The rail's v (m), w (m) and phi (rad) at each wheel: the vehicle solver's coordinates.
    q0, v0 : ndarray (n,)
        Predicted displacements and velocities of the rail DOFs the wheels can reach (order of ``local``).
    S_inv, dS : ndarray (3 W, 3 W)
        The inverse of the compliance and the slopes' compliance of the step (:func:`compliance_kernel`).
    c : float, 1/s
        ``gamma / (h beta)``; 0: no step (the state at the end of the last one, ``q0``, ``v0``, and ``X`` as
        given; ``g`` is zero and ``S_inv``, ``dS`` are not read).
    local : ndarray (n_dof,) int64
        Position of each structure DOF in ``q0`` (-1: not available).
    rows : ndarray (7,) int64
        Rows of ``irr`` for head lateral, vertical, lateral slope, vertical slope, roll, lateral velocity, vertical
        velocity.
    irr : ndarray (n_rows, W)
        Rail offsets, added to.
    dofs : ndarray (W, 10) int64
        Filled with the structure DOFs of each wheel's element.
    N, dN : ndarray (W, 3, 10)
        Filled with the shape functions at each wheel and their d/dx (1/m).
    x0 : ndarray (3 W,)
        Filled with the predicted motion at the wheels.
    g : ndarray (3 W,)
        Filled with the loads on the rails (N, N m).

    Returns
    -------
    int
        -1, or the first wheel whose element has a DOF outside ``q0`` (nothing is then added to ``irr``).
    """
    bad = _wheel_shapes(x, rail, le, n_nodes, local, dofs, N, dN)
    if bad >= 0:
        return bad
    nw = x.shape[0]
    n3 = 3 * nw
    xt = np.zeros(n3)
    sl = np.zeros(n3)
    x0[:] = 0.0
    for w in range(nw):
        for j in range(2 * NODE_DOFS):
            k = local[dofs[w, j]]
            a = q0[k]
            b = v0[k]
            for r in range(3):
                x0[3 * w + r] += N[w, r, j] * a
                xt[3 * w + r] += N[w, r, j] * b
                sl[3 * w + r] += dN[w, r, j] * a
    g[:] = 0.0
    if c > 0.0:
        for r in range(n3):
            acc = 0.0
            for p in range(n3):
                acc += S_inv[r, p] * (X[p] - x0[p])
            g[r] = acc
        for r in range(n3):
            acc = 0.0
            for p in range(n3):
                acc += dS[r, p] * g[p]
            sl[r] += acc
            xt[r] += c * (X[r] - x0[r])
    for w in range(nw):
        arm = head_height + wheel_height[w]
        b = 3 * w
        irr[rows[0], w] += X[b] - arm * X[b + 2]
        irr[rows[1], w] += X[b + 1]
        irr[rows[2], w] += sl[b] - arm * sl[b + 2]
        irr[rows[3], w] += sl[b + 1]
        irr[rows[4], w] += X[b + 2]
        irr[rows[5], w] += xt[b] - head_height * xt[b + 2]
        irr[rows[6], w] += xt[b + 1]
    return -1


def beam_shape(xi, le):
    """Shape functions of one beam element at local coordinates ``xi`` (any shape) in [0, 1].

    Returns ``N, dN`` of shape ``xi.shape + (3, 10)`` (:func:`beam_shape_kernel`); ``dN`` is d/dx (1/m).
    """
    xi = np.asarray(xi, dtype=float)
    flat = np.ascontiguousarray(xi.reshape(-1))
    N = np.zeros((flat.size, 3, 2 * NODE_DOFS))
    dN = np.zeros((flat.size, 3, 2 * NODE_DOFS))
    beam_shape_kernel(flat, float(le), N, dN)
    return N.reshape(xi.shape + (3, 2 * NODE_DOFS)), dN.reshape(xi.shape + (3, 2 * NODE_DOFS))


#: Rows of :func:`track_channels_kernel`'s output.
CHANNEL_ROWS = ("rail_vertical", "rail_lateral", "rail_head_lateral", "rail_roll", "rail_vertical_velocity",
                "rail_lateral_velocity", "support_position", "support_force_vertical", "support_force_lateral",
                "seat_vertical", "foundation_force_vertical", "foundation_pressure")


@kernel(inline="always")
def _combination(q, dofs, coef, k, r):
    s = 0.0
    for j in range(dofs.shape[2]):
        s += q[dofs[k, r, j]] * coef[k, r, j]
    return s


@kernel
def track_channels_kernel(q, q_t, x, rail, le, n_nodes, head_height, support_spacing, x_supports, pad_v, pad_v_c,
                          pad_l, pad_l_c, seat, seat_c, found, found_c, pad_values, found_values, out):
    """The track's responses under each wheel, one column per wheel, rows :data:`CHANNEL_ROWS`
    (:meth:`vtsim.track.structure.TrackStructure.channels` documents them).

    Parameters
    ----------
    q, q_t : ndarray (n_dof,)
    x : ndarray (P,), m
        Positions relative to the window start.
    rail : ndarray (P,) int64
    le, n_nodes, head_height
        Rail element length (m), nodes per rail, running surface above the beam axis (m).
    support_spacing : float, m
    x_supports : ndarray (S,), m
    pad_v, pad_v_c, pad_l, pad_l_c, seat, seat_c, found, found_c : ndarray (S, 2, n)
        DOFs and coefficients of the vertical and lateral pad deflection, the rail seat's vertical displacement and
        the foundation's deflection at each support and rail.
    pad_values : ndarray (4,)
        Pad stiffness and damping, vertical then lateral (N/m, N s/m).
    found_values : ndarray (3,)
        Foundation stiffness and damping and the factor from the foundation's stress to a force.
    out : ndarray (12, P)
        Filled.
    """
    Nw = np.zeros((3, 2 * NODE_DOFS))
    dNw = np.zeros((3, 2 * NODE_DOFS))
    n_sup = x_supports.shape[0]
    kz, cz, ky, cy = pad_values[0], pad_values[1], pad_values[2], pad_values[3]
    kf, cf, factor = found_values[0], found_values[1], found_values[2]
    for w in range(x.shape[0]):
        e = int(math.floor(x[w] / le))
        e = min(max(e, 0), n_nodes - 2)
        xi = min(max(x[w] / le - e, 0.0), 1.0)
        Nw[:, :] = 0.0
        dNw[:, :] = 0.0
        _fill_shape(xi, le, Nw, dNw)
        u0 = u1 = u2 = 0.0
        t0 = t1 = t2 = 0.0
        for j in range(2 * NODE_DOFS):
            node = e if j < NODE_DOFS else e + 1
            d = (2 * node + rail[w]) * NODE_DOFS + j % NODE_DOFS
            u0 += Nw[0, j] * q[d]
            u1 += Nw[1, j] * q[d]
            u2 += Nw[2, j] * q[d]
            t0 += Nw[0, j] * q_t[d]
            t1 += Nw[1, j] * q_t[d]
            t2 += Nw[2, j] * q_t[d]
        k = int(np.rint(x[w] / support_spacing - 0.5))
        k = min(max(k, 0), n_sup - 1)
        r = rail[w]
        dv = _combination(q, pad_v, pad_v_c, k, r)
        dv_t = _combination(q_t, pad_v, pad_v_c, k, r)
        dl = _combination(q, pad_l, pad_l_c, k, r)
        dl_t = _combination(q_t, pad_l, pad_l_c, k, r)
        df = _combination(q, found, found_c, k, r)
        df_t = _combination(q_t, found, found_c, k, r)
        foundation = -(kf * df + cf * df_t)
        out[0, w] = u1
        out[1, w] = u0
        out[2, w] = u0 - head_height * u2
        out[3, w] = u2
        out[4, w] = t1
        out[5, w] = t0
        out[6, w] = x_supports[k]
        out[7, w] = -(kz * dv + cz * dv_t)
        out[8, w] = -(ky * dl + cy * dl_t)
        out[9, w] = _combination(q, seat, seat_c, k, r)
        out[10, w] = foundation * factor
        out[11, w] = foundation
