"""The one place where numerical tolerances and resolution knobs live.

Every tolerance is *relative*: a length tolerance is a fraction of the polygon's
diameter ``D`` (so a part measured in millimetres and the same part in kilometres
behave identically), an angular tolerance is in radians. Code in :mod:`analytic`
never writes a literal ``1e-9``; it asks a :class:`Tolerance` instead.

:class:`Resolution` (:data:`RES`) holds the other kind of number: how finely or how
long a search runs (probe ladders, event budgets, the epsilons of the small linear
programs on the unit cube, float filters in front of exact decisions). They trade
time against best-effort accuracy; they never say when two things are equal.

Examples
--------
>>> from analytic.tolerance import RES, TOL
>>> TOL.length(2.0, "coincide")
2e-09
>>> RES.sweep_event_cap(10)
7424
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

__all__ = ["Tolerance", "TOL", "EPS", "Resolution", "RES", "FLOOR", "MIN_LENGTH", "MAX_LENGTH"]

#: Unit round-off of IEEE double precision.
EPS: float = 2.0**-52

#: Range of lengths a polygon may have: its diameter ``D >= MIN_LENGTH`` and every
#: ``|coordinate| <= MAX_LENGTH``. Areas (``D**2``) multiplied by ``D**2``-sized
#: tolerances, and the physics' moment of inertia (``~ D**4``), must stay normal
#: doubles (between 2.2e-308 and 1.8e308); outside this range results would be
#: silently wrong (overflow / underflow), so inputs are refused instead.
MIN_LENGTH: float = 1e-75
MAX_LENGTH: float = 1e75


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
    same_direction : float
        Two unit vectors whose dot product exceeds ``1 − same_direction`` point the same
        way (an angle below about ``sqrt(2 · same_direction)`` ≈ 1.4e-6 rad); used to drop
        duplicate rays of a cone.
    cage : float
        Safety margin of the cage verifier's proofs (:mod:`analytic.cage`): the
        forbidden sets of a ``captured`` proof are eroded by this much more than the
        motion within an orientation slice requires, and :func:`analytic.check_proof`
        re-derives them with half of it, so float noise of the polygon operations
        (≈ 1e-15 D) can never decide a proof.
    outline : float
        Default Hausdorff error allowed when an imported outline (``cagesim import``: an
        SVG, DXF or image outline, curves flattened) is simplified to the polygon that
        replaces it, as a fraction of ``D``.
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
    same_direction: float = 1e-12
    cage: float = 1e-6
    outline: float = 1e-3

    def length(self, diameter: float, kind: str = "coincide") -> float:
        """Absolute length tolerance of the given ``kind`` for a part of ``diameter``."""
        return float(getattr(self, kind)) * float(diameter)

    def with_(self, **changes: float) -> "Tolerance":
        """A copy with some fields changed (the default :data:`TOL` is frozen)."""
        return replace(self, **changes)


#: The default tolerances.
TOL = Tolerance()


@dataclass(frozen=True)
class Resolution:
    """Resolution and budget knobs of the searches in :mod:`analytic` (dimensionless).

    Attributes
    ----------
    probe_spread : float
        When a contact chord is re-solved just after a degenerate critical orientation
        (``calipers``), it is tried at ``probe / probe_spread``, ``probe`` and
        ``probe · probe_spread`` after the event (:attr:`Tolerance.probe`), in turn.
    probe_param_slack : float
        Factor on :attr:`Tolerance.param` for accepting such a re-solved chord (it sits
        a probe step away from the event, so its parameters may overshoot a little more).
    zero_escape_probes : float
        An escape angle within this many :attr:`Tolerance.probe` of 0 is numerically 0:
        the sweep does not fall back on the chord at θ = 0 (``calipers``).
    sweep_events_per_pair, sweep_events_extra : int
        Event budget of one canonical sweep, ``per_pair · n² + extra`` (a sweep past it
        is a bug: the theory bounds the events by O(n²)); see :meth:`sweep_event_cap`.
    sweep_stall : int
        Consecutive events at one angle (degenerate chords along an edge) after which
        the sweep re-solves the chord instead of stepping edge by edge.
    lp_singular : float
        ``|det|`` below which a basis of the small vertex-enumeration LPs is singular
        and skipped (form-closure cells on the unit cube, slab triples in units of ``D``).
    cell_slack, slab_slack : float
        Constraint violation still counted feasible at an enumerated LP vertex (cells on
        the unit cube; slab triples in units of ``D``).
    sample_step : float
        Largest step (unit-cube coordinates) from a cell's LP maximiser towards the cube
        centre before hit-and-run sampling starts.
    face_margin : float
        Samples keep at least this far (unit-cube coordinates) from the cube faces, so
        fingers lie strictly inside their edges.
    direction_floor : float
        ``|A·d|`` below which a hit-and-run direction ``d`` is parallel to a constraint.
    ray_reach_slack : float
        Relative slack on the float bound of a shadow ray's search segment (``ropes``;
        the candidates it gathers are then decided exactly).
    ray_tie : float
        Relative gap of ray parameters below which two first-hit candidates are re-decided
        in rational arithmetic (``ropes``).
    leg_evaluations : int
        Most poses one exactly checked leg of the cage verifier may evaluate
        (:func:`analytic.cage.legs.leg_free`) before it is refused.
    leg_min_piece : float
        Shortest piece (fraction of D, largest point displacement) that leg check bisects to;
        a leg not proved by then is refused (it may still be free).
    contact_reach : tuple of float
        Distances (fractions of D, largest point displacement) at which the contact-leaving
        twists of :mod:`analytic.cage.contact` are sampled, increasing.
    contact_turns : tuple of float
        Shares ``λ`` of rotation in those twists (``ρ |ω| = λ``, ``|v| = 1 − λ``, both signs).
    contact_directions : int
        Translation directions of those twists (evenly spread).
    contact_band : float
        Robots within this gap (fraction of D) of the part at the start count as touching when
        the contact-leaving twists are ranked by their first-order separation.
    contact_samples, contact_best : int
        Twists sampled evenly on the sphere for that ranking, and the best kept.
    contact_tries : int
        Best-scoring twists whose leg is checked exactly before giving up.
    contact_refine : float
        A cage query whose start touches (clearance within ``tolerance · D``) is refined on, once
        every slice it needs is within the tolerance and it is still undecided, down to gaps of
        ``contact_refine · tolerance · D`` (within its budget): leaks at the contacts and the way
        out of them are finer than the tolerance. :func:`analytic.verify_cage` refines any start
        still undecided there the same way (a passage narrower than the tolerance).
    shortcut_rounds : int
        Random shortcut attempts per waypoint of an escape path (:mod:`analytic.cage.shortcut`).
    shortcut_evaluations : int
        Pose budget of one shortcut leg's check (a leg not proved within it is not taken).
    shortcut_keep : float
        A shortcut must keep at least this share of the raw path's certified clearance.
    escape_clear : float
        A shortened escape path ends where the hull gap less ``r`` is at least its clearance,
        capped at this fraction of D.
    direct_directions, direct_candidates, direct_batches : int
        :func:`analytic.verify_cage` first tries straight translations of the part from the start
        in this many directions (each to just past its first hull-disjoint offset, exactly
        checked, the shortest first in at most ``direct_batches`` batches of
        ``4 · direct_candidates``), and scores the clearance along at most ``direct_candidates``
        free ones.
    direct_beyond : float
        Such a translation runs this fraction of D past its computed hull-separation offset.
    direct_reach : float
        The first leg of its two-leg translations, as a fraction of D.
    crossing_parallel : float
        ``|sin|`` of the angle between two triangle edges below which the bottleneck
        search of ``analytic.cage.sublevel`` does not intersect them (their crossings are
        then covered by the vertex-in-triangle tests; its slack is ``TOL.coincide · D``).
    target_slack : float
        The under-approximation's target hull of that search is grown by this many
        ``TOL.coincide · D`` beyond the robots' radius and the sampling error (a hair, so a
        translation on its boundary is strictly an escape pose).
    flatten_share : float
        Share of an import's simplification tolerance (:attr:`Tolerance.outline` or the
        user's ``--tolerance``) given to flattening its curves first: curves are replaced
        by chords within ``flatten_share · tolerance · D`` of them, so the polygon is within
        ``(1 + flatten_share) · tolerance · D`` of the drawn curve.
    flatten_coarse : float
        Chord error (fraction of the control points' extent) of the first, coarse flattening
        that measures a drawn shape's extent before the real one.
    mask_pixels : float
        An image mask traced without ``--tolerance`` is simplified to within this many pixels
        (at least; :attr:`Tolerance.outline` when that is coarser): the traced boundary is itself
        only within about half a pixel of the part.
    simplify_retries : int
        An imported outline whose Douglas–Peucker simplification crosses itself is simplified
        again with half the tolerance, at most this many times.
    clearance_runs : int
        Largest number of verifier runs of one :func:`analytic.escape_clearance` search.
    clearance_verify : float
        Each of those runs uses this fraction of the clearance tolerance as the verifier's tolerance
        (its undecided band around the escape clearance must fit inside the target gap).
    clearance_check : float
        The independent path-clearance check halves path segments until each one's Lipschitz bound is
        within this fraction of the target gap of the least sampled clearance.
    clearance_obstacle : float
        Polygonisation error of the buffered obstacles of those runs, as a fraction of the target gap
        (inscribed: a capture proof holds for the exact buffer; coarser is faster, the verifier's cost
        grows with the obstacles' vertices).
    clearance_halvings : int
        Largest number of halving rounds of that check (a bound is returned either way).
    escape_band : float
        :meth:`analytic.cage.Scene.escaped_many` decides a pose by its vectorised hull figures unless
        they lie within this fraction of the scene's coordinate scale of a tie; those poses get
        the per-pose shapely test (so the answers are the same).
    leg_lookahead, leg_lookahead_poses : int
        :func:`analytic.cage.legs.leg_free` evaluates this many bisection levels ahead in one call
        while they hold at most ``leg_lookahead_poses`` poses (the same decisions, fewer calls).
    box_pairs : int
        The bottleneck search of ``analytic.cage.sublevel`` pairs the triangles of two
        neighbouring slices whose boxes meet by testing every pair at once while the product
        of their counts is at most this (above it, through an R-tree; the same pairs).
    widen_step : float
        The widening of an escape path (:func:`analytic.cage.clearance.widen_path`) resamples it at
        this largest point displacement (fraction of D) between poses.
    widen_start : float
        Its first move (fraction of D, largest point displacement).
    widen_max : float
        Its largest move (fraction of D).
    widen_min : float
        It stops when its move is below this fraction of the target gap.
    widen_gradient : float
        Finite-difference step (fraction of D) of the distance gradients it follows.
    widen_directions : int
        Directions across the path it compares at each move.
    widen_moves : int
        Largest number of moves it tries.
    widen_rays : int
        Straight translations of the start (evenly spread directions) widened as candidate paths.
    clearance_rays : int
        Straight translations of the start (evenly spread directions) whose clearance
        :func:`analytic.escape_clearance` computes exactly before any widening: when the best one is
        within the target gap of the start clearance the search ends there (the start is the
        narrowest point).
    widen_screen : int
        Moves each candidate gets before the best are widened fully.
    widen_keep : int
        Candidates widened fully.
    clearance_slices : float
        The capture-only probe of :func:`analytic.escape_clearance` starts from the coarsest dyadic
        partition whose slice gap ``2δ`` is at most this multiple of the probe's margin over the
        certified lower bound (``δ`` bounds the farthest point's displacement; the contacts near
        the bottleneck move less, so coarser slices usually capture; leaking slices are halved as
        the verifier does). Only the speed depends on it: a proof is a proof at any partition.
    sweep_band : float
        The vectorised sweep tests of :func:`analytic.cage.verify.translations_free` (a robot's
        segment in the part's frame against the part's edges) decide a segment in numpy unless an
        orientation is within this fraction of the squared coordinate scale of 0, or a distance
        within this fraction of the scale of the limit; those segments get shapely's test (so the
        answers are the same).
    sweep_pairs : int
        Segment–edge pairs those tests hold in memory at once (larger batches go in chunks).
    sweep_edges : int
        Those tests run in numpy for a part of at most this many edges (its eroded copy's, for point
        robots); beyond, shapely's prepared tests are quicker and decide them all.
    clearance_bends : int
        Directions of each leg of the two-leg translations (:func:`analytic.cage.clearance.bent_escapes`)
        :func:`analytic.escape_clearance` scores exactly when no straight translation closes the bounds.
    clearance_bend_lengths : tuple of float
        Lengths of their first leg, fractions of D.
    clearance_bend_keep : int
        First legs (the widest) continued by a second leg.
    clearance_turns : int
        Turns in place (evenly spread in ``(−π, π]``, from the start and from the widest first legs)
        followed by a straight translation that :func:`analytic.escape_clearance` scores when no
        translation closes the bounds (the arc's clearance sampled, a ranking only).
    clearance_turn_step : float
        Largest turn between two poses of such an arc (radians).
    clearance_prewiden : int
        When no such escape is certified, the best straight translations widened briefly
        (``widen_screen`` moves each) before :func:`analytic.escape_clearance` asks for a verdict.
    """

    probe_spread: float = 100.0
    probe_param_slack: float = 10.0
    zero_escape_probes: float = 100.0
    sweep_events_per_pair: int = 64
    sweep_events_extra: int = 1024
    sweep_stall: int = 4
    lp_singular: float = 1e-12
    cell_slack: float = 1e-11
    slab_slack: float = 1e-12
    sample_step: float = 1e-2
    face_margin: float = 1e-6
    direction_floor: float = 1e-15
    ray_reach_slack: float = 1e-6
    ray_tie: float = 1e-9
    leg_evaluations: int = 4096
    leg_min_piece: float = 1e-9
    contact_reach: tuple[float, ...] = (1e-4, 3e-4, 1e-3, 3e-3, 0.01, 0.02, 0.04, 0.08)
    contact_turns: tuple[float, ...] = (0.0, 0.25, 0.5, 0.75, 1.0)
    contact_directions: int = 16
    contact_band: float = 1e-3
    contact_samples: int = 2000
    contact_best: int = 24
    contact_tries: int = 8
    contact_refine: float = 0.125
    shortcut_rounds: int = 3
    shortcut_evaluations: int = 256
    shortcut_keep: float = 0.75
    escape_clear: float = 0.02
    direct_directions: int = 64
    direct_candidates: int = 8
    direct_batches: int = 4
    direct_beyond: float = 1e-6
    direct_reach: float = 0.15
    crossing_parallel: float = 1e-12
    target_slack: float = 1e3
    flatten_share: float = 0.25
    flatten_coarse: float = 0.01
    mask_pixels: float = 1.0
    simplify_retries: int = 8
    clearance_runs: int = 24
    clearance_verify: float = 0.5
    clearance_check: float = 0.05
    clearance_obstacle: float = 0.25
    clearance_halvings: int = 24
    escape_band: float = 1e-9
    leg_lookahead: int = 3
    leg_lookahead_poses: int = 64
    box_pairs: int = 65536
    widen_step: float = 0.01
    widen_start: float = 0.02
    widen_min: float = 0.02
    widen_gradient: float = 1e-5
    widen_directions: int = 48
    widen_moves: int = 400
    widen_rays: int = 8
    clearance_rays: int = 64
    widen_screen: int = 25
    widen_keep: int = 2
    widen_max: float = 0.08
    clearance_slices: float = 4.0
    sweep_band: float = 1e-9
    sweep_pairs: int = 65536
    sweep_edges: int = 32
    clearance_bends: int = 32
    clearance_bend_lengths: tuple[float, ...] = (0.1, 0.25, 0.5)
    clearance_bend_keep: int = 8
    clearance_turns: int = 16
    clearance_turn_step: float = 0.05
    clearance_prewiden: int = 1

    def sweep_event_cap(self, n: int) -> int:
        """Event budget of one canonical sweep over a polygon of ``n`` vertices."""
        return self.sweep_events_per_pair * n * n + self.sweep_events_extra

    def with_(self, **changes: Any) -> "Resolution":
        """A copy with some fields changed (the default :data:`RES` is frozen)."""
        return replace(self, **changes)


#: The default resolution knobs.
RES = Resolution()

#: Positive floor added to distances and divisors that may be exactly 0 (keeps a
#: comparison or a division defined; far below any length the code meets).
FLOOR: float = 1e-300
