"""Tests of masst.interconnect and the series/feedback/append helpers."""

import control
import numpy as np
import pytest
from error_bounds import EPS, assert_within, eigenvalues_and_bounds, evaluate_bound, transfer_bound
from hypothesis import given, settings
from hypothesis import strategies as st

from masst import Structure, System, interconnect
from masst.core.interconnect import append, feedback, series
from masst.errors import (
    AlgebraicLoopError,
    ConnectionSpecError,
    DuplicateNameError,
    NameLookupError,
    UnitError,
    ValidationError,
)

S_POINTS = (0.0 + 0.5j, 0.3 + 2.0j, 10.0j, 1.0 + 0.0j)


def random_stable(rng, n, m, p, name, feedthrough=True, prefix=""):
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5 + rng.random()) * np.eye(n)
    D = rng.standard_normal((p, m)) if feedthrough else np.zeros((p, m))
    return System(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), D,
                  inputs=[f"{prefix}u{i}" for i in range(m)],
                  outputs=[f"{prefix}y{i}" for i in range(p)], name=name)


def test_feedback_equals_python_control_strictly_proper():
    rng = np.random.default_rng(1)
    P = random_stable(rng, 3, 1, 1, "P", feedthrough=False)
    K = random_stable(rng, 2, 1, 1, "K")
    ours = interconnect([P, K], [("P.y0", "K.u0"), ("-K.y0", "P.u0")],
                        inputs=[("r", "P.u0")], outputs=[("y", "P.y0")])
    ref = control.feedback(P.to_control(), K.to_control())
    # two realizations of one closed loop: both solve bounds, both eigenvalue bounds
    for s in S_POINTS:
        bound = evaluate_bound(ours, s) + transfer_bound(ref.A, ref.B, ref.C, s, ref.D)
        assert_within(ours.evaluate(s), ref(s).reshape(1, 1), bound, "feedback")
    lam, b_ours = eigenvalues_and_bounds(ours.A)
    _, b_ref = eigenvalues_and_bounds(ref.A)
    order = np.lexsort((lam.imag, lam.real))
    assert_within(np.sort_complex(ref.poles()), lam[order], b_ref.max() + b_ours[order],
                  "closed-loop poles")
    assert_within(np.sort_complex(ours.poles()), lam[order], b_ours[order], "poles")


def test_interconnect_equals_python_control_mimo():
    rng = np.random.default_rng(2)
    P = random_stable(rng, 4, 2, 2, "P", feedthrough=False)
    K = random_stable(rng, 2, 2, 2, "K")
    conns = [("P.y0", "K.u0"), ("P.y1", "K.u1"), ("-K.y0", "P.u0"), ("-K.y1", "P.u1")]
    ours = interconnect([P, K], conns, inputs=[("r0", "P.u0"), ("r1", "P.u1")],
                        outputs=[("z0", "P.y0"), ("z1", "P.y1"), ("c", "K.y0")])
    ref = control.interconnect(
        [P.to_control(), K.to_control()],
        connections=[["K.u0", "P.y0"], ["K.u1", "P.y1"], ["P.u0", "-K.y0"], ["P.u1", "-K.y1"]],
        inplist=["P.u0", "P.u1"], outlist=["P.y0", "P.y1", "K.y0"])
    for s in S_POINTS:
        bound = evaluate_bound(ours, s) + transfer_bound(ref.A, ref.B, ref.C, s, ref.D)
        assert_within(ours.evaluate(s), ref(s), bound, "interconnect")


def test_feedthrough_loop_solved_exactly_where_python_control_refuses():
    rng = np.random.default_rng(3)
    P = random_stable(rng, 3, 1, 1, "P")   # D != 0 on both sides: algebraic loop
    K = random_stable(rng, 2, 1, 1, "K")
    with pytest.raises(Exception, match="algebraic loop"):
        control.feedback(P.to_control(), K.to_control()).poles()
        control.interconnect([P.to_control(), K.to_control()],
                             connections=[["K.u0", "P.y0"], ["P.u0", "-K.y0"]],
                             inplist=["P.u0"], outlist=["P.y0"])
    ours = interconnect([P, K], [("P.y0", "K.u0"), ("-K.y0", "P.u0")],
                        inputs=[("r", "P.u0")], outputs=[("y", "P.y0")])
    for s in S_POINTS:
        # closed form y/r = G / (1 + G K) from the blocks' own responses
        g, k = P.evaluate(s)[0, 0], K.evaluate(s)[0, 0]
        dg, dk = evaluate_bound(P, s)[0], evaluate_bound(K, s)[0]
        q = abs(1 + g * k)
        d_ref = dg / q**2 + abs(g) ** 2 * dk / q**2 + 4 * EPS * abs(g) / q   # d(g / (1 + g k))
        assert_within(ours.evaluate(s)[0, 0], g / (1 + g * k), evaluate_bound(ours, s) + d_ref,
                      "feedthrough loop")


def test_structure_in_signal_graph_with_acceleration_feedback():
    # 1-DOF mass, force from a static gain on its own acceleration: f = -g a + r, so
    # (m + g) a + c v + k x = r, a loop through the acceleration feedthrough 1/m
    m, c, k, g = 2.0, 1.0, 50.0, 3.0
    body = Structure([[m]], [[c]], [[k]], dofs=["p.z"], name="body")
    gain = System.gain(g, inputs=["a"], outputs=["f"], input_units="m/s^2",
                       output_units="N", name="pilot")
    sys = interconnect([body, gain], [("body.p.z:acc", "pilot.a"), ("-pilot.f", "body.p.z:force")],
                       inputs=[("r", "body.p.z:force")], outputs=[("x", "body.p.z:disp")])
    for s in S_POINTS:
        ref = 1 / ((m + g) * s**2 + c * s + k)
        d_ref = 8 * EPS * ((m + g) * abs(s) ** 2 + c * abs(s) + k) * abs(ref) ** 2
        assert_within(sys.evaluate(s)[0, 0], ref, evaluate_bound(sys, s) + d_ref,
                      "acceleration feedback")


def test_singular_loop_names_signals():
    a = System.gain(1.0, inputs=["u"], outputs=["y"], name="a")
    b = System.gain(1.0, inputs=["u"], outputs=["y"], name="b")
    c = System.gain(2.0, inputs=["u"], outputs=["y"], name="c")
    with pytest.raises(AlgebraicLoopError, match=r"through the signals \['a.y', 'b.y'\]"):
        interconnect([a, b, c], [("a.y", "b.u"), ("b.y", "a.u"), ("a.y", "c.u")],
                     inputs=[("r", "c.u")], outputs=["c.y"])


def test_summing_junction_and_external_fanout():
    a = System.gain(2.0, inputs=["u"], outputs=["y"], name="a")
    b = System.gain(3.0, inputs=["u"], outputs=["y"], name="b")
    s = interconnect([a, b], [], inputs=[("r", ["a.u", "-b.u"])],
                     outputs=[("sum", ["a.y", "b.y"]), ("bu", "b.u")])
    np.testing.assert_array_equal(s.D, [[2.0 - 3.0], [-1.0]])


def test_reports_unconnected_and_unused():
    rng = np.random.default_rng(4)
    P = random_stable(rng, 2, 2, 2, "P")
    s, rep = interconnect([P], [], inputs=["P.u0"], outputs=["P.y0"], return_report=True)
    assert rep.unconnected_inputs == ("P.u1",) and rep.unused_outputs == ("P.y1",)
    assert s.metadata["unconnected_inputs"] == ["P.u1"]
    with pytest.raises(ConnectionSpecError, match=r"unconnected block inputs \['P.u1'\]"):
        interconnect([P], [], inputs=["P.u0"], outputs=["P.y0"], unconnected="raise")


@pytest.mark.parametrize("kwargs, exc, match", [
    ({"connections": [("P.y9", "K.u")]}, NameLookupError, "unknown output 'y9' in block 'P'"),
    ({"connections": [("Q.y", "K.u")]}, NameLookupError, "unknown block 'Q'.*known blocks: 'P', 'K', 'L'"),
    ({"connections": [("P.y", "K.v")]}, NameLookupError, "unknown input 'v' in block 'K'; known inputs: 'u'"),
    ({"connections": [("P.y", "K.u"), ("P.y", "K.u")]}, ConnectionSpecError, "given twice"),
    ({"connections": [("Py", "K.u")]}, ConnectionSpecError, "must be 'block.signal'"),
    ({"connections": ["P.y"]}, ConnectionSpecError, "pair"),
    ({"inputs": ["P.u", "K.u"], "outputs": ["P.y"]}, DuplicateNameError,
     r"external input names \['u'\] are used twice"),
    ({"connections": [("P.y", "L.u")]}, UnitError, r"'P.y' \[m/s\^2\] cannot drive 'L.u' \[N\]"),
])
def test_errors(kwargs, exc, match):
    P = System.gain(1.0, inputs=["u"], outputs=["y"], output_units="m/s^2", name="P")
    K = System.gain(1.0, inputs=["u"], outputs=["y"], name="K")
    L = System.gain(1.0, inputs=["u"], outputs=["y"], input_units="N", name="L")
    with pytest.raises(exc, match=match):
        interconnect([P, K, L], **kwargs)


def test_block_errors():
    P = System.gain(1.0, inputs=["u"], outputs=["y"], name="P")
    with pytest.raises(DuplicateNameError, match="duplicate block names"):
        interconnect([P, P])
    with pytest.raises(ValidationError, match="no systems"):
        interconnect([])
    with pytest.raises(ValidationError, match="must be System or Structure"):
        interconnect([P, np.eye(2)])


@st.composite
def stable_pair(draw):
    seed = draw(st.integers(0, 2**31 - 1))
    n1, n2 = draw(st.integers(1, 5)), draw(st.integers(1, 5))
    m = draw(st.integers(1, 3))
    rng = np.random.default_rng(seed)
    return (random_stable(rng, n1, m, m, "G1", prefix="a"),
            random_stable(rng, n2, m, m, "G2", prefix="b"))


@settings(max_examples=25, deadline=None)
@given(stable_pair())
def test_append_has_union_of_poles(pair):
    g1, g2 = pair
    both = append(g1, g2)
    ref = np.concatenate([g1.poles(), g2.poles()])
    # the block diagonal's eigenvalues are each block's: both Wilkinson bounds
    d = eigenvalues_and_bounds(g1.A)[1].max() + eigenvalues_and_bounds(g2.A)[1].max()
    d += eigenvalues_and_bounds(both.A)[1].max()
    assert_within(np.sort_complex(both.poles()), np.sort_complex(ref), d, "appended poles")


@settings(max_examples=25, deadline=None)
@given(stable_pair())
def test_series_and_feedback_identities(pair):
    g1, g2 = pair
    ser = series(g1, g2)
    fb = feedback(g1, g2)
    for s in (0.7j, 0.2 + 3.0j):
        G1, G2 = g1.evaluate(s), g2.evaluate(s)
        d1, d2 = evaluate_bound(g1, s)[0], evaluate_bound(g2, s)[0]
        n1, n2 = np.linalg.norm(G1, 2), np.linalg.norm(G2, 2)
        m = G1.shape[0]
        d12 = n2 * d1 + n1 * d2 + 2 * m * EPS * n1 * n2          # bound on G2 G1
        assert_within(ser.evaluate(s), G2 @ G1, evaluate_bound(ser, s) + d12, "series")
        eye = np.eye(m)
        if np.linalg.cond(eye + G2 @ G1) < 1e8:
            ref = G1 @ np.linalg.inv(eye + G2 @ G1)
            # d(G1 M^-1) = dG1 M^-1 - G1 M^-1 dM M^-1 (first order), plus the inverse's
            # own c m eps cond(M) and the product
            mi = np.linalg.norm(np.linalg.inv(eye + G2 @ G1), 2)
            d_ref = (d1 * mi + n1 * mi**2 * d12
                     + 10 * m * EPS * np.linalg.cond(eye + G2 @ G1) * np.linalg.norm(ref, 2))
            assert_within(fb.evaluate(s), ref, evaluate_bound(fb, s) + d_ref, "feedback")


def test_feedthrough_chain_without_loop_is_solved_by_products():
    """Pass-through blocks in series (no algebraic loop): (I - D E)^-1 by its finite
    Neumann series, equal to the LU solution and independent of the BLAS threads."""
    from masst.core.interconnect import _feedforward_inverse

    a = System([[-2.0]], [[1.0]], [[3.0]], [[0.5]], inputs=["u"], outputs=["y"], name="a")
    b = System.gain([[2.0]], inputs=["u"], outputs=["y"], name="b")
    c = System.gain([[-4.0]], inputs=["u"], outputs=["y"], name="c")
    sys = interconnect([a, b, c], [("a.y", "b.u"), ("b.y", "c.u")], inputs=[("w", ["a.u"])],
                       outputs=[("z", ["c.y"])])
    # z = -4 * 2 * (3 x + 0.5 w)
    np.testing.assert_array_equal(sys.C, [[-24.0]])
    np.testing.assert_array_equal(sys.D, [[-4.0]])
    N = np.array([[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [0.0, -2.0, 0.0]])
    # small dyadic entries: every operation of both is exact
    np.testing.assert_array_equal(_feedforward_inverse(N), np.linalg.inv(np.eye(3) - N))
    assert _feedforward_inverse(np.array([[0.0, 1.0], [0.5, 0.0]])) is None     # a loop
