"""``cagesim cage``: is the part caged by all of the scenario's robots? A verdict with its proof."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

from analytic import cage_region, check_proof, verify_cage
from cagesim.cli.console import console, print_json, table
from cagesim.cli.paths import LOGS
from cagesim.errors import UsageError
from cagesim.scenario import Scenario

__all__ = ["register", "run", "verdict_summary"]

NAMES = ("a", "b", "c")


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "cage",
        help="decide whether the robots cage the part (any polygon, any number of robots)",
        description=(
            "Decide whether all of the scenario's robots (a, b, c and others) cage its polygon, convex or not: "
            "'captured' with a proof (bounded free cells over orientation slices, re-checked independently), "
            "'escapes' with a collision-free path of poses to a pose whose hull is clear of the robots, or "
            "'undecided' with the gap left at the tolerance. Draws the escape path or the proof cells; "
            "--region draws the placements of one more robot that cage."
        ),
    )
    p.add_argument("scenario", type=Path, help="scenario TOML file")
    p.add_argument("--tolerance", type=float, default=0.01, help="refinement tolerance, fraction of D (default 0.01)")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.add_argument("--png", type=Path, metavar="FILE", help="picture path (default logs/cage_<scenario>.png)")
    p.add_argument("--no-png", action="store_true", help="do not draw the picture")
    p.add_argument("--region", type=int, nargs="?", const=48, metavar="N", help="also rasterise the cage region of one more robot (N × N, default 48)")
    p.add_argument("--free", metavar="NAME", help="with --region: the robot whose placement varies (a, b, c or others.K); default: one more robot")
    p.add_argument(
        "--resume", action="store_true",
        help="with --region: keep the tiles an interrupted run saved in logs/cage_region_<scenario>.tiles/ and compute only the rest",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=1, help="processes for --region (default 1)")
    where.add_argument(
        "--ray", nargs="?", const="", default=None, metavar="ADDRESS",
        help="run --region's tiles on Ray: a local instance, or the cluster at ADDRESS (HOST:PORT or auto)",
    )
    p.set_defaults(func=run)
    return p


def _free_index(scenario: Scenario, name: str | None) -> int | None:
    if name is None:
        return None
    try:
        return scenario.robot_index(name)
    except ValueError:
        raise UsageError(f"--free {name!r} is not one of the scenario's robots ({', '.join(scenario.robot_names)})") from None


def tile_folder(scenario_path: Path) -> Path:
    """Where ``cage --region`` keeps finished tiles until the raster is complete."""
    return LOGS / f"cage_region_{Path(scenario_path).stem}.tiles"


def _region(scenario: Scenario, robots: np.ndarray, free: int | None, args: argparse.Namespace) -> tuple[Any, int]:
    """cage_region on the chosen backend (in-process, a process pool, or Ray), with a progress bar.

    Every finished tile is saved (atomically) in :func:`tile_folder`; Ctrl-C cancels the tiles
    in flight and kills the pool at once; ``--resume`` takes the saved tiles. Returns the
    region and the number of tiles taken from an earlier run.
    """
    from analytic.cage.region import TILE
    from cagesim.cli.console import ProgressBar
    from cagesim.validation.backends import RayBackend
    from cagesim.validation.tiles import TileRunner, TileStore, tile_pixels

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    N = args.region
    store = TileStore(tile_folder(args.scenario), resume=args.resume, layout=("tile", TILE))
    backend = RayBackend(address=args.ray or None) if args.ray is not None else None
    interrupted = False
    try:
        with ProgressBar(f"cage region {N}x{N}", enabled=not args.json) as bar:
            with TileRunner(
                args.workers, ray=backend, store=store, pixels=tile_pixels(N, TILE), total=N * N,
                progress=lambda done, total: bar(done, total, "pixels"),
            ) as runner:
                reg = cage_region(
                    scenario.polygon, robots, scenario.radius, free=free, resolution=N, tolerance=args.tolerance,
                    executor=runner,
                )
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        if backend is not None:
            backend.close(interrupted=interrupted)
    reused = store.reused
    store.remove()
    return reg, reused


def verdict_summary(scenario: Scenario, tolerance: float = 0.01, *, progress: bool = False) -> tuple[dict[str, Any], Any]:
    """Run :func:`analytic.verify_cage` on the scenario (a bar on stderr with ``progress``);
    returns (JSON-ready summary, verdict)."""
    robots = np.asarray(scenario.robots, dtype=float)
    if len(robots) == 0:
        raise UsageError(f"{scenario.path}: the scenario has no robots")
    t0 = time.perf_counter()
    from cagesim.cli.console import ProgressBar

    # the bar counts slice evaluations against the budget (the verifier usually ends before it)
    with ProgressBar("verify_cage", enabled=progress) as bar:
        v = verify_cage(scenario.polygon, robots, scenario.radius, tolerance=tolerance, progress=lambda d, t: bar(d, t, "evaluations"))
    t1 = time.perf_counter()
    checked = None
    if v.proof is not None:
        # minutes on 20,000 vertices: a bar over the slices rebuilt and checked
        with ProgressBar(f"check_proof ({v.slices} slices)", enabled=progress) as bar:
            checked = bool(check_proof(scenario.polygon, robots, scenario.radius, v.proof, progress=lambda d, t: bar(d, t, "slice steps")))
    t2 = time.perf_counter()
    out: dict[str, Any] = {
        "scenario": scenario.name,
        "path": scenario.path,
        "n": scenario.polygon.n,
        "convex": scenario.polygon.is_convex,
        "robots": robots.tolist(),
        "radius": scenario.radius,
        "status": v.status.value,
        "explanation": v.explain(),
        "clearance": v.clearance,
        "gap": v.gap,
        "slices": v.slices,
        "evaluations": v.evaluations,
        "proof_checked": checked,
        "path_poses": None if v.path is None else np.asarray(v.path).tolist(),
        "path_length": float(v.length) if v.path is not None else None,
        "seconds": {"verify": t1 - t0, "check_proof": t2 - t1},
    }
    return out, v


def run(args: argparse.Namespace) -> int:
    scenario = Scenario.load(args.scenario)
    if not (0 < args.tolerance < 1):
        raise UsageError(f"--tolerance must be in (0, 1), got {args.tolerance}")
    if args.region is not None and not (2 <= args.region <= 1024):
        raise UsageError(f"--region N must be between 2 and 1024, got {args.region}")
    if args.region is None and (args.free is not None or args.resume):
        raise UsageError(f"{'--free' if args.free is not None else '--resume'} needs --region (it applies to the cage region only)")
    if args.region is None and (args.workers != 1 or args.ray is not None):
        raise UsageError(f"{'--ray' if args.ray is not None else '--workers'} needs --region (the verdict runs in this process)")
    free = _free_index(scenario, args.free)
    if args.resume and not tile_folder(args.scenario).is_dir():  # fail before the verdict, not after it
        from cagesim.errors import ResumeError

        raise ResumeError(tile_folder(args.scenario), "no saved tiles there (nothing to resume; run once without --resume)")
    summary, v = verdict_summary(scenario, args.tolerance, progress=not args.json)
    stem = Path(args.scenario).stem
    if not args.no_png:
        from cagesim.plots.cage import plot_verdict

        png = args.png or LOGS / f"cage_{stem}.png"
        try:
            summary["png"] = str(plot_verdict(png, scenario.polygon.vertices, scenario.polygon.centroid, np.asarray(scenario.robots), scenario.radius, v, name=scenario.name,
                                                labels=scenario.robot_names))
        except OSError as exc:
            raise UsageError(f"cannot write the picture {png}: {exc.strerror or exc}") from None
    if args.region is not None:
        robots = np.asarray(scenario.robots, dtype=float)
        t = time.perf_counter()
        reg, reused = _region(scenario, robots, free, args)
        summary["region"] = {
            "resumed_tiles": reused,
            "resolution": reg.resolution,
            "bounds": list(reg.bounds),
            "captured": int(reg.mask.sum()),
            "undecided": int(reg.undecided.sum()),
            "invalid": int(reg.invalid.sum()),
            "queries": reg.queries,
            "seconds": time.perf_counter() - t,
        }
        if not args.no_png:
            from cagesim.plots.cage import plot_cage_region

            fixed = robots if free is None else np.delete(robots, free, axis=0)
            names = [n for i, n in enumerate(scenario.robot_names) if i != free]
            what = "one more robot" if free is None else f"robot {scenario.robot_names[free]}"
            summary["region"]["png"] = str(plot_cage_region(LOGS / f"cage_region_{stem}.png", scenario.polygon.vertices, fixed, scenario.radius, reg,
                                                            name=scenario.name, labels=names, free=what))
    if args.json:
        print_json(summary)
        return 0
    console.print(f"[bold]{scenario.name}[/bold]: {summary['explanation']}")
    rows = [
        ["part", f"{summary['n']} vertices, {'convex' if summary['convex'] else 'non-convex'}"],
        ["robots", f"{len(summary['robots'])} (radius {summary['radius']:.4g})"],
        ["verdict", summary["status"]],
        ["proof re-checked", {None: "—", True: "yes", False: "NO"}[summary["proof_checked"]]],
        ["clearance", f"{summary['clearance']:.4g}"],
        ["slices / evaluations", f"{summary['slices']} / {summary['evaluations']}"],
        *([["escape path", f"{len(summary['path_poses'])} poses, length {summary['path_length']:.4g} "
            f"({summary['path_length'] / scenario.polygon.diameter:.3g} D; translation + ρ·|Δθ|)"]] if summary["path_poses"] else []),
        ["time", f"{summary['seconds']['verify'] * 1e3:.1f} ms (+ {summary['seconds']['check_proof'] * 1e3:.1f} ms proof check)"],
    ]
    if "region" in summary:
        r = summary["region"]
        rows.append(["cage region", f"{r['resolution']}², {r['captured']} caging pixels, {r['undecided']} undecided ({r['seconds']:.1f} s)"])
        if r["resumed_tiles"]:
            rows.append(["resumed", f"{r['resumed_tiles']} tiles taken from the interrupted run"])
    console.print(table(f"Cage verdict of {scenario.name}", ["quantity", "value"], rows))
    for key in ("png",):
        if key in summary:
            console.print(f"picture: {summary[key]}")
    if "region" in summary and "png" in summary["region"]:
        console.print(f"region picture: {summary['region']['png']}")
    return 0
