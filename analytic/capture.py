"""Capturing a convex polygon with three discs: the per-point characterisation (Erickson et al.).

Two robots ``a``, ``b`` touch a convex polygon ``P``; a third robot ``c`` is placed
anywhere. Everything is computed on the grown polygon ``G = P ⊕ disc(r)``, on which
the robots are points (Section II).

* X0 (Lemma 3, θ = 0): ``c`` prevents escape by pure translation iff
  ``c ∈ A*_0 ∩ B*_0 \\ P*_0`` and ``c`` lies in the component of that set beyond the
  chord ``a* b*`` — the side of the polygon *away* from the contacts (Fig. 4:
  with ``a`` at the origin and ``b`` on +x, the side below; ``a``, ``b``, ``c``
  clockwise). Here ``a*``, ``b*`` are the points where ``P*_0`` touches ``∂A*_0``
  and ``∂B*_0`` (support points in the directions opposite the contact normals).
  When the contact normals leave a free direction (robots on one edge, on two
  parallel edges, or normal cones that overlap) no pocket exists and X0 = ∅.
* X+ / X− (Lemma 4): following the canonical motion (θ increasing / decreasing
  while touching ``a`` and ``b``), the first event among: ``c`` leaves
  ``A*_θ`` (escape through ac), leaves ``B*_θ`` (through bc), θ reaches the escape
  angle σ (through ab), ``c`` enters ``P*_θ`` (blocked), θ = ±2π (full turn).

Every event is the root of a closed-form equation solved per interval between
critical orientations (:mod:`analytic.calipers`):

* ``c ∉ A*_θ ⇔ |(R(θ) n_k) · (c − a)| > w_k`` for some edge normal ``n_k`` of
  ``G`` with width ``w_k`` (the radial function of ``G ⊕ −G``): ``arccos``.
* ``c`` reaches edge ``k`` of ``P*_θ``: in the body frame ``c`` moves on
  ``R(−θ)(c − a) + a'(θ)``, trigonometric on each interval, so the signed
  distance to the line of edge ``k`` is ``α + β cos θ + γ sin θ``: ``arccos``,
  then the foot is tested against the edge's extent.

Accuracy: event angles are exact up to floating point. Measured on the default 9-gon
(the pose at the reported angle substituted back into the event's geometry), a blocked angle
leaves ``c`` within 6e-16·D of ``∂P*_θ`` (angle error ≤ 1e-14 rad) and an ``ac`` exit
leaves ``c − a`` within 2e-16·D of ``∂(R(θ)Q)``; near tangencies (double roots,
``|α| ≈ R``) the angle error grows like ``sqrt(ε)`` ≈ 1e-8 rad. Critical orientations
have the same accuracy. Far from the origin the input's own rounding dominates (the
computations run in a frame centred at ``a``). With ``r > 0`` the arcs of
``P ⊕ disc(r)`` are circumscribed polygons (Hausdorff error ≤ ``TOL.arc · D``,
:meth:`Polygon.offset`), so results are exact for a polygon within that distance of
the true offset, and ``a``, ``b`` are projected onto its boundary.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import cast

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from .calipers import (
    CanonicalSweep,
    ContactFeature,
    CriticalOrientations,
    FeatureKind,
    contact_feature,
    first_exit_angles,
    first_exit_angles_both,
    sweep_critical_orientations,
)
from .errors import CoincidentRobotsError, InputShapeError, NotInContactError, RobotInsidePolygonError
from .polygon import Polygon, as_points

__all__ = [
    "CaptureProblem",
    "Motion",
    "PointCode",
    "Translation",
    "Classification",
    "classify",
    "critical_orientations",
    "ContactFeature",
    "FeatureKind",
    "CanonicalSweep",
    "CriticalOrientations",
]

FloatArray = NDArray[np.float64]
TWO_PI = 2.0 * math.pi
#: Points of X0 evaluated together by :func:`classify` (a cache-size choice, not a tolerance).
CANONICAL_BLOCK = 16384


class Motion(enum.IntEnum):
    """Outcome of one canonical motion (Definition 1, Lemma 4)."""

    BLOCKED = 0
    FULL_TURN = 1
    ESCAPE_AB = 2
    ESCAPE_AC = 3
    ESCAPE_BC = 4

    @property
    def label(self) -> str:
        return self.name.lower()


class PointCode(enum.IntEnum):
    """What was evaluated for a point ``c``.

    CANONICAL: ``c ∈ X0``; both canonical motions were evaluated.
    TRANSLATION: ``c ∉ X0``; the polygon escapes by a pure translation at θ = 0.
    INVALID: ``c`` overlaps the polygon or a robot at θ = 0.
    """

    CANONICAL = 0
    TRANSLATION = 1
    INVALID = 2

    @property
    def label(self) -> str:
        return self.name.lower()


class Translation(enum.IntEnum):
    """How a point outside X0 lets the polygon translate away at θ = 0.

    ESCAPE_AC / ESCAPE_BC (same values as :class:`Motion`): ``A_0 ∩ C_0 = ∅``
    (resp. ``B_0 ∩ C_0``): ``c ∉ A*_0`` — the polygon passes between ``a`` and ``c``.
    CLEAR: ``c ∈ A*_0 ∩ B*_0`` but not in the pocket component (``c ∈ Y^0``, on the
    contacts' side of ``a* b*``), or the contacts admit no pocket at all; the
    polygon slides away along the contact edges without meeting ``c``.
    """

    ESCAPE_AC = 3
    ESCAPE_BC = 4
    CLEAR = 5

    @property
    def label(self) -> str:
        return self.name.lower()


# ------------------------------------------------------------------------------ problem
@dataclass(frozen=True, eq=False)
class CaptureProblem:
    """Two robots ``a``, ``b`` (disc radius ``radius``) touching a convex polygon.

    Parameters
    ----------
    polygon : Polygon
        Convex polygon in its initial placement.
    a, b : (2,) float
        Robot centres (world coordinates), at distance ``radius`` from ``polygon``
        within ``TOL.contact · D``.
    radius : float
        Robot radius ``r ≥ 0``.

    Attributes
    ----------
    grown : Polygon
        ``P ⊕ disc(r)`` (:meth:`Polygon.offset`); ``polygon`` itself when ``r = 0``.

    Raises
    ------
    NotConvexError, NotInContactError, CoincidentRobotsError, RobotInsidePolygonError, InputShapeError
    """

    polygon: Polygon
    a: FloatArray
    b: FloatArray
    radius: float = 0.0
    grown: Polygon = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.polygon, Polygon):
            raise InputShapeError(
                f"polygon should be an analytic.Polygon, got {type(self.polygon).__name__}",
                expected="Polygon",
                got=type(self.polygon).__name__,
            )
        self.polygon.require_convex()
        r = float(self.radius)
        if not math.isfinite(r) or r < 0:
            raise InputShapeError(f"radius should be finite and >= 0, got {self.radius}", expected=">= 0", got=self.radius)
        a = as_points(self.a, "a")
        b = as_points(self.b, "b")
        if len(a) != 1 or len(b) != 1:
            raise InputShapeError("a and b should be single points (2,)", expected="(2,)", got=(a.shape, b.shape))
        a, b = a[0], b[0]
        a.setflags(write=False)
        b.setflags(write=False)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "radius", r)
        D = self.polygon.diameter
        dist_ab = float(np.hypot(*(a - b)))
        if dist_ab <= max(2.0 * r, 0.0) + self.polygon.length_tol("coincide"):
            raise CoincidentRobotsError(
                f"robots a {a.tolist()} and b {b.tolist()} coincide or overlap (distance {dist_ab:.6g}, radius {r:.6g})",
                robots=("a", "b"),
                distance=dist_ab,
            )
        tol = self.polygon.tol.contact * D
        sd = self.polygon.signed_distance(np.array([a, b]))
        for name, p, s in (("a", a, sd[0]), ("b", b, sd[1])):
            if s < -tol:
                raise RobotInsidePolygonError(
                    f"robot {name} at {p.tolist()} is inside the polygon (depth {-s:.6g})", robot=name, depth=float(-s)
                )
            gap = float(s - r)
            if abs(gap) > tol:
                raise NotInContactError(
                    f"robot {name} at {p.tolist()} does not touch the polygon: distance {float(s):.6g} "
                    f"from P, expected {r:.6g} (gap {gap:.3g}, tolerance {tol:.3g})",
                    robot=name,
                    gap=gap,
                    tolerance=tol,
                )
        object.__setattr__(self, "grown", self.polygon.offset(r))

    # ----------------------------------------------------------------- cached geometry
    @cached_property
    def _geo(self) -> "_Geometry":
        return _Geometry.build(self)

    @cached_property
    def critical(self) -> CriticalOrientations:
        """The critical orientations (cached); see :func:`critical_orientations`."""
        g = self._geo
        sweeps = []
        for d in (1, -1):
            sweeps.append(
                sweep_critical_orientations(g.V, g.a, g.b, d, g.sigma[d], g.D, self.polygon.tol)
            )
        return CriticalOrientations(sweeps[0], sweeps[1], (g.feat_a, g.feat_b))


@dataclass(frozen=True, eq=False)
class _Geometry:
    """Derived arrays of a problem (grown polygon G, robots projected onto ∂G, pocket data).

    Everything is expressed in a *local frame* translated by ``origin`` (the projected robot
    ``a``), so that the event equations do not lose digits to large world coordinates.
    """

    origin: FloatArray  # world position of the local frame's origin
    V: FloatArray  # (n,2) vertices of G
    E: FloatArray  # (n,2) edge vectors
    N: FloatArray  # (n,2) unit outward normals
    off: FloatArray  # (n,) support offsets n_k · v_k
    widths: FloatArray  # (n,) width of G across n_k
    a: FloatArray
    b: FloatArray
    D: float
    sigma: dict[int, float | None]  # direction -> escape angle or None
    feat_a: ContactFeature
    feat_b: ContactFeature
    pocket: bool
    f_star: FloatArray
    s_star: FloatArray
    band: float  # |signed distance to ∂G| below which a point counts as touching G
    vtol: float
    centroid: FloatArray  # reference point: centroid of the ORIGINAL polygon (local frame)
    Q: "_RadialPolygon"  # G ⊕ −G about the origin: c ∈ A*_0 ⇔ c − a ∈ Q
    Gr: "_RadialPolygon"  # G about its vertex mean

    @property
    def a_world(self) -> FloatArray:
        """Robot ``a`` projected onto ``∂G`` (world coordinates)."""
        return self.a + self.origin

    @property
    def b_world(self) -> FloatArray:
        """Robot ``b`` projected onto ``∂G`` (world coordinates)."""
        return self.b + self.origin

    @staticmethod
    def build(pr: CaptureProblem) -> "_Geometry":
        G = pr.grown
        Vw = np.array(G.vertices, dtype=float)
        Ew = np.roll(Vw, -1, axis=0) - Vw
        origin = _project_to_boundary(Vw, Ew, pr.a)
        V = Vw - origin
        E = np.roll(V, -1, axis=0) - V
        N = np.array(G.outward_normals, dtype=float)
        off = (N * V).sum(axis=1)
        widths = _widths(V, N)
        D = float(G.diameter)
        a = np.zeros(2)
        b = _project_to_boundary(V, E, pr.b - origin)
        angle_tol = pr.polygon.tol.angle
        sigma: dict[int, float | None] = {}
        for d in (1, -1):
            s = float(first_exit_angles(N, widths, (b - a)[None, :], d, angle_tol)[0])
            sigma[d] = None if (not math.isfinite(s) or abs(s) >= TWO_PI) else s
        vtol = pr.polygon.tol.length(D, "coincide") * 10
        fa = contact_feature(V, a, vtol)
        fb = contact_feature(V, b, vtol)
        pocket, fs, ss = _pocket_chord(V, N, fa, fb, vtol, pr.polygon.tol.collinear)
        _, err = pr.polygon.offset_error(pr.radius)
        band = err + pr.polygon.tol.contact * D
        return _Geometry(origin, V, E, N, off, widths, a, b, D, sigma, fa, fb, pocket, fs, ss, band, vtol,
                         np.array(pr.polygon.centroid, dtype=float) - origin,
                         _RadialPolygon.of(_minkowski_difference(V), np.zeros(2)), _RadialPolygon.of(V, V.mean(axis=0)))

    def contact_offset(self, sweep: CanonicalSweep, k: int, theta: FloatArray) -> FloatArray:
        """(m, 2) body-frame point ``a'(θ)`` on interval ``k`` of ``sweep``."""
        i = sweep.edges[k, 0]
        A, B, C = sweep.coeffs[k]
        s = A + B * np.cos(theta) + C * np.sin(theta)
        return cast("FloatArray", self.V[i] + s[:, None] * self.E[i])


def _widths(V: FloatArray, N: FloatArray) -> FloatArray:
    """(n,) width of the convex polygon across each edge normal, O(n log n).

    Edge ``k`` supports direction ``n_k``; the opposite support is the vertex whose normal
    cone ``[ν_{j−1}, ν_j]`` contains ``ν_k + π`` (binary search in the unwrapped normal angles).
    """
    n = len(V)
    nu = np.arctan2(N[:, 1], N[:, 0])
    turn = np.mod(np.diff(nu, append=nu[:1]), 2 * math.pi)  # exterior angle at vertex k + 1
    unwrapped = nu[0] + np.concatenate([[0.0], np.cumsum(turn[:-1])])  # ν_k, increasing
    target = np.mod(nu + math.pi - unwrapped[0], 2 * math.pi) + unwrapped[0]
    j = np.searchsorted(unwrapped, target, side="left") % n  # vertex j between edges j−1 and j
    h_min = np.minimum.reduce([(N * V[(j + s) % n]).sum(axis=1) for s in (-1, 0, 1)])
    return cast("FloatArray", (N * V).sum(axis=1) - h_min)


def _project_to_boundary(V: FloatArray, E: FloatArray, p: FloatArray) -> FloatArray:
    t = np.clip(((p - V) * E).sum(axis=1) / (E * E).sum(axis=1), 0.0, 1.0)
    q = V + t[:, None] * E
    return cast("FloatArray", q[int(np.argmin(np.hypot(*(q - p).T)))].copy())


def _normal_arc(N: FloatArray, f: ContactFeature) -> tuple[float, float]:
    """(start angle, CCW span) of the normal cone of ``G`` at a contact feature."""
    nu = np.arctan2(N[:, 1], N[:, 0])
    n = len(N)
    if f.kind is FeatureKind.EDGE:
        return float(nu[f.index]), 0.0
    k = f.index
    start = float(nu[(k - 1) % n])
    return start, float((nu[k] - start) % TWO_PI)


def _support(V: FloatArray, phi: float, tol: float, ccw_most: bool) -> FloatArray:
    d = np.array([math.cos(phi), math.sin(phi)])
    h = V @ d
    k = int(np.argmax(h))
    n = len(V)
    step = 1 if ccw_most else -1
    for _ in range(n):
        nxt = (k + step) % n
        if h[nxt] >= h[k] - tol:
            k = nxt
        else:
            break
    return cast("FloatArray", V[k].copy())


def _pocket_chord(
    V: FloatArray, N: FloatArray, fa: ContactFeature, fb: ContactFeature, tol: float, ang_tol: float
) -> tuple[bool, FloatArray, FloatArray]:
    """Whether the contacts admit a pocket at θ = 0, and the chord ``F* S*`` bounding X0.

    The normal cones ``N_a``, ``N_b`` must lie in an open half-circle and not
    overlap; otherwise the translational free cone of the two contacts is a
    half-plane or a line and a single ``c`` cannot close it. Labelling ``F`` the
    contact whose cone comes first counter-clockwise, ``∂P*`` meets ``∂A*`` /
    ``∂B*`` on the arcs with normals in ``−N_F``, ``−N_S``; X0 lies to the right of
    the chord from the CCW end of the first arc (``F*``) to the CW end of the
    second (``S*``).
    """
    sa, wa = _normal_arc(N, fa)
    sb, wb = _normal_arc(N, fb)
    span_a = max(wa, ((sb - sa) % TWO_PI) + wb)
    span_b = max(wb, ((sa - sb) % TWO_PI) + wa)
    if span_a <= span_b:
        (sf, wf), (ss_, _) = (sa, wa), (sb, wb)
        span = span_a
    else:
        (sf, wf), (ss_, _) = (sb, wb), (sa, wa)
        span = span_b
    zero = np.zeros(2)
    if span >= math.pi - ang_tol or span <= ang_tol:
        return False, zero, zero
    if ((ss_ - sf) % TWO_PI) <= wf + ang_tol:  # cones overlap
        return False, zero, zero
    f_end = sf + wf
    fstar = _support(V, f_end + math.pi, tol, ccw_most=True)
    sstar = _support(V, ss_ + math.pi, tol, ccw_most=False)
    if float(np.hypot(*(fstar - sstar))) <= tol:
        return False, zero, zero
    return True, fstar, sstar


# ----------------------------------------------------------------------- classification
@dataclass(frozen=True, eq=False)
class Classification:
    """Per-point outcome of :func:`classify`.

    Attributes
    ----------
    points : (m, 2) float
    code : (m,) int8
        :class:`PointCode`.
    captured : (m,) bool
        ``X = X0 ∩ X+ ∩ X−``.
    ccw, cw : (m,) int8
        :class:`Motion` of the counter-clockwise / clockwise canonical motion;
        −1 where ``code != CANONICAL``.
    ccw_angle, cw_angle : (m,) float
        Orientation (radians) where each motion ends: ``> 0`` (``2π`` for a full
        turn) and ``< 0`` (``−2π``); exactly 0 when ``c`` touches the polygon at
        θ = 0 and the motion pushes into it, or the escape is immediate; NaN where
        ``code != CANONICAL``.
    translation : (m,) int8
        :class:`Translation` for TRANSLATION points; −1 otherwise.
    """

    points: FloatArray
    code: NDArray[np.int8]
    captured: NDArray[np.bool_]
    ccw: NDArray[np.int8]
    cw: NDArray[np.int8]
    ccw_angle: FloatArray
    cw_angle: FloatArray
    translation: NDArray[np.int8]

    def __len__(self) -> int:
        return int(len(self.code))

    def explain(self, i: int = 0) -> str:
        """One sentence describing the outcome for point ``i``."""
        c = self.points[i]
        where = f"c = ({c[0]:.4g}, {c[1]:.4g})"
        code = PointCode(int(self.code[i]))
        if code == PointCode.INVALID:
            return f"{where} is invalid: it overlaps the polygon or a robot at θ = 0"
        if code == PointCode.TRANSLATION:
            t = Translation(int(self.translation[i]))
            how = {
                Translation.ESCAPE_AC: "through ac (A₀ ∩ C₀ = ∅: c is outside A*₀)",
                Translation.ESCAPE_BC: "through bc (B₀ ∩ C₀ = ∅: c is outside B*₀)",
                Translation.CLEAR: "along the contact edges (c is not in the pocket component X⁰)",
            }[t]
            return f"{where} is not captured: the polygon escapes by pure translation at θ = 0 {how}"

        def part(word: str, m: int, ang: float) -> str:
            mo = Motion(m)
            if mo == Motion.FULL_TURN:
                return f"{word} turns fully (θ reaches {ang:+.4g} rad without escape)"
            if mo == Motion.BLOCKED:
                return f"{word} blocked by c at θ = {ang:.4g} rad"
            through = {Motion.ESCAPE_AB: "ab", Motion.ESCAPE_AC: "ac", Motion.ESCAPE_BC: "bc"}[mo]
            return f"escapes {word} through {through} at θ = {ang:.4g} rad"

        verdict = "captured" if self.captured[i] else "not captured"
        return (
            f"{where} is {verdict}: "
            f"{part('counter-clockwise', int(self.ccw[i]), float(self.ccw_angle[i]))}; "
            f"{part('clockwise', int(self.cw[i]), float(self.cw_angle[i]))}"
        )


def critical_orientations(problem: CaptureProblem) -> CriticalOrientations:
    """Critical orientations of both canonical motions and the escape angles (Lemma 5).

    Returns
    -------
    CriticalOrientations
        ``ccw`` / ``cw`` sweeps (event angles, contact edges per interval, the
        vertex passed at each event, escape angle σ or None) and the initial
        contact features. O(p) per direction after O(n) set-up.

    Examples
    --------
    >>> from analytic import Polygon
    >>> P = Polygon.regular(9)
    >>> pr = CaptureProblem(P, P.vertices[0] * 0.5 + P.vertices[1] * 0.5, P.vertices[4] * 0.5 + P.vertices[5] * 0.5)
    >>> co = critical_orientations(pr)
    >>> co.ccw.escape_angle is None
    True
    """
    return problem.critical


def _dots(pts: FloatArray, N: FloatArray) -> FloatArray:
    """(m, n) ``pts[i] · N[k]`` by broadcasting (a BLAS call with inner size 2 is slower and threads)."""
    return pts[:, 0, None] * N[None, :, 0] + pts[:, 1, None] * N[None, :, 1]


@dataclass(frozen=True, eq=False)
class _RadialPolygon:
    """A convex polygon seen from an interior point: the edge hit by each ray in O(log n).

    For a point ``p``, the ray from ``center`` through ``p`` crosses edge ``k``; the signed
    offset ``n_k · p − d_k`` of that edge is ≤ 0 iff ``p`` is in the polygon, and for
    outside points it is a lower bound of ``max_j (n_j · p − d_j)``.
    """

    center: FloatArray
    V: FloatArray  # (n, 2) counter-clockwise
    angles: FloatArray  # (n,) unwrapped, increasing vertex angles about the center
    N: FloatArray  # (n, 2) unit outward normals of edge k = (v_k, v_{k+1})
    off: FloatArray  # (n,)

    @staticmethod
    def of(V: FloatArray, center: FloatArray) -> "_RadialPolygon":
        rel = V - center
        ang = np.arctan2(rel[:, 1], rel[:, 0])
        k0 = int(np.argmin(ang))
        V = np.roll(V, -k0, axis=0)
        ang = np.unwrap(np.roll(ang, -k0))
        E = np.roll(V, -1, axis=0) - V
        le = np.hypot(E[:, 0], E[:, 1])
        N = np.c_[E[:, 1], -E[:, 0]] / le[:, None]
        return _RadialPolygon(np.asarray(center, float), V, ang, N, (N * V).sum(axis=1))

    def edge_offset(self, pts: FloatArray) -> FloatArray:
        """(m,) signed offset of each point from the edge its ray crosses (≤ 0: inside)."""
        rel = pts - self.center
        phi = np.arctan2(rel[:, 1], rel[:, 0])
        a0 = self.angles[0]
        phi = a0 + np.mod(phi - a0, 2 * math.pi)
        k = np.searchsorted(self.angles, phi, side="right") - 1
        k = np.clip(k, 0, len(self.V) - 1)
        Nk = self.N[k]
        return cast("FloatArray", Nk[:, 0] * pts[:, 0] + Nk[:, 1] * pts[:, 1] - self.off[k])


def _minkowski_difference(V: FloatArray) -> FloatArray:
    """(2n, 2) vertices of ``Q = G ⊕ −G`` (counter-clockwise, centrally symmetric), O(n log n)."""
    E = np.roll(V, -1, axis=0) - V
    vec = np.concatenate([E, -E])
    ang = np.mod(np.arctan2(vec[:, 1], vec[:, 0]), 2 * math.pi)
    vec = vec[np.argsort(ang, kind="stable")]
    key_lo = np.lexsort((V[:, 0], V[:, 1]))[0]  # lowest, then leftmost
    key_hi = np.lexsort((-V[:, 0], -V[:, 1]))[0]  # highest, then rightmost
    start = V[key_lo] - V[key_hi]
    Q = start + np.concatenate([[np.zeros(2)], np.cumsum(vec[:-1], axis=0)])
    keep = np.hypot(*(np.roll(Q, -1, axis=0) - Q).T) > 0
    return cast("FloatArray", Q[keep])


def _invalid_mask(problem: CaptureProblem, pts: FloatArray) -> NDArray[np.bool_]:
    """c overlaps P (disc of radius r) or robot a / b (distance < 2r; coincident when r = 0).

    For a convex polygon the largest edge-line offset ``max_k (n_k · c − d_k)`` is the signed
    distance inside and a lower bound outside, so exact distances are needed only for the
    few outside points closer than ``r`` to an edge line.
    """
    P = problem.polygon
    r = problem.radius
    tol = P.length_tol("contact")
    V = P.vertices
    Nn = P.outward_normals
    g = (_dots(pts, Nn) - (Nn * V).sum(axis=1)[None, :]).max(axis=1)
    bad = g < r - tol
    check = np.flatnonzero(bad & (g >= 0))
    if len(check):
        E = P.edge_vectors
        ee = (E * E).sum(axis=1)
        q = pts[check]
        dist = np.full(len(q), np.inf)
        for k in range(P.n):
            t = np.clip(((q[:, 0] - V[k, 0]) * E[k, 0] + (q[:, 1] - V[k, 1]) * E[k, 1]) / ee[k], 0.0, 1.0)
            dist = np.minimum(dist, np.hypot(q[:, 0] - V[k, 0] - t * E[k, 0], q[:, 1] - V[k, 1] - t * E[k, 1]))
        bad[check] = dist < r - tol
    ctol = P.length_tol("coincide")
    for rb in (problem.a, problem.b):
        bad |= np.hypot(pts[:, 0] - rb[0], pts[:, 1] - rb[1]) < max(2 * r - tol, ctol)
    return cast("NDArray[np.bool_]", bad)


def classify(problem: CaptureProblem, points: ArrayLike) -> Classification:
    """Classify third-robot positions ``c`` (Lemmas 3 and 4).

    Parameters
    ----------
    problem : CaptureProblem
    points : (m, 2) or (2,) float
        Candidate positions of ``c`` (world coordinates).

    Returns
    -------
    Classification
        Arrays of length ``m``.

    Notes
    -----
    Vectorised over points: O(m · n) for X0 and the ``ac`` / ``bc`` escapes, and,
    per interval between critical orientations, closed-form entry angles of ``c``
    into ``P*_θ`` for the (point, edge) pairs whose swept bounding box contains the
    point and whose motion has not ended yet.
    """
    pts = as_points(points, "points")
    g = problem._geo
    m = len(pts)
    code = np.full(m, PointCode.TRANSLATION, dtype=np.int8)
    ccw = np.full(m, -1, dtype=np.int8)
    cw = np.full(m, -1, dtype=np.int8)
    ccw_angle = np.full(m, np.nan)
    cw_angle = np.full(m, np.nan)
    translation = np.full(m, -1, dtype=np.int8)
    invalid = _invalid_mask(problem, pts)
    pts_world = pts
    pts = pts - g.origin  # local frame from here on
    wa = pts - g.a
    wb = pts - g.b
    slack = g.vtol
    in_a = g.Q.edge_offset(wa) <= slack
    in_b = g.Q.edge_offset(wb) <= slack
    if g.pocket:
        ds = g.s_star - g.f_star
        side = (ds[0] * (pts[:, 1] - g.f_star[1]) - ds[1] * (pts[:, 0] - g.f_star[0])) < 0
    else:
        side = np.zeros(m, dtype=bool)
    canon = ~invalid & in_a & in_b & side
    code[invalid] = PointCode.INVALID
    code[canon] = PointCode.CANONICAL
    tr = ~invalid & ~canon
    translation[tr & ~in_a] = Translation.ESCAPE_AC
    translation[tr & in_a & ~in_b] = Translation.ESCAPE_BC
    translation[tr & in_a & in_b] = Translation.CLEAR
    idx = np.flatnonzero(canon)
    if len(idx):
        co = problem.critical
        atol = problem.polygon.tol.angle
        # blocks of points keep the per-interval temporaries in cache (≈ 20 % faster than one block)
        for s in range(0, len(idx), CANONICAL_BLOCK):
            blk = idx[s : s + CANONICAL_BLOCK]
            exits = (first_exit_angles_both(g.N, g.widths, wa[blk], atol), first_exit_angles_both(g.N, g.widths, wb[blk], atol))
            for d, out_m, out_a in ((1, ccw, ccw_angle), (-1, cw, cw_angle)):
                motion, angle = _canonical(problem, co.sweep(d), pts[blk], exits)
                out_m[blk] = motion
                out_a[blk] = angle
    ok = np.isin(ccw, (Motion.BLOCKED, Motion.FULL_TURN)) & np.isin(cw, (Motion.BLOCKED, Motion.FULL_TURN))
    captured = canon & ok
    return Classification(pts_world, code, captured, ccw, cw, ccw_angle, cw_angle, translation)


def _canonical(
    problem: CaptureProblem, sweep: CanonicalSweep, pts: FloatArray, exits: tuple[dict[int, FloatArray], dict[int, FloatArray]]
) -> tuple[NDArray[np.int8], FloatArray]:
    """Outcome and signed end angle of the canonical motion in ``sweep.direction`` for X0 points."""
    d = sweep.direction
    t_a = np.abs(exits[0][d])
    t_b = np.abs(exits[1][d])
    sig = abs(sweep.escape_angle) if sweep.escape_angle is not None else np.inf
    t_esc = np.minimum(np.minimum(t_a, t_b), sig)
    horizon = np.minimum(t_esc, TWO_PI)
    t_blk = _first_block(problem, sweep, pts, horizon)
    m = len(pts)
    motion = np.full(m, Motion.FULL_TURN, dtype=np.int8)
    angle = np.full(m, TWO_PI)
    # escapes (ab has precedence over ac over bc at equal angles; all tie-breaks are measure zero)
    for val, mo in ((t_b, Motion.ESCAPE_BC), (t_a, Motion.ESCAPE_AC), (np.full(m, sig), Motion.ESCAPE_AB)):
        hit = (val <= angle) & (val <= TWO_PI)
        motion[hit] = mo
        angle[hit] = val[hit]
    blk = t_blk < angle
    motion[blk] = Motion.BLOCKED
    angle[blk] = t_blk[blk]
    return motion, d * angle


@dataclass(frozen=True, eq=False)
class _IntervalData:
    """Point-independent data of one interval of a sweep, for the blocking equations."""

    t0: float  # |θ| at the start
    t1: float  # |θ| at the end
    i: int  # edge of G touching a
    A: float
    B: float
    C: float
    lo: FloatArray  # (n, 2) world bounding boxes of each edge of P*_θ swept over the interval
    hi: FloatArray
    ne: FloatArray  # (n,) n_m · e_i
    alpha: FloatArray  # (n,) n_m · (v_i + A e_i) − d_m


def _interval_data(problem: CaptureProblem, sweep: CanonicalSweep) -> list[_IntervalData]:
    """Per-interval constants of the blocking equations (cached per problem and direction)."""
    cache = problem.__dict__.setdefault("_interval_cache", {})
    if sweep.direction in cache:
        return cast("list[_IntervalData]", cache[sweep.direction])
    g = problem._geo
    d = sweep.direction
    V, E, N, off = g.V, g.E, g.N, g.off
    ee = (E * E).sum(axis=1)
    breaks = np.abs(sweep.breaks)
    out = []
    for k in range(len(sweep.edges)):
        t0, t1 = float(breaks[k]), float(breaks[k + 1])
        i = int(sweep.edges[k, 0])
        A, B, C = (float(x) for x in sweep.coeffs[k])
        ns = max(3, int(math.ceil((t1 - t0) / 0.05)) + 1)
        ths = d * np.linspace(t0, t1, ns)
        sv = A + B * np.cos(ths) + C * np.sin(ths)
        ap = V[i][None, :] + sv[:, None] * E[i][None, :]
        cth, sth = np.cos(ths), np.sin(ths)
        rel = V[None, :, :] - ap[:, None, :]
        X = np.stack([cth[:, None] * rel[..., 0] - sth[:, None] * rel[..., 1],
                      sth[:, None] * rel[..., 0] + cth[:, None] * rel[..., 1]], axis=-1) + g.a
        Xn = np.roll(X, -1, axis=1)
        lo = np.minimum(X.min(axis=0), Xn.min(axis=0))
        hi = np.maximum(X.max(axis=0), Xn.max(axis=0))
        # between samples a vertex moves at most |dX/dθ| ≤ |v − a'| + |a''| ≤ D + |e_i| hypot(B, C)
        lip = g.D + math.sqrt(ee[i]) * math.hypot(B, C)
        margin = lip * (t1 - t0) / (ns - 1) / 2 + g.band + problem.polygon.tol.coincide * g.D
        ne = N @ E[i]
        out.append(_IntervalData(t0, t1, i, A, B, C, lo - margin, hi + margin, ne, N @ V[i] + A * ne - off))
    cache[d] = out
    return out


class _PointGrid:
    """Points bucketed in a uniform grid (CSR by row-major cell), for box queries."""

    def __init__(self, pts: FloatArray, per_cell: float = 4.0) -> None:
        m = len(pts)
        lo = pts.min(axis=0) if m else np.zeros(2)
        hi = pts.max(axis=0) if m else np.ones(2)
        span = np.maximum(hi - lo, np.finfo(float).tiny)  # guard: all points on one line
        cells = max(1.0, m / per_cell)
        aspect = span[0] / span[1]
        nx = int(min(max(1, round(math.sqrt(cells * aspect))), 1024))
        ny = int(min(max(1, round(cells / nx)), 1024))
        self.lo, self.nx, self.ny = lo, nx, ny
        self.h = span / np.array([nx, ny])
        ix = np.minimum(((pts[:, 0] - lo[0]) / self.h[0]).astype(np.int64), nx - 1)
        iy = np.minimum(((pts[:, 1] - lo[1]) / self.h[1]).astype(np.int64), ny - 1)
        cell = iy * nx + ix
        self.order = np.argsort(cell, kind="stable")
        self.start = np.searchsorted(cell[self.order], np.arange(nx * ny + 1))

    def candidates(self, blo: FloatArray, bhi: FloatArray) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Positions (into ``order``) of points in cells overlapping each box, and the box index."""
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            # A degenerate grid (all points on one line) has a cell size of ``tiny``: the
            # quotients overflow to ±inf, which the clips below map to the first/last cell.
            return self._candidates(blo, bhi)

    def _candidates(self, blo: FloatArray, bhi: FloatArray) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        cx0 = np.clip(np.floor((blo[:, 0] - self.lo[0]) / self.h[0]), 0, self.nx - 1).astype(np.int64)
        cx1 = np.clip(np.floor((bhi[:, 0] - self.lo[0]) / self.h[0]), -1, self.nx - 1).astype(np.int64)
        cy0 = np.clip(np.floor((blo[:, 1] - self.lo[1]) / self.h[1]), 0, self.ny - 1).astype(np.int64)
        cy1 = np.clip(np.floor((bhi[:, 1] - self.lo[1]) / self.h[1]), -1, self.ny - 1).astype(np.int64)
        outside = (bhi[:, 0] < self.lo[0]) | (bhi[:, 1] < self.lo[1]) | (cx1 < cx0) | (cy1 < cy0)
        rows = np.where(outside, 0, cy1 - cy0 + 1)
        box = np.repeat(np.arange(len(blo)), rows)
        if len(box) == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        row = cy0[box] + (np.arange(len(box)) - np.repeat(np.cumsum(rows) - rows, rows))
        a = self.start[row * self.nx + cx0[box]]
        b = self.start[row * self.nx + cx1[box] + 1]
        lens = b - a
        total = int(lens.sum())
        if total == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        pos = np.repeat(a - np.concatenate([[0], np.cumsum(lens)[:-1]]), lens) + np.arange(total)
        return pos, np.repeat(box, lens)


def _first_block(problem: CaptureProblem, sweep: CanonicalSweep, pts: FloatArray, horizon: FloatArray) -> FloatArray:
    """|θ| of the first contact of ``c`` with ``P*_θ`` along the sweep (inf if none before ``horizon``).

    On each interval the body-frame position of ``c`` is ``R(−θ)(c − a) + a'(θ)``; its
    signed distance to the line of edge ``m`` of ``G`` is ``α + β cos θ + γ sin θ``.
    Of the two roots only ``φ + d·arccos(−α/R)`` enters the half-plane in the sweep
    direction ``d``; its cosine and sine follow algebraically, the foot is tested
    against the edge's extent, and only the surviving roots are turned into angles.
    Candidate (point, edge) pairs come from the world-frame bounding box swept by each
    edge over the interval (points bucketed in a uniform grid).
    """
    g = problem._geo
    m = len(pts)
    found = np.full(m, np.inf)
    w = pts - g.a
    wp = np.c_[w[:, 1], -w[:, 0]]  # R(−θ) w = cos θ w + sin θ wp
    ee = (g.E * g.E).sum(axis=1)
    ttol_e = g.vtol / np.sqrt(ee)
    atol = problem.polygon.tol.angle
    found[_blocked_at_start(problem, sweep, pts, w, wp)] = 0.0
    grid_idx = np.arange(m)
    grid = _PointGrid(pts)
    for iv in _interval_data(problem, sweep):
        t0, t1 = iv.t0, iv.t1
        if t1 < t0:
            continue
        alive = (found == np.inf) & (horizon >= t0)
        n_alive = int(np.count_nonzero(alive))
        if n_alive == 0:
            break
        if n_alive < len(grid_idx) // 2 and n_alive > 64:
            grid_idx = np.flatnonzero(alive)  # re-bucket the survivors only
            grid = _PointGrid(pts[grid_idx])
        pos, ek = grid.candidates(iv.lo, iv.hi)
        if len(pos) == 0:
            continue
        pv = grid_idx[grid.order[pos]]
        xv, yv = pts[pv, 0], pts[pv, 1]
        sel = alive[pv] & (xv >= iv.lo[ek, 0]) & (xv <= iv.hi[ek, 0]) & (yv >= iv.lo[ek, 1]) & (yv <= iv.hi[ek, 1])
        if not sel.any():
            continue
        pg, th = _interval_hits(g, iv, sweep.direction, pv[sel], ek[sel], w, ee, ttol_e, atol)
        if len(pg):
            np.minimum.at(found, pg, np.abs(th))
    _block_by_slides(g, sweep, pts, found, horizon)
    return found


def _blocked_at_start(
    problem: CaptureProblem, sweep: CanonicalSweep, pts: FloatArray, w: FloatArray, wp: FloatArray
) -> NDArray[np.int64]:
    """Indices of the points touching or (within the offset band) inside G at θ = 0 that the
    first probe step of the motion pushes inward: they block at once (angle 0)."""
    g = problem._geo
    V, E, N, off = g.V, g.E, g.N, g.off
    near = np.flatnonzero(g.Gr.edge_offset(pts) <= g.band)  # a lower bound of max_k (n_k · c − d_k)
    if len(near):
        near = near[(_dots(pts[near], N) - off[None, :]).max(axis=1) <= g.band]
    if not len(near):
        return near
    h = problem.polygon.tol.probe
    A, B, C = sweep.coeffs[0]
    i0 = sweep.edges[0, 0]
    th0 = sweep.direction * h
    ap = V[i0] + (A + B * math.cos(th0) + C * math.sin(th0)) * E[i0]
    cb = math.cos(th0) * w[near] + math.sin(th0) * wp[near] + ap
    gh = (_dots(cb, N) - off[None, :]).max(axis=1)
    cb0 = w[near] + V[i0] + (A + B) * E[i0]
    g00 = (_dots(cb0, N) - off[None, :]).max(axis=1)
    return cast("NDArray[np.int64]", near[gh < g00])


def _interval_hits(
    g: "_Geometry",
    iv: "_IntervalData",
    d: int,
    pg: NDArray[np.int64],
    ek: NDArray[np.int64],
    w: FloatArray,
    ee: FloatArray,
    ttol_e: FloatArray,
    atol: float,
) -> tuple[NDArray[np.int64], FloatArray]:
    """Points ``pg`` whose ``c`` enters the half-plane of edge ``ek`` within interval ``iv``.

    Returns the points that do (foot on the edge, angle inside the interval) and the signed
    angles θ where they do, for the (point, edge) candidate pairs ``(pg, ek)``.
    """
    V, E, N = g.V, g.E, g.N
    ne = iv.ne[ek]
    alpha = iv.alpha[ek]
    wx, wy = w[pg, 0], w[pg, 1]
    Nx, Ny = N[ek, 0], N[ek, 1]
    beta = iv.B * ne + Nx * wx + Ny * wy
    gamma = iv.C * ne + Nx * wy - Ny * wx
    R2 = beta * beta + gamma * gamma
    keep = alpha * alpha <= R2
    none = (np.zeros(0, np.int64), np.zeros(0))
    if not keep.any():
        return none
    pg, ek, alpha, beta, gamma, R2, wx, wy = pg[keep], ek[keep], alpha[keep], beta[keep], gamma[keep], R2[keep], wx[keep], wy[keep]
    R = np.sqrt(R2)
    ca = np.minimum(np.maximum(-alpha / R, -1.0), 1.0)
    sa = np.sqrt(1.0 - ca * ca)
    cphi, sphi = beta / R, gamma / R
    # root θ = φ + d·arccos(ca): the crossing that enters edge m's half-plane
    c_ = cphi * ca - d * sphi * sa
    s_ = sphi * ca + d * cphi * sa
    sv = iv.A + iv.B * c_ + iv.C * s_
    i = iv.i
    cbx = V[i, 0] + sv * E[i, 0] + c_ * wx + s_ * wy
    cby = V[i, 1] + sv * E[i, 1] + c_ * wy - s_ * wx
    tau = ((cbx - V[ek, 0]) * E[ek, 0] + (cby - V[ek, 1]) * E[ek, 1]) / ee[ek]
    ttol = ttol_e[ek]
    on = (tau >= -ttol) & (tau <= 1 + ttol)
    if not on.any():
        return none
    pg = pg[on]
    r = np.arctan2(s_[on], c_[on])
    t0, t1 = iv.t0, iv.t1
    if d > 0:
        th = t0 + np.mod(r - t0, TWO_PI)
        th = np.where(th > t0 + TWO_PI - atol, t0, th)
        win = th <= t1 + atol
    else:
        th = -t0 - np.mod(-t0 - r, TWO_PI)
        th = np.where(th < -t0 - TWO_PI + atol, -t0, th)
        win = th >= -t1 - atol
    return pg[win], th[win]


def _block_by_slides(g: "_Geometry", sweep: CanonicalSweep, pts: FloatArray, found: FloatArray, horizon: FloatArray) -> None:
    """Slides: the polygon translates at fixed θ with both robots on one of its edges; c blocks
    it when c lies in the region swept by that translation (hull of the two placements).
    Updates ``found`` in place."""
    for th_s, shift, k in zip(sweep.slide_angles, sweep.slide_shift, sweep.slide_interval):
        t_s = abs(float(th_s))
        cand = np.flatnonzero((found > t_s) & (horizon >= t_s))
        if len(cand) == 0 or k == 0:
            continue
        before = _placed_grown(g, sweep, int(k) - 1, float(th_s))
        hull = shapely.convex_hull(shapely.multipoints(np.r_[before, before + shift]))
        inside = shapely.contains_xy(hull, pts[cand, 0], pts[cand, 1])
        found[cand[inside]] = t_s


def _placed_grown(g: "_Geometry", sweep: CanonicalSweep, k: int, theta: float) -> FloatArray:
    """(n, 2) world vertices of G at the contact pose of interval ``k`` evaluated at ``theta``."""
    ap = g.contact_offset(sweep, k, np.array([theta]))[0]
    c, s = math.cos(theta), math.sin(theta)
    R = np.array([[c, -s], [s, c]])
    return cast("FloatArray", (g.V - ap) @ R.T + g.a)
