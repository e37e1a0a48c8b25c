"""Synthetic identification tests: a known block under band-limited white noise.

Used to plan a test (record length, noise, band) and to check the whole chain
(spectra, fit, uncertainties) against a block whose parameters are known.

Glossary
--------
F(s)
    Continuous Butterworth band-pass shaping white noise into the excitation
    (e.g. seat vertical acceleration), unit gain in the pass band.
H(s)
    The block under test (e.g. a BDFT), SISO.

Notes
-----
The excitation generator is part of the simulated continuous system: white
noise ``w``, held constant over each sample (ZOH), drives ``F``, whose output
is the excitation ``a``, which drives ``H``. The cascade is discretised exactly
for a ZOH input (:func:`scipy.signal.cont2discrete`), so the samples of ``a``
and of the response are exact samples of continuous signals related by
``H(s)``: the FRF between them is ``H(j omega)`` with no discretisation error
(aliasing is negligible: ``F`` rolls off well below ``fs/2``). A ZOH
discretisation of ``H`` alone driven by sampled ``a`` would instead add half a
sample of delay (5 deg at 7.5 Hz and 256 Hz).

A block with an integrator (seed 001 Eq. 2) needs no special care here: the
band-pass ``F`` has zeros at ``s = 0`` which cancel the integrator, so the
response has no drift. Measured rotations do drift (the pilot holds the
collective only within a tolerance); :func:`masst.identify.frf` removes the
mean or a linear trend of every record (``detrend``) and the fit is restricted
to the excited band.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.signal

from ..core.interconnect import interconnect
from ..core.system import System
from ..errors import ValidationError
from ..io.timeseries import TimeSeries

__all__ = ["bandpass_filter", "simulate", "synthetic_run"]


def bandpass_filter(band_hz: tuple[float, float], order: int = 4, *,
                    name: str = "shaper") -> System:
    """Butterworth band-pass ``F(s)`` (input ``w``, output ``a``), unit gain in band.

    ``order`` is the prototype order (``2 order`` poles, ``order`` zeros at 0).

    Examples
    --------
    >>> import numpy as np
    >>> F = bandpass_filter((0.5, 7.5))
    >>> round(float(abs(F.evaluate(2j * np.pi * np.sqrt(0.5 * 7.5))[0, 0])), 9)
    1.0
    """
    lo, hi = (float(b) for b in band_hz)
    if not 0 < lo < hi:
        raise ValidationError(f"bandpass_filter: band_hz must satisfy 0 < low < high, "
                              f"found {band_hz}")
    z, p, k = scipy.signal.butter(order, [2 * math.pi * lo, 2 * math.pi * hi], btype="bandpass",
                                  analog=True, output="zpk")
    return System.from_zpk(z, p, k, inputs=["w"], outputs=["a"], name=name)


def simulate(system: System, u, fs_hz: float, *, x0=None) -> np.ndarray:
    """Response of ``system`` to samples ``u`` held constant over each step (ZOH).

    Exact for a piecewise-constant input (matrix exponential of the augmented
    system, :func:`scipy.signal.cont2discrete`).

    Parameters
    ----------
    system : System
        Continuous-time block with ``m`` inputs and ``p`` outputs.
    u : array_like, shape (n,) or (n, m)
        Input samples.
    fs_hz : float
        Sampling rate (Hz).
    x0 : array_like, shape (n_states,), optional
        Initial state (default 0).

    Returns
    -------
    ndarray, shape (n, p)
        Output samples.

    Examples
    --------
    A first-order lag ``1/(s + 1)`` under a unit step settles to 1:

    >>> h = System.from_zpk([], [-1.0], 1.0)
    >>> y = simulate(h, np.ones(2001), 100.0)
    >>> round(float(y[-1, 0]), 6), round(float(y[100, 0]), 6)
    (1.0, 0.632121)
    """
    u = np.asarray(u, dtype=float)
    u = u[:, None] if u.ndim == 1 else u
    if u.ndim != 2 or u.shape[1] != system.n_inputs:
        raise ValidationError(f"simulate: system {system.name!r} has {system.n_inputs} inputs, "
                              f"u has shape {u.shape}")
    if not fs_hz > 0:
        raise ValidationError(f"simulate: fs_hz must be positive, found {fs_hz!r}")
    n = system.n_states
    if n == 0:
        return u @ np.asarray(system.D).T
    Ad, Bd, Cd, Dd, _ = scipy.signal.cont2discrete(
        (system.A, system.B, system.C, system.D), 1.0 / fs_hz, method="zoh")
    x = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float)
    if x.shape != (n,):
        raise ValidationError(f"simulate: x0 has shape {x.shape}, expected ({n},)")
    from ._kernels import state_recursion  # numba: imported on first use

    X = np.empty((u.shape[0], n))
    state_recursion(np.ascontiguousarray(Ad), np.ascontiguousarray(u @ Bd.T), x, X)
    return X @ Cd.T + u @ Dd.T


def synthetic_run(block: System, *, fs_hz: float = 256.0, duration_s: float = 60.0,
                  band_hz: tuple[float, float] = (0.5, 7.5), rms: float = 1.0,
                  input_noise_rms: float = 0.0, output_noise_rms: float = 0.0,
                  seed: int | None = None, input_name: str = "seat_az",
                  output_name: str = "collective", warmup_s: float = 10.0,
                  filter_order: int = 4, run: str = "run1") -> TimeSeries:
    """A simulated test: band-limited white-noise excitation through ``block``.

    Parameters
    ----------
    block : System
        SISO block under test (input unit: the excitation's).
    fs_hz, duration_s : float
        Sampling rate (Hz) and length of the record kept (s).
    band_hz : (float, float)
        Pass band of the excitation (Hz).
    rms : float
        RMS of the excitation (its unit, e.g. m/s^2).
    input_noise_rms, output_noise_rms : float
        RMS of white Gaussian measurement noise added to the recorded input and
        output (over the whole band 0 to fs/2).
    seed : int, optional
        Seed of :func:`numpy.random.default_rng` (white noise, then the input
        noise, then the output noise).
    warmup_s : float
        Simulated time discarded before the record (start transient).

    Returns
    -------
    TimeSeries
        Channels ``input_name`` and ``output_name`` with the block's units, and
        the noise-free ``<name>_true`` of both.
    """
    if block.n_inputs != 1 or block.n_outputs != 1:
        raise ValidationError(f"synthetic_run: block {block.name!r} must be SISO, found "
                              f"{block.n_outputs} x {block.n_inputs}")
    F = bandpass_filter(band_hz, filter_order, name="shaper")
    H = block.replace(name="block", inputs=["u"], outputs=["y"], input_units=[""],
                      output_units=[""])
    cascade = interconnect([F, H], [("shaper.a", "block.u")], inputs=["shaper.w"],
                           outputs=["shaper.a", "block.y"], name="synthetic")
    rng = np.random.default_rng(seed)
    n_keep = int(round(duration_s * fs_hz))
    n_warm = int(round(warmup_s * fs_hz))
    w = rng.standard_normal(n_keep + n_warm)
    y = simulate(cascade, w, fs_hz)[n_warm:]
    scale = rms / np.std(y[:, 0])
    a_true, r_true = y[:, 0] * scale, y[:, 1] * scale
    a_meas = a_true + input_noise_rms * rng.standard_normal(n_keep)
    r_meas = r_true + output_noise_rms * rng.standard_normal(n_keep)
    u_unit, y_unit = block.input_units[0], block.output_units[0]
    return TimeSeries(fs_hz, [input_name, output_name, f"{input_name}_true",
                              f"{output_name}_true"],
                      np.stack([a_meas, r_meas, a_true, r_true], axis=1),
                      [u_unit, y_unit, u_unit, y_unit], run=run,
                      metadata={"synthetic": True, "block": block.name, "seed": seed,
                                "band_hz": list(band_hz), "rms": rms,
                                "input_noise_rms": input_noise_rms,
                                "output_noise_rms": output_noise_rms})
