"""``cagesim demo``: the quick-start demonstration.

For now it computes and draws the capture region of the default scenario
(:func:`cagesim.paths.default_scenario`, the nine-gon). Later stages extend
:func:`run_demo`: it returns a dict of everything it produced, so further steps
(e.g. physics validation) can add their own keys and files.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from ..console import console, err_console, print_json
from ..paths import LOGS, default_scenario
from ..scenario import Scenario
from .capture import summarize, summary_tables

__all__ = ["register", "run", "run_demo", "DEMO_RESOLUTION"]

#: Raster side of the demo's capture region (fast: well under a second).
DEMO_RESOLUTION = 256


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "demo",
        help="compute and draw the capture region of the default scenario",
        description=(
            "Quick-start demonstration: loads the default scenario (scenarios/ninegon.toml), computes the "
            "critical orientations and the capture region of a third robot, prints a summary and writes "
            "the picture demo_capture.png into the output folder."
        ),
    )
    p.add_argument("--out", type=Path, default=LOGS, metavar="DIR", help="output folder (default logs/)")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def run_demo(out_dir: str | Path = LOGS, scenario: str | Path | None = None) -> dict[str, Any]:
    """Run the demo into ``out_dir``; returns what it produced.

    Returns
    -------
    dict
        ``scenario`` (path), ``capture`` (the :func:`~cagesim.commands.capture.summarize`
        summary), ``files`` (name → path of every file written), ``seconds``.
    """
    t0 = time.perf_counter()
    out = Path(out_dir)
    path = Path(scenario) if scenario is not None else default_scenario()
    scn = Scenario.load(path)
    summary, _, _ = summarize(scn, DEMO_RESOLUTION, None, out / "demo_capture.png")
    return {
        "scenario": str(path),
        "capture": summary,
        "files": {"capture_png": summary["png"]},
        "seconds": time.perf_counter() - t0,
    }


def run(args: argparse.Namespace) -> int:
    result = run_demo(args.out)
    if args.json:
        print_json(result)
        return 0
    for t in summary_tables(result["capture"]):
        console.print(t)
    for name, p in result["files"].items():
        console.print(f"wrote {p}")
    err_console.print(f"demo finished in {result['seconds']:.2f} s")
    return 0
