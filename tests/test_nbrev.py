"""Tests of masst.indices.nbrev (N_b/rev value and band statistics)."""

import dataclasses

import numpy as np
import pytest
from error_bounds import EPS

from masst.errors import NameLookupError, OutOfRangeError, ValidationError
from masst.indices import (
    WeightBounds,
    gvi,
    gvi_from_subindices,
    load_nbrev,
    nbrev,
    nbrev_frequency,
    save_nbrev,
    with_nbrev,
)
from masst.io.tables import csv_mark

RNG = np.random.default_rng(3)


def linear_result(f, bounds=None):
    """Sub-indices linear in f: interpolation and the trapezoid rule are exact for them."""
    return gvi_from_subindices(f, 0.1 * f, 3.0 - 0.05 * f, 0.02 * f + 0.5, np.full(f.size, 1.2),
                               bounds=bounds)


def test_value_on_grid_is_exact_and_band_stats():
    f = with_nbrev(np.linspace(1, 30, 30), 5, 5.0, band=0.1)
    r = linear_result(f)
    s = nbrev(r, 5, 5.0, band=0.1)
    assert s.freq_hz == 25.0 and s.band_hz == pytest.approx((22.5, 27.5), rel=4 * EPS)
    assert s.exact
    i = int(np.flatnonzero(f == 25.0)[0])
    for name in ("cvi", "hvi", "vvi", "fvi", "gvi", "gvi_max", "gvi_min"):
        value, lo, hi, mean = s.get(name)
        assert value == r.get(name)[i]
    # closed forms for the linear cvi = 0.1 f: extremes at the edges, mean at the centre
    # (edge interpolation and a trapezoid mean of positive samples: 16 eps)
    assert s.get("cvi")[1:] == pytest.approx((2.25, 2.75, 2.5), rel=16 * EPS)
    # the envelope at f0 comes from the sub-indices there: 2.5, 1.75, 1.0, 1.2
    assert (s.max_by, s.min_by) == ("cvi", "vvi")


def test_interpolation_off_grid():
    f = np.array([20.0, 24.0, 28.0, 32.0])
    r = linear_result(f)
    s = nbrev(r, 4, 6.5, band=0.02)        # f0 = 26 Hz, between grid points
    assert not s.exact
    # reference: the linear curves evaluated at 26 Hz
    # (linear interpolation: a few roundings; the GVI a mean of 4 of them: 16 eps)
    assert s.get("cvi")[0] == pytest.approx(2.6, rel=8 * EPS)
    assert s.get("gvi")[0] == pytest.approx(np.mean([2.6, 3 - 1.3, 0.02 * 26 + 0.5, 1.2]),
                                            rel=16 * EPS)
    # band 25.48..26.52 Hz lies between grid points: samples are the edges and f0
    assert s.n_samples == 3


def test_band_zero_and_bounded_quantities():
    f = np.linspace(10, 40, 31)
    r = linear_result(f, bounds=WeightBounds.around(0.25, 0.1))
    s = nbrev(r, 5, 5.0, band=0.0)
    assert s.names[-2:] == ("bounded_max", "bounded_min")
    value, lo, hi, mean = s.get("bounded_max")
    assert value == lo == hi == mean == r.bounded.upper[15]


def test_band_statistics_on_a_real_index_curve():
    f = np.linspace(5, 40, 141)
    a = RNG.normal(size=(4, f.size)) + 1j * RNG.normal(size=(4, f.size))
    r = gvi(f, seat_z=a[0], hand_col=a[1], hand_cyc=a[1], eye_z=a[2], foot=a[3])
    s = nbrev(r, 5, 5.0, band=0.05)
    band = (f >= 23.75) & (f <= 26.25)
    # reference: statistics of the grid values in the band (edges are grid points here)
    # (the same samples: min and max to an interpolation at a grid point, 4 eps; the mean
    # a trapezoid sum of 11 positive samples in another order, 2 n eps)
    assert s.get("gvi")[1] == pytest.approx(r.gvi[band].min(), rel=4 * EPS)
    assert s.get("gvi")[2] == pytest.approx(r.gvi[band].max(), rel=4 * EPS)
    ref_mean = np.trapezoid(r.gvi[band], f[band]) / 2.5
    assert s.get("gvi")[3] == pytest.approx(ref_mean, rel=2 * 11 * EPS)


def test_csv_export(tmp_path):
    r = linear_result(np.linspace(1, 30, 30))
    s = nbrev(r, 5, 5.0)
    path = save_nbrev(s, tmp_path / "nbrev.csv")
    text = path.read_text()
    assert text.startswith(csv_mark("nbrev") + "\n")
    assert "f0_hz: 25.0" in text and "quantity,value,band_min,band_max,band_mean" in text
    # read with numpy as documented: the rows are the summary's numbers, exactly (repr)
    table = np.loadtxt(path, delimiter=",", comments="#", skiprows=7, usecols=(1, 2, 3, 4))
    np.testing.assert_array_equal(table.T, [s.value, s.band_min, s.band_max, s.band_mean])


def test_hdf5_round_trip_is_exact(tmp_path):
    r = linear_result(np.linspace(1, 30, 30))
    s = nbrev(r, 5, 5.0)
    back = load_nbrev(save_nbrev(s, tmp_path / "nbrev.h5"))
    for key in ("value", "band_min", "band_max", "band_mean"):
        assert getattr(back, key).tobytes() == getattr(s, key).tobytes()
    for key in ("n_blades", "rotor_hz", "band", "freq_hz", "band_hz", "names", "max_by",
                "min_by", "exact", "n_samples", "units", "convention"):
        assert getattr(back, key) == getattr(s, key), key


def test_errors():
    r = linear_result(np.linspace(1, 30, 30))
    with pytest.raises(OutOfRangeError, match="outside the swept range"):
        nbrev(r, 5, 5.9, band=0.05)
    with pytest.raises(ValidationError, match="positive integer"):
        nbrev(r, 2.5, 5.0)
    with pytest.raises(ValidationError, match="rotor speed in rev/s"):
        nbrev(r, 5, -5.0)
    with pytest.raises(ValidationError, match=r"in \[0, 1\)"):
        nbrev(r, 5, 5.0, band=1.5)
    with pytest.raises(ValidationError, match="expects a GVIResult"):
        nbrev(r.gvi, 5, 5.0)
    backwards = linear_result(np.array([30.0, 20.0]))
    with pytest.raises(ValidationError, match="strictly increasing"):
        nbrev(backwards, 5, 5.0)
    # e.g. the "combined" entry of a harmonic result has no frequency
    nan_grid = dataclasses.replace(linear_result(np.array([25.0])), freq_hz=np.array([np.nan]))
    with pytest.raises(ValidationError, match="finite and strictly increasing"):
        nbrev(nan_grid, 5, 5.0)
    with pytest.raises(NameLookupError, match="unknown index"):
        nbrev(r, 5, 5.0).get("gvii")
    assert nbrev_frequency(4, 7.0) == 28.0
