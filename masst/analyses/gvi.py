"""The GVI analysis: vibration indices, the N_b/rev summary and the hub-load spectrum.

``analysis.gvi`` names the input swept (default: the assembly's first input)
and the outputs feeding each sub-index; ``analysis.nb_rev`` the blade-passage
frequency and its band. :func:`run` computes :class:`GVIRun` on a model
already built; the writers show and store it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..core.system import System
from ..errors import ValidationError
from .responses import responses_csv, responses_figure_job, responses_h5
from .sweep import grid, with_parameters

if TYPE_CHECKING:
    from ..indices import GVIResult, NbRevSummary
    from ..indices.harmonics import HarmonicGVIResult
    from ..sweep import FrequencyResponse

__all__ = ["NbRevSpec", "GVISpec", "HubLoadsSpec", "GVIRun", "run", "run_gvi", "gvi_sweep",
           "gvi_of_model", "gvi_options", "gvi_signals", "harmonic_of_model", "gvi_table",
           "gvi_output_names", "lines", "write_csv", "write_h5", "html", "band_section",
           "loads_section"]


@dataclass(frozen=True)
class NbRevSpec:
    """Blade-passage frequency ``N_b Omega`` and the band reported around it."""

    n_blades: int
    rotor_speed_rad_s: float
    band_pct: float = 5.0
    parameter: str | None = None  # the assembly parameter the rotor speed follows, if any
    speed_range_pct: tuple[float, float] | None = None  # operating band, % of rotor_speed
    speed_points: int = 7

    @property
    def frequency_hz(self) -> float:
        """``N_b Omega / (2 pi)`` in Hz.

        >>> round(NbRevSpec(4, 2 * np.pi * 5.0).frequency_hz, 12)
        20.0
        """
        return self.n_blades * self.rotor_speed_rad_s / (2 * np.pi)


@dataclass(frozen=True)
class GVISpec:
    """Which outputs feed which sub-index, and the weights (1/4 each, hands 1/2 each,
    amplitude convention when the file is silent)."""

    input: str | None = None
    convention: str = "amplitude"
    weights: Mapping[str, float] = field(default_factory=lambda: {
        "cC": 0.25, "cH": 0.25, "cV": 0.25, "cF": 0.25})
    weight_bounds: Mapping[str, tuple[float, float]] | None = None
    c_col: float = 0.5
    c_cyc: float = 0.5
    seat_z: str = "seat_az"
    seat_x: str | None = None
    seat_y: str | None = None
    hand_col: tuple[str, ...] = ("hand_col_ax", "hand_col_ay", "hand_col_az")
    hand_cyc: tuple[str, ...] = ("hand_cyc_ax", "hand_cyc_ay", "hand_cyc_az")
    eye_z: str = "eye_az"
    foot: tuple[str, ...] = ("foot_ax", "foot_ay", "foot_az")
    hub_load_spectrum: Mapping[int, float] | None = None
    #: ``vertical`` (seed 003 Eq. 11: the last ``foot`` name, the z component), ``norm``
    #: (all ``foot`` names) or ``iso2631`` (x, y, z with the ISO 2631-1 feet factors).
    fvi: str = "vertical"
    #: ``absolute`` (seed 003) or ``relative`` (eye minus ``display_z``).
    vvi: str = "absolute"
    display_z: str | None = None
    #: six-component blocked hub loads (``analysis.gvi.hub_loads``)
    hub_loads: HubLoadsSpec | None = None

    def foot_signals(self) -> tuple[str, ...] | None:
        """The foot outputs the FVI form uses (None: absent, with a zero FVI weight)."""
        if self.foot is None:
            return None
        return self.foot[-1:] if self.fvi == "vertical" else self.foot

    def foot_factors(self):
        """ISO 2631-1 feet factors for ``fvi: iso2631``, else None."""
        from ..indices.subindices import FEET_DIRECTION_FACTORS

        return FEET_DIRECTION_FACTORS if self.fvi == "iso2631" else None


@dataclass(frozen=True)
class HubLoadsSpec:
    """Six-component blocked hub loads at the rotor harmonics (``analysis.gvi.hub_loads``).

    ``inputs`` maps each component given (``Fx`` ... ``Mz``) to the assembly input
    that applies it; ``loads`` holds the phasors (N, N m).
    """

    inputs: Mapping[str, str]
    loads: object  # masst.indices.HubLoadSet


@dataclass(frozen=True, eq=False)
class GVIRun:
    """Everything the GVI command and the report show.

    Attributes
    ----------
    model : System
        The model the indices were computed on.
    response : FrequencyResponse
        Every output per the GVI input on the analysis grid (with N_b/rev on it).
    gvi : GVIResult
    nb_rev : NbRevSummary or None
    harmonic : HarmonicGVIResult or None
        Indices under the configured hub loads (six-component set or spectrum).
    parameters : dict
        SI parameter values used.
    shown : tuple of str
        The outputs feeding the indices (those the report shows).
    band : OperatingBand or None
        Index maxima over the rotor-speed range (``nb_rev.speed_range_pct``).
    hub_loads : HubLoadsSpec or None
        The load set the indices were computed under.
    """

    model: System
    response: FrequencyResponse
    gvi: GVIResult
    nb_rev: NbRevSummary | None
    harmonic: HarmonicGVIResult | None
    parameters: dict
    shown: tuple[str, ...] = ()
    band: object = None
    hub_loads: HubLoadsSpec | None = None


def run_gvi(asm, **parameters) -> GVIRun:
    """GVI per unit of the configured input, N_b/rev summary and hub-load indices.

    N_b/rev follows the rotor-speed parameter when ``nb_rev.rotor_speed`` names one.
    """
    from ..assembly.prepared import shared_prepared

    asm = with_parameters(asm, **parameters)
    gvi_sweep(asm)  # no GVI configured: fail before building
    # the operating band rebuilds through the same prepared assembly: what the rotor
    # speed does not reach is built once
    return gvi_of_model(asm, shared_prepared(asm).build(asm, **parameters))


def gvi_sweep(asm) -> tuple[np.ndarray, str]:
    """The frequency grid (Hz, with N_b/rev on it) and the input the GVI analysis sweeps."""
    spec = asm.analysis.gvi
    if spec is None:
        raise ValidationError(f"{asm.file}: no GVI analysis configured (analysis.gvi)")
    return grid(asm), spec.input or asm.input_names[0]


def gvi_of_model(asm, model: System, response=None) -> GVIRun:
    """:func:`run_gvi` on a model already built from ``asm``.

    ``response``, when given, is the model's sweep on :func:`gvi_sweep`'s grid
    and input (batch studies sweep many models at once); else it is computed.
    """
    from ..indices import gvi_from_response, nbrev
    from ..sweep import frequency_response

    grid, inp = gvi_sweep(asm)
    spec = asm.analysis.gvi
    signals = gvi_signals(asm)
    if response is None:
        response = frequency_response(model, grid, inputs=[inp])
    elif response.inputs != (inp,) or not np.array_equal(response.freq_hz, grid):
        raise ValidationError(f"{asm.file}: the response given is not on the GVI sweep (input "
                              f"{inp!r}, {grid.size} frequencies); found inputs "
                              f"{response.inputs} and {response.freq_hz.size} frequencies")
    result = gvi_from_response(response, signals, input=inp, **gvi_options(asm))
    nb = asm.analysis.nb_rev
    summary = None
    harmonic = None
    band = None
    if nb is not None:
        rotor_hz = nb.rotor_speed_rad_s / (2 * np.pi)
        summary = nbrev(result, nb.n_blades, rotor_hz, nb.band_pct / 100.0)
        # the band's evaluation of the nominal model at the loaded harmonics is the one
        # the hub-load indices make (same model, frequencies, signals and method): once
        points: dict = {}
        harmonic = harmonic_of_model(asm, model, rotor_hz, points=points)
        if nb.speed_range_pct is not None:
            from .modes import modes_table
            from .operating_band import operating_band

            band = operating_band(asm, model, harmonic,
                                  lambda models, hz: band_indices(asm, models, hz,
                                                                  points=points),
                                  modes_table)
    shown = tuple(n for n in gvi_output_names(asm) if n in response.outputs)
    return GVIRun(model, response, result, summary, harmonic,
                  dict(model.metadata.get("parameters_si", {})), shown, band, spec.hub_loads)


def gvi_options(asm) -> dict:
    """Keyword arguments of :func:`masst.indices.gvi` the assembly's GVI analysis sets."""
    spec = asm.analysis.gvi
    order = ("cC", "cH", "cV", "cF")  # file names -> SUBINDEX_NAMES order (cvi hvi vvi fvi)
    kw = dict(weights=tuple(spec.weights[k] for k in order), c_col=spec.c_col,
              convention=spec.convention, foot_factors=spec.foot_factors())
    if spec.weight_bounds:
        from ..indices import WeightBounds

        b = spec.weight_bounds
        kw["bounds"] = WeightBounds(lower=tuple(b.get(k, (0.0, 1.0))[0] for k in order),
                                    upper=tuple(b.get(k, (0.0, 1.0))[1] for k in order))
    return kw


def gvi_signals(asm):
    """The :class:`masst.indices.GVISignals` of the assembly's GVI analysis."""
    from ..indices import GVISignals

    spec = asm.analysis.gvi
    return GVISignals(seat_z=spec.seat_z, hand_col=spec.hand_col, hand_cyc=spec.hand_cyc,
                      eye_z=spec.eye_z, foot=spec.foot_signals(), seat_x=spec.seat_x,
                      seat_y=spec.seat_y,
                      display_z=spec.display_z if spec.vvi == "relative" else None)


def _hub_loads(asm):
    """``(loads, harmonics)`` of the configured hub loads, or None.

    ``loads``: loaded input -> complex amplitudes per harmonic. The six-component load set
    (``hub_loads``) wins over the single-input ``hub_load_spectrum``.
    """
    from ..indices import HUB_LOAD_COMPONENTS

    spec = asm.analysis.gvi
    if spec.hub_loads is not None:
        ls = spec.hub_loads.loads
        loads = {name: ls.loads[HUB_LOAD_COMPONENTS.index(comp)]
                 for comp, name in spec.hub_loads.inputs.items()}
        return loads, np.asarray(ls.harmonics)
    if spec.hub_load_spectrum:
        harmonics = np.array(sorted(spec.hub_load_spectrum))
        inp = spec.input or asm.input_names[0]
        return {inp: np.array([spec.hub_load_spectrum[h] for h in harmonics],
                              dtype=complex)}, harmonics
    return None


def _point_response(model: System, freqs, inputs, outputs, points: dict | None = None):
    """The model's response at a few frequencies (``points``: the evaluations already
    made by this analysis, keyed by model, frequencies and signals; the same call gives
    the same numbers, so one evaluation serves every index that asks for it)."""
    from ..sweep import frequency_response

    key = (id(model), np.asarray(freqs, dtype=float).tobytes(), tuple(inputs), tuple(outputs))
    hit = points.get(key) if points is not None else None
    if hit is not None and hit[0] is model:
        return hit[1]
    # a few frequencies: an LU of sI - A each costs less than reducing A
    fr = frequency_response(model, freqs, inputs=list(inputs), outputs=list(outputs),
                            method="direct" if np.size(freqs) <= 3 else "auto")
    if points is not None:
        points[key] = (model, fr)   # the model held: its id stays unique
    return fr


def harmonic_of_model(asm, model: System, rotor_hz: float, *, points: dict | None = None):
    """Indices under the configured hub loads at rotor speed ``rotor_hz`` (rev/s), or None.

    The six-component load set (``hub_loads``) wins over the single-input
    ``hub_load_spectrum``; either way the responses of all loaded inputs are
    superposed with their phasors before weighting. ``points``: evaluations to share
    with the operating band (see :func:`gvi_of_model`).
    """
    from ..indices import harmonic_gvi_from_response

    config = _hub_loads(asm)
    if config is None:
        return None
    loads, harmonics = config
    signals = gvi_signals(asm)
    at = _point_response(model, harmonics * rotor_hz, list(loads),
                         list(dict.fromkeys(signals.outputs())), points)
    return harmonic_gvi_from_response(at, rotor_hz, loads, harmonics, signals,
                                      **gvi_options(asm))


def band_indices(asm, models, rotor_hz, *,
                 points: dict | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """Indices at ``N_b Omega`` per unit GVI input and under the hub loads, per rotor speed.

    ``models[i]`` is the model at rotor speed ``rotor_hz[i]`` (rev/s). Each model is
    evaluated once, at its harmonics and N_b/rev, for the GVI input and every loaded
    input; the indices of all speeds are then worked out together (they are pointwise
    in frequency: the same numbers as one speed at a time, up to rounding). ``points``:
    evaluations to share with the hub-load indices (see :func:`gvi_of_model`).

    Returns
    -------
    unit : ndarray, shape (ns, 5)
        ``cvi hvi vvi fvi gvi`` per unit GVI input.
    load : ndarray, shape (ns, 5) or None
        The same under the hub loads (RSS over the harmonics), None without loads.
    """
    from ..indices import apply_load_spectrum, gvi_from_response
    from ..indices.harmonics import combine_harmonics
    from ..sweep import FrequencyResponse

    _, inp = gvi_sweep(asm)
    nb = asm.analysis.nb_rev
    signals = gvi_signals(asm)
    options = gvi_options(asm)
    outputs = list(dict.fromkeys(signals.outputs()))
    rotor_hz = np.asarray(rotor_hz, dtype=float)
    config = _hub_loads(asm)
    loads, harmonics = config if config is not None else ({}, np.zeros(0, dtype=int))
    inputs = list(loads) + ([] if inp in loads else [inp])
    nh = harmonics.size
    hit = np.flatnonzero(harmonics == nb.n_blades)
    i_unit = int(hit[0]) if hit.size else nh    # N_b/rev among the harmonics, or added
    at = []
    for m, hz in zip(models, rotor_hz, strict=True):
        freqs = harmonics * hz if hit.size else np.append(harmonics * hz, nb.n_blades * hz)
        at.append(_point_response(m, freqs, inputs, outputs, points))
    R = np.stack([fr.response for fr in at])           # (speeds, outputs, inputs, freqs)
    j_unit = inputs.index(inp)
    unit_fr = FrequencyResponse(nb.n_blades * rotor_hz, R[:, :, j_unit, i_unit].T[:, None, :],
                                (inp,), outputs, (at[0].input_units[j_unit],),
                                at[0].output_units, "band points", "band")
    unit = _five(gvi_from_response(unit_fr, signals, input=inp, **options))
    if not loads:
        return unit, None
    # the phasors a_ok = sum_j H_oj(k Omega) F_jk of every speed, speed-major
    ns, p = R.shape[:2]
    H = R[:, :, :len(loads), :nh].transpose(1, 2, 0, 3).reshape(p, len(loads), ns * nh)
    F = np.tile(np.array([loads[name] for name in loads], dtype=complex), (1, ns))
    acc = apply_load_spectrum(H, F)
    load_fr = FrequencyResponse((rotor_hz[:, None] * harmonics).ravel(), acc[:, None, :],
                                ("hub loads",), outputs, ("",), at[0].output_units,
                                "band points under the hub loads", "band")
    per = gvi_from_response(load_fr, signals, input="hub loads", **options)
    return unit, _five(combine_harmonics(per, ns))


def _five(result) -> np.ndarray:
    """``cvi hvi vvi fvi gvi`` of every entry, shape (nf, 5)."""
    return np.column_stack([np.asarray(result.get(n), dtype=float)
                            for n in ("cvi", "hvi", "vvi", "fvi", "gvi")])


def gvi_table(run: GVIRun, asm) -> list[str]:
    """Text lines of the GVI summary (terminal output)."""
    r = run.gvi
    lines = [f"GVI of {asm.name!r} per unit {asm.analysis.gvi.input or asm.input_names[0]} "
             f"[{r.units or 'unspecified units'}], {r.convention} convention, weights "
             f"cC={r.weights.cvi:g} cH={r.weights.hvi:g} cV={r.weights.vvi:g} cF={r.weights.fvi:g}"]
    names = ("cvi", "hvi", "vvi", "fvi", "gvi")
    nb = run.nb_rev
    width = max(len(n) for n in ("index", *names, *(nb.names if nb is not None else ())))
    absent = set(r.absent)
    lines.append(f"{'index':{width}s} {'peak':>12s} {'at Hz':>8s}")
    for name in names:
        if name in absent:
            lines.append(f"{name:{width}s} {'absent':>12s}   (no signals; weight 0)")
            continue
        curve = r.get(name)
        i = int(np.argmax(curve))
        lines.append(f"{name:{width}s} {curve[i]:12.4e} {r.freq_hz[i]:8.2f}")
    if nb is not None:
        lines.append(f"N_b/rev = {nb.freq_hz:.3f} Hz (band {nb.band_hz[0]:.2f}-{nb.band_hz[1]:.2f} Hz); "
                     f"envelope max set by {nb.max_by}")
        lines.append(f"{'index':{width}s} {'at Nb/rev':>12s} {'band min':>12s} {'band max':>12s} "
                     f"{'band mean':>12s}")
        for name in nb.names:
            if name in absent:
                lines.append(f"{name:{width}s} {'absent':>12s}")
                continue
            v, lo, hi, mean = nb.get(name)
            lines.append(f"{name:{width}s} {v:12.4e} {lo:12.4e} {hi:12.4e} {mean:12.4e}")
    if run.harmonic is not None:
        h = run.harmonic
        lines.append("Under the hub-load spectrum: " + ", ".join(
            f"{n}={float(np.asarray(getattr(h.combined, n)).ravel()[0]):.4e}"
            for n in ("cvi", "hvi", "vvi", "fvi", "gvi")))
    return lines


def gvi_output_names(asm) -> list[str]:
    """The outputs feeding the sub-indices, each once, in sub-index order."""
    g = asm.analysis.gvi
    names = []
    for key in ("seat_z", "seat_x", "seat_y", "hand_col", "hand_cyc", "eye_z", "foot"):
        v = getattr(g, key)
        if v is None:
            continue
        names.extend((v,) if isinstance(v, str) else v)
    return list(dict.fromkeys(names))


def run(asm, model: System, parameters=None, response=None) -> GVIRun:
    """The registry's entry point: :func:`gvi_of_model` (``response``: the model's GVI
    sweep when already computed, e.g. by a batch of same-size models)."""
    return gvi_of_model(asm, model, response)


lines = gvi_table


def write_csv(run: GVIRun, folder) -> list[str]:
    """``gvi.csv``, ``nbrev.csv`` and ``harmonics.csv`` (when configured), ``responses.csv``."""
    from ..indices import save_gvi, save_harmonics, save_hub_loads, save_nbrev, save_operating_band

    written = ["gvi.csv"]
    save_gvi(run.gvi, folder / "gvi.csv")
    if run.nb_rev is not None:
        save_nbrev(run.nb_rev, folder / "nbrev.csv")
        written.append("nbrev.csv")
    if run.harmonic is not None:
        save_harmonics(run.harmonic, folder / "harmonics.csv")
        written.append("harmonics.csv")
    if run.hub_loads is not None:
        save_hub_loads(run.hub_loads.loads, folder / "hub_loads.csv")
        written.append("hub_loads.csv")
    if run.band is not None:
        save_operating_band(run.band, folder / "operating_band.csv")
        written.append("operating_band.csv")
    responses_csv(run.response, folder / "responses.csv", run.shown, run.response.inputs[0])
    written.append("responses.csv")
    return written


def write_h5(run: GVIRun, group) -> None:
    """``freq_hz``, ``indices/<name>`` and ``indices/max_by``, ``responses/<output>``,
    ``nbrev/{names,value,band_min,band_max,freq_hz}``."""
    res, nb = run.gvi, run.nb_rev
    for name in res.quantity_names():
        group[f"indices/{name}"] = res.get(name)
    group["indices/max_by"] = np.array(res.max_by, dtype="S")
    responses_h5(run.response, group, run.shown, run.response.inputs[0])
    if nb is not None:
        group["nbrev/names"] = np.array(nb.names, dtype="S")
        group["nbrev/value"] = nb.value
        group["nbrev/band_min"] = nb.band_min
        group["nbrev/band_max"] = nb.band_max
        group["nbrev/freq_hz"] = nb.freq_hz


def levels_section(fr, freq_hz: float) -> str:
    """Table of every acceleration output at N_b/rev, in m/s^2 and g (per kN of a force)."""
    from ..indices.levels import acceleration_levels
    from ..report.html import escape, table

    inp = fr.inputs[0]
    per_kn = fr.input_units[fr.inputs.index(inp)] == "N"
    levels = acceleration_levels(fr, freq_hz, inp, scale=1e3 if per_kn else 1.0)
    per = "per kN" if per_kn else f"per unit {escape(inp)}"
    return (f"<h2>Accelerations at N<sub>b</sub>/rev</h2><p>Amplitudes {per} of "
            f"{escape(inp)} (g = 9.80665 m/s<sup>2</sup>).</p>"
            + table(["output", f"m/s^2 {per}", f"g {per}", "phase (deg)"],
                    [(lv.name, f"{lv.m_s2:.4g}", f"{lv.g:.4g}", f"{lv.phase_deg:+.1f}")
                     for lv in levels]))


def band_section(band, units, in_unit, inp) -> list[str]:
    """N_b/rev over the rotor-speed band: point value, band maximum, where, flagged modes."""
    from ..report.html import escape, table

    lo, hi = band.percent[0], band.percent[-1]
    rpm = band.rotor_speed_rad_s * 60 / (2 * np.pi)
    out = [f"<h2>N<sub>b</sub>/rev over the rotor-speed band {lo:g}&ndash;{hi:g} % "
           f"({rpm[0]:.1f}&ndash;{rpm[-1]:.1f} rpm)</h2>",
           f"<p>{band.percent.size} rotor speeds; the model is "
           f"{'rebuilt at each speed (the rotor follows it)' if band.rebuilt else 'the nominal one'}"
           f". Point value at 100 % beside the band maximum and where it occurs.</p>"]
    header = ["index", f"at 100 % [{units or '-'} per {in_unit or 'unit'} {inp}]", "band max",
              "at % NR"]
    rows = [(n, f"{band.point_unit[i]:.4e}", f"{band.band_max()[i]:.4e}",
             f"{band.at_max()[i]:g}") for i, n in enumerate(band.names)]
    if band.load_values is not None:
        header += ["under hub loads at 100 % [m/s^2]", "band max", "at % NR"]
        rows = [r + (f"{band.point_load[i]:.4e}", f"{band.band_max(True)[i]:.4e}",
                     f"{band.at_max(True)[i]:g}") for i, r in enumerate(rows)]
    out.append(table(header, rows))
    if band.modes_in_band:
        out.append("<p><strong>Modes within the band</strong> (the point value is fragile): " +
                   escape("; ".join(f"{m.freq_hz:.3f} Hz, {100 * m.damping_ratio:.2f} % "
                                         f"damping, {m.dominant} (in the {k}/rev band)"
                                         for k, m in band.modes_in_band)) + ".</p>")
    else:
        out.append("<p>No mode of the model lies within the band of a loaded harmonic.</p>")
    return out


def _sentence(text: str) -> str:
    """A free-text description as a sentence: capital first letter, closing full stop.

    >>> _sentence("representative 5/rev loads (estimates)")
    'Representative 5/rev loads (estimates).'
    >>> _sentence("")
    ''
    """
    text = (text or "").strip()
    if not text:
        return ""
    if text[-1] not in ".!?":
        text += "."
    return text[0].upper() + text[1:]


def loads_section(asm, harmonic, hub_loads) -> list[str]:
    """The blocked hub-load set (components, units, phases) and the indices under it."""
    from ..report.html import escape, table

    c = harmonic.combined
    g = asm.analysis.gvi
    out = []
    if hub_loads is not None:
        from ..indices import HUB_LOAD_COMPONENTS, HUB_LOAD_UNITS

        ls = hub_loads.loads
        out.append("<h2>Under the blocked hub loads</h2>")
        out.append(f"<p>Blocked (fixed-hub) rotor loads at node {escape(ls.node)}, global "
                   f"axes x forward, y left, z up, moments about the node; phasors "
                   f"Re(F exp(i k &Omega; t)); the responses to all components are superposed "
                   f"before weighting. {escape(_sentence(ls.description))}</p>")
        rows = []
        for j, k in enumerate(ls.harmonics):
            for i, comp in enumerate(HUB_LOAD_COMPONENTS):
                v = ls.loads[i, j]
                if v != 0:
                    rows.append((f"{k}/rev", comp, f"{abs(v):.4g}", HUB_LOAD_UNITS[i],
                                 f"{np.degrees(np.angle(v)):.1f}",
                                 hub_loads.inputs.get(comp, "-")))
        out.append(table(["harmonic", "component", "amplitude", "unit", "phase (deg)",
                           "input"], rows))
    else:
        out.append("<h2>Under the hub-load spectrum</h2>")
        out.append(f"<p>Loads (N) on input {escape(g.input or asm.input_names[0])}.</p>")
    from ..indices.levels import G0

    per = harmonic.per_harmonic
    head = ["index"] + [f"{k}/rev [{per.units or '-'}]" for k in harmonic.harmonics] + \
        [f"RSS over harmonics [{per.units or '-'}]", "(g)"]
    out.append(table(head, [(n, *(f"{v:.4e}" for v in per.get(n)),
                              f"{float(np.ravel(c.get(n))[0]):.4e}",
                              f"{float(np.ravel(c.get(n))[0]) / G0:.4e}")
                             for n in ("cvi", "hvi", "vvi", "fvi", "gvi")]))
    return out


def html(run: GVIRun, asm) -> str:
    """The section's text: weights, N_b/rev table, hub-load spectrum, peaks (its four
    figures: :func:`figure_jobs`)."""
    from ..report.html import escape, table

    res, nb, fr = run.gvi, run.nb_rev, run.response
    parts = [f"<p class='meta'>GVI weights cC={res.weights.cvi:g}, cH={res.weights.hvi:g}, "
             f"cV={res.weights.vvi:g}, cF={res.weights.fvi:g}; {res.convention} "
             f"convention; indices in {escape(res.units or '-')} per unit "
             f"{escape(fr.inputs[0])}.</p>"]
    if nb is not None:
        parts.append(f"<h2>At N<sub>b</sub>/rev = {nb.freq_hz:.3f} Hz</h2>")
        parts.append(f"<p>Band {nb.band_hz[0]:.3f}–{nb.band_hz[1]:.3f} Hz; robust envelope at "
                     f"N<sub>b</sub>/rev: max set by {nb.max_by}, min by {nb.min_by}.</p>")
        rows = [(n, f"{nb.value[i]:.4e}", f"{nb.band_min[i]:.4e}", f"{nb.band_max[i]:.4e}",
                 f"{nb.band_mean[i]:.4e}") for i, n in enumerate(nb.names)]
        parts.append(table(["index", "at Nb/rev", "band min", "band max", "band mean"], rows))
        parts.append(levels_section(fr, nb.freq_hz))
    if run.band is not None:
        parts.extend(band_section(run.band, res.units, fr.input_units[0], fr.inputs[0]))
    if run.harmonic is not None:
        parts.extend(loads_section(asm, run.harmonic, run.hub_loads))
    parts.append("<h2>Indices versus frequency</h2>")
    peaks = res.peaks()
    parts.append(table(["index", "peak", "at Hz"], [
        (n, f"{peaks.value[i]:.4e}", f"{peaks.freq_hz[i]:.2f}")
        for i, n in enumerate(peaks.names)]))
    return "\n".join(parts)


def figure_jobs(run: GVIRun, asm=None) -> list:
    """The section's figures (:class:`FigureJob <masst.report.drawing.FigureJob>` objects):
    GVI with the conventional index, the stacked contributions, the robust envelope and
    the Bode plot of the outputs."""
    from ..report import plots
    from ..report.drawing import FigureJob

    res = run.gvi
    nb, units = plots.nb_marker(run.nb_rev), res.units
    w = res.weights.as_array()
    bounded = None if res.bounded is None else (res.bounded.lower, res.bounded.upper)
    return [FigureJob(plots.gvi_figure, (res.freq_hz, res.gvi, res.conventional, units, nb),
                      "GVI versus frequency with the conventional index"),
            FigureJob(plots.breakdown_figure,
                      (res.freq_hz, [float(x) for x in w], [res.subindices[i] for i in range(4)],
                       res.gvi, units, nb), "Stacked sub-index contributions"),
            FigureJob(plots.envelope_figure, (res.freq_hz, res.gvi_min, res.gvi_max, bounded,
                                              np.asarray(res.max_by), res.gvi, units, nb),
                      "Robust envelope with the dominant sub-index"),
            responses_figure_job(run.response, run.shown, run.response.inputs[0], run.nb_rev)]
