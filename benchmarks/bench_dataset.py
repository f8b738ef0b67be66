"""Benchmark of ``cagesim dataset`` (issue 19): labelling throughput and the Ray speed-up.

1. **Throughput**: fully labelled configurations (verdict + margin + clearance) per CPU-second on
   ~100-vertex outlines (font glyphs of :mod:`cagesim.datasets.glyphs` with 80–130 vertices),
   k = 3 and 4, the ``around`` design (the partial-caging style "tools around the part"), radius
   0.025 em. Printed per measure set (verdict alone; + margin; + clearance), with the CPU time of
   the labelling process (``time.process_time``: a busy machine inflates wall time, not this),
   and the labelling cost of the partial-caging set of Welle, Varava et al. (19 M
   configurations) in core-hours at that rate. Goal: ≥ 20 per CPU-second.
2. **Ray**: the same ``build_dataset`` on a local Ray instance with 1 worker and with 2 workers;
   wall seconds, the speed-up (goal ≥ 1.8×) and whether the shards are byte-identical. The
   speed-up needs two idle cores: on a shared machine it is bounded by the CPU the instance
   gets, so the CPU seconds of the machine (``os.times`` of children are not visible to Ray's
   workers) are not printed; the reference workload time is.

Run: ``python benchmarks/bench_dataset.py`` (a few minutes) or ``--quick`` (about a minute on an
idle machine).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for p in (str(ROOT), str(ROOT / "benchmarks")):
    if p not in sys.path:
        sys.path.insert(0, p)

import numpy as np  # noqa: E402
from _reference import print_reference  # noqa: E402

from analytic import Polygon  # noqa: E402
from cagesim.datasets import DatasetPart, DatasetSettings, build_dataset, label_row  # noqa: E402
from cagesim.datasets.build import _vertices_hash  # noqa: E402
from cagesim.datasets.glyphs import glyph_outlines  # noqa: E402

PARTIAL_CAGING_CONFIGURATIONS = 19_000_000
GOAL_RATE = 20.0
GOAL_SPEEDUP = 1.8
RADIUS = 0.025


def hundred_vertex_parts(count: int) -> list[DatasetPart]:
    """``count`` glyph outlines with 80–130 vertices (simplified to 0.0003 D)."""
    out = []
    for g in glyph_outlines(400, tolerance=0.0003):
        if 80 <= len(g.vertices) <= 130:
            P = Polygon.from_points(g.vertices)
            out.append(DatasetPart(g.id, _vertices_hash(P.vertices), tuple((float(x), float(y)) for x, y in P.vertices)))
            if len(out) == count:
                return out
    raise SystemExit(f"only {len(out)} glyph outlines with 80-130 vertices")


def throughput(parts: list[DatasetPart], rows: int) -> None:
    print(f"\n1. labelling throughput: {len(parts)} glyph outlines of {min(len(p.vertices) for p in parts)}–"
          f"{max(len(p.vertices) for p in parts)} vertices, k = 3 and 4, {rows} placements each, design around, r = {RADIUS:g} em")
    sets = {
        "verdict": ("verdict",),
        "verdict + margin": ("verdict", "margin"),
        "verdict + margin + clearance": ("verdict", "margin", "clearance"),
    }
    print(f"{'labels':32s} {'rows':>5s} {'CPU s':>8s} {'wall s':>8s} {'per CPU-s':>10s} {'19 M configurations':>22s}")
    for name, measures in sets.items():
        s = DatasetSettings(robots=(3, 4), per_part=rows, measures=measures, radius=RADIUS, design="around")
        cpu = 0.0
        n = 0
        statuses: dict[str, int] = {}
        w0 = time.perf_counter()
        for part in parts:
            P = Polygon.from_points(np.array(part.vertices))
            for k in s.robots:
                for row in range(rows):
                    values, seconds = label_row(part, P, k, row, s)
                    cpu += seconds
                    n += 1
                    statuses[values["verdict"]] = statuses.get(values["verdict"], 0) + 1
        wall = time.perf_counter() - w0
        rate = n / cpu
        hours = PARTIAL_CAGING_CONFIGURATIONS / rate / 3600
        print(f"{name:32s} {n:5d} {cpu:8.1f} {wall:8.1f} {rate:10.2f} {hours:15.0f} core-h")
    print(f"verdicts: {statuses}")
    print(f"goal: >= {GOAL_RATE:g} fully labelled (verdict + margin + clearance) per CPU-second -> "
          f"{'met' if rate >= GOAL_RATE else 'NOT met'} ({rate:.2f}); 19 M configurations at the goal rate: "
          f"{PARTIAL_CAGING_CONFIGURATIONS / GOAL_RATE / 3600:.0f} core-h")


def ray_speedup(parts: list[DatasetPart], rows: int) -> None:
    from cagesim.validation.backends import RayBackend

    settings = DatasetSettings(robots=(3, 4), per_part=rows, measures=("verdict", "margin"), radius=RADIUS, design="around", shard_rows=2)
    total = len(parts) * 2 * rows
    print(f"\n2. Ray: build_dataset of {len(parts)} outlines x k 3,4 x {rows} placements = {total} rows (verdict + margin), "
          f"shards of {settings.shard_rows} rows")
    walls = {}
    shards = {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            backend = RayBackend(workers=workers)
            try:
                list(backend.imap(_noop, None, list(range(4 * workers)), batch_size=1))  # workers started before timing
                out = Path(tmp) / f"ray{workers}"
                t0 = time.perf_counter()
                build_dataset(parts, settings, out, backend=backend)
                walls[workers] = time.perf_counter() - t0
            finally:
                backend.close()
            shards[workers] = {p.name: p.read_bytes() for p in sorted((out / "shards").glob("*.parquet"))}
            print(f"{workers} Ray worker(s): {walls[workers]:.1f} s wall, {total / walls[workers]:.2f} rows/s")
    speed = walls[1] / walls[2]
    same = shards[1] == shards[2] and len(shards[1]) > 0
    print(f"speed-up 2 vs 1 worker: {speed:.2f}x (goal >= {GOAL_SPEEDUP:g}x: {'met' if speed >= GOAL_SPEEDUP else 'NOT met'}); "
          f"shards byte-identical: {same} ({len(shards[1])} shards)")


def _noop(context: object, task: int) -> int:
    return task


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer outlines and placements")
    ap.add_argument("--no-ray", action="store_true", help="skip the Ray part")
    args = ap.parse_args()
    print_reference()
    parts = hundred_vertex_parts(3 if args.quick else 8)
    throughput(parts, 2 if args.quick else 5)
    if not args.no_ray:
        ray_speedup(parts[:2] if args.quick else parts[:4], 4 if args.quick else 8)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
