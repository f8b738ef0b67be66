"""The ``cagesim`` command line: one module per subcommand under :mod:`cagesim.cli.commands`."""

from cagesim.cli.main import main

__all__ = ["main"]
