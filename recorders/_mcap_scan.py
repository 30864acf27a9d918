"""Numba kernel: walk the MCAP records of a chunk (or of a whole file region).

A record is an opcode byte and a little-endian uint64 length, then the body. Walking them
in Python costs ~2.7 us a record; a recording has four messages per step. The plain
reference is the Python walk in ``tests/test_mcap_scan.py``.
"""

from __future__ import annotations

import numpy as np

from fuzzygk._numba import njit

#: Status codes of :func:`scan_records`.
OK, HEADER_PAST_END, RECORD_PAST_END = 0, 1, 2


@njit
def scan_records(buf, start, end):
    """(ops, bodies, nexts, status, bad_op) of the records in ``buf[start:end]``.

    ``buf`` is a uint8 array. ``status`` is OK, or HEADER_PAST_END / RECORD_PAST_END for
    the first record that does not fit (its opcode in ``bad_op``); the arrays then hold
    the records before it. The loop is bounded: each record advances by at least 9 bytes.
    """
    cap = (end - start) // 9 + 1
    ops = np.empty(cap, np.uint8)
    bodies = np.empty(cap, np.int64)
    nexts = np.empty(cap, np.int64)
    n = 0
    pos = start
    while pos < end:
        if pos + 9 > end:
            return ops[:n], bodies[:n], nexts[:n], HEADER_PAST_END, -1
        length = np.int64(0)
        for k in range(8):
            length |= np.int64(buf[pos + 1 + k]) << (8 * k)
        body = pos + 9
        nxt = body + length
        if length < 0 or nxt > end:
            return ops[:n], bodies[:n], nexts[:n], RECORD_PAST_END, np.int64(buf[pos])
        ops[n] = buf[pos]
        bodies[n] = body
        nexts[n] = nxt
        n += 1
        pos = nxt
    return ops[:n], bodies[:n], nexts[:n], OK, -1
