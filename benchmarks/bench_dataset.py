"""Benchmark of ``cagesim dataset`` (issue 19): labelling throughput, old code beside new, and the Ray speed-up.

1. **Throughput**: fully labelled configurations (verdict + margin + clearance) per CPU-second on
   ~100-vertex outlines (font glyphs of :mod:`cagesim.datasets.glyphs` with 80–130 vertices),
   k = 3 and 4, the ``around`` design (the partial-caging style "tools around the part"), radius
   0.025 em, the rows of one part labelled in sequence as the dataset builder does (one shared
   :class:`analytic.cage.Part` per part). Printed per measure set (verdict alone; + margin;
   + clearance at the dataset's default tolerance, 1 % of D, and at ``escape_clearance``'s own
   default, 0.5 % of D), for the old code (:data:`BASELINE`, run by ``_baseline.py`` in a
   subprocess on the same rows) and the new, with the CPU time of the labelling process
   (``time.process_time``: a busy machine inflates wall time much more than this), and the
   labelling cost of the partial-caging set of Welle, Varava et al. (19 M configurations) in
   core-hours at that rate. Goal: ≥ 20 per CPU-second.
2. **Ray**: the same ``build_dataset`` (full labels, shards of ``--shard-rows``) on a local Ray
   instance with 1 worker and with 2 workers, workers started and their imports done before the
   clock starts; wall seconds, the speed-up (goal ≥ 1.8×), whether the shards are
   byte-identical, and per worker process the shards, CPU seconds, busy and idle wall seconds
   (:attr:`cagesim.datasets.DatasetSummary.work`). The speed-up needs two idle cores: on a
   shared machine it is bounded by the CPU the instance gets (the idle column shows the loss
   to scheduling; the rest is the machine).
3. **The real dataset** (``scenarios/build_real_dataset.py``: 100 glyph outlines × 1,000
   placements × k = 3, 4, design near-contact, r = 0.025 em): a sample of its rows labelled
   here, and the time the whole of it would take on 2 cores at that rate.

Run: ``python benchmarks/bench_dataset.py`` (about 3 minutes on an idle machine) or ``--quick``
(about a minute); ``--no-ray`` / ``--no-baseline`` skip parts, ``--old-fine`` adds the old code at
0.5 % D, ``--ray-rows N`` sizes the Ray workload.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Mapping

ROOT = Path(__file__).resolve().parents[1]
for p in (str(ROOT), str(ROOT / "benchmarks")):
    if p not in sys.path:
        sys.path.insert(0, p)

import numpy as np  # noqa: E402
from _reference import print_reference  # noqa: E402

from analytic import Polygon  # noqa: E402
from cagesim.datasets import (  # noqa: E402
    DatasetPart,
    DatasetSettings,
    build,  # noqa: E402
    build_dataset,
    label_row,
)
from cagesim.datasets.build import _vertices_hash, shared_part  # noqa: E402
from cagesim.datasets.glyphs import glyph_outlines  # noqa: E402

PARTIAL_CAGING_CONFIGURATIONS = 19_000_000
GOAL_RATE = 20.0
GOAL_SPEEDUP = 1.8
RADIUS = 0.025
#: The old code: main before this round (the labels computed apart: the margin's verdict, then the clearance
#: search with its own verifier run). (The project-wide
#: ``_baseline.BASELINE`` predates the dataset's verify and capture-only changes.)
BASELINE = "2ee62c0"
#: Measure sets and the clearance tolerance (fraction of D) of each.
SETS: dict[str, tuple[tuple[str, ...], float]] = {
    "verdict": (("verdict",), 0.01),
    "verdict + margin": (("verdict", "margin"), 0.01),
    "verdict + margin + clearance (1 % D)": (("verdict", "margin", "clearance"), 0.01),
    "verdict + margin + clearance (0.5 % D)": (("verdict", "margin", "clearance"), 0.005),
}
REAL_OUTLINES = 100
REAL_PER_PART = 1000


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


def _load() -> str:
    try:
        return "load average " + " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:  # pragma: no cover - not on Linux
        return "load average n/a"


def label_new(parts: list[DatasetPart], rows: int, measures: tuple[str, ...], tolerance: float, design: str = "around") -> dict[str, Any]:
    """CPU seconds and rows of the new code (the builder's way: one shared Part per part)."""
    s = DatasetSettings(robots=(3, 4), per_part=rows, measures=measures, radius=RADIUS, design=design, tolerance=tolerance)
    build._SHARED_PARTS.clear()  # every measure set starts as a fresh worker does
    label_row(parts[0], Polygon.from_points(np.array(parts[0].vertices)), 3, rows, s)  # one-time set-up (not timed)
    cpu, n = 0.0, 0
    classes: dict[str, list[float]] = {}
    w0 = time.perf_counter()
    for part in parts:
        shared = shared_part(part, RADIUS)
        for k in s.robots:
            for row in range(rows):
                values, seconds = label_row(part, shared, k, row, s)
                cpu += seconds
                n += 1
                cls = row_class(values)
                c = classes.setdefault(cls, [0, 0.0])
                c[0] += 1
                c[1] += seconds
    return {"cpu": cpu, "rows": n, "wall": time.perf_counter() - w0, "classes": classes}


def row_class(values: dict[str, object]) -> str:
    """The placement class of a labelled row: where its CPU goes."""
    if values["verdict"] == "escapes" and values["slices"] == 0:
        return "escapes, proved by a screen path (no verifier run)"
    if values["verdict"] == "escapes":
        return "escapes, the verifier ran (near contact / turning)"
    return str(values["verdict"])


def print_classes(name: str, got: Mapping[str, Any]) -> None:
    classes: dict[str, list[float]] = got["classes"]
    total = float(got["cpu"])
    print(f"   where the CPU of '{name}' goes (new code), by placement class:")
    for cls, (count, cpu) in sorted(classes.items(), key=lambda x: -x[1][1]):
        print(f"     {cls:52s} {int(count):4d} rows {cpu:7.2f} CPU s ({cpu / max(total, 1e-12):5.1%}), {1e3 * cpu / max(count, 1):7.1f} ms per row")


#: Run in the old tree (its own label_row, which takes a Polygon); prints the figures as JSON.
OLD_SNIPPET = """
import json, time
import numpy as np
from analytic import Polygon
from cagesim.datasets import DatasetPart, DatasetSettings, label_row
parts = [DatasetPart(p[0], p[1], tuple(map(tuple, p[2]))) for p in json.loads({parts!r})]
out = {{}}
for name, (measures, tol) in json.loads({sets!r}).items():
    s = DatasetSettings(robots=(3, 4), per_part={rows}, measures=tuple(measures), radius={radius!r}, design="around", tolerance=tol)
    label_row(parts[0], Polygon.from_points(np.array(parts[0].vertices)), 3, {rows}, s)  # one-time set-up (not timed)
    cpu, n = 0.0, 0
    w0 = time.perf_counter()
    for part in parts:
        P = Polygon.from_points(np.array(part.vertices))
        for k in s.robots:
            for row in range({rows}):
                _, seconds = label_row(part, P, k, row, s)
                cpu += seconds
                n += 1
    out[name] = {{"cpu": cpu, "rows": n, "wall": time.perf_counter() - w0}}
print(json.dumps(out))
"""


def throughput(parts: list[DatasetPart], rows: int, baseline: bool, old_fine: bool = False) -> float:
    print(f"\n1. labelling throughput: {len(parts)} glyph outlines of {min(len(p.vertices) for p in parts)}–"
          f"{max(len(p.vertices) for p in parts)} vertices, k = 3 and 4, {rows} placements each, design around, r = {RADIUS:g} em; {_load()}")
    old: dict[str, dict[str, float]] = {}
    if baseline:
        from _baseline import run_baseline

        payload = json.dumps([[p.id, p.sha256, [list(v) for v in p.vertices]] for p in parts])
        sets = json.dumps({name: [list(m), tol] for name, (m, tol) in SETS.items() if old_fine or "0.5 %" not in name})
        old = run_baseline(BASELINE, OLD_SNIPPET.format(parts=payload, sets=sets, rows=rows, radius=RADIUS))
    print(f"{'labels':40s} {'rows':>5s} {'old CPU s':>10s} {'new CPU s':>10s} {'old /CPU-s':>11s} {'new /CPU-s':>11s} {'speed-up':>9s} "
          f"{'19 M configurations old -> new':>32s}")
    dataset_rate = 0.0
    for name, (measures, tol) in SETS.items():
        new = label_new(parts, rows, measures, tol)
        n = int(new["rows"])
        rate = n / new["cpu"]
        hours = PARTIAL_CAGING_CONFIGURATIONS / rate / 3600
        if name in old:
            o = old[name]
            orate = o["rows"] / o["cpu"]
            ohours = PARTIAL_CAGING_CONFIGURATIONS / orate / 3600
            print(f"{name:40s} {n:5d} {o['cpu']:10.1f} {new['cpu']:10.1f} {orate:11.2f} {rate:11.2f} {rate / orate:8.2f}x "
                  f"{ohours:12.0f} -> {hours:6.0f} core-h")
        else:
            print(f"{name:40s} {n:5d} {'–':>10s} {new['cpu']:10.1f} {'–':>11s} {rate:11.2f} {'–':>9s} {'':12s}    {hours:6.0f} core-h")
        if "1 %" in name:
            dataset_rate = rate
            print_classes(name, new)
    print(f"(old = {BASELINE}{'' if old_fine or not baseline else '; the old code at 0.5 % D only with --old-fine (about a minute more)'}; "
          f"the dataset's default clearance tolerance is 1 % of D (--tolerance 0.01, stated in its card), escape_clearance's own default 0.5 %)")
    print(f"goal: >= {GOAL_RATE:g} fully labelled (verdict + margin + clearance, 1 % D) per CPU-second -> "
          f"{'met' if dataset_rate >= GOAL_RATE else 'NOT met'} ({dataset_rate:.2f}); 19 M configurations at the goal rate: "
          f"{PARTIAL_CAGING_CONFIGURATIONS / GOAL_RATE / 3600:.0f} core-h; {_load()}")
    return dataset_rate


def _warm(context: object, task: int) -> int:
    import cagesim.datasets.build  # noqa: F401 - the worker's imports, before the clock starts

    return task


def ray_speedup(parts: list[DatasetPart], rows: int, shard_rows: int) -> None:
    from cagesim.validation.backends import RayBackend

    settings = DatasetSettings(robots=(3, 4), per_part=rows, measures=("verdict", "margin", "clearance"), radius=RADIUS, design="around", shard_rows=shard_rows)
    total = len(parts) * 2 * rows
    print(f"\n2. Ray: build_dataset of {len(parts)} outlines x k 3,4 x {rows} placements = {total} rows (verdict + margin + clearance), "
          f"shards of {settings.shard_rows} rows; {_load()}")
    walls: dict[int, float] = {}
    spans: dict[int, float] = {}
    shards = {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            backend = RayBackend(workers=workers)
            try:
                list(backend.imap(_warm, None, list(range(4 * workers)), batch_size=1))  # workers started and imported before timing
                out = Path(tmp) / f"ray{workers}"
                t0 = time.perf_counter()
                summary = build_dataset(parts, settings, out, backend=backend)
                walls[workers] = time.perf_counter() - t0
            finally:
                backend.close()
            shards[workers] = {p.name: p.read_bytes() for p in sorted((out / "shards").glob("*.parquet"))}
            cpu = sum(w.cpu for w in summary.work)
            span = spans[workers] = max(w.end for w in summary.work) - min(w.start for w in summary.work)
            print(f"{workers} Ray worker(s): {walls[workers]:.1f} s wall, {total / walls[workers]:.2f} rows/s, "
                  f"{cpu:.1f} CPU s in the workers ({total / cpu:.2f} rows per CPU-s); {_load()}")
            per = summary.workers()
            for pid, (n, busy, c) in sorted(per.items()):
                print(f"    worker pid {pid}: {n:3d} shards, {c:6.1f} CPU s, busy {busy:6.1f} s, idle {max(0.0, walls[workers] - busy):5.1f} s "
                      f"of the {walls[workers]:.1f} s build (labelling span {span:.1f} s)")
            cpus = [c for _, _, c in per.values()]
            idle = sum(max(0.0, walls[workers] - b) for _, b, _ in per.values()) / (workers * walls[workers])
            print(f"    work balance (worker CPU in all / ({workers} x the largest)): {sum(cpus) / (workers * max(cpus)):.2f}; "
                  f"idle share of the workers: {idle:.1%} (what the driver's set-up and card, the scheduling and the tail lose; "
                  f"the rest of a shortfall from {workers}x is CPU the machine did not give)")
    speed = walls[1] / walls[2]
    same = shards[1] == shards[2] and len(shards[1]) > 0
    print(f"speed-up 2 vs 1 worker: {speed:.2f}x (goal >= {GOAL_SPEEDUP:g}x: {'met' if speed >= GOAL_SPEEDUP else 'NOT met'}); "
          f"of the labelling span alone (first shard started to last shard done; without the driver's set-up and card): "
          f"{spans[1] / spans[2]:.2f}x; shards byte-identical: {same} ({len(shards[1])} shards)")


def real_estimate(outlines: int, rows: int) -> None:
    """Label a sample of the real dataset's rows (its settings) and extrapolate to its full size on 2 cores."""
    parts = []
    for g in glyph_outlines(outlines, tolerance=0.001):
        P = Polygon.from_points(g.vertices)
        parts.append(DatasetPart(g.id, _vertices_hash(P.vertices), tuple((float(x), float(y)) for x, y in P.vertices)))
    got = label_new(parts, rows, ("verdict", "margin", "clearance"), 0.01, design="near-contact")
    rate = got["rows"] / got["cpu"]
    full = REAL_OUTLINES * REAL_PER_PART * 2
    hours = full / rate / 3600
    print(f"\n3. the real dataset (scenarios/build_real_dataset.py: {REAL_OUTLINES} outlines x {REAL_PER_PART} placements x k 3,4 = {full:,} rows, "
          f"near-contact, r = {RADIUS:g} em, verdict + margin + clearance at 1 % D)")
    print(f"sample: the first {outlines} of its outlines x k 3,4 x {rows} placements = {int(got['rows'])} rows in {got['cpu']:.1f} CPU s "
          f"({rate:.2f} rows per CPU-s); the whole: {full / rate / 3600:.1f} core-h, about {hours / 2:.1f} h on 2 cores "
          f"(at the goal rate of {GOAL_RATE:g}: {full / GOAL_RATE / 3600 / 2:.1f} h); {_load()}")
    print_classes("near-contact sample", got)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer outlines and placements (about a minute)")
    ap.add_argument("--no-ray", action="store_true", help="skip the Ray part")
    ap.add_argument("--no-baseline", action="store_true", help="skip the old code's figures")
    ap.add_argument("--old-fine", action="store_true", help="also time the old code's clearance at 0.5 %% D")
    ap.add_argument("--ray-rows", type=int, default=None, help="placements per outline and k of the Ray workload (default 20: 320 rows, about a minute of one worker's work on an idle machine; quick 6)")
    ap.add_argument("--shard-rows", type=int, default=5, help="rows per shard of the Ray workload (default 5)")
    args = ap.parse_args()
    print_reference()
    print(_load())
    parts = hundred_vertex_parts(3 if args.quick else 8)
    throughput(parts, 1 if args.quick else 2, not args.no_baseline, args.old_fine)
    if not args.no_ray:
        ray_speedup(parts, args.ray_rows or (6 if args.quick else 20), args.shard_rows)
    real_estimate(4 if args.quick else 8, 1 if args.quick else 2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
