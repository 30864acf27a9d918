"""The package's kernel cache folder (fuzzygk/_numba.py) follows every numba source of the
installed package: numba itself keys a kernel's cache on its own file only, so a changed
helper inlined from another module would load stale code. The first-run notice of the
command line (cli/__init__.py) says so when that folder is empty."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numba

from fuzzygk import _numba
from tests.conftest import MAPS, REPO


def _tree(tmp_path):
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "_kernel.py").write_text("from ._numba import njit\n@njit\ndef f(): ...\n")
    (tmp_path / "pkg" / "_heap.py").write_text("@njit\ndef push(): return 1\n")
    (tmp_path / "pkg" / "cli.py").write_text("print('plain Python')\n")
    return tmp_path / "pkg"


def test_a_change_to_any_numba_module_gives_another_digest(tmp_path):
    root = _tree(tmp_path)
    first = _numba.source_digest(root)
    assert first == _numba.source_digest(root) and len(first) == 16
    (root / "cli.py").write_text("print('changed, but plain Python')\n")
    assert _numba.source_digest(root) == first  # no recompiling for a plain module
    (root / "_heap.py").write_text("@njit\ndef push(): return 2\n")  # a helper changes
    assert _numba.source_digest(root) != first


def test_a_kernel_digests_the_core_and_its_own_subpackage():
    import fuzzygk.comparison.baselines._dubins  # noqa: F401  (imports its parents)
    import fuzzygk.recorders._mcap_scan  # noqa: F401

    core = _numba.kernel_roots("fuzzygk._heap")
    assert core == (_numba.CORE,) == _numba.kernel_roots("fuzzygk.fuzzy._kernel")
    for module, kernel in (
        ("fuzzygk.recorders._mcap_scan", "recorders/_mcap_scan.py"),
        ("fuzzygk.comparison.baselines._dubins", "comparison/baselines/_dubins.py"),
    ):
        roots = _numba.kernel_roots(module)
        assert roots[0] == _numba.CORE  # the core's helpers it may inline
        path = (REPO / kernel).resolve()
        assert any(path.is_relative_to(root) for root in roots), kernel
        assert not (REPO / "viewer").resolve().is_relative_to(roots[-1])  # not another layer
    # each file once, even where the folders nest (a wheel's install)
    core = REPO / "fuzzygk"
    assert _numba.source_digest(core) == _numba.source_digest(core, core / "fuzzy")


def test_old_cache_folders_are_pruned_but_recent_ones_kept(tmp_path):
    base = tmp_path / "cache"
    base.mkdir()
    old = time.time() - 2 * _numba.KEEP_SECONDS
    for k in range(5):
        d = base / f"old{k}"
        d.mkdir()
        os.utime(d, (old - k, old - k))
    (base / "recent").mkdir()
    assert _numba.prune(base, base / "current") == base / "current"
    # the newest KEEP_CACHES - 1 others beside the current one, and any used lately
    assert sorted(p.name for p in base.iterdir()) == ["old0", "recent"]


def test_the_package_kernels_are_cached_in_the_digest_folder_and_numba_is_left_alone():
    folder = _numba.cache_folder()
    if os.environ.get("FUZZYGK_NUMBA_CACHE") == "in-tree":
        assert folder is None
        return
    digest = _numba.source_digest(_numba.CORE)
    if os.environ.get("NUMBA_CACHE_DIR"):
        assert folder == Path(os.environ["NUMBA_CACHE_DIR"]) / "fuzzygk" / digest
        assert numba.config.CACHE_DIR == os.environ["NUMBA_CACHE_DIR"]  # the user's, kept
    else:
        assert folder.name == digest and folder.parent.name == "fuzzygk-numba"
        assert not numba.config.CACHE_DIR  # numba's default for everything else
    from fuzzygk.angles import wrap

    wrap(1.0)
    assert wrap._cache._cache_path == str(folder / "fuzzygk")
    assert next((folder / "fuzzygk").glob("angles.wrap-*.nbi"), None) is not None


def test_the_first_run_notice_shows_on_a_terminal_with_a_cold_cache_only(monkeypatch, capsys):
    from fuzzygk import cli

    env1 = str(MAPS / "env1.yaml")
    monkeypatch.setattr(_numba, "cache_is_cold", lambda: True)
    # said to a person at a terminal only; a script reading stderr gets none of it
    assert cli.main(["guide", env1]) == 0
    assert "compiling" not in capsys.readouterr().err
    monkeypatch.setattr(cli, "_is_terminal", lambda stream: True)
    assert cli.main(["guide", env1]) == 0
    assert "compiling the numba kernels for this machine (first run" in capsys.readouterr().err
    monkeypatch.setattr(_numba, "cache_is_cold", lambda: False)
    assert cli.main(["guide", env1]) == 0  # the kernels are loaded: nothing compiles
    assert capsys.readouterr().err == ""
    # a command that runs no kernel (it reads a recording) says nothing of it
    monkeypatch.setattr(_numba, "cache_is_cold", lambda: True)
    assert cli.main(["analyze", "no-such-run.mcap"]) == 2
    assert "compiling" not in capsys.readouterr().err
