"""Tests of masst.parts.rotor.mbc (multiblade coordinates)."""

from dataclasses import replace

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from error_bounds import C_LAPACK, EPS, assert_within, eigenvalues_and_bounds, mbc_average_bound
from hypothesis import given, settings
from hypothesis import strategies as st

from masst.errors import DimensionError, NonFiniteError, ValidationError
from masst.parts.rotor import HAMMOND_1974, ground_resonance_rotating
from masst.parts.rotor.mbc import (
    average_multiblade,
    blade_transform,
    mbc_inverse,
    mbc_labels,
    mbc_matrix,
    multiblade_names,
    outputs_to_multiblade,
    to_multiblade,
)


def first_order(M, C, K):
    n = M.shape[0]
    return np.block([[np.zeros((n, n)), np.eye(n)],
                     [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])


# -- the transformation itself -------------------------------------------------
@pytest.mark.parametrize("n_blades, labels", [
    (2, ("0", "d")), (3, ("0", "1c", "1s")), (4, ("0", "1c", "1s", "d")),
    (5, ("0", "1c", "1s", "2c", "2s")), (8, ("0", "1c", "1s", "2c", "2s", "3c", "3s", "d")),
])
def test_labels_per_blade_count(n_blades, labels):
    # multiblade coordinates: collective, cyclic pairs up to (N-1)/2, differential for even N
    assert mbc_labels(n_blades) == labels
    assert multiblade_names(n_blades, ["beta"], ["hub.z"])[-1] == "hub.z"


@settings(max_examples=30, deadline=None)
@given(n_blades=st.integers(2, 9), psi=st.floats(-10, 10), p=st.integers(1, 3),
       f=st.integers(0, 4))
def test_round_trip_identity(n_blades, psi, p, f):
    # invariant: forward and inverse transformations are inverses
    T = blade_transform(n_blades, psi, p, f)
    Ti = blade_transform(n_blades, psi, p, f, inverse=True)
    # the products' rounding, c n eps |T| |T^-1| (was 1e-12)
    bound = C_LAPACK * T.shape[0] * EPS * np.linalg.norm(T, 2) * np.linalg.norm(Ti, 2)
    assert_within(Ti @ T, np.eye(T.shape[0]), bound, "T^-1 T")
    assert_within(T @ Ti, np.eye(T.shape[0]), bound, "T T^-1")


@pytest.mark.parametrize("n_blades", [2, 3, 4, 5, 6, 7, 8])
def test_forward_transform_is_the_domain_formula(n_blades):
    # reference: the multiblade transformation written out term by term
    rng = np.random.default_rng(n_blades)
    b = rng.normal(size=n_blades)
    psi = 0.7
    psi_k = psi + 2 * np.pi * np.arange(n_blades) / n_blades
    k = np.arange(1, n_blades + 1)
    expected = [b.mean()]
    for n in range(1, (n_blades - 1) // 2 + 1):
        expected += [2 / n_blades * np.sum(b * np.cos(n * psi_k)),
                     2 / n_blades * np.sum(b * np.sin(n * psi_k))]
    if n_blades % 2 == 0:
        expected.append(np.sum((-1.0) ** k * b) / n_blades)
    # both sides: sums of N products with trigonometric factors of angles up to
    # n (psi + 2 pi) rad, each rounded to (1 + n |psi_k|) eps (was atol 1e-13)
    n_max = (n_blades - 1) // 2 + 1
    trig = (2 + n_max * (psi + 2 * np.pi)) * EPS
    bound = 2 * (C_LAPACK * n_blades * EPS + trig) * 2 / n_blades * np.abs(b).sum()
    assert_within(mbc_inverse(n_blades, psi) @ b, expected, bound, "MBC formula")


@pytest.mark.parametrize("n_blades", [3, 4, 7])
def test_psi_derivatives_match_finite_differences(n_blades):
    # reference: central differences. Entries are cos/sin(n psi_k), n <= (N-1)/2, so the
    # Lagrange remainders are h^2/6 n^3 and h^2/12 n^4; each entry is rounded to
    # delta = 2 (1 + n |psi_k|) eps, which the differences divide by h and h^2/4
    # (was 1e-7 and 1e-5: the second is 3x tighter, the first exact to the remainder)
    h, psi = 1e-4, 0.3
    d1 = (mbc_matrix(n_blades, psi + h) - mbc_matrix(n_blades, psi - h)) / (2 * h)
    d2 = (mbc_matrix(n_blades, psi + h) - 2 * mbc_matrix(n_blades, psi)
          + mbc_matrix(n_blades, psi - h)) / h ** 2
    n = (n_blades - 1) // 2
    delta = 2 * (1 + n * (psi + h + 2 * np.pi)) * EPS
    assert_within(mbc_matrix(n_blades, psi, 1), d1, h ** 2 / 6 * n ** 3 + delta / h, "d/dpsi")
    assert_within(mbc_matrix(n_blades, psi, 2), d2, h ** 2 / 12 * n ** 4 + 4 * delta / h ** 2,
                  "d2/dpsi2")


# -- isolated isotropic rotor: exact and shifted by known multiples of Omega -----
def isolated_blade():
    """A blade with flap and lag coupled (2 DOF), constant in the rotating frame."""
    Mb = np.array([[2.0, 0.3], [0.3, 1.5]])
    Cb = np.array([[0.4, 0.1], [-0.2, 0.3]])
    Kb = np.array([[50.0, 4.0], [1.0, 20.0]])
    return Mb, Cb, Kb


@pytest.mark.parametrize("n_blades", [3, 4, 5, 6])
@pytest.mark.parametrize("premultiply", ["transpose", "inverse"])
def test_isotropic_rotor_exact_and_shifted_eigenvalues(n_blades, premultiply):
    Mb, Cb, Kb = isolated_blade()
    omega = 3.0
    # rotating frame, blade-major: blade k's (flap, lag) pair, blocks identical
    M, C, K = (np.kron(np.eye(n_blades), X) for X in (Mb, Cb, Kb))
    model = average_multiblade(M, C, K, n_blades=n_blades, omega=omega, n_per_blade=2,
                               premultiply=premultiply)
    # exactly time invariant: the harmonics left are the averaging's rounding (was 1e-13)
    assert model.residual.max_relative <= mbc_average_bound(n_blades)
    lam_mbc, d_mbc = _mbc_eigenvalues_and_bounds(model, n_blades)
    # reference: eigenvalues of one blade in the rotating frame, shifted by
    # 0 (collective, differential) and +-j n Omega (cyclic harmonic n)
    lam_r, d_r = eigenvalues_and_bounds(first_order(Mb, Cb, Kb))
    expected, d_exp = list(lam_r), list(d_r)
    for n in range(1, (n_blades - 1) // 2 + 1):
        expected += list(lam_r + 1j * n * omega) + list(lam_r - 1j * n * omega)
        d_exp += 2 * list(d_r)
    if n_blades % 2 == 0:
        expected, d_exp = expected + list(lam_r), d_exp + list(d_r)
    assert len(expected) == len(lam_mbc)
    expected, d_exp = np.array(expected), np.array(d_exp)
    # both Wilkinson bounds (+ the averaging's rounding of M, C, K): was 1e-10 |lam|max
    _assert_sets_within(lam_mbc, d_mbc, expected, d_exp, "MBC vs shifted blade")
    # Floquet: the monodromy of the (constant) rotating system is expm(A T), whose rounding
    # is (1 + |A T|) eps relative (scaling and squaring, Higham 2005): was 1e-9
    period = 2 * np.pi / omega
    A = first_order(M, C, K)
    mu, d_mu = eigenvalues_and_bounds(scipy.linalg.expm(A * period))
    d_mu = d_mu * (1 + np.linalg.norm(A, 2) * period)
    z = np.exp(lam_mbc * period)
    _assert_sets_within(z, period * np.abs(z) * d_mbc, mu, d_mu, "multipliers")


# -- rotor on a hub: periodic in the rotating frame, constant in MBC -------------
def monodromy_eigs(mats, omega, n, rtol=1e-13, atol=1e-15):
    """Independent Floquet multipliers and their bounds: integrate Phi' = A(t) Phi over one
    period (DOP853). Each internal step keeps its local error within
    ``|rtol |Phi| + atol|_2`` (scaled RMS norm <= 1); an error made at ``t_k`` reaches the
    period end through ``Phi(T) Phi(t_k)^-1`` (Hairer, Norsett and Wanner, Solving Ordinary
    Differential Equations I, Sec. II.3), so ``|dPhi| <= max_k |Phi(T) Phi(t_k)^-1| sum
    local``; a multiplier moves by ``kappa_i |dPhi|`` plus its Wilkinson bound.
    (rtol 1e-13, was 1e-11: at 1e-11 this bound is 8e-7, looser than the 1e-7 the old
    check asked, for 80 % more steps.)"""
    def rhs(t, y):
        return (first_order(*mats(omega * t)) @ y.reshape(n, n)).ravel()
    sol = scipy.integrate.solve_ivp(rhs, (0, 2 * np.pi / omega), np.eye(n).ravel(),
                                    method="DOP853", rtol=rtol, atol=atol)
    Phi = sol.y.reshape(n, n, -1)
    carry = max(np.linalg.norm(Phi[:, :, -1] @ np.linalg.inv(Phi[:, :, k]), 2)
                for k in range(Phi.shape[2]))
    d_phi = carry * np.linalg.norm(rtol * np.abs(sol.y[:, 1:]) + atol, axis=0).sum()
    mu, d_mu = eigenvalues_and_bounds(Phi[:, :, -1])
    kappa = d_mu / (C_LAPACK * n * EPS * np.linalg.norm(Phi[:, :, -1], 2))
    return mu, d_mu + kappa * d_phi


def _nearest(a, b):
    """Index into b of the value nearest each value of a."""
    return np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :]).argmin(axis=1)


def _assert_sets_within(a, da, b, db, what):
    """Each value of a within its bound plus b's of its nearest in b, and back (repeated
    values: several eigenvalues shifted by j n Omega share one multiplier)."""
    j = _nearest(a, b)
    assert_within(a, b[j], da + db[j], what)
    i = _nearest(b, a)
    assert_within(b, a[i], db + da[i], what + " (back)")


def _mbc_eigenvalues_and_bounds(model, n_blades):
    """Eigenvalues of the MBC model's first-order matrix and bounds: Wilkinson's, plus the
    averaging's rounding of M, C, K (mbc_average_bound relative, through M^-1: cond(M))
    carried by each eigenvalue's condition number."""
    A = first_order(model.M, model.C, model.K)
    lam, d = eigenvalues_and_bounds(A)
    kappa = d / (C_LAPACK * A.shape[0] * EPS * np.linalg.norm(A, 2))
    pert = 3 * mbc_average_bound(n_blades) * np.linalg.cond(model.M) * np.linalg.norm(A, 2)
    return lam, d + kappa * pert


@pytest.mark.parametrize("n_blades, omega", [(3, 20.0), (4, 26.0), (5, 15.0)])
def test_rotor_on_hub_mbc_matches_floquet(n_blades, omega):
    data = replace(HAMMOND_1974, n_blades=n_blades)
    mats = ground_resonance_rotating(data, omega=omega)  # coefficients periodic in psi
    model = average_multiblade(lambda p: mats(p)[0], lambda p: mats(p)[1],
                               lambda p: mats(p)[2], n_blades=n_blades, omega=omega, n_fixed=2)
    assert model.residual.max_relative <= mbc_average_bound(n_blades)       # was 1e-12
    lam, d_lam = _mbc_eigenvalues_and_bounds(model, n_blades)
    period = 2 * np.pi / omega
    mu, d_mu = monodromy_eigs(mats, omega, 2 * (n_blades + 2))
    # multipliers agree: exp(lambda T) = mu (to both bounds: ~2e-8, was 1e-7) ...
    z = np.exp(lam * period)
    _assert_sets_within(z, period * np.abs(z) * d_lam, mu, d_mu, "multipliers")
    j = _nearest(z, mu)
    # ... so each MBC eigenvalue is a Floquet exponent shifted by j k Omega, k integer
    # (d ln mu = d mu / |mu|; was 1e-6 for both)
    lam_f = np.log(mu.astype(complex)) / period
    d_exp = d_lam + d_mu[j] / np.abs(mu[j]) / period
    assert_within(lam.real, lam_f[j].real, d_exp, "Floquet exponents")
    k = (lam.imag - lam_f[j].imag) / omega
    assert_within(k, np.round(k), d_exp / omega, "integer shifts")


def test_two_bladed_rotor_on_hub_is_periodic_and_reported():
    data = replace(HAMMOND_1974, n_blades=2)
    mats = ground_resonance_rotating(data, omega=20.0)
    model = average_multiblade(lambda p: mats(p)[0], lambda p: mats(p)[1],
                               lambda p: mats(p)[2], n_blades=2, omega=20.0, n_fixed=2)
    # a two-bladed rotor is anisotropic: the hub sees sum_k zeta_k sin(psi_k)
    # = -2 zeta_d sin(psi), a 1/rev coupling that no averaging removes
    assert model.residual.max_relative > 0.05
    assert model.residual.dominant_harmonic() == 1


def test_sampled_matrices_equal_callables():
    mats = ground_resonance_rotating(HAMMOND_1974, omega=22.0)
    n_psi = 32
    psis = 2 * np.pi * np.arange(n_psi) / n_psi
    samples = [np.array([mats(p)[i] for p in psis]) for i in range(3)]
    a = average_multiblade(*samples, n_blades=4, omega=22.0, n_fixed=2)
    b = average_multiblade(lambda p: mats(p)[0], lambda p: mats(p)[1], lambda p: mats(p)[2],
                           n_blades=4, omega=22.0, n_fixed=2, n_psi=n_psi)
    assert np.array_equal(a.M, b.M) and np.array_equal(a.K, b.K) and a.residual.n_psi == 32


def test_input_transformation_collective_pitch():
    # one pitch input per blade: the MBC input matrix is T^T B T_u
    n, omega = 4, 10.0
    M, C, K = np.eye(n), 0.1 * np.eye(n), 100.0 * np.eye(n)
    B = 5.0 * np.eye(n)  # each blade's pitch moves only its own flap
    Mm, Cm, Km, Bm = to_multiblade(M, C, K, n_blades=n, omega=omega, psi=0.4, B=B,
                                   inputs_per_blade=1)
    # reference: T^T T = diag(N, N/2, N/2, N), so B_mbc = 5 diag(4, 2, 2, 4)
    # T^T B T and T^T 2 M T': two products each, c n eps |T| (|T|, |T'|) |B| (was atol 1e-12
    # and np.isclose's default rtol 1e-5)
    T, dT = mbc_matrix(n, 0.4), mbc_matrix(n, 0.4, 1)
    prod = 2 * C_LAPACK * n * EPS * np.linalg.norm(T, 2)
    assert_within(Bm, 5.0 * np.diag([4.0, 2.0, 2.0, 4.0]), prod * np.linalg.norm(T, 2) * 5.0)
    # Coriolis term 2 M T' couples the cyclic pair: +-2 Omega (N/2) (plus T^T 0.1 T, zero
    # off the diagonal but for its rounding)
    assert_within([Cm[1, 2], Cm[2, 1]], [2 * omega * 2, -2 * omega * 2],
                  prod * (np.linalg.norm(dT, 2) * 2 * omega + 0.1 * np.linalg.norm(T, 2)))


def test_output_transformation_of_blade_rates():
    # reference: the rotating-frame rate of b_k = b_1c cos psi_k + b_1s sin psi_k is
    # (b_1c' + Omega b_1s) cos psi_k + (b_1s' - Omega b_1c) sin psi_k
    n, omega = 3, 7.0
    Cx, Cxd = outputs_to_multiblade(np.zeros((n, n)), np.eye(n), n_blades=n, omega=omega,
                                    psi=1.1, outputs_per_blade=1)
    # T^-1 T and T^-1 Omega T': c n eps |T^-1| (|T|, Omega |T'|) (was 1e-13 and 1e-12)
    T, Ti = mbc_matrix(n, 1.1), mbc_inverse(n, 1.1)
    prod = C_LAPACK * n * EPS * np.linalg.norm(Ti, 2)
    assert_within(Cxd, np.eye(n), prod * np.linalg.norm(T, 2), "Cxd")
    expected = np.zeros((n, n))
    expected[1, 2], expected[2, 1] = omega, -omega
    assert_within(Cx, expected, prod * omega * np.linalg.norm(mbc_matrix(n, 1.1, 1), 2), "Cx")
    with pytest.raises(DimensionError, match="fewer than 3 blades x 2 per-blade outputs"):
        outputs_to_multiblade(np.eye(n), n_blades=n, omega=omega, psi=0.0, outputs_per_blade=2)
    with pytest.raises(DimensionError, match=r"Cq has shape \(3, 2\)"):
        outputs_to_multiblade(np.ones((3, 2)), n_blades=n, omega=omega, psi=0.0)


# -- errors ------------------------------------------------------------------
@pytest.mark.parametrize("bad", [1, 0, 2.5, True])
def test_bad_blade_count(bad):
    with pytest.raises(ValidationError, match="n_blades must be an integer >= 2"):
        mbc_matrix(bad, 0.0)


def test_error_paths():
    with pytest.raises(ValidationError, match="derivative must be 0, 1 or 2"):
        mbc_matrix(3, 0.0, derivative=3)
    with pytest.raises(ValidationError, match="inverse=True needs derivative=0"):
        blade_transform(3, 0.0, inverse=True, derivative=1)
    with pytest.raises(ValidationError, match="n_fixed must be a non-negative integer"):
        blade_transform(3, 0.0, n_fixed=-1)
    with pytest.raises(ValidationError, match="premultiply must be one of"):
        to_multiblade(np.eye(3), np.eye(3), np.eye(3), n_blades=3, omega=1.0, psi=0.0,
                      premultiply="left")
    with pytest.raises(DimensionError, match=r"K has shape \(2, 2\) but the layout"):
        to_multiblade(np.eye(3), np.eye(3), np.eye(2), n_blades=3, omega=1.0, psi=0.0)
    with pytest.raises(DimensionError, match="B has shape"):
        to_multiblade(np.eye(3), np.eye(3), np.eye(3), n_blades=3, omega=1.0, psi=0.0,
                      B=np.ones((2, 1)))
    with pytest.raises(DimensionError, match="fewer than 3 blades x 1 per-blade inputs"):
        to_multiblade(np.eye(3), np.eye(3), np.eye(3), n_blades=3, omega=1.0, psi=0.0,
                      B=np.ones((3, 2)), inputs_per_blade=1)
    with pytest.raises(DimensionError, match="azimuth samples"):
        average_multiblade(np.zeros((8, 3, 3)), np.zeros((6, 3, 3)), np.eye(3), n_blades=3,
                           omega=1.0)
    with pytest.raises(ValidationError, match="n_psi must be an integer >= 4"):
        average_multiblade(np.eye(3), np.eye(3), np.eye(3), n_blades=3, omega=1.0, n_psi=2)
    with pytest.raises(NonFiniteError, match="K has non-finite entries at psi"):
        average_multiblade(np.eye(3), np.eye(3), lambda p: np.full((3, 3), np.nan),
                           n_blades=3, omega=1.0)
