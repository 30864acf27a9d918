"""Tooling of the repository (not installed): mutation testing, the docs tables.

Each tool runs as a module from the repository root, e.g. ``python -m tools.mutation --list``.
"""
