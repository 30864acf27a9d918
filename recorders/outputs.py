"""Output files, for every command alike: checked before the work starts, written whole.

* :func:`check_outputs` runs before any work: an output that is also an input (the
  scenario, its map image, an attachment, the recording being read; links followed) or
  another output is a usage error (:class:`fuzzygk.errors.InputError`, exit 2); a folder
  that cannot be made or written, or a folder where a file should be, is an
  :class:`fuzzygk.errors.OutputError` (exit 3). The check creates nothing. Missing parent
  folders are created when the file is written (the one rule for all outputs).
* :func:`atomic` writes a file under a temporary name in its folder and renames it over
  the target only when complete, so a failing or interrupted run leaves an existing file
  as it was.
* The recorders stream into :func:`partial_path` (``run.mcap.partial``) and rename it when
  the plan ends; an interrupted recording stays there, readable.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
from collections.abc import Iterator, Mapping
from pathlib import Path

from fuzzygk.errors import InputError, OutputError

__all__ = [
    "PARTIAL_SUFFIX",
    "atomic",
    "check_outputs",
    "commit_partial",
    "partial_path",
    "same_file",
    "why",
    "write_bytes",
    "write_text",
]

#: The suffix of a recording that was cut short (``run.mcap.partial``).
PARTIAL_SUFFIX = ".partial"


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """True when ``a`` and ``b`` name the same file: the same path once resolved (links
    followed), or, both existing, the same inode (hard links, bind mounts)."""
    pa, pb = Path(a), Path(b)
    try:
        if pa.resolve() == pb.resolve():
            return True
        return pa.exists() and pb.exists() and os.path.samefile(pa, pb)
    except OSError:
        return False


def check_outputs(
    outputs: Mapping[str, str | os.PathLike | None],
    inputs: Mapping[str, str | os.PathLike | None] | None = None,
    *,
    folders: frozenset[str] | set[str] = frozenset(),
) -> dict[str, Path]:
    """Check every output before anything is computed or written.

    Parameters
    ----------
    outputs : mapping
        Option (``"--mcap"``) -> output path; None entries are skipped.
    inputs : mapping
        What the command reads: label (``"the scenario"``) -> path; None entries skipped.
    folders : set of str
        The options in ``outputs`` that name a folder (``report --out``), not a file.

    Returns
    -------
    dict
        Option -> output path, for the outputs given.

    Raises
    ------
    InputError
        An output is an input, or two outputs are the same file (exit 2).
    OutputError
        An output's folder cannot be made or written to, or a folder stands where a file
        goes (or a file where a folder goes) (exit 3).
    """
    given = {opt: Path(p) for opt, p in outputs.items() if p is not None}
    sources = {label: Path(p) for label, p in (inputs or {}).items() if p is not None}
    seen: dict[str, Path] = {}
    for opt, path in given.items():
        for label, src in sources.items():
            if same_file(path, src):
                raise InputError(
                    f"{path} is also {label}: writing it would destroy the input; "
                    "choose another output file",
                    field=opt,
                )
        for other, q in seen.items():
            if same_file(path, q):
                raise InputError(f"{path} is also the output of {other}", field=opt)
        seen[opt] = path
    for opt, path in given.items():
        _check_writable(path, opt, folder=opt in folders)
    return given


def _check_writable(path: Path, option: str, *, folder: bool) -> None:
    if folder:
        if path.exists() and not path.is_dir():
            raise OutputError(path, "it is a file, not a folder", option=option)
        where = path
    else:
        if path.is_dir():
            raise OutputError(path, "it is a folder; give a file name", option=option)
        where = path.parent
    up = _existing_folder(where, path, option)
    try:  # the one reliable test of "can I create a file here" (as root, too)
        probe = up / f".{path.name}.{secrets.token_hex(4)}.probe"
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        os.close(fd)
        probe.unlink()
    except OSError as exc:
        raise OutputError(path, _why(exc, up), option=option) from None


def _existing_folder(where: Path, path: Path, option: str) -> Path:
    """The nearest existing folder at or above ``where`` (the missing ones below it are
    made when the file is written); a file in the way is an OutputError."""
    up = where
    while not up.exists() and up != up.parent:
        up = up.parent
    if not up.is_dir():
        raise OutputError(path, f"{up} is a file, not a folder", option=option)
    return up


def why(exc: OSError, where: Path | None = None) -> str:
    """An OSError in a few words (``no space left on the device``), for OutputError."""
    return _why(exc, where)


def _why(exc: OSError, where: Path | None = None) -> str:
    text = {
        errno.EACCES: "permission denied",
        errno.EPERM: "permission denied",
        errno.EROFS: "the file system is read-only",
        errno.ENOSPC: "no space left on the device",
        errno.EDQUOT: "disk quota exceeded",
        errno.ENOENT: "no file can be created there",
        errno.EISDIR: "it is a folder",
        errno.ENOTDIR: "a part of the path is a file, not a folder",
    }.get(exc.errno, exc.strerror or type(exc).__name__)
    return f"{text} (in {where})" if where is not None else text


@contextlib.contextmanager
def atomic(path: str | os.PathLike, *, option: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it to ``path`` when the block ends
    without an exception, else remove it (``path`` keeps its old content).

    The temporary name keeps ``path``'s suffix (``.run.png.1a2b3c4d.tmp.png``), for
    writers that choose the format by suffix.

    Raises
    ------
    OutputError
        Writing or renaming failed (a full disk, a permission): ``path`` is unchanged.
    """
    target = Path(path)
    tmp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp{target.suffix}")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    except OSError as exc:
        raise OutputError(target, _why(exc, target.parent), option=option) from None
    try:
        yield tmp
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(target, _why(exc), option=option) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_bytes(path: str | os.PathLike, data: bytes, *, option: str | None = None) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic`)."""
    with atomic(path, option=option) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_text(path: str | os.PathLike, text: str, *, option: str | None = None) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically (see :func:`atomic`)."""
    return write_bytes(path, text.encode("utf-8"), option=option)


def partial_path(path: str | os.PathLike) -> Path:
    """Where a recorder streams ``path`` until the plan ends: ``path`` + ``.partial``."""
    p = Path(path)
    return p.with_name(p.name + PARTIAL_SUFFIX)


def commit_partial(path: str | os.PathLike) -> Path:
    """Rename the finished :func:`partial_path` of ``path`` to ``path``.

    Raises
    ------
    OutputError
        The rename failed; the partial file is left in place.
    """
    target = Path(path)
    try:
        os.replace(partial_path(target), target)
    except OSError as exc:
        raise OutputError(target, _why(exc)) from None
    return target
