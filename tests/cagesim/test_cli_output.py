"""Issue 20, part 5: output a user reads.

Each failed before its fix: the energy table cut its numbers at 80 columns ("0.1893…");
``review`` of an energy log printed the prediction as a raw Python dict; ``validate --resume
--json`` said nothing about what was recovered; scripts in scenarios/ and benchmarks/ imported
the CLI's private modules. Also the bar's ETA (rich's 30 s speed window read "ETA 0:00:01"
after seven minutes at 2/9 tiles).
"""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest
from rich.console import Console

from cagesim.cli import console as console_module
from cagesim.cli.main import main
from cagesim.scenario import Scenario, scenarios_dir, shipped_scenario

REPO = Path(__file__).resolve().parents[2]
RECT = str(REPO / "scenarios" / "energy" / "rectangle_two_fingers.toml")


@pytest.mark.parametrize("width", [40, 60, 80])
def test_the_energy_table_never_cuts_a_number(width: int, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    argv = ["energy", RECT, "--no-png", "--budget", "300"]
    assert main([*argv, "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    monkeypatch.setattr(console_module.console, "width", width)
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "…" not in out
    for key in ("lower", "upper"):
        assert f"{res[key]:.6g}" in out, (key, out)


def test_a_number_column_keeps_its_width_in_a_narrow_table() -> None:
    narrow = Console(width=30, record=True, file=open("/dev/null", "w"), soft_wrap=False)  # noqa: SIM115
    t = console_module.table("t", ["name", "a long value", "another value"], [["x", 0.189301234, "1234567.5"], ["y", 12, "-0.5"]])
    narrow.print(t, crop=False)
    text = narrow.export_text()
    assert "0.1893" in text and "1234567.5" in text and "…" not in text


def test_review_renders_an_energy_prediction(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from cagesim.cli.commands.review import describe_prediction
    from cagesim.logs.writer import LogWriter

    pred = {
        "kind": "escape_energy", "status": "bounded", "lower": 0.1833261331865943, "upper": 0.19879407607718558,
        "saddle": [0.48170972272455603, 0.9766115760771856, -0.7853981633974483], "path_poses": 89,
        "field": [0.0, -1.0], "robots": [[0.48, 0.43], [-0.48, 0.43]], "radius": 0.031240999679690153, "tolerance": 0.01,
    }
    log = tmp_path / "energy.mcap"
    with LogWriter(log, scenario=Scenario.load(RECT), prediction=pred):
        pass
    assert main(["review", str(log)]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "{'kind'" not in out and "'status'" not in out
    assert "prediction: escape energy bounded: in [0.183326, 0.198794] per unit mass under field (0, -1)" in out
    assert "saddle at (0.4817, 0.9766, -0.7854)" in out
    assert describe_prediction({"kind": "escape_energy", "status": "infinite", "lower": None, "upper": None}).startswith(
        "escape energy infinite: in [∞, ∞]"
    )


def test_validate_resume_json_says_what_was_recovered(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from cagesim.validation.log import read_validation
    from cagesim.validation.run import validate
    from tests.cagesim.test_validate import CAMPAIGN, QUAD

    scen = tmp_path / "quad.toml"
    scen.write_text(QUAD)
    log = tmp_path / "v.mcap"
    seen: list[int] = []

    def interrupt(record: object) -> None:
        seen.append(1)
        if len(seen) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        validate(scen, log=log, on_result=interrupt, **CAMPAIGN)
    assert len(read_validation(log).trials) == 5
    assert main(["validate", str(scen), "--log", str(log), "--resume", "--workers", "1", "--report", str(tmp_path / "r"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    r = out["resume"]
    assert r["log"] == str(log) and r["recovered_trials"] == 5
    assert r["ran_trials"] + 5 == out["report"]["trials_run"] == r["planned_trials"]
    assert any("5 of" in n and "recovered" in n for n in r["notes"])
    assert "--samples 36" in r["options_from_log"]


def test_the_eta_comes_from_the_average_rate() -> None:
    """Two tiles finishing a moment apart after 7 minutes: rich's windowed speed said ETA 0:00:01."""
    from rich.progress import Progress

    clock = [0.0]
    bar = Progress(*console_module._columns(), get_time=lambda: clock[0], disable=True)
    task = bar.add_task("tiles", total=9, info="")
    bar.start_task(task)
    clock[0] = 419.0
    bar.update(task, completed=1)
    clock[0] = 420.0
    bar.update(task, completed=2)
    clock[0] = 421.0
    eta = [c for c in console_module._columns() if isinstance(c, console_module.AverageRemainingColumn)][0]
    h, m, s = (int(x) for x in eta.render(bar.tasks[0]).plain.split(":"))
    assert abs((h * 3600 + m * 60 + s) - 421.0 * 7 / 2) <= 2  # elapsed · remaining / done ≈ 24.5 min, not 1 s


def test_scripts_do_not_import_the_cli() -> None:
    """scenarios/ and benchmarks/ scripts use the library (cagesim.scenario.scenarios_dir, …), never cagesim.cli."""
    offenders = []
    for path in sorted([*(REPO / "scenarios").rglob("*.py"), *(REPO / "benchmarks").rglob("*.py")]):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            offenders += [f"{path.relative_to(REPO)}:{node.lineno} imports {n}" for n in names if n == "cagesim.cli" or n.startswith("cagesim.cli.")]
    assert not offenders, offenders


def test_shipped_scenarios_have_a_library_level_place() -> None:
    import cagesim

    assert cagesim.scenarios_dir() == scenarios_dir() == REPO / "scenarios"
    assert shipped_scenario("cage/tee_open") == REPO / "scenarios" / "cage" / "tee_open.toml"
    with pytest.raises(ValueError, match="no shipped scenario 'nope'"):
        shipped_scenario("nope")
