"""Tests of masst.stability.gain_study: critical gains, gain studies, root loci."""

import numpy as np
import pytest
from error_bounds import (
    EPS,
    assert_within,
    critical_gain_bound,
    critical_gain_routes_bound,
    eigenvalues_and_bounds,
    gain_margin_bound,
)

import masst.library
from masst import System
from masst.errors import DimensionError, ValidationError
from masst.parts.rotor import heave_coning_system
from masst.stability import (
    collective_percent_to_rad,
    critical_gains,
    gain_study,
    margins,
    pilot_vehicle_loop,
    pole_groups,
    root_locus,
)
from masst.stability.gain_study import _critical_of, _match
from masst.stability.margins import _Loop


def zpk(z, p, k, name="L"):
    return System.from_zpk(z, p, k, inputs=["e"], outputs=["y"], name=name)


def rhp_roots(poly):
    """Right-half-plane roots of a low-order characteristic polynomial (numpy.roots)."""
    return int(np.sum(np.roots(poly).real > 0))


@pytest.fixture
def cube():
    """1/(s + 1)^3: (s + 1)^3 + k is Hurwitz for k < 8 (Routh)."""
    return zpk([], [-1.0] * 3, 1.0, "cube")


def _k_bound(loop, k, omega=None, route="crossing"):
    """Bound on a computed critical gain, its crossing pole and the pole's bound."""
    return critical_gain_routes_bound(loop.A, loop.B, loop.C, k, loop.D, omega, route)


def test_critical_gain_closed_form(cube):
    cg = critical_gains(cube, (0.01, 100.0))
    d_k, _, d_pole = _k_bound(cube, 8.0, np.sqrt(3.0))
    assert_within(cg.critical_gain, 8.0, d_k, "critical gain")      # Routh: k = 8
    (b,) = cg.boundaries
    assert b.becomes == "unstable" and cg.stable_at_low_end
    # (s+1)^3 + 8 at j sqrt 3
    assert_within(b.pole, 1j * np.sqrt(3.0), d_pole + 4 * EPS, "crossing pole")
    assert_within(b.freq_hz, np.sqrt(3.0) / (2 * np.pi), (d_pole + 4 * EPS) / (2 * np.pi),
                  "crossing frequency")


@pytest.mark.parametrize("key", ["cube", "resonant", "seed001"])
def test_critical_gain_imaginary_axis_and_sides(key, cube):
    if key == "cube":
        loop = cube
    elif key == "resonant":   # lightly damped plant (2 %) with a lag
        loop = zpk([-3.0], [-0.2 + 10j, -0.2 - 10j, -1.0, -20.0], 400.0, "resonant")
    else:
        pvs = pilot_vehicle_loop(heave_coning_system(), masst.library.get(
            "bdft/seed001/NP-01/run1"), 1.0)
        loop = pvs.loop
    cg = critical_gains(loop, (1e-3, 1e3))
    k = cg.critical_gain
    assert np.isfinite(k)
    # at the critical gain a closed-loop eigenvalue sits on the imaginary axis ...
    # (to its eigenvalue bound plus the axis distance the gain's own error allows)
    m = margins(loop)
    crit = next(c for c in m.phase_crossings if c.gain_margin == m.gain_margin)
    d_k, pole, d_pole = _k_bound(loop, k, crit.omega)
    moving = [p for p in _poles(loop, k) if not _is_fixed(m, p)]
    assert min(abs(p.real) for p in moving) <= d_pole
    # ... the loop is stable just below and unstable just above (the 1e-6 offsets are far
    # outside d_k: the check is meaningful)
    assert d_k < 1e-6 * k
    assert margins(_scaled(loop, k * (1 - 1e-6))).stable
    assert not margins(_scaled(loop, k * (1 + 1e-6))).stable
    # frequency-domain check: the gain margin at unit gain is the same number, within the
    # bounds of both routes
    assert_within(k, m.gain_margin, d_k + gain_margin_bound(loop.A, loop.B, loop.C, crit.omega,
                                                            loop.D), "critical gain vs GM")


def _scaled(loop, k):
    from masst.stability import scaled_loop
    return scaled_loop(loop, k)


def _poles(loop, k):
    from masst.stability import closed_loop_poles
    return closed_loop_poles(loop, k)


def _is_fixed(m, p):
    # closed_loop_poles appends the same fixed modes (same decomposition, same bits)
    return np.any(m.fixed_modes == p)


def test_conditionally_stable_loop_has_all_boundaries():
    # L = (s + 1)^2 / (s^3 (s/10 + 1)^2): unstable at low gain, stable in a window, unstable
    # at high gain; characteristic polynomial s^3 (s/10 + 1)^2 + k (s + 1)^2
    L = zpk([-1.0, -1.0], [0.0, 0.0, 0.0, -10.0, -10.0], 100.0, "cond")
    cg = critical_gains(L, (1e-2, 1e4))
    assert [b.becomes for b in cg.boundaries] == ["stable", "unstable"]
    assert not cg.stable_at_low_end and cg.critical_gain == pytest.approx(1e-2)
    den = np.polymul([1, 0, 0, 0], np.polymul([0.1, 1], [0.1, 1]))
    num = np.polymul([1, 1], [1, 1])
    for b in cg.boundaries:
        lo = np.polyadd(den, (1 - 1e-6) * b.gain * num)
        hi = np.polyadd(den, (1 + 1e-6) * b.gain * num)
        # reference: roots of the fifth-order characteristic polynomial (numpy.roots)
        if b.becomes == "stable":
            assert rhp_roots(lo) > 0 and rhp_roots(hi) == 0
        else:
            assert rhp_roots(lo) == 0 and rhp_roots(hi) > 0


def test_no_instability_in_range():
    cg = critical_gains(zpk([], [-1.0, -2.0], 1.0), (0.1, 100.0))   # second order: never
    assert cg.critical_gain == np.inf and cg.boundaries == ()


def test_gain_study_rows_and_linearity(cube):
    st = gain_study(cube, [1.0, 4.0, 16.0])
    rows = st.rows()
    assert [r["stable"] for r in rows] == [True, True, False]
    # invariant: gain margin in dB drops by 20 log10(k) as the loop gain grows
    # (the unit-gain margin's relative bound, in dB, plus rounding of the log)
    d_db = 20 / np.log(10) * gain_margin_bound(cube.A, cube.B, cube.C, np.sqrt(3.0)) / 8.0
    for r in rows:
        assert_within(r["gain_margin_db"], 20 * np.log10(8.0 / r["gain"]), d_db + 8 * EPS * 20,
                      "gain margin (dB)")
    assert st.closed_loop_poles.shape == (3, 3)
    assert_within(st.critical.critical_gain, 8.0, _k_bound(cube, 8.0, np.sqrt(3.0))[0],
                  "critical gain")


@pytest.mark.parametrize("gains, match", [([], "non-empty"), ([-1.0], "non-negative"),
                                          ([np.nan], "finite")])
def test_gain_study_rejects_bad_gains(cube, gains, match):
    with pytest.raises(ValidationError, match=match):
        gain_study(cube, gains)


@pytest.mark.parametrize("rng_, match", [((1.0, 1.0), "low < high"), ((-1.0, 2.0), "0 <= low"),
                                         ((0.0, np.inf), "0 <= low")])
def test_critical_gains_rejects_bad_range(cube, rng_, match):
    with pytest.raises(ValidationError, match=match):
        critical_gains(cube, rng_)


def test_root_locus_matches_eigenvalues_and_is_continuous(cube):
    rl = root_locus(cube, 20.0, include_gains=[8.0])
    assert rl.gains[0] == 0.0 and rl.gains[-1] == 20.0 and 8.0 in rl.gains
    # every step holds exactly the closed-loop eigenvalues (independent: (s+1)^3 + k roots)
    # Tolerance: both are exact for (s + 1)^3 + k + e with |e| <= c n eps (8 + k)(1 + |lam|)^3
    # (backward-stable eigenvalues / companion roots), and the roots -1 + (k + e)^(1/3)
    # move by at most min(|e|^(1/3), |e| / (3 k^(2/3))) (a triple root at k = 0)
    for j in range(0, rl.gains.size, max(1, rl.gains.size // 15)):
        k = rl.gains[j]
        ref = np.roots(np.polyadd([1, 3, 3, 1], [k]))
        e = 10 * 3 * EPS * (8 + k) * (2 + k ** (1 / 3)) ** 3
        shift = e ** (1 / 3) if k == 0 else min(e ** (1 / 3), e / (3 * k ** (2 / 3)))
        assert_within(np.sort_complex(rl.poles[:, j]), np.sort_complex(ref), 2 * shift,
                      f"locus at k = {k}")
    # continuity: no branch jumps between steps
    jumps = np.abs(np.diff(rl.poles, axis=1)) / (np.abs(rl.poles[:, :-1]) + 1e-3)
    assert jumps.max() < 0.12
    # at k = 8 two branches are on the imaginary axis at +-j sqrt(3), the third at -3
    _, bound = eigenvalues_and_bounds(cube.A - 8.0 * cube.B @ cube.C)
    assert_within(np.sort_complex(rl.at(8.0)),
                  np.sort_complex([-3.0, 1j * np.sqrt(3), -1j * np.sqrt(3)]),
                  bound.max() + 4 * EPS * 3, "locus at k = 8")


def test_root_locus_rejects_bad_gains(cube):
    with pytest.raises(ValidationError, match="gain_min < gain_max"):
        root_locus(cube, 0.0)
    with pytest.raises(DimensionError, match="SISO"):
        root_locus(System.gain([[1.0, 1.0]], inputs=["a", "b"], outputs=["y"]), 1.0)


def test_match_prefers_the_predicted_branch():
    prev = np.array([1.0 + 0j, 2.0 + 0j])
    new = np.array([2.01 + 0j, 1.01 + 0j])
    matched, ok, _ = _match(prev, prev, new)
    np.testing.assert_array_equal(matched, [1.01, 2.01])   # a permutation: exact
    assert ok


def test_pole_groups_by_participation():
    plant = System.from_zpk([], [-1.0 + 5j, -1.0 - 5j], 25.0, inputs=["theta_0"],
                            outputs=["az"], input_units="rad", output_units="m/s^2", name="P")
    pilot = System.from_zpk([], [-3.0 + 20j, -3.0 - 20j], 400.0, inputs=["a"], outputs=["d"],
                            input_units="m/s^2", output_units="rad", name="H")
    loop = pilot_vehicle_loop(plant, pilot, 0.5).loop
    w, groups = pole_groups(loop)
    _, bound = eigenvalues_and_bounds(loop.A)   # open-loop poles -1 +- 5j, -3 +- 20j
    for lam, g in zip(w, groups, strict=True):
        assert g == ("pilot" if abs(abs(lam.imag) - 20.0) <= bound.max() + 40 * EPS
                     else "plant")
    rl = root_locus(loop, 1.0, groups={"plant": "vehicle"})
    assert sorted(set(rl.groups.tolist())) == ["pilot", "vehicle"]
    assert rl.branches("pilot").size == 2


# -- seed 000 Table 2 pilots with the heave-coning model -------------------------------------
# Assumption (docs/stability.md): 100 % collective = 20 deg of theta_0 (typical light
# helicopter collective blade-pitch range); the locus runs over the pilot gain multiplier k.
SEED000 = masst.library.names("bdft/seed000/")


@pytest.mark.parametrize("name", SEED000)
def test_seed000_root_locus_higher_pilot_pole_destabilizes(name):
    pilot = collective_percent_to_rad(masst.library.get(name), 20.0)
    loop = pilot_vehicle_loop(heave_coning_system(), pilot, 1.0).loop
    cg = critical_gains(loop, (1e-3, 1e3))
    k = cg.critical_gain
    rl = root_locus(loop, 2.0 * k, include_gains=[k])
    at_k = np.where(rl.fixed, -np.inf, rl.at(k).real)
    b = int(np.argmax(at_k))
    # the branch on the imaginary axis at the critical gain started as a pilot pole, and as
    # the faster of the two pilot pole pairs (seed 000 Table 2, pole #2)
    assert rl.groups[b] == "pilot"
    start = rl.poles[b, 0]
    pilot_poles = pilot.poles()
    # the same pole of two realizations (the loop's and the pilot's), each within its bound
    _, b_loop = eigenvalues_and_bounds(loop.A)
    _, b_pilot = eigenvalues_and_bounds(pilot.A)
    assert_within(abs(start.imag), np.abs(pilot_poles.imag).max(),
                  b_loop.max() + b_pilot.max(), "starting pilot pole")
    # on the axis at k, to the pole's bound at the computed critical gain
    assert abs(at_k[b]) <= _k_bound(loop, k)[2]
    # gain above the critical one: that branch is unstable (independent: margins at 1.05 k)
    assert not margins(_scaled(loop, 1.05 * k)).stable
    # the unstable frequency lies near the pilot pole #2 and the coning mode (5-6.5 Hz)
    assert 5.0 < cg.boundaries[0].freq_hz < 6.5


def _brute_force_stable(loop, gains):
    """Closed-loop stability of ``k L`` at each gain from the eigenvalues of the full loop's
    ``A - k B C`` (no minimal part, no margins: the independent reference)."""
    return np.array([np.max(np.linalg.eigvals(loop.A - k * loop.B @ loop.C).real) < 0
                     for k in gains])


def _stable_by_boundaries(cg, gains):
    state = np.full(gains.size, cg.stable_at_low_end)
    for b in cg.boundaries:
        state[gains > b.gain] = b.becomes == "stable"
    return state


@pytest.mark.parametrize("poles, gain, note", [
    ([0.5, -1.0, -2.0], 1.0, "unstable at the lowest gain k=0.001; open-loop unstable poles: "
                             "0.5 rad/s"),
    ([0.1 + 2j, 0.1 - 2j, -3.0], 10.0, "unstable at the lowest gain k=0.001; open-loop "
                                       "unstable poles: 0.1+/-2j rad/s"),
    ([-1.0, -1.0, -1.0], 8.0, ""),
])
def test_critical_gains_match_a_brute_force_eigenvalue_scan(poles, gain, note):
    # both paths (phase-crossing candidates, root finding) against a dense scan of the
    # closed-loop eigenvalues over [0.001, 2]; a loop unstable at the low end says why
    L = zpk([], poles, gain)
    scan = np.geomspace(1e-3, 2.0, 400)[1:]
    reference = _brute_force_stable(L, scan)
    fast = critical_gains(L, (1e-3, 2.0))
    lp = _Loop(L, 1e-9)
    slow = _critical_of(lp, [], 1e-3, 2.0)    # no candidates: the root-finding path
    for cg in (fast, slow):
        # the brute-force sign is undetermined within the critical gain's bound
        near = np.zeros(scan.size, bool)
        for b in cg.boundaries:
            near |= np.abs(scan - b.gain) <= 2 * critical_gain_bound(L.A, L.B, L.C, b.gain)[0]
        assert np.array_equal(_stable_by_boundaries(cg, scan)[~near], reference[~near])
        assert cg.stable_at_low_end == bool(_brute_force_stable(L, [1e-3])[0])
        assert cg.low_end_note() == note
        if not cg.stable_at_low_end:
            assert cg.critical_gain == 1e-3
    assert [b.becomes for b in fast.boundaries] == [b.becomes for b in slow.boundaries]
    for bf, bs in zip(fast.boundaries, slow.boundaries, strict=True):
        d_k = _k_bound(L, bs.gain)[0] + _k_bound(L, bs.gain, route="abscissa")[0]
        assert_within(bf.gain, bs.gain, d_k, "critical gain, both routes")


def test_root_locus_follows_a_break_away_pair_without_shrinking_its_steps(monkeypatch):
    """L = 1/((s + 1)(s + 2)(s + 10)): the poles from -1 and -2 meet on the real axis and
    leave as a complex pair. Near the meeting point neither pole's prediction is within a
    quarter of their distance at any step size; the pair is accepted as a pair (each
    prediction within a quarter of the distance to the third pole). Every step holds the
    closed-loop eigenvalues (independent: numpy.roots of the characteristic polynomial),
    no branch jumps, and the continuation needs far fewer eigenvalue problems than
    halving down to the smallest step did."""
    import sys

    gs = sys.modules["masst.stability.gain_study"]
    loop = System.from_zpk([], [-1.0, -2.0, -10.0], 1.0, inputs=["e"], outputs=["y"])
    calls = []
    real = gs.closed_loop_eigvals
    monkeypatch.setattr(gs, "closed_loop_eigvals",
                        lambda mp, k=1.0, owner="loop": calls.append(k) or real(mp, k, owner))
    rl = root_locus(loop, 40.0)
    with_pairs = len(calls)
    charpoly = np.poly([-1.0, -2.0, -10.0])
    for j, k in enumerate(rl.gains):
        ref = np.roots(charpoly + np.r_[0, 0, 0, k])
        # companion roots and eigenvalues are both exact for coefficients perturbed by
        # e <= c n eps (|coefficients| + k) (backward stable, c = 10); a root moves by at
        # most e / |p'| where simple and sqrt(e / |p''/2|) <= sqrt(e) at the double root
        # of the break-away point (|p''/2| = |3 s + 13| > 8 there)
        e = 10 * 3 * EPS * (np.abs(charpoly).sum() + k)
        assert_within(np.sort_complex(rl.poles[:, j]), np.sort_complex(ref),
                      2 * np.sqrt(e), f"locus at k = {k}")
    assert np.any(np.abs(rl.poles[:2].imag) > 1.0)   # the pair has left the real axis
    jumps = np.abs(np.diff(rl.poles, axis=1)) / (np.abs(rl.poles[:, :-1]) + 1e-3)
    assert jumps.max() < 0.12
    calls.clear()
    monkeypatch.setattr(gs, "_meeting_pairs", lambda m, e, c: np.zeros(m.size, dtype=bool))
    root_locus(loop, 40.0)
    assert with_pairs < 0.7 * len(calls), (with_pairs, len(calls))
