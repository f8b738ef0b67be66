"""``cagesim demo``: the quick-start demonstration.

It computes and draws the capture region of the default scenario
(:func:`cagesim.cli.paths.default_scenario`, the nine-gon), then runs a small
validation campaign on it (:func:`cagesim.validation.run.validate`: the scenario's
:data:`DEMO_SAMPLES` samples of c (stress trials on), :data:`DEMO_TRIALS` theory-free trial each plus one certificate
replay per uncaptured sample, on all cores) into ``demo.mcap`` and a report
folder ``demo_validation/`` with pictures. :func:`run_demo` returns a dict of
everything it produced.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from cagesim.cli.commands.capture import summarize, summary_tables
from cagesim.cli.console import console, err_console, print_json
from cagesim.cli.paths import LOGS, default_scenario
from cagesim.scenario import Scenario

__all__ = ["register", "run", "run_demo", "DEMO_RESOLUTION", "DEMO_TRIALS", "DEMO_SAMPLES"]

#: Raster side of the demo's capture region (fast: well under a second).
DEMO_RESOLUTION = 256
#: Theory-free shaking trials per sample in the demo's validation campaign.
DEMO_TRIALS = 1
#: Samples of c drawn by the demo's campaign (most near the region boundary, all of those valid).
DEMO_SAMPLES = 200


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "demo",
        help="capture region of the default scenario, then a small physics validation campaign",
        description=(
            "Quick-start demonstration: loads the default scenario (scenarios/ninegon.toml), computes the "
            "critical orientations and the capture region of a third robot, prints a summary and writes "
            "the picture demo_capture.png into the output folder; then validates the region in physics "
            "(a few hundred positions of c, shaken on all cores) into demo.mcap and demo_validation/."
        ),
    )
    p.add_argument("--out", type=Path, default=LOGS, metavar="DIR", help="output folder (default logs/)")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def run_demo(
    out_dir: str | Path = LOGS,
    scenario: str | Path | None = None,
    validation: bool = True,
    progress: bool = False,
) -> dict[str, Any]:
    """Run the demo into ``out_dir``; returns what it produced.

    Parameters
    ----------
    validation : bool
        Also run the validation campaign (``demo.mcap``, ``demo_validation/``).
    progress : bool
        Progress bar for the campaign (stderr).

    Returns
    -------
    dict
        ``scenario`` (path), ``capture`` (the :func:`~cagesim.cli.commands.capture.summarize`
        summary), ``validation`` (the :class:`~cagesim.validation.run.ValidationReport`, when
        run), ``files`` (name → path of every file written), ``seconds``.
    """
    t0 = time.perf_counter()
    out = Path(out_dir)
    path = Path(scenario) if scenario is not None else default_scenario()
    scn = Scenario.load(path)
    summary, _, _ = summarize(scn, DEMO_RESOLUTION, None, out / "demo_capture.png")
    result: dict[str, Any] = {"scenario": str(path), "capture": summary, "files": {"capture_png": summary["png"]}}
    if validation:
        from cagesim.cli.commands.validate import run_validation
        from cagesim.validation.backends import make_backend

        log, folder = out / "demo.mcap", out / "demo_validation"
        with make_backend() as backend:
            result["validation"] = run_validation(
                scn, samples=DEMO_SAMPLES, trials=DEMO_TRIALS, backend=backend, log=log, report_dir=folder, progress=progress, stress=True
            )
        result["files"]["validation_log"] = str(log)
        for f in sorted(folder.iterdir()):
            result["files"][f"validation_{f.stem}"] = str(f)
    result["seconds"] = time.perf_counter() - t0
    return result


def run(args: argparse.Namespace) -> int:
    result = run_demo(args.out, progress=not args.json)
    if args.json:
        print_json(result)
        return 0
    for t in summary_tables(result["capture"]):
        console.print(t)
    if "validation" in result:
        from cagesim.cli.commands.validate import print_report

        print_report(result["validation"])
    for p in result["files"].values():
        console.print(f"wrote {p}")
    err_console.print(f"demo finished in {result['seconds']:.2f} s")
    return 0
