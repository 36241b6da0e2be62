"""Natural modes of the shear-deformable wing (free vibration, eqs 2.19-2.23, Qn = 0).

The collocated generalized eigenproblem ``(Mi ⊗ I) G f = -(1/λ) f`` of
:class:`~aeroshear.numerics.dynamic.DynamicOperator` gives all modes at once;
each frequency carries a two-mesh error estimate (degree N and N + 8), floored at the
roundoff of the eigenproblem (:data:`~aeroshear.numerics.refinement.ROUNDOFF_RTOL`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import NumericalError
from ..model import Problem
from ..numerics.dynamic import DynamicOperator, dynamic_operator
from ..numerics.refinement import ROUNDOFF_RTOL

__all__ = ["ModesResult", "mode_labels", "mode_shapes", "natural_modes"]

_ORD = {1: "1st", 2: "2nd", 3: "3rd"}


@dataclass(frozen=True)
class ModesResult:
    """Natural modes, ascending.

    Attributes
    ----------
    omega : ndarray
        Circular frequencies [rad/s], from the finer of the two meshes (degree N + 8).
    error_estimate : ndarray
        max(|ω_N - ω_{N+8}| / ω, ROUNDOFF_RTOL) [-] per mode: the two-mesh difference,
        never below the roundoff floor (64 ulp).
    labels : tuple of str
        "1st bending", "1st torsion", … (by the share of kinetic energy in plunge).
    eta : ndarray
        Output stations η = y/l.
    h_over_c, theta : ndarray (n_modes × n_eta)
        Mode shapes, normalized to a maximum |h/c| or |θ| [rad] of 1 (sign: tip value
        of the larger one positive).
    plunge_energy : ndarray
        Share of the modal kinetic energy in plunge (about the elastic axis) [-].
    nodes : int
    """

    omega: np.ndarray
    error_estimate: np.ndarray
    labels: tuple[str, ...]
    eta: np.ndarray
    h_over_c: np.ndarray
    theta: np.ndarray
    plunge_energy: np.ndarray
    nodes: int

    @property
    def frequency_Hz(self) -> np.ndarray:
        return self.omega / (2.0 * math.pi)


def mode_shapes(op: DynamicOperator, F: np.ndarray, eta_out: np.ndarray, chord: float,
                semi_span: float) -> tuple[np.ndarray, np.ndarray]:
    """h/c and θ at ``eta_out`` of load vectors ``F`` (columns; complex allowed)."""
    B = op.mesh.interpolation(eta_out)
    H, TH = [], []
    for j in range(F.shape[1]):
        Y = op.state(F[:, j])
        H.append(B @ Y[:, 0] * semi_span / chord)
        TH.append(B @ Y[:, 4])
    return np.array(H), np.array(TH)


def _plunge_share(op: DynamicOperator, h_over_c, theta, chord: float,
                  semi_span: float) -> np.ndarray:
    """Share of kinetic energy in plunge (m h² against I_θ θ², per unit mass)."""
    m, I = 1.0, op.dk["r2"] * semi_span**2
    h = np.asarray(h_over_c) * chord
    th = np.asarray(theta)
    eh = m * np.sum(np.abs(h) ** 2, axis=1)
    et = I * np.sum(np.abs(th) ** 2, axis=1)
    return eh / (eh + et)


def mode_labels(plunge_energy: np.ndarray) -> tuple[str, ...]:
    """Names "1st bending", "1st torsion", … from the plunge energy shares."""
    counts = {"bending": 0, "torsion": 0}
    out = []
    for share in plunge_energy:
        kind = "bending" if share >= 0.5 else "torsion"
        counts[kind] += 1
        i = counts[kind]
        out.append(f"{_ORD.get(i, f'{i}th')} {kind}")
    return tuple(out)


def natural_modes(problem: Problem, count: int | None = None, eta_out=None) -> ModesResult:
    """Lowest natural modes of ``problem`` with two-mesh error estimates.

    Parameters
    ----------
    problem : Problem
        Needs ``problem.inertia``.
    count : int, optional
        Number of modes (default ``problem.analysis.modes``).
    eta_out : array, optional
        Output stations (default ``problem.analysis.output_points`` equally spaced).

    Raises
    ------
    NumericalError
        If fewer than ``count`` modes are resolved on the mesh.
    """
    count = count or problem.analysis.modes
    N = problem.analysis.nodes
    eta_out = np.linspace(0.0, 1.0, problem.analysis.output_points) if eta_out is None \
        else np.asarray(eta_out, dtype=float)
    op = dynamic_operator(problem, N)
    op2 = dynamic_operator(problem, N + 8)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam, F = op.modes()
        lam2, _ = op2.modes()
    if len(lam) < count or len(lam2) < count:
        raise NumericalError("fewer natural modes resolved than asked for",
                             {"asked": count, "found": min(len(lam), len(lam2)), "nodes": N})
    om, om2 = op.omega(lam[:count]), op2.omega(lam2[:count])
    # floored at the roundoff of the collocated eigenproblem: two meshes that agree to the
    # last bit still carry rounding (measured against the exact transfer matrix: ≤ 16 ulp)
    err = np.maximum(np.abs(om - om2) / om2, ROUNDOFF_RTOL)
    c, l = problem.wing.chord, problem.wing.semi_span
    h, th = mode_shapes(op, F[:, :count], eta_out, c, l)
    scale = np.maximum(np.max(np.abs(h), axis=1), np.max(np.abs(th), axis=1))
    tip = np.where(np.abs(h[:, -1]) >= np.abs(th[:, -1]), h[:, -1], th[:, -1])
    sgn = np.where(tip < 0, -1.0, 1.0)
    h = (h.T * sgn / scale).T
    th = (th.T * sgn / scale).T
    share = _plunge_share(op, h, th, c, l)
    return ModesResult(om2, err, mode_labels(share), eta_out, h, th, share, N)
