"""Linear-algebra kernels of the stability tools (no public API).

Glossary
--------
A, B, C, D
    State-space matrices of a loop transfer function (n, n), (n, m), (p, n), (p, m).
s
    Laplace variable (rad/s), complex.
minimal part
    The controllable and observable part of ``(A, B, C, D)``, found by an
    orthogonal staircase (Kalman) decomposition. Its eigenvalues are the poles
    that a feedback loop can move; the removed eigenvalues are the *fixed modes*.

Everything here works on the state-space matrices directly; transfer-function
polynomials are never formed (they lose all accuracy on lightly damped models
of a few dozen states, see ``benchmarks/pipeline.py``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..core import lapack
from ..core.eigen_bounds import at_origin as origin_mask
from ..errors import AlgebraicLoopError
from ._eig import lower_hessenberg_eigvals

__all__ = ["HessenbergEvaluator", "MinimalPart", "minimal_part", "exact_evaluator", "reduced_loop",
           "closed_loop_matrix",
           "closed_loop_eigvals", "at_origin", "transmission_zeros"]

_CHUNK_ELEMENTS = 2_000_000  # complex entries per batch of (s I - H) matrices (32 MB)
#: batches of at least this many points use the threaded kernel: the margins' refinement
#: passes (about 320, 240 and 90 points at 118 states, 11 us a point on one thread) took
#: 2-15 ms threaded against 3.6 ms serial on a busy 2-core machine; the same per-point
#: arithmetic either way (:func:`masst.sweep.linalg.hessenberg_points`)
_THREADED_POINTS = 1024
#: Minimal parts with at least this many states take their closed-loop eigenvalues from the
#: Hessenberg form (saves the reduction, half of dgeev's time at 120 states); smaller ones
#: keep dgeev, whose balancing splits clusters such as a triple pole more evenly.
HESSENBERG_EIG_MIN_STATES = 32


class HessenbergEvaluator:
    """Exact evaluation of ``C (s I - A)^-1 B + D`` at many points ``s``.

    ``A`` is reduced once to upper Hessenberg form ``H = Q^T A Q`` (orthogonal,
    backward stable); each point then costs one Hessenberg solve, done here for
    a whole batch of points at once with partial pivoting between the two rows
    that can hold the pivot. Cost ``10/3 n^3`` once plus ``O(n^2 m)`` per point.

    Parameters
    ----------
    A, B, C, D : ndarray
        Real state-space matrices, shapes (n, n), (n, m), (p, n), (p, m).
    """

    def __init__(self, A, B, C, D):
        A = np.asarray(A, dtype=float)
        self.n = A.shape[0]
        self.D = np.asarray(D, dtype=float)
        if self.n:
            H, Q = lapack.hessenberg(A)
            self.H = np.triu(H, -1)
            self.B = Q.T @ np.asarray(B, dtype=float)
            self.C = np.asarray(C, dtype=float) @ Q
        else:
            self.H = np.zeros((0, 0))
            self.B = np.zeros((0, self.D.shape[1]))
            self.C = np.zeros((self.D.shape[0], 0))
        self._contiguous()

    def __call__(self, s) -> np.ndarray:
        """Transfer matrix at the points ``s``: complex array (p, m, len(s)).

        Points that are poles give inf/nan entries (no exception).
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        p, m = self.D.shape
        if self.n == 0:
            out = np.empty((p, m, s.size), dtype=complex)
            out[...] = self.D[:, :, None]
            return out
        kernel = _hessenberg_kernel()
        if kernel is not None:
            return self._kernel_solve(kernel, s)
        out = np.empty((p, m, s.size), dtype=complex)
        chunk = max(1, _CHUNK_ELEMENTS // (self.n * self.n))
        for start in range(0, s.size, chunk):
            sl = slice(start, min(start + chunk, s.size))
            X = self._solve(s[sl])                       # (n, m, ns)
            out[:, :, sl] = np.einsum("pn,nms->pms", self.C, X) + self.D[:, :, None]
        return out

    def point(self, s: complex) -> np.ndarray:
        """Transfer matrix at one point (p, m); all entries inf at a pole."""
        if self.n == 0:
            return self.D.astype(complex)
        kernel = _hessenberg_kernel()
        if kernel is not None:
            # the kernel straight away: root finding calls this thousands of times, and the
            # batch path's checks and context managers cost twice the solve at 120 states
            s = complex(s)
            p, m = self.D.shape
            out, pivmin = np.empty((p, m, 1), dtype=complex), np.empty(1)
            kernel.hessenberg_points(self._Hc, self._Cc, self._Bc, self._Dc,
                                     np.array([s.real]), np.array([s.imag]), out, pivmin)
            out = out[:, :, 0]
            if p * m == 1:   # SISO loops: a scalar test costs a tenth of the array one
                v = out[0, 0]
                finite = math.isfinite(v.real) and math.isfinite(v.imag)
            else:
                finite = bool(np.isfinite(out).all())
            if not finite:
                return np.full(self.D.shape, np.inf, dtype=complex)
            return out
        M = -self.H.astype(complex)
        M[np.diag_indices(self.n)] += s
        try:   # numpy's solve: no ill-conditioning warning next to a pole
            X = np.linalg.solve(M, self.B)
        except np.linalg.LinAlgError:
            return np.full(self.D.shape, np.inf, dtype=complex)
        return self.C @ X + self.D

    def _kernel_solve(self, kernels, s: np.ndarray) -> np.ndarray:
        """The compiled Hessenberg LU of :mod:`masst.sweep` (adjacent-row pivoting);
        threads only for batches large enough to pay their start-up."""
        p, m = self.D.shape
        out = np.empty((p, m, s.size), dtype=complex)
        pivmin = np.empty(s.size)
        args = (self._Hc, self._Cc, self._Bc, self._Dc, np.ascontiguousarray(s.real),
                np.ascontiguousarray(s.imag))
        with np.errstate(all="ignore"):
            # the threaded kernel only where this thread may run numba on several threads
            # (a worker thread of a population study runs it serially)
            if s.size >= _THREADED_POINTS and _numba_threads() > 1:
                kernels.hessenberg_sweep(*args, 8, out, pivmin)
            else:
                kernels.hessenberg_points(*args, out, pivmin)
        return out

    def scaled(self, gain: float) -> HessenbergEvaluator:
        """The evaluator of ``gain`` times the system (same Hessenberg form, ``C``, ``D`` scaled)."""
        new = object.__new__(HessenbergEvaluator)
        new.n, new.H, new.B = self.n, self.H, self.B
        new.C, new.D = gain * self.C, gain * self.D
        new._contiguous()
        return new

    def _contiguous(self) -> None:
        self._Hc = np.ascontiguousarray(self.H)
        self._Cc = np.ascontiguousarray(self.C)
        self._Bc = np.ascontiguousarray(self.B)
        self._Dc = np.ascontiguousarray(self.D, dtype=float)

    def _solve(self, s: np.ndarray) -> np.ndarray:
        """Solve ``(s I - H) X = B`` for each point; X has shape (n, m, ns).

        Points are the last (contiguous) axis so every row operation is one
        vectorized sweep over the batch (used where numba is unavailable).
        """
        n, m = self.n, self.B.shape[1]
        M = np.empty((n, n, s.size), dtype=complex)
        M[:] = -self.H[:, :, None]
        idx = np.arange(n)
        M[idx, idx, :] += s
        R = np.empty((n, m, s.size), dtype=complex)
        R[:] = self.B[:, :, None]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for k in range(n - 1):
                # pivot between rows k and k+1 (the only non-zeros of column k)
                swap = np.abs(M[k + 1, k]) > np.abs(M[k, k])
                if swap.any():
                    top, bot = M[k, k:].copy(), M[k + 1, k:].copy()
                    M[k, k:] = np.where(swap, bot, top)
                    M[k + 1, k:] = np.where(swap, top, bot)
                    top, bot = R[k].copy(), R[k + 1].copy()
                    R[k] = np.where(swap, bot, top)
                    R[k + 1] = np.where(swap, top, bot)
                lk = M[k + 1, k] / M[k, k]
                M[k + 1, k + 1:] -= lk * M[k, k + 1:]
                R[k + 1] -= lk * R[k]
            X = np.empty_like(R)
            for k in range(n - 1, -1, -1):
                acc = R[k] - np.einsum("js,jms->ms", M[k, k + 1:], X[k + 1:])
                X[k] = acc / M[k, k]
        return X


def _numba_threads() -> int:
    import numba

    return numba.get_num_threads()


@functools.cache
def _hessenberg_kernel():
    """The compiled Hessenberg solves of :mod:`masst.sweep` (:mod:`masst.sweep.linalg`),
    imported once (point evaluations call this thousands of times)."""
    from ..sweep import linalg

    return linalg


@dataclass(frozen=True)
class MinimalPart:
    """Minimal (controllable and observable) part of a state-space model.

    Attributes
    ----------
    A, B, C, D : ndarray
        Minimal realization, shapes (r, r), (r, m), (p, r), (p, m).
    fixed_modes : ndarray
        Eigenvalues of the removed (uncontrollable or unobservable) part,
        complex (n - r,), rad/s: no output feedback moves them.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    fixed_modes: np.ndarray
    #: single-output loops: (|subdiagonal| of the observability staircase, |Ac|, |Cc|,
    #: observable dimension), what :meth:`scaled` needs to redo its rank decision
    gain_data: tuple | None = field(default=None, repr=False, compare=False)
    #: ``A`` lower Hessenberg and ``C`` along the first state only (to rounding): so is
    #: every closed loop ``A - g B (1 + g D)^-1 C`` (see :func:`closed_loop_eigvals`)
    lower_hessenberg: bool = field(default=False, repr=False, compare=False)

    def scaled(self, gain: float, rtol: float) -> MinimalPart | None:
        """The minimal part of ``gain`` times the system, None where it must be recomputed.

        For ``gain > 0`` the staircases of ``(A, B, gain C)`` are those of
        ``(A, B, C)`` with ``C`` scaled; only the observability rank threshold
        moves (:func:`observable_dimension`). None when that changes the rank
        (or without the data: several outputs, ``gain <= 0``).
        """
        if gain == 1.0:
            return self
        if self.gain_data is None or not gain > 0 or not np.isfinite(gain):
            return None
        sub, norm_a, norm_c, no = self.gain_data
        if no and observable_dimension(sub, norm_a, norm_c, rtol, gain) != no:
            return None
        return MinimalPart(self.A, self.B, gain * self.C, gain * self.D, self.fixed_modes,
                           self.gain_data, self.lower_hessenberg)

    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A`` (the poles a feedback can move), complex (r,)."""
        if self.A.size == 0:
            return np.zeros(0, dtype=complex)
        if self.lower_hessenberg and self.A.shape[0] >= HESSENBERG_EIG_MIN_STATES:
            return lower_hessenberg_eigvals(self.A)
        return lapack.eigvals(self.A)


def _staircase(A: np.ndarray, B: np.ndarray, rtol: float):
    """Orthogonal controllability staircase.

    Returns ``(At, Bt, Z, nc, norm_a, norm_b)`` (the 2-norms of ``A`` and ``B`` the rank
    decisions used) with ``At = Z^T A Z = [[Ac, *], [0, Au]]``,
    ``Bt = Z^T B = [Bc; 0]`` and ``Ac`` of size ``nc``. Rank decisions with
    tolerance ``rtol`` times the norm of the block being tested against
    (``B`` for the first step, ``A`` after).

    With one input the staircase is the Hessenberg form of ``A`` in a basis
    whose first vector is ``b / |b|`` (a Householder reflection, then LAPACK's
    Hessenberg reduction, which leaves that vector alone): step ``k`` of the
    staircase tests the subdiagonal entry ``h[k, k-1]``. Several inputs take
    one SVD per step, applied to the trailing rows and columns only.
    """
    n, m = B.shape
    norm_b, norm_a = float(np.linalg.norm(B, 2)), float(np.linalg.norm(A, 2))
    scale_b = max(norm_b, np.finfo(float).tiny)
    scale_a = max(norm_a, scale_b, np.finfo(float).tiny)
    if m == 1:
        if not np.linalg.norm(B) > rtol * scale_b:
            return A.copy(), B.copy(), np.eye(n), 0, norm_a, norm_b
        Q, _ = scipy.linalg.qr(B)                        # Q^T b = (r, 0, ..., 0)
        H, W = lapack.hessenberg(Q.T @ A @ Q)
        Z = Q @ W
        nc = _rank_from_subdiagonal(np.abs(np.diagonal(H, -1)), rtol * scale_a)
        return H, Z.T @ B, Z, nc, norm_a, norm_b
    At, Bt, Z = A.copy(), B.copy(), np.eye(n)
    nc, prev, block, scale = 0, 0, B, scale_b
    while nc < n and block.size:
        U, sv, _ = np.linalg.svd(block, full_matrices=True)
        r = int(np.sum(sv > rtol * scale))
        if r == 0:
            break
        At[nc:, :] = U.T @ At[nc:, :]
        At[:, nc:] = At[:, nc:] @ U
        Bt[nc:] = U.T @ Bt[nc:]
        Z[:, nc:] = Z[:, nc:] @ U
        prev, nc = nc, nc + r
        block = At[nc:, prev:nc]
        scale = scale_a
    return At, Bt, Z, nc, norm_a, norm_b


def _rank_from_subdiagonal(sub: np.ndarray, tol: float) -> int:
    """Controllable dimension of a single-input Hessenberg staircase."""
    small = np.nonzero(sub <= tol)[0]
    return int(small[0]) + 1 if small.size else sub.size + 1


def observable_dimension(sub: np.ndarray, norm_a: float, norm_c: float, rtol: float,
                         gain: float) -> int:
    """Observable dimension of ``(Ac, gain Cc)`` from the unit-gain staircase data.

    The Hessenberg form of the dual pair does not depend on ``gain > 0``; only
    the rank threshold ``rtol max(|Ac|, gain |Cc|)`` does.
    """
    tiny = np.finfo(float).tiny
    scale_b = max(gain * norm_c, tiny)
    return _rank_from_subdiagonal(sub, rtol * max(norm_a, scale_b, tiny))


def _structural_part(A: np.ndarray, B: np.ndarray, C: np.ndarray):
    """Remove the states that are exactly unobservable or uncontrollable by structure.

    A state whose output column and whose column of ``A`` off the diagonal (among the
    states kept) are exactly zero feeds nothing: it is unobservable, and so are the
    states that feed only it, found by repeating. Dually for the inputs and rows. No
    tolerance is involved, so a Jordan pair at ``s = 0`` (a rigid-body position and its
    rate seen through an acceleration) leaves before any rounding could split it into a
    pair of poles around the origin that a rank decision might keep. Each removal leaves
    ``A`` block triangular, so the removed block's eigenvalues are fixed modes.

    Returns ``(A, B, C, fixed)``: the kept part and a list of fixed-mode arrays.
    """
    fixed = []
    while A.shape[0]:
        removed = False
        for M, out in ((A, C), (A.T, B.T)):   # unobservable, then uncontrollable
            keep = np.ones(A.shape[0], bool)
            off = M != 0
            np.fill_diagonal(off, False)
            seen = np.any(out != 0, axis=0)
            while True:
                drop = keep & ~seen & ~np.any(off[keep], axis=0)
                if not drop.any():
                    break
                keep &= ~drop
            if not keep.all():
                gone = ~keep
                fixed.append(lapack.eigvals(A[np.ix_(gone, gone)]))
                A, B, C = A[np.ix_(keep, keep)], B[keep], C[:, keep]
                removed = True
                break
        if not removed:
            break
    return A, B, C, fixed


def reduced_loop(A, B, C) -> tuple[np.ndarray, np.ndarray, np.ndarray, list]:
    """``(A, B, C, fixed)``: the loop without its structural states (:func:`_structural_part`),
    balanced (:func:`_balanced`), and the removed states' eigenvalues, what both
    :func:`exact_evaluator` and :func:`minimal_part` start from (``reduced=``)."""
    A, B, C, fixed = _structural_part(np.asarray(A, dtype=float), np.asarray(B, dtype=float),
                                      np.asarray(C, dtype=float))
    if A.shape[0]:
        A, B, C = _balanced(A, B, C)
    return A, B, C, fixed


def exact_evaluator(A, B, C, D, *, reduced=None) -> HessenbergEvaluator:
    """Point evaluator of ``C (s I - A)^-1 B + D`` accurate to the model's own rounding.

    The loop without the states that are removed by structure alone
    (:func:`_structural_part`: no tolerance, the transfer function is unchanged),
    balanced by LAPACK's dgebal without permutation (powers of 2: exact), then reduced
    to Hessenberg form once. The minimal part's evaluator is not that accurate: its
    staircases are orthogonal transformations of the unbalanced model, backward stable
    only in norm (``eps |A|``, about 1e-9 absolute on the reference helicopter, whose
    stiff states make ``|A|`` 8e6 while its flight-mechanics entries are below 1), and
    its rank decisions drop couplings up to ``rtol |A|``. On the reference helicopter's
    pilot loops that made ``L(jw)`` wrong by 4e-9 relative at 3 Hz and 1e-7 at 0.2 Hz
    against a 40-digit evaluation, and the error changed with every BLAS kernel; this
    evaluator is within 1e-13 at 3 Hz and 5e-12 at 0.2 Hz there.

    ``reduced``: :func:`reduced_loop` of ``(A, B, C)`` where already computed.
    """
    A, B, C, _ = reduced_loop(A, B, C) if reduced is None else reduced
    return HessenbergEvaluator(A, B, C, D)


def _balanced(A: np.ndarray, B: np.ndarray, C: np.ndarray):
    """``(S^-1 A S, S^-1 B, C S)`` with ``S`` the state part of the diagonal balancing of
    the system matrix ``[[A, B], [C, 0]]`` (LAPACK dgebal, no permutation:
    :func:`masst.core.lapack.balance`; powers of 2,
    so exact: the same transfer function and eigenvalues). ``B`` and ``C`` take part so
    that the staircases' rank thresholds, relative to ``|B|`` and ``|C|`` as well as
    ``|A|``, are not set by an input or output column that balancing ``A`` alone blew
    up (by 1e7 for a lead-lag loop with an integrator)."""
    n = A.shape[0]
    M = np.zeros((n + B.shape[1] + C.shape[0],) * 2)
    M[:n, :n], M[:n, n:n + B.shape[1]], M[n + B.shape[1]:, :n] = A, B, C
    _, scale, _ = lapack.balance(M)   # matrix_balance(permute=False)'s, GIL released
    scale = scale[:n]
    return A * scale[None, :] / scale[:, None], B / scale[:, None], C * scale[None, :]


def _without_origin_cluster(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray):
    """Remove a cluster of poles at ``s = 0`` to rounding that zeros at ``s = 0`` cancel.

    Rigid-body states seen through an acceleration leave ``A`` with Jordan chains at 0
    that are cancelled by zeros at 0; where the cancellation is not exact by structure
    (:func:`_structural_part`), rounding splits both into clusters of size about
    ``sqrt(n eps) |A|_F`` around the origin. The rank tests of the staircases then see
    couplings of the size of the split, not of rounding, and keep or drop such modes by
    accident (on the reference helicopter 0, 1 or 2 of them, depending on the BLAS
    kernel). Here the eigenvalues within ``r0 = sqrt(n eps) |A|_F`` of the origin are
    moved to the end of an ordered real Schur form and decoupled by a Sylvester solve;
    when at least as many transmission zeros lie within ``r0`` the cluster is dropped as
    fixed modes: the root-locus branches that start at those poles end at those zeros,
    so no gain moves them out of the disc. A pole at 0 that no zero cancels (an
    integrator in the loop) stays.

    Returns ``(A, B, C, removed_eigenvalues)``.
    """
    n = A.shape[0]
    r0 = math.sqrt(n * np.finfo(float).eps) * float(np.linalg.norm(A, "fro"))
    T, Z, sdim = lapack.ordered_schur(A, lambda re, im: re * re + im * im > r0 * r0)
    k = n - sdim
    if k == 0 or k == n:
        return A, B, C, np.zeros(0, dtype=complex)
    # the finite zeros within r0: transmission_zeros less its cut of values beyond 1e4
    # max(1, |A|_1), which r0 = sqrt(n eps) |A|_F <= n sqrt(eps) |A|_1 never reaches (so
    # the open-loop poles its cut also looks at are not needed here)
    zeros = _pencil_eigvals(A, B, C, D)
    if np.count_nonzero(np.isfinite(zeros) & (np.abs(zeros) <= r0)) < k:
        return A, B, C, np.zeros(0, dtype=complex)
    T11, T12, T22 = T[:sdim, :sdim], T[:sdim, sdim:], T[sdim:, sdim:]
    # [[I, X], [0, I]] decouples the cluster: T11 X - X T22 = -T12 (separation >= the gap)
    X = lapack.solve_sylvester(T11, -T22, -T12)
    Bz, Cz = Z.T @ B, C @ Z
    return (np.ascontiguousarray(T11), Bz[:sdim] - X @ Bz[sdim:], Cz[:, :sdim],
            lapack.eigvals(T22))


def minimal_part(A, B, C, D, rtol: float = 1e-9, *, reduced=None) -> MinimalPart:
    """Controllable-and-observable part of ``(A, B, C, D)`` and the fixed modes.

    Two orthogonal staircases (controllability, then observability of the
    controllable part through the dual pair ``(A^T, C^T)``). The fixed modes
    are the eigenvalues of what was removed.

    Parameters
    ----------
    rtol : float
        Relative rank tolerance of the staircase SVDs.
    reduced : tuple, optional
        :func:`reduced_loop` of ``(A, B, C)`` where already computed.

    Examples
    --------
    The second state is neither driven nor seen: it is a fixed mode.

    >>> import numpy as np
    >>> mp = minimal_part(np.diag([-1.0, -2.0]), [[1.0], [0.0]], [[3.0, 0.0]], [[0.0]])
    >>> mp.A.shape, mp.fixed_modes
    ((1, 1), array([-2.+0.j]))
    """
    D = np.asarray(D, dtype=float)
    A, B, C, fixed = reduced_loop(A, B, C) if reduced is None else reduced
    fixed = list(fixed)
    if A.shape[0]:
        A, B, C, at_zero = _without_origin_cluster(A, B, C, D)
        if at_zero.size:
            fixed.append(at_zero)
    n = A.shape[0]
    if n == 0:
        fixed_modes = np.concatenate(fixed) if fixed else np.zeros(0, dtype=complex)
        return MinimalPart(A, B, C, D, fixed_modes.astype(complex))
    Az, Bz, Z, nc, _, _ = _staircase(A, B, rtol)
    gain_data, lower_hessenberg = None, False
    if nc < n:
        fixed.append(lapack.eigvals(Az[nc:, nc:]))
    Ac, Bc, Cc = Az[:nc, :nc], Bz[:nc], (C @ Z)[:, :nc]
    if nc:
        AwT, CwT, W, no, norm_ac, norm_cc = _staircase(np.ascontiguousarray(Ac.T),
                                                       np.ascontiguousarray(Cc.T), rtol)
        if Cc.shape[0] == 1:   # what a gain on the loop changes (see observable_dimension)
            gain_data = (np.abs(np.diagonal(AwT, -1)).copy(), norm_ac, norm_cc, no)
        Aw = AwT.T
        if no < nc:
            fixed.append(lapack.eigvals(Aw[no:, no:]))
        Am, Bm, Cm = Aw[:no, :no], (W.T @ Bc)[:no], CwT.T[:, :no]
        if Cc.shape[0] == 1 and no:
            lower_hessenberg = _first_state_only(Cm) and not np.any(np.triu(Am, 2))
    else:
        Am, Bm, Cm = np.zeros((0, 0)), np.zeros((0, B.shape[1])), np.zeros((C.shape[0], 0))
    fixed_modes = np.concatenate(fixed) if fixed else np.zeros(0, dtype=complex)
    return MinimalPart(np.ascontiguousarray(Am), np.ascontiguousarray(Bm),
                       np.ascontiguousarray(Cm), D, fixed_modes.astype(complex), gain_data,
                       lower_hessenberg)


def _first_state_only(C: np.ndarray) -> bool:
    """A single-output ``C`` that is the staircase's ``Z^T c = (|c|, 0, ..., 0)`` to rounding.

    The rest is the rounding of an orthogonal product, below ``n eps |c|`` per entry
    (forward error of ``Z^T c``); ten times that bound is accepted.
    """
    n = C.shape[1]
    rest = np.abs(C[0, 1:]).max(initial=0.0)
    return bool(rest <= 10.0 * n * np.finfo(float).eps * np.linalg.norm(C))


def closed_loop_matrix(A, B, C, D, gain: float = 1.0, owner: str = "loop") -> np.ndarray:
    """State matrix of the negative-feedback closure ``u = -gain * y``.

    ``A_cl = A - gain B (I + gain D)^-1 C`` (square ``D``).

    Raises
    ------
    AlgebraicLoopError
        When ``I + gain D`` is singular (ill-posed loop).
    """
    A = np.asarray(A, dtype=float)
    if A.shape[0] == 0:
        return A.copy()
    D = np.asarray(D, dtype=float)
    W = np.eye(D.shape[0]) + gain * D
    if W.shape == (1, 1):   # SISO: the SVD's sigma_max / sigma_min of one entry: 1, inf at 0
        w = float(W[0, 0])
        cond = float("inf") if w == 0.0 else 1.0 if math.isfinite(w) else float("nan")
    else:
        cond = np.linalg.cond(W)
    if not np.isfinite(cond) or cond > 1e12:
        raise AlgebraicLoopError(f"{owner}: I + {gain:g} D is singular (condition {cond:.3g}); "
                                 f"the closed loop is ill-posed at this gain")
    return A - gain * np.asarray(B, dtype=float) @ np.linalg.solve(W, np.asarray(C, dtype=float))


def closed_loop_eigvals(mp: MinimalPart, gain: float = 1.0, owner: str = "loop") -> np.ndarray:
    """Eigenvalues of the closure ``u = -gain * y`` of a minimal part (rad/s).

    Where ``mp.lower_hessenberg`` the closed-loop matrix is lower Hessenberg (``C`` acts
    on the first state only): its entries above the superdiagonal are the rounding
    residue of ``C`` times ``B`` and are dropped, a perturbation of the order of the
    rounding in forming the matrix, and the QR iteration runs on it directly
    (:mod:`masst.stability._eig`). Otherwise, and below ``HESSENBERG_EIG_MIN_STATES``
    states, the general eigenvalue driver.

    Raises
    ------
    AlgebraicLoopError
        When ``I + gain D`` is singular (:func:`closed_loop_matrix`).
    """
    Acl = closed_loop_matrix(mp.A, mp.B, mp.C, mp.D, gain, owner=owner)
    if Acl.size == 0:
        return np.zeros(0, dtype=complex)
    if mp.lower_hessenberg and Acl.shape[0] >= HESSENBERG_EIG_MIN_STATES:
        return lower_hessenberg_eigvals(Acl)
    return lapack.eigvals(Acl)


def at_origin(mp: MinimalPart, gain: float, ev: np.ndarray) -> np.ndarray:
    """Which closed-loop eigenvalues ``ev`` (of :func:`closed_loop_eigvals`) are at ``s = 0``
    to within their rounding, boolean mask (:func:`masst.core.eigen_bounds.at_origin`).

    A rigid-body Jordan pair at 0 that the rank decisions kept comes out split by rounding
    into ``+-d`` around the origin (measured: +-1.4e-3 rad/s with ``kappa`` 4e6 and bound
    0.9 rad/s on the reference helicopter's seat loop with the Sandybridge and Nehalem BLAS
    kernels, a stable pair with the Haswell ones). Such poles are neutral, as the fixed
    modes on the imaginary axis are. ``A_cl`` is only formed when some eigenvalue has a
    positive real part, its eigenvectors only when such a one is near the origin.
    """
    ev = np.asarray(ev)
    # only poles near the origin on the open loop's scale: the closed loop's own bound
    # grows with the gain (and with the basis: a balanced minimal part at gear ratio 191
    # gave 54 rad/s for a resolved unstable pair)
    n = mp.A.shape[0]
    near = np.abs(ev) <= math.sqrt(n * np.finfo(float).eps) * float(np.linalg.norm(mp.A, "fro"))
    if not np.any((ev.real > 0) & near):
        return np.zeros(np.shape(ev), dtype=bool)
    return origin_mask(closed_loop_matrix(mp.A, mp.B, mp.C, mp.D, gain), ev) & near


def transmission_zeros(A, B, C, D, poles=None) -> np.ndarray:
    """Finite invariant zeros of a square system (generalized eigenvalues).

    ``det([[A - z I, B], [C, D]]) = 0``, from the pencil, without polynomials.
    Infinite zeros of multiplicity ``k`` come out of the QZ algorithm as finite
    values of size about ``scale * eps^(-1/k)``; values beyond ``1e4`` times the
    scale of the pencil are dropped as numerically infinite (a genuine zero that
    far out does not shape the response where the poles are).
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    B = np.asarray(B, dtype=float)
    C = np.asarray(C, dtype=float)
    D = np.asarray(D, dtype=float)
    p, m = D.shape
    if n == 0 or p != m:
        return np.zeros(0, dtype=complex)
    z = _pencil_eigvals(A, B, C, D)
    if poles is None:
        poles = lapack.eigvals(A)
    scale = max(1.0, float(np.abs(poles).max()), np.linalg.norm(A, 1))
    return z[np.isfinite(z) & (np.abs(z) <= 1e4 * scale)]


def _pencil_eigvals(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Generalized eigenvalues of ``([[A, B], [C, D]], [[I, 0], [0, 0]])`` (QZ), the
    infinite ones as inf or nan."""
    n = A.shape[0]
    Mp = np.block([[A, B], [C, D]])
    Np = np.zeros_like(Mp)
    Np[:n, :n] = np.eye(n)
    with np.errstate(all="ignore"):
        return lapack.generalized_eigvals(Mp, Np)
