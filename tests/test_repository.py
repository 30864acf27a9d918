"""The tests, benchmarks and tools run from any checkout: no absolute path in them, and no skip
but for an optional extra, with its reason."""

from __future__ import annotations

import ast
import re

from tests.conftest import REPO

FILES = sorted(
    p
    for folder in ("tests", "benchmarks", "tools", "examples")
    for p in (REPO / folder).rglob("*.py")
    if "__pycache__" not in p.parts
)
#: The start of an absolute path on the machines this runs on (POSIX roots, a drive letter).
ABSOLUTE = re.compile(r"^(/(work|home|root|tmp|mnt|opt|srv|Users|var|usr)(/|$)|[A-Za-z]:[\\/])")


def _strings(path):
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            yield node.lineno, node.value


def _calls(path):
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            yield node, ast.unparse(node.func)
        elif isinstance(node, ast.Attribute) and ast.unparse(node).endswith(
            ("mark.skip", "mark.skipif")
        ):
            yield node, ast.unparse(node)


def test_the_files_are_found():
    names = {p.relative_to(REPO).as_posix() for p in FILES}
    assert {
        "tests/conftest.py",
        "tools/mutation.py",
        "benchmarks/bench_plan.py",
        "examples/plan_record_analyze.py",
    } <= names


def test_no_absolute_path():
    found = [
        f"{p.relative_to(REPO)}:{line}: {s!r}"
        for p in FILES
        for line, s in _strings(p)
        if ABSOLUTE.match(s)
    ]
    assert found == []


def test_the_pattern_finds_absolute_paths():
    root = "/"  # split, so that this file holds no absolute path itself
    assert ABSOLUTE.match(root + "work/shared/data") and ABSOLUTE.match("C:" + "\\data")
    assert not ABSOLUTE.match("/planner/steps") and not ABSOLUTE.match("maps/env1.yaml")


def test_skips_only_for_optional_extras_with_their_reason():
    skips = []
    for path in FILES:
        for node, name in _calls(path):
            if name.endswith(("mark.skip", "mark.skipif")) or name in ("pytest.skip", "skip"):
                skips.append(f"{path.name}: {name}")
            elif name == "pytest.importorskip":
                reason = {k.arg: k.value for k in node.keywords}.get("reason")
                assert reason is not None, f"{path.name}: importorskip without a reason"
                skips.append(f"importorskip {ast.unparse(node.args[0])}")
    assert skips and set(skips) == {"importorskip 'ompl'"}, skips


#: Words that tell history (which issue, session or stop a thing came from): they belong in
#: commit messages, not in the guide, the docs pages, docstrings or comments.
HISTORY = re.compile(r"\b(?:issue|session|stop)s? #?\d+\b|\bthis session\b", re.IGNORECASE)
#: Where the project speaks to its readers: the guide, the docs pages and every Python file.
WRITTEN = sorted(
    {REPO / "README.md"}
    | set((REPO / "docs").rglob("*.md"))
    | {
        p
        for folder in ("fuzzygk", "recorders", "viewer", "comparison", "cli", "tests", "tools")
        for p in (REPO / folder).rglob("*.py")
        if "__pycache__" not in p.parts
    }
    | set(FILES)
)


def test_no_page_docstring_or_comment_tells_history():
    found = [
        f"{p.relative_to(REPO)}:{n}: {line.strip()[:80]}"
        for p in WRITTEN
        for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
        if HISTORY.search(line) and p != REPO / "tests" / "test_repository.py"
    ]
    assert found == []


def test_the_history_pattern_finds_history():
    for text in ("as in issue 10", "Stop 19 landed", "(issues #3)", "from this session on"):
        assert HISTORY.search(text), text
    for text in ("Table 2", "stop_steps 80", "the issue with 10 cells", "stops at 3"):
        assert not HISTORY.search(text), text
