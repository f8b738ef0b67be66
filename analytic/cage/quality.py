"""``cage_quality``: the numbers a placement is ranked by, each certified.

One record per placement (:class:`CageQuality`):

* the **verdict** of :func:`analytic.verify_cage`;
* the certified **placement margin** ``m``: every robot may move by up to ``m`` (all at once,
  in any directions) and the verdict still holds — for every such displacement that leaves the
  start collision-free (a placement in which a robot overlaps the part is no placement);
  and :attr:`CageQuality.robot_margins`, the same for each robot moved alone;
* the **escape clearance** (:func:`analytic.escape_clearance`);
* the **escape energy** under ``field`` (:func:`analytic.escape_energy`), when a field is given.

How the margins are proved
--------------------------
* ``captured``, all robots at once: a disc of radius ``r`` centred within ``m`` of ``p``
  contains the disc of radius ``r − m`` centred at ``p``, so a capture proof at radius ``r − m``
  (:attr:`CageQuality.margin_proof`, checkable with :func:`analytic.check_proof` at
  :attr:`CageQuality.margin_radius`) proves capture for every displacement of at most ``m``
  per robot (obstacles only grow, the reachable set only shrinks). ``m`` is the largest of
  ``ladder · D`` (capped at ``r``) for which the verifier proves it, by bisection over the
  ladder; so for point robots (``r = 0``) this bound is 0 — moving every point robot at once
  would need the verifier's configuration-obstacle erosion, which is not public API.
* ``captured``, one robot at a time: :func:`analytic.free_robot_margin` for each robot (that
  erosion, for one robot).
* ``escapes``: the widest escape path found (:attr:`EscapeClearance.path`) keeps every robot
  disc at least its clearance ``c_i`` away (certified by :func:`analytic.path_clearance`),
  and its last pose leaves a hull gap ``h``; robots moved by less than ``min(c_i, h)`` each (all
  at once) leave the same path collision-free and ending hull-disjoint. ``robot_margins[i]``
  is ``min(c_i, h)``, the margin ``min_i`` of them.
* ``undecided``: 0 (nothing proved).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..polygon import Polygon
from .clearance import DEFAULT_BUDGET, DEFAULT_TOLERANCE, EscapeClearance, escape_clearance, path_clearance
from .energy import EscapeEnergy, escape_energy
from .margin import free_robot_margin
from .verify import CageProof, CageStatus, CageVerdict, verify_cage

__all__ = ["CageQuality", "cage_quality", "DEFAULT_LADDER"]

FloatArray = NDArray[np.float64]

#: Verifier tolerance (fraction of D) of the margin runs.
MARGIN_TOLERANCE = 0.01
#: Shrinks of every robot tried for an all-at-once capture margin, fractions of D (increasing).
DEFAULT_LADDER: tuple[float, ...] = (0.0025, 0.005, 0.01, 0.02, 0.05, 0.1)


@dataclass(frozen=True, eq=False)
class CageQuality:
    """The certified quality record of one placement (lengths in the scene's unit).

    Attributes
    ----------
    status : CageStatus
        The verdict (``captured``, ``escapes``, ``undecided``).
    verdict : CageVerdict
    margin : float
        Every robot may move by up to this much, all at once, and the verdict still holds
        (see the module docstring for how each case is proved); 0 when nothing was proved.
    robot_margins : (k,) float
        The same for each robot moved alone (the others fixed); each ``≥ margin`` when proved
        the same way.
    margin_basis : str
        How :attr:`margin` and :attr:`robot_margins` were proved, in words.
    margin_proof : CageProof or None
        ``captured`` with ``margin > 0``: the capture proof at radius :attr:`margin_radius`.
    margin_radius : float
    clearance : EscapeClearance
        :func:`analytic.escape_clearance` of the placement.
    energy : EscapeEnergy or None
        :func:`analytic.escape_energy` under :attr:`field`, or None without a field.
    field : (2,) float or None
    D : float
        The part's diameter.
    """

    status: CageStatus
    verdict: CageVerdict
    margin: float
    robot_margins: FloatArray
    margin_basis: str
    margin_proof: CageProof | None
    margin_radius: float
    clearance: EscapeClearance
    energy: EscapeEnergy | None
    field: FloatArray | None
    D: float = 1.0

    def explain(self) -> str:
        """A few lines describing the record."""
        D = self.D
        lines = [f"verdict: {self.verdict.explain()}"]
        each = ", ".join(f"{m:.4g}" for m in self.robot_margins.tolist())
        lines.append(f"placement margin: {self.margin:.6g} ({self.margin / D:.3%} of D) for all robots at once; one at a time: [{each}]")
        lines.append(f"  ({self.margin_basis})")
        lines.append(f"escape clearance: {self.clearance.explain()}")
        if self.energy is not None:
            lines.append(f"escape energy: {self.energy.explain()}")
        return "\n".join(lines)


def cage_quality(
    polygon: Any,
    robots: ArrayLike,
    radius: float = 0.0,
    *,
    obstacles: Sequence[Any] = (),
    field: ArrayLike | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
    budget: int = DEFAULT_BUDGET,
    each: bool = True,
    ladder: Sequence[float] = DEFAULT_LADDER,
) -> CageQuality:
    """The verdict, certified placement margins, escape clearance and (with ``field``) escape energy.

    Parameters
    ----------
    polygon, robots, radius, obstacles
        As for :func:`analytic.verify_cage`.
    field : (2,) float, optional
        Constant acceleration (gravity ``(0, −g)``) for the escape energy; None: no energy.
    tolerance : float in (0, 1)
        Target gap of the escape clearance and of the escape energy, as fractions of ``D`` and
        ``g · D``.
    budget : int
        Slice-evaluation budget of each verifier run.
    each : bool
        Also prove the one-robot-at-a-time margins of a captured placement
        (:func:`analytic.free_robot_margin` per robot; the costliest part). False: they are set
        to :attr:`CageQuality.margin`, which holds for each robot alone too.
    ladder : sequence of float
        Shrinks tried for the all-at-once capture margin, fractions of D.

    Returns
    -------
    CageQuality

    Raises
    ------
    GeometryError
        Bad input (as :func:`analytic.verify_cage`, :func:`analytic.escape_energy`).

    Examples
    --------
    >>> from analytic import Polygon, cage_quality
    >>> square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> q = cage_quality(square, [(-0.2, 0.5), (1.2, 0.5), (0.5, -0.2), (0.5, 1.2)], 0.1, each=False)
    >>> q.status.value, q.margin > 0
    ('captured', True)
    """
    P = polygon if isinstance(polygon, Polygon) else Polygon.from_points(polygon)
    ec = escape_clearance(P, robots, radius, obstacles=obstacles, tolerance=tolerance, budget=budget)
    R = np.asarray(robots, dtype=float).reshape(-1, 2)
    r = float(radius)
    v = ec.verdict
    energy = escape_energy(P, R, r, field=field, obstacles=obstacles, tolerance=tolerance, budget=budget) if field is not None else None
    f = np.array(energy.field) if energy is not None else None
    k = len(R)
    D = P.diameter
    vtol = max(v.tolerance, MARGIN_TOLERANCE)  # margin runs: a capture proof is wanted, not a fine bound
    if v.status == CageStatus.CAPTURED:
        m, proof, mrad = _shrink_margin(P, R, r, obstacles, vtol, budget, ladder)
        if each:
            each_m = np.array([free_robot_margin(P, R, r, free=i, obstacles=obstacles, tolerance=vtol, budget=budget).margin for i in range(k)])
            each_m = np.maximum(each_m, m)
            how = "proved: capture at radius − margin (all robots); free_robot_margin's erosion of one robot's obstacle (each)"
        else:
            each_m = np.full(k, m)
            how = "proved: capture at radius − margin (all robots; each alone: the same bound)"
        if r == 0:
            how += "; point robots: no all-at-once margin without the verifier's erosion hook"
        return CageQuality(v.status, v, m, each_m, how, proof, mrad, ec, energy, f, D)
    if v.status == CageStatus.ESCAPES:
        each_m = _escape_margins(P, R, r, obstacles, ec, v)
        how = "proved: the widest escape path keeps each robot that far (certified path clearance and final hull gap)"
        return CageQuality(v.status, v, float(np.min(each_m)), each_m, how, None, r, ec, energy, f, D)
    return CageQuality(v.status, v, 0.0, np.zeros(k), "nothing proved: the verdict is undecided", None, r, ec, energy, f, D)


def _shrink_margin(
    P: Polygon, R: FloatArray, r: float, obstacles: Sequence[Any], tol: float, budget: int, ladder: Sequence[float]
) -> tuple[float, CageProof | None, float]:
    """Largest shrink ``m`` of every robot (from the ladder, capped at ``r``) still proved captured."""
    D = P.diameter
    steps = sorted({min(float(x) * D, r) for x in ladder if x > 0 and r > 0})
    lo, hi = 0, len(steps)
    best: tuple[float, CageProof | None, float] = (0.0, None, r)
    while lo < hi:
        mid = (lo + hi) // 2
        m = steps[mid]
        v = verify_cage(P, R, r - m, obstacles=obstacles, tolerance=tol, budget=budget)
        if v.status == CageStatus.CAPTURED:
            best, lo = (m, v.proof, r - m), mid + 1
        else:
            hi = mid
    return best


def _escape_margins(P: Polygon, R: FloatArray, r: float, obstacles: Sequence[Any], ec: EscapeClearance, v: CageVerdict) -> FloatArray:
    """(k,) per-robot margins of the widest known escape path (the clearance search's, else the verdict's)."""
    paths = [p for p in (ec.path, v.path) if p is not None]
    best = np.zeros(len(R))
    for path in paths:
        full = path_clearance(P, R, r, path, obstacles=obstacles)
        if not full.escaped:
            continue
        # the final hull gap of the (possibly extended) path bounds every robot's move
        # beyond the last pose: its clearance and hull gap (the one-pose path's bound includes both)
        hull = path_clearance(P, R, r, full.poses[-1:], obstacles=obstacles).value
        per = np.array([path_clearance(P, R[i : i + 1], r, full.poses, tail=False).value for i in range(len(R))])
        m = np.maximum(0.0, np.minimum(per, hull))
        if np.min(m) > np.min(best):
            best = m
    return best
