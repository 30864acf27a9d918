"""Load, validate and compile the declared Mamdani rule base (paper section 4).

The fuzzy inference system is declared once, as data, in a TOML file
(``rulebase.toml`` beside this module): input and output variables with their
universes and membership functions, and named rules whose antecedents are
conjunctions of ``input is [NOT] term`` clauses. :func:`load_rulebase` reads and
validates such a file into a :class:`Rulebase` (the declaration, as immutable
Python objects); :func:`compile_rulebase` turns that into the flat arrays of a
:class:`CompiledRulebase`, which the numba kernel (``_kernel.py``) evaluates.

Membership functions are scikit-fuzzy's ``trimf`` and ``trapmf``. As in
scikit-fuzzy they are *sampled* on each universe and read back by linear
interpolation (``np.interp``); every breakpoint is added to the samples, so the
interpolated function is the declared piecewise-linear one.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..checks import MAX_TEXT_BYTES, parse_guard, read_input_bytes
from ..errors import InputError

#: The operators this system implements (and the only ones a rule base may name).
OPERATORS = {
    "and": "min",
    "or": "max",
    "implication": "min",
    "aggregation": "max",
    "defuzzify": "centroid",
}

#: Membership function types and their parameter counts; the code is the kernel's.
MF_PARAM_COUNT = {"trimf": 3, "trapmf": 4}
MF_CODE = {"trimf": 0, "trapmf": 1}

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_CLAUSE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\s+is\s+(not\s+)?([A-Za-z_][A-Za-z0-9_]*)$", re.I)
_AND = re.compile(r"\s+AND\s+", re.I)


@dataclass(frozen=True)
class TermDecl:
    """One linguistic term: ``name``, membership function type ``mf`` and ``params``."""

    name: str
    mf: str
    params: tuple[float, ...]


@dataclass(frozen=True)
class VariableDecl:
    """An input or output variable: universe ``[lo, hi]`` sampled at ``samples`` points."""

    name: str
    purpose: str
    universe: tuple[float, float]
    samples: int
    terms: tuple[TermDecl, ...]

    def term_index(self, name: str) -> int:
        """Position of term ``name`` in :attr:`terms` (``ValueError`` if absent)."""
        for k, term in enumerate(self.terms):
            if term.name == name:
                return k
        raise ValueError(name)


@dataclass(frozen=True)
class RuleDecl:
    """A rule: ``IF`` all ``antecedent`` clauses ``THEN`` output is ``consequent``.

    ``antecedent`` holds ``(input name, term name, negated)`` triples, joined by AND.
    """

    name: str
    antecedent: tuple[tuple[str, str, bool], ...]
    consequent: str
    purpose: str

    def text(self, output_name: str) -> str:
        """Human-readable form: ``IF F is near AND HE is NOT zero THEN TURN is left_big``."""
        clauses = [f"{v} is {'NOT ' if neg else ''}{t}" for v, t, neg in self.antecedent]
        return f"IF {' AND '.join(clauses)} THEN {output_name} is {self.consequent}"


@dataclass(frozen=True)
class Rulebase:
    """A validated declaration: where it came from, its raw text, variables and rules."""

    source: str
    text: str
    inputs: tuple[VariableDecl, ...]
    output: VariableDecl
    rules: tuple[RuleDecl, ...]


@dataclass(frozen=True, eq=False)
class CompiledRulebase:
    """The rule base as flat arrays, in kernel order.

    Terms are numbered input by input, in declaration order (``T`` terms in all);
    ``R`` rules, ``A`` = the longest antecedent, ``K`` output terms, ``N`` output
    samples.

    Attributes
    ----------
    grid : (G,) float64
        Every input universe's sample points, concatenated; input ``i`` owns
        ``grid[grid_start[i]:grid_start[i + 1]]`` (ascending, ends = universe bounds).
    grid_start : (n_inputs + 1,) int64
    term_input : (T,) int64
        Input index of each term.
    term_start : (n_inputs + 1,) int64
        Input ``i`` owns terms ``term_start[i]:term_start[i + 1]``.
    term_mf : (T,) int64
        Membership function code (:data:`MF_CODE`).
    term_params : (T, 4) float64
        Declared parameters (a trimf's fourth is NaN).
    term_table : (G,) float64
        Each term's membership sampled on its input's grid; term ``t`` owns
        ``term_table[table_start[t]:table_start[t] + n]`` with ``n`` its grid size.
    table_start : (T,) int64
    rule_terms : (R, A) int64
        Term indices of each antecedent clause (padded with -1).
    rule_negated : (R, A) bool
        NOT flags of the clauses.
    rule_size : (R,) int64
        Number of clauses of each rule.
    rule_consequent : (R,) int64
        Output term index of each rule.
    out_universe : (N,) float64
        Output universe samples (ascending, ends = universe bounds).
    out_mf : (K, N) float64
        Output terms sampled on ``out_universe``.
    out_slope : (K, N - 1) float64
        Their slopes between samples, as ``np.interp`` computes them.
    out_used : (K,) bool
        Whether some rule concludes that term (an unused term takes no part).
    """

    grid: np.ndarray
    grid_start: np.ndarray
    term_input: np.ndarray
    term_start: np.ndarray
    term_mf: np.ndarray
    term_params: np.ndarray
    term_table: np.ndarray
    table_start: np.ndarray
    rule_terms: np.ndarray
    rule_negated: np.ndarray
    rule_size: np.ndarray
    rule_consequent: np.ndarray
    out_universe: np.ndarray
    out_mf: np.ndarray
    out_slope: np.ndarray
    out_used: np.ndarray

    @property
    def n_terms(self) -> int:
        return int(self.term_input.size)

    @property
    def n_rules(self) -> int:
        return int(self.rule_size.size)

    @property
    def n_out(self) -> int:
        return int(self.out_universe.size)

    @property
    def merged_capacity(self) -> int:
        """Upper bound on the output samples plus level-crossing points (kernel scratch)."""
        k, n = self.out_mf.shape
        return n + k * (n - 1)


# ------------------------------------------------------------------ sampling


def sample_mf(x: np.ndarray, mf: str, params) -> np.ndarray:
    """Sample a membership function on ``x`` exactly as scikit-fuzzy 0.5.0 does.

    Parameters
    ----------
    x : (M,) ndarray of float64
        Ascending sample points.
    mf : {"trimf", "trapmf"}
    params : sequence of 3 or 4 floats
        ``[a, b, c]`` or ``[a, b, c, d]``, non-decreasing.

    Returns
    -------
    (M,) ndarray of float64
        Membership degrees in [0, 1]; the same bits as ``skfuzzy.trimf`` / ``trapmf``.
    """
    x = np.asarray(x, dtype=np.float64)
    p = np.asarray(params, dtype=np.float64)
    if mf == "trimf":
        return _trimf(x, p[0], p[1], p[2])
    if mf == "trapmf":
        a, b, c, d = p
        y = np.ones(x.size)
        left = x <= b
        y[left] = _trimf(x[left], a, b, b)
        right = x >= c
        y[right] = _trimf(x[right], c, c, d)
        y[x < a] = 0.0
        y[x > d] = 0.0
        return y
    raise ValueError(f"unknown membership function {mf!r}")


def _trimf(x, a, b, c):
    y = np.zeros(x.size)
    if a != b:
        idx = (a < x) & (x < b)
        y[idx] = (x[idx] - a) / float(b - a)
    if b != c:
        idx = (b < x) & (x < c)
        y[idx] = (c - x[idx]) / float(c - b)
    y[x == b] = 1.0
    return y


def universe_grid(var: VariableDecl) -> np.ndarray:
    """Sample points of a variable: ``samples`` evenly spaced points plus the breakpoints.

    An even point within 1e-9 of a step from a breakpoint is replaced by the
    breakpoint (so declared breakpoints on the even grid add no near-duplicates).

    Returns
    -------
    (M,) ndarray of float64
        Ascending, unique; first and last are the universe bounds.
    """
    lo, hi = var.universe
    even = np.linspace(lo, hi, var.samples)
    step = (hi - lo) / (var.samples - 1)
    breaks = np.unique([p for term in var.terms for p in term.params])
    for b in breaks:
        k = int(np.argmin(np.abs(even - b)))
        if abs(even[k] - b) <= 1e-9 * step:
            even[k] = b
    return np.union1d(even, breaks)


# ------------------------------------------------------------------ loading


def load_rulebase(path) -> Rulebase:
    """Read and validate a rule base TOML file.

    Raises
    ------
    InputError
        Naming the file, the field (e.g. ``rules[3] (R04)``) and the problem.
    """
    path = Path(path)
    try:
        raw = read_input_bytes(path, str(path), max_bytes=MAX_TEXT_BYTES)
    except InputError as exc:  # missing, a FIFO or a device (never opened), too big
        raise InputError(f"cannot read rule base: {exc.problem}", source=str(path)) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError("rule base is not UTF-8 text", source=str(path)) from None
    return parse_rulebase(text, source=str(path))


def parse_rulebase(text: str, source: str = "<string>") -> Rulebase:
    """Validate rule base TOML ``text``; ``source`` names it in errors."""
    try:
        with parse_guard(source, what="TOML"):
            data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", source=source) from None

    def fail(problem, field=None):
        raise InputError(problem, source=source, field=field)

    _check_keys(data, {"system", "inputs", "output", "rules"}, {"inputs", "output", "rules"}, fail)
    system = data.get("system", {})
    if not isinstance(system, dict):
        fail("must be a table", "system")
    for key, value in system.items():
        if key not in OPERATORS:
            fail(f"unknown key; allowed: {', '.join(OPERATORS)}", f"system.{key}")
        if value != OPERATORS[key]:
            fail(
                f"{value!r} is not supported; this system uses {OPERATORS[key]!r}", f"system.{key}"
            )

    if not isinstance(data["inputs"], list) or not data["inputs"]:
        fail("must be a non-empty array of tables ([[inputs]])", "inputs")
    inputs = tuple(_variable(v, f"inputs[{i}]", fail) for i, v in enumerate(data["inputs"]))
    output = _variable(data["output"], "output", fail)
    names = [v.name for v in inputs]
    for i, name in enumerate(names):
        if name in names[:i]:
            fail(f"input name {name!r} is declared twice", f"inputs[{i}].name")
        if name == output.name:
            fail(f"input name {name!r} is also the output's name", f"inputs[{i}].name")

    if not isinstance(data["rules"], list) or not data["rules"]:
        fail("must be a non-empty array of tables ([[rules]])", "rules")
    by_name = {v.name: v for v in inputs}
    rules = []
    for i, r in enumerate(data["rules"]):
        rule = _rule(r, i, by_name, output, fail)
        if any(rule.name == other.name for other in rules):
            fail(f"rule name {rule.name!r} is used twice", f"rules[{i}] ({rule.name})")
        rules.append(rule)
    return Rulebase(source=source, text=text, inputs=inputs, output=output, rules=tuple(rules))


def _check_keys(table, allowed, required, fail, where=None):
    if not isinstance(table, dict):
        fail("must be a table", where)
    prefix = f"{where}." if where else ""
    for key in table:
        if key not in allowed:
            fail(f"unknown key; allowed: {', '.join(sorted(allowed))}", prefix + key)
    for key in sorted(required):
        if key not in table:
            fail("missing", prefix + key)


def _number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _variable(v, where, fail) -> VariableDecl:
    _check_keys(
        v,
        {"name", "purpose", "universe", "samples", "terms"},
        {"name", "universe", "terms"},
        fail,
        where,
    )
    name = v["name"]
    if not isinstance(name, str) or not _NAME.match(name):
        fail(f"{name!r} is not a valid name (letters, digits, _)", f"{where}.name")
    where = f"{where} ({name})"
    purpose = v.get("purpose", "")
    if not isinstance(purpose, str):
        fail("must be a string", f"{where}.purpose")
    uni = v["universe"]
    if not (isinstance(uni, list) and len(uni) == 2 and all(_number(u) for u in uni)):
        fail("must be [lo, hi], two numbers", f"{where}.universe")
    lo, hi = float(uni[0]), float(uni[1])
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        fail(f"universe [{lo}, {hi}] must be finite with lo < hi", f"{where}.universe")
    samples = v.get("samples", 101)
    if not isinstance(samples, int) or isinstance(samples, bool) or not 2 <= samples <= 100_001:
        fail(f"{samples!r} must be an integer in [2, 100001]", f"{where}.samples")
    terms_raw = v["terms"]
    if not isinstance(terms_raw, list) or not terms_raw:
        fail("must be a non-empty array of terms", f"{where}.terms")
    terms = []
    for k, t in enumerate(terms_raw):
        tw = f"{where}.terms[{k}]"
        _check_keys(t, {"name", "mf", "params"}, {"name", "mf", "params"}, fail, tw)
        tname = t["name"]
        if not isinstance(tname, str) or not _NAME.match(tname):
            fail(f"{tname!r} is not a valid term name", f"{tw}.name")
        if tname.lower() in ("not", "and", "or", "is"):
            fail(f"{tname!r} is a reserved word", f"{tw}.name")
        if any(tname == other.name for other in terms):
            fail(f"term {tname!r} is declared twice", f"{tw}.name")
        tw = f"{where}.terms[{k}] ({tname})"
        mf = t["mf"]
        if mf not in MF_PARAM_COUNT:
            fail(
                f"membership function {mf!r} unknown; use one of {sorted(MF_PARAM_COUNT)}",
                f"{tw}.mf",
            )
        p = t["params"]
        n = MF_PARAM_COUNT[mf]
        if not (isinstance(p, list) and len(p) == n and all(_number(x) for x in p)):
            fail(f"{mf} needs {n} numbers, got {p!r}", f"{tw}.params")
        p = tuple(float(x) for x in p)
        _check_params(mf, p, lo, hi, tw, fail)
        terms.append(TermDecl(tname, mf, p))
    return VariableDecl(name, purpose, (lo, hi), samples, tuple(terms))


def _check_params(mf, p, lo, hi, where, fail):
    field = f"{where}.params"
    if not all(math.isfinite(x) for x in p):
        fail(f"{list(p)} must be finite", field)
    if any(b < a for a, b in zip(p, p[1:])):
        fail(f"{list(p)} must be non-decreasing", field)
    if p[0] < lo or p[-1] > hi:
        fail(f"{list(p)} reaches outside the universe [{lo}, {hi}]", field)
    if p[0] == p[-1]:
        fail(f"{list(p)} has zero width", field)
    # A vertical edge is allowed only as a shoulder at a universe end: sampled and
    # interpolated, an inner vertical edge would become a ramp over one sample.
    if p[0] == p[1] and p[0] != lo:
        fail(f"{list(p)}: vertical left edge at {p[0]} is not the universe end {lo}", field)
    if p[-2] == p[-1] and p[-1] != hi:
        fail(f"{list(p)}: vertical right edge at {p[-1]} is not the universe end {hi}", field)


def _rule(r, i, inputs, output, fail) -> RuleDecl:
    where = f"rules[{i}]"
    if isinstance(r, dict) and isinstance(r.get("name"), str):
        where = f"rules[{i}] ({r['name']})"
    _check_keys(
        r, {"name", "if", "then", "purpose"}, {"name", "if", "then", "purpose"}, fail, where
    )
    name = r["name"]
    if not isinstance(name, str) or not _NAME.match(name):
        fail(f"rule name {name!r} is not a valid name", where)
    purpose = r["purpose"]
    if not isinstance(purpose, str) or not purpose.strip():
        fail("every rule needs a one-line purpose", f"{where}.purpose")
    cond = r["if"]
    if not isinstance(cond, str) or not cond.strip():
        fail("must be a string like 'F is near AND HE is NOT zero'", f"{where}.if")
    if re.search(r"\bOR\b", cond, re.I):
        fail(
            "OR is not supported: antecedents are conjunctions; write one rule per case",
            f"{where}.if",
        )
    clauses = []
    for part in _AND.split(cond.strip()):
        m = _CLAUSE.match(part.strip())
        if not m:
            fail(
                f"cannot read clause {part!r}; write 'INPUT is term' or 'INPUT is NOT term'",
                f"{where}.if",
            )
        var, neg, term = m.group(1), m.group(2) is not None, m.group(3)
        if var not in inputs:
            fail(f"unknown input {var!r}; inputs are {', '.join(inputs)}", f"{where}.if")
        known = [t.name for t in inputs[var].terms]
        if term not in known:
            fail(
                f"unknown term {term!r} of input {var}; its terms are {', '.join(known)}",
                f"{where}.if",
            )
        if any(c[0] == var and c[1] == term for c in clauses):
            fail(f"clause on {var} is {term} appears twice", f"{where}.if")
        clauses.append((var, term, neg))
    then = r["then"]
    known = [t.name for t in output.terms]
    if not isinstance(then, str) or then not in known:
        fail(
            f"unknown output term {then!r}; {output.name} terms are {', '.join(known)}",
            f"{where}.then",
        )
    return RuleDecl(name, tuple(clauses), then, purpose.strip())


# ------------------------------------------------------------------ compiling


def compile_rulebase(rb: Rulebase) -> CompiledRulebase:
    """Flatten a validated :class:`Rulebase` into the kernel's arrays."""
    grids = [universe_grid(v) for v in rb.inputs]
    grid_start = np.zeros(len(grids) + 1, dtype=np.int64)
    grid_start[1:] = np.cumsum([g.size for g in grids])
    term_input, term_mf, params, tables, table_start = [], [], [], [], []
    term_start = [0]
    index = {}
    offset = 0
    for i, (var, g) in enumerate(zip(rb.inputs, grids)):
        for term in var.terms:
            index[(var.name, term.name)] = len(term_input)
            term_input.append(i)
            term_mf.append(MF_CODE[term.mf])
            params.append(list(term.params) + [math.nan] * (4 - len(term.params)))
            tables.append(sample_mf(g, term.mf, term.params))
            table_start.append(offset)
            offset += g.size
        term_start.append(len(term_input))

    n_rules = len(rb.rules)
    width = max(len(r.antecedent) for r in rb.rules)
    rule_terms = np.full((n_rules, width), -1, dtype=np.int64)
    rule_negated = np.zeros((n_rules, width), dtype=np.bool_)
    rule_size = np.zeros(n_rules, dtype=np.int64)
    rule_consequent = np.zeros(n_rules, dtype=np.int64)
    for r, rule in enumerate(rb.rules):
        rule_size[r] = len(rule.antecedent)
        for c, (var, term, neg) in enumerate(rule.antecedent):
            rule_terms[r, c] = index[(var, term)]
            rule_negated[r, c] = neg
        rule_consequent[r] = rb.output.term_index(rule.consequent)

    out_x = universe_grid(rb.output)
    out_mf = np.stack([sample_mf(out_x, t.mf, t.params) for t in rb.output.terms])
    out_slope = (out_mf[:, 1:] - out_mf[:, :-1]) / (out_x[1:] - out_x[:-1])
    out_used = np.zeros(len(rb.output.terms), dtype=np.bool_)
    out_used[rule_consequent] = True

    return CompiledRulebase(
        grid=np.concatenate(grids),
        grid_start=grid_start,
        term_input=np.asarray(term_input, dtype=np.int64),
        term_start=np.asarray(term_start, dtype=np.int64),
        term_mf=np.asarray(term_mf, dtype=np.int64),
        term_params=np.asarray(params, dtype=np.float64).reshape(-1, 4),
        term_table=np.concatenate(tables),
        table_start=np.asarray(table_start, dtype=np.int64),
        rule_terms=rule_terms,
        rule_negated=rule_negated,
        rule_size=rule_size,
        rule_consequent=rule_consequent,
        out_universe=out_x,
        out_mf=np.ascontiguousarray(out_mf),
        out_slope=np.ascontiguousarray(out_slope),
        out_used=out_used,
    )
