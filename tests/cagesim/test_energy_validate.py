"""``validate(theory="energy")``: the energy campaign through the public ``validate``, the same
trials as ``validate_energy``, its figures in the common report's theory section."""

from __future__ import annotations

from pathlib import Path

import pytest

from cagesim import validate
from cagesim.scenario import Scenario, ScenarioError
from cagesim.validation.campaign import choose_theory
from cagesim.validation.energy_campaign import validate_energy
from cagesim.validation.tasks import CampaignSettings
from cagesim.validation.theory import THEORY_CHOICES, Theory

REPO = Path(__file__).resolve().parents[2]
RECT = REPO / "scenarios" / "energy" / "rectangle_two_fingers.toml"


def test_validate_runs_the_energy_theory_with_the_trials_of_validate_energy(tmp_path: Path) -> None:
    assert "energy" in THEORY_CHOICES
    rep = validate(RECT, theory="energy", trials=1, max_time=0.5, seed=4, shaker="random", log=tmp_path / "v.mcap", report_dir=tmp_path / "out")
    ref = validate_energy(RECT, trials=1, max_time=0.5, seed=4, shakers=("random",))
    assert rep.info.theory == "energy" and rep.info.shaker == "random"
    sec = rep.theory_section
    assert sec is not None
    assert sec["escapes_below"] == ref.escapes_below == 0
    assert sec["lower"] == pytest.approx(ref.lower) and sec["upper"] == pytest.approx(ref.upper)
    assert sec["power"]["rates_above"] == ref.power["rates_above"]
    assert [lv["shaking_escapes"] for lv in sec["levels"]] == [lv.shaking_escapes for lv in ref.levels]
    # every level of the campaign is a sample point; every trial ran (1 shaking + 1 replay per level)
    assert rep.points == len(ref.levels) and rep.trials_run == len(ref.trials) == 2 * len(ref.levels)
    assert (tmp_path / "out" / "report.json").exists() and (tmp_path / "v.mcap").exists()
    # the energy report, as validate_energy writes it: in the report folder and in the log (review reads it)
    import json

    from cagesim.validation.review import review_log

    energy = json.loads((tmp_path / "out" / "energy_report.json").read_text(encoding="utf-8"))
    assert energy == {k: v for k, v in ref.to_dict().items() if k not in ("analytic_seconds", "physics_seconds", "backend")}
    logged = next(s for s in review_log(tmp_path / "v.mcap").sections if s.title == "energy campaign")
    assert logged.json["matches_logged"] is True


def test_a_scenario_may_ask_for_the_energy_theory(tmp_path: Path) -> None:
    path = tmp_path / "rect.toml"
    path.write_text(RECT.read_text(encoding="utf-8") + '\n[validation]\ntheory = "energy"\n', encoding="utf-8")
    sc = Scenario.load(path)
    settings = CampaignSettings.from_scenario(sc)
    assert settings.theory == "energy"
    assert choose_theory(sc, settings)[0] is Theory.ENERGY


def test_an_unknown_theory_is_still_refused() -> None:
    with pytest.raises(ScenarioError, match="unknown theory"):
        validate(Scenario.load(RECT), theory="nope", trials=1)
