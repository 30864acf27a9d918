"""Every planner of the comparison, in one place: :data:`PLANNERS`.

Each :class:`Planner` entry gives the name ``fuzzygk bench --planners`` takes, the function
that runs it on a scenario, whether it is seeded, the constraints it keeps by construction
(:class:`Honours`), the footprint it plans for, and the optional packages it needs (OMPL:
the ``peers`` extra), checked only when asked (:meth:`Planner.available`). The order of
:data:`PLANNERS` is the order of every table.

Adding a planner is one entry: a function ``run(scenario, seed, options) -> Outcome`` and a
:class:`Planner` naming it, e.g. ::

    Planner("hybrid-astar", run_hybrid_astar, "Hybrid A* (Dolgov et al. 2008)",
            honours=Honours.FOOTPRINT | Honours.TURN_LIMIT, shape="rectangle")

A planner that returns the robot's own steps (``Outcome.steps``: the fuzzy planners, Hybrid
A*, OMPL's control planners) is measured on them; one that returns waypoints is first driven
along them at the robot's speeds (:func:`fuzzygk.comparison.baselines.drive.drive_path`). Every row
of
Table 2 then measures the same steps the same way (:mod:`fuzzygk.comparison.harness`). A planner
whose ``honours`` include the turn limit (a *kinodynamic* planner) fails a run whose steps
break any of the exact checks.
"""

from __future__ import annotations

import enum
import functools
import importlib
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from fuzzygk.comparison.baselines import astar, prm, rrt
from fuzzygk.comparison.baselines.drive import Steps
from fuzzygk.comparison.baselines.hybrid_astar import HybridParams, hybrid_astar
from fuzzygk.comparison.baselines.mk_fuzzy_prm import mk_fuzzy_prm
from fuzzygk.errors import InputError
from fuzzygk.fuzzy import FuzzySystem
from fuzzygk.planner import PlannerParams, plan
from fuzzygk.scenario import Scenario

from . import kinodynamic, peers
from .peers import PeerUnavailable


class Honours(enum.Flag):
    """Constraints a planner's paths keep by construction (not merely measured)."""

    NONE = 0
    #: Collision-free for the robot's footprint: its rectangle along the motion, or the disc
    #: of its half diagonal, which holds the rectangle in every orientation.
    FOOTPRINT = enum.auto()
    #: Every step's speed within the robot's speed range.
    SPEED_LIMIT = enum.auto()
    #: Every change of speed within ``max_acceleration``.
    ACCELERATION_LIMIT = enum.auto()
    #: Every turn within ``robot.turn_limit(speed)``.
    TURN_LIMIT = enum.auto()

    def names(self) -> list[str]:
        """The flags set, lower case, in declaration order."""
        return [m.name.lower() for m in type(self) if m.value and m in self]

    def letters(self) -> str:
        """The flags set as letters F, S, A, T (footprint, speed, acceleration, turn), or
        "-" when none."""
        return "".join(n[0].upper() for n in self.names()) or "-"


#: What the fuzzy planners keep: footprint, speed, acceleration and turn, at every step.
KINEMATIC = (
    Honours.FOOTPRINT | Honours.SPEED_LIMIT | Honours.ACCELERATION_LIMIT | Honours.TURN_LIMIT
)


@dataclass(frozen=True)
class RunOptions:
    """Settings passed to every planner's run function; each reads its own.

    Attributes
    ----------
    fuzzy : FuzzySystem, optional
        Rule base of the fuzzy planners (default: the packaged one).
    ompl_time : float
        OMPL's planning budget, seconds.
    ompl_simplify : bool
        Run OMPL's path simplifier.
    hybrid : HybridParams, optional
        Hybrid A*'s settings (default: ``HybridParams()``).
    mk_fuzzy : FuzzySystem, optional
        mk-fuzzy-prm's smoother (default: built from its rule base each plan).
    """

    fuzzy: FuzzySystem | None = None
    ompl_time: float = peers.OMPL_TIME_LIMIT
    ompl_simplify: bool = False
    hybrid: HybridParams | None = None
    mk_fuzzy: FuzzySystem | None = None


@dataclass(frozen=True)
class Outcome:
    """What a planner's run function returns.

    Attributes
    ----------
    success : bool
    reason : str
        Why it failed, or its success message.
    seconds : float
        Wall time of the plan alone.
    path : (K, 2) ndarray of float64
        Waypoints, or the positions of the robot's own steps, start first.
    steps : Steps, optional
        The robot's own steps, when the planner plans them (then ``path`` is their
        positions).
    """

    success: bool
    reason: str
    seconds: float
    path: np.ndarray = field(repr=False)
    steps: Steps | None = field(default=None, repr=False)

    @classmethod
    def of(cls, result) -> Outcome:
        """From a :class:`fuzzygk.comparison.baselines.BaselineResult` or a
        :class:`fuzzygk.comparison.baselines.drive.StepsResult`."""
        steps = getattr(result, "steps", None) if result.success else None
        return cls(result.success, result.reason, result.seconds, result.path, steps)


#: A planner's run function: (scenario, seed or None, options) -> Outcome.
RunFunction = Callable[[Scenario, "int | None", RunOptions], Outcome]


@dataclass(frozen=True)
class Planner:
    """One planner of the comparison.

    Attributes
    ----------
    name : str
        Its name in ``--planners`` and in the tables.
    run : RunFunction
        Plans one scenario: ``run(scenario, seed, options)``; ``seed`` is None unless
        ``seeded``.
    summary : str
        One line for ``--help``, ``--list-planners`` and the tables' legend.
    seeded : bool
        Run once per seed (a sampling planner).
    honours : Honours
        Constraints kept by construction.
    shape : str
        The footprint it plans for: ``"rectangle"`` or ``"disc"`` (the half diagonal's).
    requires : tuple of str
        Modules it imports that are optional (checked by :meth:`available`).
    extra : str or None
        The optional-dependency group of ``pyproject.toml`` that installs them.
    default : bool
        In ``fuzzygk bench``'s default ``--planners``.
    own_steps : bool
        It plans the robot's own steps (measured as they are) rather than waypoints.
    """

    name: str
    run: RunFunction = field(repr=False)
    summary: str
    seeded: bool = False
    honours: Honours = Honours.FOOTPRINT
    shape: str = "disc"
    requires: tuple[str, ...] = ()
    extra: str | None = None
    default: bool = False
    own_steps: bool = False

    def available(self) -> bool:
        """True when every module in ``requires`` imports (imported on the first call)."""
        for module in self.requires:
            try:
                importlib.import_module(module)
            except ImportError:
                return False
        return True

    @property
    def kinodynamic(self) -> bool:
        """It keeps the turn limit by construction (a failed exact check fails the run)."""
        return Honours.TURN_LIMIT in self.honours

    @property
    def kind(self) -> str:
        """``"kinodynamic"`` or ``"geometric"``."""
        return "kinodynamic" if self.kinodynamic else "geometric"

    @property
    def packages(self) -> list[str]:
        """The top-level packages of ``requires``."""
        return list(dict.fromkeys(m.partition(".")[0] for m in self.requires))

    def install_hint(self) -> str:
        """How to install what it needs, e.g. ``python -m pip install -e ".[peers]"``."""
        if self.extra:
            return f'python -m pip install -e ".[{self.extra}]"'
        return "python -m pip install " + " ".join(self.packages)

    def unavailable(self) -> PeerUnavailable:
        """The error to raise when it is not :meth:`available`."""
        return PeerUnavailable(
            f"planner {self.name} needs {', '.join(self.packages)}, which is not installed "
            f"({self.install_hint()})",
            field="planners",
        )


# -- run functions ------------------------------------------------------------------------------
def run_fuzzy(scn: Scenario, seed, options: RunOptions, *, use_guide: bool = True) -> Outcome:
    """Fuzzy-GK (``use_guide=True``) or the reactive fuzzy planner, no recording.

    Planned on a copy of the scenario's map, with no clearance map computed for it yet
    (:attr:`fuzzygk.maps.GridMap.clearance`): the time includes the distance transform,
    as each other planner's includes what it computes from the grid."""
    params = PlannerParams(use_guide=use_guide)
    scn = replace(scn, map=replace(scn.map))
    t0 = time.perf_counter()
    res = plan(scn, params=params, fuzzy=options.fuzzy)
    seconds = time.perf_counter() - t0
    t = res.table
    steps = Steps(t.x, t.y, t.angle, t.speed) if res.success else None
    return Outcome(res.success, res.reason, seconds, res.path, steps)


def run_hybrid(scn: Scenario, seed, options: RunOptions) -> Outcome:
    """Hybrid A* (:func:`fuzzygk.comparison.baselines.hybrid_astar`) from the scenario's start
    pose."""
    res = hybrid_astar(
        scn.map.grid,
        scn.start,
        scn.goal,
        scn.robot,
        scn.start_heading,
        scn.start_speed,
        options.hybrid,
    )
    return Outcome.of(res)


def run_mk(scn: Scenario, seed, options: RunOptions) -> Outcome:
    """Montana and Keshari's fuzzy PRM, reconstructed
    (:mod:`fuzzygk.comparison.baselines.mk_fuzzy_prm`)."""
    r = scn.robot
    res = mk_fuzzy_prm(
        scn.map.grid, scn.start, scn.goal, r.half_diagonal, r.width, seed=seed, fis=options.mk_fuzzy
    )
    return Outcome.of(res)


def run_ompl_kinodynamic(scn: Scenario, seed, options: RunOptions, *, planner: str) -> Outcome:
    """One of OMPL's Dubins or control planners (:mod:`fuzzygk.comparison.kinodynamic`)."""
    if planner in kinodynamic.DUBINS_PLANNERS:
        res = kinodynamic.ompl_dubins_plan(scn, planner, seed, options.ompl_time)
    else:
        res = kinodynamic.ompl_control_plan(scn, planner, seed, options.ompl_time)
    return Outcome.of(res)


def run_disc(scn: Scenario, seed, options: RunOptions, *, planner) -> Outcome:
    """A planner ``planner(grid, start, goal, radius[, seed=])`` for the robot's disc."""
    kwargs = {} if seed is None else {"seed": seed}
    r = scn.robot.half_diagonal
    return Outcome.of(planner(scn.map.grid, scn.start, scn.goal, r, **kwargs))


def run_ompl(scn: Scenario, seed, options: RunOptions, *, planner: str) -> Outcome:
    """One of OMPL's geometric planners (:func:`fuzzygk.comparison.peers.ompl_plan`)."""
    b = peers.ompl_plan(
        scn.map.grid,
        scn.start,
        scn.goal,
        scn.robot.half_diagonal,
        planner=planner,
        seed=seed,
        time_limit=options.ompl_time,
        simplify=options.ompl_simplify,
    )
    return Outcome.of(b)


def _ompl(name: str, summary: str) -> Planner:
    return Planner(
        name,
        functools.partial(run_ompl, planner=name),
        summary,
        seeded=True,
        requires=("ompl.base", "ompl.geometric"),
        extra="peers",
    )


def _ompl_kino(name: str, summary: str, module: str) -> Planner:
    """OMPL's Dubins planners (``module`` "geometric": the footprint's disc and the turning
    radius) or control planners ("control": the step model as propagator, every limit)."""
    control = module == "control"
    return Planner(
        name,
        functools.partial(run_ompl_kinodynamic, planner=name),
        summary,
        seeded=True,
        honours=KINEMATIC if control else Honours.FOOTPRINT | Honours.TURN_LIMIT,
        shape="rectangle" if control else "disc",
        requires=("ompl.base", f"ompl.{module}"),
        extra="peers",
        own_steps=control,
    )


def _own_steps(name: str, run, summary: str) -> Planner:
    """A planner of the robot's own steps, every limit kept by construction."""
    return Planner(
        name, run, summary, honours=KINEMATIC, shape="rectangle", default=True, own_steps=True
    )


def _disc(name: str, planner, summary: str, *, seeded: bool = True, default: bool = True):
    """A planner ``planner(grid, start, goal, radius[, seed=])`` for the robot's disc."""
    run = functools.partial(run_disc, planner=planner)
    return Planner(name, run, summary, seeded=seeded, default=default)


_DUBINS = "in DubinsStateSpace (min. turning radius), whole budget"
_PROPAGATOR = "the step model as propagator (first solution)"
_ENTRIES = (
    _own_steps("fuzzygk", run_fuzzy, "Fuzzy-GK: guide sequence + fuzzy controller (the paper)"),
    _own_steps(
        "reactive",
        functools.partial(run_fuzzy, use_guide=False),
        "the same fuzzy controller steering at the goal alone (no guide)",
    ),
    _own_steps(
        "hybrid-astar",
        run_hybrid,
        "Hybrid A* over the robot's steps, 2-D + Dubins heuristic, analytic shot",
    ),
    _ompl_kino("ompl-dubins-rrtstar", f"OMPL RRT* {_DUBINS}", "geometric"),
    _ompl_kino("ompl-dubins-bitstar", f"OMPL BIT* {_DUBINS}", "geometric"),
    _ompl_kino("ompl-control-rrt", f"OMPL control RRT, {_PROPAGATOR}", "control"),
    _ompl_kino("ompl-control-kpiece", f"OMPL control KPIECE1, {_PROPAGATOR}", "control"),
    _ompl_kino("ompl-control-est", f"OMPL control EST, {_PROPAGATOR}", "control"),
    Planner(
        "mk-fuzzy-prm",
        run_mk,
        "Montana and Keshari's fuzzy PRM (reconstructed): PRM, folds smoothed by fuzzy rules",
        seeded=True,
        default=True,
    ),
    _disc("astar", astar, "A*, 8-connected, on the map inflated by the disc", seeded=False),
    _disc("prm", prm, "PRM (600 samples, k = 10) with Dijkstra"),
    _disc("rrt", rrt, "RRT (step 15, goal bias 0.05)"),
    _ompl("ompl-rrtconnect", "OMPL RRTConnect (first solution)"),
    _ompl("ompl-prm", "OMPL PRM"),
    _ompl("ompl-rrtstar", "OMPL RRT* (whole budget)"),
    _disc(
        "csgraph",
        peers.csgraph_plan,
        "scipy.sparse.csgraph Dijkstra on A*'s grid graph",
        seeded=False,
        default=False,
    ),
)

#: The planners by name, in table order (read-only).
PLANNERS = MappingProxyType({p.name: p for p in _ENTRIES})


def get(name: str) -> Planner:
    """The planner called ``name`` (InputError naming the known ones otherwise)."""
    try:
        return PLANNERS[name]
    except KeyError:
        raise InputError(
            f"unknown planner {name!r}; choose from {', '.join(PLANNERS)}", field="planners"
        ) from None


def default_names() -> list[str]:
    """The planners ``fuzzygk bench`` runs when ``--planners`` is not given."""
    return [p.name for p in PLANNERS.values() if p.default]


def check_planners(names: Sequence[str]) -> list[str]:
    """The planner names, stripped, lower-cased, checked and without repeats."""
    out = []
    for name in names:
        name = get(name.strip().lower()).name
        if name not in out:
            out.append(name)
    return out


def runs_of(planners: Sequence[str], seeds: int) -> list[tuple[str, int | None]]:
    """The (planner, seed) pairs one scenario is run with: seeds ``0 .. seeds - 1`` for the
    seeded planners, one run (seed None) for the others."""
    out: list[tuple[str, int | None]] = []
    for name in planners:
        if get(name).seeded:
            out.extend((name, s) for s in range(seeds))
        else:
            out.append((name, None))
    return out


def order(name: str) -> int:
    """A planner's place in the tables (unknown names last)."""
    names = list(PLANNERS)
    return names.index(name) if name in PLANNERS else len(names)
