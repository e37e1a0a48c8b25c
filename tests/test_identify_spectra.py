"""Tests of masst.identify.spectra: Welch FRF estimates, H1/H2, coherence, runs."""

import numpy as np
import pytest
import scipy.signal
from error_bounds import EPS, assert_within, welch_bounds

from masst.errors import (
    DimensionError,
    NameLookupError,
    OutOfRangeError,
    UnitError,
    ValidationError,
)
from masst.identify import FRFEstimate, Seed001, TimeSeries, frf, synthetic_run
from masst.identify.spectra import window_bin_correlation


def _hann(n):
    return 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)  # periodic Hann


def _ratio_bound(num, den, d_num, d_den):
    """Bound on ``num / den`` from bounds on each (first order, plus the division)."""
    q = np.abs(num / den)
    return q * (d_num / np.abs(num) + d_den / np.abs(den) + 2 * EPS)

FS = 256.0


@pytest.fixture(scope="module")
def seed001_block():
    """Seed 001 Table 3, NP-01 run 1, as a 3-state block (rad per m/s^2)."""
    m = Seed001()
    p = m.from_published(-10.95, 0.34, 0.29, 2.42)
    return m, p, m.to_system(p, inputs=["seat_az"], outputs=["collective"],
                             input_units=["m/s^2"], output_units=["rad"])


@pytest.fixture(scope="module")
def clean_runs(seed001_block):
    """Three noise-free 120 s runs (measured = true channels)."""
    _, _, blk = seed001_block
    return [synthetic_run(blk, fs_hz=FS, duration_s=120.0, seed=10 + k, run=f"run{k + 1}")
            for k in range(3)]


def _welch_by_hand(x, y, fs, nperseg, noverlap):
    """Welch cross/auto spectra written out with numpy (independent of scipy.signal)."""
    n = np.arange(nperseg)
    w = 0.5 - 0.5 * np.cos(2 * np.pi * n / nperseg)  # periodic Hann
    step = nperseg - noverlap
    starts = range(0, x.size - nperseg + 1, step)
    X = np.array([np.fft.rfft(w * (x[i:i + nperseg] - x[i:i + nperseg].mean())) for i in starts])
    Y = np.array([np.fft.rfft(w * (y[i:i + nperseg] - y[i:i + nperseg].mean())) for i in starts])
    scale = 1.0 / (fs * np.sum(w ** 2))
    Sxy = np.mean(np.conj(X) * Y, axis=0) * scale
    Sxx = np.mean(np.abs(X) ** 2, axis=0) * scale
    Sxy[1:-1] *= 2  # one-sided
    Sxx[1:-1] *= 2
    return np.fft.rfftfreq(nperseg, 1 / fs), Sxx, Sxy, len(starts)


def test_spectra_match_a_welch_written_out_with_numpy():
    rng = np.random.default_rng(1)
    x = rng.standard_normal(5000)
    y = np.convolve(x, [0.5, 0.3, -0.2], mode="same") + 0.1 * rng.standard_normal(5000)
    e = frf(FS, x, y, record_s=2.0, overlap=0.5, band_hz=None)
    f, Sxx, Sxy, nseg = _welch_by_hand(x, y, FS, 512, 256)
    keep = f > 0
    # reference: Welch's method written out above (rfft, periodic Hann, mean removal);
    # tolerances: the FFT rounding bound of each side (welch_bounds), twice
    d_xx, d_xy = (2 * d[keep] for d in welch_bounds(x, y, FS, 512, 256, _hann(512)))
    assert_within(e.freq_hz, f[keep], 4 * EPS * f[keep], "frequencies")   # k fs / n
    assert_within(e.Sxx, Sxx[keep], d_xx, "Sxx")
    assert_within(e.Sxy[0], Sxy[keep], d_xy, "Sxy")
    assert_within(e.H[0], Sxy[keep] / Sxx[keep], _ratio_bound(Sxy[keep], Sxx[keep], d_xy, d_xx),
                  "H1")
    assert e.n_averages == nseg == 18
    # record/overlap bookkeeping: (5000 - 256) // 256 records
    assert e.n_averages_runs == (18,)


def test_gain_is_recovered_exactly_with_unit_coherence():
    rng = np.random.default_rng(2)
    x = rng.standard_normal(4096)
    e = frf(FS, x, np.stack([-3 * x, 0.5 * x], 1), record_s=1.0, band_hz=(2.0, 50.0),
            output_names=["a", "b"])
    # closed form: y = k x gives H = k and gamma^2 = 1 at every frequency, to the FFT
    # rounding of Sxy and Sxx (welch_bounds; Syy likewise for the coherence)
    f = np.fft.rfftfreq(256, 1 / FS)
    band = (f >= 2.0) & (f <= 50.0)
    d_xx, _ = welch_bounds(x, x, FS, 256, 128, _hann(256))
    Sxx = e.Sxx                                    # in the band already
    for row, k in ((0, -3.0), (1, 0.5)):
        _, d_xy = welch_bounds(x, k * x, FS, 256, 128, _hann(256))
        rel = (d_xy[band] / (abs(k) * Sxx) + d_xx[band] / Sxx + 2 * EPS)
        assert_within(e.H[row], k, abs(k) * rel, f"H = {k}")
        # |Sxy|^2 / (Sxx Syy): twice Sxy's and once each of Sxx's and Syy's relative bounds
        assert_within(e.coherence[row], 1.0, 2 * rel + 2 * d_xx[band] / Sxx + 4 * EPS,
                      "coherence")
    assert e.freq_hz[0] == 2.0 and e.freq_hz[-1] == 50.0
    b = e.select("b")
    assert b.outputs == ("b",) and b.H.shape == (1, e.freq_hz.size)
    np.testing.assert_array_equal(e.select(1).H, b.H)   # a selection: the same numbers
    e2 = frf(FS, x, -3 * x, record_s=1.0, band_hz=(2.0, 50.0), estimator="H2")
    _, d_xy = welch_bounds(x, -3 * x, FS, 256, 128, _hann(256))
    d_yy, _ = welch_bounds(-3 * x, -3 * x, FS, 256, 128, _hann(256))
    rel = d_yy[band] / (9 * Sxx) + d_xy[band] / (3 * Sxx) + 2 * EPS   # H2 = Syy / Syx
    assert_within(e2.H[0], -3.0, 3 * rel, "H2")  # H2 = H1 without noise


def test_noise_free_estimate_follows_the_block(seed001_block, clean_runs):
    m, p, _ = seed001_block
    e = frf(clean_runs, "seat_az", "collective")
    H = m.response(p, e.freq_hz)
    # reference: seed 001 Eq. 2 evaluated directly. Without noise only the leakage of
    # the 10 s Hann records separates the two (response from before a record's start,
    # and the resolution bias ~(B_e / B_r)^2 / 3 ~ 0.4 % at the peak, B_e = 0.15 Hz,
    # B_r = 2 xi f0 = 1.4 Hz); 0.5 % rms observed, up to 3 % at the 0.5 Hz band edge
    # where the excitation rolls off
    err = np.abs(e.H[0] / H - 1)
    inner = e.freq_hz > 0.55
    assert np.sqrt(np.mean(err[inner] ** 2)) < 0.01
    assert err[inner].max() < 0.015 and err.max() < 0.04
    assert e.coherence.min() > 0.98
    assert e.runs == ("run1", "run2", "run3") and e.n_averages == 69
    assert e.input_unit == "m/s^2" and e.output_units == ("rad",)


def test_runs_average_spectra_not_frfs(clean_runs):
    rng = np.random.default_rng(3)
    runs = [TimeSeries(r.fs_hz, r.channels, r.data + 0.002 * rng.standard_normal(r.data.shape),
                       r.units, run=r.run) for r in clean_runs[:2]]
    short = TimeSeries(runs[1].fs_hz, runs[1].channels, runs[1].data[:7680], runs[1].units,
                       run="short")
    e = frf([runs[0], short], "seat_az", "collective")
    e1 = frf(runs[0], "seat_az", "collective")
    e2 = frf(short, "seat_az", "collective")
    n1, n2 = e1.n_averages, e2.n_averages
    # 120 s: (30720 - 1280) // 1280 = 23 records; 30 s: (7680 - 1280) // 1280 = 5
    assert (n1, n2) == (23, 5) and e.n_averages_runs == (23, 5)
    # reference: the pooled Welch average, spectra weighted by their record counts
    Sxx = (n1 * e1.Sxx + n2 * e2.Sxx) / (n1 + n2)
    Sxy = (n1 * e1.Sxy + n2 * e2.Sxy) / (n1 + n2)
    # the same records' spectra summed in another order: n eps times the sum of |terms|,
    # and sum |X_k||Y_k| <= sqrt(Sxx Syy) (Cauchy-Schwarz): relative 2 n eps / sqrt(coh)
    rel = 2 * (n1 + n2) * EPS * (1 / np.sqrt(e.coherence) + 1) + 4 * EPS
    assert_within(e.H, Sxy / Sxx, rel * np.abs(e.H), "pooled H")
    # each run's own estimate, as alone (the FFTs batched differently: both FFT bounds)
    f = np.fft.rfftfreq(2560, 1 / FS)
    band = (f >= 0.5) & (f <= 7.5)
    for k, (ts, ek) in enumerate(((runs[0], e1), (short, e2))):
        d_xx, d_xy = welch_bounds(ts["seat_az"], ts["collective"], FS, 2560, 1280, _hann(2560))
        assert_within(e.H_runs[k], ek.H,
                      2 * _ratio_bound(ek.Sxy[0], ek.Sxx, d_xy[band], d_xx[band]), "run's H")
    assert not np.allclose(e.H, 0.5 * (e1.H + e2.H), rtol=1e-6)


def _weighted_mean_ratio(est, ref, e):
    """Mean of ``est/ref - 1`` weighted by 1/(random error)^2, and its standard error.

    The standard error ``sqrt(kappa / sum 1/eps^2)`` uses the normalised random error
    ``eps`` of Bendat & Piersol Eq. 9.73 and the bin correlation kappa of the window.
    """
    eps2 = e.random_error()[0] ** 2
    w = 1.0 / eps2
    mean = np.sum(w * (est / ref - 1.0)) / np.sum(w)
    return mean, np.sqrt(e.bin_correlation / np.sum(w))


@pytest.fixture(scope="module")
def response_rms(seed001_block):
    _, _, blk = seed001_block
    return np.std(synthetic_run(blk, fs_hz=FS, duration_s=20.0, seed=0)["collective"])


def test_h1_unbiased_and_h2_biased_under_output_noise(seed001_block, response_rms):
    m, p, blk = seed001_block
    sn = 2.0 * response_rms  # white output noise over 0..fs/2
    runs = [synthetic_run(blk, fs_hz=FS, duration_s=120.0, seed=20 + k, output_noise_rms=sn,
                          run=f"r{k}") for k in range(3)]
    e1 = frf(runs, "seat_az", "collective", estimator="H1")
    e2 = frf(runs, "seat_az", "collective", estimator="H2")
    true = frf(runs, "seat_az", "collective_true")
    H = m.response(p, e1.freq_hz)
    assert 0.4 < float(np.median(e1.coherence)) < 0.7
    # reference: E[H1] = H (Bendat & Piersol §9.1.3): zero mean error within 4 sigma
    mean1, se = _weighted_mean_ratio(e1.H[0], H, e1)
    assert abs(mean1) < 4 * se and se < 0.02
    # H2 is biased high: E[H2] = H (1 + S_nn / (|H|^2 S_xx)), with the one-sided
    # density of white noise S_nn = 2 sn^2 / fs and S_xx of the excitation
    bias2 = 1.0 + (2 * sn ** 2 / FS) / (np.abs(true.H[0]) ** 2 * true.Sxx)
    assert np.mean(np.abs(e2.H[0] / H)) > 3.0  # the bias (mean of bias2 ~ 6.7)
    mean2, _ = _weighted_mean_ratio(e2.H[0], H * bias2, e1)
    assert abs(mean2) < 0.1  # the predicted bias explains it within 10 %
    # gamma^2 = |H1 / H2| holds exactly for the estimates
    # (|Sxy|^2 / (Sxx Syy) either way: a handful of roundings)
    np.testing.assert_allclose(np.abs(e1.H / e2.H), e1.coherence, rtol=16 * EPS)


def test_h2_unbiased_and_h1_biased_under_input_noise(seed001_block):
    m, p, blk = seed001_block
    sn = 2.0  # m/s^2 of white input-measurement noise; excitation RMS 1 m/s^2
    runs = [synthetic_run(blk, fs_hz=FS, duration_s=120.0, seed=30 + k, input_noise_rms=sn,
                          run=f"r{k}") for k in range(3)]
    e1 = frf(runs, "seat_az", "collective", estimator="H1")
    e2 = frf(runs, "seat_az", "collective", estimator="H2")
    true = frf(runs, "seat_az_true", "collective")
    H = m.response(p, e1.freq_hz)
    # reference: E[H2] = H; E[H1] = H / (1 + S_mm / S_xx) with S_mm = 2 sn^2 / fs
    mean2, se = _weighted_mean_ratio(e2.H[0], H, e1)
    assert abs(mean2) < 4 * se and se < 0.01
    assert np.mean(np.abs(e1.H[0] / H)) - 1 < -0.1  # H1 biased low (predicted -0.20)
    bias1 = 1.0 / (1.0 + (2 * sn ** 2 / FS) / true.Sxx)
    mean1, _ = _weighted_mean_ratio(e1.H[0], H * bias1, e1)
    assert abs(mean1) < 4 * se


def test_coherence_drops_where_there_is_no_excitation(seed001_block, response_rms):
    _, _, blk = seed001_block
    ts = synthetic_run(blk, fs_hz=FS, duration_s=60.0, seed=40,
                       output_noise_rms=0.05 * response_rms)
    e = frf(ts, "seat_az", "collective", band_hz=(0.1, 30.0))
    f, coh = e.freq_hz, e.coherence[0]
    # excitation band 0.5-7.5 Hz (4th-order Butterworth): above 15 Hz its density is
    # below (7.5/15)^8 = 0.4 % of the pass band and the response is below the noise.
    # With no coherent input the sample coherence of n_d = 11 records is ~1/n_d
    assert coh[(f >= 0.5) & (f <= 7.5)].min() > 0.9
    assert np.mean(coh[f >= 15.0]) < 0.2
    # the random error of |H| grows where the coherence drops
    err = e.random_error()[0]
    assert np.median(err[f >= 15.0]) > 10 * err[(f >= 1.0) & (f <= 6.0)].max()


def test_linear_detrend_removes_a_drifting_output_exactly(clean_runs):
    r = clean_runs[0]
    drift = 0.01 + 0.002 * r.time_s  # a slowly moving collective, rad
    drifted = TimeSeries(r.fs_hz, ["a", "y"], np.stack([r["seat_az"], r["collective"] + drift],
                                                       1), ["m/s^2", "rad"])
    clean = TimeSeries(r.fs_hz, ["a", "y"], np.stack([r["seat_az"], r["collective"]], 1),
                       ["m/s^2", "rad"])
    e_d = frf(drifted, "a", "y", detrend="linear")
    e_c = frf(clean, "a", "y", detrend="linear")
    # reference: linear detrending of each record is linear and removes ramps exactly; to
    # the FFT rounding of each side (the records' norms, ramp included, bound the detrend's
    # own rounding too)
    n = int(round(10.0 * r.fs_hz))
    f = np.fft.rfftfreq(n, 1 / r.fs_hz)
    band = (f >= 0.5) & (f <= 7.5)
    bound = 0.0
    for ts in (drifted, clean):
        d_xx, d_xy = welch_bounds(ts["a"], ts["y"], r.fs_hz, n, n // 2, _hann(n))
        bound = bound + _ratio_bound(e_c.Sxy[0], e_c.Sxx, d_xy[band], d_xx[band])
    assert_within(e_d.H[0], e_c.H[0], bound, "detrended H")
    e_const = frf(drifted, "a", "y", detrend="constant")
    assert np.max(np.abs(e_const.H[0] / e_c.H[0] - 1)) > 1e-3  # the ramp leaks in


def test_time_vector_and_run_lists():
    rng = np.random.default_rng(4)
    x1, x2 = rng.standard_normal(2048), rng.standard_normal(3000)
    t1, t2 = np.arange(2048) / FS, 5.0 + np.arange(3000) / FS
    e = frf([t1, t2], [x1, x2], [2 * x1, 2 * x2], record_s=1.0, band_hz=(1, 20),
            runs=["a", "b"], input_unit="m/s^2", output_units="rad")
    # y = 2 x: every rounding scales by 2 exactly; conj(X) Y vs |X|^2 and the division
    np.testing.assert_allclose(e.H, 2.0, rtol=8 * EPS)
    # fs from the least-squares slope of t: dot products of 3000 terms, n eps each
    assert e.fs_hz == pytest.approx(FS, rel=2 * 3000 * EPS) and e.runs == ("a", "b")
    assert e.output_units == ("rad",)


def test_window_bin_correlation_closed_forms():
    # periodic Hann: sum w^2 = 3N/8, sum w^4 = 35N/128 -> kappa = 35/18
    # (sums of N terms: N eps relative)
    assert window_bin_correlation("hann", 2560) == pytest.approx(35 / 18, rel=2560 * EPS)
    assert window_bin_correlation("boxcar", 100) == pytest.approx(1.0, rel=100 * EPS)


def test_variance_and_random_error_formulas():
    e = FRFEstimate.from_response([1.0, 2.0, 3.0], [2.0, 1j, 1.0], coherence=[0.5, 0.9, 0.0],
                                  n_averages=10)
    # Bendat & Piersol Eq. 9.73 / 9.90 evaluated by hand
    # (a handful of roundings each: 8 eps)
    np.testing.assert_allclose(e.random_error()[0, :2],
                               [np.sqrt(0.5) / np.sqrt(0.5 * 20), np.sqrt(0.1) / np.sqrt(0.9 * 20)],
                               rtol=8 * EPS)
    np.testing.assert_allclose(e.variance()[0, :2], [0.5 * 4 / (20 * 0.5), 0.1 / (20 * 0.9)],
                               rtol=8 * EPS)
    assert np.isinf(e.variance()[0, 2]) and np.isinf(e.random_error()[0, 2])
    np.testing.assert_allclose(e.phase_deg[0, :2], [0.0, 90.0], rtol=4 * EPS)   # atan2, 180/pi
    np.testing.assert_array_equal(e.magnitude[0], [2.0, 1.0, 1.0])              # |2|, |j|, |1|


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(estimator="H3"), ValidationError, "estimator must be 'H1' or 'H2'"),
    (dict(record_s=0.0), ValidationError, "record_s must be a positive"),
    (dict(record_s=100.0), ValidationError, "run 'run1' has 16 s of data, shorter than one "
                                            "record of 100.0 s"),
    (dict(overlap=1.0), ValidationError, r"overlap must lie in \[0, 1\)"),
    (dict(band_hz=(1.0, 200.0)), OutOfRangeError, "fs/2 = 128.0 Hz"),
    (dict(band_hz=(1.02, 1.08)), OutOfRangeError, "no frequency of the 0.1 Hz grid"),
    (dict(window="nosuchwindow"), ValidationError, "unknown window 'nosuchwindow'"),
    (dict(detrend="quadratic"), ValidationError, "detrend must be"),
    (dict(runs=["a", "b"]), DimensionError, "2 run labels for 1 runs"),
])
def test_frf_argument_errors(kwargs, exc, match):
    x = np.random.default_rng(5).standard_normal(4096)
    with pytest.raises(exc, match=match):
        frf(FS, x, x, **kwargs)


def test_frf_data_errors():
    x = np.random.default_rng(6).standard_normal(4096)
    with pytest.raises(ValidationError, match="input 'u' has no energy at"):
        frf(FS, np.zeros(4096), x)
    with pytest.raises(DimensionError, match=r"input has shape \(4096,\) and output \(10, 1\)"):
        frf(FS, x, x[:10])
    with pytest.raises(DimensionError, match="2 input runs but 1 output runs"):
        frf(FS, [x, x], [x])
    bad = x.copy()
    bad[7] = np.nan
    with pytest.raises(ValidationError, match="run 'run1' has non-finite samples"):
        frf(FS, x, bad)
    with pytest.raises(ValidationError, match="H2 needs a non-zero cross spectrum"):
        frf(FS, x, np.zeros(4096), estimator="H2")
    a = TimeSeries(FS, ["acc", "rot"], np.stack([x, x], 1), ["m/s^2", "rad"], run="a")
    b = TimeSeries(FS, ["acc", "rot"], np.stack([x, x], 1), ["m/s^2", "%"], run="b")
    with pytest.raises(UnitError, match="run 'b' has units"):
        frf([a, b], "acc", "rot")
    c = TimeSeries(200.0, ["acc", "rot"], np.stack([x, x], 1), ["m/s^2", "rad"], run="c")
    with pytest.raises(ValidationError, match="run 'c' is sampled at 200.0 Hz"):
        frf([a, c], "acc", "rot")
    with pytest.raises(NameLookupError, match="did you mean 'acc'"):
        frf(a, "ac", "rot")
    with pytest.raises(ValidationError, match="input must be a channel name"):
        frf(a, x, "rot")


def test_frf_estimate_validation():
    with pytest.raises(ValidationError, match="positive and increasing"):
        FRFEstimate.from_response([2.0, 1.0], [1.0, 1.0])
    with pytest.raises(DimensionError, match=r"coherence has shape \(1, 3\)"):
        FRFEstimate.from_response([1.0, 2.0], [1.0, 1.0], coherence=[1.0, 1.0, 1.0])
    with pytest.raises(ValidationError, match=r"coherence must lie in \[0, 1\]"):
        FRFEstimate.from_response([1.0, 2.0], [1.0, 1.0], coherence=[1.5, 1.0])
    with pytest.raises(ValidationError, match="H has non-finite values"):
        FRFEstimate.from_response([1.0, 2.0], [np.inf, 1.0])
    e = FRFEstimate.from_response([1.0, 2.0], [1.0, 1.0], outputs="rot")
    with pytest.raises(NameLookupError, match="unknown output 'rt'.*did you mean 'rot'"):
        e.select("rt")
    with pytest.raises(DimensionError, match="output index 3 out of range"):
        e.select(3)


def test_welch_reference_is_scipy_welch_for_the_input_spectrum():
    x = np.random.default_rng(7).standard_normal(3000)
    e = frf(FS, x, x, record_s=1.0, overlap=0.25, band_hz=None, window="hamming")
    # reference: scipy.signal.welch with the same settings
    f, pxx = scipy.signal.welch(x, fs=FS, window="hamming", nperseg=256, noverlap=64)
    # (the FFT rounding bound of each side)
    d_xx, _ = welch_bounds(x, x, FS, 256, 64, scipy.signal.get_window("hamming", 256))
    assert_within(e.Sxx, pxx[f > 0], 2 * d_xx[f > 0], "Sxx")
    assert e.overlap == 0.25 and e.window == "hamming"
