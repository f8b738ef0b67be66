"""Capture core (Erickson et al.): critical orientations for n = 1000 and classify throughput.

Run from the repository root::

    python benchmarks/bench_capture_core.py

Figures (issue 2 targets):

- ``critical_orientations`` on a 1000-gon (regular, and random convex), both directions:
  target ≤ 50 ms. Timed on a fresh :class:`CaptureProblem` each repeat (the polygon, whose
  diameter is cached, is reused), split into problem set-up and the sweep itself.
- ``classify`` on the default 9-gon scenario (``scenarios/ninegon.toml``), in one process:
  target ≥ 200,000 points/s. Three point sets of 200,000 points: uniform on the scenario's
  sampling box (the box around X0 that ``capture_region`` rasters), uniform on a box twice
  the polygon's size, and points that all lie in X0 (the worst case: both canonical motions
  are evaluated for every point).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analytic import CaptureProblem, Polygon, classify, critical_orientations  # noqa: E402
from benchmarks._reference import print_reference  # noqa: E402


def best_of(fn, repeats: int = 5) -> float:  # type: ignore[no-untyped-def]
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_critical(name: str, P: Polygon, i: int, j: int) -> None:
    V = P.vertices
    a = 0.5 * (V[i] + V[(i + 1) % P.n])
    b = 0.3 * V[j] + 0.7 * V[(j + 1) % P.n]
    _ = P.diameter  # cached on the polygon (foundation), not part of the sweep
    setup = best_of(lambda: CaptureProblem(P, a, b)._geo)
    holder: dict = {}

    def run() -> None:
        pr = CaptureProblem(P, a, b)
        _ = pr._geo
        t0 = time.perf_counter()
        holder["co"] = critical_orientations(pr)
        holder["t"] = min(holder.get("t", float("inf")), time.perf_counter() - t0)

    total = best_of(run)
    co = holder["co"]
    print(
        f"critical_orientations {name:<22} n={P.n:5d}: sweep {holder['t'] * 1e3:7.2f} ms, "
        f"set-up {setup * 1e3:6.2f} ms, total {total * 1e3:7.2f} ms  "
        f"({co.ccw.count} + {co.cw.count} events, σ = {co.escape_angles})   target ≤ 50 ms"
    )


def main() -> None:
    print_reference()
    rng = np.random.default_rng(0)
    bench_critical("regular", Polygon.regular(1000), 0, 400)
    t = np.sort(rng.uniform(0, 2 * np.pi, 1000))
    Prand = Polygon.from_points(np.c_[np.cos(t), 0.6 * np.sin(t)])
    bench_critical("random convex (0.6)", Prand, 0, 450)

    from cagesim.scenario import Scenario

    sc = Scenario.load(Path(__file__).resolve().parents[1] / "scenarios" / "ninegon.toml")
    pr = CaptureProblem(sc.polygon, sc.a, sc.b, sc.radius)
    critical_orientations(pr)
    classify(pr, np.zeros((1, 2)) + 5.0)  # warm caches
    m = 200_000
    x0, y0, x1, y1 = sc.sampling["bounds"]  # the scenario's box around X0
    box = rng.uniform([x0, y0], [x1, y1], (m, 2))
    lo, hi = np.array(sc.polygon.bounds[:2]), np.array(sc.polygon.bounds[2:])
    wide = rng.uniform(lo - 0.5 * (hi - lo), hi + 0.5 * (hi - lo), (m, 2))
    cand = rng.uniform([x0, y0], [x1, y1], (6 * m, 2))
    inx0 = cand[classify(pr, cand).code == 0][:m]
    for label, pts in (("X0 bounding box", box), ("2x polygon box", wide), ("all in X0 (worst)", inx0)):
        holder: dict = {}

        def run(holder: dict = holder, pts: np.ndarray = pts) -> None:
            holder["cl"] = classify(pr, pts)

        dt = best_of(run, 3)
        cl = holder["cl"]
        frac = float(np.mean(cl.code == 0))
        print(
            f"classify 9-gon, {label:<18}: {len(pts) / dt:12,.0f} points/s  ({len(pts):,} points in {dt * 1e3:.0f} ms, "
            f"{frac:.0%} in X0, {int(cl.captured.sum()):,} captured)   target ≥ 200,000 points/s"
        )
    # disc robots (what the physics validation uses): G = P ⊕ disc(r) has circumscribed arcs
    P = sc.polygon
    N = P.outward_normals
    r = 0.05 * P.diameter
    ia = int(np.argmin(np.abs(((np.asarray(sc.a) - P.vertices) * N).sum(axis=1))))
    ib = int(np.argmin(np.abs(((np.asarray(sc.b) - P.vertices) * N).sum(axis=1))))
    prr = CaptureProblem(P, np.asarray(sc.a) + r * N[ia], np.asarray(sc.b) + r * N[ib], r)
    t0 = time.perf_counter()
    cor = critical_orientations(prr)
    tc = time.perf_counter() - t0
    classify(prr, box[:10])
    dt = best_of(lambda: classify(prr, box), 3)
    print(
        f"classify 9-gon, disc robots r = 0.05 D (G has {prr.grown.n} vertices, {cor.count} events, sweep {tc * 1e3:.0f} ms), "
        f"X0 bounding box: {len(box) / dt:,.0f} points/s"
    )


if __name__ == "__main__":
    main()
