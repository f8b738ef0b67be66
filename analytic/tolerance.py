"""The one place where numerical tolerances live.

Every tolerance is *relative*: a length tolerance is a fraction of the polygon's
diameter ``D`` (so a part measured in millimetres and the same part in kilometres
behave identically), an angular tolerance is in radians. Code in :mod:`analytic`
never writes a literal ``1e-9``; it asks a :class:`Tolerance` instead.

Examples
--------
>>> from analytic.tolerance import TOL
>>> TOL.length(2.0, "coincide")
2e-12
"""

from __future__ import annotations

from dataclasses import dataclass, replace

__all__ = ["Tolerance", "TOL", "EPS"]

#: Unit round-off of IEEE double precision.
EPS: float = 2.0**-52


@dataclass(frozen=True)
class Tolerance:
    """Relative tolerances used throughout :mod:`analytic`.

    Attributes
    ----------
    coincide : float
        Two points closer than ``coincide * D`` are the same point (duplicate
        vertices are merged, a point is "on" a segment).
    collinear : float
        Three points whose triangle height is below ``collinear * D`` are
        collinear for *tolerant* tests (exact predicates ignore it).
    contact : float
        A robot "touches" the polygon when its distance to ``P ⊕ disc(r)`` is
        within ``contact * D`` (scenario files are typed by hand).
    area : float
        A polygon whose area is below ``area * D**2`` has zero area.
    angle : float
        Angular resolution (radians) to which event angles are solved.
    arc : float
        Hausdorff error allowed when arcs of ``P ⊕ disc(r)`` are replaced by
        circumscribed polygonal arcs, as a fraction of ``D``.
    degenerate : float
        Relative margin below which a predicate (form closure, concurrency)
        reports *degenerate* rather than guessing.
    param : float
        Slack on dimensionless edge parameters (a point at parameter ``s`` of an
        edge is on it when ``−param ≤ s ≤ 1 + param``), used when deciding whether
        a closed-form contact chord still lies on its pair of edges.
    probe : float
        Angular step (radians) of the local probes that resolve degenerate
        events: re-solving a contact chord just after a critical orientation,
        deciding whether a robot touching the polygon is being pushed inward.
    parallel : float
        Edge directions whose ``|sin|`` of the angle between them is below this
        are treated as (anti)parallel when the grasp search generates candidates
        (it then takes the antiparallel route, a superset); also the angular slack
        (radians) of its orientation sweep. Decisions are made by the exact kernels.
    cage : float
        Safety margin of the cage verifier's proofs (:mod:`analytic.cage`): the
        forbidden sets of a ``captured`` proof are eroded by this much more than the
        motion within an orientation slice requires, and :func:`analytic.check_proof`
        re-derives them with half of it, so float noise of the polygon operations
        (≈ 1e-15 D) can never decide a proof.
    """

    coincide: float = 1e-9
    collinear: float = 1e-9
    contact: float = 1e-6
    area: float = 1e-12
    angle: float = 1e-11
    arc: float = 1e-4
    degenerate: float = 1e-9
    parallel: float = 1e-9
    param: float = 1e-7
    probe: float = 1e-7
    cage: float = 1e-6

    def length(self, diameter: float, kind: str = "coincide") -> float:
        """Absolute length tolerance of the given ``kind`` for a part of ``diameter``."""
        return float(getattr(self, kind)) * float(diameter)

    def with_(self, **changes: float) -> "Tolerance":
        """A copy with some fields changed (the default :data:`TOL` is frozen)."""
        return replace(self, **changes)


#: The default tolerances.
TOL = Tolerance()
