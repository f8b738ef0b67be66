"""Directives that write parts of the docs from the code, so those parts cannot go stale.

``scenario-keys``
    The table of every key a scenario file may hold, from :data:`cagesim.scenario.SCHEMA`.
``cagesim-help``
    The ``--help`` text of one ``cagesim`` subcommand (or of ``cagesim`` itself with no
    argument), from :func:`cagesim.cli.main.build_parser`, 100 columns wide.
"""

from __future__ import annotations

import argparse
import os
from typing import Any

from docutils import nodes
from docutils.parsers.rst import Directive
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective

HELP_COLUMNS = 100


def _row(*cells: str) -> nodes.row:
    row = nodes.row()
    for text in cells:
        entry = nodes.entry()
        para = nodes.paragraph()
        if text.startswith("``") and text.endswith("``"):
            para += nodes.literal(text=text[2:-2])
        else:
            para += nodes.Text(text)
        entry += para
        row += entry
    return row


def _table(header: tuple[str, ...], rows: list[tuple[str, ...]], widths: tuple[int, ...]) -> nodes.table:
    table = nodes.table()
    group = nodes.tgroup(cols=len(header))
    table += group
    for w in widths:
        group += nodes.colspec(colwidth=w)
    head = nodes.thead()
    head += _row(*header)
    group += head
    body = nodes.tbody()
    for r in rows:
        body += _row(*r)
    group += body
    return table


class ScenarioKeys(SphinxDirective):
    """Every allowed scenario key: table, key, required or not, what it holds."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        from cagesim.scenario import SCHEMA

        rows = []
        for section, keys in SCHEMA.items():
            table = f"[{section}]" if section else "(top level)"
            for key, spec in keys.items():
                rows.append((f"``{table}``", f"``{key}``", "yes" if spec.required else "no", spec.doc))
        return [_table(("table", "key", "required", "what it holds"), rows, (14, 18, 8, 60))]


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:  # argparse has no public accessor for its subparsers
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def cli_parsers() -> tuple[argparse.ArgumentParser, dict[str, argparse.ArgumentParser]]:
    """The ``cagesim`` parser and its subcommands' parsers (used by the directive and the tests)."""
    from cagesim.cli.main import build_parser

    parser = build_parser()
    return parser, _subparsers(parser)


def help_text(command: str | None) -> str:
    """``cagesim [COMMAND] --help`` as printed at :data:`HELP_COLUMNS` columns."""
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(HELP_COLUMNS)
    try:
        parser, subs = cli_parsers()
        target = parser if command is None else subs[command]
        return target.format_help()
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old


class CagesimHelp(Directive):
    """``cagesim CMD --help``, rendered as a literal block."""

    required_arguments = 0
    optional_arguments = 1

    def run(self) -> list[nodes.Node]:
        command = self.arguments[0] if self.arguments else None
        _, subs = cli_parsers()
        if command is not None and command not in subs:
            raise self.error(f"cagesim-help: no subcommand {command!r} (have {', '.join(subs)})")
        text = help_text(command)
        block = nodes.literal_block(text, text)
        block["language"] = "text"
        return [block]


def setup(app: Sphinx) -> dict[str, Any]:
    app.add_directive("scenario-keys", ScenarioKeys)
    app.add_directive("cagesim-help", CagesimHelp)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
