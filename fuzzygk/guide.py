"""The search graph and the Dijkstra guide sequence (paper section 3, eqs. 1-4).

The paper: "sorting them and organizing the shortest sequence of marker points as the
guide coordinates ... This sequence requires no obstacles between the two marker points
before and after, minimizing the total cost", with the cost of moving from the current
point to the next after the previous one (eqs. 1-4)::

    cost = VED + turningPrice,   VED = |next - current|,
    turningPrice = 2 pi r |dtheta| / pi,   dtheta = heading(current -> next)
                                                    - heading(previous -> current)

``r`` is :attr:`fuzzygk.robot.Robot.min_turning_radius`. The paper's eq. 4 uses
``atan`` of slopes; we use the heading of the step in the paper's own convention
(``atan2(dx, dy)``) and wrap ``dtheta`` to [-pi, pi] (:mod:`fuzzygk.angles`), so a U-turn
costs ``2 pi r`` and not 0. The first move turns from the start heading.

**Graph.** Nodes are the start (index 0), the goal (index 1) and the markers. Two nodes
are joined when the robot can drive the straight segment between them: the disc of radius
``robot.width / 2`` swept along it touches no obstacle (:func:`segment_clear`: the swept
disc stays farther than the radius from every obstacle square and the map's outside;
exact when the occupancy grid is passed, as :func:`fuzzygk.stages.build_search_space`
does, conservative by up to ~2.4 cells without it). Driving
aligned with the segment, the footprint stays inside that band of half-width
``width / 2``; at the ends it turns on the spot inside the disc of radius
``half_diagonal``, which the markers' own clearance guarantees.

**What is pruned, and why it is safe.**

* Pairs at the same position (zero length, no heading) are never joined.
* A visible pair (i, k) is left out when a node j lies exactly on the segment (cross
  product exactly 0; markers sit on a half-cell lattice, so this is common along rows and
  columns) and (i, j), (j, k) are both visible: i -> j -> k has the same length, the same
  headings at i and k and zero turning price at j, so the optimal cost is unchanged (up to
  rounding of atan2); the guide sequence just lists j as well. Their count is
  :attr:`~fuzzygk.records.SearchGraph.pruned_edges`. No tolerance is used, because a
  near-collinear detour costs a turning price of ``4 r`` per radian of deviation.
* Cheap rejects that never change the answer: the midpoint of each pair is tested first
  and the sweep jumps ahead by each sample's clearance margin.

**Search.** Because the cost depends on the predecessor, the search runs over directed
edges (previous, current), with a binary heap, and returns the true minimum over all
paths of the graph (:func:`fuzzygk._graph_kernels.guide_kernel`).

**Lazy visibility (the default in** :func:`fuzzygk.stages.build_search_space` **).**
Testing all pairs costs O(n^2) segment tests (337k on maps/env3), most of them for nodes
the search never reaches. :func:`lazy_guide` runs the same A* on the same visibility graph
but builds a node's neighbour list only when a state with that node as "current" is
expanded, and only as far as that state's cost can still matter (successors sorted by
their detour past the goal line; see :func:`fuzzygk._lazy_kernels.lazy_guide_kernel`).
It returns the minimum cost of :func:`guide_sequence` on :func:`search_graph` (up to
rounding of the collinear pruning, ~1e-13), and a :class:`~fuzzygk.records.SearchGraph`
holding only the pairs it tested and found visible (``complete=False``). The pruning of
the lazy search:

* the "u sees w" shortcut rule and "no straight back", exactly as in the full search;
* no collinear pruning: it would need the tests of pairs the search skips, and with the
  shortcut rule it changes nothing for the search (i -> j -> k is skipped when i sees k,
  the edge i -> k taken instead, at the same cost).

**What else keeps the search small** (each leaves the optimum as it is):

* a state closed at a node dominates later ones there that cannot beat it on any successor
  (:func:`fuzzygk._lazy_kernels._dominated`);
* with the occupancy grid the key's length term is :func:`distance_bounds`, a lower bound
  that goes round the walls (steps between open blocks of the map), in place of the
  straight line; it is consistent only to within a block, so states reached again for less
  are opened again;
* pairs whose hops from a landmark of the map differ by more than a segment between them
  could step are blocked without a segment test (:func:`pair_marks`);
* the map's :class:`fuzzygk.memo.SearchMemo` keeps every pair test's answer for the plans
  after.

**Reach test.** Before the search, :func:`reach` floods the open cells of the map for the
search's disc (cells some point of which may be farther than ``width / 2`` from every
obstacle square, 8-connected) from the start's cell and from the goal's: every segment of
a guide sequence is clear for that disc, so a guide sequence crosses a chain of such cells
from one to the other, and when the floods do not meet there is none. The search, which
would test the pairs of every node it can reach before it gives up, is then not run.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from typing import NamedTuple

import numpy as np

from . import _geodesic_kernels as gk
from . import _graph_kernels as gr
from . import _lazy_kernels as lz
from . import _pull_kernels as pk
from . import _reach_kernels as rk
from . import _visibility_kernels as vk
from . import angles
from .errors import InputError
from .records import GuideSequence, SearchGraph
from .robot import Robot
from .search_space import SAMPLE_SPACING, _clearance, _optional_grid, _point, segment_clear

__all__ = [
    "segment_clear",
    "search_graph",
    "guide_sequence",
    "graph_nodes",
    "lazy_guide",
    "reach",
    "open_cells",
    "Reach",
    "pull_guide",
    "turning_price",
    "heading",
    "START_INDEX",
    "GOAL_INDEX",
    "SAMPLE_SPACING",
]

START_INDEX = 0
GOAL_INDEX = 1
#: Work (passes plus segment tests) of one slice of the lazy guide search: tens of
#: milliseconds on a large map, so Ctrl-C takes effect between slices at once.
SLICE_WORK = 1 << 15
#: The pair states of a search that starts from nothing (:func:`_lazy_guide`).
_NO_PAIRS = np.zeros((0, 0), dtype=np.uint8)
#: No lower bound on the guide length but the straight line (:func:`_lazy_guide`).
_NO_BOUND = np.empty(0, dtype=np.float64)


def distance_bounds(grid, clearance, robot: Robot, nodes, memo=None) -> tuple[np.ndarray, float]:
    """``(bound, slack)``: for each node a lower bound on the length of any guide from it
    to the goal (node 1) for the disc of ``robot.width / 2`` that goes round the walls
    (:mod:`fuzzygk._geodesic_kernels`: steps between open blocks of the map, at least the
    straight line; inf where no open block joins the node to the goal), and ``slack``, by
    how much it may fail to be consistent (the block side).

    Parameters
    ----------
    grid, clearance : (H, W) arrays
        The kernels' occupancy grid and its clearance map.
    robot : Robot
    nodes : (n, 2) float64
        :func:`graph_nodes`: start (0), goal (1), markers.
    memo : SearchMemo, optional
        The map's memo: its open blocks for this footprint are reused (computed the first
        time).
    """
    h, w = grid.shape
    side = gk.block_side(h, w)
    radius = 0.5 * robot.width

    def compute():
        return gk.open_blocks_kernel(grid, clearance, radius, side)

    blocks = compute() if memo is None else memo.grid_of(robot, "open blocks", compute)
    hops = _goal_hops(blocks, nodes, side, grid.shape)
    return gk.node_bounds_kernel(nodes, GOAL_INDEX, hops, side, h, w), float(side)


def _goal_hops(blocks, nodes, side: int, shape) -> np.ndarray:
    """The hop field of ``blocks`` (of ``side`` cells on a map of ``shape``) from the goal
    node's blocks (:func:`fuzzygk._geodesic_kernels.block_hops_kernel`)."""
    goal = nodes[GOAL_INDEX]
    sources = gk.point_blocks(goal[0], goal[1], side, shape[0], shape[1])
    return gk.block_hops_kernel(blocks, sources)


def pair_marks(grid, clearance, robot: Robot, nodes, memo=None):
    """``(lo, hi, side)``: each node's hops in the hop fields of a few landmarks of the
    map and of the goal (:func:`fuzzygk._geodesic_kernels.node_marks_kernel`), with which
    the guide search proves pairs of nodes blocked without a segment test
    (:func:`fuzzygk._geodesic_kernels.apart`: a pair whose hops from a landmark differ by
    more than a segment between them could step). The landmarks' fields are kept in
    ``memo`` (a :class:`fuzzygk.memo.SearchMemo`) when given."""
    h, w = grid.shape
    side = gk.landmark_side(h, w)
    radius = 0.5 * robot.width

    def compute():
        blocks = gk.open_blocks_kernel(grid, clearance, radius, side)
        return blocks, gk.landmark_fields(blocks, gk.LANDMARKS)

    blocks, fields = compute() if memo is None else memo.grid_of(robot, "landmarks", compute)
    fields = np.concatenate([fields, _goal_hops(blocks, nodes, side, grid.shape)[None]])
    lo, hi = gk.node_marks_kernel(nodes, fields, blocks, side, h, w)
    return lo, hi, float(side)


#: Work of the guide search's first slice, after which the landmarks' marks are computed
#: (:func:`_sliced_search`).
FIRST_WORK = 1 << 14
#: ``give_up`` of :func:`_lazy_guide` is asked once the search has run this many slices
#: without ending (the reach test it runs is a flood fill of the map: on 8192 x 8192 cells
#: it costs more than most searches, which end within a few slices).
REACH_SLICES = 4
#: Passes of :func:`pull_guide` over the guide points, and halvings of each point's move.
PULL_PASSES = 4
PULL_HALVINGS = 6


def heading(p, q) -> float:
    """Heading of the step p -> q in the paper's convention: ``atan2(dx, dy)``
    (:func:`fuzzygk.angles.bearing`)."""
    return float(angles.bearing(float(p[0]), float(p[1]), float(q[0]), float(q[1])))


def turning_price(dtheta: float, r: float) -> float:
    """Eq. 3 (:func:`fuzzygk._graph_kernels.turning_price`) with ``dtheta`` wrapped to
    [-pi, pi) first (:func:`fuzzygk.angles.wrap`)."""
    return float(gr.turning_price(float(angles.wrap(float(dtheta))), float(r)))


def search_graph(
    clearance,
    robot: Robot,
    start,
    goal,
    markers,
    *,
    prune: bool = True,
    grid=None,
) -> SearchGraph:
    """The visibility graph over start (node 0), goal (node 1) and the markers.

    Parameters
    ----------
    clearance : (H, W) float64
        :func:`fuzzygk.clearance.clearance_map` of the grid.
    robot : Robot
        ``width / 2`` is the swept radius, ``min_turning_radius`` the r of eq. 3.
    start, goal : (2,) array of (x, y)
    markers : (K, 2) array of (x, y)
        Usually :attr:`fuzzygk.records.Markers.points`.
    prune : bool
        Leave out exactly collinear redundant pairs (see the module docstring).
    grid : (H, W) array, optional
        The occupancy grid of ``clearance``: the visibility test is then exact
        (:func:`segment_clear`); without it, conservative.

    Returns
    -------
    SearchGraph
        ``edges`` (E, 2) int64 with i < j, sorted; ``weights`` their lengths.
    """
    c = _clearance(clearance)
    g = _optional_grid(grid, c.shape)
    return _search_graph(c, g, robot, graph_nodes(start, goal, markers), prune)


def _search_graph(c, g, robot: Robot, nodes, prune: bool = True) -> SearchGraph:
    """:func:`search_graph` of checked arrays (the clearance map, the kernels' grid or a
    (0, 0) one, the nodes of :func:`graph_nodes`)."""
    pairs = vk.visible_pairs_kernel(g, c, nodes, 0.5 * robot.width, SAMPLE_SPACING)
    pruned = 0
    if prune and pairs.shape[0]:
        redundant = gr.collinear_redundant_kernel(nodes, pairs)
        pruned = int(redundant.sum())
        pairs = pairs[~redundant]
    d = nodes[pairs[:, 1]] - nodes[pairs[:, 0]]
    return SearchGraph(
        nodes=nodes,
        edges=np.ascontiguousarray(pairs),
        weights=np.hypot(d[:, 0], d[:, 1]),
        start_index=START_INDEX,
        goal_index=GOAL_INDEX,
        turning_radius=float(robot.min_turning_radius),
        pruned_edges=pruned,
    )


def graph_nodes(start, goal, markers) -> np.ndarray:
    """(n, 2) float64 nodes of the search graph: start (0), goal (1), then the markers.

    Raises
    ------
    InputError
        A point is not a finite (x, y).
    """
    s = _point(start, "start")
    g = _point(goal, "goal")
    m = np.asarray(markers, dtype=np.float64).reshape(-1, 2)
    if not np.isfinite(m).all():
        raise InputError("markers must be finite (x, y) points", field="markers")
    return np.ascontiguousarray(np.vstack([np.array([s, g], dtype=np.float64), m]))


def lazy_guide(
    clearance,
    robot: Robot,
    nodes,
    start_heading: float,
    *,
    bucket: float = lz.DETOUR_BUCKET,
    grid=None,
) -> tuple[SearchGraph, GuideSequence, dict]:
    """The guide sequence of :func:`guide_sequence` on :func:`search_graph`, testing only
    the pairs the search needs (see the module docstring).

    Parameters
    ----------
    clearance : (H, W) float64
        :func:`fuzzygk.clearance.clearance_map` of the grid.
    robot : Robot
    nodes : (n, 2) array
        :func:`graph_nodes`: start (0), goal (1), markers.
    start_heading : float or None
        Radians, paper convention; None: free (the first move pays no turning price, for a
        robot at rest that turns on the spot first).
    bucket : float
        Width in cells of the first detour bucket (speed only, never the answer).
    grid : (H, W) array, optional
        The occupancy grid of ``clearance``: the visibility test is then exact
        (:func:`segment_clear`); without it, conservative.

    Returns
    -------
    graph : SearchGraph
        ``edges`` are the pairs found visible while the search ran (i < j, sorted),
        ``complete=False``, ``pruned_edges=0``.
    guide : GuideSequence
    stats : dict
        ``expanded`` states, ``pair_tests`` (segment tests), ``current_nodes`` (nodes
        whose neighbour lists were started), ``continuations``, ``relaxations``.
    """
    c = _clearance(clearance)
    g = _optional_grid(grid, c.shape)
    nd = _check_nodes(nodes)
    h = _start_heading(start_heading)
    if not (math.isfinite(bucket) and bucket > 0):
        raise InputError(f"bucket = {bucket!r} must be > 0", field="bucket")
    return _lazy_guide(c, g, robot, nd, h, float(bucket))


def _lazy_guide(
    c, g, robot: Robot, nd, h, bucket: float = lz.DETOUR_BUCKET, give_up=None, known=None,
    memo=None,
):  # fmt: skip
    """:func:`lazy_guide` of checked arrays (the clearance map, the kernels' grid or a
    (0, 0) one, the nodes of :func:`graph_nodes`), a checked bucket and a start heading
    that is finite or None (free).

    The search runs in slices of :data:`SLICE_WORK` passes and segment tests
    (:func:`fuzzygk._lazy_kernels.lazy_guide_first`, then
    :func:`~fuzzygk._lazy_kernels.lazy_guide_step`), so that Python sees Ctrl-C between
    them (numba's code does not); the answer does not depend on the slicing. ``give_up``,
    when given, is called once if :data:`REACH_SLICES` slices did not end the search: when it
    returns True the search stops there, the goal not found. ``known``, when given, is the (n, n)
    pair-state matrix of earlier searches over the same markers (:mod:`fuzzygk.memo`),
    read and extended in place; the records and the guide are those of a search without
    it, only ``pair_tests`` is smaller. With the occupancy grid the search's lower bound on
    the guide length still to go is :func:`distance_bounds` (its open blocks kept in
    ``memo``, a :class:`fuzzygk.memo.SearchMemo`, when given); without it the straight
    line."""
    h = math.nan if h is None else float(h)
    r = float(robot.min_turning_radius)
    s_pt, g_pt = nd[START_INDEX], nd[GOAL_INDEX]
    if s_pt[0] == g_pt[0] and s_pt[1] == g_pt[1]:  # already there: nothing to drive
        path = np.array([START_INDEX, GOAL_INDEX], dtype=np.int64)
        pairs = np.empty((0, 2), dtype=np.int64)
        st = np.zeros(9, dtype=np.int64)
        guide = GuideSequence(nd[path].copy(), path, 0.0, 0.0, 0.0, found=True)
    else:
        if g.size:
            bound, slack = distance_bounds(g, c, robot, nd, memo)
            marks = lambda: pair_marks(g, c, robot, nd, memo)  # noqa: E731
        else:
            bound, slack, marks = _NO_BOUND, 0.0, None
        path, length, turning, state = _sliced_search(
            g, c, nd, robot, h, bucket, give_up, known, bound, slack, marks
        )
        pairs = lz.looked_up_visible_pairs(state[0], state[4][0])
        st = state[1]
        guide = _guide_record(nd, path, length, turning)
    keys = ("expanded", "pair_tests", "current_nodes", "continuations", "relaxations")
    stats = {k: int(v) for k, v in zip(keys, st[:5], strict=True)}
    return _tested_graph(nd, pairs, r), guide, stats


@contextmanager
def _interrupt_as_such():
    """Ctrl-C while numba hands a kernel's result back (each array it boxes calls Python,
    which then raises) surfaces as a SystemError per array, chained to the
    KeyboardInterrupt: raised as the KeyboardInterrupt it is."""
    try:
        yield
    except SystemError as exc:
        seen, cause = set(), exc
        while cause is not None and id(cause) not in seen:
            if isinstance(cause, KeyboardInterrupt):
                raise KeyboardInterrupt from None
            seen.add(id(cause))
            cause = cause.__cause__ or cause.__context__
        raise


def _sliced_search(
    g, c, nd, robot: Robot, h: float, bucket: float, give_up, known=None, bound=None,
    slack=0.0, marks=None,
):  # fmt: skip
    """The lazy search run to its end in slices (:func:`_lazy_guide`): the first slice and
    the search's start in one kernel (:func:`fuzzygk._lazy_kernels.lazy_guide_first`), the
    next ones each in a call of its own. ``marks``, a function returning the landmarks'
    marks (:func:`pair_marks`), is called when the first slice, of :data:`FIRST_WORK`, has
    not ended the search: the marks only spare segment tests (the same answers, the same
    search), and a search that short does not repay their hop fields. Returns ``(path,
    length, turning, state)``, the path empty when the goal was not found (or the search
    given up)."""
    radius, r = 0.5 * robot.width, float(robot.min_turning_radius)
    with _interrupt_as_such():
        found, path, _, length, turning, state = lz.lazy_guide_first(
            g, c, nd, radius, SAMPLE_SPACING, START_INDEX, GOAL_INDEX, h, r, bucket, True,
            FIRST_WORK, _NO_PAIRS if known is None else known,
            _NO_BOUND if bound is None else bound, float(slack), lz.no_marks(nd.shape[0]),
        )  # fmt: skip
    if found != lz.PAUSED:
        return path, length, turning, state
    if marks is not None:
        state = (*state[:-1], marks())
    for slices in range(1, 1 << 62):  # each slice does SLICE_WORK more: the search ends
        if slices == REACH_SLICES and give_up is not None and give_up():
            return np.empty(0, dtype=np.int64), math.inf, math.inf, state
        with _interrupt_as_such():
            found, state = lz.lazy_guide_step(
                g, c, nd, radius, SAMPLE_SPACING, START_INDEX, h, r, True, state, SLICE_WORK
            )
        if found != lz.PAUSED:
            break
    path, _, length, turning = lz.lazy_guide_end(state, found, START_INDEX, h, r)
    return path, length, turning, state


class Reach(NamedTuple):
    """What :func:`reach` found."""

    #: The floods from the start's and the goal's cell met (a guide sequence may exist).
    joined: bool
    #: When they did not: the side whose flood ran out, ``"start"`` or ``"goal"``.
    closed: str | None = None
    #: The cells that flood filled: the closed-off region, the side's own cell included.
    cells: int = 0

    def reason(self, width: float) -> str:
        """Why the goal is not reachable, for a robot ``width`` cells wide ("" when joined)."""
        if self.joined:
            return ""
        return (
            f"the goal is not reachable from the start: the {self.closed} lies in a region of "
            f"{self.cells:,} cells closed off from the {_other(self.closed)}, with no way out "
            f"as wide as the robot ({width:g} cells)"
        )


def _other(side: str | None) -> str:
    return "goal" if side == "start" else "start"


def open_cells(grid, clearance, radius: float) -> np.ndarray:
    """(H, W) bool: the cells some point of which may lie farther than ``radius`` from every
    obstacle square and the map's outside (free, and clearance +
    :data:`fuzzygk._reach_kernels.OPEN_SLACK` above ``radius``); every point that is
    farther lies in the square of an open cell. The cells :func:`reach` floods."""
    c = _clearance(clearance)
    g = _optional_grid(grid, c.shape)
    return (g == 0) & (c + rk.OPEN_SLACK > float(radius))


def reach(clearance, grid, start, goal, radius: float) -> Reach:
    """Can a path of points each farther than ``radius`` from the obstacles join ``start``
    and ``goal``? Never "no" when one can: a guide sequence (its segments clear for the disc
    of ``radius``, :func:`segment_clear`) crosses a chain of :func:`open_cells`, each
    sharing an edge or a corner with the next, from the start's cell to the goal's; "no" when
    the 8-connected floods of open cells from those two cells do not meet (each cell is
    entered whether open or not) (:func:`fuzzygk._reach_kernels.reach_kernel`).

    Parameters
    ----------
    clearance : (H, W) float64
        :func:`fuzzygk.clearance.clearance_map` of ``grid``.
    grid : (H, W) array
        The occupancy grid, nonzero = obstacle.
    start, goal : (2,) array of (x, y)
        On the map.
    radius : float
        >= 0; the guide search's is ``robot.width / 2``.

    Returns
    -------
    Reach
    """
    c = _clearance(clearance)
    g = _optional_grid(grid, c.shape)
    if g.size == 0:
        raise InputError("reach needs the occupancy grid", field="grid")
    s, q = _point(start, "start"), _point(goal, "goal")
    h, w = g.shape
    for name, (x, y) in (("start", s), ("goal", q)):
        if not (-0.5 <= x <= w - 0.5 and -0.5 <= y <= h - 0.5):
            raise InputError(f"{name} ({x:g}, {y:g}) lies outside the {w} x {h} map", field=name)
    r = float(radius)
    if not (math.isfinite(r) and r >= 0):
        raise InputError(f"radius = {radius!r} must be >= 0", field="radius")
    return _reach(c, g, s, q, r)


def _cell(p, shape) -> np.ndarray:
    """(2,) int64: the cell (x, y) whose square holds the point p (x, y) on the map."""
    h, w = shape
    x = min(max(math.floor(float(p[0]) + 0.5), 0), w - 1)
    y = min(max(math.floor(float(p[1]) + 0.5), 0), h - 1)
    return np.array([x, y], dtype=np.int64)


def _reach(c, g, start, goal, radius: float) -> Reach:
    """:func:`reach` of the kernels' grid and clearance map, points on the map and a checked
    radius."""
    n = g.shape[0] * g.shape[1]
    padded = (g.shape[0] + 2) * (g.shape[1] + 2)  # the kernel's cell numbers
    stack = np.empty(n, dtype=np.int32 if padded < 2**31 else np.int64)
    side, cells = rk.reach_kernel(g, c, _cell(start, g.shape), _cell(goal, g.shape), radius, stack)
    if side == 0:
        return Reach(True)
    return Reach(False, "start" if side == rk.START_SIDE else "goal", int(cells))


def unsearched(nodes, robot: Robot) -> tuple[SearchGraph, GuideSequence]:
    """The records of a guide search not run (:func:`reach` said no): the nodes and no
    pair tested (``complete=False``), no guide sequence."""
    nd = np.ascontiguousarray(np.asarray(nodes, dtype=np.float64).reshape(-1, 2))
    graph = SearchGraph(
        nodes=nd,
        edges=np.empty((0, 2), dtype=np.int64),
        weights=np.empty(0, dtype=np.float64),
        start_index=START_INDEX,
        goal_index=GOAL_INDEX,
        turning_radius=float(robot.min_turning_radius),
        pruned_edges=0,
        complete=False,
    )
    return graph, _guide_record(nd, np.empty(0, dtype=np.int64), math.inf, math.inf)


def _check_nodes(nodes) -> np.ndarray:
    nd = np.ascontiguousarray(np.asarray(nodes, dtype=np.float64).reshape(-1, 2))
    if nd.shape[0] < 2 or not np.isfinite(nd).all():
        raise InputError("nodes must be finite (x, y) points, start and goal first", field="nodes")
    return nd


def _tested_graph(nodes, pairs, r) -> SearchGraph:
    """The record of the pairs the lazy search tested and found visible ((E, 2), i < j)."""
    d = nodes[pairs[:, 1]] - nodes[pairs[:, 0]]
    return SearchGraph(
        nodes=nodes,
        edges=pairs,
        weights=np.hypot(d[:, 0], d[:, 1]),
        start_index=START_INDEX,
        goal_index=GOAL_INDEX,
        turning_radius=r,
        pruned_edges=0,
        complete=False,
    )


def _guide_record(nodes, path, length, turning) -> GuideSequence:
    if path.shape[0] == 0:
        return GuideSequence(
            points=np.empty((0, 2), dtype=np.float64),
            node_indices=np.empty(0, dtype=np.int64),
            cost=math.inf,
            length=math.inf,
            turning_cost=math.inf,
            found=False,
        )
    return GuideSequence(
        points=nodes[path].copy(),
        node_indices=path,
        cost=float(length + turning),
        length=float(length),
        turning_cost=float(turning),
        found=True,
    )


def adjacency(n: int, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """CSR adjacency ``(ptr (n + 1,), nbr (2E,))`` of an undirected edge list."""
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    a = np.concatenate([e[:, 0], e[:, 1]])
    b = np.concatenate([e[:, 1], e[:, 0]])
    order = np.lexsort((b, a))
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(a, minlength=n), out=ptr[1:])
    return ptr, np.ascontiguousarray(b[order])


def guide_sequence(graph: SearchGraph, start_heading: float) -> GuideSequence:
    """Goal[]: the minimum-cost sequence of graph nodes from start to goal (eqs. 1-4).

    Parameters
    ----------
    graph : SearchGraph
    start_heading : float or None
        The robot's heading at the start, radians, paper convention; None: free (the
        first move pays no turning price).

    Returns
    -------
    GuideSequence
        ``found=False`` with empty arrays and infinite costs when the goal cannot be
        reached in the graph.
    """
    h = _start_heading(start_heading)
    nodes = np.ascontiguousarray(np.asarray(graph.nodes, dtype=np.float64).reshape(-1, 2))
    n = nodes.shape[0]
    edges = np.asarray(graph.edges, dtype=np.int64).reshape(-1, 2)
    if edges.size and (edges.min() < 0 or edges.max() >= n):
        raise InputError(f"graph edges must index the {n} nodes", field="edges")
    for name, idx in (("start_index", graph.start_index), ("goal_index", graph.goal_index)):
        if not 0 <= idx < n:
            raise InputError(f"{name} = {idx} is not a node (n = {n})", field=name)
    s_pt, g_pt = nodes[graph.start_index], nodes[graph.goal_index]
    if s_pt[0] == g_pt[0] and s_pt[1] == g_pt[1]:  # already there: nothing to drive
        path = np.array([graph.start_index, graph.goal_index], dtype=np.int64)
        return GuideSequence(nodes[path].copy(), path, 0.0, 0.0, 0.0, found=True)
    ptr, nbr = adjacency(n, edges)
    path, cost, length, turning, _ = gr.guide_kernel(
        nodes, ptr, nbr, int(graph.start_index), int(graph.goal_index), h, graph.turning_radius
    )
    return _guide_record(nodes, path, length, turning)


def _start_heading(start_heading) -> float:
    """The start heading as the kernels take it: a finite float, or NaN for None (free)."""
    if start_heading is None:
        return math.nan
    h = float(start_heading)
    if not math.isfinite(h):
        raise InputError(
            f"start_heading = {start_heading!r} must be finite or None", field="start_heading"
        )
    return h


def pull_guide(
    guide: GuideSequence, clearance, grid, robot: Robot, start_heading=None, room=None
) -> GuideSequence:
    """The guide sequence string-pulled: each inner point slides toward the straight line
    between its neighbours as far as its legs stay as clear as before, and is dropped
    when its neighbours see each other that clearly.

    The markers are sparse (one per ray between obstacles), so the cheapest sequence of
    them may zigzag through a row of doors although a straighter line through the doors
    is open. A point ``p`` between ``a`` and ``b`` moves toward its nearest point on the
    segment ``ab`` (the length ``|a - p| + |p - b|`` falls all the way: it is convex along
    the move), halving the move until it is allowed; ``PULL_PASSES`` passes of
    ``PULL_HALVINGS`` halvings. A move is allowed when both new legs are clear for the
    search's disc of ``width / 2`` (exact) and run no nearer the obstacles than the
    nearer of the old legs (the least clearance lower bound,
    :func:`fuzzygk.search_space.point_clearance`, at points :data:`SAMPLE_SPACING` apart
    along each: :func:`fuzzygk._pull_kernels.leg_clearance`), and the point's own disc is
    clear (exact) for ``half_diagonal`` (the robot can turn on the spot there, as on a
    marker) and for its old clearance up to ``room``. A point is dropped when the leg
    between its neighbours is allowed. So the pull shortens the guide but does not narrow
    its corridor, and a guide point that was roomy (not a narrow corner of
    :class:`fuzzygk.target.GuideFollower`) stays so
    (:func:`fuzzygk._pull_kernels.pull_kernel`).

    Parameters
    ----------
    guide : GuideSequence
        From :func:`lazy_guide` or :func:`guide_sequence`.
    clearance, grid : (H, W) arrays
        :func:`fuzzygk.clearance.clearance_map` and its occupancy grid (exact tests).
    robot : Robot
    start_heading : float or None
        For the turning price of the first leg (None: free), as in the search.
    room : float, optional
        The clearance a guide point keeps, as far as it had it: the planner's
        ``narrow_clearance`` (default: two diagonals, its default).

    Returns
    -------
    GuideSequence
        The same start and goal; ``node_indices`` -1 where a point left its node;
        ``length``, ``turning_cost`` and ``cost`` (eqs. 1-4) of the pulled points.
    """
    if not guide.found or len(guide.points) < 3:
        return guide
    c = _clearance(clearance)
    if grid is None:
        raise InputError("pull_guide needs the occupancy grid (exact tests)", field="grid")
    return _pull_guide(guide, c, _optional_grid(grid, c.shape), robot, start_heading, room)


def _pull_guide(guide: GuideSequence, c, g, robot: Robot, start_heading, room) -> GuideSequence:
    """:func:`pull_guide` with a checked clearance map and the kernels' grid."""
    if not guide.found or len(guide.points) < 3:
        return guide
    pts = np.ascontiguousarray(np.asarray(guide.points, dtype=np.float64).reshape(-1, 2))
    nodes = np.ascontiguousarray(np.asarray(guide.node_indices, dtype=np.int64))
    room = 2.0 * robot.diagonal if room is None else float(room)
    radii = (0.5 * robot.width, robot.half_diagonal, room)
    new, new_nodes = pk.pull_kernel(
        g, c, pts, nodes, radii, SAMPLE_SPACING, PULL_PASSES, PULL_HALVINGS
    )
    if new.shape == pts.shape and np.array_equal(new, pts):
        return guide  # nothing to pull: the search's record, its costs as they were
    return _costed_guide(new, new_nodes, start_heading, robot)


def _costed_guide(points, node_indices, start_heading, robot: Robot) -> GuideSequence:
    """A GuideSequence of ``points`` with the length and turning price of eqs. 1-4."""
    d = np.diff(points, axis=0)
    length = float(np.hypot(d[:, 0], d[:, 1]).sum())
    heads = angles.headings(points)
    turns = list(np.diff(heads))
    if start_heading is not None:
        turns.append(heads[0] - float(start_heading))
    r = float(robot.min_turning_radius)
    turning = float(sum(turning_price(t, r) for t in turns))
    return GuideSequence(points, node_indices, length + turning, length, turning, found=True)
