"""Tests of masst.io.rotor_matrices (rotor matrices from comprehensive codes)."""

import json

import h5py
import numpy as np
import pytest
import scipy.io

from masst import Structure, couple
from masst.errors import DimensionError, FileFormatError, NameLookupError, ValidationError
from masst.io.rotor_matrices import read_rotor_matrices, write_rotor_matrices
from masst.parts.rotor import Blade, articulated_rotor


@pytest.fixture(scope="module")
def rotor():
    return articulated_rotor(Blade.uniform(40.0, 6.0, 0.3, c_lag=1500.0), n_blades=4,
                             omega=30.0, lock=8.0, hub_mass=80.0)


@pytest.mark.parametrize("target", ["rotor.h5", "rotor.mat", "rotor_csv"])
def test_round_trip_is_exact(rotor, tmp_path, target):
    path = write_rotor_matrices(rotor, tmp_path / target, source="unit test")
    back = read_rotor_matrices(path, name="imported")
    # reference: the written structure itself, bit for bit
    for key in ("M", "C", "K", "Bf", "Phi"):
        assert np.array_equal(getattr(back, key), getattr(rotor, key)), key
    assert back.coords == rotor.coords and back.dofs == rotor.dofs
    assert back.inputs == ("theta_0", "theta_1c", "theta_1s") and not back.symmetric
    assert back.metadata["omega_rad_s"] == 30.0 and back.metadata["n_blades"] == 4
    assert back.metadata["source"] == "unit test"


def test_imported_rotor_couples_to_an_airframe(rotor, tmp_path):
    back = read_rotor_matrices(write_rotor_matrices(rotor, tmp_path / "r.h5"))
    air = Structure(np.diag([3000.0] * 6), np.diag([1e3] * 6), np.diag([1e6] * 6),
                    dofs=[d for d in rotor.dofs], name="airframe")
    s = couple([air, back], [(f"airframe.{d}", f"rotor.{d}") for d in rotor.dofs])
    # the rotor's hub coordinates are eliminated, its MBC coordinates kept
    assert s.n_coords == rotor.n_coords
    assert "rotor.theta_0" in s.inputs


def test_hand_written_csv_layout(tmp_path):
    # a two-coordinate "comprehensive code" export: coning and hub heave
    folder = tmp_path / "code"
    folder.mkdir()
    np.savetxt(folder / "M.csv", [[2400.0, 600.0], [600.0, 4000.0]], delimiter=",")
    np.savetxt(folder / "C.csv", [[4780.0, 19121.0], [19121.0, 86048.0]], delimiter=",")
    np.savetxt(folder / "K.csv", [[3.1e6, 0.0], [0.0, 0.0]], delimiter=",")
    np.savetxt(folder / "B.csv", [[6.6e5], [2.97e6]], delimiter=",")
    (folder / "rotor.json").write_text(json.dumps(
        {"coords": ["beta_0", "hub.z"], "hub_dofs": ["hub.z"], "controls": ["theta_0"],
         "omega": 34.56, "n_blades": 5}))
    s = read_rotor_matrices(folder)
    assert s.dofs == ("hub.z",) and s.symmetric and s.Bf.shape == (2, 1)
    assert np.array_equal(s.Phi, [[0.0, 1.0]])


def test_default_control_names_and_char_matrix_names(tmp_path):
    n = 3
    scipy.io.savemat(tmp_path / "r.mat", {
        "M": np.eye(n), "C": np.zeros((n, n)), "K": np.eye(n), "B": np.ones((n, 3)),
        "coords": np.array(["b0  ", "hub.z", "b1c "]), "hub_dofs": np.array(["hub.z"]),
        "omega": 10.0, "n_blades": 3})
    s = read_rotor_matrices(tmp_path / "r.mat")
    assert s.coords == ("b0", "hub.z", "b1c") and s.inputs == ("theta_0", "theta_1c",
                                                              "theta_1s")


def test_errors(rotor, tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        read_rotor_matrices(tmp_path / "missing.h5")
    with pytest.raises(ValidationError, match="cannot tell the format"):
        read_rotor_matrices(tmp_path / "rotor.txt")
    with pytest.raises(ValidationError, match="format must be 'hdf5', 'mat' or 'csv'"):
        read_rotor_matrices(tmp_path / "x", format="xls")
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not hdf5")
    with pytest.raises(FileFormatError, match="not a readable HDF5 file"):
        read_rotor_matrices(bad)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.attrs["format"] = "something-else"
    with pytest.raises(FileFormatError, match="expected 'masst-rotor-matrices'"):
        read_rotor_matrices(other)
    p = write_rotor_matrices(rotor, tmp_path / "r.h5")
    with h5py.File(p, "a") as f:
        del f["K"]
    with pytest.raises(FileFormatError, match="required entry 'K' is missing"):
        read_rotor_matrices(p)
    p = write_rotor_matrices(rotor, tmp_path / "r2.h5")
    with h5py.File(p, "a") as f:
        del f["hub_dofs"]
        f["hub_dofs"] = np.array(["hub.q"], dtype=h5py.string_dtype())
    with pytest.raises(NameLookupError, match="unknown hub DOF 'hub.q'"):
        read_rotor_matrices(p)
    p = write_rotor_matrices(rotor, tmp_path / "r3.h5")
    with h5py.File(p, "a") as f:
        del f["C"]
        f["C"] = np.zeros((2, 2))
    with pytest.raises(DimensionError, match=r"C has shape \(2, 2\)"):
        read_rotor_matrices(p)
    with pytest.raises(FileFormatError, match="missing rotor.json"):
        (tmp_path / "empty").mkdir()
        read_rotor_matrices(tmp_path / "empty")
    with pytest.raises(ValidationError, match="expected a Structure"):
        write_rotor_matrices("rotor", tmp_path / "x.h5")


@pytest.mark.parametrize("target", ["rotor.h5", "rotor.mat", "rotor_csv"])
def test_a_previous_export_is_replaced(rotor, tmp_path, target):
    first = write_rotor_matrices(rotor, tmp_path / target, source="first")
    again = write_rotor_matrices(rotor, tmp_path / target, source="second")
    assert read_rotor_matrices(again).metadata["source"] == "second" and again == first


@pytest.mark.parametrize("target", ["rotor.h5", "rotor.mat"])
def test_a_foreign_file_is_refused_and_kept(rotor, tmp_path, target):
    from masst.io.outputs import OutputExistsError

    path = tmp_path / target
    path.write_bytes(b"the user's own file")
    with pytest.raises(OutputExistsError, match=f"{target}.*not written by MASST-py"):
        write_rotor_matrices(rotor, path)
    assert path.read_bytes() == b"the user's own file"
    assert sorted(p.name for p in tmp_path.iterdir()) == [target]   # no temporary left
    write_rotor_matrices(rotor, path, force=True)
    assert np.array_equal(read_rotor_matrices(path).K, rotor.K)


def test_a_foreign_csv_folder_is_refused_and_kept(rotor, tmp_path):
    from masst.io.outputs import OutputExistsError

    folder = tmp_path / "rotor_csv"
    folder.mkdir()
    (folder / "K.csv").write_text("1,2\n3,4\n")          # the user's K, no MASST-py export
    (folder / "notes.txt").write_text("mine")
    with pytest.raises(OutputExistsError, match="rotor_csv.*holds no MASST output"):
        write_rotor_matrices(rotor, folder)
    # refused before anything is written: nothing added, nothing replaced
    assert sorted(p.name for p in folder.iterdir()) == ["K.csv", "notes.txt"]
    assert (folder / "K.csv").read_text() == "1,2\n3,4\n"
    (folder / "K.csv").unlink()
    (folder / "rotor.json").write_text('{"coords": []}')  # a JSON file of the user's
    with pytest.raises(OutputExistsError, match="holds no MASST output"):
        write_rotor_matrices(rotor, folder)
    assert (folder / "rotor.json").read_text() == '{"coords": []}'
    write_rotor_matrices(rotor, folder, force=True)
    assert np.array_equal(read_rotor_matrices(folder).K, rotor.K)
    assert (folder / "notes.txt").read_text() == "mine"
    with pytest.raises(OutputExistsError, match="existing file"):
        write_rotor_matrices(rotor, folder / "notes.txt", format="csv")
    assert (folder / "notes.txt").read_text() == "mine"
