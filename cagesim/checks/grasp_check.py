"""Physics check of immobilizing grasps: fingers as small static discs, the part shaken.

Each point finger at ``a`` (edge interior, inward unit normal ``n``) becomes a static disc
of radius ``ρ`` centred at ``a − ρ n``: it touches ``P`` at ``a`` and nowhere else (checked:
the centre must be ``ρ`` from the boundary within tolerance, otherwise the grasp is
reported ``placeable = False``). A line contact along a hull edge is a row of
:data:`LINE_DISCS` discs along the edge, offset the same way. The part is then shaken with
:class:`~cagesim.physics.shakers.RandomWrenchShaker` and each trial's outcome reported
(``immobile`` when no point of the part ever moved more than the harness's
``immobile_bound``).

Finger radius and the 2nd-order condition
-----------------------------------------
A disc finger of radius ``ρ`` on ``P`` is a point finger (its centre) on ``P ⊕ disc(ρ)``.
Along an edge interior the grown boundary is the edge line pushed out by ``ρ``: straight,
so the first-order (form-closure) analysis is unchanged, and the 2nd-order quantity of
:func:`analytic.is_second_order_immobile` changes from ``s_i = (p − a_i)·n_i`` to
``s_i + ρ`` (the centre is ``ρ`` farther from the concurrency point ``p``). The
2nd-order sum becomes ``Σλ_i s_i + ρ Σλ_i``: disc fingers only *help*. Every grasp the
analytic layer calls 2nd-order immobile is immobile for discs of any radius; a grasp it
calls mobile with ``Σλs/Σλ > −ρ`` (``margin`` of the verdict) is immobile for discs. The
check uses ``ρ = FLOOR_RADIUS_FRACTION · D`` (0.02 D) by default and reports the margin
so such cases can be recognised (``margin`` is in units of ``D``: compare ``margin · D``
with ``−ρ``).

How still is "immobile"
-----------------------
A form-closure grasp is stiff to first order: under a wrench the part moves by about the
contact penetration ``δ`` the solver allows. A 2nd-order grasp has *no* first-order
stiffness: a rotation by ``θ`` about the concurrency point costs a penetration of only
``κ θ²/2`` (``κ = Σλs/Σλ``), so the same ``δ`` lets it turn by ``θ ≈ √(2δ/κ)`` — a few
thousandths of a radian with the harness's contacts, i.e. point motions comparable to the
harness's default immobile bound of ``0.25 ρ``. :func:`check_grasp` therefore judges a
grasp immobile when no point of the part ever moved farther than ``IMMOBILE_RADII · ρ``
(one finger radius by default) and it never escaped; a non-immobilizing placement moves
by far more (it escapes or wanders over a large part of ``D``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analytic import Polygon, contacts
from cagesim.physics.shakers import RandomWrenchShaker
from cagesim.physics.trial import Outcome, run_trial
from cagesim.physics.world import FLOOR_RADIUS_FRACTION, PhysicsSettings, build_world

__all__ = ["GraspCheck", "finger_discs", "line_discs", "check_grasp", "LINE_DISCS"]

FloatArray = NDArray[np.float64]

#: Number of discs that stand for a line contact along a hull edge.
LINE_DISCS = 5
#: A grasp is immobile in physics when no point moved farther than this many finger radii.
IMMOBILE_RADII = 1.0


@dataclass(frozen=True)
class GraspCheck:
    """Result of shaking one grasp.

    Attributes
    ----------
    fingers : (f, 2) float
        Finger contact points on the boundary.
    centres : (k, 2) float
        Disc centres placed (fingers, then the line's discs).
    radius : float
        Disc radius ``ρ``.
    outcomes : tuple of Outcome
        One per trial.
    immobile : bool
        Every trial ended ``immobile``.
    max_displacement, max_rotation, max_penetration : float
        Largest over the trials.
    placeable : bool
        False when a disc could not touch the part only at its finger point; no trial is
        run then.
    """

    fingers: FloatArray
    centres: FloatArray
    radius: float
    outcomes: tuple[Outcome, ...]
    immobile: bool
    max_displacement: float
    max_rotation: float
    max_penetration: float
    placeable: bool

    def to_dict(self) -> dict[str, Any]:
        return {
            "fingers": self.fingers.tolist(),
            "centres": self.centres.tolist(),
            "radius": self.radius,
            "outcomes": [o.value for o in self.outcomes],
            "immobile": self.immobile,
            "max_displacement": self.max_displacement,
            "max_rotation": self.max_rotation,
            "max_penetration": self.max_penetration,
            "placeable": self.placeable,
        }


def finger_discs(polygon: Polygon, fingers: ArrayLike, radius: float) -> FloatArray:
    """(f, 2) float: disc centres ``a − ρ n`` for fingers on edge interiors.

    A finger at a concave vertex gets the centre on the bisector of the two inward
    normals at distance ``ρ / cos(half the normals' angle)`` (touching both edges near the
    vertex: the disc cannot reach the vertex itself).
    """
    cs = contacts(polygon, fingers)
    out = []
    for f in range(len(np.atleast_2d(fingers))):
        mine = [c for c in cs if c.finger == f]
        a = np.array(mine[0].point)
        if len(mine) == 1:
            out.append(a - radius * np.array(mine[0].normal))
        else:
            n = np.array(mine[0].normal) + np.array(mine[1].normal)
            cos_half = np.linalg.norm(n) / 2
            out.append(a - radius * n / np.linalg.norm(n) / cos_half)
    return np.array(out)


def line_discs(polygon: Polygon, edge: int, radius: float, count: int = LINE_DISCS) -> FloatArray:
    """(count, 2) float: discs standing for a line along hull edge ``edge``."""
    V = polygon.vertices
    E = polygon.edge_vectors[edge]
    t = np.linspace(0.02, 0.98, count)
    n_out = polygon.outward_normals[edge]
    return V[edge] + t[:, None] * E + radius * n_out


def check_grasp(
    polygon: Polygon,
    fingers: ArrayLike,
    *,
    line_edge: int | None = None,
    radius: float | None = None,
    trials: int = 2,
    max_time: float = 2.0,
    seed: int = 0,
    immobile_radii: float = IMMOBILE_RADII,
) -> GraspCheck:
    """Place disc fingers (and a line) on ``polygon``, shake, report whether it stayed put.

    Parameters
    ----------
    polygon : Polygon
    fingers : (f, 2) float
        Finger points on the boundary.
    line_edge : int, optional
        A hull edge carrying a line contact (represented by :data:`LINE_DISCS` discs).
    radius : float, optional
        Disc radius (default ``FLOOR_RADIUS_FRACTION · D``).
    trials, max_time, seed
        Shaking trials (seeds ``seed .. seed + trials − 1``) of ``max_time`` time units.
    immobile_radii : float
        Immobile bound in finger radii (see the module notes).
    """
    fingers = np.atleast_2d(np.asarray(fingers, dtype=float))
    rho = float(radius) if radius is not None else FLOOR_RADIUS_FRACTION * polygon.diameter
    centres = finger_discs(polygon, fingers, rho)
    if line_edge is not None:
        centres = np.vstack([centres, line_discs(polygon, int(line_edge), rho)])
    tol = 10 * polygon.length_tol("contact") + 1e-9 * rho
    gap = polygon.boundary_distance(centres)
    inside = polygon.contains(centres)
    if np.any(inside) or np.any(np.abs(gap - rho) > tol):
        return GraspCheck(fingers, centres, rho, (), False, math.nan, math.nan, math.nan, False)
    settings = PhysicsSettings.derive(polygon, rho, immobile_bound=immobile_radii * rho)
    world = build_world(polygon, centres, rho, settings)
    shaker = RandomWrenchShaker()
    outs, disp, rot, pen = [], 0.0, 0.0, 0.0
    for k in range(trials):
        res = run_trial(world, shaker, seed + k, max_time)
        outs.append(res.outcome)
        disp = max(disp, float(res.max_displacement))
        rot = max(rot, float(res.max_rotation))
        pen = max(pen, float(res.max_penetration))
    return GraspCheck(fingers, centres, rho, tuple(outs), all(o is Outcome.IMMOBILE for o in outs), disp, rot, pen, True)
