"""``fuzzygk report``: figures and one self-contained HTML page per recording, and a
comparison page over several.

``fuzzygk report run.mcap --out DIR`` writes ``DIR/<name>.png`` (or ``.pdf``, ``.svg`` with
``--format``) for each of :data:`fuzzygk.viewer.figures.FIGURES` (path over the map = paper fig. 5,
speed = fig. 6, angle = fig. 7, rule-firing heatmap, memberships over time) and
``DIR/report.html``: the figures embedded as base64 PNG data URIs (the page references no
other file), the run's summary with units, the configuration, and the main tables of
:mod:`fuzzygk.viewer.analysis` (rules with their text).

``fuzzygk report a.mcap b.mcap ... --out DIR`` writes each run's report into
``DIR/<run>/`` and ``DIR/report.html``: a table of the runs' summaries and, for each map
the runs share, their paths over it, linking to each run's page.

Either is built aside, in a new folder beside ``DIR`` (``.DIR.<random>.report.tmp``, on the
same file system), and moved into ``DIR`` only once every file is written
(:func:`built_aside`): an error or a Ctrl-C while drawing leaves an existing report in
``DIR`` as it was and removes the temporary folder.
"""

from __future__ import annotations

import base64
import contextlib
import html
import os
import shutil
from collections.abc import Iterator
from pathlib import Path

from fuzzygk._signals import sigint_held

from .formats import FIGURE_FORMATS
from .page import CSS, SUMMARY, number, png_bytes

#: Formats of the figure files (the page embeds PNG).
FORMATS = FIGURE_FORMATS


def _kv_table(rows) -> str:
    def cell(v) -> str:
        return html.escape(v if isinstance(v, str) else number(v))

    body = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{cell(v)}</td></tr>" for k, v in rows)
    return f'<table class="kv">{body}</table>'


def _df_table(df, max_rows: int = 60) -> str:
    if df.height == 0:
        return "<p><em>none</em></p>"
    head = "".join(f"<th>{html.escape(c)}</th>" for c in df.columns)
    rows = []
    for r in df.head(max_rows).iter_rows():
        rows.append("<tr>" + "".join(f"<td>{html.escape(number(v))}</td>" for v in r) + "</tr>")
    more = f"<p>... {df.height - max_rows} more rows</p>" if df.height > max_rows else ""
    return f"<table><tr>{head}</tr>{''.join(rows)}</table>{more}"


def _head(title: str) -> list[str]:
    t = html.escape(title)
    return [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<title>fuzzygk report: {t}</title><style>{CSS}</style></head><body>",
        f"<h1>fuzzygk report: {t}</h1>",
    ]


def summary_rows(s: dict) -> list[tuple[str, str]]:
    """(label, value with unit) of a /planner/summary row."""
    rows = []
    for key, (label, unit, scale) in SUMMARY.items():
        if key in s:
            v = s[key]
            rows.append((label, number(scale(v) if scale and v is not None else v, unit)))
    for k, v in (s.get("stage_seconds") or {}).items():
        rows.append((f"time: {k}", number(None if v is None else 1e3 * v, "ms")))
    return rows


def status_text(status: dict) -> str:
    """The ``fuzzygk.recording`` metadata as a sentence."""
    if not status:
        return "no status record (the file was cut short before it was finished)"
    if status.get("complete") == "true":
        return f"complete: {status.get('steps', '?')} steps and the plan's summary recorded"
    why = status.get("error") or "the plan's summary never arrived"
    return f"incomplete after {status.get('steps', '?')} steps: {why}"


def build_html(rec, images: dict[str, tuple[bytes, str]], tables: dict) -> str:
    """The report page; ``images`` is name -> (PNG bytes, caption)."""
    from .figures import is_reactive, summary_of

    s = summary_of(rec)
    name = str(rec.config.get("scenario_name") or rec.path.stem)
    kind = "reactive fuzzy planner (no guide sequence)" if is_reactive(rec) else "Fuzzy-GK"
    parts = _head(f"{name} ({kind})")
    parts += [f"<p>recording <code>{html.escape(str(rec.path))}</code></p>", _outcome(s)]
    if not rec.report.ok:
        parts.append(
            "<h2>Damage</h2><pre>" + html.escape(rec.report.describe()) + "</pre>"
            "<p>Everything below is from the complete part of the file.</p>"
        )
    parts.append("<h2>Summary</h2>")
    rows = [*summary_rows(s), ("planner", kind), ("recording", status_text(rec.report.status))]
    parts.append(_kv_table(rows))
    parts.append("<h2>Figures</h2>")
    for fig_name, (png, caption) in images.items():
        uri = "data:image/png;base64," + base64.b64encode(png).decode("ascii")
        parts.append(
            f'<figure id="{fig_name}"><img alt="{html.escape(caption)}" src="{uri}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
    parts += _analysis_sections(tables, rec.config) + _config_sections(rec.config)
    parts.append("</body></html>")
    return "\n".join(parts)


def _outcome(s: dict) -> str:
    if not s:
        return '<p class="bad"><b>no summary</b>: the recording ended before the plan did</p>'
    ok = bool(s.get("success"))
    return (
        f'<p class="{"ok" if ok else "bad"}"><b>{"SUCCESS" if ok else "FAILURE"}</b>: '
        f"{html.escape(str(s.get('reason', '')))}</p>"
    )


def rule_texts(config: dict) -> dict[str, str]:
    """Rule name -> its text, from the recorded rule base."""
    rules = (config.get("rule_base") or {}).get("rules") or []
    return {str(r.get("name")): str(r.get("text", "")) for r in rules if r}


def _analysis_sections(tables: dict, config: dict) -> list[str]:
    if not tables:
        return []
    import polars as pl

    rules = tables["rules"]
    texts = rule_texts(config)
    fired = rules.filter(pl.col("fires") > 0).with_columns(
        pl.col("rule").replace_strict(texts, default="").alias("text")
    )
    never = rules.filter(pl.col("fires") == 0)["rule"].to_list()
    quiet = f"{len(never)} of {rules.height} rules never fired" + (
        f": {', '.join(never)}" if never else ""
    )
    return [
        "<h2>Rules that fired</h2>",
        _df_table(fired).replace("<td>IF", '<td class="text">IF'),
        f"<p>{html.escape(quiet)}.</p>",
        "<h2>Kinematic margins</h2>" + _df_table(tables["margin_summary"]),
        "<p>margins: speed in cells/step, acceleration in cells/step per step, turn in rad, "
        "clearance in cells; negative = limit exceeded.</p>",
        "<h2>Steps where no rule fired or a fallback ran</h2>",
        _df_table(tables["quiet_steps"]),
        "<h2>Input term memberships</h2>" + _df_table(tables["memberships"]),
    ]


def _config_sections(c: dict) -> list[str]:
    crow = [(k, v) for k, v in c.items() if k not in ("robot", "planner", "rule_base")]
    parts = [
        "<h2>Configuration</h2>",
        _kv_table(crow),
        "<h3>Robot (cells, cells/step, rad)</h3>" + _kv_table((c.get("robot") or {}).items()),
        "<h3>Planner</h3>" + _kv_table((c.get("planner") or {}).items()),
    ]
    texts = rule_texts(c)
    if texts:
        parts.append("<h3>Rule base</h3>")
        parts.append(_kv_table(texts.items()))
    return parts


def report(
    mcap_path: str | os.PathLike,
    out_dir: str | os.PathLike,
    *,
    threshold: float = 0.05,
    dpi: int = 150,
    on_damage: str = "warn",
    fmt: str = "png",
    zoom: bool = False,
) -> dict[str, Path]:
    """Write the figures and ``report.html`` of ``mcap_path`` into ``out_dir``.

    Returns
    -------
    dict
        figure name (and ``"html"``) -> path written.
    """
    from ._recording import open_recording

    check_report_paths([mcap_path], out_dir, fmt)
    rec = open_recording(mcap_path, on_damage=on_damage, steps_required=True)
    out = Path(out_dir)
    with built_aside(out) as stage:
        written = _report_of(rec, stage, threshold, dpi, fmt, zoom)
    return {name: out / path.relative_to(stage) for name, path in written.items()}


def _files(out: Path, fmt: str) -> dict[str, Path]:
    """Figure name (and ``"html"``) -> the file one recording's report writes in ``out``."""
    from .figures import FIGURES

    return {name: out / f"{name}.{fmt}" for name in FIGURES} | {"html": out / "report.html"}


def report_paths(paths, out_dir, fmt: str = "png") -> tuple[dict[str, Path], set[str]]:
    """Every path :func:`report` (one recording in ``paths``) or :func:`report_many` (several)
    writes, to check against the inputs before anything is drawn.

    Returns
    -------
    dict, set
        ``--out (<relative path>)`` -> path, with ``--out`` itself; the keys that name
        folders (``--out`` and each run's folder).
    """
    out = Path(out_dir)
    paths = list(paths)
    targets: dict[str, Path] = {"--out": out}
    folders = {"--out"}
    if len(paths) == 1:
        groups = [out]
    else:
        from .stats import run_names

        groups = [out / name for name in run_names(paths)]
        targets["--out (report.html)"] = out / "report.html"
    for group in groups:
        if group != out:
            key = f"--out ({group.name}/)"
            targets[key] = group
            folders.add(key)
        for path in _files(group, fmt).values():
            targets[f"--out ({path.relative_to(out).as_posix()})"] = path
    return targets, folders


def check_report_paths(paths, out_dir, fmt: str = "png") -> None:
    """Refuse a recording among the files and folders of :func:`report_paths`, links
    followed, and an output that cannot be written, before anything is drawn.

    Raises
    ------
    fuzzygk.errors.InputError
        A recording is one of the outputs (exit 2).
    fuzzygk.recorders.outputs.OutputError
        An output that cannot be written (exit 3).
    """
    from fuzzygk.recorders.outputs import check_outputs

    paths = list(paths)
    targets, folders = report_paths(paths, out_dir, fmt)
    check_outputs(targets, {f"the recording {p}": p for p in paths}, folders=folders)


def _report_of(rec, out: Path, threshold, dpi, fmt, zoom) -> dict[str, Path]:
    import matplotlib.pyplot as plt

    from fuzzygk.recorders.outputs import atomic, write_bytes, write_text

    from . import stats
    from .figures import FIGURES, path_figure

    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {FORMATS}")
    out.mkdir(parents=True, exist_ok=True)
    files = _files(out, fmt)
    written: dict[str, Path] = {}
    images = {}
    for name, (make, caption) in FIGURES.items():
        fig = path_figure(rec, zoom=zoom) if name == "path" else make(rec)
        try:  # closed on an error or Ctrl-C too: pyplot keeps every open figure
            png = png_bytes(fig, dpi)
            path = files[name]
            if fmt == "png":
                write_bytes(path, png, option="--out")
            else:
                with atomic(path, option="--out") as tmp:
                    fig.savefig(tmp, format=fmt, dpi=dpi, bbox_inches="tight")
        finally:
            plt.close(fig)
        written[name] = path
        images[name] = (png, caption)
    tables = {}
    if rec.steps.height and any(c.startswith("rule_") for c in rec.steps.columns):
        tables = stats.analyze(stats._frame(rec, rec.path.stem).lazy(), threshold)
    page = files["html"]
    write_text(page, build_html(rec, images, tables), option="--out")
    written["html"] = page
    return written


def report_many(
    paths, out_dir, *, threshold=0.05, dpi=150, on_damage="warn", fmt="png", zoom=False
) -> dict[str, Path]:
    """Each recording's report in ``out_dir/<run>/`` and the comparison page
    ``out_dir/report.html``. Returns run name (and ``"html"``) -> page written."""
    from fuzzygk.recorders.outputs import write_text

    from ._recording import open_recording
    from .compare import comparison_html
    from .stats import run_names

    paths = list(paths)
    check_report_paths(paths, out_dir, fmt)
    out = Path(out_dir)
    names = run_names(paths)
    recs = [open_recording(p, on_damage=on_damage, steps_required=True) for p in paths]
    with built_aside(out) as stage:
        for rec, name in zip(recs, names, strict=True):
            _report_of(rec, stage / name, threshold, dpi, fmt, zoom)
        write_text(stage / "report.html", comparison_html(recs, names, dpi, zoom), option="--out")
    return {name: out / name / "report.html" for name in names} | {"html": out / "report.html"}


@contextlib.contextmanager
def built_aside(out: str | os.PathLike) -> Iterator[Path]:
    """Yield an empty folder to build a report in, beside ``out``; move it into ``out``
    when the block ends without an exception, else remove it (``out`` is left as it was,
    and the parent folders made for it are removed).

    The folder is ``.<out's name>.<random>.report.tmp`` in ``out``'s parent (made when
    missing; links followed), or inside ``out`` when that parent cannot be written or is
    on another file system (``out`` a mount point). When ``out`` does not
    exist the folder is renamed to ``out``; else each of its files replaces the one of the
    same name in ``out`` (other files in ``out`` are kept), pages last, with Ctrl-C held
    back for those renames (milliseconds).

    Raises
    ------
    OutputError
        The folder cannot be made, or a rename failed: the message says which files of
        ``out`` are new and which old, and where the rest of the new report is.
    """
    from fuzzygk.recorders.outputs import OutputError, why

    out = Path(os.path.realpath(out))
    made = [d for d in out.parents if not d.exists()]  # the missing parents, made here
    try:
        if out.is_dir() and os.stat(out).st_dev != os.stat(out.parent).st_dev:
            raise OSError("a mount point: its parent is another file system")
        out.parent.mkdir(parents=True, exist_ok=True)
        stage = _new_folder(out.parent / f".{out.name}.{{}}.report.tmp")
    except OSError as exc:
        if not out.is_dir():
            raise OutputError(out, why(exc, out.parent), option="--out") from None
        stage = _new_folder(out / ".{}.report.tmp")
    try:
        yield stage
    except BaseException:
        with sigint_held():
            shutil.rmtree(stage, ignore_errors=True)
            for d in made:  # innermost first; only while empty
                with contextlib.suppress(OSError):
                    d.rmdir()
        raise
    with sigint_held():
        _move_in(stage, out)


def _new_folder(pattern: Path) -> Path:
    """A new folder named ``pattern`` with ``{}`` filled with random hex: made with the
    umask's mode, as ``mkdir`` makes ``out`` (not 0700 as ``tempfile.mkdtemp``)."""
    import secrets

    for _ in range(100):
        path = Path(str(pattern).format(secrets.token_hex(4)))
        try:
            path.mkdir()
            return path
        except FileExistsError:
            continue
    raise FileExistsError(f"no free name like {pattern}")


def _move_in(stage: Path, out: Path) -> None:
    """Rename the finished report ``stage`` to ``out``, or its files into ``out``."""
    from fuzzygk.recorders.outputs import OutputError, refuse_special, why

    if stage.parent == out.parent and not os.path.lexists(out):
        try:
            os.rename(stage, out)
            return
        except OSError:
            pass  # made meanwhile, or another reason: move the files one by one
    files = sorted(
        (f for f in stage.rglob("*") if not f.is_dir()),
        key=lambda f: (f.name == "report.html", len(f.relative_to(stage).parts) == 1, str(f)),
    )
    for f in files:
        refuse_special(out / f.relative_to(stage), "--out")
    for k, f in enumerate(files):
        rel = f.relative_to(stage)
        try:
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
            os.replace(f, out / rel)
        except OSError as exc:
            new = ", ".join(str(g.relative_to(stage)) for g in files[:k]) or "none"
            old = ", ".join(str(g.relative_to(stage)) for g in files[k:])
            raise OutputError(
                out / rel,
                f"{why(exc)}; the report in {out} is mixed: new {new}; old (or missing) "
                f"{old}, whose new versions are in {stage}",
                option="--out",
            ) from None
    shutil.rmtree(stage, ignore_errors=True)
