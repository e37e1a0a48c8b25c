"""Pilot kit (masst.parts.biodynamics.kit) against models assembled by hand."""

import math

import error_bounds as eb
import numpy as np
import pytest
import scipy.linalg

import masst.library
from masst import Structure, System
from masst.errors import (
    DuplicateNameError,
    NameLookupError,
    UnitError,
    ValidationError,
)
from masst.library import reference_airframe
from masst.parts.biodynamics import PilotKit, SeatedBody, boileau_rakheja, mount_pilot
from masst.parts.biodynamics.kit import GVI_OUTPUTS
from masst.parts.modal import REFERENCE_AIRFRAME_FILE

M_FLOOR = 500.0
FREQ = np.array([0.7, 2.0, 4.6, 9.0, 17.0, 25.0])
# published values, typed from the sources (N, m, s, kg)
SEAT = [(13.5, 22.6e3, 750.0), (1.0, 37.7e3, 159.0)]                     # seed 003 Table 3
BODY = [(12.78, 90000.0, 2064.0), (8.62, 162800.0, 4585.0), (28.49, 183000.0, 4750.0),
        (5.31, 310000.0, 400.0)]                                          # recalled
FOOT, CALF, THIGH = (1.0, 51.4e3, 63.1e3), (3.8, 54.4e3, 43.7e3), (9.8, 53.8e3, 44.3e3)


def rigid_floor(axes=("z",), extra=None):
    """One rigid floor carrying the seat and the pedals (a single mass per axis)."""
    n = len(axes)
    dofs = [f"{node}.{a}" for node in ("seat", "pedal") for a in axes]
    return Structure(M_FLOOR * np.eye(n), np.zeros((n, n)), np.zeros((n, n)), dofs=dofs,
                     Phi=np.vstack([np.eye(n), np.eye(n)]), name="floor")


def by_hand(w):
    """Vertical response per unit floor force, assembled from the published numbers.

    Coordinates: 0 floor (= seat and pedal nodes), 1 seat frame, 2 cushion + thigh (the
    thigh rests on the cushion), 3 pelvis, 4 lower torso, 5 upper torso, 6 head, 7 foot,
    8 calf. Returns the accelerations of all coordinates.
    """
    masses = [M_FLOOR, SEAT[0][0], SEAT[1][0] + THIGH[0]] + [b[0] for b in BODY] + [FOOT[0],
                                                                                   CALF[0]]
    links = [(0, 1, *SEAT[0][1:]), (1, 2, *SEAT[1][1:])]
    links += [(i + 1, i + 2, k, c) for i, (_, k, c) in enumerate(BODY, start=1)]
    links += [(0, 7, FOOT[1], FOOT[2]), (7, 8, CALF[1], CALF[2]), (8, 2, THIGH[1], THIGH[2])]
    Z = np.diag(-w ** 2 * np.array(masses, dtype=complex))
    for a, b, k, c in links:
        z = k + 1j * w * c
        Z[a, a] += z
        Z[b, b] += z
        Z[a, b] -= z
        Z[b, a] -= z
    F = np.zeros(9)
    F[0] = 1.0
    return -w ** 2 * np.linalg.solve(Z, F)


def mayo_meso(s):
    return (4.02 * s + 555.4) / (s ** 2 + 13.31 * s + 555.4)       # seed 000 Eq. 1


def eye(s):
    zeta = 0.4
    fn = 18.0 / (math.sqrt(math.sqrt(1 + 8 * zeta ** 2) - 1) / (2 * zeta))
    w = 2 * math.pi * fn
    return (2 * zeta * w * s + w ** 2) / (s ** 2 + 2 * zeta * w * s + w ** 2)


def response(sys, f, output, inp=0):
    return sys.evaluate(2j * np.pi * f)[sys.output_index(output)[0], inp]


def assert_same_row(sys, f, a, b, inp=0):
    """Outputs ``a`` and ``b`` have equal rows of C and D: equal to the products' rounding
    (not bit-equal: a BLAS kernel may sum two equal rows in different orders)."""
    s = 2j * np.pi * f
    ia, ib = sys.output_index(a)[0], sys.output_index(b)[0]
    eb.assert_within(response(sys, f, a, inp), response(sys, f, b, inp),
                     eb.shared_solve_bound(sys, s, ia, ib, col=inp), f"{a} = {b}")


def test_rigid_floor_equals_hand_assembly():
    sys = mount_pilot(rigid_floor(), inputs={"F": "seat.z:force"})
    assert sys.inputs == ("F",)
    for f in FREQ:
        w, s = 2 * np.pi * f, 2j * np.pi * f
        acc = by_hand(w)
        # dense solves of a stiff (legs) model both ways: empirical 1e-9 relative (not
        # derived: the normwise solve bound is 3e-6 ... 3e-9 relative, 1e6 above the measured
        # 1e-14 ... 1e-15; a componentwise bound of the state-space solve is needed)
        assert response(sys, f, "seat_az") == pytest.approx(acc[2], rel=1e-9)
        assert response(sys, f, "floor_az") == pytest.approx(acc[0], rel=1e-9)
        assert response(sys, f, "seat_frame_az") == pytest.approx(acc[1], rel=1e-9)
        assert response(sys, f, "head_az") == pytest.approx(acc[6], rel=1e-9)
        assert response(sys, f, "upper_torso_az") == pytest.approx(acc[5], rel=1e-9)
        assert response(sys, f, "pelvis_az") == pytest.approx(acc[3], rel=1e-9)
        assert response(sys, f, "foot_az") == pytest.approx(acc[7], rel=1e-9)
        # the hands on the grips of levers hinged at the seat node, moved by Mayo's
        # rotation form driven by the floor: collective grip = floor + (H - 1) floor; the
        # cyclic rotates fore-aft and sideways only, so vertically its grip is the floor
        assert response(sys, f, "hand_col_az") == pytest.approx(mayo_meso(s) * acc[0], rel=1e-9)
        assert response(sys, f, "hand_cyc_az") == pytest.approx(acc[0], rel=1e-9)
        # vertically the cyclic grip is the floor: equal output rows of the same solve
        assert_same_row(sys, f, "hand_cyc_az", "floor_az")
        assert response(sys, f, "eye_az") == pytest.approx(eye(s) * acc[6], rel=1e-9)
        # seed 004 Eq. 29 with L = 0.35 m
        rot = (mayo_meso(s) - 1) / s ** 2 / 0.35 * acc[0]
        assert response(sys, f, "collective_rot") == pytest.approx(rot, rel=1e-9)


def test_outputs_and_omissions_on_a_vertical_floor():
    sys = mount_pilot(rigid_floor())
    assert sys.outputs[:5] == ("seat_az", "hand_col_az", "hand_cyc_az", "eye_az", "foot_az")
    omitted = sys.metadata["omitted_outputs"]
    for name in ("hand_col_ax", "hand_col_ay", "hand_cyc_ax", "hand_cyc_ay"):
        assert "host has no DOF 'seat." in omitted[name] and name not in sys.outputs
    assert "vertical only" in omitted["foot_ax"]
    assert "no drive acceleration along x" in omitted["cyclic_lon_rot"]
    assert sys.metadata["pilot_kit"]["collective_rotation"] == "mayo/mesomorphic"


def test_three_axis_floor_horizontal_components():
    sys = mount_pilot(rigid_floor(("x", "y", "z")),
                      inputs={"Fx": "seat.x:force", "Fy": "seat.y:force", "Fz": "seat.z:force"})
    assert sys.outputs[:11] == GVI_OUTPUTS
    for f in FREQ[::2]:
        s = 2j * np.pi * f
        ax = 1.0 / M_FLOOR         # a = F / m: the pilot models are vertical, the floor alone in x
        # the collective rotates vertically: horizontally its grip is the floor, a lone mass
        # whose acceleration per force is the feedthrough 1 / 500 (one division, as here)
        assert response(sys, f, "hand_col_ax", 0) == ax
        assert response(sys, f, "hand_col_ay", 1) == ax
        # the cyclic's two rotations give Mayo's H on the horizontal floor acceleration:
        # empirical 1e-10 (not derived: the normwise bound carries the stiff legs' |A|)
        assert response(sys, f, "hand_cyc_ax", 0) == pytest.approx(mayo_meso(s) * ax, rel=1e-10)
        assert response(sys, f, "hand_cyc_ay", 1) == pytest.approx(mayo_meso(s) * ax, rel=1e-10)
        for grip in ("col", "cyc"):       # vertical force, horizontal grip: a structural zero
            assert response(sys, f, f"hand_{grip}_ax", 2) == 0
        assert response(sys, f, "foot_ax", 0) == ax
        assert response(sys, f, "foot_ay", 1) == ax


def test_inceptor_node():
    # a collective hinge on a spring (5 kg, 1e5 N/m) off the floor: a_hand = a_col + (H - 1) a_drive
    M = np.diag([M_FLOOR, 5.0])
    K = 1e5 * np.array([[1.0, -1.0], [-1.0, 1.0]])
    host = Structure(M, np.zeros((2, 2)), K, dofs=["seat.z", "pedal.z", "col.z"],
                     Phi=[[1, 0], [1, 0], [0, 1]], name="floor")
    sys = mount_pilot(host, PilotKit(collective_node="col"), inputs={"F": "seat.z:force"},
                      outputs={"col_az": "col.z:acc"})
    for f in FREQ:
        s = 2j * np.pi * f
        want = response(sys, f, "col_az") + (mayo_meso(s) - 1) * response(sys, f, "floor_az")
        # empirical 1e-10 (not derived: normwise solve bounds of the stiff model, as above)
        assert response(sys, f, "hand_col_az") == pytest.approx(want, rel=1e-10)
        # the cyclic has no node: hinged at the seat node, vertically it is the floor (equal
        # output rows of the same solve)
        assert_same_row(sys, f, "hand_cyc_az", "floor_az")


@pytest.mark.parametrize("drive, signal", [("seat", "seat_frame_az"), ("cushion", "seat_az"),
                                           ("upper_torso", "upper_torso_az")])
def test_arm_drive(drive, signal):
    sys = mount_pilot(rigid_floor(), PilotKit(arm_drive=drive))
    f = 4.0
    # empirical 1e-10 (not derived: normwise solve bounds of the stiff model)
    assert response(sys, f, "hand_col_az") == pytest.approx(
        response(sys, f, "floor_az") + (mayo_meso(2j * np.pi * f) - 1) * response(sys, f, signal),
        rel=1e-10)


def test_feet_options():
    f = 6.0
    rigid = mount_pilot(rigid_floor(), PilotKit(feet="rigid"))
    # rigid feet, or no legs: the foot output row equals the floor row
    assert_same_row(rigid, f, "foot_az", "floor_az")
    no_legs = mount_pilot(rigid_floor(), PilotKit(legs=False))
    assert_same_row(no_legs, f, "foot_az", "floor_az")
    no_pedal = mount_pilot(rigid_floor(), PilotKit(pedal_node=None))
    assert "foot_az" not in no_pedal.outputs
    assert no_pedal.metadata["omitted_outputs"]["foot_az"] == "no pedal node given"


def craig_bampton_body():
    """Boileau & Rakheja as a user's Craig-Bampton model: the seat-surface DOF kept, the four
    fixed-interface modes (all, so exact) as coordinates, physical DOFs through Phi."""
    s = boileau_rakheja().structure
    i = [1, 2, 3, 4]
    T = np.zeros((5, 5))
    T[0, 0] = 1.0
    T[1:, 0] = -np.linalg.solve(s.K[np.ix_(i, i)], s.K[i, 0])     # constraint mode
    T[1:, 1:] = scipy.linalg.eigh(s.K[np.ix_(i, i)], s.M[np.ix_(i, i)])[1]
    return Structure(T.T @ s.M @ T, T.T @ s.C @ T, T.T @ s.K @ T, dofs=s.dofs, Phi=T,
                     allow_singular_mass=True, name="cms_body")


def test_user_reduced_body_gives_the_same_model():
    ref = mount_pilot(rigid_floor())
    cms = mount_pilot(rigid_floor(), PilotKit(body=SeatedBody(craig_bampton_body())))
    for f in FREQ:
        for out in ("seat_az", "head_az", "eye_az", "hand_col_az"):
            # empirical 1e-8 (not derived: two realizations of the stiff body, normwise
            # solve bounds as above plus the user's CMS congruence)
            assert response(cms, f, out) == pytest.approx(response(ref, f, out), rel=1e-8)


def test_other_blocks():
    from masst.parts.biodynamics import seed000_bdft

    kit = PilotKit(collective_rotation=seed000_bdft("pilot1-10pct", collective_range_deg=45.0),
                   cyclic_lon_rotation=masst.library.get("bdft/seed001/NP-01/run1"),
                   cyclic_lat_rotation="mayo/ectomorphic", eyes="eye/rigid")
    sys = mount_pilot(rigid_floor(("x", "y", "z")), kit)
    assert "collective_rot" in sys.outputs and "cyclic_lon_rot" in sys.outputs
    f = 3.0
    # rigid eyes: the head's row (driven vertically; input 0 is the horizontal seat force,
    # to which both are exactly zero)
    assert_same_row(sys, f, "eye_az", "head_az", sys.input_index("seat.z:force")[0])
    seed001 = masst.library.get("bdft/seed001/NP-01/run1").evaluate(2j * np.pi * f)[0, 0]
    i = sys.input_index("seat.x:force")[0]
    # empirical 1e-10 (not derived: normwise solve bounds of the stiff model)
    assert response(sys, f, "cyclic_lon_rot", i) == pytest.approx(
        seed001 * response(sys, f, "floor_ax", i), rel=1e-10)


@pytest.mark.skipif(not REFERENCE_AIRFRAME_FILE.exists(), reason="reference airframe not built")
def test_reference_airframe():
    af = reference_airframe()
    sys = mount_pilot(af, PilotKit(collective_node="collective", cyclic_node="cyclic"),
                      inputs={"hub_fz": "hub.z:force"})
    assert sys.outputs[:12] == (*GVI_OUTPUTS, "collective_rot")
    h = sys.evaluate(2j * np.pi * 25.0)
    assert np.all(np.isfinite(h)) and abs(h[0, 0]) > 0


def test_from_mapping():
    kit = PilotKit.from_mapping({"seat_node": "seat", "feet": "rigid", "legs": True,
                                 "collective_rotation": "mayo/ectomorphic"})
    assert kit.feet == "rigid" and kit.collective_rotation == "mayo/ectomorphic"
    with pytest.raises(NameLookupError, match="did you mean 'pedal_node'"):
        PilotKit.from_mapping({"pedal_nod": "pedal"})
    with pytest.raises(ValidationError, match="expected a mapping"):
        PilotKit.from_mapping(["seat"])


def test_errors():
    with pytest.raises(ValidationError, match="arm_drive must be one of"):
        PilotKit(arm_drive="elbow")
    with pytest.raises(ValidationError, match="feet must be one of"):
        PilotKit(feet="loose")
    with pytest.raises(ValidationError, match="name must be a non-empty string without dots"):
        PilotKit(name="a.b")
    with pytest.raises(ValidationError, match="legs must be True, False, a Chain or one of"):
        PilotKit(legs="yes")
    with pytest.raises(ValidationError, match="airframe must be a Structure"):
        mount_pilot("floor")
    with pytest.raises(NameLookupError, match="unknown DOF 'cockpit.z'"):
        mount_pilot(rigid_floor(), PilotKit(seat_node="cockpit"))
    with pytest.raises(NameLookupError, match="unknown host input 'hub.z:force'"):
        mount_pilot(rigid_floor(), inputs=["hub.z:force"])
    with pytest.raises(NameLookupError, match="unknown host output"):
        mount_pilot(rigid_floor(), outputs={"x": "hub.z:acc"})
    with pytest.raises(DuplicateNameError, match="clash"):
        mount_pilot(rigid_floor(), outputs={"seat_az": "seat.z:acc"})
    with pytest.raises(UnitError, match="must give a rotation in 'rad'"):
        mount_pilot(rigid_floor(), PilotKit(collective_rotation="bdft/mayo/mesomorphic"))
    with pytest.raises(UnitError, match="must give a rotation in 'rad'"):
        mount_pilot(rigid_floor(), PilotKit(collective_rotation="bdft/seed000/pilot1-10pct"))
    with pytest.raises(ValidationError, match="collective_length must be a length"):
        PilotKit(collective_length=0.0)
    two = System.gain(np.eye(2), inputs=["a", "b"], outputs=["c", "d"], name="two")
    with pytest.raises(ValidationError, match="must be a SISO block"):
        mount_pilot(rigid_floor(), PilotKit(eyes=two))
    vertical = mount_pilot(rigid_floor(), PilotKit(cyclic_lon_rotation="bdft/seed001/NP-01/run1"))
    assert "cyclic_lon_rot" not in vertical.outputs
    with pytest.raises(NameLookupError, match="unknown library block"):
        mount_pilot(rigid_floor(), PilotKit(eyes="eye/blurry"))
