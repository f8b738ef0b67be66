"""Build a labelled caging dataset: parts × placements → Parquet shards, a manifest and a card.

Layout of a dataset folder::

    DIR/dataset.json            settings, parts (id, hash, vertices), shard list: what --resume checks
    DIR/shards/*.parquet        the rows (schema: :mod:`cagesim.datasets.schema`), one file per shard
    DIR/timing/*.parquet        CPU seconds per row, one file per shard (kept apart: timings differ from
                                run to run, the shards do not)
    DIR/README.md               the dataset card

A shard is ``shard_rows`` consecutive placements of one part with one robot count. Workers (in
process, a local pool or Ray: :mod:`cagesim.validation.backends`) compute rows; the driver alone
writes files, each to a temporary name then renamed, so a shard on disk is complete or absent.
Every row is seeded by ``(seed, part hash, k, row)``: the same bytes whatever the backend, the
number of workers or an interruption followed by ``resume``.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from analytic import CageStatus, Polygon, check_proof, escape_clearance, escape_energy, free_robot_margin, path_clearance, verify_cage
from analytic.cage import Part
from cagesim._version import __version__
from cagesim.datasets.sampling import DESIGNS, place, row_rng
from cagesim.datasets.schema import COLUMNS, SCHEMA_VERSION, arrow_schema
from cagesim.errors import ResumeError, UsageError
from cagesim.validation.backends import Backend, SerialBackend

__all__ = ["MEASURES", "DatasetSettings", "DatasetPart", "DatasetSummary", "load_parts", "shard_plan", "build_dataset", "label_row"]

#: Measures a dataset can carry (the verdict always). Each costs more than the one before: the
#: verdict one :func:`analytic.verify_cage` run, the margin a bisection of them, the clearance a
#: search over grown radii (:func:`analytic.escape_clearance`), the energy a bottleneck search
#: (:func:`analytic.escape_energy`). Only the measures asked for are computed.
MEASURES = ("verdict", "margin", "clearance", "energy")

Progress = Callable[[int, int, str], None]

#: Shards in flight per worker of a pool or Ray backend while a dataset is built.
IN_FLIGHT = 16


def _pyarrow() -> Any:
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        raise UsageError("datasets need the optional package pyarrow: pip install 'cagesim[dataset]'") from None
    return pyarrow


@dataclass(frozen=True)
class DatasetSettings:
    """What a dataset is made of (recorded in ``dataset.json``; ``resume`` requires the same).

    Attributes
    ----------
    robots : tuple of int
        Robot counts ``k``; every part gets ``per_part`` placements for each.
    per_part : int
    measures : tuple of str
        Subset of :data:`MEASURES` (``verdict`` always included).
    radius : float
        Robot radius, part units.
    design : str
        Placement design (:data:`cagesim.datasets.sampling.DESIGNS`).
    seed : int
    shard_rows : int
        Placements per shard.
    tolerance : float
        ``verify_cage`` tolerance (fraction of D); also the target gap of the clearance bounds
        (fraction of D) and of the energy bounds (fraction of ``g · D``).
    field : (float, float)
        The constant field (acceleration) of the ``energy`` measure, e.g. ``(0, -1)``.
    """

    robots: tuple[int, ...] = (3, 4)
    per_part: int = 100
    measures: tuple[str, ...] = ("verdict", "margin")
    radius: float = 0.0
    design: str = "around"
    seed: int = 0
    shard_rows: int = 50
    tolerance: float = 0.01
    field: tuple[float, float] = (0.0, -1.0)

    def __post_init__(self) -> None:
        if not self.robots or any(isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= 16 for k in self.robots):
            raise UsageError(f"--robots should be robot counts between 1 and 16, got {self.robots}")
        if self.per_part < 1:
            raise UsageError(f"--per-part should be >= 1, got {self.per_part}")
        bad = [m for m in self.measures if m not in MEASURES]
        if bad:
            raise UsageError(f"--measures: {', '.join(bad)} not available (available: {', '.join(MEASURES)})")
        if not (math.isfinite(self.radius) and self.radius >= 0):
            raise UsageError(f"--radius should be a number >= 0, got {self.radius}")
        if self.design not in DESIGNS:
            raise UsageError(f"--design should be one of {', '.join(DESIGNS)}, got {self.design!r}")
        if self.shard_rows < 1:
            raise UsageError(f"--shard-rows should be >= 1, got {self.shard_rows}")
        if not (0 < self.tolerance < 1):
            raise UsageError(f"--tolerance should be in (0, 1), got {self.tolerance}")
        f = tuple(self.field)
        if len(f) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in f):
            raise UsageError(f"--field should be two finite numbers X,Y, got {self.field}")
        object.__setattr__(self, "field", (float(f[0]), float(f[1])))


@dataclass(frozen=True)
class DatasetPart:
    """A part of a dataset: ``id`` (file stem), ``sha256`` of its vertices, ``vertices`` (n, 2) CCW."""

    id: str
    sha256: str
    vertices: tuple[tuple[float, float], ...]

    @property
    def key(self) -> int:
        """The part's seed key (from its hash: independent of the order of the parts)."""
        return int(self.sha256[:15], 16)


@dataclass(frozen=True)
class DatasetSummary:
    """What :func:`build_dataset` did: ``rows`` and ``shards`` in the dataset, ``written`` now,
    ``skipped`` (already there: ``resume``), ``seconds`` of this run, ``counts`` per (k, verdict),
    ``work``: where and when each shard written now was labelled (:class:`ShardWork`)."""

    out: Path
    rows: int
    shards: int
    written: int
    skipped: int
    seconds: float
    counts: dict[str, int] = field(default_factory=dict)
    work: tuple[ShardWork, ...] = ()

    def workers(self) -> dict[int, tuple[int, float, float]]:
        """Per labelling process (pid): shards labelled, wall seconds busy on them and CPU seconds, this run."""
        out: dict[int, tuple[int, float, float]] = {}
        for w in self.work:
            n, busy, cpu = out.get(w.pid, (0, 0.0, 0.0))
            out[w.pid] = (n + 1, busy + (w.end - w.start), cpu + w.cpu)
        return out


def _vertices_hash(vertices: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(vertices, dtype="<f8").tobytes()).hexdigest()


def load_parts(paths: Sequence[str | Path]) -> list[DatasetPart]:
    """Polygon / scenario TOML files, or drawings and masks :func:`cagesim.importers.import_part` reads."""
    from cagesim.importers import FORMATS, import_part
    from cagesim.scenario import load_polygon

    drawing = {s for suffixes, _ in FORMATS.values() for s in suffixes}
    parts = []
    for p in paths:
        path = Path(p)
        P = import_part(path).polygon if path.suffix.lower() in drawing else load_polygon(path)
        parts.append(DatasetPart(path.stem, _vertices_hash(P.vertices), tuple((float(x), float(y)) for x, y in P.vertices)))
    ids = [p.id for p in parts]
    if len(set(ids)) != len(ids):
        raise UsageError(f"two parts have the same name (file stem): {sorted({i for i in ids if ids.count(i) > 1})}")
    return parts


@dataclass(frozen=True)
class ShardTask:
    """One shard: ``rows`` placements of part ``part`` (index) with ``k`` robots from row ``first``."""

    part: int
    k: int
    first: int
    rows: int

    @property
    def name(self) -> str:
        return f"part{self.part:04d}-k{self.k:02d}-row{self.first:07d}.parquet"


def shard_plan(settings: DatasetSettings, parts: Sequence[DatasetPart]) -> list[ShardTask]:
    """Every shard of the dataset (the manifest's order; :func:`build_dataset` computes those with more robots first)."""
    out = []
    for i in range(len(parts)):
        for k in settings.robots:
            for first in range(0, settings.per_part, settings.shard_rows):
                out.append(ShardTask(i, k, first, min(settings.shard_rows, settings.per_part - first)))
    return out


def _path_length(path: np.ndarray | None) -> float | None:
    if path is None or len(path) < 2:
        return None
    d = np.diff(np.asarray(path, float)[:, :2], axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


@dataclass(frozen=True, eq=False)
class RowLabels:
    """The labels of one placement, before they become a row (:func:`row_labels`).

    ``status`` the verdict; ``slices`` and ``evaluations`` of the verifier runs behind the verdict
    and the margin (0 when a certified escape path of the clearance search proved it with no verifier run); ``proof`` a
    capture proof at the radius (None otherwise); ``path`` the escape path proving ``escapes``
    (the verifier's, else the clearance search's); ``margin`` (None unless measured); ``clearance``
    (None unless measured)."""

    status: CageStatus
    slices: int
    evaluations: int
    proof: Any
    path: np.ndarray | None
    margin: float | None
    clearance: Any


def _path_margin(P: Polygon, robots: np.ndarray, radius: float, path: np.ndarray, free: int = -1) -> float:
    """How far robot ``free`` can move and ``path`` still escapes: its certified clearance from that
    robot along the path and the final pose's (certified) hull gap, the smaller (0 if not positive)."""
    i = int(free) % len(robots)
    poses = np.asarray(path, dtype=float)
    own = path_clearance(P, robots[i : i + 1], radius, poses, tail=False).value
    hull = path_clearance(P, robots, radius, poses[-1:]).value  # the last pose's clearance and hull gap (the tail)
    m = min(own, hull)
    return float(m) if math.isfinite(m) and m > 0 else 0.0


def row_labels(shared: Part, robots: np.ndarray, settings: DatasetSettings) -> RowLabels:
    """The labels of one placement (deterministic: the build and ``--verify`` both call this).

    * Without ``clearance``: the verdict of :func:`analytic.free_robot_margin` (with ``margin``)
      or :func:`analytic.verify_cage`.
    * With ``clearance``: :func:`analytic.escape_clearance` runs first and is handed that verdict
      as a function, called only when the search needs a verdict. When its exact straight-translation
      screen certifies an escape path, no verifier runs: the verdict is ``escapes`` (``slices`` 0),
      proved by that path, and the margin is the path's (:func:`_path_margin`: the free robot's
      certified clearance along it and the final hull gap). Otherwise the verdict is the one the
      search was handed (its proof or path shared, not recomputed), and an ``escapes`` margin is the
      larger of the verdict's and the clearance path's (each a certified lower bound).
    """
    r = settings.radius
    want_margin = "margin" in settings.measures
    box: dict[str, Any] = {}

    def verdict() -> Any:
        if want_margin:
            fm = free_robot_margin(shared, robots, r, tolerance=settings.tolerance)
            box["margin"], box["verdict"], box["evaluations"] = float(fm.margin), fm.verdict, int(fm.evaluations)
        else:
            v = verify_cage(shared, robots, r, tolerance=settings.tolerance)
            box["verdict"], box["evaluations"] = v, int(v.evaluations)
        return box["verdict"]

    ec = None
    if "clearance" in settings.measures:
        ec = escape_clearance(shared, robots, r, tolerance=settings.tolerance, verdict=verdict)
        if "verdict" not in box:
            # a certified straight escape (and its widening) closed the search with no verdict
            assert ec.path is not None
            path = np.asarray(ec.path, dtype=float)
            margin = _path_margin(shared.polygon, robots, r, path) if want_margin else None
            return RowLabels(CageStatus.ESCAPES, 0, 0, None, path, margin, ec)
    else:
        verdict()
    v = box["verdict"]
    margin = box.get("margin")
    if want_margin and v.status == CageStatus.ESCAPES and ec is not None and ec.path is not None:
        margin = max(float(box["margin"]), _path_margin(shared.polygon, robots, r, np.asarray(ec.path, dtype=float)))
    return RowLabels(v.status, int(v.slices), box["evaluations"], v.proof, v.path, margin, ec)


def label_row(part: DatasetPart, polygon: Polygon | Part, k: int, row: int, settings: DatasetSettings) -> tuple[dict[str, Any], float]:
    """One row of the dataset and the CPU seconds (of the labelling process) it took to label it.

    The placement is drawn from the row's own random stream; the labels come from
    :func:`row_labels` (the clearance search first when ``clearance`` is measured, sharing the
    verdict with the margin); a capture proof is re-checked with :func:`analytic.check_proof`;
    ``energy`` runs :func:`analytic.escape_energy` when asked for.

    ``polygon`` may be an :class:`analytic.cage.Part` of the part with radius ``settings.radius``
    (see :func:`shared_part`): the rows of one part then share its cached slice shapes (the
    labels are the same, only faster).
    """
    shared = polygon if isinstance(polygon, Part) else Part(polygon, settings.radius)
    P = shared.polygon
    robots = place(P, k, settings.radius, settings.design, row_rng(settings.seed, part.key, k, row))
    t0 = time.process_time()
    lab = row_labels(shared, robots, settings)
    checked = bool(check_proof(shared, robots, settings.radius, lab.proof)) if lab.status == CageStatus.CAPTURED else None
    values = {
        "part_id": part.id,
        "part_sha256": part.sha256,
        "k": k,
        "row": row,
        "design": settings.design,
        "radius": settings.radius,
        "robots": robots.tolist(),
        "verdict": lab.status.value,
        "slices": lab.slices,
        "evaluations": lab.evaluations,
        "proof_checked": checked,
        "escape_path_length": _path_length(lab.path) if lab.status == CageStatus.ESCAPES else None,
        "margin": lab.margin,
        "clearance_status": None,
        "clearance_lower": None,
        "clearance_upper": None,
        "energy_status": None,
        "energy_lower": None,
        "energy_upper": None,
        "field": None,
        "code_version": __version__,
    }
    ec = lab.clearance
    if ec is not None:
        values.update(clearance_status=ec.status.value, clearance_lower=_finite(ec.lower), clearance_upper=_finite(ec.upper))
    if "energy" in settings.measures:
        en = escape_energy(P, robots, settings.radius, field=settings.field, tolerance=settings.tolerance)
        values.update(energy_status=en.status.value, energy_lower=_finite(en.lower), energy_upper=_finite(en.upper), field=list(settings.field))
    return values, time.process_time() - t0


#: Parts kept by a labelling process (most recent last): the shards of one part that reach the same
#: worker reuse its :class:`analytic.cage.Part` and the slice shapes it caches.
_SHARED_PARTS: dict[tuple[str, float], Part] = {}
SHARED_PARTS_KEPT = 4


def shared_part(part: DatasetPart, radius: float) -> Part:
    """The :class:`analytic.cage.Part` of ``part`` and ``radius`` this process labels with (one per part and
    radius, the last :data:`SHARED_PARTS_KEPT` kept)."""
    key = (part.sha256, float(radius))
    got = _SHARED_PARTS.pop(key, None)
    if got is None:
        got = Part(Polygon.from_points(np.array(part.vertices)), radius)
    _SHARED_PARTS[key] = got
    while len(_SHARED_PARTS) > SHARED_PARTS_KEPT:
        del _SHARED_PARTS[next(iter(_SHARED_PARTS))]
    return got


@dataclass(frozen=True)
class ShardWork:
    """Where and when a shard was labelled: the worker's ``pid``, wall-clock ``start`` and ``end``
    (``time.time``, seconds) and the process CPU seconds spent on the shard (``cpu``)."""

    pid: int
    start: float
    end: float
    cpu: float


def _label_shard(context: tuple[list[DatasetPart], DatasetSettings], task: ShardTask) -> tuple[ShardTask, list[dict[str, Any]], list[float], ShardWork]:
    """Worker: the rows of one shard (and their seconds, and where it ran)."""
    w0, c0 = time.time(), time.process_time()
    parts, settings = context
    part = parts[task.part]
    shared = shared_part(part, settings.radius)
    rows, seconds = [], []
    for row in range(task.first, task.first + task.rows):
        values, s = label_row(part, shared, task.k, row, settings)
        rows.append(values)
        seconds.append(s)
    return task, rows, seconds, ShardWork(os.getpid(), w0, time.time(), time.process_time() - c0)


def _write_atomic(table: Any, target: Path) -> None:
    pa = _pyarrow()
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    try:
        pa.parquet.write_table(table, tmp)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _shard_ok(path: Path, rows: int) -> bool:
    pa = _pyarrow()
    try:
        meta = pa.parquet.read_metadata(path)
    except Exception:  # noqa: BLE001 - any unreadable file is simply rewritten
        return False
    return bool(meta.num_rows == rows)


def _manifest(settings: DatasetSettings, parts: Sequence[DatasetPart], plan: Sequence[ShardTask]) -> dict[str, Any]:
    return {
        "schema_version": SCHEMA_VERSION,
        "settings": asdict(settings),
        "parts": [{"id": p.id, "sha256": p.sha256, "vertices": [list(v) for v in p.vertices]} for p in parts],
        "shards": [t.name for t in plan],
    }


def build_dataset(
    parts: Sequence[DatasetPart],
    settings: DatasetSettings,
    out: str | Path,
    *,
    backend: Backend | None = None,
    resume: bool = False,
    progress: Progress | None = None,
    command: str = "",
) -> DatasetSummary:
    """Label ``settings.per_part`` placements per part and robot count and write the dataset to ``out``.

    Parameters
    ----------
    parts : sequence of DatasetPart
        From :func:`load_parts`.
    settings : DatasetSettings
    out : path
        The dataset folder (created).
    backend : Backend, optional
        Where rows are computed (default in process).
    resume : bool
        Continue a dataset in ``out``: complete shards are kept, the others are computed. Without
        it, ``out`` must hold no dataset.
    progress : callable, optional
        ``progress(done_rows, total_rows, info)`` after every shard written.
    command : str
        The command line, recorded in the card.

    Raises
    ------
    ResumeError
        ``out`` holds a dataset and ``resume`` is false, or it holds a different one.
    """
    pa = _pyarrow()
    folder = Path(out)
    plan = shard_plan(settings, parts)
    manifest = _manifest(settings, parts, plan)
    manifest_path = folder / "dataset.json"
    if manifest_path.exists():
        if not resume:
            raise ResumeError(folder, "it already holds a dataset (use --resume to continue it, or a new folder)")
        old = json.loads(manifest_path.read_text(encoding="utf-8"))
        new = json.loads(json.dumps(manifest))  # tuples as JSON lists, as read back
        for key in ("schema_version", "settings", "parts"):
            if old.get(key) != new[key]:
                raise ResumeError(folder, f"it holds a different dataset: its {key} differ from this command's")
    elif resume and (folder / "shards").exists():
        raise ResumeError(folder, "no dataset.json: not a dataset folder")
    folder.mkdir(parents=True, exist_ok=True)
    if not manifest_path.exists():
        fd, tmp = tempfile.mkstemp(prefix=".dataset.json.", dir=folder)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(manifest, fh, indent=1)
        os.replace(tmp, manifest_path)
    todo = [t for t in plan if not _shard_ok(folder / "shards" / t.name, t.rows)]
    # longest first: more robots cost more (about 2.5x from k = 3 to 4 with clearance), so the
    # cheaper shards come last and the tail of a parallel run is short (files and bytes do not depend on it)
    todo.sort(key=lambda t: -t.k)
    total = sum(t.rows for t in plan)
    done = total - sum(t.rows for t in todo)
    schema = arrow_schema()
    t0 = time.perf_counter()
    labelled = 0
    own = backend is None
    backend = backend or SerialBackend()
    work: list[ShardWork] = []
    # results come back in task order: keep many shards in flight, so one slow shard at the head
    # of that order does not leave the other workers idle (their results wait in the driver)
    window = getattr(backend, "window", None)
    if isinstance(window, int):
        backend.window = max(window, IN_FLIGHT * backend.workers)  # type: ignore[attr-defined]
    try:
        if progress:
            progress(done, total, "")
        for task, rows, seconds, where in backend.imap(_label_shard, (list(parts), settings), todo, batch_size=1):
            work.append(where)
            table = pa.Table.from_pylist(rows, schema=schema)
            _write_atomic(table, folder / "shards" / task.name)
            timing = pa.table({"row": pa.array([r["row"] for r in rows], pa.int32()), "cpu_seconds": pa.array(seconds, pa.float64())})
            _write_atomic(timing, folder / "timing" / task.name)
            done += task.rows
            labelled += task.rows
            if progress:
                rate = labelled / max(time.perf_counter() - t0, 1e-9)
                progress(done, total, f"{rate:.2f} rows/s")
    finally:
        if isinstance(window, int):
            backend.window = window  # type: ignore[attr-defined]
        if own:
            backend.close()
    seconds = time.perf_counter() - t0
    from cagesim.datasets.card import write_card

    counts = write_card(folder, settings, parts, command=command, versions=_versions())
    return DatasetSummary(folder, total, len(plan), len(todo), len(plan) - len(todo), seconds, counts, tuple(work))


def _versions() -> dict[str, str]:
    import numpy
    import pyarrow
    import shapely

    return {"cagesim": __version__, "python": platform.python_version(), "numpy": numpy.__version__, "shapely": shapely.__version__, "pyarrow": pyarrow.__version__}


def column_docs() -> list[tuple[str, str, str, str]]:
    """The declared columns (name, type, unit, description), for the card."""
    return list(COLUMNS)
