"""Round trips of the modal importers: OP2, F06, UFF 55/58, HDF5/NPZ/CSV tables.

Each file is written in its format by the format's own library where one exists
(pyNastran's OP2 and F06 writers, pyuff's UFF writer) and read back by masst.
"""

import json

import fuzz_harness
import numpy as np
import pytest
from error_bounds import gamma

from masst.errors import FileFormatError, ValidationError
from masst.io.modal_tables import load_modal_table, save_modal_table
from masst.io.nastran import read_f06_modes, read_op2_modes
from masst.io.uff import read_uff_frf, read_uff_modes, write_uff_frf, write_uff_modes
from masst.parts.modal import ModalData
from masst.sweep.result import FrequencyResponse

COMPS = ("x", "y", "z", "rx", "ry", "rz")
GRIDS = np.array([101, 205, 307, 400])


@pytest.fixture
def modes4x3():
    """3 modes (one rigid) at 4 nodes, 6 DOF each, seeded."""
    rng = np.random.default_rng(42)
    names = ["seat", "hub", "n307", "tail"]
    return ModalData(freq_hz=[0.0, 6.25, 11.5], shapes=rng.standard_normal((24, 3)),
                     dofs=[f"{n}.{c}" for n in names for c in COMPS],
                     generalized_mass=[1.0, 2.5, 0.75],
                     nodes={n: tuple(rng.standard_normal(3)) for n in names},
                     mode_ids=[1, 2, 3], metadata={"source": "test", "units": {"x": "m"}})


# -- NASTRAN -------------------------------------------------------------------------
def write_op2(path, modes: ModalData, with_lama=True):
    """Write a SOL 103-like OP2 with pyNastran's writer (shared with the fuzz tests)."""
    return fuzz_harness.write_op2(path, modes, grids=GRIDS, with_lama=with_lama)


def test_op2_round_trip(tmp_path, modes4x3):
    write_op2(tmp_path / "modes.op2", modes4x3)
    names = dict(zip(GRIDS.tolist(), modes4x3.node_names(), strict=True))
    md = read_op2_modes(tmp_path / "modes.op2", node_names=names)
    # OP2 stores float32: the reference is the float32-rounded input, exactly
    np.testing.assert_array_equal(md.shapes, modes4x3.shapes.astype("float32"))
    eig32 = ((2 * np.pi * modes4x3.freq_hz) ** 2).astype("float32").astype(float)
    np.testing.assert_array_equal(md.freq_hz, np.sqrt(eig32) / (2 * np.pi))
    # against the input: float32 eigenvalue (u32 = 2^-24), halved by the sqrt, plus the
    # double roundings of (2 pi f)^2, sqrt and / 2 pi on either side (gamma_k)
    np.testing.assert_allclose(md.freq_hz, modes4x3.freq_hz, rtol=2.0 ** -25 + gamma(12))
    np.testing.assert_array_equal(md.generalized_mass, modes4x3.generalized_mass)
    assert md.dofs == modes4x3.dofs and md.mode_ids.tolist() == [1, 2, 3]
    for n, xyz in modes4x3.nodes.items():
        np.testing.assert_array_equal(md.nodes[n], np.float32(xyz))
    assert md.metadata["generalized_mass"] == "LAMA"
    sub = read_op2_modes(tmp_path / "modes.op2", grids=[400, 101])
    assert sub.dofs[:2] == ("g400.x", "g400.y") and sub.shapes.shape == (12, 3)


def test_op2_without_lama_assumes_mass_normalized(tmp_path, modes4x3):
    write_op2(tmp_path / "nolama.op2", modes4x3, with_lama=False)
    md = read_op2_modes(tmp_path / "nolama.op2")
    np.testing.assert_array_equal(md.generalized_mass, 1.0)
    assert "assumed 1" in md.metadata["generalized_mass"]


def test_op2_errors(tmp_path, modes4x3):
    write_op2(tmp_path / "m.op2", modes4x3)
    with pytest.raises(ValidationError, match=r"grids \[999\] are not in"):
        read_op2_modes(tmp_path / "m.op2", grids=[999])
    with pytest.raises(FileFormatError, match="no eigenvectors for subcase 7"):
        read_op2_modes(tmp_path / "m.op2", subcase=7)
    (tmp_path / "junk.op2").write_bytes(b"\x00" * 64)
    with pytest.raises(FileFormatError, match="cannot be read by pyNastran"):
        read_op2_modes(tmp_path / "junk.op2")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        read_op2_modes(tmp_path / "none.op2")


def test_f06_round_trip(tmp_path, modes4x3):
    vec, op2 = write_op2(tmp_path / "m.op2", modes4x3)
    path = tmp_path / "modes.f06"
    with open(path, "w") as f:  # pyNastran's own F06 writers for both tables
        op2.eigenvalues["MODES"].write_f06(f, header=[], page_stamp="PAGE %s\n", page_num=1)
        vec.write_f06(f, header=[], page_stamp="PAGE %s\n", page_num=2)
    names = dict(zip(GRIDS.tolist(), modes4x3.node_names(), strict=True))
    md = read_f06_modes(path, node_names=names, nodes=modes4x3.nodes, output_in_basic=True)
    # F06 prints 7 significant digits (E13.6): the reference is the input so rounded
    rounded = np.vectorize(lambda v: float(f"{v:.6E}"))
    np.testing.assert_array_equal(md.shapes, rounded(modes4x3.shapes.astype("float32")))
    np.testing.assert_array_equal(md.freq_hz, rounded(modes4x3.freq_hz.astype("float32")))
    np.testing.assert_array_equal(md.generalized_mass, modes4x3.generalized_mass)
    assert md.nodes == modes4x3.nodes
    (tmp_path / "empty.f06").write_text("nothing\n")
    with pytest.raises(FileFormatError, match="no 'R E A L   E I G E N V A L U E S'"):
        read_f06_modes(tmp_path / "empty.f06")


# -- UFF -----------------------------------------------------------------------------
def test_uff55_round_trip(tmp_path, modes4x3):
    numbers = write_uff_modes(modes4x3, tmp_path / "modes.uff")
    md = read_uff_modes(tmp_path / "modes.uff", node_names={v: k for k, v in numbers.items()})
    # pyuff writes dataset 55 as E13.5: the reference is the input so rounded, exactly
    rounded = np.vectorize(lambda v: float(f"{v:13.5e}"))
    np.testing.assert_array_equal(md.shapes, rounded(modes4x3.shapes))
    np.testing.assert_array_equal(md.freq_hz, modes4x3.freq_hz)
    np.testing.assert_array_equal(md.generalized_mass, modes4x3.generalized_mass)
    assert md.dofs == modes4x3.dofs and md.mode_ids.tolist() == [1, 2, 3]
    for n, xyz in modes4x3.nodes.items():
        # dataset 15 prints coordinates as E13.5: the input so rounded, exactly
        np.testing.assert_array_equal(md.nodes[n], rounded(np.asarray(xyz)))


def test_uff58_round_trip(tmp_path):
    rng = np.random.default_rng(7)
    f = np.linspace(0.5, 40.0, 80)
    R = rng.standard_normal((2, 2, 80)) + 1j * rng.standard_normal((2, 2, 80))
    fr = FrequencyResponse(f, R, ("hub.z:force", "hub.ry:force"), ("seat.z:acc", "pedal.y:vel"),
                           ("N", "N*m"), ("m/s^2", "m/s"), "model", "heli")
    numbers = write_uff_frf(fr, tmp_path / "frf.uff")
    back = read_uff_frf(tmp_path / "frf.uff", node_names={v: k for k, v in numbers.items()})
    assert back.outputs == fr.outputs and back.inputs == fr.inputs
    assert back.output_units == ("m/s^2", "m/s") and back.input_units == ("N", "N*m")
    # pyuff writes dataset 58 in double precision as E20.11: 12 significant digits
    rounded = np.vectorize(lambda v: float(f"{v:20.11e}"))
    np.testing.assert_array_equal(back.response.real, rounded(R.real))
    np.testing.assert_array_equal(back.response.imag, rounded(R.imag))
    # start and increment (0.5, 0.5) are exact in record 7's E13.5 and in binary, and
    # pyuff's start + k * increment is exact for them
    np.testing.assert_array_equal(back.freq_hz, f)


def test_uff_errors(tmp_path, modes4x3):
    import pyuff

    write_uff_modes(modes4x3, tmp_path / "m.uff")
    with pytest.raises(FileFormatError, match="no dataset 58"):
        read_uff_frf(tmp_path / "m.uff")
    units = pyuff.prepare_164(units_code=2, units_description="mm", temp_mode=1, length=1000.0,
                              force=1.0, temp=1.0, temp_offset=273.15, return_full_dict=True)
    units["length"] = -1000.0
    pyuff.UFF(str(tmp_path / "neg.uff")).write_sets([units], mode="overwrite")
    with pytest.raises(FileFormatError, match="expected positive numbers"):
        read_uff_modes(tmp_path / "neg.uff")
    units["length"] = 1.0
    pyuff.UFF(str(tmp_path / "si.uff")).write_sets([units], mode="overwrite")
    with pytest.raises(FileFormatError, match="no dataset 55 or 2414 with analysis type 2"):
        read_uff_modes(tmp_path / "si.uff")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        read_uff_modes(tmp_path / "none.uff")
    with pytest.raises(ValidationError, match="no node number for nodes"):
        write_uff_modes(modes4x3, tmp_path / "x.uff", node_numbers={"seat": 1})
    bad = FrequencyResponse([1.0, 2.0], np.ones((1, 1, 2)), ("u",), ("seat.z:acc",), ("N",),
                            ("m/s^2",), "m", "s")
    with pytest.raises(ValidationError, match="signal 'u' must be"):
        write_uff_frf(bad, tmp_path / "y.uff")


# -- HDF5 / NPZ / CSV ------------------------------------------------------------------
@pytest.mark.parametrize("ext", [".h5", ".npz", ".csv"])
def test_modal_table_round_trip_is_exact(tmp_path, modes4x3, ext):
    save_modal_table(modes4x3, tmp_path / f"modes{ext}")
    md = load_modal_table(tmp_path / f"modes{ext}")
    for key in ("freq_hz", "shapes", "generalized_mass", "mode_ids"):
        np.testing.assert_array_equal(getattr(md, key), getattr(modes4x3, key))
    assert md.dofs == modes4x3.dofs and dict(md.nodes) == dict(modes4x3.nodes)
    assert md.metadata["units"] == {"x": "m"} and md.metadata["file"].endswith(ext)


def test_modal_table_errors(tmp_path, modes4x3):
    with pytest.raises(FileFormatError, match="unknown extension '.txt'"):
        save_modal_table(modes4x3, tmp_path / "m.txt")
    with pytest.raises(ValidationError, match="expected ModalData"):
        save_modal_table({"freq_hz": []}, tmp_path / "m.h5")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_modal_table(tmp_path / "none.h5")
    save_modal_table(modes4x3, tmp_path / "m.npz")
    z = dict(np.load(tmp_path / "m.npz"))
    z["format_version"] = np.array(9)
    np.savez(tmp_path / "v9.npz", **z)
    with pytest.raises(FileFormatError, match="format version 9"):
        load_modal_table(tmp_path / "v9.npz")
    del z["shapes"]
    z["format_version"] = np.array(1)
    np.savez(tmp_path / "noshapes.npz", **z)
    with pytest.raises(FileFormatError, match="missing array 'shapes'"):
        load_modal_table(tmp_path / "noshapes.npz")
    (tmp_path / "bad.h5").write_bytes(b"not hdf5")
    with pytest.raises(FileFormatError, match="not a readable HDF5"):
        load_modal_table(tmp_path / "bad.h5")
    save_modal_table(modes4x3, tmp_path / "m.csv")
    text = (tmp_path / "m.csv").read_text().splitlines()
    (tmp_path / "short.csv").write_text("\n".join(text[:-1] + ["node:tail,1.0"]) + "\n")
    with pytest.raises(FileFormatError, match="every DOF row needs 3 values"):
        load_modal_table(tmp_path / "short.csv")
    (tmp_path / "foreign.csv").write_text("a,b\n1,2\n")
    with pytest.raises(FileFormatError, match="first line must be"):
        load_modal_table(tmp_path / "foreign.csv")
    assert json.loads(text[1].split(":", 1)[1])["source"] == "test"
