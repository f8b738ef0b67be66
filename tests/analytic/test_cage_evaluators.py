"""Every slice evaluator held to one contract on one corpus (the shipped cage scenarios and random outlines):
the same verdicts as the reference evaluator, captured proofs that pass check_proof, escape paths that pass the
independent swept and hull checks.

Parametrised over :data:`analytic.cage.EVALUATORS` (each registered implementation) and over an evaluator passed
as an instance (the ``evaluator=`` keyword's other form). Today the registry holds the reference evaluator only, so
for it the comparison is with itself and the independent checks carry the test; a faster evaluator registered
there is compared verdict for verdict.
"""

from __future__ import annotations

import math
import tomllib
from functools import cache
from pathlib import Path

import numpy as np
import pytest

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


CORPUS = _scenarios() + _outlines()


#: the slowest cases (about 10 s each with their checks on a busy machine) run for the registered evaluators only
HEAVY = {"letter_g_caged", "letter_g_open"}


@cache
def _reference(name: str) -> CageVerdict:
    P, robots = next((P, R) for n, P, R in CORPUS if n == name)
    return verify_cage(P, robots, evaluator=ReferenceEvaluator())


class Wrapped:
    """An evaluator given as an instance (a thin wrapper of the reference one)."""

    name = "wrapped"

    def __init__(self) -> None:
        self.inner = ReferenceEvaluator()

    def forbidden(self, scene, a, b, mode, extra=None, fixed=0):
        return self.inner.forbidden(scene, a, b, mode, extra, fixed)

    def cells(self, scene, a, b, mode, extra=None, fixed=0):
        return self.inner.cells(scene, a, b, mode, extra, fixed)


CASES = [(n, e) for n, _, _ in CORPUS for e in sorted(EVALUATORS)] + [(n, "instance") for n, _, _ in CORPUS if n not in HEAVY]


@pytest.mark.parametrize(("name", "evaluator"), CASES)
def test_every_evaluator_gives_the_reference_verdicts_with_checked_certificates(name: str, evaluator: str) -> None:
    P, robots = next((P, R) for n, P, R in CORPUS if n == name)
    ref = _reference(name)
    if evaluator == "reference":
        v = ref
    else:
        v = verify_cage(P, robots, evaluator=Wrapped() if evaluator == "instance" else evaluator)
        assert v.status == ref.status, (name, evaluator, v.status, ref.status)
    if v.status == CageStatus.CAPTURED:
        check = check_proof(P, robots, 0.0, v.proof)
        assert check, check.reason
    elif v.status == CageStatus.ESCAPES:
        check_escape(P, robots, 0.0, v)


def test_the_corpus_holds_both_verdicts() -> None:
    """The corpus is a test of something: it has captured and escaping placements (and decides them all)."""
    statuses = {_reference(n).status for n, _, _ in CORPUS}
    assert statuses == {CageStatus.CAPTURED, CageStatus.ESCAPES}
