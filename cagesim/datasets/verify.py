"""``cagesim dataset --verify DIR``: re-derive a random sample of a dataset's rows and report mismatches.

For every sampled row, from the manifest and the row alone:

* the part: the manifest's vertices hash to the row's ``part_sha256``;
* the placement: the sampling design, seeded by ``(seed, part hash, k, row)``, draws the same robots;
* the verdict: :func:`cagesim.datasets.build.row_labels` (as the build: the clearance search first
  when measured, then :func:`analytic.free_robot_margin` or :func:`analytic.verify_cage` only if it
  needs a verdict) gives the same status, slices and path length; a verdict proved by the
  clearance search's straight escape alone (0 slices) has its path re-certified with
  :func:`analytic.path_clearance`;
* a capture: :func:`analytic.check_proof` accepts the proof (the row says ``proof_checked``);
* an escape: the widest escape path known (the clearance's, when measured, else the verdict's)
  is replayed in the physics harness (:meth:`cagesim.physics.AdversarialShaker.from_pose_path`
  under :func:`cagesim.physics.run_trial`) and must end ``escaped``. The physics simulates discs
  of at least its floor radius (0.02 D); a path that does not clear discs of that radius
  (:func:`analytic.path_clearance`) is not replayed and counted ``skipped``;
* the margin, the clearance and energy bounds: recomputed, equal to the stored ones within
  ``TOL.coincide · D`` (the labels are deterministic); a clearance ``lower`` is re-certified on
  its own escape path with :func:`analytic.path_clearance`, an ``upper`` by a capture proof
  re-checked with :func:`analytic.check_proof`.

The sample is drawn by ``numpy.random.default_rng(seed)`` over the rows in shard order.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from analytic import CageStatus, Polygon, check_proof, escape_energy, path_clearance
from analytic.cage import Part
from analytic.tolerance import TOL
from cagesim._version import __version__
from cagesim.datasets.build import DatasetSettings, _path_length, _vertices_hash, row_labels
from cagesim.datasets.sampling import place, row_rng
from cagesim.errors import UsageError
from cagesim.validation.backends import Backend, SerialBackend

__all__ = ["Mismatch", "VerifyReport", "verify_dataset", "verify_row"]


@dataclass(frozen=True)
class Mismatch:
    """One disagreement: the row (``part_id``, ``k``, ``row``), the ``check`` that failed, what the
    dataset says (``stored``) and what was re-derived (``derived``)."""

    part_id: str
    k: int
    row: int
    check: str
    stored: str
    derived: str


@dataclass(frozen=True)
class VerifyReport:
    """Result of :func:`verify_dataset`.

    Attributes
    ----------
    folder : Path
    rows : int
        Rows in the dataset.
    sampled : int
        Rows re-derived.
    checks : dict of str to int
        How many times each check ran (``placement``, ``verdict``, ``proof``, ``replay``, ``margin``, …).
    mismatches : tuple of Mismatch
    replays : dict of str to int
        Physics outcomes of the escape replays (``escaped``, ``caged``, ``invalid``, …).
    seconds : float
    code_versions : tuple of str
        ``code_version`` values of the sampled rows (a row made by another version may differ).
    """

    folder: Path
    rows: int
    sampled: int
    checks: dict[str, int] = field(default_factory=dict)
    mismatches: tuple[Mismatch, ...] = ()
    replays: dict[str, int] = field(default_factory=dict)
    seconds: float = 0.0
    code_versions: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        """No mismatch was found."""
        return not self.mismatches


def _same(a: float | None, b: float | None, scale: float) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= TOL.coincide * scale


def _fmt(v: Any) -> str:
    return "null" if v is None else (f"{v:.12g}" if isinstance(v, float) else str(v))


def _replay(polygon: Polygon, robots: np.ndarray, radius: float, path: np.ndarray, seed: int) -> str:
    """Physics outcome of following ``path`` with the adversarial controller, or ``skipped``.

    The physics simulates discs of at least its floor radius (:class:`cagesim.physics.PhysicsSettings`);
    when that is larger than ``radius``, the path is replayed only if it stays clear of the larger
    discs (:func:`analytic.path_clearance` at the physics radius ``> 0``): a path that squeezes
    through a gap narrower than the difference says nothing about the physics either way.
    """
    from cagesim.physics import AdversarialShaker, build_world, run_trial

    world = build_world(polygon, robots, radius)
    used = float(world.settings.radius)
    if used > radius and path_clearance(polygon, robots, used, path).value <= 0:
        return "skipped"
    shaker = AdversarialShaker.from_pose_path(path, world.robots)
    need = shaker.planned_duration(polygon, world.settings)
    return str(run_trial(world, shaker, seed, need).outcome.value)


def verify_row(vertices: np.ndarray, settings: DatasetSettings, part_key: int, stored: dict[str, Any], *, physics: bool = True) -> tuple[list[tuple[str, str, str]], list[str], str | None]:
    """Re-derive one row.

    Returns
    -------
    mismatches : list of (check, stored, derived)
    checks : list of str
        The checks that ran.
    replay : str or None
        Physics outcome of the escape replay (None when not replayed).
    """
    bad: list[tuple[str, str, str]] = []
    ran: list[str] = []
    P = Polygon.from_points(vertices)
    D = P.diameter
    r = float(stored["radius"])
    k, row = int(stored["k"]), int(stored["row"])
    robots = np.array([list(x) for x in stored["robots"]], float).reshape(-1, 2)
    ran.append("placement")
    drawn = place(P, k, settings.radius, settings.design, row_rng(settings.seed, part_key, k, row))
    if drawn.shape != robots.shape or not np.array_equal(drawn, robots):
        bad.append(("placement", str(robots.tolist()), str(drawn.tolist())))
    ran.append("verdict")
    lab = row_labels(Part(P, r), robots, settings)
    margin = lab.margin
    if lab.status.value != stored["verdict"] or int(lab.slices) != int(stored["slices"]):
        bad.append(("verdict", f"{stored['verdict']} ({stored['slices']} slices)", f"{lab.status.value} ({lab.slices} slices)"))
    if lab.status == CageStatus.CAPTURED:
        ran.append("proof")
        ok = bool(check_proof(P, robots, r, lab.proof))
        if not ok or stored["proof_checked"] is not True:
            bad.append(("proof", _fmt(stored["proof_checked"]), f"check_proof {ok}"))
    replay = None
    widest = lab.path
    if lab.status == CageStatus.ESCAPES and lab.path is not None:
        ran.append("path length")
        length = _path_length(lab.path)
        if not _same(stored["escape_path_length"], length, D):
            bad.append(("path length", _fmt(stored["escape_path_length"]), _fmt(length)))
        if int(lab.slices) == 0:
            # proved by the clearance search's path alone: re-certify it independently
            ran.append("escape path")
            pc = path_clearance(P, robots, r, lab.path)
            if not (pc.escaped and pc.value > 0):
                bad.append(("escape path", "escapes", f"path_clearance {pc.value:.12g}, escaped {pc.escaped}"))
    if "margin" in settings.measures:
        ran.append("margin")
        if not _same(stored["margin"], margin, D):
            bad.append(("margin", _fmt(stored["margin"]), _fmt(margin)))
    ec = lab.clearance
    if ec is not None:
        ran.append("clearance")
        lo, hi = (float(ec.lower) if math.isfinite(ec.lower) else None), (float(ec.upper) if math.isfinite(ec.upper) else None)
        if ec.status.value != stored["clearance_status"] or not _same(stored["clearance_lower"], lo, D) or not _same(stored["clearance_upper"], hi, D):
            bad.append(("clearance", f"{stored['clearance_status']} [{_fmt(stored['clearance_lower'])}, {_fmt(stored['clearance_upper'])}]", f"{ec.status.value} [{_fmt(lo)}, {_fmt(hi)}]"))
        if ec.path is not None and lo is not None:
            ran.append("clearance path")
            pc = path_clearance(P, robots, r, ec.path)
            if not (pc.escaped and pc.value >= lo - TOL.coincide * D):
                bad.append(("clearance path", f"lower {_fmt(lo)}", f"path_clearance {pc.value:.12g}, escaped {pc.escaped}"))
        if ec.upper_by == "proof" and ec.proof is not None:
            ran.append("clearance proof")
            ok = bool(check_proof(P, robots, ec.proof_radius, ec.proof, obstacles=ec.proof_obstacles))
            if not ok:
                bad.append(("clearance proof", f"upper {_fmt(hi)}", "check_proof False"))
        if ec.path is not None:
            widest = ec.path
    if physics and lab.status == CageStatus.ESCAPES and widest is not None:
        ran.append("replay")
        replay = _replay(P, robots, r, np.asarray(widest, float), row)
        if replay not in ("escaped", "skipped"):
            bad.append(("replay", "escapes", f"physics replay: {replay}"))
    if "energy" in settings.measures:
        ran.append("energy")
        en = escape_energy(P, robots, r, field=settings.field, tolerance=settings.tolerance)
        lo, hi = (float(en.lower) if math.isfinite(en.lower) else None), (float(en.upper) if math.isfinite(en.upper) else None)
        scale = max(en.scale, D)
        if en.status.value != stored["energy_status"] or not _same(stored["energy_lower"], lo, scale) or not _same(stored["energy_upper"], hi, scale):
            bad.append(("energy", f"{stored['energy_status']} [{_fmt(stored['energy_lower'])}, {_fmt(stored['energy_upper'])}]", f"{en.status.value} [{_fmt(lo)}, {_fmt(hi)}]"))
    return bad, ran, replay


def _verify_one(context: tuple[dict[str, Any], DatasetSettings, bool], stored: dict[str, Any]) -> tuple[dict[str, Any], list[tuple[str, str, str]], list[str], str | None]:
    parts, settings, physics = context
    entry = parts[stored["part_id"]]
    vertices = np.array(entry["vertices"], float)
    digest = _vertices_hash(vertices)
    if digest != stored["part_sha256"]:
        return stored, [("part hash", stored["part_sha256"][:16], digest[:16])], ["part hash"], None
    key = int(digest[:15], 16)
    bad, ran, replay = verify_row(vertices, settings, key, stored, physics=physics)
    return stored, bad, ["part hash", *ran], replay


def verify_dataset(
    folder: str | Path,
    *,
    sample: int = 20,
    seed: int = 0,
    physics: bool = True,
    backend: Backend | None = None,
    progress: Callable[[int, int, str], None] | None = None,
) -> VerifyReport:
    """Re-derive ``sample`` random rows of the dataset in ``folder`` (see the module docstring).

    Parameters
    ----------
    folder : path
    sample : int
        Rows to re-derive (all of them when the dataset has fewer).
    seed : int
        Seed of the sample.
    physics : bool
        Replay escape paths in the physics harness.
    backend : Backend, optional
        Where rows are re-derived (default in process).
    progress : callable, optional
        ``progress(done, total, info)`` after every row.

    Raises
    ------
    UsageError
        Not a dataset folder, or ``sample < 1``.
    """
    from cagesim.datasets.build import _pyarrow
    from cagesim.datasets.schema import arrow_schema

    if sample < 1:
        raise UsageError(f"--sample should be >= 1, got {sample}")
    root = Path(folder)
    if not (root / "dataset.json").is_file() or not (root / "shards").is_dir():
        raise UsageError(f"{folder}: not a dataset folder (no dataset.json and shards/)")
    _pyarrow()
    import pyarrow.dataset as ds

    table = ds.dataset(root / "shards", format="parquet", schema=arrow_schema()).to_table()
    manifest = json.loads((root / "dataset.json").read_text(encoding="utf-8"))
    s = dict(manifest["settings"])
    s["robots"] = tuple(s["robots"])
    s["measures"] = tuple(s["measures"])
    if "field" in s:
        s["field"] = tuple(s["field"])
    settings = DatasetSettings(**s)
    parts = {p["id"]: p for p in manifest["parts"]}
    n = table.num_rows
    rng = np.random.default_rng(seed)
    pick = np.sort(rng.choice(n, size=min(sample, n), replace=False)) if n else np.zeros(0, int)
    rows = table.take(pick).to_pylist() if n else []
    t0 = time.perf_counter()
    checks: dict[str, int] = {}
    replays: dict[str, int] = {}
    mismatches: list[Mismatch] = []
    own = backend is None
    runner = backend or SerialBackend()
    done = 0
    try:
        for stored, bad, ran, replay in runner.imap(_verify_one, (parts, settings, physics), rows, batch_size=1):
            for c in ran:
                checks[c] = checks.get(c, 0) + 1
            if replay is not None:
                replays[replay] = replays.get(replay, 0) + 1
            mismatches += [Mismatch(stored["part_id"], int(stored["k"]), int(stored["row"]), c, a, b) for c, a, b in bad]
            done += 1
            if progress:
                progress(done, len(rows), f"{len(mismatches)} mismatch(es)")
    finally:
        if own:
            runner.close()
    versions = tuple(sorted({str(r["code_version"]) for r in rows} | set()))
    return VerifyReport(root, n, len(rows), checks, tuple(mismatches), replays, time.perf_counter() - t0, versions or (__version__,))
