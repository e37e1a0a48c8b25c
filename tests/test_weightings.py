"""Tests of masst.indices.weightings (ISO frequency weightings, Weye, System blocks)."""

import math

import control
import numpy as np
import pytest
import scipy.signal
from error_bounds import EPS, assert_within, eigenvalues_and_bounds, evaluate_bound
from hypothesis import given, settings
from hypothesis import strategies as st

from masst.errors import (
    NameLookupError,
    NonFiniteError,
    OutOfRangeError,
    ValidationError,
)
from masst.indices import (
    ISO_WEIGHTINGS,
    WEYE,
    WeightingParameters,
    weighting,
    weighting_names,
    weighting_parameters,
    weighting_system,
)

INF = math.inf
# The parameter table of ISO 2631-1 Annex A / ISO 5349-1, typed in again here (f1 f2 f3 f4 Q4 f5 Q5 f6 Q6)
# so that a typo in the library's table cannot be reproduced by the reference.
TABLE = {
    "Wk": (0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": (0.4, 100, 2.0, 2.0, 0.63, INF, None, INF, None),
    "Wf": (0.08, 0.63, INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80),
    "Wc": (0.4, 100, 8.0, 8.0, 0.63, INF, None, INF, None),
    "We": (0.4, 100, 1.0, 1.0, 0.63, INF, None, INF, None),
    "Wj": (0.4, 100, INF, INF, None, 3.75, 0.91, 5.32, 0.91),
    "Wh": (10 ** 0.8, 10 ** 3.1, 100 / (2 * math.pi), 100 / (2 * math.pi), 0.64,
           INF, None, INF, None),
}
FREQ = np.logspace(np.log10(0.02), np.log10(3000.0), 241)


BUTTERWORTH_Q = 1 / math.sqrt(2)


def reference(name, f, band_limited=True, q1=BUTTERWORTH_Q, q2=BUTTERWORTH_Q, table=None):
    """The spec's formulas literally (reciprocal form in w/s, s/w), an independent evaluation."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = (table or TABLE)[name]
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w = lambda x: 2 * np.pi * x
    h = np.ones_like(s)
    if band_limited:
        h = h / (1 + w(f1) / (q1 * s) + (w(f1) / s) ** 2)
        h = h / (1 + s / (q2 * w(f2)) + (s / w(f2)) ** 2)
    if math.isfinite(f4):
        num = 1 + s / w(f3) if math.isfinite(f3) else 1
        h = h * num / (1 + s / (q4 * w(f4)) + (s / w(f4)) ** 2)
    if math.isfinite(f5):
        h = h * (s ** 2 + w(f5) * s / q5 + w(f5) ** 2) / (s ** 2 + w(f6) * s / q6 + w(f6) ** 2)
    return h


def control_tf(name, band_limited=True):
    """The same filter as a python-control product of rational factors (second reference)."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = TABLE[name]
    w = lambda x: 2 * np.pi * x
    s = control.tf("s")
    q = 1 / math.sqrt(2)
    h = control.tf([1], [1])
    if band_limited:
        h = h * s ** 2 / (s ** 2 + w(f1) / q * s + w(f1) ** 2)
        h = h * w(f2) ** 2 / (s ** 2 + w(f2) / q * s + w(f2) ** 2)
    if math.isfinite(f4):
        num = (1 + s / w(f3)) if math.isfinite(f3) else control.tf([1], [1])
        h = h * num / (1 + s / (q4 * w(f4)) + (s / w(f4)) ** 2)
    if math.isfinite(f5):
        h = h * (s ** 2 + w(f5) / q5 * s + w(f5) ** 2) / (s ** 2 + w(f6) / q6 * s + w(f6) ** 2)
    return h


@pytest.mark.parametrize("band_limited", [True, False])
@pytest.mark.parametrize("name", list(TABLE))
def test_iso_weighting_equals_spec_formula(name, band_limited):
    # reference: the spec's formulas in their reciprocal form; both are a few roundings deep
    got = weighting(name, FREQ, band_limited)
    np.testing.assert_allclose(got, reference(name, FREQ, band_limited), rtol=1e-12, atol=0)


@pytest.mark.parametrize("name", list(TABLE))
def test_iso_weighting_equals_python_control_tf(name):
    # reference: python-control's polynomial product; an expanded 8th-order polynomial pair
    # evaluated by Horner loses a few digits at the extremes, hence 1e-9 on 0.1..1000 Hz
    f = FREQ[(FREQ >= 0.1) & (FREQ <= 1000)]
    got = weighting(name, f)
    ref = control_tf(name)(2j * np.pi * f)
    np.testing.assert_allclose(got, ref, rtol=1e-9)


def test_iso_2631_table_values():
    # ISO 2631-1:1997 Table 3 (Wk, Wd, factors x 1000) and ISO 5349-1 Table A.2 (Wh),
    # printed to 3 decimals: +-0.0005 rounding, at frequencies where the nominal and the
    # exact band centre coincide (1, 10 Hz) or where the curve is flat (6.3 Hz).
    published = [("Wk", 1.0, 0.482), ("Wk", 6.3, 1.054), ("Wk", 10.0, 0.988),
                 ("Wd", 1.0, 1.011), ("Wd", 10.0, 0.202), ("Wh", 10.0, 0.951)]
    for name, f, value in published:
        assert abs(abs(weighting(name, f)) - value) <= 5e-4, (name, f)


@pytest.mark.parametrize("name", list(TABLE))
def test_band_limits_are_butterworth_minus_3db_at_corners(name):
    # closed form: second-order Butterworth magnitudes, |Hh|^2 = 1/(1 + (f1/f)^4) and
    # |Hl|^2 = 1/(1 + (f/f2)^4): -3 dB at each corner (up to the other filter's share)
    p = ISO_WEIGHTINGS[name]
    f = np.concatenate([FREQ, [p.f1, p.f2]])
    ratio = np.abs(weighting(name, f) / weighting(name, f, band_limited=False))
    expected = 1 / np.sqrt((1 + (p.f1 / f) ** 4) * (1 + (f / p.f2) ** 4))
    np.testing.assert_allclose(ratio, expected, rtol=1e-12)
    if p.f2 / p.f1 > 100:   # well separated corners: -3 dB at each to 1e-7
        assert ratio[-2:] == pytest.approx(1 / math.sqrt(2), rel=1e-7)


def test_asymptotes_of_unlimited_weightings():
    # closed forms: Wk's step gives (f5/f6)^2 at DC; with f3 = f4 the transition falls as
    # f4^2/(f3 f) (velocity-proportional) far above f4; without a step Ht(0) = K = 1
    assert abs(weighting("Wk", 1e-6, band_limited=False)) == pytest.approx((2.37 / 3.35) ** 2,
                                                                            rel=1e-9)
    for name, f34 in (("Wd", 2.0), ("Wc", 8.0), ("We", 1.0), ("Wh", 100 / (2 * math.pi))):
        assert abs(weighting(name, 1e-6, band_limited=False)) == pytest.approx(1.0, rel=1e-9)
        far = 1e6
        assert abs(weighting(name, far, band_limited=False)) * far / f34 == pytest.approx(
            1.0, rel=1e-6)
    # Wj has no transition: the step alone, 1 at high frequency
    assert abs(weighting("Wj", 1e6, band_limited=False)) == pytest.approx(1.0, rel=1e-9)
    # band-limited weightings vanish at DC (double zero of the high-pass)
    assert weighting("Wk", 0.0) == 0


def test_wh_rounded_corners_are_close_to_exact():
    # ISO 5349-1 prints the ISO 8041 corners rounded to 4-5 digits: the curves differ by
    # far less than the tables' 3-digit resolution in the pass band
    p = weighting_parameters("Wh", corners="rounded")
    assert (p.f1, p.f2, p.f3, p.q1) == (6.310, 1258.9, 15.915, 0.71)
    f = np.logspace(0.8, 3.0, 50)
    exact, rounded = weighting("Wh", f), weighting("Wh", f, corners="rounded")
    assert np.max(np.abs(np.abs(rounded) / np.abs(exact) - 1)) < 5e-3
    # reference: the spec formula with the rounded corners and Q1 = Q2 = 0.71
    table = {"Wh": (6.310, 1258.9, 15.915, 15.915, 0.64, INF, None, INF, None)}
    np.testing.assert_allclose(rounded, reference("Wh", f, q1=0.71, q2=0.71, table=table),
                               rtol=1e-12)


def test_weye_documented_properties():
    # the properties docs/indices.md states, measured on a dense grid
    f = np.logspace(0, 2, 40001)
    mag = np.abs(weighting("Weye", f))
    f_peak, peak = WEYE.peak()
    assert peak == pytest.approx(1.0, abs=1e-12)           # normalised
    assert mag.max() <= 1.0 + 1e-12
    assert 12.0 <= f_peak <= 18.0
    assert f_peak == pytest.approx(15.94, abs=0.01)
    band = f[mag >= 1 / math.sqrt(2)]
    assert band[0] == pytest.approx(8.93, abs=0.01)         # -3 dB band 8.93..31.33 Hz
    assert band[-1] == pytest.approx(31.33, abs=0.01)
    assert abs(weighting("Weye", 30.0)) == pytest.approx(0.7345, abs=1e-4)
    core = (f >= 12.0) & (f <= 18.0)                        # within 1 dB over 12..18 Hz
    assert mag[core].min() >= 10 ** (-1 / 20)
    assert abs(weighting("Weye", 5.0)) < 0.3                # Wk's range is left to Wk
    # the literal k equals what normalized() computes
    assert WEYE.k == pytest.approx(WEYE.normalized().k, rel=1e-9)


def test_we_is_iso_rotational_not_the_eye():
    assert "rotational" in ISO_WEIGHTINGS["We"].description
    assert "Weye" not in ISO_WEIGHTINGS and "Weye" in weighting_names()
    assert abs(weighting("We", 16.0)) < 0.1 < abs(weighting("Weye", 16.0))
    assert weighting_parameters("weye") is WEYE             # names are case-insensitive


@pytest.mark.parametrize("band_limited", [True, False])
@pytest.mark.parametrize("name", list(TABLE) + ["Weye"])
def test_weighting_system_frf_equals_formula(name, band_limited):
    # reference: weighting() (itself checked against the spec formula); the System is a
    # cascade of scaled second-order sections, so it matches to rounding error
    sys = weighting_system(name, band_limited)
    f = FREQ[::8]
    frf = np.array([sys.evaluate(2j * np.pi * x)[0, 0] for x in f])
    # (the cascade's solve bound, plus the formula's rounding: 16 eps per section)
    want = weighting(name, f, band_limited)
    n_sec = sys.n_states // 2 + 1
    assert_within(frf, want, evaluate_bound(sys, 2j * np.pi * f) + 16 * n_sec * EPS * np.abs(want),
                  f"{name} System")
    assert sys.is_stable()
    assert sys.n_states == 2 * sum(1 for _, w, _ in ISO_WEIGHTINGS.get(name, WEYE)
                                   .sections(band_limited) if w > 0)
    assert np.abs(sys.A).max() <= 2 * np.pi * 1259 * 2   # entries scale with w, not w^2


def test_weighting_system_names_units_and_zpk():
    sys = weighting_system("Wk", input="seat_az", output="seat_az_w", system_name="wk_seat")
    assert (sys.inputs, sys.outputs, sys.name) == (("seat_az",), ("seat_az_w",), "wk_seat")
    assert sys.input_units == ("m/s^2",) and sys.states[:2] == ("hh_1", "hh_2")
    z, p, k = ISO_WEIGHTINGS["Wk"].zpk()
    # reference: scipy's zpk evaluation of the roots
    w = 2 * np.pi * FREQ
    _, h = scipy.signal.freqs_zpk(z, p, k, worN=w)
    # the roots from the sections' quadratics (each within 4 eps |r| of exact) move H by
    # sum 4 eps |r| / |s - r|; both evaluations add a few roundings per factor
    s = 1j * w[:, None]
    roots = np.concatenate([z, p])
    rel = np.sum(4 * EPS * np.abs(roots) / np.abs(s - roots), axis=1) + 8 * EPS * (roots.size + 4)
    assert_within(h, weighting("Wk", FREQ), rel * np.abs(h), "zpk")
    # the System's poles: the cascade's A within its Wilkinson bound, plus the roots' own 4 eps
    lam, bound = eigenvalues_and_bounds(sys.A)
    order = np.lexsort((lam.imag, lam.real))
    assert_within(np.sort_complex(p), lam[order], bound[order] + 4 * EPS * np.abs(lam[order]),
                  "poles")


@settings(max_examples=30, deadline=None)
@given(f1=st.floats(0.01, 5.0), ratio=st.floats(3.0, 1e3), f3=st.floats(0.1, 100.0),
       f4=st.floats(0.1, 100.0), q4=st.floats(0.3, 2.0), step=st.booleans(),
       f5=st.floats(0.1, 50.0), q=st.floats(0.4, 1.5), k=st.floats(0.1, 10.0),
       f=st.floats(0.01, 500.0))
def test_random_parameters_system_equals_evaluation(f1, ratio, f3, f4, q4, step, f5, q, k, f):
    # invariant: for any valid parameter set the realised System and the section formula
    # agree, and the section formula agrees with the reciprocal form of the spec
    p = WeightingParameters("w", f1, f1 * ratio, f3, f4, q4, f5 if step else INF, q,
                            1.3 * f5 if step else INF, q, k=k)
    h = complex(weighting(p, f))
    sys = weighting_system(p)
    assert abs(sys.evaluate(2j * np.pi * f)[0, 0] - h) <= 1e-10 * abs(h)
    table = {"w": (f1, f1 * ratio, f3, f4, q4, p.f5, q, p.f6, q)}
    assert abs(k * complex(reference("w", f, table=table)) - h) <= 1e-11 * abs(h)


@pytest.mark.parametrize("changes, exc, match", [
    (dict(f5=2.0), ValidationError, "f5 and f6 both finite or both inf"),
    (dict(f4=INF), ValidationError, "improper filter"),
    (dict(q4=0.0), ValidationError, "q4 must be positive"),
    (dict(k=INF), NonFiniteError, "k must be positive and finite"),
    (dict(f1=200.0), ValidationError, "f1 < f2"),
    (dict(f1=-1.0), ValidationError, "f1 must be finite and >= 0"),
    (dict(f3=0.0), ValidationError, "f3 must be positive"),
    (dict(f2=np.nan), NonFiniteError, "f2 is NaN"),
    (dict(q5="x"), ValidationError, "q5 must be a number"),
    (dict(name="a.b"), ValidationError, "without dots"),
])
def test_weighting_parameters_errors(changes, exc, match):
    base = dict(name="w", f1=0.4, f2=100.0, f3=12.5, f4=12.5, q4=0.63)
    with pytest.raises(exc, match=match):
        WeightingParameters(**{**base, **changes})


def test_lookup_and_frequency_errors():
    with pytest.raises(NameLookupError, match="did you mean 'Wk'"):
        weighting("Wkk", 1.0)
    with pytest.raises(ValidationError, match="exists only for Wh"):
        weighting("Wk", 1.0, corners="rounded")
    with pytest.raises(ValidationError, match="corners must be 'exact' or 'rounded'"):
        weighting("Wh", 1.0, corners="round")
    with pytest.raises(ValidationError, match="weighting name must be a string"):
        weighting(3, 1.0)
    with pytest.raises(OutOfRangeError, match=">= 0 Hz"):
        weighting("Wk", [-1.0, 1.0])
    with pytest.raises(NonFiniteError, match="non-finite"):
        weighting("Wk", [np.nan])
    with pytest.raises(ValidationError, match="must be numeric"):
        weighting("Wk", "abc")


def test_shape_is_preserved_and_constant_gain_section():
    assert weighting("Wd", np.ones((2, 3))).shape == (2, 3)
    # Wj with K = 2: the constant section doubles both the evaluation and the System
    p = WeightingParameters("wj2", 0.4, 100.0, INF, INF, 1.0, 3.75, 0.91, 5.32, 0.91, k=2.0)
    np.testing.assert_allclose(weighting(p, FREQ), 2 * weighting("Wj", FREQ), rtol=2 * EPS)
    sys = weighting_system(p)
    s = 2j * np.pi * 7.0
    want = complex(2 * weighting("Wj", 7.0))
    assert_within(sys.evaluate(s)[0, 0], want, evaluate_bound(sys, s)[0] + 64 * EPS * abs(want),
                  "Wj x 2 System")
