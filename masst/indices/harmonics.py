"""Indices for a given hub-load spectrum at the rotor harmonics.

Glossary
--------
nh
    Number of harmonics; harmonic ``k`` is at ``k Omega`` (Hz).
F_jk
    Complex load amplitude of input ``j`` at harmonic ``k`` (N or N m), the phasor of
    ``f_j(t) = Re(F_jk exp(i k Omega t))``.
H_ij(f)
    Complex response of output ``i`` to input ``j`` per unit input.
a_ik
    Acceleration phasor ``sum_j H_ij(k Omega) F_jk`` (m/s^2): loads of different inputs at
    the same harmonic add with their phases.

Per harmonic, the sub-indices and the GVI are those of :func:`masst.indices.gvi` with the
phasors ``a_ik``. Over the harmonics (tones at different frequencies are orthogonal in
time, so their mean squares add), each sub-index combines as the root-sum-square of its
per-harmonic values: in the ``rms`` convention that is exactly the RMS of the multi-tone
weighted signal (ISO 2631-1 style overall value); in the ``amplitude`` convention it is the
amplitude of the single tone with the same RMS. The combined GVI is the weighted sum of the
combined sub-indices (the GVI definition applied to the overall sub-indices), and the
combined envelope is their max/min. This is not the RSS of the per-harmonic GVI values:
by Minkowski's inequality the combined GVI is greater or equal.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import DimensionError, NonFiniteError, ValidationError
from ..harmonic_numbers import as_harmonics
from .contributions import WeightBounds
from .gvi import GVIResult, gvi, gvi_from_subindices

__all__ = ["HarmonicGVIResult", "harmonic_gvi", "apply_load_spectrum", "as_harmonics",
           "combine_harmonics"]


def apply_load_spectrum(response, loads) -> np.ndarray:
    """Acceleration phasors ``a_ik = sum_j H_ij(k Omega) F_jk``.

    Parameters
    ----------
    response : array_like of complex, shape (n_outputs, n_inputs, nh)
        Responses per unit input at the harmonic frequencies.
    loads : array_like of complex, shape (n_inputs, nh)
        Load amplitudes per input and harmonic.

    Returns
    -------
    ndarray of complex, shape (n_outputs, nh)

    Examples
    --------
    >>> import numpy as np
    >>> from masst.indices import apply_load_spectrum
    >>> H = np.array([[[1.0, 2.0], [1j, 0.0]]])          # 1 output, 2 inputs, 2 harmonics
    >>> apply_load_spectrum(H, [[10.0, 1.0], [10.0, 5.0]]).tolist()
    [[(10+10j), (2+0j)]]
    """
    H = np.asarray(response, dtype=complex)
    F = np.asarray(loads, dtype=complex)
    if H.ndim != 3 or F.shape != H.shape[1:]:
        raise DimensionError(f"response must be (n_outputs, n_inputs, nh) and loads "
                             f"(n_inputs, nh); found {H.shape} and {F.shape}")
    if not (np.all(np.isfinite(H)) and np.all(np.isfinite(F))):
        raise NonFiniteError("apply_load_spectrum: non-finite responses or loads")
    return np.einsum("oik,ik->ok", H, F)


@dataclasses.dataclass(frozen=True, eq=False)
class HarmonicGVIResult:
    """Indices per rotor harmonic and combined over the harmonics.

    Attributes
    ----------
    rotor_hz : float
        Rotor speed (rev/s).
    harmonics : ndarray of int, shape (nh,)
    per_harmonic : GVIResult
        Indices at ``harmonics * rotor_hz`` (its ``freq_hz``) under the given loads.
    combined : GVIResult
        One "frequency" entry (``freq_hz = [nan]``, no single frequency): RSS-combined
        sub-indices, their GVI and envelopes.
    """

    rotor_hz: float
    harmonics: np.ndarray
    per_harmonic: GVIResult
    combined: GVIResult



def combine_harmonics(per: GVIResult, n_groups: int = 1) -> GVIResult:
    """Root-sum-square over the harmonics of ``n_groups`` consecutive groups of entries.

    ``per`` holds the per-harmonic indices of ``n_groups`` load cases (e.g. rotor speeds),
    ``nh`` harmonics each, group-major; the result has one entry per group
    (``freq_hz`` zero), each combined as :func:`harmonic_gvi` combines one.

    Examples
    --------
    Two speeds of two harmonics each, the CVI alone (weights 1, 0, 0, 0):

    >>> import numpy as np
    >>> from masst.indices import gvi_from_subindices
    >>> from masst.indices.harmonics import combine_harmonics
    >>> zero = np.zeros(4)
    >>> per = gvi_from_subindices([25.0, 50.0, 26.0, 52.0], [3.0, 4.0, 6.0, 8.0], zero, zero,
    ...                           zero, weights=(1, 0, 0, 0))
    >>> combine_harmonics(per, 2).gvi.tolist()
    [5.0, 10.0]
    """
    subs = per.subindices.reshape(4, n_groups, -1)
    subs = np.sqrt(np.sum(subs ** 2, axis=2))
    b = per.bounded
    return gvi_from_subindices(np.zeros(n_groups), *subs, weights=per.weights,
                               bounds=None if b is None else b.bounds,
                               envelope_method="greedy" if b is None else b.method,
                               convention=per.convention, units=per.units,
                               multi_axis_cvi=per.multi_axis_cvi, c_col=per.c_col,
                               c_cyc=per.c_cyc, weighting_names=per.weighting_names)


def _nan_freq(result: GVIResult) -> GVIResult:
    return dataclasses.replace(result, freq_hz=np.array([np.nan]))


def harmonic_gvi(rotor_hz: float, harmonics, *, seat_z, hand_col, hand_cyc, eye_z, foot,
                 seat_x=None, seat_y=None, weights=None, bounds: WeightBounds | None = None,
                 **kwargs) -> HarmonicGVIResult:
    """GVI at the rotor harmonics from the acceleration phasors under the actual loads.

    Parameters
    ----------
    rotor_hz : float
        Rotor speed (rev/s).
    harmonics : sequence of int, shape (nh,)
        Harmonic numbers ``k`` (e.g. ``[5, 10]`` for 5/rev and 10/rev of a 5-bladed rotor).
    seat_z, hand_col, hand_cyc, eye_z, foot, seat_x, seat_y : array_like of complex
        Acceleration phasors (m/s^2) at ``k Omega``, one entry per harmonic (the
        "frequency" axis of :func:`masst.indices.gvi` is the harmonic axis); build them
        with :func:`apply_load_spectrum`.
    weights, bounds, **kwargs
        As for :func:`masst.indices.gvi` (``c_col``, ``weightings``, ``convention``...).

    Returns
    -------
    HarmonicGVIResult

    Examples
    --------
    >>> import numpy as np
    >>> from masst.indices import harmonic_gvi
    >>> one = np.ones(2)
    >>> r = harmonic_gvi(5.0, [5, 10], seat_z=[3.0, 4.0], hand_col=one, hand_cyc=one,
    ...                  eye_z=one, foot=one, weights=(1, 0, 0, 0))
    >>> from masst.indices import weighting
    >>> w = np.abs(weighting("Wk", [25.0, 50.0]))
    >>> bool(np.isclose(r.combined.gvi[0], np.hypot(3 * w[0], 4 * w[1])))
    True
    """
    rotor_hz = float(rotor_hz)
    if not np.isfinite(rotor_hz) or rotor_hz <= 0:
        raise ValidationError(f"rotor_hz (rotor speed in rev/s) must be positive, found "
                              f"{rotor_hz}")
    h = as_harmonics(harmonics)
    per = gvi(h * rotor_hz, seat_z=seat_z, hand_col=hand_col, hand_cyc=hand_cyc, eye_z=eye_z,
              foot=foot, seat_x=seat_x, seat_y=seat_y, weights=weights, bounds=bounds, **kwargs)
    return HarmonicGVIResult(rotor_hz, h, per, _nan_freq(combine_harmonics(per)))

