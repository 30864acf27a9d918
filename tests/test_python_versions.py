"""pyproject's ``requires-python`` names the Python versions the suite passes on, and its
classifiers list exactly those minor versions; the running Python is one of them."""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

from packaging.specifiers import SpecifierSet

PROJECT = tomllib.loads(
    (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text(encoding="utf-8")
)["project"]


SPEC = SpecifierSet(PROJECT["requires-python"])


def _admitted() -> list[str]:
    """The 3.x minor versions ``requires-python`` admits, of 3.0 to 3.49."""
    return [f"3.{m}" for m in range(50) if SPEC.contains(f"3.{m}.0")]


def test_requires_python_is_a_closed_range_holding_this_python():
    assert _admitted(), SPEC
    assert not SPEC.contains("3.49.0"), f"requires-python {SPEC} has no upper bound"
    assert SPEC.contains(".".join(map(str, sys.version_info[:3])))


def test_the_classifiers_list_the_admitted_minor_versions():
    prefix = "Programming Language :: Python :: "
    listed = [c.removeprefix(prefix) for c in PROJECT["classifiers"] if c.startswith(prefix)]
    assert [v for v in listed if v.startswith("3.")] == _admitted()
