"""Summary of a batch study: ``summary.h5``, ``summary.csv``, ``failures.csv``, ``index.html``.

Everything is read back from the case files (:mod:`masst.batch.case_store`),
so the summary of a resumed study is the same as that of an uninterrupted one; the
files the run itself wrote come as the records their writer read from their images
(the files' contents, without opening them again).

Glossary
--------
metric
    An index (``cvi hvi vvi fvi gvi gvi_max gvi_min``) at N_b/rev, or its
    peak over the sweep when the assembly configures no N_b/rev.
ranking
    Cases sorted by the study's ``rank_by`` metric, lowest (best) first.
main effect
    For one axis: the spread (max - min) over its values of the metric
    averaged over every other axis; it orders the axes by influence.
"""

from __future__ import annotations

import html
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io.store import atomic_path
from . import case_store as cs

__all__ = ["StudySummary", "collect", "write_tables", "write_index", "METRICS"]

#: Indices ranked (columns of the summary).
METRICS = ("gvi", "cvi", "hvi", "vvi", "fvi", "gvi_max", "gvi_min")
_MAX_ROWS = 200


@dataclass(frozen=True, eq=False)
class StudySummary:
    """Every case's status and metrics.

    Attributes
    ----------
    case_ids : tuple of str, (n,)
    status : tuple of str, (n,)
        ``done``, ``failed`` or ``missing``.
    labels : dict of str to tuple of str
        Axis name -> (n,) labels.
    metric : ndarray, shape (n, len(METRICS))
        NaN where not done.
    peaks : ndarray, shape (n, len(METRICS))
    metric_kind : str
        ``"N_b/rev"`` or ``"peak"``.
    units : str
    errors : dict of str to dict
        Case id -> error record of failed cases.
    stability : dict of str to tuple of StabilityRow
        Case id -> rows.
    stability_notes : tuple of str
        Distinct notes (``computed`` or why not).
    """

    case_ids: tuple
    status: tuple
    labels: dict
    metric: np.ndarray
    peaks: np.ndarray
    metric_kind: str
    units: str
    errors: dict
    stability: dict
    stability_notes: tuple

    def ranking(self, name: str) -> np.ndarray:
        """Indices of the done cases sorted by metric ``name``, best (lowest) first."""
        col = self.metric[:, METRICS.index(name)]
        done = np.flatnonzero(np.isfinite(col))
        return done[np.argsort(col[done], kind="stable")]


def collect(study, out_dir, records=None) -> StudySummary:
    """Read every case's file (or error record) of ``study`` in ``out_dir``.

    ``records``: case id -> :class:`~masst.batch.case_store.CaseRecord` of the case files
    this run wrote (what :func:`~masst.batch.case_store.write_case` returned: the files'
    contents), which are then not opened again.
    """
    records = records or {}
    cases_dir = Path(out_dir) / "cases"
    n = len(study.cases)
    metric = np.full((n, len(METRICS)), np.nan)
    peaks = np.full((n, len(METRICS)), np.nan)
    status, errors, stab, notes = [], {}, {}, set()
    units = ""
    for i, case in enumerate(study.cases):
        path = cases_dir / f"{case.id}.h5"
        rec = records.get(case.id)
        if rec is None:
            rec = cs.read_valid_case(path, case.id, study.fingerprint)
        if rec is not None:
            metric[i] = [rec.metric.get(m, np.nan) for m in METRICS]
            peaks[i] = [rec.peaks.get(m, np.nan) for m in METRICS]
            stab[case.id] = rec.stability
            notes.add(rec.stability_note)
            units = units or rec.units
            status.append("done")
        elif (err := cs.read_error(cases_dir / f"{case.id}.error.json")) is not None:
            errors[case.id] = err
            status.append("failed")
        else:
            status.append("missing")
    labels = {a.name: tuple(c.labels[a.name] for c in study.cases) for a in study.axes}
    kind = "N_b/rev" if study.assembly.analysis.nb_rev is not None else "peak"
    return StudySummary(tuple(c.id for c in study.cases), tuple(status), labels, metric, peaks,
                        kind, units, errors, stab, tuple(sorted(notes)))


def write_tables(summary: StudySummary, out_dir) -> None:
    """``summary.csv``, ``summary.h5`` and ``failures.csv`` (atomically)."""
    import h5py

    from ..io.h5safe import write_h5
    from ..io.tables import save_records_csv

    out = Path(out_dir)
    axes = list(summary.labels)
    rows = [{"case_id": cid, "status": summary.status[i],
             **{a: summary.labels[a][i] for a in axes},
             **{m: float(v) for m, v in zip(METRICS, summary.metric[i], strict=True)},
             **{f"peak_{m}": float(v) for m, v in zip(METRICS, summary.peaks[i], strict=True)}}
            for i, cid in enumerate(summary.case_ids)]
    names = ["case_id", "status", *axes, *METRICS, *(f"peak_{m}" for m in METRICS)]
    # the study folder is the study's own (checked by the runner): its tables are replaced
    save_records_csv(rows, out / "summary.csv", [
        f"batch summary: indices at {summary.metric_kind} [{summary.units or '-'}] and their "
        f"peaks over the sweep"], kind="batch_summary", empty_header=names, force=True)
    failures = [{"case_id": cid, **{a: summary.labels[a][i] for a in axes},
                 "error": summary.errors[cid].get("error", ""),
                 "message": summary.errors[cid].get("message", "")}
                for i, cid in enumerate(summary.case_ids) if cid in summary.errors]
    save_records_csv(failures, out / "failures.csv", kind="batch_failures",
                     empty_header=["case_id", *axes, "error", "message"], force=True)
    str_t = h5py.string_dtype("utf-8")
    with write_h5(out / "summary.h5") as f:
        f.attrs["format"], f.attrs["format_version"] = "masst-batch-summary", 1
        f.attrs["metric_kind"], f.attrs["units"] = summary.metric_kind, summary.units
        f.attrs["metrics"] = json.dumps(list(METRICS))
        f["case_id"] = np.array(summary.case_ids, dtype=str_t)
        f["status"] = np.array(summary.status, dtype=str_t)
        f["metric"] = summary.metric
        f["peaks"] = summary.peaks
        for a in axes:
            f[f"labels/{a}"] = np.array(summary.labels[a], dtype=str_t)


# --------------------------------------------------------------------------------------
# HTML


def _axis_values(study, axis):
    """Per case: x-value (numeric axes) or category index; and the category names or None."""
    from .study_axes import from_si

    if axis.kind == "parameter":
        return np.array([from_si(c.parameters[axis.target], axis.unit)
                         if axis.target in c.parameters else np.nan for c in study.cases]), None
    if axis.kind == "trim" and axis.numeric() is not None:
        return np.array([c.trim[axis.target][2][0][1] if axis.target in c.trim else np.nan
                         for c in study.cases]), None
    labels = [c.labels[axis.name] for c in study.cases]
    cats = list(dict.fromkeys(list(axis.labels) + labels))
    return np.array([cats.index(lb) for lb in labels], dtype=float), cats


def sensitivity_figure(study, summary: StudySummary, axis, name: str) -> bytes:
    """Metric ``name`` of every case versus one axis, with the mean and range per value."""
    from ..report.plots import figure, figure_png

    x, cats = _axis_values(study, axis)
    y = summary.metric[:, METRICS.index(name)]
    ok = np.isfinite(x) & np.isfinite(y)
    fig, ax = figure(6.5, 3.6)
    ax.scatter(x[ok], y[ok], s=10, color="0.55", alpha=0.6, label="cases")
    xs = np.unique(x[ok])
    means = np.array([y[ok][x[ok] == v].mean() for v in xs])
    lo = np.array([y[ok][x[ok] == v].min() for v in xs])
    hi = np.array([y[ok][x[ok] == v].max() for v in xs])
    ax.fill_between(xs, lo, hi, color="#1f77b4", alpha=0.15, label="range over the other axes")
    ax.plot(xs, means, "o-", color="#1f77b4", lw=1.5, label="mean over the other axes")
    if cats is not None:
        ax.set_xticks(range(len(cats)))
        ax.set_xticklabels(cats, rotation=20, ha="right", fontsize=7)
    if np.all(y[ok] > 0):
        ax.set_yscale("log")
    unit = f" [{axis.unit}]" if axis.kind == "parameter" and axis.unit else ""
    ax.set_xlabel(f"{axis.name} ({axis.kind}{' ' + axis.target if axis.target else ''}){unit}")
    ax.set_ylabel(f"{name.upper()} at {summary.metric_kind} [{summary.units or '-'}]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=7)
    return figure_png(fig)


def main_effects(study, summary: StudySummary, name: str) -> list[tuple[str, float, str, str]]:
    """(axis, spread of the mean metric, best value, worst value), largest spread first."""
    y = summary.metric[:, METRICS.index(name)]
    rows = []
    for axis in study.axes:
        labels = np.array(summary.labels[axis.name])
        means = {lb: float(np.nanmean(y[labels == lb])) for lb in dict.fromkeys(labels)
                 if np.isfinite(y[labels == lb]).any()}
        if len(means) < 2:
            continue
        best, worst = min(means, key=means.get), max(means, key=means.get)
        rows.append((axis.name, means[worst] - means[best], best, worst))
    return sorted(rows, key=lambda r: -r[1])


def _stability_table(summary: StudySummary) -> list[tuple]:
    """Per (loop, pilot, gear ratio): over the cases, min/median margins and unstable count."""
    groups: dict[tuple, list] = {}
    for cid, rows in summary.stability.items():
        for r in rows:
            groups.setdefault((r.loop, r.pilot, r.gear_ratio), []).append((cid, r))
    out = []
    for (loop, pilot, g), items in sorted(groups.items()):
        sm = np.array([r.stability_margin for _, r in items])
        gm = np.array([r.gain_margin_db for _, r in items])
        crit = np.array([r.critical_gear_ratio for _, r in items])
        worst = items[int(np.argmin(sm))][0]
        out.append((loop, pilot, f"{g:g}", len(items), sum(not r.stable for _, r in items),
                    f"{np.min(gm):.2f}", f"{np.median(gm):.2f}", f"{np.min(sm):.3f}",
                    f"{np.min(crit):.3g}", worst))
    return out


def write_index(study, summary: StudySummary, out_dir, kept=None) -> Path:
    """``DIR/index.html`` (self-contained) and the best/worst cases' reports.

    ``kept(case_id)`` returns the :class:`~masst.batch.runner.KeptCase` of a case
    computed by this run, or None: the reports reuse its model and results and
    build or sweep nothing again, whichever thread, worker process or cluster
    worker computed it (the tasks hand their best and worst cases back). A best or
    worst case computed by an earlier run (``--resume``) is read back from its kept
    results (:func:`masst.batch.case_store.load_kept`): nothing is built or swept
    either. Only a case without them (an earlier run without reports, or a damaged
    file) is computed again for its report. The kept results of the other cases are
    removed.
    """
    from ..analyses import run_analyses
    from ..report.html import img, page_head, table, write_report

    out = Path(out_dir)
    rank = summary.ranking(study.rank_by)
    axes = list(summary.labels)
    n_done = summary.status.count("done")
    parts = [page_head(f"Batch study: {study.name}"),
             f"<h1>Batch study: {html.escape(study.name)}</h1>",
             f"<p>{html.escape(study.description)}</p>",
             f"<p class='meta'>Study file {html.escape(str(study.file))}; assembly "
             f"{html.escape(study.assembly.name)} ({html.escape(str(study.assembly.file))}); "
             f"{len(summary.case_ids)} cases ({study.design}): {n_done} done, "
             f"{summary.status.count('failed')} failed, {summary.status.count('missing')} "
             f"missing. Indices at {summary.metric_kind} in {html.escape(summary.units or '-')}; "
             f"lower is better.</p>"]
    links = []
    if study.case_reports and len(rank):
        for sub, k in (("best", rank[0]), ("worst", rank[-1])):
            case = study.cases[int(k)]
            found = kept(case.id) if kept is not None else None
            if found is None:
                found = cs.load_kept(cs.kept_path(out / "cases", case.id), study, case)
            if found is not None:
                results = run_analyses(found.assembly, dict(case.parameters), model=found.model,
                                       given=found.given)
            else:
                results = run_analyses(study.case_assembly(case), dict(case.parameters))
            write_report(results, out / sub)
            links.append(f"<a href='{sub}/index.html'>{sub} case {case.id}</a>")
    if len(rank):  # no other case can become the best or the worst as the study goes on
        cs.prune_kept(out / "cases", {summary.case_ids[rank[0]], summary.case_ids[rank[-1]]})
    if links:
        parts.append("<p>Full reports: " + ", ".join(links) + ".</p>")
    parts.append(f"<h2>Ranking by {study.rank_by.upper()} at {summary.metric_kind}</h2>")
    shown = rank[:_MAX_ROWS]
    if len(rank) > _MAX_ROWS:
        parts.append(f"<p>The first {_MAX_ROWS} of {len(rank)}; summary.csv has them all.</p>")
    parts.append(table(["rank", "case", *axes, *METRICS], [
        (r + 1, summary.case_ids[k], *(summary.labels[a][k] for a in axes),
         *(f"{v:.4e}" for v in summary.metric[k])) for r, k in enumerate(shown)]))
    parts.append("<h2>Best and worst case per index</h2>")
    rows = []
    for m in METRICS:
        rk = summary.ranking(m)
        if len(rk):
            b, w = rk[0], rk[-1]
            rows.append((m, summary.case_ids[b], ", ".join(summary.labels[a][b] for a in axes),
                         f"{summary.metric[b, METRICS.index(m)]:.4e}", summary.case_ids[w],
                         ", ".join(summary.labels[a][w] for a in axes),
                         f"{summary.metric[w, METRICS.index(m)]:.4e}"))
    parts.append(table(["index", "best case", "settings", "value", "worst case", "settings",
                         "value"], rows))
    if n_done:
        effects = main_effects(study, summary, study.rank_by)
        parts.append(f"<h2>Sensitivity of {study.rank_by.upper()} to each axis</h2>")
        parts.append(table(["axis", "spread of the mean", "best value", "worst value"],
                            [(a, f"{s:.3e}", b, w) for a, s, b, w in effects]))
        for axis in study.axes:
            x, _ = _axis_values(study, axis)
            done = np.isfinite(x) & np.isfinite(summary.metric[:, METRICS.index(study.rank_by)])
            if len(set(x[done])) > 1:
                parts.append(img(sensitivity_figure(study, summary, axis, study.rank_by),
                                  f"{study.rank_by.upper()} versus {axis.name}"))
    parts.append("<h2>Pilot-vehicle stability</h2>")
    stab = _stability_table(summary)
    if stab:
        parts.append("<p>Per loop, pilot and gear ratio over the cases: gain margin (dB), "
                     "stability margin (distance of the Nyquist curve to -1) and the critical "
                     "gear ratio; the case with the smallest stability margin.</p>")
        parts.append(table(["loop", "pilot", "gear ratio", "cases", "unstable", "min GM (dB)",
                             "median GM (dB)", "min stability margin", "min critical G",
                             "weakest case"], stab))
    else:
        notes = "; ".join(n for n in summary.stability_notes if n != "computed") or \
            "no case finished"
        parts.append(f"<p>Not computed: {html.escape(notes)}.</p>")
    if summary.errors:
        parts.append("<h2>Failed cases</h2>")
        parts.append(table(["case", "error", "message"], [
            (cid, e.get("error", ""), e.get("message", "")[:300]) for cid, e in
            summary.errors.items()]))
    parts.append("<p class='meta'>Files: summary.csv, summary.h5, failures.csv, study.json, "
                 "cases/&lt;id&gt;.h5 hold every number shown.</p></body></html>")
    with atomic_path(out / "index.html") as tmp:
        Path(tmp).write_text("\n".join(parts), encoding="utf-8")
    return out / "index.html"
