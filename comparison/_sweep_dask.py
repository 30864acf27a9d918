"""The Dask side of :mod:`fuzzygk.comparison.sweep` (imported only when a sweep runs on Dask).

Tasks are submitted under their keys, the :class:`~fuzzygk.comparison.sweep.Shared` values they use
as tasks of their own (once per key); results are taken as they complete, on the client.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import multiprocessing
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor

import dask
from distributed import Client, LocalCluster, WorkerPlugin, as_completed, get_worker

from ._sweep_tasks import Shared, Task, resolve

#: Name of the worker plugin that warms a worker's planners up (:class:`WarmUp`).
WARM_UP_PLUGIN = "fuzzygk-warm-up"
#: Prefix of the runs' Dask keys (:func:`run_key`).
RUN_PREFIX = "run-"
#: Completions between two counts of the workers' threads (:func:`run_dask`).
RECOUNT = 64
#: Tasks kept submitted per worker thread (:func:`_window`); refilled when half are done.
#: Each submission is one graph, and the scheduler's cost is mostly per graph: with 16
#: (batches of about 8 a thread) 600 trivial tasks on 2 workers cost 2.3 ms of cpu each
#: (client, scheduler and workers), with 4 (batches of 2) 3.7 ms; more gains little
#: (64: 2.0 ms) and leaves more to rerun when a worker dies.
PER_THREAD = 16
#: Tasks beyond the submitted window whose Shared values are submitted already
#: (:func:`_prefetch`), and the priority they get (runs have 0).
LOOKAHEAD = 16
PREFETCH_PRIORITY = 1
#: Dask settings of the LocalCluster (its scheduler, in this process, and its workers).
#: Dask sets glibc's MALLOC_TRIM_THRESHOLD_ (to hand memory back to the OS sooner), which
#: also fixes malloc's mmap threshold at 128 KiB: every array of a plan above it is then
#: mapped and zeroed afresh (page faults) instead of reused; a plan makes many such arrays.
#: Dask's statistical profiler (every 10 ms) and the event loop's health check (every
#: 20 ms) take the GIL from the running task; on a busy machine each hand-over can wait for
#: a time slice of the OS.
QUIET_WORKERS = {
    # The runs of a scenario wait for its context, so they all become ready on the worker
    # that computed it; the scheduler then moves some to the other worker by stealing,
    # every 100 ms by default. Every 20 ms the warm MovingAI sweep took 14.3-14.7 s on 2
    # workers against 15.4-16.9 s (3 rounds alternated); 5 ms gained nothing more.
    "distributed.scheduler.work-stealing-interval": "20ms",
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    # one thread a worker for the distance transforms too (fuzzygk.clearance): the
    # workers already use every core. Set in the worker process only ("environ"; the
    # pre-spawn ones are also left set in this process by Dask's nanny)
    "distributed.nanny.environ.FUZZYGK_THREADS": "1",
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "500ms",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
}


class WarmUp(WorkerPlugin):
    """Dask worker plugin: calls each task's warm-up once in the worker's process."""

    name = WARM_UP_PLUGIN
    #: Registered again (by the next sweep on the cluster), the one there stays, and what
    #: it has warmed up with it.
    idempotent = True

    def __init__(self):
        self.done: set[str] = set()

    def setup(self, worker) -> None:
        self.done = set()

    def ensure(self, key: str, fn: Callable, args: tuple) -> None:
        if key not in self.done:
            fn(*args)
            self.done.add(key)


def _on_worker(fn, warm_key, warm_fn, warm_args: tuple, args: tuple):
    """A task on a worker: its warm-up once per process (:class:`WarmUp`), then ``fn``."""
    if warm_fn is not None:
        plugin = get_worker().plugins.get(WARM_UP_PLUGIN)
        if plugin is None:
            warm_fn(*warm_args)
        else:
            plugin.ensure(warm_key, warm_fn, warm_args)
    return fn(*args)


def _warm_up_all(warm_ups: list) -> None:
    """Every ``(key, fn, args)`` warm-up once in this worker's process."""
    plugin = get_worker().plugins.get(WARM_UP_PLUGIN)
    for key, fn, args in warm_ups:
        plugin.ensure(key, fn, args)


def warm_up_workers(client, warm_ups: Sequence[Shared]) -> list:
    """Run ``warm_ups`` (their Shared arguments computed here) on each worker now."""
    client.register_plugin(WarmUp(), name=WARM_UP_PLUGIN)
    cache: dict = {}
    spec = [(w.key, w.fn, tuple(resolve(a, cache) for a in w.args)) for w in warm_ups]
    return [
        client.submit(_warm_up_all, spec, workers=[addr], allow_other_workers=False, pure=False)
        for addr in client.nthreads()
    ]


def _future(client, value, futures: dict, priority: int = 0):
    """The future of a Shared value (submitted once per key), or ``value`` itself."""
    if not isinstance(value, Shared):
        return value
    if value.key not in futures:
        args = tuple(_future(client, a, futures, priority) for a in value.args)
        futures[value.key] = client.submit(
            value.fn, *args, key=value.key, pure=False, priority=priority
        )
    return futures[value.key]


def _shared_keys(value, out: set) -> set:
    """The keys of ``value`` and of the Shared values it is computed from."""
    if isinstance(value, Shared):
        out.add(value.key)
        for a in value.args:
            _shared_keys(a, out)
    return out


def _task_args(task: Task):
    """``task``'s arguments, then its warm-up's."""
    yield from task.args
    if task.warm_up is not None:
        yield from task.warm_up.args


def _uses(task: Task) -> set:
    """The keys of every Shared value ``task`` needs (its warm-up's included)."""
    out: set = set()
    for a in _task_args(task):
        _shared_keys(a, out)
    return out


def _prefetch(client, tasks: Sequence[Task], shared: dict) -> None:
    """Submit the Shared values ``tasks`` will need, ahead of them and before the runs
    queued now (a higher priority): a worker computes the next scenario's context while
    the other still runs this one's, instead of both waiting for it."""
    for t in tasks:
        for a in _task_args(t):
            _future(client, a, shared, priority=PREFETCH_PRIORITY)


def _submit(client, tasks: Sequence[Task], shared: dict) -> list:
    """Submit ``tasks`` under their keys in one graph (their Shared values once per key)."""
    if not tasks:
        return []
    columns: list[list] = [[], [], [], [], []]
    for t in tasks:
        w = t.warm_up
        warm = () if w is None else tuple(_future(client, a, shared) for a in w.args)
        args = tuple(_future(client, a, shared) for a in t.args)
        row = (t.fn, None if w is None else w.key, None if w is None else w.fn, warm, args)
        for col, v in zip(columns, row):
            col.append(v)
    return client.map(_on_worker, *columns, key=[run_key(t) for t in tasks], pure=False)


def run_key(task: Task) -> str:
    """The Dask key of ``task``'s run: :data:`RUN_PREFIX` and its key. Dask groups tasks by
    their key's prefix (``dask.utils.key_split``) to learn how long they take; a bare hex
    digest is a prefix of its own, so every run would count as one of unknown length (half
    a second), and the scheduler would place and steal them by that."""
    return RUN_PREFIX + task.key


def _window(client) -> int:
    """How many tasks to keep submitted: :data:`PER_THREAD` per worker thread (at least
    that many)."""
    return PER_THREAD * max(1, sum(client.nthreads().values()))


def run_dask(client, tasks: Sequence[Task], on_row: Callable[[Task, dict], None]) -> None:
    """Run ``tasks`` on ``client``'s cluster; ``on_row`` is called here, once per key, as
    they complete.

    Tasks are submitted as others complete, in batches, up to :data:`PER_THREAD` per
    worker thread at a time (the threads recounted every :data:`RECOUNT` completions, as
    workers come and go): a worker's queue stays short, so little is in flight when it dies and the
    scheduler need not move queued tasks between workers; the scheduler holds a window of
    the sweep, not all of it; a batch is one graph (the scheduler's cost per graph is
    several milliseconds). The Shared values of the next :data:`LOOKAHEAD` tasks are
    submitted ahead of them (:func:`_prefetch`), and each is released once the last task
    that needs it is done, so the cluster holds the values of a window, not of the sweep.
    """
    client.register_plugin(WarmUp(), name=WARM_UP_PLUGIN)
    shared: dict = {}
    by_key = {run_key(t): t for t in tasks}
    uses = {run_key(t): _uses(t) for t in tasks}
    left: dict[str, int] = {}
    for keys in uses.values():
        for k in keys:
            left[k] = left.get(k, 0) + 1
    tasks = list(tasks)
    pos = 0
    running = as_completed(with_results=True)
    live: dict = {}

    def top_up(window: int) -> None:
        nonlocal pos
        if len(live) > window // 2:
            return
        batch = tasks[pos : pos + window - len(live)]
        pos += len(batch)
        for f in _submit(client, batch, shared):
            live[f.key] = f
            running.add(f)
        _prefetch(client, tasks[pos : pos + LOOKAHEAD], shared)

    def done_with(key: str) -> None:
        for k in uses.pop(key, ()):
            left[k] -= 1
            if left[k] == 0 and k in shared:
                shared.pop(k).release()

    window = _window(client)
    top_up(window)
    seen: set[str] = set()
    try:
        for i, (future, row) in enumerate(running, 1):
            live.pop(future.key, None)
            if future.key not in seen:
                seen.add(future.key)
                on_row(by_key[future.key], row)
                done_with(future.key)
            future.release()
            if i % RECOUNT == 0:
                window = _window(client)
            top_up(window)
    finally:
        client.cancel(list(live.values()))
        client.cancel(list(shared.values()))


@contextlib.contextmanager
def open_client(
    workers: int = 2, scheduler: str | None = None, timeout: float | None = None
) -> Iterator:
    """A dask.distributed Client: of the cluster at ``scheduler`` (``timeout`` seconds to
    connect; :func:`fuzzygk.comparison.sweep.open_client` has reached it and heard its
    identity first), or of a LocalCluster of ``workers`` processes with one thread each
    (closed on leaving).

    The local cluster's workers ignore SIGINT (:func:`_local_cluster`): Ctrl-C stops this
    process, which closes them, and they print nothing of it. Their scratch space (spill
    files, ``*.dirlock`` files) is a temporary folder removed on leaving, however the sweep
    ends."""
    if scheduler:
        kwargs = {} if timeout is None else {"timeout": timeout}
        try:
            client = Client(scheduler, **kwargs)
        except (TimeoutError, OSError) as exc:
            from fuzzygk.errors import InputError

            raise InputError(
                f"{scheduler}: cannot connect ({exc})", source="command line", field="--scheduler"
            ) from None
        with client:
            _wait_for_a_worker(client, scheduler, timeout)
            yield client
        return
    remove_stale_scratch()
    scratch = tempfile.mkdtemp(prefix=f"{SCRATCH_PREFIX}{os.getpid()}-")
    # the scheduler's scratch folder is removed at exit too, by Dask: not found, once this
    # one is gone
    logging.getLogger("distributed.diskutils").addFilter(_NotIn(scratch))
    try:
        with (
            dask.config.set({**QUIET_WORKERS, "temporary-directory": scratch}),
            _local_cluster(int(workers), scratch) as cluster,
            Client(cluster) as client,
        ):
            client.register_plugin(IgnoreInterrupts(), name=IgnoreInterrupts.name)
            yield client
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _wait_for_a_worker(client, scheduler: str, timeout: float | None) -> None:
    """Wait up to ``timeout`` seconds for the cluster to have a worker: a scheduler without
    one would hold the sweep's tasks for ever, saying nothing."""
    if client.nthreads():
        return
    try:
        client.wait_for_workers(1, timeout=timeout or 10.0)
    except (TimeoutError, OSError):
        from fuzzygk.errors import InputError

        raise InputError(
            f"{scheduler}: the scheduler has no worker (none joined within {timeout or 10:g} s); "
            f"start one with: dask worker {scheduler} --nthreads 1",
            source="command line",
            field="--scheduler",
        ) from None


#: The name of a local cluster's scratch folder in the temporary folder starts with this,
#: then the pid of the process that made it and ``-``.
SCRATCH_PREFIX = "fuzzygk-dask-"


def remove_stale_scratch(folder: str | None = None) -> list[str]:
    """Remove the scratch folders of local clusters whose process is gone (killed with
    SIGKILL or SIGTERM, it could not remove its own) from ``folder`` (the temporary folder);
    the paths removed. A folder whose pid is alive, or not a number, stays."""
    import re

    root = folder or tempfile.gettempdir()
    removed = []
    try:
        names = os.listdir(root)
    except OSError:
        return removed
    for name in names:
        m = re.fullmatch(re.escape(SCRATCH_PREFIX) + r"([0-9]+)-[A-Za-z0-9_]+", name)
        if m is None or _alive(int(m.group(1))):
            continue
        path = os.path.join(root, name)
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path, ignore_errors=True)
            removed.append(path)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # another user's, or not a pid: not ours to judge
    return True


class _NotIn(logging.Filter):
    """Drops the log records that name a path in ``folder``."""

    def __init__(self, folder: str):
        super().__init__()
        self.folder = folder

    def filter(self, record: logging.LogRecord) -> bool:
        return self.folder not in record.getMessage()


def check_identity(address: str, timeout: float, bad: Callable[[str], Exception]) -> None:
    """Dask's handshake with ``address`` and its identity within ``timeout`` seconds; ``bad(
    problem)`` raised when it does not answer or is not a Dask scheduler (say, an HTTP
    server: Dask would read its answer as the length of a message and try to allocate it)."""
    try:
        with ThreadPoolExecutor(1) as pool:  # a loop of its own, whatever runs here
            info = pool.submit(asyncio.run, _identity(address, timeout)).result()
    except TimeoutError:
        raise bad(f"connected, but no Dask scheduler answered within {timeout:g} s") from None
    except MemoryError:  # the length of a message Dask read in a foreign answer
        raise bad("not a Dask scheduler (it answers in another protocol)") from None
    except Exception as exc:  # noqa: BLE001 - whatever a foreign server makes Dask raise
        what = str(exc).strip().splitlines()[0][:120] if str(exc).strip() else type(exc).__name__
        raise bad(f"not a Dask scheduler ({what})") from None
    if not isinstance(info, dict) or info.get("type") != "Scheduler":
        raise bad(f"not a Dask scheduler (it says it is {_kind(info)})")


def _kind(info) -> str:
    return repr(info.get("type"))[:60] if isinstance(info, dict) else type(info).__name__


async def _identity(address: str, timeout: float):
    from distributed.comm import connect
    from distributed.security import Security

    async def ask():
        comm = await connect(address, timeout=timeout, **Security().get_connection_args("client"))
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    logger = logging.getLogger("distributed")
    level = logger.level
    logger.setLevel(logging.CRITICAL)  # the one line of the InputError says it all
    try:
        return await asyncio.wait_for(ask(), timeout)
    finally:
        logger.setLevel(level)


class IgnoreInterrupts(WorkerPlugin):
    """Dask worker plugin: the worker's process ignores SIGINT (a worker the nanny starts
    again after one died, too: plugins are set up on every worker that joins)."""

    name = "fuzzygk-ignore-interrupts"
    idempotent = True

    def setup(self, worker) -> None:
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def _local_cluster(workers: int, scratch: str) -> Iterator:
    """A LocalCluster of ``workers`` processes with one thread each, scratch space in
    ``scratch``, whose processes ignore SIGINT from their start.

    A terminal's Ctrl-C goes to every process of its foreground group, the workers too,
    which then print tracebacks as they die (and the nanny one for each worker it could not
    start). A process inherits an ignored signal from the one that starts it, so this
    process ignores SIGINT while the cluster spawns its workers (a fraction of a second:
    the cluster is built on a thread while this one watches the processes appear), then
    takes Ctrl-C again as it waits for them to connect."""
    box: dict = {}

    def build() -> None:
        try:
            box["cluster"] = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address="127.0.0.1:0",
                # a worker's own log lines are not for the user: a task's error reaches the
                # client as an exception, and at Ctrl-C a worker whose scheduler closed first
                # logs "Failed to communicate with scheduler" (ERROR) with a traceback
                silence_logs=logging.CRITICAL,
                local_directory=scratch,
            )
        except BaseException as exc:  # noqa: BLE001 - raised again in the caller's thread
            box["error"] = exc

    before = set(multiprocessing.active_children())
    started: set = set()
    thread = threading.Thread(target=build, name="fuzzygk-local-cluster", daemon=True)
    main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        thread.start()
        while thread.is_alive() and len(started) < workers:
            thread.join(0.01)
            started = set(multiprocessing.active_children()) - before
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old)
    try:
        try:
            thread.join()
        except BaseException:
            thread.join()  # Ctrl-C while the workers connect: close them once they are up
            if "cluster" in box:
                box["cluster"].close()
            raise
        if "error" in box:
            raise box["error"]
        with box["cluster"] as cluster:
            yield cluster
    finally:
        _reap(started | (set(multiprocessing.active_children()) - before))


def _reap(processes, timeout: float = 5.0) -> None:
    """Wait up to ``timeout`` seconds for the cluster's worker ``processes`` to end after it
    closed (its scratch space is removed next), then kill those left. A process's sentinel
    says it ended without reaping it (the nanny's thread does that)."""
    import time
    from multiprocessing.connection import wait

    deadline = time.monotonic() + timeout
    alive = list(processes)
    while alive and time.monotonic() < deadline:
        try:
            done = set(wait([p.sentinel for p in alive], max(deadline - time.monotonic(), 0)))
        except (OSError, ValueError):  # a sentinel closed: the nanny is done with it
            break
        alive = [p for p in alive if p.sentinel not in done]
    for p in alive:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            p.kill()
