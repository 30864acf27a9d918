"""Numba flags in one place (as stumpy does): every kernel module uses ``njit`` from here.

Two decorators:

- ``njit``: a kernel the package calls from Python (and kernels may call too).
- ``njit_helper``: a function only kernels call. It is compiled without the CPython wrapper
  numba otherwise builds, optimises and emits for every function (a tenth of the first run's
  compile time). A call from Python (a test comparing it with its reference) goes to a twin
  compiled with the wrapper on first use, never to the wrapper-less code (which would crash).

Neither builds the C-callable (``cfunc``) wrapper: no kernel is passed as a function object.
"""

from __future__ import annotations

import functools

import numba
from numba.core.registry import CPUDispatcher

#: Every kernel is compiled with these options: cached on disk, no Python fallback,
#: no fastmath (results must match the plain numpy/Python references bit for bit
#: where the tests ask for it), no cfunc wrapper (unused: compile time only).
NJIT_OPTIONS = {
    "cache": True,
    "nogil": True,
    "fastmath": False,
    "error_model": "numpy",
    "no_cfunc_wrapper": True,
}

njit = functools.partial(numba.njit, **NJIT_OPTIONS)


class _HelperDispatcher(CPUDispatcher):
    """A dispatcher whose compiled code has no CPython wrapper; Python calls go to a twin."""

    def __call__(self, *args, **kwargs):
        twin = self.__dict__.get("_twin")
        if twin is None:  # uncached: the cache index does not tell wrapper-less code apart
            opts = {k: v for k, v in NJIT_OPTIONS.items() if k != "cache"}
            twin = self.__dict__["_twin"] = numba.njit(**opts)(self.py_func)
        return twin(*args, **kwargs)


def njit_helper(func=None, **options):
    """``njit`` for a function that only kernels call (see the module docstring).

    Used bare (``@njit_helper``) or with numba options (``@njit_helper(inline="always")``).
    """

    def wrap(f):
        opts = dict(NJIT_OPTIONS, nopython=True, no_cpython_wrapper=True, **options)
        cache = opts.pop("cache")
        if numba.config.DISABLE_JIT:
            return f
        disp = _HelperDispatcher(py_func=f, locals={}, targetoptions=opts)
        if cache:
            disp.enable_caching()
        return disp

    return wrap(func) if func is not None else wrap
