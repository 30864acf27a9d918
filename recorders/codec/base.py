"""What every codec shares: the log's constants, the items a record is written as, the
encoding state, the rule base's names, and the :class:`Codec` base class."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, ClassVar, NamedTuple

from fuzzygk.records import SCHEMA_VERSION, PlanSummary, RunConfig

from .. import foxglove as fg
from . import fields as f

#: Nanoseconds of log time per step (step k is logged at k * STEP_NS).
STEP_NS = 100_000_000
#: Channel metadata key holding the schema version the channel was written with.
VERSION_KEY = "fuzzygk.schema_version"
#: MCAP metadata record holding the run configuration (values JSON-encoded).
CONFIG_METADATA = "fuzzygk.config"
#: MCAP metadata record saying whether the recording finished normally.
STATUS_METADATA = "fuzzygk.recording"
#: MCAP metadata record of the map's resolution and origin; only written when they are not
#: the defaults (1.0 and (0, 0)), which a file without it means.
MAP_METADATA = "fuzzygk.map"
#: Attachment names of RunConfig's texts (the scenario's is its file name).
RULE_BASE_ATTACHMENT = "rule_base.toml"
SCENARIO_ATTACHMENT = "scenario.txt"
#: Prefixes of the /planner/steps keys of StepRecord.inputs, .memberships, .strengths.
STEP_PREFIXES = ("in_", "mu_", "rule_")
#: foxglove.Log level numbers -> Event levels.
LEVEL_NAMES = {1: "debug", 2: "info", 3: "warning", 4: "error", 5: "error"}


# -- what a record is written as (tuples: a plan writes four messages a step) ----------------
class Message(NamedTuple):
    """One MCAP message: its topic, its JSON payload and its log (and publish) time."""

    topic: str
    payload: dict
    log_time: int


class Metadata(NamedTuple):
    """One MCAP metadata record."""

    name: str
    values: dict[str, str]


class Attachment(NamedTuple):
    """One MCAP attachment (log and create time 0: no clock in the log)."""

    name: str
    media_type: str
    data: bytes


def sanitize(name: Any) -> str:
    """A name made safe for a column key: letters, digits and ``_`` only."""
    return re.sub(r"[^0-9A-Za-z_]", "_", str(name))


@dataclass(frozen=True)
class RunLayout:
    """What the recorders read from a RunConfig: robot size and the rule base's names."""

    robot_size: tuple[float, float] = (1.0, 1.0)  #: (length, width)
    inputs: tuple[str, ...] = ()  #: input names, rule-base order
    terms: tuple[tuple[str, ...], ...] = ()  #: each input's term names
    rules: tuple[str, ...] = ()
    universe: tuple[float, float] | None = None  #: the output universe (lo, hi)

    @classmethod
    def of(cls, config: RunConfig | None) -> RunLayout:
        if config is None:
            return cls()
        robot, rb = config.robot or {}, config.rule_base or {}
        try:
            size = (float(robot.get("length", 1.0)), float(robot.get("width", 1.0)))
        except (AttributeError, TypeError, ValueError):
            size = (1.0, 1.0)
        try:
            inputs = tuple(str(i["name"]) for i in rb["inputs"])
            terms = tuple(tuple(str(t["name"]) for t in i["terms"]) for i in rb["inputs"])
            rules = tuple(str(r["name"]) for r in rb["rules"])
        except (KeyError, TypeError):
            inputs, terms, rules = (), (), ()
        try:
            lo, hi = rb["output"]["universe"]
            universe = (float(lo), float(hi))
        except (KeyError, TypeError, ValueError):
            universe = None
        return cls(size, inputs, terms, rules, universe)

    def step_keys(self, n_inputs: int, n_terms: int, n_rules: int):
        """Keys of a step's inputs, input terms and rules: ``in_<input>``,
        ``mu_<input>_<term>``, ``rule_<rule>`` (positional ``in_0`` ... for a group the
        rule base does not match), unique, in record order."""
        named = (
            [f"in_{sanitize(i)}" for i in self.inputs],
            [
                f"mu_{sanitize(i)}_{sanitize(t)}"
                for i, ts in zip(self.inputs, self.terms)
                for t in ts
            ],
            [f"rule_{sanitize(r)}" for r in self.rules],
        )
        seen: set[str] = set()
        out = []
        for keys, n, prefix in zip(named, (n_inputs, n_terms, n_rules), STEP_PREFIXES):
            if len(keys) != n:
                keys = [f"{prefix}{i}" for i in range(n)]
            out.append([_unique(k, seen) for k in keys])
        return tuple(out)


def _unique(key: str, seen: set[str]) -> str:
    base, n = key, 1
    while key in seen:
        n += 1
        key = f"{base}_{n}"
    seen.add(key)
    return key


@dataclass
class EncodeState:
    """What the MCAP encoding of one plan carries from record to record."""

    timings: bool = True  #: write wall-clock data (StageTiming, stage_seconds)
    step_ns: int = STEP_NS
    now: int = 0  #: log time of records that have no step of their own
    layout: RunLayout = field(default_factory=RunLayout)
    step_keys: tuple | None = None  #: set by the first step
    steps: int = 0
    summary: bool = False
    guide: tuple = ()  #: the guide sequence's (x, y) points, for /viz/target
    path: list = field(default_factory=list)  #: every step's (x, y), for /viz/path

    def at_step(self, step: int) -> int:
        """Log time of ``step``; the clock never goes back."""
        t = max(0, int(step)) * self.step_ns
        self.now = max(self.now, t)
        return t


def describe_error(exc: BaseException) -> str:
    """``"Type: message"`` (or ``"Type"``) of an exception that interrupted a recording."""
    return f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__


def summary_text(p: PlanSummary) -> str:
    """The log line of a plan's outcome."""
    outcome = "succeeded" if p.success else "failed"
    return f"plan {outcome}: {p.reason} (steps={p.steps}, path length={p.path_length:.3f})"


def error_message(exc: BaseException, state: EncodeState) -> Message:
    """The /events line of an exception that interrupted the recording."""
    text = f"recording interrupted by {describe_error(exc)}"
    return Message("/events", fg.log(state.now, "error", text, "fuzzygk.recorder"), state.now)


def channel_metadata() -> dict[str, str]:
    return {VERSION_KEY: str(SCHEMA_VERSION)}


def status_metadata(state: EncodeState, error: str) -> Metadata:
    """``fuzzygk.recording``: did the plan's summary arrive, and what interrupted it."""
    values = {
        "complete": "true" if (state.summary and not error) else "false",
        "summary": "true" if state.summary else "false",
        "error": error,
        "steps": str(state.steps),
        "schema_version": str(SCHEMA_VERSION),
    }
    return Metadata(STATUS_METADATA, values)


# -- the codecs ----------------------------------------------------------------------------
class Codec:
    """The MCAP encoding of one record kind (a flat analysis topic plus visual topics)."""

    record: ClassVar[type]
    topic: ClassVar[str]  #: the analysis topic
    schema_name: ClassVar[str]
    fields: ClassVar[tuple[f.Field, ...]] = ()

    @property
    def kind(self) -> str:
        return self.record.kind

    def schema(self) -> dict:
        return f.row_schema(self.schema_name, self.fields)

    def __init__(self) -> None:
        # (key, get, convert) of every key, when every field has them: the payload is then
        # one comprehension (it runs for every step); None: field by field
        self._flat = None
        if all(fld.columns is not None for fld in self.fields):
            self._flat = tuple(
                (k, get, conv)
                for fld in self.fields
                for k, (get, conv) in zip(fld.keys, fld.columns, strict=True)
            )

    def payload(self, r) -> dict:
        """The analysis message of ``r``: its fields' keys in declared order."""
        if self._flat is not None:
            return {k: conv(get(r)) for k, get, conv in self._flat}
        out: dict = {}
        for fld in self.fields:
            fld.put(r, out)
        return out

    def from_row(self, row: dict, **extra):
        return self.record(**{fld.name: fld.get(row) for fld in self.fields}, **extra)

    def encode(self, r, state: EncodeState) -> list:
        return [Message(self.topic, self.payload(r), state.now)]

    def timed(self, rec, steps: range | None = None) -> list[tuple[int, Any]]:
        """(log time, record) of each record of this kind in ``rec``, in file order
        (``steps``: only those steps, for the kinds that have one)."""
        return [(0, r) for r in self.decode(rec)]

    def decode(self, rec) -> list:
        row = first_row(rec, self.topic)
        return [] if row is None else [self.from_row(row)]


class TimedCodec(Codec):
    """A kind whose records have log times of their own (:meth:`timed`)."""

    def decode(self, rec, steps: range | None = None) -> list:
        return [r for _, r in self.timed(rec, steps)]


def first_row(rec, topic: str) -> dict | None:
    df = rec.topic(topic)
    return None if df is None else df.row(0, named=True)


def step_ns_of(rec) -> int:
    """Log time per step, from the steps' own log times (the recorder's ``step_ns``)."""
    df = rec.topic("/planner/steps")
    if df is not None:
        d = df.filter(df["step"] > 0)
        if d.height:
            ns = int(d["log_time"][0]) // int(d["step"][0])
            if ns > 0:
                return ns
    return STEP_NS
