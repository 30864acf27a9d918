"""Random damage never gives a traceback: a mutated scenario YAML gets exit 0, 1
or 2; a real recording cut at every chunk boundary, or with bytes flipped, is either read
(what is there) or refused with a clear error (exit 2)."""

from __future__ import annotations

from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzygk import cli
from tests import test_hostile as hand_cases

#: The fixtures of the hand cases: a copy of the tiny scenario, a recording of its plan.
scen = hand_cases.scen
recording = hand_cases.recording

#: Values a user might put anywhere in a scenario file.
VALUES = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**6), 10**6)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=8,
)
SETTINGS = settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


def _exit_code(capsys, *argv) -> int:
    """The exit code of ``fuzzygk *argv``; argparse's usage errors are 2 too."""
    try:
        code = cli.main([str(a) for a in argv])
    except SystemExit as stop:
        code = stop.code
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code


def _mutated(doc: dict, data) -> dict:
    doc = dict(doc)
    robot = dict(doc.get("robot") or {})
    for _ in range(data.draw(st.integers(1, 3))):
        where = data.draw(st.sampled_from(["top", "robot", "drop", "add"]))
        if where == "top":
            doc[data.draw(st.sampled_from(sorted(doc)))] = data.draw(VALUES)
        elif where == "robot":
            key = data.draw(st.sampled_from(sorted(robot) + ["turn_in_place", "min_speed"]))
            robot[key] = data.draw(VALUES)
            doc["robot"] = robot
        elif where == "drop":
            doc.pop(data.draw(st.sampled_from(sorted(doc))), None)
        else:
            doc[data.draw(st.text(max_size=8))] = data.draw(VALUES)
    return doc


@SETTINGS
@given(data=st.data())
def test_mutated_scenario_yaml_never_crashes(scen, tiny_yaml, data, capsys):
    doc = yaml.safe_load(tiny_yaml.read_text())  # the original: scen holds the last example
    mutated = _mutated(doc, data)
    scen.write_text(yaml.safe_dump(mutated, allow_unicode=True), encoding="utf-8")
    assert _exit_code(capsys, "guide", scen) in (0, 1, 2)


@SETTINGS
@given(cut=st.integers(0, 400), junk=st.binary(max_size=40))
def test_mangled_scenario_text_never_crashes(scen, tiny_yaml, cut, junk, capsys):
    text = tiny_yaml.read_bytes()
    cut = min(cut, len(text))
    scen.write_bytes(text[:cut] + junk + text[cut:])
    assert _exit_code(capsys, "guide", scen) in (0, 1, 2)


# -- recordings -------------------------------------------------------------------------------
def _chunk_boundaries(path: Path) -> list[int]:
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    ends = {c.chunk_start_offset for c in chunks} | {
        c.chunk_start_offset + c.chunk_length for c in chunks
    }
    return sorted(ends | {0, 8, path.stat().st_size - 1})


def _read_or_refuse(path: Path, capsys) -> None:
    """``analyze`` and ``explain`` read the file or refuse it clearly (exit 0 or 2)."""
    assert _exit_code(capsys, "analyze", path, "--rows", "0") in (0, 2)
    assert _exit_code(capsys, "explain", path, "--step", "1", "--json") in (0, 2)


def _records_or_refusal(path: Path) -> int:
    """The steps rebuilt from ``path`` by the readers the commands share, or -1 when they
    refuse it with an InputError (anything else fails the test)."""
    from fuzzygk.errors import InputError
    from fuzzygk.viewer._recording import all_records, open_recording

    try:
        rec = open_recording(path, on_damage="ignore", steps_required=True)
    except InputError:
        return -1
    return sum(r.kind == "step" for r in all_records(rec))


def test_recording_cut_at_every_chunk_boundary(recording, tmp_path, capsys):
    data = recording.read_bytes()
    bounds = _chunk_boundaries(recording)
    assert len(bounds) > 10
    steps = []
    for n in bounds:
        cut = tmp_path / f"cut{n}.mcap"
        cut.write_bytes(data[:n])
        steps.append(_records_or_refusal(cut))
    # a cut keeps every complete chunk: the steps read only grow with the length kept
    read = [k for k in steps if k >= 0]
    assert read == sorted(read) and len(read) > len(bounds) // 2 and read[-1] > 0
    for n in bounds[::6]:  # and the commands agree (exit 0 or 2, never a traceback)
        _read_or_refuse(tmp_path / f"cut{n}.mcap", capsys)


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    flips=st.lists(
        st.tuples(st.floats(0, 1, exclude_max=True), st.integers(1, 255)), min_size=1, max_size=6
    )
)
def test_recording_with_flipped_bytes(recording, tmp_path, flips, capsys):
    data = bytearray(recording.read_bytes())
    for where, xor in flips:
        data[int(where * len(data))] ^= xor
    bad = tmp_path / "flipped.mcap"
    bad.write_bytes(bytes(data))
    _read_or_refuse(bad, capsys)
