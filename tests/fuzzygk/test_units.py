"""Robots in SI units (fuzzygk.units), the scenario's frames, start state and goal pose."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from fuzzygk.errors import InputError, ScenarioError
from fuzzygk.frames import MapFrame, cells_to_metres
from fuzzygk.robot import Robot
from fuzzygk.scenario import load_scenario, make_scenario, map_scenario, parse_clearance
from fuzzygk.units import PRESETS, SI_KEYS, preset, robot_spec, si_robot_fields
from tests.conftest import REPO

TB3 = REPO / "data" / "ros-maps" / "turtlebot3_world" / "map.yaml"
#: turtlebot3_world: 384 x 384 cells of 0.05 m, origin (-10, -10, 0).
RES, OX, OY, H = 0.05, -10.0, -10.0, 384


def test_burger_in_cells_by_hand():
    f = si_robot_fields(preset("turtlebot3-burger"), RES)
    assert f["length"] == pytest.approx(0.138 / 0.05)  # 2.76 cells
    assert f["width"] == pytest.approx(0.178 / 0.05)  # 3.56 cells
    assert f["max_speed"] == pytest.approx(0.22 * 0.1 / 0.05)  # 0.44 cells a step
    assert f["max_acceleration"] == pytest.approx(1.0 * 0.1**2 / 0.05)  # 0.2 cells a step^2
    assert f["max_rotation"] == pytest.approx(2.84 * 0.1)  # 0.284 rad a step
    assert f["goal_radius"] == pytest.approx(0.25 / 0.05)  # nav2 xy_goal_tolerance, 5 cells
    assert f["period"] == 0.1
    Robot(**f)  # a valid robot


def test_a_longer_period_and_degrees():
    f = si_robot_fields(
        {"units": "si", "length": 0.5, "width": 0.4, "max_speed": 1.0, "max_acceleration": 2.0,
         "max_rotation_rate_deg": 90, "period": 0.2, "min_speed": 0.25},
        0.1,
    )  # fmt: skip
    assert f["max_speed"] == pytest.approx(2.0) and f["min_speed"] == pytest.approx(0.5)
    assert f["max_acceleration"] == pytest.approx(2.0 * 0.04 / 0.1)
    assert f["max_rotation"] == pytest.approx(math.radians(90) * 0.2)
    assert Robot(**f).period == 0.2


def test_the_car_keeps_its_turning_radius_at_the_cruise_floor():
    spec = PRESETS["f1tenth"]
    r = Robot(**si_robot_fields(preset("f1tenth"), RES))
    assert r.turn_in_place is False
    assert r.cruise_floor == pytest.approx(0.5 * 0.1 / RES)  # 1 cell a step
    assert r.min_turning_radius == pytest.approx(spec["min_turning_radius"] / RES)
    assert spec["min_turning_radius"] == pytest.approx(0.741, abs=1e-3)
    assert r.max_rotation == pytest.approx(0.0675, abs=1e-4)  # 3.87 degrees a step
    assert r.turn_limit(r.max_speed) == pytest.approx(r.max_rotation)  # turn_at_max_speed 1


def test_unknown_preset_lists_them():
    with pytest.raises(InputError, match="unknown robot preset 'turtlebot4'") as e:
        robot_spec("turtlebot4")
    for name in PRESETS:
        assert name in str(e.value)


@pytest.mark.parametrize("value", [-0.1, 0, float("nan"), float("inf"), "fast", True])
@pytest.mark.parametrize("key", ["length", "max_speed", "max_acceleration", "period"])
def test_bad_si_values_name_the_key(key, value):
    spec = {**preset("turtlebot3-burger"), key: value}
    with pytest.raises(InputError, match=f"{key} = .* must be a finite number > 0") as e:
        si_robot_fields(spec, RES, prefix="robot.")
    assert e.value.field == f"robot.{key}"


def test_si_spec_problems():
    burger = preset("turtlebot3-burger")
    with pytest.raises(InputError, match="unknown SI robot key 'max_sped'.*'max_speed'"):
        si_robot_fields({**burger, "max_sped": 1}, RES)
    with pytest.raises(InputError, match="needs width"):
        si_robot_fields({k: v for k, v in burger.items() if k != "width"}, RES)
    with pytest.raises(InputError, match="needs one of max_rotation_rate"):
        si_robot_fields({**burger, "max_rotation_rate_deg": 100}, RES)
    with pytest.raises(InputError, match="at most pi") as e:
        si_robot_fields({**burger, "max_rotation_rate": 40.0}, RES)
    assert e.value.field == "max_rotation_rate"
    with pytest.raises(InputError, match="turn_in_place = 1 must be true or false"):
        si_robot_fields({**burger, "turn_in_place": 1}, RES)


def test_robot_period_is_checked():
    for bad in (0.0, -0.1, float("nan"), float("inf")):
        with pytest.raises(InputError, match="robot period") as e:
            Robot(period=bad)
        assert e.value.field == "period"


# -- scenarios on a real map_server map -----------------------------------------------------------
def test_preset_on_a_ros_map_in_the_map_frame():
    s = load_scenario(TB3, robot="turtlebot3-burger", frame="map", start=(-2, -0.5), goal=(2, 0.5))
    assert s.map_frame == MapFrame(RES, (OX, OY, 0.0), H)
    assert s.start == pytest.approx((159.5, 193.5)) and s.goal == pytest.approx((239.5, 173.5))
    assert s.units == "si" and s.start_speed == 0.0  # at rest
    # facing the goal: the map-frame bearing atan2(1, 4) as a paper heading (+ pi / 2)
    assert s.start_heading == pytest.approx(math.atan2(1.0, 4.0) + math.pi / 2)
    assert s.robot.max_speed == pytest.approx(0.44) and s.robot.goal_radius == pytest.approx(5)
    assert s.goal_heading is None and s.goal_heading_tolerance == 0.25 and s.clearance == 0.0


def test_map_frame_headings_and_clearance():
    s = load_scenario(
        TB3,
        frame="map",
        start=(-2, -0.5),
        goal=(2, 0.5),
        start_heading_deg=0,  # yaw 0 = +x = the paper's 90 degrees
        goal_heading_deg=90,  # +y in the map = up the rows = the paper's 180
        goal_heading_tolerance_deg=30,
        clearance="0.1m",
        robot="turtlebot3-burger",  # the default 10-cell robot and 2 cells a side do not fit
    )
    assert s.start_heading == pytest.approx(math.pi / 2)
    assert s.goal_heading == pytest.approx(math.pi) or s.goal_heading == pytest.approx(-math.pi)
    assert s.goal_heading_tolerance == pytest.approx(math.radians(30))
    assert s.clearance == pytest.approx(2.0)  # 0.1 m / 0.05 m
    assert s.units == "si"
    # a bare number: metres in the map frame, cells in the image frame
    small = {"length": 3, "width": 3}
    bare = load_scenario(
        TB3, frame="map", start=(-2, -0.5), goal=(2, 0.5), clearance=0.1, robot_overrides=small
    )
    assert bare.clearance == pytest.approx(2.0) and bare.units == "si"  # the start in metres
    c = load_scenario(
        TB3, start=(159.5, 193.5), goal=(239.5, 173.5), clearance=3, robot_overrides=small
    )
    assert c.clearance == 3.0 and c.units == "cells"
    assert c.start_heading == pytest.approx(math.atan2(80, -20))  # paper bearing at the goal


def test_image_frame_values_that_look_like_metres_and_back():
    with pytest.raises(ScenarioError, match="looks like metres in the map frame: give --frame map"):
        load_scenario(TB3, start=(-2, -0.5), goal=(2, 0.5))
    with pytest.raises(ScenarioError, match="looks like cells: give --frame image") as e:
        load_scenario(TB3, frame="map", start=(-2, -0.5), goal=(239.5, 173.5))
    assert e.value.field == "goal"


def test_map_frame_needs_a_map_with_one(tmp_path):
    np.save(tmp_path / "g.npy", np.zeros((40, 40), np.uint8))
    with pytest.raises(InputError, match="has no map frame"):
        load_scenario(tmp_path / "g.npy", frame="map", start=(8, 8), goal=(30, 30))
    with pytest.raises(InputError, match="needs the map's resolution"):
        load_scenario(tmp_path / "g.npy", robot="turtlebot3-burger", start=(8, 8), goal=(30, 30))
    s = load_scenario(tmp_path / "g.npy", start=(8, 8), goal=(30, 8), start_heading_deg=45)
    assert s.start_heading == pytest.approx(math.radians(45)) and s.map_frame is None


@pytest.mark.parametrize(
    "value, match",
    [
        (-1, "finite number >= 0"),
        (float("nan"), "must be finite"),
        ("nan m", "finite number >= 0"),
        ("1e9cells", "more than the 384 x 384 map holds"),
        ("20m", "more than the 384 x 384 map holds"),
        ("two", "optionally with a unit"),
    ],
)
def test_bad_clearance(value, match):
    with pytest.raises(InputError, match=match) as e:
        load_scenario(TB3, frame="map", start=(-2, -0.5), goal=(2, 0.5), clearance=value)
    assert e.value.field == "clearance"


def test_parse_clearance_units():
    s = load_scenario(TB3, start=(159.5, 193.5), goal=(239.5, 173.5))
    assert parse_clearance("3 cells", s.map, s.map_frame, metres=True) == 3.0
    assert parse_clearance("0.05 m", s.map, s.map_frame) == pytest.approx(1.0)
    assert parse_clearance(0.05, s.map, s.map_frame, metres=True) == pytest.approx(1.0)


def test_scenario_file_in_si_and_the_map_frame(tmp_path):
    doc = {
        "image": str(TB3.parent / "map.pgm"),
        "resolution": RES,
        "origin": [OX, OY, 0.0],
        "frame": "map",
        "start": [-2, -0.5],
        "goal": [2, 0.5],
        "start_heading_deg": 0,
        "goal_heading_deg": 0,
        "goal_heading_tolerance_deg": 10,
        "clearance": 0.05,
        "robot": {"units": "si", **PRESETS["turtlebot3-waffle"], "period": 0.05},
    }
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(doc))
    s = load_scenario(path)
    assert s.start == pytest.approx((159.5, 193.5)) and s.start_heading == pytest.approx(
        math.pi / 2
    )
    assert s.goal_heading == pytest.approx(math.pi / 2)
    assert s.goal_heading_tolerance == pytest.approx(math.radians(10))
    assert s.clearance == pytest.approx(1.0) and s.units == "si"
    assert s.robot.period == 0.05
    assert s.robot.max_speed == pytest.approx(0.26 * 0.05 / RES)
    # the cell overrides win over the SI block
    assert load_scenario(path, robot_overrides={"max_speed": 0.3}).robot.max_speed == 0.3
    # a robot file in cells
    cells = tmp_path / "robot.yaml"
    cells.write_text(yaml.safe_dump({"units": "cells", "length": 3, "width": 3, "max_speed": 1,
                                     "max_acceleration": 0.5, "max_rotation_deg": 30}))  # fmt: skip
    r = load_scenario(path, robot=str(cells)).robot
    assert (r.length, r.max_speed, r.max_rotation) == (3, 1, pytest.approx(math.radians(30)))
    bad = {**doc, "frame": "metres"}
    path.write_text(yaml.safe_dump(bad))
    with pytest.raises(InputError, match="frame = 'metres' must be image"):
        load_scenario(path)


def test_map_scenario_defaults_and_a_rotated_frame():
    grid = np.zeros((40, 60), np.uint8)
    frame = MapFrame(0.5, (1.0, 2.0, math.radians(30)), 40)
    from fuzzygk.maps import make_gridmap

    gmap = make_gridmap(grid, resolution=0.5, origin=(1.0, 2.0))
    start_c, goal_c = (10.0, 20.0), (50.0, 10.0)
    start_m, goal_m = cells_to_metres(frame, [start_c, goal_c]).tolist()
    s = map_scenario(gmap, start_m, goal_m, map_frame=frame, frame="map", start_heading_deg=30)
    assert s.start == pytest.approx(start_c) and s.goal == pytest.approx(goal_c)
    assert s.start_heading == pytest.approx(math.pi / 2)  # yaw = the map's own yaw: +x of grid
    assert s.start_speed == 0.0
    c = map_scenario(gmap, start_c, goal_c)
    assert c.start_heading == pytest.approx(math.atan2(40, -10)) and c.start_speed == 0.0


def test_make_scenario_keeps_its_defaults_and_checks_the_goal_pose():
    g = np.zeros((40, 40), np.uint8)
    s = make_scenario(g, (8, 8), (30, 30))
    assert s.start_speed == Robot().cruise_floor and s.start_heading == 0.0
    s = make_scenario(g, (15, 15), (25, 25), goal_heading=1.0, goal_heading_tolerance=0.5,
                      clearance=2)  # fmt: skip
    assert (s.goal_heading, s.goal_heading_tolerance, s.clearance) == (1.0, 0.5, 2.0)
    for kwargs, field in (
        ({"goal_heading": float("nan")}, "goal_heading"),
        ({"goal_heading_tolerance": 0.0}, "goal_heading_tolerance"),
        ({"goal_heading_tolerance": 4.0}, "goal_heading_tolerance"),
        ({"clearance": -1.0}, "clearance"),
    ):
        with pytest.raises(InputError) as e:
            make_scenario(g, (8, 8), (30, 30), **kwargs)
        assert e.value.field == field


def test_the_json_schema_names_the_si_keys_and_holds_the_presets():
    import json

    schema = json.loads((REPO / "docs" / "robot.schema.json").read_text())
    assert set(schema["properties"]) == {"units", *SI_KEYS}
    for name in PRESETS:
        spec = preset(name)
        assert set(schema["required"]) <= set(spec) <= set(schema["properties"])
        assert sum(k in spec for alt in schema["oneOf"] for k in alt["required"]) == 1
