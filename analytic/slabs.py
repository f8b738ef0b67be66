"""Slabs of polygon edges and the constant-time kernels shared by the grasp enumerations.

``slab(e)`` (paper §2.1) is the strip swept by the inward normal lines ``l(a)`` of the
points ``a`` of edge ``e``: ``{x : lo_e < u_e·x < hi_e}`` with ``u_e`` the unit edge
direction. All kernels work in *normalised* coordinates ``(x − centroid) / D`` so that
their tolerances are relative to the diameter ``D``.

Kernels (vectorised over candidate tuples):

- :func:`direction_signs` — exact sign matrix ``S[i, j] = sign(E_i × E_j)`` (the same
  as for the inward normals); three slab directions positively span R² iff the three
  cyclic signs agree and are non-zero.
- :func:`chebyshev_radius` — radius of the largest disc inside the intersection of three
  slabs (``> tol`` ⇔ the intersection has interior), by enumerating the 20 vertices
  of the 3-D linear programme.
- :func:`inward_triangle` — ``−Σ λ_i c_i``: positive iff the three edge *lines* bound a
  triangle on the polygon's side (the 2nd-order condition, see :mod:`analytic.immobility`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from .polygon import Polygon
from .predicates import orient
from .tolerance import FLOOR, RES

__all__ = ["Slabs", "DirectionSigns", "slabs_of", "direction_signs", "positively_span3", "chebyshev_radius", "inward_triangle", "clip_region"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_TRIPLES6 = np.array(list(itertools.combinations(range(6), 3)), dtype=np.int64)  # (20, 3)


@dataclass(frozen=True, eq=False)
class Slabs:
    """Per-edge slab data of a polygon in normalised coordinates.

    Attributes
    ----------
    u : (n, 2) float
        Unit edge directions.
    normal : (n, 2) float
        Unit inward normals (``J u``).
    lo, hi : (n,) float
        ``u·x`` at the edge's start and end vertex (``lo < hi``).
    c : (n,) float
        ``normal · v_start``: edge line is ``normal·x = c``, the polygon locally on ``≥``.
    V : (n, 2) float
        Normalised vertices.
    """

    u: FloatArray
    normal: FloatArray
    lo: FloatArray
    hi: FloatArray
    c: FloatArray
    V: FloatArray
    S: "DirectionSigns"

    @cached_property
    def angle(self) -> FloatArray:
        """(n,) float: direction angle of each inward normal in ``[0, 2π)``."""
        return np.mod(np.arctan2(self.normal[:, 1], self.normal[:, 0]), 2 * np.pi)


class DirectionSigns:
    """Exact ``sign(E_i × E_j)`` of the float edge vectors, evaluated on demand.

    Index like the ``(n, n)`` matrix it stands for: ``S[i, j]`` with broadcastable integer
    arrays (or ints), ``S[i]`` for a row. :meth:`full` builds the whole matrix (``O(n²)``;
    only the brute-force reference needs it).
    """

    def __init__(self, E: FloatArray) -> None:
        self.E = np.asarray(E, dtype=float)
        self.n = len(self.E)
        self._full: NDArray[np.int8] | None = None

    def __getitem__(self, key: object) -> Any:
        if not isinstance(key, tuple):
            key = (key, np.arange(self.n))
        i, j = np.broadcast_arrays(np.asarray(key[0]), np.asarray(key[1]))
        if self._full is not None or i.size > self.n * self.n:
            # Large requests repeat pairs: evaluate the whole matrix once and index it.
            return self.full()[i, j] if i.ndim else int(self.full()[i, j])
        out = np.zeros(i.shape, dtype=np.int8)
        diff = i != j
        if np.any(diff):
            a, b = i[diff], j[diff]
            out[diff] = np.asarray(orient(np.zeros((len(a), 2)), self.E[a], self.E[b]), dtype=np.int8)
        return out if out.ndim else int(out)

    def full(self) -> NDArray[np.int8]:
        """The ``(n, n)`` sign matrix (computed once, then cached)."""
        if self._full is None:
            n = self.n
            i, j = np.triu_indices(n, 1)
            upper = np.asarray(orient(np.zeros((len(i), 2)), self.E[i], self.E[j]), dtype=np.int8)
            M = np.zeros((n, n), dtype=np.int8)
            M[i, j] = upper
            M[j, i] = -upper  # antisymmetric: E_j × E_i = −E_i × E_j exactly
            M.setflags(write=False)
            self._full = M
        return self._full


def slabs_of(polygon: Polygon) -> Slabs:
    """The :class:`Slabs` of ``polygon`` (normalised about the centroid by ``D``)."""
    D = polygon.diameter
    V = (polygon.vertices - polygon.centroid) / D
    W = np.roll(V, -1, axis=0)
    E = W - V
    L = np.hypot(E[:, 0], E[:, 1])
    u = E / L[:, None]
    normal = np.c_[-u[:, 1], u[:, 0]]
    lo = (u * V).sum(axis=1)
    hi = (u * W).sum(axis=1)
    c = (normal * V).sum(axis=1)
    return Slabs(u, normal, lo, hi, c, V, DirectionSigns(polygon.edge_vectors))


def direction_signs(polygon: Polygon) -> NDArray[np.int8]:
    """(n, n) int8: exact ``sign(E_i × E_j)`` of the float edge vectors."""
    return DirectionSigns(polygon.edge_vectors).full()


def positively_span3(S: "DirectionSigns | NDArray[np.int8]", i: IntArray, j: IntArray, k: IntArray) -> NDArray[np.bool_]:
    """(m,) bool: the inward normals of edges ``i, j, k`` positively span R² (exact)."""
    a = S[i, j]
    return cast("NDArray[np.bool_]", (a != 0) & (S[j, k] == a) & (S[k, i] == a))


def chebyshev_radius(sl: Slabs, idx: IntArray) -> FloatArray:
    """(m,) float: inradius of ``slab(e1) ∩ slab(e2) ∩ slab(e3)`` for rows ``idx`` (m, 3).

    ``≤ 0`` when the intersection has no interior. Unbounded intersections (parallel
    slabs) are capped at 1 (one diameter).
    """
    idx = np.asarray(idx, dtype=np.int64).reshape(-1, 3)
    m = len(idx)
    out = np.full(m, -np.inf)
    for start in range(0, m, 50000):
        blk = idx[start : start + 50000]
        u = sl.u[blk]  # (b, 3, 2)
        # Six constraints g·x ≤ h: u·x ≤ hi, −u·x ≤ −lo (unit g).
        g = np.concatenate([u, -u], axis=1)  # (b, 6, 2)
        h = np.concatenate([sl.hi[blk], -sl.lo[blk]], axis=1)  # (b, 6)
        A = np.concatenate([g, np.ones(g.shape[:2] + (1,))], axis=2)  # (b, 6, 3): g·x + r ≤ h
        As = A[:, _TRIPLES6]  # (b, 20, 3, 3)
        hs = h[:, _TRIPLES6]  # (b, 20, 3)
        det = np.linalg.det(As)
        ok = np.abs(det) > RES.lp_singular
        As = np.where(ok[..., None, None], As, np.eye(3))
        sol = np.linalg.solve(As, hs[..., None])[..., 0]  # (b, 20, 3)
        slack = h[:, None, :] - np.einsum("bkj,bvj->bvk", A, sol)  # (b, 20, 6)
        feas = ok & np.all(slack >= -RES.slab_slack, axis=2)
        r = np.where(feas, np.minimum(sol[..., 2], 1.0), -np.inf)
        best = r.max(axis=1)
        # No feasible vertex: empty (or unbounded with < 3 directions; treat as 1).
        out[start : start + len(blk)] = best
    return out


def inward_triangle(sl: Slabs, idx: IntArray) -> FloatArray:
    """(m,) float: ``−Σ λ_i c_i / Σ λ_i`` for edge triples with positively spanning normals.

    ``λ`` are the equilibrium weights of the unit normals (``Σ λ_i n_i = 0``), so the
    value equals ``Σ λ_i (n_i·p − c_i) / Σ λ_i`` for *any* point ``p``: positive iff the
    half-planes ``n_i·x ≥ c_i`` meet in a triangle (in units of ``D``).
    """
    idx = np.asarray(idx, dtype=np.int64).reshape(-1, 3)
    n = sl.normal[idx]  # (m, 3, 2)
    c = sl.c[idx]

    def cross(a: FloatArray, b: FloatArray) -> FloatArray:
        return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]

    lam = np.stack([cross(n[:, 1], n[:, 2]), cross(n[:, 2], n[:, 0]), cross(n[:, 0], n[:, 1])], axis=1)
    lam = np.abs(lam)
    return cast("FloatArray", -(lam * c).sum(axis=1) / np.maximum(lam.sum(axis=1), FLOOR))


def clip_region(sl: Slabs, edges: tuple[int, ...]) -> FloatArray:
    """(k, 2) float: vertices (normalised coordinates, CCW) of ``∩ slab(e)`` over ``edges``."""
    poly = np.array([[-4.0, -4.0], [4.0, -4.0], [4.0, 4.0], [-4.0, 4.0]])
    for e in edges:
        for g, h in ((sl.u[e], sl.hi[e]), (-sl.u[e], -sl.lo[e])):
            poly = _clip(poly, g, h)
            if len(poly) == 0:
                return poly.reshape(0, 2)
    return poly


def _clip(poly: FloatArray, g: FloatArray, h: float) -> FloatArray:
    """Sutherland–Hodgman: keep ``g·x ≤ h``."""
    if len(poly) == 0:
        return poly
    out = []
    vals = poly @ g - h
    k = len(poly)
    for i in range(k):
        p, q = poly[i], poly[(i + 1) % k]
        vp, vq = vals[i], vals[(i + 1) % k]
        if vp <= 0:
            out.append(p)
        if (vp < 0 < vq) or (vq < 0 < vp):
            t = vp / (vp - vq)
            out.append(p + t * (q - p))
    return np.array(out).reshape(-1, 2)
