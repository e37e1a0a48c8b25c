"""Elastic blades: rotating-frame flap bending and torsion modes on a moving hub.

Glossary
--------
x
    Radial position from the shaft (m); the blade spans ``x = e .. R`` (hinge at ``e``).
m(x)
    Mass per unit length (kg/m).
w_j(x), theta_j(x)
    Flap displacement (m, up) and nose-up twist (rad) of blade mode ``j`` per unit
    modal coordinate. A flap mode has ``theta_j = 0``; a torsion mode has ``w_j = 0``.
x_I
    Chordwise offset of the section centre of mass aft of the elastic axis (m): the
    centre of mass of a twisted section moves ``-x_I theta`` vertically.
mu_j, omega_j
    Generalized mass ``int m (w_j - x_I theta_j)^2 dx + int I_theta theta_j^2 dx`` and
    rotating natural frequency (rad/s, centrifugal stiffening included) at the rotor
    speed the modes were computed for.
S_j, H_j
    ``int m v_j dx`` and ``int m x v_j dx`` with the centre-of-mass vertical motion
    ``v_j = w_j - x_I theta_j``: the couplings with hub heave and hub tilt; for the
    rigid flap mode ``w = (x - e)`` they are the ``S`` and ``H = I + e S`` of
    :mod:`masst.parts.rotor.blade`.

Every term of the rigid blade of :mod:`masst.parts.rotor.blade` that involves the flap
angle holds for any out-of-plane displacement field ``v_j``: inertia with hub heave
(``S_j``), hub tilt (``H_j``), the Coriolis terms of hub angular rates (``2 Omega H_j``)
and the centrifugal hub moment (``Omega^2 H_j``), with ``mu_j omega_j^2`` in place of the
flap stiffness. So the rigid flap is the special case of one mode ``w = x - e``. The
modes are orthogonal in the blade mass and stiffness (one blade's modes do not couple
through its own inertia), except the flap-torsion inertia coupling ``int m w_i (-x_I
theta_j) dx`` of a centre-of-mass offset, which is kept. Aerodynamics: quasi-steady strip
theory in hover as for the rigid blade (normal velocity from ``w_j'``s rates and hub
motion; twist adds pitch, ``0.5 rho a c U^2 theta_j`` lift per span). Neglected: the
centrifugal flap-torsion coupling of the offset centre of mass (propeller moment terms
beyond the torsion frequency), lag bending (lag stays the rigid hinged mode), blade
sweep and pre-cone.

Modes come from :func:`hinged_blade_modes` (a finite-element model of the rotating
hinged beam with centrifugal stiffening) or from imported frequencies and shapes
(:meth:`BladeMode.from_samples`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ...errors import DimensionError, ValidationError
from .blade import Blade, assemble_blades
from .spline import not_a_knot_spline

__all__ = ["BladeMode", "ElasticBlade", "hinged_blade_modes", "torsion_mode",
           "elastic_blade_matrices", "elastic_rotor_rotating_frame"]

_GAUSS = np.polynomial.legendre.leggauss(24)
_GAUSS_ELEMENT = np.polynomial.legendre.leggauss(4)  # exact for the element's quadratic tension


@dataclass(frozen=True)
class BladeMode:
    """One rotating-frame blade mode: flap shape ``w(x)``, twist ``theta(x)`` on stations.

    Attributes
    ----------
    name : str
        Coordinate name (``flap1``, ``torsion1``...).
    kind : str
        ``"flap"`` or ``"torsion"``.
    freq_hz : float
        Rotating natural frequency (Hz) at ``omega`` (centrifugal stiffening included).
    x : ndarray, shape (ns,)
        Radial stations (m from the shaft), ascending, from the hinge to the tip.
    w, theta : ndarray, shape (ns,)
        Flap displacement (m) and twist (rad) per unit modal coordinate at ``x``.
    damping : float
        Structural damping ratio of the mode.
    hinge_slope : float
        Flap rotation at the hinge per unit coordinate (rad), for pitch-flap coupling.
    """

    name: str
    kind: str
    freq_hz: float
    x: np.ndarray
    w: np.ndarray
    theta: np.ndarray
    damping: float = 0.0
    hinge_slope: float = 0.0

    def __post_init__(self):
        if self.kind not in ("flap", "torsion"):
            raise ValidationError(f"BladeMode {self.name!r}: kind must be 'flap' or 'torsion', "
                                  f"found {self.kind!r}")
        x, w, th = (np.asarray(a, dtype=float) for a in (self.x, self.w, self.theta))
        if x.ndim != 1 or x.size < 2 or w.shape != x.shape or th.shape != x.shape:
            raise DimensionError(f"BladeMode {self.name!r}: x, w, theta must be 1-D of equal "
                                 f"length >= 2, found {x.shape}, {w.shape}, {th.shape}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(w)) and np.all(np.isfinite(th))):
            raise ValidationError(f"BladeMode {self.name!r}: non-finite stations or shapes")
        if np.any(np.diff(x) <= 0):
            raise ValidationError(f"BladeMode {self.name!r}: stations x must be ascending")
        if not np.isfinite(self.freq_hz) or self.freq_hz <= 0 or not 0 <= self.damping < 1:
            raise ValidationError(f"BladeMode {self.name!r}: need freq_hz > 0 and 0 <= damping "
                                  f"< 1, found {self.freq_hz!r}, {self.damping!r}")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "w", w)
        object.__setattr__(self, "theta", th)

    @classmethod
    def from_samples(cls, name: str, kind: str, freq_hz: float, x, shape, damping: float = 0.0,
                     hinge_slope: float | None = None) -> BladeMode:
        """An imported mode: frequency and one shape (flap ``w`` in m or torsion ``theta``
        in rad per unit coordinate) at stations ``x`` (m from the shaft)."""
        x = np.asarray(x, dtype=float)
        shape = np.asarray(shape, dtype=float)
        zero = np.zeros_like(shape)
        w, th = (shape, zero) if kind == "flap" else (zero, shape)
        if hinge_slope is None:
            hinge_slope = float((w[1] - w[0]) / (x[1] - x[0])) if kind == "flap" else 0.0
        return cls(name, kind, float(freq_hz), x, w, th, float(damping), float(hinge_slope))

    def at(self, x) -> tuple[np.ndarray, np.ndarray]:
        """``w`` and ``theta`` at radii ``x``: the not-a-knot cubic spline of the samples
        (``scipy.interpolate.CubicSpline``'s values, computed without importing it:
        :mod:`~masst.parts.rotor.spline`), linear for fewer than 4 stations."""
        if self.x.size >= 4:
            return (not_a_knot_spline(self.x, self.w, x),
                    not_a_knot_spline(self.x, self.theta, x))
        return np.interp(x, self.x, self.w), np.interp(x, self.x, self.theta)


@dataclass(frozen=True)
class ElasticBlade:
    """A blade with elastic modes: rigid-blade data (mass, hinge, radius, lag) + modes.

    Attributes
    ----------
    blade : Blade
        Hinge offset, radius, mass moments (the lag hinge, the hub inertia terms and
        the rigid lag mode use them).
    modes : tuple of BladeMode
        Flap and torsion modes (the rigid flap, if any, is one of them).
    mass_per_length : float
        Uniform ``m`` (kg/m) over ``x = e .. R`` used for the modal integrals.
    cg_offset : float
        ``x_I`` (m), centre of mass aft of the elastic axis.
    torsion_inertia_per_length : float
        ``I_theta`` (kg m) about the elastic axis.
    omega : float
        Rotor speed (rad/s) the modes were computed for.
    """

    blade: Blade
    modes: tuple
    mass_per_length: float
    omega: float
    cg_offset: float = 0.0
    torsion_inertia_per_length: float = 0.0

    def __post_init__(self):
        if not isinstance(self.blade, Blade):
            raise ValidationError("ElasticBlade: blade must be a Blade")
        modes = tuple(self.modes)
        if not modes or not all(isinstance(m, BladeMode) for m in modes):
            raise ValidationError("ElasticBlade: modes must be a non-empty sequence of BladeMode")
        names = [m.name for m in modes]
        if len(set(names)) != len(names):
            raise ValidationError(f"ElasticBlade: repeated mode names {names}")
        object.__setattr__(self, "modes", modes)

    def integrals(self) -> dict:
        """Modal integrals over the span (Gauss-Legendre, 24 points): ``mu``, ``S``,
        ``H`` per mode, ``coupling`` (flap-torsion inertia), stations and shapes for the
        aerodynamics. Computed once per blade (they do not depend on the azimuth, and the
        multiblade averaging asks for them at every azimuth sample of every blade); the
        arrays are read-only."""
        cached = self.__dict__.get("_integrals")
        if cached is not None:
            return cached
        e, R = self.blade.hinge_offset, self.blade.radius
        g, wq = _GAUSS
        x = e + 0.5 * (R - e) * (g + 1)
        wq = 0.5 * (R - e) * wq
        m, xi, it = self.mass_per_length, self.cg_offset, self.torsion_inertia_per_length
        shapes = [md.at(x) for md in self.modes]
        W = np.array([w for w, _ in shapes])                   # (n, ng)
        TH = np.array([th for _, th in shapes])
        V = W - xi * TH                                        # centre-of-mass motion
        Mmm = (V * (m * wq)) @ V.T + (TH * (it * wq)) @ TH.T
        result = {"x": x, "wq": wq, "W": W, "TH": TH, "M": Mmm,
                  "S": V @ (m * wq), "H": V @ (m * wq * x)}
        for value in result.values():
            value.setflags(write=False)
        self.__dict__["_integrals"] = result  # a frozen dataclass: bypass __setattr__
        return result


def _beam_elements(xs, EI, m, tension):
    """Hermite flap elements between the stations ``xs``: bending, consistent mass and the
    geometric stiffness of the tension ``tension(x)`` (4-point Gauss-Legendre, exact for
    the quadratic centrifugal one), as stacks (n_e, 4, 4) of stiffness (with the geometric
    one) and mass. All elements at once, each with the operations of one element at a time
    in the same order (the scalars per element, the 4 x 4 products over the stack): a
    rotor-speed rebuild runs this per speed, and 24 elements cost 4 ms one at a time."""
    ne = xs.size - 1
    L = np.array([xs[i + 1] - xs[i] for i in range(ne)])
    k_scale = np.array([EI / Li ** 3 for Li in L])[:, None, None]
    m_scale = np.array([m * Li / 420 for Li in L])[:, None, None]
    one = np.ones(ne)
    k = k_scale * np.array([[12 * one, 6 * L, -12 * one, 6 * L],
                            [6 * L, 4 * L * L, -6 * L, 2 * L * L],
                            [-12 * one, -6 * L, 12 * one, -6 * L],
                            [6 * L, 2 * L * L, -6 * L, 4 * L * L]]).transpose(2, 0, 1)
    mm = m_scale * np.array([[156 * one, 22 * L, 54 * one, -13 * L],
                             [22 * L, 4 * L * L, 13 * L, -3 * L * L],
                             [54 * one, 13 * L, 156 * one, -22 * L],
                             [-13 * L, -3 * L * L, -22 * L, 4 * L * L]]).transpose(2, 0, 1)
    g, wq = _GAUSS_ELEMENT
    kg = np.zeros((ne, 4, 4))
    for gi, wi in zip(g, wq, strict=True):
        s = 0.5 * (gi + 1)
        coef = np.array([0.5 * wi * L[i] * tension(xs[i] + s * L[i]) for i in range(ne)])
        dN = np.array([(-6 * s + 6 * s * s) / L, (1 - 4 * s + 3 * s * s) * one,
                       (6 * s - 6 * s * s) / L, (-2 * s + 3 * s * s) * one]).T   # (ne, 4)
        kg += coef[:, None, None] * (dN[:, :, None] * dN[:, None, :])
    return k + kg, mm


def hinged_blade_modes(*, radius: float, hinge_offset: float, mass_per_length: float,
                       flap_stiffness: float, omega: float, n_modes: int = 2,
                       n_elements: int = 24, damping: float = 0.0) -> list[BladeMode]:
    """Flap modes of a rotating uniform hinged beam (finite elements, centrifugal stiffening).

    Euler-Bernoulli beam from the flap hinge (``w = 0``, moment free) to the free tip,
    tension ``T(x) = m Omega^2 (R^2 - x^2) / 2``; Hermite cubic elements. The first
    mode is the (nearly rigid) flap about the hinge; mass-normalized shapes.

    Parameters
    ----------
    radius, hinge_offset : float
        ``R`` and ``e`` (m).
    mass_per_length, flap_stiffness : float
        ``m`` (kg/m) and ``EI`` (N m^2).
    omega : float
        Rotor speed (rad/s).
    n_modes, n_elements : int
    damping : float
        Structural damping ratio of each mode.

    Returns
    -------
    list of BladeMode
        ``flap1 .. flap<n_modes>``, ascending frequency.

    Examples
    --------
    A very stiff blade without offset: the first mode is the rigid flap at 1/rev, to
    4 digits: its eigenvalue is computed to about ``eps lambda_max / lambda_1`` = 3e-5
    relative (the stiff elements make ``lambda_max / lambda_1`` = 1.5e11).

    >>> modes = hinged_blade_modes(radius=6.0, hinge_offset=0.0, mass_per_length=40 / 6,
    ...                            flap_stiffness=1e9, omega=30.0, n_modes=1)
    >>> round(modes[0].freq_hz * 2 * 3.141592653589793 / 30.0, 4)
    1.0
    """
    if not 0 <= hinge_offset < radius or mass_per_length <= 0 or flap_stiffness <= 0 or omega <= 0:
        raise ValidationError("hinged_blade_modes: need 0 <= hinge_offset < radius and positive "
                              "mass_per_length, flap_stiffness, omega")
    xs = np.linspace(hinge_offset, radius, n_elements + 1)
    n = 2 * xs.size
    K, M = np.zeros((n, n)), np.zeros((n, n))
    def tension(x):
        return 0.5 * mass_per_length * omega ** 2 * (radius ** 2 - x ** 2)

    ke, me = _beam_elements(xs, flap_stiffness, mass_per_length, tension)
    for i in range(n_elements):
        K[2 * i:2 * i + 4, 2 * i:2 * i + 4] += ke[i]
        M[2 * i:2 * i + 4, 2 * i:2 * i + 4] += me[i]
    free = np.arange(1, n)  # hinge: w = 0, slope free
    lam, V = scipy.linalg.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)],
                               subset_by_index=[0, n_modes - 1])
    out = []
    for j in range(n_modes):
        q = np.zeros(n)
        q[free] = V[:, j]
        w = q[0::2]
        if w[-1] < 0:
            q = -q
        out.append(BladeMode(f"flap{j + 1}", "flap", float(np.sqrt(lam[j]) / (2 * np.pi)), xs,
                             q[0::2], np.zeros_like(xs), damping, float(q[1])))
    return out


def torsion_mode(*, radius: float, hinge_offset: float, freq_hz: float,
                 torsion_inertia_per_length: float, name: str = "torsion1",
                 damping: float = 0.0, n_stations: int = 25) -> BladeMode:
    """First torsion mode of a uniform blade on a pitch-link spring: linear twist from
    the root (the pitch link's share) to the tip, normalized to ``int I_theta theta^2 = 1``.

    ``freq_hz`` is the rotating torsion frequency (the control-system and blade
    stiffness plus the propeller moment ``I_theta Omega^2``), given as data.
    """
    x = np.linspace(hinge_offset, radius, n_stations)
    L = radius - hinge_offset
    shape = 0.5 + 0.5 * (x - hinge_offset) / L  # half the tip twist at the root (pitch link)
    norm = np.sqrt(torsion_inertia_per_length * L * (0.25 + 0.25 + 1 / 12))  # int (a + b s)^2
    return BladeMode(name, "torsion", float(freq_hz), x, np.zeros_like(x), shape / norm,
                     float(damping), 0.0)


def elastic_blade_matrices(eb: ElasticBlade, *, omega: float, psi: float, lock: float = 0.0,
                           cd0: float = 0.0, lift_slope: float = 2 * np.pi,
                           delta3_deg: float | None = None, lag: bool = True):
    """Rotating-frame matrices of one elastic blade on the hub at azimuth ``psi``.

    Coordinates ``[modes..., zeta (if lag), x, y, z, rx, ry, rz]``; see the module
    docstring for the terms. With one mode ``w = x - e`` (no torsion, the blade's
    ``m``, ``S``, ``I``) this is :func:`masst.parts.rotor.blade.blade_matrices`.

    Returns
    -------
    M, C, K : ndarray, shape (d, d)
    b : ndarray, shape (d,)
        Generalized force per rad of this blade's pitch.
    """
    from .blade import _full_blade

    b = eb.blade
    tan_d3 = np.tan(np.deg2rad(delta3_deg)) if delta3_deg else 0.0
    # the rigid blade in vacuum gives the lag and hub inertia terms (flap row/col dropped)
    M8, C8, K8, _ = _full_blade(b, omega, psi, 0.0, 0.0, lift_slope, 0.0)
    keep = ([1] if lag else []) + list(range(2, 8))
    nm = len(eb.modes)
    d = nm + len(keep)
    M, C, K = np.zeros((d, d)), np.zeros((d, d)), np.zeros((d, d))
    ix = np.ix_(range(nm, d), range(nm, d))
    kk = np.ix_(keep, keep)
    M[ix], C[ix], K[ix] = M8[kk], C8[kk], K8[kk]
    I = eb.integrals()
    W = omega
    c, s = np.cos(psi), np.sin(psi)
    hz = nm + (1 if lag else 0) + 2  # index of hub z
    rx, ry = hz + 1, hz + 2
    M[:nm, :nm] = I["M"]
    for j, md in enumerate(eb.modes):
        Sj, Hj, mu = I["S"][j], I["H"][j], I["M"][j, j]
        wj = 2 * np.pi * md.freq_hz
        K[j, j] = mu * wj * wj
        C[j, j] = 2 * md.damping * wj * mu
        M[j, hz] = M[hz, j] = Sj
        M[j, rx] = M[rx, j] = Hj * s
        M[j, ry] = M[ry, j] = -Hj * c
        C[j, rx], C[j, ry] = 2 * W * Hj * c, 2 * W * Hj * s
        K[rx, j], K[ry, j] = W * W * Hj * s, -W * W * Hj * c
    bp = np.zeros(d)
    if lock > 0:
        e = b.hinge_offset
        x, wq = I["x"], I["wq"]
        rho_ac = lock * b.inertia / b.radius ** 4
        rho_cd = rho_ac * cd0 / lift_slope
        U = W * x
        one, zero = np.ones_like(x), np.zeros_like(x)
        lag_n = [zero] if lag else []
        lag_t = [-(x - e)] if lag else []
        # velocity normal to (gn) and along (gt) the blade per coordinate rate
        gn = np.column_stack(list(I["W"]) + lag_n + [zero, zero, one, x * s, -x * c, zero])
        gt = np.column_stack([zero] * nm + lag_t + [-s * one, c * one, zero, zero, zero, x])
        C += (gn.T * (wq * 0.5 * rho_ac * U)) @ gn + (gt.T * (wq * rho_cd * U)) @ gt
        lift_pitch = wq * 0.5 * rho_ac * U * U                 # lift per rad of pitch
        bp = gn.T @ lift_pitch
        for j, md in enumerate(eb.modes):
            # twist adds pitch; pitch-flap coupling turns the hinge slope into pitch
            K[:, j] -= gn.T @ (lift_pitch * I["TH"][j])
            if tan_d3:
                K[:, j] += tan_d3 * md.hinge_slope * bp
    return M, C, K, bp


def elastic_rotor_rotating_frame(eb: ElasticBlade, *, n_blades: int, omega: float, psi: float,
                                 lock: float = 0.0, cd0: float = 0.0,
                                 lift_slope: float = 2 * np.pi, delta3_deg: float | None = None,
                                 lag: bool = True):
    """Whole rotor on its hub at azimuth ``psi``: ``[blade 1 (modes, lag), ..., hub (6)]``.

    Returns ``M, C, K`` (N p + 6 square) and ``B`` (N p + 6, N): generalized forces
    per rad of each blade's pitch.
    """
    return assemble_blades(
        lambda psi_k: elastic_blade_matrices(eb, omega=omega, psi=psi_k, lock=lock, cd0=cd0,
                                             lift_slope=lift_slope, delta3_deg=delta3_deg,
                                             lag=lag),
        n_blades=n_blades, psi=psi, per_blade=len(eb.modes) + (1 if lag else 0), n_hub=6)
