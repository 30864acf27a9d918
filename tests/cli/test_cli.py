"""The ``fuzzygk`` command (fuzzygk.cli): subcommands outside the core load lazily, and a
missing optional package is told apart from a broken module."""

from __future__ import annotations

import sys
import textwrap
from types import MappingProxyType

import pytest

from fuzzygk import cli
from tests.conftest import MAPS


@pytest.fixture
def fake_subcommands(tmp_path, monkeypatch):
    """Subcommands whose modules (in tmp_path) import a package that is not installed, a
    name our own code lacks, or OMPL."""
    modules = {
        "needs_pkg": "import no_such_package_for_fuzzygk_tests",
        "broken": "from fuzzygk.errors import NoSuchError",
        "needs_ompl": "import ompl",
        "runtime_pkg": "def run(args):\n    import tqdm",
        "runtime_bug": "def run(args):\n    import fuzzygk.viewer.no_such_module",
    }
    for name, body in modules.items():
        text = body + "\n\ndef add_arguments(p):\n    pass\n"
        if "def run" not in body:
            text += "\n\ndef run(args):\n    return 0\n"
        (tmp_path / f"fake_{name}.py").write_text(textwrap.dedent(text))
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in modules:
        monkeypatch.delitem(sys.modules, f"fake_{name}", raising=False)
    table = {name: (f"fake_{name}", "a fake") for name in modules}
    monkeypatch.setattr(cli, "SUBCOMMANDS", MappingProxyType({**cli.SUBCOMMANDS, **table}))


def test_a_missing_package_is_named_with_how_to_install_it(fake_subcommands, capsys):
    assert cli.main(["needs_pkg"]) == 2
    err = capsys.readouterr().err
    assert "fuzzygk needs_pkg: needs the Python package 'no_such_package_for_fuzzygk_tests'" in err
    assert "python -m pip install no_such_package_for_fuzzygk_tests" in err


def test_missing_ompl_points_at_the_peers_extra(fake_subcommands, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ompl", None)  # as if OMPL were not installed
    assert cli.main(["needs_ompl"]) == 2
    assert 'python -m pip install -e ".[peers]"' in capsys.readouterr().err


def test_a_missing_package_at_run_time(fake_subcommands, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    assert cli.main(["runtime_pkg"]) == 2
    assert "needs the Python package 'tqdm'" in capsys.readouterr().err


def test_a_broken_module_of_ours_shows_its_traceback(fake_subcommands):
    with pytest.raises(ImportError, match="cannot import name 'NoSuchError'"):
        cli.main(["broken"])
    with pytest.raises(ModuleNotFoundError, match="fuzzygk.viewer.no_such_module"):
        cli.main(["runtime_bug"])


def test_a_broken_viewer_module_is_not_reported_as_missing(monkeypatch):
    # a real subcommand whose own module fails to import: the ImportError propagates
    monkeypatch.delitem(sys.modules, "fuzzygk.viewer.stats", raising=False)
    monkeypatch.setitem(sys.modules, "fuzzygk.viewer.stats", None)
    with pytest.raises(ModuleNotFoundError, match="fuzzygk.viewer.stats"):
        cli.main(["analyze", str(MAPS / "env1.yaml")])


def test_an_installation_without_one_of_our_packages_says_so(monkeypatch, capsys):
    # as if the viewer package were left out of the installation: a real import of a
    # top-level package of ours that does not exist
    own = cli.OWN_PACKAGES | {"viewer_not_installed"}
    table = {**cli.SUBCOMMANDS, "replay": ("viewer_not_installed.replay", "replay")}
    monkeypatch.setattr(cli, "OWN_PACKAGES", own)
    monkeypatch.setattr(cli, "SUBCOMMANDS", MappingProxyType(table))
    assert cli.main(["replay", "run.mcap"]) == 2
    err = capsys.readouterr().err
    assert "fuzzygk replay: needs the Python package 'viewer_not_installed'" in err
    assert "python -m pip install -e ." in err


def test_missing_package_rule():
    missing = ModuleNotFoundError("No module named 'nope'", name="nope")
    assert cli._missing_package(missing) == "nope"
    assert cli._missing_package(ModuleNotFoundError("x", name="nope.sub")) == "nope"
    # installed third-party package with a missing submodule: a bug or a broken install
    assert cli._missing_package(ModuleNotFoundError("x", name="numpy.nope")) is None
    for ours in (
        "fuzzygk.nope",
        "fuzzygk.comparison.nope",
        "fuzzygk.viewer.nope",
        "fuzzygk.recorders.nope",
    ):
        assert cli._missing_package(ModuleNotFoundError("x", name=ours)) is None
    assert cli._missing_package(ModuleNotFoundError("x", name="fuzzygk")) is None  # installed
    assert cli._missing_package(ImportError("cannot import name 'x'", name="nope")) is None
    assert cli._missing_package(ModuleNotFoundError("no name")) is None


def test_top_level_help_names_every_subcommand_without_loading_them(capsys, monkeypatch):
    for name in (
        "fuzzygk.cli.bench",
        "fuzzygk.cli.replay",
        "fuzzygk.cli.analyze",
        "fuzzygk.cli.report",
        "fuzzygk.cli.explain",
        "fuzzygk.viewer.replay",
        "fuzzygk.viewer.analysis",
        "fuzzygk.viewer.report",
    ):
        monkeypatch.setitem(sys.modules, name, None)  # importing one would now fail
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in ("guide", "plan", "bench", "replay", "analyze", "report"):
        assert name in out
    assert cli.main(["guide", str(MAPS / "env1.yaml")]) == 0
