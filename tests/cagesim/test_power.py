"""Power arithmetic against hand-computed cases; Wilson intervals against known values."""

from __future__ import annotations

import math

import pytest

from cagesim.validation.power import escape_time_summary, power_statement, wilson
from cagesim.validation.report import margin_band


def test_wilson_known_values() -> None:
    # 8 of 10: the Wilson 95 % interval is (0.4902, 0.9433) (e.g. Agresti & Coull's tables)
    lo, hi = wilson(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    lo, hi = wilson(0, 5)
    assert lo == 0.0 and hi == pytest.approx(0.4345, abs=1e-4)
    lo, hi = wilson(5, 5)
    assert hi == 1.0 and lo == pytest.approx(0.5655, abs=1e-4)
    assert wilson(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError):
        wilson(3, 2)


def test_power_statement_by_hand() -> None:
    # captured margins (fractions of D): 0.002, 0.006, 0.008, 0.03 (the last is beyond delta)
    # delta = 1 %: distances to the true boundary 0.008 (band 0.5-1%), 0.004 (<0.5%), 0.002 (<0.5%)
    low = {"<0.5%": 0.5, "0.5-1%": 0.8, "1-2%": 0.9}
    s = power_statement(0.01, [0.002, 0.006, 0.008, 0.03], low, margin_band)
    assert s.samples == 3
    # by hand: 1 - (1 - 0.8) * (1 - 0.5) * (1 - 0.5) = 1 - 0.2 * 0.25 = 0.95
    assert s.probability == pytest.approx(0.95)
    assert s.per_band == {"0.5-1%": (1, 0.8), "<0.5%": (2, 0.5)}
    assert "0.95" in s.sentence and "3 captured samples" in s.sentence and "assuming" in s.sentence
    # a band with no measurement counts as 0
    s = power_statement(0.02, [0.001], {}, margin_band)
    assert s.samples == 1 and s.probability == 0.0
    s = power_statement(0.01, [0.05, math.inf], low, margin_band)
    assert s.samples == 0 and s.probability == 0.0 and "could not" in s.sentence


def test_escape_time_summary() -> None:
    d = escape_time_summary([0.5, 1.0, 1.5, 2.9], 3.0)
    assert d["count"] == 4 and d["median"] == 1.0 and d["max"] == 2.9
    assert sum(d["histogram"]) == 4 and d["histogram"][1] == 1 and d["histogram"][9] == 1
    assert escape_time_summary([], 3.0)["count"] == 0
