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
from analytic.errors import GeometryError  # noqa: E402

__all__ = ["arc_comb_polygon", "comb_polygon", "main"]


def comb_polygon(teeth: int, facets: int | None = None) -> Polygon:
    """The comb of Fig. 10: the rope winds round a faceted knob and unwinds once per tooth.

    A small convex knob (``facets`` edges, default ``2 · teeth``, turning 30° on the unit
    circle) is followed, in counter-clockwise order, by a fan of ``teeth`` thin teeth
    hanging inward from a band of radius 20: tooth ``k`` rises from the slot bottom
    ``G_k`` on the band to the tip ``H_k`` at radius 2 beside the knob, 70° further
    round; successive teeth are turned clockwise by ``min(60°/teeth, 10°)``. The band
    closes round the outside, leaving the fan open at the bottom, where the ropes come
    in from the root (the leftmost vertex).

    Why it is quadratic for the stack algorithm (``analytic.ropes``): the rope to every
    tip ``H_k`` wraps all the knob's facets (the tip lies left of every facet line, and
    left of the previous tip as seen from the knob's last corner). The next slot bottom
    ``G_{k+1}`` lies right of every facet line, so all facets are popped and ``G_{k+1}``
    is attached to the vertex before the knob. The edge ``G_{k+1} → H_{k+1}`` then folds
    back across that line of sight (the rope would be wound a turn more than the chain:
    the paper's "reject i − 1"), and path patching, case A, re-attaches every facet
    again to reach ``H_{k+1}``. So each tooth costs two passes over the facets: with
    about ``n/2`` facets and ``n/4`` teeth, order ``n²`` orientation tests. The tips
    are externally visible, the slot bottoms between teeth hidden.

    Parameters
    ----------
    teeth : int
        Number of teeth (≥ 1).
    facets : int, optional
        Edges of the faceted knob (≥ 1); default ``2 · teeth``.

    Returns
    -------
    Polygon
        ``facets + 2 · teeth + 29`` vertices, diameter about 44.
    """
    facets = 2 * teeth if facets is None else facets
    if teeth < 1 or facets < 1:
        raise GeometryError(
            f"comb_polygon needs teeth >= 1 and facets >= 1, got {teeth} and {facets}", teeth=teeth, facets=facets
        )
    deg = np.pi / 180.0
    r_tip, r_band, band = 2.0, 20.0, 2.0
    # Knob: unit circle, tangent directions 0° … 30° (points at polar angles −90° … −60°).
    t = np.linspace(0.0, 30.0 * deg, facets + 1)
    knob = np.c_[np.sin(t), -np.cos(t)]
    step = min(60.0 / teeth, 10.0) * deg
    phi = -5.0 * deg - step * np.arange(teeth + 1)  # slot bottoms G_0 … G_teeth
    psi = phi[:-1] + 70.0 * deg  # tips H_0 … H_{teeth-1}
    fan = np.empty((2 * teeth + 1, 2))
    fan[0::2] = r_band * np.c_[np.cos(phi), np.sin(phi)]
    fan[1::2] = r_tip * np.c_[np.cos(psi), np.sin(psi)]
    end = phi[-1] - 7.0 * deg
    outer = np.linspace(end, np.pi, 24)
    pts = np.vstack(
        [
            [(-(r_band + band), -1.0)],  # the root: leftmost, lowest
            knob,
            [(r_band * np.cos(125.0 * deg), r_band * np.sin(125.0 * deg))],  # bridge to the band
            fan,
            [(r_band * np.cos(end), r_band * np.sin(end))],
            (r_band + band) * np.c_[np.cos(outer), np.sin(outer)],
        ]
    )
    return Polygon.from_points(pts)


def arc_comb_polygon(teeth: int, facets: int | None = None) -> Polygon:
    """``teeth`` rectangular teeth standing on a faceted convex arc (a first reading of Fig. 10).

    The arc (``facets`` edges, default ``2 · teeth``) is the "faceted curved surface"; the
    gaps between the teeth are pockets whose bottoms lie on the arc. About ``n/2`` facets
    and ``n/4`` teeth for ``n`` vertices, as in the paper's description — but the rope never
    has to wind round the arc again for the next tooth: the stack algorithm stays linear
    (about 6.4 orientation tests per vertex). Kept for contrast with :func:`comb_polygon`.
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
    from cagesim.checks.jaw_check import check_jaw_grasp
    from cagesim.plots.ropes import ropes_figure
    from cagesim.scenario import DEFAULT_LOGS as LOGS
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
