"""The declared dependencies are what the product imports.

A module the command reaches is ``fuzzygk.cli`` or any module it imports, directly or
through others (the arrows of :mod:`tests.test_layers`, module names given as strings
included, each module's parent packages too). The third-party distributions those modules
import are the runtime dependencies, or sit in the extra of the command that needs them
(never only in the test extra); a runtime dependency is imported by one of them; and every
third-party import of any product module is declared somewhere.
"""

from __future__ import annotations

import ast
import functools
import importlib.metadata
import re
import sys
import tomllib
from pathlib import Path

from packaging.requirements import Requirement

from tests.conftest import REPO
from tests.test_layers import Arrow, find_modules, import_graph, package_roots

#: The test extra: what the suite and the benchmarks use.
TEST_EXTRA = "test"
#: Distributions declared for another one that imports them without declaring them: each is
#: used wherever that one is.
ON_BEHALF = {"networkx": "scikit-fuzzy"}


def _normal(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def reachable(arrows: list[Arrow], root: str) -> set[str]:
    """``root`` and every module it imports, directly or not (parents included)."""
    graph: dict[str, set[str]] = {}
    for a in arrows:
        graph.setdefault(a.source, set()).add(a.target)
    seen: set[str] = set()
    todo = [root]
    while todo:
        module = todo.pop()
        if module not in seen:
            seen.add(module)
            parts = module.split(".")
            todo += [".".join(parts[:i]) for i in range(1, len(parts))]
            todo += graph.get(module, ())
    return seen


def third_party(path: Path) -> dict[str, int]:
    """Top-level import name -> first line, of the third-party imports of ``path``."""
    found: dict[str, int] = {}
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            top = name.partition(".")[0]
            if top not in sys.stdlib_module_names and top not in ("fuzzygk", "__future__"):
                found.setdefault(top, node.lineno)
    return found


@functools.cache
def _providers() -> dict[str, list[str]]:
    return importlib.metadata.packages_distributions()


def distribution(import_name: str) -> str:
    """The distribution that provides ``import_name`` (the name itself when none installed
    does)."""
    dists = _providers().get(import_name) or [import_name]
    return _normal(dists[0])


def declared(pyproject: Path) -> dict[str, set[str]]:
    """Distribution -> where it is declared (``dependencies`` or an extra's name); a
    requirement's own extras (``dask[distributed]``) declare those distributions too."""
    project = tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]
    tables = {"dependencies": project["dependencies"], **project["optional-dependencies"]}
    where: dict[str, set[str]] = {}
    for table, requirements in tables.items():
        for text in requirements:
            req = Requirement(text)
            for name in (req.name, *req.extras):
                where.setdefault(_normal(name), set()).add(table)
    return where


def _imports(modules: dict[str, Path], names) -> dict[str, list[str]]:
    """Distribution -> the ``file:line`` of each import of it by the modules ``names``."""
    uses: dict[str, list[str]] = {}
    for module in sorted(names):
        for top, line in third_party(modules[module]).items():
            uses.setdefault(distribution(top), []).append(f"{modules[module]}:{line}")
    return uses


def undeclared(where: dict[str, set[str]], uses: dict[str, list[str]]) -> dict:
    """The distributions of ``uses`` declared nowhere."""
    return {d: u for d, u in uses.items() if d not in where}


def only_for_tests(where: dict[str, set[str]], uses: dict[str, list[str]]) -> dict:
    """The distributions of ``uses`` that only the test extra declares."""
    return {d: u for d, u in uses.items() if d in where and where[d] <= {TEST_EXTRA}}


def unused(where: dict[str, set[str]], uses: dict[str, list[str]]) -> set[str]:
    """The runtime dependencies that ``uses`` does not import."""
    used = set(uses) | {d for d, user in ON_BEHALF.items() if user in uses}
    return {d for d, tables in where.items() if "dependencies" in tables} - used


@functools.cache
def _product():
    modules = find_modules(package_roots(REPO / "pyproject.toml"))
    command = reachable(import_graph(modules), "fuzzygk.cli")
    return declared(REPO / "pyproject.toml"), _imports(modules, modules), _imports(modules, command)


def test_every_import_of_the_product_is_declared():
    where, everywhere, _ = _product()
    assert not undeclared(where, everywhere), "imported, declared nowhere"


def test_what_a_command_imports_is_a_dependency_or_its_extra():
    where, _, command = _product()
    assert not only_for_tests(where, command), (
        "a command imports these; only the tests declare them"
    )


def test_every_dependency_is_imported_by_a_command():
    where, _, command = _product()
    assert not unused(where, command), "no command imports these dependencies (tests only?)"


def test_a_command_reaches_the_subcommands_by_name():
    modules = find_modules(package_roots(REPO / "pyproject.toml"))
    command = reachable(import_graph(modules), "fuzzygk.cli")
    assert {"fuzzygk.cli.bench", "fuzzygk.viewer.report", "fuzzygk.comparison.sweep"} <= command


def test_the_checks_catch_planted_defects():
    where = {"numpy": {"dependencies"}, "pytest": {"test"}, "rich": {"dependencies"}}
    uses = {"numpy": ["a.py:1"], "pytest": ["b.py:2"], "tqdm": ["c.py:3"]}
    assert undeclared(where, uses) == {"tqdm": ["c.py:3"]}
    assert only_for_tests(where, uses) == {"pytest": ["b.py:2"]}
    assert unused(where, uses) == {"rich"}
    assert unused({"networkx": {"dependencies"}}, {}) == {"networkx"}
    assert unused({"networkx": {"dependencies"}}, {"scikit-fuzzy": ["d.py:4"]}) == set()


def test_a_requirement_s_extras_declare_their_distributions(tmp_path):
    pyproject = tmp_path / "pyproject.toml"
    pyproject.write_text(
        '[project]\ndependencies = ["numpy>=1"]\n'
        '[project.optional-dependencies]\ncluster = ["dask[distributed]>=2024.8"]\n',
        encoding="utf-8",
    )
    assert declared(pyproject) == {
        "numpy": {"dependencies"},
        "dask": {"cluster"},
        "distributed": {"cluster"},
    }
