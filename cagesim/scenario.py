"""Scenario files: a polygon, robots and run settings in TOML.

A scenario file looks like::

    name = "nine-gon"
    description = "A 9-gon with a non-empty capture region."

    [polygon]
    vertices = [[0.0, 0.0], [2.0, 0.0], [1.0, 1.5]]   # any orientation

    [robots]
    radius = 0.0          # disc radius r >= 0 (0: point robots)
    a = [1.0, -0.0]       # touch the polygon (distance r)
    b = [1.5, 0.75]
    c = [0.3, 0.9]        # optional: a third robot to simulate / explain
    others = []           # optional: more robots (physics only)

    [sampling]            # optional: where validation samples c
    bounds = [-1.0, -1.0, 3.0, 3.0]   # xmin, ymin, xmax, ymax; default: around X0
    samples = 400

    [physics]             # optional: overrides of the derived physics settings
    [validation]          # optional: defaults of `cagesim validate`

A *polygon file* is the same format with only ``name``/``description`` and
``[polygon]``; :meth:`Scenario.load` accepts both and reports a missing robot
only when a command needs one (:meth:`Scenario.require_capture`).

Every problem is reported as a :class:`ScenarioError` naming the file, the key
and what was expected.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from analytic import TOL, GeometryError, Polygon
from analytic.field import FieldError, parse_field

__all__ = ["Scenario", "ScenarioError", "SCHEMA", "load_polygon", "scenarios_dir", "shipped_scenario", "DEFAULT_LOGS"]

#: Default output folder for logs, reports and pictures (relative to the working directory).
DEFAULT_LOGS = Path("logs")


def scenarios_dir() -> Path:
    """The folder of the scenarios shipped with cagesim (``scenarios/`` of the source tree,
    which the editable install README describes uses in place).

    Examples
    --------
    >>> (scenarios_dir() / "ninegon.toml").is_file()
    True
    """
    return Path(__file__).resolve().parents[1] / "scenarios"


def shipped_scenario(name: str) -> Path:
    """The path of a shipped scenario: ``"ninegon.toml"``, ``"cage/tee_open.toml"`` (``.toml`` optional).

    Raises
    ------
    ScenarioError
        No such shipped scenario (the message names the folder searched).

    Examples
    --------
    >>> shipped_scenario("cage/tee_open").name
    'tee_open.toml'
    """
    p = scenarios_dir() / name
    if p.suffix != ".toml":
        p = p.with_name(p.name + ".toml")
    if not p.is_file():
        raise ScenarioError(p, None, f"no shipped scenario {name!r} in {scenarios_dir()}")
    return p


class ScenarioError(ValueError):
    """A scenario file is malformed: ``path``, ``key`` and what was ``expected``."""

    def __init__(self, path: str | Path | None, key: str | None, message: str) -> None:
        where = f"{path}" if path else "<scenario>"
        if key:
            where += f": {key}"
        super().__init__(f"{where}: {message}")
        self.path = str(path) if path else None
        self.key = key
        self.message = message


# ---------------------------------------------------------------- value checkers
def _number(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise TypeError("a finite number")
    return float(v)


def _nonneg(v: Any) -> float:
    x = _number(v)
    if x < 0:
        raise TypeError("a number >= 0")
    return x


def _positive(v: Any) -> float:
    x = _number(v)
    if x <= 0:
        raise TypeError("a number > 0")
    return x


def _posint(v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v <= 0:
        raise TypeError("a positive integer")
    return int(v)


def _nonnegint(v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise TypeError("an integer >= 0")
    return int(v)


def _text(v: Any) -> str:
    if not isinstance(v, str):
        raise TypeError("a string")
    return v


def _boolean(v: Any) -> bool:
    if not isinstance(v, bool):
        raise TypeError("true or false")
    return v


def _point(v: Any) -> tuple[float, float]:
    if not isinstance(v, list) or len(v) != 2:
        raise TypeError("a point [x, y]")
    return (_number(v[0]), _number(v[1]))


def _fraction(v: Any) -> float:
    x = _number(v)
    if not 0 < x < 1:
        raise TypeError("a fraction in (0, 1)")
    return x


def _field(v: Any) -> tuple[float, float]:
    # the one field parser of the project (analytic/field.py); its reason becomes the message
    if not isinstance(v, list):
        raise TypeError("a field [fx, fy] of two finite numbers")
    try:
        return parse_field(v)
    except FieldError as exc:
        raise TypeError(f"a field [fx, fy] of two finite numbers ({exc.reason})") from None


def _points(v: Any) -> list[tuple[float, float]]:
    if not isinstance(v, list):
        raise TypeError("a list of points [[x, y], ...]")
    return [_point(p) for p in v]


def _bounds(v: Any) -> tuple[float, float, float, float]:
    if not isinstance(v, list) or len(v) != 4:
        raise TypeError("[xmin, ymin, xmax, ymax]")
    b = tuple(_number(x) for x in v)
    if not (b[0] < b[2] and b[1] < b[3]):
        raise TypeError("[xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax")
    return b  # type: ignore[return-value]


@dataclass(frozen=True)
class Key:
    """One allowed key: its checker (raises ``TypeError('what was expected')``), whether required, a doc line."""

    check: Callable[[Any], Any]
    required: bool = False
    doc: str = ""


#: Allowed sections and keys. Later modules extend ``physics`` and ``validation``
#: by adding keys here (one table, so unknown keys are always reported).
SCHEMA: dict[str, dict[str, Key]] = {
    "": {
        "name": Key(_text, False, "short name of the scenario"),
        "description": Key(_text, False, "one paragraph on what it shows"),
    },
    "polygon": {
        "vertices": Key(_points, True, "polygon vertices [[x, y], ...], either orientation"),
    },
    "robots": {
        "radius": Key(_nonneg, False, "robot disc radius r >= 0 (default 0: points)"),
        "a": Key(_point, False, "robot a, touching the polygon"),
        "b": Key(_point, False, "robot b, touching the polygon"),
        "c": Key(_point, False, "the third robot c (optional)"),
        "others": Key(_points, False, "extra robots, physics only"),
    },
    "sampling": {
        "bounds": Key(_bounds, False, "domain for c: [xmin, ymin, xmax, ymax]"),
        "samples": Key(_posint, False, "number of c samples"),
        "margin": Key(_nonneg, False, "extra border around X0 as a fraction of D"),
        "uniform_share": Key(_nonneg, False, "share of samples drawn uniformly, the rest near the region boundary (default 0.3)"),
    },
    # Overrides of cagesim.physics.world.PhysicsSettings.derive (documented there, with their defaults).
    "physics": {
        "floor_radius": Key(_positive, False, "radius simulated for point robots (default 0.02 D)"),
        "max_speed": Key(_positive, False, "centroid speed cap, defines the time unit (default D per T)"),
        "max_angular_speed": Key(_positive, False, "angular speed cap (default max_speed / R)"),
        "dt": Key(_positive, False, "harness step (default substeps x the no-tunnelling substep)"),
        "substeps": Key(_posint, False, "pymunk steps per harness step (default 4)"),
        "step_fraction": Key(_positive, False, "largest motion per substep as a fraction of r (default 0.02)"),
        "iterations": Key(_posint, False, "solver iterations (default 20)"),
        "collision_slop": Key(_nonneg, False, "overlap left uncorrected (default 0.005 r)"),
        "collision_bias": Key(_positive, False, "overlap fraction left after one time unit"),
        "damping": Key(_positive, False, "fraction of velocity kept per time unit (default 0.5)"),
        "mass": Key(_positive, False, "polygon mass (default 1)"),
        "penetration_bound": Key(_positive, False, "penetration that makes a trial invalid (default 0.1 r)"),
        "immobile_bound": Key(_positive, False, "largest motion of an immobile part (default 0.25 r)"),
        "friction": Key(_nonneg, False, "contact friction (default 0)"),
        "elasticity": Key(_nonneg, False, "contact restitution (default 0)"),
    },
    # Defaults of `cagesim validate` (cagesim.validation.campaign.CampaignSettings; options override them).
    "energy": {
        "field": Key(_field, False, "constant acceleration on the part's centroid per unit mass (default [0, -1])"),
        "tolerance": Key(_fraction, False, "target upper - lower of the escape energy, fraction of g D, in (0, 1) (default 0.01)"),
        "free": Key(_text, False, "robot the energy map moves: a, b, c or others.N (default: the last robot)"),
        "map_resolution": Key(_posint, False, "pixels per side of the energy map (default 16)"),
    },
    "validation": {
        "trials": Key(_posint, False, "theory-free shaking trials per sample of c (default 1)"),
        "seed": Key(_nonnegint, False, "run seed of the campaign (default 0)"),
        "max_time": Key(_positive, False, "simulated time per theory-free trial, time units T (default 6)"),
        "shaker": Key(_text, False, "theory-free shaker: random, twist, ou, press-twist, novelty, sweep, mixed (default novelty)"),
        "stress": Key(_boolean, False, "extra, longer trials for captured samples within 2 % D of the boundary (default false)"),
        "resolution": Key(_posint, False, "raster resolution of the analytic region used for margins (default 192)"),
        "free": Key(_text, False, "the sampled robot: a, b, c or others.K (default c; the others stay fixed)"),
        "theory": Key(_text, False, "analytic side: auto (Erickson where it applies, else verify_cage), erickson or cage (default auto)"),
        "tolerance": Key(_fraction, False, "verify_cage tolerance, fraction of D, in (0, 1) (default 0.01)"),
    },
}

#: Checkers other modules may use when they add keys to :data:`SCHEMA`.
CHECKERS: dict[str, Callable[[Any], Any]] = {
    "number": _number,
    "nonneg": _nonneg,
    "positive": _positive,
    "posint": _posint,
    "nonnegint": _nonnegint,
    "text": _text,
    "bool": _boolean,
    "point": _point,
    "points": _points,
    "bounds": _bounds,
    "fraction": _fraction,
    "field": _field,
}


@dataclass(frozen=True, eq=False)
class Scenario:
    """A loaded, validated scenario.

    Attributes
    ----------
    name : str
    description : str
    polygon : analytic.Polygon
    radius : float
        Robot radius ``r`` (scenario units).
    a, b, c : (2,) tuple or None
        Robot positions in world coordinates.
    others : list of (2,) tuples
        Additional robots (physics only).
    sampling, physics, validation, energy : dict
        The validated contents of those sections (possibly empty).
    source : str
        The TOML text as read (stored in logs so they are self-contained).
    path : str or None
    """

    name: str
    description: str
    polygon: Polygon
    radius: float = 0.0
    a: tuple[float, float] | None = None
    b: tuple[float, float] | None = None
    c: tuple[float, float] | None = None
    others: tuple[tuple[float, float], ...] = ()
    sampling: Mapping[str, Any] = field(default_factory=dict)
    physics: Mapping[str, Any] = field(default_factory=dict)
    validation: Mapping[str, Any] = field(default_factory=dict)
    energy: Mapping[str, Any] = field(default_factory=dict)
    source: str = ""
    path: str | None = None

    # ------------------------------------------------------------------ loading
    @classmethod
    def load(cls, path: str | Path) -> "Scenario":
        """Read and validate a scenario (or polygon) TOML file.

        Raises
        ------
        ScenarioError
            Unreadable file, TOML syntax, unknown/missing keys, wrong types or
            invalid geometry — always with the file and the key.
        """
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise ScenarioError(p, None, "no such file") from None
        except OSError as exc:
            raise ScenarioError(p, None, f"cannot read ({exc.strerror})") from None
        return cls.loads(text, path=p)

    @classmethod
    def loads(cls, text: str, path: str | Path | None = None) -> "Scenario":
        """Validate a scenario given as TOML text (``path`` only names it in errors)."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ScenarioError(path, None, f"not valid TOML ({exc})") from None
        values = _validate(data, path)
        top, poly, robots = values[""], values["polygon"], values["robots"]
        try:
            polygon = Polygon.from_points(poly["vertices"])
        except GeometryError as exc:
            raise ScenarioError(path, "polygon.vertices", str(exc)) from None
        _check_robots_apart(robots, polygon, path)
        return cls(
            name=top.get("name", Path(path).stem if path else "scenario"),
            description=top.get("description", ""),
            polygon=polygon,
            radius=robots.get("radius", 0.0),
            a=robots.get("a"),
            b=robots.get("b"),
            c=robots.get("c"),
            others=tuple(robots.get("others", ())),
            sampling=values["sampling"],
            physics=values["physics"],
            validation=values["validation"],
            energy=values["energy"],
            source=text,
            path=str(path) if path else None,
        )

    # ------------------------------------------------------------------ access
    def require_capture(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Return ``(a, b)`` or raise :class:`ScenarioError` when either is missing."""
        for key in ("a", "b"):
            if getattr(self, key) is None:
                raise ScenarioError(self.path, f"robots.{key}", "missing; this command needs robots a and b")
        assert self.a is not None and self.b is not None
        return self.a, self.b

    def require_c(self) -> tuple[float, float]:
        """Return ``c`` or raise :class:`ScenarioError`."""
        if self.c is None:
            raise ScenarioError(self.path, "robots.c", "missing; give it in the file or with --c X,Y")
        return self.c

    @property
    def robots(self) -> np.ndarray:
        """(k, 2) float: every robot position given (a, b, c, others), in that order."""
        pts = [p for p in (self.a, self.b, self.c) if p is not None] + list(self.others)
        return np.array(pts, dtype=float).reshape(-1, 2)

    @property
    def robot_names(self) -> list[str]:
        """Names of :attr:`robots`, in order: ``a``, ``b``, ``c`` (those given), ``others.0``, ``others.1``, …"""
        names = [k for k in ("a", "b", "c") if getattr(self, k) is not None]
        return names + [f"others.{i}" for i in range(len(self.others))]

    def robot_index(self, name: str, key: str = "--free") -> int:
        """Index in :attr:`robots` of the robot called ``name`` (``oK`` is accepted for ``others.K``).

        Raises
        ------
        ScenarioError
            No robot of that name (the message lists the names; ``key`` names the option).
        """
        names = self.robot_names
        alias = f"others.{name[1:]}" if len(name) > 1 and name[0] == "o" and name[1:].isdigit() else name
        if alias not in names:
            raise ScenarioError(self.path, key, f"{name!r} is not a robot of this scenario (robots: {', '.join(names) or 'none'})")
        return names.index(alias)

    def with_c(self, c: tuple[float, float] | None, *, key: str | None = None) -> "Scenario":
        """A copy with robot ``c`` replaced.

        ``key`` (e.g. ``"--c"``): check that the new ``c`` overlaps no other robot, naming
        ``key`` in the :class:`ScenarioError`; None: no check (sampled placements, which
        the campaigns classify themselves).
        """
        from dataclasses import replace

        if key is not None and c is not None:
            robots: dict[str, Any] = {k: getattr(self, k) for k in ("a", "b") if getattr(self, k) is not None}
            robots.update(radius=self.radius, c=c, others=list(self.others))
            try:
                _check_robots_apart(robots, self.polygon, self.path)
            except ScenarioError as exc:
                raise ScenarioError(self.path, key, exc.message) from None
        return replace(self, c=c)


def _check_robots_apart(robots: Mapping[str, Any], polygon: Polygon, path: str | Path | None) -> None:
    """Two robots (discs of radius r) overlap, or two point robots coincide: a ScenarioError
    naming the later robot's key and the one it overlaps.

    Discs touching (centres ``2 r`` apart, to the contact tolerance ``TOL.contact · D``) are
    allowed; closer is an overlap no physics or geometry can realise.
    """
    r = float(robots.get("radius", 0.0))
    named = [(k, robots[k]) for k in ("a", "b", "c") if k in robots]
    named += [(f"others.{i}", p) for i, p in enumerate(robots.get("others", ()))]
    slack = TOL.contact * polygon.diameter
    for j in range(1, len(named)):
        kj, pj = named[j]
        for i in range(j):
            ki, pi = named[i]
            d = math.hypot(pj[0] - pi[0], pj[1] - pi[1])
            if d < 2 * r - slack or d <= slack:
                what = "coincides with" if d <= slack else "overlaps"
                why = f"centres {d:.6g} apart, discs of radius {r:g} need >= {2 * r:g}" if r > 0 else "two point robots at one place"
                raise ScenarioError(path, f"robots.{kj}", f"robot {kj} at {list(pj)} {what} robot {ki} at {list(pi)} ({why})")


def load_polygon(path: str | Path) -> Polygon:
    """The polygon of a scenario or polygon file."""
    return Scenario.load(path).polygon


def _validate(data: Mapping[str, Any], path: str | Path | None) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {section: {} for section in SCHEMA}
    if "polygon" not in data:
        raise ScenarioError(path, "polygon", "missing table [polygon] with vertices = [[x, y], ...]")
    for key, value in data.items():
        if key in SCHEMA and key != "":
            if not isinstance(value, dict):
                raise ScenarioError(path, key, f"expected a table [{key}], got {type(value).__name__}")
            continue
        if key not in SCHEMA[""]:
            allowed = ", ".join(sorted({k for k in SCHEMA if k} | set(SCHEMA[""])))
            raise ScenarioError(path, key, f"unknown key (allowed at top level: {allowed})")
    for section, keys in SCHEMA.items():
        table = data if section == "" else data.get(section, {})
        for key, value in table.items():
            if section == "" and key in SCHEMA:
                continue
            full = f"{section}.{key}" if section else key
            if key not in keys:
                allowed = ", ".join(sorted(keys)) or "none"
                raise ScenarioError(path, full, f"unknown key (allowed in [{section}]: {allowed})")
            try:
                out[section][key] = keys[key].check(value)
            except TypeError as exc:
                raise ScenarioError(path, full, f"expected {exc}, got {value!r:.60}") from None
        for key, spec in keys.items():
            if spec.required and key not in table:
                full = f"{section}.{key}" if section else key
                raise ScenarioError(path, full, f"missing ({spec.doc})")
    return out
