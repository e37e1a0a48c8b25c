"""Population studies on disk: ``save_population`` / ``load_population``.

``.h5``: the whole :class:`~masst.stability.PopulationStudy` (every margin,
crossing, closed-loop pole and stability change) as a typed record
(:mod:`masst.io.records`), format ``masst-population`` version 1, read back
exactly. ``.csv``: its :meth:`~masst.stability.PopulationStudy.records`, one row
per pilot and gear ratio, first line ``# MASST-py <version> population``, floats
at 17 significant digits (an export). The pair lives beside the class, as the
index results' do (:mod:`masst.indices.files`): the file primitives are in
:mod:`masst.io`, below.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import ValidationError
from ..io.records import load_record_file, save_record_file
from ..io.tables import save_records_csv
from .gain_study import CriticalGains, GainBoundary
from .margins import Crossing, Margins
from .population import PilotCritical, PopulationRow, PopulationStudy

__all__ = ["save_population", "load_population", "POPULATION_TYPES"]

#: The classes a stored population study is made of (for :func:`masst.io.records.read_record`).
POPULATION_TYPES = (PopulationStudy, PopulationRow, PilotCritical, Margins, Crossing,
                    CriticalGains, GainBoundary)


def save_population(study: PopulationStudy, path: str | os.PathLike, *,
                    force: bool = False) -> Path:
    """Write a population study to ``.h5`` (exact) or ``.csv`` (the records), atomically.

    An existing file is replaced only if MASST-py wrote it, or with ``force=True``.

    Raises
    ------
    ValidationError
        Not a PopulationStudy, or another suffix.
    OutputExistsError
        ``path`` is a file MASST-py did not write.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from masst import System
    >>> from masst.stability import population_study
    >>> plant = System.from_zpk([], [-1.0, -1.0], 10.0, inputs=["theta_0"], outputs=["az"],
    ...                         input_units="rad", output_units="m/s^2")
    >>> pilot = System.from_zpk([], [-1.0], -0.1, inputs=["a"], outputs=["d"],
    ...                         input_units="m/s^2", output_units="rad")
    >>> st = population_study(plant, {"a": pilot}, [1.0, 2.0], library=False)
    >>> back = load_population(save_population(st, pathlib.Path(tempfile.mkdtemp()) / "p.h5"))
    >>> back.table() == st.table()
    True
    """
    if not isinstance(study, PopulationStudy):
        raise ValidationError(f"save_population: expected a PopulationStudy, found "
                              f"{type(study).__name__}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".h5", ".hdf5"):
        return save_record_file(study, path, "population", force=force)
    if suffix != ".csv":
        raise ValidationError(f"population-study file {str(path)!r}: use a .h5, .hdf5, .csv "
                              f"file name")
    return save_records_csv(study.records(), path,
                            ["pilot-population study: margins per pilot and gear ratio"],
                            kind="population", empty_header=("pilot",), force=force)


def load_population(path: str | os.PathLike) -> PopulationStudy:
    """Read a population study written by :func:`save_population` (``.h5``).

    Raises
    ------
    FileNotFoundError
    FileFormatError
        Not a MASST-py population-study file, damaged, or a CSV export.
    """
    return load_record_file(path, "population", POPULATION_TYPES)
