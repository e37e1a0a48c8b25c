"""One analysis pipeline: the report page, its CSV and HDF5 files, the CLI tables and the
batch case files all show the results of one run of the analysis registry; the batch
summary's best and worst reports reuse the results their cases computed."""

import csv
import html.parser
from pathlib import Path

import h5py
import numpy as np
import pytest

import masst
from masst.analyses import ANALYSES, run_analyses
from masst.analyses.modes import lines as mode_lines
from masst.batch import case_store
from masst.batch.runner import run_study
from masst.batch.study import load_study
from masst.loader.assembly_file import load_assembly
from masst.report.html import write_report

DATA = Path(__file__).parent / "data" / "batch"
RTOL = 1e-12

STUDY = """masst_study: 1
name: pipeline
assembly: {assembly}
design: list
rank_by: gvi
axes:
  k: {{parameter: cushion_k, unit: kN/m}}
cases:
  - {{k: 30}}
  - {{k: 45}}
  - {{k: 60}}
"""


class Tables(html.parser.HTMLParser):
    """The cell texts of every ``<table>`` of a page."""

    def __init__(self):
        super().__init__()
        self.tables, self._row, self._cell = [], None, None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th"):
            self._cell = ""

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self._row.append(self._cell)
            self._cell = None
        elif tag == "tr":
            self.tables[-1].append(self._row)

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


def read_csv(path):
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].startswith("#")]
    return {name: [r[i] for r in rows[1:]] for i, name in enumerate(rows[0])}


@pytest.fixture(scope="module")
def small():
    return load_assembly(DATA / "small.yaml")


@pytest.fixture(scope="module")
def report(small, tmp_path_factory):
    results = run_analyses(small)
    out = tmp_path_factory.mktemp("pipeline") / "report"
    write_report(results, out)
    return results, out


def test_the_registry_runs_every_configured_analysis(report):
    results, _ = report
    assert list(results.results) == ["gvi", "modes", "stability"]
    assert [a.name for a in ANALYSES] == ["gvi", "responses", "modes", "modes_sweep", "stability"]


def test_csv_files_hold_the_registry_results(report):
    results, out = report
    run = results["gvi"]
    gvi = read_csv(out / "gvi.csv")
    np.testing.assert_allclose(np.array(gvi["freq_hz"], float), run.gvi.freq_hz, rtol=RTOL)
    for name in ("cvi", "hvi", "vvi", "fvi", "gvi"):
        np.testing.assert_allclose(np.array(gvi[name], float), run.gvi.get(name), rtol=RTOL)
    nb = read_csv(out / "nbrev.csv")
    assert nb  # one row per index at N_b/rev
    resp = read_csv(out / "responses.csv")
    for name in run.shown:
        unit = run.response.output_units[run.response.outputs.index(name)]
        np.testing.assert_allclose(np.array(resp[f"{name}_abs [{unit}/N]"], float),
                                   np.abs(run.response.get(name, "hub_fz")), rtol=RTOL)
    modes = read_csv(out / "modes.csv")
    np.testing.assert_allclose(np.array(modes["freq_hz"], float),
                               [m.freq_hz for m in results["modes"]], rtol=RTOL)
    assert modes["dominant_component"] == [m.dominant for m in results["modes"]]
    stab = read_csv(out / "stability.csv")
    recs = masst.analyses.stability.records(results["stability"])
    assert len(stab["loop"]) == len(recs) > 0
    for key in ("gain_margin_db", "phase_margin_deg"):
        np.testing.assert_allclose(np.array(stab[key], float), [r[key] for r in recs], rtol=RTOL)


def test_report_h5_holds_the_registry_results(report):
    results, out = report
    run = results["gvi"]
    with h5py.File(out / "report.h5", "r") as f:
        for name in run.gvi.quantity_names():
            np.testing.assert_allclose(f[f"indices/{name}"][()], run.gvi.get(name), rtol=RTOL)
        np.testing.assert_allclose(f["nbrev/value"][()], run.nb_rev.value, rtol=RTOL)
        np.testing.assert_allclose(f["modes/damping_ratio"][()],
                                   [m.damping_ratio for m in results["modes"]], rtol=RTOL)
        st = results["stability"][0].study
        np.testing.assert_allclose(f["stability/bounce/gain_margin_db"][()],
                                   [r.margins.gain_margin_db for r in st.rows], rtol=RTOL)


def test_html_tables_show_the_registry_results(report):
    results, out = report
    run = results["gvi"]
    page = Tables()
    page.feed((out / "index.html").read_text(encoding="utf-8"))
    nb = run.nb_rev
    nb_table = next(t for t in page.tables if t[0][:2] == ["index", "at Nb/rev"])
    assert nb_table[1:] == [[n, f"{nb.value[i]:.4e}", f"{nb.band_min[i]:.4e}",
                             f"{nb.band_max[i]:.4e}", f"{nb.band_mean[i]:.4e}"]
                            for i, n in enumerate(nb.names)]
    peaks = run.gvi.peaks()
    peak_table = next(t for t in page.tables if t[0] == ["index", "peak", "at Hz"])
    assert peak_table[1:] == [[n, f"{peaks.value[i]:.4e}", f"{peaks.freq_hz[i]:.2f}"]
                              for i, n in enumerate(peaks.names)]
    mode_table = next(t for t in page.tables if t[0][:2] == ["#", "frequency (Hz)"])
    assert [r[1] for r in mode_table[1:]] == [f"{m.freq_hz:.3f}" for m in results["modes"]]
    # the terminal table of the same results
    assert len(mode_lines(results["modes"], results.assembly)) == len(mode_table)


def test_batch_case_files_hold_the_registry_results(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(STUDY.format(assembly=DATA / "small.yaml"))
    study = load_study(f)
    run_study(study, tmp_path / "out", workers=1, report=False)
    for case in study.cases:
        results = run_analyses(study.case_assembly(case), dict(case.parameters))
        run = results["gvi"]
        path = tmp_path / "out" / "cases" / f"{case.id}.h5"
        curves = case_store.read_indices(path)
        for name in run.gvi.quantity_names():
            np.testing.assert_allclose(curves[name], run.gvi.get(name), rtol=RTOL)
        np.testing.assert_allclose(case_store.read_nbrev(path)["value"], run.nb_rev.value,
                                   rtol=RTOL)
        rec = case_store.read_case(path)
        st = results["stability"][0].study
        np.testing.assert_allclose([r.gain_margin_db for r in rec.stability],
                                   [r.margins.gain_margin_db for r in st.rows], rtol=RTOL)


def test_best_and_worst_reports_reuse_the_computed_results(tmp_path, monkeypatch):
    import masst.assembly.model
    import masst.assembly.prepared
    import masst.sweep

    counts = {"build": 0, "sweep": 0}
    build = masst.assembly.model.Assembly.build
    prepared_build = masst.assembly.prepared.PreparedAssembly.build
    sweep, batch = masst.sweep.frequency_response, masst.sweep.frequency_response_batch

    def counted(name, func):
        def wrapper(*args, **kwargs):
            counts[name] += 1
            return func(*args, **kwargs)
        return wrapper

    monkeypatch.setattr(masst.assembly.model.Assembly, "build", counted("build", build))
    monkeypatch.setattr(masst.assembly.prepared.PreparedAssembly, "build",
                        counted("build", prepared_build))
    monkeypatch.setattr(masst.sweep, "frequency_response", counted("sweep", sweep))
    monkeypatch.setattr(masst.sweep, "frequency_response_batch", counted("sweep", batch))
    f = tmp_path / "s.yaml"
    f.write_text(STUDY.format(assembly=DATA / "small.yaml"))
    study = load_study(f)
    res = run_study(study, tmp_path / "without", workers=1, report=False)
    without = dict(counts)
    assert len(res.computed) == 3 and without["build"] >= 3 and without["sweep"] >= 1
    counts.update(build=0, sweep=0)
    res = run_study(study, tmp_path / "with", workers=1, report=True)
    assert len(res.computed) == 3
    assert (tmp_path / "with" / "best" / "index.html").exists()
    assert (tmp_path / "with" / "worst" / "index.html").exists()
    assert counts == without  # the two full reports built and swept nothing more


def test_html_shows_each_loops_nyquist_plot_and_root_locus(report):
    results, out = report
    text = (out / "index.html").read_text(encoding="utf-8")
    assert results["stability"]
    for r in results["stability"]:
        assert f"Nyquist plot of the loop {r.name}" in text
        assert f"Root locus of the loop {r.name} over the gear ratio" in text


def test_an_undefined_phase_margin_is_explained():
    import dataclasses

    from masst import System
    from masst.analyses.stability import LoopAssessment, stability_table
    from masst.stability import population_study

    plant = System.from_zpk([], [-1.0, -1.0], 10.0, inputs=["theta_0"], outputs=["az"],
                            input_units="rad", output_units="m/s^2", name="toy")
    pilot = System.from_zpk([], [-1.0], -0.1, inputs=["a"], outputs=["d"], input_units="m/s^2",
                            output_units="rad", name="lag")
    # |L| = G 10 k / |j w + 1|^3 <= 1 at G = 0.5, k = 0.1: no gain crossover, PM +inf;
    # at G = 5 there is one
    quiet = population_study(plant, {"lag": pilot}, [0.5], library=False)
    loud = population_study(plant, {"lag": pilot}, [5.0], library=False)
    base = LoopAssessment("toy", "theta_0", "az", quiet)
    note = "PM +inf: |L| stays below 1 at every frequency (no gain crossover)"
    assert any(note in line for line in stability_table([base]))
    assert not any(note in line for line in
                   stability_table([dataclasses.replace(base, study=loud)]))
