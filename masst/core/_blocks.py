"""Block-diagonal stacking for the coupling and the interconnection."""

from __future__ import annotations

import numpy as np

__all__ = ["block_diag"]


def block_diag(mats, rows: int | None = None, cols: int | None = None) -> np.ndarray:
    """Block-diagonal matrix of 2-D float arrays, optionally of a given total size.

    The same copies as ``scipy.linalg.block_diag``, without its per-call array-API
    dispatch, which cost more than the copies on a rebuild. ``rows``/``cols`` give the
    size when blocks may be empty in one dimension (a block with no inputs still has
    its states).

    Examples
    --------
    >>> block_diag([np.ones((1, 2)), 2 * np.ones((1, 1))])
    array([[1., 1., 0.],
           [0., 0., 2.]])
    """
    rows = sum(m.shape[0] for m in mats) if rows is None else rows
    cols = sum(m.shape[1] for m in mats) if cols is None else cols
    out = np.zeros((rows, cols))
    r = c = 0
    for m in mats:
        out[r:r + m.shape[0], c:c + m.shape[1]] = m
        r += m.shape[0]
        c += m.shape[1]
    return out
