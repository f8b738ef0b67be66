"""Draw the docs gallery: run every picture-drawing ``cagesim`` command on shipped scenarios.

Run from the repository root::

    python docs/gallery.py                 # every picture (a few minutes on two cores)
    python docs/gallery.py --only cage,energy
    python docs/gallery.py --markdown      # only rewrite docs/gallery.md from the list below

Each run below is a real command on a scenario of ``scenarios/``; it runs in a scratch folder (so
``logs/`` of the checkout is untouched) with this checkout's packages first on the path. Every
picture it draws is shrunk to at most :data:`MAX_WIDTH` pixels and stored as a 256-colour PNG in
``docs/img/gallery/`` (the committed pictures stay small; ``tests/test_docs.py`` checks the total),
and ``docs/gallery.md`` is written from the same list, so the page and the pictures cannot
disagree. A command that fails, or a picture that is not written, stops the script with exit 1.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "img" / "gallery"
PAGE = ROOT / "docs" / "gallery.md"
#: Widest stored picture, pixels (wider ones are scaled down, keeping the aspect ratio).
MAX_WIDTH = 1400
#: Longest a single command may run, seconds.
TIMEOUT = 900


@dataclass(frozen=True)
class Picture:
    """One picture a run draws: where the command writes it, its gallery name and caption."""

    source: str  # path relative to the scratch folder
    name: str  # stored as docs/img/gallery/<name>.png
    caption: str


@dataclass(frozen=True)
class Run:
    """One command (``cagesim`` arguments; ``{S}`` is the scenarios folder, ``{W}`` the scratch folder)."""

    group: str  # the gallery section (the command whose pictures these are)
    args: tuple[str, ...]
    pictures: tuple[Picture, ...]
    note: str = ""


RUNS: tuple[Run, ...] = (
    Run("demo", ("demo", "--out", "{W}/demo"), (
        Picture("demo/demo_capture.png", "demo_capture",
                "The capture region of the default scenario (scenarios/ninegon.toml), Fig. 7 style."),
        Picture("demo/demo_validation/agreement.png", "demo_agreement",
                "Every sampled position of c, coloured by agreement of theory and physics."),
        Picture("demo/demo_validation/margins.png", "demo_margins",
                "The samples' margins to the boundary of the capture region."),
        Picture("demo/demo_validation/power.png", "demo_power",
                "Escape discovery against margin (Wilson 95 % intervals), captured samples per band, times to escape."),
        Picture("demo/demo_validation/worst_contradiction.png", "demo_worst_contradiction",
                "The worst contradiction, re-simulated (the demo's one contradiction lies at margin 0.003 % D)."),
    )),
    Run("capture", ("capture", "{S}/ninegon.toml", "--png", "{W}/capture_ninegon.png"), (
        Picture("capture_ninegon.png", "capture_ninegon",
                "Capture region X, X⁰ dashed, and the first surface met by each point's canonical motions."),
    )),
    Run("capture", ("capture", "{S}/escape_angle.toml", "--png", "{W}/capture_escape_angle.png"), (
        Picture("capture_escape_angle.png", "capture_escape_angle",
                "Robots farther apart than the polygon is wide: both canonical motions reach an escape angle (Π′)."),
    )),
    Run("capture", ("capture", "{S}/ninegon_disc.toml", "--png", "{W}/capture_ninegon_disc.png"), (
        Picture("capture_ninegon_disc.png", "capture_ninegon_disc",
                "The nine-gon with disc robots of radius 0.05 D: the analysis runs on P ⊕ disc(r)."),
    )),
    Run("classify", ("classify", "{S}/ninegon.toml", "--c", "0.6,0.9"), (),
        note="prints its verdict in words; draws no picture"),
    Run("simulate", ("simulate", "{S}/ninegon.toml", "--c", "0.57,1.16", "--trials", "2", "--max-time", "6",
                     "--log", "{W}/nine.mcap"), (), note="draws no picture; `review` draws its trials"),
    Run("review", ("review", "{W}/nine.mcap", "--trial", "0", "--png", "{W}/trial0.png"), (
        Picture("trial0.png", "review_trial",
                "One trial of the simulate run above, its poses as fading outlines over the capture region."),
    ), note="`--gif FILE` animates the same trial (not stored here: the gallery keeps PNGs only)"),
    Run("validate", ("validate", "{S}/cage/tee_caged.toml", "--free", "others.0", "--samples", "40",
                     "--workers", "2", "--log", "{W}/tee.mcap", "--report", "{W}/tee_val"), (
        Picture("tee_val/agreement.png", "validate_cage_agreement",
                "A campaign judged by verify_cage (non-convex part, robot others.0 sampled): agreement per sample."),
        Picture("tee_val/margins.png", "validate_cage_margins",
                "The same campaign: certified margins of the samples."),
        Picture("tee_val/power.png", "validate_cage_power",
                "The same campaign: escape discovery by margin band."),
    )),
    Run("validate", ("validate", "{S}/energy/rectangle_two_fingers.toml", "--field", "0,-1", "--trials", "2",
                     "--workers", "2", "--log", "{W}/energy.mcap", "--report", "{W}/energy_val"), (
        Picture("energy_val/energy_campaign.png", "validate_energy_campaign",
                "An energy campaign: escape share against the injected energy, with the analytic bounds."),
    )),
    Run("grasps", ("grasps", "{S}/grasps/rectangle.toml", "--kind", "form-closure", "--sample", "4", "--check",
                   "--png", "{W}/grasps_rectangle.png"), (
        Picture("grasps_rectangle.png", "grasps_rectangle_form_closure",
                "Form-closure grasps of a rectangle with four fingers, checked in physics."),
    )),
    Run("grasps", ("grasps", "{S}/grasps/triangle.toml", "--kind", "second-order", "--png", "{W}/grasps_triangle.png"), (
        Picture("grasps_triangle.png", "grasps_triangle_second_order",
                "Second-order immobility of the triangle with three fingers: concurrency region and normal lines."),
    )),
    Run("grasps", ("grasps", "{S}/grasps/fig10.toml", "--kind", "line", "--png", "{W}/grasps_fig10.png"), (
        Picture("grasps_fig10.png", "grasps_fig10_line",
                "Line grasps of the paper's Fig. 10, with a zoom on the part."),
    )),
    Run("ropes", ("ropes", "{S}/ropes/pockets.toml", "--vertex", "4", "--png", "{W}/ropes_pockets.png"), (
        Picture("ropes_pockets.png", "ropes_pockets",
                "Visible and hidden vertices, the CCW and CW ropes and the view range of vertex 4."),
    )),
    Run("ropes", ("ropes", "{S}/ropes/comb.toml", "--png", "{W}/ropes_comb.png"), (
        Picture("ropes_comb.png", "ropes_comb", "The comb of Fig. 10: the quadratic case of the rope algorithm."),
    )),
    Run("ropes", ("ropes", "{S}/ropes/fig1_virtual.toml", "--grasps", "--check", "--png", "{W}/ropes_fig1.png"), (
        Picture("ropes_fig1.png", "ropes_fig1_grasps", "Fig. 1: parallel-jaw grasps on two virtual surfaces, checked in physics."),
    )),
    Run("cage", ("cage", "{S}/cage/l_bracket_caged.toml", "--png", "{W}/cage_l_bracket.png"), (
        Picture("cage_l_bracket.png", "cage_l_bracket_caged", "A captured non-convex part: the proof's free cells."),
    )),
    Run("cage", ("cage", "{S}/cage/tee_open.toml", "--region", "24", "--workers", "2", "--png", "{W}/cage_tee.png"), (
        Picture("cage_tee.png", "cage_tee_open", "An escaping part: the escape path found by verify_cage."),
        Picture("logs/cage_region_tee_open.png", "cage_region_tee_open",
                "--region 24: the placements of one more robot that cage the tee."),
    )),
    Run("energy", ("energy", "{S}/energy/rectangle_two_fingers.toml", "--png", "{W}/energy_rect.png"), (
        Picture("energy_rect.png", "energy_rectangle_two_fingers",
                "A rectangle on two fingers under gravity: the start and the saddle pose of the cheapest escape."),
    )),
    Run("energy", ("energy", "{S}/energy/rectangle_two_fingers.toml", "--map", "8", "--png", "{W}/energy_rect_map.png"), (
        Picture("energy_rect_map.png", "energy_rectangle_map", "The same, over the 8 × 8 map of the escape energy over one finger's placements."),
    )),    Run("quality", ("quality", "{S}/quality/square_ring.toml", "--png", "{W}/quality_square_ring.png"), (
        Picture("quality_square_ring.png", "quality_square_ring",
                "A square in a ring of four discs: the widest escape path, its bottleneck pose and the robots grown by the certified clearance."),
    )),
    Run("plan", ("plan", "{S}/cage/tee_open.toml", "--robots", "3", "--budget", "12", "--top", "2", "--out", "{W}/plan_tee",
                 "--png", "{W}/plan_tee.png"), (
        Picture("plan_tee.png", "plan_tee_open",
                "cagesim plan: the two best placements of three robots around the tee, each robot free to move within its dashed disc."),
    )),
    Run("import", ("import", "{S}/parts/bracket.svg", "--id", "bracket", "--out", "{W}/bracket.toml"), (),
        note="draws nothing: it writes the polygon file and prints the error bound"),
    Run("dataset", ("dataset", "{S}/grasps/triangle.toml", "--robots", "3", "--per-part", "8", "--out", "{W}/ds"), (),
        note="draws nothing yet: it writes Parquet shards and a text card"),
)

GROUPS = ("demo", "capture", "classify", "simulate", "review", "validate", "grasps", "ropes", "cage", "energy", "quality", "plan", "import", "dataset")


def shown(args: tuple[str, ...]) -> str:
    """The command as a reader types it in the checkout (scratch paths shown under ``logs/``)."""
    words = []
    for a in args:
        a = a.replace("{S}", "scenarios").replace("{W}/", "logs/")
        words.append(a)
    return "cagesim " + " ".join(words)


def render_markdown() -> str:
    """The text of ``docs/gallery.md`` (a pure function of :data:`RUNS`)."""
    lines = [
        "# Gallery",
        "",
        "The pictures each command draws, made by `python docs/gallery.py` on the shipped scenarios",
        "(the script runs the commands shown, then stores each picture shrunk to 256 colours).",
        "Every command writes its pictures where its `--png` / `--out` / `--report` option says",
        "(default `logs/`); the guide page of each command says what the marks mean.",
        "",
    ]
    for group in GROUPS:
        runs = [r for r in RUNS if r.group == group]
        if not runs:
            continue
        lines += [f"## {group}", ""]
        for run in runs:
            lines += ["```bash", shown(run.args), "```", ""]
            if run.note:
                lines += [f"({run.note})", ""]
            for pic in run.pictures:
                lines += [
                    f"```{{figure}} img/gallery/{pic.name}.png",
                    f":alt: {pic.caption}",
                    "",
                    pic.caption,
                    "```",
                    "",
                ]
    return "\n".join(lines).rstrip("\n") + "\n"


def shrink(src: Path, dst: Path) -> None:
    """Store ``src`` as a palette PNG at most :data:`MAX_WIDTH` wide."""
    from PIL import Image

    with Image.open(src) as im:
        im = im.convert("RGB")
        if im.width > MAX_WIDTH:
            im = im.resize((MAX_WIDTH, round(im.height * MAX_WIDTH / im.width)), Image.Resampling.LANCZOS)
        im = im.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        dst.parent.mkdir(parents=True, exist_ok=True)
        im.save(dst, optimize=True)


def run_all(only: set[str] | None) -> int:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
    with tempfile.TemporaryDirectory(prefix="cagesim-gallery-") as tmp:
        work = Path(tmp)
        for run in RUNS:
            if only and run.group not in only and not (run.group == "review" and "simulate" in only):
                continue
            argv = [a.replace("{S}", str(ROOT / "scenarios")).replace("{W}", str(work)) for a in run.args]
            t0 = time.perf_counter()
            proc = subprocess.run([sys.executable, "-m", "cagesim", *argv], cwd=work, env=env,
                                  capture_output=True, text=True, timeout=TIMEOUT)
            took = time.perf_counter() - t0
            if proc.returncode != 0:
                print(f"FAILED ({proc.returncode}): {shown(run.args)}\n{proc.stderr[-2000:]}", file=sys.stderr)
                return 1
            for pic in run.pictures:
                src = work / pic.source
                if not src.is_file():
                    print(f"MISSING: {shown(run.args)} did not write {pic.source}", file=sys.stderr)
                    return 1
                dst = OUT / f"{pic.name}.png"
                shrink(src, dst)
                print(f"{dst.relative_to(ROOT)}  {dst.stat().st_size / 1024:.0f} KiB")
            print(f"  {took:.1f} s  {shown(run.args)}")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", help="comma list of groups: " + ", ".join(GROUPS))
    ap.add_argument("--markdown", action="store_true", help="only rewrite docs/gallery.md")
    args = ap.parse_args(argv)
    PAGE.write_text(render_markdown(), encoding="utf-8")
    print(f"wrote {PAGE.relative_to(ROOT)}")
    if args.markdown:
        return 0
    only = set(args.only.split(",")) if args.only else None
    if only and not only <= set(GROUPS):
        print(f"--only: unknown group(s) {sorted(only - set(GROUPS))}; choose from {', '.join(GROUPS)}", file=sys.stderr)
        return 2
    rc = run_all(only)
    total = sum(p.stat().st_size for p in OUT.glob("*.png"))
    print(f"gallery: {len(list(OUT.glob('*.png')))} pictures, {total / 1e6:.2f} MB")
    return rc


if __name__ == "__main__":
    raise SystemExit(main())
