"""``classify`` against the independent dense-θ configuration-space reference (tests/reference_capture.py).

Random convex polygons with random contacts (edges, a vertex, disc robots): at points
away from region boundaries — where ``classify`` gives the same answer at four
neighbours ``10⁻³ D`` away and the reference is not ambiguous within its θ step —
both must agree on the point code, on the outcome of each canonical motion and on
the angle where it ends (within the reference's θ bracket).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from analytic import (
    CaptureProblem,
    Motion,
    PointCode,
    Polygon,
    classify,
    translation_region,
)
from tests.common import random_convex
from tests.reference_capture import DenseThetaReference

REPO = Path(__file__).resolve().parents[2]
STEPS = 1440  # θ step of the reference: 0.25°
CODES = {PointCode.CANONICAL: "canonical", PointCode.TRANSLATION: "translation", PointCode.INVALID: "invalid"}


def _problem(seed: int, n: int, r: float, vertex: bool) -> CaptureProblem:
    """A random problem with a non-trivial X0 (deterministic in ``seed``)."""
    rng = np.random.default_rng(seed)
    for _ in range(200):
        P = Polygon.from_points(random_convex(rng, n))
        i = int(rng.integers(P.n))
        j = (i + int(rng.integers(2, P.n - 1))) % P.n
        V, N = P.vertices, P.outward_normals
        if vertex:
            a = V[i] + r * (N[i] + N[i - 1]) / np.linalg.norm(N[i] + N[i - 1])
        else:
            a = V[i] + rng.uniform(0.2, 0.8) * (V[(i + 1) % P.n] - V[i]) + r * N[i]
        b = V[j] + rng.uniform(0.2, 0.8) * (V[(j + 1) % P.n] - V[j]) + r * N[j]
        pr = CaptureProblem(P, a, b, r)
        if translation_region(pr).area > 0.05 * P.area:
            return pr
    raise RuntimeError("no problem with a sizeable X0")


def _sample(pr: CaptureProblem, rng: np.random.Generator, k_in: int, k_out: int, k_cap: int = 10) -> np.ndarray:
    """``k_in`` points of X0, up to ``k_cap`` that classify calls captured, ``k_out`` anywhere near P."""
    x0 = translation_region(pr)
    xmin, ymin, xmax, ymax = x0.bounds
    pts = []
    while len(pts) < k_in:
        cand = rng.uniform([xmin, ymin], [xmax, ymax], (200, 2))
        pts.extend(cand[shapely.contains_xy(x0, cand[:, 0], cand[:, 1])][: k_in - len(pts)])
    cand = rng.uniform([xmin, ymin], [xmax, ymax], (4000, 2))
    pts.extend(cand[classify(pr, cand).captured][:k_cap])
    gx0, gy0, gx1, gy1 = pr.grown.bounds
    D = pr.grown.diameter
    out = rng.uniform([gx0 - 0.5 * D, gy0 - 0.5 * D], [gx1 + 0.5 * D, gy1 + 0.5 * D], (k_out, 2))
    return np.r_[np.array(pts), out]


def _stable(pr: CaptureProblem, pts: np.ndarray) -> np.ndarray:
    k = classify(pr, pts)
    ok = np.ones(len(pts), dtype=bool)
    h = 1e-3 * pr.grown.diameter
    for d in ((1, 0), (0, 1), (-1, 0), (0, -1)):
        kd = classify(pr, pts + h * np.array(d, dtype=float))
        ok &= (kd.code == k.code) & (kd.ccw == k.ccw) & (kd.cw == k.cw)
    return ok


def _compare(pr: CaptureProblem, pts: np.ndarray) -> dict[str, int]:
    ref = DenseThetaReference(pr.polygon, pr.a, pr.b, pr.radius, steps=STEPS)
    cls = classify(pr, pts)
    stable = _stable(pr, pts)
    dtheta = 2 * math.pi / STEPS
    counts = {"compared": 0, "canonical": 0, "captured": 0, "skipped": 0}
    for i, c in enumerate(pts):
        if not stable[i]:
            counts["skipped"] += 1
            continue
        o = ref.decide(c)
        if o.ambiguous:
            counts["skipped"] += 1
            continue
        counts["compared"] += 1
        code = PointCode(int(cls.code[i]))
        assert CODES[code] == o.code, (c.tolist(), cls.explain(i), o)
        if code != PointCode.CANONICAL:
            continue
        counts["canonical"] += 1
        for name, mo, ang, bracket in (
            ("ccw", cls.ccw[i], cls.ccw_angle[i], o.ccw_bracket),
            ("cw", cls.cw[i], cls.cw_angle[i], o.cw_bracket),
        ):
            assert Motion(int(mo)).label == getattr(o, name), (name, c.tolist(), cls.explain(i), o)
            lo, hi = bracket
            assert lo - 2 * dtheta <= abs(float(ang)) <= hi + 2 * dtheta, (name, c.tolist(), cls.explain(i), o)
        assert bool(cls.captured[i]) == o.captured
        counts["captured"] += int(o.captured)
    return counts


@pytest.mark.parametrize(
    "seed,n,r,vertex",
    [(11, 6, 0.0, False), (12, 8, 0.0, False), (13, 9, 0.0, False), (14, 7, 0.0, True), (15, 7, 0.06, False), (16, 5, 0.0, False)],
)
def test_classify_matches_dense_theta_reference(seed, n, r, vertex):
    pr = _problem(seed, n, r, vertex)
    pts = _sample(pr, np.random.default_rng(seed), 28, 8)
    counts = _compare(pr, pts)
    assert counts["compared"] >= 24, counts
    assert counts["canonical"] >= 15, counts


def test_reference_agrees_on_the_scenarios():
    """The nine-gon's region is confirmed point by point, and the Fig. 1 triangle captures nothing."""
    from cagesim.cli.commands.capture import capture_problem
    from cagesim.scenario import Scenario

    total_captured = 0
    for name in ("ninegon.toml", "triangle_uncapturable.toml"):
        pr = capture_problem(Scenario.load(REPO / "scenarios" / name))
        pts = _sample(pr, np.random.default_rng(7), 30, 4)
        counts = _compare(pr, pts)
        assert counts["canonical"] >= 15, counts
        if name.startswith("triangle"):
            assert counts["captured"] == 0
        total_captured += counts["captured"]
    assert total_captured >= 5  # the nine-gon really has captured points


def test_reference_itself_matches_the_disc_closed_form():
    """The oracle is checked too: on a 64-gon it reproduces the disc's closed form (see test_region)."""
    from tests.analytic.test_region import disc_slacks

    P = Polygon.regular(64, 1.0)
    V = P.vertices
    a, b = 0.5 * (V[35] + V[36]), 0.5 * (V[61] + V[62])
    ref = DenseThetaReference(P, a, b, steps=720)
    eps = 1 - math.cos(math.pi / 64)
    rng = np.random.default_rng(3)
    pts = rng.uniform([-1.2, -0.2], [1.2, 1.8], (4000, 2))
    S = disc_slacks(1.0 - eps / 2, np.zeros(2), a, b, pts)
    keep = np.all(np.abs(S) > 0.02, axis=1)
    closed = np.all(S > 0, axis=1)
    sel = np.r_[np.flatnonzero(keep & closed)[:12], np.flatnonzero(keep & ~closed)[:12]]
    got = [ref.decide(p) for p in pts[sel]]
    assert all(o.captured for o in got[:12]) and not any(o.captured for o in got[12:])
    assert all(o.ccw == o.cw == "full_turn" for o in got[:12])  # a disc turns freely in place
