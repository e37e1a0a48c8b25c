"""Tests of masst.save / masst.load (HDF5) and MATLAB export."""

import os

import h5py
import numpy as np
import pytest
import scipy.io

from masst import Structure, System, load, save, save_mat
from masst.errors import FileFormatError, ValidationError
from masst.io import atomic_path


@pytest.fixture
def sys322():
    rng = np.random.default_rng(7)
    return System(rng.standard_normal((3, 3)), rng.standard_normal((3, 2)),
                  rng.standard_normal((2, 3)), rng.standard_normal((2, 2)),
                  inputs=["hub_fz", "theta_0"], outputs=["seat_az", "eye_az"],
                  states=["q", "q_dot", "lag"], input_units=["N", "rad"],
                  output_units=["m/s^2", "m/s^2"], name="heli",
                  metadata={"source": "test", "nested": {"values": [1, 2.5, None]},
                            "unicode": "Ω ≈ 330 rpm"})


def test_system_round_trip_exact(tmp_path, sys322):
    path = save(sys322, tmp_path / "m.h5")
    back = load(path)
    assert back == sys322  # bitwise matrices, names, units, metadata, name
    with h5py.File(path) as f:
        assert f.attrs["format"] == "masst-system" and f.attrs["format_version"] == 1


def test_structure_round_trip_exact(tmp_path):
    s = Structure(np.diag([1.0, 2.0]), np.zeros((2, 2)), [[3.0, -1], [-1, 1]],
                  dofs=["a.z", "b.rx", "c.y"], Phi=[[1, 0], [0, 1], [0.5, 0.5]],
                  Bf=[[1.0], [0.0]], inputs=["theta_0"], input_units=["rad"],
                  nodes={"a": (0, 0, 1.5), "b": (2, 0, 0)}, name="part",
                  metadata={"from": "unit test"})
    back = load(save(s, tmp_path / "s.h5"))
    for key in ("M", "C", "K", "Phi", "Bf"):
        np.testing.assert_array_equal(getattr(back, key), getattr(s, key))
    assert (back.dofs, back.coords, back.inputs, back.input_units) == (
        s.dofs, s.coords, s.inputs, s.input_units)
    assert dict(back.nodes) == dict(s.nodes) and back.symmetric and back.name == "part"
    assert dict(back.metadata) == {"from": "unit test"}


def test_truncated_file(tmp_path, sys322):
    path = save(sys322, tmp_path / "m.h5")
    data = path.read_bytes()
    bad = tmp_path / "trunc.h5"
    bad.write_bytes(data[: len(data) // 3])
    with pytest.raises(FileFormatError, match="trunc.h5"):
        load(bad)


def test_foreign_files(tmp_path):
    txt = tmp_path / "notes.h5"
    txt.write_text("not hdf5")
    with pytest.raises(FileFormatError, match="not a readable HDF5 file"):
        load(txt)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = 1
    with pytest.raises(FileFormatError, match="has format None, expected 'masst-system' or 'masst-structure'"):
        load(other)
    with h5py.File(other, "a") as f:
        f.attrs.update(format="masst-system", format_version=99, name="x", metadata="{}")
    with pytest.raises(FileFormatError, match="has format version 99; this MASST-py reads version 1"):
        load(other)
    with h5py.File(other, "a") as f:
        f.attrs["format_version"] = 1
    with pytest.raises(FileFormatError, match="other.h5' is damaged or not a complete"):
        load(other)
    with pytest.raises(FileNotFoundError, match="no such file"):
        load(tmp_path / "missing.h5")


def test_failed_write_keeps_previous_file(tmp_path, sys322):
    path = save(sys322, tmp_path / "m.h5")
    before = path.read_bytes()
    bad = sys322.replace(metadata={"x": object()})
    with pytest.raises(ValidationError, match="not JSON-compatible"):
        save(bad, path)
    # an exception in the middle of a write
    with pytest.raises(RuntimeError), atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(b"partial")
        raise RuntimeError("interrupted")
    assert path.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["m.h5"]  # no temporary left behind


def test_missing_folder(tmp_path, sys322):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        save(sys322, tmp_path / "nope" / "m.h5")


def test_mat_export(tmp_path, sys322):
    path = save_mat(sys322, tmp_path / "m.mat")
    data = scipy.io.loadmat(path)
    np.testing.assert_array_equal(data["A"], sys322.A)
    np.testing.assert_array_equal(data["D"], sys322.D)
    assert [str(x[0]) for x in data["InputName"][:, 0]] == list(sys322.inputs)
    assert [str(x[0]) for x in data["OutputUnit"][:, 0]] == list(sys322.output_units)
