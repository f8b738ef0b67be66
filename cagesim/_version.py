"""The installed version of cagesim (``0.0.0+source`` when run from a source tree that is not installed)."""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

__all__ = ["__version__"]

try:
    __version__: str = version("cagesim")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+source"
