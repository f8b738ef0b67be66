"""Pictures say what they show: legends name every kind of mark, empty results are said,
titles match what is drawn (issue 10). Checked on the matplotlib artists, not on pixels."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import pytest

from analytic import convex_ropes, parallel_jaw_grasps
from cagesim.cli.main import main
from cagesim.cli.paths import SCENARIOS
from cagesim.scenario import Scenario


def legend_texts(ax) -> list[str]:  # noqa: ANN001
    leg = ax.get_legend()
    return [t.get_text() for t in leg.get_texts()] if leg else []


def ropes_of(name: str):  # noqa: ANN201
    return convex_ropes(Scenario.load(SCENARIOS / "ropes" / f"{name}.toml").polygon)


def test_ropes_legend_names_clearance_marks() -> None:
    from cagesim.plots.ropes import default_vertex, draw_ropes

    R = ropes_of("comb")
    fig, ax = plt.subplots()
    j = draw_ropes(ax, R, default_vertex(R))
    ax.legend()
    texts = legend_texts(ax)
    plt.close(fig)
    assert R.visible[j]
    assert f"reach past {j} (clearance)" in texts and "first edge hit (shadow)" in texts and f"vertex {j}" in texts


def test_ropes_on_a_hidden_vertex_says_so(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    R = ropes_of("pockets")
    hidden = [int(j) for j in range(R.n) if not R.visible[j]]
    assert hidden
    png = tmp_path / "p.png"
    assert main(["ropes", str(SCENARIOS / "ropes" / "pockets.toml"), "--vertex", str(hidden[0]), "--png", str(png)]) == 0
    out = capsys.readouterr().out
    assert f"vertex {hidden[0]} is hidden" in out and png.stat().st_size > 0
    from cagesim.plots.ropes import draw_ropes

    fig, ax = plt.subplots()
    draw_ropes(ax, R, hidden[0])
    ax.legend()
    texts = legend_texts(ax)
    notes = [t.get_text() for t in ax.texts]
    plt.close(fig)
    assert any("hidden" in t for t in texts) and any("no convex rope" in t for t in notes)


def test_jaw_grasps_are_numbered_in_a_legend() -> None:
    from cagesim.plots.ropes import draw_grasps

    R = ropes_of("fig1_virtual")
    G = parallel_jaw_grasps(R)
    fig, ax = plt.subplots()
    draw_grasps(ax, R, G, verdicts=[True] * len(G))
    texts = legend_texts(ax)
    plt.close(fig)
    assert len(G) >= 2
    for k in range(len(G)):
        assert any(t.startswith(f"#{k + 1} ") for t in texts)
    assert "contacts" in texts


def _captured_figure(monkeypatch: pytest.MonkeyPatch, module) -> list:  # noqa: ANN001
    figs: list = []
    real = module.save

    def keep(fig, path, *a, **k):  # noqa: ANN001, ANN002, ANN003, ANN202
        figs.append((fig, [(ax.get_title(), [t.get_text() for t in ax.texts]) for ax in fig.axes],
                     [t.get_text() for leg in fig.legends for t in leg.get_texts()]))
        return real(fig, path, *a, **k)

    monkeypatch.setattr(module, "save", keep)
    return figs


def test_grasp_picture_without_grasps_says_so(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import cagesim.plots.grasps as mod
    from analytic import second_order_grasps

    figs = _captured_figure(monkeypatch, mod)
    P = Scenario.load(SCENARIOS / "grasps" / "rectangle.toml").polygon
    gs = second_order_grasps(P)
    assert len(gs) == 0
    mod.plot_grasps(gs, [], tmp_path / "none.png", title="rectangle: 0 second-order tuples")
    (fig, axes, _), = figs
    title, texts = axes[0]
    assert "no grasps" in title and "no grasps" in texts
    assert len(axes[0]) and fig.axes[0].patches  # the polygon is drawn


@pytest.mark.parametrize(("name", "kind", "zoom"), [("fig10", "line", True), ("rectangle", "form-closure", False)])
def test_grasp_pictures_have_a_legend_and_fig10_a_zoom(
    name: str, kind: str, zoom: bool, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import cagesim.plots.grasps as mod

    figs = _captured_figure(monkeypatch, mod)
    assert main(["grasps", str(SCENARIOS / "grasps" / f"{name}.toml"), "--kind", kind, "--sample", "2",
                 "--png", str(tmp_path / "g.png")]) == 0
    (_, axes, legend), = figs
    assert "finger (point contact)" in legend and "inward normal" in legend
    if kind == "line":
        assert {"concurrency region", "normal lines", "their common point", "line contact (hull edge)"} <= set(legend)
    assert any("zoom on the part" in title for title, _ in axes) is zoom


def test_capture_maps_show_the_robots_and_the_title_says_what_is_tiny(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """disc64's picture said '2 components' with one lens visible; the surface maps had no robots."""
    import cagesim.plots.capture as mod
    from analytic import CaptureProblem, capture_region

    figs = _captured_figure(monkeypatch, mod)
    s = Scenario.load(SCENARIOS / "disc64.toml")
    region = capture_region(CaptureProblem(s.polygon, s.a, s.b, radius=s.radius), resolution=256)  # the CLI's
    mod.plot_capture(region, tmp_path / "c.png", name="disc64")
    (fig, axes, _), = figs
    titles = [t for t, _ in axes]
    assert region.components == 2 and region.specks > 0
    assert "2 components (1 tiny, ringed)" in titles[0] and f"{region.specks} specks" in titles[0]
    for ax in fig.axes[:3]:  # every panel draws a and b, labelled, and inside its view
        texts = {t.get_text(): t.xy for t in ax.texts if hasattr(t, "xy")}
        assert {"a", "b"} <= set(texts)
        x0, x1 = ax.get_xlim()
        y0, y1 = ax.get_ylim()
        for name in "ab":
            x, y = texts[name]
            assert x0 <= x <= x1 and y0 <= y <= y1
        assert ax.get_xlabel() and ax.get_ylabel()


def test_agreement_picture_shows_the_whole_polygon_and_says_the_radius(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import numpy as np

    import cagesim.plots.validation as mod
    from analytic import Polygon
    from cagesim.validation.report import SamplePoint

    figs = _captured_figure(monkeypatch, mod)
    P = Polygon.regular(6, 1.0)
    robots = np.array([[-1.05, 0.0], [1.05, 0.0]])
    pts = [SamplePoint(index=0, c=(0.0, 1.2), captured=False, escape_kind="translation", margin=0.1, phi=None,
                       psi=None, angle_tolerance=0.0)]
    mod.plot_agreement(tmp_path / "a.png", P, robots, 0.05, pts, {0: "free_found"}, (-0.5, 0.5, 0.5, 1.5))
    (fig, _, _), = figs
    ax = fig.axes[0]
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    lo, hi = P.vertices.min(axis=0), P.vertices.max(axis=0)
    assert x0 <= lo[0] and hi[0] <= x1 and y0 <= lo[1] and hi[1] <= y1  # the domain alone clipped it
    labels = legend_texts(ax)
    assert any("physics radius r = 0.05" in t for t in labels)
    assert ax.get_xlabel() and ax.get_ylabel()


def test_trial_gif_has_axes_region_and_a_sensible_size(tmp_path: Path) -> None:
    import numpy as np
    from PIL import Image

    from cagesim.plots.trajectory import animate_trajectory

    V = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    poses = np.array([[0.5, 0.5, 0.0], [0.6, 0.5, 0.1], [0.7, 0.6, 0.2]])
    ring = np.array([[1.2, 0.0], [1.6, 0.0], [1.6, 0.4]])
    p = animate_trajectory(tmp_path / "t.gif", V, np.array([[-0.1, 0.5]]), 0.1, poses, np.arange(3.0), title="t",
                           region=[ring])
    im = Image.open(p)
    assert im.n_frames == 3 and max(im.size) >= 600
    rgb = np.asarray(im.convert("RGB"))
    green = np.all(rgb == np.array([0x2E, 0x7D, 0x32]), axis=2)  # COLORS["good"]: the region's outline
    assert green.sum() > 50


def test_review_gif_of_a_validation_trial_says_trajectories_are_for_findings(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "v.mcap"
    assert main(["validate", str(SCENARIOS / "ninegon.toml"), "--samples", "6", "--trials", "1", "--workers", "1",
                 "--max-time", "0.5", "--log", str(log), "--report", str(tmp_path / "r"), "--json"]) == 0
    capsys.readouterr()
    assert main(["review", str(log), "--trial", "0", "--gif", str(tmp_path / "g.gif")]) == 0
    err = capsys.readouterr().err
    assert "no logged trajectory" in err and "only for findings" in err
