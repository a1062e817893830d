"""Coupling of the wheel–rail element to a flexible track window (:class:`vtsim.track.structure.TrackStructure`).

The track is linear: constant sparse mass, stiffness and damping matrices. This module integrates it and couples it
to the vehicle, without Exudyn:

* **the track's own time integration**: the generalised-alpha method in the form that Exudyn's implicit solver uses
  for the vehicle (Arnold and Brüls, "Convergence of the generalized-alpha scheme for constrained mechanical
  systems", Multibody System Dynamics 18, 2007, eqs. 8-10; Chung and Hulbert 1993 for the parameters from the
  spectral radius), with the same step and spectral radius, equilibrium at the end of each step. Its iteration
  matrix ``A = M (1 - alpha_m) / (1 - alpha_f) + h gamma C + h^2 beta K`` is constant: it is factorised once
  (per step size) and each step costs one back substitution.
* **condensation on the wheels**: within a step the track's response to the wheel loads is linear, so the rail's
  lateral and vertical displacement and roll at each wheel are ``X = x0 + S g`` (the motion predicted without this
  step's loads, plus the track's compliance over the step ``S = h^2 beta N A^-1 N^T`` times the loads ``g`` on the
  rails; :func:`vtsim.track.rail_kernels.condensed_rail_kernel`). These ``3 W`` values are the only track
  coordinates the vehicle's solver sees: massless coordinates whose equation is ``g(vehicle, X) - S^-1 (X - x0) = 0``
  (the wheel loads balance the track's resistance over the step). So the vehicle's Newton iteration solves the
  contact and the track together, its matrix stays the size of the vehicle plus three coordinates a wheel, and the
  coupling does not move through a factorised matrix as the wheels roll on: before, the window's rail DOFs under
  the wheels were coordinates of the vehicle's solver, and the wheels' passage along the rail elements made its
  Jacobian stale within a few steps.
* **after each step** (:meth:`TrackCoupling.commit`) the track takes the converged loads: its nodal loads are the
  consistent loads ``N^T g`` at the wheels' positions (the lateral and vertical force and the moment about the rail
  axis of the contact forces at their contact points).
* **the window**: a stretch of track fixed in space while the vehicle runs through one shift distance ``P`` (a whole
  number of structural periods); then the track state is shifted back by ``P`` (:meth:`TrackStructure.shift`) and
  the window moves forward by ``P``. The structure is periodic with ``P``, so the shifted state is the same
  physical state, and the factorised matrix stays valid; what enters at the front starts at rest (its distance
  ahead of the leading wheel is chosen so that the rail there has not yet moved). The vehicle's solver is not
  stopped for it: its track coordinates are the rail's motion at the wheels, wherever the window is.
* the coupled degrees of freedom: the rail DOFs of the beam elements that a wheel can occupy during one shift
  distance; ``A^-1`` is kept as a dense matrix on them.
* the coupling blocks of the vehicle solver's Jacobian (:meth:`TrackCoupling.jacobian_blocks`).
"""
from __future__ import annotations

import math

import numpy as np

from vtsim._jit import kernel
from vtsim.engine.fast_element import (IRR_DY, IRR_DZ, IRR_ROLL, IRR_SLOPE_Y, IRR_SLOPE_Z, IRR_VY, IRR_VZ,
                                       N_IRR, OK, SC_SPIN_MOMENT, V_CP_POSITION, V_FORCE_GLOBAL, V_NORMAL_GLOBAL,
                                       V_POSITION_GLOBAL, WH_DY, WH_DZ, drive_and_generalized_forces,
                                       element_kernel, output_layout, project_kernel, state_kernel)
from vtsim.engine.suspension import add_suspension_loads
from vtsim.engine.track_integrator import TrackIntegrator
from vtsim.track.rail_kernels import compliance_kernel, condensed_rail_kernel

#: Rows of the element's rail offsets that :func:`vtsim.track.rail_kernels.condensed_rail_kernel` adds to (its
#: order).
_MOTION_ROWS = np.array([IRR_DY, IRR_DZ, IRR_SLOPE_Y, IRR_SLOPE_Z, IRR_ROLL, IRR_VY, IRR_VZ], dtype=np.int64)


class TrackWindowError(RuntimeError):
    """A wheel left the part of the track window that is coupled to the vehicle."""


class TrackCoupling:
    """A flexible track window under one vehicle, integrated in time beside it.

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

    Attributes
    ----------
    q, q_t, q_tt : ndarray (n_dof,)
        The track's state at the end of the last step (structure order): displacements (m, rad), velocities,
        accelerations.
    n_coordinates : int
        Coordinates the vehicle's solver holds for the track: the rail's v, w, phi at each wheel.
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
        self.coupled = coupled
        self.n_coupled = len(coupled)
        # position of each structure DOF among the coupled ones (-1: not reachable by a wheel)
        self._local = np.full(structure.n_dof, -1, dtype=np.int64)
        self._local[coupled] = np.arange(len(coupled))
        self.integrator = TrackIntegrator(structure, coupled)
        self.q, self.q_t, self.q_tt = self.integrator.q, self.integrator.q_t, self.integrator.q_tt
        nw = len(s0)
        self.n_wheels = nw
        self.n_coordinates = 3 * nw
        #: the vehicle solver's track coordinates of the current evaluation (v, w, phi at each wheel)
        self.X = np.zeros(3 * nw)
        self._t = 0.0                           # time of the current evaluation
        self._h = 0.0                           # its step
        self._interp = None
        self._dofs = np.zeros((nw, 10), dtype=np.int64)
        self._N = np.zeros((nw, 3, 10))
        self._dN = np.zeros((nw, 3, 10))
        self._no_compliance = np.zeros((3 * nw, 3 * nw))
        self._S_inv = None
        self._step_inputs = None
        self._x0 = np.zeros(3 * nw)
        self._g = np.zeros(3 * nw)
        self._g_elem = np.zeros(3 * nw)
        self.shifts = 0

    # ----------------------------------------------------------------------------------------- state
    def set_structure_state(self, q_structure, q_t_structure, q_tt_structure=None):
        """Set the whole state (structure order): displacements (m, rad), velocities and accelerations (zero when
        not given); the track coordinates ``X`` follow at the wheels' last positions."""
        self.integrator.set_state(q_structure, q_t_structure, q_tt_structure)
        self._step_inputs = None

    def wheel_motion(self, s, velocities=False):
        """The rail's v (m), w (m) and phi (rad) at the wheels at track positions ``s`` (m) from the track's state,
        flat (3 W,) in the order of :attr:`X`; with ``velocities`` also their rates."""
        x = np.asarray(s, dtype=float) - self.structure.start
        dofs, N, _ = self.structure.rail_interpolation(x, self.rail)
        X = np.einsum("wrj,wj->wr", N, self.q[dofs]).ravel()
        if not velocities:
            return X
        return X, np.einsum("wrj,wj->wr", N, self.q_t[dofs]).ravel()

    def set_state(self, t, X):
        """Time (s) and track coordinates (the rail's v, w, phi at each wheel, (3 W,)) of the current evaluation;
        kept as given (not copied)."""
        self._t = float(t)
        self.X = np.ascontiguousarray(X, dtype=float)

    def shift_due(self, s_lead: float) -> bool:
        """True when the leading wheel has run one shift distance through the window."""
        return s_lead - self.structure.start >= self.x0[self.lead] + self.shift_distance

    def shift(self):
        """Move the window forward by one shift distance, the track's state with it."""
        self.integrator.shift(self.shift_periods)
        self.structure.start += self.shift_distance
        self._step_inputs = None
        self.shifts += 1

    # ----------------------------------------------------------------------------------------- integration
    def configure(self, step: float, spectral_radius: float, start_time: float = 0.0):
        """Integrate with the generalised-alpha method of this spectral radius at this step (s), from
        ``start_time`` (s): the vehicle's solver's method and step (:class:`TrackIntegrator`)."""
        self.integrator.configure(step, spectral_radius, start_time)
        self._step_inputs = None

    @property
    def time(self) -> float:
        """Time of the track's state (end of the last step), s."""
        return self.integrator.time

    def step_rate(self):
        """``gamma / (h beta)`` (1/s) of the current evaluation's step (None without a step)."""
        return self.integrator.rate(self._h) if self._S_inv is not None else None

    def commit(self, t):
        """End the step at time ``t`` (s): the track takes the loads that go with the converged coordinates
        (those of the last evaluation, which must be at ``t``) and moves to the end of the step."""
        it = self.integrator
        if it.method is None or float(t) - it.time <= 1e-12 * it.step:
            return
        if abs(self._t - float(t)) > 1e-9 * it.step:
            raise RuntimeError(f"track: the last evaluation was at t = {self._t} s, not at the end of the step "
                               f"t = {t} s")
        it.commit(t, self._g, self._dofs, self._N)
        self._step_inputs = None

    # ----------------------------------------------------------------------------------------- element side
    def _interpolation(self, s, irr):
        """Elements, shape functions, compliance over the step and rail motion at the wheels at track positions
        ``s`` (m), into ``irr``, in one compiled call; kept for the loads, the Jacobian and the channels."""
        s_ = self.structure
        x = np.asarray(s, dtype=float) - s_.start
        self._check_window(s, x)
        h = self._t - self.integrator.time
        step = self._step_inputs
        if step is None or step[0] != h:
            step = self._step_inputs = self._prepare_step(h, x)
        _, q0c, v0c, S_inv, dS, c = step
        bad = condensed_rail_kernel(x, self.rail, s_.node_spacing, s_.n_nodes, s_.head_height, self.nominal_height,
                                    self.X, q0c, v0c, S_inv, dS, c, self._local, _MOTION_ROWS, irr, self._dofs,
                                    self._N, self._dN, self._x0, self._g)
        if bad >= 0:
            raise self._beyond(bad, s)
        self._S_inv = S_inv if c > 0.0 else None
        self._h = h
        self._interp = x + s_.start

    def _check_window(self, s, x):
        """Raise :class:`TrackWindowError` when a wheel at track position ``s`` (window position ``x``, m) is
        outside the window."""
        s_ = self.structure
        if x.min() < 0.0 or x.max() > s_.length:
            w = int(np.argmax((x < 0) | (x > s_.length)))
            raise TrackWindowError(f"wheel {w} at s = {s[w]:.2f} m is outside the flexible track window "
                                   f"[{s_.start:.2f}, {s_.start + s_.length:.2f}] m")

    def vehicle_forces(self, t, q, q_t, fast, reference_positions, rot_kind, drive, suspension, gf):
        """The vehicle object's generalised forces and the track coordinates' equations (6 B + 3 W,) into ``gf``
        from its coordinates ``q``, ``q_t`` at time ``t`` (s), in one compiled call
        (:func:`vehicle_forces_on_track_kernel`); ``fast`` the element's :class:`FastElement`, ``drive`` and
        ``suspension`` (its eleven arguments from ``has_nl`` on) as for
        :func:`vtsim.engine.force_function.vehicle_forces_kernel`. The first evaluation of a step prepares the step
        first, as :meth:`add_offsets` does. Returns False (and has done nothing the Python path does not redo)
        without an earlier evaluation's arc-length guess or where a wheel left the window's coupled part (the
        Python path then raises its error)."""
        el = fast.element
        guess = el._s_guess
        if guess is None or len(guess) != fast.n_wheels:
            return False
        nb = reference_positions.shape[0]
        nv = 6 * nb
        self.set_state(t, q[nv:])
        h = self._t - self.integrator.time
        step = self._step_inputs
        s_ = self.structure
        if step is None or step[0] != h:
            position, rotation, _, _ = state_kernel(q[:nv], q_t[:nv], reference_positions, rot_kind)
            _, s, _, _ = project_kernel(position, rotation, guess, fast.w_body, fast.w_f, fast.trk, fast.trk_p)
            x = s - s_.start
            self._check_window(s, x)
            step = self._step_inputs = self._prepare_step(h, x)
        _, q0c, v0c, S_inv, dS, c = step
        out = vehicle_forces_on_track_kernel(
            q, q_t, reference_positions, rot_kind, guess, fast.w_body, fast.w_f, fast.trk, fast.trk_p, fast.cf,
            fast.ci, *fast.work, *drive, *suspension, float(s_.start), float(s_.length), self.rail,
            float(s_.node_spacing), int(s_.n_nodes), float(s_.head_height), self.nominal_height, self.X, q0c, v0c,
            S_inv, dS, float(c), self._local, _MOTION_ROWS, self._dofs, self._N, self._dN, self._x0, self._g,
            self.side, self._g_elem, gf)
        if out[0] < 0:
            return False
        last = fast._last(out, nb)
        el._s_guess = last["s"]
        el.last = last
        self._S_inv = S_inv if c > 0.0 else None
        self._h = h
        self._interp = np.array(last["s"])
        return True

    def _prepare_step(self, h, x):
        """What the evaluations of a step of size ``h`` share: the predicted rail motion on the coupled DOFs, the
        compliance at the wheels' positions ``x`` (m, in the window) of its first evaluation (the iterations move
        them by far less than a micrometre) and the rate ``gamma / (h beta)``; without a step (``h = 0``) the state
        at the end of the last one."""
        it = self.integrator
        if it.method is None or h <= 1e-12 * it.step:
            return (h, np.ascontiguousarray(self.q[self.coupled]), np.ascontiguousarray(self.q_t[self.coupled]),
                    self._no_compliance, self._no_compliance, 0.0)
        p = it.predict(h)
        s_ = self.structure
        nw = self.n_wheels
        S, dS = np.zeros((3 * nw, 3 * nw)), np.zeros((3 * nw, 3 * nw))
        bad = compliance_kernel(x, self.rail, s_.node_spacing, s_.n_nodes, self._local, p["ainv"],
                                h * h * it.method[2], self._dofs, self._N, self._dN, S, dS)
        if bad >= 0:
            raise self._beyond(bad, x + s_.start)
        return (h, p["q0c"], p["v0c"], _inverse(S), dS, it.rate(h))

    @staticmethod
    def _beyond(w, s):
        return TrackWindowError(f"wheel {w} at s = {s[w]:.2f} m ran beyond the coupled part of the track window "
                                "(did the vehicle run backwards or much faster than its wheels?)")

    def add_offsets(self, s, irr):
        """Add the elastic motion of the rail under each wheel to the element's rail offsets ``irr`` (7, W): lateral
        and vertical offset (the lateral one with the roll's arm to the wheel's centre), their slopes, the roll and
        the velocities of the rail material (:func:`vtsim.track.rail_kernels.condensed_rail_kernel`)."""
        self._interpolation(s, irr)
        return irr

    def rail_loads(self, last):
        """The equations of the track coordinates (3 W,), N and N m: the loads of the wheels on the rails (each
        wheel's lateral and vertical force and the moment about the rail axis of its contact forces at their
        contact points, :func:`_rail_loads_kernel`) less the loads ``S^-1 (X - x0)`` the track takes over the step
        for the coordinates as they are. Zero at the converged step."""
        o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = last._layout
        _rail_loads_kernel(last._out, o_wh, o_rot, o_vec, o_st, self.side, self.nominal_height,
                           self.structure.head_height, self._rail_roll(), self._g_elem)
        return self._g_elem - self._g

    def _rail_roll(self):
        """Roll of the rail under each wheel (rad) of the current evaluation."""
        return self.X[2::3]

    # ----------------------------------------------------------------------------------------- Jacobian
    def condensed_stiffness(self):
        """``S^-1`` (3 W, 3 W) at the last evaluation: the track's stiffness over the step at the wheels, N/m, N,
        N m/rad (None without a step)."""
        return self._S_inv

    def jacobian_blocks(self, last, position, rotation, sens_f, sens_m, f_q: float, f_v: float):
        """Coupling blocks of the Jacobian of the left-hand side, ``-(f_q dQ/dq + f_v dQ/dq_t)``
        (:func:`coupling_jacobian_kernel`, one compiled call).

        Each wheel's contact loads depend on the motion of its rail relative to the wheel: the offsets
        ``r = (head lateral, vertical, roll)`` of the rail and the velocity ``u = (lateral, vertical)`` of its
        material. ``sens_f`` and ``sens_m`` are the derivatives of the wheel's total contact force and of its moment
        about the body's centre (global) with respect to ``(r, u)``, from differences of the element (the caller's).
        The track coordinates ``X`` move ``r`` directly and ``u`` through the method's rate ``gamma / (h beta)``
        (whose product with ``f_q`` is ``f_v``); the wheel's body moves them the other way (a wheel displaced by d
        sees its rail displaced by -d). The loads on the rail are minus the wheel's, with the contact's arms about
        the rail axis (their change is left out). The track's own term, ``f_q S^-1`` on the coordinates, is the
        caller's (:meth:`condensed_stiffness`).

        Parameters
        ----------
        last : the element's unperturbed evaluation
        position, rotation : (B, 3), (B, 3, 3)
            Body centres and rotation matrices.
        sens_f, sens_m : ndarray, (W, 3, 5)
        f_q, f_v : float

        Returns
        -------
        J_wr : (W, 6, 3) wheel body rows x the wheel's track coordinates
        J_rw : (W, 3, 6) track coordinate rows x wheel body columns
        J_rr : (W, 3, 3)
        """
        nw = len(self.side)
        o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = last._layout
        Jwr, Jrw, Jrr = np.zeros((nw, 6, 3)), np.zeros((nw, 3, 6)), np.zeros((nw, 3, 3))
        coupling_jacobian_kernel(last._out, o_wh, o_rot, o_vec, o_st, last._fast.w_body, self.side,
                                 self.nominal_height, self.structure.head_height, self._rail_roll(),
                                 np.ascontiguousarray(position, dtype=float),
                                 np.ascontiguousarray(rotation, dtype=float),
                                 np.ascontiguousarray(sens_f),
                                 np.ascontiguousarray(sens_m), float(f_q), float(f_v), Jwr, Jrw, Jrr)
        return Jwr, Jrw, Jrr

    def channels(self):
        """Track channels under each wheel at the end of the last step, one row each
        (``TrackStructure.channel_values``, rows ``structure.channel_names()``)."""
        return self.structure.channel_values(self.q, self.q_t, self._interp - self.structure.start, self.rail)



def wheel_loads(last, position):
    """Total contact force and moment about the body centre of each wheel (global, (W, 3) each)."""
    fast = last._fast
    o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = last._layout
    f, m = np.zeros((fast.n_wheels, 3)), np.zeros((fast.n_wheels, 3))
    wheel_loads_kernel(last._out, o_sc, o_vec, o_st, fast.w_body, np.ascontiguousarray(position, dtype=float), f, m)
    return f, m


@kernel
def wheel_loads_kernel(out, o_sc, o_vec, o_st, w_body, position, f, m):
    """:func:`wheel_loads` from the element's flat output (:func:`vtsim.engine.fast_element.output_layout`) into
    ``f`` and ``m`` (W, 3): the sums over each wheel's contacts of the force and of its moment about the body's
    centre, with the spin moment about the contact normal."""
    nw = w_body.shape[0]
    K = (o_st - o_vec) // (15 * nw)
    vec = out[o_vec:o_st].reshape((5, nw, K, 3))
    sc = out[o_sc:o_vec].reshape((-1, nw, K))
    for w in range(nw):
        b = w_body[w]
        for i in range(3):
            f[w, i] = 0.0
            m[w, i] = 0.0
        for k in range(K):
            fc = vec[V_FORCE_GLOBAL, w, k]
            pc = vec[V_POSITION_GLOBAL, w, k]
            nc = vec[V_NORMAL_GLOBAL, w, k]
            a0 = pc[0] - position[b, 0]
            a1 = pc[1] - position[b, 1]
            a2 = pc[2] - position[b, 2]
            mz = sc[SC_SPIN_MOMENT, w, k]
            f[w, 0] += fc[0]
            f[w, 1] += fc[1]
            f[w, 2] += fc[2]
            m[w, 0] += (a1 * fc[2] - a2 * fc[1]) + mz * nc[0]
            m[w, 1] += (a2 * fc[0] - a0 * fc[2]) + mz * nc[1]
            m[w, 2] += (a0 * fc[1] - a1 * fc[0]) + mz * nc[2]


@kernel
def coupling_jacobian_kernel(out, o_wh, o_rot, o_vec, o_st, w_body, side, nominal_height, head_height, rail_roll,
                             position, rotation, sens_f, sens_m, f_q, f_v, Jwr, Jrw, Jrr):
    """The blocks of :meth:`TrackCoupling.jacobian_blocks` into ``Jwr`` (W, 6, 3), ``Jrw`` (W, 3, 6), ``Jrr``
    (W, 3, 3), per wheel:

    * the offsets ``r`` the wheel's track coordinates ``X = (v, w, phi)`` move: ``r = B X``, the head's lateral
      offset with the roll's arm to the wheel (``-(head height + nominal height) phi``), and the material
      velocities ``u = Bv X_t`` (the head's, ``-head height phi_t``), as in
      :func:`vtsim.track.rail_kernels.condensed_rail_kernel`;
    * the wheel body's generalised loads (global force, body-frame moment ``R^T m``) take ``-(f_q S_r B + f_v S_u
      Bv)``;
    * a wheel body's motion moves the offsets the other way, through the track's lateral, vertical and roll axes
      at its taping-line centre (``C``, the rotation columns those of the body-frame increment of the wheel
      body's Lie-group node)
      and the material velocities at its loaded contact (``D``, body-frame angular velocity);
    * the loads on the rail, ``(Fy, Fz, Mx) = H^T`` (y, z of minus the wheel's force) with the normal-force-weighted
      arms ``(ay, az)`` of the contacts about the rail's beam axis (their change left out).
    """
    nw = w_body.shape[0]
    K = (o_st - o_vec) // (15 * nw)
    T = out[o_rot:o_rot + 9 * nw].reshape((nw, 3, 3))   # track axes (columns) per wheel
    wh = out[o_wh:o_rot].reshape((7, nw))
    vec = out[o_vec:o_st].reshape((5, nw, K, 3))
    C = np.empty((3, 6))
    D = np.empty((2, 6))
    B = np.zeros((3, 3))
    Bv = np.zeros((2, 3))
    H = np.zeros((2, 3))
    HT = np.empty((3, 3))
    S_gen = np.empty((6, 5))
    SC = np.empty((3, 6))
    SD = np.empty((3, 6))
    a_w = np.empty(3)
    a_c = np.empty(3)
    cr = np.empty(3)
    for w in range(nw):
        b = w_body[w]
        R = rotation[b]
        Tw = T[w]
        # force-weighted arms of the contacts about the rail's beam axis (the wheel's dy is relative to the rolled
        # rail and holds the roll's arm; the contact positions are in pair coordinates, mirrored for a right wheel)
        base_y = wh[WH_DY, w] - (nominal_height[w] + head_height) * rail_roll[w]
        base_z = wh[WH_DZ, w] + nominal_height[w] + head_height
        sw = 0.0
        ay = 0.0
        az = 0.0
        sw_c = 0.0
        for i in range(3):
            a_c[i] = 0.0
        for k in range(K):
            fz = abs(vec[V_FORCE_GLOBAL, w, k, 2])
            fn = fz + 1e-9
            sw += fn
            ay += (side[w] * vec[V_CP_POSITION, w, k, 1] + base_y) * fn
            az += (vec[V_CP_POSITION, w, k, 2] + base_z) * fn
            wc = fz + 1e-12
            sw_c += wc
            for i in range(3):
                a_c[i] += vec[V_POSITION_GLOBAL, w, k, i] * wc
        ay /= sw
        az /= sw
        # loaded contact and taping-line centre relative to the body's centre
        cp0 = vec[V_CP_POSITION, w, 0, 0]
        cp1 = side[w] * vec[V_CP_POSITION, w, 0, 1]
        cp2 = vec[V_CP_POSITION, w, 0, 2]
        for i in range(3):
            a_c[i] = a_c[i] / sw_c - position[b, i]
            a_w[i] = (vec[V_POSITION_GLOBAL, w, 0, i] - (Tw[i, 0] * cp0 + Tw[i, 1] * cp1 + Tw[i, 2] * cp2)
                      - position[b, i])
        # generalised loads of the wheel body: global force, body-frame moment
        for c in range(5):
            for i in range(3):
                S_gen[i, c] = sens_f[w, i, c]
                S_gen[3 + i, c] = R[0, i] * sens_m[w, 0, c] + R[1, i] * sens_m[w, 1, c] + R[2, i] * sens_m[w, 2, c]
        # the wheel body's rotation columns are its body-frame increment (the Newton increment of its Lie-group
        # node, fast_element.increment_map), turned into global axes by R
        # wheel coordinates -> the rail's offsets seen by the wheel (C) and the velocities at the contact (D)
        for row in range(2):
            ax = row + 1
            t0, t1, t2 = Tw[0, ax], Tw[1, ax], Tw[2, ax]
            C[row, 0], C[row, 1], C[row, 2] = t0, t1, t2
            D[row, 0], D[row, 1], D[row, 2] = t0, t1, t2
            cr[0] = a_w[1] * t2 - a_w[2] * t1
            cr[1] = a_w[2] * t0 - a_w[0] * t2
            cr[2] = a_w[0] * t1 - a_w[1] * t0
            for k in range(3):
                C[row, 3 + k] = cr[0] * R[0, k] + cr[1] * R[1, k] + cr[2] * R[2, k]
            cr[0] = a_c[1] * t2 - a_c[2] * t1
            cr[1] = a_c[2] * t0 - a_c[0] * t2
            cr[2] = a_c[0] * t1 - a_c[1] * t0
            for k in range(3):
                D[row, 3 + k] = cr[0] * R[0, k] + cr[1] * R[1, k] + cr[2] * R[2, k]
        for k in range(3):
            C[2, k] = 0.0
            C[2, 3 + k] = Tw[0, 0] * R[0, k] + Tw[1, 0] * R[1, k] + Tw[2, 0] * R[2, k]
        for g in range(3):
            for k in range(6):
                SC[g, k] = sens_f[w, g, 0] * C[0, k] + sens_f[w, g, 1] * C[1, k] + sens_f[w, g, 2] * C[2, k]
                SD[g, k] = sens_f[w, g, 3] * D[0, k] + sens_f[w, g, 4] * D[1, k]
        B[0, 0] = 1.0
        B[0, 2] = -(head_height + nominal_height[w])
        B[1, 1] = 1.0
        B[2, 2] = 1.0
        Bv[0, 0] = 1.0
        Bv[0, 2] = -head_height
        Bv[1, 1] = 1.0
        H[0, 0] = 1.0
        H[0, 2] = -az
        H[1, 1] = 1.0
        H[1, 2] = ay
        for c in range(6):
            for j in range(3):
                Jwr[w, c, j] = -(f_q * (S_gen[c, 0] * B[0, j] + S_gen[c, 1] * B[1, j] + S_gen[c, 2] * B[2, j])
                                 + f_v * (S_gen[c, 3] * Bv[0, j] + S_gen[c, 4] * Bv[1, j]))
        for i in range(3):
            for g in range(3):
                HT[i, g] = H[0, i] * Tw[g, 1] + H[1, i] * Tw[g, 2]
        for i in range(3):
            for j in range(3):
                dq = 0.0
                dqt = 0.0
                for g in range(3):
                    sb = sens_f[w, g, 0] * B[0, j] + sens_f[w, g, 1] * B[1, j] + sens_f[w, g, 2] * B[2, j]
                    sbv = sens_f[w, g, 3] * Bv[0, j] + sens_f[w, g, 4] * Bv[1, j]
                    dq -= HT[i, g] * sb
                    dqt -= HT[i, g] * sbv
                Jrr[w, i, j] = -(f_q * dq + f_v * dqt)
            for k in range(6):
                Jrw[w, i, k] = -(f_q * (HT[i, 0] * SC[0, k] + HT[i, 1] * SC[1, k] + HT[i, 2] * SC[2, k])
                                 + f_v * (HT[i, 0] * SD[0, k] + HT[i, 1] * SD[1, k] + HT[i, 2] * SD[2, k]))


@kernel
def _rail_loads_kernel(out, o_wh, o_rot, o_vec, o_st, side, nominal_height, head_height, rail_roll, g):
    """The loads of the wheels on the rails, per wheel (Fy, Fz, Mx about the rail's beam axis; N, N m), into ``g``
    (3 W,).

    From the element's flat output (:func:`vtsim.engine.fast_element.output_layout`): per wheel the force of the
    wheel on its rail in track axes (minus the contact forces, turned by the wheel's track axes), its lateral and
    vertical sums and its moment about the rail's beam axis, with each contact's arms (lateral: the contact's
    track-axis y, mirrored for a right wheel, plus the wheel's lateral offset from the rail's beam axis, which is the
    element's offset relative to the rolled rail less the roll's arm ``(nominal height + head height) rail_roll``;
    vertical: the contact's height above the beam axis). Their consistent nodal loads are ``N^T g``.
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
        g[3 * w] = fy_sum
        g[3 * w + 1] = fz_sum
        g[3 * w + 2] = mx


@kernel
def vehicle_forces_on_track_kernel(q, q_t, reference_positions, rot_kind, s_guess, w_body, w_f, trk, trk_p, cf, ci,
                                   work, bits_tmp, k_tmp, ws_buf, drive_bodies, drive_gain_mass, speed_s, speed_v,
                                   has_nl, conn_i, conn_f, part_i, part_f, tab_x, tab_y, rot0, kin, bearing_pair,
                                   bearing_kd, start, length, rail, le, n_nodes, head_height, nominal_height, X, q0c,
                                   v0c, S_inv, dS, c, local, rows, dofs, N, dN, x0, g, side, g_elem, gf):
    """The whole force function of a vehicle on a flexible track window in one compiled call: the body states, the
    wheels' track positions, the rail's motion at the wheels within the step
    (:func:`vtsim.track.rail_kernels.condensed_rail_kernel`, into the element's rail offsets), the element, the
    suspension's compiled parts, the speed-holding drive, the generalised forces (``gf[:6 B]``) and the track
    coordinates' equations ``g_elem - g`` (``gf[6 B:]``, :meth:`TrackCoupling.rail_loads`).

    The kernels and their order are those of the Python path (:meth:`VehicleModel.generalized_forces` with
    :meth:`TrackCoupling.add_offsets` and :meth:`TrackCoupling.rail_loads`). ``start``, ``length`` (m): the window;
    ``rail`` ... ``g`` as for :func:`vtsim.track.rail_kernels.condensed_rail_kernel` with the step's inputs
    ``q0c`` ... ``c`` (:meth:`TrackCoupling._prepare_step`); the drive's and the suspension's arguments (``has_nl``
    ... ``bearing_kd``) as for :func:`vtsim.engine.force_function.vehicle_forces_kernel`. Returns the element's
    flat output, or ``[-1, w]`` when wheel ``w`` is outside the window or its coupled part (nothing written to
    ``gf``).
    """
    nb = reference_positions.shape[0]
    nv = 6 * nb
    position, rotation, velocity, omega = state_kernel(q[:nv], q_t[:nv], reference_positions, rot_kind)
    _, s, _, _ = project_kernel(position, rotation, s_guess, w_body, w_f, trk, trk_p)
    nw = s.shape[0]
    x = np.empty(nw)
    for w in range(nw):
        x[w] = s[w] - start
        if x[w] < 0.0 or x[w] > length:
            return np.array([-1.0, float(w)])
    irr = np.zeros((N_IRR, nw))
    bad = condensed_rail_kernel(x, rail, le, n_nodes, head_height, nominal_height, X, q0c, v0c, S_inv, dS, c, local,
                                rows, irr, dofs, N, dN, x0, g)
    if bad >= 0:
        return np.array([-1.0, float(bad)])
    out = element_kernel(position, rotation, velocity, omega, s_guess, irr, True, cf, ci, work, bits_tmp, k_tmp,
                         ws_buf)
    if out[0] != OK:
        return out
    o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = output_layout(nb, nw, 0)   # the offsets before ``end``
    fm = out[o_fm:o_wh].reshape((2, nb, 3))
    add_suspension_loads(position, rotation, velocity, omega, has_nl, conn_i, conn_f, part_i, part_f, tab_x, tab_y,
                         rot0, kin, bearing_pair, bearing_kd, fm)
    drive_and_generalized_forces(out, o_wh, o_rot, nw, fm, velocity, rotation, q[:nv], rot_kind, drive_bodies,
                                 drive_gain_mass, speed_s, speed_v, gf[:nv])
    _rail_loads_kernel(out, o_wh, o_rot, o_vec, o_st, side, nominal_height, head_height, X[2::3], g_elem)
    for i in range(3 * nw):
        gf[nv + i] = g_elem[i] - g[i]
    return out


@kernel
def _inverse(S):
    """The inverse of the compliance matrix (small, symmetric positive definite), by its Cholesky factor
    ``S = L L^T``: ``S^-1 = L^-T L^-1``."""
    n = S.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        d = S[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if d <= 0.0:
            return np.linalg.inv(S)          # not positive definite to round-off: the general inverse
        L[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            e = S[i, j]
            for k in range(j):
                e -= L[i, k] * L[j, k]
            L[i, j] = e / L[j, j]
    Li = np.zeros((n, n))                    # L^-1, lower triangular
    for j in range(n):
        Li[j, j] = 1.0 / L[j, j]
        for i in range(j + 1, n):
            e = 0.0
            for k in range(j, i):
                e -= L[i, k] * Li[k, j]
            Li[i, j] = e / L[i, i]
    out = np.empty((n, n))
    for i in range(n):
        for j in range(i + 1):
            e = 0.0
            for k in range(i, n):
                e += Li[k, i] * Li[k, j]
            out[i, j] = e
            out[j, i] = e
    return out
