"""fuzzygk plan with a robot in SI units on a real ROS map, start and goal in metres."""

from __future__ import annotations

import csv
import json
import math

import pytest

from fuzzygk import cli
from tests.conftest import REPO

TB3 = REPO / "data" / "ros-maps" / "turtlebot3_world" / "map.yaml"
#: turtlebot3_world.yaml: 0.05 m cells, origin (-10, -10, 0), 384 rows.
RES, OX, OY, H, PERIOD = 0.05, -10.0, -10.0, 384, 0.1
ROUTE = ["--frame", "map", "--start", "-2", "-0.5", "--goal", "2", "0.5"]
BURGER = ["--robot", "turtlebot3-burger"]


def run(capsys, *argv) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def burger_plan(tmp_path_factory):
    """(JSON of plan --json, the rows of its --table CSV) for the burger on turtlebot3_world."""
    import contextlib
    import io

    table = tmp_path_factory.mktemp("si") / "steps.csv"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = cli.main(["plan", str(TB3), *BURGER, *ROUTE, "--json", "--table", str(table)])
    assert code == 0
    with table.open() as f:
        rows = list(csv.DictReader(f))
    return json.loads(out.getvalue()), rows


def test_burger_plans_in_metres_and_seconds(burger_plan):
    got, _ = burger_plan
    assert got["success"] is True
    assert (got["resolution_m"], got["period_s"]) == (RES, PERIOD)
    table = got["table"]
    first, last = table[0], table[-1]
    # the start as given, at rest, facing the goal: bearing atan2(1, 4) in the map frame
    assert (first["x_m"], first["y_m"]) == pytest.approx((-2.0, -0.5))
    assert (first["X"], first["Y"]) == pytest.approx((159.5, 193.5))  # (8 / 0.05 - 0.5, ...)
    assert first["speed_mps"] == 0.0 and first["t_s"] == 0.0
    assert first["yaw_rad"] == pytest.approx(math.atan2(1.0, 4.0))
    # in the goal region: nav2's xy_goal_tolerance, 0.25 m
    assert math.hypot(last["x_m"] - 2.0, last["y_m"] - 0.5) <= 0.25 + 1e-9
    for row in table:  # the conversion, by hand, for every step
        assert row["t_s"] == pytest.approx((row["Step"] - 1) * PERIOD)
        assert row["x_m"] == pytest.approx(OX + RES * (row["X"] + 0.5))
        assert row["y_m"] == pytest.approx(OY + RES * (H - 0.5 - row["Y"]))
        yaw = (row["Angle"] - math.pi / 2 + math.pi) % (2 * math.pi) - math.pi
        assert row["yaw_rad"] == pytest.approx(yaw, abs=1e-12)
        assert row["speed_mps"] == pytest.approx(row["Speed"] * RES / PERIOD)
        assert row["speed_mps"] <= 0.22 + 1e-9  # the burger's top speed
    assert got["path_length_m"] == pytest.approx(got["path_length"] * RES)
    assert got["min_clearance_m"] == pytest.approx(got["min_clearance"] * RES)
    assert got["duration_s"] == pytest.approx((got["steps"] - 1) * PERIOD)
    # the straight line is 4.12 m, the goal region 0.25 m: no shorter, and not absurdly longer
    assert math.hypot(4.0, 1.0) - 0.25 <= got["path_length_m"] < 2 * math.hypot(4.0, 1.0)


def test_the_table_file_has_the_si_columns(burger_plan):
    got, rows = burger_plan
    assert len(rows) == len(got["table"])
    for name in ("t_s", "x_m", "y_m", "yaw_rad", "speed_mps"):
        assert float(rows[-1][name]) == pytest.approx(got["table"][-1][name])


def test_text_summary_in_metres_and_cells_only_in_cells(capsys):
    code, out, _ = run(capsys, "plan", TB3, *BURGER, *ROUTE, "--rows", "0", "--max-steps", "5")
    assert code == 1 and "in SI: path length" in out and "0.05 m a cell, 0.1 s a step" in out
    code, out, _ = run(
        capsys, "plan", TB3, "--start", "159.5", "193.5", "--goal", "239.5", "173.5",
        "--length", "3", "--width", "3", "--rows", "0", "--max-steps", "5", "--json",
    )  # fmt: skip
    got = json.loads(out)
    assert code == 1 and "path_length_m" not in got and "x_m" not in got["table"][0]


BAD = [
    (["--robot", "nosuch", *ROUTE], "unknown robot preset 'nosuch'; presets: turtlebot3-burger"),
    ([*BURGER, "--start", "-2", "-0.5", "--goal", "2", "0.5"], "give --frame map"),
    ([*BURGER, "--frame", "map", "--start", "159.5", "193.5", "--goal", "2", "0.5"],
     "looks like cells: give --frame image"),
    ([*BURGER, "--frame", "map", "--start", "-2", "-0.5", "--goal", "20", "0.5"],
     "lies outside the map (x in [-10.000, 9.200] m"),
    ([*BURGER, *ROUTE, "--clearance", "-1"], "'--clearance': clearance = '-1' must be a finite"),
    ([*BURGER, *ROUTE, "--clearance", "nan"], "must be a finite number >= 0"),
    ([*BURGER, *ROUTE, "--clearance", "30m"], "more than the 384 x 384 map holds"),
    ([*BURGER, *ROUTE, "--clearance", "wide"], "optionally with a unit"),
    ([*BURGER, *ROUTE, "--goal-heading-tolerance", "0"], "must be in (0, 180] degrees"),
    ([*BURGER, *ROUTE, "--goal-heading-tolerance", "181"], "must be in (0, 180] degrees"),
    ([*BURGER, *ROUTE, "--goal-heading", "nan"], "'--goal-heading': goal_heading_deg = nan"),
    ([*BURGER, *ROUTE, "--start-heading", "inf"], "'--start-heading'"),
    ([*BURGER, *ROUTE, "--start-speed", "1"], "start_speed = 1 must be in [0, max_speed = 0.44]"),
]  # fmt: skip


@pytest.mark.parametrize("argv, says", BAD)
def test_bad_inputs_are_one_line_and_write_nothing(argv, says, tmp_path, capsys):
    table = tmp_path / "t.csv"
    code, out, err = run(capsys, "plan", TB3, *argv, "--table", table, "--json")
    assert code == 2 and out == "" and not table.exists()
    assert len(err.strip().splitlines()) == 1 and says in err, err


def test_map_frame_and_si_on_maps_without_one(tmp_path, capsys):
    png = REPO / "maps" / "env1.png"
    cells = ["--start", "10", "10", "--goal", "490", "490"]
    for argv, says in (
        (["--frame", "map", *cells], "this map has no map frame"),
        ([*BURGER, *cells], "an SI robot (units: si) needs the map's resolution"),
        ([*cells, "--clearance", "0.1m"], "this map has no resolution"),
        (["--start", "-10", "10", "--goal", "490", "490"], "cells count from 0 at the top-left"),
    ):
        code, out, err = run(capsys, "guide", png, *argv)
        assert code == 2 and out == "" and says in err and len(err.strip().splitlines()) == 1


def test_a_robot_file(tmp_path, capsys):
    robot = tmp_path / "robot.yaml"
    robot.write_text(
        "units: si\nlength: 0.2\nwidth: 0.2\nmax_speed: -0.3\nmax_acceleration: 1\n"
        "max_rotation_rate: 2\n"
    )
    code, _, err = run(capsys, "guide", TB3, "--robot", robot, *ROUTE)
    assert code == 2 and f"{robot}, field 'robot.max_speed': max_speed = -0.3" in err
    robot.write_text("units: furlongs\n")
    code, _, err = run(capsys, "guide", TB3, "--robot", robot, *ROUTE)
    assert code == 2 and "units: si" in err
    robot.write_text(
        "units: si\nlength: 0.2\nwidth: 0.2\nmax_speed: 0.3\nmax_acceleration: 1\n"
        "max_rotation_rate_deg: 90\n"
    )
    code, out, _ = run(capsys, "guide", TB3, "--robot", robot, *ROUTE, "--json")
    assert code == 0 and json.loads(out)["found"] is True


def test_guide_in_metres(capsys):
    code, out, _ = run(capsys, "guide", TB3, *BURGER, *ROUTE, "--json")
    got = json.loads(out)
    assert code == 0 and got["found"] is True
    assert got["guide_sequence_m"][0] == pytest.approx([-2.0, -0.5])
    assert got["guide_sequence_m"][-1] == pytest.approx([2.0, 0.5])
    for (x, y), (xm, ym) in zip(got["guide_sequence"], got["guide_sequence_m"]):
        assert (xm, ym) == pytest.approx((OX + RES * (x + 0.5), OY + RES * (H - 0.5 - y)))
    assert got["length_m"] == pytest.approx(got["length"] * RES)


def test_a_rotated_bag_map_in_metres_round_trips(tmp_path, capsys):
    """A bag's map at 30 degrees: start, goal and start yaw in the map frame come back in the
    JSON's metres and yaw as given."""
    import numpy as np

    from fuzzygk.frames import MapFrame, cells_to_metres
    from tests.recorders.ros2_maps import occupancy_message, write_map_mcap

    w, h, yaw0 = 60, 40, math.radians(30)
    room = np.zeros((h, w), np.int8)
    room[[0, -1], :] = room[:, [0, -1]] = 100
    msg = occupancy_message(room.ravel(), w, h, RES, (1.0, -2.0, yaw0))
    bag = write_map_mcap(tmp_path / "rot.mcap", [(0, msg)])
    frame = MapFrame(RES, (1.0, -2.0, yaw0), h)
    (sx, sy), (gx, gy) = cells_to_metres(frame, [[15.0, 20.0], [45.0, 20.0]]).tolist()
    code, out, err = run(
        capsys, "plan", bag, *BURGER, "--frame", "map", "--start", sx, sy, "--goal", gx, gy,
        "--start-heading", "45", "--max-steps", "3", "--json",
    )  # fmt: skip
    got = json.loads(out)
    first = got["table"][0]
    assert code == 1 and (first["X"], first["Y"]) == pytest.approx((15.0, 20.0))
    assert (first["x_m"], first["y_m"]) == pytest.approx((sx, sy))
    assert first["yaw_rad"] == pytest.approx(math.radians(45))
    assert first["speed_mps"] == 0.0  # at rest
