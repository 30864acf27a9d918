"""What ``pip install`` puts into an environment: the wheel of the committed tree, installed
into a fresh venv, holds only the ``fuzzygk`` name, every module and package data file of
the repository's product folders, and the ``fuzzygk`` command.

The wheel is built from ``git archive HEAD`` (untracked and uncommitted files do not count,
as in a clean clone) by ``pip wheel`` with build isolation (setuptools comes from the
package index, as ``[build-system]`` asks).
"""

from __future__ import annotations

import ast
import fnmatch
import subprocess
import sys
import sysconfig
import tarfile
import tomllib
import zipfile
from pathlib import Path, PurePosixPath

from tests.conftest import REPO


def _run(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess:
    done = subprocess.run(
        [str(a) for a in args], capture_output=True, text=True, cwd=cwd, timeout=600
    )
    assert done.returncode == 0, f"{' '.join(map(str, args))}:\n{done.stdout}\n{done.stderr}"
    return done


def _clean_tree(dest: Path) -> Path:
    """The committed tree (HEAD) of the repository, extracted into ``dest``."""
    archive = dest / "head.tar"
    _run("git", "-C", REPO, "archive", "--format=tar", "-o", archive, "HEAD")
    tree = dest / "tree"
    with tarfile.open(archive) as tar:
        tar.extractall(tree, filter="data")
    return tree


def _wheel_paths(tree: Path) -> dict[str, str]:
    """Path in the wheel -> path in ``tree``, for every file of the product folders
    (``[tool.setuptools.package-dir]``)."""
    setuptools = tomllib.loads((tree / "pyproject.toml").read_text("utf-8"))["tool"]["setuptools"]
    expected = {}
    for package, folder in setuptools["package-dir"].items():
        root = tree / folder
        for path in root.rglob("*"):
            if path.is_file() and "__pycache__" not in path.parts:
                rel = path.relative_to(root).as_posix()
                expected[f"{package.replace('.', '/')}/{rel}"] = f"{folder}/{rel}"
    return expected


def _read_resources(tree: Path, folders) -> set[str]:
    """The files the product reads with ``resources.files("pkg").joinpath("name")``, as
    paths in the wheel."""
    found = set()
    for folder in folders:
        for path in (tree / folder).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text("utf-8"))):
                call = node
                if not (
                    isinstance(call, ast.Call)
                    and isinstance(call.func, ast.Attribute)
                    and call.func.attr == "joinpath"
                    and isinstance(call.func.value, ast.Call)
                    and getattr(call.func.value.func, "attr", None) == "files"
                ):
                    continue
                package = call.func.value.args[0]
                if isinstance(package, ast.Constant) and all(
                    isinstance(a, ast.Constant) for a in call.args
                ):
                    parts = [package.value.replace(".", "/"), *(a.value for a in call.args)]
                    found.add("/".join(parts))
    return found


def _glob_match(path: str, pattern: str) -> bool:
    """``path`` matches ``pattern`` as a glob: ``*`` stays within one folder."""
    parts, wanted = path.split("/"), pattern.split("/")
    return len(parts) == len(wanted) and all(map(fnmatch.fnmatchcase, parts, wanted))


def test_a_glob_stays_in_its_folder():
    assert _glob_match("fuzzygk/fuzzy/rulebase.toml", "fuzzygk/fuzzy/*.toml")
    assert not _glob_match("fuzzygk/fuzzy/rulebase.toml", "fuzzygk/*.toml")


def test_the_wheel_installs_only_fuzzygk(tmp_path):
    tree = _clean_tree(tmp_path)
    wheels = tmp_path / "wheels"
    _run(sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", wheels, tree)
    (wheel,) = wheels.glob("fuzzygk-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())

    # every module, subpackage and data file of the product folders, and nothing else
    expected = _wheel_paths(tree)
    missing = sorted(f"{expected[p]} (as {p})" for p in set(expected) - names)
    assert not missing, "files of the product folders missing from the wheel:\n" + "\n".join(
        missing
    )
    packages = {str(PurePosixPath(p).parent) for p in names if p.endswith("/__init__.py")}
    folders = {str(PurePosixPath(p).parent) for p in expected if p.endswith("/__init__.py")}
    assert packages == folders
    dist_info = {p.split("/")[0] for p in names if ".dist-info/" in p}
    assert {p.split("/")[0] for p in names} == {"fuzzygk", *dist_info}
    assert len(dist_info) == 1 and dist_info.pop().startswith("fuzzygk-")
    assert set(names) - set(expected) == {p for p in names if ".dist-info/" in p}

    # every package-data pattern ships a file, and every resource the code reads is shipped
    setuptools = tomllib.loads((tree / "pyproject.toml").read_text("utf-8"))["tool"]["setuptools"]
    for package, patterns in setuptools["package-data"].items():
        for pattern in patterns:
            full = f"{package.replace('.', '/')}/{pattern}"
            shipped = [n for n in names if _glob_match(n, full)]
            assert shipped, f"package-data {package}: {pattern} ships nothing"
    read = _read_resources(tree, setuptools["package-dir"].values())
    assert read and read <= names, sorted(read - names)

    # a fresh venv gets the package, its metadata and the command, nothing else
    venv = tmp_path / "venv"
    _run(sys.executable, "-m", "venv", "--without-pip", venv)
    bin_dir = venv / ("Scripts" if sys.platform == "win32" else "bin")
    python = next(p for p in (bin_dir / "python", bin_dir / "python.exe") if p.exists())
    scheme = {"base": str(venv), "platbase": str(venv)}
    site = Path(sysconfig.get_path("purelib", vars=scheme))
    before_site = {p.name for p in site.iterdir()} if site.exists() else set()
    before_bin = {p.name for p in bin_dir.iterdir()}
    _run(sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-deps", wheel)
    added = {p.name for p in site.iterdir()} - before_site - {"__pycache__"}
    assert {n for n in added if not n.endswith(".dist-info")} == {"fuzzygk"}, sorted(added)
    name, version = wheel.name.split("-")[:2]
    assert {n for n in added if n.endswith(".dist-info")} == {f"{name}-{version}.dist-info"}
    assert {p.name for p in bin_dir.iterdir()} - before_bin in ({"fuzzygk"}, {"fuzzygk.exe"})
