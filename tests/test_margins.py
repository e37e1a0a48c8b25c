"""Tests of masst.stability.margins (gain/phase/delay margins from the state space)."""

import warnings

import control as ct
import numpy as np
import pytest
from error_bounds import (
    EPS,
    assert_within,
    eigenvalues_and_bounds,
    margin_crossing_bounds,
    polynomial_eval_bound,
    polynomial_root_bound,
    transfer_bound,
)

from masst import System
from masst.errors import AlgebraicLoopError, DimensionError, ValidationError
from masst.stability import closed_loop_poles, damping_ratio, margins


def siso(A, B, C, D, name="L"):
    return System(A, B, C, D, inputs=["e"], outputs=["y"], name=name)


def from_ct(sys, name="L"):
    ss = ct.ss(sys)
    return siso(ss.A, ss.B, ss.C, ss.D, name)


@pytest.fixture
def loop3():
    """4 / (s + 1)^3: phase crossing at sqrt(3) rad/s with |L| = 1/2."""
    return System.from_zpk([], [-1.0] * 3, 4.0, inputs=["e"], outputs=["y"], name="loop3")


def modal_loop(n_modes=42, seed=7):
    """84-state lightly damped modal loop (0.5-60 Hz, 0.5-2 % damping), random basis.

    Returns the System and the exact modal-sum evaluator (the brute-force reference).
    """
    rng = np.random.default_rng(seed)
    w = 2 * np.pi * np.geomspace(0.5, 60.0, n_modes)
    z = rng.uniform(0.005, 0.02, n_modes)
    r = 0.3 * rng.standard_normal(n_modes) * rng.standard_normal(n_modes) * w**2
    A = np.zeros((2 * n_modes, 2 * n_modes))
    B = np.zeros((2 * n_modes, 1))
    C = np.zeros((1, 2 * n_modes))
    for i in range(n_modes):
        A[2 * i:2 * i + 2, 2 * i:2 * i + 2] = [[0, 1], [-w[i] ** 2, -2 * z[i] * w[i]]]
        B[2 * i + 1, 0] = 1.0
        C[0, 2 * i] = r[i]
    Q, _ = np.linalg.qr(rng.standard_normal((2 * n_modes, 2 * n_modes)))

    def exact(om):
        s = 1j * om
        out = np.zeros(om.shape, dtype=complex)
        for i in range(n_modes):   # accumulate mode by mode (memory)
            out += r[i] / (s * s + 2 * z[i] * w[i] * s + w[i] ** 2)
        return out

    return siso(Q.T @ A @ Q, Q.T @ B, C @ Q, [[0.0]], "modal84"), exact


# -- agreement with python-control on small, well-conditioned loops --------------------------
SMALL_LOOPS = {
    "third_order": ct.zpk([], [-1, -1, -1], 4.0),
    "lead_lag": ct.tf([2.0, 2.0], [1.0, 0.6, 9.0, 0.0]) * ct.tf([1], [0.05, 1]),
    "resonant": ct.tf([30.0], [1.0, 0.4, 25.0]) * ct.tf([1], [1.0, 2.0]),
    "unstable_open_loop": ct.tf([6.0, 6.0], [1.0, 3.0, -4.0]),
    "rss4": ct.ss([[-1.0, 2.0, 0, 0], [-2.0, -1.0, 0, 0], [0, 0, -0.3, 5.0], [0, 0, -5.0, -0.3]],
                  [[1.0], [0.5], [1.0], [0.2]], [[1.0, -0.4, 2.0, 1.0]], [[0.0]]),
}


def _python_control_crossing_bounds(sys, omega, kind):
    """Error bounds of python-control's crossing ``omega`` (roots of a polynomial in w).

    python-control substitutes s = jw in num/den and takes ``np.roots`` of
    ``Im(num) Re(den) - Re(num) Im(den)`` (phase) or ``|num|^2 - |den|^2`` (gain); the
    returned value is the tf evaluated by Horner's rule at that root. Returns the bounds on
    the root and on ``|L|`` there.
    """
    tf = ct.tf(sys)      # a state space is converted first, as stability_margins does
    num, den = tf.num[0][0], tf.den[0][0]
    num_iw = 1j ** np.arange(num.size - 1, -1, -1) * num
    den_iw = 1j ** np.arange(den.size - 1, -1, -1) * den
    a, b = np.abs(num_iw), np.abs(den_iw)
    if kind == "phase":
        poly = np.polysub(np.polymul(num_iw.imag, den_iw.real), np.polymul(num_iw.real, den_iw.imag))
        scale = np.polyadd(np.polymul(a, b), np.polymul(a, b))
    else:
        poly = np.polysub(np.real(np.polymul(num_iw, num_iw.conj())),
                          np.real(np.polymul(den_iw, den_iw.conj())))
        scale = np.polyadd(np.polymul(a, a), np.polymul(b, b))
    d_omega = polynomial_root_bound(poly, omega, scale)
    s = 1j * omega
    value = abs(np.polyval(num, s) / np.polyval(den, s))
    d_value = (polynomial_eval_bound(num, s) + value * polynomial_eval_bound(den, s)) \
        / abs(np.polyval(den, s))
    return d_omega, d_value


def _our_crossing_bounds(loop, omega, kind):
    """Our crossing's bounds (``d_omega, d_value, rate``): see margin_crossing_bounds."""
    return margin_crossing_bounds(loop.A, loop.B, loop.C, omega, kind, loop.D)


@pytest.mark.parametrize("key", list(SMALL_LOOPS))
def test_margins_equal_python_control(key):
    sys = SMALL_LOOPS[key]
    loop = from_ct(sys)
    m = margins(loop)
    # reference: python-control's polynomial method; each comparison's tolerance is the
    # sum of both methods' error bounds at that crossing (see the two helpers above)
    gms, pms, _, w180, wc, _ = ct.stability_margins(sys, returnall=True)
    order = np.argsort(w180)
    w180, gms = w180[order], gms[order]
    order = np.argsort(wc)
    wc, pms = wc[order], pms[order]
    ours_pc = sorted(m.phase_crossings, key=lambda c: c.omega)
    ours_gc = sorted(m.gain_crossings, key=lambda c: c.omega)
    assert len(ours_pc) == w180.size and len(ours_gc) == wc.size
    for kind, ours, w_ref, ref in (("phase", ours_pc, w180, gms), ("gain", ours_gc, wc, pms)):
        for c, w, r in zip(ours, w_ref, ref, strict=True):
            d_ours, dl_ours, rate = _our_crossing_bounds(loop, c.omega, kind)
            d_ref, dl_ref = _python_control_crossing_bounds(sys, w, kind)
            d_omega = d_ours + d_ref
            assert_within(c.omega, w, d_omega, f"{kind} crossing frequency")
            # |L| and arg L move with the frequency error at their rates
            rel = (dl_ours + dl_ref) / abs(c.value) + d_omega * abs(rate)
            if kind == "phase":
                assert_within(c.gain_margin, r, r * rel, "gain margin")
            else:
                assert_within(c.phase_margin_deg, r, np.degrees(rel), "phase margin")
    # the critical crossings are the same ones (checked within their bounds above)
    gm, pm, _, wpc, wgc, _ = ct.stability_margins(sys)
    if np.isfinite(gm):
        assert w180[[c.gain_margin for c in ours_pc].index(m.gain_margin)] == wpc
    else:
        assert m.gain_margin == np.inf and np.isnan(m.phase_crossover_hz)
    if np.isfinite(pm):
        assert wc[[c.phase_margin_deg for c in ours_gc].index(m.phase_margin_deg)] == wgc
    # closed-loop poles: python-control's feedback (independent assembly, orthogonally
    # similar to our minimal part for these minimal loops: same eigenvalue conditions);
    # each side within its Wilkinson bound
    A_cl = ct.feedback(ct.ss(sys), 1).A
    ref, bound = eigenvalues_and_bounds(A_cl)
    order = np.lexsort((ref.imag, ref.real))
    assert_within(np.sort_complex(m.closed_loop_poles), ref[order], 2 * bound[order],
                  "closed-loop poles")
    assert m.stable == bool(np.all(ref.real < 0))


def test_third_order_closed_form(loop3):
    m = margins(loop3)
    # closed form: |L(j sqrt 3)| = 4 / 8, so GM = 2; |L| = 1 at w = sqrt(4^(2/3) - 1);
    # tolerances: our crossing bounds (brentq tolerance + evaluation error over the slope)
    # plus a few eps for rounding the closed forms
    wpc, wgc = np.sqrt(3.0), np.sqrt(4 ** (2 / 3) - 1)
    d_pc, dl_pc, rate_pc = _our_crossing_bounds(loop3, wpc, "phase")
    d_gc, dl_gc, rate_gc = _our_crossing_bounds(loop3, wgc, "gain")
    rel_gm = dl_pc / 0.5 + d_pc * abs(rate_pc)       # relative error of |L| at the crossing
    assert_within(m.gain_margin, 2.0, 2.0 * rel_gm, "gain margin")
    assert_within(m.gain_margin_db, 20 * np.log10(2.0), 20 / np.log(10) * rel_gm + 4 * EPS,
                  "gain margin (dB)")
    assert_within(m.phase_crossover_hz * 2 * np.pi, wpc, d_pc + 4 * EPS * wpc, "phase crossover")
    assert_within(m.gain_crossover_hz * 2 * np.pi, wgc, d_gc + 4 * EPS * wgc, "gain crossover")
    pm = 180 - 3 * np.degrees(np.arctan(wgc))
    assert_within(m.phase_margin_deg, pm, np.degrees(dl_gc + d_gc * abs(rate_gc)) + 4 * EPS * pm,
                  "phase margin")
    # (s + 1)^3 + 4: roots -1 - 4^(1/3) and -1 + 4^(1/3) e^(+-j pi/3), within the Wilkinson
    # bound of the closed-loop matrix
    ref = -1 + 4 ** (1 / 3) * np.exp(1j * np.pi * np.array([1, 1 / 3, -1 / 3]))
    _, bound = eigenvalues_and_bounds(loop3.A - loop3.B @ loop3.C)
    assert_within(np.sort_complex(m.closed_loop_poles), np.sort_complex(ref),
                  bound.max() + 4 * EPS * np.abs(ref), "closed-loop poles")
    np.testing.assert_allclose(m.closed_loop_damping, damping_ratio(m.closed_loop_poles))
    assert m.stable and m.encirclements == 0 and m.open_loop_rhp_poles == 0
    assert [c.kind for c in m.crossings] == ["gain", "phase"]
    assert m.crossings[0].direction == -1 and m.crossings[1].direction == 1


def test_delay_margin_closed_form():
    # L = a/(s + 1): |L| = 1 at w = sqrt(a^2 - 1), PM = 180 - atan(w), delay margin PM/w
    a = 5.0
    L = siso([[-1.0]], [[1.0]], [[a]], [[0.0]])
    m = margins(L)
    w = np.sqrt(a**2 - 1)
    pm = np.pi - np.arctan(w)
    dm = pm / w
    # the delay margin PM / w errs by the phase error over w plus dm times w's relative error
    d_w, dl, rate = _our_crossing_bounds(L, w, "gain")
    d_pm = dl / a + d_w * abs(rate.imag)
    d_dm = d_pm / w + dm * d_w / w + 4 * EPS * dm
    assert_within(m.delay_margin_s, dm, d_dm, "delay margin")
    # invariant: with that delay the curve passes through -1 at the crossover (to the
    # value's error plus the phase error of w dm)
    c = m.gain_crossings[0]
    assert_within(c.value * np.exp(-1j * c.omega * m.delay_margin_s), -1.0,
                  dl + d_w * abs(rate) + w * d_dm + dm * d_w, "L e^(-jw dm)")
    assert np.isnan(c.gain_margin) and np.isnan(c.gain_margin_db)   # not a phase crossing
    assert m.phase_crossings == () and m.gain_margin == np.inf and np.isnan(m.phase_crossover_hz)


def test_dc_phase_crossing_and_encirclement():
    # L = -2/(s + 1) starts at -2: a phase crossing at 0 Hz; 1 + L = (s - 1)/(s + 1)
    L = siso([[-1.0]], [[1.0]], [[-2.0]], [[0.0]])
    m = margins(L)
    dc = [c for c in m.phase_crossings if c.freq_hz == 0.0]
    # L(0) = -2 / 1 and the 1x1 closed loop -1 + 2 = 1 are exact in floating point
    assert len(dc) == 1 and dc[0].gain_margin == 0.5
    assert not m.stable
    assert m.open_loop_rhp_poles - m.encirclements == 1   # Z = P - N: one pole at s = +1
    np.testing.assert_array_equal(m.closed_loop_poles, [1.0])


@pytest.mark.parametrize("gain", [0.5, 3.0, 10.0, 30.0])
def test_encirclements_match_eigenvalues(gain):
    # L = k (s + 2) / ((s - 1)(s + 5)(s + 0.5)): open-loop unstable, conditionally stabilized;
    # the Nyquist count Z = P - N must equal the right-half-plane closed-loop poles
    sys = ct.zpk([-2.0], [1.0, -5.0, -0.5], gain)
    m = margins(from_ct(sys))
    ref = np.linalg.eigvals(ct.feedback(ct.ss(sys), 1).A)
    assert m.open_loop_rhp_poles == 1
    assert m.open_loop_rhp_poles - m.encirclements == int(np.sum(ref.real > 0))


def test_lightly_damped_84_states_against_brute_force():
    L, exact = modal_loop()
    assert L.n_states == 84
    m = margins(L)
    # brute force: the exact modal sum on a uniform grid of 500 000 points (>= 8 points
    # per half-power bandwidth of the most lightly damped mode)
    om = np.linspace(1e-4, 2 * np.pi * 150, 500_000)
    v = exact(om)
    logm = np.log(np.abs(v))

    def interp(idx, y):
        return om[idx] - y[idx] * (om[idx + 1] - om[idx]) / (y[idx + 1] - y[idx])

    gi = np.nonzero(np.diff(np.sign(logm)))[0]
    pi_ = np.nonzero(np.diff(np.sign(v.imag)))[0]
    pi_ = pi_[v.real[pi_] < 0]
    ref_gc, ref_pc = interp(gi, logm), interp(pi_, v.imag)
    ours_gc = np.array([c.omega for c in m.gain_crossings])
    ours_pc = np.array([c.omega for c in m.phase_crossings if c.freq_hz > 0])
    assert ours_gc.size == ref_gc.size >= 20
    assert ours_pc.size == ref_pc.size >= 8
    step = om[1] - om[0]
    np.testing.assert_allclose(ours_gc, ref_gc, atol=2 * step)
    np.testing.assert_allclose(ours_pc, ref_pc, atol=2 * step)
    # margins at our crossings, against the exact modal sum there
    # margins at our crossings, against the exact modal sum there: our value's solve bound
    # plus the modal sum's rounding (42 terms of relative error <= 8 eps each)
    om_c = np.array([c.omega for c in m.crossings if c.freq_hz > 0])
    bound = transfer_bound(L.A, L.B, L.C, 1j * om_c) + 8 * 42 * EPS * np.abs(exact(om_c))
    assert_within([c.value for c in m.crossings if c.freq_hz > 0], exact(om_c), bound,
                  "L at the crossings")
    # closed-loop stability from the eigenvalues agrees with the Nyquist count
    assert m.open_loop_rhp_poles - m.encirclements == int(np.sum(m.closed_loop_poles.real > 0))
    # python-control's polynomial margins do not survive this loop: they fail or are wrong
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            gms, pms, _, w180, wc, _ = ct.stability_margins(L.to_control(), returnall=True)
        except (np.linalg.LinAlgError, ValueError, FloatingPointError):
            failed = True
        else:
            failed = (len(wc) != ref_gc.size or len(w180[w180 > 0]) != ref_pc.size
                      or not np.allclose(np.sort(wc), ref_gc, rtol=1e-3))
    assert failed


def test_fixed_modes_are_reported_and_tolerated():
    # an uncontrollable integrator (rigid-body drift) beside 1/(s + 1)
    L = siso([[0.0, 0.0], [0.0, -1.0]], [[0.0], [1.0]], [[1.0, 3.0]], [[0.0]])
    m = margins(L)
    # fixed modes: eigenvalues of the uncontrollable part, within A's Wilkinson bound
    _, bound = eigenvalues_and_bounds(L.A)
    assert_within(m.fixed_modes, [0.0], bound.max(), "fixed mode")
    assert m.stable            # neutral drift does not count as instability
    assert 0.0 in m.closed_loop_poles
    assert np.isnan(damping_ratio(np.array([0.0]))[0])
    # an unstable uncontrollable mode makes the closed loop unstable at every gain
    L2 = siso([[0.5, 0.0], [0.0, -1.0]], [[0.0], [1.0]], [[1.0, 3.0]], [[0.0]])
    m2 = margins(L2)
    _, bound = eigenvalues_and_bounds(L2.A)
    assert_within(m2.fixed_modes, [0.5], bound.max(), "fixed mode")
    assert not m2.stable


def test_freq_hz_limits_the_search(loop3):
    m = margins(loop3, freq_hz=np.linspace(0.01, 0.2, 50))   # phase crossing at 0.276 Hz
    assert len(m.phase_crossings) == 0 and m.gain_margin == np.inf
    assert len(m.gain_crossings) == 1
    assert m.freq_range_hz == pytest.approx((0.01, 0.2), rel=4 * EPS)   # Hz -> rad/s -> Hz


def test_static_loop_has_no_crossings():
    m = margins(System.gain(0.5, inputs=["e"], outputs=["y"]))
    assert m.crossings == () and m.gain_margin == np.inf and m.phase_margin_deg == np.inf
    assert m.stable and m.closed_loop_poles.size == 0


def test_closed_loop_poles_at_gain(loop3):
    # (s + 1)^3 + 4 k = 0 at k = 2: roots -1 + 2 e^{j pi (2i + 1) / 3}
    ref = -1 + 2 * np.exp(1j * np.pi * np.array([1, 1 / 3, -1 / 3]))
    _, bound = eigenvalues_and_bounds(loop3.A - 2.0 * loop3.B @ loop3.C)
    assert_within(np.sort_complex(closed_loop_poles(loop3, 2.0)), np.sort_complex(ref),
                  bound.max() + 4 * EPS * np.abs(ref), "closed-loop poles at k = 2")


def test_results_are_read_only(loop3):
    m = margins(loop3)
    with pytest.raises(ValueError, match="read-only"):
        m.closed_loop_poles[0] = 0.0
    with pytest.raises(AttributeError):
        m.gain_margin = 1.0


@pytest.mark.parametrize("bad, exc, match", [
    ("not a system", ValidationError, "must be a masst.System"),
    (System.gain([[1.0, 2.0]], inputs=["a", "b"], outputs=["y"]), DimensionError, "must be SISO"),
])
def test_margins_rejects_bad_loops(bad, exc, match):
    with pytest.raises(exc, match=match):
        margins(bad)


@pytest.mark.parametrize("freq, match", [
    ([1.0], "at least 2"),
    ([-1.0, 2.0], "non-negative"),
    ([0.0, 0.0], "at least 2 positive"),
    ([[1.0, 2.0]], "1-D"),
])
def test_margins_rejects_bad_frequencies(loop3, freq, match):
    with pytest.raises(ValidationError, match=match):
        margins(loop3, freq_hz=freq)


def test_ill_posed_loop_raises():
    with pytest.raises(AlgebraicLoopError, match="ill-posed"):
        margins(siso([[-1.0]], [[1.0]], [[1.0]], [[-1.0]]))


# -- property: the Nyquist count from the crossings agrees with the eigenvalues ----------------
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 6), gain=st.floats(0.1, 30.0))
def test_nyquist_count_matches_eigenvalues(seed, n, gain):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) - 0.3 * np.eye(n)     # some loops open-loop unstable
    L = siso(A, rng.standard_normal((n, 1)), gain * rng.standard_normal((1, n)), [[0.0]])
    m = margins(L)
    # reference: eigenvalues of A - B C (python-control's feedback would give the same)
    ref = np.linalg.eigvals(A - L.B @ L.C)
    if m.encirclements is not None and np.min(np.abs(ref.real)) > 1e-6:
        assert m.open_loop_rhp_poles - m.encirclements == int(np.sum(ref.real > 0))
    assert m.stable == bool(np.all(ref.real < 0))


def test_undamped_loop():
    # L = 3 / (s^2 + 1) / (s + 1): a pole pair on the imaginary axis; the jump of the phase
    # through the pole is not a crossing. Closed loop (s^2 + 1)(s + 1) + 3 = s^3 + s^2 + s + 4:
    # Routh 1 * 1 < 4, unstable
    L = System.from_zpk([], [1j, -1j, -1.0], 3.0, inputs=["e"], outputs=["y"])
    m = margins(L)
    ref = np.roots([1, 1, 1, 4])
    assert not m.stable and np.any(ref.real > 0)
    assert m.encirclements is None          # poles on the axis: no count from the crossings
    for c in m.crossings:   # every reported crossing is a genuine one (closed form of L)
        v = 3 / ((1j * c.omega) ** 2 + 1) / (1j * c.omega + 1)
        d_w, dl, rate = _our_crossing_bounds(L, c.omega, c.kind)
        assert_within(c.value, v, dl + 8 * EPS * abs(v), "L at the crossing")
        # the crossing condition holds to the value's error plus the root's error x slope
        miss = abs(abs(v) - 1) if c.kind == "gain" else abs(v.imag) / abs(v)
        assert miss <= dl / abs(v) + d_w * abs(rate) + 8 * EPS


def test_phase_roots_leave_out_only_positive_real_axis_crossings():
    """The sign changes of Im L skipped as crossings of the positive real axis (both grid
    neighbours in the right half plane, phase step resolved) hold no phase crossing: root
    finding at every sign change, then keeping Re L < 0, gives the same phase roots."""
    from masst.stability.margins import _crosses_right_half, _Loop, _roots, _sin_phase, _unit_grid

    loop, _ = modal_loop()
    lp = _Loop(loop, 1e-9)
    ug = _unit_grid(lp, None)
    sin = _sin_phase(ug.values)
    changes = np.sign(sin[:-1]) * np.sign(sin[1:]) < 0
    skipped = changes & _crosses_right_half(ug.values)
    assert skipped.sum() >= 5 and (changes & ~skipped).sum() >= 5   # both kinds occur

    def fun(x):
        v = lp.at(x)
        return v.imag / abs(v)

    every = [(r, d) for r, d in _roots(fun, ug.omega, sin) if lp.at(r).real < 0]
    assert tuple(every) == ug.phase_roots
