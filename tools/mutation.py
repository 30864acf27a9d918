"""Mutation testing: plausible one-line bugs, each of which some test must catch.

Each mutant (:data:`MUTANTS` in ``tools/mutants.py``) names a file, an exact snippet
of it (found exactly once, or the run stops: the list is kept up to date with the code),
its replacement, a one-line description and the fast test files that cover that module.
For each mutant the runner writes the change into a copy of the repository (never the
working tree), runs ``pytest -x`` on those files and records the first failing test, or
SURVIVED. A mutant marked ``equivalent`` (with its one-line argument) changes no
behaviour any test could see; it is run and shown but left out of the score.

    python -m tools.mutation                 # every mutant, 2 workers
    python -m tools.mutation --jobs 1 --only switch-radius-min goal-half-radius
    python -m tools.mutation --full --only braking-no-sqrt   # whole suite, every failure
    python -m tools.mutation --list

Exit status 1 when fewer than 95 % of the non-equivalent mutants are killed.

numba's cache: the repository is copied once per worker with its ``__pycache__`` (mtimes
kept, so numba's index stamps still match and nothing unchanged is recompiled). Before a
mutant runs, the cache files of the mutated module and of every module importing it
(whose kernels may have inlined the mutated code) are put aside and deleted; after it they
are restored exactly, so the next mutant again starts from the unmutated cache.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import os
import queue
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from tools.mutants import MUTANTS

ROOT = Path(__file__).resolve().parents[1]

#: Our folders and the installed package each one is (pyproject's
#: ``[tool.setuptools.package-dir]``): the modules whose import graph decides which numba
#: caches a mutant touches.
PACKAGE_DIRS = {
    "fuzzygk": "fuzzygk",
    "recorders": "fuzzygk.recorders",
    "viewer": "fuzzygk.viewer",
    "comparison": "fuzzygk.comparison",
    "cli": "fuzzygk.cli",
}
#: Share of non-equivalent mutants that must be killed.
REQUIRED_SCORE = 0.95
COPY_IGNORE = shutil.ignore_patterns(".git", ".pytest_cache", ".ruff_cache", ".hypothesis")


@dataclass
class Outcome:
    mutant: object  # tools.mutants.Mutant
    #: "killed", "timeout", "survived".
    status: str
    #: The first failing test (or "collection" / "timeout"); "" when it survived.
    by: str
    seconds: float
    #: With --full: every failing test.
    failures: tuple[str, ...] = ()


# -- checking the list ---------------------------------------------------------------------
def check_mutants(mutants, root: Path = ROOT) -> list[str]:
    """Problems with the list: unknown files, snippets found zero or several times,
    no-op replacements, duplicate names, missing test files."""
    problems = []
    seen = set()
    for m in mutants:
        if m.name in seen:
            problems.append(f"{m.name}: duplicate name")
        seen.add(m.name)
        path = root / m.file
        if not path.is_file():
            problems.append(f"{m.name}: no file {m.file}")
            continue
        n = path.read_text(encoding="utf-8").count(m.original)
        if n != 1:
            problems.append(f"{m.name}: snippet found {n} times in {m.file}: {m.original!r}")
        if m.original == m.replacement:
            problems.append(f"{m.name}: the replacement is the original")
        for t in m.tests:
            if not (root / t.split("::")[0]).exists():
                problems.append(f"{m.name}: no test file {t}")
        if not m.tests:
            problems.append(f"{m.name}: no tests selected")
    return problems


# -- numba's cache -------------------------------------------------------------------------
def module_of(rel: str) -> str:
    """'fuzzygk/fuzzy/_kernel.py' -> 'fuzzygk.fuzzy._kernel', 'viewer/report.py' ->
    'fuzzygk.viewer.report'."""
    folder, _, rest = rel.removesuffix(".py").partition("/")
    name = ".".join([PACKAGE_DIRS.get(folder, folder), *rest.split("/")])
    return name.removesuffix(".__init__")


def _imports(path: Path, module: str) -> set[str]:
    """The modules of our packages that ``path`` (module ``module``) imports, at its top or
    inside a function (``from . import angles`` gives ``fuzzygk.angles``)."""
    out = set()
    pkg = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = pkg.split(".")[: len(pkg.split(".")) - max(node.level - 1, 0)]
            module = [node.module] if node.module else []
            target = ".".join(base + module) if node.level else node.module
            out.add(target)
            out.update(f"{target}.{a.name}" for a in node.names)
    return {m for m in out if m.split(".")[0] == "fuzzygk"}


def dependents(root: Path, rel: str) -> list[str]:
    """``rel`` and every module of ours that imports it, directly or not (relative paths)."""
    files = {}
    for folder in PACKAGE_DIRS:
        for p in (root / folder).rglob("*.py"):
            r = p.relative_to(root).as_posix()
            files[r] = _imports(p, module_of(r))
    found = {rel}
    changed = True
    while changed:
        changed = False
        for r, imps in files.items():
            if r not in found and any(module_of(f) in imps for f in found):
                found.add(r)
                changed = True
    return sorted(found)


def cache_files(root: Path, rel: str) -> list[Path]:
    """Bytecode and numba cache files of one module (``__pycache__/<stem>.*``)."""
    p = root / rel
    return sorted((p.parent / "__pycache__").glob(f"{p.stem}.*"))


class CacheGuard:
    """Puts the cache files of ``modules`` aside (and deletes them), and restores them."""

    def __init__(self, root: Path, modules: list[str]):
        self.root = root
        self.modules = modules
        self.saved = {f: f.read_bytes() for rel in modules for f in cache_files(root, rel)}
        self.stats = {f: f.stat() for f in self.saved}

    def clear(self) -> None:
        for rel in self.modules:
            for f in cache_files(self.root, rel):
                f.unlink()

    def restore(self) -> None:
        self.clear()
        for f, data in self.saved.items():
            f.write_bytes(data)
            st = self.stats[f]
            os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns))


# -- running -------------------------------------------------------------------------------
def pytest_command(tests, full: bool) -> list[str]:
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rfE"]
    return cmd + ([] if full else ["-x"]) + list(tests)


def run_pytest(copy: Path, tests, timeout: float, full: bool = False):
    """(returncode or None on timeout, output)."""
    # numba's cache beside the sources (__pycache__, which this runner manages), not the
    # digest-named folder of fuzzygk/_numba.py: a mutant there would recompile everything
    env = {**os.environ, "PYTHONPATH": str(copy), "CI": "true", "FUZZYGK_NUMBA_CACHE": "in-tree"}
    env.pop("NUMBA_CACHE_DIR", None)
    try:
        out = subprocess.run(
            pytest_command(tests, full),
            cwd=copy,
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    except subprocess.TimeoutExpired as exc:
        text = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        return None, text
    return out.returncode, out.stdout + out.stderr


def failed_tests(output: str) -> list[str]:
    """The node ids pytest's short summary lists as FAILED or ERROR."""
    return re.findall(r"^(?:FAILED|ERROR) (\S+)", output, re.M)


def apply_and_run(copy: Path, m, timeout: float, full: bool) -> Outcome:
    """Mutate ``m.file`` in ``copy``, run its tests, restore the file and the caches."""
    path = copy / m.file
    original = path.read_bytes()
    st = path.stat()
    text = original.decode("utf-8")
    if text.count(m.original) != 1:  # checked before, but the copy is what counts
        raise RuntimeError(f"{m.name}: snippet not found exactly once in the copy of {m.file}")
    guard = CacheGuard(copy, dependents(copy, m.file))
    t0 = time.perf_counter()
    try:
        guard.clear()
        path.write_text(text.replace(m.original, m.replacement), encoding="utf-8")
        code, output = run_pytest(copy, m.tests, timeout, full)
    finally:
        path.write_bytes(original)
        os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
        guard.restore()
    seconds = time.perf_counter() - t0
    if code is None:
        return Outcome(m, "timeout", "timeout", seconds)
    if code == 0:
        return Outcome(m, "survived", "", seconds)
    fails = failed_tests(output)
    if code == 5 or (code not in (1, 2) and not (code == 3 and fails)):
        raise RuntimeError(f"{m.name}: pytest exited {code}:\n{output[-3000:]}")
    return Outcome(m, "killed", fails[0] if fails else "collection", seconds, tuple(fails))


def link_subpackages(copy: Path) -> None:
    """Make ``fuzzygk.viewer`` and the other mapped folders of ``copy`` importable from
    the copy's own ``fuzzygk/`` (a link ``fuzzygk/viewer -> ../viewer``): with
    ``PYTHONPATH=copy`` alone, the editable install's finder would resolve them to the
    working tree, and a mutant there would never run."""
    for folder, package in PACKAGE_DIRS.items():
        if folder != "fuzzygk":
            link = copy / "fuzzygk" / package.rpartition(".")[2]
            if not link.exists():
                link.symlink_to(Path("..") / folder, target_is_directory=True)


def make_copies(n: int, base: Path) -> list[Path]:
    copies = []
    for k in range(n):
        dst = base / f"repo{k}"
        shutil.copytree(ROOT, dst, symlinks=True, ignore=COPY_IGNORE)
        link_subpackages(dst)
        copies.append(dst)
    return copies


def baseline(copy: Path, mutants, timeout: float) -> float:
    """Run every selected test unmutated (they must pass); returns the seconds taken."""
    tests = sorted({t for m in mutants for t in m.tests})
    t0 = time.perf_counter()
    code, output = run_pytest(copy, tests, timeout * 4)
    if code != 0:
        raise SystemExit(f"the selected tests fail without any mutant:\n{output[-4000:]}")
    return time.perf_counter() - t0


def run_all(mutants, jobs: int, timeout: float, full: bool, progress=print):
    with tempfile.TemporaryDirectory(prefix="fuzzygk-mutation-") as tmp:
        copies = make_copies(jobs, Path(tmp))
        base_seconds = baseline(copies[0], mutants, timeout)
        progress(f"baseline: the selected tests pass unmutated ({base_seconds:.1f} s)")
        free: queue.Queue = queue.Queue()
        for c in copies:
            free.put(c)
        lock = threading.Lock()

        def one(m):
            copy = free.get()
            try:
                o = apply_and_run(copy, m, timeout, full)
            finally:
                free.put(copy)
            with lock:
                progress(f"  {o.status:8s} {m.name:34s} {o.seconds:6.1f} s  {o.by}")
            return o

        with ThreadPoolExecutor(max_workers=jobs) as pool:
            return list(pool.map(one, mutants)), base_seconds


# -- report --------------------------------------------------------------------------------
def table(outcomes) -> str:
    rows = ["| mutant | file | description | killed by | s |", "|---|---|---|---|---|"]
    for o in outcomes:
        m = o.mutant
        if m.equivalent:
            by = f"equivalent ({'killed by ' + o.by if o.status != 'survived' else 'survived'})"
        else:
            by = {"survived": "**SURVIVED**", "timeout": "timeout"}.get(o.status, o.by)
        cells = (m.name, m.file, m.description, by, f"{o.seconds:.1f}")
        rows.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(rows)


def score(outcomes) -> tuple[int, int]:
    """(killed, total) over the non-equivalent mutants (a timeout counts as killed)."""
    counted = [o for o in outcomes if not o.mutant.equivalent]
    return sum(o.status != "survived" for o in counted), len(counted)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--jobs", type=int, default=2, help="copies run in parallel (default 2)")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="run only these mutants")
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per mutant")
    ap.add_argument(
        "--full", action="store_true", help="run the whole suite per mutant, list all failures"
    )
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    args = ap.parse_args(argv)
    problems = check_mutants(MUTANTS)
    if problems:
        print("the mutant list is out of date:\n  " + "\n  ".join(problems), file=sys.stderr)
        return 2
    mutants = list(MUTANTS)
    if args.only:
        unknown = set(args.only) - {m.name for m in mutants}
        if unknown:
            print(f"unknown mutants: {', '.join(sorted(unknown))}", file=sys.stderr)
            return 2
        mutants = [m for m in mutants if m.name in args.only]
    if args.full:
        mutants = [dataclasses.replace(m, tests=("tests",)) for m in mutants]
    if args.list:
        for m in mutants:
            print(f"{m.name:34s} {m.file:36s} {m.description}")
        return 0
    t0 = time.perf_counter()
    outcomes, _ = run_all(mutants, max(1, args.jobs), args.timeout, args.full)
    total = time.perf_counter() - t0
    print()
    print(table(outcomes))
    if args.full:
        for o in outcomes:
            print(f"\n{o.mutant.name}: {len(o.failures)} failing tests")
            for f in o.failures:
                print(f"  {f}")
    killed, n = score(outcomes)
    print(
        f"\nkilled {killed}/{n} = {killed / max(n, 1):.1%} "
        f"({len(outcomes) - n} equivalent, shown but not counted); "
        f"{total:.0f} s with {args.jobs} worker(s)"
    )
    for o in outcomes:
        if o.mutant.equivalent and o.status != "survived":
            print(f"warning: {o.mutant.name} is marked equivalent but was killed by {o.by}")
    return 0 if n == 0 or killed / n >= REQUIRED_SCORE else 1


if __name__ == "__main__":
    sys.exit(main())
