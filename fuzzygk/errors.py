"""Errors the user sees. Each names the file (where there is one), the field and the problem."""

from __future__ import annotations

import re


def one_line(text: str) -> str:
    """``text`` with each line break (and the blanks around it) made one space: an error
    is one line on stderr, even when it quotes a library's multi-line message."""
    return re.sub(r"\s*\n\s*", " ", str(text)).strip()


class FuzzyGKError(Exception):
    """Base class for every error fuzzygk raises on purpose."""


class InputError(FuzzyGKError, ValueError):
    """Bad input: a missing or unreadable file, a malformed field, an impossible value.

    Parameters
    ----------
    problem : str
        What is wrong, in a sentence.
    source : str, optional
        The file (or other source) the bad value came from.
    field : str, optional
        The field, key or line within the source.
    """

    def __init__(self, problem: str, *, source: str | None = None, field: str | None = None):
        self.problem = one_line(problem)
        self.source = None if source is None else str(source)
        self.field = field
        where = []
        if self.source:
            where.append(self.source)
        if field:
            where.append(f"field '{field}'")
        prefix = ": ".join([", ".join(where)]) + ": " if where else ""
        super().__init__(prefix + self.problem)


class MapError(InputError):
    """A map file cannot be read or makes no sense."""


class ScenarioError(InputError):
    """A scenario (start, goal, robot) is impossible on its map."""


class OutputError(FuzzyGKError):
    """An output file cannot be written: a missing or read-only folder, a folder where a
    file should be, a full disk. The command ends with exit code 3 and writes nothing.

    Parameters
    ----------
    path : str or PathLike
        The output that cannot be written.
    problem : str
        Why, in a few words.
    option : str, optional
        The option that names the output (``--mcap``), for the message.
    """

    def __init__(self, path, problem: str, *, option: str | None = None):
        self.path = str(path)
        self.problem = one_line(problem)
        self.option = option
        what = f"{option} {self.path}" if option else self.path
        super().__init__(f"cannot write {what}: {self.problem}")
