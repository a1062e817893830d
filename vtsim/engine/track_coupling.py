"""Coupling of the wheel–rail element to a flexible track window (:class:`vtsim.track.structure.TrackStructure`).

The track's linear dynamics live in Exudyn as constant sparse matrices (:mod:`vtsim.engine.model`). This module is
the part that knows both sides, without Exudyn:

* the window: a stretch of track fixed in space while the vehicle runs through one shift distance ``P`` (a whole
  number of structural periods); then the track state is shifted back by ``P``
  (:meth:`TrackStructure.shift`), the window moves forward by ``P`` and the run goes on. The structure is periodic
  with ``P``, so the shifted state is the same physical state; what enters at the front starts at rest (its
  distance ahead of the leading wheel is chosen so that the rail there has not yet moved);
* the coupled degrees of freedom: the rail DOFs of the beam elements that a wheel can occupy during one shift
  distance. Only these are handed to the Python force function of the vehicle (each coordinate passed through
  Exudyn's Python interface costs about 0.15 us three times an evaluation; the other DOFs stay in C++);
* the rail motion at each wheel (:meth:`add_offsets`): lateral and vertical displacement of the rail head, their
  slopes along the track, the rail's roll and the velocity of its material, from the beam shape functions; the
  element adds them to the rail offsets of the irregularities, so contact geometry, approach rate and creepages
  see the moving rail;
* the contact forces on the rails (:meth:`rail_loads`): equal and opposite to the wheels', applied at each wheel's
  track position as consistent nodal loads of the lateral and vertical force and of the moment about the rail axis;
* the coupling blocks of the implicit solver's Jacobian (:meth:`jacobian_blocks`).
"""
from __future__ import annotations

import numpy as np

from vtsim._jit import kernel
from vtsim.engine.fast_element import (IRR_DY, IRR_DZ, IRR_ROLL, IRR_SLOPE_Y, IRR_SLOPE_Z, IRR_VY, IRR_VZ,
                                       N_IRR, V_CP_POSITION, V_FORCE_GLOBAL, WH_DY, WH_DZ)
from vtsim.track.rail_kernels import rail_motion_kernel

#: Rows of the element's rail offsets that :func:`vtsim.track.rail_kernels.rail_motion_kernel` adds to (its order).
_MOTION_ROWS = np.array([IRR_DY, IRR_DZ, IRR_SLOPE_Y, IRR_SLOPE_Z, IRR_ROLL, IRR_VY, IRR_VZ], dtype=np.int64)


class TrackWindowError(RuntimeError):
    """A wheel left the part of the track window that is coupled to the vehicle."""


class TrackCoupling:
    """A flexible track window under one vehicle.

    Parameters
    ----------
    structure : vtsim.track.structure.TrackStructure
        The window (its ``start`` is the track position of node 0, m).
    wheel_side : ndarray, shape (W,)
        +1 left wheel (left rail), -1 right.
    wheel_s : ndarray, shape (W,), m
        Track positions of the wheels at t = 0.
    nominal_height : ndarray, shape (W,), m
        Height of each wheel's reference point above its rail head at contact (the element's nominal height).
    shift_distance : float, m
        Distance the window moves at a shift: a whole number of the structure's periods.
    """

    def __init__(self, structure, wheel_side, wheel_s, nominal_height, shift_distance: float):
        self.structure = structure
        self.side = np.asarray(wheel_side, dtype=float)
        self.rail = np.where(self.side > 0, 0, 1).astype(np.int64)
        self.nominal_height = np.ascontiguousarray(nominal_height, dtype=float)
        n_periods = shift_distance / structure.period
        if abs(n_periods - round(n_periods)) > 1e-9 or round(n_periods) < 1:
            raise ValueError(f"track window: shift distance {shift_distance} m is not a whole number of the "
                             f"structure's period {structure.period} m")
        self.shift_periods = int(round(n_periods))
        self.shift_distance = float(shift_distance)
        s0 = np.asarray(wheel_s, dtype=float)
        self.x0 = s0 - structure.start          # window positions of the wheels at t = 0
        self.lead = int(np.argmax(s0))
        if np.min(self.x0) < 0 or np.max(self.x0) + shift_distance > structure.length:
            raise ValueError("track window: the wheels and one shift distance ahead must lie inside the window")
        # coupled DOFs: every element a wheel meets while it runs from x0 to x0 + P (plus a margin for a wheel
        # that runs a little ahead of the leading one at the moment of the shift)
        margin = 0.5 * structure.node_spacing + 0.05
        dofs = []
        for w in range(len(s0)):
            xs = np.arange(self.x0[w] - margin, self.x0[w] + shift_distance + margin, 0.25 * structure.node_spacing)
            xs = np.clip(xs, 0.0, structure.length)
            d, _, _ = structure.rail_interpolation(xs, np.full(xs.shape, self.rail[w]))
            dofs.append(d.ravel())
        coupled = np.unique(np.concatenate(dofs))
        mask = np.zeros(structure.n_dof, dtype=bool)
        mask[coupled] = True
        self.coupled = coupled
        self.free = np.flatnonzero(~mask)
        self._is_coupled = mask
        #: Exudyn's track coordinates: the free DOFs, then the coupled ones (``order[i]`` = structure DOF of
        #: coordinate i).
        self.order = np.concatenate([self.free, self.coupled])
        self.n_coupled = len(coupled)
        self.n_free = len(self.free)
        # position of each structure DOF among the coupled coordinates (-1: free)
        self._local = np.full(structure.n_dof, -1, dtype=np.int64)
        self._local[coupled] = np.arange(len(coupled))
        self.q = np.zeros(structure.n_dof)      # the structure's state (coupled DOFs: as of the last evaluation)
        self.q_t = np.zeros(structure.n_dof)
        self._q_c = self.q[coupled]             # the coupled coordinates of the current evaluation (Exudyn order)
        self._q_t_c = self.q_t[coupled]
        self._interp = None
        nw = len(s0)
        self._dofs = np.zeros((nw, 10), dtype=np.int64)
        self._N = np.zeros((nw, 3, 10))
        self._dN = np.zeros((nw, 3, 10))
        self.shifts = 0

    # ----------------------------------------------------------------------------------------- matrices
    def matrices(self):
        """Mass, stiffness and damping in Exudyn's coordinate order (free, then coupled), scipy CSR."""
        o = self.order
        s = self.structure
        return tuple(m.tocsr()[o][:, o].tocsr() for m in (s.mass, s.stiffness, s.damping))

    def split(self, q_structure):
        """A structure-ordered vector as (free, coupled) parts in Exudyn's order."""
        q = np.asarray(q_structure, dtype=float)
        return q[self.free], q[self.coupled]

    def join(self, q_free, q_coupled):
        """The structure-ordered vector of Exudyn's (free, coupled) parts."""
        q = np.empty(self.structure.n_dof)
        q[self.free] = q_free
        q[self.coupled] = q_coupled
        return q

    # ----------------------------------------------------------------------------------------- state
    def set_state(self, q_coupled, q_t_coupled):
        """The coupled coordinates of the current evaluation (Exudyn order); kept as given (not copied), the
        structure-ordered ``q``, ``q_t`` are updated by :meth:`sync_state`."""
        self._q_c = np.ascontiguousarray(q_coupled, dtype=float)
        self._q_t_c = np.ascontiguousarray(q_t_coupled, dtype=float)

    def set_structure_state(self, q_structure, q_t_structure):
        """Set the whole state (structure order): displacements (m, rad) and velocities."""
        self.q[:] = q_structure
        self.q_t[:] = q_t_structure
        self.set_state(self.q[self.coupled], self.q_t[self.coupled])

    def sync_state(self, q_free=None, q_t_free=None):
        """Bring the structure-ordered state ``q``, ``q_t`` up to date: the coupled part from the last
        :meth:`set_state`, the free part from ``q_free``, ``q_t_free`` (Exudyn order) when given."""
        self.q[self.coupled] = self._q_c
        self.q_t[self.coupled] = self._q_t_c
        if q_free is not None:
            self.q[self.free] = q_free
            self.q_t[self.free] = q_t_free

    def shift_due(self, s_lead: float) -> bool:
        """True when the leading wheel has run one shift distance through the window."""
        return s_lead - self.structure.start >= self.x0[self.lead] + self.shift_distance

    def shift(self, *states):
        """Move the window forward by one shift distance; returns the given state vectors (structure order:
        displacements, velocities, accelerations) shifted with it."""
        s = self.structure
        shifted = tuple(s.shift(v, self.shift_periods) for v in states)
        s.start += self.shift_distance
        self.shifts += 1
        return shifted

    # ----------------------------------------------------------------------------------------- element side
    def _interpolation(self, s, irr=None):
        """Element, shape functions and (into ``irr``, when given) the rail motion at the wheels at track positions
        ``s`` (m), in one compiled call; kept in ``_interp`` for the loads, the Jacobian and the channels."""
        s_ = self.structure
        s = np.asarray(s, dtype=float)
        x = s - s_.start
        lo, hi = x.min(), x.max()
        if lo < 0 or hi > s_.length:
            w = int(np.argmax((x < 0) | (x > s_.length)))
            raise TrackWindowError(f"wheel {w} at s = {s[w]:.2f} m is outside the flexible track window "
                                   f"[{s_.start:.2f}, {s_.start + s_.length:.2f}] m")
        out = irr if irr is not None else self._no_irr()
        bad = rail_motion_kernel(x, self.rail, s_.node_spacing, s_.n_nodes, s_.head_height, self.nominal_height,
                                 self._q_c, self._q_t_c,
                                 self._local, _MOTION_ROWS, out, self._dofs, self._N, self._dN)
        if bad >= 0:
            raise TrackWindowError(f"wheel {bad} at s = {s[bad]:.2f} m ran beyond the coupled part of the track "
                                   "window (did the vehicle run backwards or much faster than its wheels?)")
        self._interp = (s.copy(), self._dofs.copy(), self._N.copy(), self._dN.copy())
        return self._interp[1:]

    def _no_irr(self):
        return np.zeros((N_IRR, len(self.side)))

    def add_offsets(self, s, irr):
        """Add the elastic motion of the rail under each wheel to the element's rail offsets ``irr`` (7, W): lateral
        and vertical offset (the lateral one with the roll's arm to the wheel's centre), their slopes, the roll and
        the velocities of the rail material (:func:`vtsim.track.rail_kernels.rail_motion_kernel`)."""
        self._interpolation(s, irr)
        return irr

    def _arms(self, fast, out, layout):
        """Force-weighted arm (lateral, vertical) of each wheel's contacts about its rail's beam axis, m."""
        o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = layout
        nw = len(self.side)
        wh = out[o_wh:o_rot].reshape(7, nw)
        vec = out[o_vec:o_st].reshape(5, nw, -1, 3)
        cp = vec[V_CP_POSITION]                       # pair coordinates, relative to the wheel centre
        # track axes: the pair's y is mirrored for a right wheel; dy is already in track axes
        # the wheel's dy is relative to the rolled rail (it holds the roll's arm, see rail_motion_kernel); the contact
        # positions are in track axes
        arm_y = self.side[:, None] * cp[:, :, 1] + (wh[WH_DY] - (self.nominal_height + self.structure.head_height)
                                                    * self._rail_roll())[:, None]
        arm_z = cp[:, :, 2] + (wh[WH_DZ] + self.nominal_height)[:, None] + self.structure.head_height
        return arm_y, arm_z, vec[V_FORCE_GLOBAL]

    def rail_loads(self, last):
        """Generalised forces of the contact forces on the coupled rail DOFs (Exudyn order), N and N m: each wheel's
        force on its rail (lateral, vertical, and the moment about the rail axis of the contact forces at their
        contact points) as consistent nodal loads (:func:`_rail_loads_kernel`)."""
        _, dofs, N, _ = self._interp
        o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = last._layout
        f = np.zeros(self.n_coupled)
        _rail_loads_kernel(last._out, o_wh, o_rot, o_vec, o_st, self.side, self.nominal_height,
                           self.structure.head_height, self._rail_roll(), N, dofs, self._local, f)
        return f

    def _rail_roll(self):
        """Roll of the rail under each wheel (rad) at the last interpolation."""
        _, dofs, N, _ = self._interp
        k = self._local[dofs]
        q = np.where(k >= 0, self._q_c[np.maximum(k, 0)], 0.0)
        return np.einsum("wj,wj->w", N[:, 2], q)

    # ----------------------------------------------------------------------------------------- Jacobian
    def interpolation_ahead(self, lead):
        """Elements and shape functions (``dofs``, ``N``) at the wheels moved ``lead`` (W,) m along the track from
        their positions of the last evaluation; None where that leaves the coupled DOFs (the caller keeps the
        current ones)."""
        s_ = self.structure
        s = self._interp[0] + np.asarray(lead, dtype=float)
        x = np.clip(s - s_.start, 0.0, s_.length)
        nw = len(self.side)
        dofs = np.zeros((nw, 10), dtype=np.int64)
        N = np.zeros((nw, 3, 10))
        dN = np.zeros((nw, 3, 10))
        bad = rail_motion_kernel(x, self.rail, s_.node_spacing, s_.n_nodes, s_.head_height, self.nominal_height,
                                 self._q_c, self._q_t_c,
                                 self._local, _MOTION_ROWS, self._no_irr(), dofs, N, dN)
        return None if bad >= 0 else (dofs, N)

    def offset_map(self, interp=None):
        """Per wheel, how the perturbed offset rows depend on the coupled rail DOFs: (W, 3, 10) for the
        displacements (head lateral, vertical, roll) and the same rows of velocity (head lateral, vertical);
        at the wheels' positions, or from ``interp = (dofs, N)``."""
        dofs, N = interp if interp is not None else self._interp[1:3]
        h = self.structure.head_height
        B = np.empty(N.shape)
        B[:, 0] = N[:, 0] - (h + self.nominal_height[:, None]) * N[:, 2]   # as in add_offsets
        B[:, 1] = N[:, 1]
        B[:, 2] = N[:, 2]
        return dofs, B

    def jacobian_blocks(self, last, position, rotation, q_bodies, sens_f, sens_m, f_q: float, f_v: float,
                        interps=(None,)):
        """Coupling blocks of the Jacobian of the left-hand side, ``-(f_q dQ/dq + f_v dQ/dq_t)``.

        Each wheel's contact loads depend on the motion of its rail relative to the wheel: the offsets
        ``r = (head lateral, vertical, roll)`` of the rail and the velocity ``u = (lateral, vertical)`` of its
        material. ``sens_f`` and ``sens_m`` are the derivatives of the wheel's total contact force and of its moment
        about the body's centre (global) with respect to ``(r, u)``, from differences of the element (the caller's).
        The rail DOFs move ``r`` and ``u`` through the beam shape functions; the wheel's body moves them the other
        way (a wheel displaced by d sees its rail displaced by -d). The loads on the rail are minus the wheel's,
        as consistent nodal loads with the contact's arms about the rail axis (their change is left out).

        Parameters
        ----------
        last : the element's unperturbed evaluation
        position, rotation : (B, 3), (B, 3, 3)
            Body centres and rotation matrices.
        q_bodies : (6 B,)
            The bodies' coordinates (rotation vectors for the right Jacobian of the rotation coordinates).
        sens_f, sens_m : ndarray, (W, 3, 5)
        f_q, f_v : float
        interps : sequence of (dofs, N) or None
            The rail elements and shape functions to couple with, one set of blocks each (None: at the wheels'
            positions); see :meth:`interpolation_ahead`. What does not depend on them (the wheel side) is computed
            once.

        Returns
        -------
        local : (L W, 10) coupled-local rail DOFs of each wheel, the L sets of ``interps`` one after the other
        J_wr : (L W, 6, 10) wheel body rows x rail columns
        J_rw : (L W, 10, 6) rail rows x wheel body columns
        J_rr : (L W, 10, 10)
        """
        out, layout = last._out, last._layout
        nw = len(self.side)
        o_rot, o_sc = layout[2], layout[3]
        T = out[o_rot:o_sc].reshape(nw, 3, 3)                          # track axes (columns), per wheel
        body = last._fast.w_body
        R = rotation[body]
        arm_y, arm_z, f_global = self._arms(last._fast, out, layout)
        fn = np.abs(f_global[:, :, 2]) + 1e-9
        wsum = fn.sum(axis=1)
        ay = np.sum(arm_y * fn, axis=1) / wsum
        az = np.sum(arm_z * fn, axis=1) / wsum
        Tyz = T[:, :, 1:3]                                               # (W, 3, 2)
        # wheel body loads as generalised forces: global force, body-frame moment
        Rt_sm = np.einsum("wgi,wgc->wic", R, sens_m)                      # (W, 3, 5)
        S_gen = np.concatenate([sens_f, Rt_sm], axis=1)                  # (W, 6, 5)
        # wheel body coordinates -> the wheel's own offsets (translation, then rotation vector)
        a_w = self._centre_arm(last, position, body)                     # taping-line centre - body centre
        a_c = self._contact_arm(last, position, body, f_global)          # loaded contact - body centre
        Jr = _right_jacobians(q_bodies.reshape(-1, 6)[body, 3:])          # (W, 3, 3)
        RJ = np.einsum("wij,wjk->wik", R, Jr)                             # global rotation per coordinate
        C = np.zeros((nw, 3, 6))
        for row, axis in ((0, 1), (1, 2)):
            t = T[:, :, axis]
            C[:, row, :3] = t
            C[:, row, 3:] = np.einsum("wg,wgk->wk", np.cross(a_w, t), RJ)
        C[:, 2, 3:] = np.einsum("wg,wgk->wk", T[:, :, 0], RJ)
        D = np.zeros((nw, 2, 6))                                          # wheel velocity -> contact velocity
        for row, axis in ((0, 1), (1, 2)):
            t = T[:, :, axis]
            D[:, row, :3] = t
            D[:, row, 3:] = np.einsum("wg,wgk->wk", np.cross(a_c, t), R)   # q_t holds the body-frame omega
        # a wheel's motion is its rail's opposite: dF/dq_wheel = -S C; the force's part, before the rail's H^T
        SC = np.einsum("wgr,wrk->wgk", sens_f[:, :, :3], C)               # (W, 3, 6)
        SD = np.einsum("wgr,wrk->wgk", sens_f[:, :, 3:], D)
        blocks = []
        for interp in interps:
            dofs, B = self.offset_map(interp)
            # the velocity rows: the rail head's material velocity (lateral v - h phi, vertical w)
            Bv = B[:, :2].copy()
            Bv[:, 0] = B[:, 0] + self.nominal_height[:, None] * B[:, 2]
            N = interp[1] if interp is not None else self._interp[2]
            H = np.empty((nw, 2, N.shape[2]))
            H[:, 0] = N[:, 0] - az[:, None] * N[:, 2]
            H[:, 1] = N[:, 1] + ay[:, None] * N[:, 2]
            # rail DOFs -> (r, u)
            Jwr = -(f_q * np.einsum("wcr,wrj->wcj", S_gen[:, :, :3], B)
                    + f_v * np.einsum("wcr,wrj->wcj", S_gen[:, :, 3:], Bv))
            # rail loads: Q_r = H^T (y, z of the force on the rail) = -H^T Tyz^T F_wheel
            HT = np.einsum("wci,wgc->wig", H, Tyz)                        # (W, 10, 3): H^T Tyz^T
            dQr_dq = -np.einsum("wig,wgr,wrj->wij", HT, sens_f[:, :, :3], B)
            dQr_dqt = -np.einsum("wig,wgr,wrj->wij", HT, sens_f[:, :, 3:], Bv)
            Jrr = -(f_q * dQr_dq + f_v * dQr_dqt)
            Jrw = -(f_q * np.einsum("wig,wgk->wik", HT, SC) + f_v * np.einsum("wig,wgk->wik", HT, SD))
            blocks.append((self._local[dofs], Jwr, Jrw, Jrr))
        return tuple(np.concatenate([blk[i] for blk in blocks]) for i in range(4))

    @staticmethod
    def _centre_arm(last, position, body):
        """Reference point of each wheel (taping-line centre) relative to its body's centre, global (W, 3)."""
        from vtsim.engine.fast_element import V_CP_POSITION, V_POSITION_GLOBAL

        out, layout = last._out, last._layout
        nw = len(body)
        o_rot, o_sc = layout[2], layout[3]
        T = out[o_rot:o_sc].reshape(nw, 3, 3)
        vec = out[layout[4]:layout[5]].reshape(5, nw, -1, 3)
        side = last._fast.w_f[:, 0]
        cp = vec[V_CP_POSITION][:, 0].copy()
        cp[:, 1] *= side
        centre = vec[V_POSITION_GLOBAL][:, 0] - np.einsum("wij,wj->wi", T, cp)
        return centre - position[body]

    @staticmethod
    def _contact_arm(last, position, body, f_global):
        """Normal-force-weighted contact position of each wheel relative to its body's centre, global (W, 3)."""
        from vtsim.engine.fast_element import V_POSITION_GLOBAL

        out, layout = last._out, last._layout
        nw = len(body)
        vec = out[layout[4]:layout[5]].reshape(5, nw, -1, 3)
        weight = np.abs(f_global[:, :, 2]) + 1e-12
        p = np.sum(vec[V_POSITION_GLOBAL] * weight[:, :, None], axis=1) / weight.sum(axis=1)[:, None]
        return p - position[body]

    def channels(self, q_free=None, q_t_free=None):
        """Track channels under each wheel at the current state (see ``TrackStructure.channels``); the supports'
        channels need the free DOFs too (``q_free``, ``q_t_free``, Exudyn order)."""
        self.sync_state(q_free, q_t_free)
        s, dofs, N, dN = self._interp
        return self.structure.channels(self.q, self.q_t, s - self.structure.start, self.rail)


def _right_jacobians(theta):
    """Right Jacobians of rotation vectors (n, 3) -> (n, 3, 3), as ``vtsim.engine.fast_element._right_jacobian``:
    the body-frame rotation increment of a change of the rotation-vector coordinates."""
    theta = np.asarray(theta, dtype=float)
    a2 = np.sum(theta * theta, axis=1)
    a = np.sqrt(a2)
    small = a < 1e-6
    safe = np.where(small, 1.0, a)
    c1 = np.where(small, 0.5 - a2 / 24.0, (1.0 - np.cos(safe)) / safe ** 2)
    c2 = np.where(small, 1.0 / 6.0 - a2 / 120.0, (safe - np.sin(safe)) / safe ** 3)
    x, y, z = theta[:, 0], theta[:, 1], theta[:, 2]
    K = np.zeros((len(theta), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 0], K[:, 1, 2], K[:, 2, 0], K[:, 2, 1] = -z, y, z, -x, -y, x
    K2 = np.einsum("nij,njk->nik", K, K)
    return np.eye(3)[None] - c1[:, None, None] * K + c2[:, None, None] * K2


def wheel_loads(last, position):
    """Total contact force and moment about the body centre of each wheel (global, (W, 3) each)."""
    from vtsim.engine.fast_element import SC_SPIN_MOMENT, V_NORMAL_GLOBAL, V_POSITION_GLOBAL

    out, layout = last._out, last._layout
    fast = last._fast
    nw = fast.n_wheels
    vec = out[layout[4]:layout[5]].reshape(5, nw, -1, 3)
    sc = out[layout[3]:layout[4]].reshape(-1, nw, vec.shape[2])
    f = vec[V_FORCE_GLOBAL]
    arm = vec[V_POSITION_GLOBAL] - position[fast.w_body][:, None, :]
    m = np.cross(arm, f) + sc[SC_SPIN_MOMENT][:, :, None] * vec[V_NORMAL_GLOBAL]
    return f.sum(axis=1), m.sum(axis=1)


@kernel
def _rail_loads_kernel(out, o_wh, o_rot, o_vec, o_st, side, nominal_height, head_height, rail_roll, N, dofs, local,
                       f):
    """Consistent nodal loads of the contact forces on the rails, added to ``f`` (coupled DOFs).

    From the element's flat output (:func:`vtsim.engine.fast_element.output_layout`): per wheel the force of the
    wheel on its rail in track axes (minus the contact forces, turned by the wheel's track axes), its lateral and
    vertical sums and its moment about the rail's beam axis, with each contact's arms (lateral: the contact's
    track-axis y, mirrored for a right wheel, plus the wheel's lateral offset from the rail's beam axis, which is the
    element's offset relative to the rolled rail less the roll's arm ``(nominal height + head height) rail_roll``;
    vertical: the contact's height above the beam axis); then ``N.T @ (Fy, Fz, Mx)`` at the element's DOFs
    (``local`` maps them to ``f``).
    """
    nw = side.shape[0]
    m = (o_st - o_vec) // (15 * nw)                                 # contact slots per wheel
    for w in range(nw):
        dy = out[o_wh + WH_DY * nw + w] - (nominal_height[w] + head_height) * rail_roll[w]
        dz = out[o_wh + WH_DZ * nw + w]
        r0 = o_rot + 9 * w
        fy_sum = 0.0
        fz_sum = 0.0
        mx = 0.0
        for k in range(m):
            cp = o_vec + ((V_CP_POSITION * nw + w) * m + k) * 3
            fg = o_vec + ((V_FORCE_GLOBAL * nw + w) * m + k) * 3
            # force on the rail in track axes: -R^T f (columns of R are the track axes)
            fy = -(out[r0 + 1] * out[fg] + out[r0 + 4] * out[fg + 1] + out[r0 + 7] * out[fg + 2])
            fz = -(out[r0 + 2] * out[fg] + out[r0 + 5] * out[fg + 1] + out[r0 + 8] * out[fg + 2])
            arm_y = side[w] * out[cp + 1] + dy
            arm_z = out[cp + 2] + dz + nominal_height[w] + head_height
            fy_sum += fy
            fz_sum += fz
            mx += arm_y * fz - arm_z * fy
        for j in range(10):
            k = local[dofs[w, j]]
            if k >= 0:
                f[k] += N[w, 0, j] * fy_sum + N[w, 1, j] * fz_sum + N[w, 2, j] * mx
