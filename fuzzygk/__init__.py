"""fuzzygk: the Fuzzy-GK path planner, every stage recorded.

The entry point::

    import fuzzygk

    scenario = fuzzygk.load_scenario("maps/env1.yaml")  # or a map with start=, goal=
    result = fuzzygk.plan(scenario)  # a PlanResult; a failed plan does not raise
    print(result.success, result.reason, result.steps, result.path_length)

``import fuzzygk`` stays light: the names below are loaded from their modules on first use
(PEP 562), so numpy and numba are imported, and the kernels loaded, only when a name is.
"""

from __future__ import annotations

import importlib

#: The modules of fuzzygk and the public names each defines.
_MODULES = {
    "_version": ("__version__",),
    "planner": ("plan", "PlanResult", "default_fuzzy_system"),
    "params": ("PlannerParams",),
    "scenario": ("load_scenario", "make_scenario", "map_scenario", "Scenario"),
    "robot": ("Robot",),
    "maps": ("GridMap", "load_map"),
    "recorder": ("Recorder", "MemoryRecorder", "NullRecorder", "TeeRecorder"),
    "errors": ("FuzzyGKError", "InputError", "MapError", "ScenarioError"),
}
#: Each public name and the module that defines it.
_NAMES = {name: module for module, names in _MODULES.items() for name in names}

__all__ = list(_NAMES)


def __getattr__(name: str):
    module = _NAMES.get(name)
    if module is None:
        raise AttributeError(f"module 'fuzzygk' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # the next use is a plain lookup
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_NAMES))
