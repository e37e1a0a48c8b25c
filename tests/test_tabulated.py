"""Tests of masst.indices.tabulated (weightings given as tables)."""

import math

import error_bounds as eb
import numpy as np
import pytest

from masst.errors import (
    DimensionError,
    FileFormatError,
    NonFiniteError,
    OutOfRangeError,
    ValidationError,
)
from masst.indices import TabulatedWeighting, weighting, weighting_system


def test_tabulated_weighting_interpolates_log_log_and_phase():
    t = TabulatedWeighting([1.0, 10.0, 100.0], [0.1, 1.0, 0.5], [0.0, 90.0, 0.0], name="t")
    # nodes reproduce the table; half way in log f gives the geometric mean and mean phase
    # at the nodes: exp(log m + j phase), np.interp returning the node values: exp's
    # argument |ln m| carries its rounding (eps |ln m|), exp and deg2rad add an ulp each, and
    # cos(fl(pi / 2)) = 6e-17 is the rounding of pi / 2
    m = np.array([0.1, 1.0, 0.5])
    phase = np.radians([0.0, 90.0, 0.0])
    eb.assert_within(weighting(t, [1.0, 10.0, 100.0]), [0.1, 1j, 0.5],
                     eb.gamma(4) * m * (1 + np.abs(np.log(m)) + phase), "nodes")
    mid = complex(weighting(t, math.sqrt(10.0)))
    # half way: the interpolation weight (ln sqrt 10 - 0) / ln 10 = 1/2 to a few roundings,
    # times ln 0.1 (magnitude) or pi / 2 (phase), then exp
    w_err = eb.gamma(8)
    eb.assert_within(abs(mid), math.sqrt(0.1),
                     (w_err * (1 + abs(math.log(0.1))) + eb.gamma(4)) * math.sqrt(0.1), "|mid|")
    eb.assert_within(np.angle(mid, deg=True), 45.0, (w_err + eb.gamma(4)) * 45.0, "arg mid")
    with pytest.raises(OutOfRangeError, match="covers 1..100 Hz"):
        weighting(t, 200.0)
    with pytest.raises(ValidationError, match="band_limited=False is not available"):
        weighting(t, 5.0, band_limited=False)
    with pytest.raises(ValidationError, match="no state-space form"):
        weighting_system(t)


def test_tabulated_from_csv(tmp_path):
    path = tmp_path / "eye.csv"
    path.write_text("# my eye curve\nfreq_hz,magnitude\n1,0.5\n10,1\n100,0.25\n")
    t = TabulatedWeighting.from_csv(path)
    # at a node np.interp returns ln 1 = 0 exactly, exp(0) = 1
    assert t.name == "eye" and abs(weighting(t, 10.0)) == 1.0
    bad = tmp_path / "bad.csv"
    bad.write_text("freq_hz,magnitude\n1,x\n")
    with pytest.raises(FileFormatError, match="not a table of numbers"):
        TabulatedWeighting.from_csv(bad)
    four = tmp_path / "four.csv"
    four.write_text("a,b,c,d\n1,2,3,4\n2,3,4,5\n")
    with pytest.raises(FileFormatError, match="expected 2 or 3 columns"):
        TabulatedWeighting.from_csv(four)
    with pytest.raises(FileNotFoundError, match="no such file"):
        TabulatedWeighting.from_csv(tmp_path / "missing.csv")


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(freq_hz=[1.0], magnitude=[1.0]), DimensionError, "same length >= 2"),
    (dict(freq_hz=[1.0, 2.0], magnitude=[1.0, np.nan]), NonFiniteError, "magnitude"),
    (dict(freq_hz=[2.0, 1.0], magnitude=[1.0, 1.0]), ValidationError, "strictly increasing"),
    (dict(freq_hz=[1.0, 2.0], magnitude=[1.0, 0.0]), ValidationError, "must be positive"),
])
def test_tabulated_weighting_errors(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        TabulatedWeighting(**kwargs)
