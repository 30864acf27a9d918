"""Sweeps of the comparison in parallel on Dask, streamed into a Parquet dataset.

A sweep is a list of :class:`Task`: one run each (for ``fuzzygk bench``: one scenario,
planner, seed and rule base, :func:`bench_tasks`), named by a **key**, a SHA-256 of what
the run depends on (:func:`task_key`): the scenario (its map's grid digest, start state,
goal and robot), the planner, the seed, the rule base's text and the OMPL settings. The
same run always has the same key, in any process, on any machine. ``fuzzygk tune
--workers`` plans each trial's cases the same way (:func:`robust_tasks`, one task per case
and rule base), without a dataset.

**Where tasks run.** :func:`sweep` runs them in this process, one after another
(``workers=1``, no scheduler: Dask is not imported), on a :class:`distributed.LocalCluster`
of ``workers`` processes with one thread each, started for the sweep, or on the cluster of
``scheduler`` (an address such as ``tcp://10.0.0.1:8786``). Values many tasks share (a map,
a scenario with its optimum, the rule base) are :class:`Shared`: on Dask each is one task of its
own, computed once and moved to the workers that need it; when a worker dies, Dask
reruns the tasks it held elsewhere, shared ones included (their inputs live in the task
graph, not on the worker). Each worker warms its planners up once, untimed, before its
first run (:mod:`fuzzygk.comparison._sweep_dask`), as the serial comparison does.

Tasks are submitted a few per worker thread ahead of the runs
(:func:`fuzzygk.comparison._sweep_dask.run_dask`), so few are in flight at any time.

**Results** are gathered by the client alone, as they complete (``as_completed``), once per
key (a key seen before is dropped), and written by it into the dataset under ``out``::

    out/map=<map>/planner=<planner>/part-<digest>.parquet

in batches (at most :data:`FLUSH_ROWS` rows, or the rows of :data:`FLUSH_SECONDS` seconds,
per partition), each written under a temporary name and renamed into place, so a crash
loses only the runs in flight and the last seconds' rows. Every file holds the columns
``key``, ``map``, ``rule_base`` and then the run's row. Running the same sweep again
skips the keys already in ``out`` (:func:`done_keys`): a resumed sweep plans only what is
missing. :func:`read_dataset` reads the dataset back (one row per key). One sweep at a
time writes a folder (:func:`dataset_lock`); a file in it that is not a sweep's is named,
never deleted (:func:`check_dataset`).

**Checks** before any work: ``workers`` at most :func:`max_workers`, the ``scheduler``'s
address well formed (:func:`parse_scheduler`) and answering as a Dask scheduler within
:func:`connect_timeout` (:func:`probe_scheduler`); each an InputError in one line.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import ipaddress
import json
import os
import re
import socket
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

from fuzzygk.errors import InputError, OutputError

from ._sweep_tasks import Shared, Task, resolve

if TYPE_CHECKING:
    from fuzzygk.scenario import Scenario

    from .optimum import Optimum
    from .registry import RunOptions

#: Columns every dataset file starts with.
KEY_COLUMNS = ("key", "map", "rule_base")
#: The dataset's partitions (directories), outermost first.
PARTITIONS = ("map", "planner")
#: A partition's rows are written once this many are waiting ...
FLUSH_ROWS = 64
#: ... or once the oldest has waited this long, seconds.
FLUSH_SECONDS = 2.0
#: A local cluster has at most this many worker processes per CPU of this process
#: (:func:`max_workers`): one a CPU fills the machine; more only share it.
WORKERS_PER_CPU = 4
#: The schemes of a ``--scheduler`` address (``host:port`` alone is ``tcp://host:port``).
SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss")
#: Seconds to reach a scheduler and hear it answer (:func:`connect_timeout`).
CONNECT_SECONDS = 10.0
#: The lock file of a dataset folder (:func:`dataset_lock`).
LOCK_NAME = ".fuzzygk-sweep.lock"


# -- tasks --------------------------------------------------------------------------------------
def digest(payload) -> str:
    """Hex SHA-256 of ``payload`` as canonical JSON (sorted keys, exact floats)."""
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _number(v):
    """ints and floats as float (4 and 4.0 are the same robot), others as they are."""
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else v


def scenario_identity(scn) -> dict:
    """What a run on ``scn`` depends on: its name, map digest, start state, goal, robot."""
    robot = {k: _number(v) for k, v in dataclasses.asdict(scn.robot).items()}
    return {
        "name": scn.name,
        "map": scn.map.sha256,
        "start": [float(v) for v in scn.start],
        "goal": [float(v) for v in scn.goal],
        "start_heading": float(scn.start_heading),
        "start_speed": float(scn.start_speed),
        "robot": robot,
    }


def rule_base_digest(fis) -> str:
    """Hex SHA-256 of a FuzzySystem's TOML text."""
    return hashlib.sha256(fis.toml_text.encode("utf-8")).hexdigest()


def task_key(scn, planner: str, seed, options) -> str:
    """The key of one comparison run (see the module notes); ``options`` is a
    :class:`fuzzygk.comparison.registry.RunOptions` with its rule base set."""
    return digest(
        {
            "kind": "bench",
            "scenario": scenario_identity(scn),
            "planner": planner,
            "seed": seed,
            "rule_base": rule_base_digest(options.fuzzy),
            "ompl": [float(options.ompl_time), bool(options.ompl_simplify)],
        }
    )


def _same(value):
    """A Shared value given as it is (its task holds it, so Dask can rerun it)."""
    return value


def scenario_on(light, gmap):
    """The scenario ``light`` (map taken out) on its map."""
    return replace(light, map=gmap)


def optimum_of(light, gmap):
    """:func:`fuzzygk.comparison.optimum.footprint_optimum` of ``light`` on ``gmap``."""
    from .optimum import footprint_optimum

    return footprint_optimum(scenario_on(light, gmap))


class RunContext(NamedTuple):
    """What every run of one scenario needs, as one value (a task with one dependency
    costs Dask less than one with three)."""

    #: The scenario on its map (:func:`scenario_on`).
    scenario: Scenario
    #: Its footprint optimum (:func:`optimum_of`), the yardstick of the path lengths.
    optimum: Optimum
    #: The runs' options.
    options: RunOptions


def context_of(light, gmap, options) -> RunContext:
    """The :class:`RunContext` of the scenario ``light`` on ``gmap``."""
    scn = scenario_on(light, gmap)
    return RunContext(scn, optimum_of(light, gmap), options)


def bench_row(context: RunContext, planner: str, seed) -> dict:
    """:func:`fuzzygk.comparison.harness.run_planner`'s row of one run in ``context``
    (:func:`context_of`)."""
    from .harness import run_planner

    return run_planner(
        context.scenario, planner, seed, optimum=context.optimum, options=context.options
    )


def bench_warm_up(planner: str, options) -> None:
    """One untimed run of ``planner`` (:func:`fuzzygk.comparison.harness._warm_up`)."""
    from .harness import _warm_up

    _warm_up([planner], options)


def bench_context_warm_up(planner: str, context: RunContext) -> None:
    """:func:`bench_warm_up` with the options of a :func:`context_of` (a task's warm-up
    then needs no value the task does not)."""
    bench_warm_up(planner, context.options)


def _shared_options(options) -> Shared:
    """RunOptions as a Shared value, keyed by its rule base and OMPL settings."""
    rb = rule_base_digest(options.fuzzy)
    key = "options-" + digest([rb, options.ompl_time, options.ompl_simplify])
    return Shared(key, _same, (options,))


def bench_warm_ups(planners: Sequence[str], options) -> list[Shared]:
    """The warm-up of each planner of :func:`bench_tasks` (for
    :func:`warm_up_workers`)."""
    opts = _shared_options(options)
    return [Shared(f"warm-up-{p}-{opts.key}", bench_warm_up, (p, opts)) for p in planners]


def bench_tasks(scenarios: Sequence, planners: Sequence[str], seeds: int, options) -> list[Task]:
    """The tasks of :func:`fuzzygk.comparison.harness.compare` (same runs, same order); ``options``
    has its rule base set. Runs listed twice (the same key) are kept once."""
    from .registry import runs_of

    rb = rule_base_digest(options.fuzzy)
    opts = _shared_options(options)
    warm_keys = {p: w.key for p, w in zip(planners, bench_warm_ups(planners, options))}
    maps: dict[str, Shared] = {}
    tasks, seen = [], set()
    for scn in scenarios:
        gmap = maps.setdefault(scn.map.sha256, Shared(f"map-{scn.map.sha256}", _same, (scn.map,)))
        light = replace(scn, map=None)
        ctx_key = "context-" + digest([scenario_identity(scn), opts.key])
        context = Shared(ctx_key, context_of, (light, gmap, opts))
        for planner, seed in runs_of(planners, seeds):
            key = task_key(scn, planner, seed, options)
            if key in seen:
                continue
            seen.add(key)
            tasks.append(
                Task(
                    key=key,
                    index=len(tasks),
                    fn=bench_row,
                    args=(context, planner, seed),
                    columns={"map": scn.map.name, "rule_base": rb},
                    warm_up=Shared(warm_keys[planner], bench_context_warm_up, (planner, context)),
                )
            )
    return tasks


def robust_row(light_case, planner: str, gmap, fis) -> dict:
    """:func:`fuzzygk.comparison.robustness.run_case`'s row of one case, no figure."""
    from .robustness import run_case

    scn = scenario_on(light_case.scenario, gmap)
    return run_case(replace(light_case, scenario=scn), fis, planner)[0]


def robust_tasks(cases: Sequence, fis, planner: str = "fuzzygk") -> list[Task]:
    """The tasks of :func:`fuzzygk.comparison.robustness.run_cases` (the same rows, in order, no
    warm-up: ``fuzzygk tune`` scores them, times aside). Cases listed twice are kept once."""
    rb = rule_base_digest(fis)
    shared_fis = Shared(f"rule-base-{rb}", _same, (fis,))
    maps: dict[str, Shared] = {}
    tasks, seen = [], set()
    for case in cases:
        scn = case.scenario
        gmap = maps.setdefault(scn.map.sha256, Shared(f"map-{scn.map.sha256}", _same, (scn.map,)))
        where = [case.group, case.suite, case.entry, case.scale]
        key = digest(["robustness", scenario_identity(scn), where, planner, rb])
        if key in seen:
            continue
        seen.add(key)
        light = replace(case, scenario=replace(scn, map=None))
        tasks.append(
            Task(
                key=key,
                index=len(tasks),
                fn=robust_row,
                args=(light, planner, gmap, shared_fis),
                columns={"map": scn.map.name, "rule_base": rb},
            )
        )
    return tasks


# -- where tasks run ----------------------------------------------------------------------------
def max_workers() -> int:
    """The most worker processes of a local cluster: :data:`WORKERS_PER_CPU` per CPU this
    process may use."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    return WORKERS_PER_CPU * max(cpus, 1)


def check_workers(workers) -> int:
    """``--workers``: an integer from 1 to :func:`max_workers` (InputError otherwise)."""
    from fuzzygk.checks import check_count

    n = check_count(workers, "--workers")
    if n > max_workers():
        raise InputError(
            f"--workers {n} is more than {max_workers()} ({WORKERS_PER_CPU} per CPU of this "
            "machine); for a larger cluster start one and give its --scheduler",
            field="--workers",
        )
    return n


def parse_scheduler(address) -> tuple[str, str, int]:
    """``(scheme, host, port)`` of a ``--scheduler`` address (``tcp://host:port``, ``host:port``,
    ``tls://[::1]:8786``...), checked without connecting; InputError naming what is wrong."""
    text = str(address).strip()

    def bad(problem: str):
        return InputError(f"{text!r}: {problem}", source="command line", field="--scheduler")

    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    scheme = scheme.lower()
    if scheme not in SCHEDULER_SCHEMES:
        shown = ", ".join(f"{s}://" for s in SCHEDULER_SCHEMES)
        raise bad(f"the scheme {scheme!r} is not one of {shown}")
    if rest.startswith("["):
        host, close, port = rest[1:].partition("]")
        if not close or not port.startswith(":"):
            raise bad("an IPv6 address is written [address]:port")
        port = port[1:]
        try:
            ipaddress.IPv6Address(host)
        except ValueError:
            raise bad(f"{host!r} is not an IPv6 address") from None
    else:
        host, colon, port = rest.rpartition(":")
        if not colon:
            raise bad("the address needs a port, e.g. tcp://host:8786")
        if ":" in host:
            raise bad("an IPv6 address is written in brackets, e.g. tcp://[::1]:8786")
        if not re.fullmatch(r"[A-Za-z0-9_]([A-Za-z0-9_.-]*[A-Za-z0-9_])?", host):
            raise bad(f"{host!r} is not a host name or an IPv4 address")
    if not (port.isascii() and port.isdigit() and 1 <= int(port) <= 65535):
        raise bad(f"the port {port!r} must be a number from 1 to 65535")
    return scheme, host, int(port)


def check_scheduler(address) -> str:
    """A ``--scheduler`` address checked (:func:`parse_scheduler`) and written in full:
    ``scheme://host:port``."""
    scheme, host, port = parse_scheduler(address)
    return f"{scheme}://[{host}]:{port}" if ":" in host else f"{scheme}://{host}:{port}"


def check_cluster(workers, scheduler) -> tuple[int, str | None]:
    """``(workers, scheduler)`` of a command checked before any work (:func:`check_workers`,
    :func:`check_scheduler`): what ``fuzzygk bench`` and ``fuzzygk tune`` call first."""
    return check_workers(workers), (None if scheduler is None else check_scheduler(scheduler))


def connect_timeout() -> float:
    """Seconds to reach a scheduler and hear it answer: :data:`CONNECT_SECONDS`, or Dask's
    ``distributed.comm.timeouts.connect`` when it is set to other than Dask's default (e.g.
    ``DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT=60s``)."""
    import dask
    from dask.utils import parse_timedelta

    key = "distributed.comm.timeouts.connect"
    value = dask.config.get(key, None)
    default = dask.config.get(key, None, config=dask.config.merge(*dask.config.defaults))
    if value is None or value == default:
        return CONNECT_SECONDS
    try:
        seconds = float(parse_timedelta(value, "s"))
    except (TypeError, ValueError):
        raise InputError(
            f"{value!r} is not a duration", source="Dask's config", field=key
        ) from None
    return seconds if seconds > 0 else CONNECT_SECONDS


def probe_scheduler(address, timeout: float | None = None) -> None:
    """Reach the scheduler at ``address`` (:func:`check_scheduler`) within ``timeout``
    seconds (:func:`connect_timeout`): a TCP connection, then Dask's handshake and its
    identity. InputError in one line when nothing listens there, the host is unknown or
    silent, or what answers is not a Dask scheduler."""
    scheme, host, port = parse_scheduler(address)
    timeout = connect_timeout() if timeout is None else float(timeout)

    def bad(problem: str):
        return InputError(f"{address}: {problem}", source="command line", field="--scheduler")

    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except socket.gaierror as exc:
        raise bad(f"unknown host {host!r} ({exc.strerror})") from None
    except ConnectionRefusedError:
        raise bad("nothing listens there (connection refused)") from None
    except TimeoutError:
        raise bad(f"no answer within {timeout:g} s") from None
    except OSError as exc:
        raise bad(f"cannot connect ({exc.strerror or exc})") from None
    _dask().check_identity(check_scheduler(address), timeout, bad)


# -- the dataset --------------------------------------------------------------------------------
def _slug(value) -> str:
    return re.sub(r"[^A-Za-z0-9._+-]", "_", str(value)) or "_"


def dataset_files(root: str | Path) -> list[Path]:
    """The dataset's files (temporary ones aside), sorted."""
    root = Path(root)
    return sorted(root.glob("*=*/" * len(PARTITIONS) + "part-*.parquet")) if root.is_dir() else []


def done_keys(root: str | Path, schema: dict | None = None) -> set[str]:
    """The keys of the runs already in the dataset under ``root``, its files checked first
    (:func:`check_dataset`)."""
    import polars as pl

    files = check_dataset(root, schema)
    if not files:
        return set()
    return set(pl.scan_parquet(files).select("key").collect()["key"].to_list())


def check_dataset(root: str | Path, schema: dict | None = None) -> list[Path]:
    """The dataset's files (:func:`dataset_files`), each checked to be a Parquet file of a
    sweep: readable, with the ``KEY_COLUMNS`` and, with ``schema`` (a row's dtypes), those
    columns of those dtypes. InputError naming the first file that is not: a truncated or
    empty file, or a foreign one, is moved out of the folder by its owner (its runs are then
    planned again), never here."""
    import polars as pl

    want = _file_schema(schema) if schema is not None else dict.fromkeys(KEY_COLUMNS, pl.String)
    files = dataset_files(root)
    for f in files:
        try:
            have = dict(pl.read_parquet_schema(f))
        except Exception as exc:  # noqa: BLE001 - whatever polars says of a bad file
            problem = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise _not_ours(f, f"not a readable Parquet file ({problem})") from None
        missing = [c for c in want if c not in have]
        if missing:
            raise _not_ours(f, f"no column {', '.join(missing[:3])}: not a file of a sweep")
        wrong = [c for c, t in want.items() if have[c] != t]
        if wrong:
            c = wrong[0]
            raise _not_ours(f, f"column {c} holds {have[c]}, a sweep's {want[c]}")
    return files


def _not_ours(path: Path, problem: str) -> InputError:
    return InputError(
        f"{problem}; move it out of the dataset folder (its runs are then planned again)",
        source=str(path),
    )


#: The temporary names of :func:`fuzzygk.recorders.outputs.atomic` a killed sweep leaves in
#: a partition (``.part-<24 hex>.parquet.<8 hex>.tmp.parquet``).
_TEMP_PART = re.compile(r"\.part-[0-9a-f]{24}\.parquet\.[0-9a-f]{8}\.tmp\.parquet")


def remove_temporary_files(root: str | Path) -> int:
    """Remove the half-written files a killed sweep left in the dataset's partitions (their
    runs are planned again; a glob such as ``DIR/*/*/*.parquet`` would read them); the
    number removed."""
    root = Path(root)
    n = 0
    if not root.is_dir():
        return 0
    for f in root.glob("*=*/" * len(PARTITIONS) + ".part-*.tmp.parquet"):
        if _TEMP_PART.fullmatch(f.name) and f.is_file() and not f.is_symlink():
            f.unlink(missing_ok=True)
            n += 1
    return n


@contextlib.contextmanager
def dataset_lock(root: str | Path) -> Iterator[Path]:
    """Hold the dataset folder ``root`` (created if need be) for one sweep: its lock file
    :data:`LOCK_NAME`, locked with ``fcntl.flock`` and naming this process, removed on leaving.
    A second sweep into the folder gets OutputError naming the lock and its holder; the lock
    of a process that died is free (the system releases it), and taken over."""
    from fuzzygk.recorders.outputs import why

    root = Path(root)
    path = root / LOCK_NAME
    held = str(path.resolve())
    try:
        import fcntl
    except ImportError:  # no flock here (Windows): one sweep per folder is up to the user
        fcntl = None
    if fcntl is None or held in _HELD:  # held by this process already: a sweep inside bench
        yield path
        return
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(root, why(exc, root), option="--out") from None
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o666)
        except OSError as exc:
            problem = why(exc, path)
            if path.is_symlink():
                problem = "a symbolic link is in the place of the sweep's lock file; remove it"
            raise OutputError(path, problem, option="--out") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = _lock_holder(fd)
            os.close(fd)
            raise OutputError(
                root, f"another sweep{holder} is writing it (it holds {path})", option="--out"
            ) from None
        try:
            same = os.path.samestat(os.stat(path, follow_symlinks=False), os.fstat(fd))
        except OSError:
            same = False
        if same:  # not a lock file its last holder removed meanwhile
            break
        os.close(fd)
    try:
        started = time.strftime("%Y-%m-%d %H:%M:%S")
        note = json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "since": started})
        os.ftruncate(fd, 0)
        os.write(fd, note.encode("utf-8") + b"\n")
        _HELD.add(held)
        yield path
    finally:
        _HELD.discard(held)
        with contextlib.suppress(OSError):
            path.unlink()
        os.close(fd)


#: The lock files this process holds (:func:`dataset_lock`), resolved.
_HELD: set[str] = set()


def _lock_holder(fd: int) -> str:
    """`` (pid N on HOST since TIME)`` from a lock file's note, or nothing."""
    try:
        note = json.loads(os.pread(fd, 4096, 0).decode("utf-8"))
        return f" (pid {int(note['pid'])} on {note['host']} since {note['since']})"
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return ""


def read_dataset(root: str | Path, schema: dict | None = None):
    """The dataset under ``root`` as one DataFrame, one row per key (the first in path
    order: a folder written without :func:`dataset_lock` (by hand, say) may
    hold a run twice), its files checked first (:func:`check_dataset`). An empty dataset
    gives an empty frame of ``schema``'s columns (``KEY_COLUMNS`` first)."""
    import polars as pl

    files = check_dataset(root, schema)
    if not files:
        return pl.DataFrame(schema=_file_schema(schema or {}))
    return pl.read_parquet(files).unique(subset="key", keep="first", maintain_order=True)


def _file_schema(schema: dict) -> dict:
    import polars as pl

    out = {c: pl.String for c in KEY_COLUMNS}
    out.update(schema)
    return out


class DatasetWriter:
    """Writes rows into the dataset under ``root`` in batches (see the module notes).

    Parameters
    ----------
    root : path
    schema : dict
        The polars dtypes of the rows (``KEY_COLUMNS`` are added first).
    flush_rows : int
    flush_seconds : float
    """

    def __init__(self, root, schema: dict, flush_rows=FLUSH_ROWS, flush_seconds=FLUSH_SECONDS):
        self.root = Path(root)
        self.schema = _file_schema(schema)
        self.flush_rows = int(flush_rows)
        self.flush_seconds = float(flush_seconds)
        self.files = 0
        self._waiting: dict[tuple, list[dict]] = {}
        self._since: dict[tuple, float] = {}

    def add(self, row: dict) -> None:
        """Queue one row (with the key columns); write the batches that are due."""
        part = tuple(str(row[c]) for c in PARTITIONS)
        self._waiting.setdefault(part, []).append(row)
        self._since.setdefault(part, time.monotonic())
        self.flush(force=False)

    def flush(self, force: bool = True) -> None:
        """Write every partition's waiting rows (``force``) or those that are due."""
        now = time.monotonic()
        for part in list(self._waiting):
            rows = self._waiting[part]
            due = len(rows) >= self.flush_rows or now - self._since[part] >= self.flush_seconds
            if force or due:
                self._write(part, rows)
                del self._waiting[part], self._since[part]

    def _write(self, part: tuple, rows: list[dict]) -> None:
        import polars as pl

        from .robustness import write_parquet_atomically

        folder = self.root.joinpath(*(f"{c}={_slug(v)}" for c, v in zip(PARTITIONS, part)))
        name = "part-" + digest(sorted(r["key"] for r in rows))[:24] + ".parquet"
        df = pl.DataFrame(rows, schema=self.schema, orient="row")
        write_parquet_atomically(df, folder / name)
        self.files += 1


# -- running ------------------------------------------------------------------------------------
class Progress:
    """A line on stderr counting completed tasks, redrawn at most ten times a second."""

    def __init__(self, total: int, desc: str = "sweep", stream=None):
        self.total, self.desc, self.done = int(total), desc, 0
        self.stream = stream or sys.stderr
        self._shown = 0.0
        self._t0 = time.monotonic()

    def update(self, n: int = 1) -> None:
        self.done += n
        now = time.monotonic()
        if now - self._shown >= 0.1 or self.done >= self.total:
            self._shown = now
            self.stream.write(
                f"\r{self.desc}: {self.done}/{self.total} tasks ({now - self._t0:.0f} s)"
            )
            self.stream.flush()

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()


def run_serial(tasks: Sequence[Task], on_row: Callable[[Task, dict], None]) -> None:
    """Run ``tasks`` here, in order (each warm-up once, before the first task needing it)."""
    cache: dict = {}
    for task in tasks:
        if task.warm_up is not None:
            resolve(task.warm_up, cache)
        on_row(task, task.fn(*(resolve(a, cache) for a in task.args)))


@dataclass(frozen=True)
class SweepResult:
    """What :func:`sweep` did.

    Attributes
    ----------
    rows : polars.DataFrame
        One row per task, in task order: ``KEY_COLUMNS`` then the task's row.
    ran : int
        Tasks run now.
    skipped : int
        Tasks found done in ``out``.
    seconds : float
        Wall time of the runs (cluster start included).
    """

    rows: object
    ran: int
    skipped: int
    seconds: float


def sweep(
    tasks: Sequence[Task],
    schema: dict,
    *,
    out: str | Path | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    client=None,
    progress: bool = False,
    flush_rows: int = FLUSH_ROWS,
    flush_seconds: float = FLUSH_SECONDS,
) -> SweepResult:
    """Run ``tasks`` (see the module notes) and return their rows.

    Parameters
    ----------
    tasks : sequence of Task
    schema : dict
        The polars dtypes of a task's row.
    out : path, optional
        The dataset's folder: rows stream into it, and the keys already there are skipped.
        Without it the rows are kept in memory only.
    workers : int
        1: in this process, without Dask; more: a LocalCluster of that many processes.
    scheduler : str, optional
        Address of an existing Dask scheduler (``workers`` is then ignored).
    client : distributed.Client, optional
        Use this client (neither ``workers`` nor ``scheduler`` then).
    progress : bool
        Count completed tasks on stderr.

    Returns
    -------
    SweepResult
    """
    with contextlib.ExitStack() as stack:
        if client is None:
            workers, scheduler = check_cluster(workers, scheduler)
        if out is not None:
            stack.enter_context(dataset_lock(out))
            remove_temporary_files(out)
        return _sweep(
            tasks, schema, out, workers, scheduler, client, progress, flush_rows, flush_seconds
        )


def _sweep(tasks, schema, out, workers, scheduler, client, progress, flush_rows, flush_seconds):
    """:func:`sweep`, its arguments checked (and its dataset locked)."""
    import polars as pl

    done = done_keys(out, schema) if out is not None else set()
    todo = [t for t in tasks if t.key not in done]
    writer = DatasetWriter(out, schema, flush_rows, flush_seconds) if out is not None else None
    kept: list[dict] = []
    bar = Progress(len(todo)) if progress and todo else None

    def on_row(task: Task, row: dict) -> None:
        full = {"key": task.key, **task.columns, **row}
        if writer is not None:
            writer.add(full)
        else:
            kept.append(full)
        if bar is not None:
            bar.update()

    t0 = time.perf_counter()
    try:
        _run(todo, on_row, workers, scheduler, client)
    finally:
        if writer is not None:
            writer.flush()
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - t0
    if writer is not None:
        rows = read_dataset(out, schema).filter(pl.col("key").is_in([t.key for t in tasks]))
    else:
        rows = pl.DataFrame(kept, schema=_file_schema(schema), orient="row")
    order = pl.DataFrame({"key": [t.key for t in tasks], "_i": [t.index for t in tasks]})
    rows = rows.join(order, on="key").sort("_i").drop("_i")
    return SweepResult(rows, len(todo), len(tasks) - len(todo), seconds)


def _run(todo, on_row, workers: int, scheduler, client) -> None:
    if not todo:
        return
    if client is None and workers == 1 and not scheduler:
        run_serial(todo, on_row)
        return
    dask = _dask()
    if client is not None:
        dask.run_dask(client, todo, on_row)
        return
    with open_client(workers, scheduler) as c:
        dask.run_dask(c, todo, on_row)


def open_client(workers: int = 2, scheduler: str | None = None):
    """A context manager giving a ``distributed.Client`` of the cluster at ``scheduler``,
    or of a LocalCluster of ``workers`` processes started for it (PeerUnavailable when
    Dask is not installed). Both are checked first (:func:`check_cluster`); a scheduler
    that cannot be reached or does not answer within :func:`connect_timeout` is an
    InputError in one line (:func:`probe_scheduler`)."""
    workers, scheduler = check_cluster(workers, scheduler)
    dask, timeout = _dask(), None  # PeerUnavailable first, when Dask is not installed
    if scheduler:
        timeout = connect_timeout()
        probe_scheduler(scheduler, timeout)
    return dask.open_client(workers, scheduler, timeout)


def warm_up_workers(client, warm_ups: Sequence[Shared]) -> list:
    """Start the warm-ups on every worker of ``client`` now (before the tasks that need
    them are ready); keep the futures returned until the sweep has run."""
    return _dask().warm_up_workers(client, warm_ups)


def _dask():
    """:mod:`fuzzygk.comparison._sweep_dask` (PeerUnavailable when Dask is not installed)."""
    try:
        from . import _sweep_dask
    except ModuleNotFoundError as exc:
        if (exc.name or "").partition(".")[0] not in ("dask", "distributed"):
            raise
        from .peers import PeerUnavailable

        raise PeerUnavailable(
            "sweeps on Dask need dask.distributed, which is not installed "
            '(python -m pip install -e ".[cluster]")',
            field="workers",
        ) from None
    return _sweep_dask


__all__ = [
    "FLUSH_ROWS",
    "FLUSH_SECONDS",
    "KEY_COLUMNS",
    "PARTITIONS",
    "DatasetWriter",
    "Shared",
    "SweepResult",
    "Task",
    "bench_tasks",
    "check_cluster",
    "check_dataset",
    "check_scheduler",
    "check_workers",
    "connect_timeout",
    "dataset_files",
    "dataset_lock",
    "digest",
    "done_keys",
    "max_workers",
    "open_client",
    "parse_scheduler",
    "probe_scheduler",
    "read_dataset",
    "remove_temporary_files",
    "robust_tasks",
    "warm_up_workers",
    "run_serial",
    "sweep",
    "task_key",
]
