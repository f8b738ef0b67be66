"""cagesim.datasets and ``cagesim dataset``: schema, determinism (serial = pool), atomic shards, resume, card, loader."""

from __future__ import annotations

import json

import numpy as np
import pytest

import cagesim.datasets as cds
from analytic import CageStatus, check_proof, verify_cage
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
        build_dataset(parts, SETTINGS, tmp_path / "pool", backend=pool)
    a, b = _shard_bytes(tmp_path / "serial"), _shard_bytes(tmp_path / "pool")
    assert a.keys() == b.keys() and len(a) == 8 and a == b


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
    task, rows, seconds = _label_shard((parts, s), plan[2])
    assert task == plan[2] and [r["row"] for r in rows] == [6] and len(seconds) == 1 and seconds[0] > 0


@pytest.mark.parametrize(
    "kwargs,words",
    [({"robots": ()}, "--robots"), ({"per_part": 0}, "--per-part"), ({"measures": ("verdict", "energy")}, "energy"), ({"design": "grid"}, "--design")],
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
    assert main(["dataset", str(NINEGON), "--out", str(tmp_path / "e"), "--measures", "verdict,clearance"]) == 2
    assert "clearance not available" in capsys.readouterr().err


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
