"""free_robot_margin: the certified margin of one robot's placement holds (independent re-checks)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analytic import CageStatus, GeometryError, Polygon, free_robot_margin, verify_cage

SQUARE = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
L_SHAPE = Polygon.from_points([(0, 0), (2, 0), (2, 0.5), (0.5, 0.5), (0.5, 1.6), (0, 1.6)])


@pytest.mark.parametrize(
    ("part", "robots"),
    [
        (SQUARE, [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)]),  # caged, the free robot at the top
        (SQUARE, [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.35)]),  # the top robot too far: escapes
        (L_SHAPE, [(0.83, 0.57), (0.31, 1.70), (0.96, -0.1), (-0.1, 0.23)]),  # the L-bracket held by four
    ],
)
def test_placements_within_the_margin_keep_the_verdict(part: Polygon, robots: list[tuple[float, float]]) -> None:
    fm = free_robot_margin(part, robots)
    assert fm.status == verify_cage(part, robots).status  # the verdict is verify_cage's
    assert fm.margin >= 0 and math.isfinite(fm.margin)
    if fm.status == CageStatus.UNDECIDED:
        assert fm.margin == 0
        return
    c = np.asarray(robots[-1], dtype=float)
    # independent re-check: verify_cage at placements on the circle of (almost) the margin never says the opposite,
    # and says the same at most of them (a check that every moved placement left undecided would not be one)
    same = 0
    for t in np.linspace(0, 2 * math.pi, 6, endpoint=False):
        moved = [*robots[:-1], tuple(c + 0.98 * fm.margin * np.array([math.cos(t), math.sin(t)]))]
        try:
            status = verify_cage(part, moved).status
        except GeometryError:  # a moved point robot can only fail by entering the part, which a margin forbids
            pytest.fail(f"a placement within the margin {fm.margin} is not a valid placement")
        assert status in (fm.status, CageStatus.UNDECIDED), (t, status, fm.status, fm.margin)
        same += status == fm.status
    assert same >= 4, (same, fm.status, fm.margin)


def test_a_captured_margin_is_positive_and_bounded_by_the_gap_to_opening() -> None:
    """The caged square's top robot 0.1 above the part: moving it up by ~0.13 opens the cage (the
    part slips past at 1.35, test above), so a certified margin must stay below that distance."""
    fm = free_robot_margin(SQUARE, [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)])
    assert fm.status == CageStatus.CAPTURED
    assert 0 < fm.margin < 0.25
    assert fm.evaluations > fm.verdict.evaluations  # the erosion runs were counted


def test_bad_free_index_and_input() -> None:
    with pytest.raises(GeometryError):
        free_robot_margin(SQUARE, [(0.5, 0.5)])  # inside the part
