"""The layers of the product, proven on its import graph.

Every module of the installed packages (``fuzzygk``, ``fuzzygk.recorders``,
``fuzzygk.viewer``, ``fuzzygk.comparison``, ``fuzzygk.cli``, mapped from the repository's
folders by ``[tool.setuptools.package-dir]``) is read with :mod:`ast`. Its arrows are

* ``import a.b`` and ``from a import b`` (relative ones resolved) anywhere in the module,
  inside functions too: ``from pkg import name`` points to ``pkg.name`` when that is a
  module, else to ``pkg``;
* every string constant that equals the name of one of the project's modules (the names
  given to :func:`importlib.import_module`, the CLI's table of subcommands), except the
  packages that contain the module (imported before it: ``importlib.resources.files``);
* a relative constant given to ``importlib.import_module`` (``".x"``), and, in a module
  that calls ``importlib.import_module`` on a computed relative name, every string constant
  that names a module of its own package (a package's lazy ``__getattr__`` table).

The implicit arrow from a module to the packages that contain it (Python imports parents
first) is not an arrow. The layers, bottom to top, are the core (every ``fuzzygk.*`` module
outside the subpackages below), ``fuzzygk.recorders``, ``fuzzygk.viewer``,
``fuzzygk.comparison`` and ``fuzzygk.cli``: an arrow points down or inside its layer, and no
modules import each other in a circle (a strongly connected component of more than one
module), inside a package too.
"""

from __future__ import annotations

import ast
import tomllib
from collections import defaultdict
from pathlib import Path
from typing import NamedTuple

from tests.conftest import REPO

#: The layers, bottom to top: a module belongs to the last whose prefix it has.
LAYERS = (
    "fuzzygk",
    "fuzzygk.recorders",
    "fuzzygk.viewer",
    "fuzzygk.comparison",
    "fuzzygk.cli",
)


class Arrow(NamedTuple):
    """``source`` imports ``target``, at ``path:line``."""

    source: str
    target: str
    path: Path
    line: int


def shown(a: Arrow) -> str:
    """``path:line: source -> target``, as an error message lists it."""
    return f"{a.path}:{a.line}: {a.source} -> {a.target}"


def package_roots(pyproject: Path) -> dict[str, Path]:
    """Installed package name -> its folder, from ``[tool.setuptools.package-dir]``."""
    table = tomllib.loads(pyproject.read_text(encoding="utf-8"))
    mapping = table["tool"]["setuptools"]["package-dir"]
    return {name: pyproject.parent / folder for name, folder in mapping.items()}


def find_modules(roots: dict[str, Path]) -> dict[str, Path]:
    """Module name -> file, for every ``.py`` file of every package under ``roots`` (a folder
    is a package when it holds ``__init__.py``; a more specific root wins)."""
    modules: dict[str, Path] = {}
    for package, folder in sorted(roots.items(), key=lambda kv: kv[0].count(".")):
        for init in sorted(folder.rglob("__init__.py")):
            parts = init.parent.relative_to(folder).parts
            if not all(
                (folder.joinpath(*parts[:i]) / "__init__.py").exists() for i in range(len(parts))
            ):
                continue  # a folder with __init__.py below a plain folder is not a package
            name = ".".join((package, *parts))
            modules[name] = init
            for path in sorted(init.parent.glob("*.py")):
                if path.name != "__init__.py":
                    modules[f"{name}.{path.stem}"] = path
    return modules


def _resolve(module: str, is_package: bool, level: int, name: str | None) -> str:
    """The absolute name of ``from {'.' * level}{name} import ...`` written in ``module``."""
    if level == 0:
        return name or ""
    parts = module.split(".")
    base = parts if is_package else parts[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join([*base, name] if name else base)


def _known(name: str, modules: dict[str, Path]) -> str | None:
    """``name`` or its longest prefix that is a project module (None outside the project)."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        candidate = ".".join(parts[:i])
        if candidate in modules:
            return candidate
    return None


def _is_import_module(call: ast.Call) -> bool:
    func = call.func
    if isinstance(func, ast.Attribute):
        return func.attr == "import_module"
    return isinstance(func, ast.Name) and func.id == "import_module"


def module_arrows(name: str, path: Path, modules: dict[str, Path]) -> list[Arrow]:
    """The arrows out of module ``name`` (its file ``path``), self-arrows left out."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_package = path.name == "__init__.py"
    package = name if is_package else name.rpartition(".")[0]
    found: list[tuple[str, int]] = []
    strings: list[ast.Constant] = []
    computed_relative = False
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(name, is_package, node.level, node.module)
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.append((sub if sub in modules else base, node.lineno))
        elif isinstance(node, ast.Call) and _is_import_module(node) and node.args:
            first = node.args[0]
            if isinstance(first, ast.Constant) and isinstance(first.value, str):
                if first.value.startswith("."):
                    level = len(first.value) - len(first.value.lstrip("."))
                    rest = first.value[level:] or None
                    found.append((_resolve(name, is_package, level, rest), node.lineno))
            elif isinstance(first, ast.JoinedStr) and _starts_with_dot(first):
                computed_relative = True
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            strings.append(node)
    ancestors = {name.rsplit(".", i)[0] for i in range(1, name.count(".") + 1)}
    for const in strings:
        if const.value in ancestors:
            continue  # a package named by string is imported already (importlib.resources)
        if const.value in modules:
            found.append((const.value, const.lineno))
        elif computed_relative and f"{package}.{const.value}" in modules:
            found.append((f"{package}.{const.value}", const.lineno))
    arrows = []
    for target, line in found:
        known = _known(target, modules)
        if known is not None and known != name:
            arrows.append(Arrow(name, known, path, line))
    return sorted(set(arrows), key=lambda a: (a.line, a.target))


def _starts_with_dot(text: ast.JoinedStr) -> bool:
    head = text.values[0] if text.values else None
    return isinstance(head, ast.Constant) and str(head.value).startswith(".")


def import_graph(modules: dict[str, Path]) -> list[Arrow]:
    """Every arrow between the modules of ``modules``."""
    return [a for name, path in sorted(modules.items()) for a in module_arrows(name, path, modules)]


def layer(module: str) -> int:
    """The index in :data:`LAYERS` of the layer that ``module`` belongs to."""
    return max(i for i, p in enumerate(LAYERS) if module == p or module.startswith(p + "."))


def upward(arrows: list[Arrow]) -> list[Arrow]:
    """The arrows from a lower layer to a higher one."""
    return [a for a in arrows if layer(a.target) > layer(a.source)]


def circles(arrows: list[Arrow]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    graph: dict[str, set[str]] = defaultdict(set)
    for a in arrows:
        graph[a.source].add(a.target)
        graph.setdefault(a.target, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        top = stack.pop()
                        on_stack.discard(top)
                        component.append(top)
                        if top == node:
                            break
                    if len(component) > 1:
                        found.append(sorted(component))
            elif child not in index:
                index[child] = low[child] = len(index)
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(graph[child]))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return sorted(found)


def circle_arrows(arrows: list[Arrow]) -> list[Arrow]:
    """The arrows that run inside one of the :func:`circles`."""
    member = {m: i for i, component in enumerate(circles(arrows)) for m in component}
    return [
        a for a in arrows if a.source in member and member[a.source] == member.get(a.target, -1)
    ]


def violations(roots: dict[str, Path]) -> tuple[list[Arrow], list[Arrow]]:
    """The upward arrows and the arrows inside circles of the packages under ``roots``."""
    arrows = import_graph(find_modules(roots))
    return upward(arrows), circle_arrows(arrows)


def package_of(module: str) -> str:
    """The layer's package of ``module`` (its entry of :data:`LAYERS`)."""
    return LAYERS[layer(module)]


def arrow_counts(arrows: list[Arrow]) -> dict[tuple[str, str], int]:
    """(from-package, to-package) -> the number of module pairs between them, across
    packages only."""
    pairs = {(a.source, a.target) for a in arrows}
    counts: dict[tuple[str, str], int] = defaultdict(int)
    for source, target in pairs:
        if package_of(source) != package_of(target):
            counts[package_of(source), package_of(target)] += 1
    return dict(sorted(counts.items()))


def _report(title: str, arrows: list[Arrow]) -> str:
    return f"{title}:\n" + "\n".join(f"  {shown(a)}" for a in arrows)


# --- the product -------------------------------------------------------------------------


def _product() -> dict[str, Path]:
    return package_roots(REPO / "pyproject.toml")


def test_every_installed_package_is_read():
    modules = find_modules(_product())
    assert set(LAYERS) <= set(modules)
    assert {"fuzzygk.planner", "fuzzygk.recorders.codec", "fuzzygk.cli.bench"} <= set(modules)


def test_no_arrow_points_up():
    up, _ = violations(_product())
    assert not up, _report("imports of a higher layer", up)


def test_no_modules_import_each_other_in_a_circle():
    _, around = violations(_product())
    assert not around, _report("imports in a circle", around)


# --- the checker catches planted defects ---------------------------------------------------


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")


def _fake_tree(tmp_path: Path, files: dict[str, str]) -> dict[str, Path]:
    base = {
        "core/__init__.py": "",
        "core/maps.py": "",
        "rec/__init__.py": "",
        "rec/outputs.py": "from fuzzygk import maps\n",
        "cmd/__init__.py": "",
    }
    _write(tmp_path, {**base, **files})
    return {
        "fuzzygk": tmp_path / "core",
        "fuzzygk.recorders": tmp_path / "rec",
        "fuzzygk.cli": tmp_path / "cmd",
    }


def test_a_clean_tree_passes(tmp_path):
    roots = _fake_tree(tmp_path, {"cmd/plan.py": "from ..recorders.outputs import atomic\n"})
    assert violations(roots) == ([], [])
    arrows = import_graph(find_modules(roots))
    assert {(a.source, a.target) for a in arrows} == {
        ("fuzzygk.recorders.outputs", "fuzzygk.maps"),
        ("fuzzygk.cli.plan", "fuzzygk.recorders.outputs"),
    }


def test_a_core_module_importing_the_recorders_is_caught(tmp_path):
    roots = _fake_tree(
        tmp_path,
        {"core/scenario.py": "import json\n\n\ndef f():\n    import fuzzygk.recorders.outputs\n"},
    )
    up, around = violations(roots)
    path = tmp_path / "core" / "scenario.py"
    assert [shown(a) for a in up] == [f"{path}:5: fuzzygk.scenario -> fuzzygk.recorders.outputs"]
    assert around == []


def test_two_modules_importing_each_other_lazily_are_caught(tmp_path):
    roots = _fake_tree(
        tmp_path,
        {
            "rec/a.py": "def f():\n    from . import b\n",
            "rec/b.py": "def g():\n    from fuzzygk.recorders.a import f\n",
        },
    )
    up, around = violations(roots)
    assert up == []
    assert {(a.source, a.target, a.line) for a in around} == {
        ("fuzzygk.recorders.a", "fuzzygk.recorders.b", 2),
        ("fuzzygk.recorders.b", "fuzzygk.recorders.a", 2),
    }


def test_a_module_name_given_to_importlib_is_an_arrow(tmp_path):
    roots = _fake_tree(
        tmp_path,
        {
            "core/commands.py": (
                "import importlib\n\nTABLE = {'plan': 'fuzzygk.cli.plan'}\n\n\n"
                "def run():\n    return importlib.import_module('fuzzygk.recorders')\n"
            ),
            "cmd/plan.py": "",
        },
    )
    up, _ = violations(roots)
    assert {(a.source, a.target, a.line) for a in up} == {
        ("fuzzygk.commands", "fuzzygk.cli.plan", 3),
        ("fuzzygk.commands", "fuzzygk.recorders", 7),
    }


def test_a_lazy_package_table_closes_a_circle(tmp_path):
    """A package whose ``__getattr__`` imports its submodules by a computed relative name,
    and a submodule that imports a name from the package: a circle."""
    roots = _fake_tree(
        tmp_path,
        {
            "rec/__init__.py": (
                "import importlib\n\n_EXPORTS = {'atomic': 'outputs'}\n\n\n"
                "def __getattr__(name):\n"
                "    return importlib.import_module(f'.{_EXPORTS[name]}', __name__)\n"
            ),
            "rec/outputs.py": "def f():\n    from fuzzygk.recorders import atomic\n",
        },
    )
    _, around = violations(roots)
    assert {(a.source, a.target) for a in around} == {
        ("fuzzygk.recorders", "fuzzygk.recorders.outputs"),
        ("fuzzygk.recorders.outputs", "fuzzygk.recorders"),
    }


def test_a_submodule_importing_its_own_package_is_no_circle(tmp_path):
    """The implicit arrow from a module to the packages that contain it does not count; an
    ``__init__`` that re-exports its own submodules is an arrow down."""
    roots = _fake_tree(
        tmp_path,
        {
            "rec/__init__.py": "from .outputs import atomic\n",
            "rec/outputs.py": "import fuzzygk.maps\n\natomic = 1\n",
        },
    )
    assert violations(roots) == ([], [])
