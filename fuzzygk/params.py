"""The parameters of the guide following (paper section 4), checked when they are built.

:class:`PlannerParams` is what a caller gives: every field checked at construction, the
ones left ``None`` derived from the robot and the guide sequence by
:meth:`PlannerParams.resolved`, which returns the :class:`ResolvedParams` the step loop
reads. ``dataclasses.asdict`` of a :class:`ResolvedParams` is the plain dict a
:class:`~fuzzygk.records.RunConfig` records.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .checks import check_count, check_number, check_positive, short_repr
from .errors import InputError

__all__ = ["PlannerParams", "ResolvedParams"]

_SOURCE = "planner parameters"
#: The largest distance (cells) or number of steps a float parameter may be: far beyond any
#: map, and small enough that the planner's arithmetic on it stays finite.
LARGEST = 1e6
#: The largest step count (max_steps, stall_steps, blind_steps, max_replans): a recording
#: stores it as a 64-bit integer, and a plan of more steps would not end in a day.
MAX_COUNT = 10**9
#: The most governor turns per side: each step may try ``2 * governor_turns + 1`` turns.
MAX_GOVERNOR_TURNS = 1000
#: The share of what the robot can cover in ``stall_steps`` steps at ``max_speed`` that
#: the stall test asks for at most (see ``PlannerParams.stall_progress``).
STALL_SHARE = 0.25


@dataclass(frozen=True)
class PlannerParams:
    """Parameters of the guide following; defaults are derived from the robot.

    Numbers may be Python or numpy scalars (numpy ones are stored as Python numbers).

    Parameters
    ----------
    max_steps : int >= 1, optional
        Step budget. Default: ``100 + 4 * guide length / cruise floor speed``.
    stall_steps : int >= 1
        A plan fails when the remaining guide distance has not shrunk by ``stall_progress``
        cells within this many steps.
    stall_progress : float >= 0
        Cells; see ``stall_steps``. Relative to the robot's speed: a robot too slow to
        cover it in ``stall_steps`` steps is asked for a quarter of what it can cover,
        ``min(stall_progress, 0.25 * stall_steps * max_speed)``, so a slow robot moving as
        fast as it can does not stall.
    sensor_range : float > 0
        Obstacle distances are capped at this many steps at full speed (the fuzzy
        universes end there).
    lookahead : float > 0, optional
        The temporary target lies this far along the guide past the robot's nearest point
        on it, or ``lookahead_steps`` steps at the current speed when that is farther
        (:class:`fuzzygk.target.GuideFollower`). Default: 1.5 robot lengths.
    lookahead_steps : float > 0
        See ``lookahead``.
    switch_radius : float > 0, optional
        A robot that cannot turn in place (and one at the cruise floor speed) lets go of a
        held guide point (mode "fixed") within this distance of it. Default:
        ``max(max_speed, diagonal)``.
    fixed_corner_deg : float in [0, 180]
    narrow_clearance : float >= 0, optional
        A guide point where the sequence turns by more than ``fixed_corner_deg`` and whose
        clearance is under ``narrow_clearance`` (default 2 diagonals) is a narrow,
        large-angle turn: the temporary target is held on it (mode "fixed").
    use_guide : bool
        False: the traditional reactive fuzzy planner, steering at the goal alone.
    governor_turns : int >= 1
        When the fuzzy step would touch an obstacle, this many alternative turns per side
        are tried (nearest to the fuzzy turn first) at up to three speeds.
    spot_turn_share : float in (0, 1]
        A robot turning on the spot turns by at most this share of ``max_rotation`` a
        step.
    max_replans : int >= 0
        The guide sequence is searched again from the robot's pose when the temporary
        guide point has been out of sight for ``blind_steps`` steps, or when there has been no
        progress for half of ``stall_steps``; at most this many times per plan.
    blind_steps : int >= 1
        See ``max_replans``.

    Raises
    ------
    InputError
        Naming the field and the value that is out of range; besides the ranges above, no
        float is over :data:`LARGEST` (1e6), no count over :data:`MAX_COUNT` (10**9) and
        ``governor_turns`` at most :data:`MAX_GOVERNOR_TURNS` (1000).
    """

    max_steps: int | None = None
    stall_steps: int = 80
    stall_progress: float = 1.0
    sensor_range: float = 6.0
    lookahead: float | None = None
    lookahead_steps: float = 4.0
    switch_radius: float | None = None
    fixed_corner_deg: float = 75.0
    narrow_clearance: float | None = None
    use_guide: bool = True
    governor_turns: int = 12
    spot_turn_share: float = 0.5
    max_replans: int = 8
    blind_steps: int = 3

    def __post_init__(self):
        for name, check in _CHECKS:
            value = getattr(self, name)
            if value is None and name in _OPTIONAL:
                continue
            check(value, name)
            if isinstance(value, np.generic):
                object.__setattr__(self, name, value.item())

    def resolved(self, robot, guide_length: float, map_extent: float) -> ResolvedParams:
        """Every field given a value.

        Parameters
        ----------
        robot : Robot
        guide_length : float
            Length of the guide sequence, cells; NaN when there is none (the budget then
            assumes ``2 * map_extent``).
        map_extent : float
            Height + width of the map, cells.
        """
        max_steps = self.max_steps
        if max_steps is None:
            length = guide_length if math.isfinite(guide_length) else 2.0 * map_extent
            max_steps = int(100 + math.ceil(4.0 * length / robot.cruise_floor))
        return ResolvedParams(
            max_steps=max_steps,
            stall_steps=self.stall_steps,
            stall_progress=min(
                self.stall_progress, STALL_SHARE * self.stall_steps * robot.max_speed
            ),
            sensor_range=self.sensor_range,
            lookahead=_default(self.lookahead, 1.5 * robot.length),
            lookahead_steps=self.lookahead_steps,
            switch_radius=_default(self.switch_radius, max(robot.max_speed, robot.diagonal)),
            fixed_corner_deg=self.fixed_corner_deg,
            narrow_clearance=_default(self.narrow_clearance, 2.0 * robot.diagonal),
            use_guide=self.use_guide,
            governor_turns=self.governor_turns,
            spot_turn_share=self.spot_turn_share,
            max_replans=self.max_replans,
            blind_steps=self.blind_steps,
        )


@dataclass(frozen=True)
class ResolvedParams:
    """:class:`PlannerParams` with every default filled in: what the step loop reads.

    The fields are :class:`PlannerParams`'s, none of them ``None``; :meth:`as_dict` (the
    same as ``dataclasses.asdict``) is the run configuration's ``planner`` entry.
    """

    max_steps: int
    stall_steps: int
    stall_progress: float
    sensor_range: float
    lookahead: float
    lookahead_steps: float
    switch_radius: float
    fixed_corner_deg: float
    narrow_clearance: float
    use_guide: bool
    governor_turns: int
    spot_turn_share: float
    max_replans: int
    blind_steps: int

    def as_dict(self) -> dict:
        """Field name -> value, in field order."""
        return asdict(self)


def _default(value, derived):
    return derived if value is None else value


def _check_count(value, name, minimum=1, most=MAX_COUNT):
    if check_count(value, name, minimum=minimum, source=_SOURCE) > most:
        raise InputError(
            f"{name} = {short_repr(value)} must be an integer in [{minimum}, {most:,}]",
            source=_SOURCE,
            field=name,
        )


def _check_positive(value, name):
    _check_at_most(check_positive(value, name, source=_SOURCE), name)


def _check_non_negative(value, name):
    _check_at_most(check_positive(value, name, allow_zero=True, source=_SOURCE), name)


def _check_at_most(value: float, name: str) -> None:
    if value > LARGEST:
        raise InputError(
            f"{name} = {value:g} must be at most {LARGEST:g}", source=_SOURCE, field=name
        )


def _check_corner(value, name):
    if not 0.0 <= check_number(value, name, source=_SOURCE) <= 180.0:
        raise InputError(
            f"{name} = {short_repr(value)} must be in [0, 180] degrees", source=_SOURCE, field=name
        )


def _check_count_or_zero(value, name):
    _check_count(value, name, minimum=0)


def _check_turns(value, name):
    _check_count(value, name, most=MAX_GOVERNOR_TURNS)


def _check_share(value, name):
    if not 0.0 < check_number(value, name, source=_SOURCE) <= 1.0:
        raise InputError(
            f"{name} = {short_repr(value)} must be in (0, 1]", source=_SOURCE, field=name
        )


def _check_bool(value, name):
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(
            f"{name} = {short_repr(value)} must be True or False", source=_SOURCE, field=name
        )


#: The check of every field of PlannerParams, in field order.
_CHECKS = (
    ("max_steps", _check_count),
    ("stall_steps", _check_count),
    ("stall_progress", _check_non_negative),
    ("sensor_range", _check_positive),
    ("lookahead", _check_positive),
    ("lookahead_steps", _check_positive),
    ("switch_radius", _check_positive),
    ("fixed_corner_deg", _check_corner),
    ("narrow_clearance", _check_non_negative),
    ("use_guide", _check_bool),
    ("governor_turns", _check_turns),
    ("spot_turn_share", _check_share),
    ("max_replans", _check_count_or_zero),
    ("blind_steps", _check_count),
)
#: The fields that may be None (derived by PlannerParams.resolved).
_OPTIONAL = ("max_steps", "lookahead", "switch_radius", "narrow_clearance")
