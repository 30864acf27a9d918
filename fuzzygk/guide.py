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
(``atan2(dx, dy)``) and wrap ``dtheta`` to [-pi, pi], so a U-turn costs ``2 pi r`` and
not 0. The first move turns from the start heading.

**Graph.** Nodes are the start (index 0), the goal (index 1) and the markers. Two nodes
are joined when the robot can drive the straight segment between them: the disc of radius
``robot.width / 2`` swept along it touches no obstacle (:func:`segment_clear`). Driving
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
"""

from __future__ import annotations

import math

import numpy as np

from . import _graph_kernels as gr
from .errors import InputError
from .records import GuideSequence, SearchGraph
from .robot import Robot
from .search_space import SAMPLE_SPACING, _clearance, _point, segment_clear

__all__ = [
    "segment_clear",
    "search_graph",
    "guide_sequence",
    "turning_price",
    "heading",
    "START_INDEX",
    "GOAL_INDEX",
    "SAMPLE_SPACING",
]

START_INDEX = 0
GOAL_INDEX = 1


def heading(p, q) -> float:
    """Heading of the step p -> q in the paper's convention: ``atan2(dx, dy)``."""
    return math.atan2(float(q[0]) - float(p[0]), float(q[1]) - float(p[1]))


def turning_price(dtheta: float, r: float) -> float:
    """Eq. 3: ``2 pi r |dtheta| / pi`` with ``dtheta`` wrapped to [-pi, pi]."""
    d = math.atan2(math.sin(dtheta), math.cos(dtheta))
    return 2.0 * math.pi * r * abs(d) / math.pi


def search_graph(
    clearance,
    robot: Robot,
    start,
    goal,
    markers,
    *,
    prune: bool = True,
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

    Returns
    -------
    SearchGraph
        ``edges`` (E, 2) int64 with i < j, sorted; ``weights`` their lengths.
    """
    c = _clearance(clearance)
    s = _point(start, "start")
    g = _point(goal, "goal")
    m = np.asarray(markers, dtype=np.float64).reshape(-1, 2)
    if not np.isfinite(m).all():
        raise InputError("markers must be finite (x, y) points", field="markers")
    nodes = np.ascontiguousarray(np.vstack([np.array([s, g], dtype=np.float64), m]))
    pairs = gr.visible_pairs_kernel(c, nodes, 0.5 * robot.width, SAMPLE_SPACING)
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
    start_heading : float
        The robot's heading at the start, radians, paper convention.

    Returns
    -------
    GuideSequence
        ``found=False`` with empty arrays and infinite costs when the goal cannot be
        reached in the graph.
    """
    h = float(start_heading)
    if not math.isfinite(h):
        raise InputError(f"start_heading = {start_heading!r} must be finite", field="start_heading")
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
