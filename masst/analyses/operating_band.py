"""N_b/rev over the operating rotor-speed band: each index's maximum beside its point value.

Glossary
--------
Omega_0
    Nominal rotor speed (rad/s) of ``analysis.nb_rev``.
speed range
    ``[p_lo, p_hi]`` percent of ``Omega_0`` (``nb_rev.speed_range_pct``, e.g. 97-103 %
    NR), sampled at ``speed_points`` speeds (both ends included, and ``Omega_0``).

At each speed ``Omega`` the model is rebuilt when the rotor speed is an assembly
parameter (``nb_rev.rotor_speed: $rotor_speed``: the rotor's matrices follow the
speed; the components the speed does not reach are reused, through
:func:`masst.assembly.prepared.shared_prepared`), and the indices are evaluated
exactly at ``N_b Omega`` per unit GVI input, and under the hub loads at ``k Omega``
(the load phasors are held fixed). Without a parameter the model is the nominal one
and only the excitation frequency moves.
A mode of the nominal model whose frequency lies in ``N_b [Omega_lo, Omega_hi]`` (or
``k [Omega_lo, Omega_hi]`` for a loaded harmonic ``k``) is flagged: the point value
next to a lightly damped mode is fragile.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["OperatingBand", "operating_band"]

_NAMES = ("cvi", "hvi", "vvi", "fvi", "gvi")


@dataclasses.dataclass(frozen=True, eq=False)
class OperatingBand:
    """Indices versus rotor speed across the operating band.

    Attributes
    ----------
    percent : ndarray, shape (ns,)
        Rotor speeds in % of the nominal one.
    rotor_speed_rad_s : ndarray, shape (ns,)
    names : tuple of str
        ``cvi hvi vvi fvi gvi``.
    unit_values : ndarray, shape (ns, 5)
        Indices at ``N_b Omega`` per unit GVI input.
    load_values : ndarray, shape (ns, 5) or None
        Indices under the hub loads (RSS over the harmonics) at each speed.
    point_unit, point_load : ndarray, shape (5,) (``point_load`` may be None)
        The values at the nominal speed.
    modes_in_band : list of (harmonic, ModeRow)
        Modes of the nominal model inside ``k [Omega_lo, Omega_hi]`` for ``k = N_b`` and
        each loaded harmonic.
    rebuilt : bool
        Whether the model was rebuilt at each speed (rotor speed is a parameter).
    n_blades : int
    """

    percent: np.ndarray
    rotor_speed_rad_s: np.ndarray
    names: tuple
    unit_values: np.ndarray
    load_values: np.ndarray | None
    point_unit: np.ndarray
    point_load: np.ndarray | None
    modes_in_band: list
    rebuilt: bool
    n_blades: int

    def band_max(self, load: bool = False) -> np.ndarray:
        """Maximum of each index over the band (per unit input, or under the loads)."""
        v = self.load_values if load else self.unit_values
        return v.max(axis=0)

    def at_max(self, load: bool = False) -> np.ndarray:
        """Rotor speed (% of nominal) where each index is largest."""
        v = self.load_values if load else self.unit_values
        return self.percent[np.argmax(v, axis=0)]



def operating_band(asm, model, harmonic, band_indices, modes) -> OperatingBand:
    """Evaluate the configured rotor-speed band (``analysis.nb_rev.speed_range_pct``).

    Parameters
    ----------
    asm : Assembly
    model : System
        The nominal model (built from ``asm``).
    harmonic : HarmonicGVIResult or None
        Indices under the hub loads at the nominal speed (None: no loads configured).
    band_indices : callable ``(models, rotor_hz) -> (unit, load)``
        The indices ``cvi hvi vvi fvi gvi`` of each model at its rotor speed (rev/s):
        per unit GVI input at ``N_b Omega``, shape (ns, 5), and under the hub loads,
        (ns, 5) or None (:func:`masst.analyses.gvi.band_indices`).
    modes : callable ``(model, f_max_hz, bands=[(lo, hi), ...]) -> list of ModeRow``
        The modes up to ``f_max_hz``; those outside the bands (Hz) may be left out
        (:func:`masst.analyses.modes.modes_table`).

    Returns
    -------
    OperatingBand
    """
    nb = asm.analysis.nb_rev
    lo, hi = nb.speed_range_pct
    pct = np.unique(np.concatenate([np.linspace(lo, hi, nb.speed_points), [100.0]]))
    speeds = nb.rotor_speed_rad_s * pct / 100.0
    params = dict(model.metadata.get("parameters_si", {}))
    rebuilt = nb.parameter is not None
    if rebuilt:
        # only the components the rotor speed reaches are rebuilt at each speed
        from ..assembly.prepared import shared_prepared

        prepared = shared_prepared(asm)
    models = [prepared.build(asm, **{**params, nb.parameter: float(om)})
              if rebuilt and p != 100.0 else model for p, om in zip(pct, speeds, strict=True)]
    unit_vals, load_vals = band_indices(models, speeds / (2 * np.pi))
    if harmonic is None:
        load_vals = None
    i0 = int(np.flatnonzero(pct == 100.0)[0])
    harmonics = sorted({nb.n_blades} | set(() if harmonic is None else
                                           (int(k) for k in harmonic.harmonics)))
    f_top = max(harmonics) * speeds.max() / (2 * np.pi)
    bands = [(k * speeds.min() / (2 * np.pi), k * speeds.max() / (2 * np.pi)) for k in harmonics]
    flagged = []
    from ..core.blas import single_blas_thread

    with single_blas_thread():   # one small eigenproblem: BLAS threads only contend
        rows = modes(model, 1.01 * f_top, bands=bands)   # only the rows in a band
    for row in rows:
        if not row.oscillatory:
            continue
        for k, (f_lo, f_hi) in zip(harmonics, bands, strict=True):
            if f_lo <= row.freq_hz <= f_hi:
                flagged.append((k, row))
    return OperatingBand(pct, speeds, _NAMES, unit_vals, load_vals, unit_vals[i0],
                         None if load_vals is None else load_vals[i0], flagged, rebuilt,
                         nb.n_blades)
