"""UFF datasets of FE and test programs: 2411/2414 modes, units 164, FRFs of ordinate type 1.

Files written by pyuff's own writers; references computed here from the definition
of dataset 164 (``SI value = file value / factor``; the mass unit is force s^2 / length).
"""

import fuzz_harness as fh
import numpy as np
import pytest
import pyuff
from error_bounds import gamma

from masst.errors import ComplexModesError, FileFormatError, ValidationError
from masst.io.uff import read_uff_frf, read_uff_modes, write_uff_frf
from masst.sweep.result import FrequencyResponse

NODES = np.array([3, 8, 21])
XYZ = np.array([[0.0, 125.0, -50.0], [1000.0, 0.0, 250.0], [-375.0, 62.5, 0.0]])
FREQ = np.array([4.25, 11.0])
MASS = np.array([2.5, 0.75])


def sets_2411_2414(shapes):
    """Nodes (2411) and one 2414 normal-mode dataset per mode (6 values per node)."""
    return fh.uff_2414_sets(NODES, XYZ, FREQ, MASS, shapes)


def units_164(length, force, name):
    return pyuff.prepare_164(units_code=9, units_description=name, temp_mode=1, length=length,
                             force=force, temp=1.0, temp_offset=273.15, return_full_dict=True)


def write(path, sets):
    pyuff.UFF(str(path)).write_sets(sets, mode="overwrite")


@pytest.fixture
def shapes():
    return np.random.default_rng(11).standard_normal((FREQ.size, NODES.size, 6)).round(4)


def test_modes_from_2414_with_nodes_from_2411(tmp_path, shapes):
    write(tmp_path / "m.uff", sets_2411_2414(shapes))
    md = read_uff_modes(tmp_path / "m.uff")
    np.testing.assert_array_equal(md.shapes, shapes.reshape(FREQ.size, -1).T)
    np.testing.assert_array_equal(md.freq_hz, FREQ)
    np.testing.assert_array_equal(md.generalized_mass, MASS)
    assert md.mode_ids.tolist() == [1, 2] and md.dofs[:2] == ("n3.x", "n3.y")
    for num, xyz in zip(NODES, XYZ, strict=True):
        np.testing.assert_array_equal(md.nodes[f"n{num}"], xyz)
    assert md.metadata["source"] == "UFF dataset 2414 (pyuff)"


def test_units_dataset_164_is_converted(tmp_path, shapes):
    # millimetres and newtons: length factor 1000, force factor 1 -> mass unit 1000 kg
    write(tmp_path / "mm.uff", [units_164(1000.0, 1.0, "mm newton")] + sets_2411_2414(shapes))
    md = read_uff_modes(tmp_path / "mm.uff")
    si = shapes.copy()
    si[..., :3] /= 1000.0
    # 164 stores its factors with 17 digits (exact); rounding counts (gamma_k): masst
    # 1 / 1000 and x * it (2) against x / 1000 (1)
    np.testing.assert_allclose(md.shapes, si.reshape(FREQ.size, -1).T, rtol=gamma(3))
    # mass_kg = 1 / length_m (2), length_m ** 2 (3), their product, x mu (7); here / 1e6 (1)
    np.testing.assert_allclose(md.generalized_mass, MASS * 1000.0 / 1000.0 ** 2, rtol=gamma(8))
    np.testing.assert_allclose(md.nodes["n8"], XYZ[1] / 1000.0, rtol=gamma(3))
    assert md.metadata["source_units"]["length_m"] == 1e-3       # 1 / 1000.0: correctly rounded
    assert md.metadata["source_units"]["mass_kg"] == pytest.approx(1000.0, rel=gamma(2))
    with pytest.raises(ValidationError, match="declares its units in dataset 164"):
        read_uff_modes(tmp_path / "mm.uff", units="mm-t-s")
    # the same file without 164, declared by the caller
    write(tmp_path / "bare.uff", sets_2411_2414(shapes))
    declared = read_uff_modes(tmp_path / "bare.uff", units="mm-t-s")
    # the same factors (1 / 1000.0 == 1e-3, 1 / 1e-3 == 1000.0) in the same operations
    np.testing.assert_array_equal(declared.shapes, md.shapes)
    np.testing.assert_array_equal(declared.generalized_mass, md.generalized_mass)


def frf_set(tmp_path, data, freq, *, ordinate, rsp_dir=3, ref_dir=3):
    """A complete dataset 58 (written by masst, read back by pyuff), then edited."""
    fr = FrequencyResponse(freq, data[None, None, :], ("n1.z:force",), ("n2.z:acc",), ("N",),
                           ("m/s^2",), "m", "s")
    write_uff_frf(fr, tmp_path / "seed58.uff", node_numbers={"n1": 1, "n2": 2})
    s = pyuff.UFF(str(tmp_path / "seed58.uff")).read_sets()
    s.update(ordinate_spec_data_type=ordinate, rsp_dir=rsp_dir, ref_dir=ref_dir)
    return s


def test_frf_of_ordinate_type_1_takes_the_declared_quantity(tmp_path):
    f = np.linspace(1.0, 8.0, 8)
    h = np.exp(1j * f) / f
    write(tmp_path / "g.uff", [frf_set(tmp_path, h, f, ordinate=1, rsp_dir=0, ref_dir=0)])
    with pytest.raises(FileFormatError, match="ordinate type 1.*pass quantity="):
        read_uff_frf(tmp_path / "g.uff")
    with pytest.raises(FileFormatError, match="direction 0.*scalar_direction="):
        read_uff_frf(tmp_path / "g.uff", quantity="acc")
    fr = read_uff_frf(tmp_path / "g.uff", quantity="acc", scalar_direction="z")
    assert fr.outputs == ("n2.z:acc",) and fr.inputs == ("n1.z:force",)
    assert fr.output_units == ("m/s^2",)
    rounded = np.vectorize(lambda v: float(f"{v:20.11e}"))   # pyuff writes E20.11
    np.testing.assert_array_equal(fr.response[0, 0].real, rounded(h.real))
    write(tmp_path / "typed.uff", [frf_set(tmp_path, h, f, ordinate=12)])
    with pytest.raises(ValidationError, match="ordinate type 12"):
        read_uff_frf(tmp_path / "typed.uff", quantity="vel")


def test_frf_units_164_factors(tmp_path):
    # inches and pound-force: factors 1/0.0254 and 1/4.4482216152605 (SI = value / factor)
    lbf = 0.45359237 * 9.80665
    f = np.linspace(1.0, 8.0, 8)
    h = (1.0 + 2j) * f
    write(tmp_path / "in.uff", [units_164(1 / 0.0254, 1 / lbf, "in lbf"),
                                frf_set(tmp_path, h, f, ordinate=12), frf_set(tmp_path, h, f, ordinate=12, rsp_dir=4,
                                                                    ref_dir=-5)])
    fr = read_uff_frf(tmp_path / "in.uff")
    rounded = np.vectorize(lambda v: float(f"{v:20.11e}"))
    hr = rounded(h.real) + 1j * rounded(h.imag)
    i_acc, i_rot = fr.outputs.index("n2.z:acc"), fr.outputs.index("n2.rx:acc")
    i_f, i_m = fr.inputs.index("n1.z:force"), fr.inputs.index("n1.ry:force")
    # data exact (same E20.11 digits), factors exact (164's 17 digits); rounding counts:
    # 1 / (1 / 0.0254), 1 / (1 / lbf) (2 + 2), their quotient, x data (6); here 2
    np.testing.assert_allclose(fr.response[i_acc, i_f], hr * 0.0254 / lbf, rtol=gamma(8))
    # rad/s^2 per (lbf in): a moment input, sign of the negative direction folded in
    # (2 + 2), product, 1 / it, x data (7); here 2
    np.testing.assert_allclose(fr.response[i_rot, i_m], -hr / (lbf * 0.0254), rtol=gamma(9))


def test_complex_modes_and_group_printout(tmp_path, capsys):
    # dataset 55, analysis type 3 (complex eigenvalue), laid out as a test program writes it
    (tmp_path / "c.uff").write_text("""    -1
    55
complex mode
NONE
NONE
NONE
NONE
         1         3         2         8         5         3
         3         6         0         1
-1.000000E-01 4.000000E+01 1.000000E+00 1.000000E+00 1.000000E+00-1.000000E+00
         1
 1.000000E+00 0.000000E+00 0.000000E+00 0.000000E+00 0.000000E+00 0.000000E+00
         2
 0.000000E+00 5.000000E-01 0.000000E+00 0.000000E+00 1.000000E+00 0.000000E+00
    -1
""")
    with pytest.raises(ComplexModesError, match="complex modes only.*analysis type 3"):
        read_uff_modes(tmp_path / "c.uff")
    groups = pyuff.prepare_2467(groups=[{"group_number": 1, "group_name": "left wing",
                                         "entity_type_code": [7, 7], "entity_tag": [3, 8],
                                         "entity_node_leaf_id": [0, 0],
                                         "entity_component_id": [0, 0],
                                         **{f"active_{kind}_set_no_for_group": 0 for kind in
                                            ("constraint", "restraint", "load", "dof",
                                             "temperature", "contact")}}],
                                return_full_dict=True)
    write(tmp_path / "g.uff", [sets_2411_2414(np.zeros((2, 3, 6)))[0], groups])
    capsys.readouterr()
    with pytest.raises(FileFormatError, match="no dataset 55 or 2414"):
        read_uff_modes(tmp_path / "g.uff")
    assert capsys.readouterr().out == ""
