"""Occupancy-grid maps and the files they come from.

A map is an ``(H, W) uint8`` occupancy grid, 1 = obstacle, 0 = free, row = y, column =
x, origin top-left (see :mod:`fuzzygk.clearance` for the cell geometry). :func:`load_map`
reads

* images (``.png``, ``.pgm``, ``.ppm``, ``.bmp``, ``.jpg``): grey < 128 is obstacle;
* ``.npy`` arrays of 0/1 or bool;
* ROS ``map_server`` YAML files (``.yaml`` / ``.yml``), with their thresholds, modes and
  alpha channel as nav2's ``map_server`` reads them (:func:`mapserver_image`);
* MovingAI ``.map`` files (N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", 2012).

:func:`load_movingai_scen` reads MovingAI ``.scen`` scenario lists. Every problem with a
file raises :class:`~fuzzygk.errors.MapError` (or :class:`~fuzzygk.errors.InputError` for
``.scen`` files) naming the file, the field or line, and what is wrong.
"""

from __future__ import annotations

import hashlib
import math
import os
import sys
import threading
import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from .checks import (
    MAX_TEXT_BYTES,
    check_count,
    check_grid,
    check_input_file,
    parse_guard,
    read_input_text,
    short_repr,
)
from .errors import InputError, MapError

#: The largest map read by default, in cells (8000 x 8000); ``max_cells=`` or
#: ``--max-cells`` raises it. The planner needs about 21 bytes a cell.
MAX_CELLS = 64_000_000

#: The resolutions (metres per cell) a map_server file may give: a micron to 1000 km, each
#: a float32 as a ROS OccupancyGrid stores it, and metres of any map still finite.
RESOLUTION_RANGE = (1e-6, 1e6)

IMAGE_SUFFIXES = (".png", ".pgm", ".ppm", ".bmp", ".jpg", ".jpeg")
YAML_SUFFIXES = (".yaml", ".yml")

#: MovingAI terrain characters: passable and blocked.
MOVINGAI_PASSABLE = ".GS"
MOVINGAI_BLOCKED = "@OTW"

#: ROS map_server defaults for optional keys (nav2 map_server, ``map_io``). Read-only.
MAPSERVER_DEFAULTS = MappingProxyType(
    {"negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196, "mode": "trinary"}
)
MAPSERVER_KEYS = (
    "image",
    "resolution",
    "origin",
    "negate",
    "occupied_thresh",
    "free_thresh",
    "mode",
)


#: A pickled map's occupancy when it is 100 times its grid (rebuilt from the grid).
_AS_GRID = "as grid"


@dataclass(frozen=True, eq=False)
class GridMap:
    """An occupancy grid and where it came from.

    Parameters
    ----------
    grid : (H, W) ndarray of uint8
        1 = obstacle, 0 = free; row = y, column = x. Stored as a read-only copy.
    source : str or None
        The file the map was read from.
    resolution : float
        Metres per cell (map_server); 1.0 when unknown.
    origin : (float, float)
        map_server origin (x, y) of the lower-left cell, in metres.
    name : str
        A short name (the file's stem by default).
    yaw : float
        map_server origin yaw in radians (the map's rotation about its lower-left corner in
        the ``map`` frame, :class:`fuzzygk.frames.MapFrame`); 0 when the file gives none.
        The planner works in cells and never uses it.
    occupancy : (H, W) ndarray of int8, optional
        The occupancy values a ROS ``map_server`` publishes for this map (-1 unknown,
        0..100), in the grid's row order (row 0 at the top); None for a map of no such
        values (an image or array read as 0/1). Stored read-only.
    """

    grid: np.ndarray
    source: str | None = None
    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    name: str = "map"
    yaw: float = 0.0
    occupancy: np.ndarray | None = field(default=None, repr=False)
    _sha256: str = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        try:
            grid = check_grid(self.grid, source=self.source)
        except InputError as exc:
            raise MapError(exc.problem, source=self.source, field="grid") from None
        if np.may_share_memory(grid, self.grid):  # check_grid made no copy: keep our own
            grid = grid.copy()
        grid.setflags(write=False)
        object.__setattr__(self, "grid", grid)
        object.__setattr__(self, "origin", _origin(self.origin, self.source))
        object.__setattr__(self, "resolution", _resolution(self.resolution, self.source))
        object.__setattr__(self, "yaw", _yaw(self.yaw, self.source))
        object.__setattr__(self, "occupancy", _occupancy(self.occupancy, grid.shape, self.source))
        object.__setattr__(self, "_sha256", grid_sha256(grid))

    @property
    def height(self) -> int:
        return int(self.grid.shape[0])

    @property
    def width(self) -> int:
        return int(self.grid.shape[1])

    @property
    def shape(self) -> tuple[int, int]:
        """(height, width)."""
        return (self.height, self.width)

    @property
    def sha256(self) -> str:
        """Hex SHA-256 over the grid's shape, dtype and bytes (see :func:`grid_sha256`)."""
        return self._sha256

    @property
    def clearance(self) -> np.ndarray:
        """(H, W) float64 :func:`fuzzygk.clearance.clearance_map` of the grid, computed the
        first time it is asked for and kept: the grid is read-only, so every scenario and
        plan on this map shares one (a static map's distance transform, as a costmap is
        made once per map). Not pickled (a copy computes its own); not to be written into
        (the kernels take it as it is)."""
        c = self.__dict__.get("_clearance")
        if c is None:
            from .clearance import clearance_of_kernel_grid

            c = clearance_of_kernel_grid(self.grid.copy())  # checked when built; writable
            object.__setattr__(self, "_clearance", c)
        return c

    @property
    def search_memo(self):
        """The :class:`fuzzygk.memo.SearchMemo` of this map: boundary points, markers and
        pair tests of the plans on it, kept for the plans after them (the grid is
        read-only). Created empty the first time it is asked for; not pickled."""
        memo = self.__dict__.get("_search_memo")
        if memo is None:
            from .memo import SearchMemo

            memo = SearchMemo()
            object.__setattr__(self, "_search_memo", memo)
        return memo

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state.pop("_clearance", None)
        state.pop("_search_memo", None)
        occ = state.get("occupancy")
        if occ is not None and np.array_equal(occ, self.grid.astype(np.int8) * 100):
            state["occupancy"] = _AS_GRID  # 0 and 100 where the grid says: not sent twice
        return state

    def __setstate__(self, state: dict) -> None:
        if isinstance(state.get("occupancy"), str):  # _AS_GRID
            occ = state["grid"].astype(np.int8) * 100
            occ.setflags(write=False)
            state = {**state, "occupancy": occ}
        self.__dict__.update(state)

    def in_bounds(self, x: float, y: float) -> bool:
        """True when the point ``(x, y)`` lies on the map: within a cell's square, i.e.
        ``-0.5 <= x <= W - 0.5`` and ``-0.5 <= y <= H - 0.5``."""
        return bool(-0.5 <= x <= self.width - 0.5 and -0.5 <= y <= self.height - 0.5)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GridMap):
            return NotImplemented
        return (
            self.sha256 == other.sha256
            and self.source == other.source
            and self.resolution == other.resolution
            and self.origin == other.origin
            and self.name == other.name
            and self.yaw == other.yaw
            and _same_occupancy(self.occupancy, other.occupancy)
        )

    def __hash__(self) -> int:
        return hash((self.sha256, self.source, self.resolution, self.origin, self.name, self.yaw))


def _same_occupancy(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is b
    return a.shape == b.shape and bool(np.array_equal(a, b))


def grid_sha256(grid: np.ndarray) -> str:
    """Hex SHA-256 of ``shape``, ``dtype`` and the C-ordered bytes of ``grid``."""
    a = np.ascontiguousarray(grid)
    h = hashlib.sha256()
    h.update(repr(tuple(int(n) for n in a.shape)).encode())
    h.update(a.dtype.str.encode())
    h.update(a.tobytes())
    return h.hexdigest()


# -- public loaders ---------------------------------------------------------------------------
def load_map(path: str | os.PathLike, upscale: int = 1, *, max_cells: int = MAX_CELLS) -> GridMap:
    """Read an occupancy grid from ``path``, choosing the reader by the file's suffix.

    Parameters
    ----------
    path : str or path-like
        ``.png``/``.pgm``/``.ppm``/``.bmp``/``.jpg`` image, ``.npy`` array, ``.yaml``/``.yml``
        map_server file or MovingAI ``.map`` file.
    upscale : int
        Each cell becomes ``upscale x upscale`` cells (1 = as read).
    max_cells : int
        The largest map (cells after upscaling) read; a larger one is refused before its
        pixels are decoded (:data:`MAX_CELLS` by default; ``--max-cells`` raises it).

    Returns
    -------
    GridMap
        ``grid`` is ``(H * upscale, W * upscale) uint8``.

    Raises
    ------
    MapError
        Missing, empty, unreadable or inconsistent file; unknown suffix; no free cell.
    """
    path = Path(path)
    source = str(path)
    upscale = _check_upscale(upscale, source)
    max_cells = check_count(max_cells, "max_cells", minimum=1, source=source)
    check_file(path, source)
    suffix = path.suffix.lower()
    resolution, origin, yaw, occupancy = 1.0, (0.0, 0.0), 0.0, None
    if suffix in IMAGE_SUFFIXES:
        grid = _read_image_grey(path, source, max_cells) < 128
    elif suffix == ".npy":
        grid = _read_npy(path, source, max_cells)
    elif suffix in YAML_SUFFIXES:
        doc = read_yaml_mapping(path, source, error=MapError)
        image = mapserver_image(doc, path.parent, source, max_cells=max_cells)
        grid, resolution, origin = image.grid, image.resolution, image.origin
        yaw, occupancy = image.yaw, image.occupancy
    elif suffix == ".map":
        grid = _read_movingai_map(path, source, max_cells)
    else:
        raise MapError(
            f"unknown map format '{path.suffix}' (expected one of "
            f"{', '.join(IMAGE_SUFFIXES + ('.npy',) + YAML_SUFFIXES + ('.map',))})",
            source=source,
        )
    h, w = np.shape(grid)
    check_cells(h * upscale, w * upscale, max_cells, source, f" (upscaled {upscale} times)")
    grid = upscale_grid(np.asarray(grid, dtype=np.uint8), upscale)
    if occupancy is not None:
        occupancy = upscale_grid(occupancy, upscale)
    if upscale > 1:
        resolution = resolution / upscale
    return make_gridmap(
        grid,
        source=source,
        resolution=resolution,
        origin=origin,
        name=path.stem,
        yaw=yaw,
        occupancy=occupancy,
    )


def _resolution(value, source: str | None) -> float:
    """A map's resolution: a number in :data:`RESOLUTION_RANGE` metres per cell."""
    low, high = RESOLUTION_RANGE
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if not (ok and low <= float(value) <= high):
        raise MapError(
            f"resolution = {short_repr(value)} must be a number in [{low:g}, {high:g}] metres "
            "per cell",
            source=source,
            field="resolution",
        )
    return float(value)


def _origin(value, source: str | None) -> tuple[float, float]:
    """A map's origin: two finite numbers (x, y), metres."""
    try:
        x, y = (float(v) for v in value)
    except (TypeError, ValueError):
        x = y = math.nan
    if not (math.isfinite(x) and math.isfinite(y)):
        raise MapError(
            f"origin must be two finite numbers (x, y), got {short_repr(value)}",
            source=source,
            field="origin",
        )
    return x, y


def _yaw(value, source: str | None) -> float:
    """A map's origin yaw: a finite number of radians."""
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if not (ok and math.isfinite(float(value))):
        raise MapError(
            f"origin yaw must be a finite number of radians, got {short_repr(value)}",
            source=source,
            field="origin",
        )
    return float(value)


def _occupancy(value, shape: tuple[int, ...], source: str | None) -> np.ndarray | None:
    """A map's occupancy values: None, or an (H, W) array of -1..100 the grid's shape, kept
    as a read-only int8 copy."""
    if value is None:
        return None
    a = np.asarray(value)
    if a.shape != shape or not (np.issubdtype(a.dtype, np.integer) and a.size):
        raise MapError(
            f"occupancy must be integers of the grid's shape {shape}, got {a.dtype} {a.shape}",
            source=source,
            field="occupancy",
        )
    if ((a < -1) | (a > 100)).any():
        raise MapError(
            "occupancy values must be -1 (unknown) .. 100", source=source, field="occupancy"
        )
    out = a.astype(np.int8)  # a copy
    out.setflags(write=False)
    return out


def make_gridmap(
    grid: np.ndarray,
    *,
    source: str | None = None,
    resolution: float = 1.0,
    origin: tuple[float, float] = (0.0, 0.0),
    name: str = "map",
    yaw: float = 0.0,
    occupancy: np.ndarray | None = None,
) -> GridMap:
    """Build a :class:`GridMap` from a 2-D array, checking that it has a free cell."""
    m = GridMap(
        grid=np.asarray(grid),
        source=source,
        resolution=resolution,
        origin=origin,
        name=name,
        yaw=yaw,
        occupancy=occupancy,
    )
    if not (m.grid == 0).any():
        raise MapError(
            f"map has no free cell ({m.width} x {m.height}, all obstacle)",
            source=source,
            field="grid",
        )
    return m


def upscale_grid(grid: np.ndarray, upscale: int) -> np.ndarray:
    """(H * k, W * k) copy of ``grid`` in which each cell is a ``k x k`` block."""
    if upscale == 1:
        return grid
    return np.repeat(np.repeat(grid, upscale, axis=0), upscale, axis=1)


@dataclass(frozen=True, eq=False)
class MapServerImage:
    """A map_server map as read (:func:`mapserver_image`).

    Attributes
    ----------
    grid : (H, W) ndarray of bool
        True = obstacle: everything but free (unknown included).
    occupancy : (H, W) ndarray of int8
        The values nav2's map_server publishes (-1 unknown, 0..100), row 0 at the top.
    resolution : float
    origin : (float, float)
    yaw : float
        The origin's yaw, radians.
    """

    grid: np.ndarray
    occupancy: np.ndarray
    resolution: float
    origin: tuple[float, float]
    yaw: float


def mapserver_image(
    doc: dict[str, Any], base_dir: Path, source: str, *, max_cells: int = MAX_CELLS
) -> MapServerImage:
    """The map of a ROS map_server description (already parsed from YAML), as nav2's
    ``map_server`` (``map_io``) reads it.

    A pixel's shade is the mean of its red, green and blue (its grey level for a grey
    image) over 255, and ``p = 1 - shade`` (``p = shade`` if ``negate``). By ``mode``:

    * ``trinary`` (the default): occupied (100) if ``p > occupied_thresh``, free (0) if
      ``p < free_thresh``, else unknown (-1). An image with an alpha channel (or a
      transparent colour) averages the alpha in with the three colours, so a transparent
      white pixel has shade 0.75 (unknown with the default thresholds) and a transparent
      black one 0 (occupied).
    * ``scale``: a pixel not fully opaque is unknown; else occupied and free as in
      ``trinary``, and in between ``rint((p - free) / (occupied - free) * 100)``.
    * ``raw``: the shade times 255, rounded, is the value when in 0..100 (unknown above);
      neither ``negate`` nor alpha is used.

    The planner's grid counts a cell free when ``p < free_thresh`` (raw: value / 100) and
    the cell is not unknown; everything else, unknown included, is an obstacle. Keys other
    than the map_server ones are ignored (a scenario file adds its own).
    """
    image, resolution, origin, negate, occ_t, free_t, mode = _mapserver_keys(doc, source)
    image_path = Path(image) if Path(image).is_absolute() else base_dir / image
    check_file(image_path, str(image_path), referenced_by=source)
    colour, alpha = _read_image_channels(image_path, str(image_path), max_cells)
    if mode == "trinary" and alpha is not None:
        shade = (colour * 3.0 + alpha) / (4.0 * 255.0)
    else:
        shade = colour / 255.0
    occupancy = np.full(shade.shape, -1, dtype=np.int8)
    if mode == "raw":
        value = np.floor(shade * 255.0 + 0.5)  # std::round: half away from zero (>= 0 here)
        known = value <= 100
        occupancy[known] = value[known].astype(np.int8)
        free = known & (value / 100.0 < free_t)
    else:
        p = shade if negate else 1.0 - shade
        known = np.ones(shade.shape, dtype=bool)
        if mode == "scale" and alpha is not None:
            known = alpha == 255
        occupied, free = known & (p > occ_t), known & (p < free_t)
        occupancy[occupied] = 100
        occupancy[free] = 0
        if mode == "scale":
            between = known & ~occupied & ~free
            span = occ_t - free_t
            occupancy[between] = np.rint((p[between] - free_t) / span * 100.0).astype(np.int8)
    return MapServerImage(~free, occupancy, resolution, origin[:2], origin[2])


def mapserver_grid(
    doc: dict[str, Any], base_dir: Path, source: str, *, max_cells: int = MAX_CELLS
) -> tuple[np.ndarray, float, tuple[float, float]]:
    """``(grid, resolution, (x, y))`` of :func:`mapserver_image`: the obstacle grid (True =
    obstacle, unknown included), metres per cell and the origin's x and y."""
    m = mapserver_image(doc, base_dir, source, max_cells=max_cells)
    return m.grid, m.resolution, m.origin


def mapserver_map(
    doc: dict[str, Any], path: Path, source: str, *, max_cells: int = MAX_CELLS
) -> GridMap:
    """The map of the map_server description ``doc`` read from the YAML file ``path``
    (:func:`mapserver_image`): named after the file, its source the image it names, its
    origin yaw and occupancy values kept."""
    m = mapserver_image(doc, path.parent, source, max_cells=max_cells)
    return make_gridmap(
        m.grid,
        source=str(path.parent / doc["image"]),
        resolution=m.resolution,
        origin=m.origin,
        name=path.stem,
        yaw=m.yaw,
        occupancy=m.occupancy,
    )


def _mapserver_keys(doc: dict[str, Any], source: str):
    """(image, resolution, (ox, oy, yaw), negate, occupied_thresh, free_thresh, mode) of
    a map_server description, each checked."""
    if "image" not in doc:
        raise MapError("map_server file has no 'image' key", source=source, field="image")
    image = doc["image"]
    if not isinstance(image, str) or not image:
        raise MapError(
            f"image must be a file name, got {short_repr(image)}", source=source, field="image"
        )
    resolution = _number(doc.get("resolution", 1.0), "resolution", source)
    if not resolution > 0:
        raise MapError(f"resolution = {resolution} must be > 0", source=source, field="resolution")
    low, high = RESOLUTION_RANGE
    if not low <= resolution <= high:
        raise MapError(
            f"resolution = {resolution:g} must be in [{low:g}, {high:g}] metres per cell",
            source=source,
            field="resolution",
        )
    origin = doc.get("origin", [0.0, 0.0, 0.0])
    if not isinstance(origin, (list, tuple)) or len(origin) != 3:
        raise MapError(
            f"origin must be [x, y, yaw] (three numbers, as map_server reads it), got "
            f"{short_repr(origin)}",
            source=source,
            field="origin",
        )
    ox = _number(origin[0], "origin", source)
    oy = _number(origin[1], "origin", source)
    yaw = _number(origin[2], "origin", source)
    negate = doc.get("negate", MAPSERVER_DEFAULTS["negate"])
    if isinstance(negate, bool) or negate in (0, 1):
        negate = bool(negate)
    else:
        raise MapError(
            f"negate must be 0 or 1, got {short_repr(negate)}", source=source, field="negate"
        )
    occ_t = _number(
        doc.get("occupied_thresh", MAPSERVER_DEFAULTS["occupied_thresh"]), "occupied_thresh", source
    )
    free_t = _number(
        doc.get("free_thresh", MAPSERVER_DEFAULTS["free_thresh"]), "free_thresh", source
    )
    if not 0.0 <= free_t <= occ_t <= 1.0:
        raise MapError(
            f"thresholds must satisfy 0 <= free_thresh ({free_t}) <= occupied_thresh "
            f"({occ_t}) <= 1",
            source=source,
            field=_threshold_to_blame(doc, occ_t, free_t),
        )
    mode = doc.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise MapError(
            f"mode must be trinary, scale or raw, got {short_repr(mode)}",
            source=source,
            field="mode",
        )
    return image, resolution, (ox, oy, yaw), negate, occ_t, free_t, mode


def _threshold_to_blame(doc, occ_t: float, free_t: float) -> str:
    """The threshold that is wrong: one out of [0, 1], else (the two in the wrong order)
    the one the file moved from map_server's default, when it moved only one."""
    if not 0.0 <= occ_t <= 1.0:
        return "occupied_thresh"
    if not 0.0 <= free_t <= 1.0:
        return "free_thresh"
    moved = [
        key
        for key, value in (("occupied_thresh", occ_t), ("free_thresh", free_t))
        if key in doc and value != MAPSERVER_DEFAULTS[key]
    ]
    return moved[0] if len(moved) == 1 else "occupied_thresh/free_thresh"


def _number(value: Any, name: str, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise MapError(
            f"{name} must be a finite number, got {short_repr(value)}", source=source, field=name
        )
    return float(value)


@dataclass(frozen=True)
class MovingAIScenario:
    """One line of a MovingAI ``.scen`` file; coordinates are (x, y) = (column, row)."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


#: The MovingAI .scen versions read: ``1`` (tab-separated) and ``1.0`` (whitespace).
SCEN_VERSIONS = ("1", "1.0")


def load_movingai_scen(path: str | os.PathLike) -> list[MovingAIScenario]:
    """Read a MovingAI ``.scen`` file.

    The first line is the version: ``version 1`` files separate fields by tabs (a map name
    may hold spaces), older ``version 1.0`` files by any whitespace; no other version is
    read (a file without the line is refused too: its format is not known). Each data line
    is ``bucket map width height start_x start_y goal_x goal_y optimal_length``.

    Raises
    ------
    InputError
        Missing or empty file, no or another version line, or a bad line (the error names
        the file and line number).
    """
    path = Path(path)
    source = str(path)
    check_file(path, source, error=InputError)
    text = _read_text(path, source, error=InputError)
    lines = text.splitlines()
    if not any(line.strip() for line in lines):
        raise InputError("scenario file is empty", source=source)
    head = lines[0].strip().split()
    if len(head) != 2 or head[0].lower() != "version" or head[1] not in SCEN_VERSIONS:
        raise InputError(
            f"the first line must be {' or '.join(repr(f'version {v}') for v in SCEN_VERSIONS)}, "
            f"got {short_repr(lines[0])}",
            source=source,
            field="line 1",
        )
    tabs = head[1] != "1.0"
    out: list[MovingAIScenario] = []
    for i in range(1, len(lines)):
        line = lines[i].rstrip("\r\n")
        if not line.strip():
            continue
        out.append(_parse_scen_line(line, tabs, source, i + 1))
    return out


def _parse_scen_line(line: str, tabs: bool, source: str, lineno: int) -> MovingAIScenario:
    where = f"line {lineno}"
    parts = [p.strip() for p in line.strip().split("\t")] if tabs else line.split()
    if tabs and len(parts) != 9 and "\t" not in line.strip():
        parts = line.split()  # a 'version 1' file written with spaces
    if len(parts) != 9:
        raise InputError(
            f"expected 9 fields (bucket map width height start_x start_y goal_x goal_y "
            f"optimal_length), got {len(parts)} in {short_repr(line.strip())}",
            source=source,
            field=where,
        )
    names = ("bucket", "map", "width", "height", "start_x", "start_y", "goal_x", "goal_y")
    ints: dict[str, int] = {}
    for name, value in zip(names, parts[:8], strict=True):
        if name == "map":
            continue
        try:
            ints[name] = int(value)
        except ValueError:
            raise InputError(
                f"{name} must be an integer, got {short_repr(value)}", source=source, field=where
            ) from None
    try:
        optimal = float(parts[8])
    except ValueError:
        raise InputError(
            f"optimal_length must be a number, got {short_repr(parts[8])}",
            source=source,
            field=where,
        ) from None
    w, h = ints["width"], ints["height"]
    if w <= 0 or h <= 0:
        raise InputError(f"map size {w} x {h} must be positive", source=source, field=where)
    for which in ("start", "goal"):
        x, y = ints[f"{which}_x"], ints[f"{which}_y"]
        if not (0 <= x < w and 0 <= y < h):
            raise InputError(
                f"{which} ({x}, {y}) lies outside the {w} x {h} map", source=source, field=where
            )
    if not (math.isfinite(optimal) and optimal >= 0):
        raise InputError(f"optimal_length = {optimal} must be >= 0", source=source, field=where)
    return MovingAIScenario(
        bucket=ints["bucket"],
        map_name=parts[1],
        width=w,
        height=h,
        start=(ints["start_x"], ints["start_y"]),
        goal=(ints["goal_x"], ints["goal_y"]),
        optimal_length=optimal,
    )


# -- private readers --------------------------------------------------------------------------
def _check_upscale(upscale: Any, source: str) -> int:
    if isinstance(upscale, bool) or not isinstance(upscale, (int, np.integer)) or upscale < 1:
        raise MapError(
            f"upscale must be an integer >= 1, got {short_repr(upscale)}",
            source=source,
            field="upscale",
        )
    return int(upscale)


def check_file(
    path: Path, source: str, *, error: type[InputError] = MapError, referenced_by: str | None = None
) -> None:
    """Refuse a ``path`` that is missing, not a regular file (a folder, a FIFO, a device)
    or empty (:func:`fuzzygk.checks.check_input_file`)."""
    check_input_file(path, source, error=error, referenced_by=referenced_by)


def _read_text(
    path: Path, source: str, *, error: type[InputError] = MapError, max_bytes=MAX_TEXT_BYTES
) -> str:
    return read_input_text(path, source, error=error, max_bytes=max_bytes)


def read_yaml_mapping(
    path: Path, source: str, *, error: type[InputError] = MapError
) -> dict[str, Any]:
    """The mapping of the YAML file ``path`` (:func:`parse_yaml_mapping`)."""
    return parse_yaml_mapping(_read_text(path, source, error=error), source, error=error)


def parse_yaml_mapping(
    text: str, source: str, *, error: type[InputError] = MapError
) -> dict[str, Any]:
    """The mapping of YAML ``text`` read from ``source``: safe tags only, at most
    :data:`MAX_YAML_ALIASES` aliases; a value nested thousands deep, or an integer of more
    digits than Python converts, is refused naming ``source``."""
    import yaml

    try:
        with parse_guard(source, error=error, what="YAML"):
            doc = yaml.load(text, Loader=_bounded_loader(yaml))  # noqa: S506 - a SafeLoader
    except _TooManyAliases as exc:
        raise error(str(exc), source=source) from None
    except _UnreadableValue as exc:
        raise error(f"{yaml_problem(exc)}", source=source, field=exc.key) from None
    except yaml.YAMLError as exc:
        raise error(f"not valid YAML: {yaml_problem(exc)}", source=source) from exc
    if doc is None:
        raise error("YAML file is empty", source=source)
    if not isinstance(doc, dict):
        raise error(f"YAML must be a mapping of keys, got {type(doc).__name__}", source=source)
    return doc


def yaml_problem(exc) -> str:
    """A YAML parse error in one line: where (line and column) and what, as PyYAML says."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    return " ".join(f"{where}{problem}{f' ({context})' if context else ''}".split())


def check_cells(h: int, w: int, max_cells: int, source: str | None, how: str = "") -> None:
    """Refuse a map of more than ``max_cells`` cells (``how`` says how it got that big).

    Raises
    ------
    MapError
        Naming the size, the limit and how to raise it.
    """
    if h * w > max_cells:
        raise MapError(
            f"map of {w} x {h} = {h * w:,} cells{how} is over the limit of {max_cells:,} "
            "cells (fuzzygk plan and guide take --max-cells N to raise it; Python: "
            "max_cells=N)",
            source=source,
            field="grid",
        )


#: The most YAML aliases (``*name``) a file may use: a scenario needs none, and a few
#: levels of aliases to aliases (an "alias bomb") would otherwise build a huge value.
MAX_YAML_ALIASES = 16


class _TooManyAliases(ValueError):
    pass


class _UnreadableValue(Exception):
    """A scalar YAML resolves but Python cannot convert (an integer of more digits than
    ``sys.get_int_max_str_digits``): where it is (``problem_mark``, as PyYAML's errors) and
    the key it is the value of, when a mapping's."""

    def __init__(self, node, problem: str):
        super().__init__(problem)
        self.node, self.problem, self.problem_mark, self.key = node, problem, node.start_mark, None


def _bounded_loader(yaml):
    """A ``yaml.SafeLoader`` subclass that refuses more than :data:`MAX_YAML_ALIASES`."""

    class BoundedLoader(yaml.SafeLoader):
        aliases = 0

        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                self.aliases += 1
                if self.aliases > MAX_YAML_ALIASES:
                    raise _TooManyAliases(
                        f"more than {MAX_YAML_ALIASES} YAML aliases (*name): refused, as "
                        "they can expand into a huge value"
                    )
            return super().compose_node(parent, index)

        def construct_yaml_int(self, node):
            try:
                return super().construct_yaml_int(node)
            except ValueError:
                digits = sum(c.isdigit() for c in str(node.value))
                raise _UnreadableValue(
                    node,
                    f"an integer of {digits} digits: Python reads at most "
                    f"{sys.get_int_max_str_digits()}",
                ) from None

        def construct_mapping(self, node, deep=False):
            try:
                return super().construct_mapping(node, deep=deep)
            except _UnreadableValue as exc:
                if exc.key is None:
                    exc.key = next((str(k.value) for k, v in node.value if v is exc.node), None)
                raise

    BoundedLoader.add_constructor("tag:yaml.org,2002:int", BoundedLoader.construct_yaml_int)
    return BoundedLoader


def _read_image_grey(path: Path, source: str, max_cells: int = MAX_CELLS) -> np.ndarray:
    """(H, W) uint8 grey levels of an image file (pillow's ``L`` conversion); an image of
    more than ``max_cells`` pixels is refused from its header, before it is decoded.

    ``max_cells`` rules, not Pillow's decompression-bomb limit: the header is read with
    that limit lifted, and the pixels decoded with it at least ``max_cells``."""
    from PIL import Image, UnidentifiedImageError

    try:
        with _pillow_limit(Image, None):  # the header only: its size is checked below
            im = Image.open(path)
        with im:
            check_cells(im.height, im.width, max_cells, source)
            with _pillow_limit(Image, max_cells):
                im.load()
            grey = _grey_levels(im)
    except MapError:
        raise
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        raise MapError(f"cannot read image: {exc}", source=source) from exc
    if grey.ndim != 2 or grey.size == 0:
        raise MapError(f"image has no pixels (shape {grey.shape})", source=source)
    return grey


def _grey_levels(im) -> np.ndarray:
    """(H, W) uint8 grey levels of a loaded Pillow image: 16-bit and integer images scaled
    to 0..255, others through Pillow's ``L`` conversion."""
    if im.mode in ("I", "I;16", "I;16B", "F"):
        a = np.asarray(im, dtype=np.float64)
        hi = 65535.0 if im.mode.startswith("I;16") or a.max(initial=0) > 255 else 255.0
        return np.clip(np.rint(a * (255.0 / hi)), 0, 255).astype(np.uint8)
    return np.asarray(im.convert("L"), dtype=np.uint8)


def _read_image_channels(
    path: Path, source: str, max_cells: int = MAX_CELLS
) -> tuple[np.ndarray, np.ndarray | None]:
    """``(colour, alpha)`` of an image file as nav2's map_server sees it: ``colour`` the
    (H, W) float64 mean of red, green and blue (a grey image's level), 0..255; ``alpha``
    the (H, W) uint8 opacity (255 opaque) when the image has an alpha channel or a
    transparent colour, else None. Sizes are checked as :func:`_read_image_grey`'s."""
    from PIL import Image, UnidentifiedImageError

    try:
        with _pillow_limit(Image, None):
            im = Image.open(path)
        with im:
            check_cells(im.height, im.width, max_cells, source)
            with _pillow_limit(Image, max_cells):
                im.load()
            has_alpha = "A" in im.getbands() or "a" in im.getbands() or "transparency" in im.info
            if has_alpha:
                rgba = np.asarray(im.convert("RGBA"), dtype=np.float64)
                colour, alpha = rgba[..., :3].mean(axis=-1), rgba[..., 3].astype(np.uint8)
            elif im.mode in ("RGB", "P", "CMYK", "YCbCr", "LAB", "HSV"):
                colour, alpha = np.asarray(im.convert("RGB"), dtype=np.float64).mean(-1), None
            else:  # a grey image (8 or 16 bits): its level
                colour, alpha = _grey_levels(im).astype(np.float64), None
    except MapError:
        raise
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        raise MapError(f"cannot read image: {exc}", source=source) from exc
    if colour.ndim != 2 or colour.size == 0:
        raise MapError(f"image has no pixels (shape {colour.shape})", source=source)
    return colour, alpha


#: Pillow's decompression-bomb limit is one number for the whole process: changed (and
#: put back) by one reader at a time.
_PILLOW_LIMIT_LOCK = threading.Lock()


@contextmanager
def _pillow_limit(image_module, pixels: int | None):
    """Pillow's ``MAX_IMAGE_PIXELS`` at least ``pixels`` (None: no limit) while inside,
    its bomb warning silenced (:func:`check_cells` is the limit that rules); put back
    after."""
    with _PILLOW_LIMIT_LOCK, warnings.catch_warnings():
        warnings.simplefilter("ignore", image_module.DecompressionBombWarning)
        old = image_module.MAX_IMAGE_PIXELS
        if pixels is None or old is not None and old < pixels:
            image_module.MAX_IMAGE_PIXELS = pixels
        try:
            yield
        finally:
            image_module.MAX_IMAGE_PIXELS = old


def _read_npy(path: Path, source: str, max_cells: int = MAX_CELLS) -> np.ndarray:
    try:
        a = np.load(path, allow_pickle=False, mmap_mode="r")  # the shape before the bytes
    except (OSError, ValueError, EOFError) as exc:
        raise MapError(f"cannot read .npy array: {exc}", source=source) from exc
    if not isinstance(a, np.ndarray):
        raise MapError("file holds no single array", source=source)
    if a.ndim != 2:
        raise MapError(
            f"occupancy array must be 2-D (H, W), got shape {a.shape}", source=source, field="grid"
        )
    if a.size == 0:
        raise MapError(f"occupancy array is empty (shape {a.shape})", source=source, field="grid")
    check_cells(a.shape[0], a.shape[1], max_cells, source)
    a = np.array(a)
    if a.dtype == bool:
        return a.astype(np.uint8)
    if not (np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)):
        raise MapError(
            f"occupancy array has dtype {a.dtype}, expected bool or numbers",
            source=source,
            field="grid",
        )
    bad = ~((a == 0) | (a == 1))
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise MapError(
            f"occupancy array must hold only 0 and 1; found {short_repr(a[r, c].item())} "
            f"at row {r}, column {c}",
            source=source,
            field="grid",
        )
    return (a == 1).astype(np.uint8)


def _read_movingai_map(path: Path, source: str, max_cells: int = MAX_CELLS) -> np.ndarray:
    """(H, W) uint8 grid of a MovingAI ``.map`` file."""
    # a map of max_cells cells: a row of w characters and its line end per w cells, and a header
    lines = _read_text(path, source, max_bytes=3 * max_cells + 2**16).splitlines()
    h, w, i = _movingai_header(lines, source)
    check_cells(h, w, max_cells, source)
    rows = lines[i : i + h]
    trailing = [n for n, line in enumerate(lines[i + h :], start=i + h + 1) if line.strip()]
    if len(rows) < h:
        raise MapError(
            f"header says height {h} but the file has {len(rows)} map rows",
            source=source,
            field="height",
        )
    if trailing:
        raise MapError(
            f"header says height {h} but there are more map rows (line {trailing[0]})",
            source=source,
            field="height",
        )
    table = np.full(256, 2, dtype=np.uint8)  # 2 = unknown character
    for ch in MOVINGAI_PASSABLE:
        table[ord(ch)] = 0
    for ch in MOVINGAI_BLOCKED:
        table[ord(ch)] = 1
    grid = np.empty((h, w), dtype=np.uint8)
    for r, row in enumerate(rows):
        grid[r] = _movingai_row(row, r, table, w, i + r + 1, source)
    return grid


def _movingai_header(lines: list[str], source: str) -> tuple[int, int, int]:
    """(height, width, index of the first map row) from a ``.map`` file's header."""
    header: dict[str, str] = {}
    i = 0
    while i < len(lines):
        words = lines[i].split()
        i += 1
        if not words:
            continue
        key = words[0].lower()
        if key == "map" and len(words) == 1:
            break
        if key not in ("type", "height", "width") or len(words) != 2:
            raise MapError(
                f"bad header line {short_repr(lines[i - 1])} (expected 'type octile', 'height H', "
                f"'width W', 'map')",
                source=source,
                field=f"line {i}",
            )
        header[key] = words[1]
        if key == "type" and words[1].lower() != "octile":
            raise MapError(
                f"type {short_repr(words[1])} is not read: the MovingAI grid format is "
                "'type octile'",
                source=source,
                field="type",
            )
    else:
        raise MapError("no 'map' line ending the header", source=source, field="header")
    dims = {}
    for key in ("height", "width"):
        if key not in header:
            raise MapError(f"header has no '{key}' line", source=source, field=key)
        try:
            dims[key] = int(header[key])
        except ValueError:
            raise MapError(
                f"{key} must be an integer, got {short_repr(header[key])}", source=source, field=key
            ) from None
        if dims[key] <= 0:
            raise MapError(
                f"the header's {key} = {dims[key]} must be > 0", source=source, field=key
            )
    return dims["height"], dims["width"], i


def _movingai_row(row: str, r: int, table: np.ndarray, w: int, lineno: int, source: str):
    """(w,) uint8 cells of map row ``r`` (file line ``lineno``); ``table`` maps a
    character code to 0, 1 or 2 (unknown)."""
    if len(row) != w:
        raise MapError(
            f"map row {r} has {len(row)} characters, header says width {w}",
            source=source,
            field=f"line {lineno}",
        )
    raw = np.frombuffer(row.encode("utf-8", errors="replace"), dtype=np.uint8)
    if raw.size != w:  # a multi-byte character
        bad_col = next(c for c, ch in enumerate(row) if ord(ch) > 127)
        _bad_char(row[bad_col], lineno, bad_col, source)
    cells = table[raw]
    if (cells == 2).any():
        c = int(np.argmax(cells == 2))
        _bad_char(row[c], lineno, c, source)
    return cells


def _bad_char(ch: str, lineno: int, col: int, source: str) -> None:
    raise MapError(
        f"unknown map character {short_repr(ch)} at line {lineno}, column {col + 1} (passable: "
        f"{' '.join(MOVINGAI_PASSABLE)}; blocked: {' '.join(MOVINGAI_BLOCKED)})",
        source=source,
        field=f"line {lineno}",
    )
