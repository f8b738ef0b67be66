"""Immobility predicates for frictionless point fingers on a polygon (van der Stappen et al., §2).

A finger is a point on the boundary of ``P``: in the interior of an edge, or at a
*concave* (reflex) vertex, where it imposes the constraints of both incident edges
(paper, Fig. 1b). Convex vertices are not contact locations. Each constraint is a
point ``a`` and the unit *inward* normal ``n`` of its edge; the contact wrench is
``w = (n, a × n)`` and a twist ``t = (v, ω)`` of ``P`` is allowed to first order iff
``w · t ≥ 0`` for every constraint (the finger does not enter ``P``).

Form closure (Reuleaux's method, exact)
    The wrenches positively span R³, i.e. no twist ``t ≠ 0`` has ``W t ≥ 0``. If such
    a twist exists, the cone ``{t : W t ≥ 0}`` has an extreme ray on two constraint
    planes, ``t = ±(w_i × w_j)``: the rotation about the intersection ``l(a_i) ∩ l(a_j)``
    of two normal lines (a translation when they are parallel) — exactly the candidate
    rotation centres of Reuleaux's graphical method. ``w_k · (w_i × w_j) =
    det(w_i, w_j, w_k)``, so the verdict depends only on the signs of the 3×3
    determinants of wrench triples: zero iff the three normal lines are concurrent
    (the paper's critical grasps). Signs are *exact* for the input as given (float
    filter with an error bound, rational re-evaluation when uncertain).

2nd-order immobility (Rimon & Burdick; paper Lemma 1, corrected)
    When form closure fails, the first-order free motions are rotations about points
    ``p`` where normal lines meet. A point finger on a straight edge at signed
    distance ``s = (p − a)·n`` from ``p`` penetrates at second order (gap ``−s θ²/2``)
    when ``s > 0`` (``p`` on ``l⁺(a)``). The part may still escape by adding a
    second-order correction ``t₂`` with ``w_i·t₂ ≥ s_i`` for the active contacts;
    by Farkas' lemma this is impossible iff some equilibrium ``λ ≥ 0`` of the active
    wrenches (``Σ λ_i w_i = 0``) has ``Σ λ_i s_i > 0``. For three fingers with
    concurrent normals ``λ`` is unique and ``Σ λ_i s_i`` equals (up to a positive
    factor) twice the signed area of the triangle bounded by the three *edge lines*:
    immobile iff those lines enclose a triangle on ``P``'s side. The paper's Lemma 1
    asks only that ``p`` lie on at least one ``l⁺(a_i)``, which is necessary but not
    sufficient for non-convex parts (a counter-example is in ``tests/test_immobility.py``);
    for convex parts the two conditions coincide. :class:`ImmobilityVerdict` reports
    both (``lemma1``).

Form closure with a line (Lemma 2)
    A line contact along a convex-hull edge ``e = v_i v_{i+1}`` is the cone of the
    contact wrenches at its two endpoints with normal ``n_e``; the grasp is in form
    closure iff these two plus the finger wrenches positively span R³.

Degeneracy. ``degenerate`` is set when the verdict could change under a perturbation
of the fingers by ``TOL.degenerate · D`` along the boundary: a relevant triple
determinant (normalised to unit normals and ``D``) is within ``TOL.degenerate`` of
zero without being structurally zero (three parallel edges), or the 2nd-order sum
``Σ λ s`` is within it of zero. ``immobile`` is still the exact answer for the input.

Examples
--------
>>> from analytic import Polygon
>>> T = Polygon.from_points([(0, 0), (1, 0), (0.5, 3 ** 0.5 / 2)])
>>> mids = (T.vertices + T.vertices[[1, 2, 0]]) / 2
>>> is_form_closure(T, mids).immobile, is_second_order_immobile(T, mids).immobile
(False, True)
"""

from __future__ import annotations

import enum
import itertools
from dataclasses import dataclass
from fractions import Fraction
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ConvexVertexContactError, DuplicatePointsError, NotHullEdgeError, PointNotOnBoundaryError
from .polygon import Polygon, as_points
from .tolerance import EPS, TOL

__all__ = [
    "Contact",
    "Reason",
    "ImmobilityVerdict",
    "contacts",
    "wrenches",
    "is_form_closure",
    "is_second_order_immobile",
    "is_form_closure_with_line",
    "hull_edges",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Contact:
    """One contact constraint: a finger point on one edge.

    Attributes
    ----------
    finger : int
        Index of the finger (row of the input points); a finger at a concave vertex
        yields two contacts with the same ``finger``.
    edge : int
        Edge index ``i`` (from vertex ``i`` to ``i + 1``).
    point : (2,) tuple of float
        The finger position as given (the line of action is what matters).
    normal : (2,) tuple of float
        Unit inward normal of the edge.
    vertex : int or None
        The concave vertex when the finger sits at one.
    """

    finger: int
    edge: int
    point: tuple[float, float]
    normal: tuple[float, float]
    vertex: int | None = None


class Reason(str, enum.Enum):
    """Why a verdict came out as it did."""

    FORM_CLOSURE = "form_closure"
    TOO_FEW_WRENCHES = "too_few_wrenches"
    FREE_TWIST = "free_twist"  # a first-order motion separates or rolls (Reuleaux centre found)
    SECOND_ORDER = "second_order"  # first-order free rotation blocked by curvature (Σλs > 0)
    SECOND_ORDER_FREE = "second_order_free"  # free rotation not blocked at second order
    TRANSLATION = "translation"  # a free translation (flat edges give no second-order term)
    OPEN_CONE = "open_cone"  # first-order free cone has dimension ≥ 2


@dataclass(frozen=True)
class ImmobilityVerdict:
    """Result of an immobility predicate.

    Attributes
    ----------
    immobile : bool
        The exact answer for the input as given.
    degenerate : bool
        The input is within ``TOL.degenerate`` of a critical configuration where the
        answer changes; do not rely on ``immobile`` under perturbation.
    reason : Reason
    margin : float
        Smallest relevant normalised determinant (form closure) or ``Σ λ s / D``
        (2nd order); its magnitude says how far from critical the grasp is.
    center : (2,) tuple or None
        A free (first-order) rotation centre when one exists (world coordinates; None
        for translations and form closure).
    lemma1 : bool or None
        For 2nd-order verdicts: the paper's Lemma 1 condition (concurrent normals,
        positively spanning, ``p`` on some ``l⁺``); None otherwise.
    contacts : tuple of Contact
    """

    immobile: bool
    degenerate: bool
    reason: Reason
    margin: float
    center: tuple[float, float] | None
    lemma1: bool | None
    contacts: tuple[Contact, ...]

    def __bool__(self) -> bool:
        return self.immobile


# ----------------------------------------------------------------------------- contacts
def contacts(polygon: Polygon, points: ArrayLike) -> tuple[Contact, ...]:
    """Validate finger ``points`` ``(m, 2)`` on ``polygon`` and return their contact constraints.

    Raises
    ------
    PointNotOnBoundaryError
        A point farther than ``TOL.contact · D`` from the boundary (``index``, ``distance``).
    ConvexVertexContactError
        A point within ``TOL.coincide · D`` of a convex vertex (``index``, ``vertex``).
    DuplicatePointsError
        Two points within ``TOL.coincide · D`` of each other (``indices``).
    """
    pts = as_points(points, "finger points")
    V = polygon.vertices
    E = polygon.edge_vectors
    L2 = polygon.edge_lengths**2
    near = polygon.length_tol("coincide")
    on = polygon.length_tol("contact")
    for i, j in itertools.combinations(range(len(pts)), 2):
        d = float(np.hypot(*(pts[i] - pts[j])))
        if d <= near:
            raise DuplicatePointsError(f"finger points {i} and {j} coincide (distance {d:.3g})", indices=(i, j), distance=d)
    inward = np.c_[-E[:, 1], E[:, 0]] / np.sqrt(L2)[:, None]
    out: list[Contact] = []
    for idx, p in enumerate(pts):
        dv = np.hypot(*(V - p).T)
        k = int(np.argmin(dv))
        if dv[k] <= near:
            turn = int(polygon.turns[k])
            if turn > 0:
                raise ConvexVertexContactError(
                    f"finger {idx} at {p.tolist()} is at convex vertex {k} {V[k].tolist()}, which is not a contact location",
                    index=idx,
                    vertex=k,
                )
            prev = (k - 1) % polygon.n
            if turn < 0:
                for e in (prev, k):
                    out.append(Contact(idx, e, (float(p[0]), float(p[1])), tuple(map(float, inward[e])), k))  # type: ignore[arg-type]
            else:  # straight vertex: both edges share the normal
                out.append(Contact(idx, k, (float(p[0]), float(p[1])), tuple(map(float, inward[k])), None))  # type: ignore[arg-type]
            continue
        t = np.clip(((p - V) * E).sum(axis=1) / L2, 0.0, 1.0)
        d = np.hypot(*(V + t[:, None] * E - p).T)
        e = int(np.argmin(d))
        if d[e] > on:
            raise PointNotOnBoundaryError(
                f"finger {idx} at {p.tolist()} is {d[e]:.3g} from the boundary (tolerance {on:.3g})",
                index=idx,
                distance=float(d[e]),
            )
        out.append(Contact(idx, e, (float(p[0]), float(p[1])), tuple(map(float, inward[e])), None))  # type: ignore[arg-type]
    return tuple(out)


def wrenches(polygon: Polygon, cs: tuple[Contact, ...]) -> FloatArray:
    """(k, 3) float: unit-normal wrenches ``(n, (a − c) × n / D)`` about the centroid ``c``."""
    c = polygon.centroid
    D = polygon.diameter
    a = np.array([x.point for x in cs], dtype=float).reshape(-1, 2) - c
    n = np.array([x.normal for x in cs], dtype=float).reshape(-1, 2)
    m = (a[:, 0] * n[:, 1] - a[:, 1] * n[:, 0]) / D
    return cast("FloatArray", np.c_[n, m])


# --------------------------------------------------------------------- exact determinants
def _exact_det(ws: list[tuple[Fraction, Fraction, Fraction]]) -> Fraction:
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = ws
    return a0 * (b1 * c2 - b2 * c1) - a1 * (b0 * c2 - b2 * c0) + a2 * (b0 * c1 - b1 * c0)


def _triple_signs(polygon: Polygon, cs: tuple[Contact, ...]) -> tuple[dict[tuple[int, int, int], int], dict[tuple[int, int, int], float], set[tuple[int, int, int]]]:
    """Exact signs and normalised values of det(w_i, w_j, w_k) for i < j < k, and the structural zeros."""
    V = polygon.vertices
    k = len(cs)
    # Exact wrench (N, a × N) from the float inputs: N = J(v_{i+1} − v_i) exactly in rationals.
    exact: list[tuple[Fraction, Fraction, Fraction]] = []
    fl = np.zeros((k, 3))
    mag = np.zeros((k, 3))
    for r, c in enumerate(cs):
        j = (c.edge + 1) % polygon.n
        ex = Fraction(float(V[j, 0])) - Fraction(float(V[c.edge, 0]))
        ey = Fraction(float(V[j, 1])) - Fraction(float(V[c.edge, 1]))
        ax, ay = Fraction(c.point[0]), Fraction(c.point[1])
        exact.append((-ey, ex, ax * ex + ay * ey))  # a × N with N = (−ey, ex): ax·ex − ay·(−ey)
        fex = float(V[j, 0]) - float(V[c.edge, 0])
        fey = float(V[j, 1]) - float(V[c.edge, 1])
        fl[r] = (-fey, fex, c.point[0] * fex + c.point[1] * fey)
        mag[r] = (abs(fey), abs(fex), abs(c.point[0] * fex) + abs(c.point[1] * fey))
    # Normalised values for the degeneracy margin: unit normals, moments about the centroid over D.
    W = wrenches(polygon, cs)
    signs: dict[tuple[int, int, int], int] = {}
    values: dict[tuple[int, int, int], float] = {}
    structural: set[tuple[int, int, int]] = set()
    for t in itertools.combinations(range(k), 3):
        i, j, l = t
        M = fl[list(t)]
        d = (
            M[0, 0] * (M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1])
            - M[0, 1] * (M[1, 0] * M[2, 2] - M[1, 2] * M[2, 0])
            + M[0, 2] * (M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0])
        )
        A = mag[list(t)]
        perm = (
            A[0, 0] * (A[1, 1] * A[2, 2] + A[1, 2] * A[2, 1])
            + A[0, 1] * (A[1, 0] * A[2, 2] + A[1, 2] * A[2, 0])
            + A[0, 2] * (A[1, 0] * A[2, 1] + A[1, 1] * A[2, 0])
        )
        if abs(d) > 64 * EPS * perm and np.isfinite(d):
            s = 1 if d > 0 else -1
        else:
            e = _exact_det([exact[i], exact[j], exact[l]])
            s = (e > 0) - (e < 0)
        signs[t] = s
        values[t] = float(np.linalg.det(W[list(t)]))
        n = W[list(t), :2]
        par = [abs(n[a, 0] * n[b, 1] - n[a, 1] * n[b, 0]) == 0.0 or _parallel_exact(exact[t[a]], exact[t[b]]) for a, b in ((0, 1), (1, 2), (0, 2))]
        if all(par):
            structural.add(t)
    return signs, values, structural


def _parallel_exact(u: tuple[Fraction, Fraction, Fraction], v: tuple[Fraction, Fraction, Fraction]) -> bool:
    return u[0] * v[1] - u[1] * v[0] == 0


def _sorted3(i: int, j: int, k: int) -> tuple[tuple[int, int, int], int]:
    """Sorted triple and the sign of the permutation that sorts it."""
    t = [i, j, k]
    parity = 1
    for a in range(3):
        for b in range(2 - a):
            if t[b] > t[b + 1]:
                t[b], t[b + 1] = t[b + 1], t[b]
                parity = -parity
    return (t[0], t[1], t[2]), parity


def _form_closure_core(polygon: Polygon, cs: tuple[Contact, ...]) -> tuple[bool, bool, float, tuple[float, float] | None]:
    """(immobile, degenerate, margin, free centre) of the first-order (form-closure) test."""
    k = len(cs)
    if k < 4:
        return False, False, 0.0, None
    tau = polygon.tol.degenerate
    signs, values, structural = _triple_signs(polygon, cs)

    def sign(i: int, j: int, l: int) -> tuple[int, bool, bool]:
        t, par = _sorted3(i, j, l)
        s = signs[t] * par
        uncertain = t not in structural and abs(values[t]) <= tau
        return s, uncertain, t in structural

    W = wrenches(polygon, cs)
    exact_no = False
    possible_no = False
    certain_no = False
    centre: tuple[float, float] | None = None
    margin = np.inf
    for i, j in itertools.combinations(range(k), 2):
        others = [sign(i, j, l) for l in range(k) if l not in (i, j)]
        cross = np.cross(W[i], W[j])
        if all(s == 0 for s, _, _ in others) and np.linalg.norm(cross) == 0.0:
            continue  # same line of action: no candidate ray
        for sgn in (1, -1):
            ok_exact = all(sgn * s >= 0 for s, _, _ in others)
            ok_possible = all(sgn * s >= 0 or u for s, u, _ in others)
            # Structural zeros (three parallel edges) stay zero under any perturbation.
            ok_certain = all((sgn * s > 0 and not u) or st for s, u, st in others)
            if ok_exact:
                exact_no = True
                if centre is None:
                    t = sgn * cross
                    if abs(t[2]) > tau * np.linalg.norm(t):
                        p = np.array([-t[1], t[0]]) / t[2] * polygon.diameter + polygon.centroid
                        centre = (float(p[0]), float(p[1]))
            possible_no |= ok_possible
            certain_no |= ok_certain
        for l in range(k):
            if l not in (i, j):
                tri, _ = _sorted3(i, j, l)
                if tri not in structural:
                    margin = min(margin, abs(values[tri]))
    # Rank < 3 (all determinants zero) leaves every candidate allowed: handled above.
    immobile = not exact_no
    # The verdict is robust when the same answer holds for every sign of the near-zero
    # determinants: no candidate even possibly allowed (closure) or one certainly allowed.
    degenerate = possible_no and not certain_no
    return immobile, bool(degenerate), float(margin if np.isfinite(margin) else 0.0), centre


# ------------------------------------------------------------------------- predicates
def is_form_closure(polygon: Polygon, points: ArrayLike) -> ImmobilityVerdict:
    """Whether frictionless point fingers at ``points`` put ``polygon`` in form closure.

    Parameters
    ----------
    polygon : Polygon
    points : (m, 2) float
        Finger positions on edge interiors or at concave vertices (a concave vertex
        contributes both incident edges' constraints).

    Returns
    -------
    ImmobilityVerdict
        ``immobile`` is exact for the given input; ``degenerate`` flags inputs within
        ``TOL.degenerate`` of a critical grasp (three normals concurrent, two opposite
        normals on one line).
    """
    cs = contacts(polygon, points)
    imm, deg, margin, centre = _form_closure_core(polygon, cs)
    reason = Reason.FORM_CLOSURE if imm else (Reason.TOO_FEW_WRENCHES if len(cs) < 4 else Reason.FREE_TWIST)
    return ImmobilityVerdict(imm, deg, reason, margin, centre, None, cs)


def hull_edges(polygon: Polygon) -> tuple[int, ...]:
    """Indices of the polygon edges that lie on its convex hull (both endpoints consecutive hull vertices)."""
    h = [int(i) for i in polygon.hull_indices]
    n = polygon.n
    out = []
    for a, b in zip(h, h[1:] + h[:1]):
        if (a + 1) % n == b:
            out.append(a)
    return tuple(sorted(out))


def is_form_closure_with_line(polygon: Polygon, hull_edge: int, points: ArrayLike) -> ImmobilityVerdict:
    """Form closure with a line along convex-hull edge ``hull_edge`` and point fingers (Lemma 2).

    The line contact is the cone of the two endpoint wrenches of the edge (its normal
    at both endpoints), so the test is :func:`is_form_closure` on those plus the fingers.

    Raises
    ------
    NotHullEdgeError
        ``hull_edge`` is not an edge of the convex hull.
    """
    if not isinstance(hull_edge, (int, np.integer)) or int(hull_edge) not in hull_edges(polygon):
        raise NotHullEdgeError(
            f"edge {hull_edge} is not a convex-hull edge (hull edges: {list(hull_edges(polygon))})",
            edge=hull_edge,
            hull_edges=list(hull_edges(polygon)),
        )
    e = int(hull_edge)
    fingers = contacts(polygon, points) if len(np.atleast_1d(points)) else ()
    V = polygon.vertices
    n = np.asarray(polygon.outward_normals[e]) * -1.0
    line = tuple(
        Contact(-1, e, (float(V[v, 0]), float(V[v, 1])), (float(n[0]), float(n[1])), None) for v in (e, (e + 1) % polygon.n)
    )
    cs = line + tuple(fingers)
    imm, deg, margin, centre = _form_closure_core(polygon, cs)
    reason = Reason.FORM_CLOSURE if imm else (Reason.TOO_FEW_WRENCHES if len(cs) < 4 else Reason.FREE_TWIST)
    return ImmobilityVerdict(imm, deg, reason, margin, centre, None, cs)


def is_second_order_immobile(polygon: Polygon, points: ArrayLike) -> ImmobilityVerdict:
    """Whether point fingers at ``points`` immobilise ``polygon`` to second order.

    Form closure implies it. Otherwise the first-order free cone ``{t : W t ≥ 0}`` must
    consist of rotations (never translations: straight edges have no curvature term)
    each blocked at second order: some equilibrium ``λ ≥ 0`` of the contacts active for
    the rotation has ``Σ λ_i s_i > 0`` with ``s_i = (p − a_i)·n_i`` (see module notes).
    For three fingers (or a concave vertex and one finger) with concurrent, positively
    spanning normals this is: the three edge lines bound a triangle on ``P``'s side.

    Returns
    -------
    ImmobilityVerdict
        ``reason`` tells which case applied; ``lemma1`` the paper's (weaker) condition
        when exactly three constraints are given.
    """
    cs = contacts(polygon, points)
    fc_imm, fc_deg, fc_margin, _ = _form_closure_core(polygon, cs)
    lemma1 = _lemma1(polygon, cs) if len(cs) == 3 else None
    if fc_imm and not fc_deg:
        return ImmobilityVerdict(True, False, Reason.FORM_CLOSURE, fc_margin, None, lemma1, cs)
    W = wrenches(polygon, cs)
    tau = polygon.tol.degenerate
    rays, kind = _free_rays(W, tau)
    if kind is _Cone.OPEN:
        return ImmobilityVerdict(False, fc_deg, Reason.OPEN_CONE, 0.0, None, lemma1, cs)
    if not rays:  # no free direction found numerically: the (degenerate) first-order verdict stands
        reason = Reason.FORM_CLOSURE if fc_imm else Reason.FREE_TWIST
        return ImmobilityVerdict(fc_imm, True, reason, fc_margin, None, lemma1, cs)
    a = np.array([c.point for c in cs]) - polygon.centroid
    a /= polygon.diameter
    n = W[:, :2]
    worst = np.inf
    degenerate = fc_deg
    centre: tuple[float, float] | None = None
    for t in rays:
        t = t / np.linalg.norm(t)
        if abs(t[2]) <= tau:
            return ImmobilityVerdict(False, degenerate or abs(t[2]) > 0, Reason.TRANSLATION, 0.0, None, lemma1, cs)
        p = np.array([-t[1], t[0]]) / t[2]
        active = np.flatnonzero(np.abs(W @ t) <= np.sqrt(tau))
        s = ((p - a) * n).sum(axis=1)
        best = _best_equilibrium(n, s, active, tau)
        pw = p * polygon.diameter + polygon.centroid
        if best < worst:
            worst = best
            centre = (float(pw[0]), float(pw[1]))
        if abs(best) <= tau:
            degenerate = True
    immobile = bool(worst > 0)
    reason = Reason.SECOND_ORDER if immobile else Reason.SECOND_ORDER_FREE
    if fc_imm:  # degenerate form closure: still immobile exactly
        immobile, reason = True, Reason.FORM_CLOSURE
    return ImmobilityVerdict(immobile, bool(degenerate), reason, float(worst if np.isfinite(worst) else 0.0), centre, lemma1, cs)


class _Cone(enum.StrEnum):
    """What :func:`_free_rays` found: a cone containing a separating direction, or its test rays."""

    OPEN = "open"
    RAYS = "rays"


def _free_rays(W: FloatArray, tau: float) -> tuple[list[FloatArray], _Cone]:
    """Test directions of the first-order free cone ``{t : W t ≥ 0}``.

    Returns ``(rays, kind)``: ``kind`` is ``"open"`` when the cone has a direction that
    separates every contact or is at least 2-dimensional in a way that contains one
    (then the part is mobile), else ``"rays"`` with the extreme rays (and, for a
    2-dimensional face, its mid-direction).
    """
    k = len(W)
    _, sv, vt = np.linalg.svd(W, full_matrices=True) if k else (None, np.zeros(0), np.eye(3))
    rank = int(np.sum(sv > tau * max(1.0, sv[0] if len(sv) else 1.0)))
    if rank <= 1:
        return [], _Cone.OPEN
    if rank == 2:
        t0 = vt[2]
        # Do the wrenches positively span their plane? Project to 2-D and look at angular gaps.
        basis = vt[:2]
        q = W @ basis.T
        ang = np.sort(np.arctan2(q[:, 1], q[:, 0]))
        gaps = np.diff(np.r_[ang, ang[0] + 2 * np.pi])
        if gaps.max() < np.pi - tau:
            return [t0, -t0], _Cone.RAYS
        return [], _Cone.OPEN
    rays: list[FloatArray] = []
    for i, j in itertools.combinations(range(k), 2):
        c = np.cross(W[i], W[j])
        nc = np.linalg.norm(c)
        if nc <= tau:
            continue
        c = c / nc
        for t in (c, -c):
            if np.all(W @ t >= -np.sqrt(tau)) and not any(np.dot(t, r) > 1 - TOL.same_direction for r in rays):
                rays.append(t)
    if not rays:
        return [], _Cone.RAYS
    R = np.array(rays)
    dim = int(np.sum(np.linalg.svd(R, compute_uv=False) > np.sqrt(tau)))
    if dim >= 3:
        return [], _Cone.OPEN
    if dim == 2:
        # A 2-D pointed cone: its extreme rays are the pair farthest apart.
        best, pair = 2.0, (0, 0)
        for i, j in itertools.combinations(range(len(R)), 2):
            d = float(R[i] @ R[j])
            if d < best:
                best, pair = d, (i, j)
        r1, r2 = R[pair[0]], R[pair[1]]
        mid = r1 + r2
        if np.all(W @ mid > np.sqrt(tau) * np.linalg.norm(mid)):
            return [], _Cone.OPEN
        return [r1, r2, mid], _Cone.RAYS
    return [R[0]], _Cone.RAYS


def _best_equilibrium(n: FloatArray, s: FloatArray, active: NDArray[np.int64], tau: float) -> float:
    """max Σλ_i s_i / Σλ_i over equilibria λ ≥ 0 of the active normals (all through one point).

    Extreme equilibria have supports of size 2 (opposite normals) or 3 (positively
    spanning normals); returns ``-inf`` when there is none (nothing blocks the motion).
    """
    best = -np.inf
    act = [int(i) for i in active]
    for i, j in itertools.combinations(act, 2):
        cr = n[i, 0] * n[j, 1] - n[i, 1] * n[j, 0]
        if abs(cr) <= tau and float(n[i] @ n[j]) < 0:
            best = max(best, (s[i] + s[j]) / 2.0)
    for i, j, l in itertools.combinations(act, 3):
        lam = np.array(
            [
                n[j, 0] * n[l, 1] - n[j, 1] * n[l, 0],
                n[l, 0] * n[i, 1] - n[l, 1] * n[i, 0],
                n[i, 0] * n[j, 1] - n[i, 1] * n[j, 0],
            ]
        )
        if np.all(lam > tau) or np.all(lam < -tau):
            lam = np.abs(lam)
            best = max(best, float(lam @ s[[i, j, l]] / lam.sum()))
    return best


def _lemma1(polygon: Polygon, cs: tuple[Contact, ...]) -> bool:
    """The paper's Lemma 1 for three constraints: positively spanning, concurrent, p on some l⁺."""
    W = wrenches(polygon, cs)
    n = W[:, :2]
    def cross(u: FloatArray, v: FloatArray) -> float:
        return float(u[0] * v[1] - u[1] * v[0])

    lam = np.array([cross(n[1], n[2]), cross(n[2], n[0]), cross(n[0], n[1])])
    tau = polygon.tol.degenerate
    if not (np.all(lam > tau) or np.all(lam < -tau)):
        return False
    if abs(np.linalg.det(W)) > tau:
        return False
    a = np.array([c.point for c in cs]) - polygon.centroid
    a /= polygon.diameter
    # p = intersection of the first two normal lines.
    A = np.array([[n[0, 1], -n[0, 0]], [n[1, 1], -n[1, 0]]])
    b = np.array([A[0] @ a[0], A[1] @ a[1]])
    p = np.linalg.solve(A, b)
    s = ((p - a) * n).sum(axis=1)
    return bool(np.any(s > tau))
