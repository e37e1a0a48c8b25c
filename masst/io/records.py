"""Typed results in an HDF5 group: frozen dataclasses written field by field, read back exactly.

One layout for every result MASST-py stores in HDF5 (GVI results, N_b/rev
summaries, harmonics, hub loads, population studies, frequency responses, and
the results a batch case file keeps for its report). The round trip is exact:
arrays keep their dtype and bits, floats go through ``repr`` (17 significant
digits), and the reader constructs the same class (its constructor checks the
values again).

Layout
------
A dataclass is a group with attributes ``type`` (the class name) and
``fields`` (JSON: the fields holding plain values). Each other field is a
member of the group named after the field:

- an array: a dataset (strings as UTF-8);
- a dataclass: a group (this layout);
- a tuple, list or dict holding arrays or dataclasses: a group with attribute
  ``sequence`` (``tuple``/``list``/``dict``) and members ``0``, ``1``, ...
  (a dict's keys, JSON, in attribute ``keys``).

Plain values in JSON keep their type: ``{"complex": [re, im]}``, ``{"tuple": [...]}``,
``{"dict": [[key, value], ...]}``; ``NaN`` and ``Infinity`` as JSON writes them.
A reader names the classes it accepts (``types``): nothing else is constructed.

Examples
--------
>>> import dataclasses, pathlib, tempfile
>>> import h5py, numpy as np
>>> @dataclasses.dataclass(frozen=True)
... class Point:
...     name: str
...     xyz: np.ndarray
...     weight: complex = 1j
>>> p = pathlib.Path(tempfile.mkdtemp()) / "p.h5"
>>> with h5py.File(p, "w") as f:
...     write_record(Point("hub", np.array([0.1, 0.2, 0.3])), f.create_group("p"))
>>> with h5py.File(p, "r") as f:
...     back = read_record(f["p"], (Point,))
>>> back.name, back.xyz.tolist(), back.weight
('hub', [0.1, 0.2, 0.3], 1j)
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from ..errors import FileFormatError, ValidationError

__all__ = ["write_record", "read_record", "save_record_file", "load_record_file"]


def _is_node(value) -> bool:
    """Whether ``value`` needs a dataset or a group (not JSON)."""
    if isinstance(value, np.ndarray) or (dataclasses.is_dataclass(value)
                                         and not isinstance(value, type)):
        return True
    if isinstance(value, (tuple, list)):
        return any(_is_node(v) for v in value)
    if isinstance(value, dict):
        return any(_is_node(v) for v in value.values())
    return False


def _plain(value, where: str):
    """JSON form of a plain value, its type kept."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, complex):
        return {"complex": [value.real, value.imag]}
    if isinstance(value, tuple):
        return {"tuple": [_plain(v, where) for v in value]}
    if isinstance(value, list):
        return [_plain(v, where) for v in value]
    if isinstance(value, dict):
        return {"dict": [[_plain(k, where), _plain(v, where)] for k, v in value.items()]}
    raise ValidationError(f"write_record: {where} holds a {type(value).__name__}, which has "
                          f"no HDF5 form (arrays, dataclasses and plain values only)")


def _unplain(value):
    if isinstance(value, list):
        return [_unplain(v) for v in value]
    if isinstance(value, dict):
        if set(value) == {"complex"}:
            re, im = value["complex"]
            return complex(re, im)
        if set(value) == {"tuple"}:
            return tuple(_unplain(v) for v in value["tuple"])
        if set(value) == {"dict"}:
            return {_unplain(k): _unplain(v) for k, v in value["dict"]}
        raise ValueError(f"unknown plain value {value!r}")
    return value


def _write_node(value, group, key: str, where: str) -> None:
    import h5py

    if isinstance(value, np.ndarray):
        if value.dtype.kind in "US" or (value.dtype == object and all(
                isinstance(v, str) for v in value.ravel())):
            data = np.array([str(v) for v in value.ravel()], dtype=object).reshape(value.shape)
            group.create_dataset(key, data=data, dtype=h5py.string_dtype("utf-8"))
            group[key].attrs["str"] = True
        elif value.dtype == object:
            raise ValidationError(f"write_record: {where} is an object array")
        else:
            group.create_dataset(key, data=value)
        return
    sub = group.create_group(key)
    if isinstance(value, (tuple, list, dict)):
        items = list(value.values()) if isinstance(value, dict) else list(value)
        sub.attrs["sequence"] = type(value).__name__
        if isinstance(value, dict):
            sub.attrs["keys"] = json.dumps([_plain(k, where) for k in value])
        for i, item in enumerate(items):
            if _is_node(item):
                _write_node(item, sub, str(i), f"{where}[{i}]")
            else:
                sub.attrs[f"plain_{i}"] = json.dumps(_plain(item, f"{where}[{i}]"))
        sub.attrs["length"] = len(items)
        return
    write_record(value, sub, where)


def write_record(obj, group, where: str = "") -> None:
    """Write the frozen dataclass ``obj`` into the empty HDF5 ``group`` (see the layout).

    Raises
    ------
    ValidationError
        ``obj`` is not a dataclass, or a field holds something without an HDF5 form.
    """
    if not dataclasses.is_dataclass(obj) or isinstance(obj, type):
        raise ValidationError(f"write_record: expected a dataclass, found {type(obj).__name__}")
    where = where or type(obj).__name__
    plain = {}
    for field in dataclasses.fields(obj):
        value = getattr(obj, field.name)
        if _is_node(value):
            _write_node(value, group, field.name, f"{where}.{field.name}")
        else:
            plain[field.name] = _plain(value, f"{where}.{field.name}")
    group.attrs["type"] = type(obj).__name__
    group.attrs["fields"] = json.dumps(plain)


def _text(value) -> str:
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


def _read_node(node, types: dict):
    import h5py

    if isinstance(node, h5py.Dataset):
        data = node[()]
        if node.attrs.get("str", False):
            flat = [_text(v) for v in np.ravel(data)]
            return np.array(flat, dtype=str).reshape(np.shape(data)) if flat else \
                np.array([], dtype=str).reshape(np.shape(data))
        if not isinstance(data, np.ndarray) or data.dtype.kind not in "biufc":
            raise ValueError(f"dataset {node.name!r} holds {getattr(data, 'dtype', type(data))}"
                             f" data, expected numbers")
        return data
    kind = node.attrs.get("sequence")
    if kind is None:
        return _read(node, types)
    kind = _text(kind)
    items = []
    for i in range(int(node.attrs["length"])):
        key = f"plain_{i}"
        items.append(_unplain(json.loads(node.attrs[key])) if key in node.attrs
                     else _read_node(node[str(i)], types))
    if kind == "tuple":
        return tuple(items)
    if kind == "list":
        return items
    if kind == "dict":
        keys = [_unplain(k) for k in json.loads(node.attrs["keys"])]
        return dict(zip(keys, items, strict=True))
    raise ValueError(f"group {node.name!r}: unknown sequence kind {kind!r}")


def _read(group, types: dict):
    name = _text(group.attrs["type"])
    if name not in types:
        raise FileFormatError(f"group {group.name!r} holds a {name!r}, expected one of "
                              f"{sorted(types)}")
    cls = types[name]
    values = {k: _unplain(v) for k, v in json.loads(group.attrs["fields"]).items()}
    for field in dataclasses.fields(cls):
        if field.name not in values and field.name in group:
            values[field.name] = _read_node(group[field.name], types)
    return cls(**values)


def read_record(group, types) -> object:
    """The dataclass written into ``group`` by :func:`write_record`.

    Parameters
    ----------
    group : h5py.Group
    types : iterable of type
        The dataclasses that may be constructed (the result and every dataclass it holds).

    Raises
    ------
    FileFormatError
        The group holds another class; KeyError, ValueError, TypeError (or a
        constructor's MasstError) on missing or mistyped members, which the file
        readers (:func:`masst.io.h5safe.read_h5`) report with the file's name.
    """
    return _read(group, {t.__name__: t for t in types})


def save_record_file(obj, path, kind: str, *, version: int = 1, force: bool = False):
    """``obj`` as a record in a sealed HDF5 file of format ``masst-<kind>``, atomically.

    The HDF5 layout of the ``save_<kind>`` functions of results (root attributes
    ``format``, ``format_version``; the record at the root). An existing file is
    replaced only if MASST-py wrote it, or with ``force=True``. Returns the path.
    """
    from pathlib import Path

    from .h5safe import write_h5
    from .outputs import check_output_file

    path = Path(path)
    check_output_file(path, force=force, what=f"{kind.replace('_', ' ')} file")
    with write_h5(path, suffix=path.suffix) as f:
        f.attrs["format"] = f"masst-{kind}"
        f.attrs["format_version"] = version
        write_record(obj, f)
    return path


def load_record_file(path, kind: str, types, *, version: int = 1):
    """The record of a :func:`save_record_file` file; ``types[0]`` is the class expected.

    Raises
    ------
    FileNotFoundError
    FileFormatError
        Not HDF5, another format or version, damaged, a CSV export, or not a
        ``types[0]``; the message names the file.
    """
    from pathlib import Path

    from .h5safe import read_h5

    path = Path(path)
    if path.suffix.lower() == ".csv":
        raise FileFormatError(f"{str(path)!r}: the CSV layout is an export; load the .h5 file")
    with read_h5(path, f"masst-{kind}", kind.replace("_", " "), version=version,
                 oldest=version) as f:
        obj = read_record(f, types)
        if not isinstance(obj, types[0]):
            raise FileFormatError(f"{str(path)!r} holds a {type(obj).__name__}, expected a "
                                  f"{types[0].__name__}")
    return obj
