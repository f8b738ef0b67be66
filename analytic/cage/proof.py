"""``check_proof``: re-verify a ``captured`` certificate independently of how it was found.

The checker trusts nothing in the proof but its geometry. For every slice ``s = [θ₀, θ₁]``
it rebuilds, with its own code, a set ``K'_s`` of translations forbidden at *every* θ of
the slice: robot ``i`` contributes ``p_i − R(θm) ((P₀ ⊕ disc r) ⊖ (δ + μ/2))`` and an
obstacle ``O`` contributes ``O ⊕ −R(θm)(P₀ ⊖ (δ_P + μ/2))``, where ``δ``, ``δ_P`` bound the
motion of the part's points within half the slice (see :mod:`analytic.cage.scene`) and
``μ = TOL.cage · D``. Both erosions are computed on the inner side, so ``K'_s`` lies inside
the true forbidden set (contact included). Then, with ``S_s`` the proof's cells:

1. the slices partition ``[0, 2π]`` and the start ``(x₀, y₀)`` lies in ``S_0``;
2. ``∂S_s ⊆ K'_s``: within a slice no free path leaves ``S_s``;
3. ``S_s \\ S_{s+1} ⊆ K'_{s+1}`` and ``S_{s+1} \\ S_s ⊆ K'_s`` (cyclically): a free
   configuration at the shared orientation lies in both;
4. every ``S_s`` is a bounded polygonal set.

Together these confine every configuration reachable from the start to the bounded set
``∪ S_s × [θ₀, θ₁]``: the part can never escape.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely.geometry.base import BaseGeometry

from .scene import Scene, quad_segs_for

__all__ = ["ProofCheck", "check_proof"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ProofCheck:
    """Outcome of :func:`check_proof` (truthy when the proof holds).

    Attributes
    ----------
    ok : bool
    reason : str
        Empty when ``ok``; otherwise which condition failed and where.
    slice : int
        The slice where it failed (−1 if not slice-specific or ok).
    """

    ok: bool
    reason: str = ""
    slice: int = -1

    def __bool__(self) -> bool:
        return self.ok


def _segments(R: float, err: float) -> int:
    # a chord subtending up to 1.5 steps has sagitta R (1 − cos(0.75 step)); keep it ≤ err
    step = 2.0 * math.acos(max(-1.0, 1.0 - err / R)) / 1.5 if R > err else math.pi
    return int(min(4096, max(1, math.ceil((math.pi / 2) / step))))


def _eroded(geom: BaseGeometry, amount: float, err: float) -> BaseGeometry:
    """A subset of ``geom ⊖ disc(amount)``: GEOS chords pushed beyond the circle."""
    if amount <= 0:
        return geom
    q = _segments(amount, err)
    return geom.buffer(-amount / math.cos(0.75 * (math.pi / 2) / q), quad_segs=q, join_style="round")


def _grown_inside(geom: BaseGeometry, r: float, err: float) -> BaseGeometry:
    """A subset of ``geom ⊕ disc(r)`` (GEOS chords are inscribed)."""
    if r <= 0:
        return geom
    return geom.buffer(r, quad_segs=_segments(r, err), join_style="round")


def _turn(geom: BaseGeometry, angle: float, dx: float, dy: float) -> BaseGeometry:
    c, s = math.cos(angle), math.sin(angle)
    return shapely.affinity.affine_transform(geom, [c, -s, s, c, dx, dy])


def _tris(g: BaseGeometry) -> list[FloatArray]:
    t = shapely.constrained_delaunay_triangles(g)
    return [np.asarray(x.exterior.coords)[:3] for x in getattr(t, "geoms", [t]) if not x.is_empty and x.area > 0]


def _sum(a: BaseGeometry, b: BaseGeometry) -> BaseGeometry:
    hulls = []
    for x in _tris(a):
        for y in _tris(b):
            hulls.append(shapely.MultiPoint([tuple(u + v) for u in x for v in y]).convex_hull)
    return shapely.union_all(hulls) if hulls else shapely.Polygon()


#: Orientations sampled across a slice (the verifier's documented rule, see ``slices.SAMPLES``).
CHECK_SAMPLES = 9


def _common(G: BaseGeometry, half: float, R: float, extra: float, err: float) -> BaseGeometry:
    """A subset of ``∩_{|φ| ≤ half} R(φ) G ⊖ extra`` (sampled intersection, eroded by the sampling error)."""
    if G.is_empty:
        return G
    angles = np.linspace(-half, half, CHECK_SAMPLES)
    inter = G
    for f in angles:
        inter = inter.intersection(_turn(G, float(f), 0.0, 0.0))
    step = 2.0 * half / (CHECK_SAMPLES - 1)
    # a point at radius ≤ R turned by φ is within R·2 sin(step/4) of its copy at the nearest sample
    return _eroded(inter, R * 2.0 * math.sin(step / 4.0) + extra, err)


def _forbidden(scene: Scene, a: float, b: float) -> BaseGeometry:
    """``K'_s``: translations forbidden at every θ of ``[a, b]`` (built independently of the verifier)."""
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    mu = 0.5 * scene.margin
    err = 0.125 * scene.margin
    P0 = shapely.Polygon(scene.polygon.vertices - scene.polygon.centroid)
    # the grown part: the same GEOS polygonisation as the verifier (inscribed arcs, error 0.1 μ)
    G = P0.buffer(scene.radius, quad_segs=quad_segs_for(scene.radius, 0.1 * scene.margin), join_style="round") if scene.radius > 0 else P0
    W = _common(G, half, scene.rho + scene.radius, mu, err)
    pieces = []
    if not W.is_empty:
        for p in scene.robots:
            pieces.append(_turn(W, mid + math.pi, float(p[0]), float(p[1])))
    if scene.obstacles:
        E = _common(P0, half, scene.rho, mu, err)
        if not E.is_empty:
            Er = _turn(E, mid + math.pi, 0.0, 0.0)
            for o in scene.obstacles:
                pieces.append(_sum(shapely.Polygon(o), Er))
    return shapely.union_all(pieces) if pieces else shapely.Polygon()


def check_proof(
    polygon: Any,
    robots: ArrayLike,
    radius: float,
    proof: Any,
    *,
    obstacles: Sequence[Any] = (),
    progress: Callable[[int, int], None] | None = None,
) -> ProofCheck:
    """Re-verify a :class:`~analytic.cage.CageProof` for the given scene.

    Parameters
    ----------
    polygon, robots, radius, obstacles
        The scene, as given to :func:`analytic.verify_cage`.
    proof : CageProof
        ``verdict.proof`` of a ``captured`` verdict (or any object with ``thetas`` and
        ``cells``).
    progress : callable(done, total), optional
        Called after each slice's forbidden set is rebuilt and after each slice's two checks
        (``total = 3m`` for ``m`` slices; a failing check stops early).

    Returns
    -------
    ProofCheck
        Truthy when every condition of the module docstring holds.

    Raises
    ------
    GeometryError
        Bad scene (the same validation as :func:`analytic.verify_cage`).
    """
    scene = Scene.build(polygon, robots, radius, obstacles)
    try:
        th = np.asarray(proof.thetas, dtype=float)
        cells = list(proof.cells)
    except (AttributeError, TypeError, ValueError):
        return ProofCheck(False, "not a proof: needs thetas and cells")
    m = len(th) - 1
    if m < 2 or len(cells) != m:
        return ProofCheck(False, f"{len(cells)} cells for {m} slices")
    if not (np.all(np.isfinite(th)) and th[0] == 0.0 and abs(th[-1] - 2 * math.pi) <= 1e-12 and np.all(np.diff(th) > 0)):
        return ProofCheck(False, "slice boundaries do not partition [0, 2π]")
    for s, c in enumerate(cells):
        if not isinstance(c, BaseGeometry) or (not c.is_empty and (c.area <= 0 or not c.is_valid)):
            return ProofCheck(False, "cell is not a valid polygonal set", s)
        if not c.is_empty and not np.all(np.isfinite(c.bounds)):
            return ProofCheck(False, "cell is unbounded", s)
    t0 = shapely.Point(*scene.start[:2])
    if cells[0].is_empty or not cells[0].covers(t0):
        return ProofCheck(False, "the start is not in the cells of slice 0", 0)
    def report(done: int) -> None:
        if progress is not None:
            progress(done, 3 * m)

    K = []
    for s in range(m):
        K.append(_forbidden(scene, float(th[s]), float(th[s + 1])))
        report(s + 1)
    for s, c in enumerate(cells):
        if not c.is_empty and not K[s].covers(c.boundary):
            return ProofCheck(False, "a free path leaves the cells within the slice (boundary not forbidden)", s)
        report(m + s + 1)
    for s in range(m):
        u = (s + 1) % m
        a, b = cells[s], cells[u]
        for src, dst, k in ((a, b, u), (b, a, s)):
            if src.is_empty:
                continue
            rest = src.difference(dst) if not dst.is_empty else src
            if not rest.is_empty and rest.area > 0 and not K[k].covers(rest):
                return ProofCheck(False, f"free configurations at the boundary of slices {s} and {u} are not in both", s)
        report(2 * m + s + 1)
    return ProofCheck(True)


import shapely.affinity  # noqa: E402
