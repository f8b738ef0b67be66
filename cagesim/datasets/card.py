"""The dataset card ``DIR/README.md``: counts, label distributions, the command, versions, the design.

(Text tables only: the card has no pictures yet.)
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from cagesim.datasets.sampling import AROUND_MARGIN, NEAR_MAX, NEAR_MIN
from cagesim.datasets.schema import COLUMNS

__all__ = ["write_card", "DESIGN_TEXT"]

DESIGN_TEXT = {
    "around": (
        f"each robot uniform in the part's bounding box grown by {AROUND_MARGIN:g} D on every side, rejected when its "
        "disc would overlap the part or another robot (the partial-caging style: tools around the part)"
    ),
    "near-contact": (
        f"each robot on the boundary of the part grown by r + δ, δ uniform in [{NEAR_MIN:g}, {NEAR_MAX:g}] D, at a uniform "
        "position along it (overlapping robots rejected)"
    ),
}


def _quantiles(values: np.ndarray) -> str:
    if len(values) == 0:
        return "–"
    q = np.quantile(values, [0.0, 0.25, 0.5, 0.75, 1.0])
    return " / ".join(f"{v:.4g}" for v in q)


def write_card(folder: Path, settings: Any, parts: Sequence[Any], *, command: str, versions: dict[str, str]) -> dict[str, int]:
    """Write ``folder/README.md`` from the shards on disk; returns the row counts per ``k/verdict``."""
    import pyarrow.dataset as ds

    table = ds.dataset(folder / "shards", format="parquet").to_table(columns=["k", "verdict", "margin", "escape_path_length", "proof_checked"])
    timing = ds.dataset(folder / "timing", format="parquet").to_table(columns=["seconds"])
    k = np.asarray(table.column("k").to_numpy(zero_copy_only=False))
    verdict = np.asarray(table.column("verdict").to_pylist(), dtype=object)
    margin = np.array([np.nan if v is None else v for v in table.column("margin").to_pylist()], float)
    length = np.array([np.nan if v is None else v for v in table.column("escape_path_length").to_pylist()], float)
    checked = table.column("proof_checked").to_pylist()
    seconds = float(np.sum(timing.column("seconds").to_numpy()))
    counts: dict[str, int] = {}
    lines = [
        "# Caging dataset",
        "",
        f"{table.num_rows} placements of {len(parts)} part(s), labelled by `cagesim` {versions.get('cagesim', '?')} with certified "
        "verdicts (`analytic.verify_cage`: capture proofs re-checked by `check_proof`, escape paths) and, when measured, "
        "certified margins of the last robot (`analytic.free_robot_margin`).",
        "",
        "## Command",
        "",
        "```",
        command or "(library call)",
        "```",
        "",
        "## Counts",
        "",
        "| k | rows | captured | escapes | undecided | proofs re-checked |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for kk in sorted(set(k.tolist())):
        sel = k == kk
        row = [int(sel.sum())] + [int(np.sum(sel & (verdict == s))) for s in ("captured", "escapes", "undecided")]
        ok = sum(1 for i in np.flatnonzero(sel) if checked[i] is True)
        for s, n in zip(("captured", "escapes", "undecided"), row[1:]):
            counts[f"{kk}/{s}"] = n
        lines.append(f"| {kk} | {row[0]} | {row[1]} | {row[2]} | {row[3]} | {ok} of {row[1]} |")
    lines += [
        "",
        "## Label distributions (min / 25 % / median / 75 % / max)",
        "",
        "| label | captured | escapes |",
        "|---|---|---|",
        f"| margin (part units) | {_quantiles(margin[(verdict == 'captured') & ~np.isnan(margin)])} | {_quantiles(margin[(verdict == 'escapes') & ~np.isnan(margin)])} |",
        f"| escape path length (part units) | – | {_quantiles(length[~np.isnan(length)])} |",
        "",
        f"Labelling time: {seconds:.1f} CPU-seconds in all, {table.num_rows / max(seconds, 1e-9):.2f} rows per CPU-second "
        "(per-row seconds are in `timing/`, apart from the shards so that the shards are byte-identical between runs).",
        "",
        "## Sampling design",
        "",
        f"`{settings.design}`: {DESIGN_TEXT[settings.design]}. Robot counts k = {', '.join(map(str, settings.robots))}, "
        f"{settings.per_part} placements per part and k, radius r = {settings.radius:g}, seed {settings.seed}; a placement is seeded "
        "by (seed, part hash, k, row) alone. Verifier tolerance "
        f"{settings.tolerance:g} D.",
        "",
        "## Parts",
        "",
        "| id | vertices | sha256 (of the vertices) |",
        "|---|---:|---|",
    ]
    lines += [f"| {p.id} | {len(p.vertices)} | `{p.sha256[:16]}…` |" for p in parts]
    lines += ["", "## Columns", "", "| column | type | unit | meaning (null) |", "|---|---|---|---|"]
    lines += [f"| `{n}` | {t} | {u or '–'} | {d} |" for n, t, u, d in COLUMNS]
    lines += [
        "",
        "## Reading it",
        "",
        "```python",
        "import cagesim.datasets",
        'table = cagesim.datasets.open("DIR").to_table()   # a pyarrow Dataset',
        "df = table.to_pandas()",
        "```",
        "",
        "## Versions",
        "",
        ", ".join(f"{k} {v}" for k, v in versions.items()),
        "",
    ]
    fd, tmp = tempfile.mkstemp(prefix=".README.md.", dir=folder)
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines))
    os.replace(tmp, folder / "README.md")
    return counts
