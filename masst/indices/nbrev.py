"""N_b/rev evaluation: indices at the blade-passage frequency and in a band around it.

Glossary
--------
n_blades
    Number of main-rotor blades ``N_b``.
rotor_hz
    Rotor speed ``Omega`` in revolutions per second (Hz); ``f0 = N_b Omega``.
band
    Relative half-width ``x``: the band is ``[f0 (1 - x), f0 (1 + x)]``.

Values between grid points are linear interpolations of the sub-index curves; the GVI and
the envelopes at those points are recomputed from the interpolated sub-indices, so the
identities (envelope = max/min sub-index, ...) hold at every sample. For exact values
sweep on a grid made by :func:`with_nbrev`, which contains ``f0`` and the band edges; the
summary says whether it was (``exact``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import OutOfRangeError, ValidationError, unknown_name
from .gvi import GVIResult, gvi_from_subindices
from .subindices import SUBINDEX_NAMES, as_freq

__all__ = ["NbRevSummary", "nbrev", "nbrev_frequency", "with_nbrev"]

_ON_GRID_RTOL = 1e-12


def _check(n_blades, rotor_hz, band) -> tuple[int, float, float]:
    if isinstance(n_blades, bool) or not isinstance(n_blades, (int, np.integer)) or n_blades < 1:
        raise ValidationError(f"n_blades must be a positive integer, found {n_blades!r}")
    rotor_hz = float(rotor_hz)
    if not math.isfinite(rotor_hz) or rotor_hz <= 0:
        raise ValidationError(f"rotor_hz (rotor speed in rev/s) must be positive, found "
                              f"{rotor_hz}")
    band = float(band)
    if not 0.0 <= band < 1.0:
        raise ValidationError(f"band (relative half-width) must be in [0, 1), found {band}")
    return int(n_blades), rotor_hz, band


def nbrev_frequency(n_blades: int, rotor_hz: float) -> float:
    """Blade-passage frequency ``N_b Omega`` (Hz).

    >>> nbrev_frequency(5, 5.0)
    25.0
    """
    n, om, _ = _check(n_blades, rotor_hz, 0.0)
    return n * om


def with_nbrev(freq_hz, n_blades: int, rotor_hz: float, band: float = 0.05) -> np.ndarray:
    """Sorted grid with ``f0 = N_b Omega`` and the band edges added (exact N_b/rev values).

    Examples
    --------
    >>> from masst.indices import with_nbrev
    >>> with_nbrev([20.0, 30.0], 5, 5.0, band=0.04).tolist()
    [20.0, 24.0, 25.0, 26.0, 30.0]
    """
    n, om, band = _check(n_blades, rotor_hz, band)
    f0 = n * om
    extra = np.array([f0 * (1 - band), f0, f0 * (1 + band)])
    return np.unique(np.concatenate([as_freq(freq_hz), extra]))


@dataclasses.dataclass(frozen=True, eq=False)
class NbRevSummary:
    """Indices at ``f0 = N_b Omega`` and their band statistics.

    Attributes
    ----------
    n_blades, rotor_hz, band : int, float, float
    freq_hz : float
        ``f0`` (Hz).
    band_hz : (float, float)
        Band edges (Hz).
    names : tuple of str
        Quantities (``cvi hvi vvi fvi gvi gvi_max gvi_min`` [``bounded_max bounded_min``]).
    value, band_min, band_max, band_mean : ndarray, shape (len(names),)
        At ``f0``; minimum, maximum and frequency-average (trapezoidal integral over the
        band divided by its width) over the band.
    max_by, min_by : str
        Sub-index setting the robust envelope at ``f0``.
    exact : bool
        ``f0`` and both band edges were grid points (no interpolation at the ends).
    n_samples : int
        Points used in the band (grid points inside plus edges and ``f0``).
    units, convention : str
    """

    n_blades: int
    rotor_hz: float
    band: float
    freq_hz: float
    band_hz: tuple[float, float]
    names: tuple[str, ...]
    value: np.ndarray
    band_min: np.ndarray
    band_max: np.ndarray
    band_mean: np.ndarray
    max_by: str
    min_by: str
    exact: bool
    n_samples: int
    units: str = ""
    convention: str = "amplitude"

    def get(self, name: str) -> tuple[float, float, float, float]:
        """``(value, band_min, band_max, band_mean)`` of one quantity."""
        if name not in self.names:
            raise unknown_name("index", name, self.names, where="NbRevSummary")
        i = self.names.index(name)
        return (float(self.value[i]), float(self.band_min[i]), float(self.band_max[i]),
                float(self.band_mean[i]))



def nbrev(result: GVIResult, n_blades: int, rotor_hz: float, band: float = 0.05) -> NbRevSummary:
    """Tabulate a GVI result at ``N_b Omega`` and in a band of +-``band`` around it.

    Parameters
    ----------
    result : GVIResult
        On an increasing frequency grid covering the band.
    n_blades : int
    rotor_hz : float
        Rotor speed (rev/s).
    band : float
        Relative half-width (0.05 = +-5 %); 0 gives the single frequency.

    Raises
    ------
    OutOfRangeError
        The band is not inside the result's frequency range.
    ValidationError
        Bad arguments, or a grid that is not strictly increasing.

    Examples
    --------
    >>> import numpy as np
    >>> from masst.indices import gvi_from_subindices, nbrev
    >>> f = np.array([20.0, 30.0])
    >>> r = gvi_from_subindices(f, [1.0, 2.0], [1.0, 1.0], [0.0, 4.0], [1.0, 1.0])
    >>> s = nbrev(r, 5, 5.0, band=0.0)
    >>> s.get("vvi")[0], s.max_by, s.exact
    (2.0, 'vvi', False)
    """
    if not isinstance(result, GVIResult):
        raise ValidationError(f"nbrev expects a GVIResult, found {type(result).__name__}")
    n, om, band = _check(n_blades, rotor_hz, band)
    f = result.freq_hz
    if f.size < 1 or not np.all(np.isfinite(f)) or np.any(np.diff(f) <= 0):
        raise ValidationError("nbrev: the result's frequency grid must be finite and strictly "
                              "increasing")
    f0 = n * om
    lo, hi = f0 * (1 - band), f0 * (1 + band)
    if lo < f[0] * (1 - _ON_GRID_RTOL) or hi > f[-1] * (1 + _ON_GRID_RTOL):
        raise OutOfRangeError(f"N_b/rev band {lo:g}..{hi:g} Hz (f0 = {n} x {om:g} Hz) is "
                              f"outside the swept range {f[0]:g}..{f[-1]:g} Hz")

    def on_grid(x):
        return bool(np.any(np.abs(f - x) <= _ON_GRID_RTOL * max(x, 1.0)))

    inside = f[(f > lo) & (f < hi)]
    samples = np.unique(np.concatenate([[lo, f0, hi], inside]))
    subs = [np.interp(samples, f, result.get(name)) for name in SUBINDEX_NAMES]
    b = result.bounded
    local = gvi_from_subindices(samples, *subs, weights=result.weights,
                                bounds=None if b is None else b.bounds,
                                envelope_method="greedy" if b is None else b.method,
                                convention=result.convention, units=result.units,
                                absent=result.absent)
    names = local.quantity_names()
    curves = np.vstack([local.get(name) for name in names])
    i0 = int(np.searchsorted(samples, f0))
    if band > 0:
        mean = np.trapezoid(curves, samples, axis=1) / (hi - lo)
    else:
        mean = curves[:, i0]
    return NbRevSummary(n, om, band, f0, (lo, hi), names, curves[:, i0], curves.min(axis=1),
                        curves.max(axis=1), mean, str(local.max_by[i0]), str(local.min_by[i0]),
                        on_grid(f0) and on_grid(lo) and on_grid(hi), samples.size,
                        result.units, result.convention)
