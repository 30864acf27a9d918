"""Numba flags in one place (as stumpy does): every kernel module uses ``njit`` from here."""

from __future__ import annotations

import functools

import numba

#: Every kernel is compiled with these options: cached on disk, no Python fallback,
#: no fastmath (results must match the plain numpy/Python references bit for bit
#: where the tests ask for it).
NJIT_OPTIONS = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}

njit = functools.partial(numba.njit, **NJIT_OPTIONS)
