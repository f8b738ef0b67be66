"""Build the real caging dataset of issue 19: font-glyph outlines × robot placements, on a local Ray instance.

The outlines are the one-contour glyphs of the fonts matplotlib ships
(:mod:`cagesim.datasets.glyphs`: DejaVu, STIX, Computer Modern; curves flattened, simplified to
``--simplify`` · D with the Hausdorff error measured). They are written as polygon files to
``OUT/parts/`` so that the dataset can be rebuilt, checked and extended with the plain CLI:

    cagesim dataset OUT/parts/*.toml --robots 3,4 --per-part N ... --out OUT/data --ray

Run (from the repository root)::

    python scenarios/build_real_dataset.py --out /tmp/glyph-caging --outlines 100 --per-part 10
    cagesim dataset --verify /tmp/glyph-caging/data --sample 50

``--resume`` continues an interrupted build (the same settings). Needs the ``dataset`` and
``cluster`` extras (pyarrow, ray); matplotlib (a runtime dependency) provides the fonts.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from cagesim.datasets import DatasetSettings, build_dataset, load_parts  # noqa: E402
from cagesim.datasets.glyphs import glyph_outlines  # noqa: E402


def write_parts(folder: Path, count: int, simplify: float) -> list[Path]:
    """The first ``count`` glyph outlines as polygon TOML files in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for g in glyph_outlines(count, tolerance=simplify):
        path = folder / f"{g.id}.toml"
        rows = ",\n".join(f"    [{x!r}, {y!r}]" for x, y in g.vertices.tolist())
        text = (
            f'name = "{g.id}"\n'
            f'description = "glyph U+{ord(g.char):04X} ({g.char!r}) of {g.font} (matplotlib mpl-data), em size 1, '
            f'simplified to a Hausdorff error of {g.hausdorff:.3g} D"\n\n[polygon]\nvertices = [\n{rows},\n]\n'
        )
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
        paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, required=True, help="folder: parts/ and data/ (the dataset) go there")
    ap.add_argument("--outlines", type=int, default=100, help="glyph outlines (default 100)")
    ap.add_argument("--per-part", type=int, default=1000, help="placements per outline and robot count (default 1000)")
    ap.add_argument("--robots", default="3,4", help="robot counts (default 3,4)")
    ap.add_argument("--measures", default="verdict,margin,clearance", help="labels (default verdict,margin,clearance)")
    ap.add_argument("--radius", type=float, default=0.025, help="robot radius in em units (default 0.025: above the physics floor of 0.02 D for glyphs with D < 1.25 em)")
    ap.add_argument("--design", default="near-contact", choices=["around", "near-contact"])
    ap.add_argument("--simplify", type=float, default=0.001, help="outline simplification, fraction of D (default 0.001)")
    ap.add_argument("--shard-rows", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2, help="CPUs of the local Ray instance (default 2)")
    ap.add_argument("--resume", action="store_true")
    args = ap.parse_args(argv)

    import ray

    from cagesim.validation.backends import RayBackend

    t0 = time.perf_counter()
    paths = write_parts(args.out / "parts", args.outlines, args.simplify)
    parts = load_parts(paths)
    verts = sorted(len(p.vertices) for p in parts)
    print(f"{len(parts)} glyph outlines, {verts[0]}–{verts[-1]} vertices (median {verts[len(verts) // 2]})", file=sys.stderr)
    settings = DatasetSettings(
        robots=tuple(int(k) for k in args.robots.split(",")),
        per_part=args.per_part,
        measures=tuple(m for m in args.measures.split(",") if m),
        radius=args.radius,
        design=args.design,
        seed=args.seed,
        shard_rows=args.shard_rows,
    )
    command = (
        f"cagesim dataset {shlex.quote(str(args.out / 'parts'))}/*.toml --robots {args.robots} --per-part {args.per_part} "
        f"--measures {args.measures} --radius {args.radius:g} --design {args.design} --shard-rows {args.shard_rows} "
        f"--seed {args.seed} --out {shlex.quote(str(args.out / 'data'))} --ray"
        f"  (built by: python scenarios/build_real_dataset.py {' '.join(shlex.quote(a) for a in (argv if argv is not None else sys.argv[1:]))})"
    )
    ray.init(num_cpus=args.workers, include_dashboard=False, log_to_driver=False)
    backend = RayBackend(workers=args.workers)
    last = [0.0]

    def progress(done: int, total: int, info: str) -> None:
        now = time.perf_counter()
        if now - last[0] > 30 or done == total:
            last[0] = now
            print(f"{done}/{total} rows  {info}  {now - t0:.0f} s", file=sys.stderr, flush=True)

    try:
        summary = build_dataset(parts, settings, args.out / "data", backend=backend, resume=args.resume, progress=progress, command=command)
    finally:
        backend.close()
        ray.shutdown()
    wall = time.perf_counter() - t0
    print(f"{summary.rows} rows in {summary.shards} shards ({summary.written} written now, {summary.skipped} kept) in {wall:.0f} s wall")
    print(f"card: {args.out / 'data' / 'README.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
