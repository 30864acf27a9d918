"""The real robots on ROS maps: the SI families in cells, the seeded choice of cases on a
map_server map (reachable, at rest, facing away from the route), the longest stop on a
hand-made step table, and the report's table per map and family."""

from __future__ import annotations

import math

import numpy as np
import polars as pl
import pytest

from fuzzygk.comparison import robust_report as rr
from fuzzygk.comparison.metrics import longest_stop
from fuzzygk.comparison.optimum import footprint_optimum
from fuzzygk.comparison.robustness import (
    AWAY_FROM_ROUTE_DEG,
    ROW_COLUMNS,
    family_robot,
    ros_cases,
    route_heading,
    row_schema,
    run_cases,
)
from fuzzygk.errors import InputError
from tests.conftest import DATA

TB3_WORLD = DATA / "ros-maps" / "turtlebot3_world" / "map.yaml"


@pytest.fixture(scope="module")
def world():
    return ros_cases(TB3_WORLD, family="turtlebot3-waffle", count=3, seed=5)


def test_families_in_cells_of_the_map():
    r = family_robot("turtlebot3-waffle", 0.05)  # the preset: 0.281 x 0.306 m
    assert (r.length, r.width) == pytest.approx((5.62, 6.12))
    assert r.goal_region_radius == pytest.approx(5.0) and r.period == 0.1
    assert r.max_speed == pytest.approx(0.52)
    assert r.max_acceleration == pytest.approx(0.2)
    assert math.degrees(r.max_rotation) == pytest.approx(10.428, abs=1e-3)
    assert r.turn_in_place
    fast = family_robot("fast", 0.05)
    assert fast.max_speed == pytest.approx(6.0) and math.degrees(
        fast.max_rotation
    ) == pytest.approx(60.0)
    car = family_robot("car", 0.02)  # 2.5 times the cells of the 5 cm map
    assert not car.turn_in_place and car.cruise_floor == pytest.approx(0.5)
    assert car.length == pytest.approx(22.5) and car.max_speed == pytest.approx(2.5)
    assert not family_robot("f1tenth", 0.05).turn_in_place
    assert family_robot("fast", 0.05, period=0.05).max_speed == pytest.approx(3.0)
    with pytest.raises(InputError, match="robot family 'tank'"):
        family_robot("tank", 0.05)


def test_cases_are_seeded_reachable_at_rest_and_face_away_from_the_route(world):
    assert len(world.cases) == 3 and world.scale == 1
    assert world.tried == 3 + world.unfit + world.unreachable
    robot = family_robot("turtlebot3-waffle", 0.05)
    for i, c in enumerate(world.cases):
        scn = c.scenario
        assert (c.group, c.family, c.suite, c.entry) == ("turtlebot3_world", c.family, "ros", i)
        assert c.family == "turtlebot3-waffle" and scn.robot == robot
        assert scn.name == f"turtlebot3_world-turtlebot3-waffle-{i}"
        assert scn.start_speed == 0.0
        assert math.dist(scn.start, scn.goal) >= 1.0 / 0.05
        again = footprint_optimum(scn)  # reachable for the footprint, as recorded
        assert again.found and again.length == pytest.approx(c.optimum.length)
        off = (scn.start_heading - route_heading(c.optimum) + math.pi) % (2 * math.pi) - math.pi
        assert abs(math.degrees(off)) >= AWAY_FROM_ROUTE_DEG - 1e-9
        assert -math.pi <= scn.start_heading < math.pi
    two = ros_cases(TB3_WORLD, family="turtlebot3-waffle", count=2, seed=5)
    same = [(c.scenario.start, c.scenario.goal, c.scenario.start_heading) for c in two.cases]
    assert same == [
        (c.scenario.start, c.scenario.goal, c.scenario.start_heading) for c in world.cases[:2]
    ]
    other = ros_cases(TB3_WORLD, family="turtlebot3-waffle", count=2, seed=6)
    assert [c.scenario.start for c in other.cases] != [c.scenario.start for c in two.cases]


def test_rows_carry_the_family_the_ends_and_the_longest_stop(world):
    # a burger on the same map object as the waffle: each is checked with its own footprint
    gmap = world.cases[0].scenario.map
    burger = ros_cases(TB3_WORLD, family="turtlebot3-burger", count=3, seed=0, gmap=gmap)
    assert burger.cases[2].scenario.map is gmap
    rows = run_cases([world.cases[0], burger.cases[2]], warm_up=False)
    assert rows.columns == list(ROW_COLUMNS)
    assert rows["family"].to_list() == ["turtlebot3-waffle", "turtlebot3-burger"]
    assert rows["suite"].to_list() == ["ros"] * 2
    assert rows["start_x"][0] == world.cases[0].scenario.start[0]
    assert rows["goal_y"][1] == burger.cases[2].scenario.goal[1]
    assert rows["violations"].to_list() == [0, 0], rows["first_violation"].to_list()
    assert (rows["longest_stop"] >= 0).all() and rows["longest_stop"].dtype == pl.Int64


def test_longest_stop_leaves_out_the_start_spot_turn():
    #        start  spin spin  stop  go   stop stop stop  go  spin(stopped) stop
    speed = [0.0, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0]
    turn = [0.0, 0.2, -0.1, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.3, 0.0]
    # the spot turn is rows 1-2; row 3 (no turn) is a stop of 1; rows 5-7 a stop of 3;
    # rows 9-10 (a turn on the spot mid-route, then still) a stop of 2
    assert longest_stop(speed, turn) == 3
    assert longest_stop([0.0, 0.0, 0.0, 0.2], [0.0, 0.1, 0.1, 0.0]) == 0  # spin, then go
    assert longest_stop([0.0] * 6, [0.0] * 6) == 5  # never turned, never moved: all stop
    moving = [0.4, 0.0, 0.0, 0.2]  # a start at speed: a stop after it is no spot turn
    assert longest_stop(moving, [0.0, 0.3, 0.3, 0.0]) == 2
    assert longest_stop([0.0], [0.0]) == 0
    assert longest_stop(np.array([0.0, 0.0, 1e-12, 0.1]), np.zeros(4)) == 2


def _rows(specs) -> pl.DataFrame:
    """Rows from (map, family, success, kind, ratio, longest stop)."""
    out = []
    for i, (group, fam, ok, kind, ratio, stop) in enumerate(specs):
        r = dict.fromkeys(ROW_COLUMNS)
        r.update(
            group=group,
            family=fam,
            suite="ros",
            scenario=f"{group}-{fam}-{i}",
            entry=i,
            scale=1,
            start_x=10.0 + i,
            start_y=20.0,
            goal_x=30.5,
            goal_y=40.0,
            planner="fuzzygk",
            start_heading_deg=-90.0,
            success=ok,
            kind="" if ok else kind,
            seconds=0.02,
            ratio=ratio,
            detour=ratio is not None and ratio > 1.3,
            loops=0,
            longest_stop=stop,
            mean_abs_dturn_deg=2.0,
            turn_sign_change_share=0.5,
            speed_sign_change_share=0.1 * (i + 1),
            mean_abs_dspeed=0.1,
            violations=0,
            explanation=None if ok else f"{kind} at step 40; why",
            plot="",
        )
        out.append(r)
    return pl.DataFrame(out, schema=row_schema(), orient="row")


def test_family_table_per_map_and_family_then_per_family_and_all():
    rows = _rows(
        [
            ("world", "waffle", True, "", 1.1, 2),
            ("world", "waffle", False, "stalled", None, 30),
            ("world", "waffle", False, "stalled", None, 7),
            ("world", "car", False, "boxed in", None, 0),
            ("depot", "waffle", True, "", 1.0, 1),
        ]
    )
    s = rr.family_summary(rows)
    assert s.columns == list(rr.FAMILY_COLUMNS)
    keys = list(zip(s["map"], s["family"], strict=True))
    assert keys == [
        ("world", "waffle"),
        ("world", "car"),
        ("depot", "waffle"),
        ("all maps", "waffle"),
        ("all maps", "car"),
        ("all", "all"),
    ]
    first = s.row(0, named=True)
    assert (first["runs"], first["success"], first["failures"]) == (3, 1, "stalled 2")
    assert (first["stop_median"], first["stop_max"]) == (7.0, 30)
    assert first["ratio_median"] == pytest.approx(1.1)
    assert s.row(1, named=True)["failures"] == "boxed in 1"
    assert s.row(2, named=True)["failures"] == "-"
    whole = s.row(5, named=True)
    assert (whole["runs"], whole["success"]) == (5, 2)
    assert whole["failures"] == "stalled 2, boxed in 1" and whole["stop_max"] == 30
    md = rr.family_markdown_table(s).splitlines()
    assert "longest stop median / max (steps)" in md[0] and "robot family" in md[0]
    assert md[1].count("---") == md[0].count(" | ") + 1
    assert md[2].startswith("| world | waffle | 1/3 (33 %) | stalled 2 | 1.100 / ")
    assert "| 50 % | 20 % | 7 / 30 |" in md[2]  # turn and speed sign changes, the stops
    assert "| turn sign changes | speed sign changes |" in md[0]
    text = rr.format_family_summary(s)
    assert max(len(line) for line in text.splitlines()) < 100
    assert "failures: stalled 2" in text
    lines = rr.failure_cases(rows)
    assert len(lines) == 3
    assert lines[0] == (
        "world waffle start (11, 20) goal (30.5, 40) heading -90.0 deg "
        "[world-waffle-1]: stalled at step 40; why"
    )
    report = rr.ros_markdown(rows, ["a note"], "python -m benchmarks.bench_ros_robots")
    assert "- a note" in report and "**not met**: success >= 99 %" in report
    assert "- world car start (13, 20)" in report
