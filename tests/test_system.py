"""Tests of masst.System: construction, validation, selection, conversions."""

import control
import numpy as np
import pytest
from error_bounds import EPS, assert_within, eigenvalues_and_bounds, evaluate_bound, polynomial_eval_bound

from masst import System
from masst.errors import (
    DimensionError,
    DuplicateNameError,
    NameLookupError,
    NonFiniteError,
    ValidationError,
)


@pytest.fixture
def sys322():
    """3 states, 2 outputs, 2 inputs, seeded random stable system."""
    rng = np.random.default_rng(322)
    A = rng.standard_normal((3, 3)) - 4 * np.eye(3)
    return System(A, rng.standard_normal((3, 2)), rng.standard_normal((2, 3)),
                  rng.standard_normal((2, 2)), inputs=["hub_fz", "theta_0"],
                  outputs=["seat_az", "eye_az"], input_units=["N", "rad"],
                  output_units="m/s^2", name="plant", metadata={"source": "test"})


def test_attributes(sys322):
    assert sys322.n_states == 3 and sys322.n_inputs == 2 and sys322.n_outputs == 2
    assert sys322.states == ("x0", "x1", "x2")
    assert sys322.output_units == ("m/s^2", "m/s^2")
    assert sys322.metadata["source"] == "test"


def test_immutable(sys322):
    with pytest.raises(AttributeError, match="immutable"):
        sys322.name = "other"
    with pytest.raises(ValueError, match="read-only"):
        sys322.A[0, 0] = 1.0
    with pytest.raises(TypeError):
        sys322.metadata["x"] = 1


def test_constructor_copies_input():
    A = np.array([[-1.0]])
    s = System(A, [[1.0]], [[1.0]], [[0.0]], inputs=["u"], outputs=["y"])
    A[0, 0] = 5.0
    assert s.A[0, 0] == -1.0


@pytest.mark.parametrize("args, kwargs, exc, match", [
    (([[1, 2]], [[1]], [[1]], [[0]]), {}, DimensionError, r"A has shape \(1, 2\) but should be square"),
    (([[-1.0]], [[1, 2]], [[1]], [[0]]), {}, DimensionError, r"B has shape \(1, 2\) but should be \(1, 1\)"),
    (([[-1.0]], [[1]], [[1, 1]], [[0]]), {}, DimensionError, r"C has shape \(1, 2\)"),
    (([[np.nan]], [[1]], [[1]], [[0]]), {}, NonFiniteError, r"A has 1 non-finite entries, the first at index \(0, 0\)"),
    (([[-1.0]], [[1]], [[1]], [[np.inf]]), {}, NonFiniteError, r"matrix D"),
    (([[-1.0]], [[1]], [[1]], [[0]]), {"inputs": ["a", "b"]}, DimensionError, "2 input names given but there are 1"),
    (([[-1.0]], [[1]], [[1]], [[0]]), {"name": "a.b"}, ValidationError, "without dots"),
    ((np.eye(2), np.ones((2, 1)), np.ones((1, 2)), [[0]]), {"states": ["s", "s"]}, DuplicateNameError, r"duplicate state names \['s'\]"),
    (([[-1.0]], [[1]], [[1]], [[0]]), {"output_units": ["m", "m"]}, DimensionError, "2 output units"),
    ((["a"], [[1]], [[1]], [[0]]), {}, ValidationError, "not numeric"),
])
def test_constructor_errors(args, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        System(*args, **kwargs)


def test_selection_by_name(sys322):
    sub = sys322[["eye_az"], ["theta_0", "hub_fz"]]
    assert sub.outputs == ("eye_az",)
    assert sub.inputs == ("theta_0", "hub_fz")
    np.testing.assert_array_equal(sub.D, sys322.D[[1]][:, [1, 0]])
    np.testing.assert_array_equal(sub.C, sys322.C[[1]])
    assert sub.input_units == ("rad", "N")
    assert sys322[:, "theta_0"].n_inputs == 1
    assert sys322[0, :].outputs == ("seat_az",)


def test_selection_unknown_name_suggests(sys322):
    with pytest.raises(NameLookupError, match="unknown output 'seat_ax'.*did you mean 'seat_az'"):
        sys322["seat_ax", :]
    with pytest.raises(DimensionError, match="input index 5 out of range"):
        sys322[:, 5]


def test_rename(sys322):
    r = sys322.rename(outputs={"seat_az": "cushion_az"}, name="p2")
    assert r.outputs == ("cushion_az", "eye_az") and r.name == "p2"
    with pytest.raises(NameLookupError):
        sys322.rename(inputs={"nope": "x"})


def test_control_round_trip(sys322):
    ss = sys322.to_control()
    assert list(ss.input_labels) == ["hub_fz", "theta_0"]
    back = System.from_control(ss, input_units=sys322.input_units,
                               output_units=sys322.output_units, metadata={"source": "test"})
    assert back == sys322


def test_from_control_rejects_discrete():
    with pytest.raises(ValidationError, match="continuous-time"):
        System.from_control(control.ss([[0.5]], [[1]], [[1]], [[0]], dt=0.1))


def test_poles_dc_gain_against_control(sys322):
    ss = sys322.to_control()
    # the same eigenproblem and the same solve at s = 0 by two libraries: twice each bound
    ref, bound = eigenvalues_and_bounds(sys322.A)
    order = np.lexsort((ref.imag, ref.real))
    assert_within(np.sort_complex(ss.poles()), ref[order], bound[order], "python-control poles")
    assert_within(np.sort_complex(sys322.poles()), ref[order], bound[order], "poles")
    assert_within(sys322.dc_gain(), ss.dcgain(), 2 * evaluate_bound(sys322, 0.0), "DC gain")


def test_dc_gain_with_integrator():
    # 1/s: python-control returns inf for a pure integrator as well
    s = System([[0.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["u"], outputs=["y"])
    assert np.isinf(s.dc_gain()).all()


def test_permute_and_transform_preserve_response(sys322):
    s = 0.3 + 2.0j
    ref = sys322.evaluate(s)
    perm = sys322.permute_states(["x2", "x0", "x1"])
    assert perm.states == ("x2", "x0", "x1")
    # tolerances: the two realizations' solve bounds (a permutation is exact, so its
    # bound is the same); T^-1 A T by a solve and products: c n eps cond(T) |A| |T|
    assert_within(perm.evaluate(s), ref, 2 * evaluate_bound(sys322, s), "permuted")
    T = np.array([[1.0, 2.0, 0.0], [0.0, 1.0, 0.5], [0.3, 0.0, 1.0]])
    tr = sys322.transform(T)
    # x = T z: A' = T^-1 A T
    d_a = 10 * 3 * EPS * np.linalg.cond(T) * np.linalg.norm(sys322.A, 2) * np.linalg.norm(T, 2)
    assert_within(T @ tr.A, sys322.A @ T, d_a * np.linalg.norm(T, 2), "T A' = A T")
    assert_within(tr.evaluate(s), ref, evaluate_bound(tr, s) + evaluate_bound(sys322, s),
                  "transformed")
    with pytest.raises(ValidationError, match="singular"):
        sys322.transform(np.zeros((3, 3)))
    with pytest.raises(ValidationError, match="exactly once"):
        sys322.permute_states(["x0", "x0", "x1"])


def test_gain_and_transfer_function():
    g = System.gain([[1.0, 2.0]], inputs=["a", "b"], outputs=["y"])
    assert g.n_states == 0 and g.evaluate(1j).shape == (1, 2)
    h = System.from_transfer_function([4.02, 555.4], [1, 13.31, 555.4], inputs=["u"],
                                      outputs=["y"])
    s = 2j * np.pi * 3.0
    # reference: the rational function evaluated directly (Horner bounds of both
    # polynomials, plus the realization's solve bound)
    num, den = [4.02, 555.4], [1, 13.31, 555.4]
    ref = np.polyval(num, s) / np.polyval(den, s)
    d_ref = abs(ref) * (polynomial_eval_bound(num, s) / abs(np.polyval(num, s))
                        + polynomial_eval_bound(den, s) / abs(np.polyval(den, s)) + 2 * EPS)
    assert_within(h.evaluate(s)[0, 0], ref, evaluate_bound(h, s) + d_ref, "tf")
    with pytest.raises(ValidationError, match="improper"):
        System.from_transfer_function([1, 0, 0], [1, 1])


def test_zpk_cascade_matches_factored_formula():
    # seed 000 Table 2, pilot 1 at 10 %: the factored formula is the reference
    p1, p2, z, G = -9.8189 + 20.4374j, -7.0661 + 31.2961j, -2.6282 + 28.3482j, -4465.3
    h = System.from_zpk([z, np.conj(z)], [p1, np.conj(p1), p2, np.conj(p2)], G,
                        inputs=["a"], outputs=["c"])
    for f in (0.1, 1.0, 3.3, 5.0, 10.0, 30.0):
        s = 2j * np.pi * f
        ref = G * (s - z) * (s - np.conj(z)) / ((s - p1) * (s - np.conj(p1)) * (s - p2)
                                                 * (s - np.conj(p2)))
        # (the factored formula: 13 operations of eps each; the cascade's solve bound)
        assert_within(h.evaluate(s)[0, 0], ref, evaluate_bound(h, s) + 16 * EPS * abs(ref), "zpk")
    with pytest.raises(ValidationError, match="conjugate"):
        System.from_zpk([], [-1 + 1j], 1.0)
    with pytest.raises(ValidationError, match="improper"):
        System.from_zpk([-1, -2], [-1], 1.0)


def test_zpk_real_poles_and_zero_pair():
    # complex zero pair over two real poles: merged into one second-order section
    z = -1 + 3j
    h = System.from_zpk([z, np.conj(z)], [-2.0, -5.0, -7.0], 3.0)
    s = 1.7j
    ref = 3.0 * (s - z) * (s - np.conj(z)) / ((s + 2) * (s + 5) * (s + 7))
    assert_within(h.evaluate(s)[0, 0], ref, evaluate_bound(h, s) + 16 * EPS * abs(ref), "zpk")


def test_evaluate_at_pole():
    s = System([[0.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["u"], outputs=["y"])
    with pytest.raises(ValidationError, match="is a pole"):
        s.evaluate(0.0)
    assert np.isinf(s.evaluate(0.0, singular="inf")).all()


def test_replace_unknown_field(sys322):
    with pytest.raises(ValidationError, match="unknown fields"):
        sys322.replace(Q=1)
    with pytest.raises(ValidationError, match=r"sys\[outputs, inputs\]"):
        sys322["seat_az"]


def test_repr_and_equality(sys322):
    assert "n_states=3" in repr(sys322)
    assert sys322 == sys322.replace()
    assert sys322 != sys322.replace(name="other")


def test_badly_scaled_states_are_not_mistaken_for_poles():
    # a pressure-like state (1e12 entries) next to a position: s^2 + s + 1e3 in disguise;
    # the closed form 1e12 / (s^2 + s + 1e3) is the reference
    A = np.array([[0.0, 1e12], [-1e-9, -1.0]])
    s = System(A, [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]], inputs=["u"], outputs=["y"])
    # tolerance: the solve bound of the balanced realization that evaluate uses (unbalanced,
    # the normwise bound would be 1e12 times larger)
    for w in (858.0, 31.6, 0.1):
        ref = 1e12 / ((1j * w) ** 2 + 1j * w + 1e3)
        assert_within(s.evaluate(1j * w)[0, 0], ref, evaluate_bound(s, 1j * w) + 8 * EPS * abs(ref),
                      f"badly scaled at {w} rad/s")
    assert_within(s.dc_gain(), [[1e9]], evaluate_bound(s, 0.0), "badly scaled DC gain")


def test_a_rigid_body_pair_split_by_rounding_is_not_growing():
    # the Jordan pair at 0 of a free body whose stiffness rounded to 1e-14 beside a
    # 1e6 rad^2/s^2 mode: poles +-1e-7 rad/s, inside their rounding bound (kappa 5e6,
    # bound 4 rad/s): no growing mode, no warning. A resolved slow growing pole counts.
    import scipy.linalg

    from masst.core.system import unstable_warning

    stiff = [[0.0, 1.0], [-1e6, -10.0]]
    split = System(scipy.linalg.block_diag(stiff, [[0.0, 1.0], [1e-14, 0.0]]), np.ones((4, 1)),
                   np.ones((1, 4)), [[0.0]])
    # (+-sqrt(1e-14): the pair's own rounding is far below 1e-13 relative to its size here,
    # since the 2x2 block is exact and decoupled)
    assert split.poles().real.max() == pytest.approx(1e-7, rel=1e-6)
    assert split.unstable_poles().size == 0 and unstable_warning(split) is None
    slow = System(scipy.linalg.block_diag(stiff, [[1e-7]]), np.ones((3, 1)), np.ones((1, 3)),
                  [[0.0]])
    assert slow.unstable_poles().tolist() == pytest.approx([1e-7], rel=1e-6)
