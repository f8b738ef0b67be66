"""The docs site builds with warnings as errors, and it documents every public name.

One Sphinx build (``python -m sphinx -W --keep-going -b html docs OUT``, the command of README and
``docs/about.md``) runs once per session into a scratch folder; the tests then read its object
inventory (``objects.inv``) and its pages. They check that the reference holds every name of
``analytic.__all__`` and ``cagesim.__all__``, and every name of DESIGN.md's "Public Python API"
section that exists in the packages (the section is the API contract). They also check that every
subcommand is in the command table, that the options of the guide's and README's ``cagesim …``
examples exist, and that the gallery page is the one ``docs/gallery.py`` writes, with its pictures.
"""

from __future__ import annotations

import dataclasses
import fcntl
import importlib
import importlib.util
import inspect
import json
import os
import re
import shlex
import subprocess
import sys
import time
import zlib
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
#: Largest total size of the committed pictures (docs/img), bytes.
MAX_IMAGE_BYTES = 3_000_000
PACKAGES = ("analytic", "cagesim")


def _load(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _run_build(out: Path) -> dict[str, Any]:
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
         "-d", str(out / "doctrees"), str(DOCS), str(out / "html")],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )
    return {"returncode": proc.returncode, "stdout": proc.stdout, "stderr": proc.stderr,
            "seconds": time.perf_counter() - t0}


@pytest.fixture(scope="module")
def build(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Build the site once (once per session also under pytest-xdist: the workers share one build
    folder, the first builds under a lock); the result holds the output folder, the build's
    return code, stdout, stderr and its time."""
    try:
        import myst_parser  # noqa: F401
        import numpydoc  # noqa: F401
        import sphinx  # noqa: F401
    except ImportError as exc:  # the quick start installs the docs extra: a missing one is an error
        pytest.fail(f"the docs extra is not installed ({exc}); run: pip install -e \".[docs]\" -c constraints.txt")
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # shared by every worker of this session
    out = base / "docs-build"
    out.mkdir(exist_ok=True)
    result_file = out / "result.json"
    with open(out / "lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if result_file.is_file():
            result = json.loads(result_file.read_text())
        else:
            result = _run_build(out)
            result_file.write_text(json.dumps(result))
    result["html"] = out / "html"
    return result


def read_inventory(path: Path) -> dict[str, str]:
    """``objects.inv`` (Sphinx inventory v2) → {object name: role}, e.g. ``analytic.Polygon: py:class``."""
    data = path.read_bytes()
    lines = data.split(b"\n", 4)
    assert lines[0].startswith(b"# Sphinx inventory version 2"), lines[0]
    body = zlib.decompress(lines[4]).decode("utf-8")
    out = {}
    for line in body.splitlines():
        m = re.match(r"(.+?)\s+(\S+:\S+)\s+(-?\d+)\s+(\S*)\s+(.*)$", line)
        if m:
            out[m.group(1)] = m.group(2)
    return out


@pytest.fixture(scope="module")
def inventory(build: dict[str, Any]) -> dict[str, str]:
    assert build["returncode"] == 0, build["stdout"] + build["stderr"]
    return read_inventory(build["html"] / "objects.inv")


def test_docs_build_with_warnings_as_errors(build: dict[str, Any]) -> None:
    assert build["returncode"] == 0, f"sphinx -W failed:\n{build['stdout']}\n{build['stderr']}"
    assert "WARNING" not in build["stderr"] and "ERROR" not in build["stderr"], build["stderr"]
    for page in ("index", "guide/quickstart", "guide/cli", "api/index", "gallery", "about"):
        assert (build["html"] / f"{page}.html").is_file(), page
    print(f"docs built in {build['seconds']:.1f} s")


def test_read_inventory_reads_a_known_name(inventory: dict[str, str]) -> None:
    """The inventory reader itself works (so the checks below are not vacuous)."""
    assert inventory.get("analytic.Polygon") == "py:class"
    assert inventory.get("analytic.verify_cage") == "py:function"
    assert "analytic.no_such_name" not in inventory


@pytest.mark.parametrize("package", PACKAGES)
def test_every_exported_name_is_in_the_reference(package: str, inventory: dict[str, str]) -> None:
    module = importlib.import_module(package)
    missing = [f"{package}.{n}" for n in module.__all__ if f"{package}.{n}" not in inventory]
    assert not missing, f"add these to a page of docs/api/ (autofunction / autoclass): {missing}"


# --- DESIGN.md's public API contract ------------------------------------------------------


def design_path() -> Path | None:
    """DESIGN.md: in the checkout, or in ``shared/`` beside it or beside one of its parents."""
    for base in (ROOT, *ROOT.parents):
        for p in (base / "DESIGN.md", base / "shared" / "DESIGN.md"):
            if p.is_file():
                return p
    return None


def api_section(text: str) -> str:
    m = re.search(r"^## Public Python API.*?$(.*?)(?=^## )", text, flags=re.S | re.M)
    assert m, "DESIGN.md has no '## Public Python API' section"
    return m.group(1)


def items(section: str) -> list[str]:
    """The section's bullets and paragraphs (a bullet's continuation lines stay with it)."""
    out: list[str] = []
    for line in section.splitlines():
        if line.startswith("- ") or (line and not line.startswith(" ") and (not out or out[-1] == "")):
            out.append(line)
        elif not line.strip():
            out.append("")
        elif out:
            out[-1] += " " + line.strip()
    return [i for i in out if i]


def span_names(item: str) -> list[str]:
    """Leading dotted identifiers of the item's code spans (``a | b`` spans give each)."""
    names = []
    for span in re.findall(r"`([^`]+)`", item):
        for alt in span.split("|"):
            m = re.match(r"[\s\"']*([A-Za-z_][A-Za-z0-9_.]*)", alt)
            if m:
                names.append(m.group(1).rstrip("."))
    return names


def _members(cls: type) -> set[str]:
    """Public members a class defines (not those of builtin bases: a str enum's ``upper``)."""
    names = set(dir(cls))
    for klass in cls.__mro__:
        if klass.__module__ == "builtins":
            names -= set(dir(klass))
    if dataclasses.is_dataclass(cls):
        names |= {f.name for f in dataclasses.fields(cls)}
    for klass in cls.__mro__:
        names |= set(getattr(klass, "__annotations__", {}))
    return {n for n in names if not n.startswith("_")}


def _walk(obj: Any, path: str, rest: list[str]) -> tuple[str, Any] | None:
    for part in rest:
        if hasattr(obj, part):
            obj = getattr(obj, part)
        elif isinstance(obj, ModuleType):
            try:
                obj = importlib.import_module(f"{path}.{part}")
            except ImportError:
                return None
        else:
            return None
        path = f"{path}.{part}"
    return path, obj


def resolve(name: str, context: list[tuple[str, type]]) -> tuple[str, Any] | None:
    """``name`` as ``(public path, object)``: absolute, a package attribute, or an attribute of a
    class named in the same item (``vertices`` of ``Polygon``); ``None`` when it names nothing."""
    parts = name.split(".")
    if parts[0] in PACKAGES:
        return _walk(importlib.import_module(parts[0]), parts[0], parts[1:])
    for package in PACKAGES:
        module = importlib.import_module(package)
        if parts[0] in getattr(module, "__all__", ()) or (hasattr(module, parts[0]) and not inspect.ismodule(getattr(module, parts[0]))):
            return _walk(module, package, parts)
    if len(parts) == 1:
        for cpath, cls in context:
            if name in _members(cls):
                return f"{cpath}.{name}", getattr(cls, name, None)
    return None


def _return_classes(func: Any) -> list[tuple[str, type]]:
    """Classes named in a function's return annotation (``-> CageVerdict``), by public path."""
    try:
        ann = inspect.signature(func).return_annotation
    except (TypeError, ValueError):
        return []
    text = ann if isinstance(ann, str) else getattr(ann, "__name__", "")
    out = []
    for ident in re.findall(r"[A-Za-z_]\w*", text):
        for package in PACKAGES:
            obj = getattr(importlib.import_module(package), ident, None)
            if inspect.isclass(obj):
                out.append((f"{package}.{ident}", obj))
    return out


def design_names(text: str) -> list[str]:
    """Public paths of every name of the API section that exists in the packages."""
    found: list[str] = []
    for item in items(api_section(text)):
        names = span_names(item)
        context: list[tuple[str, type]] = []
        for name in names:  # first pass: the item's classes and functions give the context
            hit = resolve(name, [])
            if hit is None:
                continue
            path, obj = hit
            if inspect.isclass(obj):
                context.append((path, obj))
            elif callable(obj):
                context += _return_classes(obj)
        for name in names:
            hit = resolve(name, context)
            if hit is None or inspect.ismodule(hit[1]):
                continue
            if hit[0] not in found:
                found.append(hit[0])
    return found


def _documented(path: str, obj: Any, inventory: dict[str, str]) -> bool:
    if path in inventory:
        return True
    canonical = f"{getattr(obj, '__module__', '')}.{getattr(obj, '__qualname__', '')}"
    return canonical in inventory


def test_design_parser_finds_the_contract() -> None:
    """On a known text the parser finds classes, functions, methods and attributes, and skips
    words that name nothing (so the DESIGN check below cannot pass by finding nothing)."""
    text = (
        "## Public Python API\n\n"
        "- `Polygon.from_points(points)` → polygon. Attributes at least: `vertices`, `n`, `no_such_attr`.\n"
        "- `verify_cage(polygon, robots)` → `CageVerdict` (`status`, `proof`); `check_proof(...)`;\n"
        "  `cagesim.datasets_that_do_not_exist.open(DIR)`; subcommands `demo`, `capture`.\n"
        "\n## Next\n"
    )
    names = design_names(text)
    for expected in ("analytic.Polygon.from_points", "analytic.Polygon.vertices", "analytic.Polygon.n",
                     "analytic.verify_cage", "analytic.CageVerdict", "analytic.CageVerdict.status",
                     "analytic.CageVerdict.proof", "analytic.check_proof"):
        assert expected in names, (expected, names)
    assert not any("no_such_attr" in n or "datasets_that_do_not_exist" in n or n.endswith(".demo") for n in names), names


def test_every_design_name_is_in_the_reference(inventory: dict[str, str]) -> None:
    path = design_path()
    if path is None:
        pytest.skip(f"DESIGN.md not found in {ROOT} or in a shared/ folder beside it or its parents")
    names = design_names(path.read_text(encoding="utf-8"))
    assert len(names) >= 40, f"the DESIGN parser found only {len(names)} names: {names}"
    missing = []
    for name in names:
        hit = resolve(name, [])
        obj = hit[1] if hit else None
        if not _documented(name, obj, inventory):
            missing.append(name)
    assert not missing, f"DESIGN.md's public API names missing from docs/api/: {missing}"


# --- the command line ------------------------------------------------------------------------


def _cli() -> Any:
    return _load(DOCS / "_ext" / "cagesim_docs.py", "cagesim_docs_for_tests")


def test_every_subcommand_is_in_the_command_table() -> None:
    _, subs = _cli().cli_parsers()
    cli_page = (DOCS / "guide" / "cli.md").read_text(encoding="utf-8")
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for name in subs:
        assert re.search(rf"^\| `cagesim {name}\b", cli_page, flags=re.M), f"docs/guide/cli.md has no row for `cagesim {name}`"
        assert re.search(rf"^```\{{cagesim-help\}} {name}$", cli_page, flags=re.M), f"docs/guide/cli.md lacks the {name} --help block"
        assert re.search(rf"^\| `cagesim {name}\b", readme, flags=re.M), f"README's command table has no row for `cagesim {name}`"


def command_lines(text: str) -> list[str]:
    """``cagesim …`` command lines of the text's code blocks (``$`` prompts and comments removed)."""
    out = []
    for block in re.findall(r"^```(?:bash|console|sh)\n(.*?)^```", text, flags=re.S | re.M):
        for line in block.splitlines():
            line = line.strip()
            if line.startswith("$ "):
                line = line[2:]
            if line.startswith("cagesim "):
                out.append(line.split("  #", 1)[0].split(" # ", 1)[0].strip())
            elif "&& cagesim " in line:
                out.append("cagesim " + line.split("&& cagesim ", 1)[1].split("#")[0].strip())
    return out


def test_example_commands_use_existing_options() -> None:
    """Every ``cagesim CMD …`` example of the guide or README parses with CMD's parser."""
    _, subs = _cli().cli_parsers()
    pages = [ROOT / "README.md", *sorted((DOCS / "guide").glob("*.md"))]
    checked = 0
    for page in pages:
        for line in command_lines(page.read_text(encoding="utf-8")):
            words = shlex.split(line)
            assert len(words) >= 2 and words[1] in subs, f"{page.name}: unknown command in {line!r}"
            options = set(subs[words[1]]._option_string_actions)
            for w in words[2:]:
                if w.startswith("--"):
                    opt = w.split("=", 1)[0]
                    assert opt in options, f"{page.name}: `{line}` uses {opt}, not an option of cagesim {words[1]}"
            try:  # the whole line parses: values of the right type, choices that exist, arguments given
                subs[words[1]].parse_args(words[2:])
            except (Exception, SystemExit) as exc:
                pytest.fail(f"{page.name}: `{line}` does not parse: {exc}")
            checked += 1
    assert checked >= 20, f"only {checked} example commands found"


def test_help_directive_prints_the_parsers_help() -> None:
    ext = _cli()
    text = ext.help_text("capture")
    assert text.startswith("usage: cagesim capture") and "--resolution" in text


# --- gallery, pictures, links ------------------------------------------------------------------


def test_gallery_page_is_written_by_the_script() -> None:
    gallery = _load(DOCS / "gallery.py", "cagesim_gallery_for_tests")
    page = (DOCS / "gallery.md").read_text(encoding="utf-8")
    assert page == gallery.render_markdown(), "docs/gallery.md is stale: run python docs/gallery.py --markdown"
    groups = {r.group for r in gallery.RUNS}
    _, subs = _cli().cli_parsers()
    assert groups == set(subs), (
        f"gallery groups {sorted(groups)} differ from the commands {sorted(subs)}: add a Run per command to docs/gallery.py"
    )
    assert set(gallery.GROUPS) == groups, "docs/gallery.py: GROUPS must list every group of RUNS"
    for run in gallery.RUNS:
        for pic in run.pictures:
            assert (DOCS / "img" / "gallery" / f"{pic.name}.png").is_file(), f"missing picture {pic.name}: run python docs/gallery.py --only {run.group}"


def test_pictures_are_small() -> None:
    files = [p for p in (DOCS / "img").rglob("*") if p.is_file()]
    assert all(p.suffix == ".png" for p in files), [p.name for p in files if p.suffix != ".png"]
    total = sum(p.stat().st_size for p in files)
    assert total <= MAX_IMAGE_BYTES, f"docs/img holds {total / 1e6:.2f} MB (limit {MAX_IMAGE_BYTES / 1e6:.0f} MB)"


def test_readme_links_resolve() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    links = re.findall(r"\]\(([^)\s]+)\)", readme)
    local = [link for link in links if not re.match(r"[a-z]+://", link)]
    assert len(local) >= 15, local
    for link in local:
        target = link.split("#", 1)[0]
        assert (ROOT / target).exists(), f"README links to {link}, which does not exist"


def test_readme_is_a_front_page() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 190, "README is the front page (about 180 lines); topics go into docs/guide/"
    block = re.search(r"## Quick start.*?```bash\n(.*?)```", readme, flags=re.S)
    assert block, "README has no quick-start block"
    commands = [ln for ln in block.group(1).splitlines() if ln.strip()]
    assert len(commands) == 2, commands


def test_readme_python_examples_run() -> None:
    """README's Python examples run and say what their comments say (the verdict; the quality
    section's closed form is asserted in the example itself, the plan's result here)."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", readme, flags=re.S | re.M)
    assert len(blocks) == 2, blocks
    namespace: dict[str, Any] = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)  # noqa: S102 - the project's own README
    assert namespace["verdict"].status.value == "captured" and namespace["verdict"].proof is not None
    quality: dict[str, Any] = {}
    exec(compile(blocks[1], "README.md", "exec"), quality)  # noqa: S102 - the project's own README
    best = quality["best"]
    assert best.status.value == "captured" and abs(best.score - 0.128) < 0.0005, (best.status, best.score)
