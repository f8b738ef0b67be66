"""The dataset card ``DIR/README.md``: counts, label distributions (tables and pictures), the
command, versions, the sampling design, the parts and the columns.

The pictures are PNG files in ``DIR/card/`` (matplotlib, Agg backend), each written to a temporary
name and renamed, referenced from the card by relative links.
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


def _clearance_note(settings: Any) -> list[str]:
    """The card's statement of the clearance labels' tolerance (when clearance is measured)."""
    if "clearance" not in settings.measures:
        return []
    from analytic.cage.clearance import DEFAULT_TOLERANCE

    t = float(settings.tolerance)
    if t > DEFAULT_TOLERANCE:
        how = f"coarser than `escape_clearance`'s own default of {DEFAULT_TOLERANCE:.1%} of D"
    elif t < DEFAULT_TOLERANCE:
        how = f"finer than `escape_clearance`'s own default of {DEFAULT_TOLERANCE:.1%} of D"
    else:
        how = "`escape_clearance`'s own default"
    return [
        "",
        f"Clearance labels: `escape_clearance(..., tolerance={t:g})`, target gap `clearance_upper − clearance_lower` ≤ {t:.2%} of D "
        f"({how}). Both bounds are certified whatever the gap: `clearance_lower` by a checked escape path, "
        "`clearance_upper` by a capture proof or the start clearance. A placement whose start is the narrowest point "
        "(e.g. the part's hull apart from the robots') gets lower ≈ upper = the start clearance from a straight translation.",
    ]


def _quantiles(values: np.ndarray) -> str:
    if len(values) == 0:
        return "–"
    q = np.quantile(values, [0.0, 0.25, 0.5, 0.75, 1.0])
    return " / ".join(f"{v:.4g}" for v in q)


def _floats(table: Any, name: str) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in table.column(name).to_pylist()], float)


def _save(fig: Any, target: Path) -> str:
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".png", dir=target.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=100, metadata={"Software": None})
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return f"card/{target.name}"


def _histogram(ax: Any, groups: dict[str, np.ndarray], xlabel: str, *, log: bool = False) -> None:
    data = {name: v[np.isfinite(v)] for name, v in groups.items()}
    data = {name: v for name, v in data.items() if len(v)}
    if not data:
        ax.text(0.5, 0.5, "no values", ha="center", va="center", transform=ax.transAxes)
    else:
        every = np.concatenate(list(data.values()))
        lo, hi = float(every.min()), float(every.max())
        bins = np.linspace(lo, hi if hi > lo else lo + 1.0, 31)
        for name, v in data.items():
            ax.hist(v, bins=bins, alpha=0.6, label=f"{name} ({len(v)})", color=COLOURS.get(name))
        ax.legend(fontsize=8)
        if log:
            ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("rows")


#: Colours of the verdicts and statuses in the pictures.
COLOURS = {"captured": "tab:blue", "escapes": "tab:orange", "undecided": "tab:gray", "caged": "tab:blue", "narrow": "tab:green", "bounded": "tab:orange"}


def _pictures(folder: Path, k: np.ndarray, verdict: np.ndarray, table: Any, seconds: np.ndarray, measures: Sequence[str]) -> list[tuple[str, str]]:
    """Write the card's PNGs; returns ``(caption, relative path)`` for each."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out: list[tuple[str, str]] = []
    ks = sorted(set(k.tolist()))
    fig, ax = plt.subplots(figsize=(5, 3.2))
    bottom = np.zeros(len(ks))
    for s in ("captured", "escapes", "undecided"):
        n = np.array([np.sum((k == kk) & (verdict == s)) for kk in ks], float)
        ax.bar([str(kk) for kk in ks], n, bottom=bottom, label=s, color=COLOURS[s])
        bottom += n
    ax.set_xlabel("robots k")
    ax.set_ylabel("rows")
    ax.legend(fontsize=8)
    ax.set_title("verdicts")
    fig.tight_layout()
    out.append(("Verdicts per robot count", _save(fig, folder / "card" / "verdicts.png")))
    plt.close(fig)
    panels: list[tuple[str, dict[str, np.ndarray], str]] = [
        ("escape path length", {"escapes": _floats(table, "escape_path_length")}, "length of the reference point's escape path (part units)"),
    ]
    if "margin" in measures:
        m = _floats(table, "margin")
        panels.append(("margin", {s: m[verdict == s] for s in ("captured", "escapes")}, "certified margin of the last robot (part units)"))
    if "clearance" in measures:
        status = np.asarray(table.column("clearance_status").to_pylist(), dtype=object)
        lo = _floats(table, "clearance_lower")
        panels.append(("escape clearance", {s: lo[status == s] for s in ("escapes", "undecided")}, "certified lower bound on the escape clearance (part units)"))
    if "energy" in measures:
        status = np.asarray(table.column("energy_status").to_pylist(), dtype=object)
        up = _floats(table, "energy_upper")
        panels.append(("escape energy", {s: up[status == s] for s in ("bounded", "gap")}, "upper bound on the escape energy (per unit mass)"))
    panels.append(("labelling time", {"all rows": seconds}, "CPU seconds per row"))
    for title, groups, xlabel in panels:
        fig, ax = plt.subplots(figsize=(5, 3.2))
        _histogram(ax, groups, xlabel, log=title == "labelling time")
        ax.set_title(title)
        fig.tight_layout()
        out.append((title[0].upper() + title[1:], _save(fig, folder / "card" / (title.replace(" ", "_") + ".png"))))
        plt.close(fig)
    return out


def write_card(folder: Path, settings: Any, parts: Sequence[Any], *, command: str, versions: dict[str, str]) -> dict[str, int]:
    """Write ``folder/README.md`` (and its pictures ``folder/card/*.png``) from the shards on disk.

    Returns
    -------
    dict of str to int
        Row counts per ``"k/verdict"``.
    """
    import pyarrow.dataset as ds

    from cagesim.datasets.schema import arrow_schema

    table = ds.dataset(folder / "shards", format="parquet", schema=arrow_schema()).to_table()
    timing = ds.dataset(folder / "timing", format="parquet").to_table(columns=["cpu_seconds"])
    measures = tuple(settings.measures)
    k = np.asarray(table.column("k").to_numpy(zero_copy_only=False))
    verdict = np.asarray(table.column("verdict").to_pylist(), dtype=object)
    margin = _floats(table, "margin")
    length = _floats(table, "escape_path_length")
    checked = table.column("proof_checked").to_pylist()
    per_row = np.asarray(timing.column("cpu_seconds").to_numpy(), float)
    seconds = float(np.sum(per_row))
    counts: dict[str, int] = {}
    measured = ["verdicts (`analytic.verify_cage`: capture proofs re-checked by `check_proof`, escape paths"
                + ("; with the clearance, an escape proved by a certified path of its search alone has 0 slices" if "clearance" in measures else "") + ")"]
    if "margin" in measures:
        measured.append("certified margins of the last robot (`analytic.free_robot_margin`)")
    if "clearance" in measures:
        measured.append("certified bounds on the escape clearance (`analytic.escape_clearance`)")
    if "energy" in measures:
        measured.append(f"certified bounds on the escape energy under the field {tuple(settings.field)} (`analytic.escape_energy`)")
    lines = [
        "# Caging dataset",
        "",
        f"{table.num_rows} placements of {len(parts)} part(s), labelled by `cagesim` {versions.get('cagesim', '?')} with "
        + ", ".join(measured[:-1]) + (" and " if len(measured) > 1 else "") + measured[-1] + ".",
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
    for name in ("clearance", "energy"):
        if name in measures:
            status = table.column(f"{name}_status").to_pylist()
            tally = {s: status.count(s) for s in sorted(set(status), key=str)}
            lines += ["", f"{name} status: " + ", ".join(f"{s} {n}" for s, n in tally.items())]
    lines += [
        "",
        "## Label distributions (min / 25 % / median / 75 % / max)",
        "",
        "| label | captured | escapes |",
        "|---|---|---|",
        f"| escape path length (part units) | – | {_quantiles(length[~np.isnan(length)])} |",
    ]
    if "margin" in measures:
        lines.append(
            f"| margin (part units) | {_quantiles(margin[(verdict == 'captured') & ~np.isnan(margin)])} | "
            f"{_quantiles(margin[(verdict == 'escapes') & ~np.isnan(margin)])} |"
        )
    if "clearance" in measures:
        lo, hi = _floats(table, "clearance_lower"), _floats(table, "clearance_upper")
        esc = verdict == "escapes"
        lines.append(f"| clearance lower bound (part units) | – (caged) | {_quantiles(lo[esc & ~np.isnan(lo)])} |")
        lines.append(f"| clearance upper bound (part units) | – (caged) | {_quantiles(hi[esc & ~np.isnan(hi)])} |")
    if "energy" in measures:
        elo, ehi = _floats(table, "energy_lower"), _floats(table, "energy_upper")
        esc = verdict == "escapes"
        lines.append(f"| energy lower bound (per unit mass) | ∞ (caged) | {_quantiles(elo[esc & ~np.isnan(elo)])} |")
        lines.append(f"| energy upper bound (per unit mass) | ∞ (caged) | {_quantiles(ehi[esc & ~np.isnan(ehi)])} |")
    lines += [
        "",
        f"Labelling time: {seconds:.1f} CPU-seconds in all, {table.num_rows / max(seconds, 1e-9):.2f} rows per CPU-second, "
        f"median {float(np.median(per_row)) if len(per_row) else 0.0:.3g} CPU-s per row "
        "(per-row CPU seconds of the labelling process are in `timing/`, apart from the shards so that the shards are byte-identical between runs).",
        "",
        "## Pictures",
        "",
    ]
    for caption, rel in _pictures(folder, k, verdict, table, per_row, measures):
        lines += [f"![{caption}]({rel})", ""]
    lines += [
        "## Sampling design",
        "",
        f"`{settings.design}`: {DESIGN_TEXT[settings.design]}. Robot counts k = {', '.join(map(str, settings.robots))}, "
        f"{settings.per_part} placements per part and k, radius r = {settings.radius:g}, seed {settings.seed}; a placement is seeded "
        "by (seed, part hash, k, row) alone. Verifier tolerance "
        f"{settings.tolerance:g} D (also the target gap of the clearance bounds, in D, and of the energy bounds, in g · D).",
        *_clearance_note(settings),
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
        'data = cagesim.datasets.open("DIR")   # a pyarrow Dataset',
        "df = data.to_table().to_pandas()",
        '# polars: polars.read_parquet("DIR/shards/*.parquet")',
        '# Hugging Face: datasets.load_dataset("parquet", data_files="DIR/shards/*.parquet")',
        "```",
        "",
        "Check a sample of it: `cagesim dataset --verify DIR --sample 20`.",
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
