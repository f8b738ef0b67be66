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
        help="label robot placements around parts with certified cage verdicts and margins (Parquet)",
        description=(
            "For every part (polygon TOML files, or drawings and masks cagesim import reads) and every robot "
            "count k, draw --per-part placements of k disc robots by a declared design, label each with "
            "verify_cage (capture proofs re-checked by check_proof, escape paths) and the certified margin "
            "of the last robot (free_robot_margin), and write Parquet shards with a declared schema, a "
            "manifest and a dataset card to --out. Rows depend only on the seed: the same bytes in process, "
            "on a pool (--workers) or on Ray (--ray); --resume continues an interrupted run. "
            "Needs the optional extra: pip install 'cagesim[dataset]'."
        ),
    )
    p.add_argument("parts", nargs="+", type=Path, help="polygon files (or .svg/.dxf/.png parts)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="dataset folder")
    p.add_argument("--robots", type=_counts, default=(3, 4), metavar="K[,K…]", help="robot counts (default 3,4)")
    p.add_argument("--per-part", type=int, default=100, metavar="N", help="placements per part and robot count (default 100)")
    p.add_argument("--measures", default="verdict,margin", metavar="M[,M…]", help="verdict and/or margin (default verdict,margin)")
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
    from cagesim.datasets import DatasetSettings, build_dataset, load_parts
    from cagesim.validation.backends import make_backend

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
