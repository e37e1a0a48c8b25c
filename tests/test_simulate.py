"""Time-domain simulation against closed forms, python-control and scipy's solve_ivp."""

from __future__ import annotations

import error_bounds
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from error_bounds import assert_within

from masst import System, simulate
from masst.errors import DimensionError, NameLookupError, NonFiniteError, ValidationError
from masst.timedomain import _kernels, prepare_simulation, time_segments


def _random_stable(n, m, p, seed):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A -= (np.linalg.eigvals(A).real.max() + 0.5) * np.eye(n)
    return System(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)),
                  rng.standard_normal((p, m)), name=f"random{n}")


def _modal_with_rigid(n_flex, n_rigid, seed, zeta=0.01):
    """Structure M q'' + C q' + K q = F in a random basis: rigid-body and light damping."""
    rng = np.random.default_rng(seed)
    nq = n_flex + n_rigid
    w = np.concatenate([np.zeros(n_rigid), 2 * np.pi * np.sort(rng.uniform(1.0, 40.0, n_flex))])
    Q, _ = np.linalg.qr(rng.standard_normal((nq, nq)))
    K = Q @ np.diag(w ** 2) @ Q.T
    C = Q @ np.diag(2 * zeta * w) @ Q.T
    A = np.block([[np.zeros((nq, nq)), np.eye(nq)], [-K, -C]])
    B = np.vstack([np.zeros((nq, 2)), rng.standard_normal((nq, 2))])
    Cout = np.vstack([np.hstack([np.eye(nq)[:2], np.zeros((2, nq))]),   # displacements
                      np.hstack([-K[:2], -C[:2]])])                      # accelerations
    D = np.vstack([np.zeros((2, 2)), B[nq:nq + 2]])
    return System(A, B, Cout, D, name="modal_rigid")


def _coordinates(plan):
    """masst's simulation coordinates ``x = T z`` (balancing scale times the parts' bases)."""
    return plan.scale[:, None] * np.hstack([p.R for p in plan.parts])


def _rel_err(y, ref):
    scale = np.abs(ref).max(axis=1)
    keep = scale > 0
    return float((np.abs(y - ref).max(axis=1)[keep] / scale[keep]).max())


def _solve_ivp(sys_, t, U, x0=None):
    """Independent reference: Radau (implicit, exact Jacobian) per step, rtol 1e-10,
    with the input interpolated linearly inside each step.

    Its tolerance is NOT a bound that the comparisons below could use: Radau's local
    tolerances carried by the stability factor of ``e^{A t}`` (Hairer, Norsett and Wanner,
    Solving Ordinary Differential Equations I, Sec. II.3) allow 1e-5 relative on these
    systems, while its error on a linear problem with linearly interpolated input is
    1e-14 (order 5, exact Jacobian). The ``1e-9`` relative checks of the discretisation
    (first-order hold vs continuous integration) are therefore empirical; the rounding of
    the recursion itself is checked against python-control to its bound."""
    A, B, C, D = (np.asarray(M) for M in (sys_.A, sys_.B, sys_.C, sys_.D))
    x = np.zeros(sys_.n_states) if x0 is None else np.asarray(x0, float)
    X = [x]
    for k in range(t.size - 1):
        t0, t1, u0, u1 = t[k], t[k + 1], U[:, k], U[:, k + 1]

        def f(tau, x, t0=t0, t1=t1, u0=u0, u1=u1):
            return A @ x + B @ (u0 + (tau - t0) / (t1 - t0) * (u1 - u0))

        scale = max(np.abs(x).max(), (t1 - t0) * np.abs(B @ np.vstack([u0, u1]).T).max(),
                    1e-30)
        sol = scipy.integrate.solve_ivp(f, (t0, t1), x, method="Radau", jac=A, rtol=1e-10,
                                        atol=1e-13 * scale)
        x = sol.y[:, -1]
        X.append(x)
    return C @ np.array(X).T + D @ U


def _control_and_bound(sys_, t, U, x0=None, plan=None):
    """python-control's forced response (expm of the augmented matrix, a recursion in the
    original coordinates) and the rounding bound of both recursions
    (:func:`error_bounds.discrete_simulation_bound`): masst's coordinates have the condition
    of ``diag(scale) [R_1 R_2 ...]``, control's exponential errs by about ``(1 + |A h|) eps``
    relative (scaling and squaring; Higham, "The scaling and squaring method for the matrix
    exponential revisited", SIAM J. Matrix Anal. Appl. 26, 2005)."""
    import control

    plan = plan or prepare_simulation(sys_)
    h = t[1] - t[0]
    res = control.forced_response(sys_.to_control(), T=t, U=U,
                                  X0=0 if x0 is None else x0, return_x=True)
    bound = error_bounds.discrete_simulation_bound(
        sys_.A, sys_.B, sys_.C, sys_.D, h, res.states, U, _coordinates(plan),
        exp_factor=1 + np.linalg.norm(np.asarray(sys_.A), 2) * h)
    return res.outputs, bound


@pytest.fixture(scope="module")
def reference_model():
    import masst

    return masst.load_assembly(masst.assemblies_dir() / "reference_helicopter.yaml").build()


@pytest.mark.parametrize("method", ["auto", "schur"])
def test_oscillator_closed_form(method):
    # 1-DOF m = 1 kg, k = 400 N/m, c = 2 N s/m under a unit force ramp f = t:
    # x(t) = (t - c/k)/k + exp(-t)(a cos wd t + b sin wd t), from rest
    osc = System([[0, 1], [-400.0, -2.0]], [[0], [1]], [[1, 0]], [[0]], inputs=["f"],
                 outputs=["x"], name="osc")
    t = np.linspace(0.0, 2.0, 501)
    r = simulate(osc, t, t, method=method)
    wd = np.sqrt(399.0)
    a = 2.0 / 400 ** 2
    b = (a * 1.0 - 1.0 / 400) / wd       # x'(0) = 0: -a + wd b + 1/k = 0
    exact = (t - 2.0 / 400) / 400 + np.exp(-t) * (a * np.cos(wd * t) + b * np.sin(wd * t))
    assert np.abs(r.get("x") - exact).max() <= 1e-12 * np.abs(exact).max()


def test_zero_hold_is_exact_for_piecewise_constant_input():
    lag = System([[-2.0]], [[2.0]], [[1.0]], [[0.0]], name="lag")
    t = np.arange(6) * 0.25
    u = np.array([1.0, 1.0, -1.0, -1.0, 0.0, 0.0])
    r = simulate(lag, t, u, hold="zero")
    bound = error_bounds.recursion_bound([[np.exp(-0.5)]], [[1 - np.exp(-0.5)]], 6, 1.0)
    x, ref = 0.0, [0.0]
    for k in range(5):                    # x_{k+1} = e^{-2h} x_k + (1 - e^{-2h}) u_k
        x = np.exp(-0.5) * x + (1 - np.exp(-0.5)) * u[k]
        ref.append(x)
    # each step's product and sum round: the recursion's bound (5e-15 after 5 steps; was 1e-15)
    assert_within(r.y[0], ref, bound, "zero hold")


@pytest.mark.parametrize("n, seed", [(12, 1), (30, 2)])
def test_random_stable_against_control_and_solve_ivp(n, seed):
    sys_ = _random_stable(n, 3, 4, seed)
    t = np.linspace(0.0, 2.0, 101)
    U = np.random.default_rng(seed).standard_normal((3, t.size))
    x0 = np.random.default_rng(seed + 10).standard_normal(n)
    r = simulate(sys_, t, U, x0=x0)
    ctl, d_ctl = _control_and_bound(sys_, t, U, x0)
    assert_within(r.y, ctl, d_ctl, "vs python-control")     # rounding of both recursions
    assert _rel_err(r.y, _solve_ivp(sys_, t, U, x0)) < 1e-9  # empirical (see _solve_ivp)
    assert r.method.startswith("modal")


def test_light_damping_with_rigid_body_modes():
    sys_ = _modal_with_rigid(8, 2, seed=3)
    plan = prepare_simulation(sys_)
    assert plan.method in ("modal+schur", "schur")      # Jordan blocks at 0
    t = np.linspace(0.0, 2.0, 401)
    U = np.random.default_rng(4).standard_normal((2, t.size))
    r = simulate(plan, t, U)
    # Not from a bound: the normwise rounding bound (discrete_simulation_bound) is 1e8 times
    # the error here (powers of Phi grow linearly on the Jordan blocks at 0); kept empirical.
    ctl, _ = _control_and_bound(sys_, t, U, plan=plan)
    assert _rel_err(r.y, ctl) < 1e-9
    assert _rel_err(r.y[:, :81], _solve_ivp(sys_, t[:81], U[:, :81])) < 1e-9
    r2 = simulate(sys_, t, U, method="schur")
    assert _rel_err(r2.y, ctl) < 1e-9


def test_reference_helicopter(reference_model):
    m = reference_model
    t = np.arange(257) / 1024.0
    rng = np.random.default_rng(5)
    U = np.zeros((m.n_inputs, t.size))
    U[0] = 2000 * np.cos(2 * np.pi * 27.5 * t) + 300 * rng.standard_normal(t.size)
    U[1] = 0.01 * rng.standard_normal(t.size)
    r = simulate(m, t, U)
    # Not from a bound: the normwise rounding bound is 1e16 times the error (physical state
    # units span many decades, and |x| is dominated by states the outputs hardly see).
    ctl, _ = _control_and_bound(m, t, U)
    assert _rel_err(r.y, ctl) < 1e-9
    assert _rel_err(r.y[:, :65], _solve_ivp(m, t[:65], U[:, :65])) < 1e-9


def test_non_uniform_grid_equals_uniform_pieces():
    sys_ = _random_stable(6, 2, 2, seed=7)
    t = np.concatenate([np.linspace(0, 1, 101), 1 + np.cumsum(np.full(40, 0.025)),
                        2 + np.cumsum(np.random.default_rng(1).uniform(0.001, 0.02, 30))])
    assert len(time_segments(t)) == 2 + 30
    U = np.vstack([np.sin(3 * t), np.cos(5 * t)])
    r = simulate(sys_, t, U)
    assert _rel_err(r.y, _solve_ivp(sys_, t, U)) < 1e-9          # empirical (see _solve_ivp)


def test_chunks_do_not_change_the_result():
    sys_ = _modal_with_rigid(5, 1, seed=8)
    t = np.linspace(0, 3, 3001)
    U = np.random.default_rng(2).standard_normal((2, t.size))
    a = simulate(sys_, t, U)
    b = simulate(sys_, t, U, chunk=7)
    # the numba recursion is the same per sample; only the BLAS product C X changes shape
    # (c k eps |C T| |z_k| per sample, k states), and the final state is the same product
    plan = prepare_simulation(sys_)
    CT = np.asarray(sys_.C) @ _coordinates(plan)
    states = System(sys_.A, sys_.B, np.eye(sys_.n_states), np.zeros((sys_.n_states, 2)))
    z = np.linalg.solve(_coordinates(plan), simulate(states, t, U).y)
    bound = 2 * error_bounds.C_LAPACK * sys_.n_states * error_bounds.EPS * (
        np.linalg.norm(CT, 2) * np.linalg.norm(z, axis=0))
    assert_within(b.y, a.y, bound, "chunked")
    np.testing.assert_array_equal(b.final_state, a.final_state)


def test_continuation_from_final_state():
    sys_ = _random_stable(5, 1, 1, seed=9)
    t = np.linspace(0, 2, 201)
    u = np.sin(4 * t)
    whole = simulate(sys_, t, u)
    first = simulate(sys_, t[:101], u[:101])
    second = simulate(sys_, t[100:], u[100:], x0=first.final_state)
    np.testing.assert_allclose(second.y[0], whole.y[0, 100:], rtol=0, atol=1e-13)


def test_mapping_inputs_and_output_selection():
    sys_ = _random_stable(4, 2, 3, seed=10).rename(inputs={"u0": "a", "u1": "b"})
    t = np.linspace(0, 1, 11)
    r = simulate(sys_, t, {"b": np.ones(11)}, outputs=["y2"])
    full = simulate(sys_, t, np.vstack([np.zeros(11), np.ones(11)]))
    assert r.held_zero == ("a",) and r.outputs == ("y2",)
    np.testing.assert_allclose(r.y[0], full.get("y2"), rtol=1e-13, atol=1e-15)


def test_static_system():
    g = System.gain([[2.0]], inputs=["u"], outputs=["y"])
    r = simulate(g, [0.0, 1.0, 2.0], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(r.y[0], [2.0, 4.0, 6.0])
    assert r.method.startswith("static")


def test_kernels_match_python():
    # states: 2 real modes, then 3 pairs as (first components, second components)
    rng = np.random.default_rng(11)
    n1, npair, m, L = 2, 3, 2, 30
    n = n1 + 2 * npair
    lam = rng.uniform(-0.9, 0.9, n1)
    p = rng.standard_normal((4, npair)) * 0.5
    G0t, G1t = rng.standard_normal((m, n)), rng.standard_normal((m, n))
    U = rng.standard_normal((m, L))
    x0 = rng.standard_normal(n)
    P = np.zeros((n, n))
    P[np.arange(n1), np.arange(n1)] = lam
    for q in range(npair):
        i, j = n1 + q, n1 + npair + q
        P[i, i], P[i, j], P[j, i], P[j, j] = p[:, q]
    ref = np.empty((L, n))
    ref[0] = x0
    for k in range(L - 1):
        ref[k + 1] = P @ ref[k] + G0t.T @ U[:, k] + G1t.T @ U[:, k + 1]
    for group in (1, 2, 64):
        a, b = np.empty((L, n)), np.empty((L, n))
        _kernels.modal_recursion(n1, lam, *p, G0t, G1t, U, x0, a, group)
        _kernels.modal_recursion.py_func(n1, lam, *p, G0t, G1t, U, x0, b, group)
        np.testing.assert_allclose(a, ref, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(b, ref, rtol=1e-13, atol=1e-13)
    Phi = np.triu(rng.standard_normal((5, 5)), -1)
    Phi[3, 2] = 0.0                                   # quasi-triangular: one 2x2 block at 3:5
    Phi[2, 1] = 0.0
    Y = rng.standard_normal((10, 5))
    c = Y.copy()
    _kernels.dense_recursion(Phi, c, 2, 5)
    d = Y.copy()
    _kernels.dense_recursion.py_func(Phi, d, 2, 5)
    np.testing.assert_allclose(d, c, rtol=1e-14, atol=1e-14)
    ref = Y.copy()
    for k in range(1, 10):
        ref[k, 2:] = Phi[2:, 2:] @ ref[k - 1, 2:] + Y[k, 2:]
    np.testing.assert_allclose(c, ref, rtol=1e-13, atol=1e-13)


def test_files_round_trip(tmp_path):
    from masst.io import load_timeseries
    from masst.timedomain import load_simulation, save_simulation

    sys_ = _random_stable(3, 1, 2, seed=12).replace(output_units=("m/s^2", "m/s^2"))
    r = simulate(sys_, np.arange(64) / 64.0, np.ones(64))
    back = load_simulation(save_simulation(r, tmp_path / "r.h5"))
    np.testing.assert_array_equal(back.y, r.y)
    np.testing.assert_array_equal(back.t, r.t)
    np.testing.assert_array_equal(back.final_state, r.final_state)
    assert (back.outputs, back.output_units, back.inputs, back.held_zero, back.hold, back.method,
            back.system_name) == (r.outputs, r.output_units, r.inputs, r.held_zero, r.hold,
                                  r.method, r.system_name)
    ts, = load_timeseries(save_simulation(r, tmp_path / "r.csv"))
    np.testing.assert_array_equal(ts.data.T, r.y)
    assert ts.fs_hz == pytest.approx(64.0)
    df = r.to_dataframe()
    assert list(df.columns) == list(r.outputs) and df.shape == (64, 2)


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(t=[0.0]), DimensionError, "at least 2 samples"),
    (dict(t=[0.0, 1.0, 1.0]), ValidationError, "increase strictly"),
    (dict(t=[0.0, np.nan]), NonFiniteError, "non-finite"),
    (dict(u=np.ones((2, 3))), DimensionError, r"should be \(1, 3\)"),
    (dict(u={"nope": np.ones(3)}), NameLookupError, "nope"),
    (dict(u=[1.0, np.inf, 0.0]), NonFiniteError, "sample 1"),
    (dict(x0=[1.0, 2.0]), DimensionError, "x0"),
    (dict(hold="cubic"), ValidationError, "hold"),
    (dict(method="magic"), ValidationError, "method"),
    (dict(chunk=0), ValidationError, "chunk"),
])
def test_bad_arguments(kwargs, exc, match):
    lag = System([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["u"], outputs=["y"], name="lag")
    args = dict(t=[0.0, 0.5, 1.0], u=[0.0, 1.0, 0.0])
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        simulate(lag, **args)


def test_modal_refused_for_a_defective_matrix():
    rigid = System([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]], name="mass")
    with pytest.raises(ValidationError, match="not applicable"):
        prepare_simulation(rigid, "modal")
    r = simulate(rigid, np.linspace(0, 1, 11), np.ones(11))        # x = t^2 / 2
    np.testing.assert_allclose(r.y[0], 0.5 * np.linspace(0, 1, 11) ** 2, rtol=1e-13, atol=1e-15)
