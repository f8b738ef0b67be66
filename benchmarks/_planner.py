"""A reference sampling planner for escape paths: RRT-Connect with random shortcutting.

What a robotics user would run instead of the verifier to get an escape path (OMPL's
RRTConnect + ``PathSimplifier`` style), written here so ``bench_paths.py`` can compare path
lengths on the same cases with the same collision check (:func:`analytic.cage.legs.leg_free`,
contact allowed: ``floor = −TOL.contact · D``) and the same metric ``|Δt| + ρ |Δθ|``.

* states ``(x, y, θ)``: ``x, y`` uniform in the scene's box, ``θ`` uniform in ``[−π, π]``;
* goal tree rooted at up to ``goals`` sampled escape poses (hull-disjoint and collision-free);
* RRT-Connect with step ``step · D``; the path found is cut at its first escape pose and then
  shortened by ``shortcuts`` random shortcuts between points of the path (each leg checked).

It can never prove capture; it stops after ``iterations`` or ``seconds``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from analytic.cage.legs import clearances, leg_free, path_length
from analytic.cage.paths import subdivide
from analytic.cage.scene import Scene
from analytic.cage.shortcut import cut_at_escape


def _dist(scene: Scene, A: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.hypot(A[:, 0] - q[0], A[:, 1] - q[1]) + scene.rho * np.abs(A[:, 2] - q[2])


class _Tree:
    def __init__(self, roots: np.ndarray) -> None:
        self.q = [np.asarray(r, float) for r in roots]
        self.parent = [-1] * len(self.q)

    def arr(self) -> np.ndarray:
        return np.array(self.q)

    def add(self, q: np.ndarray, parent: int) -> int:
        self.q.append(q)
        self.parent.append(parent)
        return len(self.q) - 1

    def branch(self, i: int) -> list[np.ndarray]:
        out = []
        while i >= 0:
            out.append(self.q[i])
            i = self.parent[i]
        return out


def plan(
    scene: Scene,
    *,
    seed: int = 0,
    step: float = 0.1,
    iterations: int = 4000,
    seconds: float = 30.0,
    goals: int = 6,
    shortcuts: int = 300,
) -> np.ndarray | None:
    """An escape path (``(p, 3)`` poses, subdivided to 0.02 D steps) or None when none was found."""
    rng = np.random.default_rng(seed)
    D = scene.D
    floor = -scene.contact_tol
    x0, y0, x1, y1 = scene.box
    t_end = time.perf_counter() + seconds

    def sample(n: int) -> np.ndarray:
        return np.c_[rng.uniform(x0, x1, n), rng.uniform(y0, y1, n), rng.uniform(-math.pi, math.pi, n)]

    roots: list[np.ndarray] = []
    while len(roots) < goals and time.perf_counter() < t_end:
        S = sample(64)
        ok = clearances(scene, S) > 0
        for q in S[ok]:
            if scene.escaped(q):
                roots.append(q)
                if len(roots) >= goals:
                    break
    if not roots:
        return None
    start = scene.start.copy()
    A, B = _Tree(start[None]), _Tree(np.array(roots))
    h = step * D

    def steer(T: _Tree, target: np.ndarray) -> tuple[int, np.ndarray]:
        arr = T.arr()
        d = _dist(scene, arr, target)
        i = int(np.argmin(d))
        near = arr[i]
        if d[i] <= h:
            return i, target.copy()
        return i, near + (target - near) * (h / d[i])

    def extend(T: _Tree, target: np.ndarray) -> tuple[str, int]:
        i, new = steer(T, target)
        if leg_free(scene, T.q[i], new, floor, max_evaluations=256):
            j = T.add(new, i)
            return ("reached" if np.allclose(new, target) else "advanced"), j
        return "trapped", -1

    a_is_start = True
    for _ in range(iterations):
        if time.perf_counter() > t_end:
            return None
        q = sample(1)[0]
        status, j = extend(A, q)
        if status != "trapped":
            target = A.q[j]
            while True:
                st, k = extend(B, target)
                if st != "advanced":
                    break
            if st == "reached":
                pa, pb = A.branch(j), B.branch(k)
                path = pa[::-1] + pb[1:] if a_is_start else pb[::-1] + pa[1:]
                P = np.array(path)
                return _simplify(scene, P, rng, shortcuts)
        A, B = B, A
        a_is_start = not a_is_start
    return None


def _simplify(scene: Scene, P: np.ndarray, rng: np.random.Generator, shortcuts: int) -> np.ndarray:
    """Cut at the first escape pose, then random shortcuts between points of the path (checked legs)."""
    step = 0.02 * scene.D
    P = cut_at_escape(scene, subdivide(P, step, scene.rho))
    floor = -scene.contact_tol
    W = P
    for _ in range(shortcuts):
        if len(W) < 3:
            break
        d = np.diff(W, axis=0)
        seg = np.hypot(d[:, 0], d[:, 1]) + scene.rho * np.abs(d[:, 2])
        s = np.r_[0.0, np.cumsum(seg)]
        x, y = np.sort(rng.uniform(0.0, s[-1], 2))
        a = int(np.clip(np.searchsorted(s, x, side="right") - 1, 0, len(W) - 2))
        b = int(np.clip(np.searchsorted(s, y, side="right") - 1, 0, len(W) - 2))
        if b <= a:
            continue
        qa = W[a] + (x - s[a]) / max(seg[a], 1e-300) * (W[a + 1] - W[a])
        qb = W[b] + (y - s[b]) / max(seg[b], 1e-300) * (W[b + 1] - W[b])
        if a == 0 and x == 0.0:
            qa = W[0]
        if leg_free(scene, qa, qb, floor, max_evaluations=256):
            W = np.vstack([W[: a + 1], qa[None], qb[None], W[b + 1 :]])
            W = W[np.r_[True, np.any(np.diff(W, axis=0) != 0, axis=1)]]
    return cut_at_escape(scene, subdivide(W, step, scene.rho))


def length(scene: Scene, path: np.ndarray) -> float:
    return path_length(scene, path)
