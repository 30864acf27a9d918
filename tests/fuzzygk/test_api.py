"""The package's entry point: ``import fuzzygk; fuzzygk.plan(...)``, and a light import."""

import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import fuzzygk

REPO = Path(__file__).resolve().parents[2]


def _fresh(code: str) -> str:
    """The standard output of ``code`` run by a fresh interpreter in the repository."""
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_import_fuzzygk_loads_neither_numpy_nor_numba():
    out = _fresh(
        "import sys, fuzzygk\n"
        "print(sorted(m for m in ('numpy', 'numba', 'yaml') if m in sys.modules))\n"
        "print(sorted(m for m in sys.modules if m.startswith('fuzzygk')))\n"
    )
    assert out.splitlines() == ["[]", "['fuzzygk']"]


def test_using_a_name_loads_its_module():
    out = _fresh(
        "import sys, fuzzygk\nfuzzygk.PlannerParams\nprint('fuzzygk.params' in sys.modules)\n"
    )
    assert out.strip() == "True"


def test_the_documented_three_lines_plan_env1():
    res = fuzzygk.plan(fuzzygk.load_scenario(str(REPO / "maps" / "env1.yaml")))
    assert isinstance(res, fuzzygk.PlanResult)
    assert res.success and res.steps > 0


def test_the_docstring_shows_the_entry_point():
    doc = fuzzygk.__doc__
    assert "import fuzzygk" in doc
    assert 'fuzzygk.load_scenario("maps/env1.yaml")' in doc
    assert "fuzzygk.plan(scenario)" in doc


@pytest.mark.parametrize("name", [n for n in fuzzygk.__all__ if n != "__version__"])
def test_each_public_name_is_its_module_s_object(name):
    module = importlib.import_module(f"fuzzygk.{fuzzygk._NAMES[name]}")
    assert getattr(fuzzygk, name) is getattr(module, name)
    assert name in dir(fuzzygk)


def test_the_readme_names_are_public():
    for name in ("plan", "PlannerParams", "load_scenario", "Scenario", "PlanResult"):
        assert name in fuzzygk.__all__


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        fuzzygk.nothing_here  # noqa: B018
