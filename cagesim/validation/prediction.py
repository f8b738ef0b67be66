"""The analytic prediction for a simulated run, and how an observed outcome compares with it.

A :class:`Prediction` (frozen) is stored in the log as JSON (:meth:`Prediction.to_dict`: the
attachment ``prediction.json`` and each trial's start record) and read back with
:meth:`Prediction.from_dict`. For a capture problem (``a``, ``b`` touching a convex polygon,
a third robot ``c``) it is Erickson et al.'s verdict computed at the positions and radius the
*physics* uses (``World.robots``, ``World.radius``):

``{"kind": "capture", "captured": bool, "expected": "caged" | "escaped",
"code": "canonical" | "translation" | "invalid", "explanation": str, "a", "b", "c", "radius",
"others": int}`` — ``others`` robots beyond a, b, c are ignored by the theory (they can
only block more, so "captured" still forbids escape).

A validation campaign's run prediction is ``{"kind": "capture_region", "explanation": str,
"region_area": float, "components": int, "captured_points": int, "points": int}``.

For a placement judged by the general cage verifier (:func:`analytic.verify_cage`, any part,
any robots): ``{"kind": "cage", "status": "captured" | "escapes" | "undecided", "captured": bool,
"expected": "caged" | "escaped" | None, "explanation": str, "robots": [[x, y], ...], "labels":
[str, ...], "radius": float, "margin": float}`` — ``expected`` is None for ``undecided`` (no
prediction: never agreement). Such a campaign's run prediction is ``{"kind": "cage_campaign",
"explanation": str, "captured_points": int, "undecided_points": int, "points": int}``.

Otherwise ``{"kind": "none", "reason": str}``.

Examples
--------
>>> p = Prediction.none("no robot c")
>>> p.to_dict()
{'kind': 'none', 'reason': 'no robot c'}
>>> Prediction.from_dict(p.to_dict()) == p
True
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum, StrEnum
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from analytic import CaptureProblem, GeometryError, PointCode, capture_region, classify
from cagesim.physics.trial import Outcome
from cagesim.physics.world import World

__all__ = [
    "Prediction",
    "PredictionKind",
    "capture_prediction",
    "capture_region_rings",
    "Agreement",
    "agreement",
]


class PredictionKind(StrEnum):
    """What a :class:`Prediction` predicts."""

    CAPTURE = "capture"  # the verdict for one position of c
    CAPTURE_REGION = "capture_region"  # a campaign's region (each trial has its own CAPTURE)
    CAGE = "cage"  # analytic.verify_cage's verdict for one placement
    CAGE_CAMPAIGN = "cage_campaign"  # a verify_cage campaign (each trial has its own CAGE)
    NONE = "none"  # not a capture problem (``reason``)


Point = tuple[float, float]


@dataclass(frozen=True)
class Prediction:
    """The analytic prediction of a run or a trial (see the module docstring for the JSON form).

    Attributes
    ----------
    kind : PredictionKind
    captured : bool or None
        ``capture``: ``classify(...).captured`` at ``c``.
    expected : Outcome or None
        ``capture``: ``caged`` when captured, else ``escaped``.
    code : str or None
        ``capture``: the :class:`analytic.PointCode` name, lower case.
    explanation : str
        ``capture`` and ``capture_region``: one sentence for people.
    a, b, c : (2,) tuple or None
        ``capture``: the robots as the physics placed them.
    radius : float or None
        ``capture``: the physics radius.
    others : int
        ``capture``: robots beyond a, b, c.
    reason : str
        ``none``: why there is no prediction.
    region_area : float or None
    components, captured_points, points : int or None
        ``capture_region``: area and connected components of the region, captured and valid samples.
    status : str or None
        ``cage``: the verifier's status.
    robots : tuple of (2,) tuples or None
        ``cage``: every robot as the physics placed it (the free one last).
    labels : tuple of str or None
        ``cage``: their names.
    margin : float or None
        ``cage``: the certified margin of the free robot.
    undecided_points : int or None
        ``cage_campaign``: samples left undecided.
    """

    kind: PredictionKind
    captured: bool | None = None
    expected: Outcome | None = None
    code: str | None = None
    explanation: str = ""
    a: Point | None = None
    b: Point | None = None
    c: Point | None = None
    radius: float | None = None
    others: int = 0
    reason: str = ""
    region_area: float | None = None
    components: int | None = None
    captured_points: int | None = None
    points: int | None = None
    status: str | None = None
    robots: tuple[Point, ...] | None = None
    labels: tuple[str, ...] | None = None
    margin: float | None = None
    undecided_points: int | None = None

    @classmethod
    def none(cls, reason: str) -> "Prediction":
        """No prediction, and why."""
        return cls(PredictionKind.NONE, reason=reason)

    @classmethod
    def capture(
        cls, captured: bool, code: str, explanation: str, a: Any, b: Any, c: Any, radius: float, others: int = 0
    ) -> "Prediction":
        """The verdict for one position of ``c`` (``expected`` follows from ``captured``)."""
        return cls(
            PredictionKind.CAPTURE,
            captured=bool(captured),
            expected=Outcome.CAGED if captured else Outcome.ESCAPED,
            code=code,
            explanation=explanation,
            a=_point(a),
            b=_point(b),
            c=_point(c),
            radius=float(radius),
            others=int(others),
        )

    @classmethod
    def region(cls, explanation: str, region_area: float, components: int, captured_points: int, points: int) -> "Prediction":
        """A validation campaign's capture region."""
        return cls(
            PredictionKind.CAPTURE_REGION,
            explanation=explanation,
            region_area=float(region_area),
            components=int(components),
            captured_points=int(captured_points),
            points=int(points),
        )

    @classmethod
    def cage(cls, status: str, explanation: str, robots: Any, labels: Any, radius: float, margin: float) -> "Prediction":
        """The general verifier's verdict for one placement (``expected`` follows from ``status``)."""
        expected = {"captured": Outcome.CAGED, "escapes": Outcome.ESCAPED}.get(str(status))
        return cls(
            PredictionKind.CAGE,
            captured=str(status) == "captured",
            expected=expected,
            explanation=explanation,
            status=str(status),
            robots=tuple(_point(p) for p in robots),
            labels=tuple(str(x) for x in labels),
            radius=float(radius),
            margin=float(margin),
        )

    @classmethod
    def cage_campaign(cls, explanation: str, captured_points: int, undecided_points: int, points: int) -> "Prediction":
        """A validation campaign judged by the general verifier."""
        return cls(
            PredictionKind.CAGE_CAMPAIGN,
            explanation=explanation,
            captured_points=int(captured_points),
            undecided_points=int(undecided_points),
            points=int(points),
        )

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (plain types, the keys of its kind only, in a fixed order)."""
        if self.kind is PredictionKind.CAGE:
            return {
                "kind": self.kind.value,
                "status": self.status,
                "captured": self.captured,
                "expected": None if self.expected is None else self.expected.value,
                "explanation": self.explanation,
                "robots": [list(p) for p in self.robots or ()],
                "labels": list(self.labels or ()),
                "radius": self.radius,
                "margin": self.margin,
            }
        if self.kind is PredictionKind.CAGE_CAMPAIGN:
            return {
                "kind": self.kind.value,
                "explanation": self.explanation,
                "captured_points": self.captured_points,
                "undecided_points": self.undecided_points,
                "points": self.points,
            }
        if self.kind is PredictionKind.CAPTURE:
            return {
                "kind": self.kind.value,
                "captured": self.captured,
                "expected": None if self.expected is None else self.expected.value,
                "code": self.code,
                "explanation": self.explanation,
                "a": None if self.a is None else list(self.a),
                "b": None if self.b is None else list(self.b),
                "c": None if self.c is None else list(self.c),
                "radius": self.radius,
                "others": self.others,
            }
        if self.kind is PredictionKind.CAPTURE_REGION:
            return {
                "kind": self.kind.value,
                "explanation": self.explanation,
                "region_area": self.region_area,
                "components": self.components,
                "captured_points": self.captured_points,
                "points": self.points,
            }
        return {"kind": self.kind.value, "reason": self.reason}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> "Prediction | None":
        """Inverse of :meth:`to_dict`, tolerant of logs by other writers: ``None`` when ``data``
        is not a prediction (no known ``kind``, or a capture without a boolean ``captured``)."""
        if not isinstance(data, Mapping):
            return None
        try:
            kind = PredictionKind(str(data.get("kind")))
        except ValueError:
            return None
        if kind is PredictionKind.NONE:
            return cls.none(str(data.get("reason", "")))
        if kind is PredictionKind.CAGE_CAMPAIGN:
            return cls(
                kind,
                explanation=str(data.get("explanation", "")),
                captured_points=_opt(int, data.get("captured_points")),
                undecided_points=_opt(int, data.get("undecided_points")),
                points=_opt(int, data.get("points")),
            )
        if kind is PredictionKind.CAGE:
            status = data.get("status")
            if status not in ("captured", "escapes", "undecided"):
                return None
            try:
                robots = [_point(p) for p in data.get("robots") or ()]
            except (TypeError, ValueError):
                robots = []
            return cls.cage(
                str(status), str(data.get("explanation", "")), robots, [str(x) for x in data.get("labels") or ()],
                _opt(float, data.get("radius")) or 0.0, _opt(float, data.get("margin")) or 0.0,
            )
        if kind is PredictionKind.CAPTURE_REGION:
            return cls(
                kind,
                explanation=str(data.get("explanation", "")),
                region_area=_opt(float, data.get("region_area")),
                components=_opt(int, data.get("components")),
                captured_points=_opt(int, data.get("captured_points")),
                points=_opt(int, data.get("points")),
            )
        captured = data.get("captured")
        if not isinstance(captured, bool):
            return None
        expected = data.get("expected")
        return cls(
            kind,
            captured=captured,
            expected=Outcome(expected) if isinstance(expected, str) and expected in {o.value for o in Outcome} else None,
            code=None if data.get("code") is None else str(data["code"]),
            explanation=str(data.get("explanation", "")),
            a=_opt(_point, data.get("a")),
            b=_opt(_point, data.get("b")),
            c=_opt(_point, data.get("c")),
            radius=_opt(float, data.get("radius")),
            others=int(data.get("others", 0) or 0),
        )


def _point(p: Any) -> Point:
    x, y = (float(v) for v in p)
    return (x, y)


def _opt(convert: Any, value: Any) -> Any:
    try:
        return None if value is None else convert(value)
    except (TypeError, ValueError):
        return None


def capture_prediction(world: World, labels: list[str]) -> Prediction:
    """Classify ``c`` for the world's robots labelled ``a``, ``b``, ``c`` (if present).

    Never raises for a scenario that is not a capture problem: the reason is
    returned as ``Prediction.none(reason)``.
    """
    if not {"a", "b", "c"} <= set(labels):
        missing = sorted({"a", "b", "c"} - set(labels))
        return Prediction.none(f"not a capture problem (no robot {', '.join(missing)})")
    ia, ib, ic = labels.index("a"), labels.index("b"), labels.index("c")
    a, b, c = world.robots[ia], world.robots[ib], world.robots[ic]
    try:
        problem = CaptureProblem(world.polygon, a, b, radius=world.radius)
        cls = classify(problem, c[None, :])
    except GeometryError as exc:
        return Prediction.none(f"not a capture problem: {exc}")
    # robots beyond a, b, c only make escaping harder: with others, a "captured" verdict
    # still forbids escape, a "not captured" one no longer promises it
    return Prediction.capture(
        bool(cls.captured[0]), PointCode(int(cls.code[0])).name.lower(), cls.explain(0), a, b, c, world.radius, len(labels) - 3
    )


def capture_region_rings(world: World, labels: list[str], resolution: int = 96) -> list[NDArray[np.float64]] | None:
    """Outline rings ((m, 2) arrays: exteriors and holes) of the capture region of ``c`` for
    the world's ``a``, ``b`` at the physics radius, or None when not a capture problem.

    ``resolution`` is the raster size of :func:`analytic.capture_region` (its outline is
    refined beyond the pixels); about a second for the shipped scenarios.
    """
    if not {"a", "b"} <= set(labels):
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


def agreement(prediction: Prediction | Mapping[str, Any] | None, outcome: Outcome | str) -> Agreement:
    """Compare an outcome with a prediction (or its JSON form, as read from a log).

    Examples
    --------
    >>> p = Prediction.capture(True, "canonical", "captured", (0, 0), (1, 0), (0.5, 1), 0.1)
    >>> agreement(p, "escaped").value, agreement(p.to_dict(), Outcome.CAGED).value
    ('contradiction', 'agree')
    """
    outcome = Outcome(outcome)
    if outcome is Outcome.INVALID:
        return Agreement.INVALID
    if not isinstance(prediction, Prediction):
        prediction = Prediction.from_dict(prediction)
    if prediction is None or prediction.kind not in (PredictionKind.CAPTURE, PredictionKind.CAGE) or prediction.captured is None:
        return Agreement.NO_PREDICTION
    if prediction.kind is PredictionKind.CAGE and prediction.expected is None:  # undecided: no prediction
        return Agreement.NO_PREDICTION
    escaped = outcome is Outcome.ESCAPED
    if prediction.captured:
        return Agreement.CONTRADICTION if escaped else Agreement.AGREE
    return Agreement.AGREE if escaped else Agreement.UNCONFIRMED
