"""Benchmarks of the repository (not installed): scripts that time and measure.

Each runs as a module from the repository root, e.g. ``python -m benchmarks.bench_plan``.
"""
