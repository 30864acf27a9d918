"""The search-space stages of a plan (paper section 3), listed in one place.

::

    clearance        fuzzygk.clearance.clearance_map       (H, W) distance lower bounds
    boundary_points  fuzzygk.search_space.boundary_points  obstacle cells with >= 2 free sides
    markers          fuzzygk.search_space.markers          ray midpoints that fit, merged
    graph            fuzzygk.guide.graph_nodes             start, goal, markers (the nodes)
    guide            fuzzygk.guide.lazy_guide              A* over (previous, current),
                                                           testing visibility on demand,
                     fuzzygk.guide.pull_guide              then string-pulled
                                                           (first fuzzygk.guide.reach:
                                                           no search when no way joins
                                                           start and goal)

:func:`build_search_space` runs them in this order and hands each record (and a
:class:`~fuzzygk.records.StageTiming` after each stage) to ``emit``.

**The graph and guide stages are one search.** By default the visibility graph is not
built up front: :func:`fuzzygk.guide.lazy_guide` tests a pair of nodes only when the
guide search needs it (the minimum cost is that of the full graph; see
:mod:`fuzzygk.guide`). Both pass the occupancy grid to the visibility test, which is
then exact (:func:`fuzzygk.search_space.segment_clear`), and the markers' fit test is
exact too (:func:`fuzzygk.search_space.marker_fits`). So the ``graph`` time is only the
assembly of the node array, the ``guide`` time is the whole search including every
segment test, and the :class:`~fuzzygk.records.SearchGraph` record, emitted once the
search has ended (just
before the ``graph`` timing), holds the **edges that were evaluated**: every visible pair
found while the search ran, with ``complete=False``; it is not the visibility graph.
``full_graph=True`` restores the two stages of before: ``graph`` tests every pair
(:func:`fuzzygk.guide.search_graph`, collinear pruning), ``guide`` searches that graph
(:func:`fuzzygk.guide.guide_sequence`), and the record is the complete visibility graph,
e.g. for drawing it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .checks import check_clearance, check_number, check_point, kernel_grid
from .clearance import clearance_of_kernel_grid
from .docstrings import shared_parameters
from .errors import InputError
from .guide import (
    _lazy_guide,
    _pull_guide,
    _reach,
    _search_graph,
    graph_nodes,
    guide_sequence,
    unsearched,
)
from .records import BoundaryPoints, GuideSequence, Markers, SearchGraph, StageTiming
from .robot import Robot
from .search_space import _boundary_points, _markers, default_merge_radius

#: Stage names, in the order they run (the keys of :attr:`SearchSpace.timings`).
STAGES = ("clearance", "boundary_points", "markers", "graph", "guide")


@dataclass(frozen=True)
class SearchSpace:
    """Everything section 3 produces for one start and goal.

    Attributes
    ----------
    boundary, markers, graph, guide : the stage records
        ``graph`` is the complete visibility graph only with ``full_graph=True``
        (``graph.complete``); by default it holds the pairs the lazy search found visible.
    timings : dict
        Stage name (:data:`STAGES`) -> wall-clock seconds (``time.perf_counter``).
    clearance : (H, W) float64
        :func:`fuzzygk.clearance.clearance_map` of the grid.
    unreachable : str
        Why the goal cannot be reached (:meth:`fuzzygk.guide.Reach.reason`) when the reach
        test said so and the guide search was not run; "" otherwise.
    """

    boundary: BoundaryPoints
    markers: Markers
    graph: SearchGraph
    guide: GuideSequence
    timings: dict
    clearance: np.ndarray
    unreachable: str = ""


@shared_parameters("grid")
def build_search_space(
    grid,
    robot: Robot,
    start,
    goal,
    start_heading: float,
    *,
    clearance: np.ndarray | Callable[[], np.ndarray] | None = None,
    emit: Callable[[object], None] | None = None,
    full_graph: bool = False,
    room: float | None = None,
) -> SearchSpace:
    """Run the search-space stages: clearance, boundary points, markers, graph, guide.

    Parameters
    ----------
    robot : Robot
    start, goal : (2,) array of (x, y)
        On the map.
    start_heading : float or None
        Radians, paper convention; None: free (a robot at rest that turns on the spot
        first: the guide's first move pays no turning price).
    clearance : (H, W) float64 or callable, optional
        A precomputed :func:`fuzzygk.clearance.clearance_map` (its stage then takes ~0 s),
        or a function returning it, called on the clearance stage's clock (the planner
        passes the map's, :attr:`fuzzygk.maps.GridMap.clearance`, computed once per map).
    emit : callable, optional
        Called with each record as it is produced, and with a ``StageTiming`` after each
        stage (lazy search: the graph record and its timing come when the search ends).
    full_graph : bool
        Test every pair of nodes and record the complete visibility graph (slow on maps
        with many markers); by default only the pairs the guide search needs.
    room : float, optional
        The clearance a guide point keeps in the string-pull, as far as it had it
        (:func:`fuzzygk.guide.pull_guide`; the planner passes its ``narrow_clearance``).

    Returns
    -------
    SearchSpace
        ``guide.found`` is False when the graph does not join start and goal.

    Raises
    ------
    InputError
        The grid is not 2-D, a point is off the map, the heading is not finite.
    """
    g = kernel_grid(grid)
    s = check_point(start, "start", g.shape)
    q = check_point(goal, "goal", g.shape)
    if not isinstance(robot, Robot):
        raise InputError(f"robot must be a fuzzygk.robot.Robot, got {type(robot).__name__}")
    h = None if start_heading is None else check_number(start_heading, "start_heading")
    return _search_space(g, robot, GuideTask(s, q, h, room), clearance, emit, full_graph)


class GuideTask(NamedTuple):
    """What the guide stages search: from ``start`` to ``goal`` ((2,) float64 (x, y),
    on the map), leaving with ``start_heading`` (radians, paper convention; None: free),
    a pulled guide point keeping the clearance ``room`` (None: the default of
    :func:`fuzzygk.guide.pull_guide`)."""

    start: np.ndarray | tuple[float, float]
    goal: np.ndarray | tuple[float, float]
    start_heading: float | None
    room: float | None


def _search_space(
    g, robot: Robot, task: GuideTask, clearance, emit, full_graph: bool = False, memo=None
) -> SearchSpace:
    """:func:`build_search_space` of the kernels' grid (:func:`fuzzygk.checks.kernel_grid`,
    checked where the plan entered) and a checked ``task``; the stages below take the grid
    as it is. ``memo``: the :class:`fuzzygk.memo.SearchMemo` of the map ``g`` is the grid
    of (and ``clearance`` its clearance map), or None: the boundary points, the markers and
    the pair tests are taken from it where known and kept in it."""
    clock = _StageClock(emit)
    c, boundary, mk = _grid_stages(g, robot, clearance, clock, memo)
    if full_graph:
        graph, guide, why = _guide_on_full_graph(g, c, robot, task, mk.points, clock)
    else:
        graph, guide, why = _guide_lazily(g, c, robot, task, mk.points, clock, memo)
    return SearchSpace(
        boundary=boundary,
        markers=mk,
        graph=graph,
        guide=guide,
        timings=clock.timings,
        clearance=c,
        unreachable=why,
    )


class _StageClock:
    """Stage name -> seconds; hands each stage's record, then its timing, to ``emit``."""

    def __init__(self, emit: Callable[[object], None] | None):
        self.emit = emit
        self.timings: dict[str, float] = {}

    def done(self, stage: str, t0: float, record=None, seconds: float | None = None) -> None:
        self.timings[stage] = time.perf_counter() - t0 if seconds is None else seconds
        if self.emit is not None:
            if record is not None:
                self.emit(record)
            self.emit(StageTiming(stage=stage, seconds=self.timings[stage]))


def _grid_stages(g, robot, clearance, clock, memo=None):
    """clearance, boundary_points, markers: (clearance map, BoundaryPoints, Markers), the
    last two from ``memo`` when it has them."""
    t0 = time.perf_counter()
    if callable(clearance):
        clearance = clearance()
    c = clearance_of_kernel_grid(g) if clearance is None else check_clearance(clearance, g.shape)
    clock.done("clearance", t0)

    t0 = time.perf_counter()

    def find_boundary():
        return BoundaryPoints(points=_boundary_points(g))

    boundary = find_boundary() if memo is None else memo.boundary(find_boundary)
    clock.done("boundary_points", t0, boundary)

    t0 = time.perf_counter()

    def find_markers():
        return _markers(g, c, robot, boundary.points, default_merge_radius(robot))

    mk = find_markers() if memo is None else memo.markers(robot, find_markers)
    clock.done("markers", t0, mk)
    return c, boundary, mk


def _guide_on_full_graph(g, c, robot, task: GuideTask, marker_points, clock):
    """graph: every pair of nodes tested; guide: the reach test, then the search on that
    complete graph, pulled. Returns (graph, guide, why the goal is unreachable or "")."""
    s, q, h, room = task
    t0 = time.perf_counter()
    graph = _search_graph(c, g, robot, graph_nodes(s, q, marker_points))
    clock.done("graph", t0, graph)
    t0 = time.perf_counter()
    why = _unreachable(g, c, robot, task)
    guide = unsearched(graph.nodes, robot)[1] if why else guide_sequence(graph, h)
    guide = _pull_guide(guide, c, g, robot, h, room)
    clock.done("guide", t0, guide)
    return graph, guide, why


def _guide_lazily(g, c, robot, task: GuideTask, marker_points, clock, memo=None):
    """graph: only the node array; guide: the lazy search, segment tests included, and the
    pull. A search that its first :data:`fuzzygk.guide.REACH_SLICES` slices do not end runs
    the reach test, and stops when it fails: on a large map its cost (a flood fill) is paid
    by long searches only; a search that fails before runs it after, for the reason.
    Returns (graph, guide, why the goal is unreachable or "")."""
    s, q, h, room = task
    t0 = time.perf_counter()
    nodes = graph_nodes(s, q, marker_points)
    t_nodes = time.perf_counter() - t0
    t0 = time.perf_counter()
    why = []  # the reach test runs only when the search's first slices do not end it

    def give_up() -> bool:
        why.append(_unreachable(g, c, robot, task))
        return bool(why[0])

    known = None if memo is None else memo.pairs(robot, nodes.shape[0])
    graph, guide, _ = _lazy_guide(c, g, robot, nodes, h, give_up=give_up, known=known, memo=memo)
    if not guide.found and not why:  # ended in its first slices: why, when the test knows
        give_up()
    guide = _pull_guide(guide, c, g, robot, h, room)
    t_search = time.perf_counter() - t0
    clock.done("graph", t0, graph, seconds=t_nodes)
    clock.done("guide", t0, guide, seconds=t_search)
    return graph, guide, "".join(why)


def _unreachable(g, c, robot: Robot, task: GuideTask) -> str:
    """ "" when the reach test (:func:`fuzzygk.guide.reach`, the search's disc of
    ``width / 2``) lets the guide search run, else why it cannot find a guide."""
    reach = _reach(c, g, task.start, task.goal, 0.5 * robot.width)
    return reach.reason(robot.width)


def replan_guide(grid, clearance, robot: Robot, markers, start, goal, start_heading, room=None):
    """The guide sequence searched again from ``start`` (the robot's pose) over the same
    markers: the lazy search of the ``guide`` stage (:func:`fuzzygk.guide.lazy_guide`),
    string-pulled (:func:`fuzzygk.guide.pull_guide`).

    Parameters
    ----------
    grid, clearance : (H, W) arrays of the plan
    robot : Robot
    markers : (K, 2) float64
        The plan's kept markers (:attr:`SearchSpace.markers` ``.points``).
    start, goal : (x, y)
    start_heading : float or None
        None: free (a robot at rest that turns on the spot).
    room : float, optional
        As in :func:`build_search_space`.

    Returns
    -------
    GuideSequence
        ``found`` False when the goal cannot be reached from ``start``.
    """
    g = kernel_grid(grid)
    c = check_clearance(clearance, g.shape)
    h = None if start_heading is None else check_number(start_heading, "start_heading")
    return _replan_guide(g, c, robot, markers, GuideTask(start, goal, h, room))


def _replan_guide(g, c, robot: Robot, markers, task: GuideTask, memo=None) -> GuideSequence:
    """:func:`replan_guide` of the plan's checked grid and clearance map; ``memo`` as in
    :func:`_search_space`."""
    nodes = graph_nodes(task.start, task.goal, markers)
    known = None if memo is None else memo.pairs(robot, nodes.shape[0])
    _, guide, _ = _lazy_guide(c, g, robot, nodes, task.start_heading, known=known, memo=memo)
    return _pull_guide(guide, c, g, robot, task.start_heading, task.room)
