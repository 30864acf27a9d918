"""The tasks of a sweep (:mod:`fuzzygk.comparison.sweep`): what both the serial runner and
the Dask one (:mod:`fuzzygk.comparison._sweep_dask`) take, so neither imports the other."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Shared:
    """A value many tasks use, ``fn(*args)``, computed once per sweep under ``key`` (an
    argument may itself be Shared)."""

    key: str
    fn: Callable
    args: tuple = ()


@dataclass(frozen=True)
class Task:
    """One run of a sweep: ``fn(*args)`` returns its row (a dict).

    Attributes
    ----------
    key : str
        :func:`fuzzygk.comparison.sweep.task_key` of what the run depends on.
    index : int
        Its place in the sweep's order (the order of the rows returned).
    fn : callable
        Importable by name (it is pickled by reference onto the workers).
    args : tuple
        Plain values and :class:`Shared` ones.
    columns : dict
        ``map`` and ``rule_base``, written before the row.
    warm_up : Shared, optional
        Called once per worker process before its first task (a planner's untimed run).
    """

    key: str
    index: int
    fn: Callable
    args: tuple
    columns: dict
    warm_up: Shared | None = None


def resolve(value, cache: dict):
    """A Shared value computed in this process (once per key), or ``value`` itself."""
    if not isinstance(value, Shared):
        return value
    if value.key not in cache:
        cache[value.key] = value.fn(*(resolve(a, cache) for a in value.args))
    return cache[value.key]
