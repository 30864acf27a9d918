"""Hostile but ordinary use: every mistake gets a clear answer and the documented
exit code, and nothing a user has is lost.

Each test runs the real command (:func:`fuzzygk.cli.main`, in this process) on real files in
``tmp_path`` and checks the exit code, the message and the files before and after.
"""

from __future__ import annotations

import json
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from fuzzygk import cli, exitcodes
from fuzzygk.cli import guide as guide_cli
from fuzzygk.errors import InputError, OutputError
from tests import hostile_cases as HOSTILE_CASES
from tests.conftest import MAPS, REPO

COMMANDS = ("guide", "plan", "bench", "tune", "replay", "analyze", "report", "explain", "rules")


def run(capsys, *argv) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``fuzzygk *argv``."""
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def strict_json(text: str):
    """``text`` parsed by a strict RFC 8259 parser (NaN and Infinity refused)."""

    def refuse(constant):
        raise ValueError(f"not JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (relative name -> bytes)."""
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


@pytest.fixture
def scen(tiny_yaml, tmp_path) -> Path:
    """A copy of the tiny scenario (YAML and PNG) the test may try to destroy."""
    for f in tiny_yaml.parent.iterdir():
        shutil.copy(f, tmp_path / f.name)
    return tmp_path / "tiny.yaml"


@pytest.fixture(scope="module")
def recording(tiny_yaml, tmp_path_factory) -> Path:
    """A real recording of the tiny plan (small chunks: many chunk boundaries)."""
    from fuzzygk.planner import plan
    from fuzzygk.recorders.mcap_recorder import McapRecorder

    path = tmp_path_factory.mktemp("rec") / "tiny.mcap"
    with McapRecorder(path, timings=False, chunk_size=2048) as rec:
        assert plan(tiny_yaml, recorder=rec).success
    return path


# -- the exit-code table -----------------------------------------------------------------------
def test_one_exit_code_table():
    assert dict(exitcodes.EXIT_CODES).keys() == {0, 1, 2, 3, 130}
    assert (exitcodes.DONE, exitcodes.NOT_DONE, exitcodes.USAGE) == (0, 1, 2)
    assert (exitcodes.OUTPUT, exitcodes.INTERRUPTED) == (3, 130)


@pytest.mark.parametrize("command", [None, *COMMANDS])
def test_every_help_ends_with_the_exit_codes(command, capsys):
    argv = ["--help"] if command is None else [command, "--help"]
    with pytest.raises(SystemExit) as stop:
        cli.main(argv)
    assert stop.value.code == 0
    out = capsys.readouterr().out
    assert exitcodes.EPILOG in out
    for code, meaning in exitcodes.EXIT_CODES.items():
        assert re.search(rf"^  {code}\s+{re.escape(meaning)}$", out, re.M), (code, out[-600:])


def test_readme_has_the_same_table():
    text = (REPO / "README.md").read_text(encoding="utf-8")
    section = text.split("## Exit codes", 1)[1].split("\n## ", 1)[0]
    for code, meaning in exitcodes.EXIT_CODES.items():
        assert f"| {code} | {meaning} |" in section


def test_errors_map_to_their_codes(monkeypatch, capsys):
    def raising(exc):
        def cmd(args):
            raise exc

        return cmd

    cases = {
        InputError("bad", field="--x"): 2,
        OutputError("out.mcap", "permission denied", option="--mcap"): 3,
        KeyboardInterrupt(): 130,
    }
    for exc, code in cases.items():
        monkeypatch.setattr(guide_cli, "run", raising(exc))
        got, out, err = run(capsys, "guide", MAPS / "env1.yaml")
        assert got == code, exc
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def _raised_on_ctrl_c(error: Exception):
    """A command whose Ctrl-C surfaces as ``error`` (its context the KeyboardInterrupt)."""

    def cmd(args):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise error  # noqa: B904

    return cmd


@pytest.mark.parametrize(
    "error",
    [
        SystemError("<built-in function x> returned a result with an exception set"),
        RuntimeError("no compiled object yet for <Library 'rrt_kernel'>"),
    ],
    ids=["in-kernel", "compiling"],
)
def test_ctrl_c_inside_a_kernel_is_an_interrupt(error, monkeypatch, capsys):
    """Ctrl-C in a numba kernel surfaces as a SystemError (or, while it compiles, a
    RuntimeError) whose context is the KeyboardInterrupt: it is an interrupt (130), not a
    crash."""
    monkeypatch.setattr(guide_cli, "run", _raised_on_ctrl_c(error))
    assert run(capsys, "guide", MAPS / "env1.yaml")[::2] == (130, "fuzzygk: interrupted\n")


def test_ctrl_c_under_a_long_chain_of_errors_is_an_interrupt(monkeypatch, capsys):
    """A kernel returning many arrays, stopped by Ctrl-C, nests one SystemError per array
    (23 deep in the guide search): the whole chain is searched for the KeyboardInterrupt."""

    def cmd(args):
        def nest(depth):
            if depth == 0:
                raise KeyboardInterrupt
            try:
                nest(depth - 1)
            except BaseException:
                raise SystemError(f"returned a result with an exception set ({depth})")  # noqa: B904

        nest(40)

    monkeypatch.setattr(guide_cli, "run", cmd)
    assert run(capsys, "guide", MAPS / "env1.yaml")[::2] == (130, "fuzzygk: interrupted\n")


@pytest.mark.parametrize("delay", [1.0, 1.5, 2.0, 4.0])
def test_ctrl_c_during_a_plan_exits_130_under_python_m(tmp_path, delay):
    """``python -m fuzzygk.cli plan``, Ctrl-C while it imports, loads its kernels or steps:
    exit 130 and one line. Not exit 0 with a traceback (a KeyboardInterrupt that llvmlite's
    ctypes callback swallowed while numba loaded a kernel: the plan went on to its end), nor
    death by SIGINT (CPython's choice after a KeyboardInterrupt raised in exec'd code)."""
    import signal
    import subprocess
    import sys
    import time

    np.save(tmp_path / "free.npy", np.zeros((40, 40), np.uint8))
    slow = ["free.npy", "--start", "5", "5", "--goal", "35", "35", "--length", "2", "--width"]
    slow += ["2", "--max-speed", "0.01", "--max-acceleration", "0.01", "--rows", "0"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "fuzzygk.cli", "plan", *slow, "--mcap", "r.mcap"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, (proc.returncode, err[-800:])
    assert err.splitlines()[-1] == "fuzzygk: interrupted" and "Traceback" not in err


def test_a_system_error_without_ctrl_c_is_a_bug(monkeypatch):
    def other(args):
        raise SystemError("a real bug")

    monkeypatch.setattr(guide_cli, "run", other)
    with pytest.raises(SystemError, match="a real bug"):
        cli.main(["guide", str(MAPS / "env1.yaml")])


# -- no input is ever an output (case 1) ---------------------------------------------------------
@pytest.mark.parametrize(
    ("option", "target"),
    [
        ("--mcap", "tiny.mcap"),
        ("--rrd", "tiny.rrd"),
        ("--table", "tiny.csv"),
        ("--plot", "tiny.png"),
        ("--mcap", "link.mcap"),
        ("--mcap", "hard.mcap"),
    ],
)
def test_plan_never_overwrites_its_inputs(scen, option, target, capsys):
    """Each output names an input under a suffix the option takes: the scenario through a
    symlink (tiny.mcap, tiny.rrd), a symlink to a symlink (link.mcap), a hard link
    (hard.mcap), the map image itself (--plot) and through a symlink (tiny.csv)."""
    folder = scen.parent
    (folder / "link.yaml").symlink_to(scen)
    (folder / "link.mcap").symlink_to(folder / "link.yaml")
    os.link(scen, folder / "hard.mcap")
    (folder / "tiny.mcap").symlink_to(scen)
    (folder / "tiny.rrd").symlink_to(scen)
    (folder / "tiny.csv").symlink_to(folder / "tiny.png")
    before = snapshot(folder)
    code, out, err = run(capsys, "plan", scen, option, folder / target)
    assert code == 2, err
    assert "would destroy the input" in err and "Traceback" not in err
    assert snapshot(folder) == before


@pytest.mark.parametrize(("option", "target"), [("--mcap", "tiny.yaml"), ("--rrd", "tiny.png")])
def test_an_input_under_another_suffix_is_refused_by_its_suffix(scen, option, target, capsys):
    before = snapshot(scen.parent)
    code, _, err = run(capsys, "plan", scen, option, scen.parent / target)
    assert code == 2 and "unknown suffix" in err and "Traceback" not in err
    assert snapshot(scen.parent) == before


def test_rule_base_and_two_outputs_clash(scen, capsys):
    from fuzzygk.fuzzy import default_rulebase_path

    rb = scen.parent / "rules.toml"
    shutil.copy(default_rulebase_path(), rb)
    before = snapshot(scen.parent)
    assert run(capsys, "plan", scen, "--rule-base", rb, "--plot", rb.with_suffix(".png"))[0] == 0
    (scen.parent / "rules.mcap").symlink_to(rb)
    code, _, err = run(
        capsys, "plan", scen, "--rule-base", rb, "--mcap", scen.parent / "rules.mcap"
    )
    assert code == 2 and "the rule base" in err
    both = scen.parent / "a.mcap"
    (scen.parent / "a.rrd").symlink_to(both)
    code, _, err = run(capsys, "plan", scen, "--mcap", both, "--rrd", scen.parent / "a.rrd")
    assert code == 2 and "also the output of --mcap" in err
    after = snapshot(scen.parent)
    assert {k: v for k, v in after.items() if k in before} == before


def test_replay_and_report_never_overwrite_the_recording(recording, tmp_path, capsys):
    rec = tmp_path / "run.mcap"
    shutil.copy(recording, rec)
    data = rec.read_bytes()
    assert run(capsys, "replay", rec, "--rrd", rec)[0] == 2
    assert run(capsys, "explain", rec, "--step", "2", "--plot", tmp_path / "RUN.MCAP")[0] == 2
    assert run(capsys, "analyze", rec, "--out", tmp_path / "x.txt")[0] == 2
    assert rec.read_bytes() == data


# -- a failing or interrupted run loses nothing (cases 2 and 3) ----------------------------------
def test_a_failing_output_leaves_an_existing_recording(scen, recording, tmp_path, capsys):
    keep = tmp_path / "keep.mcap"
    shutil.copy(recording, keep)
    data = keep.read_bytes()
    (tmp_path / "afile").write_text("x")
    code, out, err = run(capsys, "plan", scen, "--mcap", keep, "--rrd", tmp_path / "afile/y.rrd")
    assert code == 3, err
    assert err.strip().splitlines() == [
        f"fuzzygk: error: cannot write --rrd {tmp_path}/afile/y.rrd: {tmp_path}/afile is a "
        "file, not a folder"
    ]
    assert keep.read_bytes() == data
    assert not list(tmp_path.glob("*.partial")) and out == ""


def test_missing_folders_are_created_for_every_output(scen, tmp_path, capsys):
    outs = {
        "--mcap": "a/x.mcap",
        "--rrd": "b/x.rrd",
        "--table": "c/x.parquet",
        "--plot": "d/x.svg",
    }
    argv = [a for opt, rel in outs.items() for a in (opt, tmp_path / "new" / rel)]
    code, _, err = run(capsys, "plan", scen, "--rows", "0", *argv)
    assert code == 0, err
    for rel in outs.values():
        assert (tmp_path / "new" / rel).stat().st_size > 0
    assert not [
        p for p in (tmp_path / "new").rglob("*") if ".tmp" in p.name or ".partial" in p.name
    ]


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "{scen}", "--table", "{tmp}"],
        ["plan", "{scen}", "--mcap", "/proc/fuzzygk-x.mcap"],
        ["plan", "{scen}", "--plot", "{tmp}/afile/p.png"],
        ["report", "{rec}", "--out", "{tmp}/afile"],
        ["analyze", "{rec}", "--out", "{tmp}/afile/an.csv"],
        ["replay", "{rec}", "--rrd", "{tmp}"],
        ["bench", "{scen}", "--planners", "astar", "--no-progress", "--out", "{tmp}/afile/b.csv"],
    ],
)
def test_output_problems_are_one_line_exit_3(argv, scen, recording, tmp_path, capsys):
    (tmp_path / "afile").write_text("x")
    before = snapshot(tmp_path)
    fill = {"scen": scen, "tmp": tmp_path, "rec": recording}
    code, out, err = run(capsys, *[a.format(**fill) for a in argv])
    assert code == 3, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("fuzzygk: error: cannot write")
    assert snapshot(tmp_path) == before and out == ""


def test_interrupted_plan_keeps_the_recording_as_partial(
    scen, recording, tmp_path, monkeypatch, capsys
):
    """Ctrl-C at step 5: exit 130, ``keep.mcap`` unchanged, the steps recorded so far in
    ``keep.mcap.partial`` (a finished, readable MCAP), and the message names it."""
    import fuzzygk.planner as planner
    from fuzzygk.recorders.mcap_reader import read_recording

    real_plan = planner.plan

    class Interrupting:
        def __init__(self, inner):
            self.inner, self.steps = inner, 0

        def record(self, r):
            self.inner.record(r)
            self.steps += r.kind == "step"
            if self.steps == 5:
                raise KeyboardInterrupt

    monkeypatch.setattr(
        planner,
        "plan",
        lambda scn, recorder, **kw: real_plan(scn, recorder=Interrupting(recorder), **kw),
    )
    keep = tmp_path / "keep.mcap"
    shutil.copy(recording, keep)
    data = keep.read_bytes()
    code, out, err = run(capsys, "plan", scen, "--mcap", keep)
    assert code == 130
    partial = tmp_path / "keep.mcap.partial"
    assert err.splitlines() == [
        f"fuzzygk plan: the recording so far is kept in {partial} ({keep} is left as it was)",
        "fuzzygk: interrupted",
    ]
    assert keep.read_bytes() == data
    rec = read_recording(partial)
    assert rec.report.ok and rec.report.interrupted
    assert rec.topic("/planner/steps")["step"].to_list() == [1, 2, 3, 4, 5]


def test_bench_checks_its_outputs_before_running(scen, tmp_path, monkeypatch, capsys):
    import fuzzygk.comparison.harness as harness

    def never(*a, **k):
        raise AssertionError("bench ran before checking its outputs")

    monkeypatch.setattr(harness, "compare", never)
    for out, code in (("b.xlsx", 2), ("afile/b.parquet", 3), (str(scen), 2)):
        (tmp_path / "afile").write_text("x")
        argv = ["bench", scen, "--planners", "astar", "--no-progress", "--out", tmp_path / out]
        assert run(capsys, *argv)[0] == code, out


# -- reading commands on recordings with nothing usable (cases 4, 5, 6, 13) ---------------------
@pytest.fixture
def unusable(recording, tmp_path) -> dict[str, tuple[Path, str]]:
    """name -> (file, what the message says)."""
    hc = HOSTILE_CASES
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    return {
        "foreign": (
            hc.foreign_mcap(tmp_path / "foreign.mcap"),
            "not a fuzzygk recording",
        ),
        "nostep": (
            hc.rewrite_steps(recording, tmp_path / "nostep.mcap", hc.drop_step),
            "no whole-number 'step'",
        ),
        "badjson": (
            hc.rewrite_steps(recording, tmp_path / "bad.mcap", lambda d: b"{not json"),
            "cannot decode JSON",
        ),
        "empty": (empty, "empty file (0 bytes)"),
    }


@pytest.mark.parametrize("kind", ["foreign", "nostep", "badjson", "empty"])
@pytest.mark.parametrize("command", ["report", "replay", "analyze", "explain"])
def test_reading_commands_refuse_unusable_recordings(kind, command, unusable, tmp_path, capsys):
    path, says = unusable[kind]
    extra = {
        "report": ["--out", tmp_path / "rep"],
        "replay": ["--rrd", tmp_path / "out.rrd"],
        "analyze": ["--out", tmp_path / "an"],
        "explain": ["--step", "1", "--plot", tmp_path / "e.png"],
    }[command]
    before = snapshot(tmp_path)
    code, out, err = run(capsys, command, path, *extra)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert lines[-1].startswith(f"fuzzygk: error: {path}") and says in lines[-1], err
    assert "Traceback" not in err and "replayed" not in out
    assert snapshot(tmp_path) == before  # no partial outputs


def test_read_topics_keeps_fields_of_a_schema_without_properties(tmp_path):
    from mcap.writer import Writer

    from fuzzygk.recorders.mcap_reader import read_topics

    path = tmp_path / "noprops.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        sid = w.register_schema("planner.Step", "jsonschema", b'{"type": "object"}')
        cid = w.register_channel("/planner/steps", "json", sid)
        for i in range(3):
            w.add_message(cid, i, json.dumps({"step": i + 1, "x": 0.5 * i}).encode(), i)
        w.finish()
    df = read_topics(path)["/planner/steps"]
    assert df["step"].to_list() == [1, 2, 3] and df["x"].to_list() == [0.0, 0.5, 1.0]


# -- strict JSON (case 8) -------------------------------------------------------------------------
def _wall(tmp_path) -> list:
    grid = np.zeros((40, 40), np.uint8)
    grid[:, 20] = 1  # the goal is behind a wall
    np.save(tmp_path / "wall.npy", grid)
    return [tmp_path / "wall.npy", "--start", "5", "20", "--goal", "35", "20", "--length", "2",
            "--width", "2", "--max-speed", "1", "--max-acceleration", "1", "--json"]  # fmt: skip


@pytest.mark.parametrize("command", ["guide", "plan"])
def test_unreachable_goal_is_strict_json(command, tmp_path, capsys):
    code, out, _ = run(capsys, command, *_wall(tmp_path))
    assert code == 1
    doc = strict_json(out)
    key = "cost" if command == "guide" else "guide_cost"
    assert doc[key] is None and "not reachable from the start" in doc[f"{key}_reason"]


def test_reactive_plan_is_strict_json(scen, capsys):
    code, out, _ = run(capsys, "plan", scen, "--reactive", "--json")
    doc = strict_json(out)
    assert doc["guide_cost"] is None and "reactive" in doc["guide_cost_reason"]
    assert doc["steps"] == len(doc["table"]) > 0


def test_explain_json_is_strict(recording, capsys):
    code, out, _ = run(capsys, "explain", recording, "--step", "3", "--json")
    assert code == 0 and strict_json(out)["step"] == 3


# -- formats by suffix (case 10) ------------------------------------------------------------------
def test_table_format_by_suffix_any_case(scen, tmp_path, capsys):
    for name, magic in (("t.PARQUET", b"PAR1"), ("t.Csv", b"Step")):
        assert run(capsys, "plan", scen, "--rows", "0", "--table", tmp_path / name)[0] == 0
        assert (tmp_path / name).read_bytes()[:4] == magic
    for bad in ("t.xlsx", "t", "t.parquet.gz"):
        code, _, err = run(capsys, "plan", scen, "--table", tmp_path / bad)
        assert code == 2 and "unknown suffix" in err
        assert not (tmp_path / bad).exists()


def test_bench_out_format_by_suffix(scen, tmp_path, capsys):
    import polars as pl

    argv = ["bench", scen, "--planners", "astar", "--no-progress"]
    assert run(capsys, *argv, "--out", tmp_path / "b.CSV")[0] == 0
    assert pl.read_csv(tmp_path / "b.CSV")["planner"].to_list() == ["astar"]
    assert run(capsys, *argv, "--out", tmp_path / "b.parquet")[0] == 0
    assert pl.read_parquet(tmp_path / "b.parquet")["planner"].to_list() == ["astar"]


def test_analyze_out_by_suffix(recording, tmp_path, capsys):
    assert run(capsys, "analyze", recording, "--out", tmp_path / "an.txt")[0] == 2
    assert not (tmp_path / "an.txt").exists()
    assert run(capsys, "analyze", recording, "--rows", "0", "--out", tmp_path / "A.CSV")[0] == 0
    assert (tmp_path / "A_rules.csv").is_file()


# -- validation and bounds (cases 9, 11, 12, 13) ----------------------------------------------
@pytest.mark.parametrize(
    ("argv", "says"),
    [
        (["--max-steps", "0"], "'--max-steps'"),
        (["--max-steps", "-1"], "'--max-steps'"),
        (["--max-rotation", "360"], "max rotation 360 degrees must be in (0, 180]"),
        (["--max-rotation", "0"], "'--max-rotation'"),
        (["--max-cells", "100"], "over the limit of 100 cells"),
    ],
)
def test_bad_flag_values_are_usage_errors(argv, says, scen, capsys):
    code, _, err = run(capsys, "plan", scen, *argv)
    assert code == 2 and says in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize(
    ("argv", "says"),
    [
        (["--dpi", "0"], "'--dpi'"),
        (["--dpi", "3000"], "[10, 600]"),
        (["--threshold", "nan"], "'--threshold'"),
    ],
)
def test_report_flags_checked_before_any_figure(argv, says, recording, tmp_path, capsys):
    code, _, err = run(capsys, "report", recording, "--out", tmp_path / "rep", *argv)
    assert code == 2 and says in err
    assert not (tmp_path / "rep").exists()


def test_yaml_alias_bomb_is_refused_quickly(scen, capsys):
    levels = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    levels += [
        f"{c}: &{c} [" + ",".join([f"*{p}"] * 9) + "]" for p, c in zip("abcdefgh", "bcdefghi")
    ]
    text = scen.read_text().replace("name: tiny", "name: {" + ", ".join(levels) + "}")
    assert text != scen.read_text()
    scen.write_text(text)
    code, _, err = run(capsys, "plan", scen)
    assert code == 2 and "YAML aliases" in err and len(err) < 400


def _png_header(path: Path, w: int, h: int) -> Path:
    """A PNG that claims ``w x h`` pixels (its header only)."""
    import struct
    import zlib

    def chunk(kind, data):
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IEND", b""))
    return path


@pytest.mark.parametrize(
    ("w", "says"),
    [(9000, "over the limit of 64,000,000"), (20000, "400,000,000 cells is over the limit")],
)
def test_huge_images_are_refused_before_decoding(scen, w, says, capsys):
    _png_header(scen.parent / "tiny.png", w, w)
    code, _, err = run(capsys, "plan", scen)
    assert code == 2 and says in err and "Traceback" not in err


def test_bench_scale_and_scen_checked(movingai, tmp_path, capsys):
    mp = movingai / "arena2.map"
    with pytest.raises(SystemExit) as stop:  # argparse's own usage error
        cli.main(["bench", "--movingai", str(mp), "--scale", "100000"])
    assert stop.value.code == 2 and "--scale" in capsys.readouterr().err
    argv = ["bench", "--movingai", mp, "--scen", movingai / "den312d.scen", "--planners", "astar"]
    code, _, err = run(capsys, *argv, "--no-progress")
    assert code == 2 and "den312d.scen" in err and "belongs to another map" in err
    argv = ["bench", "--movingai", mp, "--robot-length", "40", "--robot-width", "40"]
    code, out, err = run(capsys, *argv, "--planners", "astar", "--no-progress", "--count", "1")
    assert code == 2 and "no usable scenario" in err and "0 scenarios" in out


def test_missing_movingai_map_names_the_map(tmp_path, capsys):
    code, _, err = run(
        capsys, "bench", "--movingai", tmp_path / "missing.map", "--planners", "astar"
    )
    assert code == 2 and "missing.map" in err and ".scen" not in err


def test_low_occupied_thresh_is_blamed_on_itself(scen, capsys):
    scen.write_text(scen.read_text() + "occupied_thresh: 0.1\n")
    code, _, err = run(capsys, "plan", scen)
    assert code == 2 and "field 'occupied_thresh'" in err


def test_a_slow_robot_moving_at_full_speed_does_not_stall(tmp_path, capsys):
    np.save(tmp_path / "free.npy", np.zeros((30, 30), np.uint8))
    argv = [tmp_path / "free.npy", "--start", "5", "5", "--goal", "25", "25", "--length", "2"]
    argv += ["--width", "2", "--max-speed", "0.05", "--max-acceleration", "0.05", "--json"]
    code, out, err = run(capsys, "plan", *argv)
    doc = strict_json(out)
    assert code == 0 and doc["success"], doc["reason"]


# -- the Python API checks at construction (case 11) -------------------------------------------
def test_planner_params_take_numpy_scalars_and_refuse_the_rest():
    from fuzzygk.params import PlannerParams

    p = PlannerParams(
        max_steps=np.int64(50), sensor_range=np.float32(5.0), use_guide=np.bool_(True)
    )
    assert (p.max_steps, p.sensor_range) == (50, 5.0) and type(p.max_steps) is int
    for field, value in [
        ("sensor_range", float("nan")),
        ("max_steps", "10"),
        ("max_steps", 0),
        ("stall_progress", float("inf")),
        ("lookahead", "far"),
        ("use_guide", "yes"),
    ]:
        with pytest.raises(InputError) as err:
            PlannerParams(**{field: value})
        assert err.value.field == field


def test_robot_takes_numpy_scalars_and_refuses_strings():
    from fuzzygk.robot import Robot

    r = Robot(length=np.int64(10), width=np.float32(4), max_speed=np.float64(2))
    assert (r.length, r.width, r.max_speed) == (10, 4.0, 2.0) and type(r.length) is int
    with pytest.raises(InputError, match="robot length = '10' must be a finite number") as err:
        Robot(length="10")
    assert err.value.field == "length"
    with pytest.raises(InputError, match="must be a finite number"):
        Robot(max_speed=float("nan"))


def test_stall_progress_is_relative_to_the_robot_speed():
    from fuzzygk.params import STALL_SHARE, PlannerParams
    from fuzzygk.robot import Robot

    p = PlannerParams()
    slow = p.resolved(Robot(max_speed=0.01, max_acceleration=0.01), 100.0, 100.0)
    assert slow.stall_progress == pytest.approx(STALL_SHARE * p.stall_steps * 0.01)
    for v in (1.0, 4.0, 10.0):  # every shipped and MovingAI robot: unchanged
        assert p.resolved(Robot(max_speed=v), 100.0, 100.0).stall_progress == p.stall_progress


def test_large_maps_are_drawn_from_blocks_of_cells():
    """Plotting an 8000 x 8000 map costs bytes per block, not per cell: a grid larger than
    MAX_DRAWN_SIDE is drawn from k x k blocks, obstacle when any of the block is."""
    from fuzzygk.viewer.plotting import drawn_grid

    g = np.zeros((5, 7), np.uint8)
    g[0, 6] = g[4, 0] = 1
    same, k = drawn_grid(g, max_side=7)
    assert same is g and k == 1
    img, k = drawn_grid(g, max_side=3)
    assert k == 3 and img.tolist() == [[0, 0, 1], [1, 0, 0]]
    img, k = drawn_grid(np.zeros((9000, 10), np.uint8))
    assert k == 3 and img.shape == (3000, 4)


def test_a_full_disk_is_one_line_exit_3_and_keeps_the_old_file(
    scen, recording, tmp_path, monkeypatch, capsys
):
    """The disk fills during the plan: exit 3 with one line naming the file; the existing
    recording is left as it was."""
    import errno
    import io

    import fuzzygk.recorders.mcap_recorder as mr

    class Full(io.FileIO):
        def write(self, b):
            if self.tell() + len(b) > 20_000:
                raise OSError(errno.ENOSPC, "No space left on device")
            return super().write(b)

    monkeypatch.setattr(mr, "open", lambda path, mode: Full(path, mode), raising=False)
    keep = tmp_path / "keep.mcap"
    shutil.copy(recording, keep)
    data = keep.read_bytes()
    code, out, err = run(capsys, "plan", scen, "--mcap", keep)
    assert code == 3, err
    assert (
        err.splitlines()[-1] == f"fuzzygk: error: cannot write --mcap {keep}: no space left on "
        f"the device; the recording so far stays in {keep}.partial"
    )
    assert "Traceback" not in err and keep.read_bytes() == data


@pytest.mark.parametrize("command", ["plan", "plan-failed", "guide", "explain", "report"])
def test_commands_close_the_figures_they_draw(command, scen, recording, tmp_path, capsys):
    """In one process (the Python API, a notebook, this suite) a command leaves no figure
    open, a failed plan's included: pyplot keeps every figure until it is closed."""
    import matplotlib.pyplot as plt

    plt.close("all")
    argv = {
        "plan": ["plan", scen, "--rows", "0", "--plot", tmp_path / "p.png"],
        "plan-failed": ["plan", scen, "--max-steps", "2", "--plot", tmp_path / "f.png"],
        "guide": ["guide", scen, "--plot", tmp_path / "g.png"],
        "explain": ["explain", recording, "--step", "3", "--plot", tmp_path / "e.png"],
        "report": ["report", recording, "--out", tmp_path / "rep", "--dpi", "30"],
    }[command]
    code = run(capsys, *argv)[0]
    assert code == (1 if command == "plan-failed" else 0)
    assert plt.get_fignums() == []


def test_a_ctrl_c_after_the_work_keeps_the_exit_code(tmp_path):
    """The program (``console``, behind ``python -m fuzzygk.cli`` and the console script)
    ignores a Ctrl-C that comes once the exit code is known: without that it ended the
    process by SIGINT with no word, though the work was done."""
    import subprocess
    import sys

    script = (
        "import os, signal, sys\n"
        "import fuzzygk.cli as cli\n"
        "cli.main = lambda argv=None: 3\n"
        "code = cli.console()\n"
        "os.kill(os.getpid(), signal.SIGINT)\n"
        "sys.exit(code)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert (done.returncode, done.stderr) == (3, "")
    entry = (REPO / "pyproject.toml").read_text(encoding="utf-8")
    assert 'fuzzygk = "fuzzygk.cli:console"' in entry
    assert "console()" in (REPO / "cli" / "__main__.py").read_text(encoding="utf-8")
