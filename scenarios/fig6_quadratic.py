"""Fig. 6 of Erickson et al.: a convex polygon whose canonical motions pass Ω(n²) critical orientations.

Run ``python scenarios/fig6_quadratic.py`` to print the number of critical orientations
(both directions) as n grows; the test suite reuses :func:`fig6_problem`.

The construction (Section IV A, made concrete). Let ``ρ = |ab| = 1``.

* The *far chain* ``F``: ``m`` edges whose vertices lie on the circle of radius
  ``1 + g`` about the origin ``O``, at polar angles ``φ_lo … φ_hi`` (step ``Δ``). An
  edge dips below the circle by its sagitta ``h ≈ Δ²/8``; we take ``g = h/2``, so the
  far chain weaves around the unit circle: vertices at ``1 + h/2``, edge midpoints
  at ``1 − h/2``.
* The *near chain* ``N``: ``k`` vertices spread over ``|x| ≤ w = 0.3 h`` on a very
  flat convex parabola through ``O`` (plus two end vertices at ``x = ±3h``).

While ``a`` is on ``N`` near ``O`` and ``b`` is on ``F`` at polar angle ``φ``, the
chord condition ``|ab| = 1`` gives, to first order, ``x_a cos φ ≈ r_F(φ) − 1``: as
``b`` runs along one far edge, ``r_F − 1`` goes from ``+h/2`` to ``−h/2`` and back,
so ``a`` sweeps the whole near chain (``|x_a| ≥ h/2 > w``) twice — ``a`` reverses its
motion once per far edge, exactly as the paper's Fig. 6(a) describes, and each sweep
crosses all ``k`` near vertices (Fig. 6(b)). With ``k = m`` the polygon has
``n = 2m + 3`` vertices and the two canonical motions together (which run until the
escape angles on either side, since ``|ab|`` exceeds the width) pass about
``2 k m ≈ n²/2`` critical orientations.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analytic import Polygon  # noqa: E402

__all__ = ["fig6_problem", "count_critical", "main"]

PHI_LO = math.radians(20.0)
PHI_HI = math.radians(60.0)


def fig6_problem(m: int, k: int | None = None) -> tuple[Polygon, np.ndarray, np.ndarray]:
    """The Fig. 6 polygon with ``m`` far edges and ``k`` (default ``m``) near vertices, and robots a, b.

    Returns
    -------
    polygon : Polygon
        ``n = k + m + 3`` vertices, counter-clockwise, diameter about 1.
    a, b : (2,) float
        ``a`` on a near-chain edge close to ``O``, ``b`` on the far chain with ``|ab| = 1``.
    """
    if m < 2:
        raise ValueError(f"fig6_problem needs m >= 2, got {m}")
    k = m if k is None else int(k)
    delta = (PHI_HI - PHI_LO) / m
    h = 1.0 - math.cos(delta / 2)  # sagitta of a far edge (relative to radius 1)
    g = h / 2
    w = 0.3 * h
    W = 3.0 * h
    kappa = 0.02
    xs = np.r_[-W, np.linspace(-w, w, k), W]
    near = np.c_[xs, kappa * (xs**2 - W**2) / W]
    phi = PHI_LO + delta * np.arange(m + 1)
    far = (1.0 + g) * np.c_[np.cos(phi), np.sin(phi)]
    P = Polygon.from_points(np.r_[near, far])
    # a: midpoint of the near edge closest to O; b: on the far chain at distance 1,
    # the crossing closest to the middle of the far chain.
    mid = k // 2
    a = 0.5 * (near[mid] + near[mid + 1])
    b = _far_point_at_distance(far, a, 1.0, 0.5 * (PHI_LO + PHI_HI))
    return P, a, b


def _far_point_at_distance(far: np.ndarray, a: np.ndarray, rho: float, phi_target: float) -> np.ndarray:
    """The point of the far chain at distance ``rho`` from ``a`` nearest the polar angle ``phi_target``."""
    best, best_err = None, math.inf
    for p, q in zip(far[:-1], far[1:]):
        d = q - p
        f = p - a
        # |f + t d|² = ρ²
        A, B, C = d @ d, 2 * f @ d, f @ f - rho * rho
        disc = B * B - 4 * A * C
        if disc < 0:
            continue
        for t in ((-B - math.sqrt(disc)) / (2 * A), (-B + math.sqrt(disc)) / (2 * A)):
            if 0.0 < t < 1.0:
                x = p + t * d
                err = abs(math.atan2(x[1], x[0]) - phi_target)
                if err < best_err:
                    best, best_err = x, err
    if best is None:
        raise RuntimeError("no far-chain point at the requested distance")
    return best


def count_critical(m: int, k: int | None = None) -> dict:
    """Critical orientations of the Fig. 6 problem (both directions) from :func:`analytic.critical_orientations`."""
    from analytic import CaptureProblem, critical_orientations

    P, a, b = fig6_problem(m, k)
    t0 = time.perf_counter()
    crit = critical_orientations(CaptureProblem(P, a, b))
    dt = time.perf_counter() - t0
    ccw, cw = crit.ccw, crit.cw
    return {
        "n": P.n,
        "ccw": len(ccw.angles),
        "cw": len(cw.angles),
        "total": len(ccw.angles) + len(cw.angles),
        "escape_ccw": ccw.escape_angle,
        "escape_cw": cw.escape_angle,
        "seconds": dt,
    }


def main(ms: tuple[int, ...] = (4, 8, 16, 32, 64)) -> list[dict]:
    """Print the count of critical orientations for growing n and return the rows."""
    rows = []
    print(f"{'n':>5} {'ccw':>7} {'cw':>7} {'total':>7} {'total/n²':>9} {'ms':>8}")
    for m in ms:
        row = count_critical(m)
        rows.append(row)
        print(f"{row['n']:>5} {row['ccw']:>7} {row['cw']:>7} {row['total']:>7} {row['total'] / row['n'] ** 2:>9.3f} {row['seconds'] * 1e3:>8.2f}")
    return rows


if __name__ == "__main__":
    main()
