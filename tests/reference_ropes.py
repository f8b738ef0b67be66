"""Brute-force reference for convex ropes, independent of the stack algorithm.

Definitions (exact, from the paper's geometry, not from its algorithm):

* A ray from vertex ``j`` is *free* when the open ray misses the closed polygon.
  The free directions form one open arc ``(α, β)`` (counter-clockwise).
* ``α`` is the direction to a vertex ``k`` such that the ray towards ``k``,
  turned counter-clockwise by an infinitesimal angle, is free (symbolic
  perturbation: decided with exact orientations only). ``ccw_source`` is the
  farthest such ``k``; ``cw_source`` likewise with a clockwise turn.
* The ray from the source through ``j``, beyond ``j``, first meets the polygon at
  the shadow point (found with rational arithmetic over every edge); the
  clearance is its distance from ``j``; the shadowed edge is the edge holding
  that point, ties broken by the order in which the pass meets edges (forward
  from ``j`` for the CCW rope, backward for the CW rope).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from analytic.predicates import orient


def _forward(c: np.ndarray, k: np.ndarray, p: np.ndarray) -> bool:
    """For p collinear with c→k: is p strictly ahead of c in the direction of k?"""
    if k[0] != c[0]:
        return (p[0] > c[0]) == (k[0] > c[0]) and p[0] != c[0]
    return (p[1] > c[1]) == (k[1] > c[1]) and p[1] != c[1]


def _cross(a: tuple[Fraction, Fraction], b: tuple[Fraction, Fraction]) -> int:
    d = a[0] * b[1] - a[1] * b[0]
    return (d > 0) - (d < 0)


def _same_dir(a: tuple[Fraction, Fraction], b: tuple[Fraction, Fraction]) -> bool:
    return _cross(a, b) == 0 and a[0] * b[0] + a[1] * b[1] > 0


def _dir(p: np.ndarray, q: np.ndarray) -> tuple[Fraction, Fraction]:
    """Exact vector q - p."""
    return (Fraction(float(q[0])) - Fraction(float(p[0])), Fraction(float(q[1])) - Fraction(float(p[1])))


def _in_exterior(V: np.ndarray, j: int, d: tuple[Fraction, Fraction], *, ccw: bool) -> bool:
    """Does direction ``d`` turned infinitesimally (CCW if ``ccw``) lie in the exterior angle at ``j``?"""
    n = len(V)
    u = _dir(V[j], V[(j - 1) % n])  # exterior arc: from u CCW to w
    w = _dir(V[j], V[(j + 1) % n])
    if _same_dir(u, d):
        return ccw
    if _same_dir(w, d):
        return not ccw
    s_uw = _cross(u, w)
    if s_uw > 0:
        return _cross(u, d) > 0 and _cross(d, w) > 0
    if s_uw < 0:
        return not (_cross(w, d) > 0 and _cross(d, u) > 0)
    return _cross(u, d) > 0


def _perturbed_free(V: np.ndarray, j: int, kpt: np.ndarray, *, ccw: bool) -> bool:
    n = len(V)
    c = V[j]
    if not _in_exterior(V, j, _dir(c, kpt), ccw=ccw):
        return False
    side = 1 if ccw else -1
    idx = np.array([e for e in range(n) if e != j and (e + 1) % n != j])
    P, Q = V[idx], V[(idx + 1) % n]
    cc = np.broadcast_to(c, P.shape)
    kk = np.broadcast_to(kpt, P.shape)
    op = np.asarray(orient(cc, kk, P))
    oq = np.asarray(orient(cc, kk, Q))
    oj = np.asarray(orient(P, Q, cc))
    for m in range(len(idx)):
        a, b = int(op[m]), int(oq[m])
        if a * b < 0:
            if int(np.sign(oj[m])) == b:
                return False
            continue
        if a == 0 and b == side and _forward(c, kpt, P[m]):
            return False
        if b == 0 and a == side and _forward(c, kpt, Q[m]):
            return False
    return True


def _farthest(c: np.ndarray, V: np.ndarray, ks: list[int]) -> int:
    def key(k: int) -> float:
        d = V[k] - c
        return abs(float(d[0])) if d[0] != 0 else abs(float(d[1]))

    return max(ks, key=key)


def _first_hit(V: np.ndarray, s: int, j: int, *, forward_order: bool) -> tuple[int, float]:
    """(shadow, clearance) of the ray from V[s] through V[j], beyond V[j] (shadow −1: none)."""
    n = len(V)
    u = V[j] - V[s]
    # Does the ray start inside the polygon or along one of j's edges? (clearance 0)
    d = _dir(V[s], V[j])
    inside = not _in_exterior(V, j, d, ccw=True) or not _in_exterior(V, j, d, ccw=False)
    F = [(Fraction(float(x)), Fraction(float(y))) for x, y in V]
    bx, by = F[j]
    ux, uy = F[j][0] - F[s][0], F[j][1] - F[s][1]  # exact direction
    ulen = math.hypot(float(u[0]), float(u[1]))

    def key(e: int) -> int:
        return (e - j) % n if forward_order else (j - 1 - e) % n

    if inside:
        e = j if forward_order else (j - 1) % n
        return (e + 1) % n, 0.0
    best: tuple[Fraction, int] | None = None
    for e in range(n):
        if e == j or (e + 1) % n == j:
            continue
        (px, py), (qx, qy) = F[e], F[(e + 1) % n]
        wx, wy = qx - px, qy - py
        den = ux * wy - uy * wx
        cands: list[Fraction] = []
        if den != 0:
            t = ((px - bx) * wy - (py - by) * wx) / den
            lam = ((px - bx) * uy - (py - by) * ux) / den
            if t > 0 and 0 <= lam <= 1:
                cands.append(t)
        elif (px - bx) * uy - (py - by) * ux == 0:  # collinear with the ray
            for qxx, qyy in ((px, py), (qx, qy)):
                t = ((qxx - bx) * ux + (qyy - by) * uy) / (ux * ux + uy * uy)
                if t > 0:
                    cands.append(t)
        for t in cands:
            if best is None or t < best[0] or (t == best[0] and key(e) < key(best[1])):
                best = (t, e)
    if best is None:
        return -1, math.inf
    return (best[1] + 1) % n, float(best[0]) * ulen


@dataclass(frozen=True)
class ReferenceRopes:
    visible: np.ndarray
    ccw_source: np.ndarray
    cw_source: np.ndarray
    ccw_shadow: np.ndarray
    cw_shadow: np.ndarray
    ccw_clearance: np.ndarray
    cw_clearance: np.ndarray


def reference_ropes(V: np.ndarray) -> ReferenceRopes:
    """Brute force (about n³ exact predicates): see the module docstring. ``V`` counter-clockwise."""
    V = np.asarray(V, dtype=float)
    n = len(V)
    vis = np.zeros(n, bool)
    a_src = np.full(n, -1)
    b_src = np.full(n, -1)
    a_sh = np.full(n, -1)
    b_sh = np.full(n, -1)
    a_cl = np.full(n, np.nan)
    b_cl = np.full(n, np.nan)
    for j in range(n):
        A = [k for k in range(n) if k != j and _perturbed_free(V, j, V[k], ccw=True)]
        B = [k for k in range(n) if k != j and _perturbed_free(V, j, V[k], ccw=False)]
        if not A or not B:
            assert not A and not B, f"vertex {j}: one-sided free arc {A} {B}"
            continue
        vis[j] = True
        a_src[j] = _farthest(V[j], V, A)
        b_src[j] = _farthest(V[j], V, B)
        a_sh[j], a_cl[j] = _first_hit(V, int(a_src[j]), j, forward_order=True)
        b_sh[j], b_cl[j] = _first_hit(V, int(b_src[j]), j, forward_order=False)
    return ReferenceRopes(vis, a_src, b_src, a_sh, b_sh, a_cl, b_cl)


# ------------------------------------------------------------------ random simple polygons
def _segments_cross(p1, p2, q1, q2) -> bool:  # type: ignore[no-untyped-def]
    o1, o2 = orient(p1, p2, q1), orient(p1, p2, q2)
    o3, o4 = orient(q1, q2, p1), orient(q1, q2, p2)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    return False


def random_simple_polygon(rng: np.random.Generator, n: int, grid: int | None = 8) -> np.ndarray | None:
    """A random simple polygon by 2-opt untangling of a random tour (pockets and folds).

    With ``grid`` the vertices are integer points (many exact collinearities).
    Returns None when untangling did not converge quickly or the tour degenerated.
    """
    if grid is not None:
        pts = np.unique(rng.integers(0, grid, size=(3 * n, 2)), axis=0).astype(float)
        if len(pts) < n:
            return None
        pts = pts[rng.permutation(len(pts))[:n]]
    else:
        pts = rng.random((n, 2))
    order = list(range(n))
    for _ in range(50 * n):
        changed = False
        for a in range(n):
            for b in range(a + 2, n):
                if a == 0 and b == n - 1:
                    continue
                p1, p2 = pts[order[a]], pts[order[a + 1]]
                q1, q2 = pts[order[b]], pts[order[(b + 1) % n]]
                if _segments_cross(p1, p2, q1, q2):
                    order[a + 1 : b + 1] = order[a + 1 : b + 1][::-1]
                    changed = True
        if not changed:
            return pts[order]
    return None
