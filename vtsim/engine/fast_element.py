"""The wheel–rail element's one implementation: a compiled kernel (numba) per force evaluation.

One call does, for all wheels and their contact slots, the projection on the track, the table interpolation of the
contact points (:class:`vtsim.geometry.ContactTable`), the kinematics and creepages, the contact model, the normal
damping and the body loads, as scalar loops over wheels and slots (a numpy formulation of the same work cost about
1.4 ms for a car of 8 wheels, almost all of it the overhead of some 300 small array operations).

The contact physics is not here: every loaded slot goes to :func:`vtsim.contact.patch_solver.solve_patch`, the
chain of the contact models' own kernels that :meth:`vtsim.contact.ContactModel.solve` runs too. A right wheel is
solved as the mirror image of a left wheel (its pair coordinates: creepage ``eta`` and spin ``phi`` change sign, so
do the lateral force and the spin moment that come back), so that its geometry strips, which the contact table
holds for a left wheel, and its creepages are in one frame.

The per-contact results go to :attr:`WheelRailElement.last` as a :class:`FastLast` mapping of named arrays; the
objects the recorder reads (``contact_points``, ``patches``) are built on first access, and on recording steps the
loaded slots are solved again with their distributions by ``ContactModel.solve``. ``NUMBA_DISABLE_JIT=1`` runs the
same code as Python.
"""
from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from vtsim._jit import kernel
from vtsim.contact import patch_solver as ps
from vtsim.contact.patch import PatchSet
from vtsim.contact.kalker import creep_coefficients_patch
from vtsim.contact.patch_solver import (HERTZ, P_FORCE_X, P_FORCE_Y, P_FRICTION_MEAN, P_NORMAL_FORCE,
                                        P_PEAK_PRESSURE, P_PENETRATION, P_SEMI_AXIS_A, P_SEMI_AXIS_B, P_SPIN_MOMENT,
                                        solve_patch)
from vtsim.engine.wheel_rail import MIN_CURVATURE
from vtsim.geometry.contact_points import INACTIVE_FILL, N_SLOTS, ContactPoints
from vtsim.geometry.table import _PACK, ContactTable, slice_weight
from vtsim.vehicle.topology import SPINNING_KINDS

# Columns of the packed contact table (vtsim.geometry.table._PACK) the kernel reads.
_TABLE_FIELDS = ["gap", "y_wheel", "y_rail", "z_rail", "rolling_radius", "contact_angle", "x_shift", "curvature_x",
                 "curvature_y", "separation_curvature", "rail_curvature", "position_x", "position_y", "position_z",
                 "normal_x", "normal_y", "normal_z", "dr_tan", "active"]
(_GAP, _YW, _YR, _ZR, _RR, _ANG, _XS, _CX, _CY, _SEPC, _RAILC, _PX, _PY, _PZ, _NX, _NY, _NZ, _DRT,
 _ACT) = range(len(_TABLE_FIELDS))
_N_TABLE_FIELDS = len(_TABLE_FIELDS)

# Rows of the per-contact output ``sc`` (n_rows, W, K).
_SC_NAMES = ["gap", "y_wheel", "y_rail", "z_rail", "rolling_radius", "contact_angle", "x_shift", "curvature_x",
             "curvature_y", "separation_curvature", "rail_curvature", "cp_active", "creepage_x", "creepage_y",
             "spin", "normal_force", "force_x", "force_y", "spin_moment", "scale", "live", "p_normal_force",
             "p_force_x", "p_force_y", "p_spin_moment", "p_penetration", "p_semi_axis_a", "p_semi_axis_b",
             "p_peak_pressure", "p_friction_mean", "approach_rate"]
SC = {name: i for i, name in enumerate(_SC_NAMES)}
(SC_GAP, SC_Y_WHEEL, SC_Y_RAIL, SC_Z_RAIL, SC_ROLLING_RADIUS, SC_CONTACT_ANGLE, SC_X_SHIFT, SC_CURVATURE_X,
 SC_CURVATURE_Y, SC_SEPARATION_CURVATURE, SC_RAIL_CURVATURE, SC_CP_ACTIVE, SC_CREEPAGE_X, SC_CREEPAGE_Y, SC_SPIN,
 SC_NORMAL_FORCE, SC_FORCE_X, SC_FORCE_Y, SC_SPIN_MOMENT, SC_SCALE, SC_LIVE, SC_P_NORMAL_FORCE, SC_P_FORCE_X,
 SC_P_FORCE_Y, SC_P_SPIN_MOMENT, SC_P_PENETRATION, SC_P_SEMI_AXIS_A, SC_P_SEMI_AXIS_B, SC_P_PEAK_PRESSURE,
 SC_P_FRICTION_MEAN, SC_APPROACH_RATE) = range(len(_SC_NAMES))
_N_SC = len(_SC_NAMES)
# Rows of the per-wheel output ``wh`` (n_rows, W).
#: Rows of the rail-offset input of the element kernel (per wheel): lateral and vertical offset of the rail head
#: (m), their slopes along the track, the rail's roll (rad) and the lateral and vertical velocity of its material
#: (m/s). Irregularities fill the first four; a flexible track adds its elastic motion to all seven.
IRR_DY, IRR_DZ, IRR_SLOPE_Y, IRR_SLOPE_Z, IRR_ROLL, IRR_VY, IRR_VZ = range(7)
N_IRR = 7

_WH_NAMES = ["s", "speed", "speed_safe", "dy", "dz", "roll", "yaw"]
WH = {name: i for i, name in enumerate(_WH_NAMES)}
WH_S, WH_SPEED, WH_SPEED_SAFE, WH_DY, WH_DZ, WH_ROLL, WH_YAW = range(len(_WH_NAMES))
# Blocks of the vector output ``vec`` (5, W, K, 3).
_VEC_NAMES = ["cp_position", "cp_normal", "force_global", "position_global", "normal_global"]
V_CP_POSITION, V_CP_NORMAL, V_FORCE_GLOBAL, V_POSITION_GLOBAL, V_NORMAL_GLOBAL = range(len(_VEC_NAMES))

#: Status codes of the kernel (:meth:`FastElement.evaluate` raises with a message for each).
OK, TABLE_RANGE, NOT_FINITE, BAD_STRIPS = 0, 1, 2, 3
_STRIP_GAP_FILL = float(INACTIVE_FILL["strip_gap"])



# ================================================================================= element kernels
@kernel
def _track_frame(s, trk, s0, step, inv_step, n, origin, rot):
    """Track frame at ``s`` (as :meth:`vtsim.engine.wheel_rail.TrackFrameTable.frame`) into origin (3,), rot (3, 3)."""
    u = (s - s0) * inv_step
    j = int(u)
    if j < 0:
        j = 0
    if j > n - 2:
        j = n - 2
    t = u - j
    h = step
    psi0, psi1 = trk[3, j], trk[3, j + 1]
    c0, s0_, c1, s1 = math.cos(psi0), math.sin(psi0), math.cos(psi1), math.sin(psi1)
    t2, t3 = t * t, t * t * t
    h00, h10, h01, h11 = 2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2
    origin[0] = h00 * trk[0, j] + h10 * h * c0 + h01 * trk[0, j + 1] + h11 * h * c1
    origin[1] = h00 * trk[1, j] + h10 * h * s0_ + h01 * trk[1, j + 1] + h11 * h * s1
    origin[2] = trk[2, j] + t * (trk[2, j + 1] - trk[2, j])
    psi = psi0 + t * (psi1 - psi0)
    phi = trk[4, j] + t * (trk[4, j + 1] - trk[4, j])
    cp, sp, cf, sf = math.cos(psi), math.sin(psi), math.cos(phi), math.sin(phi)
    rot[0, 0], rot[0, 1], rot[0, 2] = cp, -sp * cf, sp * sf
    rot[1, 0], rot[1, 1], rot[1, 2] = sp, cp * cf, -cp * sf
    rot[2, 0], rot[2, 1], rot[2, 2] = 0.0, sf, cf


@kernel
def project_kernel(position, rotation, s_guess, w_body, w_f, trk, trk_p):
    """Wheel reference points and their track coordinate (as :meth:`WheelRailElement.project`).

    Returns ``(centre (W, 3), s (W,), origin (W, 3), rot (W, 3, 3))``.
    """
    nw = w_body.shape[0]
    centre = np.empty((nw, 3))
    for w in range(nw):
        b = w_body[w]
        for i in range(3):
            centre[w, i] = position[b, i] + rotation[b, i, 1] * w_f[w, 1]
    s0, step, inv_step, n = trk_p[0], trk_p[1], trk_p[2], int(trk_p[3])
    s = s_guess.copy()
    origin = np.empty((nw, 3))
    rot = np.empty((nw, 3, 3))
    for w in range(nw):
        # Newton on (centre - origin(s)) . t_x(s) = 0; the frame is always evaluated at the final s: a frame
        # kept from the guess would lag the rail's cant and heading by (s - guess) times their rates (in a
        # transition curve 1.6 urad of roll per mm, 650 N of wheel load on the metro car)
        for _ in range(4):
            _track_frame(s[w], trk, s0, step, inv_step, n, origin[w], rot[w])
            ds = ((centre[w, 0] - origin[w, 0]) * rot[w, 0, 0] + (centre[w, 1] - origin[w, 1]) * rot[w, 1, 0]
                  + (centre[w, 2] - origin[w, 2]) * rot[w, 2, 0])
            s[w] = s[w] + ds
            if abs(ds) < 1e-7:
                break
        _track_frame(s[w], trk, s0, step, inv_step, n, origin[w], rot[w])
    return centre, s, origin, rot


@kernel
def _combine_slices(tmp, t, src_a, src_b, K):
    """Which slots of the two roll slices ``tmp`` (2, K, F) make each output slot (``src_a``, ``src_b``: slot
    in slice 0 and in slice 1, -1 for none): a slot both hold, from both; a contact that slice 0 alone holds in
    slot ``i`` and slice 1 alone in slot ``j`` (a tread-to-flange switch carried at other nodes of the two slices),
    from both, in slot ``i`` if ``t < 0.5`` else ``j``; a slot that one slice alone holds, from it if it is the
    nearer slice (``t < 0.5`` for slice 0), else inactive."""
    for k in range(K):
        a = tmp[0, k, _ACT] > 1.0 - 1e-9
        b = tmp[1, k, _ACT] > 1.0 - 1e-9
        src_a[k] = k if a else -1
        src_b[k] = k if b else -1
    for i in range(K):
        if src_a[i] == i and src_b[i] < 0:
            for j in range(K):
                if j != i and src_b[j] == j and src_a[j] < 0 and tmp[0, j, _ACT] <= 1.0 - 1e-9:
                    # one contact in two slots: into the nearer slice's slot
                    if t < 0.5:
                        src_b[i] = j
                        src_b[j] = -1
                    else:
                        src_a[j] = i
                        src_a[i] = -1
                    break
    for k in range(K):
        # a contact that one slice alone holds is kept while that slice is the nearer: on a node the result is
        # the node's own, as read without the other slice
        if src_a[k] >= 0 and src_b[k] < 0 and t >= 0.5:
            src_a[k] = -1
        elif src_b[k] >= 0 and src_a[k] < 0 and t < 0.5:
            src_b[k] = -1


@kernel
def _element_core(position, rotation, velocity, omega, centre, s, origin, rot, irr, has_irr, wheels, table,
                  model, outputs):
    """Contact forces of all wheels for one state (as :meth:`WheelRailElement.evaluate`, forces only).

    ``wheels`` = ``(w_body, w_fric, w_f, scal)``: body and friction model of each wheel, ``(side, lateral
    position, nominal height)`` per wheel, ``(nominal half spacing, normal damping, least curvature)``;
    ``table`` = ``(packed, tab_dims, tab_i, tab_f, fill, strips)``: the contact table (see :class:`FastElement`);
    ``model`` = ``(code, settings, tables, friction, workspace)`` of :mod:`vtsim.contact.patch_solver`;
    ``outputs`` = the zeroed ``fm (2, B, 3)``, ``wh (7, W)``, ``sc (31, W, K)``, ``vec (5, W, K, 3)`` and the
    interpolated geometry strips ``st (W, K, 4, m)`` of the strip models. Returns the status and the wheel it
    concerns (-1 for success).
    """
    w_body, w_fric, w_f, scal = wheels
    nhs, damping, min_curv = scal[0], scal[1], scal[2]
    packed, tab_dims, tab_i, tab_f, fill, strips = table
    code, settings, tabs, fric, ws = model
    fm, wh, sc, vec, st = outputs
    nmod = code[0]
    nw = w_body.shape[0]
    K = N_SLOTS
    F = _N_TABLE_FIELDS
    status = OK
    D = tab_dims.shape[0]          # the table's axes among dy and yaw with more than one node
    r0 = tab_f[3 * D]
    roll0, inv_hroll, h_roll, n_roll = tab_f[3 * D + 1], tab_f[3 * D + 2], tab_f[3 * D + 3], int(tab_f[3 * D + 4])
    linear_roll = tab_f[3 * D + 5] > 0.5   # ContactTable.roll_weight == "linear"
    m = st.shape[3]
    X = np.empty(2)
    ti = np.empty(2)
    wts = np.empty(4)
    res = np.empty((K, F))
    tmp = np.empty((2, K, F))
    tst = np.empty((2, K, 4, max(m, 1)))
    src_a = np.empty(K, dtype=np.int64)
    src_b = np.empty(K, dtype=np.int64)
    pout = np.zeros(ps.N_OUT)
    for w in range(nw):
        b = w_body[w]
        side = w_f[w, 0]
        T = rot[w]
        # wheel centre in track axes, axle in track axes
        d0 = centre[w, 0] - origin[w, 0]
        d1 = centre[w, 1] - origin[w, 1]
        d2 = centre[w, 2] - origin[w, 2]
        rel1 = T[0, 1] * d0 + T[1, 1] * d1 + T[2, 1] * d2
        rel2 = T[0, 2] * d0 + T[1, 2] * d1 + T[2, 2] * d2
        dy = rel1 - side * nhs
        dz = rel2 - w_f[w, 2]
        if has_irr:
            dy = dy - irr[0, w]
            dz = dz - irr[1, w]
        ax0, ax1, ax2 = rotation[b, 0, 1], rotation[b, 1, 1], rotation[b, 2, 1]
        at0 = T[0, 0] * ax0 + T[1, 0] * ax1 + T[2, 0] * ax2
        at1 = T[0, 1] * ax0 + T[1, 1] * ax1 + T[2, 1] * ax2
        at2 = T[0, 2] * ax0 + T[1, 2] * ax1 + T[2, 2] * ax2
        yaw = math.atan2(-at0, at1)
        roll = math.asin(min(max(at2, -1.0), 1.0))
        rail_roll_p = 0.0
        if has_irr:
            roll = roll - irr[4, w]   # relative to a rolled (flexible) rail
            rail_roll_p = side * irr[4, w]   # the rail's roll in pair coordinates
        c_rr = math.cos(rail_roll_p)
        s_rr = math.sin(rail_roll_p)
        wh[WH_S, w] = s[w]
        wh[WH_DY, w] = dy
        wh[WH_DZ, w] = dz
        wh[WH_ROLL, w] = roll
        wh[WH_YAW, w] = yaw

        # ---- contact points from the table (pair coordinates: the right wheel mirrored)
        dy_p = side * dy
        phi_p = side * roll
        yaw_p = side * yaw
        # the two roll slices around phi_p and the weight of the second (slice_weight; one slice in a table
        # without a roll axis, and beyond the roll axis its end slice alone); each slice is corrected to first
        # order from its own roll
        j_roll = 0
        t_roll = 0.0
        if n_roll > 1:
            u = (phi_p - roll0) * inv_hroll
            j_roll = min(max(int(math.floor(u)), 0), n_roll - 2)
            t_roll = min(max(u - j_roll, 0.0), 1.0)
            if not linear_roll:
                t_roll = slice_weight(t_roll)
        for sl in range(2):
            if (t_roll == 0.0 and sl == 1) or (t_roll == 1.0 and sl == 0):
                continue   # a slice of weight 0: not read (it may lie beyond the table's dy range)
            js = j_roll + sl
            dphi = phi_p - (roll0 + js * h_roll)
            for k in range(D):
                x = dy_p + dphi * r0 if tab_dims[k] == 0 else yaw_p
                x = x * tab_f[k] - tab_f[D + k]
                if not (x >= -1e-9 and x <= tab_f[2 * D + k] + 1e-9):
                    return TABLE_RANGE, w
                X[k] = x
                ii = int(x)
                if ii > tab_i[k]:
                    ii = tab_i[k]
                ti[k] = ii
            base = js   # the roll axis is the table's last (stride 1)
            for k in range(D):
                base += int(ti[k]) * tab_i[D + k]
                X[k] = X[k] - ti[k]   # the cell coordinate t
            nc = 1 << D
            if D == 2:
                t0, t1 = X[0], X[1]
                p11 = t0 * t1
                wts[3] = p11
                wts[2] = t0 - p11
                wts[1] = t1 - p11
                wts[0] = 1.0 - t0 - wts[1]
            elif D == 1:
                wts[0] = 1.0 - X[0]
                wts[1] = X[0]
            else:
                wts[0] = 1.0
            for k in range(K):
                for f in range(F):
                    tmp[sl, k, f] = 0.0
            for c in range(nc):
                row = base + tab_i[2 * D + c]
                wc = wts[c]
                for k in range(K):
                    for f in range(F):
                        tmp[sl, k, f] += wc * packed[row, k * F + f]
            if m > 0:
                for k in range(K):
                    for f in range(4):
                        for q in range(m):
                            tst[sl, k, f, q] = 0.0
                for c in range(nc):
                    row = base + tab_i[2 * D + c]
                    wc = wts[c]
                    for k in range(K):
                        for f in range(4):
                            o = (4 * k + f) * m
                            for q in range(m):
                                tst[sl, k, f, q] += wc * strips[row, o + q]
            # roll relative to the slice, to first order (module docstring of vtsim.geometry.table): the contact
            # region moves sideways by dphi R, the wheel surface at lateral distance q lifts by dphi q
            for k in range(K):
                r = tmp[sl, k]
                cosd = math.cos(r[_ANG])
                r[_PY] += dphi * r[_RR]
                lift = dphi * (r[_PY] - r[_DRT])
                r[_GAP] += lift * cosd
                if m > 0:
                    for q in range(m):
                        tst[sl, k, 1, q] += (lift + dphi * tst[sl, k, 0, q] * cosd) * cosd
        # the two slices combined slot by slot (as ContactTable.contact_points): blended where both hold the
        # slot; a contact that one slice holds in one slot and the other in another (the tread-to-flange switch
        # carried at other nodes) blended into the nearer slice's slot; a slot that one slice alone holds, from it
        # if it is the nearer
        if t_roll == 0.0 or t_roll == 1.0:
            one = 0 if t_roll == 0.0 else 1
            for k in range(K):
                src_a[k] = k if one == 0 else -1
                src_b[k] = k if one == 1 else -1
        else:
            _combine_slices(tmp, t_roll, src_a, src_b, K)
        for k in range(K):
            ka, kb = src_a[k], src_b[k]
            if ka < 0 and kb < 0:
                ka = k   # an inactive slot: slice 0's (inactive) values, filled below
            wa = (1.0 - t_roll if kb >= 0 else 1.0) if ka >= 0 else 0.0
            wb = 1.0 - wa if kb >= 0 else 0.0
            for f in range(F):
                res[k, f] = (wa * tmp[0, ka, f] if ka >= 0 else 0.0) + (wb * tmp[1, kb, f] if kb >= 0 else 0.0)
            if m > 0:
                for f in range(4):
                    for q in range(m):
                        st[w, k, f, q] = (wa * tst[0, ka, f, q] if ka >= 0 else 0.0) + \
                            (wb * tst[1, kb, f, q] if kb >= 0 else 0.0)
        for k in range(K):
            r = res[k]
            act = r[_ACT] > 1.0 - 1e-9
            cosd = math.cos(r[_ANG])
            # dz (exact): the vertical separation grows by dz
            r[_GAP] += dz * cosd
            r[_PZ] -= dz
            if m > 0:
                for q in range(m):
                    st[w, k, 1, q] += dz * cosd
                if not act:
                    for q in range(m):
                        st[w, k, 0, q] = 0.0
                        st[w, k, 1, q] = _STRIP_GAP_FILL
                        st[w, k, 2, q] = 0.0
                        st[w, k, 3, q] = r0
            hn = math.hypot(r[_NY], r[_NZ])
            r[_NY] /= hn
            r[_NZ] /= hn
            if not act:
                for f in range(F):
                    r[f] = fill[f]
            elif rail_roll_p != 0.0:
                # the table's contact point and normal are in the frame of the rolled rail: back to the track's
                # (a rotation by the rail roll about x, as ContactTable.contact_points with rail_roll)
                py_, pz_ = r[_PY], r[_PZ]
                r[_PY] = py_ * c_rr - pz_ * s_rr
                r[_PZ] = py_ * s_rr + pz_ * c_rr
                ny_, nz_ = r[_NY], r[_NZ]
                r[_NY] = ny_ * c_rr - nz_ * s_rr
                r[_NZ] = ny_ * s_rr + nz_ * c_rr
                r[_ANG] += rail_roll_p
            for f in range(SC_CP_ACTIVE):   # the table's own fields come first in sc
                sc[f, w, k] = r[f]
            sc[SC_CP_ACTIVE, w, k] = 1.0 if act else 0.0
            pm0, pm1, pm2 = r[_PX], r[_PY] * side, r[_PZ]
            nm0, nm1, nm2 = r[_NX], r[_NY] * side, r[_NZ]
            vec[V_CP_POSITION, w, k, 0], vec[V_CP_POSITION, w, k, 1], vec[V_CP_POSITION, w, k, 2] = \
                r[_PX], r[_PY], r[_PZ]
            vec[V_CP_NORMAL, w, k, 0], vec[V_CP_NORMAL, w, k, 1], vec[V_CP_NORMAL, w, k, 2] = r[_NX], r[_NY], r[_NZ]
            for i in range(3):
                vec[V_POSITION_GLOBAL, w, k, i] = centre[w, i] + (T[i, 0] * pm0 + T[i, 1] * pm1 + T[i, 2] * pm2)
                vec[V_NORMAL_GLOBAL, w, k, i] = T[i, 0] * nm0 + T[i, 1] * nm1 + T[i, 2] * nm2

        # ---- kinematics of the wheel material at the contact points
        vb0, vb1, vb2 = velocity[b, 0], velocity[b, 1], velocity[b, 2]
        ob0, ob1, ob2 = omega[b, 0], omega[b, 1], omega[b, 2]
        tx0, tx1, tx2 = T[0, 0], T[1, 0], T[2, 0]
        speed = abs(vb0 * tx0 + vb1 * tx1 + vb2 * tx2)
        speed_safe = max(speed, 0.1)
        wh[WH_SPEED, w] = speed
        wh[WH_SPEED_SAFE, w] = speed_safe
        inv_v = 1.0 / speed_safe
        spin_rate = ob0 * ax0 + ob1 * ax1 + ob2 * ax2
        sa0, sa1, sa2 = spin_rate * ax0, spin_rate * ax1, spin_rate * ax2
        for k in range(K):
            n0, n1, n2 = vec[V_NORMAL_GLOBAL, w, k, 0], vec[V_NORMAL_GLOBAL, w, k, 1], vec[V_NORMAL_GLOBAL, w, k, 2]
            # The wheel material at the contact is taken at the wheel's own (undeformed) surface, a penetration
            # below the rail-surface point of the table along the normal: at the rail point the arm from the axle
            # would be r + delta, and a wheel whose penetration varies with its lateral position (on a knife edge
            # delta_L - delta_R = 2 lambda y) would roll on the wrong radius (there: twice the conicity).
            pen_shift = min(sc[SC_GAP, w, k], 0.0)
            a0 = vec[V_POSITION_GLOBAL, w, k, 0] + pen_shift * n0 - position[b, 0]
            a1 = vec[V_POSITION_GLOBAL, w, k, 1] + pen_shift * n1 - position[b, 1]
            a2 = vec[V_POSITION_GLOBAL, w, k, 2] + pen_shift * n2 - position[b, 2]
            vc0 = vb0 + (ob1 * a2 - ob2 * a1)
            vc1 = vb1 + (ob2 * a0 - ob0 * a2)
            vc2 = vb2 + (ob0 * a1 - ob1 * a0)
            ntx = n0 * tx0 + n1 * tx1 + n2 * tx2
            u0 = tx0 - ntx * n0
            u1 = tx1 - ntx * n1
            u2 = tx2 - ntx * n2
            un = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
            u0 /= un
            u1 /= un
            u2 /= un
            v0 = n1 * u2 - n2 * u1
            v1 = n2 * u0 - n0 * u2
            v2 = n0 * u1 - n1 * u0
            if has_irr:
                # creepages relative to the rail material, which moves on a flexible track
                rv0 = irr[5, w] * T[0, 1] + irr[6, w] * T[0, 2]
                rv1 = irr[5, w] * T[1, 1] + irr[6, w] * T[1, 2]
                rv2 = irr[5, w] * T[2, 1] + irr[6, w] * T[2, 2]
            else:
                rv0 = rv1 = rv2 = 0.0
            xi = ((vc0 - rv0) * u0 + (vc1 - rv1) * u1 + (vc2 - rv2) * u2) * inv_v
            eta = ((vc0 - rv0) * v0 + (vc1 - rv1) * v1 + (vc2 - rv2) * v2) * inv_v
            phi = (ob0 * n0 + ob1 * n1 + ob2 * n2) * inv_v
            # The penetration changes with the motion of the wheel's shape: the spin about its own axle turns an
            # axisymmetric wheel into itself, so the approach rate leaves that spin out (the material velocity would
            # count the rolling of a leading flange contact as an approach, a spurious damping force of kilonewtons).
            vs0 = vc0 - (sa1 * a2 - sa2 * a1)
            vs1 = vc1 - (sa2 * a0 - sa0 * a2)
            vs2 = vc2 - (sa0 * a1 - sa1 * a0)
            approach = -(vs0 * n0 + vs1 * n1 + vs2 * n2)
            if has_irr:
                ry, rz = irr[2, w], irr[3, w]
                w0 = speed * (ry * T[0, 1] + rz * T[0, 2])
                w1 = speed * (ry * T[1, 1] + rz * T[1, 2])
                w2 = speed * (ry * T[2, 1] + rz * T[2, 2])
                # the rail surface under the wheel moves by the slopes of its offsets times the speed and, on a
                # flexible track, by the rail's own velocity
                approach += (w0 + rv0) * n0 + (w1 + rv1) * n1 + (w2 + rv2) * n2
            sc[SC_CREEPAGE_X, w, k] = xi
            sc[SC_CREEPAGE_Y, w, k] = eta
            sc[SC_SPIN, w, k] = phi
            sc[SC_APPROACH_RATE, w, k] = approach

            # ---- contact model on the slots in contact
            gap = sc[SC_GAP, w, k]
            fn = 0.0
            fx = 0.0
            fy = 0.0
            mz = 0.0
            scale = 0.0
            if sc[SC_CP_ACTIVE, w, k] > 0.5 and gap < 0.0:
                sc[SC_LIVE, w, k] = 1.0
                pen = -gap
                A = max(sc[SC_CURVATURE_X, w, k], min_curv)
                B = max(sc[SC_CURVATURE_Y, w, k], min_curv)
                rail_y = sc[SC_Y_RAIL, w, k]
                if not (math.isfinite(pen) and math.isfinite(A) and math.isfinite(B) and math.isfinite(xi)
                        and math.isfinite(eta) and math.isfinite(phi) and math.isfinite(speed_safe)
                        and math.isfinite(rail_y) and math.isfinite(s[w])):
                    return NOT_FINITE, w
                if nmod != HERTZ:
                    # the checks of ContactInput.validated on the strips of a loaded slot
                    for q in range(m):
                        for f in range(4):
                            if not math.isfinite(st[w, k, f, q]):
                                return BAD_STRIPS, w
                        if st[w, k, 3, q] <= 0 or (q > 0 and not st[w, k, 0, q] - st[w, k, 0, q - 1] > 0):
                            return BAD_STRIPS, w
                # solved as the mirror image for a right wheel (side -1): the strips are in pair coordinates
                solve_patch(code, settings, tabs, fric, pen, A, B, xi, side * eta, side * phi, speed_safe, rail_y,
                            s[w], w_fric[w], st[w, k, 0], st[w, k, 1], st[w, k, 2], st[w, k, 3], st[w, k, 0], False,
                            ws, pout, False)
                Fn = pout[P_NORMAL_FORCE]
                px = pout[P_FORCE_X]
                py = side * pout[P_FORCE_Y]
                pmz = side * pout[P_SPIN_MOMENT]
                sc[SC_P_NORMAL_FORCE, w, k] = Fn
                sc[SC_P_FORCE_X, w, k] = px
                sc[SC_P_FORCE_Y, w, k] = py
                sc[SC_P_SPIN_MOMENT, w, k] = pmz
                sc[SC_P_PENETRATION, w, k] = pout[P_PENETRATION]
                sc[SC_P_SEMI_AXIS_A, w, k] = pout[P_SEMI_AXIS_A]
                sc[SC_P_SEMI_AXIS_B, w, k] = pout[P_SEMI_AXIS_B]
                sc[SC_P_PEAK_PRESSURE, w, k] = pout[P_PEAK_PRESSURE]
                sc[SC_P_FRICTION_MEAN, w, k] = pout[P_FRICTION_MEAN]
                # viscous part on the approach rate, bounded by the elastic force so that it vanishes with the
                # penetration: the force then starts and ends continuously with a contact, where a linear dashpot
                # alone jumps by its damping times the approach rate (the discontinuity of the Kelvin-Voigt contact
                # at impact that Hunt and Crossley, J. Appl. Mech. 42, 1975, remove by damping proportional to the
                # elastic force). On a flexible track that jump (1.7 kN at a flange's onset, the rail's velocity in
                # the approach) stalled Newton's iteration. The creep forces follow the transmitted normal force.
                visc = min(max(damping * approach, -Fn), Fn)
                fn = Fn + visc
                scale = fn / Fn if Fn > 0 else 0.0
                fx = px * scale
                fy = py * scale
                mz = pmz * scale
            sc[SC_NORMAL_FORCE, w, k] = fn
            sc[SC_FORCE_X, w, k] = fx
            sc[SC_FORCE_Y, w, k] = fy
            sc[SC_SPIN_MOMENT, w, k] = mz
            sc[SC_SCALE, w, k] = scale
            vec[V_FORCE_GLOBAL, w, k, 0] = fn * n0 + fx * u0 + fy * v0
            vec[V_FORCE_GLOBAL, w, k, 1] = fn * n1 + fx * u1 + fy * v1
            vec[V_FORCE_GLOBAL, w, k, 2] = fn * n2 + fx * u2 + fy * v2
        # body loads: the sum over the slots first, then onto the body (the order of np.add.at)
        f0 = f1 = f2 = 0.0
        mm0 = mm1 = mm2 = 0.0
        for k in range(K):
            a0 = vec[V_POSITION_GLOBAL, w, k, 0] - position[b, 0]
            a1 = vec[V_POSITION_GLOBAL, w, k, 1] - position[b, 1]
            a2 = vec[V_POSITION_GLOBAL, w, k, 2] - position[b, 2]
            fc0, fc1, fc2 = vec[V_FORCE_GLOBAL, w, k, 0], vec[V_FORCE_GLOBAL, w, k, 1], vec[V_FORCE_GLOBAL, w, k, 2]
            mzk = sc[SC_SPIN_MOMENT, w, k]
            f0 += fc0
            f1 += fc1
            f2 += fc2
            mm0 += (a1 * fc2 - a2 * fc1) + mzk * vec[V_NORMAL_GLOBAL, w, k, 0]
            mm1 += (a2 * fc0 - a0 * fc2) + mzk * vec[V_NORMAL_GLOBAL, w, k, 1]
            mm2 += (a0 * fc1 - a1 * fc0) + mzk * vec[V_NORMAL_GLOBAL, w, k, 2]
        fm[0, b, 0] += f0
        fm[0, b, 1] += f1
        fm[0, b, 2] += f2
        fm[1, b, 0] += mm0
        fm[1, b, 1] += mm1
        fm[1, b, 2] += mm2
    return status, -1


# Blocks of the packed constants of FastElement (float blocks in ``cf``, integer blocks in ``ci``).
(_B_TRK, _B_TRK_P, _B_W_F, _B_TAB_F, _B_FILL, _B_PACKED, _B_SETTINGS, _B_LOG_R, _B_LOG_G, _B_T_NODES, _B_KTAB,
 _B_STRIP_C, _B_CELL_C, _B_FS, _B_FPY, _B_FPM, _B_FZ, _B_SCAL, _B_STRIPS, _B_EDGES) = range(20)
_N_FBLOCKS = 20
(_I_W_BODY, _I_W_FRIC, _I_TAB_DIMS, _I_TAB_I, _I_FPOFF, _I_FZOFF, _I_CODE) = range(7)
_N_IBLOCKS = 7


def pack_constants(float_blocks, int_blocks):
    """All constant arrays of the element in one float and one integer array (one argument each: numba's call
    overhead grows with the number of arguments).

    ``ci`` starts with a header: for each float block its offset in ``cf``, rows and columns; for each integer
    block its offset in ``ci`` and length.
    """
    header = 3 * len(float_blocks) + 2 * len(int_blocks)
    cf, head, ints = [], [], []
    o = 0
    for blk in float_blocks:
        a = np.ascontiguousarray(blk, dtype=float)
        a2 = a.reshape(a.shape[0], int(np.prod(a.shape[1:]))) if a.ndim > 1 else a.reshape(1, a.size)
        head += [o, a2.shape[0], a2.shape[1]]
        cf.append(a2.ravel())
        o += a2.size
    oi = header
    for blk in int_blocks:
        a = np.ascontiguousarray(blk, dtype=np.int64).ravel()
        head += [oi, a.size]
        ints.append(a)
        oi += a.size
    cf = np.concatenate(cf) if cf else np.zeros(0)
    ci = np.concatenate([np.array(head, dtype=np.int64)] + ints)
    return cf, ci


@kernel
def _fb(cf, ci, k):
    o, r, c = ci[3 * k], ci[3 * k + 1], ci[3 * k + 2]
    return cf[o:o + r * c].reshape((r, c))


@kernel
def _fv(cf, ci, k):
    o, r, c = ci[3 * k], ci[3 * k + 1], ci[3 * k + 2]
    return cf[o:o + r * c]


@kernel
def _iv(ci, k):
    h = 3 * _N_FBLOCKS + 2 * k
    o, n = ci[h], ci[h + 1]
    return ci[o:o + n]


def work_size(nmod, nx, ny):
    """Entries of the large work buffers of :func:`element_kernel`: those of the strip influence integrals
    (:func:`vtsim.contact.kik_piotrowski.work_size`) for the strip models, one otherwise;
    ``(float, int64, float)``."""
    from vtsim.contact.kik_piotrowski import work_size as strip_work_size
    return strip_work_size(nx, ny) if nmod != HERTZ else (1, 1, 2)


def workspace_size(nx, ny, m):
    """Entries of the float buffer that :func:`_workspace` cuts the small work arrays from."""
    mm = max(m, 2)
    return 7 * ny + 7 * ny * nx + 4 * ny * nx + 2 * mm + ny * (nx + 1)


@kernel
def _workspace(ny, nx, m, work, bits_tmp, k_tmp, buf):
    """The work arrays of :func:`vtsim.contact.patch_solver.solve_patch` (layout of
    :meth:`~vtsim.contact.patch_solver.ModelTables.workspace`) as views of the caller's buffers: no allocation per
    evaluation (the kernels write every entry they read)."""
    mm = max(m, 2)
    o = 0
    y = buf[o:o + ny]
    o += ny
    x0 = buf[o:o + ny]
    o += ny
    half = buf[o:o + ny]
    o += ny
    amp = buf[o:o + ny]
    o += ny
    amp_b = buf[o:o + ny]
    o += ny
    cells = buf[o:o + 6 * ny * nx].reshape((6, ny, nx))
    o += 6 * ny * nx
    grid = buf[o:o + 4 * ny * nx].reshape((4, ny, nx))
    o += 4 * ny * nx
    g_r = buf[o:o + mm]
    o += mm
    A_k = buf[o:o + mm]
    o += mm
    xe = buf[o:o + ny * (nx + 1)].reshape((ny, nx + 1))
    o += ny * (nx + 1)
    weight = buf[o:o + ny * nx].reshape((ny, nx))
    o += ny * nx
    infl = buf[o:o + ny]
    o += ny
    sep = buf[o:o + ny]
    return (y, x0, half, amp, amp_b, cells[0], cells[1], cells[2], cells[3], cells[4], cells[5], grid, work,
            bits_tmp, k_tmp, g_r, A_k, xe, weight, infl, sep)


@kernel
def output_layout(nb, nw, m):
    """Offsets in the flat output of :func:`element_kernel`: status, fm, wh, rot, sc, vec, st, end (``m`` geometry
    strips per slot for the strip models, else 0)."""
    K = N_SLOTS
    o_fm = 2
    o_wh = o_fm + 6 * nb
    o_rot = o_wh + 7 * nw
    o_sc = o_rot + 9 * nw
    o_vec = o_sc + _N_SC * nw * K
    o_st = o_vec + 15 * nw * K
    end = o_st + 4 * m * nw * K
    return o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end


@kernel
def element_kernel(position, rotation, velocity, omega, s_guess, irr, has_irr, cf, ci, work, bits_tmp, k_tmp,
                   ws_buf):
    """One compiled evaluation: projection on the track and :func:`_element_core`, constants from
    :func:`pack_constants`, large work buffers of :func:`work_size` (kept by the caller: allocating the ~1 MB of
    an MKP-YAW element afresh costs ~0.3 ms a call in page faults).

    Returns one flat array: ``[status, wheel, fm (2, B, 3), wh (7, W), rot (W, 3, 3), sc (31, W, K),
    vec (5, W, K, 3), st (W, K, 4, m)]`` (offsets from :func:`output_layout`); status 0 is success, otherwise
    ``wheel`` is the wheel it concerns.
    """
    nb = position.shape[0]
    w_body = _iv(ci, _I_W_BODY)
    nw = w_body.shape[0]
    K = N_SLOTS
    w_f = _fb(cf, ci, _B_W_F)
    trk = _fb(cf, ci, _B_TRK)
    centre, s, origin, rot = project_kernel(position, rotation, s_guess, w_body, w_f, trk, _fv(cf, ci, _B_TRK_P))
    code = _iv(ci, _I_CODE)
    m = code[2]
    o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = output_layout(nb, nw, m)
    out = np.zeros(end)
    fm = out[o_fm:o_wh].reshape((2, nb, 3))
    wh = out[o_wh:o_rot].reshape((7, nw))
    out[o_rot:o_sc] = rot.ravel()
    sc = out[o_sc:o_vec].reshape((_N_SC, nw, K))
    vec = out[o_vec:o_st].reshape((5, nw, K, 3))
    st = out[o_st:end].reshape((nw, K, 4, m))
    strip_c = _fb(cf, ci, _B_STRIP_C)
    cell_c = _fb(cf, ci, _B_CELL_C)
    tabs = (_fv(cf, ci, _B_LOG_R), _fv(cf, ci, _B_LOG_G), _fv(cf, ci, _B_T_NODES), _fb(cf, ci, _B_KTAB), strip_c,
            cell_c, _fv(cf, ci, _B_EDGES))
    fric = (_fb(cf, ci, _B_FS), _fv(cf, ci, _B_FPY), _fv(cf, ci, _B_FPM), _iv(ci, _I_FPOFF), _fb(cf, ci, _B_FZ),
            _iv(ci, _I_FZOFF))
    ws = _workspace(strip_c.shape[1], cell_c.shape[1], m, work, bits_tmp, k_tmp, ws_buf)
    wheels = (w_body, _iv(ci, _I_W_FRIC), w_f, _fv(cf, ci, _B_SCAL))
    table = (_fb(cf, ci, _B_PACKED), _iv(ci, _I_TAB_DIMS), _iv(ci, _I_TAB_I), _fv(cf, ci, _B_TAB_F),
             _fv(cf, ci, _B_FILL), _fb(cf, ci, _B_STRIPS))
    model = (code[:2], _fv(cf, ci, _B_SETTINGS), tabs, fric, ws)
    status, wheel = _element_core(position, rotation, velocity, omega, centre, s, origin, rot, irr, has_irr,
                                  wheels, table, model, (fm, wh, sc, vec, st))
    out[0] = status
    out[1] = wheel
    return out


#: Rotation coordinates of a body's Exudyn node (``VehicleModel.rotation_kinds``): a Lie-group rotation vector
#: (velocities: body-frame angular velocity; forces: body-frame torque) for the bodies that spin about their axle,
#: Tait-Bryan angles x-y-z (velocities: the angle rates; forces: the torque mapped onto the angles) for the others.
ROT_VECTOR, ROT_XYZ = 0, 1


def rotation_kinds(bodies) -> np.ndarray:
    """The kind of each body's rotation coordinates (:data:`ROT_VECTOR` for a body that spins about its axle,
    ``vtsim.vehicle.topology.SPINNING_KINDS``, else :data:`ROT_XYZ`), int64 (B,), for ``bodies`` of a vehicle
    topology."""
    return np.array([ROT_VECTOR if b.kind in SPINNING_KINDS else ROT_XYZ for b in bodies], dtype=np.int64)


@kernel
def _xyz_rotation(a, b, c, R):
    """``R = Rx(a) Ry(b) Rz(c)`` into ``R`` (3, 3): Exudyn's ``NodeRigidBodyRxyz``."""
    ca, sa, cb, sb, cc, sc = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    R[0, 0], R[0, 1], R[0, 2] = cb * cc, -cb * sc, sb
    R[1, 0] = ca * sc + sa * sb * cc
    R[1, 1] = ca * cc - sa * sb * sc
    R[1, 2] = -sa * cb
    R[2, 0] = sa * sc - ca * sb * cc
    R[2, 1] = sa * cc + ca * sb * sc
    R[2, 2] = ca * cb


@kernel
def _xyz_local_g(b, c, G):
    """Body-frame angular velocity of the Tait-Bryan angle rates, ``omega_local = G psi_t``, into ``G`` (3, 3):
    ``omega_local = Rz^T Ry^T e_x psi0_t + Rz^T e_y psi1_t + e_z psi2_t``. It also maps a change of the angles
    onto the body-frame rotation increment, ``R(psi + d) = R(psi) exp([G d]x)`` to first order."""
    cb, sb, cc, sc = math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    G[0, 0], G[0, 1], G[0, 2] = cb * cc, sc, 0.0
    G[1, 0], G[1, 1], G[1, 2] = -cb * sc, cc, 0.0
    G[2, 0], G[2, 1], G[2, 2] = sb, 0.0, 1.0


@kernel
def state_kernel(q, q_t, reference_positions, rot_kind):
    """Body states from Exudyn's ODE2 coordinates (as :meth:`vtsim.engine.model.VehicleModel.state_from_coordinates`).

    ``q``, ``q_t`` (6 B,): position offsets and rotation coordinates, velocities and rotation velocities;
    ``rot_kind`` (B,) the kind of each body's rotation coordinates (:data:`ROT_VECTOR`: rotation vector and
    body-frame angular velocity; :data:`ROT_XYZ`: Tait-Bryan angles and their rates). Returns ``(position,
    rotation, velocity, omega)``, omega global; a rotation vector by Rodrigues' formula with the Taylor limits of
    :func:`vtsim.engine.wheel_rail.rotation_from_rotation_vector`.
    """
    nb = reference_positions.shape[0]
    position = np.empty((nb, 3))
    rotation = np.empty((nb, 3, 3))
    velocity = np.empty((nb, 3))
    omega = np.empty((nb, 3))
    k = np.empty((3, 3))
    G = np.empty((3, 3))
    R = np.empty((3, 3))
    for b in range(nb):
        o = 6 * b
        for i in range(3):
            position[b, i] = reference_positions[b, i] + q[o + i]
            velocity[b, i] = q_t[o + i]
        x, y, z = q[o + 3], q[o + 4], q[o + 5]
        if rot_kind[b] == ROT_XYZ:
            _xyz_rotation(x, y, z, R)
            _xyz_local_g(y, z, G)
            for i in range(3):
                for j in range(3):
                    rotation[b, i, j] = R[i, j]
            w0 = G[0, 0] * q_t[o + 3] + G[0, 1] * q_t[o + 4] + G[0, 2] * q_t[o + 5]
            w1 = G[1, 0] * q_t[o + 3] + G[1, 1] * q_t[o + 4] + G[1, 2] * q_t[o + 5]
            w2 = G[2, 0] * q_t[o + 3] + G[2, 1] * q_t[o + 4] + G[2, 2] * q_t[o + 5]
        else:
            angle = math.sqrt(x * x + y * y + z * z)
            if angle < 1e-8:
                sa = 1.0 - angle ** 2 / 6.0
                ca = 0.5 - angle ** 2 / 24.0
            else:
                sa = math.sin(angle) / angle
                ca = (1.0 - math.cos(angle)) / angle ** 2
            k[0, 0], k[0, 1], k[0, 2] = 0.0, -z, y
            k[1, 0], k[1, 1], k[1, 2] = z, 0.0, -x
            k[2, 0], k[2, 1], k[2, 2] = -y, x, 0.0
            for i in range(3):
                for j in range(3):
                    kk = k[i, 0] * k[0, j] + k[i, 1] * k[1, j] + k[i, 2] * k[2, j]
                    rotation[b, i, j] = (1.0 if i == j else 0.0) + sa * k[i, j] + ca * kk
            w0, w1, w2 = q_t[o + 3], q_t[o + 4], q_t[o + 5]
        for i in range(3):
            omega[b, i] = rotation[b, i, 0] * w0 + rotation[b, i, 1] * w1 + rotation[b, i, 2] * w2
    return position, rotation, velocity, omega


@kernel
def generalized_forces_kernel(force, moment, rotation, q, rot_kind):
    """Exudyn's generalised forces, flat (6 B,): the global force, and per body the body-frame torque ``R^T M``
    (rotation vector) or its projection on the Tait-Bryan angles ``G^T R^T M`` (see :func:`state_kernel`)."""
    nb = force.shape[0]
    out = np.empty(6 * nb)
    G = np.empty((3, 3))
    t = np.empty(3)
    for b in range(nb):
        for i in range(3):
            out[6 * b + i] = force[b, i]
            t[i] = (rotation[b, 0, i] * moment[b, 0] + rotation[b, 1, i] * moment[b, 1]
                    + rotation[b, 2, i] * moment[b, 2])
        if rot_kind[b] == ROT_XYZ:
            _xyz_local_g(q[6 * b + 4], q[6 * b + 5], G)
            for i in range(3):
                out[6 * b + 3 + i] = G[0, i] * t[0] + G[1, i] * t[1] + G[2, i] * t[2]
        else:
            for i in range(3):
                out[6 * b + 3 + i] = t[i]
    return out


@kernel
def track_reference_kernel(out, o_wh, o_rot, nw):
    """Mean track position of the wheels (m) and their mean track tangent (unit, global) from the flat output of
    :func:`element_kernel` (offsets of its ``wh`` and ``rot`` blocks)."""
    s = 0.0
    tangent = np.zeros(3)
    for w in range(nw):
        s += out[o_wh + WH_S * nw + w]
        for i in range(3):
            tangent[i] += out[o_rot + 9 * w + 3 * i]
    norm = math.sqrt(tangent[0] ** 2 + tangent[1] ** 2 + tangent[2] ** 2)
    for i in range(3):
        tangent[i] /= norm
    return s / nw, tangent


@kernel
def drive_kernel(force, velocity, bodies, tangent, gain_mass, v_ref):
    """Speed-holding drive: ``-gain m (v - v_ref)`` along ``tangent``, shared by ``bodies``, added to ``force``
    (``v`` the mean speed of the bodies along the tangent)."""
    nb = bodies.shape[0]
    v = 0.0
    for k in range(nb):
        b = bodies[k]
        v += velocity[b, 0] * tangent[0] + velocity[b, 1] * tangent[1] + velocity[b, 2] * tangent[2]
    f = -gain_mass * (v / nb - v_ref) / nb
    for k in range(nb):
        b = bodies[k]
        for i in range(3):
            force[b, i] += f * tangent[i]


@kernel
def drive_and_generalized_forces(out, o_wh, o_rot, nw, fm, velocity, rotation, q, rot_kind, drive_bodies,
                                 drive_gain_mass, speed_s, speed_v, gf):
    """The end of the one-call force functions: the speed-holding drive (:func:`drive_kernel`, its reference speed
    interpolated in the table ``speed_s`` (m), ``speed_v`` (m/s) at the wheels' mean track position; none without
    ``drive_bodies``) added to the body forces ``fm`` (2, B, 3), then Exudyn's generalised forces
    (:func:`generalized_forces_kernel`) into ``gf`` (6 B,); ``out``, ``o_wh``, ``o_rot``: the element's flat output
    and the offsets of its blocks, ``nw`` wheels."""
    if drive_bodies.shape[0] > 0:
        s_ref, tangent = track_reference_kernel(out, o_wh, o_rot, nw)
        drive_kernel(fm[0], velocity, drive_bodies, tangent, drive_gain_mass, np.interp(s_ref, speed_s, speed_v))
    gf[:] = generalized_forces_kernel(fm[0], fm[1], rotation, q, rot_kind)


@kernel
def increment_map(kind, x, y, z, J):
    """The body-frame rotation increment of a Newton increment ``d`` of a body's rotation coordinates, ``J d``, into
    ``J`` (3, 3): ``G`` of Tait-Bryan angles (:func:`_xyz_local_g`), whose increments Exudyn adds to the angles; the
    identity for a rotation vector, whose node is a Lie-group node: Exudyn's implicit solvers compose its rotation
    with the increment, ``R exp([d]x)``, so the increment is itself the body-frame rotation and a Jacobian's
    rotation columns are derivatives with respect to it (taken instead with respect to the rotation-vector
    coordinates, through their right Jacobian, the columns are wrong by the spin angle's share, and a fresh
    Jacobian at some angles made Newton's iteration contract by only 0.63)."""
    if kind == ROT_XYZ:
        _xyz_local_g(y, z, J)
    else:
        for i in range(3):
            for j in range(3):
                J[i, j] = 1.0 if i == j else 0.0


@kernel
def jacobian_kernel(out, position, rotation, omega, cf, ci, f_q, f_v, jac):
    """Jacobian of the wheel–rail generalised forces, added into ``jac`` (6 B, 6 B) as ``-(f_q dQ/dq + f_v
    dQ/dq_t)`` (the sign and factors of Exudyn's ``jacobianUserFunction``: the derivative of the left-hand side).

    ``out`` is the flat result of :func:`element_kernel` at this state; ``omega`` the global angular velocities.
    Per loaded contact slot of wheel body ``b``, with
    ``a`` the arm from the body centre to the wheel material at the contact, ``n`` the normal, ``u``, ``v`` the
    tangents and ``V`` the rolling speed:

    * normal contact: stiffness ``k_n n n^T`` on the motion of the contact point along the normal, with
      ``k_n = 1.5 N / delta`` (exact for Hertz, ``N ~ delta^(3/2)``; the strip models are close to it), and the
      element's viscous normal damping on the same motion (the spin about the own axle left out: it turns an
      axisymmetric wheel into itself);
    * creep forces: Kalker's linear theory, ``(Fx, Fy, Mz) = -C (xi, eta, phi)`` with ``C`` from ``G``, the
      semi-axes and Kalker's coefficients (Kalker 1967), scaled by the ratio of the model's tangential force to the
      linear one (the secant in the saturated range) and by the normal-force scale of the damping term, mapped
      through the kinematics ``xi = u.v_c / V``, ``eta = v.v_c / V``, ``phi = n.omega / V`` onto the body's
      velocity coordinates (velocity and body-frame angular velocity), and through the rotation of the angular
      velocity onto its rotation coordinates (the yaw creep stiffness of a rolling wheelset).

    The rotation columns are derivatives with respect to the body-frame rotation increment, the Newton increment of
    the wheel body's Lie-group node (:func:`increment_map`; the kinematics gives them directly). Left out (small
    against these, or not cheap): the change of the contact geometry (contact angle, position, radius) with the
    pose, the change of the creep coefficients with the normal force, and the dependence of the creepages on the
    rolling speed ``V``.
    """
    nb = position.shape[0]
    w_body = _iv(ci, _I_W_BODY)
    nw = w_body.shape[0]
    K = N_SLOTS
    code = _iv(ci, _I_CODE)
    m = code[2]
    o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = output_layout(nb, nw, m)
    wh = out[o_wh:o_rot].reshape((7, nw))
    rot = out[o_rot:o_sc].reshape((nw, 3, 3))
    sc = out[o_sc:o_vec].reshape((_N_SC, nw, K))
    vec = out[o_vec:o_st].reshape((5, nw, K, 3))
    scal = _fv(cf, ci, _B_SCAL)
    damping = scal[1]
    st = _fv(cf, ci, _B_SETTINGS)
    G, nu = st[ps.S_G], st[ps.S_NU]
    t_nodes = _fv(cf, ci, _B_T_NODES)
    ktab = _fb(cf, ci, _B_KTAB)
    A = np.zeros((6, 6))      # contact-space velocity (v_c, omega) from the body's (v, omega_body)
    Aq = np.zeros((6, 6))     # the same from the body's coordinate increments (position, body rotation)
    E = np.zeros((3, 6))      # creepages times V from contact-space velocity
    C = np.zeros((3, 3))
    CE = np.zeros((3, 6))
    Dc = np.zeros((6, 6))     # contact-space damping (symmetric part included)
    Kc = np.zeros((6, 6))
    Kq = np.zeros((6, 6))
    nA = np.zeros(6)
    f6 = np.zeros(6)
    blk_v = np.zeros((6, 6))
    blk_q = np.zeros((6, 6))
    for w in range(nw):
        b = w_body[w]
        R = rotation[b]
        o0, o1, o2 = omega[b, 0], omega[b, 1], omega[b, 2]
        inv_v = 1.0 / wh[WH_SPEED_SAFE, w]
        tx0, tx1, tx2 = rot[w, 0, 0], rot[w, 1, 0], rot[w, 2, 0]
        ax0, ax1, ax2 = R[0, 1], R[1, 1], R[2, 1]
        for i in range(6):
            for j in range(6):
                blk_v[i, j] = 0.0
                blk_q[i, j] = 0.0
        any_live = False
        for k in range(K):
            if sc[SC_LIVE, w, k] < 0.5 or not sc[SC_P_NORMAL_FORCE, w, k] > 0.0:
                continue
            any_live = True
            n0, n1, n2 = vec[V_NORMAL_GLOBAL, w, k, 0], vec[V_NORMAL_GLOBAL, w, k, 1], vec[V_NORMAL_GLOBAL, w, k, 2]
            pen_shift = min(sc[SC_GAP, w, k], 0.0)
            a0 = vec[V_POSITION_GLOBAL, w, k, 0] + pen_shift * n0 - position[b, 0]
            a1 = vec[V_POSITION_GLOBAL, w, k, 1] + pen_shift * n1 - position[b, 1]
            a2 = vec[V_POSITION_GLOBAL, w, k, 2] + pen_shift * n2 - position[b, 2]
            ntx = n0 * tx0 + n1 * tx1 + n2 * tx2
            u0, u1, u2 = tx0 - ntx * n0, tx1 - ntx * n1, tx2 - ntx * n2
            un = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
            u0, u1, u2 = u0 / un, u1 / un, u2 / un
            v0, v1, v2 = n1 * u2 - n2 * u1, n2 * u0 - n0 * u2, n0 * u1 - n1 * u0
            # A: v_c = v - [a]x R omega_b, omega_g = R omega_b
            ax = ((0.0, -a2, a1), (a2, 0.0, -a0), (-a1, a0, 0.0))
            for i in range(6):
                for j in range(6):
                    A[i, j] = 0.0
                    Aq[i, j] = 0.0
            for i in range(3):
                A[i, i] = 1.0
                for j in range(3):
                    s_ = 0.0
                    for l in range(3):
                        s_ += ax[i][l] * R[l, j]
                    A[i, 3 + j] = -s_
                    A[3 + i, 3 + j] = R[i, j]
            # Aq: the contact-space velocity's change with the coordinates at fixed velocities (a translation
            # moves the contact point with the wheel and changes nothing): d v_c = [a]x [omega]x R dtheta (the
            # contact point stays where the geometry puts it while the angular velocity turns with the body),
            # d omega_g = -[omega]x R dtheta
            om = ((0.0, -o2, o1), (o2, 0.0, -o0), (-o1, o0, 0.0))
            for i in range(3):
                for j in range(3):
                    s1 = 0.0
                    s2 = 0.0
                    for l in range(3):
                        oR = om[l][0] * R[0, j] + om[l][1] * R[1, j] + om[l][2] * R[2, j]
                        s1 += ax[i][l] * oR
                        if l == i:
                            s2 = -oR
                    Aq[i, 3 + j] = s1
                    Aq[3 + i, 3 + j] = s2
            # ---- normal: stiffness and damping along n on the motion of the contact point (spin left out)
            fn_p = sc[SC_P_NORMAL_FORCE, w, k]
            delta = max(sc[SC_P_PENETRATION, w, k], 1e-9)
            kn = 1.5 * fn_p / delta
            # the viscous part as the element bounds it: between -fn_p and fn_p it is the dashpot's; bounded above,
            # the force is twice the elastic one, below it is zero
            visc = damping * sc[SC_APPROACH_RATE, w, k]
            cn = damping if (fn_p > 0.0 and abs(visc) < fn_p) else 0.0
            if fn_p > 0.0 and visc >= fn_p:
                kn *= 2.0
            elif not visc > -fn_p:
                kn = 0.0
            # n^T A (translation and body-frame rotation), without the spin about the own axle (body y): it turns
            # an axisymmetric wheel into itself and leaves the penetration as it is
            for j in range(6):
                nA[j] = n0 * A[0, j] + n1 * A[1, j] + n2 * A[2, j]
            nA[4] = 0.0
            for i in range(6):
                for j in range(6):
                    blk_q[i, j] += kn * nA[i] * nA[j]
                    blk_v[i, j] += cn * nA[i] * nA[j]
            # ---- creep: C from Kalker's coefficients, secant-scaled to the model's force
            sa = sc[SC_P_SEMI_AXIS_A, w, k]
            sb = sc[SC_P_SEMI_AXIS_B, w, k]
            c11, c22, c23, c33 = creep_coefficients_patch(sa, sb, nu, t_nodes, ktab)
            ab = sa * sb
            rab = math.sqrt(ab)
            xi = sc[SC_CREEPAGE_X, w, k]
            eta = sc[SC_CREEPAGE_Y, w, k]
            phi = sc[SC_SPIN, w, k]
            lx = G * ab * c11 * xi
            ly = G * ab * (c22 * eta + rab * c23 * phi)
            lin = math.sqrt(lx * lx + ly * ly)
            px = sc[SC_P_FORCE_X, w, k]
            py = sc[SC_P_FORCE_Y, w, k]
            act = math.sqrt(px * px + py * py)
            sat = 1.0
            if lin > 1e-9 * fn_p:
                sat = min(act / lin, 1.0)
            f = sat * sc[SC_SCALE, w, k] * inv_v
            C[0, 0] = f * G * ab * c11
            C[0, 1] = 0.0
            C[0, 2] = 0.0
            C[1, 0] = 0.0
            C[1, 1] = f * G * ab * c22
            C[1, 2] = f * G * ab * rab * c23
            C[2, 0] = 0.0
            C[2, 1] = -f * G * ab * rab * c23
            C[2, 2] = f * G * ab * ab * c33
            for j in range(6):
                E[0, j] = 0.0
                E[1, j] = 0.0
                E[2, j] = 0.0
            E[0, 0], E[0, 1], E[0, 2] = u0, u1, u2
            E[1, 0], E[1, 1], E[1, 2] = v0, v1, v2
            E[2, 3], E[2, 4], E[2, 5] = n0, n1, n2
            for i in range(3):
                for j in range(6):
                    CE[i, j] = C[i, 0] * E[0, j] + C[i, 1] * E[1, j] + C[i, 2] * E[2, j]
            # Dc = E^T C E (contact space, 6 x 6)
            for i in range(6):
                for j in range(6):
                    Dc[i, j] = E[0, i] * CE[0, j] + E[1, i] * CE[1, j] + E[2, i] * CE[2, j]
            # body blocks: A^T Dc A (velocities), A^T Dc Aq (coordinates)
            for l in range(6):
                for j in range(6):
                    sv = 0.0
                    sq = 0.0
                    for r in range(6):
                        sv += Dc[l, r] * A[r, j]
                        sq += Dc[l, r] * Aq[r, j]
                    Kc[l, j] = sv
                    Kq[l, j] = sq
            for i in range(6):
                for j in range(6):
                    sv = 0.0
                    sq = 0.0
                    for l in range(6):
                        sv += A[l, i] * Kc[l, j]
                        sq += A[l, i] * Kq[l, j]
                    blk_v[i, j] += sv
                    blk_q[i, j] += sq
            # the creep forces grow with the normal force: as N^(2/3) in the linear range (the patch area),
            # as N when saturated (mu N); gamma between the two by the saturation
            fn = sc[SC_NORMAL_FORCE, w, k]
            if fn > 0.0:
                gamma = 1.0 - sat / 3.0
                fx, fy, mz = sc[SC_FORCE_X, w, k], sc[SC_FORCE_Y, w, k], sc[SC_SPIN_MOMENT, w, k]
                f6[0] = fx * u0 + fy * v0
                f6[1] = fx * u1 + fy * v1
                f6[2] = fx * u2 + fy * v2
                f6[3], f6[4], f6[5] = mz * n0, mz * n1, mz * n2
                for i in range(6):
                    g = A[0, i] * f6[0] + A[1, i] * f6[1] + A[2, i] * f6[2] + A[3, i] * f6[3] + A[4, i] * f6[4] \
                        + A[5, i] * f6[5]
                    gk = g * gamma * kn / fn
                    gc = g * gamma * cn / fn
                    for j in range(6):
                        blk_q[i, j] += gk * nA[j]
                        blk_v[i, j] += gc * nA[j]
        if not any_live:
            continue
        # the rotation columns are those of the body-frame increment: the Newton increment of the wheel body's
        # Lie-group node (increment_map)
        o = 6 * b
        # dQ/dq = -blk_q, dQ/dq_t = -blk_v: the left-hand-side Jacobian is +(f_q blk_q + f_v blk_v)
        for i in range(6):
            for j in range(6):
                jac[o + i, o + j] += f_q * blk_q[i, j] + f_v * blk_v[i, j]
    return jac


# ------------------------------------------------------------------------------------------------ wrapper
class FastElement:
    """The compiled evaluation of a :class:`~vtsim.engine.wheel_rail.WheelRailElement` (built from it).

    Parameters
    ----------
    element : WheelRailElement

    Raises
    ------
    ValueError
        When the element's geometry is not a :class:`~vtsim.geometry.ContactTable` or its contact model not a
        :class:`~vtsim.contact.ContactModel`.
    """

    def __init__(self, element):
        cm = element.contact_model
        table = element.table
        if not isinstance(table, ContactTable):
            raise ValueError(f"WheelRailElement: table = {type(table).__name__}, expected a "
                             "vtsim.geometry.ContactTable (build one with ContactTable.build(pair, ...))")
        if list(_PACK) != _TABLE_FIELDS:
            raise RuntimeError("the packed layout of vtsim.geometry.ContactTable has changed: update fast_element")
        if not hasattr(cm, "tables"):
            raise ValueError(f"WheelRailElement: contact_model = {type(cm).__name__}, expected a "
                             "vtsim.contact.ContactModel")
        self.element = element
        w = element.wheels
        nw = element.n_wheels
        self.w_body = np.ascontiguousarray(w.body, dtype=np.int64)
        fi = element._friction_index
        self.w_fric = np.zeros(nw, dtype=np.int64) if fi is None else np.ascontiguousarray(fi, dtype=np.int64)
        w_f = np.zeros((nw, 4))
        w_f[:, 0] = w.side
        w_f[:, 1] = w.lateral_position
        w_f[:, 2] = np.broadcast_to(element.nominal_height, (nw,))
        self.w_f = w_f
        tr = element.track
        self.trk = np.ascontiguousarray(np.stack([tr.x, tr.y, tr.z, tr.heading, tr.roll]))
        self.trk_p = np.array([tr.s0, tr.step, tr.inv_step, float(tr.n)])
        # contact table: the axes among dy and yaw with more than one node, their scaling, strides and the cell
        # corners; the roll axis (the last, stride 1) as slices
        axes = [table.dy, table.yaw, table.roll]
        dims = [d for d in range(2) if axes[d].size > 1]
        D = len(dims)
        strides = [len(table.yaw) * len(table.roll), len(table.roll), 1]
        inv = [(axes[d].size - 1) / (axes[d][-1] - axes[d][0]) for d in dims]
        lo = [axes[d][0] for d in dims]
        self.tab_dims = np.array(dims, dtype=np.int64)
        corner = [sum(((c >> (D - 1 - k)) & 1) * strides[dims[k]] for k in range(D)) for c in range(1 << D)]
        self.tab_i = np.array([axes[d].size - 2 for d in dims] + [strides[d] for d in dims] + corner,
                              dtype=np.int64)
        roll = table.roll
        h_roll = float(roll[1] - roll[0]) if roll.size > 1 else 0.0
        self.tab_f = np.array(inv + [lo[k] * inv[k] for k in range(D)] + [float(axes[d].size - 1) for d in dims]
                              + [table.nominal_radius, float(roll[0]), 1.0 / h_roll if h_roll else 0.0, h_roll,
                                 float(roll.size), float(table.roll_weight == "linear")])
        self.packed = table._packed
        if self.packed.shape[1] != N_SLOTS * len(_TABLE_FIELDS) or self.packed.dtype != np.float64:
            raise RuntimeError("unexpected contact table array layout")
        fill = np.zeros(len(_TABLE_FIELDS))
        fill[_GAP] = INACTIVE_FILL["gap"]
        fill[_RR] = table.nominal_radius
        fill[_NZ] = 1.0
        self.fill = fill
        # contact model: the constant tables of vtsim.contact.patch_solver
        self.nmod = ps.NORMAL_CODES[cm.normal_name]
        self.m = table.n_strips if self.nmod != HERTZ else 0
        strips = table._strips if self.nmod != HERTZ else np.zeros((1, 1))
        if self.nmod != HERTZ and strips.shape[1] != N_SLOTS * 4 * self.m:
            raise RuntimeError("unexpected contact table strip array layout")
        mt = cm.tables(self.m)
        log_r, log_g, t_nodes, ktab, strip_c, cell_c, edges = mt.tables
        fr = mt.friction
        self.meta = dict(cm._meta)
        self.no_irr = np.zeros((N_IRR, nw))
        self.n_wheels = nw
        self.cf, self.ci = pack_constants(
            [self.trk, self.trk_p, self.w_f, self.tab_f, self.fill, self.packed, mt.settings, log_r, log_g, t_nodes,
             ktab, strip_c, cell_c, fr[0], fr[1], fr[2], fr[4],
             np.array([element.nominal_half_spacing, element.normal_damping, MIN_CURVATURE]), strips, edges],
            [self.w_body, self.w_fric, self.tab_dims, self.tab_i, fr[3], fr[5],
             np.array([mt.code[0], mt.code[1], self.m])])
        self._layouts = {}
        nf, ni, nk = work_size(self.nmod, cm.nx, cm.ny)
        self.work = (np.empty(nf), np.empty(ni, dtype=np.int64), np.empty(nk),
                     np.zeros(workspace_size(cm.nx, cm.ny, self.m)))

    def evaluate(self, position, rotation, velocity, omega, distributions=False, offset_delta=None):
        """Forces and moments on the bodies (global, (B, 3) each) and the :class:`FastLast` of this evaluation.

        With ``distributions`` the patches of the loaded slots are solved again by
        :meth:`vtsim.contact.ContactModel.solve` with their cell distributions (``last["patches"]``).
        ``offset_delta`` ((N_IRR, W) or None) is added to the rail offsets: the flexible track's Jacobian
        perturbs them.

        Raises
        ------
        ValueError
            When a wheel leaves the contact table or its state is not finite, naming the wheel and the values.
        """
        el = self.element
        position, rotation, velocity, omega, guess = self._state(position, rotation, velocity, omega)
        irr = self._rail_offsets(position, rotation, guess)
        if offset_delta is not None:
            irr = offset_delta if irr is None else irr + offset_delta
        if irr is not None:
            out = element_kernel(position, rotation, velocity, omega, guess, irr, True, self.cf, self.ci, *self.work)
        else:
            out = element_kernel(position, rotation, velocity, omega, guess, self.no_irr, False, self.cf, self.ci,
                                 *self.work)
        last = self._last(out, position.shape[0])
        el._s_guess = last["s"]
        fm = out[last._layout[0]:last._layout[1]].reshape(2, -1, 3)
        if distributions:
            last.solve_patches(distributions=True)
        return fm[0], fm[1], last

    def evaluate_perturbed(self, position, rotation, velocity, omega, deltas):
        """The :class:`FastLast` of one evaluation for each rail-offset perturbation in ``deltas`` (each
        (N_IRR, W), added to the offsets as ``offset_delta`` of :meth:`evaluate`), the offsets themselves evaluated
        once; the element's arc-length guess is left as it was."""
        position, rotation, velocity, omega, guess = self._state(position, rotation, velocity, omega)
        irr = self._rail_offsets(position, rotation, guess)
        lasts = []
        for delta in deltas:
            d = delta if irr is None else irr + delta
            out = element_kernel(position, rotation, velocity, omega, guess, d, True, self.cf, self.ci, *self.work)
            lasts.append(self._last(out, position.shape[0]))
        return lasts

    def _state(self, position, rotation, velocity, omega):
        position = np.ascontiguousarray(position, dtype=float)
        rotation = np.ascontiguousarray(rotation, dtype=float)
        velocity = np.ascontiguousarray(velocity, dtype=float)
        omega = np.ascontiguousarray(omega, dtype=float)
        guess = self.element._s_guess
        if guess is None or len(guess) != self.n_wheels:
            guess = position[self.w_body, 0] + rotation[self.w_body, 0, 1] * self.w_f[:, 1]
        return position, rotation, velocity, omega, guess

    def _rail_offsets(self, position, rotation, guess):
        """The rail offsets (N_IRR, W) of the irregularity and the flexible track's rail motion at the wheels, or
        None without either."""
        el = self.element
        motion = el.rail_motion
        if el.irregularity is None and motion is None:
            return None
        # evaluated by their own code at the projected arc lengths; the element kernel repeats the projection from
        # the same guess (identical result)
        _, s, _, _ = project_kernel(position, rotation, guess, self.w_body, self.w_f, self.trk, self.trk_p)
        irr = np.zeros((N_IRR, self.n_wheels))
        if el.irregularity is not None:
            irr[:4] = el.irregularity.rail_offsets(s, el.wheels.side)
        if motion is not None:
            motion.add_offsets(s, irr)
        return irr

    def _last(self, out, nb):
        """The :class:`FastLast` of the element kernel's output ``out`` (raises its failure, if any)."""
        nw = self.n_wheels
        layout = self._layouts.get(nb)
        if layout is None:
            layout = self._layouts[nb] = tuple(int(v) for v in output_layout(nb, nw, self.m))
        if out[0] != OK:
            self._raise(int(out[0]), int(out[1]), out, layout)
        o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = layout
        return FastLast(self, out, out[o_wh:o_rot].reshape(7, nw)[WH_S], layout)

    def _raise(self, status, wheel, out, layout):
        o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = layout
        wh = out[o_wh:o_rot].reshape(7, self.n_wheels)
        label = self.element.wheels.labels[wheel] if 0 <= wheel < len(self.element.wheels.labels) else str(wheel)
        dy, dz, roll, yaw, s = (float(wh[k, wheel]) for k in (WH_DY, WH_DZ, WH_ROLL, WH_YAW, WH_S))
        where = (f"wheel {label} at s = {s:.2f} m (dy = {dy * 1e3:.2f} mm, dz = {dz * 1e3:.2f} mm, "
                 f"yaw = {yaw * 1e3:.2f} mrad, roll = {roll * 1e3:.2f} mrad)")
        if status == TABLE_RANGE:
            t = self.element.table
            raise ValueError(f"{where} is outside the contact table (dy {t.dy[0] * 1e3:.1f} to {t.dy[-1] * 1e3:.1f} mm, "
                             f"yaw {t.yaw[0] * 1e3:.1f} to {t.yaw[-1] * 1e3:.1f} mrad): the wheel has left the "
                             "rail head, or the state has diverged")
        if status == NOT_FINITE:
            raise ValueError(f"{where}: non-finite contact input (penetration, curvature or creepage)")
        raise ValueError(f"{where}: the contact table's geometry strips of a loaded slot are not finite or not "
                         "increasing")


class FastLast(Mapping):
    """:attr:`WheelRailElement.last`: the per-contact results of an evaluation, by name.

    Arrays are views of the kernel's outputs (fresh for every evaluation); ``contact_points`` (a
    :class:`vtsim.geometry.ContactPoints`), ``patches`` (a :class:`vtsim.contact.PatchSet` of the slots in
    contact, or None), ``active`` and ``live`` are built on first access.
    """

    _KEYS = ("s", "speed", "dy", "dz", "roll", "yaw", "frame_rotation", "active", "normal_force", "force_x",
             "force_y", "spin_moment", "creepage_x", "creepage_y", "spin", "force_global", "position_global",
             "normal_global", "contact_points", "patches", "live", "scale")
    _SC_KEYS = {"normal_force": "normal_force", "force_x": "force_x", "force_y": "force_y",
                "spin_moment": "spin_moment", "creepage_x": "creepage_x", "creepage_y": "creepage_y",
                "spin": "spin", "scale": "scale"}

    def __init__(self, fast, out, s, layout):
        self._fast = fast
        self._out = out
        self._layout = layout
        self._cache = {"s": s}

    @property
    def _wh(self):
        o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = self._layout
        return self._out[o_wh:o_rot].reshape(7, -1)

    @property
    def _sc(self):
        o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = self._layout
        return self._out[o_sc:o_vec].reshape(_N_SC, -1, N_SLOTS)

    @property
    def _vec(self):
        o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = self._layout
        return self._out[o_vec:o_st].reshape(5, -1, N_SLOTS, 3)

    @property
    def _st(self):
        o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = self._layout
        return self._out[o_st:end].reshape(self._fast.n_wheels, N_SLOTS, 4, self._fast.m)

    def __iter__(self):
        return iter(self._KEYS)

    def __len__(self):
        return len(self._KEYS)

    def __getitem__(self, key):
        try:
            return self._cache[key]
        except KeyError:
            pass
        value = self._build(key)
        self._cache[key] = value
        return value

    def _build(self, key):
        if key == "frame_rotation":
            o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = self._layout
            return self._out[o_rot:o_sc].reshape(-1, 3, 3)
        if key in WH:
            return self._wh[WH[key]]
        if key in self._SC_KEYS:
            return self._sc[SC[self._SC_KEYS[key]]]
        if key in ("force_global", "position_global", "normal_global"):
            return self._vec[_VEC_NAMES.index(key)]
        if key == "active":
            return (self._sc[SC["cp_active"]] > 0.5) & (self._sc[SC["gap"]] < 0.0)
        if key == "live":
            return np.flatnonzero(self["active"].ravel())
        if key == "contact_points":
            return self._contact_points()
        if key == "patches":
            return self._patches()
        raise KeyError(key)

    def _contact_points(self):
        sc = self._sc
        nw, k = sc.shape[1:]
        f = {name: sc[SC[name]] for name in _SC_NAMES[:11]}
        st = self._st
        return ContactPoints(active=sc[SC["cp_active"]] > 0.5, kind=np.broadcast_to(np.arange(k), (nw, k)),
                             position=self._vec[0], normal=self._vec[1], strip_y=st[:, :, 0], strip_gap=st[:, :, 1],
                             strip_x0=st[:, :, 2], strip_radius=st[:, :, 3], **f)

    def contact_input(self, live=None):
        """The :class:`vtsim.contact.ContactInput` of the loaded slots (in the order of ``live``; or of the slots
        ``live``, flat indices ``wheel * n_slots + slot`` of loaded slots), in the contact frame of each wheel: what
        :meth:`vtsim.contact.ContactModel.solve` needs to solve the same patches.

        The geometry strips of a right wheel, which the table holds for a left wheel (pair coordinates), are
        mirrored into its contact frame (reversed, ``y`` negated) with ``rail_direction`` -1; the contact model
        mirrors them back, so the patches are the element's own to round-off.
        """
        from vtsim.contact.inputs import ContactInput

        live = self["live"] if live is None else np.asarray(live)
        sc = self._sc.reshape(self._sc.shape[0], -1)
        k = self._sc.shape[2]
        fast = self._fast
        el = fast.element
        wheel = live // k
        side = el.wheels.side[wheel]

        def row(name):
            return np.array(sc[SC[name]][live])

        strips = {}
        if fast.m > 0:
            st = self._st.reshape(-1, 4, fast.m)[live]
            right = side < 0
            st = st.copy()
            st[right] = st[right][:, :, ::-1]
            st[right, 0] *= -1.0
            strips = dict(strip_y=st[:, 0], strip_gap=st[:, 1], strip_x0=st[:, 2], strip_radius=st[:, 3])
        fi = el._friction_index
        return ContactInput(
            penetration=-row("gap"), curvature_x=np.maximum(row("curvature_x"), MIN_CURVATURE),
            curvature_y=np.maximum(row("curvature_y"), MIN_CURVATURE), creepage_x=row("creepage_x"),
            creepage_y=row("creepage_y"), spin=row("spin"), speed=np.array(self._wh[WH_SPEED_SAFE][wheel]),
            rail_y=row("y_rail"), track_s=np.array(self["s"][wheel]), rail_direction=np.asarray(side, dtype=float),
            friction_index=None if fi is None else fi[wheel], **strips)

    def solve_patches(self, distributions=True, live=None):
        """Solve the loaded slots (or the loaded slots ``live`` of them, see :meth:`contact_input`) again with
        :meth:`vtsim.contact.ContactModel.solve` (with the cell distributions by default); when all loaded slots
        are solved, the result is kept as ``self["patches"]``."""
        live = self["live"] if live is None else np.asarray(live)
        if not live.size:
            if live is self["live"]:
                self._cache["patches"] = None
            return None
        inp = self.contact_input(live)
        pset = self._fast.element.contact_model.solve(inp, distributions=distributions)
        if live is self["live"]:
            self._cache["patches"] = pset
        return pset

    @property
    def raw(self):
        """``(out, layout)``: the flat output of :func:`element_kernel` and its offsets (:func:`output_layout`),
        for compiled readers (the recorder)."""
        return self._out, self._layout

    def _patches(self):
        live = self["live"]
        if not live.size:
            return None
        sc = self._sc.reshape(self._sc.shape[0], -1)
        k = self._sc.shape[2]

        def row(name):
            return sc[SC[name]][live]

        return PatchSet(normal_force=row("p_normal_force"), force_x=row("p_force_x"), force_y=row("p_force_y"),
                        spin_moment=row("p_spin_moment"), creepage_x=row("creepage_x"),
                        creepage_y=row("creepage_y"), spin=row("spin"),
                        speed=self._wh[WH["speed_safe"]][live // k], penetration=row("p_penetration"),
                        semi_axis_a=row("p_semi_axis_a"), semi_axis_b=row("p_semi_axis_b"),
                        peak_pressure=row("p_peak_pressure"), friction_mean=row("p_friction_mean"),
                        meta=dict(self._fast.meta))
