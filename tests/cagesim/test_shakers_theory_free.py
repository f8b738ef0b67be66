"""Theory-free shakers: only the world reaches them, deterministic per seed, equal across backends."""

from __future__ import annotations

import ast
import inspect
import math
from pathlib import Path

import numpy as np
import pytest

import cagesim.physics.shakers_theory_free as tf
from analytic import Polygon
from cagesim.physics.shakers_theory_free import SHAKERS, make_shaker
from cagesim.physics.trial import Outcome, run_trial
from cagesim.physics.world import build_world
from cagesim.validation.backends import PoolBackend, SerialBackend
from tests.common import SQUARE

R = 0.05
NAMES = sorted(SHAKERS)


def _world():
    P = Polygon.from_points(SQUARE)
    # a loose three-robot arrangement (no capture problem: the robots do not even touch)
    return build_world(P, [(-R - 0.05, 0.5), (1 + R + 0.05, 0.3), (0.5, 1 + R + 0.2)], R)


def test_module_imports_nothing_analytic_beyond_the_world() -> None:
    src = Path(tf.__file__).read_text(encoding="utf-8")
    mods = set()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.Import):
            mods |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            mods.add(node.module or "")
    assert not {m for m in mods if m.startswith("analytic") or m.startswith("cagesim.validation")}, mods


@pytest.mark.parametrize("name", NAMES)
def test_signature_gets_only_the_world(name: str) -> None:
    factory = SHAKERS[name]
    cls = type(make_shaker(name))
    # constructor: scalars (and, for the mix, member names and weights) with defaults; nothing analytic
    for p in inspect.signature(factory).parameters.values():
        if p.name == "self":
            continue
        assert p.default is not inspect.Parameter.empty, (name, p.name)
        assert isinstance(p.default, (int, float, tuple)), (name, p.name, p.default)
    assert list(inspect.signature(cls.start).parameters) == ["self", "world", "rng"]
    assert list(inspect.signature(cls.wrench).parameters) == ["self", "world", "t"]


@pytest.mark.parametrize("name", NAMES)
def test_deterministic_per_seed_and_scaled(name: str) -> None:
    w = _world()
    a = run_trial(w, make_shaker(name), 7, 0.6)
    b = run_trial(w, make_shaker(name), 7, 0.6)
    c = run_trial(w, make_shaker(name), 8, 0.6)
    assert a == b
    assert a != c
    assert a.outcome is not Outcome.INVALID
    assert a.max_penetration <= w.settings.penetration_bound
    # the wrench never exceeds the scales derived from D, r (force F, torque Γ of the baseline)
    s = make_shaker(name)
    s.start(w, np.random.default_rng(3))
    F = 4.0 * w.settings.mass * w.settings.max_speed
    G = 4.0 * w.settings.moment * w.settings.max_angular_speed
    for k in range(2000):
        fx, fy, tq = s.wrench(w, k * w.settings.h)
        assert math.hypot(fx, fy) <= 4.0 * F and abs(tq) <= 4.0 * G


def _trial(context, task):
    name, seed = task
    P, robots, r = context
    w = build_world(Polygon.from_points(P), robots, r)
    return run_trial(w, make_shaker(name), seed, 0.4).to_dict(wall_time=False)


def test_same_across_backends() -> None:
    ctx = (SQUARE, [(-R - 0.05, 0.5), (1 + R + 0.05, 0.3), (0.5, 1 + R + 0.2)], R)
    tasks = [(n, s) for n in NAMES for s in (1, 2)]
    with SerialBackend() as b:
        serial = list(b.imap(_trial, ctx, tasks))
    with PoolBackend(2) as b:
        pool = list(b.imap(_trial, ctx, tasks, 2))
    assert serial == pool


def test_unknown_name_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="unknown shaker"):
        make_shaker("nope")
    with pytest.raises(ValueError):
        tf.MixedShaker(members=(("mixed", 1.0),))
    with pytest.raises(ValueError):
        tf.OrnsteinUhlenbeckShaker(correlation=0)
