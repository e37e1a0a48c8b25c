"""Tests of the demo rotor family (components/rotor_family/): physics and shipped file."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from error_bounds import C_LAPACK, EPS, assert_within, formula_error

from masst.trim import FamilyInterpolator, load_family

ROTOR_DIR = Path(__file__).parents[1] / "components" / "rotor_family"


def _module(name):
    spec = importlib.util.spec_from_file_location(name, ROTOR_DIR / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


import masst.parts.rotor.forward_flight as hcff  # noqa: E402

D = hcff.SEED001


def seed001_hover():
    """The seed 001 hover model, typed in from the paper (independent of the module)."""
    m_h, nb, R, om = 4000.0, 5, 6.0, 330.0 * 2 * np.pi / 60
    gam, S, I, nu = 8.3, 120.0, 480.0, 1.04
    M = np.array([[m_h, nb * S], [nb * S, nb * I]])
    C = nb * gam * om * I / (24 * R ** 2) * np.array([[6, 4 * R], [4 * R, 3 * R ** 2]])
    K = nb * om ** 2 * I * np.array([[0, 0], [0, nu ** 2]])
    F = nb * om ** 2 * gam * I / (24 * R) * np.array([[4], [3 * R]])
    return M, C, K, F


def test_hover_without_inflow_is_the_seed_model():
    s = hcff.heave_coning_forward_flight(0.0, inflow="none")
    M, C, K, F = seed001_hover()
    # reference: the seed 001 closed form; both sides are products of a few inputs
    # (under 8 roundings each): formula_error, 16 eps per entry
    for got, ref in ((s.M, M), (s.C, C), (s.K, K), (s.Bf, F)):
        assert_within(got, ref, formula_error(ref, 16), "hover vs seed 001")
    assert s.dofs == ("hub.z",) and s.coords == ("dz", "beta0") and s.input_units == ("rad",)


def test_rotor_engineer_heave_coning_agrees_when_available():
    rotor = pytest.importorskip("masst.parts.rotor")
    if not hasattr(rotor, "heave_coning"):
        pytest.skip("masst.parts.rotor.heave_coning not written yet")
    ref = rotor.heave_coning()
    s = hcff.heave_coning_forward_flight(0.0, inflow="none")
    # both call heave_coning_matrices with the same data (the rpm round trip
    # omega * 60 / (2 pi) errs by up to 4 eps, and the entries are at most quadratic in it)
    for k in ("M", "C", "K", "Bf"):
        assert_within(getattr(s, k), getattr(ref, k), formula_error(getattr(ref, k), 16), k)


def test_forward_flight_pitch_derivatives():
    mu = 0.3
    V = mu * D["rotor_speed"] * D["radius"]
    s0 = hcff.heave_coning_forward_flight(0.0, inflow="none")
    s = hcff.heave_coning_forward_flight(V, inflow="none")
    # reference: Johnson, Helicopter Theory: C_T/(sigma a) = theta (1 + 3/2 mu^2) / 6 and
    # beta_0 = gamma theta (1 + mu^2) / 8 / nu^2 (uniform inflow, untwisted blade)
    # the same F times (1 + 1.5 mu^2), divided by F: the factor's 3 roundings, the product,
    # the quotient and mu = V / (Omega R) from mu (2 roundings): 8 eps relative
    assert s.Bf[0, 0] / s0.Bf[0, 0] == pytest.approx(1 + 1.5 * mu ** 2, rel=8 * EPS, abs=0)
    assert s.Bf[1, 0] / s0.Bf[1, 0] == pytest.approx(1 + mu ** 2, rel=8 * EPS, abs=0)
    assert np.array_equal(s.C, s0.C) and np.array_equal(s.K, s0.K)


def test_trim_inflow_satisfies_glauert():
    for V in (0.0, 15.0, 40.0, 72.0):
        t = hcff.trim_inflow(V, 4000.0, D["rotor_speed"])
        # reference: the momentum relation it solves, C_T = 2 lambda sqrt(mu^2 + lambda^2)
        lam, mu = t["lambda_i"], t["mu"]
        # closed form lambda^2 = (s - mu^2) / 2, s = sqrt(mu^4 + C_T^2): s errs by 4 eps s,
        # the difference cancels, so lambda^2 errs by (4 s + mu^2) / (s - mu^2) eps; the
        # check's own 2 lambda sqrt(mu^2 + lambda^2) and lambda's square root add 10 eps
        # (14 eps in hover, 3.5e3 eps at 72 m/s, where the old 1e-13 = 450 eps was short)
        s_ = math.sqrt(mu ** 4 + t["C_T"] ** 2)
        rel = ((4 * s_ + mu * mu) / (s_ - mu * mu) + 10) * EPS
        assert 2 * lam * math.sqrt(mu ** 2 + lam ** 2) == pytest.approx(t["C_T"], rel=rel, abs=0)


def sigma_a():
    return D["n_blades"] * D["lock_number"] * D["inertia"] / D["radius"] ** 4 / (
        D["air_density"] * math.pi * D["radius"])


def test_hover_heave_damping_is_padfields():
    s = hcff.heave_coning_forward_flight(0.0)
    c00 = seed001_hover()[1][0, 0]
    lam = hcff.trim_inflow(0.0, 4000.0, D["rotor_speed"])["lambda_i"]
    # reference: Padfield, Helicopter Flight Dynamics, hover Z_w with quasi-steady inflow:
    # dC_T/dmu_z = 2 a s lambda / (16 lambda + a s), relative to blade-element a s / 4
    # both sides: closed forms of the seed data in about 20 roundings each (sigma a, the
    # quasi-steady elimination C - b c / den, den = P V_m + C00 without cancellation): 40 eps
    assert s.C[0, 0] == pytest.approx(c00 * 8 * lam / (16 * lam + sigma_a()), rel=40 * EPS,
                                      abs=0)


def test_quasi_steady_inflow_against_a_direct_solve():
    """Eliminate the inflow numerically from the blade-element and momentum equations."""
    V, m = 50.0, 4200.0
    s = hcff.heave_coning_forward_flight(V, mass=m)
    s_be = hcff.heave_coning_forward_flight(V, mass=m, inflow="none")
    t = hcff.trim_inflow(V, m, D["rotor_speed"])
    R, om = D["radius"], D["rotor_speed"]
    P = 2 * D["air_density"] * math.pi * R ** 2 * om * R
    # unknowns [Qz, Qb, v] for a unit z', beta0', theta0 each: blade element (Q = F th - C x'
    # - C[:, 0] v, as v enters like z') and momentum (Qz = P (V_m v + k_c z'))
    Cb, Fb = s_be.C, s_be.Bf[:, 0]
    lhs = np.array([[1, 0, Cb[0, 0]], [0, 1, Cb[1, 0]], [1, 0, -P * t["V_m"]]])
    for col, (zd, bd, th) in enumerate(((1, 0, 0), (0, 1, 0), (0, 0, 1))):
        rhs = np.array([Fb[0] * th - Cb[0, 0] * zd - Cb[0, 1] * bd,
                        Fb[1] * th - Cb[1, 0] * zd - Cb[1, 1] * bd, P * t["k_c"] * zd])
        Q = np.linalg.solve(lhs, rhs)
        ref = s.Bf[:, 0] if col == 2 else -s.C[:, col]
        # LU solve: cond(lhs) c n eps |Q| (+ rhs's 3 roundings), and the model's closed
        # form (the elimination, about 20 roundings): formula_error(ref, 40)
        solve = (np.linalg.cond(lhs) * C_LAPACK * 3 * EPS * np.linalg.norm(Q)
                 + 3 * EPS * np.linalg.norm(rhs) * np.linalg.norm(np.linalg.inv(lhs), 2))
        assert_within(Q[:2], ref, solve + formula_error(ref, 40), f"column {col}")


def test_heave_damping_grows_with_airspeed():
    speeds = np.arange(0.0, 141.0, 20.0) * hcff.KT
    c = [hcff.heave_coning_forward_flight(v).C[0, 0] for v in speeds]
    # reference: Padfield's trend, Z_w grows from hover towards 8 mu / (8 mu + a s) at speed;
    # a modelling limit (lambda_i / mu = 0.027 at 140 kt is neglected), not a rounding
    # tolerance: 2 % kept
    assert np.all(np.diff(c) > 0)
    mu = speeds[-1] / (D["rotor_speed"] * D["radius"])
    c00 = seed001_hover()[1][0, 0]
    assert c[-1] / c00 == pytest.approx(8 * mu / (8 * mu + sigma_a()), rel=0.02)


def test_input_errors():
    with pytest.raises(ValueError, match="inflow must be"):
        hcff.heave_coning_forward_flight(0.0, inflow="dynamic")
    with pytest.raises(ValueError, match="need airspeed >= 0"):
        hcff.heave_coning_forward_flight(-1.0)


def test_shipped_file_matches_its_generator():
    fam = load_family(ROTOR_DIR / "rotor_family.h5")
    gen = _module("make_rotor_family")
    ref = gen.build()
    # reference: the family regenerated by make_rotor_family.py (same code, same data)
    assert fam.grid_shape == (15, 4) and fam.param_names == ("airspeed", "mass")
    assert fam.param_units == ("m/s", "kg")
    assert np.array_equal(fam.points, ref.points)
    # scalar closed forms and elementwise numpy only (no BLAS): bit-equal
    for k in fam.matrix_keys:
        assert np.array_equal(fam.stack(k), ref.stack(k)), k
    assert fam.metadata["generator"] == "components/rotor_family/make_rotor_family.py"
    assert fam.continuity().ok
    # interpolation at 75 kt, midway between grid points h = 10 kt apart (4000 kg is a
    # grid mass): the cubic remainder at mid-interval is (9/16) h^4 |f''''| / 4!, with
    # h^4 f'''' estimated by the model's fourth differences over 40...140 kt, twice for
    # their variation (about 2e-4 relative; the old 1e-3 was 5x looser)
    s = FamilyInterpolator(fam, "cubic")({"airspeed": 75 * hcff.KT, "mass": 4000.0})
    truth = hcff.heave_coning_forward_flight(75 * hcff.KT)
    grid = [hcff.heave_coning_forward_flight(v) for v in np.arange(40.0, 141.0, 10.0) * hcff.KT]
    for k in ("C", "Bf"):
        d4 = np.abs(np.diff([getattr(g, k) for g in grid], 4, axis=0)).max(axis=0)
        assert_within(getattr(s, k), getattr(truth, k), 2 * (9 / 16) / 24 * d4, k)
