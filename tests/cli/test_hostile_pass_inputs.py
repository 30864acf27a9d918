"""Input files as a hostile user gives them: a FIFO, a device, a value nested thousands deep,
an integer of thousands of digits, a header a reader does not know.

Every input reader goes through :func:`fuzzygk.checks.check_input_file` (or reads through
:func:`fuzzygk.checks.read_input_bytes`): what is not a regular file is refused from its
``stat``, never opened (opening a FIFO blocks; reading ``/dev/zero`` never ends). Each case
runs under :func:`no_hang`, so a reader that opens a FIFO fails the test instead of hanging
it; a device is ``/dev/null``, which a reader that does not check reads as an empty file.
"""

from __future__ import annotations

import os
import shutil
import signal
from contextlib import contextmanager
from pathlib import Path

import pytest

from fuzzygk import cli, exitcodes
from fuzzygk.errors import InputError
from fuzzygk.fuzzy.rulebase import load_rulebase
from fuzzygk.maps import load_map, load_movingai_scen
from fuzzygk.recorders import ros2_info
from fuzzygk.scenario import load_scenario
from tests.conftest import MAPS

ENV1 = MAPS / "env1.yaml"
DEVICE = Path(os.devnull)
ROWS = ["." * 32] * 32


class Hung(AssertionError):
    pass


@contextmanager
def no_hang(seconds: float = 10.0):
    """Fail with :class:`Hung` when the body takes longer than ``seconds`` (a blocked
    ``open`` of a FIFO is interrupted by the alarm)."""

    def alarm(signum, frame):
        raise Hung(f"still reading after {seconds:g} s: a FIFO or device was opened")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def run(capsys, *argv) -> tuple[int, str]:
    """(exit code, the one line on stderr) of ``fuzzygk ARGV``, within :func:`no_hang`."""
    with no_hang():
        code = cli.main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return code, lines[0]


@pytest.fixture
def fifo(tmp_path) -> Path:
    p = tmp_path / "fifo"
    os.mkfifo(p)
    return p


def fifo_at(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    os.mkfifo(path)
    return path


def write_map(path: Path, header: str = "type octile\nheight 32\nwidth 32\n") -> Path:
    path.write_text(header + "map\n" + "\n".join(ROWS) + "\n")
    return path


# -- the check itself ------------------------------------------------------------------------
def test_check_input_file_names_what_is_there(fifo, tmp_path):
    from fuzzygk.checks import check_input_file

    for path, says in (
        (fifo, "is a FIFO, not a regular file"),
        (DEVICE, "is a character device, not a regular file"),
        (tmp_path, "is a folder, not a regular file"),
        (tmp_path / "absent", "file not found"),
    ):
        with pytest.raises(InputError, match=says) as info:
            check_input_file(path)
        assert info.value.source == str(path)


# -- 1: the rule base ------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_a_rule_base_that_is_a_fifo_or_a_device_is_refused_unopened(kind, fifo, capsys):
    path, says = (fifo, "is a FIFO") if kind == "fifo" else (DEVICE, "is a character device")
    for argv in (
        ["plan", ENV1, "--rows", "0", "--rule-base", path],
        ["rules", "check", path],
        ["rules", "show", path],
    ):
        code, line = run(capsys, *argv)
        assert code == exitcodes.USAGE
        assert line.startswith(f"fuzzygk: error: {path}: ") and says in line, line
    with no_hang(), pytest.raises(InputError, match=says):
        load_rulebase(path)


def test_a_rule_base_nested_thousands_deep_is_one_line(tmp_path, capsys):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    for argv in (
        ["plan", ENV1, "--rows", "0", "--rule-base", deep],
        ["rules", "check", deep],
        ["rules", "show", deep],
    ):
        code, line = run(capsys, *argv)
        assert code == exitcodes.USAGE
        assert f"{deep}: TOML nested too deeply" in line, line


# -- every other input reader ----------------------------------------------------------------
def _scenario_naming_image(tmp_path: Path, image: str) -> Path:
    scn = tmp_path / "scn" / "env1.yaml"
    scn.parent.mkdir(exist_ok=True)
    scn.write_text(ENV1.read_text().replace("image: env1.png", f"image: {image}"))
    return scn


@pytest.mark.parametrize(
    "case",
    ["scenario", "image", "npy", "movingai", "linked scenario", "mcap bag", "bag metadata"],
)
def test_a_fifo_as_any_map_or_scenario_input_is_refused(case, tmp_path, capsys):
    start_goal = ["--start", "3", "3", "--goal", "9", "9"]
    if case == "scenario":
        argv, named = [fifo_at(tmp_path / "s.yaml")], tmp_path / "s.yaml"
    elif case == "linked scenario":
        (tmp_path / "s.yaml").symlink_to(fifo_at(tmp_path / "f"))
        argv, named = [tmp_path / "s.yaml"], tmp_path / "s.yaml"
    elif case == "image":
        fifo_at(tmp_path / "scn" / "env1.png")
        argv, named = [_scenario_naming_image(tmp_path, "env1.png")], tmp_path / "scn" / "env1.png"
    elif case == "bag metadata":
        named = fifo_at(tmp_path / "bag" / "metadata.yaml")
        argv = [tmp_path / "bag", *start_goal]
    else:
        suffix = {"npy": ".npy", "movingai": ".map", "mcap bag": ".mcap"}[case]
        named = fifo_at(tmp_path / f"m{suffix}")
        argv = [named, *start_goal]
    code, line = run(capsys, "plan", *argv, "--rows", "0")
    assert code == exitcodes.USAGE
    assert line.startswith(f"fuzzygk: error: {named}: is a FIFO, not a regular file"), line


def test_a_bag_folder_whose_storage_file_is_a_fifo_is_refused(tmp_path, capsys):
    bag = tmp_path / "bag"
    assert cli.main(["plan", str(ENV1), "--rows", "0", "--ros2-bag", str(bag)]) == 0
    capsys.readouterr()
    (storage,) = bag.glob("*.mcap")
    storage.unlink()
    os.mkfifo(storage)
    cells = ["--frame", "image", "--start", "10", "10", "--goal", "490", "490"]
    code, line = run(capsys, "plan", bag, *cells, "--rows", "0")
    assert code == exitcodes.USAGE
    assert f"{storage}: is a FIFO, not a regular file (named by {bag / 'metadata.yaml'})" in line
    with no_hang():
        assert ros2_info.main([str(bag)]) == exitcodes.USAGE
    assert f"{storage}: is a FIFO" in capsys.readouterr().err


def test_a_scen_file_that_is_a_fifo_or_a_device_is_refused(fifo, tmp_path, capsys):
    m = write_map(tmp_path / "ok.map")
    for path, says in ((fifo, "is a FIFO"), (DEVICE, "is a character device")):
        code, line = run(capsys, "bench", "--movingai", m, "--scen", path)
        assert code == exitcodes.USAGE and f"{path}: {says}, not a regular file" in line, line


def test_a_recording_that_is_a_fifo_is_refused(fifo, tmp_path, capsys):
    for argv in (["analyze", fifo], ["explain", fifo, "--step", "1"], ["report", fifo]):
        if argv[0] == "report":
            argv += ["--out", tmp_path / "rep"]
        code, line = run(capsys, *argv)
        assert code == exitcodes.USAGE and str(fifo) in line and "FIFO" in line, line


# -- 2: ros2_info ----------------------------------------------------------------------------
def test_ros2_info_on_a_fifo_or_a_device_is_one_line_exit_2(fifo, capsys):
    for path, says in ((fifo, "is a FIFO"), (DEVICE, "is a character device")):
        with no_hang():
            code = ros2_info.main([str(path)])
        err = capsys.readouterr().err
        assert code == exitcodes.USAGE, err
        assert err.strip() == (
            f"python -m fuzzygk.recorders.ros2_info: error: {path}: {says}, not a regular file"
        )


# -- 3: YAML and the map readers -------------------------------------------------------------
def test_a_scenario_nested_thousands_deep_is_one_line(tmp_path, capsys):
    deep = tmp_path / "deep.yaml"
    deep.write_text("a: " + "[" * 20000 + "]" * 20000 + "\n")
    code, line = run(capsys, "plan", deep)
    assert code == exitcodes.USAGE and f"{deep}: YAML nested too deeply" in line, line
    with pytest.raises(InputError, match="YAML nested too deeply"):
        load_scenario(deep)


def test_an_integer_of_thousands_of_digits_is_one_line(tmp_path, capsys):
    big = _scenario_naming_image(tmp_path, str(MAPS / "env1.png"))
    big.write_text(big.read_text().replace("resolution: 1.0", "resolution: " + "1" * 5000))
    code, line = run(capsys, "plan", big)
    assert code == exitcodes.USAGE
    assert line.startswith(f"fuzzygk: error: {big}, field 'resolution': line 10, column 13: ")
    assert line.endswith("an integer of 5000 digits: Python reads at most 4300"), line


def test_a_map_server_origin_needs_three_values(tmp_path, capsys):
    two = _scenario_naming_image(tmp_path, str(MAPS / "env1.png"))
    two.write_text(two.read_text().replace("origin: [0.0, 0.0, 0.0]", "origin: [0.0, 0.0]"))
    code, line = run(capsys, "plan", two, "--rows", "0")
    assert code == exitcodes.USAGE
    assert f"{two}, field 'origin': origin must be [x, y, yaw]" in line, line


def test_a_movingai_map_of_another_type_is_refused(tmp_path):
    hexagonal = write_map(tmp_path / "hex.map", "type hexagonal\nheight 32\nwidth 32\n")
    with pytest.raises(InputError, match="type 'hexagonal' is not read") as info:
        load_map(hexagonal)
    assert info.value.source == str(hexagonal) and info.value.field == "type"
    assert load_map(write_map(tmp_path / "ok.map")).grid.shape == (32, 32)


# -- 4: a map header's field is the map's, not an option's -----------------------------------
def test_a_map_header_width_is_blamed_on_the_map_not_on_width(tmp_path, capsys):
    m = write_map(tmp_path / "w0.map", "type octile\nheight 32\nwidth 0\n")
    argv = ["plan", m, "--start", "3", "3", "--goal", "28", "28", "--length", "1", "--width", "1"]
    code, line = run(capsys, *argv)
    assert code == exitcodes.USAGE
    assert line.startswith(f"fuzzygk: error: {m}, field 'width': the header's width = 0"), line
    code, line = run(capsys, "plan", ENV1, "--width", "-1")  # an option is still named
    assert code == exitcodes.USAGE and "command line, field '--width'" in line


# -- 5: the .scen version --------------------------------------------------------------------
@pytest.mark.parametrize("head", ["version 2\n", "", "version\t1.1\n"])
def test_a_scen_of_another_version_or_none_is_refused_at_line_1(head, tmp_path, capsys):
    m = write_map(tmp_path / "ok.map")
    scen = tmp_path / "bad.scen"
    scen.write_text(head + "0\tok.map\t32\t32\t3\t3\t28\t28\t35.0\n")
    with pytest.raises(InputError, match="the first line must be 'version 1' or") as info:
        load_movingai_scen(scen)
    assert (info.value.source, info.value.field) == (str(scen), "line 1")
    code, line = run(capsys, "bench", "--movingai", m, "--scen", scen)
    assert code == exitcodes.USAGE and f"{scen}, field 'line 1'" in line


def test_scen_versions_1_and_1_0_are_read(tmp_path):
    for head, sep in (("version 1", "\t"), ("version 1.0", " ")):
        scen = tmp_path / "s.scen"
        scen.write_text(head + "\n" + sep.join("0 ok.map 32 32 3 3 28 28 35.0".split()) + "\n")
        assert [e.start for e in load_movingai_scen(scen)] == [(3, 3)]


# -- 6: tune ---------------------------------------------------------------------------------
TUNE = ["tune", "--no-shipped", "--trials", "1", "--no-progress", "--count", "1"]
TUNE += ["--validation-count", "0"]


def test_tune_with_no_inputs_to_tune_is_refused_before_any_case(tmp_path, capsys):
    m = write_map(tmp_path / "ok.map")
    (tmp_path / "ok.scen").write_text("version 1\n0\tok.map\t32\t32\t3\t3\t28\t28\t35.0\n")
    for given in ("", " , "):
        code, line = run(capsys, *TUNE, "--movingai", m, "--inputs", given)
        assert code == exitcodes.USAGE and "field '--inputs'" in line, line


def test_tune_names_a_missing_map_before_its_scen(tmp_path, capsys):
    missing = tmp_path / "missing.map"
    code, line = run(capsys, *TUNE, "--movingai", missing)
    assert code == exitcodes.USAGE and line == f"fuzzygk: error: {missing}: file not found"
    code, line = run(capsys, "bench", "--movingai", missing)
    assert code == exitcodes.USAGE and line == f"fuzzygk: error: {missing}: file not found"


def test_tune_reads_its_rule_base_before_any_case(fifo, tmp_path, capsys):
    m = write_map(tmp_path / "ok.map")
    shutil.copy(m, tmp_path / "ok.scen")  # not a .scen, never read: the rule base is first
    code, line = run(capsys, *TUNE, "--movingai", m, "--rule-base", fifo)
    assert code == exitcodes.USAGE and f"{fifo}: cannot read rule base: is a FIFO" in line


# -- 7: a bag folder given to load_scenario --------------------------------------------------
def test_load_scenario_on_a_bag_says_which_function_reads_bags(tmp_path, capsys):
    bag = tmp_path / "bag"
    assert cli.main(["plan", str(ENV1), "--rows", "0", "--ros2-bag", str(bag)]) == 0
    for path in (bag, next(bag.glob("*.mcap"))):
        with pytest.raises(InputError, match=r"read a bag with fuzzygk\.recorders\.ros2_map\."):
            load_scenario(path, start=(10, 10), goal=(490, 490))
