"""The analytic prediction for a simulated run, and how an observed outcome compares with it.

A prediction is a JSON-ready dict stored in the log (attachment ``prediction.json``
and each trial's start record). For a capture problem (``a``, ``b`` touching a
convex polygon, a third robot ``c``) it is Erickson et al.'s verdict computed at
the positions and radius the *physics* uses (``World.robots``, ``World.radius``):

``{"kind": "capture", "captured": bool, "expected": "caged" | "escaped",
"code": "canonical" | "translation" | "invalid", "explanation": str, "a", "b", "c", "radius",
"others": int}`` — ``others`` robots beyond a, b, c are ignored by the theory (they can
only block more, so "captured" still forbids escape).

Otherwise ``{"kind": "none", "reason": str}``.
"""

from __future__ import annotations

from enum import Enum
from typing import Any, Mapping

from cagesim.physics.trial import Outcome
from cagesim.physics.world import World

__all__ = ["capture_prediction", "capture_region_rings", "Agreement", "agreement"]


def capture_prediction(world: World, labels: list[str]) -> dict[str, Any]:
    """Classify ``c`` for the world's robots labelled ``a``, ``b``, ``c`` (if present).

    Never raises for a scenario that is not a capture problem: the reason is
    returned as ``{"kind": "none", "reason": ...}``.
    """
    if not {"a", "b", "c"} <= set(labels):
        missing = sorted({"a", "b", "c"} - set(labels))
        return {"kind": "none", "reason": f"not a capture problem (no robot {', '.join(missing)})"}
    try:
        from analytic import CaptureProblem, GeometryError, PointCode, classify
    except ImportError:  # pragma: no cover - analytic.capture not available
        return {"kind": "none", "reason": "analytic capture classification not available"}
    ia, ib, ic = labels.index("a"), labels.index("b"), labels.index("c")
    a, b, c = world.robots[ia], world.robots[ib], world.robots[ic]
    try:
        problem = CaptureProblem(world.polygon, a, b, radius=world.radius)
        cls = classify(problem, c[None, :])
    except GeometryError as exc:
        return {"kind": "none", "reason": f"not a capture problem: {exc}"}
    captured = bool(cls.captured[0])
    return {
        "kind": "capture",
        "captured": captured,
        "expected": Outcome.CAGED.value if captured else Outcome.ESCAPED.value,
        "code": PointCode(int(cls.code[0])).name.lower(),
        "explanation": cls.explain(0),
        "a": a.tolist(),
        "b": b.tolist(),
        "c": c.tolist(),
        "radius": world.radius,
        # robots beyond a, b, c only make escaping harder: with others, a "captured" verdict
        # still forbids escape, a "not captured" one no longer promises it
        "others": len(labels) - 3,
    }


def capture_region_rings(world: World, labels: list[str], resolution: int = 96) -> list[Any] | None:
    """Outline rings ((m, 2) arrays: exteriors and holes) of the capture region of ``c`` for
    the world's ``a``, ``b`` at the physics radius, or None when not a capture problem.

    ``resolution`` is the raster size of :func:`analytic.capture_region` (its outline is
    refined beyond the pixels); about a second for the shipped scenarios.
    """
    if not {"a", "b"} <= set(labels):
        return None
    try:
        import numpy as np

        from analytic import CaptureProblem, GeometryError, capture_region
    except ImportError:  # pragma: no cover
        return None
    a, b = world.robots[labels.index("a")], world.robots[labels.index("b")]
    try:
        geom = capture_region(CaptureProblem(world.polygon, a, b, radius=world.radius), resolution=resolution).polygons()
    except GeometryError:
        return None
    rings = []
    for poly in getattr(geom, "geoms", [geom]):
        if poly.geom_type != "Polygon" or poly.is_empty:
            continue
        for ring in (poly.exterior, *poly.interiors):
            rings.append(np.asarray(ring.coords)[:-1])
    return rings


class Agreement(str, Enum):
    """How an observed outcome compares with the prediction."""

    AGREE = "agree"
    #: Escaped although the theory says captured — a real disagreement (a bug somewhere).
    CONTRADICTION = "contradiction"
    #: Predicted to escape but did not within the trial's time: random shaking may miss
    #: a narrow escape path; not a proof of capture.
    UNCONFIRMED = "unconfirmed"
    INVALID = "invalid"
    NO_PREDICTION = "no prediction"


def agreement(prediction: Mapping[str, Any] | None, outcome: Outcome | str) -> Agreement:
    """Compare an outcome with a prediction dict (see module docstring)."""
    outcome = Outcome(outcome)
    if outcome is Outcome.INVALID:
        return Agreement.INVALID
    if not prediction or prediction.get("kind") != "capture" or not isinstance(prediction.get("captured"), bool):
        return Agreement.NO_PREDICTION
    escaped = outcome is Outcome.ESCAPED
    if prediction["captured"]:
        return Agreement.CONTRADICTION if escaped else Agreement.AGREE
    return Agreement.AGREE if escaped else Agreement.UNCONFIRMED
