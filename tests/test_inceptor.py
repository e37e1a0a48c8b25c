"""Inceptors (masst.parts.biodynamics.inceptor): rigid-lever kinematics against closed forms."""

import error_bounds as eb
import numpy as np
import pytest

from masst import Structure, interconnect
from masst.errors import UnitError, ValidationError
from masst.parts.biodynamics.bdft import mayo, seed001_bdft
from masst.parts.biodynamics.inceptor import (
    SUPPORT_INPUTS,
    LeverRotation,
    collective_lever,
    cyclic_stick,
    inceptor,
)
from masst.parts.cbcheck import rigid_body_modes

RNG = np.random.default_rng(20)
FREQ_HZ = np.array([0.7, 3.0, 12.5, 27.5])
R_ARM = np.array([0.31, -0.12, 0.22])          # hinge to grip, m


def response(sys, f_hz, u):
    """Outputs for a harmonic input phasor ``u`` at ``f_hz``."""
    return sys.evaluate(2j * np.pi * f_hz) @ u


def response_bound(sys, f_hz, u):
    """Bound on each entry of :func:`response`: the solve bound of ``evaluate`` (2-norm of
    the whole block) times ``|u|``, plus the product's rounding."""
    G = sys.evaluate(2j * np.pi * f_hz)
    return (float(eb.evaluate_bound(sys, 2j * np.pi * f_hz)[0]) * np.linalg.norm(u)
            + eb.gamma(2 * len(u)) * np.abs(G) @ np.abs(u))


def test_rigid_floor_no_feedthrough_gives_a_plus_alpha_cross_r():
    lever = inceptor(np.linalg.norm(R_ARM), R_ARM, [LeverRotation("rot", (0, 1, 0))])
    for f in FREQ_HZ:
        a = RNG.normal(size=3) + 1j * RNG.normal(size=3)
        alpha = RNG.normal(size=3) + 1j * RNG.normal(size=3)
        grip = response(lever, f, np.r_[a, alpha])[:3]
        expected = a + np.cross(alpha, R_ARM)
        eb.assert_within(grip, expected, response_bound(lever, f, np.r_[a, alpha])[:3]
                         + eb.gamma(4) * (np.abs(a) + np.linalg.norm(alpha) * np.linalg.norm(R_ARM)),
                         "a + alpha x r")


def test_grip_is_the_acceleration_of_the_rigid_floor_at_the_grip_point():
    """A free rigid body, forced harmonically: its own acceleration at the grip point
    (rigid-body modes of masst.parts.cbcheck) equals the lever's grip output driven by
    the hinge node (translation and rotation, three axes)."""
    hinge = np.array([1.0, 0.4, 0.1])
    nodes = {"hinge": tuple(hinge), "grip": tuple(hinge + R_ARM), "cg": (0.0, 0.0, 0.0)}
    dofs = [f"{n}.{c}" for n in nodes for c in ("x", "y", "z", "rx", "ry", "rz")]
    phi = rigid_body_modes(dofs, nodes)                         # (18, 6)
    M = np.diag([500.0, 500.0, 500.0, 80.0, 120.0, 60.0])
    floor = Structure(M, np.zeros((6, 6)), np.zeros((6, 6)), dofs=dofs, Phi=phi, nodes=nodes,
                      name="floor")
    forces = [f"cg.{c}:force" for c in ("x", "y", "z", "rx", "ry", "rz")]
    outs = {f"{n}_{c}": f"{n}.{c}:acc" for n in ("hinge", "grip")
            for c in ("x", "y", "z", "rx", "ry", "rz")}
    mech = floor.to_system(inputs=forces, outputs=outs, name="mech")
    lever = inceptor(np.linalg.norm(R_ARM), R_ARM, [LeverRotation("rot", (0, 1, 0))],
                     name="lever")
    conns = [(f"mech.hinge_{c}", f"lever.{s}")
             for c, s in zip(("x", "y", "z", "rx", "ry", "rz"), SUPPORT_INPUTS, strict=True)]
    sys = interconnect([mech, lever], conns, inputs=[(f, [f"mech.{f}"]) for f in forces],
                       outputs=[(f"g{c}", [f"lever.grip_a{c}"]) for c in "xyz"]
                       + [(f"p{c}", [f"mech.grip_{c}"]) for c in "xyz"])
    for f in FREQ_HZ:
        u = RNG.normal(size=6) * 1e3
        y = response(sys, f, u)
        d = response_bound(sys, f, u)
        eb.assert_within(y[:3], y[3:], d[:3] + d[3:], "lever grip vs rigid body")


@pytest.mark.parametrize("block", [mayo("mesomorphic", "rotation", stick_length_m=0.35),
                                   seed001_bdft(-10.95, 0.34, 0.29, 2.42)])
def test_lever_rotation_on_a_still_floor_gives_L_theta_ddot(block):
    L = 0.35
    axis = np.array([0.0, -1.0, 0.0])
    lever = inceptor(L, (1, 0, 0), [LeverRotation("rot", tuple(axis), block)])
    direction = np.cross(axis, [1.0, 0.0, 0.0])                  # +z: the grip goes up
    for f in FREQ_HZ:
        w = 2 * np.pi * f
        y = response(lever, f, np.r_[np.zeros(6), 1.0])
        theta = block.evaluate(1j * w)[0, 0]
        d_theta = float(eb.evaluate_bound(block, 1j * w)[0])
        d_y = response_bound(lever, f, np.r_[np.zeros(6), 1.0])
        eb.assert_within(y[3], theta, d_y[3] + d_theta, "the rotation output")
        expected = L * (-w * w) * theta * direction              # L theta''
        eb.assert_within(y[:3], expected, d_y[:3] + L * w * w * d_theta
                         + eb.gamma(4) * np.abs(expected), "L theta''")


def test_mayo_lever_gives_mayo_relative_hand_motion():
    """Mayo's rotation form for the lever's own length: L theta'' = (H - 1) a."""
    lever = collective_lever(length_m=0.42)
    for f in FREQ_HZ:
        s = 2j * np.pi * f
        H = (4.02 * s + 555.4) / (s * s + 13.31 * s + 555.4)       # Mayo, written out
        y = response(lever, f, np.r_[np.zeros(6), 1.0])
        # the formula's rounding (16 eps |H|) plus that of subtracting 1
        eb.assert_within(y[2], H - 1, response_bound(lever, f, np.r_[np.zeros(6), 1.0])[2]
                         + eb.formula_error(H, 16) + eb.EPS * abs(H - 1), "(H - 1) a")
        assert abs(y[0]) + abs(y[1]) <= response_bound(lever, f, np.r_[np.zeros(6), 1.0])[:2].sum()


def test_floor_motion_and_lever_rotation_add():
    block = mayo("ectomorphic", "rotation", stick_length_m=0.5)
    lever = inceptor(0.5, R_ARM, [LeverRotation("rot", (0.2, 1.0, -0.3), block)])
    for f in FREQ_HZ:
        u_floor = np.r_[RNG.normal(size=6), 0.0]
        u_drive = np.r_[np.zeros(6), RNG.normal()]
        both = response(lever, f, u_floor + u_drive)
        apart = response(lever, f, u_floor) + response(lever, f, u_drive)
        # the same G (evaluate is deterministic), the inputs on disjoint entries (their sum is
        # exact): only the products' summation order differs, gamma_8 |G| |u| twice
        G = lever.evaluate(2j * np.pi * f)
        eb.assert_within(both, apart, 2 * eb.gamma(8) * np.abs(G) @ np.abs(u_floor + u_drive),
                         "superposition")


def test_cyclic_rotations_move_the_grip_fore_aft_and_sideways():
    stick = cyclic_stick(length_m=0.6)
    assert stick.inputs[6:] == ("a_drive_cyclic_lon", "a_drive_cyclic_lat")
    f = 5.0
    lon = response(stick, f, np.r_[np.zeros(6), 1.0, 0.0])
    lat = response(stick, f, np.r_[np.zeros(6), 0.0, 1.0])
    assert abs(lon[0]) > 0 and abs(lon[1]) == 0 and abs(lon[2]) == 0
    assert abs(lat[1]) > 0 and abs(lat[0]) == 0 and abs(lat[2]) == 0
    s = 2j * np.pi * f
    H = (4.02 * s + 555.4) / (s * s + 13.31 * s + 555.4)
    d = [response_bound(stick, f, np.r_[np.zeros(6), 1.0, 0.0])[0],
         response_bound(stick, f, np.r_[np.zeros(6), 0.0, 1.0])[1]]
    eb.assert_within([lon[0], lat[1]], [H - 1, H - 1],
                     np.array(d) + eb.formula_error(H, 16) + eb.EPS * abs(H - 1), "cyclic (H - 1) a")


def test_offset_adds_to_the_rotation_lever_arm_only():
    off = np.array([0.0, 0.1, -0.05])
    lever = inceptor(0.3, (1, 0, 0), [LeverRotation("rot", (0, -1, 0))], offset_m=off)
    alpha = np.array([0.3, -0.2, 0.5])
    y = response(lever, 2.0, np.r_[np.zeros(3), alpha])
    arm = off + [0.3, 0, 0]
    eb.assert_within(y[:3], np.cross(alpha, arm), response_bound(lever, 2.0, np.r_[np.zeros(3), alpha])[:3]
                     + 2 * eb.gamma(3) * np.linalg.norm(alpha) * np.linalg.norm(arm), "offset arm")


def test_bad_levers_raise():
    with pytest.raises(ValidationError, match="relative degree"):
        inceptor(0.3, (1, 0, 0), [LeverRotation("rot", (0, 1, 0),
                                                seed001_bdft(-10.95, 0.34, 0.29, 2.42).replace(
                                                    D=[[1.0]]))])
    with pytest.raises(UnitError, match="rad per m/s"):
        inceptor(0.3, (1, 0, 0), [LeverRotation("rot", (0, 1, 0), mayo("mesomorphic"))])
    with pytest.raises(ValidationError, match="length"):
        collective_lever(length_m=0.0)
    with pytest.raises(ValidationError, match="direction"):
        inceptor(0.3, (0, 0, 0), [LeverRotation("rot", (0, 1, 0))])
    with pytest.raises(ValidationError, match="distinct"):
        inceptor(0.3, (1, 0, 0), [LeverRotation("r", (0, 1, 0)), LeverRotation("r", (1, 0, 0))])
