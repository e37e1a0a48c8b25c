"""Robust pilot-vehicle stability: eigenloci and generalized Nyquist (seed 004).

Glossary
--------
H(jw)
    Square loop transfer matrix (m, m), closed by negative unity feedback
    ``u = -y``; closed-loop poles are the zeros of ``det(I + H(s))``.
l_i
    Eigenvalues of ``H(jw)``, the eigenloci, ordered for continuity in ``w``.
v_R, v_L
    Right and left eigenvectors, ``H v_R = l v_R``, ``v_L^T H = l v_L^T``,
    normalized ``v_L^T v_R = 1`` (transpose, not conjugate transpose).
rho, theta
    Distance and critical direction of a locus from -1:
    ``rho e^{j theta} = -(l + 1)``.
dl
    First-order eigenvalue change for a perturbation ``dH``:
    ``dl_i = v_Li^T dH v_Ri``.
G, H_lim
    SISO vehicle channel (control -> seat acceleration) and its stability
    limit, the pilot that makes ``G H_p = -1``: ``|H_lim| = 1/|G|``, phase
    ``180 deg - angle(G)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from ..core.frequency_grid import frequency_grid
from ..core.system import System
from ..errors import DimensionError, ValidationError
from ._grid import feature_grid, feature_range, refine_grid
from ._linalg import HessenbergEvaluator, closed_loop_matrix, minimal_part, transmission_zeros

__all__ = ["Eigenloci", "eigenloci", "NyquistResult", "generalized_nyquist", "StabilityLimit",
           "stability_limits", "PhaseMatch", "Exceedance", "pilot_exceedance"]


def _freqs(freq_hz, where: str) -> np.ndarray:
    return frequency_grid(freq_hz, where, increasing=True)


def _system_response(system: System, freq_hz: np.ndarray) -> np.ndarray:
    """(p, m, nf) response of the minimal part (fixed modes do not show in it)."""
    mp = minimal_part(system.A, system.B, system.C, system.D)
    if mp.A.size:
        poles = scipy.linalg.eigvals(mp.A)
        near = np.abs(2j * np.pi * freq_hz[:, None] - poles[None, :])
        hit = near.min(axis=1) <= 1e-12 * max(1.0, float(np.abs(poles).max()))
        if hit.any():
            raise ValidationError(f"system {system.name!r}: the response is not finite at "
                                  f"{freq_hz[hit][0]} Hz (a pole on the imaginary axis)")
    from ..sweep import frequency_response

    sys_min = System(mp.A, mp.B, mp.C, mp.D, inputs=system.inputs, outputs=system.outputs,
                     name="loop_min")
    return np.asarray(frequency_response(sys_min, freq_hz).response)


@dataclass(frozen=True, eq=False)
class Eigenloci:
    """Eigenvalues and eigenvectors of a loop transfer matrix over frequency.

    Attributes
    ----------
    freq_hz : ndarray (nf,)
        Frequencies (Hz).
    values : ndarray, complex (n, nf)
        Eigenloci [axes: locus, frequency], ordered for continuity.
    right, left : ndarray, complex (m, n, nf)
        Right and left eigenvectors [axes: component, locus, frequency],
        ``sum_j left[j, i, k] * right[j, i, k] = 1``.
    """

    freq_hz: np.ndarray
    values: np.ndarray
    right: np.ndarray
    left: np.ndarray

    @property
    def distance(self) -> np.ndarray:
        """``rho = |l + 1|`` (n, nf)."""
        return np.abs(self.values + 1.0)

    @property
    def direction_deg(self) -> np.ndarray:
        """Critical direction ``theta = angle(-(l + 1))`` (deg, (-180, 180]) (n, nf)."""
        return np.angle(-(self.values + 1.0), deg=True)

    @property
    def critical_index(self) -> np.ndarray:
        """Locus closest to -1 at each frequency (nf,)."""
        return np.argmin(self.distance, axis=0)

    @property
    def min_distance(self) -> np.ndarray:
        """Smallest ``rho`` over the loci at each frequency (nf,)."""
        return self.distance.min(axis=0)

    def gradient(self) -> np.ndarray:
        """``d l_i / d H_jk = v_Li[j] v_Ri[k]``, complex (n, m, m, nf) [locus, row, col, freq]."""
        return np.einsum("jif,kif->ijkf", self.left, self.right)

    def sensitivity(self, dH) -> np.ndarray:
        """First-order eigenvalue change ``v_L^T dH v_R`` (n, nf).

        Parameters
        ----------
        dH : array_like, complex (m, m) or (m, m, nf)
            Perturbation of the loop matrix (constant, or per frequency).
        """
        m = self.right.shape[0]
        dH = np.asarray(dH, dtype=complex)
        if dH.shape == (m, m):
            dH = np.repeat(dH[:, :, None], self.freq_hz.size, axis=2)
        if dH.shape != (m, m, self.freq_hz.size):
            raise DimensionError(f"Eigenloci.sensitivity: dH has shape {dH.shape} but should be "
                                 f"({m}, {m}) or ({m}, {m}, {self.freq_hz.size})")
        return np.einsum("jif,jkf,kif->if", self.left, dH, self.right)


def _order(vals: np.ndarray, vecs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reorder eigenvalues (nf, n) and eigenvectors (nf, m, n) for continuity."""
    nf = vals.shape[0]
    for k in range(1, nf):
        pred = vals[k - 1] if k < 2 else 2 * vals[k - 1] - vals[k - 2]
        cost = np.abs(pred[:, None] - vals[k][None, :])
        r, c = scipy.optimize.linear_sum_assignment(cost)
        perm = c[np.argsort(r)]
        vals[k] = vals[k][perm]
        vecs[k] = vecs[k][:, perm]
    return vals, vecs


def _loci_from_response(resp: np.ndarray, freq_hz: np.ndarray) -> Eigenloci:
    Hs = np.moveaxis(resp, 2, 0)                      # (nf, m, m)
    if not np.all(np.isfinite(Hs)):
        bad = int(np.argwhere(~np.isfinite(Hs).all(axis=(1, 2)))[0, 0])
        raise ValidationError(f"eigenloci: the loop matrix is not finite at {freq_hz[bad]} Hz "
                              f"(a pole on the imaginary axis?)")
    vals, vr = np.linalg.eig(Hs)
    vals, vr = _order(vals, vr)
    vl_t = np.linalg.inv(vr)                          # rows are v_L^T: V_L^T = V_R^-1
    left = np.moveaxis(np.transpose(vl_t, (0, 2, 1)), 0, 2)
    right = np.moveaxis(vr, 0, 2)
    out = Eigenloci(freq_hz.copy(), vals.T.copy(), right, left)
    for a in (out.freq_hz, out.values, out.right, out.left):
        a.setflags(write=False)
    return out


def eigenloci(loop, freq_hz=None) -> Eigenloci:
    """Continuity-ordered eigenloci of a square loop transfer matrix.

    Parameters
    ----------
    loop : System or response
        A square :class:`~masst.System` (evaluated at ``freq_hz``), or an
        object with ``response`` (m, m, nf) and ``freq_hz`` (nf,) such as
        :class:`masst.sweep.FrequencyResponse`.
    freq_hz : array_like, optional
        Frequencies (Hz), increasing; required for a System.

    Returns
    -------
    Eigenloci

    Raises
    ------
    DimensionError
        A non-square loop.
    ValidationError
        Missing or malformed frequencies, non-finite responses.

    Notes
    -----
    Eigenvalues per frequency by ``numpy.linalg.eig``; from one frequency to
    the next the loci are matched to a linear prediction by an optimal
    assignment. Left eigenvectors are the rows of ``V_R^-1``, which gives
    ``v_L^T v_R = 1`` directly.

    Examples
    --------
    For a SISO loop the eigenlocus is the Nyquist curve:

    >>> import numpy as np
    >>> from masst import System
    >>> from masst.stability import eigenloci
    >>> L = System([[-1.0]], [[1.0]], [[2.0]], [[0.0]], inputs=["e"], outputs=["y"])
    >>> loci = eigenloci(L, [0.0, 1 / (2 * np.pi)])
    >>> np.round(loci.values, 6)
    array([[2.+0.j, 1.-1.j]])
    """
    if isinstance(loop, System):
        if loop.n_inputs != loop.n_outputs:
            raise DimensionError(f"eigenloci: loop {loop.name!r} must be square, found "
                                 f"{loop.n_outputs} outputs x {loop.n_inputs} inputs")
        if freq_hz is None:
            raise ValidationError("eigenloci: freq_hz is required for a System")
        f = _freqs(freq_hz, "eigenloci")
        resp = _system_response(loop, f)
    elif hasattr(loop, "response") and hasattr(loop, "freq_hz"):
        resp = np.asarray(loop.response, dtype=complex)
        f = _freqs(loop.freq_hz if freq_hz is None else freq_hz, "eigenloci")
        if resp.ndim != 3 or resp.shape[0] != resp.shape[1] or resp.shape[2] != f.size:
            raise DimensionError(f"eigenloci: response has shape {resp.shape} but should be "
                                 f"(m, m, {f.size})")
    else:
        raise ValidationError(f"eigenloci: expected a System or a frequency response, found "
                              f"{type(loop).__name__}")
    return _loci_from_response(resp, f)


@dataclass(frozen=True, eq=False)
class NyquistResult:
    """Generalized Nyquist stability test of a square loop.

    Attributes
    ----------
    encirclements : int
        Counter-clockwise encirclements of -1 by all eigenloci together (the
        winding number of ``det(I + H)`` around 0), over ``-inf < w < inf``.
    locus_encirclements : ndarray (n,)
        Contribution of each eigenlocus (their sum is ``encirclements``; single
        loci need not close on themselves, so these may be fractional).
    open_loop_rhp_poles : int
        ``P``: poles of the minimal loop right of the contour.
    closed_loop_rhp_poles : int
        ``Z = P - encirclements``.
    stable : bool
        ``Z == 0`` and no unstable fixed mode.
    contour_shift : float
        ``sigma`` (rad/s) of the contour ``s = sigma + jw``: 0, or a small
        positive shift that keeps open-loop poles on the imaginary axis on the
        stable side (the usual indentation).
    loci : Eigenloci
        The eigenloci on the refined grid.
    min_distance : float
        Smallest distance of any locus from -1.
    closed_loop_poles : ndarray, complex
        Eigenvalues of ``A - B (I + D)^-1 C`` (fixed modes included), for
        cross-checking.
    """

    encirclements: int
    locus_encirclements: np.ndarray
    open_loop_rhp_poles: int
    closed_loop_rhp_poles: int
    stable: bool
    contour_shift: float
    loci: Eigenloci
    min_distance: float
    closed_loop_poles: np.ndarray


def generalized_nyquist(loop: System, *, rtol: float = 1e-9,
                        max_angle_deg: float = 10.0) -> NyquistResult:
    """Closed-loop stability of a square loop by the generalized Nyquist criterion.

    Parameters
    ----------
    loop : System
        Square loop transfer matrix ``H(s)`` closed by ``u = -y``.
    rtol : float
        Rank tolerance of the minimal-part decomposition (fixed modes).
    max_angle_deg : float
        Largest phase step of ``det(I + H)`` and of every ``1 + l_i`` between
        neighbouring grid points (the grid is refined until it holds).

    Returns
    -------
    NyquistResult

    Raises
    ------
    DimensionError
        A non-square loop.

    Notes
    -----
    ``Z = P - N``: closed-loop poles in the right half plane equal open-loop
    ones minus the counter-clockwise encirclements of -1 by the eigenloci
    (equivalently of 0 by ``det(I + H(jw))``). By conjugate symmetry the
    phase change over ``w < 0`` equals that over ``w > 0``; the grid runs from
    ``w = 0`` to two decades above the fastest feature, and the last step to
    ``w = inf`` (``det(I + D)``) is added.

    Examples
    --------
    ``H = diag(2/(s - 1), 4/(s + 1)^3)``: one unstable open-loop pole that the
    first loop stabilizes (one encirclement), the second loop stable:

    >>> from masst import System
    >>> from masst.core.interconnect import append
    >>> from masst.stability import generalized_nyquist
    >>> a = System([[1.0]], [[1.0]], [[2.0]], [[0.0]], inputs=["u"], outputs=["y"], name="a")
    >>> b = System.from_zpk([], [-1.0] * 3, 4.0, inputs=["u"], outputs=["y"], name="b")
    >>> res = generalized_nyquist(append(a, b))
    >>> res.open_loop_rhp_poles, res.encirclements, res.stable
    (1, 1, True)
    """
    if not isinstance(loop, System):
        raise ValidationError(f"generalized_nyquist: loop must be a masst.System, found "
                              f"{type(loop).__name__}")
    if loop.n_inputs != loop.n_outputs:
        raise DimensionError(f"generalized_nyquist: loop {loop.name!r} must be square, found "
                             f"{loop.n_outputs} outputs x {loop.n_inputs} inputs")
    mp = minimal_part(loop.A, loop.B, loop.C, loop.D, rtol)
    poles = scipy.linalg.eigvals(mp.A) if mp.A.size else np.zeros(0, dtype=complex)
    zeros = transmission_zeros(mp.A, mp.B, mp.C, mp.D)
    scale = max(1.0, float(np.abs(poles).max(initial=0.0)))
    on_axis = np.abs(poles.real) <= 1e-10 * scale
    sigma = 1e-6 * scale if on_axis.any() else 0.0
    n_rhp = int(np.sum(poles.real > sigma))
    m = loop.n_inputs
    ev = HessenbergEvaluator(mp.A, mp.B, mp.C, mp.D)
    eye = np.eye(m)[:, :, None]
    feats = np.concatenate([poles - sigma, zeros - sigma])
    lo, hi = feature_range(poles - sigma if poles.size else feats, 3.0, 2.0)
    grid = feature_grid(feats, lo, hi, include_zero=True)

    def evaluate(w):
        return ev(sigma + 1j * np.asarray(w))

    def indicator(vals):
        return np.linalg.det(np.moveaxis(eye + vals, 2, 0))

    grid, resp = refine_grid(grid, evaluate(grid), evaluate, indicator,
                             max_angle_deg=max_angle_deg, max_dlog=0.2)
    loci = _loci_from_response(resp, grid / (2 * np.pi))
    # refine again where a single locus turns fast (loci resolution)
    ret = 1.0 + loci.values
    step = np.abs(np.angle(ret[:, 1:] / ret[:, :-1], deg=True)).max(axis=0)
    if np.any(step > max_angle_deg):
        bad = np.nonzero(step > max_angle_deg)[0]
        for _ in range(10):
            lo_w, hi_w = grid[bad], grid[bad + 1]
            mid = np.where(lo_w > 0, np.sqrt(lo_w * hi_w), 0.5 * hi_w)
            grid = np.concatenate([grid, mid])
            resp = np.concatenate([resp, evaluate(mid)], axis=2)
            order = np.argsort(grid)
            grid, resp = grid[order], resp[:, :, order]
            loci = _loci_from_response(resp, grid / (2 * np.pi))
            ret = 1.0 + loci.values
            step = np.abs(np.angle(ret[:, 1:] / ret[:, :-1], deg=True)).max(axis=0)
            bad = np.nonzero(step > max_angle_deg)[0]
            if bad.size == 0:
                break
    det = indicator(resp)
    det_inf = np.linalg.det(np.eye(m) + mp.D)
    d_phase = np.angle(det[1:] / det[:-1]).sum() + np.angle(det_inf / det[-1])
    n_ccw = int(round(2.0 * d_phase / (2.0 * np.pi)))
    # per locus, with the last step to w = inf (eigenvalues of D, matched to the last point)
    lam_inf = np.linalg.eigvals(mp.D) if m else np.zeros(0)
    r, c = scipy.optimize.linear_sum_assignment(np.abs(loci.values[:, -1:] - lam_inf[None, :]))
    tail = np.angle((1.0 + lam_inf[c[np.argsort(r)]]) / ret[:, -1])
    loc = (np.angle(ret[:, 1:] / ret[:, :-1]).sum(axis=1) + tail) * 2.0 / (2.0 * np.pi)
    Acl = closed_loop_matrix(mp.A, mp.B, mp.C, mp.D, 1.0, owner=f"loop {loop.name!r}")
    cl = np.concatenate([scipy.linalg.eigvals(Acl) if Acl.size else np.zeros(0, complex),
                         mp.fixed_modes])
    z = n_rhp - n_ccw
    fixed_ok = bool(np.all(mp.fixed_modes.real <= np.sqrt(rtol) * max(1.0, np.abs(loop.A).max(
        initial=0.0))))
    loc.setflags(write=False)
    cl.setflags(write=False)
    return NyquistResult(n_ccw, loc, n_rhp, z, bool(z == 0 and fixed_ok), sigma, loci,
                         float(loci.min_distance.min()), cl)


@dataclass(frozen=True, eq=False)
class StabilityLimit:
    """Vehicle stability limit of one SISO channel.

    Attributes
    ----------
    channel : str
        Label, e.g. ``"collective-heave"``.
    control, acceleration : str
        Plant input and output of the channel.
    freq_hz : ndarray (nf,)
    vehicle : ndarray, complex (nf,)
        ``G(jw)`` (acceleration per control).
    magnitude : ndarray (nf,)
        ``|H_lim| = 1/|G|`` (control per acceleration, e.g. rad/(m/s^2)).
    phase_deg : ndarray (nf,)
        ``180 - angle(G)``, unwrapped (deg).
    unit : str
        Unit of ``magnitude``.
    """

    channel: str
    control: str
    acceleration: str
    freq_hz: np.ndarray
    vehicle: np.ndarray
    magnitude: np.ndarray
    phase_deg: np.ndarray
    unit: str

    @property
    def limit(self) -> np.ndarray:
        """The complex limit pilot ``H_lim = -1/G`` (nf,)."""
        return -1.0 / self.vehicle


def stability_limits(plant: System, channels: Mapping[str, tuple[str, str]],
                     freq_hz) -> tuple[StabilityLimit, ...]:
    """Stability limits ``|H_lim| = 1/|G|``, phase ``180 - angle(G)``, per channel.

    Parameters
    ----------
    plant : System
        Vehicle from controls to seat accelerations.
    channels : mapping of str to (control, acceleration)
        E.g. ``{"collective-heave": ("theta_0", "seat_az"), "lateral
        cyclic-sway": ("theta_1c", "seat_ay"), "longitudinal cyclic-surge":
        ("theta_1s", "seat_ax")}``.
    freq_hz : array_like (nf,)
        Frequencies (Hz), increasing, positive.

    Returns
    -------
    tuple of StabilityLimit

    Examples
    --------
    >>> import numpy as np
    >>> from masst import System
    >>> from masst.stability import stability_limits
    >>> G = System.gain(-4.0, inputs=["theta_0"], outputs=["az"], input_units="rad",
    ...                 output_units="m/s^2")
    >>> (lim,) = stability_limits(G, {"collective-heave": ("theta_0", "az")}, [1.0, 2.0])
    >>> lim.magnitude, lim.phase_deg, lim.unit
    (array([0.25, 0.25]), array([0., 0.]), 'rad/(m/s^2)')
    """
    if not isinstance(plant, System):
        raise ValidationError(f"stability_limits: plant must be a masst.System, found "
                              f"{type(plant).__name__}")
    f = _freqs(freq_hz, "stability_limits")
    if not channels:
        raise ValidationError("stability_limits: no channels given")
    out = []
    for label, pair in channels.items():
        if isinstance(pair, str) or len(pair) != 2:
            raise ValidationError(f"stability_limits: channel {label!r} must be "
                                  f"(control, acceleration), found {pair!r}")
        ctrl, acc = pair
        sub = plant.select(outputs=[acc], inputs=[ctrl])
        g = _system_response(sub, f)[0, 0]
        with np.errstate(divide="ignore"):
            mag = 1.0 / np.abs(g)
        phase = np.rad2deg(np.unwrap(np.pi - np.angle(g)))
        cu = sub.input_units[0] or "-"
        au = sub.output_units[0] or "-"
        arrays = [f.copy(), g, mag, phase]
        for a in arrays:
            a.setflags(write=False)
        out.append(StabilityLimit(str(label), ctrl, acc, *arrays, f"{cu}/({au})"))
    return tuple(out)


@dataclass(frozen=True)
class PhaseMatch:
    """A frequency where the pilot phase equals the limit phase (``G H_p`` real negative).

    Attributes
    ----------
    freq_hz : float
    magnitude_ratio : float
        ``|H_p| / |H_lim| = |G H_p|`` there: above 1 the loop passes left of
        -1 (an unstable crossing).
    """

    freq_hz: float
    magnitude_ratio: float


@dataclass(frozen=True, eq=False)
class Exceedance:
    """Where a pilot function exceeds a vehicle limit near the critical direction.

    Attributes
    ----------
    channel : str
    freq_hz : ndarray (nf,)
    magnitude_ratio : ndarray (nf,)
        ``|H_p| / |H_lim|``.
    phase_difference_deg : ndarray (nf,)
        ``angle(H_p) - angle(H_lim)`` wrapped to (-180, 180].
    bands_hz : tuple of (float, float)
        Frequency intervals (grid points) where the ratio exceeds 1 and the
        phase difference is within the tolerance.
    phase_matches : tuple of PhaseMatch
        Exact phase coincidences (interpolated between grid points).
    phase_tolerance_deg : float
    """

    channel: str
    freq_hz: np.ndarray
    magnitude_ratio: np.ndarray
    phase_difference_deg: np.ndarray
    bands_hz: tuple[tuple[float, float], ...]
    phase_matches: tuple[PhaseMatch, ...]
    phase_tolerance_deg: float

    @property
    def unstable_matches(self) -> tuple[PhaseMatch, ...]:
        """Phase coincidences with the pilot above the limit."""
        return tuple(p for p in self.phase_matches if p.magnitude_ratio > 1)


def pilot_exceedance(limit: StabilityLimit, pilot, *, phase_tolerance_deg: float = 30.0,
                     convention: str = "feedback") -> Exceedance:
    """Compare a pilot function with a vehicle stability limit.

    Parameters
    ----------
    limit : StabilityLimit
    pilot : System or array_like
        SISO pilot (evaluated at ``limit.freq_hz``) or its complex response on
        that grid, (nf,).
    phase_tolerance_deg : float
        Half-width of the "near the critical direction" band (deg).
    convention : {"feedback", "feedthrough"}
        ``"feedback"``: ``pilot`` is ``H_p`` of ``G H_p = -1`` (seed 004,
        negative feedback). ``"feedthrough"``: ``pilot`` is a physical BDFT
        added to the control as in domain spec 8.1 (loop ``-G H``), compared
        as ``H_p = -H``.

    Returns
    -------
    Exceedance

    Examples
    --------
    >>> import numpy as np
    >>> from masst import System
    >>> from masst.stability import stability_limits, pilot_exceedance
    >>> G = System.gain(-4.0, inputs=["theta_0"], outputs=["az"])
    >>> (lim,) = stability_limits(G, {"heave": ("theta_0", "az")}, [1.0, 2.0, 3.0])
    >>> ex = pilot_exceedance(lim, np.array([0.1, 0.3, 0.2]))
    >>> ex.bands_hz
    ((2.0, 2.0),)
    """
    if not isinstance(limit, StabilityLimit):
        raise ValidationError(f"pilot_exceedance: limit must be a StabilityLimit, found "
                              f"{type(limit).__name__}")
    if convention not in ("feedback", "feedthrough"):
        raise ValidationError(f"pilot_exceedance: convention must be 'feedback' or "
                              f"'feedthrough', found {convention!r}")
    f = limit.freq_hz
    if isinstance(pilot, System):
        if pilot.n_inputs != 1 or pilot.n_outputs != 1:
            raise DimensionError(f"pilot_exceedance: pilot {pilot.name!r} must be SISO, found "
                                 f"{pilot.n_outputs}x{pilot.n_inputs}")
        hp = _system_response(pilot, f)[0, 0]
    else:
        hp = np.asarray(pilot, dtype=complex)
        if hp.shape != f.shape:
            raise DimensionError(f"pilot_exceedance: pilot response has shape {hp.shape} but "
                                 f"should be {f.shape} (the limit's grid)")
    if convention == "feedthrough":
        hp = -hp
    loop = limit.vehicle * hp                           # G H_p: -1 at the limit
    ratio = np.abs(loop)
    diff = np.angle(-loop, deg=True)                    # angle(H_p) - angle(H_lim)
    near = (ratio > 1) & (np.abs(diff) <= phase_tolerance_deg)
    bands = []
    idx = np.nonzero(near)[0]
    if idx.size:
        starts = np.r_[idx[0], idx[1:][np.diff(idx) > 1]]
        ends = np.r_[idx[:-1][np.diff(idx) > 1], idx[-1]]
        bands = [(float(f[a]), float(f[b])) for a, b in zip(starts, ends, strict=True)]
    matches = []
    for i in np.nonzero(np.sign(diff[:-1]) * np.sign(diff[1:]) < 0)[0]:
        if abs(diff[i] - diff[i + 1]) > 180:            # wrap at +-180, not a coincidence
            continue
        t = diff[i] / (diff[i] - diff[i + 1])
        fm = f[i] + t * (f[i + 1] - f[i])
        rm = np.exp(np.log(ratio[i]) + t * (np.log(ratio[i + 1]) - np.log(ratio[i])))
        matches.append(PhaseMatch(float(fm), float(rm)))
    for a in (ratio, diff):
        a.setflags(write=False)
    return Exceedance(limit.channel, f, ratio, diff, tuple(bands), tuple(matches),
                      float(phase_tolerance_deg))
