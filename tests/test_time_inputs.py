"""Input time histories: steps, pulses, rotor harmonics, random loads, measured series."""

from __future__ import annotations

import numpy as np
import pytest
from error_bounds import C_LAPACK, EPS, assert_within, sum_bound

import masst
from masst.errors import DimensionError, NameLookupError, OutOfRangeError, ValidationError
from masst.identify import TimeSeries
from masst.timedomain import (
    harmonic_initial_state,
    harmonic_load,
    hub_load_harmonics,
    pulse,
    random_load,
    series_input,
    step,
)


def test_step_and_pulse():
    t = np.linspace(0, 1, 11)
    np.testing.assert_array_equal(step(t, 3.0, 0.5), np.where(t >= 0.5, 3.0, 0.0))
    # the same elementwise IEEE operations (no library function): bit-equal
    np.testing.assert_array_equal(step(t, 1.0, 0.2, rise_s=0.4), np.clip((t - 0.2) / 0.4, 0, 1))
    p = pulse(t, 2.0, 0.3, 0.2)
    np.testing.assert_array_equal(p, np.where((t >= 0.3) & (t < 0.5 - 1e-12), 2.0, 0.0))
    with pytest.raises(ValidationError, match="rise_s"):
        step(t, 1.0, 0.0, rise_s=-1.0)
    with pytest.raises(ValidationError, match="duration_s"):
        pulse(t, 1.0, 0.0, 0.0)


def test_harmonic_load_phasors():
    t = np.linspace(0, 0.4, 101)
    F = [1000 * np.exp(0.5j), 200 * np.exp(-2.0j)]
    f = harmonic_load(t, 5.5, [5, 10], F)
    ref = (1000 * np.cos(2 * np.pi * 27.5 * t + 0.5) + 200 * np.cos(2 * np.pi * 55 * t - 2.0))
    # each phase 2 pi f t errs by 4 eps |2 pi f t| on either side (products, the exp's and
    # cos' argument), the phasor product and the sum by 8 eps |F_k|
    bound = sum(abs(a) * (8 * EPS * 2 * np.pi * fk * t + 8 * EPS) for a, fk in zip(F, (27.5, 55), strict=True))
    assert_within(f, ref, bound, "harmonic_load")
    with pytest.raises(DimensionError, match="amplitudes"):
        harmonic_load(t, 5.5, [5, 10], [1.0])
    with pytest.raises(ValidationError, match="integers"):
        harmonic_load(t, 5.5, [5.5], [1.0])


def test_hub_load_harmonics_of_the_reference():
    asm = masst.load_assembly(masst.assemblies_dir() / "reference_helicopter.yaml")
    rotor_hz, h, loads = hub_load_harmonics(asm)
    # 330 rpm as rad/s (repr digits of the float) over 2 pi: 4 roundings
    assert rotor_hz == pytest.approx(34.55751918948772 / (2 * np.pi), rel=4 * EPS, abs=0)
    assert h.tolist() == [5, 10]
    np.testing.assert_array_equal(loads["hub_fz"], [2000.0, 500.0])
    minimal = masst.load_assembly(masst.assemblies_dir() / "minimal.yaml")
    with pytest.raises(ValidationError, match="hub-load spectrum"):
        hub_load_harmonics(minimal)


def test_random_load_psd():
    fs, n = 512.0, 2 ** 16
    t = np.arange(n) / fs
    x = random_load(t, lambda f: 1e4 / f, (2.0, 40.0), seed=3)
    X = np.fft.rfft(x)
    f = np.fft.rfftfreq(n, 1 / fs)
    S = 2 * np.abs(X) ** 2 / (n * fs)                     # one-sided periodogram
    band = (f >= 2.0) & (f < 40.0)
    # irfft then rfft: each errs normwise by c log2(n) eps sqrt(n) |x|_2 (Higham 2002,
    # Thm 24.2; numpy's unnormalized transforms), which bounds every bin; building a bin
    # (sqrt, exp, products) and the periodogram add 8 eps relative to |X_k|
    dX = 2 * C_LAPACK * np.log2(n) * EPS * np.sqrt(n) * np.linalg.norm(x)
    rel = 2 * dX / np.abs(X[band]) + 16 * EPS                     # about 2e-11 (was 1e-9)
    assert_within(S[band], 1e4 / f[band], rel * 1e4 / f[band], "in-band periodogram")
    assert np.abs(S[~band]).max() <= 2 * dX ** 2 / (n * fs)        # empty bins: rounding only
    # Parseval: x's relative error 2 c log2(n) eps, doubled by the square; both means'
    # pairwise sums (about 1.4e-13 relative; was 1e-12)
    nb = int(band.sum())
    rel = 4 * C_LAPACK * np.log2(n) * EPS + sum_bound(n) + sum_bound(nb) + 8 * EPS
    assert np.mean(x ** 2) == pytest.approx(np.sum(1e4 / f[band]) * fs / n, rel=rel, abs=0)
    np.testing.assert_array_equal(random_load(t, 1.0, (1, 5), seed=3),
                                  random_load(t, 1.0, (1, 5), seed=3))
    table = random_load(t, ([0.0, 100.0], [2.0, 2.0]), (1.0, 5.0), seed=1)
    # the constant table interpolates exactly; 512 bins of 1/128 Hz: the same bound
    rel = 4 * C_LAPACK * np.log2(n) * EPS + sum_bound(n) + 8 * EPS
    assert np.mean(table ** 2) == pytest.approx(2.0 * 4.0, rel=rel, abs=0)
    with pytest.raises(OutOfRangeError, match="fs/2"):
        random_load(t, 1.0, (1.0, 300.0))
    with pytest.raises(ValidationError, match="uniformly"):
        random_load(np.array([0.0, 1.0, 3.0, 4.0, 5.0]), 1.0, (0.0, 0.1))


def test_series_input():
    ts = TimeSeries(10.0, ["f"], np.arange(11.0)[:, None], ["N"], t0_s=1.0)
    # linear interpolation: the time offsets' rounding (2 eps |t|) times the slope 10 N/s,
    # plus 2 eps of the values (10 N)
    np.testing.assert_allclose(series_input([1.0, 1.05, 2.0], ts, "f"), [0.0, 0.5, 10.0],
                               rtol=0, atol=10 * 2 * EPS * 2.0 + 2 * EPS * 10)
    with pytest.raises(OutOfRangeError, match="covers"):
        series_input([0.0, 1.0], ts, "f")
    with pytest.raises(NameLookupError):
        series_input([1.0, 2.0], ts, "g")


def test_harmonic_initial_state_is_steady():
    # a damped oscillator started from it stays on the steady response (no transient)
    osc = masst.System([[0, 1], [-400.0, -4.0]], [[0], [1]], [[1, 0]], [[0]], inputs=["f"],
                       outputs=["x"], name="osc")
    t = np.arange(4001) / 2000.0
    F = 3.0 * np.exp(0.7j)
    x0 = harmonic_initial_state(osc, 1.5, [2, 3], {"f": [F, 1.0]})
    r = masst.simulate(osc, t, {"f": harmonic_load(t, 1.5, [2, 3], [F, 1.0])}, x0=x0)
    steady = sum((a / (400 - (2 * np.pi * f) ** 2 + 4j * 2 * np.pi * f)
                  * np.exp(2j * np.pi * f * t)).real for a, f in ((F, 3.0), (1.0, 4.5)))
    # the simulation holds the sampled input first-order: a linear interpolant of a tone
    # keeps sinc^2(w h / 2) >= 1 - (w h)^2 / 12 of it, so the steady response errs by
    # (w h)^2 / 12 |F| |G(jw)|, and x0 (the continuous steady state) starts off by as much,
    # decaying: twice that, per harmonic (5.9e-7; the old 1e-5 max|y| = 3.6e-7 sat 1.3x
    # above the measured 2.8e-7), plus c eps per step for the recursion's rounding
    h = t[1] - t[0]
    bound = sum((2 * np.pi * f * h) ** 2 / 6 * abs(a)
                / abs(400 - (2 * np.pi * f) ** 2 + 4j * 2 * np.pi * f) for a, f in ((F, 3.0), (1.0, 4.5)))
    bound += C_LAPACK * 2 * EPS * t.size * np.abs(steady).max()
    np.testing.assert_allclose(r.y[0], steady, rtol=0, atol=bound)
    undamped = masst.System([[0, 1], [-(2 * np.pi) ** 2, 0.0]], [[0], [1]], [[1, 0]], [[0]],
                            inputs=["f"], name="undamped")
    with pytest.raises(ValidationError, match="at a pole"):
        harmonic_initial_state(undamped, 1.0, [1], {"f": [1.0]})
    with pytest.raises(NameLookupError):
        harmonic_initial_state(osc, 1.0, [1], {"g": [1.0]})
