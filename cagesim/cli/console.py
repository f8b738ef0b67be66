"""Terminal output shared by every command: tables, JSON, progress bars.

Human output goes to stdout through :data:`console`; progress bars and messages
go to stderr so that ``--json`` output on stdout stays machine-readable.
"""

from __future__ import annotations

import argparse
import enum
import json
import math
import re
import sys
import threading
from contextlib import contextmanager
from typing import Any, Iterator, Sequence

import numpy as np
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    Task,
    TextColumn,
    TimeElapsedColumn,
)
from rich.table import Table
from rich.text import Text

__all__ = [
    "console",
    "err_console",
    "UsageError",
    "to_jsonable",
    "print_json",
    "table",
    "progress",
    "parse_point",
    "seed_arg",
    "ProgressBar",
]

from cagesim.errors import UsageError  # noqa: E402  (re-exported for the commands)
from cagesim.jsonable import to_jsonable  # noqa: E402


class _Console(Console):
    """rich's Console that never crops a line: a table wider than a narrow terminal is written
    whole (the terminal wraps it) instead of losing its last digits."""

    def print(self, *objects: Any, crop: bool = False, **kwargs: Any) -> None:  # type: ignore[override]
        super().print(*objects, crop=crop, **kwargs)


console = _Console(highlight=False, soft_wrap=False, emoji=False)
err_console = Console(stderr=True, highlight=False, emoji=False)



def print_json(obj: Any) -> None:
    """Write ``obj`` as indented JSON on stdout."""
    sys.stdout.write(json.dumps(to_jsonable(obj), indent=2, sort_keys=False) + "\n")
    sys.stdout.flush()


def table(title: str | None, columns: Sequence[str], rows: Sequence[Sequence[Any]]) -> Table:
    """A rich table with right-aligned numeric columns; print it with ``console.print``.

    Nothing is ever cut to "…": a column of numbers keeps the width of its widest number
    (the other columns fold their text onto more lines when the terminal is narrow).
    """
    t = Table(title=title, title_justify="left", header_style="bold")
    cells = [[_fmt(v) for v in r] for r in rows]
    for i, name in enumerate(columns):
        num = bool(rows) and all(isinstance(r[i], (int, float, np.number)) for r in rows)
        numeric_text = bool(rows) and all(_NUMBER.match(c[i]) for c in cells)
        if num or numeric_text:
            t.add_column(name, justify="right" if num else "left", no_wrap=True, overflow="fold",
                         min_width=max(len(c[i]) for c in cells))
        else:
            t.add_column(name, justify="left", overflow="fold")
    for r in cells:
        t.add_row(*r)
    return t


#: A cell that reads as a number (never to be cut): 0.1893, -1e-05, 0.922%, 1/2, ∞, —, 12.5 ms.
_NUMBER = re.compile(r"^\s*([-+−]?(\d[\d.,_]*([eE][-+]?\d+)?|\.\d+)(\s?(%|s|ms|°|rad))?|[-+]?∞|-|—|\d+\s?/\s?\d+)\s*$")


def _fmt(v: Any) -> str:
    if isinstance(v, enum.Enum):
        return str(v.value)
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.4g}"
    return str(v)


@contextmanager
def progress(total: int, description: str, *, enabled: bool = True) -> Iterator[Progress]:
    """A progress bar on stderr with done/total, elapsed time and ETA.

    Use ``bar.update(task_id, advance=1, info="...")``; the task id is ``bar.task_ids[0]``.
    Disabled (but still usable) when ``enabled`` is false.
    """
    bar = Progress(
        *_columns(),
        console=err_console,
        disable=not enabled,
        transient=False,
    )
    with bar:
        bar.add_task(description, total=total, info="")
        yield bar


class ProgressBar:
    """A progress bar on stderr driven by a library's progress callback; a context manager.

    Call it with ``(done, total, info, note)``: the bar appears on the first call (when the
    total is known), ``note`` (if any) is printed above it. Disabled: notes and bar are dropped.

    Examples
    --------
    >>> with ProgressBar("demo", enabled=False) as bar:
    ...     bar(1, 2, "escapes 0")
    """

    def __init__(self, description: str, *, enabled: bool = True) -> None:
        self.description = description
        self.enabled = enabled
        self._bar: Progress | None = None
        self._lock = threading.Lock()  # tile runners call back from their pool's thread

    def __enter__(self) -> "ProgressBar":
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        with self._lock:
            if self._bar is not None:
                if exc_type is None:  # the work is done, even when it ended before its budget
                    task = self._bar.tasks[0]
                    self._bar.update(task.id, completed=task.total)
                self._bar.stop()
                self._bar = None

    def __call__(self, done: int, total: int, info: str = "", note: str = "") -> None:
        if not self.enabled:
            return
        with self._lock:
            if note:
                err_console.print(note, markup=False)
            if self._bar is None:
                self._bar = Progress(*_columns(), console=err_console, transient=False)
                self._bar.start()
                self._bar.add_task(self.description, total=total, info="")
            self._bar.update(self._bar.task_ids[0], completed=done, total=total, info=info)


class AverageRemainingColumn(ProgressColumn):
    """ETA from the average rate since the bar started: ``elapsed · (total − done) / done``.

    rich's own ``TimeRemainingColumn`` divides by the speed of the last 30 s of updates, so
    two tiles finishing a moment apart after seven minutes read as "ETA 0:00:01"; the
    average over the whole run does not jump like that, and it grows while nothing finishes.
    """

    max_refresh = 0.5

    def render(self, task: Task) -> Text:
        elapsed = task.finished_time if task.finished else task.elapsed
        if task.total is None or not task.completed or elapsed is None:
            return Text("-:--:--", style="progress.remaining")
        remaining = max(0.0, float(task.total) - float(task.completed))
        seconds = int(round(elapsed * remaining / float(task.completed))) if not task.finished else 0
        h, rest = divmod(seconds, 3600)
        m, s = divmod(rest, 60)
        return Text(f"{h}:{m:02d}:{s:02d}", style="progress.remaining")


def _columns() -> tuple[Any, ...]:
    return (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        AverageRemainingColumn(),
    )


def parse_point(text: str, option: str = "--c") -> tuple[float, float]:
    """Parse ``"X,Y"`` into a point, or raise :class:`UsageError` naming the option."""
    parts = text.replace(" ", "").split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        x, y = float(parts[0]), float(parts[1])
    except ValueError:
        raise UsageError(f"{option} expects X,Y (two numbers separated by a comma), got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise UsageError(f"{option} expects finite numbers, got {text!r}")
    return (x, y)


#: Largest seed accepted on the command line (seeds feed numpy's 32-bit-word seeding).
MAX_SEED = 2**63 - 1


def seed_arg(text: str) -> int:
    """``argparse`` type of a ``--seed`` option: an integer in ``[0, 2**63 - 1]``.

    A bad value becomes the parser's one-line usage error (exit 2).
    """
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"expected an integer in [0, 2**63 - 1], got {text}")
    return value
