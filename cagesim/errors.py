"""Errors of the cagesim library (the analytic layer's live in :mod:`analytic.errors`).

The CLI turns each into one line on stderr and exit code 2.
"""

from __future__ import annotations

__all__ = ["UsageError"]


class UsageError(ValueError):
    """Bad input to a library call or a command (the message names the option and its value)."""
