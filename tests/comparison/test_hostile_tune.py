"""``fuzzygk tune`` used carelessly: bad counts, suffixes, storages and outputs are one line
before any case is built; a study keeps its objective; one run holds a sqlite study, and
the trials a killed run left RUNNING are failed on resume; Ctrl-C prints one line.

The processes here are real (``python -m fuzzygk.cli tune``) where a lock, a signal or a
killed process is what is tested; their trials plan one case of one MovingAI map."""

from __future__ import annotations

import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest

from fuzzygk.cli import main
from fuzzygk.comparison.robustness import shipped_cases
from fuzzygk.comparison.tune import MAX_TRIALS, knots, tune
from fuzzygk.errors import InputError
from fuzzygk.fuzzy import FuzzySystem
from tests.comparison.conftest import small_scenario

REPO = Path(__file__).resolve().parents[2]
MAP = REPO / "data" / "movingai" / "room-32-32-4.map"
SMALL = ["--movingai", str(MAP), "--count", "1", "--validation-count", "0", "--no-shipped"]
SMALL += ["--no-progress"]


def _refused(capsys, argv, code: int, *words) -> str:
    """``fuzzygk tune ARGV`` exits ``code`` with one line naming ``words``, before any case
    is built (nothing on stdout: the case notes come first)."""
    assert main(["tune", *SMALL, *argv]) == code
    got = capsys.readouterr()
    assert got.out == "", got.out
    lines = got.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("fuzzygk: error: "), got.err
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


# -- counts and suffixes -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("--seed", "-5"),
        ("--seed", str(2**32)),
        ("--trials", "0"),
        ("--trials", "-1"),
        ("--trials", str(MAX_TRIALS + 1)),
        ("--trials", "99999999999999999999"),
        ("--count", "-1"),
        ("--validation-count", "-1"),
        ("--workers", "0"),
        ("--workers", "1000000000"),
        ("--study-name", ""),
        ("--storage", ""),
    ],
)
def test_a_bad_count_is_one_line_before_any_case(capsys, option, value):
    _refused(capsys, [option, value], 2, f"field '{option}'", value)


@pytest.mark.parametrize("name", ["best.json", "best", "best.toml.bak"])
def test_out_must_be_toml(tmp_path, capsys, name):
    out = tmp_path / name
    _refused(capsys, ["--out", str(out)], 2, "field '--out'", ".toml")
    assert not out.exists()


def test_the_tune_function_checks_its_counts_and_suffix(tmp_path):
    cases = shipped_cases([small_scenario()])
    with pytest.raises(InputError, match="seed = -5 must be an integer >= 0"):
        tune(cases, trials=1, seed=-5)
    with pytest.raises(InputError, match="is more than 1,000,000"):
        tune(cases, trials=MAX_TRIALS + 1)
    with pytest.raises(InputError, match="give a file ending in .toml"):
        tune(cases, trials=1, out=tmp_path / "best.json")


# -- storages ------------------------------------------------------------------------------------
def test_storage_urls_that_are_none(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _refused(capsys, ["--storage", "bogus://x"], 2, "no database 'bogus'")
    line = _refused(capsys, ["--storage", "tune/plain.db"], 2, "not a database URL")
    assert "sqlite:///tune/plain.db" in line
    try:  # the driver SQLAlchemy picks for postgresql://
        from sqlalchemy.engine import make_url

        make_url("postgresql://").get_dialect().import_dbapi()
    except ImportError:
        line = _refused(capsys, ["--storage", "postgresql://u:pw@127.0.0.1:1/x"], 2, "driver")
    else:  # installed: nothing listens on port 1
        line = _refused(capsys, ["--storage", "postgresql://u:pw@127.0.0.1:1/x"], 3, "refused")
    assert "pw" not in line  # the password is not shown
    assert list(tmp_path.iterdir()) == []


def test_an_in_memory_sqlite_storage_runs_without_a_heartbeat(capsys):
    """sqlite:// is this process's alone: no lock, no heartbeat thread (whose own connection
    would find no tables in its own in-memory database)."""
    assert main(["tune", *SMALL, "--trials", "1", "--storage", "sqlite://"]) == 0
    got = capsys.readouterr()
    assert "1 trials (1 added" in got.out, got.out
    assert got.err.splitlines() == ["no --out: the best rule base was not written"], got.err


def test_sqlite_storages_that_cannot_be_studies(tmp_path, capsys):
    yaml = tmp_path / "env1.yaml"
    shutil.copy(REPO / "maps" / "env1.yaml", yaml)
    other = tmp_path / "notes.db"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE notes (x)")
    con.commit()
    con.close()
    (tmp_path / "folder").mkdir()
    kept = {p: p.read_bytes() for p in (yaml, other)}
    url = f"sqlite:///{tmp_path}"
    _refused(capsys, ["--storage", f"{url}/env1.yaml"], 2, "not a sqlite database")
    _refused(capsys, ["--storage", f"{url}/notes.db"], 2, "something else (tables notes)")
    _refused(capsys, ["--storage", f"{url}/folder"], 3, "it is a folder")
    _refused(capsys, ["--storage", f"{url}/missing/s.db"], 3, "does not exist", "not made")
    assert not (tmp_path / "missing").exists()
    assert {p: p.read_bytes() for p in kept} == kept


def _chattr(flag: str, *paths: Path) -> None:
    subprocess.run(["chattr", flag, *map(str, paths)], check=True, capture_output=True)


def test_read_only_and_immutable_outputs_are_refused_before_any_case(tmp_path, capsys):
    """As root (a container), a read-only folder and an immutable file are made with chattr
    +i, which stops root too; as another user the folder is chmod 555 and no file can be
    made immutable."""
    ro, imm, db = tmp_path / "ro", tmp_path / "imm.toml", tmp_path / "imm.db"
    ro.mkdir()
    imm.write_text("# kept\n", encoding="utf-8")
    db.write_bytes(b"")
    root = os.geteuid() == 0
    if root:
        _chattr("+i", ro, imm, db)
    else:
        ro.chmod(0o555)
    try:
        _refused(capsys, ["--out", str(ro / "best.toml")], 3, "permission denied")
        _refused(capsys, ["--storage", f"sqlite:///{ro / 's.db'}"], 3, "permission denied")
        if root:
            _refused(capsys, ["--out", str(imm)], 3, "--out", "immutable")
            _refused(capsys, ["--storage", f"sqlite:///{db}"], 3, "--storage", "immutable")
    finally:
        if root:
            _chattr("-i", ro, imm, db)
        else:
            ro.chmod(0o755)
    assert imm.read_text(encoding="utf-8") == "# kept\n"


def test_out_onto_a_folder_or_under_a_file(tmp_path, capsys):
    (tmp_path / "d.toml").mkdir()
    (tmp_path / "f").write_text("", encoding="utf-8")
    _refused(capsys, ["--out", str(tmp_path / "d.toml")], 3, "it is a folder")
    _refused(capsys, ["--out", str(tmp_path / "f" / "best.toml")], 3, "is a file, not a folder")


# -- the objective -------------------------------------------------------------------------------
def test_a_study_refuses_a_resume_with_another_objective(tmp_path):
    from fuzzygk.comparison.robust_report import ScoreWeights

    case = shipped_cases([small_scenario()])
    storage, name = f"sqlite:///{tmp_path / 's.db'}", "objective"
    kw = {"storage": storage, "study_name": name}
    first = tune(case, trials=1, **kw)
    assert (first.trials, first.added) == (1, 1)
    with pytest.raises(InputError, match="on 1 training cases; this run has 2") as err:
        tune(case * 2, trials=1, **kw)
    assert "another --study-name" in str(err.value)
    with pytest.raises(InputError, match="with the score weights"):
        tune(case, trials=1, weights=ScoreWeights(failure=7.0), **kw)
    moved = shipped_cases([_moved_start()])
    with pytest.raises(InputError, match="other training cases of the same maps"):
        tune(moved, trials=1, **kw)
    assert tune(case, trials=1, **kw).trials == 2  # the same objective resumes
    assert tune(case * 2, trials=1, storage=storage, study_name="new").trials == 1


def _moved_start():
    from dataclasses import replace

    scn = small_scenario()
    return replace(scn, start=(5.0, 24.0))


# -- concurrency, killed and interrupted runs ----------------------------------------------------
#: A child ``fuzzygk tune`` whose trials after the first sleep (in the objective, after
#: planning) so that the parent can act while one is RUNNING.
CHILD = """
import sys, time
import fuzzygk.comparison.tune as t
from fuzzygk.cli import main
real, calls = t.evaluate, []
def slow(*args, **kwargs):
    calls.append(1)
    value = real(*args, **kwargs)
    if len(calls) > 1:
        time.sleep(120)
    return value
t.evaluate = slow
sys.exit(main(sys.argv[1:]))
"""


def _child(storage: str, *extra: str) -> subprocess.Popen:
    argv = [sys.executable, "-c", CHILD, "tune", *SMALL, "--storage", storage, *extra]
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _states(db: Path) -> list[str]:
    con = sqlite3.connect(f"{db.as_uri()}?mode=ro", uri=True)
    try:
        return [r[0] for r in con.execute("SELECT state FROM trials ORDER BY number")]
    except sqlite3.OperationalError:  # no tables yet
        return []
    finally:
        con.close()


def _wait_running(db: Path, proc: subprocess.Popen, seconds: float = 240) -> None:
    """Until trial 1 of ``db`` is RUNNING (trial 0, the baseline, complete)."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        assert proc.poll() is None, proc.communicate()
        if db.exists() and _states(db)[:2] == ["COMPLETE", "RUNNING"]:
            return
        time.sleep(0.2)
    proc.kill()
    raise AssertionError(f"no RUNNING trial: {proc.communicate()}")


def test_a_second_run_on_a_sqlite_study_is_refused_and_ctrl_c_is_one_line(tmp_path):
    db = tmp_path / "s.db"
    storage = f"sqlite:///{db}"
    first = _child(storage, "--trials", "3")
    try:
        _wait_running(db, first)
        lock = tmp_path / "s.db.lock"
        assert lock.read_text().strip() == str(first.pid)
        argv = [sys.executable, "-m", "fuzzygk.cli", "tune", *SMALL, "--storage", storage]
        second = subprocess.run([*argv, "--trials", "1"], capture_output=True, text=True)
        assert second.returncode == 3, second
        assert second.stderr.splitlines() == [
            f"fuzzygk: error: cannot write --storage {db}: another run (pid {first.pid}) is "
            f"tuning a study in it (lock {lock}); wait for it to end, or give another --storage"
        ]
        assert second.stdout == ""  # refused before its cases
        first.send_signal(signal.SIGINT)
        out, err = first.communicate(timeout=60)
    finally:
        if first.poll() is None:
            first.kill()
    assert first.returncode == 130, (out, err)
    assert err.splitlines() == ["fuzzygk: interrupted"]  # no Optuna log of the trial
    assert _states(db) == ["COMPLETE", "FAIL"]  # one baseline; the interrupted trial failed
    assert not lock.exists()


def test_a_killed_runs_trial_is_failed_on_resume(tmp_path, capsys):
    db = tmp_path / "s.db"
    storage = f"sqlite:///{db}"
    killed = _child(storage, "--trials", "3")
    try:
        _wait_running(db, killed)
    finally:
        killed.kill()
        killed.communicate()
    assert _states(db) == ["COMPLETE", "RUNNING"]
    assert (tmp_path / "s.db.lock").exists()  # left by the killed run; its lock is gone
    assert main(["tune", *SMALL, "--storage", storage, "--trials", "1"]) == 0
    got = capsys.readouterr()
    assert "marked 1 stale trial failed" in got.err, got.err
    assert "1 added" in got.out and "2 trials" in got.out, got.out
    assert _states(db) == ["COMPLETE", "FAIL", "COMPLETE"]  # the baseline ran once


def test_the_baseline_is_enqueued_again_only_when_it_never_completed():
    from fuzzygk.comparison.tune import _enqueue_baseline

    found = knots(FuzzySystem.from_toml().rulebase)
    declared = {k.name: k.value for k in found}
    study = optuna.create_study()
    trial = study.ask(fixed_distributions=None)
    trial.set_user_attr("baseline", True)
    study.tell(trial, state=optuna.trial.TrialState.FAIL)
    _enqueue_baseline(study, found)  # its baseline failed: it is tried again
    waiting = study.get_trials(states=(optuna.trial.TrialState.WAITING,))
    assert [t.user_attrs for t in waiting] == [{"baseline": True}]
    _enqueue_baseline(study, found)  # waiting: not twice
    assert len(study.get_trials(states=(optuna.trial.TrialState.WAITING,))) == 1
    study.optimize(lambda t: sum(t.suggest_float(k, v - 1, v + 1) for k, v in declared.items()), 1)
    _enqueue_baseline(study, found)  # complete: not again
    assert not study.get_trials(states=(optuna.trial.TrialState.WAITING,))


def test_two_runs_on_one_study_draw_different_trials_and_count_their_own():
    """Two runs on one (server) study that start together: trial n is seeded with seed + n,
    and each run counts the trials it added."""
    from fuzzygk.comparison.tune import _optimize, _sampler

    storage = optuna.storages.InMemoryStorage()
    space = {"x": (0.0, 1.0), "y": (0.0, 1.0)}
    a, b = (
        optuna.create_study(
            storage=storage, study_name="s", sampler=_sampler(0), load_if_exists=True
        )
        for _ in range(2)
    )

    def objective(trial):
        return sum(trial.suggest_float(k, *r) for k, r in space.items())

    def interleaved(trial):  # the other run adds a trial while this one runs
        b.optimize(objective, n_trials=1)
        return objective(trial)

    mine = _optimize(a, interleaved, 3, progress=False)
    assert len(mine) == 3 and len(a.trials) == 6
    params = [tuple(t.params.values()) for t in a.trials]
    assert len(set(params)) == 6  # no two trials alike
    again = optuna.create_study(sampler=_sampler(0))
    again.optimize(objective, n_trials=1)
    assert tuple(again.trials[0].params.values()) == params[0]  # trial 0: seed 0, as a's


def test_a_study_left_with_a_hot_journal_is_still_a_study(tmp_path):
    """A run killed in the middle of a write leaves ``study.db-journal`` (a hot journal): a
    read-only look cannot roll it back ('attempt to write a readonly database'), so the
    storage check reads it as Optuna's own connection would, and the resume goes on."""
    from fuzzygk.comparison.tune import check_storage

    db = tmp_path / "study.db"
    con = sqlite3.connect(db)
    con.execute("CREATE TABLE studies (x)")
    con.executemany("INSERT INTO studies VALUES (?)", [(i,) for i in range(20000)])
    con.commit()
    con.close()
    killed = (
        "import os, sqlite3\n"
        f"con = sqlite3.connect({str(db)!r}, isolation_level=None)\n"
        "con.execute('PRAGMA cache_size=1')\n"
        "con.execute('BEGIN IMMEDIATE')\n"
        "con.execute('UPDATE studies SET x = x + 1')\n"
        "os._exit(0)\n"
    )
    subprocess.run([sys.executable, "-c", killed], check=True)
    assert (tmp_path / "study.db-journal").stat().st_size > 0
    with pytest.raises(sqlite3.OperationalError, match="readonly"):
        sqlite3.connect(f"{db.as_uri()}?mode=ro", uri=True).execute(
            "SELECT name FROM sqlite_master"
        ).fetchall()
    check_storage(f"sqlite:///{db}")  # no error: an Optuna study, rolled back
    rows = sqlite3.connect(db).execute("SELECT min(x), max(x) FROM studies").fetchone()
    assert rows == (0, 19999)  # the killed run's half-done update undone
