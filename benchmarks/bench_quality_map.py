"""Quality map (escape clearance) wall time on 2 workers; goal: 128 × 128 in ≤ 20 s.

Run: ``python benchmarks/bench_quality_map.py [--quick] [--resolution N] [--workers W] [--scenes A,B] [--baseline REV]``
(``--quick``: 16 × 16 on one scenario; default 48 × 48 on two, old and new: a 128 × 128 map of the
old code takes minutes; ``--resolution 128`` for the goal's size). Each map runs in a subprocess,
this tree's and the baseline revision's (``benchmarks/_baseline.py``), printed one above the other.

Scenes: shipped ``scenarios/cage`` placements with the last robot free (``tee_open``: the T with
robots a, b below its bar; ``letter_g_open``). Timed: one :func:`analytic.quality_map` call,
``measure="clearance"``, tolerance 0.5 % D, wall clock. Printed: pixels by status, expensive
per-pixel ``escape_clearance`` runs against pixels closed by a re-checked path and the shared
upper bound, ms per pixel, CPU seconds of all processes (the workers' too), whether the old and
new maps agree on every pixel's status and verdict, and the time a 128 × 128 map would take at the same rate (an
extrapolation, labelled as such: the share of reused pixels changes with resolution). The load
average is printed: the figures are wall clock on a shared machine.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


GOAL = "goal: 128 × 128 clearance map ≤ 20 s wall on 2 workers"
ANCHOR = "Welle et al. (2019/2021): heat maps from CageClearanceNN on a GPU, no bounds"


#: One map, timed; run on this tree and (in a subprocess) on the baseline revision.
SNIPPET = """
import json, os, resource, time
import numpy as np
from analytic.cage.quality_map import PixelStatus, quality_map
from cagesim.scenario import Scenario
s = Scenario.load(os.path.join("scenarios", "cage", "{name}.toml"))
ch0 = resource.getrusage(resource.RUSAGE_CHILDREN)
w0, c0 = time.perf_counter(), time.process_time()
m = quality_map(s.polygon, s.robots, s.radius, free=len(s.robots) - 1, measure="clearance", resolution={N}, tolerance={tol}, workers={workers})
w1, c1 = time.perf_counter() - w0, time.process_time() - c0
ch1 = resource.getrusage(resource.RUSAGE_CHILDREN)
kids = (ch1.ru_utime + ch1.ru_stime) - (ch0.ru_utime + ch0.ru_stime)
print(json.dumps(dict(wall=w1, cpu=c1, cpu_all=c1 + kids, n=len(s.polygon.vertices), k=len(s.robots),
                      counts={{c.name.lower(): int(np.sum(m.status == c)) for c in PixelStatus}}, runs=m.runs, reused=m.reused,
                      status=np.asarray(m.status).astype(int).tolist(), verdict=np.asarray(m.verdict).astype(int).tolist())))
"""


def _here(code: str) -> dict[str, object]:
    import json
    import subprocess

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(ROOT / "benchmarks")])
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True, stdout=subprocess.PIPE, text=True)
    return json.loads(proc.stdout.splitlines()[-1])  # type: ignore[no-any-return]


def _line(label: str, name: str, N: int, m: dict[str, object], first: dict[str, object] | None = None) -> None:
    wall = float(m["wall"])  # type: ignore[arg-type]
    per = wall / (N * N)
    same = ""
    if first is not None:
        same = (
            f"; status {'identical' if m['status'] == first['status'] else 'DIFFERS'}, "
            f"verdict {'identical' if m['verdict'] == first['verdict'] else 'DIFFERS'} to the row above"
        )
    print(
        f"  {label:<22} {name:15s} {m['n']} vertices, {m['k']} robots: {wall:7.1f} s wall "
        f"(CPU {float(m.get('cpu_all', m['cpu'])):.1f} s in all processes, parent {float(m['cpu']):.1f} s), "  # type: ignore[arg-type]
        f"{1e3 * per:6.1f} ms/pixel; {m['counts']}; escape_clearance runs {m['runs']}, reused {m['reused']}; "
        f"128×128 at this rate (extrapolated): {per * 128 * 128:.0f} s{same}",
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--resolution", type=int)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tolerance", type=float, default=0.005)
    ap.add_argument("--no-baseline", action="store_true", help="skip the old code's run")
    ap.add_argument("--scenes", default=None, help="comma list of scenarios/cage names (default tee_open,letter_g_open; --quick: tee_open)")
    ap.add_argument("--baseline", default=None, help="git revision of the old code (default benchmarks/_baseline.BASELINE)")
    a = ap.parse_args()
    N = a.resolution or (16 if a.quick else 48)
    names = a.scenes.split(",") if a.scenes else (["tee_open"] if a.quick else ["tee_open", "letter_g_open"])
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; {N} × {N}, {a.workers} workers, tolerance {a.tolerance:.2%} D")
    from benchmarks._baseline import BASELINE, run_baseline
    from benchmarks._reference import print_reference

    print_reference()
    ref = a.baseline or BASELINE
    for name in names:
        code = SNIPPET.format(name=name, N=N, tol=a.tolerance, workers=a.workers)
        new = _here(code)
        _line("this tree", name, N, new)
        if not a.no_baseline:
            _line(f"baseline {ref}", name, N, run_baseline(ref, code), new)
    print(GOAL)
    print(ANCHOR)


if __name__ == "__main__":
    main()
