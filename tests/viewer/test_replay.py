"""fuzzygk.viewer.replay: an MCAP recording replayed into Rerun equals the live Rerun recording."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fuzzygk.cli import main
from fuzzygk.errors import InputError
from fuzzygk.recorder import TeeRecorder
from fuzzygk.recorders.mcap_reader import McapDamageWarning
from fuzzygk.recorders.mcap_recorder import McapRecorder
from fuzzygk.recorders.rerun_recorder import RerunRecorder, read_rrd
from fuzzygk.viewer.replay import parse_steps, replay
from tests.conftest import MAPS

ENV1 = MAPS / "env1.yaml"


def cut_mid_chunk(path: Path) -> bytes:
    """The file's bytes cut in the middle of its middle chunk (a plan stopped mid-write)."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    c = chunks[len(chunks) // 2]
    return path.read_bytes()[: c.chunk_start_offset + c.chunk_length // 2]


@pytest.fixture(scope="module")
def live(tmp_path_factory):
    """A real plan of env1 recorded live to MCAP and Rerun at once."""
    from fuzzygk.planner import plan  # only this fixture runs the planner

    d = tmp_path_factory.mktemp("live")
    mcap, rrd = d / "env1.mcap", d / "env1.rrd"
    with McapRecorder(mcap, timings=False, chunk_size=4096) as m, RerunRecorder(rrd) as r:
        res = plan(ENV1, recorder=TeeRecorder(m, r))
    assert res.success and res.steps > 20
    return mcap, rrd, res


@pytest.fixture(scope="module")
def replayed(live, tmp_path_factory):
    out = tmp_path_factory.mktemp("replay") / "replay.rrd"
    n = replay(live[0], out)
    assert n == live[2].steps
    return out


def test_replay_has_the_live_entities_and_values(live, replayed):
    a, b = read_rrd(live[1]), read_rrd(replayed)
    assert sorted(a) == sorted(b)
    for entity in ("/map/robot/position", "/plots/motion/speed", "/map/markers/kept"):
        assert entity in a
    for entity, cols in a.items():
        assert sorted(cols) == sorted(b[entity]), entity
        for col, values in cols.items():
            assert values == b[entity][col], (entity, col)
    steps = live[2].table.to_polars()["Step"].to_list()
    assert a["/map/robot/position"]["step"] == steps


def test_rerun_rrd_compare_finds_replay_equal_to_live(live, replayed):
    res = subprocess.run(
        [sys.executable, "-m", "rerun", "rrd", "compare", "--unordered", live[1], replayed],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr[-2000:]


def test_steps_range_replays_only_those_steps(live, tmp_path):
    out = tmp_path / "part.rrd"
    assert replay(live[0], out, steps=range(10, 20)) == 10
    part, full = read_rrd(out), read_rrd(live[1])
    assert part["/map/robot/position"]["step"] == list(range(10, 20))
    speed = full["/plots/motion/speed"]
    want = [v for s, v in zip(speed["step"], speed["Scalars:scalars"]) if 10 <= s < 20]
    assert part["/plots/motion/speed"]["Scalars:scalars"] == want
    # static stages are always there, identical
    assert part["/map/grid"] == full["/map/grid"]
    assert part["/map/guide"] == full["/map/guide"]


def test_cli_replay_steps(live, tmp_path, capsys):
    out = tmp_path / "cli.rrd"
    assert main(["replay", str(live[0]), "--rrd", str(out), "--steps", "5:"]) == 0
    steps = read_rrd(out)["/map/robot/position"]["step"]
    assert steps == list(range(5, live[2].steps + 1))
    assert "replayed" in capsys.readouterr().out


@pytest.mark.parametrize(
    "text, message",
    [
        ("10:5", "B must be greater than A"),
        ("7:7", "B must be greater than A"),
        ("0:4", "steps start at 1"),
        ("a:b", "whole step numbers"),
        ("12", "is not A:B"),
        (":", "give A, B or both"),
        ("500:600", "selects no recorded step (the recording has steps 1 to 70)"),
    ],
)
def test_bad_step_ranges_are_clear_errors(text, message):
    with pytest.raises(InputError, match="--steps") as err:
        parse_steps(text, range(1, 71))
    assert message in str(err.value)


def test_step_ranges_are_inclusive_exclusive():
    have = range(1, 71)
    assert parse_steps("3:4", have) == range(3, 4)
    assert parse_steps(":10", have) == range(1, 10)
    assert parse_steps("60:", have) == range(60, 71)
    assert parse_steps("65:100", have) == range(65, 71)  # B past the end: to the end
    assert parse_steps(None, have) is None


def test_without_display_the_cli_asks_for_rrd(live, monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["replay", str(live[0])]) == 2
    err = capsys.readouterr().err
    assert "no display" in err and "--rrd" in err


def test_truncated_recording_replays_its_complete_part(live, tmp_path):
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(cut_mid_chunk(live[0]))
    out = tmp_path / "cut.rrd"
    with pytest.warns(McapDamageWarning, match="cut short"):
        n = replay(cut, out)
    assert 0 < n < live[2].steps
    assert read_rrd(out)["/map/robot/position"]["step"] == list(range(1, n + 1))


def test_with_a_display_the_cli_opens_the_viewer_on_the_replay(live, monkeypatch, capsys):
    import subprocess as sp

    launched = []

    class FakePopen:
        def __init__(self, cmd, **kw):
            launched.append(cmd)

    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.setattr(sp, "Popen", FakePopen)
    assert main(["replay", str(live[0]), "--steps", "1:3"]) == 0
    (cmd,) = launched
    assert cmd[:3] == [sys.executable, "-m", "rerun"]
    assert read_rrd(cmd[3])["/map/robot/position"]["step"] == [1, 2]
    assert "into the Rerun viewer" in capsys.readouterr().out
