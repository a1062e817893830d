"""Precomputed tables of the rail irregularities for the engine's per-evaluation lookup (one compiled call).

:meth:`vtsim.track.irregularity.TrackIrregularity.rail_offsets` runs at every force evaluation for the wheels'
arc lengths. Instead of scipy's piecewise polynomial and the defect objects, it reads two kinds of table here:

* the gridded (random or measured) irregularity: its own cubic spline, the coefficients of values and slopes on its
  own uniform grid (the spline is evaluated exactly, the same numbers as the piecewise polynomial);
* each closed-form defect: a cubic Hermite interpolant (values and slopes at the nodes) on a uniform grid over the
  defect's extent with the spacing :func:`defect_spacing` (a twentieth of its shortest feature). For a raised-cosine
  dip or a sinusoid of wavelength ``L`` this spacing bounds the interpolation error by ``(2 pi / 20)^4 / 384 = 2.5e-5``
  of the amplitude (the error bound of cubic Hermite interpolation, ``h^4 max|f''''| / 384``; de Boor, *A Practical
  Guide to Splines*, 1978, ch. IV); the kinks of a dipped joint fall on nodes, where each interval takes the slopes of
  its own side, so the ramps are reproduced exactly.

Each defect keeps its own grid rather than sharing one with the gridded part: a dimple of a few centimetres on a
random track of kilometres would need millions of nodes at the dimple's spacing.
"""
from __future__ import annotations

import math

import numpy as np

from vtsim._jit import kernel

#: Nodes per shortest feature of a defect (its length, the corrugation wavelength or its taper).
NODES_PER_FEATURE = 20

#: Status of :func:`rail_offsets_kernel`: all queries fine.
OK = -1


def defect_spacing(defect, extent) -> float:
    """Node spacing (m) of a defect's table: a twentieth of its shortest feature.

    The feature lengths are the defect's ``wavelength`` and ``taper`` when it has them (a corrugation), its
    ``length`` (dimples, dipped welds and joints) and otherwise the width of its extent.
    """
    lo, hi = extent
    features = [hi - lo]
    for name in ("length", "wavelength", "taper"):
        value = getattr(defect, name, None)
        if value is not None and np.isfinite(value) and value > 0:
            features.append(float(value))
    return min(features) / NODES_PER_FEATURE


def defect_table(defect, extent) -> tuple[float, float, np.ndarray]:
    """Cubic Hermite table of one defect over its extent.

    Returns
    -------
    lo : float
        First node (m).
    h : float
        Node spacing (m).
    coef : ndarray, shape (n, 4)
        Per interval ``[a0, a1, a2, a3]`` of ``value = a0 + a1 x + a2 x^2 + a3 x^3`` (m), ``x`` from the interval's
        left node (m).
    """
    lo, hi = float(extent[0]), float(extent[1])
    n = max(1, int(math.ceil((hi - lo) / defect_spacing(defect, extent) - 1e-9)))
    h = (hi - lo) / n
    nodes = lo + h * np.arange(n + 1)
    # one-sided values and slopes (a millionth of the spacing inside each interval, the values carried back to the
    # node with the slope): at a kink each interval takes the slope of its own side, a ramp is reproduced exactly
    eps = 1e-6 * h
    y0, m0 = (np.asarray(a, dtype=float) for a in defect.evaluate(nodes[:-1] + eps))
    y1, m1 = (np.asarray(a, dtype=float) for a in defect.evaluate(nodes[1:] - eps))
    y0 = y0 - eps * m0
    y1 = y1 + eps * m1
    # the Hermite cubic through (0, y0, m0) and (h, y1, m1), in powers of x
    secant = (y1 - y0) / h
    coef = np.empty((n, 4))
    coef[:, 0] = y0
    coef[:, 1] = m0
    coef[:, 2] = (3.0 * secant - 2.0 * m0 - m1) / h
    coef[:, 3] = (m0 + m1 - 2.0 * secant) / (h * h)
    return lo, h, coef


@kernel
def rail_offsets_kernel(s, side, grid_x, grid_c, grid_p, def_i, def_f, def_c, out):
    """Offsets of the rail under each wheel into ``out`` (4, n): dy, dz (m), d(dy)/ds, d(dz)/ds (m/m).

    Parameters
    ----------
    s, side : ndarray, shape (n,)
        Arc lengths (m) and sides (> 0 left rail, otherwise right).
    grid_x : ndarray, shape (g,)
        Breakpoints of the gridded part (m); g = 0 for none.
    grid_c : ndarray, shape (g - 1, 4, 8)
        Its cubic coefficients (power basis from the left breakpoint, highest power first) of the 4 channels and
        their 4 slopes.
    grid_p : ndarray, shape (4,)
        First and last breakpoint (m), inverse spacing (1/m), and 1.0 when arc lengths outside the grid are errors.
    def_i : ndarray, shape (d, 3)
        Per defect table: channel (0..3), number of intervals, offset of its first row in ``def_c``.
    def_f : ndarray, shape (d, 3)
        First node, spacing and last node (m).
    def_c : ndarray, shape (rows, 4)
        Hermite coefficients of all defect tables (:func:`defect_table`).

    Returns
    -------
    int
        :data:`OK`, or the index of the first arc length that is not finite or (when asked) outside the grid.
    """
    n = s.shape[0]
    ng = grid_x.shape[0]
    s0, s1, inv_ds = grid_p[0], grid_p[1], grid_p[2]
    tol = 1e-9 / inv_ds if ng > 0 else 0.0
    for k in range(n):
        x = s[k]
        if not math.isfinite(x):
            return k
        lat = 0 if side[k] > 0 else 2
        dy = 0.0
        dz = 0.0
        dy_ds = 0.0
        dz_ds = 0.0
        if ng > 0:
            if x < s0 - tol or x > s1 + tol:
                if grid_p[3] > 0.0:
                    return k
            else:
                i = int((x - s0) * inv_ds)
                if i > ng - 2:
                    i = ng - 2
                # the breakpoints are uniform only to round-off: the interval is the one with x_i <= x < x_i+1
                if i > 0 and x < grid_x[i]:
                    i -= 1
                elif i < ng - 2 and x >= grid_x[i + 1]:
                    i += 1
                d = x - grid_x[i]
                c = grid_c[i]
                dy = ((c[0, lat] * d + c[1, lat]) * d + c[2, lat]) * d + c[3, lat]
                dz = ((c[0, lat + 1] * d + c[1, lat + 1]) * d + c[2, lat + 1]) * d + c[3, lat + 1]
                dy_ds = ((c[0, lat + 4] * d + c[1, lat + 4]) * d + c[2, lat + 4]) * d + c[3, lat + 4]
                dz_ds = ((c[0, lat + 5] * d + c[1, lat + 5]) * d + c[2, lat + 5]) * d + c[3, lat + 5]
        for j in range(def_i.shape[0]):
            ch = def_i[j, 0]
            if ch != lat and ch != lat + 1:
                continue
            lo, h, hi = def_f[j, 0], def_f[j, 1], def_f[j, 2]
            if x < lo or x > hi:
                continue
            i = int((x - lo) / h)
            m = def_i[j, 1]
            if i > m - 1:
                i = m - 1
            d = x - (lo + i * h)
            a = def_c[def_i[j, 2] + i]
            value = a[0] + d * (a[1] + d * (a[2] + d * a[3]))
            slope = a[1] + d * (2.0 * a[2] + d * 3.0 * a[3])
            if ch == lat:
                dy += value
                dy_ds += slope
            else:
                dz += value
                dz_ds += slope
        out[0, k] = dy
        out[1, k] = dz
        out[2, k] = dy_ds
        out[3, k] = dz_ds
    return OK
