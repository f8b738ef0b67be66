"""Benchmarks of the general cage verifier (analytic.cage): prints the figures of issues 12 and 17.

    python benchmarks/bench_cage.py [--quick] [--region N] [--workers W] [--parts queries,erickson,region,growth]
                                    [--baseline REV] [--no-baseline] [--region-evaluators fast,reference]

* one decided query: median wall / CPU time over random placements of the third robot for the
  nine-gon of scenarios/ninegon.toml (tolerance 1 % D), and for a 100-vertex non-convex outline
  with five robots; the fraction decided; the published anchors beside them. Three columns from
  one run on the same placements: the old code (``--baseline``, default
  :data:`_baseline.BASELINE`, main before issue 17, run in a subprocess), this tree with the
  reference evaluator, and this tree with the default evaluator; and whether the verdicts agree.
  The queries share one :class:`analytic.cage.Part` per polygon (its buffered shapes cached
  across queries, as in a campaign on one part); a line times the first queries cold (a new
  ``Part`` each, this tree);
* the Erickson cross-check figure: the share of nine-gon samples at margin ≥ 1 % D from ∂X that
  verify_cage decides (goal ≥ 99 %) and how many of those agree with ``classify``;
* cage_region at N × N for the nine-gon on W worker processes (wall and CPU time of all processes,
  verifier runs and, on this tree, their slice evaluations: the work, whatever the load), old
  code beside this tree, and whether every pixel's verdict is the same;
* growth of one query against the number of vertices n (10 → 1000) and of robots k (2 → 8),
  with fitted exponents (least squares on log time vs log size).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _baseline import BASELINE, run_baseline  # noqa: E402
from _reference import print_reference  # noqa: E402

from analytic import CageStatus, Polygon, verify_cage  # noqa: E402
from analytic.cage import EVALUATORS, Part  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
ANCHORS = "anchors: Varava et al. (IJRR 2020) 554–1,363 ms per query; EBCA-2D ≈ 180 s per problem"


def ninegon() -> tuple[Polygon, np.ndarray, np.ndarray, tuple[float, ...]]:
    d = tomllib.loads((REPO / "scenarios" / "ninegon.toml").read_text())
    P = Polygon.from_points(d["polygon"]["vertices"])
    return P, np.array(d["robots"]["a"]), np.array(d["robots"]["b"]), tuple(d["sampling"]["bounds"])


def star(n: int, seed: int = 0, depth: float = 0.35) -> Polygon:
    """A seeded non-convex star outline with ``n`` vertices (radius between 1 − depth and 1)."""
    rng = np.random.default_rng(seed)
    t = (np.arange(n) + rng.uniform(0.2, 0.8, n)) * (2 * math.pi / n)
    r = 1.0 - depth * (0.5 + 0.5 * np.sin(5 * t + rng.uniform(0, 0.3, n)))
    return Polygon.from_points(np.c_[r * np.cos(t), r * np.sin(t)])


def ring_robots(P: Polygon, k: int, gap: float, phase: float = 0.0) -> np.ndarray:
    """``k`` point robots on rays from the centroid, ``gap`` outside the outline's farthest point on each ray."""
    c = P.centroid
    out = []
    for j in range(k):
        a = phase + 2 * math.pi * j / k
        u = np.array([math.cos(a), math.sin(a)])
        far = 2.0 * P.diameter
        hit = shapely.LineString([c, c + far * u]).intersection(P.to_shapely().exterior)
        pts = np.array([g.coords[0] for g in getattr(hit, "geoms", [hit])])
        d = float(np.max(np.hypot(*(pts - c).T)))
        out.append(c + (d + gap) * u)
    return np.array(out)


#: Timing code run alike on this tree and (in a subprocess) on the baseline revision: public API only.
MEASURE = r"""
import json, os, resource, time
import numpy as np
from analytic import Polygon, cage_region, verify_cage
from analytic.cage import Part


def measure_queries(spec):
    part = Part(Polygon.from_points(spec["polygon"]), 0.0)
    kw = {"evaluator": spec["evaluator"]} if spec.get("evaluator") else {}
    rows = []
    for R in spec["scenes"]:
        w, c = time.perf_counter(), time.process_time()
        v = verify_cage(part, np.array(R, dtype=float), tolerance=0.01, **kw)
        rows.append([time.perf_counter() - w, time.process_time() - c, v.status.value, int(v.evaluations)])
    return rows


def measure_region(spec):
    kw = {"evaluator": spec["evaluator"]} if spec.get("evaluator") else {}
    child0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    w, c = time.perf_counter(), time.process_time()
    reg = cage_region(Polygon.from_points(spec["polygon"]), spec["robots"], 0.0, bounds=tuple(spec["box"]),
                      resolution=spec["N"], workers=spec["workers"], **kw)
    w, c = time.perf_counter() - w, time.process_time() - c
    child1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    c += (child1.ru_utime + child1.ru_stime) - (child0.ru_utime + child0.ru_stime)
    codes = np.asarray(reg.mask).astype(int) + 2 * np.asarray(reg.undecided) + 3 * np.asarray(reg.invalid)
    return {"wall": w, "cpu": c, "queries": int(reg.queries), "captured": int(reg.mask.sum()),
            "undecided": int(reg.undecided.sum()), "invalid": int(reg.invalid.sum()),
            "evaluations": getattr(reg, "evaluations", None),
            "mask": np.asarray(reg.mask).astype(int).tolist(), "codes": codes.astype(int).tolist()}
"""
_NS: dict = {}
exec(MEASURE, _NS)


def baseline(ref: str | None, fn: str, spec: dict):
    """``fn(spec)`` of :data:`MEASURE` at revision ``ref`` (None: skipped)."""
    if ref is None:
        return None
    import json

    code = MEASURE + f"\nprint(json.dumps({fn}(json.loads({json.dumps(json.dumps(spec))}))))"
    return run_baseline(ref, code)


def summary(rows) -> tuple[str, list[str]]:
    """``median decided … ms wall, … ms CPU (decided d/n)`` and the statuses of ``rows`` from :data:`MEASURE`."""
    dec = [r for r in rows if r[2] != "undecided"]
    st = [r[2] for r in rows]
    if not dec:
        return f"none decided of {len(rows)}", st
    w = [r[0] for r in dec]
    c = [r[1] for r in dec]
    return (
        f"{1e3 * np.median(w):6.1f} ms wall, {1e3 * np.median(c):6.1f} ms CPU median decided "
        f"(p90 {1e3 * np.percentile(w, 90):.0f} ms wall; all {len(rows)} queries {sum(r[1] for r in rows):.2f} s CPU; decided {len(dec)}/{len(rows)}; "
        f"{sum(r[3] for r in rows) / len(rows):.0f} slice evaluations per query)",
        st,
    )


def query_compare(label: str, P: Polygon, scenes: list[np.ndarray], goal_ms: float, ref: str | None) -> None:
    """The same queries on the old code, this tree's reference evaluator and its default one, side by side."""
    spec = {"polygon": P.vertices.tolist(), "scenes": [np.asarray(R).tolist() for R in scenes], "evaluator": None}
    default = next(iter(EVALUATORS))
    print(f"{label}: {len(scenes)} queries — goal ≤ {goal_ms:.0f} ms")
    old = baseline(ref, "measure_queries", spec)
    cols = []
    if old is not None:
        cols.append((f"old code ({ref})", old))
    for name in EVALUATORS:  # every registered evaluator of this tree, the default first
        cols.append((f"this tree, evaluator={name!r}{' (default)' if name == default else ''}", _NS["measure_queries"]({**spec, "evaluator": name})))
    base = None
    for name, rows in cols:
        text, st = summary(rows)
        same = "" if base is None else f"; verdicts {'identical' if st == base else 'DIFFER'} to the first column"
        base = st if base is None else base
        print(f"  {name:42s} {text}{same}")


def timed(f):
    w, c = time.perf_counter(), time.process_time()
    out = f()
    return out, time.perf_counter() - w, time.process_time() - c


def cold_table(scenes: list[tuple], cold: int) -> None:
    """The first ``cold`` queries again, each on a new :class:`Part` (its shapes rebuilt), this tree's default evaluator."""
    cpus_cold = []
    for P, robots in scenes[:cold]:
        v, _, c = timed(lambda P=P, robots=robots: verify_cage(Part(P, 0.0), robots, tolerance=0.01))
        if v.status != CageStatus.UNDECIDED:
            cpus_cold.append(c)
    if cpus_cold:
        print(
            f"  this tree, cold (a new Part for every query, first {min(cold, len(scenes))} queries): "
            f"median decided query {1e3 * np.median(cpus_cold):.1f} ms CPU (the rows above: one Part per polygon passed to every query)"
        )


def erickson_fraction(samples: int) -> None:
    """Issue 12 cross-check 1: the share of samples with margin ≥ 1 % D to ∂X that verify_cage decides (and agreement)."""
    from analytic import CaptureProblem, PointCode, capture_region, classify

    P, a, b, box = ninegon()
    problem = CaptureProblem(P, a, b, radius=0.0)
    geom = capture_region(problem, resolution=96).polygons()
    rng = np.random.default_rng(12)
    pts = rng.uniform(box[:2], box[2:], (4 * samples, 2))
    cls = classify(problem, pts)
    valid = np.asarray(cls.code) != PointCode.INVALID
    margin = np.asarray(shapely.distance(geom.boundary, shapely.points(pts)))
    idx = np.flatnonzero(valid & (margin >= 0.01 * P.diameter))[:samples]
    captured = np.asarray(cls.captured)
    dec = agree = 0
    for i in idx:
        v = verify_cage(P, [a, b, pts[i]], 0.0)
        if v.status != CageStatus.UNDECIDED:
            dec += 1
            agree += (v.status == CageStatus.CAPTURED) == bool(captured[i])
    print(
        f"Erickson cross-check (nine-gon, c at margin ≥ 1 % D from ∂X): decided {dec}/{len(idx)} "
        f"({100 * dec / len(idx):.1f} %, goal ≥ 99 %), agreeing with classify on {agree}/{dec}"
    )


def fit(xs: list[float], ys: list[float]) -> float:
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def _each(cpu: float, evaluations: int) -> str:
    """", x ms CPU each" per slice evaluation; nothing for a query decided without one (a direct escape)."""
    return f", {1e3 * cpu / evaluations:.2f} ms CPU each" if evaluations else ", a direct escape"


def _fit_each(xs: list[int], rows: list[tuple[int, float, float, int]]) -> str:
    """The fitted exponent of CPU per slice evaluation over the rows with evaluations (``n/a`` below two)."""
    use = [(x, r[2] / r[3]) for x, r in zip(xs, rows) if r[3]]
    return f"{fit([u[0] for u in use], [u[1] for u in use]):.2f}" if len(use) >= 2 else "n/a"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer queries, small region")
    ap.add_argument("--region", type=int, default=128, help="cage_region resolution (0: skip)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--parts", default="queries,erickson,region,growth", help="comma list of: queries, erickson, region, growth")
    ap.add_argument("--baseline", default=BASELINE, help="git revision of the old code printed beside this tree")
    ap.add_argument("--no-baseline", action="store_true", help="skip the old code's columns")
    ap.add_argument("--region-evaluators", default=None, help="comma list of this tree's evaluators for the region rows (default: all registered)")
    args = ap.parse_args()
    ref = None if args.no_baseline else args.baseline
    parts = set(args.parts.split(","))
    q = 12 if args.quick else 60
    print(ANCHORS)
    print_reference()
    print(f"(load average at start: {', '.join(f'{x:.1f}' for x in os.getloadavg())} on {os.cpu_count()} cores; wall times on a busy machine exceed CPU times)")

    P, a, b, box = ninegon()
    rng = np.random.default_rng(7)
    scenes = []
    while "queries" in parts and len(scenes) < q:
        c = rng.uniform(box[:2], box[2:])
        if P.signed_distance(c[None, :])[0] > 1e-6 * P.diameter:
            scenes.append(np.array([a, b, c]))
    if scenes:
        query_compare("nine-gon, 3 robots (a, b touching, c random in the sampling box)", P, scenes, 5, ref)
        cold_table([(P, R) for R in scenes], cold=q if args.quick else 20)

    S = star(100, seed=3)
    scenes = []
    for _ in range(q if "queries" in parts else 0):
        gaps = rng.uniform(0.02, 0.35)
        scenes.append(ring_robots(S, 5, gaps * S.diameter, phase=rng.uniform(0, 2 * math.pi)))
    if scenes:
        query_compare("100-vertex non-convex star, 5 robots on rays (gap 2–35 % D)", S, scenes, 15, ref)
        cold_table([(S, R) for R in scenes], cold=q if args.quick else 20)
    if "erickson" in parts:
        erickson_fraction(70 if args.quick else 300)

    if args.region and "region" in parts:
        N = 32 if args.quick else args.region
        spec = {"polygon": P.vertices.tolist(), "robots": [a.tolist(), b.tolist()], "box": list(box), "N": N, "workers": args.workers, "evaluator": None}
        cols = []
        load0 = os.getloadavg()[0]
        old = baseline(ref, "measure_region", spec)
        if old is not None:
            cols.append((f"old code ({ref})", old))
        names = args.region_evaluators.split(",") if args.region_evaluators else list(EVALUATORS)  # the default first
        for name in names:
            cols.append((f"this tree (evaluator={name!r})", _NS["measure_region"]({**spec, "evaluator": name})))
        print(f"cage_region nine-gon {N}×{N} on {args.workers} workers — goal ≤ 5 s wall at 128×128 (load average {load0:.1f} → {os.getloadavg()[0]:.1f}):")
        for name, r in cols:
            first = cols[0][1]
            same = "" if r is first else (
                f"; mask {'identical' if r['mask'] == first['mask'] else 'DIFFERS'} to the first row"
                + ("" if "codes" not in first else f", every pixel's verdict {'identical' if r['codes'] == first['codes'] else 'DIFFERS'}")
            )
            ev = "" if r.get("evaluations") is None else f", {r['evaluations']} slice evaluations"
            print(
                f"  {name:34s} {r['wall']:6.1f} s wall, {r['cpu']:6.1f} s CPU in all processes ({N * N} pixels, {r['queries']} verifier runs{ev}, "
                f"captured {r['captured']}, undecided {r['undecided']}, invalid {r['invalid']}){same}"
            )

    if "growth" not in parts:
        return
    ns = [10, 30, 100, 300, 1000] if not args.quick else [10, 30, 100]
    rows = []
    for n in ns:
        S = star(n, seed=5, depth=0.2)
        R = ring_robots(S, 4, 0.08 * S.diameter, phase=0.3)
        v, w, c = timed(lambda S=S, R=R: verify_cage(S, R))
        rows.append((n, w, c, v.evaluations))
        print(f"  n = {n:5d}: {1e3 * w:8.1f} ms wall, {1e3 * c:8.1f} ms CPU ({v.status}, {v.evaluations} slice evaluations{_each(c, v.evaluations)})")
    print(
        f"growth vs n: fitted exponent {fit(ns, [r[2] for r in rows]):.2f} (query CPU), "
        f"{_fit_each(ns, rows)} (CPU per slice evaluation)"
    )
    ks = [2, 3, 4, 6, 8]
    rows = []
    S = star(40, seed=5, depth=0.2)
    for k in ks:
        R = ring_robots(S, k, 0.08 * S.diameter, phase=0.3)
        v, w, c = timed(lambda S=S, R=R: verify_cage(S, R))
        rows.append((k, w, c, v.evaluations))
        print(f"  k = {k}: {1e3 * w:8.1f} ms wall, {1e3 * c:8.1f} ms CPU ({v.status}, {v.evaluations} slice evaluations{_each(c, v.evaluations)})")
    print(
        f"growth vs k: fitted exponent {fit(ks, [r[2] for r in rows]):.2f} (query CPU), "
        f"{_fit_each(ks, rows)} (CPU per slice evaluation, over the queries with any); the verdict changes with k, so whole-query times mix verdicts"
    )
    print(f"(load average while measuring: {', '.join(f'{x:.1f}' for x in os.getloadavg())} on {os.cpu_count()} cores)")


if __name__ == "__main__":
    main()
