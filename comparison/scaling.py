"""``--scale auto``: how much to upscale a MovingAI map so that a robot with a footprint fits.

MovingAI maps are drawn for a point agent on unit cells: a door may be one cell wide. The
rule (:func:`auto_scale`): upscale so that the map's narrow passages, the doors and
corridors that hold it together, are at least :data:`PASSAGE_WIDTHS` (two) times the
robot's width, by the smallest power of two, but not beyond :data:`MAX_CELLS` cells in all
(the search stages and the optimum grow with the map's area).

A map's narrowest passage (:func:`narrowest_passage`) is the largest width ``w`` (cells of
the original map) such that the cells covered by free ``w`` x ``w`` squares (a binary
opening), taken in one 4-connected piece, still cover :data:`COVERAGE` of the map's
largest free region: the passages narrower than ``w`` lead only to the last 5 % of the map
(nooks, a few cells beside a wall). On the nine maps of ``data/movingai``:

==========================  ==  ======================================================
map                         w   scale for a 4 x 4 robot
==========================  ==  ======================================================
Berlin_1_256                4   2 (streets of 4 cells and more)
arena2                      5   2
den312d                     2   4
room-64-64-8, room-32-32-4  1   8 (doors of one cell)
maze-128-128-2              1   8 (corridors of two cells, corners of one)
warehouse-10-20-10-2-1      1   8 (aisles of one cell between the shelves)
random-32-32-10             2   4
orz900d                     3   2 (4 would pass 15 million cells; the area cap)
==========================  ==  ======================================================
"""

from __future__ import annotations

import numpy as np

from fuzzygk.checks import check_grid

#: The narrow passages must be at least this many robot widths wide once upscaled.
PASSAGE_WIDTHS = 2.0
#: Share of the largest free region the passages of the narrowest width must keep together.
COVERAGE = 0.95
#: The upscaled map holds at most this many cells (2048 x 2048).
MAX_CELLS = 2048 * 2048
#: Scale factors tried, smallest first.
SCALES = (1, 2, 4, 8, 16, 32)


def _largest_piece(mask: np.ndarray) -> int:
    """Cells in the largest 4-connected piece of ``mask`` (0 when it is empty)."""
    from scipy import ndimage

    labels, n = ndimage.label(mask)
    if n == 0:
        return 0
    return int(np.bincount(labels.ravel())[1:].max())


def passage_coverage(grid, width: int) -> float:
    """Share of the largest free region that free ``width`` x ``width`` squares cover in
    one 4-connected piece (1.0 for ``width`` 1; 0.0 for a map without free cells)."""
    from scipy import ndimage

    free = check_grid(grid) == 0
    whole = _largest_piece(free)
    if whole == 0:
        return 0.0
    square = np.ones((width, width), dtype=bool)
    opened = ndimage.binary_opening(free, structure=square, border_value=0)
    return _largest_piece(opened) / whole


def narrowest_passage(grid, coverage: float = COVERAGE, max_width: int = 64) -> int:
    """The map's narrowest passage that matters, in cells (see the module notes).

    Parameters
    ----------
    grid : (H, W) array_like
        Occupancy grid of the original map, nonzero = obstacle.
    coverage : float
        In (0, 1].
    max_width : int
        The widest passage looked for.

    Returns
    -------
    int
        The largest ``w`` in ``1 .. max_width`` with :func:`passage_coverage` at least
        ``coverage`` (1 when even ``w = 2`` falls short).
    """
    w = 1
    while w < max_width and passage_coverage(grid, w + 1) >= coverage:
        w += 1
    return w


def auto_scale(grid, robot, max_cells: int = MAX_CELLS) -> int:
    """The upscale factor of ``--scale auto`` for ``robot`` on the original map ``grid``.

    The smallest factor of :data:`SCALES` with ``factor * narrowest_passage(grid) >=
    PASSAGE_WIDTHS * robot.width``, lowered to the largest whose map has at most
    ``max_cells`` cells (at least 1).
    """
    g = check_grid(grid)
    need = PASSAGE_WIDTHS * robot.width / narrowest_passage(g)
    k = next((s for s in SCALES if s >= need - 1e-9), SCALES[-1])
    while k > 1 and g.size * k * k > max_cells:
        k //= 2
    return k


def scale_of(scale, grid, robot) -> int:
    """The upscale factor of a ``--scale`` value: a positive integer, or ``"auto"``
    (:func:`auto_scale` of the original map ``grid`` for ``robot``)."""
    if scale == "auto":
        return auto_scale(grid, robot)
    return int(scale)


def upscaled_point(cell, scale: int) -> tuple[float, float]:
    """The centre of cell (x, y)'s block on the map upscaled by ``scale``."""
    off = (scale - 1) / 2.0
    return (cell[0] * scale + off, cell[1] * scale + off)
