"""``masst simulate`` and ``masst measure``: files, numbers, the output-folder rule."""

from __future__ import annotations

import csv
import json

import error_bounds as eb
import numpy as np
import pytest

import masst
from masst.cli import main
from masst.identify import TimeSeries, save_timeseries
from masst.indices import weighted_rms
from masst.timedomain import load_simulation


def _rows(path):
    with open(path) as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def test_simulate_minimal_with_a_measured_series(tmp_path):
    fs = 1024.0
    t = np.arange(2048) / fs
    force = 500.0 * np.sin(2 * np.pi * 3.0 * t)
    save_timeseries(TimeSeries(fs, ["force"], force[:, None], ["N"]), tmp_path / "f.csv")
    out = tmp_path / "sim"
    rc = main(["-q", "simulate", str(masst.assemblies_dir() / "minimal.yaml"),
               "--input", f"force={tmp_path / 'f.csv'}", "--channel", "mass_az=z:seat",
               "-o", str(out)])
    assert rc == 0
    names = {p.name for p in out.iterdir()}
    assert {"index.html", "measures.csv", "totals.csv", "weighted.csv", "time_histories.csv",
            "time_histories.h5", "masst-manifest.json"} <= names
    resp = load_simulation(out / "time_histories.h5")
    model = masst.load_assembly(masst.assemblies_dir() / "minimal.yaml").build()
    ref = masst.simulate(model, t, {"force": force})
    # the CSV holds 17 significant digits (every double round-trips) and the command runs the
    # same simulation and measure: bit-equal
    np.testing.assert_array_equal(resp.get("mass_az"), ref.get("mass_az"))
    row = _rows(out / "measures.csv")[0]
    assert row["weighting"] == "Wk" and row["route"] == "time"
    assert float(row["a_w_m_s2"]) == weighted_rms(ref.get("mass_az"), fs, "Wk", route="time")
    assert "caution zone" in (out / "index.html").read_text()


def test_simulate_reference_hub_loads(tmp_path):
    out = tmp_path / "ref"
    rc = main(["-q", "simulate", "reference", "--hub-loads", "--duration", "1", "--fs", "1024",
               "-o", str(out)])
    assert rc == 0
    totals = {r["quantity"]: float(r["value"]) for r in _rows(out / "totals.csv")}
    assert "GVI from the time histories (amplitude)" in totals
    assert "GVI in the frequency domain (hub-load spectrum)" in totals
    assert json.loads((out / "masst-manifest.json").read_text())["kind"] == "simulate"


def test_measure_and_the_folder_rule(tmp_path):
    fs = 2048.0
    t = np.arange(4096) / fs
    rng = np.random.default_rng(0)
    data = np.column_stack([0.1 * rng.standard_normal(t.size) / 9.80665,      # in g
                            0.5 * np.sin(2 * np.pi * 6 * t) / 9.80665, 0.0 * t,
                            0.2 * rng.standard_normal(t.size)])
    save_timeseries(TimeSeries(fs, ["ax", "ay", "az", "hz"], data, ["g", "g", "g", "m/s^2"]),
              tmp_path / "d.csv", units="si")
    out = tmp_path / "m"
    args = ["-q", "measure", str(tmp_path / "d.csv"), "--channel", "ax=x:seat",
            "--channel", "ay=y:seat", "--channel", "az=z:seat", "--channel", "hz=z:hand",
            "--exposure-h", "2", "-o", str(out)]
    assert main(args) == 0
    rows = {r["channel"]: r for r in _rows(out / "measures.csv")}
    assert rows["hz"]["weighting"] == "Wh" and rows["hz"]["route"] == "fft"   # 2048 < 8 x 1259
    aw = [float(rows[c]["a_w_m_s2"]) for c in ("ax", "ay", "az")]
    totals = {r["quantity"]: float(r["value"]) for r in _rows(out / "totals.csv")}
    health = totals["a_v seat (health, k = 1.4, 1.4, 1)"]
    # the printed a_w round-trip (17 digits); the vector sum is a root of three squares of
    # scaled values on each side (gamma_8 each, in whatever order)
    want = np.sqrt((1.4 * aw[0]) ** 2 + (1.4 * aw[1]) ** 2 + aw[2] ** 2)
    eb.assert_within(health, want, 2 * eb.gamma(8) * want, "vector sum")
    # A(8) = k a_w sqrt(T / 8 h), sqrt(2 / 8) = 0.5 exactly: two or three products per side
    a8 = 1.4 * max(aw[:2]) * 0.5
    eb.assert_within(totals["seat A(8), largest k a_w (health)"], a8, 2 * eb.gamma(4) * a8, "A(8)")
    assert main(args) == 0                               # a previous MASST output: replaced
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "keep.txt").write_text("mine")
    args[-1] = str(foreign)
    assert main(args) == 1                               # refused, untouched
    assert [p.name for p in foreign.iterdir()] == ["keep.txt"]
    assert main(args + ["--force"]) == 0
    assert (foreign / "keep.txt").read_text() == "mine"


@pytest.mark.parametrize("extra, message", [
    (["--channel", "ax=q:seat"], "axis must be x, y or z"),
    (["--channel", "ax=x:knee"], "unknown site"),
    (["--channel", "ax"], "NAME=AXIS:SITE"),
    (["--channel", "nope=x:seat"], "nope"),
    (["--channel", "ax=x:seat", "--exposure-h", "0"], "exposure-h"),
])
def test_measure_errors(tmp_path, capsys, extra, message):
    save_timeseries(TimeSeries(256.0, ["ax"], np.zeros((64, 1)), ["m/s^2"]), tmp_path / "d.csv")
    assert main(["measure", str(tmp_path / "d.csv"), *extra, "-o", str(tmp_path / "o")]) == 1
    assert message in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
