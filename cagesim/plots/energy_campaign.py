"""Picture of an energy campaign: escapes against the injected energy, with the analytic bounds.

``energy_campaign.png``: per level, the share of theory-free trials that escaped (Wilson 95 %
interval) and the outcome of the escape-path replay, against ``E_inject`` per unit mass; the
analytic ``lower`` and ``upper`` bounds of :func:`analytic.escape_energy` as vertical lines, with
``lower · (1 − δ)`` (δ measured) shaded: no escape may fall left of it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from cagesim.plots.common import COLORS, new_figure, save

__all__ = ["plot_energy_campaign"]


def plot_energy_campaign(path: str | Path, report: Any) -> Path:
    """Draw :class:`cagesim.validation.energy_campaign.EnergyReport` ``report`` into ``path`` (PNG).

    A sweep over placements draws the scenario's placement (placement 0), whose bounds are the
    report's ``lower`` and ``upper``; the title says how many placements were swept."""
    fig, ax = new_figure(1, 5.0)
    fig.set_size_inches(12.0, 4.8)
    levels = [s for s in report.levels if getattr(s, "placement", 0) == 0]
    e = np.array([s.level.e_inject for s in levels], dtype=float)
    rate = np.array([s.escape_rate for s in levels], dtype=float)
    lo = np.array([s.wilson95[0] for s in levels], dtype=float)
    hi = np.array([s.wilson95[1] for s in levels], dtype=float)
    below = np.array([s.level.side == "below" for s in levels], dtype=bool)
    for sel, color, label in ((below, COLORS["good"], "below lower·(1 − δ₀)"), (~below, COLORS["bad"], "above upper·(1 + δ₀)")):
        if sel.any():
            ax.errorbar(e[sel], rate[sel], yerr=[rate[sel] - lo[sel], hi[sel] - rate[sel]], fmt="o", color=color, capsize=3,
                        label=f"theory-free shaking, {label} (Wilson 95 %)")
    rep = [(s.level.e_inject, s.replay) for s in levels if s.replay is not None]
    if rep:
        xs = np.array([x for x, _ in rep])
        esc = np.array([o == "escaped" for _, o in rep])
        if esc.any():
            ax.scatter(xs[esc], np.full(int(esc.sum()), 1.04), marker="*", s=90, color="black", label="path replay escaped", zorder=5)
        if (~esc).any():
            ax.scatter(xs[~esc], np.full(int((~esc).sum()), -0.04), marker="*", s=90, facecolors="none", edgecolors="black",
                       label="path replay held", zorder=5)
    if math.isfinite(report.lower):
        ax.axvline(report.lower, color=COLORS["good"], linestyle="-", linewidth=1.2, label=f"lower = {report.lower:.4g}")
        edge = report.lower * (1.0 - report.delta)
        ax.axvspan(0.0, edge, color=COLORS["good"], alpha=0.08, label=f"E < lower·(1 − δ), δ = {report.delta:.3g} measured: no escape allowed")
    if math.isfinite(report.upper):
        ax.axvline(report.upper, color=COLORS["bad"], linestyle="--", linewidth=1.2, label=f"upper = {report.upper:.4g}")
    ax.set_xlabel("E_inject (energy per unit mass above the start)")
    ax.set_ylabel("share of trials that escaped")
    ax.set_ylim(-0.1, 1.1)
    if len(e):
        ax.set_xlim(0.0, float(np.max(e)) * 1.08)
    ax.grid(True, alpha=0.25)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    status = f"escape energy {report.status}"
    ax.set_title(f"{report.scenario}: field ({report.field[0]:g}, {report.field[1]:g}), {status}; "
                 f"{sum(s.shaking for s in levels)} shaking trials, {len(report.contradictions)} contradictions"
                 + (f" (the scenario's placement of {len(report.placements)} swept)" if len(getattr(report, "placements", ())) > 1 else ""), fontsize=9)
    return save(fig, path)
