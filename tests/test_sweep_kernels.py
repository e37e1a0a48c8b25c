"""Tests of masst.sweep._kernels: each kernel against NumPy and against its .py_func.

References: dense complex solves with numpy.linalg.solve (closed-form linear
algebra), scipy.linalg.schur/rsf2csf (LAPACK) and the defining identities of
each factorization. Sizes are tiny so that the .py_func (plain Python) runs fast.
"""

import error_bounds as eb
import numpy as np
import pytest
import scipy.linalg

from masst.sweep import _kernels

RNG_SEED = 20240611


def _solve(A, B, C, D, s):
    """Reference ``C (sI - A)^-1 B + D`` per s, (p, m, N)."""
    n = A.shape[0]
    return np.stack([C @ np.linalg.solve(x * np.eye(n) - A, B) + D for x in s], axis=-1)


@pytest.fixture
def sys433():
    """4 states, 3 outputs, 3 inputs (seeded), stable, with a complex pole pair."""
    rng = np.random.default_rng(RNG_SEED)
    A = rng.standard_normal((4, 4)) - 2 * np.eye(4)
    A[0, 1], A[1, 0] = 3.0, -3.0
    return A, rng.standard_normal((4, 3)), rng.standard_normal((3, 4)), rng.standard_normal((3, 3))


S5 = 1j * np.array([0.0, 0.3, 1.0, 2.7, 11.0])


@pytest.mark.parametrize("compiled", [True, False])
def test_schur_sweep(sys433, compiled):
    A, B, C, D = sys433
    T, Z = scipy.linalg.schur(A)
    blk = np.zeros(4, np.int64)
    blk[1:][np.diag(T, -1) != 0] = 2
    assert (blk == 2).any()                       # a 2x2 block is exercised
    out = np.empty((3, 3, S5.size), complex)
    fn = _kernels.schur_sweep if compiled else _kernels.schur_sweep.py_func
    fn(np.ascontiguousarray(T), blk, Z.T @ B, C @ Z, D, S5.real.copy(), S5.imag.copy(), 2, out)
    # reference: dense solve; chunk=2 splits the 5 frequencies unevenly. Both solves are
    # backward stable: they differ by at most twice the solve bound
    eb.assert_within(out, _solve(A, B, C, D, S5), 2 * eb.transfer_bound(A, B, C, S5, D), "schur")


@pytest.mark.parametrize("compiled", [True, False])
def test_eig_sweep(sys433, compiled):
    A, B, C, D = sys433
    lam, V = np.linalg.eig(A)
    R = ((C @ V).T[:, :, None] * np.linalg.solve(V, B)[:, None, :]).reshape(4, 9)
    out = np.empty((9, S5.size), complex)
    fn = _kernels.eig_sweep if compiled else _kernels.eig_sweep.py_func
    fn(lam.real.copy(), lam.imag.copy(), R.real.copy(), R.imag.copy(), D.reshape(-1).copy(),
       S5.real.copy(), S5.imag.copy(), 3, out)
    # reference: dense solve; the pole-residue sum errs by the eigenvector condition
    eb.assert_within(out.reshape(3, 3, -1), _solve(A, B, C, D, S5),
                     eb.eig_transfer_bound(A, B, C, S5, D) + eb.transfer_bound(A, B, C, S5, D),
                     "eig")


@pytest.mark.parametrize("compiled", [True, False])
def test_modal2_sweep(compiled):
    # two modes: (N2 s^2 + N1 s + N0) / (s^2 + g s + w2), closed form per entry
    w2 = np.array([4.0, 25.0])
    g = np.array([0.1, 0.5])
    rng = np.random.default_rng(RNG_SEED)
    N0, N1, N2 = (rng.standard_normal((2, 6)) for _ in range(3))
    D = rng.standard_normal(6)
    out = np.empty((6, S5.size), complex)
    fn = _kernels.modal2_sweep if compiled else _kernels.modal2_sweep.py_func
    fn(w2, g, N0, N1, N2, D, S5.real.copy(), S5.imag.copy(), 2, out)
    s = S5[None, None, :]
    ref = D[:, None] + sum((N2[k][:, None] * s[0] ** 2 + N1[k][:, None] * s[0] + N0[k][:, None])
                           / (s[0] ** 2 + g[k] * s[0] + w2[k]) for k in range(2))
    np.testing.assert_allclose(out, ref, rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("transposed", [False, True])
def test_hessenberg_sweep(sys433, compiled, transposed):
    A, B, C, D = sys433
    H, Q = scipy.linalg.hessenberg(A, calc_q=True)
    H = np.ascontiguousarray(np.triu(H, -1))
    L, R, Dk = C @ Q, Q.T @ B, D
    if transposed:                                # the flipped-transpose form used for p > m
        H, L, R, Dk = H[::-1, ::-1].T.copy(), (Q.T @ B)[::-1].T.copy(), (C @ Q)[:, ::-1].T.copy(), D.T.copy()
    # large s exercises the no-swap branch, small s the row-swap branch
    s = 1j * np.array([0.0, 0.05, 1.0, 40.0, 1e3])
    out = np.empty((3, 3, s.size), complex)
    piv = np.empty(s.size)
    fn = _kernels.hessenberg_sweep if compiled else _kernels.hessenberg_sweep.py_func
    fn(H, np.ascontiguousarray(L), np.ascontiguousarray(R), np.ascontiguousarray(Dk),
       s.real.copy(), s.imag.copy(), 2, out, piv)
    ref = _solve(A, B, C, D, s)
    if transposed:
        ref = ref.transpose(1, 0, 2)
    eb.assert_within(out, ref, 2 * eb.transfer_bound(A, B, C, s, D), "hessenberg")
    # the smallest pivot is positive (nonsingular) and at most the smallest |diag| bound
    assert np.all(piv > 0) and np.all(np.isfinite(piv))


def test_hessenberg_sweep_singular_pivot():
    # s = 0 on A = [[0, 1], [0, 0]] (double rigid-body root): some pivot is exactly 0
    H = np.array([[0.0, 1.0], [0.0, 0.0]])
    out = np.empty((1, 1, 1), complex)
    piv = np.empty(1)
    with np.errstate(all="ignore"):
        _kernels.hessenberg_sweep.py_func(H, np.ones((1, 2)), np.ones((2, 1)), np.zeros((1, 1)),
                                          np.zeros(1), np.zeros(1), 8, out, piv)
    assert piv[0] == 0.0


@pytest.mark.parametrize("compiled", [True, False])
def test_real_to_complex_schur(sys433, compiled):
    A = sys433[0]
    T, Z = scipy.linalg.schur(A)
    Ttr = np.empty((4, 4))
    Tti = np.empty((4, 4))
    rot = np.empty((4, 2), complex)
    fn = _kernels.real_to_complex_schur if compiled else _kernels.real_to_complex_schur.py_func
    fn(np.ascontiguousarray(T), Ttr, Tti, rot)
    Tc = Ttr + 1j * Tti
    G = np.eye(4, dtype=complex)
    for k in np.flatnonzero(np.diag(T, -1) != 0):
        x1, x2 = rot[k]
        G[k:k + 2, k:k + 2] = [[x1, -np.conj(x2)], [x2, np.conj(x1)]]
    # identities: G unitary, Tc = G^H T G upper triangular, eigenvalues as LAPACK's
    np.testing.assert_allclose(G.conj().T @ G, np.eye(4), atol=1e-14)
    assert np.all(np.tril(Tc, -1) == 0)
    np.testing.assert_allclose(G.conj().T @ T @ G, Tc, atol=1e-13)
    np.testing.assert_allclose(np.sort_complex(np.diag(Tc)), np.sort_complex(np.linalg.eigvals(A)),
                               atol=1e-13)


def _eigvecs(T, compiled):
    Wt = np.empty(T.shape, complex)
    ks = np.arange(T.shape[0])
    if compiled:
        _kernels.triangular_eigenvectors(T.real.copy(), T.imag.copy(), Wt, ks)
        return Wt.T
    # the helper is compiled too; swap in its Python version for a pure-Python check
    orig = _kernels._eigenvector_block
    _kernels._eigenvector_block = orig.py_func
    try:
        _kernels.triangular_eigenvectors.py_func(T.real.copy(), T.imag.copy(), Wt, ks)
    finally:
        _kernels._eigenvector_block = orig
    return Wt.T


@pytest.mark.parametrize("compiled", [True, False])
def test_triangular_eigenvectors(compiled):
    # 37 > 2 blocks of 16 vectors, so block boundaries and the pairing are exercised
    rng = np.random.default_rng(RNG_SEED)
    T = np.triu(rng.standard_normal((37, 37)) + 1j * rng.standard_normal((37, 37)))
    T[np.diag_indices(37)] += 3 * np.arange(37)   # separated eigenvalues
    W = _eigvecs(T, compiled)
    # definition: T W = W diag(T), unit columns, upper triangular
    assert np.all(np.abs(T @ W - W * np.diag(T)[None, :]) <= eb.eig_residual_bound(T))
    np.testing.assert_allclose(np.linalg.norm(W, axis=0), 1.0, rtol=1e-14)
    assert np.all(np.tril(W, -1) == 0)
    assert np.linalg.cond(W) < 1e3


def test_triangular_eigenvectors_defective_stays_finite():
    # a Jordan block (repeated eigenvalue 2): the guard keeps the vectors finite and
    # nearly parallel, i.e. a huge condition number rather than inf/nan
    T = np.array([[2.0, 1.0, 0.0], [0.0, 2.0, 1.0], [0.0, 0.0, 2.0]], complex)
    W = _eigvecs(T, True)
    assert np.all(np.isfinite(W))
    assert np.linalg.cond(W) > 1e12


@pytest.mark.parametrize("compiled", [True, False])
def test_conjugate_partners(sys433, compiled):
    # from the eigenvector of lambda (row k), the partner row k+1 must make
    # Z G w_{k+1} = conj(Z G w_k), the eigenvector of conj(lambda) of the real A
    A = sys433[0]
    T, Z = scipy.linalg.schur(A)
    Tr, Ti, rot = np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 2), complex)
    _kernels.real_to_complex_schur(np.ascontiguousarray(T), Tr, Ti, rot)
    pairs = np.flatnonzero(np.diag(T, -1) != 0)
    Wt = np.empty((4, 4), complex)
    _kernels.triangular_eigenvectors(Tr, Ti, Wt, np.arange(4))
    full = Wt.copy()
    fn = _kernels.conjugate_partners if compiled else _kernels.conjugate_partners.py_func
    fn(Wt, rot, pairs)
    G = np.eye(4, dtype=complex)
    for k in pairs:
        x1, x2 = rot[k]
        G[k:k + 2, k:k + 2] = [[x1, -np.conj(x2)], [x2, np.conj(x1)]]
    V = Z @ G @ Wt.T
    np.testing.assert_allclose(V[:, pairs + 1], np.conj(V[:, pairs]), atol=1e-14)
    # and it is the same vector as the back substitution gives, up to a unit phase
    for k in pairs + 1:
        ph = np.vdot(Wt[k], full[k])
        np.testing.assert_allclose(abs(ph), 1.0, rtol=1e-12)
        np.testing.assert_allclose(Wt[k] * ph, full[k], atol=1e-12)


def test_hessenberg_points_is_the_sweep_on_one_thread():
    """A few frequencies go through the serial kernel: the same numbers, bit for bit."""
    from masst.sweep import _kernels

    rng = np.random.default_rng(0)
    n, q, r = 40, 6, 2
    H = np.triu(rng.standard_normal((n, n)), -1)
    L, R, D = rng.standard_normal((q, n)), rng.standard_normal((n, r)), rng.standard_normal((q, r))
    s = 1j * 2 * np.pi * np.array([0.5, 5.5, 27.5, 55.0, 3.3])
    sr, si = np.ascontiguousarray(s.real), np.ascontiguousarray(s.imag)
    out = [np.empty((q, r, s.size), complex) for _ in range(2)]
    piv = [np.empty(s.size) for _ in range(2)]
    _kernels.hessenberg_sweep(H, L, R, D, sr, si, 8, out[0], piv[0])
    _kernels.hessenberg_points(H, L, R, D, sr, si, out[1], piv[1])
    assert out[0].tobytes() == out[1].tobytes() and piv[0].tobytes() == piv[1].tobytes()


def test_serial_twins_are_the_parallel_kernels_bit_for_bit():
    """Each ``*_serial`` kernel (GIL released, one thread) gives the parallel kernel's
    numbers bit for bit: the same work items, in turn. Several chunks, uneven last one."""
    import threading

    import numba

    rng = np.random.default_rng(1)
    n, p, m, nf = 24, 3, 2, 37
    s = 1j * 2 * np.pi * np.geomspace(0.1, 50.0, nf)
    sr, si = np.ascontiguousarray(s.real), np.ascontiguousarray(s.imag)
    T, Z = scipy.linalg.schur(rng.standard_normal((n, n)) - 3 * np.eye(n))
    blk = np.zeros(n, np.int64)
    blk[1:][np.diag(T, -1) != 0] = 2
    B, C, D = rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))
    lr, li = rng.standard_normal(n) - 2.0, rng.standard_normal(n)
    Rr, Ri = rng.standard_normal((n, p * m)), rng.standard_normal((n, p * m))
    w2, g = rng.uniform(1, 100, n), rng.uniform(0.1, 2, n)
    N0, N1, N2 = (rng.standard_normal((n, p * m)) for _ in range(3))
    Tc = np.triu(rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n)))
    Tr, Ti = np.ascontiguousarray(Tc.real), np.ascontiguousarray(Tc.imag)
    ks = np.arange(0, n, 1, dtype=np.int64)
    cases = {
        "schur_sweep": (lambda: np.empty((p, m, nf), complex),
                        (np.ascontiguousarray(T), blk, Z.T @ B, C @ Z, D, sr, si, 8)),
        "eig_sweep": (lambda: np.empty((p * m, nf), complex),
                      (lr, li, Rr, Ri, D.reshape(-1).copy(), sr, si, 8)),
        "modal2_sweep": (lambda: np.empty((p * m, nf), complex),
                         (w2, g, N0, N1, N2, D.reshape(-1).copy(), sr, si, 8)),
        "triangular_eigenvectors": (lambda: np.zeros((n, n), complex), (Tr, Ti)),
    }
    for name, (alloc, args) in cases.items():
        outs = [alloc(), alloc()]
        extra = (ks,) if name == "triangular_eigenvectors" else ()
        for fn, out in ((getattr(_kernels, name), outs[0]),
                        (getattr(_kernels, name + "_serial"), outs[1])):
            if name == "triangular_eigenvectors":
                fn(*args, out, *extra)
            else:
                fn(*args, out)
        assert outs[0].tobytes() == outs[1].tobytes(), name
    # the sweep paths take the twin where this thread runs numba on one thread
    from masst.sweep import _factors

    seen = {}

    def worker():
        numba.set_num_threads(1)
        seen["one"] = _factors.kernel("eig_sweep")

    t = threading.Thread(target=worker)
    t.start()
    t.join()
    assert seen["one"] is _kernels.eig_sweep_serial
    assert _factors.kernel("eig_sweep") is (_kernels.eig_sweep_serial if numba.get_num_threads() == 1
                                             else _kernels.eig_sweep)
