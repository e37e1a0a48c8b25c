"""Tests of the stability kernels: masst.stability._linalg and masst.stability._grid."""

import control as ct
import error_bounds as eb
import numpy as np
import pytest
import scipy.linalg

from masst.errors import AlgebraicLoopError
from masst.stability._grid import feature_grid, feature_range, refine_grid
from masst.stability._linalg import (
    HessenbergEvaluator,
    MinimalPart,
    at_origin,
    closed_loop_eigvals,
    closed_loop_matrix,
    minimal_part,
    transmission_zeros,
)


@pytest.fixture
def sys632():
    """6 states, 3 outputs, 2 inputs, seeded random."""
    rng = np.random.default_rng(11)
    return (rng.standard_normal((6, 6)), rng.standard_normal((6, 2)),
            rng.standard_normal((3, 6)), rng.standard_normal((3, 2)))


def test_hessenberg_batch_equals_dense_solve(sys632):
    A, B, C, D = sys632
    ev = HessenbergEvaluator(A, B, C, D)
    s = np.concatenate([1j * np.linspace(0, 30, 41), [0.3 - 2j, -1.0 + 5j]])
    out = ev(s)
    # reference: numpy dense solve per point; both backward stable, so they differ by at
    # most twice the solve's error bound at each point
    ref = np.stack([C @ np.linalg.solve(x * np.eye(6) - A, B) + D for x in s], axis=2)
    bound = 2 * eb.transfer_bound(A, B, C, s, D)
    eb.assert_within(out, ref, bound, "Hessenberg batch")
    eb.assert_within(ev.point(s[5]), ref[:, :, 5], bound[5], "Hessenberg point")


def test_hessenberg_at_a_pole_gives_non_finite():
    ev = HessenbergEvaluator([[0.0, 1.0], [-4.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    assert not np.isfinite(ev(np.array([2j]))).all()     # poles at +-2j
    assert not np.isfinite(ev.point(2j)).all()
    # 1 / (s^2 + 4) at s = j is 1/3: a backward-stable solve, within its bound
    A, b, c = np.array([[0.0, 1.0], [-4.0, 0.0]]), np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]])
    eb.assert_within(ev(np.array([1j]))[0, 0, 0], 1 / 3, eb.transfer_bound(A, b, c, 1j), "1/3")


def test_static_evaluator():
    ev = HessenbergEvaluator(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[2.5]])
    # no states: the response is D itself, exactly
    np.testing.assert_array_equal(ev(np.array([1j, 2j])), [[[2.5, 2.5]]])
    np.testing.assert_array_equal(ev.point(1j), [[2.5]])


def test_minimal_part_removes_known_modes():
    # modes -1 (controllable, observable), -2 (uncontrollable), -3 (unobservable), and a
    # Jordan pair at 0 that the output does not see (rigid body + integrator)
    A = np.diag([-1.0, -2.0, -3.0, 0.0, 0.0])
    A[3, 4] = 1.0
    B = np.array([[1.0], [0.0], [1.0], [0.0], [1.0]])
    C = np.array([[1.0, 1.0, 0.0, 0.0, 0.0]])
    rng = np.random.default_rng(2)
    T = np.linalg.qr(rng.standard_normal((5, 5)))[0] @ np.diag([1, 2, 0.5, 3, 1.5])
    Ti = np.linalg.inv(T)
    At, Bt, Ct = Ti @ A @ T, Ti @ B, C @ T
    mp = minimal_part(At, Bt, Ct, [[0.0]])
    # the two staircases and the removed blocks' eigensolver are each backward stable
    # (c n eps |A|): the parts are exact for At + E, |E| <= 3 c n eps |At|; the simple
    # eigenvalues move by Wilkinson's bound, the Jordan pair at 0 (Jordan basis Ti) by the
    # Kahan-Parlett-Jiang bound ~ sqrt(kappa(T) |E|)
    pert = 3 * eb.C_LAPACK * 5 * eb.EPS * np.linalg.norm(At, 2)
    lam, lam_bound = eb.eigenvalues_and_bounds(At, data_error=2 * pert / 3)
    simple = {v: lam_bound[np.argmin(np.abs(lam - v))] for v in (-1.0, -2.0, -3.0)}
    eb.assert_within(np.linalg.eigvals(mp.A), [-1.0], simple[-1.0], "controllable, observable")
    jordan = eb.jordan_eigenvalue_bound(np.linalg.cond(T), pert, 2)
    eb.assert_within(np.sort_complex(mp.fixed_modes), np.sort_complex([-3.0, -2.0, 0.0, 0.0]),
                     [simple[-3.0], simple[-2.0], jordan, jordan], "fixed modes")
    # the transfer function is unchanged: 1/(s + 1), to the perturbation E carried through
    # the full system plus the reduced part's own solve
    ev = HessenbergEvaluator(mp.A, mp.B, mp.C, mp.D)
    eb.assert_within(ev.point(2j)[0, 0], 1 / (2j + 1),
                     3 * eb.transfer_bound(At, Bt, Ct, 2j)
                     + eb.transfer_bound(mp.A, mp.B, mp.C, 2j), "1/(s + 1)")


def test_minimal_part_of_a_minimal_system_keeps_everything(sys632):
    A, B, C, D = sys632
    mp = minimal_part(A, B, C, D)
    assert mp.A.shape == (6, 6) and mp.fixed_modes.size == 0


def test_closed_loop_matrix_equals_python_control(sys632):
    A, B, C, D = sys632
    sq = (A, B[:, :2], C[:2], D[:2, :2])
    ref = ct.feedback(ct.ss(*sq), 0.7 * np.eye(2))   # u = r - 0.7 y
    Acl = closed_loop_matrix(*sq, gain=0.7)
    # both form A - g B (I + g D)^-1 C (a 2x2 solve, cond(W) c m eps, and two products) and
    # take eigenvalues backward stably: the sum of both Wilkinson bounds with that forming
    W = np.eye(2) + 0.7 * sq[3]
    forming = (eb.C_LAPACK * 6 * eb.EPS * (np.linalg.norm(A, 2) + 0.7 * np.linalg.cond(W)
               * np.linalg.norm(sq[1], 2) * np.linalg.norm(np.linalg.solve(W, sq[2]), 2)))
    lam, bound = eb.eigenvalues_and_bounds(Acl, data_error=forming)
    r, c, err = _matched_errors(np.linalg.eigvals(ref.A), lam)
    assert np.all(err <= 2 * bound[c]), (err / bound[c]).max()


def test_closed_loop_matrix_ill_posed():
    with pytest.raises(AlgebraicLoopError, match="ill-posed"):
        closed_loop_matrix([[-1.0]], [[1.0]], [[1.0]], [[-0.5]], gain=2.0)


def test_transmission_zeros_known():
    # (s + 2)(s + 5) / ((s + 1)(s + 3)(s + 4)): zeros -2, -5
    sys = ct.ss(ct.zpk([-2.0, -5.0], [-1.0, -3.0, -4.0], 3.0))
    z = transmission_zeros(sys.A, sys.B, sys.C, sys.D)
    finite = np.sort(z.real)
    # QZ of the pencil [[A, B], [C, D]] - z diag(I, 0) is backward stable; python-control's
    # realization of the (exact, integer) polynomials is one more orthogonal reduction of
    # the same size: twice the pencil bound of each finite zero
    n = sys.A.shape[0]
    Mp = np.block([[sys.A, sys.B], [sys.C, sys.D]])
    Np = np.zeros_like(Mp)
    Np[:n, :n] = np.eye(n)
    lam, bound = eb.pencil_eigenvalues_and_bounds(Mp, Np)
    near = [np.argmin(np.abs(lam - v)) for v in (-5.0, -2.0)]
    assert z.size == 2 and np.array_equal(z.imag, [0.0, 0.0])
    eb.assert_within(finite, [-5.0, -2.0], 2 * bound[near], "zeros")


def test_feature_grid_clusters_around_light_poles():
    lam = np.array([-0.01 + 10.0j])
    lo, hi = feature_range(lam)
    # two decades either side of |lambda| = hypot(0.01, 10): |.| (within an ulp of hypot,
    # numpy's complex abs is not always the same routine), 10^-2 and the product
    mag = np.hypot(0.01, 10.0)
    eb.assert_within([lo, hi], [mag / 100, mag * 100], eb.gamma(4) * np.array([mag / 100, mag * 100]),
                     "feature range")
    g = feature_grid(lam, lo, hi)
    near = g[np.abs(g - 10.0) <= 0.01]       # within one half-power bandwidth
    assert near.size >= 10
    assert np.all(np.diff(g) > 0)
    assert feature_grid(lam, lo, hi, include_zero=True)[0] == 0.0
    assert feature_range(np.zeros(0)) == (1e-2, 1e2)


def test_refine_grid_resolves_the_phase():
    # a pure delay e^{-jw}: phase -w rad; 5 deg steps need about 2pi/0.087 points per 2pi
    w0 = np.linspace(0.0, 20.0, 5)

    def evaluate(w):
        return np.exp(-1j * np.asarray(w))

    w, v = refine_grid(w0, evaluate(w0), evaluate, lambda x: x)
    # the same operations as refine_grid's own phase test: bit-equal, so no margin
    steps = np.abs(np.angle(v[1:] / v[:-1], deg=True))
    assert steps.max() <= 5.0
    # each value is evaluate() at its own frequency (complex exp is elementwise)
    np.testing.assert_array_equal(v, evaluate(w))


def test_rigid_body_jordan_pair_leaves_exactly():
    # a loop (1/(s + 1)^3, critical gain 8) plus a rigid-body position and rate that the
    # input drives but no output sees, scaled by 1e6 so that rounding in an orthogonal
    # staircase would split the Jordan pair at 0 into poles around the origin
    from masst import System
    from masst.stability import critical_gains

    core = System.from_zpk([], [-1.0, -1.0, -1.0], 1.0, inputs=["e"], outputs=["y"])
    n = core.n_states
    A = np.zeros((n + 2, n + 2))
    A[:n, :n] = core.A
    A[n, n + 1] = 1.0                       # position' = rate
    A[n + 1, :n] = 1e6 * core.C[0]          # rate' driven by the loop's states
    B = np.vstack([core.B, [[0.0], [1e6]]])
    C = np.hstack([core.C, [[0.0, 0.0]]])
    mp = minimal_part(A, B, C, core.D)
    assert mp.A.shape == (n, n)
    assert np.array_equal(mp.fixed_modes, np.zeros(2, dtype=complex))   # exactly, no split
    loop = System(A, B, C, core.D, inputs=["e"], outputs=["y"])
    cg = critical_gains(loop, (1e-3, 1e3))
    # the structural removal is exact (no rounding), so the critical gain's bound is that of
    # the minimal part by either route critical_gains may take
    d_k = max(eb.critical_gain_routes_bound(mp.A, mp.B, mp.C, 8.0, mp.D, route=r)[0]
              for r in ("crossing", "abscissa"))
    assert cg.stable_at_low_end
    eb.assert_within(cg.critical_gain, 8.0, d_k, "critical gain")


def _matched_errors(got, ref):
    """|got - ref| per eigenvalue after an optimal one-to-one matching."""
    from scipy.optimize import linear_sum_assignment

    r, c = linear_sum_assignment(np.abs(got[:, None] - ref[None, :]))
    return r, c, np.abs(got[r] - ref[c])


def _eig_bound(A):
    """First-order bound of a backward-stable eigensolver: ``kappa_i n eps |A|_F`` per
    eigenvalue, ``kappa_i = 1 / |y_i^H x_i|`` (unit left and right eigenvectors)."""
    import scipy.linalg

    w, vl, vr = scipy.linalg.eig(A, left=True, right=True)
    kappa = 1.0 / np.abs(np.sum(vl.conj() * vr, axis=0))
    return w, kappa * A.shape[0] * np.finfo(float).eps * np.linalg.norm(A)


def test_hessenberg_eigvals_agree_with_the_general_driver():
    """Closed loops of a single-output minimal part are lower Hessenberg; their eigenvalues
    by QR on the Hessenberg form agree with LAPACK's dgeev (through scipy) within the sum
    of both solvers' first-order error bounds."""
    from masst.stability._eig import hessenberg_eigvals
    from masst.stability._linalg import closed_loop_eigvals

    rng = np.random.default_rng(5)
    n = 90   # above LAPACK's small-matrix switch (75): the multishift QR with deflation
    A = rng.standard_normal((n, n)) - 3.0 * np.eye(n)
    B, C = rng.standard_normal((n, 1)), rng.standard_normal((1, n))
    mp = minimal_part(A, B, C, [[0.0]])
    assert mp.lower_hessenberg and mp.A.shape == (n, n)
    for gain in (0.0, 0.3, 2.0):
        Acl = closed_loop_matrix(mp.A, mp.B, mp.C, mp.D, gain)
        ref, bound = _eig_bound(Acl)
        r, c, err = _matched_errors(closed_loop_eigvals(mp, gain), ref)
        # the Hessenberg route drops the entries above the superdiagonal (rounding residue
        # of C times B): a perturbation of their norm, carried by kappa_i
        dropped = np.linalg.norm(np.triu(Acl, 2), 2)
        assert np.all(err <= 2 * bound[c] + bound[c] / (n * eb.EPS * np.linalg.norm(Acl))
                      * dropped), gain
    # a companion matrix (upper Hessenberg): roots of (s + 1)(s + 2)(s + 3)
    H = np.array([[-6.0, -11.0, -6.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    lam, bound = eb.eigenvalues_and_bounds(H)
    eb.assert_within(np.sort(hessenberg_eigvals(H).real), [-3.0, -2.0, -1.0],
                     bound[np.argsort(lam.real)], "companion roots")
    assert hessenberg_eigvals(np.zeros((0, 0))).size == 0


def test_several_outputs_keep_the_general_driver(sys632):
    from masst.stability._linalg import closed_loop_eigvals

    A, B, C, D = sys632
    mp = minimal_part(A, B[:, :1], C[:1], D[:1, :1])
    assert mp.lower_hessenberg
    mp2 = minimal_part(A, B, C[:2], D[:2])
    assert not mp2.lower_hessenberg
    # at gain 0 the closed loop is A - 0 B W^-1 C = A exactly, and the general driver is
    # scipy's dgeev: bit-equal
    np.testing.assert_array_equal(closed_loop_eigvals(mp2, 0.0), scipy.linalg.eigvals(mp2.A))


def _part(A):
    n = A.shape[0]
    return MinimalPart(A, np.ones((n, 1)), np.ones((1, n)), np.zeros((1, 1)),
                       np.zeros(0, dtype=complex))


def test_a_rigid_body_pair_split_by_rounding_is_at_the_origin():
    # [[0, 1], [e, 0]]: the Jordan pair at 0 with the perturbation e = 1e-14 of a stiffness
    # rounded next to a 1e6 rad^2/s^2 mode: eigenvalues +-1e-7 with kappa = 1/(2 sqrt(e))
    # = 5e6, so Wilkinson's bound kappa n eps |A|_F = 4.4 rad/s holds the origin
    stiff = np.array([[0.0, 1.0], [-1e6, -10.0]])
    A = scipy.linalg.block_diag(stiff, [[0.0, 1.0], [1e-14, 0.0]])
    mp = _part(A)
    ev = closed_loop_eigvals(mp, 0.0)
    mask = at_origin(mp, 0.0, ev)
    # the right half-plane one is marked (its partner -1e-7 is stable either way)
    # the pair decouples exactly (a zero subdiagonal: QR deflates there), and LAPACK's
    # 2x2 standardisation (dlanv2) returns sqrt(b c) in a few roundings
    eb.assert_within(ev[mask], [1e-7], eb.gamma(8) * 1e-7, "split pair")
    assert not mask[np.abs(ev) > 1.0].any()    # the stiff mode is not touched
    # a slow unstable pole that the computation resolves (kappa = 1: bound 7e-10) counts
    lone = _part(scipy.linalg.block_diag(stiff, [[1e-7]]))
    ev = closed_loop_eigvals(lone, 0.0)
    # a deflated 1x1 block's eigenvalue is its entry (balancing scales by powers of 2)
    assert not at_origin(lone, 0.0, ev).any() and ev.real.max() == 1e-7
    # nothing in the right half-plane: nothing to decide (and no eigenvectors computed)
    stable = _part(scipy.linalg.block_diag(stiff, [[-1e-7]]))
    assert not at_origin(stable, 0.0, closed_loop_eigvals(stable, 0.0)).any()
