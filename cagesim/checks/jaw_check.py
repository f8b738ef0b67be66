"""Physics check of parallel-jaw grasps: close two kinematic jaws on the part in pymunk.

For a grasp from :func:`analytic.parallel_jaw_grasps` the two jaws are thin kinematic
segments (rounded, half-thickness ``ρ``) parallel to the grasped surfaces:

1. **Approach.** Each jaw starts a diameter out towards the palm, a small gap outside its
   surface's line, and slides in along the grasp's approach direction until its tip is
   past the deeper contact ``j`` by half the clearance (at most ``D/4``). Touching the
   part during the approach is a failure: the straight finger was not reachable.
2. **Close.** Both jaws move towards each other, perpendicular to the surfaces. The first
   contact of each jaw must lie on the predicted surface (within ``ρ`` + the contact
   tolerance of the segment ``j``–``source``, in the part's frame, since the first jaw to
   touch may push the part).
3. **Hold.** When the jaws have pressed ``SQUEEZE · ρ`` past their lines they stop; after
   settling, both jaws must still touch the part, which must be at rest (below
   ``HOLD_SPEED`` of the speed cap). How far the part was pushed while the jaws closed is
   reported (``displacement``), not judged: with offset contacts the squeeze turns it a little.

The polygon body (mass, moment, convex decomposition, solver settings) comes from
:func:`cagesim.physics.world.build_world` with no robots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
import pymunk

from analytic import JawGrasp, Polygon
from cagesim.physics.world import PhysicsSettings, build_world

__all__ = ["JawVerdict", "JawCheck", "check_jaw_grasp", "JAW_THICKNESS", "APPROACH_GAP", "SQUEEZE"]

#: Jaw half-thickness ρ as a fraction of D.
JAW_THICKNESS = 0.01
#: Lateral gap left between each jaw and its surface line during the approach (fraction of D).
APPROACH_GAP = 0.01
#: How far (fraction of ρ) each jaw presses past its surface line at the end of the close.
SQUEEZE = 0.05
#: Coulomb friction of the jaw pads (and of the part, for this check only): a frictionless
#: squeeze holds a part only in neutral equilibrium along the jaws.
JAW_FRICTION = 0.8
#: Held: at the end the part moves slower than this fraction of the speed cap.
HOLD_SPEED = 0.01


class JawVerdict(Enum):
    """Outcome of one jaw check."""

    HELD = "held"  #: first contacts on the predicted surfaces, part held between the jaws
    TOUCHED_ON_APPROACH = "touched_on_approach"  #: a jaw hit the part while sliding in
    WRONG_FIRST_CONTACT = "wrong_first_contact"  #: a jaw first touched something else
    NOT_HELD = "not_held"  #: contacts right, but the part was not held at the end


@dataclass(frozen=True)
class JawCheck:
    """Result of :func:`check_jaw_grasp`.

    Attributes
    ----------
    verdict : JawVerdict
    first_contacts : (2, 2) float
        First contact point of the CCW and CW jaw, in the part's frame (initial
        configuration); NaN when a jaw never touched.
    contact_errors : (2,) float
        Distance of each first contact from its predicted surface segment (must be ≤ ρ).
    displacement : float
        How far the part's centroid moved (length units).
    steps : int
        Physics substeps simulated.
    """

    verdict: JawVerdict
    first_contacts: np.ndarray
    contact_errors: np.ndarray
    displacement: float
    steps: int

    @property
    def ok(self) -> bool:
        return self.verdict is JawVerdict.HELD


def _seg_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0))
    return float(np.hypot(*(p - (a + t * ab))))


def check_jaw_grasp(polygon: Polygon, grasp: JawGrasp, settings: PhysicsSettings | None = None) -> JawCheck:
    """Approach, close and hold (see the module docstring)."""
    D = polygon.diameter
    rho = JAW_THICKNESS * D
    world = build_world(polygon, np.zeros((0, 2)), rho, settings)
    space, body = world.space, world.body
    for shape in world.shapes:
        shape.friction = JAW_FRICTION
    V = polygon.vertices
    s_a, s_b = grasp.ccw, grasp.cw
    u = (V[s_a.source] - V[s_a.j]) / s_a.length  # towards the palm
    nr = np.array([u[1], -u[0]])  # the part is on this side of the CCW jaw
    depth = {}
    for s in (s_a, s_b):
        depth[s.rope] = min(0.5 * s.clearance, 0.25 * D)
    gap = APPROACH_GAP * D
    speed = world.settings.max_speed * 0.5
    h = world.settings.h

    jaws = []
    for s, side in ((s_a, -1.0), (s_b, +1.0)):
        # The rounded tip (radius ρ) must not reach past the clearance: pull it back by 2ρ.
        tip = V[s.j] - u * (depth[s.rope] - 2 * rho)
        far = V[s.source] + u * D
        off = side * (rho + gap) * nr
        kb = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        kb.position = (float(off[0] + u[0] * 1.5 * D), float(off[1] + u[1] * 1.5 * D))
        seg = pymunk.Segment(kb, (float(tip[0]), float(tip[1])), (float(far[0]), float(far[1])), rho)
        seg.friction = JAW_FRICTION
        seg.elasticity = 0.0
        space.add(kb, seg)
        jaws.append((kb, seg, side))

    def touching(kb: pymunk.Body) -> list[tuple[float, float]]:
        pts: list[tuple[float, float]] = []

        def collect(arb: pymunk.Arbiter) -> None:
            for cp in arb.contact_point_set.points:
                if cp.distance <= 0.0:
                    pts.append(((cp.point_a.x + cp.point_b.x) / 2, (cp.point_a.y + cp.point_b.y) / 2))

        kb.each_arbiter(collect)
        return pts

    c0 = np.array(body.position)
    steps = 0
    # 1. approach: slide in by 1.5 D along -u
    n_app = int(math.ceil(1.5 * D / (speed * h)))
    for kb, _, _ in jaws:
        kb.velocity = (float(-u[0] * 1.5 * D / (n_app * h)), float(-u[1] * 1.5 * D / (n_app * h)))
    for _ in range(n_app):
        space.step(h)
        steps += 1
        if any(touching(kb) for kb, _, _ in jaws):
            return JawCheck(JawVerdict.TOUCHED_ON_APPROACH, np.full((2, 2), np.nan), np.full(2, np.nan), float(np.hypot(*(np.array(body.position) - c0))), steps)
    # 2. close: each jaw moves inward until the jaws are one width apart
    first: list[np.ndarray | None] = [None, None]
    closing = rho + gap + SQUEEZE * rho  # each jaw travels to its line, then squeezes a little
    n_close = int(math.ceil(closing / (0.25 * speed * h)))
    vel = closing / (n_close * h)
    for kb, _, side in jaws:
        kb.velocity = (float(-side * nr[0] * vel), float(-side * nr[1] * vel))
    for k in range(n_close + int(0.2 * n_close) + 10):
        if k == n_close:
            for kb, _, _ in jaws:
                kb.velocity = (0.0, 0.0)
        space.step(h)
        steps += 1
        for idx, (kb, _, _) in enumerate(jaws):
            if first[idx] is None:
                pts = touching(kb)
                if pts:
                    p = np.mean(np.array(pts), axis=0)
                    first[idx] = np.asarray(body.world_to_local(tuple(p))) + polygon.centroid
    fc = np.array([f if f is not None else np.full(2, np.nan) for f in first])
    errs = np.full(2, np.nan)
    tol = rho  # contact points lie between the jaw surface and the part: within ρ of the surface
    for idx, s in enumerate((s_a, s_b)):
        if first[idx] is not None:
            errs[idx] = _seg_distance(fc[idx], V[s.j], V[s.source])
    disp = float(np.hypot(*(np.array(body.position) - c0)))
    if any(f is None for f in first) or not np.all(errs <= tol):
        return JawCheck(JawVerdict.WRONG_FIRST_CONTACT, fc, errs, disp, steps)
    # 3. hold: both jaws touch now, and the part has settled where the jaws took it
    held = all(touching(kb) for kb, _, _ in jaws)
    still = float(np.hypot(*body.velocity)) <= HOLD_SPEED * world.settings.max_speed
    verdict = JawVerdict.HELD if held and still else JawVerdict.NOT_HELD
    return JawCheck(verdict, fc, errs, disp, steps)
