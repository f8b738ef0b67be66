"""A capture-only prover for the escape-clearance search: the over-approximation alone.

:func:`analytic.verify_cage` refines the over- and the under-approximation together (it must
decide either way). The upper bound of :func:`analytic.escape_clearance` needs only the capture
side at a radius where the widest-path heuristic already gave an escape of clearance ``lower``:
a capture proof there, or a quick "not proved". :func:`prove_capture` runs the verifier's
over-approximate refinement loop (the same :class:`~analytic.cage.slices.SliceGraph`, the same
leak-path splitting) without the under-approximation's escape searches, and returns a
:class:`~analytic.cage.CageProof` that :func:`analytic.check_proof` accepts, or None when the
leaks are still open once every leak slice's gap ``2δ`` is at most ``fine`` or the budget is spent
(None proves nothing: the caller falls back to whole verifier runs).

The first partition (:func:`dyadic_thetas`) is uniform at the coarsest level whose slices' gap
``2δ`` is within the gap the caller allows (the margin between the probe and the known escape
clearance): one search, no refinement rounds, in the common case. Its boundaries are multiples
of a power of two (mirrored about π), so every slice of a level has bit-for-bit the same width
and the part's turned shapes (cached per half-width) are computed once per level, halvings included.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .evaluators import Evaluations, SliceEvaluator, evaluator_of
from .scene import Scene
from .slices import SliceGraph
from .verify import CageProof, leak_slices, reached_proof, slice_gaps

__all__ = ["dyadic_thetas", "prove_capture"]

FloatArray = NDArray[np.float64]

#: Slices of the first partition (as :data:`analytic.cage.verify.INITIAL_SLICES`).
FIRST_SLICES = 8
#: Leak paths refined per round.
LEAKS = 16
#: Halvings of a leak slice per round (while its halves' gap exceeds ``fine``).
LEVELS = 2


def dyadic_thetas(scene: Scene, gap: float, *, coarsest: int = FIRST_SLICES) -> FloatArray:
    """The coarsest dyadic partition of ``[0, 2π]`` whose slices' gap ``2δ`` is at most ``gap``.

    Boundaries ``j h`` for ``j h ≤ π`` and ``2π − j h`` (``h = 2⁻ᵏ``, the middle slice split at π
    when wider than ``h``): every difference is exact in floating point, so all full slices share
    one half-width and so do their halvings (one cached turned shape per level).

    Parameters
    ----------
    scene : Scene
    gap : float
        Largest slice gap ``2δ`` (length unit); at most ``coarsest`` slices when it allows.
    coarsest : int
        Fewest slices (roughly; the first level tried has ``h ≤ 2π / coarsest``).

    Returns
    -------
    (m + 1,) float
        Strictly increasing from 0 to ``2π``.
    """
    two_pi = 2.0 * math.pi
    k = math.ceil(math.log2(coarsest / two_pi))
    while 2.0 * float(scene.part.delta(0.5 * 2.0**-k)) > gap and k < 30:
        k += 1
    h = 2.0**-k
    J = int(math.floor(math.pi / h))
    while J > 0 and J * h >= math.pi:
        J -= 1
    left = [j * h for j in range(J + 1)]
    mid = [math.pi] if two_pi - 2 * J * h > h else []
    right = [two_pi - j * h for j in range(J, -1, -1)]
    out: FloatArray = np.array(left + mid + right, dtype=float)
    return out


def prove_capture(
    scene: Scene,
    fine: float,
    budget: int,
    *,
    thetas: FloatArray | None = None,
    gap: float | None = None,
    evaluator: SliceEvaluator | str | None = None,
) -> tuple[CageProof | None, int, FloatArray]:
    """Try to prove ``scene`` caged with the over-approximation alone.

    Parameters
    ----------
    scene : Scene
    fine : float
        Leak slices are split while their gap ``2δ`` exceeds this (length unit).
    budget : int
        Largest number of slice evaluations.
    thetas : (m + 1,) float, optional
        First partition (default ``dyadic_thetas(scene, gap)``).
    gap : float, optional
        Largest slice gap ``2δ`` of the default first partition (length unit; default: no
        limit, about :data:`FIRST_SLICES` slices). A capture at the probe needs slice gaps
        below the probe's margin over the escape clearance: starting there saves the rounds.
    evaluator : SliceEvaluator, optional

    Returns
    -------
    proof : CageProof or None
        A capture proof of ``scene`` (``check_proof`` accepts it), or None: not proved.
    evaluations : int
        Slice evaluations made.
    thetas : (m + 1,) float
        The last partition.
    """
    count = Evaluations(budget)
    first = dyadic_thetas(scene, math.inf if gap is None else gap) if thetas is None else np.asarray(thetas, dtype=float)
    over = SliceGraph(scene, "over", first, None, evaluator_of(evaluator), 0, count)
    t0 = scene.start[:2]
    while True:
        starts = [(i, c) for i in (0, over.m - 1) if (c := over.locate(i, t0)) is not None]
        if not starts:
            return None, count.count, over.thetas
        parent, hits = over.search(starts, max_hits=LEAKS)
        if not hits:
            return reached_proof(scene, over, parent), count.count, over.thetas
        leak = leak_slices(parent, hits)
        gaps = slice_gaps(scene, over.thetas)
        wide = {i for i in leak if gaps[i] > fine}
        if not wide or count.count >= budget:
            return None, count.count, over.thetas
        top = max(gaps[i] for i in wide)
        split = {i for i in wide if gaps[i] >= 0.5 * top}
        for _ in range(LEVELS):
            over = over.refined(split)
            before = np.cumsum([0] + [1 if i in split else 0 for i in range(len(gaps))])
            halves = [(i + int(before[i]), i + int(before[i]) + 1) for i in sorted(split)]
            gaps = slice_gaps(scene, over.thetas)
            split = {h for pair in halves for h in pair if gaps[h] > fine}
            if not split:
                break
