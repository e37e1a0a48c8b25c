"""Loop-gain studies: margins and poles versus gain, critical gains, root loci.

Glossary
--------
k
    Loop gain multiplier (e.g. the gear ratio when the loop is built at unit
    gear): the loop is ``k L(s)``, closed by negative unity feedback.
A_cl(k)
    ``A - k B (1 + k D)^-1 C`` of the minimal part of ``L``.
alpha(k)
    Spectral abscissa ``max Re eig A_cl(k)`` (rad/s): the closed loop is
    stable where ``alpha < 0``.
critical gain
    Smallest ``k > 0`` at which ``alpha`` crosses zero upward.
branch
    One closed-loop pole followed continuously in ``k`` (a root-locus branch).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from ..core.system import System
from ..errors import AlgebraicLoopError, ValidationError
from ._linalg import MinimalPart, at_origin, closed_loop_eigvals, minimal_part, transmission_zeros
from .margins import Margins, _Loop, _margins_of, _siso, phase_crossings

__all__ = ["GainBoundary", "CriticalGains", "critical_gains", "GainStudy", "gain_study",
           "RootLocus", "root_locus", "pole_groups"]


@dataclass(frozen=True)
class GainBoundary:
    """A gain where the closed loop changes stability.

    Attributes
    ----------
    gain : float
        Loop gain ``k`` of the change.
    becomes : {"unstable", "stable"}
        State just above ``gain``.
    pole : complex
        The closed-loop pole on the imaginary axis at ``gain`` (rad/s).
    freq_hz : float
        ``|Im pole| / 2 pi`` (Hz).
    """

    gain: float
    becomes: str
    pole: complex
    freq_hz: float


@dataclass(frozen=True)
class CriticalGains:
    """Stability changes of ``k L`` for ``k`` in a range.

    Attributes
    ----------
    critical_gain : float
        First gain where the loop becomes unstable (``inf`` if none in range;
        the lower end of the range when it is unstable there already).
    boundaries : tuple of GainBoundary
        Every stability change found in the range, by increasing gain.
    gain_range : (float, float)
        Range searched.
    stable_at_low_end : bool
        Stability at the lower end of the range.
    open_loop_unstable_poles : tuple of complex
        Poles of the minimal loop with a positive real part (rad/s), fixed modes left
        out: where the loop is unstable at the lower end of the range, these are why.
    """

    critical_gain: float
    boundaries: tuple[GainBoundary, ...]
    gain_range: tuple[float, float]
    stable_at_low_end: bool
    open_loop_unstable_poles: tuple[complex, ...] = ()

    def low_end_note(self, gain_name: str = "gain") -> str:
        """What a ``critical_gain`` at the lower end of the range means; empty if stable there.

        Examples
        --------
        >>> from masst import System
        >>> L = System.from_zpk([], [0.5, -1.0, -2.0], 1.0, inputs=["e"], outputs=["y"])
        >>> critical_gains(L, (1e-3, 10)).low_end_note("gear ratio")
        'unstable at the lowest gear ratio G=0.001; open-loop unstable poles: 0.5 rad/s'
        """
        if self.stable_at_low_end:
            return ""
        symbol = "G" if gain_name == "gear ratio" else "k"
        poles = _format_poles(self.open_loop_unstable_poles) or "none (marginal poles)"
        return (f"unstable at the lowest {gain_name} {symbol}={self.gain_range[0]:g}; "
                f"open-loop unstable poles: {poles}")


def _format_poles(poles) -> str:
    """``a+/-bj`` once per conjugate pair, real poles as numbers, then the unit."""
    parts = []
    for p in sorted(poles, key=lambda z: (-z.real, abs(z.imag))):
        if p.imag < 0:
            continue
        parts.append(f"{p.real:.3g}" if p.imag == 0 else f"{p.real:.3g}+/-{p.imag:.3g}j")
    return ", ".join(parts) + " rad/s" if parts else ""


def _abscissa_fn(mp: MinimalPart):
    def alpha(k: float) -> float:
        ev = closed_loop_eigvals(mp, k)
        ev = ev[~at_origin(mp, k, ev)]   # poles at 0 to rounding: neutral, like fixed modes
        return float(np.max(ev.real)) if ev.size else -np.inf
    return alpha


def _lead_pole(mp: MinimalPart, k: float) -> complex:
    ev = closed_loop_eigvals(mp, k)
    ev = ev[~at_origin(mp, k, ev)] if ev.size > 1 else ev
    lead = ev[np.argmax(ev.real)]
    return complex(lead.real, abs(lead.imag))


def critical_gains(loop: System, gain_range: tuple[float, float] = (1e-3, 1e3), *,
                   n_scan: int = 120, rtol: float = 1e-9) -> CriticalGains:
    """Gains where ``k L`` changes stability, by root finding on the eigenvalues.

    Parameters
    ----------
    loop : System
        SISO loop transfer function at unit gain.
    gain_range : (float, float)
        ``0 <= k_lo < k_hi``.
    n_scan : int
        Log-spaced gains of the coarse scan used only to bracket the changes.
    rtol : float
        Rank tolerance of the fixed-mode decomposition.

    Returns
    -------
    CriticalGains

    Raises
    ------
    ValidationError
        Bad range.

    Notes
    -----
    For ``k L`` the closed loop has a pole on the imaginary axis at ``j w``
    exactly when ``k L(j w) = -1``: the candidate gains are the gain margins
    ``1 / |L(j w_pc)|`` of the phase crossings of ``L`` (:func:`margins`).
    Each candidate is checked on the eigenvalues of the closed loop at
    ``k (1 -/+ 1e-6)``: it is a boundary where the spectral abscissa changes
    sign there. Where that account does not close (a feedthrough ``D`` that
    makes ``1 + k D`` singular in the range, candidates closer than the check,
    a stability change between candidates), the gains are found by root
    finding instead, as follows. The scan also holds the gains ``1 / |L(j w_pc)|`` of every phase crossing
    (where the Nyquist curve of ``k L`` passes through -1), just below and
    above each, so narrow instability windows are bracketed. Each sign change
    of the spectral abscissa ``alpha(k)`` between scan points is then located
    by :func:`scipy.optimize.brentq` to ``1e-13`` relative; at the returned
    gain a closed-loop eigenvalue lies on the imaginary axis. Fixed modes
    (uncontrollable or unobservable, see :func:`masst.stability.margins`)
    cannot change with ``k`` and are left out.

    Examples
    --------
    ``L = 1/(s + 1)^3`` closes to ``(s + 1)^3 + k``: unstable from ``k = 8``.

    >>> from masst import System
    >>> from masst.stability import critical_gains
    >>> L = System.from_zpk([], [-1.0, -1.0, -1.0], 1.0, inputs=["e"], outputs=["y"])
    >>> round(critical_gains(L, (0.1, 100)).critical_gain, 9)
    8.0
    """
    loop = _siso(loop, "critical_gains")
    lo, hi = (float(g) for g in gain_range)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 <= lo < hi):
        raise ValidationError(f"critical_gains: gain_range must satisfy 0 <= low < high, found "
                              f"{gain_range}")
    lp = _Loop(loop, rtol)
    return _critical_of(lp, phase_crossings(lp), lo, hi, n_scan)


def _critical_of(lp: _Loop, phase_crossings, lo: float, hi: float,
                 n_scan: int = 120, known: Mapping[float, float] | None = None) -> CriticalGains:
    """:func:`critical_gains` of a prepared loop, given its phase crossings at unit gain.

    ``known``: spectral abscissae already computed at some gains (a population study's
    table gear ratios, :func:`masst.stability.margins._margins_and_abscissa`), used
    where they stand for an end of the range (:func:`_critical_from_crossings`).
    """
    mp = lp.mp
    kcs = [c.gain_margin for c in phase_crossings if np.isfinite(c.gain_margin)]
    rhp = tuple(complex(p) for p in lp.poles if p.real > 0)
    freqs = {c.gain_margin: c.freq_hz for c in phase_crossings if np.isfinite(c.gain_margin)}
    fast = _critical_from_crossings(mp, kcs, lo, hi, known, freqs)
    if fast is not None:
        return dataclasses.replace(fast, open_loop_unstable_poles=rhp)
    alpha = _abscissa_fn(mp)
    scan = [np.geomspace(max(lo, hi * 1e-12), hi, n_scan)]
    if lo == 0:
        scan.append([0.0])
    for kc in kcs:
        scan.append(kc * np.array([1 - 1e-4, 1 + 1e-4]))
    ks = np.unique(np.clip(np.concatenate(scan), lo, hi))
    d = mp.D[0, 0]
    if d != 0:  # skip the gain that makes 1 + k D singular
        ks = ks[np.abs(1 + ks * d) > 1e-9]
    vals = np.array([alpha(k) for k in ks])
    boundaries = []
    for i in np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]:
        try:
            k = scipy.optimize.brentq(alpha, ks[i], ks[i + 1], xtol=1e-14 * ks[i + 1],
                                      rtol=1e-13, maxiter=200)
        except AlgebraicLoopError:
            continue
        pole = _lead_pole(mp, k)
        boundaries.append(GainBoundary(float(k), "unstable" if vals[i + 1] > 0 else "stable",
                                       pole, abs(pole.imag) / (2 * np.pi)))
    stable_low = bool(vals[0] < 0)
    ups = [b.gain for b in boundaries if b.becomes == "unstable"]
    crit = float(ks[0]) if not stable_low else (ups[0] if ups else float("inf"))
    return CriticalGains(crit, tuple(boundaries), (lo, hi), stable_low, rhp)


#: relative offset of the eigenvalue checks on either side of a candidate gain
_CHECK = 1e-6


def _critical_from_crossings(mp: MinimalPart, kcs: list[float], lo: float, hi: float,
                             known: Mapping[float, float] | None = None,
                             freqs: Mapping[float, float] | None = None) -> CriticalGains | None:
    """Stability changes at the phase-crossing gains, checked on the eigenvalues.

    Between two candidate gains no closed-loop pole meets the imaginary axis,
    so stability can only change at a candidate; each is checked at
    ``k (1 -/+ 1e-6)``. None when the account does not close (see
    :func:`critical_gains`): the caller then root-finds.

    The stability at the ends of the range is that of any gain between the end and the
    nearest candidate (the checks beside it included): a gain of ``known`` (gain ->
    spectral abscissa) that lies there stands for the end, and saves its eigenvalues.

    ``freqs`` (candidate gain -> frequency of its phase crossing, Hz): a boundary's
    ``freq_hz`` is that frequency (where ``k L(jw) = -1``, the pole on the axis is
    ``jw``), found by root finding on ``L`` to 1e-14, rather than the imaginary part of
    the computed eigenvalue (1e-9 on the reference helicopter, and kernel-dependent).
    """
    alpha = _abscissa_fn(mp)
    d = mp.D[0, 0]
    if d < 0 and lo * (1 - _CHECK) <= -1.0 / d <= hi * (1 + _CHECK):
        return None   # 1 + k D singular in the range: poles through infinity
    k0 = lo if lo == 0 else max(lo, hi * 1e-12)
    if any(lo <= k <= k0 for k in kcs if k0 > lo):
        return None
    cands = np.unique([k for k in kcs if k0 < k < hi])
    if cands.size and (cands[0] * (1 - _CHECK) <= k0 or cands[-1] * (1 + _CHECK) >= hi):
        return None
    if cands.size > 1 and np.any(np.diff(cands) <= 10 * _CHECK * cands[1:]):
        return None
    low_top = cands[0] * (1 - _CHECK) if cands.size else hi
    high_bottom = cands[-1] * (1 + _CHECK) if cands.size else k0
    known = {float(k): float(a) for k, a in (known or {}).items()
             if np.isfinite(k) and (1 + k * d) != 0}
    at_low = [a for k, a in known.items() if k0 < k < low_top]
    at_high = [a for k, a in known.items() if high_bottom < k < hi]
    try:
        a_lo = at_low[0] if at_low else alpha(k0)
        checks = [(alpha(k * (1 - _CHECK)), alpha(k * (1 + _CHECK))) for k in cands]
        a_hi = at_high[-1] if at_high else alpha(hi)
    except AlgebraicLoopError:
        return None
    if 0.0 in (a_lo, a_hi) or any(0.0 in c for c in checks):
        return None
    unstable = a_lo > 0
    boundaries = []
    for k, (below, above) in zip(cands, checks, strict=True):
        if (below > 0) != unstable:
            return None
        if (above > 0) != unstable:
            pole = _lead_pole(mp, float(k))
            f = (freqs or {}).get(float(k), abs(pole.imag) / (2 * np.pi))
            boundaries.append(GainBoundary(float(k), "unstable" if above > 0 else "stable", pole,
                                           float(f)))
            unstable = above > 0
    if (a_hi > 0) != unstable:
        return None
    ups = [b.gain for b in boundaries if b.becomes == "unstable"]
    crit = float(k0) if a_lo > 0 else (ups[0] if ups else float("inf"))
    return CriticalGains(crit, tuple(boundaries), (lo, hi), bool(a_lo < 0))


@dataclass(frozen=True, eq=False)
class GainStudy:
    """Margins and closed-loop poles of ``k L`` at a list of gains.

    Attributes
    ----------
    gains : ndarray (ng,)
        Gains studied.
    margins : tuple of Margins
        One per gain.
    closed_loop_poles : ndarray, complex (ng, n)
        Poles per gain [axes: gain, pole], each row sorted by decreasing real
        part (fixed modes included).
    critical : CriticalGains
        Stability changes over the range spanned by the gains (widened to
        ``[0, 10 max(gains)]``).
    """

    gains: np.ndarray
    margins: tuple[Margins, ...]
    closed_loop_poles: np.ndarray
    critical: CriticalGains

    def rows(self) -> list[dict]:
        """One plain record per gain (gain, margins, crossover frequencies, stable)."""
        return [{"gain": float(k), "gain_margin_db": m.gain_margin_db,
                 "phase_crossover_hz": m.phase_crossover_hz,
                 "phase_margin_deg": m.phase_margin_deg, "gain_crossover_hz": m.gain_crossover_hz,
                 "delay_margin_s": m.delay_margin_s, "stable": m.stable}
                for k, m in zip(self.gains, self.margins, strict=True)]


def gain_study(loop: System, gains: Sequence[float], *, rtol: float = 1e-9) -> GainStudy:
    """Margins and closed-loop poles of ``k L`` for each gain, plus the critical gain.

    Examples
    --------
    >>> from masst import System
    >>> from masst.stability import gain_study
    >>> L = System.from_zpk([], [-1.0, -1.0, -1.0], 1.0, inputs=["e"], outputs=["y"])
    >>> st = gain_study(L, [2.0, 4.0, 16.0])
    >>> [r["stable"] for r in st.rows()], round(st.critical.critical_gain, 6)
    ([True, True, False], 8.0)
    """
    loop = _siso(loop, "gain_study")
    ks = np.asarray(gains, dtype=float)
    if ks.ndim != 1 or ks.size == 0 or not np.all(np.isfinite(ks)) or np.any(ks < 0):
        raise ValidationError(f"gain_study: gains must be a non-empty 1-D list of finite "
                              f"non-negative values, found {gains!r}")
    lp = _Loop(loop, rtol)   # one decomposition: k L shares the minimal part of L
    ms = tuple(_margins_of(lp.scaled(float(k))) for k in ks)
    poles = np.array([m.closed_loop_poles for m in ms])
    unit = next((m.phase_crossings for k, m in zip(ks, ms, strict=True) if k == 1.0), None)
    crit = _critical_of(lp, phase_crossings(lp) if unit is None else unit, 0.0,
                        10.0 * float(ks.max()) or 1.0)
    ks.setflags(write=False)
    poles.setflags(write=False)
    return GainStudy(ks, ms, poles, crit)


def pole_groups(loop: System) -> tuple[np.ndarray, np.ndarray]:
    """Open-loop poles and the block each belongs to, by participation factors.

    The group of a state is its name up to the first dot (``pilot.x0`` ->
    ``"pilot"``), as :func:`masst.interconnect` names them. The participation
    of state ``j`` in mode ``i`` is ``|w_ji v_ji|`` (left and right
    eigenvectors); a pole belongs to the group with the largest share. Unlike
    the eigenvector alone this does not depend on state scaling, and in a
    series loop it puts the pilot poles on the pilot states.

    Returns
    -------
    poles : ndarray, complex (n,)
    groups : ndarray of str (n,)
    """
    loop = _siso(loop, "pole_groups")
    if loop.n_states == 0:
        return np.zeros(0, dtype=complex), np.zeros(0, dtype=str)
    w, vl, vr = scipy.linalg.eig(loop.A, left=True, right=True)
    part = np.abs(vl.conj() * vr)
    labels = np.array([s.split(".", 1)[0] if "." in s else "" for s in loop.states])
    names = sorted(set(labels))
    share = np.array([part[labels == g].sum(axis=0) for g in names])   # (groups, modes)
    groups = np.array(names)[np.argmax(share, axis=0)]
    return w, groups


@dataclass(frozen=True, eq=False)
class RootLocus:
    """Closed-loop poles of ``k L`` followed continuously in ``k``.

    Attributes
    ----------
    gains : ndarray (ng,)
        Gains of the continuation steps (adaptive), increasing.
    poles : ndarray, complex (nb, ng)
        [axes: branch, gain] (rad/s).
    groups : ndarray of str (nb,)
        Block each branch starts from (e.g. ``"pilot"``, ``"plant"``).
    fixed : ndarray of bool (nb,)
        Branches that are fixed modes (do not move).
    open_loop_zeros : ndarray, complex
        Finite zeros of the minimal loop (where branches end as ``k -> inf``).
    """

    gains: np.ndarray
    poles: np.ndarray
    groups: np.ndarray
    fixed: np.ndarray
    open_loop_zeros: np.ndarray

    def at(self, gain: float) -> np.ndarray:
        """Poles (nb,) at the continuation step nearest to ``gain``."""
        return self.poles[:, int(np.argmin(np.abs(self.gains - gain)))]

    def branches(self, group: str) -> np.ndarray:
        """Indices of the moving branches that start from ``group``."""
        return np.nonzero((self.groups == group) & ~self.fixed)[0]


def _match(prev: np.ndarray, pred: np.ndarray, new: np.ndarray) -> tuple[np.ndarray, bool, float]:
    cost = np.abs(pred[:, None] - new[None, :])
    rows, cols = scipy.optimize.linear_sum_assignment(cost)
    matched = new[cols[np.argsort(rows)]]
    err = np.abs(matched - pred)
    d = np.abs(matched[:, None] - new[None, :])
    d[d == 0] = np.inf
    sep = d.min(axis=1) if new.size > 1 else np.full(new.size, np.inf)
    scale = 1e-3 * max(1.0, float(np.abs(prev).max()))
    move = np.abs(matched - prev)
    clear = (err <= 0.25 * sep) | (err <= 1e-9 * scale)
    if not clear.all():
        clear = clear | _meeting_pairs(matched, err, clear)
    ok = bool(np.all(clear) and np.all(move <= 0.1 * np.abs(prev) + scale))
    return matched, ok, float(np.max(move / (np.abs(prev) + scale))) if prev.size else 0.0


def _meeting_pairs(matched: np.ndarray, err: np.ndarray, clear: np.ndarray) -> np.ndarray:
    """Poles whose match is ambiguous only within a pair meeting at a branch point.

    Where two branches meet (a break-away point, or a double pole at ``k = 0``) the two
    poles move as ``+-c sqrt(k - k0)``: no step is small enough for either prediction
    to be closer to its pole than a quarter of their distance, and the halving went down
    to the smallest step (about 80 of the 220 eigenvalue problems of the reference
    helicopter's locus). A pair that are each other's nearest poles is accepted as a pair
    when each prediction error stays below a quarter of the distance from the pair to
    every other pole: the pair is then followed unambiguously, and within it the optimal
    assignment decides (at the meeting point both branches go on from the same place).
    """
    n = matched.size
    out = np.zeros(n, dtype=bool)
    if n < 3:
        return out
    d = np.abs(matched[:, None] - matched[None, :])
    np.fill_diagonal(d, np.inf)
    nearest = np.argmin(d, axis=1)
    for i in np.nonzero(~clear)[0]:
        j = nearest[i]
        if nearest[j] != i:
            continue
        rest = np.ones(n, dtype=bool)
        rest[[i, j]] = False
        gap = min(d[i, rest].min(), d[j, rest].min())
        if max(err[i], err[j]) <= 0.25 * gap:
            out[i] = out[j] = True
    return out


def root_locus(loop: System, gain_max: float, *, gain_min: float = 0.0,
               include_gains: Sequence[float] = (), max_steps: int = 4000,
               groups: Mapping[str, str] | None = None, rtol: float = 1e-9) -> RootLocus:
    """Root locus of ``k L`` by eigenvalue continuation with adaptive steps.

    Parameters
    ----------
    loop : System
        SISO loop at unit gain; its state names ``block.state`` tag the poles.
    gain_max : float
        Last gain.
    gain_min : float
        First gain (0: the open-loop poles).
    include_gains : sequence of float
        Gains that must be steps (e.g. the nominal one and the critical one).
    max_steps : int
        Upper bound on the continuation steps.
    groups : mapping, optional
        Renames the groups (``{"plant": "vehicle"}``).
    rtol : float
        Rank tolerance of the fixed-mode decomposition.

    Returns
    -------
    RootLocus

    Notes
    -----
    From each accepted step the next poles are predicted by linear
    extrapolation in ``k`` and matched to the new eigenvalues by an optimal
    assignment (:func:`scipy.optimize.linear_sum_assignment`). A step is
    accepted when every match is unambiguous (prediction error below a quarter
    of the distance to the next-nearest eigenvalue) and no pole moved more than
    10 % of its magnitude; otherwise the step is halved. Two poles that meet (a
    break-away point, a double pole), whose predictions cannot be that close at
    any step size, are accepted as a pair when they are each other's nearest
    eigenvalues and both prediction errors stay below a quarter of the distance
    from the pair to every other eigenvalue. Accepted easy steps grow by 1.5.
    Poles are tagged with the block they start from
    (:func:`pole_groups`) on the full loop, then matched to the minimal part.

    Examples
    --------
    >>> from masst import System
    >>> from masst.stability import root_locus
    >>> L = System.from_zpk([], [-1.0, -2.0], 1.0, inputs=["e"], outputs=["y"], name="P")
    >>> rl = root_locus(L, 10.0, include_gains=[0.25])
    >>> rl.at(0.25).round(6)   # (s + 1)(s + 2) + 1/4 = (s + 1.5)^2: the break-away point
    array([-1.5+0.j, -1.5+0.j])
    """
    loop = _siso(loop, "root_locus")
    _check_gain_range(gain_min, gain_max)
    mp = minimal_part(loop.A, loop.B, loop.C, loop.D, rtol)
    return _root_locus(loop, mp, gain_max, gain_min, include_gains, max_steps, groups)


def _check_gain_range(gain_min: float, gain_max: float) -> None:
    if not (np.isfinite(gain_max) and np.isfinite(gain_min) and 0 <= gain_min < gain_max):
        raise ValidationError(f"root_locus: need 0 <= gain_min < gain_max, found "
                              f"{gain_min}, {gain_max}")


def _root_locus(loop: System, mp: MinimalPart, gain_max: float, gain_min: float = 0.0,
                include_gains: Sequence[float] = (), max_steps: int = 4000,
                groups: Mapping[str, str] | None = None) -> RootLocus:
    """:func:`root_locus` of a SISO loop whose minimal part ``mp`` is already known
    (a population study keeps its loops' minimal parts)."""
    _check_gain_range(gain_min, gain_max)
    w_full, g_full = pole_groups(loop) if loop.n_states else (np.zeros(0, complex), np.zeros(0, str))
    rename = dict(groups or {})

    def tag(p: np.ndarray) -> np.ndarray:
        """Group of each pole (open-loop minimal poles and fixed modes, n in all)."""
        if p.size == 0:
            return np.zeros(0, dtype=object)
        cost = np.abs(p[:, None] - w_full[None, :])
        r, c = scipy.optimize.linear_sum_assignment(cost)
        out = np.empty(p.size, dtype=object)
        out[r] = [rename.get(str(g), str(g)) for g in g_full[c]]
        return out

    def eig_at(k: float) -> np.ndarray:
        return closed_loop_eigvals(mp, k, owner=f"loop {loop.name!r}")

    stops = sorted({float(g) for g in include_gains if gain_min < g < gain_max}
                   | {float(gain_min), float(gain_max)} - {0.0})
    k = 0.0
    cur = eig_at(k)
    ks, cols = [k], [cur]
    h = gain_max * 1e-3
    h_min = gain_max * 1e-12
    prev_k, prev = None, None
    while k < gain_max and len(ks) < max_steps:
        target = min(k + h, next(s for s in stops if s > k))
        new = eig_at(target)
        pred = cur if prev is None else cur + (cur - prev) * (target - k) / (k - prev_k)
        matched, ok, rel_move = _match(cur, pred, new)
        if ok or h <= h_min:
            prev_k, prev = k, cur
            k, cur = target, matched
            ks.append(k)
            cols.append(cur)
            if ok and rel_move < 0.02:
                h *= 1.5
        else:
            h = max(h / 2.0, h_min)
    ks = np.array(ks)
    keep = ks >= gain_min
    n_min = cols[0].size
    poles = np.column_stack(cols)[:, keep] if n_min else np.zeros((0, int(keep.sum())), complex)
    fixed_modes = mp.fixed_modes
    poles = np.vstack([poles, np.repeat(fixed_modes[:, None], poles.shape[1], axis=1)])
    tags = tag(np.concatenate([cols[0], fixed_modes]))
    tags = np.array([str(t) for t in tags], dtype=str)
    fixed = np.concatenate([np.zeros(n_min, bool), np.ones(fixed_modes.size, bool)])
    zeros = transmission_zeros(mp.A, mp.B, mp.C, mp.D)
    out = RootLocus(ks[keep], poles, tags, fixed, zeros)
    for a in (out.gains, out.poles, out.groups, out.fixed, out.open_loop_zeros):
        a.setflags(write=False)
    return out
