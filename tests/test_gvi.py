"""Tests of masst.indices.gvi (GVI, identities, robust envelope, results and export)."""

import csv

import h5py
import numpy as np
import pytest
from error_bounds import EPS
from hypothesis import given, settings
from hypothesis import strategies as st

from masst.errors import (
    DimensionError,
    FileFormatError,
    NameLookupError,
    ValidationError,
)
from masst.indices import (
    GVIWeights,
    WeightBounds,
    cvi,
    fvi,
    gvi,
    gvi_from_subindices,
    hvi,
    load_gvi,
    save_gvi,
    vvi,
)
from masst.io.tables import csv_mark

RNG = np.random.default_rng(11)
F = np.linspace(1.0, 30.0, 59)
NF = F.size


def ph(*shape):
    return RNG.normal(size=shape) + 1j * RNG.normal(size=shape)


SIG = dict(seat_z=ph(NF), hand_col=ph(3, NF), hand_cyc=ph(3, NF), eye_z=ph(NF), foot=ph(3, NF))


def test_subindices_match_the_subindex_functions():
    r = gvi(F, **SIG)
    np.testing.assert_array_equal(r.cvi, cvi(F, SIG["seat_z"]))
    np.testing.assert_array_equal(r.hvi, hvi(F, SIG["hand_col"], SIG["hand_cyc"]))
    np.testing.assert_array_equal(r.vvi, vvi(F, SIG["eye_z"]))
    np.testing.assert_array_equal(r.fvi, fvi(F, SIG["foot"]))
    assert r.weighting_names == ("Wk", "Wd", "Wh", "Weye", "Wk")
    assert (r.c_col, r.c_cyc, r.multi_axis_cvi) == (0.5, 0.5, False)


def test_gvi_identities():
    r = gvi(F, **SIG)
    # equal weights: the mean of the four sub-indices (seed 003 Eq. 12 with c = 1/4)
    # (means and convex combinations of 4 positive sub-indices: 8 eps)
    np.testing.assert_allclose(r.gvi, r.subindices.mean(axis=0), rtol=8 * EPS)
    # cC = 1: the conventional index is the CVI
    conv = gvi(F, **SIG, weights=GVIWeights.conventional())
    np.testing.assert_array_equal(conv.gvi, conv.cvi)
    np.testing.assert_array_equal(conv.conventional, conv.cvi)
    # robust envelope over the simplex: max/min sub-index, with its name
    np.testing.assert_array_equal(r.gvi_max, r.subindices.max(axis=0))
    np.testing.assert_array_equal(r.gvi_min, r.subindices.min(axis=0))
    names = np.array(["cvi", "hvi", "vvi", "fvi"])
    np.testing.assert_array_equal(r.max_by, names[r.subindices.argmax(axis=0)])
    np.testing.assert_array_equal(r.min_by, names[r.subindices.argmin(axis=0)])
    # the envelope does not depend on the nominal weights
    np.testing.assert_array_equal(conv.gvi_max, r.gvi_max)


@settings(max_examples=30, deadline=None)
@given(raw=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4).filter(lambda x: sum(x) > 0))
def test_any_weights_give_a_gvi_inside_the_envelope(raw):
    w = np.array(raw) / sum(raw)
    w[-1] = max(0.0, 1.0 - w[:-1].sum())
    r = gvi(F, **SIG, weights=tuple(w))
    # invariant: a convex combination lies between the smallest and largest sub-index
    assert np.all(r.gvi <= r.gvi_max * (1 + 8 * EPS)) and np.all(r.gvi >= r.gvi_min * (1 - 8 * EPS))
    np.testing.assert_allclose(r.gvi, w @ r.subindices, rtol=8 * EPS)


def test_bounded_envelope_lies_inside_and_contains_nominal():
    b = WeightBounds.around(0.25, spread=0.15)
    r = gvi(F, **SIG, bounds=b)
    # (4-term weighted sums: 8 eps of the largest sub-index)
    d = 8 * EPS * r.gvi_max
    assert np.all(r.bounded.upper <= r.gvi_max + d)
    assert np.all(r.bounded.lower >= r.gvi_min - d)
    # the nominal weights belong to the set, so the nominal GVI is inside the bounded band
    assert np.all(r.gvi <= r.bounded.upper + d) and np.all(r.gvi >= r.bounded.lower - d)
    lp = gvi(F, **SIG, bounds=b, envelope_method="linprog")
    # HiGHS's primal feasibility tolerance (1e-7) on each constraint, times sum |v_k|
    np.testing.assert_allclose(lp.bounded.upper, r.bounded.upper, rtol=0,
                               atol=1e-7 * 4 * r.gvi_max.max())


def test_multi_axis_and_rms_convention():
    ax, ay = ph(NF), ph(NF)
    r = gvi(F, **SIG, seat_x=ax, seat_y=ay)
    assert r.multi_axis_cvi
    np.testing.assert_array_equal(r.cvi, cvi(F, SIG["seat_z"], ax, ay))
    rms = gvi(F, **SIG, convention="rms")
    # tonal RMS is amplitude / sqrt(2) for every index (seed 003, Section 2.1)
    np.testing.assert_allclose(rms.subindices, gvi(F, **SIG).subindices / np.sqrt(2),
                               rtol=4 * EPS)   # one division by a rounded sqrt 2
    assert rms.convention == "rms"


def test_result_views_peaks_and_immutability():
    r = gvi(F, **SIG, bounds=WeightBounds.around(0.25, 0.1), units="m/s^2/N")
    assert r.quantity_names()[-2:] == ("bounded_max", "bounded_min")
    pk = r.peaks()
    i = pk.names.index("gvi")
    assert pk.value[i] == r.gvi.max() and pk.freq_hz[i] == F[np.argmax(r.gvi)]
    np.testing.assert_array_equal(r.get("bounded_max"), r.bounded.upper)
    with pytest.raises(NameLookupError, match="did you mean 'gvi_max'"):
        r.get("gvi_mx")
    with pytest.raises(ValueError, match="read-only"):
        r.gvi[0] = 1.0


def test_csv_export_reads_back_exactly(tmp_path):
    r = gvi(F, **SIG, bounds=WeightBounds.around(0.25, 0.1), units="m/s^2/N")
    path = save_gvi(r, tmp_path / "gvi.csv")
    lines = path.read_text().splitlines()
    assert lines[0] == csv_mark("gvi") and lines[1] == "# GVI result"
    assert "units: m/s^2/N" in lines[4]
    rows = list(csv.DictReader(ln for ln in lines if not ln.startswith("#")))
    assert len(rows) == NF
    np.testing.assert_array_equal([float(x["gvi"]) for x in rows], r.gvi)  # repr: exact
    assert [x["max_by"] for x in rows] == r.max_by.tolist()
    np.testing.assert_array_equal([float(x["bounded_min"]) for x in rows], r.bounded.lower)


def test_hdf5_round_trip(tmp_path):
    r = gvi(F, **SIG, bounds=WeightBounds.around(0.25, 0.1), weights=(0.4, 0.2, 0.2, 0.2),
            units="m/s^2/N")
    back = load_gvi(save_gvi(r, tmp_path / "gvi.h5"))
    for key in ("freq_hz", "cvi", "hvi", "vvi", "fvi", "gvi", "gvi_max", "max_by"):
        np.testing.assert_array_equal(getattr(back, key), getattr(r, key))  # exact
    np.testing.assert_array_equal(back.bounded.upper_weights, r.bounded.upper_weights)
    for key in ("gvi", "gvi_min", "bounded_max", "bounded_min"):
        assert back.get(key).tobytes() == r.get(key).tobytes(), key  # bit for bit
    assert back.weights == r.weights and back.bounded.bounds == r.bounded.bounds
    assert (back.units, back.weighting_names, back.c_col) == (r.units, r.weighting_names, 0.5)
    # no bounded set: the file has none either
    plain = load_gvi(save_gvi(gvi(F, **SIG), tmp_path / "plain.h5"))
    assert plain.bounded is None


def test_hdf5_errors(tmp_path):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.attrs["format"] = "masst-system"
    with pytest.raises(FileFormatError, match="has format 'masst-system', expected 'masst-gvi'"):
        load_gvi(other)
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5")
    with pytest.raises(FileFormatError, match="not a readable HDF5"):
        load_gvi(junk)
    with pytest.raises(FileNotFoundError, match="no such file"):
        load_gvi(tmp_path / "none.h5")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        save_gvi(gvi(F, **SIG), tmp_path / "missing_dir" / "x.csv")
    with pytest.raises(FileFormatError, match="the CSV layout is an export"):
        load_gvi(save_gvi(gvi(F, **SIG), tmp_path / "g.csv"))
    with pytest.raises(ValidationError, match="use a .h5, .hdf5, .csv file name"):
        save_gvi(gvi(F, **SIG), tmp_path / "g.txt")
    with pytest.raises(ValidationError, match="save_gvi: expected a GVIResult"):
        save_gvi("not a result", tmp_path / "g.h5")
    old = tmp_path / "old.h5"  # the flat layout of format version 1
    with h5py.File(old, "w") as f:
        f.attrs["format"], f.attrs["format_version"] = "masst-gvi", 1
    with pytest.raises(FileFormatError, match="format version 1; this MASST-py reads version 2"):
        load_gvi(old)


def test_gvi_from_subindices_and_its_errors():
    r = gvi_from_subindices([10.0, 20.0], [1, 2], [3, 4], [5, 6], [7, 8], weights=(0, 0, 0, 1))
    assert r.gvi.tolist() == [7.0, 8.0] and r.weighting_names == ()
    with pytest.raises(DimensionError, match="sub-index hvi has shape"):
        gvi_from_subindices([10.0, 20.0], [1, 2], [3], [5, 6], [7, 8])
    with pytest.raises(ValidationError, match="finite and non-negative"):
        gvi_from_subindices([10.0], [-1], [3], [5], [7])
    with pytest.raises(ValidationError, match="must be a WeightBounds"):
        gvi_from_subindices([10.0], [1], [3], [5], [7], bounds=(0, 1))
    with pytest.raises(ValidationError, match="unknown arguments"):
        gvi_from_subindices([10.0], [1], [3], [5], [7], colour="red")
    with pytest.raises(ValidationError, match="'amplitude' or 'rms'"):
        gvi_from_subindices([10.0], [1], [3], [5], [7], convention="peak")
    with pytest.raises(ValidationError, match="sum to 1"):
        gvi(F, **SIG, weights=(0.5, 0.5, 0.5, 0.0))
