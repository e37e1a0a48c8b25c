"""HTML reports of time histories: measures tables, time plots, running RMS, caution zone.

Files of a report folder (written together, :func:`masst.io.outputs.owned_folder`):

- ``index.html``: the tables and figures (PNG inline);
- ``measures.csv``: one row per channel (weighting, route, a_w, MTVV, VDV, crest
  factor, the ISO 2631-1 6.3.3 ratios);
- ``totals.csv``: vibration total values per site, the daily exposure and the GVI from
  the time histories when computed;
- ``weighted.csv``: time, the weighted signals and their running RMS;
- the simulation's ``time_histories.csv`` and ``time_histories.h5`` (``masst simulate``).
"""

from __future__ import annotations

import dataclasses
import html
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from .._version import __version__
from ..io import tables as _tables
from ..io.outputs import owned_folder
from .html import CSS, img, table
from .plots import figure_png

__all__ = ["TimeReport", "write_time_report"]


@dataclasses.dataclass(frozen=True)
class TimeReport:
    """Everything a time-history report shows (plain results; nothing is computed here).

    Attributes
    ----------
    title : str
    t : ndarray, shape (N,)
    signals : dict {name: (samples (N,), unit)}
        The unweighted channels plotted.
    measures : list of ChannelMeasures
    totals : list of SiteTotal
    summary : list of (label, value, unit)
        Further lines (daily exposure, GVI from time and frequency domain...).
    exposure_s : float or None
        Daily exposure duration for the caution-zone point (seat, health).
    caution_aw : float or None
        Seat ``a_w`` (largest ``k a_w``, health factors) for the caution-zone point.
    notes : list of str
    """

    title: str
    t: np.ndarray
    signals: dict
    measures: list
    totals: list
    summary: list
    exposure_s: float | None = None
    caution_aw: float | None = None
    notes: list = dataclasses.field(default_factory=list)


def _time_figure(t, signals: dict) -> bytes:
    from matplotlib.figure import Figure

    names = list(signals)[:12]
    fig = Figure(figsize=(8.0, 1.6 * max(len(names), 1) + 0.6), dpi=100)
    for i, name in enumerate(names):
        ax = fig.add_subplot(len(names), 1, i + 1)
        x, unit = signals[name]
        ax.plot(t, x, lw=0.6)
        ax.set_ylabel(f"{name}\n[{unit or '-'}]", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    if names:
        fig.axes[-1].set_xlabel("time (s)")
    fig.suptitle("time histories (unweighted)", fontsize=10)
    return figure_png(fig)


def _running_figure(t, measures) -> bytes:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 4.2), dpi=100)
    ax = fig.add_subplot(1, 1, 1)
    for m in measures:
        ax.plot(t, m.running, lw=1.0, label=f"{m.spec.name} ({m.weighting})")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("running RMS, tau = 1 s (m/s^2)")
    ax.set_title("running RMS of the weighted signals (its maximum is the MTVV)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return figure_png(fig)


def _measure_columns(measures):
    def col(attr):
        return np.array([getattr(m, attr) for m in measures], dtype=float)

    return [("channel", np.array([m.spec.name for m in measures])),
            ("site", np.array([m.spec.site for m in measures])),
            ("axis", np.array([m.spec.axis for m in measures])),
            ("weighting", np.array([m.weighting for m in measures])),
            ("route", np.array([m.route for m in measures])),
            ("a_w_m_s2", col("a_w")), ("mtvv_m_s2", col("mtvv")), ("vdv_m_s1.75", col("vdv")),
            ("crest_factor", col("crest_factor")), ("mtvv_over_a_w", col("mtvv_ratio")),
            ("vdv_over_a_w_T4", col("vdv_ratio"))]


def write_time_report(report: TimeReport, folder, *, force: bool = False, kind: str = "simulate",
                      extra_files=None) -> Path:
    """Write the report folder (see the module docstring); returns ``index.html``.

    ``extra_files`` is a callable ``f(tmp_folder)`` writing further files (the
    simulated time histories) into the folder before it is installed.
    """
    from ..indices import caution_zone_figure

    folder = Path(folder)
    t = report.t
    with owned_folder(folder, kind, force=force, what="report") as tmp:
        if report.measures:
            _tables.save_table_csv(_measure_columns(report.measures), tmp / "measures.csv",
                                   [f"time-history measures: {report.title}"],
                                   kind="measures")
            cols = [("time_s", t)]
            for m in report.measures:
                cols += [(f"{m.spec.name}_{m.weighting}", m.weighted),
                         (f"{m.spec.name}_running_rms", m.running)]
            _tables.save_table_csv(cols, tmp / "weighted.csv", ["weighted signals (m/s^2)"],
                                   kind="weighted")
        rows = [(f"{'a_hv' if s.site == 'hand' else 'a_v'} {s.group} ({s.purpose}, k = "
                 f"{', '.join(f'{k:g}' for k in s.k)})",
                 s.value, "m/s^2") for s in report.totals] + list(report.summary)
        if rows:
            _tables.save_table_csv([("quantity", np.array([r[0] for r in rows])),
                                    ("value", np.array([float(r[1]) for r in rows])),
                                    ("unit", np.array([r[2] for r in rows]))],
                                   tmp / "totals.csv", ["totals and summary"], kind="totals")
        if extra_files is not None:
            extra_files(tmp)
        figs = []
        if report.signals:
            figs.append(img(_time_figure(t, report.signals), "time histories"))
        if report.measures:
            figs.append(img(_running_figure(t, report.measures), "running RMS (tau = 1 s)"))
        if report.caution_aw is not None and report.exposure_s is not None:
            fig = caution_zone_figure([("seat", report.exposure_s, report.caution_aw)])
            figs.append(img(figure_png(fig), "ISO 2631-1 Annex B health guidance caution zone"))
        mtab = table(["channel", "site", "axis", "weighting", "route", "a_w (m/s^2)",
                       "MTVV (m/s^2)", "VDV (m/s^1.75)", "crest factor", "MTVV/a_w",
                       "VDV/(a_w T^1/4)"],
                      [(m.spec.name, m.spec.site, m.spec.axis, m.weighting, m.route,
                        f"{m.a_w:.4g}", f"{m.mtvv:.4g}", f"{m.vdv:.4g}", f"{m.crest_factor:.3g}",
                        f"{m.mtvv_ratio:.3g}", f"{m.vdv_ratio:.3g}") for m in report.measures])
        stab = table(["quantity", "value", "unit"],
                      [(a, f"{float(b):.4g}", c) for a, b, c in rows])
        notes = "".join(f"<p>{html.escape(n)}</p>" for n in report.notes)
        stamp = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
        page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>"
                f"{html.escape(report.title)}</title><style>{CSS}</style></head><body>"
                f"<h1>{html.escape(report.title)}</h1><p class='meta'>MASST-py {__version__}, "
                f"{stamp}; {t.size} samples, {t[-1] - t[0]:.4g} s</p>{notes}"
                f"<h2>Measures per channel (ISO 2631-1, ISO 5349-1)</h2>{mtab}"
                f"<h2>Totals</h2>{stab}<h2>Figures</h2>{''.join(figs)}</body></html>")
        (tmp / "index.html").write_text(page, encoding="utf-8")
    return folder / "index.html"
