"""Why a fuzzy plan failed, from its own step table and fuzzy trace.

:func:`explain_failure` reads the last :data:`WINDOW` steps a failed plan took (the step it
failed at is not taken, so it is not in the table) and names:

* the failure's **kind** (``boxed in``, ``stalled``, ``step budget``, ``no guide
  sequence``) and the **step** it happened at;
* the **limit** that stopped progress: no clear first step from the start pose, the
  cruise floor (the robot cannot slow down, so it cannot wait for a turn), the turn limit
  at its speed (the fuzzy turn was clipped), the governor (it replaced the fuzzy steps
  that collided or led to a dead end), or the rules themselves (the fuzzy turns were
  taken as they were and still led nowhere);
* the **rules** that fired most strongly over those steps (mean firing strength), with the
  output term each one asks for;
* what the robot did last: its speed against the floor, the fuzzy turn against the limit,
  the front distance F and the heading deviation HE (when the rule base reads them).
"""

from __future__ import annotations

import math
import re
from collections import Counter

import numpy as np

#: Steps before the failure that the explanation reads.
WINDOW = 10
#: Rules named in an explanation.
TOP_RULES = 3
#: A share of the window at least this large names its limit.
MAJORITY = 0.5

_KINDS = (
    (re.compile(r"^boxed in"), "boxed in"),
    (re.compile(r"^stalled"), "stalled"),
    (re.compile(r"^step budget"), "step budget"),
    (re.compile(r"guide sequence"), "no guide sequence"),
    (re.compile(r"not reachable from the start"), "goal not reachable"),
)
_AT_STEP = re.compile(r"at step (\d+)")


def failure_kind(reason: str) -> str:
    """``boxed in``, ``stalled``, ``step budget``, ``no guide sequence``, ``goal not
    reachable`` (the reach test closed the goal off), or the reason's
    text before its first colon."""
    for pattern, kind in _KINDS:
        if pattern.search(reason):
            return kind
    return reason.split(":", 1)[0].strip()


def failure_step(result) -> int:
    """The step a plan failed at: the one its reason names (boxed in: the step it found
    no clear step for), else the last step taken (the stall detector and the step budget
    stop the plan after it)."""
    m = _AT_STEP.search(result.reason)
    return int(m.group(1)) if m else len(result.table)


def _window_stats(result, robot, window: int) -> dict:
    """Shares over the last ``window`` steps: governor, fuzzy turn clipped, at the floor."""
    t = result.table
    rows = np.arange(max(1, len(t) - window), len(t))
    if rows.size == 0:
        return {"rows": rows, "governor": 0.0, "clipped": 0.0, "floor": 0.0, "fallback": ""}
    fallback = [str(f) for f in t.fallback[rows]]
    crisp = np.asarray(result.fuzzy.crisp)[rows]
    speed = np.asarray(t.speed)[rows]
    limits = np.array([robot.turn_limit(float(v)) for v in speed])
    clipped = np.abs(crisp * robot.max_rotation) > limits + 1e-9
    common = Counter(f for f in fallback if f).most_common(1)
    return {
        "rows": rows,
        "governor": float(np.mean(["governor" in f for f in fallback])),
        "clipped": float(np.mean(clipped)),
        "floor": float(np.mean(speed <= robot.cruise_floor + 1e-9)),
        "fallback": f"{common[0][0]} ({common[0][1]}x)" if common else "",
    }


def _top_rules(result, fis, rows) -> list[tuple[str, str, float]]:
    """(rule, output term, mean strength) of the strongest rules over ``rows``."""
    if rows.size == 0:
        return []
    strengths = np.asarray(result.fuzzy.strengths)[rows].mean(axis=0)
    order = np.argsort(-strengths, kind="stable")[:TOP_RULES]
    rules = fis.rulebase.rules
    return [(rules[i].name, rules[i].consequent, float(strengths[i])) for i in order]


def _limit(kind: str, stats: dict, end_speed: float, robot, top, he: float) -> str:
    """The limit that stopped progress (see the module notes); ``top`` the strongest
    rule (name, output term, strength) or None, ``he`` the last heading deviation."""
    floor = robot.cruise_floor
    turn = math.degrees(robot.turn_limit(end_speed))
    if kind == "no guide sequence":
        return "footprint: no guide sequence the footprint fits"
    if kind == "goal not reachable":
        return "footprint: no way from start to goal as wide as the robot"
    if stats["rows"].size == 0:
        return (
            f"start: no clear first step from speed {end_speed:g} (at least {floor:g}, "
            f"turning at most {math.degrees(robot.turn_limit(floor)):.0f} deg)"
        )
    if kind == "boxed in" and end_speed <= floor + 1e-9:
        return f"cruise floor: at {floor:g} a step it can neither stop nor turn over {turn:.0f} deg"
    if stats["governor"] >= MAJORITY:
        return f"governor: replaced {stats['governor']:.0%} of the last fuzzy steps"
    if stats["clipped"] >= MAJORITY:
        return f"turn limit: fuzzy turn clipped to {turn:.0f} deg in {stats['clipped']:.0%}"
    if kind == "boxed in":
        return f"turn limit: no clear turn within {turn:.0f} deg at speed {end_speed:.2f}"
    if top is None:
        return "rules: the fuzzy turns, taken as they were, made no progress"
    off = "" if math.isnan(he) else f" with the target {abs(math.degrees(he)):.0f} deg off"
    return f"rules: {top[0]} ({top[1]}) dominated{off}, and the turns made no progress"


def _input(result, fis, name: str) -> float:
    """The last logged value of input ``name`` (nan when the rule base has none)."""
    if name not in fis.input_names or len(result.table) < 2:
        return math.nan
    return float(np.asarray(result.fuzzy.inputs)[-1, fis.input_names.index(name)])


def explain_failure(result, fis, window: int = WINDOW) -> dict:
    """The explanation of a failed plan (see the module notes).

    Parameters
    ----------
    result : fuzzygk.planner.PlanResult
    fis : fuzzygk.fuzzy.FuzzySystem
        The rule base the plan ran with (names the trace's rules and inputs).
    window : int
        Steps read before the failure.

    Returns
    -------
    dict
        ``kind``, ``fail_step``, ``limit`` (one phrase), ``rules`` ("R13 left_big 0.62,
        ..."), ``end_speed``, ``governor_share``, ``clipped_share``, ``floor_share``,
        ``fallback`` (the most common fallback message), ``text`` (all of it on one line).
    """
    robot = result.scenario.robot
    kind = failure_kind(result.reason)
    stats = _window_stats(result, robot, window)
    end_speed = float(result.table.speed[-1])
    top = _top_rules(result, fis, stats["rows"])
    rules = ", ".join(f"{n} {c} {s:.2f}" for n, c, s in top)
    f_steps, he = _input(result, fis, "F"), _input(result, fis, "HE")
    limit = _limit(kind, stats, end_speed, robot, top[0] if top else None, he)
    text = (
        f"{kind} at step {failure_step(result)}; {limit}; speed {end_speed:.2f} "
        f"(floor {robot.cruise_floor:g}); last {len(stats['rows'])} steps: governor "
        f"{stats['governor']:.0%}, turn clipped {stats['clipped']:.0%}; rules {rules or '-'}"
        + ("" if math.isnan(f_steps) else f"; F {f_steps:.1f} steps")
        + ("" if math.isnan(he) else f", HE {math.degrees(he):.0f} deg")
        + (f"; fallback {stats['fallback']}" if stats["fallback"] else "")
    )
    return {
        "kind": kind,
        "fail_step": failure_step(result),
        "limit": limit,
        "rules": rules,
        "end_speed": end_speed,
        "governor_share": stats["governor"],
        "clipped_share": stats["clipped"],
        "floor_share": stats["floor"],
        "fallback": stats["fallback"],
        "text": text,
    }
