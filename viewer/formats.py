"""Output formats chosen by a file's suffix: the figures the viewer draws (``--plot``,
``fuzzygk report --format``) and the step tables the command line writes (``--table``).

Here, below the command line, so that the viewer and every subcommand of
:mod:`fuzzygk.cli` check a suffix the same way without importing the command line."""

from __future__ import annotations

from pathlib import Path

from fuzzygk.errors import InputError, OutputError

#: Figure formats of --plot, by the file's suffix (any case).
FIGURE_FORMATS = ("png", "pdf", "svg")
#: Step-table formats of --table, by the file's suffix (any case).
TABLE_FORMATS = ("csv", "parquet")


def suffix_format(path: Path | None, formats, option: str) -> str | None:
    """The format named by ``path``'s suffix (case-insensitive), one of ``formats``.

    Raises
    ------
    InputError
        The suffix is none of them (a usage error: nothing is written in another format).
    OutputError
        ``path`` is a folder.
    """
    if path is None:
        return None
    try:
        folder = path.is_dir()
    except OSError:  # a name too long to ask about: the output checks say so
        folder = False
    if folder:
        raise OutputError(path, "it is a folder; give a file name", option=option)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in formats:
        raise InputError(
            f"{path}: unknown suffix {path.suffix or '(none)'!r}; use one of "
            + ", ".join(f".{f}" for f in formats),
            field=option,
        )
    return fmt
