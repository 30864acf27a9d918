"""What the search-space stages found on a map, kept with the map for the plans after it.

A static map's search space (paper section 3) does not depend on the start or the goal:
the boundary points depend on the grid alone, the markers on the grid and the robot's
footprint, and whether the robot's disc sweeps clear from one marker to another on the
robot's width. Only the start and the goal, nodes 0 and 1 of the search graph
(:func:`fuzzygk.guide.graph_nodes`), are new in each plan. So a :class:`SearchMemo`, kept
with its :class:`fuzzygk.maps.GridMap` as the clearance map is
(:attr:`fuzzygk.maps.GridMap.search_memo`), holds per map the boundary points and per
footprint the markers, the answer of every pair test a guide search on that map has
made (a lazily filled visibility matrix, as a PRM keeps its roadmap between queries) and
the open blocks and landmark hop fields of the guide search's bound and pair proofs
(:mod:`fuzzygk._geodesic_kernels`). A
later plan on the map starts from those answers and tests only the pairs no plan has
tested yet: the same answers, so the same guide, the same records
(:attr:`fuzzygk.records.SearchGraph.edges` are the pairs this search looked at and found
visible, whatever was known before) and the same step table; only the stage times and the
``pair_tests`` count differ.

The matrix of a footprint is ``(K + 2) x (K + 2)`` bytes for K markers (node indices of
the search graph: rows and columns 0 and 1, the start's and the goal's, are reset at the
start of each search). At most :data:`MAX_FOOTPRINTS` footprints are kept per map, the
least recently used dropped first. The memo is not pickled (a copy of the map starts
empty) and holds only what the plans computed: a plan that is interrupted leaves only
decided answers in it.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable

import numpy as np

from .records import BoundaryPoints, Markers
from .robot import Robot

#: Footprints (robot length and width) whose markers and pair tests a map keeps.
MAX_FOOTPRINTS = 4


def footprint_key(robot: Robot) -> tuple[float, float]:
    """What the markers and the pair tests depend on: the footprint's length and width
    (the markers' fit is the half diagonal, their merge radius half the smaller side, the
    swept disc half the width)."""
    return (float(robot.length), float(robot.width))


class _Footprint:
    """The markers of one footprint and the pair states between the search graph's nodes."""

    __slots__ = ("markers", "pairs", "grids")

    def __init__(self, markers: Markers):
        self.markers = markers
        n = int(markers.points.shape[0]) + 2
        self.pairs = np.zeros((n, n), dtype=np.uint8)
        self.grids: dict[str, object] = {}


class SearchMemo:
    """Boundary points, and per footprint markers and pair tests, of one map (the module
    docstring). Not thread-safe: one plan at a time uses a map's memo."""

    def __init__(self) -> None:
        self._boundary: BoundaryPoints | None = None
        self._footprints: OrderedDict[tuple[float, float], _Footprint] = OrderedDict()

    def boundary(self, compute: Callable[[], BoundaryPoints]) -> BoundaryPoints:
        """The map's boundary points record, ``compute()`` the first time."""
        if self._boundary is None:
            self._boundary = compute()
        return self._boundary

    def markers(self, robot: Robot, compute: Callable[[], Markers]) -> Markers:
        """The markers record of ``robot``'s footprint, ``compute()`` the first time."""
        return self._entry(robot, compute).markers

    def pairs(self, robot: Robot, nodes: int) -> np.ndarray | None:
        """The (n, n) uint8 pair states of ``robot``'s footprint
        (:mod:`fuzzygk._visibility_kernels` ``UNKNOWN`` / ``VISIBLE`` / ``BLOCKED``), for a
        search over its markers with start and goal first (``nodes`` = markers + 2); None
        when the footprint's markers are not known or the count differs (the search then
        starts from nothing)."""
        entry = self._footprints.get(footprint_key(robot))
        if entry is None or entry.pairs.shape[0] != nodes:
            return None
        self._footprints.move_to_end(footprint_key(robot))
        return entry.pairs

    def _entry(self, robot: Robot, compute: Callable[[], Markers]) -> _Footprint:
        key = footprint_key(robot)
        entry = self._footprints.get(key)
        if entry is None:
            entry = _Footprint(compute())
            self._footprints[key] = entry
            while len(self._footprints) > MAX_FOOTPRINTS:
                self._footprints.popitem(last=False)
        self._footprints.move_to_end(key)
        return entry

    def grid_of(self, robot: Robot, name: str, compute: Callable[[], object]):
        """What the guide search derives from the grid for ``robot``'s disc under ``name``
        (the open blocks of its length bound and the landmarks' hop fields,
        :mod:`fuzzygk._geodesic_kernels`), ``compute()`` the first time; kept only for a
        footprint whose markers are kept."""
        entry = self._footprints.get(footprint_key(robot))
        if entry is None:
            return compute()
        if name not in entry.grids:
            entry.grids[name] = compute()
        return entry.grids[name]

    @property
    def nbytes(self) -> int:
        """Bytes held by the pair matrices and the grids derived for the search (the
        records are the plans')."""
        total = 0
        for e in self._footprints.values():
            total += e.pairs.nbytes
            for g in e.grids.values():
                total += sum(a.nbytes for a in (g if isinstance(g, tuple) else (g,)))
        return total

    def known_pairs(self, robot: Robot) -> int:
        """Pairs of distinct markers of ``robot``'s footprint whose state is known."""
        entry = self._footprints.get(footprint_key(robot))
        if entry is None:
            return 0
        block = entry.pairs[2:, 2:]
        return int(np.count_nonzero(block)) // 2
