"""The fast slice evaluator (analytic/cage/fast.py) slice by slice against the reference one.

The corpus test (test_cage_evaluators.py) compares whole verdicts; here every slice's free cells,
filled obstacles and forbidden union must be the reference's point sets, on placements chosen to
take each of the fast evaluator's paths: pieces far apart (no union), convex pieces meeting as a
chain (a tree: the union deferred), four pieces around a hole with a fifth apart (the hole analysis
over several components), a non-convex part, disc robots and an obstacle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from analytic import Polygon
from analytic.cage import Part, Scene
from analytic.cage.evaluators import FastEvaluator, ReferenceEvaluator, piece_groups
from analytic.cage.shapes import convex_rings

SQUARE = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], dtype=float)
NINE = np.c_[np.cos(np.arange(9) * 2 * math.pi / 9 + 0.1), 0.8 * np.sin(np.arange(9) * 2 * math.pi / 9 + 0.1)]


def _star(n: int = 14) -> np.ndarray:
    t = np.arange(n) * 2 * math.pi / n
    r = np.where(np.arange(n) % 2 == 0, 1.0, 0.55)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def _same_set(a, b, tol: float) -> bool:
    return shapely.symmetric_difference(a, b).area <= tol


def _check_slices(scene: Scene) -> set[str]:
    """Compare every slice of a few partitions in both modes; return the kinds of slice seen."""
    fast, ref = FastEvaluator(), ReferenceEvaluator()
    tol = 1e-9 * scene.D**2
    kinds = set()
    for m in (8, 32):
        th = np.linspace(0, 2 * math.pi, m + 1)
        for mode in ("over", "under"):
            for a, b in zip(th[:-1], th[1:]):
                r, f = ref.cells(scene, a, b, mode), fast.cells(scene, a, b, mode)
                kinds.add("deferred" if callable(f._filled) else ("holes" if len(f.cells) > 1 else "plain"))
                assert len(f.cells) == len(r.cells), (mode, a, b)
                fc = shapely.union_all([g for g in f.cells[1:]]) if len(f.cells) > 1 else shapely.Polygon()
                rc = shapely.union_all([g for g in r.cells[1:]]) if len(r.cells) > 1 else shapely.Polygon()
                assert _same_set(fc, rc, tol), (mode, a, b)
                assert sorted(round(g.area, 9) for g in f.cells[1:]) == sorted(round(g.area, 9) for g in r.cells[1:])
                assert _same_set(shapely.union_all(f.filled), shapely.union_all(r.filled), tol), (mode, a, b)
                assert _same_set(f.forbidden, r.forbidden, tol), (mode, a, b)
                # every filled polygon lies in one of the boxes announced before it was built
                fb = f.filled_bounds()
                for g in f.filled:
                    x0, y0, x1, y1 = g.bounds
                    assert np.any((fb[:, 0] <= x0) & (fb[:, 1] <= y0) & (x1 <= fb[:, 2]) & (y1 <= fb[:, 3]))
    return kinds


@pytest.mark.parametrize(
    ("name", "vertices", "robots", "radius", "obstacles"),
    [
        ("far apart", SQUARE, [(-3.0, 0.5), (4.0, 0.5), (0.5, 4.2)], 0.0, ()),
        ("chain", NINE, [(-1.05, 0.0), (-1.05, 1.4), (-1.05, -1.4), (2.5, 0.0)], 0.0, ()),
        ("around a hole", NINE, [(-1.02, 0.05), (0.55, -0.83), (0.5, 0.8)], 0.0, ()),
        ("hole", SQUARE, [(-0.05, 0.5), (1.05, 0.5), (0.5, -0.05), (0.5, 1.05), (5.0, 5.0)], 0.0, ()),
        ("non-convex", _star(), [(-1.1, 0.0), (1.1, 0.0), (0.0, 1.1), (0.0, -3.0)], 0.0, ()),
        ("discs", NINE, [(-1.15, 0.0), (0.6, -0.95), (3.0, 3.0)], 0.1, ()),
        ("obstacle", SQUARE, [(-0.05, 0.5), (1.05, 0.5)], 0.0, (np.array([(0.2, 1.05), (0.8, 1.05), (0.8, 1.4), (0.2, 1.4)]),)),
    ],
)
def test_fast_slices_are_the_reference_point_sets(name, vertices, robots, radius, obstacles) -> None:
    P = Polygon.from_points(vertices)
    R = np.array(robots, dtype=float)
    scene = Scene(Part(P, radius), R, tuple(obstacles))
    kinds = _check_slices(scene)
    if name == "far apart":
        assert "deferred" in kinds or "plain" in kinds


def test_the_paths_of_the_fast_evaluator_are_taken() -> None:
    """The placements above take the deferred path (no union built until asked) and the hole path."""
    far = Scene(Part(Polygon.from_points(NINE), 0.0), np.array([(-1.05, 0.0), (-1.05, 1.4), (-1.05, -1.4), (2.5, 0.0)]))
    sl = FastEvaluator().cells(far, 0.0, 2 * math.pi / 32, "over")
    assert callable(sl._filled) and callable(sl._forbidden)
    cage = Scene(Part(Polygon.from_points(SQUARE), 0.0), np.array([(-0.05, 0.5), (1.05, 0.5), (0.5, -0.05), (0.5, 1.05), (5.0, 5.0)]))
    sl = FastEvaluator().cells(cage, 0.0, 2 * math.pi / 64, "over")
    assert len(sl.cells) == 2 and not callable(sl._filled)  # the hole around the centroid, the far robot apart


def test_difference_body_never_calls_meeting_copies_disjoint() -> None:
    """Two copies of a robot shape outside the grown difference body are disjoint; inside it, for a convex shape, they meet."""
    rng = np.random.default_rng(5)
    for vertices in (NINE, _star()):
        part = Part(Polygon.from_points(vertices), 0.0)
        for mode in ("over", "under"):
            half = math.pi / 16
            normals, offsets, convex, reach = part.robot_difference(mode, half)
            assert convex == convex_rings(part.robot_shape(mode, half))
            for _ in range(60):
                R = rng.uniform(-2.5, 2.5, (2, 2))
                scene = Scene(part, R)
                (grp,) = piece_groups(scene, -half, half, mode)
                p, q = grp.pieces
                c, s = math.cos(grp.angle), math.sin(grp.angle)
                d = (R[0] - R[1]) @ np.array([[c, -s], [s, c]])
                inside = bool(np.max(normals @ d - offsets) <= 0)
                meet = bool(shapely.intersects(p, q))
                if meet:
                    assert inside and np.hypot(*(R[0] - R[1])) <= 2 * reach
                if convex and inside and shapely.distance(p, q) > 1e-6:
                    raise AssertionError(f"convex copies {R.tolist()} inside the body do not meet")


def test_convex_rings() -> None:
    assert convex_rings([(np.r_[SQUARE, SQUARE[:1]], [])])
    assert not convex_rings([(np.r_[_star(), _star()[:1]], [])])
    assert not convex_rings([(SQUARE, [SQUARE * 0.5 + 0.25])])  # a hole
    assert not convex_rings([(SQUARE, []), (SQUARE + 3, [])])  # two rings
    assert not convex_rings([(np.array([(0, 0), (1, 0), (2, 0), (1, 1)], dtype=float), [])])  # collinear vertices
