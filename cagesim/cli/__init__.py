"""The ``cagesim`` command line: one module per subcommand under :mod:`cagesim.cli.commands`.

:func:`main` here is the console script's entry point (``cagesim`` and ``python -m cagesim``):
:func:`cagesim.cli.main.main` plus a prompt end after Ctrl-C.
"""

from __future__ import annotations

import os
import sys
from typing import Sequence

from cagesim.cli.main import main as _run

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; after Ctrl-C (exit code 130) end the process at once.

    Every output file is finalised by then (logs, tiles: on every exit path); what is left
    is the interpreter's own exit, whose hooks join the threads of process pools and stop a
    private Ray instance gracefully — seconds, or a hang when a pool's feeder thread was
    interrupted mid-write. ``os._exit`` skips them (a private Ray instance's processes share
    the driver's fate and stop with it). Scripts calling :func:`cagesim.cli.main.main`
    directly get the exit code back instead.
    """
    code = _run(argv)
    if code == 130:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    return code
