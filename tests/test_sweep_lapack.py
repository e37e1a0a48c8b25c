"""The real Schur form and the balancing called without the GIL are SciPy's, bit for bit."""

import numpy as np
import pytest
import scipy.linalg

from masst.sweep import _lapack


def _cases():
    rng = np.random.default_rng(7)
    out = [rng.standard_normal((n, n)) for n in (1, 2, 3, 17, 64, 131, 257)]
    jordan = np.diag(np.full(6, -0.5)) + np.diag(np.ones(5), 1)     # defective
    rigid = np.zeros((4, 4))
    rigid[0, 1] = rigid[2, 3] = 1.0                                 # rigid-body Jordan blocks
    osc = np.array([[0.0, 1.0], [-(2 * np.pi * 27.5) ** 2, -0.3]])  # a complex pair
    graded = rng.standard_normal((40, 40)) * np.logspace(-6, 6, 40)[:, None]
    return out + [jordan, rigid, osc, np.zeros((3, 3)), graded]


@pytest.mark.parametrize("A", _cases(), ids=lambda A: f"n{A.shape[0]}")
def test_real_schur_is_scipys_bit_for_bit(A):
    T0, Z0 = scipy.linalg.schur(A, output="real", check_finite=False)
    T, Z = _lapack.real_schur(A)
    assert T.tobytes() == T0.tobytes() and Z.tobytes() == Z0.tobytes()
    assert T.flags.f_contiguous == T0.flags.f_contiguous
    assert _lapack._dgees() is not None   # the GIL-free path was taken


def test_without_the_lapack_addresses_scipys_wrappers_are_used(monkeypatch):
    A = np.random.default_rng(8).standard_normal((9, 9))
    monkeypatch.setattr(_lapack, "_dgees", lambda: None)
    monkeypatch.setattr(_lapack, "_dgebal", lambda: None)
    T, Z = _lapack.real_schur(A)
    T0, Z0 = scipy.linalg.schur(A, output="real", check_finite=False)
    assert T.tobytes() == T0.tobytes() and Z.tobytes() == Z0.tobytes()
    Ab, scale, info = _lapack.balance(A)
    Ab0, _, _, scale0, info0 = scipy.linalg.lapack.dgebal(A, scale=1, permute=0)
    assert Ab.tobytes() == Ab0.tobytes() and scale.tobytes() == np.asarray(scale0).tobytes()


def test_real_schur_leaves_its_input_alone():
    A = np.asfortranarray(np.random.default_rng(9).standard_normal((12, 12)))
    before = A.copy()
    _lapack.real_schur(A)
    assert np.array_equal(A, before)


@pytest.mark.parametrize("A", _cases(), ids=lambda A: f"n{A.shape[0]}")
def test_balance_is_scipys_dgebal_bit_for_bit(A):
    Ab0, _, _, scale0, info0 = scipy.linalg.lapack.dgebal(A, scale=1, permute=0)
    Ab, scale, info = _lapack.balance(A)
    assert Ab.tobytes() == Ab0.tobytes() and scale.tobytes() == np.asarray(scale0).tobytes()
    assert info == info0 == 0 and _lapack._dgebal() is not None
