"""Tests of masst.stability.loops (pilot-vehicle loops built by signal name)."""

import numpy as np
import pytest
from error_bounds import EPS, assert_within, eigenvalues_and_bounds, transfer_bound

from masst import System
from masst.errors import DimensionError, NameLookupError, UnitError, ValidationError
from masst.stability import (
    collective_percent_to_rad,
    margins,
    pilot_vehicle_loop,
    scaled_loop,
)


def _tb(sys, s):
    """Solve bound on ``sys.evaluate(s)`` (the whole block; see transfer_bound)."""
    return float(transfer_bound(sys.A, sys.B, sys.C, s, sys.D)[0])


@pytest.fixture
def plant22():
    """Two controls, two accelerations: a lightly damped heave mode and a surge lag."""
    A = np.array([[0.0, 1.0, 0.0], [-400.0, -4.0, 0.0], [0.0, 0.0, -2.0]])
    B = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    C = np.array([[-400.0, -4.0, 0.0], [0.0, 0.0, 3.0]])
    D = np.array([[1.0, 0.0], [0.0, 0.0]])
    return System(A, B, C, D, inputs=["theta_0", "theta_1s"], outputs=["seat_az", "seat_ax"],
                  input_units="rad", output_units="m/s^2", name="heli")


@pytest.fixture
def pilot11():
    return System.from_zpk([-5.0], [-3.0 + 15j, -3.0 - 15j], -0.02, inputs=["a_seat"],
                           outputs=["collective_rot"], input_units="m/s^2",
                           output_units="rad", name="bdft")


def test_loop_and_closed_loop_pointwise(plant22, pilot11):
    G = 0.8
    pvs = pilot_vehicle_loop(plant22, pilot11, G, acceleration="seat_az")
    assert pvs.loop.inputs == ("a_pilot",) and pvs.loop.outputs == ("a_loop",)
    assert pvs.closed_loop.inputs == ("delta_cm",)
    assert pvs.closed_loop.outputs == ("seat_az", "delta_0", "theta_0")
    assert {s.split(".")[0] for s in pvs.loop.states} == {"pilot", "plant"}
    for f in (0.1, 1.0, 3.18, 10.0):
        s = 2j * np.pi * f
        Hz = plant22.evaluate(s)[0, 0]          # theta_0 -> seat_az
        Hb = pilot11.evaluate(s)[0, 0]
        # tolerances: each side's solve bound, carried through the products and 1 / (1 - L)
        dHz, dHb = _tb(plant22, s), _tb(pilot11, s)
        L = -Hz * G * Hb
        dL = G * (abs(Hb) * dHz + abs(Hz) * dHb) + 4 * EPS * abs(L)
        # domain spec 8.1: L = -Hz G Hb; H_CL = Hz G / (1 - Hz G Hb)
        assert_within(pvs.loop.evaluate(s)[0, 0], L, _tb(pvs.loop, s) + dL, "loop")
        cl = pvs.closed_loop.evaluate(s)[:, 0]
        d_cl = _tb(pvs.closed_loop, s)
        inv = 1 / (1 + L)
        d_inv = dL * abs(inv) ** 2 + 2 * EPS * abs(inv)
        assert_within(cl[0], Hz * G * inv, d_cl + G * (dHz * abs(inv) + abs(Hz) * d_inv), "seat_az")
        assert_within(cl[1], inv, d_cl + d_inv, "delta_0")
        assert_within(cl[2], G * inv, d_cl + G * d_inv, "theta_0")
    # negative-feedback convention: the closed-loop poles of margins(L) are those of H_CL,
    # each computed within its own realization's Wilkinson bound
    lp = pvs.loop
    _, b_loop = eigenvalues_and_bounds(lp.A - lp.B @ lp.C / (1 + lp.D[0, 0]))
    ref, b_cl = eigenvalues_and_bounds(pvs.closed_loop.A)
    order = np.lexsort((ref.imag, ref.real))
    assert_within(np.sort_complex(margins(pvs.loop).closed_loop_poles), ref[order],
                  b_cl[order] + b_loop.max(), "closed-loop poles")
    assert pvs.loop.metadata["gear_ratio"] == G


def test_scaled_loop_is_the_loop_at_another_gear(plant22, pilot11):
    a = pilot_vehicle_loop(plant22, pilot11, 1.0, acceleration="seat_az").loop
    b = pilot_vehicle_loop(plant22, pilot11, 1.7, acceleration="seat_az").loop
    s = 2j * np.pi * 2.5
    assert_within(scaled_loop(a, 1.7).evaluate(s)[0, 0], b.evaluate(s)[0, 0],
                  1.7 * _tb(a, s) + _tb(b, s) + 2 * EPS * abs(b.evaluate(s)[0, 0]), "scaled loop")


def test_collective_percent_to_rad(pilot11):
    pct = pilot11.replace(output_units=["%"])
    conv = collective_percent_to_rad(pct, 45.0)
    s = 2j * np.pi
    # 100 % = 45 deg: factor (45 pi / 180) / 100 rad per %
    ref = pct.evaluate(s)[0, 0] * np.pi / 400
    assert_within(conv.evaluate(s)[0, 0], ref,
                  _tb(conv, s) + np.pi / 400 * _tb(pct, s) + 4 * EPS * abs(ref), "converted pilot")
    assert conv.output_units == ("rad",) and conv.metadata["collective_range_deg"] == 45.0


def test_signal_errors(plant22, pilot11):
    with pytest.raises(ValidationError, match="has 2 outputs"):
        pilot_vehicle_loop(plant22, pilot11)
    with pytest.raises(NameLookupError, match="did you mean 'seat_az'"):
        pilot_vehicle_loop(plant22, pilot11, acceleration="seat_ay")
    with pytest.raises(NameLookupError, match="unknown input 'theta0'"):
        pilot_vehicle_loop(plant22, pilot11, control="theta0", acceleration="seat_az")
    with pytest.raises(UnitError, match=r"\[%\] cannot drive"):
        pilot_vehicle_loop(plant22, pilot11.replace(output_units=["%"]), acceleration="seat_az")
    with pytest.raises(ValidationError, match="gear_ratio must be finite"):
        pilot_vehicle_loop(plant22, pilot11, np.inf, acceleration="seat_az")
    with pytest.raises(ValidationError, match="pilot must be a masst.System"):
        pilot_vehicle_loop(plant22, "mayo", acceleration="seat_az")


def test_structure_needs_conversion(pilot11):
    from masst import Structure

    st = Structure([[1.0]], [[0.1]], [[4.0]], dofs=["hub.z"], Bf=[[1.0]], inputs=["theta_0"])
    with pytest.raises(ValidationError, match="use Structure.to_system first"):
        pilot_vehicle_loop(st, pilot11)


def test_converters_reject_bad_input(pilot11):
    with pytest.raises(ValidationError, match="collective_range_deg must be positive"):
        collective_percent_to_rad(pilot11, 0.0)
    with pytest.raises(ValidationError, match="must be a masst.System"):
        collective_percent_to_rad("h", 10.0)
    with pytest.raises(ValidationError, match="gain must be finite"):
        scaled_loop(pilot11, np.nan)
    with pytest.raises(ValidationError, match="must be a masst.System"):
        scaled_loop(1.0, 2.0)
    with pytest.raises(DimensionError, match="one output"):
        scaled_loop(System.gain([[1.0], [2.0]], inputs=["a"], outputs=["y", "z"]), 2.0)
