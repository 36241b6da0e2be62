"""Plots of one run's results (reads the results dict; never recomputes physics)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["plot_results"]


def plot_results(out: dict, directory: str | Path) -> list[Path]:
    """Write PNG plots of the static response and divergence modes into ``directory``."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    res = out["results"]
    name = out["problem"]
    if "static" in res:
        st = res["static"]
        fig, ax = plt.subplots(1, 3, figsize=(12, 3.6), constrained_layout=True)
        ax[0].plot(st["eta"], st["h_over_c"])
        ax[0].set_ylabel("h / c [-]")
        ax[1].plot(st["eta"], st["theta_deg"])
        ax[1].set_ylabel("θ [deg]")
        ax[2].plot(st["eta"], st["alpha_eff_deg"])
        ax[2].set_ylabel("α_eff [deg]")
        for a in ax:
            a.set_xlabel("η = y / l [-]")
            a.grid(alpha=0.3)
        fig.suptitle(f"{name}: static response at Qn = {st['Qn']:.4g}")
        f = d / f"{name}_static.png"
        fig.savefig(f, dpi=120)
        plt.close(fig)
        files.append(f)
    if "divergence" in res and res["divergence"]["roots"]:
        fig, ax = plt.subplots(figsize=(6, 3.6), constrained_layout=True)
        for i, r in enumerate(res["divergence"]["roots"]):
            m = r["mode"]
            ax.plot(m["eta"], m["theta"], label=f"θ, root {i + 1} (Qn = {r['Qn']:.4g})")
            ax.plot(m["eta"], m["h_over_c"], "--", label=f"h/c, root {i + 1}")
        ax.set_xlabel("η = y / l [-]")
        ax.set_ylabel("mode shape (normalized) [-]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(f"{name}: divergence modes")
        f = d / f"{name}_divergence_modes.png"
        fig.savefig(f, dpi=120)
        plt.close(fig)
        files.append(f)
    return files
