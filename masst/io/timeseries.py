"""Time histories with units on disk: measured runs and simulation results, CSV and HDF5.

Every channel is converted to SI where it is read (``g -> m/s^2``, ``deg -> rad``
...), visibly, by the table :data:`UNITS`; the unit found in the file is kept in
:attr:`TimeSeries.source_units`.

Layouts (version 1)
-------------------
CSV, one run per file::

    # any number of comment lines (kept as metadata "comments")
    time [s],seat_az [g],collective [deg]
    0.0,0.012,0.51
    ...

The header names each column with its unit in brackets (no bracket: no unit);
the first column is the time, named ``time`` or ``t``, uniformly sampled.

A file MASST-py writes starts with the comment line ``# masst-timeseries 1``
(which marks it as its own; it is not kept among the comments when read).

HDF5, one or more runs per file: root attributes ``format = "masst-timeseries"``
and ``format_version = 1``; one group per run (``/run1``, ``/run2``, ...; the group
name is the run label) holding a 1-D dataset per channel with a string attribute
``unit``, and the sampling either as a group attribute ``fs_hz`` (with optional
``t0_s``) or as a dataset ``time`` (unit s).

Simulation results are written in the same layouts by
:func:`masst.timedomain.save_simulation`, with :func:`tag_file`, :func:`write_channel`
and :func:`write_csv_rows` of this module.

Glossary
--------
fs_hz
    Sampling rate (Hz).
data
    Samples, shape (n_samples, n_channels), SI units.
"""

from __future__ import annotations

import csv
import math
import re
import types
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import (
    DimensionError,
    DuplicateNameError,
    FileFormatError,
    NonFiniteError,
    UnitError,
    ValidationError,
    unknown_name,
)
from .atomic import atomic_path
from .outputs import check_output_file

__all__ = ["TimeSeries", "UNITS", "to_si", "uniform_sampling", "load_timeseries",
           "save_timeseries", "tag_file", "write_channel", "write_csv_rows", "FORMAT",
           "FORMAT_VERSION"]

FORMAT = "masst-timeseries"
FORMAT_VERSION = 1
_CSV_TAG = f"{FORMAT} {FORMAT_VERSION}"

G0 = 9.80665  # standard gravity, m/s^2 (ISO 80000-3)

UNITS: Mapping[str, tuple[str, float]] = types.MappingProxyType({
    # unit as written -> (SI unit, factor): value_si = value * factor
    "": ("", 1.0), "-": ("", 1.0), "1": ("", 1.0),
    "%": ("%", 1.0),  # percent of inceptor travel: kept, no SI equivalent without the travel
    "s": ("s", 1.0), "ms": ("s", 1e-3),
    "m": ("m", 1.0), "cm": ("m", 1e-2), "mm": ("m", 1e-3), "in": ("m", 0.0254),
    "ft": ("m", 0.3048),
    "m/s": ("m/s", 1.0), "mm/s": ("m/s", 1e-3),
    "m/s^2": ("m/s^2", 1.0), "m/s2": ("m/s^2", 1.0), "g": ("m/s^2", G0),
    "mm/s^2": ("m/s^2", 1e-3), "ft/s^2": ("m/s^2", 0.3048),
    "rad": ("rad", 1.0), "deg": ("rad", math.pi / 180.0), "mrad": ("rad", 1e-3),
    "rad/s": ("rad/s", 1.0), "deg/s": ("rad/s", math.pi / 180.0),
    "rad/s^2": ("rad/s^2", 1.0), "deg/s^2": ("rad/s^2", math.pi / 180.0),
    "N": ("N", 1.0), "kN": ("N", 1e3), "lbf": ("N", 4.4482216152605),
    "Nm": ("N m", 1.0), "N.m": ("N m", 1.0),
})
"""Units accepted in files (spaces removed), with their SI unit and conversion factor."""


def _unit_key(unit: str) -> str:
    return str(unit).strip().replace(" ", "").replace("**", "^")


def to_si(values, unit: str, *, where: str = "") -> tuple[np.ndarray, str]:
    """Convert ``values`` in ``unit`` to SI; return ``(values_si, si_unit)``.

    Raises
    ------
    UnitError
        For a unit not in :data:`UNITS` (``where`` names the file and column).

    Examples
    --------
    >>> values, unit = to_si([1.0, 0.5], "g")
    >>> values.tolist(), unit
    ([9.80665, 4.903325], 'm/s^2')
    """
    key = _unit_key(unit)
    if key not in UNITS:
        loc = f"{where}: " if where else ""
        raise UnitError(f"{loc}unknown unit {unit!r}; known units: "
                        f"{', '.join(repr(u) for u in UNITS if u)}")
    si, factor = UNITS[key]
    with np.errstate(over="ignore"):
        out = np.asarray(values, dtype=float) * factor
    if not np.all(np.isfinite(out)):
        loc = f"{where}: " if where else ""
        raise NonFiniteError(f"{loc}values in {unit!r} are not finite (or overflow) in SI "
                             f"({si or 'no unit'})")
    return out, si


@dataclass(frozen=True, eq=False)
class TimeSeries:
    """One run of uniformly sampled channels, in SI units.

    Parameters
    ----------
    fs_hz : float
        Sampling rate (Hz), > 0.
    channels : sequence of str
        Unique channel names.
    data : array_like, shape (n_samples, n_channels)
        Samples in SI units (see :func:`to_si`).
    units : sequence of str
        SI unit of each channel.
    source_units : sequence of str, optional
        Unit each channel had in its file (default: ``units``).
    t0_s : float
        Time of the first sample (s).
    source : str
        File the run came from ("" when built in memory).
    run : str
        Run label (e.g. ``"run1"``).
    metadata : mapping
        Free-form provenance (comments of a CSV file, HDF5 attributes).

    Examples
    --------
    >>> import numpy as np
    >>> ts = TimeSeries(100.0, ["a", "b"], np.zeros((5, 2)), ["m/s^2", "rad"])
    >>> ts.n_samples, ts.duration_s, ts["b"].shape
    (5, 0.05, (5,))
    """

    fs_hz: float
    channels: tuple[str, ...]
    data: np.ndarray
    units: tuple[str, ...]
    source_units: tuple[str, ...] | None = None
    t0_s: float = 0.0
    source: str = ""
    run: str = "run1"
    metadata: Mapping = field(default_factory=dict)

    def __post_init__(self):
        where = f"time series {self.run!r}" + (f" of {self.source!r}" if self.source else "")
        fs = float(self.fs_hz)
        if not math.isfinite(fs) or fs <= 0:
            raise ValidationError(f"{where}: fs_hz must be positive and finite, found {self.fs_hz!r}")
        channels = tuple(self.channels)
        if len(set(channels)) != len(channels):
            dup = sorted({c for c in channels if channels.count(c) > 1})
            raise DuplicateNameError(f"{where}: duplicate channel names {dup}")
        data = np.array(self.data, dtype=float)
        if data.ndim == 1 and len(channels) == 1:
            data = data[:, None]
        if data.ndim != 2 or data.shape[1] != len(channels):
            raise DimensionError(f"{where}: data has shape {data.shape} but should be "
                                 f"(n_samples, {len(channels)})")
        bad = ~np.isfinite(data)
        if bad.any():
            i, j = (int(v) for v in np.argwhere(bad)[0])
            raise NonFiniteError(f"{where}: channel {channels[j]!r} has {int(bad[:, j].sum())} "
                                 f"non-finite samples, the first at sample {i}")
        units = tuple(self.units)
        src = tuple(self.source_units) if self.source_units is not None else units
        if len(units) != len(channels) or len(src) != len(channels):
            raise DimensionError(f"{where}: {len(channels)} channels but {len(units)} units")
        data.setflags(write=False)
        object.__setattr__(self, "fs_hz", fs)
        object.__setattr__(self, "channels", channels)
        object.__setattr__(self, "data", data)
        object.__setattr__(self, "units", units)
        object.__setattr__(self, "source_units", src)
        object.__setattr__(self, "t0_s", float(self.t0_s))
        object.__setattr__(self, "metadata", types.MappingProxyType(dict(self.metadata)))

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return self.data.shape[0]

    @property
    def duration_s(self) -> float:
        """``n_samples / fs_hz`` (s)."""
        return self.n_samples / self.fs_hz

    @property
    def time_s(self) -> np.ndarray:
        """Sample times (s), shape (n_samples,)."""
        return self.t0_s + np.arange(self.n_samples) / self.fs_hz

    def index(self, name: str) -> int:
        """Column of channel ``name``.

        Raises
        ------
        NameLookupError
            For an unknown channel (closest names suggested).
        """
        if name not in self.channels:
            where = f"run {self.run!r}" + (f" of {self.source!r}" if self.source else "")
            raise unknown_name("channel", name, self.channels, where=where)
        return self.channels.index(name)

    def __getitem__(self, name: str) -> np.ndarray:
        """Samples of one channel (SI), shape (n_samples,)."""
        return self.data[:, self.index(name)]

    def unit(self, name: str) -> str:
        """SI unit of channel ``name``."""
        return self.units[self.index(name)]


_HEADER = re.compile(r"^\s*([^\[\]]+?)\s*(?:\[([^\[\]]*)\])?\s*$")


def _parse_header(cells: list[str], where: str) -> tuple[list[str], list[str]]:
    names, units = [], []
    for k, cell in enumerate(cells):
        m = _HEADER.match(cell)
        if not m:
            raise FileFormatError(f"{where}: header column {k + 1} {cell!r} is not "
                                  f"'name [unit]'")
        names.append(m.group(1))
        units.append((m.group(2) or "").strip())
    return names, units


def _cells(line: str, where: str) -> list[str]:
    try:
        return next(csv.reader([line]), [])
    except csv.Error as exc:
        raise FileFormatError(f"{where}: not a CSV record ({exc})") from None


def uniform_sampling(t: np.ndarray, where: str) -> tuple[float, float]:
    """(fs_hz, t0_s) of a time column; text rounding up to 1e-3 of a step is accepted."""
    if t.size < 2:
        raise FileFormatError(f"{where}: at least 2 samples are needed, found {t.size}")
    # least-squares slope of t against the sample index: robust to rounding in text
    k = np.arange(t.size) - 0.5 * (t.size - 1)
    with np.errstate(over="ignore", invalid="ignore"):  # times near 1e308: checked below
        dt = np.diff(t)
        step = float(np.dot(k, t - t.mean()) / np.dot(k, k))
    if not np.isfinite(step) or not np.all(np.isfinite(dt)):
        raise FileFormatError(f"{where}: the time column overflows (values up to "
                              f"{np.abs(t).max():.3g} s)")
    if not step > 0 or np.any(dt <= 0):
        k = int(np.argmax(dt <= 0)) if np.any(dt <= 0) else 0
        raise FileFormatError(f"{where}: time must increase strictly, found {t[k]} then "
                              f"{t[k + 1]} at samples {k}, {k + 1}")
    dev = np.abs(dt - step)
    if dev.max() > 1e-3 * step:
        k = int(np.argmax(dev))
        raise FileFormatError(f"{where}: time is not uniformly sampled: step {dt[k]:.6g} s at "
                              f"sample {k}, mean step {step:.6g} s (resample first)")
    return 1.0 / step, float(t[0])


def _read_csv(path, run: str | None = None) -> TimeSeries:
    """Read one run from a CSV file in the layout of the module docstring.

    Parameters
    ----------
    path : str or path
        The file.
    run : str, optional
        Run label (default: the file's stem).

    Raises
    ------
    FileFormatError
        Missing header or time column, a non-numeric cell (line and column
        named), ragged rows, non-uniform time.
    UnitError
        An unknown unit (column named).
    DuplicateNameError
        A repeated column name.
    """
    path = Path(path)
    where = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise FileFormatError(f"{where}: cannot read: {exc}") from None
    lines = text.splitlines()
    comments, body_start, header = [], None, None
    for i, line in enumerate(lines):
        if line.lstrip().startswith("#") or not line.strip():
            if header is None and line.lstrip().startswith("#"):
                comment = line.lstrip()[1:].strip()
                if not (i == 0 and comment == _CSV_TAG):
                    comments.append(comment)
            continue
        header, body_start = line, i + 1
        break
    if header is None:
        raise FileFormatError(f"{where}: no header line ('time [s],name [unit],...') found")
    names, units = _parse_header(_cells(header, f"{where}, line {body_start}"),
                                 f"{where}, line {body_start}")
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise DuplicateNameError(f"{where}: duplicate column names {dup}")
    if names[0].lower() not in ("time", "t"):
        raise FileFormatError(f"{where}: the first column must be the time ('time [s]'), "
                              f"found {names[0]!r}")
    if len(names) < 2:
        raise FileFormatError(f"{where}: no data columns after the time column")
    rows = []
    body = [(n, ln) for n, ln in enumerate(lines[body_start:], start=body_start + 1)
            if ln.strip() and not ln.lstrip().startswith("#")]
    for lineno, ln in body:
        # one record per line: a quote cannot open a field that spans lines here
        cells = _cells(ln, f"{where}, line {lineno}")
        if len(cells) != len(names):
            raise FileFormatError(f"{where}, line {lineno}: {len(cells)} values but the header "
                                  f"has {len(names)} columns")
        row = []
        for k, c in enumerate(cells):
            try:
                row.append(float(c))
            except ValueError:
                raise FileFormatError(f"{where}, line {lineno}, column {names[k]!r}: "
                                      f"{c.strip()!r} is not a number") from None
        rows.append(row)
    arr = np.array(rows, dtype=float).reshape(-1, len(names))
    bad = ~np.isfinite(arr)
    if bad.any():
        i, k = (int(v) for v in np.argwhere(bad)[0])
        raise NonFiniteError(f"{where}: column {names[k]!r} has a non-finite value at data "
                             f"row {i + 1}")
    t, tu = to_si(arr[:, 0], units[0], where=f"{where}, column {names[0]!r}")
    if tu != "s":
        raise UnitError(f"{where}: time column {names[0]!r} must be in s or ms, found "
                        f"{units[0]!r}")
    fs, t0 = uniform_sampling(t, where)
    data, si = [], []
    for k in range(1, len(names)):
        v, u = to_si(arr[:, k], units[k], where=f"{where}, column {names[k]!r}")
        data.append(v)
        si.append(u)
    return TimeSeries(fs, names[1:], np.stack(data, axis=1), si, source_units=units[1:],
                      t0_s=t0, source=where, run=run or path.stem,
                      metadata={"comments": comments} if comments else {})


def _read_hdf5(path) -> list[TimeSeries]:
    """Read every run of an HDF5 file in the layout of the module docstring.

    Raises
    ------
    FileFormatError
        Not an HDF5 file, wrong ``format`` attribute, a run without sampling
        information, channels of unequal length.
    UnitError
        An unknown unit (run and channel named).
    """
    import h5py

    from .h5safe import read_h5

    path = Path(path)
    where = str(path)
    with read_h5(path, FORMAT, "time-series", version=FORMAT_VERSION,
                 keep=(UnitError, ValidationError)) as f:
        runs = [k for k in f if isinstance(f[k], h5py.Group)]
        if not runs:
            raise FileFormatError(f"{where}: no run groups found")
        return [_read_run(f[k], k, where) for k in runs]


def _read_run(g, label: str, where: str) -> TimeSeries:
    import h5py

    loc = f"{where}, run {label!r}"
    names = [k for k in g if isinstance(g[k], h5py.Dataset) and k != "time"]
    if not names:
        raise FileFormatError(f"{loc}: no channel datasets")
    cols, si, src = [], [], []
    for k in names:
        v = g[k][()]
        if not isinstance(v, np.ndarray) or v.dtype.kind not in "iuf":
            raise FileFormatError(f"{loc}: channel {k!r} holds {getattr(v, 'dtype', type(v))} "
                                  f"data; expected real numbers")
        v = v.astype(float)
        if v.ndim != 1:
            raise FileFormatError(f"{loc}: channel {k!r} has shape {v.shape}, expected 1-D")
        unit = g[k].attrs.get("unit", "")
        unit = unit.decode() if isinstance(unit, bytes) else str(unit)
        vs, u = to_si(v, unit, where=f"{loc}, channel {k!r}")
        cols.append(vs)
        si.append(u)
        src.append(unit)
    n = {c.size for c in cols}
    if len(n) != 1:
        sizes = {k: c.size for k, c in zip(names, cols, strict=True)}
        raise FileFormatError(f"{loc}: channels have different lengths {sizes}")
    if "fs_hz" in g.attrs:
        fs, t0 = _number_attr(g, "fs_hz", None, loc), _number_attr(g, "t0_s", 0.0, loc)
    elif "time" in g:
        unit = g["time"].attrs.get("unit", "s")
        unit = unit.decode() if isinstance(unit, bytes) else str(unit)
        raw = g["time"][()]
        if not isinstance(raw, np.ndarray) or raw.dtype.kind not in "iuf" or raw.ndim != 1:
            raise FileFormatError(f"{loc}: dataset 'time' must be a 1-D array of real numbers")
        t, tu = to_si(raw, unit, where=f"{loc}, dataset 'time'")
        if tu != "s":
            raise UnitError(f"{loc}: dataset 'time' must be in s, found {unit!r}")
        fs, t0 = uniform_sampling(np.asarray(t, dtype=float), loc)
    else:
        raise FileFormatError(f"{loc}: give the sampling as attribute 'fs_hz' or dataset 'time'")
    meta = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in g.attrs.items()
            if k not in ("fs_hz", "t0_s")}
    meta = {k: (v.item() if isinstance(v, np.generic) else v) for k, v in meta.items()}
    return TimeSeries(fs, names, np.stack(cols, axis=1), si, source_units=src, t0_s=t0,
                      source=where, run=label, metadata=meta)


def _number_attr(g, key: str, default, loc: str) -> float:
    value = g.attrs.get(key, default)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)) \
            or np.iscomplexobj(value) or not math.isfinite(float(value)):
        raise FileFormatError(f"{loc}: attribute {key!r} must be a finite number, found {value!r}")
    return float(value)


def load_timeseries(path, *, run: str | None = None) -> list[TimeSeries]:
    """Read the runs of a ``.csv``/``.txt`` (one run) or ``.h5``/``.hdf5`` file.

    Parameters
    ----------
    path : path-like
        The file, in a layout of the module docstring.
    run : str, optional
        CSV: the label of its run (default: the file's stem). HDF5: read only this
        run (default: every run).

    Returns
    -------
    list of TimeSeries
        In SI units, the file's units kept in :attr:`TimeSeries.source_units`.

    Raises
    ------
    FileFormatError
        Another suffix; a missing header or time column, a non-numeric cell (line
        and column named), ragged rows, non-uniform time; an HDF5 file of another
        format, a run without sampling information, channels of unequal length.
    UnitError
        An unknown unit (file, run and channel named).
    NameLookupError
        No run ``run`` in the HDF5 file.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> ts = TimeSeries(100.0, ["seat_az"], np.arange(4.0), ["m/s^2"], run="r1")
    >>> p = save_timeseries(ts, pathlib.Path(tempfile.mkdtemp()) / "r1.csv")
    >>> back, = load_timeseries(p)
    >>> back["seat_az"].tolist(), round(back.fs_hz, 9), back.run
    ([0.0, 1.0, 2.0, 3.0], 100.0, 'r1')
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".csv", ".txt"):
        return [_read_csv(path, run)]
    if suffix in (".h5", ".hdf5"):
        runs = _read_hdf5(path)
        if run is None:
            return runs
        labels = [r.run for r in runs]
        if run not in labels:
            raise unknown_name("run", run, labels, where=f"time-series file {str(path)!r}")
        return [runs[labels.index(run)]]
    raise FileFormatError(f"{path}: unknown time-series file type {suffix!r} "
                          f"(expected .csv, .txt, .h5 or .hdf5)")


def _from_si(ts: TimeSeries, k: int, units: str) -> tuple[np.ndarray, str]:
    if units == "si":
        return ts.data[:, k], ts.units[k]
    unit = ts.source_units[k]
    if unit == ts.units[k]:
        return ts.data[:, k], unit
    one, _ = to_si(1.0, unit, where=f"run {ts.run!r}, channel {ts.channels[k]!r}")
    return ts.data[:, k] / float(one), unit


def save_timeseries(runs: TimeSeries | Sequence[TimeSeries], path, *, units: str = "si",
                    force: bool = False) -> Path:
    """Write runs to ``path`` (atomically): ``.csv`` (one run) or ``.h5``/``.hdf5``.

    Parameters
    ----------
    runs : TimeSeries or sequence of TimeSeries
        Distinct run labels (one HDF5 group per run).
    path : path-like
        An existing file is replaced only if MASST-py wrote it, or with ``force=True``.
    units : {"si", "source"}
        Values in SI or in the units the runs were read in.

    Samples are written with 17 significant digits, so reading back is exact.

    Raises
    ------
    ValidationError
        Several runs for a CSV file, another suffix, or ``units`` unknown.
    DuplicateNameError
        Two runs with the same label.
    OutputExistsError
        ``path`` is a file MASST-py did not write.
    """
    if isinstance(runs, TimeSeries):
        runs = [runs]
    runs = list(runs)
    path = Path(path)
    labels = [r.run for r in runs]
    if len(set(labels)) != len(labels):
        raise DuplicateNameError(f"save_timeseries {str(path)!r}: duplicate run labels {labels}")
    if units not in ("si", "source"):
        raise ValidationError(f"save_timeseries: units must be 'si' or 'source', found {units!r}")
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".h5", ".hdf5"):
        raise ValidationError(f"time-series file {str(path)!r}: use a .csv, .h5 or .hdf5 name")
    if suffix == ".csv" and len(runs) != 1:
        raise ValidationError(f"time-series file {str(path)!r}: a CSV file holds one run, "
                              f"found {len(runs)}; use .h5")
    check_output_file(path, force=force, what="time-series")
    if suffix == ".csv":
        ts = runs[0]
        cols, header = [ts.time_s], ["time [s]"]
        for k, name in enumerate(ts.channels):
            v, u = _from_si(ts, k, units)
            cols.append(v)
            header.append(f"{name} [{u}]" if u else name)
        write_csv_rows(path, [_CSV_TAG, *ts.metadata.get("comments", ())], header,
                   np.stack(cols, axis=1))
        return path
    from .h5safe import write_h5

    with write_h5(path, suffix=path.suffix) as f:
        tag_file(f)
        for r in runs:
            g = f.create_group(r.run)
            g.attrs["fs_hz"] = r.fs_hz
            g.attrs["t0_s"] = r.t0_s
            for k, name in enumerate(r.channels):
                write_channel(g, name, *_from_si(r, k, units))
    return path


def tag_file(f) -> None:
    """Mark an open HDF5 file as the ``masst-timeseries`` layout (root attributes)."""
    f.attrs["format"] = FORMAT
    f.attrs["format_version"] = FORMAT_VERSION


def write_channel(group, name: str, values, unit: str) -> None:
    """One channel: a 1-D dataset ``name`` with its ``unit`` attribute."""
    group.create_dataset(name, data=values).attrs["unit"] = unit


def write_csv_rows(path: Path, comments, header, rows: np.ndarray) -> None:
    """``# comment`` lines, the header, then ``rows`` at 17 significant digits (atomically)."""
    with atomic_path(path, suffix=".csv") as tmp, open(tmp, "w", encoding="utf-8",
                                                        newline="") as fh:
        for c in comments:
            fh.write(f"# {c}\n")
        fh.write(",".join(header) + "\n")
        np.savetxt(fh, rows, delimiter=",", fmt="%.17g")
