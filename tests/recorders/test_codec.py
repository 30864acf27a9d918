"""fuzzygk.recorders.codec: decode(encode(r)) == r for every record kind, through real MCAP files.

Records are drawn by hypothesis: arrays of random shapes, NaN wherever the schema allows
``null``, unicode strings and names, nested JSON objects. Each is written with
McapRecorder, read back with read_recording and rebuilt by its codec; "equal" is
:func:`tests.same.same_value` (shapes, dtypes, floats bit for bit, NaN equal to NaN).
Every message the codecs write also validates against its channel's JSON Schema.
"""

from __future__ import annotations

import dataclasses
import json

import hypothesis.extra.numpy as hnp
import jsonschema
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygk.recorders import codec
from fuzzygk.recorders._json import dumps
from fuzzygk.recorders.mcap_reader import read_recording
from fuzzygk.recorders.mcap_recorder import McapRecorder
from fuzzygk.records import (
    BoundaryPoints,
    Event,
    GuideSequence,
    MapRecord,
    Markers,
    PlanSummary,
    RunConfig,
    SearchGraph,
    StageTiming,
    StepRecord,
)
from tests.same import assert_same_records

EXAMPLES = settings(max_examples=40, deadline=None)

finite = st.floats(allow_nan=False, allow_infinity=False)
#: a float where the schema allows null: NaN is written as null and read back as NaN
maybe_nan = st.one_of(finite, st.just(float("nan")))
text = st.text(max_size=12)
int64 = st.integers(-(2**63), 2**63 - 1)
counts = st.integers(0, 10**6)
json_scalars = st.none() | st.booleans() | int64 | finite | text
json_values = st.recursive(
    json_scalars,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(text, inner, max_size=3),
    max_leaves=10,
)
json_objects = st.dictionaries(text, json_values, max_size=4)


def floats(shape, nan: bool = False):
    return hnp.arrays(np.float64, shape, elements=maybe_nan if nan else finite)


def xy(max_n: int = 8):
    return st.integers(0, max_n).flatmap(lambda n: floats((n, 2)))


def int_array(n: int):
    return hnp.arrays(np.int64, n, elements=int64)


@st.composite
def configs(draw, rule_base=json_objects):
    path = draw(st.none() | text)
    if codec.scenario_attachment(path) == codec.RULE_BASE_ATTACHMENT:
        path = None  # the two texts would share one attachment name
    return RunConfig(
        scenario_name=draw(text),
        scenario_path=path,
        map_path=draw(st.none() | text),
        map_sha256=draw(text),
        map_shape=draw(st.tuples(counts, counts)),
        start=draw(st.tuples(finite, finite)),
        goal=draw(st.tuples(finite, finite)),
        start_heading=draw(finite),
        start_speed=draw(finite),
        robot=draw(json_objects),
        planner=draw(json_objects),
        rule_base=draw(rule_base),
        software_version=draw(text),
        scenario_text=draw(st.none() | st.text()),
        rule_base_text=draw(st.none() | st.text()),
    )


maps = st.builds(
    MapRecord,
    grid=hnp.arrays(np.uint8, st.tuples(st.integers(1, 12), st.integers(1, 12))),
    resolution=st.just(1.0) | st.floats(1e-6, 1e6),
    origin=st.just((0.0, 0.0)) | st.tuples(finite, finite),
)
boundaries = st.builds(BoundaryPoints, points=xy())


@st.composite
def markers(draw):
    kept = draw(xy())
    return Markers(
        raw=draw(xy()),
        points=kept,
        source=draw(int_array(len(kept))),
        merge_radius=draw(maybe_nan),
        dropped_no_fit=draw(int64),
        merged=draw(int64),
    )


@st.composite
def graphs(draw):
    nodes = draw(st.integers(1, 8).flatmap(lambda n: floats((n, 2))))
    n_edges = draw(st.integers(0, 10))
    index = st.integers(0, len(nodes) - 1)
    edges = draw(hnp.arrays(np.int64, (n_edges, 2), elements=index))
    return SearchGraph(
        nodes=nodes,
        edges=edges,
        weights=draw(floats(n_edges, nan=True)),
        start_index=draw(int64),
        goal_index=draw(int64),
        turning_radius=draw(maybe_nan),
        pruned_edges=draw(int64),
        complete=draw(st.booleans()),
    )


@st.composite
def guides(draw):
    pts = draw(xy())
    return GuideSequence(
        points=pts,
        node_indices=draw(int_array(len(pts))),
        cost=draw(maybe_nan),
        length=draw(maybe_nan),
        turning_cost=draw(maybe_nan),
        found=draw(st.booleans()),
    )


timings = st.lists(st.builds(StageTiming, stage=text, seconds=maybe_nan), min_size=1, max_size=4)
events = st.lists(
    st.builds(
        Event,
        step=counts,
        level=st.sampled_from(["debug", "info", "warning", "error"]),
        message=st.text(),
    ),
    min_size=1,
    max_size=5,
)
summaries = st.builds(
    PlanSummary,
    success=st.booleans(),
    reason=st.text(),
    steps=int64,
    path_length=maybe_nan,
    stage_seconds=st.dictionaries(text, maybe_nan, max_size=4),
    min_clearance=maybe_nan,
    max_abs_turn=maybe_nan,
    max_abs_speed_change=maybe_nan,
    guide_cost=maybe_nan,
)


@st.composite
def rule_bases(draw):
    """A rule base as RunConfig carries it (names only; unicode, so sanitised keys)."""
    inputs = draw(st.lists(st.tuples(text, st.lists(text, max_size=3)), max_size=3))
    rules = draw(st.lists(text, max_size=4))
    lo, hi = draw(st.tuples(finite, finite))  # JSON objects hold no NaN
    return {
        "inputs": [{"name": n, "terms": [{"name": t} for t in ts]} for n, ts in inputs],
        "rules": [{"name": r} for r in rules],
        "output": {"name": "TURN", "universe": [lo, hi]},
    }


def _sizes(rule_base: dict | None, draw) -> tuple[int, int, int]:
    if rule_base is not None and draw(st.booleans()):  # arrays that match the rule base
        inputs = rule_base["inputs"]
        return len(inputs), sum(len(i["terms"]) for i in inputs), len(rule_base["rules"])
    return tuple(draw(st.integers(0, 5)) for _ in range(3))


@st.composite
def step_runs(draw):
    """[RunConfig (or nothing)] + StepRecords of one file: distinct steps, sorted, all
    with the same array lengths."""
    config = draw(st.none() | configs(rule_base=rule_bases()))
    n_in, n_terms, n_rules = _sizes(None if config is None else config.rule_base, draw)
    n_out = draw(st.integers(0, 6))
    numbers = sorted(draw(st.lists(counts, min_size=1, max_size=5, unique=True)))
    steps = [
        StepRecord(
            step=k,
            **{n: draw(maybe_nan) for n in ("x", "y", "angle", "speed", "price", "turn")},
            target=draw(st.tuples(maybe_nan, maybe_nan)),
            mode=draw(text),
            guide_index=draw(int64),
            clearance=draw(maybe_nan),
            inputs=draw(floats(n_in, nan=True)),
            memberships=draw(floats(n_terms, nan=True)),
            strengths=draw(floats(n_rules, nan=True)),
            aggregated=draw(floats(n_out, nan=True)),
            crisp=draw(maybe_nan),
            fired=draw(st.booleans()),
            fallback=draw(text),
            speed_target=draw(maybe_nan),
        )
        for k in numbers
    ]
    return ([] if config is None else [config]) + steps


@pytest.fixture(scope="module")
def mcap_path(tmp_path_factory):
    return tmp_path_factory.mktemp("codec") / "roundtrip.mcap"


def round_trip(path, records: list, kind: str) -> list:
    """``records`` written to ``path``, read back, and the records of ``kind`` rebuilt."""
    with McapRecorder(path, timings=True) as rec:
        for r in records:
            rec.record(r)
    recording = read_recording(path)
    assert recording.report.ok, recording.report.describe()
    return codec.CODECS[kind].decode(recording)


@pytest.mark.parametrize(
    "kind, strategy",
    [
        ("map", maps),
        ("boundary_points", boundaries),
        ("markers", markers()),
        ("graph", graphs()),
        ("guide", guides()),
        ("summary", summaries),
    ],
)
def test_one_record_round_trips(kind, strategy, mcap_path):
    @EXAMPLES
    @given(strategy)
    def check(record):
        assert_same_records(round_trip(mcap_path, [record], kind), [record])

    check()


@EXAMPLES
@given(configs())
def test_config_round_trips(mcap_path, config):
    assert_same_records(round_trip(mcap_path, [config], "config"), [config])


@EXAMPLES
@given(timings)
def test_timings_round_trip(mcap_path, records):
    assert_same_records(round_trip(mcap_path, records, "timing"), records)


@EXAMPLES
@given(events)
def test_events_round_trip(mcap_path, records):
    assert_same_records(round_trip(mcap_path, records, "event"), records)


@EXAMPLES
@given(step_runs())
def test_steps_round_trip(mcap_path, records):
    steps = [r for r in records if r.kind == "step"]
    assert_same_records(round_trip(mcap_path, records, "step"), steps)
    if records[0].kind == "config":
        assert_same_records(codec.CODECS["config"].decode(read_recording(mcap_path)), records[:1])


# -- every message against its schema -------------------------------------------------------
def _validator(topic: str, state: codec.EncodeState, cache: dict):
    name, data = codec.schema_of(topic, state)
    if name not in cache or topic == "/planner/steps":
        cache[name] = jsonschema.Draft202012Validator(json.loads(data))
    return cache[name]


@EXAMPLES
@given(
    st.lists(maps | boundaries | markers() | graphs() | guides() | summaries, max_size=3),
    step_runs(),
    events,
    timings,
)
def test_every_message_validates_against_its_schema(records, steps, evs, times):
    state, cache = codec.EncodeState(), {}
    for r in [*steps, *records, *evs, *times]:
        for item in codec.codec_of(r).encode(r, state):
            if isinstance(item, codec.base.Message):
                obj = json.loads(dumps(item.payload))  # NaN is null, as in the file
                _validator(item.topic, state, cache).validate(obj)


def test_unknown_records_are_refused():
    with pytest.raises(TypeError, match="McapRecorder cannot record dict"):
        codec.codec_of({"kind": "step"}, McapRecorder.__new__(McapRecorder))


def test_step_keys_are_named_after_the_rule_base_and_unique(tiny_plan):
    rule_base = {
        "inputs": [
            {"name": "a", "terms": [{"name": "b c"}]},
            {"name": "a b", "terms": [{"name": "c"}]},
        ],
        "rules": [{"name": "R 1"}, {"name": "R_1"}],
        "output": {"universe": [-1, 1]},
    }
    config = dataclasses.replace(tiny_plan[0], rule_base=rule_base)
    layout = codec.base.RunLayout.of(config)
    assert layout.universe == (-1.0, 1.0)
    assert layout.step_keys(2, 2, 2) == (
        ["in_a", "in_a_b"],
        ["mu_a_b_c", "mu_a_b_c_2"],
        ["rule_R_1", "rule_R_1_2"],
    )
    # a group the rule base does not match is keyed by position
    assert layout.step_keys(3, 2, 0) == (["in_0", "in_1", "in_2"], ["mu_a_b_c", "mu_a_b_c_2"], [])
    assert codec.base.RunLayout.of(None).step_keys(1, 0, 1) == (["in_0"], [], ["rule_0"])


def test_a_negative_zero_map_origin_round_trips(mcap_path):
    """-0.0 == 0.0, yet the origin (-0.0, 0.0) is not the default and must come back so
    (hypothesis found it now and then)."""
    record = MapRecord(grid=np.zeros((2, 3), np.uint8), resolution=1.0, origin=(-0.0, 0.0))
    assert_same_records(round_trip(mcap_path, [record], "map"), [record])
