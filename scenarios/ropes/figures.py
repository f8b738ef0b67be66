"""Peshkin & Sanderson figures: convex ropes, cardioid hulls and parallel-jaw grasps.

Usage::

    python scenarios/ropes/figures.py [OUT_DIR]      # default logs/

For every polygon file next to this script it prints the visible / hidden vertices,
the reachable surfaces (real and virtual), the parallel-jaw grasps with their
physics jaw check, and writes ``ropes_<name>.png`` (ropes panel: visible vertices,
the cardioid hull of a deep vertex with its view range and shadow — Figs. 2–4;
grasps panel — Fig. 1). It also prints the orientation-test counts of the comb
family (:func:`comb_polygon`, after Fig. 10) as the number of teeth grows.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
if str(HERE.parents[1]) not in sys.path:
    sys.path.insert(0, str(HERE.parents[1]))

from analytic import Polygon, convex_ropes, parallel_jaw_grasps, reachable_surfaces  # noqa: E402

__all__ = ["comb_polygon", "main"]


def comb_polygon(teeth: int, facets: int | None = None) -> Polygon:
    """A comb after Fig. 10: ``teeth`` rectangular teeth standing on a faceted convex arc.

    The arc (``facets`` edges, default ``2 · teeth``) is the "faceted curved surface"; the
    gaps between the teeth are pockets whose bottoms lie on the arc. About ``n/2`` facets
    and ``n/4`` teeth for ``n`` vertices, as in the paper's description.
    """
    facets = 2 * teeth if facets is None else facets
    # The arc: facets on a circle of radius R, spanning 90°, vertices CCW (bulging down-right).
    R = float(teeth)
    a = np.linspace(-np.pi / 2, 0.0, facets + 1)
    arc = np.c_[R * np.cos(a), R * np.sin(a) + R]  # from (0, 0) to (R, R)
    pts: list[tuple[float, float]] = [(-1.0, -1.0), (0.0, -1.0)]
    # Teeth rise from the arc at evenly spaced facet vertices, pointing outward (normal to the arc).
    stride = max(1, facets // teeth)
    for k, p in enumerate(arc):
        pts.append((float(p[0]), float(p[1])))
        if k % stride == stride // 2 and 0 < k < facets:
            nrm = np.array([np.cos(a[k]), np.sin(a[k])])
            tng = np.array([-np.sin(a[k]), np.cos(a[k])])
            w = 0.25 * R * (a[1] - a[0])
            base0 = p + 0.2 * w * tng
            pts += [tuple(base0 + 1.5 * nrm), tuple(base0 + 0.6 * w * tng + 1.5 * nrm), tuple(base0 + 0.6 * w * tng)]
    pts += [(R, R + 1.0), (-1.0, R + 1.0)]
    return Polygon.from_points(np.array(pts))


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    from cagesim.jaw_check import check_jaw_grasp
    from cagesim.paths import LOGS
    from cagesim.plots.ropes import ropes_figure
    from cagesim.scenario import load_polygon

    out = Path(argv[0]) if argv else LOGS
    for path in sorted(HERE.glob("*.toml")):
        P = load_polygon(path)
        R = convex_ropes(P)
        S = reachable_surfaces(R)
        G = parallel_jaw_grasps(R)
        checks = [check_jaw_grasp(P, g) for g in G]
        hidden = [int(j) for j in np.flatnonzero(~R.visible)]
        print(f"{path.name}: n = {P.n}, visible {int(R.visible.sum())}, hidden {hidden[:12]}{'…' if len(hidden) > 12 else ''}")
        print(f"  surfaces {len(S)} ({sum(s.virtual for s in S)} virtual), orientation tests {R.orientation_tests} ({R.orientation_tests / P.n:.2f} n)")
        for g, c in zip(G, checks):
            tag = "virtual+virtual" if g.ccw.virtual and g.cw.virtual else ""
            print(
                f"  grasp CCW({g.ccw.j},{g.ccw.source}) CW({g.cw.j},{g.cw.source}) approach {np.degrees(g.approach):7.1f}° "
                f"width {g.width:.4g} clearance {g.clearance:.3g}: {c.verdict.value} {tag}"
            )
        png = ropes_figure(R, out / f"ropes_{path.stem}.png", grasps=list(G) or None, verdicts=[c.ok for c in checks] or None, title=path.stem)
        print(f"  picture: {png}")
    print("comb (Fig. 10 family): teeth, n, orientation tests, tests / n")
    for teeth in (4, 8, 16, 32, 64):
        P = comb_polygon(teeth)
        R = convex_ropes(P, clearances=False)
        print(f"  {teeth:4d} {P.n:6d} {R.orientation_tests:8d} {R.orientation_tests / P.n:6.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
