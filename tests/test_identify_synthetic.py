"""Tests of masst.identify.synthetic: exact simulation and synthetic tests."""

import numpy as np
import pytest
import scipy.signal
from error_bounds import EPS, assert_within, recursion_bound, sum_bound, transfer_bound

from masst import System
from masst.errors import ValidationError
from masst.identify import Seed001, bandpass_filter, frf, simulate, synthetic_run
from masst.identify._kernels import state_recursion


def test_first_order_step_response_closed_form():
    h = System.from_zpk([], [-2.0], 2.0)
    t = np.arange(500) / 100.0
    y = simulate(h, np.ones(500), 100.0)[:, 0]
    # reference: y(t) = 1 - exp(-2 t) for a unit step (ZOH is exact for a step); tolerance:
    # the recursion's accumulated rounding (|a| = exp(-0.02): up to 1 / (1 - a) = 50 steps'
    # worth; its per-step allowance also covers a and b, each within a few eps)
    a = np.exp(-2.0 / 100.0)
    assert_within(y, 1.0 - np.exp(-2.0 * t), recursion_bound([[a]], [[1 - a]], 500, 1.0)
                  + 4 * EPS, "step response")


def test_simulate_matches_scipy_dlsim():
    rng = np.random.default_rng(0)
    h = System.from_zpk([-3.0], [-1 + 10j, -1 - 10j, -5.0], 40.0)
    u = rng.standard_normal(300)
    y = simulate(h, u, 50.0, x0=np.array([0.1, 0.0, -0.2]))
    sysd = scipy.signal.cont2discrete((h.A, h.B, h.C, h.D), 1 / 50.0, method="zoh")
    _, yd, _ = scipy.signal.dlsim(sysd, u, x0=[0.1, 0.0, -0.2])
    # reference: scipy.signal.dlsim of the same ZOH discretisation; tolerance: both
    # recursions' rounding and both discretisations' (expm: c n eps |Ad| per step, the
    # same form), through |C|
    Ad, Bd = sysd[0], sysd[1]
    x_max = float(np.max(np.linalg.norm(scipy.signal.dlsim(
        (Ad, Bd, np.eye(3), np.zeros((3, 1)), 1 / 50.0), u, x0=[0.1, 0.0, -0.2])[1], axis=1)))
    bound = 4 * recursion_bound(Ad, Bd.T * np.abs(u).max(), u.size, x_max,
                                np.linalg.norm(h.C, 2))
    assert_within(y[:, 0], yd[:, 0], bound + 4 * EPS * np.abs(yd[:, 0]), "dlsim")
    static = System.gain([[2.0]])
    np.testing.assert_array_equal(simulate(static, u, 50.0)[:, 0], 2 * u)   # x 2 is exact


def test_kernel_matches_its_python_version():
    rng = np.random.default_rng(1)
    Ad = 0.3 * rng.standard_normal((4, 4))
    Bu = rng.standard_normal((50, 4))
    x0 = rng.standard_normal(4)
    X1, X2 = np.empty((50, 4)), np.empty((50, 4))
    state_recursion(Ad, Bu, x0, X1)
    state_recursion.py_func(Ad, Bu, x0, X2)
    # compiled vs Python (FMA and summation order may differ) and vs numpy's product:
    # each within the recursion's accumulated rounding, twice
    x_max = float(np.linalg.norm(X2, axis=1).max())
    bound = 2 * recursion_bound(Ad, Bu, 50, x_max)
    assert_within(np.linalg.norm(X1 - X2, axis=1), 0.0, bound, "compiled vs Python")
    x = x0.copy()  # plain numpy recursion
    for k in range(50):
        assert_within(np.linalg.norm(X1[k] - x), 0.0, bound[k], f"step {k}")
        x = Ad @ x + Bu[k]


def test_bandpass_filter_gain():
    F = bandpass_filter((0.5, 7.5))
    g = lambda f: abs(F.evaluate(2j * np.pi * f)[0, 0])
    # reference: Butterworth band-pass, |F| = 1/sqrt(2) at both edges, 1 at the centre;
    # tolerance: the design's poles (each within a few eps of its formula) moving |F| by
    # sum |dp_i| / |s - p_i|, plus the evaluation's solve bound
    poles = F.poles()

    def rel(f):
        s = 2j * np.pi * f
        return (np.sum(8 * EPS * np.abs(poles) / np.abs(s - poles))
                + transfer_bound(F.A, F.B, F.C, s, F.D)[0] / g(f))

    assert g(np.sqrt(3.75)) == pytest.approx(1.0, rel=rel(np.sqrt(3.75)))
    assert g(0.5) == pytest.approx(2 ** -0.5, rel=rel(0.5))
    assert g(7.5) == pytest.approx(2 ** -0.5, rel=rel(7.5))
    assert g(30.0) < (7.5 / 30.0) ** 4  # 4th-order roll-off above the band
    with pytest.raises(ValidationError, match="0 < low < high"):
        bandpass_filter((7.5, 0.5))


def test_synthetic_run_with_an_integrator_does_not_drift():
    m = Seed001()
    p = m.from_published(-10.95, 0.34, 0.29, 2.42)
    blk = m.to_system(p, input_units=["m/s^2"], output_units=["rad"])
    ts = synthetic_run(blk, seed=3, duration_s=120.0, rms=1.0)
    a, y = ts["seat_az_true"], ts["collective_true"]
    # scaled to rms 1: the rounding of std's sums (numpy's pairwise summation) twice
    assert np.std(a) == pytest.approx(1.0, rel=4 * sum_bound(a.size))
    # the band-pass zeros at s = 0 cancel the BDFT integrator: no random walk, so the
    # two halves of the record have the same mean and spread
    h1, h2 = y[: y.size // 2], y[y.size // 2:]
    assert abs(h1.mean() - h2.mean()) < 0.1 * np.std(y)
    assert np.std(h1) == pytest.approx(np.std(h2), rel=0.2)
    assert ts.units == ("m/s^2", "rad", "m/s^2", "rad")
    e = frf(ts, "seat_az_true", "collective_true")
    # the samples are exact samples of continuous signals related by H: the estimate
    # follows H up to the records' leakage (< 4 %, see test_identify_spectra)
    assert np.max(np.abs(e.H[0] / m.response(p, e.freq_hz) - 1)) < 0.04


def test_synthetic_run_errors():
    two = System.gain([[1.0, 2.0]])
    with pytest.raises(ValidationError, match="must be SISO"):
        synthetic_run(two)
    h = System.from_zpk([], [-1.0], 1.0)
    with pytest.raises(ValidationError, match=r"has 1 inputs, u has shape \(3, 2\)"):
        simulate(h, np.ones((3, 2)), 10.0)
    with pytest.raises(ValidationError, match="fs_hz must be positive"):
        simulate(h, np.ones(3), 0.0)
    with pytest.raises(ValidationError, match=r"x0 has shape \(2,\), expected \(1,\)"):
        simulate(h, np.ones(3), 10.0, x0=[0.0, 0.0])
