"""FASTSIM: Kalker's simplified theory of rolling contact, one compiled kernel per patch.

Kalker, "A fast algorithm for the simplified theory of rolling contact", Vehicle System Dynamics 11 (1982) 1-13.
Three flexibilities from the linear theory (Kalker, "Three-dimensional elastic bodies in rolling contact",
1990, Table E.3 coefficients)::

    L1 = 8a/(3 C11 G),  L2 = 8a/(3 C22 G),  L3 = pi a sqrt(a/b)/(4 C23 G)

March from the leading edge (x = x0 + a_j) of every strip towards the trailing edge::

    p_x(x - dx) = p_x(x) - (xi/L1 - phi y/L3) dx
    p_y(x - dx) = p_y(x) - (eta/L2 + phi x/L3) dx

and where ``|p| > mu p_n`` scale ``p`` back onto the bound (Kalker 1982). The traction bound is Kalker's
parabolic one, ``p_n = 2 Fn/(pi a b) (1 - x^2/a^2 - y^2/b^2)``, or the elliptic pressure of the normal model.
Tractions are the tractions on the wheel (Kalker's body 1), so at small creepage ``Fx -> -G a b C11 xi``.

Slip (wheel relative to rail, per unit rolling speed) in a cell is ``s = L (p - p_trial)/h`` per component
(``h`` the step), zero in the stick zone; ``p . s <= 0`` holds in every cell, so the frictional power density
``-V p . s`` is never negative.

:func:`fastsim_strips` is the per-patch kernel (used by the wheel-rail element and by :func:`fastsim`);
:func:`fastsim` is a thin loop over patches.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from vtsim._jit import kernel
from vtsim.contact.kalker import creep_coefficients, fastsim_flexibilities_patch
from vtsim.contact.normal import CellGrid, NormalSolution

BOUNDS = ("parabolic", "elliptic")


@kernel
def fastsim_flexibility(a, b, G, c11, c22, c23):
    """Kalker's FASTSIM flexibilities ``(L1, L2, L3)`` (m/Pa; Kalker 1982), floored at 1e-300 (empty patch)."""
    L1, L2, L3 = fastsim_flexibilities_patch(a, b, G, c11, c22, c23)
    return max(L1, 1e-300), max(L2, 1e-300), max(L3, 1e-300)


@kernel
def _march_cell(p_r, p_i, rate_r, rate_i, h, bound):
    """One step of the FASTSIM march (Kalker 1982) on one strip: the trial traction ``q = p - rate h`` of the next
    cell from the traction ``p`` of the cell before, and where ``|q|`` exceeds the traction bound the traction scaled
    back onto it. Returns ``(q_x, q_y, sliding, p_x, p_y)``."""
    qr = p_r - rate_r * h
    qi = p_i - rate_i * h
    r = bound / math.sqrt(qr * qr + qi * qi)
    slide = r < 1.0
    # not below 1, also 0/0 (cells outside the patch): p stays the trial value
    fac = r if slide else 1.0
    return qr, qi, slide, qr * fac, qi * fac


@kernel
def fastsim_strips(a, b, xi, eta, phi, G, c11, c22, c23, y, x0, half, amp, dy, shape, mu_c,
                   cell_t, cell_tmid, cell_h, trx, tr_y, sx, sy, stick, store):
    """FASTSIM on the strips of one patch (Kalker 1982).

    Parameters
    ----------
    a, b : float, m
        Semi-axes of the (equivalent) ellipse, for the flexibilities.
    xi, eta : float, -
        Longitudinal and lateral creepage.
    phi : float, 1/m
        Spin creepage.
    G : float, Pa
    c11, c22, c23 : float, -
        Kalker's creep coefficients of the ellipse.
    y, x0, half, amp : ndarray (ny,)
        Strip centre lateral (m) and longitudinal (m), strip half-length (m), strip amplitude of the
        traction-bound pressure (Pa).
    dy : float, m
        Strip width.
    shape : ndarray (nx,)
        Cell shape of the bound (cell averages of ``sqrt(1 - t^2)`` or ``1 - t^2``).
    mu_c : ndarray (ny, nx), -
        Friction per cell; the bound in cell (j, i) is ``shape[i] * amp[j] * mu_c[j, i]``.
    cell_t, cell_tmid, cell_h : ndarray (nx,)
        Cell centres, step midpoints and step lengths of :func:`vtsim.contact.normal.grid_constants`.
    trx, tr_y, sx, sy, stick : ndarray (ny, nx), written when ``store``
        Tractions on the wheel (Pa), slip of the wheel relative to the rail per unit rolling speed (-, zero in
        stick), stick flag (1.0 where the cell sticks and carries pressure).
    store : bool
        Write the cell distributions; without, only the forces are computed (the wheel-rail element's
        evaluations need no more, and the march then runs about twice as fast).

    Returns
    -------
    fx, fy, mz : float
        Forces (N) and spin moment (N m) on the wheel.
    """
    ny = y.shape[0]
    nx = cell_t.shape[0]
    L1, L2, L3 = fastsim_flexibility(a, b, G, c11, c22, c23)
    xi_L1 = xi / L1
    eta_L2 = eta / L2
    phi_L3 = phi / L3
    # Per-strip state; the march runs over the cells (outer, from the leading edge) and the independent strips
    # (inner), so that the strips' dependency chains (|p|, division, scaling) overlap in the processor.
    dxs = np.empty(ny)
    inv_dx = np.empty(ny)
    rate_re = np.empty(ny)
    pr = np.zeros(ny)
    pim = np.zeros(ny)
    for j in range(ny):
        dxs[j] = half[j] * (2.0 / nx)
        # slip L (p - p_trial)/h with h = cell_h dx: multiplications by 1/dx and 1/cell_h instead of a division
        inv_dx[j] = 1.0 / dxs[j] if dxs[j] > 1e-300 else 1e300
        rate_re[j] = xi_L1 - phi_L3 * y[j]
    fx = 0.0
    fy = 0.0
    mz = 0.0
    if store:
        for ii in range(nx):
            i = nx - 1 - ii
            ch = cell_h[i]
            inv_ch = 1.0 / ch
            tm = cell_tmid[i]
            tc = cell_t[i]
            sh = shape[i]
            for j in range(ny):
                rate_im = eta_L2 + phi_L3 * (tm * half[j] + x0[j])
                qr, qi, slide, p_r, p_i = _march_cell(pr[j], pim[j], rate_re[j], rate_im, ch * dxs[j],
                                                      sh * amp[j] * mu_c[j, i])
                pr[j] = p_r
                pim[j] = p_i
                trx[j, i] = p_r
                tr_y[j, i] = p_i
                if slide:
                    inv_h = inv_ch * inv_dx[j]
                    sx[j, i] = L1 * (p_r - qr) * inv_h
                    sy[j, i] = L2 * (p_i - qi) * inv_h
                    stick[j, i] = 0.0
                else:
                    sx[j, i] = 0.0
                    sy[j, i] = 0.0
                    stick[j, i] = 1.0 if (amp[j] > 0.0 and sh > 0.0 and half[j] > 0.0) else 0.0
                area = dxs[j] * dy
                x_c = tc * half[j] + x0[j]
                fx += p_r * area
                fy += p_i * area
                mz += (x_c * p_i - y[j] * p_r) * area
        return fx, fy, mz
    # Forces only: the same march, vectorised over the strips. A column's inputs are gathered into contiguous
    # arrays first and the forces summed per strip, so that the loop over the strips has unit stride, no store
    # into the (ny, nx) grids and no running sum across strips (without fast-math the compiler keeps a sum's
    # order and would not vectorise it); about 0.6 of the time of the loop above. The forces differ from it by
    # the order of the summation only (about 1e-15 relative).
    bound = np.empty(ny)
    step = np.empty(ny)
    rate_im = np.empty(ny)
    arm = np.empty(ny)
    sum_x = np.zeros(ny)
    sum_y = np.zeros(ny)
    sum_m = np.zeros(ny)
    for ii in range(nx):
        i = nx - 1 - ii
        ch = cell_h[i]
        tm = cell_tmid[i]
        tc = cell_t[i]
        sh = shape[i]
        for j in range(ny):
            bound[j] = sh * amp[j] * mu_c[j, i]
            step[j] = ch * dxs[j]
            rate_im[j] = eta_L2 + phi_L3 * (tm * half[j] + x0[j])
            arm[j] = tc * half[j] + x0[j]
        for j in range(ny):
            qr, qi, slide, p_r, p_i = _march_cell(pr[j], pim[j], rate_re[j], rate_im[j], step[j], bound[j])
            pr[j] = p_r
            pim[j] = p_i
            sum_x[j] += p_r * dxs[j]
            sum_y[j] += p_i * dxs[j]
            sum_m[j] += (arm[j] * p_i - y[j] * p_r) * dxs[j]
    for j in range(ny):
        fx += sum_x[j] * dy
        fy += sum_y[j] * dy
        mz += sum_m[j] * dy
    return fx, fy, mz


@kernel
def _fastsim_patches(a, b, xi, eta, phi, G, c11, c22, c23, y, x0, half, amp, dy, shape, mu_c, cell_t,
                     cell_tmid, cell_h, trx, tr_y, sx, sy, stick, fx, fy, mz):
    for k in range(a.shape[0]):
        fx[k], fy[k], mz[k] = fastsim_strips(a[k], b[k], xi[k], eta[k], phi[k], G, c11[k], c22[k], c23[k], y[k],
                                             x0[k], half[k], amp[k], dy[k], shape, mu_c[k], cell_t, cell_tmid,
                                             cell_h, trx[k], tr_y[k], sx[k], sy[k], stick[k], True)


@lru_cache(maxsize=32)
def _parabolic_strip_weights(ny: int):
    u = -1.0 + (2.0 * np.arange(ny) + 1.0) / ny
    w2 = 1.0 - u * u
    load = np.sum(w2 * np.sqrt(w2)) * (2.0 / ny) * (4.0 / 3.0)   # per unit a b and unit amplitude
    out = w2 / load
    out.setflags(write=False)
    return out


def _bound_amplitude(normal: NormalSolution, bound: str):
    """Per-strip amplitude of the traction-bound pressure and the matching cell shape selector."""
    if bound == "elliptic":
        return normal.amplitude, "ell"
    if bound != "parabolic":
        raise ValueError(f"fastsim: bound = {bound!r}, expected one of {BOUNDS}")
    if normal.elliptic:
        # Kalker's 2 Fn/(pi a b)(1 - y^2/b^2) per strip (y/b fixed by ny), rescaled so that the strip sum
        # equals Fn exactly: sum_j (1 - u_j^2) a sqrt(1 - u_j^2) (2b/ny) (4/3) = a b * const
        u2 = _parabolic_strip_weights(normal.ny)
        ab = np.maximum(normal.semi_axis_a * normal.semi_axis_b, 1e-300)
        amp = (normal.normal_force / ab)[:, None] * u2
    else:
        amp = normal.amplitude * (3.0 * np.pi / 8.0)
    return amp, "par"


def traction_bound_pressure(normal: NormalSolution, grid: CellGrid, bound: str):
    """Pressure used as FASTSIM traction bound: Kalker's parabolic one or the elliptic pressure (Pa, (P, ny, nx)).

    For Hertz patches the parabolic bound is Kalker's ``2 Fn/(pi a b)(1 - x^2/a^2 - y^2/b^2)``; for
    non-elliptic patches each strip carries a parabola with the same load as its semi-elliptic pressure
    (amplitude ``3 pi/8`` times the strip peak). Both integrate to the normal force on the grid.
    """
    amp, kind = _bound_amplitude(normal, bound)
    return amp[:, :, None] * (grid.shape_ell if kind == "ell" else grid.shape_par)


def patch_arrays(normal: NormalSolution, grid: CellGrid, creepage_x, creepage_y, spin, mu, material, coefficients):
    """Contiguous float arrays of the patch loop: creepages (P,), coefficients (P,), strips (P, ny), mu (P, ny, nx)."""
    P, ny, nx = normal.n_patches, normal.ny, grid.nx
    f = lambda v: np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), (P,)))  # noqa: E731
    C = coefficients if coefficients is not None else creep_coefficients(normal.semi_axis_a, normal.semi_axis_b,
                                                                         material.nu)
    x0 = np.zeros((P, ny)) if normal.x0 is None else np.ascontiguousarray(normal.x0, dtype=float)
    mu_c = np.ascontiguousarray(np.broadcast_to(np.asarray(mu, dtype=float), (P, ny, nx)))
    return dict(a=f(normal.semi_axis_a), b=f(normal.semi_axis_b), xi=f(creepage_x), eta=f(creepage_y),
                phi=f(spin), c11=f(C["C11"]), c22=f(C["C22"]), c23=f(C["C23"]),
                y=np.ascontiguousarray(normal.y, dtype=float), x0=x0,
                half=np.ascontiguousarray(normal.half_length, dtype=float), dy=f(normal.dy), mu_c=mu_c)


def fastsim(normal: NormalSolution, grid: CellGrid, creepage_x, creepage_y, spin, mu, material,
            bound: str = "parabolic", coefficients=None, distributions: bool = False):
    """Solve the tangential problem with FASTSIM (Kalker 1982), one :func:`fastsim_strips` call per patch.

    Parameters
    ----------
    normal : NormalSolution
    grid : CellGrid
        Grid of ``normal`` (see :func:`vtsim.contact.normal.cell_grid`).
    creepage_x, creepage_y : ndarray (P,), -
    spin : ndarray (P,), 1/m
    mu : float or ndarray, -
        Friction per cell, broadcastable to (P, ny, nx).
    material : Material
    bound : {"parabolic", "elliptic"}
        Traction bound.
    coefficients : dict, optional
        Kalker coefficients of the (equivalent) ellipse; computed when omitted.
    distributions : bool
        Also return the traction and slip distributions.

    Returns
    -------
    dict
        ``force_x``, ``force_y``, ``spin_moment`` (P,) on the wheel; with ``distributions`` also
        ``traction_x``, ``traction_y`` (Pa), ``slip_x``, ``slip_y`` (per unit speed, -), ``stick`` (bool),
        arrays (P, ny, nx).
    """
    amp, kind = _bound_amplitude(normal, bound)
    shape = np.ascontiguousarray(grid.shape_ell if kind == "ell" else grid.shape_par)
    arr = patch_arrays(normal, grid, creepage_x, creepage_y, spin, mu, material, coefficients)
    P, ny, nx = normal.n_patches, normal.ny, grid.nx
    out = np.empty((5, P, ny, nx))
    fx, fy, mz = np.empty(P), np.empty(P), np.empty(P)
    _fastsim_patches(arr["a"], arr["b"], arr["xi"], arr["eta"], arr["phi"], float(material.G), arr["c11"],
                     arr["c22"], arr["c23"], arr["y"], arr["x0"], arr["half"], np.ascontiguousarray(amp, float),
                     arr["dy"], shape, arr["mu_c"], np.ascontiguousarray(grid.t), np.ascontiguousarray(grid.t_mid),
                     np.ascontiguousarray(grid.h_fac), out[0], out[1], out[2], out[3], out[4], fx, fy, mz)
    res = {"force_x": fx, "force_y": fy, "spin_moment": mz}
    if distributions:
        res.update(traction_x=out[0], traction_y=out[1], slip_x=out[2], slip_y=out[3], stick=out[4] > 0.5)
    return res
