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
    setup_two(w)


def _big_png(path: Path, side: int = 14000) -> None:
    """A PNG over Pillow's decompression-bomb limit (2 x 89.5 M pixels), cheap to write."""
    import zlib

    import numpy as np

    w = h = side  # 14000: 196 M pixels > 2 * MAX_IMAGE_PIXELS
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
    yield from round_two(r)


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


# -- inputs, devices, studies, sweeps: the second round ----------------------------------------
#: env1's start and goal in the map frame of its bag (1 m cells, origin 0).
BAG_M = ("--start", "10.5", "489.5", "--goal", "490.5", "9.5", "--start-heading", "-30")
#: The smallest real study: one MovingAI entry to train on and one to validate, one trial.
TUNE = (
    "tune", "--movingai", "mai/arena2.map", "--count", "1", "--validation-count", "1",
    "--no-shipped", "--trials", "1", "--no-progress",
)  # fmt: skip
#: A 40 x 40 map with a wall across it: the goal cannot be reached.
WALL = ("wall.npy", "--start", "5", "20", "--goal", "35", "20", "--length", "2", "--width", "2")
WALL += ("--max-speed", "1", "--max-acceleration", "1", "--rows", "0")
BIG = ("--start", "100", "100", "--goal", "1900", "1900", "--length", "4", "--width", "4")
BIG += ("--max-speed", "4", "--max-acceleration", "2", "--rows", "0")


def setup_two(w: Path) -> None:
    """The second round's files: map bags, a cut recording, a 2048-cell map whose goal is
    walled off and one whose goal is not, a report folder."""
    import numpy as np

    from tests.cli.test_outputs_vs_inputs import folder_bag
    from tests.recorders import ros2_maps

    ros2_maps.env1_bag(w / "bag.mcap")
    folder_bag(w / "bag.mcap", w / "bagdir")
    (w / "bag.rrd").symlink_to("bag.mcap")  # the bag under a name --rrd takes
    (w / "meta.rrd").symlink_to("bagdir/metadata.yaml")
    data = (w / "run.mcap").read_bytes()
    (w / "cut.mcap").write_bytes(data[: len(data) // 2])
    bag = (w / "bag.mcap").read_bytes()
    (w / "cutbag.mcap").write_bytes(bag[: len(bag) // 2])
    zero = ros2_maps.occupancy_message([], 0, 0)
    ros2_maps.write_map_mcap(w / "zerobag.mcap", [(0, zero)])
    noturn = ros2_maps.occupancy_message([0] * 100, 10, 10)
    noturn["info"]["origin"]["orientation"] = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 0.0}
    ros2_maps.write_map_mcap(w / "quatbag.mcap", [(0, noturn)])
    big = np.zeros((2048, 2048), np.uint8)
    big[::97, 200:1800] = 1  # long walls with gaps at both ends: a long guide search
    big[1850:1951, 1850] = big[1850:1951, 1950] = 1
    np.save(w / "open2048.npy", big)
    big[1850, 1850:1951] = big[1950, 1850:1951] = 1  # a closed ring round the goal
    np.save(w / "walled2048.npy", big)
    (w / "recs").mkdir()
    for i in range(20):
        shutil.copy(w / "run.mcap", w / "recs" / f"r{i:02d}.mcap")
    _big_png(w / "s" / "huge.png", 20000)
    from fuzzygk.fuzzy import default_rulebase_path

    shutil.copy(default_rulebase_path(), w / "rb.toml")
    (w / "s" / "huge.yaml").write_text(
        (w / "s" / "env2.yaml").read_text().replace("env2.png", "huge.png")
    )


def _special(path: Path) -> str:
    """What stands at ``path``: 'char device', 'FIFO', 'regular file' or 'nothing'."""
    import stat

    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return "nothing"
    if stat.S_ISCHR(mode):
        return "char device"
    return "FIFO" if stat.S_ISFIFO(mode) else "regular file" if stat.S_ISREG(mode) else "other"


def _onto_special(r: Runner, kind: str, option: str, name: str):
    """plan with ``option`` naming a FIFO or a character device (a copy of /dev/null)."""
    import stat

    p = r.work / name
    if kind == "fifo":
        os.mkfifo(p)
    else:
        os.mknod(p, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    rc, line, check, dt = r.cli("plan", "s/env2.yaml", "--rows", "0", option, name, timeout=60)
    after = _special(p)
    check = f"still a {after}" if after != "regular file" else f"LOST {name}: now a regular file"
    p.unlink(missing_ok=True)
    return rc, line, check, dt


def _immutable(r: Runner, name: str, folder: bool):
    """chattr +i on ``name`` (a folder, or a file): read-only even for root."""
    p = r.work / name
    p.mkdir() if folder else p.write_text("keep me\n")
    subprocess.run(["chattr", "+i", str(p)], check=True)
    return p


def _mutable(p: Path):
    subprocess.run(["chattr", "-i", str(p)], check=False)


def _in_immutable(r: Runner, name: str, args, folder=True, keep=()):
    p = _immutable(r, name, folder)
    try:
        return r.cli(*args, keep=keep)
    finally:
        _mutable(p)


def _report_onto_input(r: Runner, *names):
    """report of recordings (copies of run.mcap) whose names are among its outputs."""
    for name in names:
        (r.work / name).parent.mkdir(parents=True, exist_ok=True)
        if not (r.work / name).exists():
            shutil.copy(r.work / "run.mcap", r.work / name)
    return r.cli("report", *names, "--out", "D", keep=names)


def _report_twice(r: Runner):
    """report six recordings into a folder, then again with Ctrl-C in the middle: the folder
    is the first report whole, or the second."""
    recs = [f"recs/r{i:02d}.mcap" for i in range(6)]
    r.cli("report", *recs, "--out", "rep")
    before = {p: _digest(p) for p in (r.work / "rep").rglob("*") if p.is_file()}
    rc, line, check, dt = r.cli("report", *recs, "--out", "rep", "--dpi", "60", sigint_after=4)
    after = {p: _digest(p) for p in (r.work / "rep").rglob("*") if p.is_file()}
    changed = [p for p in before if after.get(p) != before[p]]
    whole = not changed or len(changed) == len(before)
    extra = [p.name for p in r.work.iterdir() if p.name.startswith(("rep.", ".rep"))]
    check = ("whole" if whole else f"MIXED: {len(changed)} of {len(before)} files new") + (
        f"; left {', '.join(extra)}" if extra else ""
    )
    return rc, line, check, dt


def _failed_run_kept(r: Runner):
    """A run that fails its plan after a good one: the good recording stays."""
    r.cli("plan", "s/env2.yaml", "--rows", "0", "--mcap", "good.mcap")
    shutil.copy(r.work / "good.mcap", r.work / "good.orig")
    rc, line, check, dt = r.cli("plan", *WALL, "--mcap", "good.mcap")
    same = _digest(r.work / "good.mcap") == _digest(r.work / "good.orig")
    return rc, line, "kept" if same else "LOST good.mcap (replaced by the failed plan's)", dt


#: A sweep of many runs: a Ctrl-C lands in the middle.
LONG_BENCH = ("bench", "--movingai", "mai/den312d.map", "--scale", "4", "--count", "1000")
LONG_BENCH += ("--planners", "astar,fuzzygk", "--seeds", "1", "--no-progress", "--out", "lb")
SLOW = ("free.npy", "--start", "5", "5", "--goal", "35", "35", "--length", "2", "--width", "2")
SLOW += ("--max-speed", "0.01", "--max-acceleration", "0.01", "--rows", "0")


def _partial_kept(r: Runner):
    """A plan stopped with Ctrl-C keeps its recording as o/r.mcap.partial; the next run
    with the same --mcap must not delete it."""
    rc1, line1, _, _ = r.cli("plan", *SLOW, "--mcap", "o/r.mcap", sigint_after=6)
    kept = sorted(p.name for p in (r.work / "o").iterdir()) if (r.work / "o").is_dir() else []
    digests = {k: _digest(r.work / "o" / k) for k in kept}
    rc, line, check, dt = r.cli("plan", "s/env2.yaml", "--rows", "0", "--mcap", "o/r.mcap")
    lost = [k for k, d in digests.items() if _digest(r.work / "o" / k) != d]
    check = f"first: {rc1}, kept {', '.join(kept) or 'nothing'}; "
    check += ("LOST " + ", ".join(lost)) if lost else "kept"
    return rc, line, check, dt


def _partial_named(r: Runner):
    """A plan whose folder turns read-only while it records: exit 3, and the message names
    the .partial it keeps."""
    (r.work / "o").mkdir()
    cmd = [sys.executable, "-m", "fuzzygk.cli", "plan", *SLOW]
    t0 = time.monotonic()
    p = subprocess.Popen([*cmd, "--mcap", "o/r.mcap"], cwd=r.work, env=r.env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    time.sleep(3)
    subprocess.run(["chattr", "+i", str(r.work / "o")], check=True)
    try:
        out, err = p.communicate(timeout=3 * TIMEOUT)
    finally:
        _mutable(r.work / "o")
    line = _first_line(err) or _first_line(out)
    kept = sorted(q.name for q in (r.work / "o").iterdir())
    named = bool(kept) and all(k in err for k in kept)
    check = f"kept {', '.join(kept) or 'nothing'}; {'named' if named else 'NOT named'}"
    return p.returncode, line, check, time.monotonic() - t0


def _silent_server(http: bool):
    """A TCP server on 127.0.0.1 that accepts and says nothing (or answers HTTP junk)."""
    import socket
    import threading

    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(8)
    held = []

    def serve():
        while True:
            try:
                c, _ = s.accept()
            except OSError:
                return
            held.append(c)
            if http:
                try:
                    c.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
                except OSError:
                    pass

    threading.Thread(target=serve, daemon=True).start()
    return s, f"tcp://127.0.0.1:{s.getsockname()[1]}"


def _scheduler(r: Runner, http: bool, *command):
    s, address = _silent_server(http)
    try:
        return r.cli(*command, "--scheduler", address, timeout=150)
    finally:
        s.close()


def _two_benches(r: Runner):
    """Two bench --out DIR at once: the rows read back hold each run once."""
    cmd = [sys.executable, "-m", "fuzzygk.cli", "bench", "--planners", "astar,prm", "--seeds"]
    cmd += ["3", "--no-progress", "--out", "dup"]
    t0 = time.monotonic()
    procs = [
        subprocess.Popen(cmd, cwd=r.work, env=r.env, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
        for _ in range(2)
    ]  # fmt: skip
    outs = [p.communicate(timeout=TIMEOUT) for p in procs]
    dt = time.monotonic() - t0
    import polars as pl

    files = sorted((r.work / "dup").rglob("*.parquet"))
    rows = pl.concat([pl.read_parquet(f) for f in files]) if files else pl.DataFrame()
    dup = rows.height - rows["key"].n_unique() if "key" in rows.columns else 0
    codes = "/".join(str(p.returncode) for p in procs)
    line = next((_first_line(e) for _, e in outs if _first_line(e)), "")
    return codes, line, f"{rows.height} rows, {dup} duplicate", dt


def _tune_two_counts(r: Runner):
    """A study resumed with another case count."""
    store = ("--storage", "sqlite:///st.db")
    r.cli(*TUNE, *store)
    more = [a if a != "1" or i != 4 else "2" for i, a in enumerate(TUNE)]
    return r.cli(*more, *store)


def _two_tunes(r: Runner):
    """Two tune processes on one study at once: how many trials the study holds."""
    cmd = [sys.executable, "-m", "fuzzygk.cli", *TUNE, "--storage", "sqlite:///st2.db"]
    t0 = time.monotonic()
    procs = [
        subprocess.Popen(cmd, cwd=r.work, env=r.env, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
        for _ in range(2)
    ]  # fmt: skip
    outs = [p.communicate(timeout=TIMEOUT) for p in procs]
    dt = time.monotonic() - t0
    probe = (
        "import optuna,collections;optuna.logging.set_verbosity(0);"
        "s=optuna.load_study(study_name='fuzzygk-tune',storage='sqlite:///st2.db');"
        "p=collections.Counter(str(sorted(t.params.items())) for t in s.trials);"
        "print(len(s.trials),'trials,',sum(v-1 for v in p.values()),'repeated')"
    )
    held = subprocess.run([sys.executable, "-c", probe], cwd=r.work, env=r.env,
                          capture_output=True, text=True)  # fmt: skip
    codes = "/".join(str(p.returncode) for p in procs)
    added = " / ".join(
        next((ln for ln in o.splitlines() if "trial" in ln), "?")[:60] for o, _ in outs
    )
    return codes, added, (held.stdout.strip() or _first_line(held.stderr)), dt


def _killed_tune(r: Runner):
    """A tune killed with SIGKILL mid-trial, then resumed: no trial stays RUNNING."""
    cmd = [sys.executable, "-m", "fuzzygk.cli", *TUNE, "--storage", "sqlite:///k.db"]
    cmd[cmd.index("--trials") + 1] = "100000"
    p = subprocess.Popen(cmd, cwd=r.work, env=r.env, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)  # fmt: skip
    time.sleep(8)
    p.kill()
    p.wait()
    rc, line, check, dt = r.cli(*TUNE, "--storage", "sqlite:///k.db")
    probe = (
        "import optuna;optuna.logging.set_verbosity(0);"
        "s=optuna.load_study(study_name='fuzzygk-tune',storage='sqlite:///k.db');"
        "print(sum(t.state.name=='RUNNING' for t in s.trials),'RUNNING')"
    )
    held = subprocess.run([sys.executable, "-c", probe], cwd=r.work, env=r.env,
                          capture_output=True, text=True)  # fmt: skip
    return rc, line, held.stdout.strip() or _first_line(held.stderr), dt


def _dask_ctrl_c(r: Runner):
    """A Dask bench stopped with Ctrl-C: exit 130, one line, no lock files left in TMPDIR."""
    tmp = r.work / "tmp"
    tmp.mkdir()
    env = r.env
    r.env = dict(env, TMPDIR=str(tmp))
    try:
        rc, line, check, dt = r.cli(*LONG_BENCH, "--workers", "2", sigint_after=20, timeout=90)
    finally:
        r.env = env
    locks = [p.name for p in tmp.rglob("*.dirlock")]
    return rc, line, f"{len(locks)} dirlock left" if locks else "no dirlock left", dt


def _lines_of(r: Runner, *args, sigint_after=None):
    """Exit code and the number of lines on stderr (one expected), tracebacks counted."""
    cmd = [sys.executable, "-m", "fuzzygk.cli", *map(str, args)]
    t0 = time.monotonic()

    def ctrl_c_as_at_a_terminal():
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    p = subprocess.Popen(cmd, cwd=r.work, env=r.env, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True,
                         preexec_fn=ctrl_c_as_at_a_terminal)  # fmt: skip
    try:
        out, err = p.communicate(timeout=sigint_after)
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=TIMEOUT)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    tb = sum("Traceback" in ln for ln in lines)
    return (
        p.returncode,
        _first_line(err),
        f"{len(lines)} stderr lines, {tb} tracebacks",
        (time.monotonic() - t0),
    )


def _resume_over(r: Runner, damage: str):
    """bench --out DIR, one part file damaged, bench --out DIR again."""
    r.cli(*BENCH_ENV1, "--out", "res")
    part = sorted((r.work / "res").rglob("*.parquet"))[0]
    if damage == "truncated":
        part.write_bytes(part.read_bytes()[:40])
    elif damage == "empty":
        part.write_bytes(b"")
    else:  # a foreign Parquet file beside the parts
        import polars as pl

        part = part.with_name("theirs.parquet")
        pl.DataFrame({"x": [1, 2]}).write_parquet(part)
    digest = _digest(part)
    rc, line, check, dt = r.cli(*BENCH_ENV1, "--out", "res")
    kept = _digest(part) == digest or any(
        _digest(p) == digest for p in r.work.rglob("*") if p.is_file()
    )
    return rc, line, "kept" if kept else f"LOST {part.name}", dt


def _to_full(r: Runner, *args):
    cmd = [sys.executable, "-m", "fuzzygk.cli", *map(str, args)]
    t0 = time.monotonic()
    with open("/dev/full", "w") as full:
        p = subprocess.run(cmd, cwd=r.work, env=r.env, stdout=full, stderr=subprocess.PIPE,
                           text=True, timeout=TIMEOUT)  # fmt: skip
    tb = "Traceback" in p.stderr or "Exception ignored" in p.stderr
    n = len([ln for ln in p.stderr.splitlines() if ln.strip()])
    return (
        p.returncode,
        _first_line(p.stderr),
        f"{n} stderr lines{', traceback' if tb else ''}",
        (time.monotonic() - t0),
    )


def _guide_ctrl_c(r: Runner):
    """Ctrl-C 3 s into a long guide search: seconds from the signal to the exit."""
    rc, line, check, dt = r.cli("guide", "open2048.npy", *BIG[:-2], sigint_after=3)
    return rc, line, f"stopped {max(dt - 3, 0):.1f} s after Ctrl-C", dt


def round_two(r: Runner):
    """Inputs, devices, studies, sweeps: each case numbered by its class (L data loss,
    H hang, W wrong result, T traceback, M message) and the item of the list it comes from."""

    def cli(num, command, *more, **kw):
        return (
            num,
            command + (" " + " ".join(more) if more else ""),
            functools.partial(r.cli, *command.split(), *more, **kw),
        )

    p = "plan s/env2.yaml --rows 0"
    yield cli("L1a", "plan bag.mcap", *BAG_M, "--mcap", "bag.mcap", keep=["bag.mcap"])
    yield cli("L1b", "plan bag.mcap", *BAG_M, "--rrd", "bag.rrd", keep=["bag.mcap"])
    yield cli(
        "L1c", "plan bagdir", *BAG_M, "--mcap", "bagdir/bagdir.mcap", keep=["bagdir/bagdir.mcap"]
    )
    yield cli("L1d", "plan bagdir", *BAG_M, "--rrd", "meta.rrd", keep=["bagdir/metadata.yaml"])
    for num, kind, opt, name in (
        ("L2a", "device", "--mcap", "null.mcap"),
        ("L2b", "fifo", "--rrd", "fifo.rrd"),
        ("L2c", "device", "--table", "null.csv"),
        ("L2d", "fifo", "--plot", "fifo.png"),
    ):
        label = f"plan {opt} <a {'FIFO' if kind == 'fifo' else 'character device'}>"
        yield num, label, functools.partial(_onto_special, r, kind, opt, name)
    yield cli("L3a", " ".join(TUNE), "--out", "mai/arena2.map", keep=["mai/arena2.map"])
    yield (
        "L3b",
        "tune --storage sqlite:///st.db --out st.db",
        lambda: (
            r.cli(*TUNE, "--storage", "sqlite:///st.db"),
            r.cli(*TUNE, "--storage", "sqlite:///st.db", "--out", "st.db", keep=["st.db"]),
        )[1],
    )
    yield cli("L3c", " ".join(TUNE), "--rule-base", "rb.toml", "--out", "rb.toml",
              keep=["rb.toml"])  # fmt: skip
    yield (
        "L4a",
        "report D/report.html run.mcap --out D (a recording named report.html)",
        lambda: _report_onto_input(r, "D/report.html", "run.mcap"),
    )
    yield (
        "L4b",
        "report D/run.mcap D/run/speed.png --out D (a recording named speed.png)",
        lambda: _report_onto_input(r, "D/run.mcap", "D/run/speed.png"),
    )
    yield "L5", "report 6 recordings --out rep, Ctrl-C after 4 s", lambda: _report_twice(r)
    yield (
        "L6",
        "plan <walled goal> --mcap good.mcap (a good one there)",
        lambda: _failed_run_kept(r),
    )
    yield "L7", "plan --mcap o/r.mcap, Ctrl-C, then again", lambda: _partial_kept(r)
    yield "H8a", "bench --scheduler <silent server>", lambda: _scheduler(r, False, *BENCH_ENV1)
    yield "H8b", "tune --scheduler <silent server>", lambda: _scheduler(r, False, *TUNE)
    yield "H8c", "bench --scheduler <HTTP server>", lambda: _scheduler(r, True, *BENCH_ENV1)
    yield cli("H9", "plan walled2048.npy", *BIG, timeout=150, limit_gb=4)
    yield cli("H10", " ".join(BENCH_ENV1), "--workers", "1000000000", timeout=90, limit_gb=4)
    yield "H11", "guide open2048.npy, Ctrl-C after 3 s", lambda: _guide_ctrl_c(r)
    yield "W12", "two bench --out dup at once", lambda: _two_benches(r)
    yield "W13a", "tune resumed with --count 2", lambda: _tune_two_counts(r)
    yield "W13b", "two tune on one study at once", lambda: _two_tunes(r)
    rob = ("bench", "s/env1.yaml", "--robustness", "--no-progress")
    yield cli("W14", " ".join(rob), "--start-speed", "-3")
    for num, cmd in (
        ("W15a", "explain run.mcap --step 5 --threshold 2"),
        ("W15b", "explain run.mcap --step 5 --threshold nan"),
        ("W15c", "explain run.mcap --step 5 --threshold -1"),
        ("W15d", "analyze run.mcap --threshold 1.5"),
        ("W15e", "analyze run.mcap --threshold inf"),
    ):
        yield cli(num, cmd)
    yield "W16a", "plan --mcap o/r.mcap, its folder made read-only", lambda: _partial_named(r)
    yield "W16b", "bench --workers 2, Ctrl-C after 20 s (TMPDIR)", lambda: _dask_ctrl_c(r)
    yield "W16c", "tune SIGKILLed, then resumed", lambda: _killed_tune(r)
    yield (
        "T17a",
        "tune --out ro/best.toml (immutable folder)",
        lambda: _in_immutable(r, "ro", (*TUNE, "--out", "ro/best.toml")),
    )
    yield cli("T17b", " ".join(TUNE), "--out", "adir")
    yield (
        "T17c",
        "tune --out best.toml (immutable file)",
        lambda: _in_immutable(
            r, "best.toml", (*TUNE, "--out", "best.toml"), folder=False, keep=["best.toml"]
        ),
    )
    yield cli("T17d", " ".join(TUNE), "--out", "afile/best.toml")
    for num, store in (
        ("T18a", "bogus://x"),
        ("T18b", "tune/plain.db"),
        ("T18c", "postgresql://u@127.0.0.1:1/x"),
        ("T18d", "sqlite:///nodir/st.db"),
        ("T18f", "sqlite:///s/env2.yaml"),
    ):
        yield cli(num, " ".join(TUNE), "--storage", store, keep=["s/env2.yaml"])
    yield (
        "T18e",
        "tune --storage sqlite:///ro/st.db (immutable folder)",
        lambda: _in_immutable(r, "ro", (*TUNE, "--storage", "sqlite:///ro/st.db")),
    )
    for num, address in (
        ("T19a", "tcp://127.0.0.1:1"),
        ("T19b", "::::"),
        ("T19c", "tcp://10.255.255.1:8786"),
    ):
        yield cli(num, " ".join(BENCH_ENV1), "--scheduler", address, timeout=150)
    for num, damage in (("T20a", "truncated"), ("T20b", "empty"), ("T20c", "foreign")):
        label = f"bench --out res, resumed over a {damage} part file"
        yield num, label, functools.partial(_resume_over, r, damage)
    yield cli("T21a", "explain run.mcap --step 99999999999999999999999")
    yield cli("T21b", "replay run.mcap --rrd o.rrd --steps 1:99999999999999999999999")
    yield cli("T21c", "explain foreign.mcap --step 1")
    yield cli("T21d", "replay foreign.mcap --rrd f.rrd", made=["f.rrd"])
    yield cli("T21e", "report foreign.mcap --out repf", made=["repf"])
    yield cli("T22a", " ".join(TUNE), "--seed", "-5")
    yield cli("T22b", " ".join(rob), "--heading-seed", "-1")
    yield cli("T22c", "plan bag.mcap", *BAG_M, "--map-time", "nan")
    yield cli("T22d", p, "--max-speed", "1e300")
    yield (
        "T23a",
        "plan --ros2-bag ro/b (immutable folder)",
        lambda: _in_immutable(
            r, "ro", ("plan", "s/env2.yaml", "--rows", "0", "--ros2-bag", "ro/b")
        ),
    )
    yield cli("T23b", p, "--ros2-bag", "afile/b")
    yield cli("T23c", p, "--ros2-bag", "x", "--mcap", "x", made=["x"])
    yield "T24a", "plan --json > /dev/full", lambda: _to_full(r, "plan", "s/env2.yaml", "--json")
    yield (
        "T24b",
        "explain --json > /dev/full",
        lambda: _to_full(r, "explain", "run.mcap", "--step", "5", "--json"),
    )
    yield "T24c", "analyze > /dev/full", lambda: _to_full(r, "analyze", "run.mcap")
    yield (
        "T25a",
        "tune, Ctrl-C after 6 s",
        lambda: _lines_of(r, *TUNE[:-3], "--trials", "100000", "--no-progress", sigint_after=6),
    )
    yield "T25b", "bench --workers 2, Ctrl-C after 20 s", lambda: _lines_of(
        r, *LONG_BENCH, "--workers", "2", sigint_after=20
    )  # fmt: skip
    recs = [f"recs/r{i:02d}.mcap" for i in range(20)]
    for delay in (0.5, 1.0, 1.5):
        yield (
            f"T25c@{delay}",
            f"analyze 20 recordings, Ctrl-C after {delay} s",
            (functools.partial(_lines_of, r, "analyze", *recs, sigint_after=delay)),
        )
    yield (
        "T26",
        "python -m fuzzygk.recorders.ros2_info cutbag.mcap",
        lambda: r._run([sys.executable, "-m", "fuzzygk.recorders.ros2_info", "cutbag.mcap"],
                       (), TIMEOUT, None, None),
    )  # fmt: skip
    yield cli("M27a", p, "--mcap", "o27/r.txt", made=["o27/r.txt"])
    yield cli("M27b", p, "--rrd", "r.mcap", made=["r.mcap"])
    yield cli("M27c", " ".join(TUNE), "--out", "best.json", made=["best.json"])
    yield cli("M28", "analyze run.mcap --rows -1")
    yield cli("M29a", "plan zerobag.mcap --start 1 1 --goal 2 2")
    yield cli("M29b", "plan quatbag.mcap --start 1 1 --goal 2 2")
    yield cli("M29c", "plan s")
    yield cli("M29d", "plan s/huge.yaml --rows 0", timeout=60, limit_gb=4)
    yield cli("M29e", "plan", *WALL, "--reactive")
    yield cli("M29f", "analyze cut.mcap")
    yield cli("M29g", "replay cut.mcap --rrd cut.rrd")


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
