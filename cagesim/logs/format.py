"""The log format: topics, JSON schemas, the timeline constants and the log errors.

See :mod:`cagesim.logs` for the layout of a log.
"""

from __future__ import annotations

import math
from typing import Any

#: Format version written in the "cagesim" metadata record.
#: 3: world → object transforms at every trial's start and end, the capture region on its
#: own topic /cagesim/region; 2: /cagesim/wrench only when the wrench changes (1: every logged step)
FORMAT_VERSION = "3"
#: Time units between the end of one trial and the start of the next on the timeline.
TRIAL_GAP = 1.0
MAGIC = b"\x89MCAP0\r\n"

TOPICS = {
    "scene": "/cagesim/scene",
    "region": "/cagesim/region",
    "tf": "/cagesim/tf",
    "trial": "/cagesim/trial",
    "wrench": "/cagesim/wrench",
    "metrics": "/cagesim/metrics",
    "energy": "/cagesim/energy",
}

_NUM = {"type": "number"}
_SCHEMAS: dict[str, dict[str, Any]] = {
    TOPICS["trial"]: {
        "title": "cagesim.Trial",
        "description": "Trial start (seed, robots, prediction) and end (outcome and metrics) records",
        "type": "object",
        "properties": {"event": {"type": "string", "enum": ["start", "end"]}, "trial": {"type": "integer"}},
        "required": ["event", "trial"],
    },
    TOPICS["wrench"]: {
        "title": "cagesim.Wrench",
        "description": (
            "Wrench at the centroid (world frame) applied during the last substep of the logged step at t; "
            "written only when it differs from the previous logged step's (and at the last step before a "
            "change and at trial end): the logged steps carry it from t until the next message"
        ),
        "type": "object",
        "properties": {"trial": {"type": "integer"}, "t": _NUM, "fx": _NUM, "fy": _NUM, "torque": _NUM},
    },
    TOPICS["metrics"]: {
        "title": "cagesim.Metrics",
        "description": "Pose, deepest penetration and kinetic energy at the end of the step",
        "type": "object",
        "properties": {
            "trial": {"type": "integer"},
            "t": _NUM,
            "x": _NUM,
            "y": _NUM,
            "theta": _NUM,
            "penetration": _NUM,
            "kinetic_energy": _NUM,
        },
    },
    TOPICS["energy"]: {
        "title": "cagesim.Energy",
        "description": (
            "Mechanical energy per unit mass at the end of the logged step at t (trials under a field or an "
            "energy budget only): kinetic = |v|^2/2 + (I/m) w^2/2, potential = U(c) - U(c0) = -field . (c - c0), "
            "total = kinetic + potential, budget = the trial's E_inject (absent without a budget)"
        ),
        "type": "object",
        "properties": {
            "trial": {"type": "integer"},
            "t": _NUM,
            "kinetic": _NUM,
            "potential": _NUM,
            "total": _NUM,
            "budget": _NUM,
        },
        "required": ["trial", "t", "kinetic", "potential", "total"],
    },
}


# ---------------------------------------------------------------- strict JSON Schema
#: Draft-07 keywords (what Ajv's default class knows; any other key is an error in strict mode).
_KEYWORDS = frozenset(
    "$schema $id $ref $comment $defs definitions title description default examples readOnly writeOnly "
    "type enum const multipleOf maximum exclusiveMaximum minimum exclusiveMinimum maxLength minLength pattern "
    "format items additionalItems maxItems minItems uniqueItems contains maxProperties minProperties required "
    "properties patternProperties additionalProperties dependencies propertyNames if then else allOf anyOf "
    "oneOf not contentMediaType contentEncoding".split()
)
#: The data type a keyword applies to (strict mode wants that type declared where the keyword is).
_KEYWORD_TYPE = {
    **dict.fromkeys(("maximum", "minimum", "exclusiveMaximum", "exclusiveMinimum", "multipleOf"), "number"),
    **dict.fromkeys(("maxLength", "minLength", "pattern", "format"), "string"),
    **dict.fromkeys(("items", "additionalItems", "maxItems", "minItems", "uniqueItems", "contains"), "array"),
    **dict.fromkeys(
        ("maxProperties", "minProperties", "required", "properties", "patternProperties", "additionalProperties",
         "dependencies", "propertyNames"),
        "object",
    ),
}
_TYPES = frozenset(("null", "boolean", "object", "array", "number", "integer", "string"))


def _allows(types: tuple[str, ...], t: str) -> bool:
    return t in types or (t == "integer" and "number" in types)


def strict_schema_problems(schema: Any, path: str = "#") -> list[str]:
    """What Ajv in strict mode (``strict: true``) rejects in a JSON Schema, one line each.

    The rules of Ajv 8's strict mode that a schema (not the data) can break: an unknown
    keyword (strictSchema); a union ``type`` of more than one non-null type, a keyword
    without its type declared at its place (``items`` with no ``"type": "array"``), a branch
    type its context excludes (strictTypes); a tuple ``items`` without ``minItems`` and
    ``maxItems``/``additionalItems`` (strictTuples); a ``required`` name missing from
    ``properties`` (strictRequired). ``tools/foxglove-check`` compiles every schema of a log
    with Ajv ``strict: true`` as well; this is the same check without Node.

    Parameters
    ----------
    schema : JSON Schema (dict or bool)
    path : str
        JSON pointer of ``schema`` in the problems' text.

    Returns
    -------
    list of str
        ``"<pointer>: <problem>"``; empty when Ajv in strict mode accepts the schema.
    """
    out: list[str] = []
    _strict(schema, path, (), out)
    return out


def _strict(schema: Any, path: str, context: tuple[str, ...], out: list[str]) -> None:
    if isinstance(schema, bool):
        return
    if not isinstance(schema, dict):
        out.append(f"{path}: a schema must be an object or a boolean, not {type(schema).__name__}")
        return
    for key in schema:
        if key not in _KEYWORDS:
            out.append(f"{path}: unknown keyword {key!r} (strictSchema)")
    declared = schema.get("type")
    types: tuple[str, ...] = tuple(declared) if isinstance(declared, list) else (declared,) if isinstance(declared, str) else ()
    for t in types:
        if t not in _TYPES:
            out.append(f"{path}: unknown type {t!r}")
    if len([t for t in types if t != "null"]) > 1:
        out.append(f"{path}: union type {list(types)} (strictTypes: one type per schema, or anyOf/oneOf branches)")
    if types and context:
        for t in types:
            if not _allows(context, t):
                out.append(f"{path}: type {t!r} not allowed by its context {list(context)} (strictTypes)")
        types = tuple(t for t in context if _allows(types, t)) or types
    elif not types:
        types = context
    for key in schema:
        kt = _KEYWORD_TYPE.get(key)
        if kt is not None and not (kt in types or (kt == "number" and "integer" in types)):
            out.append(f"{path}: keyword {key!r} without \"type\": \"{kt}\" (strictTypes)")
    items = schema.get("items")
    if isinstance(items, list):
        n = len(items)
        if schema.get("minItems") != n or ("additionalItems" not in schema and schema.get("maxItems") != n):
            out.append(f"{path}: tuple items without minItems = maxItems = {n} (strictTuples)")
        for i, sub in enumerate(items):
            _strict(sub, f"{path}/items/{i}", (), out)
    elif items is not None:
        _strict(items, f"{path}/items", (), out)
    props = schema.get("properties", {})
    for name in schema.get("required", ()):
        if name not in props:
            out.append(f"{path}: required property {name!r} not in properties (strictRequired)")
    for key in ("properties", "patternProperties", "definitions", "$defs", "dependencies"):
        for name, sub in (schema.get(key) or {}).items():
            if key != "dependencies" or isinstance(sub, (dict, bool)):
                _strict(sub, f"{path}/{key}/{name}", (), out)
    for key in ("additionalProperties", "additionalItems", "contains", "propertyNames"):
        if key in schema:
            _strict(schema[key], f"{path}/{key}", (), out)
    for key in ("allOf", "anyOf", "oneOf"):
        for i, sub in enumerate(schema.get(key, ())):
            _strict(sub, f"{path}/{key}/{i}", types, out)
    for key in ("not", "if", "then", "else"):
        if key in schema:
            _strict(schema[key], f"{path}/{key}", types, out)


class LogError(ValueError):
    """A log cannot be read (the message says why)."""


class NotMcapError(LogError):
    """The input is not an MCAP file (bad magic)."""


class CorruptLogError(LogError):
    """A log whose bytes were altered, not cut short: a CRC fails, or a record cannot be decoded.

    Attributes
    ----------
    offset, end : int
        The bytes ``[offset, end)`` of the file that hold the alteration (a chunk, an
        attachment, the footer, ...; the whole data section when no smaller part can be named).
    kind : str
        ``"CRC mismatch"``, ``"bad record"`` or ``"bad magic"``.
    """

    def __init__(self, path: str, offset: int, end: int, kind: str, what: str) -> None:
        self.path, self.offset, self.end, self.kind = path, int(offset), int(end), kind
        super().__init__(f"{path}: corrupt ({kind}) at byte {offset}: {what}")


class EmptyLogError(LogError):
    """The file holds no MCAP records (empty, or only the magic): nothing to review."""


def _num(v: float) -> str:
    """A float as exact JSON (``repr``), ``null`` when not finite."""
    return repr(float(v)) if math.isfinite(v) else "null"
