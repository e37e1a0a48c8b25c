"""LAPACK's dense eigenvalue routines called with the GIL released.

SciPy's wrappers of ``?gees``, ``?gebal``, ``?geev``, ``?ggev``, ``?gehrd`` and ``?orghr``
hold the GIL for the whole LAPACK call (they are not among the routines SciPy's f2py
signatures mark ``threadsafe``, unlike ``?getrf``/``?getrs``). Two batch worker threads
sweeping at once, or the two pilot threads of a population study, therefore took turns on
their Schur forms, balancings, eigenvalues, QZ zeros and Hessenberg forms, most of their
time.

Here the same routines of the same library (the addresses ``scipy.linalg.cython_lapack``
exports) are called through :mod:`ctypes`, which releases the GIL around a foreign call,
with the arguments SciPy passes: a column-major copy of the matrices, the workspace size
from the same query (``lwork`` picks the blocking, so it must be SciPy's), the same job
flags. The numbers are SciPy's bit for bit (tested). Where an address is missing, or
LAPACK reports an error, SciPy's wrapper is called instead (and raises as it does).
Hand-written because no well-kept package offers GIL-free calls of these drivers.
"""

from __future__ import annotations

import ctypes
import functools

import numpy as np
import scipy.linalg

__all__ = ["balance", "eigvals", "generalized_eigvals", "ordered_schur", "real_schur",
           "solve_sylvester", "hessenberg"]


@functools.cache
def _routine(name: str, n_args: int):
    """LAPACK routine ``name`` of SciPy's library as a ctypes function (GIL released;
    every argument by reference, as Fortran takes them), or None."""
    try:
        from scipy.linalg import cython_lapack

        capsule = cython_lapack.__pyx_capi__[name]
        api = ctypes.pythonapi
        api.PyCapsule_GetName.restype = ctypes.c_char_p
        api.PyCapsule_GetName.argtypes = [ctypes.py_object]
        api.PyCapsule_GetPointer.restype = ctypes.c_void_p
        api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
        address = api.PyCapsule_GetPointer(capsule, api.PyCapsule_GetName(capsule))
    except (ImportError, AttributeError, KeyError, ValueError, OSError):
        return None
    if not address:
        return None
    return ctypes.CFUNCTYPE(None, *(ctypes.c_void_p,) * n_args)(address)


def _int(v: int = 0) -> ctypes.c_int:
    return ctypes.c_int(v)


def _ref(x):
    return ctypes.byref(x)


def balance(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """``(A_b, scale, info)``: ``scipy.linalg.lapack.dgebal(A, scale=1, permute=0)``'s balanced
    matrix, scale factors and status, GIL released.

    Examples
    --------
    >>> Ab, scale, info = balance(np.array([[1.0, 1e6], [1e-6, 1.0]]))
    >>> scale.tolist(), info            # powers of 2: A_b = S^-1 A S exactly
    ([8192.0, 0.015625], 0)
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0] if A.ndim == 2 else -1
    fn = _routine("dgebal", 8)
    if fn is None or n < 1 or A.shape != (n, n):
        Ab, _, _, scale, info = scipy.linalg.lapack.dgebal(A, scale=1, permute=0)
        return Ab, scale, info
    a = np.array(A, dtype=float, order="F")
    scale = np.empty(n)
    c_n, ilo, ihi, info = _int(n), _int(), _int(), _int()
    job = ctypes.c_char(b"S")   # scale only, as scale=1, permute=0
    # dgebal(job, n, a, lda, ilo, ihi, scale, info)
    fn(_ref(job), _ref(c_n), a.ctypes.data, _ref(c_n), _ref(ilo), _ref(ihi),
       scale.ctypes.data, _ref(info))
    return a, scale, info.value


@functools.cache
def _geev_lwork(n: int) -> int:
    """SciPy's workspace for ``eigvals`` (``dgeev_lwork`` with neither eigenvector set)."""
    geev_lwork, = scipy.linalg.get_lapack_funcs(("geev_lwork",), dtype=np.float64)
    return int(scipy.linalg.lapack._compute_lwork(geev_lwork, n, compute_vl=0, compute_vr=0))


def eigvals(A: np.ndarray) -> np.ndarray:
    """``scipy.linalg.eigvals(A)`` of a real square matrix, GIL released.

    Examples
    --------
    >>> eigvals(np.array([[0.0, 1.0], [-2.0, -2.0]]))
    array([-1.+1.j, -1.-1.j])
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0] if A.ndim == 2 else -1
    fn = _routine("dgeev", 14)
    if fn is None or n < 1 or A.shape != (n, n) or not np.isfinite(A).all():
        return scipy.linalg.eigvals(A)
    a = np.array(A, dtype=float, order="F")
    wr, wi, dummy = np.empty(n), np.empty(n), np.empty(1)
    lwork = _geev_lwork(n)
    work = np.empty(max(lwork, 1))
    c_n, one, lw, info = _int(n), _int(1), _int(lwork), _int()
    no = ctypes.c_char(b"N")
    fn(_ref(no), _ref(no), _ref(c_n), a.ctypes.data, _ref(c_n), wr.ctypes.data,
       wi.ctypes.data, dummy.ctypes.data, _ref(one), dummy.ctypes.data, _ref(one),
       work.ctypes.data, _ref(lw), _ref(info))
    if info.value != 0:
        return scipy.linalg.eigvals(A)
    return wr + 1j * wi


@functools.cache
def _ggev_lwork(n: int) -> int:
    """SciPy's workspace for ``eigvals(A, B)``: its query asks for both eigenvector sets."""
    fn = _routine("dggev", 17)
    a, b = np.zeros((n, n), order="F"), np.zeros((n, n), order="F")
    ar, ai, be = np.empty(n), np.empty(n), np.empty(n)
    vl, vr, work = np.empty((n, n), order="F"), np.empty((n, n), order="F"), np.empty(1)
    c_n, lw, info = _int(n), _int(-1), _int()
    v = ctypes.c_char(b"V")
    fn(_ref(v), _ref(v), _ref(c_n), a.ctypes.data, _ref(c_n), b.ctypes.data, _ref(c_n),
       ar.ctypes.data, ai.ctypes.data, be.ctypes.data, vl.ctypes.data, _ref(c_n),
       vr.ctypes.data, _ref(c_n), work.ctypes.data, _ref(lw), _ref(info))
    return int(np.asarray(work[0]).astype(np.int_)) if info.value == 0 else -1


def generalized_eigvals(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``scipy.linalg.eigvals(A, B)`` of a real square pencil, GIL released
    (``alpha / beta``: infinite eigenvalues come out as inf or nan, as SciPy's).

    Examples
    --------
    >>> generalized_eigvals(np.diag([2.0, 1.0]), np.diag([1.0, 0.0]))
    array([ 2.+0.j, inf+0.j])
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n = A.shape[0] if A.ndim == 2 else -1
    fn = _routine("dggev", 17)
    if (fn is None or n < 1 or A.shape != (n, n) or B.shape != (n, n)
            or not (np.isfinite(A).all() and np.isfinite(B).all())):
        return scipy.linalg.eigvals(A, B)
    lwork = _ggev_lwork(n)
    if lwork < 1:
        return scipy.linalg.eigvals(A, B)
    a, b = np.array(A, dtype=float, order="F"), np.array(B, dtype=float, order="F")
    ar, ai, be, dummy = np.empty(n), np.empty(n), np.empty(n), np.empty(1)
    work = np.empty(lwork)
    c_n, one, lw, info = _int(n), _int(1), _int(lwork), _int()
    no = ctypes.c_char(b"N")
    fn(_ref(no), _ref(no), _ref(c_n), a.ctypes.data, _ref(c_n), b.ctypes.data, _ref(c_n),
       ar.ctypes.data, ai.ctypes.data, be.ctypes.data, dummy.ctypes.data, _ref(one),
       dummy.ctypes.data, _ref(one), work.ctypes.data, _ref(lw), _ref(info))
    if info.value != 0:
        return scipy.linalg.eigvals(A, B)
    return _quotients(ar + 1j * ai, be)


def _quotients(alpha: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """``alpha / beta`` as SciPy's ``eig`` forms them (inf where only ``beta`` is 0, nan
    where both are)."""
    w = np.empty_like(alpha)
    alpha_zero, beta_zero = alpha == 0, beta == 0
    w[~beta_zero] = alpha[~beta_zero] / beta[~beta_zero]
    w[~alpha_zero & beta_zero] = np.inf
    w[alpha_zero & beta_zero] = np.nan if np.all(alpha.imag == 0) else complex(np.nan, np.nan)
    return w


@functools.cache
def _gees_lwork(n: int) -> int:
    """SciPy's workspace for ``schur``: its query (no sorting, Schur vectors)."""
    fn = _routine("dgees", 15)
    a, vs = np.zeros((n, n), order="F"), np.empty((n, n), order="F")
    wr, wi, work = np.empty(n), np.empty(n), np.empty(1)
    bwork = np.zeros(n, dtype=np.intc)
    c_n, sdim, lw, info = _int(n), _int(), _int(-1), _int()
    jobvs, sort = ctypes.c_char(b"V"), ctypes.c_char(b"N")
    fn(_ref(jobvs), _ref(sort), None, _ref(c_n), a.ctypes.data, _ref(c_n), _ref(sdim),
       wr.ctypes.data, wi.ctypes.data, vs.ctypes.data, _ref(c_n), work.ctypes.data,
       _ref(lw), bwork.ctypes.data, _ref(info))
    return int(np.asarray(work[0]).astype(np.int_)) if info.value == 0 else -1


#: LAPACK's LOGICAL FUNCTION SELECT(WR, WI) of dgees
_SELECT = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_double),
                           ctypes.POINTER(ctypes.c_double))


def ordered_schur(A: np.ndarray, select) -> tuple[np.ndarray, np.ndarray, int]:
    """``scipy.linalg.schur(A, output="real", sort=select)`` of a real square matrix:
    ``(T, Z, sdim)``, the eigenvalues ``re + j im`` with ``select(re, im)`` true leading,
    GIL released except while ``select`` runs (once per eigenvalue).

    Examples
    --------
    >>> T, Z, sdim = ordered_schur(np.diag([-1.0, 2.0]), lambda re, im: re > 0)
    >>> float(T[0, 0]), sdim
    (2.0, 1)
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0] if A.ndim == 2 else -1
    fn = _routine("dgees", 15)
    lwork = _gees_lwork(n) if fn is not None and n >= 1 else -1

    def scipy_schur():
        return scipy.linalg.schur(A, output="real", sort=select)

    if lwork < 1 or A.shape != (n, n) or not np.isfinite(A).all():
        return scipy_schur()
    failed = []

    def chosen(re, im):
        try:
            return 1 if select(re[0], im[0]) else 0
        except BaseException as exc:   # an exception cannot cross LAPACK: re-raised below
            failed.append(exc)
            return 0

    callback = _SELECT(chosen)
    a, vs, sdim, info = _gees(fn, A, lwork, ctypes.cast(callback, ctypes.c_void_p))
    if failed:
        raise failed[0]
    if info != 0:   # SciPy raises the matching error
        return scipy_schur()
    return a, vs, sdim


def _gees(fn, A: np.ndarray, lwork: int, select):
    """One dgees call with Schur vectors on a column-major copy of the square ``A``:
    ``(T, Z, sdim, info)``; ``select`` a LAPACK SELECT function pointer (sorted) or None."""
    n = A.shape[0]
    a = np.array(A, dtype=float, order="F")
    vs = np.empty((n, n), dtype=float, order="F")
    wr, wi, work = np.empty(n), np.empty(n), np.empty(lwork)
    bwork = np.zeros(n, dtype=np.intc)
    c_n, sdim, lw, info = _int(n), _int(), _int(lwork), _int()
    jobvs, sort = ctypes.c_char(b"V"), ctypes.c_char(b"N" if select is None else b"S")
    fn(_ref(jobvs), _ref(sort), select, _ref(c_n), a.ctypes.data, _ref(c_n), _ref(sdim),
       wr.ctypes.data, wi.ctypes.data, vs.ctypes.data, _ref(c_n), work.ctypes.data,
       _ref(lw), bwork.ctypes.data, _ref(info))
    return a, vs, sdim.value, info.value


def real_schur(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``scipy.linalg.schur(A, output="real")``: ``(T, Z)``, GIL released.

    Examples
    --------
    >>> T, Z = real_schur(np.array([[0.0, 1.0], [-4.0, -0.4]]))
    >>> bool(np.allclose(Z @ T @ Z.T, [[0.0, 1.0], [-4.0, -0.4]]))
    True
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0] if A.ndim == 2 else -1
    fn = _routine("dgees", 15)
    lwork = _gees_lwork(n) if fn is not None and n >= 1 else -1
    if lwork < 1 or A.shape != (n, n) or not np.isfinite(A).all():
        return scipy.linalg.schur(A, output="real")
    a, vs, _, info = _gees(fn, A, lwork, None)
    if info != 0:
        return scipy.linalg.schur(A, output="real")
    return a, vs


def solve_sylvester(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``scipy.linalg.solve_sylvester(a, b, q)`` (``a X + X b = q``) of real matrices, the
    same steps with the two Schur forms (most of its time) computed with the GIL released.

    Examples
    --------
    >>> X = solve_sylvester(np.array([[-3.0]]), np.array([[1.0]]), np.array([[4.0]]))
    >>> X.tolist()
    [[-2.0]]
    """
    a, b, q = (np.asarray(x, dtype=float) for x in (a, b, q))
    if a.size == 0 or b.size == 0:
        return scipy.linalg.solve_sylvester(a, b, q)
    r, u = real_schur(a)
    s, v = real_schur(b.conj().transpose())
    f = np.dot(np.dot(u.conj().transpose(), q), v)
    trsyl, = scipy.linalg.get_lapack_funcs(("trsyl",), (r, s, f))
    y, scale, info = trsyl(r, s, f, tranb="C")
    if info < 0:
        return scipy.linalg.solve_sylvester(a, b, q)   # raises SciPy's error
    y = scale * y
    return np.dot(np.dot(u, y), v.conj().transpose())


@functools.cache
def _hessenberg_lworks(n: int) -> tuple[int, int]:
    """SciPy's workspaces for ``hessenberg`` (dgehrd, dorghr over rows 0..n-1)."""
    gehrd_lwork, orghr_lwork = scipy.linalg.get_lapack_funcs(("gehrd_lwork", "orghr_lwork"),
                                                             dtype=np.float64)
    lapack = scipy.linalg.lapack
    return (int(lapack._compute_lwork(gehrd_lwork, n, lo=0, hi=n - 1)),
            int(lapack._compute_lwork(orghr_lwork, n, lo=0, hi=n - 1)))


def hessenberg(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``scipy.linalg.hessenberg(A, calc_q=True)``: ``(H, Q)`` with ``A = Q H Q^T``, GIL
    released (SciPy balances with job ``N`` first, which leaves ``A`` as it is).

    Examples
    --------
    >>> H, Q = hessenberg(np.arange(16.0).reshape(4, 4))
    >>> bool(np.allclose(Q @ H @ Q.T, np.arange(16.0).reshape(4, 4))), float(H[3, 0])
    (True, 0.0)
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0] if A.ndim == 2 else -1
    gehrd, orghr = _routine("dgehrd", 9), _routine("dorghr", 9)
    if (gehrd is None or orghr is None or n <= 2 or A.shape != (n, n)
            or not np.isfinite(A).all()):
        return scipy.linalg.hessenberg(A, calc_q=True)
    lw_h, lw_q = _hessenberg_lworks(n)
    a = np.array(A, dtype=float, order="F")
    tau, info = np.empty(max(n - 1, 1)), _int()
    c_n, ilo, ihi = _int(n), _int(1), _int(n)
    work = np.empty(max(lw_h, lw_q, 1))
    # dgehrd(n, ilo, ihi, a, lda, tau, work, lwork, info); dorghr likewise
    gehrd(_ref(c_n), _ref(ilo), _ref(ihi), a.ctypes.data, _ref(c_n), tau.ctypes.data,
          work.ctypes.data, _ref(_int(lw_h)), _ref(info))
    if info.value != 0:
        return scipy.linalg.hessenberg(A, calc_q=True)
    h = np.triu(a, -1)
    orghr(_ref(c_n), _ref(ilo), _ref(ihi), a.ctypes.data, _ref(c_n), tau.ctypes.data,
          work.ctypes.data, _ref(_int(lw_q)), _ref(info))
    if info.value != 0:
        return scipy.linalg.hessenberg(A, calc_q=True)
    return h, a
