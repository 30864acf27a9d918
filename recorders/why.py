"""Why a step did what it did: one StepRecord read against the run's own rule base.

The facts of MATLAB's Rule Viewer, for one step of a recording: the crisp inputs with their
units, each input term's membership, the rules that fired (their text and strength), the
aggregated output set on its universe and its centroid, the turn taken, what set the speed
(:attr:`fuzzygk.records.StepRecord.speed_bound`), whether the governor replaced the fuzzy
step, and the temporary target's mode. ``fuzzygk explain`` prints them
(:mod:`fuzzygk.viewer.explain`); the Rerun recording shows :func:`markdown` of each step beside the
map.

Rule texts, term names and universes come from the rule base *recorded with the run*
(:attr:`fuzzygk.records.RunConfig.rule_base`), never from the installed package; the units
of the inputs come from how the planner measures them
(:data:`fuzzygk.controller.CONTROLLER_INPUTS`) and the recorded robot.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from fuzzygk.controller import CONTROLLER_INPUTS

__all__ = [
    "FiredRule",
    "InputReading",
    "MODE_TEXT",
    "StepWhy",
    "explain_step",
    "headline",
    "markdown",
    "membership",
    "speed_reason",
    "turn_sentence",
]

#: StepRecord.speed_bound -> what it means, in words.
SPEED_REASONS = {
    "max_speed": "the robot's max speed",
    "turn": "the turn ceiling (a turn this large is allowed only up to this speed)",
    "braking": "the braking ceiling sqrt(2 a d): it can still stop before the obstacle ahead",
    "goal": "the goal ceiling: it slows to reach the goal region at the cruise floor",
    "acceleration": "the acceleration limit (the speed law asked for more)",
    "deceleration": "the deceleration limit (the speed law asked for less)",
    "cruise_floor": "the cruise floor (the speed law asked for less)",
    "corner": "the corner ceiling: it can still slow for the guide's coming corner",
    "stop": "braking to a stop (an obstacle or a held corner ahead)",
    "spot": "standing: it turns on the spot toward the target",
    "governor": "the governor, which chose another collision-free step",
}


@dataclass(frozen=True)
class InputReading:
    """One crisp input of the fuzzy controller and its terms' memberships."""

    name: str
    value: float
    unit: str  #: the unit of ``value`` ("steps at full speed", "rad", ...)
    meaning: str  #: what is measured
    physical: float  #: ``value`` in ``physical_unit`` (NaN when there is none)
    physical_unit: str  #: "cells" or "deg" ("" when there is none)
    terms: tuple[tuple[str, float], ...]  #: (term, membership) in rule-base order


@dataclass(frozen=True)
class FiredRule:
    """A rule whose firing strength is above the threshold."""

    name: str
    strength: float
    text: str  #: as recorded: "IF HE is zero AND F is NOT near THEN TURN is straight"
    then: str  #: the output term
    purpose: str


@dataclass(frozen=True)
class StepWhy:
    """Everything :func:`explain_step` finds about one step (angles in radians, ``_deg``
    in degrees; distances in cells; speeds in cells per step)."""

    step: int
    mode: str
    guide_index: int
    target: tuple[float, float]
    inputs: tuple[InputReading, ...]
    rules: tuple[FiredRule, ...]  #: strongest first
    n_rules: int
    output: str  #: the output variable's name
    universe: tuple[float, float]
    aggregated: np.ndarray  #: (n_out,) the aggregated output set over ``universe``
    crisp: float  #: its centroid (turn / max_rotation)
    crisp_deg: float  #: the fuzzy turn, ``crisp * max_rotation``, degrees
    turn_rad: float  #: the turn taken
    turn_deg: float
    fired: bool
    speed: float
    speed_target: float
    speed_bound: str
    speed_reason: str
    fallback: str
    governor: bool  #: the governor replaced the fuzzy step
    governor_reason: str

    def as_dict(self) -> dict:
        """JSON-ready: arrays as lists, NaN as None."""
        out = asdict(self)
        out["aggregated"] = [_num(v) for v in np.asarray(self.aggregated).tolist()]
        return _finite(out)


def _num(v):
    return None if isinstance(v, float) and not math.isfinite(v) else v


def _finite(d):
    if isinstance(d, dict):
        return {k: _finite(v) for k, v in d.items()}
    if isinstance(d, (list, tuple)):
        return [_finite(v) for v in d]
    return _num(d)


def membership(mf: str, params, u: np.ndarray) -> np.ndarray:
    """(N,) membership of ``u`` (N,) in a term: ``mf`` "trimf" with ``params`` [a, b, c]
    or "trapmf" with [a, b, c, d] (scikit-fuzzy's definitions), evaluated exactly (the
    planner reads memberships off sampled curves; the two agree at the samples)."""
    p = [float(v) for v in params]
    if mf == "trimf":
        p = [p[0], p[1], p[1], p[2]]
    a, b, c, d = p
    up = np.where(u >= b, 1.0, (u - a) / (b - a)) if b > a else (u >= a).astype(float)
    down = np.where(u <= c, 1.0, (d - u) / (d - c)) if d > c else (u <= d).astype(float)
    return np.clip(np.minimum(up, down), 0.0, 1.0)


#: Planner modes (:data:`fuzzygk.planner.MODES`) -> what the temporary target does.
MODE_TEXT = {
    "start": "the start pose (no inference)",
    "blend": "the temporary target slides from the next guide point toward the one after it",
    "fixed": "a narrow, large-angle turn: the target is held on the next guide point",
    "goal": "the goal is in line of sight: the target is locked on it",
    "reactive": "no guide sequence (the reactive planner): the target is the goal",
}


def speed_reason(bound: str) -> str:
    """What ``bound`` (a StepRecord.speed_bound) means, in words."""
    if not bound:
        return "not recorded (the start pose, or a file written before fuzzygk recorded it)"
    return SPEED_REASONS.get(bound, bound)


def _unit(name: str, robot: dict, pace: float) -> tuple[str, str, str, float]:
    """(unit, meaning, physical unit, factor to it) of input ``name``; ``pace`` is
    max(speed before the step, cruise floor), NaN when unknown."""
    m = CONTROLLER_INPUTS.get(name)
    if m is None:
        return "", "", "", math.nan
    if m.per == "pace":
        return "steps at the current pace", m.what, "cells", pace
    if m.per == "max_speed":
        return "steps at full speed", m.what, "cells", _robot(robot, "max_speed")
    if m.per == "max_rotation":
        return "x max_rotation", m.what, "deg", math.degrees(_robot(robot, "max_rotation"))
    return "rad", m.what, "deg", math.degrees(1.0)


def _pace(previous_speed, robot: dict) -> float:
    if previous_speed is None:
        return math.nan
    return max(float(previous_speed), _robot(robot, "cruise_floor"))


def _robot(robot: dict, key: str) -> float:
    v = (robot or {}).get(key)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def _inputs(step, rule_base: dict, robot: dict, pace: float) -> tuple[InputReading, ...]:
    out, k = [], 0
    mus = np.asarray(step.memberships, dtype=np.float64)
    values = np.asarray(step.inputs, dtype=np.float64)
    for i, spec in enumerate(rule_base.get("inputs") or []):
        names = [str(t.get("name", "")) for t in spec.get("terms") or []]
        terms = tuple((t, float(mus[k + j])) for j, t in enumerate(names) if k + j < len(mus))
        k += len(names)
        name = str(spec.get("name", f"in_{i}"))
        unit, meaning, punit, factor = _unit(name, robot, pace)
        value = float(values[i]) if i < len(values) else math.nan
        meaning = meaning or str(spec.get("purpose", ""))
        out.append(InputReading(name, value, unit, meaning, value * factor, punit, terms))
    return tuple(out)


def _fired(step, rule_base: dict, threshold: float) -> tuple[FiredRule, ...]:
    rules = rule_base.get("rules") or []
    w = np.asarray(step.strengths, dtype=np.float64)
    out = []
    for i in np.argsort(-np.nan_to_num(w), kind="stable").tolist():
        if not w[i] > threshold:
            break
        r = rules[i] if i < len(rules) else {}
        name, then = str(r.get("name", f"rule {i}")), str(r.get("then", ""))
        text = str(r.get("text") or name)
        out.append(FiredRule(name, float(w[i]), text, then, str(r.get("purpose", ""))))
    return tuple(out)


def explain_step(
    step, rule_base: dict, robot: dict, threshold: float = 0.0, previous_speed=None
) -> StepWhy:
    """The explanation of ``step`` (a :class:`fuzzygk.records.StepRecord`).

    Parameters
    ----------
    step : StepRecord
    rule_base : dict
        The recorded rule base (:attr:`RunConfig.rule_base`): inputs with their terms,
        rules with ``name``, ``text``, ``then``, the output with its universe.
    robot : dict
        The recorded robot (:attr:`RunConfig.robot`): ``max_speed`` and ``max_rotation``
        turn the inputs into cells and degrees.
    threshold : float
        A rule fired when its strength is above this.
    previous_speed : float, optional
        The speed before the step: the obstacle distances are measured in steps at
        ``max(previous speed, cruise floor)`` (their cells are NaN without it).
    """
    rb = rule_base or {}
    out = rb.get("output") or {}
    lo, hi = (out.get("universe") or (-1.0, 1.0))[:2]
    rot = _robot(robot, "max_rotation")
    fallback = str(step.fallback or "")
    gov = [p.strip() for p in fallback.split(";") if p.strip().startswith("governor")]
    return StepWhy(
        step=int(step.step),
        mode=str(step.mode),
        guide_index=int(step.guide_index),
        target=(float(step.target[0]), float(step.target[1])),
        inputs=_inputs(step, rb, robot, _pace(previous_speed, robot)),
        rules=_fired(step, rb, threshold),
        n_rules=len(step.strengths),
        output=str(out.get("name", "output")),
        universe=(float(lo), float(hi)),
        aggregated=np.asarray(step.aggregated, dtype=np.float64),
        crisp=float(step.crisp),
        crisp_deg=math.degrees(float(step.crisp) * rot),
        turn_rad=float(step.turn),
        turn_deg=math.degrees(float(step.turn)),
        fired=bool(step.fired),
        speed=float(step.speed),
        speed_target=float(step.speed_target),
        speed_bound=str(step.speed_bound),
        speed_reason=speed_reason(str(step.speed_bound)),
        fallback=fallback,
        governor=bool(gov),
        governor_reason=gov[0].removeprefix("governor:").strip() if gov else "",
    )


def headline(w: StepWhy) -> str:
    """One line: the step, its mode, the turn and speed taken."""
    if w.mode == "start":
        return f"step {w.step}: the start pose (no inference)"
    return (
        f"step {w.step} ({w.mode}, toward guide point {w.guide_index}): turn "
        f"{w.turn_deg:+.1f} deg, speed {w.speed:.2f} cells/step"
    )


def turn_sentence(w: StepWhy) -> str:
    """The turn taken and the fuzzy turn it came from: the turn line of both explanations
    (this module's Markdown, ``fuzzygk explain``'s text)."""
    src = "a rule fired" if w.fired else "no rule fired"
    return (
        f"{w.turn_deg:+.1f} deg taken; fuzzy turn {w.crisp_deg:+.1f} deg "
        f"(centroid {w.crisp:+.3f} x max rotation; {src})"
    )


def markdown(w: StepWhy, max_rules: int = 8) -> str:
    """The explanation as a short Markdown document (the Rerun ``why`` panel)."""
    lines = [f"**{headline(w)}**", ""]
    if w.mode == "start":
        return "\n".join(lines)
    lines.append(f"- turn {turn_sentence(w)}")
    lines.append(f"- speed set by {w.speed_reason}")
    if w.governor:
        lines.append(f"- **governor**: {w.governor_reason}, it chose another step")
    elif w.fallback:
        lines.append(f"- **fallback**: {w.fallback}")
    mode = MODE_TEXT.get(w.mode, w.mode)
    lines.append(f"- target ({w.target[0]:.1f}, {w.target[1]:.1f}), mode {w.mode}: {mode}")
    lines += ["", f"{len(w.rules)} of {w.n_rules} rules fired:", ""]
    for r in w.rules[:max_rules]:
        lines.append(f"- {r.strength:.2f} **{r.name}** {r.text}")
    if len(w.rules) > max_rules:
        lines.append(f"- ... {len(w.rules) - max_rules} more")
    lines += ["", "inputs:", ""]
    for i in w.inputs:
        phys = f" = {i.physical:.1f} {i.physical_unit}" if i.physical_unit else ""
        top = max(i.terms, key=lambda t: t[1], default=("", 0.0))
        lines.append(f"- {i.name} {i.value:.3f} {i.unit}{phys} (mostly {top[0]} {top[1]:.2f})")
    return "\n".join(lines)
