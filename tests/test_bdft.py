"""Arm BDFT blocks (masst.parts.biodynamics.bdft) against their published formulas."""

import math

import numpy as np
import pytest
from error_bounds import EPS, assert_within, eigenvalues_and_bounds, evaluate_bound
from hypothesis import given, settings
from hypothesis import strategies as st

from masst.errors import NameLookupError, ValidationError
from masst.parts.biodynamics import (
    four_pole_two_zero,
    mayo,
    percent_to_rad,
    seed000_bdft,
    seed001_bdft,
)
from masst.parts.biodynamics.bdft import mayo_coefficients, seed001_table_bdft

FREQ = np.geomspace(0.1, 40.0, 80)
S = 2j * np.pi * FREQ
G = 9.80665

# Mayo coefficients as printed (seed 000 Eq. 1; ectomorphic recalled)
MAYO = {"mesomorphic": (4.02, 555.4, 13.31, 555.4), "ectomorphic": (5.19, 452.3, 13.7, 452.3)}
# seed 000 Table 2, typed from the paper: p1, p2, z (re, im) and G
SEED000 = {
    "pilot1-10pct": ((-9.8189, 20.4374), (-7.0661, 31.2961), (-2.6282, 28.3482), -4465.3),
    "pilot1-50pct": ((-6.6574, 19.3086), (-4.9026, 35.8785), (-3.5630, 27.6716), -2446.1),
    "pilot1-90pct": ((-4.6876, 15.3775), (-3.5824, 36.1740), (-7.3902, 27.8659), -1024.9),
    "pilot2-10pct": ((-12.2048, 19.8534), (-5.0502, 33.7910), (-3.2423, 30.9463), -4431.7),
    "pilot2-50pct": ((-5.9031, 16.9689), (-7.7169, 38.3072), (-5.7946, 24.1660), -2322.5),
    "pilot2-90pct": ((-1.9331, 12.6278), (-6.1569, 37.2060), (-6.5938, 18.3922), -1189.0),
}
# seed 001 Table 3, typed from the paper: mu (deg/g), Tz (s), xi, w0 (Hz)
SEED001 = {
    "NP-01/run1": (-10.95, 0.34, 0.29, 2.42), "NP-01/run2": (-24.41, 0.17, 0.28, 2.65),
    "NP-01/run3": (-21.70, 0.15, 0.34, 2.56), "PP-02/run1": (-11.44, 0.54, 0.47, 2.32),
    "PP-02/run2": (-2.18, 2.59, 0.40, 2.44), "PP-02/run3": (-15.76, 0.29, 0.32, 2.72),
}


def frf(sys):
    return np.array([sys.evaluate(s)[0, 0] for s in S])


def tol(sys, ref, s=S, n_ops=16):
    """The block's solve bound (evaluate_bound) plus the closed form's rounding (n_ops eps)."""
    return evaluate_bound(sys, s) + n_ops * EPS * np.abs(ref)


def mayo_formula(kind, s):
    b1, b0, a1, a0 = MAYO[kind]
    return (b1 * s + b0) / (s ** 2 + a1 * s + a0)


@pytest.mark.parametrize("kind", ["mesomorphic", "ectomorphic"])
def test_mayo_forms_equal_published_formulas(kind):
    H = mayo_formula(kind, S)
    # tolerances: each block's solve bound plus the formula's rounding; H - 1 cancels where
    # H ~ 1, so the literal forms err by eps |H| / |H - 1| relative on top
    blk = mayo(kind)
    assert_within(frf(blk), H, tol(blk, H), "absolute")
    # relative stick motion (seed 000 Eq. 2), evaluated literally with H - 1
    alpha = 2 * np.pi * 0.1
    rel = mayo(kind, "relative")
    ref = (H - 1) / (S * (S + alpha))
    d_lit = 16 * EPS * np.abs(H) / np.abs(S * (S + alpha))
    assert_within(frf(rel), ref, tol(rel, ref) + d_lit, "relative")
    # rotation (seed 004 Eq. 29), L = 0.35 m, literally (1/s^2)(H - 1)/L
    rot = mayo(kind, "rotation", stick_length_m=0.35)
    ref = (H - 1) / S ** 2 / 0.35
    assert_within(frf(rot), ref, tol(rot, ref) + 16 * EPS * np.abs(H) / np.abs(S) ** 2 / 0.35,
                  "rotation")


@pytest.mark.parametrize("kind", ["mesomorphic", "ectomorphic"])
def test_mayo_unit_dc_gain_and_seed004_table2(kind):
    h = mayo(kind)
    assert h.dc_gain()[0, 0] == pytest.approx(1.0, abs=evaluate_bound(h, 0.0)[0] + 4 * EPS)
    assert h.outputs == ("a_hand",) and h.output_units == ("m/s^2",)
    # seed 004 Table 2 (OCR; meso w_p printed "33567"): w_p, xi, tau_p to the printed digits
    b1, b0, a1, a0 = mayo_coefficients(kind)[0].values()
    wp, xi, tau = {"mesomorphic": (23.567, 0.282, 0.108),
                   "ectomorphic": (21.267, 0.322, 0.118)}[kind]
    assert round(math.sqrt(a0), 3) == wp
    assert round(a1 / (2 * math.sqrt(a0)), 3) == xi
    assert round(1 / (a1 - b1), 3) == tau
    # poles of the realization: |p| = w_p
    _, bound = eigenvalues_and_bounds(h.A)
    assert_within(np.abs(h.poles()), math.sqrt(a0), bound + 2 * EPS * math.sqrt(a0), "|p| = w_p")


def test_mayo_metadata_and_provenance():
    meso, ecto = mayo("mesomorphic"), mayo("ectomorphic")
    assert meso.metadata["provenance"]["row_notes"]["status"].startswith("published")
    assert ecto.metadata["provenance"]["row_notes"]["status"].startswith("recalled")
    rot = mayo("mesomorphic", "rotation", stick_length_m=0.5)
    assert rot.output_units == ("rad",) and rot.metadata["stick_length_m"] == 0.5
    assert mayo("ectomorphic", "relative").output_units == ("m",)


@pytest.mark.parametrize("test", list(SEED000))
def test_seed000_table2_equals_formula(test):
    (p1r, p1i), (p2r, p2i), (zr, zi), g = SEED000[test]
    p1, p2, z = complex(p1r, p1i), complex(p2r, p2i), complex(zr, zi)
    ref = g * (S - z) * (S - z.conjugate()) / (
        (S - p1) * (S - p1.conjugate()) * (S - p2) * (S - p2.conjugate()))
    blk = seed000_bdft(test)
    assert blk.output_units == ("%",) and blk.n_states == 4
    assert_within(frf(blk), ref, tol(blk, ref), "seed 000 block")
    # conversion to rad with a stated travel: times range * (pi/180) / 100
    rad = seed000_bdft(test, collective_range_deg=40.0)
    assert rad.outputs == ("collective_rot",) and rad.output_units == ("rad",)
    ref_rad = ref * 40.0 * math.pi / 180 / 100
    assert_within(frf(rad), ref_rad, tol(rad, ref_rad, n_ops=20), "seed 000 block in rad")


@pytest.mark.parametrize("key", list(SEED001))
def test_seed001_table3_equals_formula(key):
    mu, tz, xi, f0 = SEED001[key]
    mu_si = mu * math.pi / 180 / G          # deg/g -> rad/(m/s^2)
    w0 = 2 * math.pi * f0
    ref = mu_si * (1 + tz * S) * w0 ** 2 / (S * (S ** 2 + 2 * xi * w0 * S + w0 ** 2))
    blk = seed001_table_bdft(key)
    assert blk.output_units == ("rad",) and blk.n_states == 3
    assert_within(frf(blk), ref, tol(blk, ref), "seed 001 block")
    # unit-DC-gain reading: s H(s) -> mu (rad per m/s^2) as s -> 0
    s0 = 1e-7j
    assert (s0 * blk.evaluate(s0)[0, 0]).real == pytest.approx(mu_si, rel=1e-6)


@settings(max_examples=25, deadline=None)
@given(mu=st.floats(-40, -0.5), tz=st.just(0.0) | st.floats(0.01, 3.0),
       xi=st.floats(0.05, 1.5), f0=st.floats(0.5, 8.0))
def test_seed001_any_parameters(mu, tz, xi, f0):
    # includes xi >= 1 (real poles) and Tz = 0 (no zero); published Tz are 0.15-2.59 s
    mu_si, w0 = mu * math.pi / 180 / G, 2 * math.pi * f0
    s = S[::8]
    ref = mu_si * (1 + tz * s) * w0 ** 2 / (s * (s ** 2 + 2 * xi * w0 * s + w0 ** 2))
    blk = seed001_bdft(mu, tz, xi, f0)
    got = np.array([blk.evaluate(v)[0, 0] for v in s])
    assert_within(got, ref, tol(blk, ref, s), "seed 001 block")


@settings(max_examples=25, deadline=None)
@given(p=st.tuples(st.floats(-15, -0.5), st.floats(5, 40), st.floats(-15, -0.5),
                   st.floats(5, 40), st.floats(-10, 10), st.floats(0, 40)),
       g=st.floats(-5000, -100))
def test_four_pole_two_zero_any_parameters(p, g):
    p1, p2, z = complex(p[0], p[1]), complex(p[2], p[3]), complex(p[4], p[5])
    s = S[::8]
    ref = g * (s - z) * (s - z.conjugate()) / (
        (s - p1) * (s - p1.conjugate()) * (s - p2) * (s - p2.conjugate()))
    blk = four_pole_two_zero(p1, p2, z, g)
    got = np.array([blk.evaluate(v)[0, 0] for v in s])
    assert_within(got, ref, tol(blk, ref, s), "four-pole block")


def test_percent_to_rad():
    # 1 % of a 45 deg travel = 0.45 deg
    assert percent_to_rad(45.0) == pytest.approx(math.radians(0.45), rel=4 * EPS)


def test_errors():
    with pytest.raises(NameLookupError, match="did you mean 'ectomorphic'"):
        mayo("ectomorph")
    with pytest.raises(NameLookupError, match="unknown Mayo form 'angle'"):
        mayo("mesomorphic", "angle")
    with pytest.raises(ValidationError, match="needs stick_length_m"):
        mayo("mesomorphic", "rotation")
    with pytest.raises(ValidationError, match="stick_length_m must be finite and > 0"):
        mayo("mesomorphic", "rotation", stick_length_m=-0.3)
    with pytest.raises(ValidationError, match="alpha must be finite and > 0"):
        mayo("mesomorphic", "relative", alpha=0.0)
    with pytest.raises(ValidationError, match="gain must be finite and non-zero"):
        four_pole_two_zero(-1 + 2j, -1 + 3j, -1 + 1j, 0.0)
    with pytest.raises(ValidationError, match="p1 must be finite"):
        four_pole_two_zero(complex("nan"), -1 + 3j, -1 + 1j, 1.0)
    with pytest.raises(ValidationError, match="range_deg must be finite and > 0"):
        seed000_bdft("pilot1-10pct", collective_range_deg=0.0)
    with pytest.raises(NameLookupError, match="unknown seed 000 test 'pilot3-10pct'"):
        seed000_bdft("pilot3-10pct")
    with pytest.raises(NameLookupError, match="unknown seed 001 run 'NP-01/run4' in Table 3; did you mean"):
        seed001_table_bdft("NP-01/run4")
    with pytest.raises(ValidationError, match="xi must be finite and > 0"):
        seed001_bdft(-10.0, 0.3, 0.0, 2.4)
    with pytest.raises(ValidationError, match="w0_hz must be finite and > 0"):
        seed001_bdft(-10.0, 0.3, 0.3, -2.4)
    with pytest.raises(ValidationError, match="tz_s must be finite and >= 0"):
        seed001_bdft(-10.0, -0.3, 0.3, 2.4)
    with pytest.raises(ValidationError, match="mu must be finite and non-zero"):
        seed001_bdft(0.0, 0.3, 0.3, 2.4)
