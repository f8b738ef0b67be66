"""The clearance theory (issue 18, item 6) and the power statements every report now carries
(issue 21, item 3): the quality numbers checked in physics through the common pipeline."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cagesim.validation.backends import PoolBackend
from cagesim.validation.clearance import GROWN_DELTA, ClearanceLabel, clearance_analysis
from cagesim.validation.power import implication, ranks, spearman, wilson
from cagesim.validation.run import validate

REPO = Path(__file__).resolve().parents[2]
TEE = REPO / "scenarios" / "cage" / "tee_caged.toml"
SMALL = dict(samples=5, trials=1, seed=3, max_time=1.0, theory="clearance")


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):  # noqa: ANN001, ANN201
    out = tmp_path_factory.mktemp("clearance")
    rep = validate(TEE, log=out / "serial.mcap", label_cache=out / "cache", **SMALL)
    return rep, out


def test_ranks_and_spearman_by_hand() -> None:
    assert ranks([3.0, 1.0, 2.0, 1.0]) == [4.0, 1.5, 3.0, 1.5]
    x, y = [1, 2, 3, 4, 5, 6], [2, 1, 4, 3, 6, 5]
    rx, ry = np.array(ranks(x)), np.array(ranks(y))
    rho, lo, hi = spearman(x, y)
    assert rho == pytest.approx(float(np.corrcoef(rx, ry)[0, 1]))
    assert rho == pytest.approx(1 - 6 * 6 / (6 * 35))  # 1 - 6 Σd² / (n (n² - 1)), Σd² = 6
    se = 1.06 / math.sqrt(3)
    assert lo == pytest.approx(math.tanh(math.atanh(rho) - 1.959963984540054 * se)) and lo < rho < hi
    assert spearman([1, 2, 3, 4], [4, 3, 2, 1])[0] == -1.0
    assert all(math.isnan(v) for v in spearman([1, 1, 1, 1], [1, 2, 3, 4]))
    assert all(math.isnan(v) for v in spearman([1, 2], [1, 2]))


def test_implication_is_the_wilson_lower_bound() -> None:
    text = implication("margin ≥ 1 % D", 45, 50)
    lo, _ = wilson(45, 50)
    assert text.startswith("A wrong capture verdict at margin ≥ 1 % D would have been seen with probability ≥ ")
    assert f"{math.floor(lo * 100) / 100:.2f}" in text
    assert "nothing can be said" in implication("margin ≥ 5 % D", 0, 0)


def test_a_clearance_campaign_labels_shakes_and_replays_grown(campaign) -> None:  # noqa: ANN001
    rep, _ = campaign
    sec = rep.theory_section
    assert rep.info.theory == "clearance" and sec["placements"] == rep.points
    rows = sec["rows"]
    assert len(rows) == rep.points and all(r["shake"] == 1 for r in rows)  # the same shaking for every placement
    # every escaping placement got one replay of its widest path with the robots grown by lower·(1 − δ)
    escaping = [r for r in rows if r["status"] == "escapes"]
    assert sec["replay"]["run"] == len(escaping) and sec["replay"]["escaped"] == len(escaping) and sec["replay"]["failed"] == []
    assert 0 < GROWN_DELTA < 1
    # caged placements are the captured samples of the common report: none escaped
    assert rep.captured_points == sec["status_counts"]["caged"] and rep.contradictions == ()
    assert set(sec["by_band"]) >= {"caged", "narrow"} and "implications" in rep.power


def test_grown_replays_use_the_grown_radius(campaign) -> None:  # noqa: ANN001
    from cagesim.logs.reader import read_log

    rep, out = campaign
    data = read_log(out / "serial.mcap")
    radius = rep.info.radius
    grown = [t for t in data.trials if t.start.get("kind") == "certificate"]
    assert grown and all(t.start["radius"] >= radius for t in grown)
    lowers = sorted(r["clearance"] * rep.info.diameter for r in rep.theory_section["rows"] if r["status"] == "escapes")
    got = sorted(t.start["radius"] - radius for t in grown)
    assert got == pytest.approx([v * (1 - GROWN_DELTA) for v in lowers], abs=1e-12)


def test_labels_come_from_the_cache_and_a_pool_gives_the_same_bytes(campaign, tmp_path: Path) -> None:  # noqa: ANN001
    rep, out = campaign
    files = sorted((out / "cache").glob("*.json"))
    assert len(files) == rep.points
    label = ClearanceLabel.from_dict(__import__("json").loads(files[0].read_text()))
    assert ClearanceLabel.from_dict(label.to_dict()) == label
    with PoolBackend(2) as pool:
        again = validate(TEE, log=tmp_path / "pool.mcap", label_cache=out / "cache", backend=pool, **SMALL)
    assert again == rep and again.theory_section == rep.theory_section
    assert (tmp_path / "pool.mcap").read_bytes() == (out / "serial.mcap").read_bytes()


def test_the_analysis_pools_rows_and_bands_by_clearance() -> None:
    def row(status: str, clearance: float | None, escaped: int, n: int = 4) -> dict:
        return {"scenario": "s", "point": 0, "status": status, "clearance": clearance, "clearance_upper": None, "energy_status": "",
                "energy": None, "shake": n, "shake_escaped": escaped, "gravity": 0, "gravity_escaped": 0, "replay": None}

    rows = [row("caged", None, 0), row("caged", None, 0), row("escapes", 0.001, 1), row("escapes", 0.003, 1), row("escapes", 0.03, 3), row("escapes", 0.08, 4)]
    a = clearance_analysis(rows)
    assert a["clearance"]["n"] == 6 and a["clearance"]["spearman"] > 0.9
    assert a["by_band"]["caged"]["trials"] == 8 and a["by_band"]["caged"]["escaped"] == 0
    assert a["by_band"]["0-0.5%"]["escaped"] == 2 and a["by_band"][">=5%"]["rate"] == 1.0
    assert a["clearance_escaping"]["n"] == 4 and "energy" not in a


def test_the_cli_runs_the_clearance_theory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from cagesim.cli.main import main

    argv = ["validate", str(TEE), "--theory", "clearance", "--samples", "3", "--trials", "1", "--max-time", "0.5", "--workers", "1",
            "--log", str(tmp_path / "c.mcap"), "--report", str(tmp_path / "rep"), "--label-cache", str(tmp_path / "cache"), "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["report"]["info"]["theory"] == "clearance" and "rows" in out["report"]["theory_section"]
