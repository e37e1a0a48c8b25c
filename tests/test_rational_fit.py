"""Tests of masst.parts.rational_fit (Roger's form and vector fitting)."""

import types

import error_bounds as eb
import numpy as np
import pytest
import scipy.linalg

from masst import System
from masst.errors import DimensionError, NonFiniteError, ValidationError
from masst.parts.rational_fit import fit_error, fit_roger, fit_vector
from masst.parts.rotor import Blade, articulated_rotor, hub_load_system

F_HZ = np.geomspace(0.05, 50.0, 240)
S = 2j * np.pi * F_HZ


def known_system(seed=0):
    """3 outputs x 2 inputs, 8 poles: two real, three lightly damped pairs (0.3-15 Hz)."""
    poles = [-3.0, -40.0, complex(-0.5, 2 * np.pi * 2), complex(-2.0, 2 * np.pi * 7),
             complex(-1.0, 2 * np.pi * 15)]
    blocks = []
    for a in poles:
        a = complex(a)
        blocks.append([[a.real]] if a.imag == 0 else [[a.real, a.imag], [-a.imag, a.real]])
    rng = np.random.default_rng(seed)
    A = scipy.linalg.block_diag(*blocks)
    sys = System(A, rng.normal(size=(8, 2)), rng.normal(size=(3, 8)), rng.normal(size=(3, 2)),
                 inputs=["u0", "u1"], outputs=["y0", "y1", "y2"])
    true = np.concatenate([[p] if np.imag(p) == 0 else [p, np.conj(p)] for p in poles])
    return sys, true.astype(complex)


def sample(sys, s=S):
    # reference evaluation: dense complex solve per frequency (System.evaluate)
    return np.stack([sys.evaluate(si) for si in s], axis=2)


def pole_residue_bound(fit, s):
    """Rounding of ``RationalFit.evaluate``: ``D + s E + s^2 F + sum R_n / (s - a_n)``, each
    term in a few roundings and n_p + 2 additions: ``gamma(n_p + 5)`` times the sum of the
    terms' magnitudes, per entry, (n_out, n_in, ns)."""
    s = np.atleast_1d(s)
    mag = (np.abs(fit.D)[:, :, None] + np.abs(s) * np.abs(fit.E)[:, :, None]
           + np.abs(s) ** 2 * np.abs(fit.F)[:, :, None])
    for a, R in zip(fit.poles, fit.residues, strict=True):
        mag = mag + np.abs(R)[:, :, None] / np.abs(s - a)
    return eb.gamma(len(fit.poles) + 5) * mag


def realization_bound(fit, ss, s):
    """A realization's solve bound (per frequency, the whole block) plus the pole-residue
    sum's rounding: how far ``ss.evaluate`` and ``fit.evaluate`` may differ, per entry."""
    return eb.evaluate_bound(ss, np.atleast_1d(s)) + pole_residue_bound(fit, s)


def test_vector_fit_reproduces_a_known_rational_matrix():
    sys, true = known_system()
    H = sample(sys)
    fit = fit_vector(F_HZ, H, n_poles=8, inputs=sys.inputs, outputs=sys.outputs)
    # the right number of poles, at the true locations
    assert len(fit.poles) == 8
    gap = np.abs(fit.poles[:, None] - true[None, :]).min(axis=1)
    # empirical: the iteration's converged accuracy (pole relocation on exact data), not a
    # rounding bound; the library's stated target is 1e-6 relative on the samples
    assert gap.max() < 1e-8 * np.abs(true).max()
    # samples reproduced far below the required 1e-6 relative
    assert fit.report.max_relative_error < 1e-10
    assert fit.report.relative_error.max() < 1e-10
    assert np.all(fit.poles.real < 0) and fit.iterations <= 20


def test_realization_frf_equals_the_fitted_function():
    sys, _ = known_system(1)
    fit = fit_vector(F_HZ, sample(sys), n_poles=8)
    ss = fit.to_system(name="aero")
    assert ss.n_states == fit.n_lag_states == 16 and ss.is_stable()
    # the realization, evaluated by a dense solve, equals the fit's pole-residue sum
    got = sample(ss, S[::7])
    want = fit.evaluate(S[::7])
    # the realization is exact (real blocks, 2 Re R, -2 Im R): the two evaluations differ by
    # the solve's bound and the pole-residue sum's rounding
    eb.assert_within(got, want, realization_bound(fit, ss, S[::7]), "realization")
    # and a scalar s gives the (n_out, n_in) matrix of the array evaluation
    assert np.array_equal(fit.evaluate(S[0]), want[:, :, 0])


def test_noisy_samples_give_a_stable_fit_and_an_honest_report():
    sys, _ = known_system(2)
    H = sample(sys)
    rng = np.random.default_rng(7)
    noise = 0.01 * (rng.normal(size=H.shape) + 1j * rng.normal(size=H.shape)) / np.sqrt(2)
    Hn = H * (1 + noise)
    for n_poles in (4, 8, 12):
        fit = fit_vector(F_HZ, Hn, n_poles=n_poles)
        assert np.all(fit.poles.real < 0)
        # the report equals the error computed here from the realized system
        ss = fit.to_system()
        realized = sample(ss, S)
        err = np.sqrt(np.mean(np.abs(realized - Hn) ** 2, axis=2))
        ref = np.sqrt(np.mean(np.abs(Hn) ** 2, axis=2))
        # the report evaluates the pole-residue sum, this the realization: the rms errors
        # differ by at most the rms of their difference (triangle inequality), plus the
        # means' and roots' rounding
        d = np.sqrt(np.mean(realization_bound(fit, ss, S) ** 2, axis=2))
        eb.assert_within(fit.report.relative_error, err / ref,
                         d / ref + (eb.sum_bound(S.size) + eb.gamma(8)) * err / ref, "report")
        if n_poles >= 8:
            # with enough poles the error is the 1 % noise, not the model
            assert 0.005 < fit.report.relative_error.max() < 0.02
    under = fit_vector(F_HZ, Hn, n_poles=4)
    assert under.report.relative_error.max() > 0.05  # too few poles shows up in the report


def test_unstable_initial_poles_are_flipped():
    sys, true = known_system(3)
    start = -np.array(true)  # every starting pole in the right half plane
    fit = fit_vector(F_HZ, sample(sys), n_poles=8, initial_poles=start)
    # empirical: the iteration's converged accuracy from flipped starts, not a rounding bound
    assert np.all(fit.poles.real < 0) and fit.report.max_relative_error < 1e-8


def roger_samples(rng, s=S):
    A = [rng.normal(size=(2, 3)) * scale for scale in (1.0, 0.01, 1e-4, 1.0, 1.0)]
    H = (A[0][:, :, None] + A[1][:, :, None] * s + A[2][:, :, None] * s ** 2
         + A[3][:, :, None] * s / (s + 5.0) + A[4][:, :, None] * s / (s + 60.0))
    return A, H


def test_roger_with_given_lags_is_exact():
    A, H = roger_samples(np.random.default_rng(4))
    fit = fit_roger(F_HZ, H, [60.0, 5.0])
    A0, A1, A2, A_lag, b = fit.roger_coefficients()
    assert np.array_equal(b, [5.0, 60.0])          # the given roots, sorted
    # reference: the matrices the samples were made from. A column-scaled least-squares fit
    # (lstsq, backward stable) of samples that err by the few roundings of their sum: per
    # entry |dx| <= c m n eps kappa(A_s) |x_s| + |A_s^+| |dY| (zero residual; Higham 2002,
    # Thm 20.1), then unscaled; A_lag = -R / b and A0 = D - sum A_lag add a few roundings of
    # the terms they cancel
    basis = np.column_stack([S ** 0, S, S ** 2, S / (S + 5.0), S / (S + 60.0)])
    Ab = np.vstack([basis.real, basis.imag])
    scale = np.linalg.norm(Ab, axis=0)
    As = Ab / scale
    kappa = np.linalg.cond(As)
    pinv = np.linalg.norm(np.linalg.pinv(As), 2)
    want_all = np.stack(A)                                     # (5, 2, 3)
    mag = np.abs(basis) @ np.abs(want_all).reshape(5, -1)      # |terms| per sample
    dY = eb.gamma(8) * np.sqrt(2 * np.sum(mag ** 2, axis=0))   # per (output, input) pair
    x_s = np.linalg.norm(scale[:, None] * want_all.reshape(5, -1), axis=0)
    dx = (eb.C_LAPACK * Ab.size * eb.EPS * kappa * x_s + pinv * dY).reshape(2, 3)
    lag_sum = np.abs(A[3]) + np.abs(A[4])
    for k, (got, want) in enumerate(((A0, A[0]), (A1, A[1]), (A2, A[2]),
                                     (A_lag[0], A[3]), (A_lag[1], A[4]))):
        extra = eb.gamma(4) * (np.abs(want) + (lag_sum if k == 0 else 0.0))
        d = dx / scale[k] + (dx / scale[3] + dx / scale[4] if k == 0 else 0.0)
        eb.assert_within(got, want, d + extra, f"Roger coefficient {k}")
    # empirical: the residual of that exact fit is rounding (max 1e-12 of the largest sample)
    assert fit.report.max_relative_error < 1e-12


def test_roger_optimized_lags_recover_the_roots():
    _, H = roger_samples(np.random.default_rng(5))
    fit = fit_roger(F_HZ, H, 2)  # two lags, start log-spaced, then optimized
    # empirical: the lag optimizer's stopping tolerance, not a rounding bound
    assert np.allclose(np.sort(-fit.poles.real), [5.0, 60.0], rtol=1e-6)
    assert fit.report.max_relative_error < 1e-6 and fit.iterations > 0


def test_roger_realization_with_rate_and_acceleration_inputs():
    _, H = roger_samples(np.random.default_rng(6))
    fit = fit_roger(F_HZ, H, [5.0, 60.0], inputs=["hub.x:disp", "hub.y:disp", "hub.z:disp"])
    ss = fit.to_system()
    assert ss.inputs[3:6] == ("hub.x:vel", "hub.y:vel", "hub.z:vel")
    assert ss.inputs[6:] == ("hub.x:acc", "hub.y:acc", "hub.z:acc")
    # driving disp, vel = s disp and acc = s^2 disp gives the fitted function
    for s in S[::40]:
        G = ss.evaluate(s)
        total = G[:, :3] + s * G[:, 3:6] + s ** 2 * G[:, 6:]
        # the three input blocks each within the solve bound, carried by 1, |s|, |s|^2,
        # plus the pole-residue sum's rounding and the three-term sum's
        d = (float(eb.evaluate_bound(ss, s)[0]) * (1 + abs(s) + abs(s) ** 2)
             + pole_residue_bound(fit, s)[:, :, 0]
             + eb.gamma(4) * (np.abs(G[:, :3]) + abs(s) * np.abs(G[:, 3:6])
                              + abs(s) ** 2 * np.abs(G[:, 6:])))
        eb.assert_within(total, fit.evaluate(s), d, "disp, vel, acc inputs")
    assert ss.n_states == 2 * 3 and ss.is_stable()


def test_fit_of_rotor_hub_loads_per_control():
    # samples of the operator a comprehensive code gives: hub loads per control
    rotor = articulated_rotor(Blade.uniform(40.0, 6.0, 0.3, c_lag=2000.0), n_blades=4,
                              omega=30.0, lock=8.0, hub_dofs=["z", "rx", "ry"])
    loads = hub_load_system(rotor)
    block = loads.select(outputs=list(loads.outputs), inputs=["theta_0", "theta_1c",
                                                              "theta_1s"])
    f = np.geomspace(0.1, 30.0, 120)
    H = sample(block, 2j * np.pi * f)
    fr = types.SimpleNamespace(freq_hz=f, response=H, inputs=block.inputs,
                               outputs=block.outputs, input_units=block.input_units,
                               output_units=block.output_units)
    fit = fit_vector(None, fr, n_poles=block.n_states)
    assert fit.report.max_relative_error < 1e-6     # the fit's stated accuracy target
    assert fit.outputs == block.outputs and fit.input_units == ("rad",) * 3


def test_fit_error_report():
    H = np.ones((2, 2, 5), dtype=complex)
    H[1, 1] = 0.0  # an identically zero entry is measured against the largest entry
    rep = fit_error(H + 0.1, H)
    # |(1.1 - 1)| rounds 0.1 (the sum 1 + 0.1 and the difference: 2 eps), rms of equal terms
    # and the quotient a few more
    eb.assert_within(rep.relative_error, 0.1, eb.gamma(16) * 0.1 + 2 * eb.EPS, "fit_error")
    eb.assert_within(rep.max_relative_error, 0.1, eb.gamma(4) * 0.1 + 2 * eb.EPS, "max")
    assert "worst entry" in rep.summary()


def test_errors():
    sys, _ = known_system()
    H = sample(sys)
    with pytest.raises(DimensionError, match=r"shape \(n_out, n_in, nf\)"):
        fit_vector(F_HZ, np.ones((2, 2)), 2)
    with pytest.raises(DimensionError, match="240 frequencies for 10 samples"):
        fit_vector(F_HZ, H[:, :, :10], 2)
    with pytest.raises(NonFiniteError, match="NaN or inf"):
        fit_vector(F_HZ, np.where(np.arange(240) == 3, np.nan, 1.0), 2)
    with pytest.raises(ValidationError, match="distinct"):
        fit_vector(np.ones(240), H, 2)
    with pytest.raises(ValidationError, match="n_poles must be an integer >= 1"):
        fit_vector(F_HZ, H, 0)
    with pytest.raises(ValidationError, match="asymptote must be one of"):
        fit_vector(F_HZ, H, 2, asymptote="cubic")
    with pytest.raises(ValidationError, match="cannot determine 40 poles"):
        fit_vector(F_HZ[:10], H[:, :, :10], 40)
    with pytest.raises(DimensionError, match="3 initial poles for n_poles=2"):
        fit_vector(F_HZ, H, 2, initial_poles=[-1, -2, -3])
    with pytest.raises(DimensionError, match="1 names for 2 inputs"):
        fit_vector(F_HZ, H, 2, inputs=["a"])
    with pytest.raises(ValidationError, match="lag roots must be positive"):
        fit_roger(F_HZ, H, [-1.0])
    with pytest.raises(ValidationError, match="lag roots must be distinct"):
        fit_roger(F_HZ, H, [2.0, 2.0])
    with pytest.raises(ValidationError, match="lag_bounds must satisfy"):
        fit_roger(F_HZ, H, [2.0], optimize=True, lag_bounds=(5.0, 1.0))
    fit = fit_vector(F_HZ, H, 8)
    with pytest.raises(ValidationError, match="Roger's form needs real lag roots"):
        fit.roger_coefficients()
    r = fit_roger(F_HZ, H, [5.0])
    with pytest.raises(DimensionError, match="1 derivative input names given, expected 2"):
        r.to_system(rate_inputs=["a"])
