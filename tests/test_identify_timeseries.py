"""Tests of masst.io.timeseries: CSV/HDF5 layouts of measured runs, units, errors."""

import math

import h5py
import hypothesis.strategies as st
import numpy as np
import pytest
from error_bounds import EPS
from hypothesis import given, settings
from hypothesis.extra.numpy import arrays

from masst.errors import (
    DimensionError,
    DuplicateNameError,
    FileFormatError,
    NameLookupError,
    NonFiniteError,
    UnitError,
    ValidationError,
)
from masst.identify import TimeSeries, load_timeseries, save_timeseries, to_si


def _csv(tmp_path, text, name="run.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_csv_in_published_units_is_converted_to_si(tmp_path):
    p = _csv(tmp_path, "# pilot NP-01, 80 % collective\n"
                       "time [s],seat_az [g],collective [deg],lever [%]\n"
                       "0.0,1.0,90.0,50\n0.5,0.5,-45.0,51\n1.0,0.0,0.0,52\n")
    ts = load_timeseries(p)[0]
    # reference: 1 g = 9.80665 m/s^2 (ISO 80000-3), 1 deg = pi/180 rad; % is kept (one or
    # two roundings of the factor: 4 eps)
    np.testing.assert_allclose(ts["seat_az"], [9.80665, 4.903325, 0.0], rtol=4 * EPS)
    np.testing.assert_allclose(ts["collective"], [math.pi / 2, -math.pi / 4, 0.0], rtol=4 * EPS)
    np.testing.assert_array_equal(ts["lever"], [50, 51, 52])
    assert ts.units == ("m/s^2", "rad", "%")
    assert ts.source_units == ("g", "deg", "%")
    assert ts.fs_hz == 2.0 and ts.t0_s == 0.0 and ts.run == "run"
    assert ts.metadata["comments"] == ["pilot NP-01, 80 % collective"]
    assert ts.source == str(p) and ts.unit("collective") == "rad"


def test_csv_round_trip_in_si_and_source_units(tmp_path):
    rng = np.random.default_rng(0)
    data = rng.standard_normal((50, 2))
    ts = TimeSeries(1024.0, ["seat_az", "collective"], data, ["m/s^2", "rad"],
                    source_units=["g", "deg"], t0_s=2.5, metadata={"comments": ["c1"]})
    for units in ("si", "source"):
        save_timeseries(ts, tmp_path / f"{units}.csv", units=units)
        back = load_timeseries(tmp_path / f"{units}.csv", run="r")[0]
        # 17 significant digits round-trip exactly; a conversion factor applied each way
        # rounds twice (4 eps); fs from the least-squares slope of 50 exact times: dot
        # products of 50 terms (n eps each)
        np.testing.assert_allclose(back.data, data, rtol=4 * EPS, atol=0)
        assert back.fs_hz == pytest.approx(1024.0, rel=2 * 50 * EPS) and back.t0_s == 2.5
        assert back.units == ("m/s^2", "rad") and back.run == "r"
    assert load_timeseries(tmp_path / "source.csv")[0].source_units == ("g", "deg")


def test_csv_time_rounded_in_text_is_accepted(tmp_path):
    t = np.round(np.arange(100) / 1024.0, 6)  # 6 decimals: up to 5e-7 s of rounding
    rows = "\n".join(f"{ti},{k}" for k, ti in enumerate(t))
    ts = load_timeseries(_csv(tmp_path, "t [s],x\n" + rows + "\n"))[0]
    # least-squares step: rounding of 2.9e-7 s rms gives ~1e-6 relative on the rate
    assert ts.fs_hz == pytest.approx(1024.0, rel=1e-5)
    ms = load_timeseries(_csv(tmp_path, "time [ms],x [mm]\n0,1\n10,2\n20,3\n", "ms.csv"))[0]
    # (ms -> s rounds each time by eps |t|; 3-point slope: 16 eps)
    assert ms.fs_hz == pytest.approx(100.0, rel=16 * EPS) and ms.units == ("m",)


def test_hdf5_round_trip_several_runs(tmp_path):
    rng = np.random.default_rng(1)
    runs = [TimeSeries(256.0, ["a", "y"], rng.standard_normal((30, 2)), ["m/s^2", "rad"],
                       source_units=["g", "deg"], run=f"run{k}") for k in (1, 2)]
    save_timeseries(runs, tmp_path / "runs.h5", units="source")
    back = load_timeseries(tmp_path / "runs.h5")
    assert [r.run for r in back] == ["run1", "run2"]
    for a, b in zip(runs, back, strict=True):
        np.testing.assert_allclose(b.data, a.data, rtol=4 * EPS)   # factor each way
        assert b.source_units == ("g", "deg") and b.units == ("m/s^2", "rad")
        assert b.fs_hz == 256.0


def test_hdf5_time_dataset_layout(tmp_path):
    p = tmp_path / "t.h5"
    with h5py.File(p, "w") as f:
        f.attrs["format"] = "masst-timeseries"
        f.attrs["format_version"] = 1
        g = f.create_group("shake")
        g.attrs["pilot"] = "PP-02"
        g.create_dataset("time", data=1.0 + np.arange(10) / 100.0).attrs["unit"] = "s"
        g.create_dataset("acc", data=np.ones(10)).attrs["unit"] = "g"
    (ts,) = load_timeseries(p)
    # times 1 + k/100 rounded by eps |t| each: the 10-point slope moves by ~1e-15, plus the
    # dot products' 10 eps
    assert ts.fs_hz == pytest.approx(100.0, rel=64 * EPS) and ts.t0_s == 1.0
    np.testing.assert_allclose(ts["acc"], 9.80665, rtol=2 * EPS)
    assert ts.metadata["pilot"] == "PP-02" and ts.channels == ("acc",)


@pytest.mark.parametrize("text, exc, match", [
    ("# only comments\n", FileFormatError, "no header line"),
    ("x [s],y\n0,1\n1,2\n", FileFormatError, "first column must be the time"),
    ("time [s]\n0\n1\n", FileFormatError, "no data columns"),
    ("time [s],y [g]\n0,1\n1,abc\n", FileFormatError, r"line 3, column 'y': 'abc' is not a number"),
    ("time [s],y [g]\n0,1\n1\n", FileFormatError, "line 3: 1 values but the header has 2"),
    ("time [s],y [furlong]\n0,1\n1,2\n", UnitError, "column 'y': unknown unit 'furlong'"),
    ("time [s],y,y\n0,1,1\n1,2,2\n", DuplicateNameError, r"duplicate column names \['y'\]"),
    ("time [s],y\n0,1\n1,2\n3,3\n", FileFormatError, "not uniformly sampled"),
    ("time [s],y\n0,1\n0,2\n", FileFormatError, "time must increase strictly"),
    ("time [s],y\n0,1\n1,nan\n", NonFiniteError, "column 'y' has a non-finite value at data "
                                                 "row 2"),
    ("time [g],y\n0,1\n1,2\n", UnitError, "time column 'time' must be in s"),
    ("time [s],y [g\n0,1\n", FileFormatError, "is not 'name \\[unit\\]'"),
    ("time [s],y\n0,1\n", FileFormatError, "at least 2 samples"),
])
def test_csv_errors_name_file_line_and_column(tmp_path, text, exc, match):
    p = _csv(tmp_path, text)
    with pytest.raises(exc, match=match) as info:
        load_timeseries(p)[0]
    assert str(p) in str(info.value)


def test_hdf5_errors(tmp_path):
    p = tmp_path / "bad.h5"
    with h5py.File(p, "w") as f:
        f.attrs["format"] = "something-else"
    with pytest.raises(FileFormatError, match="has format 'something-else', expected 'masst-timeseries'"):
        load_timeseries(p)
    with h5py.File(p, "w") as f:
        f.attrs["format"] = "masst-timeseries"
        f.attrs["format_version"] = 7
    with pytest.raises(FileFormatError, match="has format version 7; this MASST-py reads version 1 of"):
        load_timeseries(p)
    with h5py.File(p, "w") as f:
        f.attrs["format"] = "masst-timeseries"
        f.attrs["format_version"] = 1
        g = f.create_group("r1")
        g.create_dataset("a", data=np.ones(5))
    with pytest.raises(FileFormatError, match="run 'r1': give the sampling as attribute"):
        load_timeseries(p)
    with h5py.File(p, "a") as f:
        f["r1"].attrs["fs_hz"] = 10.0
        f["r1"].create_dataset("b", data=np.ones(4))
    with pytest.raises(FileFormatError, match="channels have different lengths"):
        load_timeseries(p)
    with h5py.File(p, "a") as f:
        del f["r1"]["b"]
        f["r1"]["a"].attrs["unit"] = "parsec"
    with pytest.raises(UnitError, match="run 'r1', channel 'a': unknown unit 'parsec'"):
        load_timeseries(p)
    q = tmp_path / "notes.h5"
    q.write_text("not hdf5")
    with pytest.raises(FileFormatError, match="not a readable HDF5 file"):
        load_timeseries(q)
    with pytest.raises(FileFormatError, match=r"unknown time-series file type '\.mat'"):
        load_timeseries(tmp_path / "x.mat")


def test_timeseries_validation_and_lookup():
    ts = TimeSeries(10.0, ["seat_az", "collective"], np.zeros((4, 2)), ["m/s^2", "rad"])
    with pytest.raises(NameLookupError, match="unknown channel 'seat_ax'.*did you mean "
                                              "'seat_az'"):
        ts["seat_ax"]
    with pytest.raises(DimensionError, match=r"data has shape \(4, 2\) but should be"):
        TimeSeries(10.0, ["a"], np.zeros((4, 2)), ["m"])
    with pytest.raises(DuplicateNameError, match="duplicate channel names"):
        TimeSeries(10.0, ["a", "a"], np.zeros((4, 2)), ["m", "m"])
    with pytest.raises(ValidationError, match="fs_hz must be positive"):
        TimeSeries(0.0, ["a"], np.zeros(4), ["m"])
    bad = np.zeros((4, 1))
    bad[2, 0] = np.inf
    with pytest.raises(NonFiniteError, match="channel 'a' has 1 non-finite samples, the first "
                                             "at sample 2"):
        TimeSeries(10.0, ["a"], bad, ["m"])
    with pytest.raises(DimensionError, match="2 channels but 1 units"):
        TimeSeries(10.0, ["a", "b"], np.zeros((4, 2)), ["m"])
    np.testing.assert_allclose(ts.time_s, [0.0, 0.1, 0.2, 0.3])
    assert ts.n_samples == 4 and ts.duration_s == 0.4


def test_to_si_table_and_writer_errors(tmp_path):
    # reference values: 1 ft = 0.3048 m, 1 lbf = 4.4482216152605 N (exact definitions)
    # (the unit registry's factor chains: a few roundings, 8 eps)
    assert to_si(1.0, "ft/s^2") == (pytest.approx(0.3048, rel=8 * EPS), "m/s^2")
    assert to_si(1.0, "lbf")[0] == pytest.approx(4.4482216152605, rel=8 * EPS)
    assert to_si(2.0, "kN")[0] == 2000.0 and to_si(1.0, "m / s**2")[1] == "m/s^2"
    ts = TimeSeries(10.0, ["a"], np.zeros(4), ["m"])
    with pytest.raises(ValidationError, match="units must be 'si' or 'source'"):
        save_timeseries(ts, tmp_path / "x.csv", units="imperial")
    with pytest.raises(DuplicateNameError, match="duplicate run labels"):
        save_timeseries([ts, ts], tmp_path / "x.h5")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        save_timeseries(ts, tmp_path / "missing" / "x.csv")
    assert not list(tmp_path.iterdir())  # nothing partial left behind


@settings(max_examples=25, deadline=None)
@given(values=arrays(np.float64, (6, 2), elements=st.floats(-1e6, 1e6, allow_nan=False,
                                                              width=64)),
       units=st.lists(st.sampled_from(["g", "deg", "mm", "ft/s^2", "kN", "%", ""]),
                      min_size=2, max_size=2),
       fs=st.sampled_from([1.0, 256.0, 1024.0, 2000.0]))
def test_csv_round_trip_property(tmp_path_factory, values, units, fs):
    # property: writing in the file's own units and reading back gives the SI values
    # (17 significant digits; each conversion factor applied once each way)
    ts = TimeSeries(fs, ["a", "b"], values, [to_si(1.0, u)[1] for u in units],
                    source_units=units)
    p = tmp_path_factory.mktemp("rt") / "x.csv"
    save_timeseries(ts, p, units="source")
    back = load_timeseries(p)[0]
    # (atol: subnormal values lose relative precision when a factor is applied)
    np.testing.assert_allclose(back.data, values, rtol=4 * EPS, atol=1e-300)
    assert back.source_units == tuple(units) and back.fs_hz == pytest.approx(fs, rel=64 * EPS)


def test_save_load_is_exact_in_si_and_keeps_only_the_users_comments(tmp_path):
    rng = np.random.default_rng(5)
    a = TimeSeries(512.0, ["x", "y"], rng.standard_normal((40, 2)), ["m", "rad"], run="a",
                   metadata={"comments": ["rig 2", "pilot NP01"]})
    b = TimeSeries(256.0, ["z"], rng.standard_normal(30), ["N"], t0_s=0.25, run="b")
    back, = load_timeseries(save_timeseries(a, tmp_path / "a.csv"), run="a")
    np.testing.assert_array_equal(back.data, a.data)   # repr-exact text, SI: no conversion
    assert back.metadata["comments"] == ["rig 2", "pilot NP01"]
    assert (tmp_path / "a.csv").read_text().startswith("# masst-timeseries 1\n")
    runs = load_timeseries(save_timeseries([a, b], tmp_path / "ab.h5"))
    assert [r.run for r in runs] == ["a", "b"]
    for r, ref in zip(runs, (a, b), strict=True):
        np.testing.assert_array_equal(r.data, ref.data)
        assert (r.fs_hz, r.t0_s, r.channels, r.units) == (ref.fs_hz, ref.t0_s, ref.channels,
                                                          ref.units)
    only_b, = load_timeseries(tmp_path / "ab.h5", run="b")
    assert only_b.channels == ("z",)
    with pytest.raises(NameLookupError, match="'c'"):
        load_timeseries(tmp_path / "ab.h5", run="c")
    with pytest.raises(ValidationError, match="one run"):
        save_timeseries([a, b], tmp_path / "ab.csv")
