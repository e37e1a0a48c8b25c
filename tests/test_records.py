"""Tests of masst.io.records (typed results in HDF5 groups) and masst.io.h5safe.read_h5."""

import dataclasses

import h5py
import numpy as np
import pytest

from masst.analyses import ModeRow
from masst.analyses.operating_band import OperatingBand
from masst.errors import FileFormatError, ValidationError
from masst.io.h5safe import read_h5, write_h5
from masst.io.records import SMALL, load_record_file, read_record, save_record_file, write_record
from masst.sweep import FrequencyResponse

RNG = np.random.default_rng(5)


@dataclasses.dataclass(frozen=True)
class Inner:
    label: str
    values: np.ndarray


@dataclasses.dataclass(frozen=True, eq=False)
class Outer:
    count: int
    scale: float
    pole: complex
    flag: bool
    nothing: None
    names: tuple
    table: dict
    inner: Inner
    items: tuple
    mixed: list
    strings: np.ndarray
    empty: np.ndarray
    matrix: np.ndarray
    big: np.ndarray
    big_strings: np.ndarray


def outer() -> Outer:
    return Outer(3, float(np.float64(0.1) + 0.2), complex(1e-300, -np.inf), True, None,
                 ("a", "b"), {5: 1.5, 10: np.nan, "x": (1, 2)},
                 Inner("in", RNG.standard_normal(4)),
                 (Inner("t0", np.arange(3)), Inner("t1", np.array([1 + 2j])),
                  Inner("t2", RNG.standard_normal(SMALL + 1))),
                 [(7, Inner("m", np.zeros(0))), 8.5, (9, Inner("n", np.arange(SMALL + 5)))],
                 np.array(["cvi", "hvi", ""]), np.zeros((0, 3)),
                 RNG.standard_normal((3, 2)).astype(np.float32),
                 RNG.standard_normal((SMALL, 2)) + 1j * np.nan,
                 np.array([f"s{k}" for k in range(SMALL + 1)]))


def round_trip(obj, types, tmp_path):
    p = tmp_path / "r.h5"
    with h5py.File(p, "w") as f:
        write_record(obj, f.create_group("r"))
    with h5py.File(p, "r") as f:
        return read_record(f["r"], types)


def test_every_kind_of_field_round_trips_exactly(tmp_path):
    a = outer()
    b = round_trip(a, (Outer, Inner), tmp_path)
    # plain values: the same type and value (repr of a float is exact; NaN stays NaN)
    for key in ("count", "scale", "pole", "flag", "nothing", "names"):
        assert type(getattr(b, key)) is type(getattr(a, key)) and \
            repr(getattr(b, key)) == repr(getattr(a, key)), key
    assert repr(b.table) == repr(a.table) and list(b.table) == [5, 10, "x"]
    assert b.inner == Inner("in", b.inner.values) and b.inner.values.tobytes() == \
        a.inner.values.tobytes()
    assert isinstance(b.items, tuple) and [i.label for i in b.items] == ["t0", "t1", "t2"]
    assert b.items[1].values.dtype == complex and b.items[1].values[0] == 1 + 2j
    assert isinstance(b.mixed, list) and b.mixed[0][0] == 7 and b.mixed[1] == 8.5
    assert b.mixed[0][1].values.shape == (0,)
    assert b.strings.tolist() == ["cvi", "hvi", ""] and b.strings.dtype.kind == "U"
    assert b.empty.shape == (0, 3) and b.matrix.dtype == np.float32
    assert b.matrix.tobytes() == a.matrix.tobytes()
    # small arrays go to the JSON text, larger ones to one pool per dtype: both exact
    assert b.big.tobytes() == a.big.tobytes() and b.big_strings.tolist() == a.big_strings.tolist()
    assert b.items[2].values.tobytes() == a.items[2].values.tobytes()
    assert b.mixed[2][1].values.dtype == a.mixed[2][1].values.dtype
    assert b.mixed[2][1].values.tolist() == a.mixed[2][1].values.tolist()
    with h5py.File(tmp_path / "r.h5", "r") as f:
        assert sorted(f["r"]) == ["pool_c16", "pool_f8", "pool_i8", "record"]


def test_analysis_results_round_trip_exactly(tmp_path):
    # the results a batch case keeps: a mode table inside the rotor-speed band, a response
    rows = [(5, ModeRow(21.3, 0.012, complex(-1.6, 133.8), "seat", 0.7, 2, True, "heave")),
            (10, ModeRow(0.0, 1.0, complex(-3.0, 0.0), "frame", 1.0, 1, False, ""))]
    band = OperatingBand(np.linspace(97, 103, 7), np.linspace(30, 32, 7),
                         ("cvi", "hvi", "vvi", "fvi", "gvi"), RNG.random((7, 5)), None,
                         RNG.random(5), None, rows, True, 4)
    back = round_trip(band, (OperatingBand, ModeRow), tmp_path)
    assert back.modes_in_band == rows and back.load_values is None and back.names == band.names
    assert back.unit_values.tobytes() == band.unit_values.tobytes()
    fr = FrequencyResponse(np.array([1.0, 2.0]), RNG.standard_normal((2, 1, 2)) + 1j,
                           ("u",), ("y1", "y2"), ("N",), ("m", "m/s^2"), "eig", "sys",
                           np.array([False, True]))
    again = round_trip(fr, (FrequencyResponse,), tmp_path)
    assert again.response.tobytes() == fr.response.tobytes()
    assert again.at_pole.tolist() == [False, True] and again.outputs == fr.outputs


def test_reader_constructs_only_the_classes_named(tmp_path):
    p = tmp_path / "r.h5"
    with h5py.File(p, "w") as f:
        write_record(outer(), f.create_group("r"))
    with h5py.File(p, "r") as f, pytest.raises(FileFormatError, match="holds a 'Inner', "
                                                                      "expected one of"):
        read_record(f["r"], (Outer,))


def test_damaged_pools_are_refused(tmp_path):
    p = tmp_path / "r.h5"
    with h5py.File(p, "w") as f:
        write_record(outer(), f.create_group("r"))
    with h5py.File(p, "a") as f:
        data = f["r/pool_f8"][()]
        del f["r/pool_f8"]
        f["r/pool_f8"] = data[:-1]          # one entry short
        f["r/pool_i8"][0] = 7               # a changed value is read as it is
    with h5py.File(p, "r") as f, pytest.raises(ValueError, match="beyond the 64 entries"):
        read_record(f["r"], (Outer, Inner))


def test_values_without_an_hdf5_form_are_refused(tmp_path):
    @dataclasses.dataclass(frozen=True)
    class Bad:
        thing: object

    with h5py.File(tmp_path / "b.h5", "w") as f:
        with pytest.raises(ValidationError, match=r"Bad.thing holds a set"):
            write_record(Bad({1, 2}), f.create_group("b"))
        with pytest.raises(ValidationError, match="expected a dataclass, found dict"):
            write_record({"a": 1}, f.create_group("c"))


def test_record_files_check_format_version_and_class(tmp_path):
    p = save_record_file(Inner("x", np.ones(2)), tmp_path / "x.h5", "example")
    assert load_record_file(p, "example", (Inner,)).values.tolist() == [1.0, 1.0]
    with pytest.raises(FileFormatError, match="has format 'masst-example', expected "
                                              "'masst-other'"):
        load_record_file(p, "other", (Inner,))
    with pytest.raises(FileFormatError, match="format version 1; this MASST-py reads "
                                              "version 2"):
        load_record_file(p, "example", (Inner,), version=2)
    with pytest.raises(FileFormatError, match="holds a 'Inner', expected one of"):
        load_record_file(p, "example", (Outer,))
    with pytest.raises(FileFormatError, match="the CSV layout is an export"):
        load_record_file(tmp_path / "x.csv", "example", (Inner,))
    with pytest.raises(FileNotFoundError, match="no such file"):
        load_record_file(tmp_path / "none.h5", "example", (Inner,))


def test_read_h5_names_the_file_in_every_error(tmp_path):
    p = tmp_path / "t.h5"
    with write_h5(p) as f:
        f.attrs["format"], f.attrs["format_version"] = "masst-t", 1
        f["x"] = np.array([1.0 + 2.0j])
    with pytest.raises(FileFormatError, match=r"t.h5' is damaged or not a complete 'masst-t' "
                                              r"file \(KeyError"):
        with read_h5(p, "masst-t", "test") as f:
            f["missing"][()]
    # complex data where real numbers are wanted: refused, not cast silently
    with pytest.raises(FileFormatError, match="ComplexWarning"):
        with read_h5(p, "masst-t", "test") as f:
            np.asarray(f["x"][()], dtype=float)
    with pytest.raises(FileFormatError, match="t.h5': a message"):
        with read_h5(p, "masst-t", "test"):
            raise ValidationError("a message")
    with pytest.raises(ValidationError, match="^kept$"):
        with read_h5(p, "masst-t", "test", keep=(ValidationError,)):
            raise ValidationError("kept")
    with h5py.File(p, "a") as f:  # edited without re-sealing: the seal no longer matches
        f.attrs["format_version"] = True
    with pytest.raises(FileFormatError, match="has format version True"):
        with read_h5(p, "masst-t", "test"):
            pass
    with h5py.File(p, "a") as f:
        f.attrs["format_version"] = 1
    with pytest.raises(FileFormatError, match="t.h5' is damaged: its contents changed"):
        with read_h5(p, "masst-t", "test") as f:
            f["x"][()]
