"""The viewer commands (report, explain, replay, analyze) used as a careless or hostile user
would: an interrupted report, thresholds and counts out of range, numbers past int64,
another program's MCAP, a truncated recording, Ctrl-C in a subprocess."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from fuzzygk.cli import main
from fuzzygk.viewer import figures
from fuzzygk.viewer.replay import parse_steps
from tests.hostile_cases import foreign_mcap

COMMANDS = ("explain", "analyze", "report", "replay")


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (relative name -> bytes)."""
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def run(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def argv_of(command: str, mcap: Path, out: Path) -> list:
    """The command on ``mcap``, its output (if any) under ``out``."""
    return {
        "explain": ["explain", mcap, "--step", "3"],
        "analyze": ["analyze", mcap],
        "report": ["report", mcap, "--out", out / "rep", "--dpi", "10"],
        "replay": ["replay", mcap, "--rrd", out / "r.rrd"],
    }[command]


# -- an interrupted report leaves the old one whole -------------------------------------
@pytest.fixture
def three(env1_mcap, tmp_path) -> list[Path]:
    """Three recordings (env1 under three names) in a folder of their own."""
    src = tmp_path / "in"
    src.mkdir()
    for name in ("a", "b", "c"):
        shutil.copy(env1_mcap, src / f"{name}.mcap")
    return sorted(src.glob("*.mcap"))


def _interrupt_on(monkeypatch, figure: str, call: int) -> list:
    """Make ``figure`` raise KeyboardInterrupt on its ``call``-th drawing (Ctrl-C)."""
    make, caption = figures.FIGURES[figure]
    calls = []

    def interrupted(rec):
        calls.append(rec.path)
        if len(calls) == call:
            raise KeyboardInterrupt
        return make(rec)

    monkeypatch.setitem(figures.FIGURES, figure, (interrupted, caption))
    return calls


def test_ctrl_c_during_a_report_of_several_leaves_the_old_report_whole(
    three, tmp_path, monkeypatch, capsys
):
    out = tmp_path / "out" / "rep"
    assert run(capsys, "report", *three, "--out", out, "--dpi", "10")[0] == 0
    (out / "notes.txt").write_text("mine")  # a user's file in the folder
    old, around = snapshot(out), sorted(os.listdir(out.parent))
    calls = _interrupt_on(monkeypatch, "speed", 2)
    code, _, err = run(capsys, "report", *three, "--out", out, "--dpi", "12")
    assert (code, err.strip()) == (130, "fuzzygk: interrupted")
    assert len(calls) == 2  # the first recording was redrawn (at 12 dpi) before the Ctrl-C
    assert snapshot(out) == old
    assert sorted(os.listdir(out.parent)) == around == ["rep"]  # no temporary folder left


def test_a_report_is_moved_into_an_existing_folder_whole_and_keeps_other_files(
    three, tmp_path, capsys
):
    out = tmp_path / "rep"
    assert run(capsys, "report", three[0], "--out", out, "--dpi", "10")[0] == 0
    (out / "notes.txt").write_text("mine")
    old = snapshot(out)
    assert run(capsys, "report", three[0], "--out", out, "--dpi", "12")[0] == 0
    new = snapshot(out)
    assert new.keys() == old.keys() and new["notes.txt"] == b"mine"
    assert new["path.png"] != old["path.png"]  # redrawn at 12 dpi
    assert sorted(os.listdir(tmp_path)) == ["in", "rep"]
    assert oct(out.stat().st_mode & 0o777) == oct(0o777 & ~_umask())  # as mkdir makes it


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_ctrl_c_during_a_first_report_leaves_no_folder(three, tmp_path, monkeypatch, capsys):
    _interrupt_on(monkeypatch, "rules", 1)
    out = tmp_path / "new" / "er" / "rep"  # its parents are made, and removed again
    code, _, _ = run(capsys, "report", three[0], "--out", out, "--dpi", "10")
    assert code == 130
    assert sorted(os.listdir(tmp_path)) == ["in"]


def test_an_error_while_drawing_leaves_the_old_report_and_no_temporary_folder(
    three, tmp_path, monkeypatch, capsys
):
    out = tmp_path / "rep"
    assert run(capsys, "report", *three[:2], "--out", out, "--dpi", "10")[0] == 0
    old = snapshot(out)

    def broken(rec):
        raise MemoryError

    monkeypatch.setitem(figures.FIGURES, "angle", (broken, "angle"))
    with pytest.raises(MemoryError):
        main(["report", *map(str, three[:2]), "--out", str(out), "--dpi", "12"])
    assert snapshot(out) == old
    assert sorted(os.listdir(tmp_path)) == ["in", "rep"]


def test_ctrl_c_while_analyze_writes_its_tables_leaves_the_old_tables(
    env1_mcap, tmp_path, monkeypatch, capsys
):
    import polars as pl

    out = tmp_path / "tables"
    assert run(capsys, "analyze", env1_mcap, "--out", out, "--threshold", "0.1")[0] == 0
    old = snapshot(out)
    write, calls = pl.DataFrame.write_parquet, []

    def interrupted(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return write(self, *args, **kwargs)

    monkeypatch.setattr(pl.DataFrame, "write_parquet", interrupted)
    code, _, err = run(capsys, "analyze", env1_mcap, "--out", out, "--threshold", "0.5")
    assert (code, err.strip()) == (130, "fuzzygk: interrupted")
    assert snapshot(out) == old  # the first two tables (other numbers) were not renamed in


# -- thresholds and counts ----------------------------------------------------------------
@pytest.mark.parametrize("value", ["2", "nan", "-1", "1.5", "inf", "-inf"])
@pytest.mark.parametrize("command", ["explain", "analyze", "report"])
def test_a_threshold_outside_0_1_is_a_usage_error(command, value, env1_mcap, tmp_path, capsys):
    argv = argv_of(command, env1_mcap, tmp_path)
    code, out, err = run(capsys, *argv, f"--threshold={value}")
    assert code == 2 and out == ""
    line = one_line(err)
    assert "--threshold" in line and "[0, 1]" in line
    assert not (tmp_path / "rep").exists()


@pytest.mark.parametrize("value", ["0", "1", "0.5"])
def test_thresholds_within_0_1_are_taken(value, env1_mcap, capsys):
    code, out, _ = run(capsys, "explain", env1_mcap, "--step", "3", "--threshold", value)
    assert code == 0 and "rules that fired" in out


def test_negative_rows_are_a_usage_error(env1_mcap, capsys):
    code, out, err = run(capsys, "analyze", env1_mcap, "--rows", "-1")
    assert (code, out) == (2, "")
    assert "--rows" in one_line(err) and "first -1" not in err
    code, out, _ = run(capsys, "analyze", env1_mcap, "--rows", "0")
    assert code == 0 and "first 0 shown" in out


# -- numbers past int64 -------------------------------------------------------------------
def test_a_step_past_int64_is_no_such_step(env1_mcap, capsys):
    code, out, err = run(capsys, "explain", env1_mcap, "--step", "9" * 23)
    assert (code, out) == (2, "")
    assert "--step" in one_line(err) and "the recording has steps 1 to" in err


def test_a_steps_end_past_int64_replays_to_the_last_step(env1_mcap, tmp_path, capsys):
    code, out, err = run(
        capsys, "replay", env1_mcap, "--rrd", tmp_path / "r.rrd", "--steps", "5:" + "9" * 23
    )
    assert code == 0 and "Traceback" not in err
    n = int(out.split("replayed ")[1].split()[0])
    assert f"(5:{n + 5})" in out and (tmp_path / "r.rrd").is_file()
    assert parse_steps("2:" + "9" * 30, range(1, 71)) == range(2, 71)
    with pytest.raises(Exception, match="selects no recorded step"):
        parse_steps("9" * 30 + ":", range(1, 71))


# -- another program's MCAP, and a truncated one --------------------------------------------
def _steps_only(path: Path) -> Path:
    """An MCAP with /planner/steps messages holding only ``step`` (no planner fields)."""
    from mcap.writer import Writer

    with open(path, "wb") as g:
        w = Writer(g)
        w.start()
        sid = w.register_schema("Step", "jsonschema", b'{"type":"object"}')
        cid = w.register_channel("/planner/steps", "json", sid)
        for i in range(3):
            w.add_message(cid, i, json.dumps({"step": i + 1, "speed": "fast"}).encode(), i)
        w.finish()
    return path


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("kind", ["foreign", "steps only"])
def test_another_programs_mcap_is_not_a_fuzzygk_recording(command, kind, tmp_path, capsys):
    mcap = tmp_path / "other.mcap"
    foreign_mcap(mcap) if kind == "foreign" else _steps_only(mcap)
    code, out, err = run(capsys, *argv_of(command, mcap, tmp_path))
    assert (code, out) == (2, "")
    line = one_line(err)
    assert "other.mcap" in line and "not a fuzzygk recording" in line
    if kind == "steps only":
        assert "no 'x'" in line and "'speed' is String, not number" in line
    assert sorted(os.listdir(tmp_path)) == ["other.mcap"]  # no report folder, no .rrd


@pytest.mark.parametrize("command", COMMANDS)
def test_a_folder_or_a_fifo_given_as_a_recording_is_named_as_such(command, tmp_path, capsys):
    folder, fifo = tmp_path / "runs", tmp_path / "pipe.mcap"
    folder.mkdir()
    os.mkfifo(fifo)
    for path, said in ((folder, "a folder, not a recording file"), (fifo, "a FIFO")):
        code, out, err = run(capsys, *argv_of(command, path, tmp_path))
        assert (code, out) == (2, "")
        line = one_line(err)
        assert str(path) in line and said in line and "no such" not in line


def _cut(src: Path, dst: Path, fraction: float) -> Path:
    data = src.read_bytes()
    dst.write_bytes(data[: int(len(data) * fraction)])
    return dst


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("fraction", [0.0005, 0.02])
def test_a_recording_truncated_before_its_steps_is_said_to_be_truncated(
    command, fraction, env1_mcap, tmp_path, capsys
):
    cut = _cut(env1_mcap, tmp_path / "cut.mcap", fraction)
    code, out, err = run(capsys, *argv_of(command, cut, tmp_path))
    assert (code, out) == (2, "")
    line = one_line(err)
    assert "cut.mcap" in line and "truncated or damaged" in line and "cut short" in line
    assert "not a fuzzygk recording" not in line
    assert sorted(os.listdir(tmp_path)) == ["cut.mcap"]


def test_the_steps_of_a_recording_cut_in_half_are_used_and_said(env1_mcap, tmp_path, capsys):
    cut = _cut(env1_mcap, tmp_path / "half.mcap", 0.5)
    code, out, err = run(capsys, "analyze", cut)
    assert code == 0 and "== runs" in out
    assert "half.mcap: damaged MCAP file" in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("  the ") and "steps read (1 to" in last and "are used" in last


# -- Ctrl-C in a real process ---------------------------------------------------------------
def _started(argv: list, cwd: Path, env=None) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, *argv],
        cwd=cwd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def test_ctrl_c_inside_a_polars_query_is_one_interrupt(env1_mcap, tmp_path):
    """Polars stops a query on SIGINT with a KeyboardInterrupt of its own while the signal
    stays pending for Python: with Python's own handler a second KeyboardInterrupt escaped
    the command line's ``except`` as a traceback, every time."""
    script = tmp_path / "loop.py"
    script.write_text(
        textwrap.dedent(
            f"""
            import io, sys
            import polars as pl
            from fuzzygk import cli
            from fuzzygk.viewer import stats

            DATA = b"\\n".join(b'{{"a": %d, "b": [1, 2, 3]}}' % i for i in range(300000))

            def forever(*args, **kwargs):
                print("ready", file=sys.stderr, flush=True)
                while True:
                    pl.read_ndjson(io.BytesIO(DATA))

            stats.tables_from_mcaps = forever
            sys.exit(cli.main(["analyze", {str(env1_mcap)!r}]))
            """
        )
    )
    for delay in (0.3, 0.8):
        p = _started([str(script)], tmp_path)
        assert p.stderr.readline().strip() == "ready"
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        err = p.communicate(timeout=60)[1]
        assert (p.returncode, err.strip()) == (130, "fuzzygk: interrupted"), err


def test_ctrl_c_inside_exec_of_a_string_exits_130_under_python_m(tmp_path):
    """CPython marks a KeyboardInterrupt raised inside ``exec`` of a string (a dataclass
    being made) as unhandled even when caught; ``python -m`` then ended by SIGINT (-2)."""
    pkg = tmp_path / "execint"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "__main__.py").write_text(
        textwrap.dedent(
            """
            import sys
            from fuzzygk import cli
            from fuzzygk.viewer import stats

            def dataclass_made_at_a_bad_time(*args, **kwargs):
                exec("import os, signal\\nos.kill(os.getpid(), signal.SIGINT)\\nx = [0] * 9")

            stats.tables_from_mcaps = dataclass_made_at_a_bad_time
            sys.exit(cli.main(["analyze", sys.argv[1]]))
            """
        )
    )
    p = _started(["-m", "execint", "x.mcap"], tmp_path)
    err = p.communicate(timeout=60)[1]
    assert (p.returncode, err.strip()) == (130, "fuzzygk: interrupted"), err


def test_ctrl_c_swallowed_by_a_ctypes_callback_still_interrupts(env1_mcap, tmp_path):
    """A KeyboardInterrupt raised inside a ctypes callback (llvmlite's, as numba loads a
    kernel) was printed as "Exception ignored" and dropped: the command ended 0."""
    script = tmp_path / "callback.py"
    script.write_text(
        textwrap.dedent(
            f"""
            import ctypes, os, signal, sys
            from fuzzygk import cli
            from fuzzygk.viewer import stats

            def notify():
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(1000):
                    pass

            tables = stats.tables_from_mcaps

            def load_a_kernel(*args, **kwargs):
                ctypes.CFUNCTYPE(None)(notify)()
                return tables(*args, **kwargs)

            stats.tables_from_mcaps = load_a_kernel
            sys.exit(cli.main(["analyze", {str(env1_mcap)!r}]))
            """
        )
    )
    p = _started([str(script)], tmp_path)
    err = p.communicate(timeout=60)[1]
    assert (p.returncode, err.strip()) == (130, "fuzzygk: interrupted"), err


@pytest.fixture(scope="module")
def twenty(env1_mcap, tmp_path_factory) -> list[Path]:
    folder = tmp_path_factory.mktemp("twenty")
    for i in range(20):
        shutil.copy(env1_mcap, folder / f"r{i:02d}.mcap")
    return sorted(folder.glob("*.mcap"))


def test_ctrl_c_during_analyze_of_twenty_recordings_exits_130(twenty):
    """SIGINT at a few moments (imports, reading, the Polars queries): exit 130 with one
    line each time, or done (exit 0) when the signal came after the tables were printed."""
    codes = []
    for delay in (0.4, 1.0, 1.8, 2.6):
        p = _started(["-m", "fuzzygk.cli", "analyze", *map(str, twenty)], twenty[0].parent)
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        err = p.communicate(timeout=120)[1]
        codes.append(p.returncode)
        if p.returncode != 0:
            assert (p.returncode, err.strip()) == (130, "fuzzygk: interrupted"), (delay, err)
    assert codes[0] == 130, codes  # 0.4 s is always within the run
