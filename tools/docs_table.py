"""Write a table of figures into a docs page, with the command that measured it.

A page marks each generated block with two HTML comments, which Markdown does not show::

    <!-- begin NAME -->
    ...the table...
    <!-- end NAME -->

:func:`write_block` replaces what lies between them and adds under the table the line
"Written by `COMMAND` on DATE (machine: N cores, platform, Python X.Y)". The page is
written under a temporary name beside it and renamed, so a failed write leaves it as it was.

From the repository root::

    python -m tools.docs_table --page docs/performance.md --name plan \\
        --body-file table.md --command "python -m benchmarks.bench_plan --repeat 15"
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import sys
from pathlib import Path


class DocsTableError(ValueError):
    """A page or a block that cannot be written, with the page and the block named."""


def markers(name: str) -> tuple[str, str]:
    """The begin and end markers of block ``name``."""
    return f"<!-- begin {name} -->", f"<!-- end {name} -->"


def machine() -> str:
    """This machine as the written line gives it: cores, platform, Python version."""
    py = ".".join(platform.python_version_tuple()[:2])
    return f"{os.cpu_count()} cores, {platform.system()} {platform.machine()}, Python {py}"


def written_line(command: str, date: dt.date | None = None) -> str:
    """The line under a table: which command wrote it, when, on which machine."""
    day = (date or dt.datetime.now(dt.UTC).date()).isoformat()
    return f"Written by `{command}` on {day} (machine: {machine()})."


def replace_block(text: str, name: str, block: str, page: Path) -> str:
    """``text`` with the lines between block ``name``'s markers replaced by ``block``."""
    begin, end = markers(name)
    for marker in (begin, end):
        count = text.count(marker)
        if count != 1:
            problem = "has no marker" if count == 0 else f"has {count} markers"
            raise DocsTableError(f"{page}: block {name!r}: the page {problem} {marker}")
    head, rest = text.split(begin, 1)
    if end not in rest:
        raise DocsTableError(f"{page}: block {name!r}: {end} comes before {begin}")
    _, tail = rest.split(end, 1)
    return f"{head}{begin}\n{block.strip()}\n{end}{tail}"


def write_block(
    page: Path, name: str, body: str, command: str, *, date: dt.date | None = None
) -> None:
    """Replace block ``name`` of ``page`` by ``body`` and the line saying who wrote it.

    Raises
    ------
    DocsTableError
        The page does not exist, or its markers for ``name`` are missing, repeated or out
        of order. The page is left as it was.
    """
    page = Path(page)
    if not page.is_file():
        raise DocsTableError(f"{page}: block {name!r}: the page does not exist")
    text = page.read_text(encoding="utf-8")
    block = f"{body.strip()}\n\n{written_line(command, date)}"
    write_page(page, replace_block(text, name, block, page))


def write_page(page: Path, new: str) -> None:
    """Write ``new`` as the whole text of ``page``, aside and renamed (the recorders'
    :func:`~fuzzygk.recorders.outputs.write_text`), so a failed write leaves the page as it
    was."""
    from fuzzygk.recorders.outputs import write_text

    write_text(page, new)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m tools.docs_table", description=__doc__.split("\n")[0]
    )
    ap.add_argument("--page", type=Path, required=True, help="the docs page (Markdown)")
    ap.add_argument("--name", required=True, help="the block: <!-- begin NAME --> ... end")
    ap.add_argument("--body-file", type=Path, required=True, help="the table to write")
    ap.add_argument("--command", required=True, help="the command that measured the table")
    args = ap.parse_args(argv)
    try:
        body = args.body_file.read_text(encoding="utf-8")
    except OSError as exc:
        print(f"{args.body_file}: cannot read the body: {exc.strerror}", file=sys.stderr)
        return 2
    try:
        write_block(args.page, args.name, body, args.command)
    except DocsTableError as exc:
        print(exc, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
