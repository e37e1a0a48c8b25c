"""Tests of masst.identify.fit: parametric fits, uncertainties, weighting, blocks."""

import numpy as np
import pytest
from error_bounds import EPS, assert_within, fit_parameter_bound, formula_error, transfer_bound

import masst.library
from masst.errors import DimensionError, NameLookupError, OutOfRangeError, UnitError, ValidationError
from masst.identify import (
    FRFEstimate,
    Mayo,
    Rational,
    Seed000,
    Seed001,
    fit,
    fit_weights,
    frf,
    synthetic_run,
)

# seed 000 Table 2 as printed: upper poles, upper zero (rad/s) and G
TABLE2 = {
    "pilot1-10pct": (-9.8189 + 20.4374j, -7.0661 + 31.2961j, -2.6282 + 28.3482j, -4465.3),
    "pilot1-50pct": (-6.6574 + 19.3086j, -4.9026 + 35.8785j, -3.5630 + 27.6716j, -2446.1),
    "pilot1-90pct": (-4.6876 + 15.3775j, -3.5824 + 36.1740j, -7.3902 + 27.8659j, -1024.9),
    "pilot2-10pct": (-12.2048 + 19.8534j, -5.0502 + 33.7910j, -3.2423 + 30.9463j, -4431.7),
    "pilot2-50pct": (-5.9031 + 16.9689j, -7.7169 + 38.3072j, -5.7946 + 24.1660j, -2322.5),
    "pilot2-90pct": (-1.9331 + 12.6278j, -6.1569 + 37.2060j, -6.5938 + 18.3922j, -1189.0),
}
FREQ = np.round(np.arange(0.4, 7.0001, 0.1), 10)  # the seed 000 sweep: 0.4-7.0 Hz


def _block_error(name):
    """Solve bound of the library block's FRF at FREQ (the noise-free fit data) plus the
    rounding of the model's own formula."""
    blk = masst.library.get(f"bdft/seed000/{name}")
    H = np.array([blk.evaluate(2j * np.pi * f)[0, 0] for f in FREQ])
    return transfer_bound(blk.A, blk.B, blk.C, 2j * np.pi * FREQ, blk.D) + formula_error(H)


def _library_frf(name):
    blk = masst.library.get(f"bdft/seed000/{name}")
    H = np.array([blk.evaluate(2j * np.pi * f)[0, 0] for f in FREQ])
    return FRFEstimate.from_response(FREQ, H, input=blk.inputs[0], outputs=blk.outputs,
                                     input_unit="m/s^2", output_units="%")


@pytest.mark.parametrize("name", sorted(TABLE2))
def test_seed000_fit_returns_table2(name):
    r = fit(_library_frf(name), "seed000")
    p1, p2, z, g = TABLE2[name]
    got = r.params
    # reference: seed 000 Table 2 itself (the library block's FRF is its formula); tolerance:
    # the data's rounding carried through the least-squares problem (fit_parameter_bound)
    d_p = fit_parameter_bound(r, _block_error(name))
    for (re, im), want in (((0, 1), p1), ((2, 3), p2), ((4, 5), z)):
        assert abs(complex(got[re], got[im]) - want) <= np.hypot(d_p[re], d_p[im]) + 4 * EPS * abs(want)
    assert_within(got[6], g, d_p[6] + 4 * EPS * abs(g), "G")
    # VAF = 100 (1 - |r|^2 / |H|^2): the residual is at most the data's rounding
    H = r.H_data
    rel2 = np.sum(r.weights * _block_error(name) ** 2) / np.sum(r.weights * np.abs(H) ** 2)
    assert_within(r.vaf_percent, 100.0, 100 * (4 * rel2 + 8 * EPS), "VAF")
    assert r.system.output_units == ("%",)


def test_seed000_fit_from_a_distant_start():
    p1, p2, z, g = TABLE2["pilot2-50pct"]
    x0 = Seed000.from_poles(p1 * 1.15, p2 * 0.9, z * 1.1, g * 0.7)
    r = fit(_library_frf("pilot2-50pct"), Seed000(), x0=x0)
    want = Seed000.from_poles(p1, p2, z, g)
    assert_within(r.params, want, fit_parameter_bound(r, _block_error("pilot2-50pct"))
                  + 4 * EPS * np.abs(want), "parameters from a distant start")


@pytest.fixture(scope="module")
def np01():
    m = Seed001()
    p = m.from_published(-10.95, 0.34, 0.29, 2.42)
    blk = m.to_system(p, inputs=["seat_az"], outputs=["collective"], input_units=["m/s^2"],
                      output_units=["rad"], name="np01")
    sig = np.std(synthetic_run(blk, seed=0, duration_s=20.0)["collective"])
    return m, p, blk, sig


def test_synthetic_seed001_parameters_recovered_within_their_uncertainty(np01):
    m, p, blk, sig = np01
    # the seed 001 protocol, shortened: 3 runs of 60 s, 10 s records, 50 % overlap,
    # 0.5-7.5 Hz white-noise seat acceleration, 1 m/s^2 RMS; measurement noise on both
    runs = [synthetic_run(blk, seed=100 + k, output_noise_rms=0.5 * sig,
                          input_noise_rms=0.05, run=f"run{k + 1}") for k in range(3)]
    e = frf(runs, "seat_az", "collective")
    r = fit(e, "seed001")
    z = (r.params - p) / r.std
    # reference: the generating parameters (seed 001 Table 3, NP-01 run 1)
    assert np.all(np.abs(z) < 3), z
    assert np.all(r.std / np.abs(p) < 0.03)  # informative: sigma below 3 %
    pub = r.published()
    assert pub["mu"][2] == "deg/g" and abs(pub["mu"][0] + 10.95) < 3 * pub["mu"][1]
    assert abs(pub["w0"][0] - 2.42) < 3 * pub["w0"][1]
    assert r.success and r.identifiable and r.vaf_percent > 99
    # Hann bin correlation 35/18 from sums over the 2560-sample window: rounding <= N eps
    assert r.kappa == pytest.approx(35 / 18, rel=2560 * EPS)


def test_uncertainties_are_calibrated(np01):
    m, p, blk, sig = np01
    Z = []
    for seed in range(24):
        ts = synthetic_run(blk, seed=500 + seed, output_noise_rms=0.5 * sig, duration_s=60.0)
        r = fit(frf(ts, "seat_az", "collective"), m)
        Z.append((r.params - p) / r.std)
    Z = np.array(Z)
    # reference: for calibrated sigmas z ~ N(0, 1); with 24 runs the sample std lies in
    # [0.7, 1.3] with probability > 95 % (chi-square, 23 dof). The 200-run Monte Carlo in
    # benchmarks/identify_uncertainty.py gives 0.82-1.07 (docs/identify.md)
    std = Z.std(axis=0, ddof=1)
    assert np.all((std > 0.6) & (std < 1.4)), std
    # the mean of 24 N(0, 1) has standard deviation 1/sqrt(24) = 0.2: 1.0 is 4.9 of them
    assert np.all(np.abs(Z.mean(axis=0)) < 1.0)


def test_unexcited_frequencies_are_weighted_out(np01):
    m, p, blk, sig = np01
    ts = synthetic_run(blk, seed=7, output_noise_rms=0.5 * sig)
    wide = frf(ts, "seat_az", "collective", band_hz=(0.5, 30.0))
    f = wide.freq_hz
    for weighting in ("coherence", "cifer"):
        w = fit_weights(wide, weighting)
        # where the excitation has no energy (> 15 Hz) the coherence, hence the weight, drops
        assert np.mean(w[f > 15]) < 0.1 * np.mean(w[(f >= 1) & (f <= 6)])
        r = fit(wide, m, weights=weighting)
        assert np.all(np.abs((r.params - p) / r.std) < 3), weighting
    # without the coherence weighting the noise above the band ruins the fit
    bad = fit(wide, m, weights="uniform")
    good = fit(wide, m, weights="coherence")
    assert np.max(np.abs(bad.params / p - 1)) > 5 * np.max(np.abs(good.params / p - 1))
    # min_coherence removes them outright
    cut = fit(wide, m, min_coherence=0.5)
    assert cut.freq_hz.max() < 12.0


def test_covariance_of_a_linear_model_matches_weighted_least_squares():
    # H = (b0 + b1 s) / s is linear in (b0, b1): the fit is weighted linear least squares and
    # its covariance s^2 (A^T W A)^-1 can be written out independently
    rng = np.random.default_rng(3)
    f = np.linspace(1.0, 10.0, 40)
    s = 2j * np.pi * f
    H = 30.0 / s - 0.5 + 0.1 * (rng.standard_normal(40) + 1j * rng.standard_normal(40))
    coh = np.linspace(0.5, 0.99, 40)
    e = FRFEstimate.from_response(f, H, coherence=coh)
    r = fit(e, Rational(1, 0, integrator=True), weights=coh)
    # H = b0 / s + b1: columns 1/s and 1 (real, imaginary parts stacked)
    A = np.concatenate([np.stack([(1 / s).real, np.ones(40)], 1),
                        np.stack([(1 / s).imag, np.zeros(40)], 1)])
    y = np.concatenate([H.real, H.imag])
    w = np.concatenate([coh, coh]) / coh.max()
    AtW = A.T * w
    x = np.linalg.solve(AtW @ A, AtW @ y)
    res = y - A @ x
    s2 = (w * res) @ res / (80 - 2)
    cov = s2 * np.linalg.inv(AtW @ A)  # kappa = 1 for a given response
    # tolerances: a linear least-squares solution is determined to cond(A) eps |x| (normal
    # equations: cond(A)^2 eps) plus, for the residual-based s2 and cov, the residual's
    # condition (Higham 2002, section 20.1); LM converges to the same minimiser to its xtol
    cond = np.linalg.cond(np.sqrt(w)[:, None] * A)
    tol_x = 10 * cond ** 2 * EPS + 1e-13
    assert_within(r.params, x, tol_x * np.abs(x), "linear least-squares parameters")
    tol_s2 = 10 * cond * EPS * np.linalg.norm(y) / np.sqrt((w * res) @ res) + 2 * tol_x
    assert_within(r.s2, s2, tol_s2 * s2, "s2")
    assert_within(r.cov, cov, (tol_s2 + 10 * cond ** 2 * EPS) * np.abs(cov), "covariance")
    assert_within(np.diag(r.corr), 1.0, 4 * EPS, "correlation diagonal")   # c / sqrt(c c)
    assert r.dof == 78


def test_mayo_and_rational_recover_exact_forms():
    f = np.linspace(0.5, 7.5, 71)
    m = Mayo()
    pm = m.from_polynomial(5.19, 13.7, 452.3)  # Mayo ectomorphic (recalled)
    r = fit(FRFEstimate.from_response(f, m.response(pm, f)), m)
    # noise-free data from the model's own formula: its rounding through the fit
    assert_within(r.params, pm, fit_parameter_bound(r, 2 * formula_error(r.H_data)), "Mayo")
    s1 = Seed001()
    p = s1.from_published(-21.70, 0.15, 0.34, 2.56)  # NP-01 run 3
    mu, tz, xi, w0 = p
    rr = fit(FRFEstimate.from_response(f, s1.response(p, f)), "rational:1/2+integrator")
    # closed form: mu (1 + Tz s) w0^2 / (s (s^2 + 2 xi w0 s + w0^2))
    want = np.array([mu * w0 ** 2, mu * w0 ** 2 * tz, w0 ** 2, 2 * xi * w0])
    assert_within(rr.params, want, fit_parameter_bound(rr, 2 * formula_error(rr.H_data))
                  + 4 * EPS * np.abs(want), "rational")
    assert rr.param_names == ("b0", "b1", "a0", "a1")


def test_fit_result_and_block_provenance(np01):
    m, p, blk, sig = np01
    ts = synthetic_run(blk, seed=8, output_noise_rms=0.3 * sig)
    e = frf(ts, "seat_az", "collective", metadata={"pilot": "synthetic"})
    r = fit(e, m, name="np01_fit", metadata={"test": "synthetic NP-01"})
    sys_ = r.system
    assert sys_.name == "np01_fit" and sys_.inputs == ("seat_az",)
    assert sys_.outputs == ("collective",) and sys_.output_units == ("rad",)
    meta = sys_.metadata
    assert meta["model"] == "seed001" and meta["frf"]["estimator"] == "H1"
    assert meta["frf"]["n_averages"] == 11 and meta["test"] == "synthetic NP-01"
    assert meta["parameters"]["mu"]["published_unit"] == "deg/g"
    # published w0 in Hz: one multiplication by 1/(2 pi)
    assert meta["parameters"]["w0"]["published_value"] == pytest.approx(r.params[3] / (2 * np.pi),
                                                                        rel=2 * EPS)
    # the block's response is the fitted formula
    for fk in (0.5, 2.4, 7.5):
        s = 2j * np.pi * fk
        want = r.evaluate([fk])[0]
        assert_within(sys_.evaluate(s)[0, 0], want,
                      transfer_bound(sys_.A, sys_.B, sys_.C, s, sys_.D)[0] + formula_error(want),
                      "block vs formula")
    rows = r.table()
    assert [row["name"] for row in rows] == ["mu", "Tz", "xi", "w0"]
    # deg/g per rad/(m/s^2) = (180/pi) 9.80665 = 561.87965616...; the constant is printed
    # to 10 digits (half a unit in the last: 5e-8 / 561.9 = 9e-11 relative)
    assert rows[0]["published_value"] == pytest.approx(r.params[0] * 561.8796562, rel=1e-10)
    assert set(r.parameters) == set(r.uncertainties) == {"mu", "Tz", "xi", "w0"}
    assert 0 < r.cifer_cost < 100 and 0 < r.rel_error < 0.1  # Tischler: J < 100 is good


def test_fit_errors(np01):
    m, p, blk, sig = np01
    f = np.linspace(0.5, 7.5, 71)
    e = FRFEstimate.from_response(f, m.response(p, f), input_unit="m/s^2",
                                  output_units="rad")
    with pytest.raises(NameLookupError, match="unknown weighting 'coherent'.*'coherence'"):
        fit(e, m, weights="coherent")
    with pytest.raises(DimensionError, match="weights has shape"):
        fit(e, m, weights=np.ones(5))
    with pytest.raises(ValidationError, match="finite and non-negative"):
        fit(e, m, weights=-np.ones(71))
    with pytest.raises(OutOfRangeError, match="band_hz .* holds none"):
        fit(e, m, band_hz=(10.0, 20.0))
    with pytest.raises(OutOfRangeError, match="1 weighted frequencies are too few"):
        fit(e, m, band_hz=(0.5, 0.5))
    with pytest.raises(ValidationError, match="x0 lacks parameters"):
        fit(e, m, x0={"mu": 1.0})
    with pytest.raises(NameLookupError, match="unknown parameter 'w'"):
        fit(e, m, x0={"mu": 1.0, "Tz": 0.3, "xi": 0.3, "w": 15.0})
    with pytest.raises(ValidationError, match="x0 must hold 4 finite values"):
        fit(e, m, x0=[1.0, 2.0])
    with pytest.raises(ValidationError, match="expected an FRFEstimate"):
        fit(np.ones(3), m)
    pct = FRFEstimate.from_response(f, m.response(p, f), input_unit="m/s^2", output_units="%")
    with pytest.raises(UnitError, match="found output '%' per input 'm/s"):
        fit(pct, m)
    two = FRFEstimate.from_response(f, np.stack([m.response(p, f)] * 2), outputs=["a", "b"])
    with pytest.raises(DimensionError, match=r"outputs \['a', 'b'\]; choose one"):
        fit(two, m)
    r = fit(two, m, output="b")
    assert r.frf.outputs == ("b",)
    with pytest.raises(ValidationError, match="is not finite at the starting parameters"):
        # a pole pair exactly on the first frequency, j 2 pi 0.5 rad/s
        fit(e, Seed000(), x0=[0.0, np.pi, -1.0, 30.0, -1.0, 20.0, 1.0])


def test_x0_mapping_is_used():
    f = np.linspace(0.5, 7.5, 71)
    m = Mayo()
    pm = m.from_polynomial(4.02, 13.31, 555.4)
    e = FRFEstimate.from_response(f, m.response(pm, f))
    r = fit(e, m, x0={"b1": 3.0, "w": 20.0, "zeta": 0.2})
    np.testing.assert_array_equal(r.x0, [3.0, 20.0, 0.2])   # the mapping, as given
    assert_within(r.params, pm, fit_parameter_bound(r, 2 * formula_error(r.H_data)), "Mayo")
