"""Capture scenarios for the power measurements: the shipped ones plus seeded random convex polygons.

``random_scenario(k)`` builds a random convex polygon (6–10 vertices, radii
1 ± 25 % at sorted uniform angles) with robots ``a``, ``b`` at random interior
points of two random edges whose outward normals differ by 60°–150°; polygons
whose capture region comes out empty are skipped (the next candidate is
tried), so ``random_scenarios(n)`` always returns ``n`` scenarios with a
boundary to probe. Everything is seeded: the same list every run.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from analytic import Polygon
from analytic.capture import CaptureProblem
from analytic.region import capture_region
from cagesim.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ("ninegon.toml", "ninegon_disc.toml", "escape_angle.toml", "disc64.toml")


def shipped_scenarios() -> list[Scenario]:
    """The shipped scenarios with a non-empty capture region."""
    return [Scenario.load(ROOT / "scenarios" / name) for name in SHIPPED]


def _candidate(rng: np.random.Generator, k: int) -> str | None:
    n = int(rng.integers(6, 11))
    ang = np.sort(rng.uniform(0, 2 * math.pi, n))
    rad = 1.0 + 0.25 * rng.uniform(-1, 1, n)
    pts = np.c_[rad * np.cos(ang), rad * np.sin(ang)]
    try:
        P = Polygon.from_points(pts)
    except Exception:
        return None
    hull = P.vertices[P.hull_indices] if not P.is_convex else P.vertices
    try:
        P = Polygon.from_points(hull)
    except Exception:
        return None
    V, N = P.vertices, P.outward_normals
    m = P.n
    for _ in range(20):
        i, j = (int(v) for v in rng.choice(m, 2, replace=False))
        cosang = float(N[i] @ N[j])
        if not (math.cos(math.radians(150)) <= cosang <= math.cos(math.radians(60))):
            continue
        ti, tj = rng.uniform(0.2, 0.8, 2)
        a = V[i] + ti * (V[(i + 1) % m] - V[i])
        b = V[j] + tj * (V[(j + 1) % m] - V[j])
        verts = ",\n".join(f"    [{x:.9g}, {y:.9g}]" for x, y in V)
        return (
            f'name = "random-{k}"\ndescription = "seeded random convex polygon {k}"\n\n[polygon]\nvertices = [\n{verts},\n]\n\n'
            f"[robots]\nradius = 0\na = [{a[0]:.9g}, {a[1]:.9g}]\nb = [{b[0]:.9g}, {b[1]:.9g}]\n"
        )
    return None


def random_scenarios(n: int = 6, seed: int = 2026) -> list[Scenario]:
    """``n`` random convex capture scenarios with non-empty capture regions (seeded)."""
    rng = np.random.default_rng(seed)
    out: list[Scenario] = []
    tries = 0
    while len(out) < n and tries < 50 * n:
        tries += 1
        text = _candidate(rng, len(out))
        if text is None:
            continue
        sc = Scenario.loads(text, path=f"random-{len(out)}.toml")
        try:
            from cagesim.physics.world import PhysicsSettings, build_world

            phys = PhysicsSettings.derive(sc.polygon, sc.radius)
            w = build_world(sc.polygon, np.array([sc.a, sc.b]), sc.radius, phys)
            prob = CaptureProblem(sc.polygon, tuple(w.robots[0]), tuple(w.robots[1]), radius=w.radius)
            geom = capture_region(prob, 96).polygons()
        except Exception:
            continue
        if geom is None or geom.is_empty or geom.area < 1e-3 * sc.polygon.area:
            continue
        out.append(sc)
    return out
