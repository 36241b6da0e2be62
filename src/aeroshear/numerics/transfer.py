"""Exact transfer-matrix backend (matrix exponential) for verification.

For constant coefficients the first-order system ``y' = A y + g`` has the exact
solution ``y(η) = e^{Aη} y(0) + ∫0^η e^{A(η-s)} ds g``, computed with
``scipy.linalg.expm`` of the augmented matrix ``[[A, g], [0, 0]]``.

A single transfer matrix over the whole span loses accuracy when the solution
contains fast exponentials (warping boundary layers, large Qn): the columns of
``e^{A}`` align.  The span is therefore split into K segments (K from the
largest growth rate, so that each segment grows by at most ``e^3``) and the
segment transfer relations are assembled with the boundary conditions into one
square block system ``T(Qn) z = r`` (multiple shooting).  Divergence is a zero
of ``det T(Qn)``; the determinant is taken of the row-equilibrated matrix as
``sign(det) |det|^(1/m)`` — same zeros and signs, O(1) scale — and refined by
Brent's method.  Independent of the collocation code: only the system matrices
are shared.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

from ..errors import NumericalError
from ..physics.equations import Structure

__all__ = ["segments", "shooting_matrix", "scaled_determinant", "divergence_roots",
           "static_response"]


def segments(A: np.ndarray, max_growth: float = 3.0) -> int:
    """Number of segments so that each grows by at most ``e^max_growth``.

    Only growing modes (Re λ > 0) limit the segment length: decaying modes make
    the segment transfer matrix small, not ill-conditioned.
    """
    rate = float(np.max(np.linalg.eigvals(A).real.clip(min=0.0)))
    return max(1, math.ceil(rate / max_growth))


def _flow(A: np.ndarray, g: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray]:
    n = A.shape[0]
    Aug = np.zeros((n + 1, n + 1))
    Aug[:n, :n] = A
    Aug[:n, n] = g
    E = expm(Aug * s)
    return E[:n, :n], E[:n, n]


def shooting_matrix(structure: Structure, A: np.ndarray, g: np.ndarray | None = None,
                    K: int | None = None) -> tuple[np.ndarray, np.ndarray, int]:
    """Block system ``T z = r`` for ``z = [y(η_0), ..., y(η_K)]``, ``η_j = j/K``.

    Rows: root conditions on y_0; ``y_{j+1} - Φ y_j = γ`` per segment; tip
    conditions on y_K.
    """
    n = structure.n_states
    A = np.asarray(A, dtype=float)
    g = np.zeros(n) if g is None else np.asarray(g, dtype=float).reshape(-1)
    K = K or segments(A)
    Phi, gam = _flow(A, g, 1.0 / K)
    m = n * (K + 1)
    T = np.zeros((m, m))
    r = np.zeros(m)
    row = 0
    for i in structure.root_states:
        T[row, i] = 1.0
        row += 1
    for j in range(K):
        T[row:row + n, j * n:(j + 1) * n] = -Phi
        T[row:row + n, (j + 1) * n:(j + 2) * n] = np.eye(n)
        r[row:row + n] = gam
        row += n
    for i in structure.tip_states:
        T[row, K * n + i] = 1.0
        row += 1
    return T, r, K


def scaled_determinant(structure: Structure, A0, A1, Qn: float, K: int | None = None) -> float:
    """``sign(det T) |det T|^(1/m)`` of the row-equilibrated shooting matrix at Qn."""
    T, _, _ = shooting_matrix(structure, np.asarray(A0) + Qn * np.asarray(A1), K=K)
    T = T / np.linalg.norm(T, axis=1, keepdims=True)
    sign, logdet = np.linalg.slogdet(T)
    return float(sign * math.exp(logdet / T.shape[0]))


def divergence_roots(structure: Structure, A0, A1, Qn_max: float, roots: int = 1,
                     n_scan: int = 1500) -> list[tuple[float, float]]:
    """Lowest positive divergence roots by determinant scan and Brent refinement.

    Parameters
    ----------
    structure : Structure
    A0, A1 : array_like
        System matrices (``A = A0 + Qn A1``).
    Qn_max : float
        Upper end of the search [-].
    roots : int
        How many roots (lowest first).
    n_scan : int
        Scan points (half geometric from 1e-6 Qn_max, half linear); roots closer
        than the scan spacing may be missed — this backend is for verification.

    Returns
    -------
    list of (Qn, bracket_width)
    """
    A0 = np.asarray(A0, dtype=float)
    A1 = np.asarray(A1, dtype=float)
    grid = np.unique(np.concatenate([np.geomspace(1e-6 * Qn_max, Qn_max, n_scan // 2),
                                     np.linspace(0.0, Qn_max, n_scan // 2)]))
    K = segments(A0 + Qn_max * A1)
    f = lambda q: scaled_determinant(structure, A0, A1, q, K)  # noqa: E731
    found: list[tuple[float, float]] = []
    prev_q, prev_v = grid[0], f(grid[0])
    for q in grid[1:]:
        v = f(q)
        if prev_v * v < 0.0:
            root, res = brentq(f, prev_q, q, xtol=1e-300, rtol=8.9e-16, maxiter=300,
                               full_output=True)
            if not res.converged:
                raise NumericalError("exact divergence: Brent iteration did not converge",
                                     {"bracket": (prev_q, q)})
            found.append((float(root), 8.9e-16 * abs(root)))
            if len(found) >= roots:
                break
        prev_q, prev_v = q, v
    return found


def static_response(structure: Structure, A, g, eta: np.ndarray) -> np.ndarray:
    """Exact solution of ``y' = A y + g`` with the homogeneous BCs, at ``eta``.

    Returns
    -------
    Y : (len(eta), n) array.
    """
    n = structure.n_states
    A = np.asarray(A, dtype=float)
    g = np.asarray(g, dtype=float).reshape(-1)
    T, r, K = shooting_matrix(structure, A, g)
    z = np.linalg.solve(T, r).reshape(K + 1, n)
    out = np.empty((len(eta), n))
    for j, s in enumerate(np.asarray(eta, dtype=float)):
        seg = min(int(s * K), K - 1)
        Phi, gam = _flow(A, g, s - seg / K)
        out[j] = Phi @ z[seg] + gam
    return out
