"""Tests of masst.indices.subindices (CVI, HVI, VVI, FVI)."""

import math

import numpy as np
import pytest
from error_bounds import EPS
from hypothesis import given, settings
from hypothesis import strategies as st

from masst.errors import DimensionError, NameLookupError, NonFiniteError, ValidationError
from masst.indices import (
    IndexWeightings,
    TabulatedWeighting,
    cvi,
    fvi,
    hvi,
    vvi,
    weighting,
)

# Tolerances: the indices are a few floating-point operations on the same magnitudes as
# the closed forms beside them, so they agree to those operations' rounding (each at most
# eps relative, Higham 2002, section 2.2):
PRODUCT = 4 * EPS    # |W| |a|, times a factor or / sqrt 2: two or three roundings
NORM = 16 * EPS      # |W| times the root of a sum of up to 3 squares, or a weighted mean
SCALED = 2 * NORM    # the same after |g a| = |g| |a| (a complex product and two moduli)

RNG = np.random.default_rng(20240601)
F8 = np.array([0.5, 2.0, 5.0, 10.0, 16.0, 25.0, 31.5, 60.0])


def phasors(*shape):
    return RNG.normal(size=shape) + 1j * RNG.normal(size=shape)


def wmag(name, f=F8, band_limited=True):
    return np.abs(weighting(name, f, band_limited))


def test_cvi_vertical_and_multi_axis_closed_forms():
    az, ax, ay = phasors(8), phasors(8), phasors(8)
    # closed form, seed 003 Eq. 6: Wk |Az|
    np.testing.assert_allclose(cvi(F8, az), wmag("Wk") * np.abs(az), rtol=PRODUCT)
    # ISO 2631-1 vector sum with kx = ky = 1.4, kz = 1 and Wd on x, y
    ref = np.sqrt((1.4 * wmag("Wd") * np.abs(ax)) ** 2 + (1.4 * wmag("Wd") * np.abs(ay)) ** 2
                  + (wmag("Wk") * np.abs(az)) ** 2)
    np.testing.assert_allclose(cvi(F8, az, ax, ay), ref, rtol=NORM)
    # with no horizontal motion the multi-axis form reduces to the vertical one
    zero = np.zeros(8)
    np.testing.assert_allclose(cvi(F8, az, zero, zero), cvi(F8, az), rtol=PRODUCT)
    # custom direction factors scale each axis
    np.testing.assert_allclose(cvi(F8, az, direction_factors=(1, 1, 2.0)), 2 * cvi(F8, az),
                               rtol=PRODUCT)


def test_hvi_uses_norm_and_grip_weights():
    col, cyc = phasors(3, 8), phasors(3, 8)
    ncol = np.sqrt(np.sum(np.abs(col) ** 2, axis=0))
    ncyc = np.sqrt(np.sum(np.abs(cyc) ** 2, axis=0))
    # closed form, seed 003 Eqs. 8-9
    np.testing.assert_allclose(hvi(F8, col, cyc), wmag("Wh") * (ncol + ncyc) / 2, rtol=NORM)
    np.testing.assert_allclose(hvi(F8, col, cyc, c_col=0.8),
                               wmag("Wh") * (0.8 * ncol + 0.2 * ncyc), rtol=NORM)
    np.testing.assert_allclose(hvi(F8, col, None, c_col=1.0), wmag("Wh") * ncol, rtol=NORM)
    # a single component counts as its magnitude; a list of arrays equals the stacked form
    np.testing.assert_allclose(hvi(F8, col[2], None, c_col=1.0), wmag("Wh") * np.abs(col[2]),
                               rtol=NORM)
    np.testing.assert_allclose(hvi(F8, list(col), list(cyc)), hvi(F8, col, cyc), rtol=PRODUCT)


def test_vvi_and_fvi():
    eye, foot = phasors(8), phasors(2, 8)
    np.testing.assert_allclose(vvi(F8, eye), wmag("Weye") * np.abs(eye), rtol=PRODUCT)
    np.testing.assert_allclose(fvi(F8, foot),
                               wmag("Wk") * np.sqrt(np.sum(np.abs(foot) ** 2, axis=0)),
                               rtol=NORM)


def test_rms_convention_and_band_limiting_option():
    a = phasors(8)
    for fn in (cvi, vvi, fvi):
        np.testing.assert_allclose(fn(F8, a, convention="rms"), fn(F8, a) / math.sqrt(2),
                                   rtol=PRODUCT)
    unlimited = IndexWeightings(band_limited=False)
    np.testing.assert_allclose(cvi(F8, a, weightings=unlimited),
                               wmag("Wk", band_limited=False) * np.abs(a), rtol=PRODUCT)
    rounded = IndexWeightings(corners="rounded")
    np.testing.assert_allclose(hvi(F8, a, None, c_col=1, weightings=rounded),
                               np.abs(weighting("Wh", F8, corners="rounded")) * np.abs(a),
                               rtol=PRODUCT)


def test_user_eye_weighting_replaces_weye():
    table = TabulatedWeighting([0.1, 100.0], [0.5, 0.5], name="flat_half")
    w = IndexWeightings(eye=table)
    a = phasors(8)
    np.testing.assert_allclose(vvi(F8, a, weightings=w), 0.5 * np.abs(a), rtol=NORM)
    assert w.names() == ("Wk", "Wd", "Wh", "flat_half", "Wk")
    with pytest.raises(ValidationError, match="band_limited=False is not available"):
        vvi(F8, a, weightings=IndexWeightings(eye=table, band_limited=False))


@settings(max_examples=25, deadline=None)
@given(scale=st.floats(1e-3, 1e3), phase=st.floats(-math.pi, math.pi))
def test_indices_scale_with_amplitude_and_ignore_phase(scale, phase):
    # invariant: indices are linear in |a| and blind to a common phase
    a, v = phasors(8), phasors(3, 8)
    g = scale * np.exp(1j * phase)
    np.testing.assert_allclose(cvi(F8, g * a), scale * cvi(F8, a), rtol=SCALED)
    np.testing.assert_allclose(hvi(F8, g * v, g * v), scale * hvi(F8, v, v), rtol=SCALED)
    np.testing.assert_allclose(fvi(F8, g * v), scale * fvi(F8, v), rtol=SCALED)


@pytest.mark.parametrize("call, exc, match", [
    (lambda: cvi(F8, np.ones(8), seat_x=np.ones(8)), ValidationError, "seat_y is missing"),
    (lambda: cvi(F8, np.ones(7)), DimensionError, r"seat_z.*should be \(8,\)"),
    (lambda: cvi(F8, np.full(8, np.nan)), NonFiniteError, "seat_z"),
    (lambda: cvi(F8, np.ones(8), direction_factors=(1, 1)), ValidationError, "three non-neg"),
    (lambda: cvi(np.ones((2, 4)), np.ones(8)), DimensionError, "freq_hz must be a non-empty 1-D"),
    (lambda: cvi([-1.0], [1.0]), ValidationError, "must be non-negative"),
    (lambda: cvi([np.inf], [1.0]), NonFiniteError, "freq_hz"),
    (lambda: hvi(F8, np.ones(8), np.ones(8), c_col=0.7, c_cyc=0.7), ValidationError,
     "sum to 1"),
    (lambda: hvi(F8, np.ones(8), np.ones(8), c_col=1.2), ValidationError, "non-negative"),
    (lambda: hvi(F8, None, np.ones(8)), ValidationError, "hand_col is missing"),
    (lambda: hvi(F8, np.ones((4, 8)), None, c_col=1), DimensionError, "k = 1..3"),
    (lambda: fvi(F8, [np.ones(8), np.ones(7)]), DimensionError, r"foot\[1\]"),
    (lambda: vvi(F8, np.ones(8), convention="peak"), ValidationError, "'amplitude' or 'rms'"),
    (lambda: vvi(F8, np.ones(8), weightings="Wk"), ValidationError, "IndexWeightings"),
    (lambda: IndexWeightings(eye="Weyes"), NameLookupError, "did you mean 'Weye'"),
    (lambda: IndexWeightings(eye=3.0), ValidationError, "expected a weighting name"),
    (lambda: IndexWeightings(band_limited="yes"), ValidationError, "must be a bool"),
    (lambda: IndexWeightings().magnitude("knee", F8), ValidationError, "unknown body site"),
])
def test_errors(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_fvi_forms_vertical_norm_and_iso_feet_factors():
    from masst.indices.subindices import FEET_DIRECTION_FACTORS

    f = np.array([2.0, 8.0, 27.5])
    ax, ay, az = 0.3 + 0.1j, -0.2j, 0.5
    wk = np.abs(weighting("Wk", f))
    np.testing.assert_allclose(fvi(f, np.full(3, az)), wk * abs(az), rtol=PRODUCT)
    comps = [np.full(3, ax), np.full(3, ay), np.full(3, az)]
    np.testing.assert_allclose(fvi(f, comps),
                               wk * np.sqrt(abs(ax) ** 2 + abs(ay) ** 2 + abs(az) ** 2), rtol=NORM)
    kx, ky, kz = FEET_DIRECTION_FACTORS
    assert (kx, ky, kz) == (0.25, 0.25, 0.4)          # ISO 2631-1, feet, seated
    np.testing.assert_allclose(
        fvi(f, comps, direction_factors=FEET_DIRECTION_FACTORS),
        wk * np.sqrt((kx * abs(ax)) ** 2 + (ky * abs(ay)) ** 2 + (kz * abs(az)) ** 2), rtol=NORM)
    with pytest.raises(ValidationError, match="three foot components"):
        fvi(f, np.full(3, az), direction_factors=FEET_DIRECTION_FACTORS)


def test_vvi_relative_to_a_display():
    from masst.indices import GVISignals, gvi_from_response

    class FR:
        freq_hz = np.array([10.0, 27.5])
        values = {"eye_az": np.array([1.0, 2.0j]), "display_az": np.array([0.5, -1.0j])}

        def get(self, output, input):
            return self.values.get(output, np.ones(2, dtype=complex))

    sig = dict(hand_col="x", hand_cyc="x", foot="x", seat_z="x")
    absolute = gvi_from_response(FR(), GVISignals(**sig, eye_z="eye_az"))
    relative = gvi_from_response(FR(), GVISignals(**sig, eye_z="eye_az", display_z="display_az"))
    we = np.abs(weighting("Weye", FR.freq_hz))
    np.testing.assert_allclose(absolute.vvi, we * [1.0, 2.0], rtol=PRODUCT)
    np.testing.assert_allclose(relative.vvi, we * [0.5, 3.0], rtol=PRODUCT)
