"""Seat and cushion (masst.parts.biodynamics.seat): seed 003 Table 3 on a shaken floor."""

import numpy as np
import pytest
from error_bounds import C_LAPACK, EPS, assert_within, evaluate_bound, formula_error

from masst import Structure, couple
from masst.errors import MatrixPropertyError, ValidationError
from masst.parts.biodynamics import Chain, Segment, base_excitation, clamp, seat_cushion
from masst.parts.biodynamics.seat import seat_chain

# seed 003 Table 3 as printed: m (kg), c (N s/m), k (kN/m)
M_S, C_S, K_S = 13.5, 750.0, 22.6e3
M_C, C_C, K_C = 1.0, 159.0, 37.7e3
FREQ = np.geomspace(0.2, 40.0, 60)


def closed_form_transmissibility(f_hz):
    """2-DOF base excitation, solved by hand: (X_seat, X_cushion) per floor motion.

    m_s x_s'' = -Z_s (x_s - x_b) - Z_c (x_s - x_c),  m_c x_c'' = -Z_c (x_c - x_s).
    """
    w = 2 * np.pi * np.asarray(f_hz)
    zs, zc = K_S + 1j * w * C_S, K_C + 1j * w * C_C
    dc = zc - w ** 2 * M_C
    ts = zs / (zs + zc - w ** 2 * M_S - zc ** 2 / dc)
    return ts, ts * zc / dc


def test_table_converted_to_si():
    # the loader converts kN/m to N/m (x 1000) and keeps kg, N s/m as printed
    ch = seat_chain()
    assert ch.segment("seat").mass == M_S and ch.segment("seat").damping == C_S
    # one IEEE product (value x 1000) of the file's decimal, as the literal here: bit-equal
    assert ch.segment("seat").stiffness == K_S
    assert ch.segment("cushion").stiffness == K_C
    s = seat_cushion()
    prov = s.metadata["provenance"]
    assert prov["data_table"] == "seat_cushion" and prov["status"] == "published"
    assert "Table 3" in prov["publication"]


def test_structure_layout():
    s = seat_cushion()
    assert s.dofs == ("floor.z", "seat.z", "cushion.z")
    # the floor DOF is massless so that couple() merges it into the airframe node
    np.testing.assert_array_equal(s.M, np.diag([0.0, M_S, M_C]))
    assert s.allow_singular_mass
    with pytest.raises(MatrixPropertyError, match="singular"):
        s.to_system()


def test_shaken_floor_matches_closed_form():
    # the brief's method: couple the seat to a floor mass, drive the mass with a force;
    # a_cushion / a_floor is then exactly the base-excitation transmissibility
    floor = Structure([[800.0]], [[0.0]], [[0.0]], dofs=["n.z"], name="floor")
    s = couple([floor, seat_cushion()], [("floor.n.z", "seat.floor.z")])
    sys = s.to_system(inputs=["floor.n.z:force"],
                      outputs=["floor.n.z:acc", "seat.seat.z:acc", "seat.cushion.z:acc"])
    ts, tc = closed_form_transmissibility(FREQ)
    h_bound = evaluate_bound(sys, 2j * np.pi * FREQ)
    for k, (f, ref_s, ref_c) in enumerate(zip(FREQ, ts, tc, strict=True)):
        h = sys.evaluate(2j * np.pi * f)[:, 0]
        # the solve bound (evaluate_bound) carried into h_i / h_0 (4e-12 ... 3e-9 relative;
        # was 1e-10 everywhere), plus the closed form's few dozen roundings, whose sums
        # cancel by at most 5x in this band
        ratio = h_bound[k] * (1 + np.abs(h[1:]).max() / abs(h[0])) / abs(h[0])
        ref = np.array([ref_s, ref_c])
        assert_within(h[1:] / h[0], ref, ratio + formula_error(ref, 5 * 16), f"{f:.3g} Hz")


def test_base_excitation_matches_closed_form():
    r = base_excitation(seat_cushion(), "floor.z", FREQ)
    ts, tc = closed_form_transmissibility(FREQ)
    # the partitioned 2x2 complex solve: cond(Z) c n eps, Z = K - w^2 M + i w C of the seat
    # and cushion, plus the closed form's rounding (16 eps, cancelling by at most 5x)
    w = 2 * np.pi * FREQ
    K = np.array([[K_S + K_C, -K_C], [-K_C, K_C]])
    C = np.array([[C_S + C_C, -C_C], [-C_C, C_C]])
    cond = np.array([np.linalg.cond(K - x * x * np.diag([M_S, M_C]) + 1j * x * C) for x in w])
    rtol = cond * C_LAPACK * 2 * EPS + 5 * 16 * EPS
    np.testing.assert_array_less(np.abs(r.of("seat.z") - ts), rtol * np.abs(ts))
    np.testing.assert_array_less(np.abs(r.of("cushion.z") - tc), rtol * np.abs(tc))
    np.testing.assert_allclose(r.of("floor.z"), 1.0, rtol=0, atol=0)
    # apparent mass tends to the total mass at low frequency (invariant)
    low = base_excitation(seat_cushion(), "floor.z", [1e-3])
    # a physical limit, not rounding: the O(w^2 m / k) term is 2.5e-8 at 1e-3 Hz
    assert abs(low.apparent_mass[0]) == pytest.approx(M_S + M_C, rel=1e-6)


def test_natural_frequencies_and_poles():
    fixed = clamp(seat_cushion(), "floor.z")
    f_hz, _ = fixed.undamped_modes()
    # det(K - w^2 M) = 0: m_s m_c w^4 - (m_s k_c + m_c (k_s + k_c)) w^2 + k_s k_c = 0
    a, b, c = M_S * M_C, -(M_S * K_C + M_C * (K_S + K_C)), K_S * K_C
    w2 = np.sort(np.roots([a, b, c]).real)
    # empirical, not derived: np.roots' bound (polynomial_root_bound) is 2.9e-7 for these
    # unbalanced coefficients, the measured error 2e-16
    np.testing.assert_allclose(f_hz, np.sqrt(w2) / (2 * np.pi), rtol=1e-12)
    # damped poles: roots of det(M s^2 + C s + K), the quartic expanded by hand
    p11 = np.array([M_S, C_S + C_C, K_S + K_C])
    p22 = np.array([M_C, C_C, K_C])
    p12 = np.array([0.0, -C_C, -K_C])
    char = np.polysub(np.polymul(p11, p22), np.polymul(p12, p12))
    ref = np.sort_complex(np.roots(char))
    poles = np.sort_complex(fixed.to_system(inputs=[], outputs=[]).poles())
    # masst's poles sit within their Wilkinson bounds (4.4e-10 relative); np.roots' bound of
    # the reference (polynomial_root_bound) is 3.5e-7, the measured difference 1.1e-15:
    # kept at 1e-9, empirical
    np.testing.assert_allclose(poles, ref, rtol=1e-9)


def test_modified_parameters():
    ch = seat_chain().with_segment("cushion", mass=2.0)
    s = seat_cushion(ch)
    assert s.M[2, 2] == 2.0 and s.metadata["source"].endswith("(modified)")


def test_errors():
    wrong = Chain("floor", (Segment("pan", 10.0, 1e4, 100.0), Segment("cushion", 1.0, 1e4, 10.0)))
    with pytest.raises(ValidationError, match="floor -> seat -> cushion"):
        seat_cushion(wrong)
    with pytest.raises(ValidationError, match="mass must be finite and > 0"):
        Segment("seat", -1.0, 1e4, 10.0)
    with pytest.raises(ValidationError, match="damping must be finite and >= 0"):
        Segment("seat", 1.0, 1e4, float("nan"))
    with pytest.raises(ValidationError, match="unknown fields"):
        seat_chain().with_segment("seat", spring=1.0)
