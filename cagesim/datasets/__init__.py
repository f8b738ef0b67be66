"""Labelled caging datasets: parts × robot placements → certified labels in Parquet shards.

Needs the ``dataset`` extra (pyarrow). :func:`build_dataset` writes a dataset folder (shards, a
manifest, per-row CPU timings, a card with pictures); :func:`open` reads it back as a pyarrow
Dataset; :func:`verify_dataset` re-derives a random sample of its rows.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from cagesim.datasets.build import (
    MEASURES,
    DatasetPart,
    DatasetSettings,
    DatasetSummary,
    build_dataset,
    label_row,
    load_parts,
    shard_plan,
)
from cagesim.datasets.schema import COLUMNS, arrow_schema
from cagesim.datasets.verify import Mismatch, VerifyReport, verify_dataset
from cagesim.errors import UsageError

__all__ = [
    "open",
    "build_dataset",
    "load_parts",
    "shard_plan",
    "label_row",
    "DatasetSettings",
    "DatasetPart",
    "DatasetSummary",
    "MEASURES",
    "COLUMNS",
    "arrow_schema",
    "verify_dataset",
    "VerifyReport",
    "Mismatch",
]


def open(folder: str | Path) -> Any:  # noqa: A001 - the name the API promises (cagesim.datasets.open)
    """The dataset in ``folder`` as a :class:`pyarrow.dataset.Dataset` with the declared schema.

    ``open(DIR).to_table().to_pandas()`` gives a pandas DataFrame.

    Raises
    ------
    UsageError
        ``folder`` holds no dataset, or pyarrow is missing.
    """
    try:
        import pyarrow.dataset as ds
    except ImportError:
        raise UsageError("datasets need the optional package pyarrow: pip install 'cagesim[dataset]'") from None
    shards = Path(folder) / "shards"
    if not (Path(folder) / "dataset.json").is_file() or not shards.is_dir():
        raise UsageError(f"{folder}: not a dataset folder (no dataset.json and shards/)")
    return ds.dataset(shards, format="parquet", schema=arrow_schema())
