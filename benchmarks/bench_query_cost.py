"""The per-query cost outside the slice evaluator, old code beside new in one run (issue 17).

    python benchmarks/bench_query_cost.py [--quick] [--repeats R] [--baseline REV] [--anchor REV | --no-anchor]

The 40 nine-gon queries of the lead's profile (``scenarios/ninegon.toml``: robots ``a``, ``b``
touching, ``c`` drawn in the sampling box with ``bench_cage.py``'s seed 7) and, unless
``--quick``, 12 queries on the 100-vertex star with 5 robots (``bench_cage.py``'s second table),
on one :class:`analytic.cage.Part` per polygon. Both the revision ``--baseline`` (default
:data:`OLD`, main before this round of query-speed work) and this tree run the same snippet, each in a
subprocess, taking turns ``--repeats`` times; per query the least CPU time of the repeats is kept.
The revision ``--anchor`` (default :data:`_baseline.BASELINE`, main before issue 17) runs once more
for its figures alone (one turn).

Printed per tree: median CPU per decided query and its shares (exclusive CPU, timed by wrappers):
the slice evaluator (``SliceGraph._slice``), the cell links of the graph search
(``SliceGraph._links``, less the evaluations it triggers), the escape path's cut, shortcuts and
clearing (:func:`analytic.cage.shortcut.shorten_escape`), the translation-only escape tried before
any slice (:func:`analytic.cage.verify.direct_escape`, 0 in trees without it), and the rest (search loop, contact-leaving
moves, paths through cells, refinement); the same shares summed over all queries; and whether every
verdict, path length and pose count agrees between the trees. The reference numpy workload's time is printed beside.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))

from _baseline import BASELINE, baseline_tree  # noqa: E402
from _reference import print_reference  # noqa: E402

SNIPPET = r"""
import json, math, sys, time, tomllib
from pathlib import Path
import numpy as np
import shapely
from analytic import Polygon, verify_cage
from analytic.cage import Part
import analytic.cage.slices as slices
import analytic.cage.verify as verify

quick = QUICK
d = tomllib.loads(Path("scenarios/ninegon.toml").read_text())
P = Polygon.from_points(d["polygon"]["vertices"])
a, b, box = np.array(d["robots"]["a"]), np.array(d["robots"]["b"]), d["sampling"]["bounds"]
rng = np.random.default_rng(7)
scenes = []
while len(scenes) < 40:
    c = rng.uniform(box[:2], box[2:])
    if P.signed_distance(c[None, :])[0] > 1e-6 * P.diameter:
        scenes.append(("ninegon", P, np.array([a, b, c])))
if not quick:
    from bench_cage import ring_robots, star
    S = star(100, seed=3)
    for _ in range(12):
        gap = rng.uniform(0.02, 0.35)
        scenes.append(("star100", S, ring_robots(S, 5, gap * S.diameter, phase=rng.uniform(0, 2 * math.pi))))

spent = {"slice": 0.0, "links": 0.0, "shorten": 0.0, "direct": 0.0}
stack = []
def timed(name, f):
    # exclusive CPU per category: a wrapped call inside another is not counted twice
    def g(*args, **kw):
        t = time.process_time()
        stack.append(0.0)
        try:
            return f(*args, **kw)
        finally:
            dt = time.process_time() - t
            inner = stack.pop()
            spent[name] += dt - inner
            if stack:
                stack[-1] += dt
    return g
for attr, name in (("_slice", "slice"), ("_links", "links")):
    if hasattr(slices.SliceGraph, attr):  # a tree without the hook leaves that share at 0 (in "rest")
        setattr(slices.SliceGraph, attr, timed(name, getattr(slices.SliceGraph, attr)))
verify.shorten_escape = timed("shorten", verify.shorten_escape)
if hasattr(verify, "direct_escape"):  # the translation-only escape tried before any slice (absent in older trees)
    verify.direct_escape = timed("direct", verify.direct_escape)
parts = {}
rows = []
for label, poly, R in scenes:
    part = parts.setdefault(label, Part(poly, 0.0))
    spent["slice"] = spent["links"] = spent["shorten"] = spent["direct"] = 0.0
    t = time.process_time()
    v = verify_cage(part, R, tolerance=0.01)
    cpu = time.process_time() - t
    n = len(v.path) if v.path is not None else 0
    rows.append([label, v.status.value, n, round(float(v.length), 9), cpu, spent["slice"], spent["links"], spent["shorten"], spent["direct"]])
print(json.dumps(rows))
"""


def run(tree: Path, quick: bool) -> list[list]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tree), str(tree / "benchmarks"), str(REPO / "benchmarks")])
    code = SNIPPET.replace("QUICK", "True" if quick else "False")
    out = subprocess.run([sys.executable, "-c", code], cwd=tree, env=env, check=True, stdout=subprocess.PIPE, text=True).stdout
    return json.loads([ln for ln in out.splitlines() if ln.strip()][-1])


PARTS = ("evaluator", "links", "shorten", "direct", "rest")
#: The old code of the side-by-side rows: main before the query-speed round of 2026-12-21 evening.
OLD = "2ee62c0"


def summary(runs: list[list[list]]) -> tuple[dict, list]:
    """Per polygon: decided, total, and the medians (decided queries) and sums (all) of each CPU share."""
    import numpy as np

    rows = runs[0]
    best = np.min(np.array([[r[4:] for r in rs] for rs in runs], dtype=float), axis=0)  # least of the repeats
    cpu = best[:, 0]
    shares = np.c_[best[:, 1], best[:, 2], best[:, 3], best[:, 4], cpu - best[:, 1:].sum(axis=1)]
    out = {}
    for name in sorted({r[0] for r in rows}):
        tot = [i for i, r in enumerate(rows) if r[0] == name]
        idx = [i for i in tot if rows[i][1] != "undecided"]
        out[name] = {
            "decided": len(idx),
            "total": len(tot),
            "median": float(np.median(cpu[idx])),
            "medians": {k: float(np.median(shares[idx, n])) for n, k in enumerate(PARTS)},
            "sum": float(cpu[tot].sum()),
            "sums": {k: float(shares[tot, n].sum()) for n, k in enumerate(PARTS)},
        }
    return out, [r[:4] for r in rows]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="the 40 nine-gon queries only, one repeat")
    ap.add_argument("--repeats", type=int, default=None, help="turns per tree (default 3, --quick 1)")
    ap.add_argument("--baseline", default=OLD, help=f"git revision of the old code (default {OLD})")
    ap.add_argument("--anchor", default=BASELINE, help=f"a further revision printed for reference, one turn (default {BASELINE})")
    ap.add_argument("--no-anchor", action="store_true", help="skip the anchor revision")
    args = ap.parse_args()
    reps = args.repeats if args.repeats is not None else (1 if args.quick else 3)
    print_reference()
    old_tree = baseline_tree(args.baseline)
    old_runs, new_runs = [], []
    for _ in range(reps):
        old_runs.append(run(old_tree, args.quick))
        new_runs.append(run(REPO, args.quick))
    old, old_rows = summary(old_runs)
    new, new_rows = summary(new_runs)
    anchor = None if args.no_anchor or args.anchor == args.baseline else summary([run(baseline_tree(args.anchor), args.quick)])[0]
    for name in old:
        trees = [(f"old ({args.baseline})", old[name]), ("new (this tree)", new[name])]
        if anchor is not None and name in anchor:
            trees.insert(0, (f"anchor ({args.anchor})", anchor[name]))
        for tag, x in trees:
            m, t = x["medians"], x["sums"]
            print(
                f"{name:8s} {tag:18s}: decided {x['decided']}/{x['total']}; median decided query {1e3 * x['median']:5.1f} ms CPU "
                f"(medians: evaluator {1e3 * m['evaluator']:.1f}, cell links {1e3 * m['links']:.1f}, "
                f"shorten_escape {1e3 * m['shorten']:.1f}, direct_escape {1e3 * m['direct']:.1f}, rest {1e3 * m['rest']:.1f} ms); "
                f"all: {x['sum']:.2f} s = evaluator {t['evaluator']:.2f} + links {t['links']:.2f} + shorten {t['shorten']:.2f} "
                f"+ direct {t['direct']:.2f} + rest {t['rest']:.2f}"
            )
    verdicts = sum(1 for a, b in zip(old_rows, new_rows) if a[:2] == b[:2])
    print(f"verdicts the same on {verdicts}/{len(old_rows)} queries")
    same = sum(1 for a, b in zip(old_rows, new_rows) if a == b)
    diff = [(i, a, b) for i, (a, b) in enumerate(zip(old_rows, new_rows)) if a != b]
    print(f"verdict, pose count and length the same on {same}/{len(old_rows)} queries" + (f"; differing: {diff[:5]}" if diff else ""))
    print(
        f"(least CPU of {reps} turn(s) per query and tree, the anchor's of one; load average {', '.join(f'{x:.1f}' for x in os.getloadavg())} on {os.cpu_count()} cores)"
    )


if __name__ == "__main__":
    main()
