"""JSON Schemas of the ``/validation/*`` topics (what Foxglove's message-path and plot
pickers offer; checked against every logged message by ``tools/foxglove-check``).

Each describes the fields the writers emit (:meth:`CampaignInfo.to_dict`,
:meth:`SamplePoint.to_dict`, :meth:`TrialRecord.to_dict`, :meth:`ValidationReport.to_dict`);
extra fields are allowed, so a schema never rejects a newer record.
"""

from __future__ import annotations

from typing import Any

__all__ = ["CAMPAIGN_SCHEMA", "POINT_SCHEMA", "TRIAL_SCHEMA", "REPORT_SCHEMA", "TRIAL_RESULT_SCHEMA"]

_NUM: dict[str, Any] = {"type": "number"}
_INT: dict[str, Any] = {"type": "integer"}
_STR: dict[str, Any] = {"type": "string"}
_BOOL: dict[str, Any] = {"type": "boolean"}
_NUM_OR_NULL: dict[str, Any] = {"type": ["number", "null"]}
_POINT: dict[str, Any] = {"type": "array", "items": _NUM, "minItems": 2, "maxItems": 2}
#: A reachable orientation bound (radians): a number, the string "-inf" / "inf" when c lets the
#: part turn fully that way (JSON has no infinity), or null. One type per branch: strict JSON
#: Schema readers (Ajv ``strict: true``) reject a union ``"type": [...]`` of more than one
#: non-null type; the messages are the same as before, only the schema says it explicitly.
_ANGLE_BOUND: dict[str, Any] = {
    "anyOf": [{"type": "number"}, {"type": "string", "enum": ["-inf", "inf"]}, {"type": "null"}],
}


def _obj(title: str, description: str, properties: dict[str, Any], required: list[str] | None = None) -> dict[str, Any]:
    out: dict[str, Any] = {"title": title, "description": description, "type": "object", "properties": properties}
    if required:
        out["required"] = required
    return out


_INFO = _obj(
    "cagesim.CampaignInfo",
    "What was sampled: scenario, counts, seed, time limit, domain of c, diameter D, physics radius",
    {
        "scenario": _STR,
        "samples": _INT,
        "trials": _INT,
        "seed": _INT,
        "max_time": _NUM,
        "domain": {"type": "array", "items": _NUM, "minItems": 4, "maxItems": 4},
        "diameter": _NUM,
        "radius": _NUM,
        "skipped_polygon": _INT,
        "skipped_robot": _INT,
        "tasks": _INT,
        "theory": {"type": "string", "enum": ["erickson", "verify_cage", "clearance", "energy"], "description": "the analytic side that ran"},
        "free": {"type": "string", "description": "the sampled robot"},
        "labels": {"type": "array", "items": _STR, "description": "fixed robots' names, then the free one's"},
        "theory_note": _STR,
    },
)

TRIAL_RESULT_SCHEMA = _obj(
    "cagesim.TrialResult",
    "Outcome and metrics of one trial (cagesim.physics.trial.TrialResult)",
    {
        "outcome": {"type": "string", "enum": ["escaped", "caged", "immobile", "invalid"]},
        "escape_time": _NUM_OR_NULL,
        "steps": _INT,
        "sim_time": _NUM,
        "theta_min": _NUM_OR_NULL,
        "theta_max": _NUM_OR_NULL,
        "max_displacement": _NUM_OR_NULL,
        "max_rotation": _NUM_OR_NULL,
        "max_point_displacement": _NUM_OR_NULL,
        "max_penetration": _NUM_OR_NULL,
        "seed": {"type": ["integer", "null"]},
        "trial_id": _INT,
        "invalid_reason": {"type": ["string", "null"]},
        "final_pose": {"type": "array", "items": _NUM_OR_NULL, "minItems": 3, "maxItems": 3},
        "capped_steps": _INT,
        "wall_time": _NUM_OR_NULL,
    },
    ["outcome", "sim_time"],
)

CAMPAIGN_SCHEMA = _obj(
    "cagesim.validation.Campaign",
    "The campaign (once, t = 0): settings, the scenario's TOML text, the fixed robots as the physics placed them, backend",
    {
        "info": _INFO,
        "settings": _obj(
            "cagesim.validation.Settings",
            "Campaign settings",
            {"samples": _INT, "trials": _INT, "seed": _INT, "max_time": _NUM, "resolution": _INT, "free": _STR, "theory": _STR, "tolerance": _NUM},
        ),
        "scenario_source": _STR,
        "scenario_name": _STR,
        "scenario_file": _STR,
        "robots": {"type": "array", "items": _POINT},
        "radius": _NUM,
        "backend": {"type": "object", "properties": {"name": _STR, "workers": _INT, "address": _STR}},
        "version": _STR,
    },
    ["info"],
)

POINT_SCHEMA = _obj(
    "cagesim.validation.SamplePoint",
    "One sampled position of the free robot with its analytic verdict and margin (to the capture region's boundary, or verify_cage's certified margin)",
    {
        "index": _INT,
        "c": _POINT,
        "captured": _BOOL,
        "escape_kind": {"type": ["string", "null"]},
        "margin": _NUM_OR_NULL,
        # reachable orientations [phi, psi] (radians); "-inf"/"inf" when c lets the part turn fully
        "phi": {**_ANGLE_BOUND, "description": "reachable orientation bound phi (rad)"},
        "psi": {**_ANGLE_BOUND, "description": "reachable orientation bound psi (rad)"},
        "angle_tolerance": _NUM_OR_NULL,
        "undecided": {"type": "boolean", "description": "verify_cage left the sample undecided"},
        "gap": _NUM_OR_NULL,
    },
    ["index", "c", "captured"],
)

TRIAL_SCHEMA = _obj(
    "cagesim.validation.TrialRecord",
    "One campaign trial: its task key (point, kind, repeat), seed, place on the timeline and result",
    {
        "trial_id": _INT,
        "point": _INT,
        "kind": {"type": "string", "description": "what drove the polygon (cagesim.validation.report.TrialKind)"},
        "repeat": _INT,
        "seed": _INT,
        "log_time": _NUM,
        "result": TRIAL_RESULT_SCHEMA,
    },
    ["trial_id", "point", "kind", "seed", "result"],
)

_COUNTS = {"type": "object", "additionalProperties": _INT}

REPORT_SCHEMA = _obj(
    "cagesim.validation.Report",
    "The validation report (after the last trial): confusion matrix, contradictions, certificate failures, "
    "discovery rates, orientation-bound violations, invalid trials",
    {
        "info": _INFO,
        "points": _INT,
        "captured_points": _INT,
        "trials_run": _INT,
        "trials_planned": _INT,
        "complete": _BOOL,
        "confusion": {"type": "object", "properties": {"captured": _COUNTS, "not_captured": _COUNTS, "undecided": _COUNTS}},
        "undecided_points": _INT,
        "undecided": {"type": "array", "items": {"type": "object"}},
        "contradictions": {"type": "array", "items": {"type": "object"}},
        "contradictions_by_band": _COUNTS,
        "certificate_failures": {"type": "array", "items": {"type": "object"}},
        "discovery": {"type": "object"},
        "orientation_violations": {"type": "array", "items": {"type": "object"}},
        "orientation_unchecked": _INT,
        "invalid_trials": {"type": "array", "items": {"type": "object"}},
        "throughput": {
            "type": "object",
            "properties": {
                "wall_time": _NUM,
                "trials": _INT,
                "trials_per_second": _NUM_OR_NULL,
                "trial_seconds": _NUM,
                "backend": _STR,
                "workers": _INT,
            },
        },
    },
    ["info", "confusion"],
)
