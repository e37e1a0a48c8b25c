"""The report of one assembly: ``DIR/index.html`` (self-contained, figures embedded) + CSV + HDF5.

:func:`write_report` renders results it is given
(:class:`~masst.analyses.AnalysisResults`, from
:func:`masst.analyses.run_analyses`): it computes nothing. Each analysis
contributes its section, its CSV files and its group of ``report.h5``
through its writers, in the order of :data:`masst.analyses.ANALYSES`.

The report folder is written in a temporary sibling folder and swapped in
only when complete, so an interrupted run leaves the previous report intact
(or no folder at all).
"""

from __future__ import annotations

import base64
import html
from datetime import UTC, datetime
from pathlib import Path

from .._version import __version__
from ..io.atomic import atomic_folder
from ..io.h5safe import write_h5
from ..io.outputs import check_output_folder, owned_folder

__all__ = ["write_report", "atomic_folder", "CSS", "escape", "img", "table", "page_head"]

#: The page style (shared by the batch summary).
CSS = """body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:3px 8px;
text-align:right}th{background:#eee}figure{margin:1em 0}img{max-width:100%}
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc}.meta{color:#555;font-size:90%}
.warning{background:#fde2e1;border:1px solid #c0392b;padding:.6em}"""


def escape(text) -> str:
    """HTML-escaped ``str(text)``.

    >>> escape("a<b")
    'a&lt;b'
    """
    return html.escape(str(text))


def img(png: bytes, alt: str) -> str:
    """A figure with the PNG embedded and ``alt`` as its caption."""
    return (f'<figure><img alt="{escape(alt)}" src="data:image/png;base64,'
            f'{base64.b64encode(png).decode()}"><figcaption>{escape(alt)}</figcaption></figure>')


def table(header, rows) -> str:
    """An HTML table, every cell escaped.

    >>> table(["a"], [[1]])
    '<table><thead><tr><th>a</th></tr></thead><tbody><tr><td>1</td></tr></tbody></table>'
    """
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def page_head(title: str) -> str:
    """``<!DOCTYPE html>`` up to ``<body>``, with :data:`CSS`."""
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{escape(title)}</title>"
            f"<style>{CSS}</style></head><body>")


def write_report(results, out_dir: Path, progress: bool = False, force: bool = False,
                 warn=None, drawer=None) -> Path:
    """Write the report of ``results`` to ``out_dir``.

    ``out_dir`` follows the output-folder rule of :mod:`masst.io.outputs`: it may
    be missing, empty or a previous report (whose own files are replaced); any
    other non-empty folder is refused unless ``force``, and no file the report did
    not write is ever removed or replaced. An unstable model gets a banner at the
    top of the page, and ``warn(text)`` (when given) is called with the same text.

    Parameters
    ----------
    results : AnalysisResults
        From :func:`masst.analyses.run_analyses`.
    out_dir : path-like
        The report folder (replaced atomically).
    progress : bool
        Show a progress bar (one step per analysis).
    force : bool
        Write into a non-empty folder that is not a MASST output (its other
        files are left alone).
    warn : callable, optional
        ``warn(text)`` with the warning of an unstable model.
    drawer : SerialDrawer or WorkerDrawer, optional
        Draws the figures (:mod:`masst.report.drawing`; default: here, one after the
        other). Figures it was given already (``run_analyses(...,
        on_result=drawer.start)``) are not drawn again.

    Returns
    -------
    pathlib.Path
        ``out_dir/index.html``.

    Raises
    ------
    masst.io.outputs.OutputExistsError
        ``out_dir`` is a file, or a non-empty folder that is not a MASST output
        (checked before anything is written).
    """
    from tqdm import tqdm

    from .drawing import SerialDrawer

    check_output_folder(out_dir, force=force, what="report")
    drawer = SerialDrawer() if drawer is None else drawer
    asm, model = results.assembly, results.model
    items = results.items()
    fr = results.response
    bar = tqdm(total=len(items) + 1, desc="report", disable=not progress, leave=False)
    title = "GVI report" if "gvi" in results else "Model report"
    from ..core.system import unstable_warning

    unstable = unstable_warning(model)
    if unstable and warn is not None:
        warn(unstable)
    parts = [page_head(f"{title}: {asm.name}"),
             f"<h1>{title}: {escape(asm.name)}</h1>",
             (f"<p class='warning'><strong>Warning:</strong> {escape(unstable)}.</p>"
              if unstable else ""),
             f"<p>{escape(asm.description)}</p>",
             f"<p class='meta'>MASST-py {__version__}, {datetime.now(UTC):%Y-%m-%d %H:%M} UTC; "
             f"assembly file {escape(asm.file)}; {model.n_states} states, "
             f"{model.n_inputs} inputs, {model.n_outputs} outputs; sweep method: "
             f"{escape(fr.method)}.</p>"]
    if results.parameters:
        parts.append("<p class='meta'>Parameters set: " + escape(
            ", ".join(f"{k}={v}" for k, v in results.parameters.items())) + "</p>")
    if not drawer.parallel:   # e.g. the root locus, computed while the GVI figures draw
        for a, result in items:
            a.prefetch(result)
    sections = []
    for a, result in items:
        bar.set_postfix_str(a.name)
        sections.append((a.html(result, asm), drawer.figures(a, result, asm)))
        bar.update(1)
    with owned_folder(Path(out_dir), "report", force=force, what="report") as tmp:
        for a, result in items:   # while the figures are drawn
            a.write_csv(result, tmp)
        with write_h5(tmp / "report.h5") as f:
            f.attrs["assembly"] = asm.name
            f.attrs["masst_version"] = __version__
            for a, result in items:
                a.write_h5(result, f)
        for text, figures in sections:
            parts.append(text)
            parts.extend(img(future.result(), alt) for future, alt in figures)
        parts.append("<p class='meta'>The CSV files and report.h5 beside this page hold "
                     "every number plotted.</p>")
        parts.append("</body></html>")
        (tmp / "index.html").write_text("\n".join(parts), encoding="utf-8")
        bar.update(1)
    bar.close()
    return Path(out_dir) / "index.html"
