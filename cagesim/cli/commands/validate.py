"""``cagesim validate``: Monte-Carlo cross-validation of a scenario's analytic verdicts.

Samples placements of the free robot (``--free``, default ``c``), judges each analytically —
Erickson's capture region for a convex part with ``a``, ``b`` touching and ``c`` free, the
general cage verifier for everything else (``--theory``) — shakes each in physics (plus one
replay of the analytic escape per escaping sample), and prints the confusion matrix,
contradictions, escape discovery rates, orientation-bound violations, undecided samples,
invalid trials and throughput. Everything goes into one MCAP log; the report (JSON + PNGs)
into a folder.
"""

from __future__ import annotations

import argparse
import math
import signal
from pathlib import Path
from typing import Any

from cagesim.cli.console import ProgressBar, console, err_console, print_json, seed_arg, table
from cagesim.cli.paths import LOGS
from cagesim.validation.report import ValidationReport

__all__ = ["register", "run", "print_report", "report_renderables"]

_ROWS = 10  # rows shown per findings table


def register(sub: Any) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "validate",
        help="cross-validate the analytic cage verdicts against physics (Monte Carlo)",
        description=(
            "Sample placements of the free robot (--free, default c), judge each analytically (Erickson's capture "
            "region for convex parts with a, b touching and c free, else the general cage verifier), run K theory-free "
            "shaking trials per sample plus one replay of the analytic escape per escaping sample, and compare. "
            "Runs in-process, on a local process pool (--workers) or on Ray (--ray [ADDRESS])."
        ),
    )
    p.add_argument("scenario", metavar="SCENARIO", help="scenario file (TOML): any part, any robots")
    p.add_argument("--free", metavar="NAME", help="the sampled robot: a, b, c or others.K (default: [validation] free or c)")
    p.add_argument(
        "--theory", choices=["auto", "erickson", "cage", "clearance", "energy"],
        help="analytic side: erickson (capture region), cage (analytic.verify_cage), clearance (the certified escape clearance "
        "and, with --field, escape energy: the quality check), energy (the energy campaign: as --field, under the scenario's "
        "[energy] field unless --field X,Y is given) or auto (erickson where it applies; default)",
    )
    p.add_argument("--tolerance", type=float, metavar="F", help="the cage verifier's tolerance, fraction of D (default 0.01); with --field: escape_energy's, fraction of g D")
    p.add_argument(
        "--field", nargs="?", const="scenario", default=None, metavar="X,Y",
        help="energy campaign under a constant field X,Y (e.g. 0,-1 or -1,0; alone: the scenario's [energy] field, else 0,-1 as for `cagesim energy`): "
        "energy-budgeted trials below lower·(1-δ) and above upper·(1+δ) of analytic.escape_energy",
    )
    p.add_argument(
        "--placements", metavar="HOW",
        help="with --field: the placements of the free robot the energy campaign sweeps: scenario (default), sample (--samples draws near the part) or grid:N (an energy map's N x N samples)",
    )
    p.add_argument("--label-cache", metavar="DIR", help="with --theory clearance: folder caching the clearance labels (default logs/cache/clearance)")
    p.add_argument("--samples", type=int, metavar="N", help="positions of c to sample (default: [sampling] samples or 400)")
    p.add_argument("--trials", type=int, metavar="K", help="random-shaking trials per sample (default: [validation] trials or 2)")
    p.add_argument("--seed", type=seed_arg, metavar="S", help="run seed (default: [validation] seed or 0)")
    p.add_argument("--max-time", type=float, metavar="T", help="simulated time per theory-free trial (default: [validation] max_time or 6)")
    from cagesim.physics.shakers_theory_free import DEFAULT_SHAKER, SHAKERS

    p.add_argument(
        "--shaker", choices=list(SHAKERS), metavar="NAME",
        help=f"theory-free shaker: {', '.join(SHAKERS)} (default: [validation] shaker or {DEFAULT_SHAKER}; random: the baseline)",
    )
    p.add_argument(
        "--uniform-share", type=float, metavar="F",
        help="share of samples drawn uniformly over the domain, the rest in margin bands around the region boundary (default 0.3; 1: uniform only)",
    )
    p.add_argument(
        "--stress", action=argparse.BooleanOptionalAction, default=None,
        help="extra, longer trials (strongest shaker) for captured samples within 2 %% D of the boundary (default: [validation] stress or off)",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="W", help="local worker processes (default: all cores; 1: in-process)")
    where.add_argument(
        "--ray", nargs="?", const="", default=None, metavar="ADDRESS",
        help="run on Ray: a local instance, or the cluster at ADDRESS (HOST:PORT or auto); needs the cluster extra",
    )
    p.add_argument("--log", metavar="FILE", help="MCAP log to write (default: logs/validate-<scenario>.mcap)")
    p.add_argument("--report", metavar="DIR", help="report folder (default: logs/validate-<scenario>/)")
    p.add_argument("--resume", action="store_true", help="continue the campaign recorded in --log, running only what is missing")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    from cagesim.errors import UsageError
    from cagesim.scenario import Scenario
    from cagesim.validation.backends import make_backend

    for name in ("samples", "trials", "workers"):
        v = getattr(args, name)
        if v is not None and v < 1:
            raise UsageError(f"--{name} must be >= 1, got {v}")
    if args.seed is not None and args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    if args.max_time is not None and not (args.max_time > 0 and math.isfinite(args.max_time)):
        raise UsageError(f"--max-time must be a number > 0, got {args.max_time}")
    if args.tolerance is not None and not (0 < args.tolerance < 1):
        raise UsageError(f"--tolerance must be in (0, 1) (a fraction of D), got {args.tolerance}")
    if args.uniform_share is not None and not 0.0 <= args.uniform_share <= 1.0:
        raise UsageError(f"--uniform-share must be in [0, 1], got {args.uniform_share}")
    scenario = Scenario.load(args.scenario)
    if args.theory == "energy":  # the energy campaign by its theory's name: the same as --field
        args.theory = None
        args.field = "scenario" if args.field is None else args.field
    if args.field is not None and args.theory != "clearance":
        return int(run_energy(args, scenario) or 0)
    if args.placements is not None:
        raise UsageError("--placements applies to energy campaigns (--field)")
    stem = _slug(scenario.name)
    log = Path(args.log) if args.log else LOGS / f"validate-{stem}.mcap"
    report_dir = Path(args.report) if args.report else LOGS / f"validate-{stem}"
    taken: list[str] = []
    if args.resume:
        # the campaign's own options, from its log, unless given on the command line
        from cagesim.validation.log import logged_settings

        logged = logged_settings(log)
        for name in ("samples", "trials", "seed", "max_time", "free", "theory", "tolerance"):
            if getattr(args, name) is None and name in logged:
                setattr(args, name, logged[name])
                taken.append(f"--{name.replace('_', '-')} {logged[name]}")
        if taken and not args.json:
            err_console.print(f"resume: options from {log}: {', '.join(taken)}", markup=False, highlight=False)
    backend = make_backend(args.workers, args.ray)
    notes: list[str] = []
    # a polite kill (SIGTERM: batch schedulers, `timeout`) finalises the log like Ctrl-C
    previous = signal.signal(signal.SIGTERM, _as_interrupt)
    interrupted = False
    try:
        report = run_validation(
            scenario,
            samples=args.samples,
            trials=args.trials,
            seed=args.seed,
            backend=backend,
            log=log,
            report_dir=report_dir,
            resume=args.resume,
            progress=not args.json,
            notes=notes,
            max_time=args.max_time,
            shaker=args.shaker,
            uniform_share=args.uniform_share,
            stress=args.stress,
            free=args.free,
            theory=args.theory,
            tolerance=args.tolerance,
            **_clearance_options(args),
        )
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        signal.signal(signal.SIGTERM, previous)
        backend.close(interrupted=interrupted)
    if args.json:
        out: dict[str, Any] = {"log": str(log), "report_dir": str(report_dir)}
        if args.resume:
            ran = int(report.throughput.trials)
            out["resume"] = {
                "log": str(log),
                "recovered_trials": int(report.trials_run) - ran,
                "ran_trials": ran,
                "planned_trials": int(report.trials_planned),
                "options_from_log": taken,
                "notes": notes,
            }
        out["report"] = report.to_dict()
        print_json(out)
        return 0
    print_report(report)
    console.print(f"log: {log}")
    console.print(f"report: {report_dir / 'report.json'} and pictures in {report_dir}/")
    return 0


def run_energy(args: argparse.Namespace, scenario: Any) -> int:
    """``validate --field``: an energy campaign (:func:`cagesim.validation.energy_campaign.validate_energy`)."""
    from analytic.field import parse_field
    from cagesim.errors import UsageError
    from cagesim.validation.backends import make_backend
    from cagesim.validation.energy_campaign import validate_energy

    if args.theory not in (None, "clearance"):
        raise UsageError("--theory does not apply to energy campaigns (--field); give --theory clearance for the quality check under a field")
    for name in ("shaker", "uniform_share", "stress"):
        if getattr(args, name) not in (None, False):
            raise UsageError(f"--{name.replace('_', '-')} does not apply to energy campaigns (--field)")
    if args.placements is None and args.free is not None:
        raise UsageError("--free moves a robot over a sweep: give --placements sample or grid:N with it (energy campaigns, --field)")
    field = None if args.field == "scenario" else parse_field(args.field, where="--field", nonzero=True)
    stem = _slug(scenario.name)
    log = Path(args.log) if args.log else LOGS / f"validate-energy-{stem}.mcap"
    report_dir = Path(args.report) if args.report else LOGS / f"validate-energy-{stem}"
    options: dict[str, Any] = {}
    if args.trials is not None:
        options["trials"] = args.trials
    if args.seed is not None:
        options["seed"] = args.seed
    if args.max_time is not None:
        options["max_time"] = args.max_time
    if args.tolerance is not None:
        options["tolerance"] = args.tolerance
    if args.samples is not None:
        options["samples"] = args.samples
    if args.free is not None:
        options["free"] = args.free
    if args.placements is not None:
        options["placements"] = args.placements
    if args.resume and not log.exists():
        raise UsageError(f"--resume: no such log {log} (nothing to resume; run without --resume to start the campaign)")
    backend = make_backend(args.workers, args.ray)
    previous = signal.signal(signal.SIGTERM, _as_interrupt)
    interrupted = False
    try:
        with ProgressBar(f"energy campaign {scenario.name}", enabled=not args.json) as bar:

            def show(e: Any) -> None:
                label = "escape energies" if e.phase == "analytic" else f"escapes {e.escapes}"
                bar(e.done, e.total, label, e.note)

            report = validate_energy(
                scenario, field, backend=backend, log=log, report_dir=report_dir, resume=args.resume, progress=show, **options,
            )
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        signal.signal(signal.SIGTERM, previous)
        backend.close(interrupted=interrupted)
    png = None
    try:
        from cagesim.plots.energy_campaign import plot_energy_campaign

        png = plot_energy_campaign(report_dir / "energy_campaign.png", report)
    except OSError as exc:
        raise UsageError(f"cannot write the picture in {report_dir}: {exc.strerror or exc}") from None
    if args.json:
        print_json({"log": str(log), "report_dir": str(report_dir), "png": str(png), "report": report.to_dict()})
        return 0
    print_energy_report(report)
    console.print(f"log: {log}")
    console.print(f"report: {report_dir / 'energy_report.json'} and {png}")
    return 0


def _clearance_options(args: argparse.Namespace) -> dict[str, Any]:
    """``field`` and ``label_cache`` for ``--theory clearance`` (nothing for the other theories)."""
    if args.theory != "clearance":
        return {}
    from analytic.field import parse_field

    field = None
    if args.field is not None:
        field = (0.0, -1.0) if args.field == "scenario" else parse_field(args.field, where="--field", nonzero=True)
    return {"field": field, "label_cache": Path(args.label_cache) if args.label_cache else LOGS / "cache" / "clearance"}


def print_energy_report(report: Any, out: Any = None) -> None:
    """An energy campaign's report as a table and lines."""
    out = out or console
    lo = "∞" if math.isinf(report.lower) else f"{report.lower:.5g}"
    up = "∞" if math.isinf(report.upper) else f"{report.upper:.5g}"
    out.print(
        f"{report.scenario}: field ({report.field[0]:g}, {report.field[1]:g}), escape energy {report.status}: lower {lo}, upper {up} "
        f"(per unit mass; physics radius {report.radius:.4g})"
    )
    rows = []
    for s in report.levels:
        lo95, hi95 = s.wilson95
        rows.append([
            s.level.side, f"{s.level.e_inject:.5g}", f"{s.level.factor:g}×", f"{s.shaking_escapes}/{s.shaking}",
            f"{100 * s.escape_rate:.0f} % [{100 * lo95:.0f}–{100 * hi95:.0f}]", s.replay or "—", s.invalid, f"{s.max_slack:.2g}",
        ])
    out.print(table(
        "Energy-budgeted trials per level (escaped: theory-free shaking; replay: the upper bound's path)",
        ["side", "E_inject", "× ref", "escaped", "rate [95 % CI]", "replay", "invalid", "slack"],
        rows,
    ))
    out.print(
        f"δ measured {report.delta:.4g} (levels placed with δ₀ = {report.delta_nominal:g}{'' if report.delta_ok else '; EXCEEDED — the levels below may be within reach'}); "
        f"escapes below lower·(1 − δ): {report.escapes_below} (goal 0); contradictions (escape with E_inject < lower): {len(report.contradictions)}"
    )
    rr, sr = report.replay_escape_rate, report.shaking_escape_rate_above
    out.print(
        f"above upper·(1 + δ): path replays escaped {'—' if rr is None else f'{100 * rr:.0f} %'}, "
        f"theory-free shaking escaped {'—' if sr is None else f'{100 * sr:.0f} %'} of its trials"
    )
    rates = (report.power or {}).get("rates_above") or {}
    if rates:
        out.print(table(
            "What '0 escapes below the lower bound' is worth: theory-free escape rate above upper·(1 + δ₀), Wilson 95 %",
            ["level", "escaped", "rate [95 % CI]"],
            [[k, f"{r['escaped']}/{r['trials']}", "—" if not r["trials"] else f"{100 * r['rate']:.0f} % [{100 * r['wilson95'][0]:.0f}, {100 * r['wilson95'][1]:.0f}]"]
             for k, r in rates.items()],
        ))
        out.print(report.power["sentence"])
    if len(report.placements) > 1:
        out.print(f"{len(report.placements)} placements of the free robot swept (bounds per placement in the JSON report)")
    for c in report.contradictions[:_ROWS]:
        out.print(f"CONTRADICTION: trial {c.trial_id} (seed {c.seed}, {c.shaker}) escaped at t = {c.escape_time} with E_inject {c.e_inject:.5g} < lower")


def run_validation(scenario: Any, *, progress: bool, notes: list[str] | None = None, **options: Any) -> ValidationReport:
    """:func:`cagesim.validation.run.validate` with a progress bar on stderr (when ``progress``)
    and its resume errors phrased with the command's options; ``notes`` collects the
    campaign's messages (what a resume recovered, a log cut short)."""
    from cagesim.errors import CampaignMismatchError, UsageError
    from cagesim.validation.run import CampaignProgress, validate

    with ProgressBar(f"validate {scenario.name}", enabled=progress) as bar:

        def show(event: CampaignProgress) -> None:
            if event.note and notes is not None:
                notes.append(event.note)
            if event.phase == "analytic":
                bar(event.done, event.total, "analytic verdicts (verify_cage)", event.note)
            else:
                bar(event.done, event.total, f"escapes {event.escapes}", event.note)

        try:
            return validate(scenario, progress=show, **options)
        except CampaignMismatchError as exc:
            option = "the scenario" if exc.field == "scenario" else f"--{exc.field.replace('_', '-')}"
            raise UsageError(
                f"--resume: {exc.path} records a different campaign ({option} differs: "
                f"{_short(exc.logged)} in the log, {_short(exc.requested)} requested); "
                "use the same scenario, --samples, --trials and --seed, or a new --log"
            ) from None


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:39] + "…"


def _as_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def _slug(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in name).strip("-") or "scenario"


def _pct(rate: Any) -> str:
    return "—" if rate is None else f"{100 * rate:.1f} %"


def _rate_cells(r: Any) -> list[Any]:
    total, escaped, rate = r
    return [f"{escaped}/{total}", _pct(rate)]


def print_report(report: ValidationReport, out: Any = None) -> None:
    """Print a validation report as tables (on ``out``, default stdout)."""
    out = out or console
    for item in report_renderables(report):
        out.print(item)


def report_renderables(report: ValidationReport) -> list[Any]:
    """The printed form of a report: rich tables and lines, in order (also used by ``cagesim review``)."""
    return [*_campaign_items(report), *_agreement_items(report), *_finding_items(report)]


def _campaign_items(report: ValidationReport) -> list[Any]:
    """What the campaign was: settings, samples, trials, throughput, status."""
    items: list[Any] = []
    info = report.info
    D = info.diameter
    tp = report.throughput
    cage = info.theory == "verify_cage"
    free = info.free
    und = report.undecided_points
    rows = [
        ["scenario", info.scenario],
        ["theory", info.theory_sentence().removeprefix("theory: ")],
        [f"samples of {free}", f"{info.samples} drawn, {report.points} valid, {info.skipped_polygon} inside P ⊕ disc(r), {info.skipped_robot} on a robot"],
        ["analytic", f"{report.captured_points} captured, {report.points - report.captured_points - und} not captured" + (f", {und} undecided (reported apart)" if cage else "")],
        ["trials", f"{report.trials_run}/{report.trials_planned} ({info.trials} theory-free per sample + 1 "
         + ("escape-path replay per escaping sample" if cage else "certificate replay per uncaptured sample")
         + (f" + {info.stress['trials']} stress trials of {info.stress['max_time']:g} T per captured sample within {100 * info.stress['margin']:g} % D of ∂X" if info.stress else "")
         + ")"],
        ["shaker", f"{info.shaker} (theory-free: sees only the world and the physics state)"],
        ["sampling", info.sampling_sentence()],
        ["physics radius", f"{info.radius:.4g} (D = {D:.4g})"],
        [f"domain of {free}", f"[{info.domain[0]:.4g}, {info.domain[2]:.4g}] × [{info.domain[1]:.4g}, {info.domain[3]:.4g}]"],
        ["seed / max time", f"{info.seed} / {info.max_time:g} T"],
    ]
    if tp.trials:
        rows.append(["throughput", f"{tp.trials} trials in {tp.wall_time:.1f} s = {tp.trials_per_second or 0:.1f} trials/s ({tp.backend}, {tp.workers} workers)"])
    if not report.complete:
        rows.append(["status", "INCOMPLETE: run again with --resume"])
    items.append(table("Validation campaign", ["item", "value"], rows))

    return items


def _agreement_items(report: ValidationReport) -> list[Any]:
    """Theory × physics per sample, and the escape discovery rates."""
    items: list[Any] = []
    conf = report.confusion
    items.append(
        table(
            "Theory × physics (samples)",
            ["analytic \\ physics", "escaped in some trial", "never escaped", "all trials invalid"],
            [
                ["captured", conf["captured"]["escaped"], conf["captured"]["never"], conf["captured"]["undecided"]],
                ["not captured", conf["not_captured"]["escaped"], conf["not_captured"]["never"], conf["not_captured"]["undecided"]],
            ]
            + ([["undecided (apart)", *(conf["undecided"][k] for k in ("escaped", "never", "undecided"))]] if "undecided" in conf and report.info.theory == "verify_cage" else []),
        )
    )

    disc = report.discovery
    kinds = list(disc["random"]["by_kind"])
    items.append(
        table(
            "Escape discovery on uncaptured samples (by escape kind)",
            ["kind", "theory-free shaking", "rate", "certificate replay", "rate"],
            [[k, *_rate_cells(disc["random"]["by_kind"][k]), *_rate_cells(disc["certificate"]["by_kind"][k])] for k in kinds]
            + [["all", *_rate_cells(disc["random"]["overall"]), *_rate_cells(disc["certificate"]["overall"])]],
        )
    )
    bands = list(disc["random"]["by_band"])
    items.append(
        table(
            "Escape discovery by margin to the region boundary (fraction of D)",
            ["margin", "theory-free shaking", "rate", "certificate replay", "rate", "contradictions"],
            [
                [b, *_rate_cells(disc["random"]["by_band"][b]), *_rate_cells(disc["certificate"]["by_band"].get(b, (0, 0, None))), report.contradictions_by_band.get(b, 0)]
                for b in bands
            ],
        )
    )
    per = disc["random"]["per_trial"]
    items.append(f"theory-free shaking ({report.info.shaker}): {per.escaped} of {per.total} trials on uncaptured samples escaped ({_pct(per.rate)})")
    items.extend(power_renderables(report))

    return items


def _finding_items(report: ValidationReport) -> list[Any]:
    """Contradictions, failed certificates, orientation-bound violations and invalid trials."""
    items: list[Any] = []
    strong = report.contradictions_at(0.01)
    items.append(
        f"contradictions (analytic captured, physics escaped): {len(report.contradictions)}"
        f" — {len(strong)} at margin ≥ 1 % of D"
    )
    if report.contradictions:
        items.append(
            table(
                None,
                ["sample", "c", "margin / D", "escaping trials", "log time (s)", "escape time (T)"],
                [
                    [x.point, f"({x.c[0]:.4g}, {x.c[1]:.4g})", f"{100 * x.margin_fraction:.3g} %", ",".join(map(str, x.trial_ids)),
                     ",".join(f"{t:.1f}" for t in x.log_times), ",".join(f"{t:.3g}" for t in x.escape_times)]
                    for x in report.contradictions[:_ROWS]
                ],
            )
        )
    items.append(f"failed {'escape-path' if report.info.theory == 'verify_cage' else 'certificate'} replays: {len(report.certificate_failures)}")
    if report.certificate_failures:
        items.append(
            table(
                None,
                ["sample", "c", "kind", "margin / D", "trial", "log time (s)", "outcome"],
                [
                    [f.point, f"({f.c[0]:.4g}, {f.c[1]:.4g})", f.escape_kind, _band_pct(f.margin_fraction), f.trial_id, f"{f.log_time:.1f}", f.outcome]
                    for f in sorted(report.certificate_failures, key=lambda f: -f.margin)[:_ROWS]
                ],
            )
        )
    if report.info.theory == "verify_cage":
        items.append("orientation-bound violations: not checked (orientation bounds are Erickson's theory; verify_cage proves capture without them)")
    else:
        items.append(
            f"orientation-bound violations: {len(report.orientation_violations)}"
            + (f" ({report.orientation_unchecked} captured samples within the penetration tolerance of the boundary not checked)"
               if report.orientation_unchecked else "")
        )
    if report.orientation_violations:
        items.append(
            table(
                None,
                ["sample", "trial", "visited θ", "[φ, ψ]", "tolerance", "excess (rad)", "log time (s)"],
                [
                    [v.point, v.trial_id, f"[{v.theta_min:.4g}, {v.theta_max:.4g}]", f"[{v.phi:.4g}, {v.psi:.4g}]", f"{v.tolerance:.3g}", f"{v.excess:.3g}", f"{v.log_time:.1f}"]
                    for v in sorted(report.orientation_violations, key=lambda v: -v.excess)[:_ROWS]
                ],
            )
        )
    if report.info.theory == "verify_cage":
        items.append(
            f"undecided samples (verify_cage at its tolerance; never counted as agreement): {report.undecided_points}"
            + (f" — physics escaped on {sum(u.physics == 'escaped' for u in report.undecided)}" if report.undecided else "")
        )
        if report.undecided:
            items.append(
                table(
                    None,
                    ["sample", report.info.free, "gap (length)", "physics", "escaping trials"],
                    [[u.point, f"({u.c[0]:.4g}, {u.c[1]:.4g})", f"{u.gap:.3g}", u.physics, ",".join(map(str, u.trial_ids)) or "—"] for u in report.undecided[:_ROWS]],
                )
            )
    items.append(f"invalid trials: {len(report.invalid_trials)}")
    if report.invalid_trials:
        items.append(table(None, ["trial", "sample", "kind", "reason"], [list(t) for t in report.invalid_trials[:_ROWS]]))
    return items


def _ci(row: Any) -> str:
    if not row or not row.get("total"):
        return "—"
    return f"{100 * row['found'] / row['total']:.0f} % [{100 * row['low']:.0f}, {100 * row['high']:.0f}]"


def power_renderables(report: ValidationReport) -> list[Any]:
    """The power section: discovery with Wilson 95 % intervals, captured samples at stake, escape times, statements."""
    pw = report.power
    if not pw:
        return []
    items: list[Any] = []
    rows = []
    for b in pw["bands"]:
        d, r = pw["discovery"].get(b), pw["rotation"].get(b)
        rows.append([b, f"{d['found']}/{d['total']}" if d else "—", _ci(d), f"{r['found']}/{r['total']}" if r else "—", _ci(r), pw["captured_by_band"].get(b, 0)])
    items.append(
        table(
            f"Power: theory-free discovery ({pw['shaker']}) by margin, Wilson 95 % intervals",
            ["margin / D", "found", "rate [95 % CI]", "rotation (ab, ac, bc)", "rate [95 % CI]", "captured samples at stake"],
            rows,
        )
    )
    kinds = pw["by_kind"]
    items.append("by escape kind: " + ", ".join(f"{k} {_ci(v)} (n={v['total']})" for k, v in kinds.items() if v["total"]))
    et = pw["escape_times"]
    if et["count"]:
        items.append(f"time to escape ({et['count']} theory-free escapes): median {et['median']:.3g} T, 90 % within {et['p90']:.3g} T, longest {et['max']:.3g} T (trials of {report.info.max_time:g} T)")
    for st in pw["statements"]:
        items.append(st["sentence"])
    imp = pw.get("implications") or []
    if imp:
        items.append(table(
            "What a wrong capture verdict would have cost: discovery at margin ≥ m, Wilson 95 %",
            ["margin ≥", "found", "rate [95 % CI]", "seen with probability ≥"],
            [[f"{100 * r['margin']:g} % D", f"{r['found']}/{r['total']}", _ci(r), "—" if not r["total"] else f"{math.floor(100 * r['low']) / 100:.2f}"] for r in imp],
        ))
        items.extend(r["sentence"] for r in imp if r["margin"] == 0.01)
    section = report.theory_section
    if section:
        items.extend(theory_section_renderables(section))
    return items


def theory_section_renderables(section: Any) -> list[Any]:
    """The clearance theory's own section: escape rate by certified clearance band, ρ, grown replays."""
    items: list[Any] = []
    bands = section.get("by_band") or {}
    rows = [
        [b, r["placements"], f"{r['escaped']}/{r['trials']}", "—" if r["rate"] is None else f"{100 * r['rate']:.0f} % [{100 * r['wilson95'][0]:.0f}, {100 * r['wilson95'][1]:.0f}]"]
        for b, r in bands.items() if r["trials"]
    ]
    if rows:
        items.append(table("Escape rate of theory-free shaking by certified escape clearance (/ D), Wilson 95 % over trials",
                           ["clearance", "placements", "escaped", "rate [95 % CI]"], rows))
    en = (section.get("energy") or {}).get("by_band") or {}
    rows = [
        [b, r["placements"], f"{r['escaped']}/{r['trials']}", "—" if r["rate"] is None else f"{100 * r['rate']:.0f} % [{100 * r['wilson95'][0]:.0f}, {100 * r['wilson95'][1]:.0f}]"]
        for b, r in en.items() if r["trials"]
    ]
    if rows:
        items.append(table("Escape rate under the field by escape energy (/ g D), Wilson 95 % over trials",
                           ["energy", "placements", "escaped", "rate [95 % CI]"], rows))
    items.extend(section.get("sentences") or [])
    return items


def _band_pct(fraction: float) -> str:
    return "—" if math.isinf(fraction) else f"{100 * fraction:.3g} %"

