"""The outcome of one baseline plan (A*, PRM, RRT), in one shape for every planner."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: ``reason`` of every successful plan.
FOUND = "found"


@dataclass(frozen=True)
class BaselineResult:
    """What a baseline planner returns.

    Parameters
    ----------
    planner : str
        ``"astar"``, ``"prm"`` or ``"rrt"``.
    success : bool
        True when a collision-free path from start to goal was found.
    reason : str
        ``"found"`` on success, otherwise why not (in a sentence).
    path : (K, 2) ndarray of float64
        (x, y) waypoints, start first, goal last; ``(0, 2)`` on failure. Read-only.
    length : float
        Sum of the segment lengths of ``path``; ``nan`` on failure.
    seconds : float
        Wall time of the plan (input checks and result assembly included).
    expanded : int
        A*: nodes expanded (closed). PRM: configurations sampled. RRT: iterations run.
    seed : int or None
        The seed of a sampling planner; None for A*.
    """

    planner: str
    success: bool
    reason: str
    path: np.ndarray = field(repr=False)
    length: float
    seconds: float
    expanded: int
    seed: int | None = None

    def __post_init__(self):
        path = np.array(self.path, dtype=np.float64).reshape(-1, 2)
        path.setflags(write=False)
        object.__setattr__(self, "path", path)
        object.__setattr__(self, "length", float(self.length))
        object.__setattr__(self, "seconds", float(self.seconds))
        object.__setattr__(self, "expanded", int(self.expanded))

    @property
    def n_waypoints(self) -> int:
        return int(self.path.shape[0])


def polyline_length(path: np.ndarray) -> float:
    """Sum of the segment lengths of a ``(K, 2)`` polyline (0 for K <= 1)."""
    path = np.asarray(path, dtype=np.float64)
    if path.shape[0] < 2:
        return 0.0
    return float(np.hypot(*np.diff(path, axis=0).T).sum())


def walk_back(parent, end: int) -> np.ndarray:
    """(K,) int64 node indices from the root to ``end`` along ``parent`` links.

    ``parent[i]`` is the node before ``i``, negative at the root (a search tree, or the
    predecessors :func:`scipy.sparse.csgraph.dijkstra` returns); ``end`` must be reached
    from the root. The walk is bounded by the number of nodes.
    """
    order = [int(end)]
    for _ in range(len(parent)):
        before = int(parent[order[-1]])
        if before < 0:
            break
        order.append(before)
    return np.array(order[::-1], dtype=np.int64)


def success(planner: str, path, seconds: float, expanded: int, seed=None) -> BaselineResult:
    """A successful result whose length is measured on ``path``."""
    return BaselineResult(
        planner, True, FOUND, path, polyline_length(path), seconds, expanded, seed
    )


def failure(planner: str, reason: str, seconds: float, expanded: int, seed=None) -> BaselineResult:
    """A failed result: empty path, nan length."""
    return BaselineResult(
        planner, False, reason, np.empty((0, 2)), math.nan, seconds, expanded, seed
    )
