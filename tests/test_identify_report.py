"""Tests of masst.identify.report: report folder, plots, CSV, atomicity."""

import csv

import numpy as np
import pytest
from error_bounds import assert_within, transfer_bound

import masst.identify.report as report_mod
from masst.errors import ValidationError
from masst.identify import Seed001, fit, frf, load_block, plot_fit, synthetic_run, write_report


@pytest.fixture(scope="module")
def result():
    m = Seed001()
    p = m.from_published(-11.44, 0.54, 0.47, 2.32)  # PP-02 run 1 (seed 001 Table 3)
    blk = m.to_system(p, inputs=["seat_az"], outputs=["collective"], input_units=["m/s^2"],
                      output_units=["rad"])
    runs = [synthetic_run(blk, seed=k, duration_s=30.0, output_noise_rms=1e-3, run=f"run{k}")
            for k in range(2)]
    return fit(frf(runs, "seat_az", "collective", band_hz=(0.3, 10.0)), m, band_hz=(0.5, 7.5),
               name="pp02")


def test_html_report_files_agree_with_the_result(tmp_path, result):
    out = write_report(result, tmp_path / "rep", dpi=40)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["correlation.csv", "frf.csv", "index.html", "masst-manifest.json",
                     "parameters.csv", "pp02.yaml"]
    page = (out / "index.html").read_text()
    assert "data:image/png;base64," in page and "deg/g" in page and "seed001" in page
    with open(out / "parameters.csv") as fh:
        rows = list(csv.DictReader(fh))
    # the table is the FitResult's, in SI and in the published units
    for row, ref in zip(rows, result.table(), strict=True):
        assert row["name"] == ref["name"]
        assert float(row["value"]) == ref["value"] and float(row["std"]) == ref["std"]
        assert float(row["published_value"]) == ref["published_value"]
    with open(out / "frf.csv") as fh:
        frows = list(csv.DictReader(fh))
    f = np.array([float(r["freq_hz"]) for r in frows])
    # CSV floats are written with repr: an exact round trip
    np.testing.assert_array_equal(f, result.frf.freq_hz)
    H = np.array([float(r["H_re"]) + 1j * float(r["H_im"]) for r in frows])
    np.testing.assert_array_equal(H, result.frf.H[0])
    w = np.array([float(r["weight"]) for r in frows])
    assert np.all(w[(f < 0.5) | (f > 7.5)] == 0) and np.all(w[(f >= 0.5) & (f <= 7.5)] > 0)
    blk = load_block(out / "pp02.yaml")
    s = 2j * np.pi * 2.0
    ref = result.system   # rebuilt from its zpk: both realizations' solve bounds
    bound = (transfer_bound(blk.A, blk.B, blk.C, s, blk.D)
             + transfer_bound(ref.A, ref.B, ref.C, s, ref.D))
    assert_within(blk.evaluate(s)[0, 0], ref.evaluate(s)[0, 0], bound, "saved block")


def test_png_report_and_replacing_a_previous_report(tmp_path, result):
    out = write_report(result, tmp_path / "rep", fmt="png", block=False, dpi=40)
    assert (out / "fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / "pp02.yaml").exists()
    write_report(result, out, dpi=40)  # a report folder may be replaced
    assert (out / "index.html").exists() and not (out / "fit.png").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]  # no temporary left


def test_report_refuses_foreign_folders_and_leaves_nothing_on_failure(tmp_path, result,
                                                                      monkeypatch):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    with pytest.raises(ValidationError, match="not empty and holds no MASST output"):
        write_report(result, foreign)
    assert (foreign / "notes.txt").read_text() == "keep me"
    write_report(result, foreign, dpi=40, force=True)  # the report's files only
    assert (foreign / "notes.txt").read_text() == "keep me" and (foreign / "index.html").exists()
    write_report(result, foreign, fmt="png", dpi=40)  # now a previous report: no force needed
    assert (foreign / "notes.txt").read_text() == "keep me"
    assert (foreign / "fit.png").exists() and not (foreign / "index.html").exists()
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValidationError, match="is an existing file, not a folder"):
        write_report(result, tmp_path / "file")
    with pytest.raises(ValidationError, match="fmt must be 'html' or 'png'"):
        write_report(result, tmp_path / "r", fmt="pdf")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        write_report(result, tmp_path / "no" / "r")

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(report_mod, "save_block", boom)
    with pytest.raises(OSError, match="disk full"):
        write_report(result, tmp_path / "new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "mine"]


def test_plot_has_magnitude_phase_and_coherence(result):
    fig = plot_fit(result)
    axes = fig.get_axes()
    assert [a.get_ylabel() for a in axes] == ["|H| [rad/(m/s^2)]", "phase [deg]", "gamma^2"]
    # two runs drawn, the fitted and the unfitted points, and the fit line
    labels = [ln.get_label() for ln in axes[0].get_lines()]
    assert labels == ["run0", "run1", "not fitted", "H1 estimate", "fit (seed001)"]
