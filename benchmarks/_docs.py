"""The ``--docs`` option of the benchmarks: their table written into its block of a docs page.

A benchmark run with ``--docs`` measures as it does without, prints as it does without, then
writes its table between ``<!-- begin NAME -->`` and ``<!-- end NAME -->`` of its page
through :func:`tools.docs_table.write_block`, with the command line it was run with, the
date, the machine and the load average at its start and end. ``--docs PAGE`` writes into
another page holding the same markers (a check that leaves ``docs/`` alone).
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path

from tools.docs_table import DocsTableError, replace_block, write_block

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"

#: A 1-minute load average above this share of the cores marks the figures as measured
#: while other work ran.
BUSY_SHARE = 0.75


def check(page: Path, name: str) -> None:
    """Raise :class:`tools.docs_table.DocsTableError` unless ``page`` holds block ``name``
    once (checked before measuring, so a long run does not end in an unwritable page)."""
    if not page.is_file():
        raise DocsTableError(f"{page}: block {name!r}: the page does not exist")
    replace_block(page.read_text(encoding="utf-8"), name, "", page)


def add_option(ap: argparse.ArgumentParser, page: Path, name: str) -> None:
    """Add ``--docs [PAGE]`` to ``ap``: write the table into block ``name`` of ``page``
    (default) or of ``PAGE``; a page without the block is a usage error at once."""

    class Docs(argparse.Action):
        def __call__(self, parser, namespace, value, option_string=None):
            target = Path(value)
            try:
                check(target, name)
            except DocsTableError as exc:
                parser.error(str(exc))
            setattr(namespace, self.dest, target)

    rel = page.relative_to(REPO) if page.is_relative_to(REPO) else page
    ap.add_argument(
        "--docs",
        nargs="?",
        action=Docs,
        const=page,
        metavar="PAGE",
        help=f"after measuring, write the table into block {name!r} of {rel} (or of PAGE)",
    )


def load() -> tuple[float, float, float]:
    """The load average over 1, 5 and 15 minutes."""
    return os.getloadavg()


def command(module: str, argv: Sequence[str] | None = None) -> str:
    """The command line this run was given, as a user types it from the repository root."""
    args = sys.argv[1:] if argv is None else list(argv)
    return shlex.join(["python", "-m", module, *args])


def table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A Markdown table: one header line, then one line per row."""
    lines = ["| " + " | ".join(map(str, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(str, row)) + " |" for row in rows]
    return "\n".join(lines)


def load_line(start: Sequence[float], end: Sequence[float]) -> str:
    """The sentence under a table giving the load average at the run's start and end."""

    def fmt(avg):
        return " / ".join(f"{x:.1f}" for x in avg)

    line = f"Load average (1 / 5 / 15 min) at the start: {fmt(start)}; at the end: {fmt(end)}"
    if max(start[0], end[0]) > BUSY_SHARE * (os.cpu_count() or 1):
        line += (
            f"; other work shared the {os.cpu_count()} cores, so the times are longer than "
            "on an idle machine"
        )
    return line + "."


def publish(
    page: Path,
    name: str,
    body: str,
    module: str,
    *,
    start_load: Sequence[float] | None = None,
    argv: Sequence[str] | None = None,
) -> None:
    """Write ``body`` (a Markdown table, with any notes) into block ``name`` of ``page``,
    with the command ``python -m MODULE ARGV`` (``sys.argv[1:]`` by default) and, given the
    load average at the run's start, a line with it and the load at the end."""
    text = body.strip()
    if start_load is not None:
        text += "\n\n" + load_line(start_load, load())
    write_block(Path(page), name, text, command(module, argv))
    print(f"wrote block {name!r} of {page}")
