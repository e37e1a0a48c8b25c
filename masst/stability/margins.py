"""Gain, phase and delay margins of a SISO loop, from the state-space model.

Glossary
--------
L(s)
    Loop transfer function, a SISO :class:`~masst.System`. Convention: the loop
    is closed by *negative unity feedback*, the closed loop is stable when
    ``1 + L(s)`` has no zeros in the right half plane, and the critical point
    of the Nyquist curve is ``-1``. For the pilot-vehicle loop of
    :func:`masst.stability.pilot_vehicle_loop` this is
    ``L = -H_ztheta G H_BDFT`` (domain spec 8.1).
gain crossing
    ``|L(jw)| = 1``; phase margin ``PM = angle(L) + 180 deg`` wrapped to
    ``[-180, 180)``.
phase crossing
    ``L(jw)`` on the negative real axis (``Im L = 0``, ``Re L < 0``), including
    ``w = 0`` when ``L(0) < 0``; gain margin ``GM = 1/|L|`` (factor),
    ``20 log10(GM)`` dB.
delay margin
    Smallest pure delay that brings a gain crossing onto ``-1``:
    ``(PM mod 360) (pi/180) / w``.
fixed modes
    Eigenvalues of the loop that are uncontrollable or unobservable (e.g. the
    rigid-body heave position, or a pilot-model integrator cancelled by the
    plant's zero at ``s = 0``): no feedback gain moves them.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from ..core.frequency_grid import frequency_grid
from ..core.system import System
from ..errors import DimensionError, ValidationError
from ._grid import feature_grid, feature_range, refine_grid
from ._linalg import (
    HessenbergEvaluator,
    at_origin,
    closed_loop_eigvals,
    exact_evaluator,
    minimal_part,
    reduced_loop,
    transmission_zeros,
)

__all__ = ["Crossing", "Margins", "margins", "closed_loop_poles", "damping_ratio"]


@dataclass(frozen=True)
class Crossing:
    """One crossing of the Nyquist curve ``L(jw)``, ``w >= 0``.

    Attributes
    ----------
    kind : {"gain", "phase"}
        ``"gain"``: ``|L| = 1``; ``"phase"``: ``L`` on the negative real axis.
    freq_hz : float
        Frequency of the crossing (Hz).
    value : complex
        ``L(j 2 pi freq_hz)``.
    direction : int
        ``+1``/``-1``: sign of ``d|L|/dw`` (gain crossing) or of
        ``d Im L / dw`` (phase crossing); 0 at ``w = 0`` when unknown.
    """

    kind: str
    freq_hz: float
    value: complex
    direction: int

    @property
    def omega(self) -> float:
        """Angular frequency (rad/s)."""
        return 2.0 * np.pi * self.freq_hz

    @property
    def phase_margin_deg(self) -> float:
        """Phase margin of a gain crossing (deg, in [-180, 180)); nan otherwise."""
        if self.kind != "gain":
            return float("nan")
        return float(np.remainder(np.angle(self.value, deg=True), 360.0) - 180.0)

    @property
    def gain_margin(self) -> float:
        """Gain margin factor ``1/|L|`` of a phase crossing; nan otherwise."""
        if self.kind != "phase":
            return float("nan")
        mag = abs(self.value)
        return float("inf") if mag == 0 else 1.0 / mag

    @property
    def gain_margin_db(self) -> float:
        """Gain margin of a phase crossing in dB; nan otherwise."""
        return float(20.0 * np.log10(self.gain_margin)) if self.kind == "phase" else float("nan")

    @property
    def delay_margin_s(self) -> float:
        """Delay that moves this gain crossing onto -1 (s); nan for phase crossings."""
        if self.kind != "gain":
            return float("nan")
        if self.omega == 0:
            return float("inf")
        pm = np.remainder(self.phase_margin_deg, 360.0)
        return float(np.deg2rad(pm) / self.omega)


@dataclass(frozen=True, eq=False)
class Margins:
    """Stability margins of a SISO loop (negative unity feedback, critical point -1).

    Attributes
    ----------
    gain_margin_db, gain_margin : float
        Critical gain margin (the phase crossing whose ``|GM dB|`` is smallest),
        in dB and as a factor; ``inf`` when there is no phase crossing.
    phase_crossover_hz : float
        Frequency of that phase crossing (Hz), nan when none.
    phase_margin_deg : float
        Critical phase margin (the gain crossing with the smallest ``|PM|``),
        deg; ``inf`` when there is no gain crossing.
    gain_crossover_hz : float
        Frequency of that gain crossing (Hz), nan when none.
    delay_margin_s : float
        Smallest delay margin over the gain crossings (s), ``inf`` when none.
    stability_margin : float
        Smallest distance ``|1 + L(jw)|`` of the curve from -1.
    stability_margin_hz : float
        Where it occurs (Hz).
    crossings : tuple of Crossing
        Every gain and phase crossing found, sorted by frequency.
    closed_loop_poles : ndarray, complex (n,)
        Eigenvalues of the closed loop (rad/s), fixed modes included, sorted by
        decreasing real part.
    closed_loop_damping : ndarray, float (n,)
        Damping ratios ``-Re/|lambda|`` of those poles (nan for ``lambda = 0``).
    fixed_modes : ndarray, complex (k,)
        Loop eigenvalues that feedback cannot move (see module glossary).
    open_loop_rhp_poles : int
        Poles of the minimal loop with positive real part.
    encirclements : int or None
        Counter-clockwise encirclements of -1 by the full Nyquist curve, from
        the phase crossings; None when the curve passes through -1, when the
        minimal loop has poles on the imaginary axis, or when ``L(inf) <= -1``.
    stable : bool
        Closed loop asymptotically stable (from the eigenvalues; fixed modes on
        the imaginary axis, i.e. neutral drift, are tolerated).
    freq_range_hz : (float, float)
        Frequency range searched (Hz).
    n_points : int
        Number of frequency points evaluated on the refined grid.
    """

    gain_margin_db: float
    gain_margin: float
    phase_crossover_hz: float
    phase_margin_deg: float
    gain_crossover_hz: float
    delay_margin_s: float
    stability_margin: float
    stability_margin_hz: float
    crossings: tuple[Crossing, ...]
    closed_loop_poles: np.ndarray
    closed_loop_damping: np.ndarray
    fixed_modes: np.ndarray
    open_loop_rhp_poles: int
    encirclements: int | None
    stable: bool
    freq_range_hz: tuple[float, float]
    n_points: int

    @property
    def gain_crossings(self) -> tuple[Crossing, ...]:
        """The crossings with ``|L| = 1``."""
        return tuple(c for c in self.crossings if c.kind == "gain")

    @property
    def phase_crossings(self) -> tuple[Crossing, ...]:
        """The crossings of the negative real axis."""
        return tuple(c for c in self.crossings if c.kind == "phase")

    @property
    def closed_loop_freq_hz(self) -> np.ndarray:
        """Natural frequencies ``|lambda| / 2 pi`` of the closed-loop poles (Hz)."""
        return np.abs(self.closed_loop_poles) / (2.0 * np.pi)


def damping_ratio(poles) -> np.ndarray:
    """Damping ratios ``-Re(lambda)/|lambda|`` (nan where ``lambda = 0``).

    Examples
    --------
    >>> import numpy as np
    >>> damping_ratio(np.array([-1 + 1j, -2.0])).round(4)
    array([0.7071, 1.    ])
    """
    poles = np.asarray(poles, dtype=complex)
    mag = np.abs(poles)
    out = np.full(poles.shape, np.nan)
    nz = mag > 0
    out[nz] = -poles.real[nz] / mag[nz]
    return out


def _siso(loop, where: str) -> System:
    if not isinstance(loop, System):
        raise ValidationError(f"{where}: the loop must be a masst.System, found {type(loop).__name__}")
    if loop.n_inputs != 1 or loop.n_outputs != 1:
        raise DimensionError(f"{where}: loop {loop.name!r} must be SISO (the loop transfer "
                             f"function), found {loop.n_outputs} outputs x {loop.n_inputs} inputs")
    return loop


def _sorted_poles(poles: np.ndarray) -> np.ndarray:
    poles = np.asarray(poles, dtype=complex)
    return poles[np.lexsort((poles.imag, -poles.real))]


def closed_loop_poles(loop: System, gain: float = 1.0, *, rtol: float = 1e-9) -> np.ndarray:
    """Eigenvalues of the loop closed by ``u = -gain * y`` (rad/s), fixed modes included.

    Parameters
    ----------
    loop : System
        SISO loop transfer function.
    gain : float
        Loop gain multiplier (e.g. a gear ratio when ``loop`` is at unit gear).
    rtol : float
        Rank tolerance of the minimal-part decomposition.

    Returns
    -------
    ndarray, complex
        Sorted by decreasing real part.

    Examples
    --------
    ``L = 2/(s + 1)`` closes to ``s + 3 = 0``:

    >>> from masst import System
    >>> L = System([[-1.0]], [[1.0]], [[2.0]], [[0.0]], inputs=["e"], outputs=["y"])
    >>> closed_loop_poles(L)
    array([-3.+0.j])
    """
    loop = _siso(loop, "closed_loop_poles")
    mp = minimal_part(loop.A, loop.B, loop.C, loop.D, rtol)
    ev = closed_loop_eigvals(mp, gain, owner=f"loop {loop.name!r}")
    return _sorted_poles(np.concatenate([ev, mp.fixed_modes]))


@dataclass(frozen=True, eq=False)
class _Grid:
    """The search grid of a loop at unit gain, refined, and what does not depend on the gain.

    For ``g > 0`` the loop ``g L`` has the values ``g L(jw)``: the refinement (phase and
    log-magnitude steps) and the phase crossings (``Im L / |L| = 0``, ``Re L < 0``) are
    those of ``L``; only the gain crossings and the distance from -1 move with ``g``.
    """

    omega: np.ndarray
    values: np.ndarray
    phase_roots: tuple[tuple[float, int], ...]


class _Loop:
    """Minimal realization of a SISO loop with exact point evaluation.

    :meth:`scaled` gives the loop times a gain from the same decompositions
    (minimal part, Hessenberg form, poles, zeros, search grids): a gear ratio
    scales the loop.

    The grid is swept on the minimal part; every value a margin is read from (the
    crossings, their brackets, the distance from -1) comes from :meth:`at`, the
    balanced loop without its structural states (:func:`exact_evaluator`), whose
    values do not depend on the rank decisions or on the rounding of the staircases.
    """

    def __init__(self, loop: System, rtol: float):
        self.system = loop
        self.rtol = rtol
        self.gain = 1.0
        self.base = self
        self.grids: dict = {}   # grid key -> _Grid of the unit-gain loop, shared when scaled
        reduced = reduced_loop(loop.A, loop.B, loop.C)   # what both start from
        self.mp = minimal_part(loop.A, loop.B, loop.C, loop.D, rtol, reduced=reduced)
        self.eval = HessenbergEvaluator(self.mp.A, self.mp.B, self.mp.C, self.mp.D)
        self.exact = exact_evaluator(loop.A, loop.B, loop.C, loop.D, reduced=reduced)
        self.poles = self.mp.poles()
        self.zeros = transmission_zeros(self.mp.A, self.mp.B, self.mp.C, self.mp.D,
                                        poles=self.poles)
        scale = max(1.0, float(np.abs(self.poles).max(initial=0.0)))
        self.axis_tol = 1e-10 * scale
        self.axis_poles = self.poles[np.abs(self.poles.real) <= self.axis_tol]

    def scaled(self, gain: float) -> _Loop:
        """``gain`` times this loop (recomputed where the minimal part would change)."""
        from .loops import scaled_loop

        if self.base is not self:
            return self.base.scaled(self.gain * float(gain))
        mp = self.mp.scaled(float(gain), self.rtol)
        if mp is None:
            return _Loop(scaled_loop(self.system, float(gain)), self.rtol)
        if mp is self.mp:
            return self
        new = object.__new__(_Loop)
        new.system, new.rtol, new.mp = self.system, self.rtol, mp
        new.gain, new.base, new.grids = float(gain), self, self.grids
        new.eval = self.eval.scaled(float(gain))
        new.exact = self.exact.scaled(float(gain))
        new.poles, new.zeros = self.poles, self.zeros   # zeros of g L are those of L (g > 0)
        new.axis_tol, new.axis_poles = self.axis_tol, self.axis_poles
        return new

    def __call__(self, omega) -> np.ndarray:
        return self.eval(1j * np.atleast_1d(np.asarray(omega, dtype=float)))[0, 0]

    def at(self, omega: float) -> complex:
        """``L(j omega)`` from the accurate evaluator (:func:`exact_evaluator`)."""
        return complex(self.exact.point(1j * float(omega))[0, 0])


#: Minimal loops with at least this many states are swept by :mod:`masst.sweep` on the
#: initial grid (its decompositions pay off there); smaller ones by the exact Hessenberg
#: evaluator, which also does every refinement and root-finding evaluation.
SWEEP_MIN_STATES = 40


def _grid_values(lp: _Loop, omega: np.ndarray) -> np.ndarray:
    """The loop on the initial grid."""
    if lp.mp.A.shape[0] < SWEEP_MIN_STATES:
        return lp(omega)
    from ..sweep import frequency_response

    mp = lp.mp
    sys_min = System(mp.A, mp.B, mp.C, mp.D, inputs=["e"], outputs=["y"], name="loop_min")
    # the real Schur form, as "auto" ends up choosing for these loops (their eigenvector
    # condition is far above its limit) without first paying for the eigenvector test
    return np.array(frequency_response(sys_min, omega / (2.0 * np.pi), method="schur")
                    .response[0, 0])


def _search_grid(lp: _Loop, freq_hz) -> np.ndarray:
    return _without_axis_poles(lp, _raw_grid(lp, freq_hz, _grid_top(lp, freq_hz)))


def _without_axis_poles(lp: _Loop, grid: np.ndarray) -> np.ndarray:
    for lam in lp.axis_poles:   # undamped poles: no grid point on them
        grid = grid[np.abs(grid - abs(lam.imag)) > 1e-9 * max(abs(lam), 1.0)]
    return grid


def _off_axis_poles(lp: _Loop, roots: list[tuple[float, int]]) -> list[tuple[float, int]]:
    """The roots not within the grid's distance of an undamped pole: a root finder that
    converges onto such a pole follows the jump of ``L`` through it (the accurate
    evaluator's realization places the pole a rounding off the axis, where ``L`` turns
    through 180 deg at a magnitude of 1e15), not a crossing."""
    if not lp.axis_poles.size:
        return roots
    keep = _without_axis_poles(lp, np.array([r for r, _ in roots], dtype=float))
    return [rd for rd in roots if rd[0] in keep]


def _grid_top(lp: _Loop, freq_hz) -> float | None:
    """Upper end of the default range (rad/s), the one part of the grid that depends on
    the gain; None with ``freq_hz``."""
    if freq_hz is not None:
        return None
    feats = np.concatenate([lp.poles, lp.zeros])
    hi = feature_range(lp.poles if lp.poles.size else feats, 3.0, 2.0)[1]
    # gain crossings beyond the last feature of a strictly proper loop with high gain
    dmag = abs(lp.mp.D[0, 0])
    for _ in range(8):
        if dmag >= 1 or abs(lp.at(hi)) < 1:
            break
        hi *= 10.0
    return hi


def _raw_grid(lp: _Loop, freq_hz, hi: float | None) -> np.ndarray:
    feats = np.concatenate([lp.poles, lp.zeros])
    dc_finite = not np.any(np.abs(lp.poles) <= lp.axis_tol)
    if freq_hz is not None:
        f = frequency_grid(freq_hz, "margins", min_points=2)
        w = np.unique(2.0 * np.pi * f)
        positive = w[w > 0]
        if positive.size < 2:
            raise ValidationError("margins: freq_hz must hold at least 2 positive frequencies")
        inner = feature_grid(feats, positive[0], positive[-1])
        grid = np.unique(np.concatenate([w, inner]))
        return grid if dc_finite else grid[grid > 0]
    # the range follows the poles: pencil zeros of a loop of high relative degree include
    # spurious huge values (perturbed infinite zeros), harmless as grid clusters only
    lo = feature_range(lp.poles if lp.poles.size else feats, 3.0, 2.0)[0]
    return feature_grid(feats, lo, hi, include_zero=dc_finite)


def _sin_phase(vals: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.abs(vals) > 0, vals.imag / np.abs(vals), 0.0)


def _unit_grid(lp: _Loop, freq_hz) -> _Grid:
    """The refined grid of ``lp.base`` for ``lp``'s range, computed once per range."""
    top = _grid_top(lp, freq_hz)
    key = ("top", top) if freq_hz is None else \
        ("freq", np.asarray(freq_hz, dtype=float).tobytes())
    hit = lp.grids.get(key)
    if hit is not None:
        return hit
    base = lp.base
    grid = _without_axis_poles(base, _raw_grid(base, freq_hz, top))
    vals = _grid_values(base, grid)
    if grid[0] == 0:  # L(0) of a real system is real: exact value, no spurious sign change
        # from the minimal part: the loop with its rigid-body states is singular there
        vals[0] = complex(base.eval.point(0.0)[0, 0]).real
    grid, vals = refine_grid(grid, vals, base, lambda v: v)
    # phase crossings: Im L / |L| = 0 where Re L < 0 (the same for every gain > 0)
    at = _memo(base.at)
    phase_roots = tuple((r, d) for r, d in _off_axis_poles(base, _roots(
        lambda x: (lambda v: v.imag / abs(v))(at(x)), grid, _sin_phase(vals),
        _crosses_right_half(vals))) if at(r).real < 0)
    for arr in (grid, vals):
        arr.setflags(write=False)
    out = lp.grids[key] = _Grid(grid, vals, phase_roots)
    return out


def _nyquist_of(lp: _Loop, gain: float) -> tuple[np.ndarray, np.ndarray]:
    """``(freq_hz, L(j 2 pi f))`` of ``gain`` times the loop, on the refined grid its
    margins use (computed once per loop and range, then shared)."""
    lp = lp.scaled(gain)
    ug = _unit_grid(lp, None)
    return ug.omega / (2.0 * np.pi), lp.gain * ug.values


def _phase_crossings(lp: _Loop, ug: _Grid, vals: np.ndarray) -> list[Crossing]:
    """The phase crossings of ``lp`` (sorted by frequency), from its unit-gain grid."""
    out = [Crossing("phase", r / (2 * np.pi), complex(lp.at(r).real, 0.0), d)
           for r, d in ug.phase_roots]
    grid = ug.omega
    if grid[0] == 0 and vals[0].real < 0:
        d = int(np.sign(vals[1].imag)) if grid.size > 1 else 0
        out.append(Crossing("phase", 0.0, complex(vals[0].real, 0.0), d))
    out.sort(key=lambda c: c.freq_hz)
    return out


def phase_crossings(lp: _Loop, freq_hz=None) -> tuple[Crossing, ...]:
    """``_margins_of(lp, freq_hz).phase_crossings`` without the rest of the margins."""
    ug = _unit_grid(lp, freq_hz)
    return tuple(_phase_crossings(lp, ug, lp.gain * ug.values))


def _memo(at):
    """``at`` remembering its values: root finding evaluates the bracket ends again, and
    the root once more (the same point, the same value)."""
    cached = functools.cache(at)
    return lambda x: cached(float(x))


#: the refinement's largest phase step between grid neighbours (deg, :func:`refine_grid`)
_RESOLVED_DEG = 5.0


def _crosses_right_half(vals: np.ndarray) -> np.ndarray:
    """Per grid interval: both ends in the open right half plane and the phase step
    resolved (at most the refinement's 5 deg), so a sign change of ``Im L`` there is a
    crossing of the positive real axis, not a phase crossing (``Re L < 0`` would need a
    phase swing of more than 90 deg between the ends)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        step = np.abs(np.angle(vals[1:] / vals[:-1], deg=True))
    return (vals.real[:-1] > 0) & (vals.real[1:] > 0) & (step <= _RESOLVED_DEG)


def _roots(fun, w: np.ndarray, vals: np.ndarray,
           skip: np.ndarray | None = None) -> list[tuple[float, int]]:
    """Sign changes of ``vals`` on the grid refined by brentq: (omega, direction).

    ``skip`` (per interval, optional): sign changes known not to be wanted, left out.
    """
    out = []
    s = np.sign(vals)
    change = s[:-1] * s[1:] < 0
    if skip is not None:
        change &= ~skip
    for i in np.nonzero(change)[0]:
        # the grid may come from another evaluator: bracket with the exact function
        fa, fb = fun(w[i]), fun(w[i + 1])
        direction = int(np.sign(vals[i + 1] - vals[i]))
        if fa == 0 or fb == 0:
            out.append((float(w[i] if fa == 0 else w[i + 1]), direction))
        elif np.sign(fa) != np.sign(fb):
            r = scipy.optimize.brentq(fun, w[i], w[i + 1], xtol=1e-14 * max(w[i + 1], 1e-300),
                                      rtol=4 * np.finfo(float).eps, maxiter=200)
            if abs(fun(r)) < 1e-6:   # not a jump through an undamped pole
                out.append((float(r), direction))
    for i in np.nonzero(s == 0)[0]:
        if 0 < i < len(w) - 1 and s[i - 1] * s[i + 1] < 0:
            out.append((float(w[i]), int(np.sign(vals[i + 1] - vals[i - 1]))))
    return out


def margins(loop: System, freq_hz=None, *, rtol: float = 1e-9) -> Margins:
    """Gain, phase and delay margins, all crossings and the closed-loop poles.

    Parameters
    ----------
    loop : System
        SISO loop transfer function ``L(s)``, closed by negative unity feedback
        (critical point -1). Build pilot-vehicle loops with
        :func:`masst.stability.pilot_vehicle_loop`.
    freq_hz : array_like, optional
        Frequencies (Hz) that bound the search and seed the grid. By default
        the range spans three decades below the slowest and two above the
        fastest pole or zero of the minimal loop (extended upward while
        ``|L| >= 1``), and includes ``w = 0`` when ``L(0)`` is finite.
    rtol : float
        Rank tolerance of the minimal-part (fixed-mode) decomposition.

    Returns
    -------
    Margins

    Raises
    ------
    ValidationError
        ``loop`` is not a System, or ``freq_hz`` is malformed.
    DimensionError
        The loop is not SISO.
    AlgebraicLoopError
        ``1 + L(inf) = 0`` (ill-posed closed loop).

    Notes
    -----
    The loop is reduced to its minimal part by orthogonal staircases (fixed
    modes removed, reported apart), its upper-Hessenberg form is computed once
    and ``L(jw)`` is evaluated exactly by Hessenberg solves. The grid is
    log-spaced plus clusters of points within the half-power bandwidth of every
    pole and zero, then refined by bisection until the phase of ``L`` changes
    by less than 5 deg and ``|L|`` by less than 5 % between neighbours, so that
    no crossing hides between grid points. Each sign change of ``ln |L|``
    (gain crossing) and of ``Im L / |L|`` with ``Re L < 0`` (phase crossing) is
    then refined by :func:`scipy.optimize.brentq` on the exact ``L(jw)``.
    Transfer-function polynomials are never formed. The critical margins are
    the gain margin closest to 0 dB and the phase margin smallest in magnitude
    (the choice of python-control's ``stability_margins``).

    Examples
    --------
    ``L = 4 / (s + 1)^3``: phase crossing at ``w = sqrt(3)`` with ``|L| = 1/2``,
    so the gain margin is a factor 2 (6.02 dB).

    >>> from masst import System
    >>> from masst.stability import margins
    >>> L = System.from_zpk([], [-1.0, -1.0, -1.0], 4.0, inputs=["e"], outputs=["y"])
    >>> m = margins(L)
    >>> round(m.gain_margin, 9), round(m.phase_crossover_hz * 2 * 3.141592653589793, 9)
    (2.0, 1.732050808)
    >>> m.stable, len(m.crossings)
    (True, 2)
    """
    loop = _siso(loop, "margins")
    return _margins_of(_Loop(loop, rtol), freq_hz)


def _margins_of(lp: _Loop, freq_hz=None) -> Margins:
    """:func:`margins` of a prepared loop (its decompositions and grids shared across gains)."""
    return _margins_and_abscissa(lp, freq_hz)[0]


def _margins_and_abscissa(lp: _Loop, freq_hz=None) -> tuple[Margins, float]:
    """:func:`_margins_of` and the spectral abscissa of the closed loop's moving poles
    (fixed modes and poles at the origin to rounding left out; ``-inf`` when none), what
    :func:`masst.stability.gain_study._critical_of` tests the stability of a gain by."""
    loop, rtol = lp.system, lp.rtol
    cl_min = closed_loop_eigvals(lp.mp, 1.0, owner=f"loop {loop.name!r}")

    ug = _unit_grid(lp, freq_hz)
    grid = ug.omega
    vals = lp.gain * ug.values if lp.gain != 1.0 else np.array(ug.values)

    # gain crossings: ln|L| = 0
    with np.errstate(divide="ignore"):
        logmag = np.log(np.abs(vals))
    at = _memo(lp.at)
    gain_roots = _off_axis_poles(lp, _roots(lambda x: float(np.log(abs(at(x)))), grid, logmag))
    crossings = [Crossing("gain", r / (2 * np.pi), at(r), d) for r, d in gain_roots]
    crossings += _phase_crossings(lp, ug, vals)
    crossings.sort(key=lambda c: (c.freq_hz, c.kind))

    gains = [c for c in crossings if c.kind == "gain"]
    phases = [c for c in crossings if c.kind == "phase"]
    if phases:
        crit = min(phases, key=lambda c: abs(np.log(c.gain_margin)) if np.isfinite(c.gain_margin)
                   else np.inf)
        gm, gm_db, f_pc = crit.gain_margin, crit.gain_margin_db, crit.freq_hz
    else:
        gm, gm_db, f_pc = float("inf"), float("inf"), float("nan")
    if gains:
        crit = min(gains, key=lambda c: abs(c.phase_margin_deg))
        pm, f_gc = crit.phase_margin_deg, crit.freq_hz
        dm = min(c.delay_margin_s for c in gains)
    else:
        pm, f_gc, dm = float("inf"), float("nan"), float("inf")

    sm, f_sm = _stability_margin(grid, vals, at)

    n_rhp = int(np.sum(lp.poles.real > lp.axis_tol))
    encirclements = _encirclements(lp, phases, sm)
    fixed = lp.mp.fixed_modes
    scale = max(1.0, float(np.abs(loop.A).max(initial=0.0)))
    # poles at the origin to rounding (rigid-body pairs split by rounding) are neutral
    moving = cl_min[~at_origin(lp.mp, 1.0, cl_min)]
    stable = bool(np.all(moving.real < 0) and np.all(fixed.real <= np.sqrt(rtol) * scale))
    poles = _sorted_poles(np.concatenate([cl_min, fixed]))
    for arr in (poles, fixed):
        arr.setflags(write=False)
    damping = damping_ratio(poles)
    damping.setflags(write=False)
    abscissa = float(np.max(moving.real)) if moving.size else -np.inf
    return Margins(
        gain_margin_db=float(gm_db), gain_margin=float(gm), phase_crossover_hz=float(f_pc),
        phase_margin_deg=float(pm), gain_crossover_hz=float(f_gc), delay_margin_s=float(dm),
        stability_margin=sm, stability_margin_hz=f_sm, crossings=tuple(crossings),
        closed_loop_poles=poles, closed_loop_damping=damping, fixed_modes=fixed,
        open_loop_rhp_poles=n_rhp, encirclements=encirclements, stable=stable,
        freq_range_hz=(float(grid[0] / (2 * np.pi)), float(grid[-1] / (2 * np.pi))),
        n_points=int(grid.size)), abscissa


#: how far the Nyquist curve may leave the chord between grid neighbours, relative to the
#: chord's length (:func:`_stability_margin`)
_SAGITTA_PER_CHORD = 0.1


def _stability_margin(grid: np.ndarray, vals: np.ndarray, at) -> tuple[float, float]:
    """Smallest ``|1 + L(jw)|`` and where (Hz).

    Between grid neighbours the refined grid lets the phase of ``L`` turn by at most
    5 deg and ``|L|`` change by 5 %, so the curve stays near its chord: a circular arc
    turning by ``t`` rad leaves the chord by ``t / 8`` of the chord's length, and 0.1 of
    it is allowed. Every run of intervals whose chord comes closer to -1 than the smallest
    grid distance, less that allowance, is refined (bounded Brent on the accurate values
    ``at``): the margin does not depend on which of two nearby dips the grid sampled lower.
    The grid holds the minimal part's values; a dip they show that ``at`` does not
    (rounding of modes the rank decisions kept near the origin) only costs its refinement.
    """
    dist = np.abs(1.0 + vals)
    ok = np.isfinite(dist)
    if not ok.any():
        return float("nan"), float("nan")
    i0 = int(np.nanargmin(np.where(ok, dist, np.nan)))
    best = (abs(1.0 + at(grid[i0])), float(grid[i0] / (2 * np.pi)))
    with np.errstate(invalid="ignore", divide="ignore"):
        a, b = 1.0 + vals[:-1], 1.0 + vals[1:]          # chord ends, relative to -1
        d = b - a
        t = np.clip(-(a.real * d.real + a.imag * d.imag) / (np.abs(d) ** 2), 0.0, 1.0)
        lower = np.abs(a + np.where(np.isfinite(t), t, 0.0) * d) - \
            _SAGITTA_PER_CHORD * np.abs(d)
    cand = np.nonzero(ok[:-1] & ok[1:] & (lower < dist[i0]))[0]
    if cand.size == 0:
        return float(best[0]), best[1]
    runs = np.split(cand, np.nonzero(np.diff(cand) > 1)[0] + 1)
    for run in sorted(runs, key=lambda r: float(lower[r].min())):
        if lower[run].min() >= best[0]:
            break
        lo, hi = grid[run[0]], grid[run[-1] + 1]
        res = scipy.optimize.minimize_scalar(lambda x: abs(1.0 + at(x)), bounds=(lo, hi),
                                             method="bounded", options={"xatol": 1e-12 * hi})
        if res.fun < best[0]:
            best = (float(res.fun), float(res.x / (2 * np.pi)))
    return float(best[0]), best[1]


def _encirclements(lp: _Loop, phases: list[Crossing], sm: float) -> int | None:
    """Counter-clockwise encirclements of -1 from the negative-real-axis crossings.

    A counter-clockwise turn around -1 crosses the ray ``(-inf, -1)``
    downwards. Each crossing at ``w > 0`` counts twice (the mirror image for
    ``w < 0`` crosses in the same sense), the one at ``w = 0`` once.
    """
    if lp.axis_poles.size or sm <= 1e-9 or lp.mp.D[0, 0] <= -1:
        return None
    total = 0
    for c in phases:
        if c.value.real < -1:
            if c.freq_hz > 0:
                total -= 2 * c.direction
            else:
                if c.direction == 0:
                    return None
                total -= c.direction
    return total
