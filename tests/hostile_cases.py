"""Hostile but ordinary use, run as a user would: exit code and first line of output.

Test data of ``tests/test_hostile.py`` (its damaged recordings are made here), and a script
run from the repository root (the code under test is the checkout given, default this one;
the ``fuzzygk`` package of another checkout, its subpackages as installed)::

    python -m tests.hostile_cases                 # this checkout
    python -m tests.hostile_cases ../other        # another checkout

Each case runs ``python -m fuzzygk.cli ...`` (or a short Python snippet) with
``PYTHONPATH=<checkout>`` in a scratch folder holding copies of the shipped scenarios,
and prints ``case | exit code | first line of stderr (else stdout) | file check``. The
file check says whether a file the user had is still as it was.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
TIMEOUT = 120


def _digest(path: Path) -> str | None:
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None


def _first_line(text: str) -> str:
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if not lines:
        return ""
    # a traceback's first line says nothing; its last line names the exception
    if lines[0].startswith("Traceback"):
        return "Traceback ... " + lines[-1][:140]
    if lines[0].startswith("usage:"):  # argparse: the error line, not the usage
        return next((ln for ln in lines if ": error:" in ln), lines[0])[:160]
    return lines[0][:160]


class Runner:
    def __init__(self, root: Path, work: Path):
        self.root = root
        self.work = work
        self.env = dict(os.environ, PYTHONPATH=str(root))
        self.env.pop("DISPLAY", None)
        self.env.pop("WAYLAND_DISPLAY", None)

    def cli(self, *args, keep=(), made=(), timeout=TIMEOUT, limit_gb=None, sigint_after=None):
        """``made``: outputs a refused command must not leave behind (named if it does)."""
        cmd = [sys.executable, "-m", "fuzzygk.cli", *map(str, args)]
        rc, line, check, dt = self._run(cmd, keep, timeout, limit_gb, sigint_after)
        left = [m for m in made if (self.work / m).exists()]
        if left:
            check = (check + "; " if check else "") + "left " + ", ".join(left)
        return rc, line, check, dt

    def py(self, code: str, keep=(), timeout=TIMEOUT):
        """Python API calls: an InputError is printed as its message (exit 2)."""
        wrapped = (
            "import sys\nfrom fuzzygk.errors import InputError\ntry:\n"
            + "".join(f"    {line}\n" for line in code.split("; "))
            + "except InputError as e:\n    print(f'InputError: {e}')\n    sys.exit(2)\n"
        )
        return self._run([sys.executable, "-c", wrapped], keep, timeout, None, None)

    def _run(self, cmd, keep, timeout, limit_gb, sigint_after):
        before = {str(k): _digest(self.work / k) for k in keep}

        def limits():
            # a job started in the background inherits SIGINT ignored: Ctrl-C as at a terminal
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            if limit_gb:
                import resource

                b = int(limit_gb * 2**30)
                resource.setrlimit(resource.RLIMIT_AS, (b, b))

        t0 = time.monotonic()
        proc = subprocess.Popen(
            cmd,
            cwd=self.work,
            env=self.env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=limits,
        )
        try:
            if sigint_after is not None:
                try:
                    out, err = proc.communicate(timeout=sigint_after)
                except subprocess.TimeoutExpired:
                    proc.send_signal(signal.SIGINT)
                    out, err = proc.communicate(timeout=timeout)
            else:
                out, err = proc.communicate(timeout=timeout)
            rc = proc.returncode
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
            rc = f"timeout {timeout}s"
        dt = time.monotonic() - t0
        lost = [k for k, d in before.items() if d is not None and _digest(self.work / k) != d]
        check = ("LOST " + ", ".join(lost)) if lost else ("kept" if keep else "")
        line = _first_line(err) or _first_line(out)
        return rc, line, check, dt


def rewrite_steps(src: Path, dst: Path, change) -> Path:
    """Copy an MCAP, passing each /planner/steps payload through ``change``."""
    from mcap.reader import make_reader
    from mcap.writer import Writer

    with open(src, "rb") as f, open(dst, "wb") as g:
        r = make_reader(f)
        w = Writer(g)
        w.start()
        schemas, channels = {}, {}
        for schema, channel, msg in r.iter_messages():
            if schema.id not in schemas:
                schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = w.register_channel(
                    channel.topic, channel.message_encoding, schemas[schema.id], channel.metadata
                )
            data = change(msg.data) if channel.topic == "/planner/steps" else msg.data
            w.add_message(channels[channel.id], msg.log_time, data, msg.publish_time)
        w.finish()
    return dst


def foreign_mcap(dst: Path) -> Path:
    """Another program's MCAP: one JSON topic, no planner topics."""
    from mcap.writer import Writer

    with open(dst, "wb") as g:
        w = Writer(g)
        w.start()
        sid = w.register_schema("Other", "jsonschema", b'{"type":"object"}')
        cid = w.register_channel("/other", "json", sid)
        w.add_message(cid, 0, b'{"a": 1}', 0)
        w.finish()
    return dst


def drop_step(data: bytes) -> bytes:
    d = json.loads(data)
    d.pop("step", None)
    return json.dumps(d).encode()


def setup(run: Runner) -> None:
    w = run.work
    shutil.copytree(HERE / "maps", w / "s")
    shutil.copytree(HERE / "data" / "movingai", w / "mai")
    rc = run.cli("plan", "s/env2.yaml", "--rows", "0", "--mcap", "run.mcap", "--no-timings")
    if not (w / "run.mcap").is_file():
        sys.exit(f"setup failed: {rc}")
    shutil.copy(w / "run.mcap", w / "keep.mcap")
    foreign_mcap(w / "foreign.mcap")
    rewrite_steps(w / "run.mcap", w / "nostep.mcap", drop_step)
    rewrite_steps(w / "run.mcap", w / "badjson.mcap", lambda d: b"{not json")
    (w / "empty.mcap").write_bytes(b"")
    (w / "adir").mkdir()
    (w / "afile").write_text("x")
    levels = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for i, c in enumerate("bcdefghi"):
        prev = "abcdefghi"[i]
        levels.append(f"{c}: &{c} [" + ",".join([f"*{prev}"] * 9) + "]")
    levels.append("j: [" + ",".join(["*i"] * 9) + "]")
    bomb = (
        (w / "s" / "env2.yaml")
        .read_text()
        .replace("name: env2", "name: {" + ", ".join(levels) + "}")
    )
    (w / "s" / "bomb.yaml").write_text(bomb)
    big = (w / "s" / "env2.yaml").read_text().replace("env2.png", "big.png")
    (w / "s" / "bigimg.yaml").write_text(big)
    _big_png(w / "s" / "big.png")
    low = (
        (w / "s" / "env2.yaml").read_text().replace("occupied_thresh: 0.65", "occupied_thresh: 0.1")
    )
    (w / "s" / "lowocc.yaml").write_text(low)
    scen = (w / "mai" / "arena2.scen").read_text().splitlines()
    bad = [scen[0]] + [
        "\t".join(p if i not in (2, 3) else str(int(p) * 3) for i, p in enumerate(ln.split("\t")))
        for ln in scen[1:]
    ]
    (w / "mai" / "wrong.scen").write_text("\n".join(bad) + "\n")
    (w / "nothing.yaml").write_text("name: nothing\n")
    import numpy as np

    wall = np.zeros((40, 40), np.uint8)
    wall[:, 20] = 1  # a wall across the map: the goal cannot be reached
    np.save(w / "wall.npy", wall)
    np.save(w / "free.npy", np.zeros((40, 40), np.uint8))


def _big_png(path: Path) -> None:
    """A PNG over Pillow's decompression-bomb limit (2 x 89.5 M pixels), cheap to write."""
    import zlib

    import numpy as np

    w = h = 14000  # 196 M pixels > 2 * MAX_IMAGE_PIXELS
    row = b"\x00" + bytes(w)
    raw = zlib.compress(row * h, 9)
    del row
    import struct

    def chunk(kind, data):
        c = struct.pack(">I", len(data)) + kind + data
        return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", raw) + chunk(b"IEND", b"")
    )
    np.zeros(1)


#: A quick sweep: A* on env1.
BENCH_ENV1 = ("bench", "s/env1.yaml", "--planners", "astar", "--no-progress")
PARAMS = "from fuzzygk.params import PlannerParams; "
ROBOT = (
    "import numpy as np; from fuzzygk.robot import Robot; "
    "KW = dict(width=4, max_speed=2, max_acceleration=1, max_rotation=1); "
)
STRICT = (
    "import json,sys;"
    "d=sys.stdin.read();"
    "json.loads(d,parse_constant=lambda c:(_ for _ in ()).throw(ValueError(c)));"
    "print('strict JSON')"
)


def cases(r: Runner):
    """(number, label, callable returning (rc, line, check, seconds))."""
    plan = ("plan", "s/env2.yaml", "--rows", "0")
    capped = dict(timeout=60, limit_gb=4)  # the 4 GB limit of the bombs

    def cli(num, label, command, *more, note="", **kw):
        """A case that is one fuzzygk command: the words of ``command`` ("plan --x ..."
        plans env2 without printing rows), then ``more``; labelled ``label``, or when that
        is None by ``command`` as written (``note`` after it in parentheses)."""
        words = command.split()
        args = (*plan, *words[1:]) if command.startswith("plan --") else tuple(words)
        if label is None:
            label = command + (f" ({note})" if note else "")
        return num, label, functools.partial(r.cli, *args, *more, **kw)

    yield cli("1a", "plan --mcap <the scenario>", "plan --mcap s/env2.yaml", keep=["s/env2.yaml"])
    yield cli("1b", "plan --plot <the map image>", "plan --plot s/env2.png", keep=["s/env2.png"])
    yield cli("1c", None, "replay run.mcap --rrd run.mcap", keep=["run.mcap"])
    yield cli(
        "2",
        None,
        "plan --mcap keep.mcap --rrd afile/y.rrd",
        note="a file in the way",
        keep=["keep.mcap"],
    )
    yield cli("2b", None, "plan --mcap keep.mcap --rrd nodir/y.rrd")
    yield cli("3a", None, "plan --mcap nodir/x.mcap")
    yield cli("3b", None, "plan --rrd nodir/x.rrd")
    yield cli("3c", None, "plan --mcap /proc/x.mcap", note="unwritable folder")
    yield cli("3d", None, "plan --table adir", note="a folder")
    yield cli("3e", None, "report run.mcap --out afile", note="a file", keep=["afile"])
    yield cli("3f", "report run.mcap --dpi 0", "report run.mcap --out rep0 --dpi 0")
    yield cli(
        "3g",
        "bench s/env1.yaml --out /proc/b.parquet",
        " ".join(BENCH_ENV1),
        "--out",
        "/proc/b.parquet",
    )
    yield cli(
        "4",
        "report foreign.mcap (no steps)",
        "report foreign.mcap --out rep4",
        made=["rep4/path.png"],
    )
    yield cli("5", None, "replay foreign.mcap --rrd out.rrd", made=["out.rrd"])
    yield cli("6a", None, "analyze nostep.mcap", note="no `step`")
    yield cli("6b", None, "replay badjson.mcap --rrd o6.rrd")
    yield cli("6c", "report nostep.mcap", "report nostep.mcap --out rep6", made=["rep6/path.png"])
    long_bench = ("bench", "--planners", "fuzzygk,prm", "--seeds", "200", "--no-progress")
    for num, after in (("7", 5), ("7b", 3), ("7c", 9)):
        ctrl_c = functools.partial(r.cli, *long_bench, sigint_after=after)
        yield num, f"bench, Ctrl-C after {after} s", ctrl_c
    wall = ["wall.npy", "--start", "5", "20", "--goal", "35", "20", "--length", "2"]
    wall += ["--width", "2", "--max-speed", "1", "--max-acceleration", "1", "--json"]
    yield (
        "8a",
        "plan --reactive --json | strict parser",
        lambda: _piped(r, [*plan, "--reactive", "--json"]),
    )
    yield "8b", "guide unreachable --json | strict parser", lambda: _piped(r, ["guide", *wall])
    yield "8c", "plan unreachable --json | strict parser", lambda: _piped(r, ["plan", *wall])
    yield cli("9a", "plan s/bomb.yaml (YAML alias bomb)", "plan s/bomb.yaml --rows 0", **capped)
    yield cli(
        "9b",
        "report run.mcap --dpi 3000 (4 GB limit)",
        "report run.mcap --out rep9 --dpi 3000",
        timeout=90,
        limit_gb=4,
    )
    yield cli(
        "9c",
        "bench --movingai arena2 --scale 100000",
        "bench --movingai mai/arena2.map --scale 100000 --planners astar --no-progress",
        **capped,
    )
    yield cli(
        "9d",
        "plan s/bigimg.yaml (image over Pillow's limit)",
        "plan s/bigimg.yaml --rows 0",
        **capped,
    )
    yield cli("10a", None, "plan --table t.xlsx", made=["t.xlsx"])
    yield "10b", "plan --table t.PARQUET", lambda: _table_kind(r, "t.PARQUET")
    yield (
        "10c",
        "bench --out b.csv",
        lambda: _bench_kind(r, "b.csv"),
    )
    yield cli("10d", None, "analyze run.mcap --out an.txt", made=["an.txt"])

    def accepted(setup, call):  # the call's InputError, else "accepted"
        return r.py(setup + call + "; print('accepted')")

    yield cli("11a", None, "plan --max-steps 0")
    yield cli("11b", None, "plan --max-steps -1")
    yield (
        "11c",
        "PlannerParams(sensor_range=nan)",
        lambda: accepted(PARAMS, "PlannerParams(sensor_range=float('nan'))"),
    )
    yield (
        "11d",
        "PlannerParams(max_steps='10')",
        lambda: accepted(PARAMS, "PlannerParams(max_steps='10')"),
    )
    yield (
        "11e",
        "Robot(length=np.int64(10))",
        lambda: accepted(ROBOT, "Robot(length=np.int64(10), **KW)"),
    )
    yield (
        "11f",
        "Robot(length='10')",
        lambda: accepted(ROBOT, "Robot(length='10', **KW)"),
    )
    two_astar = ("--planners", "astar", "--no-progress", "--count", "2")
    yield cli(
        "12a",
        "bench --movingai arena2, 40 x 40 robot (no usable scenario)",
        "bench --movingai mai/arena2.map --robot-length 40 --robot-width 40",
        *two_astar,
    )
    yield cli(
        "12b",
        "bench --movingai arena2 --scen wrong.scen",
        "bench --movingai mai/arena2.map --scen mai/wrong.scen",
        *two_astar,
    )
    yield cli(
        "13a", "bench --movingai missing.map", "bench --movingai missing.map --planners astar"
    )
    yield cli("13b", None, "plan --max-rotation 360")
    yield cli("13c", "plan (occupied_thresh 0.1 < free_thresh)", "plan s/lowocc.yaml --rows 0")
    yield cli("13d", None, "analyze empty.mcap", note="0 bytes")
    yield cli(
        "13e",
        "report run.mcap --threshold nan",
        "report run.mcap --out rep13 --threshold nan",
        made=["rep13/path.png"],
    )
    slow = ["free.npy", "--start", "5", "5", "--goal", "35", "35", "--length", "2", "--width"]
    slow += ["2", "--max-speed", "0.01", "--max-acceleration", "0.01", "--rows", "0"]
    yield cli("13f", "plan, max speed 0.01 (stall test)", "plan", *slow, timeout=300)


def _piped(r: Runner, args):
    rc, line, check, dt = r.cli(*args)
    cmd = [sys.executable, "-m", "fuzzygk.cli", *args]
    out = subprocess.run(cmd, cwd=r.work, env=r.env, capture_output=True, text=True).stdout
    ok = subprocess.run([sys.executable, "-c", STRICT], input=out, capture_output=True, text=True)
    verdict = "strict JSON" if ok.returncode == 0 else "NOT JSON: " + _first_line(ok.stderr)
    return rc, verdict, check, dt


def _table_kind(r: Runner, name: str):
    rc, line, check, dt = r.cli("plan", "s/env2.yaml", "--rows", "0", "--table", name)
    p = r.work / name
    if p.is_file():
        head = p.read_bytes()[:4]
        line = f"{line} | wrote {'Parquet' if head == b'PAR1' else 'CSV'}"
    return rc, line, check, dt


def _bench_kind(r: Runner, name: str):
    rc, line, check, dt = r.cli(*BENCH_ENV1, "--out", name)
    p = r.work / name
    if p.is_file():
        line = f"wrote {'Parquet' if p.read_bytes()[:4] == b'PAR1' else 'CSV'} to {name}"
    return rc, line, check, dt


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    root = Path(argv[0]).resolve() if argv else HERE
    only = set(argv[1:])
    with tempfile.TemporaryDirectory(prefix="fuzzygk-hostile-") as tmp:
        pristine = Path(tmp) / "pristine"
        pristine.mkdir()
        r = Runner(root, pristine)
        setup(r)
        print(f"# checkout {root}")
        print("case | command | exit | first line | files")
        for i, (num, label, fn) in enumerate(cases(r)):
            if only and num not in only:
                continue
            r.work = Path(tmp) / f"case{i}"  # each case in a fresh copy of the scratch folder
            shutil.copytree(pristine, r.work, symlinks=True)
            rc, line, check, dt = fn()
            print(f"{num} | {label} | {rc} | {line} | {check}", flush=True)
            shutil.rmtree(r.work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
