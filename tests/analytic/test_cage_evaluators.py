"""Every slice evaluator held to one contract on one corpus: the same verdicts as the reference evaluator,
captured proofs that pass check_proof, escape paths that pass the independent swept and hull checks.

The corpus: the shipped cage scenarios (scenarios/cage/*.toml), the shipped two-robot scenarios
(scenarios/*.toml) with a seeded third robot, seeded random star outlines, and seeded random convex
polygons with robots touching the part (at distance r from it) or clear of it, point and disc robots,
with and without an obstacle. Parametrised over :data:`analytic.cage.EVALUATORS` (each registered
implementation, ``fast`` among them) and over an evaluator passed as an instance (the ``evaluator=``
keyword's other form).
"""

from __future__ import annotations

import math
import tomllib
from functools import cache
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest
import shapely

from analytic import CageStatus, CageVerdict, Polygon, check_proof, verify_cage
from analytic.cage import EVALUATORS, ReferenceEvaluator
from tests.analytic.test_cage import check_escape

ROOT = Path(__file__).resolve().parents[2]


def _scenarios() -> list[tuple[str, Polygon, np.ndarray]]:
    out = []
    for f in sorted((ROOT / "scenarios" / "cage").glob("*.toml")):
        d = tomllib.loads(f.read_text())
        R = d["robots"]
        robots = np.array([R["a"], R["b"], R["c"], *R.get("others", [])], dtype=float)
        out.append((f.stem, Polygon.from_points(d["polygon"]["vertices"]), robots))
    return out


def _two_robot_scenarios() -> list[Case]:
    """The shipped scenarios/*.toml with robots a, b and a seeded valid third robot in their sampling box."""
    out = []
    for f in sorted((ROOT / "scenarios").glob("*.toml")):
        d = tomllib.loads(f.read_text())
        if "robots" not in d or "sampling" not in d:
            continue
        P = Polygon.from_points(d["polygon"]["vertices"])
        r = float(d["robots"].get("radius", 0.0))
        box = np.array(d["sampling"]["bounds"], dtype=float)
        rng = np.random.default_rng(sum(map(ord, f.stem)))
        for _ in range(200):
            c = rng.uniform(box[:2], box[2:])
            if P.signed_distance(c[None, :])[0] > r + 1e-3 * P.diameter:
                break
        robots = np.array([d["robots"]["a"], d["robots"]["b"], c], dtype=float)
        out.append(Case(f"{f.stem}+c", P, robots, r))
    return out


def _convex_cases() -> list[Case]:
    """Seeded random convex polygons with 3–4 robots: touching the part (at distance r) or 2–10 % D clear of it,
    point and disc robots, some with a square obstacle beside the part."""
    out = []
    for s in range(8):
        rng = np.random.default_rng(70 + s)
        n = int(rng.integers(5, 14))
        t = np.sort(rng.uniform(0, 2 * math.pi, n))
        P = Polygon.from_points(np.c_[np.cos(t) * rng.uniform(0.8, 1.2), np.sin(t)])
        D = P.diameter
        r = 0.0 if s % 2 == 0 else 0.04 * D
        touching = s % 4 < 2
        k = 3 + s % 2
        ang = np.sort(rng.uniform(0, 2 * math.pi, k)) if s >= 4 else np.linspace(0, 2 * math.pi, k, endpoint=False) + rng.uniform(0, 1)
        c = P.centroid
        robots = []
        poly = P.to_shapely()
        for a in ang:
            u = np.array([math.cos(a), math.sin(a)])
            hit = shapely.LineString([c, c + 2 * D * u]).intersection(poly.exterior)
            pts = np.array([g.coords[0] for g in getattr(hit, "geoms", [hit])])
            far = pts[np.argmax(np.hypot(*(pts - c).T))]
            # the outward normal of the edge hit (a disc there is exactly r from the convex part)
            V = P.vertices
            E = np.roll(V, -1, axis=0) - V
            w = (E[:, 0] * (far - V)[:, 1] - E[:, 1] * (far - V)[:, 0]) / np.hypot(*E.T)
            i = int(np.argmin(np.abs(w)))
            nrm = np.array([E[i, 1], -E[i, 0]]) / np.hypot(*E[i])
            gap = 0.0 if touching else rng.uniform(0.02, 0.1) * D
            robots.append(far + (r + gap) * nrm)
        obstacles = ()
        if s in (3, 6):
            lo = c + np.array([1.2 * D, -0.2 * D])
            obstacles = (np.array([lo, lo + [0.3 * D, 0], lo + [0.3 * D, 0.4 * D], lo + [0, 0.4 * D]]),)
        out.append(Case(f"convex{s}{'-touch' if touching else ''}{'-disc' if r else ''}{'-obstacle' if obstacles else ''}", P, np.array(robots), r, obstacles))
    return out


def _outlines() -> list[tuple[str, Polygon, np.ndarray]]:
    """Seeded random star outlines with 3–5 robots around them (some caged, most not)."""
    out = []
    for s in range(4):
        rng = np.random.default_rng(40 + s)
        n = 10 + 9 * s
        t = (np.arange(n) + rng.uniform(0.2, 0.8, n)) * (2 * math.pi / n)
        r = 1.0 - 0.3 * (0.5 + 0.5 * np.sin(4 * t + rng.uniform(0, 0.3, n)))
        P = Polygon.from_points(np.c_[r * np.cos(t), r * np.sin(t)])
        k = 3 + s % 3
        ang = np.sort(rng.uniform(0, 2 * math.pi, k)) if s % 2 else np.linspace(0, 2 * math.pi, k, endpoint=False) + 0.3
        rr = rng.uniform(1.02, 1.15, k)
        out.append((f"star{s}", P, np.c_[rr * np.cos(ang), rr * np.sin(ang)]))
    return out


class Case(NamedTuple):
    name: str
    P: Polygon
    robots: np.ndarray
    radius: float = 0.0
    obstacles: tuple = ()


CORPUS = [Case(*c) for c in _scenarios() + _outlines()] + _two_robot_scenarios() + _convex_cases()
#: cases only the registered evaluators run (the instance form is checked on the shipped cage scenarios and stars)
EXTRA = {c.name for c in CORPUS[len(_scenarios()) + len(_outlines()) :]}


#: the slowest cases (about 10 s each with their checks on a busy machine) run for the registered evaluators only
HEAVY = {"letter_g_caged", "letter_g_open"}


def _case(name: str) -> Case:
    return next(c for c in CORPUS if c.name == name)


@cache
def _reference(name: str) -> CageVerdict:
    c = _case(name)
    return verify_cage(c.P, c.robots, c.radius, obstacles=c.obstacles, evaluator=ReferenceEvaluator())


class Wrapped:
    """An evaluator given as an instance (a thin wrapper of the reference one)."""

    name = "wrapped"

    def __init__(self) -> None:
        self.inner = ReferenceEvaluator()

    def forbidden(self, scene, a, b, mode, extra=None, fixed=0):
        return self.inner.forbidden(scene, a, b, mode, extra, fixed)

    def cells(self, scene, a, b, mode, extra=None, fixed=0):
        return self.inner.cells(scene, a, b, mode, extra, fixed)


CASES = [(c.name, e) for c in CORPUS for e in sorted(EVALUATORS)] + [(c.name, "instance") for c in CORPUS if c.name not in HEAVY | EXTRA]


@pytest.mark.parametrize(("name", "evaluator"), CASES)
def test_every_evaluator_gives_the_reference_verdicts_with_checked_certificates(name: str, evaluator: str) -> None:
    c = _case(name)
    ref = _reference(name)
    if evaluator == "reference":
        v = ref
    else:
        v = verify_cage(c.P, c.robots, c.radius, obstacles=c.obstacles, evaluator=Wrapped() if evaluator == "instance" else evaluator)
        assert v.status == ref.status, (name, evaluator, v.status, ref.status)
    if v.status == CageStatus.CAPTURED:
        check = check_proof(c.P, c.robots, c.radius, v.proof, obstacles=c.obstacles)
        assert check, check.reason
    elif v.status == CageStatus.ESCAPES:
        check_escape(c.P, c.robots, c.radius, v, c.obstacles)


def test_the_corpus_holds_both_verdicts() -> None:
    """The corpus is a test of something: it has captured and escaping placements (and decides them all)."""
    statuses = {_reference(c.name).status for c in CORPUS}
    assert statuses == {CageStatus.CAPTURED, CageStatus.ESCAPES}
