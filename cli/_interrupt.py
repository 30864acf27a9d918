"""Ctrl-C as one :class:`KeyboardInterrupt`: the command line runs every command under
:func:`one_interrupt`, and so do the ``run`` functions of the commands that run Polars
queries (``analyze``, ``report``, ``explain``, ``replay``) when called on their own.

With Python's own SIGINT handler in place, a SIGINT that lands inside a Polars query
(``pl.read_ndjson``, ``LazyFrame.collect``; polars 2.2) raises twice: Polars stops the
query with a KeyboardInterrupt, and the signal is still pending for Python, which raises
another at the next instruction, inside the command line's ``except KeyboardInterrupt``,
and that one escapes as a traceback. Through a handler of our own the signal is handled
once (:func:`one_interrupt`), and the process exits 130.
"""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def one_interrupt() -> Iterator[None]:
    """While the block runs, SIGINT raises one :class:`KeyboardInterrupt` (a SIGINT while
    one is being handled is dropped). One that a ctypes callback swallowed (llvmlite's, as
    numba loads a kernel) is not printed ("Exception ignored on calling ctypes callback")
    and is raised when the block ends; an exception the block raises after a SIGINT is
    raised as a KeyboardInterrupt (an import of a C extension that the signal interrupted
    fails with an ImportError: numpy's). Only in the main thread and over Python's default
    handler; any other handler is left alone."""
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return
    got = []

    def handler(signum, frame):
        got.append(signum)
        if len(got) == 1 or not isinstance(sys.exception(), KeyboardInterrupt):
            raise KeyboardInterrupt

    def unraisable(info):
        if not isinstance(info.exc_value, KeyboardInterrupt):
            hook(info)  # a KeyboardInterrupt a ctypes callback swallowed is raised below

    hook = sys.unraisablehook
    signal.signal(signal.SIGINT, handler)
    sys.unraisablehook = unraisable
    try:
        yield
        if got:  # a SIGINT whose KeyboardInterrupt was swallowed: the work went on to its end
            raise KeyboardInterrupt
    except KeyboardInterrupt:
        _forget_unhandled()
        raise
    except Exception as exc:
        if got:
            _forget_unhandled()
            raise KeyboardInterrupt from exc
        raise
    finally:
        sys.unraisablehook = hook
        signal.signal(signal.SIGINT, signal.default_int_handler)


def _forget_unhandled() -> None:
    """Clear CPython's mark of an unhandled KeyboardInterrupt (3.11 to 3.13): one raised
    inside ``exec`` of a string (dataclasses and namedtuple make their methods so, numba
    its code) is marked unhandled even when caught, and ``python -m fuzzygk.cli`` then
    ends by SIGINT (-2 to its parent) instead of exiting 130; each ``exec`` of a string
    clears the mark first."""
    exec("")  # noqa: S102 - a constant empty string
