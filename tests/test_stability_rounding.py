"""The reference helicopter's stability margins against an evaluation of the full loop,
and their sensitivity to rounding-level changes of the model.

The loops are those of the shipped reference study (collective bounce, pilots
``bdft/seed001/NP-01/run2`` and ``PP-02/run3``, 134 states). Their ``|A|`` is 8e6 (stiff
structural states) while the flight-mechanics entries are below 1, so an orthogonal
transformation of the unbalanced loop (the minimal part's staircases) is backward stable
only to ``eps |A| ~ 2e-9`` absolute: the margins read from it were off by up to 4e-9
relative at 3 Hz and 1e-7 at 0.2 Hz, and moved by that much with the BLAS kernel or a
1e-16 change of the model. The reference here is ``System.evaluate`` (dense LU of the
balanced full loop, no minimal part), whose entrywise error bound is
:func:`error_bounds.componentwise_transfer_bound` (2e-11 relative at the 3 Hz phase
crossings). The margins' own evaluation (Hessenberg solves of the balanced loop without
its structural states) has only a normwise bound, :func:`error_bounds.transfer_bound` of
that realization doubled for the reduction before the solves (3e-8 there: too loose to
tell the old 4e-9 error from rounding; asserted as well). Its error is *estimated* by the
componentwise bound of the dense solve of the same loop (both are backward stable; the
measured difference is 7e-14 and 6e-14 against 2.1e-11 and 1.6e-11). Crossing
frequencies carry the value bounds through the rate of the crossing function
(:func:`error_bounds.crossing_bound`), plus brentq's stopping tolerance. Every tolerance
is twice that first-order bound (the second-order terms are below 1e-20 here).
"""

from __future__ import annotations

import error_bounds as eb
import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

import masst
from masst.analyses.stability import loop_blocks
from masst.stability import _linalg as la
from masst.stability import gain_study
from masst.stability._linalg import _structural_part
from masst.stability.loops import loop_only

PILOTS = ("bdft/seed001/NP-01/run2", "bdft/seed001/PP-02/run3")
GEARS = (0.5, 0.7, 0.9, 1.1)
#: brentq's stopping tolerance in margins (xtol = 1e-14 w, rtol = 4 eps)
XTOL = 1e-14 + 4 * eb.EPS


@pytest.fixture(scope="module")
def loops():
    asm = masst.load_assembly(masst.assemblies_dir() / "reference_helicopter.yaml")
    model = asm.build()
    spec = asm.analysis.loops[0]
    plant, pilots = loop_blocks(model, spec)
    plant = plant.replace(metadata={})
    return {nm: loop_only(plant, pilots[nm], 1.0, control=spec.control,
                          acceleration=spec.measurement) for nm in PILOTS}


class _Reference:
    """``L(jw)`` of the full loop by dense LU, and the bound on ``|L_margins - L_ref|``."""

    def __init__(self, loop):
        self.loop = loop
        A, B, C, _ = _structural_part(loop.A, loop.B, loop.C)
        _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
        self.balanced = (A * scale[None, :] / scale[:, None], B / scale[:, None],
                         C * scale[None, :])

    def __call__(self, w: float) -> complex:
        return complex(self.loop.evaluate(1j * w)[0, 0])

    def value_bound(self, w: float, rigorous: bool = False) -> float:
        """Bound on the difference of the two evaluations: the reference's componentwise
        bound plus, for the margins' evaluation, the same (an estimate) or, ``rigorous``,
        its normwise bound."""
        ref = float(np.abs(eb.componentwise_transfer_bound(self.loop, 1j * w)).max())
        if rigorous:
            return ref + 2.0 * float(eb.transfer_bound(*self.balanced, 1j * w, self.loop.D)[0])
        return 2.0 * ref

    def rate(self, w: float) -> complex:
        """``d ln L(jw) / dw`` (real part: rate of ``ln|L|``; imaginary: of ``arg L``)."""
        g, dg = eb.transfer_and_derivative(self.loop.A, self.loop.B, self.loop.C, 1j * w,
                                           self.loop.D)
        return 1j * dg / g

    def roots(self, fun, lo_hz: float, hi_hz: float, n: int = 120) -> list[float]:
        w = 2 * np.pi * np.linspace(lo_hz, hi_hz, n)
        v = np.array([fun(x) for x in w])
        out = []
        for i in np.nonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0)[0]:
            out.append(scipy.optimize.brentq(fun, w[i], w[i + 1], xtol=1e-15 * w[i + 1],
                                             rtol=4 * eb.EPS))
        return out


def _phase_crossings(ref: _Reference) -> list[float]:
    """Phase crossings (``Im L = 0``, ``Re L < 0``) of the unit loop in 2-5 Hz (rad/s)."""
    return [w for w in ref.roots(lambda x: ref(x).imag, 2.0, 5.0) if ref(w).real < 0]


@pytest.mark.parametrize("pilot", PILOTS)
def test_gain_margins_and_critical_gear_ratio_match_the_full_loop(loops, pilot):
    loop = loops[pilot]
    ref = _Reference(loop)
    (w_pc,) = _phase_crossings(ref)     # one phase crossing in the BDFT band
    L = ref(w_pc)
    rate = ref.rate(w_pc)
    st = gain_study(loop, GEARS)
    for rigorous in (False, True):
        d_val = ref.value_bound(w_pc, rigorous) / abs(L)
        d_w = eb.crossing_bound(d_val, rate.imag, XTOL * w_pc)
        d_gm = d_val + d_w * abs(rate.real)          # relative, on 1 / |L|
        for g, m in zip(GEARS, st.margins, strict=True):
            assert m.phase_crossover_hz == pytest.approx(w_pc / (2 * np.pi),
                                                         rel=2 * d_w / w_pc, abs=0), (pilot, g)
            assert m.gain_margin == pytest.approx(1.0 / (g * abs(L)), rel=2 * d_gm, abs=0), \
                (pilot, g)
        assert st.critical.critical_gain == pytest.approx(1.0 / abs(L), rel=2 * d_gm, abs=0)
        assert st.critical.boundaries[0].freq_hz == pytest.approx(w_pc / (2 * np.pi),
                                                                  rel=2 * d_w / w_pc, abs=0)


@pytest.mark.parametrize("pilot", PILOTS)
def test_phase_margins_match_the_full_loop(loops, pilot):
    loop = loops[pilot]
    ref = _Reference(loop)
    st = gain_study(loop, GEARS)
    for g, m in zip(GEARS, st.margins, strict=True):
        found = ref.roots(lambda x, g=g: np.log(g * abs(ref(x))), 2.0, 5.0)
        ours = [c for c in m.gain_crossings if 2.0 <= c.freq_hz <= 5.0]
        assert len(ours) == len(found), (pilot, g)
        for c, w in zip(ours, found, strict=True):
            d_val = ref.value_bound(w) / abs(ref(w))
            rate = ref.rate(w)
            d_w = eb.crossing_bound(d_val, rate.real, XTOL * w)
            assert c.omega == pytest.approx(w, rel=2 * d_w / w, abs=0), (pilot, g)
            pm = np.remainder(np.angle(ref(w), deg=True), 360.0) - 180.0
            d_pm = np.rad2deg(d_val + d_w * abs(rate.imag))
            assert c.phase_margin_deg == pytest.approx(pm, abs=2 * d_pm), (pilot, g)


def test_margins_move_less_than_their_bound_under_a_rounding_level_change(loops):
    """Every entry of ``A`` changed by up to 1e-15 relative (seeded): each margin moves by
    at most the first-order effect of that change on ``L`` (``1e-15 |C R| |A| |R B|``,
    ``R = (jw I - A)^-1``, computed on the balanced loop) plus both evaluations' bounds."""
    loop = loops["bdft/seed001/NP-01/run2"]
    rng = np.random.default_rng(7)
    rel = 1e-15
    A = np.asarray(loop.A) * (1.0 + rel * rng.uniform(-1.0, 1.0, loop.A.shape))
    moved = masst.System(A, loop.B, loop.C, loop.D, inputs=loop.inputs, outputs=loop.outputs)
    ref = _Reference(loop)
    Ab, Bb, Cb = ref.balanced
    a, b = gain_study(loop, GEARS), gain_study(moved, GEARS)

    def bound(w: float, slope: complex) -> tuple[float, float]:
        R = np.linalg.inv(1j * w * np.eye(Ab.shape[0]) - Ab)
        dL = float((np.abs(Cb @ R) @ np.abs(Ab) @ np.abs(R @ Bb))[0, 0]) * rel
        d_val = (dL + 2 * ref.value_bound(w)) / abs(ref(w))
        return d_val, eb.crossing_bound(d_val, slope, 2 * XTOL * w)

    for ma, mb in zip(a.margins, b.margins, strict=True):
        w = 2 * np.pi * ma.phase_crossover_hz
        rate = ref.rate(w)
        d_val, d_w = bound(w, rate.imag)
        assert mb.gain_margin == pytest.approx(ma.gain_margin,
                                               rel=2 * (d_val + d_w * abs(rate.real)), abs=0)
        w = 2 * np.pi * ma.gain_crossover_hz
        rate = ref.rate(w)
        d_val, d_w = bound(w, rate.real)
        assert mb.gain_crossover_hz == pytest.approx(ma.gain_crossover_hz, rel=2 * d_w / w,
                                                     abs=0)
        assert mb.phase_margin_deg == pytest.approx(
            ma.phase_margin_deg, abs=2 * np.rad2deg(d_val + d_w * abs(rate.imag)))
    w = 2 * np.pi * a.critical.boundaries[0].freq_hz
    rate = ref.rate(w)
    d_val, d_w = bound(w, rate.imag)
    assert b.critical.critical_gain == pytest.approx(
        a.critical.critical_gain, rel=2 * (d_val + d_w * abs(rate.real)), abs=0)


@pytest.mark.parametrize("pilot", PILOTS)
def test_rank_decisions_sit_in_wide_gaps_and_do_not_move_with_rounding(loops, pilot):
    """After balancing and splitting off the cancelled pole-zero cluster at the origin, each
    staircase's cut entry is far below its threshold and every entry before it far above,
    so a perturbation of the model at rounding level (1e-15 of every entry of ``A``, three
    seeds) changes neither the decision nor the 16 fixed modes. Unbalanced, the same loops
    had entries at 0.2-0.7 of the threshold, and the count was 15 or 16 with the kernel."""
    loop = loops[pilot]
    A, B, C, _ = _structural_part(loop.A, loop.B, loop.C)
    A, B, C = la._balanced(A, B, C)
    A, B, C, cluster = la._without_origin_cluster(A, B, C, loop.D)
    assert cluster.size == 5 and np.abs(cluster).max() < 1e-4
    Az, Bz, Z, nc, norm_a, norm_b = la._staircase(A, B, 1e-9)
    sub = np.abs(np.diagonal(Az, -1)) / (1e-9 * max(norm_a, norm_b))
    assert sub[nc - 1] < 1e-4 and sub[:nc - 1].min() > 10.0
    Cc = (C @ Z)[:, :nc]
    AwT, _, _, no, norm_ac, norm_cc = la._staircase(np.ascontiguousarray(Az[:nc, :nc].T),
                                                   np.ascontiguousarray(Cc.T), 1e-9)
    sub = np.abs(np.diagonal(AwT, -1)) / (1e-9 * max(norm_ac, norm_cc))
    assert sub[no - 1] < 1e-2 and sub[:no - 1].min() > 1e2
    counts = set()
    for seed in range(3):
        rng = np.random.default_rng(seed)
        A = np.asarray(loop.A) * (1.0 + 1e-15 * rng.uniform(-1.0, 1.0, loop.A.shape))
        counts.add(la.minimal_part(A, loop.B, loop.C, loop.D).fixed_modes.size)
    assert counts == {la.minimal_part(loop.A, loop.B, loop.C, loop.D).fixed_modes.size} == {16}
