"""Figures of the GVI report (matplotlib, Agg backend, returned as PNG bytes).

Every figure function takes plain values (arrays, numbers, strings: what a
:class:`~masst.report.drawing.FigureJob` carries to the process that draws it) and
returns the PNG of one figure; the data plotted are exactly the arrays the report
also writes to CSV/HDF5. This module imports only numpy and, when drawing, matplotlib.

Each figure is drawn once: the report's figures have fixed margins
(:func:`fixed_margins`) instead of a layout pass or ``bbox_inches="tight"``, which both
draw the figure a second time to measure it, and the tick labels of log axes are plain
text with Unicode superscripts (``10⁻³``) instead of mathtext, whose parser costs about
0.2 s to build in each process and parses every figure's labels again.
"""

from __future__ import annotations

import io
import re

import numpy as np

__all__ = ["gvi_figure", "breakdown_figure", "envelope_figure", "response_figure",
           "modes_damping_figure", "critical_gear_ratio_figure", "nb_marker",
           "convergence_figure", "figure_png", "png_of_pixels", "figure", "fixed_margins",
           "plain_power_label", "text_width_in", "TITLE_Y", "PNG_COMPRESS_LEVEL"]

#: Title height in axes coordinates, given (matplotlib's automatic placement puts it there
#: too on axes with nothing above them, after measuring every tick label a second time).
TITLE_Y = 1.0
#: zlib level of the PNG files: 3 writes them in about 2/3 of the time of the default 6,
#: 2 % larger (the pixels are the same)
PNG_COMPRESS_LEVEL = 3
_COLORS = {"cvi": "#1f77b4", "hvi": "#ff7f0e", "vvi": "#2ca02c", "fvi": "#d62728"}
_LABELS = {"cvi": "CVI (seat)", "hvi": "HVI (hands)", "vvi": "VVI (eyes)", "fvi": "FVI (feet)"}
_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075"
                                            "\u2076\u2077\u2078\u2079")
_MATH_LABEL = re.compile(r"\$\\mathdefault\{(.*)\}\$")
_POWER = re.compile(r"\^\{(-?[0-9]+)\}")


def plain_power_label(label: str) -> str:
    r"""The mathtext tick label of a log axis as plain text with superscripts.

    Labels in another form are returned unchanged.

    Examples
    --------
    >>> plain_power_label(r"$\mathdefault{10^{-3}}$")
    '10⁻³'
    >>> plain_power_label(r"$\mathdefault{2\times10^{1}}$")
    '2×10¹'
    >>> plain_power_label("0.5")
    '0.5'
    """
    m = _MATH_LABEL.fullmatch(label)
    if m is None:
        return label
    body = _POWER.sub(lambda p: p.group(1).translate(_SUPERSCRIPT),
                      m.group(1).replace("\\times", "\u00d7"))
    return label if any(c in body for c in "\\{}^$_") else body


def _plain_log_labels(fig) -> None:
    """Log axes of ``fig`` labelled by :func:`plain_power_label` (same ticks, same text),
    linear ones in scientific notation beyond 1e-3 .. 1e4."""
    from matplotlib.ticker import LogFormatterSciNotation

    class PlainLogFormatter(LogFormatterSciNotation):
        def __call__(self, x, pos=None):
            return plain_power_label(super().__call__(x, pos))

    from matplotlib.ticker import ScalarFormatter

    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_scale() != "log":
                if type(axis.get_major_formatter()) is ScalarFormatter:
                    # 0.0005 as 5 with the factor 1e-4 above the axis: short labels
                    axis.get_major_formatter().set_powerlimits((-3, 4))
                continue
            for get, put in ((axis.get_major_formatter, axis.set_major_formatter),
                             (axis.get_minor_formatter, axis.set_minor_formatter)):
                old = get()
                if type(old) is LogFormatterSciNotation:
                    put(PlainLogFormatter(old._base, labelOnlyBase=old.labelOnlyBase,
                                          minor_thresholds=old.minor_thresholds,
                                          linthresh=old._linthresh))


def fixed_margins(fig, left: float = 0.95, right: float = 0.2, bottom: float = 0.55,
                  top: float = 0.4, hspace: float | None = None):
    """Margins of ``fig`` in inches (no layout engine): room for the tick labels, axis
    labels and title of the report's figures without measuring them (tick labels of up
    to six characters: :func:`figure_png` keeps linear ones that short)."""
    w, h = fig.get_size_inches()
    fig.set_layout_engine("none")
    fig.subplots_adjust(left=left / w, right=1.0 - right / w, bottom=bottom / h,
                        top=1.0 - top / h, hspace=hspace)
    return fig


def text_width_in(labels, fontsize: float | None = None) -> float:
    """Width (inches) of the widest of ``labels`` in the default font (tick labels: 10 pt),
    measured from the glyphs without drawing anything.

    >>> text_width_in(["a", "abc"]) > text_width_in(["a"]) > 0
    True
    """
    import matplotlib
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextToPath

    prop = FontProperties(size=fontsize or matplotlib.rcParams["ytick.labelsize"])
    measure = TextToPath().get_text_width_height_descent
    return max((measure(str(t), prop, ismath=False)[0] for t in labels), default=0.0) / 72.0


def figure(width=8.0, height=4.2):
    """A figure with one axes and :func:`fixed_margins`."""
    from matplotlib.figure import Figure  # no pyplot: no global figure state

    fig = Figure(figsize=(width, height), dpi=100)
    fixed_margins(fig)
    return fig, fig.add_subplot(1, 1, 1)


def figure_png(fig, tight: bool = True) -> bytes:
    """PNG bytes of a matplotlib figure.

    ``tight``: crop to the drawn artists (``bbox_inches="tight"``, which draws the
    figure twice); otherwise the figure as laid out (:func:`fixed_margins`), written
    by :func:`png_of_pixels`.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    _plain_log_labels(fig)
    canvas = FigureCanvasAgg(fig)
    if not tight:
        canvas.draw()
        return png_of_pixels(np.asarray(canvas.buffer_rgba()), fig.dpi)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight",
                pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})
    return buf.getvalue()


def png_of_pixels(rgba, dpi: float = 100.0) -> bytes:
    """PNG bytes of an RGBA image (``(height, width, 4)`` bytes), without its alpha channel
    where every pixel is opaque (a quarter less to compress; the same pixels).

    Examples
    --------
    >>> import io
    >>> from PIL import Image
    >>> rgba = np.full((2, 3, 4), 255, dtype=np.uint8)
    >>> rgba[0, 0, :3] = (10, 20, 30)
    >>> back = Image.open(io.BytesIO(png_of_pixels(rgba)))
    >>> back.mode, np.array_equal(np.asarray(back.convert("RGBA")), rgba)
    ('RGB', True)
    >>> rgba[1, 2, 3] = 0
    >>> Image.open(io.BytesIO(png_of_pixels(rgba))).mode
    'RGBA'
    """
    import matplotlib
    from PIL import Image, PngImagePlugin

    rgba = np.asarray(rgba)
    opaque = bool((rgba[..., 3] == 255).all())
    image = Image.fromarray(np.ascontiguousarray(rgba[..., :3]) if opaque else rgba,
                            "RGB" if opaque else "RGBA")
    info = PngImagePlugin.PngInfo()   # what matplotlib's own PNG writer records
    info.add_text("Software", f"Matplotlib version{matplotlib.__version__}, "
                              f"https://matplotlib.org/")
    buf = io.BytesIO()
    image.save(buf, format="png", pnginfo=info, dpi=(dpi, dpi),
               compress_level=PNG_COMPRESS_LEVEL)
    return buf.getvalue()


def nb_marker(nb_rev) -> tuple[float, tuple[float, float]] | None:
    """``(freq_hz, (low_hz, high_hz))`` of an N_b/rev summary (None: none), as the
    figures take it."""
    if nb_rev is None:
        return None
    return float(nb_rev.freq_hz), (float(nb_rev.band_hz[0]), float(nb_rev.band_hz[1]))


def _nb_marker(ax, nb):
    if nb is not None:
        freq_hz, band_hz = nb
        ax.axvline(freq_hz, color="k", ls="--", lw=1.0, label=f"N_b/rev {freq_hz:.2f} Hz")
        ax.axvspan(*band_hz, color="k", alpha=0.07)


def gvi_figure(freq_hz, gvi, conventional, units: str = "", nb=None) -> bytes:
    """GVI versus frequency with the conventional index (cC = 1) and N_b/rev
    (``nb``: :func:`nb_marker`)."""
    fig, ax = figure()
    ax.semilogy(freq_hz, gvi, color="k", lw=2.0, label="GVI")
    ax.semilogy(freq_hz, conventional, color=_COLORS["cvi"], lw=1.2, ls="-.",
                label="conventional index (cC = 1)")
    _nb_marker(ax, nb)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"index [{units or '-'}]")
    ax.set_title("Generalized Vibration Index", y=TITLE_Y)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return figure_png(fig, tight=False)


def breakdown_figure(freq_hz, weights, subindices, gvi, units: str = "", nb=None) -> bytes:
    """Stacked weighted contributions ``c_i index_i`` (``weights`` c_C, c_H, c_V, c_F and
    the four ``subindices``) whose sum is the GVI."""
    fig, ax = figure()
    parts = [weights[i] * subindices[i] for i in range(4)]
    names = ("cvi", "hvi", "vvi", "fvi")
    ax.stackplot(freq_hz, *parts, labels=[f"{_LABELS[n]} x {weights[i]:g}" for i, n in
                                          enumerate(names)],
                 colors=[_COLORS[n] for n in names], alpha=0.8)
    ax.plot(freq_hz, gvi, color="k", lw=1.0, label="GVI")
    _nb_marker(ax, nb)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"weighted contribution [{units or '-'}]")
    ax.set_title("GVI breakdown by sub-index", y=TITLE_Y)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    return figure_png(fig, tight=False)


def envelope_figure(freq_hz, gvi_min, gvi_max, bounded, max_by, gvi, units: str = "",
                    nb=None) -> bytes:
    """Robust envelope over all weight sets (``bounded``: the bounded-weight envelope's
    ``(lower, upper)``, or None), coloured by the sub-index setting the max (``max_by``:
    its name per frequency)."""
    fig, ax = figure()
    ax.fill_between(freq_hz, gvi_min, gvi_max, color="0.85",
                    label="robust envelope (all weights)")
    if bounded is not None:
        ax.fill_between(freq_hz, bounded[0], bounded[1],
                        color="0.6", alpha=0.6, label="bounded-weight envelope")
    by = np.asarray(max_by)
    for name in ("cvi", "hvi", "vvi", "fvi"):
        mask = by == name
        if mask.any():
            ax.scatter(freq_hz[mask], gvi_max[mask], s=6, color=_COLORS[name],
                       label=f"max set by {_LABELS[name]}")
    ax.plot(freq_hz, gvi, color="k", lw=1.0, label="GVI")
    ax.set_yscale("log")
    _nb_marker(ax, nb)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"index [{units or '-'}]")
    ax.set_title("Robust GVI envelope and dominant sub-index", y=TITLE_Y)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=7)
    return figure_png(fig, tight=False)


def response_figure(freq_hz, responses: dict, input_name: str, unit: str, nb=None) -> bytes:
    """Bode plot of each output per unit input: magnitude and phase (deg, unwrapped).

    ``responses`` maps output names to complex responses (magnitudes alone, real
    and non-negative, give the magnitude panel only); ``nb``: :func:`nb_marker`.
    """
    from matplotlib.figure import Figure

    values = {n: np.asarray(v) for n, v in responses.items()}
    phase = any(np.iscomplexobj(v) for v in values.values())
    fig = fixed_margins(Figure(figsize=(8.0, 6.4 if phase else 4.2), dpi=100), hspace=0.15)
    axes = fig.subplots(2, 1, sharex=True) if phase else [fig.add_subplot(1, 1, 1)]
    ax = axes[0]
    for name, h in values.items():
        ax.semilogy(freq_hz, np.abs(h), lw=1.0, label=name)
    _nb_marker(ax, nb)
    ax.set_ylabel(f"|response| [{unit or '-'}]")
    ax.set_title(f"Responses per unit {input_name}", y=TITLE_Y)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=7, ncol=2)
    if phase:
        ax = axes[1]
        for name, h in values.items():
            ax.plot(freq_hz, np.degrees(np.unwrap(np.angle(h))), lw=1.0, label=name)
        _nb_marker(ax, nb)
        ax.set_ylabel("phase (deg)")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("frequency (Hz)")
    return figure_png(fig, tight=False)


def modes_damping_figure(values, poles, parameter: str, unit: str) -> bytes:
    """Damping ratio of every oscillatory pole (``poles[i]``: rad/s) versus the parameter's
    ``values`` (in ``unit``; empty: SI)."""
    fig, ax = figure(8.0, 4.0)
    for v, p in zip(values, poles, strict=True):
        osc = p[(p.imag > 1e-9)]
        ax.scatter(np.full(osc.size, v), -osc.real / np.abs(osc), s=5, color="#1f77b4")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel(f"{parameter} [{unit or 'SI'}]")
    ax.set_ylabel("damping ratio of each mode")
    ax.set_ylim(-0.2, 0.5)
    ax.set_title(f"Modal damping versus {parameter} (negative: unstable)", y=TITLE_Y)
    ax.grid(True, alpha=0.3)
    return figure_png(fig)


def critical_gear_ratio_figure(loop: str, pilots, values, gear_ratios) -> bytes:
    """Bar chart of the critical gear ratio of each pilot (infinite: drawn as 0), the
    loop's table gear ratios dotted.

    >>> critical_gear_ratio_figure("bounce", ["a", "b"], [2.0, float("inf")],
    ...                            [1.0])[:4] == b"\\x89PNG"
    True
    """
    fig, ax = figure(7.0, 3.2)
    fixed_margins(fig, left=text_width_in(pilots) + 0.25)
    ax.barh(list(pilots), [v if np.isfinite(v) else 0.0 for v in values], color="#1f77b4")
    for g in gear_ratios:
        ax.axvline(g, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("critical gear ratio G_crit")
    ax.set_title(f"{loop}: critical gear ratio per pilot", y=TITLE_Y)
    ax.grid(True, axis="x", alpha=0.3)
    return figure_png(fig, tight=False)


def convergence_figure(study, labels=None) -> bytes:
    """PNG: error versus number of kept modes, with and without residual vectors.

    Parameters
    ----------
    study : masst.parts.residual.ConvergenceStudy
    labels : sequence of str, optional
        One per frequency of the study (default: ``"static"`` or ``"<f> Hz"``).
    """
    fig, ax = figure(7.5, 4.2)
    labels = labels or [("static" if f == 0 else f"{f:g} Hz") for f in study.f_hz]
    for j, lab in enumerate(labels):
        # errors of 0 (all modes kept) are drawn at the floor of double precision
        line, = ax.semilogy(study.n_modes, np.maximum(study.error[:, j], 1e-17), "o-",
                            label=f"{lab}, modes only")
        ax.semilogy(study.n_modes, np.maximum(study.error_residual[:, j], 1e-17), "s--",
                    color=line.get_color(), label=f"{lab}, with residual vectors")
    ax.set_xlabel("number of kept modes (rigid included)")
    ax.set_ylabel("relative error versus all modes")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return figure_png(fig)
