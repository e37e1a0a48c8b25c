"""Elastic blades through the multiblade transform: hub impedance against closed forms."""

import error_bounds as eb
import numpy as np
import pytest
from scipy.integrate import quad

from masst.parts.rotor import Blade, articulated_rotor, hub_load_system
from masst.parts.rotor.blade import blade_matrices
from masst.parts.rotor.elastic_blade import (
    BladeMode,
    ElasticBlade,
    elastic_blade_matrices,
    hinged_blade_modes,
)

N, OMEGA, R, E, MASS = 5, 330 * 2 * np.pi / 60, 6.0, 0.25, 40.0
L = R - E
M_L = MASS / L
F_FLAP = 2.8 * OMEGA / (2 * np.pi)  # rotating frequency of the elastic flap mode, 2.8/rev
ZETA = 0.01


def shape(x):
    """Analytic elastic flap shape (a hingeless blade's first bending, polynomial)."""
    s = (x - E) / L
    return s * s * (1.5 - 0.5 * s) / 1.0


def _rotor(lock):
    x = np.linspace(E, R, 41)
    mode = BladeMode.from_samples("flap1", "flap", F_FLAP, x, shape(x), damping=ZETA)
    eb = ElasticBlade(Blade.uniform(mass=MASS, radius=R, hinge_offset=E), (mode,), M_L, OMEGA)
    return articulated_rotor(eb, n_blades=N, omega=OMEGA, lock=lock, lag=False)


def _impedance(rotor, w):
    """Hub loads the rotor exerts per hub displacement, (6, 6), at w (rad/s)."""
    hs = hub_load_system(rotor)
    T = hs.evaluate(1j * w)
    n = 6
    return T[:, 3:3 + n] + 1j * w * T[:, 3 + n:3 + 2 * n] - w * w * T[:, 3 + 2 * n:]


def _integrals(lock):
    q = lambda f: quad(f, E, R, epsabs=0, epsrel=1e-13, limit=200)[0]  # noqa: E731
    mu = q(lambda x: M_L * shape(x) ** 2)
    S = q(lambda x: M_L * shape(x))
    H = q(lambda x: M_L * x * shape(x))
    I_b = MASS * L * L / 3  # Lock number reference inertia, as the rotor uses it
    rho_ac = lock * I_b / R ** 4
    c_qq = q(lambda x: 0.5 * rho_ac * OMEGA * x * shape(x) ** 2)
    c_qz = q(lambda x: 0.5 * rho_ac * OMEGA * x * shape(x))
    c_zz = q(lambda x: 0.5 * rho_ac * OMEGA * x)
    return mu, S, H, c_qq, c_qz, c_zz


FREQS = [(N - 1) * OMEGA, N * OMEGA, (N + 1) * OMEGA]  # N_b/rev and N_b/rev +- 1/rev


@pytest.mark.parametrize("lock", [0.0, 8.3])
def test_vertical_impedance_equals_closed_form(lock):
    rotor = _rotor(lock)
    mu, S, _, c_qq, c_qz, c_zz = _integrals(lock)
    wf = 2 * np.pi * F_FLAP
    for w in FREQS:
        Z = _impedance(rotor, w)[2, 2]
        # collective flap: mu q'' + (2 zeta wf mu + c_qq) q' + mu wf^2 q = -S z'' - c_qz z'
        qz = -(-w * w * S + 1j * w * c_qz) / (mu * (wf * wf - w * w) + 1j * w * (
            2 * ZETA * wf * mu + c_qq))
        ref = -N * ((-w * w * MASS + 1j * w * c_zz) + (-w * w * S + 1j * w * c_qz) * qz)
        # empirical (not derived): the modal integrals are exact up to rounding (not-a-knot
        # spline of a cubic, 24-point Gauss), so this is rounding of the averaging and the
        # solve, but no bound through hub_load_system's assembly is formed here
        assert abs(Z - ref) <= 1e-10 * abs(ref), (w, Z, ref)


def test_tilt_impedance_equals_closed_form_in_vacuum():
    """Hub roll/pitch impedance: the blades respond at w +- Omega in the rotating frame;
    summing the N blades' moments (no multiblade transform) gives the closed form."""
    rotor = _rotor(0.0)
    mu, _, H, _, _, _ = _integrals(0.0)
    wf = 2 * np.pi * F_FLAP
    blade = Blade.uniform(mass=MASS, radius=R, hinge_offset=E)
    J2 = blade.inertia + 2 * E * blade.first_moment + E * E * MASS
    for w in FREQS:
        Z = _impedance(rotor, w)[3:5, 3:5]
        ref = np.zeros((2, 2), complex)
        for col, (X, Y) in enumerate(((1.0, 0.0), (0.0, 1.0))):
            a_p, a_m = X / 2j - Y / 2, -X / 2j - Y / 2  # alpha_k at w + Omega and w - Omega
            terms = []
            for nu, a in ((w + OMEGA, a_p), (w - OMEGA, a_m)):
                g = -H * (OMEGA ** 2 - nu * nu) / (mu * (wf * wf - nu * nu)
                                                   + 1j * nu * 2 * ZETA * wf * mu)
                terms.append((OMEGA ** 2 - nu * nu) * g * a)
            sin_sum = N * (-terms[0] / 2j + terms[1] / 2j)
            cos_sum = N * (terms[0] / 2 + terms[1] / 2)
            mx = -H * sin_sum - (-w * w * N * J2 / 2 * X + 1j * w * N * OMEGA * J2 * Y)
            my = H * cos_sum - (-w * w * N * J2 / 2 * Y - 1j * w * N * OMEGA * J2 * X)
            ref[:, col] = (mx, my)
        # empirical (not derived), as the vertical impedance above
        assert np.abs(Z - ref).max() <= 1e-10 * np.abs(ref).max(), (w, Z, ref)


def test_rigid_flap_mode_reproduces_the_rigid_blade():
    b = Blade.uniform(mass=MASS, radius=R, hinge_offset=E, c_lag=2000.0)
    x = np.linspace(E, R, 9)
    rigid = BladeMode("flap1", "flap", b.flap_frequency_ratio(OMEGA) * OMEGA / (2 * np.pi), x,
                      x - E, 0 * x, 0.0, 1.0)
    eb = ElasticBlade(b, (rigid,), M_L, OMEGA)
    for psi in (0.3, 2.1):
        ref = blade_matrices(b, omega=OMEGA, psi=psi, lock=8.3, cd0=0.01, delta3_deg=15.0)
        got = elastic_blade_matrices(eb, omega=OMEGA, psi=psi, lock=8.3, cd0=0.01,
                                     delta3_deg=15.0)
        for a, g in zip(ref, got, strict=True):
            # empirical (not derived): 24-point Gauss integrals of the linear shape against
            # the rigid blade's closed-form moments, a few hundred eps of the largest entry
            np.testing.assert_allclose(g, a, rtol=0, atol=1e-13 * np.abs(a).max())


def _hinged_pencil(flap_stiffness, n_elements=24):
    """The hinged, offset-free blade's free-DOF pencil assembled from the library's element
    (for its norms only: the bound below needs |K|, |M^-1| and kappa(M))."""
    from masst.parts.rotor.elastic_blade import _beam_elements

    xs = np.linspace(0.0, R, n_elements + 1)
    n = 2 * xs.size
    K, M = np.zeros((n, n)), np.zeros((n, n))
    ke, me = _beam_elements(xs, flap_stiffness, M_L,
                            lambda x: 0.5 * M_L * OMEGA ** 2 * (R ** 2 - x ** 2))
    for i in range(n_elements):
        K[2 * i:2 * i + 4, 2 * i:2 * i + 4] += ke[i]
        M[2 * i:2 * i + 4, 2 * i:2 * i + 4] += me[i]
    return K[1:, 1:], M[1:, 1:]


def test_hinged_blade_fe_modes():
    # without hinge offset the rigid flap w = x (no curvature, in the element space) is an
    # exact mode at exactly 1/rev whatever the bending stiffness; a real blade has its
    # first elastic flap mode near 2.7/rev (articulated blades: 2.6-2.9/rev)
    m = hinged_blade_modes(radius=R, hinge_offset=0.0, mass_per_length=M_L,
                           flap_stiffness=1.5e5, omega=OMEGA, n_modes=1)
    # exact in exact arithmetic: K_bending x = 0, and the 4-point Gauss rule integrates the
    # quadratic tension times the shape functions' quadratic slopes (degree 6) exactly, so
    # w = x is an eigenvector of the assembled pencil with eigenvalue Omega^2 (its formed
    # double matrices hold it to 2e-12, measured in 40-digit arithmetic): the error is the
    # eigensolver's rounding, not quadrature. The rigorous Cholesky-reduction bound
    # (definite_pencil_eigenvalue_bound) is 6e-4 here (|K| |M^-1| of the small rotational
    # masses); the tolerance is the reduced problem's share c eps |C| = c eps lam_max,
    # halved for the frequency (1.8e-8; measured 5.7e-10, dsygvx with a subset of one):
    # an estimate, not a proof, for the reduction's part
    import scipy.linalg

    K, M = _hinged_pencil(1.5e5)
    lam_max = scipy.linalg.eigvalsh(K, M)[-1]
    ratio = m[0].freq_hz * 2 * np.pi / OMEGA
    eb.assert_within(ratio, 1.0, eb.definite_pencil_eigenvalue_bound(K, M, OMEGA ** 2)
                     / OMEGA ** 2, "1/rev, rigorous")
    eb.assert_within(ratio, 1.0, 0.5 * eb.C_LAPACK * eb.EPS * lam_max / OMEGA ** 2 + eb.gamma(8),
                     "1/rev")
    # the rotating string (no bending stiffness, no offset): nu^2 = n (2 n - 1), the
    # classical closed form (Legendre polynomials of odd order)
    m = hinged_blade_modes(radius=R, hinge_offset=0.0, mass_per_length=M_L,
                           flap_stiffness=1e-3, omega=OMEGA, n_modes=3, n_elements=48)
    per_rev = [md.freq_hz * 2 * np.pi / OMEGA for md in m]
    # discretisation, not rounding: 48 Hermite elements of a string (a stated, generous
    # allowance; the FE error of the third mode is the largest)
    np.testing.assert_allclose(per_rev, np.sqrt([1.0, 6.0, 15.0]), rtol=1e-3)
    # the reference rotor's blade: hinge flap at the rigid value, bending at 2.8 and 5.7/rev
    m = hinged_blade_modes(radius=R, hinge_offset=E, mass_per_length=M_L,
                           flap_stiffness=5e4, omega=OMEGA, n_modes=3)
    per_rev = [md.freq_hz * 2 * np.pi / OMEGA for md in m]
    nu_rigid = Blade.uniform(mass=MASS, radius=R, hinge_offset=E).flap_frequency_ratio(OMEGA)
    # a modelling difference (FE bending near the hinge vs the rigid blade), not rounding
    assert per_rev[0] == pytest.approx(nu_rigid, rel=2e-3)
    assert 2.6 < per_rev[1] < 3.0 and 5.0 < per_rev[2] < 6.5
