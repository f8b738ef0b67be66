"""Touching robots at the physics floor radius: how many placements does ``verify_cage`` leave undecided?

    python benchmarks/bench_contact.py [--quick] [--samples N] [--only a,b] [--tolerance T] [--budget B]

Two sets per shipped non-convex scenario of ``scenarios/cage`` (issue 17, item 4):

* *campaign*: the free robot sampled as a validation campaign does (the same sampler, seed and
  skip rule as :func:`cagesim.validation.cage_plan.plan_cage`), the fixed robots at the physics
  radius ``max(r, 0.02 D)`` pushed out to touch, as the physics does;
* *touching*: every robot moved onto the part's boundary (its nearest boundary point, pushed out
  along the normal by ``r``), at the physics radius, plus ``--moves`` random moves of each robot
  along the boundary;
* *shifted* (with ``--shifts``): at the scenario's own radius, each robot moved by 1 % D in
  ``16 / k`` directions (the ``l_bracket_caged`` check of issue 17: 2 of 16 undecided before).

Prints undecided / total and the slice evaluations of the undecided queries. ``--quick``: 4
campaign samples and 1 boundary move per scenario, and the shifts of ``l_bracket_caged`` only.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
import shapely

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from analytic import verify_cage  # noqa: E402
from cagesim.physics.world import PhysicsSettings, build_world  # noqa: E402
from cagesim.scenario import Scenario  # noqa: E402
from cagesim.validation.cage_plan import NEAR_PART, cage_domain  # noqa: E402
from cagesim.validation.sampling import near_part_sample  # noqa: E402


def touching(polygon, pts: np.ndarray, r: float) -> np.ndarray:
    """Each point moved onto the boundary of ``P ⊕ disc(r)``: its disc touches the part (within 1e-9 D)."""
    poly = polygon.to_shapely()
    ring = poly.exterior
    out = []
    for p in np.asarray(pts, dtype=float):
        grown = poly.buffer(r, quad_segs=256).exterior
        q = grown.interpolate(grown.project(shapely.Point(*p)))
        x = np.array([q.x, q.y])
        for _ in range(8):  # fixed point: the disc's nearest boundary point may change (concave corners)
            d = float(polygon.signed_distance(x[None])[0])
            q = ring.interpolate(ring.project(shapely.Point(*x)))
            w = x - np.array([q.x, q.y])
            if d <= 0 or np.hypot(*w) == 0:
                raise RuntimeError(f"cannot place a touching robot near {p}")
            x = np.array([q.x, q.y]) + w / np.hypot(*w) * (r + 1e-9 * polygon.diameter)
        out.append(x)
    return np.array(out)


def timed_query(into: list[float], P, R: np.ndarray, r: float, args: argparse.Namespace):
    """``verify_cage`` at the benchmark's tolerance and budget; its CPU seconds appended to ``into``."""
    t = time.process_time()
    v = verify_cage(P, R, r, tolerance=args.tolerance, budget=args.budget)
    into.append(time.process_time() - t)
    return v


def scenarios(only: set[str]) -> list[Path]:
    files = sorted((REPO / "scenarios" / "cage").glob("*.toml"))
    out = []
    for f in files:
        if only and f.stem not in only:
            continue
        sc = Scenario.load(f)
        if sc.polygon.is_convex:
            continue
        out.append(f)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=20)
    ap.add_argument("--moves", type=int, default=4)
    ap.add_argument("--only", default="")
    ap.add_argument("--tolerance", type=float, default=0.01)
    ap.add_argument("--budget", type=int, default=4000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--skip-campaign", action="store_true")
    ap.add_argument("--shifts", default="l_bracket_caged", help="comma list of scenarios whose robots are shifted by 1 %% D ('' for none)")
    ap.add_argument("--quick", action="store_true", help="4 campaign samples, 1 boundary move per scenario")
    args = ap.parse_args()
    if args.quick:
        args.samples, args.moves = min(args.samples, 4), min(args.moves, 1)
    shifts = set(filter(None, args.shifts.split(",")))
    only = set(filter(None, args.only.split(",")))
    tot = {"campaign": [0, 0], "touching": [0, 0], "shifted": [0, 0]}
    cpu: dict[str, list[float]] = {k: [] for k in tot}
    t0 = time.perf_counter()
    rng = np.random.default_rng(args.seed)
    for f in scenarios(only):
        sc = Scenario.load(f)
        P = sc.polygon
        phys = PhysicsSettings.derive(P, sc.radius, **dict(sc.physics))
        names = sc.robot_names
        free = str(sc.validation.get("free", "c"))
        if free not in names:
            free = names[-1]
        fixed_in = sc.robots[[i for i, n in enumerate(names) if n != free]]
        world = build_world(P, fixed_in, sc.radius, phys)
        r = float(world.radius)
        fixed = np.asarray(world.robots, dtype=float).reshape(-1, 2)
        line = f"{f.stem:18s} r={r / P.diameter:.3f} D"
        n_camp = 0
        if not args.skip_campaign:
            domain = cage_domain(sc, fixed)
            pts, _ = near_part_sample(args.samples, args.seed, domain, P.to_shapely(), r, NEAR_PART * P.diameter, 0.5)
            tol = P.length_tol("contact")
            ok = (P.signed_distance(pts) >= r + tol) & (np.min(np.linalg.norm(pts[:, None] - fixed[None], axis=2), axis=1) >= 2 * r)
            und, ev = 0, []
            for c in pts[ok]:
                v = timed_query(cpu["campaign"], P, np.vstack([fixed, c[None]]), r, args)
                if not v.decided:
                    und += 1
                    ev.append(v.evaluations)
            n_camp = int(ok.sum())
            tot["campaign"][0] += und
            tot["campaign"][1] += int(ok.sum())
            line += f" | campaign undecided {und}/{int(ok.sum())} (evals {sorted(ev)})"
        allr = np.vstack([fixed, sc.robots[names.index(free)][None]])
        sets = [touching(P, allr, r)]
        ring = P.to_shapely().exterior
        for _ in range(args.moves):
            moved = []
            for p in allr:
                s = ring.project(shapely.Point(*p)) + rng.uniform(-0.05, 0.05) * P.diameter
                q = ring.interpolate(s % ring.length)
                moved.append([q.x, q.y])
            sets.append(touching(P, np.array(moved), r))
        und, ev, stat = 0, [], []
        for R in sets:
            v = timed_query(cpu["touching"], P, R, r, args)
            stat.append(v.status.value[0])
            if not v.decided:
                und += 1
                ev.append(v.evaluations)
        tot["touching"][0] += und
        tot["touching"][1] += len(sets)
        line += f" | touching undecided {und}/{len(sets)} {''.join(stat)} (evals {sorted(ev)})"
        if not args.skip_campaign and n_camp:
            line += f" | campaign query median {np.median(cpu['campaign'][-n_camp:]):.2f} s CPU"
        if f.stem in shifts:
            R0 = np.asarray(sc.robots, dtype=float)
            k = len(R0)
            per = max(1, 16 // k)
            und, ev, stat = 0, [], []
            for i in range(k):
                for j in range(per):
                    a = 2 * math.pi * (j + 0.5 * i / k) / per
                    R = R0.copy()
                    R[i] += 0.01 * P.diameter * np.array([math.cos(a), math.sin(a)])
                    v = timed_query(cpu["shifted"], P, R, sc.radius, args)
                    stat.append(v.status.value[0])
                    if not v.decided:
                        und += 1
                        ev.append(v.evaluations)
            tot["shifted"][0] += und
            tot["shifted"][1] += k * per
            line += f" | shifted 1 % D undecided {und}/{k * per} {''.join(stat)} (evals {sorted(ev)})"
        print(line, flush=True)
    print(
        f"total: campaign undecided {tot['campaign'][0]}/{tot['campaign'][1]}, touching undecided {tot['touching'][0]}/{tot['touching'][1]}, "
        f"shifted undecided {tot['shifted'][0]}/{tot['shifted'][1]} "
        f"(tolerance {args.tolerance}, budget {args.budget}); {time.perf_counter() - t0:.0f} s"
    )
    med = ", ".join(f"{k} {1e3 * np.median(v):.0f} ms" for k, v in cpu.items() if v)
    print(f"median CPU per query: {med} (load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")


if __name__ == "__main__":
    main()
