"""Figures of the report's pilot-vehicle loops: Nyquist curves and the root locus.

They take what the stability analysis computed (curves, a
:class:`~masst.stability.RootLocus`) and draw it with :mod:`masst.stability.plots`,
so a :class:`~masst.report.drawing.FigureJob` of them carries values only; see
:func:`masst.analyses.stability.loop_figures`.
"""

from __future__ import annotations

import numpy as np

from . import plots

__all__ = ["nyquist_figure", "root_locus_figure"]


def nyquist_figure(loop: str, g0: float, curves) -> bytes:
    """The Nyquist curves of every pilot's loop at the gear ratio ``g0`` (``curves``:
    pilot label -> ``L(j w)``), the critical point -1 marked."""
    from ..stability.plots import plot_nyquist_curves

    fig, ax = plots.figure(7.0, 4.8)
    plot_nyquist_curves(curves, ax)
    ax.set_title(f"{loop}: Nyquist of L at G = {g0:g} (critical point -1, mirror dashed)",
                 fontsize=10, y=plots.TITLE_Y)
    return plots.figure_png(fig, tight=False)


def root_locus_figure(loop: str, pilot: str, locus, shown, crossing_hz: float) -> bytes:
    """The root locus of ``pilot``'s loop over the gear ratio, poles at the gear ratios
    ``shown`` marked, zoomed on the crossing at ``crossing_hz`` (nan or 0: 10 Hz)."""
    from ..stability.plots import plot_root_locus

    fig, ax = plots.figure(7.0, 4.8)
    title = f"{loop}: root locus over the gear ratio ({pilot})"
    plot_root_locus(locus, ax=ax, mark_gains=shown, title=title)
    ax.set_title(title, fontsize=10, y=plots.TITLE_Y)
    # zoom on the crossing: poles far in the left half-plane would squash the view
    top = 3.0 * crossing_hz if np.isfinite(crossing_hz) and crossing_hz > 0 else 30.0
    ax.set_ylim(-0.05 * top, top)
    ax.set_xlim(-0.5 * top, 0.25 * top)
    return plots.figure_png(fig, tight=False)
