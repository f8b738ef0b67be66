"""Pictures say what they show: legends name every kind of mark, empty results are said,
titles match what is drawn (issue 10). Checked on the matplotlib artists, not on pixels."""

from __future__ import annotations

import json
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
    assert "reach past j (clearance)" in texts and "first edge hit (shadow)" in texts and f"vertex {j}" in texts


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
