"""cage_region: the raster agrees with Erickson's classifier and with cold verify_cage queries."""

from __future__ import annotations

import numpy as np
import pytest

from analytic import CageStatus, CaptureProblem, PointCode, Polygon, cage_region, check_proof, classify, verify_cage
from analytic.errors import InputShapeError, ProblemSizeError
from tests.analytic.test_cage import _scenario


@pytest.fixture(scope="module")
def ninegon():
    P, a, b, r, box = _scenario("ninegon.toml")
    return P, a, b, r, box


@pytest.mark.slow
def test_region_agrees_with_erickson_where_decided(ninegon):
    P, a, b, r, box = ninegon
    N = 12
    calls = []
    reg = cage_region(P, [a, b], r, bounds=box, resolution=N, progress=lambda d, t: calls.append((d, t)))
    assert reg.mask.shape == reg.undecided.shape == reg.invalid.shape == (N, N)
    assert calls and calls[-1][0] == calls[-1][1]
    centres = reg.pixel_centres().reshape(-1, 2)
    cls = classify(CaptureProblem(P, a, b, radius=r), centres)
    cap = np.asarray(cls.captured).reshape(N, N)
    inv = (np.asarray(cls.code) == PointCode.INVALID).reshape(N, N)
    assert np.array_equal(inv, reg.invalid)
    decided = ~(reg.undecided | reg.invalid)
    assert np.array_equal(reg.mask[decided], cap[decided])
    assert reg.mask.any() and reg.escapes.any()
    assert reg.undecided.sum() <= 0.1 * (~reg.invalid).sum()
    assert reg.queries < (~reg.invalid).sum()  # incremental: fewer queries than pixels
    # row 0 is at ymin: a captured pixel's centre has a captured cold query
    j, i = np.argwhere(reg.mask)[0]
    c = reg.pixel_centres()[j, i]
    assert verify_cage(P, [a, b, c], r).status == CageStatus.CAPTURED


def test_free_index_and_pool_give_the_same_raster():
    sq = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    robots = np.array([[-0.1, 0.5], [1.1, 0.5], [0.5, -0.1], [0.5, 1.1]])
    box = (0.3, 1.05, 0.7, 1.85)
    one = cage_region(sq, robots[:3], 0.0, bounds=box, resolution=4)
    alt = cage_region(sq, robots, 0.0, free=3, bounds=box, resolution=4, workers=2)
    assert np.array_equal(one.mask, alt.mask) and np.array_equal(one.undecided, alt.undecided)
    assert one.mask.any() and one.escapes.any()  # near the top edge it cages, far above it does not
    for j, i in np.argwhere(one.mask | one.escapes)[::3]:
        c = one.pixel_centres()[j, i]
        v = verify_cage(sq, np.vstack([robots[:3], c]))
        if v.status != CageStatus.UNDECIDED:
            assert (v.status == CageStatus.CAPTURED) == bool(one.mask[j, i])


def test_bad_region_arguments():
    sq = [(0, 0), (1, 0), (1, 1), (0, 1)]
    with pytest.raises(InputShapeError):
        cage_region(sq, [(2, 2)], resolution=1)
    with pytest.raises(ProblemSizeError):
        cage_region(sq, [(2, 2)], resolution=5000)
    with pytest.raises(InputShapeError):
        cage_region(sq, [(2, 2)], bounds=(1, 1, 0, 0))
    with pytest.raises(InputShapeError):
        cage_region(sq, [(2, 2)], free=3)


# ------------------------------------------------------------------ the shortcuts, checked independently
def test_reused_escape_paths_pass_the_swept_check_for_every_pixel_they_mark(ninegon, monkeypatch):
    """Path reuse: each pixel a reused path marks as an escape gets a path that the
    independent swept-collision and hull checks accept with that pixel's robot in place."""
    from analytic.cage import ReferenceEvaluator, Scene
    from analytic.cage import region as RG
    from tests.analytic.cage_checks import hull_escaped, swept_collision_free

    P, a, b, r, box = ninegon
    N = 16
    monkeypatch.setattr(RG, "TILE", 16)  # one tile holding the whole 16 × 16 raster
    tile = RG.CageTile(Scene.build(P, [a, b], r), box, N, 0.01, 20000, ReferenceEvaluator(), (0, 0))
    pending = tile.codes == RG.PENDING
    centres = tile.centres
    # the first pending pixel whose cold query escapes donates its path (the raw one the region
    # keeps, as verify_scene gives it: verify_cage's is cut short where the hulls separate)
    donor = next(
        (c, v) for c in centres[pending] if (v := RG.verify_scene(Scene.build(P, [a, b, c], r), 0.01, 20000)).status == CageStatus.ESCAPES
    )
    tile.add_path(donor[1].path)
    marked = np.argwhere(pending & (tile.codes == RG.ESCAPES))
    assert len(marked) >= 3
    D = P.diameter
    for j, i in marked[:: max(1, len(marked) // 8)]:
        robots = np.array([a, b, centres[j, i]])
        ok, why = swept_collision_free(P.vertices, robots, r, donor[1].path, step=2e-3 * D, slack=P.tol.contact * D)
        assert ok, (centres[j, i].tolist(), why)
        assert hull_escaped(P.vertices, robots, r, donor[1].path[-1])


def test_a_seeded_partition_still_gives_proofs(ninegon):
    """Seeding a query with a neighbour's final partition: the verdict is the cold one and its
    certificate passes the independent checks."""
    from analytic import CaptureProblem, classify
    from analytic.cage import Part, Scene, verify_scene
    from tests.analytic.test_cage import check_escape

    P, a, b, r, box = ninegon
    rng = np.random.default_rng(3)
    pts = rng.uniform(box[:2], box[2:], (400, 2))
    pts = pts[P.signed_distance(pts) > r + 0.02 * P.diameter]
    # three placements Erickson's theory says cage and three it says do not, alternating
    caged = np.asarray(classify(CaptureProblem(P, a, b, radius=r), pts).captured, dtype=bool)
    pts = np.array([p for pair in zip(pts[caged][:3], pts[~caged][:3]) for p in pair])
    seed = None
    seen = set()
    part = Part(P, r)
    for c in pts:
        robots = np.array([a, b, c])
        cold = verify_cage(P, robots, r)
        v = verify_scene(Scene.build(part, robots), 0.01, 20000, thetas=seed)
        if cold.decided and v.decided:
            assert v.status == cold.status
        if v.status == CageStatus.CAPTURED:
            assert check_proof(P, robots, r, v.proof)
        elif v.status == CageStatus.ESCAPES:
            check_escape(P, robots, r, v)
        seen.add(v.status)
        if v.decided:
            seed = np.asarray(v.graph.thetas)
    assert seed is not None and len(seed) > 9  # a refined partition was reused
    assert seen == {CageStatus.CAPTURED, CageStatus.ESCAPES}  # proofs were produced (and checked) both ways


def test_region_agrees_with_cold_queries_on_a_sample(ninegon):
    """Every decided pixel of the incremental raster (blocks, seeds, shared unions, reused paths)
    agrees with a cold verify_cage at its centre wherever that decides."""
    P, a, b, r, box = ninegon
    N = 18  # four tiles (16 + 2 pixels a side)
    reg = cage_region(P, [a, b], r, bounds=box, resolution=N)
    # what tiles share in a process are pure caches: the raster does not depend on the workers
    two = cage_region(P, [a, b], r, bounds=box, resolution=N, workers=2)
    assert np.array_equal(reg.mask, two.mask) and np.array_equal(reg.undecided, two.undecided)
    centres = reg.pixel_centres()
    rng = np.random.default_rng(5)
    cap, esc = np.argwhere(reg.mask), np.argwhere(reg.escapes)
    assert len(cap) and len(esc)
    pick = [g[k] for g in (cap, esc) for k in rng.choice(len(g), size=min(6, len(g)), replace=False)]
    for j, i in pick:
        v = verify_cage(P, [a, b, centres[j, i]], r)
        if v.decided:
            assert (v.status == CageStatus.CAPTURED) == bool(reg.mask[j, i]), (centres[j, i].tolist(), v.status)
