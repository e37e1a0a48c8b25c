"""Vertical chains and base excitation (masst.parts.biodynamics.lumped)."""

import numpy as np
import pytest
from error_bounds import EPS

from masst import Structure
from masst.errors import DuplicateNameError, NameLookupError, OutOfRangeError, ValidationError
from masst.parts.biodynamics import Chain, Segment, base_excitation, clamp


def two_mass():
    return Chain("base", (Segment("a", 2.0, 1000.0, 3.0), Segment("b", 1.0, 500.0, 1.0)))


def test_chain_matrices():
    s = two_mass().to_structure("c", base_mass=4.0, aliases={"top": "b"})
    # hand-assembled: links base-a (1000, 3) and a-b (500, 1)
    np.testing.assert_array_equal(s.K, [[1000, -1000, 0], [-1000, 1500, -500], [0, -500, 500]])
    np.testing.assert_array_equal(s.C, [[3, -3, 0], [-3, 4, -1], [0, -1, 1]])
    np.testing.assert_array_equal(s.M, np.diag([4.0, 2.0, 1.0]))
    assert s.dofs == ("base.z", "a.z", "b.z", "top.z") and not s.allow_singular_mass
    np.testing.assert_array_equal(s.Phi[3], [0, 0, 1])


def test_clamp_keeps_labels():
    s = clamp(two_mass().to_structure("c"), "base.z")
    assert s.n_coords == 2 and s.dofs == ("base.z", "a.z", "b.z")
    np.testing.assert_array_equal(s.Phi[0], [0.0, 0.0])


def test_base_excitation_with_a_grounded_structure():
    # a mass tied to the base and to ground: the base motion is not a rigid mode, so the
    # apparent mass comes from the base force; reference solved by hand:
    # (k1 + k2 - w^2 m) x = k1 x_b,  F = k1 (x_b - x)
    m, k1, k2 = 2.0, 1000.0, 300.0
    s = Structure([[0.0, 0.0], [0.0, m]], np.zeros((2, 2)),
                  [[k1, -k1], [-k1, k1 + k2]], dofs=["b.z", "m.z"], allow_singular_mass=True,
                  name="g")
    f = np.array([0.5, 2.0, 7.0])
    w = 2 * np.pi * f
    r = base_excitation(s, "b.z", f)
    x = k1 / (k1 + k2 - w ** 2 * m)
    # a 1x1 solve either side: the denominator k1 + k2 - w^2 m cancels by
    # kappa = (k1 + k2 + w^2 m) / |k1 + k2 - w^2 m| (at most 2 here), so each side errs by
    # (4 + 3 kappa) eps; 1 - x cancels by (1 + |x|) / |1 - x|, plus 8 eps for the force
    kappa = (k1 + k2 + w ** 2 * m) / np.abs(k1 + k2 - w ** 2 * m)
    rtol_x = 2 * (4 + 3 * kappa) * EPS
    np.testing.assert_array_less(np.abs(r.of("m.z") - x), rtol_x * np.abs(x))
    am = k1 * (1 - x) / (-w ** 2)
    rtol_am = rtol_x * np.abs(x) * (1 + np.abs(x)) / np.abs(1 - x) + 8 * EPS
    np.testing.assert_array_less(np.abs(r.apparent_mass - am), rtol_am * np.abs(am))


def test_errors():
    with pytest.raises(ValidationError, match="at least one segment"):
        Chain("base", ())
    with pytest.raises(ValidationError, match="segments must be Segment"):
        Chain("base", (("a", 1.0, 1.0, 1.0),))
    with pytest.raises(DuplicateNameError, match=r"node names \['a'\] used twice"):
        Chain("a", (Segment("a", 1.0, 1.0, 1.0),))
    with pytest.raises(ValidationError, match="without dots"):
        Segment("a.b", 1.0, 1.0, 1.0)
    with pytest.raises(NameLookupError, match="unknown segment 'c'"):
        two_mass().segment("c")
    with pytest.raises(NameLookupError, match="unknown node 'zz'"):
        two_mass().to_structure("c", aliases={"top": "zz"})
    with pytest.raises(DuplicateNameError, match="alias 'a' is already a node"):
        two_mass().to_structure("c", aliases={"a": "b"})
    with pytest.raises(ValidationError, match="base_mass must be finite and >= 0"):
        two_mass().to_structure("c", base_mass=-1.0)
    s = two_mass().to_structure("c")
    with pytest.raises(OutOfRangeError, match="must be finite and > 0 Hz"):
        base_excitation(s, "base.z", [0.0, 1.0])
    with pytest.raises(ValidationError, match="non-empty 1-D array"):
        base_excitation(s, "base.z", [[1.0, 2.0]])
    with pytest.raises(NameLookupError, match="unknown DOF 'c.z'"):
        base_excitation(s, "base.z", [1.0]).of("c.z")
    modal = Structure([[1.0]], [[0.0]], [[10.0]], dofs=["n.z"], Phi=[[0.5]], name="modal")
    with pytest.raises(ValidationError, match="not a coordinate of its own"):
        clamp(modal, "n.z")
