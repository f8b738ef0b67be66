"""The logs as Foxglove reads them: tools/foxglove-check (Node: @mcap/core, @mcap/support,
@mcap/nodejs, @foxglove/schemas, protobufjs, ajv) opens demo, simulate and validate logs
with McapIndexedReader, decodes every protobuf message from the embedded descriptors and
validates it against the official Foxglove JSON Schema, validates every JSON message
against its channel's schema, re-reads the file with McapStreamReader (CRCs validated),
checks that every entity's frame is reachable from ``world`` at its time and that entities
sent once survive a seek. Install once with ``npm ci`` in tools/foxglove-check (``.ci/run``
does). Issue 10: before the fix the polygon had no ``world → object`` transform in
validation and ``--log-every 0`` logs, the region vanished after a seek and the
``/validation/*`` schemas were ``{"type": "object"}``. Issue 20: Ajv runs in strict mode, and
the logs checked are the demo log, an Erickson campaign, a non-convex (verify_cage) campaign,
an energy campaign and a campaign stopped by SIGINT (before the fix every validation log
failed: ``phi`` / ``psi`` on ``/validation/point`` had the union type
``["number", "string", "null"]``).
"""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cagesim.cli.main import main
from cagesim.cli.paths import SCENARIOS

REPO = Path(__file__).resolve().parents[2]
TOOL = REPO / "tools" / "foxglove-check"
NODE = shutil.which("node")

pytestmark = [
    pytest.mark.skipif(NODE is None, reason="node is not installed (the Foxglove reader check needs node >= 18)"),
]


def _require_modules() -> None:
    if not (TOOL / "node_modules" / "@mcap" / "core").is_dir():
        pytest.fail(f"the Node check is not installed: run `npm ci` in {TOOL} (.ci/run does)")


def run_check(*paths: Path) -> tuple[int, list[dict]]:
    _require_modules()
    proc = subprocess.run([NODE, str(TOOL / "check.mjs"), *map(str, paths)], capture_output=True, text=True, timeout=300)
    assert proc.returncode in (0, 1), proc.stderr
    return proc.returncode, json.loads(proc.stdout)


SMALL = """name = "nine-gon small"
[polygon]
vertices = [[1.12, 0], [0.811464, 0.629817], [0.200321, 1.014352], [-0.575704, 0.822607], [-1.052456, 0.34202],
            [-1.006032, -0.30929], [-0.5712, -0.883346], [0.209432, -0.961995], [0.866549, -0.649215]]
[robots]
radius = 0
a = [-1.029244, 0.016365]
b = [0.5379905, -0.805605]
[sampling]
bounds = [-0.6857, -0.1100, 1.2300, 1.2807]
samples = 10
[validation]
max_time = 2.0
resolution = 64
"""


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("fox")
    scn = d / "small.toml"
    scn.write_text(SMALL)
    out = {}
    nine = str(SCENARIOS / "ninegon.toml")
    for name, extra in (("simulate", []), ("simulate_summary", ["--log-every", "0"])):
        out[name] = d / f"{name}.mcap"
        args = ["simulate", nine, "--c", "0.57,1.16", "--trials", "3", "--max-time", "1", "--log", str(out[name]), *extra]
        assert main([*args, "--json"]) == 0
    out["validate"] = d / "validate.mcap"  # Erickson's theory (a convex part)
    assert main(["validate", str(scn), "--samples", "10", "--trials", "1", "--workers", "1", "--log", str(out["validate"]),
                 "--report", str(d / "report"), "--json"]) == 0
    out["validate_cage"] = d / "validate_cage.mcap"  # verify_cage (a non-convex part, four robots)
    assert main(["validate", str(SCENARIOS / "cage" / "l_bracket_caged.toml"), "--samples", "6", "--trials", "1", "--seed", "3",
                 "--max-time", "1", "--workers", "1", "--log", str(out["validate_cage"]), "--report", str(d / "report_cage"),
                 "--json"]) == 0
    from cagesim.validation.energy_campaign import validate_energy

    out["energy"] = d / "energy.mcap"
    validate_energy(SCENARIOS / "energy" / "rectangle_two_fingers.toml", log=out["energy"], trials=1, levels=((1.0,), (1.0,)),
                    shakers=("random",), max_time=1.0)
    out["sigint"] = _campaign_stopped_by_sigint(scn, d / "sigint.mcap")
    from cagesim.cli.commands.demo import run_demo

    demo = run_demo(d / "demo", scenario=scn)
    out["demo"] = Path(demo["files"]["validation_log"])
    return out


def _campaign_stopped_by_sigint(scenario: Path, log: Path) -> Path:
    """``cagesim validate`` in a subprocess, sent SIGINT once its first trials are on disk."""
    cmd = [sys.executable, "-m", "cagesim", "validate", str(scenario), "--samples", "10", "--trials", "8", "--workers", "1",
           "--log", str(log), "--report", str(log.with_suffix(""))]
    proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    start = time.monotonic()
    while time.monotonic() - start < 120 and proc.poll() is None and not (log.exists() and log.stat().st_size > 20_000):
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    from cagesim.validation.log import read_validation

    back = read_validation(log)
    assert back.report is None and back.trials, "the campaign should have stopped part-way"
    return log


def test_every_log_reads_in_the_foxglove_stack(logs: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    capsys.readouterr()
    rc, results = run_check(*logs.values())
    for r in results:
        assert r["errors"] == [], (r["file"], r["errors"])
        assert r["messages"] == r["streamed"] == r["protobuf"] + r["json"]
        assert r["entities"] > 0 and r["transforms"] >= 2 * r["trials"] > 0
        if not r["file"].endswith(("energy.mcap", "validate_cage.mcap")):
            assert "/cagesim/region" in r["topics"], r["file"]  # the capture region, validation logs too
        if "validat" in r["file"] or "demo" in r["file"] or "sigint" in r["file"]:
            assert r["topics"]["/validation/point"] > 0, r["file"]  # the topic strict Ajv refused before
    assert rc == 0
    from cagesim.validation.log import read_validation

    theories = {name: str(read_validation(path).info.theory) for name, path in logs.items() if name.startswith("validate")}
    assert theories == {"validate": "erickson", "validate_cage": "verify_cage"}


def test_the_demo_log_of_the_quick_start_reads_too() -> None:
    demo = Path(__file__).resolve().parents[2] / "logs" / "demo.mcap"
    if not demo.exists():
        pytest.skip("logs/demo.mcap not written (README's first quick-start command writes it)")
    from cagesim.logs.format import FORMAT_VERSION
    from cagesim.logs.reader import read_log

    written = read_log(demo).run.metadata.get("cagesim", {}).get("format")
    if written != FORMAT_VERSION:
        pytest.skip(f"logs/demo.mcap is log format {written}, this cagesim writes {FORMAT_VERSION}: run `cagesim demo` again")
    rc, (r,) = run_check(demo)
    assert r["errors"] == [] and rc == 0


def test_the_check_catches_what_foxglove_would_not_draw(tmp_path: Path) -> None:
    """A hand-made log with the old faults: a polygon in frame object with no transform, a
    region sent once on the scene topic, a JSON schema with no fields, a bad JSON message."""
    from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
    from google.protobuf.duration_pb2 import Duration
    from google.protobuf.timestamp_pb2 import Timestamp
    from mcap.writer import Writer
    from mcap_protobuf.schema import build_file_descriptor_set

    path = tmp_path / "bad.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        sid = w.register_schema("foxglove.SceneUpdate", "protobuf", build_file_descriptor_set(SceneUpdate).SerializeToString())
        scene = w.register_channel("/cagesim/scene", "protobuf", sid)
        jid = w.register_schema("trial", "jsonschema", b'{"type": "object"}')
        trial = w.register_channel("/cagesim/trial", "json", jid)
        kid = w.register_schema("k", "jsonschema", b'{"type": "object", "properties": {"k": {"type": "integer"}}}')
        k = w.register_channel("/k", "json", kid)

        def ent(i: str, frame: str) -> SceneEntity:
            return SceneEntity(id=i, frame_id=frame, lifetime=Duration(), timestamp=Timestamp())

        w.add_message(scene, 0, SceneUpdate(entities=[ent("polygon", "object"), ent("capture_region", "world")]).SerializeToString(), 0)
        w.add_message(trial, 0, b'{"event": "start", "trial": 0}', 0)
        w.add_message(scene, 2_000_000_000, SceneUpdate(entities=[ent("polygon", "object")]).SerializeToString(), 2_000_000_000)
        w.add_message(trial, 2_000_000_000, b'{"event": "start", "trial": 1}', 2_000_000_000)
        w.add_message(k, 3, b'{"k": "not an integer"}', 3)
        w.finish()
    rc, (r,) = run_check(path)
    text = "\n".join(r["errors"])
    assert rc == 1
    assert "frame object not reachable from world" in text
    assert "capture_region on /cagesim/scene is gone after a seek" in text
    assert "/cagesim/trial: JSON Schema" in text and "describes no fields" in text
    assert "/k at t=" in text and "does not match its schema" in text
