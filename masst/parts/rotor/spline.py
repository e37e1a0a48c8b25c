"""The not-a-knot cubic spline through samples, evaluated at given points.

A blade mode given on stations (:class:`~masst.parts.rotor.elastic_blade.BladeMode`)
is read at the Gauss points of the modal integrals through the cubic spline that
interpolates its samples with the not-a-knot end conditions (de Boor, "A Practical
Guide to Splines", Springer, 1978, chapter IV). That is what
``scipy.interpolate.CubicSpline(x, y)`` computes; this module computes it without
``scipy.interpolate``, whose import (about 0.3-0.5 s with scipy 1.17, most of it
parsing docstrings and importing ``scipy.optimize``) would otherwise be most of the
first model build of a process. The arithmetic is scipy's, step for step:

- the slopes ``s_i`` at the stations solve the tridiagonal system of the continuity
  of the second derivative, with the two not-a-knot rows (``solve_banded``, LAPACK
  ``gtsv``, the call scipy makes);
- each interval's cubic in powers of ``t = x - x_i`` has the coefficients of the
  Hermite cubic through ``y_i, y_{i+1}`` with the slopes ``s_i, s_{i+1}``;
- a point is evaluated in the interval ``x_i <= x < x_{i+1}`` (the first or last
  interval outside the stations) as ``c_3 + c_2 t + c_1 t^2 + c_0 t^3``, summed in that
  order with ``t^2 = t t`` and ``t^3 = t^2 t`` as scipy's ``PPoly`` sums it.

``tests/test_blade_spline.py`` compares the values with ``CubicSpline``'s.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

__all__ = ["not_a_knot_spline"]


def not_a_knot_spline(x, y, points) -> np.ndarray:
    """Values at ``points`` of the not-a-knot cubic spline through ``(x, y)``.

    Parameters
    ----------
    x : array_like, shape (n,)
        Stations, strictly ascending, ``n >= 4``.
    y : array_like, shape (n,)
        Samples at the stations.
    points : array_like, shape (m,)
        Where to evaluate; outside ``[x_0, x_{n-1}]`` the end intervals' cubics
        extrapolate.

    Returns
    -------
    ndarray, shape (m,)

    Examples
    --------
    A cubic is its own not-a-knot spline:

    >>> import numpy as np
    >>> x = np.array([0.0, 1.0, 1.5, 3.0, 4.0])
    >>> values = not_a_knot_spline(x, x ** 3 - 2 * x, [0.5, 2.0, 3.5])
    >>> bool(np.allclose(values, [0.125 - 1.0, 8.0 - 4.0, 42.875 - 7.0], rtol=1e-13))
    True
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    points = np.asarray(points, dtype=float)
    n = x.size
    if x.ndim != 1 or y.shape != x.shape or n < 4:
        raise ValueError(f"not_a_knot_spline: x and y must be 1-D of equal length >= 4, "
                         f"found {x.shape} and {y.shape}")
    dx = np.diff(x)
    slope = np.diff(y) / dx
    # the slopes at the stations: continuity of y'' inside, not-a-knot at both ends
    A = np.zeros((3, n))                  # banded: upper, main and lower diagonals
    b = np.empty(n)
    A[1, 1:-1] = 2 * (dx[:-1] + dx[1:])
    A[0, 2:] = dx[:-1]
    A[-1, :-2] = dx[1:]
    b[1:-1] = 3 * (dx[1:] * slope[:-1] + dx[:-1] * slope[1:])
    A[1, 0] = dx[1]
    A[0, 1] = x[2] - x[0]
    d = x[2] - x[0]
    b[0] = ((dx[0] + 2 * d) * dx[1] * slope[0] + dx[0] ** 2 * slope[1]) / d
    A[1, -1] = dx[-2]
    A[-1, -2] = x[-1] - x[-3]
    d = x[-1] - x[-3]
    b[-1] = (dx[-1] ** 2 * slope[-2] + (2 * d + dx[-1]) * dx[-2] * slope[-1]) / d
    s = scipy.linalg.solve_banded((1, 1), A, b.reshape(n, 1), overwrite_ab=True,
                                  overwrite_b=True, check_finite=False).reshape(n)
    # the Hermite cubic of each interval, in powers of (x - x_i)
    t = (s[:-1] + s[1:] - 2 * slope) / dx
    c0, c1, c2, c3 = t / dx, (slope - s[:-1]) / dx - t, s[:-1], y[:-1]
    i = np.clip(np.searchsorted(x, points, side="right") - 1, 0, n - 2)
    h = points - x[i]
    h2 = h * h
    return 0.0 + c3[i] + c2[i] * h + c1[i] * h2 + c0[i] * (h2 * h)
