"""The LAPACK drivers called without the GIL (masst.core.lapack) are SciPy's, bit for bit."""

import numpy as np
import pytest
import scipy.linalg

from masst.core import lapack as _lapack


def _cases():
    rng = np.random.default_rng(11)
    out = [rng.standard_normal((n, n)) for n in (1, 2, 3, 17, 64, 131)]
    jordan = np.diag(np.full(6, -0.5)) + np.diag(np.ones(5), 1)     # defective
    rigid = np.zeros((4, 4))
    rigid[0, 1] = rigid[2, 3] = 1.0                                 # rigid-body Jordan blocks
    osc = np.array([[0.0, 1.0], [-(2 * np.pi * 27.5) ** 2, -0.3]])  # a complex pair
    graded = rng.standard_normal((40, 40)) * np.logspace(-6, 6, 40)[:, None]
    return out + [jordan, rigid, osc, np.zeros((3, 3)), graded]


def _same(x, y):
    return x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()


@pytest.mark.parametrize("A", _cases(), ids=lambda A: f"n{A.shape[0]}")
def test_eigvals_are_scipys_bit_for_bit(A):
    assert _same(_lapack.eigvals(A), scipy.linalg.eigvals(A))
    assert _lapack._routine("dgeev", 14) is not None   # the GIL-free path was taken


@pytest.mark.parametrize("A", _cases(), ids=lambda A: f"n{A.shape[0]}")
def test_pencil_eigvals_are_scipys_bit_for_bit(A):
    n = A.shape[0]
    # the transmission-zero pencil's shape: a singular B (infinite eigenvalues), and a
    # row and column of zeros (0/0: nan)
    M = np.zeros((n + 2, n + 2))
    M[:n, :n], M[:n, n], M[n, :n] = A, 1.0, np.arange(1.0, n + 1)
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    with np.errstate(all="ignore"):
        ref = scipy.linalg.eigvals(M, N)
    assert np.isinf(ref).any() or np.isnan(ref).any()
    assert _same(_lapack.generalized_eigvals(M, N), ref)
    assert _same(_lapack.generalized_eigvals(A, np.eye(n)), scipy.linalg.eigvals(A, np.eye(n)))


@pytest.mark.parametrize("A", _cases(), ids=lambda A: f"n{A.shape[0]}")
def test_ordered_schur_is_scipys_bit_for_bit(A):
    def outside(re, im):
        return re * re + im * im > 0.25
    T0, Z0, sdim0 = scipy.linalg.schur(A, output="real", sort=outside)
    T, Z, sdim = _lapack.ordered_schur(A, outside)
    assert _same(T, T0) and _same(Z, Z0) and sdim == sdim0


def test_ordered_schur_raises_what_its_select_raises():
    def broken(re, im):
        raise ZeroDivisionError("select")
    with pytest.raises(ZeroDivisionError, match="select"):
        _lapack.ordered_schur(np.diag([1.0, 2.0]), broken)


def test_without_the_lapack_addresses_scipys_wrappers_are_used(monkeypatch):
    A = np.random.default_rng(12).standard_normal((9, 9))
    monkeypatch.setattr(_lapack, "_routine", lambda name, n_args: None)
    assert _same(_lapack.eigvals(A), scipy.linalg.eigvals(A))
    assert _same(_lapack.generalized_eigvals(A, np.eye(9)), scipy.linalg.eigvals(A, np.eye(9)))
    T, Z, sdim = _lapack.ordered_schur(A, lambda re, im: re > 0)
    T0, Z0, sdim0 = scipy.linalg.schur(A, output="real", sort=lambda re, im: re > 0)
    assert _same(T, T0) and _same(Z, Z0) and sdim == sdim0
    Ab, scale, info = _lapack.balance(A)
    Ab0, _, _, scale0, info0 = scipy.linalg.lapack.dgebal(A, scale=1, permute=0)
    assert _same(Ab, Ab0) and _same(scale, np.asarray(scale0)) and info == info0


def test_inputs_are_left_alone():
    A = np.asfortranarray(np.random.default_rng(13).standard_normal((12, 12)))
    before = A.copy()
    _lapack.eigvals(A)
    _lapack.generalized_eigvals(A, np.eye(12))
    _lapack.ordered_schur(A, lambda re, im: re > 0)
    _lapack.real_schur(A)
    _lapack.balance(A)
    _lapack.hessenberg(A)
    assert np.array_equal(A, before)


def _same_layout(x, y):
    return _same(x, y) and x.flags.f_contiguous == y.flags.f_contiguous


@pytest.mark.parametrize("A", _cases(), ids=lambda A: f"n{A.shape[0]}")
def test_schur_hessenberg_and_sylvester_are_scipys_bit_for_bit(A):
    T0, Z0 = scipy.linalg.schur(A, output="real")
    T, Z = _lapack.real_schur(A)
    assert _same_layout(T, T0) and _same_layout(Z, Z0)
    assert _lapack._routine("dgees", 15) is not None   # the GIL-free path was taken
    H0, Q0 = scipy.linalg.hessenberg(A, calc_q=True)
    H, Q = _lapack.hessenberg(A)
    assert _same_layout(H, H0) and _same_layout(Q, Q0)
    n = A.shape[0]
    b = np.diag(np.arange(1.0, 4.0)) * (1.0 + np.abs(A).max()) + 0.3   # spectra apart
    q = np.random.default_rng(n).standard_normal((n, 3))
    assert _same_layout(_lapack.solve_sylvester(A, b, q), scipy.linalg.solve_sylvester(A, b, q))


@pytest.mark.parametrize("A", _cases(), ids=lambda A: f"n{A.shape[0]}")
def test_balance_is_scipys_dgebal_bit_for_bit(A):
    Ab0, _, _, scale0, info0 = scipy.linalg.lapack.dgebal(A, scale=1, permute=0)
    Ab, scale, info = _lapack.balance(A)
    assert _same(Ab, Ab0) and _same(scale, np.asarray(scale0))
    assert info == info0 == 0 and _lapack._routine("dgebal", 8) is not None


def test_real_schur_of_a_larger_matrix_is_scipys_bit_for_bit():
    # past the blocking crossover of dgees' Hessenberg step (the sweep's 131-257 states)
    A = np.random.default_rng(7).standard_normal((257, 257))
    T0, Z0 = scipy.linalg.schur(A, output="real", check_finite=False)
    T, Z = _lapack.real_schur(A)
    assert _same_layout(T, T0) and _same_layout(Z, Z0)
