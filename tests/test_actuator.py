"""Tests of masst.parts.actuator (servo actuators)."""

import numpy as np
import pytest
import scipy.optimize
from error_bounds import EPS, assert_within, eigenvalues_and_bounds, transfer_bound

from masst import System, interconnect
from masst.errors import ValidationError
from masst.parts.actuator import (
    DEFAULT_ACTUATOR,
    ILLUSTRATIVE_ACTUATOR,
    HydraulicActuatorData,
    bandwidth_hz,
    hydraulic_actuator,
    hydraulic_transfer,
    second_order_actuator,
    swashplate_actuators,
)

# illustrative values, converted here: cm^2 -> m^2, cm^3 -> m^3
BETA, AREA, VOL, MASS, KCE, KV = 1e9, 15e-4, 200e-6, 50.0, 5e-12, 100.0


def formula(s):
    """H_d = K_v / D, H_c = -(K_ce/A^2)(1 + V s/(4 beta K_ce)) / D."""
    wh = np.sqrt(4 * BETA * AREA ** 2 / (VOL * MASS))
    zh = KCE / AREA * np.sqrt(BETA * MASS / VOL)
    D = s ** 3 / wh ** 2 + 2 * zh * s ** 2 / wh + s + KV
    return KV / D, -(KCE / AREA ** 2) * (1 + VOL * s / (4 * BETA * KCE)) / D


def solve_frf(sys, s):
    """Reference evaluation by a direct complex solve of (sI - A) x = B."""
    return sys.C @ np.linalg.solve(s * np.eye(sys.n_states) - sys.A, sys.B) + sys.D


def test_the_numbers_of_components_md():
    d = ILLUSTRATIVE_ACTUATOR
    # w_h = sqrt(4 beta A^2 / (V_t M_t)) = sqrt(9e5) rad/s = 150.99 Hz (expected ~151)
    assert d.omega_h == pytest.approx(np.sqrt(9e5), rel=1e-14)
    assert d.omega_h / (2 * np.pi) == pytest.approx(151.0, abs=0.05)
    # static stiffness A^2 K_v / K_ce = 4.5e7 N/m (expected ~4.5e7)
    assert d.static_stiffness == pytest.approx(4.5e7, rel=1e-14)
    act = hydraulic_actuator(d)
    static = solve_frf(act, 0.0)
    assert -1.0 / static[0, 1].real == pytest.approx(4.5e7, rel=1e-12)
    assert static[0, 0].real == pytest.approx(1.0, rel=1e-12)  # position command
    # bandwidth: half power of |H_d| from the formula, found here with brentq (~16 Hz)
    f3 = scipy.optimize.brentq(lambda f: abs(formula(2j * np.pi * f)[0]) - 2 ** -0.5, 1, 100,
                               xtol=1e-12)
    assert bandwidth_hz(act, "command", "position") == pytest.approx(f3, rel=1e-9)
    assert f3 == pytest.approx(16.29, abs=0.01) and abs(f3 - KV / (2 * np.pi)) < 0.03 * f3


def test_frf_equals_the_merritt_formulas():
    act = hydraulic_actuator(ILLUSTRATIVE_ACTUATOR)
    for f in (0.01, 1.0, 16.0, 100.0, 149.0, 300.0, 1000.0):
        s = 2j * np.pi * f
        Hd, Hc = formula(s)
        got = solve_frf(act, s)[0]
        assert abs(got[0] - Hd) < 1e-10 * abs(Hd)
        assert abs(got[1] - Hc) < 1e-10 * abs(Hc)
        assert np.allclose(hydraulic_transfer(ILLUSTRATIVE_ACTUATOR, s), (Hd, Hc), rtol=1e-12)


def test_hydraulic_resonance_and_the_stability_boundary():
    d = ILLUSTRATIVE_ACTUATOR
    # zeta_h = (K_ce/A) sqrt(beta M/V) = K_v / (2 w_h) here: D(s) = (s + K_v)(s^2 + w_h^2)/w_h^2
    assert d.zeta_h == pytest.approx(KV / (2 * d.omega_h), rel=1e-12)
    assert abs(d.routh_margin) < 1e-12
    act = hydraulic_actuator(d)
    p = act.poles()
    # each pole within the Wilkinson bound of the realization (kappa c n eps |A|)
    lam, bound = eigenvalues_and_bounds(act.A)
    b = bound.max() + 4 * EPS * d.omega_h
    pair = p[np.abs(p.imag) > 0]
    assert np.all(np.abs(np.abs(pair) - d.omega_h) <= b)
    assert np.abs(pair.real).max() <= b  # undamped: on the boundary
    assert np.all(np.abs(p[np.abs(p.imag) == 0].real + KV) <= b)
    # the default adds B_p: ~5 % damping, same stiffness and bandwidth
    q = hydraulic_actuator().poles()
    pq = q[q.imag > 0][0]
    assert -pq.real / abs(pq) == pytest.approx(0.05, abs=0.002)
    assert DEFAULT_ACTUATOR.routh_margin > 0.5
    assert DEFAULT_ACTUATOR.static_stiffness == pytest.approx(4.5e7, rel=1e-14)
    assert bandwidth_hz(hydraulic_actuator(), "command", "position") == pytest.approx(
        bandwidth_hz(hydraulic_actuator(d), "command", "position"), rel=1e-3)


def test_rate_and_acceleration_outputs():
    act = hydraulic_actuator()
    s = 2j * np.pi * 20.0
    G = solve_frf(act, s)
    # reference: derivatives of the position response, to the solve bound of the block
    # (whole-block 2-norm) times |s| and |s|^2
    d = transfer_bound(act.A, act.B, act.C, s, act.D)[0]
    assert np.all(np.abs(G[1] - s * G[0]) <= d * (1 + abs(s)) + 4 * EPS * np.abs(G[1]))
    assert np.all(np.abs(G[2] - s ** 2 * G[0]) <= d * (1 + abs(s) ** 2) + 4 * EPS * np.abs(G[2]))


def test_second_order_command_model():
    wa, za = 2 * np.pi * 12.0, 0.6
    act = second_order_actuator(wa, za, unit="rad")
    # reference: poles w_a (-zeta +- j sqrt(1 - zeta^2)), H = w^2/(s^2 + 2 zeta w s + w^2)
    expected = wa * np.array([-za + 1j * np.sqrt(1 - za ** 2), -za - 1j * np.sqrt(1 - za ** 2)])
    _, bound = eigenvalues_and_bounds(act.A)
    assert_within(np.sort_complex(act.poles()), np.sort_complex(expected),
                  bound.max() + 4 * EPS * wa, "second-order poles")
    for f in (0.5, 12.0, 40.0):
        s = 2j * np.pi * f
        ref = wa ** 2 / (s ** 2 + 2 * za * wa * s + wa ** 2)
        assert_within(solve_frf(act, s)[0, 0], ref,
                      transfer_bound(act.A, act.B, act.C, s, act.D)[0] + 16 * EPS * abs(ref),
                      "second-order FRF")
    assert act.input_units == ("rad",)


def feathering_load(k_theta, controls=("theta_0", "theta_1c", "theta_1s")):
    """Hinge moments Q = k theta resisting each control (a pitch-link spring)."""
    return System.gain(np.diag(k_theta), inputs=list(controls),
                       outputs=[f"Q_{c}" for c in controls], input_units="rad",
                       output_units="N*m", name="blades")


@pytest.mark.parametrize("azimuths", [(0.0, 120.0, 240.0), (0.0, 90.0, 180.0)])
def test_swashplate_load_loop_static_compliance(azimuths):
    lever, k = 0.2, np.array([3e5, 2e5, 2e5])
    sw = swashplate_actuators(azimuths_deg=azimuths, lever=lever)
    controls = ("theta_0", "theta_1c", "theta_1s")
    loop = interconnect(
        [sw, feathering_load(k)],
        [(f"swashplate.{c}", f"blades.{c}") for c in controls]
        + [(f"blades.Q_{c}", f"swashplate.{c}_load") for c in controls],
        inputs=[f"swashplate.{c}_cmd" for c in controls],
        outputs=[f"swashplate.{c}" for c in controls])
    # reference: theta = theta_cmd - c (lever^2 G^T G)^-1 K theta with the actuator
    # compliance c = K_ce / (A^2 K_v), G rows [1, cos phi_j, sin phi_j]
    phi = np.deg2rad(azimuths)
    G = np.column_stack([np.ones(3), np.cos(phi), np.sin(phi)])
    c = KCE / (AREA ** 2 * KV)
    expected = np.linalg.inv(np.eye(3) + c * np.linalg.solve(lever ** 2 * G.T @ G, np.diag(k)))
    assert np.allclose(solve_frf(loop, 0.0).real, expected, rtol=1e-10, atol=1e-14)
    # without load the controls follow the commands exactly at low frequency
    assert np.allclose(solve_frf(sw, 0.0)[:3, :3].real, np.eye(3), atol=1e-12)


def test_tail_rotor_single_actuator():
    sw = swashplate_actuators(azimuths_deg=[0.0], controls=["theta_0TR"], lever=0.1)
    assert sw.inputs == ("theta_0TR_cmd", "theta_0TR_load") and sw.n_states == 3
    # hinge moment Q -> actuator force Q / lever -> theta change c Q / lever^2
    static = solve_frf(sw, 0.0).real
    assert static[0, 1] == pytest.approx(-KCE / (AREA ** 2 * KV) / 0.1 ** 2, rel=1e-10)


def test_errors():
    with pytest.raises(ValidationError, match="omega_a must be positive"):
        second_order_actuator(0.0, 0.5)
    with pytest.raises(ValidationError, match="zeta_a must be positive"):
        second_order_actuator(10.0, 0.0)
    with pytest.raises(ValidationError, match="area must be positive"):
        HydraulicActuatorData(beta=1e9, area=0.0, volume=1e-4, mass=1.0, kce=1e-12, kv=10.0)
    with pytest.raises(ValidationError, match="bp must be >= 0"):
        HydraulicActuatorData(beta=1e9, area=1e-3, volume=1e-4, mass=1.0, kce=1e-12, kv=10.0,
                              bp=-1.0)
    with pytest.raises(ValidationError, match="mixing matrix singular"):
        swashplate_actuators(azimuths_deg=(0.0, 0.0, 180.0))
    with pytest.raises(ValidationError, match="need 1 or 3 azimuths"):
        swashplate_actuators(azimuths_deg=(0.0, 180.0))
    with pytest.raises(ValidationError, match="lever must be positive"):
        swashplate_actuators(lever=0.0)
    with pytest.raises(ValidationError, match="2 actuators for 3 azimuths"):
        swashplate_actuators([hydraulic_actuator(), hydraulic_actuator()])
    with pytest.raises(ValidationError, match="must have inputs"):
        swashplate_actuators(second_order_actuator(10.0, 0.5))
    with pytest.raises(ValidationError, match="stays above"):
        bandwidth_hz(System.gain(1.0, inputs=["u"], outputs=["y"]))
    with pytest.raises(ValidationError, match="static gain"):
        bandwidth_hz(System([[0.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["u"], outputs=["y"]))
