"""``fuzzygk rules``: a rule base file, checked against scikit-fuzzy and shown in words.

``fuzzygk rules check [FILE]`` evaluates the rule base (default: the packaged
``fuzzygk/fuzzy/rulebase.toml``; or a tuned or hand-written one) with the numba kernel the
planner runs (:class:`fuzzygk.fuzzy.FuzzySystem`) and with scikit-fuzzy
(:class:`fuzzygk.fuzzy.reference.ReferenceSystem`: the same declaration built as a
``skfuzzy.control.ControlSystem``) on ``--samples`` inputs drawn with ``--seed``, and
reports the largest difference of the crisp output with the input where it is, the
largest difference of a rule's firing strength, the samples where the two disagree on
whether any rule fired, and the share of samples where no rule fires (there the planner
steers straight at its target). Each input is drawn uniformly from its universe widened
by a tenth of its span on both sides (both clip to the universe), and one coordinate in
:data:`ON_GRID` is put exactly on one of the variable's sample points or breakpoints,
where two interpolations would part first.

The default ``--tolerance`` is 1e-6 in the output's units (``TURN``: the turn over the
robot's max rotation, so 6e-5 deg at 60 deg per step). Both evaluate the same sampled
memberships with the same min/max operations, so they agree to rounding (about 1e-15:
the centroid's sums in another order); 1e-6 is far below any turn the planner can show
(its step table prints 1e-6 rad) and far above rounding, so a difference above it is a
real one: a membership shape, a clause or an operator that the two read differently.

``fuzzygk rules show [FILE]`` prints the variables with their universes and terms and
every rule in words.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from fuzzygk import exitcodes

#: Default number of sampled inputs of ``rules check`` (seconds: scikit-fuzzy takes a few
#: milliseconds an input, the kernel microseconds).
SAMPLES = 2000
#: Default largest allowed difference of the crisp output, in the output's units.
TOLERANCE = 1e-6
#: Share of input coordinates put exactly on a sample point or breakpoint.
ON_GRID = 0.15
#: How far beyond each universe inputs are drawn, as a share of its span.
BEYOND = 0.1

EPILOG = (
    "rules check exits 1 when the kernel and scikit-fuzzy differ by more than --tolerance,\n"
    "or disagree on whether any rule fired, on one sample or more."
)


@dataclass(frozen=True)
class RulesCheck:
    """The outcome of :func:`check_rule_base`.

    Attributes
    ----------
    source : str
        The rule base file.
    output : str
        The output variable's name (the crisp value's units are its universe's).
    samples, seed : int
    tolerance : float
    max_difference : float
        Largest ``|kernel - scikit-fuzzy|`` of the crisp output over the samples.
    worst_inputs : dict
        Input name -> value of the sample with that difference.
    worst_kernel, worst_reference : float
        The two crisp outputs at that sample.
    max_strength_difference : float
        Largest difference of one rule's firing strength over the samples.
    fired_mismatches : int
        Samples where one fired a rule and the other did not.
    no_rule_fired : int
        Samples where no rule fired (the kernel's status; the reference's when they agree).
    """

    source: str
    output: str
    samples: int
    seed: int
    tolerance: float
    max_difference: float
    worst_inputs: dict
    worst_kernel: float
    worst_reference: float
    max_strength_difference: float
    fired_mismatches: int
    no_rule_fired: int

    @property
    def ok(self) -> bool:
        """Within the tolerance on every sample, and agreeing on whether a rule fired."""
        return self.max_difference <= self.tolerance and self.fired_mismatches == 0

    @property
    def no_rule_share(self) -> float:
        """Share of the samples where no rule fired."""
        return self.no_rule_fired / self.samples

    def as_dict(self) -> dict:
        """Every field, ``ok`` and ``no_rule_share``, for ``--json``."""
        return {**asdict(self), "ok": self.ok, "no_rule_share": self.no_rule_share}


def sample_inputs(rulebase, n: int, seed: int) -> np.ndarray:
    """``(n, n_inputs)`` inputs of ``rulebase``: uniform over each universe widened by
    :data:`BEYOND` of its span on both sides, :data:`ON_GRID` of the coordinates exactly on
    one of the variable's sample points or breakpoints."""
    from fuzzygk.fuzzy.rulebase import universe_grid

    rng = np.random.default_rng(seed)
    columns = []
    for var in rulebase.inputs:
        lo, hi = var.universe
        span = hi - lo
        x = rng.uniform(lo - BEYOND * span, hi + BEYOND * span, size=n)
        on = rng.random(n) < ON_GRID
        x[on] = rng.choice(universe_grid(var), size=int(on.sum()))
        columns.append(x)
    return np.column_stack(columns)


def check_rule_base(fis, samples: int = SAMPLES, seed: int = 0, tolerance: float = TOLERANCE):
    """The kernel of ``fis`` (a :class:`fuzzygk.fuzzy.FuzzySystem`) against scikit-fuzzy on
    ``samples`` inputs drawn with ``seed`` (:func:`sample_inputs`).

    Returns
    -------
    RulesCheck
    """
    from fuzzygk.fuzzy.reference import ReferenceSystem

    reference = ReferenceSystem(fis.rulebase)
    xs = sample_inputs(fis.rulebase, samples, seed)
    worst, worst_pair, strength, mismatches, quiet = -1.0, (math.nan, math.nan), 0.0, 0, 0
    worst_x = xs[0]
    for x in xs:
        a, b = fis.evaluate(x), reference.evaluate(x)
        mismatches += a.fired != b.fired
        quiet += not a.fired
        diff = abs(a.crisp - b.crisp)
        if not diff <= worst:  # a NaN is the worst of all
            worst, worst_pair, worst_x = diff, (a.crisp, b.crisp), x
        strength = max(strength, float(np.max(np.abs(a.strengths - b.strengths), initial=0.0)))
    return RulesCheck(
        source=fis.source,
        output=fis.output_name,
        samples=samples,
        seed=seed,
        tolerance=tolerance,
        max_difference=float(worst),
        worst_inputs=dict(zip(fis.input_names, map(float, worst_x), strict=True)),
        worst_kernel=float(worst_pair[0]),
        worst_reference=float(worst_pair[1]),
        max_strength_difference=strength,
        fired_mismatches=int(mismatches),
        no_rule_fired=int(quiet),
    )


def format_check(c: RulesCheck) -> str:
    """The check as text."""
    where = ", ".join(f"{k} {v:.6g}" for k, v in c.worst_inputs.items())
    verdict = "OK" if c.ok else "DIFFERENT"
    lines = [
        f"rule base      {c.source}",
        f"samples        {c.samples} (seed {c.seed}), kernel vs scikit-fuzzy",
        f"{c.output:<14} max |diff| {c.max_difference:.3g} (tolerance {c.tolerance:g}): kernel "
        f"{c.worst_kernel:.9g}, scikit-fuzzy {c.worst_reference:.9g}",
        f"  at           {where}",
        f"rule strength  max |diff| {c.max_strength_difference:.3g}",
        f"no rule fired  {c.no_rule_fired} of {c.samples} samples ({c.no_rule_share:.1%}); "
        f"fired in one but not the other: {c.fired_mismatches}",
        f"{verdict}: "
        + (
            "the kernel evaluates this rule base as scikit-fuzzy does"
            if c.ok
            else "the kernel and scikit-fuzzy differ on this rule base"
        ),
    ]
    return "\n".join(lines)


def format_rules(fis) -> str:
    """The variables (universe, terms) and every rule in words."""
    rb = fis.rulebase

    def variable(v, kind):
        terms = ", ".join(f"{t.name} {t.mf}{list(t.params)}" for t in v.terms)
        return [f"  {kind} {v.name} [{v.universe[0]:g}, {v.universe[1]:g}]: {terms}"]

    lines = [f"rule base {fis.source}: {len(rb.inputs)} inputs, {len(rb.rules)} rules", ""]
    for v in rb.inputs:
        lines += variable(v, "input ")
    lines += variable(rb.output, "output")
    lines.append("")
    lines += [f"  {name}  {text}" for name, text in zip(fis.rule_names, fis.rule_texts)]
    return "\n".join(lines)


def _samples_arg(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be a whole number >= 1")
    return n


def _seed_arg(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = -1
    if not 0 <= n < 2**32:
        raise argparse.ArgumentTypeError(f"{text!r} must be a whole number from 0 to 2**32 - 1")
    return n


def _tolerance_arg(text: str) -> float:
    try:
        t = float(text)
    except ValueError:
        t = -1.0
    if not (math.isfinite(t) and t >= 0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number >= 0")
    return t


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.epilog = EPILOG
    sub = p.add_subparsers(dest="rules_command", required=True, metavar="{check,show}")
    file_help = "rule base TOML (default: the packaged fuzzygk/fuzzy/rulebase.toml)"
    c = sub.add_parser(
        "check",
        help="evaluate the rule base with scikit-fuzzy and the kernel, report the difference",
        description="Evaluate the rule base with the numba kernel the planner runs and with "
        "scikit-fuzzy (fuzzygk.fuzzy.reference) on sampled inputs; report the largest "
        "difference of the crisp output, where it is, and the share of samples where no "
        "rule fires.",
        epilog=f"{EPILOG}\n\n{exitcodes.EPILOG}",
    )
    c.add_argument("file", nargs="?", type=Path, metavar="FILE", help=file_help)
    c.add_argument(
        "--samples",
        type=_samples_arg,
        default=SAMPLES,
        metavar="N",
        help=f"sampled inputs (default {SAMPLES})",
    )
    c.add_argument("--seed", type=_seed_arg, default=0, help="of the samples (default 0)")
    c.add_argument(
        "--tolerance",
        type=_tolerance_arg,
        default=TOLERANCE,
        help=f"largest allowed difference of the crisp output, its units (default {TOLERANCE:g})",
    )
    c.add_argument("--json", action="store_true", help="print JSON instead of text")
    s = sub.add_parser("show", help="the variables and every rule in words")
    s.add_argument("file", nargs="?", type=Path, metavar="FILE", help=file_help)


def run(args) -> int:
    from fuzzygk.fuzzy import FuzzySystem

    fis = FuzzySystem.from_toml(args.file)  # a bad file: InputError naming it (exit 2)
    if args.rules_command == "show":
        print(format_rules(fis))
        return exitcodes.DONE
    c = check_rule_base(fis, args.samples, args.seed, args.tolerance)
    if args.json:
        from fuzzygk.jsonout import dumps_strict

        print(dumps_strict(c.as_dict(), {"max_difference": "an output was not a number"}))
    else:
        print(format_check(c))
    return exitcodes.DONE if c.ok else exitcodes.NOT_DONE
