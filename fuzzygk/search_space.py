"""Search space design (paper section 3): boundary points and markers.

The paper: "a point can be judged as a boundary point when at least one of the four
directions up, down, left, right ... can touch the feasible area. However, to reduce the
number of boundary points ... the points that can touch the feasible area in at least two
directions are selected as boundary points. After that, a line segment is made from the
boundary point to explore the feasible area until the next obstacle is encountered. The
midpoint of the line segment ... is taken as a marker point."

Here:

* a **boundary point** is an obstacle cell with at least two free 4-neighbours (outside
  the map is not free). A solid rectangle standing in free space yields its four corners;
* from each boundary point four **rays** (left, right, up, down) run through free space.
  The ray's segment runs from the first free cell to the last free cell before the next
  obstacle cell or the map edge; its midpoint is a **raw marker**. When the first
  neighbour in a direction is an obstacle (or off the map) there is no segment and no
  marker: that direction looks into the obstacle itself;
* a raw marker is **dropped** when the robot's footprint does not fit there: its exact
  distance to the nearest obstacle square (or the map's outside) is not greater than the
  robot's half diagonal, the radius of a disc holding the footprint in every orientation
  (:func:`marker_fits`; the clearance bounds decide all but the close calls, which are
  measured square by square);
* the fitting markers are **merged**: visited by decreasing clearance lower bound
  (:func:`point_clearance`; ties by raw index),
  each is kept unless a kept marker lies within ``merge_radius``. The default radius is
  half the footprint's smaller side: the robot standing on the kept marker, in any
  orientation, covers every marker merged into it, so those give the guide no place to go
  that the kept one does not. Keeping the largest clearance keeps the safest target (a
  ray's midpoint in a wide room is pulled towards the room's centre this way). Merging is
  a heuristic: a merged marker may see a node the kept one does not, so it can in rare
  cases lengthen the guide sequence; ``merge_radius=0`` merges exact duplicates only (two
  boundary points facing each other across a run give the same midpoint).

:func:`segment_clear` (the swept-disc line-of-sight test of the search graph, also used by
the controller for "goal in line of sight") lives here: it reads the clearance map, and
the occupancy grid too when it is given (then it is exact).
"""

from __future__ import annotations

import math

import numpy as np

from . import _grid_kernels as gk
from . import _visibility_kernels as vk
from .checks import check_clearance, check_grid, check_point, kernel_grid
from .clearance import clearance_map
from .docstrings import shared_parameters
from .errors import InputError
from .records import BoundaryPoints, Markers
from .robot import Robot

__all__ = [
    "as_grid",
    "boundary_points",
    "raw_markers",
    "point_clearance",
    "marker_fits",
    "markers",
    "default_merge_radius",
    "segment_clear",
    "LineOfSight",
    "SAMPLE_SPACING",
]

#: Largest spacing of the samples of :func:`segment_clear`, in cells.
SAMPLE_SPACING = vk.SAMPLE_SPACING


#: The occupancy grid check, :func:`fuzzygk.checks.check_grid` ((H, W) C-contiguous uint8
#: 0/1, nonzero = obstacle; no copy when already so), under its older name.
as_grid = check_grid
#: The clearance map check, :func:`fuzzygk.checks.check_clearance` (same shape as the grid).
_as_clearance = check_clearance


def boundary_points(grid) -> np.ndarray:
    """Boundary points: obstacle cells touching free space in at least two of the four
    directions (up, down, left, right; outside the map is not free).

    Parameters
    ----------
    grid : (H, W) array_like
        Occupancy grid, nonzero = obstacle.

    Returns
    -------
    (N, 2) ndarray of float64
        (x, y) cell centres, sorted row-major (by y, then x).
    """
    return _boundary_points(check_grid(grid))


def _boundary_points(g: np.ndarray) -> np.ndarray:
    """:func:`boundary_points` of a checked grid (:func:`fuzzygk.checks.check_grid`)."""
    return gk.boundary_points_kernel(g).astype(np.float64)


@shared_parameters("grid")
def raw_markers(grid, boundary: np.ndarray | None = None) -> np.ndarray:
    """Raw markers: midpoints of the free runs next to each boundary point.

    Parameters
    ----------
    boundary : (N, 2) array of integer-valued (x, y), optional
        Boundary points; :func:`boundary_points` of ``grid`` by default.

    Returns
    -------
    (M, 2) ndarray of float64
        (x, y) midpoints, ordered by boundary point, then ray direction (left, right, up,
        down); coordinates are integers or half-integers. ``M <= 4 N``.
    """
    g = check_grid(grid)
    cells = _boundary_cells(g, boundary)
    raw, _ = gk.ray_markers_kernel(g, cells, gk.RAY_DX, gk.RAY_DY)
    return raw


def _boundary_cells(g: np.ndarray, boundary) -> np.ndarray:
    if boundary is None:
        return gk.boundary_points_kernel(g)
    b = np.asarray(boundary, dtype=np.float64).reshape(-1, 2)
    cells = np.rint(b).astype(np.int64)
    h, w = g.shape
    if (
        (cells[:, 0] < 0).any()
        or (cells[:, 0] >= w).any()
        or (cells[:, 1] < 0).any()
        or (cells[:, 1] >= h).any()
    ):
        raise InputError("boundary points must lie on the map", field="boundary")
    return np.ascontiguousarray(cells)


def point_clearance(clearance: np.ndarray, points) -> np.ndarray:
    """A lower bound on the distance from each point to the nearest obstacle square.

    Parameters
    ----------
    clearance : (H, W) float64
        :func:`fuzzygk.clearance.clearance_map` of the grid.
    points : (N, 2) array of (x, y)

    Returns
    -------
    (N,) ndarray of float64
        ``clearance`` at the nearest cell centre minus the distance to that centre
        (negative off the map).
    """
    c = np.ascontiguousarray(np.asarray(clearance, dtype=np.float64))
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    return gk.points_clearance_lb(c, p)


@shared_parameters("grid")
def marker_fits(grid, points, radius: float, clearance: np.ndarray | None = None) -> np.ndarray:
    """Exactly: is each point farther than ``radius`` from every obstacle square and from
    the map's outside (the disc of ``radius`` about it does not touch an obstacle)?

    Parameters
    ----------
    points : (N, 2) array of (x, y)
    radius : float
        >= 0; :attr:`fuzzygk.robot.Robot.half_diagonal` for the markers.
    clearance : (H, W) float64, optional
        :func:`fuzzygk.clearance.clearance_map` of ``grid`` (computed when not given); its
        bounds decide all but the close calls, which are measured square by square.

    Returns
    -------
    (N,) ndarray of bool
    """
    g = check_grid(grid)
    c = clearance_map(g) if clearance is None else check_clearance(clearance, g.shape)
    r = float(radius)
    if not (math.isfinite(r) and r >= 0):
        raise InputError(f"radius = {radius!r} must be >= 0", field="radius")
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if not np.isfinite(p).all():
        raise InputError("points must be finite (x, y)", field="points")
    return gk.points_fit(g, c, np.ascontiguousarray(p), r)


def default_merge_radius(robot: Robot) -> float:
    """Half the footprint's smaller side: the disc the footprint covers in any orientation."""
    return 0.5 * min(robot.length, robot.width)


@shared_parameters("grid")
def markers(
    grid,
    robot: Robot,
    *,
    clearance: np.ndarray | None = None,
    boundary: np.ndarray | None = None,
    merge_radius: float | None = None,
) -> Markers:
    """Markers of paper section 3: ray midpoints where the robot fits, near-duplicates merged.

    Parameters
    ----------
    robot : Robot
    clearance : (H, W) float64, optional
        :func:`fuzzygk.clearance.clearance_map` of ``grid`` (computed when not given).
    boundary : (N, 2) array, optional
        Boundary points (computed when not given).
    merge_radius : float, optional
        Markers within this distance of a kept marker are merged into it;
        :func:`default_merge_radius` by default, 0 merges exact duplicates only.

    Returns
    -------
    Markers
        ``points`` are ordered by their index in ``raw`` (``source`` increasing).
    """
    g = check_grid(grid)
    c = clearance_map(g) if clearance is None else check_clearance(clearance, g.shape)
    radius = default_merge_radius(robot) if merge_radius is None else float(merge_radius)
    if not (np.isfinite(radius) and radius >= 0):
        raise InputError(f"merge_radius = {merge_radius!r} must be >= 0", field="merge_radius")
    return _markers(g, c, robot, boundary, radius)


def _markers(g: np.ndarray, c: np.ndarray, robot: Robot, boundary, radius: float) -> Markers:
    """:func:`markers` of a checked grid and clearance map and a checked merge radius."""
    cells = _boundary_cells(g, boundary)
    raw, _ = gk.ray_markers_kernel(g, cells, gk.RAY_DX, gk.RAY_DY)
    kept, dropped = _merge(raw, g, c, robot.half_diagonal, radius)
    return Markers(
        raw=raw,
        points=raw[kept].copy(),
        source=kept,
        merge_radius=radius,
        dropped_no_fit=dropped,
        merged=int(raw.shape[0] - dropped - kept.shape[0]),
    )


def _merge(raw, grid, clearance, fit, radius):
    """Indices into ``raw`` of the kept markers (increasing) and the number that did not fit."""
    shape = grid.shape
    clr = gk.points_clearance_lb(clearance, raw)
    fits = np.flatnonzero(gk.points_fit(grid, clearance, raw, fit))
    # decreasing clearance, ties by raw index: a stable sort of -clearance
    order = fits[np.argsort(-clr[fits], kind="stable")]
    kept = gk.merge_kernel(raw, np.ascontiguousarray(order), radius, shape[1], shape[0])
    return np.sort(kept), int(raw.shape[0] - fits.shape[0])


def boundary_record(grid) -> BoundaryPoints:
    """:class:`~fuzzygk.records.BoundaryPoints` of ``grid``."""
    return BoundaryPoints(points=boundary_points(grid))


def _point(p, name: str) -> tuple[float, float]:
    """A finite point (x, y) as floats (:func:`fuzzygk.checks.check_point`)."""
    a = check_point(p, name)
    return float(a[0]), float(a[1])


def _clearance(clearance) -> np.ndarray:
    c = np.ascontiguousarray(np.asarray(clearance, dtype=np.float64))
    if c.ndim != 2 or c.size == 0:
        raise InputError(
            f"clearance map must be a non-empty 2-D array, got shape {c.shape}", field="clearance"
        )
    return c


def _optional_grid(grid, shape) -> np.ndarray:
    """The occupancy grid for the exact kernels (:func:`fuzzygk.checks.kernel_grid`), or a
    (0, 0) array (conservative) for None."""
    if grid is None:
        return np.zeros((0, 0), dtype=np.uint8)
    g = kernel_grid(grid)
    if g.shape != tuple(shape):
        raise InputError(
            f"occupancy grid has shape {g.shape}, the clearance map {tuple(shape)}", field="grid"
        )
    return g


def segment_clear(clearance, p, q, radius: float, grid=None) -> bool:
    """Is the segment p -> q *clear* for a disc of ``radius``?

    **Clear** means: every point of the segment is farther than ``radius`` (strictly) from
    every obstacle square and from the map's outside, i.e. the disc swept from p to q does
    not even touch an obstacle (the convention of :mod:`fuzzygk._disc_kernels` and of the
    baselines' exact test). A segment that grazes an obstacle at exactly ``radius`` is not
    clear. A point (p == q) is clear when its disc is.

    With ``grid`` the answer is **exact**, that of the square-by-square test of the whole
    segment (:func:`fuzzygk._disc_kernels.segment_free_exact`): samples at most
    :data:`SAMPLE_SPACING` apart prove the segment clear from the clearance lower bound
    (sphere tracing: where the margin is large the sweep jumps ahead by it); where a sample
    fails, an upper bound on the true distance (``clearance + sqrt(1/2) - 1/2`` at the
    nearest cell plus the offset from its centre) below ``radius`` proves it blocked; the
    remaining near misses are decided square by square (see
    :func:`fuzzygk._visibility_kernels.segment_clear_kernel`).

    Without ``grid`` only the certificate runs: conservative, False wherever the lower
    bound cannot prove the segment clear; True is then still always right, and any segment
    whose true distance to the obstacles is at least ``radius + 2.4`` everywhere is found
    clear (the clearance map's and the nearest centre's slack plus half the spacing).

    The answer does not depend on the order of p and q.

    Parameters
    ----------
    clearance : (H, W) float64
        :func:`fuzzygk.clearance.clearance_map` of the grid.
    p, q : (2,) array of (x, y)
    radius : float
        >= 0.
    grid : (H, W) array, optional
        The occupancy grid of ``clearance`` (nonzero = obstacle); makes the test exact.
    """
    c = _clearance(clearance)
    g = _optional_grid(grid, c.shape)
    px, py = _point(p, "p")
    qx, qy = _point(q, "q")
    radius = float(radius)
    if not (math.isfinite(radius) and radius >= 0):
        raise InputError(f"radius = {radius!r} must be >= 0", field="radius")
    return bool(vk.segment_clear_kernel(g, c, px, py, qx, qy, radius, SAMPLE_SPACING))


class LineOfSight:
    """:func:`segment_clear` with the grid, for one disc radius on one map, checked once.

    The planner asks it once or twice per step; :func:`segment_clear` checks its arrays on
    every call (a grid check reads the whole grid), this does so when it is built.

    Parameters
    ----------
    clearance : (H, W) float64
    grid : (H, W) array
        The occupancy grid of ``clearance``: the answers are exact.
    radius : float >= 0
    checked : bool
        True: ``clearance`` and ``grid`` are already the kernels' arrays (the planner's,
        checked where the plan entered), taken as they are.
    """

    def __init__(self, clearance, grid, radius: float, *, checked: bool = False):
        self.clearance = clearance if checked else _clearance(clearance)
        self.grid = grid if checked else _optional_grid(grid, self.clearance.shape)
        self.radius = float(radius)
        if not (math.isfinite(self.radius) and self.radius >= 0):
            raise InputError(f"radius = {radius!r} must be >= 0", field="radius")

    def clear(self, px: float, py: float, qx: float, qy: float) -> bool:
        """:func:`segment_clear` from (px, py) to (qx, qy); the caller passes finite
        Python floats."""
        return vk.segment_clear_kernel(
            self.grid, self.clearance, px, py, qx, qy, self.radius, SAMPLE_SPACING
        )
