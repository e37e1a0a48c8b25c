"""Plots of the stability results (matplotlib, object interface, no pyplot state).

Every function returns a :class:`matplotlib.figure.Figure` (or draws into
the ``ax`` given); save it with ``fig.savefig(path)``.

Glossary
--------
Nyquist curve
    ``L(jw)`` for ``w >= 0`` (solid) and its mirror for ``w < 0`` (dashed),
    critical point -1 marked.
root locus
    Branches of :class:`masst.stability.RootLocus`, coloured by group
    (pilot / vehicle), open-loop poles ``x``, zeros ``o``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..core.system import System
from ..errors import ValidationError
from .gain_study import GainStudy, RootLocus
from .robust import Eigenloci, NyquistResult, StabilityLimit, _system_response

__all__ = ["nyquist_curve", "plot_nyquist", "plot_nyquist_curves", "plot_root_locus", "plot_gain_study",
           "plot_eigenloci", "plot_stability_limits"]

_COLOURS = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown")


def _axes(ax, nrows: int = 1):
    if ax is not None:
        return ax.figure, ax
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.8 if nrows == 1 else 6.4), layout="constrained")
    return fig, (fig.subplots() if nrows == 1 else fig.subplots(nrows, 1, sharex=True))


def nyquist_curve(loop: System, freq_hz=None) -> tuple[np.ndarray, np.ndarray]:
    """``(freq_hz, L(j 2 pi f))`` on the adaptive grid used by :func:`margins`.

    Examples
    --------
    >>> from masst import System
    >>> L = System([[-1.0]], [[1.0]], [[2.0]], [[0.0]], inputs=["e"], outputs=["y"])
    >>> f, v = nyquist_curve(L)
    >>> complex(v[0])
    (2+0j)
    """
    from ._grid import refine_grid
    from .margins import _Loop, _search_grid, _siso

    lp = _Loop(_siso(loop, "nyquist_curve"), 1e-9)
    grid = _search_grid(lp, freq_hz)
    grid, vals = refine_grid(grid, lp(grid), lp, lambda v: v)
    return grid / (2 * np.pi), vals


def plot_nyquist(loops: System | Mapping[str, System], *, ax=None, freq_hz=None,
                 limits: tuple[float, float] | None = (-3.0, 1.0)):
    """Nyquist curves of one loop or of several labelled loops.

    Parameters
    ----------
    loops : System or mapping of str to System
    ax : matplotlib Axes, optional
    freq_hz : array_like, optional
        Frequency grid seed/range (see :func:`margins`).
    limits : (float, float) or None
        Real-axis view limits (None: automatic).
    """
    if isinstance(loops, System):
        loops = {loops.name: loops}
    return plot_nyquist_curves({label: nyquist_curve(loop, freq_hz)[1]
                                for label, loop in loops.items()}, ax, limits)


def plot_nyquist_curves(curves: Mapping[str, np.ndarray], ax=None,
                        limits: tuple[float, float] | None = (-3.0, 1.0)):
    """:func:`plot_nyquist` of curves already evaluated.

    Parameters
    ----------
    curves : mapping of str to ndarray, complex
        Label -> ``L(jw)`` for ``w >= 0`` (e.g. :meth:`PopulationStudy.nyquist
        <masst.stability.PopulationStudy.nyquist>`).
    ax : matplotlib Axes, optional
    limits : (float, float) or None
        Real-axis view limits (None: automatic).

    Examples
    --------
    >>> import numpy as np
    >>> fig = plot_nyquist_curves({"L": 4 / (1j * np.linspace(0, 10, 50) + 1) ** 3})
    >>> len(fig.axes[0].lines)     # curve, mirror, -1, the two axes
    5
    """
    fig, ax = _axes(ax)
    for i, (label, v) in enumerate(curves.items()):
        c = _COLOURS[i % len(_COLOURS)]
        ax.plot(v.real, v.imag, color=c, label=str(label))
        ax.plot(v.real, -v.imag, color=c, ls="--", lw=0.8)
    ax.plot([-1], [0], "k+", ms=12, mew=2)
    ax.axhline(0, color="0.7", lw=0.5)
    ax.axvline(0, color="0.7", lw=0.5)
    if limits is not None:
        ax.set_xlim(*limits)
        ax.set_ylim(limits[0] - limits[1], limits[1] - limits[0])
    ax.set_xlabel("Re L")
    ax.set_ylabel("Im L")
    ax.set_title("Nyquist (critical point -1)")
    ax.legend(fontsize="small")
    return fig


def plot_root_locus(locus: RootLocus, *, ax=None, mark_gains: Sequence[float] = (),
                    freq_limit_hz: float | None = None, title: str = "Root locus"):
    """Root-locus branches coloured by group; poles at ``mark_gains`` marked.

    Parameters
    ----------
    locus : RootLocus
    mark_gains : sequence of float
        Gains to mark on every moving branch (e.g. nominal and critical).
    freq_limit_hz : float, optional
        Upper limit of the imaginary axis (Hz); default: all branches.
    """
    if not isinstance(locus, RootLocus):
        raise ValidationError(f"plot_root_locus: expected a RootLocus, found {type(locus).__name__}")
    fig, ax = _axes(ax)
    groups = sorted(set(locus.groups.tolist()))
    colour = {g: _COLOURS[i % len(_COLOURS)] for i, g in enumerate(groups)}
    poles = locus.poles / (2 * np.pi)
    fixed = poles[locus.fixed, :1]
    if fixed.size:
        ax.plot(fixed.real, fixed.imag, "s", mfc="none", color="0.5", ls="none")
    # one line per group, its branches separated by nan (two artists per group, not two
    # per branch: a 130-pole locus drew 260 lines)
    for g in (g for g in groups if np.any((locus.groups == g) & ~locus.fixed)):
        branches = poles[(locus.groups == g) & ~locus.fixed]
        path = np.concatenate([branches, np.full((branches.shape[0], 1), np.nan)], axis=1)
        ax.plot(path.real.ravel(), path.imag.ravel(), color=colour[g], lw=1.2,
                label=f"{g} poles")
        ax.plot(branches[:, 0].real, branches[:, 0].imag, "x", color=colour[g], ms=7,
                ls="none")
    z = locus.open_loop_zeros / (2 * np.pi)
    extent = np.abs(locus.poles).max(initial=0.0) / (2 * np.pi)
    z = z[np.abs(z) <= 2 * extent]          # zeros far outside the branches: off the plot
    if z.size:
        ax.plot(z.real, z.imag, "o", mfc="none", color="k", label="loop zeros")
    for j, k in enumerate(mark_gains):
        pk = locus.at(k)[~locus.fixed] / (2 * np.pi)
        ax.plot(pk.real, pk.imag, "d", color=_COLOURS[(j + 3) % len(_COLOURS)], ms=6,
                label=f"k = {k:.3g}")
    ax.axvline(0, color="k", lw=0.8)
    if freq_limit_hz is not None:
        ax.set_ylim(-freq_limit_hz, freq_limit_hz)
    ax.set_xlabel("Re / 2 pi (Hz)")
    ax.set_ylabel("Im / 2 pi (Hz)")
    ax.set_title(title)
    ax.legend(fontsize="small")
    return fig


def plot_gain_study(study: GainStudy, *, ax=None):
    """Gain margin (dB) and phase margin (deg) versus gain, critical gain marked."""
    if not isinstance(study, GainStudy):
        raise ValidationError(f"plot_gain_study: expected a GainStudy, found {type(study).__name__}")
    fig, axs = _axes(ax, nrows=2) if ax is None else (ax[0].figure, ax)
    gm = [m.gain_margin_db for m in study.margins]
    pm = [m.phase_margin_deg for m in study.margins]
    axs[0].plot(study.gains, gm, "o-")
    axs[1].plot(study.gains, pm, "o-")
    for a, lab in zip(axs, ("gain margin (dB)", "phase margin (deg)"), strict=True):
        a.axhline(0, color="k", lw=0.8)
        if np.isfinite(study.critical.critical_gain):
            a.axvline(study.critical.critical_gain, color="tab:red", ls="--", label="critical")
        a.set_ylabel(lab)
    axs[1].set_xlabel("loop gain")
    axs[0].legend(fontsize="small")
    return fig


def plot_eigenloci(loci: Eigenloci | NyquistResult, *, ax=None,
                   limits: tuple[float, float] | None = (-3.0, 1.0)):
    """Eigenloci (and mirrors) in the complex plane with the critical point."""
    if isinstance(loci, NyquistResult):
        loci = loci.loci
    if not isinstance(loci, Eigenloci):
        raise ValidationError(f"plot_eigenloci: expected Eigenloci, found {type(loci).__name__}")
    fig, ax = _axes(ax)
    for i, v in enumerate(loci.values):
        c = _COLOURS[i % len(_COLOURS)]
        ax.plot(v.real, v.imag, color=c, label=f"locus {i}")
        ax.plot(v.real, -v.imag, color=c, ls="--", lw=0.8)
    ax.plot([-1], [0], "k+", ms=12, mew=2)
    if limits is not None:
        ax.set_xlim(*limits)
        ax.set_ylim(limits[0] - limits[1], limits[1] - limits[0])
    ax.set_xlabel("Re l")
    ax.set_ylabel("Im l")
    ax.set_title("Eigenloci of the loop transfer matrix")
    ax.legend(fontsize="small")
    return fig


def plot_stability_limits(limits: Sequence[StabilityLimit],
                          pilots: Mapping[str, System | np.ndarray] | None = None, *,
                          convention: str = "feedback"):
    """Vehicle limits ``1/|G|`` and ``180 - angle(G)`` per channel, pilots overlaid.

    Parameters
    ----------
    limits : sequence of StabilityLimit
        One column of (magnitude, phase) axes per channel.
    pilots : mapping of str to System or array, optional
        Pilot functions drawn on every channel (a System is evaluated on the
        channel's grid, an array must be on that grid).
    convention : {"feedback", "feedthrough"}
        As in :func:`masst.stability.pilot_exceedance`.
    """
    from matplotlib.figure import Figure

    limits = list(limits)
    if not limits or not all(isinstance(lim, StabilityLimit) for lim in limits):
        raise ValidationError("plot_stability_limits: give one or more StabilityLimit")
    if convention not in ("feedback", "feedthrough"):
        raise ValidationError(f"plot_stability_limits: convention must be 'feedback' or "
                              f"'feedthrough', found {convention!r}")
    fig = Figure(figsize=(4.2 * len(limits), 6.0), layout="constrained")
    axs = fig.subplots(2, len(limits), sharex="col", squeeze=False)
    for j, lim in enumerate(limits):
        am, ap = axs[0, j], axs[1, j]
        am.loglog(lim.freq_hz, lim.magnitude, "k", lw=2, label="vehicle limit")
        ap.semilogx(lim.freq_hz, lim.phase_deg, "k", lw=2)
        for i, (label, pilot) in enumerate((pilots or {}).items()):
            hp = _system_response(pilot, lim.freq_hz)[0, 0] if isinstance(pilot, System) else \
                np.asarray(pilot, dtype=complex)
            if convention == "feedthrough":
                hp = -hp
            c = _COLOURS[i % len(_COLOURS)]
            am.loglog(lim.freq_hz, np.abs(hp), color=c, label=str(label))
            # draw the pilot phase on the branch (multiple of 360) nearest the limit's, on average
            ph = np.rad2deg(np.unwrap(np.angle(hp)))
            ph += 360.0 * np.round((lim.phase_deg.mean() - ph.mean()) / 360.0)
            ap.semilogx(lim.freq_hz, ph, color=c)
        am.set_title(lim.channel)
        am.set_ylabel(f"magnitude ({lim.unit})")
        ap.set_ylabel("phase (deg)")
        ap.set_xlabel("frequency (Hz)")
        am.legend(fontsize="small")
    return fig
