"""Convex ropes of a simple polygon (Peshkin & Sanderson 1986).

The *CCW convex rope* to an externally visible vertex ``j`` is the shortest path
from the leftmost vertex (the paper's vertex 0, here :attr:`ConvexRopes.root`) to
``j`` that stays outside the polygon and only ever turns left, i.e. an increasing
sequence of vertex indices counted from the root; the *CW rope* is its mirror
image. Each rope is stored as one pointer per vertex, ``source[j]``: the vertex
preceding ``j`` on its rope, so that all ropes together form the looped trees of
the paper's Figs. 5–6. The rays from ``j`` through its two sources bound the open
range of directions in which a ray leaves ``j`` without touching the polygon.

The computation is the paper's stack algorithm (Section V) with its angle
thresholds replaced by exact arithmetic: every cumulative angle (``cumangl``,
``pathangl``) is the angle of a known vector plus ``2π`` times an integer
winding, the windings are updated from exact orientation signs, and the paper's
tests ``pathangl − cumangl > 0.1`` become exact winding comparisons. The
orientation predicate is the kernel of :mod:`analytic.predicates`: a float
determinant accepted when Shewchuk's static error bound certifies its sign and
re-evaluated in rational arithmetic otherwise; every call is counted (:attr:`ConvexRopes.orientation_tests`; the
paper reports about ``8n`` for random polygons). Expected time is linear; the
comb of the paper's Fig. 10 is quadratic.

Conventions
-----------
* Collinear vertices: a rope passing straight through several vertices keeps
  only the farthest one, as the paper's right-turn test (``≤``) does; so a
  source is the *farthest* vertex touched by the grazing ray.
* Directions are radians in ``(-π, π]``, counter-clockwise from +x.
* ``shadow`` follows the paper: the shadowed segment of ``j`` is the edge
  ``(shadow[j] - 1, shadow[j])`` (indices mod ``n``), ``-1`` when the ray from the
  source through ``j`` leaves without touching the polygon again (``j`` on the
  convex hull); the clearance is the distance from ``j`` to the first point of
  the polygon on that ray.

Examples
--------
>>> from analytic import Polygon
>>> P = Polygon.from_points([(0, 0), (4, 0), (4, 3), (2, 1), (0, 3)])   # a V notch
>>> R = convex_ropes(P)
>>> R.visible.tolist()
[True, True, True, True, True]
>>> int(R.ccw_source[3]), int(R.cw_source[3])
(2, 4)
>>> R.ccw_rope(3)
(0, 1, 2, 3)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from fractions import Fraction
from typing import Callable, cast

import numpy as np
from numpy.typing import NDArray

from .errors import ProblemSizeError
from .polygon import Polygon
from .predicates import ORIENT_ERRBOUND, ORIENT_FILTER_COUNT, ORIENT_HUGE, ORIENT_TINY, orient, orient_exact, orient_xy
from .tolerance import FLOOR, RES

__all__ = [
    "ConvexRopes",
    "RopeClass",
    "ReachableSurface",
    "convex_ropes",
    "reachable_surfaces",
    "MAX_ROPE_VERTICES",
]

#: Largest polygon accepted by :func:`convex_ropes` (memory: a few dozen bytes per vertex
#: in Python lists; time: about 2.5 µs per vertex on ordinary polygons, ~7 orientation tests
#: per vertex, so 5·10^6 vertices take about 15 s without clearances).
MAX_ROPE_VERTICES = 5_000_000


class RopeClass(Enum):
    """Which family of ropes a surface belongs to (the matter-distribution classes)."""

    CCW = "ccw"
    CW = "cw"


# ----------------------------------------------------------------------------- results
@dataclass(frozen=True, eq=False)
class ConvexRopes:
    """Convex ropes of a polygon.

    Attributes
    ----------
    polygon : Polygon
        The polygon (vertices counter-clockwise; every index refers to them).
    root : int
        The paper's vertex 0: the leftmost (then lowest) vertex; every rope starts there.
    ccw_source, cw_source : (n,) int
        Vertex preceding ``j`` on its CCW / CW convex rope; ``-1`` unless ``j`` is
        externally visible. ``ccw_source[root]`` is the root's predecessor on the
        hull and ``cw_source[root]`` its successor (the loop of Fig. 6).
    visible : (n,) bool
        Externally visible vertices: some ray from the vertex misses the polygon.
    view_range : (n, 2) float
        ``[start, end]`` (radians): a ray from vertex ``j`` in direction ``θ`` misses
        the polygon exactly for ``θ`` strictly counter-clockwise between ``start``
        (the direction to ``ccw_source``) and ``end`` (to ``cw_source``). NaN when
        not visible.
    ccw_shadow, cw_shadow : (n,) int
        ``i`` such that edge ``(i-1, i)`` is the first edge hit by the ray from the
        CCW (CW) source through ``j``, beyond ``j``; ``-1`` when none.
    ccw_clearance, cw_clearance : (n,) float
        Distance from ``j`` to that first hit (``inf`` when none, ``0`` when the ray
        enters the polygon at ``j``); NaN when not visible.
    orientation_tests : int
        Orientation predicates evaluated (both passes, including the cumulative angles).
    exact_tests : int
        How many of them the float filter could not certify (decided with fractions).
    """

    polygon: Polygon
    root: int
    ccw_source: NDArray[np.int64]
    cw_source: NDArray[np.int64]
    visible: NDArray[np.bool_]
    view_range: NDArray[np.float64]
    ccw_shadow: NDArray[np.int64]
    cw_shadow: NDArray[np.int64]
    ccw_clearance: NDArray[np.float64]
    cw_clearance: NDArray[np.float64]
    orientation_tests: int
    exact_tests: int

    @property
    def n(self) -> int:
        """Number of vertices."""
        return self.polygon.n

    @property
    def visible_vertices(self) -> NDArray[np.int64]:
        """Indices of the externally visible vertices, in order."""
        return np.flatnonzero(self.visible)

    @property
    def view_width(self) -> NDArray[np.float64]:
        """(n,) float: angular width of the view range (radians, in ``(0, 2π)``; NaN if hidden)."""
        w = np.mod(self.view_range[:, 1] - self.view_range[:, 0], 2 * np.pi)
        return w

    def _rope(self, j: int, source: NDArray[np.int64]) -> tuple[int, ...]:
        j = int(j) % self.n
        if not self.visible[j]:
            return ()
        out = [j]
        while out[-1] != self.root:
            out.append(int(source[out[-1]]))
            if len(out) > self.n + 1:  # pragma: no cover - would mean a broken tree
                raise RuntimeError("source pointers do not lead to the root")
        return tuple(reversed(out))

    def ccw_rope(self, j: int) -> tuple[int, ...]:
        """Vertices of the CCW convex rope from :attr:`root` to ``j`` (empty if hidden)."""
        return self._rope(j, self.ccw_source)

    def cw_rope(self, j: int) -> tuple[int, ...]:
        """Vertices of the CW convex rope from :attr:`root` to ``j`` (empty if hidden)."""
        return self._rope(j, self.cw_source)

    def cardioid_hull(self, j: int) -> tuple[int, ...]:
        """Closed vertex cycle root → … → j → … (CCW rope, then the CW rope back); Fig. 4.

        For a vertex on the convex hull this is the hull itself (collinear vertices dropped).
        """
        a, b = self.ccw_rope(j), self.cw_rope(j)
        if not a:
            return ()
        if int(j) % self.n == self.root:
            # The rope to vertex n (≡ 0) is the hull: follow the loop of Fig. 6 once round.
            out = [self.root]
            while True:
                k = int(self.ccw_source[out[-1]])
                if k == self.root:
                    break
                out.append(k)
            return (out[0], *reversed(out[1:]))
        return a + tuple(reversed(b[1:-1]))

    def shadow_point(self, j: int, rope: RopeClass = RopeClass.CCW) -> NDArray[np.float64]:
        """(2,) float: first point of the polygon beyond ``j`` on the ray from its source (NaN if none)."""
        src = self.ccw_source if rope is RopeClass.CCW else self.cw_source
        clr = self.ccw_clearance if rope is RopeClass.CCW else self.cw_clearance
        j = int(j)
        if src[j] < 0 or not np.isfinite(clr[j]):
            return np.full(2, np.nan)
        V = self.polygon.vertices
        u = V[j] - V[src[j]]
        return cast("NDArray[np.float64]", V[j] + clr[j] * u / np.hypot(*u))


@dataclass(frozen=True)
class ReachableSurface:
    """A surface a straight, infinitely thin finger can touch: ``(j, source_j)``.

    Attributes
    ----------
    j, source : int
        The deeper contact ``j`` and its rope source (the contact nearer the outside).
    rope : RopeClass
        CCW or CW rope (the matter-distribution class).
    virtual : bool
        True when the boundary between ``j`` and ``source`` is not one straight run of
        edges (a two-point "virtual surface", Fig. 1).
    direction : float
        Angle (radians) of the ray from ``j`` through ``source`` (the finger lies along it).
    length : float
        Distance between the two contacts.
    clearance : float
        How far the finger may extend beyond ``j`` before touching the polygon.
    """

    j: int
    source: int
    rope: RopeClass
    virtual: bool
    direction: float
    length: float
    clearance: float


# ------------------------------------------------------------------ the stack algorithm
def _exact_turn(xk: float, yk: float, xj: float, yj: float, xi: float, yi: float) -> int:
    """Turn sign of k → j → i in rational arithmetic (+1 left or straight back, 0 straight on, −1 right).

    The fallback of the float filter in :func:`_rope_pass`: the sign of
    :func:`~analytic.predicates.orient_exact`, except that a collinear triple turns
    ``+1`` when ``j → i`` doubles back along ``k → j`` and ``0`` when it goes straight on.
    """
    d = orient_exact(xk, yk, xj, yj, xi, yi)
    return d if d != 0 else _collinear_turn(xk, yk, xj, yj, xi, yi)


def _collinear_turn(xk: float, yk: float, xj: float, yj: float, xi: float, yi: float) -> int:
    """Turn of an exactly collinear k → j → i: ``+1`` straight back, ``0`` straight on."""
    dx1, dy1, dx2, dy2 = xj - xk, yj - yk, xi - xj, yi - yj  # float signs are exact
    if dx1 != 0 or dx2 != 0:
        return 0 if (dx1 != 0 and dx2 != 0 and (dx1 > 0) == (dx2 > 0)) else 1
    return 0 if (dy1 > 0) == (dy2 > 0) else 1


def _turn(xs: list[float], ys: list[float], k: int, j: int, i: int, counter: list[int]) -> tuple[int, int]:
    """Turn sign of k → j → i (+1 left or straight back, 0 straight on, −1 right) and the
    winding increment from the angle of (k→j) to that of (j→i). k = −1: the +x axis."""
    xj, yj, xi, yi = xs[j], ys[j], xs[i], ys[i]
    dx2, dy2 = xi - xj, yi - yj
    h2 = 0 if (dy2 > 0 or (dy2 == 0 and dx2 < 0)) else 1
    if k < 0:
        t = 1 if dy2 > 0 else (-1 if dy2 < 0 else (0 if dx2 > 0 else 1))
        return t, (-1 if (t < 0 and h2 == 0) else 0)
    xk, yk = xs[k], ys[k]
    dx1, dy1 = xj - xk, yj - yk
    t = orient_xy(xk, yk, xj, yj, xi, yi, counter)
    if t == 0:
        t = _collinear_turn(xk, yk, xj, yj, xi, yi)
    h1 = 0 if (dy1 > 0 or (dy1 == 0 and dx1 < 0)) else 1
    if t > 0:
        return t, (1 if (h1 == 0 and h2 == 1) else 0)
    if t < 0:
        return t, (-1 if (h1 == 1 and h2 == 0) else 0)
    return 0, 0


def _segments_meet(xs: list[float], ys: list[float], p: int, q: int, r: int, s: int, counter: list[int]) -> bool:
    """Do the closed segments ``pq`` and ``rs`` (vertex indices) meet? Exact."""
    o1 = orient_xy(xs[p], ys[p], xs[q], ys[q], xs[r], ys[r], counter)
    o2 = orient_xy(xs[p], ys[p], xs[q], ys[q], xs[s], ys[s], counter)
    if o1 * o2 > 0:
        return False
    o3 = orient_xy(xs[r], ys[r], xs[s], ys[s], xs[p], ys[p], counter)
    o4 = orient_xy(xs[r], ys[r], xs[s], ys[s], xs[q], ys[q], counter)
    if o3 * o4 > 0:
        return False
    if o1 == 0 and o2 == 0:
        return (
            min(xs[p], xs[q]) <= max(xs[r], xs[s])
            and min(xs[r], xs[s]) <= max(xs[p], xs[q])
            and min(ys[p], ys[q]) <= max(ys[r], ys[s])
            and min(ys[r], ys[s]) <= max(ys[p], ys[q])
        )
    return True


def _patch_fails(
    xs: list[float], ys: list[float], wcum: list[int], top: int, v: int, i: int, w_v: int, counter: list[int]
) -> bool:
    """Path patching (Fig. 9): may the rope not be extended from ``top`` to ``v`` for vertex ``i``?

    Case C: the new edge ``(i-1, i)`` crosses the path segment ``top → v`` (when the segment
    ends where the edge starts, they "cross" only when the edge doubles back along it);
    case B: ``v`` is concave as seen along the path, i.e. the path to ``v + 1`` is wound
    more than the chain (``w_v`` is the winding of ``top → v``); otherwise case A (extend).
    """
    if v == i - 1:
        if orient_xy(xs[top], ys[top], xs[v], ys[v], xs[i], ys[i], counter) == 0:
            return True
    elif _segments_meet(xs, ys, top, v, i - 1, i, counter):
        return True
    return w_v + _turn(xs, ys, top, v, v + 1, counter)[1] > wcum[v + 1]


def _rope_pass(xs: list[float], ys: list[float], wcum: list[int], counter: list[int]) -> tuple[list[int], list[int]]:
    """The paper's Section V on coordinates ``xs, ys`` (``n + 1`` entries, index ``n`` ≡ 0).

    Vertex 0 must be extremal in −x and the order counter-clockwise. ``wcum[i]`` is
    the winding of edge ``(i-1 → i)`` (cumangl = its angle + 2π·wcum). Returns
    ``source`` and ``shadow`` (``-1`` where undefined); ``counter`` gains the
    orientation tests made and how many of them needed rational arithmetic.

    The hot path — the turn ``below → top → i`` tested against every vertex ``i`` while
    the stack is popped, and the path-patching test ``top → v → i`` — applies the filter
    of :func:`analytic.predicates.orient_xy` inline (same constants, fallback and counts;
    a call per test would cost about a third of the pass) on coordinates cached in locals
    (``bx, by`` below, ``tx, ty`` top, ``xi, yi``); the rare patching cases call the kernel.
    The per-vertex loop stays one function on purpose: handing its cached stack state to a
    helper and back costs a call with about ten arguments per vertex, a sizeable share of
    the ~4 µs per vertex the pass takes; its steps are marked below, the patching decision
    is :func:`_patch_fails`.
    """
    n = len(xs) - 1
    errbound = ORIENT_ERRBOUND
    tiny = ORIENT_TINY
    huge = ORIENT_HUGE
    exact_turn = _exact_turn

    source = [-1] * (n + 1)
    shadow = [-1] * (n + 1)
    mc_last = [-1] * (n + 1)  # most-CW list of each vertex (a stack kept as a linked list)
    mc_prev = [-1] * (n + 1)
    stack = [0, 1]
    pw = [0, _turn(xs, ys, -1, 0, 1, counter)[1]]  # winding of vector (stack[k-1] → stack[k]); stack[-1] of 0 is virtual
    source[1] = 0
    mc_last[0] = 1
    # Cached stack state: below = stack[-2] (−1: the virtual +x axis when the stack holds
    # only vertex 0), top = stack[-1], their coordinates, and wtop = pw[-1].
    below, top = 0, 1
    bx, by, tx, ty = xs[0], ys[0], xs[1], ys[1]
    wtop = pw[-1]
    calls = 0  # orientation tests made inline (added to counter at the end)
    exact = 0
    for i in range(2, n + 1):
        xi = xs[i]
        yi = ys[i]
        first = True
        while True:
            # ---- turn below → top → i and its winding increment dw (inline tw(below, top, i))
            dx2 = xi - tx
            dy2 = yi - ty
            if below < 0:
                t = 1 if dy2 > 0 else (-1 if dy2 < 0 else (0 if dx2 > 0 else 1))
                dw = -1 if (t < 0 and (dy2 > 0 or (dy2 == 0 and dx2 < 0))) else 0
            else:
                dx1 = tx - bx
                dy1 = ty - by
                calls += 1
                left = dx1 * (yi - by)
                right = dy1 * (xi - bx)
                det = left - right
                mag = (left if left > 0 else -left) + (right if right > 0 else -right)
                bound = errbound * mag
                if det > bound and tiny < mag < huge:
                    t = 1
                elif -det > bound and tiny < mag < huge:
                    t = -1
                else:
                    exact += 1
                    t = exact_turn(bx, by, tx, ty, xi, yi)
                if t > 0:
                    # h1 == 0 and h2 == 1: (below → top) in the upper half, (top → i) in the lower.
                    dw = (
                        1
                        if ((dy1 > 0 or (dy1 == 0 and dx1 < 0)) and not (dy2 > 0 or (dy2 == 0 and dx2 < 0)))
                        else 0
                    )
                elif t < 0:
                    dw = (
                        -1
                        if ((dy2 > 0 or (dy2 == 0 and dx2 < 0)) and not (dy1 > 0 or (dy1 == 0 and dx1 < 0)))
                        else 0
                    )
                else:
                    dw = 0
            wp = wtop + dw
            reject = False
            if first:
                first = False
                # Disagreement: the rope is wound one turn more than the chain — reject i-1.
                reject = wp > wcum[i]
            if reject or (t <= 0 and below >= 0):
                if not reject:
                    # Right turn (or straight on): top is shadowed by edge (i-1, i).
                    shadow[top] = i
                stack.pop()
                pw.pop()
                top, tx, ty = below, bx, by
                wtop = pw[-1]
                if len(stack) > 1:
                    below = stack[-2]
                    bx = xs[below]
                    by = ys[below]
                else:
                    below = -1
                continue
            break
        v = mc_last[top]
        while v >= 0:
            # ---- is top → v → i a left turn? (inline tw(top, v, i)[0] > 0)
            xv = xs[v]
            yv = ys[v]
            calls += 1
            left = (xv - tx) * (yi - ty)
            right = (yv - ty) * (xi - tx)
            det = left - right
            mag = (left if left > 0 else -left) + (right if right > 0 else -right)
            bound = errbound * mag
            if det > bound and tiny < mag < huge:
                pass
            elif -det > bound and tiny < mag < huge:
                break
            else:
                exact += 1
                if exact_turn(tx, ty, xv, yv, xi, yi) <= 0:
                    break
            # Path patching (Fig. 9): drop v's subtree (cases B, C) or extend the path to v (A).
            dv = _turn(xs, ys, below, top, v, counter)[1]
            if _patch_fails(xs, ys, wcum, top, v, i, wtop + dv, counter):
                for x in range(v, i):
                    source[x] = -1
                mc_last[top] = mc_prev[v]
            else:
                stack.append(v)
                wtop += dv
                pw.append(wtop)
                below, bx, by = top, tx, ty
                top, tx, ty = v, xv, yv
                t, dw = _turn(xs, ys, below, top, i, counter)
                wp = wtop + dw
            v = mc_last[top]
        source[i] = top
        mc_prev[i] = mc_last[top]
        mc_last[top] = i
        stack.append(i)
        pw.append(wp)
        below, bx, by = top, tx, ty
        top, tx, ty = i, xi, yi
        wtop = wp
    counter[0] += calls
    counter[1] += exact
    source[0] = source[n]
    return source, shadow


def _cumulative_windings(X: NDArray[np.float64], counter: list[int]) -> list[int]:
    """``wcum[i]`` (i = 1 … n): winding of edge (i-1 → i) accumulated along the chain (cumangl).

    ``X`` holds the ``n + 1`` pass coordinates (last row = first row).
    """
    d = np.diff(X, axis=0)  # d[i-1] = edge (i-1 → i); only its sign pattern is used
    dx = X[1:, 0] - X[:-1, 0]
    dy = X[1:, 1] - X[:-1, 1]
    half = np.where((dy > 0) | ((dy == 0) & (dx < 0)), 0, 1)
    before = ORIENT_FILTER_COUNT.calls, ORIENT_FILTER_COUNT.exact
    t = np.asarray(orient(X[:-2], X[1:-1], X[2:]))  # turn at vertex i-1 for edges i = 2 … n
    counter[0] += ORIENT_FILTER_COUNT.calls - before[0]
    counter[1] += ORIENT_FILTER_COUNT.exact - before[1]
    # Straight back (a spike) cannot occur in a simple polygon; collinear means straight on.
    h1, h2 = half[:-1], half[1:]
    dw = np.where((t > 0) & (h1 == 0) & (h2 == 1), 1, 0) - np.where((t < 0) & (h1 == 1) & (h2 == 0), 1, 0)
    w1 = -1 if (dy[0] < 0 and half[0] == 0) else 0  # from the +x axis: never wraps
    del d
    w = np.concatenate([[0, w1], w1 + np.cumsum(dw)])
    return cast("list[int]", w.astype(int).tolist())


# ---------------------------------------------------------------------------- clearance
def _same_direction(ax: NDArray[np.float64], ay: NDArray[np.float64], bx: NDArray[np.float64], by: NDArray[np.float64]) -> NDArray[np.bool_]:
    """For vectors known to be parallel (given as exact coordinate differences' signs): same way?"""
    sx = np.sign(ax) * np.sign(bx)
    sy = np.sign(ay) * np.sign(by)
    return np.where((ax != 0) | (bx != 0), sx > 0, sy > 0)


def _exact_t(c: NDArray[np.float64], u_from: NDArray[np.float64], p: NDArray[np.float64], q: NDArray[np.float64]) -> Fraction:
    """Exact ray parameter (in units of |c − u_from|) of the first point of segment pq on the ray."""
    F = Fraction
    cx, cy = F(float(c[0])), F(float(c[1]))
    ux, uy = cx - F(float(u_from[0])), cy - F(float(u_from[1]))
    px, py, qx, qy = F(float(p[0])), F(float(p[1])), F(float(q[0])), F(float(q[1]))
    wx, wy = qx - px, qy - py
    den = ux * wy - uy * wx
    if den != 0:
        return ((px - cx) * wy - (py - cy) * wx) / den
    ts = [((x - cx) * ux + (y - cy) * uy) / (ux * ux + uy * uy) for x, y in ((px, py), (qx, qy))]
    return min(t for t in ts if t > 0)


def _first_hits(
    polygon: Polygon,
    js: NDArray[np.int64],
    src: NDArray[np.int64],
    forward_order: bool,
    counter: list[int],
    bound_edge: NDArray[np.int64],
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Shadow (paper's naming: edge ``(s-1, s)``) and clearance of the rays from ``src`` through ``js``.

    The first point of the polygon on the open ray beyond ``V[j]``: edges near the ray
    are found with an STR-tree, then every candidate is decided with exact
    orientations, and near ties are settled in rational arithmetic; ties at a vertex
    go to the edge met first in the pass's order (forward from ``j`` for CCW ropes,
    backward for CW ropes).
    """
    V = polygon.vertices
    n = polygon.n
    m = len(js)
    shadow = np.full(m, -1, dtype=np.int64)
    clear = np.full(m, np.inf)
    if m == 0:
        return shadow, clear
    before = ORIENT_FILTER_COUNT.calls, ORIENT_FILTER_COUNT.exact
    outside = _leaves_outside(V, js, src)
    immediate = ~outside
    shadow[immediate] = ((js[immediate] + 1) % n) if forward_order else js[immediate]
    clear[immediate] = 0.0
    # The pass's shadow edge (where j left the stack) bounds the search: the ray crosses it,
    # so the first hit is no farther. Without one, j is a strict hull corner: nothing ahead.
    outside &= bound_edge >= 0
    rest = np.flatnonzero(outside)
    if len(rest):
        C, S = V[js[rest]], V[src[rest]]
        reach = _search_reach(polygon, C, S, bound_edge[rest])
        qi, ei, t = _ray_candidates(polygon, js[rest], C, S, reach)
        ulen = np.hypot(C[:, 0] - S[:, 0], C[:, 1] - S[:, 1])
        for r, e, tbest in _nearest_per_ray(V, js[rest], C, S, qi, ei, t, forward_order):
            shadow[rest[r]] = (e + 1) % n
            clear[rest[r]] = tbest * float(ulen[r])
    counter[0] += ORIENT_FILTER_COUNT.calls - before[0]
    counter[1] += ORIENT_FILTER_COUNT.exact - before[1]
    return shadow, clear


def _leaves_outside(V: NDArray[np.float64], js: NDArray[np.int64], src: NDArray[np.int64]) -> NDArray[np.bool_]:
    """(m,) bool: the ray from ``src`` through ``j`` continues outside the polygon just beyond ``j``
    (else it enters at ``j``, or runs along an edge at ``j``: clearance 0). Exact."""
    n = len(V)
    m = len(js)
    C, S = V[js], V[src]
    U, W = V[(js - 1) % n], V[(js + 1) % n]
    u = C - S
    # A source that is a neighbour gives an exactly degenerate triple: skip the predicate.
    o_us = np.zeros(m, dtype=np.int64)
    o_ws = np.zeros(m, dtype=np.int64)
    nu = src != (js - 1) % n
    nw = src != (js + 1) % n
    if nu.any():
        o_us[nu] = orient(C[nu], U[nu], S[nu])
    if nw.any():
        o_ws[nw] = orient(C[nw], W[nw], S[nw])
    s_uw = np.asarray(orient(C, U, W))
    # cross(U - c, u) = -o_us, cross(u, W - c) = o_ws
    along_u = (o_us == 0) & _same_direction(U[:, 0] - C[:, 0], U[:, 1] - C[:, 1], u[:, 0], u[:, 1])
    along_w = (o_ws == 0) & _same_direction(W[:, 0] - C[:, 0], W[:, 1] - C[:, 1], u[:, 0], u[:, 1])
    inside_small = (-o_us > 0) & (o_ws > 0)
    inside_big = ~((-o_ws > 0) & (o_us > 0))
    out = np.where(s_uw > 0, inside_small, np.where(s_uw < 0, inside_big, -o_us > 0)) & ~along_u & ~along_w
    return cast("NDArray[np.bool_]", out)


def _search_reach(
    polygon: Polygon, C: NDArray[np.float64], S: NDArray[np.float64], be: NDArray[np.int64]
) -> NDArray[np.float64]:
    """(k,) float: length along each ray ``S → C`` beyond ``C`` within which the first hit lies.

    The crossing with the pass's shadow edge ``be`` when it is certified (exact orientations),
    with a little slack; else a length that leaves the polygon's bounding box.
    """
    V = polygon.vertices
    n = polygon.n
    u = C - S
    ulen = np.hypot(u[:, 0], u[:, 1])
    lo, hi = V.min(axis=0), V.max(axis=0)
    reach = np.full(len(C), 2.0 * float(np.hypot(*(hi - lo))) + 1.0)
    bp, bq = V[(be - 1) % n], V[be % n]
    ob_p = np.asarray(orient(S, C, bp))
    ob_q = np.asarray(orient(S, C, bq))
    ob_c = np.asarray(orient(bp, bq, C))
    valid = (ob_p * ob_q < 0) & (np.sign(ob_c) == np.sign(ob_q))
    wb = bq - bp
    denb = u[:, 0] * wb[:, 1] - u[:, 1] * wb[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        tb = ((bp[:, 0] - C[:, 0]) * wb[:, 1] - (bp[:, 1] - C[:, 1]) * wb[:, 0]) / denb
    valid &= np.isfinite(tb) & (tb > 0)
    return cast("NDArray[np.float64]", np.where(valid, tb * ulen * (1 + RES.ray_reach_slack) + polygon.length_tol("coincide"), reach))


def _ray_candidates(
    polygon: Polygon, js: NDArray[np.int64], C: NDArray[np.float64], S: NDArray[np.float64], reach: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
    """Edges each ray ``S → C`` (beyond ``C``, within ``reach``) hits, decided exactly.

    Returns ``(qi, ei, t)`` sorted by ray then parameter: ray index, edge ``(ei, ei + 1)`` and
    the float ray parameter of the hit (in units of ``|C − S|``).
    """
    import shapely

    V = polygon.vertices
    n = polygon.n
    u = C - S
    ulen = np.hypot(u[:, 0], u[:, 1])
    ends = C + u * (reach / ulen)[:, None]
    rays = shapely.linestrings(np.stack([C, ends], axis=1))
    P, Q = V, np.roll(V, -1, axis=0)
    edges = shapely.linestrings(np.stack([P, Q], axis=1))
    # Candidates: edges GEOS sees crossing the (float) ray segment, plus both edges of every
    # vertex within the coincidence tolerance of it (a ray grazing a vertex exactly may miss
    # it in floating point); every candidate is then decided exactly below.
    qe, ee = shapely.STRtree(edges).query(rays, predicate="intersects")
    qv, vv = shapely.STRtree(shapely.points(V)).query(
        rays, predicate="dwithin", distance=polygon.length_tol("coincide") + FLOOR
    )
    key = np.unique(np.concatenate([qe * n + ee, qv * n + vv, qv * n + (vv - 1) % n]))
    qi, ei = key // n, key % n
    jj = js[qi]
    keep = (ei != jj) & ((ei + 1) % n != jj)
    qi, ei = qi[keep], ei[keep]
    c, s = C[qi], S[qi]
    p, q = P[ei], Q[ei]
    op = np.asarray(orient(s, c, p))
    oq = np.asarray(orient(s, c, q))
    opq = np.asarray(orient(p, q, c))
    dvx, dvy = c[:, 0] - s[:, 0], c[:, 1] - s[:, 1]
    ahead_p = (op == 0) & _same_direction(p[:, 0] - c[:, 0], p[:, 1] - c[:, 1], dvx, dvy)
    ahead_q = (oq == 0) & _same_direction(q[:, 0] - c[:, 0], q[:, 1] - c[:, 1], dvx, dvy)
    cross_ahead = (op * oq < 0) & (np.sign(opq) == np.sign(oq))
    hit = cross_ahead | ahead_p | ahead_q
    qi, ei, c, s, p, q = qi[hit], ei[hit], c[hit], s[hit], p[hit], q[hit]
    ahead_p, ahead_q = ahead_p[hit], ahead_q[hit]
    uu = c - s
    w = q - p
    den = uu[:, 0] * w[:, 1] - uu[:, 1] * w[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t_cross = ((p[:, 0] - c[:, 0]) * w[:, 1] - (p[:, 1] - c[:, 1]) * w[:, 0]) / den
        uu2 = (uu * uu).sum(axis=1)
        tp = np.where(ahead_p, ((p - c) * uu).sum(axis=1) / uu2, np.inf)
        tq = np.where(ahead_q, ((q - c) * uu).sum(axis=1) / uu2, np.inf)
    t = np.where(ahead_p | ahead_q, np.minimum(tp, tq), t_cross)
    t = np.maximum(t, 0.0)
    order = np.lexsort((t, qi))
    return qi[order], ei[order], t[order]


def _nearest_per_ray(
    V: NDArray[np.float64],
    js: NDArray[np.int64],
    C: NDArray[np.float64],
    S: NDArray[np.float64],
    qi: NDArray[np.int64],
    ei: NDArray[np.int64],
    t: NDArray[np.float64],
    forward_order: bool,
) -> list[tuple[int, int, float]]:
    """``(ray, edge, t)`` of the first hit of each ray, from the sorted candidates of
    :func:`_ray_candidates`; float near-ties are re-decided in rational arithmetic, exact ties
    go to the edge met first in the pass's order."""
    n = len(V)
    P, Q = V, np.roll(V, -1, axis=0)
    first = np.r_[True, qi[1:] != qi[:-1]] if len(qi) else np.zeros(0, bool)
    starts = np.flatnonzero(first)
    bounds = np.r_[starts, len(qi)] if len(qi) else np.zeros(1, np.int64)
    out: list[tuple[int, int, float]] = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        r = int(qi[a])
        j = int(js[r])
        tmin = t[a]
        near = b
        for k in range(a + 1, b):
            if t[k] > tmin * (1 + RES.ray_tie) + FLOOR:
                near = k
                break
        if near - a == 1:
            e, tbest = int(ei[a]), float(tmin)
        else:
            cand = [(_exact_t(C[r], S[r], P[int(ei[k])], Q[int(ei[k])]), int(ei[k])) for k in range(a, near)]
            tq_, e = min(cand, key=lambda te: (te[0], (te[1] - j) % n if forward_order else (j - 1 - te[1]) % n))
            tbest = float(tq_)
        out.append((r, e, tbest))
    return out


# ------------------------------------------------------------------------------- public
def convex_ropes(
    polygon: Polygon, *, clearances: bool = True, progress: Callable[[int, int], None] | None = None
) -> ConvexRopes:
    """CCW and CW convex ropes, visible vertices, view ranges, shadows and clearances.

    Parameters
    ----------
    polygon : Polygon
        Any simple polygon (validated by :meth:`Polygon.from_points`).
    clearances : bool
        Also find shadows and clearances (exact ray shooting over an STR-tree of the
        edges; its cost grows with how many edges lie near each ray, which for long
        grazing rays dominates the linear rope passes). ``False`` leaves them −1 / NaN.
    progress : callable(done, total), optional
        Called after each of the four steps (the CCW and CW rope passes, the CCW and CW
        shadows), counted in vertices: ``total = 4 n``.

    Returns
    -------
    ConvexRopes

    Raises
    ------
    ProblemSizeError
        More than :data:`MAX_ROPE_VERTICES` vertices.
    """
    n = polygon.n
    if n > MAX_ROPE_VERTICES:
        raise ProblemSizeError(
            f"convex_ropes handles at most {MAX_ROPE_VERTICES} vertices, got {n}", size=n, limit=MAX_ROPE_VERTICES
        )
    V = polygon.vertices
    root = int(np.lexsort((V[:, 1], V[:, 0]))[0])
    counter = [0, 0]

    def step(k: int) -> None:
        if progress is not None:
            progress(k * n, 4 * n)

    ccw_src, ccw_bound = _pass_in_polygon(V, root, 1, counter)
    step(1)
    cw_src, cw_bound = _pass_in_polygon(V, root, -1, counter)
    step(2)
    visible = (ccw_src >= 0) & (cw_src >= 0)
    ccw_src[~visible] = -1
    cw_src[~visible] = -1
    vis = np.flatnonzero(visible)
    view = np.full((n, 2), np.nan)
    ccw_shadow = np.full(n, -1, dtype=np.int64)
    cw_shadow = np.full(n, -1, dtype=np.int64)
    ccw_clr = np.full(n, np.nan)
    cw_clr = np.full(n, np.nan)
    if len(vis):
        da = V[ccw_src[vis]] - V[vis]
        db = V[cw_src[vis]] - V[vis]
        view[vis, 0] = np.arctan2(da[:, 1], da[:, 0])
        view[vis, 1] = np.arctan2(db[:, 1], db[:, 0])
    if len(vis) and clearances:
        ccw_shadow[vis], ccw_clr[vis] = _first_hits(polygon, vis, ccw_src[vis], True, counter, ccw_bound[vis])
        step(3)
        cw_shadow[vis], cw_clr[vis] = _first_hits(polygon, vis, cw_src[vis], False, counter, cw_bound[vis])
    step(4)
    for a in (ccw_src, cw_src, visible, view, ccw_shadow, cw_shadow, ccw_clr, cw_clr):
        a.setflags(write=False)
    return ConvexRopes(
        polygon=polygon,
        root=root,
        ccw_source=ccw_src,
        cw_source=cw_src,
        visible=visible,
        view_range=view,
        ccw_shadow=ccw_shadow,
        cw_shadow=cw_shadow,
        ccw_clearance=ccw_clr,
        cw_clearance=cw_clr,
        orientation_tests=counter[0],
        exact_tests=counter[1],
    )


def _pass_in_polygon(
    V: NDArray[np.float64], root: int, sign: int, counter: list[int]
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """One rope pass in polygon indices: ``(source, bound)``, the rope sources and the CCW end
    vertex of each vertex's shadow edge in the pass (``-1`` where undefined).

    CCW pass (``sign = 1``) on ``(root + t) mod n``; CW pass on the reversed order mirrored
    (y → −y), which is counter-clockwise again with the same leftmost vertex 0.
    """
    n = len(V)
    idx = (root + sign * np.arange(n + 1)) % n
    X = V[idx] * np.array([1.0, float(sign)])
    wcum = _cumulative_windings(X, counter)
    src_int, shadow_int = _rope_pass(X[:, 0].tolist(), X[:, 1].tolist(), wcum, counter)
    arr = np.asarray(src_int[:n], dtype=np.int64)
    res = np.full(n, -1, dtype=np.int64)
    res[idx[:n]] = np.where(arr >= 0, idx[np.clip(arr, 0, n)], -1)
    # Pass edge (i-1, i) is polygon edge idx[i-1]–idx[i]; name it by its CCW end vertex.
    sh = np.asarray(shadow_int[:n], dtype=np.int64)
    end = np.where(sign > 0, idx[np.clip(sh, 0, n)], idx[np.clip(sh - 1, 0, n)])
    bound = np.full(n, -1, dtype=np.int64)
    bound[idx[:n]] = np.where(sh >= 0, end, -1)
    return res, bound


def reachable_surfaces(polygon: Polygon | ConvexRopes) -> tuple[ReachableSurface, ...]:
    """Every reachable grasping surface ``(j, source_j)``, CCW class first, then CW.

    A surface is real when the boundary between ``j`` and ``source_j`` (on the rope's
    side) is one straight run of edges, and a virtual (two-point) surface otherwise. The root's CCW and CW surfaces are the hull
    edges at the root, listed once each like every other vertex's.
    """
    R = polygon if isinstance(polygon, ConvexRopes) else convex_ropes(polygon)
    V = R.polygon.vertices
    n = R.n

    def is_virtual(a: int, b: int) -> bool:
        """Not one straight run of edges from a forward to b (collinear vertices allowed)."""
        k = (a + 1) % n
        while k != b:
            if orient(V[a], V[b], V[k]) != 0:
                return True
            k = (k + 1) % n
        return False

    out: list[ReachableSurface] = []
    for rope, src, clr in ((RopeClass.CCW, R.ccw_source, R.ccw_clearance), (RopeClass.CW, R.cw_source, R.cw_clearance)):
        for j in R.visible_vertices:
            s = int(src[j])
            d = V[s] - V[j]
            out.append(
                ReachableSurface(
                    j=int(j),
                    source=s,
                    rope=rope,
                    virtual=is_virtual(s, int(j)) if rope is RopeClass.CCW else is_virtual(int(j), s),
                    direction=float(math.atan2(d[1], d[0])),
                    length=float(math.hypot(d[0], d[1])),
                    clearance=float(clr[j]),
                )
            )
    return tuple(out)
