"""Baseline planners of the paper's section 5 comparison (Table 2): A*, PRM with Dijkstra,
and RRT, for a point or a disc-shaped footprint, plus the kinematic-quality measures that
compare any planner's path.

Every planner returns a :class:`BaselineResult`.
"""

from .astar import astar, inflate
from .prm import prm
from .quality import path_clearance, path_quality, resample
from .result import BaselineResult
from .rrt import rrt

#: The planners by name, in the order of the paper's Table 2.
PLANNERS = {"astar": astar, "prm": prm, "rrt": rrt}

__all__ = [
    "PLANNERS",
    "BaselineResult",
    "astar",
    "inflate",
    "path_clearance",
    "path_quality",
    "prm",
    "resample",
    "rrt",
]
