"""Input checks, in one place: public functions call these, then a kernel (as skimage does).

Each raises :class:`fuzzygk.errors.InputError` naming the field (and the source, when the
caller knows the file) and the problem. Numbers may be Python or numpy scalars; booleans
are not numbers here.
"""

from __future__ import annotations

import math
import reprlib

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
