"""BLAS/LAPACK on one thread where a result must not depend on the thread count.

OpenBLAS shares a matrix product between its threads by splitting the output into
tiles; an entry on a tile's edge is computed by an edge kernel that rounds differently
from the full-tile kernel. So the last digits of a product large enough to be shared
(``m n k`` above about 2.6e5) depend on ``OPENBLAS_NUM_THREADS``: measured here with the
Haswell kernels for a 57 x 57 times 57 x 318 product and with the Nehalem kernels for
the 28 x 226 times 226 x 131 product of the reference helicopter's output matrix (the
entries differ within the usual bound ``gamma_k |A| |B|`` of a product, never more). On
one thread the result is the same for every thread count the process was started with.

The model build and the frequency sweep run inside :func:`single_blas_thread`.
"""

from __future__ import annotations

import contextlib
import functools
import os
import threading

__all__ = ["single_blas_thread"]

_lock = threading.Lock()
_state = {"depth": 0, "limiter": None}


#: what the file name of a BLAS threadpoolctl can control contains (OpenBLAS, MKL, BLIS,
#: FlexiBLAS, Arm PL)
_BLAS_NAMES = ("blas", "mkl", "blis", "armpl")


@functools.cache
def _controller():
    # numpy's and scipy's BLAS are loaded by the time MASST-py computes anything
    from threadpoolctl import ThreadpoolController

    class BlasController(ThreadpoolController):
        """threadpoolctl's controller looking at BLAS libraries only: its scan resolves
        the path of every shared object the process has mapped (about 160 once scipy and
        h5py are loaded: 25 ms, most of a first model build's BLAS set-up), and only
        BLAS libraries are limited here. A threadpoolctl without this hook scans all."""

        def _make_controller_from_path(self, filepath):
            if any(k in os.path.basename(filepath).lower() for k in _BLAS_NAMES):
                super()._make_controller_from_path(filepath)

    return BlasController()


@contextlib.contextmanager
def single_blas_thread(active: bool = True):
    """Context limiting BLAS/LAPACK to one thread (no-op when not ``active``).

    Safe to nest and to enter from several threads at once: the first entry sets the
    limit, the last exit restores the previous limits (a plain save/restore per entry
    would let one thread's exit restore several threads under another thread's feet).

    Examples
    --------
    >>> from threadpoolctl import threadpool_info
    >>> with single_blas_thread():
    ...     print({lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"})
    {1}
    """
    if not active:
        yield
        return
    with _lock:
        if _state["depth"] == 0:
            _state["limiter"] = _controller().limit(limits=1, user_api="blas")
        _state["depth"] += 1
    try:
        yield
    finally:
        with _lock:
            _state["depth"] -= 1
            if _state["depth"] == 0:
                _state["limiter"].restore_original_limits()
                _state["limiter"] = None
