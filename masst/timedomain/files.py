"""Simulation results on disk: :class:`TimeResponse` in the ``masst-timeseries`` layouts.

The layouts, and the helpers that write them, are those of
:mod:`masst.io.timeseries` (measured runs): one run ``run1`` with a ``time`` dataset and
a JSON attribute ``simulation`` (system, inputs held at zero, hold, method, output
order) in HDF5; ``# MASST-py simulation of ...`` comment lines, then ``time [s],<output>
[<unit>],...`` rows, in CSV.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import FileFormatError, ValidationError
from ..io.outputs import check_output_file
from ..io.timeseries import FORMAT, FORMAT_VERSION, tag_file, write_channel, write_csv_rows
from .result import TimeResponse

__all__ = ["save_simulation", "load_simulation"]


def save_simulation(response: TimeResponse, path, *, force: bool = False) -> Path:
    """Write a :class:`~masst.timedomain.TimeResponse` to ``.h5``/``.hdf5`` or ``.csv``.

    HDF5 keeps everything (:func:`load_simulation` returns an equal result); the CSV
    has ``time [s],<output> [<unit>],...`` rows, which
    :func:`masst.io.timeseries.load_timeseries` reads
    when the time grid is uniform. Atomic; an existing file is replaced only if
    MASST-py wrote it, or with ``force=True``.

    Raises
    ------
    ValidationError
        Not a TimeResponse, or another suffix.
    OutputExistsError
        ``path`` is a file MASST-py did not write.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from masst import System, simulate
    >>> lag = System([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["u"], outputs=["y"],
    ...              output_units=["m"], name="lag")
    >>> r = simulate(lag, np.linspace(0.0, 1.0, 11), np.ones(11))
    >>> p = save_simulation(r, pathlib.Path(tempfile.mkdtemp()) / "lag.h5")
    >>> bool(np.array_equal(load_simulation(p).y, r.y))
    True
    """
    if not isinstance(response, TimeResponse):
        raise ValidationError(f"save_simulation: expected a TimeResponse, found "
                              f"{type(response).__name__}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".h5", ".hdf5"):
        raise ValidationError(f"simulation file {str(path)!r}: use a .csv, .h5 or .hdf5 name")
    check_output_file(path, force=force, what="simulation")
    r = response
    if suffix == ".csv":
        comments = [f"MASST-py simulation of {r.system_name!r}; hold {r.hold}; method {r.method}"]
        if r.held_zero:
            comments.append(f"inputs held at zero: {' '.join(r.held_zero)}")
        header = ["time [s]"] + [f"{o} [{u}]" if u else o
                                 for o, u in zip(r.outputs, r.output_units, strict=True)]
        write_csv_rows(path, comments, header, np.vstack([r.t[None, :], r.y]).T)
        return path
    from ..io.h5safe import write_h5

    with write_h5(path, suffix=path.suffix) as f:
        tag_file(f)
        g = f.create_group("run1")
        g.attrs["simulation"] = json.dumps({
            "system_name": r.system_name, "hold": r.hold, "method": r.method,
            "inputs": list(r.inputs), "held_zero": list(r.held_zero),
            "outputs": list(r.outputs)})
        write_channel(g, "time", r.t, "s")
        for name, unit, row in zip(r.outputs, r.output_units, r.y, strict=True):
            write_channel(g, name, row, unit)
        if r.final_state is not None:
            g.attrs["final_state"] = np.asarray(r.final_state, dtype=float)
    return path


def load_simulation(path) -> TimeResponse:
    """Read a :class:`~masst.timedomain.TimeResponse` written by :func:`save_simulation` (HDF5).

    Raises
    ------
    FileNotFoundError
        No such file.
    FileFormatError
        Not a simulation file of this layout, or damaged; the message names the file.
    """
    from ..io.h5safe import read_h5

    path = Path(path)
    with read_h5(path, FORMAT, "simulation", version=FORMAT_VERSION) as f:
        if "run1" not in f or "simulation" not in f["run1"].attrs:
            raise FileFormatError(f"{str(path)!r} is a {FORMAT} file without a simulation run "
                                  f"'run1'")
        g = f["run1"]
        info = json.loads(g.attrs["simulation"])
        t = g["time"][()]
        order = list(info["outputs"])
        y = np.vstack([g[k][()] for k in order]) if order else np.zeros((0, t.size))
        units = [str(g[k].attrs.get("unit", "")) for k in order]
        final = g.attrs.get("final_state")
        return TimeResponse(t, y, tuple(order), tuple(units), tuple(info["inputs"]),
                            tuple(info["held_zero"]), info["hold"], info["method"],
                            None if final is None else np.asarray(final), info["system_name"])
