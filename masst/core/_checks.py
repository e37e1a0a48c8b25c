"""Validation helpers shared by the core data types (no public API)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from ..errors import DimensionError, DuplicateNameError, NonFiniteError, ValidationError


def as_real_matrix(value, label: str, shape: tuple[int | None, int | None], owner: str) -> np.ndarray:
    """Return ``value`` as a read-only float64 2-D array of the given shape.

    ``None`` in ``shape`` accepts any size along that axis. The message names the
    owner (a system or component name) and the matrix.
    """
    try:
        raw = np.asarray(value)
        complex_ = raw.dtype.kind == "c"
        arr = None if complex_ else np.array(raw, dtype=float, copy=True)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValidationError(f"{owner}: matrix {label} is not numeric: {exc}") from None
    if complex_:
        # float conversion would drop the imaginary parts with only a warning
        raise ValidationError(f"{owner}: matrix {label} is complex (dtype {raw.dtype}); "
                              f"expected real numbers")
    if arr.ndim == 0 and shape == (1, 1):
        arr = arr.reshape(1, 1)
    if arr.ndim == 1 and shape[1] == 1:
        arr = arr.reshape(-1, 1)
    if arr.ndim != 2:
        raise DimensionError(f"{owner}: matrix {label} has {arr.ndim} dimensions but should have 2")
    for axis, want in enumerate(shape):
        if want is not None and arr.shape[axis] != want:
            exp = tuple("any" if s is None else s for s in shape)
            raise DimensionError(
                f"{owner}: matrix {label} has shape {arr.shape} but should be {exp}"
            )
    check_finite(arr, label, owner)
    arr.setflags(write=False)
    return arr


def check_finite(arr: np.ndarray, label: str, owner: str, kind: str = "matrix") -> None:
    """Raise :class:`NonFiniteError` naming the first NaN/inf entry of ``arr``."""
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise NonFiniteError(
            f"{owner}: {kind} {label} has {int(bad.sum())} non-finite entries, "
            f"the first at index {idx} (value {arr[idx]})"
        )


# name and unit tuples found valid (and the units' canonical spelling): a model build
# makes the same signal lists of hundreds of names again and again; only successes are
# kept (the errors name their owner), and the tables are emptied when they grow large
_VALID_NAMES: dict = {}
_UNITS: dict = {}
_KEPT = 512


def as_names(names: Iterable[str] | None, count: int, kind: str, owner: str,
             default_prefix: str) -> tuple[str, ...]:
    """Validate a sequence of ``count`` unique, non-empty string names."""
    if names is None:
        return tuple(f"{default_prefix}{i}" for i in range(count))
    if isinstance(names, str):
        names = [names]
    names = tuple(names)
    try:
        known = names in _VALID_NAMES
    except TypeError:   # an unhashable entry: reported below
        known = False
    if known and len(names) == count:
        return names
    for nm in names:
        if not isinstance(nm, str) or not nm:
            raise ValidationError(f"{owner}: {kind} names must be non-empty strings, found {nm!r}")
    if len(names) != count:
        raise DimensionError(f"{owner}: {len(names)} {kind} names given but there are {count} {kind}s")
    check_unique(names, kind, owner)
    if len(_VALID_NAMES) >= _KEPT:
        _VALID_NAMES.clear()
    _VALID_NAMES[names] = True
    return names


def check_unique(names: Sequence[str], kind: str, owner: str) -> None:
    """Raise :class:`DuplicateNameError` listing repeated names."""
    seen: set[str] = set()
    dups = []
    for nm in names:
        if nm in seen and nm not in dups:
            dups.append(nm)
        seen.add(nm)
    if dups:
        raise DuplicateNameError(f"{owner}: duplicate {kind} names {dups}")


def as_units(units: Iterable[str] | None, count: int, kind: str, owner: str) -> tuple[str, ...]:
    """Validate ``count`` unit strings ('' means unspecified)."""
    if units is None:
        return ("",) * count
    if isinstance(units, str):
        units = [units] * count
    units = tuple(units)
    if len(units) != count:
        raise DimensionError(f"{owner}: {len(units)} {kind} units given but there are {count} {kind}s")
    try:
        known = _UNITS.get(units)
    except TypeError:   # an unhashable entry: reported below
        known = None
    if known is not None:
        return known
    for u in units:
        if not isinstance(u, str):
            raise ValidationError(f"{owner}: {kind} units must be strings, found {u!r}")
    out = tuple(normalize_unit(u) for u in units)
    if len(_UNITS) >= _KEPT:
        _UNITS.clear()
    _UNITS[units] = out
    return out


def normalize_unit(unit: str) -> str:
    """Canonical spelling of a unit string used for compatibility checks.

    Only spelling is normalised (spaces, ``**`` for ``^``); no dimensional analysis.

    >>> normalize_unit("m / s**2")
    'm/s^2'
    """
    return unit.replace(" ", "").replace("**", "^")
