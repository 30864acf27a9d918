"""The path so far, thinned to a bounded number of points (both recorders draw it per step)."""

from __future__ import annotations

import numpy as np

#: Points of the path drawn per step (longer paths are thinned evenly, their first and last
#: points kept; the Rerun recording draws the whole path, faint, underneath).
TRAIL_POINTS = 200


def trail(points: np.ndarray, budget: int = TRAIL_POINTS) -> np.ndarray:
    """(K, 2) of ``points`` (N, 2): all of them when N <= budget, else ``budget`` evenly
    spaced ones, the first and the last included (K <= budget).

    Drawn at every step, the path so far costs O(steps x K), not O(steps^2)."""
    n = len(points)
    if n <= budget:
        return points
    idx = np.unique(np.round(np.linspace(0, n - 1, budget)).astype(np.int64))
    return points[idx]
