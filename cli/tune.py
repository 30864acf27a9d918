"""``fuzzygk tune``: the command-line glue of :func:`fuzzygk.comparison.tune.tune`.

The training and validation cases are those of the robustness benchmark
(:func:`fuzzygk.comparison.robustness.movingai_cases`): ``--count`` entries of the training split
and ``--validation-count`` of the validation split of each MovingAI map (default: the nine
of ``data/movingai`` at ``--scale auto``), the robustness benchmark's robot starting at speed 0
with a random heading; the shipped scenarios ``maps/*.yaml`` train too unless ``--no-shipped``.
``fuzzygk`` (:mod:`fuzzygk.cli`) imports this module only when ``tune`` runs; Optuna only
when the study starts.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from fuzzygk.cli.robust import scale_arg
from fuzzygk.comparison.tune import (
    FRACTION,
    check_counts,
    check_out_suffix,
    check_storage,
    sqlite_file,
    study_lock,
)
from fuzzygk.errors import InputError

#: The repository's MovingAI maps and shipped scenarios (beside the package in a checkout).
REPO = Path(__file__).resolve().parents[1]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``tune`` subcommand's arguments."""
    p.add_argument(
        "--movingai",
        type=Path,
        action="append",
        default=[],
        metavar="MAP.map",
        help="MovingAI maps (default: every data/movingai/*.map)",
    )
    p.add_argument("--scale", type=scale_arg, default="auto", help="K or auto (default)")
    p.add_argument("--count", type=int, default=4, help="training entries per map (default 4)")
    p.add_argument(
        "--validation-count", type=int, default=4, help="validation entries per map (default 4)"
    )
    p.add_argument("--no-shipped", action="store_true", help="do not train on maps/*.yaml")
    p.add_argument("--trials", type=int, default=20, help="trials to add (default 20)")
    p.add_argument("--seed", type=int, default=0, help="TPE and the scenarios (default 0)")
    p.add_argument("--storage", help="Optuna RDB storage, e.g. sqlite:///study.db (resumable)")
    p.add_argument("--study-name", default="fuzzygk-tune", help="(default %(default)s)")
    p.add_argument("--rule-base", type=Path, metavar="FILE", help="start from this rule base")
    p.add_argument(
        "--out", type=Path, metavar="FILE.toml", help="write the best rule base (a .toml file)"
    )
    p.add_argument(
        "--fraction",
        type=float,
        default=FRACTION,
        help="how far a breakpoint may move, share of its universe (default %(default)s)",
    )
    p.add_argument("--inputs", help="comma-separated inputs to tune (default: all)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--verbose", action="store_true", help="Optuna's log of every trial")
    p.add_argument(
        "--workers",
        type=int,
        default=1,
        metavar="N",
        help="plan each trial's cases on a local Dask cluster of N processes (default 1: "
        "here, without Dask); the scores are the same",
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="or on the Dask cluster there")


def _maps(args) -> list[Path]:
    """The MovingAI maps, each a regular file (named before its ``.scen`` is looked for)."""
    from fuzzygk.maps import check_file

    maps = list(args.movingai) or sorted((REPO / "data" / "movingai").glob("*.map"))
    if not maps and args.no_shipped:
        raise InputError("no MovingAI maps and --no-shipped: nothing to tune on", field="movingai")
    for mp in maps:
        check_file(Path(mp), str(mp))
    return maps


def _inputs(args) -> list[str] | None:
    """The input names of ``--inputs`` (None: every input); an empty list or name is refused."""
    if args.inputs is None:
        return None
    names = [v.strip() for v in args.inputs.split(",")]
    if not all(names):
        raise InputError(
            f"--inputs {args.inputs!r} names an empty input: give comma-separated input names "
            "(default: every input)",
            field="--inputs",
        )
    return names


def _shipped(args) -> list:
    """The shipped scenarios (loaded), or none with ``--no-shipped``."""
    if args.no_shipped:
        return []
    from fuzzygk.scenario import load_scenario

    return [load_scenario(p) for p in sorted((REPO / "maps").glob("*.yaml"))]


def check_counts_of(args) -> None:
    """The counts and the seed, before anything is read: ``--trials`` 1 to
    :data:`~fuzzygk.comparison.tune.MAX_TRIALS`, ``--count`` >= 1, ``--validation-count`` >= 0,
    ``--workers`` and ``--scheduler`` as the Dask sweep checks them
    (:func:`fuzzygk.comparison.sweep.check_cluster`), ``--seed`` in [0, 2**32).

    Raises
    ------
    InputError
        Naming the option (exit 2).
    """
    from fuzzygk.comparison.sweep import check_cluster

    for flag, least in (("count", 1), ("validation_count", 0)):
        value, option = getattr(args, flag), f"--{flag.replace('_', '-')}"
        if value < least:
            raise InputError(f"{option} {value} must be >= {least}", field=option)
    check_counts(args.trials, args.seed, names=("--trials", "--seed"))
    check_cluster(args.workers, args.scheduler)
    _inputs(args)
    if not args.study_name.strip():
        raise InputError("--study-name is empty; give a name", field="--study-name")


def check_outputs_of(args, shipped) -> None:
    """``--storage`` checked (:func:`~fuzzygk.comparison.tune.check_storage`), ``--out`` a
    ``.toml`` file that can be replaced, and both against everything tune reads (maps,
    ``.scen`` files, shipped scenarios and their images, the rule base) and each other,
    links followed, before any case is built or trial run (see
    :func:`fuzzygk.recorders.outputs.check_outputs`).

    Raises
    ------
    InputError
        Naming the option and the input it would overwrite, a suffix other than .toml, a
        storage that is not one (exit 2).
    OutputError
        An output that cannot be written (exit 3).
    """
    from fuzzygk.fuzzy.rulebase import load_rulebase
    from fuzzygk.fuzzy.system import default_rulebase_path
    from fuzzygk.recorders.outputs import check_outputs

    if args.rule_base is not None:
        load_rulebase(args.rule_base)  # read and checked before the cases are built
    inputs = {"the rule base": args.rule_base or default_rulebase_path()}
    for mp in _maps(args):
        inputs[f"the MovingAI map {mp}"] = mp
        inputs[f"the MovingAI scenarios {mp.with_suffix('.scen')}"] = mp.with_suffix(".scen")
    for scn in shipped:
        inputs[f"the scenario {scn.source}"] = scn.source
        inputs[f"the map of the scenario {scn.source}"] = scn.map.source
    db = sqlite_file(args.storage)
    check_outputs({"--storage": db}, inputs)
    check_storage(args.storage)
    check_outputs({"--out": args.out}, inputs | {"the Optuna study of --storage": db})
    check_out_suffix(args.out)  # check_outputs found it replaceable (not immutable)


def collect(args, shipped=None):
    """(train, validation, notes): the cases of ``args`` (``shipped``: the shipped scenarios
    already loaded, by default those of ``args``)."""
    from fuzzygk.comparison.robustness import benchmark_robot, movingai_cases, shipped_cases

    check_counts_of(args)
    robot = benchmark_robot()
    train, validation, notes = [], [], []
    train.extend(shipped_cases(_shipped(args) if shipped is None else shipped))
    for mp in _maps(args):
        for split, count, into in (
            ("train", args.count, train),
            ("validation", args.validation_count, validation),
        ):
            if count == 0:
                continue
            sel = movingai_cases(
                mp, robot=robot, count=count, scale=args.scale, seed=args.seed, split=split
            )
            into.extend(sel.cases)
            notes.append(f"{split}: " + sel.note(mp.stem, robot))
    return train, validation, notes


def run(args) -> int:
    """Tune, print the scores, write ``--out``."""
    if not args.verbose:
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
    check_counts_of(args)
    shipped = _shipped(args)
    check_outputs_of(args, shipped)
    with study_lock(args.storage):  # before the cases: a second run is refused at once
        train, validation, notes = collect(args, shipped)
        for n in notes:
            print(n)
        print(f"{len(train)} training cases, {len(validation)} validation cases")
        t0 = time.perf_counter()
        with _client(args) as client:
            res = _tune(args, train, validation, client)
    seconds = time.perf_counter() - t0
    _report(res, seconds)
    return 0


def _client(args):
    """A Dask client for ``--workers`` / ``--scheduler``, or a null context (None)."""
    import contextlib

    if args.workers < 1:
        raise InputError(f"--workers {args.workers} must be >= 1", field="--workers")
    if args.workers == 1 and not args.scheduler:
        return contextlib.nullcontext()
    from fuzzygk.comparison.sweep import open_client

    return open_client(args.workers, args.scheduler)


def _tune(args, train, validation, client):
    from fuzzygk.comparison.tune import tune

    same = ("rule_base", "trials", "seed", "storage", "study_name", "out", "fraction")
    return tune(
        train,
        validation,
        **{name: getattr(args, name) for name in same},  # tune's options, as the CLI's
        variables=_inputs(args),
        progress=not args.no_progress,
        client=client,
    )


def _report(res, seconds: float) -> None:
    if res.stale:
        print(
            f"marked {res.stale} stale trial{'s' if res.stale > 1 else ''} failed: left "
            "running by a run that died",
            file=sys.stderr,
        )
    print(
        f"study {res.study_name}: {res.trials} trials ({res.added} added, "
        f"{res.trial_seconds:.1f} s per trial; {seconds:.1f} s with the validation); "
        f"best trial {res.best_trial}"
    )
    print(f"training score   {res.train_score:.3f} (input rule base {res.baseline_train:.3f})")
    print(
        f"validation score {res.validation_score:.3f} "
        f"(input rule base {res.baseline_validation:.3f})"
    )
    if res.path is not None:
        print(f"wrote {res.path}")
    else:
        print("no --out: the best rule base was not written", file=sys.stderr)
