"""fuzzygk: the Fuzzy-GK path planner, every stage recorded."""

__version__ = "0.1.0"
