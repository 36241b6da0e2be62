r"""The governing equations, written once: eqs (2.48)-(2.57) as a first-order system.

Derivation in docs/theory.md.  With ``x = l η`` and the nondimensional states

=====  ===============  =====================================
index  state            meaning
=====  ===============  =====================================
0      ``H = h / l``    plunge of the elastic axis
1      ``P = ψ̄``        rotation of the section about x1
2      ``m = M l/EI``   bending moment T22^(0,1)
3      ``q = Q l²/EI``  transverse shear force T23^(0,0)
4      ``θ``            twist, nose up
5      ``S = l ψ̃``      chordwise rotation gradient (warping)
6      ``b = B/GJ``     bimoment T22^(1,1)
7      ``τ = Tq l/GJ``  torque T12^(0,1) - T23^(1,0)
=====  ===============  =====================================

the static problem is ``y' = (A0 + Qn A1) y + Qn g1`` on ``0 < η < 1`` with

* ``H' = -P + σ q``, ``P' = m``, ``m' = q``, ``q' = -a Qn α_e``,
* ``θ' = (4φ τ + (1-φ) S)/(1+φ)``, ``S' = κ² b``, ``b' = ((φ-1) τ + S)/(1+φ)``,
* ``τ' = -Qn γ (a ε α_e + cmac c/l)``,
* ``α_e = α0 + θ - tanΛ H'`` (eq 2.56 / 2.69),

root ``H = P = θ = S = 0``, tip ``m = q = b = τ = 0``.  The parameters are
``σ = EI/(Ā55 l²)`` (transverse-shear compliance), ``φ = D̄66/ā55``,
``κ² = GJ l²/d̄22`` (warping), ``γ = EI/GJ``, ``ε = e/l``, ``c/l``, the lift
slope ``a`` and ``Qn = qn c l³ / EI``.  Without warping (d̄22 = 0) states S and
b drop out exactly: ``θ' = (1+φ) τ`` (six states).

Everything here works on floats and on CasADi SX/MX scalars.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from ..model import Beam, Plate, Problem
from .aero_steady import lift_slope_branch, paper_incompressible_slope, section_lift_slope
from .section import SectionStiffness, plate_stiffness

__all__ = [
    "Structure",
    "COEFFICIENTS",
    "structure_of",
    "design_parameters",
    "section_stiffness",
    "coefficients",
    "system_matrices",
    "STATE_NAMES",
]

#: Names of the nondimensional coefficients of the first-order system, in order.
COEFFICIENTS = ("sigma", "phi", "kappa2", "gamma", "eps", "c_over_l", "a", "tan_sweep",
                "alpha0", "cm_ac")


@dataclass(frozen=True)
class Structure:
    """What fixes the *shape* of the equations (not their values).

    Attributes
    ----------
    kind : "plate" or "beam".
    warping : bool
        Eight states (with d̄22) or six (no warping).
    branch : str
        Lift-slope branch: "fixed", "subsonic" or "supersonic".
    paper_slope : bool
        Incompressible slope from Table A.1 (True) or a user number.
    """

    kind: str
    warping: bool
    branch: str
    paper_slope: bool

    @property
    def n_states(self) -> int:
        return 8 if self.warping else 6

    @property
    def root_states(self) -> tuple[int, ...]:
        """Indices of states prescribed (zero) at the root."""
        return (0, 1, 4, 5) if self.warping else (0, 1, 4)

    @property
    def tip_states(self) -> tuple[int, ...]:
        """Indices of states prescribed (zero) at the tip."""
        return (2, 3, 6, 7) if self.warping else (2, 3, 5)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Names of the design parameters, in the order graphs take them."""
        common = ("semi_span", "chord", "sweep", "elastic_offset")
        if self.kind == "plate":
            sec = ("youngs_modulus", "E_over_G", "poisson", "thickness_ratio")
        else:
            sec = ("EI", "GJ", "shear_compliance", "torsion_shear_compliance")
            sec = sec + (("EGamma",) if self.warping else ())
        flow = ("mach", "lift_slope", "cm_ac", "alpha0")
        return common + sec + flow


#: Names of the states, by number of states (see the module docstring).
STATE_NAMES = {8: ("H", "P", "m", "q", "theta", "S", "b", "tau"),
               6: ("H", "P", "m", "q", "theta", "tau")}


def structure_of(problem: Problem) -> Structure:
    """The :class:`Structure` of a problem (validates the lift-slope branch)."""
    sec = problem.wing.section
    branch = lift_slope_branch(problem.aero, problem.wing.sweep, problem.flow.mach)
    paper = problem.aero.lift_slope == "paper"
    if isinstance(sec, Plate):
        return Structure("plate", True, branch, paper)
    return Structure("beam", sec.EGamma is not None, branch, paper)


def design_parameters(problem: Problem) -> dict[str, float]:
    """Numeric values of the design parameters of ``problem`` (SI / radians).

    The keys are :attr:`Structure.parameter_names`; these are the quantities
    that graphs take as symbolic inputs and that sensitivities refer to.
    """
    st = structure_of(problem)
    w, sec = problem.wing, problem.wing.section
    vals: dict[str, float] = {"semi_span": w.semi_span, "chord": w.chord, "sweep": w.sweep,
                              "elastic_offset": w.elastic_offset}
    if isinstance(sec, Plate):
        vals.update(youngs_modulus=sec.youngs_modulus, E_over_G=sec.E_over_G,
                    poisson=sec.poisson, thickness_ratio=sec.thickness_ratio)
    else:
        assert isinstance(sec, Beam)
        vals.update(EI=sec.EI, GJ=sec.GJ,
                    shear_compliance=0.0 if sec.GA is None else 1.0 / sec.GA,
                    torsion_shear_compliance=0.0 if sec.GA_torsion is None else 1.0 / sec.GA_torsion)
        if st.warping:
            vals["EGamma"] = sec.EGamma
    vals["mach"] = 0.0 if problem.flow.mach is None else problem.flow.mach
    vals["lift_slope"] = 0.0 if st.paper_slope else float(problem.aero.lift_slope)
    vals["cm_ac"] = problem.aero.cm_ac
    vals["alpha0"] = problem.flow.angle_of_attack
    return {k: float(vals[k]) for k in st.parameter_names}


def section_stiffness(structure: Structure, p: dict) -> SectionStiffness:
    """Section stiffness from design parameters ``p`` (floats or CasADi scalars)."""
    if structure.kind == "plate":
        return plate_stiffness(p["youngs_modulus"], p["E_over_G"], p["poisson"], p["chord"],
                               p["thickness_ratio"] * p["chord"])
    return SectionStiffness(EI=p["EI"], GJ=p["GJ"], shear_compliance=p["shear_compliance"],
                            torsion_shear_compliance=p["torsion_shear_compliance"],
                            EGamma=p["EGamma"] if structure.warping else None)


def coefficients(structure: Structure, p: dict) -> dict:
    """Nondimensional coefficients of the first-order system from design parameters.

    Parameters
    ----------
    structure : Structure
    p : dict
        Design parameters (see :attr:`Structure.parameter_names`), floats or
        CasADi scalars.

    Returns
    -------
    dict
        Keys :data:`COEFFICIENTS`: σ = EI/(Ā55 l²), φ = D̄66/ā55 = GJ/(4 ā55),
        κ² = GJ l²/d̄22 (0 when no warping), γ = EI/GJ, ε = e/l, c/l, lift slope
        a [1/rad] (Table A.1), tanΛ, α0 [rad], cm_ac.
    """
    s = section_stiffness(structure, p)
    l, c = p["semi_span"], p["chord"]
    aspect_ratio = 2.0 * l / c
    a0 = paper_incompressible_slope(aspect_ratio, p["sweep"]) if structure.paper_slope \
        else p["lift_slope"]
    a = section_lift_slope(a0, aspect_ratio, p["sweep"], p["mach"], structure.branch)
    return {
        "sigma": s.EI * s.shear_compliance / l**2,
        "phi": s.GJ * s.torsion_shear_compliance / 4.0,
        "kappa2": (s.GJ * l**2 / s.EGamma) if structure.warping else 0.0,
        "gamma": s.EI / s.GJ,
        "eps": p["elastic_offset"] * c / l,
        "c_over_l": c / l,
        "a": a,
        "tan_sweep": ca.tan(p["sweep"]),
        "alpha0": p["alpha0"],
        "cm_ac": p["cm_ac"],
    }


def system_matrices(structure: Structure, k: dict):
    """First-order system matrices ``(A0, A1, g1)`` with ``y' = (A0 + Qn A1) y + Qn g1``.

    Parameters
    ----------
    structure : Structure
    k : dict
        Coefficients from :func:`coefficients` (floats or CasADi SX scalars).

    Returns
    -------
    A0, A1 : casadi.SX (n × n)
    g1 : casadi.SX (n × 1)
        Forcing per unit Qn from α0 and cm_ac (eqs 2.56-2.57).
    """
    n = structure.n_states
    # structurally sparse (ca.SX(n, n)), so that graphs built on them keep the sparsity
    A0 = ca.SX(n, n)
    A1 = ca.SX(n, n)
    g1 = ca.SX(n, 1)
    sig, phi, kap2, gam = k["sigma"], k["phi"], k["kappa2"], k["gamma"]
    a, tn, eps = k["a"], k["tan_sweep"], k["eps"]
    H, P, m, q, th = 0, 1, 2, 3, 4
    tau = 7 if structure.warping else 5
    # bending (Timoshenko): H' = -P + σ q, P' = m, m' = q
    A0[H, P] = -1.0
    A0[H, q] = sig
    A0[P, m] = 1.0
    A0[m, q] = 1.0
    # α_e = α0 + θ - tanΛ H' = α0 + θ + tanΛ P - tanΛ σ q
    alpha_row = {th: 1.0, P: tn, q: -tn * sig}
    for j, v in alpha_row.items():
        A1[q, j] = -a * v                      # q' = -a Qn α_e
        A1[tau, j] = -a * gam * eps * v        # τ' = -Qn γ (a ε α_e + cmac c/l)
    g1[q] = -a * k["alpha0"]
    g1[tau] = -gam * (a * eps * k["alpha0"] + k["cm_ac"] * k["c_over_l"])
    if structure.warping:
        S, b = 5, 6
        A0[th, tau] = 4.0 * phi / (1.0 + phi)
        A0[th, S] = (1.0 - phi) / (1.0 + phi)
        A0[S, b] = kap2
        A0[b, tau] = (phi - 1.0) / (1.0 + phi)
        A0[b, S] = 1.0 / (1.0 + phi)
    else:
        A0[th, tau] = 1.0 + phi
    return A0, A1, g1


def alpha_eff_row(structure: Structure, k: dict):
    """Row vector r with ``α_eff - α0 = r · y`` (eq 2.69), as casadi SX (1 × n)."""
    n = structure.n_states
    r = ca.SX(1, n)
    r[0, 4] = 1.0
    r[0, 1] = k["tan_sweep"]
    r[0, 3] = -k["tan_sweep"] * k["sigma"]
    return r
