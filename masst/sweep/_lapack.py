"""LAPACK's real Schur decomposition (dgees) and balancing (dgebal) without the GIL.

SciPy's wrappers of ``?gees`` and ``?gebal`` hold the GIL for the whole call (they are
not among the routines SciPy's f2py signatures mark ``threadsafe``, unlike
``?getrf``/``?getrs``), so two batch worker threads sweeping at once took turns on their
Schur decompositions, most of a sweep's time. Here the same LAPACK routines of the same
library (SciPy's ``cython_lapack`` exports their addresses) are called through
:mod:`ctypes`, which releases the GIL around a foreign call, with the arguments SciPy
passes (a column-major copy of ``A``; for dgees the optimal workspace from a query and
no sorting): the same numbers, bit for bit (tested against :func:`scipy.linalg.schur`
and :func:`scipy.linalg.lapack.dgebal`). Where an address is not available, SciPy's
wrapper is used.
"""

from __future__ import annotations

import ctypes
import functools

import numpy as np
import scipy.linalg

__all__ = ["real_schur", "balance"]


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


def _dgees():
    # dgees(jobvs, sort, select, n, a, lda, sdim, wr, wi, vs, ldvs, work, lwork, bwork, info)
    return _routine("dgees", 15)


def _dgebal():
    # dgebal(job, n, a, lda, ilo, ihi, scale, info)
    return _routine("dgebal", 8)


def balance(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """``(A_b, scale, info)``: ``scipy.linalg.lapack.dgebal(A, scale=1, permute=0)``'s balanced
    matrix, scale factors and status, computed with the GIL released.

    Examples
    --------
    >>> Ab, scale, info = balance(np.array([[1.0, 1e6], [1e-6, 1.0]]))
    >>> scale.tolist(), info            # powers of 2: A_b = S^-1 A S exactly
    ([8192.0, 0.015625], 0)
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    fn = _dgebal()
    if fn is None or n == 0 or A.ndim != 2 or A.shape[1] != n:
        Ab, _, _, scale, info = scipy.linalg.lapack.dgebal(A, scale=1, permute=0)
        return Ab, scale, info
    a = np.array(A, dtype=float, order="F")
    scale = np.empty(n)
    c_n, ilo, ihi, info = ctypes.c_int(n), ctypes.c_int(0), ctypes.c_int(0), ctypes.c_int(0)
    job = ctypes.c_char(b"S")   # scale only, as scale=1, permute=0
    fn(ctypes.byref(job), ctypes.byref(c_n), a.ctypes.data, ctypes.byref(c_n),
       ctypes.byref(ilo), ctypes.byref(ihi), scale.ctypes.data, ctypes.byref(info))
    return a, scale, info.value


def real_schur(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(T, Z)`` with ``A = Z T Z^T``, ``T`` real quasi-triangular: ``scipy.linalg.schur(A,
    output="real")``, computed with the GIL released.

    Examples
    --------
    >>> A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    >>> T, Z = real_schur(A)
    >>> bool(np.allclose(Z @ T @ Z.T, A))
    True
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    fn = _dgees()
    if fn is None or n == 0 or A.ndim != 2 or A.shape[1] != n:
        return scipy.linalg.schur(A, output="real", check_finite=False)
    a = np.array(A, dtype=float, order="F")
    vs = np.empty((n, n), dtype=float, order="F")
    wr, wi = np.empty(n), np.empty(n)
    bwork = np.zeros(n, dtype=np.intc)
    c_n, sdim, info = ctypes.c_int(n), ctypes.c_int(0), ctypes.c_int(0)
    jobvs, sort = ctypes.c_char(b"V"), ctypes.c_char(b"N")

    def call(work, lwork):
        fn(ctypes.byref(jobvs), ctypes.byref(sort), None, ctypes.byref(c_n),
           a.ctypes.data, ctypes.byref(c_n), ctypes.byref(sdim), wr.ctypes.data,
           wi.ctypes.data, vs.ctypes.data, ctypes.byref(c_n), work.ctypes.data,
           ctypes.byref(lwork), bwork.ctypes.data, ctypes.byref(info))

    query = np.empty(1)
    call(query, ctypes.c_int(-1))   # the optimal workspace, as SciPy asks for it
    lwork = max(int(query[0]), 3 * n, 1)
    call(np.empty(lwork), ctypes.c_int(lwork))
    if info.value != 0:   # as SciPy: an argument error or no convergence
        return scipy.linalg.schur(A, output="real", check_finite=False)
    return a, vs
