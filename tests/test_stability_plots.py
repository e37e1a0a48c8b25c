"""Tests of masst.stability.plots (figures built, nothing shown)."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from masst import System
from masst.core.interconnect import append
from masst.errors import ValidationError
from masst.stability import (
    eigenloci,
    gain_study,
    generalized_nyquist,
    root_locus,
    stability_limits,
)
from masst.stability.plots import (
    nyquist_curve,
    plot_eigenloci,
    plot_gain_study,
    plot_nyquist,
    plot_root_locus,
    plot_stability_limits,
)


@pytest.fixture
def loop3():
    return System.from_zpk([], [-1.0] * 3, 4.0, inputs=["e"], outputs=["y"], name="loop3")


def test_nyquist_curve_and_plot(loop3, tmp_path):
    f, v = nyquist_curve(loop3)
    # reference: the closed form 4 / (j w + 1)^3
    np.testing.assert_allclose(v, 4 / (2j * np.pi * f + 1) ** 3, rtol=1e-12)
    fig = plot_nyquist({"k=1": loop3, "k=2": loop3.replace(D=[[0.0]], C=2 * loop3.C)})
    assert isinstance(fig, Figure)
    assert len(fig.axes[0].lines) == 2 * 2 + 1 + 2     # curves, mirrors, -1, axes
    fig.savefig(tmp_path / "nyq.png")
    assert (tmp_path / "nyq.png").stat().st_size > 0


def test_root_locus_and_gain_study_plots(loop3):
    rl = root_locus(loop3, 4.0, include_gains=[2.0])
    fig = plot_root_locus(rl, mark_gains=[2.0], freq_limit_hz=1.0)
    labels = [ln.get_label() for ln in fig.axes[0].lines]
    assert "k = 2" in labels and any(lab.endswith("poles") for lab in labels)
    fig2 = plot_gain_study(gain_study(loop3, [0.5, 1.0, 2.0, 3.0]))
    assert len(fig2.axes) == 2
    ys = fig2.axes[0].lines[0].get_ydata()
    np.testing.assert_allclose(ys, 20 * np.log10(2.0 / np.array([0.5, 1.0, 2.0, 3.0])),
                               rtol=1e-10, atol=1e-12)


def test_eigenloci_and_limits_plots():
    a = System([[-1.0]], [[1.0]], [[2.0]], [[0.0]], inputs=["u"], outputs=["y"], name="a")
    b = System.from_zpk([], [-1.0] * 3, 4.0, inputs=["u"], outputs=["y"], name="b")
    H = append(a, b)
    fig = plot_eigenloci(generalized_nyquist(H))
    assert len(fig.axes[0].lines) == 2 * 2 + 1
    fig = plot_eigenloci(eigenloci(H, np.geomspace(0.01, 10, 50)), limits=None)
    assert isinstance(fig, Figure)
    f = np.geomspace(0.1, 10.0, 80)
    lims = stability_limits(H, {"one": ("a.u", "a.y"), "two": ("b.u", "b.y")}, f)
    pilot = System.gain(0.3, inputs=["a"], outputs=["c"])
    fig = plot_stability_limits(lims, {"static": pilot, "array": np.full(f.size, 0.1 + 0j)},
                                convention="feedthrough")
    assert len(fig.axes) == 4
    assert fig.axes[0].get_title() == "one"


def test_plot_errors():
    with pytest.raises(ValidationError, match="expected a RootLocus"):
        plot_root_locus("x")
    with pytest.raises(ValidationError, match="expected a GainStudy"):
        plot_gain_study("x")
    with pytest.raises(ValidationError, match="expected Eigenloci"):
        plot_eigenloci("x")
    with pytest.raises(ValidationError, match="one or more StabilityLimit"):
        plot_stability_limits([])
    G = System.gain(2.0, inputs=["c"], outputs=["a"])
    lims = stability_limits(G, {"ch": ("c", "a")}, [1.0, 2.0])
    with pytest.raises(ValidationError, match="convention"):
        plot_stability_limits(lims, convention="other")
