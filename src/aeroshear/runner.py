"""Run the analyses a problem asks for and collect JSON-ready results.

Data flows one way: :class:`~aeroshear.model.Problem` → analyses → a plain
``dict`` of results (SI or nondimensional numbers; every key carries its unit:
``_Pa``, ``_m_s``, ``_deg``, ``_Nm`` …).  Printing and plotting read this dict;
they never recompute physics.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import __version__
from .analyses.divergence import (DivergenceResult, divergence, divergence_sensitivities,
                                  matched_divergence)
from .analyses.static import StaticResult, static_response
from .errors import NumericalError
from .model import Beam, Plate, Problem
from .physics.equations import coefficients, design_parameters, structure_of

__all__ = ["run_problem", "divergence_dict", "static_dict", "check_finite"]


def _deg(x):
    return (np.asarray(x) * 180.0 / math.pi).tolist()


def divergence_dict(problem: Problem, res: DivergenceResult) -> dict[str, Any]:
    """JSON form of a :class:`DivergenceResult`."""
    roots = []
    for r in res.roots:
        d = {"Qn": r.Qn, "error_estimate": r.error_estimate, "newton_residual": r.residual}
        for key in ("normal_dynamic_pressure_Pa", "dynamic_pressure_Pa", "speed_m_s"):
            if getattr(r, key) is not None:
                d[key] = getattr(r, key)
        if r.mode is not None:
            d["mode"] = {"eta": np.asarray(r.mode["eta"]).tolist(),
                         "h_over_c": np.asarray(r.mode["h_over_c"]).tolist(),
                         "theta": np.asarray(r.mode["theta"]).tolist()}
        roots.append(d)
    first = roots[0] if roots else {}
    out: dict[str, Any] = {
        "status": "found" if roots else "none",
        "message": res.message,
        "Qn": first.get("Qn"),
        "error_estimate": first.get("error_estimate"),
        "Qn_max": res.Qn_max,
        "backend": res.backend,
        "nodes": res.nodes,
        "roots": roots,
    }
    if problem.wing.dimensional:
        out["dynamic_pressure_Pa"] = first.get("dynamic_pressure_Pa")
        out["speed_m_s"] = first.get("speed_m_s")
    if res.complex_roots:
        out["lowest_complex_root"] = {"re": res.complex_roots[0].real,
                                      "im": abs(res.complex_roots[0].imag)}
    return out


def static_dict(problem: Problem, res: StaticResult) -> dict[str, Any]:
    """JSON form of a :class:`StaticResult`."""
    dim = problem.wing.dimensional
    out: dict[str, Any] = {
        "Qn": res.Qn,
        "lift_slope_per_rad": res.lift_slope,
        "eta": res.eta.tolist(),
        "h_over_c": res.h_over_c.tolist(),
        "theta_deg": _deg(res.theta),
        "alpha_eff_deg": _deg(res.alpha_eff),
        "tip_alpha_eff_deg": float(np.degrees(res.tip_alpha_eff)),
        "error_estimate_alpha_eff_deg": math.degrees(res.error_estimate),
        "warnings": list(res.warnings),
    }
    if dim:
        out["y_m"] = (res.eta * problem.wing.semi_span).tolist()
        out["h_m"] = (res.h_over_c * problem.wing.chord).tolist()
        out["bending_moment_Nm"] = res.bending_moment.tolist()
        out["shear_force_N"] = res.shear_force.tolist()
        out["torque_Nm"] = res.torque.tolist()
        out["dynamic_pressure_Pa"] = res.dynamic_pressure_Pa
    else:
        out["bending_moment_over_Ec3"] = res.bending_moment.tolist()
        out["shear_force_over_Ec2"] = res.shear_force.tolist()
        out["torque_over_Ec3"] = res.torque.tolist()
    return out


def _inputs(problem: Problem) -> dict[str, Any]:
    w, f = problem.wing, problem.flow
    sec = w.section
    d: dict[str, Any] = {
        "form": "dimensional" if w.dimensional else "nondimensional",
        "semi_span_m" if w.dimensional else "semi_aspect_ratio": w.semi_span if w.dimensional
        else w.semi_aspect_ratio,
        "aspect_ratio": w.aspect_ratio,
        "sweep_deg": math.degrees(w.sweep),
        "elastic_offset": w.elastic_offset,
    }
    if w.dimensional:
        d["chord_m"] = w.chord
    if isinstance(sec, Plate):
        d["structure"] = {"model": "plate", "E_over_G": sec.E_over_G, "poisson": sec.poisson,
                          "thickness_ratio": sec.thickness_ratio}
        if w.dimensional:
            d["structure"]["youngs_modulus_Pa"] = sec.youngs_modulus
    else:
        assert isinstance(sec, Beam)
        d["structure"] = {"model": "beam", "EI_Nm2": sec.EI, "GJ_Nm2": sec.GJ, "GA_N": sec.GA,
                          "GA_torsion_Nm2": sec.GA_torsion, "EGamma_Nm4": sec.EGamma}
    st = structure_of(problem)
    k = coefficients(st, design_parameters(problem))
    d["lift_slope_per_rad"] = float(k["a"])
    d["flow"] = {"mach": f.mach, "airspeed_m_s": f.airspeed, "density_kg_m3": f.density,
                 "altitude_m": f.altitude, "temperature_K": f.temperature,
                 "speed_of_sound_m_s": f.speed_of_sound,
                 "angle_of_attack_deg": math.degrees(f.angle_of_attack), "Qn": f.Qn}
    d["nondimensional"] = {name: float(v) for name, v in k.items()}
    return d


#: Units of the design parameters (keys of :func:`design_parameters`), for JSON output.
PARAMETER_UNITS = {"semi_span": "m", "chord": "m", "sweep": "rad", "elastic_offset": "-",
                   "youngs_modulus": "Pa", "E_over_G": "-", "poisson": "-",
                   "thickness_ratio": "-", "EI": "N m^2", "GJ": "N m^2",
                   "shear_compliance": "1/N", "torsion_shear_compliance": "1/(N m^2)",
                   "EGamma": "N m^4", "mach": "-", "lift_slope": "1/rad", "cm_ac": "-",
                   "alpha0": "rad"}


def _sensitivities(problem: Problem) -> dict[str, Any]:
    s = divergence_sensitivities(problem)
    out: dict[str, Any] = {"parameter_units": {k: PARAMETER_UNITS[k] for k in s["dQn_dp"]},
                           "dQn_dp": s["dQn_dp"]}
    if "ddynamic_pressure_dp" in s:
        out["ddynamic_pressure_Pa_dp"] = s["ddynamic_pressure_dp"]
    return out


def run_problem(problem: Problem) -> dict[str, Any]:
    """Run every analysis in ``problem.analysis.run``; return the JSON-ready dict.

    Raises
    ------
    InputError, NumericalError
    """
    results: dict[str, Any] = {}
    div: DivergenceResult | None = None
    for name in problem.analysis.run:
        if name == "divergence":
            div = divergence(problem)
            results["divergence"] = divergence_dict(problem, div)
            matched = matched_divergence(problem) if div.found else None
            if matched is not None:
                results["divergence"]["matched"] = matched
            if problem.analysis.sensitivities and div.found:
                results["divergence"]["sensitivities"] = _sensitivities(problem)
        elif name == "static":
            st = static_response(problem)
            d = static_dict(problem, st)
            if div is None:
                div = divergence(problem)
            if div.found and st.Qn >= div.roots[0].Qn:
                d["warnings"].append(
                    f"Qn = {st.Qn:.6g} is beyond the divergence pressure Qn_D = "
                    f"{div.roots[0].Qn:.6g}: the static solution exists but is unstable")
            results["static"] = d
    out = {"aeroshear_version": __version__, "problem": problem.name, "source": problem.source,
           "inputs": _inputs(problem), "results": results}
    check_finite(out)
    return out


def check_finite(obj, path: str = "") -> None:
    """Raise :class:`NumericalError` if any number in ``obj`` is NaN or infinite."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            check_finite(v, f"{path}.{k}" if path else str(k))
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            check_finite(v, f"{path}[{i}]")
    elif isinstance(obj, float) and not math.isfinite(obj):
        raise NumericalError("a result is not a finite number", {"key": path, "value": obj})
