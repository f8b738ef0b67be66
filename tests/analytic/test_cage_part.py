"""The public inner layer of analytic.cage: Part (shapes and caches owned by the object), Scene.with_robots,
the SliceEvaluator seam as the graph, the bottleneck searches and the raster tiles use it, progress callbacks,
and a part anywhere in the plane."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from analytic import (
    CageStatus,
    EnergyStatus,
    GeometryError,
    InputShapeError,
    Polygon,
    RobotInsidePolygonError,
    cage_region,
    check_proof,
    escape_energy,
    escape_energy_map,
    verify_cage,
)
from analytic.cage import EVALUATORS, Part, ReferenceEvaluator, Scene, SliceEvaluator, evaluator_of

SQUARE = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
CAGE4 = [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)]


class Counting:
    """A user-supplied evaluator: the reference one, counting who asks what."""

    name = "counting"

    def __init__(self) -> None:
        self.inner = ReferenceEvaluator()
        self.calls = {"cells": 0, "forbidden": 0}

    def forbidden(self, scene, a, b, mode, extra=None, fixed=0):
        self.calls["forbidden"] += 1
        return self.inner.forbidden(scene, a, b, mode, extra, fixed)

    def cells(self, scene, a, b, mode, extra=None, fixed=0):
        self.calls["cells"] += 1
        return self.inner.cells(scene, a, b, mode, extra, fixed)


def test_a_part_owns_its_caches_and_pickles_to_polygon_and_radius() -> None:
    part = Part(SQUARE, 0.05)
    assert part.cached == 0
    robots = [(-0.2, 0.5), (1.2, 0.5), (0.5, -0.2), (0.5, 1.2)]
    first = verify_cage(part, robots)
    assert part.cached > 0  # the shapes stayed with the part
    again = verify_cage(part, robots)  # warm: same verdict, same evaluations
    cold = verify_cage(SQUARE, robots, 0.05)
    assert first.status == again.status == cold.status == CageStatus.CAPTURED
    assert first.evaluations == again.evaluations == cold.evaluations
    clone = pickle.loads(pickle.dumps(part))
    assert clone.cached == 0 and clone.radius == part.radius
    np.testing.assert_array_equal(clone.polygon.vertices, part.polygon.vertices)
    assert verify_cage(clone, robots).status == CageStatus.CAPTURED
    part.clear()
    assert part.cached == 0


def test_a_part_with_another_radius_is_refused() -> None:
    part = Part(SQUARE, 0.05)
    with pytest.raises(InputShapeError, match="radius"):
        verify_cage(part, CAGE4, 0.1)
    assert verify_cage(part, [(-0.2, 0.5), (1.2, 0.5), (0.5, -0.2), (0.5, 1.2)], 0.05).decided  # the same radius is fine
    with pytest.raises(GeometryError):
        Part(SQUARE, -1.0)


def test_scene_with_robots_shares_the_part_and_checks_the_start() -> None:
    scene = Scene.build(SQUARE, CAGE4)
    other = scene.with_robots([(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.4)])
    assert other.part is scene.part and other.obstacles is scene.obstacles
    assert other.robots.shape == (4, 2) and scene.robots[3, 1] == 1.1  # the original is unchanged
    with pytest.raises(RobotInsidePolygonError):
        scene.with_robots([(0.5, 0.5)])
    base = Scene.build(SQUARE, np.zeros((0, 2)), allow_empty=True)
    assert len(base.robots) == 0
    assert len(base.with_robots(CAGE4).robots) == 4


def test_evaluator_keyword_names_instances_and_errors() -> None:
    assert isinstance(evaluator_of(None), SliceEvaluator)
    assert sorted(EVALUATORS) == sorted(set(EVALUATORS))  # names are unique
    for name in EVALUATORS:
        assert evaluator_of(name).name == name
    with pytest.raises(InputShapeError, match="evaluator"):
        verify_cage(SQUARE, CAGE4, evaluator="nope")
    with pytest.raises(InputShapeError, match="evaluator"):
        verify_cage(SQUARE, CAGE4, evaluator=object())  # type: ignore[arg-type]


def test_the_slice_graph_the_bottleneck_search_and_the_raster_tiles_ask_the_given_evaluator() -> None:
    ev = Counting()
    v = verify_cage(SQUARE, CAGE4, evaluator=ev)
    assert v.status == CageStatus.CAPTURED and check_proof(SQUARE, CAGE4, 0.0, v.proof)
    assert ev.calls["cells"] == v.evaluations  # every slice of the graph came from it
    assert isinstance(v.graph.evaluator, Counting)
    # the bottleneck searches of escape_energy (an open cage: the energy search runs)
    fingers = [(-0.05, 0.3), (1.05, 0.3)]
    ev = Counting()
    e = escape_energy(SQUARE, fingers, evaluator=ev, tolerance=0.05)
    ref = escape_energy(SQUARE, fingers, tolerance=0.05)
    assert (e.status, e.lower, e.upper, e.evaluations) == (ref.status, ref.lower, ref.upper, ref.evaluations)
    assert ev.calls["forbidden"] > 0 and ev.calls["cells"] > 0
    # the raster tiles (in this process)
    ev = Counting()
    reg = cage_region(SQUARE, CAGE4[:3], resolution=4, evaluator=ev)
    ref_reg = cage_region(SQUARE, CAGE4[:3], resolution=4)
    assert np.array_equal(reg.mask, ref_reg.mask) and np.array_equal(reg.undecided, ref_reg.undecided)
    assert ev.calls["cells"] > 0


def test_progress_counts_slice_evaluations_against_the_budget() -> None:
    calls: list[tuple[int, int]] = []
    v = verify_cage(SQUARE, CAGE4, budget=5000, progress=lambda d, t: calls.append((d, t)))
    assert calls and all(t == 5000 for _, t in calls)
    done = [d for d, _ in calls]
    assert done == list(range(1, len(done) + 1)) and done[-1] == v.evaluations
    calls.clear()
    e = escape_energy(SQUARE, [(-0.05, 0.3), (1.05, 0.3)], tolerance=0.05, budget=4000, progress=lambda d, t: calls.append((d, t)))
    assert calls and calls[-1] == (e.evaluations, 4000) and all(t == 4000 for _, t in calls)
    assert [d for d, _ in calls] == list(range(1, len(calls) + 1))
    # a budget smaller than the work: done never passes total (a cage: no straight translation escapes it)
    calls.clear()
    verify_cage(SQUARE, CAGE4, budget=3, progress=lambda d, t: calls.append((d, t)))
    assert calls and max(d for d, _ in calls) <= 3


# ------------------------------------------------------------------ a part anywhere in the plane
FAR = Polygon.from_points([(995, 995), (1005, 995), (1005, 1005), (995, 1005)])  # covers (1000, 1000)
FAR_FIXED = [(993.5, 1000.0), (1006.5, 1000.0), (1000.0, 993.5)]


def test_a_part_covering_1000_1000_works_in_the_rasters_and_the_energy() -> None:
    """The rasters used to validate their scene with a probe robot at (1000, 1000), which lies inside this part."""
    reg = cage_region(FAR, FAR_FIXED, resolution=6)
    assert reg.invalid.any() and (reg.mask.any() or reg.escapes.any())
    centres = reg.pixel_centres()
    for j, i in np.argwhere(reg.mask | reg.escapes)[:3]:  # decided pixels agree with a cold query
        v = verify_cage(FAR, [*FAR_FIXED, tuple(centres[j, i])])
        if v.decided:
            assert (v.status == CageStatus.CAPTURED) == bool(reg.mask[j, i])
    caged = escape_energy(FAR, [*FAR_FIXED, (1000.0, 1006.5)], field=(0.0, -1.0), tolerance=0.05)
    assert caged.status == EnergyStatus.INFINITE
    emap = escape_energy_map(FAR, FAR_FIXED, resolution=2, tolerance=0.1, budget=2000)
    assert emap.status.shape == (2, 2) and not emap.invalid.all()

