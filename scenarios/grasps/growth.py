"""How the number of immobilizing grasps grows with n on the paper's examples (run from the repo root).

    /tmp/venv/bin/python scenarios/grasps/growth.py [--quick]

Prints, per family, the tuple counts for increasing n and the fitted exponent of
``count ~ n^k`` next to what the paper proves: Fig. 7 Ω(n⁴) form-closure quadruples,
Fig. 9 Θ(n³) 2nd-order triples (and line grasps), Fig. 10 O(1), a rectilinear polygon
Ω(n²) quadruples (Theorem 4(ii)), and the regular 64-gon's shrinking form-closure margins.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from analytic import (  # noqa: E402
    Polygon,
    form_closure_grasps,
    is_form_closure,
    is_second_order_immobile,
    line_grasps,
    second_order_grasps,
)
from analytic.grasps_examples import (  # noqa: E402
    fig7_polygon,
    fig9_polygon,
    fig10_polygon,
    rectilinear_polygon,
)

console = Console(highlight=False)


def table(title: str, columns: list[str], rows: list[list[object]]) -> Table:
    """A rich table of the rows (this script's own; the CLI's console module is private)."""
    t = Table(title=title, title_justify="left", header_style="bold")
    for name in columns:
        t.add_column(name, overflow="fold")
    for r in rows:
        t.add_row(*[f"{v:.4g}" if isinstance(v, float) else str(v) for v in r])
    return t


def exponent(ns: list[int], counts: list[int]) -> float:
    ok = [(n, c) for n, c in zip(ns, counts) if c > 0]
    if len(ok) < 2:
        return float("nan")
    x, y = np.log([n for n, _ in ok]), np.log([c for _, c in ok])
    return float(np.polyfit(x, y, 1)[0])


def family(title: str, make, kind, ns: list[int], claim: str) -> None:  # noqa: ANN001
    rows, Ns, counts = [], [], []
    for n in ns:
        P = make(n)
        t0 = time.perf_counter()
        g = kind(P)
        dt = time.perf_counter() - t0
        Ns.append(P.n)
        counts.append(len(g))
        rows.append([P.n, len(g), g.stats.get("candidates"), f"{dt:.2f}"])
    console.print(table(title, ["n", "tuples", "candidates", "seconds"], rows))
    console.print(f"  paper: {claim}; fitted exponent of tuples ~ n^k: k = {exponent(Ns, counts):.2f}\n")


def main() -> None:
    quick = "--quick" in sys.argv
    family("Fig. 7 stadium: form closure", fig7_polygon, form_closure_grasps, [12, 16, 20, 24] if quick else [12, 16, 24, 32, 40], "Omega(n^4) (small n: m = (n-4)/4 edges per chain, m^4 of them one per chain)")
    family("Fig. 9 n-gon: 2nd order", fig9_polygon, second_order_grasps, [8, 16, 32, 64] if quick else [16, 32, 64, 128], "Theta(n^3)")
    family("Fig. 9 n-gon: line", fig9_polygon, line_grasps, [8, 16, 32] if quick else [16, 32, 64, 128], "Theta(n^3)")
    family("Fig. 10: 2nd order", fig10_polygon, second_order_grasps, [33, 129, 513] if quick else [33, 129, 513, 2049], "O(1)")
    family("Fig. 10: line", fig10_polygon, line_grasps, [33, 129, 513] if quick else [33, 129, 513, 2049], "O(1)")
    family("Rectilinear: form closure", rectilinear_polygon, form_closure_grasps, [8, 16, 24] if quick else [8, 16, 24, 32, 40], "Omega(n^2)")

    # Equilateral triangle, rectangle pinwheel, and the disc-like 64-gon.
    T = Polygon.from_points([(0, 0), (1, 0), (0.5, 3**0.5 / 2)])
    mids = (T.vertices + np.roll(T.vertices, -1, axis=0)) / 2
    R = Polygon.from_points([(0, 0), (2, 0), (2, 1), (0, 1)])
    pin = [(1.5, 0.0), (2.0, 0.25), (0.5, 1.0), (0.0, 0.75)]
    rows = [
        ["triangle, edge midpoints", is_form_closure(T, mids).immobile, is_second_order_immobile(T, mids).immobile],
        ["rectangle, pinwheel", is_form_closure(R, pin).immobile, is_second_order_immobile(R, pin).immobile],
    ]
    console.print(table("predicates on the examples", ["grasp", "form closure", "2nd order"], rows))
    rows = []
    rng = np.random.default_rng(0)
    for n in (8, 16, 32, 64):
        P = Polygon.regular(n)
        best = 0.0
        closed = 0
        for _ in range(400):
            e = rng.integers(n, size=4)
            f = P.vertices[e] + rng.uniform(0.02, 0.98, 4)[:, None] * P.edge_vectors[e]
            v = is_form_closure(P, f)
            if v.immobile:
                closed += 1
                best = max(best, v.margin)
        rows.append([n, closed, f"{best:.2e}"])
    console.print(
        table(
            "regular n-gon, 400 random 4-finger grasps",
            ["n", "closed", "best margin"],
            rows,
        )
    )
    console.print("  the best form-closure margin (smallest normalised triple determinant) shrinks like 1/n:")
    console.print("  a disc has no form-closure grasp; the 64-gon has some, all within a few percent of critical.")


if __name__ == "__main__":
    main()
