"""Planning a campaign whose theory is the general cage verifier (any part, any robots).

The free robot (``settings.free``) is sampled by
:func:`cagesim.validation.sampling.near_part_sample`: the declared ``uniform_share``
(stratified) over the domain — the scenario's ``[sampling] bounds``, else the box of the part
and the fixed robots grown by :data:`~cagesim.validation.tasks.DEFAULT_DOMAIN_MARGIN` · D —
and the rest uniformly where the free disc is within :data:`NEAR_PART` · D of the part, where
one more robot can block it. There is no region boundary to concentrate samples on (a raster
of :func:`analytic.cage_region` would cost more than the campaign); the design says so.

Every valid sample gets :func:`cagesim.validation.theory.cage_sample` — the verdict of
:func:`analytic.verify_cage` at the physics positions and radius and its *certified* margin
(:func:`analytic.free_robot_margin`) — computed on the campaign's backend. Samples are
skipped, as in Erickson's campaigns, when the free disc would overlap the part
(``skipped_polygon``) or come within ``2r`` of a fixed robot (``skipped_robot``).

Tasks per sample: ``K`` theory-free trials; stress trials for captured samples whose
certified margin is below :data:`~cagesim.validation.tasks.STRESS_MARGIN` · D (``stress``
on); and for ``escapes`` the replay of the verifier's escape path by
:meth:`cagesim.physics.adversary.AdversarialShaker.from_pose_path`. ``undecided`` samples get
the theory-free trials only; the report keeps them apart.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from cagesim.physics.adversary import AdversarialShaker
from cagesim.physics.world import PhysicsSettings, build_world
from cagesim.scenario import Scenario
from cagesim.validation.backends import Backend, SerialBackend
from cagesim.validation.report import EscapeKind, SamplePoint
from cagesim.validation.sampling import SampleDesign, near_part_sample
from cagesim.validation.tasks import (
    DEFAULT_DOMAIN_MARGIN,
    CampaignSettings,
    Plan,
    TrialContext,
    TrialTask,
    campaign_info,
    tasks_for_point,
)
from cagesim.validation.theory import CageContext, CageSample, Theory, cage_sample, free_robot

__all__ = ["plan_cage", "cage_domain", "near_part_placements", "NearPartPlacements", "DEFAULT_CAGE_BUDGET"]

#: Width (fraction of D) of the band about the part where the non-uniform samples go.
NEAR_PART = 0.15
#: Slice evaluations allowed per sample (verdict and margin runs each).
DEFAULT_CAGE_BUDGET = 4000


def cage_domain(scenario: Scenario, fixed: np.ndarray) -> tuple[float, float, float, float]:
    """``[sampling] bounds``, else the box of the part and the fixed robots plus a border of
    ``[sampling] margin`` (default :data:`DEFAULT_DOMAIN_MARGIN`) · D."""
    if "bounds" in scenario.sampling:
        return tuple(float(v) for v in scenario.sampling["bounds"])  # type: ignore[return-value]
    P = scenario.polygon
    pts = np.vstack([P.vertices, fixed.reshape(-1, 2)])
    border = float(scenario.sampling.get("margin", DEFAULT_DOMAIN_MARGIN)) * P.diameter
    lo, hi = pts.min(axis=0) - border, pts.max(axis=0) + border
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def plan_cage(
    scenario: Scenario,
    settings: CampaignSettings,
    reason: str,
    backend: Backend | None = None,
    on_verdict: Callable[[int, int], None] | None = None,
) -> Plan:
    """The campaign plan with :func:`analytic.verify_cage` as its theory.

    Parameters
    ----------
    scenario : Scenario
    settings : CampaignSettings
    reason : str
        Why Erickson's theory does not apply (recorded in the header).
    backend : Backend, optional
        Where the per-sample verdicts run (default in-process).
    on_verdict : callable(done, total), optional
        Called as verdicts arrive (and once before the first).
    """
    polygon = scenario.polygon
    draw = near_part_placements(scenario, settings)
    phys, radius, fixed, fixed_names, free = draw.phys, draw.radius, draw.fixed, draw.fixed_names, draw.free
    domain, pts, design, on_part, near_robot, valid = draw.domain, draw.points, draw.design, draw.on_part, draw.near_robot, draw.valid
    ctx = CageContext(polygon, tuple((float(x), float(y)) for x, y in fixed), radius, float(settings.tolerance), DEFAULT_CAGE_BUDGET)
    todo = [(float(pts[i, 0]), float(pts[i, 1])) for i in np.flatnonzero(valid)]
    runner = backend or SerialBackend()
    verdicts: list[CageSample] = []
    if on_verdict is not None:
        on_verdict(0, len(todo))
    for v in runner.imap(cage_sample, ctx, todo):
        verdicts.append(v)
        if on_verdict is not None:
            on_verdict(len(verdicts), len(todo))
    points: list[SamplePoint] = []
    tasks: list[TrialTask] = []
    for i, c, v in zip(np.flatnonzero(valid).tolist(), todo, verdicts):
        point = SamplePoint(
            i, c, v.status == "captured", EscapeKind.PATH if v.status == "escapes" else None, v.margin,
            undecided=v.status == "undecided", gap=v.gap,
        )
        points.append(point)
        replay = None
        if v.status == "escapes" and v.path is not None:
            replay = AdversarialShaker.from_pose_path(v.path, np.vstack([fixed, np.asarray(c)[None, :]]))
        tasks.extend(tasks_for_point(point, replay, settings, phys, polygon, len(tasks)))
    info = campaign_info(
        scenario, settings, domain, radius, (int(on_part.sum()), int((near_robot & ~on_part).sum())), len(tasks), design.to_dict(),
        theory=Theory.CAGE.value, free=free, labels=(*fixed_names, free), theory_note=reason,
    )
    context = TrialContext(polygon, tuple((float(x), float(y)) for x, y in fixed), radius, phys, (*fixed_names, free))
    return Plan(info, settings, None, None, tuple(points), tuple(tasks), context, Theory.CAGE)


@dataclass(frozen=True)
class NearPartPlacements:
    """The free robot's sampled placements of a campaign and the skip rule applied to them.

    Attributes
    ----------
    free : str
        The free robot's name; ``fixed_names`` the others'.
    fixed_names : tuple of str
    phys : PhysicsSettings
        Derived from the part and the scenario radius.
    radius : float
        The physics radius of the discs (length units).
    fixed : (m, 2) float
        The fixed robots at the physics radius (pushed out to touch if they touched at the
        scenario radius).
    domain : (xmin, ymin, xmax, ymax)
        :func:`cage_domain`.
    points : (n, 2) float
        :func:`~cagesim.validation.sampling.near_part_sample`'s draws.
    design : SampleDesign
    on_part, near_robot, valid : (n,) bool
        The skip rule: the free disc overlaps the part (with the physics' contact tolerance),
        or comes within ``2r`` of a fixed robot; ``valid`` is neither.
    """

    free: str
    fixed_names: tuple[str, ...]
    phys: PhysicsSettings
    radius: float
    fixed: np.ndarray
    domain: tuple[float, float, float, float]
    points: np.ndarray
    design: SampleDesign
    on_part: np.ndarray
    near_robot: np.ndarray
    valid: np.ndarray


def near_part_placements(scenario: Scenario, settings: CampaignSettings) -> NearPartPlacements:
    """Sample the free robot near the part and apply the skip rule (:class:`NearPartPlacements`).

    Shared by the ``cage`` and ``clearance`` campaign theories, so both draw the same
    placements for the same scenario and settings.
    """
    polygon = scenario.polygon
    free, fixed_names = free_robot(scenario, settings.free)
    names = scenario.robot_names
    fixed_in = scenario.robots[[names.index(n) for n in fixed_names]] if fixed_names else np.zeros((0, 2))
    phys = PhysicsSettings.derive(polygon, scenario.radius, **dict(scenario.physics))
    # fixed robots touching at the scenario radius are pushed out to touch at the physics radius
    probe = build_world(polygon, fixed_in, scenario.radius, phys)
    radius = float(probe.radius)
    fixed = np.asarray(probe.robots, dtype=float).reshape(-1, 2)
    domain = cage_domain(scenario, fixed)
    pts, design = near_part_sample(
        settings.samples, settings.seed, domain, polygon.to_shapely(), radius, NEAR_PART * polygon.diameter, float(settings.uniform_share)
    )
    tol = polygon.length_tol("contact")
    on_part = polygon.signed_distance(pts) < radius + tol
    near_robot = (
        np.min(np.linalg.norm(pts[:, None, :] - fixed[None, :, :], axis=2), axis=1) < 2 * radius if len(fixed) else np.zeros(len(pts), dtype=bool)
    )
    return NearPartPlacements(free, tuple(fixed_names), phys, radius, fixed, domain, pts, design, on_part, near_robot, ~on_part & ~near_robot)
