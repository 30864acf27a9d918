"""Scenarios for the comparison from the MovingAI benchmark's ``.map`` and ``.scen`` files.

Sturtevant, "Benchmarks for grid-based pathfinding", IEEE Trans. Computational
Intelligence and AI in Games 4(2), 2012. The maps are upscaled so that a robot with a
footprint fits their corridors; the entries are chosen deterministically, spread over the
file's buckets (:func:`movingai_scenarios`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from fuzzygk.errors import InputError, ScenarioError
from fuzzygk.maps import GridMap, check_file, load_map, load_movingai_scen
from fuzzygk.robot import Robot
from fuzzygk.scenario import Scenario, make_scenario

from .optimum import footprint_optimum


@dataclass(frozen=True)
class MovingAISelection:
    """The scenarios chosen from a ``.scen`` file, and the entries skipped on the way.

    Attributes
    ----------
    scenarios : list of Scenario
    invalid : list of dict
        Entries tried and skipped because the start or goal does not fit the footprint:
        ``line`` (0-based entry index), ``bucket``, ``problem``.
    tried : int
        Entries tried.
    """

    scenarios: list
    invalid: list
    tried: int


def movingai_scenarios(
    map_path: str | Path,
    scen_path: str | Path,
    *,
    scale: int = 2,
    robot: Robot | None = None,
    count: int = 10,
) -> MovingAISelection:
    """``count`` scenarios from a MovingAI ``.scen`` file on the map upscaled by ``scale``.

    The choice is deterministic and spread over the buckets, preferring long ones
    (:func:`visiting_order`). Coordinates scale as ``x * scale + (scale - 1) / 2`` (the
    centre of the cell's block). An entry whose start or goal does not fit the footprint
    (:func:`fuzzygk.scenario.make_scenario` raises :class:`ScenarioError`) is recorded in
    ``invalid`` and the next is tried; at most every entry of the file is tried.

    MovingAI entries give no heading. The robot starts facing along its route: the first
    segment of the footprint-aware optimum (:func:`fuzzygk.comparison.optimum.footprint_optimum`),
    or at the goal when there is none. Heading at the goal put some robots nose-first
    against a wall with the route behind them, a U-turn no planner without reversing can
    make in a narrow corridor. The start speed is the robot's cruise floor.
    Scenario names are ``<map>-b<bucket>-<entry>``.
    """
    robot = robot or Robot(length=4, width=4, max_speed=4, max_acceleration=2)
    check_file(Path(map_path), str(map_path))  # the map named first when both are missing
    entries = load_movingai_scen(scen_path)
    gmap = load_map(map_path, upscale=scale)
    _check_scen_size(entries, gmap.width // scale, gmap.height // scale, scen_path, map_path)
    name = Path(map_path).stem
    chosen, invalid, tried = [], [], 0
    for bucket, i in visiting_order(entries, count):
        if len(chosen) >= count:
            break
        tried += 1
        try:
            scn = _scenario(gmap, entries[i], robot, scale, f"{name}-b{bucket}-{i}")
        except ScenarioError as exc:
            invalid.append({"line": i, "bucket": bucket, "problem": exc.problem})
            continue
        chosen.append(scn)
    return MovingAISelection(chosen, invalid, tried)


def _check_scen_size(entries, w: int, h: int, scen_path, map_path) -> None:
    """Every ``.scen`` entry is for a map of the ``.map``'s size (else it is another map's).

    Raises
    ------
    InputError
        Naming the ``.scen``, the first entry that disagrees and both sizes.
    """
    for i, e in enumerate(entries):
        if (e.width, e.height) != (w, h):
            raise InputError(
                f"entry {i + 1} is for a {e.width} x {e.height} map, but {map_path} is "
                f"{w} x {h}: this .scen belongs to another map",
                source=str(scen_path),
                field=f"entry {i + 1}",
            )


def visiting_order(entries: Sequence, count: int) -> Iterator[tuple[int, int]]:
    """(bucket, entry index) in the order :func:`movingai_scenarios` tries them.

    The buckets of the upper three quarters of the file's range (the shortest ones are too
    short for a robot at the comparison's scales) are visited from the longest down, first
    in ``count`` evenly spaced picks, then the rest of them, round-robin, each visit taking
    the bucket's longest untried entry (file order among equals), until none is left.
    """
    if not entries:
        return
    by_bucket: dict[int, list[int]] = {}
    for i, e in enumerate(entries):
        by_bucket.setdefault(e.bucket, []).append(i)
    for b in by_bucket:  # longest first, then file order
        by_bucket[b].sort(key=lambda i: (-entries[i].optimal_length, i))
    buckets = sorted(by_bucket)
    upper = buckets[len(buckets) // 4 :] or buckets
    picks = np.linspace(len(upper) - 1, 0, max(count, 1)).round().astype(int)
    order = list(dict.fromkeys(upper[i] for i in picks))  # unique, longest first
    order += [b for b in reversed(upper) if b not in order]
    queues = {b: iter(by_bucket[b]) for b in order}
    for _ in range(len(entries)):  # each round takes one entry or more
        taken = False
        for b in order:
            i = next(queues[b], None)
            if i is not None:
                taken = True
                yield b, i
        if not taken:
            return


def _scenario(gmap: GridMap, entry, robot: Robot, scale: int, name: str) -> Scenario:
    """The scenario of one entry on the upscaled map, heading along its optimum's first
    segment (at the goal when there is no optimum); checked against the map's clearance map,
    computed once for all its entries (:attr:`fuzzygk.maps.GridMap.clearance`). Raises
    ScenarioError."""
    k = float(scale)
    off = (k - 1.0) / 2.0
    start = (entry.start[0] * k + off, entry.start[1] * k + off)
    goal = (entry.goal[0] * k + off, entry.goal[1] * k + off)
    heading = math.atan2(goal[0] - start[0], goal[1] - start[1])
    scn = make_scenario(gmap, start, goal, robot, start_heading=heading, name=name)
    opt = footprint_optimum(scn)
    if opt.found and len(opt.path) >= 2:
        (x0, y0), (x1, y1) = opt.path[0], opt.path[1]
        scn = replace(scn, start_heading=math.atan2(x1 - x0, y1 - y0))
    return scn
