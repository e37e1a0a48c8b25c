"""The reference helicopter (the main job): assembly, plausibility, CLI report."""

import csv
import os
import subprocess
import sys

import numpy as np
import pytest
from error_bounds import EPS

import masst
from masst.analyses import modes_table, run_analyses, run_gvi
from masst.report.html import atomic_folder, write_report

REF = masst.assemblies_dir() / "reference_helicopter.yaml"


@pytest.fixture(scope="module")
def asm():
    return masst.load_assembly(REF)


@pytest.fixture(scope="module")
def model(asm):
    return asm.build()


@pytest.fixture(scope="module")
def gvi_run(asm):
    return run_gvi(asm)


def test_signals(model):
    assert model.inputs == ("hub_fz", "hub_fx", "hub_fy", "hub_mx", "hub_my", "hub_mz",
                            "theta_0_cmd", "theta_1c_cmd", "theta_1s_cmd")
    for name in ("seat_az", "hand_col_ax", "hand_col_ay", "hand_col_az", "hand_cyc_az",
                 "eye_az", "foot_ax", "foot_ay", "foot_az"):
        assert name in model.outputs
    assert all(u == "m/s^2" for u, o in zip(model.output_units, model.outputs, strict=True)
               if not o.endswith("_rot"))
    for floor in ("seat", "pedal", "col", "cyc"):
        assert all(f"floor_{floor}_a{c}" in model.outputs for c in "xyz")


def test_rigid_body_mass(model):
    # Newton: far above the rigid-body modes but below the elastic ones the vertical
    # hub accelerance tends to 1/M_total; at 0.5-1 Hz the suspension-free helicopter
    # (airframe 4679 kg, blades 5 x 40 kg, pilot and seat 84 kg) behaves as a rigid body.
    h = model.select(outputs=["hub_az"], inputs=["hub_fz"])
    mass = 1.0 / abs(h.evaluate(2j * np.pi * 1.0)[0, 0])
    assert 4800.0 < mass < 5300.0


def test_modes_are_plausible(model):
    rows = modes_table(model, f_max_hz=36.0)
    elastic = [r for r in rows if r.dominant == "airframe" and r.freq_hz > 4.0
               and r.damping_ratio < 0.05]
    # expected: first vertical/lateral bending 5-12 Hz, further modes up to 30 Hz,
    # 1.5 % structural damping (a little more where the rotor adds aerodynamic damping)
    assert 5.0 < elastic[0].freq_hz < 12.0
    assert all(0.01 < r.damping_ratio < 0.05 for r in elastic)
    # principal seated-body resonance near 5 Hz (ISO 5982 range 4-6 Hz)
    # with the legs no longer locking the cushion, the pilot's body rides the seat
    # suspension: that resonance (seat mass + body on 22.6 kN/m) lies in 2.5-3.5 Hz, the
    # band of the pilot's biodynamic feedthrough
    body = [r for r in rows if r.dominant == "body" and r.oscillatory]
    assert any(2.5 < r.freq_hz < 3.5 for r in body)
    # every mode of the assembled model is stable (rigid-body modes at zero apart)
    assert all(p.real < 1e-6 for p in model.poles())


def test_modes_in_bands_are_the_rows_of_the_whole_table(model):
    # invariant: the band filter keeps the whole table's rows in the bands (the operating
    # band asks only for those), their poles from the balanced Schur form and their vectors
    # by inverse iteration instead of the whole eigenproblem. Both eigenpairs are backward
    # stable, each exact for a matrix within E = n eps ||A||_1 of A (both balance A first;
    # the inverse iteration's residual checks it a posteriori); to first order in E
    # (Wilkinson):
    #   |dp| <= 2 kappa_k E,           kappa_k = 1 / |w_k^H v_k| (unit vectors),
    #   |dv|, |dw| <= 2 E sum_j kappa_j / |p_k - p_j|   (j != k),
    #   |d share| <= 2 kappa_k (|dv| + |dw|)   (the participation's sum is >= 1 / kappa_k).
    import scipy.linalg

    whole = modes_table(model, f_max_hz=60.0)
    bands = [(2.0, 3.5), (26.0, 29.0), (53.0, 57.0)]
    inside = [r for r in whole if any(lo <= r.freq_hz <= hi for lo, hi in bands)]
    assert len(inside) >= 3
    got = modes_table(model, f_max_hz=60.0, bands=bands)
    assert len(got) == len(inside)
    from masst.analyses.modes import _rows

    # the rows came by inverse iteration (no repeated pole in these bands)
    from masst.sweep.plan import schur_poles

    assert _rows(model, schur_poles(model.A), None, None, 60.0, bands) == got
    lam, W, V = scipy.linalg.eig(model.A, left=True, right=True)
    kappa = 1.0 / np.abs(np.einsum("ij,ij->j", W.conj(), V))
    E = model.n_states * EPS * np.abs(model.A).sum(axis=0).max()
    for want, row in zip(inside, got, strict=True):
        k = int(np.argmin(np.abs(lam - want.pole)))
        others = np.arange(lam.size) != k
        dv = 2 * E * np.sum(kappa[others] / np.abs(lam[k] - lam[others]))
        assert abs(row.pole - want.pole) <= 2 * kappa[k] * E
        assert abs(row.share - want.share) <= 2 * kappa[k] * 2 * dv
        assert (row.dominant, row.multiplicity, row.oscillatory, row.motion) == \
            (want.dominant, want.multiplicity, want.oscillatory, want.motion)
        assert row.freq_hz == pytest.approx(want.freq_hz, rel=2 * kappa[k] * E / abs(want.pole))
    assert modes_table(model, f_max_hz=60.0, bands=[]) == []


def test_band_modes_after_a_sweep_are_those_without_it(model):
    # the sweep's Schur form leaves the poles behind (schur_poles); the same computation,
    # so the band's rows do not depend on whether the model was swept first
    from masst.sweep import plan

    bands = [(26.0, 29.0), (53.0, 57.0)]
    A = model.A
    with plan._POLES_LOCK:
        plan._POLES.pop(id(A), None)
    fresh = modes_table(model, f_max_hz=60.0, bands=bands)
    with plan._POLES_LOCK:
        plan._POLES.pop(id(A), None)
    fr = masst.frequency_response(model, np.linspace(1.0, 40.0, 603), inputs=["hub_fz"])
    assert fr.method.startswith(("eig", "schur"))
    assert id(A) in plan._POLES
    assert modes_table(model, f_max_hz=60.0, bands=bands) == fresh


def test_modes_in_bands_with_a_repeated_pole_take_the_whole_table():
    # two identical uncoupled oscillators: a double pole whose eigenvectors are any in
    # its plane; the band rows then come from the whole eigenproblem (summed participation)
    A = np.zeros((4, 4))
    A[0, 1] = A[2, 3] = 1.0
    A[1, 0] = A[3, 2] = -(2 * np.pi * 3.0) ** 2
    A[1, 1] = A[3, 3] = -0.6
    sys_ = masst.System(A, np.eye(4)[:, :1], np.eye(4)[:1], np.zeros((1, 1)),
                        states=["a.x", "a.v", "b.x", "b.v"], name="twins")
    whole = modes_table(sys_)
    assert [r.multiplicity for r in whole] == [2]
    assert modes_table(sys_, bands=[(2.0, 4.0)]) == whole


def test_pole_vectors_are_eigenvectors_within_the_backward_error_bound(model):
    from masst.analyses.modes import pole_vectors

    A = model.A
    E = model.n_states * EPS * np.abs(A).sum(axis=0).max()
    for p in np.linalg.eigvals(A)[:6]:
        w, v = pole_vectors(A, p)
        assert np.linalg.norm(v) == pytest.approx(1.0, rel=4 * EPS)
        assert np.linalg.norm(A @ v - p * v) <= E
        assert np.linalg.norm(w.conj() @ A - p * w.conj()) <= E


def test_nb_rev_levels_are_credible(asm, gvi_run):
    nb = gvi_run.nb_rev
    assert nb.freq_hz == pytest.approx(5 * 330 / 60, rel=8 * EPS)  # 27.5 Hz (rpm -> Hz)
    fr = gvi_run.response
    k = int(np.argmin(abs(fr.freq_hz - nb.freq_hz)))
    assert fr.freq_hz[k] == pytest.approx(nb.freq_hz, rel=4 * EPS)  # a grid point
    per_kn = {n: 1e3 * abs(fr.get(n, "hub_fz")[k]) for n in ("floor_seat_az", "foot_az",
                                                              "hand_col_az", "display_az")}
    # literature: N_b/rev cockpit vibration of order 0.1 g under vibratory hub loads of
    # a few kN, i.e. 0.01-1 m/s^2 per kN on the floor, the pedals and the panel
    for name in ("floor_seat_az", "foot_az", "hand_col_az", "display_az"):
        assert 1e-2 < per_kn[name] < 1.0
    # the GVI at N_b/rev lies inside the robust envelope
    v = dict(zip(nb.names, nb.value, strict=True))
    assert v["gvi_min"] <= v["gvi"] <= v["gvi_max"]


def _table_after(page: str, marker: str) -> tuple[list[str], list[list[str]]]:
    """Header cells and body rows (cell texts, unescaped) of the first table after
    ``marker`` in an HTML page."""
    import html
    import re

    tab = page[page.index(marker):]
    tab = tab[tab.index("<table>"):tab.index("</table>")]
    head = [html.unescape(c) for c in re.findall(r"<th>(.*?)</th>", tab)]
    body = tab[tab.index("<tbody>"):]
    rows = [[html.unescape(c) for c in re.findall(r"<td>(.*?)</td>", row)]
            for row in re.findall(r"<tr>(.*?)</tr>", body)]
    return head, rows


def _run_cli(*args):
    return subprocess.run([sys.executable, "-m", "masst.cli", *args], capture_output=True,
                          text=True, timeout=600, env=dict(os.environ))


def test_cli_report_of_the_reference(tmp_path, gvi_run):
    out = tmp_path / "report"
    res = _run_cli("-q", "report", "reference", "-o", str(out))
    assert res.returncode == 0, res.stderr
    names = sorted(p.name for p in out.iterdir())
    assert names == ["gvi.csv", "harmonics.csv", "hub_loads.csv", "index.html",
                     "masst-manifest.json", "modes.csv", "nbrev.csv", "operating_band.csv",
                     "report.h5", "responses.csv", "stability.csv"]
    page = (out / "index.html").read_text(encoding="utf-8")
    assert page.count("data:image/png;base64,") >= 5 and "N<sub>b</sub>/rev" in page
    # the band maximum over 97-103 % NR beside the point value, and the load set with units
    assert "rotor-speed band 97&ndash;103 %" in page and "band max" in page
    band = gvi_run.band
    assert band.rebuilt and band.percent[0] == 97.0 and band.percent[-1] == 103.0
    for i, n in enumerate(band.names):
        v = f"{band.band_max(load=True)[i]:.4e}"
        assert v in page, n
        assert band.band_max(load=True)[i] >= band.point_load[i]
    np.testing.assert_allclose(band.point_unit, [gvi_run.nb_rev.get(n)[0] for n in band.names],
                               rtol=1e-9)
    assert "Blocked (fixed-hub) rotor loads" in page and "N*m" in page
    # the hub-load table has a unit column, and each row's unit is its component's SI unit
    header, rows = _table_after(page, "Blocked (fixed-hub) rotor loads")
    assert "unit" in header and "component" in header and "amplitude" in header, header
    comp, unit = header.index("component"), header.index("unit")
    assert rows and {r[comp][0] for r in rows} == {"F", "M"}, rows
    for r in rows:
        assert r[unit] == {"F": "N", "M": "N*m"}[r[comp][0]], r
    assert "units: m/s^2" in (out / "harmonics.csv").read_text()
    # 330 rpm reads 5.5 Hz in the headers; the description is a sentence
    assert "rotor_hz: 5.5\n" in (out / "harmonics.csv").read_text()
    assert "rotor_hz: 5.5, f0_hz: 27.5\n" in (out / "nbrev.csv").read_text()
    assert "before weighting. Representative 5/rev and 10/rev blocked hub loads" in page
    # the CSV agrees with the Python API
    with open(out / "gvi.csv", newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].startswith("#")]
    header, data = rows[0], np.array(rows[1:])
    freq = data[:, header.index("freq_hz")].astype(float)
    gvi = data[:, header.index("gvi")].astype(float)
    # CSV floats are written with repr and HDF5 stores the doubles: exact round trips of
    # the same computation (the report and gvi_run are both the nominal analysis)
    np.testing.assert_array_equal(freq, gvi_run.gvi.freq_hz)
    np.testing.assert_array_equal(gvi, gvi_run.gvi.gvi)
    import h5py

    with h5py.File(out / "report.h5") as f:
        np.testing.assert_array_equal(f["indices/cvi"][()], gvi_run.gvi.cvi)
        np.testing.assert_array_equal(f["responses/seat_az"][()],
                                      gvi_run.response.get("seat_az", "hub_fz"))


def test_report_failure_keeps_previous_report(tmp_path, asm, monkeypatch):
    out = tmp_path / "rep"
    out.mkdir()
    (out / "index.html").write_text("previous")
    import masst.report.html as rh

    def boom(*a, **k):
        raise RuntimeError("disk full")

    results = run_analyses(asm, names=("gvi",))
    monkeypatch.setattr(rh, "page_head", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        write_report(results, out, force=True)  # a foreign folder: only with force
    assert (out / "index.html").read_text() == "previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]


def test_atomic_folder_replaces_whole(tmp_path):
    target = tmp_path / "r"
    with atomic_folder(target) as tmp:
        (tmp / "a.txt").write_text("1")
    with atomic_folder(target) as tmp:
        (tmp / "b.txt").write_text("2")
    assert sorted(p.name for p in target.iterdir()) == ["b.txt"]


# -- the pilot in the cockpit: hands on the grips, non-locking legs, mass budget --------

def _at_nbrev(gvi_run, names):
    fr = gvi_run.response
    k = int(np.argmin(abs(fr.freq_hz - gvi_run.nb_rev.freq_hz)))
    return np.array([fr.get(n, "hub_fz")[k] for n in names])


@pytest.mark.parametrize("grip", ["col", "cyc"])
def test_each_grip_follows_the_floor_at_its_support(gvi_run, grip):
    hand = np.linalg.norm(_at_nbrev(gvi_run, [f"hand_{grip}_a{c}" for c in "xyz"]))
    floor = np.linalg.norm(_at_nbrev(gvi_run, [f"floor_{grip}_a{c}" for c in "xyz"]))
    assert 1 / 3 < hand / floor < 3


def test_the_two_grips_differ(gvi_run):
    col = _at_nbrev(gvi_run, [f"hand_col_a{c}" for c in "xyz"])
    cyc = _at_nbrev(gvi_run, [f"hand_cyc_a{c}" for c in "xyz"])
    assert np.linalg.norm(col - cyc) > 0.1 * max(np.linalg.norm(col), np.linalg.norm(cyc))


def test_cushion_does_not_amplify_the_floor_under_the_seat(gvi_run):
    cushion, floor = np.abs(_at_nbrev(gvi_run, ["seat_az", "floor_seat_az"]))
    assert cushion / floor < 1


def _rigid_mass(structure, axis):
    """``v^T M v`` for the rigid translation along ``axis`` (every ``.axis`` DOF = 1)."""
    t = np.array([1.0 if d.endswith("." + axis) else 0.0 for d in structure.dofs])
    v, *_ = np.linalg.lstsq(structure.Phi, t, rcond=None)
    assert np.abs(structure.Phi @ v - t).max() < 1e-12     # representable exactly
    return float(v @ structure.M @ v)


def test_mass_budget_sums_to_the_rigid_body_mass(asm):
    """Components (airframe FE model, rotor blades, seat, body, legs) add up to the
    assembled model's rigid-body mass in all three directions."""
    import importlib.util

    import yaml

    spec = importlib.util.spec_from_file_location(
        "build_reference_airframe",
        masst.components_dir() / "airframe" / "build_reference_airframe.py")
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    fe = build.airframe_fe()
    from masst.parts.cbcheck import rigid_body_modes

    rz = rigid_body_modes(fe.dofs, fe.nodes)[:, 2]
    airframe = float(rz @ (fe.M @ rz))
    from masst.parts.biodynamics.legs import leg_chain
    from masst.parts.biodynamics.seat import seat_chain
    from masst.parts.biodynamics.torso import body_chain

    budget = {"airframe": airframe, "rotor blades": 5 * 40.0,
              "seat and cushion": sum(s.mass for s in seat_chain().segments),
              "body": sum(s.mass for s in body_chain().segments),
              "legs": sum(s.mass for s in leg_chain(data="physiological").segments)}
    total = sum(budget.values())
    assert total == pytest.approx(4963.705697, abs=1e-6)        # docs/reference-helicopter.md
    raw = yaml.safe_load(REF.read_text(encoding="utf-8"))
    parts = asm.components()
    structures = [p for p in parts.values() if isinstance(p, masst.Structure)]
    mech = masst.couple(structures, [tuple(c) for c in raw["mechanical"]], name="mech")
    for axis in "xyz":
        # rounding: masses of order 5e3 kg summed over ~60 FE and lumped entries
        assert _rigid_mass(mech, axis) == pytest.approx(total, rel=1e-9)
    # each component's own mass is its line of the budget
    assert _rigid_mass(parts["airframe"], "z") == pytest.approx(airframe, rel=1e-9)
    for name, line in (("seat", "seat and cushion"), ("body", "body"), ("legs", "legs")):
        for axis in "xz":
            assert _rigid_mass(parts[name], axis) == pytest.approx(budget[line], rel=1e-12)


def test_one_bdft_input_the_seat_structure(asm):
    """The collective lever and the collective-bounce loop both take the seat structure
    (the floor under the seat)."""
    assert [lp.measurement for lp in asm.analysis.loops] == ["floor_seat_az"]
    raw = REF.read_text(encoding="utf-8")
    assert "[airframe.seat.z:acc, collective.a_drive]" in raw
    assert "floor_seat_az: airframe.seat.z:acc" in raw


def test_stable_flags_agree_with_the_critical_gear_ratio(model):
    """The structure-driven loop: every margins row is stable exactly below G_crit (the
    model's cluster of zero eigenvalues, rigid-body positions and three lever integrators,
    must not pass for a closed-loop pole)."""
    from masst.stability import population_study

    plant = model.select(outputs=["floor_seat_az"], inputs=["theta_0_cmd"])
    pilot = masst.library.get("bdft/seed001/NP-01/run1")
    study = population_study(plant.replace(input_units=["rad"]), {"p": pilot}, [0.5, 0.7, 0.9],
                             library=False, control="theta_0_cmd")
    g_crit = study.critical[0].critical_gear_ratio
    assert 0.7 < g_crit < 0.9
    for row in study.rows:
        assert row.margins.stable == (row.gear_ratio < g_crit)
