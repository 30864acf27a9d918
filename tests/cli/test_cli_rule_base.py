"""``fuzzygk plan --rule-base FILE``: the file's rule base plans; bad files are errors
naming the file."""

from __future__ import annotations

import json

from fuzzygk.cli import main
from fuzzygk.fuzzy import default_rulebase_path
from tests.conftest import MAPS


def plan_json(capsys, *extra) -> dict:
    assert main(["plan", str(MAPS / "env1.yaml"), "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_a_copy_of_the_packaged_rule_base_plans_the_same(tmp_path, capsys):
    copy = tmp_path / "copy.toml"
    copy.write_text(default_rulebase_path().read_text(encoding="utf-8"), encoding="utf-8")
    want, got = plan_json(capsys), plan_json(capsys, "--rule-base", str(copy))
    assert got["table"] == want["table"] and got["success"]


def test_a_changed_rule_base_changes_the_plan(tmp_path, capsys):
    text = default_rulebase_path().read_text(encoding="utf-8")
    changed = tmp_path / "wide.toml"
    old = '{ name = "zero", mf = "trimf", params = [-1.0, 0.0, 1.0] }'
    assert old in text
    changed.write_text(
        text.replace(old, '{ name = "zero", mf = "trimf", params = [-0.3, 0.0, 0.3] }'),
        encoding="utf-8",
    )
    assert plan_json(capsys, "--rule-base", str(changed))["table"] != plan_json(capsys)["table"]


def test_bad_rule_bases_are_errors_naming_the_file(tmp_path, capsys):
    missing = tmp_path / "missing.toml"
    assert main(["plan", str(MAPS / "env1.yaml"), "--rule-base", str(missing)]) == 2
    assert str(missing) in capsys.readouterr().err
    other = tmp_path / "other.toml"
    text = default_rulebase_path().read_text(encoding="utf-8")
    other.write_text(text.replace('name = "DG"', 'name = "DX"').replace("DG is", "DX is"))
    assert main(["plan", str(MAPS / "env1.yaml"), "--rule-base", str(other)]) == 2
    err = capsys.readouterr().err
    assert str(other) in err and "missing: DG" in err
