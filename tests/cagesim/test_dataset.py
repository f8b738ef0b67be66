"""cagesim.datasets and ``cagesim dataset``: schema, determinism (serial = pool), atomic shards, resume, card, loader."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest

import cagesim.datasets as cds
from analytic import CageStatus, Polygon, check_proof, verify_cage
from cagesim.cli.main import main
from cagesim.cli.paths import SCENARIOS
from cagesim.datasets import DatasetSettings, build_dataset, load_parts
from cagesim.datasets.build import _label_shard, shard_plan
from cagesim.errors import ResumeError, UsageError
from cagesim.validation.backends import PoolBackend
from tests.common import L_SHAPE
from tests.fixtures.make_fixtures import svg_polygon_path, write_svg

NINEGON = SCENARIOS / "ninegon.toml"


@pytest.fixture(scope="module")
def parts(tmp_path_factory):
    folder = tmp_path_factory.mktemp("parts")
    ell = write_svg(folder / "ell.svg", [svg_polygon_path(L_SHAPE)])
    return load_parts([NINEGON, ell])


SETTINGS = DatasetSettings(robots=(3, 4), per_part=4, shard_rows=3, design="near-contact", seed=5)
FAST = DatasetSettings(robots=(3, 4), per_part=4, shard_rows=3, design="near-contact", seed=5, measures=("verdict",))


def _shard_bytes(folder):
    return {p.name: p.read_bytes() for p in sorted((folder / "shards").glob("*.parquet"))}


def test_rows_are_labelled_and_the_schema_is_declared(tmp_path, parts):
    summary = build_dataset(parts, SETTINGS, tmp_path / "d")
    assert summary.rows == 2 * 2 * 4 and summary.shards == 2 * 2 * 2 and summary.written == 8
    data = cds.open(tmp_path / "d")
    assert data.schema.names == [c[0] for c in cds.COLUMNS]
    df = data.to_table().to_pandas()
    assert len(df) == 16 and set(df["k"]) == {3, 4} and set(df["part_id"]) == {"ninegon", "ell"}
    assert set(df["verdict"]) <= {"captured", "escapes", "undecided"}
    for _, r in df.iterrows():  # every label re-derived from the row alone
        P = np.array(next(p.vertices for p in parts if p.id == r["part_id"]))
        robots = np.array([list(x) for x in r["robots"]])
        assert robots.shape == (r["k"], 2)
        v = verify_cage(P, robots, r["radius"], tolerance=SETTINGS.tolerance)
        assert v.status.value == r["verdict"]
        if v.status == CageStatus.CAPTURED:
            assert r["proof_checked"] and bool(check_proof(P, robots, r["radius"], v.proof))
        else:
            assert r["proof_checked"] is None
        assert (r["escape_path_length"] is not None and r["escape_path_length"] > 0) == (v.status == CageStatus.ESCAPES)
        assert r["margin"] >= 0
    card = (tmp_path / "d" / "README.md").read_text()
    for words in ("## Counts", "## Sampling design", "near-contact", "## Columns", "pyarrow", "rows per CPU-second"):
        assert words in card


def test_serial_and_pool_write_the_same_bytes(tmp_path, parts):
    build_dataset(parts, SETTINGS, tmp_path / "serial")
    with PoolBackend(2) as pool:
        summary = build_dataset(parts, SETTINGS, tmp_path / "pool", backend=pool)
        assert pool.window == 4  # raised while the dataset was built (shards in flight), restored after
    a, b = _shard_bytes(tmp_path / "serial"), _shard_bytes(tmp_path / "pool")
    assert a.keys() == b.keys() and len(a) == 8 and a == b
    # where each shard ran: one record per shard written, from the pool's processes (not this one)
    assert len(summary.work) == 8 and all(w.pid != os.getpid() and w.end >= w.start and w.cpu > 0 for w in summary.work)
    per = summary.workers()
    assert 1 <= len(per) <= 2 and sum(n for n, _, _ in per.values()) == 8


def test_rows_of_a_part_share_one_part_and_equal_fresh_rows(parts):
    """label_row with the worker's shared Part (its slice shapes cached across rows) gives the same
    rows as with a fresh polygon each time (clearance included)."""
    from analytic import Polygon
    from cagesim.datasets import label_row
    from cagesim.datasets.build import shared_part

    s = DatasetSettings(robots=(3, 4), per_part=3, design="near-contact", seed=2, radius=0.05, measures=("verdict", "margin", "clearance"))
    part = parts[0]
    shared = shared_part(part, s.radius)
    assert shared_part(part, s.radius) is shared and shared_part(part, 0.0) is not shared
    sliced = 0  # rows whose verdict evaluated slices (direct escapes evaluate none, so cache nothing)
    for k in s.robots:
        for row in range(4):
            a, _ = label_row(part, shared_part(part, s.radius), k, row, s)
            b, _ = label_row(part, Polygon.from_points(np.array(part.vertices)), k, row, s)
            assert a == b
            sliced += a["evaluations"] > 0
    assert sliced > 0 and shared.cached > 0


def test_rows_depend_on_the_seed_only(tmp_path, parts):
    build_dataset(parts, FAST, tmp_path / "a")
    other = DatasetSettings(**{**FAST.__dict__, "shard_rows": 4})
    build_dataset(list(reversed(parts)), other, tmp_path / "b")
    ta = cds.open(tmp_path / "a").to_table().to_pandas().sort_values(["part_id", "k", "row"]).reset_index(drop=True)
    tb = cds.open(tmp_path / "b").to_table().to_pandas().sort_values(["part_id", "k", "row"]).reset_index(drop=True)
    assert ta.drop(columns=["robots"]).equals(tb.drop(columns=["robots"]))
    assert all(np.array_equal(np.stack(x), np.stack(y)) for x, y in zip(ta["robots"], tb["robots"]))
    third = DatasetSettings(**{**FAST.__dict__, "seed": 6})
    build_dataset(parts, third, tmp_path / "c")
    tc = cds.open(tmp_path / "c").to_table().to_pandas().sort_values(["part_id", "k", "row"]).reset_index(drop=True)
    assert not all(np.array_equal(np.stack(x), np.stack(y)) for x, y in zip(ta["robots"], tc["robots"]))


def test_resume_after_a_crash_gives_the_same_bytes(tmp_path, parts):
    build_dataset(parts, FAST, tmp_path / "full")
    want = _shard_bytes(tmp_path / "full")
    crashed = tmp_path / "crashed"
    build_dataset(parts, FAST, crashed)
    # as after kill -9: one shard never written, one temporary file left half-written, one shard cut short
    names = sorted(want)
    (crashed / "shards" / names[2]).unlink()
    (crashed / "shards" / f".{names[3]}.x.tmp").write_bytes(b"PAR1 half")
    cut = crashed / "shards" / names[5]
    cut.write_bytes(cut.read_bytes()[:100])
    with pytest.raises(ResumeError, match="--resume"):
        build_dataset(parts, FAST, crashed)
    summary = build_dataset(parts, FAST, crashed, resume=True)
    assert summary.written == 2 and summary.skipped == 6
    assert _shard_bytes(crashed) == want
    assert len(cds.open(crashed).to_table()) == 16  # the stray temporary file is not read


def test_resume_refuses_a_different_dataset(tmp_path, parts):
    build_dataset(parts, FAST, tmp_path / "d")
    with pytest.raises(ResumeError, match="settings differ"):
        build_dataset(parts, DatasetSettings(**{**FAST.__dict__, "seed": 9}), tmp_path / "d", resume=True)
    with pytest.raises(ResumeError, match="parts differ"):
        build_dataset(parts[:1], FAST, tmp_path / "d", resume=True)


def test_shard_plan_and_worker():
    s = DatasetSettings(robots=(3,), per_part=7, shard_rows=3)
    plan = shard_plan(s, [None, None])  # type: ignore[list-item]
    assert [(t.part, t.first, t.rows) for t in plan] == [(0, 0, 3), (0, 3, 3), (0, 6, 1), (1, 0, 3), (1, 3, 3), (1, 6, 1)]
    parts = load_parts([NINEGON])
    task, rows, seconds, where = _label_shard((parts, s), plan[2])
    assert task == plan[2] and [r["row"] for r in rows] == [6] and len(seconds) == 1 and seconds[0] > 0
    assert where.pid == os.getpid() and where.end >= where.start and where.cpu >= seconds[0]


@pytest.mark.parametrize(
    "kwargs,words",
    [({"robots": ()}, "--robots"), ({"per_part": 0}, "--per-part"), ({"measures": ("verdict", "bogus")}, "bogus"), ({"field": (0.0, float("nan"))}, "--field"), ({"design": "grid"}, "--design")],
)
def test_bad_settings(kwargs, words):
    with pytest.raises(UsageError, match=words):
        DatasetSettings(**kwargs)


def test_open_refuses_a_folder_without_dataset(tmp_path):
    with pytest.raises(UsageError, match="not a dataset folder"):
        cds.open(tmp_path)


def test_cli_dataset(tmp_path, capsys):
    out = tmp_path / "d"
    argv = ["dataset", str(NINEGON), "--robots", "3", "--per-part", "3", "--shard-rows", "2", "--out", str(out), "--json"]
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["rows"] == 3 and summary["shards"] == 2 and (out / "README.md").exists()
    assert main(argv) == 2  # the folder holds a dataset
    assert "--resume" in capsys.readouterr().err
    assert main([*argv, "--resume"]) == 0
    assert json.loads(capsys.readouterr().out)["skipped"] == 2
    assert main(["dataset", str(NINEGON), "--out", str(tmp_path / "e"), "--measures", "verdict,width"]) == 2
    assert "width not available" in capsys.readouterr().err
    assert main(["dataset", str(NINEGON), "--out", str(tmp_path / "e"), "--field", "0"]) == 2
    assert "--field" in capsys.readouterr().err
    assert main(["dataset", "--out", str(tmp_path / "e")]) == 2
    assert "PARTS" in capsys.readouterr().err
    assert main(["dataset", "--verify", str(tmp_path / "nothing")]) == 2
    assert "not a dataset folder" in capsys.readouterr().err


@pytest.mark.ray
def test_ray_writes_the_same_bytes(tmp_path, parts):
    pytest.importorskip("ray")
    from cagesim.validation.backends import RayBackend

    build_dataset(parts, FAST, tmp_path / "serial")
    backend = RayBackend(workers=2)
    try:
        build_dataset(parts, FAST, tmp_path / "ray", backend=backend)
    finally:
        backend.close()
    assert _shard_bytes(tmp_path / "ray") == _shard_bytes(tmp_path / "serial")


# ---------------------------------------------------------------- clearance, energy, card pictures, verify
ALL = DatasetSettings(
    robots=(3, 4), per_part=2, shard_rows=2, design="near-contact", seed=8, radius=0.05,
    measures=("verdict", "margin", "clearance", "energy"), field=(0.0, -2.0),
)


@pytest.fixture(scope="module")
def labelled(tmp_path_factory, parts):
    out = tmp_path_factory.mktemp("all") / "d"
    build_dataset(parts[:1], ALL, out)
    return out


def test_clearance_and_energy_columns_are_the_certified_bounds(labelled, parts):
    """The clearance columns are row_labels' (the clearance search handed the margin's verdict),
    each bound proved: ``lower`` by its path (path_clearance), ``upper`` by a capture proof
    (check_proof) or the start clearance; a row proved ``escapes`` by a straight escape alone
    (0 slices) has a collision-free certified path."""
    from analytic import check_proof, escape_energy, path_clearance
    from analytic.cage import Part
    from cagesim.datasets.build import row_labels

    df = cds.open(labelled).to_table().to_pandas()
    assert len(df) == 4
    for _, r in df.iterrows():
        P = np.array(next(p.vertices for p in parts if p.id == r["part_id"]))
        robots = np.array([list(x) for x in r["robots"]])
        lab = row_labels(Part(Polygon.from_points(P), 0.05), robots, ALL)
        ec = lab.clearance
        assert r["clearance_status"] == ec.status.value and r["verdict"] == lab.status.value
        if ec.status.value == "caged":
            assert r["verdict"] == "captured" and pd_null(r["clearance_lower"]) and pd_null(r["clearance_upper"])
        else:
            assert r["clearance_upper"] == ec.upper and r["clearance_lower"] <= r["clearance_upper"]
            if ec.path is not None:
                assert path_clearance(P, robots, 0.05, ec.path).value >= r["clearance_lower"] - 1e-9
            if ec.upper_by == "proof":
                assert check_proof(P, robots, ec.proof_radius, ec.proof, obstacles=ec.proof_obstacles)
            else:
                assert ec.upper_by == "start" and ec.upper == ec.start_clearance
        if r["verdict"] == "escapes" and r["slices"] == 0:
            pc = path_clearance(P, robots, 0.05, lab.path)
            assert pc.escaped and pc.value > 0
        en = escape_energy(P, robots, 0.05, field=(0.0, -2.0), tolerance=ALL.tolerance)
        assert r["energy_status"] == en.status.value and list(r["field"]) == [0.0, -2.0]
        if en.status.value == "infinite":
            assert pd_null(r["energy_lower"]) and pd_null(r["energy_upper"])
        else:
            assert r["energy_lower"] == en.lower and r["energy_lower"] <= r["energy_upper"]


def pd_null(v):
    return v is None or (isinstance(v, float) and np.isnan(v))


def test_measures_not_asked_for_are_null(tmp_path, parts):
    build_dataset(parts[:1], FAST, tmp_path / "d")
    df = cds.open(tmp_path / "d").to_table().to_pandas()
    for col in ("margin", "clearance_status", "clearance_lower", "clearance_upper", "energy_status", "energy_lower", "energy_upper", "field"):
        assert df[col].isna().all(), col


def test_card_has_pictures_of_every_measured_label(labelled):
    card = (labelled / "README.md").read_text()
    links = re.findall(r"!\[[^]]*\]\((card/[^)]+\.png)\)", card)
    names = {Path(x).name for x in links}
    assert {"verdicts.png", "margin.png", "escape_clearance.png", "escape_energy.png", "labelling_time.png"} <= names
    for rel in links:
        data = (labelled / rel).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 2000
    for words in ("clearance status", "energy status", "clearance lower bound", "rows per CPU-second", "--verify", "polars"):
        assert words in card
    # the clearance labels' tolerance is stated, and said to be coarser than escape_clearance's default
    assert "Clearance labels: `escape_clearance(..., tolerance=0.01)`" in card and "coarser than `escape_clearance`'s own default of 0.5% of D" in card


def test_verify_finds_nothing_wrong_in_a_fresh_dataset(labelled):
    from cagesim.datasets.verify import verify_dataset

    report = verify_dataset(labelled, sample=10)
    assert report.ok and report.sampled == 4 and report.rows == 4
    for check in ("placement", "verdict", "margin", "clearance", "energy"):
        assert report.checks[check] == 4
    escapes = int((cds.open(labelled).to_table().to_pandas()["verdict"] == "escapes").sum())
    assert sum(report.replays.values()) == escapes and report.replays.get("escaped", 0) >= 1


def test_verify_reports_tampered_rows_and_exits_1(tmp_path, labelled, capsys):
    import shutil

    import pyarrow as pa
    import pyarrow.parquet as pq

    copy = tmp_path / "d"
    shutil.copytree(labelled, copy)
    changes = {
        "margin": lambda m: m + 0.01,
        "clearance_upper": lambda u: 0.5 if u is None else u * 2,
        "verdict": lambda v: "captured" if v == "escapes" else "escapes",
        "robots": lambda rs: [[x + 0.001, y] for x, y in rs],
    }
    checks = {"margin": "margin", "clearance_upper": "clearance", "verdict": "verdict", "robots": "placement"}
    tampered = {}
    rows = [(shard, i) for shard in sorted((copy / "shards").glob("*.parquet")) for i in range(pq.read_metadata(shard).num_rows)]
    assert len(rows) == 4
    for (shard, i), (column, change) in zip(rows, changes.items()):  # one column of each row
        table = pq.read_table(shard)
        values = table.column(column).to_pylist()
        values[i] = change(values[i])
        j = table.schema.get_field_index(column)
        pq.write_table(table.set_column(j, table.schema.field(j), pa.array(values, table.schema.field(j).type)), shard)
        tampered[(table.column("k")[i].as_py(), table.column("row")[i].as_py())] = checks[column]
    assert main(["dataset", "--verify", str(copy), "--sample", "4", "--no-physics", "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    found: dict[tuple[int, int], set[str]] = {}
    for m in report["mismatches"]:
        found.setdefault((m["k"], m["row"]), set()).add(m["check"])
    assert all(check in found.get(key, set()) for key, check in tampered.items()), (found, tampered)
    assert main(["dataset", "--verify", str(labelled), "--sample", "1", "--no-physics"]) == 0
    assert "no mismatch" in capsys.readouterr().out


def test_glyph_outlines_are_simple_polygons_from_installed_fonts(monkeypatch):
    from analytic import Polygon
    from cagesim.datasets import glyphs
    from cagesim.datasets.glyphs import glyph_outlines

    monkeypatch.setattr(glyphs, "CHARACTERS", "CSGZ3l")

    gs = glyph_outlines(6, tolerance=0.001)
    assert len({g.id for g in gs}) == 6 and "l" not in {g.char for g in gs}  # the sans "l" is a rectangle: too few vertices
    for g in gs:
        P = Polygon.from_points(g.vertices)
        assert P.n == len(g.vertices) >= 8 and P.area > 0 and g.hausdorff <= 0.001 + 1e-12
    monkeypatch.setattr(glyphs, "FONTS", glyphs.FONTS[:1])
    with pytest.raises(UsageError, match="only 5 one-contour glyphs"):  # C S G Z 3 of DejaVu Sans
        glyph_outlines(6)
