"""Frequency responses on disk: HDF5 (exact round trip) and CSV (real/imaginary columns).

Layout ``masst.FrequencyResponse`` version 1 (HDF5): root attributes ``format``,
``format_version``, ``method``, ``system_name``; datasets ``freq_hz`` (Hz),
``response`` (complex, axes output, input, frequency), ``at_pole`` (bool) and the
string datasets ``inputs outputs input_units output_units``.

CSV: a header ``freq_hz,Re <output> / <input> [<unit>],Im ...`` (the unit is
``output_unit/input_unit``), then one row per frequency, floats at 17 significant
digits. It is an export for spreadsheets: :func:`load_frequency_response` reads the
HDF5 layout.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

from ..errors import FileFormatError, ValidationError
from ..sweep.result import FrequencyResponse
from .atomic import atomic_path
from .h5safe import read_h5, write_h5
from .outputs import check_output_file

__all__ = ["save_frequency_response", "load_frequency_response", "FRF_FORMAT"]

FRF_FORMAT = "masst.FrequencyResponse"
_NAMES = ("inputs", "outputs", "input_units", "output_units")


def save_frequency_response(frf: FrequencyResponse, path: str | os.PathLike, *,
                            force: bool = False) -> Path:
    """Write ``frf`` to ``path`` (``.h5``/``.hdf5`` or ``.csv``), atomically.

    Parameters
    ----------
    frf : FrequencyResponse
    path : path-like
        The file; its folder must exist. An existing file is replaced only if
        MASST-py wrote it (:func:`masst.io.outputs.check_output_file`) or with
        ``force=True``.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValidationError
        Not a FrequencyResponse, or another extension.
    OutputExistsError
        ``path`` is a file MASST-py did not write.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> fr = FrequencyResponse(np.array([1.0, 2.0]), np.array([[[1j, 2.0]]]), ("f",), ("a",),
    ...                        ("N",), ("m/s^2",), "example", "osc")
    >>> p = save_frequency_response(fr, pathlib.Path(tempfile.mkdtemp()) / "fr.h5")
    >>> load_frequency_response(p).get("a", "f")
    array([0.+1.j, 2.+0.j])
    """
    if not isinstance(frf, FrequencyResponse):
        raise ValidationError(f"save_frequency_response: expected a FrequencyResponse, found "
                              f"{type(frf).__name__}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".h5", ".hdf5", ".csv"):
        raise ValidationError(f"frequency-response file {str(path)!r}: use a .h5, .hdf5 or "
                              f".csv file name")
    check_output_file(path, force=force, what="frequency-response")
    if suffix == ".csv":
        _write_csv(frf, path)
        return path
    import h5py

    # built in memory, sealed, written atomically: a full disk never reaches libhdf5
    with write_h5(path, suffix=path.suffix) as h5:
        h5.attrs["format"] = FRF_FORMAT
        h5.attrs["format_version"] = 1
        h5.create_dataset("freq_hz", data=frf.freq_hz)
        h5.create_dataset("response", data=frf.response)
        h5.create_dataset("at_pole", data=frf.at_pole)
        for k in _NAMES:
            h5.create_dataset(k, data=np.array(getattr(frf, k), dtype=object),
                              dtype=h5py.string_dtype())
        h5.attrs["method"] = frf.method
        h5.attrs["system_name"] = frf.system_name
    return path


def _write_csv(frf: FrequencyResponse, path: Path) -> None:
    header = ["freq_hz"]
    columns = [(o, i, a, b) for a, o in enumerate(frf.outputs) for b, i in enumerate(frf.inputs)]
    for o, i, a, b in columns:
        unit = f"{frf.output_units[a] or '-'}/{frf.input_units[b] or '-'}"
        header += [f"Re {o} / {i} [{unit}]", f"Im {o} / {i} [{unit}]"]
    flat = frf.response.reshape(-1, frf.n_freq)
    with atomic_path(path, suffix=".csv") as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for k in range(frf.n_freq):
            row = [repr(float(frf.freq_hz[k]))]
            for v in flat[:, k]:
                row += [repr(float(v.real)), repr(float(v.imag))]
            w.writerow(row)


def load_frequency_response(path: str | os.PathLike) -> FrequencyResponse:
    """Read a file written by :func:`save_frequency_response` (HDF5 layout).

    Raises
    ------
    FileNotFoundError
        No such file.
    FileFormatError
        Not a MASST-py frequency-response file, or damaged; the message names the file.
    """
    path = Path(path)
    if path.suffix.lower() == ".csv":
        raise FileFormatError(f"{str(path)!r}: the CSV layout is an export; load the .h5 file")
    with read_h5(path, FRF_FORMAT, "frequency-response") as h5:
        names = {k: [x.decode() if isinstance(x, bytes) else str(x) for x in h5[k][()]]
                 for k in _NAMES}
        return FrequencyResponse(h5["freq_hz"][()], h5["response"][()],
                                 method=str(h5.attrs["method"]),
                                 system_name=str(h5.attrs["system_name"]),
                                 at_pole=h5["at_pole"][()], **names)
