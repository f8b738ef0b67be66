"""The declared Parquet schema of a caging dataset: one row per (part, robot placement).

Imports pyarrow (the ``dataset`` extra) only inside :func:`arrow_schema`.
"""

from __future__ import annotations

from typing import Any

__all__ = ["COLUMNS", "arrow_schema", "SCHEMA_VERSION"]

#: Bumped when a column is added, removed or changes meaning.
SCHEMA_VERSION = 3

#: ``(name, arrow type name, unit, what null means / description)``, in column order.
COLUMNS: tuple[tuple[str, str, str, str], ...] = (
    ("part_id", "string", "", "the part's name (its polygon file's stem)"),
    ("part_sha256", "string", "", "sha256 of the part's vertices (float64, little endian, counter-clockwise, as loaded)"),
    ("k", "int8", "", "number of robots"),
    ("row", "int32", "", "index of the placement among the part's placements with k robots (its seed key)"),
    ("design", "string", "", "sampling design of the placement: around or near-contact (see the card)"),
    ("radius", "float64", "part units", "robot disc radius r"),
    ("robots", "list<list<float64, 2>>", "part units", "the k robot centres (x, y), world frame, part in its file pose"),
    ("verdict", "string", "", "captured, escapes or undecided: verify_cage's (free_robot_margin's) status; with clearance measured, escapes may be proved by a certified path of the clearance search alone (slices 0)"),
    ("slices", "int32", "", "orientation slices of the verdict's slice graph (0: proved by a certified path, no verifier run)"),
    ("evaluations", "int32", "", "slice evaluations of the verdict and margin runs (0 when a certified straight escape proved the verdict)"),
    ("proof_checked", "bool", "", "check_proof re-derived the capture proof (null unless captured)"),
    ("escape_path_length", "float64", "part units", "length of the escape path of the part's reference point (null unless escapes)"),
    ("margin", "float64", "part units", "certified margin of the last robot (free_robot_margin; null when not measured)"),
    ("clearance_status", "string", "", "escape_clearance status: caged, escapes, narrow or undecided (null when not measured)"),
    (
        "clearance_lower",
        "float64",
        "part units",
        "the escape clearance is at least this, an escape path of that clearance is known (null: none proved, or caged)",
    ),
    (
        "clearance_upper",
        "float64",
        "part units",
        "the escape clearance is at most this, by a capture proof or the start clearance (null when caged or not measured)",
    ),
    ("energy_status", "string", "", "escape_energy status under field: bounded, infinite (caged) or gap (null when not measured)"),
    ("energy_lower", "float64", "part units × field", "no escape costs less energy per unit mass (null when infinite or not measured)"),
    ("energy_upper", "float64", "part units × field", "an escape path costs at most this energy per unit mass (null when none found, infinite or not measured)"),
    ("field", "list<float64, 2>", "part units / T²", "the constant field (acceleration) of the energy (null when not measured)"),
    ("code_version", "string", "", "cagesim version that computed the row"),
)


def arrow_schema() -> Any:
    """The pyarrow schema of :data:`COLUMNS` (with the unit and description of each field as metadata)."""
    import pyarrow as pa

    types = {
        "string": pa.string(),
        "int8": pa.int8(),
        "int32": pa.int32(),
        "float64": pa.float64(),
        "bool": pa.bool_(),
        "list<list<float64, 2>>": pa.list_(pa.list_(pa.float64(), 2)),
        "list<float64, 2>": pa.list_(pa.float64(), 2),
    }
    fields = [
        pa.field(name, types[kind], nullable=True, metadata={"unit": unit, "description": doc})
        for name, kind, unit, doc in COLUMNS
    ]
    return pa.schema(fields, metadata={"cagesim_dataset_schema": str(SCHEMA_VERSION)})
