"""Errors of the cagesim library (the analytic layer's live in :mod:`analytic.errors`).

Every error is a :class:`UsageError` (hence a :class:`ValueError`) and carries the offending
values as attributes; the CLI turns each into one line on stderr and exit code 2.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["UsageError", "ResumeError", "CampaignMismatchError"]


class UsageError(ValueError):
    """Bad input to a library call or a command (the message names the option and its value)."""


class ResumeError(UsageError):
    """A validation campaign cannot be resumed from ``path`` (``None``: no log given).

    Attributes
    ----------
    path : Path or None
    reason : str
    """

    def __init__(self, path: str | Path | None, reason: str) -> None:
        self.path = None if path is None else Path(path)
        self.reason = reason
        where = "resume" if path is None else f"resume from {path}"
        super().__init__(f"{where}: {reason}")


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


class CampaignMismatchError(ResumeError):
    """The log to resume records a different campaign: ``field`` differs.

    Attributes
    ----------
    path : Path
    field : str
        The first differing campaign setting (``samples``, ``trials``, ``seed``, ``max_time``,
        ``resolution``), ``scenario`` (the scenario text) or ``campaign`` (the derived plan).
    logged, requested
        Its value in the log and in the call.

    Examples
    --------
    >>> e = CampaignMismatchError("a.mcap", "seed", 1, 2)
    >>> str(e)
    'resume from a.mcap: it records a different campaign: seed is 1 in the log, 2 requested (use the same scenario and settings, or a new log)'
    >>> isinstance(e, ValueError), e.field, e.logged, e.requested
    (True, 'seed', 1, 2)
    """

    def __init__(self, path: str | Path, field: str, logged: Any, requested: Any) -> None:
        self.field = field
        self.logged = logged
        self.requested = requested
        super().__init__(
            path,
            f"it records a different campaign: {field} is {_short(logged)} in the log, {_short(requested)} requested "
            "(use the same scenario and settings, or a new log)",
        )
