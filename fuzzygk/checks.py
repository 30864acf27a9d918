"""Input checks, in one place: public functions call these, then a kernel (as skimage does).

Each raises :class:`fuzzygk.errors.InputError` naming the field (and the source, when the
caller knows the file) and the problem. Numbers may be Python or numpy scalars; booleans
are not numbers here.
"""

from __future__ import annotations

import math
import os
import reprlib
import stat
from contextlib import contextmanager

import numpy as np

from .errors import InputError

__all__ = [
    "check_grid",
    "kernel_grid",
    "check_clearance",
    "check_point",
    "check_number",
    "check_positive",
    "check_count",
    "check_seed",
    "nearest_cell",
    "short_repr",
    "file_kind",
    "check_input_file",
    "read_input_bytes",
    "read_input_text",
    "parse_guard",
]

_NUMBER_TYPES = (int, float, np.integer, np.floating)


def check_grid(grid, source: str | None = None) -> np.ndarray:
    """(H, W) C-contiguous uint8 0/1 occupancy grid (nonzero = obstacle).

    No copy when ``grid`` already is one.

    Raises
    ------
    InputError
        ``grid`` is not a non-empty 2-D array of numbers or booleans.
    """
    try:
        a = np.asarray(grid)
    except Exception as exc:  # noqa: BLE001 - anything numpy refuses is bad input
        raise InputError(
            f"occupancy grid is not an array: {exc}", source=source, field="grid"
        ) from None
    if a.ndim != 2 or a.shape[0] == 0 or a.shape[1] == 0:
        raise InputError(
            f"occupancy grid must be a non-empty 2-D array, got shape {a.shape}",
            source=source,
            field="grid",
        )
    if not (a.dtype == bool or np.issubdtype(a.dtype, np.number)):
        raise InputError(
            f"occupancy grid must hold numbers or booleans, got dtype {a.dtype}",
            source=source,
            field="grid",
        )
    if a.dtype != np.uint8 or a.max(initial=0) > 1:
        a = (a != 0).astype(np.uint8)
    return np.ascontiguousarray(a)


def kernel_grid(grid, source: str | None = None) -> np.ndarray:
    """:func:`check_grid`, and a writable copy of a read-only grid (a map's grid is read-
    only): the kernels only read it, but numba's dispatcher takes a slow path for read-only
    arrays on every call and compiles a second signature for them."""
    g = check_grid(grid, source=source)
    return g if g.flags.writeable else g.copy()


def check_clearance(clearance, shape, source: str | None = None) -> np.ndarray:
    """(H, W) C-contiguous float64 clearance map of the grid's ``shape``."""
    c = np.ascontiguousarray(np.asarray(clearance, dtype=np.float64))
    if c.shape != tuple(shape):
        raise InputError(
            f"clearance map has shape {c.shape}, the grid {tuple(shape)}",
            source=source,
            field="clearance",
        )
    return c


def check_point(p, name: str, shape=None, source: str | None = None) -> np.ndarray:
    """(2,) float64 finite point (x, y); with ``shape`` (H, W), on the map
    (``-0.5 <= x <= W - 0.5`` and likewise y)."""
    try:
        a = np.asarray(p, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(
            f"{name} must be a point (x, y), got {_short(p)}", source=source, field=name
        ) from None
    if a.shape != (2,) or not np.isfinite(a).all():
        raise InputError(
            f"{name} must be a finite point (x, y), got {_short(p)}", source=source, field=name
        )
    if shape is not None:
        h, w = shape
        if not (-0.5 <= a[0] <= w - 0.5 and -0.5 <= a[1] <= h - 0.5):
            raise InputError(
                f"{name} ({a[0]:g}, {a[1]:g}) lies outside the {w} x {h} map",
                source=source,
                field=name,
            )
    return a


def check_number(value, name: str, source: str | None = None) -> float:
    """A finite float (Python or numpy scalar; not a bool, not a string)."""
    if isinstance(value, bool) or not isinstance(value, _NUMBER_TYPES):
        raise InputError(f"{name} = {_short(value)} must be a number", source=source, field=name)
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{name} = {_short(value)} must be finite", source=source, field=name)
    return v


def check_positive(
    value, name: str, *, allow_zero: bool = False, source: str | None = None
) -> float:
    """A finite float > 0 (or >= 0 with ``allow_zero``)."""
    ok = isinstance(value, _NUMBER_TYPES) and not isinstance(value, bool)
    if ok:
        v = float(value)
        ok = math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise InputError(
            f"{name} = {_short(value)} must be a finite number {bound}", source=source, field=name
        )
    return v


def check_count(value, name: str, minimum: int = 1, source: str | None = None) -> int:
    """An integer (Python or numpy) >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(
            f"{name} = {_short(value)} must be an integer >= {minimum}", source=source, field=name
        )
    return int(value)


def check_seed(seed, source: str | None = None) -> int:
    """A random seed: an integer >= 0."""
    return check_count(seed, "seed", minimum=0, source=source)


def nearest_cell(x: float, y: float, shape=None) -> tuple[int, int]:
    """The cell (column, row) whose unit square holds ``(x, y)``: ``floor(v + 0.5)``.

    Cells are unit squares centred on integer coordinates; a point on a shared edge goes to
    the cell with the larger index (never half-to-even). With ``shape`` (H, W) the cell is
    clipped onto the map.
    """
    cx, cy = int(math.floor(x + 0.5)), int(math.floor(y + 0.5))
    if shape is not None:
        h, w = shape
        cx, cy = min(max(cx, 0), w - 1), min(max(cy, 0), h - 1)
    return cx, cy


class _PlainRepr(reprlib.Repr):
    """``reprlib.Repr`` that shows a numpy scalar as the plain number it holds (``0.0``,
    not ``np.float64(0.0)``), also inside a tuple or list."""

    def repr1(self, x, level):
        return super().repr1(x.item() if isinstance(x, np.generic) else x, level)


_REPR = _PlainRepr()
_REPR.maxlevel, _REPR.maxdict, _REPR.maxlist, _REPR.maxtuple = 2, 4, 4, 4
_REPR.maxstring = _REPR.maxother = 48


def short_repr(value) -> str:
    """A bounded ``repr`` for error messages: never walks or prints a huge value (a YAML
    alias bomb, a long list); nested containers are cut with ``...`` (``reprlib``); numpy
    scalars are shown as plain numbers."""
    try:
        return _REPR.repr(value)
    except Exception:  # noqa: BLE001 - a value whose repr fails is still reported
        return f"<{type(value).__name__}>"


_short = short_repr


# -- input files ------------------------------------------------------------------------------
#: What stands at a path that is not a regular file, in words (``os.stat`` mode tests).
_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def file_kind(mode: int) -> str:
    """``"a FIFO"``, ``"a folder"``, ``"a character device"`` ... for an ``st_mode`` that is
    not a regular file's (``"a regular file"`` for one)."""
    if stat.S_ISREG(mode):
        return "a regular file"
    return next((kind for test, kind in _KINDS if test(mode)), "not a file")


def check_input_file(
    path: str | os.PathLike,
    source: str | None = None,
    *,
    error: type[InputError] = InputError,
    referenced_by: str | None = None,
    allow_empty: bool = False,
) -> os.stat_result:
    """Refuse an input ``path`` that is missing, not a regular file or empty, from its
    ``stat`` alone: a FIFO or a device is never opened (opening a FIFO blocks, reading
    ``/dev/zero`` never ends).

    ``referenced_by`` names the file that named this one (a map_server YAML's image).

    Raises
    ------
    InputError (or ``error``)
        Naming ``source`` (default ``path``) and the problem: ``file not found``, ``is a
        FIFO, not a regular file``, ``file is empty`` ...
    """
    source = str(path) if source is None else source
    via = f" (named by {referenced_by})" if referenced_by else ""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise error(f"file not found{via}", source=source) from None
    except (OSError, ValueError) as exc:  # a loop of links, a name too long, a NUL byte
        why = getattr(exc, "strerror", None) or str(exc)
        raise error(f"cannot read: {why}{via}", source=source) from None
    if not stat.S_ISREG(st.st_mode):
        raise error(f"is {file_kind(st.st_mode)}, not a regular file{via}", source=source)
    if st.st_size == 0 and not allow_empty:
        raise error(f"file is empty{via}", source=source)
    return st


def read_input_bytes(
    path: str | os.PathLike,
    source: str | None = None,
    *,
    error: type[InputError] = InputError,
    max_bytes: int | None = None,
    referenced_by: str | None = None,
) -> bytes:
    """The bytes of the regular input file ``path`` (see :func:`check_input_file`), read
    once; a file of more than ``max_bytes`` bytes is refused before it is read.

    The file is opened without blocking and checked again once open, so a FIFO put in its
    place after the check is refused too, never waited on.
    """
    source = str(path) if source is None else source
    st = check_input_file(path, source, error=error, referenced_by=referenced_by)
    if max_bytes is not None and st.st_size > max_bytes:
        raise error(
            f"file of {st.st_size:,} bytes is over the limit of {max_bytes:,} bytes for this "
            "kind of file",
            source=source,
        )
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror}", source=source) from None
    with os.fdopen(fd, "rb") as f:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise error(f"is {file_kind(mode)}, not a regular file", source=source)
        try:
            data = f.read() if max_bytes is None else f.read(max_bytes + 1)
        except OSError as exc:
            raise error(f"cannot read: {exc.strerror}", source=source) from None
    if max_bytes is not None and len(data) > max_bytes:
        raise error(f"file is over the limit of {max_bytes:,} bytes", source=source)
    return data


def read_input_text(
    path: str | os.PathLike,
    source: str | None = None,
    *,
    error: type[InputError] = InputError,
    max_bytes: int | None = None,
    what: str = "file",
) -> str:
    """The UTF-8 text of the regular input file ``path`` (see :func:`read_input_bytes`)."""
    source = str(path) if source is None else source
    data = read_input_bytes(path, source, error=error, max_bytes=max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{what} is not UTF-8 text (byte {exc.start}: {exc.reason})", source=source
        ) from None


@contextmanager
def parse_guard(source: str | None, *, error: type[InputError] = InputError, what: str):
    """Inside: a parser's ``RecursionError`` (a value nested thousands deep) becomes one
    ``error`` naming ``source``, saying ``what`` (``"YAML"``) could not be read."""
    try:
        yield
    except RecursionError:
        raise error(
            f"{what} nested too deeply to read (a list or table inside thousands of others)",
            source=source,
        ) from None


#: A rule base, a scenario or map_server YAML, a .scen file: text read whole. None of them
#: is near this size; a larger one is not what it says it is.
MAX_TEXT_BYTES = 64 * 2**20
