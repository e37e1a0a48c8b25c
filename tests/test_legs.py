"""Lower limbs (masst.parts.biodynamics.legs): seed 003 Table 2, both feet options."""

import math

import numpy as np
import pytest
import scipy.linalg
from error_bounds import (
    C_LAPACK,
    EPS,
    assert_within,
    eigenvalues_and_bounds,
    evaluate_bound,
    formula_error,
)

from masst import Structure, couple
from masst.errors import ValidationError
from masst.parts.biodynamics import Chain, Segment, base_excitation, clamp, lower_limbs
from masst.parts.biodynamics.legs import leg_chain

# seed 003 Table 2 as printed: m (kg), c (kN s/m), k (kN/m); converted here by hand
M_T, C_T, K_T = 9.8, 44.3e3, 53.8e3
M_C, C_C, K_C = 3.8, 43.7e3, 54.4e3
M_F, C_F, K_F = 1.0, 63.1e3, 51.4e3
FREQ = np.geomspace(0.2, 40.0, 50)


def chain_recursion(masses, stiff, damp, w):
    """Base-excited chain by impedance recursion from the free top end (independent of
    any matrix): returns the motion of each mass per base motion and the apparent mass.

    D_N = -w^2 m_N; above mass i the chain presents E_{i+1} = z D / (z + D) of the link z
    and the dynamic stiffness D of what it carries; D_i = -w^2 m_i + E_{i+1};
    x_i / x_{i-1} = z_i / (z_i + D_i).
    """
    z = [k + 1j * w * c for k, c in zip(stiff, damp, strict=True)]
    n = len(masses)
    D = [None] * n
    D[-1] = -w ** 2 * masses[-1]
    for i in range(n - 2, -1, -1):
        D[i] = -w ** 2 * masses[i] + z[i + 1] * D[i + 1] / (z[i + 1] + D[i + 1])
    t, out = 1.0, []
    for i in range(n):
        t = t * z[i] / (z[i] + D[i])
        out.append(t)
    am = z[0] * D[0] / (z[0] + D[0]) / (-w ** 2)
    return np.array(out), am


def test_table_converted_to_si():
    ch = leg_chain()
    # kN s/m and kN/m -> x 1000; the very large damping values are kept as published
    for name, (m, c, k) in {"thigh": (M_T, C_T, K_T), "calf": (M_C, C_C, K_C),
                            "foot": (M_F, C_F, K_F)}.items():
        seg = ch.segment(name)
        # one IEEE product (value x 1000) of the file's decimal, as the literal here: bit-equal
        assert (seg.mass, seg.damping, seg.stiffness) == (m, c, k)
    prov = lower_limbs().metadata["provenance"]
    assert prov["status"] == "published" and "Table 2" in prov["publication"]


def test_layout_both_feet_options():
    s = lower_limbs()
    assert s.dofs == ("pedal.z", "foot.z", "calf.z", "thigh.z", "cushion.z")
    # cushion.z is the thigh's coordinate (the thigh rests on the cushion)
    np.testing.assert_array_equal(s.Phi[4], s.Phi[3])
    r = lower_limbs(feet="rigid")
    assert r.dofs == ("pedal.z", "calf.z", "thigh.z", "foot.z", "cushion.z")
    np.testing.assert_array_equal(r.Phi[3], r.Phi[0])          # foot = pedal
    np.testing.assert_array_equal(r.M, np.diag([M_F, M_C, M_T]))
    assert not r.allow_singular_mass and s.allow_singular_mass


@pytest.mark.parametrize("feet", ["pedal", "rigid"])
def test_pedal_shaken_matches_recursion(feet):
    # pedal driven, thigh end free (cushion not connected): the 3-DOF chain (2-DOF with
    # rigid feet), via couple() to a pedal mass driven by a force, as the brief asks
    legs = lower_limbs(feet=feet)
    floor = Structure([[500.0]], [[0.0]], [[0.0]], dofs=["n.z"], name="floor")
    sys = couple([floor, legs], [("floor.n.z", "legs.pedal.z")]).to_system(
        inputs=["floor.n.z:force"],
        outputs=["floor.n.z:acc", "legs.foot.z:acc", "legs.calf.z:acc", "legs.thigh.z:acc"])
    direct = base_excitation(legs, "pedal.z", FREQ)
    h_bound = evaluate_bound(sys, 2j * np.pi * FREQ)
    masses, stiff, damp = (([M_F, M_C, M_T], [K_F, K_C, K_T], [C_F, C_C, C_T]) if feet == "pedal"
                           else ([M_C, M_T], [K_C, K_T], [C_C, C_T]))
    for k, f in enumerate(FREQ):
        w = 2 * np.pi * f
        if feet == "pedal":
            ref, am = chain_recursion([M_F, M_C, M_T], [K_F, K_C, K_T], [C_F, C_C, C_T], w)
        else:
            t, am = chain_recursion([M_C, M_T], [K_C, K_T], [C_C, C_T], w)
            ref, am = np.concatenate([[1.0], t]), am + M_F
        h = sys.evaluate(2j * np.pi * f)[:, 0]
        # the recursion: a few dozen roundings, no cancellation (z + D of overdamped links)
        rec = formula_error(ref, 64)
        # the coupled system's solve bound (evaluate_bound) carried into the ratio h_i / h_0:
        # 3e-10 ... 3e-6 relative over the band (the old 1e-9 sat below it at most
        # frequencies: the legs are heavily overdamped, poles down to -1.1e5 rad/s)
        ratio = h_bound[k] * (1 + np.abs(h[1:]).max() / abs(h[0])) / abs(h[0])
        assert_within(h[1:] / h[0], ref, ratio + rec, f"coupled, {f:.3g} Hz")
        # the direct partitioned solve of the free DOFs' Z = K - w^2 M + i w C:
        # cond(Z) c n eps relative (LU with partial pivoting), plus the recursion's rounding
        n = len(masses)
        Kh = np.diag(np.add(stiff, stiff[1:] + [0.0])) - np.diag(stiff[1:], 1) - np.diag(stiff[1:], -1)
        Ch = np.diag(np.add(damp, damp[1:] + [0.0])) - np.diag(damp[1:], 1) - np.diag(damp[1:], -1)
        Z = Kh - w * w * np.diag(masses) + 1j * w * Ch
        solve = np.linalg.cond(Z) * C_LAPACK * n * EPS
        got = [direct.of(d)[k] for d in ("foot.z", "calf.z", "thigh.z")]
        assert_within(got, ref, solve * np.abs(ref).max() + rec, f"direct, {f:.3g} Hz")
        assert direct.apparent_mass[k] == pytest.approx(am, rel=solve + 64 * EPS, abs=0)


def test_natural_frequencies_against_independent_eigenvalues():
    # nominal: fixed pedal, free thigh; M^-1 K built by hand from the published numbers
    M = np.diag([M_F, M_C, M_T])
    K = np.array([[K_F + K_C, -K_C, 0], [-K_C, K_C + K_T, -K_T], [0, -K_T, K_T]])
    ref = np.sort(np.sqrt(scipy.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * np.pi)
    f_hz, _ = clamp(lower_limbs(), "pedal.z").undamped_modes()
    # Wilkinson bounds of M^-1 K's eigenvalues, for either side (M diagonal, so the pencil
    # has the same condition); f ~ sqrt(lambda) halves them: 4e-15 ... 3e-13 (was 1e-10)
    lam, bound = eigenvalues_and_bounds(np.linalg.solve(M, K))
    order = np.argsort(lam.real)
    assert_within(f_hz, ref, ref * bound[order] / lam.real[order], "natural frequencies")
    # rigid feet: 2-DOF closed form m_c m_t w^4 - (m_c k_t + m_t (k_c + k_t)) w^2 + k_c k_t = 0
    w2 = np.sort(np.roots([M_C * M_T, -(M_C * K_T + M_T * (K_C + K_T)), K_C * K_T]).real)
    f_r, _ = clamp(lower_limbs(feet="rigid"), "pedal.z").undamped_modes()
    # empirical, not derived: np.roots' bound (Edelman-Murakami, polynomial_root_bound) is
    # 1.9e-7 for these unbalanced coefficients, the measured error 2e-16
    np.testing.assert_allclose(f_r, np.sqrt(w2) / (2 * np.pi), rtol=1e-12)


def test_damped_poles_are_overdamped_as_documented():
    # lower_limbs.yaml states that every mode is overdamped with the published damping;
    # reference: eigenvalues of the hand-built first-order matrix
    M = np.diag([M_F, M_C, M_T])
    K = np.array([[K_F + K_C, -K_C, 0], [-K_C, K_C + K_T, -K_T], [0, -K_T, K_T]])
    C = np.array([[C_F + C_C, -C_C, 0], [-C_C, C_C + C_T, -C_T], [0, -C_T, C_T]])
    A = np.block([[np.zeros((3, 3)), np.eye(3)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam, bound = eigenvalues_and_bounds(A)
    order = np.argsort(lam.real)
    ref, bound = lam.real[order], bound[order]
    poles = clamp(lower_limbs(), "pedal.z").to_system(inputs=[], outputs=[]).poles()
    # the Wilkinson bound of each (simple, real) pole, for either side: 3e-14 ... 6e-9
    # relative (the old 1e-8 on all)
    order = np.argsort(poles.real)
    assert np.all(np.abs(poles.imag[order]) <= 2 * bound)
    assert_within(poles.real[order], ref, 2 * bound, "damped poles")


def test_errors():
    with pytest.raises(ValidationError, match="feet must be one of"):
        lower_limbs(feet="loose")
    wrong = Chain("pedal", (Segment("foot", 1.0, 1e4, 1.0), Segment("shin", 3.0, 1e4, 1.0),
                            Segment("thigh", 9.0, 1e4, 1.0)))
    with pytest.raises(ValidationError, match="pedal -> foot -> calf -> thigh"):
        lower_limbs(wrong)


def test_physiological_variant_keeps_masses_and_stiffnesses_damping_ratio_0_3():
    from masst.parts.biodynamics.legs import leg_chain

    pub, phys = leg_chain(), leg_chain(data="physiological")
    for a, b in zip(pub.segments, phys.segments, strict=True):
        assert (a.name, a.mass, a.stiffness) == (b.name, b.mass, b.stiffness)
        # zeta = c / (2 sqrt(k m)); the file rounds c to 1 N s/m: |dc| <= 0.5 N s/m
        # (3.4e-4 ... 1.1e-3 in zeta)
        crit = 2 * math.sqrt(b.stiffness * b.mass)
        assert b.damping / crit == pytest.approx(0.3, rel=0, abs=0.5 / crit + 8 * EPS)
        # the published damping ratios are 30-140: overdamped links
        assert a.damping / (2 * math.sqrt(a.stiffness * a.mass)) > 30


def test_horizontal_rigid_masses():
    from masst.parts.biodynamics.legs import lower_limbs

    s = lower_limbs(horizontal=True)
    assert s.dofs[-4:] == ("pedal.x", "pedal.y", "cushion.x", "cushion.y")
    assert np.diag(s.M)[-4:].tolist() == [4.8, 4.8, 9.8, 9.8]
    assert not s.K[-4:].any() and not s.C[-4:].any()
