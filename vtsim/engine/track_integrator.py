"""Time integration of a linear flexible track window beside the vehicle's implicit solver.

The track's equations are ``M q_tt + C q_t + K q = f`` with constant sparse matrices
(:class:`vtsim.track.structure.TrackStructure`) and the wheel loads ``f``. They are integrated by the
generalised-alpha method in the form Exudyn's implicit solver uses for the vehicle (Arnold and Brüls, "Convergence
of the generalized-alpha scheme for constrained mechanical systems", Multibody System Dynamics 18, 2007, eqs. 8-10;
the parameters from the spectral radius by Chung and Hulbert, "A time integration algorithm for structural dynamics
with improved numerical dissipation: the generalized-alpha method", J. Appl. Mech. 60, 1993), with the same step and
spectral radius, and equilibrium at the end of each step:

    q_{n+1} = q_n + h v_n + h^2 (1/2 - beta) a_n + h^2 beta a_{n+1}
    v_{n+1} = v_n + h (1 - gamma) a_n + h gamma a_{n+1}
    (1 - alpha_m) a_{n+1} + alpha_m a_n = (1 - alpha_f) q_tt_{n+1} + alpha_f q_tt_n
    M q_tt_{n+1} + C v_{n+1} + K q_{n+1} = f_{n+1}

Solved for ``a_{n+1}``, the step is one linear system with the constant, symmetric positive definite matrix
``A = M (1 - alpha_m) / (1 - alpha_f) + h gamma C + h^2 beta K``: factorised once (:class:`SparseFactor`), each
solve is a compiled forward and back substitution. A step is split in two so that the vehicle's solver can
iterate on the wheel loads alone: :meth:`TrackIntegrator.predict` (the step without this step's wheel loads) and
:meth:`TrackIntegrator.commit` (the converged loads added: ``a_{n+1} = a0 + A^-1 f``).
"""
from __future__ import annotations

import numpy as np

from vtsim._jit import kernel


def generalized_alpha_parameters(spectral_radius: float):
    """``(alpha_m, alpha_f, beta, gamma)`` of the generalised-alpha method for the spectral radius at infinity
    ``rho`` (Chung and Hulbert 1993, eqs. 25 and 17-18; the choice of Exudyn's implicit solver):
    ``alpha_m = (2 rho - 1) / (rho + 1)``, ``alpha_f = rho / (rho + 1)``, ``gamma = 1/2 + alpha_f - alpha_m``,
    ``beta = (gamma + 1/2)^2 / 4``. ``rho = 1`` is the trapezoidal rule (Newmark, beta = 1/4, gamma = 1/2)."""
    rho = float(spectral_radius)
    if not 0.0 <= rho <= 1.0:
        raise ValueError(f"spectral radius {rho}: between 0 and 1")
    alpha_m = (2.0 * rho - 1.0) / (rho + 1.0)
    alpha_f = rho / (rho + 1.0)
    gamma = 0.5 + alpha_f - alpha_m
    return alpha_m, alpha_f, 0.25 * (gamma + 0.5) ** 2, gamma


class SparseFactor:
    """``A x = b`` for a sparse symmetric positive definite ``A``: SuperLU's factors with a symmetric minimum-degree
    ordering and diagonal pivots (``P_r A P_c = L U``; for the slab track's window a third of the nonzeros of a
    banded factor after reverse Cuthill-McKee), solved by compiled row-oriented substitutions
    (:func:`factor_solve`; faster here than by columns or by bands)."""

    def __init__(self, A):
        import scipy.sparse as sp
        from scipy.sparse.linalg import splu

        lu = splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
        L = sp.tril(lu.L, -1).tocsr()                  # L has a unit diagonal
        U = lu.U.tocsr()
        upper = sp.triu(U, 1).tocsr()
        self._arrays = (L.indptr.astype(np.int64), L.indices.astype(np.int64), L.data.astype(float),
                        upper.indptr.astype(np.int64), upper.indices.astype(np.int64), upper.data.astype(float),
                        np.ascontiguousarray(U.diagonal(), dtype=float), lu.perm_r.astype(np.int64),
                        lu.perm_c.astype(np.int64))
        self.n = A.shape[0]
        self.nnz = L.nnz + U.nnz

    @property
    def arrays(self):
        """The arguments of :func:`factor_solve` before ``b`` and ``x``."""
        return self._arrays

    def solve(self, b):
        """``A^-1 b`` for a vector ``b`` (n,)."""
        x = np.empty(self.n)
        factor_solve(*self._arrays, np.ascontiguousarray(b, dtype=float), x)
        return x


@kernel
def factor_solve(l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_diag, perm_r, perm_c, b, x):
    """``x = A^-1 b`` from ``P_r A P_c = L U`` (:class:`SparseFactor`: the strict parts of ``L`` (unit lower)
    and ``U`` by rows, the diagonal of ``U``)."""
    n = b.shape[0]
    y = np.empty(n)
    for i in range(n):                                   # P_r b: row perm_r[i] of it is b[i]
        y[perm_r[i]] = b[i]
    for i in range(n):                                   # L z = P_r b
        s = y[i]
        for p in range(l_ptr[i], l_ptr[i + 1]):
            s -= l_val[p] * y[l_idx[p]]
        y[i] = s
    for i in range(n - 1, -1, -1):                       # U w = z
        s = y[i]
        for p in range(u_ptr[i], u_ptr[i + 1]):
            s -= u_val[p] * y[u_idx[p]]
        y[i] = s / u_diag[i]
    for i in range(n):                                   # x = P_c w
        x[i] = y[perm_c[i]]


@kernel
def predict_kernel(q, v, acc, a, h, alpha_m, alpha_f, beta, gamma, ptr, idx, mck, l_ptr, l_idx, l_val, u_ptr, u_idx,
                   u_val, u_diag, perm_r, perm_c, q0, v0, a0):
    """The step of size ``h`` without this step's wheel loads: ``a0 = A^-1 (-M (alpha_m a - alpha_f acc) /
    (1 - alpha_f) - C v* - K q*)`` and the displacements ``q0`` and velocities ``v0`` at its end (module
    docstring), with ``q* = q + h v + h^2 (1/2 - beta) a``, ``v* = v + h (1 - gamma) a``. ``ptr``, ``idx``: the
    rows of the union of the patterns of ``M``, ``C`` and ``K``; ``mck`` (nnz, 3) their values there."""
    n = q.shape[0]
    c_q = h * h * (0.5 - beta)
    c_v = h * (1.0 - gamma)
    hist = np.empty(n)
    for i in range(n):
        hist[i] = (alpha_m * a[i] - alpha_f * acc[i]) / (1.0 - alpha_f)
        q0[i] = q[i] + h * v[i] + c_q * a[i]            # q*, v* (completed below)
        v0[i] = v[i] + c_v * a[i]
    rhs = np.empty(n)
    for i in range(n):
        s = 0.0
        for p in range(ptr[i], ptr[i + 1]):
            j = idx[p]
            s += mck[p, 0] * hist[j] + mck[p, 1] * v0[j] + mck[p, 2] * q0[j]
        rhs[i] = -s
    factor_solve(l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_diag, perm_r, perm_c, rhs, a0)
    for i in range(n):
        q0[i] += h * h * beta * a0[i]
        v0[i] += h * gamma * a0[i]


@kernel
def commit_kernel(g, dofs, N, h, alpha_m, alpha_f, beta, gamma, l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_diag,
                  perm_r, perm_c, a0, q, v, acc, a):
    """End the step with the wheels' loads ``g`` (3 per wheel: lateral and vertical force and moment about the rail
    axis, on the rail's beam axis): ``a_{n+1} = a0 + A^-1 N^T g`` (the consistent nodal loads at the wheels'
    elements ``dofs`` with the shape functions ``N``), then the state ``q, v, acc, a`` moves to the step's end."""
    n = q.shape[0]
    f = np.zeros(n)
    for w in range(dofs.shape[0]):
        for j in range(dofs.shape[1]):
            f[dofs[w, j]] += N[w, 0, j] * g[3 * w] + N[w, 1, j] * g[3 * w + 1] + N[w, 2, j] * g[3 * w + 2]
    da = np.empty(n)
    factor_solve(l_ptr, l_idx, l_val, u_ptr, u_idx, u_val, u_diag, perm_r, perm_c, f, da)
    for i in range(n):
        a_new = a0[i] + da[i]
        q[i] += h * v[i] + h * h * ((0.5 - beta) * a[i] + beta * a_new)
        v[i] += h * ((1.0 - gamma) * a[i] + gamma * a_new)
        acc[i] = ((1.0 - alpha_m) * a_new + alpha_m * a[i] - alpha_f * acc[i]) / (1.0 - alpha_f)
        a[i] = a_new


class TrackIntegrator:
    """The generalised-alpha method on a track window's matrices (module docstring).

    Parameters
    ----------
    structure : vtsim.track.structure.TrackStructure
    coupled : ndarray of int
        The DOFs the wheels can reach: ``A^-1`` is kept dense on them (the track's compliance at the wheels).

    Attributes
    ----------
    q, q_t, q_tt : ndarray (n_dof,)
        State at the end of the last step: displacements (m, rad), velocities, accelerations.
    time : float, s
        Time of that state.
    """

    def __init__(self, structure, coupled):
        n = structure.n_dof
        self.structure = structure
        self.coupled = np.asarray(coupled, dtype=np.int64)
        self.q = np.zeros(n)
        self.q_t = np.zeros(n)
        self.q_tt = np.zeros(n)
        self.a = np.zeros(n)                    # the method's acceleration-like variable
        self.time = 0.0
        self.step = None
        self.method = None
        # M, C and K on the union of their patterns, one row loop for the predictor's right-hand side
        M, C, K = (m.tocsr() for m in (structure.mass, structure.damping, structure.stiffness))
        union = (abs(M) + abs(C) + abs(K)).tocsr()
        union.sort_indices()
        rows = np.repeat(np.arange(n), np.diff(union.indptr))
        values = np.stack([np.asarray(m[rows, union.indices]).ravel() for m in (M, C, K)], axis=1)
        self._mck = (union.indptr.astype(np.int64), union.indices.astype(np.int64), np.ascontiguousarray(values))
        self._solvers = {}
        self.prediction = None

    def configure(self, step: float, spectral_radius: float, start_time: float = 0.0):
        """The vehicle solver's step (s) and spectral radius, and the start time (s)."""
        self.method = generalized_alpha_parameters(spectral_radius)
        self.step = float(step)
        self.time = float(start_time)
        self.prediction = None

    def set_state(self, q, q_t, q_tt=None):
        """Displacements, velocities and (default zero) accelerations; the method's ``a`` starts at ``q_tt``."""
        self.q[:] = q
        self.q_t[:] = q_t
        self.q_tt[:] = 0.0 if q_tt is None else q_tt
        self.a[:] = self.q_tt
        self.prediction = None

    def shift(self, n_periods: int):
        """The state moved back by whole periods of the structure (:meth:`TrackStructure.shift`)."""
        for v in (self.q, self.q_t, self.q_tt, self.a):
            v[:] = self.structure.shift(v, n_periods)
        self.prediction = None

    def rate(self, h: float) -> float:
        """``gamma / (h beta)`` (1/s): the change of a velocity with its displacement within a step ``h``."""
        return self.method[3] / (h * self.method[2])

    def solver(self, h):
        """Factor of ``A`` at step ``h`` and ``A^-1`` on the coupled DOFs, cached per step (Exudyn halves the step
        where Newton fails and grows it again)."""
        key = round(h / self.step, 9)
        hit = self._solvers.get(key)
        if hit is not None:
            return hit
        am, af, beta, gamma = self.method
        s = self.structure
        A = s.mass * ((1.0 - am) / (1.0 - af)) + s.damping * (h * gamma) + s.stiffness * (h * h * beta)
        chol = SparseFactor(A)
        nc = len(self.coupled)
        ainv = np.empty((nc, nc))
        e = np.zeros(s.n_dof)
        for k, d in enumerate(self.coupled):               # columns of A^-1 on the coupled DOFs
            e[d] = 1.0
            ainv[:, k] = chol.solve(e)[self.coupled]
            e[d] = 0.0
        hit = (chol, ainv)
        if len(self._solvers) > 8:
            self._solvers.clear()
        self._solvers[key] = hit
        return hit

    def predict(self, h):
        """The step of size ``h`` without this step's loads (:func:`predict_kernel`); returns a dict with ``h``,
        the predicted displacements and velocities on the coupled DOFs ``q0c``, ``v0c``, ``a0`` and ``ainv``."""
        p = self.prediction
        if p is not None and abs(p["h"] - h) <= 1e-9 * self.step:
            return p
        chol, ainv = self.solver(h)
        am, af, beta, gamma = self.method
        n = self.q.shape[0]
        q0, v0, a0 = np.empty(n), np.empty(n), np.empty(n)
        predict_kernel(self.q, self.q_t, self.q_tt, self.a, float(h), am, af, beta, gamma, *self._mck, *chol.arrays,
                       q0, v0, a0)
        self.prediction = p = {"h": float(h), "a0": a0, "ainv": ainv, "chol": chol,
                               "q0c": q0.take(self.coupled), "v0c": v0.take(self.coupled)}
        return p

    def commit(self, t, g, dofs, N):
        """End the step at ``t`` (s) with the loads ``g`` (3 W,) on the rails at the wheels' elements ``dofs``
        (W, 10) with shape functions ``N`` (W, 3, 10) (:func:`commit_kernel`)."""
        h = float(t) - self.time
        p = self.predict(h)
        am, af, beta, gamma = self.method
        chol = p["chol"]
        commit_kernel(np.ascontiguousarray(g, dtype=float), dofs, N, h, am, af, beta, gamma, *chol.arrays, p["a0"],
                      self.q, self.q_t, self.q_tt, self.a)
        self.time = float(t)
        self.prediction = None
        # the next step, of the same size, while the factor and the state are in the cache (the next evaluation
        # takes it, or predicts again for another step size)
        self.predict(h)
