"""Where a campaign samples ``c``: a uniform stage for coverage, then margin bands around ∂X.

Uniform sampling spends most of a campaign far from the boundary of the
capture region ``X``, where nothing is at stake. :func:`design_sample` draws a
declared share ``uniform_share`` of the samples with
:func:`stratified_sample` over the whole domain (coverage), and the rest
uniformly inside *margin bands* around the refined boundary of ``X``, both sides:
the band ``lo ≤ dist(c, ∂X) < hi`` (fractions of D, :data:`BAND_EDGES`), the
samples split equally between bands. Band samples are drawn only where a
sample is valid (outside ``P ⊕ disc(r)`` and off the discs of ``a`` and ``b``)
and inside the domain, so none are wasted on skipped points. When ``X`` is empty
(no boundary) every sample is uniform.

Everything is deterministic from the run seed: the uniform stage uses stream 0
of :func:`cagesim.validation.backends.trial_seed` (the same points as a purely
uniform campaign of that size), the band stage stream 3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from cagesim.validation.backends import trial_seed

__all__ = ["BAND_EDGES", "DEFAULT_UNIFORM_SHARE", "SampleDesign", "band_regions", "design_sample", "near_part_sample", "stratified_sample"]

#: Edges of the margin bands of the band stage, fractions of D (|distance to ∂X|).
BAND_EDGES: tuple[float, ...] = (0.0, 0.005, 0.01, 0.02, 0.05)
#: Default share of samples drawn by the uniform (coverage) stage.
DEFAULT_UNIFORM_SHARE = 0.3


@dataclass(frozen=True)
class SampleDesign:
    """How the samples of ``c`` were drawn (stored in the campaign header and the report).

    Attributes
    ----------
    uniform_share : float
        Declared share of the uniform stage (1.0: uniform only).
    uniform : int
        Samples of the uniform stage (indices ``0 .. uniform-1``).
    band_edges : tuple of float
        Band edges, fractions of D.
    band_counts : tuple of int
        Samples drawn in each band (indices follow the uniform stage, band by band).
    note : str
        Why the design fell back to uniform sampling, if it did ('' otherwise).
    near_part : float
        General-verifier campaigns: the samples after the uniform stage are drawn uniformly
        where the free disc is within ``near_part · D`` of the part (0: no such stage).
    near_count : int
        Samples of that stage.
    """

    uniform_share: float
    uniform: int
    band_edges: tuple[float, ...]
    band_counts: tuple[int, ...]
    note: str = ""
    near_part: float = 0.0
    near_count: int = 0

    @property
    def total(self) -> int:
        return self.uniform + sum(self.band_counts) + self.near_count

    def describe(self) -> str:
        """One plain sentence: how the samples were drawn."""
        if self.near_count:
            return (
                f"{self.uniform} samples ({100 * self.uniform_share:.0f} % declared) drawn uniformly (stratified) over the domain, "
                f"then {self.near_count} uniformly where the free disc is within {100 * self.near_part:g} % D of the part"
                + (f" ({self.note})" if self.note else "")
            )
        if not sum(self.band_counts):
            return f"{self.uniform} samples drawn uniformly (stratified) over the domain" + (f" ({self.note})" if self.note else "")
        bands = ", ".join(
            f"{n} at {100 * lo:g}–{100 * hi:g} %" for lo, hi, n in zip(self.band_edges[:-1], self.band_edges[1:], self.band_counts)
        )
        return (
            f"{self.uniform} samples ({100 * self.uniform_share:.0f} % declared) drawn uniformly (stratified) over the domain, "
            f"then {sum(self.band_counts)} uniformly within margin bands of D around the refined boundary of X, both sides: {bands}"
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "uniform_share": self.uniform_share,
            "uniform": self.uniform,
            "band_edges": list(self.band_edges),
            "band_counts": list(self.band_counts),
            "note": self.note,
            "near_part": self.near_part,
            "near_count": self.near_count,
        }

    @classmethod
    def from_dict(cls, d: Any) -> SampleDesign:
        return cls(
            float(d["uniform_share"]),
            int(d["uniform"]),
            tuple(float(v) for v in d["band_edges"]),
            tuple(int(v) for v in d["band_counts"]),
            str(d.get("note", "")),
            float(d.get("near_part", 0.0)),
            int(d.get("near_count", 0)),
        )


def stratified_sample(bounds: tuple[float, float, float, float], n: int, seed: int) -> np.ndarray:
    """``n`` points of a box, one uniformly jittered point in each of ``n`` grid cells.

    The box is cut into ``nx × ny ≥ n`` cells of near-square shape; a seeded
    choice of ``n`` cells gets one uniform point each. Returned in cell order
    (row-major from the lower left).

    Parameters
    ----------
    bounds : (xmin, ymin, xmax, ymax)
    n : int >= 1
    seed : int
        Run seed (stream 0 of :func:`trial_seed` is used).

    Returns
    -------
    (n, 2) float
    """
    x0, y0, x1, y1 = (float(v) for v in bounds)
    w, h = x1 - x0, y1 - y0
    nx = max(1, int(round(math.sqrt(n * w / h))))
    ny = max(1, math.ceil(n / nx))
    rng = np.random.default_rng(trial_seed(seed, 0))
    cells = np.sort(rng.choice(nx * ny, size=n, replace=False))
    jitter = rng.random((n, 2))
    ix, iy = cells % nx, cells // nx
    return np.c_[x0 + (ix + jitter[:, 0]) * (w / nx), y0 + (iy + jitter[:, 1]) * (h / ny)]


def band_regions(
    region: BaseGeometry | None,
    domain: tuple[float, float, float, float],
    excluded: BaseGeometry | None,
    diameter: float,
    edges: tuple[float, ...] = BAND_EDGES,
) -> list[BaseGeometry]:
    """The band areas ``{c in domain \\ excluded : lo·D ≤ dist(c, ∂X) < hi·D}`` (shapely), one per band."""
    if region is None or region.is_empty:
        return []
    box = shapely.box(*domain)
    boundary = region.boundary
    allowed = box if excluded is None else box.difference(excluded)
    out = []
    grown = [boundary.buffer(e * diameter, quad_segs=32) if e > 0 else None for e in edges]
    for lo, hi in zip(grown[:-1], grown[1:]):
        assert hi is not None
        ring = hi if lo is None else hi.difference(lo)
        out.append(ring.intersection(allowed))
    return out


def _uniform_in(geom: BaseGeometry, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` points uniform in ``geom`` by rejection from its bounding box (seeded, in draw order)."""
    if n == 0:
        return np.zeros((0, 2))
    x0, y0, x1, y1 = geom.bounds
    shapely.prepare(geom)
    ratio = max(geom.area / max((x1 - x0) * (y1 - y0), 1e-300), 1e-4)
    got: list[np.ndarray] = []
    have = 0
    while have < n:
        m = int(min(max(64, 2.0 * (n - have) / ratio), 2_000_000))
        u = rng.random((m, 2))
        p = np.c_[x0 + u[:, 0] * (x1 - x0), y0 + u[:, 1] * (y1 - y0)]
        ok = p[shapely.contains_xy(geom, p[:, 0], p[:, 1])]
        got.append(ok[: n - have])
        have += len(got[-1])
    return np.concatenate(got)


def near_part_sample(
    n: int,
    seed: int,
    domain: tuple[float, float, float, float],
    part: BaseGeometry,
    radius: float,
    width: float,
    uniform_share: float = DEFAULT_UNIFORM_SHARE,
) -> tuple[np.ndarray, SampleDesign]:
    """``n`` placements of a free disc: the uniform stage, then uniformly near the part.

    The second stage draws where the disc of radius ``radius`` is clear of ``part`` but
    within ``width`` (length) of it, inside ``domain`` — where one more robot can block a
    motion of the part (the general verifier has no region boundary to sample near).
    Streams as :func:`design_sample`: 0 for the uniform stage, 3 for the second.
    """
    if not 0.0 <= uniform_share <= 1.0:
        raise ValueError(f"uniform_share should be in [0, 1], got {uniform_share}")
    D = max(float(shapely.minimum_bounding_radius(part)) * 2.0, 1e-300)
    ring = part.buffer(radius + width, quad_segs=16).difference(part.buffer(radius, quad_segs=16)).intersection(shapely.box(*domain))
    n_uniform = int(round(uniform_share * n))
    if ring.is_empty or ring.area <= 0 or n_uniform == n:
        note = "" if n_uniform == n else "no room near the part within the domain"
        return stratified_sample(domain, n, seed), SampleDesign(1.0, n, (), (), note)
    rng = np.random.default_rng(trial_seed(seed, 3))
    parts = [stratified_sample(domain, n_uniform, seed)] if n_uniform else []
    parts.append(_uniform_in(ring, n - n_uniform, rng))
    return np.concatenate(parts), SampleDesign(float(uniform_share), n_uniform, (), (), "", width / D, n - n_uniform)


def design_sample(
    n: int,
    seed: int,
    domain: tuple[float, float, float, float],
    region: BaseGeometry | None,
    excluded: BaseGeometry | None,
    diameter: float,
    uniform_share: float = DEFAULT_UNIFORM_SHARE,
    edges: tuple[float, ...] = BAND_EDGES,
) -> tuple[np.ndarray, SampleDesign]:
    """``n`` sample positions of ``c``: the uniform stage, then the margin bands.

    Parameters
    ----------
    n : int >= 1
    seed : int
        Run seed.
    domain : (xmin, ymin, xmax, ymax)
        Box of the uniform stage; band samples are kept inside it too.
    region : shapely geometry or None
        The refined capture region ``X`` (``CaptureRegion.polygons()``).
    excluded : shapely geometry or None
        Where samples are invalid (``P ⊕ disc(r)``, the discs about ``a``, ``b``); band samples avoid it.
    diameter : float
        ``D``.
    uniform_share : float in [0, 1]
        Declared share of the uniform stage (rounded to a whole number of samples).
    edges : tuple of float
        Band edges as fractions of D (increasing, from 0).

    Returns
    -------
    points : (n, 2) float
        Uniform-stage points first, then each band's in band order.
    design : SampleDesign
    """
    if not 0.0 <= uniform_share <= 1.0:
        raise ValueError(f"uniform_share should be in [0, 1], got {uniform_share}")
    bands = band_regions(region, domain, excluded, diameter, edges)
    usable = [i for i, g in enumerate(bands) if g.area > 0]
    if not usable:
        note = "the capture region is empty" if not bands else "no valid area near the boundary within the domain"
        return stratified_sample(domain, n, seed), SampleDesign(1.0, n, tuple(edges), tuple(0 for _ in edges[1:]), note)
    n_uniform = int(round(uniform_share * n))
    n_band = n - n_uniform
    counts = [0] * len(bands)
    for k in range(n_band):
        counts[usable[k % len(usable)]] += 1
    rng = np.random.default_rng(trial_seed(seed, 3))
    parts = [stratified_sample(domain, n_uniform, seed)] if n_uniform else []
    for g, m in zip(bands, counts):
        parts.append(_uniform_in(g, m, rng))
    return np.concatenate(parts), SampleDesign(float(uniform_share), n_uniform, tuple(edges), tuple(counts))
