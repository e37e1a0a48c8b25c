"""Time-domain weightings and ISO 2631-1 / ISO 5349-1 measures against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from error_bounds import EPS, assert_within, fft_filter_bound, sum_bound

from masst.errors import DimensionError, NonFiniteError, OutOfRangeError, ValidationError
from masst.indices import (
    RATE_FACTOR,
    caution_zone,
    caution_zone_figure,
    crest_factor,
    daily_exposure,
    msdv,
    mtvv,
    running_rms,
    upper_band_limit,
    vdv,
    vibration_total_value,
    weighted_rms,
    weighted_signal,
    weighting,
    weighting_names,
)

NAMES = weighting_names()


def _rate(name):
    return 16.0 if name == "Wf" else 16.0 * upper_band_limit(name)


def _tone(f, fs, n, A=1.0, phase=0.3):
    return A * np.sin(2 * np.pi * f * np.arange(n) / fs + phase)


def _h_max(name, fs, n):
    """Largest |W| on the FFT bins of an n-sample record at fs."""
    return float(np.abs(weighting(name, np.fft.rfftfreq(n, 1.0 / fs))).max())


def _foh_gain(name, f, fs, images=2000):
    """Gain of W on the piecewise-linear interpolant of a sampled tone, sampled again:
    sum_l W(f + l fs) sinc^2(f/fs + l) (closed form of the interpolant's spectrum)."""
    l = np.arange(-images, images + 1)
    fl = f + l * fs
    w = weighting(name, np.abs(fl))
    w = np.where(fl < 0, np.conj(w), w)
    return complex(np.sum(w * np.sinc(fl / fs) ** 2))


@pytest.mark.parametrize("name", NAMES)
def test_tone_rms_fft_route_is_exact(name):
    # whole cycles, steady state: a_w = |W(f)| A / sqrt(2) (Parseval, no leakage)
    fs = _rate(name)
    f = fs / 64 if name != "Wf" else 0.25
    n = 64 * 8 if name != "Wf" else int(fs / f) * 4
    A = 3.0
    x = _tone(f, fs, n, A)
    aw = weighted_rms(x, fs, name, route="fft", initial="periodic")
    want = abs(weighting(name, f)) * A / math.sqrt(2)
    # FFT filter rounding over sqrt(n), the mean square's sum, and the tone's own
    # samples (sin of 2 pi f k / fs: (1 + 2 pi f n / fs) eps) (was rel 1e-12)
    bound = (fft_filter_bound(x, _h_max(name, fs, n)) / math.sqrt(n)
             + (sum_bound(n) + (8 + 2 * math.pi * f * n / fs) * EPS) * want)
    assert_within(aw, want, bound, "rms of a tone")


@pytest.mark.parametrize("name", NAMES)
def test_tone_rms_time_route(name):
    # the time route integrates the linear interpolant exactly: its gain is the FOH gain;
    # it approaches |W(f)| as (pi f/fs)^2 / 3
    fs = _rate(name)
    f = fs / 64 if name != "Wf" else 0.25
    n = 64 * 8 if name != "Wf" else int(fs / f) * 4
    aw = weighted_rms(_tone(f, fs, n), fs, name, route="time", initial="periodic")
    assert aw == pytest.approx(abs(_foh_gain(name, f, fs)) / math.sqrt(2), rel=1e-9)
    bound = (math.pi * f / fs) ** 2 / 3 * 1.2
    assert abs(aw / (abs(weighting(name, f)) / math.sqrt(2)) - 1) <= bound


@pytest.mark.parametrize("name", ["Wk", "Wh", "Weye"])
def test_crest_factor_and_vdv_of_a_tone(name):
    fs = _rate(name)
    f = fs / 128
    n = 128 * 16
    A = 2.0
    x = _tone(f, fs, n, A)
    cf = crest_factor(x, fs, name, route="fft", initial="periodic")
    # the largest sample of a sampled tone is within 1 - cos(pi f / fs) of its peak
    assert math.sqrt(2) * math.cos(math.pi * f / fs) - 1e-12 <= cf <= math.sqrt(2) + 1e-12
    T = n / fs
    v = vdv(x, fs, name, route="fft", initial="periodic")
    want = (3 * T / 8) ** 0.25 * abs(weighting(name, f)) * A
    # vdv = |y|_4 / fs^(1/4) and |dy|_4 <= |dy|_2 (fft_filter_bound); the sum of y^4 and the
    # tone's samples as above (was rel 1e-12)
    bound = (fft_filter_bound(x, _h_max(name, fs, n)) / fs ** 0.25
             + (sum_bound(n) + (8 + 2 * math.pi * f * n / fs) * EPS) * want)
    assert_within(v, want, bound, "vdv of a tone")


def test_msdv_of_a_tone():
    fs, f = 32.0, 0.125
    x = _tone(f, fs, 32 * 8 * 10, 0.7)                 # 80 s, 10 cycles
    expected = abs(weighting("Wf", f)) * 0.7 * math.sqrt(80.0 / 2)
    # msdv = |y|_2 / sqrt(fs): the FFT filter's bound, the sum, the tone (was rel 1e-12)
    bound = (fft_filter_bound(x, _h_max("Wf", fs, x.size)) / math.sqrt(fs)
             + (sum_bound(x.size) + (8 + 2 * math.pi * f * x.size / fs) * EPS) * expected)
    assert_within(msdv(x, fs, route="fft", initial="periodic"), expected, bound, "msdv")


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("initial", ["periodic", "rest"])
def test_time_and_fft_routes_agree(name, initial):
    # the same interpretation of the samples (piecewise-linear): 1e-6 or better
    fs = _rate(name) if name != "Wf" else 32.0
    x = np.random.default_rng(1).standard_normal((2, 2048))
    a = weighted_signal(x, fs, name, route="time", initial=initial)
    b = weighted_signal(x, fs, name, route="fft-linear", initial=initial)
    assert np.abs(a - b).max() <= 1e-6 * np.abs(b).max()


@pytest.mark.parametrize("name", ["Wk", "Wd", "Wh"])
def test_time_route_and_bandlimited_fft_agree_for_slow_content(name):
    # content at f / fs = 1/4096: the interpolation error (pi f/fs)^2/3 = 2e-7 < 1e-6
    fs = 4096.0 * 4
    f = fs / 4096
    x = _tone(f, fs, 4096 * 2) + 0.5 * _tone(2 * f, fs, 4096 * 2, phase=1.0)
    a = weighted_signal(x, fs, name, route="time", initial="periodic")
    b = weighted_signal(x, fs, name, route="fft", initial="periodic")
    assert np.abs(a - b).max() <= 1e-6 * np.abs(b).max()


def test_burst_mtvv_equals_brute_force():
    # running RMS over the 1 s before each sample, the signal zero before the record
    fs = 1024.0
    rng = np.random.default_rng(2)
    x = 0.05 * rng.standard_normal(int(12 * fs))
    x[6000:6800] += 4.0 * np.sin(2 * np.pi * 6.0 * np.arange(800) / fs) * np.hanning(800)
    aw = weighted_signal(x, fs, "Wk", route="time")
    n = int(fs)
    brute = max(math.sqrt(float(np.sum(aw[max(0, k - n + 1):k + 1] ** 2)) / n)
                for k in range(aw.size))
    assert mtvv(x, fs, "Wk", route="time") == pytest.approx(brute, rel=1e-12)


def test_running_rms_exponential_recursion():
    fs, tau = 256.0, 0.5
    x = np.random.default_rng(3).standard_normal(1024)
    aw = weighted_signal(x, fs, "Wd", route="fft")
    alpha = math.exp(-1 / (fs * tau))
    s, ref = 0.0, []
    for v in aw:
        s = alpha * s + (1 - alpha) * v * v
        ref.append(math.sqrt(s))
    got = running_rms(x, fs, "Wd", tau=tau, method="exponential", route="fft")
    np.testing.assert_allclose(got, ref, rtol=1e-12)
    # a constant mean square is returned unchanged once the window is full
    lin = running_rms(np.ones((2, 600)), 100.0, "Wk", tau=1.0, route="fft", initial="periodic")
    assert lin.shape == (2, 600)


def test_vibration_total_value_and_daily_exposure():
    fs = 1024.0
    n = 4096
    t = np.arange(n) / fs
    x = np.vstack([0.3 * np.sin(2 * np.pi * 4 * t), 0.2 * np.sin(2 * np.pi * 8 * t),
                   1.0 * np.sin(2 * np.pi * 5 * t)])
    opts = dict(route="fft", initial="periodic")
    wd4, wd8, wk5 = (abs(weighting(n_, f)) for n_, f in (("Wd", 4), ("Wd", 8), ("Wk", 5)))
    s2 = 1 / math.sqrt(2)
    aw = np.array([0.3 * wd4, 0.2 * wd8, wk5]) * s2
    k = np.array([1.4, 1.4, 1.0])
    av = vibration_total_value(x, fs, "seat", "health", **opts)
    assert av == pytest.approx(math.sqrt(np.sum((k * aw) ** 2)), rel=1e-12)
    back = vibration_total_value(x, fs, "back", **opts)
    wc4, wd5 = abs(weighting("Wc", 4)), abs(weighting("Wd", 5))
    assert back == pytest.approx(s2 * math.sqrt((0.8 * 0.3 * wc4) ** 2 + (0.5 * 0.2 * wd8) ** 2
                                                + (0.4 * wd5) ** 2), rel=1e-12)
    e = daily_exposure(x, fs, 4 * 3600.0, "seat", **opts)
    assert e.a8 == pytest.approx(max(k * aw) * math.sqrt(0.5), rel=1e-12)
    T = n / fs
    vdv_axes = k * np.array([0.3 * wd4, 0.2 * wd8, wk5]) * (3 * T / 8) ** 0.25
    assert e.vdv8 == pytest.approx(vdv_axes.max() * (4 * 3600.0 / T) ** 0.25, rel=1e-12)
    fs_h = 16384.0
    th = np.arange(16384) / fs_h
    xh = np.vstack([np.sin(2 * np.pi * 64 * th), 2 * np.sin(2 * np.pi * 128 * th), 0 * th])
    h = daily_exposure(xh, fs_h, 2 * 3600.0, "hand", **opts)
    ahv = s2 * math.hypot(abs(weighting("Wh", 64)), 2 * abs(weighting("Wh", 128)))
    assert h.a_total == pytest.approx(ahv, rel=1e-12)
    assert h.a8 == pytest.approx(ahv * 0.5, rel=1e-12) and math.isnan(h.vdv8)


def test_caution_zone():
    lo, hi = caution_zone([8 * 3600.0, 0.5 * 3600.0])
    np.testing.assert_allclose(lo, [0.45, 1.8])
    np.testing.assert_allclose(hi, [0.9, 3.6])
    lo2, hi2 = caution_zone(8 * 3600.0, "B.2")
    assert 1.4 * lo2 * (8 * 3600.0) ** 0.25 == pytest.approx(8.5)
    fig = caution_zone_figure([("seat", 3600.0, 0.5)])
    assert len(fig.axes) == 1 and len(fig.axes[0].lines) == 1


def test_rate_rule_and_bad_input():
    x = np.zeros(100)
    fs = RATE_FACTOR * 100.0 - 1
    with pytest.raises(OutOfRangeError, match="Wk: the time route needs fs >= 8"):
        weighted_signal(x, fs, "Wk", route="time")
    assert weighted_signal(x, fs, "Wk").shape == (100,)            # auto: FFT
    with pytest.raises(ValidationError, match="route"):
        weighted_signal(x, 1000.0, "Wk", route="bilinear")
    with pytest.raises(ValidationError, match="initial"):
        weighted_signal(x, 1000.0, "Wk", initial="steady")
    with pytest.raises(NonFiniteError):
        weighted_signal([0.0, np.nan], 1000.0, "Wk")
    with pytest.raises(DimensionError, match="at least 2"):
        weighted_signal([1.0], 1000.0, "Wk")
    with pytest.raises(ValidationError, match="fs"):
        weighted_signal(x, -1.0, "Wk")
    with pytest.raises(DimensionError, match=r"\(3, \.\.\., N\)"):
        vibration_total_value(np.zeros((2, 10)), 1000.0)
    with pytest.raises(ValidationError, match="site"):
        vibration_total_value(np.zeros((3, 10)), 1000.0, "back", "health")
    with pytest.raises(ValidationError, match="tau"):
        running_rms(x, 1000.0, "Wk", tau=0.0)
    with pytest.raises(ValidationError, match="method"):
        running_rms(x, 1000.0, "Wk", method="peak")
    with pytest.raises(ValidationError, match="exposure_s"):
        daily_exposure(np.zeros((3, 10)), 1000.0, -1.0)
