"""Why one step of a recording did what it did: the work of
``fuzzygk explain run.mcap --step N [--json] [--plot rules.png]``.

MATLAB's Rule Viewer, from a file: the crisp inputs with their units, each input term's
membership, every rule that fired with its text and strength, the aggregated output set
(a small text plot; with ``--plot`` a figure of each fired rule's terms, clipped, and the
aggregated set with its centroid), the turn, what set the speed, whether the governor
replaced the fuzzy step and why, and the temporary target's mode. The facts come from
:func:`fuzzygk.recorders.why.explain_step`; the rule texts, terms and universes from the rule base
recorded with the run (the ``fuzzygk.config`` metadata), never from the installed
package.
"""

from __future__ import annotations

import numpy as np

from fuzzygk.errors import InputError


def load_step(path, step: int, on_damage: str = "warn"):
    """(recording, StepRecord) of ``step`` in the MCAP file ``path``.

    Raises
    ------
    InputError
        The file has no such step (the message gives the recorded range).
    """
    from fuzzygk.recorders.codec import decode_records

    from ._recording import open_recording

    rec = open_recording(path, on_damage=on_damage, steps_required=True)
    st = rec.steps
    lo, hi = (int(st["step"].min()), int(st["step"].max())) if st.height else (1, 0)
    # a step outside the recorded ones is never looked up (nor one past int64)
    got = (
        decode_records(rec, steps=range(step, step + 1), kinds=("step",))
        if lo <= step <= hi
        else []
    )
    if not got:
        have = (
            f"the recording has steps {lo} to {hi}" if st.height else "the recording has no steps"
        )
        raise InputError(f"no step {step}: {have}", source=str(path), field="--step")
    return rec, got[0]


def explain(path, step: int, threshold: float = 0.0, on_damage: str = "warn"):
    """(recording, :class:`fuzzygk.recorders.why.StepWhy`) of ``step`` of the recording ``path``."""
    from fuzzygk.recorders.why import explain_step

    rec, s = load_step(path, step, on_damage)
    rb = rec.config.get("rule_base") or {}
    st = rec.steps
    before = st.filter(st["step"] == step - 1)["speed"].to_list() if st.height else []
    previous = float(before[0]) if before else None
    return rec, explain_step(s, rb, rec.robot, threshold, previous_speed=previous)


def text_plot(w, width: int = 61, height: int = 8) -> list[str]:
    """The aggregated output set as lines of text: ``#`` under the curve, ``|`` at the
    centroid, the universe's ends and middle labelled in degrees of turn."""
    agg = np.nan_to_num(np.asarray(w.aggregated, dtype=np.float64))
    lo, hi = w.universe
    u = np.linspace(lo, hi, width)
    mu = np.interp(u, np.linspace(lo, hi, len(agg)), agg) if len(agg) else np.zeros(width)
    c = int(round((w.crisp - lo) / (hi - lo) * (width - 1))) if hi > lo else -1
    rows = []
    for r in range(height, 0, -1):
        level = (r - 0.5) / height
        line = "".join(
            "|" if j == c and not m >= level else ("#" if m >= level else " ")
            for j, m in enumerate(mu)
        )
        rows.append(f"  {'1.0' if r == height else '   '} {line}")
    axis = "".join("^" if j == c else "-" for j in range(width))
    rows.append(f"  0.0 {axis}")
    rot = w.crisp_deg / w.crisp if w.crisp else float("nan")
    left = f"{lo:+.0f} (right)"
    mid = f"{0.5 * (lo + hi):g}"
    right = f"{hi:+.0f} (left)"
    pad = width - len(left) - len(mid) - len(right)
    rows.append(f"      {left}{' ' * (pad // 2)}{mid}{' ' * (pad - pad // 2)}{right}")
    if np.isfinite(rot):
        rows.append(f"      (x {rot:.0f} deg of turn; ^ marks the centroid {w.crisp:+.3f})")
    else:
        rows.append(f"      (^ marks the centroid {w.crisp:+.3f})")
    return rows


def format_text(rec, w) -> str:
    """The explanation as text (fits 100 columns)."""
    from fuzzygk.recorders.why import MODE_TEXT, headline, turn_sentence

    name = rec.config.get("scenario_name") or rec.path.stem
    lines = [f"{name}: {headline(w)}", ""]
    lines.append(f"mode      {w.mode}: {MODE_TEXT.get(w.mode, w.mode)}")
    lines.append(
        f"target    ({w.target[0]:.1f}, {w.target[1]:.1f}), toward guide point {w.guide_index}"
    )
    if w.mode == "start":
        return "\n".join(lines)
    lines.append(f"turn      {turn_sentence(w)}")
    lines.append(
        f"speed     {w.speed:.2f} cells/step (asked for {w.speed_target:.2f}), "
        f"set by {w.speed_reason}"
    )
    gov = f"YES: {w.governor_reason}; it chose another step" if w.governor else "no"
    lines.append(f"governor  {gov}")
    if w.fallback and not w.governor:
        lines.append(f"fallback  {w.fallback}")
    lines += ["", "inputs (crisp value, unit; membership of each term)"]
    for i in w.inputs:
        phys = f" = {i.physical:.1f} {i.physical_unit}" if i.physical_unit else ""
        terms = "  ".join(f"{t} {m:.2f}" for t, m in i.terms)
        lines.append(f"  {i.name:<4} {i.value:8.3f} {i.unit}{phys}")
        lines.append(f"         {terms}")
    lines += ["", f"rules that fired: {len(w.rules)} of {w.n_rules} (strongest first)"]
    lines += [f"  {r.strength:.3f}  {r.name}  {r.text}" for r in w.rules]
    if not w.rules:
        lines.append("  (none: the planner steered straight at the target)")
    lo, hi = w.universe
    lines += ["", f"aggregated output set {w.output} over [{lo:+g}, {hi:+g}] (turn / max rotation)"]
    lines += text_plot(w)
    return "\n".join(lines)
