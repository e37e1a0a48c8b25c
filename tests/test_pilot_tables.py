"""Pilot data tables (masst.parts.biodynamics.tables): shipped files, SI conversion, errors."""

import math

import error_bounds as eb
import pytest

from masst.errors import FileFormatError, NameLookupError, UnitError
from masst.parts.biodynamics.tables import G0, load_table, pilot_data_dir, table_names, to_si

SHIPPED = ["bdft_mayo", "bdft_seed000_collective", "bdft_seed001_collective",
           "body_boileau_rakheja", "eyes", "lower_limbs", "lower_limbs_physiological",
           "seat_cushion"]

GOOD = """
name: demo
title: Demo
provenance: {publication: somewhere, status: assumed}
units: {k: kN/m, p: rad/s}
rows:
  a: {k: 2.5, p: [-1.0, 3.0], link: x}
"""


def write(tmp_path, text, name="demo"):
    (tmp_path / f"{name}.yaml").write_text(text, encoding="utf-8")
    return tmp_path


def test_shipped_tables_load_with_provenance():
    assert table_names() == SHIPPED
    for name in SHIPPED:
        t = load_table(name)
        assert t.provenance["publication"] and t.provenance["status"]
        assert t.path.startswith(str(pilot_data_dir()))
    # what the sources did not print says so
    assert load_table("body_boileau_rakheja").provenance["status"] == "recalled"
    assert load_table("seat_cushion").row_notes["cushion"]["assumed"] == ["m"]
    assert "recalled" in load_table("bdft_mayo").row_notes["ectomorphic"]["status"]
    assert load_table("eyes").provenance["status"] == "chosen"


def test_conversions():
    # each factor checked against its definition
    assert to_si(22.6, "kN/m") == (22600.0, "N/m")
    assert to_si(44.3, "kN s/m") == (44300.0, "N s/m")
    # rounding counts: 350 x 1e-3 (a rounded factor and the product) against the literal
    # 0.35; 2 pi f (2 roundings) on each side; deg -> rad / g (3 roundings) on each side
    mm, unit_m = to_si(350.0, "mm")
    assert unit_m == "m"
    eb.assert_within(mm, 0.35, eb.gamma(3) * 0.35, "mm")
    eb.assert_within(to_si(2.42, "Hz")[0], 2 * math.pi * 2.42, 2 * eb.gamma(2) * 2 * math.pi * 2.42,
                     "Hz")
    mu, unit = to_si(-10.95, "deg/g")
    want = math.radians(-10.95) / 9.80665
    assert unit == "rad/(m/s^2)"
    eb.assert_within(mu, want, 2 * eb.gamma(4) * abs(want), "deg/g")
    assert G0 == 9.80665
    t = load_table("bdft_seed001_collective")
    assert t.published["NP-01/run1"]["w0"] == 2.42
    eb.assert_within(t.si["NP-01/run1"]["w0"], 2 * math.pi * 2.42,
                     2 * eb.gamma(2) * 2 * math.pi * 2.42, "w0")
    assert t.extra["inceptor"]["length"] == {"value": 350, "unit": "mm"}


def test_complex_pairs_and_notes(tmp_path):
    t = load_table("demo", write(tmp_path, GOOD))
    assert t.si["a"]["p"] == complex(-1.0, 3.0) and t.si["a"]["k"] == 2500.0
    assert t.row_notes["a"] == {"link": "x"}
    rec = t.provenance_record("a")
    assert rec["values_published"] == {"k": 2.5, "p": [-1.0, 3.0]} and rec["row"] == "a"


@pytest.mark.parametrize("text, exc, match", [
    ("a: [1, 2", FileFormatError, "not valid YAML"),
    ("- 1\n- 2\n", FileFormatError, "expected a mapping at the top level"),
    (GOOD.replace("title: Demo\n", ""), FileFormatError, "missing top-level key 'title'"),
    (GOOD.replace("name: demo", "name: other"), FileFormatError, "'name' is 'other'"),
    (GOOD.replace("publication: somewhere, ", ""), FileFormatError,
     "missing provenance.publication"),
    (GOOD.replace("k: 2.5, ", ""), FileFormatError, r"rows.a lacks the columns \['k'\]"),
    (GOOD.replace("k: 2.5", "k: many"), FileFormatError, "rows.a.k: expected a number"),
    (GOOD.replace("k: 2.5", "k: true"), FileFormatError, "rows.a.k: expected a number"),
    (GOOD.replace("kN/m", "lbf/in"), UnitError, "unknown published unit 'lbf/in'"),
    (GOOD.replace("rows:\n  a: {k: 2.5, p: [-1.0, 3.0], link: x}", "rows: {}"),
     FileFormatError, "'rows' must be a non-empty mapping"),
])
def test_malformed_files(tmp_path, text, exc, match):
    with pytest.raises(exc, match=match):
        load_table("demo", write(tmp_path, text))


def test_unknown_table():
    with pytest.raises(NameLookupError, match="did you mean 'seat_cushion'"):
        load_table("seat_cushon")
