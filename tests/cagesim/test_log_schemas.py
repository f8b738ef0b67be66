"""Every JSON Schema a log declares passes strict JSON-Schema validation (issue 20 §3).

Ajv in strict mode (``strict: true``) refuses to compile a schema with a union type such as
``"type": ["number", "string", "null"]`` (``phi`` / ``psi`` on ``/validation/point`` before the
fix): a strict reader then rejects every message of the topic. Checked two ways: with
:func:`cagesim.logs.format.strict_schema_problems` (Python, always) and by compiling every
schema with tools/foxglove-check's Ajv in strict mode (when node is installed); both must
also reject each known defect, so the check can fail. :class:`~cagesim.logs.LogWriter`
refuses a non-strict schema when a topic is registered.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

import cagesim.validation.schemas as validation_schemas
from cagesim.logs import LogError, LogWriter
from cagesim.logs.format import _SCHEMAS, strict_schema_problems
from cagesim.validation.energy_campaign import REPORT_SCHEMA as ENERGY_REPORT_SCHEMA

TOOL = Path(__file__).resolve().parents[2] / "tools" / "foxglove-check"
NODE = shutil.which("node")

#: Every JSON Schema a log declares: the /validation/* topics, the energy report, the trial topics.
SCHEMAS: dict[str, Any] = {
    **{name: getattr(validation_schemas, name) for name in validation_schemas.__all__},
    "energy REPORT_SCHEMA": ENERGY_REPORT_SCHEMA,
    **{f"format {topic}": spec for topic, spec in _SCHEMAS.items()},
}

#: The defects a strict reader refuses, each with a word of the Python check's message.
DEFECTS: dict[str, tuple[dict[str, Any], str]] = {
    "old phi (union type)": (
        {"type": "object", "properties": {"phi": {"type": ["number", "string", "null"]}}},
        "union type",
    ),
    "keyword without its type": ({"properties": {"a": {"type": "number"}}}, "without"),
    "unknown keyword": ({"type": "object", "propertys": {}}, "unknown keyword"),
    "required not in properties": ({"type": "object", "properties": {"a": {"type": "number"}}, "required": ["b"]}, "strictRequired"),
    "tuple without bounds": ({"type": "array", "items": [{"type": "number"}, {"type": "number"}]}, "strictTuples"),
    "nested union": (
        {"type": "object", "properties": {"x": {"type": "array", "items": {"type": ["integer", "string"]}}}},
        "union type",
    ),
}


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_every_log_schema_is_strict(name: str) -> None:
    assert strict_schema_problems(SCHEMAS[name]) == [], name


@pytest.mark.parametrize("name", sorted(DEFECTS))
def test_the_strict_check_catches_each_defect(name: str) -> None:
    spec, word = DEFECTS[name]
    problems = strict_schema_problems(spec)
    assert len(problems) == 1 and word in problems[0], problems


def test_nullable_single_types_and_explicit_branches_are_strict() -> None:
    """What the fix uses: ``[T, "null"]`` (Ajv allows it) and ``anyOf`` branches of one type each."""
    assert strict_schema_problems({"type": ["number", "null"]}) == []
    assert strict_schema_problems({"anyOf": [{"type": "number"}, {"type": "string", "enum": ["-inf", "inf"]}, {"type": "null"}]}) == []
    assert strict_schema_problems({"type": ["array", "null"], "items": {"type": "number"}}) == []


def test_the_writer_refuses_a_non_strict_schema(tmp_path: Path) -> None:
    bad, _ = DEFECTS["old phi (union type)"]
    with LogWriter(tmp_path / "x.mcap") as w:
        with pytest.raises(LogError, match=r"JSON Schema of /validation/point is not strict: #/properties/phi: union type"):
            w.write_json("/validation/point", {"phi": "-inf"}, 0, schema=bad)
        w.write_json("/validation/point", {"phi": "-inf"}, 0, schema=validation_schemas.POINT_SCHEMA)


def test_a_sample_point_message_still_matches(tmp_path: Path) -> None:
    """The messages are unchanged: numbers, "-inf"/"inf" and null for phi/psi all validate."""
    jsonschema = pytest.importorskip("jsonschema")
    spec = validation_schemas.POINT_SCHEMA
    for phi, psi in ((-0.3, 0.4), ("-inf", "inf"), (None, None)):
        jsonschema.validate({"index": 0, "c": [0.0, 1.0], "captured": True, "phi": phi, "psi": psi}, spec)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"index": 0, "c": [0.0, 1.0], "captured": True, "phi": "minus infinity"}, spec)


@pytest.mark.skipif(NODE is None, reason="node is not installed (the Ajv check needs node >= 18)")
def test_ajv_in_strict_mode_agrees(tmp_path: Path) -> None:
    """Ajv ``strict: true`` (tools/foxglove-check --schemas) compiles every log schema and
    refuses every defect, so the Python check and the Node reader say the same."""
    if not (TOOL / "node_modules" / "ajv").is_dir():
        pytest.fail(f"the Node check is not installed: run `npm ci` in {TOOL} (.ci/run does)")
    specs = {**{f"ok {k}": v for k, v in SCHEMAS.items()}, **{f"bad {k}": v for k, (v, _) in DEFECTS.items()}}
    path = tmp_path / "schemas.json"
    path.write_text(json.dumps(specs))
    proc = subprocess.run([NODE, str(TOOL / "check.mjs"), "--schemas", str(path)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stderr  # the defects fail
    result = {r["name"]: r["error"] for r in json.loads(proc.stdout)}
    assert {k: v for k, v in result.items() if k.startswith("ok ") and v is not None} == {}
    assert [k for k, v in result.items() if k.startswith("bad ") and v is None] == []
    assert "union type" in result["bad old phi (union type)"]
