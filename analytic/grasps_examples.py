"""The paper's example polygons (van der Stappen et al.), parametrised by the vertex count.

- :func:`fig7_polygon` — a stadium: two long horizontal edges, two short vertical edges
  and four convex quarter-circle chains; four fingers on the four chains always give
  form closure, so ``|Q(P)| = Ω(n⁴)`` (Fig. 7).
- :func:`fig9_polygon` — an almost regular n-gon; every slab contains the centre, so
  ``Θ(n³)`` triples are 2nd-order immobilizing (Fig. 9).
- :func:`fig10_polygon` — two long edges ``e1, e2`` meeting at a flat apex and a concave
  chain: two subchains of short edges (near the ends) joined by a long edge ``e_c``
  (Fig. 10). Every orientation-feasible triple contains ``e1`` and ``e2``; with the
  short edges kept beyond the shadow of ``slab(e1) ∩ slab(e2)`` the only 2nd-order triple
  is ``(e1, e2, e_c)``. (With the short edges spread along the whole chain every
  ``(e1, e2, c)`` is reported: full slabs of the short edges meet ``slab(e1) ∩ slab(e2)``
  below the chain, so the figure's claim depends on this placement.)
- :func:`rectilinear_polygon` — a staircase "diamond" with ``n/4`` edges of each normal
  direction: ``Ω(n²)`` form-closure quadruples (Theorem 4(ii)).
"""

from __future__ import annotations

import numpy as np

from .polygon import Polygon

__all__ = ["fig7_polygon", "fig9_polygon", "fig10_polygon", "rectilinear_polygon"]


def fig7_polygon(n: int, half_length: float = 2.0, radius: float = 1.0) -> Polygon:
    """Stadium with four convex chains of ``m = (n − 4) // 4`` edges each (``n ≥ 8``)."""
    m = max(1, (n - 4) // 4)
    phi0 = 0.25 * (np.pi / 2) / m  # half-angle of the short vertical chord at each end
    pts = []
    for cx, start in ((half_length, -np.pi / 2), (-half_length, np.pi / 2)):
        # lower quarter (or upper on the left), vertical chord, upper quarter
        a = np.linspace(start, start + np.pi / 2 - phi0, m + 1)
        b = np.linspace(start + np.pi / 2 + phi0, start + np.pi, m + 1)
        for t in np.r_[a, b]:
            pts.append((cx + radius * np.cos(t), radius * np.sin(t)))
    return Polygon.from_points(np.array(pts))


def fig9_polygon(n: int, jitter: float = 0.02, seed: int = 0) -> Polygon:
    """An almost regular ``n``-gon (vertex angles jittered by ``jitter`` of a step)."""
    rng = np.random.default_rng(seed)
    t = 2 * np.pi * (np.arange(n) + jitter * rng.uniform(-1, 1, n)) / n
    return Polygon.from_points(np.c_[np.cos(t), np.sin(t)])


def fig10_polygon(n: int, width: float = 1.0, apex: float = 0.1, chain_end: float = 0.7, slopes: tuple[float, float] = (0.05, 0.02)) -> Polygon:
    """The Fig. 10 polygon with ``n`` vertices (``n ≥ 7``, odd counts round down).

    Vertices: ``A = (−width, 0)``; a left subchain of ``m = (n − 3) // 2`` short edges whose
    directions decrease from ``slopes[0]`` to ``slopes[1]`` radians (concave) up to
    ``x = −chain_end``; the long edge ``e_c`` to ``x = +chain_end``; the mirror subchain
    down to ``B = (width, 0)``; ``e1 = B → T`` and ``e2 = T → A`` with the apex ``T``
    ``apex`` above the chain ends.
    """
    m = max(1, (n - 3) // 2)
    ang = np.linspace(slopes[0], slopes[1], m)
    d = np.c_[np.cos(ang), np.sin(ang)]
    step = (width - chain_end) / d[:, 0].sum()
    left = np.vstack([[-width, 0.0], np.array([-width, 0.0]) + np.cumsum(step * d, axis=0)])
    right = left[::-1].copy()
    right[:, 0] *= -1
    top = left[-1, 1] + apex
    return Polygon.from_points(np.vstack([left, right, [[0.0, top]]]))


def rectilinear_polygon(n: int) -> Polygon:
    """A rectilinear staircase diamond with about ``n`` vertices (``k = n // 8`` steps per side)."""
    k = max(1, n // 8)
    pts = []
    # Right-bottom staircase from (0, -k) to (k, 0), then around counter-clockwise.
    x, y = 0.0, -float(k)
    # Each quadrant's staircase steps along the outside of the diagonal.
    for dx, dy, x_first in ((1, 1, True), (-1, 1, False), (-1, -1, True), (1, -1, False)):
        for _ in range(k):
            pts.append((x, y))
            if x_first:
                x += dx
            else:
                y += dy
            pts.append((x, y))
            if x_first:
                y += dy
            else:
                x += dx
    return Polygon.from_points(np.array(pts))
