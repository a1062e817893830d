"""Non-elliptic normal contact: Kik-Piotrowski and MKP-YAW, on strips (compiled per-patch kernels).

Kik & Piotrowski (2008), "A fast, approximate method to calculate normal load at contact between wheel and rail
and creep forces during rolling", 2nd TrVS; Piotrowski & Kik (2008), Vehicle System Dynamics 46:

* virtual penetration ``delta0 = epsilon delta`` (``epsilon = 0.55``) defines the patch: interpenetration of each
  strip ``g(y) = delta0 - h(y) > 0`` and front edge ``x_f(y) = sqrt(2 R(y) g(y))`` (``R - z ~ R``, the wheel
  radius at the strip); in an inclined contact plane (flange) the longitudinal gap curvature is
  ``A(y) = cos(gamma)/(2R)``, so ``x_f = sqrt(g/A(y))`` is used with ``A`` from ``strip_curvature_x`` or from
  the contact-point ``curvature_x`` (see :func:`_longitudinal_curvature`);
* pressure semi-elliptic along each strip, ``p(x, y) = C sqrt(x_f(y)^2 - x^2)``; ``C`` from the condition that the
  elastic approach at the initial contact point equals ``delta`` (two equal half-spaces):
  ``N = [pi E delta / (2 (1 - nu^2))] (iint sqrt(x_f^2 - x^2)) / (iint sqrt(x_f^2 - x^2)/sqrt(x^2 + y^2))``.

MKP-YAW (Yang et al. 2022, eqs. 9-13, after Ma et al.): strip centres shifted by the yaw-induced offset ``x0(y)``
(eqs. 7, 9-10: leading and rear edges ``x0 +- a(y)``), and the approach condition imposed on every strip at
its centre ``(x0(y), y)`` with the actual separation ``delta - z(y)`` (eqs. 11-12)::

    p(x, y) = pi E (delta - z(y)) / (2 (1 - nu^2) I(y)) sqrt(a(y)^2 - (x - x0(y))^2)
    I(y) = iint sqrt(a(eta)^2 - s^2) / sqrt((s + x0(eta) - x0(y))^2 + (eta - y)^2) ds d eta
    N = pi^2 E / (4 (1 - nu^2)) int a(y)^2 (delta - z(y)) / I(y) dy                       (eq. 13)

The input strips (``strip_y``, ``strip_gap``, ``strip_x0``, ``strip_radius`` from the geometry module) are
resampled onto ``ny`` uniform strips spanning the contact width (the outermost zero crossings of ``g``, found by
linear interpolation), so the resolution follows the patch, not the geometry grid. The singular influence
integrals are evaluated per cell with the exact integral of ``1/r`` over the cell rectangle and the cell average
of the (smooth) square-root factor. The equivalent ellipse for the patch-level kernels follows Kik & Piotrowski
(area ``S``, length ``L``, width ``W``): ``a = sqrt(S/pi) sqrt(L/W)``, ``b = sqrt(S/pi) sqrt(W/L)``.
"""
from __future__ import annotations

import math

import numpy as np

from vtsim._jit import kernel
from vtsim.contact.material import Material
from vtsim.contact.normal import NormalSolution, grid_constants
from vtsim.contact.numeric import sqrt_antiderivative

EPSILON = 0.55  # Piotrowski & Kik (2008)


# fdlibm's e_log.c (Sun Microsystems 1993): log(1 + f) = f - hfsq + s (hfsq + R(s^2)), s = f / (2 + f)
_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10
_LG1, _LG2, _LG3, _LG4 = 6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01, \
    2.222219843214978396e-01
_LG5, _LG6, _LG7 = 1.818357216161805012e-01, 1.531383769920937332e-01, 1.479819860511658591e-01


@kernel
def log_vec(x, n, bits_tmp, k_tmp):
    """Natural logarithm of ``x[:n]`` in place (positive, normal, finite values), < 1 ulp.

    fdlibm's ``__ieee754_log`` without its special cases, written as two branch-free loops that the compiler
    vectorises (the system ``log`` is one call per value; the MKP-YAW influence integrals take ~25 000 a patch).
    ``bits_tmp`` (int64) and ``k_tmp`` (float) are work arrays of at least ``n`` and ``2 n`` entries.
    """
    xb = x.view(np.uint64)
    bt = bits_tmp.view(np.uint64)
    for i in range(n):
        v = xb[i]
        hx = v >> np.uint64(32)
        kk = np.int64(hx >> np.uint64(20)) - 1023
        hx = hx & np.uint64(0x000fffff)
        j = (hx + np.uint64(0x95f64)) & np.uint64(0x100000)
        kk = kk + np.int64(j >> np.uint64(20))
        # mantissa scaled into [sqrt(2)/2, sqrt(2)); the low word is kept
        bt[i] = ((hx | (j ^ np.uint64(0x3ff00000))) << np.uint64(32)) | (v & np.uint64(0xffffffff))
        hx = np.int64(hx)
        k_tmp[i] = float(kk)
        k_tmp[n + i] = 1.0 if ((hx - 0x6147a) | (0x6b851 - hx)) > 0 else 0.0
    m = bits_tmp.view(np.float64)
    for i in range(n):
        dk = k_tmp[i]
        f = m[i] - 1.0
        s = f / (2.0 + f)
        z = s * s
        w = z * z
        t1 = w * (_LG2 + w * (_LG4 + w * _LG6))
        t2 = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7)))
        R = t2 + t1
        hfsq = 0.5 * f * f
        r1 = dk * _LN2_HI - ((hfsq - (s * (hfsq + R) + dk * _LN2_LO)) - f)
        r2 = dk * _LN2_HI - ((s * (f - R) - dk * _LN2_LO) - f)
        x[i] = r1 if k_tmp[n + i] > 0.0 else r2


@kernel
def _strip_interp(yq, sy, fp, m):
    """Linear interpolation of ``fp`` over the increasing ``sy[:m]`` at ``yq``, clamped to the end intervals'
    values (``t`` clipped to [0, 1])."""
    c = 0
    for k in range(m):
        if sy[k] <= yq:
            c += 1
    i = min(max(c - 1, 0), m - 2)
    x0 = sy[i]
    w = min(max((yq - x0) / (sy[i + 1] - x0), 0.0), 1.0)
    return fp[i] + w * (fp[i + 1] - fp[i])


@kernel
def sqrt_antiderivative(t):
    """Integral of sqrt(1 - s^2) from 0 to t (as :func:`vtsim.contact.normal.sqrt_antiderivative`)."""
    t = min(max(t, -1.0), 1.0)
    return 0.5 * (t * math.sqrt(1.0 - t * t) + math.asin(t))


#: Cells of a source strip whose centre lies farther than ``FAR_FIELD`` cell sizes (the larger of the cell's length
#: and the strip width) from the target take the cell average of ``1/r`` from its Taylor expansion to fourth order
#: instead of the exact integral (see :func:`strip_influence`); the cells nearer than that, which carry the singular
#: part, stay exact. The expansion's error per cell is about ``(h/r)^6 / 448`` of the cell's integral: below 2e-4 at
#: the boundary. Measured against the exact integral of every cell, the influence sums of a patch differ by less than
#: 1e-5 of their value, and the normal forces of the contact benchmark's patches by 3e-6 (the second-order rule with
#: the boundary at 3 cell sizes: 7e-6, in more time; ``tests/test_contact_nonhertz.py``).
FAR_FIELD = 1.5


@kernel
def _near_cells(xe_j0, dxj, dy, Yc, x0i, nx):
    """The first and last cell (``c_lo``, ``c_hi``; ``c_lo > c_hi`` for none) of a source strip whose centre lies
    within ``FAR_FIELD`` cell sizes of the target: the centre of cell ``c`` is ``xe_j0 + (c + 1/2) dxj``, at the
    lateral offset ``Yc`` from the target at ``x0i``."""
    R = FAR_FIELD * max(dxj, dy)
    r2 = R * R - Yc * Yc
    if not r2 > 0.0:
        return 0, -1
    half = math.sqrt(r2)
    lo = math.floor((x0i - half - xe_j0) / dxj - 0.5) + 1
    hi = math.ceil((x0i + half - xe_j0) / dxj - 0.5) - 1
    return max(lo, 0), min(hi, nx - 1)


@kernel
def strip_influence(n_target, y_t, x0_t, y, dy, xe, weight, a_j, work, bits_tmp, k_tmp, I):
    """Influence sums ``I_i = sum_j sum_e W_ije weight_je``.

    Influence sums of the strip normal models (module docstring): ``W`` is the integral of ``1/r`` over the cell
    rectangle between the edges ``e``, ``e + 1`` of source strip ``j`` (``xe (ny, nx + 1)``, equally spaced, lateral
    extent ``y_j +- dy/2``) seen from target ``i`` at ``(x0_t, y_t)``.

    * Cells near the target (centre within :data:`FAR_FIELD` cell sizes) take the exact integral: the difference
      over the cell edges of ``Q(X, Yt) - Q(X, Yb)``, with the signed quadrant integral
      ``Q(X, Y) = sgn X sgn Y H(|X|, |Y|)``, ``H(u, v) = u asinh(v/u) + v asinh(u/v)``. With ``r = sqrt(u^2 + v^2)``,
      ``asinh(v/u) = log(v + r) - log u``, so for the strips on one side of the target (``Yt``, ``Yb`` of one sign)
      ``H(u, vt) - H(u, vb) = u log((vt + rt)/(vb + rb)) + vt (log(u + rt) - log vt) - vb (log(u + rb) - log vb)``:
      three logarithms per cell edge instead of four inverse hyperbolic sines, all through :func:`log_vec` in one
      vectorised pass.
    * The other cells, where ``1/r`` is smooth, take the cell average of the Taylor expansion of ``1/r`` about the
      cell centre to fourth order: for a cell ``h x k`` of area ``A`` whose centre is at ``(X, Y)`` from the target,
      ``W = A (f + (h^2 f_xx + k^2 f_yy)/24 + (h^4 f_xxxx + k^4 f_yyyy)/1920 + h^2 k^2 f_xxyy/576)`` with
      ``f = 1/r``, ``f_xx = (2 X^2 - Y^2)/r^5``, ``f_xxxx = (24 X^4 - 72 X^2 Y^2 + 9 Y^4)/r^9``,
      ``f_xxyy = (81 X^2 Y^2 - 12 X^4 - 12 Y^4)/r^9`` (and ``f_yy``, ``f_yyyy`` with X and Y exchanged); the
      averages of ``u^2``, ``u^4`` and ``u^2 v^2`` over the cell are ``h^2/12``, ``h^4/80`` and ``h^2 k^2/144``.
      These terms are evaluated in single precision, in coordinates scaled by the patch width (so that ``1/r^9``
      stays far from float32's range), and summed in double precision. Every term is positive, so the sum carries
      the terms' relative rounding of about 6e-8 (measured on the contact patches of a curving run: 7e-8 on the
      influence sums), well below the expansion's own error (see :data:`FAR_FIELD`); at half the width of a
      double, a vector instruction takes twice the cells, and the square root and division, which bound this loop,
      cost less per value.

    Sources without length (``a_j = 0``, zero weight) are skipped.
    """
    ny, ne = xe.shape
    nx = ne - 1
    nc = ny * nx
    # The cells' constants of the far-field expansion (single precision, lengths in units of the patch width),
    # flat over all strips, so that the loop over the cells of a target vectorises in one run of ny nx values. A
    # source without length gets zero weight, so its cells add 0.
    f32 = np.float32
    cx = np.empty(nc, dtype=f32)
    cy = np.empty(nc, dtype=f32)
    ch2 = np.empty(nc, dtype=f32)
    cw = np.empty(nc, dtype=f32)
    terms = np.empty(nc, dtype=f32)
    scale = 1.0 / (ny * dy) if dy > 0 else 1.0
    dx_max = 0.0
    for j in range(ny):
        dxj = (xe[j, nx] - xe[j, 0]) / nx
        live = a_j[j] > 0
        if live:
            dx_max = max(dx_max, dxj)
        for c in range(nx):
            cx[j * nx + c] = (xe[j, 0] + (c + 0.5) * dxj) * scale
            cy[j * nx + c] = y[j] * scale
            ch2[j * nx + c] = (dxj * scale) ** 2
            cw[j * nx + c] = weight[j, c] * (dxj * dy) if live else 0.0
    # no strip farther than this from a target laterally holds a near cell (see _near_cells): the other strips
    # are passed over without the search for near cells
    R_max = FAR_FIELD * max(dx_max, dy)
    n = 0
    # pass 1: the logarithms' arguments of the near cells' edges; the pairs of a target and a source strip with
    # near cells listed for pass 2 (source strip, first and last near cell), target by target
    pairs = np.empty((n_target * ny, 3), dtype=np.int64)
    first_pair = np.empty(n_target + 1, dtype=np.int64)
    n_pairs = 0
    for i in range(n_target):
        x0i = x0_t[i]
        first_pair[i] = n_pairs
        for j in range(ny):
            if not a_j[j] > 0 or not abs(y[j] - y_t[i]) < R_max:
                continue
            dxj = (xe[j, nx] - xe[j, 0]) / nx
            c_lo, c_hi = _near_cells(xe[j, 0], dxj, dy, y[j] - y_t[i], x0i, nx)
            if c_lo > c_hi:
                continue
            pairs[n_pairs, 0] = j
            pairs[n_pairs, 1] = c_lo
            pairs[n_pairs, 2] = c_hi
            n_pairs += 1
            m = c_hi - c_lo + 2  # edges c_lo .. c_hi + 1
            Yt = y[j] - y_t[i] + 0.5 * dy
            Yb = Yt - dy
            vt = abs(Yt)
            vb = abs(Yb)
            one_side = (Yt > 0 and Yb > 0) or (Yt < 0 and Yb < 0)
            xr = xe[j]
            # blocks of m values each (contiguous along the edges, so that the loops vectorise)
            if one_side:
                w0 = work[n:n + m]
                w1 = work[n + m:n + 2 * m]
                w2 = work[n + 2 * m:n + 3 * m]
                vt2 = vt * vt
                vb2 = vb * vb
                for k in range(m):
                    u = abs(xr[c_lo + k] - x0i)
                    uu = u * u
                    rt = math.sqrt(uu + vt2)
                    rb = math.sqrt(uu + vb2)
                    w0[k] = (vt + rt) / (vb + rb)
                    w1[k] = u + rt
                    w2[k] = u + rb
                n += 3 * m
            else:
                for k in range(m):
                    u = abs(xr[c_lo + k] - x0i)
                    rt = math.sqrt(u * u + vt * vt)
                    rb = math.sqrt(u * u + vb * vb)
                    work[n + k] = u if u > 0 else 1.0
                    work[n + m + k] = vt + rt
                    work[n + 2 * m + k] = u + rt
                    work[n + 3 * m + k] = vb + rb
                    work[n + 4 * m + k] = u + rb
                n += 5 * m
            work[n] = vt if vt > 0 else 1.0
            work[n + 1] = vb if vb > 0 else 1.0
            n += 2
    first_pair[n_target] = n_pairs
    log_vec(work, n, bits_tmp, k_tmp)
    # pass 2: the fourth-order expansion for every cell, the near cells' terms replaced by their exact integrals
    n = 0
    c24 = f32(1.0 / 24.0)
    dy2 = f32((dy * scale) ** 2)
    dy4 = dy2 * dy2
    c1920 = f32(1.0 / 1920.0)
    c576 = f32(1.0 / 576.0)
    one, zero = f32(1.0), f32(0.0)
    k2, k9, k12, k24, k72, k81 = f32(2.0), f32(9.0), f32(12.0), f32(24.0), f32(72.0), f32(81.0)
    for i in range(n_target):
        x0i = x0_t[i]
        yi = y_t[i]
        x0s = f32(x0i * scale)
        yis = f32(yi * scale)
        # every cell by the fourth-order expansion, in a loop without branches or a running sum so that it
        # vectorises (without fast-math the compiler keeps a sum's order)
        for c in range(nc):
            X = cx[c] - x0s
            Yc = cy[c] - yis
            X2 = X * X
            Y2 = Yc * Yc
            r2 = X2 + Y2
            # a cell centred on the target (odd nx) is a near cell: its term is dropped, never inf
            inv_r = one / np.sqrt(r2) if r2 > zero else zero
            inv_r2 = inv_r * inv_r
            inv_r4 = inv_r2 * inv_r2
            dx2 = ch2[c]
            X4 = X2 * X2
            Y4 = Y2 * Y2
            XY = X2 * Y2
            corr = ((dx2 * (k2 * X2 - Y2) + dy2 * (k2 * Y2 - X2)) * c24 * inv_r4
                    + ((dx2 * dx2 * (k24 * X4 - k72 * XY + k9 * Y4) + dy4 * (k24 * Y4 - k72 * XY + k9 * X4))
                       * c1920 + dx2 * dy2 * (k81 * XY - k12 * (X4 + Y4)) * c576) * (inv_r4 * inv_r4))
            terms[c] = cw[c] * (one + corr) * inv_r
        # the near cells: their terms dropped and their exact integrals taken
        acc = 0.0
        for p in range(first_pair[i], first_pair[i + 1]):
            j = pairs[p, 0]
            c_lo = pairs[p, 1]
            c_hi = pairs[p, 2]
            Yc = y[j] - yi
            for c in range(c_lo, c_hi + 1):
                terms[j * nx + c] = zero   # the exact integral below instead
            m = c_hi - c_lo + 2
            Yt = Yc + 0.5 * dy
            Yb = Yt - dy
            vt = abs(Yt)
            vb = abs(Yb)
            st = 1.0 if Yt > 0 else (-1.0 if Yt < 0 else 0.0)
            sb = 1.0 if Yb > 0 else (-1.0 if Yb < 0 else 0.0)
            one_side = (Yt > 0 and Yb > 0) or (Yt < 0 and Yb < 0)
            stride = 3 if one_side else 5
            lvt = work[n + stride * m]
            lvb = work[n + stride * m + 1]
            q_prev = 0.0
            for k in range(m):
                X = xe[j, c_lo + k] - x0i
                u = abs(X)
                sx = 1.0 if X > 0 else (-1.0 if X < 0 else 0.0)
                if one_side:
                    q = sx * st * (u * work[n + k] + vt * (work[n + m + k] - lvt) - vb * (work[n + 2 * m + k] - lvb))
                else:
                    lu = work[n + k]
                    Ht = u * (work[n + m + k] - lu) + vt * (work[n + 2 * m + k] - lvt)
                    Hb = u * (work[n + 3 * m + k] - lu) + vb * (work[n + 4 * m + k] - lvb)
                    q = sx * st * Ht - sx * sb * Hb
                if k > 0:
                    acc += (q - q_prev) * weight[j, c_lo + k - 1]
                q_prev = q
            n += stride * m + 2
        # the far terms summed in double precision in eight interleaved partial sums: a fixed order, whose eight
        # chains of additions overlap in the processor (one running sum waits for each addition in turn)
        s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
        n8 = nc - nc % 8
        for c in range(0, n8, 8):
            s0 += float(terms[c])
            s1 += float(terms[c + 1])
            s2 += float(terms[c + 2])
            s3 += float(terms[c + 3])
            s4 += float(terms[c + 4])
            s5 += float(terms[c + 5])
            s6 += float(terms[c + 6])
            s7 += float(terms[c + 7])
        far = ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))
        for c in range(n8, nc):
            far += float(terms[c])
        I[i] = acc + far * scale


@kernel
def strip_normal_patch(delta, A_c, sy, sgap, sx0, sR, sA, use_sA, yaw, epsilon, E_star, edges, shape_ell, y, x0,
                       a_j, amp, work, bits_tmp, k_tmp, g_r, A_k, xe, weight, I, sep):
    """Kik-Piotrowski (``yaw`` False) or MKP-YAW normal contact of one patch on strips (Kik & Piotrowski 2008;
    Yang et al. 2022, eqs. 9-13; the equations in the module docstring).

    Inputs: approach ``delta`` (m), contact-point curvature ``A_c`` (1/m; 0 for none), the ``m`` geometry strips
    ``sy``, ``sgap``, ``sx0``, ``sR`` (m) and, with ``use_sA``, their longitudinal gap curvatures ``sA`` (1/m).
    Fills the ``ny`` strips ``y``, ``x0``, ``a_j``, ``amp`` (m, m, m, Pa); returns
    ``(Fn, penetration, a, b, peak_pressure, dy, y_lo, y_hi)`` of the equivalent ellipse (N, m, m, m, Pa, m, m, m).
    """
    m = sy.shape[0]
    ny = y.shape[0]
    nx = shape_ell.shape[0]
    gmin = sgap[0]
    for k in range(1, m):
        gmin = min(gmin, sgap[k])
    first = -1
    last = -1
    for k in range(m):
        g_r[k] = sgap[k] - gmin
        if epsilon * delta - g_r[k] > 0:
            if first < 0:
                first = k
            last = k
    anyc = first >= 0
    if not anyc:
        first = 0
        last = m - 1
    # outermost zero crossings of the virtual interpenetration (linear interpolation)
    g_in = epsilon * delta - g_r[first]
    y_lo = sy[first]
    if first - 1 >= 0:
        g_out = epsilon * delta - g_r[first - 1]
        if g_in - g_out > 0:
            y_lo = sy[first] + (sy[first - 1] - sy[first]) * g_in / (g_in - g_out)
    g_in = epsilon * delta - g_r[last]
    y_hi = sy[last]
    if last + 1 <= m - 1:
        g_out = epsilon * delta - g_r[last + 1]
        if g_in - g_out > 0:
            y_hi = sy[last] + (sy[last + 1] - sy[last]) * g_in / (g_in - g_out)
    live = anyc and delta > 0 and y_hi > y_lo
    if not live:
        y_lo = -1.0
        y_hi = 1.0
    width = y_hi - y_lo
    dy = width / ny
    # longitudinal gap curvature of the geometry strips: the contact point's scaled by R_c / R(y)
    kmin = 0
    for k in range(1, m):
        if sgap[k] < sgap[kmin]:
            kmin = k
    if use_sA:
        for k in range(m):
            A_k[k] = sA[k]
    elif A_c > 0:
        AR = A_c * sR[kmin]
        for k in range(m):
            A_k[k] = AR / sR[k]
    else:
        for k in range(m):
            A_k[k] = 0.5 / sR[k]
    for j in range(ny):
        yj = y_lo + width * ((j + 0.5) / ny)
        y[j] = yj
        gap_j = _strip_interp(yj, sy, g_r, m)
        Aj = _strip_interp(yj, sy, A_k, m)
        x0[j] = _strip_interp(yj, sy, sx0, m) if yaw else 0.0
        gv = epsilon * delta - gap_j if live else 0.0
        a_j[j] = math.sqrt(max(gv, 0.0) / max(Aj, 1e-300))
        sep[j] = max(delta - gap_j, 0.0)
        for e in range(nx + 1):
            xe[j, e] = x0[j] + a_j[j] * edges[e]
        for e in range(nx):
            weight[j, e] = a_j[j] * shape_ell[e]
    if live:
        if yaw:
            strip_influence(ny, y, x0, y, dy, xe, weight, a_j, work, bits_tmp, k_tmp, I)
        else:
            for i in range(2):
                g_r[i] = 0.0   # one target at the contact point (0, 0)
            strip_influence(1, g_r, g_r, y, dy, xe, weight, a_j, work, bits_tmp, k_tmp, I)
    else:
        for i in range(ny):
            I[i] = 0.0
    if not yaw:
        C = math.pi * E_star * delta / I[0] if I[0] > 0 else 0.0
    N = 0.0
    S = 0.0
    front = -math.inf
    rear = math.inf
    peak = 0.0
    for j in range(ny):
        if yaw:
            f = math.pi * E_star * sep[j] / I[j] if (I[j] > 0 and a_j[j] > 0) else 0.0
        else:
            f = C
        amp[j] = f * a_j[j] if live else 0.0
        N += amp[j] * a_j[j]
        S += 2.0 * a_j[j]
        if a_j[j] > 0:
            front = max(front, x0[j] + a_j[j])
            rear = min(rear, x0[j] - a_j[j])
    N = N * 0.5 * math.pi * dy
    S = S * dy
    L = front - rear if live else 0.0
    Wd = width if live else 0.0
    ok = live and L > 0 and Wd > 0 and N > 0
    if ok:
        ae = math.sqrt(S / math.pi) * math.sqrt(L / Wd)
        be = math.sqrt(S / math.pi) * math.sqrt(Wd / L)
    else:
        ae = 0.0
        be = 0.0
        N = 0.0
        dy = 0.0
        for j in range(ny):
            amp[j] = 0.0
            a_j[j] = 0.0
    for j in range(ny):
        peak = max(peak, amp[j])
    return N, (delta if delta > 0 else 0.0), ae, be, peak, dy, y_lo, y_hi




def work_size(nx: int, ny: int):
    """Entries of the work buffers of :func:`strip_influence` (float, int64, float): at most five logarithms per
    cell edge and two per strip pair."""
    n = (5 * (nx + 1) + 2) * ny * ny
    return n, n, 2 * n


@kernel
def _strip_normal_batch(delta, A_c, sy, sgap, sx0, sR, sA, use_sA, yaw, epsilon, E_star, edges, shape_ell,
                        y, x0, a_j, amp, scal, work, bits_tmp, k_tmp):
    P, m = sy.shape
    ny = y.shape[1]
    nx = shape_ell.shape[0]
    g_r = np.zeros(max(m, 2))
    A_k = np.zeros(max(m, 2))
    xe = np.zeros((ny, nx + 1))
    weight = np.zeros((ny, nx))
    I = np.zeros(ny)
    sep = np.zeros(ny)
    for p in range(P):
        N, d, ae, be, peak, dy, y_lo, y_hi = strip_normal_patch(
            delta[p], A_c[p], sy[p], sgap[p], sx0[p], sR[p], sA[p], use_sA, yaw, epsilon, E_star, edges,
            shape_ell, y[p], x0[p], a_j[p], amp[p], work, bits_tmp, k_tmp, g_r, A_k, xe, weight, I, sep)
        scal[0, p] = N
        scal[1, p] = d
        scal[2, p] = ae
        scal[3, p] = be
        scal[4, p] = peak
        scal[5, p] = dy
        scal[6, p] = y_lo
        scal[7, p] = y_hi


def strip_normal(penetration, strip_y, strip_gap, strip_x0, strip_radius, material: Material, ny: int, nx: int,
                 epsilon: float = EPSILON, yaw: bool = True, curvature_x=None,
                 strip_curvature_x=None) -> NormalSolution:
    """Kik-Piotrowski (``yaw=False``) or MKP-YAW (``yaw=True``) normal contact on strips: a thin loop over
    :func:`strip_normal_patch`.

    Parameters
    ----------
    penetration : ndarray (P,), m
        Approach ``delta``; patches with ``delta <= 0`` (or no interpenetrating strip) are empty.
    strip_y, strip_gap, strip_x0, strip_radius : ndarray (P, m), m
        Geometry strips (see :class:`~vtsim.contact.inputs.ContactInput`); Kik-Piotrowski ignores ``strip_x0``.
        ``strip_gap`` is used relative to its minimum over the strips of each patch.
    material : Material
    ny, nx : int
        Strips across the patch and cells per strip for the influence integrals.
    epsilon : float, -
        Virtual-penetration factor (Piotrowski & Kik 2008: 0.55).
    yaw : bool
        MKP-YAW (per-strip approach condition at the shifted strip centres) instead of Kik-Piotrowski.
    curvature_x : ndarray (P,), 1/m, optional
        Longitudinal gap curvature at the contact point (Hertz ``A``, includes the contact-angle factor); the
        strips then get ``A R_c/R(y)``, without it ``1/(2 R(y))``.
    strip_curvature_x : ndarray (P, m), 1/m, optional
        Longitudinal gap curvature of each strip; the front edge is ``x_f = sqrt(g/A(y))``
        (``= sqrt(2 R g)`` for ``A = 1/(2R)``).

    Returns
    -------
    NormalSolution
    """
    if not (0.0 < epsilon <= 1.0):
        raise ValueError(f"strip_normal: epsilon = {epsilon!r}, expected a virtual-penetration factor in (0, 1]")
    delta = np.ascontiguousarray(penetration, dtype=float).ravel()
    P = delta.size

    def rows(v):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), (P, np.shape(strip_y)[-1])))

    sy, sgap, sR = rows(strip_y), rows(strip_gap), rows(strip_radius)
    sx0 = rows(strip_x0) if yaw else np.zeros_like(sy)
    use_sA = strip_curvature_x is not None
    sA = rows(strip_curvature_x) if use_sA else sy
    A_c = (np.ascontiguousarray(np.broadcast_to(np.asarray(curvature_x, dtype=float), (P,)))
           if curvature_x is not None else np.zeros(P))
    edges, _, shape_ell, _, _, _ = grid_constants(nx)
    y = np.zeros((P, ny))
    x0 = np.zeros((P, ny))
    a_j = np.zeros((P, ny))
    amp = np.zeros((P, ny))
    scal = np.zeros((8, P))
    nf, ni, nk = work_size(nx, ny)
    _strip_normal_batch(delta, A_c, sy, sgap, sx0, sR, sA, use_sA, bool(yaw), float(epsilon),
                        float(material.E_star), edges, shape_ell, y, x0, a_j, amp, scal, np.empty(nf),
                        np.empty(ni, dtype=np.int64), np.empty(nk))
    N, d, ae, be, peak, dy, y_lo, y_hi = scal
    return NormalSolution(normal_force=N, penetration=d, semi_axis_a=ae, semi_axis_b=be, peak_pressure=peak, y=y,
                          dy=dy, x0=x0, half_length=a_j, amplitude=amp, elliptic=False,
                          model="mkp_yaw" if yaw else "kik_piotrowski",
                          meta={"y_lo": y_lo, "y_hi": y_hi, "epsilon": epsilon})


def strip_penetration_for_force(force, strip_args, material: Material, ny: int, nx: int, epsilon: float = EPSILON,
                                yaw: bool = True, rtol: float = 1e-10, max_iter: int = 60):
    """Penetration giving the normal force ``force`` (N) with a strip model (inverse of :func:`strip_normal`).

    Vectorised secant iteration in log-log coordinates (``N ~ delta^n``, ``n`` estimated from the last two
    iterates and kept in [1, 3]); patches with ``force <= 0`` get 0.

    Parameters
    ----------
    force : ndarray (P,), N
    strip_args : dict
        Keyword arguments of :func:`strip_normal` describing the strips (``strip_y``, ``strip_gap``,
        ``strip_x0``, ``strip_radius`` and optionally ``curvature_x``, ``strip_curvature_x``).
    """
    F = np.asarray(force, dtype=float)
    want = F > 0
    # start from the separation of the deepest strip plus a Hertz-like guess
    delta = np.full(F.shape, 1e-4)
    n_exp = np.full(F.shape, 1.5)
    prev = None
    for _ in range(max_iter):
        N = strip_normal(delta, material=material, ny=ny, nx=nx, epsilon=epsilon, yaw=yaw, **strip_args).normal_force
        ratio = np.where(want & (N > 0), F / np.where(N > 0, N, 1.0), 1.0)
        # an empty patch means the guess is below the smallest gap: grow it
        ratio = np.where(want & (N <= 0), 8.0, ratio)
        if prev is not None:
            d_prev, N_prev = prev
            with np.errstate(divide="ignore", invalid="ignore"):
                est = np.log(N / N_prev) / np.log(delta / d_prev)
            n_exp = np.where(np.isfinite(est) & (N > 0) & (N_prev > 0), np.clip(est, 1.0, 3.0), n_exp)
        prev = (delta, N)
        if np.all(np.abs(ratio - 1.0) <= rtol):
            break
        delta = delta * ratio ** (1.0 / n_exp)
    return np.where(want, delta, 0.0)
