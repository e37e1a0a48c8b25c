"""Tests of masst.stability.robust: eigenloci, generalized Nyquist, vehicle stability limits."""

import control as ct
import numpy as np
import pytest

import masst.library
from masst import System
from masst.core.interconnect import append
from masst.errors import DimensionError, ValidationError
from masst.parts.rotor import heave_coning_system
from masst.stability import (
    eigenloci,
    generalized_nyquist,
    margins,
    pilot_exceedance,
    pilot_vehicle_loop,
    stability_limits,
)

F = np.geomspace(0.01, 20.0, 300)


def sys_from(A, B, C, D, name="H"):
    m, p = np.shape(B)[1], np.shape(C)[0]
    return System(A, B, C, D, inputs=[f"u{i}" for i in range(m)],
                  outputs=[f"y{i}" for i in range(p)], name=name)


def rotated(H: System, T: np.ndarray) -> System:
    """T H T^-1: same eigenvalues at every frequency, fully coupled entries."""
    Ti = np.linalg.inv(T)
    return H.replace(B=H.B @ Ti, C=T @ H.C, D=T @ H.D @ Ti)


def diag_loop(k2: float) -> System:
    """diag(2/(s - 1), k2/(s + 1)^3): loop 1 stabilizes one open-loop RHP pole, loop 2 is
    stable for k2 < 8 (Routh) and has two RHP closed-loop poles above."""
    a = System([[1.0]], [[1.0]], [[2.0]], [[0.0]], inputs=["u"], outputs=["y"], name="a")
    b = System.from_zpk([], [-1.0] * 3, k2, inputs=["u"], outputs=["y"], name="b")
    return append(a, b)


def test_siso_eigenlocus_is_the_nyquist_curve():
    L = System.from_zpk([-2.0], [-1.0 + 4j, -1.0 - 4j, -0.5], 6.0, inputs=["e"], outputs=["y"])
    loci = eigenloci(L, F)
    # reference: the dense complex solve of System.evaluate at each frequency
    ref = np.array([L.evaluate(2j * np.pi * f)[0, 0] for f in F])
    np.testing.assert_allclose(loci.values[0], ref, rtol=1e-11)
    np.testing.assert_allclose(loci.left[0, 0] * loci.right[0, 0], 1.0, rtol=1e-12)
    np.testing.assert_allclose(loci.distance[0], np.abs(ref + 1.0), rtol=1e-11)
    np.testing.assert_allclose(loci.direction_deg[0], np.angle(-(ref + 1.0), deg=True),
                               atol=1e-9)


def test_eigenloci_from_a_frequency_response_object():
    from masst.sweep import frequency_response

    H = rotated(diag_loop(4.0), np.array([[1.0, 0.5], [-0.3, 2.0]]))
    fr = frequency_response(H, F)
    a = eigenloci(fr)
    b = eigenloci(H, F)
    np.testing.assert_allclose(a.values, b.values, rtol=1e-9)


@pytest.mark.parametrize("k2, z_expected", [(4.0, 0), (10.0, 2)])
def test_two_by_two_classified_by_encirclements(k2, z_expected):
    T = np.array([[1.0, 0.7], [-0.4, 1.5]])
    H = rotated(diag_loop(k2), T)
    res = generalized_nyquist(H)
    assert res.open_loop_rhp_poles == 1
    # known: Z = 0 (k2 = 4) or 2 (k2 = 10, Routh on (s+1)^3 + k2), so N = P - Z
    assert res.closed_loop_rhp_poles == z_expected
    assert res.encirclements == 1 - z_expected
    assert res.stable == (z_expected == 0)
    # independent check: eigenvalues of the closed loop from python-control's feedback
    ref = np.linalg.eigvals(ct.feedback(ct.ss(H.A, H.B, H.C, H.D), np.eye(2)).A)
    assert int(np.sum(ref.real > 0)) == z_expected
    np.testing.assert_allclose(np.sort_complex(res.closed_loop_poles), np.sort_complex(ref),
                               rtol=1e-9, atol=1e-9)
    # the per-locus contributions add up to the total
    assert res.locus_encirclements.sum() == pytest.approx(res.encirclements, abs=1e-6)


@pytest.mark.parametrize("gain", [0.3, 1.0, 3.0, 10.0])
def test_coupled_two_by_two_against_eigenvalues(gain):
    # a seeded, genuinely coupled 2x2 loop (6 states): the criterion must agree with the
    # closed-loop eigenvalues at every gain
    rng = np.random.default_rng(4)
    A = np.diag([-0.5, -1.0, -2.0, -0.2, -4.0, 0.3])
    A[3, 4], A[4, 3] = 6.0, -6.0
    B = rng.standard_normal((6, 2))
    C = rng.standard_normal((2, 6))
    H = sys_from(A, B, gain * C, np.zeros((2, 2)))
    res = generalized_nyquist(H)
    ref = np.linalg.eigvals(A - B @ (gain * C))
    assert res.open_loop_rhp_poles == 1
    assert res.closed_loop_rhp_poles == int(np.sum(ref.real > 0))
    assert res.stable == bool(np.all(ref.real < 0))


def test_integrator_on_the_axis_uses_a_shifted_contour():
    # 1/s (stable closed loop at s = -1): the pole at 0 is kept on the stable side
    L = System([[0.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["e"], outputs=["y"])
    res = generalized_nyquist(L)
    assert res.contour_shift > 0 and res.open_loop_rhp_poles == 0
    assert res.stable and res.encirclements == 0


def test_eigenvector_normalization_and_sensitivity():
    H = rotated(diag_loop(4.0), np.array([[1.0, 0.7], [-0.4, 1.5]]))
    loci = eigenloci(H, F[::30])
    resp = np.stack([H.evaluate(2j * np.pi * f) for f in F[::30]], axis=2)
    for k in range(loci.freq_hz.size):
        vl, vr, lam = loci.left[:, :, k], loci.right[:, :, k], loci.values[:, k]
        np.testing.assert_allclose(vl.T @ vr, np.eye(2), atol=1e-12)          # v_L^T v_R = 1
        np.testing.assert_allclose(vl.T @ resp[:, :, k], lam[:, None] * vl.T, atol=1e-10)
    # first-order sensitivity: error of l(H + e dH) - l(H) - e dl is O(e^2)
    rng = np.random.default_rng(0)
    dH = rng.standard_normal((2, 2)) + 1j * rng.standard_normal((2, 2))
    dl = loci.sensitivity(dH)
    np.testing.assert_allclose(dl, np.einsum("ijkf,jk->if", loci.gradient(), dH), rtol=1e-12)
    errs = []
    for eps in (1e-3, 1e-4):
        pert = eigenloci(type("R", (), {"response": resp + eps * dH[:, :, None],
                                        "freq_hz": loci.freq_hz})())
        # match the perturbed eigenvalues to the nominal ones (small perturbation)
        err = 0.0
        for k in range(loci.freq_hz.size):
            for i in range(2):
                j = np.argmin(np.abs(pert.values[:, k] - loci.values[i, k]))
                err = max(err, abs(pert.values[j, k] - loci.values[i, k] - eps * dl[i, k]))
        errs.append(err)
    assert errs[1] < errs[0] / 50     # quadratic: a factor ~100 for a factor 10 in eps


def test_continuity_ordering_follows_each_locus():
    # diag(1/(s + 1), 2/(s + 3)) rotated: loci cross in magnitude; each locus must stay one
    # of the two SISO functions across the whole grid
    a = System([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["u"], outputs=["y"], name="a")
    b = System([[-3.0]], [[1.0]], [[2.0]], [[0.0]], inputs=["u"], outputs=["y"], name="b")
    H = rotated(append(a, b), np.array([[2.0, 1.0], [1.0, 1.0]]))
    loci = eigenloci(H, F)
    s = 2j * np.pi * F
    fa, fb = 1 / (s + 1), 2 / (s + 3)
    first = 0 if abs(loci.values[0, 0] - fa[0]) < 1e-9 else 1
    np.testing.assert_allclose(loci.values[first], fa, rtol=1e-9)
    np.testing.assert_allclose(loci.values[1 - first], fb, rtol=1e-9)


def test_stability_limit_of_heave_coning_and_mayo_overlay():
    plant = heave_coning_system()
    f = np.geomspace(0.5, 10.0, 400)
    (lim,) = stability_limits(plant, {"collective-heave": ("theta_0", "hub_az")}, f)
    G = np.array([plant.evaluate(2j * np.pi * x)[0, 0] for x in f])
    np.testing.assert_allclose(lim.magnitude, 1 / np.abs(G), rtol=1e-10)
    np.testing.assert_allclose(lim.vehicle * lim.limit, -1.0, rtol=1e-12)   # G H_lim = -1
    np.testing.assert_allclose(np.exp(1j * np.deg2rad(lim.phase_deg)),
                               np.exp(1j * (np.pi - np.angle(G))), atol=1e-9)
    assert lim.unit == "rad/(m/s^2)"
    # a physical BDFT (positive feedthrough, domain 8.1) at gear 0.9 compared in the
    # "feedthrough" convention; the same check in "feedback" convention with H_p = -G H
    pilot = masst.library.get("bdft/seed001/NP-01/run1")
    hp = 0.9 * np.array([pilot.evaluate(2j * np.pi * x)[0, 0] for x in f])
    ex = pilot_exceedance(lim, hp, convention="feedthrough")
    ex2 = pilot_exceedance(lim, -hp, convention="feedback")
    np.testing.assert_allclose(ex.magnitude_ratio, ex2.magnitude_ratio)
    assert ex.bands_hz == ex2.bands_hz
    # reference: the phase crossings of the SISO loop L = -G (0.9 H) from margins; the
    # phase coincidences are where L is real negative, with |L| as the magnitude ratio
    m = margins(pilot_vehicle_loop(plant, pilot, 0.9).loop, freq_hz=f)
    pcs = [c for c in m.phase_crossings if c.freq_hz > 0]
    assert len(ex.phase_matches) == len(pcs) >= 1
    for pm_, c in zip(ex.phase_matches, pcs, strict=True):
        assert pm_.freq_hz == pytest.approx(c.freq_hz, rel=2e-3)
        assert pm_.magnitude_ratio == pytest.approx(abs(c.value), rel=1e-2)
    # at gear 0.9 this run is unstable (critical 0.835): one match above the limit
    assert len(ex.unstable_matches) == 1 and ex.bands_hz


def test_pilot_exceedance_with_a_system_pilot():
    G = System.from_zpk([], [-1.0 + 10j, -1.0 - 10j], -150.0, inputs=["c"], outputs=["a"])
    (lim,) = stability_limits(G, {"ch": ("c", "a")}, F)
    pilot = System.gain(1.0, inputs=["a"], outputs=["c"])
    ex = pilot_exceedance(lim, pilot)
    # G H_p = -150/(s^2 + 2 s + 101): real negative (phase match) only at w = 0, |.| = 1.49
    assert ex.phase_matches == ()
    assert ex.bands_hz and ex.bands_hz[0][0] == pytest.approx(F[0])


def test_robust_input_errors():
    H = System.gain([[1.0, 2.0]], inputs=["a", "b"], outputs=["y"])
    with pytest.raises(DimensionError, match="must be square"):
        eigenloci(H, F)
    with pytest.raises(DimensionError, match="must be square"):
        generalized_nyquist(H)
    with pytest.raises(ValidationError, match="freq_hz is required"):
        eigenloci(System.gain(1.0, inputs=["e"], outputs=["y"]))
    with pytest.raises(ValidationError, match="strictly increasing"):
        eigenloci(System.gain(1.0, inputs=["e"], outputs=["y"]), [2.0, 1.0])
    with pytest.raises(ValidationError, match="expected a System"):
        eigenloci([1, 2, 3])
    with pytest.raises(ValidationError, match="must be a masst.System"):
        generalized_nyquist("H")
    with pytest.raises(ValidationError, match="not finite at 0.0 Hz"):
        eigenloci(System([[0.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["e"], outputs=["y"]),
                  [0.0, 1.0])
    G = System.gain(2.0, inputs=["c"], outputs=["a"])
    (lim,) = stability_limits(G, {"ch": ("c", "a")}, [1.0, 2.0])
    with pytest.raises(ValidationError, match="no channels"):
        stability_limits(G, {}, [1.0])
    with pytest.raises(ValidationError, match=r"\(control, acceleration\)"):
        stability_limits(G, {"ch": "c"}, [1.0])
    with pytest.raises(ValidationError, match="must be a masst.System"):
        stability_limits("G", {"ch": ("c", "a")}, [1.0])
    with pytest.raises(ValidationError, match="convention"):
        pilot_exceedance(lim, np.ones(2), convention="positive")
    with pytest.raises(DimensionError, match="limit's grid"):
        pilot_exceedance(lim, np.ones(3))
    with pytest.raises(ValidationError, match="StabilityLimit"):
        pilot_exceedance("lim", np.ones(2))
    with pytest.raises(DimensionError, match="must be SISO"):
        pilot_exceedance(lim, System.gain([[1.0, 1.0]], inputs=["a", "b"], outputs=["y"]))
    loci = eigenloci(System.gain(1.0, inputs=["e"], outputs=["y"]), [1.0, 2.0])
    with pytest.raises(DimensionError, match="dH has shape"):
        loci.sensitivity(np.ones((2, 2)))
