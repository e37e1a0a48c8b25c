"""Tests of masst.identify.block: identified blocks as YAML component files."""

import numpy as np
import pytest
import yaml
from error_bounds import EPS, assert_within, fit_parameter_bound, formula_error, transfer_bound

from masst.errors import FileFormatError
from masst.identify import FRFEstimate, Seed000, Seed001, fit, load_block, save_block


@pytest.fixture(scope="module")
def seed001_fit():
    m = Seed001()
    p = m.from_published(-24.41, 0.17, 0.28, 2.65)  # NP-01 run 2 (seed 001 Table 3)
    f = np.linspace(0.5, 7.5, 71)
    e = FRFEstimate.from_response(f, m.response(p, f), input="seat_az", outputs="collective",
                                  input_unit="m/s^2", output_units="rad",
                                  metadata={"sources": ["np01_run2.csv"]})
    return fit(e, m, name="bdft_np01_run2")


def test_block_round_trip_is_exact(tmp_path, seed001_fit):
    path = save_block(seed001_fit, tmp_path, description="NP-01 run 2, synthetic")
    assert path == tmp_path / "bdft_np01_run2.yaml"
    blk = load_block(path)
    ref = seed001_fit.system
    # reference: the fitted block itself (repr floats round-trip exactly through YAML; the
    # block is rebuilt from its zpk: both realizations' solve bounds)
    for f in (0.5, 2.65, 7.5):
        s = 2j * np.pi * f
        bound = (transfer_bound(blk.A, blk.B, blk.C, s, blk.D)
                 + transfer_bound(ref.A, ref.B, ref.C, s, ref.D))
        assert_within(blk.evaluate(s)[0, 0], ref.evaluate(s)[0, 0], bound, "round trip")
    assert blk.name == "bdft_np01_run2" and blk.inputs == ("seat_az",)
    assert blk.outputs == ("collective",) and blk.output_units == ("rad",)
    meta = blk.metadata
    assert meta["model"]["name"] == "seed001"
    # the fit of noise-free data from mu = -24.41 deg/g: its rounding bound, in deg/g
    factor = seed001_fit.info[0].published_factor
    d_mu = fit_parameter_bound(seed001_fit, 2 * formula_error(seed001_fit.H_data))[0]
    assert_within(meta["model"]["parameters"]["mu"]["published_value"], -24.41,
                  d_mu * abs(factor) + 8 * EPS * 24.41, "published mu")
    assert meta["frf"]["sources"] == ["np01_run2.csv"]
    assert meta["description"] == "NP-01 run 2, synthetic"
    assert meta["provenance"]["masst_version"]
    doc = yaml.safe_load(path.read_text())
    assert doc["format"] == "masst-block" and doc["format_version"] == 1
    assert len(doc["zpk"]["poles"]) == 3 and doc["zpk"]["poles"][0] == [0.0, 0.0]


def test_seed000_block_in_percent(tmp_path):
    m = Seed000()
    p = m.from_poles(-6.6574 + 19.3086j, -4.9026 + 35.8785j, -3.5630 + 27.6716j, -2446.1)
    f = np.linspace(0.4, 7.0, 67)
    e = FRFEstimate.from_response(f, m.response(p, f), input_unit="m/s^2", output_units="%")
    blk = load_block(save_block(fit(e, m), tmp_path / "p1_50.yaml"))
    assert blk.output_units == ("%",) and blk.n_states == 4
    s = 2j * np.pi * 3.0
    # the fitted block against the generating formula: the fit's parameter bound carried
    # by the model's Jacobian, plus the block's solve and the formula's rounding
    r = fit(e, m)
    d_p = fit_parameter_bound(r, 2 * formula_error(r.H_data))
    want = m.evaluate(p, [s])[0]
    bound = (np.abs(m.jacobian(r.params, [s])[0]) @ d_p
             + transfer_bound(blk.A, blk.B, blk.C, s, blk.D)[0] + formula_error(want))
    assert_within(blk.evaluate(s)[0, 0], want, bound, "block in percent")


@pytest.mark.parametrize("text, match", [
    ("format: other\n", "'format' is 'other', expected 'masst-block'"),
    ("- a list\n", "'format' is 'list'"),
    ("format: masst-block\nformat_version: 2\n", "format_version 2 is not supported"),
    ("format: masst-block\nformat_version: 1\nname: x\ninput: {}\noutput: {}\n",
     "missing key 'zpk'"),
    ("format: masst-block\nformat_version: 1\nname: x\ninput: {}\noutput: {}\nzpk: 3\n",
     "key 'zpk' should be a dict"),
    ("format: masst-block\nformat_version: 1\nname: x\ninput: {}\noutput: {}\n"
     "zpk: {poles: [[1, 2, 3]], gain: 1}\n", "zpk.poles must be a list of"),
    ("format: masst-block\nformat_version: 1\nname: x\ninput: {}\noutput: {}\n"
     "zpk: {poles: [[-1, 2]], gain: 1}\n", "complex poles must come in conjugate pairs"),
    ("format: masst-block\nformat_version: 1\nname: x\ninput: {}\noutput: {}\n"
     "zpk: {poles: [], gain: one}\n", "key 'gain' should be a number"),
    ("format: [unclosed\n", "not valid YAML"),
])
def test_load_block_errors(tmp_path, text, match):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    with pytest.raises(FileFormatError, match=match) as info:
        load_block(p)
    assert str(p) in str(info.value)
