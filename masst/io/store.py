"""HDF5 storage of :class:`System` and :class:`Structure`, and MATLAB export.

Layout (format ``masst-system`` / ``masst-structure``, version 1), all at the
file root:

- attributes ``format``, ``format_version``, ``name``, ``metadata`` (JSON text),
  ``masst_version``;
- System: datasets ``A B C D`` (float64) and string datasets ``inputs outputs
  states input_units output_units``;
- Structure: datasets ``M C K Phi Bf`` and ``dofs coords inputs input_units``,
  ``node_names`` and ``node_xyz`` (m), attribute ``symmetric``.

Every write goes to a temporary file in the destination folder which is flushed
to disk and renamed over the target only once complete (:func:`atomic_path`), so
an interrupted or failed write never leaves a partial file and keeps any previous
file intact. HDF5 files are sealed (a SHA-256 in their user block) and checked
before they are parsed (:mod:`masst.io.h5safe`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..core.structure import Structure
from ..core.system import System
from ..errors import FileFormatError, ValidationError
from .atomic import atomic_path, default_mode  # noqa: F401 (re-exported)

__all__ = ["save_model", "load_model", "save_mat", "model_to_group", "model_from_group",
           "atomic_path", "FORMAT_VERSION"]

FORMAT_VERSION = 1
_STR = None  # set lazily: h5py string dtype


def _h5():
    import h5py

    return h5py


def _write_strings(f, key: str, values) -> None:
    h5py = _h5()
    f.create_dataset(key, data=np.array(list(values), dtype=object),
                     dtype=h5py.string_dtype("utf-8"), shape=(len(values),))


def _read_strings(f, key: str) -> tuple[str, ...]:
    return tuple(v.decode("utf-8") if isinstance(v, bytes) else str(v) for v in f[key][()])


def save_model(model: System | Structure, path: str | os.PathLike, *,
               force: bool = False) -> Path:
    """Write a :class:`System` or :class:`Structure` to HDF5, atomically.

    The round trip through :func:`load_model` is exact (bitwise matrices, names,
    units, JSON-compatible metadata). ``masst.save`` is this function.

    Parameters
    ----------
    model : System or Structure
    path : path-like
        Destination ``.h5`` file; the folder must exist. An existing file is
        replaced only if MASST-py wrote it, or with ``force=True``.

    Returns
    -------
    pathlib.Path
        The written path.

    Raises
    ------
    ValidationError
        Metadata that cannot be written as JSON.
    OutputExistsError
        ``path`` is a file MASST-py did not write.
    OSError
        The folder is missing or not writable, the disk is full...; the
        previous file, if any, is left as it was.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from masst import System
    >>> g = System.gain(2.0, inputs=["u"], outputs=["y"], name="g")
    >>> p = save_model(g, pathlib.Path(tempfile.mkdtemp()) / "g.h5")
    >>> load_model(p) == g
    True
    """
    from .._version import __version__

    if not isinstance(model, (System, Structure)):
        raise ValidationError(f"save_model: expected a System or Structure, found "
                              f"{type(model).__name__}")
    try:
        meta_text = json.dumps(dict(model.metadata), sort_keys=True, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise ValidationError(f"save_model: metadata of {model.name!r} is not JSON-compatible: {exc}") \
            from None
    from .h5safe import write_h5
    from .outputs import check_output_file

    path = Path(path)
    check_output_file(path, force=force, what="model")
    with write_h5(path) as f:
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["masst_version"] = __version__
        model_to_group(model, f, meta_text)
    return path


def model_to_group(model: System | Structure, group, metadata_json: str | None = None) -> None:
    """Write ``model`` into an open HDF5 group (attributes ``format``, ``name``,
    ``metadata``; the matrices and names as datasets): the layout of :func:`save_model`,
    also used inside other files (a batch case's kept results)."""
    if metadata_json is None:
        metadata_json = json.dumps(dict(model.metadata), sort_keys=True, allow_nan=False)
    group.attrs["name"] = model.name
    group.attrs["metadata"] = metadata_json
    if isinstance(model, System):
        group.attrs["format"] = "masst-system"
        for key in "ABCD":
            group.create_dataset(key, data=getattr(model, key))
        for key in ("inputs", "outputs", "states", "input_units", "output_units"):
            _write_strings(group, key, getattr(model, key))
    else:
        group.attrs["format"] = "masst-structure"
        group.attrs["symmetric"] = model.symmetric
        for key in ("M", "C", "K", "Phi", "Bf"):
            group.create_dataset(key, data=getattr(model, key))
        for key in ("dofs", "coords", "inputs", "input_units"):
            _write_strings(group, key, getattr(model, key))
        _write_strings(group, "node_names", list(model.nodes))
        group.create_dataset("node_xyz", data=np.array(list(model.nodes.values()),
                                                       dtype=float).reshape(-1, 3))


def model_from_group(group, where: str = "") -> System | Structure:
    """The model :func:`model_to_group` wrote into ``group``.

    Raises
    ------
    FileFormatError
        Bad metadata, or another ``format``; h5py's and the constructors' errors
        pass (the file readers name the file, :func:`masst.io.h5safe.read_h5`).
    """
    where = where or repr(group.name)
    fmt = _attr(group, "format", where)
    name = str(_attr(group, "name", where))
    try:
        metadata = json.loads(str(_attr(group, "metadata", where)))
    except json.JSONDecodeError as exc:
        raise FileFormatError(f"{where}: metadata is not valid JSON: {exc}") from None
    if fmt == "masst-system":
        mats = {k: group[k][()] for k in "ABCD"}
        strs = {k: _read_strings(group, k) for k in ("inputs", "outputs", "states",
                                                     "input_units", "output_units")}
        return System(mats["A"], mats["B"], mats["C"], mats["D"], name=name, metadata=metadata,
                      **strs)
    if fmt != "masst-structure":
        raise FileFormatError(f"{where}: format {fmt!r}, not a MASST-py model")
    mats = {k: group[k][()] for k in ("M", "C", "K", "Phi", "Bf")}
    strs = {k: _read_strings(group, k) for k in ("dofs", "coords", "inputs", "input_units")}
    nodes = dict(zip(_read_strings(group, "node_names"), group["node_xyz"][()], strict=True))
    return Structure(mats.pop("M"), mats.pop("C"), mats.pop("K"), nodes=nodes,
                     symmetric=bool(group.attrs["symmetric"]), name=name, metadata=metadata,
                     **mats, **strs)


def load_model(path: str | os.PathLike) -> System | Structure:
    """Read a model written by :func:`save_model` (``masst.load`` is this function).

    Raises
    ------
    FileNotFoundError
        No such file.
    FileFormatError
        Not an HDF5 file, truncated, written by something else, a newer format
        version, or missing datasets; the message names the file.
    """
    from .h5safe import read_h5

    path = Path(path)
    with read_h5(path, ("masst-system", "masst-structure"), "model",
                 version=FORMAT_VERSION) as f:
        return model_from_group(f, repr(str(path)))


def _attr(f, key: str, where: str):
    if key not in f.attrs:
        raise FileFormatError(f"{where} has no {key!r} attribute: not a MASST-py file")
    value = f.attrs[key]
    return value.decode() if isinstance(value, bytes) else value


def save_mat(system: System, path: str | os.PathLike, *, force: bool = False) -> Path:
    """Export a :class:`System` to a MATLAB ``.mat`` file (v5), atomically.

    Variables ``A B C D`` and cell arrays ``InputName OutputName StateName
    InputUnit OutputUnit``, ready for ``ss(A, B, C, D, 'InputName', InputName,
    ...)`` in MATLAB. An export: MASST-py reads models back from :func:`save_model`
    files. An existing file is replaced only if MASST-py wrote it, or with ``force=True``.
    """
    import scipy.io

    from .._version import __version__

    if not isinstance(system, System):
        raise ValidationError(f"save_mat: expected a System, found {type(system).__name__}")
    from .outputs import check_output_file

    path = Path(path)
    check_output_file(path, force=force, what="MATLAB")

    def cell(values):
        arr = np.empty((len(values), 1), dtype=object)
        for i, v in enumerate(values):
            arr[i, 0] = v
        return arr

    data = {"A": np.array(system.A), "B": np.array(system.B), "C": np.array(system.C),
            "D": np.array(system.D), "InputName": cell(system.inputs),
            "OutputName": cell(system.outputs), "StateName": cell(system.states),
            "InputUnit": cell(system.input_units), "OutputUnit": cell(system.output_units),
            "Name": system.name}
    with atomic_path(path, ".mat") as tmp:
        scipy.io.savemat(tmp, data, do_compression=True)
        with open(tmp, "r+b") as fh:
            # scipy writes the creation time into the 116-byte descriptive text of the
            # header; a fixed text makes the same model give the same file
            fh.write(f"MATLAB 5.0 MAT-file, written by MASST-py {__version__}"
                     .encode("ascii").ljust(116))
    return path
