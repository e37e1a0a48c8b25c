"""Tests of masst.parts.beam_fe (3-D Euler-Bernoulli beam elements)."""

import numpy as np
import pytest
import scipy.linalg
from error_bounds import C_LAPACK, EPS, gamma

from masst.errors import NameLookupError, ValidationError
from masst.parts.beam_fe import BeamSection, beam_element_matrices, beam_model
from masst.parts.cbcheck import mass_properties, rigid_body_modes

E, G, RHO = 7.0e10, 2.6e10, 2700.0
SEC = BeamSection(E=E, G=G, A=1e-3, Iy=1e-6, Iz=4e-6, J=2e-6, mass_per_length=RHO * 1e-3)
# betaL roots of the free-free beam, cos(bL) cosh(bL) = 1 (Blevins, Formulas for natural
# frequency and mode shape, table 8-1)
BETA_L = np.array([4.730040745, 7.853204624, 10.995607838])


def bar(n_el, length=2.0, section=SEC, direction=(1.0, 0.0, 0.0)):
    d = np.asarray(direction) / np.linalg.norm(direction)
    nodes = {f"n{i}": tuple(d * length * i / n_el) for i in range(n_el + 1)}
    return beam_model(nodes, [(f"n{i}", f"n{i + 1}", section) for i in range(n_el)])


def test_axial_and_torsion_stiffness_closed_form():
    K, _ = beam_element_matrices([0, 0, 0], [2, 0, 0], SEC)
    # EA/L and GJ/L (bar and shaft): L = |(2, 0, 0)| = 2 exactly and the rotation is the
    # identity, so the element does the same two roundings as here: bit-equal
    assert K[0, 0] == E * SEC.A / 2
    assert K[3, 3] == G * SEC.J / 2


@pytest.mark.parametrize("load_dof, inertia", [("z", "Iz"), ("y", "Iy")])
def test_cantilever_tip_deflection_is_exact(load_dof, inertia):
    # Hermite cubics are exact for a tip load: delta = P L^3 / (3 E I) (any beam text)
    fe = bar(3, length=1.5)
    free = [i for i, d in enumerate(fe.dofs) if not d.startswith("n0.")]
    K = fe.K.toarray()[np.ix_(free, free)]
    labels = [fe.dofs[i] for i in free]
    f = np.zeros(len(free))
    f[labels.index(f"n3.{load_dof}")] = 100.0
    u = np.linalg.solve(K, f)
    I = getattr(SEC, inertia)
    tip = labels.index(f"n3.{load_dof}")
    # componentwise (Skeel) bound of the LU solve, K's own entry rounding (gamma_16) and
    # the closed form's (gamma_6): |du| <= (c n eps + gamma_16) |K^-1| |K| |u|
    skeel = (np.abs(np.linalg.inv(K)) @ np.abs(K) @ np.abs(u))[tip]
    bound = (C_LAPACK * len(free) * EPS + gamma(16)) * skeel + gamma(6) * abs(u[tip])
    assert abs(u[tip] - 100.0 * 1.5**3 / (3 * E * I)) <= bound


def test_rigid_motion_has_no_strain_energy_for_any_orientation():
    rng = np.random.default_rng(3)
    nodes = {f"p{i}": tuple(rng.standard_normal(3)) for i in range(5)}
    els = [(f"p{i}", f"p{i + 1}", SEC, tuple(rng.standard_normal(3))) for i in range(4)]
    fe = beam_model(nodes, els)
    R = rigid_body_modes(fe.dofs, fe.nodes)
    # invariant: K R = 0 for the 6 rigid-body motions, up to the rounding of K's entries
    # (element formulas, length and direction cosines, T^T k T, assembly: ~20 operations)
    # and of the product (18 terms a row): gamma_40 |K| |R| entrywise
    assert np.all(np.abs(fe.K @ R) <= gamma(40) * (abs(fe.K) @ np.abs(R)))


def test_element_rotation_preserves_eigenvalues():
    # invariant: the element spectrum does not depend on its orientation in space
    K1, M1 = beam_element_matrices([0, 0, 0], [1, 0, 0], SEC, (0, 0, 1))
    K2, M2 = beam_element_matrices([1, 2, 3], [1 + 0.6, 2 + 0.0, 3 + 0.8], SEC, (0, 1, 0))
    # first-order bound of each eigenvalue of a definite pencil, dlam = x^T (dK - lam dM) x
    # with x^T M x = 1: (c n eps + gamma_16 for the rotated entries) (|K| + |lam| |M|) |x|^2,
    # for both orientations (rigid modes ~1e-3 absolute: |x|^2 is large where M is small)
    bound = 0.0
    for K, M in ((K1, M1), (K2, M2)):
        Ms = M + 1e-3 * np.eye(12)
        w, X = scipy.linalg.eigh(K, Ms)
        bound = bound + ((C_LAPACK * 12 * EPS + gamma(16)) * np.sum(X**2, axis=0)
                         * (np.linalg.norm(K, 2) + np.abs(w) * np.linalg.norm(Ms, 2)))
    w1 = scipy.linalg.eigh(K1, M1 + 1e-3 * np.eye(12), eigvals_only=True)
    w2 = scipy.linalg.eigh(K2, M2 + 1e-3 * np.eye(12), eigvals_only=True)
    assert np.all(np.abs(w1 - w2) <= bound)


def test_mass_properties_of_a_rod_with_point_mass():
    # rod of mass m L on the x axis from 0 to L, plus a point mass; closed form
    L, n = 2.0, 4
    nodes = {f"n{i}": (L * i / n, 0.0, 0.0) for i in range(n + 1)}
    fe = beam_model(nodes, [(f"n{i}", f"n{i + 1}", SEC) for i in range(n)],
                    point_masses={"n4": (3.0, 0.1, 0.2, 0.3)})
    R = rigid_body_modes(fe.dofs, fe.nodes)
    m, cg, J = mass_properties(R.T @ fe.M @ R)
    m_rod = SEC.mass_per_length * L
    # R^T M R: sums of 30 rows of up to 12 products (gamma_44), positive terms for the mass
    # and the first moment; the closed forms add a few roundings (gamma_64 covers both)
    assert m == pytest.approx(m_rod + 3.0, rel=gamma(64))
    assert cg[0] == pytest.approx((m_rod * L / 2 + 3.0 * L) / (m_rod + 3.0), rel=2 * gamma(64))
    # Iyy about the CG: rod m L^2/12 + parallel axis terms + point-mass own inertia
    x = cg[0]
    Iyy = m_rod * L**2 / 12 + m_rod * (L / 2 - x) ** 2 + 3.0 * (L - x) ** 2 + 0.2
    # the parallel-axis shift J_cg = J_o - m x^2 cancels: the error of J_o and of m x^2
    # (gamma_64 each, relative) grows by (J_o + m x^2) / J_cg < 2 J_o / J_cg (~10 here)
    J_o = (R.T @ fe.M @ R)[4, 4]
    assert J[1, 1] == pytest.approx(Iyy, rel=gamma(64) * 2 * J_o / J[1, 1] + gamma(16))
    assert J[0, 0] == pytest.approx(SEC.rotary_inertia * L + 0.1, rel=gamma(64))  # no shift
    assert fe.total_mass() == pytest.approx(m_rod + 3.0, rel=gamma(16))


def test_free_free_beam_converges_to_euler_bernoulli():
    # analytic f = (bL)^2 / (2 pi L^2) sqrt(E I / (rho A)); consistent-mass Hermite
    # elements converge from above as h^4, so the error of the fine mesh is bounded by
    # the coarse-fine difference
    exact = BETA_L**2 / (2 * np.pi * 2.0**2) * np.sqrt(E * SEC.Iy / SEC.mass_per_length)
    freqs = []
    for n in (8, 16):
        f, V = bar(n).to_structure().undamped_modes()
        dofs = bar(n).dofs
        amp = {c: np.abs(V[[i for i, d in enumerate(dofs) if d.endswith("." + c)]]).max(axis=0)
               for c in ("x", "y", "z", "rx")}
        # bending with Iy deflects along local e3 = -global y for a beam along x
        lateral = [j for j in range(6, len(f))
                   if amp["y"][j] > 10 * max(amp["x"][j], amp["z"][j], amp["rx"][j])]
        freqs.append(f[lateral[:3]])
    coarse, fine = freqs
    assert np.all(coarse >= fine) and np.all(fine >= exact)
    assert np.all(fine - exact <= (coarse - fine))
    # discretisation, not rounding: the consistent-mass Hermite cubic errs in lambda by
    # (beta h)^4 / 720 + O((beta h)^6), so in f by (beta h)^4 / 1440 to leading order,
    # approached from below (measured 0.96-0.99 of it at 16 elements, 0.85-0.95 at 8);
    # rounding (1e-13) and the 10-digit beta L (1e-9) are far below
    leading = (BETA_L / 16) ** 4 / 1440
    assert np.all(fine / exact - 1 <= leading) and np.all(fine / exact - 1 >= 0.9 * leading)


@pytest.mark.parametrize("kwargs, match", [
    (dict(E=-1.0), "E must be positive"),
    (dict(mass_per_length=-1.0), "mass_per_length"),
    (dict(polar_inertia_per_length=-2.0), "polar_inertia_per_length"),
])
def test_section_validation(kwargs, match):
    base = dict(E=1.0, G=1.0, A=1.0, Iy=1.0, Iz=1.0, J=1.0, mass_per_length=1.0)
    base.update(kwargs)
    with pytest.raises(ValidationError, match=match):
        BeamSection(**base)


def test_model_errors():
    nodes = {"a": (0, 0, 0), "b": (1, 0, 0)}
    with pytest.raises(NameLookupError, match="unknown node 'c'"):
        beam_model(nodes, [("a", "c", SEC)])
    with pytest.raises(ValidationError, match="zero length"):
        beam_model({"a": (0, 0, 0), "b": (0, 0, 0)}, [("a", "b", SEC)])
    with pytest.raises(ValidationError, match="parallel to the element"):
        beam_model(nodes, [("a", "b", SEC, (2, 0, 0))])
    with pytest.raises(ValidationError, match="without dots"):
        beam_model({"a.1": (0, 0, 0)}, [])
    with pytest.raises(ValidationError, match="3 finite coordinates"):
        beam_model({"a": (0, 0)}, [])
    with pytest.raises(ValidationError, match="must be \\(node1, node2"):
        beam_model(nodes, [("a", "b")])
    with pytest.raises(ValidationError, match="must be a BeamSection"):
        beam_model(nodes, [("a", "b", 3.0)])
    with pytest.raises(ValidationError, match="point mass at 'a'"):
        beam_model(nodes, [("a", "b", SEC)], point_masses={"a": (1.0, 2.0)})
    with pytest.raises(NameLookupError, match="point_masses"):
        beam_model(nodes, [("a", "b", SEC)], point_masses={"z": 1.0})
    fe = beam_model(nodes, [("a", "b", SEC)])
    with pytest.raises(NameLookupError, match="did you mean"):
        fe.dof_index("a.zz")
    assert fe.dof_index(["b.x", "a.rz"]).tolist() == [6, 5]
