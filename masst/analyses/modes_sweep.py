"""Modes versus one parameter (``analysis.modes_sweep``): where the model loses stability.

The model is built at every parameter value (the model the other analyses
use is not enough here).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ValidationError

__all__ = ["ModesSweepSpec", "ModesSweep", "run_modes_sweep", "modes_sweep_table", "run", "lines",
           "write_csv", "write_h5", "html"]


@dataclass(frozen=True)
class ModesSweepSpec:
    """Eigenvalues versus one parameter, values in SI from ``start`` to ``stop``."""

    parameter: str
    start: float
    stop: float
    n_points: int = 41
    f_max_hz: float | None = None

    def values(self) -> np.ndarray:
        """The parameter values (SI), shape (n_points,).

        >>> ModesSweepSpec("k", 1.0, 2.0, 3).values()
        array([1. , 1.5, 2. ])
        """
        return np.linspace(self.start, self.stop, self.n_points)


@dataclass(frozen=True, eq=False)
class ModesSweep:
    """Poles of the assembled model versus one parameter.

    Attributes
    ----------
    parameter : str
    values : ndarray, shape (nv,)
        Parameter values (SI).
    poles : list of ndarray
        Poles (rad/s) at each value (upper half plane and real ones).
    max_real : ndarray, shape (nv,)
        Largest real part at each value (1/s); positive = unstable.
    min_damping : ndarray, shape (nv,)
        Smallest damping ratio of the oscillatory poles below ``f_max``.
    """

    parameter: str
    values: np.ndarray
    poles: list
    max_real: np.ndarray
    min_damping: np.ndarray

    def unstable_ranges(self) -> list[tuple[float, float]]:
        """Parameter intervals (grid resolution) where some pole has a positive real part."""
        unstable = self.max_real > 1e-9
        out = []
        k = 0
        while k < unstable.size:
            if unstable[k]:
                j = k
                while j + 1 < unstable.size and unstable[j + 1]:
                    j += 1
                out.append((float(self.values[k]), float(self.values[j])))
                k = j + 1
            else:
                k += 1
        return out


def run_modes_sweep(asm, **parameters) -> ModesSweep:
    """Eigenvalues versus the configured parameter (``analysis.modes_sweep``).

    Rigid-body and integrator poles (``|p| < 1e-6`` rad/s) are left out of the
    damping statistics, not of ``poles``.
    """
    spec = asm.analysis.modes_sweep
    if spec is None:
        raise ValidationError(f"{asm.file}: no modes_sweep configured (analysis.modes_sweep)")
    values = spec.values()
    poles, max_real, min_damp = [], [], []
    for v in values:
        model = asm.build(**{**parameters, spec.parameter: float(v)})
        p = model.poles()
        p = p[p.imag >= -1e-12]
        poles.append(p)
        moving = p[np.abs(p) > 1e-6]
        max_real.append(float(moving.real.max()) if moving.size else 0.0)
        osc = moving[moving.imag > 1e-9]
        if spec.f_max_hz is not None:
            osc = osc[np.abs(osc) <= 2 * np.pi * spec.f_max_hz]
        min_damp.append(float(np.min(-osc.real / np.abs(osc))) if osc.size else np.nan)
    return ModesSweep(spec.parameter, values, poles, np.array(max_real), np.array(min_damp))


def modes_sweep_table(ms: ModesSweep, unit: str = "") -> list[str]:
    """Text lines: least damping and largest real part per parameter value.

    Parameter values are shown in ``unit`` (the parameter's own unit), converted
    from SI.
    """
    from ..io.units import convert, si_unit

    def show(v):
        return convert(v, si_unit(unit), unit) if unit else v

    lines = [f"{ms.parameter} [{unit or 'SI'}]   min damping ratio   max real part (1/s)"]
    for v, z, r in zip(ms.values, ms.min_damping, ms.max_real, strict=True):
        lines.append(f"{show(v):14.6g}   {z:17.4f}   {r:+.4e}{'  UNSTABLE' if r > 1e-9 else ''}")
    rng = ms.unstable_ranges()
    lines.append(("unstable for " + ", ".join(f"{show(a):g}..{show(b):g}" for a, b in rng)
                  + f" {unit}") if rng else "stable over the whole range")
    return lines


def run(asm, model=None, parameters=None) -> ModesSweep:
    """The registry's entry point: :func:`run_modes_sweep` (``model`` is not used)."""
    return run_modes_sweep(asm, **dict(parameters or {}))


def lines(ms: ModesSweep, asm) -> list[str]:
    """:func:`modes_sweep_table` in the parameter's own unit."""
    return modes_sweep_table(ms, asm.parameters[ms.parameter].unit)


def write_csv(ms: ModesSweep, folder) -> list[str]:
    """``modes_sweep.csv`` (SI values)."""
    from ..io.tables import save_table_csv

    save_table_csv([(f"{ms.parameter}_si", ms.values), ("max_real_1_per_s", ms.max_real),
                    ("min_damping_ratio", ms.min_damping)], folder / "modes_sweep.csv",
                   [f"poles versus {ms.parameter} (SI values)"], kind="modes_sweep")
    return ["modes_sweep.csv"]


def write_h5(ms: ModesSweep, group) -> None:
    """``modes_sweep/{values_si,max_real,min_damping}``."""
    group["modes_sweep/values_si"] = ms.values
    group["modes_sweep/max_real"] = ms.max_real
    group["modes_sweep/min_damping"] = ms.min_damping


def figure_job(ms: ModesSweep, unit: str):
    """Damping ratio of every mode versus the parameter (in ``unit``): a
    :class:`FigureJob <masst.report.drawing.FigureJob>`."""
    from ..io.units import convert, si_unit
    from ..report import plots
    from ..report.drawing import FigureJob

    x = np.array([convert(v, si_unit(unit), unit) for v in ms.values]) if unit else ms.values
    return FigureJob(plots.modes_damping_figure, (x, list(ms.poles), ms.parameter, unit),
                     f"Modal damping versus {ms.parameter}")


def html(ms: ModesSweep, asm) -> str:
    """The section's text: the stable/unstable verdict (its figure: :func:`figure_jobs`)."""
    from ..report.html import escape

    unit = asm.parameters[ms.parameter].unit
    verdict = modes_sweep_table(ms, unit)[-1]
    return "\n".join([f"<h2>Stability versus {escape(ms.parameter)}</h2>",
                      f"<p>{escape(verdict)}.</p>"])


def figure_jobs(ms: ModesSweep, asm) -> list:
    """The damping figure, in the parameter's unit."""
    return [figure_job(ms, asm.parameters[ms.parameter].unit)]
