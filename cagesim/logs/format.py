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


class LogError(ValueError):
    """A log cannot be read (the message says why)."""


class NotMcapError(LogError):
    """The input is not an MCAP file (bad magic)."""


class EmptyLogError(LogError):
    """The file holds no MCAP records (empty, or only the magic): nothing to review."""


def _num(v: float) -> str:
    """A float as exact JSON (``repr``), ``null`` when not finite."""
    return repr(float(v)) if math.isfinite(v) else "null"
