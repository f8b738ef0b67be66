"""Campaign side of issue 11: the sampling design in a plan, stress trials, the shaker in the tasks, the power section."""

from __future__ import annotations

import numpy as np
import pytest

from cagesim.cli.paths import default_scenario
from cagesim.physics.shakers_theory_free import DEFAULT_SHAKER, STRONGEST_SHAKER
from cagesim.scenario import Scenario
from cagesim.validation.campaign import STRESS_MARGIN, CampaignSettings, plan_campaign
from cagesim.validation.report import TrialKind, TrialRecord, summarize


@pytest.fixture(scope="module")
def plan():
    return plan_campaign(Scenario.load(default_scenario()), CampaignSettings(samples=80, trials=1, seed=3, max_time=1.0, stress=True))


def test_band_shares_of_a_plan(plan) -> None:
    info = plan.info
    D = info.diameter
    assert info.sampling is not None and info.sampling["uniform"] == 24 and sum(info.sampling["band_counts"]) == 56
    margins = np.array([p.margin for p in plan.points]) / D
    # >= 50 % of all samples drawn (skipped ones count against it) lie within 5 % D of the boundary
    assert (margins < 0.05).sum() >= 0.5 * info.samples
    # band samples are never skipped: every skipped sample is from the uniform stage
    assert info.skipped_polygon + info.skipped_robot <= info.sampling["uniform"]
    assert sum(p.index >= info.sampling["uniform"] for p in plan.points) == 56
    assert any(p.captured for p in plan.points) and any(not p.captured for p in plan.points)
    assert "declared" in info.sampling_sentence()


def test_tasks_use_the_campaign_shaker_and_stress(plan) -> None:
    D = plan.info.diameter
    rnd = [t for t in plan.tasks if t.kind == TrialKind.RANDOM.value]
    assert rnd and all(t.shaker == DEFAULT_SHAKER and t.max_time == 1.0 for t in rnd)
    stress = [t for t in plan.tasks if t.kind == TrialKind.STRESS.value]
    near = {p.index for p in plan.points if p.captured and p.margin < STRESS_MARGIN * D}
    assert near and {t.point for t in stress} == near
    assert all(t.shaker == STRONGEST_SHAKER and t.max_time == 2.0 and t.captured for t in stress)
    assert plan.info.stress == {"margin": STRESS_MARGIN, "trials": 1, "max_time": 2.0, "shaker": STRONGEST_SHAKER}
    again = plan_campaign(Scenario.load(default_scenario()), CampaignSettings(samples=80, trials=1, seed=3, max_time=1.0, stress=True))
    assert again.points == plan.points and [t.seed for t in again.tasks] == [t.seed for t in plan.tasks]


def test_power_section_counts_theory_free_trials_only(plan) -> None:
    # fake outcomes: every random trial on an uncaptured point escapes at t = 0.5 iff its index is even
    records = []
    by_id = {p.index: p for p in plan.points}
    for t in plan.tasks:
        esc = t.kind == TrialKind.CERTIFICATE.value or (not by_id[t.point].captured and t.kind == TrialKind.RANDOM.value and t.point % 2 == 0)
        result = {"outcome": "escaped" if esc else "caged", "escape_time": 0.5 if esc else None, "theta_min": 0.0, "theta_max": 0.0}
        records.append(TrialRecord(t.trial_id, t.point, t.kind, t.repeat, t.seed, 0.0, result))
    rep = summarize(plan.info, plan.points, records)
    pw = rep.power
    unc = [p for p in plan.points if not p.captured]
    assert sum(r["total"] for r in pw["discovery"].values()) == len(unc)
    assert sum(r["found"] for r in pw["discovery"].values()) == sum(p.index % 2 == 0 for p in unc)
    for b, r in pw["discovery"].items():
        assert r["low"] <= (r["rate"] or 0) <= r["high"]
        assert r["total"] == rep.discovery["random"]["by_band"][b].total
    assert pw["escape_times"]["count"] == sum(p.index % 2 == 0 for p in unc) and pw["escape_times"]["median"] == 0.5
    assert sum(pw["captured_by_band"].values()) == sum(p.captured for p in plan.points if p.margin / plan.info.diameter < 1)
    assert [s["delta"] for s in pw["statements"]] == [0.005, 0.01, 0.02]
    assert rep.contradictions == ()
