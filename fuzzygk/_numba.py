"""numba in one place: every kernel module takes ``njit`` from here.

numba keys a cached kernel on its own source file only, so after a change to a helper in
another module (``_heap.py``, ``angles.py``) a kernel that inlined the old helper would load
unchanged. The package's kernels (functions of ``fuzzygk.*`` modules) are therefore cached in
a folder named by a digest of the numba sources they can reach (:func:`kernel_roots`: the
core's folder and that of the kernel's own subpackage): ``$NUMBA_CACHE_DIR/fuzzygk/<digest>``
when numba has a cache folder, else ``$XDG_CACHE_HOME/fuzzygk-numba/<digest>``
(``~/.cache``); the newest :data:`KEEP_CACHES` and any used within a day are kept. They load
without numba's compiler set-up (:class:`_Cache`). numba's configuration is left alone: any
other function is cached where numba puts it. The private numba names this takes are all
here; without them (another numba), without a writable folder, or with
``FUZZYGK_NUMBA_CACHE=in-tree``, the kernels get numba's plain ``cache=True``.
"""

from __future__ import annotations

import functools
import hashlib
import os
import shutil
import sys
import time
from contextlib import contextmanager, nullcontext
from pathlib import Path

import numba

from ._signals import sigint_held

#: Every kernel is compiled with these options: cached on disk, no Python fallback, no
#: fastmath (results match the plain numpy/Python references bit for bit where tested).
NJIT_OPTIONS = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}
#: Cache folders (one per source digest) kept, the newest first; and any used lately.
KEEP_CACHES, KEEP_SECONDS = 3, 86400.0
#: The core's folder: its numba sources join every kernel's digest.
CORE = Path(__file__).resolve().parent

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
            folder = cache_folder(kernel_roots(py_func.__module__))
            if folder is None:
                return None
            self = cls(folder, py_func)
            try:
                self.ensure_cache_path()
            except OSError:
                return None  # numba's own locators then
            return self

    class _Impl(caching.CompileResultCacheImpl):
        _locator_classes = [_Locator, *caching.CacheImpl._locator_classes]

    class _Cache(caching.FunctionCache):
        """numba's function cache in the digest folder. Before it loads a cached kernel numba
        refreshes its typing and target contexts, importing and registering every
        implementation it could compile with (about 0.5 s of a warm ``fuzzygk plan``);
        loading compiled code needs only numba's runtime, whose symbols the code calls. A
        kernel that does not load is compiled as usual, and the compiler refreshes first."""

        _impl_class = _Impl

        def load_overload(self, sig, target_context):
            rtsys.initialize(target_context)
            # a KeyboardInterrupt raised inside llvmlite's object-cache callback, as LLVM
            # reads the cached code, is swallowed there and LLVM goes on with no buffer (a
            # segfault): Ctrl-C waits the milliseconds of the load, then acts
            with sigint_held(), self._guard_against_spurious_io_errors():
                return self._load_overload(sig, target_context)

    from numba.core.runtime import rtsys

    for _name in ("_load_overload", "_guard_against_spurious_io_errors"):
        getattr(caching.FunctionCache, _name)  # AttributeError: another numba, plain cache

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


@functools.cache
def kernel_roots(module: str) -> tuple[Path, ...]:
    """The folders whose numba sources a kernel of ``module`` can reach: the core's, and the
    folder of its subpackage when that is a folder of its own (an editable install keeps the
    subpackages apart; a wheel's are inside the core's). A module's parents are imported
    before it, so its subpackage is in ``sys.modules``."""
    sub = sys.modules.get(".".join(module.split(".")[:2])) if module.count(".") > 1 else None
    paths = {Path(p).resolve() for p in getattr(sub, "__path__", ())}
    return (CORE, *sorted(p for p in paths if not p.is_relative_to(CORE)))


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
def cache_folder(roots: tuple[Path, ...] = (CORE,)) -> Path | None:
    """The kernel folder for the sources below ``roots`` (made when absent); None: numba's
    plain ``cache=True``."""
    if _Cache is None or os.environ.get("FUZZYGK_NUMBA_CACHE") == "in-tree":
        return None
    if numba.config.CACHE_DIR:
        base = Path(numba.config.CACHE_DIR) / "fuzzygk"
    else:
        home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = Path(home) / "fuzzygk-numba"
    try:
        here = prune(base, base / source_digest(*roots))
        here.mkdir(parents=True, exist_ok=True)
        os.utime(here)  # used now: kept by the next prune
    except OSError:
        return None
    return here


def cache_is_cold() -> bool:
    """Whether the core's kernel folder holds no kernel yet (False when numba places them)."""
    folder = cache_folder()
    return folder is not None and next(folder.rglob("*.nbi"), None) is None


def _cached(dispatcher):
    module = getattr(dispatcher.py_func, "__module__", None) or ""
    if module.startswith("fuzzygk.") and cache_folder(kernel_roots(module)) is not None:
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
