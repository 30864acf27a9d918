"""The exit codes of every ``fuzzygk`` command, in one table.

The command line (:mod:`fuzzygk.cli`) maps errors to these codes; each subcommand's
``--help`` ends with :data:`EPILOG`, and README's "Exit codes" section repeats it.
"""

from __future__ import annotations

from types import MappingProxyType

__all__ = ["DONE", "EPILOG", "EXIT_CODES", "INTERRUPTED", "NOT_DONE", "OUTPUT", "USAGE"]

#: The command did what was asked.
DONE = 0
#: It ran, but the plan failed: no path (plan, guide) or a run that could not be made.
NOT_DONE = 1
#: Bad input or usage: a bad flag value, an unreadable or malformed file, an output that
#: would overwrite an input, a recording with nothing usable in it.
USAGE = 2
#: An output could not be written (missing permission, a folder in the way, a full disk).
OUTPUT = 3
#: Interrupted (Ctrl-C, SIGINT): 128 + 2, as shells report it.
INTERRUPTED = 130

#: code -> meaning, in the order the help shows them.
EXIT_CODES = MappingProxyType(
    {
        DONE: "done",
        NOT_DONE: "the plan failed (no path found)",
        USAGE: "bad input or usage (nothing was written)",
        OUTPUT: "an output could not be written (existing files are left as they were)",
        INTERRUPTED: "interrupted (Ctrl-C)",
    }
)

#: The ``--help`` epilog of every command (for a raw-text help formatter).
EPILOG = "exit codes:\n" + "\n".join(f"  {code:<4d} {text}" for code, text in EXIT_CODES.items())
