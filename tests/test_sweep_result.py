"""Tests of masst.sweep.result: FrequencyResponse and FrequencyResponseBatch.

Expected values are built by hand (the response is data, not computed here):
closed-form magnitudes/phases of chosen complex numbers, and round trips
through CSV (Python's csv module) and HDF5 (h5py).
"""

import csv

import h5py
import numpy as np
import pytest

from masst.errors import DimensionError, FileFormatError, NameLookupError, ValidationError
from masst.io.frequency_response import load_frequency_response, save_frequency_response
from masst.sweep import FrequencyResponse, FrequencyResponseBatch


@pytest.fixture
def fr232():
    """2 outputs, 3 inputs, 2 frequencies, entries k + 1j * (10 o + i)."""
    o, i, k = np.meshgrid(np.arange(2), np.arange(3), np.arange(2), indexing="ij")
    resp = k + 1j * (10 * o + i)
    return FrequencyResponse(np.array([1.0, 2.0]), resp, ("f1", "f2", "f3"),
                             ("seat_az", "eye_az"), ("N", "N", "rad"), ("m/s^2", "m/s^2"),
                             "eig (test)", "plant")


def test_fields_are_frozen_and_read_only(fr232):
    assert fr232.response.shape == (2, 3, 2) and fr232.n_freq == 2
    with pytest.raises(ValueError, match="read-only"):
        fr232.response[0, 0, 0] = 1.0
    with pytest.raises(AttributeError):
        fr232.method = "x"
    np.testing.assert_allclose(fr232.omega, 2 * np.pi * np.array([1.0, 2.0]))
    assert fr232.at_pole.tolist() == [False, False]


def test_select_and_get(fr232):
    sub = fr232.select(outputs="eye_az", inputs=["f3", "f1"])
    assert sub.outputs == ("eye_az",) and sub.inputs == ("f3", "f1")
    assert sub.input_units == ("rad", "N")
    # entries by construction: k + 1j (10 o + i) with o = 1, i = 2 then 0
    np.testing.assert_array_equal(sub.response[0, 0], [0 + 12j, 1 + 12j])
    np.testing.assert_array_equal(sub.response[0, 1], [0 + 10j, 1 + 10j])
    np.testing.assert_array_equal(fr232.get("seat_az", "f2"), [0 + 1j, 1 + 1j])
    with pytest.raises(NameLookupError, match="unknown output 'seat_ax'.*did you mean 'seat_az'"):
        fr232.get("seat_ax", "f1")
    with pytest.raises(NameLookupError, match="unknown input 'u'"):
        fr232.select(inputs=["u"])


def test_magnitude_and_phase():
    # 1j, -1 then -1j: phases 90, 180, -90 degrees; unwrapped -90 becomes 270
    fr = FrequencyResponse([1.0, 2.0, 3.0], np.array([[[1j, -1, -1j]]]), ("u",), ("y",), ("",),
                           ("",), "m", "s")
    np.testing.assert_allclose(fr.magnitude[0, 0], [1, 1, 1])
    np.testing.assert_allclose(fr.phase_deg[0, 0], [90, 180, -90])
    np.testing.assert_allclose(fr.phase(unwrap=True)[0, 0], [90, 180, 270])
    np.testing.assert_allclose(fr.phase(deg=False)[0, 0], np.pi * np.array([0.5, 1, -0.5]))


def test_to_dataframe(fr232):
    df = fr232.to_dataframe()
    assert df.index.name == "freq_hz" and df.shape == (2, 6)
    assert df[("eye_az", "f3")].tolist() == [12j, 1 + 12j]


def test_to_csv_round_trip(fr232, tmp_path):
    path = tmp_path / "fr.csv"
    save_frequency_response(fr232, path)
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:3] == ["freq_hz", "Re seat_az / f1 [m/s^2/N]", "Im seat_az / f1 [m/s^2/N]"]
    assert rows[0][-1] == "Im eye_az / f3 [m/s^2/rad]"
    data = np.array(rows[1:], dtype=float)
    np.testing.assert_array_equal(data[:, 0], fr232.freq_hz)
    back = (data[:, 1::2] + 1j * data[:, 2::2]).T.reshape(2, 3, 2)
    np.testing.assert_array_equal(back, fr232.response)
    assert list(tmp_path.iterdir()) == [path]       # no temporary file left behind


def test_hdf5_round_trip(fr232, tmp_path):
    path = tmp_path / "fr.h5"
    save_frequency_response(fr232, path)
    back = load_frequency_response(path)
    np.testing.assert_array_equal(back.response, fr232.response)
    np.testing.assert_array_equal(back.freq_hz, fr232.freq_hz)
    np.testing.assert_array_equal(back.at_pole, fr232.at_pole)
    assert (back.inputs, back.outputs, back.input_units, back.output_units, back.method,
            back.system_name) == (fr232.inputs, fr232.outputs, fr232.input_units,
                                  fr232.output_units, fr232.method, fr232.system_name)


def test_hdf5_errors(tmp_path):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as h5:
        h5.attrs["format"] = "something"
    with pytest.raises(FileFormatError, match="has format 'something', expected 'masst.FrequencyResponse'"):
        load_frequency_response(other)
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    with pytest.raises(FileFormatError, match="bad.h5' is not a readable HDF5 file"):
        load_frequency_response(bad)


@pytest.mark.parametrize("kwargs, match", [
    (dict(freq_hz=np.ones((2, 1))), "freq_hz must be 1-D"),
    (dict(response=np.ones((2, 2, 2))), r"response has shape \(2, 2, 2\) but should be \(2, 3, 2\)"),
    (dict(input_units=("N",)), "1 input_units for 3 inputs"),
    (dict(at_pole=np.ones(3, bool)), r"at_pole has shape \(3,\)"),
])
def test_constructor_validation(fr232, kwargs, match):
    args = dict(freq_hz=fr232.freq_hz, response=fr232.response, inputs=fr232.inputs,
                outputs=fr232.outputs, input_units=fr232.input_units,
                output_units=fr232.output_units, method="m", system_name="s")
    args.update(kwargs)
    with pytest.raises(DimensionError, match=match):
        FrequencyResponse(**args)


def test_batch(fr232):
    resp = np.stack([fr232.response, 2 * fr232.response])
    b = FrequencyResponseBatch(fr232.freq_hz, resp, fr232.inputs, fr232.outputs,
                               fr232.input_units, fr232.output_units, ("m0", "m1"), ("a", "b"))
    assert len(b) == 2 and b[-1].system_name == "b" and b[1].method == "m1"
    np.testing.assert_array_equal(b[1].response, 2 * fr232.response)
    assert b.at_pole.shape == (2, 2)
    with pytest.raises(DimensionError, match="system index 2 out of range for a batch of 2"):
        b[2]
    with pytest.raises(ValidationError, match="index a FrequencyResponseBatch with an int"):
        b["a"]
    with pytest.raises(DimensionError, match="expected"):
        FrequencyResponseBatch(fr232.freq_hz, resp, fr232.inputs, fr232.outputs,
                               fr232.input_units, fr232.output_units, ("m0",), ("a",))


def test_save_refuses_a_file_it_did_not_write(fr232, tmp_path):
    from masst.io.outputs import OutputExistsError

    for name in ("fr.h5", "fr.csv"):
        foreign = tmp_path / name
        foreign.write_text("someone else's notes\n")
        with pytest.raises(OutputExistsError, match=name):
            save_frequency_response(fr232, foreign)
        assert foreign.read_text() == "someone else's notes\n"
        save_frequency_response(fr232, foreign, force=True)
        save_frequency_response(fr232, foreign)        # its own file: replaced
    with pytest.raises(ValidationError, match="fr.txt"):
        save_frequency_response(fr232, tmp_path / "fr.txt")
