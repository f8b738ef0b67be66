"""The ``cagesim`` console script.

Exit codes: 0 success, 1 internal error, 2 bad input (one line on stderr, no
traceback), 130 interrupted by Ctrl-C. Set ``CAGESIM_DEBUG=1`` to see tracebacks.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
from typing import Any, Sequence

from analytic import GeometryError
from cagesim.cli.commands import COMMANDS
from cagesim.cli.console import err_console
from cagesim.errors import UsageError
from cagesim.scenario import ScenarioError

__all__ = ["main", "build_parser"]

#: Errors that mean "the input was bad" (exit code 2).
BAD_INPUT: tuple[type[BaseException], ...] = (
    GeometryError,
    ScenarioError,
    UsageError,
    FileNotFoundError,
    IsADirectoryError,
    NotADirectoryError,
    PermissionError,
)

_OS_ERROR_WORDS = {
    FileNotFoundError: "no such file",
    IsADirectoryError: "is a directory, expected a file",
    NotADirectoryError: "not a directory",
    PermissionError: "permission denied",
}


#: A value of an X,Y option that starts with a minus sign: ``-1.03,0.01``, ``-1e-3,2``, ``-.5,-.5``.
_NEGATIVE_TUPLE = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?,")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")

    def _parse_optional(self, arg_string: str) -> Any:
        # argparse takes "-1.03,0.01" for an option (it is not one number); every X,Y /
        # XMIN,YMIN,XMAX,YMAX option of cagesim accepts negative coordinates after a space
        if _NEGATIVE_TUPLE.match(arg_string):
            return None
        return super()._parse_optional(arg_string)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available subcommand registered."""
    from cagesim._version import __version__

    parser = _Parser(
        prog="cagesim",
        description="Physics-validated caging simulator for planar parts.",
    )
    parser.add_argument("--version", action="version", version=f"cagesim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"cagesim.cli.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"cagesim.cli.commands.{name}":
                continue
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (the console script exits with it)."""
    debug = bool(os.environ.get("CAGESIM_DEBUG"))
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        return int(args.func(args) or 0)
    except BAD_INPUT as exc:
        if debug:
            raise
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if isinstance(exc, OSError) and exc.filename:
            msg = f"{_OS_ERROR_WORDS.get(type(exc), exc.strerror)}: {exc.filename}"
        err_console.print(f"cagesim: error: {msg}", markup=False, highlight=False, soft_wrap=True)
        return 2
    except KeyboardInterrupt:
        err_console.print("cagesim: interrupted", markup=False)
        return 130
    except SystemExit as exc:  # --help / --version
        return int(exc.code or 0)
    except Exception as exc:  # noqa: BLE001 - the CLI's last line of defence
        if debug:
            raise
        err_console.print(
            f"cagesim: internal error: {type(exc).__name__}: {exc} (set CAGESIM_DEBUG=1 for a traceback)",
            markup=False,
            soft_wrap=True,
        )
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
