"""Cages of any simple polygon by any number of disc robots (and fixed obstacles), with proofs.

* :func:`verify_cage` → :class:`CageVerdict` (``captured`` with a :class:`CageProof`,
  ``escapes`` with a path of poses, or ``undecided`` with the remaining gap);
* :func:`check_proof` re-verifies a proof independently;
* :func:`cage_region` → :class:`CageRegion`: the placements of one more robot that cage;
* :func:`escape_energy` → :class:`EscapeEnergy`: the energy an escape costs under a constant
  field (gravity), bounded from both sides (:mod:`.energy`).

The inner layer, public for searches built on the verifier: :class:`Part` (polygon + radius →
shapes and their caches; pass one to any query to share them), :class:`Scene` (a part with
robots and obstacles; :meth:`Scene.with_robots`), the :class:`SliceEvaluator` seam
(:mod:`.evaluators`: :class:`ReferenceEvaluator`, chosen by the ``evaluator=`` keyword),
:class:`SliceGraph`, :func:`verify_scene` and :func:`escape_energy_scene`.

Modules: :mod:`.part` (the part and its caches), :mod:`.scene` (validated input),
:mod:`.shapes` (conservative polygon operations), :mod:`.evaluators` (slice → cells),
:mod:`.slices` (the slice graph, reusable by later searches), :mod:`.verify`,
:mod:`.proof`, :mod:`.paths` (paths inside a cell), :mod:`.region`, :mod:`.energy` and
:mod:`.sublevel` (its bottleneck searches over triangulated slices). :mod:`.margin` (how far one
robot can move and keep the verdict: the certified margin of validation campaigns).
"""

from __future__ import annotations

from .clearance import ClearanceStatus, EscapeClearance, PathClearance, escape_clearance, path_clearance
from .energy import EnergyStatus, EscapeEnergy, escape_energy, escape_energy_scene
from .energy_map import EnergyMap, escape_energy_map
from .evaluators import EVALUATORS, Evaluations, ReferenceEvaluator, SliceCells, SliceEvaluator, evaluator_of
from .margin import FreeRobotMargin, free_robot_margin
from .part import Part
from .proof import ProofCheck, check_proof
from .quality import CageQuality, cage_quality
from .region import CageRegion, cage_region
from .scene import Scene
from .slices import Cell, SliceGraph
from .verify import CageProof, CageStatus, CageVerdict, verify_cage, verify_scene

__all__ = [
    "EVALUATORS",
    "CageProof",
    "CageRegion",
    "CageStatus",
    "CageVerdict",
    "Cell",
    "EnergyMap",
    "EnergyStatus",
    "EscapeEnergy",
    "Evaluations",
    "FreeRobotMargin",
    "Part",
    "ProofCheck",
    "ReferenceEvaluator",
    "Scene",
    "SliceCells",
    "SliceEvaluator",
    "SliceGraph",
    "cage_region",
    "check_proof",
    "escape_energy",
    "escape_energy_map",
    "escape_energy_scene",
    "evaluator_of",
    "free_robot_margin",
    "verify_cage",
    "verify_scene",
]
__all__ += ["CageQuality", "ClearanceStatus", "EscapeClearance", "PathClearance", "cage_quality", "escape_clearance", "path_clearance"]

# isort: split
# quality maps and placement synthesis, built on the names above
from .plan import CagePlan, PlannedCage, plan_cage
from .quality_map import PixelStatus, QualityMap, quality_map

__all__ += ["CagePlan", "PixelStatus", "PlannedCage", "QualityMap", "plan_cage", "quality_map"]
