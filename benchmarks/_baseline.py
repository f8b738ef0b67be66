"""Old code beside new in one benchmark run: the tree of a git revision, and a way to time it.

A benchmark that reports a speed-up prints the old code's figure next to the new one, measured
in the same run on the same machine (a figure quoted from an older note is not comparable on
a busy machine). :func:`baseline_tree` extracts the ``analytic`` and ``cagesim`` packages of a
revision (``git archive``) into a cache directory once; :func:`run_baseline` runs a Python
snippet there in a subprocess, with that tree first on ``sys.path``, and returns what the
snippet printed as JSON on its last line.

    from _baseline import run_baseline
    old = run_baseline("d30c859", "import json; ...; print(json.dumps(figures))")

The default revision is :data:`BASELINE`, the last commit before this round of speed work.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["BASELINE", "baseline_tree", "run_baseline"]

REPO = Path(__file__).resolve().parents[1]
#: The revision the speed goals of issue 17 were measured against (main at the end of stop 10).
BASELINE = "d30c859"


def baseline_tree(ref: str = BASELINE) -> Path:
    """A directory holding ``analytic/``, ``cagesim/``, ``scenarios/`` and ``benchmarks/`` of ``ref``.

    Extracted once per full commit hash under the temporary directory; raises
    ``subprocess.CalledProcessError`` when ``ref`` is not a revision of this repository.
    """
    sha = subprocess.run(["git", "rev-parse", "--verify", f"{ref}^{{commit}}"], cwd=REPO, check=True, capture_output=True, text=True).stdout.strip()
    out = Path(tempfile.gettempdir()) / f"cagesim-baseline-{sha[:12]}"
    done = out / ".complete"
    if done.exists():
        return out
    out.mkdir(parents=True, exist_ok=True)
    archive = subprocess.run(["git", "archive", sha, "analytic", "cagesim", "scenarios", "benchmarks"], cwd=REPO, check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(out)], input=archive, check=True)
    done.write_text(sha + "\n")
    return out


def run_baseline(ref: str, code: str, timeout: float = 3600.0) -> Any:
    """Run ``code`` with the packages of ``ref`` importable first; return its last stdout line, parsed as JSON.

    The snippet runs in ``baseline_tree(ref)`` (so ``scenarios/…`` paths resolve there) with
    ``benchmarks/`` of that tree on the path as well. Its stderr passes through.
    """
    tree = baseline_tree(ref)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tree), str(tree / "benchmarks")])
    proc = subprocess.run([sys.executable, "-c", code], cwd=tree, env=env, check=True, stdout=subprocess.PIPE, text=True, timeout=timeout)
    lines = [ln for ln in proc.stdout.splitlines() if ln.strip()]
    if not lines:
        raise RuntimeError(f"the baseline snippet at {ref} printed nothing")
    return json.loads(lines[-1])
