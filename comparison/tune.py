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
continues the study it finds there, adding ``trials`` more; trial ``n`` samples with TPE
seeded with ``seed + n``, so a resumed run does not repeat its first samples and two runs
on one server database never draw the same. The study keeps the definition of its
objective (the training cases: maps, entries, starts, goals, robots; the score's weights)
and the digest of its rule base and knots: a run whose objective or rule base differs is
refused, naming what differs, as it would mix two objectives in one study.

**One run per sqlite study.** A ``sqlite:///FILE`` study is locked for the run
(``FILE.lock``, an ``flock`` the kernel releases when the process ends, even killed): a
second run on it is refused at once. Holding the lock, a trial left RUNNING is one whose
run died (killed): it is marked FAIL before the first trial, and counted in
:attr:`TuneResult.stale`. Other RDB storages run with Optuna's heartbeat
(:data:`HEARTBEAT` s), and a RUNNING trial whose heartbeat stopped :data:`GRACE` s ago is
marked FAIL (:func:`optuna.storages.fail_stale_trials`). The input rule base is enqueued as a
trial unless the study already holds it complete, waiting or running.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import math
import re
from collections.abc import Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from fuzzygk.errors import InputError, OutputError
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
#: Most trials one run adds (a trial plans every training case: a million is days of work).
MAX_TRIALS = 1_000_000
#: Seeds are integers in [0, SEEDS) (numpy's RandomState, under TPE, takes no more).
SEEDS = 2**32
#: Seconds between a trial's heartbeats on an RDB storage other than sqlite, and the
#: silence after which another run marks it failed.
HEARTBEAT, GRACE = 60, 180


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
    if not wanted:
        raise InputError(
            "no inputs to tune (variables is empty; None tunes every input)",
            source=rb.source,
            field="variables",
        )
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
    stale : int
        Trials left RUNNING by a run that died, marked FAIL before this run's first trial.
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
    stale: int = 0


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
    except Exception:  # not a URL: check_storage names the problem
        return None
    db = url.database
    if not url.drivername.startswith("sqlite") or not db or db == ":memory:":
        return None
    return Path(db)


def shown(storage) -> str:
    """A storage (URL) for messages, its password hidden."""
    url = getattr(storage, "url", storage)
    try:
        from sqlalchemy.engine import make_url

        return make_url(url).render_as_string(hide_password=True)
    except Exception:  # not a URL: shown as given
        return str(url)


#: The first bytes of every sqlite database file.
_SQLITE_MAGIC = b"SQLite format 3\x00"
#: A table every Optuna RDB study database has.
_OPTUNA_TABLE = "studies"


def check_storage(storage, option: str = "--storage") -> None:
    """Check an Optuna storage URL before any case is built or trial run: it parses, its
    database and driver are known and installed, and a ``sqlite:///FILE`` is an Optuna study
    (or new, or empty) whose folder exists (it is not made for it) and can be written.

    Raises
    ------
    InputError
        Not a URL (a plain path: the message gives the ``sqlite:///`` URL), an unknown
        database, a driver not installed, a file that is no Optuna study (exit 2).
    OutputError
        The sqlite file's folder is missing or a file, the file is a folder, immutable or
        append-only, or cannot be created there (exit 3).
    """
    if storage is None or not isinstance(storage, str):
        return
    if not storage.strip():
        raise InputError(
            "the storage URL is empty; give one such as sqlite:///study.db", field=option
        )
    from sqlalchemy import exc as sa
    from sqlalchemy.engine import make_url

    try:
        url = make_url(storage)
    except sa.ArgumentError:
        hint = "" if "://" in storage else f"; for a file give sqlite:///{storage}"
        raise InputError(
            f"{storage!r} is not a database URL such as sqlite:///study.db{hint}", field=option
        ) from None
    try:
        dialect = url.get_dialect()
    except sa.NoSuchModuleError:
        raise InputError(
            f"{shown(storage)}: no database {url.drivername!r} is known; give sqlite:///FILE, "
            "postgresql://USER@HOST/DB or mysql://USER@HOST/DB",
            field=option,
        ) from None
    try:
        dialect.import_dbapi()
    except ImportError as exc:
        raise InputError(
            f"{shown(storage)}: the {url.drivername} driver needs the Python package "
            f"{exc.name or 'of its driver'}, which is not installed",
            field=option,
        ) from None
    db = sqlite_file(storage)
    if db is not None:
        _check_sqlite(db, option)


def _check_sqlite(db: Path, option: str) -> None:
    from fuzzygk.recorders.outputs import check_outputs, why

    folder = db.parent
    if not folder.exists():
        raise OutputError(
            db,
            f"its folder {folder} does not exist (a sqlite study's folder is not made for "
            "it: make it first)",
            option=option,
        )
    check_outputs({option: db})  # a folder, FIFO, device or immutable file; a folder not writable
    if not db.is_file() or db.stat().st_size == 0:
        return  # new, or empty: sqlite makes an empty database of it
    try:
        with db.open("rb") as f:
            head = f.read(len(_SQLITE_MAGIC))
    except OSError as exc:
        raise OutputError(db, why(exc), option=option) from None
    if head != _SQLITE_MAGIC:
        raise InputError(
            f"{db} is not a sqlite database (an Optuna study); choose another file",
            field=option,
        )
    import sqlite3

    try:
        try:
            tables = _sqlite_tables(db, "ro")
        except sqlite3.OperationalError:
            if not Path(f"{db}-journal").exists():
                raise
            # a hot journal (a run killed mid-write): a reader must roll it back first,
            # as Optuna's own connection would
            tables = _sqlite_tables(db, "rw")
    except sqlite3.Error as exc:
        raise InputError(f"{db} is not a readable sqlite database: {exc}", field=option) from None
    if tables and _OPTUNA_TABLE not in tables:
        named = ", ".join(tables[:4]) + (", ..." if len(tables) > 4 else "")
        raise InputError(
            f"{db} is a sqlite database of something else (tables {named}), not an Optuna "
            "study: Optuna would add its tables to it; choose another file",
            field=option,
        )


def _sqlite_tables(db: Path, mode: str) -> list[str]:
    """The table names of the sqlite file ``db``, opened in ``mode`` (``ro`` or ``rw``)."""
    import sqlite3

    con = sqlite3.connect(f"{db.resolve().as_uri()}?mode={mode}", uri=True)
    try:
        rows = con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")
        return sorted(r[0] for r in rows)
    finally:
        con.close()


def _check_out(out, rule_base, storage, cases) -> None:
    """``out`` and the sqlite study are none of the files the run reads (the rule base,
    each case's scenario and map), nor each other, links followed (see
    :func:`fuzzygk.recorders.outputs.check_outputs`), and ``out`` ends in ``.toml``."""
    from fuzzygk.fuzzy.system import default_rulebase_path
    from fuzzygk.recorders.outputs import check_outputs

    inputs = {"the rule base": rule_base or default_rulebase_path()}
    for case in cases:
        scn = case.scenario
        inputs[f"the scenario {scn.source}"] = scn.source
        inputs[f"the map {scn.map.source}"] = scn.map.source
    db = sqlite_file(storage)
    check_outputs({"--storage": db}, inputs)
    check_outputs({"--out": out}, inputs | {"the Optuna study of --storage": db})
    check_out_suffix(out)


def check_out_suffix(out, option: str = "--out") -> None:
    """The rule base is TOML: ``out`` ends in ``.toml`` (InputError, exit 2, otherwise)."""
    if out is not None and Path(out).suffix.lower() != ".toml":
        raise InputError(
            f"{out}: the rule base is written as TOML; give a file ending in .toml",
            field=option,
        )


def check_counts(trials, seed, names=("trials", "seed")) -> tuple[int, int]:
    """``trials`` in [1, :data:`MAX_TRIALS`] and ``seed`` in [0, :data:`SEEDS`) (InputError
    naming ``names``, exit 2, otherwise)."""
    from fuzzygk.checks import check_count

    trials, seed = check_count(trials, names[0]), check_count(seed, names[1], minimum=0)
    if trials > MAX_TRIALS:
        raise InputError(
            f"{names[0]} = {trials} is more than {MAX_TRIALS:,} (a trial plans every "
            "training case); add trials in later runs of the study",
            field=names[0],
        )
    if seed >= SEEDS:
        raise InputError(f"{names[1]} = {seed} must be below 2**32", field=names[1])
    return trials, seed


# -- what the study scores -----------------------------------------------------------------------
def objective_of(train: Sequence, weights=None) -> dict:
    """The definition of the objective the training cases and ``weights`` make, as kept in a
    study's user attrs: the case count, the maps (and scales), the robots, the weights and a
    digest of every case (map cells, entry, start, goal, heading, speed, robot)."""
    grids: dict[int, str] = {}
    h = hashlib.sha256()
    for case in train:
        scn = case.scenario
        if id(scn.map) not in grids:
            g = np.ascontiguousarray(scn.map.grid)
            grids[id(scn.map)] = hashlib.sha256(repr(g.shape).encode() + g.tobytes()).hexdigest()
        key = (case.suite, case.group, case.entry, case.scale, scn.start, scn.goal)
        key += (round(float(scn.start_heading), 12), float(scn.start_speed), scn.robot)
        h.update(repr((key, grids[id(scn.map)])).encode("utf-8"))
    maps = sorted({f"{c.group} (scale {c.scale})" for c in train})
    robots = sorted({repr(c.scenario.robot) for c in train})
    return {
        "cases": len(train),
        "maps": ", ".join(maps),
        "robots": hashlib.sha256("\n".join(robots).encode("utf-8")).hexdigest()[:16],
        "weights": repr(weights),
        "digest": h.hexdigest(),
    }


def _objective_differs(old: dict, new: dict) -> str | None:
    """What differs between two objective definitions, in words (None: nothing)."""
    if old.get("cases") != new["cases"]:
        return f"on {old.get('cases')} training cases; this run has {new['cases']}"
    if old.get("maps") != new["maps"]:
        return f"on the maps {old.get('maps')}; this run on {new['maps']}"
    if old.get("robots") != new["robots"]:
        return "with another robot than this run's"
    if old.get("weights") != new["weights"]:
        return f"with the score weights {old.get('weights')}; this run {new['weights']}"
    if old.get("digest") != new["digest"]:
        return (
            "on other training cases of the same maps (entries, starts, goals or headings: "
            "another --seed, or a changed map or scenario file)"
        )
    return None


# -- the storage and the study -------------------------------------------------------------------
def _lock_path(db: Path) -> Path:
    return db.with_name(db.name + ".lock")


#: The sqlite studies this process holds locked (resolved paths).
_HELD: set[Path] = set()


@contextmanager
def study_lock(storage):
    """Hold the lock of a ``sqlite:///FILE`` study for the block (see the module notes), or
    refuse at once: the command takes it before it builds its cases, :func:`tune` within it
    (a process that holds it takes it again freely); another storage is not locked.

    Raises
    ------
    OutputError
        Another process holds it (exit 3), naming its pid and the lock file.
    """
    db = sqlite_file(storage)
    key = None if db is None else db.resolve()
    if key is None or key in _HELD:
        yield
        return
    with _locked(db):
        _HELD.add(key)
        try:
            yield
        finally:
            _HELD.discard(key)


@contextmanager
def _locked(db: Path):
    import fcntl
    import os

    from fuzzygk.recorders.outputs import why

    lock = _lock_path(db)
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise OutputError(lock, why(exc, lock.parent), option="--storage") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            pid = os.read(fd, 32).decode("ascii", "replace").strip() or "?"
            os.close(fd)
            raise OutputError(
                db,
                f"another run (pid {pid}) is tuning a study in it (lock {lock}); wait for it "
                "to end, or give another --storage",
                option="--storage",
            ) from None
        try:
            if os.stat(lock).st_ino == os.fstat(fd).st_ino:
                break
        except FileNotFoundError:
            pass
        os.close(fd)  # the lock file was removed as this run opened it: lock the new one
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode("ascii"))
        yield
    finally:
        lock.unlink(missing_ok=True)
        os.close(fd)


@contextmanager
def _storage(storage):
    """The Optuna storage of one run and whether this run holds it alone: for a URL one RDB
    storage (one engine, Optuna's heartbeat on) that every call of the run shares and whose
    sqlite connections are closed when the run ends, a sqlite file locked for the run (see
    the module notes); None (in memory) or a storage object the caller made (and closes) as
    they are."""
    if not isinstance(storage, str):
        yield storage, storage is None
        return
    db = sqlite_file(storage)
    with contextlib.ExitStack() as stack:
        if db is not None:
            stack.enter_context(study_lock(storage))
        with _refused_by_database(storage):
            rdb = _rdb(storage, sqlite=_is_sqlite(storage))
        try:  # a sqlite file is locked; an in-memory one is this process's alone
            yield rdb, _is_sqlite(storage)
        finally:
            rdb.remove_session()
            rdb.engine.dispose()


def _is_sqlite(storage: str) -> bool:
    from sqlalchemy.engine import make_url

    return make_url(storage).drivername.startswith("sqlite")


def _rdb(storage: str, sqlite: bool):
    import warnings

    import optuna

    kwargs = {}
    if storage.startswith("postgresql"):  # libpq waits minutes for an unroutable host
        kwargs["engine_kwargs"] = {"connect_args": {"connect_timeout": 10}}
    if not sqlite:
        kwargs.update(heartbeat_interval=HEARTBEAT, grace_period=GRACE)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.storages.RDBStorage(storage, **kwargs)


@contextmanager
def _refused_by_database(storage):
    """A database that refuses the run (unreachable, read-only, not a database) is an
    OutputError naming it, in one line."""
    from sqlalchemy import exc as sa

    try:
        yield
    except sa.SQLAlchemyError as exc:
        text = str(getattr(exc, "orig", None) or exc).strip().splitlines()
        raise OutputError(
            shown(storage),
            f"the database refused: {text[0] if text else type(exc).__name__}",
            option="--storage",
        ) from None


def _sampler(seed: int):
    """TPE whose draws for trial ``n`` are seeded with ``seed + n`` (mod 2**32)."""
    import optuna

    class TrialSeeded(optuna.samplers.BaseSampler):
        def __init__(self):
            self._tpe = optuna.samplers.TPESampler(seed=seed % SEEDS)

        def before_trial(self, study, trial):
            self._tpe = optuna.samplers.TPESampler(seed=(seed + trial.number) % SEEDS)
            self._tpe.before_trial(study, trial)

        def infer_relative_search_space(self, study, trial):
            return self._tpe.infer_relative_search_space(study, trial)

        def sample_relative(self, study, trial, search_space):
            return self._tpe.sample_relative(study, trial, search_space)

        def sample_independent(self, study, trial, param_name, param_distribution):
            return self._tpe.sample_independent(study, trial, param_name, param_distribution)

        def after_trial(self, study, trial, state, values):
            self._tpe.after_trial(study, trial, state, values)

    return TrialSeeded()


def _study(storage, study_name: str, seed: int, digest: str, objective: dict):
    import optuna

    study = optuna.create_study(
        storage=storage,
        study_name=study_name,
        sampler=_sampler(seed),
        direction="minimize",
        load_if_exists=True,
    )
    where = shown(storage) if storage is not None else "memory"
    known = study.user_attrs.get("rule_base_digest")
    if known is None:
        study.set_user_attr("rule_base_digest", digest)
    elif known != digest:
        raise InputError(
            f"study {study_name!r} was tuned from another rule base or other knots",
            source=where,
            field="study_name",
        )
    kept = study.user_attrs.get("objective")
    if kept is None:
        study.set_user_attr("objective", objective)
    else:
        differs = _objective_differs(kept, objective)
        if differs is not None:
            raise InputError(
                f"study {study_name!r} was scored {differs}: resuming would mix two objectives "
                "in one study; start a new one with another --study-name (or --storage), "
                "or resume with the study's settings",
                source=where,
                field="study_name",
            )
    return study


def _fail_stale(study, storage, alone: bool) -> int:
    """Mark FAIL the trials left RUNNING by a run that died; their count. Holding the study
    alone (a locked sqlite file): every RUNNING trial; else those whose heartbeat stopped."""
    import warnings

    import optuna
    from optuna.trial import TrialState

    running = study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
    if not running or storage is None:
        return 0
    if not alone:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            optuna.storages.fail_stale_trials(study)
        left = {t.number for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))}
        return sum(t.number not in left for t in running)
    study_id = storage.get_study_id_from_name(study.study_name)
    failed = 0
    for t in running:
        trial_id = storage.get_trial_id_from_study_id_trial_number(study_id, t.number)
        try:
            failed += bool(storage.set_trial_state_values(trial_id, TrialState.FAIL))
        except optuna.exceptions.UpdateFinishedTrialError:
            pass  # it ended meanwhile
    return failed


def _enqueue_baseline(study, found) -> None:
    """The input rule base as the next trial, unless the study holds it complete, waiting or
    running (a baseline that failed, interrupted, is tried again)."""
    from optuna.trial import TrialState

    live = (TrialState.COMPLETE, TrialState.WAITING, TrialState.RUNNING)
    if not any(t.user_attrs.get("baseline") for t in study.get_trials(states=live)):
        study.enqueue_trial({k.name: k.value for k in found}, user_attrs={"baseline": True})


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
        Trials this run adds (1 to :data:`MAX_TRIALS`).
    seed : int
        Seeds TPE: trial ``n`` draws with ``seed + n`` (0 <= seed < 2**32).
    storage : str, optional
        Optuna RDB URL, e.g. ``sqlite:///study.db`` (default: in memory, not resumable);
        checked by :func:`check_storage`.
    study_name : str
    out : path, optional
        Where to write the best rule base (atomically), a ``.toml`` file.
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

    Raises
    ------
    InputError
        Bad counts, an output that is an input, a storage that is not one, a study of
        another rule base or objective (exit 2).
    OutputError
        ``out`` or the storage cannot be written, or another run holds the sqlite study
        (exit 3).
    """
    trials, seed = check_counts(trials, seed)
    if not str(study_name).strip():
        raise InputError(
            "the study name is empty; give one (--study-name NAME)", field="study_name"
        )
    if not train:
        raise InputError("no training cases", field="train")
    _check_out(out, rule_base, storage, [*train, *validation])
    check_storage(storage)
    base = FuzzySystem.from_toml(rule_base)
    found = knots(base.rulebase, fraction, variables)
    objective_def = objective_of(train, weights)

    def objective(trial):
        values = {k.name: trial.suggest_float(k.name, k.low, k.high) for k in found}
        text = rulebase_text(base, found, values)
        fis = FuzzySystem.from_text(text, source=f"trial {trial.number}")
        return evaluate(fis, train, weights, client)

    with _storage(storage) as (opened, alone):
        with _refused_by_database(storage):
            study = _study(opened, study_name, seed, _digest(base, found), objective_def)
            stale = _fail_stale(study, opened, alone)
            _enqueue_baseline(study, found)
        mine = _optimize(study, objective, trials, progress)
        return _result(study, base, found, validation, weights, out, mine, client, stale)


def _optimize(study, objective, trials: int, progress: bool) -> list:
    """Run ``trials`` trials; the numbers of those this run completed."""
    import sys

    import optuna

    mine: list[int] = []

    def count(study, trial):
        if trial.state == optuna.trial.TrialState.COMPLETE:
            mine.append(trial.number)

    with _quiet_interrupts():
        if not progress:
            study.optimize(objective, n_trials=trials, callbacks=[count])
            return mine
        from tqdm import tqdm

        with tqdm(total=trials, file=sys.stderr, unit="trial", desc="tune") as bar:

            def step(study, trial):
                count(study, trial)
                bar.set_postfix_str(f"best {study.best_value:.3f}", refresh=False)
                bar.update(1)

            study.optimize(objective, n_trials=trials, callbacks=[step])
    return mine


def _after_interrupt(exc: BaseException | None) -> bool:
    """True when ``exc`` is a KeyboardInterrupt or follows one (Ctrl-C inside a compiled
    kernel surfaces as another exception with the KeyboardInterrupt as its context)."""
    for _ in range(16):
        if exc is None:
            return False
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
    return False


class _NotInterrupted(logging.Filter):
    """Drops Optuna's log of a trial that failed because the run was interrupted (its
    traceback, then its value): the command says "interrupted" once."""

    _TRIAL = re.compile(r"Trial (\d+) failed with")

    def __init__(self):
        super().__init__()
        self.dropped: set[str] = set()

    def filter(self, record: logging.LogRecord) -> bool:
        m = self._TRIAL.match(record.getMessage())
        if m is None:
            return True
        exc = record.exc_info[1] if record.exc_info else None
        if _after_interrupt(exc):
            self.dropped.add(m.group(1))
            return False
        return m.group(1) not in self.dropped


@contextmanager
def _quiet_interrupts():
    """While the study runs, Optuna's trial log keeps quiet about an interrupted trial."""
    from optuna.study import _optimize as where  # the logger of the failed-trial message

    logger, quiet = logging.getLogger(where.__name__), _NotInterrupted()
    logger.addFilter(quiet)
    try:
        yield
    finally:
        logger.removeFilter(quiet)


def _result(study, base, found, validation, weights, out, mine, client=None, stale=0):
    import optuna

    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    ours = set(mine)
    spent = [
        (t.datetime_complete - t.datetime_start).total_seconds() for t in done if t.number in ours
    ]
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
        added=len(mine),
        best_trial=best.number,
        train_score=float(best.value),
        baseline_train=_finite(first.value),
        validation_score=evaluate(best_fis, validation, weights, client),
        baseline_validation=evaluate(base, validation, weights, client),
        values=values,
        text=text,
        path=path,
        trial_seconds=float(np.median(spent)) if spent else math.nan,
        stale=stale,
    )


__all__ = [
    "FRACTION",
    "MAX_TRIALS",
    "Knot",
    "TuneResult",
    "check_counts",
    "check_out_suffix",
    "check_storage",
    "evaluate",
    "knot_map",
    "knots",
    "objective_of",
    "rewrite_params",
    "rulebase_text",
    "study_lock",
    "tune",
    "tuned_params",
]
