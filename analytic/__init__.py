"""analytic — exact caging, immobility and reachability geometry for planar polygons.

Pure geometry over ``(n, 2)`` float arrays (numpy + shapely only). Sections below
mirror the three source papers; each module re-exports its public names here.
"""

from __future__ import annotations

from .errors import *  # noqa: F403
from .errors import __all__ as _errors_all
from .polygon import Polygon, as_points, rotation_matrix
from .predicates import orient
from .tolerance import RES, TOL, Resolution, Tolerance

__all__ = [*_errors_all, "Polygon", "as_points", "rotation_matrix", "orient", "TOL", "Tolerance", "RES", "Resolution"]

# --- Erickson et al.: capture regions (capture.py, region.py) ---------------------------
from .calipers import CanonicalSweep, ContactFeature, CriticalOrientations, FeatureKind
from .capture import CaptureProblem, Classification, Motion, PointCode, Translation, classify, critical_orientations
from .escape import EscapeCertificate, NoEscapePathError, contact_pose, escape_motion, orientation_bounds

__all__ += [
    "CaptureProblem", "Classification", "Motion", "PointCode", "Translation", "classify", "critical_orientations",
    "CanonicalSweep", "ContactFeature", "CriticalOrientations", "FeatureKind",
    "EscapeCertificate", "NoEscapePathError", "contact_pose", "escape_motion", "orientation_bounds",
]
from .region import CaptureRegion, Surface, capture_region, translation_region

__all__ += ["CaptureRegion", "Surface", "capture_region", "translation_region"]

# --- van der Stappen et al.: immobilizing grasps (immobility.py, grasps.py) -------------
from .grasps import (
    ConcurrencyRegion,
    FormClosureRegion,
    GraspKind,
    GraspMethod,
    GraspSet,
    form_closure_grasps,
    line_grasps,
    second_order_grasps,
)
from .immobility import (
    Contact,
    ImmobilityVerdict,
    Reason,
    contacts,
    hull_edges,
    is_form_closure,
    is_form_closure_with_line,
    is_second_order_immobile,
)

__all__ += [
    "Contact",
    "ImmobilityVerdict",
    "Reason",
    "contacts",
    "hull_edges",
    "is_form_closure",
    "is_form_closure_with_line",
    "is_second_order_immobile",
    "GraspKind",
    "GraspMethod",
    "GraspSet",
    "FormClosureRegion",
    "ConcurrencyRegion",
    "form_closure_grasps",
    "second_order_grasps",
    "line_grasps",
]

# --- Peshkin & Sanderson: convex ropes (ropes.py) ---------------------------------------
from .jaws import JawGrasp, parallel_jaw_grasps  # noqa: E402
from .ropes import ConvexRopes, ReachableSurface, RopeClass, convex_ropes, reachable_surfaces  # noqa: E402

__all__ += ["ConvexRopes", "ReachableSurface", "RopeClass", "JawGrasp", "convex_ropes", "reachable_surfaces", "parallel_jaw_grasps"]

# --- any polygon, any discs: cage verdicts with proofs (cage/) ---------------------------
from .cage import (  # noqa: E402
    CageProof,
    CageRegion,
    CageStatus,
    CageVerdict,
    EnergyMap,
    EnergyStatus,
    EscapeEnergy,
    FreeRobotMargin,
    ProofCheck,
    SliceGraph,
    cage_region,
    check_proof,
    escape_energy,
    escape_energy_map,
    free_robot_margin,
    verify_cage,
)

__all__ += ["CageProof", "CageRegion", "CageStatus", "CageVerdict", "EnergyMap", "EnergyStatus", "EscapeEnergy", "ProofCheck", "SliceGraph", "cage_region", "check_proof", "escape_energy", "escape_energy_map", "FreeRobotMargin", "free_robot_margin", "verify_cage"]

# --- cage quality: certified escape clearance and quality record (cage/clearance.py, quality.py)
from .cage import CageQuality, ClearanceStatus, EscapeClearance, PathClearance, cage_quality, escape_clearance, path_clearance  # noqa: E402

__all__ += ["CageQuality", "ClearanceStatus", "EscapeClearance", "PathClearance", "cage_quality", "escape_clearance", "path_clearance"]

# --- quality maps and placement synthesis (cage/quality_map.py, plan.py) -------------------
from .cage import CagePlan, PixelStatus, PlannedCage, QualityMap, plan_cage, quality_map  # noqa: E402

__all__ += ["CagePlan", "PixelStatus", "PlannedCage", "QualityMap", "plan_cage", "quality_map"]
