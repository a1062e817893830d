"""The per-patch chain of a contact model: normal contact, creep coefficients, friction, tangential contact.

One compiled function, :func:`solve_patch`, runs the whole chain for one contact patch by calling the kernels of
the model modules (:mod:`~vtsim.contact.hertz`, :mod:`~vtsim.contact.kik_piotrowski`,
:mod:`~vtsim.contact.kalker`, :mod:`~vtsim.contact.friction`, :mod:`~vtsim.contact.fastsim`,
:mod:`~vtsim.contact.fastrip`, :mod:`~vtsim.contact.polach`, :mod:`~vtsim.contact.shen`). It is the only place
where the models are put together: :meth:`vtsim.contact.ContactModel.solve` loops over the patches of a call with
:func:`solve_batch`, and the vehicle's wheel–rail element calls :func:`solve_patch` for every loaded contact slot.

Conventions of the arguments:

* ``code``: integer array ``[normal model, tangential model]`` (:data:`NORMAL_CODES`, :data:`TANGENTIAL_CODES`);
* ``st``: float settings, indexed by the ``S_*`` constants (shear modulus, Poisson ratio, ``E*``, Polach 2005
  ``k_A``, ``k_S``, FASTSIM bound, virtual-penetration factor);
* ``tabs``: the constant tables of :class:`ModelTables`;
* ``fr``: the friction arrays of :func:`vtsim.contact.friction.pack_frictions`;
* ``ws``: the work arrays of :meth:`ModelTables.workspace`, which also receive the strip solution and the cell
  distributions of the patch (tractions, slips, stick flags, friction);
* ``out``: the per-patch results, indexed by the ``P_*`` constants.

Inputs are in the patch's own frame: ``y`` of the contact plane pointing the way the rail-profile coordinate grows
(towards the rail's field side); the caller mirrors a right wheel (see :mod:`vtsim.engine.wheel_rail`).
"""
from __future__ import annotations

import math

import numpy as np

from vtsim._jit import kernel
from vtsim.contact.fastrip import fastrip_strips
from vtsim.contact.fastsim import fastsim_strips
from vtsim.contact.friction import (F_CONST, F_MU0, grid_friction, grid_mean_friction, pack_frictions,
                                   patch_friction)
from vtsim.contact.hertz import _LOG_G, _LOG_R, hertz_patch
from vtsim.contact.kalker import _T_NODES, coefficient_table, creep_coefficients_patch, kalker_linear_patch
from vtsim.contact.kik_piotrowski import strip_normal_patch, work_size
from vtsim.contact.polach import polach_patch
from vtsim.contact.shen import shen_patch

#: Codes of the normal models.
HERTZ, KIK_PIOTROWSKI, MKP_YAW = 0, 1, 2
NORMAL_CODES = {"hertz": HERTZ, "kik_piotrowski": KIK_PIOTROWSKI, "mkp_yaw": MKP_YAW}
#: Codes of the tangential models.
KALKER_LINEAR, FASTSIM, POLACH, SHEN_HEDRICK_ELKINS, FASTRIP, FASTRIP_YAW = 0, 1, 2, 3, 4, 5
TANGENTIAL_CODES = {"kalker_linear": KALKER_LINEAR, "fastsim": FASTSIM, "polach": POLACH, "polach2005": POLACH,
                    "shen_hedrick_elkins": SHEN_HEDRICK_ELKINS, "fastrip": FASTRIP, "fastrip_yaw": FASTRIP_YAW}

#: Indices of the float settings ``st``.
S_G, S_NU, S_E_STAR, S_K_A, S_K_S, S_PARABOLIC, S_EPSILON = range(7)
N_SETTINGS = 7

#: Indices of the per-patch results ``out``: normal force (N), penetration (m), semi-axes of the (equivalent)
#: ellipse (m), peak pressure (Pa), tangential forces on the wheel (N), spin moment (N m), pressure-weighted
#: friction (-), strip width (m).
P_NORMAL_FORCE, P_PENETRATION, P_SEMI_AXIS_A, P_SEMI_AXIS_B, P_PEAK_PRESSURE, P_FORCE_X, P_FORCE_Y, \
    P_SPIN_MOMENT, P_FRICTION_MEAN, P_STRIP_WIDTH = range(10)
N_OUT = 10

#: Indices of the work arrays ``ws``: strips (ny,) ``y``, ``x0``, half-length, amplitude, bound amplitude;
#: cells (ny, nx) friction, traction x/y, slip x/y, stick; then the scratch of the kernels.
(W_Y, W_X0, W_HALF, W_AMP, W_AMP_BOUND, W_MU, W_TX, W_TY, W_SX, W_SY, W_STICK, W_GRID_WORK, W_LOG_WORK,
 W_LOG_BITS, W_LOG_K, W_G_R, W_A_K, W_EDGES_X, W_WEIGHT, W_INFLUENCE, W_SEPARATION) = range(21)


class ModelTables:
    """The constant tables and the workspace of one contact model configuration (built once, reused).

    Parameters
    ----------
    normal, tangential : str
        Model names.
    material : vtsim.contact.Material
    nx, ny : int
        Cells per strip, strips per patch.
    frictions : sequence of FrictionModel
    options : dict
        ``bound``, ``k_A``, ``k_S``, ``epsilon``.
    n_geometry_strips : int
        Length of the geometry strip arrays of a strip-based normal model (0 for Hertz).
    """

    def __init__(self, normal, tangential, material, nx, ny, frictions, options, n_geometry_strips=0):
        from vtsim.contact.fastsim import _parabolic_strip_weights
        from vtsim.contact.normal import _hertz_strip_constants, grid_constants

        self.code = np.array([NORMAL_CODES[normal], TANGENTIAL_CODES[tangential]], dtype=np.int64)
        k_A = float(options.get("k_A", 1.0)) if tangential == "polach2005" else 1.0
        k_S = float(options.get("k_S", 1.0)) if tangential == "polach2005" else 1.0
        st = np.zeros(N_SETTINGS)
        st[S_G], st[S_NU], st[S_E_STAR] = material.G, material.nu, material.E_star
        st[S_K_A], st[S_K_S] = k_A, k_S
        st[S_PARABOLIC] = float(options.get("bound", "parabolic") == "parabolic")
        st[S_EPSILON] = float(options.get("epsilon", 0.55))
        self.settings = st
        u, w, ws = _hertz_strip_constants(ny)
        strip_c = np.ascontiguousarray(np.stack([u, w, ws, _parabolic_strip_weights(ny)]))
        edges, t, shape_ell, shape_par, t_mid, h_fac = grid_constants(nx)
        cell_c = np.ascontiguousarray(np.stack([t, t_mid, h_fac, shape_ell, shape_par]))
        self.tables = (np.ascontiguousarray(_LOG_R), np.ascontiguousarray(_LOG_G), np.ascontiguousarray(_T_NODES),
                       coefficient_table(material.nu), strip_c, cell_c, np.ascontiguousarray(edges))
        self.friction = pack_frictions(tuple(frictions))
        self.nx, self.ny = int(nx), int(ny)
        self.n_geometry_strips = int(n_geometry_strips)

    def workspace(self):
        """A fresh tuple of work arrays for :func:`solve_patch` (one per concurrent caller)."""
        nx, ny = self.nx, self.ny
        strips = self.code[0] != HERTZ
        nf, ni, nk = work_size(nx, ny) if strips else (1, 1, 2)
        m = max(self.n_geometry_strips, 2)
        return (np.zeros(ny), np.zeros(ny), np.zeros(ny), np.zeros(ny), np.zeros(ny),
                np.zeros((ny, nx)), np.zeros((ny, nx)), np.zeros((ny, nx)), np.zeros((ny, nx)), np.zeros((ny, nx)),
                np.zeros((ny, nx)), np.zeros((4, ny, nx)), np.zeros(nf), np.zeros(ni, dtype=np.int64),
                np.zeros(nk), np.zeros(m), np.zeros(m), np.zeros((ny, nx + 1)), np.zeros((ny, nx)), np.zeros(ny),
                np.zeros(ny))


@kernel
def solve_patch(code, st, tabs, fr, pen, A, B, xi, eta, phi, speed, rail_y, track_s, kf, sy, sgap, sx0, sR, sA,
                use_sA, ws, out, cells):
    """Normal and tangential contact of one patch (see the module docstring for the arguments).

    ``pen`` approach (m); ``A``, ``B`` gap curvatures at the contact point (1/m; ``A`` also scales the strips'
    longitudinal curvature of the strip models); ``xi``, ``eta`` (-), ``phi`` (1/m) creepages; ``speed`` rolling
    speed (m/s); ``rail_y`` contact position on the rail profile and ``track_s`` along the track (m), for the
    friction of model ``kf``; ``sy``, ``sgap``, ``sx0``, ``sR`` (and ``sA`` with ``use_sA``) the geometry strips of
    a strip-based normal model. With ``cells`` (bool) the tangential models of the cell grid leave their cell
    distributions in ``ws`` (a FASTSIM patch costs about half as much without them).
    """
    log_r, log_g, t_nodes, ktab, strip_c, cell_c, edges = tabs
    fs, fpy, fpm, fpoff, fz, fzoff = fr
    nmod = code[0]
    tang = code[1]
    G, nu, E_star = st[S_G], st[S_NU], st[S_E_STAR]
    parabolic = st[S_PARABOLIC] > 0.5
    ys, x0s, a_s, amps, amp_b = ws[W_Y], ws[W_X0], ws[W_HALF], ws[W_AMP], ws[W_AMP_BOUND]
    mu_c, px, py, sxs, sys_, stick = ws[W_MU], ws[W_TX], ws[W_TY], ws[W_SX], ws[W_SY], ws[W_STICK]
    ny = ys.shape[0]
    nx = mu_c.shape[1]
    # ---- normal contact
    if nmod == HERTZ:
        Fn, d, a, b, p0 = hertz_patch(pen, A, B, E_star, log_r, log_g)
        # the Hertz strips (vtsim.contact.normal.hertz_normal)
        for j in range(ny):
            ys[j] = b * strip_c[0, j]
            a_s[j] = a * strip_c[1, j]
            amps[j] = p0 * strip_c[2, j]
            x0s[j] = 0.0
        dys = b * (2.0 / ny)
    else:
        Fn, d, a, b, p0, dys, y_lo, y_hi = strip_normal_patch(
            pen, A, sy, sgap, sx0, sR, sA, use_sA, nmod == MKP_YAW, st[S_EPSILON], E_star, edges, cell_c[3], ys,
            x0s, a_s, amps, ws[W_LOG_WORK], ws[W_LOG_BITS], ws[W_LOG_K], ws[W_G_R], ws[W_A_K], ws[W_EDGES_X],
            ws[W_WEIGHT], ws[W_INFLUENCE], ws[W_SEPARATION])
    c11, c22, c23, c33 = creep_coefficients_patch(a, b, nu, t_nodes, ktab)
    # ---- tangential contact
    grid = tang == FASTSIM or tang == FASTRIP or tang == FASTRIP_YAW
    if grid:
        grid_friction(mu_c, kf, rail_y, 1.0, track_s, speed, xi, eta, phi, ys, x0s, a_s, cell_c[0], fs, fpy, fpm,
                      fpoff, fz, fzoff)
        if tang == FASTSIM:
            if nmod == HERTZ and parabolic:
                # Kalker's parabolic bound 2 Fn/(pi a b)(1 - x^2/a^2 - y^2/b^2), strip sums rescaled onto Fn
                ab = max(a * b, 1e-300)
                for j in range(ny):
                    amp_b[j] = (Fn / ab) * strip_c[3, j]
            elif parabolic:
                # a non-elliptic patch: per strip a parabola with the load of its semi-ellipse
                for j in range(ny):
                    amp_b[j] = amps[j] * (3.0 * math.pi / 8.0)
            else:
                for j in range(ny):
                    amp_b[j] = amps[j]
            fx, fy, mz = fastsim_strips(a, b, xi, eta, phi, G, c11, c22, c23, ys, x0s, a_s, amp_b, dys,
                                        cell_c[4] if parabolic else cell_c[3], mu_c, cell_c[0], cell_c[1],
                                        cell_c[2], px, py, sxs, sys_, stick, cells)
        else:
            fx, fy, mz = fastrip_strips(a, b, xi, eta, phi, G, nu, c11, c22, c23, ys, x0s, a_s, amps, dys, mu_c,
                                        tang == FASTRIP_YAW, edges, cell_c[0], cell_c[1], cell_c[2], cell_c[3],
                                        px, py, sxs, sys_, stick, ws[W_GRID_WORK], cells)
        # one constant friction: its value (the pressure-weighted mean of equal values)
        mu_mean = fs[kf, F_MU0] if fs[kf, F_CONST] > 0.5 else grid_mean_friction(mu_c, amps, a_s, dys, cell_c[3])
    else:
        mu_mean = patch_friction(kf, rail_y, track_s, speed, xi, eta, fs, fpy, fpm, fpoff, fz, fzoff)
        if tang == KALKER_LINEAR:
            fx, fy, mz = kalker_linear_patch(a, b, xi, eta, phi, G, c11, c22, c23, c33)
        elif tang == POLACH:
            fx, fy, mz = polach_patch(Fn, a, b, xi, eta, phi, mu_mean, G, c11, c22, c23, c33, st[S_K_A], st[S_K_S])
        else:
            fx, fy, mz = shen_patch(Fn, a, b, xi, eta, phi, mu_mean, G, c11, c22, c23, c33)
    if not Fn > 0:
        fx, fy, mz = 0.0, 0.0, 0.0
    out[P_NORMAL_FORCE] = Fn
    out[P_PENETRATION] = d
    out[P_SEMI_AXIS_A] = a
    out[P_SEMI_AXIS_B] = b
    out[P_PEAK_PRESSURE] = p0
    out[P_FORCE_X] = fx
    out[P_FORCE_Y] = fy
    out[P_SPIN_MOMENT] = mz
    out[P_FRICTION_MEAN] = mu_mean
    out[P_STRIP_WIDTH] = dys


#: Indices of the per-patch strip arrays of :func:`solve_batch` (``strips``, (P, 4, ny)).
STRIP_Y, STRIP_X0, STRIP_HALF, STRIP_AMP = range(4)
#: Indices of the per-patch cell arrays of :func:`solve_batch` (``cells``, (P, 6, ny, nx)).
CELL_TX, CELL_TY, CELL_SX, CELL_SY, CELL_STICK, CELL_MU = range(6)


@kernel
def solve_batch(code, st, tabs, fr, pen, A, B, xi, eta, phi, speed, rail_y, track_s, kf, sy, sgap, sx0, sR, sA,
                use_sA, ws, out, strips, cells, with_cells):
    """:func:`solve_patch` for ``P`` patches: inputs (P,) (strips (P, m)), results into ``out`` (N_OUT, P), the
    strips of the normal solution into ``strips`` (P, 4, ny) and, with ``with_cells``, the cell distributions
    into ``cells`` (P, 6, ny, nx)."""
    P = pen.shape[0]
    res = np.zeros(N_OUT)
    for p in range(P):
        solve_patch(code, st, tabs, fr, pen[p], A[p], B[p], xi[p], eta[p], phi[p], speed[p], rail_y[p], track_s[p],
                    kf[p], sy[p], sgap[p], sx0[p], sR[p], sA[p], use_sA, ws, res, with_cells)
        for r in range(N_OUT):
            out[r, p] = res[r]
        ny = ws[W_Y].shape[0]
        for j in range(ny):
            strips[p, STRIP_Y, j] = ws[W_Y][j]
            strips[p, STRIP_X0, j] = ws[W_X0][j]
            strips[p, STRIP_HALF, j] = ws[W_HALF][j]
            strips[p, STRIP_AMP, j] = ws[W_AMP][j]
        if with_cells:
            nx = ws[W_MU].shape[1]
            for j in range(ny):
                for i in range(nx):
                    cells[p, CELL_TX, j, i] = ws[W_TX][j, i]
                    cells[p, CELL_TY, j, i] = ws[W_TY][j, i]
                    cells[p, CELL_SX, j, i] = ws[W_SX][j, i]
                    cells[p, CELL_SY, j, i] = ws[W_SY][j, i]
                    cells[p, CELL_STICK, j, i] = ws[W_STICK][j, i]
                    cells[p, CELL_MU, j, i] = ws[W_MU][j, i]
