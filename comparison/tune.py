"""``fuzzygk tune``: the rule base's membership functions tuned against the robustness
benchmark's score, with Optuna's TPE sampler.

**What is tuned.** The breakpoints of the input terms, as *knots*
(:func:`knots`): every distinct breakpoint value of an input strictly inside its universe
is one knot, shared by every term that uses it (``F``'s 2.5 is where ``near`` ends,
``medium`` peaks and ``far`` begins), so the terms keep their layout; the universe ends
stay, and with them the shoulders. A knot moves within ``fraction`` of the universe's
width of its declared value; an input's knots are kept in their declared order, at least
:data:`MIN_GAP` of the width apart, so every term stays sorted, inside the universe and
of nonzero width. Two inputs that mirror each other (``LFN`` and ``RFN``, ``LFE`` and
``RFE``: the names swap L and R and the declarations are equal) share their knots, and an
input whose breakpoints are symmetric about the middle of a symmetric universe (``HE``,
``PT``) keeps them symmetric: the controller stays mirror-symmetric, as the rules are.
Knot values are rounded to :data:`DECIMALS` decimals before a trial is scored, so the
file written is exactly the rule base that was scored. Rule weights are not tuned: the
rule base format has none.

**The score** is :func:`fuzzygk.comparison.robust_report.score` of the training cases planned with
the trial's rule base (lower is better; failures dominate). The study starts with the
given rule base as its first trial, so the best is never worse than it on the training
cases; :class:`TuneResult` gives both on the validation cases too.

**The file** (:func:`rewrite_params`) is the input rule base's text with only the
``params`` of the changed terms rewritten in place: comments, purposes, rules and layout
stay as they were, and the result is checked to parse to the same rule base but for those
parameters.

**Resuming.** With an RDB ``storage`` (``sqlite:///study.db``) and a ``study_name``, a run
continues the study it finds there, adding ``trials`` more; the sampler is seeded with
``seed`` plus the trials already in the study, so a resumed run does not repeat its first
samples. A study tuned from another rule base or other knots is refused.
"""

from __future__ import annotations

import hashlib
import math
import re
from collections.abc import Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from fuzzygk.errors import InputError
from fuzzygk.fuzzy import FuzzySystem
from fuzzygk.fuzzy.rulebase import Rulebase, parse_rulebase

#: Knots move within this share of their universe's width (default of ``fraction``).
FRACTION = 0.15
#: Least distance between two knots of an input, as a share of its universe's width.
MIN_GAP = 0.01
#: Decimals of a tuned knot.
DECIMALS = 4
#: Tolerance of the symmetry tests, in universe units.
_SYMMETRY = 1e-9


@dataclass(frozen=True)
class Knot:
    """One tuned breakpoint value.

    Attributes
    ----------
    name : str
        The Optuna parameter, e.g. ``F@2.5``, ``LFN+RFN@1``, ``HE@+-1.8``.
    inputs : tuple of str
        The inputs that share it.
    value : float
        Its declared value (for a symmetric input: the one above the middle).
    low, high : float
        Its search range.
    mirrored : bool
        Its mirror image about the universe's middle moves with it.
    """

    name: str
    inputs: tuple[str, ...]
    value: float
    low: float
    high: float
    mirrored: bool


def _mirror_name(name: str, names: Sequence[str]) -> str | None:
    """The input whose name swaps one L for R (or R for L) in ``name``, if declared."""
    for i, c in enumerate(name):
        if c in "LR":
            other = name[:i] + ("R" if c == "L" else "L") + name[i + 1 :]
            if other in names:
                return other
    return None


def _groups(rb: Rulebase, variables: Sequence[str] | None) -> list[tuple[str, ...]]:
    """The tuned inputs, mirrored pairs together, in declaration order."""
    by_name = {v.name: v for v in rb.inputs}
    wanted = list(by_name) if variables is None else list(variables)
    unknown = [n for n in wanted if n not in by_name]
    if unknown:
        raise InputError(
            f"no input {', '.join(unknown)}; the inputs are {', '.join(by_name)}",
            source=rb.source,
            field="variables",
        )
    groups, seen = [], set()
    for name in wanted:
        if name in seen:
            continue
        other = _mirror_name(name, wanted)
        same = other is not None and (by_name[other].terms, by_name[other].universe) == (
            by_name[name].terms,
            by_name[name].universe,
        )
        group = (name, other) if same else (name,)
        seen.update(group)
        groups.append(group)
    return groups


def _breakpoints(var) -> list[float]:
    return sorted({float(p) for t in var.terms for p in t.params})


def _symmetric(var) -> bool:
    lo, hi = var.universe
    mid = 0.5 * (lo + hi)
    pts = _breakpoints(var)
    return all(any(abs((2 * mid - p) - q) <= _SYMMETRY for q in pts) for p in pts)


def knots(
    rb: Rulebase, fraction: float = FRACTION, variables: Sequence[str] | None = None
) -> list[Knot]:
    """The knots of the inputs ``variables`` (default: every input), see the module notes."""
    if not 0.0 < fraction <= 1.0:
        raise InputError(f"fraction {fraction} must be in (0, 1]", field="fraction")
    by_name = {v.name: v for v in rb.inputs}
    out = []
    for group in _groups(rb, variables):
        var = by_name[group[0]]
        lo, hi = var.universe
        width, mid = hi - lo, 0.5 * (lo + hi)
        sym = _symmetric(var)
        floor = mid if sym else lo
        for p in _breakpoints(var):
            if p <= floor + _SYMMETRY or p >= hi - _SYMMETRY:
                continue
            gap = MIN_GAP * width
            low = max(p - fraction * width, floor + gap)
            high = min(p + fraction * width, hi - gap)
            label = f"{'+'.join(group)}@{'+-' if sym else ''}{p:g}"
            out.append(Knot(label, group, p, low, high, sym))
    return out


def _ordered(values: list[float], lo: float, hi: float, gap: float) -> list[float]:
    """``values`` sorted, at least ``gap`` apart and from ``lo`` and ``hi``, rounded."""
    v = sorted(values)
    for i in range(len(v)):
        v[i] = max(v[i], (v[i - 1] if i else lo) + gap)
    for i in reversed(range(len(v))):
        v[i] = min(v[i], (v[i + 1] if i + 1 < len(v) else hi) - gap)
    return [round(x, DECIMALS) for x in v]


def knot_map(rb: Rulebase, found: Sequence[Knot], values: dict[str, float]) -> dict:
    """{input: {declared breakpoint: new value}} for knot ``values`` (by knot name); the
    knots of an input keep their declared order (see the module notes)."""
    by_name = {v.name: v for v in rb.inputs}
    out: dict[str, dict[float, float]] = {}
    for group in dict.fromkeys(k.inputs for k in found):
        mine = [k for k in found if k.inputs == group]
        var = by_name[group[0]]
        lo, hi = var.universe
        mid = 0.5 * (lo + hi)
        floor = mid if mine[0].mirrored else lo
        gap = MIN_GAP * (hi - lo)
        new = _ordered([float(values[k.name]) for k in mine], floor, hi, gap)
        mapping = {}
        for k, v in zip(sorted(mine, key=lambda k: k.value), new):
            mapping[k.value] = v
            if k.mirrored:
                mapping[2 * mid - k.value] = round(2 * mid - v, DECIMALS)
        for name in group:
            out[name] = mapping
    return out


def tuned_params(rb: Rulebase, found: Sequence[Knot], values: dict[str, float]) -> dict:
    """{(input, term): params} of every term whose breakpoints the knot ``values`` move."""
    moved = knot_map(rb, found, values)
    out = {}
    for var in rb.inputs:
        mapping = moved.get(var.name)
        if not mapping:
            continue
        for term in var.terms:
            new = tuple(_moved(p, mapping) for p in term.params)
            if new != term.params:
                out[(var.name, term.name)] = new
    return out


def _moved(p: float, mapping: dict[float, float]) -> float:
    for old, new in mapping.items():
        if abs(p - old) <= _SYMMETRY:
            return new
    return p


_TABLE = re.compile(r"^\s*\[\[?\s*([A-Za-z_]+)\s*\]\]?\s*(#.*)?$")
_VAR_NAME = re.compile(r'^\s*name\s*=\s*"([^"]+)"')
_TERM = re.compile(r'\{\s*name\s*=\s*"([^"]+)"[^}]*?params\s*=\s*\[([^\]]*)\]')


def _format(x: float) -> str:
    return repr(float(x))


def rewrite_params(text: str, params: dict, source: str = "<string>") -> str:
    """Rule base ``text`` with the ``params`` of the given (input or output, term) pairs
    rewritten in place (see the module notes).

    Raises
    ------
    InputError
        A term to change is not declared on one line (``{ name = ..., params = [...] }``),
        or the result does not parse to the same rule base but for those parameters.
    """
    todo = dict(params)
    lines, var = text.splitlines(keepends=True), None
    for i, line in enumerate(lines):
        if _TABLE.match(line):
            var = None
            continue
        m = _VAR_NAME.match(line)
        if m:
            var = m.group(1)
            continue
        m = _TERM.search(line)
        if m and var is not None and (var, m.group(1)) in todo:
            new = ", ".join(_format(x) for x in todo.pop((var, m.group(1))))
            lines[i] = line[: m.start(2)] + new + line[m.end(2) :]
    if todo:
        (v, t), _ = next(iter(todo.items()))
        raise InputError(f"cannot rewrite term {t} of {v}: not declared on one line", source=source)
    out = "".join(lines)
    _check_rewrite(text, out, params, source)
    return out


def _check_rewrite(old: str, new: str, params: dict, source: str) -> None:
    """The rewritten text parses to the old rule base with ``params`` in place."""
    a, b = parse_rulebase(old, source), parse_rulebase(new, source)

    def swapped(var):
        terms = tuple(
            replace(t, params=tuple(params.get((var.name, t.name), t.params))) for t in var.terms
        )
        return replace(var, terms=terms)

    want = (tuple(swapped(v) for v in a.inputs), swapped(a.output), a.rules)
    if (b.inputs, b.output, b.rules) != want:
        raise InputError("the rewritten rule base differs beyond the params", source=source)


def rulebase_text(fis: FuzzySystem, found: Sequence[Knot], values: dict[str, float]) -> str:
    """The rule base file of knot ``values``: ``fis``'s text with the moved params."""
    rb = fis.rulebase
    return rewrite_params(fis.toml_text, tuned_params(rb, found, values), rb.source)


def _digest(fis: FuzzySystem, found: Sequence[Knot]) -> str:
    rb = fis.rulebase  # the declaration, not the text: comments may change
    h = hashlib.sha256(repr((rb.inputs, rb.output, rb.rules)).encode("utf-8"))
    h.update(repr([(k.name, k.low, k.high) for k in found]).encode("utf-8"))
    return h.hexdigest()


def _finite(x) -> float:
    return float(x) if x is not None and math.isfinite(x) else math.nan


# -- the study ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class TuneResult:
    """What :func:`tune` found.

    Attributes
    ----------
    study_name : str
    trials : int
        Complete trials in the study after this run.
    added : int
        Trials this run added.
    best_trial : int
        Number of the best trial (0: the input rule base).
    train_score, baseline_train : float
        Score of the best and of the input rule base on the training cases.
    validation_score, baseline_validation : float
        The same on the validation cases (nan when there are none).
    values : dict
        The best knot values by knot name.
    text : str
        The best rule base's TOML.
    path : Path or None
        Where it was written.
    trial_seconds : float
        Median wall time of the trials this run added (nan when none).
    """

    study_name: str
    trials: int
    added: int
    best_trial: int
    train_score: float
    baseline_train: float
    validation_score: float
    baseline_validation: float
    values: dict
    text: str
    path: Path | None
    trial_seconds: float = math.nan


def evaluate(fis: FuzzySystem, cases, weights=None, client=None) -> float:
    """The robustness score of ``fis`` on ``cases`` (nan for no cases); with a
    ``distributed.Client``, the cases are planned in parallel on its cluster
    (:func:`fuzzygk.comparison.sweep.robust_tasks`), to the same rows."""
    from .robust_report import score
    from .robustness import ROW_COLUMNS, row_schema, run_cases

    if not cases:
        return math.nan
    if client is None:
        return score(run_cases(cases, fuzzy=fis, warm_up=False), weights)
    from .sweep import robust_tasks, sweep

    res = sweep(robust_tasks(cases, fis), row_schema(), client=client)
    return score(res.rows.select(ROW_COLUMNS), weights)


def sqlite_file(storage) -> Path | None:
    """The database file of a ``sqlite:///FILE`` storage URL (None for another storage, an
    in-memory one or a storage object)."""
    if not isinstance(storage, str) or not storage:
        return None
    try:
        from sqlalchemy.engine import make_url

        url = make_url(storage)
    except Exception:  # not a URL: Optuna names the problem when it opens it
        return None
    db = url.database
    if not url.drivername.startswith("sqlite") or not db or db == ":memory:":
        return None
    return Path(db)


def _check_out(out, rule_base, storage, cases) -> None:
    """``out`` is none of the files the run reads (the rule base, the sqlite study, each
    case's scenario and map), links followed: see
    :func:`fuzzygk.recorders.outputs.check_outputs`."""
    from fuzzygk.fuzzy.system import default_rulebase_path
    from fuzzygk.recorders.outputs import check_outputs

    inputs = {
        "the rule base": rule_base or default_rulebase_path(),
        "the Optuna study of storage": sqlite_file(storage),
    }
    for case in cases:
        scn = case.scenario
        inputs[f"the scenario {scn.source}"] = scn.source
        inputs[f"the map {scn.map.source}"] = scn.map.source
    check_outputs({"out": out}, inputs)


@contextmanager
def _storage(storage):
    """The Optuna storage of one run: for a URL one RDB storage (one engine) that every call
    of the run shares and whose sqlite connections are closed when the run ends; None (in
    memory) or a storage object the caller made (and closes) as they are."""
    if not isinstance(storage, str):
        yield storage
        return
    import optuna

    rdb = optuna.storages.RDBStorage(storage)
    try:
        yield rdb
    finally:
        rdb.remove_session()
        rdb.engine.dispose()


def _study(storage, study_name: str, seed: int, digest: str):
    import optuna

    existing = 0
    if storage is not None:
        names = [s.study_name for s in optuna.study.get_all_study_summaries(storage)]
        if study_name in names:
            existing = len(optuna.load_study(study_name=study_name, storage=storage).trials)
    sampler = optuna.samplers.TPESampler(seed=int(seed) + existing)
    study = optuna.create_study(
        storage=storage,
        study_name=study_name,
        sampler=sampler,
        direction="minimize",
        load_if_exists=True,
    )
    known = study.user_attrs.get("rule_base_digest")
    if known is None:
        study.set_user_attr("rule_base_digest", digest)
    elif known != digest:
        raise InputError(
            f"study {study_name!r} was tuned from another rule base or other knots",
            source=str(getattr(storage, "url", storage)),
            field="study_name",
        )
    return study


def tune(
    train: Sequence,
    validation: Sequence = (),
    *,
    rule_base: str | Path | None = None,
    trials: int = 20,
    seed: int = 0,
    storage: str | None = None,
    study_name: str = "fuzzygk-tune",
    out: str | Path | None = None,
    fraction: float = FRACTION,
    variables: Sequence[str] | None = None,
    weights=None,
    progress: bool = False,
    client=None,
) -> TuneResult:
    """Tune the membership functions of ``rule_base`` on the ``train`` cases.

    Parameters
    ----------
    train, validation : sequence of fuzzygk.comparison.robustness.Case
        Scored by :func:`evaluate` (:func:`fuzzygk.comparison.robustness.movingai_cases` with
        ``split="train"`` / ``"validation"``, or
        :func:`~fuzzygk.comparison.robustness.shipped_cases`).
    rule_base : path, optional
        The rule base to start from (default: the packaged one).
    trials : int
        Trials this run adds (>= 1).
    seed : int
        Seeds TPE (plus the trials already in the study).
    storage : str, optional
        Optuna RDB URL, e.g. ``sqlite:///study.db`` (default: in memory, not resumable).
    study_name : str
    out : path, optional
        Where to write the best rule base (atomically).
    fraction : float
        How far a knot may move, as a share of its universe's width.
    variables : sequence of str, optional
        The inputs to tune (default: all).
    weights : fuzzygk.comparison.robust_report.ScoreWeights, optional
    progress : bool
        A tqdm progress bar on stderr.
    client : distributed.Client, optional
        Plan each trial's cases in parallel on this Dask cluster (the same scores).

    Returns
    -------
    TuneResult
    """
    from fuzzygk.checks import check_count

    trials = check_count(trials, "trials")
    if not train:
        raise InputError("no training cases", field="train")
    if out is not None:
        _check_out(out, rule_base, storage, [*train, *validation])
    base = FuzzySystem.from_toml(rule_base)
    found = knots(base.rulebase, fraction, variables)

    def objective(trial):
        values = {k.name: trial.suggest_float(k.name, k.low, k.high) for k in found}
        text = rulebase_text(base, found, values)
        fis = FuzzySystem.from_text(text, source=f"trial {trial.number}")
        return evaluate(fis, train, weights, client)

    with _storage(storage) as opened:
        study = _study(opened, study_name, seed, _digest(base, found))
        before = len(study.trials)
        if not study.trials:
            study.enqueue_trial({k.name: k.value for k in found}, user_attrs={"baseline": True})
        _optimize(study, objective, trials, progress)
        added = len(study.trials) - before
        return _result(study, base, found, validation, weights, out, added, client)


def _optimize(study, objective, trials: int, progress: bool) -> None:
    import sys

    if not progress:
        study.optimize(objective, n_trials=trials)
        return
    from tqdm import tqdm

    with tqdm(total=trials, file=sys.stderr, unit="trial", desc="tune") as bar:

        def step(study, trial):
            bar.set_postfix_str(f"best {study.best_value:.3f}", refresh=False)
            bar.update(1)

        study.optimize(objective, n_trials=trials, callbacks=[step])


def _result(study, base, found, validation, weights, out, added, client=None) -> TuneResult:
    import optuna

    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    spent = [(t.datetime_complete - t.datetime_start).total_seconds() for t in done[-added:]]
    best = study.best_trial
    first = next((t for t in done if t.user_attrs.get("baseline")), done[0])
    values = {k.name: best.params[k.name] for k in found}
    text = rulebase_text(base, found, values)
    best_fis = FuzzySystem.from_text(text, source="best trial")
    path = None
    if out is not None:
        from fuzzygk.recorders.outputs import write_text

        path = write_text(out, text, option="--out")
    return TuneResult(
        study_name=study.study_name,
        trials=len(done),
        added=added,
        best_trial=best.number,
        train_score=float(best.value),
        baseline_train=_finite(first.value),
        validation_score=evaluate(best_fis, validation, weights, client),
        baseline_validation=evaluate(base, validation, weights, client),
        values=values,
        text=text,
        path=path,
        trial_seconds=float(np.median(spent)) if added and spent else math.nan,
    )


__all__ = [
    "FRACTION",
    "Knot",
    "TuneResult",
    "evaluate",
    "knot_map",
    "knots",
    "rewrite_params",
    "rulebase_text",
    "tune",
    "tuned_params",
]
