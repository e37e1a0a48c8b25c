"""The blade modes' not-a-knot spline (masst.parts.rotor.spline) against scipy's CubicSpline.

Both solve the same tridiagonal system for the slopes and evaluate the same cubics, so
they agree to the rounding of that solve: a backward-stable tridiagonal solve (LAPACK
``gtsv``, partial pivoting) returns slopes exact for a system perturbed by ``c n eps``
times its entries, which moves them by ``cond(A) c n eps`` relative; the spline value
at a point is linear in the samples, ``v = Phi y``, so it moves by at most
``cond(A) c n eps (|Phi| |y|)`` there (``Phi`` from scipy's spline of the unit samples).
The cubics' evaluation adds a few roundings of its terms, inside the ``c n`` allowance.
"""

from __future__ import annotations

import numpy as np
import pytest
from error_bounds import C_LAPACK, EPS, assert_within

from masst.parts.rotor.elastic_blade import _GAUSS, BladeMode, hinged_blade_modes, torsion_mode
from masst.parts.rotor.spline import not_a_knot_spline


def _system(x):
    """The dense not-a-knot slope system (scipy's banded one written out)."""
    n = x.size
    dx = np.diff(x)
    A = np.zeros((n, n))
    for i in range(1, n - 1):
        A[i, i - 1], A[i, i], A[i, i + 1] = dx[i], 2 * (dx[i - 1] + dx[i]), dx[i - 1]
    A[0, 0], A[0, 1] = dx[1], x[2] - x[0]
    A[-1, -1], A[-1, -2] = dx[-2], x[-1] - x[-3]
    return A


def _bound(x, y, points):
    from scipy.interpolate import CubicSpline

    n = x.size
    phi = CubicSpline(x, np.eye(n))(points)            # (m, n): values per unit sample
    cond = np.linalg.cond(_system(x), 1)
    return C_LAPACK * n * EPS * cond * (np.abs(phi) @ np.abs(y))


def _cases():
    rng = np.random.default_rng(20261217)
    for _ in range(60):
        n = int(rng.integers(4, 40))
        x = np.cumsum(rng.uniform(0.05, 1.0, n)) - rng.uniform(0, 3)
        y = rng.normal(size=n) * 10.0 ** rng.integers(-4, 4)
        points = np.concatenate([rng.uniform(x[0] - 0.3, x[-1] + 0.3, 25), x])
        yield x, y, points


def test_values_agree_with_scipy_cubic_spline_to_the_solve_rounding():
    from scipy.interpolate import CubicSpline

    for x, y, points in _cases():
        assert_within(not_a_knot_spline(x, y, points), CubicSpline(x, y)(points),
                      _bound(x, y, points), "not-a-knot spline vs CubicSpline")


def test_a_cubic_is_reproduced():
    # the not-a-knot spline of a cubic is the cubic (closed form, independent of scipy)
    x = np.array([0.25, 0.7, 1.1, 2.0, 3.2, 4.1, 6.0])
    p = np.polynomial.Polynomial([0.3, -1.2, 0.8, -0.15])
    points = np.linspace(0.0, 6.5, 41)
    y = p(x)
    assert_within(not_a_knot_spline(x, y, points), p(points), _bound(x, y, points) + 16 * EPS
                  * np.polynomial.Polynomial(np.abs(p.coef))(np.abs(points)), "cubic")


def test_blade_modes_read_at_the_gauss_points_as_cubic_spline_reads_them():
    from scipy.interpolate import CubicSpline

    modes = hinged_blade_modes(radius=6.0, hinge_offset=0.25, mass_per_length=40 / 5.75,
                               flap_stiffness=5e4, omega=34.56, n_modes=3)
    modes.append(torsion_mode(radius=6.0, hinge_offset=0.25, freq_hz=24.7,
                              torsion_inertia_per_length=0.07))
    g, _ = _GAUSS
    x = 0.25 + 0.5 * 5.75 * (g + 1)
    for md in modes:
        w, th = md.at(x)
        assert_within(w, CubicSpline(md.x, md.w)(x), _bound(md.x, md.w, x), md.name)
        assert_within(th, CubicSpline(md.x, md.theta)(x), _bound(md.x, md.theta, x), md.name)


def test_fewer_than_four_stations_interpolate_linearly():
    md = BladeMode("flap1", "flap", 5.0, [0.0, 1.0, 3.0], [0.0, 1.0, 2.0], [0.0, 0.0, 0.0])
    w, th = md.at([0.5, 2.0])
    assert w.tolist() == [0.5, 1.5] and th.tolist() == [0.0, 0.0]


def test_bad_samples_are_refused():
    with pytest.raises(ValueError, match="length >= 4"):
        not_a_knot_spline([0.0, 1.0, 2.0], [1.0, 2.0, 3.0], [0.5])
