"""Standard shapes shared by the tests (reuse them through ``pytest.mark.parametrize``)."""

from __future__ import annotations

import numpy as np

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
TRIANGLE = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3) / 2]])
RECTANGLE = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
PARALLELOGRAM = np.array([[0.0, 0.0], [2.0, 0.0], [2.6, 1.0], [0.6, 1.0]])
L_SHAPE = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]])
#: A square with a collinear vertex in the middle of its bottom edge.
SQUARE_COLLINEAR = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def regular(n: int, radius: float = 1.0, phase: float = 0.0) -> np.ndarray:
    """(n, 2) vertices of a regular n-gon, counter-clockwise."""
    t = phase + 2 * np.pi * np.arange(n) / n
    return np.c_[radius * np.cos(t), radius * np.sin(t)]


NINEGON = regular(9)

CONVEX_SHAPES = {
    "square": SQUARE,
    "triangle": TRIANGLE,
    "rectangle": RECTANGLE,
    "parallelogram": PARALLELOGRAM,
    "ninegon": NINEGON,
    "square_collinear": SQUARE_COLLINEAR,
}
ALL_SHAPES = {**CONVEX_SHAPES, "l_shape": L_SHAPE}


def random_convex(rng: np.random.Generator, n: int, radius: float = 1.0) -> np.ndarray:
    """(n, 2) random convex polygon: ``n`` points at sorted random angles on a circle of ``radius``."""
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    pts = np.c_[radius * np.cos(t), radius * np.sin(t)]
    return pts


def random_star(rng: np.random.Generator, n: int, depth: float = 0.5) -> np.ndarray:
    """(n, 2) random star-shaped simple polygon around the origin (non-convex in general)."""
    # One angle per slot of a jittered grid: strictly increasing and inside [0, 2π) for any n.
    t = (np.arange(n) + rng.uniform(0.05, 0.95, n)) * (2 * np.pi / n)
    r = 1.0 - depth * rng.random(n)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def gap_all_directions(A: np.ndarray, B: np.ndarray) -> float:
    """Brute-force reference for hull_gap: the separation maximised over a superset of the
    directions where it can peak (normals of every pair within A and within B, every a - b)."""
    dirs = [(A[:, None, :] - B[None, :, :]).reshape(-1, 2)]
    for S in (A, B):
        d = (S[:, None, :] - S[None, :, :]).reshape(-1, 2)
        dirs += [np.c_[d[:, 1], -d[:, 0]], np.c_[-d[:, 1], d[:, 0]]]
    U = np.concatenate(dirs)
    norm = np.hypot(U[:, 0], U[:, 1])
    if not (norm > 0).any():
        return 0.0
    U = U[norm > 0] / norm[norm > 0, None]
    return float(((A @ U.T).min(axis=0) - (B @ U.T).max(axis=0)).max())
