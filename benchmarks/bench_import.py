"""``cagesim import``: a 1,000-segment SVG, 1,000-segment DXFs and a 1024² mask, each in ≤ 1 s (issue 19).

Run: ``python benchmarks/bench_import.py [--quick]`` (``--quick``: best of 2 instead of 5, no CLI run).

Inputs (written by the project into a temporary folder, seeded):

- SVG: one ``<path>`` of 1,000 segments around a star-shaped outline (radius 100 ± 30 %, 250 each of
  lines, quadratic Béziers, cubic Béziers and elliptic arcs, in turn), inside a group with a
  rotation and a scale, in a ``viewBox`` drawing in millimetres.
- DXF: a closed ``LWPOLYLINE`` of 1,000 vertices whose every other segment has a bulge (500 arcs),
  and a closed cubic ``SPLINE`` of 1,000 control points (about 1,000 Bézier pieces).
- Mask: a 1024 × 1024 PNG of a star-shaped blob with 12 fingers (about 4,000 boundary pixels).

Timed: :func:`cagesim.importers.import_part` from the file on disk to the validated
:class:`analytic.Polygon` (read, parse, flatten, trace, check, simplify, measure the error), with
the default tolerance (1e-3 D; masks at least one pixel): best of 5 runs in one process (the
format libraries already imported), and the first call of a fresh process (its library imports
included). Then the command line, ``cagesim import FILE --out …``, wall time of the whole process.
"""

from __future__ import annotations

import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks._reference import print_reference  # noqa: E402
from cagesim.importers import import_part  # noqa: E402
from tests.fixtures.make_fixtures import write_dxf, write_png, write_svg  # noqa: E402


def _radius(t: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    k = np.arange(1, 6)
    a = rng.normal(0, 0.06, 5)
    p = rng.uniform(0, 2 * math.pi, 5)
    return 100.0 * (1.0 + (a[None, :] * np.cos(k[None, :] * t[:, None] + p[None, :])).sum(axis=1) + 0.1 * np.cos(9 * t))


def svg_1000(folder: Path) -> Path:
    """One path of 1,000 segments: lines, quadratics, cubics and arcs in turn."""
    rng = np.random.default_rng(1)
    n = 1000
    t = 2 * math.pi * np.arange(n + 1) / n
    r = _radius(t, rng)
    pts = np.c_[r * np.cos(t), -r * np.sin(t)]
    pts[-1] = pts[0]
    d = [f"M {pts[0, 0]:.6f} {pts[0, 1]:.6f}"]
    for i in range(n):
        a, b = pts[i], pts[i + 1]
        mid = (a + b) / 2
        normal = np.array([-(b - a)[1], (b - a)[0]]) * 0.3
        kind = i % 4
        if kind == 0:
            d.append(f"L {b[0]:.6f} {b[1]:.6f}")
        elif kind == 1:
            c = mid + normal
            d.append(f"Q {c[0]:.6f} {c[1]:.6f} {b[0]:.6f} {b[1]:.6f}")
        elif kind == 2:
            c1, c2 = a + (b - a) / 3 + normal, a + 2 * (b - a) / 3 - normal
            d.append(f"C {c1[0]:.6f} {c1[1]:.6f} {c2[0]:.6f} {c2[1]:.6f} {b[0]:.6f} {b[1]:.6f}")
        else:
            chord = float(np.hypot(*(b - a)))
            d.append(f"A {chord:.6f} {0.7 * chord:.6f} 15 0 1 {b[0]:.6f} {b[1]:.6f}")
    d.append("Z")
    path = f'<g transform="translate(150 150) rotate(17) scale(0.5)"><path id="outline" d="{" ".join(d)}"/></g>'
    return write_svg(folder / "outline1000.svg", [path], width="300mm", height="300mm", viewbox="0 0 300 300")


def dxf_bulges_1000(folder: Path) -> Path:
    """A closed LWPOLYLINE of 1,000 vertices, every other segment an arc (bulge ±0.2)."""
    rng = np.random.default_rng(2)
    t = 2 * math.pi * np.arange(1000) / 1000
    r = _radius(t, rng)
    pts = np.c_[r * np.cos(t), r * np.sin(t)]
    bulges = np.where(np.arange(1000) % 2 == 0, 0.2, 0.0) * np.where(np.arange(1000) % 4 == 0, 1.0, -1.0)
    return write_dxf(folder / "bulges1000.dxf", [{"type": "lwpolyline", "points": pts, "bulges": bulges}])


def dxf_spline_1000(folder: Path) -> Path:
    """A closed cubic SPLINE through 1,000 control points."""
    rng = np.random.default_rng(3)
    t = 2 * math.pi * np.arange(1000) / 1000
    r = _radius(t, rng)
    ctrl = np.c_[r * np.cos(t), r * np.sin(t)]
    return write_dxf(folder / "spline1000.dxf", [{"type": "spline", "control": ctrl, "closed": True}])


def mask_1024(folder: Path) -> Path:
    """A 1024² PNG of a blob with 12 fingers."""
    h = w = 1024
    yy, xx = np.mgrid[:h, :w]
    x, y = xx - 511.5, yy - 511.5
    theta = np.arctan2(y, x)
    r = 300 + 150 * np.maximum(0, np.cos(6 * theta)) ** 3 + 40 * np.cos(12 * theta + 0.3)
    mask = np.hypot(x, y) < r
    return write_png(folder / "mask1024.png", mask)


def _best(f, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def _fresh(path: Path) -> tuple[float, float]:
    """(seconds importing cagesim.importers, seconds of the first import_part call) in a new process."""
    code = (
        "import time; t0 = time.perf_counter(); from cagesim.importers import import_part; t1 = time.perf_counter(); "
        f"import_part({str(path)!r}); print(t1 - t0, time.perf_counter() - t1)"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    a, b = out.split()
    return float(a), float(b)


def _cli(path: Path, out: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cagesim", "import", str(path), "--out", str(out)], cwd=ROOT, capture_output=True, check=True)
    return time.perf_counter() - t0


def main(quick: bool = False) -> None:
    print_reference()
    repeats = 2 if quick else 5
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        inputs = [
            ("SVG, 1,000 segments (L/Q/C/A)", svg_1000(folder)),
            ("DXF LWPOLYLINE, 1,000 vertices, 500 arcs", dxf_bulges_1000(folder)),
            ("DXF SPLINE, 1,000 control points", dxf_spline_1000(folder)),
            ("PNG mask, 1024 x 1024", mask_1024(folder)),
        ]
        print(f"\n{'input':<42} {'bytes':>8} {'flat.':>6} {'verts':>6} {'err / D':>9} {'warm s':>7} {'1st call':>8} {'+imports':>8} {'CLI s':>6}  goal <= 1 s")
        for name, path in inputs:
            part = import_part(path)
            warm = _best(lambda path=path: import_part(path), repeats)
            imports, first = _fresh(path)
            cli = math.nan if quick else _cli(path, folder / "out.toml")
            verdict = "met" if warm <= 1.0 else "NOT met"
            print(
                f"{name:<42} {path.stat().st_size:>8} {part.flattened_vertices:>6} {part.polygon.n:>6} "
                f"{part.hausdorff_relative:>9.2e} {warm:>7.3f} {first:>8.3f} {imports:>8.3f} {cli:>6.2f}  {verdict} (warm)"
            )
    print(
        "\nwarm: best of %d calls in one process; 1st call: the first call in a new process (the format library's"
        "\nimport included); +imports: importing cagesim.importers (numpy, shapely, analytic) before it;"
        "\nCLI: wall time of `python -m cagesim import FILE --out F` (interpreter start and every import included)." % repeats
    )


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
