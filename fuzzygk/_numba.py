"""Numba flags in one place (as stumpy does): every kernel module uses ``njit`` from here.

Where the compiled kernels are cached: numba keys a cached kernel on its own source file
only, so after a change to a helper in another module (``_heap.py``, ``angles.py``) a
kernel that inlined the old helper would load from the cache unchanged. The package's
kernels are therefore kept in a folder named by a digest of every numba source file of
the package (:func:`cache_dir`): any change to any kernel's code gives a fresh cache; the
three most recent such folders, and any used within a day, are kept. The folder is
``$XDG_CACHE_HOME/fuzzygk-numba/<digest>`` (``~/.cache`` without it), or
``$NUMBA_CACHE_DIR/fuzzygk/<digest>`` when the user sets ``NUMBA_CACHE_DIR`` (numba's
other caches stay where numba puts them). ``FUZZYGK_NUMBA_CACHE=in-tree`` keeps numba's
own default (``__pycache__`` beside the sources) and leaves everything below to numba.

Pre-compiled kernels, as binary wheels ship compiled code: ``_precompiled/`` holds the
kernels the ``plan``, ``guide`` and ``bench`` commands load, compiled for the generic
x86-64 CPU (:data:`SHIPPED_CPU`), as one archive and its manifest (built by
``python benchmarks/precompile.py``). Within the digest folder a kernel's index is keyed
on the digest and its path on the module's place in the package (:func:`package_locator`),
not on the clone's absolute path nor the file's time, so the archive fits any clone or
install of the same sources. When the manifest matches this process (digest, Python,
numba, llvmlite, target triple), numba is told to generate code for that CPU (unless the
user set ``NUMBA_CPU_NAME``, or ``FUZZYGK_NUMBA_CPU=host`` asks for code for this machine's
CPU and no shipped kernels), and an empty digest folder is first filled from the archive;
numba then loads those kernels and compiles only what they do not cover. The CPU choice is
numba's, so it holds for any other numba code of the process too. On any mismatch nothing
of this happens: the kernels compile for the host CPU, as without an archive.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numba
from numba.core import caching
from numba.core.dispatcher import Dispatcher
from numba.core.runtime import rtsys

#: Every kernel is compiled with these options: cached on disk, no Python fallback,
#: no fastmath (results must match the plain numpy/Python references bit for bit
#: where the tests ask for it).
NJIT_OPTIONS = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}

#: Cache folders (one per source digest) kept, the newest first; and any used lately.
KEEP_CACHES = 3
KEEP_SECONDS = 86400.0

#: The package's own folder: its numba sources are digested, its kernels located.
PACKAGE = Path(__file__).resolve().parent
#: The shipped kernels: ``kernels.tar.xz`` and its manifest ``kernels.json``.
SHIPPED = PACKAGE / "_precompiled"
#: The CPU the shipped kernels are compiled for (numba's ``NUMBA_CPU_NAME``), so their index
#: key is the same on every machine that runs them: with x86-64-v2 (SSE4.2, POPCNT: any
#: x86-64 CPU since 2009) a plan is 3-7 % slower than with code for this machine's own CPU
#: on the shipped maps and as fast on a 2048 x 2048 map; plain x86-64 (``generic``) is 9 %
#: slower there (no SSE4.1 rounding for ``floor``); x86-64-v3 leaves out CPUs without AVX2.
SHIPPED_CPU = "x86-64-v2"
#: The features (LLVM's names) a CPU needs to run code for each CPU name the shipped
#: kernels may be built for.
CPU_NEEDS = {
    "generic": (),
    "x86-64": (),
    "x86-64-v2": ("cx16", "sahf", "popcnt", "sse3", "ssse3", "sse4.1", "sse4.2"),
}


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


def cache_dir(root: Path, base: Path, digest: str | None = None) -> Path:
    """``base / <digest of root's sources>`` (``digest``, when the caller has it:
    :func:`source_digest` reads every kernel source); older digest folders beyond
    :data:`KEEP_CACHES` are removed (best effort; so are the folders :func:`seed` unpacks
    into, should a process have died meanwhile)."""
    here = base / (digest or source_digest(root))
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


def build_tag(digest: str, cpu: str = SHIPPED_CPU) -> dict:
    """What a cached kernel depends on besides its own code: the package's source digest,
    the Python (bytecode, ``.py311`` file names), numba and llvmlite (the cache's format,
    the object code's linking), the target triple (CPU family and OS) and the CPU name."""
    import llvmlite
    import llvmlite.binding as ll

    return {
        "digest": digest,
        "python": sys.implementation.cache_tag,
        "numba": numba.__version__,
        "llvmlite": llvmlite.__version__,
        "triple": ll.get_process_triple(),
        "cpu": cpu,
    }


def shipped_manifest(shipped: Path = SHIPPED) -> dict | None:
    """The manifest of the shipped kernels (``build_tag`` plus what they cover), or None."""
    try:
        return json.loads((shipped / "kernels.json").read_text())
    except (OSError, ValueError):
        return None


def shipped_fits(manifest: dict | None, digest: str) -> bool:
    """Whether kernels built under ``manifest`` can be loaded by this process (for its
    sources, Python, numba, llvmlite and target triple)."""
    if not manifest:
        return False
    want = build_tag(digest, manifest.get("cpu", ""))
    return all(manifest.get(k) == v for k, v in want.items())


def host_runs(cpu: str) -> bool:
    """Whether this machine's CPU has every feature code for ``cpu`` uses."""
    import llvmlite.binding as ll

    if cpu not in CPU_NEEDS or not ll.get_process_triple().startswith("x86_64"):
        return False
    try:
        features = ll.get_host_cpu_features()
    except RuntimeError:
        return False
    return all(features.get(f, False) for f in CPU_NEEDS[cpu])


def set_cpu(cpu: str) -> bool:
    """Have numba generate code for ``cpu`` (features from the name only), unless the user
    chose (``NUMBA_CPU_NAME``) or numba's code generator has already started (its target
    machine is made once); True when this process's code is for ``cpu``, so kernels
    compiled for it load."""
    from numba.core.registry import cpu_target

    started = "_toplevel_target_context" in vars(cpu_target)
    if os.environ.get("NUMBA_CPU_NAME") is None and not started:
        numba.config.CPU_NAME, numba.config.CPU_FEATURES = cpu, ""
    return numba.config.CPU_NAME == cpu and not numba.config.CPU_FEATURES


def choose_cpu(manifest: dict | None, digest: str) -> str | None:
    """The CPU this process's kernels are for, when fuzzygk chooses it (None: numba's
    default, the host's CPU or ``NUMBA_CPU_NAME``). ``FUZZYGK_NUMBA_CPU`` unset: the shipped
    kernels' CPU when they fit this process and this machine runs their code;
    ``FUZZYGK_NUMBA_CPU=host``: none; any other value: that CPU name (as LLVM spells it)."""
    choice = os.environ.get("FUZZYGK_NUMBA_CPU")
    if choice == "host":
        return None
    if not choice:
        if not shipped_fits(manifest, digest) or not host_runs(manifest["cpu"]):
            return None
        choice = manifest["cpu"]
    return choice if set_cpu(choice) else None


def seed(folder: Path, archive: Path) -> bool:
    """Fill the new (absent or empty) ``folder`` with the kernels of ``archive``: unpacked
    beside it, then renamed into place, so a process that starts meanwhile sees either
    nothing or all of them. True when the folder holds them (unpacked here or by another
    process); False when it stays empty (the kernels will compile)."""
    import tarfile

    folder.parent.mkdir(parents=True, exist_ok=True)
    aside = Path(tempfile.mkdtemp(prefix=f".{folder.name}-", dir=folder.parent))
    try:
        with tarfile.open(archive) as tar:
            if hasattr(tarfile, "data_filter"):
                tar.extractall(aside, filter="data")
            else:  # Python 3.11.0 - 3.11.3
                tar.extractall(aside)  # our own package data
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
        os.rename(aside, folder)
        return True
    except (OSError, tarfile.TarError):
        return folder.is_dir() and any(folder.iterdir())
    finally:
        shutil.rmtree(aside, ignore_errors=True)


def package_locator(root: Path, folder: Path, stamp: str) -> type:
    """A numba cache locator for the kernels of the sources below ``root``: each module's
    kernels in ``folder / <its folder relative to root>``, their index stamped ``stamp``
    (the source digest, which names ``folder`` too), so the cache does not depend on
    where the sources are nor on their files' times."""

    class PackageCacheLocator(caching._CacheLocator):
        def __init__(self, py_func, py_file):
            self._lineno = py_func.__code__.co_firstlineno
            rel = Path(py_file).resolve().parent.relative_to(root)
            self._path = str(folder.joinpath(root.name, rel))

        def get_cache_path(self):
            return self._path

        def get_source_stamp(self):
            return stamp

        def get_disambiguator(self):
            return str(self._lineno)

        @classmethod
        def from_function(cls, py_func, py_file):
            if not Path(py_file).resolve().is_relative_to(root):
                return None  # another package's: numba's own locators
            self = cls(py_func, py_file)
            try:
                self.ensure_cache_path()
            except OSError:
                return None
            return self

    return PackageCacheLocator


def _base() -> Path:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"]) / "fuzzygk"
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(xdg) / "fuzzygk-numba"


def _configure_cache() -> tuple[bool, Path | None]:
    """Point numba at the digest folder, filled from the shipped kernels when they fit;
    whether that folder is new and nothing filled it (the kernels will be compiled), and
    the folder (None: numba's own default)."""
    if os.environ.get("FUZZYGK_NUMBA_CACHE") == "in-tree":
        return False, None  # numba's own default, __pycache__ beside the sources (mutation.py)
    digest = source_digest(PACKAGE)
    try:
        folder = cache_dir(PACKAGE, _base(), digest)
        new = not folder.is_dir() or not any(folder.iterdir())
        manifest = shipped_manifest()
        cpu = choose_cpu(manifest, digest)
        if new and cpu and shipped_fits(manifest, digest) and manifest["cpu"] == cpu:
            new = not seed(folder, SHIPPED / "kernels.tar.xz")
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False, None  # no writable home: numba's default, beside the sources
    locators = caching.CacheImpl._locator_classes
    locators[:] = [c for c in locators if c.__name__ != "PackageCacheLocator"]
    locators.insert(0, package_locator(PACKAGE, folder, digest))
    if not os.environ.get("NUMBA_CACHE_DIR"):
        numba.config.CACHE_DIR = str(folder)  # the other packages' kernels (recorders)
    return new, folder


#: Whether this process starts with an empty kernel cache that the shipped kernels did not
#: fill (the first run of this version of the kernels; ``fuzzygk`` says so before it
#: compiles them), and the package's cache folder (None: numba's default, ``__pycache__``).
CACHE_IS_NEW, CACHE_FOLDER = _configure_cache()


def light_loads(dispatcher: Dispatcher) -> Dispatcher:
    """Have ``dispatcher`` load its cached kernels without numba's full set-up.

    Before it loads a cached kernel numba refreshes its typing and target contexts: it
    imports and registers every implementation it could compile with (``numba.np.linalg``,
    the random generators, typed containers, ...), some 0.15 s, a fifth of a warm
    ``fuzzygk plan``. Loading compiled code needs none of that, only numba's runtime (NRT),
    whose symbols the code calls; a kernel that does not load (a new signature, a changed
    source) is compiled as before, and numba's compiler refreshes the contexts first. Only
    the package's kernels load this way; with a numba whose cache lacks the methods used
    here, numba's own loading is kept."""
    cache = getattr(dispatcher, "_cache", None)
    if not all(hasattr(cache, n) for n in ("_load_overload", "_guard_against_spurious_io_errors")):
        return dispatcher

    def load_overload(sig, target_context):
        rtsys.initialize(target_context)
        with cache._guard_against_spurious_io_errors():
            return cache._load_overload(sig, target_context)

    cache.load_overload = load_overload
    return dispatcher


def njit(*args, **options):
    """``numba.njit`` with :data:`NJIT_OPTIONS` (``options`` added), as ``@njit`` or
    ``@njit(inline="always")``; the kernel loads from the cache by :func:`light_loads`."""
    made = numba.njit(*args, **{**NJIT_OPTIONS, **options})
    if isinstance(made, Dispatcher):
        return light_loads(made)
    return lambda func: light_loads(made(func))
