"""Adaptive frequency grids for loop analysis (no public API).

Glossary
--------
omega
    Angular frequency (rad/s), non-negative.
feature
    A pole or zero of the loop; lightly damped ones need grid points within
    their half-power bandwidth ``|Re(lambda)|`` of ``|Im(lambda)|``.
indicator
    A complex scalar per frequency whose phase and log-magnitude must change
    little between neighbouring grid points (``L(jw)`` for a SISO loop,
    ``det(I + H(jw))`` for a MIMO one).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["feature_range", "feature_grid", "refine_grid"]

# Offsets, in half-power bandwidths, of the points placed around each feature:
# dense near the centre, sparse in the skirts (sinh spacing).
_OFFSETS = np.sinh(np.linspace(-np.arcsinh(40.0), np.arcsinh(40.0), 41))
# Factors of the points placed around each real feature.
_REAL_SPAN = np.geomspace(0.5, 2.0, 9)


def feature_range(features: np.ndarray, decades_below: float = 2.0,
                  decades_above: float = 2.0) -> tuple[float, float]:
    """Default ``(omega_lo, omega_hi)`` spanning the features (rad/s).

    Two decades below the smallest and above the largest non-zero feature
    magnitude; ``(1e-2, 1e2)`` when there is none.
    """
    mags = np.abs(np.asarray(features, dtype=complex))
    mags = mags[mags > 0]
    if mags.size == 0:
        return 1e-2, 1e2
    return float(mags.min() * 10.0 ** -decades_below), float(mags.max() * 10.0 ** decades_above)


def feature_grid(features: np.ndarray, omega_lo: float, omega_hi: float,
                 per_decade: int = 40, include_zero: bool = False) -> np.ndarray:
    """Log-spaced grid plus clusters of points around every feature (rad/s).

    Complex features get points at ``|Im| + |Re| * offsets``; real ones at
    ``|lambda| * [0.5 ... 2]``. Only points in ``[omega_lo, omega_hi]`` are kept.
    """
    decades = max(np.log10(omega_hi / omega_lo), 1e-3)
    parts = [np.geomspace(omega_lo, omega_hi, int(np.ceil(per_decade * decades)) + 1)]
    # all features at once (the same operations per point as one at a time)
    lam = np.asarray(features, dtype=complex).ravel()
    mag = np.abs(lam)
    keep = (mag != 0) & np.isfinite(mag)
    lam, mag = lam[keep], mag[keep]
    cplx = np.abs(lam.imag) > 1e-12 * mag
    width = np.maximum(np.abs(lam.real[cplx]), 1e-9 * mag[cplx])
    parts.append((np.abs(lam.imag[cplx])[:, None] + width[:, None] * _OFFSETS).ravel())
    parts.append((mag[~cplx][:, None] * _REAL_SPAN).ravel())
    grid = np.concatenate(parts)
    grid = grid[(grid >= omega_lo) & (grid <= omega_hi)]
    if include_zero:
        grid = np.concatenate([[0.0], grid])
    return np.unique(grid)


def refine_grid(omega: np.ndarray, values: np.ndarray,
                evaluate: Callable[[np.ndarray], np.ndarray],
                indicator: Callable[[np.ndarray], np.ndarray],
                max_angle_deg: float = 5.0, max_dlog: float = 0.05,
                max_iter: int = 16, max_points: int = 200_000,
                floor: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """Insert midpoints until the indicator is resolved between neighbours.

    Intervals whose two ends are both below ``floor`` times the largest
    indicator magnitude on the initial grid are left alone: there the value is
    rounding noise of the evaluation (e.g. far above the last pole of a loop of
    high relative degree), whose phase no grid resolves.

    Parameters
    ----------
    omega : ndarray (nf,)
        Sorted initial grid (rad/s).
    values : ndarray (..., nf)
        Response on the grid, frequency on the last axis.
    evaluate : callable
        ``evaluate(omega_new) -> values_new`` with the same leading axes.
    indicator : callable
        Maps ``values`` to a complex (nf,) array whose phase step must stay
        below ``max_angle_deg`` and log-magnitude step below ``max_dlog``.

    Returns
    -------
    omega, values : ndarray
        The refined grid and the response on it.
    """
    mags = np.abs(indicator(values))
    mags = mags[np.isfinite(mags)]
    noise = floor * float(mags.max()) if mags.size else 0.0
    for _ in range(max_iter):
        ind = indicator(values)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = ind[1:] / ind[:-1]
            dang = np.abs(np.angle(ratio, deg=True))
            dlog = np.abs(np.log(np.abs(ratio)))
        bad = (dang > max_angle_deg) | (dlog > max_dlog)
        bad &= np.isfinite(ind[1:]) & np.isfinite(ind[:-1])
        bad &= (np.abs(ind[1:]) >= noise) | (np.abs(ind[:-1]) >= noise)
        bad &= (omega[1:] - omega[:-1]) > 1e-12 * np.maximum(omega[1:], 1e-300)
        if not bad.any() or omega.size >= max_points:
            break
        lo, hi = omega[:-1][bad], omega[1:][bad]
        mid = np.where(lo > 0, np.sqrt(lo * hi), 0.5 * hi)
        new_vals = evaluate(mid)
        omega = np.concatenate([omega, mid])
        values = np.concatenate([values, new_vals], axis=-1)
        order = np.argsort(omega, kind="stable")
        omega, values = omega[order], values[..., order]
    return omega, values
