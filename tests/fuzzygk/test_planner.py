"""The full Fuzzy-GK plan on the shipped maps: every limit on every step, Table 1's shape,
determinism, and failures that say why."""

from __future__ import annotations

import math
import re
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from fuzzygk import angles
from fuzzygk import footprint as fp
from fuzzygk.clearance import clearance_map
from fuzzygk.errors import InputError, ScenarioError
from fuzzygk.fuzzy import FuzzySystem
from fuzzygk.gap import footprint_gap, footprint_gap_reference
from fuzzygk.planner import MODES, REACHED, PlannerParams, default_fuzzy_system, plan
from fuzzygk.recorder import MemoryRecorder
from fuzzygk.robot import Robot
from fuzzygk.scenario import load_scenario, make_scenario
from fuzzygk.target import GuideFollower
from tests import golden
from tests import naive_footprint as naive
from tests.conftest import MAPS

SHIPPED = ["env1", "env2", "env3", "mk"]


@pytest.fixture(scope="module")
def results():
    return {name: plan(MAPS / f"{name}.yaml") for name in SHIPPED}


def assert_every_step_within_limits(res, exact_every=7):
    """Speed, acceleration, turn limit at that speed, and the swept footprint: every step;
    the clearance column (:func:`assert_clearance_column`)."""
    t, robot, grid = res.table, res.scenario.robot, res.scenario.map.grid
    assert t.step.tolist() == list(range(1, len(t) + 1))
    assert (t.x[0], t.y[0]) == tuple(res.scenario.start)
    assert t.angle[0] == pytest.approx(res.scenario.start_heading)
    assert set(t.mode.tolist()) <= set(MODES)
    for k in range(1, len(t)):
        v, v0 = t.speed[k], t.speed[k - 1]
        # a robot that turns in place may brake below the cruise floor, to a stop
        low = 0.0 if robot.turn_in_place else robot.cruise_floor - 1e-12
        assert low <= v <= robot.max_speed + 1e-12
        assert abs(v - v0) <= robot.max_acceleration + 1e-9
        assert abs(t.turn[k]) <= robot.turn_limit(v) + 1e-9
        # the kinematic model: heading += turn; position += speed * (sin, cos)(heading)
        a = t.angle[k - 1] + t.turn[k]
        assert math.cos(a - t.angle[k]) == pytest.approx(1.0)
        assert t.x[k] == pytest.approx(t.x[k - 1] + v * math.sin(a), abs=1e-9)
        assert t.y[k] == pytest.approx(t.y[k - 1] + v * math.cos(a), abs=1e-9)
        assert t.price[k] == pytest.approx(t.price[k - 1] + v)
        pose0 = (t.x[k - 1], t.y[k - 1], t.angle[k - 1])
        pose1 = (t.x[k], t.y[k], t.angle[k])
        assert not fp.step_collides(grid, pose0, pose1, robot.length, robot.width), k
    assert_clearance_column(res, exact_every)
    assert np.all(np.isfinite(res.fuzzy.crisp))


def assert_clearance_column(res, every=7):
    """Each row's clearance is its footprint's gap (fuzzygk.gap.footprint_gap at the row's
    pose on the plan's clearance map, capped at the sensor range), and on every
    ``every``-th row the brute-force gap (fuzzygk.gap.footprint_gap_reference) and the
    distance from a dense sampling of the perimeter (tests/naive_footprint.py, n = 200 a
    side: at most half a sample's spacing over the gap)."""
    t, scn, p = res.table, res.scenario, res.params
    robot, grid = scn.robot, scn.map.grid
    cap = p.sensor_range * robot.max_speed
    clr = clearance_map(grid)
    for k in range(len(t)):
        pose = (t.x[k], t.y[k], t.angle[k])
        assert t.clearance[k] == footprint_gap(grid, clr, *pose, robot.length, robot.width, cap)
    for k in range(0, len(t), every):
        pose = (t.x[k], t.y[k], t.angle[k])
        ref = footprint_gap_reference(grid, *pose, robot.length, robot.width, cap)
        assert t.clearance[k] == pytest.approx(ref, abs=1e-12), k
        reach = cap + robot.half_diagonal + 1.0
        dense = naive.footprint_distance(grid, *pose, robot.length, robot.width, reach=reach)
        spacing = max(robot.length, robot.width) / 200
        assert min(dense, cap) - 0.5 * spacing - 1e-9 <= t.clearance[k] <= min(dense, cap) + 1e-9


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_maps_succeed_within_every_limit(results, name):
    res = results[name]
    assert res.success, res.reason
    assert res.reason == REACHED
    assert res.steps < res.params.max_steps
    t = res.table
    goal = res.scenario.goal
    assert math.hypot(t.x[-1] - goal[0], t.y[-1] - goal[1]) <= res.scenario.robot.goal_region_radius
    assert_every_step_within_limits(res)


def test_env1_runs_like_table_1(results):
    """Table 1: speed 4, 7, 10 over the first steps in the open, then Price = sum of speeds;
    from the start heading (60 deg) the robot turns right toward the guide's first leg
    (heading 0.6639), each turn smaller, then settles on that leg's heading, each
    correction smaller, until the first obstacle (step 25)."""
    t = results["env1"].table
    assert t.speed[:3].tolist() == [4.0, 7.0, 10.0]
    assert t.price[0] == 0.0 and t.price[1] == 7.0 and t.price[2] == 17.0
    assert t.angle[0] == pytest.approx(math.radians(60.0), abs=1e-15)  # the scenario's start
    turns = t.turn[1:5]
    assert np.all(turns < 0) and np.all(np.diff(np.abs(turns)) < 0)  # right, ever less
    assert t.angle[1] == pytest.approx(0.858722, abs=1e-6)
    leg = math.atan2(170.0 - 10.0, 214.5 - 10.0)  # guide point 0 (10, 10) -> 1 (170, 214.5)
    assert leg == pytest.approx(0.6639143, abs=1e-7)
    assert np.all(np.diff(np.abs(t.turn[6:24])) < 0)  # steps 7-24: ever smaller corrections
    np.testing.assert_allclose(t.angle[14:24], leg, rtol=0, atol=3e-3)  # steps 15-24
    assert leg - t.angle[24] > 0.03  # step 25: the first obstacle


def test_env1_path_is_close_to_the_footprint_optimum(results):
    """The shortest footprint-feasible path: A* for the robot's disc, string-pulled
    (fuzzygk.comparison.optimum.footprint_optimum). The plan stops on entering the goal region, so
    the
    distance left to the goal is added back."""
    from fuzzygk.comparison.optimum import footprint_optimum

    res = results["env1"]
    scn = res.scenario
    best = footprint_optimum(scn)
    assert best.found
    left = math.hypot(res.table.x[-1] - scn.goal[0], res.table.y[-1] - scn.goal[1])
    ratio = (res.path_length + left) / best.length
    assert 1.0 <= ratio < 1.05, ratio  # measured: 1.013


def assert_inputs_are_the_measurements(res):
    """Each step's eight fuzzy inputs are what the robot measured at the pose it set out
    from (the row before): the six obstacle distances there at its speed, capped at the
    sensor range, in steps at the pace max(speed, cruise floor); the heading deviation to
    the row's temporary target; the distance to the goal along the guide (a follower of
    the plan's guide replayed over the rows: the rest of the guide from the robot's nearest
    point plus its distance from it; the straight distance once the goal is locked), in
    steps at full speed; and the turn the row before took."""
    t, robot = res.table, res.scenario.robot
    names = default_fuzzy_system().input_names
    got = {n: res.fuzzy.inputs[:, j] for j, n in enumerate(names)}
    grid = np.array(res.scenario.map.grid, dtype=np.uint8)
    sensors = fp.FootprintOnGrid(grid, robot.length, robot.width)
    cap, vmax = res.params.sensor_range * robot.max_speed, robot.max_speed
    guide = np.asarray(res.search.guide.points, dtype=np.float64)
    follower = GuideFollower(guide, res.search.clearance, grid, robot, res.params)
    goal = res.scenario.goal
    out = np.empty(6)
    for k in range(1, len(t)):
        x, y, a, v = t.x[k - 1], t.y[k - 1], t.angle[k - 1], t.speed[k - 1]
        sensors.sense(x, y, a, v, cap, out)
        fl, fr, lfn, rfn, lfe, rfe = out.tolist()
        want = {"F": min(fl, fr), "LFN": lfn, "RFN": rfn, "LFE": lfe, "RFE": rfe}
        pace = max(v, robot.cruise_floor)
        for name, value in want.items():
            assert got[name][k] == value / pace, (k, name)
        tx, ty = t.target_x[k], t.target_y[k]
        assert got["HE"][k] == angles.difference(angles.bearing(x, y, tx, ty), a), k
        replayed = follower.target(x, y, v, a)
        assert (replayed.x, replayed.y, replayed.mode) == (tx, ty, t.mode[k]), k
        assert got["DG"][k] == follower.remaining(x, y) / vmax, k
        if t.mode[k] == "goal":
            assert got["DG"][k] == math.hypot(goal[0] - x, goal[1] - y) / vmax, k
        assert got["PT"][k] == t.turn[k - 1] / robot.max_rotation, k
    assert "goal" in t.mode.tolist()  # the straight distance was checked too


@pytest.mark.parametrize("name", ["env1", "Berlin_1_256-x2-602-h0"])
def test_the_fuzzy_inputs_are_the_steps_measurements(results, name):
    """env1, and a MovingAI case whose governor overrides the fuzzy turn (PT must be the
    turn taken, not the one proposed)."""
    if name in results:
        res = results[name]
    else:
        (spec,) = [s for s in golden.case_specs() if s["name"] == name]
        res = plan(golden.scenario_of(spec))
        assert any(res.table.fallback), "the governor steps in here"
    assert_inputs_are_the_measurements(res)


def test_same_input_same_table_bit_for_bit():
    a = plan(MAPS / "env1.yaml")
    b = plan(MAPS / "env1.yaml")
    for col, va in a.table.columns().items():
        assert np.array_equal(va, getattr(b.table, col)), col
    assert np.array_equal(a.fuzzy.strengths, b.fuzzy.strengths)


def test_recording_does_not_change_the_plan():
    rec = MemoryRecorder()
    a = plan(MAPS / "env1.yaml")
    b = plan(MAPS / "env1.yaml", recorder=rec)
    assert np.array_equal(a.table.x, b.table.x) and np.array_equal(a.table.y, b.table.y)
    kinds = [r.kind for r in rec.records]
    assert kinds[0] == "config" and kinds[1] == "map" and kinds[-1] == "summary"
    # the config holds the parameters as resolved, the step budget as given (None: derived)
    assert rec.records[0].planner == {**b.params.as_dict(), "max_steps": None}
    for k in ("boundary_points", "markers", "graph", "guide", "timing", "step", "event"):
        assert k in kinds, k
    steps = rec.of_kind("step")
    assert len(steps) == a.steps
    assert [s.step for s in steps] == a.table.step.tolist()
    assert steps[5].memberships.shape == (a.fuzzy.memberships.shape[1],)
    assert np.array_equal(np.array([s.x for s in steps]), a.table.x)


def _room(size=120, wall=4):
    g = np.zeros((size, size), np.uint8)
    lo, hi = 60, 100
    g[lo - wall : hi + wall, lo - wall : lo] = 1
    g[lo - wall : hi + wall, hi : hi + wall] = 1
    g[lo - wall : lo, lo - wall : hi + wall] = 1
    g[hi : hi + wall, lo - wall : hi + wall] = 1
    return g


def test_unreachable_goal_in_a_closed_room_fails_with_a_reason():
    robot = Robot(length=4, width=4, max_speed=4, max_acceleration=2)
    scn = make_scenario(_room(), (20, 20), (80, 80), robot, start_heading=0.5)
    res = plan(scn)
    assert not res.success
    assert res.reason == (
        "the goal is not reachable from the start: the goal lies in a region of 1,444 cells "
        "closed off from the start, with no way out as wide as the robot (4 cells)"
    )
    assert res.steps == 1  # no step is taken without a guide
    reactive = plan(scn, params=PlannerParams(use_guide=False, max_steps=400))
    assert not reactive.success
    # steering at the goal it circles outside the room: no progress for 80 steps; the
    # reactive planner has no guide sequence, and its reason names none
    assert reactive.reason == "stalled: no progress toward the goal for 80 steps (reactive planner)"
    assert 81 <= reactive.steps < 400


def test_start_or_goal_in_an_obstacle_is_a_clear_error():
    robot = Robot(length=4, width=4, max_speed=4, max_acceleration=2)
    with pytest.raises(ScenarioError, match="start"):
        make_scenario(_room(), (62, 80), (20, 20), robot)
    with pytest.raises(ScenarioError, match="goal"):
        make_scenario(_room(), (20, 20), (500, 20), robot)


@pytest.mark.parametrize("field,value", [("length", 0.0), ("width", -1.0), ("max_speed", 0.0)])
def test_degenerate_robot_is_a_clear_error(field, value):
    with pytest.raises(InputError, match=field):
        Robot(**{field: value})


def test_robot_takes_numpy_numbers_and_refuses_other_types():
    r = Robot(length=np.int64(6), width=np.float32(4.5), goal_radius=np.float64(9))
    assert (r.length, r.width, r.goal_radius) == (6, 4.5, 9.0)
    assert type(r.length) is int and type(r.width) is float and type(r.goal_radius) is float
    for field, value in [("width", True), ("length", "6"), ("goal_radius", math.inf)]:
        with pytest.raises(InputError, match=f"robot {field} = ") as e:
            Robot(**{field: value})
        assert e.value.field == field


def test_reactive_planner_steers_at_the_goal_only(results):
    """The traditional fuzzy planner, no guide: every step's target is the goal. On env1 it
    reaches the goal region (92 steps, 698.9, as the golden env1-reactive trace), within
    every limit."""
    res = plan(MAPS / "env1.yaml", params=PlannerParams(use_guide=False))
    assert set(res.table.mode[1:].tolist()) == {"reactive"}
    goal = res.scenario.goal
    assert np.all(res.table.target_x[1:] == goal[0]) and np.all(res.table.target_y[1:] == goal[1])
    assert res.search is None
    assert (res.success, res.reason, res.steps) == (True, REACHED, 92)
    assert res.path_length == pytest.approx(698.8895, abs=1e-4)
    assert_every_step_within_limits(res)


def test_step_budget_ends_a_plan_with_a_reason():
    res = plan(MAPS / "env1.yaml", params=PlannerParams(max_steps=10))
    assert not res.success
    assert "budget" in res.reason
    assert res.steps == 10


def test_narrow_u_turn_holds_the_temporary_target_on_the_guide_point():
    """Paper sec. 4: in a narrow, large-angle turn the target is fixed on the next guide
    coordinate. Two 30-cell corridors joined by a 29-cell U-turn."""
    g = np.zeros((200, 200), np.uint8)
    g[:60, :] = 1
    g[130:, :] = 1
    g[90:100, :170] = 1
    robot = Robot(length=6, width=6, max_speed=5, max_acceleration=2)
    scn = make_scenario(g, (20, 75), (20, 115), robot, start_heading=math.pi / 2)
    res = plan(scn)
    assert res.success, res.reason
    assert_every_step_within_limits(res)
    modes = res.table.mode.tolist()
    assert "fixed" in modes
    fixed = [k for k, m in enumerate(modes) if m == "fixed"]
    # while fixed, the temporary target is a guide point itself, not a blend
    guide = {tuple(p) for p in res.search.guide.points.tolist()}
    for k in fixed:
        assert (res.table.target_x[k], res.table.target_y[k]) in guide
    # the order of modes along the way: blend before the turn, the goal locked after it
    assert modes.index("blend") < fixed[0] < modes.index("goal")


# -- no shared state: plans on several threads at once ---------------------------------


def _same_plan(a, b) -> None:
    for col, va in a.table.columns().items():
        assert np.array_equal(va, getattr(b.table, col)), col
    for name in ("inputs", "memberships", "strengths", "aggregated", "crisp", "fired"):
        assert np.array_equal(getattr(a.fuzzy, name), getattr(b.fuzzy, name)), name
    assert (a.success, a.reason) == (b.success, b.reason)


def test_four_plans_on_four_threads_match_the_serial_plans():
    """The kernels release the GIL, so the four plans truly overlap; each must own its
    buffers (the rule base is shared read-only). Several rounds, so that a shared buffer
    would be caught."""
    scenarios = [load_scenario(MAPS / f"{name}.yaml") for name in SHIPPED]
    serial = [plan(s) for s in scenarios]
    with ThreadPoolExecutor(max_workers=4) as pool:
        for _ in range(6):
            for got, want in zip(pool.map(plan, scenarios), serial):
                _same_plan(got, want)


# -- the rule base's inputs are filled by name -------------------------------------------


def _input_blocks(text: str) -> tuple[str, list[str], str]:
    """(head, the [[inputs]] blocks, tail) of a rule base file's text."""
    head, rest = text.split("[[inputs]]", 1)
    body, tail = rest.split("[output]", 1)
    blocks = ["[[inputs]]" + b for b in body.split("[[inputs]]")]
    return head, blocks, "[output]" + tail


def test_a_rule_base_with_its_inputs_in_another_order_plans_the_same():
    text = FuzzySystem.from_toml().toml_text
    head, blocks, tail = _input_blocks(text)
    reordered = FuzzySystem.from_text(head + "".join(reversed(blocks)) + tail)
    assert reordered.input_names == list(reversed(FuzzySystem.from_toml().input_names))
    a = plan(MAPS / "env2.yaml")
    b = plan(MAPS / "env2.yaml", fuzzy=reordered)
    for col, va in a.table.columns().items():
        assert np.array_equal(va, getattr(b.table, col)), col
    # the same numbers, each in its input's column
    np.testing.assert_array_equal(a.fuzzy.inputs[:, ::-1], b.fuzzy.inputs)
    np.testing.assert_array_equal(a.fuzzy.strengths, b.fuzzy.strengths)


def test_a_rule_base_with_other_inputs_is_a_clear_error():
    text = FuzzySystem.from_toml().toml_text
    renamed = FuzzySystem.from_text(re.sub(r"\bDG\b", "DGOAL", text), source="renamed.toml")
    with pytest.raises(InputError, match="unknown: DGOAL; missing: DG") as e:
        plan(MAPS / "env1.yaml", fuzzy=renamed)
    assert e.value.source == "renamed.toml" and e.value.field == "inputs"
    head, blocks, tail = _input_blocks(text)
    without_pt = [b for b in blocks if 'name = "PT"' not in b]
    rules = "\n[[rules]]".join(r for r in tail.split("\n[[rules]]") if "PT is" not in r)
    fewer = FuzzySystem.from_text(head + "".join(without_pt) + rules)
    with pytest.raises(InputError, match=r"in any order\); missing: PT$"):
        plan(MAPS / "env1.yaml", fuzzy=fewer)


def test_plan_arguments_are_checked():
    with pytest.raises(InputError, match="params must be a PlannerParams"):
        plan(MAPS / "env1.yaml", params={"max_steps": 5})
    with pytest.raises(InputError, match="fuzzy must be a FuzzySystem"):
        plan(MAPS / "env1.yaml", fuzzy="rulebase.toml")
