"""Golden traces: every column of every step of real plans, and their guide sequences.

A change that alters these on purpose regenerates them (``python -m tests.golden``) in the
same commit, with the reason in its message (see tests/golden/__init__.py).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests import golden

SPECS = golden.case_specs()
MANIFEST = {c["name"]: c for c in json.loads((golden.HERE / "cases.json").read_text())}


def test_manifest_lists_every_case_exactly():
    assert sorted(MANIFEST) == sorted(s["name"] for s in SPECS)
    for s in SPECS:
        stored = {k: v for k, v in MANIFEST[s["name"]].items() if k != "outcome"}
        assert stored == json.loads(json.dumps(s))


@pytest.mark.parametrize("spec", SPECS, ids=[s["name"] for s in SPECS])
def test_plan_reproduces_its_golden_trace(spec):
    res, cols = golden.run(spec)
    assert golden.differences(spec, res, cols) == []
    want = MANIFEST[spec["name"]]["outcome"]
    got = golden.outcome(res)
    assert (got["success"], got["reason"], got["steps"]) == (
        want["success"],
        want["reason"],
        want["steps"],
    )
    assert got["path_length"] == pytest.approx(want["path_length"], abs=golden.TOLERANCE)
    if want["guide"] is None:
        assert got["guide"] is None
    else:
        assert got["guide"]["found"] == want["guide"]["found"]
        np.testing.assert_allclose(
            np.array(got["guide"]["points"]).reshape(-1, 2),
            np.array(want["guide"]["points"]).reshape(-1, 2),
            rtol=0,
            atol=golden.TOLERANCE,
        )
        assert got["guide"]["node_indices"] == want["guide"]["node_indices"]
        for k in ("cost", "length", "turning_cost"):
            if want["guide"][k] is None:
                assert got["guide"][k] is None, k
            else:
                assert got["guide"][k] == pytest.approx(want["guide"][k], abs=1e-9), k


def test_a_changed_column_is_reported(tmp_path, monkeypatch):
    """The comparison itself can fail: one perturbed value in one column is named."""
    spec = SPECS[0]
    res, cols = golden.run(spec)
    cols = dict(cols)
    cols["speed"] = cols["speed"].copy()
    cols["speed"][5] += 2e-9
    problems = golden.differences(spec, res, cols)
    assert len(problems) == 1 and "column speed differs in 1 rows, first at step 6" in problems[0]


def test_every_column_is_in_the_golden_traces():
    """The step table's columns, the speed target and every fuzzy input: none left out."""
    from fuzzygk.planner import StepTable, default_fuzzy_system

    inputs = [f"in_{n}" for n in default_fuzzy_system().input_names]
    want = [*StepTable.__dataclass_fields__, "crisp", "fired", "speed_target", *inputs]
    assert sorted(golden.COLUMNS) == sorted(want)
    for spec in SPECS:
        with (golden.HERE / f"{spec['name']}.csv").open() as f:
            assert f.readline().strip().split(",") == list(golden.COLUMNS)


def test_the_env1_recording_decodes_to_its_golden_topics(tmp_path):
    """Every MCAP topic of the env1 plan (stages, steps with memberships and rule strengths,
    the aggregated output sets, events, summary) equals the golden recording's."""
    fresh = golden.record_mcap(tmp_path / "env1.mcap")
    assert golden.mcap_differences(fresh) == []


def test_a_changed_recording_is_reported(tmp_path):
    from fuzzygk.planner import PlannerParams, plan
    from fuzzygk.recorders.mcap_recorder import McapRecorder

    short = tmp_path / "short.mcap"
    with McapRecorder(short, timings=False) as rec:
        plan(golden.REPO / golden.MCAP_SCENARIO, params=PlannerParams(max_steps=10), recorder=rec)
    problems = golden.mcap_differences(short)
    assert any("topic /planner/steps differs" in p for p in problems)
    assert any("topic /planner/config differs" in p for p in problems)  # path, max_steps
