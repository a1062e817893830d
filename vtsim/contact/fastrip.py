"""FaStrip (Sichani, Enblom & Berg 2016) and FaStrip-YAW (Yang et al. 2022, eqs. 14-23), compiled per patch.

FaStrip: M. Sh. Sichani, R. Enblom, M. Berg, "An alternative to FASTSIM for tangential solution of the
wheel-rail contact", Vehicle System Dynamics 54(6) (2016) 748-764; as implemented in CONTACT (E. Vollebregt,
``m_solvpt.f90``). Strip theory puts Carter's exact 2D solution on each lateral strip, extended with lateral
creepage and spin and tuned to Kalker's linear theory through the creep coefficients. With the strip's peak
pressure over half-length ``P = p_j a/a_j`` (``p0 = 1.5 Fn/(pi a b)`` on a Hertz patch)::

    xi'  = -4 G (1-nu) C11 xi  / (2 mu P pi^2)
    eta' = -4 G (1-nu) C22 eta / (2 mu P pi^2)
    phi' = -3 G sqrt(ab) C23 phi / (2 mu P pi)
    X = xi' - phi' y/a
    d_j = [sqrt(eta'^2 + (1 - phi'^2) X^2) + eta' phi'] / (1 - phi'^2) * a/(1-nu)            (slip length)
    D = sqrt(X^2 + (eta' + phi' d_j/a)^2), kappa = X/D, lambda = (eta' + phi' d_j/a)/D, lambda' = lambda - phi'

Stick zone ``s >= 2 d_j - a_j`` at the leading edge (``s = x - x0_j``; Carter: the stick zone of half-length
``a_j - d_j`` touches the leading edge), with the closed-form tractions::

    p_x = mu P [kappa sqrt(a_j^2 - s^2) - kappa  sqrt((a_j - d_j)^2 - (s - d_j)^2)] / a
    p_y = mu P [lambda sqrt(a_j^2 - s^2) - lambda' sqrt((a_j - d_j)^2 - (s - d_j)^2)] / a

Slip zone (the rest of the strip): the traction has the magnitude ``mu p`` and the direction of a FASTSIM march
(Kalker 1982, :func:`vtsim.contact.fastsim.fastsim_strips`) on the same strips with the pressure as traction
bound and the flexibilities of the (equivalent) ellipse (Sichani et al. 2016; CONTACT ``modif_fastrip``).

The slip length is evaluated in the algebraically equal form ``d_j = (X^2 + eta'^2)/(sqrt(eta'^2 + (1 - phi'^2)
X^2) - eta' phi') * a/(1-nu)`` (numerator and denominator multiplied by the conjugate): it is the smallest
positive root of ``d' = sqrt(X^2 + (eta' + phi' d')^2)``, ``d' = d (1-nu)/a``, and stays finite and continuous
through ``|phi'| = 1`` when ``eta' phi' < 0``; the strip slides completely only where no root exists (denominator
``<= 0`` or negative radicand) or ``d_j >= a_j``. (CONTACT's modified FaStrip instead sets ``d_j = a_j`` for
``|phi'| >= 1``, which makes the force jump there.)

FaStrip-YAW (Y. Yang, X. Guo, L. Ling, K. Wang, W. Zhai, "Effect of gauge corner lubrication on wheel/rail
non-Hertzian contact and rail surface damage on the curves", Acta Mech. Sin. 38 (2022), eqs. 14-23) is the same
algorithm on the strips of a non-Hertzian (MKP-YAW) patch: eqs. 14-16 are the stick zone and closed form above
with per-strip ``x0(y)``, ``a(y)`` and ``p0(y)`` (here ``P = p_j a/a_j``, the ellipse with the strip's ratio
``p_j/a_j``), eqs. 17-21 the FASTSIM march with the pressure as bound (eq. 20) and eq. 22 the slip-zone traction
``mu p`` in the FASTSIM direction. The flexibilities are those of the equivalent ellipse (Kalker 1982) in place of
eq. 18, whose modified radius ``R_c`` the paper does not define. On every patch (Hertz or not) ``yaw_variant``
therefore selects the same computation; the flag is kept so that callers can name the model they mean.

Tractions are cell averages computed in closed form, so on a strip of uniform width (the 2D limit) the force
equals Carter's exactly at any grid; in the cell that holds the stick/slip boundary the two parts are integrated
separately. Friction is taken per strip (the mean of the cell values of the strip). Slip (per unit rolling speed)
is zero in the stick zone; in the slip zone it is FASTSIM's slip where FASTSIM slides and otherwise
``-|w - L dp/dx| p/|p|`` (``w`` the rigid slip, ``L`` the FASTSIM flexibilities), so the power density is never
negative.
"""
from __future__ import annotations

import math

import numpy as np

from vtsim._jit import kernel
from vtsim.contact.fastsim import fastsim_flexibility, fastsim_strips, patch_arrays
from vtsim.contact.normal import CellGrid, NormalSolution
from vtsim.contact.numeric import sqrt_antiderivative


@kernel
def slip_length(X, eta_n, phi_n):
    """Normalised slip length ``d' = d (1-nu)/a`` of a FaStrip strip (Sichani et al. 2016), ``inf`` if none.

    Smallest positive root of ``d' = sqrt(X^2 + (eta' + phi' d')^2)``; zero for zero creepage.
    """
    num = X * X + eta_n * eta_n
    if num == 0.0:
        return 0.0
    rad = eta_n * eta_n + (1.0 - phi_n * phi_n) * X * X
    if rad < 0.0:
        return math.inf
    den = math.sqrt(rad) - eta_n * phi_n
    if not den > 0.0:
        return math.inf
    return num / den


@kernel
def fastrip_strips(a_e, b_e, xi, eta, phi, G, nu, c11, c22, c23, y, x0, aj, amp, dy, mu_c, yaw_variant,
                   edges, cell_t, cell_tmid, cell_h, shape_ell, px, py, sx, sy, stick, work, store):
    """FaStrip / FaStrip-YAW on the strips of one patch (Sichani et al. 2016; Yang et al. 2022 eqs. 14-23).

    Parameters
    ----------
    a_e, b_e : float, m
        Semi-axes of the (equivalent) ellipse.
    xi, eta : float, -
    phi : float, 1/m
    G : float, Pa
    nu : float, -
    c11, c22, c23 : float, -
        Kalker's creep coefficients of the ellipse.
    y, x0, aj, amp : ndarray (ny,)
        Strip centre lateral and longitudinal (m), half-length (m), peak of the semi-elliptic pressure (Pa).
    dy : float, m
    mu_c : ndarray (ny, nx), -
        Friction per cell; each strip uses the mean of its cells.
    yaw_variant : bool
        FaStrip-YAW; the same computation as FaStrip (see the module docstring).
    edges : ndarray (nx+1,)
        Cell edges in units of the half-length (``linspace(-1, 1, nx+1)``).
    cell_t, cell_tmid, cell_h, shape_ell : ndarray (nx,)
        Of :func:`vtsim.contact.normal.grid_constants`.
    px, py, sx, sy, stick : ndarray (ny, nx), written
        Tractions on the wheel (Pa), slip per unit rolling speed (-), stick flag (1.0/0.0); the slips and stick
        flags only with ``store`` (without, ``sx`` and ``sy`` are not written and ``stick`` holds scratch).
    work : ndarray (4, ny, nx)
        Scratch (the FASTSIM march).
    store : bool
        Write the slips and stick flags; without, the forces alone (the wheel-rail element's evaluations need no
        more).

    Returns
    -------
    fx, fy, mz : float
        Forces (N) and spin moment (N m) on the wheel.
    """
    ny = y.shape[0]
    nx = cell_t.shape[0]
    a_s = a_e if a_e > 0.0 else 1.0
    c = math.sqrt(a_e * b_e)
    dt = 2.0 / nx
    # friction per strip, as a grid for the FASTSIM march (px is free until the closed form below)
    for j in range(ny):
        sm = 0.0
        for i in range(nx):
            sm += mu_c[j, i]
        for i in range(nx):
            px[j, i] = sm / nx
    # FASTSIM with the pressure as traction bound: the direction of the slip-zone traction
    fts_x = work[0]
    fts_y = work[1]
    fts_sx = work[2]
    fts_sy = work[3]
    fastsim_strips(a_e, b_e, xi, eta, phi, G, c11, c22, c23, y, x0, aj, amp, dy, shape_ell, px, cell_t, cell_tmid,
                   cell_h, fts_x, fts_y, fts_sx, fts_sy, stick, True)
    L1, L2, _ = fastsim_flexibility(a_e, b_e, G, c11, c22, c23)
    # the antiderivative of sqrt(1 - s^2) at the cell edges, the same on every strip (units of the half-length)
    F_e = np.empty(nx + 1)
    for i in range(nx + 1):
        F_e[i] = sqrt_antiderivative(edges[i])
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        mu_j = px[j, 0]
        live = aj[j] > 0.0 and mu_j > 0.0 and amp[j] > 0.0 and a_e > 0.0
        if not live:
            for i in range(nx):
                px[j, i] = 0.0
                py[j, i] = 0.0
                sx[j, i] = 0.0
                sy[j, i] = 0.0
                stick[j, i] = 0.0
            continue
        a_j = aj[j]
        P_j = amp[j] * a_s / a_j
        mup = mu_j * P_j
        xi_n = -4.0 * G * (1.0 - nu) * c11 * xi / (2.0 * mup * math.pi ** 2)
        eta_n = -4.0 * G * (1.0 - nu) * c22 * eta / (2.0 * mup * math.pi ** 2)
        phi_n = -3.0 * G * c * c23 * phi / (2.0 * mup * math.pi)
        X = xi_n - phi_n * y[j] / a_s
        d = slip_length(X, eta_n, phi_n) * a_s / (1.0 - nu)
        partial = d < a_j
        kappa = 0.0
        lam = 0.0
        lam_p = 0.0
        if partial:
            Yc = eta_n + phi_n * d / a_s
            D = math.hypot(X, Yc)
            if D > 0.0:
                kappa = X / D
                lam = Yc / D
            lam_p = lam - phi_n
            s_b = 2.0 * d - a_j      # stick/slip boundary (local coordinate)
            r2 = a_j - d             # half-length of the stick zone
        else:
            s_b = a_j
            r2 = 1.0
        fac = mup / a_s
        den = a_j * dt
        # the antiderivatives at the cell edges are shared by neighbouring cells: the stick part's one asin per
        # edge, taken only in the stick zone (the slip zone does not use it)
        G0 = math.nan   # the stick part's antiderivative at the cell's rear edge, once known
        for i in range(nx):
            e0 = a_j * edges[i]
            e1 = a_j * edges[i + 1]
            # cell averages of sqrt(a_j^2 - s^2) over the slip part [e0, min(e1, s_b)] and the stick part
            F0 = F_e[i]
            F1 = F_e[i + 1]
            if e1 <= s_b:
                sb0 = e1
                Fb = F1
            elif e0 >= s_b:
                sb0 = e0
                Fb = F0
            else:
                sb0 = s_b
                Fb = sqrt_antiderivative(sb0 / a_j)
            A_slip = a_j * a_j * (Fb - F0) / den
            A_stick = a_j * a_j * (F1 - Fb) / den
            S2 = 0.0
            if partial and e1 > s_b:
                G1 = sqrt_antiderivative((e1 - d) / r2)
                if sb0 == e0:
                    Gb = G0 if G0 == G0 else sqrt_antiderivative((e0 - d) / r2)
                else:
                    Gb = sqrt_antiderivative((sb0 - d) / r2)
                S2 = r2 * r2 * (G1 - Gb) / den
                G0 = G1
            tx = fts_x[j, i]
            ty = fts_y[j, i]
            tm = math.sqrt(tx * tx + ty * ty)
            if tm > 0.0:
                ux = tx / tm
                uy = ty / tm
            else:
                ux = kappa
                uy = lam
            pxi = fac * (kappa * (A_stick - S2) + ux * A_slip)
            pyi = fac * (lam * A_stick - lam_p * S2 + uy * A_slip)
            px[j, i] = pxi
            py[j, i] = pyi
            s_c = a_j * cell_t[i]
            area = den * dy
            fx += pxi * area
            fy += pyi * area
            mz += ((s_c + x0[j]) * pyi - y[j] * pxi) * area
            if not store:
                continue
            is_stick = partial and s_c >= s_b and shape_ell[i] > 0.0
            stick[j, i] = 1.0 if is_stick else 0.0
            pm = math.sqrt(pxi * pxi + pyi * pyi)
            if is_stick or not pm > 0.0:
                sx[j, i] = 0.0
                sy[j, i] = 0.0
            elif fts_sx[j, i] != 0.0 or fts_sy[j, i] != 0.0:
                sx[j, i] = fts_sx[j, i]
                sy[j, i] = fts_sy[j, i]
            else:
                # slip where FASTSIM still sticks: rigid slip plus the elastic rate of the saturated traction
                t = cell_t[i]
                dpdx = -amp[j] * mu_j * t / (a_j * math.sqrt(1.0 - t * t))
                wx = xi - phi * y[j]
                wy = eta + phi * (s_c + x0[j])
                vx = pxi / pm
                vy = pyi / pm
                ex = wx - L1 * dpdx * vx
                ey = wy - L2 * dpdx * vy
                smag = math.sqrt(ex * ex + ey * ey)
                sx[j, i] = -smag * vx
                sy[j, i] = -smag * vy
    return fx, fy, mz


@kernel
def _fastrip_patches(a, b, xi, eta, phi, G, nu, c11, c22, c23, y, x0, aj, amp, dy, mu_c, yaw_variant, edges,
                     cell_t, cell_tmid, cell_h, shape_ell, px, py, sx, sy, stick, work, fx, fy, mz, store):
    for k in range(a.shape[0]):
        fx[k], fy[k], mz[k] = fastrip_strips(a[k], b[k], xi[k], eta[k], phi[k], G, nu, c11[k], c22[k], c23[k], y[k],
                                             x0[k], aj[k], amp[k], dy[k], mu_c[k], yaw_variant, edges, cell_t,
                                             cell_tmid, cell_h, shape_ell, px[k], py[k], sx[k], sy[k], stick[k],
                                             work, store)


def fastrip(normal: NormalSolution, grid: CellGrid, creepage_x, creepage_y, spin, mu, material, coefficients,
            distributions: bool = False, yaw_variant: bool = False):
    """Solve the tangential problem with FaStrip or FaStrip-YAW, one :func:`fastrip_strips` call per patch.

    Parameters
    ----------
    normal : NormalSolution
        Hertz or strip-based (Kik-Piotrowski, MKP-YAW) normal solution.
    grid : CellGrid
    creepage_x, creepage_y : ndarray (P,), -
    spin : ndarray (P,), 1/m
    mu : float or ndarray, -
        Friction per cell, broadcastable to (P, ny, nx); each strip uses the mean of its cells.
    material : Material
    coefficients : dict
        Kalker coefficients of the (equivalent) ellipse.
    distributions : bool
    yaw_variant : bool
        FaStrip-YAW (Yang et al. 2022); the same computation as FaStrip (module docstring).

    Returns
    -------
    dict
        ``force_x``, ``force_y``, ``spin_moment`` and, with ``distributions``, the grids as in
        :func:`vtsim.contact.fastsim.fastsim`.
    """
    arr = patch_arrays(normal, grid, creepage_x, creepage_y, spin, mu, material, coefficients)
    P, ny, nx = normal.n_patches, normal.ny, grid.nx
    out = np.empty((5, P, ny, nx))
    work = np.empty((4, ny, nx))
    fx, fy, mz = np.empty(P), np.empty(P), np.empty(P)
    _fastrip_patches(arr["a"], arr["b"], arr["xi"], arr["eta"], arr["phi"], float(material.G), float(material.nu),
                     arr["c11"], arr["c22"], arr["c23"], arr["y"], arr["x0"], arr["half"],
                     np.ascontiguousarray(normal.amplitude, dtype=float), arr["dy"], arr["mu_c"], bool(yaw_variant),
                     np.ascontiguousarray(grid.edges), np.ascontiguousarray(grid.t), np.ascontiguousarray(grid.t_mid),
                     np.ascontiguousarray(grid.h_fac), np.ascontiguousarray(grid.shape_ell), out[0], out[1], out[2],
                     out[3], out[4], work, fx, fy, mz, bool(distributions))
    res = {"force_x": fx, "force_y": fy, "spin_moment": mz}
    if distributions:
        res.update(traction_x=out[0], traction_y=out[1], slip_x=out[2], slip_y=out[3], stick=out[4] > 0.5)
    return res
