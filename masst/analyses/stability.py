"""Pilot-vehicle stability loops (``analysis.stability.loops``).

Each loop closes the assembled model from its ``control`` input to its
``measurement`` output through each of its pilots' BDFT blocks and gear ratios
(:func:`masst.stability.population_study`, convention ``L = -H G H_BDFT``).
"""

from __future__ import annotations

import contextlib
import functools
import os
import weakref
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..core.system import System

if TYPE_CHECKING:
    from ..stability import PopulationStudy

__all__ = ["LoopSpec", "LoopAssessment", "run_stability", "stability_of_model", "loop_blocks",
           "stability_table", "prefetch", "loop_figures", "figure_jobs",
           "critical_figure_jobs", "loop_figure_jobs",
           "run", "lines", "write_csv", "write_h5", "html", "records"]


@dataclass(frozen=True)
class LoopSpec:
    """A pilot-in-the-loop stability check."""

    name: str
    control: str
    measurement: str
    pilots: tuple[str, ...]
    gear_ratios: tuple[float, ...] = (1.0,)


@dataclass(frozen=True, eq=False)
class LoopAssessment:
    """A configured stability loop and its population study over pilots and gear ratios."""

    name: str
    control: str
    measurement: str
    study: PopulationStudy
    #: the plant (control -> measurement) and the pilot blocks, for the loop plots
    plant: System | None = None
    pilots: Mapping[str, System] | None = None


def run_stability(asm, **parameters) -> list[LoopAssessment]:
    """Margins and critical gear ratios of each configured loop, for each of its pilots.

    The plant is the assembled model from the loop's ``control`` input to its
    ``measurement`` output; each pilot block closes it through the gear ratio
    (:func:`masst.stability.population_study`, convention ``L = -H G H_BDFT``).
    """
    return stability_of_model(asm, asm.build(**parameters))


@functools.lru_cache(maxsize=64)
def _library_block(name: str) -> System:
    """``masst.library.get(name)``, built once per process (the shipped blocks never change
    and a System is immutable; building the six seed-001 pilots took 8 % of the study)."""
    from .. import library

    return library.get(name)


def loop_blocks(model: System, loop: LoopSpec) -> tuple[System, dict[str, System]]:
    """The plant of ``loop`` (``control`` -> ``measurement`` of ``model``; an input without
    a unit taken as rad) and its pilot blocks from the library, by name."""
    plant = model.select(outputs=[loop.measurement], inputs=[loop.control])
    if not plant.input_units[0]:
        plant = plant.replace(input_units=["rad"])
    return plant, {name: _library_block(name) for name in loop.pilots}


def stability_of_model(asm, model: System) -> list[LoopAssessment]:
    """:func:`run_stability` on a model already built from ``asm`` (batch studies)."""
    from ..stability import population_study

    out = []
    for loop in asm.analysis.loops:
        plant, pilots = loop_blocks(model, loop)
        study = population_study(plant, pilots, loop.gear_ratios, library=False,
                                 control=loop.control, acceleration=loop.measurement)
        out.append(LoopAssessment(loop.name, loop.control, loop.measurement, study, plant,
                                  pilots))
    return out


def stability_table(rows: list[LoopAssessment]) -> list[str]:
    """Text lines of a stability assessment (one table per loop)."""
    lines = []
    for r in rows:
        lines.append(f"loop {r.name!r}: {r.control} -> {r.measurement}, L = -H G H_BDFT "
                     f"(GM dB / PM deg, S stable, U unstable)")
        lines.extend(r.study.table().splitlines())
    if any(not np.isfinite(row.margins.phase_margin_deg) for r in rows for row in r.study.rows):
        lines.append("PM +inf: |L| stays below 1 at every frequency (no gain crossover), so "
                     "no phase margin is defined; the gain margin is the measure there")
    return lines


def run(asm, model: System, parameters=None) -> list[LoopAssessment]:
    """The registry's entry point: :func:`stability_of_model`."""
    return stability_of_model(asm, model)


def lines(rows, asm=None) -> list[str]:
    """:func:`stability_table`."""
    return stability_table(rows)


def records(rows) -> list[dict]:
    """Every loop's :meth:`~masst.stability.PopulationStudy.records`, with the loop's name."""
    return [{"loop": r.name, **rec} for r in rows for rec in r.study.records()]


def write_csv(rows, folder) -> list[str]:
    """``stability.csv``: :func:`records` of all loops."""
    from ..io.tables import save_records_csv

    save_records_csv(records(rows), folder / "stability.csv",
                     ["pilot-vehicle loops: margins per loop, pilot and gear ratio"],
                     kind="stability")
    return ["stability.csv"]


def write_h5(rows, group) -> None:
    """``stability/<loop>/{pilot,gear_ratio,gain_margin_db,phase_margin_deg,stable,critical_gear_ratio}``."""
    for r in rows:
        st = r.study
        crit = {c.pilot: c.critical_gear_ratio for c in st.critical}
        g = group.create_group(f"stability/{r.name}")
        g["pilot"] = np.array([row.pilot for row in st.rows], dtype="S")
        g["gear_ratio"] = np.array([row.gear_ratio for row in st.rows], dtype=float)
        g["gain_margin_db"] = np.array([row.margins.gain_margin_db for row in st.rows])
        g["phase_margin_deg"] = np.array([row.margins.phase_margin_deg for row in st.rows])
        g["stable"] = np.array([bool(row.margins.stable) for row in st.rows])
        g["critical_gear_ratio"] = np.array([crit[row.pilot] for row in st.rows])


def critical_figure_jobs(rows) -> list:
    """Critical gear ratio per pilot, one bar chart per loop (:class:`FigureJob
    <masst.report.drawing.FigureJob>` objects)."""
    from ..report import plots
    from ..report.drawing import FigureJob

    return [FigureJob(plots.critical_gear_ratio_figure,
                      (r.name, [c.pilot.split("/", 1)[-1] for c in r.study.critical],
                       [c.critical_gear_ratio for c in r.study.critical],
                       list(r.study.gear_ratios)),
                      f"Critical gear ratio per pilot ({r.name})") for r in rows]


def figure_jobs(rows, asm=None) -> list:
    """The section's figures: :func:`critical_figure_jobs`, then :func:`loop_figure_jobs`."""
    return critical_figure_jobs(rows) + loop_figure_jobs(rows)


def html(rows, asm) -> str:
    """The section's text: one margins table per loop (its figures:
    :func:`figure_jobs`)."""
    from ..report.html import escape, table

    parts = ["<h2>Pilot-vehicle stability</h2>",
             "<p>Loop transfer function L = -H<sub>plant</sub> G H<sub>BDFT</sub>, "
             "closed by negative unity feedback; gain margin in dB, phase margin in "
             "degrees; G<sub>crit</sub> is the gear ratio where a closed-loop pole "
             "crosses the imaginary axis.</p>"]
    for r in rows:
        st = r.study
        by = {(row.pilot, row.gear_ratio): row.margins for row in st.rows}
        head = ["pilot"] + [f"G={g:g}: GM dB / PM deg" for g in st.gear_ratios] + \
            ["G_crit", "f_crit (Hz)"]
        body = []
        for c in st.critical:
            cells = [c.pilot]
            for g in st.gear_ratios:
                m = by[(c.pilot, g)]
                cells.append(f"{m.gain_margin_db:+.2f} / {m.phase_margin_deg:+.1f} "
                             f"{'stable' if m.stable else 'UNSTABLE'}")
            cells += [f"{c.critical_gear_ratio:.3f}", f"{c.freq_hz:.3f}"]
            body.append(cells)
        parts.append(f"<h3>{escape(r.name)}: {escape(r.control)} &rarr; "
                     f"{escape(r.measurement)}</h3>")
        parts.append(table(head, body))
        parts.extend(f"<p>{escape(c.pilot)}: {escape(c.note)}</p>" for c in st.critical if c.note)
    return "\n".join(parts)


#: loop -> (future of its :func:`_figure_data`, the BLAS limit held for it), by :func:`prefetch`
_PREFETCHED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def prefetch(rows) -> None:
    """Start computing the loop figures' data (:func:`loop_figures`: the root locus, about
    220 eigenvalue problems, which release the GIL) on a background thread, so that it
    runs while the report draws its other figures; :func:`loop_figures` collects it."""
    todo = [r for r in rows if r.plant is not None and r.pilots and r not in _PREFETCHED]
    if not todo or (os.cpu_count() or 1) < 2:
        return
    from concurrent.futures import ThreadPoolExecutor

    from ..core.blas import single_blas_thread

    # the BLAS limit is set from this thread and held until the data are collected: an
    # OpenBLAS limit set from another thread once this one has set one does not take
    # (the worker's 120-state eigenvector problem then ran on two spinning OpenBLAS
    # threads, 20 times its one-thread CPU time on a busy machine)
    blas = contextlib.ExitStack()
    blas.enter_context(single_blas_thread())
    pool = ThreadPoolExecutor(1, thread_name_prefix="masst-loop-figures")
    for r in todo:
        _PREFETCHED[r] = (pool.submit(_figure_data, r), blas)
    pool.shutdown(wait=False)


def _collect(r: LoopAssessment):
    """:func:`_figure_data` of ``r``, from :func:`prefetch` where it was started there (the
    BLAS limit it holds is let go with the last of its loops)."""
    hit = _PREFETCHED.pop(r, None)
    if hit is None:
        return _figure_data(r)
    future, blas = hit
    try:
        return future.result()
    finally:
        if not any(b is blas for _, b in _PREFETCHED.values()):
            blas.close()


def _figure_data(r: LoopAssessment):
    """What :func:`loop_figures` plots of ``r``: ``(g0, first, crit, marks, curves, locus)``."""
    from ..core.blas import single_blas_thread

    gears = list(r.study.gear_ratios)
    g0 = gears[0]
    first = next(iter(r.pilots))
    crit = r.study.critical[0].critical_gear_ratio
    marks = gears + ([crit] if np.isfinite(crit) else [])
    with single_blas_thread():   # ~100-state eigenproblems: BLAS threads only contend
        curves, locus = _loop_curves(r, g0, first, 1.5 * max(marks), marks)
    return g0, first, crit, marks, curves, locus


def _loop_curves(r: LoopAssessment, g0: float, first: str, gain_max: float, marks):
    """The Nyquist curves of the pilots' loops at ``g0`` and the root locus of ``first``'s:
    from the study's kept loops, or (a study computed in another process, e.g. a batch
    worker) from the loops built again and evaluated on their own grids."""
    if r.study.has_loops:
        curves = {n: r.study.nyquist(n, g0)[1] for n in r.pilots}
        return curves, r.study.root_locus(first, gain_max, include_gains=marks)
    from ..stability import pilot_vehicle_loop, root_locus, scaled_loop
    from ..stability.plots import nyquist_curve

    unit = {n: pilot_vehicle_loop(r.plant, block, 1.0, control=r.control,
                                  acceleration=r.measurement).loop
            for n, block in r.pilots.items()}
    curves = {n: nyquist_curve(scaled_loop(L, g0))[1] for n, L in unit.items()}
    return curves, root_locus(unit[first], gain_max, include_gains=marks)


def loop_figure_jobs(rows) -> list:
    """Per loop: the Nyquist plot of every pilot's loop at the first gear ratio (critical
    point -1), and the root locus of the first pilot's loop over the gear ratio
    (:class:`FigureJob <masst.report.drawing.FigureJob>` objects; their data are
    computed here).

    The curves are those the margins were computed from (the study's refined grids) and
    the root locus starts from the study's minimal loop: nothing is decomposed again.
    """
    from ..report import loop_plots
    from ..report.drawing import FigureJob

    out = []
    for r in rows:
        if r.plant is None or not r.pilots:
            continue
        g0, first, crit, marks, curves, locus = _collect(r)
        out.append(FigureJob(
            loop_plots.nyquist_figure,
            (r.name, g0, {n.split("/", 1)[-1]: v for n, v in curves.items()}),
            f"Nyquist plot of the loop {r.name} at gear ratio {g0:g}, one curve per pilot; "
            f"the loop is stable while the curves do not encircle the critical point -1"))
        shown = [g0] + ([crit] if np.isfinite(crit) else [])
        out.append(FigureJob(
            loop_plots.root_locus_figure,
            (r.name, first.split("/", 1)[-1], locus, shown, r.study.critical[0].freq_hz),
            f"Root locus of the loop {r.name} over the gear ratio G from 0 to "
            f"{1.5 * max(marks):.3g} for the pilot {first} (upper half-plane, near the "
            f"crossing); diamonds at G = {g0:g}" +
            (f" and at G_crit = {crit:.3g}" if np.isfinite(crit) else "")))
    return out


def loop_figures(rows) -> list[tuple[bytes, str]]:
    """:func:`loop_figure_jobs` drawn here: ``(png, caption)``."""
    return [(job.png(), job.alt) for job in loop_figure_jobs(rows)]
