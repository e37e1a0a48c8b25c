"""Tests of masst.io.unit_table: the tabled conversions are pint's, bit for bit."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from masst.errors import UnitError
from masst.io import unit_table, units

#: values of both signs and many magnitudes (the factor is a product: every value checks it)
VALUES = (1.0, -1.0, 0.1, 37.7, 330.0, -2.5e3, 1.2345678901234567e-7, 6.02e23, 2.0 ** -40)


def _installed_pint() -> str:
    import pint

    return pint.__version__


#: the table was generated with the installed pint: bit for bit; with another pint (a user's
#: machine), pint may multiply its definitions in another order: then a factor agrees to the
#: rounding of that chain (a product of at most 8 defined constants: 8 eps relative) and a
#: SI string names the same dimension (pint's spelling of it may differ)
SAME_PINT = _installed_pint() == unit_table.PINT_VERSION
FACTOR_RTOL = 0.0 if SAME_PINT else 8 * np.finfo(float).eps


def test_every_si_string_is_pints():
    assert len(unit_table.SI_UNITS) > 50
    ureg = units._registry()
    for unit, si in unit_table.SI_UNITS.items():
        if SAME_PINT:
            assert units._si_unit_by_pint(unit) == si, unit
        else:
            assert ureg.Quantity(1.0, si).dimensionality == \
                ureg.Quantity(1.0, units._si_unit_by_pint(unit)).dimensionality, unit


def test_every_factor_is_pints_bit_for_bit():
    # pint's own result for each value against value * the tabled factor: equal bits (with
    # the pint the table was made from; see FACTOR_RTOL)
    assert len(unit_table.FACTORS) > 500
    for (unit, target), factor in unit_table.FACTORS.items():
        for v in VALUES:
            by_pint = units._convert_by_pint(v, unit, target)
            assert abs(by_pint - v * factor) <= FACTOR_RTOL * abs(by_pint), (unit, target, v)
        assert units.convert(37.7, unit, target) == 37.7 * factor


def test_the_shipped_files_units_are_tabled():
    # the component types' declared units and the conversions the shipped files need
    from masst.parts.component_types import component_types

    declared = {o.unit for t in component_types().values() for o in t.options.values() if o.unit}
    assert declared <= set(unit_table.SI_UNITS)
    for unit in declared:
        si = unit_table.SI_UNITS[unit]
        assert unit == si or {(unit, si), (si, unit)} <= set(unit_table.FACTORS), unit


def test_building_the_shipped_assemblies_does_not_import_pint(tmp_path):
    # a fresh process: every unit of the shipped files comes from the table
    code = textwrap.dedent("""
        import sys
        from pathlib import Path
        from masst.loader.assembly_file import load_assembly
        for f in sorted(Path("assemblies").glob("*.yaml")):
            load_assembly(f).build()
        print(sorted(m for m in sys.modules if m == "pint" or m.startswith("pint.")))
    """)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_other_units_and_errors_go_through_pint():
    assert ("furlong", "m") not in unit_table.FACTORS
    assert units.convert(1.0, "furlong", "m") == units._convert_by_pint(1.0, "furlong", "m")
    assert units.si_unit("furlong") == "meter"
    with pytest.raises(UnitError, match="unknown unit in 'furlongz'"):
        units.convert(1.0, "furlongz", "m")
    with pytest.raises(UnitError, match="the dimensions differ"):
        units.convert(1.0, "kN", "m")
    with pytest.raises(UnitError, match="unknown unit 'kNz'"):
        units.si_unit("kNz")
    # the tabled path checks its input and its result as the pint path does
    with pytest.raises(UnitError, match="not a finite number"):
        units.convert(float("nan"), "kN", "N")
    with pytest.raises(UnitError, match="is not a finite number in N"):
        units.convert(1e306, "MN", "N")
    assert np.isinf(1e306 * unit_table.FACTORS[("MN", "N")])


def test_offset_units_are_not_tabled():
    for unit in ("degC", "degF", "kelvin"):
        assert unit not in unit_table.SI_UNITS
    assert units.convert(0.0, "degC", "kelvin") == 273.15
