"""Typed, immutable stage records: everything a recorder receives from a plan.

A record carries what a later reader needs without re-running the planner. Arrays are
numpy arrays (treat them as read-only); coordinates are ``(x, y)`` = (column, row) in map
cells, origin top-left; angles are radians in the paper's convention (see
:mod:`fuzzygk.robot`). The planner hands records to a :class:`fuzzygk.recorder.Recorder`
in this order::

    RunConfig, MapRecord, BoundaryPoints, Markers, SearchGraph, GuideSequence,
    StageTiming (after each stage), StepRecord (one per step), Event (any time),
    PlanSummary (last; also on failure)

``SCHEMA_VERSION`` changes whenever a field is renamed, removed or changes meaning.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class RunConfig:
    """What was planned, with what: enough to reproduce the run."""

    kind: ClassVar[str] = "config"
    scenario_name: str
    scenario_path: str | None  #: the scenario file, when there is one
    map_path: str | None  #: the map file
    map_sha256: str  #: hash of the occupancy grid's bytes (shape and dtype included)
    map_shape: tuple[int, int]  #: (height, width)
    start: tuple[float, float]
    goal: tuple[float, float]
    start_heading: float  #: radians, paper convention
    start_speed: float
    robot: dict[str, Any]  #: :meth:`fuzzygk.robot.Robot.as_dict`
    planner: dict[str, Any]  #: planner parameters (step budget, blending, ...)
    rule_base: dict[str, Any]  #: the fuzzy system as data (inputs, terms, rules, output)
    software_version: str
    scenario_text: str | None = None  #: the scenario file's text, for attachment
    rule_base_text: str | None = None  #: the rule base file's text (TOML), for attachment


@dataclass(frozen=True)
class MapRecord:
    """The occupancy grid: (H, W) uint8, 1 = obstacle, 0 = free; row = y, column = x."""

    kind: ClassVar[str] = "map"
    grid: np.ndarray
    resolution: float = 1.0  #: metres per cell (map_server), 1.0 when unknown
    origin: tuple[float, float] = (0.0, 0.0)  #: map_server origin of the lower-left cell


@dataclass(frozen=True)
class BoundaryPoints:
    """Obstacle cells touching free space in at least two of the four directions."""

    kind: ClassVar[str] = "boundary_points"
    points: np.ndarray  #: (N, 2) float64 of (x, y)


@dataclass(frozen=True)
class Markers:
    """Ray midpoints (paper section 3).

    ``raw`` are all midpoints of the horizontal and vertical rays from the boundary
    points; ``points`` are those kept after merging near-duplicates and dropping those
    where the footprint does not fit. ``source`` maps each kept marker to one raw index.
    """

    kind: ClassVar[str] = "markers"
    raw: np.ndarray  #: (M, 2) float64 of (x, y)
    points: np.ndarray  #: (K, 2) float64 of (x, y)
    source: np.ndarray  #: (K,) int64 index into raw
    merge_radius: float
    dropped_no_fit: int
    merged: int


@dataclass(frozen=True)
class SearchGraph:
    """Visibility graph over start, markers and goal (nodes 0 = start, 1 = goal)."""

    kind: ClassVar[str] = "graph"
    nodes: np.ndarray  #: (n, 2) float64 of (x, y)
    edges: np.ndarray  #: (E, 2) int64, undirected, i < j
    weights: np.ndarray  #: (E,) float64 Euclidean length of each edge
    start_index: int
    goal_index: int
    turning_radius: float  #: r of eq. 3
    pruned_edges: int = 0  #: visible pairs left out (see guide.py for why it is safe)
    #: True: ``edges`` are the whole visibility graph; False: only the pairs the lazy guide
    #: search (fuzzygk.guide.lazy_guide) tested and found visible
    complete: bool = True


@dataclass(frozen=True)
class GuideSequence:
    """Goal[]: the Dijkstra guide coordinates from start to goal (eqs. 1-4)."""

    kind: ClassVar[str] = "guide"
    points: np.ndarray  #: (G, 2) float64 of (x, y); first = start, last = goal
    node_indices: np.ndarray  #: (G,) int64 into SearchGraph.nodes; -1: pulled off its node
    cost: float  #: total of eq. 1 along the sequence
    length: float  #: total Euclidean length
    turning_cost: float  #: total turning price
    found: bool = True


@dataclass(frozen=True)
class StageTiming:
    """Wall-clock time of one stage. The only record that depends on the clock."""

    kind: ClassVar[str] = "timing"
    stage: str
    seconds: float


@dataclass(frozen=True)
class StepRecord:
    """One step of the fuzzy controller: a row of the paper's Table 1 and its internals.

    Step 1 is the start pose (no inference: ``crisp`` is 0, ``fired`` False, and the
    fuzzy arrays are zeros).
    """

    kind: ClassVar[str] = "step"
    step: int  #: 1-based, as in Table 1
    x: float
    y: float
    angle: float  #: heading after this step, paper convention atan2(dx, dy)
    speed: float  #: speed of this step (= its length)
    price: float  #: path length so far
    turn: float  #: heading change applied at this step
    target: tuple[float, float]  #: temporary target used to choose this step
    mode: str  #: "start", "blend", "fixed", "goal", "reactive": fuzzygk.planner.MODES
    guide_index: int  #: index into GuideSequence.points of the guide point ahead
    clearance: float  #: distance from the footprint to the nearest obstacle cell
    inputs: np.ndarray  #: (n_inputs,) float64 crisp fuzzy inputs, order of RuleBase inputs
    memberships: np.ndarray  #: (n_terms,) float64 membership of every input term
    strengths: np.ndarray  #: (n_rules,) float64 firing strength of every rule
    aggregated: np.ndarray  #: (n_out,) float64 aggregated output set on the output universe
    crisp: float  #: centroid of ``aggregated``: the proposed turn / max_rotation
    fired: bool  #: False when no rule fired (or an input was NaN)
    fallback: str = ""  #: "" or why the planner did not use the fuzzy output as is
    speed_target: float = 0.0  #: speed asked for before the limits were applied
    #: what set the speed: a ceiling of the speed law ("max_speed", "turn", "braking",
    #: "goal", "corner"), a clip ("acceleration", "deceleration", "cruise_floor"), "stop"
    #: (braking to a stop), "spot" (turning on the spot), "governor"; "" for the start pose
    #: and files written before the field existed
    speed_bound: str = ""


@dataclass(frozen=True)
class Event:
    """Something a person reading the log wants to see: a guide switch, a fallback."""

    kind: ClassVar[str] = "event"
    step: int
    level: str  #: "info", "warning", "error"
    message: str


@dataclass(frozen=True)
class PlanSummary:
    """The outcome; the last record of every plan, successful or not."""

    kind: ClassVar[str] = "summary"
    success: bool
    reason: str  #: "reached goal region" or why it failed
    steps: int
    path_length: float
    stage_seconds: dict[str, float] = field(default_factory=dict)
    min_clearance: float = float("nan")
    max_abs_turn: float = 0.0
    max_abs_speed_change: float = 0.0
    guide_cost: float = float("nan")


Record = (
    RunConfig
    | MapRecord
    | BoundaryPoints
    | Markers
    | SearchGraph
    | GuideSequence
    | StageTiming
    | StepRecord
    | Event
    | PlanSummary
)
