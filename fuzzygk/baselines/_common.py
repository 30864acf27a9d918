"""Input checks shared by the baseline planners: public functions call these, then a kernel."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError


def check_grid(grid) -> np.ndarray:
    """(H, W) C-contiguous uint8 copy-free view of an occupancy grid (1 = obstacle)."""
    try:
        a = np.asarray(grid)
    except Exception as exc:  # noqa: BLE001 - anything numpy refuses is bad input
        raise InputError(f"occupancy grid is not an array: {exc}", field="grid") from exc
    if a.ndim != 2 or a.shape[0] == 0 or a.shape[1] == 0:
        raise InputError(
            f"occupancy grid must be a non-empty 2-D array, got shape {a.shape}", field="grid"
        )
    if not (a.dtype == bool or np.issubdtype(a.dtype, np.number)):
        raise InputError(f"occupancy grid has dtype {a.dtype}, expected numbers", field="grid")
    if a.dtype != np.uint8 or a.max(initial=0) > 1:
        a = (a != 0).astype(np.uint8)
    return np.ascontiguousarray(a)


def check_point(p, name: str, grid: np.ndarray) -> np.ndarray:
    """(2,) float64 (x, y) lying on the map (``-0.5 <= x <= W - 0.5``, same for y)."""
    try:
        a = np.asarray(p, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a point (x, y), got {p!r}", field=name) from exc
    if a.shape != (2,) or not np.isfinite(a).all():
        raise InputError(f"{name} must be a finite point (x, y), got {p!r}", field=name)
    h, w = grid.shape
    if not (-0.5 <= a[0] <= w - 0.5 and -0.5 <= a[1] <= h - 0.5):
        raise InputError(f"{name} ({a[0]:g}, {a[1]:g}) lies outside the {w} x {h} map", field=name)
    return a


def check_positive(value, name: str, *, allow_zero: bool = False) -> float:
    """A finite float > 0 (or >= 0 when ``allow_zero``)."""
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if ok:
        value = float(value)
        ok = math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise InputError(f"{name} = {value!r} must be a finite number {bound}", field=name)
    return value


def check_count(value, name: str, minimum: int = 1) -> int:
    """An int >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(f"{name} = {value!r} must be an integer >= {minimum}", field=name)
    return int(value)


def check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed = {seed!r} must be an integer >= 0", field="seed")
    return int(seed)
