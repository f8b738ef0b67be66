"""The physics takes no prediction: nothing in ``cagesim/physics`` imports an analytic verdict.

``cagesim.physics`` may use ``analytic``'s geometry (polygons, decomposition, separating
lines, errors, tolerances, predicates) and nothing else: no capture region, escape energy,
cage verifier, certificate or any other theory the physics is there to refute (issue 21)."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import analytic
import cagesim.physics

PHYSICS = Path(cagesim.physics.__file__).resolve().parent
#: The analytic modules the physics may use: geometry only.
GEOMETRY = {"analytic.polygon", "analytic.decompose", "analytic.separation", "analytic.errors", "analytic.tolerance", "analytic.predicates",
            "analytic.field"}  # the one parser of a field vector (input checking, no prediction)


def _analytic_imports(path: Path) -> list[tuple[str, str | None]]:
    """``(module, name)`` of every import of ``analytic`` in ``path`` (name None: ``import analytic.x``)."""
    out: list[tuple[str, str | None]] = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(a.name, None) for a in node.names if a.name.split(".")[0] == "analytic"]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").split(".")[0] == "analytic":
            out += [(str(node.module), a.name) for a in node.names]
    return out


def _source_module(module: str, name: str | None) -> str:
    """The module an imported name is defined in (a package's re-exports resolved)."""
    if name is None:
        return module
    obj = getattr(importlib.import_module(module), name, None)
    if obj is None:  # a submodule imported by name
        return f"{module}.{name}"
    return str(getattr(obj, "__module__", module) or module)


def test_the_physics_imports_only_analytic_geometry() -> None:
    files = sorted(PHYSICS.glob("*.py"))
    assert len(files) >= 5
    bad = []
    for f in files:
        for module, name in _analytic_imports(f):
            src = _source_module(module, name)
            if src not in GEOMETRY:
                bad.append(f"{f.name}: {module}.{name or ''} (from {src})")
    assert bad == []


def test_the_check_sees_a_prediction_import(tmp_path) -> None:  # noqa: ANN001
    f = tmp_path / "x.py"
    f.write_text("from analytic import escape_energy, Polygon\nimport analytic.capture\n")
    got = {_source_module(m, n) for m, n in _analytic_imports(f)}
    assert got - GEOMETRY == {analytic.escape_energy.__module__, "analytic.capture"} and "analytic.polygon" in got
