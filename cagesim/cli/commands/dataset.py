"""``cagesim dataset``: certified caging labels for parts × robot placements, in Parquet shards."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from cagesim.cli.console import ProgressBar, console, print_json, seed_arg, table
from cagesim.errors import UsageError

__all__ = ["register", "run"]


def _counts(text: str) -> tuple[int, ...]:
    try:
        values = tuple(int(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected robot counts like 3,4, got {text!r}") from None
    if not values:
        raise argparse.ArgumentTypeError(f"expected robot counts like 3,4, got {text!r}")
    return values


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "dataset",
        help="label robot placements around parts with certified cage verdicts, margins, clearance and energy bounds (Parquet)",
        description=(
            "For every part (polygon TOML files, or drawings and masks cagesim import reads) and every robot "
            "count k, draw --per-part placements of k disc robots by a declared design, label each with "
            "verify_cage (capture proofs re-checked by check_proof, escape paths) and, as --measures asks, the "
            "certified margin of the last robot (free_robot_margin), bounds on the escape clearance "
            "(escape_clearance) and on the escape energy under --field (escape_energy), and write Parquet "
            "shards with a declared schema, a manifest and a dataset card with pictures to --out. Rows depend "
            "only on the seed: the same bytes in process, on a pool (--workers) or on Ray (--ray); --resume "
            "continues an interrupted run. --verify DIR re-derives a random --sample of a dataset's rows "
            "(proofs re-checked, escape paths replayed in physics, bounds recomputed) and exits 1 on a mismatch. "
            "Needs the optional extra: pip install 'cagesim[dataset]'."
        ),
    )
    p.add_argument("parts", nargs="*", type=Path, help="polygon files (or .svg/.dxf/.png parts)")
    p.add_argument("--out", type=Path, metavar="DIR", help="dataset folder (required unless --verify)")
    p.add_argument("--verify", type=Path, metavar="DIR", help="re-derive a random sample of the dataset in DIR; exit 1 on a mismatch")
    p.add_argument("--sample", type=int, default=20, metavar="N", help="rows --verify re-derives (default 20)")
    p.add_argument("--no-physics", action="store_true", help="--verify: do not replay escape paths in physics")
    p.add_argument("--robots", type=_counts, default=(3, 4), metavar="K[,K…]", help="robot counts (default 3,4)")
    p.add_argument("--per-part", type=int, default=100, metavar="N", help="placements per part and robot count (default 100)")
    p.add_argument(
        "--measures",
        default="verdict,margin",
        metavar="M[,M…]",
        help="labels: verdict, margin, clearance, energy (default verdict,margin; clearance and energy cost the most)",
    )
    p.add_argument("--field", metavar="X,Y", default="0,-1", help="constant field of the energy measure (default 0,-1)")
    p.add_argument("--radius", type=float, default=0.0, metavar="R", help="robot radius, part units (default 0: points)")
    p.add_argument("--design", default="around", choices=["around", "near-contact"], help="placement design (default around)")
    p.add_argument("--seed", type=seed_arg, default=0, help="dataset seed (default 0)")
    p.add_argument("--shard-rows", type=int, default=50, metavar="N", help="placements per shard (default 50)")
    p.add_argument("--tolerance", type=float, default=0.01, metavar="T", help="verify_cage tolerance, fraction of D (default 0.01)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="W", help="local worker processes (default: in process)")
    where.add_argument("--ray", nargs="?", const=True, default=None, metavar="ADDRESS", help="run on Ray (a local instance, or ADDRESS)")
    p.add_argument("--resume", action="store_true", help="continue the dataset in --out")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    if args.verify is not None:
        return _verify(args)
    from analytic.field import parse_field
    from cagesim.datasets import DatasetSettings, build_dataset, load_parts
    from cagesim.validation.backends import make_backend

    if not args.parts or args.out is None:
        raise UsageError("cagesim dataset needs PARTS… and --out DIR (or --verify DIR)")
    measures = tuple(m.strip() for m in args.measures.split(",") if m.strip())
    if "verdict" not in measures:
        measures = ("verdict", *measures)
    settings = DatasetSettings(
        robots=tuple(args.robots),
        per_part=args.per_part,
        measures=measures,
        radius=args.radius,
        design=args.design,
        seed=args.seed,
        shard_rows=args.shard_rows,
        tolerance=args.tolerance,
        field=parse_field(args.field, where="--field"),
    )
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers should be >= 1, got {args.workers}")
    parts = load_parts(args.parts)
    command = "cagesim " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:2] == ["dataset"] else ""
    backend = make_backend(args.workers, args.ray) if (args.workers or args.ray) else None
    with ProgressBar("labelling", enabled=not args.json) as bar:
        summary = build_dataset(
            parts, settings, args.out, backend=backend, resume=args.resume, progress=lambda d, t, info: bar(d, t, info), command=command
        )
    if backend is not None:
        backend.close()
    if args.json:
        print_json(summary)
        return 0
    rows = [[key.split("/")[0], key.split("/")[1], n] for key, n in sorted(summary.counts.items())]
    console.print(table(f"dataset {args.out} ({summary.rows} rows, {summary.shards} shards)", ["k", "verdict", "rows"], rows))
    console.print(
        f"{summary.written} shard(s) written, {summary.skipped} kept (resume), {summary.seconds:.1f} s; card: {args.out / 'README.md'}"
    )
    return 0


def _verify(args: argparse.Namespace) -> int:
    from cagesim.datasets.verify import verify_dataset
    from cagesim.validation.backends import make_backend

    if args.parts or args.out is not None:
        raise UsageError("--verify DIR takes no PARTS and no --out")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers should be >= 1, got {args.workers}")
    backend = make_backend(args.workers, args.ray) if (args.workers or args.ray) else None
    try:
        with ProgressBar("verifying", enabled=not args.json) as bar:
            report = verify_dataset(
                args.verify, sample=args.sample, seed=args.seed, physics=not args.no_physics, backend=backend,
                progress=lambda d, t, info: bar(d, t, info),
            )
    finally:
        if backend is not None:
            backend.close()
    if args.json:
        print_json(report)
        return 1 if report.mismatches else 0
    checks = ", ".join(f"{name} {n}" for name, n in report.checks.items())
    replays = ", ".join(f"{name} {n}" for name, n in sorted(report.replays.items())) or "none"
    console.print(f"verified {report.sampled} of {report.rows} rows of {args.verify} in {report.seconds:.1f} s")
    console.print(f"checks: {checks}")
    console.print(f"physics replays of escapes: {replays}")
    if report.mismatches:
        rows = [[m.part_id, m.k, m.row, m.check, m.stored, m.derived] for m in report.mismatches]
        console.print(table(f"{len(report.mismatches)} mismatch(es)", ["part", "k", "row", "check", "dataset", "re-derived"], rows))
        return 1
    console.print("no mismatch")
    return 0
