"""``power.png``: what theory-free shaking finds, against the margin to the capture-region boundary.

Left: discovery (share of analytically uncaptured samples whose escape the
theory-free trials found) per margin band, with Wilson 95 % intervals, for all
escapes and for rotation escapes (ab, ac, bc) separately; the number of captured
samples per band (the ones a wrong region would put at stake) on a second axis.
Right: the distribution of the time to escape of the escaping theory-free trials.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np

from cagesim.plots.common import COLORS, new_figure, save

__all__ = ["plot_power"]


def plot_power(path: str | Path, power: Mapping[str, Any], title: str = "", *, theory: str = "erickson") -> Path:
    """Draw ``power.png`` from a report's ``power`` section (:func:`cagesim.validation.report.summarize`).

    Parameters
    ----------
    path : path
    power : mapping
        ``{"bands": [label...], "discovery": {band: {"found", "total", "low", "high"}},
        "rotation": {band: {...}}, "captured_by_band": {band: n}, "escape_times": {...}}``.
    theory : str
        ``"erickson"``: the bands are margins to the capture region's boundary;
        ``"verify_cage"``: verify_cage's certified margins (there is no capture region).
    """
    fig, axes = new_figure(2, 4.6)
    ax, ax2 = axes
    bands = list(power["bands"])
    x = np.arange(len(bands))
    for key, label, color, dx in (("discovery", "all escapes", "#1f77b4", -0.1), ("rotation", "rotation escapes (ab, ac, bc)", "#8e24aa", 0.1)):
        rows = power.get(key, {})
        xs, ys, lo, hi, ns = [], [], [], [], []
        for i, b in enumerate(bands):
            r = rows.get(b)
            if not r or not r["total"]:
                continue
            p = r["found"] / r["total"]
            xs.append(i + dx)
            ys.append(p)
            lo.append(max(0.0, p - r["low"]))
            hi.append(max(0.0, r["high"] - p))
            ns.append(r["total"])
        if xs:
            ax.errorbar(xs, ys, yerr=[lo, hi], fmt="o", color=color, capsize=3, label=label)
            for xi, yi, n in zip(xs, ys, ns):
                ax.annotate(f"n={n}", (xi, yi), textcoords="offset points", xytext=(4, 4 if yi < 0.15 else -10), fontsize=6, color=color)
    ax.axhline(0.95, color="black", linestyle=":", linewidth=1, label="95 % discovery")
    ax.set_xticks(x, bands, fontsize=8)
    ax.set_ylim(-0.02, 1.05)
    ax.set_xlabel("verify_cage's certified margin (fraction of D)" if theory == "verify_cage"
                  else "margin to the capture-region boundary (fraction of D)")
    ax.set_ylabel("escape found by theory-free shaking")
    ax.grid(True, alpha=0.25)
    cap = power.get("captured_by_band", {})
    extra: list[Any] = []
    if cap:
        twin = ax.twinx()
        bars = twin.bar(x, [cap.get(b, 0) for b in bands], color=COLORS["good"], alpha=0.18, width=0.6,
                        label="captured samples per band (right axis: at stake if the theory were wrong)")
        twin.set_ylabel("captured samples (at stake)", color=COLORS["good"], fontsize=8)
        twin.tick_params(axis="y", labelsize=7, colors=COLORS["good"])
        ax.set_zorder(twin.get_zorder() + 1)
        ax.patch.set_visible(False)
        extra.append(bars)
    handles, names = ax.get_legend_handles_labels()
    handles += extra
    names += [h.get_label() for h in extra]
    if handles:
        ax.legend(handles, names, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=1)
    ax.set_title(title or "theory-free discovery (Wilson 95 %)", fontsize=10)

    et = power.get("escape_times", {})
    hist, edges = et.get("histogram") or [], et.get("edges") or []
    if hist and sum(hist):
        e = np.asarray(edges, dtype=float)
        ax2.bar(e[:-1], hist, width=np.diff(e), align="edge", color="#1f77b4", alpha=0.7, edgecolor="black", linewidth=0.4)
        ax2.axvline(float(et["median"]), color="black", linestyle="--", linewidth=1, label=f"median {float(et['median']):.2g} T")
        ax2.legend(fontsize=7)
    else:
        ax2.text(0.5, 0.5, "no escapes", transform=ax2.transAxes, ha="center")
    ax2.set_xlabel("time to escape (T)")
    ax2.set_ylabel("theory-free trials")
    ax2.set_title("time to escape, uncaptured samples", fontsize=10)
    ax2.grid(True, alpha=0.25)
    return save(fig, path)
