"""tune and report refuse an output that is one of their inputs (exit 2), through symlinks
and hard links, before any trial runs or any figure is written; the input stays as it was."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from fuzzygk.cli import main
from fuzzygk.fuzzy.system import default_rulebase_path

REPO = Path(__file__).resolve().parents[2]
MAP = "room-32-32-4"


@pytest.fixture
def inputs(tmp_path):
    """A MovingAI map and its .scen, and the packaged rule base, copied into tmp_path."""
    for suffix in (".map", ".scen"):
        shutil.copy(REPO / "data" / "movingai" / f"{MAP}{suffix}", tmp_path)
    shutil.copy(default_rulebase_path(), tmp_path / "base.toml")
    return tmp_path


def _tune(tmp_path, *extra) -> list[str]:
    args = ["tune", "--movingai", str(tmp_path / f"{MAP}.map"), "--count", "1"]
    args += ["--validation-count", "0", "--no-shipped", "--trials", "1", "--no-progress"]
    return args + list(extra)


def _refused(argv, files, capsys, *words) -> None:
    before = {p: p.read_bytes() for p in files}
    assert main(argv) == 2
    got = capsys.readouterr()
    assert "added" not in got.out and "wrote" not in got.out, got.out
    err = got.err
    for w in words:
        assert w in err, err
    for p, data in before.items():
        assert p.read_bytes() == data, p


@pytest.mark.parametrize("suffix", [".map", ".scen"])
def test_tune_out_onto_its_map_or_scen(inputs, capsys, suffix):
    target = inputs / f"{MAP}{suffix}"
    _refused(_tune(inputs, "--out", str(target)), [target], capsys, "--out", target.name)


@pytest.mark.parametrize("link", ["same", "symlink", "hardlink"])
def test_tune_out_onto_its_rule_base(inputs, capsys, link):
    base = inputs / "base.toml"
    out = {"same": base, "symlink": inputs / "sym.toml", "hardlink": inputs / "hard.toml"}[link]
    if link == "symlink":
        out.symlink_to(base)
    elif link == "hardlink":
        os.link(base, out)
    argv = _tune(inputs, "--rule-base", str(base), "--out", str(out))
    _refused(argv, [base, out], capsys, "--out", "rule base")


def test_tune_out_onto_the_packaged_rule_base_through_a_symlink(inputs, capsys):
    link = inputs / "packaged.toml"
    link.symlink_to(default_rulebase_path())
    _refused(_tune(inputs, "--out", str(link)), [link], capsys, "--out", "rule base")
    assert link.is_symlink()


def test_tune_out_onto_a_shipped_scenario_through_a_symlink(inputs, capsys):
    link = inputs / "env1.yaml"
    link.symlink_to(REPO / "maps" / "env1.yaml")
    argv = _tune(inputs, "--out", str(link))
    argv.remove("--no-shipped")
    _refused(argv, [link], capsys, "--out", "scenario")
    assert link.is_symlink()


def test_tune_out_onto_its_study(inputs, capsys):
    import optuna

    db = inputs / "study.db"
    optuna.create_study(storage=f"sqlite:///{db}", study_name="other")
    argv = _tune(inputs, "--storage", f"sqlite:///{db}", "--out", str(db))
    _refused(argv, [db], capsys, "--out", "--storage")


def test_tune_storage_onto_its_map(inputs, capsys):
    target = inputs / f"{MAP}.map"
    argv = _tune(inputs, "--storage", f"sqlite:///{target}")
    _refused(argv, [target], capsys, "--storage", target.name)


# -- report -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    """maps/env1.yaml planned by ``fuzzygk plan --mcap``."""
    path = tmp_path_factory.mktemp("rec") / "env1.mcap"
    assert main(["plan", str(REPO / "maps" / "env1.yaml"), "--mcap", str(path)]) == 0
    return path


def test_report_input_named_like_its_index_page(recording, tmp_path, capsys):
    page = tmp_path / "report.html"
    shutil.copy(recording, page)
    argv = ["report", str(page), "--out", str(tmp_path), "--dpi", "20"]
    _refused(argv, [page], capsys, "--out", "report.html")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html"]


@pytest.mark.parametrize("fmt", ["png", "svg"])
def test_report_input_named_like_one_of_its_figures(recording, tmp_path, capsys, fmt):
    fig = tmp_path / f"speed.{fmt}"
    shutil.copy(recording, fig)
    argv = ["report", str(fig), "--out", str(tmp_path), "--dpi", "20", "--format", fmt]
    _refused(argv, [fig], capsys, "--out", fig.name)
    assert sorted(p.name for p in tmp_path.iterdir()) == [fig.name]


def test_report_input_inside_a_recordings_folder(recording, tmp_path, capsys):
    first = tmp_path / "env1.mcap"
    shutil.copy(recording, first)
    (tmp_path / "env1").mkdir()
    inner = tmp_path / "env1" / "speed.png"
    shutil.copy(recording, inner)
    argv = ["report", str(first), str(inner), "--out", str(tmp_path), "--dpi", "20"]
    _refused(argv, [first, inner], capsys, "--out", "speed.png")
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["env1", "env1.mcap", "speed.png"]


def test_report_input_where_a_recordings_folder_goes(recording, tmp_path, capsys):
    bare = tmp_path / "env1"
    shutil.copy(recording, bare)
    other = tmp_path / "other.mcap"
    os.symlink(recording, other)
    argv = ["report", str(bare), str(other), "--out", str(tmp_path), "--dpi", "20"]
    _refused(argv, [bare], capsys, "--out", "env1")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["env1", "other.mcap"]


def test_report_input_through_a_hard_link_to_a_figure(recording, tmp_path, capsys):
    src = tmp_path / "run.mcap"
    shutil.copy(recording, src)
    out = tmp_path / "out"
    out.mkdir()
    os.link(src, out / "path.png")
    argv = ["report", str(src), "--out", str(out), "--dpi", "20"]
    _refused(argv, [src], capsys, "--out", "path.png")


@pytest.mark.parametrize("onto", ["base.toml", f"{MAP}.map", "study.db"])
def test_the_tune_function_refuses_out_onto_what_it_reads(inputs, onto):
    from fuzzygk.comparison.robustness import benchmark_robot, movingai_cases
    from fuzzygk.comparison.tune import tune
    from fuzzygk.errors import InputError

    cases = movingai_cases(inputs / f"{MAP}.map", robot=benchmark_robot(), count=1).cases
    base, target, db = inputs / "base.toml", inputs / onto, inputs / "study.db"
    db.write_bytes(b"")
    before = target.read_bytes()
    with pytest.raises(InputError, match="is also the"):
        tune(cases, trials=1, rule_base=base, storage=f"sqlite:///{db}", out=target)
    assert target.read_bytes() == before


@pytest.mark.parametrize("many", [False, True])
def test_the_report_functions_refuse_an_input_among_their_outputs(recording, tmp_path, many):
    from fuzzygk.errors import InputError
    from fuzzygk.viewer.report import report, report_many

    page = tmp_path / "report.html"
    shutil.copy(recording, page)
    before = page.read_bytes()
    with pytest.raises(InputError, match="is also the recording"):
        if many:
            report_many([recording, page], tmp_path, dpi=20)
        else:
            report(page, tmp_path, dpi=20)
    assert page.read_bytes() == before
