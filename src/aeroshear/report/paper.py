"""Reproduction of the report's static figures 3.1-3.6 (PNG + CSV).

Every figure starts from the problem file ``problems/goland_plate.toml`` (the
Goland-geometry plate wing of Table 3.1 with the inputs the report leaves open
stated there) and varies what the figure varies:

=======  ==========================================================  ==================
figure   what varies                                                 fixed
=======  ==========================================================  ==================
3.1      Mach 0-1, E/G' ∈ {0, 10, 30, 50, 100}; ISA lines SL, 50 kft  Λ = -20°
3.2      200 / 460 / 530 knots (sea level); compressible vs incomp.  Λ = -20°, E/G' = 0
3.3      460 / 530 knots; compressible vs incompressible             Λ = +20°, E/G' = 0
3.4      Λ ∈ {+20, -10, -20, -30, -40, -50, -60}°                    550 knots, E/G' = 0
3.5      E/G' ∈ {0, 10, 30, 50, 100}; incompressible and compressible 200 knots, Λ = -20°
3.6      as 3.5                                                       460 knots
=======  ==========================================================  ==================

Run with ``aeroshear figures`` (writes into ``results/``).  Plots read the
computed arrays; the physics is in :mod:`aeroshear.analyses`.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analyses.divergence import Qn_from_dynamic_pressure, divergence  # noqa: E402
from ..analyses.static import static_response  # noqa: E402
from ..model import Problem  # noqa: E402
from ..physics.atmosphere import isa  # noqa: E402

__all__ = ["reproduce_all", "FIGURES"]

KNOT = 0.514444  # m/s
FT = 0.3048  # m
E_OVER_G = (0.0, 10.0, 30.0, 50.0, 100.0)


def _at_speed(base: Problem, knots: float, *, compressible: bool, altitude_m: float = 0.0,
              **changes) -> Problem:
    atm = isa(altitude_m)
    V = knots * KNOT
    ch = {"flow.airspeed": V, "flow.density": atm.density, "flow.altitude": altitude_m,
          "flow.temperature": atm.temperature, "flow.speed_of_sound": atm.speed_of_sound,
          "flow.mach": V / atm.speed_of_sound, "flow.Qn": None,
          "aero.compressible": compressible}
    ch.update(changes)
    return base.with_changes(**ch)


def _beyond_divergence(problem: Problem, s) -> bool:
    """True when the static condition lies above the (lowest) divergence pressure."""
    d = divergence(problem)
    return d.found and s.Qn >= d.roots[0].Qn


def _write_csv(path: Path, header: list[str], columns: list) -> None:
    rows = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow([f"{v:.10g}" for v in r])


def _alpha_plot(ax, eta, alpha_deg, label, style="-"):
    ax.plot(eta, alpha_deg, style, label=label)
    ax.set_xlabel("η = y / l [-]")
    ax.set_ylabel("α_eff [deg]")
    ax.grid(alpha=0.3)


def fig3_1(base: Problem, out: Path) -> list[Path]:
    """Divergence Qn vs Mach for several E/G' with sea-level and 50,000 ft lines."""
    mach = np.linspace(0.0, 1.0, 41)
    cols, header = [mach], ["mach"]
    fig, ax = plt.subplots(figsize=(7, 4.8), constrained_layout=True)
    for eg in E_OVER_G:
        qd = []
        for m in mach:
            pr = base.with_changes(**{"wing.section.E_over_G": eg, "flow.mach": float(m),
                                      "aero.compressible": True})
            r = divergence(pr)
            qd.append(r.roots[0].Qn if r.found else math.nan)
        cols.append(qd)
        header.append(f"Qn_D_EG{eg:g}")
        ax.plot(mach, qd, label=f"E/G' = {eg:g}")
    r0 = divergence(base.with_changes(**{"aero.compressible": False}))
    ax.axhline(r0.roots[0].Qn, color="k", ls=":", lw=1, label="incompressible, E/G' = 0")
    for alt_ft, name in ((0.0, "sea level"), (50000.0, "50,000 ft")):
        atm = isa(alt_ft * FT)
        q = [Qn_from_dynamic_pressure(base, 0.5 * atm.density * (m * atm.speed_of_sound) ** 2)
             for m in mach]
        cols.append(q)
        header.append(f"Qn_flight_{'SL' if alt_ft == 0 else '50kft'}")
        ax.plot(mach, q, color="0.55", lw=2, label=f"flight, {name} (ISA)")
    ax.set_ylim(0, 1.3 * max(np.nanmax(c) for c in cols[1:len(E_OVER_G) + 1]))
    ax.set_xlabel("Mach number M [-]")
    ax.set_ylabel("divergence Qn_D = q_n c l³ / EI [-]")
    ax.set_title("Fig 3.1: divergence vs Mach (Goland plate, Λ = -20°, compressible)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    png, csvp = out / "fig3_1.png", out / "fig3_1.csv"
    fig.savefig(png, dpi=130)
    plt.close(fig)
    _write_csv(csvp, header, cols)
    return [png, csvp]


def _speed_panels(base: Problem, out: Path, tag: str, speeds, title: str, **changes):
    fig, axes = plt.subplots(1, len(speeds), figsize=(4.2 * len(speeds), 4),
                             constrained_layout=True, squeeze=False)
    cols, header = [], []
    for ax, kt in zip(axes[0], speeds):
        for comp, style in ((False, "--"), (True, "-")):
            pr = _at_speed(base, kt, compressible=comp, **changes)
            s = static_response(pr)
            if not cols:
                cols.append(s.eta)
                header.append("eta")
            a = np.degrees(s.alpha_eff)
            cols.append(a)
            header.append(f"alpha_eff_deg_{kt:g}kt_{'comp' if comp else 'incomp'}")
            label = "compressible" if comp else "incompressible"
            if _beyond_divergence(pr, s):
                label += " (beyond divergence)"
                style = ":"
            _alpha_plot(ax, s.eta, a, label, style)
        ax.set_title(f"{kt:g} knots (M = {kt * KNOT / isa(0).speed_of_sound:.2f})")
        ax.legend(fontsize=8)
    fig.suptitle(title)
    png, csvp = out / f"{tag}.png", out / f"{tag}.csv"
    fig.savefig(png, dpi=130)
    plt.close(fig)
    _write_csv(csvp, header, cols)
    return [png, csvp]


def fig3_2(base: Problem, out: Path) -> list[Path]:
    return _speed_panels(base, out, "fig3_2", (200.0, 460.0, 530.0),
                         "Fig 3.2: α_eff along the span, Goland plate, Λ = -20°, E/G' = 0, sea level",
                         **{"wing.section.E_over_G": 0.0})


def fig3_3(base: Problem, out: Path) -> list[Path]:
    return _speed_panels(base, out, "fig3_3", (460.0, 530.0),
                         "Fig 3.3: α_eff, Goland plate swept back 20°, E/G' = 0, sea level",
                         **{"wing.section.E_over_G": 0.0, "wing.sweep": math.radians(20.0)})


def fig3_4(base: Problem, out: Path) -> list[Path]:
    sweeps = (20.0, -10.0, -20.0, -30.0, -40.0, -50.0, -60.0)
    fig, ax = plt.subplots(figsize=(7, 4.8), constrained_layout=True)
    cols, header = [], []
    for sw in sweeps:
        pr = _at_speed(base, 550.0, compressible=True,
                       **{"wing.sweep": math.radians(sw), "wing.section.E_over_G": 0.0})
        s = static_response(pr)
        beyond = _beyond_divergence(pr, s)
        if not cols:
            cols.append(s.eta)
            header.append("eta")
        a = np.degrees(s.alpha_eff)
        cols.append(a)
        header.append(f"alpha_eff_deg_sweep{sw:g}")
        _alpha_plot(ax, s.eta, a, f"Λ = {sw:g}°" + (" (beyond divergence)" if beyond else ""),
                    ":" if beyond else "-")
    ax.set_title("Fig 3.4: effect of sweep on α_eff at 550 knots (compressible, sea level)")
    ax.legend(fontsize=8)
    png, csvp = out / "fig3_4.png", out / "fig3_4.csv"
    fig.savefig(png, dpi=130)
    plt.close(fig)
    _write_csv(csvp, header, cols)
    return [png, csvp]


def _shear_panels(base: Problem, out: Path, tag: str, knots: float) -> list[Path]:
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    cols, header = [], []
    for ax, comp in zip(axes, (False, True)):
        for eg in E_OVER_G:
            pr = _at_speed(base, knots, compressible=comp, **{"wing.section.E_over_G": eg})
            s = static_response(pr)
            if not cols:
                cols.append(s.eta)
                header.append("eta")
            a = np.degrees(s.alpha_eff)
            cols.append(a)
            header.append(f"alpha_eff_deg_EG{eg:g}_{'comp' if comp else 'incomp'}")
            beyond = _beyond_divergence(pr, s)
            _alpha_plot(ax, s.eta, a, f"E/G' = {eg:g}" + (" (beyond divergence)" if beyond else ""),
                        ":" if beyond else "-")
        ax.set_title(("(b) compressible" if comp else "(a) incompressible"))
        ax.legend(fontsize=8)
    fig.suptitle(f"Fig {tag[3:].replace('_', '.')}: effect of transverse shear on α_eff at "
                 f"{knots:g} knots (Goland plate, Λ = -20°, sea level)")
    png, csvp = out / f"{tag}.png", out / f"{tag}.csv"
    fig.savefig(png, dpi=130)
    plt.close(fig)
    _write_csv(csvp, header, cols)
    return [png, csvp]


def fig3_5(base: Problem, out: Path) -> list[Path]:
    return _shear_panels(base, out, "fig3_5", 200.0)


def fig3_6(base: Problem, out: Path) -> list[Path]:
    return _shear_panels(base, out, "fig3_6", 460.0)


FIGURES = {"3.1": fig3_1, "3.2": fig3_2, "3.3": fig3_3, "3.4": fig3_4, "3.5": fig3_5,
           "3.6": fig3_6}


def reproduce_all(problems_dir: str | Path = "problems", out_dir: str | Path = "results",
                  figures=None) -> list[Path]:
    """Write figures (PNG + CSV) into ``out_dir``; returns the written paths."""
    from ..problem import load_problem

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    base = load_problem(Path(problems_dir) / "goland_plate.toml")
    written: list[Path] = []
    for key in figures or FIGURES:
        written += FIGURES[key](base, out)
    return written
