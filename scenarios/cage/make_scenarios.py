"""Generate the general-cage scenarios of scenarios/cage/ (non-convex parts, 3–6 robots).

    python scenarios/cage/make_scenarios.py [--check]

Writes one TOML per scenario next to this script (the files are shipped; rerun to rebuild
them) and, with ``--check``, prints ``verify_cage``'s verdict for each. Letter outlines come
from matplotlib's bundled DejaVu Sans (``matplotlib.textpath.TextPath``).

Robots are point robots placed on rays from the part's centroid at a chosen gap outside the
outline's farthest crossing of the ray, or at explicit positions.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from analytic import Polygon, verify_cage  # noqa: E402

HERE = Path(__file__).resolve().parent


def letter(ch: str, size: float = 2.0) -> np.ndarray:
    """The outer outline of a DejaVu Sans letter, centred, about ``size`` tall."""
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextPath

    tp = TextPath((0, 0), ch, size=size, prop=FontProperties(family="DejaVu Sans"))
    rings = [np.asarray(p)[:-1] for p in tp.to_polygons()]
    ring = max(rings, key=lambda r: abs(shapely.Polygon(r).area))
    poly = shapely.Polygon(ring).simplify(0.002 * size)
    v = np.asarray(poly.exterior.coords)[:-1]
    return v - v.mean(axis=0)


def l_bracket() -> np.ndarray:
    return np.array([[0, 0], [2.0, 0], [2.0, 0.5], [0.5, 0.5], [0.5, 1.6], [0, 1.6]])


def tee() -> np.ndarray:
    return np.array([[-0.2, -1.0], [0.2, -1.0], [0.2, 0.6], [1.0, 0.6], [1.0, 1.0], [-1.0, 1.0], [-1.0, 0.6], [-0.2, 0.6]])


def spanner() -> np.ndarray:
    """An open-ended spanner: a handle with a jaw (two prongs round a slot) at each end."""
    return np.array(
        [
            [-2.0, -0.45], [-1.35, -0.45], [-1.2, -0.15], [-0.9, -0.15], [0.9, -0.15], [1.2, -0.15],
            [1.35, -0.45], [2.0, -0.45], [2.0, -0.12], [1.62, -0.12], [1.62, 0.12], [2.0, 0.12],
            [2.0, 0.45], [1.35, 0.45], [1.2, 0.15], [-1.2, 0.15], [-1.35, 0.45], [-2.0, 0.45],
            [-2.0, 0.12], [-1.62, 0.12], [-1.62, -0.12], [-2.0, -0.12],
        ]
    )


def comb(teeth: int = 5) -> np.ndarray:
    """A comb: a spine along the bottom with ``teeth`` teeth pointing up."""
    w, gap, h, base = 0.12, 0.23, 1.0, 0.3
    pts = [[0.0, 0.0]]
    total = teeth * w + (teeth - 1) * gap
    pts.append([total, 0.0])
    top = []
    for t in range(teeth - 1, -1, -1):
        x0 = t * (w + gap)
        top += [[x0 + w, base + h], [x0, base + h]]
        if t > 0:
            top += [[x0, base], [x0 - gap, base]]
    pts += top
    v = np.array(pts)
    return v - v.mean(axis=0)


def ray_robots(V: np.ndarray, angles: list[float], gaps: list[float]) -> np.ndarray:
    P = Polygon.from_points(V)
    c = P.centroid
    ring = P.to_shapely().exterior
    out = []
    for a, g in zip(angles, gaps):
        u = np.array([math.cos(a), math.sin(a)])
        hit = shapely.LineString([c, c + 3 * P.diameter * u]).intersection(ring)
        pts = shapely.get_coordinates(hit)
        d = float(np.max(np.hypot(*(pts - c).T))) if len(pts) else 0.0
        out.append(c + (d + g * P.diameter) * u)
    return np.array(out)


def deg(*a: float) -> list[float]:
    return [math.radians(x) for x in a]


#: name → (description, vertices, robots)
def scenarios() -> dict[str, tuple[str, np.ndarray, np.ndarray]]:
    L = l_bracket()
    T = tee()
    S = spanner()
    K = comb()
    C, Ss, G = letter("C"), letter("S"), letter("G")
    return {
        "l_bracket_caged": ("An L-bracket held by four point robots close round it (gap 4 % D).", L, ray_robots(L, deg(20, 110, 200, 290), [0.04] * 4)),
        "l_bracket_open": ("The L-bracket with three robots spread wide (gap 25 % D): it slips out between them.", L, ray_robots(L, deg(30, 150, 270), [0.25] * 3)),
        "tee_caged": ("A T held by five robots: under each arm, beside the stem's foot and above the bar.", T, np.array([[-0.6, 0.55], [0.6, 0.55], [-0.05, -1.08], [0.0, 1.08], [0.28, -0.6]])),
        "tee_open": ("The T with three robots below its bar: it lifts straight off upwards.", T, np.array([[-0.6, 0.55], [0.6, 0.55], [0.28, -0.6]])),
        "spanner_caged": ("A double open-ended spanner with a robot inside each jaw and two along the handle: the jaws cannot slide off.", S, np.array([[1.85, 0.0], [-1.85, 0.0], [0.0, 0.22], [0.0, -0.22]])),
        "comb_open": ("A comb with robots between its teeth only: it slides off them upwards.", K, np.array([[-0.525, 0.0], [-0.175, 0.0], [0.525, 0.0]])),
        "comb_caged": ("The comb with robots in three gaps between its teeth and one under the spine: it can neither slide off nor turn.", K, np.array([[-0.525, 0.0], [0.175, 0.0], [0.525, 0.0], [0.0, -0.82]])),
        "letter_c_caged": ("The letter C (DejaVu Sans) with a robot in its mouth and five close round it (gap 2 % D).", C, np.vstack([[[0.15, 0.0]], ray_robots(C, deg(36, 108, 180, 252, 324), [0.02] * 5)])),
        "letter_s_open": ("The letter S (DejaVu Sans) with three robots far apart: it escapes.", Ss, ray_robots(Ss, deg(90, 210, 330), [0.2] * 3)),
        "letter_g_caged": ("The letter G (DejaVu Sans) held by six robots close round it (gap 2 % D).", G, ray_robots(G, deg(30, 90, 150, 210, 270, 330), [0.02] * 6)),
        "letter_g_open": ("The letter G with five robots at the same gap: it escapes between them.", G, ray_robots(G, deg(30, 102, 174, 246, 318), [0.02] * 5)),
    }


#: The robot `cagesim validate` samples (``[validation] free``) where ``c`` alone is redundant: a
#: robot without which the part escapes (checked with verify_cage at the physics radius), so the
#: campaign's placements decide between caging and escaping.
FREE = {"comb_caged": "others.0", "letter_c_caged": "others.1", "letter_g_caged": "others.2", "tee_caged": "a"}


def toml(name: str, desc: str, V: np.ndarray, R: np.ndarray) -> str:
    P = Polygon.from_points(V)
    names = ["a", "b", "c"]
    lines = [f'name = "{name}"', f'description = """{desc}"""', "", "[polygon]", "vertices = ["]
    lines += [f"    [{x:.6f}, {y:.6f}]," for x, y in P.vertices]
    lines += ["]", "", "[robots]", "radius = 0"]
    for i, (x, y) in enumerate(R[:3]):
        lines.append(f"{names[i]} = [{x:.6f}, {y:.6f}]")
    if len(R) > 3:
        lines.append("others = [" + ", ".join(f"[{x:.6f}, {y:.6f}]" for x, y in R[3:]) + "]")
    xmin, ymin, xmax, ymax = P.bounds
    pad = 0.3 * P.diameter
    lines += ["", "[sampling]", f"bounds = [{xmin - pad:.4f}, {ymin - pad:.4f}, {xmax + pad:.4f}, {ymax + pad:.4f}]", "samples = 60", ""]
    if name in FREE:
        lines += ["[validation]", f'free = "{FREE[name]}"', ""]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true", help="print verify_cage's verdict for each")
    args = ap.parse_args()
    for name, (desc, V, R) in scenarios().items():
        path = HERE / f"{name}.toml"
        path.write_text(toml(name, desc, V, R))
        msg = f"{path.name}: {Polygon.from_points(V).n} vertices, {len(R)} robots"
        if args.check:
            v = verify_cage(V, R)
            msg += f" -> {v.status.value} ({v.evaluations} slice evaluations)"
        print(msg)


if __name__ == "__main__":
    main()
