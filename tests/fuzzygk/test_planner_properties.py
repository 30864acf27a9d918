"""Property-based: on random maps every step of every plan keeps the limits, a success
ends on its first step in the goal region, and a failure names its reason with the step
count that reason implies (hypothesis); on seeded random maps where the robot's disc has
a way through, both planners mostly succeed."""

from __future__ import annotations

import math
import re

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from fuzzygk.clearance import clearance_map
from fuzzygk.comparison.baselines import astar
from fuzzygk.errors import ScenarioError
from fuzzygk.planner import NO_GUIDE, REACHED, PlannerParams, plan
from fuzzygk.robot import Robot
from fuzzygk.scenario import make_scenario
from tests.fuzzygk.test_planner import assert_every_step_within_limits

SIZE = 120
MAX_STEPS = 600
BOXED_IN = re.compile(
    r"boxed in at step (\d+): no collision-free step within the speed, acceleration and "
    r"turn limits"
)


def world(draw_int, draw_float):
    """(grid, robot, start, goal, heading) or None, from two drawing functions (hypothesis'
    or a numpy generator's): up to 7 blocks, a robot, start and goal where it fits."""
    g = np.zeros((SIZE, SIZE), np.uint8)
    for _ in range(draw_int(0, 7)):
        x, y = draw_int(0, SIZE - 1), draw_int(0, SIZE - 1)
        w, h = draw_int(2, 40), draw_int(2, 40)
        g[y : y + h, x : x + w] = 1
    robot = Robot(
        length=draw_float(2.0, 6.0),
        width=draw_float(2.0, 6.0),
        max_speed=draw_float(2.0, 8.0),
        max_acceleration=draw_float(0.5, 3.0),
        max_rotation=math.radians(draw_float(20.0, 90.0)),
    )
    free = np.argwhere(clearance_map(g) >= robot.half_diagonal + 1.0)
    if len(free) < 2:
        return None
    i, j = draw_int(0, len(free) - 1), draw_int(0, len(free) - 1)
    start = (float(free[i][1]), float(free[i][0]))
    goal = (float(free[j][1]), float(free[j][0]))
    return g, robot, start, goal, draw_float(-3.14, 3.14)


@st.composite
def worlds(draw):
    w = world(lambda lo, hi: draw(st.integers(lo, hi)), lambda lo, hi: draw(st.floats(lo, hi)))
    return None if w is None else (*w, draw(st.booleans()))


def seeded_world(seed: int):
    rng = np.random.default_rng(seed)
    return world(
        lambda lo, hi: int(rng.integers(lo, hi + 1)), lambda lo, hi: float(rng.uniform(lo, hi))
    )


def assert_outcome_says_why(res, use_guide: bool) -> None:
    """Success: the last step is the first one in the goal region, and no sooner than a
    robot at full speed could get there. Failure: never in the goal region, and the reason
    with the number of steps it implies."""
    t, scn, p = res.table, res.scenario, res.params
    assert 1 <= len(t) <= MAX_STEPS
    radius = scn.robot.goal_region_radius
    dist = np.hypot(t.x - scn.goal[0], t.y - scn.goal[1])
    if res.success:
        assert res.reason == REACHED
        assert dist[-1] <= radius and np.all(dist[:-1] > radius)
        assert (len(t) - 1) * scn.robot.max_speed >= dist[0] - radius - 1e-9
        return
    assert np.all(dist > radius)
    boxed = BOXED_IN.fullmatch(res.reason)
    if res.reason == NO_GUIDE or res.reason.startswith("the goal is not reachable from the start"):
        assert use_guide and len(t) == 1
    elif boxed:
        assert int(boxed[1]) == len(t) + 1  # the step that could not be taken
    elif res.reason.startswith("stalled") and not use_guide:
        assert res.reason == (
            f"stalled: no progress toward the goal for {p.stall_steps} steps (reactive planner)"
        )
        assert len(t) >= p.stall_steps + 1
    elif res.reason.startswith("stalled"):
        assert res.reason == (
            f"stalled: no progress along the guide sequence for {p.stall_steps} steps "
            f"(guide point {t.guide_index[-1]})"
        )
        assert len(t) >= p.stall_steps + 1
    else:
        assert res.reason == f"step budget of {MAX_STEPS} steps exhausted"
        assert len(t) == MAX_STEPS


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(worlds())
def test_random_maps_keep_every_limit_and_say_why(w):
    if w is None:
        return
    g, robot, start, goal, heading, use_guide = w
    try:
        scn = make_scenario(g, start, goal, robot, start_heading=heading)
    except ScenarioError as exc:
        # the start pose itself may not fit at this heading: a clear error, not a crash
        assert "start" in str(exc) or "goal" in str(exc)
        return
    res = plan(scn, params=PlannerParams(use_guide=use_guide, max_steps=MAX_STEPS))
    event("success" if res.success else "failure: " + res.reason.split(":")[0])
    assert_outcome_says_why(res, use_guide)
    assert_every_step_within_limits(res, exact_every=25)


def test_where_the_disc_has_a_way_through_both_planners_mostly_succeed():
    """60 seeded random maps, all with a route for the robot's disc (A* with radius the half
    diagonal). Measured: Fuzzy-GK 54 of 60, the reactive planner 55 (these maps are open);
    a planner that steered wrong, never stopped for the goal or boxed itself in would not."""
    successes = {True: 0, False: 0}
    worlds_run = 0
    for seed in range(60):
        w = seeded_world(seed)
        assert w is not None, seed
        g, robot, start, goal, heading = w
        scn = make_scenario(g, start, goal, robot, start_heading=heading)
        assert astar(g, start, goal, robot.half_diagonal).success, seed
        worlds_run += 1
        for use_guide in (True, False):
            res = plan(scn, params=PlannerParams(use_guide=use_guide, max_steps=MAX_STEPS))
            assert_outcome_says_why(res, use_guide)
            successes[use_guide] += res.success
    assert worlds_run == 60
    assert successes[True] >= 50 and successes[False] >= 50, successes
