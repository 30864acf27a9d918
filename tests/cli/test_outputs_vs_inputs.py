"""Outputs against inputs and against what stands at the output path.

A rosbag2 bag the command reads (an .mcap file, or a bag folder: every file in it) is an
input like the scenario: an output that is it, through a symlink or a hard link, is refused
with exit 2 before any work and the bag keeps its bytes. An output path that exists and is
not a regular file (a FIFO, a character device) is refused with exit 2 naming the option and
the path: writing aside and renaming would replace the device or FIFO with a file.

Each case runs the real command (:func:`fuzzygk.cli.main`) on real bags written here.
"""

from __future__ import annotations

import os
import shutil
import stat
from pathlib import Path

import pytest

from fuzzygk import cli
from fuzzygk.errors import InputError
from fuzzygk.recorders.outputs import atomic, check_outputs, commit_partial, partial_path
from tests.recorders.ros2_maps import ENV1_M, env1_bag


def run(capsys, *argv) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def folder_bag(mcap: Path, folder: Path) -> Path:
    """A rosbag2 folder (metadata.yaml and its MCAP storage file) holding the /map messages
    of the map bag ``mcap``, written by rosbags."""
    from mcap.reader import make_reader
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    with open(mcap, "rb") as f:
        msgs = [(m.log_time, m.data) for _, _, m in make_reader(f).iter_messages(topics=["/map"])]
    with Writer(folder, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/map", "nav_msgs/msg/OccupancyGrid", typestore=ts)
        for t, data in msgs:
            w.write(conn, t, data)
    return folder


@pytest.fixture
def bags(tmp_path):
    """(the map bag as an .mcap file, the same map as a bag folder), in ``tmp_path``."""
    mcap = env1_bag(tmp_path / "env1_map.mcap")
    return mcap, folder_bag(mcap, tmp_path / "env1_bag")


def snapshot(*paths: Path) -> dict[str, bytes]:
    files = [f for p in paths for f in ([p] if p.is_file() else sorted(p.rglob("*")))]
    return {str(f): f.read_bytes() for f in files if f.is_file()}


def link(kind: str, target: Path, name: Path) -> Path:
    (os.symlink if kind == "symlink" else os.link)(target, name)
    return name


def test_a_bag_folder_plans_as_a_bag(bags, capsys):
    """The folder the cases below use is a bag the plan command reads (not refused for
    being a folder)."""
    _, folder = bags
    code, _, err = run(capsys, "guide", folder, *ENV1_M, "--json")
    assert code == 0, err


@pytest.mark.parametrize("option", ["--mcap", "--rrd"])
def test_the_mcap_bag_read_is_not_an_output(bags, option, tmp_path, capsys):
    """Given as it is to --mcap; to --rrd (which takes .rrd names only) through a link."""
    mcap, _ = bags
    before = snapshot(mcap)
    target = mcap if option == "--mcap" else link("symlink", mcap, tmp_path / "bag.rrd")
    code, out, err = run(capsys, "plan", mcap, *ENV1_M, option, target)
    assert code == 2, err
    assert f"field '{option}'" in err and f"{target.name} is also the bag" in err
    assert out == "" and snapshot(mcap) == before


@pytest.mark.parametrize("kind", ["symlink", "hardlink"])
@pytest.mark.parametrize(("option", "name"), [("--table", "t.csv"), ("--plot", "p.png")])
def test_a_link_to_the_bag_is_not_an_output(bags, tmp_path, kind, option, name, capsys):
    mcap, _ = bags
    before = snapshot(mcap)
    out_path = link(kind, mcap, tmp_path / name)
    code, _, err = run(capsys, "plan", mcap, *ENV1_M, option, out_path)
    assert code == 2, err
    assert "is also the bag" in err and snapshot(mcap) == before


def test_a_file_of_the_bag_folder_is_not_an_output(bags, capsys):
    _, folder = bags
    part = next(folder.glob("*.mcap"))
    before = snapshot(folder)
    code, _, err = run(capsys, "plan", folder, *ENV1_M, "--mcap", part)
    assert code == 2, err
    assert f"{part.name} is also the bag" in err and snapshot(folder) == before


@pytest.mark.parametrize("kind", ["symlink", "hardlink"])
def test_a_link_into_the_bag_folder_is_not_an_output(bags, tmp_path, kind, capsys):
    _, folder = bags
    before = snapshot(folder)
    out_path = link(kind, folder / "metadata.yaml", tmp_path / "figure.png")
    code, _, err = run(capsys, "guide", folder, *ENV1_M, "--plot", out_path)
    assert code == 2, err
    assert "is also the bag" in err and snapshot(folder) == before


def test_the_ros2_bag_clashing_with_another_output_is_refused_before_planning(
    tiny_yaml, tmp_path, capsys
):
    out = tmp_path / "same"  # --mcap takes .mcap names only: the same path through a link
    same = tmp_path / "same.mcap"
    same.symlink_to(out)
    code, stdout, err = run(capsys, "plan", tiny_yaml, "--ros2-bag", out, "--mcap", same)
    assert code == 2, err
    assert "is also the output of --ros2-bag" in err or "is also the output of --mcap" in err
    assert stdout == "" and not out.exists()


def test_the_ros2_bag_inside_the_bag_folder_read_is_refused(bags, capsys):
    """A new bag folder is never made inside the bag being read."""
    _, folder = bags
    before = snapshot(folder)
    code, _, err = run(capsys, "plan", folder, *ENV1_M, "--ros2-bag", folder / "plan")
    assert code == 2, err
    assert "inside the bag" in err and snapshot(folder) == before


@pytest.mark.parametrize(
    ("option", "name"),
    [("--mcap", "fifo.mcap"), ("--rrd", "fifo.rrd"), ("--table", "fifo.csv"), ("--plot", "f.png")],
)
def test_a_fifo_output_is_refused_and_stays_a_fifo(tiny_yaml, tmp_path, option, name, capsys):
    fifo = tmp_path / name
    os.mkfifo(fifo)
    code, out, err = run(capsys, "plan", tiny_yaml, option, fifo)
    assert code == 2, err
    assert f"field '{option}'" in err and str(fifo) in err and "FIFO" in err
    assert out == "" and stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


def test_a_character_device_is_refused_by_the_check():
    with pytest.raises(InputError, match=r"field '--mcap'.*character device"):
        check_outputs({"--mcap": "/dev/null"})
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_fifo_where_a_folder_goes_is_refused_with_exit_2(tmp_path):
    fifo = tmp_path / "out"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match=r"field '--out'.*FIFO"):
        check_outputs({"--out": fifo}, folders={"--out"})
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_atomic_and_commit_partial_never_rename_over_a_fifo(tmp_path):
    """The writers' own guard, for outputs written without check_outputs first."""
    fifo = tmp_path / "run.mcap"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="FIFO"):
        with atomic(fifo, option="--mcap") as tmp:
            tmp.write_bytes(b"x")
    partial_path(fifo).write_bytes(b"x")
    with pytest.raises(InputError, match="FIFO"):
        commit_partial(fifo)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap", "run.mcap.partial"]


def test_the_robustness_parquet_never_renames_over_a_fifo(tmp_path):
    import polars as pl

    from fuzzygk.comparison.robustness import write_parquet_atomically

    fifo = tmp_path / "rows.parquet"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="FIFO"):
        write_parquet_atomically(pl.DataFrame({"a": [1]}), fifo)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rows.parquet"]


def test_a_copy_of_the_bag_is_an_output_like_any_file(bags, tmp_path, capsys):
    """Only the bag itself is refused: a copy beside it is a fresh output name."""
    mcap, _ = bags
    copy = shutil.copy(mcap, tmp_path / "copy.mcap")
    assert check_outputs({"--mcap": copy}, {"the bag": mcap}) == {"--mcap": Path(copy)}


@pytest.mark.parametrize("kind", ["mcap", "rrd"])
def test_a_fifo_at_the_partial_name_is_refused_not_opened(tmp_path, kind):
    """The recorders stream into ``run.<kind>.partial``: a FIFO there is refused, not
    written into (which blocks without a reader) and not renamed onto the output. The
    read end is held open here so that a writer that opens it cannot block the test."""
    from fuzzygk.recorders.mcap_recorder import McapRecorder
    from fuzzygk.recorders.rerun_recorder import RerunRecorder

    target = tmp_path / f"run.{kind}"
    fifo = partial_path(target)
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        with pytest.raises(InputError, match=r"run\..*\.partial is a FIFO"):
            with (McapRecorder if kind == "mcap" else RerunRecorder)(target):
                pass
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and not target.exists()
