"""Independent references for the immobility predicates (used only by the tests).

- :func:`lp_form_closure` — form closure as a linear programme on the wrench matrix,
  solved by a small dense two-phase simplex with Bland's rule (no shared code with
  :mod:`analytic.immobility`, which decides by determinant signs).
- :func:`escape_margin` — finite-motion check of a 3-finger grasp with concurrent normals:
  rotate by ``θ`` about the concurrency point and choose the best translation; a
  positive best smallest gap means the part escapes (mobile).
"""

from __future__ import annotations

import numpy as np


def _simplex(A: np.ndarray, b: np.ndarray, c: np.ndarray, eps: float = 1e-12) -> tuple[str, float]:
    """maximise c·x s.t. A x = b, x ≥ 0 (two-phase, Bland's rule). Returns (status, value)."""
    m, n = A.shape
    A = A.astype(float).copy()
    b = b.astype(float).copy()
    neg = b < 0
    A[neg] *= -1
    b[neg] *= -1
    # Phase 1 tableau with artificials.
    T = np.zeros((m + 1, n + m + 1))
    T[:m, :n] = A
    T[:m, n : n + m] = np.eye(m)
    T[:m, -1] = b
    basis = list(range(n, n + m))
    T[m, :n] = -A.sum(axis=0)
    T[m, -1] = -b.sum()

    def run(T: np.ndarray, basis: list[int], ncols: int) -> str:
        for _ in range(500):
            row = T[-1, :ncols]
            cand = [j for j in range(ncols) if row[j] < -eps]
            if not cand:
                return "optimal"
            j = cand[0]
            col = T[:-1, j]
            ratios = [(T[i, -1] / col[i], basis[i], i) for i in range(len(col)) if col[i] > eps]
            if not ratios:
                return "unbounded"
            _, _, i = min(ratios)
            T[i] /= T[i, j]
            for r in range(len(T)):
                if r != i and T[r, j] != 0:
                    T[r] -= T[r, j] * T[i]
            basis[i] = j
        return "cycle"

    run(T, basis, n + m)
    if T[m, -1] < -1e-9:
        return "infeasible", -np.inf
    # Drive artificials out where possible, then phase 2 on the original columns.
    for i, bv in enumerate(basis):
        if bv >= n:
            for j in range(n):
                if abs(T[i, j]) > eps:
                    T[i] /= T[i, j]
                    for r in range(len(T)):
                        if r != i:
                            T[r] -= T[r, j] * T[i]
                    basis[i] = j
                    break
    T2 = np.zeros((m + 1, n + 1))
    T2[:m, :n] = T[:m, :n]
    T2[:m, -1] = T[:m, -1]
    T2[m, :n] = -c
    for i, bv in enumerate(basis):
        if bv < n and T2[m, bv] != 0:
            T2[m] -= T2[m, bv] * T2[i]
    status = run(T2, basis, n)
    return status, float(T2[m, -1])


def lp_form_closure(points: np.ndarray, normals: np.ndarray, centre: np.ndarray, D: float) -> tuple[bool, float]:
    """Form closure by LP: rank 3 and ``max t`` s.t. ``Σ λ_i w_i = 0``, ``Σ λ_i = 1``, ``λ_i ≥ t`` is > 0.

    Variables ``x = (μ_1..μ_k, t⁺, t⁻) ≥ 0`` with ``λ_i = μ_i + t⁺ − t⁻``.
    Returns ``(closed, t*)``.
    """
    a = (np.asarray(points, float) - centre) / D
    n = np.asarray(normals, float)
    W = np.c_[n, a[:, 0] * n[:, 1] - a[:, 1] * n[:, 0]]  # (k, 3)
    k = len(W)
    if k < 4 or np.linalg.matrix_rank(W, tol=1e-10) < 3:
        return False, 0.0
    A = np.zeros((4, k + 2))
    A[:3, :k] = W.T
    A[:3, k] = W.sum(axis=0)
    A[:3, k + 1] = -W.sum(axis=0)
    A[3, :k] = 1.0
    A[3, k] = k
    A[3, k + 1] = -k
    b = np.array([0.0, 0.0, 0.0, 1.0])
    c = np.zeros(k + 2)
    c[k], c[k + 1] = 1.0, -1.0
    status, t = _simplex(A, b, c)
    return status == "optimal" and t > 1e-9, t


def escape_margin(points: np.ndarray, normals: np.ndarray, p: np.ndarray, theta: float) -> float:
    """Best smallest gap after rotating by ``theta`` about ``p`` and the best translation.

    Each finger ``a_i`` faces the line of its edge (through ``a_i``, inward normal ``n_i``).
    After the motion ``x ↦ R(θ)(x − p) + p + d`` the edge line has normal ``R n_i`` and
    passes through ``R(a_i − p) + p + d``; the finger's gap is
    ``−R n_i · (a_i − R(a_i − p) − p − d)``. The three gaps are affine in ``d``; their
    largest common value is found where all three are equal (3×3 system).
    """
    c, s = np.cos(theta), np.sin(theta)
    R = np.array([[c, -s], [s, c]])
    a = np.asarray(points, float)
    n = np.asarray(normals, float)
    Rn = n @ R.T
    moved = (a - p) @ R.T + p
    # gap_i(d) = −Rn_i·(a_i − moved_i) + Rn_i·d  =  k_i + Rn_i·d ; maximise min_i over d.
    k = -np.einsum("ij,ij->i", Rn, a - moved)
    M = np.c_[Rn, -np.ones(len(a))]
    sol = np.linalg.solve(M, -k)  # Rn·d − g = −k  →  k + Rn·d = g
    return float(sol[2])


def random_simple_polygon(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 2) random simple polygon (usually not star-shaped): random points untangled by 2-opt."""

    def crosses(p1, p2, q1, q2) -> bool:
        def o(a, b, c):
            return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))

        return o(p1, p2, q1) * o(p1, p2, q2) < 0 and o(q1, q2, p1) * o(q1, q2, p2) < 0

    pts = rng.random((n, 2))
    for _ in range(10 * n * n):
        changed = False
        for i in range(n):
            for j in range(i + 2, n):
                if i == 0 and j == n - 1:
                    continue
                if crosses(pts[i], pts[i + 1], pts[j], pts[(j + 1) % n]):
                    pts[i + 1 : j + 1] = pts[i + 1 : j + 1][::-1].copy()
                    changed = True
        if not changed:
            return pts
    raise RuntimeError("2-opt did not converge")
