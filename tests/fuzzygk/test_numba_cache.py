"""The numba cache folder follows every kernel source (fuzzygk/_numba.py): numba itself keys
a kernel's cache on its own file only, so a changed helper inlined from another module
would load stale code."""

from __future__ import annotations

import os
import time

from fuzzygk import _numba


def _tree(tmp_path):
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "_kernel.py").write_text("from ._numba import njit\n@njit\ndef f(): ...\n")
    (tmp_path / "pkg" / "_heap.py").write_text("@njit\ndef push(): return 1\n")
    (tmp_path / "pkg" / "cli.py").write_text("print('plain Python')\n")
    return tmp_path / "pkg"


def test_a_change_to_any_numba_module_gives_another_cache_folder(tmp_path):
    root = _tree(tmp_path)
    first = _numba.source_digest(root)
    assert first == _numba.source_digest(root) and len(first) == 16
    (root / "cli.py").write_text("print('changed, but plain Python')\n")
    assert _numba.source_digest(root) == first  # no recompiling for a plain module
    (root / "_heap.py").write_text("@njit\ndef push(): return 2\n")  # a helper changes
    assert _numba.source_digest(root) != first


def test_old_cache_folders_are_pruned_but_recent_ones_kept(tmp_path):
    root, base = _tree(tmp_path), tmp_path / "cache"
    base.mkdir()
    old = time.time() - 2 * _numba.KEEP_SECONDS
    for k in range(5):
        d = base / f"old{k}"
        d.mkdir()
        os.utime(d, (old - k, old - k))
    (base / "recent").mkdir()
    here = _numba.cache_dir(root, base)
    assert here == base / _numba.source_digest(root)
    left = sorted(p.name for p in base.iterdir())
    # the newest KEEP_CACHES - 1 others beside the current one, and any used lately
    assert left == ["old0", "recent"]


def test_the_package_cache_follows_its_sources_also_under_numba_cache_dir():
    from pathlib import Path

    import numba

    digest = _numba.source_digest(Path(_numba.__file__).parent)
    if os.environ.get("FUZZYGK_NUMBA_CACHE") == "in-tree":
        assert not numba.config.CACHE_DIR  # numba's default: __pycache__ beside the sources
        assert _numba.CACHE_FOLDER is None
    elif os.environ.get("NUMBA_CACHE_DIR"):
        assert numba.config.CACHE_DIR == os.environ["NUMBA_CACHE_DIR"]  # the user's, kept
        assert _numba.CACHE_FOLDER == Path(os.environ["NUMBA_CACHE_DIR"]) / "fuzzygk" / digest
    else:
        assert numba.config.CACHE_DIR == str(_numba.CACHE_FOLDER)
        assert _numba.CACHE_FOLDER.name == digest
    if _numba.CACHE_FOLDER is not None:  # the package's kernels are found there
        from fuzzygk.angles import wrap

        wrap(1.0)
        assert wrap._cache.cache_path == str(_numba.CACHE_FOLDER / "fuzzygk")


def test_the_first_run_of_a_version_says_it_compiles_the_kernels(monkeypatch, capsys):
    from pathlib import Path

    from fuzzygk import cli

    env1 = str(Path(__file__).resolve().parents[2] / "maps" / "env1.yaml")
    monkeypatch.setattr(_numba, "CACHE_IS_NEW", True)
    # said to a person at a terminal only; a script reading stderr gets none of it
    assert cli.main(["guide", env1]) == 0
    assert "compiling" not in capsys.readouterr().err
    monkeypatch.setattr(cli, "_is_terminal", lambda stream: True)
    assert cli.main(["guide", env1]) == 0
    err = capsys.readouterr().err
    assert "compiling the numba kernels once" in err
    monkeypatch.setattr(_numba, "CACHE_IS_NEW", False)
    assert cli.main(["guide", env1]) == 0
    assert "compiling" not in capsys.readouterr().err
    # a command that runs no kernel (it reads a recording) says nothing of it
    monkeypatch.setattr(_numba, "CACHE_IS_NEW", True)
    assert cli.main(["analyze", "no-such-run.mcap"]) == 2
    assert "compiling" not in capsys.readouterr().err
