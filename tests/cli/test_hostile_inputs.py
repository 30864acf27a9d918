"""Bad input values and unclear input messages, as a careless or hostile user gives them.

Every bad value is exit 2 with one line on stderr naming the option (or the file and the
field) and the problem: no traceback, no overflow deep in the planner, no numpy repr, no
library's multi-line message. Each case runs the real command (:func:`fuzzygk.cli.main`, or
``ros2_info``'s ``main``) on files written here.
"""

from __future__ import annotations

import shutil
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from fuzzygk import cli, exitcodes
from fuzzygk.checks import short_repr
from fuzzygk.errors import InputError
from fuzzygk.maps import load_map
from fuzzygk.params import PlannerParams
from fuzzygk.recorders import ros2_info
from fuzzygk.robot import Robot
from tests.conftest import MAPS
from tests.recorders.ros2_maps import env1_bag, occupancy_message, write_map_mcap

ENV1 = MAPS / "env1.yaml"
#: env1's start and goal in the cells of its bag.
ENV1_CELLS = ["--frame", "image", "--start", "10", "10", "--goal", "490", "490"]


def run(capsys, *argv) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line(err: str) -> str:
    """The one line of an error on stderr (and that it is one)."""
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


@pytest.fixture(scope="module")
def bags(tmp_path_factory) -> tuple[Path, Path]:
    """(env1's map as an .mcap bag, a rosbag2 folder that ``plan --ros2-bag`` wrote)."""
    d = tmp_path_factory.mktemp("bags")
    mcap = env1_bag(d / "env1.mcap")
    folder = d / "planned"
    assert cli.main(["plan", str(ENV1), "--rows", "0", "--ros2-bag", str(folder)]) == 0
    assert (folder / "metadata.yaml").is_file()
    return mcap, folder


def cut_bag(folder: Path, to: Path, *, metadata: slice | None = None, storage=False) -> Path:
    """A copy of the bag ``folder`` at ``to`` with its metadata.yaml cut to ``metadata``,
    or its storage files cut in half."""
    shutil.copytree(folder, to)
    if metadata is not None:
        meta = to / "metadata.yaml"
        meta.write_text(meta.read_text()[metadata])
    if storage:
        for f in to.glob("*.mcap"):
            f.write_bytes(f.read_bytes()[: f.stat().st_size // 2])
    return to


# -- numbers out of range ------------------------------------------------------------------
@pytest.mark.parametrize(
    ("option", "value", "says"),
    [
        ("--max-speed", "1e300", "must be in [1e-06, 1e+06] cells per step"),  # overflowed
        ("--max-speed", "nan", "must be finite"),
        ("--max-speed", "inf", "must be finite"),
        ("--max-acceleration", "1e300", "must be in [1e-06, 1e+06] cells per step"),
        ("--max-acceleration", "5e-324", "must be in [1e-06, 1e+06] cells per step"),
        ("--min-speed", "5e-324", "must be in [1e-06, 1e+06] cells per step"),
        ("--min-speed", "99", "must be in (0, max_speed = 10]"),
        ("--length", "1e7", "must be in [1e-06, 1e+06] cells"),
        ("--width", "1e-300", "must be in [1e-06, 1e+06] cells"),
        ("--goal-radius", "1e300", "must be in [1e-06, 1e+06] cells"),
        ("--max-rotation", "1e-300", "must be in [5.73e-05, 180] degrees per step"),
        ("--max-rotation", "400", "must be in (0, 180] degrees per step"),
        ("--turn-at-max-speed", "nan", "must be finite"),
    ],
)
def test_robot_options_out_of_range_are_one_line_naming_the_option(option, value, says, capsys):
    code, _, err = run(capsys, "plan", ENV1, "--rows", "0", option, value)
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert f"command line, field '{option}'" in line and says in line, line


@pytest.mark.parametrize("command", ["plan", "guide"])
def test_a_huge_speed_in_a_scenario_file_names_the_file_and_field(command, tmp_path, capsys):
    text = ENV1.read_text().replace("max_speed: 10", "max_speed: 1.0e+300")
    assert text != ENV1.read_text()
    scn = tmp_path / "env1.yaml"
    scn.write_text(text)
    shutil.copy(MAPS / "env1.png", tmp_path / "env1.png")
    code, _, err = run(capsys, command, scn)
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert f"{scn}, field 'robot.max_speed'" in line and "1e+300" in line


def test_robot_and_planner_parameters_have_finite_bounds_in_python():
    with pytest.raises(InputError, match=r"max_speed = 1e\+300 must be in \[1e-06, 1e\+06\]"):
        Robot(max_speed=1e300)
    with pytest.raises(InputError, match=r"max_rotation = 1e-09 must be in \[1e-06, pi\]"):
        Robot(max_rotation=1e-9)
    with pytest.raises(
        InputError, match=r"max_steps = 10+ must be an integer in \[1, 1,000,000,000\]"
    ):
        PlannerParams(max_steps=10**30)
    with pytest.raises(
        InputError, match=r"governor_turns = 10000000 must be an integer in \[1, 1,000\]"
    ):
        PlannerParams(governor_turns=10**7)
    with pytest.raises(InputError, match=r"sensor_range = 1e\+300 must be at most 1e\+06"):
        PlannerParams(sensor_range=1e300)
    with pytest.raises(InputError, match=r"max_replans = 10000000000 must be an integer in \[0, "):
        PlannerParams(max_replans=10**10)
    # the largest values are still a robot and a planner
    Robot(length=1e6, width=1e6, max_speed=1e6, max_acceleration=1e6, goal_radius=1e6)
    PlannerParams(max_steps=10**9, governor_turns=1000, sensor_range=1e6, lookahead=1e6)


def test_a_step_budget_past_64_bits_is_refused_before_recording(tmp_path, capsys):
    """The MCAP recorder stored max_steps as a 64-bit integer: a TypeError after planning."""
    mcap = tmp_path / "r.mcap"
    code, _, err = run(capsys, "plan", ENV1, "--rows", "0", "--max-steps", 10**30, "--mcap", mcap)
    assert code == exitcodes.USAGE
    assert "field 'max_steps'" in one_line(err) and "1,000,000,000" in err
    assert not mcap.exists()


def test_a_huge_start_is_shown_as_a_number_not_300_digits(capsys):
    code, _, err = run(capsys, "plan", ENV1, "--start", "1e300", "1", "--goal", "490", "490")
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert "start (1e+300, 1) lies outside the 500 x 500 map" in line and len(line) < 200


@pytest.mark.parametrize("time", ["nan", "inf", "-inf"])
@pytest.mark.parametrize("kind", ["mcap", "folder"])
def test_a_map_time_that_is_not_finite_names_the_option(kind, time, bags, capsys):
    bag = bags[0] if kind == "mcap" else bags[1]
    code, _, err = run(capsys, "plan", bag, *ENV1_CELLS, f"--map-time={time}")
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert "command line, field '--map-time'" in line and "must be a finite number" in line


def test_a_map_time_past_any_bag_takes_the_last_map(bags, capsys):
    """1e300 s overflowed into nanoseconds; it is after every map, and -1e300 before."""
    code, out, _ = run(capsys, "plan", bags[0], *ENV1_CELLS, "--rows", "0", "--map-time", "1e300")
    assert code == exitcodes.DONE, out
    code, _, err = run(capsys, "plan", bags[0], *ENV1_CELLS, "--map-time=-1e300")
    assert code == exitcodes.USAGE and "no map at or before t = -1e+300 s" in one_line(err)


@pytest.mark.parametrize(("option", "value"), [("--start-heading", "nan"), ("--start-speed", "-1")])
def test_a_bag_start_state_out_of_range_names_the_option(option, value, bags, capsys):
    code, _, err = run(capsys, "plan", bags[0], *ENV1_CELLS, f"{option}={value}")
    assert code == exitcodes.USAGE and f"command line, field '{option}'" in one_line(err)


@pytest.mark.parametrize(
    ("old", "new", "field", "says"),
    [
        ("resolution: 1.0", "resolution: 1.0e+308", "resolution", "must be in [1e-06, 1e+06]"),
        ("resolution: 1.0", "resolution: 5.0e-324", "resolution", "must be in [1e-06, 1e+06]"),
        ("[0.0, 0.0, 0.0]", "[0.0, 0.0, .nan]", "origin", "must be a finite number"),
    ],
)
def test_a_map_resolution_or_origin_out_of_range_is_refused_before_planning(
    old, new, field, says, tmp_path, capsys
):
    """A resolution of 1e308 planned, then failed writing the bag (float32 overflow)."""
    assert old in ENV1.read_text()
    scn = tmp_path / "env1.yaml"
    scn.write_text(ENV1.read_text().replace(old, new))
    shutil.copy(MAPS / "env1.png", tmp_path / "env1.png")
    code, _, err = run(capsys, "plan", scn, "--rows", "0", "--ros2-bag", tmp_path / "bag")
    line = one_line(err)
    assert code == exitcodes.USAGE and f"field '{field}'" in line and says in line, line
    assert not (tmp_path / "bag").exists()


def test_a_grid_map_checks_its_resolution_and_origin():
    from fuzzygk.maps import make_gridmap

    with pytest.raises(InputError, match="resolution = nan must be a number in"):
        make_gridmap(np.zeros((3, 3)), resolution=float("nan"))
    with pytest.raises(InputError, match=r"origin must be two finite numbers \(x, y\)"):
        make_gridmap(np.zeros((3, 3)), origin=(0.0, float("inf")))
    assert make_gridmap(np.zeros((3, 3)), resolution=np.float32(0.5)).resolution == 0.5


def test_max_cells_holds_for_a_bag_map(bags, capsys):
    code, _, err = run(capsys, "plan", bags[0], *ENV1_CELLS, "--max-cells", "1000")
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert "map of 500 x 500 = 250,000 cells is over the limit of 1,000 cells" in line


# -- ros2_info on a cut bag ----------------------------------------------------------------
def _info(capsys, path) -> tuple[int, str]:
    code = ros2_info.main([str(path)])
    _, err = capsys.readouterr()
    return code, err


@pytest.mark.parametrize(
    ("cut", "says"),
    [
        (dict(metadata=slice(0, 200)), "metadata.yaml: not valid YAML: line 10"),
        (dict(metadata=slice(0, 60)), "metadata.yaml: not valid YAML: line 3"),
        (dict(metadata=slice(0, 0)), "metadata.yaml: file is empty"),
        (dict(metadata=slice(0, 30)), "field 'rosbag2_bagfile_information': not rosbag2 metadata"),
        (dict(storage=True), "cannot read as MCAP: the file ends before its last record"),
    ],
)
def test_ros2_info_on_a_cut_bag_folder_is_one_line_exit_2(cut, says, bags, tmp_path, capsys):
    bag = cut_bag(bags[1], tmp_path / "cut", **cut)
    code, err = _info(capsys, bag)
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert line.startswith("python -m fuzzygk.recorders.ros2_info: error: ") and says in line


def test_ros2_info_on_a_cut_mcap_file_and_on_no_bag_is_one_line_exit_2(bags, tmp_path, capsys):
    half = tmp_path / "half.mcap"
    half.write_bytes(bags[0].read_bytes()[: bags[0].stat().st_size // 2])
    (tmp_path / "folder").mkdir()
    for path, says in (
        (half, "half.mcap: cannot read as MCAP"),
        (tmp_path / "nope.mcap", "nope.mcap: no such file or folder"),
        (tmp_path / "folder", "a folder, but not a rosbag2 bag (no metadata.yaml)"),
    ):
        code, err = _info(capsys, path)
        assert code == exitcodes.USAGE and says in one_line(err)
    assert ros2_info.main([str(bags[1])]) == exitcodes.DONE
    assert "Topic: /map" in capsys.readouterr().out


def test_plan_on_a_bag_with_cut_metadata_is_one_line(bags, tmp_path, capsys):
    """rosbags quoted PyYAML's multi-line message (the line, a caret, the problem)."""
    bag = cut_bag(bags[1], tmp_path / "cut", metadata=slice(0, 200))
    code, _, err = run(capsys, "plan", bag, *ENV1_CELLS)
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert "metadata.yaml: not valid YAML: line 10, column 11: could not find expected ':'" in line


def _corrupt_readings(path: Path, storage: Path, offsets) -> list[str]:
    """What reading the map of the bag ``path`` says with 8 bytes of ``storage`` (its MCAP
    file) overwritten at each of ``offsets``: "ok", or the InputError's message (any
    other exception fails the test)."""
    from fuzzygk.recorders.ros2_map import read_occupancy_grid

    good = storage.read_bytes()
    said = []
    for k in offsets:
        bad = bytearray(good)
        bad[k : k + 8] = b"\xff" * 8
        storage.write_bytes(bytes(bad))
        try:
            read_occupancy_grid(path)
            said.append("ok")
        except InputError as exc:
            said.append(str(exc))
    storage.write_bytes(good)
    return said


def test_a_corrupt_bag_is_an_input_error_never_a_reader_traceback(bags, tmp_path, capsys):
    """rosbags raised UnicodeDecodeError or OverflowError on a corrupt index, mcap a
    ZstdError on a corrupt chunk."""
    folder = cut_bag(bags[1], tmp_path / "bag")
    storage = next(folder.glob("*.mcap"))
    size = storage.stat().st_size
    said = _corrupt_readings(folder, storage, range(size - 4000, size - 8, 97))
    assert any("cannot read the bag: " in m for m in said), said
    mcap = tmp_path / "map.mcap"
    shutil.copy(bags[0], mcap)
    said = _corrupt_readings(mcap, mcap, range(0, mcap.stat().st_size - 8, 211))
    assert any("cannot read as MCAP: decompression error" in m for m in said), said
    bad = bytearray(bags[0].read_bytes())
    bad[len(bad) // 2] ^= 0xFF  # inside the map's compressed chunk
    mcap.write_bytes(bytes(bad))
    code, _, err = run(capsys, "plan", mcap, *ENV1_CELLS)
    assert code == exitcodes.USAGE and "cannot read as MCAP" in one_line(err)


def test_a_start_in_metres_that_is_not_finite_is_one_line(bags, capsys):
    """metres_to_cells warned (numpy's RuntimeWarning, two more lines) before the error."""
    code, _, err = run(capsys, "plan", bags[0], "--start", "inf", "1", "--goal", "490", "9")
    assert code == exitcodes.USAGE
    assert "field '--start': start must be a finite point (x, y)" in one_line(err)


def test_a_scenario_yaml_cut_short_is_one_line_with_its_line_and_column(tmp_path, capsys):
    scn = tmp_path / "cut.yaml"
    scn.write_text("name: cut\nstart: [10, 10\n")
    code, _, err = run(capsys, "plan", scn)
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert "not valid YAML: line 3, column 1: expected ',' or ']'" in line


# -- messages ------------------------------------------------------------------------------
def test_a_bag_map_of_zero_width_says_the_map_is_empty(tmp_path, capsys):
    bag = write_map_mcap(tmp_path / "zero.mcap", [(0, occupancy_message([], 0, 5))])
    code, _, err = run(capsys, "plan", bag, "--start", "1", "1", "--goal", "2", "2")
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert "field 'info.width': the map is empty: 0 x 5 cells" in line


def test_a_zero_quaternion_is_plain_numbers_and_not_a_rotation(tmp_path, capsys):
    msg = occupancy_message(np.zeros(100), 10, 10)
    msg["info"]["origin"]["orientation"] = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 0.0}
    bag = write_map_mcap(tmp_path / "q0.mcap", [(0, msg)])
    code, _, err = run(capsys, "plan", bag, "--start", "1", "1", "--goal", "2", "2")
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert "origin orientation (x, y, z, w) = (0, 0, 0, 0) is not a rotation" in line
    assert "np." not in line


def test_short_repr_shows_numpy_scalars_as_plain_numbers():
    assert short_repr((np.float64(0.0), np.int64(3), np.bool_(True))) == "(0.0, 3, True)"
    assert short_repr([np.float32(1.5)] * 9) == "[1.5, 1.5, 1.5, 1.5, ...]"


@pytest.mark.parametrize("command", ["plan", "guide"])
def test_a_folder_that_is_not_a_bag_says_so_before_asking_for_a_start(command, capsys):
    code, _, err = run(capsys, command, MAPS)
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert f"{MAPS}: a folder, but not a rosbag2 bag (no metadata.yaml)" in line
    assert "--start" not in line


def test_a_bag_folder_without_start_still_asks_for_it(bags, capsys):
    code, _, err = run(capsys, "plan", bags[1])
    assert code == exitcodes.USAGE and "a rosbag2 map needs --start" in one_line(err)


@pytest.mark.parametrize("name", ["nope.png", "nope.npy", "nope.mcap"])
def test_a_missing_map_says_so_before_asking_for_a_start(name, tmp_path, capsys):
    code, _, err = run(capsys, "plan", tmp_path / name)
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert "file not found" in line or "no such file or folder" in line, line


def _png_header_only(path: Path, width: int, height: int) -> Path:
    """A PNG whose header says ``width`` x ``height`` (grey, 8 bits) and whose pixel data
    is a few bytes: enough for a reader that checks the size before decoding."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    idat = zlib.compress(bytes(16))
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")
    )
    return path


def test_a_huge_png_cites_the_cell_limit_and_max_cells_rules(tmp_path, capsys):
    big = _png_header_only(tmp_path / "big.png", 20000, 20000)
    code, _, err = run(capsys, "plan", big, "--start", "1", "1", "--goal", "5", "5")
    line = one_line(err)
    assert code == exitcodes.USAGE
    assert "map of 20000 x 20000 = 400,000,000 cells is over the limit of 64,000,000" in line
    assert "--max-cells" in line and "Pillow" not in line
    # raised, the limit lets Pillow decode it (here the pixels are cut short)
    code, _, err = run(
        capsys, "plan", big, "--start", "1", "1", "--goal", "5", "5", "--max-cells", "1e9"
    )
    line = one_line(err)
    assert code == exitcodes.USAGE and "limit" not in line and "cannot read image" in line


def test_max_cells_raises_pillows_limit_and_puts_it_back(tmp_path, monkeypatch):
    from PIL import Image

    path = tmp_path / "p.png"
    Image.fromarray(np.full((100, 100), 255, np.uint8)).save(path)
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 1000)  # Pillow refuses over 2000 pixels
    assert load_map(path).shape == (100, 100)  # 10,000 pixels: under the project's limit
    assert load_map(path, max_cells=10_000).shape == (100, 100)
    with pytest.raises(InputError, match="over the limit of 5,000 cells"):
        load_map(path, max_cells=5_000)
    assert Image.MAX_IMAGE_PIXELS == 1000


def test_a_reactive_plan_that_stalls_names_no_guide(tmp_path, capsys):
    grid = np.zeros((100, 100), np.uint8)
    lo, hi, wall = 50, 70, 3  # a closed room round the goal
    grid[lo - wall : hi + wall, lo - wall : lo] = grid[lo - wall : hi + wall, hi : hi + wall] = 1
    grid[lo - wall : lo, lo - wall : hi + wall] = grid[hi : hi + wall, lo - wall : hi + wall] = 1
    np.save(tmp_path / "room.npy", grid)
    robot = ["--length", "4", "--width", "4", "--max-speed", "4", "--max-acceleration", "2"]
    code, out, _ = run(
        capsys, "plan", tmp_path / "room.npy", "--start", "20", "20", "--goal", "60", "60",
        "--reactive", "--rows", "0", *robot, "--start-speed", "2",
    )  # fmt: skip
    assert code == exitcodes.NOT_DONE
    assert "FAILURE: stalled: no progress toward the goal for 80 steps (reactive planner)" in out
    assert "guide" not in next(ln for ln in out.splitlines() if ln.startswith("FAILURE"))
