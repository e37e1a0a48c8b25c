"""Which computed eigenvalues are at ``s = 0`` to within their rounding.

An eigenvalue ``lam`` of ``A`` computed by a backward-stable solver (LAPACK's QR
algorithm: backward error ``n eps |A|_F``) lies within ``delta = kappa n eps |A|_F`` of
the exact one (Wilkinson's first-order bound; ``kappa = 1 / |y^H x|`` from the unit left
and right eigenvectors). Where ``|lam| <= delta`` the disk holds the origin and the sign
of ``Re lam`` is not determined by the computation: a rigid-body Jordan pair at 0 split
by rounding into ``+-d`` (measured on the reference helicopter with the Nehalem BLAS
kernels: +1.3e-7 rad/s with ``kappa`` 5e7, ``delta`` 13 rad/s; in a pilot-vehicle loop
+-1.4e-3 rad/s with ``kappa`` 4e6, ``delta`` 0.9 rad/s). Such poles are neutral, not
growing. A slow unstable pole that the computation resolves (``|lam| > delta``) counts.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .blas import single_blas_thread

__all__ = ["at_origin"]


def at_origin(A: np.ndarray, ev: np.ndarray) -> np.ndarray:
    """Boolean mask of the eigenvalues ``ev`` of ``A`` in the right half-plane that are at
    ``s = 0`` to within their rounding (see the module docstring).

    Each is compared with the nearest eigenvalue of LAPACK's ``geev`` (with eigenvectors,
    for ``kappa``), which is only called when some ``ev`` with a positive real part lies
    within ``sqrt(n eps) |A|_F`` of the origin, where a rounding-split Jordan pair can be.
    It runs on one BLAS thread (:func:`~masst.core.blas.single_blas_thread`), as
    :meth:`masst.System.poles` does: on a busy 2-core machine two contending OpenBLAS
    threads took about 1 s for the reference helicopter's 131 states, one thread 12-25 ms,
    and the mask then does not depend on the thread count.

    Examples
    --------
    A Jordan pair at 0 whose stiffness was rounded to 1e-14, beside a 1e6 rad^2/s^2 mode:

    >>> import numpy as np, scipy.linalg
    >>> A = scipy.linalg.block_diag([[0.0, 1.0], [-1e6, -10.0]], [[0.0, 1.0], [1e-14, 0.0]])
    >>> ev = np.linalg.eigvals(A)
    >>> sorted(np.abs(ev[at_origin(A, ev)]).round(10).tolist())
    [1e-07]
    """
    ev = np.asarray(ev)
    mask = np.zeros(ev.shape, dtype=bool)
    A = np.asarray(A, dtype=float)
    n, norm_f = A.shape[0], float(np.linalg.norm(A, "fro"))
    eps = np.finfo(float).eps
    # a Jordan pair at 0 perturbed by n eps |A| splits into +-d with d <= sqrt(n eps) |A|_F:
    # poles farther out (a crossing mode, a resolved growing one) are not examined
    cand = np.nonzero((ev.real > 0) & (np.abs(ev) <= np.sqrt(n * eps) * norm_f))[0]
    if cand.size == 0:
        return mask
    with single_blas_thread():
        w, vl, vr = scipy.linalg.eig(A, left=True, right=True)
    tiny = np.finfo(float).tiny
    kappa = 1.0 / np.maximum(np.abs(np.einsum("ij,ij->j", vl.conj(), vr)), tiny)
    delta = kappa * n * eps * norm_f
    for i in cand:
        j = int(np.argmin(np.abs(w - ev[i])))
        mask[i] = abs(ev[i]) <= delta[j]
    return mask
