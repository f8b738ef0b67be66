"""``cagesim review``: summarise a run log, draw a trial, re-check outcomes against the prediction."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any, Callable

from cagesim.cli.commands.validate import report_renderables
from cagesim.cli.console import ProgressBar, console, err_console, print_json, table
from cagesim.errors import UsageError
from cagesim.logs.format import LogError
from cagesim.validation.report import ValidationReport
from cagesim.validation.review import Review, SectionFunction, energy_section, review_log, review_to_dict, validation_section

#: The review sections this command asks for, in order (explicit: nothing registers itself).
SECTIONS: tuple[SectionFunction, ...] = (validation_section, energy_section)


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "review",
        help="summarise an MCAP run log, draw a trial, list disagreements with the prediction",
        description=(
            "Read a cagesim MCAP log (also one cut short by a crash): the scenario, settings and version it "
            "was made with, outcome counts, every logged outcome re-checked against the logged analytic "
            "prediction, and optionally a per-trial table and a picture (PNG) or animation (GIF) of one trial."
        ),
    )
    p.add_argument("log", type=Path, help="MCAP file written by cagesim")
    p.add_argument("--trials", action="store_true", help="print the per-trial table")
    p.add_argument("--trial", type=int, metavar="K", help="trial to draw (with --png or --gif)")
    p.add_argument("--png", type=Path, metavar="FILE", help="draw trial K's trajectory as fading outlines")
    p.add_argument("--gif", type=Path, metavar="FILE", help="animate trial K (pillow GIF)")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def _fmt(v: float | None, spec: str = ".4g") -> str:
    return "-" if v is None else format(v, spec)


def _num(v: Any) -> str:
    if v is None:
        return "∞"
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return str(v)
    return "∞" if math.isinf(v) else f"{v:.6g}"


def _vec(v: Any) -> str:
    if isinstance(v, (list, tuple)) and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        return "(" + ", ".join(f"{x:.4g}" for x in v) + ")"
    if isinstance(v, (list, tuple)):
        return f"{len(v)} items"
    return _num(v)


def describe_prediction(pred: dict[str, Any]) -> str:
    """One readable sentence for a logged prediction (never the raw dict).

    Examples
    --------
    >>> describe_prediction({"kind": "escape_energy", "status": "bounded", "lower": 0.18, "upper": 0.2,
    ...                      "field": [0.0, -1.0], "saddle": [0.5, 1.0, -0.785], "path_poses": 89, "radius": 0.03, "tolerance": 0.01})
    'escape energy bounded: in [0.18, 0.2] per unit mass under field (0, -1); saddle at (0.5, 1, -0.785); escape path of 89 poses; robot radius 0.03, tolerance 0.01 of g·D'
    """
    if pred.get("explanation") or pred.get("reason"):
        return str(pred.get("explanation") or pred.get("reason"))
    if pred.get("kind") == "escape_energy":
        parts = [f"escape energy {pred.get('status', '?')}: in [{_num(pred.get('lower'))}, {_num(pred.get('upper'))}] per unit mass"
                 + (f" under field {_vec(pred['field'])}" if "field" in pred else "")]
        if pred.get("saddle") is not None:
            parts.append(f"saddle at {_vec(pred['saddle'])}")
        if pred.get("path_poses"):
            parts.append(f"escape path of {pred['path_poses']} poses")
        extra = []
        if "radius" in pred:
            extra.append(f"robot radius {_num(pred['radius'])}")
        if "tolerance" in pred:
            extra.append(f"tolerance {_num(pred['tolerance'])} of g·D")
        if extra:
            parts.append(", ".join(extra))
        return "; ".join(parts)
    shown = [f"{k} {_vec(v) if isinstance(v, (list, tuple)) else _num(v)}" for k, v in pred.items() if not isinstance(v, dict)]
    return ", ".join(shown) if shown else "(empty)"


def print_review(rv: Review, trials: bool) -> None:
    """Human summary of a review (sections from other modules included)."""
    log = rv.log
    console.print(f"[bold]{rv.path}[/bold]: scenario {rv.scenario or '?'}, written by cagesim {rv.version or '?'}")
    if log.run.settings:
        s = log.run.settings
        console.print(
            f"physics: r = {s.get('radius', 0):.4g}, dt = {s.get('dt', 0):.3g} x {s.get('substeps', '?')} substeps, "
            f"penetration bound {s.get('penetration_bound', 0):.3g}, immobile bound {s.get('immobile_bound', 0):.3g}"
        )
    if isinstance(rv.prediction, dict):
        console.print(f"prediction: {describe_prediction(rv.prediction)}", markup=False)
    if log.truncated:
        console.print(
            f"[yellow]truncated[/yellow]: recovered {log.recovered_bytes} of {log.total_bytes} bytes, "
            f"{len(log.trials)} trial(s); lost: {log.lost}"
        )
    console.print(table("outcomes", ["outcome", "trials"], [(k, v) for k, v in rv.counts.items()]))
    if trials:
        rows = [
            (
                r.trial_id,
                r.seed if r.seed is not None else "-",
                r.outcome.value if r.outcome else "incomplete",
                _fmt(r.escape_time if r.escape_time is not None else r.sim_time, ".3g"),
                _fmt(r.theta_min, "+.2f"),
                _fmt(r.theta_max, "+.2f"),
                _fmt(r.max_penetration, ".1e"),
                r.logged_steps,
                r.agreement.value if r.agreement else "-",
            )
            for r in rv.rows
        ]
        cols = ["trial", "seed", "outcome", "time", "θ min", "θ max", "max pen", "logged", "check"]
        console.print(table("trials", cols, rows))
    if rv.disagreements:
        console.print(
            table(
                "disagreements with the prediction",
                ["trial", "seed", "outcome", "predicted", "check", "reason"],
                [(r.trial_id, r.seed, r.outcome.value if r.outcome else "-", r.predicted or "-", r.agreement.value if r.agreement else "-",
                  r.invalid_reason or "") for r in rv.disagreements],
            )
        )
        console.print(
            "contradiction: escaped although predicted captured; invalid: the trial broke the physics "
            "checks (penetration bound, step size, finite state) and confirms nothing"
        )
    n_agree, n_unc = rv.agreements.get("agree", 0), len(rv.unconfirmed)
    if n_unc:
        console.print(
            f"unconfirmed: {n_unc} trial(s) predicted not captured did not escape within the time limit — "
            "not a disagreement (an escape exists; random shaking need not find it)"
            + ("" if trials else "; --trials lists them")
        )
    if not rv.disagreements and n_agree + n_unc:
        console.print(
            "every outcome agrees with the prediction" if not n_unc
            else f"no disagreement with the prediction ({n_agree} agree, {n_unc} unconfirmed)"
        )
    again = [r.prediction_rederived for r in rv.rows if r.prediction_rederived is not None]
    if again:
        differ = [r.trial_id for r in rv.rows if r.prediction_rederived is False]
        if differ:
            console.print(
                f"[red]logged prediction differs from the one re-derived from the logged geometry[/red] "
                f"in trial(s) {', '.join(map(str, differ[:20]))}"
            )
        else:
            console.print(f"logged prediction re-derived from the logged geometry: consistent ({len(again)} trials)")
    for sec in rv.sections:
        if sec.columns:
            console.print(table(sec.title, list(sec.columns), [list(r) for r in sec.rows]))
        else:
            console.print(f"[bold]{sec.title}[/bold]")
        if isinstance(sec.data, ValidationReport):
            for item in report_renderables(sec.data):
                console.print(item)
        for line in sec.lines:
            console.print(line)


def draw(rv: Review, k: int, png: Path | None, gif: Path | None, progress: Callable[[int, int], None] | None = None) -> list[str]:
    """Draw trial ``k`` to ``png`` and/or ``gif``; returns the files written (``progress``: GIF frames)."""
    from cagesim.plots.trajectory import animate_trajectory, plot_trajectory

    try:
        t = rv.log.trial(k)
    except KeyError:
        ids = [t.trial_id for t in rv.log.trials]
        raise UsageError(f"--trial {k}: no such trial in the log (trials: {ids[:20]})") from None
    if "polygon" not in t.start:
        raise UsageError(f"trial {k} has no polygon in its start record (log written by an older cagesim)")
    notes = []
    if len(t.poses) == 0:
        campaign = bool(rv.log.topics.get("/validation/campaign"))
        why = (
            "validation logs carry trajectories only for findings (contradictions, failed certificates, "
            "orientation violations)"
            if campaign
            else "the log has no steps for it (written with --log-every 0)"
        )
        notes.append(f"trial {k} has no logged trajectory: {why}; the picture shows its start pose only")
    labels = t.start.get("labels")
    outcome = t.result.outcome.value if t.result else "incomplete"
    title = f"{rv.scenario or ''} trial {k} (seed {t.seed}): {outcome}"
    if notes:
        title += " - start pose only, no trajectory logged"
    args = (t.start["polygon"], t.start.get("robots", []), float(t.start.get("radius", 0.0)), t.poses[:, 1:4])
    out: list[str] = []
    for n in notes:
        err_console.print(f"note: {n}", markup=False, highlight=False, soft_wrap=True)
    if png:
        out.append(str(plot_trajectory(png, *args, labels=labels, title=title, region=rv.log.run.region)))
    if gif:
        out.append(str(animate_trajectory(gif, *args, t.poses[:, 0], labels=labels, title=title, region=rv.log.run.region,
                                          progress=progress)))
    return out


def run(args: argparse.Namespace) -> int:
    if (args.png or args.gif) and args.trial is None:
        raise UsageError("--png/--gif need --trial K")
    try:
        rv = review_log(args.log, sections=SECTIONS)
    except LogError as exc:
        raise UsageError(str(exc)) from None
    written: list[str] = []
    if args.trial is not None and (args.png or args.gif):
        if args.gif:
            with ProgressBar(f"trial {args.trial}: GIF frames", enabled=not args.json) as bar:
                written = draw(rv, args.trial, args.png, args.gif, progress=bar)
        else:
            written = draw(rv, args.trial, args.png, None)
    if args.json:
        out = review_to_dict(rv)
        out["written"] = written
        print_json(out)
        return 0
    print_review(rv, args.trials)
    for w in written:
        console.print(f"wrote {w}")
    return 0
