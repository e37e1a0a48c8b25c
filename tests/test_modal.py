"""Tests of masst.parts.modal (modal components, rigid-body aero, reference loader)."""

import error_bounds as eb
import numpy as np
import pytest
import scipy.linalg

import masst
from masst.errors import DimensionError, MatrixPropertyError, NameLookupError, ValidationError
from masst.parts.beam_fe import BeamSection, beam_model
from masst.parts.cbcheck import mass_properties, rigid_body_modes
from masst.parts.modal import ModalData, RigidBodyAero, modal_structure

SEC = BeamSection(E=7e10, G=2.6e10, A=2e-3, Iy=3e-6, Iz=5e-6, J=4e-6, mass_per_length=5.4)


def free_beam(n=6):
    nodes = {f"n{i}": (0.5 * i, 0.0, 0.0) for i in range(n + 1)}
    return beam_model(nodes, [(f"n{i}", f"n{i + 1}", SEC) for i in range(n)],
                      point_masses={"n3": (4.0, 0.1, 0.1, 0.1)})


def fe_modes(fe, generalized_mass=None):
    """All modes of the FE model; rigid ones replaced by a geometric basis (exact zeros)."""
    M, K = fe.M.toarray(), fe.K.toarray()
    w2, V = scipy.linalg.eigh(K, M)
    R = rigid_body_modes(fe.dofs, fe.nodes)
    Rn = R @ np.linalg.inv(np.linalg.cholesky(R.T @ M @ R)).T   # M-orthonormal rigid basis
    V = np.hstack([Rn, V[:, 6:]])
    f = np.r_[np.zeros(6), np.sqrt(w2[6:]) / (2 * np.pi)]
    mu = np.ones(f.size) if generalized_mass is None else generalized_mass
    return ModalData(f, V * np.sqrt(mu), fe.dofs, generalized_mass=mu, nodes=fe.nodes)


def seat_spring():
    # massless floor DOF + 80 kg on a 60 kN/m spring
    k = 6e4
    return masst.Structure(np.diag([0.0, 80.0]), np.zeros((2, 2)),
                           [[k, -k], [-k, k]], dofs=["floor.z", "body.z"],
                           allow_singular_mass=True, name="seat")


def test_modal_matrices_and_damping():
    md = ModalData([0.0, 4.0, 9.0], np.eye(3), ["a.z", "b.z", "c.z"],
                   generalized_mass=[10.0, 2.0, 3.0])
    s = modal_structure(md)                 # default 1.5% on elastic modes only
    w = 2 * np.pi * np.array([0.0, 4.0, 9.0])
    # mu (2 pi f)^2 and 2 zeta (2 pi f) mu: a few products on each side, in any order
    k_want, c_want = [10.0, 2.0, 3.0] * w**2, 2 * 0.015 * w * [10.0, 2.0, 3.0]
    eb.assert_within(np.diag(s.K), k_want, 2 * eb.gamma(4) * k_want, "modal stiffness")
    eb.assert_within(np.diag(s.C), c_want, 2 * eb.gamma(5) * c_want, "modal damping")
    # reference: poles of mu (s^2 + 2 zeta w s + w^2) are -zeta w +- j w sqrt(1 - zeta^2)
    system = s.to_system(inputs=["a.z:force"], outputs=["a.z:acc"])
    p = system.poles()
    expected = -0.015 * w[1:] + 1j * w[1:] * np.sqrt(1 - 0.015**2)
    # the elastic states (mode2, mode3 and their rates) decouple exactly from the rigid
    # Jordan pair (zero entries): Wilkinson's bound on that block, with the full |A|
    idx = [1, 2, 4, 5]
    A = system.A
    lam, bound = eb.eigenvalues_and_bounds(A[np.ix_(idx, idx)],
                                           data_error=eb.C_LAPACK * 6 * eb.EPS * np.linalg.norm(A, 2))
    near = [np.argmin(np.abs(lam - e)) for e in np.sort_complex(expected)]
    eb.assert_within(np.sort_complex(p[p.imag > 0]), np.sort_complex(expected),
                     bound[near] + eb.gamma(6) * np.abs(np.sort_complex(expected)), "modal poles")
    s2 = modal_structure(md, damping=[0.5, 0.02, 0.03])
    assert s2.C[0, 0] == 0.0                # rigid modes never damped
    c22 = 2 * 0.03 * w[2] * 3.0
    eb.assert_within(s2.C[2, 2], c22, 2 * eb.gamma(5) * c22, "per-mode damping")


def test_selection_by_count_and_range():
    md = ModalData([0.0, 0.0, 5.0, 11.0, 26.0], np.eye(5), [f"p{i}.z" for i in range(5)],
                   mode_ids=[1, 2, 7, 8, 9])
    assert modal_structure(md, n_modes=3).coords == ("mode1", "mode2", "mode7")
    assert modal_structure(md, freq_range_hz=(1.0, 20.0)).coords == ("mode7", "mode8")
    assert md.select(n_modes=1, freq_range_hz=(4.0, 30.0)).mode_ids.tolist() == [7]
    assert md.at_dofs(["p4.z"]).shapes.shape == (1, 5)
    with pytest.raises(ValidationError, match="no mode in"):
        md.select(freq_range_hz=(100.0, 200.0))
    with pytest.raises(ValidationError, match="n_modes must be in 1..5"):
        md.select(n_modes=6)
    with pytest.raises(ValidationError, match="must be \\(low, high\\)"):
        md.select(freq_range_hz=(3.0, 1.0))
    with pytest.raises(NameLookupError, match="unknown DOF 'p9.z'"):
        md.at_dofs(["p9.z"])


def test_mass_normalization_is_equivalent():
    fe = free_beam()
    mu = np.linspace(2.0, 5.0, fe.n_dof)
    md = fe_modes(fe, generalized_mass=mu)
    a = modal_structure(md, damping=0.0).undamped_modes()[0]
    b = modal_structure(md.mass_normalized(), damping=0.0).undamped_modes()[0]
    # diagonal pencils (mu w^2, mu) and (w^2, 1): each frequency is sqrt(k / m) / 2 pi in a
    # few roundings (a diagonal matrix passes the tridiagonal reduction and QR unchanged);
    # the rigid modes' k = 0 gives exactly 0
    assert np.array_equal(a[:6], np.zeros(6)) and np.array_equal(b[:6], np.zeros(6))
    eb.assert_within(a[6:], b[6:], 2 * eb.gamma(6) * np.abs(b[6:]), "frequencies")
    np.testing.assert_array_equal(md.mass_normalized().generalized_mass, 1.0)


def test_rigid_body_mass_from_modes():
    fe = free_beam()
    md = fe_modes(fe, generalized_mass=np.full(fe.n_dof, 3.0))
    # reference: the FE model's own rigid-body mass (R^T M R)
    R = rigid_body_modes(fe.dofs, fe.nodes)
    # empirical (not derived): the normwise bound of the rigid subspace that eigh returns
    # (Davis-Kahan over the rigid-elastic gap, with the pencil's |K| |M^-1|) is ~1e-5
    # absolute, 1e4 above the old tolerance; measured 5e-14 (and 9e-16 relative for m)
    np.testing.assert_allclose(md.rigid_body_mass(), R.T @ fe.M @ R, atol=1e-9)
    m, cg, _ = mass_properties(md.rigid_body_mass())
    assert m == pytest.approx(5.4 * 3.0 + 4.0, rel=1e-12)
    with pytest.raises(ValidationError, match="needs 6 rigid modes"):
        md.select(n_modes=3).rigid_body_mass()


def test_modal_body_coupled_to_lumped_component_equals_full_model():
    # reference: the FE beam with the seat spring assembled by hand at n5.z
    fe = free_beam()
    M = scipy.linalg.block_diag(fe.M.toarray(), [[80.0]])
    K = scipy.linalg.block_diag(fe.K.toarray(), [[0.0]])
    i = fe.dofs.index("n5.z")
    j = fe.n_dof
    K[np.ix_([i, j], [i, j])] += 6e4 * np.array([[1.0, -1.0], [-1.0, 1.0]])
    w_full = scipy.linalg.eigh(K, M, eigvals_only=True)
    air = modal_structure(fe_modes(fe), damping=0.0)  # complete modal basis
    s = masst.couple([air, seat_spring()], [("airframe.n5.z", "seat.floor.z")])
    w = scipy.linalg.eigh(s.K, s.M, eigvals_only=True)
    # empirical (not derived): the Cholesky-reduced pencil bound (|K| |M^-1|) is 2.8e-5
    # relative for the elastic eigenvalues and 0.24 absolute at 0; measured 2.3e-11 and
    # 2.3e-7 (the latter 4x under the tolerance): a componentwise bound is needed
    np.testing.assert_allclose(w[6:], w_full[6:], rtol=1e-9)
    np.testing.assert_allclose(w[:6], 0.0, atol=1e-6)
    assert "airframe.n5.z" in s.dofs and "airframe.n5" in s.nodes


def test_rigid_body_aero_damping():
    # a rigid 2-node body; heave damping derivative d on the rigid z mode
    nodes = {"a": (-1.0, 0.0, 0.0), "b": (1.0, 0.0, 0.0)}
    fe = beam_model(nodes, [("a", "b", SEC)], point_masses={"a": 50.0, "b": 50.0})
    md = fe_modes(fe).select(n_modes=6)
    m = fe.total_mass()
    d = 400.0
    D = np.zeros((6, 6))
    D[2, 2] = d
    s = modal_structure(md, aero=RigidBodyAero(damping=D))
    assert s.symmetric
    # reference: heave of a free mass with a dashpot to ground has the pole -d/m
    system = s.to_system(inputs=["a.z:force"], outputs=["a.z:acc"])
    p = system.poles()
    # with K = 0 (rigid modes only) A = [[0, I], [0, -C]] is block triangular: the pole is
    # an eigenvalue of -C, simple, with right/left eigenvectors [v / lam; v], [0; v]:
    # kappa = sqrt(1 + 1 / lam^2), Wilkinson's bound kappa c n eps |A| (the modal projection
    # of D adds c n eps |C|, within it)
    A = system.A
    lam = -d / m
    bound = (2 * np.sqrt(1 + 1 / lam ** 2) * eb.C_LAPACK * A.shape[0] * eb.EPS
             * np.linalg.norm(A, 2))
    assert np.min(np.abs(p + d / m)) <= bound + eb.gamma(2) * d / m
    # pitch-heave coupling stiffness (Z_theta-like) is not symmetric
    Ka = np.zeros((6, 6))
    Ka[2, 4] = 1e3
    s2 = modal_structure(md, aero=RigidBodyAero(stiffness=Ka, ref_point=np.zeros(3)))
    assert not s2.symmetric
    with pytest.raises(ValidationError, match="damping must be finite with shape"):
        RigidBodyAero(damping=np.zeros((3, 3)))
    bad = ModalData(md.freq_hz, md.shapes + 0.01 * np.arange(md.shapes.size).reshape(
        md.shapes.shape), md.dofs, nodes=md.nodes)
    with pytest.raises(ValidationError, match="is not a rigid-body motion"):
        modal_structure(bad, aero=RigidBodyAero(damping=D))


def test_modal_data_validation():
    with pytest.raises(ValidationError, match="freq_hz must be a 1-D"):
        ModalData([-1.0], [[1.0]], ["a.z"])
    with pytest.raises(DimensionError, match=r"shapes has shape \(1, 1\), expected \(1 DOFs, 2"):
        ModalData([0.0, 1.0], [[1.0]], ["a.z"])
    with pytest.raises(ValidationError, match="generalized_mass must be 1 positive"):
        ModalData([1.0], [[1.0]], ["a.z"], generalized_mass=[0.0])
    with pytest.raises(ValidationError, match="DOF label 'a.w'"):
        ModalData([1.0], [[1.0]], ["a.w"])
    with pytest.raises(ValidationError, match="repeated DOF labels"):
        ModalData([1.0], [[1.0], [2.0]], ["a.z", "a.z"])
    with pytest.raises(ValidationError, match="node 'a' needs 3 finite"):
        ModalData([1.0], [[1.0]], ["a.z"], nodes={"a": (0.0, np.nan, 0.0)})
    with pytest.raises(DimensionError, match="mode_ids"):
        ModalData([1.0], [[1.0]], ["a.z"], mode_ids=[1, 2])
    md = ModalData([1.0], [[1.0]], ["a.z"])
    with pytest.raises(ValidationError, match="damping must be a ratio"):
        modal_structure(md, damping=[0.1, 0.2])
    with pytest.raises(ValidationError, match="expected ModalData"):
        modal_structure("modes")


def test_coupled_singular_seat_alone_is_rejected():
    # the seat alone has a massless DOF: converting it to a System must fail loudly
    with pytest.raises(MatrixPropertyError, match="singular"):
        seat_spring().to_system()
