"""The two kernel decorators of fuzzygk._numba: a helper compiled without the CPython
wrapper is still callable from Python (through its twin), with the compiled result."""

from __future__ import annotations

import math

from fuzzygk import _graph_kernels as gr
from fuzzygk import _lazy_kernels as lz
from fuzzygk._numba import NJIT_OPTIONS, njit_helper


def test_helper_called_from_python_goes_to_a_twin_with_the_same_answer():
    cases = [(0.3, -2.9, 5.0), (math.pi, -math.pi, 1.0), (0.0, 1e-12, 0.0)]
    for a, b, r in cases:
        assert gr.turning_price(a, b, r) == gr.turning_price.py_func(a, b, r)
    twin = gr.turning_price.__dict__["_twin"]
    assert twin.signatures  # compiled, with its wrapper
    assert not twin.targetoptions.get("no_cpython_wrapper", False)
    assert gr.turning_price.targetoptions["no_cpython_wrapper"] is True


def test_helpers_and_kernels_share_the_options():
    assert NJIT_OPTIONS["no_cfunc_wrapper"] is True and NJIT_OPTIONS["cache"] is True
    assert lz._search.targetoptions["nogil"] is True
    assert lz.lazy_guide_kernel.targetoptions.get("no_cpython_wrapper", False) is False


def test_helper_options_pass_through():
    @njit_helper(inline="always")
    def twice(x):
        return 2.0 * x

    assert twice(1.5) == 3.0
    assert twice.targetoptions["inline"] == "always"
