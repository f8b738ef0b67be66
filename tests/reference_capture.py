"""An independent, brute-force capture decision for a single third robot ``c``.

This is the test oracle for :func:`analytic.classify`. It shares no code with
``analytic/capture.py``: instead of solving event equations on the intervals between
critical orientations, it samples the configuration space densely in θ and looks at
each θ-slice directly (Erickson et al., Section II):

* the slice holds three convex obstacles ``A_θ = a ⊕ P_{θ+π}``, ``B_θ``, ``C_θ``
  (built here as shapely polygons);
* the *pocket* of the slice is the bounded component of the complement of
  ``A_θ ∪ B_θ ∪ C_θ``, i.e. a hole of the union (three pairwise-intersecting convex
  sets whose common intersection is empty bound exactly one hole; otherwise the
  union is simply connected — the nerve theorem);
* at θ = 0 the initial configuration ``p₀`` (the reference point of ``P``) must lie in
  the closure of the pocket, otherwise ``P`` escapes by a pure translation;
* walking θ up (counter-clockwise) and down (clockwise) from 0 in steps of
  ``2π / steps``, the stack of pockets must stay connected (consecutive pockets
  overlap). The walk ends when the pocket disappears — the reason (which pair of
  obstacles stopped intersecting, or the triple intersection gaining interior, i.e.
  ``c`` blocking the rotation) names the outcome — or after a full turn. A step that
  loses the pocket is re-walked in finer sub-steps first, so that near misses (the
  pocket pinching almost to a point and opening again) are not taken for blocks.

Outcomes use the lower-case names of :class:`analytic.capture.Motion`
(``"blocked"``, ``"full_turn"``, ``"escape_ab"``, ``"escape_ac"``, ``"escape_bc"``)
and the event angle is only known to within one sub-step: the reference returns the
bracket ``(θ', θ' + Δ]``. A decision is flagged *ambiguous* when several reasons
hold at the first failing sub-step (two events inside one step) or the pocket jumps
even at the sub-step, in which case tests skip the point.

The cost is ``O(steps)`` shapely operations per point (vectorised over θ and
evaluated in chunks outward from θ = 0, so escapes found early are cheap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from analytic import Polygon

__all__ = ["ReferenceOutcome", "DenseThetaReference", "SUBSTEPS", "MAX_SUBSTEPS"]

#: Fewest and most sub-steps used to re-walk a θ step where the pocket is lost or thin.
SUBSTEPS = 16
MAX_SUBSTEPS = 256


@dataclass(frozen=True)
class ReferenceOutcome:
    """The reference decision for one point ``c``.

    Attributes
    ----------
    code : str
        ``"canonical"`` (c is in X0: both canonical motions were followed),
        ``"translation"`` (no pocket holding p₀ at θ = 0) or ``"invalid"``
        (c inside ``P ⊕ disc(r)`` or overlapping robot a or b).
    ccw, cw : str or None
        Outcome of the counter-clockwise / clockwise canonical motion (``None``
        unless ``code == "canonical"``).
    ccw_bracket, cw_bracket : (float, float) or None
        ``(lo, hi]`` bracket (radians, magnitudes ≥ 0 for both directions) of the
        angle at which the motion ends; ``(2π, 2π)`` for a full turn.
    ambiguous : bool
        Two or more reasons held at the first failing step.
    """

    code: str
    ccw: str | None = None
    cw: str | None = None
    ccw_bracket: tuple[float, float] | None = None
    cw_bracket: tuple[float, float] | None = None
    ambiguous: bool = False

    @property
    def captured(self) -> bool:
        """True when neither canonical motion escapes (Lemma 2)."""
        return self.code == "canonical" and self.ccw in ("blocked", "full_turn") and self.cw in ("blocked", "full_turn")


def _snap(ring, p) -> np.ndarray:
    q = ring.interpolate(ring.project(shapely.Point(np.asarray(p, dtype=float))))
    return np.array([q.x, q.y])


class DenseThetaReference:
    """Dense-θ configuration-space oracle for one capture problem.

    Parameters
    ----------
    polygon : Polygon
        The convex part ``P`` in its initial configuration.
    a, b : (2,) float
        The fixed robots (touching ``P ⊕ disc(radius)``; snapped onto its boundary).
    radius : float
        Robot radius ``r ≥ 0``; the obstacles are built from ``P ⊕ disc(r)``
        (:meth:`Polygon.offset`) with the robots as points.
    steps : int
        Number of θ samples over a full turn.
    chunk : int
        θ samples evaluated per vectorised batch.
    """

    def __init__(self, polygon: Polygon, a, b, radius: float = 0.0, steps: int = 4096, chunk: int = 256) -> None:
        grown = polygon.offset(radius) if radius > 0 else polygon
        self.polygon = polygon
        self.grown = grown
        self.radius = float(radius)
        # Robots touch P ⊕ disc(r) only within tolerance (and the offset's arcs are
        # circumscribed), so snap them onto its boundary: p₀ then lies on ∂A₀ ∩ ∂B₀.
        ring = grown.to_shapely().exterior
        self.a = _snap(ring, a)
        self.b = _snap(ring, b)
        self.steps = int(steps)
        self.chunk = int(chunk)
        self.D = float(grown.diameter)
        self.p0 = np.asarray(grown.centroid, dtype=float)
        self.thetas = 2 * math.pi * np.arange(self.steps) / self.steps
        local = np.asarray(grown.vertices) - self.p0
        self.R = float(np.max(np.hypot(local[:, 0], local[:, 1])))
        c, s = np.cos(self.thetas), np.sin(self.thetas)
        # W[k] = R(θ_k) (V − p0): the polygon rotated about its reference point.
        self._W = np.stack([c[:, None] * local[:, 0] - s[:, None] * local[:, 1], s[:, None] * local[:, 0] + c[:, None] * local[:, 1]], axis=-1)
        # Obstacle of a robot at x: every reference-point position whose placement contains x.
        self._A = shapely.polygons(self.a - self._W)
        self._B = shapely.polygons(self.b - self._W)
        self._ab = shapely.intersects(self._A, self._B)
        self._AB = shapely.intersection(self._A, self._B)
        self._UAB = shapely.union(self._A, self._B)
        self._grown_shape = grown.to_shapely()
        self._len_tol = 1e-7 * self.D
        self._area_tol = 1e-12 * self.D**2

    # ------------------------------------------------------------------ slices
    def _facts(self, A, B, AB, UAB, C, ab) -> dict[str, np.ndarray]:
        ac = shapely.intersects(A, C)
        bc = shapely.intersects(B, C)
        tri = shapely.area(shapely.intersection(AB, C))
        union = shapely.union(UAB, C)
        holes = shapely.get_num_interior_rings(union)
        pocket = np.full(len(C), None, dtype=object)
        thick = np.zeros(len(C))
        for i in np.flatnonzero(holes > 0):
            rings = [shapely.Polygon(union[i].interiors[j]) for j in range(int(holes[i]))]
            pocket[i] = max(rings, key=lambda g: g.area)
            thick[i] = 2 * pocket[i].area / max(pocket[i].length, 1e-300)  # inradius-like size
        return {"ab": ab, "ac": ac, "bc": bc, "tri": tri, "pocket": pocket, "thick": thick}

    def _slices(self, c: np.ndarray, idx: np.ndarray) -> dict[str, np.ndarray]:
        """Per-θ facts for the θ grid indices ``idx`` (taken modulo ``steps``)."""
        k = idx % self.steps
        C = shapely.polygons(c - self._W[k])
        return self._facts(self._A[k], self._B[k], self._AB[k], self._UAB[k], C, self._ab[k])

    def _slices_at(self, c: np.ndarray, thetas: np.ndarray) -> dict[str, np.ndarray]:
        """Per-θ facts at arbitrary orientations (used to sub-step a suspicious θ step)."""
        local = np.asarray(self.grown.vertices) - self.p0
        cs, sn = np.cos(thetas), np.sin(thetas)
        W = np.stack([cs[:, None] * local[:, 0] - sn[:, None] * local[:, 1], sn[:, None] * local[:, 0] + cs[:, None] * local[:, 1]], axis=-1)
        A = shapely.polygons(self.a - W)
        B = shapely.polygons(self.b - W)
        return self._facts(A, B, shapely.intersection(A, B), shapely.union(A, B), shapely.polygons(c - W), shapely.intersects(A, B))

    def _ok(self, pk, prev) -> bool:
        return pk is not None and pk.area > self._area_tol and bool(shapely.intersects(pk, prev))

    def _reasons(self, facts: dict[str, np.ndarray], i: int) -> list[str]:
        reasons = []
        if not facts["ab"][i]:
            reasons.append("escape_ab")
        if not facts["ac"][i]:
            reasons.append("escape_ac")
        if not facts["bc"][i]:
            reasons.append("escape_bc")
        if facts["tri"][i] > self._area_tol:
            reasons.append("blocked")
        return reasons

    def _walk(self, c: np.ndarray, direction: int, pocket0) -> tuple[str, tuple[float, float], bool]:
        """Follow the stack of pockets from θ = 0 in ``direction`` (+1 ccw, −1 cw).

        When a step loses the pocket (or the pocket does not overlap the previous one),
        or the pocket is thinner than the distance obstacles can move in one step (so
        that ``c`` could pass through it unseen), the step is re-walked in
        :data:`SUBSTEPS` sub-steps: near misses (the pocket pinching almost to a point
        and opening again) then stay connected, and the failing sub-step names the
        reason. A pocket that still jumps or is still too thin at the finer step, or
        several reasons at once, make the decision ambiguous.
        """
        prev = pocket0
        prev_thick = 2 * pocket0.area / max(pocket0.length, 1e-300)
        dtheta = 2 * math.pi / self.steps
        # obstacle boundaries move at most R·dθ per step (R: farthest vertex from the
        # reference point): a pocket thinner than twice that may vanish and reappear
        # between two samples, so such steps are re-walked finer
        thin = 2 * self.R * dtheta
        ambiguous = False
        start = 1
        while start <= self.steps:
            stop = min(start + self.chunk, self.steps + 1)
            j = np.arange(start, stop)
            facts = self._slices(c, direction * j)
            pockets = facts["pocket"]
            for i, jj in enumerate(j):
                pk = pockets[i]
                size = min(facts["thick"][i], prev_thick)
                if self._ok(pk, prev) and size > thin:
                    prev, prev_thick = pk, facts["thick"][i]
                    continue
                # sub-steps fine enough that the obstacles move less than half the pocket's size
                n_sub = SUBSTEPS if size <= 0 else int(min(MAX_SUBSTEPS, max(SUBSTEPS, math.ceil(2 * thin / size))))
                sub = (jj - 1 + np.arange(1, n_sub + 1) / n_sub) * dtheta
                sf = self._slices_at(c, direction * sub)
                fail = None
                thin_seen = False
                for q in range(n_sub):
                    if self._ok(sf["pocket"][q], prev):
                        prev, prev_thick = sf["pocket"][q], sf["thick"][q]
                        thin_seen |= bool(prev_thick <= thin / n_sub)
                        continue
                    fail = q
                    break
                if fail is None:
                    # a near miss resolved by the sub-steps — unless the pocket got too thin to
                    # exclude c slipping through it unseen
                    ambiguous |= thin_seen
                    continue
                reasons = self._reasons(sf, fail)
                lo = (jj - 1) * dtheta + fail * dtheta / n_sub
                bracket = (lo, lo + dtheta / n_sub)
                if not reasons:
                    pk = sf["pocket"][fail]
                    if pk is None or pk.area <= self._area_tol:
                        return "blocked", bracket, ambiguous  # pinched to a point: c blocks
                    # the pocket exists but jumped even at the sub-step: c passed through it
                    return "blocked", bracket, True
                return reasons[0], bracket, ambiguous or len(reasons) > 1
            start = stop
        return "full_turn", (2 * math.pi, 2 * math.pi), ambiguous

    # ------------------------------------------------------------------ public
    def decide(self, c) -> ReferenceOutcome:
        """The reference outcome for the third robot at ``c`` (world coordinates)."""
        c = np.asarray(c, dtype=float)
        r = self.radius
        pt = shapely.Point(c)
        inside = self._grown_shape.contains(pt) and self._grown_shape.exterior.distance(pt) > self._len_tol
        overlap = min(np.linalg.norm(c - self.a), np.linalg.norm(c - self.b)) < max(2 * r, self._len_tol)
        if inside or overlap:
            return ReferenceOutcome("invalid")
        facts = self._slices(c, np.array([0]))
        pocket0 = facts["pocket"][0]
        if pocket0 is None or pocket0.distance(shapely.Point(self.p0)) > 1e-6 * self.D:
            return ReferenceOutcome("translation")
        ccw, ccw_b, amb1 = self._walk(c, +1, pocket0)
        cw, cw_b, amb2 = self._walk(c, -1, pocket0)
        return ReferenceOutcome("canonical", ccw, cw, ccw_b, cw_b, amb1 or amb2)
