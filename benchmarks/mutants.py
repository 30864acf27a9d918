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


_F = "tests/fuzzygk/"
_DECISIONS = _F + "test_decisions.py"
_PLANNER = (_DECISIONS, _F + "test_planner.py", _F + "test_params.py", _F + "test_controller.py")
_SENSORS = (_F + "test_sensors.py", _F + "test_footprint.py")
_GUIDE = (_DECISIONS, _F + "test_guide.py")
_SEARCH = (_F + "test_search_space.py", _DECISIONS)
_FUZZY = (_F + "test_fuzzy.py",)
_CODEC = ("tests/recorders/test_mcap_recorder.py", "tests/recorders/test_codec.py")
_VIEWER = ("tests/viewer/test_analysis.py",)
_BASELINES = (_F + "test_baselines.py",)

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


#: The planner's parameters, the robot's derived quantities, the step loop.
PLANNER = (
    Mutant(
        "blend-distance-2x",
        "fuzzygk/params.py",
        "_default(self.blend_distance, 3.0 * robot.max_speed)",
        "_default(self.blend_distance, 2.0 * robot.max_speed)",
        "blend distance of two steps at full speed, not three",
        _PLANNER,
    ),
    Mutant(
        "narrow-one-diagonal",
        "fuzzygk/params.py",
        "_default(self.narrow_clearance, 2.0 * robot.diagonal)",
        "_default(self.narrow_clearance, 1.0 * robot.diagonal)",
        "narrow clearance of one diagonal, not two",
        _PLANNER,
    ),
    Mutant(
        "budget-floor",
        "fuzzygk/params.py",
        "int(100 + math.ceil(4.0 * length / robot.cruise_floor))",
        "int(100 + math.floor(4.0 * length / robot.cruise_floor))",
        "step budget rounded down",
        _PLANNER,
    ),
    Mutant(
        "stall-steps-60",
        "fuzzygk/params.py",
        "stall_steps: int = 80",
        "stall_steps: int = 60",
        "stall detector after 60 steps by default",
        _PLANNER,
    ),
    Mutant(
        "sensor-range-5",
        "fuzzygk/params.py",
        "sensor_range: float = 6.0",
        "sensor_range: float = 5.0",
        "sensor range of five steps at full speed",
        _PLANNER,
    ),
    Mutant(
        "switch-inclusive",
        "fuzzygk/target.py",
        "if d1 < self.switch_radius or",
        "if d1 <= self.switch_radius or",
        "a guide point on the switch radius counts as reached",
        _PLANNER,
    ),
    Mutant(
        "blend-unclipped",
        "fuzzygk/target.py",
        "w = min(max(1.0 - d1 / self.blend_distance, 0.0), 1.0)",
        "w = min(max(1.0 - d1 / self.blend_distance, -1.0), 1.0)",
        "blend weight not clipped at 0 far from the guide point",
        _PLANNER,
    ),
    Mutant(
        "passed-inclusive",
        "fuzzygk/target.py",
        "(y - g1[1]) * (g2[1] - g1[1]) > 0",
        "(y - g1[1]) * (g2[1] - g1[1]) >= 0",
        "a guide point abreast counts as passed",
        _PLANNER,
    ),
    Mutant(
        "fixed-narrow-inclusive",
        "fuzzygk/target.py",
        "clr < params.narrow_clearance",
        "clr <= params.narrow_clearance",
        "a corner exactly at the narrow clearance is fixed",
        _PLANNER,
    ),
    Mutant(
        "lock-keeps-index",
        "fuzzygk/target.py",
        "self.locked = True\n            self.i = self.n - 1",
        "self.locked = True\n            self.i = self.i",
        "locking on the goal leaves the guide index behind",
        _PLANNER,
    ),
    Mutant(
        "brake-no-margin",
        "fuzzygk/motion.py",
        "max(front - 1.0, 0.0)",
        "max(front, 0.0)",
        "braking for the whole free distance, no cell kept",
        _PLANNER,
    ),
    Mutant(
        "goal-law-no-floor",
        "fuzzygk/motion.py",
        "v_goal = math.sqrt(floor * floor + 2.0 * a * max(goal_dist, 0.0))",
        "v_goal = math.sqrt(2.0 * a * max(goal_dist, 0.0))",
        "goal approach arriving at speed 0, not the cruise floor",
        _PLANNER,
    ),
    Mutant(
        "accel-twice",
        "fuzzygk/motion.py",
        "v_next = min(max(v_target, v - a), v + a)",
        "v_next = min(max(v_target, v - a), v + 2.0 * a)",
        "speeding up by twice the acceleration limit",
        _PLANNER,
    ),
    Mutant(
        "no-cruise-floor",
        "fuzzygk/motion.py",
        "return min(max(v_next, floor), robot.max_speed), v_target",
        "return min(v_next, robot.max_speed), v_target",
        "the speed law without the cruise floor",
        _PLANNER,
    ),
    Mutant(
        "governor-ties-left",
        "fuzzygk/motion.py",
        "key=lambda t: (abs(t - t0), t)",
        "key=lambda t: (abs(t - t0), -t)",
        "governor ties go to the left turn",
        _PLANNER,
    ),
    Mutant(
        "governor-ignores-dead-ends",
        "fuzzygk/motion.py",
        "if viable(footprint, robot, x1, y1, a1, s):\n                return t, float(s)",
        "if True:\n                return t, float(s)",
        "governor takes a clear step even into a dead end",
        _PLANNER,
    ),
    Mutant(
        "governor-two-speeds",
        "fuzzygk/motion.py",
        "np.linspace(v_next, v_lo, 3)[1:]",
        "np.linspace(v_next, v_lo, 2)[1:]",
        "governor tries the fuzzy speed and the slowest only",
        _PLANNER,
    ),
    Mutant(
        "lookahead-same-speed",
        "fuzzygk/motion.py",
        "s = max(v - robot.max_acceleration, robot.cruise_floor)\n    lim",
        "s = v\n    lim",
        "dead-end look-ahead at the current speed, not the slowest reachable",
        _PLANNER,
    ),
    Mutant(
        "turn-limit-k",
        "fuzzygk/robot.py",
        "self.max_rotation * (1.0 - (1.0 - self.turn_at_max_speed) * s)",
        "self.max_rotation * (1.0 - self.turn_at_max_speed * s)",
        "turn limit falling by k, not 1 - k (the same at k = 0.5)",
        _PLANNER,
    ),
    Mutant(
        "cruise-floor-max",
        "fuzzygk/robot.py",
        "return float(min(self.max_acceleration, self.max_speed))",
        "return float(max(self.max_acceleration, self.max_speed))",
        "cruise floor max(a, v_max)",
        _PLANNER,
    ),
    Mutant(
        "turning-radius-full-angle",
        "fuzzygk/robot.py",
        "return v / (2.0 * math.sin(0.5 * self.turn_limit(v)))",
        "return v / (2.0 * math.sin(self.turn_limit(v)))",
        "turning radius from the whole turn, not its half",
        _PLANNER,
    ),
    Mutant(
        "pt-per-speed",
        "fuzzygk/controller.py",
        '"previous_turn", "max_rotation")',
        '"previous_turn", "max_speed")',
        "previous turn divided by max speed",
        _PLANNER,
    ),
    Mutant(
        "heading-deviation-sign",
        "fuzzygk/controller.py",
        "deviation = _difference(_bearing(x, y, tx, ty), a)",
        "deviation = _difference(a, _bearing(x, y, tx, ty))",
        "heading deviation with its sign reversed",
        _PLANNER,
    ),
    Mutant(
        "fallback-straight",
        "fuzzygk/controller.py",
        "turn = min(max(readings.heading_deviation, -rot), rot)",
        "turn = 0.0",
        "fallback drives straight instead of at the target",
        _PLANNER,
    ),
    Mutant(
        "front-near-diagonals",
        "fuzzygk/controller.py",
        "return min(self.FL, self.FR, self.LFE, self.RFE)",
        "return min(self.FL, self.FR, self.LFN, self.RFN)",
        "braking for the near diagonals, not the ones a step ahead",
        _PLANNER,
    ),
    Mutant(
        "price-target-speed",
        "fuzzygk/planner.py",
        "price += v\n",
        "price += choice.speed_target\n",
        "Price summing the speed asked for",
        _PLANNER,
    ),
    Mutant(
        "goal-dist-centre",
        "fuzzygk/planner.py",
        "goal_dist = math.hypot(goal[0] - x, goal[1] - y) - goal_r",
        "goal_dist = math.hypot(goal[0] - x, goal[1] - y)",
        "goal approach law aiming at the goal, not the region's edge",
        _PLANNER,
    ),
    Mutant(
        "stall-strict",
        "fuzzygk/planner.py",
        "return step - self.best_step >= steps",
        "return step - self.best_step > steps",
        "stall detector one step late",
        _PLANNER,
    ),
    Mutant(
        "previous-turn-proposed",
        "fuzzygk/planner.py",
        "prev_turn = choice.turn",
        "prev_turn = proposal.turn",
        "PT reads the fuzzy proposal, not the turn taken",
        _PLANNER,
    ),
    Mutant(
        "clearance-uncapped",
        "fuzzygk/planner.py",
        "log = StepLog(fp, sensor_cells, controller, emit)",
        "log = StepLog(fp, 1e9, controller, emit)",
        "step clearances not capped at the sensor range",
        _PLANNER,
    ),
)

#: The footprint and the sensor rays (fuzzygk/_footprint_kernels.py), the clearance map.
SENSORS = (
    Mutant(
        "ray-start-cell-floor",
        "fuzzygk/_footprint_kernels.py",
        "c = int(math.floor(x + 0.5))  # the nearest cell",
        "c = int(math.floor(x))  # the nearest cell",
        "sensor ray starting from the cell below, not the nearest",
        _SENSORS,
    ),
    Mutant(
        "rect-touch-is-clear",
        "fuzzygk/_footprint_kernels.py",
        "if abs(dx * fx + dy * fy) > hl + sq_f:",
        "if abs(dx * fx + dy * fy) >= hl + sq_f:",
        "a footprint touching a square along its heading is clear",
        _SENSORS,
    ),
    Mutant(
        "rect-map-edge",
        "fuzzygk/_footprint_kernels.py",
        "if x - ex < -0.5 or",
        "if x - ex < -1.5 or",
        "footprint may stick a cell out of the map's left edge",
        _SENSORS,
    ),
    Mutant(
        "sweep-skips-end-pose",
        "fuzzygk/_footprint_kernels.py",
        "for k in range(1, n_mov + 1):",
        "for k in range(1, n_mov):",
        "swept check leaves out the step's end pose",
        _SENSORS,
    ),
    Mutant(
        "fr-from-left-corner",
        "fuzzygk/_footprint_kernels.py",
        "out[1] = ray_distance(grid, xr, yr, fx, fy, max_range)",
        "out[1] = ray_distance(grid, xl, yl, fx, fy, max_range)",
        "FR measured from the left front corner",
        _SENSORS,
    ),
    Mutant(
        "diagonals-60-deg",
        "fuzzygk/_footprint_kernels.py",
        "q = math.pi / 4.0",
        "q = math.pi / 3.0",
        "diagonal sensors at 60 deg, not 45",
        _SENSORS,
    ),
    Mutant(
        "clearance-no-spacing-slack",
        "fuzzygk/_footprint_kernels.py",
        "d = clearance[r, c] - math.hypot(px - c, py - r) - 0.5 * spacing",
        "d = clearance[r, c] - math.hypot(px - c, py - r)",
        "footprint clearance without the sample spacing's slack",
        _SENSORS,
    ),
    Mutant(
        "clearance-map-half-cell",
        "fuzzygk/clearance.py",
        "np.maximum(center_distance_map(grid) - HALF_CELL_DIAGONAL, 0.0)",
        "np.maximum(center_distance_map(grid) - 0.5, 0.0)",
        "clearance map low by half a cell, not half a diagonal",
        (_F + "test_clearance.py", _F + "test_scenario.py", *_SENSORS),
    ),
)

SENSORS += (
    Mutant(
        "sweep-coarse-moves",
        "fuzzygk/footprint.py",
        "SWEEP_MAX_MOVE = 0.5",
        "SWEEP_MAX_MOVE = 2.0",
        "swept check sampling translations 2 cells apart",
        (_DECISIONS, *_SENSORS),
    ),
    Mutant(
        "sweep-coarse-turns",
        "fuzzygk/footprint.py",
        "SWEEP_MAX_ROTATION = math.radians(2.0)",
        "SWEEP_MAX_ROTATION = math.radians(20.0)",
        "swept check sampling turns 20 deg apart",
        (_DECISIONS, *_SENSORS),
    ),
    Mutant(
        "no-rule-steers-straight",
        "fuzzygk/controller.py",
        "if status == STATUS_OK:",
        "if status in (STATUS_OK, STATUS_NO_RULE_FIRED):",
        "no rule fired taken as a fuzzy turn of 0",
        _PLANNER,
    ),
)

#: The search space and the guide search (paper section 3).
GUIDE = (
    Mutant(
        "start-turn-unpriced",
        "fuzzygk/_graph_kernels.py",
        "d = plen[f] + 2.0 * r * abs(wrap_angle(hd - start_heading))",
        "d = plen[f]",
        "lazy search: the first move's turn from the start heading is free",
        _GUIDE,
    ),
    Mutant(
        "turning-price-half",
        "fuzzygk/_graph_kernels.py",
        "turning += 2.0 * r * abs(wrap_angle(ehead[e] - before))",
        "turning += r * abs(wrap_angle(ehead[e] - before))",
        "reported turning price half of eq. 3",
        _GUIDE,
    ),
    Mutant(
        "lazy-heuristic-overestimates",
        "fuzzygk/_graph_kernels.py",
        "                        k += 2.0 * r * min(heading_change(aim[w], hd), half_pi)",
        "                        k += 4.0 * r * min(heading_change(aim[w], hd), half_pi)",
        "lazy search's bound twice the least turning price still to pay",
        _GUIDE,
    ),
    Mutant(
        "full-search-turn-price",
        "fuzzygk/_graph_kernels.py",
        "d = dist[e] + elen[f] + 2.0 * r * heading_change(ehead[f], ehead[e])",
        "d = dist[e] + elen[f] + r * heading_change(ehead[f], ehead[e])",
        "full-graph search prices turns at r, not 2 r, per radian",
        _GUIDE,
    ),
    Mutant(
        "edges-half-diagonal",
        "fuzzygk/guide.py",
        "pairs = gr.visible_pairs_kernel(g, c, nodes, 0.5 * robot.width, SAMPLE_SPACING)",
        "pairs = gr.visible_pairs_kernel(g, c, nodes, robot.half_diagonal, SAMPLE_SPACING)",
        "graph edges need the half diagonal's disc, not half the width",
        _GUIDE,
    ),
    Mutant(
        "boundary-one-side",
        "fuzzygk/_grid_kernels.py",
        "k += (row[x] != 0) & (cnt[x] >= 2)",
        "k += (row[x] != 0) & (cnt[x] >= 1)",
        "boundary points touching free space on one side",
        _SEARCH,
    ),
    Mutant(
        "merge-larger-side",
        "fuzzygk/search_space.py",
        "return 0.5 * min(robot.length, robot.width)",
        "return 0.5 * max(robot.length, robot.width)",
        "markers merged within half the larger side",
        _SEARCH,
    ),
    Mutant(
        "markers-fit-half-width",
        "fuzzygk/search_space.py",
        "kept, dropped = _merge(raw, g, c, robot.half_diagonal, radius)",
        "kept, dropped = _merge(raw, g, c, 0.5 * robot.width, radius)",
        "markers kept where half the width fits, not the half diagonal",
        _SEARCH,
    ),
)

#: The fuzzy kernel (fuzzygk/fuzzy/_kernel.py), against scikit-fuzzy.
FUZZY = (
    Mutant(
        "and-is-max",
        "fuzzygk/fuzzy/_kernel.py",
        "if c == 0 or mu < s:",
        "if c == 0 or mu > s:",
        "AND as max",
        _FUZZY,
    ),
    Mutant(
        "not-ignored",
        "fuzzygk/fuzzy/_kernel.py",
        "                mu = 1.0 - mu",
        "                mu = mu",
        "NOT clauses read as plain ones",
        _FUZZY,
    ),
    Mutant(
        "product-implication",
        "fuzzygk/fuzzy/_kernel.py",
        "w = min(c, out_mf[k, j])",
        "w = c * out_mf[k, j]",
        "product implication instead of min",
        _FUZZY,
    ),
    Mutant(
        "centroid-area-floor",
        "fuzzygk/fuzzy/_kernel.py",
        "return sum_moment_area / max(sum_area, _EPS)",
        "return sum_moment_area / max(sum_area, 1.0)",
        "centroid divided by at least 1",
        _FUZZY,
    ),
    Mutant(
        "trapezoid-rising-third",
        "fuzzygk/fuzzy/_kernel.py",
        "return 2.0 / 3.0 * (x2 - x1) + x1, 0.5 * (x2 - x1) * y2",
        "return 1.0 / 3.0 * (x2 - x1) + x1, 0.5 * (x2 - x1) * y2",
        "a rising triangle's centroid at a third, not two thirds",
        _FUZZY,
    ),
    Mutant(
        "clip-high-to-low",
        "fuzzygk/fuzzy/_kernel.py",
        "    if x > hi:\n        x = hi",
        "    if x > hi:\n        x = lo",
        "an input above its universe read as its lowest value",
        _FUZZY,
    ),
)

#: The MCAP codecs and recorders.
RECORDERS = (
    Mutant(
        "step-time-10ms",
        "recorders/codec/base.py",
        "STEP_NS = 100_000_000",
        "STEP_NS = 10_000_000",
        "log time of 10 ms per step, not 100",
        _CODEC,
    ),
    Mutant(
        "clock-goes-back",
        "recorders/codec/base.py",
        "self.now = max(self.now, t)",
        "self.now = t",
        "the log clock may go back",
        _CODEC,
    ),
    Mutant(
        "null-is-zero",
        "recorders/codec/fields.py",
        'return float("nan") if v is None else float(v)',
        "return 0.0 if v is None else float(v)",
        "a JSON null read back as 0, not NaN",
        _CODEC,
    ),
    Mutant(
        "yaw-sign",
        "recorders/foxglove.py",
        "half = 0.5 * (0.5 * math.pi - angle)",
        "half = 0.5 * (angle - 0.5 * math.pi)",
        "Foxglove yaw turned the other way",
        _CODEC,
    ),
    Mutant(
        "footprint-left-flipped",
        "recorders/footprint.py",
        "v = np.stack([np.cos(a), -np.sin(a)], axis=-1) * (0.5 * width)",
        "v = np.stack([-np.cos(a), np.sin(a)], axis=-1) * (0.5 * width)",
        "drawn footprint's left and right swapped (its corners in the other order)",
        ("tests/recorders/test_rerun_recorder.py", *_CODEC),
    ),
    Mutant(
        "log-time-offset",
        "recorders/mcap_reader.py",
        "arr[(b + 6)[:, None] + np.arange(8)]",
        "arr[(b + 5)[:, None] + np.arange(8)]",
        "reader takes the log time one byte early",
        _CODEC,
    ),
)

#: The viewer's statistics (viewer/stats.py).
VIEWER = (
    Mutant(
        "run-quiet-strict",
        "viewer/stats.py",
        'silent = inf & ((pl.col("max_strength") <= threshold) | ~pl.col("fired"))',
        'silent = inf & ((pl.col("max_strength") < threshold) | ~pl.col("fired"))',
        "per-run quiet count with < threshold",
        _VIEWER,
    ),
    Mutant(
        "fires-at-threshold",
        "viewer/stats.py",
        'fires = pl.col("strength") > threshold',
        'fires = pl.col("strength") >= threshold',
        "a rule at the threshold counts as firing",
        _VIEWER,
    ),
    Mutant(
        "accel-margin-signed",
        "viewer/stats.py",
        '(pl.col("robot_max_acceleration") - pl.col("dv").abs())',
        '(pl.col("robot_max_acceleration") - pl.col("dv"))',
        "acceleration margin without the absolute value of dv",
        _VIEWER,
    ),
    Mutant(
        "dominant-alone-ties",
        "viewer/stats.py",
        '(dom & (pl.col("n_top") == 1)).alias("dominant_alone")',
        '(dom & (pl.col("n_top") >= 1)).alias("dominant_alone")',
        "a rule tied at the top counts as dominant alone",
        _VIEWER,
    ),
    Mutant(
        "viewer-turn-limit-k",
        "viewer/stats.py",
        '(1.0 - (1.0 - pl.col("robot_turn_at_max_speed")) * s)',
        '(1.0 - pl.col("robot_turn_at_max_speed") * s)',
        "viewer's turn limit falling by k, not 1 - k (the same at k = 0.5)",
        _VIEWER,
    ),
)

#: The baselines of Table 2.
BASELINES = (
    Mutant(
        "octile-inadmissible",
        "fuzzygk/baselines/_astar_kernel.py",
        "    dy = abs(y - gy)\n    return max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy)",
        "    dy = abs(y - gy)\n    return max(dx, dy) + SQRT2 * min(dx, dy)",
        "A*'s octile heuristic overestimating",
        _BASELINES,
    ),
    Mutant(
        "diagonal-cost-one",
        "fuzzygk/baselines/_astar_kernel.py",
        "ng = g[u] + (SQRT2 if diagonal else 1.0)",
        "ng = g[u] + (1.0 if diagonal else 1.0)",
        "A*'s diagonal moves cost 1",
        _BASELINES,
    ),
    Mutant(
        "inflate-band-strict",
        "fuzzygk/baselines/astar.py",
        "blocked = center_distance_map(grid) - 0.5 <= radius",
        "blocked = center_distance_map(grid) - 0.5 < radius",
        "inflation's sure-blocked bound strict",
        _BASELINES,
        equivalent=(
            "the bound only decides which cells skip the exact test: a cell it no longer "
            "marks goes to cells_free_exact, which gives the same answer"
        ),
    ),
    Mutant(
        "rrt-no-steer",
        "fuzzygk/baselines/_rrt_kernel.py",
        "            qx = nx + (qx - nx) * (step / d)",
        "            qx = nx + (qx - nx) * (step / d) * 0.5",
        "RRT's kernel steers half a step in x",
        _BASELINES,
    ),
    Mutant(
        "quality-turn-limit-old-speed",
        "fuzzygk/baselines/quality.py",
        "limits = np.array([robot.turn_limit(float(v)) for v in speeds[1:]])",
        "limits = np.array([robot.turn_limit(float(v)) for v in speeds[:-1]])",
        "path quality takes the turn limit at the speed before the turn",
        (*_BASELINES, "tests/comparison/test_harness.py"),
    ),
)

MUTANTS = ISSUE_16 + PLANNER + SENSORS + GUIDE + FUZZY + RECORDERS + VIEWER + BASELINES
