"""Scenario files, validation and the footprint flood fill; the shipped maps."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from fuzzygk.clearance import clearance_map
from fuzzygk.errors import InputError, MapError, ScenarioError
from fuzzygk.robot import Robot
from fuzzygk.scenario import (
    Scenario,
    footprint_path_exists,
    load_scenario,
    make_scenario,
    validate_scenario,
)
from tests.conftest import MAPS

SHIPPED = ["env1", "env2", "env3", "mk"]

ROBOT = {"length": 6, "width": 6, "max_speed": 6, "max_acceleration": 2, "max_rotation_deg": 60}


def open_grid(n: int = 60) -> np.ndarray:
    """n x n free map with a 10 x 10 block at x, y in [25, 35)."""
    g = np.zeros((n, n), dtype=np.uint8)
    g[25:35, 25:35] = 1
    return g


def write_scenario(tmp_path, grid=None, **keys) -> Path:
    grid = open_grid() if grid is None else grid
    Image.fromarray(np.where(grid, 0, 255).astype(np.uint8), mode="L").save(tmp_path / "m.png")
    doc = {"image": "m.png", "resolution": 1.0, "origin": [0, 0, 0], "start": [8, 8]}
    doc |= {"goal": [50, 50], "start_heading_deg": 30, "start_speed": 2, "robot": dict(ROBOT)}
    doc |= keys
    doc = {k: v for k, v in doc.items() if v is not None}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


# -- load_scenario -------------------------------------------------------------------------------
def test_load_scenario_fields(tmp_path):
    path = write_scenario(tmp_path, name="tiny", description="a test")
    s = load_scenario(path)
    assert isinstance(s, Scenario)
    assert (s.name, s.description, s.source) == ("tiny", "a test", str(path))
    assert s.start == (8.0, 8.0) and s.goal == (50.0, 50.0)
    assert s.start_heading == pytest.approx(math.radians(30))
    assert s.start_speed == 2.0
    assert s.robot == Robot(6, 6, 6, 2, math.radians(60))
    assert s.text == path.read_text()
    np.testing.assert_array_equal(s.map.grid, open_grid())


def test_arguments_and_overrides_win(tmp_path):
    path = write_scenario(tmp_path)
    s = load_scenario(
        path,
        start=(10, 12),
        goal=[48.5, 47],
        robot_overrides={"max_speed": 8, "max_rotation_deg": 45, "goal_radius": None},
    )
    assert s.start == (10.0, 12.0) and s.goal == (48.5, 47.0)
    assert s.robot.max_speed == 8 and s.robot.max_rotation == pytest.approx(math.radians(45))
    assert s.robot.length == 6 and s.robot.goal_radius is None
    s = load_scenario(path, robot_overrides={"max_rotation": 0.5})
    assert s.robot.max_rotation == 0.5


def test_defaults(tmp_path):
    path = write_scenario(tmp_path, start_speed=None, start_heading_deg=None, robot=None)
    s = load_scenario(path)
    assert s.robot == Robot()
    assert s.start_speed == 0.0  # at rest
    assert s.start_heading == pytest.approx(math.pi / 4)  # straight at the goal (50, 50)
    assert s.name == "s"


def test_plain_map_file(tmp_path):
    np.save(tmp_path / "g.npy", open_grid())
    s = load_scenario(tmp_path / "g.npy", start=(8, 8), goal=(50, 8))
    assert s.name == "g" and s.text is None and s.source == str(tmp_path / "g.npy")
    assert s.start_heading == pytest.approx(math.pi / 2)  # straight at the goal, +x
    assert s.robot == Robot() and s.start_speed == 0.0
    with pytest.raises(InputError, match="needs 'goal'") as e:
        load_scenario(tmp_path / "g.npy", start=(8, 8))
    assert "g.npy" in str(e.value)


def test_unknown_key_named(tmp_path):
    path = write_scenario(tmp_path, start_heading=30)
    with pytest.raises(InputError, match=r"unknown key 'start_heading' \(did you mean") as e:
        load_scenario(path)
    assert e.value.field == "start_heading" and "s.yaml" in str(e.value)
    path = write_scenario(tmp_path, robot={**ROBOT, "max_rotaton_deg": 30})
    with pytest.raises(InputError, match="unknown robot key 'max_rotaton_deg'") as e:
        load_scenario(path)
    assert e.value.field == "robot.max_rotaton_deg"


@pytest.mark.parametrize(
    "keys, field, problem",
    [
        ({"start": "8, 8"}, "start", "start must be"),
        ({"goal": [1, 2, 3]}, "goal", r"goal must be \[x, y\] \(2 numbers\)"),
        ({"start_speed": "fast"}, "start_speed", "start_speed = 'fast' must be a number"),
        ({"start_heading_deg": True}, "start_heading_deg", "must be a number"),
        ({"name": 7}, "name", "name must be a string"),
        ({"robot": [6, 6]}, "robot", "robot must be a mapping"),
        ({"robot": {**ROBOT, "length": "long"}}, "robot.length", "must be a number"),
        ({"robot": {**ROBOT, "width": -1}}, "robot.width", "width = -1.0 must be > 0"),
    ],
)
def test_wrong_types_named(tmp_path, keys, field, problem):
    path = write_scenario(tmp_path, **keys)
    with pytest.raises(InputError, match=problem) as e:
        load_scenario(path)
    assert e.value.field == field and str(path) in str(e.value)


def test_missing_goal_and_map_errors(tmp_path):
    path = write_scenario(tmp_path, goal=None)
    with pytest.raises(InputError, match="no 'goal' given"):
        load_scenario(path)
    (tmp_path / "m.png").unlink()
    with pytest.raises(MapError, match="file not found"):
        load_scenario(path, goal=(50, 50))
    (tmp_path / "bad.yaml").write_text("start: [1, 2\n")
    with pytest.raises(InputError, match="not valid YAML") as e:
        load_scenario(tmp_path / "bad.yaml")
    assert "bad.yaml" in str(e.value)


# -- validation ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "start, goal, speed, field, problem",
    [
        ((8, 8), (60.2, 50), 2, "goal", r"goal \(60.2, 50\) lies outside the 60 x 60 map"),
        ((30, 30), (50, 50), 2, "start", r"start \(30, 30\) is inside an obstacle"),
        # (21, 30): centre distance 4 to cell 25 minus 0.707 -> 3.3; the robot needs 4.24
        ((21, 30), (50, 50), 2, "start", r"start \(21, 30\) is 3.3 cells from an obstacle; "
                                          r"the robot needs 4.24"),
        ((8, 8), (57, 50), 2, "goal", r"goal \(57, 50\) is 2.3 cells from an obstacle"),
        ((8, 8), (50, 50), 6.5, "start_speed", r"= 6.5 must be in \[0, max_speed = 6\]"),
        ((8, 8), (50, 50), -1, "start_speed", "start_speed = -1"),
    ],
)  # fmt: skip
def test_validation_errors(tmp_path, start, goal, speed, field, problem):
    path = write_scenario(tmp_path, start=list(start), goal=list(goal), start_speed=speed)
    with pytest.raises(ScenarioError, match=problem) as e:
        load_scenario(path)
    assert e.value.field == field and str(path) in str(e.value)


def test_clearance_uses_point_offset_from_cell_centre():
    robot = Robot(6, 6, 6, 2, math.radians(60))  # half diagonal 4.243
    g = open_grid()
    # cell (20, 30): 5 cells to the block's centre column 25 -> clearance 5 - 0.707 = 4.29
    s = make_scenario(g, (20, 30), (50, 50), robot)
    assert s.start == (20.0, 30.0)
    assert clearance_map(g)[30, 20] == pytest.approx(5 - math.sqrt(0.5), abs=1e-12)
    # 0.1 towards the block from the same nearest cell: 4.19 < 4.24
    with pytest.raises(ScenarioError, match="start .* is 4.2 cells"):
        make_scenario(g, (20.1, 30), (50, 50), robot)


def test_make_scenario_defaults_and_validate():
    s = make_scenario(open_grid(), (8, 8), (50, 50), Robot(6, 6, 6, 2, 1.0))
    assert s.name == "custom" and s.source is None and s.text is None
    assert s.start_speed == 2.0 and s.start_heading == 0.0
    assert validate_scenario(s) is None  # a good scenario passes, unchanged
    assert s.start == (8.0, 8.0) and s.goal == (50.0, 50.0)
    # and it checks what make_scenario checked: a scenario edited afterwards is refused
    with pytest.raises(ScenarioError, match="start") as e:
        validate_scenario(dataclasses.replace(s, start=(30.0, 30.0)))  # inside the block
    assert e.value.field == "start"
    with pytest.raises(ScenarioError, match="start_speed"):
        validate_scenario(dataclasses.replace(s, start_speed=6.5))  # over max_speed 6
    with pytest.raises(ScenarioError, match="field 'start_speed'"):
        make_scenario(open_grid(), (8, 8), (50, 50), Robot(6, 6, 6, 2, 1.0), start_speed=7)


# -- footprint flood fill ------------------------------------------------------------------------
def test_footprint_path_exists_wall_with_door():
    g = np.zeros((40, 40), dtype=np.uint8)
    g[:, 20] = 1
    assert not footprint_path_exists(g, (5, 5), (35, 35), 2.0, 3.0)
    g[10:19, 20] = 0  # a 9-cell door: centre distance 5 at its middle, clearance 4.29
    assert footprint_path_exists(g, (5, 5), (35, 35), 4.25, 3.0)
    assert not footprint_path_exists(g, (5, 5), (35, 35), 4.35, 3.0)
    # goal inside an obstacle strip, but the goal region reaches free cells
    g[30:40, 30:40] = 1
    assert footprint_path_exists(g, (5, 5), (35, 35), 1.0, 8.0)
    assert not footprint_path_exists(g, (5, 5), (35, 35), 1.0, 4.0)
    # a start without room for the disc
    assert not footprint_path_exists(g, (0, 0), (5, 5), 2.0, 3.0)


# -- the shipped scenarios -----------------------------------------------------------------------
@pytest.fixture(scope="module", params=SHIPPED)
def shipped(request) -> Scenario:
    return load_scenario(MAPS / f"{request.param}.yaml")


def test_shipped_scenario_loads_and_is_drivable(shipped):
    s = shipped
    assert s.map.shape == (500, 500)
    assert s.description and "paper" in s.description
    assert Path(s.map.source).name == f"{s.name}.png"
    validate_scenario(s)
    assert footprint_path_exists(
        s.map.grid, s.start, s.goal, s.robot.half_diagonal, s.robot.goal_region_radius
    )


def test_shipped_parameters_follow_the_paper():
    e1, e2, e3 = (load_scenario(MAPS / f"env{i}.yaml") for i in (1, 2, 3))
    assert (e1.start, e1.goal, e1.start_speed) == ((10, 10), (490, 490), 4)
    assert e1.start_heading == pytest.approx(math.radians(60))
    assert e1.robot == Robot(10, 10, 10, 3, math.radians(60), goal_radius=20)
    assert e2.start == (250, 250) and e2.goal == (490, 490)
    assert e3.robot == Robot(6, 6, 6, 2, math.radians(60))
    assert e3.robot.goal_region_radius == pytest.approx(math.hypot(6, 6))


def line_cells(start, goal, n=2000):
    t = np.linspace(0.0, 1.0, n)
    pts = np.outer(1 - t, start) + np.outer(t, goal)
    return np.rint(pts).astype(int)


def test_env1_first_run_is_open():
    s = load_scenario(MAPS / "env1.yaml")
    clear = s.robot.half_diagonal
    # Table 1: straight on at heading 60 degrees for ~150 cells, footprint clear all along
    c = clearance_map(s.map.grid)
    for d in np.arange(0.0, 150.0, 1.0):
        x = 10 + d * math.sin(s.start_heading)
        y = 10 + d * math.cos(s.start_heading)
        assert c[round(y), round(x)] >= clear, (x, y)


def test_env3_straight_line_runs_into_the_pocket():
    from scipy import ndimage

    s = load_scenario(MAPS / "env3.yaml")
    grid = s.map.grid
    cells = line_cells(s.start, s.goal)
    hits = np.nonzero(grid[cells[:, 1], cells[:, 0]])[0]
    assert hits.size, "the straight line start -> goal must hit an obstacle"
    hx, hy = cells[hits[0]]
    labels, _ = ndimage.label(grid, structure=np.ones((3, 3)))
    pocket = labels == labels[hy, hx]
    # the obstacle first hit is a C opening toward the start: the straight line enters its
    # mouth (free cells enclosed on three sides) before it hits the back wall
    ys, xs = np.nonzero(pocket)
    cx, cy = xs.mean(), ys.mean()
    assert math.hypot(hx - cx, hy - cy) > 20  # not a convex blob hit at its near side
    before = cells[: hits[0]]
    inside_hull = before[
        (before[:, 0] >= xs.min()) & (before[:, 0] <= xs.max())
        & (before[:, 1] >= ys.min()) & (before[:, 1] <= ys.max())
    ]  # fmt: skip
    assert len(inside_hull) > 50  # the line runs well into the C's bounding box first
    # the mouth faces the start: the C's centroid lies beyond the hit's near side...
    to_start = np.subtract(s.start, (hx, hy))
    assert np.dot(to_start, (cx - hx, cy - hy)) > 0
    # ...and a greedy walker along the line is walled in ahead and on both sides at the hit
    ux, uy = np.subtract(s.goal, s.start) / np.linalg.norm(np.subtract(s.goal, s.start))
    for side in (+1, -1):
        px, py = hx - 25 * ux, hy - 25 * uy
        ray = [(round(px + side * k * -uy), round(py + side * k * ux)) for k in range(1, 90)]
        assert any(pocket[y, x] for x, y in ray), f"no pocket wall on side {side}"


def test_scenario_yaml_is_also_a_map_server_file():
    from fuzzygk.maps import load_map

    m = load_map(MAPS / "env2.yaml")  # the scenario keys are ignored by the map reader
    assert m.shape == (500, 500) and m.grid[250, 250] == 0
    assert m.sha256 == load_scenario(MAPS / "env2.yaml").map.sha256


def test_committed_maps_match_their_script(capsys):
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_maps", MAPS / "make_maps.py")
    make_maps = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_maps)
    # --check redraws every map, re-runs its gap / clearance / reachability checks and
    # compares with the committed PNG and YAML bytes; it writes nothing
    assert make_maps.main(["--check"]) == 0, capsys.readouterr().out
