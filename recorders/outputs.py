"""Output files, for every command alike: checked before the work starts, written whole.

* :func:`check_outputs` runs before any work: an output that is also an input (the
  scenario, its map image, an attachment, the recording being read, a rosbag2 bag: an
  .mcap file or every file of a bag folder; links followed) or another output is a usage
  error (:class:`fuzzygk.errors.InputError`, exit 2), and so is an output folder inside an
  input folder, and an output path that exists and is neither a regular file nor (where a
  folder goes) a folder: a FIFO or a device is never replaced by a file. A folder that
  cannot be made or written, or a folder where a file should be, is an
  :class:`fuzzygk.errors.OutputError` (exit 3). The check creates nothing. Missing parent
  folders are created when the file is written (the one rule for all outputs).
* :func:`atomic` writes a file under a temporary name in its folder and renames it over
  the target only when complete, so a failing or interrupted run leaves an existing file
  as it was; it refuses a target that is not a regular file, as :func:`commit_partial`
  does.
* The recorders stream into :func:`partial_path` (``run.mcap.partial``) and rename it when
  the plan ends; an interrupted recording stays there, readable, and is never written over
  (:func:`check_no_partial`: a later run to the same output refuses to start until it is
  moved away).
* :func:`failed_output`: a failed plan's output goes beside an existing file
  (``run.failed.mcap``) instead of replacing it, unless asked.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
from collections.abc import Iterator, Mapping
from pathlib import Path

from fuzzygk.checks import file_kind
from fuzzygk.errors import InputError, OutputError

__all__ = [
    "FAILED_TAG",
    "PARTIAL_SUFFIX",
    "aside_path",
    "atomic",
    "check_name_length",
    "check_no_partial",
    "check_outputs",
    "check_replaceable",
    "commit_partial",
    "failed_output",
    "failed_path",
    "partial_exists",
    "partial_path",
    "refuse_special",
    "same_file",
    "why",
    "write_bytes",
    "write_text",
]

#: The suffix of a recording that was cut short (``run.mcap.partial``).
PARTIAL_SUFFIX = ".partial"
#: What a failed plan's output beside an existing file has before its suffix
#: (``run.failed.mcap``).
FAILED_TAG = ".failed"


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
        An output is an input (a file of an input folder included), an output folder lies
        inside an input folder, two outputs are the same file, or an output path is a FIFO
        or a device (exit 2).
    OutputError
        An output's folder cannot be made or written to, or a folder stands where a file
        goes (or a file where a folder goes) (exit 3).
    """
    given = {opt: Path(p) for opt, p in outputs.items() if p is not None}
    sources = {label: Path(p) for label, p in (inputs or {}).items() if p is not None}
    seen: dict[str, Path] = {}
    for opt, path in given.items():
        refuse_special(path, opt, folder=opt in folders)
        for label, src in sources.items():
            if same_file(path, src):
                raise InputError(
                    f"{path} is also {label}: writing it would destroy the input; "
                    "choose another output file",
                    field=opt,
                )
            if not src.is_dir():
                continue
            for part in sorted(f for f in src.rglob("*") if not f.is_dir()):
                if same_file(path, part):
                    raise InputError(
                        f"{path} is also {label} (its file {part.relative_to(src)}): "
                        "writing it would destroy the input; choose another output file",
                        field=opt,
                    )
            if opt in folders and _inside(path, src):
                raise InputError(
                    f"{path} is inside {label} ({src}): an output folder is not made inside "
                    "an input folder; choose another place",
                    field=opt,
                )
        for other, q in seen.items():
            if same_file(path, q):
                raise InputError(f"{path} is also the output of {other}", field=opt)
        seen[opt] = path
    for opt, path in given.items():
        _check_writable(path, opt, folder=opt in folders)
    return given


def _inside(path: Path, folder: Path) -> bool:
    try:
        return path.resolve().is_relative_to(folder.resolve())
    except OSError:
        return False


def refuse_special(path: str | os.PathLike, option: str | None, *, folder: bool = False) -> None:
    """Refuse an output ``path`` that exists (links followed) and is neither a regular file
    nor, when ``folder``, a folder: a FIFO or a device would be replaced by the renamed
    file.

    Raises
    ------
    InputError
        ``path`` is a FIFO, a device or a socket (exit 2), naming ``option`` and ``path``.
    """
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return  # nothing there (or a dangling link): the rename makes a regular file
    if stat.S_ISREG(mode) or stat.S_ISDIR(mode):
        return
    want = "a folder" if folder else "a regular file"
    raise InputError(
        f"{path} is {file_kind(mode)}, not {want}: outputs are written aside and renamed into "
        "place, which would replace it; give a file name",
        field=option,
    )


def _check_writable(path: Path, option: str, *, folder: bool) -> None:
    check_name_length(path, option)
    if folder:
        if path.exists() and not path.is_dir():
            raise OutputError(path, "it is a file, not a folder", option=option)
        where = path
    else:
        if path.is_dir():
            raise OutputError(path, "it is a folder; give a file name", option=option)
        check_replaceable(path, option)
        where = path.parent
    up = _existing_folder(where, path, option)
    try:  # the one reliable test of "can I create a file here" (as root, too)
        probe = aside_path(up / path.name, ".probe")
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        os.close(fd)
        probe.unlink()
    except OSError as exc:
        raise OutputError(path, _why(exc, up), option=option) from None


#: FS_IOC_GETFLAGS (Linux) and its immutable and append-only flags (chattr +i, +a).
_GETFLAGS, _FIXED = 0x80086601, 0x10 | 0x20


def check_replaceable(path: str | Path, option: str | None) -> None:
    """An existing file at ``path`` can be written and replaced: it is not immutable or
    append-only (``chattr +i`` / ``+a``, which stop root too), nor another user's file in a
    sticky folder (``/tmp``).

    Raises
    ------
    OutputError
        Naming ``option`` and why (exit 3).
    """
    import os
    import stat
    import sys

    p = Path(path)
    try:
        st = p.stat()
    except OSError:
        return  # nothing there
    if not stat.S_ISREG(st.st_mode):
        return
    if sys.platform.startswith("linux"):
        import fcntl
        import struct

        flags = 0
        try:
            fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)
            try:
                buf = fcntl.ioctl(fd, _GETFLAGS, struct.pack("l", 0))
                flags = struct.unpack("l", buf)[0]
            finally:
                os.close(fd)
        except OSError:
            pass  # unreadable, or a file system without such flags
        if flags & _FIXED:
            raise OutputError(
                p,
                "it is immutable or append-only (chattr +i or +a), which stops root too; "
                "lift that (chattr -i -a) or choose another file",
                option=option,
            )
    try:
        up = p.parent.stat()
    except OSError:
        return
    me = os.geteuid()
    if up.st_mode & stat.S_ISVTX and me not in (0, st.st_uid, up.st_uid):
        raise OutputError(
            p,
            f"it is another user's file in the sticky folder {p.parent}: it cannot be replaced",
            option=option,
        )


#: The longest file name most file systems take (bytes), when the folder cannot say.
NAME_MAX = 255


def name_max(folder: Path) -> int:
    """The longest file name ``folder``'s file system takes, in bytes (:data:`NAME_MAX` when
    it cannot be asked)."""
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return NAME_MAX


def check_name_length(path: Path, option: str | None) -> None:
    """``path``'s name leaves room for what is written beside it (``NAME.partial`` while a
    recording streams, ``NAME.failed.SUFFIX`` after a failed plan).

    Raises
    ------
    OutputError
        The name is too long for its folder's file system (exit 3).
    """
    up = path.parent
    while not _is_dir(up) and up != up.parent:
        up = up.parent
    limit = name_max(up) - max(len(PARTIAL_SUFFIX), len(FAILED_TAG))
    size = len(os.fsencode(path.name))
    if size > limit:
        raise OutputError(
            path.parent / (path.name[:40] + "..."),
            f"its name is {size} bytes; at most {limit} here (the file system takes "
            f"{limit + max(len(PARTIAL_SUFFIX), len(FAILED_TAG))}, and room is kept for "
            f"{PARTIAL_SUFFIX} and {FAILED_TAG} beside it)",
            option=option,
        )


def _is_dir(path: Path) -> bool:
    try:
        return path.is_dir()
    except OSError:  # a name too long to ask about
        return False


def aside_path(target: Path, tag: str) -> Path:
    """A new hidden name beside ``target`` ending in ``tag``: ``.NAME.<hex>TAG``, or
    ``.fuzzygk-<hex>TAG`` when that would be too long a name."""
    token = secrets.token_hex(4)
    name = f".{target.name}.{token}{tag}"
    if len(os.fsencode(name)) > name_max(target.parent if _is_dir(target.parent) else Path(".")):
        name = f".fuzzygk-{token}{tag}"
    return target.with_name(name)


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
    InputError
        ``path`` exists and is not a regular file (see :func:`refuse_special`).
    OutputError
        Writing or renaming failed (a full disk, a permission): ``path`` is unchanged.
    """
    target = Path(path)
    refuse_special(target, option)
    tmp = aside_path(target, f".tmp{target.suffix}")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    except OSError as exc:
        raise OutputError(target, _why(exc, target.parent), option=option) from None
    try:
        yield tmp
        refuse_special(target, option)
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


def check_no_partial(path: str | os.PathLike, option: str | None = None) -> None:
    """Refuse to record ``path`` while its :func:`partial_path` exists: that is the
    recording an earlier run kept when it was cut short (or one being written now), and
    streaming into it would destroy it.

    Raises
    ------
    OutputError
        The partial file exists (exit 3), naming it and what to do.
    """
    partial = partial_path(path)
    if partial.exists() or partial.is_symlink():
        raise OutputError(path, partial_exists(partial), option=option)


def partial_exists(partial: Path) -> str:
    """Why a recording cannot stream into ``partial``, which exists."""
    return (
        f"{partial} exists (the recording kept by an earlier run that was cut short, or one "
        "being written now); move it away or remove it, then run again"
    )


def failed_path(path: str | os.PathLike) -> Path:
    """Where a failed plan's ``path`` goes when ``path`` exists: :data:`FAILED_TAG` before
    the suffix (``run.mcap`` -> ``run.failed.mcap``), so the file keeps its format."""
    p = Path(path)
    return p.with_name(f"{p.stem}{FAILED_TAG}{p.suffix}")


def failed_output(path: str | os.PathLike, *, overwrite: bool = False) -> Path:
    """Where a failed plan writes its output ``path``: ``path`` itself when nothing is
    there or ``overwrite``, else :func:`failed_path` (an earlier failed plan's file there
    is replaced), so a failed plan never replaces an existing output unless asked."""
    p = Path(path)
    if overwrite or not (p.exists() or p.is_symlink()):
        return p
    return failed_path(p)


def commit_partial(
    path: str | os.PathLike,
    target: str | os.PathLike | None = None,
    *,
    option: str | None = None,
) -> Path:
    """Rename the finished :func:`partial_path` of ``path`` to ``target`` (default
    ``path``); ``option`` names the output in messages (``--mcap``).

    Raises
    ------
    InputError
        ``path`` exists and is not a regular file (see :func:`refuse_special`); the
        partial file is left in place.
    OutputError
        The rename failed; the partial file is left in place, and the message names it.
    """
    target = Path(path if target is None else target)
    refuse_special(target, option)
    partial = partial_path(path)
    try:
        os.replace(partial, target)
    except OSError as exc:
        raise OutputError(
            target, f"{_why(exc, target.parent)}; the recording stays in {partial}", option=option
        ) from None
    return target
