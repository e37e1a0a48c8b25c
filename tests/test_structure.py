"""Tests of masst.Structure: validation and first-order form against closed forms."""

import numpy as np
import pytest
from error_bounds import EPS, assert_within, evaluate_bound

from masst import Structure
from masst.errors import (
    DimensionError,
    DuplicateNameError,
    MatrixPropertyError,
    NameLookupError,
    ValidationError,
)

FREQS_HZ = np.array([0.05, 0.5, 1.0, 1.59, 2.0, 5.0, 13.0, 40.0])


def one_dof(m=2.0, c=3.0, k=800.0):
    return Structure([[m]], [[c]], [[k]], dofs=["mass.z"], name="osc")


def test_one_dof_frf_closed_form():
    m, c, k = 2.0, 3.0, 800.0
    sys = one_dof(m, c, k).to_system(inputs=["mass.z:force"],
                                     outputs=["mass.z:disp", "mass.z:vel", "mass.z:acc"])
    assert sys.output_units == ("m", "m/s", "m/s^2") and sys.input_units == ("N",)
    for f in FREQS_HZ:
        w = 2 * np.pi * f
        # closed form receptance of m x'' + c x' + k x = F
        h = 1.0 / (k - m * w**2 + 1j * c * w)
        ref = np.array([h, 1j * w * h, -w**2 * h])
        # the solve bound of the first-order system, plus the closed form's few roundings
        # (k - m w^2 cancels near resonance: eps (k + m w^2) |h|^2 absolute)
        d_ref = 8 * EPS * (k + m * w**2 + c * w) * abs(h) ** 2 * np.array([1, w, w**2])
        assert_within(sys.evaluate(1j * w)[:, 0], ref, evaluate_bound(sys, 1j * w) + d_ref,
                      "receptance")
    # acceleration output has feedthrough 1/m (one division)
    assert sys.D[2, 0] == pytest.approx(1 / m, rel=EPS)


def test_two_dof_frf_closed_form():
    # ground -k1,c1- m1 -k2,c2- m2, force on m2, motions of both
    m1, m2, k1, k2, c1, c2 = 3.0, 1.5, 2.0e4, 8.0e3, 12.0, 5.0
    M = np.diag([m1, m2])
    C = np.array([[c1 + c2, -c2], [-c2, c2]])
    K = np.array([[k1 + k2, -k2], [-k2, k2]])
    s = Structure(M, C, K, dofs=["m1.z", "m2.z"], name="two")
    sys = s.to_system(inputs=["m2.z:force"],
                      outputs=["m1.z:disp", "m2.z:disp", "m1.z:vel", "m2.z:acc"])
    for f in FREQS_HZ:
        w = 2 * np.pi * f
        # closed form: invert the 2x2 dynamic stiffness by Cramer's rule
        z11 = k1 + k2 - m1 * w**2 + 1j * w * (c1 + c2)
        z12 = -(k2 + 1j * w * c2)
        z22 = k2 - m2 * w**2 + 1j * w * c2
        det = z11 * z22 - z12 * z12
        x1, x2 = -z12 / det, z11 / det
        ref = np.array([x1, x2, 1j * w * x1, -w**2 * x2])
        got = sys.evaluate(1j * w)[:, 0]
        # Cramer's rule: each z errs by ~2 eps |k + m w^2 + c w|, det by 8 eps |z|^2 terms
        zabs = [abs(k1 + k2) + m1 * w**2 + w * (c1 + c2), abs(k2) + w * c2,
                abs(k2) + m2 * w**2 + w * c2]
        d_det = 8 * EPS * (zabs[0] * zabs[2] + zabs[1] ** 2)
        d_x = (4 * EPS * np.array([zabs[1], zabs[0]]) + np.abs([x1, x2]) * d_det) / abs(det)
        d_ref = np.array([d_x[0], d_x[1], w * d_x[0], w**2 * d_x[1]])
        # acceleration = M^-1 (F - K x - C v): far below resonance F and K x cancel, so the
        # attainable accuracy is eps |F/m| absolute, not relative: the solve bound covers it
        assert_within(got, ref, evaluate_bound(sys, 1j * w) + d_ref, "two-DOF receptance")


def test_modal_structure_with_phi_and_extra_input():
    # a single mode observed at two DOFs, with an extra generalized input
    phi = np.array([[1.0], [0.5]])
    s = Structure([[1.0]], [[0.2]], [[100.0]], dofs=["a.z", "b.z"], Phi=phi,
                  Bf=[[2.0]], inputs=["ctrl"], input_units=["rad"], name="mode")
    sys = s.to_system(inputs=["ctrl", "b.z:force"], outputs={"b_acc": "b.z:acc"})
    w = 2 * np.pi * 1.3
    h = 1.0 / (100.0 - w**2 + 0.2j * w)
    ref = np.array([-w**2 * 0.5 * 2.0 * h, -w**2 * 0.25 * h])
    d_ref = 8 * EPS * (100.0 + w**2 + 0.2 * w) * abs(h) * np.abs(ref)
    assert_within(sys.evaluate(1j * w)[0], ref, evaluate_bound(sys, 1j * w) + d_ref, "modal")
    assert sys.outputs == ("b_acc",) and sys.input_units == ("rad", "N")


def test_rotation_units_and_default_signals():
    s = Structure(np.eye(2), np.zeros((2, 2)), np.eye(2), dofs=["n.z", "n.rx"], name="r")
    ins, outs = s.signal_names()
    assert ins == ["n.z:force", "n.rx:force"]
    assert "n.rx:acc" in outs and len(outs) == 6
    sys = s.to_system()
    assert sys.outputs == ("n.z:acc", "n.rx:acc")
    assert sys.output_units == ("m/s^2", "rad/s^2") and sys.input_units == ("N", "N*m")


def test_state_names():
    sys = one_dof().to_system()
    assert sys.states == ("q0", "q0_dot")


@pytest.mark.parametrize("M, C, K, kwargs, exc, match", [
    ([[1.0, 0.1], [0.0, 1.0]], np.zeros((2, 2)), np.eye(2), {}, MatrixPropertyError,
     "'bad': mass matrix M is not symmetric"),
    ([[1.0, 0], [0, -1.0]], np.zeros((2, 2)), np.eye(2), {}, MatrixPropertyError,
     "'bad': mass matrix M is not positive definite"),
    (np.eye(2), np.zeros((2, 2)), [[1.0, 0], [0, -3.0]], {}, MatrixPropertyError,
     "'bad': stiffness matrix K is not positive semidefinite"),
    (np.eye(2), [[0, 1.0], [0, 0]], np.eye(2), {}, MatrixPropertyError,
     "damping matrix C is not symmetric.*symmetric=False"),
    (np.eye(2), np.zeros((2, 2)), np.eye(3), {}, DimensionError,
     r"K has shape \(3, 3\) but should be \(2, 2\)"),
    (np.eye(2), np.zeros((2, 2)), np.eye(2), {"dofs": ["a.z"]}, DimensionError,
     "without Phi the 1 DOFs must equal the 2 coordinates"),
    (np.eye(2), np.zeros((2, 2)), np.eye(2), {"dofs": ["a.z", "a.z"]}, DuplicateNameError,
     "duplicate DOF"),
    (np.eye(2), np.zeros((2, 2)), np.eye(2), {"dofs": ["a.q", "b.z"]}, ValidationError,
     "component 'q'"),
    (np.eye(2), np.zeros((2, 2)), np.eye(2), {"dofs": ["az", "b.z"]}, ValidationError,
     "must be 'node.component'"),
])
def test_property_errors(M, C, K, kwargs, exc, match):
    kwargs = {"dofs": ["a.z", "b.z"], **kwargs}
    with pytest.raises(exc, match=match):
        Structure(M, C, K, name="bad", **kwargs)


def test_nonsymmetric_allowed_when_declared():
    s = Structure(np.eye(2), [[0, 1.0], [-1.0, 0]], [[1.0, 0.5], [0, 1.0]], dofs=["a.z", "b.z"],
                  symmetric=False, name="gyro")
    assert not s.symmetric and s.to_system().n_states == 4


def test_singular_mass_option():
    K = 1e3 * np.array([[1.0, -1.0], [-1.0, 1.0]])
    with pytest.raises(MatrixPropertyError, match="not positive definite"):
        Structure(np.diag([0.0, 1.0]), np.zeros((2, 2)), K, dofs=["floor.z", "m.z"], name="s")
    s = Structure(np.diag([0.0, 1.0]), np.zeros((2, 2)), K, dofs=["floor.z", "m.z"],
                  allow_singular_mass=True, name="s")
    with pytest.raises(MatrixPropertyError, match="'s': mass matrix M is singular"):
        s.to_system()
    with pytest.raises(MatrixPropertyError, match="indefinite"):
        Structure(np.diag([-1.0, 1.0]), np.zeros((2, 2)), K, dofs=["floor.z", "m.z"],
                  allow_singular_mass=True, name="s")


def test_unknown_signals():
    s = one_dof()
    with pytest.raises(NameLookupError, match="unknown output 'mass.z:accel'.*did you mean"):
        s.to_system(outputs=["mass.z:accel"])
    with pytest.raises(NameLookupError, match="unknown input"):
        s.to_system(inputs=["mass.x:force"])
    with pytest.raises(NameLookupError, match="unknown DOF 'mas.z'.*'mass.z'"):
        s.dof_index("mas.z")


def test_undamped_modes_and_nodes():
    s = Structure(np.eye(2), np.zeros((2, 2)), [[2.0, -1.0], [-1.0, 2.0]], dofs=["a.z", "b.z"],
                  nodes={"a": (0, 0, 0), "b": (1.0, 0, 0)}, name="m")
    f, V = s.undamped_modes()
    # eigenvalues of [[2,-1],[-1,2]] are 1 and 3 (rad/s)^2
    # symmetric eigenproblem: |d lambda| <= c n eps |K| (Weyl); f = sqrt(lambda) / 2 pi
    # halves the relative error; eigenvectors orthonormal to c n eps
    lam_err = 10 * 2 * EPS * 3.0
    np.testing.assert_allclose(f, np.sqrt([1.0, 3.0]) / (2 * np.pi), rtol=lam_err / 2 + 4 * EPS)
    np.testing.assert_allclose(V.T @ V, np.eye(2), atol=10 * 2 * EPS)
    assert s.nodes["b"] == (1.0, 0.0, 0.0)
    with pytest.raises(ValidationError, match="node 'c' needs 3 finite coordinates"):
        s.replace(nodes={"c": (0, 0)})
