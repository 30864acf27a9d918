"""numba in one place: every kernel module takes ``njit`` from here.

numba keys a cached kernel on its own source file only, so after a change to a helper in
another module (``_heap.py``, ``angles.py``) a kernel that inlined the old helper would load
unchanged. The package's kernels (functions of ``fuzzygk.*`` modules) are therefore cached in
a folder named by a digest of every numba source of the installed package
(:func:`cache_folder`): ``$NUMBA_CACHE_DIR/fuzzygk/<digest>`` when numba has a cache folder,
else ``$XDG_CACHE_HOME/fuzzygk-numba/<digest>`` (``~/.cache``); the newest
:data:`KEEP_CACHES` and any used within a day are kept. numba's configuration is left alone:
any other function is cached where numba puts it. The private numba names this takes are
all here; without them (another numba), without a writable folder, or with
``FUZZYGK_NUMBA_CACHE=in-tree``, the kernels get numba's plain ``cache=True``.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import importlib.util
import os
import shutil
import time
from contextlib import contextmanager, nullcontext
from pathlib import Path

import numba

#: Every kernel is compiled with these options: cached on disk, no Python fallback, no
#: fastmath (results match the plain numpy/Python references bit for bit where tested).
NJIT_OPTIONS = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}
#: Cache folders (one per source digest) kept, the newest first; and any used lately.
KEEP_CACHES, KEEP_SECONDS = 3, 86400.0
#: The entry-point group where the installation names the subpackages that have folders of
#: their own (pyproject.toml): their numba sources are digested with the core's, and the
#: core names no layer above it.
SOURCES = "fuzzygk.sources"

try:  # numba's cache machinery (private names)
    from numba.core import caching

    class _Locator(caching._CacheLocator):
        """A kernel of ``fuzzygk.<pkg>.<module>`` in ``<folder>/fuzzygk.<pkg>``, stamped with
        the folder's digest rather than its own file's time."""

        def __init__(self, folder: Path, py_func):
            self._path = str(folder / py_func.__module__.rpartition(".")[0])
            self._stamp, self._lineno = folder.name, str(py_func.__code__.co_firstlineno)

        def get_cache_path(self):
            return self._path

        def get_source_stamp(self):
            return self._stamp

        def get_disambiguator(self):
            return self._lineno

        @classmethod
        def from_function(cls, py_func, py_file):
            self = cls(cache_folder(), py_func)
            try:
                self.ensure_cache_path()
            except OSError:
                return None  # numba's own locators then
            return self

    class _Impl(caching.CompileResultCacheImpl):
        _locator_classes = [_Locator, *caching.CacheImpl._locator_classes]

    class _Cache(caching.FunctionCache):
        _impl_class = _Impl

except (ImportError, AttributeError):
    _Cache = None


def source_digest(*roots: Path) -> str:
    """16 hex digits of SHA-256 over the paths and contents of the ``.py`` files below
    ``roots`` that hold numba code (they mention ``njit``)."""
    h = hashlib.sha256()
    for f in sorted({f.resolve() for root in roots for f in Path(root).rglob("*.py")}):
        if b"njit" in (text := f.read_bytes()):
            h.update(str(f).encode() + b"\0" + text)
    return h.hexdigest()[:16]


def package_roots() -> list[Path]:
    """This package's folder and those of the subpackages named in :data:`SOURCES`, as
    installed (an editable install keeps them apart; a wheel's are inside the first)."""
    names = [ep.value for ep in importlib.metadata.entry_points(group=SOURCES)]
    specs = (importlib.util.find_spec(name) for name in names)
    found = [Path(p) for s in specs if s for p in s.submodule_search_locations or ()]
    return [Path(__file__).resolve().parent, *found]


def prune(base: Path, here: Path) -> Path:
    """``here``; the folders of ``base`` beyond :data:`KEEP_CACHES` and unused for
    :data:`KEEP_SECONDS` are removed (best effort)."""
    try:
        others = [p for p in base.iterdir() if p.is_dir() and p != here]
        others.sort(key=lambda p: p.stat().st_mtime, reverse=True)
        for old in others[KEEP_CACHES - 1 :]:
            if time.time() - old.stat().st_mtime > KEEP_SECONDS:
                shutil.rmtree(old, ignore_errors=True)
    except OSError:
        pass
    return here


@functools.cache
def cache_folder() -> Path | None:
    """The package's kernel folder (made when absent); None: numba's plain ``cache=True``."""
    if _Cache is None or os.environ.get("FUZZYGK_NUMBA_CACHE") == "in-tree":
        return None
    if numba.config.CACHE_DIR:
        base = Path(numba.config.CACHE_DIR) / "fuzzygk"
    else:
        home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = Path(home) / "fuzzygk-numba"
    try:
        here = prune(base, base / source_digest(*package_roots()))
        here.mkdir(parents=True, exist_ok=True)
        os.utime(here)  # used now: kept by the next prune
    except OSError:
        return None
    return here


def cache_is_cold() -> bool:
    """Whether the package's kernel folder holds no kernel yet (False when numba places them)."""
    folder = cache_folder()
    return folder is not None and next(folder.rglob("*.nbi"), None) is None


def _cached(dispatcher):
    module = getattr(dispatcher.py_func, "__module__", None) or ""
    if module.startswith("fuzzygk.") and cache_folder() is not None:
        try:
            dispatcher._cache = _Cache(dispatcher.py_func)
            return dispatcher
        except (AttributeError, TypeError):
            pass
    dispatcher.enable_caching()
    return dispatcher


def njit(*args, **options):
    """``numba.njit`` with :data:`NJIT_OPTIONS` (and ``options``), as ``@njit`` or
    ``@njit(inline="always")``; the package's kernels cached in :func:`cache_folder`."""
    options = {**NJIT_OPTIONS, **options}
    if not options["cache"] or (args and not callable(args[0])):  # eager signatures
        return numba.njit(*args, **options)
    made = numba.njit(*args, **{**options, "cache": False})
    return _cached(made) if args else lambda func: _cached(made(func))


@contextmanager
def watch_compiles(on_start):
    """Within the block, ``on_start(name)`` as numba starts compiling a kernel of the package
    (``"_pull_kernels.pull"``; not when it loads one from the cache, nor for numba's own
    code); nothing with a numba without that event API."""
    try:
        from numba.core import event

        class Watch(event.Listener):
            def on_start(self, ev):
                func = getattr(ev.data.get("dispatcher"), "py_func", None)
                module = getattr(func, "__module__", None) or ""
                if module.startswith("fuzzygk."):
                    on_start(f"{module.removeprefix('fuzzygk.')}.{func.__qualname__}")

            def on_end(self, ev):
                pass

        watching = event.install_listener("numba:compile", Watch())
    except (ImportError, AttributeError):
        watching = nullcontext()
    with watching:
        yield
