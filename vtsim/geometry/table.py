"""Contact tables: trace-line contact points precomputed on a grid, interpolated at run time.

The table holds :class:`~vtsim.geometry.contact_points.ContactPoints` of one wheel–rail pair on a grid of lateral
displacement ``dy`` and yaw (and optionally roll slices) at ``dz = 0`` and no rail roll, as in Beretta et al. 2005
("bi-dimensional geometric tables" over lateral displacement and angle of attack). At run time the fields are
interpolated bilinearly in ``dy`` and yaw, slot by slot, and corrected for the remaining inputs:

* ``dz`` (exact): the trace line and its minima do not depend on a vertical translation, the vertical separation
  grows by ``dz``, so ``gap += dz cos(delta)`` and ``strip_gap += dz cos(delta)`` (Yang et al. 2022, eq. 8) and
  the contact position relative to the wheel drops by ``dz``.
* rail roll (exact, as in :class:`~vtsim.geometry.pair.WheelRailPair`): the wheel pose is taken into the frame of
  the rolled rail (its reference point rotated about the rail origin, roll reduced by the rail roll) and the outputs
  are rotated back.
* roll relative to the rail, ``phi``, to first order from a roll node: a roll about the wheel reference point
  moves the contact region of a slot sideways by ``phi R`` (R its rolling radius; the table is read at
  ``dy + phi r0`` and the rest, ``phi (R - r0)``, changes the separation by ``-tan(delta)`` times it) and lifts the
  wheel surface at lateral distance ``q`` from the reference point by ``phi q``; so
  ``gap += phi (q - (R - r0) tan(delta)) cos(delta)`` and each strip also gets the tilt
  ``phi strip_y cos(delta)^2`` of the separation field, which MKP-YAW resolves. The contact *point* is not moved
  along the profile; the exact point moves by about ``-phi / separation_curvature``, which is large for conformal
  contacts (on the metro car's wheel and rail at 6 mrad: up to 4.5 mm along the wheel and 31 mrad of contact
  angle). So:

  - without a roll axis (``n_roll = 1``) ``phi`` is taken from the one node (roll 0): enough for a wheelset on rigid
    rails, whose roll relative to them stays near a milliradian;
  - with a roll axis (``n_roll > 1``, the rolled rails of a flexible track) the table is a stack of roll slices:
    the two slices around ``phi`` are each read at ``dy + (phi - phi_j) r0`` and corrected to first order in
    ``phi - phi_j``, and the two results are combined slot by slot (:func:`_combine_slices`: a slot that only
    one slice holds is taken from it while it is the nearer) with the weight :func:`slice_weight`: the nearer
    slice alone within a quarter of the spacing of its node, a smooth ramp between. So the roll is taken to first
    order over at most ``h / 2`` (the contact's position and angle err like ``c |phi - phi_j|``, the gap like
    ``c' (phi - phi_j)^2``), and near roll 0 the table reads as one without slices (``roll_weight="linear"``
    blends linearly instead, exact for fields linear in roll). Beyond the axis: its end slice alone. On S1002 /
    60E1 at 3-10 mrad and 5 mrad slices (``benchmarks/bench_geometry.py``, figures in docs/geometry.md) the
    median errors of contact angle and gap fall several times against first order from roll
    0 (``tests/test_geometry_table.py``). Plain multilinear interpolation along roll would lose a slot wherever it
    appears between two roll nodes: at the flange, the roll's lateral shift ``phi r0`` is 2.3 mm per 5 mrad.

A slot is active only where it is active at every corner of its (dy, yaw) cell. Everything is vectorised over
wheels: one gather per cell corner, no Python loop over wheels.
"""
from __future__ import annotations

import itertools
import json

import numpy as np

from vtsim._jit import kernel
from vtsim.geometry.contact_points import INACTIVE_FILL, N_SLOTS, SCALAR_FIELDS, ContactPoints
from vtsim.geometry.pair import _rot_x

_SCALARS = list(SCALAR_FIELDS)
_PACK = _SCALARS + ["position_x", "position_y", "position_z", "normal_x", "normal_y", "normal_z", "dr_tan",
                    "active"]
# ContactPoints is built from fixed column positions in the hot path; keep them in sync with SCALAR_FIELDS.
assert _SCALARS[:11] == ["gap", "y_wheel", "y_rail", "z_rail", "rolling_radius", "contact_angle", "x_shift",
                         "curvature_x", "curvature_y", "separation_curvature", "rail_curvature"]
_IDX = {name: i for i, name in enumerate(_PACK)}
_STRIPS = ["strip_y", "strip_gap", "strip_x0", "strip_radius"]
_FORMAT = "vtsim.contact_table.v2"


def _grid(name, rng, n):
    lo, hi = (float(v) for v in rng)
    if int(n) != n or n < 1:
        raise ValueError(f"build_table: n_{name}={n!r}, expected a positive integer")
    if n == 1:
        if lo != hi:
            raise ValueError(f"build_table: n_{name}=1 needs a {name}_range with equal ends, got {rng!r}")
        return np.array([lo])
    if not hi > lo:
        raise ValueError(f"build_table: {name}_range={rng!r}, expected (low, high) with high > low")
    return np.linspace(lo, hi, int(n))


def _arg(v, n, name):
    """A per-wheel input: a Python float for scalars (the cheap path), else a float array of shape (n,)."""
    if isinstance(v, float):
        return v
    if np.ndim(v) == 0:
        return float(v)
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape[0] != n:
        raise ValueError(f"ContactTable.contact_points: {name} has {a.shape[0]} values, dy has {n}")
    return a


def _carry_slot_switches(packed, strips, shape):
    """Keep a contact that moves from the tread slot to the flange slot between table nodes continuous.

    When the contact point slides from the flange root (tread slot) up the flange (flange slot) between two
    neighbouring nodes, each slot is active at some corners of the cell only, and a slot active at only some corners
    is inactive in the whole cell: the wheel would lose contact there and hit the flange one node later. So, at
    every node where the tread slot is idle but the flange slot holds a contact, and some node of the surrounding
    3 x 3 block (dy, yaw) of its roll slice has a real tread contact, the tread slot receives the flange slot's
    values: in every cell that the jump crosses the tread slot then interpolates the one moving contact from tread
    to flange, while the flange slot, idle at the tread-only corners, stays out of that cell (the contact is not
    counted twice).

    Parameters
    ----------
    packed : ndarray, (n_nodes, K * F), C-contiguous
        Modified in place.
    strips : ndarray, (n_nodes, K * 4 * ny), C-contiguous
        Modified in place.
    shape : tuple of int
        Grid shape (n_dy, n_yaw, n_roll) of the nodes (C order).
    """
    from scipy.ndimage import maximum_filter

    f = packed.shape[1] // N_SLOTS
    p = packed.reshape(shape + (N_SLOTS, f))  # views: the node order is C order, as built
    st = strips.reshape(shape + (N_SLOTS, strips.shape[1] // N_SLOTS))
    # a table without strip fields (point-contact geometry only) has nothing to share
    if not (np.shares_memory(p, packed) and (strips.size == 0 or np.shares_memory(st, strips))):
        raise ValueError("_carry_slot_switches: packed and strips must be C-contiguous arrays")
    act = p[..., _IDX["active"]] > 0.5
    tread, flange = act[..., 0], act[..., 1]
    near_tread = maximum_filter(tread.astype(np.uint8), size=(3, 3, 1), mode="nearest").astype(bool)
    ghost = ~tread & flange & near_tread
    p[ghost, 0] = p[ghost, 1]
    st[ghost, 0] = st[ghost, 1]
    _extend_flange_onset(p, st, act, ghost)


def _extend_flange_onset(p, st, act, ghost, depth: int = 2):
    """Let the flange slot fade in over the cells before it appears, instead of switching on with a step.

    The flange contact appears (a new local minimum of the separation) between two nodes; its slot is active only
    from the next node on, where its gap at the running height may already be negative: the flange force would jump
    from zero to that penetration and kick the wheelset off the flange again (chatter). Up to ``depth`` nodes
    towards smaller ``dy``, the flange slot gets its gap extrapolated linearly along ``dy`` (it grows by about
    ``sin(delta)`` per metre of lateral motion, so it is well clear of the rail there) and the other fields of its
    first node: the contact then enters the interpolation cell with a gap that passes through zero continuously.
    Nodes next to a carried switch (``ghost``, where the tread slot already holds this contact) are left alone, so
    that a contact is never counted twice.
    """
    n_dy = p.shape[0]
    if n_dy < 3:
        return
    gap = _IDX["gap"]
    fl = act[..., 1].copy()
    for _ in range(depth):
        # node i idle, nodes i+1 and i+2 with a real flange contact, i+1 not a carried switch
        cand = ~fl[:-2] & fl[1:-1] & fl[2:] & ~ghost[1:-1]
        if not cand.any():
            break
        idx = np.nonzero(cand)
        i = idx[0]
        rest = idx[1:]
        src = (i + 1,) + rest
        src2 = (i + 2,) + rest
        dst = (i,) + rest
        g1 = p[src + (1, gap)]
        g2 = p[src2 + (1, gap)]
        p[dst + (1,)] = p[src + (1,)]
        p[dst + (1, gap)] = g1 + (g1 - g2)
        st[dst + (1,)] = st[src + (1,)]
        ns = st.shape[-1] // 4
        # strip gaps (block 1 of the four strip fields) shift with the contact gap
        st[dst + (1, slice(ns, 2 * ns))] += (g1 - g2)[:, None]
        fl[dst] = True


@kernel
def slice_weight(t):
    """Weight of the second of two roll slices at the cell coordinate ``t`` in [0, 1]: 0 up to 0.25, 1 from 0.75,
    a cubic smoothstep between (continuous with its slope). Within a quarter of the spacing of a node its slice
    alone is read, as a table without a roll axis reads its one node: there the first-order correction errs little,
    and a share of a slice 5 mrad away would bring in the curvatures and radii of other points of the profile (on
    the half car's wheel at rolls under 1 mrad, 95 % errors of curvature six times those of the node alone). The
    compiled element calls it per wheel, :meth:`ContactTable.contact_points` through :func:`_slice_weights`."""
    x = (t - 0.25) * 2.0
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


@kernel
def _slice_weights(t):
    """:func:`slice_weight` of each entry of the array ``t``."""
    out = np.empty(t.shape[0])
    for i in range(t.shape[0]):
        out[i] = slice_weight(t[i])
    return out


def _combine_slices(ra, sa, rb, sb, t):
    """Two roll slices' fields ``ra``, ``rb`` (N, K, F) and strips ``sa``, ``sb`` (N, K, 4, ny, or None) combined
    at the weight ``t`` (N,) of the second, slot by slot: a slot both hold is blended; a contact that the first
    alone holds in slot ``i`` and the second alone in slot ``j`` (the tread-to-flange switch, carried at other
    nodes in the two slices) is blended into slot ``i`` if ``t < 0.5`` else ``j``; a slot that one slice alone holds
    comes from it while it is the nearer slice, else it is inactive (on a node the result is the node's own). So a
    contact is never counted twice between the slices, and a blend of two contacts in different places is never
    made."""
    act = _IDX["active"]
    a = ra[..., act] > 1.0 - 1e-9
    b = rb[..., act] > 1.0 - 1e-9
    n, K = a.shape
    rows = np.arange(n)
    src_a = np.where(a, np.arange(K), -1)
    src_b = np.where(b, np.arange(K), -1)
    for i in range(K):
        for j in range(K):
            if i == j:
                continue
            pair = (src_a[:, i] == i) & (src_b[:, i] < 0) & (src_b[:, j] == j) & (src_a[:, j] < 0) & ~a[:, j]
            if pair.any():
                near_a = pair & (t < 0.5)
                near_b = pair & ~(t < 0.5)
                src_b[near_a, i], src_b[near_a, j] = j, -1
                src_a[near_b, j], src_a[near_b, i] = i, -1
    # a contact that one slice alone holds is kept while that slice is the nearer (on a node: the node's own)
    near_first = (t < 0.5)[:, None]
    src_a = np.where((src_a >= 0) & (src_b < 0) & ~near_first, -1, src_a)
    src_b = np.where((src_b >= 0) & (src_a < 0) & near_first, -1, src_b)
    both = (src_a >= 0) & (src_b >= 0)
    src_a = np.where((src_a < 0) & (src_b < 0), np.arange(K), src_a)   # inactive: the first slice's values
    wa = np.where(src_a >= 0, np.where(both, 1.0 - t[:, None], 1.0), 0.0)
    wb = np.where(src_b >= 0, 1.0 - wa, 0.0)
    fa = ra[rows[:, None], np.maximum(src_a, 0)]
    fb = rb[rows[:, None], np.maximum(src_b, 0)]
    res = wa[..., None] * fa + wb[..., None] * fb
    st = None
    if sa is not None:
        st = wa[..., None, None] * sa[rows[:, None], np.maximum(src_a, 0)] + \
            wb[..., None, None] * sb[rows[:, None], np.maximum(src_b, 0)]
    return res, st


class ContactTable:
    """Contact points of a wheel–rail pair tabulated over ``dy`` x yaw (x roll); build with
    :meth:`WheelRailPair.build_table <vtsim.geometry.pair.WheelRailPair.build_table>`.

    Attributes
    ----------
    dy, yaw, roll : ndarray
        Grid axes (m, rad, rad); ``roll`` has one node (0) for a table without a roll axis.
    nominal_radius, wheel_offset, nominal_height, wheel_half_spacing : float, m
        Placement of the pair the table was built from (the reference point ``W`` of the wheel in the pair frame is
        ``(0, wheel_offset + dy, nominal_height + dz)``).
    roll_weight : str
        ``"ramp"`` or ``"linear"``: the weights between roll slices (:meth:`build`).
    """

    def __init__(self, dy, yaw, roll, packed, strips, meta):
        self.dy = np.asarray(dy, dtype=float)
        self.yaw = np.asarray(yaw, dtype=float)
        self.roll = np.asarray(roll, dtype=float)
        self._packed = np.ascontiguousarray(packed)  # (n_nodes, K * F)
        self._strips = np.ascontiguousarray(strips)  # (n_nodes, K * 4 * ny)
        self.meta = dict(meta)
        self.nominal_radius = float(meta["nominal_radius"])
        self.wheel_offset = float(meta["wheel_offset"])
        self.nominal_height = float(meta["nominal_height"])
        self.wheel_half_spacing = float(meta["wheel_half_spacing"])
        self.n_strips = int(meta["n_strips"])
        self.roll_weight = str(meta.get("roll_weight", "ramp"))
        self._strides = np.array([len(self.yaw) * len(self.roll), len(self.roll), 1])
        self._kind = np.broadcast_to(np.arange(N_SLOTS), (64, N_SLOTS))  # read-only view, shared
        self._kind.flags.writeable = False
        self._setup_eval()

    # --- building ------------------------------------------------------------------------------------------
    @classmethod
    def build(cls, pair, dy_range, n_dy, yaw_range, n_yaw, *, roll_range=None, n_roll=1, chunk=2000,
              roll_weight="ramp"):
        """Tabulate ``pair.contact_points`` on the grid (dz = 0, rail roll = 0).

        Parameters
        ----------
        pair : WheelRailPair
        dy_range : (float, float), m
            Lateral displacement range; ``n_dy`` nodes (>= 2).
        yaw_range : (float, float), rad
            Yaw range; ``n_yaw`` nodes (1 with equal ends for a planar table).
        roll_range : (float, float) or None, rad
            Roll range of an optional roll axis with ``n_roll`` nodes; None (default) for no roll axis.
        chunk : int
            Wheels per direct evaluation while building (memory bound).
        roll_weight : {"ramp", "linear"}
            How the two roll slices around a roll are weighted (module docstring): ``"ramp"`` (:func:`slice_weight`,
            for wheel and rail profiles) or ``"linear"``, which reproduces fields linear in roll exactly whatever
            the first-order correction does (for closed-form geometries such as a cone on a knife edge).

        Returns
        -------
        ContactTable
        """
        dy = _grid("dy", dy_range, n_dy)
        if dy.size < 2:
            raise ValueError(f"build_table: n_dy={n_dy!r}, expected >= 2")
        yaw = _grid("yaw", yaw_range, n_yaw)
        roll = np.array([0.0]) if roll_range is None else _grid("roll", roll_range, n_roll)
        if roll_weight not in ("ramp", "linear"):
            raise ValueError(f"build_table: roll_weight={roll_weight!r}, expected 'ramp' or 'linear'")
        if roll_range is None and n_roll != 1:
            raise ValueError(f"build_table: n_roll={n_roll!r} needs a roll_range")
        D, Y, R = np.meshgrid(dy, yaw, roll, indexing="ij")
        D, Y, R = D.ravel(), Y.ravel(), R.ravel()
        packed = strips = None
        for i in range(0, D.size, int(chunk)):
            cp = pair.contact_points(D[i:i + chunk], 0.0, R[i:i + chunk], Y[i:i + chunk], 0.0, strips=True)
            p, s = cls._pack(cp, pair.nominal_radius)
            if packed is None:  # filled in place: a fine table is large (41041 nodes x 41 strips: 180 MB)
                packed = np.empty((D.size, p.shape[1]))
                strips = np.empty((D.size, s.shape[1]))
            packed[i:i + p.shape[0]] = p
            strips[i:i + s.shape[0]] = s
        _carry_slot_switches(packed, strips, (dy.size, yaw.size, roll.size))
        meta = dict(format=_FORMAT, nominal_radius=pair.nominal_radius, wheel_offset=pair.wheel_offset,
                    nominal_height=pair.nominal_height, wheel_half_spacing=pair.wheel_half_spacing,
                    n_strips=pair.n_strips, wheel=pair.wheel.name, rail=pair.rail.name, gauge=pair.gauge,
                    back_to_back=pair.back_to_back, rail_inclination=pair.rail_inclination, roll_weight=roll_weight)
        return cls(dy, yaw, roll, packed, strips, meta)

    @staticmethod
    def _pack(cp: ContactPoints, meta_r0: float):
        n = cp.n_wheels
        cols = [getattr(cp, name) for name in _SCALARS]
        cols += [cp.position[..., i] for i in range(3)] + [cp.normal[..., i] for i in range(3)]
        # (R - r0) tan(delta): the first-order roll correction's lateral remainder (see the module docstring)
        cols += [(cp.rolling_radius - meta_r0) * np.tan(cp.contact_angle), cp.active.astype(float)]
        packed = np.stack(cols, axis=-1).reshape(n, -1)
        strips = np.stack([getattr(cp, name) for name in _STRIPS], axis=2).reshape(n, -1)
        return packed, strips

    # --- evaluation ----------------------------------------------------------------------------------------
    def _setup_eval(self):
        """Precomputed constants of the interpolation within a roll slice (cell corners, strides, fill values)."""
        axes = [self.dy, self.yaw, self.roll]
        self._dims = [d for d in range(2) if axes[d].size > 1]
        D = len(self._dims)
        self._lo = np.array([axes[d][0] for d in self._dims])[:, None]
        self._inv = np.array([(axes[d].size - 1) / (axes[d][-1] - axes[d][0]) for d in self._dims])[:, None]
        self._umax = np.array([axes[d].size - 1 for d in self._dims], dtype=float)[:, None]
        self._imax = np.array([axes[d].size - 2 for d in self._dims], dtype=np.intp)[:, None]
        self._dstride = self._strides[self._dims][:, None]
        bits = np.array(list(itertools.product((0, 1), repeat=D)), dtype=float).reshape(-1, D)  # (C, D)
        self._corner_off = (bits.astype(np.intp) * self._strides[self._dims][None, :]).sum(1)[None, :]
        self._bits_a = (1.0 - bits)[None]  # weight = a + b t per dimension
        self._bits_b = (2.0 * bits - 1.0)[None]
        fill = np.zeros(len(_PACK))
        fill[_IDX["gap"]] = INACTIVE_FILL["gap"]
        fill[_IDX["rolling_radius"]] = self.nominal_radius
        fill[_IDX["normal_z"]] = 1.0
        self._fill = fill
        self._strip_fill = np.array([0.0, INACTIVE_FILL["strip_gap"], 0.0, self.nominal_radius])[:, None]
        self._names = [self.dy, self.yaw, self.roll]
        self._lo_inv = self._lo * self._inv
        self._umax_list = self._umax[:, 0].tolist()
        self._dstride_row = self._strides[self._dims].astype(np.intp)
        self._dstride_list = self._dstride_row.tolist()
        self._no_strips = np.zeros((64, N_SLOTS, 0))

    def _range_error(self, u):
        if not np.all(np.isfinite(u)):
            raise ValueError("ContactTable.contact_points: inputs must be finite")
        names = ["dy", "yaw", "roll"]
        for k, d in enumerate(self._dims):
            bad = (u[k] < -1e-9) | (u[k] > self._umax[k, 0] + 1e-9)
            if np.any(bad):
                x = u[k][bad][0] / self._inv[k, 0] + self._lo[k, 0]
                ax = self._names[d]
                raise ValueError(f"ContactTable: {names[d]}={x:.6g} outside the table range "
                                 f"[{ax[0]:.6g}, {ax[-1]:.6g}]" + (" (a roll phi is read at dy + (phi - phi_node) r0)"
                                                                   if d == 0 else ""))

    def contact_points(self, dy, dz=0.0, roll=0.0, yaw=0.0, rail_roll=0.0, *, strips: bool = True) -> ContactPoints:
        """Contact points of ``N`` wheels by interpolation; same inputs and output as
        :meth:`WheelRailPair.contact_points <vtsim.geometry.pair.WheelRailPair.contact_points>`.

        Parameters
        ----------
        dy, dz : array_like, (N,), m
        roll, yaw, rail_roll : array_like, (N,), rad
            Scalars apply to every wheel (and skip work: pass ``rail_roll=0.0`` when the rails do not roll).
        strips : bool
            Interpolate the strip fields (else zero-width arrays, the fast path for point-contact models).

        Returns
        -------
        ContactPoints

        Notes
        -----
        This is the run-time hot path: about 30 numpy operations on arrays of N x 4 cell corners, independent of
        the table size; no Python loop over wheels.
        """
        dy = np.asarray(dy, dtype=float).reshape(-1)
        n = dy.shape[0]
        dz = _arg(dz, n, "dz")
        roll = _arg(roll, n, "roll")
        yaw = _arg(yaw, n, "yaw")
        rail_roll = _arg(rail_roll, n, "rail_roll")
        rolled_rail = not (isinstance(rail_roll, float) and rail_roll == 0.0)
        if rolled_rail:
            # Into the rolled rail's frame: the wheel reference point rotated about the rail origin.
            c, s = np.cos(rail_roll), np.sin(rail_roll)
            wy = self.wheel_offset + dy
            wz = self.nominal_height + dz
            dy_r = wy * c + wz * s - self.wheel_offset
            dz_r = -wy * s + wz * c - self.nominal_height
            phi = roll - rail_roll
        else:
            dy_r, dz_r, phi = dy, dz, roll
        if self.roll.size == 1:
            dphi = phi - float(self.roll[0]) if self.roll[0] != 0.0 else phi
            res, st = self._read_slice(dy_r, yaw, 0, dphi if not (isinstance(dphi, float) and dphi == 0.0) else 0.0,
                                       n, strips)
        else:
            # the two roll slices around phi (module docstring), each corrected from its own node, combined slot
            # by slot (_combine_slices)
            u = (np.broadcast_to(phi, (n,)) - self.roll[0]) / (self.roll[1] - self.roll[0])
            j = np.clip(np.floor(u).astype(np.intp), 0, self.roll.size - 2)
            t = np.clip(u - j, 0.0, 1.0)
            if self.roll_weight != "linear":
                t = _slice_weights(np.ascontiguousarray(t, dtype=float))
            ra, sa = self._read_slice(dy_r, yaw, j, phi - self.roll[j], n, strips)
            rb, sb = self._read_slice(dy_r, yaw, j + 1, phi - self.roll[j + 1], n, strips)
            res, st = _combine_slices(ra, sa, rb, sb, t)
        K = N_SLOTS
        active = res[..., _IDX["active"]] > 1.0 - 1e-9
        cosd = np.cos(res[..., _IDX["contact_angle"]])

        # dz (exact): the vertical separation grows by dz
        dzc = dz_r if isinstance(dz_r, float) else dz_r[:, None]
        res[..., _IDX["gap"]] += dzc * cosd
        res[..., _IDX["position_z"]] -= dzc
        # the interpolated normal (0, -sin, cos) in the rail frame is renormalised (its x part is zero)
        nrm = res[..., _IDX["normal_y"]:_IDX["normal_z"] + 1]
        nrm /= np.hypot(nrm[..., 0], nrm[..., 1])[..., None]

        if strips:
            st[:, :, 1] += (dzc[..., None] if np.ndim(dzc) else dzc) * cosd[..., None]
            st = np.where(active[:, :, None, None], st, self._strip_fill)
            strip_y, strip_gap, strip_x0, strip_radius = st[:, :, 0], st[:, :, 1], st[:, :, 2], st[:, :, 3]
        else:
            strip_y = strip_gap = strip_x0 = strip_radius = self._no_strips[:n] if n <= 64 else \
                np.zeros((n, K, 0))
        res = np.where(active[..., None], res, self._fill)

        pos = res[..., _IDX["position_x"]:_IDX["position_z"] + 1]
        nrm = res[..., _IDX["normal_x"]:_IDX["normal_z"] + 1]
        delta = res[..., _IDX["contact_angle"]]
        if rolled_rail:
            # Back from the rail frame to the pair frame.
            rr = rail_roll if isinstance(rail_roll, float) else rail_roll[:, None]
            pos = _rot_x(pos, rr)
            nrm = _rot_x(nrm, rr)
            delta = np.where(active, delta + rr, 0.0)
        return ContactPoints(
            active=active, kind=self._kind[:n] if n <= 64 else np.broadcast_to(np.arange(K), (n, K)),
            gap=res[..., 0], y_wheel=res[..., 1], y_rail=res[..., 2], z_rail=res[..., 3],
            rolling_radius=res[..., 4], contact_angle=delta, x_shift=res[..., 6], curvature_x=res[..., 7],
            curvature_y=res[..., 8], separation_curvature=res[..., 9], rail_curvature=res[..., 10],
            position=pos, normal=nrm, strip_y=strip_y, strip_gap=strip_gap, strip_x0=strip_x0,
            strip_radius=strip_radius)

    def _read_slice(self, dy, yaw, js, dphi, n, strips):
        """Fields (N, K, F) and strips (N, K, 4, ny) of roll slice ``js`` (int or (N,)) at ``dy``, ``yaw``,
        corrected to first order for the roll ``dphi`` relative to the slice (module docstring)."""
        first_order = not (isinstance(dphi, float) and dphi == 0.0)
        X = np.empty((len(self._dims), n))
        for k, d in enumerate(self._dims):
            X[k] = (dy + dphi * self.nominal_radius if first_order else dy) if d == 0 else yaw
        X *= self._inv
        X -= self._lo_inv
        # Range check in Python on the few rows: cheaper than numpy reductions for tens of wheels; NaN fails it.
        for row, m in zip(X.tolist(), self._umax_list):
            if not (min(row) >= -1e-9 and max(row) <= m + 1e-9):
                self._range_error(X)
        i = X.astype(np.intp)
        np.minimum(i, self._imax, out=i)
        t = X - i
        if len(self._dims) == 2:
            # the common (dy, yaw) table, spelled out: fewer, cheaper numpy calls than the general form
            s0, s1 = self._dstride_list
            base = i[0] * s0 + i[1] if s1 == 1 else i[0] * s0 + i[1] * s1
            t0, t1 = t
            w = np.empty((n, 1, 4))
            p11 = t0 * t1
            w[:, 0, 3] = p11
            w[:, 0, 2] = t0 - p11
            w[:, 0, 1] = t1 - p11
            w[:, 0, 0] = 1.0 - t0 - w[:, 0, 1]
        else:
            base = self._dstride_row @ i
            w = np.prod(self._bits_a + self._bits_b * t.T[:, None, :], axis=2)[:, None, :]  # (N, 1, C)
        if not (isinstance(js, int) and js == 0):
            base = base + js   # the roll axis is the last (stride 1)
        idx = base[:, None] + self._corner_off  # (N, C)
        K = N_SLOTS
        res = np.matmul(w, self._packed[idx]).reshape(n, K, -1)
        st = np.matmul(w, self._strips[idx]).reshape(n, K, 4, self.n_strips) if strips else None
        if first_order:
            ph = dphi if isinstance(dphi, float) else dphi[:, None]
            cosd = np.cos(res[..., _IDX["contact_angle"]])
            pos_y = res[..., _IDX["position_y"]]
            # the contact region of slot k moves sideways by phi R_k; the table was read at phi r0, and the
            # remainder phi (R_k - r0) changes the separation by -tan(delta) times it
            pos_y += ph * res[..., _IDX["rolling_radius"]]
            lift = ph * (pos_y - res[..., _IDX["dr_tan"]])
            res[..., _IDX["gap"]] += lift * cosd
            if strips:
                st[:, :, 1] += (lift[..., None] + (ph[..., None] if np.ndim(ph) else ph) * st[:, :, 0]
                                * cosd[..., None]) * cosd[..., None]
        return res, st

    # --- files ---------------------------------------------------------------------------------------------
    def save(self, path):
        """Write the table to ``path`` (numpy ``.npz``)."""
        np.savez_compressed(path, dy=self.dy, yaw=self.yaw, roll=self.roll, packed=self._packed,
                            strips=self._strips, meta=np.array(json.dumps(self.meta)),
                            pack_fields=np.array(json.dumps(_PACK)))

    @classmethod
    def load(cls, path) -> "ContactTable":
        """Read a table written by :meth:`save`."""
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                fields_saved = json.loads(str(z["pack_fields"]))
                arrays = {k: z[k] for k in ("dy", "yaw", "roll", "packed", "strips")}
        except (OSError, KeyError, ValueError) as exc:
            raise ValueError(f"ContactTable.load: {path!r} is not a vtsim contact table ({exc})") from None
        if meta.get("format") != _FORMAT or fields_saved != _PACK:
            raise ValueError(f"ContactTable.load: {path!r} has format {meta.get('format')!r}, expected {_FORMAT!r}")
        return cls(arrays["dy"], arrays["yaw"], arrays["roll"], arrays["packed"], arrays["strips"], meta)

    def __repr__(self):
        return (f"ContactTable({self.meta.get('wheel')!r} on {self.meta.get('rail')!r}: dy {self.dy.size} nodes "
                f"[{self.dy[0]:.4g}, {self.dy[-1]:.4g}] m, yaw {self.yaw.size}, roll {self.roll.size})")
