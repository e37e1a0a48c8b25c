"""Pilot data tables (``components/pilot/*.yaml``): reading, validation, SI conversion.

Glossary
--------
published
    A table's values exactly as printed in its source, in the units named by the
    file's ``units`` mapping (e.g. kN/m, deg/g, Hz).
si
    The same values converted to SI by :func:`to_si` (N/m, rad/(m/s^2), rad/s).
provenance
    Publication, table, status (``published``, ``recalled``, ``assumed``, ``chosen``)
    and notes, as written in the file.

Every file holds ``name``, ``title``, ``provenance``, ``units`` (column -> unit) and
``rows`` (row -> column -> value). A value given as ``[re, im]`` is the complex
pair ``re +- im i`` of a pole/zero table and is read as ``complex(re, im)``.
Extra top-level keys (``pilots``, ``inceptor``) are kept in :attr:`PilotTable.extra`.
"""

from __future__ import annotations

import math
import types
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import yaml

from ...data_paths import components_dir
from ...errors import FileFormatError, UnitError, unknown_name
from ...yaml_cache import SafeLoader, cached

__all__ = ["G0", "PilotTable", "load_table", "pilot_data_dir", "table_names", "to_si"]

#: Standard gravity, m/s^2 (exact by definition, 3rd CGPM 1901): converts "per g".
G0 = 9.80665



def pilot_data_dir() -> Path:
    """Directory of the shipped pilot data, ``components/pilot``.

    >>> pilot_data_dir().name
    'pilot'
    """
    return components_dir() / "pilot"

#: Published unit -> (SI unit, factor): ``value_si = factor * value``. The only place
#: where published units are converted; each entry says what it does.
_TO_SI: dict[str, tuple[str, float]] = {
    "kg": ("kg", 1.0),
    "N s/m": ("N s/m", 1.0),
    "kN s/m": ("N s/m", 1e3),                   # kilonewton -> newton
    "N/m": ("N/m", 1.0),
    "kN/m": ("N/m", 1e3),                       # kilonewton -> newton
    "m": ("m", 1.0),
    "mm": ("m", 1e-3),
    "s": ("s", 1.0),
    "kg m^2": ("kg m^2", 1.0),
    "1": ("1", 1.0),                            # dimensionless
    "Hz": ("rad/s", 2.0 * math.pi),             # cycles/s -> rad/s
    "rad/s": ("rad/s", 1.0),
    "(rad/s)^2": ("(rad/s)^2", 1.0),
    "deg/g": ("rad/(m/s^2)", math.pi / 180.0 / G0),   # deg -> rad, per g -> per m/s^2
    # % of full-scale collective travel has no SI form without the inceptor's angular
    # range, which the source does not give: kept as published
    "%/(m/s^2) (rad/s)^2": ("%/(m/s^2) (rad/s)^2", 1.0),
}


def to_si(value, unit: str, *, where: str = "") -> tuple[float | complex, str]:
    """Convert one published value to SI.

    Parameters
    ----------
    value : float or complex
        The value in ``unit``.
    unit : str
        A published unit known to the converter (``kN/m``, ``deg/g``, ``Hz``...).
    where : str
        Location for the error message (file and key).

    Returns
    -------
    (value_si, unit_si)

    Raises
    ------
    UnitError
        For a unit the converter does not know.

    Examples
    --------
    >>> to_si(22.6, "kN/m")
    (22600.0, 'N/m')
    >>> round(to_si(-10.95, "deg/g")[0], 6)
    -0.019488
    """
    if unit not in _TO_SI:
        loc = f" ({where})" if where else ""
        raise UnitError(f"unknown published unit {unit!r}{loc}; known units: "
                        f"{', '.join(repr(u) for u in _TO_SI)}")
    si_unit, factor = _TO_SI[unit]
    return value * factor, si_unit


@dataclass(frozen=True)
class PilotTable:
    """One pilot data table, as published and in SI.

    Attributes
    ----------
    name, title : str
        Identifier (the file stem) and human-readable title.
    path : str
        File the table was read from.
    provenance : mapping
        Publication, table, status and notes (read-only).
    units, si_units : mapping of str to str
        Column -> published unit, column -> SI unit.
    published, si : mapping of str to mapping of str to float or complex
        Row -> column -> value, as printed and converted. Non-numeric row entries
        (``link``, ``status``, ``assumed``...) are in :attr:`row_notes`.
    row_notes : mapping of str to mapping
        Row -> the row's descriptive entries.
    extra : mapping
        Other top-level entries of the file (e.g. ``pilots``, ``inceptor``).
    """

    name: str
    title: str
    path: str
    provenance: Mapping
    units: Mapping
    si_units: Mapping
    published: Mapping
    si: Mapping
    row_notes: Mapping
    extra: Mapping

    def provenance_record(self, row: str | None = None) -> dict:
        """Plain-data provenance for a block's metadata (optionally of one row)."""
        rec = {**_plain(self.provenance), "data_table": self.name,
               "data_file": f"components/pilot/{Path(self.path).name}", "title": self.title,
               "units_published": dict(self.units)}
        if row is not None:
            rec["row"] = row
            rec["values_published"] = _plain(self.published[row])
            if self.row_notes.get(row):
                rec["row_notes"] = _plain(self.row_notes[row])
        return rec


def table_names(directory: str | Path | None = None) -> list[str]:
    """Names of the tables in ``directory`` (default :func:`pilot_data_dir`)."""
    d = Path(directory) if directory is not None else pilot_data_dir()
    return sorted(p.stem for p in d.glob("*.yaml"))


def load_table(name: str, directory: str | Path | None = None) -> PilotTable:
    """Read and validate ``<directory>/<name>.yaml``, converting values to SI.

    Parameters
    ----------
    name : str
        Table name (file stem), e.g. ``"seat_cushion"``.
    directory : path, optional
        Where to look (default :func:`pilot_data_dir`).

    Raises
    ------
    NameLookupError
        No such table (the closest names are suggested).
    FileFormatError
        Unreadable YAML or a missing/malformed entry (the key path is named).
    UnitError
        A unit the converter does not know.

    Examples
    --------
    >>> t = load_table("seat_cushion")
    >>> t.published["seat"]["k"], t.units["k"], t.si["seat"]["k"], t.si_units["k"]
    (22.6, 'kN/m', 22600.0, 'N/m')
    """
    d = Path(directory) if directory is not None else pilot_data_dir()
    path = d / f"{name}.yaml"
    if not path.is_file():
        raise unknown_name("pilot data table", name, table_names(d), where=str(d))
    try:
        raw = cached("pilot-table", path,
                     lambda p: yaml.load(p.read_text(encoding="utf-8"), Loader=SafeLoader))
    except yaml.YAMLError as exc:
        raise FileFormatError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(raw, Mapping):
        raise FileFormatError(f"{path}: expected a mapping at the top level, found "
                              f"{type(raw).__name__}")
    for key in ("name", "title", "provenance", "units", "rows"):
        if key not in raw:
            raise FileFormatError(f"{path}: missing top-level key {key!r}")
    if raw["name"] != name:
        raise FileFormatError(f"{path}: 'name' is {raw['name']!r}, expected {name!r} "
                              f"(the file stem)")
    prov, units, rows = raw["provenance"], raw["units"], raw["rows"]
    for key, val in (("provenance", prov), ("units", units), ("rows", rows)):
        if not isinstance(val, Mapping) or not val:
            raise FileFormatError(f"{path}: {key!r} must be a non-empty mapping")
    for key in ("publication", "status"):
        if key not in prov:
            raise FileFormatError(f"{path}: missing provenance.{key}")
    si_units = {col: to_si(1.0, str(u), where=f"{path}: units.{col}")[1]
                for col, u in units.items()}
    published, si, notes = {}, {}, {}
    for row, entries in rows.items():
        if not isinstance(entries, Mapping):
            raise FileFormatError(f"{path}: rows.{row} must be a mapping, found {entries!r}")
        missing = [c for c in units if c not in entries]
        if missing:
            raise FileFormatError(f"{path}: rows.{row} lacks the columns {missing}")
        published[row], si[row] = {}, {}
        for col in units:
            val = _number(entries[col], f"{path}: rows.{row}.{col}")
            published[row][col] = val
            si[row][col] = to_si(val, str(units[col]))[0]
        notes[row] = {k: v for k, v in entries.items() if k not in units}
    extra = {k: v for k, v in raw.items() if k not in ("name", "title", "provenance", "units",
                                                        "rows")}
    ro = types.MappingProxyType
    return PilotTable(name=name, title=str(raw["title"]), path=str(path),
                      provenance=ro(dict(prov)), units=ro(dict(units)), si_units=ro(si_units),
                      published=ro({r: ro(v) for r, v in published.items()}),
                      si=ro({r: ro(v) for r, v in si.items()}),
                      row_notes=ro({r: ro(v) for r, v in notes.items()}), extra=ro(extra))


def _number(value, where: str) -> float | complex:
    """A float, or a complex number from a ``[re, im]`` pair."""
    if isinstance(value, bool):
        raise FileFormatError(f"{where}: expected a number, found {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    if (isinstance(value, list) and len(value) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        return complex(float(value[0]), float(value[1]))
    raise FileFormatError(f"{where}: expected a number or a [real, imaginary] pair, found "
                          f"{value!r}")


def _plain(value):
    """Deep copy into JSON-compatible plain data (complex as [re, im])."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, complex):
        return [value.real, value.imag]
    return value
