"""Recording of output channels during a run, and the failure watch (divergence, derailment, lost contact).

A sample is one call of a compiled kernel (:func:`record_kernel`) that reads the flat output of the element
evaluation (:class:`vtsim.engine.fast_element.FastLast`) and the body coordinates, projects the bodies on the track,
writes every channel into preallocated arrays, and a second one (:func:`check_kernel`) evaluates the failure limits;
Python only formats a message when a limit is exceeded. No objects are built per sample: a sample of the metro car
costs 30-80 microseconds, a tenth to a fifth of one of its force evaluations (``benchmarks/bench_recorder.py``). :meth:`Recorder.channels` returns the arrays cut to the samples actually taken, so a run that
stops early keeps everything computed until then, and to the contact slots that were in contact at least once.

Patch distributions are stored only where asked (:class:`PatchOutput`): on every ``every``-th sample, within a
window of distance, for some wheels. On those samples the contact inputs of the loaded slots of those wheels are
kept, and their patches are solved again by :meth:`vtsim.contact.ContactModel.solve` with their distributions (the
element's own physics, to round-off), a batch of patches in one call (:attr:`Recorder.PATCH_BATCH`) and the rest
when the channels are read: the Python work of a solve, about 1.5 ms, is then shared by many samples.

A failure is named for what it is. A sample whose state or forces are not finite, or whose motion no vehicle can
have (see :class:`PlausibleLimits`), is a *numerical divergence* (a time step too large for the stiffest mode, or a
solver failure); only with a finite, plausible state is a lifted wheel or a sustained high Y/Q a *derailment*, and
a wheel without contact a *lost contact*.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vtsim._jit import kernel
from vtsim.engine.fast_element import (SC_CONTACT_ANGLE, SC_CP_ACTIVE, SC_CREEPAGE_X, SC_CREEPAGE_Y, SC_FORCE_X,
                                       SC_FORCE_Y, SC_GAP, SC_NORMAL_FORCE, SC_P_FRICTION_MEAN, SC_P_PEAK_PRESSURE,
                                       SC_P_SEMI_AXIS_A, SC_P_SEMI_AXIS_B, SC_ROLLING_RADIUS, SC_SPIN,
                                       SC_SPIN_MOMENT, SC_Y_RAIL, SC_Y_WHEEL, SC_Z_RAIL, V_FORCE_GLOBAL, WH_DY,
                                       WH_DZ, WH_S, WH_SPEED, project_kernel, state_kernel)
from vtsim.engine.wheel_rail import KIND_NAMES

CONTACT_UNITS = {
    "normal_force": "N", "force_x": "N", "force_y": "N", "spin_moment": "N m", "Y": "N", "Q": "N",
    "creepage_x": "1", "creepage_y": "1", "spin": "1/m", "y_wheel": "m", "y_rail": "m", "z_rail": "m",
    "contact_angle": "rad", "rolling_radius": "m", "semi_axis_a": "m", "semi_axis_b": "m", "peak_pressure": "Pa",
    "friction": "1", "speed": "m/s", "active": "1", "kind": "1",
}
WHEEL_UNITS = {"Y": "N", "Q": "N", "Y_over_Q": "1", "unloading": "1", "lift": "m", "lateral_displacement": "m"}
BODY_UNITS = {"s": "m", "y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}

# Rows of the sample buffers (the order of the unit tables above).
(C_NORMAL_FORCE, C_FORCE_X, C_FORCE_Y, C_SPIN_MOMENT, C_Y, C_Q, C_CREEPAGE_X, C_CREEPAGE_Y, C_SPIN, C_Y_WHEEL,
 C_Y_RAIL, C_Z_RAIL, C_CONTACT_ANGLE, C_ROLLING_RADIUS, C_SEMI_AXIS_A, C_SEMI_AXIS_B, C_PEAK_PRESSURE, C_FRICTION,
 C_SPEED, C_ACTIVE, C_KIND) = range(len(CONTACT_UNITS))
W_Y, W_Q, W_Y_OVER_Q, W_UNLOADING, W_LIFT, W_LATERAL = range(len(WHEEL_UNITS))
B_S, B_Y, B_Z, B_ROLL, B_PITCH, B_YAW = range(len(BODY_UNITS))

# Failure codes of check_kernel and the layout of its result (code, index, then values).
OK = 0
DIV_WHEEL_NOT_FINITE, DIV_BODY_NOT_FINITE, DIV_LOAD, DIV_DISPLACEMENT, DIV_ROTATION, DIV_LIFT_RATE, \
    DIV_ACCELERATION = range(1, 8)
DERAIL_LIFT, DERAIL_Y_OVER_Q, LOST_CONTACT = 10, 11, 12
_WHEEL_WHAT = ("wheel load", "wheel lift", "track position")
_BODY_WHAT = ("s", "y", "z", "roll", "yaw")
_BODY_ROWS = (B_S, B_Y, B_Z, B_ROLL, B_YAW)
# check state: [have_last_s, last_s, have_last_lift, last_lift_t, n_history, t0, t1, t2, s_cm0, s_cm1, s_cm2]
_N_STATE = 11


@dataclass(frozen=True)
class Failure:
    """Why a run stopped: ``kind`` is ``"diverged"``, ``"derailed"`` or ``"lost_contact"``; ``message`` says when
    (t, s), where (which wheel or body) and why."""

    kind: str
    message: str


@dataclass(frozen=True)
class PlausibleLimits:
    """Bounds beyond which a sampled motion is numerical divergence, not vehicle dynamics.

    Attributes
    ----------
    acceleration : float, m/s^2
        Longitudinal acceleration of the vehicle's centre of mass. The creep forces cannot exceed mu times the
        weight, so adhesion limits it to mu g (about 3-4 m/s^2, Iwnicki (ed.), Handbook of Railway Vehicle
        Dynamics, 2006); 5 g leaves a wide margin for the speed-holding drive.
    load_factor : float
        Wheel load over its static value. Impact loads at dipped joints and wheel flats reach 2-4 times the static
        load (Iwnicki (ed.) 2006); ten times is not a vehicle running on rails.
    displacement : float, m
        Lateral or vertical offset of a body from the track centre line: the flangeway clearance is about 10 mm and
        a wheel drops off the rail at about 70 mm; half a metre is no longer on the track.
    rotation : float, rad
        Roll or yaw of a body relative to the track (a carbody tilting 30 degrees has overturned).
    lift_rate : float, m/s
        Rate of wheel lift between two samples (a wheel jumping a 20 mm dipped joint at 100 km/h rises at about
        0.5 m/s).
    """

    acceleration: float = 50.0
    load_factor: float = 10.0
    displacement: float = 0.5
    rotation: float = 0.5
    lift_rate: float = 5.0


@dataclass(frozen=True)
class PatchOutput:
    """Where the recorder stores patch distributions.

    Attributes
    ----------
    every : int
        Every this many output samples (0: never), counted from the first sample.
    distance : (float, float) or None, m
        Only at samples whose ``distance`` channel (travelled by the vehicle reference point) lies in this range
        (inclusive); None: the whole run.
    wheels : tuple of int or None
        Only for these wheels (indices into the element's wheels); None: all wheels.
    """

    every: int = 0
    distance: tuple | None = None
    wheels: tuple | None = None


# ================================================================================= kernels
@kernel
def all_finite(a, b):
    """True when every value of the 1-d arrays ``a`` and ``b`` is finite (one compiled pass, no temporaries)."""
    acc = 0.0
    for v in a:
        acc += v * 0.0
    for v in b:
        acc += v * 0.0
    return acc == 0.0  # inf * 0 and nan * 0 are nan


@kernel
def record_kernel(i, out, lay, q, q_t0, reference_positions, rot_kind, s_body, first, trk, trk_p, side, q_static,
                  tbuf, cbuf, wbuf, bbuf, ever):
    """Write sample ``i`` of one element evaluation into the buffers.

    Parameters
    ----------
    i : int
        Row of the buffers.
    out : ndarray
        Flat output of :func:`vtsim.engine.fast_element.element_kernel`; ``lay`` its offsets
        ``[o_wh, o_rot, o_sc, o_vec, n_wheels, n_slots]``.
    q : ndarray (6 B,)
        Body coordinates (position offsets from ``reference_positions`` (B, 3), m, and rotation coordinates of
        the kinds ``rot_kind`` (B,), see :func:`vtsim.engine.fast_element.state_kernel`); ``q_t0`` zeros of the
        same size.
    s_body : ndarray (B,), m
        Track position of the bodies at the last sample (updated); ``first``: no last sample yet.
    trk, trk_p : ndarray
        The element's tabulated track frame.
    side : ndarray (W,)
        +1 left wheel, -1 right wheel.
    q_static : ndarray (W,), N
    tbuf, cbuf, wbuf, bbuf : ndarray
        ``(cap, 2)``: mean track position of the wheels (m, written here) and ``distance`` (m, written by the
        caller); ``(cap, 21, W K)`` contact, ``(cap, 6, W)`` wheel and ``(cap, 6, B)`` body channels (rows in the
        order of the unit tables of the module).
    ever : ndarray (W K,) of uint8
        Set where a slot is loaded (kept for the output).
    """
    o_wh, o_rot, o_sc, o_vec, nw, K = lay[0], lay[1], lay[2], lay[3], lay[4], lay[5]
    nc = nw * K
    c = cbuf[i]
    wr = wbuf[i]
    s_mean = 0.0
    for w in range(nw):
        s_mean += out[o_wh + WH_S * nw + w]
        speed = out[o_wh + WH_SPEED * nw + w]
        y_sum = 0.0
        q_sum = 0.0
        for k in range(K):
            j = w * K + k
            base = o_sc + j  # row r of slot j is out[base + r * nc]
            live = out[base + SC_CP_ACTIVE * nc] > 0.5 and out[base + SC_GAP * nc] < 0.0
            fn = out[base + SC_NORMAL_FORCE * nc]
            c[C_NORMAL_FORCE, j] = fn
            c[C_FORCE_X, j] = out[base + SC_FORCE_X * nc]
            c[C_FORCE_Y, j] = out[base + SC_FORCE_Y * nc]
            c[C_SPIN_MOMENT, j] = out[base + SC_SPIN_MOMENT * nc]
            c[C_CREEPAGE_X, j] = out[base + SC_CREEPAGE_X * nc]
            c[C_CREEPAGE_Y, j] = out[base + SC_CREEPAGE_Y * nc]
            c[C_SPIN, j] = out[base + SC_SPIN * nc]
            c[C_Y_WHEEL, j] = out[base + SC_Y_WHEEL * nc]
            c[C_Y_RAIL, j] = out[base + SC_Y_RAIL * nc]
            c[C_Z_RAIL, j] = out[base + SC_Z_RAIL * nc]
            c[C_CONTACT_ANGLE, j] = out[base + SC_CONTACT_ANGLE * nc]
            c[C_ROLLING_RADIUS, j] = out[base + SC_ROLLING_RADIUS * nc]
            if live:
                c[C_SEMI_AXIS_A, j] = out[base + SC_P_SEMI_AXIS_A * nc]
                c[C_SEMI_AXIS_B, j] = out[base + SC_P_SEMI_AXIS_B * nc]
                c[C_PEAK_PRESSURE, j] = out[base + SC_P_PEAK_PRESSURE * nc]
                c[C_FRICTION, j] = out[base + SC_P_FRICTION_MEAN * nc]
                ever[j] = 1
            else:
                c[C_SEMI_AXIS_A, j] = 0.0
                c[C_SEMI_AXIS_B, j] = 0.0
                c[C_PEAK_PRESSURE, j] = 0.0
                c[C_FRICTION, j] = 0.0
            c[C_SPEED, j] = speed
            c[C_ACTIVE, j] = 1.0 if (live and fn > 0.0) else 0.0
            c[C_KIND, j] = k
            # Y and Q: the contact force on the wheel in the track axes of the wheel (frame_rotation^T f)
            fg = o_vec + (V_FORCE_GLOBAL * nc + j) * 3
            fr = o_rot + 9 * w
            f1 = out[fr + 1] * out[fg] + out[fr + 4] * out[fg + 1] + out[fr + 7] * out[fg + 2]
            f2 = out[fr + 2] * out[fg] + out[fr + 5] * out[fg + 1] + out[fr + 8] * out[fg + 2]
            y = -side[w] * f1
            c[C_Y, j] = y
            c[C_Q, j] = f2
            y_sum += y
            q_sum += f2
        wr[W_Y, w] = y_sum
        wr[W_Q, w] = q_sum
        wr[W_Y_OVER_Q, w] = y_sum / q_sum if q_sum > 1.0 else 0.0
        wr[W_UNLOADING, w] = 1.0 - q_sum / q_static[w]
        wr[W_LIFT, w] = out[o_wh + WH_DZ * nw + w]
        wr[W_LATERAL, w] = out[o_wh + WH_DY * nw + w]
    tbuf[i, 0] = s_mean / nw

    # bodies: the track frame at their projection on the tabulated centre line (two Newton steps from the last
    # sample's s: the bodies move a few centimetres between samples, so the second step is exact to round-off)
    position, rotation, _, _ = state_kernel(q, q_t0, reference_positions, rot_kind)
    nb = position.shape[0]
    if first:
        for b in range(nb):
            s_body[b] = position[b, 0]
    index = np.arange(nb)
    offset = np.zeros((nb, 3))
    _, s, origin, rot = project_kernel(position, rotation, s_body, index, offset, trk, trk_p)
    br = bbuf[i]
    for b in range(nb):
        s_body[b] = s[b]
        d0 = position[b, 0] - origin[b, 0]
        d1 = position[b, 1] - origin[b, 1]
        d2 = position[b, 2] - origin[b, 2]
        br[B_S, b] = s[b]
        br[B_Y, b] = rot[b, 0, 1] * d0 + rot[b, 1, 1] * d1 + rot[b, 2, 1] * d2
        br[B_Z, b] = rot[b, 0, 2] * d0 + rot[b, 1, 2] * d1 + rot[b, 2, 2] * d2
        # body axes in the track frame (rot^T R): yaw and roll from the lateral axis (for a wheelset its axle,
        # unaffected by the spin angle), pitch from the longitudinal axis (for a wheelset the spin angle, wrapped)
        ey0 = rot[b, 0, 0] * rotation[b, 0, 1] + rot[b, 1, 0] * rotation[b, 1, 1] + rot[b, 2, 0] * rotation[b, 2, 1]
        ey1 = rot[b, 0, 1] * rotation[b, 0, 1] + rot[b, 1, 1] * rotation[b, 1, 1] + rot[b, 2, 1] * rotation[b, 2, 1]
        ey2 = rot[b, 0, 2] * rotation[b, 0, 1] + rot[b, 1, 2] * rotation[b, 1, 1] + rot[b, 2, 2] * rotation[b, 2, 1]
        ex0 = rot[b, 0, 0] * rotation[b, 0, 0] + rot[b, 1, 0] * rotation[b, 1, 0] + rot[b, 2, 0] * rotation[b, 2, 0]
        ex2 = rot[b, 0, 2] * rotation[b, 0, 0] + rot[b, 1, 2] * rotation[b, 1, 0] + rot[b, 2, 2] * rotation[b, 2, 0]
        br[B_YAW, b] = math.atan2(-ey0, ey1)
        br[B_ROLL, b] = math.asin(min(1.0, max(-1.0, ey2)))
        br[B_PITCH, b] = math.atan2(-ex2, ex0)


@kernel
def check_kernel(i, t, out, lay, wbuf, bbuf, q_static, masses, limits, state, above_yq, no_contact, last_lift,
                 history, cbuf, res):
    """The failure watch of sample ``i`` (after :func:`record_kernel` wrote it); returns the failure code.

    ``limits``: wheel lift (m), Y/Q, Y/Q distance (m), lost-contact distance (m), then the
    :class:`PlausibleLimits` acceleration (m/s^2), load factor, displacement (m), rotation (rad), lift rate (m/s).
    ``state``, ``above_yq``, ``no_contact``, ``last_lift`` (W) and ``history`` (3, B) carry the watch from sample
    to sample. ``res`` receives ``[code, index, what, value 1, value 2, value 3, mean s]`` for the message.
    """
    o_wh, nw, K = lay[0], lay[4], lay[5]
    nb = bbuf.shape[2]
    wr = wbuf[i]
    br = bbuf[i]
    s_mean = 0.0
    for w in range(nw):
        s_mean += out[o_wh + WH_S * nw + w]
    s_mean /= nw
    res[:] = 0.0
    res[6] = s_mean
    ds = 0.0
    if state[0] > 0.0:
        ds = s_mean - state[1]
    state[0] = 1.0
    state[1] = s_mean
    code = _divergence(t, out, o_wh, nw, wr, br, bbuf[0], q_static, masses, limits, state, last_lift, history, res)
    state[2] = 1.0
    state[3] = t
    for w in range(nw):
        last_lift[w] = wr[W_LIFT, w]
    if code != OK:
        res[0] = code
        return code
    # derailment: wheel lift
    j = -1
    for w in range(nw):
        if wr[W_LIFT, w] > limits[0] and (j < 0 or wr[W_LIFT, w] > wr[W_LIFT, j]):
            j = w
    if j >= 0:
        res[0], res[1], res[3], res[4] = DERAIL_LIFT, j, wr[W_LIFT, j], out[o_wh + WH_S * nw + j]
        return DERAIL_LIFT
    # flange climb: Y/Q above its limit over a distance
    j = -1
    for w in range(nw):
        above_yq[w] = above_yq[w] + abs(ds) if wr[W_Y_OVER_Q, w] > limits[1] else 0.0
        if j < 0 and above_yq[w] > limits[2]:
            j = w
    if j >= 0:
        res[0], res[1], res[3], res[4], res[5] = (DERAIL_Y_OVER_Q, j, above_yq[j], wr[W_Y_OVER_Q, j],
                                                  out[o_wh + WH_S * nw + j])
        return DERAIL_Y_OVER_Q
    # a wheel without any contact over a distance
    j = -1
    c = cbuf[i]
    for w in range(nw):
        contact = False
        for k in range(K):
            if c[C_ACTIVE, w * K + k] > 0.5:
                contact = True
        no_contact[w] = 0.0 if contact else no_contact[w] + abs(ds)
        if j < 0 and no_contact[w] > limits[3]:
            j = w
    if j >= 0:
        res[0], res[1], res[3], res[4] = LOST_CONTACT, j, no_contact[j], out[o_wh + WH_S * nw + j]
        return LOST_CONTACT
    return OK


@kernel
def _largest_change(br, b0, row, nb):
    """The body whose row ``row`` of the body channels moved most from its first sample."""
    j = 0
    for b in range(1, nb):
        if abs(br[row, b] - b0[row, b]) > abs(br[row, j] - b0[row, j]):
            j = b
    return j


@kernel
def _divergence(t, out, o_wh, nw, wr, br, b0, q_static, masses, limits, state, last_lift, history, res):
    """Why the sample is numerical divergence (a code of the module, details in ``res``), or OK."""
    nb = br.shape[1]
    for what in range(3):
        for w in range(nw):
            if what == 0:
                v = wr[W_Q, w]
            elif what == 1:
                v = wr[W_LIFT, w]
            else:
                v = out[o_wh + WH_S * nw + w]
            if not math.isfinite(v):
                res[1], res[2] = w, what
                return DIV_WHEEL_NOT_FINITE
    for what in range(5):
        row = (B_S, B_Y, B_Z, B_ROLL, B_YAW)[what]
        for b in range(nb):
            if not math.isfinite(br[row, b]):
                res[1], res[2] = b, what
                return DIV_BODY_NOT_FINITE
    j = 0
    for w in range(1, nw):
        if wr[W_Q, w] / q_static[w] > wr[W_Q, j] / q_static[j]:
            j = w
    if wr[W_Q, j] > limits[5] * q_static[j]:
        res[1], res[3], res[4] = j, wr[W_Q, j], wr[W_Q, j] / q_static[j]
        return DIV_LOAD
    for what in range(2):
        row = B_Y if what == 0 else B_Z
        j = _largest_change(br, b0, row, nb)
        offset = br[row, j] - b0[row, j]
        if abs(offset) > limits[6]:
            res[1], res[2], res[3] = j, what, offset
            return DIV_DISPLACEMENT
    for what in range(2):
        row = B_ROLL if what == 0 else B_YAW
        j = _largest_change(br, b0, row, nb)
        angle = br[row, j] - b0[row, j]
        if abs(angle) > limits[7]:
            res[1], res[2], res[3] = j, what, angle
            return DIV_ROTATION
    if state[2] > 0.0 and t > state[3]:
        dt = t - state[3]
        j = 0
        for w in range(1, nw):
            if abs(wr[W_LIFT, w] - last_lift[w]) > abs(wr[W_LIFT, j] - last_lift[j]):
                j = w
        rate = (wr[W_LIFT, j] - last_lift[j]) / dt
        if abs(rate) > limits[8]:
            res[1], res[3] = j, rate
            return DIV_LIFT_RATE
    m_sum = 0.0
    ms_sum = 0.0
    for b in range(nb):
        m_sum += masses[b]
        ms_sum += masses[b] * br[B_S, b]
    s_cm = ms_sum / m_sum
    # the last three samples (t, centre-of-mass s, body s): a second difference for the acceleration
    n = int(state[4])
    if n == 3:
        for k in range(2):
            state[5 + k] = state[6 + k]
            state[8 + k] = state[9 + k]
            for b in range(nb):
                history[k, b] = history[k + 1, b]
        n = 2
    state[5 + n] = t
    state[8 + n] = s_cm
    for b in range(nb):
        history[n, b] = br[B_S, b]
    n += 1
    state[4] = n
    if n == 3:
        t0, t1, t2 = state[5], state[6], state[7]
        s0, s1, s2 = state[8], state[9], state[10]
        if t1 > t0 and t2 > t1:
            acc = ((s2 - s1) / (t2 - t1) - (s1 - s0) / (t1 - t0)) / (0.5 * (t2 - t0))
            if abs(acc) > limits[4]:
                # the body that accelerated most, to say where the divergence sits
                j = 0
                best = -1.0
                value = 0.0
                for b in range(nb):
                    acc_b = (((history[2, b] - history[1, b]) / (t2 - t1) - (history[1, b] - history[0, b])
                              / (t1 - t0)) / (0.5 * (t2 - t0)))
                    if abs(acc_b) > best:
                        best = abs(acc_b)
                        j = b
                        value = acc_b
                res[1], res[3], res[4] = j, acc, value
                return DIV_ACCELERATION
    return OK


# ================================================================================= recorder
class Recorder:
    """Collects the channels of :mod:`vtsim.results` and watches the failure limits.

    Parameters
    ----------
    element : vtsim.engine.wheel_rail.WheelRailElement
    body_names : list of str
    static_wheel_load : ndarray, N
        ``Q`` of each wheel in static equilibrium (for the unloading ratio).
    n_samples : int
        Capacity (samples beyond it are dropped, which cannot happen with the capacity the simulation sets).
    limits : vtsim.engine.model.FailureLimits
    slots : int
        Contact slots per wheel.
    plausible : PlausibleLimits, optional
    body_masses : array of float, kg, optional
        For the centre-of-mass motion (default: equal masses).
    patches : PatchOutput, optional
        Where to store patch distributions (default: nowhere).
    """

    def __init__(self, element, body_names, static_wheel_load, n_samples, limits, slots, plausible=None,
                 body_masses=None, patches=None):
        self.plausible = plausible or PlausibleLimits()
        self.element = element
        self.body_names = list(body_names)
        self.q_static = np.ascontiguousarray(static_wheel_load, dtype=float)
        self.limits = limits
        self.capacity = int(n_samples)
        w = element.n_wheels
        self.n_contacts = w * slots
        self.slots = slots
        nb = len(self.body_names)
        cap = self.capacity
        self.body_masses = (np.ones(nb) if body_masses is None
                            else np.ascontiguousarray(body_masses, dtype=float))
        self.time = np.zeros(cap)
        self._tbuf = np.zeros((cap, 2))
        self._cbuf = np.zeros((cap, len(CONTACT_UNITS), self.n_contacts))
        self._wbuf = np.zeros((cap, len(WHEEL_UNITS), w))
        self._bbuf = np.zeros((cap, len(BODY_UNITS), nb))
        self._ever = np.zeros(self.n_contacts, dtype=np.uint8)
        self._side = np.ascontiguousarray(element.wheels.side, dtype=float)
        pl = self.plausible
        self._limits = np.array([limits.wheel_lift, limits.y_over_q, limits.y_over_q_distance,
                                 limits.lost_contact_distance, pl.acceleration, pl.load_factor, pl.displacement,
                                 pl.rotation, pl.lift_rate], dtype=float)
        self._state = np.zeros(_N_STATE)
        self._above_yq = np.zeros(w)
        self._no_contact = np.zeros(w)
        self._last_lift = np.zeros(w)
        self._history = np.zeros((3, nb))
        self._res = np.zeros(7)
        self._s_body = np.zeros(nb)
        self._q_t0 = np.zeros(6 * nb)
        self._lay = None
        self.n = 0
        self.last_time = 0.0
        self._s_start = None
        self._last_s = None
        # patch distributions where asked
        self.patch_output = patches or PatchOutput()
        po = self.patch_output
        wheels = range(w) if po.wheels is None else sorted(set(po.wheels))
        self._patch_slots = np.array([wh * slots + k for wh in wheels for k in range(slots)], dtype=int)
        self._patch_mask = np.zeros(self.n_contacts, dtype=bool)
        self._patch_mask[self._patch_slots] = True
        self.patch_arrays: dict = {}
        self.patch_steps: list = []
        self._patch_ever = np.zeros(self._patch_slots.size, dtype=bool)
        #: (sample, rows among the asked slots, ContactInput) of the samples whose distributions are not solved yet
        self._patch_pending: list = []
        self._patch_pending_count = 0

    @property
    def last_s(self) -> float:
        """Mean track position of the wheels at the last sample (m), NaN before the first."""
        return float("nan") if self._last_s is None else self._last_s

    # -------------------------------------------------------------------------------------------------
    def record(self, t, model, q=None) -> Failure | None:
        """Take one sample from the last evaluation of the element; return a `Failure` or None.

        ``q`` are the body coordinates the evaluation used (read from Exudyn again when not given).
        """
        if self.n >= self.capacity:
            return None
        if q is None:
            q, _ = model.current_state()
        last = self.element.last
        out, layout = last.raw
        if self._lay is None:
            o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = layout
            self._lay = np.array([o_wh, o_rot, o_sc, o_vec, self.element.n_wheels, self.slots], dtype=np.int64)
        fast = self.element.fast
        i = self.n
        self.n += 1
        self.last_time = t
        self.time[i] = t
        record_kernel(i, out, self._lay, np.ascontiguousarray(q, dtype=float), self._q_t0,
                      model.reference_positions, model.rotation_kinds, self._s_body, i == 0, fast.trk, fast.trk_p,
                      self._side,
                      self.q_static, self._tbuf, self._cbuf, self._wbuf, self._bbuf, self._ever)
        s_mean = self._tbuf[i, 0]
        if self._s_start is None:
            self._s_start = s_mean
        self._tbuf[i, 1] = s_mean - self._s_start
        po = self.patch_output
        if po.every > 0 and i % po.every == 0:
            d = self._tbuf[i, 1]
            if po.distance is None or po.distance[0] <= d <= po.distance[1]:
                self._store_patches(i, last)
        return self._watch(i, t, out)

    def _watch(self, i, t, out) -> Failure | None:
        """The failure watch of the written sample ``i`` (``out``: the element's flat output, for the wheels'
        track positions)."""
        code = check_kernel(i, t, out, self._lay, self._wbuf, self._bbuf, self.q_static, self.body_masses,
                            self._limits, self._state, self._above_yq, self._no_contact, self._last_lift,
                            self._history, self._cbuf, self._res)
        self._last_s = float(self._state[1])
        return None if code == OK else self._failure(t, int(code))

    #: Patches whose inputs are kept before their distributions are solved in one call of the contact model (the
    #: solve's Python work, about 1.5 ms a call, is then shared by many samples; the number bounds the memory of the
    #: call's cell grids: 128 patches of 50 x 50 cells take about 30 MB)
    PATCH_BATCH = 128

    def _store_patches(self, i, last):
        """Keep the contact inputs of the loaded slots of the asked wheels at sample ``i``; their distributions are
        solved again by the contact model a batch of samples at a time (:meth:`_solve_patches`), with the same
        inputs and so the same patches as the element's."""
        live = np.asarray(last["live"])
        live = live[self._patch_mask[live]]
        if not live.size:
            return
        # rows of the asked slots that are loaded now
        where = np.searchsorted(self._patch_slots, live)
        self._patch_pending.append((i, where, last.contact_input(live)))
        self._patch_pending_count += where.size
        if self._patch_pending_count >= self.PATCH_BATCH:
            self._solve_patches()

    def _solve_patches(self):
        """Solve the kept inputs with their distributions and store them per sample (zeros where a slot is not in
        contact)."""
        pending, self._patch_pending, self._patch_pending_count = self._patch_pending, [], 0
        if not pending:
            return
        from vtsim.contact.inputs import ContactInput

        inp = ContactInput.concatenate([p[2] for p in pending])
        pset = self.element.contact_model.solve(inp, distributions=True)
        if pset is None or not pset.has_distributions:
            return
        arrays = {key: np.asarray(value) for key, value in pset.to_arrays().items()}
        start = 0
        for i, where, _ in pending:
            rows = slice(start, start + where.size)
            start += where.size
            self._patch_ever[where] = True
            for key, value in arrays.items():
                # the distributions in float32, the type of the file (their accuracy is that of the contact grid)
                dtype = np.float32 if (value.ndim > 1 and value.dtype == np.float64) else value.dtype
                full = np.zeros((self._patch_slots.size,) + value.shape[1:], dtype=dtype)
                full[where] = value[rows]
                self.patch_arrays.setdefault(key, []).append(full)
            self.patch_steps.append(i)

    def _failure(self, t, code) -> Failure:
        """The `Failure` of a code of :func:`check_kernel` (details in its result array)."""
        r = self._res
        j, what, v1, v2, v3, s = int(r[1]), int(r[2]), r[3], r[4], r[5], r[6]
        wheels = self.element.wheels.labels
        bodies = self.body_names
        lim, pl = self.limits, self.plausible
        qs = self.q_static
        if code < DERAIL_LIFT:
            if code == DIV_WHEEL_NOT_FINITE:
                why = f"the {_WHEEL_WHAT[what]} of wheel {wheels[j]} is not finite"
            elif code == DIV_BODY_NOT_FINITE:
                why = f"the {_BODY_WHAT[what]} of body {bodies[j]} is not finite"
            elif code == DIV_LOAD:
                why = (f"wheel {wheels[j]} carries {v1 / 1e3:.4g} kN, {v2:.3g} times its static load (plausible up "
                       f"to {pl.load_factor:g} times)")
            elif code == DIV_DISPLACEMENT:
                why = (f"body {bodies[j]} moved {v1:.3g} m {'laterally' if what == 0 else 'vertically'} from its "
                       f"starting place (plausible up to {pl.displacement:g} m)")
            elif code == DIV_ROTATION:
                why = (f"body {bodies[j]} turned {v1:.3g} rad in {('roll', 'yaw')[what]} (plausible up to "
                       f"{pl.rotation:g} rad)")
            elif code == DIV_LIFT_RATE:
                why = (f"wheel {wheels[j]} rose or fell at {v1:.3g} m/s between two samples (plausible up to "
                       f"{pl.lift_rate:g} m/s)")
            else:
                why = (f"the vehicle's centre of mass accelerated at {v1:.3g} m/s^2 along the track, body "
                       f"{bodies[j]} at {v2:.3g} m/s^2 (the adhesion limit is about 4 m/s^2; plausible up to "
                       f"{pl.acceleration:g} m/s^2)")
            return Failure("diverged", f"numerical divergence at t = {t:.4f} s, s = {s:.2f} m: {why} "
                           "(a smaller time step or an implicit solver may run)")
        if code == DERAIL_LIFT:
            return Failure("derailed", f"derailment: wheel {wheels[j]} lifted {v1 * 1e3:.1f} mm (limit "
                           f"{lim.wheel_lift * 1e3:.0f} mm) at t = {t:.3f} s, s = {v2:.2f} m (flange climb or "
                           "wheel lift)")
        if code == DERAIL_Y_OVER_Q:
            return Failure("derailed", f"derailment risk (flange climb): wheel {wheels[j]} had Y/Q > {lim.y_over_q} "
                           f"for {v1:.2f} m (limit {lim.y_over_q_distance} m), Y/Q = {v2:.2f} at "
                           f"t = {t:.3f} s, s = {v3:.2f} m")
        return Failure("lost_contact", f"loss of contact: wheel {wheels[j]} ran {v1:.2f} m without contact (limit "
                       f"{lim.lost_contact_distance} m) until t = {t:.3f} s, s = {v2:.2f} m")

    # -------------------------------------------------------------------------------------------------
    def channels(self, slot_labels):
        """``(time, channels, units, labels, patches)`` cut to the samples taken and to the contact slots that
        were loaded at least once (their labels say which)."""
        n = self.n
        keep = np.flatnonzero(self._ever)
        channels = {"distance": self._tbuf[:n, 1].copy()}
        units = {"time": "s", "distance": "m"}
        for r, name in enumerate(CONTACT_UNITS):
            channels[f"contact.{name}"] = self._cbuf[:n, r][:, keep]
            units[f"contact.{name}"] = CONTACT_UNITS[name]
        for r, name in enumerate(WHEEL_UNITS):
            channels[f"wheel.{name}"] = self._wbuf[:n, r].copy()
            units[f"wheel.{name}"] = WHEEL_UNITS[name]
        for r, name in enumerate(BODY_UNITS):
            channels[f"body.{name}"] = self._bbuf[:n, r].copy()
            units[f"body.{name}"] = BODY_UNITS[name]
        labels = {
            "contact": [slot_labels[j] for j in keep],
            "wheel": list(self.element.wheels.labels),
            "body": list(self.body_names),
            "contact_kind": list(KIND_NAMES),
        }
        try:
            self._solve_patches()
        except Exception as exc:  # the channels of the run are kept whatever befell the last patches
            import warnings

            warnings.warn(f"the patch distributions of the last samples were not stored: {exc}", RuntimeWarning,
                          stacklevel=2)
        patches = {}
        if self.patch_steps:
            used = np.flatnonzero(self._patch_ever)
            patches = {key: np.stack(values)[:, used] for key, values in self.patch_arrays.items()}
            patches["patch.step"] = np.asarray(self.patch_steps)
            # every slot loaded at a patch step was loaded at that sample, so it is among the kept ones
            patches["patch.slot"] = np.searchsorted(keep, self._patch_slots[used])
        return self.time[:n].copy(), channels, units, labels, patches
