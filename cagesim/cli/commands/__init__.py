"""One module per ``cagesim`` subcommand.

Each module defines ``register(subparsers) -> argparse.ArgumentParser`` which adds
its parser and sets ``func`` (``func(args) -> int``, the exit code) as a default.
"""

from __future__ import annotations

#: Subcommands in the order ``cagesim --help`` lists them.
COMMANDS: tuple[str, ...] = ("demo", "capture", "classify", "simulate", "validate", "review", "grasps", "ropes", "cage", "energy", "quality", "plan", "import_", "dataset")
