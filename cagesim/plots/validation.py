"""Pictures of a validation campaign.

* ``agreement.png`` — the analytic capture region (shaded, X0 outlined) with every
  sample coloured by agreement between theory and physics;
* ``margins.png`` — histogram of the margins (fraction of D) of all samples, the
  disagreements (contradictions, failed certificates, orientation violations) stacked on top;
* ``worst_contradiction.png`` — the trajectory of the worst contradiction (the
  escaping trial of the captured sample farthest inside the region); when there is
  none, of the worst failed certificate, if any (drawn by
  :func:`cagesim.plots.trajectory.plot_trajectory`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from cagesim.plots.common import (
    COLORS,
    draw_discs,
    draw_polygon,
    draw_shapely,
    finish_axes,
    new_figure,
    save,
)

__all__ = ["agreement_classes", "plot_agreement", "plot_margins", "plot_report", "region_rings", "AGREEMENT_STYLE", "MARGIN_LABEL"]

#: Agreement class → (label, colour, marker).
AGREEMENT_STYLE: dict[str, tuple[str, str, str]] = {
    "captured_held": ("captured, never escaped", COLORS["good"], "o"),
    "free_found": ("not captured, escape found", "#1f77b4", "o"),
    "free_missed": ("not captured, no escape found", COLORS["neutral"], "o"),
    "contradiction": ("contradiction: captured but escaped", COLORS["bad"], "X"),
    "certificate_failed": ("certificate replay did not escape", "#ff8f00", "^"),
    "violation": ("orientation bound exceeded", "#8e24aa", "D"),
    "undecided": ("every trial invalid", "black", "s"),
    "theory_undecided": ("verify_cage undecided (reported apart)", "#fdd835", "s"),
}


def agreement_classes(points: Sequence[Any], trials: Sequence[Any]) -> dict[int, str]:
    """Agreement class of every sample point (keys of :data:`AGREEMENT_STYLE`), by point index."""
    by_point: dict[int, list[Any]] = {p.index: [] for p in points}
    for r in trials:
        if r.point in by_point:
            by_point[r.point].append(r)
    out: dict[int, str] = {}
    for p in points:
        rs = [r for r in by_point[p.index] if not r.invalid]
        if not rs:
            out[p.index] = "undecided"
            continue
        escaped = any(r.escaped for r in rs)
        if getattr(p, "undecided", False):
            out[p.index] = "theory_undecided"
        elif p.captured:
            if escaped:
                out[p.index] = "contradiction"
            else:
                lo, hi = p.phi - p.angle_tolerance, p.psi + p.angle_tolerance
                bad = any(float(r.result.get("theta_min", 0)) < lo or float(r.result.get("theta_max", 0)) > hi for r in rs)
                out[p.index] = "violation" if bad else "captured_held"
        else:
            cert = [r for r in rs if r.kind == "certificate"]
            if cert and not any(r.escaped for r in cert):
                out[p.index] = "certificate_failed"
            else:
                out[p.index] = "free_found" if escaped else "free_missed"
    return out


def _draw_problem(ax: Any, polygon: Any, robots: np.ndarray, radius: float, region: Any = None, labels: Sequence[str] = ("a", "b")) -> list[Any]:
    """Draw region, X⁰, polygon and robots; returns legend handles for them."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any] = []

    if region is not None:
        geom = region.polygons()
        draw_shapely(ax, geom, facecolor=COLORS["region"], alpha=0.35, edgecolor=COLORS["region"], linewidth=0.8)
        handles.append(Patch(facecolor=COLORS["region"], alpha=0.35, edgecolor=COLORS["region"],
                             label="capture region X (analytic, at the physics radius)"))
        x0 = getattr(region, "x0", None)
        if x0 is not None and not x0.is_empty:
            for g in getattr(x0, "geoms", [x0]):
                xy = np.asarray(g.exterior.coords)
                ax.plot(xy[:, 0], xy[:, 1], color=COLORS["x0"], linewidth=0.8, linestyle="--")
            handles.append(Line2D([], [], color=COLORS["x0"], linewidth=0.8, linestyle="--",
                                  label="X⁰ (no escape by translation)"))
    draw_polygon(ax, polygon.vertices)
    names = list(labels)[: len(robots)]
    if len(robots):
        draw_discs(ax, robots, radius, labels=names)
        # the robots are drawn as the physics simulates them (point robots get the floor radius)
        handles.append(Patch(facecolor=COLORS["robot"], edgecolor="black", alpha=0.85,
                             label=f"robots {', '.join(names)} (physics radius r = {radius:.3g})"))
    return handles


def plot_agreement(
    path: str | Path,
    polygon: Any,
    robots: np.ndarray,
    radius: float,
    points: Sequence[Any],
    classes: Mapping[int, str],
    domain: Sequence[float],
    region: Any = None,
    title: str = "",
    labels: Sequence[str] = ("a", "b"),
) -> Path:
    """Capture region (Erickson campaigns) with every sample coloured by its agreement class."""
    fig, ax = new_figure(1, 7.0)
    problem_handles = _draw_problem(ax, polygon, robots, radius, region, labels)
    xy = np.array([p.c for p in points], dtype=float).reshape(-1, 2)
    cls = np.array([classes.get(p.index, "undecided") for p in points])
    for key, (label, color, marker) in AGREEMENT_STYLE.items():
        sel = cls == key
        if not sel.any():
            continue
        big = key in ("contradiction", "certificate_failed", "violation", "undecided", "theory_undecided")
        ax.scatter(
            xy[sel, 0], xy[sel, 1], s=36 if big else 9, c=color, marker=marker, label=f"{label} ({int(sel.sum())})",
            edgecolors="black" if big else "none", linewidths=0.5, zorder=4 if big else 3,
        )
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=problem_handles + handles, loc="upper left", fontsize=7, framealpha=0.85,
              bbox_to_anchor=(1.01, 1.0))
    # everything drawn stays in view: the sampling domain, the robots and the whole polygon
    V = np.asarray(polygon.vertices, dtype=float)
    R = np.asarray(robots, dtype=float).reshape(-1, 2)
    inner = np.vstack([V, R - 2 * radius, R + 2 * radius]) if len(R) else V  # no fixed robot: the free one is alone
    lo = np.minimum(np.asarray(domain[:2], dtype=float), inner.min(axis=0))
    hi = np.maximum(np.asarray(domain[2:], dtype=float), inner.max(axis=0))
    pad = 0.03 * float(np.max(hi - lo))
    finish_axes(ax, title or "validation: theory vs physics per sample of c",
                (lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad))
    ax.set_xlabel("x (scenario units)")
    ax.set_ylabel("y (scenario units)")
    fig.set_size_inches(11.5, 7.0)
    return save(fig, path)


#: What a sample's margin is, by the theory that judged the campaign.
MARGIN_LABEL = {
    "erickson": "margin to the capture-region boundary / D",
    "verify_cage": "verify_cage's certified margin / D (a lower bound)",
}


def plot_margins(path: str | Path, diameter: float, points: Sequence[Any], classes: Mapping[int, str], *, theory: str = "erickson") -> Path:
    """Histogram of margins / D of every sample (light), the disagreements stacked on top.

    ``theory``: ``"erickson"`` (margin to the capture region's boundary) or ``"verify_cage"``
    (the verifier's certified margin), which names the x axis.
    """
    fig, ax = new_figure(1, 5.0)
    fig.set_size_inches(7.5, 4.5)
    m = np.array([p.margin / diameter for p in points], dtype=float)
    finite = np.isfinite(m)
    top = float(np.max(m[finite])) if finite.any() else 1.0
    bins = np.linspace(0.0, max(top, 1e-6), 31)
    if finite.any():
        ax.hist(m[finite], bins=bins, color=COLORS["neutral"], alpha=0.35, label=f"all samples ({int(finite.sum())})")
    cls = np.array([classes.get(p.index, "") for p in points])
    stacks, labels, colors = [], [], []
    for key in ("contradiction", "certificate_failed", "violation"):
        sel = (cls == key) & finite
        if sel.any():
            label, color, _ = AGREEMENT_STYLE[key]
            stacks.append(m[sel])
            labels.append(f"{label} ({int(sel.sum())})")
            colors.append(color)
    if stacks:
        ax.hist(stacks, bins=bins, stacked=True, color=colors, label=labels, edgecolor="black", linewidth=0.4)
        title = f"margins of {int(finite.sum())} samples, {sum(len(x) for x in stacks)} disagreements stacked on top"
    else:
        ax.text(0.5, 0.6, "no disagreements", transform=ax.transAxes, ha="center", fontsize=12, color=COLORS["good"])
        title = f"margins of {int(finite.sum())} samples: no disagreement"
    ax.axvline(0.01, color="black", linestyle=":", linewidth=1, label="1 % of D")
    ax.set_xlabel(MARGIN_LABEL.get(theory, MARGIN_LABEL["erickson"]))
    ax.set_ylabel("samples")
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.legend(fontsize=7)
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.25)
    return save(fig, path)


def plot_report(
    out: str | Path,
    polygon: Any,
    robots: np.ndarray,
    radius: float,
    diameter: float,
    domain: Sequence[float],
    points: Sequence[Any],
    trials: Sequence[Any],
    region: Any = None,
    worst: tuple[str, np.ndarray, np.ndarray] | None = None,
    title: str = "",
    labels: Sequence[str] = ("a", "b", "c"),
    theory: str | None = None,
) -> dict[str, Path]:
    """Write every picture of a campaign into ``out``; returns paths by name.

    ``worst`` is ``(title, robots (k, 2), poses (m, 3))`` of the trajectory to draw;
    ``labels`` names the fixed robots, then the free one; ``theory`` (``"erickson"`` or
    ``"verify_cage"``, default: Erickson when there is a capture region) names the margins.
    """
    if theory is None:
        theory = "erickson" if region is not None else "verify_cage"
    folder = Path(out)
    classes = agreement_classes(points, trials)
    paths = {
        "agreement": plot_agreement(folder / "agreement.png", polygon, robots, radius, points, classes, domain, region, title, labels[:-1]),
        "margins": plot_margins(folder / "margins.png", diameter, points, classes, theory=str(theory)),
    }
    if worst is not None:
        from cagesim.plots.trajectory import (
            plot_trajectory,  # the harness's trial picture
        )

        wtitle, wrobots, poses = worst
        paths["worst_contradiction"] = plot_trajectory(
            folder / "worst_contradiction.png", polygon.vertices, wrobots, radius, poses,
            labels=list(labels), title=wtitle, region=region_rings(region),
        )
    return paths


def region_rings(region: Any) -> list[np.ndarray]:
    """Exterior rings of a capture region's polygons (``[]`` when none)."""
    if region is None:
        return []
    geom = region.polygons()
    return [np.asarray(g.exterior.coords) for g in getattr(geom, "geoms", [geom]) if not g.is_empty and g.geom_type == "Polygon"]


