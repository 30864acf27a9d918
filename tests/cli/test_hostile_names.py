"""Output names at the file system's limits, files that cannot be replaced, and numbers a
command takes: each one line before any work, with the documented exit code.

Each case runs the real command (:func:`fuzzygk.cli.main`) on the tiny shipped-style
scenario in ``tmp_path``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from fuzzygk import cli
from fuzzygk.errors import OutputError
from fuzzygk.recorders.outputs import aside_path, atomic, check_name_length, name_max


def run(capsys, *argv) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def scen(tiny_yaml, tmp_path) -> Path:
    for f in tiny_yaml.parent.iterdir():
        shutil.copy(f, tmp_path / f.name)
    return tmp_path / "tiny.yaml"


def _name(folder: Path, size: int, suffix: str) -> Path:
    """A name of ``size`` bytes in all, ending in ``suffix``."""
    return folder / ("n" * (size - len(suffix)) + suffix)


def test_a_long_legal_name_is_written(scen, capsys):
    """245 bytes: the temporary and probe names beside it would pass 255, so they are
    short hidden names instead; the recording and the table are written."""
    mcap, table = _name(scen.parent, 245, ".mcap"), _name(scen.parent, 245, ".csv")
    code, _, err = run(capsys, "plan", scen, "--rows", "0", "--mcap", mcap, "--table", table)
    assert code == 0, err
    assert mcap.stat().st_size > 0 and table.read_text().startswith("Step")
    assert sorted(p.name for p in scen.parent.iterdir() if p.name.startswith(".")) == []


@pytest.mark.parametrize(
    ("command", "option", "suffix"),
    [("plan", "--mcap", ".mcap"), ("plan", "--table", ".csv"), ("guide", "--plot", ".png")],
)
@pytest.mark.parametrize("size", [250, 300])
def test_a_name_with_no_room_beside_it_is_exit_3(scen, command, option, suffix, size, capsys):
    """Over 247 bytes there is no room for NAME.partial (or NAME.failed.SUFFIX); over 255
    the file system refuses the name itself: both exit 3 with one line, before planning."""
    target = _name(scen.parent, size, suffix)
    before = sorted(os.listdir(scen.parent))
    code, out, err = run(capsys, command, scen, option, target)
    assert code == 3, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert f"its name is {size} bytes; at most 247 here" in err and option in err
    assert sorted(os.listdir(scen.parent)) == before and out == ""


def test_aside_names_stay_within_the_limit(tmp_path):
    limit = name_max(tmp_path)
    for size in (1, 200, 240, 247):
        target = _name(tmp_path, size, ".mcap")
        check_name_length(target, "--mcap")
        tmp = aside_path(target, ".tmp.mcap")
        assert len(os.fsencode(tmp.name)) <= limit and tmp.parent == tmp_path
        assert tmp.name.startswith("." + target.name if size <= 200 else ".fuzzygk-")
        with atomic(target) as t:
            t.write_bytes(b"x")
        assert target.read_bytes() == b"x"
    with pytest.raises(OutputError, match="its name is 248 bytes"):
        check_name_length(_name(tmp_path, 248, ".mcap"), "--mcap")


def _chattr(flag: str, path: Path) -> bool:
    return subprocess.run(["chattr", flag, str(path)], capture_output=True).returncode == 0


@pytest.mark.parametrize("option", ["--mcap", "--rrd", "--table", "--plot"])
def test_an_immutable_output_is_refused_before_planning(scen, option, monkeypatch, capsys):
    """``chattr +i`` stops root too: the rename at the end would fail after all the work.
    Refused before planning (exit 3), and the file keeps its bytes. As root the flag is
    set for real; elsewhere the file system's answer to FS_IOC_GETFLAGS is the flag."""
    import fcntl
    import struct

    suffix = {"--mcap": ".mcap", "--rrd": ".rrd", "--table": ".csv", "--plot": ".png"}[option]
    target = scen.parent / f"keep{suffix}"
    target.write_bytes(b"keep me")
    real = os.geteuid() == 0 and _chattr("+i", target)
    if not real:
        monkeypatch.setattr(fcntl, "ioctl", lambda fd, req, arg: struct.pack("l", 0x10))
    try:
        code, out, err = run(capsys, "plan", scen, "--rows", "0", option, target)
    finally:
        if real:
            _chattr("-i", target)
    assert code == 3, err
    assert "immutable or append-only" in err and "Traceback" not in err and out == ""
    assert target.read_bytes() == b"keep me"


@pytest.mark.parametrize(
    ("argv", "says"),
    [
        (["plan", "{scen}", "--rows", "-5"], "--rows = -5 must be an integer >= 0"),
        (["rules", "check", "--samples", "5", "--seed", "-1"], "'-1' must be a whole number"),
        (["rules", "check", "--samples", "5", "--seed", "4294967296"], "2**32 - 1"),
    ],
)
def test_numbers_out_of_range_are_usage_errors(scen, argv, says, capsys):
    argv = [a.format(scen=scen) for a in argv]
    try:
        code, _, err = run(capsys, *argv)
    except SystemExit as stop:  # argparse's own usage error
        code, err = stop.code, capsys.readouterr().err
    assert code == 2 and says in err and "Traceback" not in err


@pytest.mark.parametrize(("option", "suffix"), [("--mcap", ".mcap"), ("--rrd", ".rrd")])
def test_a_recording_that_cannot_be_renamed_into_place_names_its_partial(
    scen, option, suffix, monkeypatch, capsys
):
    """The folder turns read-only (or the target immutable) while the plan runs: the
    rename at the end fails, exit 3, and the one line names the option and the .partial
    that keeps the recording."""
    import errno

    from fuzzygk.recorders import outputs

    real = os.replace

    def refused(src, dst):
        if str(src).endswith(".partial"):
            raise PermissionError(errno.EPERM, "Operation not permitted")
        return real(src, dst)

    monkeypatch.setattr(outputs.os, "replace", refused)
    target = scen.parent / f"r{suffix}"
    code, _, err = run(capsys, "plan", scen, "--rows", "0", option, target)
    assert code == 3, err
    last = err.strip().splitlines()[-1]
    assert last.startswith(f"fuzzygk: error: cannot write {option} {target}: permission denied")
    assert last.endswith(f"the recording stays in {target}.partial")
    assert (scen.parent / f"r{suffix}.partial").stat().st_size > 0 and not target.exists()
