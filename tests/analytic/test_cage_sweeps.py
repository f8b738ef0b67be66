"""The vectorised exact tests behind the direct escape (issue 17's query speed) give shapely's answers.

* :func:`analytic.cage.verify.translations_free` (a robot's swept segment in the part's frame against
  the part's edges, in numpy for small parts, ties and large parts by shapely) against shapely's
  ``distance`` / ``intersects`` of the same segments, on random, grazing and vertex-hitting moves,
  point and disc robots;
* :meth:`analytic.cage.Scene.escaped_many` at θ = 0 (the separating-axis gap from the hulls' normals
  computed once per scene) against :meth:`Scene.escaped` pose by pose, with touching poses;
* the early return of :func:`analytic.cage.verify.direct_escape` (every first leg blocked) happens
  only where no one-leg candidate passes, and the queries' verdicts are the slice search's.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from analytic import CageStatus, Polygon
from analytic.cage import Part, Scene
from analytic.cage.part import hull_vertices
from analytic.cage.verify import PATH_STEP, direct_escape, translation_free, translations_free, verify_scene
from analytic.tolerance import RES
from tests.analytic.test_cage_direct import _ninegon_scenes
from tests.analytic.test_cage_shortcut import _random_scene


def _star(n: int, rng: np.random.Generator) -> Polygon:
    ang = (np.arange(n) + rng.uniform(0.1, 0.9, n)) * 2 * np.pi / n
    rad = np.where(np.arange(n) % 2 == 0, 1.0, 0.55) * rng.uniform(0.9, 1.0, n)
    return Polygon.from_points(np.c_[rad * np.cos(ang), rad * np.sin(ang)])


def _shapely_free(scene: Scene, t0: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """The robots' part of :func:`translations_free` with shapely alone (as the code before numpy did it)."""
    part, inner = scene.start_part
    lim = scene.radius - scene.contact_tol
    out = np.ones(len(targets), dtype=bool)
    for c, t in enumerate(targets):
        d = t - t0
        if np.hypot(*d) == 0:
            continue
        segs = shapely.linestrings(np.stack([scene.robots, scene.robots - d], axis=1))
        if lim > 0:
            out[c] = bool(np.all(shapely.distance(segs, part) >= lim))
        else:
            out[c] = inner.is_empty or not bool(np.any(shapely.intersects(segs, inner)))
    return out


def _moves(rng: np.random.Generator, scene: Scene, count: int) -> np.ndarray:
    """Targets of translations from the start: random ones, and ones moving a robot exactly onto a vertex
    of the part (or of its eroded copy), onto an edge's midpoint, or parallel to an edge through its end."""
    part, inner = scene.start_part
    t0 = scene.start[:2]
    V = np.vstack([shapely.get_coordinates(part), shapely.get_coordinates(inner)])
    out = [t0 + rng.normal(0, 0.6 * scene.D, (count, 2))]
    R = scene.robots
    for _ in range(count):
        p = R[int(rng.integers(len(R)))]
        j = int(rng.integers(len(V) - 1))
        kind = int(rng.integers(3))
        q = V[j] if kind == 0 else 0.5 * (V[j] + V[j + 1]) if kind == 1 else V[j] + 3.0 * (V[j + 1] - V[j])
        out.append((t0 + (p - q))[None, :])  # the robot's segment ends at q (in the part's frame)
    return np.vstack(out)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("radius", [0.0, 0.03])
def test_translations_free_as_shapely_decides(seed: int, radius: float) -> None:
    """The vectorised sweep test gives shapely's answers on small parts (numpy) and large ones (shapely),
    point and disc robots, random and degenerate moves (a robot's segment ending at a vertex, on an edge,
    along an edge's line)."""
    rng = np.random.default_rng(seed)
    seen: set[bool] = set()
    for n in (7, 4 * RES.sweep_edges):
        P = _star(n, rng)
        ring = np.c_[np.cos(np.linspace(0, 2 * np.pi, 5, endpoint=False)), np.sin(np.linspace(0, 2 * np.pi, 5, endpoint=False))]
        R = P.centroid + rng.uniform(1.05, 1.6, (5, 1)) * ring
        if seed % 2:  # one robot in contact (at a point of the star)
            v = P.vertices[0]
            R[0] = v + (v - P.centroid) / np.hypot(*(v - P.centroid)) * radius
        scene = Scene.build(Part(P, radius), R)
        T = _moves(rng, scene, 120)
        t0 = scene.start[:2]
        got = translations_free(scene, t0, T)
        want = _shapely_free(scene, t0, T)
        assert np.array_equal(got, want), np.flatnonzero(got != want)
        seen |= set(got.tolist())
        assert translation_free(scene, t0, T[0]) == bool(want[0])
    assert seen == {True, False}  # both answers occur


@pytest.mark.parametrize("seed", range(4))
def test_escaped_many_at_zero_turn_answers_as_escaped(seed: int) -> None:
    """At θ = 0 the separating-axis gap comes from normals computed once per scene; the answers are
    :meth:`Scene.escaped`'s, on random translations and on touching ones (hull gap 0 or ``r``)."""
    rng = np.random.default_rng(100 + seed)
    for k in range(5):
        scene = _random_scene(rng, with_obstacle=k == 4)
        H, B = scene.hulls
        c = scene.polygon.centroid
        Q = [np.c_[c + rng.uniform(-3, 3, (150, 2)), np.zeros(150)]]
        for _ in range(60):  # a hull vertex (or edge midpoint) at distance 0 or r from a vertex of B
            j = int(rng.integers(len(H)))
            v = H[j] if rng.random() < 0.5 else 0.5 * (H[j] + H[(j + 1) % len(H)])
            u = rng.normal(size=2)
            u /= np.hypot(*u)
            gap = float(rng.choice([0.0, scene.radius]))
            Q.append(np.array([[*(B[int(rng.integers(len(B)))] + gap * u - v), 0.0]]))
        poses = np.vstack(Q)
        got = scene.escaped_many(poses)
        want = np.array([scene.escaped(q) for q in poses])
        assert np.array_equal(got, want), np.flatnonzero(got != want)
        assert 0 < int(want.sum()) < len(poses)


def test_hull_vertices_as_shapely_multipoint_hull() -> None:
    """The hull from ``shapely.multipoints`` is the ``MultiPoint`` hull, counter-clockwise (points, segments too)."""
    rng = np.random.default_rng(5)
    for i in range(60):
        P = rng.random((int(rng.integers(1, 20)), 2))
        if i % 5 == 0:
            P = P[:2]
        g = shapely.MultiPoint(P).convex_hull
        want = shapely.get_coordinates(g) if not isinstance(g, shapely.Polygon) else np.asarray(g.exterior.coords)[:-1]
        if isinstance(g, shapely.Polygon) and not shapely.is_ccw(g.exterior):
            want = want[::-1]
        assert np.array_equal(hull_vertices(P), want)


def test_blocked_first_legs_end_the_direct_attempt_without_losing_an_escape() -> None:
    """When every first leg (``RES.direct_reach · D`` in each of ``RES.direct_directions`` directions) is
    blocked, every longer translation in those directions is blocked too (what the early return of
    :func:`direct_escape` relies on); a direct escape is never found where the slice search proves capture."""
    ang = 2.0 * np.pi * np.arange(RES.direct_directions) / RES.direct_directions
    U = np.c_[np.cos(ang), np.sin(ang)]
    P, scenes = _ninegon_scenes(24)
    part = Part(P, 0.0)
    sq = Scene.build(Part(Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)]), 0.0), [(-0.05, 0.5), (1.05, 0.5), (0.5, -0.05), (0.5, 1.05)])
    blocked = 0
    for scene in [sq] + [Scene.build(part, R) for R in scenes]:
        t0 = scene.start[:2]
        first = translations_free(scene, t0, t0 + RES.direct_reach * scene.D * U)
        path = direct_escape(scene, PATH_STEP * scene.D)
        if not first.any():
            blocked += 1
            for f in (1.5, 4.0, 20.0):
                assert not translations_free(scene, t0, t0 + f * RES.direct_reach * scene.D * U).any()
            assert path is None
        if path is not None:
            assert verify_scene(scene, 0.01).status != CageStatus.CAPTURED
    assert blocked >= 1
    assert verify_scene(sq, 0.01).status == CageStatus.CAPTURED
