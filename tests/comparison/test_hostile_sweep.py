"""A careless or hostile user of ``fuzzygk bench`` and of its Dask layer
(:mod:`fuzzygk.comparison.sweep`): schedulers that do not answer, absurd counts, a dataset
folder written twice at once or holding files of another kind, Ctrl-C on a local cluster.
Each ends in one line and the exit code of :mod:`fuzzygk.exitcodes`, quickly."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import polars as pl
import pytest

from fuzzygk.cli import main
from fuzzygk.comparison import sweep
from fuzzygk.errors import InputError
from tests.conftest import MAPS, MOVINGAI, REPO

ENV1 = str(MAPS / "env1.yaml")
ROOM = str(MOVINGAI / "room-32-32-4.map")
#: One cheap run: A* on env1.
ONE_RUN = ["bench", ENV1, "--planners", "astar", "--no-progress"]


def _env() -> dict:
    path = os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])
    return dict(os.environ, PYTHONPATH=path)


def run_main(argv, capsys, deadline: float = 30.0) -> tuple[int, str, str, float]:
    """``main(argv)`` on a thread: (exit code, stdout, stderr, seconds); a failure, not a
    hang, when it does not end within ``deadline`` seconds."""
    box: dict = {}

    def target():
        try:
            box["code"] = main(argv)
        except BaseException as exc:  # noqa: BLE001 - reported below
            box["error"] = exc

    t0 = time.monotonic()
    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(deadline)
    seconds = time.monotonic() - t0
    assert not thread.is_alive(), f"{argv} still running after {deadline:g} s"
    if "error" in box:
        raise box["error"]
    out, err = capsys.readouterr()
    return box["code"], out, err, seconds


def one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# -- schedulers that cannot be used (8, 19) ------------------------------------------------------
class Server:
    """A TCP server on a thread: ``silent`` accepts and never answers, ``http`` answers
    every connection with an HTTP error and keeps it open."""

    def __init__(self, kind: str):
        self.kind = kind
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.address = f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"
        self.conns: list = []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            if self.kind == "http":
                try:
                    conn.recv(65536)
                    conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
                except OSError:
                    pass

    def close(self):
        self.sock.close()
        for c in self.conns:
            c.close()


@pytest.fixture
def short_timeout():
    """Dask's connect timeout set to 1 s (``fuzzygk`` then waits that long, not 10 s)."""
    import dask
    import distributed  # noqa: F401 - its defaults loaded first, or leaving the set drops them

    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        assert sweep.connect_timeout() == 1.0
        yield


@pytest.mark.parametrize(
    ("kind", "said"),
    [
        ("silent", "connected, but no Dask scheduler answered within 1 s"),
        ("http", "not a Dask scheduler (it answers in another protocol)"),
    ],
)
def test_a_server_that_is_not_a_scheduler_is_one_line_within_the_timeout(
    kind, said, short_timeout, capsys
):
    server = Server(kind)
    try:
        code, _, err, seconds = run_main([*ONE_RUN, "--scheduler", server.address], capsys)
    finally:
        server.close()
    assert code == 2
    assert said in one_line(err) and server.address in err and "--scheduler" in err
    assert seconds < 20


def test_the_connect_timeout_is_ten_seconds_unless_dask_is_told_otherwise():
    assert sweep.connect_timeout() == sweep.CONNECT_SECONDS == 10.0


def _free_port() -> int:
    with socket.create_server(("127.0.0.1", 0)) as s:
        return s.getsockname()[1]


def test_nothing_listening_is_one_line_at_once(capsys):
    address = f"tcp://127.0.0.1:{_free_port()}"
    code, _, err, seconds = run_main([*ONE_RUN, "--scheduler", address], capsys)
    assert code == 2 and "nothing listens there (connection refused)" in one_line(err)
    assert seconds < 20  # Dask alone retries for 30 s, then raises OSError


@pytest.mark.parametrize(
    ("address", "said"),
    [
        ("::::", "an IPv6 address is written in brackets"),
        ("bogus://x:1", "the scheme 'bogus' is not one of tcp://"),
        ("tcp://host:99999", "the port '99999' must be a number from 1 to 65535"),
        ("tcp://host", "the address needs a port"),
        ("tcp://[not-v6]:8786", "'not-v6' is not an IPv6 address"),
        ("tcp://a b:8786", "is not a host name"),
    ],
)
def test_a_malformed_address_is_refused_before_connecting(address, said, capsys, monkeypatch):
    monkeypatch.setattr(socket, "create_connection", None)  # never called
    code, _, err, _ = run_main([*ONE_RUN, "--scheduler", address], capsys)
    assert code == 2 and said in one_line(err) and "--scheduler" in err


def test_a_scheduler_without_workers_is_one_line_within_the_timeout(short_timeout, capsys):
    """The sweep's tasks would wait for a worker for ever."""
    import distributed

    with distributed.LocalCluster(
        n_workers=0,
        processes=False,
        protocol="tcp://",
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
        silence_logs=50,
    ) as cluster:
        address = cluster.scheduler_address
        code, _, err, seconds = run_main([*ONE_RUN, "--scheduler", address], capsys)
    assert code == 2 and f"{address}: the scheduler has no worker" in one_line(err)
    assert seconds < 20


def test_an_empty_address_is_not_taken_for_none(capsys):
    code, out, err, _ = run_main([*ONE_RUN, "--scheduler", ""], capsys)
    assert code == 2 and "the address needs a port" in one_line(err) and "runs in" not in out


def test_addresses_are_written_in_full():
    assert sweep.check_scheduler("10.0.0.1:8786") == "tcp://10.0.0.1:8786"
    assert sweep.check_scheduler("TLS://[::1]:8786") == "tls://[::1]:8786"
    assert sweep.parse_scheduler("ws://node-1.example:80") == ("ws", "node-1.example", 80)


# -- workers without bound (10) ------------------------------------------------------------------
def test_workers_are_bounded_before_any_cluster_starts(capsys, monkeypatch):
    from fuzzygk.comparison import _sweep_dask

    def no_cluster(*args, **kwargs):
        raise AssertionError("a cluster was started")

    monkeypatch.setattr(_sweep_dask, "LocalCluster", no_cluster)
    top = sweep.max_workers()
    assert top == sweep.WORKERS_PER_CPU * len(os.sched_getaffinity(0))
    code, _, err, _ = run_main([*ONE_RUN, "--workers", "1000000000"], capsys)
    assert code == 2
    assert f"--workers 1000000000 is more than {top} (4 per CPU" in one_line(err)
    for bad in (top + 1, 0, -3, 2.5, True):  # what fuzzygk tune's --workers goes through
        with pytest.raises(InputError, match="--workers"):
            sweep.open_client(bad)
    assert sweep.check_cluster(top, None) == (top, None)


# -- a dataset folder written twice at once (12) -------------------------------------------------
HOLD = """
import sys, time
from fuzzygk.comparison.sweep import dataset_lock
with dataset_lock(sys.argv[1]):
    print("held", flush=True)
    time.sleep(120)
"""


def test_a_second_sweep_into_a_folder_is_refused_until_the_first_ends(tmp_path, capsys):
    out = tmp_path / "ds"
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(out)], env=_env(), stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        note = json.loads((out / sweep.LOCK_NAME).read_text())
        assert note["pid"] == holder.pid
        code, _, err, _ = run_main([*ONE_RUN, "--out", str(out)], capsys)
        line = one_line(err)
        assert code == 3
        assert f"another sweep (pid {holder.pid} on " in line
        assert str(out / sweep.LOCK_NAME) in line
        assert sweep.dataset_files(out) == []  # it planned nothing
    finally:
        holder.kill()  # SIGKILL: its lock file stays, its lock goes with it
        holder.wait()
        holder.stdout.close()
    assert (out / sweep.LOCK_NAME).exists()
    code, out_text, err, _ = run_main([*ONE_RUN, "--out", str(out)], capsys)
    assert code == 0, err
    assert "1 runs in" in out_text
    assert not (out / sweep.LOCK_NAME).exists()  # taken over, and removed at the end
    rows = pl.read_parquet(str(out / "*" / "*" / "*.parquet"))  # README's recipe
    assert rows.height == 1 and rows["key"].n_unique() == 1


def test_the_lock_is_reentrant_in_one_process_and_free_once_left(tmp_path):
    with sweep.dataset_lock(tmp_path / "ds") as lock, sweep.dataset_lock(tmp_path / "ds"):
        assert lock.exists()
    assert not lock.exists()
    with sweep.dataset_lock(tmp_path / "ds"):
        pass


# -- files that are not a sweep's in the dataset folder (20) -------------------------------------
def _part(out: Path, name: str = "part-0123456789abcdef01234567.parquet") -> Path:
    folder = out / "map=env1" / "planner=astar"
    folder.mkdir(parents=True, exist_ok=True)
    return folder / name


@pytest.mark.parametrize("kind", ["truncated", "empty", "foreign", "wrong-type"])
def test_a_part_that_is_not_a_sweeps_is_named_and_kept(kind, tmp_path, capsys):
    out = tmp_path / "ds"
    assert main([*ONE_RUN, "--out", str(out)]) == 0
    good = sweep.dataset_files(out)[0]
    bad = _part(out)
    if kind == "truncated":
        bad.write_bytes(good.read_bytes()[:-40])
    elif kind == "empty":
        bad.write_bytes(b"")
    elif kind == "foreign":
        pl.DataFrame({"x": [1, 2]}).write_parquet(bad)
    else:
        pl.read_parquet(good).with_columns(pl.lit(1).alias("key")).write_parquet(bad)
    before = bad.read_bytes()
    capsys.readouterr()
    code, _, err, _ = run_main([*ONE_RUN, "--out", str(out)], capsys)
    line = one_line(err)
    assert code == 2 and str(bad) in line and "move it out of the dataset folder" in line
    assert bad.read_bytes() == before  # a user's file is never deleted nor moved here
    bad.rename(tmp_path / bad.name)
    code, text, err, _ = run_main([*ONE_RUN, "--out", str(out)], capsys)
    assert code == 0 and "1 found done" in text


def test_a_killed_sweeps_half_written_file_is_removed_on_resume(tmp_path, capsys):
    """README's recipe (a glob) reads hidden files too: a temporary file a SIGKILL left
    would break it; a resumed sweep removes it (its name is the sweep's own)."""
    out = tmp_path / "ds"
    temp = _part(out, ".part-0123456789abcdef01234567.parquet.89abcdef.tmp.parquet")
    temp.write_bytes(b"PAR1 half written")
    look_alike = _part(out, ".part-mine.parquet.tmp.parquet")  # not a name of the sweep's
    look_alike.write_bytes(b"PAR1")
    code, _, err, _ = run_main([*ONE_RUN, "--out", str(out)], capsys)
    assert code == 0, err
    assert not temp.exists() and look_alike.exists()
    look_alike.unlink()
    assert pl.read_parquet(str(out / "*" / "*" / "*.parquet")).height == 1


# -- robustness runs that plan nothing, counts and seeds (14, 22) --------------------------------
@pytest.mark.parametrize(
    ("extra", "said"),
    [
        (["--start-speed", "-3"], "start speed -3.0 must be a number in [0, max_speed = 4]"),
        (["--start-speed", "nan"], "start speed nan must be a number in [0, max_speed"),
        (["--start-speed", "inf"], "start speed inf must be a number in [0, max_speed"),
        (["--start-speed", "9"], "start speed 9.0 must be a number in [0, max_speed = 4]"),
        (["--heading-seed", "-1"], "--heading-seed = -1 must be an integer >= 0"),
        (["--count", "0"], "--count 0 must be from 1 to 100,000"),
        (["--count", str(10**20)], f"--count {10**20} must be from 1 to 100,000"),
        (["--seeds", "-1"], "--seeds -1 must be from 1 to 1,000"),
        (["--seeds", "1000000000"], "--seeds 1000000000 must be from 1 to 1,000"),
        (["--time-repeats", "1000000"], "--time-repeats 1000000 must be from 1 to 100"),
        (["--ompl-time", "nan"], "--ompl-time nan must be a number of seconds in (0, 3600]"),
        (["--ompl-time", "-1"], "--ompl-time -1 must be a number of seconds in (0, 3600]"),
    ],
)
@pytest.mark.parametrize("robustness", [True, False])
def test_bad_counts_seeds_and_speeds_are_one_line(extra, said, robustness, capsys):
    argv = ["bench", "--movingai", ROOM, "--count", "1", "--no-progress", *extra]
    argv += ["--robustness"] if robustness else ["--planners", "astar"]
    code, out, err, _ = run_main(argv, capsys)
    assert code == 2 and said in one_line(err)
    assert "score" not in out


def test_a_robustness_run_of_no_case_is_refused_and_never_scored(capsys):
    """room-32-32-4 at scale 2 has no entry a 4 x 4 robot fits: no plan, no score (the
    score of no rows was 100, as if every plan had failed)."""
    from fuzzygk.comparison import robust_report
    from fuzzygk.comparison.robustness import row_schema

    code, out, err, _ = run_main(
        ["bench", "--robustness", "--movingai", ROOM, "--count", "2", "--no-progress"], capsys
    )
    assert code == 2 and "no case to plan" in one_line(err)
    assert "0 scenarios" in out and "score" not in out and "%" not in out
    assert robust_report.score(pl.DataFrame(schema=row_schema())) != 100.0
    with pytest.raises(InputError, match="start speed -3"):
        from fuzzygk.comparison.robustness import benchmark_robot, movingai_cases

        movingai_cases(ROOM, robot=benchmark_robot(), count=1, start_speed=-3)


# -- Ctrl-C on a local cluster (16, 25) ----------------------------------------------------------
@pytest.mark.slow
def test_ctrl_c_on_a_local_cluster_says_one_line_and_leaves_no_scratch(tmp_path):
    """SIGINT to the whole process group (a terminal's Ctrl-C) as the sweep runs on two
    workers: exit 130, only "fuzzygk: interrupted" (no worker's traceback), nothing left in
    TMPDIR (Dask's scratch space and its *.dirlock files), and the rows written so far
    read back one per run."""
    scratch, out = tmp_path / "tmp", tmp_path / "ds"
    scratch.mkdir()
    argv = [sys.executable, "-m", "fuzzygk.cli", "bench", "--movingai", ROOM, "--scale", "4"]
    argv += ["--count", "20", "--planners", "astar,fuzzygk", "--workers", "2"]
    argv += ["--progress", "--out", str(out)]
    proc = subprocess.Popen(
        argv,
        env=dict(_env(), TMPDIR=str(scratch)),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its own group, as a terminal's foreground job
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    seen = b""
    try:
        while b"sweep: " not in seen:  # the workers are up and running tasks
            chunk = proc.stderr.read1(4096)
            assert chunk, seen.decode()
            seen += chunk
        os.killpg(proc.pid, signal.SIGINT)
        rest = proc.stderr.read()
        code = proc.wait(60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stderr.close()
    err = (seen + rest).decode()
    lines = [ln for ln in err.replace("\r", "\n").splitlines() if ln.strip()]
    assert code == 130, err
    assert lines[-1] == "fuzzygk: interrupted"
    assert all(ln.startswith("sweep: ") for ln in lines[:-1]), err
    time.sleep(1)  # a worker left behind would still be writing
    assert [p for p in scratch.rglob("*")] == []
    if sweep.dataset_files(out):
        keys = pl.read_parquet(sweep.dataset_files(out))["key"]
        assert keys.n_unique() == keys.len()


def test_the_scratch_of_a_killed_cluster_is_removed_by_the_next(tmp_path):
    """SIGKILL or SIGTERM leave the process no time to remove its cluster's scratch folder:
    the next local cluster removes those of processes that are gone, and only those."""
    from fuzzygk.comparison import _sweep_dask

    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    prefix = _sweep_dask.SCRATCH_PREFIX
    dead = tmp_path / f"{prefix}{gone.pid}-abc123"
    mine = tmp_path / f"{prefix}{os.getpid()}-def456"
    other = tmp_path / f"{prefix}notapid-x"
    for d in (dead, mine, other):
        (d / "dask-scratch-space").mkdir(parents=True)
        (d / "dask-scratch-space" / "worker-1.dirlock").write_text("")
    assert _sweep_dask.remove_stale_scratch(str(tmp_path)) == [str(dead)]
    assert not dead.exists() and mine.exists() and other.exists()
