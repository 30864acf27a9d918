"""The reference: the same declared rule base built as a scikit-fuzzy ControlSystem.

Facts about scikit-fuzzy 0.5.0 (``skfuzzy/control``) this module relies on, read in
its source:

* Fuzzification (``CrispValueCalculator.fuzz``) is ``np.interp`` of each term's
  *sampled* membership function on the universe samples, so the universe samples
  here are exactly the compiled rule base's (:func:`~fuzzygk.fuzzy.rulebase.universe_grid`)
  and the membership functions are sampled by ``skfuzzy.trimf`` / ``trapmf``.
* Inputs outside a universe are clipped to it (``clip_to_bounds=True``, the default,
  with ``np.fmin`` / ``np.fmax``); with ``clip_to_bounds=False`` they raise
  ``IndexError``. NaN passes the bound checks and yields NaN memberships, so this
  reference refuses NaN rather than report nonsense.
* ``ControlSystem.rules`` returns a new ``RuleOrderGenerator`` on every access, which
  recomputes the rule order with ``networkx.compose`` over the whole graph: that is the
  ~50 ms of every ``compute()`` (and of ``reset()``). The order cannot change the
  result here (no intermediate variables; max is commutative), so
  :class:`FixedOrderControlSystem` computes it once per graph.
* With ``cache=False`` every internal is cleared at the end of ``compute()``. With the
  default ``cache=True`` the internals stay readable, keyed by the simulation:
  ``term.membership_value[sim]`` (input terms, and the cut of each output term),
  ``rule.aggregate_firing[sim]`` (firing strength) and
  ``CrispValueCalculator(consequent, sim).find_memberships()`` (the aggregated set on
  the universe joined by the cut-level crossings, which is what is defuzzified). The
  cache also answers a repeated input from memory and never refreshes ``sim.output``
  when the cached run had no output, so :meth:`ReferenceSystem.evaluate` calls
  ``sim.reset()`` after reading each run.
* When no rule fires, defuzzification raises ``EmptyMembershipError`` and, with
  ``lenient=True`` (the default), the output is silently left out of ``sim.output``.
* An input that no rule reads is not part of the control system: setting it raises
  ``ValueError: Unexpected input`` and its terms have no membership for the simulation.
  Such an input is left unset and its memberships are fuzzified here as scikit-fuzzy
  fuzzifies the others (``np.interp`` of the sampled function, the input clipped).
"""

from __future__ import annotations

import math

import numpy as np
import skfuzzy
from skfuzzy import control as ctrl
from skfuzzy.control.controlsystem import CrispValueCalculator, RuleOrderGenerator

from .rulebase import Rulebase, universe_grid
from .system import STATUS_NO_RULE_FIRED, STATUS_OK, Evaluation


class FixedOrderControlSystem(ctrl.ControlSystem):
    """A ``ControlSystem`` whose rule order is computed once per rule graph.

    Stock ``ControlSystem.rules`` rebuilds the order on every access (every
    ``compute()``); everything else is scikit-fuzzy's own code.
    """

    @property
    def rules(self):
        cached = self.__dict__.get("_fixed_rule_order")
        if cached is None or cached[0] is not self.graph:
            cached = (self.graph, list(RuleOrderGenerator(self)))
            self.__dict__["_fixed_rule_order"] = cached
        return iter(cached[1])


def _mf(universe, term):
    p = np.asarray(term.params, dtype=np.float64)
    if term.mf == "trimf":
        return skfuzzy.trimf(universe, p)
    if term.mf == "trapmf":
        return skfuzzy.trapmf(universe, p)
    raise ValueError(f"unknown membership function {term.mf!r}")


def _fuzzify(antecedent, term, value: float) -> float:
    """The membership of ``value`` in ``term`` of an input no rule reads, as scikit-fuzzy
    fuzzifies the inputs it reads: the input clipped to the universe, the sampled function
    interpolated."""
    u = antecedent.universe
    return float(np.interp(min(max(value, u[0]), u[-1]), u, term.mf))


def build_control_system(rulebase: Rulebase, *, fixed_order: bool = True):
    """Build the scikit-fuzzy system of a rule base.

    Parameters
    ----------
    rulebase : Rulebase
    fixed_order : bool
        True: :class:`FixedOrderControlSystem` (fast); False: stock ``ControlSystem``.

    Returns
    -------
    system : skfuzzy.control.ControlSystem
    antecedents : list of skfuzzy.control.Antecedent, input order
    consequent : skfuzzy.control.Consequent
    rules : list of skfuzzy.control.Rule, declaration order
    """
    antecedents = []
    for v in rulebase.inputs:
        a = ctrl.Antecedent(universe_grid(v), v.name)
        for t in v.terms:
            a[t.name] = _mf(a.universe, t)
        antecedents.append(a)
    out = rulebase.output
    consequent = ctrl.Consequent(universe_grid(out), out.name, defuzzify_method="centroid")
    for t in out.terms:
        consequent[t.name] = _mf(consequent.universe, t)
    by_name = {a.label: a for a in antecedents}
    rules = []
    for r in rulebase.rules:
        expr = None
        for var, term, neg in r.antecedent:
            clause = by_name[var][term]
            if neg:
                clause = ~clause
            expr = clause if expr is None else expr & clause
        rules.append(ctrl.Rule(expr, consequent[r.consequent], label=r.name))
    cls = FixedOrderControlSystem if fixed_order else ctrl.ControlSystem
    return cls(rules), antecedents, consequent, rules


class ReferenceSystem:
    """Evaluate a rule base with scikit-fuzzy, reading back every internal.

    One ``ControlSystemSimulation`` is kept and reused.

    Parameters
    ----------
    rulebase : Rulebase
    fixed_order : bool
        See :func:`build_control_system`.
    """

    def __init__(self, rulebase: Rulebase, *, fixed_order: bool = True):
        self.rulebase = rulebase
        self.system, self.antecedents, self.consequent, self.rules = build_control_system(
            rulebase, fixed_order=fixed_order
        )
        self.sim = ctrl.ControlSystemSimulation(self.system, flush_after_run=10**9)
        #: The antecedents some rule reads (the others are not in the control system).
        self.read = frozenset(self.system.antecedents)
        self.last_joined = None  #: (universe, mf) that scikit-fuzzy defuzzified last

    def evaluate(self, inputs) -> Evaluation:
        """One ``compute()``; the result in the form of :class:`~.system.Evaluation`.

        Raises
        ------
        ValueError
            On a NaN input (scikit-fuzzy would propagate NaN memberships).
        """
        x = np.array(inputs, dtype=np.float64)
        if x.shape != (len(self.antecedents),):
            raise ValueError(f"expected {len(self.antecedents)} inputs, got shape {x.shape}")
        if np.isnan(x).any():
            raise ValueError("the scikit-fuzzy reference does not take NaN inputs")
        sim = self.sim
        for a, value in zip(self.antecedents, x):
            if a in self.read:
                sim.input[a.label] = float(value)
        sim.compute()
        memberships = np.array(
            [
                t.membership_value[sim] if a in self.read else _fuzzify(a, t, value)
                for a, value in zip(self.antecedents, x)
                for t in a.terms.values()
            ],
            dtype=np.float64,
        )
        strengths = np.array([r.aggregate_firing[sim] for r in self.rules], dtype=np.float64)
        label = self.consequent.label
        universe = self.consequent.universe
        if label in sim.output:
            crisp = float(sim.output[label])
            joined_x, joined_mf, _ = CrispValueCalculator(self.consequent, sim).find_memberships()
            aggregated = joined_mf[np.searchsorted(joined_x, universe)]
            self.last_joined = (joined_x, joined_mf)
            code = STATUS_OK
        else:
            crisp = 0.0
            aggregated = np.zeros(universe.size)
            self.last_joined = None
            code = STATUS_NO_RULE_FIRED
        sim.reset()
        if not math.isfinite(crisp):
            raise RuntimeError(f"scikit-fuzzy returned {crisp} for {x}")
        return Evaluation.from_status(x, memberships, strengths, aggregated, crisp, code)
