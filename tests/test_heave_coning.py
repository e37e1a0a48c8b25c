"""Tests of masst.parts.rotor.heave_coning."""

import dataclasses

import numpy as np
import pytest
from error_bounds import (
    C_LAPACK,
    EPS,
    assert_within,
    eigenvalues_and_bounds,
    evaluate_bound,
    polynomial_root_bound,
)

from masst.errors import ValidationError
from masst.parts.rotor import (
    SEED001_HOVER,
    heave_coning,
    heave_coning_matrices,
    heave_coning_system,
    rpm_to_rad_s,
)

# the published data, written out independently of the module
MH, NB, R, RPM, SB, IB, GAMMA, NU = 4000.0, 5, 6.0, 330.0, 120.0, 480.0, 8.3, 1.04
OMEGA = RPM * 2 * np.pi / 60


def reference_matrices():
    M = np.array([[MH, NB * SB], [NB * SB, NB * IB]])
    C = NB * GAMMA * OMEGA * IB / (24 * R ** 2) * np.array([[6, 4 * R], [4 * R, 3 * R ** 2]])
    K = NB * OMEGA ** 2 * IB * np.array([[0, 0], [0, NU ** 2]])
    F = NB * OMEGA ** 2 * GAMMA * IB / (24 * R) * np.array([4, 3 * R])
    return M, C, K, F


def test_rpm_conversion():
    # 330 rpm = 5.5 rev/s = 11 pi rad/s
    assert rpm_to_rad_s(330.0) == pytest.approx(11 * np.pi, rel=1e-15)


def test_defaults_are_the_published_data():
    # the function defaults must be the data record of seed 001
    d = SEED001_HOVER
    M, C, K, F = heave_coning_matrices(d.m_h, d.n_blades, d.R, d.omega_rpm, d.S_b, d.I_b,
                                       d.lock, d.nu_b)
    for a, b in zip((M, C, K, F), heave_coning_matrices(), strict=True):
        assert np.array_equal(a, b)
    assert (d.delta3_deg, d.k_gear, d.c_gear) == (15.0, 6.47e5, 6.18e3)


def test_matrices_equal_domain_equations():
    # reference: the section 4.2 equations evaluated in this file
    for a, b in zip(heave_coning_matrices(), reference_matrices(), strict=True):
        assert np.allclose(a, b, rtol=1e-15, atol=0)
    s = heave_coning()
    assert s.coords == ("dz", "beta0") and s.dofs == ("hub.z",) and s.symmetric
    assert np.array_equal(s.Phi, [[1.0, 0.0]]) and s.input_units == ("rad",)


def test_poles_against_characteristic_polynomial():
    # reference: roots of det(s^2 M + s C + K), expanded by hand for 2x2 matrices
    M, C, K, _ = reference_matrices()
    c4 = np.linalg.det(M)
    c3 = M[0, 0] * C[1, 1] + C[0, 0] * M[1, 1] - M[0, 1] * C[1, 0] - C[0, 1] * M[1, 0]
    c2 = (M[0, 0] * K[1, 1] + C[0, 0] * C[1, 1] + K[0, 0] * M[1, 1]
          - M[0, 1] * K[1, 0] - C[0, 1] * C[1, 0] - K[0, 1] * M[1, 0])
    c1 = C[0, 0] * K[1, 1] + K[0, 0] * C[1, 1] - C[0, 1] * K[1, 0] - K[0, 1] * C[1, 0]
    c0 = np.linalg.det(K)
    expected = np.sort_complex(np.roots([c4, c3, c2, c1, c0]))
    # each coefficient's rounding: 2 n eps of its terms' magnitudes (the same sums in |.|)
    aM, aC, aK = np.abs(M), np.abs(C), np.abs(K)
    scale = [aM[0, 0] * aM[1, 1] + aM[0, 1] * aM[1, 0],
             aM[0, 0] * aC[1, 1] + aC[0, 0] * aM[1, 1] + aM[0, 1] * aC[1, 0] + aC[0, 1] * aM[1, 0],
             aM[0, 0] * aK[1, 1] + aC[0, 0] * aC[1, 1] + aK[0, 0] * aM[1, 1]
             + aM[0, 1] * aK[1, 0] + aC[0, 1] * aC[1, 0] + aK[0, 1] * aM[1, 0],
             aC[0, 0] * aK[1, 1] + aK[0, 0] * aC[1, 1] + aC[0, 1] * aK[1, 0] + aK[0, 1] * aC[1, 0],
             aK[0, 0] * aK[1, 1] + aK[0, 1] * aK[1, 0]]
    d_roots = np.array([polynomial_root_bound([c4, c3, c2, c1, c0], r, scale)
                        for r in expected])
    lam, d_lam = eigenvalues_and_bounds(heave_coning_system().A)
    order = np.lexsort((lam.imag, lam.real))          # np.sort_complex's order
    # the realization's Wilkinson bounds + the companion roots' (was 1e-9 |p|max)
    assert_within(lam[order], expected, d_lam[order] + d_roots, "poles vs det")
    poles = heave_coning_system().poles()
    # the numbers reported in docs/rotor.md
    pair = poles[poles.imag > 0][0]
    assert abs(pair) / (2 * np.pi) == pytest.approx(5.7476, abs=1e-4)
    assert -pair.real / abs(pair) == pytest.approx(0.4815, abs=1e-4)
    real = np.sort(poles[poles.imag == 0].real)
    # the free heave's pole at 0 to its Wilkinson bound (was 1e-10)
    assert real[0] == pytest.approx(-1.2298, abs=1e-4)
    assert abs(real[1]) <= d_lam[np.argmin(np.abs(lam))]


def test_frf_against_direct_complex_solve():
    # reference: (-w^2 M + j w C + K) X = F, z'' = -w^2 X_z
    M, C, K, F = reference_matrices()
    plant = heave_coning_system()
    for f_hz in (0.05, 0.5, 2.0, 5.7, 12.0, 25.0, 30.0):
        w = 2 * np.pi * f_hz
        Z = -w ** 2 * M + 1j * w * C + K
        X = np.linalg.solve(Z, F)
        expected = -w ** 2 * X[0]
        got = plant.evaluate(1j * w)[0, 0]
        # the plant's solve bound + the direct solve's c n eps cond(Z) |X| w^2 (was 1e-11 rel)
        direct = C_LAPACK * 2 * EPS * np.linalg.cond(Z) * np.linalg.norm(X) * w ** 2
        assert_within(got, expected, evaluate_bound(plant, [1j * w])[0] + direct, "FRF")


def test_delta3_option():
    # reference: K += F [0, tan(delta3)] with delta3 = 15 deg
    M, C, K, F = reference_matrices()
    M3, C3, K3, F3 = heave_coning_matrices(delta3_deg=15.0)
    assert np.allclose(K3, K + np.outer(F, [0, np.tan(np.deg2rad(15.0))]), rtol=1e-15)
    s = heave_coning(delta3_deg=15.0)
    assert not s.symmetric and s.metadata["delta3_deg"] == 15.0
    # pitch-flap coupling stiffens coning: the coning pole moves up in frequency
    up = heave_coning_system(delta3_deg=15.0).poles()
    base = heave_coning_system().poles()
    assert np.abs(up[up.imag > 0]).max() > np.abs(base[base.imag > 0]).max()


def test_on_ground_adds_gear():
    M, C, K, F = reference_matrices()
    Mg, Cg, Kg, _ = heave_coning_matrices(on_ground=True)
    assert Kg[0, 0] == pytest.approx(6.47e5) and Cg[0, 0] == pytest.approx(C[0, 0] + 6.18e3)
    # with the gear the heave pole at s = 0 becomes a damped oscillation
    p = heave_coning_system(on_ground=True).poles()
    assert np.all(p.real < 0)


def test_data_record_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        SEED001_HOVER.m_h = 1.0


@pytest.mark.parametrize("kwargs, message", [
    ({"m_h": 0.0}, "m_h must be positive"),
    ({"omega_rpm": -1.0}, "omega_rpm must be positive"),
    ({"lock": -1.0}, "lock must be >= 0"),
    ({"n_blades": 1}, "n_blades must be an integer >= 2"),
    ({"m_h": 100.0}, "M positive definite"),
    ({"delta3_deg": 95.0}, r"delta3_deg must be in \(-90, 90\)"),
])
def test_invalid_data(kwargs, message):
    with pytest.raises(ValidationError, match=message):
        heave_coning(**kwargs)
