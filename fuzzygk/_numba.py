"""Numba flags in one place (as stumpy does): every kernel module uses ``njit`` from here.

Where the compiled kernels are cached: numba keys a cached kernel on its own source file
only, so after a change to a helper in another module (``_heap.py``, ``angles.py``) a
kernel that inlined the old helper would load from the cache unchanged. Unless
``NUMBA_CACHE_DIR`` is set, the cache is therefore kept in a folder named by a digest of
every numba source file of the package (:func:`cache_dir`): any change to any kernel's
code gives a fresh cache; the three most recent such folders, and any used within a day,
are kept. ``FUZZYGK_NUMBA_CACHE=in-tree`` keeps numba's own default (``__pycache__``).
"""

from __future__ import annotations

import functools
import hashlib
import os
import shutil
import time
from pathlib import Path

import numba

#: Every kernel is compiled with these options: cached on disk, no Python fallback,
#: no fastmath (results must match the plain numpy/Python references bit for bit
#: where the tests ask for it).
NJIT_OPTIONS = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}

#: Cache folders (one per source digest) kept, the newest first; and any used lately.
KEEP_CACHES = 3
KEEP_SECONDS = 86400.0


def source_digest(root: Path) -> str:
    """SHA-256 (16 hex digits) of the relative names and contents of the ``.py`` files
    below ``root`` that hold numba code (they mention ``njit``), in sorted order: a change
    to plain Python code keeps the cache."""
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        text = f.read_bytes()
        if b"njit" in text:
            h.update(f.relative_to(root).as_posix().encode())
            h.update(text)
    return h.hexdigest()[:16]


def cache_dir(root: Path, base: Path) -> Path:
    """``base / <digest of root's sources>``; older digest folders beyond
    :data:`KEEP_CACHES` are removed (best effort)."""
    here = base / source_digest(root)
    try:
        others = sorted(
            (p for p in base.iterdir() if p.is_dir() and p != here),
            key=lambda p: p.stat().st_mtime,
            reverse=True,
        )
        now = time.time()
        for old in others[KEEP_CACHES - 1 :]:
            if now - old.stat().st_mtime > KEEP_SECONDS:
                shutil.rmtree(old, ignore_errors=True)
    except OSError:
        pass
    return here


def _configure_cache() -> bool:
    """Point numba at the digest folder; True when that folder is new (empty): the kernels
    will be compiled, not loaded."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False  # the user's choice (numba reads it itself)
    if os.environ.get("FUZZYGK_NUMBA_CACHE") == "in-tree":
        return False  # numba's own default, __pycache__ beside the sources (mutation.py)
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    try:
        folder = cache_dir(Path(__file__).resolve().parent, Path(xdg) / "fuzzygk-numba")
        folder.mkdir(parents=True, exist_ok=True)
        new = not any(folder.iterdir())
    except OSError:
        return False  # no writable home: numba's default, beside the sources
    numba.config.CACHE_DIR = str(folder)
    return new


#: True when this process starts with an empty kernel cache (the first run of this version
#: of the kernels): ``fuzzygk`` says so before it compiles them.
CACHE_IS_NEW = _configure_cache()

njit = functools.partial(numba.njit, **NJIT_OPTIONS)
