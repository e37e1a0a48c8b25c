"""Tests of masst.parts.cbcheck (Craig-Bampton model checks)."""

import dataclasses

import error_bounds as eb
import numpy as np
import pytest

from masst.errors import MatrixPropertyError, ValidationError
from masst.parts.beam_fe import BeamSection, beam_model
from masst.parts.cbcheck import cbcheck, mass_properties, rigid_body_modes
from masst.parts.craig_bampton import craig_bampton

SEC = BeamSection(E=7e10, G=2.6e10, A=1e-3, Iy=1e-6, Iz=4e-6, J=2e-6, mass_per_length=2.7)
COMPS = ("x", "y", "z", "rx", "ry", "rz")
L = 2.0


def rod(n=6, point_mass=None):
    nodes = {f"n{i}": (L * i / n, 0.0, 0.3) for i in range(n + 1)}
    return beam_model(nodes, [(f"n{i}", f"n{i + 1}", SEC) for i in range(n)],
                      point_masses=point_mass)


def reduce(fe, boundary=None, k=4, M=None, K=None):
    boundary = boundary or [f"n0.{c}" for c in COMPS]
    return craig_bampton(fe.M if M is None else M, fe.K if K is None else K, boundary, k,
                         dofs=fe.dofs, nodes=fe.nodes)


def test_rigid_body_modes_cross_product():
    # u = t + theta x r for r = (1, 2, 3): closed form of the cross product
    R = rigid_body_modes(["p.x", "p.y", "p.z", "p.ry"], {"p": (1.0, 2.0, 3.0)})
    theta = np.array([0.1, -0.2, 0.3])
    u = R @ np.r_[0.0, 0.0, 0.0, theta]
    # each component is a difference of two products (one rounding each, and the
    # subtraction's) on both sides: 2 gamma_2 of the terms' magnitudes
    r = np.array([1.0, 2.0, 3.0])
    terms = np.abs(np.cross(np.abs(theta), np.abs(r))) + 2 * np.abs(
        [theta[1] * r[2], theta[2] * r[0], theta[0] * r[1]])
    eb.assert_within(u[:3], np.cross(theta, r), 2 * eb.gamma(2) * terms, "theta x r")
    assert u[3] == theta[1]
    with pytest.raises(ValidationError, match="no coordinates for node 'q'"):
        rigid_body_modes(["q.z"], {})


def test_point_mass_properties():
    # a single 2 kg point mass at c: M_rb from the geometry, mass and CG back exactly
    c = np.array([0.5, -1.0, 2.0])
    R = rigid_body_modes([f"p.{k}" for k in COMPS[:3]], {"p": tuple(c)})
    m, cg, J = mass_properties(2.0 * R.T @ R)
    # exact: R holds 0, +-1 and the dyadic coordinates of c, so R^T R, the trace / 3 of
    # 3 x 2 = 6, the skew part and the parallel-axis products are all exact in binary
    assert m == 2.0
    np.testing.assert_array_equal(cg, c)
    np.testing.assert_array_equal(J, 0.0)
    with pytest.raises(MatrixPropertyError, match="not positive"):
        mass_properties(np.zeros((6, 6)))


def test_good_model_reports_rod_properties():
    fe = rod(point_mass={"n6": 1.5})
    r = cbcheck(reduce(fe), expected_mass=2.7 * L + 1.5,
                expected_cg=((2.7 * L * L / 2 + 1.5 * L) / (2.7 * L + 1.5), 0.0, 0.3))
    assert r.ok and r.determinacy == "determinate"
    # closed form: rod + tip mass, Izz about the CG
    m, x = 2.7 * L + 1.5, (2.7 * L * L / 2 + 1.5 * L) / (2.7 * L + 1.5)
    Izz = 2.7 * L**3 / 12 + 2.7 * L * (L / 2 - x) ** 2 + 1.5 * (L - x) ** 2
    # empirical (not derived): the normwise bound through the interior stiffness' condition
    # (1.2e5: c n eps kappa = 1e-8 relative) is 1e4 above these; measured 1e-13 (mass),
    # 5e-14 (Izz), 4e-15, 4e-16, 3e-15, 9e-13 (the four diagnostics): a componentwise bound
    # of the static modes is needed
    assert r.mass == pytest.approx(m, rel=1e-12)
    assert r.inertia[2, 2] == pytest.approx(Izz, rel=1e-10)
    assert r.strain_energy_ratio < 1e-12 and r.modal_mass_error < 1e-12
    assert r.boundary_modal_coupling < 1e-10 and r.modal_stiffness_error < 1e-10
    assert r.freq_hz.shape == (4,)
    two_ends = reduce(fe, [f"n{i}.{c}" for i in (0, 6) for c in COMPS])
    assert cbcheck(two_ends).determinacy == "indeterminate (6 redundant)"


def test_grounded_boundary_is_detected():
    fe = rod()
    K = fe.K.toarray()
    K[2, 2] += 1e4            # planted: a spring from n0.z to ground
    with pytest.raises(MatrixPropertyError, match="produces strain energy .* grounded"):
        cbcheck(reduce(fe, K=K))


def test_wrong_mass_is_detected():
    fe = rod()
    M = fe.M.toarray()
    M[0, 0] += 0.8            # planted: mass added in x only, at n0
    with pytest.raises(MatrixPropertyError, match="translational masses differ"):
        cbcheck(reduce(fe, M=M))
    # a consistent but wrong total mass is caught against the expected value
    with pytest.raises(MatrixPropertyError, match=r"total mass 6\.2 kg differs from the "
                                                  r"expected 5\.4 kg by 14\.8%"):
        cbcheck(reduce(rod(point_mass={"n3": 0.8})), expected_mass=5.4)
    with pytest.raises(MatrixPropertyError, match="centre of gravity"):
        cbcheck(reduce(rod()), expected_cg=(0.0, 0.0, 0.0))


def test_matrix_faults_are_reported_together():
    cb = reduce(rod())
    Mbad = cb.M.copy()
    Mbad[6:, 6:] *= 1.01       # modal mass not unit
    Kbad = cb.K.copy()
    Kbad[0, 7] += 1e-3 * np.abs(cb.K).max()   # asymmetric and coupled
    bad = dataclasses.replace(cb, M=Mbad, K=Kbad)
    r = cbcheck(bad, raise_on_failure=False)
    text = " | ".join(r.failures)
    assert not r.ok
    for part in ("K is not symmetric", "modal mass is not unit", "coupled in K"):
        assert part in text
    with pytest.raises(MatrixPropertyError, match="cbcheck failed .* modal mass is not unit"):
        cbcheck(bad)
    with pytest.raises(ValidationError, match="expected a CraigBamptonModel"):
        cbcheck("model")
