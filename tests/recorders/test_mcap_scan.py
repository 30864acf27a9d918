"""The numba MCAP record walk against a plain struct-based walk, on a real recording."""

import struct

import numpy as np
import zstandard

from fuzzygk.planner import plan
from fuzzygk.recorders import _mcap_scan as scan
from fuzzygk.recorders.mcap_recorder import McapRecorder
from tests.conftest import MAPS


def python_walk(buf: bytes, start: int, end: int):
    out, pos = [], start
    while pos < end:
        if pos + 9 > end:
            return out, scan.HEADER_PAST_END
        op, length = struct.unpack_from("<BQ", buf, pos)
        if pos + 9 + length > end:
            return out, scan.RECORD_PAST_END
        out.append((op, pos + 9, pos + 9 + length))
        pos += 9 + length
    return out, scan.OK


def chunks(buf: bytes):
    """The decompressed contents of every chunk record of a well-formed file."""
    pos = 8
    while pos < len(buf) - 8:
        op, length = struct.unpack_from("<BQ", buf, pos)
        if op == 0x06:
            body = pos + 9
            _, _, usize, _ = struct.unpack_from("<QQQI", buf, body)
            (n,) = struct.unpack_from("<I", buf, body + 28)
            comp = buf[body + 32 : body + 32 + n].decode()
            (k,) = struct.unpack_from("<Q", buf, body + 32 + n)
            data = buf[body + 40 + n : body + 40 + n + k]
            yield (
                zstandard.ZstdDecompressor().decompress(data, max_output_size=usize)
                if comp
                else data
            )
        pos += 9 + length


def test_scan_matches_the_python_walk(tmp_path):
    path = tmp_path / "run.mcap"
    with McapRecorder(path) as m:
        plan(MAPS / "env1.yaml", recorder=m)
    buf = path.read_bytes()
    n_chunks = 0
    for data in chunks(buf):
        n_chunks += 1
        arr = np.frombuffer(data, np.uint8)
        for end in (len(data), len(data) - 5, len(data) // 2):  # whole, and cut short
            want, want_status = python_walk(data, 0, end)
            ops, bodies, nexts, status, _ = scan.scan_records(arr, 0, end)
            assert status == want_status
            assert list(zip(ops.tolist(), bodies.tolist(), nexts.tolist())) == want
    assert n_chunks > 3
