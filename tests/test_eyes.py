"""Eye block (masst.parts.biodynamics.eyes): base-excitation form, documented peak, rigid option."""

import math

import numpy as np
import pytest
import scipy.optimize
from error_bounds import EPS, assert_within, evaluate_bound, formula_error, transfer_bound

from masst.errors import ValidationError
from masst.parts.biodynamics import eye_block
from masst.parts.biodynamics.eyes import eye_natural_frequency, peak_ratio

FREQ = np.geomspace(0.5, 60.0, 50)


def formula(f_hz, fn_hz, zeta):
    """(2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2), evaluated directly."""
    s, w = 2j * np.pi * np.asarray(f_hz), 2 * np.pi * fn_hz
    return (2 * zeta * w * s + w ** 2) / (s ** 2 + 2 * zeta * w * s + w ** 2)


def frf(sys, f_hz):
    return np.array([sys.evaluate(2j * np.pi * f)[0, 0] for f in np.atleast_1d(f_hz)])


def test_default_block_equals_formula():
    e = eye_block()
    assert (e.inputs, e.outputs, e.input_units, e.output_units) == (
        ("a_head",), ("a_eye",), ("m/s^2",), ("m/s^2",))
    fn = e.metadata["natural_frequency_hz"]
    assert e.metadata["peak_hz"] == 18.0 and e.metadata["damping_ratio"] == 0.4
    # the realization's solve bound plus the formula's few roundings (16 eps, its sums
    # cancel by at most 1 / (2 zeta) = 1.25 at resonance: 32 eps)
    ref = formula(FREQ, fn, 0.4)
    bound = evaluate_bound(e, 2j * np.pi * FREQ) + formula_error(ref, 32)
    assert_within(frf(e, FREQ), ref, bound, "eye FRF")
    # D - C A^-1 B: the solve bound at s = 0
    dc = transfer_bound(e.A, e.B, e.C, np.array([0.0]), e.D)[0]
    assert e.dc_gain()[0, 0] == pytest.approx(1.0, rel=0, abs=dc)
    assert e.metadata["provenance"]["status"] == "chosen"


@pytest.mark.parametrize("peak_hz, zeta", [(18.0, 0.4), (25.0, 0.3), (12.0, 1.2)])
def test_peak_where_documented(peak_hz, zeta):
    e = eye_block(peak_hz, zeta)
    # numerical maximum of |E| (bounded search) vs the requested peak frequency
    res = scipy.optimize.minimize_scalar(lambda f: -abs(frf(e, f)[0]),
                                         bounds=(0.3 * peak_hz, 1.5 * peak_hz),
                                         method="bounded", options={"xatol": 1e-10})
    # a value error delta (the solve bound) moves a maximum of relative curvature g''/g by
    # sqrt(2 delta / |g''/g|); bounded Brent stops within sqrt(eps) |f| + xatol / 3; the
    # closed-form f_n of the requested peak errs by a few eps (2e-7 ... 6e-7; was 1e-6)
    delta = evaluate_bound(e, [2j * np.pi * res.x])[0] / abs(frf(e, res.x)[0])
    g = [abs(frf(e, res.x + x)[0]) for x in (-1e-2, 0.0, 1e-2)]
    curv = abs(g[0] - 2 * g[1] + g[2]) / 1e-4 / g[1]
    d_f = 2 * np.sqrt(2 * delta / curv) + np.sqrt(EPS) * peak_hz + 1e-10 / 3 + 16 * EPS * peak_hz
    assert res.x == pytest.approx(peak_hz, rel=0, abs=d_f)
    # |E| = 1 again at sqrt(2) f_n (closed form of the base-excitation transmissibility):
    # the solve bound plus the frequency's 4 roundings times |d ln|E| / d ln f| <= 2
    fn = eye_natural_frequency(peak_hz, zeta)
    f1 = math.sqrt(2) * fn
    rel = evaluate_bound(e, [2j * np.pi * f1])[0] + 8 * EPS
    assert abs(frf(e, f1)[0]) == pytest.approx(1.0, rel=rel, abs=0)


def test_trend_of_default():
    # eyes.yaml: 1.06 at 5 Hz, 1.38 at 12 Hz, 1.66 at 18 Hz, attenuation above 28.5 Hz
    mags = np.abs(frf(eye_block(), [5.0, 12.0, 18.0, 30.0]))
    # the values as printed, to 3 decimals: half a unit of the last digit
    np.testing.assert_allclose(mags[:3], [1.063, 1.380, 1.655], rtol=0, atol=5e-4)
    assert mags[3] < 1.0


def test_peak_ratio_closed_form():
    # r^2 = (sqrt(1 + 8 z^2) - 1) / (4 z^2) maximizes the transmissibility (derivative = 0)
    for zeta in (0.1, 0.4, 0.9):
        r = peak_ratio(zeta)
        t2 = lambda x, z=zeta: (1 + (2 * z * x) ** 2) / ((1 - x ** 2) ** 2 + (2 * z * x) ** 2)
        h, d = 1e-6, 1e-3
        # central difference: h^2 / 6 |t2'''| (a 4-point difference at step d) plus the
        # evaluations' rounding 16 eps |t2| / h, plus r's own rounding (8 eps r) times t2''
        d3 = abs(t2(r + 2 * d) - 2 * t2(r + d) + 2 * t2(r - d) - t2(r - 2 * d)) / (2 * d ** 3)
        d2 = abs(t2(r + d) - 2 * t2(r) + t2(r - d)) / d ** 2
        bound = 2 * (h * h / 6 * d3 + 16 * EPS * t2(r) / h + 8 * EPS * r * d2)
        assert (t2(r + h) - t2(r - h)) / (2 * h) == pytest.approx(0.0, abs=bound)


def test_rigid_eye():
    e = eye_block(rigid=True)
    assert e.n_states == 0
    np.testing.assert_array_equal(frf(e, FREQ), np.ones(FREQ.size))


def test_errors():
    with pytest.raises(ValidationError, match="damping_ratio must be finite and > 0"):
        eye_block(18.0, 0.0)
    with pytest.raises(ValidationError, match="peak_hz must be finite and > 0"):
        eye_block(-18.0, 0.4)
