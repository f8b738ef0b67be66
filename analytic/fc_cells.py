"""Form-closure cells of one edge quadruple in the unit 4-cube of finger parameters (paper §3.1).

A finger on edge ``e_q`` is ``a_q = v_q + α_q (v_{q+1} − v_q)``, ``α_q ∈ (0, 1)``. Its wrench
``w_q = (n_q, m_q)`` has a moment affine in ``α_q``. Four wrenches positively span R³ iff
the Cramer weights ``λ_m = (−1)^m det(w_k : k ≠ m)`` (``Σ λ_m w_m = 0``) are all non-zero
with one sign. Each ``λ_m`` is affine in the three other ``α``'s (the concurrency of three
normals — the paper's critical planes), so

    F(e1, e2, e3, e4) = C₊ ∪ C₋,   C_s = {α ∈ (0,1)⁴ : s·λ_m(α) > 0, m = 0..3},

a union of (at most) two convex cells. A cell is reported when its largest margin
``max_α min_m s·λ_m(α)`` exceeds ``TOL.degenerate`` (the cell has interior, robustly);
``λ`` is measured in absolute units (unit normals, moments in units of ``D``, so
``|λ| ≤ 3``): a cell whose weights are all tiny — normals within a hair of
antiparallel — is degenerate, not reported. The linear programme is solved exactly by
enumerating its vertices (vectorised).
Grasps with fingers at concave vertices are the cell points on the closed cube faces
``α_q ∈ {0, 1}`` at a concave endpoint; two fingers there coincide (a 3-finger grasp).
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import NDArray

from .slabs import Slabs
from .tolerance import RES

__all__ = ["cramer_affine", "cell_margins", "sample_cell"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def _subsets() -> IntArray:
    rows = []
    for sub in itertools.combinations(range(13), 5):
        bad = any((4 + q in sub) and (8 + q in sub) for q in range(4))
        if not bad:
            rows.append(sub)
    return np.array(rows, dtype=np.int64)


_SUBSETS = _subsets()


def cramer_affine(sl: Slabs, quads: IntArray) -> tuple[FloatArray, FloatArray]:
    """Affine Cramer weights ``λ(α) = g0 + G α`` for edge quadruples ``(m, 4)``.

    Returns ``g0 (m, 4)`` and ``G (m, 4, 4)`` (``G[:, k, k] = 0``).
    """
    q = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    n = sl.normal[q]  # (m, 4, 2)
    V = sl.V[q]
    m0 = V[..., 0] * n[..., 1] - V[..., 1] * n[..., 0]  # (m, 4)
    dm = sl.hi[q] - sl.lo[q]  # normalised edge length: d(moment)/dα

    def X(a: int, b: int) -> FloatArray:
        return n[:, a, 0] * n[:, b, 1] - n[:, a, 1] * n[:, b, 0]

    M = len(q)
    g0 = np.zeros((M, 4))
    G = np.zeros((M, 4, 4))
    for k in range(4):
        a, b, c = [x for x in range(4) if x != k]
        sign = -1.0 if k % 2 else 1.0
        for idx, coef in ((a, X(b, c)), (b, X(c, a)), (c, X(a, b))):
            g0[:, k] += sign * coef * m0[:, idx]
            G[:, k, idx] += sign * coef * dm[:, idx]
    return g0, G


def _constraints(g0: FloatArray, G: FloatArray, s: float) -> tuple[FloatArray, FloatArray]:
    """Rows ``A x ≤ b`` (x = (α, t)) of the margin LP of cell ``s``: (m, 13, 5), (m, 13)."""
    M = len(g0)
    # Absolute units: unit normals, moments in D, so |λ| ≤ a few and the margin is scale-free.
    A = np.zeros((M, 13, 5))
    b = np.zeros((M, 13))
    A[:, :4, :4] = -s * G
    A[:, :4, 4] = 1.0
    b[:, :4] = s * g0
    for q in range(4):
        A[:, 4 + q, q] = -1.0
        A[:, 8 + q, q] = 1.0
        b[:, 8 + q] = 1.0
    A[:, 12, 4] = 1.0
    b[:, 12] = 1.0
    return A, b


def cell_margins(g0: FloatArray, G: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Margins and centres of both cells for each quadruple.

    Returns
    -------
    margin : (m, 2) float
        ``max_α min_k s·λ_k(α)`` over the closed cube for ``s = +1, −1``.
    centre : (m, 2, 4) float
        A maximiser ``α*`` (a point deepest inside the cell).
    """
    M = len(g0)
    margin = np.full((M, 2), -np.inf)
    centre = np.full((M, 2, 4), 0.5)
    for si, s in enumerate((1.0, -1.0)):
        A, b = _constraints(g0, G, s)
        for start in range(0, M, 64):
            Ab = A[start : start + 64]
            bb = b[start : start + 64]
            As = Ab[:, _SUBSETS]  # (B, S, 5, 5)
            bs = bb[:, _SUBSETS]
            det = np.linalg.det(As)
            ok = np.abs(det) > RES.lp_singular
            As = np.where(ok[..., None, None], As, np.eye(5))
            x = np.linalg.solve(As, bs[..., None])[..., 0]  # (B, S, 5)
            slack = bb[:, None, :] - np.einsum("bkj,bsj->bsk", Ab, x)
            feas = ok & np.all(slack >= -RES.cell_slack, axis=2)
            t = np.where(feas, x[..., 4], -np.inf)
            best = np.argmax(t, axis=1)
            rows = np.arange(len(Ab))
            margin[start : start + len(Ab), si] = t[rows, best]
            centre[start : start + len(Ab), si] = np.clip(x[rows, best, :4], 0.0, 1.0)
    return margin, centre


def sample_cell(g0: FloatArray, G: FloatArray, s: float, centre: FloatArray, margin: float, k: int, rng: np.random.Generator) -> FloatArray:
    """(k, 4) float: hit-and-run samples of cell ``s`` shrunk by ``margin / 4`` (strictly inside)."""
    lip = max(1.0, float(np.abs(G).sum(axis=1).max()))  # Lipschitz bound of the λ rows (∞-norm steps)
    A, b = _constraints(g0[None], G[None], s)
    A = A[0, :12, :4].copy()
    b = b[0, :12].copy()
    A_t = np.r_[np.ones(4), np.zeros(8)]  # the t column of the λ rows
    b = b - A_t * (margin / 4.0)
    # Step from the (possibly on-face) LP maximiser towards the cube centre: each coordinate
    # moves by ≤ eps/2, so the λ rows change by ≤ lip·eps/2 ≤ margin/2.
    eps = min(margin / lip, RES.sample_step)
    # Keep away from the cube faces too (fingers strictly inside edges).
    b[4:] -= min(RES.face_margin, 0.25 * eps)
    x = np.array(centre, dtype=float) + eps * (0.5 - np.asarray(centre, dtype=float))
    out = np.empty((k, 4))
    for i in range(k):
        for _ in range(8):
            d = rng.normal(size=4)
            d /= np.linalg.norm(d)
            Ad = A @ d
            r = b - A @ x
            with np.errstate(divide="ignore", invalid="ignore"):
                ts = r / Ad
            hi = np.min(ts[Ad > RES.direction_floor], initial=np.inf)
            lo = np.max(ts[Ad < -RES.direction_floor], initial=-np.inf)
            if np.isfinite(hi) and np.isfinite(lo) and hi > lo:
                x = x + rng.uniform(lo, hi) * d
        out[i] = x
    return out
