"""Track irregularities: synthesis from PSDs, isolated defects, measured files, and per-rail evaluation.

Sign convention (track-following frame: x along the track, y to the left, z up):

* ``vertical`` (level) and ``alignment`` are the displacements of the track centreline, z up and y to the left (m).
* ``cross_level`` is the height of the left rail minus the height of the right rail (m).
* ``gauge`` is the gauge deviation, widening positive (m).

The rail displacements are then (the usual decomposition, e.g. Iwnicki (ed.), *Handbook of Railway Vehicle
Dynamics*, 2006, ch. 1)::

    vertical_left  = vertical + cross_level / 2      lateral_left  = alignment + gauge / 2
    vertical_right = vertical - cross_level / 2      lateral_right = alignment - gauge / 2

Synthesis: the sum of harmonics with random phases (Rice 1944; Shinozuka & Jan 1972; used for track by Claus &
Schiehlen, Vehicle System Dynamics 29 suppl. (1998) 538-552, and in Iwnicki's handbook, ch. 12)::

    z(s) = sum_k sqrt(2 S(Omega_k) dOmega) cos(Omega_k s + phi_k),   phi_k ~ U[0, 2 pi)

with the harmonics on the uniform grid ``Omega_k = k dOmega`` of a record of length ``N ds`` (``dOmega =
2 pi / (N ds)``) restricted to the wavelength band, so that the sum is evaluated exactly by one inverse real FFT and
each harmonic carries the PSD integrated over its own frequency bin (``a_k^2 / 2 = integral of S over the bin``,
clipped to the band), so the variance over the record equals the band integral of the PSD.  The record is periodic
with period ``N ds >= max(length, 4 * longest wavelength)``; over a track much longer than the longest wavelength the
sample variance is close to the band integral, over a shorter one it scatters as real track does.

Evaluation: the gridded channels are stored as not-a-knot cubic splines on a uniform grid, held with their slopes
d/ds in one piecewise polynomial that a single compiled call evaluates; the closed-form defects of
:mod:`vtsim.track.defects` are added on top.  The engine needs the slopes for rail velocities:
``d(offset)/dt = V d(offset)/ds``.  Its lookup at every force evaluation, :meth:`TrackIrregularity.rail_offsets`,
reads tables precomputed on first use (:mod:`vtsim.track.rail_tables`: the spline's own coefficients, and each
defect as a cubic Hermite table at a twentieth of its shortest feature) in one compiled call; :meth:`~TrackIrregularity.rails`
evaluates the spline and the defects' closed forms.
"""

from __future__ import annotations

import os
from typing import Iterable, Mapping, NamedTuple

import numpy as np
from scipy.fft import irfft, next_fast_len
from scipy.interpolate import CubicSpline, PPoly

from vtsim.track.defects import Corrugation, DippedJoint, DippedWeld, Dimple
from vtsim.track.spectra import COMPONENTS, Spectrum, _check_band, spectrum_family

__all__ = [
    "RailIrregularity",
    "TrackIrregularity",
    "synthesize",
    "read_irregularity_csv",
    "build_irregularity",
    "Dimple",
    "DippedWeld",
    "DippedJoint",
    "Corrugation",
]

# Order of the stored rail channels.
CHANNELS = ("lateral_left", "vertical_left", "lateral_right", "vertical_right")
_RAIL_INDEX = {"left": (0, 1), "right": (2, 3)}

_LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "µm": 1e-6, "km": 1e3}
_POSITION_NAMES = ("s", "position", "distance", "x")
_TRACK_NAMES = {"vertical": "vertical", "level": "vertical", "alignment": "alignment", "lateral": "alignment",
                "cross_level": "cross_level", "crosslevel": "cross_level", "gauge": "gauge"}
_RAIL_NAMES = {"vertical_left": 1, "lateral_left": 0, "vertical_right": 3, "lateral_right": 2,
               "left_vertical": 1, "left_lateral": 0, "right_vertical": 3, "right_lateral": 2}


class RailIrregularity(NamedTuple):
    """Displacement of one rail from its nominal position and its slope along the track.

    Attributes
    ----------
    lateral : ndarray
        Lateral displacement (m), to the left positive.
    vertical : ndarray
        Vertical displacement (m), up positive.
    lateral_slope : ndarray
        d(lateral)/ds (m/m).
    vertical_slope : ndarray
        d(vertical)/ds (m/m).
    """

    lateral: np.ndarray
    vertical: np.ndarray
    lateral_slope: np.ndarray
    vertical_slope: np.ndarray


def _check_seed(seed) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    return int(seed)


def synthesize(
    spectrum: Spectrum,
    length: float,
    *,
    seed: int,
    wavelength_band: tuple[float, float] = (1.0, 100.0),
    spacing: float = 0.1,
    start: float = 0.0,
    stream: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Synthesise one irregularity component from its PSD by a sum of harmonics with random phases.

    Method: Claus & Schiehlen (1998) / Shinozuka & Jan (1972), evaluated by an inverse FFT (module docstring).

    Parameters
    ----------
    spectrum : Spectrum
        One-sided PSD (m^2/(rad/m)) of the component.
    length : float
        Length of track to cover (m), > 0.
    seed : int
        Random seed (>= 0); the same seed, spectrum, length, band and spacing give the same signal.
    wavelength_band : (float, float), optional
        Shortest and longest wavelength (m) kept.  The shortest must be at least 4 grid spacings.
    spacing : float, optional
        Grid spacing (m).
    start : float, optional
        Arc length of the first grid point (m).
    stream : int, optional
        Independent random stream for the same seed (used to give each component its own phases).

    Returns
    -------
    s : ndarray
        Grid of arc lengths (m), ``start`` to at least ``start + length``.
    values : ndarray
        The irregularity (m) on the grid.
    """
    if not isinstance(spectrum, Spectrum):
        raise ValueError(f"spectrum: expected a vtsim.track.spectra.Spectrum, got {type(spectrum).__name__}")
    seed = _check_seed(seed)
    if not (np.isfinite(length) and length > 0):
        raise ValueError(f"length: expected a positive track length in m, got {length!r}")
    if not (np.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing: expected a positive grid spacing in m, got {spacing!r}")
    if not np.isfinite(start):
        raise ValueError(f"start: expected a finite arc length in m, got {start!r}")
    lam_min, lam_max = _check_band(wavelength_band)
    lo, hi = spectrum.wavelength_range
    if lam_min < lo * (1 - 1e-12) or lam_max > hi * (1 + 1e-12):
        raise ValueError(
            f"wavelength_band: {wavelength_band!r} m lies outside the range {spectrum.wavelength_range!r} m "
            f"over which {spectrum.name} is defined"
        )
    if lam_min < 4 * spacing:
        raise ValueError(
            f"wavelength_band: shortest wavelength {lam_min!r} m needs a grid spacing of at most {lam_min / 4!r} m "
            f"(got spacing={spacing!r}); refine the grid or raise the shortest wavelength"
        )
    n_track = int(np.ceil(length / spacing - 1e-9)) + 1
    n = next_fast_len(max(n_track, int(np.ceil(4 * lam_max / spacing))), real=True)
    n += n % 2
    d_omega = 2 * np.pi / (n * spacing)
    k = np.arange(n // 2 + 1)
    omega = k * d_omega
    lo, hi = 2 * np.pi / lam_max, 2 * np.pi / lam_min
    # Each harmonic carries the PSD integrated over its own bin [Omega_k - dOmega/2, Omega_k + dOmega/2] clipped to
    # the band, so the variances a_k^2 / 2 add up to the band integral of the PSD (not only a Riemann sum of it).
    bin_lo = np.clip(omega - 0.5 * d_omega, lo, hi)
    bin_hi = np.clip(omega + 0.5 * d_omega, lo, hi)
    in_band = (bin_hi > bin_lo) & (k > 0) & (k < n // 2)
    if not np.any(in_band):
        raise ValueError(f"wavelength_band: no harmonic falls in {wavelength_band!r} m for this grid")
    power = _bin_integrals(spectrum, bin_lo[in_band], bin_hi[in_band])
    rng = np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(int(stream),)))
    phases = rng.uniform(0.0, 2 * np.pi, size=int(in_band.sum()))
    amplitude = np.sqrt(2.0 * power)
    spec = np.zeros(n // 2 + 1, dtype=complex)
    # irfft computes (1/n) [X_0 + 2 Re sum_k X_k e^{i 2 pi k j / n} + ...]; X_k = (n/2) a_k e^{i phi_k}
    # makes it sum_k a_k cos(Omega_k s_j + phi_k).
    spec[in_band] = 0.5 * n * amplitude * np.exp(1j * phases)
    signal = irfft(spec, n=n)
    s = start + spacing * np.arange(n_track)
    return s, signal[:n_track]


def _bin_integrals(spectrum: Spectrum, lo: np.ndarray, hi: np.ndarray, panels: int = 8) -> np.ndarray:
    """Integral of the PSD over each bin [lo, hi] (rad/m) by composite Simpson's rule, vectorised over bins."""
    u = np.linspace(0.0, 1.0, 2 * panels + 1)
    weights = np.ones(2 * panels + 1)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    omega = lo[:, None] + (hi - lo)[:, None] * u[None, :]
    return (hi - lo) / (6.0 * panels) * (spectrum(omega) @ weights)


def _fade(s: np.ndarray, start: float, fade_in: float) -> np.ndarray:
    if fade_in <= 0:
        return np.ones_like(s)
    u = np.clip((s - start) / fade_in, 0.0, 1.0)
    return np.sin(0.5 * np.pi * u) ** 2


class TrackIrregularity:
    """Per-rail lateral and vertical irregularities along the track, with slopes, for the wheel-rail element.

    Build it with :meth:`from_components` (track-wise: vertical, alignment, cross level, gauge), :meth:`from_rails`
    (per rail), :meth:`from_spectra` (synthesis), :meth:`from_csv` (measured file) or :meth:`smooth` (none), then add
    isolated defects with :meth:`with_defect`.  Sign convention: see the module docstring.

    Parameters
    ----------
    s : ndarray or None
        Uniform grid of arc lengths (m), at least 4 points, strictly increasing; None for no gridded part.
    rails : ndarray or None
        Rail displacements (m) on the grid, shape (len(s), 4), columns :data:`CHANNELS`.
    defects : iterable of (int, defect), optional
        Channel index and closed-form defect (an object with ``evaluate(s) -> (value, slope)``).
    outside : {"error", "zero"}, optional
        Evaluating the gridded part outside the grid raises ValueError ("error") or gives zero ("zero").
    """

    def __init__(self, s=None, rails=None, *, defects: Iterable = (), outside: str = "error") -> None:
        if outside not in ("error", "zero"):
            raise ValueError(f"outside: expected 'error' or 'zero', got {outside!r}")
        self.outside = outside
        self._set_defects(tuple(defects))
        if s is None:
            if rails is not None:
                raise ValueError("rails: given without the grid s")
            self.s = None
            self._coef = None
            return
        s = np.asarray(s, dtype=float)
        rails = np.asarray(rails, dtype=float)
        if s.ndim != 1 or s.size < 4:
            raise ValueError(f"s: expected a 1-D grid of at least 4 arc lengths in m, got shape {s.shape}")
        if rails.shape != (s.size, 4):
            raise ValueError(f"rails: expected shape ({s.size}, 4) matching s, got {rails.shape}")
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(rails))):
            raise ValueError("s, rails: expected finite values, found NaN or inf")
        ds = np.diff(s)
        if np.any(ds <= 0):
            first = int(np.argmax(ds <= 0)) + 1
            raise ValueError(f"s: expected strictly increasing arc lengths, first fault at index {first}")
        if np.max(np.abs(ds - ds.mean())) > 1e-6 * ds.mean():
            raise ValueError("s: expected a uniform grid (resample first; from_csv does this for measured files)")
        self.s = s
        self._s0 = float(s[0])
        self._ds = float(ds.mean())
        self._n = s.size
        self._rails = rails
        spline = CubicSpline(s, rails, axis=0, bc_type="not-a-knot")
        # One piecewise polynomial carrying the 4 values and their 4 slopes (power basis, shape (4, n-1, 8)): a single
        # compiled PPoly call evaluates everything; the per-call cost is then the numpy/scipy call overhead.
        c = spline.c
        dc = np.stack([np.zeros_like(c[0]), 3.0 * c[0], 2.0 * c[1], c[2]], axis=0)
        self._pp = PPoly(np.concatenate([c, dc], axis=2), s, extrapolate=True)
        self._coef = self._pp.c

    # ---------------------------------------------------------------- constructors
    @classmethod
    def smooth(cls) -> "TrackIrregularity":
        """No irregularity (defects may still be added)."""
        return cls()

    @classmethod
    def from_rails(cls, s, *, lateral_left=None, vertical_left=None, lateral_right=None, vertical_right=None,
                   outside: str = "error") -> "TrackIrregularity":
        """From per-rail displacements (m) on a uniform grid ``s`` (m); missing ones are zero."""
        s = np.asarray(s, dtype=float)
        cols = []
        for name, v in zip(CHANNELS, (lateral_left, vertical_left, lateral_right, vertical_right)):
            cols.append(_column(name, v, s))
        return cls(s, np.stack(cols, axis=1), outside=outside)

    @classmethod
    def from_components(cls, s, *, vertical=None, alignment=None, cross_level=None, gauge=None,
                        outside: str = "error") -> "TrackIrregularity":
        """From track-wise components (m) on a uniform grid ``s`` (m); missing ones are zero.

        Parameters
        ----------
        s : array_like
            Uniform grid of arc lengths (m).
        vertical, alignment, cross_level, gauge : array_like, optional
            Centreline level (z up), centreline alignment (y left), cross level (left minus right rail height) and
            gauge deviation (widening positive), all in m.
        outside : {"error", "zero"}, optional
            Behaviour outside the grid.
        """
        s = np.asarray(s, dtype=float)
        v = _column("vertical", vertical, s)
        a = _column("alignment", alignment, s)
        c = _column("cross_level", cross_level, s)
        g = _column("gauge", gauge, s)
        rails = np.stack([a + 0.5 * g, v + 0.5 * c, a - 0.5 * g, v - 0.5 * c], axis=1)
        return cls(s, rails, outside=outside)

    @classmethod
    def from_spectra(
        cls,
        length: float,
        spectra: str | Mapping[str, Spectrum] = "german_low",
        *,
        seed: int,
        wavelength_band: tuple[float, float] = (1.0, 100.0),
        spacing: float = 0.1,
        start: float = 0.0,
        fade_in: float = 0.0,
        components: Iterable[str] | None = None,
        outside: str = "error",
    ) -> "TrackIrregularity":
        """Synthesise random irregularities from PSDs (see :func:`synthesize`).

        Parameters
        ----------
        length : float
            Length of track to cover (m).
        spectra : str or mapping, optional
            A family name (``"german_low"``, ``"german_high"``, ``"fra_class1"``..``"fra_class6"``) or a mapping
            component -> :class:`Spectrum`.
        seed : int
            Random seed; each component draws from its own stream, so the same seed gives the same track.
        wavelength_band : (float, float), optional
            Shortest and longest wavelength (m).
        spacing : float, optional
            Grid spacing (m).
        start : float, optional
            Arc length of the first grid point (m).
        fade_in : float, optional
            Length (m) over which the irregularities rise smoothly from zero (raised cosine), so that a run starting
            in equilibrium on smooth track is not kicked at ``start``.
        components : iterable of str, optional
            Subset of the family's components to synthesise (default: all it has).
        outside : {"error", "zero"}, optional
            Behaviour outside the grid.
        """
        family = spectrum_family(spectra) if isinstance(spectra, str) else dict(spectra)
        for comp, spec in family.items():
            if comp not in COMPONENTS:
                raise ValueError(f"spectra: unknown component {comp!r}; expected some of {COMPONENTS}")
            if not isinstance(spec, Spectrum):
                raise ValueError(f"spectra[{comp!r}]: expected a Spectrum, got {type(spec).__name__}")
        wanted = list(family) if components is None else list(components)
        for comp in wanted:
            if comp not in family:
                raise ValueError(f"components: {comp!r} is not available in {sorted(family)}")
        if not (np.isfinite(fade_in) and fade_in >= 0):
            raise ValueError(f"fade_in: expected a non-negative length in m, got {fade_in!r}")
        values = {}
        s = None
        for comp in wanted:
            s, z = synthesize(family[comp], length, seed=seed, wavelength_band=wavelength_band, spacing=spacing,
                              start=start, stream=COMPONENTS.index(comp))
            values[comp] = z * _fade(s, start, fade_in)
        if s is None:
            raise ValueError("components: expected at least one component to synthesise")
        return cls.from_components(s, outside=outside, **values)

    @classmethod
    def from_csv(cls, path, *, outside: str = "error") -> "TrackIrregularity":
        """Read a measured irregularity file (see :func:`read_irregularity_csv`)."""
        s, kind, cols = read_irregularity_csv(path)
        if kind == "rails":
            return cls.from_rails(s, outside=outside, **cols)
        return cls.from_components(s, outside=outside, **cols)

    def with_defect(self, defect, rail: str = "both", direction: str = "vertical") -> "TrackIrregularity":
        """A copy with a closed-form defect added.

        Parameters
        ----------
        defect : Dimple, DippedWeld, DippedJoint, Corrugation or any object with ``evaluate(s) -> (value, slope)``
            The defect (m along the track; values in m).
        rail : {"left", "right", "both"}, optional
            Rail(s) carrying the defect.
        direction : {"vertical", "lateral"}, optional
            Displacement direction.
        """
        if not callable(getattr(defect, "evaluate", None)):
            raise ValueError(f"defect: expected an object with evaluate(s), got {type(defect).__name__}")
        if rail not in ("left", "right", "both"):
            raise ValueError(f"rail: expected 'left', 'right' or 'both', got {rail!r}")
        if direction not in ("vertical", "lateral"):
            raise ValueError(f"direction: expected 'vertical' or 'lateral', got {direction!r}")
        offset = 1 if direction == "vertical" else 0
        rails = ("left", "right") if rail == "both" else (rail,)
        added = tuple((_RAIL_INDEX[r][0] + offset, defect) for r in rails)
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        new._set_defects(self.defects + added)
        return new

    def _set_defects(self, defects: tuple) -> None:
        self.defects = defects
        extents = [_extent(d) for _, d in defects]
        self._defect_lo = np.array([e[0] for e in extents], dtype=float)
        self._defect_hi = np.array([e[1] for e in extents], dtype=float)
        self._tables = None  # the lookup tables of rail_offsets, built on its first call

    def _lookup_tables(self):
        """The packed tables of :func:`vtsim.track.rail_tables.rail_offsets_kernel` (built once), the defects
        without a finite extent (evaluated in closed form at each call), the kernel and its status of success."""
        from vtsim.track import rail_tables

        if self._coef is not None:
            grid_x = np.ascontiguousarray(self._pp.x, dtype=float)
            grid_c = np.ascontiguousarray(np.transpose(self._coef, (1, 0, 2)), dtype=float)
            grid_p = np.array([self._s0, float(self.s[-1]), 1.0 / self._ds, float(self.outside == "error")])
        else:
            grid_x = np.zeros(0)
            grid_c = np.zeros((0, 4, 8))
            grid_p = np.array([0.0, 0.0, 1.0, 0.0])
        rows_i, rows_f, coefs, unbounded = [], [], [], []
        offset = 0
        for (channel, defect), lo, hi in zip(self.defects, self._defect_lo, self._defect_hi):
            if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
                unbounded.append((channel, defect))
                continue
            first, h, coef = rail_tables.defect_table(defect, (lo, hi))
            rows_i.append((channel, coef.shape[0], offset))
            rows_f.append((first, h, hi))
            coefs.append(coef)
            offset += coef.shape[0]
        def_i = np.array(rows_i, dtype=np.int64).reshape(-1, 3)
        def_f = np.array(rows_f, dtype=float).reshape(-1, 3)
        def_c = np.ascontiguousarray(np.concatenate(coefs) if coefs else np.zeros((0, 4)))
        self._tables = ((grid_x, grid_c, grid_p, def_i, def_f, def_c), tuple(unbounded),
                        rail_tables.rail_offsets_kernel, rail_tables.OK)
        return self._tables

    # ---------------------------------------------------------------- evaluation
    def rails(self, s) -> tuple[np.ndarray, np.ndarray]:
        """All four rail channels and their slopes at arc lengths ``s`` (m).

        Returns
        -------
        values, slopes : ndarray, shape (4,) + shape of s
            Channels in the order :data:`CHANNELS` (lateral_left, vertical_left, lateral_right, vertical_right), in m
            and m/m.
        """
        s = np.asarray(s, dtype=float)
        flat = s.reshape(-1)
        if flat.size == 0:
            z = np.zeros((4,) + s.shape)
            return z, z.copy()
        # min/max propagate NaN, so these two reductions also do the finiteness check.
        s_min, s_max = float(flat.min()), float(flat.max())
        if not (np.isfinite(s_min) and np.isfinite(s_max)):
            raise ValueError(f"s: expected finite arc lengths in m, got {flat[~np.isfinite(flat)][0]!r}")
        if self._coef is not None:
            any_outside = s_min < self._s0 - 1e-9 * self._ds or s_max > self.s[-1] + 1e-9 * self._ds
            if any_outside and self.outside == "error":
                bad = s_min if s_min < self._s0 else s_max
                raise ValueError(
                    f"s: arc length {bad:.6g} m outside the irregularity grid [{self._s0:.6g}, "
                    f"{self.s[-1]:.6g}] m (build with outside='zero' to treat it as smooth track there)"
                )
            out = self._pp(flat).T
            if any_outside:
                out[:, (flat < self._s0) | (flat > self.s[-1])] = 0.0
            values, slopes = out[:4], out[4:]
        else:
            values = np.zeros((4, flat.size))
            slopes = np.zeros((4, flat.size))
        if self.defects:
            # Only the defects whose extent overlaps the queried span are evaluated.
            hit = (self._defect_lo <= s_max) & (self._defect_hi >= s_min)
            if hit.any():
                values, slopes = values.copy(), slopes.copy()
                for k in np.flatnonzero(hit):
                    channel, defect = self.defects[k]
                    v, d = defect.evaluate(flat)
                    values[channel] += v
                    slopes[channel] += d
        shape = (4,) + s.shape
        return values.reshape(shape), slopes.reshape(shape)

    def left_rail(self, s) -> RailIrregularity:
        """Lateral and vertical displacement (m) of the left rail and their slopes at ``s`` (m)."""
        v, d = self.rails(s)
        return RailIrregularity(v[0], v[1], d[0], d[1])

    def right_rail(self, s) -> RailIrregularity:
        """Lateral and vertical displacement (m) of the right rail and their slopes at ``s`` (m)."""
        v, d = self.rails(s)
        return RailIrregularity(v[2], v[3], d[2], d[3])

    def rail_offsets(self, s, side) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Offsets of the rail under each wheel: the interface of :class:`vtsim.engine.wheel_rail.WheelRailElement`.

        One compiled lookup in tables precomputed on the first call (module docstring): the gridded part is its
        spline evaluated exactly, each defect is interpolated from its cubic Hermite table (relative error about
        2.5e-5 of its amplitude, :mod:`vtsim.track.rail_tables`). Outside the grid as :meth:`rails`.

        Parameters
        ----------
        s : array_like, shape (n,)
            Arc length of each wheel (m).
        side : array_like, shape (n,)
            +1 for a left wheel (left rail), -1 for a right wheel.

        Returns
        -------
        dy, dz, dy_ds, dz_ds : ndarray, shape (n,)
            Lateral (left positive) and vertical (up) rail displacement (m) and their slopes along the track (m/m).
        """
        # called at every force evaluation with the wheels' arrays: conversions only where needed
        if type(s) is not np.ndarray or s.dtype != np.float64:
            s = np.asarray(s, dtype=float)
        if type(side) is not np.ndarray or side.dtype.kind not in "iuf":
            side = np.asarray(side, dtype=float)
        if side.shape != s.shape:
            raise ValueError(f"side: expected shape {s.shape} matching s, got {side.shape}")
        tables, unbounded, lookup, ok = self._tables or self._lookup_tables()
        if s.ndim == 1 and s.flags.c_contiguous and side.flags.c_contiguous:
            flat, flat_side = s, side
        else:
            flat = np.ascontiguousarray(s.reshape(-1))
            flat_side = np.ascontiguousarray(side.reshape(-1))
        out = np.empty((4, flat.size))
        if lookup(flat, flat_side, *tables, out) != ok:
            self.rails(s)  # raises the error of the exact evaluation, naming the arc length
            raise RuntimeError("rail_offsets: the lookup refused an arc length that rails() accepts")
        if unbounded:
            left = flat_side > 0
            for channel, defect in unbounded:
                rail = 0 if channel < 2 else 2
                on_rail = left if rail == 0 else ~left
                v, d = (np.broadcast_to(np.asarray(a, dtype=float), flat.shape) for a in defect.evaluate(flat))
                row = channel - rail
                out[row] += np.where(on_rail, v, 0.0)
                out[row + 2] += np.where(on_rail, d, 0.0)
        if s.ndim == 1:
            return out[0], out[1], out[2], out[3]
        return tuple(out[k].reshape(s.shape) for k in range(4))

    def components(self, s) -> dict[str, np.ndarray]:
        """Track-wise components (m) at ``s`` (m): vertical, alignment, cross_level, gauge (inverse decomposition)."""
        v, _ = self.rails(s)
        return {
            "vertical": 0.5 * (v[1] + v[3]),
            "alignment": 0.5 * (v[0] + v[2]),
            "cross_level": v[1] - v[3],
            "gauge": v[0] - v[2],
        }

    def __repr__(self) -> str:
        grid = "none" if self.s is None else f"{self._s0:g}..{self.s[-1]:g} m step {self._ds:g} m"
        return f"TrackIrregularity(grid={grid}, defects={len(self.defects)})"


def build_irregularity(
    items: Iterable,
    length: float,
    *,
    start: float = 0.0,
    spacing: float = 0.1,
    fade_in: float = 0.0,
    outside: str = "zero",
) -> TrackIrregularity:
    """Build a :class:`TrackIrregularity` from the scenario's irregularity entries (``vtsim.params`` objects).

    Each entry is read by its attributes (``kind`` first), as the schemas of ``vtsim.params.schemas_track`` define
    them:

    * ``kind = "psd"``: ``spectrum`` ("german_low", "german_high" or "fra" with ``fra_class``), ``seed``,
      ``wavelength_min``, ``wavelength_max`` (m); synthesised over ``[start, start + length]``.
    * ``kind = "file"``: ``path`` of a measured CSV (see :func:`read_irregularity_csv`).
    * ``kind = "defect"``: ``shape`` ("dimple" or "dipped_weld", both raised-cosine dips; "dipped_joint" with
      ``total_angle`` for the angled form), ``position``, ``depth``, ``length`` (m), ``rail``.
    * ``kind = "corrugation"``: ``wavelength``, ``amplitude``, ``start``, ``end`` (m), ``rail``, optional ``taper``
      (m; default the smaller of 5 wavelengths and half the corrugated length).

    At most one gridded source (psd or file) is allowed.

    Parameters
    ----------
    items : iterable
        The entries (possibly empty: smooth track).
    length : float
        Length of track to synthesise (m).
    start : float, optional
        Arc length where synthesis starts (m).
    spacing : float, optional
        Grid spacing of the synthesis (m).
    fade_in : float, optional
        Raised-cosine fade-in of the synthesised part (m).
    outside : {"error", "zero"}, optional
        Outside the gridded part the track is smooth ("zero", default) or evaluation fails ("error").
    """
    items = list(items)
    gridded = [it for it in items if getattr(it, "kind", None) in ("psd", "file")]
    if len(gridded) > 1:
        raise ValueError(
            f"irregularities: at most one 'psd' or 'file' entry is supported, got {[g.kind for g in gridded]}"
        )
    irr = TrackIrregularity.smooth()
    for it in gridded:
        if it.kind == "psd":
            family = f"fra_class{it.fra_class}" if it.spectrum == "fra" else it.spectrum
            irr = TrackIrregularity.from_spectra(
                length, family, seed=it.seed, wavelength_band=(it.wavelength_min, it.wavelength_max),
                spacing=spacing, start=start, fade_in=fade_in, outside=outside,
            )
        else:
            irr = TrackIrregularity.from_csv(it.path, outside=outside)
    for it in items:
        kind = getattr(it, "kind", None)
        if kind in ("psd", "file"):
            continue
        if kind == "defect":
            shape = getattr(it, "shape", None)
            if shape == "dimple":
                defect = Dimple(it.position, it.length, it.depth)
            elif shape == "dipped_weld":
                defect = DippedWeld(it.position, it.length, it.depth)
            elif shape == "dipped_joint":
                defect = DippedJoint(it.position, it.length, it.total_angle)
            else:
                raise ValueError(
                    f"irregularities: defect shape {shape!r} not known; expected 'dimple', 'dipped_weld' or "
                    "'dipped_joint'"
                )
        elif kind == "corrugation":
            taper = getattr(it, "taper", None)
            if taper is None:
                taper = min(5.0 * it.wavelength, 0.5 * (it.end - it.start))
            defect = Corrugation(it.start, it.end, it.wavelength, it.amplitude, taper)
        else:
            raise ValueError(
                f"irregularities: entry kind {kind!r} not known; expected 'psd', 'file', 'defect' or 'corrugation'"
            )
        irr = irr.with_defect(defect, rail=getattr(it, "rail", "both"), direction="vertical")
    return irr


def _extent(defect) -> tuple[float, float]:
    """Arc-length span outside which a defect is zero; (-inf, inf) when the object does not say."""
    ext = getattr(defect, "extent", None)
    if ext is None:
        return (-np.inf, np.inf)
    lo, hi = ext
    return float(lo), float(hi)


def _column(name: str, values, s: np.ndarray) -> np.ndarray:
    if values is None:
        return np.zeros(s.shape)
    arr = np.asarray(values, dtype=float)
    if arr.shape != s.shape:
        raise ValueError(f"{name}: expected shape {s.shape} matching s, got {arr.shape}")
    return arr


def _parse_header_field(field: str, path, lineno: int) -> tuple[str, float]:
    text = field.strip()
    if "[" in text:
        if not text.endswith("]"):
            raise ValueError(f"{path}, line {lineno}: column {text!r}: expected 'name [unit]'")
        name, unit = text[:-1].split("[", 1)
        name, unit = name.strip().lower(), unit.strip()
    else:
        raise ValueError(
            f"{path}, line {lineno}: column {text!r} has no unit; write it as e.g. 'vertical_left [mm]'"
        )
    if unit not in _LENGTH_UNITS:
        raise ValueError(
            f"{path}, line {lineno}: column {name!r}: unit {unit!r} not understood; expected one of "
            f"{sorted(_LENGTH_UNITS)}"
        )
    return name, _LENGTH_UNITS[unit]


def read_irregularity_csv(path) -> tuple[np.ndarray, str, dict[str, np.ndarray]]:
    """Read a measured irregularity file: CSV with a header naming columns and units.

    Format: lines starting with ``#`` and blank lines are ignored; the first other line is the header, e.g.
    ``s [m], vertical_left [mm], vertical_right [mm], lateral_left [mm], lateral_right [mm]`` (per rail) or
    ``s [m], vertical [mm], alignment [mm], cross_level [mm], gauge [mm]`` (track-wise; ``level`` and ``lateral`` are
    accepted for vertical and alignment).  Units: m, cm, mm, um (or µm), km.  The position column (``s``,
    ``position``, ``distance`` or ``x``) must come first and increase strictly; missing components are zero.  A
    non-uniform position column is resampled by a cubic spline onto a uniform grid of the median spacing.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    s : ndarray
        Uniform grid (m).
    kind : {"rails", "components"}
        Which decomposition the file uses.
    columns : dict
        Keyword arguments for :meth:`TrackIrregularity.from_rails` or :meth:`TrackIrregularity.from_components`
        (values in m).

    Raises
    ------
    ValueError
        Naming the file and line: missing or bad header, unknown column or unit, a row with the wrong number of
        fields or a non-number, a position that does not increase, mixed per-rail and track-wise columns.
    """
    path = os.fspath(path)
    header = None
    rows: list[list[float]] = []
    linenos: list[int] = []
    with open(path, encoding="utf-8") as fh:
        for lineno, line in enumerate(fh, start=1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            fields = [f.strip() for f in text.split(",")]
            if header is None:
                header = [_parse_header_field(f, path, lineno) for f in fields]
                header_line = lineno
                continue
            if len(fields) != len(header):
                raise ValueError(
                    f"{path}, line {lineno}: expected {len(header)} comma-separated values, got {len(fields)}"
                )
            try:
                row = [float(f) for f in fields]
            except ValueError:
                bad = next(f for f in fields if not _is_float(f))
                raise ValueError(f"{path}, line {lineno}: {bad!r} is not a number") from None
            if not all(np.isfinite(row)):
                raise ValueError(f"{path}, line {lineno}: non-finite value in {fields!r}")
            rows.append(row)
            linenos.append(lineno)
    if header is None:
        raise ValueError(f"{path}: no header line found (expected e.g. 's [m], vertical_left [mm]')")
    if len(rows) < 4:
        raise ValueError(f"{path}: expected at least 4 data rows, got {len(rows)}")
    names = [h[0] for h in header]
    if names[0] not in _POSITION_NAMES:
        raise ValueError(
            f"{path}, line {header_line}: first column {names[0]!r} must be the position, one of {_POSITION_NAMES}"
        )
    data = np.array(rows) * np.array([h[1] for h in header])
    s = data[:, 0]
    ds = np.diff(s)
    if np.any(ds <= 0):
        j = int(np.argmax(ds <= 0)) + 1
        raise ValueError(
            f"{path}, line {linenos[j]}: position {s[j]:.6g} m does not increase (previous {s[j - 1]:.6g} m)"
        )
    rail_cols, track_cols = {}, {}
    for k, name in enumerate(names[1:], start=1):
        if name in _RAIL_NAMES:
            key = CHANNELS[_RAIL_NAMES[name]]
            target = rail_cols
        elif name in _TRACK_NAMES:
            key = _TRACK_NAMES[name]
            target = track_cols
        else:
            raise ValueError(
                f"{path}, line {header_line}: unknown column {name!r}; expected per-rail "
                f"{sorted(set(_RAIL_NAMES))} or track-wise {sorted(set(_TRACK_NAMES))}"
            )
        if key in target:
            raise ValueError(f"{path}, line {header_line}: column {name!r} duplicates {key!r}")
        target[key] = data[:, k]
    if rail_cols and track_cols:
        raise ValueError(
            f"{path}, line {header_line}: mixes per-rail columns {sorted(rail_cols)} with track-wise columns "
            f"{sorted(track_cols)}; use one decomposition"
        )
    if not (rail_cols or track_cols):
        raise ValueError(f"{path}, line {header_line}: no irregularity column after the position")
    cols = rail_cols or track_cols
    step = float(np.median(ds))
    if np.max(np.abs(ds - step)) > 1e-6 * step:
        n = int(round((s[-1] - s[0]) / step)) + 1
        grid = s[0] + step * np.arange(n)
        grid = grid[grid <= s[-1] + 1e-9 * step]
        cols = {k: CubicSpline(s, v)(grid) for k, v in cols.items()}
        s = grid
    return s, ("rails" if rail_cols else "components"), cols


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
