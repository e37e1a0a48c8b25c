"""Tests of masst.indices.envelope (robust GVI over weight sets)."""

import numpy as np
import pytest
from error_bounds import EPS, assert_within
from hypothesis import given, settings
from hypothesis import strategies as st

from masst.errors import DimensionError, ValidationError
from masst.indices import WeightBounds, bounded_envelope, simplex_envelope

RNG = np.random.default_rng(7)


def random_bounds(rng):
    """A random feasible box: lower sums to <= 1, upper to >= 1."""
    while True:
        lo = rng.uniform(0, 0.3, 4) * rng.integers(0, 2, 4)
        hi = np.minimum(1.0, lo + rng.uniform(0.05, 0.8, 4))
        if lo.sum() <= 1 <= hi.sum():
            return WeightBounds(tuple(lo), tuple(hi))


def test_simplex_envelope_is_max_and_min_subindex():
    v = RNG.uniform(0, 5, (4, 40))
    env = simplex_envelope(v)
    # invariant: a linear function on the simplex peaks at a vertex
    np.testing.assert_array_equal(env.upper, v.max(axis=0))
    np.testing.assert_array_equal(env.lower, v.min(axis=0))
    names = np.array(["cvi", "hvi", "vvi", "fvi"])
    np.testing.assert_array_equal(env.upper_by, names[v.argmax(axis=0)])
    np.testing.assert_array_equal(env.lower_by, names[v.argmin(axis=0)])
    np.testing.assert_allclose(np.sum(env.upper_weights * v.T, axis=1), env.upper)
    assert env.method == "vertices" and env.bounds is None
    assert not env.upper.flags.writeable


def test_greedy_equals_linprog():
    # reference: scipy.optimize.linprog (HiGHS) on the same LP, per frequency
    for _ in range(5):
        b = random_bounds(RNG)
        v = RNG.uniform(0, 3, (4, 30))
        greedy = bounded_envelope(v, b, "greedy")
        lp = bounded_envelope(v, b, "linprog")
        # HiGHS stops within its primal feasibility tolerance (1e-7, its default) on each
        # constraint: its weights may miss sum w = 1 and the bounds by that much, so its
        # value by 1e-7 sum_k |v_k|; the greedy side is a 4-term sum (4 eps)
        tol = 1e-7 * np.abs(v).sum(axis=0) + 4 * EPS * np.abs(v).max(axis=0)
        assert_within(greedy.upper, lp.upper, tol, "upper envelope")
        assert_within(greedy.lower, lp.lower, tol, "lower envelope")
        for w in (greedy.upper_weights, greedy.lower_weights):
            np.testing.assert_allclose(w.sum(axis=1), 1.0, rtol=4 * EPS)
            assert np.all(w >= np.array(b.lower) - 1e-15)
            assert np.all(w <= np.array(b.upper) + 1e-15)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 31))
def test_bounded_envelope_inside_simplex_envelope_and_above_samples(seed):
    rng = np.random.default_rng(seed)
    b = random_bounds(rng)
    v = rng.uniform(0, 2, (4, 6))
    env, full = bounded_envelope(v, b), simplex_envelope(v)
    assert np.all(env.upper <= full.upper + 1e-12) and np.all(env.lower >= full.lower - 1e-12)
    assert np.all(env.lower <= env.upper + 1e-12)
    # invariant: no admissible weight vector beats the envelope (samples by rejection)
    c = rng.dirichlet(np.ones(4), 400)
    c = c[np.all((c >= b.lower) & (c <= b.upper), axis=1)]
    vals = c @ v
    if vals.size:
        assert np.all(vals <= env.upper + 1e-12) and np.all(vals >= env.lower - 1e-12)


def test_degenerate_bounds():
    v = RNG.uniform(0, 3, (4, 10))
    # the full box is the simplex
    full = bounded_envelope(v, WeightBounds())
    # (one weight 1, the others 0: a 4-term sum with exact zeros, 4 eps)
    np.testing.assert_allclose(full.upper, v.max(axis=0), rtol=4 * EPS)
    np.testing.assert_allclose(full.lower, v.min(axis=0), rtol=4 * EPS)
    # a box that is a single point gives that point's GVI on both sides
    point = WeightBounds((0.4, 0.3, 0.2, 0.1), (0.4, 0.3, 0.2, 0.1))
    env = bounded_envelope(v, point)
    # (4-term weighted sums of positive terms, summed in any order: 8 eps)
    np.testing.assert_allclose(env.upper, np.array([0.4, 0.3, 0.2, 0.1]) @ v, rtol=8 * EPS)
    np.testing.assert_allclose(env.lower, env.upper, rtol=8 * EPS)


def test_bound_setter_names():
    v = np.array([[1.0], [2.0], [3.0], [4.0]])
    # fvi has no room above its lower bound: the free weight goes to vvi first
    b = WeightBounds((0.1, 0.1, 0.1, 0.5), (1.0, 1.0, 1.0, 0.5))
    env = bounded_envelope(v, b)
    assert env.upper_by.tolist() == ["vvi"] and env.lower_by.tolist() == ["cvi"]
    assert env.upper[0] == pytest.approx(0.1 * 1 + 0.1 * 2 + 0.3 * 3 + 0.5 * 4, rel=8 * EPS)


def test_errors():
    with pytest.raises(DimensionError, match=r"shape \(4, nf\)"):
        simplex_envelope(np.ones((3, 5)))
    with pytest.raises(ValidationError, match="'greedy' or 'linprog'"):
        bounded_envelope(np.ones((4, 2)), WeightBounds(), "simplex")
    with pytest.raises(ValidationError, match="must be a WeightBounds"):
        bounded_envelope(np.ones((4, 2)), (0.0, 1.0))
    # a single frequency may be given as a flat vector of four sub-indices
    assert simplex_envelope([1.0, 2.0, 3.0, 0.0]).upper.tolist() == [3.0]
