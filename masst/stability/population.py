"""Pilot-population studies: margins and critical gear ratios for many BDFTs at once.

Glossary
--------
pilot
    A BDFT block (seat acceleration in m/s^2 -> inceptor rotation in rad),
    from the shipped library (:mod:`masst.library`, names ``bdft/...``) or
    given by the user.
gear ratio
    ``G`` of ``theta_0 = G delta_0`` (rad/rad); the loop is linear in ``G``,
    so the critical gear ratio is the critical gain of the unit-gear loop.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..core.system import System
from ..errors import ValidationError
from .gain_study import CriticalGains, RootLocus, _critical_of, _root_locus
from .loops import collective_percent_to_rad, loop_only
from .margins import Margins, _Loop, _margins_and_abscissa, _nyquist_of, _siso, phase_crossings

__all__ = ["PopulationRow", "PilotCritical", "PopulationStudy", "population_study"]


@dataclass(frozen=True)
class PopulationRow:
    """Margins of one pilot at one gear ratio.

    Attributes
    ----------
    pilot : str
    gear_ratio : float
    margins : Margins
    """

    pilot: str
    gear_ratio: float
    margins: Margins

    def record(self) -> dict:
        """Plain values: pilot, gear ratio, margins (dB, deg, Hz, s), stability."""
        m = self.margins
        return {"pilot": self.pilot, "gear_ratio": self.gear_ratio,
                "gain_margin_db": m.gain_margin_db, "phase_crossover_hz": m.phase_crossover_hz,
                "phase_margin_deg": m.phase_margin_deg, "gain_crossover_hz": m.gain_crossover_hz,
                "delay_margin_s": m.delay_margin_s, "stable": m.stable}


@dataclass(frozen=True)
class PilotCritical:
    """Critical gear ratio of one pilot.

    Attributes
    ----------
    pilot : str
    critical_gear_ratio : float
        First gear ratio where the loop becomes unstable (``inf`` if none).
    freq_hz : float
        Frequency of the closed-loop pole on the imaginary axis there (Hz).
    gains : CriticalGains
        Every stability change found.
    """

    pilot: str
    critical_gear_ratio: float
    freq_hz: float
    gains: CriticalGains

    @property
    def note(self) -> str:
        """Empty, or why ``critical_gear_ratio`` is the lowest gear ratio searched
        (:meth:`CriticalGains.low_end_note`)."""
        return self.gains.low_end_note("gear ratio")


@dataclass(frozen=True)
class PopulationStudy:
    """Result of :func:`population_study`.

    Attributes
    ----------
    gear_ratios : tuple of float
    rows : tuple of PopulationRow
        One per pilot and gear ratio, pilots in input order.
    critical : tuple of PilotCritical
        One per pilot.
    skipped : tuple of (str, str)
        Library blocks that are not collective-rotation BDFTs, with the reason.
    """

    gear_ratios: tuple[float, ...]
    rows: tuple[PopulationRow, ...]
    critical: tuple[PilotCritical, ...]
    skipped: tuple[tuple[str, str], ...]
    #: pilot -> its unit-gear loop with the decompositions and refined grids the margins
    #: used, so that the report's Nyquist and root-locus figures redo none of them; kept
    #: in the computing process only (not pickled)
    _loops: Mapping[str, _Loop] | None = field(default=None, repr=False, compare=False)

    def __getstate__(self):
        return {**self.__dict__, "_loops": None}

    @property
    def has_loops(self) -> bool:
        """Whether the pilots' loops are kept (in the process that computed the study):
        :meth:`nyquist` and :meth:`root_locus` need them."""
        return self._loops is not None

    def _loop(self, pilot: str) -> _Loop:
        if self._loops is None:
            raise ValidationError("PopulationStudy: the loops are not kept in this process "
                                  "(the study was computed elsewhere); run population_study "
                                  "again here")
        if pilot not in self._loops:
            from ..errors import unknown_name

            raise unknown_name("pilot", pilot, list(self._loops))
        return self._loops[pilot]

    def nyquist(self, pilot: str, gear_ratio: float) -> tuple[np.ndarray, np.ndarray]:
        """``(freq_hz, L(j 2 pi f))`` of ``pilot``'s loop at ``gear_ratio``: the refined
        grid and values its margins were computed from (no new evaluation when the
        gear ratio is one of the study's)."""
        return _nyquist_of(self._loop(pilot), float(gear_ratio))

    def root_locus(self, pilot: str, gain_max: float, *,
                   include_gains: Sequence[float] = ()) -> RootLocus:
        """:func:`masst.stability.root_locus` of ``pilot``'s unit-gear loop over the gear
        ratio, from the study's minimal loop (bitwise the same locus)."""
        lp = self._loop(pilot)
        return _root_locus(_siso(lp.system, "root_locus"), lp.mp, gain_max,
                           include_gains=include_gains)

    @property
    def pilots(self) -> tuple[str, ...]:
        """Pilot names in study order."""
        return tuple(c.pilot for c in self.critical)

    def records(self) -> list[dict]:
        """One plain record per row, with the pilot's critical gear ratio."""
        crit = {c.pilot: c for c in self.critical}
        return [{**r.record(), "critical_gear_ratio": crit[r.pilot].critical_gear_ratio,
                 "critical_freq_hz": crit[r.pilot].freq_hz} for r in self.rows]

    def table(self) -> str:
        """Text table: per pilot, GM (dB) / PM (deg) and S(table)/U(nstable) at each gear
        ratio, then the critical gear ratio and its frequency."""
        head = ["pilot"] + [f"G={g:g} GM dB / PM deg" for g in self.gear_ratios] + ["G_crit", "f_crit Hz"]
        lines = [" | ".join(head), " | ".join("---" for _ in head)]
        by = {(r.pilot, r.gear_ratio): r.margins for r in self.rows}
        for c in self.critical:
            cells = [c.pilot]
            for g in self.gear_ratios:
                m = by[(c.pilot, g)]
                flag = "S" if m.stable else "U"
                cells.append(f"{m.gain_margin_db:+.2f} / {m.phase_margin_deg:+.1f} {flag}")
            cells += [f"{c.critical_gear_ratio:.3f}", f"{c.freq_hz:.3f}"]
            lines.append(" | ".join(cells))
        lines.extend(f"{c.pilot}: {c.note}" for c in self.critical if c.note)
        return "\n".join(lines)



def _library_pilots(prefix: str, collective_range_deg: float | None):
    from .. import library

    chosen, skipped = {}, []
    for nm in library.names(prefix):
        block = library.get(nm)
        if block.n_inputs != 1 or block.n_outputs != 1:
            skipped.append((nm, f"not SISO ({block.n_outputs}x{block.n_inputs})"))
            continue
        unit_in, unit_out = block.input_units[0], block.output_units[0]
        if unit_in not in ("m/s^2", ""):
            skipped.append((nm, f"input in {unit_in!r}, not a seat acceleration"))
        elif unit_out == "rad":
            chosen[nm] = block
        elif unit_out == "%":
            if collective_range_deg is None:
                skipped.append((nm, "output in % of collective travel: give "
                                    "collective_range_deg to convert it"))
            else:
                chosen[nm] = collective_percent_to_rad(block, collective_range_deg)
        else:
            skipped.append((nm, f"output in {unit_out!r}, not an inceptor rotation in rad"))
    return chosen, skipped


def population_study(plant: System, pilots: Mapping[str, System] | None = None,
                     gear_ratios: Sequence[float] = (0.5, 0.7, 0.9, 1.1), *,
                     library: bool | str = True, control: str = "theta_0",
                     acceleration: str | None = None, collective_range_deg: float | None = None,
                     gain_range: tuple[float, float] = (1e-3, 1e3)) -> PopulationStudy:
    """Margins per pilot and gear ratio, and each pilot's critical gear ratio.

    Parameters
    ----------
    plant : System
        Vehicle with input ``control`` (rad) and output ``acceleration`` (m/s^2).
    pilots : mapping of str to System, optional
        User BDFTs (acceleration in, rotation in rad out), studied with the
        library ones.
    gear_ratios : sequence of float
        Gear ratios of the table.
    library : bool or str
        ``True``: every shipped BDFT (``masst.library.names("bdft/")``) whose
        output is an inceptor rotation (rad), or in % of collective travel when
        ``collective_range_deg`` is given; a string: only the library names
        with that prefix (e.g. ``"bdft/seed001/"``); ``False``: none.
    control, acceleration : str
        Plant signals (see :func:`masst.stability.pilot_vehicle_loop`).
    collective_range_deg : float, optional
        Angle of 100 % collective travel, to use BDFTs published in %.
    gain_range : (float, float)
        Gear-ratio range searched for the critical gear ratio.

    Returns
    -------
    PopulationStudy

    Raises
    ------
    ValidationError
        No pilot at all, bad gear ratios, or a user pilot that is not a System.

    Examples
    --------
    >>> from masst import System
    >>> from masst.stability import population_study
    >>> plant = System.from_zpk([], [-1.0, -1.0], 10.0, inputs=["theta_0"], outputs=["az"],
    ...                         input_units="rad", output_units="m/s^2")
    >>> pilot = System.from_zpk([], [-1.0], -0.1, inputs=["a"], outputs=["d"],
    ...                         input_units="m/s^2", output_units="rad")
    >>> st = population_study(plant, {"p": pilot}, [1.0], library=False)
    >>> round(st.critical[0].critical_gear_ratio, 6)   # (s + 1)^3 + G: critical at G = 8
    8.0
    """
    gs = tuple(float(g) for g in gear_ratios)
    if not gs or not all(np.isfinite(g) and g > 0 for g in gs):
        raise ValidationError(f"population_study: gear_ratios must be positive finite numbers, "
                              f"found {gear_ratios!r}")
    chosen, skipped = {}, []
    if library:
        prefix = library if isinstance(library, str) else "bdft/"
        chosen, skipped = _library_pilots(prefix, collective_range_deg)
    for nm, block in (pilots or {}).items():
        if not isinstance(block, System):
            raise ValidationError(f"population_study: pilot {nm!r} must be a masst.System, "
                                  f"found {type(block).__name__}")
        chosen[str(nm)] = block
    if not chosen:
        why = "; ".join(f"{n}: {r}" for n, r in skipped[:4])
        raise ValidationError("population_study: no pilot to study (give pilots, or a library "
                              "prefix that matches rotation BDFTs)" + (f"; skipped {why}" if why
                                                                       else ""))
    lo, hi = (float(k) for k in gain_range)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 <= lo < hi):
        raise ValidationError(f"population_study: gain_range must satisfy 0 <= low < high, "
                              f"found {gain_range}")
    if isinstance(plant, System):   # the loops need none of the plant's (large) metadata
        plant = plant.replace(metadata={})
    from ..core.blas import single_blas_thread

    def study(item):
        nm, block = item
        unit = loop_only(plant, block, 1.0, control=control, acceleration=acceleration)
        return _pilot_study(nm, _Loop(_siso(unit, "population_study"), 1e-9), gs, lo, hi)

    rows, crits, loops = [], [], {}
    with single_blas_thread():   # matrices of ~100 states: BLAS threads only contend
        for nm, (lp, pilot_rows, crit) in zip(chosen, _map_pilots(study, chosen.items()),
                                             strict=True):
            loops[nm] = lp
            rows.extend(pilot_rows)
            crits.append(crit)
    return PopulationStudy(gs, tuple(rows), tuple(crits), tuple(skipped), loops)


def _pilot_study(nm: str, lp: _Loop, gs: tuple[float, ...], lo: float,
                 hi: float) -> tuple[_Loop, list[PopulationRow], PilotCritical]:
    """One pilot's rows (margins at each gear ratio) and critical gear ratio."""
    rows, abscissae = [], {}   # gear ratio -> spectral abscissa, where from lp's minimal part
    for g in gs:   # L is linear in G: the loop at G is the unit-gear loop times G
        lg = lp.scaled(g)
        m, a = _margins_and_abscissa(lg)
        if lg.base is lp:
            abscissae[g] = a
        rows.append(PopulationRow(nm, g, m))
    cg = _critical_of(lp, phase_crossings(lp), lo, hi, known=abscissae)
    first = next((b for b in cg.boundaries if b.gain == cg.critical_gain), None)
    return lp, rows, PilotCritical(nm, cg.critical_gain,
                                   first.freq_hz if first else float("nan"), cg)


def _map_pilots(fn, items):
    """``map(fn, items)``, on as many threads as the calling thread may run numba kernels
    on (at most the processors; one where a caller, e.g. a batch worker, asked for one).

    Each worker runs its numba kernels serially (their ``_serial`` twins, the same
    arithmetic, without the GIL) and LAPACK releases the GIL, so the pilots' eigenvalue
    problems and sweeps run side by side; the results are those of the serial loop bit
    for bit.
    """
    items = list(items)
    import numba

    workers = min(len(items), numba.get_num_threads(), os.cpu_count() or 1, _MAX_THREADS)
    if workers < 2:
        return [fn(it) for it in items]
    from concurrent.futures import ThreadPoolExecutor

    def serial(it):
        numba.set_num_threads(1)   # per thread: the kernels' serial twins
        return fn(it)

    with ThreadPoolExecutor(workers, thread_name_prefix="masst-pilot") as pool:
        return list(pool.map(serial, items))


#: threads of :func:`_map_pilots` at most (set to 1 for the serial loop)
_MAX_THREADS = 2
