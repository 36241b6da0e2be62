"""Bordered Newton iteration in plain NumPy for the linear-in-Qn eigenproblem.

Used for the second-mesh error estimate (no CasADi graph is built for the finer
mesh).  The system is ``(L0 - Q L1) Y = 0``, ``cᵀY = 1``; its Jacobian with
respect to ``(Y, Q)`` is the bordered matrix ``[[L0 - Q L1, -L1 Y], [cᵀ, 0]]``,
nonsingular at a simple eigenvalue.
"""

from __future__ import annotations

import numpy as np

from ..errors import NumericalError

__all__ = ["bordered_newton"]


def bordered_newton(L0: np.ndarray, L1: np.ndarray, Y: np.ndarray, Q: float, c: np.ndarray,
                    *, tol: float = 1e-14, max_iter: int = 12) -> tuple[float, np.ndarray, float]:
    """Newton on the bordered system from ``(Y, Q)``.

    Returns
    -------
    Q : float
        Converged eigenvalue.
    Y : ndarray
        Eigenvector with ``cᵀY = 1``.
    last_step : float
        |ΔQ| of the last Newton step (an estimate of the remaining error).

    Raises
    ------
    NumericalError
        No convergence to ``tol`` (relative in Q) within ``max_iter``.
    """
    n = L0.shape[0]
    J = np.zeros((n + 1, n + 1))
    J[n, :n] = c
    step = np.inf
    for it in range(max_iter):
        L = L0 - Q * L1
        r = np.concatenate([L @ Y, [c @ Y - 1.0]])
        J[:n, :n] = L
        J[:n, n] = -(L1 @ Y)
        d = np.linalg.solve(J, -r)
        Y = Y + d[:n]
        Q = Q + d[n]
        step = abs(d[n])
        if step <= tol * max(abs(Q), 1e-300) and np.max(np.abs(d[:n])) <= 1e-10:
            return float(Q), Y, float(step)
    raise NumericalError("bordered Newton (second mesh) did not converge",
                         {"iterations": max_iter, "last_step_Qn": step, "Qn": float(Q)})
