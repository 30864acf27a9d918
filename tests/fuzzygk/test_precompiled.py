"""The shipped pre-compiled kernels (fuzzygk/_precompiled, fuzzygk/_numba.py): built from the
current sources, loaded by a fresh clone with an empty cache without compiling, planning the
golden traces; left alone on any mismatch."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tarfile

from fuzzygk import _numba
from tests.conftest import REPO

REBUILD = "python benchmarks/precompile.py"

#: Run in a child process: which kernels compile while the golden cases are planned.
GOLDEN_CHILD = """
import json
from numba.core import event
with event.install_recorder("numba:compile") as rec:
    from fuzzygk import _numba
    from tests import golden
    problems = []
    for spec in golden.case_specs():
        problems += golden.differences(spec, *golden.run(spec))
compiled = {e.data["dispatcher"].py_func.__qualname__ for _, e in rec.buffer if e.is_start}
print(json.dumps({"compiled": sorted(compiled), "problems": problems,
                  "new": _numba.CACHE_IS_NEW, "cpu": _numba.numba.config.CPU_NAME,
                  "folder": str(_numba.CACHE_FOLDER), "package": str(_numba.PACKAGE)}))
"""

#: Run in a child process: how fuzzygk set numba up.
SETUP_CHILD = """
import json
from fuzzygk import _numba
files = sorted(p.name for p in _numba.CACHE_FOLDER.rglob("*.nbi"))
print(json.dumps({"new": _numba.CACHE_IS_NEW, "cpu": _numba.numba.config.CPU_NAME,
                  "folder": str(_numba.CACHE_FOLDER), "indexes": len(files)}))
"""


def _child(code, tmp_path, pythonpath, **env):
    """Run ``code`` with an empty ``NUMBA_CACHE_DIR`` (and ``env``); its JSON line."""
    full = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=pythonpath)
    for name in ("FUZZYGK_NUMBA_CPU", "FUZZYGK_NUMBA_CACHE", "NUMBA_CPU_NAME"):
        full.pop(name, None)
    full.pop("NUMBA_CPU_FEATURES", None)
    full.update(env)
    done = subprocess.run(
        [sys.executable, "-c", code], env=full, cwd=tmp_path, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def _fits_here(manifest) -> bool:
    """Whether the archive was built for this Python, numba, llvmlite, triple and a CPU this
    machine runs (its digest aside: the first test says whether it is stale)."""
    fits = _numba.shipped_fits({**manifest, "digest": "any"}, "any")
    return fits and _numba.host_runs(manifest["cpu"])


def test_the_shipped_kernels_are_built_from_these_sources():
    manifest = _numba.shipped_manifest()
    assert manifest is not None, f"no fuzzygk/_precompiled/kernels.json: run {REBUILD}"
    assert manifest["digest"] == _numba.source_digest(_numba.PACKAGE), (
        f"the shipped kernels are stale (a kernel changed since they were built): run {REBUILD}"
    )
    with tarfile.open(_numba.SHIPPED / "kernels.tar.xz") as tar:
        names = tar.getnames()
    assert sum(n.endswith(".nbc") for n in names) == manifest["kernels"] > 0
    assert all(n.startswith("fuzzygk/") for n in names)  # the package's kernels only
    assert manifest["cpu"] == _numba.SHIPPED_CPU and manifest["cpu"] in _numba.CPU_NEEDS


def test_a_fresh_clone_loads_the_shipped_kernels_and_plans_the_goldens(tmp_path):
    manifest = _numba.shipped_manifest()
    clone = tmp_path / "clone"
    # another absolute path, every file's time new: as a fresh clone or install
    shutil.copytree(
        _numba.PACKAGE,
        clone / "fuzzygk",
        ignore=shutil.ignore_patterns("__pycache__"),
        copy_function=shutil.copy,
    )
    path = os.pathsep.join([str(clone), str(REPO)])
    if not _fits_here(manifest):  # another Python or numba: the archive is left alone
        got = _child(SETUP_CHILD, tmp_path, path)
        assert got["new"] and got["cpu"] is None and got["indexes"] == 0
        return
    got = _child(GOLDEN_CHILD, tmp_path, path)
    assert got["package"] == str(clone / "fuzzygk")
    assert got["folder"] == str(tmp_path / "cache" / "fuzzygk" / manifest["digest"])
    assert not got["new"] and got["cpu"] == manifest["cpu"]
    assert got["compiled"] == [], f"compiled, not loaded: {got['compiled']}; run {REBUILD}"
    assert got["problems"] == []


def test_the_shipped_kernels_are_used_unless_the_user_chose_the_cpu_or_cache(tmp_path):
    manifest = _numba.shipped_manifest()
    path = str(REPO)
    default = _child(SETUP_CHILD, _mk(tmp_path / "a"), path)
    fits = _fits_here(manifest)
    assert default["new"] != fits and (default["indexes"] > 0) == fits
    # code for this machine's CPU: numba's default, nothing unpacked, the notice shows
    host = _child(SETUP_CHILD, _mk(tmp_path / "b"), path, FUZZYGK_NUMBA_CPU="host")
    assert host == {**host, "new": True, "cpu": None, "indexes": 0}
    # the user's NUMBA_CPU_NAME stands (and its kernels are not the shipped ones)
    user = _child(SETUP_CHILD, _mk(tmp_path / "c"), path, NUMBA_CPU_NAME="sandybridge")
    assert user == {**user, "new": True, "cpu": "sandybridge", "indexes": 0}
    # numba's own default cache: fuzzygk leaves numba alone
    tree = _child(
        "import json; from fuzzygk import _numba as n; "
        "print(json.dumps([n.CACHE_IS_NEW, str(n.CACHE_FOLDER), n.numba.config.CPU_NAME]))",
        _mk(tmp_path / "d"),
        path,
        FUZZYGK_NUMBA_CACHE="in-tree",
    )
    assert tree == [False, "None", None]


def _mk(folder):
    folder.mkdir(parents=True)
    return folder


def test_a_manifest_for_another_python_numba_or_cpu_does_not_fit():
    digest = _numba.source_digest(_numba.PACKAGE)
    here = _numba.build_tag(digest)
    assert _numba.shipped_fits(here, digest)
    for key, other in [
        ("digest", "0" * 16),
        ("python", "cpython-399"),
        ("numba", "0.1.0"),
        ("llvmlite", "0.1.0"),
        ("triple", "aarch64-apple-darwin"),
    ]:
        assert not _numba.shipped_fits({**here, key: other}, digest), key
    assert not _numba.shipped_fits(None, digest)
    assert not _numba.host_runs("a-cpu-nobody-knows")
    assert _numba.host_runs("generic") == here["triple"].startswith("x86_64")


def _archive(tmp_path, files):
    src = tmp_path / "src"
    for name, text in files.items():
        (src / name).parent.mkdir(parents=True, exist_ok=True)
        (src / name).write_text(text)
    path = tmp_path / "k.tar.xz"
    with tarfile.open(path, "w:xz") as tar:
        for name in files:
            tar.add(src / name, arcname=name)
    return path


def test_seeding_unpacks_into_a_new_folder_at_once_and_never_over_kernels(tmp_path):
    archive = _archive(tmp_path, {"fuzzygk/a.nbi": "index", "fuzzygk/fuzzy/b.nbc": "code"})
    base = tmp_path / "cache"
    assert _numba.seed(base / "d1", archive)  # absent
    assert (base / "d1" / "fuzzygk" / "fuzzy" / "b.nbc").read_text() == "code"
    (base / "d2").mkdir()
    assert _numba.seed(base / "d2", archive)  # empty
    assert (base / "d2" / "fuzzygk" / "a.nbi").read_text() == "index"
    (base / "d3" / "fuzzygk").mkdir(parents=True)
    (base / "d3" / "fuzzygk" / "a.nbi").write_text("mine")
    assert _numba.seed(base / "d3", archive)  # filled meanwhile: left as it is
    assert (base / "d3" / "fuzzygk" / "a.nbi").read_text() == "mine"
    broken = tmp_path / "broken.tar.xz"
    broken.write_bytes(archive.read_bytes()[:40])
    assert not _numba.seed(base / "d4", broken)  # nothing half unpacked
    assert not (base / "d4").exists()
    assert sorted(p.name for p in base.iterdir()) == ["d1", "d2", "d3"]  # nothing left aside


#: Run in a child process: a package kernel loaded (or compiled) and called; whether numba
#: set up its compiler for it; then numba compiling after that, and the kernel compiling a
#: signature the cache does not hold.
LIGHT_CHILD = """
import json, sys
import numpy as np
from fuzzygk import _clearance_kernels as k
grid = np.zeros((5, 6), dtype=np.uint8)
grid[2, 3] = 1
d = k.distance_map(grid, 0.25)
full_setup = "numba.np.linalg" in sys.modules
import numba
from numba.typed import List
@numba.njit
def after(a, n):
    out = List()
    for i in range(n):
        out.append(np.linalg.norm(a) + i)
    return out
again = k.distance_map(grid.astype(np.int32), 0.25)  # not cached: compiles
print(json.dumps({"full_setup": full_setup, "d": d.tolist(), "again": again.tolist(),
                  "after": list(after(np.ones(4), 2))}))
"""


def test_cached_kernels_load_without_the_compilers_set_up_and_compiling_still_works(tmp_path):
    first = _child(LIGHT_CHILD, tmp_path, str(REPO))  # fills the cache (or loads the archive)
    second = _child(LIGHT_CHILD, tmp_path, str(REPO))  # loads from it
    assert second["full_setup"] is False  # numba's compiler registries were not loaded
    assert second["d"] == first["d"] == first["again"] == second["again"]
    assert first["d"][2][3] == 0.0 and first["d"][2][2] == 0.75  # a real distance map
    assert abs(first["d"][1][2] - (2**0.5 - 0.25)) < 1e-12
    assert second["after"] == first["after"] == [2.0, 3.0]
