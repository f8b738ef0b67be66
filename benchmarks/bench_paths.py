"""Escape-path length and size: the verifier's raw path, the cut-and-shortened one, and a sampling planner.

    python benchmarks/bench_paths.py [--quick] [--seconds S]

Cases: every shipped escaping scenario of ``scenarios/cage`` at its own radius, and again at the
physics floor radius (0.02 D) with every robot moved onto the part's boundary (touching), plus
``--random`` placements of the free robot near the part (escapes only). For each case:

* *raw*: the path of the refinement loop before post-processing (``verify_scene(shorten=False)``);
* *ours*: :func:`analytic.verify_cage`'s path (cut at the first hull-disjoint pose, shortened by
  exactly checked shortcuts, :mod:`analytic.cage.shortcut`);
* *planner*: RRT-Connect + random shortcutting (``benchmarks/_planner.py``), the same collision
  check and metric, cut at its first escape pose.

Lengths are ``Σ |Δt| + ρ |Δθ|`` in units of D. Goal: median(ours) ≤ 1.2 × median(planner), and
typically under 100 poses.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "benchmarks"))

from _planner import plan  # noqa: E402
from bench_contact import touching  # noqa: E402

from analytic import verify_cage  # noqa: E402
from analytic.cage.legs import path_length  # noqa: E402
from analytic.cage.scene import Scene  # noqa: E402
from analytic.cage.verify import verify_scene  # noqa: E402
from cagesim.physics.world import PhysicsSettings  # noqa: E402
from cagesim.scenario import Scenario  # noqa: E402

OPEN = ["comb_open", "l_bracket_open", "letter_g_open", "letter_s_open", "tee_open"]


def cases(quick: bool, random: int, seed: int) -> list[tuple[str, object, np.ndarray, float]]:
    out = []
    rng = np.random.default_rng(seed)
    for name in OPEN[:3] if quick else OPEN:
        sc = Scenario.load(REPO / "scenarios" / "cage" / f"{name}.toml")
        P = sc.polygon
        out.append((name, P, np.asarray(sc.robots, float), float(sc.radius)))
        r = float(PhysicsSettings.derive(P, sc.radius).radius)
        out.append((f"{name} touching", P, touching(P, sc.robots, r), r))
        ring = P.to_shapely().exterior
        for k in range(random):
            s = rng.uniform(0, ring.length)
            q = ring.interpolate(s)
            R = np.array(sc.robots, float)
            R[-1] = [q.x, q.y]
            out.append((f"{name} c@{k}", P, touching(P, R, r), r))
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="three scenarios, no random placements")
    ap.add_argument("--random", type=int, default=2, help="random touching placements of the last robot per scenario")
    ap.add_argument("--seconds", type=float, default=30.0, help="planner time limit per case")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rows = []
    t0 = time.perf_counter()
    print(f"{'case':28s} {'raw poses':>9s} {'raw len':>8s} | {'ours':>5s} {'len':>6s} {'s':>5s} | {'planner':>7s} {'len':>6s} {'s':>5s}")
    for name, P, R, r in cases(args.quick, 0 if args.quick else args.random, args.seed):
        scene = Scene.build(P, R, r)
        raw = verify_scene(scene, 0.01, 4000)
        if raw.path is None:
            print(f"{name:28s} {raw.status.value} (not an escape: skipped)")
            continue
        t = time.perf_counter()
        ours = verify_cage(P, R, r, budget=4000)
        t_ours = time.perf_counter() - t
        assert ours.path is not None
        t = time.perf_counter()
        ref = plan(scene, seed=args.seed, seconds=args.seconds)
        t_ref = time.perf_counter() - t
        D = P.diameter
        raw_len = path_length(scene, raw.path) / D
        ours_len = ours.length / D
        ref_len = path_length(scene, ref) / D if ref is not None else float("nan")
        rows.append((len(raw.path), raw_len, len(ours.path), ours_len, len(ref) if ref is not None else 0, ref_len))
        ref_s = f"{len(ref):7d} {ref_len:6.2f}" if ref is not None else f"{'none':>7s} {'':>6s}"
        print(f"{name:28s} {len(raw.path):9d} {raw_len:8.2f} | {len(ours.path):5d} {ours_len:6.2f} {t_ours:5.1f} | {ref_s} {t_ref:5.1f}", flush=True)
    A = np.array(rows, dtype=float)
    found = A[:, 4] > 0
    med = np.median(A, axis=0)
    ratio = np.median(A[found, 3]) / np.median(A[found, 5]) if found.any() else float("nan")
    print(
        f"median over {len(A)} escapes: raw {med[0]:.0f} poses, {med[1]:.2f} D | ours {med[2]:.0f} poses, {med[3]:.2f} D | "
        f"planner ({int(found.sum())} found) {np.median(A[found, 4]):.0f} poses, {np.median(A[found, 5]):.2f} D | "
        f"ours / planner median length {ratio:.2f} (goal ≤ 1.2); {time.perf_counter() - t0:.0f} s"
    )


if __name__ == "__main__":
    main()
