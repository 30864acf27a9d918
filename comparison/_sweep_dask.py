"""The Dask side of :mod:`comparison.sweep` (imported only when a sweep runs on Dask).

Tasks are submitted under their keys, the :class:`~comparison.sweep.Shared` values they use
as tasks of their own (once per key); results are taken as they complete, on the client.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Callable, Iterator, Sequence

from distributed import Client, LocalCluster, WorkerPlugin, as_completed, get_worker

from .sweep import Shared, Task

#: Name of the worker plugin that warms a worker's planners up (:class:`WarmUp`).
WARM_UP_PLUGIN = "fuzzygk-warm-up"


class WarmUp(WorkerPlugin):
    """Dask worker plugin: calls each task's warm-up once in the worker's process."""

    name = WARM_UP_PLUGIN

    def __init__(self):
        self.done: set[str] = set()

    def setup(self, worker) -> None:
        self.done = set()

    def ensure(self, key: str, fn: Callable, args: tuple) -> None:
        if key not in self.done:
            fn(*args)
            self.done.add(key)


def _on_worker(fn, warm_key, warm_fn, n_warm: int, *args):
    """A task on a worker: its warm-up (the first ``n_warm`` args) once, then ``fn``."""
    if warm_fn is not None:
        plugin = get_worker().plugins.get(WARM_UP_PLUGIN)
        if plugin is None:
            warm_fn(*args[:n_warm])
        else:
            plugin.ensure(warm_key, warm_fn, args[:n_warm])
    return fn(*args[n_warm:])


def _future(client, value, futures: dict):
    """The future of a Shared value (submitted once per key), or ``value`` itself."""
    if not isinstance(value, Shared):
        return value
    if value.key not in futures:
        args = tuple(_future(client, a, futures) for a in value.args)
        futures[value.key] = client.submit(value.fn, *args, key=value.key, pure=False)
    return futures[value.key]


def run_dask(client, tasks: Sequence[Task], on_row: Callable[[Task, dict], None]) -> None:
    """Run ``tasks`` on ``client``'s cluster; ``on_row`` is called here, once per key, as
    they complete."""
    client.register_plugin(WarmUp(), name=WARM_UP_PLUGIN)
    shared: dict = {}
    by_key = {t.key: t for t in tasks}
    pending = []
    for t in tasks:
        w = t.warm_up
        warm = () if w is None else tuple(_future(client, a, shared) for a in w.args)
        args = tuple(_future(client, a, shared) for a in t.args)
        head = (t.fn, None if w is None else w.key, None if w is None else w.fn, len(warm))
        pending.append(client.submit(_on_worker, *head, *warm, *args, key=t.key, pure=False))
    seen: set[str] = set()
    try:
        for future, row in as_completed(pending, with_results=True):
            if future.key not in seen:
                seen.add(future.key)
                on_row(by_key[future.key], row)
            future.release()
    finally:
        client.cancel(pending)
        client.cancel(list(shared.values()))


@contextlib.contextmanager
def open_client(workers: int = 2, scheduler: str | None = None) -> Iterator:
    """A dask.distributed Client: of the cluster at ``scheduler``, or of a LocalCluster of
    ``workers`` processes with one thread each (closed on leaving)."""
    if scheduler:
        with Client(scheduler) as client:
            yield client
        return
    with (
        LocalCluster(
            n_workers=int(workers),
            threads_per_worker=1,
            processes=True,
            dashboard_address="127.0.0.1:0",
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client
