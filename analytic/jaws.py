"""Parallel-jaw grasps from reachable surfaces (Peshkin & Sanderson 1986, Section IV).

A grasp pairs a CCW-class surface with a CW-class surface (the matter-distribution
requirement: the part lies between the inner faces of both jaws) whose rays
``(j → source_j)`` are parallel, not anti-parallel (both reachable from the same
side). The rays point from the deeper contact ``j`` out towards the gripper's
palm, so the jaws approach along the opposite direction.

Parallelism is decided to the angular resolution ``TOL.angle`` (rigid motions of a
polygon given in floating point break exact parallelism at the 1e-16 level).

Examples
--------
>>> from analytic import Polygon
>>> G = parallel_jaw_grasps(Polygon.from_points([(0, 0), (2, 0), (2, 1), (0, 1)]))
>>> sorted((g.ccw.j, g.cw.j) for g in G)[:2]
[(0, 1), (1, 2)]
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .polygon import Polygon
from .ropes import ConvexRopes, ReachableSurface, RopeClass, convex_ropes, reachable_surfaces

__all__ = ["JawGrasp", "parallel_jaw_grasps"]


@dataclass(frozen=True)
class JawGrasp:
    """One parallel-jaw grasp.

    Attributes
    ----------
    ccw, cw : ReachableSurface
        The surface touched by each jaw (one from each class).
    approach : float
        Direction (radians) in which the jaws move towards the part (opposite to the
        surfaces' rays).
    width : float
        Opening width: distance between the two (parallel) jaw lines.
    clearance : float
        Smallest clearance beyond the deeper contacts of the two surfaces (how far
        the jaw tips may reach past them).
    """

    ccw: ReachableSurface
    cw: ReachableSurface
    approach: float
    width: float
    clearance: float

    def contacts(self, polygon: Polygon) -> NDArray[np.float64]:
        """(2, 2, 2) float: ``[[ccw j, ccw source], [cw j, cw source]]`` contact points."""
        V = polygon.vertices
        return np.array([[V[self.ccw.j], V[self.ccw.source]], [V[self.cw.j], V[self.cw.source]]])

    def jaw_lines(self, polygon: Polygon, reach: float | None = None) -> NDArray[np.float64]:
        """(2, 2, 2) float: each jaw as a segment from its tip (past ``j`` by half the
        clearance, at most ``D/4``) out to ``reach`` (default ``D``) beyond the source."""
        D = polygon.diameter
        reach = D if reach is None else reach
        out = []
        V = polygon.vertices
        for s in (self.ccw, self.cw):
            u = (V[s.source] - V[s.j]) / s.length  # towards the palm
            tip = V[s.j] - u * min(0.5 * s.clearance, 0.25 * D)
            out.append([tip, V[s.source] + u * reach])
        return np.array(out)


def parallel_jaw_grasps(
    polygon: Polygon | ConvexRopes, *, progress: Callable[[int, int], None] | None = None
) -> tuple[JawGrasp, ...]:
    """All parallel-jaw grasps: CCW × CW surface pairs with parallel rays.

    Parameters
    ----------
    polygon : Polygon or ConvexRopes
        The part (or its already computed ropes).
    progress : callable(done, total), optional
        Called after each CCW surface is paired (``total``: the CCW surfaces).

    Returns
    -------
    tuple of JawGrasp
        Sorted by approach direction, then by the CCW surface.
    """
    R = polygon if isinstance(polygon, ConvexRopes) else convex_ropes(polygon)
    P = R.polygon
    V = P.vertices
    tol = P.tol.angle
    surfaces = reachable_surfaces(R)
    A = [s for s in surfaces if s.rope is RopeClass.CCW]
    B = [s for s in surfaces if s.rope is RopeClass.CW]
    if not A or not B:
        return ()
    ta = np.array([s.direction for s in A])
    tb = np.array([s.direction for s in B])
    order = np.argsort(tb)
    tbs = tb[order]
    out: list[JawGrasp] = []
    for ia, sa in enumerate(A):
        if progress is not None and ia:
            progress(ia, len(A))
        for shift in (-2 * math.pi, 0.0, 2 * math.pi):
            lo = np.searchsorted(tbs, ta[ia] + shift - tol, side="left")
            hi = np.searchsorted(tbs, ta[ia] + shift + tol, side="right")
            for k in order[lo:hi]:
                sb = B[int(k)]
                if {sa.j, sa.source} == {sb.j, sb.source}:
                    continue  # the same line touched from both classes: not a squeeze
                u = np.array([math.cos(sa.direction), math.sin(sa.direction)])
                # CCW surface: part on the right of its ray; CW: on the left. The CW jaw line
                # must lie to the right of the CCW one (the part is between them).
                offset = float(u[0] * (V[sb.j, 1] - V[sa.j, 1]) - u[1] * (V[sb.j, 0] - V[sa.j, 0]))
                width = -offset
                if width <= P.length_tol("coincide"):
                    continue
                out.append(
                    JawGrasp(
                        ccw=sa,
                        cw=sb,
                        approach=float(math.atan2(-u[1], -u[0])),
                        width=width,
                        clearance=min(sa.clearance, sb.clearance),
                    )
                )
    out.sort(key=lambda g: (round(g.approach, 12), g.ccw.j, g.cw.j))
    if progress is not None:
        progress(len(A), len(A))
    return tuple(out)
