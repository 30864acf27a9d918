"""Rebuild the shipped pre-compiled kernels, ``fuzzygk/_precompiled/kernels.tar.xz`` and its
manifest ``kernels.json`` (``fuzzygk/_numba.py`` says how they are used).

    python benchmarks/precompile.py

Run it after any change to a kernel (``tests/fuzzygk/test_precompiled.py`` fails until then).
The old archive removed, a child process with an empty cache (``NUMBA_CACHE_DIR`` in a
temporary folder) and code for :data:`fuzzygk._numba.SHIPPED_CPU` (``FUZZYGK_NUMBA_CPU``)
runs the workloads below, which compile every kernel they call;
then the package's kernels (``<digest>/fuzzygk/``) are packed, in sorted order with zeroed
times and owners, as xz (numba's pickled kernels hold unique ids and the build's source
paths, for error messages, so two builds differ byte for byte), with the manifest:
:func:`fuzzygk._numba.build_tag`, the files' count and sizes and the workloads.

The workloads: every golden case (``tests.golden``: the shipped scenarios, the reactive
planner, MovingAI scenarios moving and at rest), ``fuzzygk plan`` and ``fuzzygk guide`` on
every ``maps/*.yaml``, ``fuzzygk bench``'s default planners on ``maps/env1.yaml`` and on one
MovingAI entry, and the robustness benchmark (``benchmarks/bench_robustness.py``) on one
entry of one map. A kernel or a type signature they do not reach still compiles on first
use, as without the archive.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TARGET = REPO / "fuzzygk" / "_precompiled"
MAPS = sorted((REPO / "maps").glob("*.yaml"))
MOVINGAI = REPO / "data" / "movingai"

#: What the child runs, in words (for the manifest).
WORKLOADS = (
    "tests.golden: every case",
    "fuzzygk plan and fuzzygk guide: maps/*.yaml",
    "fuzzygk bench (default planners): maps/env1.yaml; room-32-32-4, 1 entry",
    "benchmarks/bench_robustness.py: random-32-32-10, 1 entry",
)


def _cli_runs() -> list[list[str]]:
    sys.path.insert(0, str(REPO / "benchmarks"))
    import bench_robustness

    robust = argparse.Namespace(
        count=1, seed=0, maps="random-32-32-10", no_shipped=True, no_progress=True
    )
    for flag in ("rule_base", "out", "markdown", "failures"):
        setattr(robust, flag, None)
    runs = [["plan", str(m), "--rows", "0"] for m in MAPS] + [["guide", str(m)] for m in MAPS]
    runs.append(["bench", str(REPO / "maps" / "env1.yaml"), "--no-progress"])
    room = str(MOVINGAI / "room-32-32-4.map")
    runs.append(["bench", "--movingai", room, "--count", "1", "--scale", "auto", "--no-progress"])
    runs.append(bench_robustness.bench_argv(robust))
    return runs


def _child() -> None:
    """Run the workloads (in the child, with the cache set up by the parent)."""
    sys.path.insert(0, str(REPO))
    import numba
    from fuzzygk.cli import main

    from fuzzygk import _numba
    from tests import golden

    assert _numba.CACHE_IS_NEW, "the child's cache is not empty"
    assert (numba.config.CPU_NAME, numba.config.CPU_FEATURES) == (_numba.SHIPPED_CPU, "")
    for spec in golden.case_specs():
        golden.run(spec)
    for argv in _cli_runs():
        with contextlib.redirect_stdout(io.StringIO()):
            code = main(argv)
        if code != 0:
            sys.exit(f"fuzzygk {' '.join(argv)} exited {code}")
    print(json.dumps({"folder": str(_numba.CACHE_FOLDER)}))


def _zeroed(info: tarfile.TarInfo) -> tarfile.TarInfo:
    info.mtime, info.uid, info.gid, info.uname, info.gname = 0, 0, 0, "", ""
    return info


def pack(kernels: Path, archive: Path) -> dict:
    """Pack the folder ``kernels`` (its subfolder ``fuzzygk/``) into ``archive``; counts."""
    files = sorted(p for p in (kernels / "fuzzygk").rglob("*") if p.is_file())
    with tarfile.open(archive, "w:xz", preset=9) as tar:
        for f in files:
            tar.add(f, arcname=f.relative_to(kernels).as_posix(), filter=_zeroed)
    return {
        "kernels": sum(f.suffix == ".nbc" for f in files),
        "indexes": sum(f.suffix == ".nbi" for f in files),
        "raw_bytes": sum(f.stat().st_size for f in files),
        "archive_bytes": archive.stat().st_size,
    }


def main() -> None:
    if sys.argv[1:] == ["--child"]:
        return _child()
    sys.path.insert(0, str(REPO))
    from fuzzygk import _numba

    with tempfile.TemporaryDirectory() as cache:
        for old in ("kernels.tar.xz", "kernels.json"):  # not to be unpacked by the child
            (TARGET / old).unlink(missing_ok=True)
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, FUZZYGK_NUMBA_CPU=_numba.SHIPPED_CPU)
        for name in ("FUZZYGK_NUMBA_CACHE", "NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES"):
            env.pop(name, None)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
        done = subprocess.run(
            [sys.executable, __file__, "--child"], env=env, cwd=REPO, capture_output=True, text=True
        )
        if done.returncode != 0:
            sys.exit(f"the workloads failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
        folder = Path(json.loads(done.stdout.strip().splitlines()[-1])["folder"])
        TARGET.mkdir(exist_ok=True)
        counts = pack(folder, TARGET / "kernels.tar.xz")
    manifest = {**_numba.build_tag(_numba.source_digest(_numba.PACKAGE)), **counts}
    manifest["workloads"] = list(WORKLOADS)
    (TARGET / "kernels.json").write_text(json.dumps(manifest, indent=1) + "\n")
    print(
        f"{TARGET / 'kernels.tar.xz'}: {counts['kernels']} kernels, "
        f"{counts['raw_bytes'] / 1e6:.1f} MB raw, {counts['archive_bytes'] / 1e6:.2f} MB xz"
    )


if __name__ == "__main__":
    main()
