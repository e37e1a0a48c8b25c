"""Tests of masst.sweep.frequency_response / prepare / frequency_response_batch.

Independent references: python-control's ``StateSpace.__call__`` (slycot TB05AD,
Laub's Hessenberg method) and the per-frequency dense complex solve
(:func:`masst.sweep.frequency_response_reference`, numpy.linalg.solve). Errors
are measured norm-wise per frequency, ``max_f ||G - G_ref||_F / ||G_ref||_F``.
The issue asks for ~1e-10 relative; every model here is conditioned so that
backward-stable methods agree to ~1e-12, and the tolerance is 1e-10.
"""

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from threadpoolctl import threadpool_limits

from masst import Structure, System
from masst.errors import (
    DimensionError,
    NameLookupError,
    NonFiniteError,
    ValidationError,
)
from masst.sweep import (
    EIG_COND_MAX,
    FrequencyResponse,
    frequency_response,
    frequency_response_batch,
    frequency_response_reference,
    prepare,
)

GENERAL = ("auto", "eig", "schur", "hessenberg")


@pytest.fixture(autouse=True)
def one_blas_thread():
    # the 2 shared cores make multi-threaded BLAS in the references spin and crawl
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def rel_err(G, ref):
    num = np.linalg.norm((G - ref).reshape(-1, G.shape[-1]), axis=0)
    return float((num / np.linalg.norm(ref.reshape(-1, ref.shape[-1]), axis=0)).max())


def reference(sys, freq):
    return frequency_response_reference(sys.A, sys.B, sys.C, sys.D, 2 * np.pi * np.asarray(freq))


def control_response(sys, freq):
    # python-control with slycot (TB05AD); checked below that slycot is really used
    return control.ss(sys.A, sys.B, sys.C, sys.D)(2j * np.pi * np.asarray(freq))


def stable_system(n, m, p, seed, name="rand"):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A -= (np.linalg.eigvals(A).real.max() + rng.uniform(0.2, 2.0)) * np.eye(n)
    return System(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)),
                  rng.standard_normal((p, m)), name=name)


def modal_system(n, m, p, seed):
    """Lightly damped modes 0.5-60 Hz, 1-5 % damping, random orthogonal similarity."""
    rng = np.random.default_rng(seed)
    nm = n // 2
    w = 2 * np.pi * np.geomspace(0.5, 60.0, nm)
    zeta = rng.uniform(0.01, 0.05, nm)
    Ad = np.zeros((n, n))
    for k in range(nm):
        i = 2 * k
        # coordinates [q w, q']: [[0, w], [-w, -2 zeta w]], a well-scaled modal block
        Ad[i, i + 1], Ad[i + 1, i], Ad[i + 1, i + 1] = w[k], -w[k], -2 * zeta[k] * w[k]
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return System(Q @ Ad @ Q.T, Q @ rng.standard_normal((n, m)),
                  rng.standard_normal((p, n)) @ Q.T, np.zeros((p, m)), name=f"modal{n}")


def free_chain(nmass=3):
    """Masses 1, 2, 3... kg in a free-free chain (one rigid-body mode), dampers 0.4 N s/m."""
    M = np.diag(np.arange(1.0, nmass + 1))
    K = np.zeros((nmass, nmass))
    Cd = np.zeros((nmass, nmass))
    for i in range(nmass - 1):
        for X, v in ((K, 400.0), (Cd, 0.4)):
            X[i:i + 2, i:i + 2] += v * np.array([[1, -1], [-1, 1]])
    return Structure(M, Cd, K, dofs=[f"m{i}.z" for i in range(nmass)], name="chain")


def rigid_system(m, seed=3):
    """First-order chain with a rigid-body double root at 0, under a random similarity."""
    s = free_chain(4)
    sys = s.to_system(inputs=[f"m{i}.z:force" for i in range(m)],
                      outputs=["m0.z:acc", "m2.z:disp", "m1.z:vel"])
    rng = np.random.default_rng(seed)
    T = np.linalg.qr(rng.standard_normal((8, 8)))[0] @ np.diag(rng.uniform(0.5, 2.0, 8))
    return sys.transform(T)


def jordan_system(m, seed=4):
    """A 3x3 Jordan block at -1 plus a lightly damped pair, under a random similarity."""
    J = np.zeros((5, 5))
    J[:3, :3] = -np.eye(3) + np.diag([1.0, 1.0], 1)
    J[3:, 3:] = [[-0.05, 6.0], [-6.0, -0.05]]
    rng = np.random.default_rng(seed)
    S = rng.standard_normal((5, 5)) + 3 * np.eye(5)
    A = S @ J @ np.linalg.inv(S)
    return System(A, rng.standard_normal((5, m)), rng.standard_normal((3, 5)), np.zeros((3, m)),
                  name="jordan")


def test_slycot_is_used():
    # python-control silently falls back to NumPy without slycot; this reference needs TB05AD
    assert control.exception.slycot_check()
    sys = stable_system(4, 1, 1, 0)
    control.ss(sys.A, sys.B, sys.C, sys.D).slycot_laub(np.array([1j]))


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 10), m=st.integers(1, 4), p=st.integers(1, 4),
       seed=st.integers(0, 2 ** 31), method=st.sampled_from(GENERAL))
def test_random_stable_matches_control_and_solve(n, m, p, seed, method):
    sys = stable_system(n, m, p, seed)
    freq = np.random.default_rng(seed).uniform(0.0, 3.0, 7)
    fr = frequency_response(sys, freq, method=method)
    assert fr.response.shape == (p, m, 7)
    assert rel_err(fr.response, reference(sys, freq)) < 1e-10
    assert rel_err(fr.response, control_response(sys, freq)) < 1e-10


@pytest.mark.parametrize("m", [1, 2, 3, 4])
def test_lightly_damped_modal_200_states(m):
    sys = modal_system(200, m, 8, seed=m)
    # 24 frequencies including exact damped natural frequencies of some modes
    w = 2 * np.pi * np.geomspace(0.5, 60.0, 100)
    freq = np.concatenate([np.geomspace(0.1, 100, 16), w[::13] / (2 * np.pi)])
    ref = reference(sys, freq)
    assert rel_err(control_response(sys, freq), ref) < 1e-10   # the references agree
    for method in GENERAL:
        fr = frequency_response(sys, freq, method=method)
        assert rel_err(fr.response, ref) < 1e-10, method


@pytest.mark.slow
def test_lightly_damped_modal_800_states():
    # the size; 6 frequencies keep the dense references cheap
    sys = modal_system(800, 4, 8, seed=8)
    freq = np.array([0.1, 0.5, 3.0, 17.0, 60.0, 100.0])
    ref = reference(sys, freq)
    assert rel_err(control_response(sys, freq), ref) < 1e-10
    for method in ("eig", "schur"):
        fr = frequency_response(sys, freq, method=method)
        assert rel_err(fr.response, ref) < 1e-10, method
    sub = frequency_response(sys, freq, inputs=["u2"])   # auto (hessenberg: few frequencies)
    assert sub.method.startswith("hessenberg")
    assert rel_err(sub.response, ref[:, 2:3]) < 1e-10


@pytest.mark.parametrize("m", [1, 2, 3, 4])
def test_rigid_body_modes_split_off(m):
    # the Jordan block at 0 (rigid body in first order) is moved to a Schur block, the
    # flexible modes go to the pole-residue sum
    sys = rigid_system(m)
    freq = np.geomspace(0.05, 20.0, 60)          # enough frequencies to repay a Schur form
    fr = frequency_response(sys, freq)
    assert fr.method.startswith("eig+schur (2 clustered eigenvalues")
    ref = reference(sys, freq)
    assert rel_err(fr.response, ref) < 1e-10
    assert rel_err(fr.response, control_response(sys, freq)) < 1e-10
    for method in ("schur", "hessenberg"):
        assert rel_err(frequency_response(sys, freq, method=method).response, ref) < 1e-10


@pytest.mark.parametrize("m", [1, 2, 3, 4])
def test_jordan_block(m):
    sys = jordan_system(m)
    freq = np.r_[0.0, 6 / (2 * np.pi), np.geomspace(0.01, 10.0, 60)]
    fr = frequency_response(sys, freq)
    assert fr.method.startswith("eig+schur (3 clustered eigenvalues")
    ref = reference(sys, freq)
    assert rel_err(fr.response, ref) < 1e-10
    assert rel_err(fr.response, control_response(sys, freq)) < 1e-10
    for method in ("schur", "hessenberg"):
        assert rel_err(frequency_response(sys, freq, method=method).response, ref) < 1e-10


def test_ill_conditioned_eigenvectors_without_clusters_choose_schur():
    # distinct eigenvalues -1..-6, eigenvector matrix of condition 1e8: no cluster to split
    rng = np.random.default_rng(6)
    U, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    V, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    S = U @ np.diag(np.geomspace(1, 1e-8, 6)) @ V.T
    A = S @ np.diag(-np.arange(1.0, 7.0)) @ np.linalg.inv(S)
    sys = System(A, rng.standard_normal((6, 1)), rng.standard_normal((1, 6)), [[0.0]])
    fr = frequency_response(sys, np.geomspace(0.01, 10, 50))
    assert fr.method.startswith("schur (eigenvector condition") and "> 1e+05" in fr.method


def test_forced_eig_on_defective_model_is_reported():
    # eig is allowed when asked for, and the result says how ill-conditioned it was
    fr = frequency_response(jordan_system(1), [1.0], method="eig")
    cond = float(fr.method.split("condition ")[1].rstrip(")"))
    assert cond > EIG_COND_MAX


def test_well_conditioned_model_chooses_eig():
    fr = frequency_response(modal_system(40, 2, 3, seed=1), np.geomspace(0.1, 100, 300))
    assert fr.method.startswith("eig (eigenvector condition")


def test_few_frequencies_on_large_model_choose_hessenberg():
    fr = frequency_response(modal_system(200, 1, 2, seed=2), [1.0, 2.0])
    assert fr.method.startswith("hessenberg (cost model: 2 frequencies for 200 states")


@pytest.mark.parametrize("m, p", [(1, 3), (4, 2)])
def test_direct_points_match_the_references(m, p):
    # one LU of sI - A per frequency, with B (m <= p) or C^T (m > p) on the right
    sys = modal_system(60, m, p, seed=11)
    freq = np.array([0.7, 13.0, 47.5])
    fr = frequency_response(sys, freq, method="direct")
    assert fr.method == "direct (requested)"
    assert rel_err(fr.response, reference(sys, freq)) < 1e-10
    assert rel_err(fr.response, control_response(sys, freq)) < 1e-10
    # never chosen by auto, even for one frequency
    assert not frequency_response(sys, freq[:1]).method.startswith("direct")


def test_few_frequency_decomposition_is_shared_by_selections_of_one_model():
    # reference: a fresh decomposition of the same model (a copy of A), bit for bit
    import gc

    from masst.sweep import plan as sweep_plan

    sys = modal_system(150, 3, 4, seed=5)
    copy = sys.replace(A=np.array(sys.A))
    f = np.array([3.0, 7.5])
    made = []
    real = sweep_plan._factors.HessenbergFactors

    def counted(bal):
        made.append(bal)
        return real(bal)

    sweep_plan._factors.HessenbergFactors = counted
    try:
        first = [frequency_response(sys, f, inputs=[u]) for u in sys.inputs]
        fresh = [frequency_response(copy, f, inputs=[u]) for u in sys.inputs]
        assert len(made) == 2    # one per state matrix
        for a, b in zip(first, fresh, strict=True):
            assert a.method.startswith("hessenberg") and a.method == b.method
            assert a.response.tobytes() == b.response.tobytes()
        key = id(sys.A)
        assert key in sweep_plan._HESSENBERG
        del sys, first
        gc.collect()   # the decomposition goes with its matrix
        assert key not in sweep_plan._HESSENBERG
    finally:
        sweep_plan._factors.HessenbergFactors = real


def test_structure_first_order_form_chooses_modal2():
    sys = free_chain(4).to_system(inputs=["m0.z:force"], outputs=["m3.z:acc", "m1.z:disp"])
    freq = np.array([0.1, 1.0, 3.3, 10.0])
    fr = frequency_response(sys, freq)
    assert fr.method.startswith("modal2 (A = [[0, I], [-X, -Y]]")
    # the dampers of free_chain are stiffness-proportional (C = K / 1000): modal damping
    assert rel_err(fr.response, reference(sys, freq)) < 1e-10
    with pytest.raises(ValidationError, match="'modal2' not applicable: damping couples"):
        coupled = sys.replace(A=sys.A + np.diag(np.r_[np.zeros(4), 0.3, 0, 0, 0]))
        frequency_response(coupled, freq, method="modal2")


def test_rigid_body_at_zero_hz():
    sys = rigid_system(1)
    freq = np.array([0.0, 1.0])
    fr = frequency_response(sys, freq)
    assert fr.at_pole.tolist() == [True, False]
    assert np.all(np.isinf(fr.response[:, :, 0]))
    assert "1 frequencies at a pole set to inf" in fr.method
    assert np.all(np.isfinite(fr.response[:, :, 1]))
    for method in ("eig", "hessenberg", "direct"):
        assert frequency_response(sys, freq, method=method).at_pole.tolist() == [True, False]
    with pytest.raises(ValidationError, match=r"frequencies 0 Hz are poles.*at_pole='inf'"):
        frequency_response(sys, freq, at_pole="raise")


def test_modal2_rigid_body_limit_at_zero_hz():
    # second-order path: acceleration per force at 0 Hz is the exact rigid-body limit
    # 1 / total mass (closed form), the displacement is unbounded
    sys = free_chain(3).to_system(inputs=["m0.z:force"], outputs=["m2.z:acc", "m2.z:disp"])
    fr = frequency_response(sys, [0.0, 2.0])
    assert fr.method.startswith("modal2")
    assert fr.response[0, 0, 0] == pytest.approx(1.0 / 6.0, rel=1e-12)
    assert np.isinf(fr.response[1, 0, 0]) and fr.at_pole.tolist() == [True, False]


def test_undamped_mode_hit_exactly():
    # x'' + 4 x = u at omega = 2: a pole on the imaginary axis, in every path
    sys = System([[0, 1], [-4.0, 0]], [[0], [1]], [[1, 0]], [[0]], name="undamped")
    f = np.array([1.0 / np.pi, 1.0])
    for method in ("auto", "eig", "schur", "hessenberg", "direct"):
        fr = frequency_response(sys, f, method=method)
        assert fr.at_pole.tolist() == [True, False], method
        # closed form 1 / (4 - omega^2) at omega = 2 pi
        assert fr.response[0, 0, 1] == pytest.approx(1 / (4 - 4 * np.pi ** 2), rel=1e-12)


def test_static_system():
    g = System.gain([[2.0, -1.0]], inputs=["a", "b"], outputs=["y"], name="g")
    fr = frequency_response(g, [0.0, 5.0])
    assert fr.method == "static (no states)"
    np.testing.assert_array_equal(fr.response[0, :, 1], [2.0, -1.0])


def test_selection_and_metadata():
    sys = stable_system(3, 2, 2, 1).replace(inputs=["u1", "u2"], outputs=["y1", "y2"],
                                            output_units=["m", "m/s"], input_units="N")
    fr = frequency_response(sys, [0.5, 1.5], inputs=["u2"], outputs=["y2", "y1"])
    assert fr.inputs == ("u2",) and fr.outputs == ("y2", "y1")
    assert fr.output_units == ("m/s", "m") and fr.input_units == ("N",)
    assert fr.system_name == "rand"
    full = frequency_response(sys, [0.5, 1.5])
    np.testing.assert_allclose(fr.get("y1", "u2"), full.get("y1", "u2"), rtol=1e-13)


def test_plan_reuse_with_new_matrices():
    sys = modal_system(30, 2, 3, seed=5)
    freq = np.geomspace(0.2, 50, 60)
    rng = np.random.default_rng(0)
    B2, C2, D2 = rng.standard_normal((30, 2)), rng.standard_normal((3, 30)), np.ones((3, 2))
    for method in ("eig", "schur", "hessenberg", "direct"):
        plan = prepare(sys, method)
        fr = plan.evaluate(freq, B=B2, C=C2, D=D2)
        ref = reference(sys.replace(B=B2, C=C2, D=D2), freq)
        assert rel_err(fr.response, ref) < 1e-10, method
        assert plan.method == method
    rig = rigid_system(2)
    plan = prepare(rig)                          # eig+schur: two parts add up
    assert plan.method == "eig+schur"
    B3 = rng.standard_normal((8, 2))
    assert rel_err(plan.evaluate(freq, B=B3).response, reference(rig.replace(B=B3), freq)) < 1e-10
    plan = prepare(free_chain(3).to_system(inputs=["m0.z:force"], outputs=["m1.z:acc"]))
    assert plan.method == "modal2" and "modal2" in repr(plan)
    Bn = np.vstack([np.zeros((3, 1)), [[0.0], [0.5], [0.5]]])
    ref = reference(plan.system.replace(B=Bn), [0.7])
    assert rel_err(plan.evaluate([0.7], B=Bn).response, ref) < 1e-10


def test_batch_matches_single_sweeps():
    systems = [stable_system(4, 2, 3, s, name=f"v{s}") for s in range(3)]
    freq = [0.1, 1.0, 2.0]
    b = frequency_response_batch(systems, freq, outputs=["y0", "y2"])
    assert b.response.shape == (3, 2, 2, 3) and len(b) == 3
    for k, sys in enumerate(systems):
        single = frequency_response(sys, freq, outputs=["y0", "y2"])
        np.testing.assert_array_equal(b[k].response, single.response)
        assert b[k].system_name == f"v{k}" and b.methods[k] == single.method
    assert b.magnitude.shape == (3, 2, 2, 3)


@pytest.mark.parametrize("freq, exc, match", [
    ([-1.0, 1.0], ValidationError, "non-negative, found -1 Hz"),
    ([np.nan], NonFiniteError, "1 non-finite values"),
    ([], DimensionError, "non-empty 1-D array"),
    ([[1.0, 2.0]], DimensionError, r"shape \(1, 2\)"),
    (["a"], ValidationError, "freq_hz must be numbers"),
])
def test_bad_frequencies(freq, exc, match):
    with pytest.raises(exc, match=match):
        frequency_response(stable_system(2, 1, 1, 0), freq)


def test_error_paths():
    sys = stable_system(3, 1, 2, 0).replace(outputs=["seat_az", "eye_az"])
    with pytest.raises(ValidationError, match="method must be one of"):
        frequency_response(sys, [1.0], method="fast")
    with pytest.raises(ValidationError, match="at_pole must be one of"):
        frequency_response(sys, [1.0], at_pole="nan")
    with pytest.raises(NameLookupError, match="did you mean 'seat_az'"):
        frequency_response(sys, [1.0], outputs=["seat_ax"])
    with pytest.raises(ValidationError, match="needs a masst.System or Structure, found ndarray"):
        frequency_response(np.eye(2), [1.0])
    with pytest.raises(ValidationError, match="prepare needs a masst.System"):
        prepare("sys")
    plan = prepare(sys)
    with pytest.raises(DimensionError, match=r"B has shape \(2, 1\) but should be \(3, 1\)"):
        plan.evaluate([1.0], B=np.ones((2, 1)))
    with pytest.raises(NonFiniteError, match="D has non-finite"):
        plan.evaluate([1.0], D=[[np.inf], [0]])
    with pytest.raises(ValidationError, match="C must be a real matrix"):
        plan.evaluate([1.0], C="x")
    with pytest.raises(ValidationError, match="no systems given"):
        frequency_response_batch([], [1.0])
    with pytest.raises(ValidationError, match="item 1 is a str"):
        frequency_response_batch([sys, "x"], [1.0])
    other = sys.replace(outputs=["a", "b"])
    with pytest.raises(DimensionError, match="system 1 .* has inputs"):
        frequency_response_batch([sys, other], [1.0])


def test_result_type():
    fr = frequency_response(stable_system(2, 1, 1, 0), [1.0])
    assert isinstance(fr, FrequencyResponse)
    assert not fr.response.flags.writeable


def test_the_poles_of_every_model_a_batch_task_swept_are_kept(monkeypatch):
    # a batch task sweeps its models (up to 16 by default, more when asked), then works out
    # each one's indices and band modes: the poles of all of them stay (a few kB each)
    from masst.sweep import _factors, plan

    rng = np.random.default_rng(3)
    models = []
    for k in range(40):
        A = -np.eye(6) * (1.0 + k) + 0.1 * rng.standard_normal((6, 6))
        models.append(System(A, np.ones((6, 1)), np.ones((1, 6)), np.zeros((1, 1)),
                             inputs=["u"], outputs=["y"], name=f"m{k}"))
    frequency_response_batch(models, np.linspace(0.1, 10.0, 603), method="schur")
    calls = []
    real = _factors.real_schur
    monkeypatch.setattr(_factors, "real_schur", lambda bal: calls.append(1) or real(bal))
    for m in models:
        lam = plan.schur_poles(m.A)
        np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(np.linalg.eigvals(m.A)),
                                   rtol=1e-12)
    assert calls == []
