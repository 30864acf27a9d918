"""Baseline planners of the paper's section 5 comparison (Table 2): A*, PRM with Dijkstra,
and RRT, for a point or a disc-shaped footprint, plus the kinematic-quality measures that
compare any planner's path and the exact collision test for the disc (:class:`DiscChecker`).
Planners that drive the robot's own steps, and the steps' checks, live in their modules:
:mod:`.hybrid_astar` (Hybrid A*), :mod:`.mk_fuzzy_prm` (Montana and Keshari's fuzzy PRM,
reconstructed) and :mod:`.drive` (the step table of any path and its exact checks).

Every planner returns a :class:`BaselineResult` (those that plan steps a
:class:`.drive.StepsResult`). Running them on scenarios side by side is
the comparison harness's job (the top-level package ``comparison``, whose registry names
every planner).
"""

from .astar import astar, inflate
from .collision import DiscChecker, disc_problem
from .prm import prm
from .quality import path_clearance, path_quality, resample
from .result import BaselineResult, failure, polyline_length, success, walk_back
from .rrt import rrt

__all__ = [
    "BaselineResult",
    "DiscChecker",
    "astar",
    "disc_problem",
    "failure",
    "inflate",
    "path_clearance",
    "path_quality",
    "polyline_length",
    "prm",
    "resample",
    "rrt",
    "success",
    "walk_back",
]
