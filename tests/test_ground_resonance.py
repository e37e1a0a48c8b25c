"""Tests of masst.parts.rotor.ground_resonance (Hammond 1974 data) and .floquet."""

from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg
from error_bounds import (
    C_LAPACK,
    EPS,
    assert_within,
    eigenvalues_and_bounds,
    formula_error,
    mbc_average_bound,
)

from masst.errors import DimensionError, ValidationError
from masst.parts.rotor import (
    HAMMOND_1974,
    coincidence_speeds,
    floquet_exponents,
    ground_resonance_model,
    ground_resonance_rotating,
    monodromy,
    stability_sweep,
)

D = HAMMOND_1974


def coleman_matrices(omega, c_lag, hub_damping=True):
    """Hand-derived MBC equations of the lag rotor on the hub (N = 4), coordinates
    [zeta_0, zeta_1c, zeta_1s, zeta_d, x, y], blade rows multiplied by N or N/2.

    Blade k: I z'' + c z' + I w^2 z + S (x'' sin psi_k - y'' cos psi_k) = 0 with
    I w^2 = k_lag + e S Omega^2 (lag positive against the rotation); hub:
    (m_x + N m_b) x'' + c_x x' + k_x x + S d2/dt2 sum_k z_k sin psi_k = 0 and
    (m_y + N m_b) y'' + ... - S d2/dt2 sum_k z_k cos psi_k = 0.
    """
    N, I, S, m = 4, D.inertia, D.first_moment, D.blade_mass
    Iw2 = D.k_lag + D.hinge_offset * S * omega ** 2
    h = N / 2
    M = np.diag([N * I, h * I, h * I, N * I, D.m_x + N * m, D.m_y + N * m])
    M[1, 5] = M[5, 1] = -h * S
    M[2, 4] = M[4, 2] = h * S
    C = np.diag([N * c_lag, h * c_lag, h * c_lag, N * c_lag, 0.0, 0.0])
    C[1, 2], C[2, 1] = h * 2 * omega * I, -h * 2 * omega * I
    if hub_damping:
        C[4, 4], C[5, 5] = D.c_x, D.c_y
    K = np.diag([N * Iw2, h * (Iw2 - I * omega ** 2), h * (Iw2 - I * omega ** 2), N * Iw2,
                 D.k_x, D.k_y])
    K[1, 2], K[2, 1] = h * c_lag * omega, -h * c_lag * omega
    return M, C, K


def _abscissa_bound(omega):
    """Bound on the largest real part of an undamped (neutrally stable) sweep point: the
    eigenvalues' Wilkinson bounds plus the averaged M, C, K's rounding (relative
    ``mbc_average_bound`` at the sweep's 4 N + 8 samples, through ``M^-1``: cond(M))
    carried by each eigenvalue's condition number."""
    m = ground_resonance_rotating(D, omega=omega, lag_dampers=[0.0] * 4, hub_damping=False)
    from masst.parts.rotor.mbc import average_multiblade

    model = average_multiblade(lambda p: m(p)[0], lambda p: m(p)[1], lambda p: m(p)[2],
                               n_blades=4, omega=omega, n_fixed=2, n_psi=24)
    A = first_order(model.M, model.C, model.K)
    lam, d = eigenvalues_and_bounds(A)
    kappa = d / (C_LAPACK * A.shape[0] * EPS * np.linalg.norm(A, 2))
    pert = 3 * mbc_average_bound(4, 24) * np.linalg.cond(model.M) * np.linalg.norm(A, 2)
    return float((d + kappa * pert).max())


def first_order(M, C, K):
    n = M.shape[0]
    return np.block([[np.zeros((n, n)), np.eye(n)],
                     [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])


@pytest.mark.parametrize("omega, factor", [(12.0, 1.0), (25.0, 1.0), (25.0, 0.0), (40.0, 0.5)])
def test_model_equals_hand_derived_coleman_equations(omega, factor):
    s = ground_resonance_model(omega=omega, lag_damping=factor)
    M, C, K = coleman_matrices(omega, factor * D.c_lag)
    assert s.coords == ("zeta_0", "zeta_1c", "zeta_1s", "zeta_d", "hub.x", "hub.y")
    for got, want in ((s.M, M), (s.C, C), (s.K, K)):
        # the averaging's rounding (articulated_rotor) + the hand form's few operations and
        # the hub's added masses (was rtol 1e-12, atol 1e-9 max)
        assert_within(got, want, mbc_average_bound(4) * np.abs(want).max() + formula_error(want))


def test_stable_with_the_nominal_damper():
    # Hammond's rotor is free of ground resonance with its dampers (1 to 60 rad/s)
    sweep = stability_sweep(np.linspace(1.0, 60.0, 60))
    assert sweep.growth_rate.max() < -0.02
    # an isotropic rotor is exactly time invariant in MBC: the residual is rounding (was 1e-12)
    assert sweep.unstable_bands() == []
    assert sweep.mbc_residual.max() <= mbc_average_bound(4, n_psi=4 * 4 + 8)


def test_undamped_rotor_has_instability_bands_at_the_coincidence_speeds():
    # Coleman's case: no lag dampers, no hub dampers. Instability only in bands
    # around the speeds where |Omega - omega_lag| equals a hub frequency.
    coin = coincidence_speeds()
    # a product, a quotient and a root on each side: 4 eps each (was rel 1e-14)
    nu = np.sqrt(0.3048 * 289.1 / 1084.7)
    assert_within(coin.nu_lag, nu, 8 * EPS * nu)
    hub = np.sqrt([D.k_x / (D.m_x + 4 * D.blade_mass), D.k_y / (D.m_y + 4 * D.blade_mass)])
    want = hub / (1 - coin.nu_lag)
    # ... and 1 - nu (nu = 0.29: no cancellation) and the quotient (was rtol 1e-14)
    assert_within(coin.omega, want, 16 * EPS * want)
    sweep = stability_sweep(np.arange(10.0, 40.01, 0.5), lag_dampers=[0.0] * 4,
                            hub_damping=False)
    bands = sweep.unstable_bands()
    assert len(bands) == 2
    for (lo, hi), star in zip(bands, coin.omega, strict=True):
        assert lo < star < hi
    # outside the bands the undamped system is neutrally stable
    outside = np.array([not any(lo <= w <= hi for lo, hi in bands) for w in sweep.omega])
    # zero real parts to each point's Wilkinson bound, with the averaging's rounding of
    # M, C, K carried through M^-1 (was 1e-8)
    bound = [_abscissa_bound(w) for w in sweep.omega[outside]]
    assert_within(sweep.growth_rate[outside], 0.0, bound, "neutral stability")
    # the unstable mode's frequency is the regressive lag frequency near the coincidence
    i = int(np.argmin(np.abs(sweep.omega - coin.omega[1])))
    lam = sweep.exponents[i][np.argmax(sweep.exponents[i].real)]
    assert abs(abs(lam.imag) - coin.hub_frequency[1]) < 0.15 * coin.hub_frequency[1]


def test_dampers_removed_hub_damping_destabilizes_every_speed():
    # with the hub dampers kept, the undamped regressive lag mode is unstable at all
    # speeds (growth ~1e-6 1/s at 1 rad/s, peak ~1.03 1/s near the y coincidence)
    sweep = stability_sweep(np.arange(1.0, 60.01, 2.0), lag_dampers=[0.0] * 4)
    assert np.all(sweep.growth_rate > 0)
    peak = sweep.omega[np.argmax(sweep.growth_rate)]
    star = coincidence_speeds().omega
    assert star[0] < peak < 1.2 * star[1] and sweep.growth_rate.max() > 1.0


def test_one_damper_inoperative_needs_floquet():
    # Hammond (1974): with one damper inoperative the periodic system is unstable in
    # a band the azimuth-averaged model misses; the MBC report shows why
    dampers = [D.c_lag] * 3 + [0.0]
    omega = [16.0, 26.0, 40.0]
    exact = stability_sweep(omega, lag_dampers=dampers, method="floquet")
    averaged = stability_sweep(omega, lag_dampers=dampers)
    assert exact.growth_rate[0] < 0 and exact.growth_rate[1] > 0.2 and exact.growth_rate[2] < 0
    assert np.all(averaged.growth_rate < 0)
    assert averaged.mbc_residual.min() > 0.03


def test_floquet_equals_mbc_for_identical_blades():
    # invariant: for an isotropic rotor the MBC model is exact, so the Floquet
    # exponents have the same real parts
    omega = [26.0]
    exact = stability_sweep(omega, method="floquet")
    mbc = stability_sweep(omega)
    assert np.allclose(np.sort(exact.exponents[0].real), np.sort(mbc.exponents[0].real),
                       atol=1e-6)


def test_monodromy_of_a_constant_system_is_expm():
    # reference: Phi(T) = expm(A T) for constant A
    A = np.array([[0.0, 1.0], [-9.0, -0.3]])
    assert np.allclose(monodromy(lambda t: A, 0.7), scipy.linalg.expm(0.7 * A), atol=1e-10)
    lam = floquet_exponents(lambda t: A, 0.7)
    assert np.allclose(np.sort(lam.real), np.sort(np.linalg.eigvals(A).real), atol=1e-9)


def test_coincidence_with_a_lag_spring():
    data = replace(D, k_lag=2.0e5)
    coin = coincidence_speeds(data)
    for w_hub, om in zip(coin.hub_frequency, coin.omega, strict=True):
        w_lag = np.sqrt((data.k_lag + data.hinge_offset * data.first_moment * om ** 2)
                        / data.inertia)
        # brentq's xtol 1e-12 + rtol 4 eps on the root, times the gap's slope, plus the
        # gap's own rounding (a root, a product and a sum: 16 eps of its terms) (was rel 1e-10)
        slope = 1 - data.hinge_offset * data.first_moment * om / (data.inertia * w_lag)
        bound = abs(slope) * (1e-12 + 4 * EPS * om) + 16 * EPS * (om + w_lag)
        assert_within(om - w_lag, w_hub, bound, "coincidence")


def test_errors():
    with pytest.raises(ValidationError, match="lag_damping must be >= 0"):
        ground_resonance_model(omega=20.0, lag_damping=-1.0)
    with pytest.raises(ValidationError, match="lag_dampers must hold 4 values"):
        stability_sweep([20.0], lag_dampers=[1.0, 2.0])
    with pytest.raises(ValidationError, match="method must be 'mbc' or 'floquet'"):
        stability_sweep([20.0], method="hill")
    with pytest.raises(ValidationError, match="positive, finite and increasing"):
        stability_sweep([20.0, 10.0])
    with pytest.raises(ValidationError, match="stiff in-plane rotor"):
        coincidence_speeds(replace(D, hinge_offset=4.0))
    with pytest.raises(ValidationError, match="period must be positive"):
        monodromy(lambda t: np.eye(2), 0.0)
    with pytest.raises(DimensionError, match="must be square"):
        monodromy(lambda t: np.ones((2, 3)), 1.0)
