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
    Z_abs = np.abs(Z)                         # the magnitudes each entry is summed from
    for a, b, k, c in links:
        z = k + 1j * w * c
        Z[a, a] += z
        Z[b, b] += z
        Z[a, b] -= z
        Z[b, a] -= z
        for i, j in ((a, a), (b, b), (a, b), (b, a)):
            Z_abs[i, j] += abs(z)
    F = np.zeros(9)
    F[0] = 1.0
    acc = -w ** 2 * np.linalg.solve(Z, F)
    # componentwise (Skeel) bound of the LU solve (Higham 2002, Thm 9.4; complex: gamma_6n)
    # plus the assembly's rounding (a few sums of complex terms: gamma_8 of their magnitudes)
    lu, piv = scipy.linalg.lu_factor(Z)
    LU = np.abs(np.tril(lu, -1) + np.eye(9)) @ np.abs(np.triu(lu))
    perm = np.arange(9)
    for i, p in enumerate(piv):
        perm[i], perm[p] = perm[p], perm[i]
    LU_rows = np.empty_like(LU)
    LU_rows[perm] = LU
    dZ = eb.gamma(54) * LU_rows + eb.gamma(8) * Z_abs
    d_acc = 1.01 * w ** 2 * np.abs(np.linalg.inv(Z)) @ dZ @ np.abs(acc / w ** 2) \
        + eb.gamma(2) * np.abs(acc)
    return acc, d_acc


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
        acc, d_acc = by_hand(w)
        # both sides' componentwise solve bounds: masst's LU of the balanced sI - A with each
        # entry of the realization a few roundings from the published numbers (gamma_16),
        # and the hand assembly's (by_hand); normwise bounds would be 1e4 looser (stiff legs)
        d_sys = eb.componentwise_transfer_bound(sys, s, data_rel=eb.gamma(16))[:, 0]

        def check(name, want, d_want, f=f, d_sys=d_sys):
            eb.assert_within(response(sys, f, name), want,
                             d_sys[sys.output_index(name)[0]] + d_want, name)

        for name, k in (("seat_az", 2), ("floor_az", 0), ("seat_frame_az", 1), ("head_az", 6),
                        ("upper_torso_az", 5), ("pelvis_az", 3), ("foot_az", 7)):
            check(name, acc[k], d_acc[k])
        # the hands on the grips of levers hinged at the seat node, moved by Mayo's
        # rotation form driven by the floor: collective grip = floor + (H - 1) floor; the
        # cyclic rotates fore-aft and sideways only, so vertically its grip is the floor
        H = mayo_meso(s)
        check("hand_col_az", H * acc[0], abs(H) * d_acc[0] + eb.formula_error(H * acc[0], 16))
        check("hand_cyc_az", acc[0], d_acc[0])
        E = eye(s)
        check("eye_az", E * acc[6], abs(E) * d_acc[6] + eb.formula_error(E * acc[6], 32))
        # seed 004 Eq. 29 with L = 0.35 m (H - 1 cancels: eps |H| more)
        rot = (H - 1) / s ** 2 / 0.35 * acc[0]
        check("collective_rot", rot, abs(rot) * (d_acc[0] / abs(acc[0]) + 24 * eb.EPS
                                                 + eb.EPS * abs(H) / abs(H - 1)))
        # vertically the cyclic grip is the floor: equal output rows of the same solve
        assert_same_row(sys, f, "hand_cyc_az", "floor_az")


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
        # the componentwise solve bound (realization entries gamma_16) plus the formula's
        H = mayo_meso(s)
        d = eb.componentwise_transfer_bound(sys, s, data_rel=eb.gamma(16))
        for name, inp in (("hand_cyc_ax", 0), ("hand_cyc_ay", 1)):
            eb.assert_within(response(sys, f, name, inp), H * ax,
                             d[sys.output_index(name)[0], inp] + eb.formula_error(H * ax, 16), name)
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
        H = mayo_meso(s)
        want = response(sys, f, "col_az") + (H - 1) * response(sys, f, "floor_az")
        # each output within the componentwise solve bound (realization entries gamma_16),
        # carried through the relation, plus its own rounding
        d = eb.componentwise_transfer_bound(sys, s, data_rel=eb.gamma(16))[:, 0]
        i = {n: sys.output_index(n)[0] for n in ("col_az", "floor_az", "hand_col_az")}
        eb.assert_within(response(sys, f, "hand_col_az"), want,
                         d[i["hand_col_az"]] + d[i["col_az"]] + abs(H - 1) * d[i["floor_az"]]
                         + 24 * eb.EPS * (abs(response(sys, f, "col_az"))
                                          + abs(H) * abs(response(sys, f, "floor_az"))),
                         "a_col + (H - 1) a_drive")
        # the cyclic has no node: hinged at the seat node, vertically it is the floor (equal
        # output rows of the same solve)
        assert_same_row(sys, f, "hand_cyc_az", "floor_az")


@pytest.mark.parametrize("drive, signal", [("seat", "seat_frame_az"), ("cushion", "seat_az"),
                                           ("upper_torso", "upper_torso_az")])
def test_arm_drive(drive, signal):
    sys = mount_pilot(rigid_floor(), PilotKit(arm_drive=drive))
    f = 4.0
    s = 2j * np.pi * f
    H = mayo_meso(s)
    d = eb.componentwise_transfer_bound(sys, s, data_rel=eb.gamma(16))[:, 0]
    i = {n: sys.output_index(n)[0] for n in ("floor_az", signal, "hand_col_az")}
    a_floor, a_drive = response(sys, f, "floor_az"), response(sys, f, signal)
    # componentwise solve bounds of the three outputs through the relation, plus its rounding
    eb.assert_within(response(sys, f, "hand_col_az"), a_floor + (H - 1) * a_drive,
                     d[i["hand_col_az"]] + d[i["floor_az"]] + abs(H - 1) * d[i[signal]]
                     + 24 * eb.EPS * (abs(a_floor) + abs(H) * abs(a_drive)), "arm drive")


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
    # the kit's output (componentwise solve bound) against the library block's own
    # evaluation (its solve bound) times the floor's (componentwise)
    s = 2j * np.pi * f
    d = eb.componentwise_transfer_bound(sys, s, data_rel=eb.gamma(16))
    a_x = response(sys, f, "floor_ax", i)
    d_block = float(eb.evaluate_bound(masst.library.get("bdft/seed001/NP-01/run1"), s)[0])
    eb.assert_within(response(sys, f, "cyclic_lon_rot", i), seed001 * a_x,
                     d[sys.output_index("cyclic_lon_rot")[0], i] + abs(seed001)
                     * d[sys.output_index("floor_ax")[0], i] + d_block * abs(a_x)
                     + 4 * eb.EPS * abs(seed001 * a_x), "seed 001 cyclic rotation")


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
