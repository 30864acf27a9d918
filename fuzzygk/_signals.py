"""Ctrl-C held back over a block that must not be cut, then acted on."""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator


@contextlib.contextmanager
def sigint_held() -> Iterator[None]:
    """Hold SIGINT back for the block, then act on it as the handler in place would (Python's
    raises KeyboardInterrupt). Only in the main thread (elsewhere Python delivers no signal)
    and over a handler of Python's; SIG_IGN or SIG_DFL are left alone."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.getsignal(signal.SIGINT)
    if not callable(old):
        yield
        return
    got = []
    signal.signal(signal.SIGINT, lambda *a: got.append(a))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
    if got:
        old(*got[0])
