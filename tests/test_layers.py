"""The import graph of ``analytic`` and ``cagesim`` runs one way, without cycles.

Layers (DESIGN.md): ``cli → validation → logs → physics → analytic``; ``checks`` sits beside
``validation`` (it runs physics trials for grasp predictions); the shared modules
``cagesim.{scenario,errors,jsonable,_version}`` may be imported by every cagesim layer and
import only ``analytic`` and each other; ``plots`` is imported only by the CLI and the report
writers; the ``cagesim`` package itself is a facade that re-exports names and is imported by
nobody inside the packages; ``rich`` only inside ``cagesim.cli``; ``analytic`` imports only
numpy, shapely and the standard library.

Every import statement counts, function-local ones and ``TYPE_CHECKING`` ones included; the
graph is read with :mod:`ast`, nothing is imported.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path
from typing import Iterable, Mapping

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("analytic", "cagesim")

#: Rank of each layer: an arrow must go to a strictly lower rank (or stay in its own layer).
RANK = {"analytic": 0, "shared": 1, "importers": 2, "physics": 2, "logs": 3, "plots": 4, "validation": 5, "checks": 5, "datasets": 5.5, "cli": 6}
SHARED = {"cagesim.scenario", "cagesim.errors", "cagesim.jsonable", "cagesim._version"}
#: Modules outside the CLI that write reports with pictures, hence may import ``plots``.
REPORT_WRITERS = {"cagesim.validation.run"}
ANALYTIC_EXTERNAL = {"numpy", "shapely"}


def module_files(root: Path = ROOT) -> dict[str, Path]:
    """Dotted module name → file, for every ``.py`` file of the two packages."""
    out = {}
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    return out


def imports_of(name: str, path: Path, modules: Iterable[str]) -> list[tuple[str, int]]:
    """``(imported module, line)`` for every import statement in the file (anywhere in it).

    ``from X import y`` counts as an import of ``X.y`` when that is a module of the packages.
    """
    known = set(modules)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out.extend((alias.name, node.lineno) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                out.append((sub if sub in known else target, node.lineno))
    return out


def import_graph(root: Path = ROOT) -> dict[str, list[tuple[str, int]]]:
    files = module_files(root)
    return {name: imports_of(name, path, files) for name, path in files.items()}


def layer(module: str) -> str:
    """The layer of a module of the two packages (``facade`` for the ``cagesim`` package)."""
    parts = module.split(".")
    if parts[0] == "analytic":
        return "analytic"
    if module == "cagesim":
        return "facade"
    if module == "cagesim.__main__":
        return "cli"
    if module in SHARED:
        return "shared"
    return parts[1]


def _top(module: str) -> str:
    return module.split(".")[0]


def arrow_violations(graph: Mapping[str, list[tuple[str, int]]]) -> list[str]:
    """Every import against the layer rules (see the module docstring)."""
    internal = set(graph)
    bad = []
    for src, targets in graph.items():
        src_layer = layer(src)
        for dst, line in targets:
            where = f"{src}:{line} imports {dst}"
            top = _top(dst)
            if dst not in internal and top not in PACKAGES:
                if src_layer == "analytic" and top not in ANALYTIC_EXTERNAL and top not in sys.stdlib_module_names and top != "__future__":
                    bad.append(f"{where}: analytic imports only numpy, shapely and the standard library")
                if top == "rich" and src_layer not in ("cli",):
                    bad.append(f"{where}: rich is imported only inside cagesim.cli")
                continue
            if dst not in internal:
                bad.append(f"{where}: no such module")
                continue
            dst_layer = layer(dst)
            if dst_layer == "facade":
                if src_layer != "facade":
                    bad.append(f"{where}: the cagesim package is a facade; import the module that defines the name")
                continue
            if src_layer == "facade" or src_layer == dst_layer:
                continue
            if dst_layer == "plots" and src_layer != "cli" and src not in REPORT_WRITERS:
                bad.append(f"{where}: plots is used only by the CLI and the report writers")
            elif RANK.get(dst_layer, 99) >= RANK.get(src_layer, -1):
                bad.append(f"{where}: arrow {src_layer} → {dst_layer} runs against the layer order")
    return bad


def cycles(graph: Mapping[str, list[tuple[str, int]]]) -> list[list[str]]:
    """Strongly connected components with more than one module (or a module importing itself)."""
    edges = {m: sorted({d for d, _ in ts if d in graph}) for m, ts in graph.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan (the graph is small: recursion is fine)
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in edges[v]:
                found.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


# ------------------------------------------------------------------ the checks themselves
def test_the_packages_have_no_import_cycle() -> None:
    assert cycles(import_graph()) == []


def test_imports_run_one_way() -> None:
    assert arrow_violations(import_graph()) == []


def test_every_module_has_a_layer() -> None:
    layers = {layer(m) for m in import_graph()}
    assert layers <= set(RANK) | {"facade"}, layers - set(RANK)


# ------------------------------------------------------------------ the checker catches what it must
def test_checker_finds_cycles_and_bad_arrows() -> None:
    graph = {
        "analytic.a": [("pymunk", 1), ("cagesim.physics.w", 2), ("numpy", 3), ("fractions", 4)],
        "cagesim": [("cagesim.physics.w", 1)],
        "cagesim.errors": [],
        "cagesim.physics.w": [("cagesim.logs.r", 5), ("cagesim.errors", 6), ("rich.console", 7), ("analytic.a", 8)],
        "cagesim.logs.r": [("cagesim.physics.w", 9), ("cagesim", 10), ("cagesim.plots.p", 11)],
        "cagesim.plots.p": [],
        "cagesim.cli.c": [("cagesim.plots.p", 12), ("rich.table", 13), ("cagesim.logs.r", 14)],
    }
    bad = arrow_violations(graph)
    assert [b.split(":")[0] for b in bad] == [
        "analytic.a", "analytic.a",
        "cagesim.physics.w", "cagesim.physics.w",
        "cagesim.logs.r", "cagesim.logs.r",
    ]
    assert "pymunk" in bad[0] and "physics.w" in bad[1] and "logs.r" in bad[2] and "rich" in bad[3]
    assert "facade" in bad[4] and "plots" in bad[5]
    assert cycles(graph) == [["analytic.a", "cagesim", "cagesim.logs.r", "cagesim.physics.w"]]
    assert cycles({"x.a": [("x.a", 1)]}) == [["x.a"]]


def test_function_local_and_relative_imports_are_seen(tmp_path: Path) -> None:
    pkg = tmp_path / "analytic"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("from .b import f\n")
    (pkg / "b.py").write_text("def f():\n    from . import c\n    import pymunk\n")
    (pkg / "c.py").write_text("")
    (tmp_path / "cagesim").mkdir()
    graph = import_graph(tmp_path)
    assert graph["analytic"] == [("analytic.b", 1)]
    assert graph["analytic.b"] == [("analytic.c", 2), ("pymunk", 3)]
