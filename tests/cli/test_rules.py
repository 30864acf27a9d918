"""``fuzzygk rules`` (fuzzygk.cli.rules): a rule base file evaluated by the numba kernel and
by scikit-fuzzy on sampled inputs, and shown in words."""

from __future__ import annotations

import dataclasses
import json

import pytest

from fuzzygk.cli import main
from fuzzygk.cli import rules as rules_cli
from fuzzygk.fuzzy import FuzzySystem
from fuzzygk.fuzzy.reference import ReferenceSystem
from fuzzygk.fuzzy.system import default_rulebase_path

SAMPLES = "300"


@pytest.fixture
def few_rules(tmp_path):
    """A real rule base file: the packaged one with its first three rules only, so that
    many inputs fire no rule (where scikit-fuzzy drops its output and the kernel says 0)
    and five inputs are read by no rule (scikit-fuzzy leaves them out of its system)."""
    head, *rules = default_rulebase_path().read_text(encoding="utf-8").split("[[rules]]")
    path = tmp_path / "few.toml"
    path.write_text(head + "[[rules]]" + "[[rules]]".join(rules[:3]), encoding="utf-8")
    return path


def _check(capsys, *argv) -> tuple[int, dict]:
    code = main(["rules", "check", *map(str, argv), "--samples", SAMPLES, "--json"])
    return code, json.loads(capsys.readouterr().out)


def _perturbed(monkeypatch, change):
    """FuzzySystem.evaluate with ``change(evaluation)`` applied: a kernel that no longer
    agrees with scikit-fuzzy."""
    evaluate = FuzzySystem.evaluate
    monkeypatch.setattr(FuzzySystem, "evaluate", lambda self, x: change(evaluate(self, x)))


def test_the_packaged_rule_base_agrees_with_scikit_fuzzy(capsys):
    assert main(["rules", "check", "--samples", SAMPLES]) == 0
    out = capsys.readouterr().out
    assert "TURN           max |diff| 0 (tolerance 1e-06)" in out
    assert "no rule fired  0 of 300 samples (0.0%)" in out
    assert out.rstrip().endswith("OK: the kernel evaluates this rule base as scikit-fuzzy does")


def test_a_file_where_no_rule_fires_on_many_inputs_agrees(few_rules, capsys):
    code, doc = _check(capsys, few_rules)
    assert code == 0 and doc["ok"] and doc["source"] == str(few_rules)
    assert doc["max_difference"] == 0.0 and doc["fired_mismatches"] == 0
    assert 0.5 < doc["no_rule_share"] < 1.0  # three rules leave most inputs unanswered
    assert doc["no_rule_fired"] == round(doc["no_rule_share"] * 300)
    fis = FuzzySystem.from_toml(few_rules)  # the inputs no rule reads: the same memberships
    x = [0.3, 1.0, 5.9, -1.0, 7.0, 0.4, 3.0, 0.2]
    ref, kernel = ReferenceSystem(fis.rulebase).evaluate(x), fis.evaluate(x)
    assert (ref.memberships == kernel.memberships).all() and ref.status == kernel.status


def test_a_perturbed_kernel_is_reported_with_where_and_exits_1(monkeypatch, capsys):
    def shifted(e):
        return dataclasses.replace(e, crisp=e.crisp + 1e-3 * (e.inputs[0] > 3.0))

    _perturbed(monkeypatch, shifted)
    code, doc = _check(capsys)
    assert code == 1 and not doc["ok"]
    assert doc["max_difference"] == pytest.approx(1e-3, rel=1e-9)
    assert list(doc["worst_inputs"]) == ["F", "LFN", "RFN", "LFE", "RFE", "HE", "DG", "PT"]
    assert doc["worst_inputs"]["F"] > 3.0  # where the kernel was shifted
    assert doc["worst_kernel"] - doc["worst_reference"] == pytest.approx(1e-3, rel=1e-6)
    assert main(["rules", "check", "--samples", SAMPLES, "--tolerance", "0.01"]) == 0
    assert main(["rules", "check", "--samples", SAMPLES]) == 1
    assert "DIFFERENT: the kernel and scikit-fuzzy differ" in capsys.readouterr().out


def test_disagreeing_on_whether_a_rule_fired_exits_1_at_any_tolerance(monkeypatch, capsys):
    def silent(e):
        if e.inputs[5] > 2.0:  # HE: as if no rule fired there, the output 0 as the kernel's
            return dataclasses.replace(e, crisp=0.0, fired=False, status="no_rule_fired")
        return e

    _perturbed(monkeypatch, silent)
    code, doc = _check(capsys, "--tolerance", "10")
    assert code == 1 and doc["fired_mismatches"] > 0
    assert doc["no_rule_fired"] == doc["fired_mismatches"]


def test_the_samples_reach_beyond_the_universes_and_onto_breakpoints():
    rb = FuzzySystem.from_toml().rulebase
    xs = rules_cli.sample_inputs(rb, 2000, seed=1)
    assert xs.shape == (2000, 8)
    f_lo, f_hi = rb.inputs[0].universe
    assert xs[:, 0].min() < f_lo and xs[:, 0].max() > f_hi
    assert (xs[:, 0] == 2.5).any()  # a breakpoint of F's terms, exactly
    assert (rules_cli.sample_inputs(rb, 2000, seed=1) == xs).all()  # the seed decides
    assert not (rules_cli.sample_inputs(rb, 2000, seed=2) == xs).all()


def test_a_bad_file_exits_2_naming_the_file_and_the_field(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    text = default_rulebase_path().read_text(encoding="utf-8")
    bad.write_text(text.replace("universe = [0.0, 6.0]", "universe = [6.0, 0.0]", 1))
    assert main(["rules", "check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "inputs[0] (F).universe" in err
    assert main(["rules", "show", str(tmp_path / "missing.toml")]) == 2
    assert "missing.toml" in capsys.readouterr().err


@pytest.mark.parametrize("value", ["0", "-3", "many"])
def test_samples_must_be_a_whole_number_of_at_least_one(value, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["rules", "check", "--samples", value])
    assert stop.value.code == 2
    assert "--samples" in capsys.readouterr().err


def test_show_prints_every_rule_in_words(few_rules, capsys):
    assert main(["rules", "show", str(few_rules)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"rule base {few_rules}: 8 inputs, 3 rules")
    assert "  R01  IF HE is zero AND F is NOT near THEN TURN is straight" in out
    assert "R04" not in out
    assert "  output TURN [-1, 1]: right_big trapmf[-1.0, -1.0, -0.75, -0.4]" in out


def test_help_states_what_exit_code_1_means(capsys):
    with pytest.raises(SystemExit):
        main(["rules", "check", "--help"])
    out = capsys.readouterr().out
    assert "rules check exits 1 when the kernel and scikit-fuzzy differ" in out
    assert "exit codes:" in out
