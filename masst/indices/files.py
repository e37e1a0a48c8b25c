"""Index results on disk: one ``save_<kind>`` / ``load_<kind>`` pair per kind.

=================  ====================  ===========================================
kind               class                 files
=================  ====================  ===========================================
gvi                ``GVIResult``         ``.h5`` (exact) / ``.csv`` (one row per frequency)
nbrev              ``NbRevSummary``      ``.h5`` / ``.csv`` (one row per quantity)
harmonics          ``HarmonicGVIResult`` ``.h5`` / ``.csv`` (one row per harmonic, ``rss``)
hub_loads          ``HubLoadSet``        ``.h5`` / ``.csv`` (one row per harmonic and component)
operating_band     ``OperatingBand``     ``.csv`` only (see :func:`save_operating_band`)
=================  ====================  ===========================================

``save_<kind>(obj, path, *, force=False)`` picks the layout from the suffix,
writes atomically (HDF5 sealed, :func:`masst.io.h5safe.write_h5`) and replaces
an existing file only if MASST-py wrote it, or with ``force=True``; it returns
the path. ``load_<kind>(path)`` reads the HDF5 layout back exactly (every array
bit for bit, every setting): the typed-record layout of :mod:`masst.io.records`
under the root attributes ``format`` (``masst-<kind>``) and ``format_version`` (2 for
``masst-gvi``, whose version 1 was a flat table; 1 for the others).
The CSV files are exports for spreadsheets and plots (numpy/pandas read them
with ``comment="#"``): their first line is the MASST-py mark, then the settings
as ``#`` comment lines, and floats at 17 significant digits.

The pairs live beside the classes, not in :mod:`masst.io`, because this package
is built on :mod:`masst.io` (its time-domain weighting uses the time series): the
file primitives (:mod:`masst.io.tables`, :mod:`masst.io.records`,
:mod:`masst.io.h5safe`) sit below, the kinds above. Population studies have their
pair in :mod:`masst.stability.files`.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import ValidationError
from ..io.records import load_record_file, save_record_file
from ..io.tables import save_table_csv
from .contributions import GVIWeights, WeightBounds
from .envelope import Envelope
from .gvi import GVIResult
from .harmonics import HarmonicGVIResult
from .hub_loads import HUB_LOAD_COMPONENTS, HUB_LOAD_UNITS, HubLoadSet
from .nbrev import NbRevSummary
from .subindices import SUBINDEX_NAMES

__all__ = ["save_gvi", "load_gvi", "save_nbrev", "load_nbrev", "save_harmonics",
           "load_harmonics", "save_hub_loads", "load_hub_loads", "save_operating_band",
           "gvi_header", "GVI_TYPES"]

#: Version of the ``masst-gvi`` HDF5 layout (version 1 was a flat table).
GVI_FORMAT_VERSION = 2
_H5 = (".h5", ".hdf5")


#: The classes a stored GVI result is made of (for :func:`masst.io.records.read_record`).
GVI_TYPES = (GVIResult, GVIWeights, Envelope, WeightBounds)


def _layout(path, kind: str, csv_ok: bool = True) -> tuple[Path, str]:
    path = Path(path)
    suffix = path.suffix.lower()
    allowed = _H5 + ((".csv",) if csv_ok else ())
    if suffix not in allowed:
        raise ValidationError(f"{kind} file {str(path)!r}: use a "
                              f"{', '.join(allowed)} file name")
    return path, suffix


def _check(obj, types, name: str) -> None:
    if not isinstance(obj, types[0]):
        raise ValidationError(f"{name}: expected a {types[0].__name__}, found "
                              f"{type(obj).__name__}")


# -- GVI ------------------------------------------------------------------------------


def gvi_header(result) -> list[str]:
    """The settings of a GVI result as comment lines (weights, convention, units...)."""
    w = ", ".join(f"{k}={v:g}" for k, v in zip(SUBINDEX_NAMES, result.weights.as_array(),
                                                strict=True))
    lines = [f"weights: {w}", f"convention: {result.convention}",
             f"units: {result.units or 'unspecified'}",
             f"multi_axis_cvi: {result.multi_axis_cvi}"]
    if result.c_col is not None:
        lines.append(f"grip weights: c_col={result.c_col:g}, c_cyc={result.c_cyc:g}")
    if result.absent:
        lines.append(f"absent (no signals, zero weight; zero here): {', '.join(result.absent)}")
    if result.weighting_names:
        lines.append("weightings (seat_z, seat_xy, hand, eye, foot): "
                     + ", ".join(result.weighting_names))
    if result.bounded is not None:
        lines.append(f"weight bounds: lower={result.bounded.bounds.lower}, "
                     f"upper={result.bounded.bounds.upper}")
    return lines


def save_gvi(result, path: str | os.PathLike, *, force: bool = False) -> Path:
    """Write a :class:`~masst.indices.GVIResult` to ``.h5`` (exact) or ``.csv``, atomically.

    CSV columns: ``freq_hz cvi hvi vvi fvi gvi gvi_max gvi_min max_by min_by`` and, with
    a bounded weight set, ``bounded_max bounded_min bounded_max_by bounded_min_by``;
    the settings as ``#`` lines.

    Raises
    ------
    ValidationError
        Not a GVIResult, or another suffix.
    OutputExistsError
        ``path`` is a file MASST-py did not write (without ``force``).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from masst.indices import gvi_from_subindices
    >>> r = gvi_from_subindices([10.0, 20.0], [1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0])
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> load_gvi(save_gvi(r, d / "gvi.h5")).gvi.tolist() == r.gvi.tolist()
    True
    >>> np.loadtxt(save_gvi(r, d / "gvi.csv"), delimiter=",", comments="#", skiprows=7,
    ...            usecols=5).tolist()
    [4.0, 5.0]
    """
    types = GVI_TYPES
    _check(result, types, "save_gvi")
    path, suffix = _layout(path, "GVI")
    if suffix in _H5:
        return save_record_file(result, path, "gvi", version=GVI_FORMAT_VERSION, force=force)
    cols = [(k, result.get(k)) for k in ("cvi", "hvi", "vvi", "fvi", "gvi", "gvi_max",
                                         "gvi_min")]
    cols = [("freq_hz", result.freq_hz)] + cols + [("max_by", result.max_by),
                                                   ("min_by", result.min_by)]
    if result.bounded is not None:
        b = result.bounded
        cols += [("bounded_max", b.upper), ("bounded_min", b.lower),
                 ("bounded_max_by", b.upper_by), ("bounded_min_by", b.lower_by)]
    return save_table_csv(cols, path, ["GVI result", *gvi_header(result)], kind="gvi",
                          force=force)


def load_gvi(path: str | os.PathLike):
    """Read a :class:`~masst.indices.GVIResult` written by :func:`save_gvi` (``.h5``).

    Raises
    ------
    FileNotFoundError
    FileFormatError
        Not a MASST-py GVI file, damaged, or a CSV export; the message names the file.
    """
    return load_record_file(path, "gvi", GVI_TYPES, version=GVI_FORMAT_VERSION)


# -- N_b/rev --------------------------------------------------------------------------


def _readable(value: float) -> str:
    """A header's number rounded to 12 significant digits, in its shortest repr.

    A rotor speed given in rpm reads 5.5 Hz, not ``330 / 60``'s 5.499999999999999; the
    header is for reading (the ``.h5`` file keeps the exact value).

    >>> _readable(330 * 2 * 3.141592653589793 / 60 / (2 * 3.141592653589793))
    '5.5'
    >>> _readable(1 / 3)
    '0.333333333333'
    """
    return repr(float(f"{float(value):.12g}"))



def save_nbrev(summary, path: str | os.PathLike, *, force: bool = False) -> Path:
    """Write a :class:`~masst.indices.NbRevSummary` to ``.h5`` (exact) or ``.csv`` (one row
    per quantity: value, band min/max/mean), atomically."""
    types = (NbRevSummary,)
    _check(summary, types, "save_nbrev")
    path, suffix = _layout(path, "N_b/rev")
    if suffix in _H5:
        return save_record_file(summary, path, "nbrev", force=force)
    s = summary
    header = ["N_b/rev summary",
              f"n_blades: {s.n_blades}, rotor_hz: {_readable(s.rotor_hz)}, "
              f"f0_hz: {_readable(s.freq_hz)}",
              f"band: +-{100 * s.band:g} % = {s.band_hz[0]!r}..{s.band_hz[1]!r} Hz",
              f"envelope at f0: max by {s.max_by}, min by {s.min_by}",
              f"exact: {s.exact}, convention: {s.convention}, "
              f"units: {s.units or 'unspecified'}"]
    return save_table_csv([("quantity", np.array(s.names)), ("value", s.value),
                           ("band_min", s.band_min), ("band_max", s.band_max),
                           ("band_mean", s.band_mean)], path, header, kind="nbrev",
                          force=force)


def load_nbrev(path: str | os.PathLike):
    """Read a :class:`~masst.indices.NbRevSummary` written by :func:`save_nbrev` (``.h5``)."""
    return load_record_file(path, "nbrev", (NbRevSummary,))


# -- harmonics ------------------------------------------------------------------------


def save_harmonics(result, path: str | os.PathLike, *, force: bool = False) -> Path:
    """Write a :class:`~masst.indices.HarmonicGVIResult` to ``.h5`` (exact) or
    ``.csv`` (per-harmonic rows and a final ``rss`` row), atomically."""
    types = (HarmonicGVIResult, *GVI_TYPES)
    _check(result, types, "save_harmonics")
    path, suffix = _layout(path, "harmonics")
    if suffix in _H5:
        return save_record_file(result, path, "harmonics", force=force)
    p, c = result.per_harmonic, result.combined
    names = ("cvi", "hvi", "vvi", "fvi", "gvi", "gvi_max", "gvi_min")
    if p.bounded is not None:
        names += ("bounded_max", "bounded_min")
    cols = [("harmonic", np.append(result.harmonics.astype(str), "rss")),
            ("freq_hz", np.append(p.freq_hz, np.nan))]
    cols += [(n, np.append(p.get(n), c.get(n))) for n in names]
    cols += [("max_by", np.append(p.max_by, c.max_by)),
             ("min_by", np.append(p.min_by, c.min_by))]
    return save_table_csv(cols, path, [f"GVI at rotor harmonics, rotor_hz: "
                                       f"{_readable(result.rotor_hz)}", *gvi_header(p)],
                          kind="harmonics", force=force)


def load_harmonics(path: str | os.PathLike):
    """Read a :class:`~masst.indices.HarmonicGVIResult` written by
    :func:`save_harmonics` (``.h5``)."""
    return load_record_file(path, "harmonics", (HarmonicGVIResult, *GVI_TYPES))


# -- hub loads ------------------------------------------------------------------------


def save_hub_loads(loads, path: str | os.PathLike, *, force: bool = False) -> Path:
    """Write a :class:`~masst.indices.HubLoadSet` to ``.h5`` (exact) or ``.csv`` (one row
    per harmonic and component: amplitude, unit, phase in degrees, real and imaginary
    parts), atomically."""
    types = (HubLoadSet,)
    _check(loads, types, "save_hub_loads")
    path, suffix = _layout(path, "hub-load")
    if suffix in _H5:
        return save_record_file(loads, path, "hub_loads", force=force)
    rows_h, rows_c, amp, unit, phase, re, im = [], [], [], [], [], [], []
    for j, k in enumerate(loads.harmonics):
        for i, name in enumerate(HUB_LOAD_COMPONENTS):
            v = loads.loads[i, j]
            rows_h.append(str(k))
            rows_c.append(name)
            amp.append(abs(v))
            unit.append(HUB_LOAD_UNITS[i])
            phase.append(np.degrees(np.angle(v)))
            re.append(v.real)
            im.append(v.imag)
    return save_table_csv(
        [("harmonic", np.array(rows_h)), ("component", np.array(rows_c)),
         ("amplitude", np.array(amp)), ("unit", np.array(unit)),
         ("phase_deg", np.array(phase)), ("real", np.array(re)), ("imag", np.array(im))],
        path, [f"blocked hub loads at node {loads.node!r} (global axes x forward, "
               f"y left, z up; moments about the node); phasor f(t) = Re(F exp(i k Omega t))",
               f"description: {loads.description or '-'}"], kind="hub_loads", force=force)


def load_hub_loads(path: str | os.PathLike):
    """Read a :class:`~masst.indices.HubLoadSet` written by :func:`save_hub_loads` (``.h5``)."""
    return load_record_file(path, "hub_loads", (HubLoadSet,))


# -- operating band -------------------------------------------------------------------


def save_operating_band(band, path: str | os.PathLike, *, force: bool = False) -> Path:
    """Write a :class:`~masst.analyses.operating_band.OperatingBand` as CSV (one row per
    rotor speed), atomically.

    Export only: the band is a result of the GVI analysis, a package above this one
    (its mode rows come from the analyses), so this package writes its table without
    knowing the class and has no reader. The batch case files keep the whole band as a
    typed record (:mod:`masst.batch.case_store`).
    """
    path, suffix = _layout(path, "operating-band", csv_ok=True)
    if suffix != ".csv":
        raise ValidationError(f"operating-band file {str(path)!r}: the band is exported as "
                              f"CSV only; use a .csv file name")
    cols = [("rotor_speed_pct", band.percent),
            ("rotor_speed_rpm", band.rotor_speed_rad_s * 60 / (2 * np.pi)),
            ("nbrev_hz", band.n_blades * band.rotor_speed_rad_s / (2 * np.pi))]
    cols += [(f"{n}_per_unit", band.unit_values[:, i]) for i, n in enumerate(band.names)]
    if band.load_values is not None:
        cols += [(f"{n}_hub_loads", band.load_values[:, i]) for i, n in enumerate(band.names)]
    flags = "; ".join(f"{k}/rev: {m.freq_hz:.3f} Hz ({100 * m.damping_ratio:.2f} %)"
                      for k, m in band.modes_in_band) or "none"
    return save_table_csv(cols, path, [
        "indices over the rotor-speed band (per_unit: per unit GVI input at N_b/rev; "
        "hub_loads: under the hub loads, RSS over harmonics, m/s^2)",
        f"model rebuilt at each speed: {band.rebuilt}", f"modes in the band: {flags}"],
        kind="operating_band", force=force)
