"""Write the polygon files of this folder from :mod:`analytic.grasps_examples` (run from the repo root).

    /tmp/venv/bin/python scenarios/grasps/make_polygons.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))

from analytic import Polygon  # noqa: E402
from analytic.grasps_examples import (  # noqa: E402
    fig7_polygon,
    fig9_polygon,
    fig10_polygon,
    rectilinear_polygon,
)

R3 = np.sqrt(3.0)
FILES = {
    "fig7_stadium": (fig7_polygon(24), "Fig. 7: a stadium with four convex chains; four fingers on four different chains always close (Omega(n^4) quadruples)."),
    "fig9_ngon": (fig9_polygon(16), "Fig. 9: an almost regular 16-gon; every slab contains the centre (Theta(n^3) 2nd-order triples)."),
    "fig10": (fig10_polygon(33), "Fig. 10: two long edges e1, e2 and a concave chain (short-edge subchains joined by e_c); one 2nd-order triple (e1, e2, e_c)."),
    "rectilinear": (rectilinear_polygon(32), "Theorem 4(ii): a rectilinear staircase diamond, Omega(n^2) form-closure quadruples, no 2nd-order triple."),
    "triangle": (Polygon.from_points([(0, 0), (1, 0), (0.5, R3 / 2)]), "Equilateral triangle: fingers at the edge midpoints are 2nd-order immobile but not in form closure."),
    "rectangle": (Polygon.from_points([(0, 0), (2, 0), (2, 1), (0, 1)]), "Rectangle: a pinwheel of four fingers is in form closure (the only quadruple is the four edges)."),
    "disc64": (Polygon.regular(64), "Regular 64-gon, nearly a disc: normals nearly concurrent, form-closure cells have tiny margins."),
    "trident": (
        Polygon.from_points(
            [(-3.5, -2.0), (-2 / R3, -2.0), (-5 / R3, 1.0), (-0.5, 1.0), (-0.5, -1.0), (0.5, -1.0), (0.5, 1.0),
             (5 / R3, 1.0), (2 / R3, -2.0), (3.5, -2.0), (3.5, 2.0), (-3.5, 2.0)]
        ),
        "Counter-example to Lemma 1: fingers at (0,-1), (+-sqrt3,-1) have concurrent normals with p on one l+, yet the part can escape (Rimon-Burdick).",
    ),
}


def toml(name: str, polygon: Polygon, description: str) -> str:
    rows = ",\n".join(f"    [{x!r}, {y!r}]" for x, y in polygon.vertices.tolist())
    return f'name = "{name}"\ndescription = """{description}"""\n\n[polygon]\nvertices = [\n{rows},\n]\n'


if __name__ == "__main__":
    for name, (poly, desc) in FILES.items():
        (HERE / f"{name}.toml").write_text(toml(name, poly, desc))
        print(f"wrote {HERE / (name + '.toml')} (n = {poly.n})")
