"""The mutants of ``benchmarks/mutation.py``: plausible one-line bugs across the code.

Each is a :class:`Mutant`: the file, an exact snippet found once in it, its replacement, a
one-line description, and the fast test files that cover that module (run with ``-x``).
A mutant that no test can tell from the original carries an ``equivalent`` argument.
When the code changes and a snippet no longer matches, the runner stops and names it:
update the snippet (or drop the mutant) in the same change.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Mutant:
    name: str
    file: str
    original: str
    replacement: str
    description: str
    tests: tuple[str, ...]
    #: Why no test can see the change (then it is not counted), or None.
    equivalent: str | None = None


_DECISIONS = "tests/fuzzygk/test_decisions.py"
_PLANNER = (_DECISIONS, "tests/fuzzygk/test_planner.py")
_SENSORS = ("tests/fuzzygk/test_sensors.py", "tests/fuzzygk/test_footprint.py")

#: The seven bugs of issue 16, first; every one changed the planned paths on the shipped
#: maps and passed all 341 tests of the time.
ISSUE_16 = (
    Mutant(
        "switch-radius-min",
        "fuzzygk/params.py",
        "switch_radius=_default(self.switch_radius, max(robot.max_speed, robot.diagonal)),",
        "switch_radius=_default(self.switch_radius, min(robot.max_speed, robot.diagonal)),",
        "guide-point switch radius max(...) -> min(...)",
        _PLANNER,
    ),
    Mutant(
        "goal-half-radius",
        "fuzzygk/planner.py",
        "return math.hypot(goal[0] - x, goal[1] - y) <= radius",
        "return math.hypot(goal[0] - x, goal[1] - y) <= 0.5 * radius",
        "goal region test at half the radius",
        _PLANNER,
    ),
    Mutant(
        "quiet-step-strict",
        "viewer/stats.py",
        'silent = (pl.col("max_strength") <= threshold) | ~pl.col("fired")',
        'silent = (pl.col("max_strength") < threshold) | ~pl.col("fired")',
        "quiet-step test <= -> <",
        ("tests/viewer/test_analysis.py",),
    ),
    Mutant(
        "braking-no-sqrt",
        "fuzzygk/motion.py",
        "v_brake = math.sqrt(2.0 * a * max(front - 1.0, 0.0))",
        "v_brake = 2.0 * a * max(front - 1.0, 0.0)",
        "braking speed without its square root",
        _PLANNER,
    ),
    Mutant(
        "turn-limit-old-speed",
        "fuzzygk/motion.py",
        "lim = robot.turn_limit(v_next)\n    turn = min(max(turn_prop, -lim), lim)",
        "lim = robot.turn_limit(v)\n    turn = min(max(turn_prop, -lim), lim)",
        "turn limit taken at the old speed, not the new one",
        _PLANNER,
    ),
    Mutant(
        "lfe-no-offset",
        "fuzzygk/_footprint_kernels.py",
        "out[4] = ray_distance(grid, xl + sx, yl + sy, dlx, dly, max_range)",
        "out[4] = ray_distance(grid, xl, yl, dlx, dly, max_range)",
        "LFE sensor ray without the one-step-ahead offset",
        _SENSORS,
    ),
    Mutant(
        "rfn-left-diagonal",
        "fuzzygk/_footprint_kernels.py",
        "out[3] = ray_distance(grid, xr, yr, drx, dry, max_range)",
        "out[3] = ray_distance(grid, xr, yr, dlx, dly, max_range)",
        "RFN ray along the left diagonal",
        _SENSORS,
    ),
)

MUTANTS = ISSUE_16
