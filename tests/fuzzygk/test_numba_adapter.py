"""numba without surprises (fuzzygk/_numba.py), each in a fresh interpreter: the first run of
``fuzzygk plan`` says at once that it compiles and shows each kernel, a warm run is quiet; a
user's own cached function is cached where numba puts it and numba's configuration is left
alone; without numba's private names every kernel of the package gets plain ``cache=True``,
and those of a plan compile, plan its golden and load from numba's cache in the next
interpreter.

Two cold compiles in all (the first and the last test), each of the reactive planner's
kernels (about a third of those a plan with the guide search compiles, and of its time).
The fallback is the same per kernel (numba's own ``enable_caching``), so one plan's kernels
show that compiling, saving and loading work with it; every other kernel is checked for
numba's plain cache, and is compiled and compared with its reference by the rest of the
suite."""

from __future__ import annotations

import json
import os
import pty
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import MAPS, REPO

#: The reactive planner (no guide search): a third of the kernels a guided plan compiles.
PLAN = [sys.executable, "-m", "fuzzygk.cli", "plan", str(MAPS / "env1.yaml"), "--reactive"]
PLAN += ["--rows", "0"]
NUMBA_SETTINGS = (
    "NUMBA_CACHE_DIR",
    "NUMBA_CPU_NAME",
    "NUMBA_CPU_FEATURES",
    "NUMBA_CACHE_LOCATOR_CLASSES",
    "FUZZYGK_NUMBA_CACHE",
)


@pytest.fixture(scope="module")
def home(tmp_path_factory) -> Path:
    """An ``XDG_CACHE_HOME`` of this module's own: empty at first, filled by the first run."""
    return tmp_path_factory.mktemp("xdg")


def _env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in NUMBA_SETTINGS}
    return {**env, **extra}


def _child(code: str, argv: list[str], cwd: Path, **env) -> dict:
    """Run ``code`` in a fresh interpreter: the JSON of its last line of output."""
    done = subprocess.run(
        [sys.executable, "-c", code, *argv],
        env=_env(**env),
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def _on_a_terminal(cmd, env, cwd) -> tuple[int, list[tuple[float, str]]]:
    """Run ``cmd`` with its stderr on a pseudo-terminal: its exit code and what it wrote
    there, each piece with the seconds since the start."""
    master, slave = pty.openpty()
    start = time.perf_counter()
    child = subprocess.Popen(
        cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave, env=env, cwd=cwd
    )
    os.close(slave)
    pieces = []
    try:
        while chunk := os.read(master, 4096):
            pieces.append((time.perf_counter() - start, chunk.decode(errors="replace")))
    except OSError:  # the child closed the terminal
        pass
    finally:
        os.close(master)
    return child.wait(timeout=600), pieces


def test_a_cold_cache_says_it_compiles_at_once_and_shows_progress_a_warm_one_is_quiet(
    home, tmp_path
):
    env = _env(XDG_CACHE_HOME=str(home))
    code, pieces = _on_a_terminal(PLAN, env, tmp_path)
    text = "".join(p for _, p in pieces)
    assert code == 0, text[-3000:]
    notice = re.search(r"fuzzygk: compiling the numba kernels for this machine \(first run", text)
    assert notice, text[:3000]
    assert f"cached in {home / 'fuzzygk-numba'}" in text
    progress = re.findall(r"\[(\d+), \d+ s\] ([\w.]+)", text)
    assert len(progress) >= 10 and notice.start() < text.index("[1, ")
    # said at once: before the first kernel compiles, long before the run ends
    said = next(t for t, p in pieces if "compiling the numba" in p)
    assert said < pieces[-1][0] / 2
    names = {name for _, name in progress}
    assert {"angles.difference", "fuzzy._kernel.evaluate_packed"} <= names, sorted(names)
    assert [int(n) for n, _ in progress] == list(range(1, len(progress) + 1))
    assert f"{len(progress)} kernels compiled in" in text
    kernels = list((home / "fuzzygk-numba").glob("*/fuzzygk/*.nbi"))
    assert len(kernels) >= 10
    code, pieces = _on_a_terminal(PLAN, env, tmp_path)
    text = "".join(p for _, p in pieces)
    assert code == 0 and "compiling" not in text and "[1, " not in text, text[-3000:]


USER_CHILD = """
import json, sys
import numba
settings = lambda: [numba.config.CACHE_DIR, numba.config.CPU_NAME, numba.config.CPU_FEATURES]
before = settings()
from fuzzygk import _numba
from fuzzygk.cli import main
assert main(sys.argv[1:]) == 0
import usermod
assert usermod.add_one(1) == 2
print(json.dumps({"before": before, "after": settings(), "ours": str(_numba.cache_folder()),
                  "user": usermod.add_one._cache._cache_path}))
"""


def test_a_users_own_cached_function_is_cached_where_numba_puts_it(home, tmp_path):
    (tmp_path / "usermod.py").write_text(
        "import numba\n\n\n@numba.njit(cache=True)\ndef add_one(x):\n    return x + 1\n"
    )
    got = _child(USER_CHILD, PLAN[3:], tmp_path, XDG_CACHE_HOME=str(home))
    assert got["after"] == got["before"] == ["", None, None]
    # numba's own choice for a module beside which it can write: __pycache__
    assert got["user"] == str(tmp_path / "__pycache__")
    assert list((tmp_path / "__pycache__").glob("usermod.add_one-*.nbi"))
    assert Path(got["ours"]).parent == home / "fuzzygk-numba"
    assert not list(Path(got["ours"]).rglob("usermod*"))


#: numba without the private names fuzzygk/_numba.py takes, as another numba would be.
NO_PRIVATE_NAMES = """
import json, sys
import numba.core, numba.core.caching as caching
import numba.core.ccallback, numba.experimental  # numba's own importers of these names, first
for name in ("_CacheLocator", "CacheImpl", "CompileResultCacheImpl", "FunctionCache"):
    delattr(caching, name)
# numba's event API, gone for an importer (numba's own modules hold it already)
del numba.core.event
sys.modules["numba.core.event"] = None
import importlib
from pathlib import Path
from numba.core.registry import CPUDispatcher
from fuzzygk import _numba
from tests import golden
spec = next(s for s in golden.case_specs() if s["name"] == "mk-reactive")


def kernels():
    # every kernel of the package: the modules below its folders that mention njit
    found = {}
    for package in ("fuzzygk", "fuzzygk.comparison", "fuzzygk.recorders"):
        root = Path(importlib.import_module(package).__path__[0])
        for f in sorted(root.rglob("*.py")):
            if f.name != "_numba.py" and b"njit" in f.read_bytes():
                parts = f.relative_to(root).with_suffix("").parts
                module = importlib.import_module(".".join((package, *parts)))
                for d in vars(module).values():
                    if isinstance(d, CPUDispatcher) and d.py_func.__module__ == module.__name__:
                        found[f"{module.__name__}.{d.py_func.__qualname__}"] = d
    return found
"""

NO_PRIVATE_NAMES_CHILD = (
    NO_PRIVATE_NAMES
    + """
seen = []
with _numba.watch_compiles(seen.append):  # without numba's event API: nothing seen
    problems = golden.differences(spec, *golden.run(spec))
found = kernels()
print(json.dumps({"folder": str(_numba.cache_folder()), "problems": problems, "seen": seen,
                  "kernels": {k: [type(d._cache).__module__, type(d._cache).__name__,
                                  d.stats.cache_path, d.py_func.__code__.co_filename,
                                  sum(d.stats.cache_misses.values())]
                              for k, d in found.items()}}))
"""
)

#: The next interpreter: the plan's kernels load from numba's cache, none compiles.
LOAD_CHILD = (
    NO_PRIVATE_NAMES
    + """
problems = golden.differences(spec, *golden.run(spec))
found = kernels()
print(json.dumps({"problems": problems,
                  "hits": sum(sum(d.stats.cache_hits.values()) for d in found.values()),
                  "misses": sum(sum(d.stats.cache_misses.values()) for d in found.values())}))
"""
)


def test_without_numbas_private_names_the_kernels_get_plain_cache_and_plan_the_golden(
    tmp_path,
):
    cache = tmp_path / "numba"
    got = _child(NO_PRIVATE_NAMES_CHILD, [], REPO, NUMBA_CACHE_DIR=str(cache))
    assert got["problems"] == [] and got["seen"] == [] and got["folder"] == "None"
    kernels = got["kernels"]
    packages = {k.rpartition(".")[0].rpartition(".")[0] for k in kernels}
    assert {"fuzzygk", "fuzzygk.fuzzy", "fuzzygk.comparison.baselines"} <= packages, packages
    assert "fuzzygk.recorders" in packages and len(kernels) >= 80, sorted(kernels)
    for name, (module, kind, path, source, _) in kernels.items():
        assert (module, kind) == ("numba.core.caching", "FunctionCache"), name
        # numba's plain cache=True under NUMBA_CACHE_DIR: its own folder per source folder
        assert Path(path).parent == cache, (name, path)
        assert Path(path).name.startswith(Path(source).parent.name + "_"), (name, path)
    compiled = [k for k, v in kernels.items() if v[4]]
    assert {"fuzzygk.angles.difference", "fuzzygk.fuzzy._kernel.evaluate_packed"} <= set(compiled)
    assert len(compiled) >= 20, compiled
    for name in compiled:  # each compiled kernel's index is where numba looks for it
        path, qualname = Path(kernels[name][2]), name.rpartition(".")[2]
        module = Path(kernels[name][3]).stem
        assert list(path.glob(f"{module}.{qualname}-*.nbi")), name
    assert not (cache / "fuzzygk").exists()
    # the next interpreter: the kernels the plan calls load (the kernels they call come
    # with them), and none compiles
    got = _child(LOAD_CHILD, [], REPO, NUMBA_CACHE_DIR=str(cache))
    assert got["problems"] == [] and got["misses"] == 0 and got["hits"] > 0, got
