"""Montana and Keshari's fuzzy PRM, reconstructed: a PRM path whose folds a Mamdani fuzzy
system smooths (the Fuzzy-GK paper's reference [20], section 5, figures 11 and 12).

The Fuzzy-GK paper says of it only that its path, on the map ``maps/mk.yaml`` recreates,
has "many instantaneous large angle changes" and corners of small radius (figures 11-12);
the comparison describes it as "a PRM path re-optimised by a fuzzy inference system that smooths
the folds". We found no public text of the method itself (searched: "Montana Keshari fuzzy
PRM", "Mohanta Keshari fuzzy probabilistic roadmap"), so everything below the first step is
our assumption, written out so that it can be checked and changed:

1. **Roadmap path**: the project's PRM (:func:`fuzzygk.comparison.baselines.prm`: 600 uniform
samples,
   k = 10 nearest neighbours, Dijkstra) for the disc of the robot's half diagonal, its true
   start and goal attached. Assumed: the same PRM as the ``prm`` baseline, so that the row
   shows what the fuzzy smoothing adds.
2. **Fold measures**: at each interior vertex, FOLD = the change of heading there
   (degrees, 0-180) and CLEAR = the vertex's clearance beyond the disc (a lower bound on
   its distance to obstacles less the disc radius) in robot widths (0-4). Assumed inputs:
   the paper names "angle changes" and "distance from obstacles" as what the original lacks.
3. **Fuzzy smoothing** (Mamdani, max-min, centroid; the rule base of :func:`rulebase_path`
   in the project's format, run by :class:`fuzzygk.fuzzy.FuzzySystem`): SMOOTH in [0, 1],
   the share of the largest fillet that fits the vertex (tangent length half the shorter
   adjacent segment).
   Sharp folds with room get large fillets, gentle folds and folds near obstacles small ones.
   Assumed: the rules, terms and their breakpoints are ours.
4. **Fillets**: the vertex is replaced by points on the circular arc tangent to both
   adjacent segments (every :data:`ARC_SPACING` cells); when the disc swept along the new
   pieces collides, the fillet is halved, up to :data:`RETRIES` times, else the vertex stays.
   Assumed: circular arcs (the paper's "corners of small radius" suggest radii matter).

The result is a disc-collision-free polyline (checked exactly), not a sequence of steps: the
comparison drives it like every other planner's path.
"""

from __future__ import annotations

import math
import time
from importlib import resources
from pathlib import Path

import numpy as np

from fuzzygk.checks import check_grid
from fuzzygk.fuzzy import FuzzySystem

from .collision import DiscChecker
from .prm import prm
from .quality import path_clearance
from .result import BaselineResult, failure, success

PLANNER = "mk-fuzzy-prm"
#: Spacing of the inserted arc points, cells.
ARC_SPACING = 1.0
#: Times a colliding fillet is halved before the vertex is left as it is.
RETRIES = 3


def rulebase_path() -> Path:
    """The fuzzy smoother's rule base, the packaged ``comparison/baselines/mk_fuzzy_prm.toml``
    (the format of ``fuzzygk/fuzzy/rulebase.toml``)."""
    return Path(str(resources.files("fuzzygk.comparison.baselines").joinpath("mk_fuzzy_prm.toml")))


def smoother() -> FuzzySystem:
    """A new fuzzy system of :func:`rulebase_path` (a few milliseconds; read-only, so one
    may serve many plans)."""
    return FuzzySystem.from_toml(rulebase_path())


def fillet(a, b, c, share: float) -> np.ndarray:
    """Points of the circular arc that replaces vertex ``b`` of the corner a-b-c.

    The arc is tangent to both segments at ``share`` times half the shorter segment from
    ``b``; (M, 2) points from the first tangent point to the second, ``ARC_SPACING`` apart
    (at least both tangent points). A straight or reversing corner gives ``b`` alone.
    """
    a, b, c = (np.asarray(p, dtype=np.float64) for p in (a, b, c))
    u, w = b - a, c - b
    lu, lw = float(np.hypot(*u)), float(np.hypot(*w))
    if lu == 0 or lw == 0 or share <= 0:
        return b[None, :]
    u, w = u / lu, w / lw
    fold = math.acos(min(max(float(u @ w), -1.0), 1.0))
    if fold < 1e-6 or fold > math.pi - 1e-6:
        return b[None, :]
    t = share * 0.5 * min(lu, lw)
    radius = t / math.tan(0.5 * fold)
    p0, p1 = b - t * u, b + t * w
    side = 1.0 if u[0] * w[1] - u[1] * w[0] > 0 else -1.0  # which way the corner bends
    normal = side * np.array([-u[1], u[0]])
    centre = p0 + radius * normal
    start = math.atan2(*(p0 - centre)[::-1])
    n = max(int(math.ceil(radius * fold / ARC_SPACING)), 1)
    ang = start + side * fold * np.linspace(0.0, 1.0, n + 1)
    pts = centre + radius * np.column_stack([np.cos(ang), np.sin(ang)])
    pts[0], pts[-1] = p0, p1
    return pts


def smooth_path(path, grid, radius: float, width: float, fis: FuzzySystem | None = None):
    """The path with each interior vertex replaced by its fuzzy fillet (see the module
    notes): (M, 2), the same first and last points, collision-free for the disc when the
    input is. ``fis``: the system of :func:`smoother` (built when not given)."""
    p = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if len(p) > 1:  # repeated points make no corner
        p = p[np.concatenate([[True], np.hypot(*np.diff(p, axis=0).T) > 1e-12])]
    if len(p) < 3:
        return p.copy()
    disc = DiscChecker(grid, radius)
    clear = (path_clearance(p, grid) - radius) / max(width, 1e-9)
    fis = smoother() if fis is None else fis
    out = [p[:1]]
    for i in range(1, len(p) - 1):
        a, b, c = p[i - 1], p[i], p[i + 1]
        fold = math.degrees(abs(_turn(a, b, c)))
        share = fis.evaluate([fold, float(np.clip(clear[i], 0.0, 4.0))]).crisp
        out.append(_clear_fillet(disc, a, b, c, share))
    out.append(p[-1:])
    return np.concatenate(out)


def _turn(a, b, c) -> float:
    h0 = math.atan2(b[0] - a[0], b[1] - a[1])
    h1 = math.atan2(c[0] - b[0], c[1] - b[1])
    return (h1 - h0 + math.pi) % (2.0 * math.pi) - math.pi


def _clear_fillet(disc: DiscChecker, a, b, c, share: float) -> np.ndarray:
    """The fillet, halved until the disc swept along a - arc - c is free."""
    for _ in range(RETRIES + 1):
        pts = fillet(a, b, c, share)
        if len(pts) == 1:
            return pts
        piece = np.concatenate([a[None, :], pts, c[None, :]])
        if disc.first_collision(piece) is None:
            return pts
        share *= 0.5
    return b[None, :]


def mk_fuzzy_prm(
    grid, start, goal, radius: float, width: float, *, seed: int = 0, fis=None
) -> BaselineResult:
    """Plan with the PRM and smooth its folds with the fuzzy system (module notes).

    Parameters
    ----------
    grid : (H, W) array_like
    start, goal : (2,) array_like
    radius : float
        The footprint disc (the robot's half diagonal).
    width : float
        The robot's width, the unit of CLEAR.
    seed : int
        The PRM's seed.
    fis : FuzzySystem, optional
        :func:`smoother`'s system (built when not given).

    Returns
    -------
    BaselineResult
        ``planner = "mk-fuzzy-prm"``; the PRM's failure reason when it finds no path.
    """
    t0 = time.perf_counter()
    base = prm(grid, start, goal, radius, seed=seed)
    if not base.success:
        return failure(PLANNER, base.reason, time.perf_counter() - t0, base.expanded, seed)
    full = base.path
    s, g = np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64)
    if not np.allclose(full[0], s):
        full = np.vstack([s, full])
    if not np.allclose(full[-1], g):
        full = np.vstack([full, g])
    path = smooth_path(full, check_grid(grid), radius, width, fis)
    return success(PLANNER, path, time.perf_counter() - t0, base.expanded, seed)
