"""Generalized Vibration Index: combination of the sub-indices, robust envelope, results.

Glossary
--------
nf
    Number of frequencies.
CVI, HVI, VVI, FVI
    Sub-indices (:mod:`masst.indices.subindices`), arrays (nf,).
c
    Contribution weights (:class:`GVIWeights`), ``c >= 0``, ``sum c = 1``.

``GVI(f) = cC CVI(f) + cH HVI(f) + cV VVI(f) + cF FVI(f)`` (seed 003 Eq. 12). The
conventional index is ``cC = 1``. The robust envelope is the max/min of the GVI over all
admissible ``c`` (the largest/smallest sub-index) and, optionally, over a bounded weight set
(:mod:`masst.indices.envelope`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import DimensionError, ValidationError, unknown_name
from .contributions import GVIWeights, WeightBounds
from .envelope import Envelope, bounded_envelope, simplex_envelope
from .subindices import SUBINDEX_NAMES, IndexWeightings, as_freq, convention_factor, cvi, fvi, hvi, vvi

__all__ = ["GVIResult", "IndexPeaks", "gvi", "gvi_from_subindices"]


@dataclasses.dataclass(frozen=True, eq=False)
class IndexPeaks:
    """Largest value of each index curve and where it occurs.

    Attributes
    ----------
    names : tuple of str
    freq_hz, value : ndarray, shape (len(names),)
    """

    names: tuple[str, ...]
    freq_hz: np.ndarray
    value: np.ndarray


@dataclasses.dataclass(frozen=True, eq=False)
class GVIResult:
    """GVI and its sub-indices per frequency.

    Attributes
    ----------
    freq_hz : ndarray, shape (nf,)
        Frequencies (Hz).
    cvi, hvi, vvi, fvi : ndarray, shape (nf,)
        Sub-indices (weighted acceleration, ``units``).
    gvi : ndarray, shape (nf,)
        ``c . (cvi, hvi, vvi, fvi)`` with ``weights``.
    weights : GVIWeights
    envelope : Envelope
        Max/min over the whole weight simplex (the max/min sub-index).
    bounded : Envelope or None
        Max/min over the bounded weight set, when one was given.
    convention : {"amplitude", "rms"}
    units : str
        Unit of the indices (e.g. ``"m/s^2/N"`` per unit hub force), ``""`` if unknown.
    multi_axis_cvi : bool
        Whether the CVI is the multi-axis form.
    c_col, c_cyc : float or None
        Grip weights of the HVI (``None`` when built from given sub-indices).
    absent : tuple of str
        Sub-indices without signals (allowed with a zero weight): zero curves, left
        out of the robust envelope.
    weighting_names : tuple of str
        Weightings of (seat_z, seat_xy, hand, eye, foot); empty when built from sub-indices.
    """

    freq_hz: np.ndarray
    cvi: np.ndarray
    hvi: np.ndarray
    vvi: np.ndarray
    fvi: np.ndarray
    gvi: np.ndarray
    weights: GVIWeights
    envelope: Envelope
    bounded: Envelope | None = None
    convention: str = "amplitude"
    units: str = ""
    multi_axis_cvi: bool = False
    c_col: float | None = None
    c_cyc: float | None = None
    weighting_names: tuple[str, ...] = ()
    absent: tuple[str, ...] = ()

    def __post_init__(self):
        for key in ("freq_hz", "cvi", "hvi", "vvi", "fvi", "gvi"):
            arr = np.array(getattr(self, key), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)

    # -- views -------------------------------------------------------------------------
    @property
    def subindices(self) -> np.ndarray:
        """(4, nf) array in ``SUBINDEX_NAMES`` order (cvi, hvi, vvi, fvi)."""
        return np.vstack([self.cvi, self.hvi, self.vvi, self.fvi])

    @property
    def conventional(self) -> np.ndarray:
        """Conventional index (``cC = 1``): the CVI, shape (nf,)."""
        return self.cvi

    @property
    def gvi_max(self) -> np.ndarray:
        """Upper robust envelope over the simplex (the largest sub-index), (nf,)."""
        return self.envelope.upper

    @property
    def gvi_min(self) -> np.ndarray:
        """Lower robust envelope over the simplex (the smallest sub-index), (nf,)."""
        return self.envelope.lower

    @property
    def max_by(self) -> np.ndarray:
        """Name of the sub-index setting ``gvi_max`` per frequency, (nf,) str."""
        return self.envelope.upper_by

    @property
    def min_by(self) -> np.ndarray:
        """Name of the sub-index setting ``gvi_min`` per frequency, (nf,) str."""
        return self.envelope.lower_by

    def quantity_names(self) -> tuple[str, ...]:
        """Names :meth:`get` accepts."""
        names = SUBINDEX_NAMES + ("gvi", "gvi_max", "gvi_min")
        return names + (("bounded_max", "bounded_min") if self.bounded is not None else ())

    def get(self, name: str) -> np.ndarray:
        """One curve by name (``cvi ... gvi gvi_max gvi_min bounded_max bounded_min``)."""
        table = {"gvi_max": self.gvi_max, "gvi_min": self.gvi_min}
        if self.bounded is not None:
            table.update(bounded_max=self.bounded.upper, bounded_min=self.bounded.lower)
        if name in table:
            return table[name]
        if name in SUBINDEX_NAMES + ("gvi",):
            return getattr(self, name)
        raise unknown_name("index", name, self.quantity_names(), where="GVIResult")

    def peaks(self) -> IndexPeaks:
        """Peak value and frequency of every curve of :meth:`quantity_names`."""
        names = self.quantity_names()
        curves = [self.get(n) for n in names]
        idx = [int(np.argmax(c)) for c in curves]
        return IndexPeaks(names, self.freq_hz[idx],
                          np.array([c[i] for c, i in zip(curves, idx, strict=True)]))



def gvi_from_subindices(freq_hz, cvi, hvi, vvi, fvi, *, weights=None,
                        bounds: WeightBounds | None = None, envelope_method: str = "greedy",
                        convention: str = "amplitude", units: str = "", **info) -> GVIResult:
    """Combine given sub-index curves (measured, or computed elsewhere) into a GVIResult.

    Parameters
    ----------
    freq_hz : array_like, shape (nf,)
    cvi, hvi, vvi, fvi : array_like, shape (nf,)
        Non-negative sub-indices, already in the stated ``convention``.
    weights : GVIWeights or mapping or 4 numbers, optional
        Default 1/4 each.
    bounds : WeightBounds, optional
        Adds the bounded-weight envelope.
    envelope_method : {"greedy", "linprog"}
    convention, units : str
        Recorded in the result (no scaling is applied here).
    **info
        ``multi_axis_cvi``, ``c_col``, ``c_cyc``, ``weighting_names`` (recorded);
        ``absent``: names of sub-indices without signals (zero weight), left out of
        the robust envelope.

    Raises
    ------
    DimensionError
        Curves whose length is not nf.
    ValidationError
        Negative sub-indices, invalid weights or bounds.

    Examples
    --------
    >>> from masst.indices import gvi_from_subindices
    >>> r = gvi_from_subindices([25.0], [0.4], [0.2], [0.8], [0.6])
    >>> round(float(r.gvi[0]), 12), r.max_by.tolist()
    (0.5, ['vvi'])
    """
    f = as_freq(freq_hz)
    convention_factor(convention)  # validates the name
    subs = []
    for name, curve in zip(SUBINDEX_NAMES, (cvi, hvi, vvi, fvi), strict=True):
        arr = np.atleast_1d(np.asarray(curve, dtype=float))
        if arr.shape != f.shape:
            raise DimensionError(f"sub-index {name} has shape {arr.shape} but should be "
                                 f"{f.shape} (one value per frequency)")
        if not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise ValidationError(f"sub-index {name} must be finite and non-negative")
        subs.append(arr)
    v = np.vstack(subs)
    w = GVIWeights.from_any(weights)
    if bounds is not None and not isinstance(bounds, WeightBounds):
        raise ValidationError(f"bounds must be a WeightBounds, found {type(bounds).__name__}")
    bounded = None if bounds is None else bounded_envelope(v, bounds, envelope_method)
    absent = tuple(info.pop("absent", ()))
    unknown = set(info) - {"multi_axis_cvi", "c_col", "c_cyc", "weighting_names"}
    if unknown:
        raise ValidationError(f"gvi_from_subindices: unknown arguments {sorted(unknown)}")
    present = [n not in absent for n in SUBINDEX_NAMES]
    return GVIResult(f, *subs, w.as_array() @ v, w, simplex_envelope(v, present), bounded,
                     convention, units, **info, absent=absent)


def gvi(freq_hz, *, seat_z, hand_col, hand_cyc, eye_z, foot, seat_x=None, seat_y=None,
        weights=None, bounds: WeightBounds | None = None, c_col: float = 0.5,
        c_cyc: float | None = None, weightings: IndexWeightings | None = None,
        convention: str = "amplitude", direction_factors=(1.4, 1.4, 1.0),
        foot_factors=None, envelope_method: str = "greedy", units: str = "") -> GVIResult:
    """GVI and sub-indices from complex acceleration responses (the primary API).

    Parameters
    ----------
    freq_hz : array_like, shape (nf,)
        Frequencies (Hz).
    seat_z : array_like of complex, shape (nf,)
        Seat (pilot-cushion interface) vertical acceleration.
    hand_col, hand_cyc : array_like of complex, shape (k, nf) or (nf,)
        Hand accelerations on the collective and cyclic grips (k = 1..3 components).
        Either may be ``None`` when its grip weight is 0.
    eye_z : array_like of complex, shape (nf,)
        Eye vertical acceleration.
    foot : array_like of complex, shape (k, nf) or (nf,)
        Foot acceleration components (the vertical one alone for seed 003 Eq. 11).

        ``seat_z``, ``eye_z``, ``foot`` (or both grips) may be ``None`` when the
        weight of their sub-index is 0 (and, with ``bounds``, its upper bound): that
        sub-index is then zero and left out of the robust envelope.
    seat_x, seat_y : array_like of complex, shape (nf,), optional
        Both given: multi-axis CVI (Wd on x, y with kx = ky = 1.4).
    weights : GVIWeights or mapping or 4 numbers, optional
        Contribution weights (default 1/4 each; ``GVIWeights.conventional()`` for cC = 1).
    bounds : WeightBounds, optional
        Adds the bounded-weight envelope.
    c_col, c_cyc : float
        HVI grip weights (default 1/2 each).
    weightings : IndexWeightings, optional
        Weightings per site (replace ``eye`` with your own curve here).
    convention : {"amplitude", "rms"}
        Amplitudes (default, as in seed 003) or tonal RMS (amplitude / sqrt(2)).
    direction_factors : (kx, ky, kz)
    foot_factors : (kx, ky, kz), optional
        Scale the three foot components (x, y, z) first, e.g. the ISO 2631-1 feet
        factors ``FEET_DIRECTION_FACTORS``; default none (the norm of those given).
    envelope_method : {"greedy", "linprog"}
    units : str
        Unit of the indices, recorded (e.g. ``"m/s^2/N"``).

    Returns
    -------
    GVIResult

    Raises
    ------
    DimensionError, NonFiniteError, ValidationError, NameLookupError
        As the sub-index functions and :class:`GVIWeights` do.

    Examples
    --------
    >>> import numpy as np
    >>> from masst.indices import gvi
    >>> f = np.array([5.0, 25.0])
    >>> one = np.ones(2, dtype=complex)
    >>> r = gvi(f, seat_z=one, hand_col=one, hand_cyc=one, eye_z=one, foot=one)
    >>> bool(np.allclose(r.gvi, r.subindices.mean(axis=0)))
    True
    >>> r.max_by.tolist()
    ['cvi', 'vvi']
    """
    w = weightings if weightings is not None else IndexWeightings()
    common = dict(weightings=w, convention=convention)
    absent = _absent_subindices(GVIWeights.from_any(weights), bounds, seat_z=seat_z,
                                hand_col=hand_col, hand_cyc=hand_cyc, eye_z=eye_z, foot=foot)
    nf = as_freq(freq_hz).size
    zero = np.zeros(nf)
    v_c = zero if "cvi" in absent else cvi(freq_hz, seat_z, seat_x, seat_y,
                                           direction_factors=direction_factors, **common)
    v_h = zero if "hvi" in absent else hvi(freq_hz, hand_col, hand_cyc, c_col=c_col,
                                           c_cyc=c_cyc, **common)
    v_v = zero if "vvi" in absent else vvi(freq_hz, eye_z, **common)
    v_f = zero if "fvi" in absent else fvi(freq_hz, foot, direction_factors=foot_factors,
                                           **common)
    c_col = float(c_col)
    return gvi_from_subindices(freq_hz, v_c, v_h, v_v, v_f, weights=weights, bounds=bounds,
                               envelope_method=envelope_method, convention=convention,
                               units=units, multi_axis_cvi=seat_x is not None,
                               c_col=c_col, c_cyc=1.0 - c_col if c_cyc is None else float(c_cyc),
                               weighting_names=w.names(), absent=absent)


def _absent_subindices(weights: GVIWeights, bounds, **signals) -> tuple[str, ...]:
    """Sub-indices without signals: allowed only where their weight (and bound) is zero.

    Their curves are zero and the robust envelope is taken over the others.
    """
    sites = {"cvi": (("seat_z",), "cC"), "hvi": (("hand_col", "hand_cyc"), "cH"),
             "vvi": (("eye_z",), "cV"), "fvi": (("foot",), "cF")}
    absent = []
    for k, (name, (keys, label)) in enumerate(sites.items()):
        c = float(weights.as_array()[k])
        missing = [key for key in keys if signals[key] is None]
        if not missing:
            continue
        if c == 0 and (bounds is None or float(np.asarray(bounds.upper)[k]) == 0):
            absent.append(name)
        elif name != "hvi" or len(missing) == len(keys):
            why = (f"weight {label} = {c:g}" if c != 0 else
                   f"weight bound {label} up to {float(np.asarray(bounds.upper)[k]):g}")
            raise ValidationError(f"{' and '.join(missing)} {'are' if len(missing) > 1 else 'is'} "
                                  f"missing but the {name.upper()} has {why}; give the "
                                  f"signal{'s' if len(missing) > 1 else ''} or set the weight "
                                  f"(and its bound) to 0")
        # one grip missing with cH > 0: hvi() checks that grip's own weight
    return tuple(absent)
