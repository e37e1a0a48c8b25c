"""Rotor matrices from a comprehensive rotorcraft code (HDF5, MAT or CSV).

Layout (the same content in every format, SI units)
---------------------------------------------------
``M, C, K`` : (n, n)
    Rotor in multiblade coordinates *and* the hub coordinates, in the order
    of ``coords``; the off-diagonal blocks between the two are the hub
    coupling (rotor loads per hub motion and hub loads per rotor motion).
``B`` : (n, n_c), optional
    Generalized forces per control (per rad).
``coords`` : n strings
    Coordinate names. Hub coordinates are named ``<node>.<c>``, c in
    ``x y z rx ry rz`` (m, rad), and listed in ``hub_dofs``.
``hub_dofs`` : strings
    The coordinates that are physical DOFs of the hub node (the assembler
    connects them to the airframe).
``controls`` : n_c strings, optional
    Default ``theta_0, theta_1c, theta_1s`` for three controls.
``omega`` (rad/s), ``n_blades`` : scalars, and optionally ``source`` (text).

Files: **HDF5** (``.h5``/``.hdf5``) datasets with these names (strings as
UTF-8), scalars as root attributes, attribute ``format =
"masst-rotor-matrices"``; **MAT** (``.mat``) variables with these names
(strings as cell arrays or char rows); **CSV**: a folder holding ``M.csv``,
``C.csv``, ``K.csv`` and optionally ``B.csv`` (plain comma-separated numbers,
no header) and ``rotor.json`` with ``coords``, ``hub_dofs``, ``controls``,
``omega``, ``n_blades``, ``source``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..core.structure import Structure
from ..errors import DimensionError, FileFormatError, ValidationError, unknown_name
from .atomic import atomic_path
from .outputs import check_output_file, owned_folder

__all__ = ["read_rotor_matrices", "write_rotor_matrices", "ROTOR_FORMAT"]

ROTOR_FORMAT = "masst-rotor-matrices"
_DEFAULT_CONTROLS = ("theta_0", "theta_1c", "theta_1s")


def _kind(path: Path, fmt: str | None) -> str:
    if fmt is not None:
        if fmt not in ("hdf5", "mat", "csv"):
            raise ValidationError(f"rotor matrices: format must be 'hdf5', 'mat' or 'csv', "
                                  f"found {fmt!r}")
        return fmt
    suffix = path.suffix.lower()
    if suffix in (".h5", ".hdf5"):
        return "hdf5"
    if suffix == ".mat":
        return "mat"
    if suffix == "" or path.is_dir():
        return "csv"
    raise ValidationError(f"rotor matrices: cannot tell the format of {str(path)!r} (use "
                          f".h5/.hdf5, .mat, a folder of CSV files, or format=...)")


def _strings(value) -> list[str]:
    """Strings from HDF5 bytes, MATLAB cell/char arrays or JSON lists."""
    arr = np.asarray(value, dtype=object)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    out = []
    for item in arr.ravel():
        if isinstance(item, np.ndarray):  # MATLAB cell element
            item = item.ravel()[0] if item.size else ""
        if isinstance(item, bytes):
            item = item.decode()
        out.append(str(item).strip())
    return out


def _read_hdf5(path: Path) -> dict:
    import h5py

    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise FileFormatError(f"{str(path)!r} is not a readable HDF5 file: {exc}") from None
    with f:
        fmt = f.attrs.get("format", b"")
        fmt = fmt.decode() if isinstance(fmt, bytes) else str(fmt)
        if fmt != ROTOR_FORMAT:
            raise FileFormatError(f"{str(path)!r} has format attribute {fmt!r}, expected "
                                  f"{ROTOR_FORMAT!r}")
        d = {k: f[k][()] for k in ("M", "C", "K", "B", "coords", "hub_dofs", "controls")
             if k in f}
        for k in ("omega", "n_blades", "source"):
            if k in f.attrs:
                v = f.attrs[k]
                d[k] = v.decode() if isinstance(v, bytes) else v
    return d


def _read_mat(path: Path) -> dict:
    import scipy.io

    try:
        raw = scipy.io.loadmat(path)
    except (ValueError, OSError, TypeError) as exc:
        raise FileFormatError(f"{str(path)!r} is not a readable MAT file: {exc}") from None
    d = {k: v for k, v in raw.items() if not k.startswith("__")}
    for k in ("omega", "n_blades"):
        if k in d:
            d[k] = float(np.asarray(d[k]).ravel()[0])
    if "source" in d:
        # MATLAB stores an empty text as an empty array
        d["source"] = (_strings(d["source"]) or [""])[0]
    for k in ("coords", "hub_dofs", "controls"):
        if k in d and np.asarray(d[k]).dtype.kind in "U":  # char matrix: one name per row
            d[k] = [str(r).strip() for r in np.atleast_1d(d[k])]
    return d


def _read_csv(path: Path) -> dict:
    if not path.is_dir():
        raise FileNotFoundError(f"rotor matrices: CSV folder {str(path)!r} does not exist")
    meta_file = path / "rotor.json"
    if not meta_file.exists():
        raise FileFormatError(f"{str(path)!r}: missing rotor.json (coords, hub_dofs, ...)")
    try:
        d = json.loads(meta_file.read_text())
    except json.JSONDecodeError as exc:
        raise FileFormatError(f"{str(meta_file)!r} is not valid JSON: {exc}") from None
    for k in ("M", "C", "K", "B"):
        f = path / f"{k}.csv"
        if f.exists():
            try:
                d[k] = np.loadtxt(f, delimiter=",", ndmin=2)
            except ValueError as exc:
                raise FileFormatError(f"{str(f)!r} is not a numeric CSV matrix: {exc}") from None
    return d


def read_rotor_matrices(path: str | os.PathLike, *, format: str | None = None,
                        name: str = "rotor") -> Structure:
    """Read rotor matrices (module layout) into a :class:`Structure`.

    Parameters
    ----------
    path : path-like
        ``.h5``/``.hdf5`` file, ``.mat`` file, or a folder of CSV files.
    format : {"hdf5", "mat", "csv"}, optional
        Override the format guessed from ``path``.
    name : str
        Component name.

    Returns
    -------
    Structure
        Coordinates ``coords``; DOFs ``hub_dofs`` (identity rows of ``Phi``);
        extra inputs ``controls`` (rad); ``symmetric`` only when ``C`` and ``K``
        are; ``metadata`` keeps ``omega_rad_s``, ``n_blades``, ``source`` and
        the file.

    Raises
    ------
    FileNotFoundError
        No such file or folder.
    FileFormatError
        Unreadable file, wrong format tag, or a required entry missing (named).
    DimensionError
        Matrix sizes that disagree with ``coords``.
    NameLookupError
        A hub DOF that is not among the coordinates.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from masst.parts.rotor import articulated_rotor, Blade
    >>> from masst.io.rotor_matrices import write_rotor_matrices, read_rotor_matrices
    >>> r = articulated_rotor(Blade.uniform(40.0, 6.0, 0.3), n_blades=4, omega=30.0, lock=8.0)
    >>> p = write_rotor_matrices(r, pathlib.Path(tempfile.mkdtemp()) / "rotor.h5",
    ...                          omega=30.0, n_blades=4)
    >>> back = read_rotor_matrices(p)
    >>> back.dofs == r.dofs and bool((back.K == r.K).all())
    True
    """
    path = Path(path)
    kind = _kind(path, format)
    if kind != "csv" and not path.exists():
        raise FileNotFoundError(f"no such file: {str(path)!r}")
    d = {"hdf5": _read_hdf5, "mat": _read_mat, "csv": _read_csv}[kind](path)
    where = f"rotor matrices {str(path)!r}"
    for k in ("M", "C", "K", "coords", "hub_dofs"):
        if k not in d:
            raise FileFormatError(f"{where}: required entry {k!r} is missing")
    coords = _strings(d["coords"])
    n = len(coords)
    mats = {}
    for k in ("M", "C", "K"):
        X = np.asarray(d[k], dtype=float)
        if X.shape != (n, n):
            raise DimensionError(f"{where}: {k} has shape {X.shape} but the {n} coords need "
                                 f"({n}, {n})")
        mats[k] = X
    B = np.asarray(d["B"], dtype=float).reshape(n, -1) if "B" in d else np.zeros((n, 0))
    if "B" in d and np.asarray(d["B"]).shape[0] != n:
        raise DimensionError(f"{where}: B has {np.asarray(d['B']).shape[0]} rows, expected {n}")
    if "controls" in d:
        controls = _strings(d["controls"])
    elif B.shape[1] == 3:
        controls = list(_DEFAULT_CONTROLS)
    else:
        controls = [f"u{i}" for i in range(B.shape[1])]
    if len(controls) != B.shape[1]:
        raise DimensionError(f"{where}: {len(controls)} controls named but B has "
                             f"{B.shape[1]} columns")
    hub = _strings(d["hub_dofs"])
    for h in hub:
        if h not in coords:
            raise unknown_name("hub DOF", h, coords, where=where)
    Phi = np.zeros((len(hub), n))
    Phi[np.arange(len(hub)), [coords.index(h) for h in hub]] = 1.0
    M, C, K = mats["M"], mats["C"], mats["K"]
    sym = all(np.abs(X - X.T).max(initial=0.0) <= 1e-10 * max(np.abs(X).max(initial=0.0), 1e-300)
              for X in (C, K))
    meta = {"source": str(d.get("source", "")), "file": str(path), "file_format": kind}
    if "omega" in d:
        meta["omega_rad_s"] = float(np.asarray(d["omega"]).ravel()[0])
    if "n_blades" in d:
        meta["n_blades"] = int(np.asarray(d["n_blades"]).ravel()[0])
    return Structure(M, C, K, dofs=hub, Phi=Phi, coords=coords, Bf=B, inputs=controls,
                     input_units=["rad"] * len(controls), symmetric=sym, name=name,
                     metadata=meta)


def write_rotor_matrices(rotor: Structure, path: str | os.PathLike, *, format: str | None = None,
                         omega: float | None = None, n_blades: int | None = None,
                         source: str = "", force: bool = False) -> Path:
    """Write a rotor :class:`Structure` in the module layout (atomic per file).

    The hub DOFs must be lumped coordinates (identity rows of ``Phi``), as in
    the rotor builders. ``omega`` and ``n_blades`` default to the rotor's
    metadata. A CSV target folder is created when missing.

    An existing file is replaced only if MASST-py wrote it, or with ``force=True``
    (the HDF5 file carries its ``format`` attribute, the MAT file a MASST-py header
    text). A CSV folder follows the rule of every MASST-py folder output
    (:mod:`masst.io.outputs`): written whole, with a manifest; a non-empty folder that
    holds no previous export is refused without ``force``, and no other file of the
    folder is touched.

    Returns
    -------
    pathlib.Path
        The file or folder written.

    Raises
    ------
    OutputExistsError
        A target file, or a non-empty CSV folder, that MASST-py did not write (without
        ``force``).
    """
    if not isinstance(rotor, Structure):
        raise ValidationError(f"write_rotor_matrices: expected a Structure, found "
                              f"{type(rotor).__name__}")
    path = Path(path)
    kind = _kind(path, format)
    coords = list(rotor.coords)
    for i, dof in enumerate(rotor.dofs):
        nz = np.flatnonzero(rotor.Phi[i])
        if nz.size != 1 or rotor.Phi[i, nz[0]] != 1.0 or coords[nz[0]] != dof:
            raise ValidationError(f"write_rotor_matrices: DOF {dof!r} of {rotor.name!r} must be "
                                  f"a coordinate of the same name (identity row of Phi)")
    omega = rotor.metadata.get("omega_rad_s", np.nan) if omega is None else omega
    n_blades = rotor.metadata.get("n_blades", 0) if n_blades is None else n_blades
    arrays = {"M": rotor.M, "C": rotor.C, "K": rotor.K}
    names = {"coords": coords, "hub_dofs": list(rotor.dofs)}
    if rotor.Bf.shape[1]:  # no controls: no B, no names
        arrays["B"] = rotor.Bf
        names["controls"] = list(rotor.inputs)
    from .._version import __version__

    if kind in ("hdf5", "mat"):
        check_output_file(path, force=force, what="rotor matrices")
    if kind == "hdf5":
        import h5py

        with atomic_path(path, ".h5") as tmp, h5py.File(tmp, "w") as f:
            f.attrs["format"] = ROTOR_FORMAT
            f.attrs["format_version"] = 1
            f.attrs["omega"] = float(omega)
            f.attrs["n_blades"] = int(n_blades)
            f.attrs["source"] = source
            for k, v in arrays.items():
                f.create_dataset(k, data=v)
            for k, v in names.items():
                f.create_dataset(k, data=np.array(v, dtype=h5py.string_dtype()))
    elif kind == "mat":
        import scipy.io

        data = dict(arrays)
        data.update({k: np.array(v, dtype=object) for k, v in names.items()})
        data.update(omega=float(omega), n_blades=int(n_blades), source=source)
        with atomic_path(path, ".mat") as tmp:
            scipy.io.savemat(tmp, data, oned_as="column")
            with open(tmp, "r+b") as fh:
                # the 116-byte descriptive text of the header marks the file as ours
                # (and replaces scipy's creation time: the same rotor, the same file)
                fh.write(f"MATLAB 5.0 MAT-file, written by MASST-py {__version__}"
                         .encode("ascii").ljust(116))
    else:
        path.parent.mkdir(parents=True, exist_ok=True)
        # the folder rule of every MASST-py folder output (masst.io.outputs): written
        # whole, with a manifest; only a previous export's own files are replaced
        with owned_folder(path, "rotor-matrices", force=force, what="rotor matrices") as tmp:
            for k, v in arrays.items():
                np.savetxt(tmp / f"{k}.csv", v.reshape(v.shape[0], -1), delimiter=",",
                           fmt="%.17g", header=f"MASST-py {__version__} rotor matrix {k}",
                           comments="# ")
            meta = dict(names, omega=float(omega), n_blades=int(n_blades), source=source,
                        units="SI (kg, m, s, N, rad)")
            (tmp / "rotor.json").write_text(json.dumps(meta, indent=1, allow_nan=True))
    return path

