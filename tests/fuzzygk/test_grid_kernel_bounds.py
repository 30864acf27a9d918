"""The boundary-point kernel and the distance transform's passes compiled with numba's
bounds checks (their own indexing; helpers they call keep their cached code): no read or
write outside their arrays, on grids whose rows are all hits (a row's 8-flag words then
write past its last cell) and on thin, full and empty grids; and the same answers as the
plain references."""

import numba
import numpy as np

from fuzzygk import _clearance_kernels as ck
from fuzzygk import _grid_kernels as gk
from tests import naive
from tests.fuzzygk.test_clearance import scipy_center_distance


def _checked(kernel):
    return numba.njit(boundscheck=True)(kernel.py_func)


def test_boundary_points_stay_inside_their_buffer():
    kernel = _checked(gk.boundary_points_kernel)
    for w in (1, 2, 3, 5, 7, 9, 13, 17):
        for h in range(1, 12):
            for g in (np.zeros((h, w), np.uint8), np.ones((h, w), np.uint8)):
                g[1::2] = 1 - g[1::2]  # every other row all obstacle (all hits) or all free
                want = naive.boundary_points(g)
                np.testing.assert_array_equal(kernel(g), want)


def test_distance_transform_passes_stay_inside_their_arrays():
    column, row = _checked(ck.column_pass), _checked(ck.row_pass)
    rng = np.random.default_rng(4)
    for shape in [(1, 1), (1, 7), (6, 1), (3, 17), (23, 9)]:
        for p in (0.0, 0.1, 0.5, 1.0):
            g = (rng.random(shape) < p).astype(np.uint8)
            h, w = shape
            out = np.empty(shape)
            tf, stride = ck.column_store(out)
            column(g.reshape(-1), tf, w, stride, 0, w)
            row(tf, stride, out, 0.0, 0, h)
            np.testing.assert_array_equal(out, scipy_center_distance(g))
