"""``quality_physics.png``: the certified quality numbers against what physics did.

Left: per placement, the theory-free escape rate against the certified escape clearance
(``lower / D``; caged placements at the left, narrow ones at 0), with the escape rate per
clearance band and its Wilson 95 % interval. Right (when the campaign shook under a field):
the escape rate under the field against the escape energy (``lower / (g · D)``; caged at every
energy at the right). Spearman's ρ with its Fisher-z interval in each title.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from cagesim.plots.common import new_figure, save

__all__ = ["plot_quality_physics"]


def _rho(d: Mapping[str, Any]) -> str:
    rho = d.get("spearman")
    if rho is None or (isinstance(rho, float) and math.isnan(rho)):
        return "ρ undefined"
    lo, hi = d["ci95"]
    return f"Spearman ρ = {rho:+.2f} [{lo:+.2f}, {hi:+.2f}], n = {d['n']}"


def _band_bars(ax: Any, bands: Mapping[str, Any], xs: Mapping[str, float], color: str) -> None:
    for b, row in bands.items():
        if not row["trials"] or b not in xs:
            continue
        lo, hi = row["wilson95"]
        ax.errorbar([xs[b]], [row["rate"]], yerr=[[max(row["rate"] - lo, 0.0)], [max(hi - row["rate"], 0.0)]], fmt="s", color=color, ms=7, capsize=4, zorder=5)
        ax.annotate(f"{b}\n{row['escaped']}/{row['trials']}", (xs[b], hi), textcoords="offset points", xytext=(0, 4), ha="center", fontsize=7)


def plot_quality_physics(path: str | Path, rows: Sequence[Mapping[str, Any]], analysis: Mapping[str, Any], title: str = "") -> Path:
    """Draw the picture from :func:`cagesim.validation.clearance.clearance_rows` and
    :func:`~cagesim.validation.clearance.clearance_analysis` (rows of one or several campaigns)."""
    has_energy = "energy" in analysis
    fig, axes = new_figure(2 if has_energy else 1, 4.8)
    ax = axes[0] if has_energy else axes
    shaken = [r for r in rows if r["shake"]]
    finite = [float(r["clearance"]) for r in shaken if r["clearance"] is not None]
    span = max(finite, default=0.01) or 0.01
    caged_x = -0.08 * span
    rng = np.random.default_rng(0)  # jitter only: the points stay where they are, spread for legibility
    x = np.array([caged_x if r["clearance"] is None else float(r["clearance"]) for r in shaken])
    y = np.array([r["shake_escaped"] / r["shake"] for r in shaken])
    ax.scatter(100 * x, y + rng.uniform(-0.02, 0.02, len(y)), s=12, alpha=0.5, color="#1f77b4", label="placements (jittered)")
    edges = [0.0, 0.005, 0.01, 0.02, 0.05]
    mids = {"caged": 100 * caged_x, "narrow": 0.0}
    for lo, hi in zip(edges, [*edges[1:], None]):
        label = f"{100 * lo:g}-{100 * hi:g}%" if hi is not None else f">={100 * lo:g}%"
        mids[label] = 100 * (lo + hi) / 2 if hi is not None else 100 * max(lo * 1.5, span * 0.9)
    _band_bars(ax, analysis["by_band"], mids, "#d62728")
    ax.axvline(0.0, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("certified escape clearance, lower bound (% of D; caged at left)")
    ax.set_ylabel("escape rate of theory-free shaking")
    ax.set_ylim(-0.08, 1.18)
    ax.set_title(f"{title}\nclearance: {_rho(analysis['clearance'])}" if title else f"escape clearance\n{_rho(analysis['clearance'])}", fontsize=9)
    ax.legend(loc="lower right", fontsize=7)
    if has_energy:
        ax2 = axes[1]
        grav = [r for r in rows if r["gravity"]]
        ev = [float(r["energy"]) for r in grav if r["energy"] is not None]
        top = max(ev, default=0.1) * 1.1 or 0.1
        ex = np.array([top if r["energy"] is None else float(r["energy"]) for r in grav])
        ey = np.array([r["gravity_escaped"] / r["gravity"] for r in grav])
        ax2.scatter(ex, ey + rng.uniform(-0.02, 0.02, len(ey)), s=12, alpha=0.5, color="#2ca02c", label="placements (caged at every energy: right)")
        ax2.set_xlabel("escape energy, lower bound (fraction of g·D)")
        ax2.set_ylabel("escape rate of theory-free shaking under the field")
        ax2.set_ylim(-0.08, 1.18)
        ax2.set_title(f"escape energy under the field\n{_rho(analysis['energy'])}", fontsize=9)
        ax2.legend(loc="lower right", fontsize=7)
    return save(fig, path)
