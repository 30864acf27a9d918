"""Parameter descriptions that many planners share, written once (numpydoc).

The planners of the comparison take the same first arguments (an occupancy grid, a start
and a goal, often a disc radius); :func:`shared_parameters` puts their one description at
the head of a function's ``Parameters`` section, so ``help()`` and the API docs show the
whole section while the source says each thing once.
"""

from __future__ import annotations

from types import MappingProxyType

__all__ = ["PARAMETERS", "shared_parameters"]

#: Parameter name (as the numpydoc entry names it) -> its numpydoc entry. Read-only.
PARAMETERS = MappingProxyType(
    {
        "grid": "grid : (H, W) array_like\n    Occupancy grid, nonzero = obstacle.",
        "start, goal": "start, goal : (2,) array_like\n    (x, y) on the map.",
        "radius": "radius : float\n    Footprint disc radius in cells (0 = point robot).",
    }
)


def shared_parameters(*names: str):
    """A decorator: the :data:`PARAMETERS` entries ``names``, in that order, become the
    first entries of the function's ``Parameters`` section.

    Parameters
    ----------
    *names : str
        Keys of :data:`PARAMETERS`.

    Returns
    -------
    callable
        Takes the function, fills its ``__doc__`` (left as it is when None, as under
        ``python -OO``) and returns the same function.

    Raises
    ------
    KeyError
        A name is not in :data:`PARAMETERS` (when the decorator is made).
    ValueError
        The docstring has no ``Parameters`` section (when it is applied).
    """
    entries = [PARAMETERS[n] for n in names]

    def fill(func):
        if func.__doc__ is not None:
            func.__doc__ = insert_parameters(func.__doc__, entries)
        return func

    return fill


def insert_parameters(doc: str, entries) -> str:
    """``doc`` with ``entries`` (numpydoc parameter entries, continuation lines indented by
    four spaces) inserted under the underline of its ``Parameters`` heading, indented as
    the heading is."""
    lines = doc.split("\n")
    for i, line in enumerate(lines[:-1]):
        underline = lines[i + 1].strip()
        if line.strip() == "Parameters" and underline and set(underline) == {"-"}:
            indent = line[: len(line) - len(line.lstrip())]
            block = [indent + part for entry in entries for part in entry.split("\n")]
            return "\n".join(lines[: i + 2] + block + lines[i + 2 :])
    raise ValueError(f"no Parameters section in the docstring {doc[:60]!r}")
