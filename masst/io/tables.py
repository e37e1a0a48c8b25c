"""Tables on disk: CSV with comment header lines, flat HDF5 with a format tag.

The writers of every MASST-py CSV table (index results, the report's tables, the
batch summary) and of flat HDF5 tables; ``(obj, path)`` order of arguments, the
object first. A CSV file starts with the mark :func:`csv_mark`,
``# MASST-py <version> <kind>``, then the table's own ``#`` comment lines, the
row of column names and one row per entry; numpy and pandas read it with
``comments="#"`` / ``comment="#"``. Every writer is atomic and, like every
MASST-py writer, refuses to replace a file without a MASST-py mark unless
``force=True`` (:func:`masst.io.outputs.check_output_file`).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from .atomic import atomic_path
from .outputs import check_output_file

__all__ = ["save_table_csv", "save_records_csv", "save_table_h5", "load_table_h5", "csv_mark",
           "FORMAT_VERSION"]

FORMAT_VERSION = 1


def csv_mark(kind: str) -> str:
    """The first line of a MASST-py CSV table, without its newline.

    >>> csv_mark("gvi").split()[:2], csv_mark("gvi").split()[-1]
    (['#', 'MASST-py'], 'gvi')
    """
    from .._version import __version__

    return f"# MASST-py {__version__} {kind}"


def save_table_csv(columns: list[tuple[str, np.ndarray]], path, header=(), *, kind: str,
                   force: bool = False) -> Path:
    """``columns`` ``[(name, values)]`` to CSV, atomically: the mark of ``kind``, comment
    lines (``# ...``, one per ``header`` line), one row of column names, then one row
    per entry.

    Floats are written with ``repr`` precision (17 significant digits), so reading back
    is exact. An existing ``path`` is replaced only if MASST-py wrote it, or with
    ``force=True``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
    >>> _ = save_table_csv([("x", np.array([0.1, 2.0]))], p, ["an example"], kind="example")
    >>> np.loadtxt(p, delimiter=",", comments="#", skiprows=3).tolist()
    [0.1, 2.0]
    """
    path = Path(path)
    check_output_file(path, force=force, what=f"{kind} table")
    n = len(columns[0][1])
    with atomic_path(path, ".csv") as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        fh.write(csv_mark(kind) + "\n")
        for line in header:
            fh.write(f"# {line}\n")
        writer = csv.writer(fh)
        writer.writerow([name for name, _ in columns])
        for i in range(n):
            writer.writerow([_cell(col[i]) for _, col in columns])
    return path


def save_records_csv(records: list[dict], path, header=(), *, kind: str,
                     empty_header=("loop",), force: bool = False) -> Path:
    """One row per record (a mapping), columns from the first record's keys, atomically;
    the mark of ``kind`` and the ``header`` comment lines first.

    ``empty_header`` is the row of column names written when there is no record.
    Floats at full precision. An existing ``path`` is replaced only if MASST-py wrote
    it, or with ``force=True``.
    """
    path = Path(path)
    check_output_file(path, force=force, what=f"{kind} table")
    with atomic_path(path, ".csv") as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        fh.write(csv_mark(kind) + "\n")
        for line in header:
            fh.write(f"# {line}\n")
        writer = csv.writer(fh)
        names = list(records[0]) if records else list(empty_header)
        writer.writerow(names)
        for rec in records:
            writer.writerow([_cell(rec[k]) for k in names])
    return path


def _cell(value) -> str:
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


def save_table_h5(arrays: dict[str, np.ndarray], path, fmt: str, attrs: dict, *,
                  force: bool = False) -> Path:
    """``arrays`` as datasets (numbers, or strings as UTF-8) with the format tag and JSON-able
    ``attrs``, sealed and atomically; an existing file only if MASST-py wrote it (or
    ``force``)."""
    import h5py

    from .h5safe import write_h5

    path = Path(path)
    check_output_file(path, force=force, what=f"{fmt} file")
    with write_h5(path) as f:
        f.attrs["format"] = fmt
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["info"] = json.dumps(attrs, sort_keys=True)
        for key, arr in arrays.items():
            arr = np.asarray(arr)
            if arr.dtype.kind in "US":
                f.create_dataset(key, data=np.array(arr.tolist(), dtype=object),
                                 dtype=h5py.string_dtype("utf-8"))
            else:
                f.create_dataset(key, data=arr)
    return path


def load_table_h5(path, fmt: str) -> tuple[dict, dict[str, np.ndarray]]:
    """``(attrs, arrays)`` of a file of :func:`save_table_h5`; checks the format tag and version."""
    from ..errors import FileFormatError
    from .h5safe import read_h5

    path = Path(path)
    with read_h5(path, fmt, fmt, version=FORMAT_VERSION) as f:
        attrs = json.loads(f.attrs["info"])
        arrays = {}
        for key in f:
            data = f[key][()]
            if data.dtype.kind == "O":
                data = np.array([v.decode() if isinstance(v, bytes) else str(v) for v in data])
            elif data.dtype.kind not in "biufUS":
                raise FileFormatError(f"{str(path)!r}: dataset {key!r} holds {data.dtype} "
                                      f"data; expected real numbers or strings")
            arrays[key] = data
        if not isinstance(attrs, dict):
            raise FileFormatError(f"{str(path)!r}: attribute 'info' is not a JSON object")
    return attrs, arrays
