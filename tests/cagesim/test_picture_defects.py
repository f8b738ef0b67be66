"""Every picture family of cagesim.plots is drawn clean (issue 20 §6): no empty legend (and no
matplotlib "no artists with labels" warning), no title, text or legend wider than the figure,
no label sticking out of its axes, no shape cut off by the axes' view.

One parametrised test draws every family through the commands (or, where a command would
take minutes, the plot function the command calls) and runs
:func:`cagesim.plots.common.figure_problems` on every figure as it is saved; a self-test
shows the check catches each defect. The GIF (drawn with Pillow) is checked for readable
text and axis names.
"""

from __future__ import annotations

import contextlib
import inspect
import io
import warnings
from pathlib import Path
from typing import Any, Callable

import matplotlib.figure
import matplotlib.pyplot as plt
import numpy as np
import pytest

from cagesim.cli.main import main
from cagesim.plots.common import MAY_CLIP, figure_problems

REPO = Path(__file__).resolve().parents[2]
SC = REPO / "scenarios"
PLOTS = REPO / "cagesim" / "plots"


def _cli(*args: str) -> Callable[[Path], None]:
    def run(d: Path) -> None:
        argv = [a.replace("{d}", str(d)) for a in args]
        with contextlib.redirect_stdout(io.StringIO()):
            assert main(argv) == 0, argv

    return run


def _cage_region(d: Path) -> None:
    from analytic import cage_region
    from cagesim.plots.cage import plot_cage_region
    from cagesim.scenario import Scenario

    s = Scenario.load(SC / "cage" / "tee_open.toml")
    reg = cage_region(s.polygon, np.asarray(s.robots), radius=s.radius, resolution=8)
    plot_cage_region(d / "cage_region_tee_open.png", s.polygon.vertices, np.asarray(s.robots), s.radius, reg, name=s.name,
                     labels=s.robot_names)


def _energy_map(d: Path) -> None:
    _cli("energy", str(SC / "energy" / "u_hanging.toml"), "--map", "6", "--budget", "2000", "--png", "{d}/energy_map.png")(d)


def _energy_campaign(d: Path) -> None:
    from cagesim.plots.energy_campaign import plot_energy_campaign
    from cagesim.validation.energy_campaign import validate_energy

    rep = validate_energy(SC / "energy" / "rectangle_two_fingers.toml", trials=1, levels=((1.0,), (1.0,)), shakers=("random",),
                          max_time=0.5)
    plot_energy_campaign(d / "energy_campaign.png", rep)


def _worst_contradiction(d: Path) -> None:
    """plot_report with a trajectory to draw (worst_contradiction.png), from a planned campaign."""
    from cagesim.plots.validation import plot_report
    from cagesim.scenario import Scenario
    from cagesim.validation.campaign import CampaignSettings, plan_campaign

    plan = plan_campaign(Scenario.load(SC / "ninegon.toml"), CampaignSettings(samples=12, seed=1))
    ctx = plan.context
    fixed = np.asarray(ctx.fixed, dtype=float).reshape(-1, 2)
    c = np.asarray(plan.points[0].c, dtype=float)
    poses = np.c_[np.linspace(0.0, 0.8, 30), np.linspace(0.0, 0.3, 30), np.linspace(0.0, 1.0, 30)]
    plot_report(d, ctx.polygon, fixed, ctx.radius, plan.info.diameter, plan.info.domain, plan.points, [], region=plan.region,
                worst=("worst contradiction: sample 0, trial 0 escaped", np.vstack([fixed, c]), poses), labels=ctx.labels)


#: family → (the plot modules it draws, how to draw it into a folder).
FAMILIES: dict[str, tuple[set[str], list[Callable[[Path], None]]]] = {
    "capture": ({"capture"}, [
        _cli("capture", str(SC / f"{name}.toml"), "--resolution", "64", "--png", f"{{d}}/capture_{name}.png")
        for name in ("triangle_uncapturable", "escape_angle", "ninegon", "ninegon_disc")
    ]),
    "cage": ({"cage"}, [
        _cli("cage", str(SC / "cage" / "tee_open.toml"), "--png", "{d}/cage_tee_open.png"),
        _cli("cage", str(SC / "cage" / "l_bracket_caged.toml"), "--png", "{d}/cage_l_bracket_caged.png"),
        _cage_region,
    ]),
    "energy": ({"energy"}, [
        _cli("energy", str(SC / "energy" / "rectangle_two_fingers.toml"), "--png", "{d}/energy.png"),
        _cli("energy", str(SC / "energy" / "four_disc_L.toml"), "--png", "{d}/energy_caged.png"),  # no path: the legend was empty
        _energy_map,
    ]),
    "energy_campaign": ({"energy_campaign"}, [_energy_campaign]),
    "grasps": ({"grasps"}, [
        _cli("grasps", str(SC / "grasps" / "rectangle.toml"), "--png", "{d}/rect.png"),
        _cli("grasps", str(SC / "grasps" / "fig10.toml"), "--kind", "line", "--sample", "2", "--png", "{d}/fig10.png"),
    ]),
    "ropes": ({"ropes"}, [
        _cli("ropes", str(SC / "ropes" / "pockets.toml"), "--png", "{d}/ropes_pockets.png"),
        _cli("ropes", str(SC / "ropes" / "fig1_virtual.toml"), "--grasps", "--png", "{d}/ropes_fig1.png"),
    ]),
    "validation": ({"validation", "power", "trajectory"}, [
        _cli("validate", str(SC / "ninegon.toml"), "--samples", "8", "--trials", "1", "--workers", "1", "--max-time", "0.5",
             "--log", "{d}/v.mcap", "--report", "{d}/erickson"),
        _cli("validate", str(SC / "cage" / "l_bracket_caged.toml"), "--samples", "4", "--trials", "1", "--workers", "1",
             "--max-time", "0.5", "--log", "{d}/vc.mcap", "--report", "{d}/verify_cage"),
        _worst_contradiction,
    ]),
    "clearance_campaign": ({"clearance_campaign"}, [
        _cli("validate", str(SC / "cage" / "tee_caged.toml"), "--theory", "clearance", "--field", "0,-1", "--samples", "4", "--trials", "1",
             "--workers", "1", "--max-time", "0.5", "--log", "{d}/q.mcap", "--report", "{d}/clearance", "--label-cache", "{d}/cache"),
    ]),
    "quality": ({"quality"}, [
        _cli("quality", str(SC / "quality" / "square_ring.toml"), "--tolerance", "0.02", "--no-each", "--png", "{d}/quality.png"),
    ]),
    "quality_map": ({"quality_map"}, [
        _cli("quality", str(SC / "quality" / "square_ring.toml"), "--tolerance", "0.05", "--no-each", "--png", "{d}/q.png",
             "--map", "4", "--map-png", "{d}/quality_map.png"),
    ]),
    "plan": ({"plan"}, [
        _cli("plan", str(SC / "cage" / "tee_open.toml"), "--robots", "3", "--budget", "4", "--top", "2", "--out", "{d}/plan",
             "--png", "{d}/plan.png"),
    ]),
    "trajectory": ({"trajectory"}, [
        _cli("simulate", str(SC / "ninegon.toml"), "--c", "0.57,1.16", "--trials", "1", "--max-time", "0.5", "--log", "{d}/s.mcap",
             "--json"),
        _cli("review", "{d}/s.mcap", "--trial", "0", "--png", "{d}/trial.png"),
    ]),
}


def test_every_plot_module_is_in_a_family() -> None:
    modules = {p.stem for p in PLOTS.glob("*.py")} - {"__init__", "common"}
    covered = set().union(*(mods for mods, _ in FAMILIES.values()))
    assert modules <= covered, modules - covered


def _summary(fig: Any) -> dict[str, Any]:
    """What a reader sees in a figure, in words: titles, axis labels, legend entries, texts."""
    legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend() is not None)]
    sup = getattr(fig, "_suptitle", None)
    return {
        "titles": [ax.get_title() for ax in fig.axes] + ([sup.get_text()] if sup is not None else []),
        "xlabels": [ax.get_xlabel() for ax in fig.axes],
        "ylabels": [ax.get_ylabel() for ax in fig.axes],
        "legend": [t.get_text() for leg in legends for t in leg.get_texts()],
        "texts": [t.get_text() for ax in fig.axes for t in ax.texts],
        **_geometry(fig),
    }


def _geometry(fig: Any) -> dict[str, Any]:
    """Measured on the drawn figure (before it is saved and closed)."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    ax = fig.axes[0]
    leg = ax.get_legend()
    return {
        "labels_clear": _label_clear_of_discs(fig, r),
        "axes0_height_share": ax.get_window_extent(r).height / fig.bbox.height,
        "legend0_over_axes0": bool(leg is not None and leg.get_window_extent(r).overlaps(ax.get_window_extent(r))),
    }


def _label_clear_of_discs(fig: Any, r: Any) -> bool:
    """Every one-letter robot label lies outside every disc of its axes (display coordinates)."""
    from matplotlib.patches import Circle

    for ax in fig.axes:
        discs = [c.get_window_extent(r) for c in ax.patches if isinstance(c, Circle)]
        for t in ax.texts:
            if len(t.get_text()) == 1:
                box = t.get_window_extent(r)
                for d in discs:  # the point of the label's box nearest the disc's centre is outside the disc
                    cx, cy, rad = (d.x0 + d.x1) / 2, (d.y0 + d.y1) / 2, d.width / 2
                    nx, ny = min(max(cx, box.x0), box.x1), min(max(cy, box.y0), box.y1)
                    if (nx - cx) ** 2 + (ny - cy) ** 2 < rad**2:
                        return False
    return True


def _check_capture(seen: dict[str, list[dict[str, Any]]]) -> None:
    disc = seen["capture_ninegon_disc.png"][0]
    assert any("P ⊕ disc(r)" in t for t in disc["legend"])  # the dotted outline has its entry
    assert disc["labels_clear"]


def _check_cage(seen: dict[str, list[dict[str, Any]]]) -> None:
    for name in ("cage_tee_open.png", "cage_l_bracket_caged.png", "cage_region_tee_open.png"):
        v = seen[name][0]
        assert v["legend"] and all(v["xlabels"][:1]) and all(v["ylabels"][:1]), name
        assert {"a", "b", "c"} <= set(v["texts"]), name  # robot names at the robots
    region = seen["cage_region_tee_open.png"][0]["legend"]
    assert any("escapes" in t for t in region) and any("overlaps the part" in t for t in region)  # pink and white explained


def _check_energy(seen: dict[str, list[dict[str, Any]]]) -> None:
    for v in (v for vs in seen.values() for v in vs):
        assert v["legend"] and any(t.startswith("field g = ") for t in v["texts"])  # the arrow is labelled
    assert any("not shortened" in t for t in seen["energy.png"][0]["legend"])  # what a loop in the path is
    assert any("would overlap the part" in t for t in seen["energy_map.png"][0]["legend"])  # the invalid pixels


def _check_grasps(seen: dict[str, list[dict[str, Any]]]) -> None:
    rect = seen["rect.png"][0]
    assert "rectangle: 1 form-closure tuple" in rect["titles"]
    assert rect["axes0_height_share"] > 0.45  # the panel fills the picture, not a band of whitespace


def _check_ropes(seen: dict[str, list[dict[str, Any]]]) -> None:
    v = seen["ropes_pockets.png"][0]
    assert not v["legend0_over_axes0"]  # beside the part, not over it
    assert not any("reach past" in t or "first edge hit" in t for t in v["legend"])  # not drawn for this vertex


def _check_validation(seen: dict[str, list[dict[str, Any]]]) -> None:
    margins = seen["margins.png"]
    erickson, cage = margins[0], margins[1]
    assert "verify_cage" not in erickson["xlabels"][0] and "capture-region boundary" in erickson["xlabels"][0]
    assert "verify_cage" in cage["xlabels"][0]
    for m in margins:
        assert m["titles"][0].startswith("margins of ") and "samples" in m["titles"][0]  # every sample is drawn
    powers = seen["power.png"]
    assert "capture-region" not in powers[1]["xlabels"][0] and "verify_cage" in powers[1]["xlabels"][0]
    assert any("captured samples" in t for t in powers[0]["legend"])  # the green bars
    worst = seen["worst_contradiction.png"][0]
    assert worst["xlabels"][0] and worst["ylabels"][0] and any(t.startswith("robots a, b, c") for t in worst["legend"])


def _check_trajectory(seen: dict[str, list[dict[str, Any]]]) -> None:
    v = seen["trial.png"][0]
    assert v["xlabels"][0] and v["ylabels"][0] and any(t.startswith("robots") for t in v["legend"])


CHECKS: dict[str, Callable[[dict[str, list[dict[str, Any]]]], None]] = {
    "capture": _check_capture, "cage": _check_cage, "energy": _check_energy, "grasps": _check_grasps,
    "ropes": _check_ropes, "validation": _check_validation, "trajectory": _check_trajectory,
}


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_every_picture_is_clean(family: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The generic checks on every figure, then what issue 20 §6 found wrong in this family."""
    modules, steps = FAMILIES[family]
    found: dict[str, list[str]] = {}
    seen: dict[str, list[dict[str, Any]]] = {}
    drawn_by: set[str] = set()
    real = matplotlib.figure.Figure.savefig

    def savefig(self: Any, fname: Any, *a: Any, **k: Any) -> Any:
        name = Path(str(fname)).name
        found[name] = figure_problems(self)
        seen.setdefault(name, []).append(_summary(self))
        for frame in inspect.stack()[1:12]:
            name = frame.frame.f_globals.get("__name__", "")
            if name.startswith("cagesim.plots.") and name != "cagesim.plots.common":
                drawn_by.add(name.rsplit(".", 1)[1])
        return real(self, fname, *a, **k)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", savefig)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for step in steps:
            step(tmp_path)
    legend_warnings = [str(w.message) for w in caught if "legend" in str(w.message).lower()]
    assert legend_warnings == []
    assert found, "no picture was drawn"
    assert modules <= drawn_by, (modules, drawn_by)
    assert {name: p for name, p in found.items() if p} == {}
    for name in found:
        assert (pngs := list(tmp_path.rglob(name))) and pngs[0].stat().st_size > 0
    if family in CHECKS:
        CHECKS[family](seen)


# ------------------------------------------------------------------ the check can fail
def _fig() -> tuple[Any, Any]:
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], [0, 1], label="a line")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    return fig, ax


def _defects() -> dict[str, tuple[Callable[[Any, Any], None], str]]:
    from matplotlib.patches import Circle, Polygon

    def empty_legend(fig: Any, ax: Any) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ax.legend(handles=[])

    return {
        "empty legend": (empty_legend, "empty legend"),
        "title wider than the figure": (lambda fig, ax: ax.set_title("a very long title " * 6), "outside the figure"),
        "suptitle wider than the figure": (lambda fig, ax: fig.suptitle("x" * 120), "outside the figure"),
        "label half over the frame": (lambda fig, ax: ax.annotate("a", (0.99, 0.5), textcoords="offset points", xytext=(5, 5)),
                                      "sticks out of the axes"),
        "shape past the view": (lambda fig, ax: ax.add_patch(Polygon([[0.5, 0.5], [1.8, 0.5], [1.0, 0.9]])), "runs past the axes"),
        "disc past the view": (lambda fig, ax: ax.add_patch(Circle((0.5, -0.1), 0.2)), "runs past the axes"),
        "line past the view": (lambda fig, ax: ax.plot([0.2, 0.4], [0.5, 1.5]), "runs past the axes"),
        "legend outside the figure": (lambda fig, ax: ax.legend(loc="upper left", bbox_to_anchor=(1.4, 1.0)), "legend outside the figure"),
        "image past the view": (lambda fig, ax: ax.imshow(np.zeros((2, 2)), extent=(0, 2, 0, 1), aspect="auto"), "runs past the axes"),
    }


@pytest.mark.parametrize("defect", sorted(_defects()))
def test_the_check_catches_each_defect(defect: str) -> None:
    make, words = _defects()[defect]
    fig, ax = _fig()
    assert figure_problems(fig) == []  # the clean figure passes
    make(fig, ax)
    problems = figure_problems(fig)
    plt.close(fig)
    assert len(problems) == 1 and words in problems[0], problems


def test_what_may_run_past_its_axes_is_allowed() -> None:
    """Axes-fraction texts and arrows, axhline/axvline, and shapes marked MAY_CLIP (a zoom)."""
    from matplotlib.patches import Polygon

    fig, ax = _fig()
    ax.text(0.5, -0.07, "below the axes, in axes fractions", transform=ax.transAxes, ha="center")
    ax.axhline(0.5)
    ax.add_patch(Polygon([[0.5, 0.5], [3.0, 0.5], [1.0, 0.9]], gid=MAY_CLIP))
    ax.legend(loc="upper left")
    assert figure_problems(fig) == []
    plt.close(fig)


def test_the_gif_text_is_readable_with_axis_names(tmp_path: Path) -> None:
    """The GIF's title, ticks and axis names use a 13-15 px font (was Pillow's 11 px bitmap font,
    unreadable), the title wraps inside the image, and both axes are named."""
    from PIL import Image

    from cagesim.plots.trajectory import animate_trajectory

    V = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    poses = np.array([[0.5, 0.5, 0.0], [0.6, 0.5, 0.1], [0.7, 0.6, 0.2]])
    title = "a title long enough to need two lines in a picture of this size: " * 2
    p = animate_trajectory(tmp_path / "t.gif", V, np.array([[-0.1, 0.5]]), 0.1, poses, np.arange(3.0), title=title, labels=["a"])
    rgb = np.asarray(Image.open(p).convert("RGB")).astype(int)
    ink = rgb.sum(axis=2) < 200  # black text and lines
    rows = np.flatnonzero(ink[:60].any(axis=1))
    assert len(rows) and rows.max() - rows.min() >= 28  # two title lines, each ~15 px
    first = rows[rows <= rows.min() + 20]
    assert first.max() - first.min() >= 9  # one line of the title: letters at least 10 px tall
    bottom = ink[-24:, :]
    assert bottom.sum() > 100  # "x (scenario units)" under the axis
    left = ink[:, :24]
    assert left.sum() > 100  # "y (scenario units)", rotated, left of the ticks
    assert ink[:, -2:].sum() == 0  # nothing runs off the right edge
