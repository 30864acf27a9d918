"""fuzzygk.comparison.tune: the knots of the packaged rule base, rule base files that change only
their params and stay valid, and a tiny resumable study (``fuzzygk tune`` included)."""

from __future__ import annotations

import math

import optuna  # in the test extra: a missing optuna fails, it does not skip
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygk.comparison.robustness import shipped_cases
from fuzzygk.comparison.tune import knots, rewrite_params, rulebase_text, tune, tuned_params
from fuzzygk.errors import InputError
from fuzzygk.fuzzy import FuzzySystem, default_rulebase_path
from fuzzygk.fuzzy.rulebase import parse_rulebase
from tests.comparison.conftest import small_scenario

BASE = FuzzySystem.from_toml()
KNOTS = knots(BASE.rulebase)


def changed_lines(a: str, b: str) -> list[str]:
    la, lb = a.splitlines(), b.splitlines()
    assert len(la) == len(lb)
    return [y for x, y in zip(la, lb) if x != y]


def test_knots_of_the_packaged_rule_base():
    names = [k.name for k in KNOTS]
    assert names == [
        "F@1",
        "F@2.5",
        "F@4",
        "LFN+RFN@0.25",
        "LFN+RFN@0.75",
        "LFN+RFN@2",
        "LFE+RFE@0.25",
        "LFE+RFE@0.75",
        "LFE+RFE@2",
        "HE@+-1",
        "HE@+-1.8",
        "DG@2",
        "DG@5",
        "PT@+-0.5",
    ]
    for k in KNOTS:
        assert k.low < k.value < k.high
    assert knots(BASE.rulebase, variables=["DG"]) == [k for k in KNOTS if k.inputs == ("DG",)]
    with pytest.raises(InputError, match="no input XX"):
        knots(BASE.rulebase, variables=["XX"])


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_any_knot_values_give_a_valid_rule_base_that_differs_only_in_params(data):
    values = {k.name: data.draw(st.floats(k.low, k.high), label=k.name) for k in KNOTS}
    text = rulebase_text(BASE, KNOTS, values)
    rb = parse_rulebase(text)  # valid: sorted, inside the universes, shoulders kept
    assert all("params = [" in line for line in changed_lines(BASE.toml_text, text))
    assert rb.rules == BASE.rulebase.rules
    by = {v.name: v for v in rb.inputs}
    assert by["LFN"].terms == by["RFN"].terms and by["LFE"].terms == by["RFE"].terms
    for name in ("HE", "PT"):  # symmetric about 0
        pts = sorted({p for t in by[name].terms for p in t.params})
        assert pts == sorted(-p for p in pts)
    for var in rb.inputs:  # the same layout: the ends, the shoulders and the term order stay
        old = next(v for v in BASE.rulebase.inputs if v.name == var.name)
        for t, o in zip(var.terms, old.terms):
            assert (t.name, t.mf) == (o.name, o.mf)
            assert (t.params[0] == var.universe[0]) == (o.params[0] == var.universe[0])
            assert (t.params[-1] == var.universe[1]) == (o.params[-1] == var.universe[1])


def test_rewrite_checks_what_it_writes():
    declared = {k.name: k.value for k in KNOTS}
    assert tuned_params(BASE.rulebase, KNOTS, declared) == {}
    assert rulebase_text(BASE, KNOTS, declared) == BASE.toml_text
    text = BASE.toml_text.replace(
        '{ name = "near", mf = "trapmf", params = [0.0, 0.0, 2.0, 5.0] }',
        '{ name = "near", mf = "trapmf",\n      params = [0.0, 0.0, 2.0, 5.0] }',
    )
    with pytest.raises(InputError, match="term near of DG: not declared on one line"):
        rewrite_params(text, {("DG", "near"): (0.0, 0.0, 2.5, 5.0)})


def test_a_tiny_study_writes_a_rule_base_and_resumes(tmp_path):
    cases = shipped_cases([small_scenario()])
    storage = f"sqlite:///{tmp_path / 'study.db'}"
    out = tmp_path / "tuned.toml"
    kw = {"storage": storage, "study_name": "tiny", "out": out, "seed": 1}
    first = tune(cases, cases, trials=2, **kw)
    assert (first.trials, first.added) == (2, 2)
    assert math.isfinite(first.validation_score) and math.isfinite(first.baseline_validation)
    assert first.train_score <= first.baseline_train  # trial 0 is the input rule base
    tuned = FuzzySystem.from_toml(out)  # loads and is valid
    assert out.read_text(encoding="utf-8") == first.text
    assert tuned.rulebase.rules == BASE.rulebase.rules
    assert all("params = [" in line for line in changed_lines(BASE.toml_text, first.text))
    again = tune(cases, cases, trials=2, **kw)
    assert (again.trials, again.added) == (4, 2)
    rdb = optuna.storages.RDBStorage(storage)
    try:
        trials = optuna.load_study(study_name="tiny", storage=rdb).trials
    finally:
        rdb.engine.dispose()  # its sqlite connections, or Python 3.13 warns of them at exit
    assert trials[2].params != trials[1].params
    other = tmp_path / "other.toml"
    values = {k.name: k.value for k in KNOTS} | {"DG@5": 6.0}
    other.write_text(rulebase_text(BASE, KNOTS, values), encoding="utf-8")
    with pytest.raises(InputError, match="tuned from another rule base"):
        tune(cases, trials=1, rule_base=other, storage=storage, study_name="tiny")


def test_the_tune_command(tmp_path, movingai, capsys):
    from fuzzygk.cli import main

    out = tmp_path / "t.toml"
    args = ["tune", "--movingai", str(movingai / "room-32-32-4.map"), "--count", "1"]
    args += ["--validation-count", "1", "--no-shipped", "--trials", "2", "--no-progress"]
    args += ["--rule-base", str(default_rulebase_path()), "--out", str(out)]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "1 training cases, 1 validation cases" in text
    assert "study fuzzygk-tune: 2 trials (2 added, " in text and "validation score" in text
    FuzzySystem.from_toml(out)
