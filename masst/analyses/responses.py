"""The responses the report shows: the GVI outputs, or every output to the first input.

Without a GVI analysis the report shows the responses of the sweep's outputs
(all when none listed) to its first input on the sweep grid; with one, the
GVI analysis shows the responses of its signals (:mod:`masst.analyses.gvi`),
written with the same functions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Responses", "run", "lines", "write_csv", "write_h5", "html",
           "responses_csv", "responses_h5", "responses_figure_job"]


@dataclass(frozen=True, eq=False)
class Responses:
    """Responses shown by the report.

    Attributes
    ----------
    response : FrequencyResponse
    shown : tuple of str
        The outputs shown (all of ``response.outputs``).
    input : str
    """

    response: object
    shown: tuple[str, ...]
    input: str


def run(asm, model, parameters=None) -> Responses:
    """The sweep outputs per the first sweep input (or the model's first input)."""
    from ..sweep import frequency_response

    sw = asm.analysis.sweep
    inp0 = list(sw.inputs[:1]) or [model.inputs[0]]
    fr = frequency_response(model, sw.frequencies(), inputs=inp0, outputs=list(sw.outputs) or None)
    return Responses(fr, tuple(fr.outputs), fr.inputs[0])


def lines(result: Responses, asm) -> list[str]:
    """One line per output: peak magnitude and where."""
    fr, inp = result.response, result.input
    out = [f"responses of {asm.name!r} per unit {inp}"]
    for n in result.shown:
        mag = np.abs(fr.get(n, inp))
        i = int(np.argmax(mag))
        out.append(f"{n:24s} peak {mag[i]:.4e} at {fr.freq_hz[i]:.2f} Hz")
    return out


def responses_csv(fr, path, outputs, inp) -> None:
    """``freq_hz``, then ``<output>_abs [unit]`` and ``<output>_phase [deg]`` per output."""
    from ..io.tables import save_table_csv

    cols = [("freq_hz", fr.freq_hz)]
    for n in outputs:
        h = fr.get(n, inp)
        unit = f"{fr.output_units[fr.outputs.index(n)] or '-'}/{fr.input_units[0] or '-'}"
        cols += [(f"{n}_abs [{unit}]", np.abs(h)), (f"{n}_phase [deg]", np.degrees(np.angle(h)))]
    save_table_csv(cols, path, [f"responses per unit {inp}"], kind="responses")


def responses_h5(fr, group, outputs, inp) -> None:
    """``freq_hz`` and ``responses/<output>`` (complex) in an open HDF5 group."""
    group["freq_hz"] = fr.freq_hz
    for n in outputs:
        group[f"responses/{n}"] = fr.get(n, inp)


def responses_figure_job(fr, outputs, inp, nb=None):
    """The Bode plot (magnitude and phase) of ``outputs`` per unit ``inp``, N_b/rev marked
    (``nb``: an N_b/rev summary, or None): a :class:`FigureJob
    <masst.report.drawing.FigureJob>`."""
    from ..report import plots
    from ..report.drawing import FigureJob

    values = {n: fr.get(n, inp) for n in outputs}
    unit = fr.output_units[fr.outputs.index(outputs[0])] if outputs else ""
    return FigureJob(plots.response_figure, (fr.freq_hz, values, inp,
                                             f"{unit}/{fr.input_units[0]}", plots.nb_marker(nb)),
                     "Bode plot of the outputs: magnitude and phase")


def write_csv(result: Responses, folder) -> list[str]:
    """``responses.csv``."""
    responses_csv(result.response, folder / "responses.csv", result.shown, result.input)
    return ["responses.csv"]


def write_h5(result: Responses, group) -> None:
    """``freq_hz`` and ``responses/<output>``."""
    responses_h5(result.response, group, result.shown, result.input)


def html(result: Responses, asm) -> str:
    """The section's heading (its figure: :func:`figure_jobs`)."""
    return "<h2>Frequency responses</h2>"


def figure_jobs(result: Responses, asm=None) -> list:
    """The Bode plot of the shown outputs."""
    return [responses_figure_job(result.response, result.shown, result.input)]
