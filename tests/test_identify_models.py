"""Tests of masst.identify.models: forms, Jacobians, starting values, blocks."""

import math

import numpy as np
import pytest
from error_bounds import EPS, assert_within, formula_error, polynomial_eval_bound, transfer_bound

from masst.errors import NameLookupError, UnitError, ValidationError
from masst.identify import DEG_PER_G, Mayo, Rational, Seed000, Seed001, get_model
from masst.parts.biodynamics.bdft import four_pole_two_zero, seed001_bdft

S = 2j * np.pi * np.linspace(0.5, 7.5, 71)

CASES = [
    (Seed001(), Seed001.from_published(-10.95, 0.34, 0.29, 2.42)),
    (Seed000(), Seed000.from_poles(-9.8189 + 20.4374j, -7.0661 + 31.2961j,
                                   -2.6282 + 28.3482j, -4465.3)),
    (Mayo(), Mayo.from_polynomial(4.02, 13.31, 555.4)),
    (Rational(2, 3), np.array([1.0, -0.2, 0.01, 800.0, 60.0, 12.0])),
    (Rational(1, 2, integrator=True), np.array([-0.3, -0.1, 233.0, 8.8])),
]
IDS = [m.name for m, _ in CASES]


def _direct(model, p, s):
    """Independent evaluation of each published formula with numpy polynomials, and a bound
    on its rounding: Horner's ``gamma_2n sum |c_k| |s|^k`` for numerator and denominator
    (coefficients from roots by np.poly err by 2n eps times those of ``prod (x + |r_i|)``),
    carried through the quotient."""
    if isinstance(model, Seed001):
        mu, tz, xi, w0 = p
        num, den, g = np.array([tz, 1.0]), np.array([1, 2 * xi * w0, w0 ** 2, 0]), mu * w0 ** 2
        num_abs, den_abs = np.abs(num), np.abs(den)
    elif isinstance(model, Seed000):
        z, p1, p2, g = complex(p[4], p[5]), complex(p[0], p[1]), complex(p[2], p[3]), p[6]
        zs, ps = [z, z.conjugate()], [p1, p1.conjugate(), p2, p2.conjugate()]
        num, den = np.poly(zs), np.poly(ps)
        num_abs, den_abs = 2 * np.poly(-np.abs(zs)), 2 * np.poly(-np.abs(ps))
    elif isinstance(model, Mayo):
        b1, w, zeta = p
        num, den, g = np.array([b1, w ** 2]), np.array([1, 2 * zeta * w, w ** 2]), 1.0
        num_abs, den_abs = np.abs(num), np.abs(den)
    else:
        num = np.asarray(p[: model.num_order + 1])[::-1]
        den = np.append(p[model.num_order + 1:], 1.0)[::-1]
        if model.integrator:
            den = np.append(den, 0.0)
        g, num_abs, den_abs = 1.0, np.abs(num), np.abs(den)
    nv, dv = np.polyval(num, s), np.polyval(den, s)
    H = g * nv / dv
    d_num = np.array([polynomial_eval_bound(num_abs, x) for x in s])
    d_den = np.array([polynomial_eval_bound(den_abs, x) for x in s])
    return H, np.abs(H) * (d_num / np.abs(nv) + d_den / np.abs(dv) + 4 * EPS)


@pytest.mark.parametrize("model, p", CASES, ids=IDS)
def test_evaluate_matches_the_formula(model, p):
    # reference: the formula expanded with numpy.polyval; tolerance: its Horner bound plus
    # the rounding of the model's own (factored) formula
    H, bound = _direct(model, p, S)
    assert_within(model.evaluate(p, S), H, bound + formula_error(H), "formula")


@pytest.mark.parametrize("model, p", CASES, ids=IDS)
def test_jacobian_matches_central_differences(model, p):
    J = model.jacobian(p, S)
    assert J.shape == (S.size, p.size)
    for k in range(p.size):
        h = 1e-6 * max(1.0, abs(p[k]))
        dp = np.zeros_like(p)
        dp[k] = h
        fd = (model.evaluate(p + dp, S) - model.evaluate(p - dp, S)) / (2 * h)
        fd2 = (model.evaluate(p + 2 * dp, S) - model.evaluate(p - 2 * dp, S)) / (4 * h)
        # reference: central difference. Its truncation error (h^2 / 6 times the third
        # derivative) is a third of |fd(2h) - fd(h)| (Richardson); its rounding is
        # 2 x 16 eps |H| / (2h) per side
        H = np.abs(model.evaluate(p, S))
        tol = np.abs(fd2 - fd) + 4 * formula_error(H) / h
        assert_within(J[:, k], fd, tol, f"dH/dp_{k}")


@pytest.mark.parametrize("model, p", CASES, ids=IDS)
def test_block_response_equals_the_formula(model, p):
    blk = model.to_system(p, inputs=["a"], outputs=["y"], name="fitted")
    H = np.array([blk.evaluate(s)[0, 0] for s in S])
    # reference: the formula (cascade realisation from zeros/poles, no polynomials), to the
    # block's solve bound plus the formula's rounding
    want = model.evaluate(p, S)
    assert_within(H, want, transfer_bound(blk.A, blk.B, blk.C, S, blk.D) + formula_error(want),
                  "block response")
    assert blk.inputs == ("a",) and blk.outputs == ("y",) and blk.name == "fitted"


@pytest.mark.parametrize("model, p", CASES, ids=IDS)
def test_starting_values_recover_exact_data(model, p):
    H = model.evaluate(p, S)
    p0 = model.initial(S, H, np.ones(S.size))
    # reference: the generating parameters (Sanathanan-Koerner is exact on exact data);
    # tolerance not derived from a bound: the SK iteration's conditioning is not exposed
    np.testing.assert_allclose(model.canonical(p0)[0], p, rtol=1e-7, atol=1e-9)


def test_starting_values_from_noisy_data_are_close():
    rng = np.random.default_rng(0)
    for model, p in CASES[:3]:
        H = model.evaluate(p, S)
        Hn = H * (1 + 0.05 * (rng.standard_normal(S.size) + 1j * rng.standard_normal(S.size)))
        p0 = model.canonical(model.initial(S, Hn, np.ones(S.size)))[0]
        # 5 % noise per point: the start lies within 15 % of the truth
        np.testing.assert_allclose(p0, p, rtol=0.15)


def test_peak_picking_candidate_is_reasonable():
    m, p = CASES[0]
    H = m.evaluate(p, S)
    cands = m.candidates(S, H, np.ones(S.size))
    assert len(cands) == 2
    # the peak-picking start: w0 within 5 %, xi within 25 % (half-power width of s H)
    assert cands[1][3] == pytest.approx(p[3], rel=0.05)
    assert cands[1][2] == pytest.approx(p[2], rel=0.25)


def test_seed001_published_units():
    p = Seed001.from_published(-10.95, 0.34, 0.29, 2.42)
    # deg/g -> (rad/s)/(m/s^2): x (pi/180) / 9.80665; Hz -> rad/s: x 2 pi (three roundings
    # in either order: 4 eps; a round trip through the published factor: 8 eps)
    assert p[0] == pytest.approx(-10.95 * math.pi / 180 / 9.80665, rel=4 * EPS)
    assert p[3] == pytest.approx(2 * math.pi * 2.42, rel=4 * EPS)
    info = {i.name: i for i in Seed001().parameters()}
    assert info["mu"].published_unit == "deg/g"
    assert p[0] * info["mu"].published_factor == pytest.approx(-10.95, rel=8 * EPS)
    assert p[3] * info["w0"].published_factor == pytest.approx(2.42, rel=8 * EPS)
    # 180/pi printed to 10 digits: half a unit in the last is 9e-11 relative
    assert DEG_PER_G == pytest.approx(57.29577951 * 9.80665, rel=1e-10)
    # unit-DC-gain reading: s H(s) -> mu as s -> 0; the O(s) term is imaginary, so the real
    # part differs from mu by O(|s|^2 / w0^2) = 1e-16 relative at s = 1e-7j, plus rounding
    s = np.array([1e-7j])
    assert (s * Seed001().evaluate(p, s))[0].real == pytest.approx(p[0], rel=32 * EPS)


def test_fitted_blocks_equal_the_library_builders():
    m, p = CASES[0]
    mine = m.to_system(p, inputs=["a_seat"], outputs=["collective_rot"],
                       input_units=["m/s^2"], output_units=["rad"])
    lib = seed001_bdft(-10.95, 0.34, 0.29, 2.42)
    # reference: the biodynamics builder (same block, same realisation)
    # (the same realization from the same numbers: a few roundings per entry)
    np.testing.assert_allclose(mine.A, lib.A, rtol=8 * EPS, atol=0)
    np.testing.assert_allclose(mine.C @ mine.B, lib.C @ lib.B, rtol=8 * 3 * EPS)
    m0, p0 = CASES[1]
    mine = m0.to_system(p0)
    lib = four_pole_two_zero(-9.8189 + 20.4374j, -7.0661 + 31.2961j, -2.6282 + 28.3482j, -4465.3)
    for s in S[::10]:   # two realizations' solves: both bounds
        bound = (transfer_bound(mine.A, mine.B, mine.C, s, mine.D)
                 + transfer_bound(lib.A, lib.B, lib.C, s, lib.D))
        assert_within(mine.evaluate(s)[0, 0], lib.evaluate(s)[0, 0], bound, "four-pole block")
    # outside the builder's range (Tz < 0: non-minimum-phase zero) the zpk path is used
    q = p.copy()
    q[1] = -0.2
    blk = m.to_system(q)
    want = m.evaluate(q, S[::10])
    assert_within([blk.evaluate(s)[0, 0] for s in S[::10]], want,
                  transfer_bound(blk.A, blk.B, blk.C, S[::10], blk.D) + formula_error(want),
                  "zpk block")


def test_canonical_forms_leave_the_response_unchanged():
    m, p = CASES[1]
    swapped = np.array([p[2], -p[3], p[0], p[1], p[4], -p[5], p[6]])
    # reorderings and sign flips are exact; so is the response of -w, -zeta (w^2, zeta w)
    q, T = m.canonical(swapped)
    np.testing.assert_array_equal(q, p)
    np.testing.assert_array_equal(T @ swapped, q)
    mayo, pm = CASES[2]
    q, T = mayo.canonical(pm * [1, -1, -1])
    np.testing.assert_array_equal(q, pm)
    np.testing.assert_array_equal(mayo.evaluate(pm * [1, -1, -1], S), mayo.evaluate(pm, S))
    s1, ps = CASES[0]
    q, _ = s1.canonical(ps * [1, 1, -1, -1])
    np.testing.assert_array_equal(q, ps)


def test_get_model_names_and_errors():
    assert isinstance(get_model("seed001"), Seed001)
    assert isinstance(get_model("Mayo"), Mayo)
    assert get_model("rational:2/4") == Rational(2, 4, False)
    assert get_model("rational:1/2+i").integrator
    m = Seed000()
    assert get_model(m) is m
    with pytest.raises(NameLookupError, match="unknown model 'seed01'.*did you mean 'seed001'"):
        get_model("seed01")
    with pytest.raises(ValidationError, match="expected 'rational:M/N'"):
        get_model("rational:two/four")
    with pytest.raises(ValidationError, match="model must be a name or a Model"):
        get_model(3)
    with pytest.raises(ValidationError, match="improper form, numerator degree 3 > "
                                              "denominator degree 2"):
        Rational(3, 2)
    with pytest.raises(ValidationError, match="num_order must be a non-negative integer"):
        Rational(-1, 2)
    with pytest.raises(ValidationError, match=r"expected 4 parameters \['mu', 'Tz', 'xi', "
                                              r"'w0'\], found shape \(3,\)"):
        Seed001().evaluate([1, 2, 3], S)
    with pytest.raises(UnitError, match="relates a rotation in rad to an acceleration in m/s"):
        Seed001().check_units("m/s^2", "%")
    with pytest.raises(ValidationError, match="the response or the weights have non-finite"):
        Mayo().initial(S, np.full(S.size, np.nan + 0j), np.ones(S.size))
    with pytest.raises(ValidationError, match="no finite starting value"):
        Seed001().initial(S, np.zeros(S.size, dtype=complex), np.ones(S.size))


def test_parameter_units_follow_the_data():
    info = Seed000().parameters("m/s^2", "%")
    assert info[-1].unit == "%/(m/s^2) (rad/s)^2"
    r = Rational(1, 2, integrator=True).parameters("m/s^2", "rad")
    assert [i.unit for i in r] == ["rad/(m/s^2) (rad/s)^3", "rad/(m/s^2) (rad/s)^2",
                                   "(rad/s)^2", "rad/s"]
