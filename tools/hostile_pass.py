"""A fresh hostile pass: every command used as a careless and hostile user would, as root.

Run from the repository root::

    python -m tools.hostile_pass                  # every case, 2 at a time
    python -m tools.hostile_pass --only P --jobs 1   # the cases whose id starts with P

Each case runs ``python -m fuzzygk.cli ...`` (or ``fuzzygk.recorders.ros2_info``, or a short
snippet of the Python API) in a fresh copy of a scratch folder that holds copies of the
shipped maps, MovingAI maps and scenario lists, recordings, a rosbag2 bag, damaged rule
bases, maps and scenario files, odd file names, links, FIFOs and device nodes. It prints one
row per case, ``id | command | exit | first line | verdict``, then the count of each verdict,
and exits 1 when a case lost data, hung or printed a traceback.

Verdicts, the first that applies:

- ``data loss``: a file the user had (any file of the scratch folder that is not an output
  the case names, and every FIFO, device or file the case guards) is changed or gone, or a
  device of ``/dev`` is no longer one;
- ``hang``: no exit within the case's timeout (120 s; 30 s for a FIFO or an endless device
  given as an input, which a refusal answers at once);
- ``traceback``: ``Traceback`` or ``Exception ignored`` on stdout or stderr;
- ``wrong exit``: an exit code the table (``fuzzygk.exitcodes``) does not give for the case
  (0 done, 1 no path, 2 usage or bad input, 3 an output cannot be written, 130 interrupted;
  a SIGTERM may end a command by its signal);
- ``unclear``: an exit 2 or 3 whose first line does not name the file, field or option at
  fault;
- ``wrong result``: a check after the case failed (stdout is not strict JSON, an output two
  runs wrote at once does not read back, a resumed sweep holds a run twice);
- ``fine``.

Ctrl-C and SIGTERM go to the command's process group at a delay drawn from ``--seed``; the
slow cases (Dask clusters, interrupted sweeps and studies) are marked ``[slow]`` in the row
and skipped with ``--quick``. Tools may import the tests' helpers; tests never import tools.
"""

from __future__ import annotations

import argparse
import os
import random
import re
import shlex
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from tests import hostile_cases as hc

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT = 120
QUICK_TIMEOUT = 30  # a FIFO or endless device as an input: a refusal is immediate
OUT_FLAGS = {
    "--mcap",
    "--rrd",
    "--plot",
    "--table",
    "--out",
    "--markdown",
    "--ros2-bag",
    "--failures",
}
SPECIALS = ("fifo", "null", "full", "zero")  # made in each case's folder (mknod as root)
DEVICES = {"/dev/null": (1, 3), "/dev/full": (1, 7), "/dev/zero": (1, 5)}
BAD = ("data loss", "hang", "traceback")
VERDICTS = ("data loss", "hang", "traceback", "wrong exit", "unclear", "fine")


@dataclass
class Case:
    id: str
    argv: list[str]  # after ``python``
    expect: set[int]
    label: str = ""
    keep: tuple[str, ...] = ()  # guarded even when named as an output (folders: all inside)
    names: tuple[str, ...] = ()  # one of them must be in the first line of an exit 2 or 3
    timeout: float = TIMEOUT
    stdout: str | None = None  # redirect stdout to this path (relative to the folder)
    stdin: bytes | None = None
    sig: tuple[int, float] | None = None  # (signal, after seconds)
    prep: object = None  # callable(work) run in the case's folder first
    post: object = None  # callable(work, results) -> (verdict or None, note)
    together: int = 1  # copies run at once
    slow: bool = False
    outputs: tuple[str, ...] = field(default=())

    def __post_init__(self):
        if not self.label:
            self.label = " ".join(shlex.quote(a) for a in self.shown())
        outs = [
            self.argv[i + 1]
            for i, a in enumerate(self.argv[:-1])
            if a in OUT_FLAGS or (a == "--storage" and self.argv[i + 1].startswith("sqlite:"))
        ]
        self.outputs = tuple(o.removeprefix("sqlite:///") for o in outs) + self.outputs

    def shown(self):
        a = self.argv
        if a[:2] == ["-m", "fuzzygk.cli"]:
            return ["fuzzygk", *a[2:]]
        if a[:2] == ["-m", "fuzzygk.recorders.ros2_info"]:
            return ["ros2_info", *a[2:]]
        return ["python", *a]


# ---------------------------------------------------------------- the scratch folder


def _snapshot(work: Path) -> dict[str, tuple]:
    snap = {}
    for dirpath, dirnames, filenames in os.walk(work):
        for name in filenames + dirnames:
            p = Path(dirpath, name)
            rel = str(p.relative_to(work))
            st = p.lstat()
            if stat.S_ISREG(st.st_mode):
                snap[rel] = ("file", hc._digest(p) if st.st_size < 64 * 2**20 else st.st_size)
            elif stat.S_ISLNK(st.st_mode):
                snap[rel] = ("link", os.readlink(p))
            elif stat.S_ISDIR(st.st_mode):
                snap[rel] = ("dir",)
            else:
                snap[rel] = ("special", stat.S_IFMT(st.st_mode), st.st_rdev)
    return snap


def _under(rel: str, tops) -> bool:
    return any(rel == t or rel.startswith(t.rstrip("/") + "/") for t in tops)


def _lost(before, after, case: Case) -> list[str]:
    outs = [os.path.normpath(o) for o in case.outputs if not os.path.isabs(o)]
    keep = [os.path.normpath(k) for k in case.keep]
    lost = []
    for rel, what in before.items():
        if what[0] == "dir":
            continue
        guarded = what[0] == "special" or _under(rel, keep) or not _under(rel, outs)
        if guarded and after.get(rel) != what:
            lost.append(rel)
    for dev, (major, minor) in DEVICES.items():
        st = os.lstat(dev) if os.path.lexists(dev) else None
        if st is None or not stat.S_ISCHR(st.st_mode):
            lost.append(dev)
            _restore_device(dev, major, minor)
    return lost


def _restore_device(dev, major, minor):
    try:
        if os.path.lexists(dev):
            os.unlink(dev)
        os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(major, minor))
        os.chmod(dev, 0o666)
    except OSError as e:
        print(f"# could not restore {dev}: {e}", file=sys.stderr)


def _specials(work: Path) -> None:
    os.mkfifo(work / "fifo")
    for name, dev in (("null", "/dev/null"), ("full", "/dev/full"), ("zero", "/dev/zero")):
        try:
            os.mknod(work / name, 0o666 | stat.S_IFCHR, os.stat(dev).st_rdev)
        except OSError:  # not root: a symlink to the device stands in
            os.symlink(dev, work / name)
    os.link(work / "s/env1.yaml", work / "hard.yaml")  # copytree does not keep hard links
    os.link(work / "run.mcap", work / "hard.mcap")


def _write(path: Path, data) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(data, str):
        path.write_text(data)
    else:
        path.write_bytes(data)


def setup(work: Path) -> None:
    """The pristine folder: tests.hostile_cases' (maps, recordings, damaged MCAPs) and more."""
    r = hc.Runner(ROOT, work)
    hc.setup(r)
    rng = random.Random(27)
    junk = bytes(rng.randrange(256) for _ in range(4096))
    env1 = (work / "s/env1.yaml").read_text()
    png = (work / "s/env1.png").read_bytes()
    run = (work / "run.mcap").read_bytes()

    # odd names: spaces, unicode, a leading dash, a very long name
    for name in ("my map ü.yaml", "-dash.yaml", "L" * 200 + ".yaml", "地图.yaml"):
        _write(work / "s" / name, env1)
    _write(work / "-run.mcap", run)
    _write(work / "rec ü.mcap", run)
    for d in ("a", "b"):
        _write(work / d / "run.mcap", run)
    _write(work / "trunc.mcap", run[: len(run) // 2])
    _write(work / "junk.mcap", junk)
    _write(work / "junk.bin", junk)
    (work / "empty").write_bytes(b"")
    os.symlink("s/env1.yaml", work / "link.yaml")
    os.symlink("s/env1.png", work / "link.png")
    os.symlink("run.mcap", work / "link.mcap")
    os.symlink("nowhere/x.mcap", work / "dangling.mcap")
    os.symlink("loop2.yaml", work / "loop1.yaml")
    os.symlink("loop1.yaml", work / "loop2.yaml")
    os.symlink("s", work / "linkdir")
    (work / "ro").mkdir()
    _write(work / "ro" / "old.txt", "user file")
    os.chmod(work / "ro", 0o555)
    _write(work / "mine" / "notes.txt", "the user's notes")
    _write(work / "mine" / "results.parquet", junk)

    # scenario YAMLs beside env1.png
    y = {
        "res0": env1.replace("resolution: 1.0", "resolution: 0"),
        "resnan": env1.replace("resolution: 1.0", "resolution: .nan"),
        "origin2": env1.replace("origin: [0.0, 0.0, 0.0]", "origin: [0.0, 0.0]"),
        "negate2": env1.replace("negate: 0", "negate: 2"),
        "imgmissing": env1.replace("image: env1.png", "image: nope.png"),
        "imgself": env1.replace("image: env1.png", "image: imgself.yaml"),
        "imgzero": env1.replace("image: env1.png", "image: /dev/zero"),
        "imgdir": env1.replace("image: env1.png", "image: ."),
        "imgjunk": env1.replace("image: env1.png", "image: ../junk.bin"),
        "startstr": env1.replace("start: [10, 10]", "start: ab"),
        "startoob": env1.replace("start: [10, 10]", "start: [99999, 99999]"),
        "start3": env1.replace("start: [10, 10]", "start: [10, 10, 10]"),
        "startgoal": env1.replace("goal: [490, 490]", "goal: [10, 10]"),
        "robotneg": env1.replace("length: 10", "length: -1"),
        "robotnone": env1.replace("robot: {", "robotx: {"),
        "speednan": env1.replace("start_speed: 4", "start_speed: .nan"),
        "headinginf": env1.replace("start_heading_deg: 60", "start_heading_deg: .inf"),
        "dupkey": env1 + "start: [20, 20]\n",
        "list": "- a\n- b\n",
        "pyobj": "!!python/object/apply:os.system ['echo PWNED']\n",
        "deep": "a: " + "[" * 20000 + "]" * 20000 + "\n",
        "tab": env1.replace("resolution:", "\tresolution:"),
        "empty": "",
        "junk": junk,
        "bigint": env1.replace("resolution: 1.0", "resolution: " + "9" * 5000),
    }
    for name, text in y.items():
        _write(work / "s" / f"{name}.yaml", text)
    _write(work / "s" / "trunc.png", png[: len(png) // 2])
    _write(work / "s" / "zero.png", b"")
    _write(work / "s" / "fake.png", "not a png\n")
    _write(work / "s" / "png.npy", png)
    import numpy as np

    np.save(work / "obj.npy", np.array([[None, 1]], dtype=object))
    np.save(work / "n3d.npy", np.zeros((4, 4, 4), np.uint8))
    np.save(work / "nan.npy", np.full((40, 40), np.nan))
    np.save(work / "empty.npy", np.zeros((0, 0), np.uint8))
    np.save(work / "one.npy", np.zeros((1, 1), np.uint8))
    hdr = np.lib.format
    with open(work / "lie.npy", "wb") as f:  # a header of 10^10 cells, 16 bytes of data
        hdr.write_array_header_1_0(
            f, {"descr": "|u1", "fortran_order": False, "shape": (100000, 100000)}
        )
        f.write(bytes(16))

    # MovingAI maps and scenario lists
    mai = (work / "mai/random-32-32-10.map").read_text()
    scen = (work / "mai/random-32-32-10.scen").read_text()
    m = {
        "hneg": mai.replace("height 32", "height -1"),
        "w0": mai.replace("width 32", "width 0"),
        "huge": "type octile\nheight 100000\nwidth 100000\nmap\n" + "." * 100 + "\n",
        "trunc": mai[: len(mai) // 2],
        "typex": mai.replace("type octile", "type hexagonal"),
        "crlf": mai.replace("\n", "\r\n"),
        "junk": junk,
        "empty": "",
        "rowlong": mai.replace("map\n", "map\n" + "." * 40 + "\n", 1),
    }
    for name, text in m.items():
        _write(work / "mai" / f"bad-{name}.map", text)
    lines = scen.splitlines()
    sc = {
        "empty": "",
        "junk": junk,
        "v2": scen.replace("version 1", "version 2"),
        "neg": "\n".join(
            [lines[0]] + ["\t".join(["0", "x.map", "32", "32", "-5", "-5", "7", "18", "13"])]
        ),
        "nan": "\n".join([lines[0]] + [ln.rsplit("\t", 1)[0] + "\tnan" for ln in lines[1:]]),
        "fields": "\n".join([lines[0]] + [ln.split("\t", 3)[-1] for ln in lines[1:]]),
        "header": "\n".join(lines[1:]),
    }
    for name, text in sc.items():
        _write(work / "mai" / f"bad-{name}.scen", text)

    # rule bases
    base = (ROOT / "fuzzygk/fuzzy/rulebase.toml").read_text()
    first = "params = [0.0, 0.0, 1.0, 2.5]"
    cut = base.index("[[rules]]")
    rb = {
        "ok": base,
        "empty": "",
        "junk": junk,
        "syntax": base.replace("[system]", "[[[system"),
        "half": base[: len(base) // 2],
        "nan": base.replace(first, "params = [nan, 0.0, 1.0, 2.5]", 1),
        "inf": base.replace(first, "params = [0.0, 0.0, 1.0, inf]", 1),
        "term": base.replace('then = "straight"', 'then = "sideways"', 1),
        "input": base.replace("HE is zero AND", "XX is zero AND", 1),
        "dup": base + '\n[system]\nand = "min"\n',
        "strparams": base.replace(first, 'params = ["0", "0", "1", "2.5"]', 1),
        "unsorted": base.replace(first, "params = [2.5, 1.0, 0.0, 0.0]", 1),
        "huge": base.replace("universe = [0.0, 6.0]", "universe = [0.0, 1e308]", 1),
        "norules": base[:cut],
        "samples0": base.replace("samples = 121", "samples = 0", 1),
        "samplesbig": base.replace("samples = 121", "samples = 1000000000", 1),
        "andx": base.replace('and = "min"', 'and = "product"'),
        "unicode": base.replace('name = "R01"', 'name = "R01 ü 規則"'),
        "deep": "a = " + "[" * 5000 + "]" * 5000 + "\n",
    }
    for name, text in rb.items():
        _write(work / "rb" / f"{name}.toml", text)
    _write(work / "rb" / "bom.toml", b"\xef\xbb\xbf" + base.encode())
    _write(work / "rb" / "latin1.toml", base.encode() + b"# caf\xe9\n")

    # a rosbag2 bag (the plan of env1 written as one) and damaged ones
    r.cli("plan", "s/env1.yaml", "--rows", "0", "--ros2-bag", "bag", "--no-timings")
    if not (work / "bag/metadata.yaml").is_file():
        sys.exit("setup failed: no rosbag2 bag")
    for d in ("bagtrunc", "bagmeta", "bagzero", "bagmetaonly"):
        shutil.copytree(work / "bag", work / d)
    data = (work / "bag/bag.mcap").read_bytes()
    (work / "bagtrunc/bag.mcap").write_bytes(data[: len(data) // 2])
    (work / "bagmeta/metadata.yaml").write_bytes(junk)
    (work / "bagzero/bag.mcap").write_bytes(b"")
    (work / "bagmetaonly/bag.mcap").unlink()
    (work / "bagempty").mkdir()
    # the tune study a later case resumes
    r.cli(*TUNE[2:], "--storage", "sqlite:///study.db", "--out", "tuned.toml", timeout=300)


# ---------------------------------------------------------------- running a case


def _first(out: str, err: str) -> str:
    return hc._first_line(err) or hc._first_line(out)


def _spawn(case: Case, work: Path, env):
    stdout = subprocess.PIPE
    fh = None
    if case.stdout:
        fh = open(case.stdout if os.path.isabs(case.stdout) else work / case.stdout, "w")
        stdout = fh
    proc = subprocess.Popen(
        [sys.executable, *case.argv],
        cwd=work,
        env=env,
        stdin=subprocess.PIPE if case.stdin is not None else subprocess.DEVNULL,
        stdout=stdout,
        stderr=subprocess.PIPE,
        start_new_session=True,  # a process group: Ctrl-C reaches the workers, as at a terminal
    )
    return proc, fh


def _wait(proc, fh, case: Case):
    result = {}

    def talk():
        out, err = proc.communicate(input=case.stdin)
        result["out"] = (out or b"").decode(errors="replace")
        result["err"] = (err or b"").decode(errors="replace")

    t = threading.Thread(target=talk, daemon=True)
    t0 = time.monotonic()
    t.start()
    if case.sig:
        sig, after = case.sig
        t.join(after)
        if t.is_alive():
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                pass
    t.join(max(0.0, case.timeout - (time.monotonic() - t0)))
    rc = None
    if t.is_alive():
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        t.join(10)
        rc = "timeout"
    else:
        # the workers of a Dask cluster: none may outlive the command
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    if fh:
        fh.close()
    rc = rc or proc.returncode
    return rc, result.get("out", ""), result.get("err", ""), time.monotonic() - t0


def run_case(case: Case, pristine: Path, tmp: Path, env) -> tuple[str, str, str, str]:
    work = tmp / f"case-{case.id}"
    shutil.copytree(pristine, work, symlinks=True)
    os.chmod(work / "ro", 0o555)
    _specials(work)
    if case.prep:
        case.prep(work)
    before = _snapshot(work)
    procs = [_spawn(case, work, env) for _ in range(case.together)]
    results = [_wait(p, fh, case) for p, fh in procs]
    after = _snapshot(work)
    lost = _lost(before, after, case)
    rcs = [r[0] for r in results]
    texts = [r[1] + r[2] for r in results]
    # the row shows the process that answered unexpectedly, else one that did not succeed
    shown = next((r for r in results if r[0] not in case.expect), None)
    shown = shown or next((r for r in results if r[0] != 0), results[0])
    line = _first(shown[1], shown[2])
    note = ""
    verdict = "fine"
    if lost:
        verdict = "data loss"
        note = "lost " + ", ".join(lost[:4])
    elif "timeout" in rcs:
        verdict = "hang"
        note = f"no exit in {case.timeout:.0f} s"
    elif any("Traceback" in t or "Exception ignored" in t for t in texts):
        verdict = "traceback"
        for t in texts:
            tb = [ln for ln in t.splitlines() if ln.strip()]
            for i, ln in enumerate(tb):
                if ln.startswith(("Traceback", "Exception ignored")):
                    tail = next(
                        (x for x in tb[i + 1 :] if not x.startswith((" ", "Traceback"))), ln
                    )
                    note = tail.strip()[:140]
                    break
            if note:
                break
    elif any(rc not in case.expect for rc in rcs):
        verdict = "wrong exit"
        note = "expected " + "/".join(map(str, sorted(case.expect)))
    elif case.names and any(rc in (2, 3) for rc in rcs):
        low = line.lower()
        if not any(n.lower() in low for n in case.names):
            verdict = "unclear"
            note = "names none of " + ", ".join(case.names)
    elif any(rc in (2, 3) for rc in rcs) and not line:
        verdict = "unclear"
        note = "no message"
    if case.post and verdict == "fine":
        v, n = case.post(work, results)
        if v:
            verdict, note = v, n
    shutil.rmtree(work, ignore_errors=True)
    rc_text = "/".join(str(r) for r in rcs)
    if verdict != "fine" and note:
        verdict = f"{verdict} ({note})"
    return case.label + (" [slow]" if case.slow else ""), rc_text, line, verdict


# ---------------------------------------------------------------- the cases

CLI = ["-m", "fuzzygk.cli"]
INFO = ["-m", "fuzzygk.recorders.ros2_info"]
PLAN1 = "plan s/env1.yaml --rows 0"
BENCH1 = "bench s/env1.yaml --planners astar --no-progress"
BENCHM = "bench --movingai mai/random-32-32-10.map --planners astar --count 2 --no-progress"
TUNE = [
    *CLI,
    "tune",
    "--movingai",
    "mai/random-32-32-10.map",
    "--no-shipped",
    "--count",
    "1",
    "--validation-count",
    "1",
    "--trials",
    "1",
    "--no-progress",
]
TUNE_S = " ".join(TUNE[2:])
BAGP = "plan bag --start 10 10 --goal 490 490 --units cells --length 10 --width 10 --rows 0"
OK, NOPATH, USAGE, NOOUT, INT = 0, 1, 2, 3, 130


def _codes(expect) -> set[int]:
    if isinstance(expect, int):
        return {expect}
    return set(expect)


def cases(seed: int):
    rng = random.Random(seed)
    out: list[Case] = []

    def c(cid, expect, command, *more, names=(), **kw):
        """One fuzzygk command: ``command`` split as a shell would, then ``more``."""
        argv = [*CLI, *shlex.split(command), *map(str, more)]
        out.append(Case(cid, argv, _codes(expect), names=tuple(names), **kw))

    def info(cid, expect, *args, names=(), **kw):
        out.append(Case(cid, [*INFO, *map(str, args)], _codes(expect), names=names, **kw))

    def api(cid, expect, code, label, names=(), types=False, **kw):
        """``types``: a TypeError or AttributeError for an argument of the wrong type is
        Python's convention, not a defect (exit 2 with its message)."""
        extra = (
            "except (TypeError, AttributeError) as e:\n"
            "    print(f'{type(e).__name__}: {e}', file=sys.stderr)\n    sys.exit(2)\n"
            if types
            else ""
        )
        wrapped = (
            "import sys, math\nimport numpy as np\nimport fuzzygk\n"
            "from fuzzygk.errors import InputError\ntry:\n"
            + "".join(f"    {ln}\n" for ln in code.split("; "))
            + "except InputError as e:\n    print(f'InputError: {e}', file=sys.stderr)\n"
            "    sys.exit(2)\n" + extra
        )
        out.append(Case(cid, ["-c", wrapped], _codes(expect), label=label, names=names, **kw))

    def ctrl_c(cid, command, lo, hi, expect=(0, 1, 130), **kw):
        """0 or 1: the command ended before the signal; else 130 ("interrupted")."""
        after = round(rng.uniform(lo, hi), 2)
        c(
            cid,
            expect,
            command,
            sig=(signal.SIGINT, after),
            label=f"{command} (Ctrl-C at {after} s)",
            **kw,
        )

    def sigterm(cid, command, lo, hi, **kw):
        after = round(rng.uniform(lo, hi), 2)
        c(
            cid,
            (0, 1, -15, 143, 130),
            command,
            sig=(signal.SIGTERM, after),
            label=f"{command} (SIGTERM at {after} s)",
            **kw,
        )

    # ------------------------------------------------------------ guide
    g = "guide s/env1.yaml"
    c("G01", OK, g)
    c("G02", OK, f"{g} --json", post=_strict_json)
    c("G03", OK, f"{g} --plot g.svg")
    c("G04", OK, f"{g} --plot g.pdf --zoom")
    c("G05", USAGE, f"{g} --plot g.gif", names=("gif", "suffix", "plot"))
    c("G06", USAGE, f"{g} --plot s/env1.yaml", names=("env1.yaml",))
    c("G07", USAGE, f"{g} --plot link.png", names=("link.png", "env1.png"))
    c("G08", OK, f"{g} --full-graph --zoom")
    c("G09", USAGE, f"{g} --max-cells 10", names=("cells",))
    c("G10", USAGE, f"{g} --max-cells -1", names=("max-cells",))
    c("G11", USAGE, f"{g} --max-cells nan", names=("max-cells",))
    c("G12", USAGE, f"{g} --length nan", names=("length",))
    c("G13", USAGE, f"{g} --length inf", names=("length",))
    c("G14", USAGE, f"{g} --width 0", names=("width",))
    c("G15", USAGE, f"{g} --max-speed=-3", names=("max-speed", "max_speed", "-3"))
    c("G16", USAGE, f"{g} --goal-radius nan", names=("goal", "radius"))
    c("G17", USAGE, f"{g} --turn-at-max-speed 1e400", names=("turn",))
    c("G18", USAGE, f"{g} --min-speed 100", names=("min", "speed"))
    c("G19", USAGE, f"{g} --start 1e20 1e20", names=("start",))
    c("G20", USAGE, f"{g} --start nan nan", names=("start",))
    c(
        "G21",
        (1, 2),
        "guide wall.npy --start 5 20 --goal 35 20 --length 2 --width 2 --max-speed 1"
        " --max-acceleration 1",
    )
    c("G22", USAGE, "guide s/env1.yaml --map-time 5", names=("map-time", "bag"))
    c("G23", OK, "guide -- s/-dash.yaml")
    c("G24", OK, "guide './s/my map ü.yaml'")
    c("G25", OK, "guide s/地图.yaml --plot 'out dir/图 ü.png'")
    c("G26", OK, "guide " + "s/" + "L" * 200 + ".yaml")
    c("G27", NOOUT, f"{g} --plot " + "P" * 300 + ".png", names=("long", "P" * 20))
    c("G28", NOOUT, f"{g} --json", stdout="full", names=("stdout", "space", "write"))
    c("G29", NOOUT, f"{g}", stdout="/dev/full", names=("stdout", "space", "write"))
    c("G30", USAGE, "guide --start 1 2 s/env1.yaml --start", names=("start",))

    # ------------------------------------------------------------ plan: inputs
    p = PLAN1
    c("P01", OK, f"{p} --rows 5")
    c("P02", USAGE, f"{p} --rows -5", names=("rows",))
    c("P03", (0, 2), f"{p} --rows 99999999999999999999")
    c("P04", OK, "plan s/env1.yaml --rows 99999")
    c("P05", OK, f"{p} --json", post=_strict_json)
    c("P06", (0, 1), "plan s/env3.yaml --rows 0 --reactive")
    c("P07", USAGE, "plan missing.yaml", names=("missing.yaml",))
    c("P08", USAGE, "plan empty", names=("empty",))
    c("P09", USAGE, "plan junk.bin", names=("junk.bin",))
    c("P10", USAGE, "plan zero", names=("zero",), timeout=QUICK_TIMEOUT)
    c("P11", USAGE, "plan fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("P12", USAGE, "plan /dev/zero --start 1 1 --goal 2 2", names=("zero",), timeout=QUICK_TIMEOUT)
    c("P13", USAGE, "plan loop1.yaml", names=("loop",))
    c("P14", USAGE, "plan dangling.mcap --start 1 1 --goal 2 2", names=("dangling",))
    c("P15", USAGE, "plan linkdir", names=("linkdir", "folder", "directory"))
    # the image is named relative to the YAML as given (map_server's rule): not found here
    c("P16", USAGE, "plan link.yaml --rows 0", names=("env1.png",))
    c("P17", USAGE, "plan hard.yaml --rows 0", names=("env1.png",))
    for i, name in enumerate(
        [
            "res0",
            "resnan",
            "origin2",
            "negate2",
            "imgmissing",
            "imgself",
            "imgdir",
            "imgjunk",
            "startstr",
            "startoob",
            "start3",
            "robotneg",
            "speednan",
            "headinginf",
            "list",
            "pyobj",
            "deep",
            "empty",
            "junk",
            "bigint",
        ]
    ):
        field_names = {
            "res0": "resolution",
            "resnan": "resolution",
            "origin2": "origin",
            "negate2": "negate",
            "imgmissing": "nope.png",
            "imgself": "imgself",
            "imgdir": "imgdir",
            "imgjunk": "junk.bin",
            "startstr": "start",
            "startoob": "start",
            "start3": "start",
            "robotneg": "length",
            "speednan": "start_speed",
            "headinginf": "heading",
            "bigint": "resolution",
        }
        c(
            f"P2{i:02d}",
            USAGE,
            f"plan s/{name}.yaml --rows 0",
            names=(field_names.get(name, f"{name}.yaml"),),
        )
    c("P40", USAGE, "plan s/imgzero.yaml --rows 0", names=("zero", "image"), timeout=QUICK_TIMEOUT)
    c("P41", (0, 2), "plan s/tab.yaml --rows 0", names=("tab.yaml",))
    c("P42", (0, 2), "plan s/dupkey.yaml --rows 0", names=("start", "dupkey"))
    c("P43", (0, 1, 2), "plan s/startgoal.yaml --rows 0")
    c("P44", (0, 1, 2), "plan s/robotnone.yaml --rows 0", names=("robot",))
    c("P45", USAGE, "plan s/trunc.png --start 10 10 --goal 490 490", names=("trunc.png",))
    c("P46", USAGE, "plan s/zero.png --start 10 10 --goal 490 490", names=("zero.png",))
    c("P47", USAGE, "plan s/fake.png --start 10 10 --goal 490 490", names=("fake.png",))
    c("P48", USAGE, "plan s/png.npy --start 10 10 --goal 490 490", names=("png.npy",))
    c("P49", OK, "plan s/env1.png --start 10 10 --goal 490 490 --length 10 --width 10 --rows 0")
    npy = "--start 0 0 --goal 1 1 --length 1 --width 1 --rows 0"
    for i, name in enumerate(["obj", "n3d", "nan", "empty", "lie"]):
        c(
            f"P5{i}",
            USAGE,
            f"plan {name}.npy {npy}",
            names=(f"{name}.npy",),
            timeout=QUICK_TIMEOUT if name == "lie" else TIMEOUT,
        )
    c("P55", (0, 1, 2), f"plan one.npy {npy}")
    c("P56", OK, "plan s/env1.yaml --start 20 20 --rows 0")
    c("P57", USAGE, "plan s/env1.png --goal 5 5", names=("start",))

    # plan: numbers
    for i, (flag, value, name) in enumerate(
        [
            ("--length", "1e300", "length"),
            ("--length", "-0.0", "length"),
            ("--max-speed", "1e308", "speed"),
            ("--max-speed", "inf", "speed"),
            ("--max-speed", "nan", "speed"),
            ("--max-acceleration", "0", "acceleration"),
            ("--max-acceleration", "-1e-300", "acceleration"),
            ("--max-rotation", "0", "rotation"),
            ("--max-rotation", "1e-300", "rotation"),
            ("--max-rotation", "nan", "rotation"),
            ("--goal-radius", "0", "radius"),
            ("--goal-radius", "-1", "radius"),
            ("--min-speed", "-1", "speed"),
            ("--turn-at-max-speed", "nan", "turn"),
            ("--max-steps", "1e3", "max-steps"),
            ("--max-steps", "0x10", "max-steps"),
            ("--rows", "nan", "rows"),
            ("--width", "1e400", "width"),
        ]
    ):
        c(f"P6{i:02d}", (1, 2), f"{p} {flag}={value}", names=(name,))
    c("P80", (0, 1, 2), f"{p} --goal-radius 1e9", names=("goal-radius",))
    c("P81", (0, 1, 2), f"{p} --max-rotation 1e-9", names=("rotation",))
    c("P82", NOPATH, f"{p} --max-steps 1")
    c("P83", (0, 1, 2), f"{p} --max-steps 99999999999999999999", names=("max_steps",))
    c("P84", USAGE, "plan s/env1.yaml --start-speed -1 --rows 0", names=("speed",))
    c("P85", (0, 2), "plan s/env1.yaml --start-heading nan --rows 0", names=("heading",))
    c("P86", (0, 2), "plan s/env1.yaml --units m --rows 0", names=("units",))
    c("P87", USAGE, "plan s/env1.yaml --start 10 10 --goal 9999 9999 --rows 0", names=("goal",))
    c("P88", USAGE, "plan s/env1.yaml --start -5 -5 --goal 490 490 --rows 0", names=("start",))
    c("P89", (0, 1), f"{p} --reactive --max-steps 5")

    # plan: outputs
    c("Q01", OK, f"{p} --table t.csv --mcap o.mcap --rrd o.rrd --plot o.svg")
    c("Q02", OK, f"{p} --table t.parquet --mcap 'out ü/my run.mcap'")
    c("Q03", USAGE, f"{p} --table t.txt", names=("t.txt", "suffix"))
    c("Q04", USAGE, f"{p} --mcap o", names=("suffix", "mcap"))
    c("Q05", (0, 2), f"{p} --mcap O.MCAP")
    c("Q06", USAGE, f"{p} --mcap x.mcap --table x.mcap", names=("x.mcap",))
    c("Q07", USAGE, f"{p} --plot x.png --rrd ./x.png", names=("x.png",))
    c("Q08", USAGE, f"{p} --mcap fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("Q09", USAGE, f"{p} --rrd null", names=("null",), timeout=QUICK_TIMEOUT)
    c("Q10", (2, 3), f"{p} --table full", names=("full",), timeout=QUICK_TIMEOUT)
    c("Q11", (2, 3), f"{p} --plot zero", names=("zero", "suffix"), timeout=QUICK_TIMEOUT)
    c("Q12", USAGE, f"{p} --mcap hard.yaml", names=("hard.yaml", "env1.yaml", "suffix"))
    c("Q13", OK, f"{p} --mcap hard.mcap")  # a link of a file that is no input
    c("Q14", USAGE, f"{p} --plot link.png", names=("link.png", "env1.png"))
    c("Q15", USAGE, f"{p} --mcap link.yaml", names=("link.yaml", "suffix"))
    c("Q16", (0, 3), f"{p} --mcap dangling.mcap", names=("dangling",))
    c("Q17", NOOUT, f"{p} --mcap /sys/x.mcap", names=("/sys",))
    c("Q18", OK, f"{p} --mcap ro/x.mcap", keep=("ro/old.txt",))
    c("Q19", NOOUT, f"{p} --mcap afile/x.mcap", names=("afile",))
    c("Q20", (2, 3), f"{p} --mcap adir", names=("adir",))
    c("Q21", NOOUT, f"{p} --mcap " + "M" * 300 + ".mcap", names=("long", "M" * 20))
    c("Q22", OK, f"{p} --mcap " + "M" * 240 + ".mcap")
    c("Q23", USAGE, f"{p} --table s/env1.png", names=("env1.png",))
    c("Q24", USAGE, f"{p} --plot s/env1.png", names=("env1.png",))
    c("Q25", (0, 2), f"{p} --mcap -run.mcap", names=("--mcap",))
    c("Q26", OK, f"{p} --mcap keep.mcap --no-timings", post=_valid_mcap("keep.mcap"))
    c("Q27", NOOUT, f"{p} --json", stdout="full")
    c("Q28", NOOUT, f"{p} --rows 5", stdout="/dev/full")
    c(
        "Q29",
        (1, 2),
        f"{p} --max-steps 1 --mcap keep.mcap",
        keep=("keep.mcap",),
        label=f"{p} --max-steps 1 --mcap keep.mcap (a failing plan, a good file)",
    )
    c("Q30", OK, f"{p} --rrd linkdir/new.rrd")
    c("Q31", USAGE, f"{p} --mcap linkdir/env1.yaml", names=("env1.yaml",))
    c("Q32", (0, 2, 3), f"{p} --mcap 'bad\nname.mcap'")

    # plan: rule bases
    for i, name in enumerate(
        [
            "empty",
            "junk",
            "syntax",
            "half",
            "nan",
            "inf",
            "term",
            "input",
            "dup",
            "strparams",
            "unsorted",
            "huge",
            "norules",
            "samples0",
            "andx",
            "deep",
            "latin1",
        ]
    ):
        c(f"R{i:02d}", USAGE, f"{p} --rule-base rb/{name}.toml", names=(f"{name}.toml",))
    c("R20", OK, f"{p} --rule-base rb/ok.toml")
    c("R21", (0, 2), f"{p} --rule-base rb/bom.toml", names=("bom.toml",))
    c("R22", (0, 2), f"{p} --rule-base rb/unicode.toml --mcap u.mcap", names=("unicode.toml",))
    c("R23", USAGE, f"{p} --rule-base rb/samplesbig.toml", names=("samples",), timeout=60)
    c("R24", USAGE, f"{p} --rule-base missing.toml", names=("missing.toml",))
    c("R25", USAGE, f"{p} --rule-base rb", names=("rb",))
    c("R26", USAGE, f"{p} --rule-base zero", names=("zero",), timeout=QUICK_TIMEOUT)
    c("R27", USAGE, f"{p} --rule-base fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("R28", USAGE, f"{p} --reactive --rule-base rb/term.toml", names=("term.toml",))
    c("R29", USAGE, f"{p} --rule-base rb/ok.toml --mcap rb/ok.toml", names=("ok.toml", "suffix"))

    # rules check / show
    for i, name in enumerate(
        [
            "empty",
            "junk",
            "syntax",
            "nan",
            "term",
            "norules",
            "deep",
            "latin1",
            "samples0",
            "strparams",
        ]
    ):
        c(f"RC{i:02d}", USAGE, f"rules check rb/{name}.toml --samples 50", names=(f"{name}.toml",))
        c(f"RS{i:02d}", USAGE, f"rules show rb/{name}.toml", names=(f"{name}.toml",))
    c("RC20", OK, "rules check --samples 50")
    c("RC21", OK, "rules check rb/ok.toml --samples 50 --json", post=_strict_json)
    c("RC22", USAGE, "rules check --samples 0", names=("samples",))
    c("RC23", USAGE, "rules check --samples -1", names=("samples",))
    c("RC24", USAGE, "rules check --samples 50 --tolerance nan", names=("tolerance",))
    c("RC25", USAGE, "rules check --samples 50 --tolerance -1", names=("tolerance",))
    c("RC26", (0, 2), "rules check --samples 50 --tolerance inf", names=("tolerance",))
    c("RC27", (0, 2), "rules check --samples 50 --seed -1", names=("seed",))
    c("RC28", USAGE, "rules check --samples 50 --seed 1e30", names=("seed",))
    c("RC29", USAGE, "rules check missing.toml", names=("missing.toml",))
    c("RC30", USAGE, "rules check fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("RC31", USAGE, "rules check zero", names=("zero",), timeout=QUICK_TIMEOUT)
    c("RC32", NOOUT, "rules check --samples 50 --json", stdout="full")
    c("RC33", USAGE, "rules check rb/samplesbig.toml --samples 10", names=("samples",), timeout=60)
    c("RC34", (0, 1, 2), "rules check rb/huge.toml --samples 50", names=("huge.toml",))
    c("RS20", OK, "rules show")
    c("RS21", NOOUT, "rules show", stdout="/dev/full")
    c("RS22", USAGE, "rules show rb", names=("rb",))
    c("RS23", USAGE, "rules show rb/a.toml rb/b.toml")
    c("RS24", USAGE, "rules", names=("check", "show", "command"))
    c("RS25", USAGE, "rules frob", names=("frob",))

    # ------------------------------------------------------------ rosbag2 inputs and outputs
    b = BAGP
    c("B01", OK, b)
    c("B02", OK, b.replace("plan bag ", "plan bag/bag.mcap "))
    c("B03", USAGE, f"{b} --map-topic /nope", names=("/nope",))
    c("B04", USAGE, f"{b} --map-time -1", names=("map-time", "t = -1"))
    c("B05", USAGE, f"{b} --map-time inf", names=("map-time",))
    c("B06", (0, 2), f"{b} --map-time 1e300", names=("map-time",))
    c("B07", (0, 2), b.replace("--units cells", "--units m"), names=("start",))
    c("B08", USAGE, f"{b} --start-heading inf", names=("heading",))
    c("B09", USAGE, f"{b} --start-speed nan", names=("speed",))
    c("B10", USAGE, b.replace("plan bag ", "plan bagtrunc "), names=("bagtrunc",))
    c("B11", USAGE, b.replace("plan bag ", "plan bagmeta "), names=("metadata", "bagmeta"))
    c("B12", USAGE, b.replace("plan bag ", "plan bagzero "), names=("bagzero",))
    c("B13", USAGE, b.replace("plan bag ", "plan bagmetaonly "), names=("bagmetaonly",))
    c("B14", USAGE, b.replace("plan bag ", "plan bagempty "), names=("bagempty",))
    c("B15", USAGE, "plan bag --rows 0", names=("start",))
    c("B16", USAGE, f"{b} --ros2-bag bag", keep=("bag",), names=("bag",))
    c("B17", USAGE, f"{b} --table bag/metadata.yaml", keep=("bag",), names=("metadata",))
    c("B18", USAGE, f"{b} --plot bag/bag.mcap", keep=("bag",), names=("bag.mcap",))
    c("B19", (0, 2, 3), f"{PLAN1} --ros2-bag s", keep=("s",), names=("s",))
    c("B20", (0, 2, 3), f"{PLAN1} --ros2-bag mine", keep=("mine",), names=("mine",))
    c("B21", (2, 3), f"{PLAN1} --ros2-bag afile", names=("afile",))
    c("B22", OK, f"{PLAN1} --ros2-bag 'new bag ü'")
    c("B23", (2, 3), f"{PLAN1} --ros2-bag null", names=("null",), timeout=QUICK_TIMEOUT)
    c("B24", (0, 3), f"{PLAN1} --ros2-bag ro/bag", keep=("ro",))
    c("B25", USAGE, "guide bag --rows 0")
    c("B26", OK, "guide bag --start 10 10 --goal 490 490 --units cells --length 10 --width 10")
    c("B27", USAGE, "replay bag/bag.mcap --rrd x.rrd", names=("bag.mcap",))
    c("B28", USAGE, "analyze bag/bag.mcap", names=("bag.mcap",))
    c("B29", USAGE, "explain bag/bag.mcap --step 1", names=("bag.mcap",))
    c("B30", USAGE, "report bag/bag.mcap --out rb1", names=("bag.mcap",))
    c("B31", USAGE, "bench bag --planners astar --no-progress", names=("bag",))
    info("I01", OK, "bag")
    info("I02", OK, "bag/bag.mcap")
    info("I03", (0, 2), "run.mcap")
    info("I04", USAGE, "bagempty", names=("bagempty",))
    info("I05", USAGE, "missing", names=("missing",))
    info("I06", USAGE, "bagzero", names=("bagzero", "bag.mcap"))
    info("I07", USAGE, "bagmeta", names=("bagmeta", "metadata"))
    info("I08", USAGE, "junk.mcap", names=("junk.mcap",))
    info("I09", USAGE, "zero", names=("zero",), timeout=QUICK_TIMEOUT)
    info("I10", USAGE, "fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    info("I11", (0, 3), "bag", stdout="full")
    info("I12", USAGE, "bagmetaonly", names=("bagmetaonly", "bag.mcap"))
    info("I13", USAGE, names=("bag",))

    # ------------------------------------------------------------ MovingAI
    mp = "--start 3 3 --goal 28 28 --length 1 --width 1 --rows 0"
    c("M01", (0, 1), f"plan mai/random-32-32-10.map {mp}")
    c("M02", USAGE, "plan mai/random-32-32-10.map --rows 0", names=("start",))
    for i, name in enumerate(["hneg", "w0", "huge", "trunc", "typex", "junk", "empty", "rowlong"]):
        c(f"M1{i}", USAGE, f"plan mai/bad-{name}.map {mp}", names=(f"bad-{name}.map",), timeout=60)
    c("M20", (0, 1, 2), f"plan mai/bad-crlf.map {mp}", names=("crlf",))
    c("M21", USAGE, f"plan mai/random-32-32-10.scen {mp}", names=("scen",))
    for i, name in enumerate(["empty", "junk", "v2", "neg", "nan", "fields", "header"]):
        c(f"M3{i}", USAGE, f"{BENCHM} --scen mai/bad-{name}.scen", names=(f"bad-{name}.scen",))
    c("M40", USAGE, f"{BENCHM} --scen mai/arena2.scen", names=("arena2",))
    c("M41", USAGE, f"{BENCHM} --scale 0", names=("scale",))
    c("M42", USAGE, f"{BENCHM} --scale -2", names=("scale",))
    c("M43", USAGE, f"{BENCHM} --scale nan", names=("scale",))
    c("M44", USAGE, f"{BENCHM} --scale 1e9", names=("scale", "cells"), timeout=60)
    c("M45", OK, f"{BENCHM} --scale auto")
    c("M46", USAGE, f"{BENCHM} --count 0", names=("count",))
    c("M47", USAGE, f"{BENCHM} --count -3", names=("count",))
    c(
        "M48",
        (0, 2),
        BENCHM.replace("--count 2", "--count 1000000000"),
        names=("count",),
        label="bench --movingai random-32-32-10 --count 1e9 (bounded by the .scen)",
    )
    c(
        "M49",
        USAGE,
        "bench --movingai mai/random-32-32-10.scen --planners astar",
        names=("scen", "map"),
    )
    c("M50", USAGE, f"{BENCHM} --scen fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c(
        "M51",
        USAGE,
        "bench --movingai zero --planners astar",
        names=("zero",),
        timeout=QUICK_TIMEOUT,
    )
    c("M52", USAGE, f"{BENCHM} --robot-length nan", names=("length",))
    c("M53", USAGE, f"{BENCHM} --robot-width -1", names=("width",))
    c("M54", USAGE, f"{BENCHM} --max-rotation inf", names=("rotation",))
    c("M55", (0, 1), f"{BENCHM} --start-heading goal")
    c("M56", USAGE, f"{BENCHM} --start-heading sideways", names=("heading", "sideways"))
    c("M57", USAGE, f"{BENCHM} --start-heading nan", names=("heading",))
    c("M58", USAGE, f"{BENCHM} --start-speed inf", names=("speed",))
    c("M59", USAGE, f"{BENCHM} --heading-seed 1e30", names=("seed",))
    c("M60", (0, 2), f"{BENCHM} --split validation")

    # ------------------------------------------------------------ bench
    bn = BENCH1
    c("N01", OK, "bench --list-planners")
    c("N02", USAGE, f"{bn} --planners nope", names=("nope",))
    c("N03", USAGE, "bench s/env1.yaml --planners '' --no-progress", names=("planners",))
    c("N04", (0, 2), "bench s/env1.yaml --planners astar,astar --no-progress")
    c("N05", USAGE, f"{bn} --seeds 0", names=("seeds",))
    c("N06", USAGE, f"{bn} --seeds -1", names=("seeds",))
    c("N07", USAGE, f"{bn} --time-repeats 0", names=("repeats",))
    c("N08", USAGE, f"{bn} --time-repeats nan", names=("repeats",))
    c("N09", OK, f"{bn} --out r.parquet --markdown r.md")
    c("N10", OK, f"{bn} --out 'out ü/r.csv'")
    c("N11", USAGE, f"{bn} --out r.json", names=("r.json", "suffix"))
    c("N12", USAGE, f"{bn} --out s/env1.yaml", names=("env1.yaml",))
    c("N13", USAGE, f"{bn} --markdown s/env1.yaml", names=("env1.yaml",))
    c("N14", (0, 2), f"{bn} --out mine", keep=("mine",), names=("mine",))
    c(
        "N15",
        (2, 3),
        f"{bn} --out fifo.parquet --markdown fifo",
        names=("fifo",),
        timeout=QUICK_TIMEOUT,
    )
    c("N16", (2, 3), f"{bn} --markdown full", names=("full",), timeout=QUICK_TIMEOUT)
    c("N17", (2, 3), f"{bn} --out null", names=("null",), timeout=QUICK_TIMEOUT)
    c("N18", (2, 3), f"{bn} --failures afile", names=("afile",))
    c("N19", (0, 2), f"{bn} --failures s", keep=("s",))
    c("N20", USAGE, f"{bn} --workers 0", names=("workers",))
    c("N21", USAGE, f"{bn} --workers -4", names=("workers",))
    c("N22", USAGE, f"{bn} --scheduler ''", names=("scheduler",))
    c("N23", USAGE, f"{bn} --scheduler tcp://", names=("scheduler",), timeout=60)
    c("N24", USAGE, f"{bn} --scheduler tcp://256.0.0.1:1", names=("scheduler", "256"), timeout=60)
    c(
        "N25",
        USAGE,
        f"{bn} --workers 2 --scheduler tcp://127.0.0.1:1",
        names=("scheduler", "workers"),
    )
    c("N26", USAGE, f"{bn} --rule-base rb/half.toml", names=("half.toml",))
    c("N27", USAGE, "bench s --planners astar --no-progress", names=("s",))
    c(
        "N28",
        USAGE,
        "bench mai/random-32-32-10.map --planners astar --no-progress",
        names=("random-32-32-10.map",),
    )
    c(
        "N29",
        (0, 2),
        "bench s/env1.yaml s/env1.yaml --planners astar --no-progress",
        names=("env1",),
    )
    c(
        "N30",
        (0, 2),
        "bench s/env1.yaml link.yaml --planners astar --no-progress",
        names=("env1", "link"),
    )
    c(
        "N31",
        USAGE,
        "bench --robustness --start-speed nan s/env1.yaml --no-progress",
        names=("speed",),
    )
    c("N32", (0, 1), "bench --robustness s/env1.yaml --no-progress --heading-seed 3")
    c("N33", NOOUT, f"{bn} --out /sys/r.parquet", names=("/sys",))
    c("N34", (0, 2), f"{bn} --out r.parquet --markdown r.parquet", names=("r.parquet",))
    c("N35", (0, 3), f"{bn}", stdout="full")
    c("N36", OK, f"{bn} --out rdir", post=_rerun_same(f"{bn} --out rdir"))
    c("N37", (0, 2), f"{bn} --out mine/results.parquet", keep=("mine/notes.txt",))
    c("N38", USAGE, f"{bn} --ompl-time -1", names=("ompl",))
    c("N39", OK, f"{bn} --workers 2 --out wdir", slow=True, timeout=TIMEOUT)

    # ------------------------------------------------------------ tune
    t = TUNE_S
    c("T01", OK, f"{t} --out tt.toml", post=_rules_ok("tt.toml"))
    c("T02", USAGE, f"{t} --trials 0", names=("trials",))
    c("T03", USAGE, f"{t} --trials -1", names=("trials",))
    c("T04", USAGE, f"{t} --fraction 0", names=("fraction",))
    c("T05", USAGE, f"{t} --fraction 2", names=("fraction",))
    c("T06", USAGE, f"{t} --fraction nan", names=("fraction",))
    c("T07", USAGE, f"{t} --inputs NOPE", names=("NOPE",))
    c("T08", USAGE, f"{t} --inputs ''", names=("inputs",))
    c("T09", USAGE, f"{t} --count 0", names=("count",))
    c("T10", USAGE, f"{t} --validation-count -1", names=("count",))
    c("T11", (0, 2), f"{t} --seed 99999999999999999999999", names=("seed",))
    c("T12", (0, 2), f"{t} --study-name '' --storage sqlite:///s1.db", names=("study",))
    c("T13", OK, f"{t} --storage 'sqlite:///st ü.db' --out 'o ü.toml'")
    c("T14", USAGE, f"{t} --out fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("T15", USAGE, f"{t} --out null", names=("null",), timeout=QUICK_TIMEOUT)
    c("T16", USAGE, f"{t} --storage sqlite:///fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("T17", USAGE, f"{t} --storage sqlite:///full", names=("full",), timeout=QUICK_TIMEOUT)
    c("T18", USAGE, f"{t} --rule-base rb/ok.toml --out hard.yaml", names=("hard.yaml", "toml"))
    c(
        "T19",
        USAGE,
        f"{t} --out rb/ok.toml --rule-base rb/ok.toml",
        names=("ok.toml",),
        keep=("rb/ok.toml",),
    )
    c("T20", USAGE, f"{t} --rule-base rb/nan.toml", names=("nan.toml",))
    c("T21", USAGE, f"{t} --rule-base rb/junk.toml", names=("junk.toml",))
    c(
        "T22",
        USAGE,
        f"{t} --out tuned.toml --storage sqlite:///tuned.toml",
        names=("tuned.toml",),
        keep=("tuned.toml",),
    )
    c(
        "T23",
        USAGE,
        f"{t} --storage sqlite:///study.db --out study.db",
        names=("study.db",),
        keep=("study.db",),
    )
    c(
        "T24",
        OK,
        f"{t} --storage sqlite:///study.db --out tuned.toml",
        label="tune: resume the study (same cases) over its own best rule base",
    )
    c("T25", USAGE, f"{t} --storage sqlite:///run.mcap", names=("run.mcap",), keep=("run.mcap",))
    c("T26", USAGE, f"{t} --workers 0", names=("workers",))
    c("T27", USAGE, f"{t} --scheduler tcp://", names=("scheduler",), timeout=60)
    c(
        "T28",
        USAGE,
        "tune --movingai mai/bad-junk.map --no-shipped --trials 1 --no-progress",
        names=("bad-junk",),
    )
    c(
        "T29",
        USAGE,
        "tune --movingai missing.map --no-shipped --trials 1 --no-progress",
        names=("missing.map",),
    )
    c("T30", USAGE, f"{t} --scale 0", names=("scale",))
    c("T31", NOOUT, f"{t} --out /sys/x.toml", names=("/sys",))
    c("T32", NOOUT, f"{t} --out afile/x.toml", names=("afile",))
    c("T33", USAGE, f"{t} --out 'mine/notes.txt'", names=("notes.txt", "toml"), keep=("mine",))
    c("T34", (0, 3), f"{t} --verbose", stdout="full")
    c("T35", OK, f"{t} --out linkdir/t.toml", label=f"{t} --out linkdir/t.toml (into the maps)")

    # ------------------------------------------------------------ replay
    c("Y01", OK, "replay run.mcap --rrd y.rrd")
    c("Y02", OK, "replay run.mcap --rrd y.rrd --steps 5:10")
    for i, steps in enumerate(["0:5", "10:5", "a:b", "::", "-3:", "5:5", "1e3:", "nan:"]):
        c(f"Y1{i}", (0, 2), f"replay run.mcap --rrd y.rrd --steps={steps}", names=("steps",))
    c("Y20", (0, 2), "replay run.mcap --rrd y.rrd --steps 9999:", names=("steps",))
    c("Y21", USAGE, "replay run.mcap --rrd s/env2.png", names=("env2.png", "suffix"))
    c("Y22", USAGE, "replay run.mcap --rrd fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("Y23", (2, 3), "replay run.mcap --rrd null", names=("null",), timeout=QUICK_TIMEOUT)
    c("Y24", USAGE, "replay run.mcap --rrd hard.mcap", names=("hard.mcap",))
    c("Y25", USAGE, "replay link.mcap --rrd link.mcap", names=("link.mcap", "run.mcap"))
    c("Y26", USAGE, "replay empty.mcap --rrd y.rrd", names=("empty.mcap",))
    c("Y27", (0, 2), "replay trunc.mcap --rrd y.rrd", names=("trunc.mcap",))
    c("Y28", USAGE, "replay junk.mcap --rrd y.rrd", names=("junk.mcap",))
    c("Y29", USAGE, "replay adir --rrd y.rrd", names=("adir",))
    c("Y30", USAGE, "replay zero --rrd y.rrd", names=("zero",), timeout=QUICK_TIMEOUT)
    c("Y31", USAGE, "replay fifo --rrd y.rrd", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("Y32", OK, "replay --rrd 'ü y.rrd' -- -run.mcap")
    c("Y33", OK, "replay 'rec ü.mcap' --rrd ro/y.rrd")
    c("Y34", NOOUT, "replay run.mcap --rrd /sys/y.rrd", names=("/sys",))
    c("Y35", USAGE, "replay run.mcap nostep.mcap --rrd y.rrd")

    # ------------------------------------------------------------ analyze
    a = "analyze run.mcap"
    c("A01", OK, a)
    c("A02", OK, f"{a} --rows 0")
    c("A03", (0, 2), f"{a} --rows 99999999999999999999", names=("rows",))
    c("A04", USAGE, f"{a} --threshold -0.5", names=("threshold",))
    c("A05", OK, f"{a} --threshold 0 --rows 1")
    c("A06", OK, f"{a} --threshold 1 --rows 1")
    c("A07", OK, f"{a} --out an --rows 0")
    c("A08", OK, f"{a} --out an.csv --rows 0")
    c("A09", USAGE, f"{a} --out an.json", names=("an.json", "suffix"))
    c("A10", (0, 2), f"{a} --format csv --rows 0")
    c("A11", (0, 2), f"{a} --out s --rows 0", keep=("s",))
    c("A12", (0, 2), f"{a} --out mine --rows 0", keep=("mine",), names=("mine",))
    c("A13", USAGE, f"{a} --out run.mcap", names=("run.mcap",))
    c("A14", (0, 2), "analyze run.mcap run.mcap --rows 0", names=("run.mcap",))
    c("A15", (0, 2), "analyze a/run.mcap b/run.mcap --rows 0", names=("run.mcap",))
    c("A16", (0, 2), "analyze trunc.mcap", names=("trunc.mcap",))
    c("A17", USAGE, "analyze junk.mcap", names=("junk.mcap",))
    c("A18", USAGE, "analyze badjson.mcap", names=("badjson.mcap",))
    c("A19", USAGE, "analyze run.mcap missing.mcap", names=("missing.mcap",))
    c("A20", USAGE, "analyze fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("A21", USAGE, "analyze zero", names=("zero",), timeout=QUICK_TIMEOUT)
    c("A22", NOOUT, a, stdout="full")
    c("A23", (2, 3), f"{a} --out null --rows 0", names=("null",), timeout=QUICK_TIMEOUT)
    c(
        "A24",
        (2, 3),
        f"{a} --format csv --rows 0 --out fifo",
        names=("fifo",),
        timeout=QUICK_TIMEOUT,
    )
    c("A25", OK, "analyze --rows 0 'rec ü.mcap' -- -run.mcap")
    c("A26", OK, f"{a} --out ro/an --rows 0")
    c("A27", NOOUT, f"{a} --out /sys/an --rows 0", names=("/sys",))
    c("A28", USAGE, "analyze s/env1.yaml", names=("env1.yaml",))

    # ------------------------------------------------------------ report
    rp = "report run.mcap --out rep"
    c("E01", OK, rp)
    c("E02", OK, f"{rp} --format svg --dpi 10 --zoom")
    c("E03", OK, f"{rp} --format pdf --dpi 50")
    c("E04", USAGE, f"{rp} --dpi 601", names=("dpi",))
    c("E05", USAGE, f"{rp} --dpi nan", names=("dpi",))
    c("E06", USAGE, f"{rp} --dpi -1", names=("dpi",))
    c("E07", USAGE, f"{rp} --threshold 1.5", names=("threshold",))
    c("E08", USAGE, f"{rp} --threshold inf", names=("threshold",))
    c("E09", (0, 2), "report run.mcap --out s --dpi 20", keep=("s",))
    c("E10", (0, 2), "report run.mcap --out mine --dpi 20", keep=("mine",))
    c("E11", USAGE, "report run.mcap --out run.mcap", names=("run.mcap",))
    c("E12", (2, 3), "report run.mcap --out fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("E13", (2, 3), "report run.mcap --out null", names=("null",), timeout=QUICK_TIMEOUT)
    c("E14", (0, 2), "report run.mcap run.mcap --out rep --dpi 20", names=("run.mcap",))
    c(
        "E15",
        (0, 2),
        "report a/run.mcap b/run.mcap --out rep --dpi 20",
        names=("run.mcap",),
        post=_both_reports,
    )
    c("E16", (0, 2), "report trunc.mcap --out rep", names=("trunc.mcap",))
    c("E17", USAGE, "report junk.mcap --out rep", names=("junk.mcap",))
    c("E18", USAGE, "report run.mcap", names=("--out", "out"))
    c("E19", OK, "report 'rec ü.mcap' --out 'rep ü' --dpi 20")
    c("E20", OK, "report run.mcap --out linkdir/rep --dpi 20")
    c("E21", NOOUT, "report run.mcap --out /sys/rep --dpi 20", names=("/sys",))
    c("E22", USAGE, "report run.mcap --out rep --format gif", names=("gif", "format"))
    c("E23", USAGE, "report fifo --out rep", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("E24", OK, "report run.mcap --out ro/rep --dpi 20")
    c("E25", (0, 2), "report run.mcap --out a --dpi 20", keep=("a",), names=("run.mcap", "a"))

    # ------------------------------------------------------------ explain
    x = "explain run.mcap"
    c("X01", OK, f"{x} --step 1")
    c("X02", OK, f"{x} --step 134 --json", post=_strict_json)
    c("X03", (1, 2), f"{x} --step 0", names=("step",))
    c("X04", (1, 2), f"{x} --step -1", names=("step",))
    c("X05", (1, 2), f"{x} --step 135", names=("step",))
    c("X06", USAGE, f"{x} --step nan", names=("step",))
    c("X07", USAGE, f"{x} --step 1e3", names=("step",))
    c("X08", OK, f"{x} --step 20 --plot ex.svg")
    c("X09", USAGE, f"{x} --step 20 --plot run.mcap", names=("run.mcap",))
    c("X10", USAGE, f"{x} --step 20 --plot ex.gif", names=("gif", "suffix"))
    c("X11", (2, 3), f"{x} --step 20 --plot fifo", names=("fifo",), timeout=QUICK_TIMEOUT)
    c("X12", USAGE, f"{x} --step 20 --threshold 1.01", names=("threshold",))
    c("X13", OK, f"{x} --step 20 --threshold 0.5")
    c("X14", NOOUT, f"{x} --step 20", stdout="full")
    c("X15", (0, 2), "explain trunc.mcap --step 1", names=("trunc.mcap",))
    c("X16", USAGE, "explain empty.mcap --step 1", names=("empty.mcap",))
    c("X17", USAGE, "explain nostep.mcap --step 1", names=("nostep.mcap", "step"))
    c("X18", USAGE, "explain run.mcap", names=("step",))
    c("X19", USAGE, "explain zero --step 1", names=("zero",), timeout=QUICK_TIMEOUT)
    c("X20", OK, "explain --step 3 -- -run.mcap")
    c("X21", USAGE, f"{x} --step 20 --plot link.mcap", names=("link.mcap", "run.mcap"))
    c("X22", USAGE, f"{x} --step 20 --plot hard.mcap", names=("hard.mcap", "suffix"))

    # ------------------------------------------------------------ the Python API
    api(
        "API01",
        OK,
        "r = fuzzygk.plan('s/env1.yaml'); print(r.success, r.steps)",
        "fuzzygk.plan('s/env1.yaml')",
    )
    api(
        "API02",
        USAGE,
        "fuzzygk.plan('missing.yaml')",
        "fuzzygk.plan('missing.yaml')",
        names=("missing.yaml",),
    )
    api(
        "API03",
        USAGE,
        "fuzzygk.plan(None)",
        "fuzzygk.plan(None)",
        names=("NoneType", "scenario"),
        types=True,
    )
    api("API04", USAGE, "fuzzygk.plan(42)", "fuzzygk.plan(42)", names=("int", "42"), types=True)
    api(
        "API05",
        USAGE,
        "fuzzygk.load_scenario('mai/random-32-32-10.map')",
        "load_scenario(MovingAI map) without start",
        names=("start",),
    )
    api(
        "API06",
        USAGE,
        "fuzzygk.load_scenario('s/env1.png', start=(math.nan, 1), goal=(5, 5))",
        "load_scenario(png, start=(nan, 1))",
        names=("start",),
    )
    api(
        "API07",
        USAGE,
        "fuzzygk.load_scenario('s/env1.png', start=(1, 2, 3), goal=(5, 5))",
        "load_scenario(png, start=(1, 2, 3))",
        names=("start",),
    )
    api(
        "API08",
        USAGE,
        "fuzzygk.load_scenario('s/env1.png', start='ab', goal=(5, 5))",
        "load_scenario(png, start='ab')",
        names=("start",),
    )
    api(
        "API09",
        USAGE,
        "fuzzygk.load_scenario('s/env1.png', start=(10, 10), goal=(1e300, 5))",
        "load_scenario(png, goal=(1e300, 5))",
        names=("goal",),
    )
    api(
        "API10",
        USAGE,
        "fuzzygk.plan('s/env1.yaml', params='fast')",
        "fuzzygk.plan(..., params='fast')",
        names=("params",),
    )
    api(
        "API11",
        USAGE,
        "fuzzygk.plan('s/env1.yaml', fuzzy='rb/ok.toml')",
        "fuzzygk.plan(..., fuzzy='rb/ok.toml')",
        names=("fuzzy",),
    )
    api(
        "API12",
        USAGE,
        "fuzzygk.plan('s/env1.yaml', recorder=object())",
        "fuzzygk.plan(..., recorder=object())",
        names=("recorder", "record"),
        types=True,
    )
    api(
        "API13",
        USAGE,
        "fuzzygk.load_scenario('zero', start=(1, 1), goal=(2, 2))",
        "load_scenario('zero' device)",
        names=("zero",),
        timeout=QUICK_TIMEOUT,
    )
    api(
        "API14",
        USAGE,
        "s = fuzzygk.load_scenario('bag', start=(10, 10), goal=(490, 490)); print(s)",
        "load_scenario('bag', start, goal): says which function reads bags",
        names=("bag",),
    )
    api(
        "API15",
        USAGE,
        "fuzzygk.load_scenario(np.zeros((5, 5)), start=(1, 1), goal=(3, 3))",
        "load_scenario(numpy array)",
        names=("scenario", "path", "ndarray"),
        types=True,
    )
    api(
        "API16",
        USAGE,
        "fuzzygk.load_scenario('s/deep.yaml')",
        "load_scenario(deep YAML)",
        names=("deep.yaml",),
    )
    api(
        "API17",
        USAGE,
        "from fuzzygk.params import PlannerParams; PlannerParams(max_steps=-1)",
        "PlannerParams(max_steps=-1)",
        names=("max_steps",),
    )
    api(
        "API18",
        USAGE,
        "from fuzzygk.params import PlannerParams; PlannerParams(sensor_range=math.inf)",
        "PlannerParams(sensor_range=inf)",
        names=("sensor_range",),
    )
    api(
        "API19",
        (0, 2),
        "r = fuzzygk.plan(fuzzygk.load_scenario(b's/env1.yaml')); print(r.steps)",
        "load_scenario(b's/env1.yaml') (bytes path)",
        types=True,
    )

    # ------------------------------------------------------------ Ctrl-C, SIGTERM, at once
    ctrl_c(
        "K01",
        f"{PLAN1} --mcap keep.mcap --rrd k.rrd --table k.parquet",
        0.3,
        1.5,
        post=_interrupted_kept("keep.mcap"),
    )
    ctrl_c(
        "K02",
        "plan s/env3.yaml --rows 0 --mcap keep.mcap",
        0.5,
        2.0,
        post=_interrupted_kept("keep.mcap"),
    )
    # nostep.mcap is refused (exit 2) when it is read before the signal comes
    ctrl_c("K03", "report run.mcap nostep.mcap keep.mcap --out krep --dpi 30", 1.0, 4.0, (2, 130))
    ctrl_c("K04", "analyze run.mcap keep.mcap a/run.mcap b/run.mcap --out kan", 0.5, 2.0)
    ctrl_c("K05", "replay run.mcap --rrd keep.rrd", 0.3, 1.5)
    ctrl_c("K06", f"{BENCH1} --out kdir", 0.5, 2.0, post=_rerun_ok(f"{BENCH1} --out kdir"))
    ctrl_c(
        "K07",
        "bench s/env1.yaml s/env2.yaml --planners astar,rrt --seeds 3 --no-progress --out kdir2",
        1.0,
        4.0,
        post=_rerun_ok(
            "bench s/env1.yaml s/env2.yaml --planners astar,rrt --seeds 3 --no-progress --out kdir2"
        ),
        slow=True,
    )
    ctrl_c(
        "K08",
        f"{TUNE_S.replace('--trials 1', '--trials 3')} --storage sqlite:///k.db --out k.toml",
        1.0,
        5.0,
        slow=True,
    )
    ctrl_c("K09", "rules check --samples 3000", 0.5, 3.0)
    ctrl_c("K10", "guide s/env3.yaml --plot k.png --full-graph", 0.5, 2.0)
    ctrl_c("K11", "explain run.mcap --step 50 --plot k.pdf", 0.5, 2.0)
    ctrl_c("K12", f"{BAGP} --ros2-bag kbag", 0.5, 2.0)
    ctrl_c(
        "K13",
        f"{BENCH1} --workers 2 --out kw",
        3.0,
        8.0,
        slow=True,
        post=_rerun_ok(f"{BENCH1} --out kw"),
    )
    sigterm("S01", f"{PLAN1} --mcap keep.mcap", 0.3, 1.5, post=_interrupted_kept("keep.mcap"))
    sigterm("S02", "report run.mcap --out srep --dpi 30", 0.5, 3.0)
    sigterm("S03", f"{BENCH1} --out sdir", 0.5, 2.0, post=_rerun_ok(f"{BENCH1} --out sdir"))
    sigterm(
        "S04",
        f"{TUNE_S} --storage sqlite:///s.db --out s.toml",
        1.0,
        3.0,
        post=_rerun_ok(f"{TUNE_S} --storage sqlite:///s.db --out s.toml"),
        slow=True,
    )
    sigterm("S05", "analyze run.mcap keep.mcap --out san", 0.3, 1.5)
    # two at once: the second may be refused while the first writes (its .partial exists)
    c(
        "W01",
        (0, 3),
        f"{PLAN1} --mcap same.mcap --no-timings",
        together=2,
        post=_valid_mcap("same.mcap"),
        label=f"2 x at once: {PLAN1} --mcap same.mcap",
    )
    c(
        "W02",
        OK,
        "report run.mcap --out same --dpi 20",
        together=2,
        post=_exists("same/report.html"),
        label="2 x at once: report run.mcap --out same",
    )
    c(
        "W03",
        OK,
        f"{BENCH1} --out same.parquet",
        together=2,
        post=_valid_parquet("same.parquet", 1),
        label=f"2 x at once: {BENCH1} --out same.parquet",
    )
    c(
        "W04",
        OK,
        "analyze run.mcap --out same --rows 0",
        together=2,
        label="2 x at once: analyze run.mcap --out same",
    )
    c(
        "W05",
        OK,
        f"{TUNE_S} --out same.toml",
        together=2,
        post=_rules_ok("same.toml"),
        label="2 x at once: tune --out same.toml",
    )
    c(
        "W06",
        (0, 3),
        "replay run.mcap --rrd same.rrd",
        together=2,
        label="2 x at once: replay --rrd same.rrd",
    )
    c(
        "W07",
        (0, 2),
        f"{PLAN1} --ros2-bag samebag",
        together=2,
        post=_info_ok("samebag"),
        label=f"2 x at once: {PLAN1} --ros2-bag samebag",
    )
    c(
        "W08",
        OK,
        "explain run.mcap --step 3 --plot same.png",
        together=2,
        label="2 x at once: explain --plot same.png",
    )
    return out


# ---------------------------------------------------------------- checks after a case


def _cli(work: Path, *args):
    return subprocess.run(
        [sys.executable, "-m", "fuzzygk.cli", *args],
        cwd=work,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )


def _strict_json(work, results):
    import json

    def refuse(c):
        raise ValueError(c)

    try:
        json.loads(results[0][1], parse_constant=refuse)
    except ValueError as e:
        return "wrong result", f"stdout is not strict JSON: {str(e)[:80]}"
    return None, ""


def _valid_mcap(name):
    def check(work, results):
        r = _cli(work, "analyze", name, "--rows", "0")
        if r.returncode != 0:
            return "wrong result", f"{name} unreadable: {_first(r.stdout, r.stderr)}"
        return None, ""

    return check


def _valid_parquet(name, rows):
    def check(work, results):
        import polars as pl

        try:
            n = pl.read_parquet(work / name).height
        except Exception as e:  # noqa: BLE001 - any failure to read is the finding
            return "wrong result", f"{name} unreadable: {str(e)[:80]}"
        return (None, "") if n == rows else ("wrong result", f"{name} has {n} rows, not {rows}")

    return check


def _exists(name):
    def check(work, results):
        return (None, "") if (work / name).is_file() else ("wrong result", f"no {name}")

    return check


def _rules_ok(name):
    def check(work, results):
        r = _cli(work, "rules", "show", name)
        if r.returncode != 0:
            return "wrong result", f"{name}: {_first(r.stdout, r.stderr)}"
        return None, ""

    return check


def _info_ok(name):
    def check(work, results):
        r = subprocess.run(
            [sys.executable, *INFO, name], cwd=work, capture_output=True, text=True, timeout=TIMEOUT
        )
        if r.returncode != 0:
            return "wrong result", f"{name}: {_first(r.stdout, r.stderr)}"
        return None, ""

    return check


def _interrupted_kept(name):
    """An interrupted command leaves the user's existing output as it was."""

    def check(work, results):
        done = all(r[0] in (0, 1) for r in results)
        if not done and hc._digest(work / name) != hc._digest(work / "run.mcap"):
            return "data loss", f"interrupted, yet {name} is not the user's file"
        return None, ""

    return check


def _rerun_ok(command):
    """Run the interrupted command again: it completes (a sweep resumes)."""

    def check(work, results):
        r = _cli(work, *shlex.split(command))
        text = r.stdout + r.stderr
        if "Traceback" in text:
            return "traceback", "on the rerun: " + _first(r.stdout, r.stderr)
        if r.returncode not in (0, 1):
            return "wrong exit", f"the rerun exits {r.returncode}: {_first(r.stdout, r.stderr)}"
        return None, ""

    return check


def _rerun_same(command):
    """Resume a finished sweep folder: nothing is planned twice (one row per run)."""

    def check(work, results):
        r = _cli(work, *shlex.split(command))
        if r.returncode != 0:
            return "wrong exit", f"the rerun exits {r.returncode}: {_first(r.stdout, r.stderr)}"
        import polars as pl

        n = pl.read_parquet(str(work / "rdir") + "/*/*/*.parquet").height
        return (None, "") if n == 1 else ("wrong result", f"rdir holds {n} rows after a rerun")

    return check


def _both_reports(work, results):
    pages = list((work / "rep").rglob("*.html"))
    if results[0][0] == 0 and len(pages) < 3:
        return "wrong result", f"two recordings named run.mcap, {len(pages)} pages"
    return None, ""


# ---------------------------------------------------------------- main


def _short(text: str) -> str:
    """One table cell: long runs of one character (the very long names) counted."""
    text = re.sub(r"(.)\1{19,}", lambda m: f"{m.group(1)}x{len(m.group(0))}", text)
    return text.replace("|", "/").replace("\n", "\\n")[:160]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.hostile_pass", description=__doc__)
    ap.add_argument(
        "--only",
        action="append",
        default=[],
        metavar="PREFIX",
        help="the cases whose id starts with PREFIX (repeatable)",
    )
    ap.add_argument("--jobs", type=int, default=2, help="cases run at once (default 2)")
    ap.add_argument("--seed", type=int, default=0, help="of the signals' delays (default 0)")
    ap.add_argument("--quick", action="store_true", help="skip the cases marked [slow]")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    args = ap.parse_args(argv)
    todo = [
        k
        for k in cases(args.seed)
        if (not args.only or any(k.id.startswith(p) for p in args.only))
        and not (args.quick and k.slow)
    ]
    ids = [k.id for k in cases(args.seed)]
    dup = {i for i in ids if ids.count(i) > 1}
    if dup:
        sys.exit(f"duplicate case ids: {sorted(dup)}")
    if args.list:
        for k in todo:
            print(f"{k.id} | {k.label}")
        return 0
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    for var in ("DISPLAY", "WAYLAND_DISPLAY"):
        env.pop(var, None)
    t0 = time.monotonic()
    counts: Counter[str] = Counter()
    with tempfile.TemporaryDirectory(prefix="fuzzygk-pass-") as tmp:
        tmp = Path(tmp)
        pristine = tmp / "pristine"
        pristine.mkdir()
        setup(pristine)
        print(f"# {len(todo)} cases, checkout {ROOT}, seed {args.seed}", flush=True)
        print("id | command | exit | first line | verdict", flush=True)
        with ThreadPoolExecutor(max(1, args.jobs)) as pool:
            rows = pool.map(lambda k: (k, run_case(k, pristine, tmp, env)), todo)
            for k, (label, rc, line, verdict) in rows:
                counts[verdict.split(" (")[0]] += 1
                label, line, verdict = (_short(t) for t in (label, line, verdict))
                print(f"{k.id} | {label} | {rc} | {line} | {verdict}", flush=True)
        os.chmod(pristine / "ro", 0o755)
    total = sum(counts.values())
    summary = ", ".join(f"{v} {counts[v]}" for v in (*VERDICTS, "wrong result") if counts[v])
    print(f"# {total} invocations in {time.monotonic() - t0:.0f} s: {summary}")
    return 1 if any(counts[v] for v in BAD) else 0


if __name__ == "__main__":
    sys.exit(main())
