"""fuzzygk plan --goal-heading and --clearance on a real ROS map, as a user runs them."""

from __future__ import annotations

import json
import math

from fuzzygk import cli
from tests.conftest import REPO

TB3 = REPO / "data" / "ros-maps" / "turtlebot3_world" / "map.yaml"
ROUTE = [
    "--frame",
    "map",
    "--start",
    "-2",
    "-0.5",
    "--goal",
    "0.5",
    "0.5",
    "--start-heading",
    "180",
]
WAFFLE = ["--robot", "turtlebot3-waffle"]


def plan_json(capsys, *extra):
    code = cli.main(["plan", str(TB3), *WAFFLE, *ROUTE, "--json", *extra])
    return code, json.loads(capsys.readouterr().out)


def test_the_goal_heading_in_the_map_frame_is_where_the_plan_ends(capsys):
    """--goal-heading 90 in the map frame (yaw, REP 103): the last step's yaw is within
    nav2's default tolerance (0.25 rad) of pi/2, the robot at rest."""
    code, d = plan_json(capsys, "--goal-heading", "90")
    assert code == 0 and d["success"]
    last = d["table"][-1]
    assert abs(math.remainder(last["yaw_rad"] - math.pi / 2, 2 * math.pi)) <= 0.25
    assert last["speed_mps"] == 0.0


def test_the_clearance_in_metres_and_the_note_when_it_cannot_be_kept(capsys):
    code, kept = plan_json(capsys, "--clearance", "0.05")
    assert code == 0 and kept["clearance"] == 1.0 and kept["clearance_note"] == ""
    assert kept["min_clearance"] >= 1.0 and kept["min_clearance_m"] >= 0.05
    code, part = plan_json(capsys, "--clearance", "0.15")
    assert code == 0 and part["clearance_note"].startswith("clearance 3 cells not kept")
    code = cli.main(["plan", str(TB3), *WAFFLE, *ROUTE, "--clearance", "0.15", "--rows", "0"])
    out = capsys.readouterr().out
    assert code == 0 and "\nNOTE: clearance 3 cells not kept everywhere" in out


def test_a_clearance_no_path_keeps_is_exit_2_and_nothing_written(capsys, tmp_path):
    mcap = tmp_path / "run.mcap"
    argv = ["plan", str(TB3), *WAFFLE, *ROUTE, "--clearance", "0.5", "--mcap", str(mcap)]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert "field '--clearance': clearance 10 cells cannot be kept by any path" in err
    assert len(err.strip().splitlines()) == 1 and list(tmp_path.iterdir()) == []
