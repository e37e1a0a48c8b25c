"""Tests of masst.stability.robust: eigenloci, generalized Nyquist, vehicle stability limits."""

import control as ct
import numpy as np
import pytest
from error_bounds import (
    C_LAPACK,
    EPS,
    assert_within,
    eig_residual_bound,
    eig_transfer_bound,
    eigenvalues_and_bounds,
    transfer_bound,
)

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
from masst.sweep import EIG_COND_MAX

F = np.geomspace(0.01, 20.0, 300)


def _resp_bound(sys, f):
    """Bound on a swept response of ``sys`` at ``f`` Hz: the sweep uses eigenvectors only
    when their condition is at most EIG_COND_MAX (then the larger of the pole-residue and
    solve bounds), a Schur/Hessenberg solve otherwise (the solve bound)."""
    s = 2j * np.pi * np.atleast_1d(f)
    solve = transfer_bound(sys.A, sys.B, sys.C, s, sys.D)
    if np.linalg.cond(np.linalg.eig(sys.A)[1]) > EIG_COND_MAX:
        return solve
    return np.maximum(solve, eig_transfer_bound(sys.A, sys.B, sys.C, s, sys.D))


def _locus_bounds(resp, d_resp):
    """Bounds on the eigenvalues of each (n, n) response ``resp[:, :, k]`` known to
    ``d_resp[k]`` (2-norm): ``kappa_i (d_resp + c n eps |H|)`` (Wilkinson), shape (n, nf)."""
    out = []
    for k in range(resp.shape[2]):
        H = resp[:, :, k]
        lam, V = np.linalg.eig(H)
        W = np.linalg.inv(V)
        kappa = np.linalg.norm(W, axis=1) * np.linalg.norm(V, axis=0)
        out.append(kappa * (d_resp[k] + C_LAPACK * H.shape[0] * EPS * np.linalg.norm(H, 2)))
    return np.array(out).T


def _interp_bound(f, y, i):
    """Error of linear interpolation of samples ``y`` on ``[f_i, f_i+1]``: ``h^2/8 |y''|``,
    with ``|y''|`` estimated by the largest neighbouring second difference, doubled."""
    j = np.clip([i - 1, i, i + 1], 1, f.size - 2)
    d2 = [abs((y[m + 1] - y[m]) / (f[m + 1] - f[m]) - (y[m] - y[m - 1]) / (f[m] - f[m - 1]))
          * 2 / (f[m + 1] - f[m - 1]) for m in j]
    return (f[i + 1] - f[i]) ** 2 / 8 * 2 * max(d2)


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
    # both are solves of one system: the sum of their bounds
    d = _resp_bound(L, F) + transfer_bound(L.A, L.B, L.C, 2j * np.pi * F, L.D)
    assert_within(loci.values[0], ref, d, "eigenlocus")
    assert_within(loci.left[0, 0] * loci.right[0, 0], 1.0, 4 * EPS, "normalization")   # 1x1
    assert_within(loci.distance[0], np.abs(ref + 1.0), d + 2 * EPS * np.abs(ref + 1), "distance")
    assert_within(loci.direction_deg[0], np.angle(-(ref + 1.0), deg=True),
                  np.degrees(d / np.abs(ref + 1.0)) + 4 * EPS * 180, "direction")


def test_eigenloci_from_a_frequency_response_object():
    from masst.sweep import frequency_response

    H = rotated(diag_loop(4.0), np.array([[1.0, 0.5], [-0.3, 2.0]]))
    fr = frequency_response(H, F)
    a = eigenloci(fr)
    b = eigenloci(H, F)
    # two sweeps of H, each within its response bound; their eigenvalues within kappa x that
    resp = np.stack([H.evaluate(2j * np.pi * f) for f in F], axis=2)
    assert_within(a.values, b.values, 2 * _locus_bounds(resp, _resp_bound(H, F)), "eigenloci")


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
    ref, bound = eigenvalues_and_bounds(ct.feedback(ct.ss(H.A, H.B, H.C, H.D), np.eye(2)).A)
    assert int(np.sum(ref.real > 0)) == z_expected
    order = np.lexsort((ref.imag, ref.real))   # each side within the Wilkinson bound
    assert_within(np.sort_complex(res.closed_loop_poles), ref[order], 2 * bound[order],
                  "closed-loop poles")
    # the per-locus contributions (fractional: phase sums of each locus, rounding ~ eps per
    # grid point) add up to the total
    n_f = 4 * F.size
    assert_within(res.locus_encirclements.sum(), res.encirclements, n_f * 8 * EPS,
                  "locus encirclements")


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
    d_resp = _resp_bound(H, F[::30]) + transfer_bound(H.A, H.B, H.C, 2j * np.pi * F[::30], H.D)
    for k in range(loci.freq_hz.size):
        vl, vr, lam = loci.left[:, :, k], loci.right[:, :, k], loci.values[:, k]
        Hk = resp[:, :, k]
        # v_L^T v_R = I: rounding of the normalization, c n eps |v_L| |v_R|
        norms = np.linalg.norm(vl, axis=0)[:, None] * np.linalg.norm(vr, axis=0)[None, :]
        assert_within(vl.T @ vr, np.eye(2), C_LAPACK * 2 * EPS * norms, "v_L^T v_R")
        # left residual: the pair's backward error on its own response plus the two
        # responses' difference, times |v_L|
        res_bound = (eig_residual_bound(Hk) + d_resp[k]) * np.linalg.norm(vl, axis=0)[:, None]
        assert_within(vl.T @ Hk, lam[:, None] * vl.T, res_bound, "left eigen-residual")
    # first-order sensitivity: error of l(H + e dH) - l(H) - e dl is O(e^2)
    rng = np.random.default_rng(0)
    dH = rng.standard_normal((2, 2)) + 1j * rng.standard_normal((2, 2))
    dl = loci.sensitivity(dH)
    grad = loci.gradient()
    # the same 4-term sums in another order: 4 eps sum |g| |dH| (Higham's dot-product bound)
    assert_within(dl, np.einsum("ijkf,jk->if", grad, dH),
                  8 * EPS * np.einsum("ijkf,jk->if", np.abs(grad), np.abs(dH)), "sensitivity")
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
    first = int(np.argmin(np.abs(loci.values[:, 0] - fa[0])))
    resp = np.stack([H.evaluate(2j * np.pi * f) for f in F], axis=2)
    bound = _locus_bounds(resp, _resp_bound(H, F)).max(axis=0) + 4 * EPS * np.abs(fb)
    assert_within(loci.values[first], fa, bound, "locus a")
    assert_within(loci.values[1 - first], fb, bound, "locus b")


def test_stability_limit_of_heave_coning_and_mayo_overlay():
    plant = heave_coning_system()
    f = np.geomspace(0.5, 10.0, 400)
    (lim,) = stability_limits(plant, {"collective-heave": ("theta_0", "hub_az")}, f)
    G = np.array([plant.evaluate(2j * np.pi * x)[0, 0] for x in f])
    # the limit's response (a sweep of the channel) and G (a solve), relative to |G|
    # (block bounds of the whole plant cover the channel)
    rel = (_resp_bound(plant, f) + transfer_bound(plant.A, plant.B, plant.C, 2j * np.pi * f,
                                                  plant.D)) / np.abs(G)
    assert_within(lim.magnitude, 1 / np.abs(G), (rel + 4 * EPS) / np.abs(G), "limit magnitude")
    assert_within(lim.vehicle * lim.limit, -1.0, 4 * EPS, "G H_lim")   # G H_lim = -1: 1/x, x
    assert_within(np.exp(1j * np.deg2rad(lim.phase_deg)), np.exp(1j * (np.pi - np.angle(G))),
                  rel + 8 * EPS, "limit phase")
    assert lim.unit == "rad/(m/s^2)"
    # a physical BDFT (positive feedthrough, domain 8.1) at gear 0.9 compared in the
    # "feedthrough" convention; the same check in "feedback" convention with H_p = -G H
    pilot = masst.library.get("bdft/seed001/NP-01/run1")
    hp = 0.9 * np.array([pilot.evaluate(2j * np.pi * x)[0, 0] for x in f])
    ex = pilot_exceedance(lim, hp, convention="feedthrough")
    ex2 = pilot_exceedance(lim, -hp, convention="feedback")
    np.testing.assert_array_equal(ex.magnitude_ratio, ex2.magnitude_ratio)   # |G (-(-hp))|
    assert ex.bands_hz == ex2.bands_hz
    # reference: the phase crossings of the SISO loop L = -G (0.9 H) from margins; the
    # phase coincidences are where L is real negative, with |L| as the magnitude ratio
    m = margins(pilot_vehicle_loop(plant, pilot, 0.9).loop, freq_hz=f)
    pcs = [c for c in m.phase_crossings if c.freq_hz > 0]
    assert len(ex.phase_matches) == len(pcs) >= 1
    # the matches are linear interpolations on the 400-point grid: their error is the
    # interpolation error (h^2/8 |y''|) over the slope; margins' crossings are exact to ~1e-12
    lr = np.log(ex.magnitude_ratio)
    for pm_, c in zip(ex.phase_matches, pcs, strict=True):
        i = int(np.searchsorted(f, pm_.freq_hz)) - 1
        h = f[i + 1] - f[i]
        slope = abs(ex.phase_difference_deg[i + 1] - ex.phase_difference_deg[i]) / h
        d_f = _interp_bound(f, ex.phase_difference_deg, i) / slope
        assert_within(pm_.freq_hz, c.freq_hz, d_f + 1e-9 * c.freq_hz, "phase match")
        d_lr = _interp_bound(f, lr, i) + abs(lr[i + 1] - lr[i]) / h * d_f
        assert_within(pm_.magnitude_ratio, abs(c.value), abs(c.value) * 2 * d_lr + 1e-9,
                      "match ratio")
    # at gear 0.9 this run is unstable (critical 0.835): one match above the limit
    assert len(ex.unstable_matches) == 1 and ex.bands_hz


def test_pilot_exceedance_with_a_system_pilot():
    G = System.from_zpk([], [-1.0 + 10j, -1.0 - 10j], -150.0, inputs=["c"], outputs=["a"])
    (lim,) = stability_limits(G, {"ch": ("c", "a")}, F)
    pilot = System.gain(1.0, inputs=["a"], outputs=["c"])
    ex = pilot_exceedance(lim, pilot)
    # G H_p = -150/(s^2 + 2 s + 101): real negative (phase match) only at w = 0, |.| = 1.49
    assert ex.phase_matches == ()
    assert ex.bands_hz and ex.bands_hz[0][0] == F[0]    # a grid point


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
