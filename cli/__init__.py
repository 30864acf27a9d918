"""The ``fuzzygk`` command: guide, plan, bench, tune, replay, analyze, report, explain, rules.

The core (``fuzzygk``) computes; the command line is where files get written. This module
holds :func:`main`, the parser and the dispatch: each subcommand is a module of this
package (:data:`SUBCOMMANDS`: ``add_arguments(parser)`` and ``run(args)``), imported only
when its subcommand is parsed, so the recorders, the viewer and the comparison load only
for the subcommands that need them; argument helpers they share are in ``_args.py``, the
scenario and outputs of guide and plan in ``_scenario.py``. A subcommand that needs an
optional package which is not installed says which and how to install it (exit 2); any
other ImportError is a bug and shows its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys
import threading
from contextlib import contextmanager
from types import MappingProxyType

from fuzzygk import exitcodes
from fuzzygk.errors import FuzzyGKError, OutputError

#: The exit-code table at the end of every command's --help (kept as written).
EPILOG = exitcodes.EPILOG
RAW = argparse.RawDescriptionHelpFormatter

#: The subcommands: name -> (module with ``add_arguments(parser)`` and ``run(args)``, help).
#: Each module is imported only when its subcommand is parsed.
SUBCOMMANDS = MappingProxyType(
    {
        "guide": ("fuzzygk.cli.guide", "search space and Dijkstra guide sequence (paper sec. 3)"),
        "plan": ("fuzzygk.cli.plan", "the full Fuzzy-GK plan: the paper's Table 1"),
        "bench": ("fuzzygk.cli.bench", "compare Fuzzy-GK with A*, PRM, RRT and reactive fuzzy"),
        "tune": ("fuzzygk.cli.tune", "tune the rule base's memberships with Optuna"),
        "replay": ("fuzzygk.cli.replay", "replay an MCAP recording into Rerun"),
        "analyze": ("fuzzygk.cli.analyze", "rule-firing statistics over recordings (Polars)"),
        "report": ("fuzzygk.cli.report", "figures and an HTML page from recordings"),
        "explain": ("fuzzygk.cli.explain", "why one step did what it did (a rule viewer)"),
        "rules": ("fuzzygk.cli.rules", "check a rule base against scikit-fuzzy; show its rules"),
    }
)
#: This project's top-level packages: an ImportError inside them is a bug, not a missing
#: optional package.
OWN_PACKAGES = frozenset({"fuzzygk", "tests"})
#: How to install the packages whose import name is not their pip name, or that come with
#: an extra.
INSTALL_HINTS = MappingProxyType(
    {
        "ompl": 'python -m pip install -e ".[peers]"  (OMPL 2.x)',
        "rerun": "python -m pip install rerun-sdk",
        "PIL": "python -m pip install pillow",
        "yaml": "python -m pip install pyyaml",
        "skfuzzy": "python -m pip install scikit-fuzzy",
        "optuna": 'python -m pip install -e ".[tune]"',
        "rosbags": 'python -m pip install -e ".[ros2]"',
        "mcap_ros2": 'python -m pip install -e ".[ros2]"',
    }
)


class _Subcommand(argparse.ArgumentParser):
    """A subcommand parser; given ``module``, its arguments and its ``run`` come from that
    module, imported the first time the subcommand is parsed (so that ``fuzzygk plan``
    imports neither the viewer nor the comparison). Every subcommand's help ends with the
    exit codes (:data:`EPILOG`) unless it is given another epilog."""

    def __init__(self, *args, module: str | None = None, **kwargs):
        kwargs.setdefault("epilog", EPILOG)
        kwargs.setdefault("formatter_class", RAW)
        super().__init__(*args, **kwargs)
        self._module = module

    def parse_known_args(self, args=None, namespace=None):
        if self._module is not None:
            module = importlib.import_module(self._module)
            self._module = None
            module.add_arguments(self)
            self.set_defaults(func=module.run)
            if EPILOG not in (self.epilog or ""):  # the module set its own epilog
                self.epilog = f"{self.epilog}\n\n{EPILOG}" if self.epilog else EPILOG
                self.formatter_class = argparse.RawDescriptionHelpFormatter
        return super().parse_known_args(args, namespace)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="fuzzygk",
        description=__doc__.splitlines()[0],
        epilog=exitcodes.EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Subcommand)

    for name, (module, helptext) in SUBCOMMANDS.items():
        sub.add_parser(name, help=helptext, description=helptext, module=module)
    return ap


def _missing_package(exc: ImportError) -> str | None:
    """The optional package whose absence ``exc`` reports, or None when ``exc`` is a bug.

    A :class:`ModuleNotFoundError` whose top-level package cannot be found is a package
    that is not installed (one of ours only when the whole package is missing: an
    installation without it). Anything else is not: a module missing inside one of our
    packages, a name missing from a module, a broken installed package.
    """
    if not isinstance(exc, ModuleNotFoundError) or not exc.name:
        return None
    top = exc.name.partition(".")[0]
    if top in OWN_PACKAGES and exc.name != top:
        return None
    try:
        found = importlib.util.find_spec(top) is not None
    except (ImportError, ValueError):
        found = False
    return None if found else top


def _install_hint(package: str) -> str:
    if package in OWN_PACKAGES:
        return "python -m pip install -e .  (from the fuzzygk checkout: it ships this package)"
    return INSTALL_HINTS.get(package, f"python -m pip install {package}")


def _command(argv) -> str:
    """The subcommand named in ``argv`` (for messages), or ``fuzzygk``."""
    args = sys.argv[1:] if argv is None else argv
    return next((f"fuzzygk {a}" for a in args if a in SUBCOMMANDS), "fuzzygk")


def _interrupt_in(exc: BaseException) -> bool:
    """True when ``exc`` follows a KeyboardInterrupt: Ctrl-C inside a compiled kernel
    surfaces as ``SystemError: ... returned a result with an exception set``, and during a
    kernel's compilation as ``RuntimeError: no compiled object yet ...``, each with the
    KeyboardInterrupt as its context (or cause)."""
    seen = set()  # the whole chain (a kernel returning many arrays nests one per array)
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _interrupted() -> int:
    print("fuzzygk: interrupted", file=sys.stderr)
    return exitcodes.INTERRUPTED


def _is_terminal(stream) -> bool:
    return bool(getattr(stream, "isatty", lambda: False)())


#: The commands that plan, and so run the numba kernels; and about how long the first run of
#: ``fuzzygk plan`` spends compiling them (39-41 s on 2 cores, Python 3.11 to 3.13).
_COMPILING = ("plan", "guide", "bench", "tune")
_COMPILE_SECONDS = 40


@contextmanager
def _say_if_compiling():
    """While a command that plans runs, on a terminal: when the package's kernel cache is
    empty (the first run of these kernels on this machine), a line at once saying that they
    compile and where they are cached, then each kernel as numba compiles it (one line,
    rewritten) and a last line with their count and time. With the kernels cached, nothing
    (a kernel that compiles all the same is announced when it starts); nor to a script
    reading stderr."""
    from fuzzygk import _numba

    if not _is_terminal(sys.stderr):
        yield
        return
    import time

    start, count, cold = time.perf_counter(), [0], _numba.cache_is_cold()
    where = _numba.cache_folder() or "numba's cache"

    def say():
        print(
            "fuzzygk: compiling the numba kernels for this machine (first run; about "
            f"{_COMPILE_SECONDS} s); cached in {where}",
            file=sys.stderr,
            flush=True,
        )

    def progress(name):
        if not count[0] and not cold:
            say()
        count[0] += 1
        line = f"\r\x1b[K  [{count[0]}, {time.perf_counter() - start:.0f} s] {name}"
        print(line, end="", file=sys.stderr, flush=True)

    if cold:
        say()
    try:
        with _numba.watch_compiles(progress):
            yield
    finally:
        if count[0]:
            seconds = time.perf_counter() - start
            print(f"\r\x1b[K  {count[0]} kernels compiled in {seconds:.0f} s", file=sys.stderr)


class _StdoutFailed(Exception):
    """Standard output could not be written (a full disk, an I/O error); ``error`` is the
    OSError."""

    def __init__(self, error: OSError):
        super().__init__(error)
        self.error = error


class _GuardedStdout:
    """``sys.stdout`` while a command runs: a write or flush that fails (other than a closed
    pipe, which ends the command quietly) raises :class:`_StdoutFailed`, told apart from
    the OSErrors of the files a command writes."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise _StdoutFailed(exc) from None

    def flush(self):
        try:
            return self._stream.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise _StdoutFailed(exc) from None

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _silence_stdout(stream) -> None:
    """Point standard output's descriptor at /dev/null, so that Python's own flush at exit
    neither fails again nor prints "Exception ignored ..." (what is buffered is lost)."""
    import os

    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):
        return  # not a file (a test's capture): nothing is flushed at exit
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


def main(argv=None) -> int:
    """Run one command; the exit code is one of :data:`fuzzygk.exitcodes.EXIT_CODES`.

    Standard output is flushed before the exit code is returned: a full disk or an I/O
    error there is one line and exit 3, like any output that cannot be written."""
    stdout = sys.stdout
    sys.stdout = _GuardedStdout(stdout)
    try:
        try:
            code = _run(argv)
        except SystemExit:  # argparse's --help or usage error: its text is flushed too
            sys.stdout.flush()
            raise
        sys.stdout.flush()
        return code
    except _StdoutFailed as exc:
        _silence_stdout(stdout)
        reason = exc.error.strerror or type(exc.error).__name__
        print(f"fuzzygk: error: cannot write standard output: {reason}", file=sys.stderr)
        return exitcodes.OUTPUT
    except BrokenPipeError:  # e.g. `fuzzygk plan ... | head`
        _silence_stdout(stdout)
        return 0
    finally:
        sys.stdout = stdout


def console() -> int:
    """The ``fuzzygk`` program (``python -m fuzzygk.cli``, the console script): :func:`main`,
    then a Ctrl-C that comes once the exit code is known is ignored (the work is over; it
    would end the process by SIGINT, with no word, instead of with that code)."""
    import signal

    code = main()
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    return code


def _run(argv) -> int:
    from ._interrupt import one_interrupt

    try:
        args = build_parser().parse_args(argv)
        with one_interrupt():  # one KeyboardInterrupt per Ctrl-C, in every command
            if getattr(args, "command", None) in _COMPILING:
                with _say_if_compiling():
                    return int(args.func(args) or 0)
            return int(args.func(args) or 0)
    except OutputError as exc:
        print(f"fuzzygk: error: {exc}", file=sys.stderr)
        return exitcodes.OUTPUT
    except FuzzyGKError as exc:
        print(f"fuzzygk: error: {exc}", file=sys.stderr)
        return exitcodes.USAGE
    except ImportError as exc:
        package = _missing_package(exc)
        if package is None:
            raise  # a real bug: show the traceback
        print(
            f"{_command(argv)}: needs the Python package '{package}', which is not "
            f"installed; install it with: {_install_hint(package)}",
            file=sys.stderr,
        )
        return exitcodes.USAGE
    except KeyboardInterrupt:
        return _interrupted()
    except (BrokenPipeError, _StdoutFailed):
        raise  # main's: standard output failed
    except Exception as exc:  # Ctrl-C inside numba: a SystemError or RuntimeError after it
        if _interrupt_in(exc):
            return _interrupted()
        raise


if __name__ == "__main__":
    sys.exit(main())
