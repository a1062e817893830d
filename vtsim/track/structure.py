"""Linear flexible track structures (ballasted and slab track) as constant sparse mass, stiffness and damping matrices.

Pure numpy/scipy. :func:`build_structure` turns a track parameter set (``kind = "ballasted"`` or ``"slab"``) into a
:class:`TrackStructure`: a window of track of a whole number of structural periods whose matrices the engine puts
into one linear second-order system ``M q'' + C q' + K q = f``. The window is fixed in space while the vehicle runs
over it; :meth:`TrackStructure.shift` moves the state by whole periods so the structure maps onto itself.

Coordinates and DOFs
--------------------
x along the track (relative to the window start, m), y to the left, z up, roll phi about +x (right-handed), as in
:mod:`vtsim.track.layout`. Rail 0 is the left rail (y > 0), rail 1 the right rail. The rail centres are
``b = gauge + 0.065 m`` apart (1.5 m for 1435 mm gauge, the lateral base of :class:`vtsim.track.Layout`); the rail
seats on a sleeper or slab are at ``y = +-b/2``.

Every beam node (rail or slab) carries ``[v, dv/dx, w, dw/dx, phi]``: lateral and vertical displacement of the beam
axis, their slopes, and the roll angle. Global numbering: rail DOFs first, node-major (``node * 10 + rail * 5 +
local``), then one block per support item (a sleeper, or a slab) in track order. A state vector is therefore the
concatenation of periodic blocks, which is what :meth:`TrackStructure.shift` exploits.

Rails
-----
Two Euler-Bernoulli beams: vertical bending (E I_vertical), lateral bending (E I_lateral), St Venant torsion
(G J, ``G = E / (2 (1 + nu))``), consistent mass matrices (cubic Hermite for v and w, linear for phi; the roll
inertia per metre is ``rho (I_vertical + I_lateral)``, the polar moment about the centroid). All element matrices
are integrated with 4-point Gauss quadrature (exact for these polynomials). Warping, shear-centre offset and
cross-section deformation (web bending, foot flapping) are not modelled; the beam axis is the centroid and the pad
acts at the foot underside, ``foot_depth`` below it, so a lateral pad force also twists the rail.

Why Euler-Bernoulli, and where it stops: shear deformation and rotary inertia lower the bending frequencies by a
factor of about ``1 / sqrt(1 + (k r)^2 (1 + E / (kappa G)))`` (k the wavenumber, r = sqrt(I / A) the radius of
gyration, kappa ~ 0.4 the shear coefficient of a rail section, so 1 + E / (kappa G) ~ 7.5). For UIC54 (r = 58 mm)
on the ballasted set, the free vertical wavenumber ``k^4 = (m w^2 - k_f) / (E I)`` gives k ~ 1.3 1/m at 200 Hz
(correction about 2 %), 3.1 1/m at 500 Hz (about 10 %), and at the pinned-pinned frequency (wavelength 2 x 0.6 m,
k r ~ 0.3) about 20 %. Grassie, Gregory, Harrison and Johnson (1982) "The dynamic response of railway track to
high frequency vertical excitation", J. Mech. Eng. Sci. 24, and Knothe and Grassie (1993) "Modelling of railway
track and vehicle/track interaction at high frequencies", Vehicle System Dynamics 22, conclude that an
Euler-Bernoulli rail is adequate up to about 500 Hz and that Timoshenko beams are needed above. So this model is
meant for wheel-rail forces, rail deflections and support forces below about 500 Hz (curving, P2-type impact
forces, the full-track resonance); it is not adequate up to 1.5 kHz: its pinned-pinned peak is the
Euler-Bernoulli one (about 1.3 kHz for UIC54 on 0.6 m sleeper spacing), some 15-20 % above the Timoshenko and
measured values of about 1.0-1.1 kHz. The nodal DOFs are the slopes (the Hermite interpolation the engine codes
against), which rules out Timoshenko elements here.

Mesh: ``elements_per_bay`` (even, default 2) elements per support bay; each support sits on a node in the middle
of its bay, the window ends and the slab joints fall midway between two supports. With 2 elements per bay the
pinned-pinned frequency of the discrete beam is 0.4 % above the exact beam value (4 elements: 0.03 %; tested).

Window ends: free (no constraint). The rail overhangs the first and last support by half a bay. A free end adds no
spurious stiffness and keeps the state shift exact; its static influence decays as ``exp(-beta x)`` with
``1 / beta`` about 0.7 m (ballasted) to 0.8 m (slab). Above the cut-on frequency, bending waves reflected at a
free end are attenuated only by the dashpots of the supports they pass; the engine keeps the wheels well inside the
window and checks that the ends do not disturb the contact forces.

Ballasted track (``kind = "ballasted"``)
----------------------------------------
Half-track parameters per rail seat, as in Zhai, Wang and Lin (2004) "Modelling and experiment of railway ballast
vibrations", J. Sound Vib. 270, and the paper behind ``tracks/ballast_uic54.toml``:

* pad: vertical spring and dashpot between rail foot and sleeper at the rail seat; lateral spring and dashpot at the
  rail foot (``pad.lateral_stiffness``, ``pad.lateral_damping``); rotational spring and dashpot between rail roll and
  sleeper roll (``pad.roll_stiffness``, ``pad.roll_damping``);
* sleeper: one rigid body under both rails with lateral, vertical and roll DOFs ``[y, z, roll]`` at its centre; its
  mass is twice the set's per-rail-seat mass, its roll inertia that of a slender bar of length ``sleeper.length``
  (``2 m L^2 / 12``; 2.6 m assumed in the shipped set). Sleeper pitch, yaw, bending and the height of the sleeper
  (the lateral springs act at its centre) are not modelled;
* ballast: under each rail seat a vertical spring and dashpot to the ground, or, when ``ballast.mass > 0``, to a
  vertical ballast mass per rail seat on the subgrade spring and dashpot (a subgrade is then required; the shear
  coupling between neighbouring ballast masses of Zhai et al. (2004) is not modelled). The lateral resistance
  ``ballast.lateral_stiffness``, ``ballast.lateral_damping`` per rail seat acts between the sleeper and the ground.

Slab track (``kind = "slab"``)
------------------------------
Yang, Guo, Ling, Wang and Zhai (2022) "Effect of gauge corner lubrication on wheel/rail non-Hertzian contact and
rail surface damage on the curves", Acta Mech. Sin. 38, Table 1 (``tracks/slab_floating.toml``):

* fasteners: per fastener on one rail, vertical (kz, cz) at the rail seat, lateral (ky, cy) between rail foot and the
  slab top surface, rotational (``roll_stiffness``, ``roll_damping``). The longitudinal kx, cx are not modelled
  (the rails have no longitudinal DOF): a nonzero value is refused, not ignored.
* slabs: each slab (``slab.length``, a whole number of fastener bays, one structural period) is a free-free beam
  with the same 5 DOFs per node as the rails, meshed like the rails: vertical bending E w t^3 / 12, lateral bending
  E t w^3 / 12, St Venant torsion G J with ``J = w t^3 (1/3 - 0.21 (t/w) (1 - (t/w)^4 / 12))`` (Roark), consistent
  mass ``rho w t`` and roll inertia ``rho w t (w^2 + t^2) / 12``. Consecutive slabs are not connected. Why beams in
  both directions: a hand estimate of the first free-free lateral bending mode of the 9 m x 3.15 m x 0.5 m slab is
  ``f = 4.730^2 / (2 pi L^2) sqrt(E t w^3 / 12 / (rho w t)) = 0.0440 x 3470 = 153 Hz`` (torsion about 41 Hz,
  vertical bending 24 Hz, before the mortar stiffens them), well inside the frequency range, so the slab is not
  rigid laterally. Euler-Bernoulli overestimates that deep-beam lateral mode (the span-to-depth ratio is 2.9) and
  the beam has no cross-section bending across the slab width (the plate modes of the Mindlin plate of Yang et al.
  start near ``4.730^2 / (2 pi 3.15^2) sqrt(E t^2 / (12 rho)) ~ 200 Hz``): the slab model is a beam, not a plate.
* CA mortar: a distributed Winkler layer under the slab, consistently integrated over the slab elements: vertical
  ``k'' w`` per metre, roll ``k'' w^3 / 12`` per metre (the vertical layer across the width), lateral
  ``k''_lat w`` per metre acting at the slab underside (``mortar.lateral_stiffness_per_area``, the shear of the
  layer); damping the same way. The base under the mortar is rigid.

Damping is only the discrete and distributed dashpots in the places of the springs; there is no Rayleigh damping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from vtsim.track.rail_kernels import CHANNEL_ROWS, beam_shape, track_channels_kernel

__all__ = ["TrackStructure", "build_structure", "beam_element_matrices", "RAIL_CENTRE_OFFSET"]

#: Distance between the rail centres minus the gauge (m): b = gauge + 0.065 m (1.5 m for 1435 mm).
RAIL_CENTRE_OFFSET = 0.065

_NODE = 5  # DOFs per beam node: v, dv/dx, w, dw/dx, phi
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)
_GAUSS_X = 0.5 * (_GAUSS_X + 1.0)  # on [0, 1]
_GAUSS_W = 0.5 * _GAUSS_W


# --- element shape functions and matrices -------------------------------------------------------------------------


def _shape(xi, le):
    """Shape functions of one beam element at local coordinates ``xi`` in [0, 1].

    Returns ``N, dN`` of shape ``xi.shape + (3, 10)``: rows v, w, phi over the element DOFs
    ``[v1, v1', w1, w1', phi1, v2, v2', w2, w2', phi2]``; ``dN`` is d/dx (1/m). The one copy of these functions is
    the compiled :func:`vtsim.track.rail_kernels.beam_shape_kernel`, which the engine also evaluates at the wheels.
    """
    return beam_shape(xi, le)


def _curvature(xi, le):
    """Second derivatives d^2/dx^2 (1/m^2) of the v and w rows: shape ``xi.shape + (2, 10)``."""
    xi = np.asarray(xi, dtype=float)
    d2 = np.stack([(12 * xi - 6) / le**2, (6 * xi - 4) / le, (6 - 12 * xi) / le**2, (6 * xi - 2) / le], -1)
    B = np.zeros(xi.shape + (2, 10))
    B[..., 0, [0, 1, 5, 6]] = d2
    B[..., 1, [2, 3, 7, 8]] = d2
    return B


def beam_element_matrices(le, ei_lateral, ei_vertical, gj, mass_per_length, roll_inertia_per_length):
    """Consistent mass and stiffness matrices (10 x 10) of one Euler-Bernoulli beam element.

    Parameters
    ----------
    le : float, m
        Element length.
    ei_lateral, ei_vertical : float, N m^2
        Bending stiffness for lateral (v) and vertical (w) bending.
    gj : float, N m^2
        St Venant torsional stiffness.
    mass_per_length : float, kg/m
    roll_inertia_per_length : float, kg m
        Polar mass moment of inertia per metre about the beam axis.

    Returns
    -------
    M, K : ndarray (10, 10)
        Over ``[v1, v1', w1, w1', phi1, v2, v2', w2, w2', phi2]``; SI.
    """
    N, dN = _shape(_GAUSS_X, le)
    B = _curvature(_GAUSS_X, le)
    wq = _GAUSS_W * le
    rho = np.array([mass_per_length, mass_per_length, roll_inertia_per_length])
    M = np.einsum("g,gia,i,gib->ab", wq, N, rho, N)
    K = np.einsum("g,gia,i,gib->ab", wq, B, np.array([ei_lateral, ei_vertical]), B)
    K += gj * np.einsum("g,ga,gb->ab", wq, dN[:, 2], dN[:, 2])
    return M, K


def _foundation_matrix(le, transform, stiffness):
    """Consistent matrix (10 x 10) of a distributed layer under a beam element.

    ``transform`` (c, 3) maps (v, w, phi) of the beam axis to the layer's deformation components, ``stiffness``
    (c,) is their stiffness (or damping) per metre.
    """
    N, _ = _shape(_GAUSS_X, le)
    B = np.einsum("ci,gia->gca", np.asarray(transform, float), N)
    return np.einsum("g,gca,c,gcb->ab", _GAUSS_W * le, B, np.asarray(stiffness, float), B)


class _Assembly:
    """COO triplets of M, K and C."""

    def __init__(self):
        self.parts = {"M": ([], [], []), "K": ([], [], []), "C": ([], [], [])}

    def blocks(self, which, dofs, mat):
        """The same (n, n) matrix (or one per row of ``dofs``, (E, n, n)) at the DOFs ``dofs`` (E, n)."""
        dofs = np.asarray(dofs, dtype=np.int64)
        mat = np.broadcast_to(mat, (dofs.shape[0],) + (dofs.shape[1],) * 2)
        rows, cols, vals = self.parts[which]
        rows.append(np.repeat(dofs, dofs.shape[1], axis=1).ravel())
        cols.append(np.tile(dofs, (1, dofs.shape[1])).ravel())
        vals.append(np.asarray(mat, float).ravel())

    def spring(self, dofs, coef, stiffness, damping):
        """A spring and a dashpot in parallel on the same relative motion (see :meth:`link`)."""
        self.link("K", dofs, coef, stiffness)
        self.link("C", dofs, coef, damping)

    def link(self, which, dofs, coef, value):
        """Springs (or dashpots, masses) ``value`` on the linear combinations ``coef @ q[dofs]``: value B^T B."""
        coef = np.asarray(coef, float)
        value = np.broadcast_to(np.asarray(value, float), (coef.shape[0],))
        self.blocks(which, dofs, value[:, None, None] * coef[:, :, None] * coef[:, None, :])

    def matrix(self, which, n):
        rows, cols, vals = self.parts[which]
        if not rows:
            return sp.csr_matrix((n, n))
        m = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
        m = m.tocsr()
        m.sum_duplicates()
        m.eliminate_zeros()
        return m


@dataclass(frozen=True)
class _Linear:
    """Linear combinations ``(q[dofs] * coef).sum(-1)``, one per (support, rail): dofs, coef (S, 2, n)."""

    dofs: np.ndarray
    coef: np.ndarray

    def __call__(self, q, support, rail):
        return (np.asarray(q)[self.dofs[support, rail]] * self.coef[support, rail]).sum(-1)


@dataclass(frozen=True)
class _Block:
    """A periodic block of the state: ``items`` items of ``size`` DOFs from ``offset``, ``per_period`` per period."""

    offset: int
    items: int
    size: int
    per_period: int


# --- the structure --------------------------------------------------------------------------------------------------


@dataclass(eq=False)
class TrackStructure:
    """A window of flexible track: constant sparse matrices and the maps between rail positions and DOFs.

    Built by :func:`build_structure`. Attributes (SI): ``kind`` ("ballasted" or "slab"), ``period`` (m, the
    sleeper spacing or the slab length), ``start`` (m, track coordinate s of node 0; the engine moves it when it
    shifts), ``length`` (m), ``n_dof``, ``mass``, ``stiffness``, ``damping`` (``scipy.sparse.csr_matrix``,
    symmetric), ``x_nodes`` (rail node positions relative to ``start``, m, uniform spacing ``node_spacing``),
    ``x_supports`` (positions of the sleepers or fasteners relative to ``start``, m), ``head_height`` (m, running
    surface above the rail beam axis: ``u_head = v - head_height * phi``), ``rail_y`` (y of the left and right rail
    centres, m), ``support_spacing`` (m).
    """

    kind: str
    period: float
    start: float
    length: float
    mass: sp.csr_matrix
    stiffness: sp.csr_matrix
    damping: sp.csr_matrix
    x_nodes: np.ndarray
    x_supports: np.ndarray
    node_spacing: float
    support_spacing: float
    head_height: float
    rail_y: np.ndarray
    description: str = ""
    _blocks: tuple = field(default=(), repr=False)
    _support_node: np.ndarray = field(default=None, repr=False)
    _pad_vertical: _Linear = field(default=None, repr=False)
    _pad_lateral: _Linear = field(default=None, repr=False)
    _seat_vertical: _Linear = field(default=None, repr=False)
    _foundation: _Linear = field(default=None, repr=False)
    _pad_values: tuple = field(default=(), repr=False)  # kz, cz, ky, cy
    _foundation_values: tuple = field(default=(), repr=False)  # k, c, force factor (N per unit of k d)
    _channel_args: tuple = field(default=None, repr=False)

    # --- sizes ---

    @property
    def n_dof(self) -> int:
        """Number of DOFs."""
        return self.mass.shape[0]

    @property
    def n_nodes(self) -> int:
        """Number of rail nodes (per rail)."""
        return self.x_nodes.size

    @property
    def n_periods(self) -> int:
        """Number of structural periods in the window."""
        return int(round(self.length / self.period))

    def rail_dofs(self, rail: int) -> np.ndarray:
        """Global DOF indices (Nn, 5) of one rail's nodes: columns v, dv/dx, w, dw/dx, phi."""
        return (np.arange(self.n_nodes)[:, None] * 2 * _NODE + rail * _NODE + np.arange(_NODE)).astype(np.int64)

    # --- state shift ---

    def shift(self, q, n_periods: int):
        """The state moved backwards by whole periods: what was at ``x + n_periods * period`` is now at ``x``.

        Parameters
        ----------
        q : array (..., n_dof)
            Displacements or velocities (the last axis is the DOF axis).
        n_periods : int
            Whole periods (negative: move forwards).

        Returns
        -------
        ndarray (..., n_dof)
            A new array; the DOFs that enter at the far end (the front for ``n_periods > 0``) are zero.
        """
        if int(n_periods) != n_periods:
            raise ValueError(f"n_periods = {n_periods!r}: a whole number of periods")
        n = int(n_periods)
        q = np.asarray(q)
        if q.shape[-1] != self.n_dof:
            raise ValueError(f"q has {q.shape[-1]} DOFs on its last axis, the structure {self.n_dof}")
        out = np.zeros_like(q)
        lead = q.shape[:-1]
        for b in self._blocks:
            src = q[..., b.offset:b.offset + b.items * b.size].reshape(lead + (b.items, b.size))
            dst = out[..., b.offset:b.offset + b.items * b.size].reshape(lead + (b.items, b.size))
            k = n * b.per_period
            if abs(k) >= b.items:
                continue
            if k >= 0:
                dst[..., :b.items - k, :] = src[..., k:, :]
            else:
                dst[..., -k:, :] = src[..., :b.items + k, :]
        return out

    # --- rail interpolation ---

    def rail_interpolation(self, x, rail):
        """Global DOFs and shape functions of the rail beam at positions ``x``.

        Parameters
        ----------
        x : array (P,), m
            Positions relative to ``start``, in ``[0, length]``.
        rail : array (P,) of int
            0 = left rail (y > 0), 1 = right rail.

        Returns
        -------
        dofs : ndarray (P, 10) int64
            Global DOF indices of the element containing each x.
        N, dN : ndarray (P, 3, 10)
            Rows lateral displacement v (m, +y left), vertical w (m, +z up) and roll phi (rad, about +x) of the
            rail's beam axis, and their d/dx: ``u = N[p] @ q[dofs[p]]``; a force (Fy, Fz, Mx) on the axis gives the
            consistent nodal loads ``N[p].T @ f`` at ``dofs[p]``.

        Raises
        ------
        ValueError
            A position outside ``[0, length]`` or a rail other than 0 or 1.
        """
        x = np.atleast_1d(np.asarray(x, dtype=float))
        rail = np.broadcast_to(np.atleast_1d(np.asarray(rail)), x.shape)
        tol = 1e-9 * max(self.length, 1.0)
        if np.any(~np.isfinite(x)) or np.any(x < -tol) or np.any(x > self.length + tol):
            bad = x[~((x >= -tol) & (x <= self.length + tol))]
            raise ValueError(f"x = {bad[:3].tolist()} m: outside the track window [0, {self.length:g}] m "
                             f"(relative to start = {self.start:g} m)")
        if np.any((rail != 0) & (rail != 1)):
            raise ValueError(f"rail = {np.unique(rail).tolist()}: 0 (left) or 1 (right)")
        h = self.node_spacing
        e = np.clip(np.floor(x / h).astype(np.int64), 0, self.n_nodes - 2)
        xi = np.clip(x / h - e, 0.0, 1.0)
        N, dN = _shape(xi, h)
        base = (e[:, None] * 2 + np.array([0, 2])) * _NODE + rail.astype(np.int64)[:, None] * _NODE
        dofs = (base[:, :, None] + np.arange(_NODE)).reshape(-1, 2 * _NODE)
        return dofs, N, dN

    def _head_row(self, direction):
        if direction == "vertical":
            return np.array([0.0, 1.0, 0.0])
        if direction == "lateral":
            return np.array([1.0, 0.0, -self.head_height])
        raise ValueError(f"direction = {direction!r}: 'vertical' or 'lateral'")

    # --- channels ---

    def nearest_support(self, x):
        """Index of the support (sleeper or fastener) nearest to each position ``x`` (m, relative to start)."""
        k = np.rint(np.asarray(x, dtype=float) / self.support_spacing - 0.5).astype(np.int64)
        return np.clip(k, 0, self.x_supports.size - 1)

    def channels(self, q, q_t, x_wheels, rail_of_wheel) -> dict:
        """Track responses under each wheel.

        Parameters
        ----------
        q, q_t : array (n_dof,)
            Displacements (m, rad) and velocities (m/s, rad/s).
        x_wheels : array (P,), m
            Wheel positions relative to ``start``.
        rail_of_wheel : array (P,) of int
            0 = left rail, 1 = right rail.

        Returns
        -------
        dict of ndarray (P,)
            ``rail_vertical`` (m, +z up), ``rail_lateral`` (m, beam axis, +y left), ``rail_head_lateral``
            (m, running surface, ``v - head_height * phi``), ``rail_roll`` (rad), ``rail_vertical_velocity``,
            ``rail_lateral_velocity`` (m/s, beam axis), all at the wheel; at the support nearest the wheel on that
            rail: ``support_position`` (m, relative to start), ``support_force_vertical`` and
            ``support_force_lateral`` (N: force of the pad or fastener on the rail, +z up / +y left; a wheel load
            makes the vertical one positive), ``sleeper_vertical`` or ``slab_vertical`` (m: vertical displacement
            of the sleeper or slab at the rail seat), ``foundation_force_vertical`` (N, upward force of the
            foundation on the sleeper or slab, positive in compression: the ballast spring and dashpot at that rail
            seat, or for slab track the mortar pressure under the rail seat times the tributary area of one
            fastener, ``spacing x width / 2``), and for slab track ``mortar_pressure`` (Pa, compression positive).
        """
        q = np.ascontiguousarray(q, dtype=float)
        q_t = np.ascontiguousarray(q_t, dtype=float)
        x = np.atleast_1d(np.asarray(x_wheels, dtype=float))
        r = np.ascontiguousarray(np.broadcast_to(np.atleast_1d(np.asarray(rail_of_wheel)), x.shape), dtype=np.int64)
        tol = 1e-9 * max(self.length, 1.0)
        if not (np.all(np.isfinite(x)) and np.all(x >= -tol) and np.all(x <= self.length + tol)):
            self.rail_interpolation(x, r)       # raises with the positions outside the window
        if np.any((r != 0) & (r != 1)):
            raise ValueError(f"rail = {np.unique(r).tolist()}: 0 (left) or 1 (right)")
        return dict(zip(self.channel_names(), self.channel_values(q, q_t, x, r)))

    def channel_names(self) -> list:
        """Names of the rows of :meth:`channel_values` (the keys of :meth:`channels`)."""
        names = list(CHANNEL_ROWS)
        names[names.index("seat_vertical")] = "sleeper_vertical" if self.kind == "ballasted" else "slab_vertical"
        names[names.index("foundation_pressure")] = "mortar_pressure"
        return names if self.kind == "slab" else names[:-1]

    def channel_values(self, q, q_t, x, rail):
        """:meth:`channels` as one array (rows :meth:`channel_names`), without checking the input (contiguous
        float arrays ``q``, ``q_t``, ``x`` inside the window, int64 ``rail``): one compiled call
        (:func:`vtsim.track.rail_kernels.track_channels_kernel`)."""
        args = self._channel_args
        if args is None:
            lin = (self._pad_vertical, self._pad_lateral, self._seat_vertical, self._foundation)
            args = self._channel_args = (*(a for m in lin for a in (m.dofs, m.coef)),
                                         np.asarray(self._pad_values, dtype=float),
                                         np.asarray(self._foundation_values, dtype=float))
        out = np.empty((len(CHANNEL_ROWS), x.shape[0]))
        track_channels_kernel(q, q_t, x, rail, self.node_spacing, self.n_nodes, self.head_height,
                              self.support_spacing, self.x_supports, *args, out)
        return out if self.kind == "slab" else out[:-1]

    # --- static and frequency-domain responses ---

    def _load_vector(self, x, rail, row, amplitude=1.0):
        dofs, N, _ = self.rail_interpolation(np.atleast_1d(float(x)), np.atleast_1d(int(rail)))
        f = np.zeros(self.n_dof)
        np.add.at(f, dofs[0], N[0].T @ (amplitude * row))
        return f, dofs[0], N[0]

    def static_deflection(self, force, x, rail):
        """Static response ``K q = f`` to a vertical point force on a rail.

        Parameters
        ----------
        force : float, N
            Vertical force Fz on the rail axis (+z up: a wheel load pressing the rail down is negative and gives a
            negative w).
        x : float, m
            Position relative to ``start``.
        rail : int
            0 = left, 1 = right.

        Returns
        -------
        ndarray (n_dof,)
            Displacements (m, rad).
        """
        f, _, _ = self._load_vector(x, rail, np.array([0.0, 1.0, 0.0]), force)
        return spla.spsolve(self.stiffness.tocsc(), f)

    def receptance(self, freqs, x, rail, direction="vertical"):
        """Driving-point receptance of the rail head: displacement per force, ``(K - w^2 M + i w C)^-1``.

        Parameters
        ----------
        freqs : array (F,), Hz
        x : float, m
            Position relative to ``start``.
        rail : int
            0 = left, 1 = right.
        direction : {"vertical", "lateral"}
            Vertical: force and displacement along z at the rail head (= beam axis). Lateral: force along y at the
            running surface (``head_height`` above the axis, so it also twists the rail) and the lateral
            displacement there, ``v - head_height * phi``.

        Returns
        -------
        ndarray (F,) complex, m/N
        """
        row = self._head_row(direction)
        f, dofs, N = self._load_vector(x, rail, row)
        pick = N.T @ row
        K, M, C = self.stiffness.tocsc(), self.mass.tocsc(), self.damping.tocsc()
        out = np.empty(np.size(freqs), dtype=complex)
        for i, fr in enumerate(np.atleast_1d(np.asarray(freqs, dtype=float))):
            w = 2 * math.pi * fr
            A = (K - w * w * M + 1j * w * C).tocsc()
            q = spla.splu(A).solve(f.astype(complex))
            out[i] = pick @ q[dofs]
        return out

    def describe(self) -> str:
        """One paragraph: model, DOF count and assumptions."""
        return self.description


# --- building ----------------------------------------------------------------------------------------------------


def _need(value, key, what="a flexible track"):
    if value is None:
        raise ValueError(f"{key} is needed by {what} (vtsim.track.structure); add it to the track file")
    return float(value)


def build_structure(track_params, length: float, start: float = 0.0, elements_per_bay: int = 2) -> TrackStructure:
    """Build a window of flexible track from a track parameter set.

    Parameters
    ----------
    track_params : vtsim.params.schemas_track.Track
        A track set (``vtsim.params.load_track("ballast_uic54")``) with ``structure.kind`` "ballasted" or "slab".
    length : float, m
        Window length; rounded up to a whole number of structural periods.
    start : float, m
        Track coordinate s of the window's first node.
    elements_per_bay : int
        Rail (and slab) beam elements per support bay; even, so that each support sits on the node in the middle
        of its bay.

    Returns
    -------
    TrackStructure

    Raises
    ------
    ValueError
        ``structure.kind = "rigid"``, a missing beam or support value (the message names the key), a nonzero
        ``structure.fastener.kx`` or ``cx``, or a bad ``length`` / ``elements_per_bay``.
    """
    rail = track_params.rail
    st = track_params.structure
    if st.kind not in ("ballasted", "slab"):
        raise ValueError(f"structure.kind = {st.kind!r}: a flexible track needs 'ballasted' or 'slab' "
                         "(a rigid track has no structure matrices)")
    if int(elements_per_bay) != elements_per_bay or elements_per_bay < 2 or elements_per_bay % 2:
        raise ValueError(f"elements_per_bay = {elements_per_bay!r}: an even number >= 2 (each support sits on the "
                         "node in the middle of its bay)")
    epb = int(elements_per_bay)
    if not (np.isfinite(length) and length > 0):
        raise ValueError(f"length = {length!r} m: a positive window length")

    # rail beam properties
    E = float(rail.youngs_modulus)
    G = E / (2 * (1 + rail.poisson_ratio))
    Iv = _need(rail.second_moment_vertical, "rail.second_moment_vertical")
    Il = _need(rail.second_moment_lateral, "rail.second_moment_lateral")
    J = _need(rail.torsion_constant, "rail.torsion_constant")
    head = _need(rail.head_height, "rail.head_height")
    foot = _need(rail.foot_depth, "rail.foot_depth")
    if rail.mass_per_length is not None:
        m_rail = float(rail.mass_per_length)
    elif rail.area is not None:
        m_rail = float(rail.density * rail.area)
    else:
        raise ValueError("rail.mass_per_length (or rail.area) is needed by a flexible track (vtsim.track.structure)")
    roll_rail = float(rail.density * (Iv + Il))
    b = float(rail.gauge) + RAIL_CENTRE_OFFSET
    rail_y = np.array([b / 2, -b / 2])

    if st.kind == "ballasted":
        spacing = float(st.sleeper.spacing)
        period, per_period = spacing, 1
    else:
        if st.fastener.kx:
            raise ValueError(f"structure.fastener.kx = {st.fastener.kx:g} N/m: the flexible track has no "
                             "longitudinal rail DOF; leave kx out (0)")
        if st.fastener.cx:
            raise ValueError(f"structure.fastener.cx = {st.fastener.cx:g} N s/m: the flexible track has no "
                             "longitudinal rail DOF; leave cx out (0)")
        spacing = float(st.fastener.spacing)
        per_period = int(round(st.slab.length / spacing))
        period = per_period * spacing
    n_periods = max(1, int(math.ceil(length / period - 1e-9)))
    length = n_periods * period
    le = spacing / epb
    npp = per_period * epb  # rail elements (and nodes) per period
    Nn = n_periods * npp + 1
    n_seat = n_periods * per_period
    x_nodes = np.arange(Nn) * le
    seat_node = np.arange(n_seat) * epb + epb // 2
    x_supports = x_nodes[seat_node]

    asm = _Assembly()
    n_rail = Nn * 2 * _NODE
    blocks = [_Block(0, Nn, 2 * _NODE, npp)]

    # rails
    Me, Ke = beam_element_matrices(le, E * Il, E * Iv, G * J, m_rail, roll_rail)
    e = np.arange(Nn - 1)
    for r in (0, 1):
        dofs = np.concatenate([e[:, None] * 2 * _NODE + r * _NODE + np.arange(_NODE),
                               (e[:, None] + 1) * 2 * _NODE + r * _NODE + np.arange(_NODE)], axis=1)
        asm.blocks("M", dofs, Me)
        asm.blocks("K", dofs, Ke)

    def rail_dof(node, r, local):
        return node * 2 * _NODE + r * _NODE + local

    seats = np.arange(n_seat)
    pad_v, pad_l, seat_v, found = [], [], [], []  # per rail: (dofs (S, n), coef (S, n))

    if st.kind == "ballasted":
        pad, sl, bal = st.pad, st.sleeper, st.ballast
        kz, cz = float(pad.stiffness), float(pad.damping)
        ky = _need(pad.lateral_stiffness, "structure.pad.lateral_stiffness")
        cy = _need(pad.lateral_damping, "structure.pad.lateral_damping")
        kr = _need(pad.roll_stiffness, "structure.pad.roll_stiffness")
        cr = _need(pad.roll_damping, "structure.pad.roll_damping")
        L_sl = _need(sl.length, "structure.sleeper.length")
        kby = _need(bal.lateral_stiffness, "structure.ballast.lateral_stiffness")
        cby = _need(bal.lateral_damping, "structure.ballast.lateral_damping")
        with_mass = bal.mass > 0
        if with_mass and st.subgrade is None:
            raise ValueError("structure.subgrade is needed under a vibrating ballast mass (structure.ballast.mass > 0)")
        if not with_mass and st.subgrade is not None:
            raise ValueError("structure.subgrade needs structure.ballast.mass > 0 (a massless ballast spring in "
                             "series with the subgrade is not a spring-dashpot pair)")
        size = 5 if with_mass else 3
        off = n_rail + seats * size  # sleeper DOFs [y, z, roll, (zb_left, zb_right)]
        blocks.append(_Block(n_rail, n_seat, size, 1))
        n_dof = n_rail + n_seat * size
        m_sl = 2.0 * float(sl.mass)
        asm.link("M", off[:, None], np.ones((n_seat, 1)), m_sl)
        asm.link("M", off[:, None] + 1, np.ones((n_seat, 1)), m_sl)
        asm.link("M", off[:, None] + 2, np.ones((n_seat, 1)), m_sl * L_sl**2 / 12.0)
        # lateral ballast resistance of both rail seats, at the sleeper centre
        asm.link("K", off[:, None], np.ones((n_seat, 1)), 2 * kby)
        asm.link("C", off[:, None], np.ones((n_seat, 1)), 2 * cby)
        for r in (0, 1):
            y = rail_y[r]
            rn = seat_node
            d = np.stack([rail_dof(rn, r, 2), off + 1, off + 2], 1)
            c = np.tile([1.0, -1.0, -y], (n_seat, 1))
            asm.spring(d, c, kz, cz)
            pad_v.append((d, c))
            d = np.stack([rail_dof(rn, r, 0), rail_dof(rn, r, 4), off], 1)
            c = np.tile([1.0, foot, -1.0], (n_seat, 1))
            asm.spring(d, c, ky, cy)
            pad_l.append((d, c))
            d = np.stack([rail_dof(rn, r, 4), off + 2], 1)
            c = np.tile([1.0, -1.0], (n_seat, 1))
            asm.spring(d, c, kr, cr)
            seat_d, seat_c = np.stack([off + 1, off + 2], 1), np.tile([1.0, y], (n_seat, 1))
            seat_v.append((seat_d, seat_c))
            if with_mass:
                zb = off + 3 + r
                d = np.concatenate([seat_d, zb[:, None]], 1)
                c = np.concatenate([seat_c, -np.ones((n_seat, 1))], 1)
                asm.link("M", zb[:, None], np.ones((n_seat, 1)), float(bal.mass))
                asm.link("K", zb[:, None], np.ones((n_seat, 1)), float(st.subgrade.stiffness))
                asm.link("C", zb[:, None], np.ones((n_seat, 1)), float(st.subgrade.damping))
            else:
                d, c = seat_d, seat_c
            asm.link("K", d, c, float(bal.stiffness))
            asm.link("C", d, c, float(bal.damping))
            found.append((d, c))
        pad_values = (kz, cz, ky, cy)
        found_values = (float(bal.stiffness), float(bal.damping), 1.0)
        sup = (f"sleepers every {spacing:g} m as rigid bodies under both rails (lateral, vertical, roll; "
               f"{m_sl:g} kg, roll inertia {m_sl * L_sl**2 / 12:.4g} kg m^2 from a {L_sl:g} m bar) on pads "
               f"({kz:.3g} N/m, {cz:.3g} N s/m vertical; {ky:.3g} N/m lateral; {kr:.3g} N m/rad roll per rail seat) "
               f"and ballast ({float(bal.stiffness):.3g} N/m, {float(bal.damping):.3g} N s/m vertical, "
               f"{kby:.3g} N/m lateral per rail seat" +
               (f", ballast mass {float(bal.mass):g} kg per rail seat on the subgrade)" if with_mass
                else ", to rigid ground)"))
    else:
        fa, slab, mo = st.fastener, st.slab, st.mortar
        kz, cz, ky, cy = float(fa.kz), float(fa.cz), float(fa.ky), float(fa.cy)
        kr = _need(fa.roll_stiffness, "structure.fastener.roll_stiffness")
        cr = _need(fa.roll_damping, "structure.fastener.roll_damping")
        kly = _need(mo.lateral_stiffness_per_area, "structure.mortar.lateral_stiffness_per_area")
        cly = _need(mo.lateral_damping_per_area, "structure.mortar.lateral_damping_per_area")
        w, t = float(slab.width), float(slab.thickness)
        Es = float(slab.youngs_modulus)
        Gs = Es / (2 * (1 + slab.poisson_ratio))
        a = t / w
        Js = w * t**3 * (1 / 3 - 0.21 * a * (1 - a**4 / 12))
        rho = float(slab.density)
        ns = npp + 1  # nodes per slab
        size = ns * _NODE
        blocks.append(_Block(n_rail, n_periods, size, 1))
        n_dof = n_rail + n_periods * size
        Ms, Ks = beam_element_matrices(le, Es * t * w**3 / 12, Es * w * t**3 / 12, Gs * Js, rho * w * t,
                                       rho * w * t * (w * w + t * t) / 12)
        kpa, cpa = float(mo.stiffness_per_area), float(mo.damping_per_area)
        T = [[0, 1, 0], [0, 0, 1], [1, 0, t / 2]]  # mortar: vertical, roll, lateral at the slab underside
        Kf = _foundation_matrix(le, T, [kpa * w, kpa * w**3 / 12, kly * w])
        Cf = _foundation_matrix(le, T, [cpa * w, cpa * w**3 / 12, cly * w])
        j = np.arange(n_periods)
        el = np.arange(npp)
        sdofs = (n_rail + j[:, None, None] * size + el[None, :, None] * _NODE
                 + np.arange(2 * _NODE)[None, None, :]).reshape(-1, 2 * _NODE)
        for which, mat in (("M", Ms), ("K", Ks + Kf), ("C", Cf)):
            asm.blocks(which, sdofs, mat)
        slab_of = seats // per_period
        snode = n_rail + slab_of * size + ((seats % per_period) * epb + epb // 2) * _NODE  # first DOF of the node
        for r in (0, 1):
            y = rail_y[r]
            rn = seat_node
            d = np.stack([rail_dof(rn, r, 2), snode + 2, snode + 4], 1)
            c = np.tile([1.0, -1.0, -y], (n_seat, 1))
            asm.spring(d, c, kz, cz)
            pad_v.append((d, c))
            d = np.stack([rail_dof(rn, r, 0), rail_dof(rn, r, 4), snode, snode + 4], 1)
            c = np.tile([1.0, foot, -1.0, t / 2], (n_seat, 1))
            asm.spring(d, c, ky, cy)
            pad_l.append((d, c))
            d = np.stack([rail_dof(rn, r, 4), snode + 4], 1)
            c = np.tile([1.0, -1.0], (n_seat, 1))
            asm.spring(d, c, kr, cr)
            seat_d, seat_c = np.stack([snode + 2, snode + 4], 1), np.tile([1.0, y], (n_seat, 1))
            seat_v.append((seat_d, seat_c))
            found.append((seat_d, seat_c))
        pad_values = (kz, cz, ky, cy)
        found_values = (kpa, cpa, spacing * w / 2)
        sup = (f"fasteners every {spacing:g} m ({kz:.3g} N/m, {cz:.3g} N s/m vertical; {ky:.3g} N/m, "
               f"{cy:.3g} N s/m lateral; {kr:.3g} N m/rad roll; the longitudinal stiffness is not modelled) on "
               f"separate {float(slab.length):g} m x {w:g} m x {t:g} m slabs as free-free Euler-Bernoulli beams "
               f"(vertical and lateral bending, torsion, {rho * w * t * float(slab.length):.4g} kg each) on a "
               f"Winkler CA mortar layer ({kpa:.3g} N/m^3 vertical, {kly:.3g} N/m^3 lateral, rigid base)")

    def linear(parts):
        n = max(p[0].shape[1] for p in parts)
        dofs = np.zeros((n_seat, 2, n), dtype=np.int64)
        coef = np.zeros((n_seat, 2, n))
        for r, (d, c) in enumerate(parts):
            dofs[:, r, :d.shape[1]] = d
            coef[:, r, :c.shape[1]] = c
        return _Linear(dofs, coef)

    M, K, C = (asm.matrix(x, n_dof) for x in ("M", "K", "C"))
    text = (f"{st.kind.capitalize()} track window of {length:g} m ({n_periods} periods of {period:g} m), "
            f"{n_dof} DOFs ({n_dof / length:.1f} per metre): two {rail.section} rails as Euler-Bernoulli beams "
            f"(vertical and lateral bending, St Venant torsion; E I = {E * Iv:.3g} / {E * Il:.3g} N m^2, "
            f"G J = {G * J:.3g} N m^2, {m_rail:g} kg/m; {epb} elements of {le:g} m per bay, nodes with v, v', w, "
            f"w', phi; free ends), {b:g} m apart, on {sup}. Consistent mass matrices; damping only in the dashpots "
            f"of the supports (no Rayleigh damping). Valid below about 500 Hz (Euler-Bernoulli rail); no "
            f"longitudinal DOFs.")
    return TrackStructure(kind=st.kind, period=period, start=float(start), length=length, mass=M, stiffness=K,
                          damping=C, x_nodes=x_nodes, x_supports=x_supports, node_spacing=le,
                          support_spacing=spacing, head_height=head, rail_y=rail_y, description=text,
                          _blocks=tuple(blocks), _support_node=seat_node, _pad_vertical=linear(pad_v),
                          _pad_lateral=linear(pad_l), _seat_vertical=linear(seat_v), _foundation=linear(found),
                          _pad_values=pad_values, _foundation_values=found_values)
