"""The ``clearance`` theory: the physics check of the certified quality numbers.

Welle, Varava et al. rate a partial cage by its *escape clearance*: the largest clearance of
an escape path (:func:`analytic.escape_clearance`, certified from both sides). The claim to
test: a part that can leave only through a narrow passage rarely does under random
perturbation. Dong & Pokorny claim the same for the escape energy under gravity
(:func:`analytic.escape_energy`).

A ``clearance`` campaign samples placements of the free robot like a ``cage`` campaign
(:func:`cagesim.validation.sampling.near_part_sample`: near the part, where the clearance
spreads from 0 to caged), labels each with its certified escape clearance — and, when a
``field`` is given, its escape energy under it — and runs on every placement the *same*
theory-free shaking (``trials`` trials of ``max_time``, the campaign's shaker; no trial
depends on the label), plus, with a field, ``trials`` more under the field
(:attr:`~cagesim.validation.report.TrialKind.GRAVITY`, same shaker and length), plus one
replay of the widest escape path with every robot grown by ``lower · (1 − δ)``
(:data:`GROWN_DELTA`): the path has clearance ``≥ lower``, so the grown part must still
escape (a failure is a failed certificate in the report).

Labels are computed on the campaign's backend (pool, Ray) and cached on disk
(:class:`LabelCache`, keyed by the exact inputs), so a resumed or repeated campaign does not
pay for them again; the plan records what they cost (CPU seconds) and how many came from
the cache.

The common report (:func:`cagesim.validation.report.summarize`) treats ``caged`` as captured
(an escape is a contradiction), ``escapes`` as uncaptured with margin = the certified
clearance (discovery by clearance band), and ``narrow`` / ``undecided`` apart.
:func:`clearance_rows` and :func:`clearance_analysis` give the quality check proper:
Spearman's ρ between certified clearance and escape rate with a Fisher-z 95 % interval, the
escape rate with Wilson intervals per clearance band, the same against escape energy, and the
grown replays. Rows of several campaigns (outlines) can be pooled: clearances are fractions
of each part's D.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from analytic import Polygon, escape_clearance, escape_energy
from cagesim.physics.adversary import AdversarialShaker
from cagesim.physics.world import PhysicsSettings
from cagesim.scenario import Scenario
from cagesim.validation.backends import Backend, SerialBackend, trial_seed
from cagesim.validation.cage_plan import near_part_placements
from cagesim.validation.power import spearman, wilson
from cagesim.validation.report import EscapeKind, SamplePoint, TrialKind, TrialRecord
from cagesim.validation.tasks import CampaignSettings, Plan, TrialContext, TrialTask, campaign_info
from cagesim.validation.theory import Theory

__all__ = [
    "GROWN_DELTA",
    "CLEARANCE_BANDS",
    "ClearanceContext",
    "ClearanceLabel",
    "LabelCache",
    "clearance_label",
    "plan_clearance",
    "clearance_rows",
    "clearance_analysis",
]

#: δ of the grown replay: every robot grows by ``lower · (1 − δ)``.
GROWN_DELTA = 0.05
#: Clearance band edges (fraction of D) of the report, after ``caged`` and ``narrow``.
CLEARANCE_BANDS: tuple[float, ...] = (0.0, 0.005, 0.01, 0.02, 0.05, math.inf)
#: Escape-energy band edges (fraction of g · D).
ENERGY_BANDS: tuple[float, ...] = (0.0, 0.005, 0.01, 0.02, 0.05, 0.1, math.inf)


@dataclass(frozen=True)
class ClearanceContext:
    """What the label worker needs besides the placement (picklable)."""

    polygon: Polygon
    fixed: tuple[tuple[float, float], ...]
    radius: float
    tolerance: float
    field: tuple[float, float] | None = None
    energy_tolerance: float = 0.05


@dataclass(frozen=True)
class ClearanceLabel:
    """The certified quality numbers of one placement (plain values; JSON round-trips exactly).

    Attributes
    ----------
    status : str
        :class:`analytic.cage.clearance.ClearanceStatus` value.
    lower, upper : float
        Escape clearance bounds (length; ``-inf`` where :func:`analytic.escape_clearance` says so).
    path : (p, 3) float array or None
        The widest escape path found (clearance ``≥ lower``).
    energy_status : str
        :func:`analytic.escape_energy` status under the field ('' without a field).
    energy_lower, energy_upper : float
        Its bounds per unit mass (``inf`` caged at every energy; nan without a field).
    seconds : float
        CPU seconds the labels took (not compared).
    """

    status: str
    lower: float
    upper: float
    path: np.ndarray | None
    energy_status: str = ""
    energy_lower: float = math.nan
    energy_upper: float = math.nan
    seconds: float = 0.0

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ClearanceLabel):
            return NotImplemented
        same_path = (self.path is None and other.path is None) or (
            self.path is not None and other.path is not None and np.array_equal(self.path, other.path)
        )
        return same_path and _key(self) == _key(other)

    __hash__ = None  # type: ignore[assignment]

    def to_dict(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "lower": _enc(self.lower),
            "upper": _enc(self.upper),
            "path": None if self.path is None else np.asarray(self.path, dtype=float).tolist(),
            "energy_status": self.energy_status,
            "energy_lower": _enc(self.energy_lower),
            "energy_upper": _enc(self.energy_upper),
            "seconds": self.seconds,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ClearanceLabel":
        return cls(
            str(d["status"]), _dec(d["lower"]), _dec(d["upper"]),
            None if d.get("path") is None else np.asarray(d["path"], dtype=float).reshape(-1, 3),
            str(d.get("energy_status", "")), _dec(d.get("energy_lower", "nan")), _dec(d.get("energy_upper", "nan")),
            float(d.get("seconds", 0.0)),
        )


def _key(label: ClearanceLabel) -> tuple[Any, ...]:
    return (label.status, repr(label.lower), repr(label.upper), label.energy_status, repr(label.energy_lower), repr(label.energy_upper))


def _enc(x: float) -> Any:
    return x if math.isfinite(x) else repr(float(x))


def _dec(x: Any) -> float:
    return float(x)


def clearance_label(context: ClearanceContext, c: tuple[float, float]) -> ClearanceLabel:
    """The worker: :func:`analytic.escape_clearance` (and :func:`analytic.escape_energy` under
    the context's field) with the free robot at ``c`` (last)."""
    t0 = time.process_time()
    robots = np.vstack([np.asarray(context.fixed, dtype=float).reshape(-1, 2), np.asarray(c, dtype=float)[None, :]])
    ec = escape_clearance(context.polygon, robots, context.radius, tolerance=context.tolerance)
    path = None if ec.path is None else np.asarray(ec.path, dtype=float).reshape(-1, 3)
    es, elo, eup = "", math.nan, math.nan
    if context.field is not None:
        en = escape_energy(context.polygon, robots, context.radius, field=context.field, tolerance=context.energy_tolerance)
        es, elo, eup = str(en.status.value), float(en.lower), float(en.upper)
    return ClearanceLabel(str(ec.status.value), float(ec.lower), float(ec.upper), path, es, elo, eup, time.process_time() - t0)


class LabelCache:
    """Labels on disk, one JSON file per label under ``folder``, named by the SHA-256 of the exact
    inputs (part vertices, robots, radius, tolerances, field) and the label function's name."""

    def __init__(self, folder: str | Path | None) -> None:
        self.folder = None if folder is None else Path(folder)
        self.hits = 0

    def key(self, context: ClearanceContext, c: tuple[float, float]) -> str:
        h = hashlib.sha256()
        h.update(b"clearance_label/1")
        h.update(np.ascontiguousarray(context.polygon.vertices, dtype=float).tobytes())
        h.update(np.ascontiguousarray(context.fixed, dtype=float).tobytes())
        h.update(repr((float(c[0]), float(c[1]), context.radius, context.tolerance, context.field, context.energy_tolerance)).encode())
        return h.hexdigest()

    def get(self, context: ClearanceContext, c: tuple[float, float]) -> ClearanceLabel | None:
        if self.folder is None:
            return None
        f = self.folder / f"{self.key(context, c)}.json"
        try:
            label = ClearanceLabel.from_dict(json.loads(f.read_text(encoding="utf-8")))
        except (OSError, ValueError, KeyError):
            return None
        self.hits += 1
        return label

    def put(self, context: ClearanceContext, c: tuple[float, float], label: ClearanceLabel) -> None:
        if self.folder is None:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        f = self.folder / f"{self.key(context, c)}.json"
        tmp = f.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(label.to_dict()), encoding="utf-8")
        os.replace(tmp, f)


def _labels(
    ctx: ClearanceContext, todo: list[tuple[float, float]], backend: Backend, cache: LabelCache, on_verdict: Callable[[int, int], None] | None
) -> tuple[list[ClearanceLabel], float]:
    """Every placement's label (cached ones first, the rest on ``backend``); returns the labels and
    the CPU seconds of those computed now."""
    got: list[ClearanceLabel | None] = [cache.get(ctx, c) for c in todo]
    missing = [i for i, g in enumerate(got) if g is None]
    done = len(todo) - len(missing)
    if on_verdict is not None:
        on_verdict(done, len(todo))
    spent = 0.0
    for i, label in zip(missing, backend.imap(clearance_label, ctx, [todo[i] for i in missing])):
        cache.put(ctx, todo[i], label)
        got[i] = label
        spent += label.seconds
        done += 1
        if on_verdict is not None:
            on_verdict(done, len(todo))
    return [g for g in got if g is not None], spent


def plan_clearance(
    scenario: Scenario,
    settings: CampaignSettings,
    backend: Backend | None = None,
    on_verdict: Callable[[int, int], None] | None = None,
    *,
    field: tuple[float, float] | None = None,
    cache: str | Path | None = None,
) -> Plan:
    """The plan of a ``clearance`` campaign (module docstring).

    Parameters
    ----------
    scenario, settings
        As for :func:`cagesim.validation.campaign.plan_campaign`; ``settings.tolerance`` is the
        clearance tolerance (fraction of D).
    backend : Backend, optional
        Where the labels are computed (default in-process).
    on_verdict : callable(done, total), optional
    field : (2,) float, optional
        Also label escape energies under it and shake under it.
    cache : path, optional
        Folder of the label cache (:class:`LabelCache`; default none).
    """
    polygon = scenario.polygon
    draw = near_part_placements(scenario, settings)
    phys, radius, fixed, fixed_names, free = draw.phys, draw.radius, draw.fixed, draw.fixed_names, draw.free
    domain, pts, design, on_part, near_robot, valid = draw.domain, draw.points, draw.design, draw.on_part, draw.near_robot, draw.valid
    fixed_t = tuple((float(x), float(y)) for x, y in fixed)
    f = None if field is None else (float(field[0]), float(field[1]))
    ctx = ClearanceContext(polygon, fixed_t, radius, float(settings.tolerance), f)
    todo = [(float(pts[i, 0]), float(pts[i, 1])) for i in np.flatnonzero(valid)]
    store = LabelCache(cache)
    labels, spent = _labels(ctx, todo, backend or SerialBackend(), store, on_verdict)
    points: list[SamplePoint] = []
    tasks: list[TrialTask] = []
    for i, c, lab in zip(np.flatnonzero(valid).tolist(), todo, labels):
        apart = lab.status in ("narrow", "undecided")
        margin = math.inf if lab.status == "caged" else max(lab.lower, 0.0) if math.isfinite(lab.lower) else 0.0
        point = SamplePoint(i, c, lab.status == "caged", None if lab.status == "caged" else EscapeKind.PATH, margin, undecided=apart,
                            gap=max(lab.upper - max(lab.lower, 0.0), 0.0) if apart else 0.0)
        points.append(point)
        tasks.extend(_tasks(point, lab, settings, phys, polygon, fixed, radius, f, len(tasks)))
    info = campaign_info(
        scenario, settings, domain, radius, (int(on_part.sum()), int((near_robot & ~on_part).sum())), len(tasks), design.to_dict(),
        theory=Theory.CLEARANCE.value, free=free, labels=(*fixed_names, free),
        theory_note=f"certified escape clearance (analytic.escape_clearance, tolerance {settings.tolerance:g} D)"
        + ("" if f is None else f" and escape energy under field ({f[0]:g}, {f[1]:g})"),
    )
    context = TrialContext(polygon, fixed_t, radius, phys, (*fixed_names, free))
    extra = {"labels": tuple(labels), "field": f, "label_cpu_seconds": spent, "labels_cached": store.hits, "labels_total": len(labels)}
    return Plan(info, settings, None, None, tuple(points), tuple(tasks), context, Theory.CLEARANCE, extra)


def _tasks(
    point: SamplePoint, lab: ClearanceLabel, settings: CampaignSettings, phys: PhysicsSettings, polygon: Polygon,
    fixed: np.ndarray, radius: float, field: tuple[float, float] | None, first: int,
) -> list[TrialTask]:
    """``trials`` theory-free trials, ``trials`` more under ``field``, the grown replay (escapes)."""
    i, c = point.index, point.c
    out = [
        TrialTask(first + j, i, c, TrialKind.RANDOM, j, trial_seed(settings.seed, 1, i, j), settings.max_time, captured=point.captured, shaker=settings.shaker)
        for j in range(settings.trials)
    ]
    if field is not None:
        out += [
            TrialTask(first + len(out) + j, i, c, TrialKind.GRAVITY, j, trial_seed(settings.seed, 5, i, j), settings.max_time,
                      captured=point.captured, shaker=settings.shaker, field=field)
            for j in range(settings.trials)
        ]
    if lab.status == "escapes" and lab.path is not None:
        grown = radius + max(lab.lower, 0.0) * (1.0 - GROWN_DELTA)
        sh = AdversarialShaker.from_pose_path(lab.path, np.vstack([fixed, np.asarray(c)[None, :]]))
        need = sh.planned_duration(polygon, phys)
        out.append(
            TrialTask(first + len(out), i, c, TrialKind.CERTIFICATE, 0, trial_seed(settings.seed, 2, i, 0), max(settings.max_time, need),
                      sh.poses, sh.translation, sh.path, radius=grown)
        )
    return out


# ---------------------------------------------------------------------------------- analysis
def clearance_rows(plan: Plan, records: Sequence[TrialRecord]) -> list[dict[str, Any]]:
    """One row per placement: its labels (clearance / D, energy / (g · D)) and what physics did.

    Keys: ``scenario``, ``point``, ``status``, ``clearance`` (lower / D; ``None`` when caged),
    ``clearance_upper``, ``energy_status``, ``energy`` (lower / (g D); ``None`` when infinite or
    no field), ``shake`` and ``shake_escaped`` (valid theory-free trials and escapes),
    ``gravity`` and ``gravity_escaped``, ``replay`` (the grown replay's outcome or ``None``).
    """
    labels: Sequence[ClearanceLabel] = plan.extra["labels"]
    field = plan.extra.get("field")
    D = plan.info.diameter
    gD = D * (math.hypot(*field) if field else 1.0)
    by_point: dict[int, list[TrialRecord]] = {}
    for r in records:
        by_point.setdefault(r.point, []).append(r)
    rows = []
    for p, lab in zip(plan.points, labels):
        rs = [r for r in by_point.get(p.index, []) if not r.invalid]
        shake = [r for r in rs if r.kind == TrialKind.RANDOM]
        grav = [r for r in rs if r.kind == TrialKind.GRAVITY]
        rep = [r for r in by_point.get(p.index, []) if r.kind == TrialKind.CERTIFICATE]
        rows.append({
            "scenario": plan.info.scenario,
            "point": p.index,
            "status": lab.status,
            "clearance": None if lab.status == "caged" else max(lab.lower, 0.0) / D if math.isfinite(lab.lower) else 0.0,
            "clearance_upper": None if not math.isfinite(lab.upper) else lab.upper / D,
            "energy_status": lab.energy_status,
            "energy": None if not math.isfinite(lab.energy_lower) else lab.energy_lower / gD,
            "shake": len(shake),
            "shake_escaped": sum(r.escaped for r in shake),
            "gravity": len(grav),
            "gravity_escaped": sum(r.escaped for r in grav),
            "replay": rep[0].outcome if rep else None,
        })
    return rows


def _band(value: float | None, edges: Sequence[float], none_label: str) -> str:
    if value is None:
        return none_label
    for lo, hi in zip(edges[:-1], edges[1:]):
        if lo <= value < hi:
            return f"{100 * lo:g}-{100 * hi:g}%" if math.isfinite(hi) else f">={100 * lo:g}%"
    return f"{100 * edges[0]:g}-{100 * edges[1]:g}%"


def _bands(rows: Sequence[dict[str, Any]], value: str, n: str, k: str, edges: Sequence[float], none_label: str, first: Sequence[str]) -> dict[str, Any]:
    order = [*first, *(_band(lo, edges, none_label) for lo in edges[:-1])]
    acc: dict[str, list[int]] = {b: [0, 0, 0] for b in order}
    for r in rows:
        if not r[n]:
            continue
        b = "narrow" if value == "clearance" and r["status"] == "narrow" else _band(r[value], edges, none_label)
        a = acc.setdefault(b, [0, 0, 0])
        a[0] += 1
        a[1] += int(r[n])
        a[2] += int(r[k])
    out = {}
    for b, (places, trials, esc) in acc.items():
        lo, hi = wilson(esc, trials)
        out[b] = {"placements": places, "trials": trials, "escaped": esc, "rate": esc / trials if trials else None, "wilson95": [lo, hi]}
    return out


def clearance_analysis(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The quality check over ``rows`` (:func:`clearance_rows`, one or several campaigns pooled).

    Returns
    -------
    dict
        ``clearance``: Spearman's ρ between the certified clearance (caged ranked lowest, narrow
        at 0, else ``lower / D``) and the per-placement escape rate of the theory-free trials,
        its Fisher-z 95 % interval and ``n``; ``clearance_escaping``: the same over the
        ``escapes`` placements only; ``by_band``: escape rate per clearance band with
        Wilson 95 % intervals over trials. ``energy`` (when rows carry gravity trials): the same
        for the escape energy (``lower / (g D)``, infinite ranked highest) and the escape rate
        under the field. ``replay``: grown replays escaped / run. ``sentences``: the plain reading.
        ``rows``: the rows themselves (so that campaigns can be pooled from their reports).
    """
    shaken = [r for r in rows if r["shake"]]
    x = [(-1.0 if r["status"] == "caged" else float(r["clearance"])) for r in shaken]
    y = [r["shake_escaped"] / r["shake"] for r in shaken]
    rho, lo, hi = _nan_none(spearman(x, y))
    out: dict[str, Any] = {
        "placements": len(rows),
        "scenarios": sorted({r["scenario"] for r in rows}),
        "status_counts": {s: sum(r["status"] == s for r in rows) for s in ("caged", "narrow", "escapes", "undecided")},
        "clearance": {"n": len(shaken), "spearman": rho, "ci95": [lo, hi]},
        "by_band": _bands(rows, "clearance", "shake", "shake_escaped", CLEARANCE_BANDS, "caged", ("caged", "narrow")),
    }
    esc = [r for r in shaken if r["status"] == "escapes"]
    erho_, elo_, ehi_ = _nan_none(spearman([float(r["clearance"]) for r in esc], [r["shake_escaped"] / r["shake"] for r in esc]))
    out["clearance_escaping"] = {"n": len(esc), "spearman": erho_, "ci95": [elo_, ehi_]}
    grav = [r for r in rows if r["gravity"]]
    if grav:
        ex = [math.inf if r["energy"] is None else float(r["energy"]) for r in grav]
        finite = [v for v in ex if math.isfinite(v)]
        top = (max(finite) if finite else 0.0) + 1.0
        ex = [top if math.isinf(v) else v for v in ex]
        ey = [r["gravity_escaped"] / r["gravity"] for r in grav]
        erho, elo, ehi = _nan_none(spearman(ex, ey))
        out["energy"] = {
            "n": len(grav), "spearman": erho, "ci95": [elo, ehi],
            "by_band": _bands(grav, "energy", "gravity", "gravity_escaped", ENERGY_BANDS, "infinite", ("infinite",)),
        }
        fin = [(float(r["energy"]), r["gravity_escaped"] / r["gravity"]) for r in grav if r["energy"] is not None]
        frho, flo, fhi = _nan_none(spearman([a for a, _ in fin], [b for _, b in fin]))
        out["energy_finite"] = {"n": len(fin), "spearman": frho, "ci95": [flo, fhi], "distinct_energies": len({a for a, _ in fin})}
        gx = [(-1.0 if r["status"] == "caged" else float(r["clearance"])) for r in grav]
        grho, glo, ghi = _nan_none(spearman(gx, ey))
        out["clearance_under_field"] = {"n": len(grav), "spearman": grho, "ci95": [glo, ghi]}
    reps = [r["replay"] for r in rows if r["replay"] is not None]
    out["replay"] = {"run": len(reps), "escaped": sum(o == "escaped" for o in reps), "failed": [
        {"scenario": r["scenario"], "point": r["point"], "outcome": r["replay"]} for r in rows if r["replay"] not in (None, "escaped")
    ]}
    out["sentences"] = _sentences(out)
    out["rows"] = [dict(r) for r in rows]
    return out


def _nan_none(t: tuple[float, float, float]) -> tuple[float | None, float | None, float | None]:
    """JSON has no NaN: an undefined ρ (no spread) is ``None``."""
    return tuple(None if math.isnan(v) else v for v in t)  # type: ignore[return-value]


def _fmt_rho(d: Mapping[str, Any]) -> str:
    rho, (lo, hi) = d["spearman"], d["ci95"]
    if rho is None:
        return f"undefined (n = {d['n']}: no spread)"
    return f"{rho:+.3f} [{lo:+.3f}, {hi:+.3f}] (n = {d['n']} placements)"


def _sentences(a: Mapping[str, Any]) -> list[str]:
    s = [
        f"Spearman's rho, certified escape clearance vs theory-free escape rate: {_fmt_rho(a['clearance'])}, 95 % Fisher-z interval "
        "(caged placements ranked lowest).",
        f"The same over the escaping placements only (the partial-caging claim): {_fmt_rho(a['clearance_escaping'])}.",
    ]
    if "energy" in a:
        s.append(f"Spearman's rho, escape energy vs escape rate under the field: {_fmt_rho(a['energy'])} (caged at every energy ranked highest).")
        ef = a["energy_finite"]
        s.append(f"The same over the placements with a finite escape energy: {_fmt_rho(ef)}, {ef['distinct_energies']} distinct energies.")
    rep = a["replay"]
    s.append(f"Widest escape path replayed with every robot grown by lower·(1 − {GROWN_DELTA:g}): {rep['escaped']}/{rep['run']} escaped.")
    return s
