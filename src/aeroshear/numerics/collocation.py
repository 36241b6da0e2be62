"""Chebyshev collocation of the first-order BVP as CasADi graphs.

The first-order system of :mod:`aeroshear.physics.equations`,
``y' = (A0 + Qn A1) y + Qn g1`` with one homogeneous boundary condition per
state (root or tip), is collocated at the ``N + 1`` Chebyshev–Gauss–Lobatto
points of ``[0, 1]``: for state ``i`` the collocation equation at the end where
state ``i`` is prescribed is replaced by the boundary condition.  The result is
square and, since the system is affine in Qn,

``L(Qn) Y = Qn F``,  ``L(Qn) = L0 - Qn L1``.

Collocating the first-order system (not fourth derivatives) keeps the operator
well conditioned (DESIGN.md §3).  Graphs are built once per (structure, N) and
cached; parameters (the design parameters of the problem) are symbolic inputs,
so exact derivatives come from CasADi's algorithmic differentiation and, for the
divergence root, from the implicit function theorem inside ``rootfinder``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..physics.equations import Structure, coefficients, system_matrices, alpha_eff_row

__all__ = ["chebyshev", "Collocation", "collocation", "barycentric_matrix"]


def chebyshev(N: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev–Gauss–Lobatto nodes on [0, 1] (ascending) and differentiation matrix.

    Parameters
    ----------
    N : int
        Polynomial degree (N + 1 nodes).

    Returns
    -------
    eta : (N+1,) nodes, ``eta[0] = 0``, ``eta[N] = 1``.
    D : (N+1, N+1) matrix with ``(D f)(eta_k) = f'(eta_k)`` for polynomials of degree ≤ N.

    Notes
    -----
    Trefethen, *Spectral Methods in MATLAB* (2000), ch. 6, with the diagonal by
    the negative-sum trick; mapped from [-1, 1] by ``eta = (1 - x)/2``.
    """
    k = np.arange(N + 1)
    x = np.cos(np.pi * k / N)                 # descending on [-1, 1]
    c = np.where((k == 0) | (k == N), 2.0, 1.0) * (-1.0) ** k
    X = x[:, None] - x[None, :]
    Dx = (c[:, None] / c[None, :]) / (X + np.eye(N + 1))
    Dx -= np.diag(Dx.sum(axis=1))
    eta = (1.0 - x) / 2.0                    # ascending on [0, 1]
    D = -2.0 * Dx                            # d/deta = -2 d/dx
    return eta, D


def barycentric_matrix(eta_nodes: np.ndarray, eta_out: np.ndarray) -> np.ndarray:
    """Interpolation matrix from values at Chebyshev–Lobatto nodes to ``eta_out``.

    Barycentric formula (Berrut & Trefethen, SIAM Rev. 46, 2004) with the
    Lobatto weights; exact for polynomials of degree ≤ N.
    """
    N = len(eta_nodes) - 1
    w = (-1.0) ** np.arange(N + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    diff = eta_out[:, None] - eta_nodes[None, :]
    exact = np.isclose(diff, 0.0, atol=1e-15)
    diff[exact] = 1.0
    M = w[None, :] / diff
    M /= M.sum(axis=1, keepdims=True)
    rows = exact.any(axis=1)
    M[rows] = exact[rows].astype(float)
    return M


@dataclass(frozen=True)
class Collocation:
    """Collocated static aeroelastic operator for one structure and mesh.

    Attributes
    ----------
    structure : Structure
    N : int
        Polynomial degree (N + 1 nodes per state).
    eta : ndarray
        Nodes on [0, 1].
    D : ndarray
        Differentiation matrix.
    coeff_fn : casadi.Function
        design parameters p → coefficient vector k (:data:`~aeroshear.physics.equations.COEFFICIENTS`).
    matrices_fn : casadi.Function
        k → (A0, A1, g1, r) with r the α_eff row (eq 2.69).
    residual_fn : casadi.Function
        (Y, Qn, k) → homogeneous residual L(Qn) Y (vector, size n (N+1)).
    divergence_solver : casadi.Function
        rootfinder: unknowns x = [Y; Qn], parameters [k; c] for the bordered
        system ``L(Qn) Y = 0, cᵀY = 1``.
    static_fn : casadi.Function
        (Qn, k) → Y solving ``L(Qn) Y = Qn F``.
    """

    structure: Structure
    N: int
    eta: np.ndarray
    D: np.ndarray
    coeff_fn: ca.Function
    matrices_fn: ca.Function
    residual_fn: ca.Function
    divergence_solver: ca.Function
    static_fn: ca.Function

    @property
    def n(self) -> int:
        return self.structure.n_states

    @property
    def size(self) -> int:
        """Number of collocation unknowns n (N + 1)."""
        return self.n * (self.N + 1)

    def masks(self) -> tuple[np.ndarray, np.ndarray]:
        """(interior mask, boundary mask) of shape (N+1, n)."""
        return _masks(self.structure, self.N)

    def operators(self, k: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Numeric ``L0, L1, F`` with ``(L0 - Qn L1) vec(Y) = Qn F`` (column-major vec)."""
        A0, A1, g1, _ = (np.array(v) for v in self.matrices_fn(k))
        return _assemble(self.structure, self.N, self.D, A0, A1, g1)


def _masks(structure: Structure, N: int):
    n = structure.n_states
    bc = np.zeros((N + 1, n))
    for i in structure.root_states:
        bc[0, i] = 1.0
    for i in structure.tip_states:
        bc[N, i] = 1.0
    return 1.0 - bc, bc


def _assemble(structure, N, D, A0, A1, g1):
    n = structure.n_states
    I = np.eye(N + 1)
    interior, bc = _masks(structure, N)
    w_int = interior.reshape(-1, order="F")
    w_bc = bc.reshape(-1, order="F")
    L0 = w_int[:, None] * (np.kron(np.eye(n), D) - np.kron(A0, I)) + np.diag(w_bc)
    L1 = w_int[:, None] * np.kron(A1, I)
    F = w_int * np.kron(g1.reshape(-1), np.ones(N + 1))
    return L0, L1, F


@lru_cache(maxsize=64)
def collocation(structure: Structure, N: int) -> Collocation:
    """Build (once, cached) the CasADi graphs of the collocated operator.

    Parameters
    ----------
    structure : Structure
        Shape of the equations (plate/beam, warping, lift-slope branch).
    N : int
        Polynomial degree; N + 1 Chebyshev nodes per state.
    """
    n = structure.n_states
    names = structure.parameter_names
    # --- design parameters -> coefficients (pointwise physics in SX)
    p_sx = ca.SX.sym("p", len(names))
    kdict = coefficients(structure, {nm: p_sx[i] for i, nm in enumerate(names)})
    from ..physics.equations import COEFFICIENTS

    k_sx = ca.vertcat(*[kdict[c] for c in COEFFICIENTS])
    coeff_fn = ca.Function("coefficients", [p_sx], [k_sx], ["p"], ["k"])
    # --- coefficients -> matrices
    k_in = ca.SX.sym("k", len(COEFFICIENTS))
    kd = {c: k_in[i] for i, c in enumerate(COEFFICIENTS)}
    A0, A1, g1 = system_matrices(structure, kd)
    r = alpha_eff_row(structure, kd)
    matrices_fn = ca.Function("matrices", [k_in], [A0, A1, g1, r], ["k"], ["A0", "A1", "g1", "r"])

    eta, D = chebyshev(N)
    interior, bc = _masks(structure, N)
    Dm = ca.DM(D)
    # --- homogeneous residual, written in SX: the bordered Newton then runs on an
    #     explicit sparse Jacobian (measured ~2x faster per solve than MX here)
    Ysym = ca.SX.sym("Y", n * (N + 1))
    Q = ca.SX.sym("Qn")
    k = ca.SX.sym("k", len(COEFFICIENTS))
    A0m, A1m, _, _ = matrices_fn(k)
    Y = ca.reshape(Ysym, N + 1, n)
    R = ca.mtimes(Dm, Y) - ca.mtimes(Y, (A0m + Q * A1m).T)
    R = ca.DM(interior) * R + ca.DM(bc) * Y
    res = ca.vec(R)
    residual_fn = ca.Function("residual", [Ysym, Q, k], [res], ["Y", "Qn", "k"], ["r"])

    # --- bordered divergence system  L(Qn) Y = 0,  cᵀ Y = 1
    cvec = ca.SX.sym("c", n * (N + 1))
    x = ca.vertcat(Ysym, Q)
    gx = ca.vertcat(res, ca.dot(cvec, Ysym) - 1.0)
    g_fn = ca.Function("bordered", [x, ca.vertcat(k, cvec)], [gx])
    opts = {"abstol": 1e-11, "abstolStep": 1e-13, "max_iter": 30, "linear_solver": "csparse",
            "error_on_fail": True}
    divergence_solver = ca.rootfinder("divergence", "newton", g_fn, opts)

    # --- static response  L(Qn) Y = Qn F  (dense assembled operator; linear solve)
    Qs = ca.MX.sym("Qn")
    ks = ca.MX.sym("k", len(COEFFICIENTS))
    A0s, A1s, g1s, _ = matrices_fn(ks)
    In = ca.DM.eye(N + 1)
    w_int = ca.DM(interior.reshape(-1, order="F"))
    w_bc = ca.DM(bc.reshape(-1, order="F"))
    Lfull = ca.kron(ca.DM.eye(n), Dm) - ca.kron(A0s + Qs * A1s, In)
    Lfull = ca.diag(w_int) @ Lfull + ca.diag(w_bc)
    F = w_int * ca.kron(g1s, ca.DM.ones(N + 1, 1))
    Ystat = ca.solve(Lfull, Qs * F, "lapacklu", {})
    static_fn = ca.Function("static", [Qs, ks], [Ystat], ["Qn", "k"], ["Y"])
    return Collocation(structure, N, eta, D, coeff_fn, matrices_fn, residual_fn,
                       divergence_solver, static_fn)
