"""Factorizations behind the sweep paths, and their per-frequency evaluation.

Each factor object holds what one decomposition of ``A`` leaves behind and
evaluates ``G(s) = C (sI - A)^-1 B + D`` for any ``B, C, D`` of the same
sizes, so that a changed input or output matrix costs no new decomposition.

Glossary
--------
n, m, p, N
    States, inputs, outputs, frequencies.
scale
    Diagonal balancing ``A_b = S^-1 A S`` (powers of 2, exact), ``S = diag(scale)``.
s
    Laplace variable ``j omega`` at each frequency, complex (N,).
"""

from __future__ import annotations

import numba
import numpy as np
import scipy.linalg

from ..core import lapack
from . import _kernels

EPS = np.finfo(float).eps


def _c(x, dtype=None) -> np.ndarray:
    """Writable C-contiguous array (read-only arrays are another numba type: recompiles)."""
    return np.require(x, dtype=dtype, requirements=["C", "W"])


def kernel(name: str):
    """The kernel ``name``, or its serial twin (GIL released) when this thread runs numba
    on one thread: the same arithmetic either way (tested bitwise)."""
    return getattr(_kernels, name + "_serial" if numba.get_num_threads() == 1 else name)


def freq_chunk(work_per_freq_bytes: int) -> int:
    """Frequencies per parallel work item so a chunk's workspace stays in L2 (~1 MB)."""
    c = int(2 ** np.floor(np.log2(max(1.0, 2 ** 20 / max(work_per_freq_bytes, 1)))))
    return int(min(64, max(8, c)))


def balance(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Diagonal balancing (no permutation): ``(A_b, scale)`` with ``A_b = S^-1 A S``.

    LAPACK dgebal with job 'S': the scale factors are powers of 2, so ``A_b``
    is exact.
    """
    Ab, scale, info = lapack.balance(A)   # the GIL released (masst.core.lapack)
    if info != 0:                                   # pragma: no cover - LAPACK argument error
        raise RuntimeError(f"dgebal failed with info={info}")
    return Ab, np.asarray(scale, dtype=float)


def singular_at_zero(A: np.ndarray) -> bool:
    """True when ``A`` is singular to working precision (``rcond <= n eps``)."""
    n = A.shape[0]
    lu, _, info = scipy.linalg.lapack.dgetrf(A)
    if info > 0:                                   # an exactly zero pivot
        return True
    anorm = np.abs(A).sum(axis=0).max()
    rcond, _ = scipy.linalg.lapack.dgecon(lu, anorm, norm="1")
    return bool(rcond <= n * EPS)


class StaticFactors:
    """No states: ``G = D`` at every frequency."""

    kind = "static"

    def __init__(self, n_inputs: int, n_outputs: int):
        self.m, self.p = n_inputs, n_outputs

    def evaluate(self, B, C, D, s):
        out = np.empty((self.p, self.m, s.size), dtype=complex)
        out[...] = np.asarray(D, dtype=float)[:, :, None]
        return out, np.zeros(s.size, bool)


class Balanced:
    """Balanced ``A`` and the pole tests shared by the first-order paths."""

    def __init__(self, A: np.ndarray, do_balance: bool = True):
        self.n = A.shape[0]
        if do_balance:
            self.Ab, self.scale = balance(A)
        else:
            self.Ab, self.scale = np.array(A, dtype=float), np.ones(self.n)
        self.anorm = float(np.abs(self.Ab).sum(axis=0).max(initial=0.0))
        self._zero_singular = None

    def balanced(self, B, C):
        """``S^-1 B`` and ``C S``."""
        return B / self.scale[:, None], C * self.scale[None, :]

    def zero_is_pole(self) -> bool:
        if self._zero_singular is None:
            self._zero_singular = singular_at_zero(self.Ab)
        return self._zero_singular

    def pole_mask(self, s: np.ndarray, lam: np.ndarray | None) -> np.ndarray:
        """Frequencies (``s = j omega``) where ``sI - A`` is singular to working precision."""
        mask = np.zeros(s.size, bool)
        zero = s == 0
        if np.any(zero) and self.zero_is_pole():
            mask |= zero
        if lam is not None and lam.size:
            # s = j omega: only eigenvalues within tol of the imaginary axis can be hit
            tol = self.n * EPS * max(self.anorm, 1.0)
            cand = lam[np.abs(lam.real) <= tol]
            if cand.size:
                near = np.abs(s[:, None] - cand[None, :]).min(axis=1) <= tol
                mask |= near & ~zero
        return mask


def real_schur(bal: Balanced) -> tuple[np.ndarray, np.ndarray]:
    """Real Schur form ``A_b = Z T Z^T`` (LAPACK dgees, the GIL released: the numbers of
    ``scipy.linalg.schur``, see :mod:`masst.core.lapack`)."""
    return lapack.real_schur(bal.Ab)


def block_starts(T: np.ndarray) -> np.ndarray:
    """``blk`` (n,) int: 2 on the second row of each 2x2 diagonal block, else 0."""
    blk = np.zeros(T.shape[0], dtype=np.int64)
    blk[1:][np.diag(T, -1) != 0] = 2
    return blk


def schur_eigenvalues(T: np.ndarray) -> np.ndarray:
    """Eigenvalues of a standardised real quasi-triangular ``T`` (complex (n,))."""
    lam = np.diag(T).astype(complex)
    k = np.flatnonzero(np.diag(T, -1) != 0)
    if k.size:
        a, b, c, d = T[k, k], T[k, k + 1], T[k + 1, k], T[k + 1, k + 1]
        mu = 0.5 * (a + d)
        nu = np.sqrt(np.maximum(-(0.25 * (a - d) ** 2 + b * c), 0.0))
        lam[k] = mu + 1j * nu
        lam[k + 1] = mu - 1j * nu
    return lam


class SchurPart:
    """``C R (sI - T)^-1 L B`` with ``T`` real quasi-triangular (k, k).

    ``R`` (n, k) and ``L`` (k, n) are the right and left bases of the invariant
    subspace (``R = Z``, ``L = Z^T`` for the whole Schur form).
    """

    kind = "schur"

    def __init__(self, T, R, L):
        self.T = _c(T, float)
        self.R, self.L = R, L
        self.blk = block_starts(self.T)
        self.lam = schur_eigenvalues(self.T)

    def response(self, Bb, Cb, D, s):
        Bz = _c(self.L @ Bb, float)
        Cz = _c(Cb @ self.R, float)
        m = Bz.shape[1]
        out = np.empty((Cz.shape[0], m, s.size), dtype=complex)
        kernel("schur_sweep")(self.T, self.blk, Bz, Cz, _c(D, float), _c(s.real), _c(s.imag),
                             freq_chunk(16 * self.T.shape[0] * m), out)
        return out


class EigPart:
    """Pole-residue form of ``C R (sI - T)^-1 L B`` from the real Schur block ``T``.

    One unitary rotation per 2x2 block (``G``, kept as the rotations) makes
    ``Tc = G^H T G`` upper triangular; its eigenvectors ``W`` (upper
    triangular, unit columns) give ``V = R G W``. With ``R`` orthonormal,
    ``cond(V) = cond(W)`` (LAPACK ztrcon estimate).
    """

    kind = "eig"

    def __init__(self, T, R, L):
        T = _c(T, float)
        n = T.shape[0]
        self.R, self.L = R, L
        Tr = np.empty((n, n))
        Ti = np.empty((n, n))
        self.rot = np.empty((n, 2), dtype=complex)
        _kernels.real_to_complex_schur(T, Tr, Ti, self.rot)
        self.pairs = np.flatnonzero(np.diag(T, -1) != 0)
        self.lam = np.diag(Tr) + 1j * np.diag(Ti)
        self.lam[self.pairs + 1] = np.conj(self.lam[self.pairs])   # exact partners
        Wt = np.empty((n, n), dtype=complex)
        ks = np.setdiff1d(np.arange(n, dtype=np.int64), self.pairs + 1)  # partners by conj
        kernel("triangular_eigenvectors")(Tr, Ti, Wt, ks)
        _kernels.conjugate_partners(Wt, self.rot, self.pairs)  # conj(lambda): conj(v)
        self.W = Wt.T                              # Fortran order, as LAPACK wants it
        # the kernel guards keep W finite; a NaN can only come from NaN input
        rcond = scipy.linalg.lapack.ztrcon(self.W, norm="1")[0]
        self.cond = float(np.inf if not rcond > 0 else 1.0 / rcond)

    def response(self, Bb, Cb, D, s):
        k = self.pairs
        x1, x2 = self.rot[k, 0], self.rot[k, 1]
        Bz = (self.L @ Bb).astype(complex)        # G^H (L B): rows k, k+1 of each pair
        r0, r1 = Bz[k].copy(), Bz[k + 1].copy()
        Bz[k] = np.conj(x1)[:, None] * r0 + np.conj(x2)[:, None] * r1
        Bz[k + 1] = -x2[:, None] * r0 + x1[:, None] * r1
        Cz = (Cb @ self.R).astype(complex)        # (C R) G: columns k, k+1
        c0, c1 = Cz[:, k].copy(), Cz[:, k + 1].copy()
        Cz[:, k] = c0 * x1 + c1 * x2
        Cz[:, k + 1] = -c0 * np.conj(x2) + c1 * np.conj(x1)
        Bt = scipy.linalg.solve_triangular(self.W, Bz, lower=False, check_finite=False)
        Ct = Cz @ self.W
        p, m = Ct.shape[0], Bt.shape[1]
        n = self.lam.size
        Rk = (Ct.T[:, :, None] * Bt[:, None, :]).reshape(n, p * m)
        out = np.empty((p * m, s.size), dtype=complex)
        kernel("eig_sweep")(_c(self.lam.real), _c(self.lam.imag), _c(Rk.real), _c(Rk.imag),
                           _c(D, float).reshape(-1), _c(s.real), _c(s.imag),
                           freq_chunk(16 * p * m), out)
        return out.reshape(p, m, s.size)


class FirstOrderFactors:
    """Balanced ``A`` and the parts (Schur blocks) whose responses add up to ``G``."""

    def __init__(self, bal: Balanced, parts: list, kind: str):
        self.bal, self.parts, self.kind = bal, parts, kind
        self.lam = np.concatenate([p.lam for p in parts])

    def evaluate(self, B, C, D, s):
        Bb, Cb = self.bal.balanced(B, C)
        out = self.parts[0].response(Bb, Cb, D, s)
        for part in self.parts[1:]:
            out += part.response(Bb, Cb, np.zeros_like(D), s)
        return out, self.bal.pole_mask(s, self.lam)


_HESSENBERG_CHUNK = 8   # frequencies per parallel work item of the Hessenberg sweep


class DirectFactors:
    """No decomposition of ``A``: one complex LU of ``sI - A_b`` per frequency (LAPACK).

    For a handful of frequencies (the N_b/rev points of a rotor-speed band): an LU with
    partial pivoting costs ``8/3 n^3`` real flops a frequency, a Hessenberg reduction
    with ``Q`` ``10/3 n^3`` plus its projections. Backward stable, like the Hessenberg
    LU: the computed ``X`` solves ``(sI - A_b + E) X = S^-1 B`` with
    ``|E| <= gamma_n |L| |U|``. The solve runs with the smaller of ``B`` and ``C^T``
    on the right.
    """

    kind = "direct"

    def __init__(self, bal: Balanced):
        self.bal = bal

    def evaluate(self, B, C, D, s):
        Bb, Cb = self.bal.balanced(B, C)
        D = np.asarray(D, dtype=float)
        p, m = D.shape
        n = self.bal.n
        out = np.zeros((p, m, s.size), dtype=complex)
        mask = self.bal.pole_mask(s, None)
        tol = n * EPS * max(self.bal.anorm, 1.0)
        minus_a = -np.asarray(self.bal.Ab, dtype=complex)
        diag = np.arange(n)
        getrf, getrs = scipy.linalg.lapack.zgetrf, scipy.linalg.lapack.zgetrs
        right = _c(Bb, complex) if m <= p else _c(Cb.T, complex)
        for k, sk in enumerate(s):
            M = minus_a.copy()
            M[diag, diag] += sk
            lu, piv, info = getrf(M, overwrite_a=True)
            if info > 0 or np.abs(np.diagonal(lu)).min() <= tol:
                mask[k] = True      # sI - A singular to working precision: a pole
                continue
            if m <= p:
                X, _ = getrs(lu, piv, right)
                out[:, :, k] = Cb @ X + D
            else:           # (sI - A)^T Y = C^T: G = Y^T B
                Y, _ = getrs(lu, piv, right, trans=1)
                out[:, :, k] = Y.T @ Bb + D
        return out, mask


class HessenbergFactors:
    """Hessenberg form ``A_b = Q H Q^T``; one Hessenberg LU per frequency."""

    kind = "hessenberg"

    def __init__(self, bal: Balanced):
        self.bal = bal
        H, self.Q = scipy.linalg.hessenberg(bal.Ab, calc_q=True, check_finite=False)
        self.H = _c(np.triu(H, -1))
        # the flipped transpose J H^T J is upper Hessenberg too (used when p > m)
        self.Hf = _c(self.H[::-1, ::-1].T)
        self.hnorm = float(np.abs(self.H).sum(axis=0).max(initial=0.0))

    def evaluate(self, B, C, D, s):
        Bb, Cb = self.bal.balanced(B, C)
        Bh = self.Q.T @ Bb
        Ch = Cb @ self.Q
        D = np.asarray(D, dtype=float)
        p, m = D.shape
        if p <= m:
            H, L, R, Dk = self.H, Ch, Bh, D
        else:
            H, L, R, Dk = self.Hf, Bh[::-1].T, Ch[:, ::-1].T, D.T
        q, r = L.shape[0], R.shape[1]
        out = np.empty((q, r, s.size), dtype=complex)
        pivmin = np.empty(s.size)
        args = (H, _c(L), _c(R), _c(Dk, float), _c(s.real), _c(s.imag))
        if s.size <= _HESSENBERG_CHUNK:
            # one chunk: the same arithmetic on this thread, without starting the
            # parallel workers (a few ms per call, far more on a loaded machine)
            _kernels.hessenberg_points(*args, out, pivmin)
        else:
            _kernels.hessenberg_sweep(*args, _HESSENBERG_CHUNK, out, pivmin)
        if p > m:
            out = _c(out.transpose(1, 0, 2))
        mask = self.bal.pole_mask(s, None)
        mask |= ~(pivmin > self.bal.n * EPS * max(self.hnorm, 1.0))
        return out, mask
