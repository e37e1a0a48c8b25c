"""Typed results in an HDF5 group: frozen dataclasses, read back exactly.

One layout for every result MASST-py stores in HDF5 (GVI results, N_b/rev
summaries, harmonics, hub loads, population studies, and the results a batch
case keeps for its report). The round trip is exact: arrays keep their dtype,
shape and bits, floats go through ``repr`` (17 significant digits), and the
reader constructs the same classes (their constructors check the values again).

Layout
------
A record is a group holding the dataset ``record`` (UTF-8 JSON text: the tree of
the result) and one 1-D dataset ``pool_<dtype>`` per dtype of its large arrays
(``pool_f8``, ``pool_c16``, ...), which hold those arrays one after the other.
In the JSON tree every value keeps its type:

- ``None``, booleans, integers, floats, strings: as JSON writes them (``NaN``,
  ``Infinity``);
- ``{"complex": [re, im]}``, ``{"tuple": [...]}``, lists, ``{"dict": [[key, value], ...]}``;
- a dataclass: ``{"record": class name, "fields": {name: value}}``, without its
  private fields (``_name``: caches of the computing process, read back as their
  defaults);
- an array of at most :data:`SMALL` entries, or of strings:
  ``{"array": dtype, "shape": [...], "data": [...]}`` (complex entries as ``[re, im]``);
- a larger numeric array: ``{"pool": dtype, "offset": k, "shape": [...]}``, its
  entries ``pool_<dtype>[k:k + size]`` in C order.

Few HDF5 objects per record (creating one costs about a millisecond): a
population study's dozens of margins with their closed-loop poles are one JSON
text and two datasets. A reader names the classes it accepts (``types``):
nothing else is constructed.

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

__all__ = ["write_record", "read_record", "save_record_file", "load_record_file", "SMALL"]

#: Numeric arrays of at most this many entries are written in the JSON text, larger ones
#: in the pools.
SMALL = 64


def _is_record(value) -> bool:
    return dataclasses.is_dataclass(value) and not isinstance(value, type)


def _number(x):
    return [x.real, x.imag] if isinstance(x, complex) else x


class _Encoder:
    """JSON tree of a value; the large arrays collected per dtype."""

    def __init__(self):
        self.pools: dict[str, list[np.ndarray]] = {}
        self.sizes: dict[str, int] = {}

    def encode(self, value, where: str):
        if value is None or isinstance(value, (bool, str)):
            return value
        if isinstance(value, np.generic):
            value = value.item()
        if isinstance(value, (bool, int, float, str)):
            return value
        if isinstance(value, complex):
            return {"complex": [value.real, value.imag]}
        if isinstance(value, np.ndarray):
            return self.array(value, where)
        if _is_record(value):
            # a private field is a cache of the computing process (not pickled either): it
            # is left out and comes back as its default
            return {"record": type(value).__name__,
                    "fields": {f.name: self.encode(getattr(value, f.name), f"{where}.{f.name}")
                               for f in dataclasses.fields(value) if not f.name.startswith("_")}}
        if isinstance(value, tuple):
            return {"tuple": [self.encode(v, f"{where}[{i}]") for i, v in enumerate(value)]}
        if isinstance(value, list):
            return [self.encode(v, f"{where}[{i}]") for i, v in enumerate(value)]
        if isinstance(value, dict):
            return {"dict": [[self.encode(k, where), self.encode(v, f"{where}[{k!r}]")]
                             for k, v in value.items()]}
        raise ValidationError(f"write_record: {where} holds a {type(value).__name__}, which "
                              f"has no HDF5 form (arrays, dataclasses and plain values only)")

    def array(self, value: np.ndarray, where: str):
        kind = value.dtype.kind
        if kind == "O" and all(isinstance(v, str) for v in value.ravel()):
            value, kind = value.astype(str), "U"
        if kind not in "biufcU":
            raise ValidationError(f"write_record: {where} is an array of {value.dtype}")
        if kind == "U" or value.size <= SMALL:
            return {"array": value.dtype.str, "shape": list(value.shape),
                    "data": [_number(x) for x in value.ravel().tolist()]}
        key = value.dtype.str.lstrip("<>|=")
        offset = self.sizes.get(key, 0)
        self.pools.setdefault(key, []).append(np.ascontiguousarray(value).ravel())
        self.sizes[key] = offset + value.size
        return {"pool": value.dtype.str, "offset": offset, "shape": list(value.shape)}


def write_record(obj, group, where: str = "") -> None:
    """Write the dataclass ``obj`` into the empty HDF5 ``group`` (see the layout).

    Raises
    ------
    ValidationError
        ``obj`` is not a dataclass, or holds something without an HDF5 form.
    """
    import h5py

    if not _is_record(obj):
        raise ValidationError(f"write_record: expected a dataclass, found {type(obj).__name__}")
    enc = _Encoder()
    tree = enc.encode(obj, where or type(obj).__name__)
    group.create_dataset("record", data=json.dumps(tree), dtype=h5py.string_dtype("utf-8"))
    for key, parts in enc.pools.items():
        group.create_dataset(f"pool_{key}", data=np.concatenate(parts))


class _Decoder:
    def __init__(self, group, types: dict):
        self.group, self.types = group, types
        self.pools: dict[str, np.ndarray] = {}

    def pool(self, dtype: np.dtype) -> np.ndarray:
        key = dtype.str.lstrip("<>|=")
        if key not in self.pools:
            data = self.group[f"pool_{key}"][()]
            if data.dtype != dtype or data.ndim != 1:
                raise ValueError(f"pool_{key} holds {data.dtype} {data.shape}, expected "
                                 f"1-D {dtype}")
            self.pools[key] = data
        return self.pools[key]

    def decode(self, value):
        if isinstance(value, list):
            return [self.decode(v) for v in value]
        if not isinstance(value, dict):
            return value
        keys = set(value)
        if keys == {"complex"}:
            re, im = value["complex"]
            return complex(re, im)
        if keys == {"tuple"}:
            return tuple(self.decode(v) for v in value["tuple"])
        if keys == {"dict"}:
            return {self.decode(k): self.decode(v) for k, v in value["dict"]}
        if keys == {"array", "shape", "data"}:
            data = [complex(*x) if isinstance(x, list) else x for x in value["data"]]
            return np.array(data, dtype=np.dtype(value["array"])).reshape(value["shape"])
        if keys == {"pool", "offset", "shape"}:
            dtype = np.dtype(value["pool"])
            shape = tuple(int(n) for n in value["shape"])
            size, start = int(np.prod(shape, dtype=np.int64)), int(value["offset"])
            pool = self.pool(dtype)
            if start < 0 or start + size > pool.size:
                raise ValueError(f"array at {start}..{start + size} beyond the {pool.size} "
                                 f"entries of its pool")
            return pool[start:start + size].reshape(shape).copy()
        if keys == {"record", "fields"}:
            name = value["record"]
            if name not in self.types:
                raise FileFormatError(f"group {self.group.name!r} holds a {name!r}, expected "
                                      f"one of {sorted(self.types)}")
            return self.types[name](**{k: self.decode(v) for k, v in value["fields"].items()})
        raise ValueError(f"unknown value {value!r}")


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
        The group holds a class not in ``types``; KeyError, ValueError, TypeError
        (or a constructor's MasstError) on missing or mistyped members, which the
        file readers (:func:`masst.io.h5safe.read_h5`) report with the file's name.
    """
    text = group["record"][()]
    tree = json.loads(text.decode("utf-8") if isinstance(text, bytes) else str(text))
    if not isinstance(tree, dict) or set(tree) != {"record", "fields"}:
        raise ValueError(f"group {group.name!r}: the record text is not a dataclass")
    return _Decoder(group, {t.__name__: t for t in types}).decode(tree)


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
