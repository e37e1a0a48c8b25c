"""Unit conversion of user-facing values (YAML files, study files) to SI.

Uses `pint <https://pint.readthedocs.io>`_ with its default registry; one
registry for the process, created on first use (pint registries are
expensive and quantities of different registries do not mix). Note pint's
spellings: ``g`` is the gram — write standard gravity as ``g_0``; ``%`` and
``percent`` are 0.01; ``rpm`` converts to rad/s (1 rev = 2 pi rad).

The conversions between the units MASST-py's files and tests write most often are
tabled (:mod:`masst.io.unit_table`, generated from pint's default registry): for
those, :func:`convert` multiplies by pint's own conversion factor, exactly what pint
does (``value * factor``, bit for bit; a test checks every entry against pint), and
:func:`si_unit` returns pint's string, without importing pint and building its
registry (about 1.3 s). Any other unit, and every error, goes through pint.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Mapping

from ..errors import UnitError
from .unit_table import FACTORS as _FACTORS
from .unit_table import SI_UNITS as _SI_UNITS

__all__ = ["number_and_unit", "convert", "parse_quantity", "si_unit", "finite_number"]

_NUMBER_UNIT = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


@functools.lru_cache(maxsize=1)
def _registry():
    import pint

    return pint.UnitRegistry()


def parse_quantity(text: str) -> tuple[float, str]:
    """Split ``"330 rpm"`` into ``(330.0, "rpm")``; a bare number has unit ``""``.

    >>> parse_quantity("37.7 kN/m")
    (37.7, 'kN/m')
    """
    m = _NUMBER_UNIT.match(text)
    if not m:
        raise UnitError(f"{text!r} is not a number followed by a unit")
    return finite_number(float(m.group(1)), text), m.group(2)


def finite_number(value, text=None) -> float:
    """``float(value)``, raising :class:`UnitError` unless it is finite.

    ``text`` is what the user wrote (for the message; default ``value``).

    >>> finite_number(10 ** 3)
    1000.0
    """
    shown = value if text is None else text
    try:
        number = float(value)
    except OverflowError:
        raise UnitError(f"{shown!r} is too large for a floating-point number") from None
    except (TypeError, ValueError):
        raise UnitError(f"{shown!r} is not a number") from None
    if not math.isfinite(number):
        raise UnitError(f"{shown!r} is not a finite number")
    return number


def convert(value: float, unit: str, target: str) -> float:
    """Convert ``value`` in ``unit`` to ``target`` (both pint unit expressions).

    An empty ``unit`` means the value is already in ``target``.

    Raises
    ------
    UnitError
        Unknown unit, or dimensions that do not match.

    Examples
    --------
    >>> round(convert(330, "rpm", "rad/s"), 6)
    34.557519
    >>> convert(37.7, "kN/m", "N/m")
    37700.0
    """
    if not unit or unit == target:
        return float(value)
    factor = _FACTORS.get((unit, target))
    if factor is None:
        return _convert_by_pint(value, unit, target)
    value = finite_number(value)
    out = value * factor   # pint's arithmetic for multiplicative units
    if not math.isfinite(out):
        raise UnitError(f"{value:g} {unit} is not a finite number in {target}")
    return out


def _convert_by_pint(value: float, unit: str, target: str) -> float:
    """:func:`convert` by pint's default registry (for units not in the table)."""
    import pint

    ureg = _registry()
    value = finite_number(value)
    try:
        q = ureg.Quantity(value, _parsed(unit))
        out = float(q.to(_parsed(target)).magnitude)
    except pint.errors.UndefinedUnitError as exc:
        raise UnitError(f"unknown unit in {unit!r} or {target!r}: {exc}") from None
    except pint.errors.DimensionalityError:
        raise UnitError(f"cannot convert {unit!r} to {target!r}: the dimensions differ") from None
    except (pint.errors.PintError, ValueError, TypeError, AttributeError, KeyError,
            OverflowError, ZeroDivisionError) as exc:
        raise UnitError(f"cannot read the unit {unit!r}: {exc}") from None
    if not math.isfinite(out):
        raise UnitError(f"{value:g} {unit} is not a finite number in {target}")
    return out


@functools.lru_cache(maxsize=512)
def _parsed(unit: str):
    """``unit`` parsed by the registry once (what pint does with the string each time;
    a model build converts the same few units again and again)."""
    return _registry().parse_units(unit)


@functools.lru_cache(maxsize=512)
def si_unit(unit: str) -> str:
    """The SI (base-unit) expression of ``unit``'s dimension; ``""`` stays ``""``.

    >>> si_unit("kN/m")
    'kilogram / second ** 2'
    """
    if not unit:
        return ""
    si = _SI_UNITS.get(unit)
    return si if si is not None else _si_unit_by_pint(unit)


def _si_unit_by_pint(unit: str) -> str:
    """:func:`si_unit` by pint's default registry (for units not in the table)."""
    import pint

    try:
        return str(_registry().Quantity(1.0, unit).to_base_units().units)
    except pint.errors.UndefinedUnitError as exc:
        raise UnitError(f"unknown unit {unit!r}: {exc}") from None
    except (pint.errors.PintError, ValueError, TypeError, AttributeError, KeyError,
            OverflowError, ZeroDivisionError) as exc:
        raise UnitError(f"cannot read the unit {unit!r}: {exc}") from None


def number_and_unit(raw) -> tuple[float, str]:
    """(number, unit) of a quantity given as a number, ``'330 rpm'`` or ``{value, unit}``.

    >>> number_and_unit("330 rpm"), number_and_unit({"value": 2, "unit": "m"}), number_and_unit(4)
    ((330.0, 'rpm'), (2.0, 'm'), (4.0, ''))

    Raises
    ------
    UnitError
        Not a finite number or a quantity.
    """
    if isinstance(raw, bool):
        raise UnitError("expected a number, found a boolean")
    if isinstance(raw, (int, float)):
        return finite_number(raw), ""
    if isinstance(raw, str):
        return parse_quantity(raw)
    if isinstance(raw, Mapping):
        if "value" not in raw or isinstance(raw["value"], bool) or \
                not isinstance(raw["value"], (int, float)):
            raise UnitError(f"a quantity given as a mapping needs a numeric 'value' (and a "
                            f"'unit'), found {dict(raw)!r}")
        unit = raw.get("unit", "")
        if not isinstance(unit, str):
            raise UnitError(f"the unit must be a string, found {unit!r}")
        return finite_number(raw["value"]), unit
    raise UnitError(f"expected a number or a quantity, found {raw!r}")
