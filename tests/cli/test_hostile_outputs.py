"""What plan, guide, replay, explain and the other commands do with their outputs when
things go wrong: a failed plan next to good files, a recording an earlier run kept, a
full disk under a recording or under standard output, a suffix that names another format.

Each case runs the real command (:func:`fuzzygk.cli.main`, or the installed module in a
subprocess where the process's own exit matters) and checks the exit code, the one line
on stderr and the files left.
"""

from __future__ import annotations

import errno
import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzygk import cli

#: The outputs a failed plan leaves as they were, with a file name for each.
OUTPUTS = {"--mcap": "r.mcap", "--rrd": "r.rrd", "--plot": "p.png", "--table": "t.csv"}


def run(capsys, *argv) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def error_line(err: str) -> str:
    """The one ``fuzzygk: error:`` line of ``err``."""
    lines = [line for line in err.splitlines() if line.startswith("fuzzygk: error:")]
    assert len(lines) == 1, err
    return lines[0]


@pytest.fixture
def good(tiny_yaml, tmp_path, capsys) -> dict[str, Path]:
    """The four outputs of a plan that succeeded, in ``tmp_path/good``."""
    folder = tmp_path / "good"
    paths = {opt: folder / name for opt, name in OUTPUTS.items()}
    code, _, err = run(capsys, "plan", tiny_yaml, *(a for kv in paths.items() for a in kv))
    assert code == 0, err
    return paths


# -- a failed plan never replaces an existing output unless asked --------------------------


def test_a_failed_plan_leaves_existing_outputs_and_writes_beside_them(tiny_yaml, good, capsys):
    before = {opt: digest(p) for opt, p in good.items()}
    argv = [a for kv in good.items() for a in kv]
    code, _, err = run(capsys, "plan", tiny_yaml, "--max-steps", "1", *argv)
    assert code == 1, err
    assert {opt: digest(p) for opt, p in good.items()} == before
    for opt, path in good.items():
        failed = path.with_name(f"{path.stem}.failed{path.suffix}")
        assert failed.is_file() and failed.stat().st_size > 0, opt
        assert f"{path} is left as it was; this run's is {failed}" in err
    assert not list(good["--mcap"].parent.glob("*.partial"))


def test_overwrite_on_failure_replaces_them(tiny_yaml, good, capsys):
    before = {opt: digest(p) for opt, p in good.items()}
    argv = [a for kv in good.items() for a in kv]
    code, _, err = run(
        capsys, "plan", tiny_yaml, "--max-steps", "1", "--overwrite-on-failure", *argv
    )
    assert code == 1, err
    assert all(digest(p) != before[opt] for opt, p in good.items())
    assert not list(good["--mcap"].parent.glob("*.failed.*"))


def test_a_failed_plan_with_nothing_there_writes_the_outputs_themselves(
    tiny_yaml, tmp_path, capsys
):
    paths = {opt: tmp_path / name for opt, name in OUTPUTS.items()}
    argv = [a for kv in paths.items() for a in kv]
    code, _, err = run(capsys, "plan", tiny_yaml, "--max-steps", "1", *argv)
    assert code == 1, err
    assert all(p.is_file() for p in paths.values())
    assert not list(tmp_path.glob("*.failed.*")) and "left as it was" not in err


def test_the_name_a_failed_plan_would_use_is_checked_before_planning(tiny_yaml, good, capsys):
    """A FIFO at r.failed.mcap is refused up front, as at r.mcap."""
    fifo = good["--mcap"].with_name("r.failed.mcap")
    os.mkfifo(fifo)
    code, out, err = run(capsys, "plan", tiny_yaml, "--mcap", good["--mcap"])
    assert code == 2, err
    assert "FIFO" in error_line(err) and out == ""


def walled_map(folder: Path) -> Path:
    """A 60 x 60 PNG map with a wall from top to bottom at x = 30."""
    from PIL import Image

    grid = np.full((60, 60), 255, dtype=np.uint8)
    grid[:, 28:33] = 0
    path = folder / "walled.png"
    Image.fromarray(grid).save(path)
    return path


def test_guide_without_a_guide_sequence_leaves_an_existing_plot(tmp_path, capsys):
    walled = walled_map(tmp_path)
    plot = tmp_path / "g.png"
    plot.write_bytes(b"the good figure")
    argv = ["guide", walled, "--start", "10", "30", "--goal", "50", "30", "--length", "2"]
    code, _, err = run(capsys, *argv, "--width", "2", "--plot", plot)
    assert code == 1, err
    assert plot.read_bytes() == b"the good figure"
    assert (tmp_path / "g.failed.png").stat().st_size > 1000
    assert "g.failed.png" in err


# -- a kept .partial recording is never written over ---------------------------------------


@pytest.mark.parametrize("option", ["--mcap", "--rrd"])
def test_a_kept_partial_recording_stops_the_next_run(tiny_yaml, tmp_path, option, capsys):
    target = tmp_path / OUTPUTS[option]
    partial = target.with_name(target.name + ".partial")
    partial.write_bytes(b"the recording an interrupted run kept")
    code, out, err = run(capsys, "plan", tiny_yaml, option, target)
    assert code == 3, err
    line = error_line(err)
    assert f"{option} {target}" in line and f"{partial} exists" in line
    assert "move it away or remove it" in line
    assert partial.read_bytes() == b"the recording an interrupted run kept"
    assert not target.exists() and out == ""


def test_a_kept_partial_stops_a_plan_before_any_recording_starts(tiny_yaml, tmp_path, capsys):
    """With --mcap and --rrd, the .rrd's kept partial stops the run before the MCAP
    recorder makes a partial file of its own."""
    (tmp_path / "r.rrd.partial").write_bytes(b"kept")
    code, _, err = run(
        capsys, "plan", tiny_yaml, "--mcap", tmp_path / "r.mcap", "--rrd", tmp_path / "r.rrd"
    )
    assert code == 3, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.rrd.partial"]


def test_replay_does_not_write_over_a_kept_partial(tiny_yaml, tmp_path, capsys):
    mcap = tmp_path / "r.mcap"
    code, _, err = run(capsys, "plan", tiny_yaml, "--mcap", mcap, "--no-timings")
    assert code == 0, err
    partial = tmp_path / "replay.rrd.partial"
    partial.write_bytes(b"kept")
    code, out, err = run(capsys, "replay", mcap, "--rrd", tmp_path / "replay.rrd")
    assert code == 3, err
    assert f"{partial} exists" in error_line(err) and partial.read_bytes() == b"kept"
    assert not (tmp_path / "replay.rrd").exists() and out == ""


# -- a failed write names the partial file it keeps -----------------------------------------


def test_a_full_disk_under_the_mcap_names_the_kept_partial(
    tiny_yaml, tmp_path, monkeypatch, capsys
):
    from fuzzygk.recorders import mcap_recorder

    put, calls = mcap_recorder.McapRecorder._put, [0]

    def full_after_some(self, item):
        calls[0] += 1
        if calls[0] > 20:
            raise OSError(errno.ENOSPC, "No space left on device")
        return put(self, item)

    monkeypatch.setattr(mcap_recorder.McapRecorder, "_put", full_after_some)
    target = tmp_path / "r.mcap"
    code, _, err = run(capsys, "plan", tiny_yaml, "--mcap", target)
    assert code == 3, err
    partial = target.with_name("r.mcap.partial")
    line = error_line(err)
    assert "no space left on the device" in line and f"stays in {partial}" in line
    assert err.count(str(partial)) == 1, err  # named once, in the error line
    assert partial.exists() and not target.exists()


def test_a_dead_rerun_writer_is_one_line_naming_the_kept_partial(
    tiny_yaml, tmp_path, monkeypatch, capsys
):
    import rerun as rr

    flush, calls = rr.RecordingStream.flush, [0]

    def writer_dies(self, **kw):
        calls[0] += 1
        if calls[0] > 10:
            raise RuntimeError("File-writer thread shut down prematurely")
        return flush(self, **kw)

    monkeypatch.setattr(rr.RecordingStream, "flush", writer_dies)
    monkeypatch.setattr(rr, "unregister_shutdown", lambda: None)  # pytest's process
    target = tmp_path / "r.rrd"
    code, _, err = run(capsys, "plan", tiny_yaml, "--rrd", target)
    assert code == 3, err
    partial = target.with_name("r.rrd.partial")
    assert f"stays in {partial}" in error_line(err) and "Traceback" not in err
    assert partial.exists() and not target.exists()


def test_a_full_disk_under_the_ros2_bag_is_one_line_and_leaves_nothing(
    tiny_yaml, tmp_path, monkeypatch, capsys
):
    from rosbags.rosbag2 import Writer

    def full(self, *args, **kw):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Writer, "write", full)
    bag = tmp_path / "bag"
    code, _, err = run(capsys, "plan", tiny_yaml, "--ros2-bag", bag)
    assert code == 3, err
    assert error_line(err).endswith(f"cannot write --ros2-bag {bag}: no space left on the device")
    assert list(tmp_path.iterdir()) == []


def test_a_ros2_bag_under_a_file_is_refused_before_planning(tiny_yaml, tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    code, out, err = run(capsys, "plan", tiny_yaml, "--ros2-bag", tmp_path / "file" / "bag")
    assert code == 3, err
    assert "is a file, not a folder" in error_line(err) and out == ""


# -- each output option takes its own suffixes ----------------------------------------------


@pytest.mark.parametrize(
    ("argv", "option", "suffix", "accepted"),
    [
        (["plan", "--mcap", "o/r.txt"], "--mcap", "'.txt'", ".mcap"),
        (["plan", "--mcap", "o/r"], "--mcap", "(none)", ".mcap"),
        (["plan", "--rrd", "o/r.mcap"], "--rrd", "'.mcap'", ".rrd"),
        (["plan", "--table", "o/t.txt"], "--table", "'.txt'", ".csv, .parquet"),
        (["plan", "--plot", "o/p.jpg"], "--plot", "'.jpg'", ".png, .pdf, .svg"),
        (["plan", "--ros2-bag", "o/b.mcap"], "--ros2-bag", "'.mcap'", "a folder name"),
        (["guide", "--plot", "o/p.rrd"], "--plot", "'.rrd'", ".png, .pdf, .svg"),
    ],
)
def test_an_output_with_another_format_s_suffix_is_refused_first(
    tmp_path, monkeypatch, argv, option, suffix, accepted, capsys
):
    """Before anything is read: the scenario given does not even exist."""
    monkeypatch.chdir(tmp_path)
    command, *rest = argv
    code, out, err = run(capsys, command, "missing.yaml", *rest)
    assert code == 2, err
    line = error_line(err)
    assert f"field '{option}'" in line and suffix in line and accepted in line
    assert out == "" and not (tmp_path / "o").exists()


def test_replay_rrd_takes_rrd_names_only(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "replay", "missing.mcap", "--rrd", "o/r.mcap")
    assert code == 2, err
    line = error_line(err)
    assert "field '--rrd'" in line and "'.mcap'" in line and ".rrd" in line


def test_explain_plot_takes_figure_names_only(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "explain", "missing.mcap", "--step", "1", "--plot", "o/w.mcap")
    assert code == 2, err
    assert "field '--plot'" in error_line(err) and "'.mcap'" in err


# -- standard output on a full disk ---------------------------------------------------------

FULL = Path("/dev/full")


@pytest.mark.parametrize(
    "argv",
    [
        ["rules", "show"],
        ["rules", "check", "--samples", "5", "--json"],
        ["plan", "--help"],
        ["guide", "{tiny}", "--json"],
        ["plan", "{tiny}", "--json"],
    ],
)
def test_standard_output_on_a_full_disk_is_exit_3_and_one_line(tiny_yaml, argv):
    """A real process, its stdout /dev/full: nothing is printed at exit ("Exception
    ignored ..."), and the flush at the end counts."""
    args = [a.replace("{tiny}", str(tiny_yaml)) for a in argv]
    with FULL.open("w") as full:
        done = subprocess.run(
            [sys.executable, "-m", "fuzzygk.cli", *args],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=600,
            check=False,
        )
    assert done.returncode == 3, done.stderr
    assert done.stderr == "fuzzygk: error: cannot write standard output: No space left on device\n"


def test_explain_json_on_a_full_disk_is_exit_3(tiny_yaml, tmp_path, capsys):
    mcap = tmp_path / "r.mcap"
    code, _, err = run(capsys, "plan", tiny_yaml, "--mcap", mcap, "--no-timings")
    assert code == 0, err
    with FULL.open("w") as full:
        done = subprocess.run(
            [sys.executable, "-m", "fuzzygk.cli", "explain", str(mcap), "--step", "2", "--json"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=600,
            check=False,
        )
    assert done.returncode == 3, done.stderr
    assert done.stderr.splitlines() == [
        "fuzzygk: error: cannot write standard output: No space left on device"
    ]


def test_a_closed_pipe_ends_quietly(tiny_yaml):
    """`fuzzygk ... | head -1`: exit 0 and nothing on stderr, as before the guard."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "fuzzygk.cli", "rules", "show"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.readline()
    proc.stdout.close()
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0 and err == b""
