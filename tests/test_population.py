"""Tests of masst.stability.population (studies over many pilots at once)."""

import csv
import dataclasses

import numpy as np
import pytest
from error_bounds import assert_within, critical_gain_routes_bound, gain_margin_bound

import masst.library
from masst import System
from masst.errors import ValidationError
from masst.io.tables import csv_mark
from masst.stability import (
    critical_gains,
    load_population,
    margins,
    pilot_vehicle_loop,
    population_study,
    save_population,
)


def _g_bound(plant, pilot, g):
    """Bound on a critical gear ratio ``g``: the critical gain of the unit-gear loop."""
    lp = pilot_vehicle_loop(plant, pilot, 1.0).loop
    return critical_gain_routes_bound(lp.A, lp.B, lp.C, g, lp.D)


def _db_bound(loop, m):
    """Bound on ``margins(loop).gain_margin_db`` (relative GM bound, in dB)."""
    crit = next(c for c in m.phase_crossings if c.gain_margin == m.gain_margin)
    rel = gain_margin_bound(loop.A, loop.B, loop.C, crit.omega, loop.D) / m.gain_margin
    return 20 / np.log(10) * rel


@pytest.fixture
def plant():
    """10/(s + 1)^2 from theta_0 to az (a toy vehicle)."""
    return System.from_zpk([], [-1.0, -1.0], 10.0, inputs=["theta_0"], outputs=["az"],
                           input_units="rad", output_units="m/s^2", name="toy")


def lag_pilot(k):
    return System.from_zpk([], [-1.0], -k, inputs=["a"], outputs=["d"], input_units="m/s^2",
                           output_units="rad", name="lag")


def test_user_pilots_tabulated(plant):
    # L = G k 10 / (s + 1)^3 (signs: -H_z G H with H = -k/(s+1)): critical G = 8/(10 k)
    st = population_study(plant, {"a": lag_pilot(0.1), "b": lag_pilot(0.2)}, [0.5, 2.0, 5.0],
                          library=False)
    assert st.pilots == ("a", "b") and st.skipped == ()
    crit = {c.pilot: c.critical_gear_ratio for c in st.critical}
    d_a, _, d_pole = _g_bound(plant, lag_pilot(0.1), 8.0)
    assert_within(crit["a"], 8.0, d_a, "critical gear ratio a")
    assert_within(crit["b"], 4.0, _g_bound(plant, lag_pilot(0.2), 4.0)[0], "critical gear ratio b")
    assert_within(st.critical[0].freq_hz, np.sqrt(3) / (2 * np.pi), d_pole / (2 * np.pi),
                  "crossing frequency")
    recs = st.records()
    assert len(recs) == 6
    for r in recs:   # each row equals margins of the loop built at that gear directly
        loop = pilot_vehicle_loop(plant, lag_pilot(0.1 if r["pilot"] == "a" else 0.2),
                                  r["gear_ratio"]).loop
        m = margins(loop)
        # two computations of one margin (scaled prepared loop vs a fresh one): both bounds
        assert_within(r["gain_margin_db"], m.gain_margin_db, 2 * _db_bound(loop, m), "GM (dB)")
        assert r["stable"] == (r["gear_ratio"] < r["critical_gear_ratio"])
    text = st.table()
    assert text.splitlines()[0].startswith("pilot | G=0.5")
    assert text.splitlines()[2].split(" | ")[1:4] == [
        f"{20 * np.log10(8 / g):+.2f} / {margins(pilot_vehicle_loop(plant, lag_pilot(0.1), g).loop).phase_margin_deg:+.1f} {f}"
        for g, f in ((0.5, "S"), (2.0, "S"), (5.0, "S"))]


def test_library_selection_and_skips(plant):
    st = population_study(plant, gear_ratios=[1.0], library="bdft/mayo/")
    chosen = set(st.pilots)
    assert chosen == {"bdft/mayo/ectomorphic/rotation", "bdft/mayo/mesomorphic/rotation"}
    reasons = dict(st.skipped)
    assert "not an inceptor rotation" in reasons["bdft/mayo/mesomorphic"]
    assert set(reasons) | chosen == set(masst.library.names("bdft/mayo/"))
    # % data need the collective range; with it they are converted and studied
    with pytest.raises(ValidationError, match="pilot1-10pct: output in % .* collective_range_deg"):
        population_study(plant, gear_ratios=[1.0], library="bdft/seed000/pilot1-10")


def test_percent_pilots_converted(plant):
    st = population_study(plant, gear_ratios=[1.0], library="bdft/seed000/pilot1-10",
                          collective_range_deg=20.0)
    assert st.pilots == ("bdft/seed000/pilot1-10pct",)
    from masst.stability import collective_percent_to_rad
    loop = pilot_vehicle_loop(plant, collective_percent_to_rad(
        masst.library.get("bdft/seed000/pilot1-10pct"), 20.0), 1.0).loop
    # the study runs critical_gains' own computation on the unit-gear loop: the same bits
    assert st.critical[0].critical_gear_ratio == critical_gains(loop).critical_gain


def test_csv_output(plant, tmp_path):
    st = population_study(plant, {"a": lag_pilot(0.1)}, [1.0, 2.0], library=False)
    path = tmp_path / "pop.csv"
    save_population(st, path)
    with open(path, newline="") as fh:
        assert fh.readline() == csv_mark("population") + "\n"
        rows = list(csv.DictReader(ln for ln in fh if not ln.startswith("#")))
    assert [r["gear_ratio"] for r in rows] == ["1.0", "2.0"]
    # floats are written with repr (exact round trip): only the computation's bound
    assert_within(float(rows[0]["critical_gear_ratio"]), 8.0,
                  _g_bound(plant, lag_pilot(0.1), 8.0)[0], "critical gear ratio (CSV)")
    assert [float(r["gain_margin_db"]) for r in rows] == [r.margins.gain_margin_db
                                                           for r in st.rows]  # repr: exact


def test_hdf5_round_trip_is_exact(plant, tmp_path):
    st = population_study(plant, {"a": lag_pilot(0.1), "b": lag_pilot(0.3)}, [1.0, 2.0],
                          library=False)
    back = load_population(save_population(st, tmp_path / "pop.h5"))
    assert back.gear_ratios == st.gear_ratios and back.skipped == st.skipped
    # repr of a float is exact (shortest round trip), and equal for NaN
    assert repr(back.records()) == repr(st.records()) and back.table() == st.table()
    for a, b in zip(back.rows, st.rows, strict=True):
        for f in dataclasses.fields(b.margins):
            x, y = getattr(a.margins, f.name), getattr(b.margins, f.name)
            if isinstance(y, np.ndarray):
                assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), f.name
            else:
                assert x == y or (x != x and y != y), f.name  # NaN stays NaN
    assert repr(back.critical) == repr(st.critical)  # CriticalGains, boundaries, poles


def test_population_errors(plant):
    with pytest.raises(ValidationError, match="no pilot to study"):
        population_study(plant, library=False)
    with pytest.raises(ValidationError, match="gear_ratios must be positive"):
        population_study(plant, {"a": lag_pilot(0.1)}, [0.0], library=False)
    with pytest.raises(ValidationError, match="pilot 'x' must be a masst.System"):
        population_study(plant, {"x": 3.0}, library=False)


def test_loop_unstable_at_the_lowest_gear_ratio_says_so():
    # an unstable vehicle mode (+0.5 rad/s): the loop is unstable at every small gear ratio,
    # so the critical gear ratio is the end of the range, and the table says why
    vehicle = System.from_zpk([], [0.5, -1.0], 10.0, inputs=["theta_0"], outputs=["az"],
                              input_units="rad", output_units="m/s^2", name="unstable")
    st = population_study(vehicle, {"a": lag_pilot(0.1)}, [0.5], library=False)
    c = st.critical[0]
    assert c.critical_gear_ratio == 1e-3 and not c.gains.stable_at_low_end
    assert np.isnan(c.freq_hz)
    note = "unstable at the lowest gear ratio G=0.001; open-loop unstable poles: 0.5 rad/s"
    assert c.note == note and st.table().splitlines()[-1] == f"a: {note}"
    assert population_study(plant_stable(), {"a": lag_pilot(0.1)}, [0.5],
                            library=False).critical[0].note == ""


def plant_stable():
    return System.from_zpk([], [-1.0, -1.0], 10.0, inputs=["theta_0"], outputs=["az"],
                           input_units="rad", output_units="m/s^2", name="toy")


def test_kept_loops_give_the_margins_curves_and_the_root_locus(plant):
    """The study keeps each pilot's loop: its Nyquist curve is the one the margins were
    computed on (reference: the closed form L = G k 10 / (s + 1)^3), its root locus is
    bitwise that of root_locus on the loop built directly; pickling drops the loops."""
    import pickle

    from masst.stability import root_locus

    st = population_study(plant, {"a": lag_pilot(0.1)}, [0.5, 2.0], library=False)
    assert st.has_loops
    f, v = st.nyquist("a", 2.0)
    s = 2j * np.pi * f
    # a Hessenberg solve of a 3-state loop: backward stable, |L| <= 2, well conditioned
    np.testing.assert_allclose(v, 2.0 * 0.1 * 10 / (s + 1) ** 3, rtol=1e-13, atol=1e-15)
    row = next(r for r in st.rows if r.gear_ratio == 2.0)
    assert f.size == row.margins.n_points
    assert (f[0], f[-1]) == row.margins.freq_range_hz
    direct = root_locus(pilot_vehicle_loop(plant, lag_pilot(0.1), 1.0).loop, 12.0,
                        include_gains=[8.0])
    kept = st.root_locus("a", 12.0, include_gains=[8.0])
    for name in ("gains", "poles", "groups", "fixed", "open_loop_zeros"):
        assert np.array_equal(getattr(kept, name), getattr(direct, name)), name
    with pytest.raises(masst.errors.NameLookupError, match="unknown pilot 'b'"):
        st.nyquist("b", 1.0)
    with pytest.raises(ValidationError, match="gain_min < gain_max"):
        st.root_locus("a", -1.0)
    back = pickle.loads(pickle.dumps(st))
    assert not back.has_loops and repr(back.records()) == repr(st.records())   # nan-safe
    with pytest.raises(ValidationError, match="not kept in this process"):
        back.nyquist("a", 1.0)


def test_report_loop_figures_with_and_without_kept_loops(plant):
    """The report's Nyquist plot and root locus come from the kept loops, or from the
    loops built again when the study was computed in another process (pickled)."""
    import pickle

    import masst.batch.transfer  # noqa: F401  (the reducers batch workers pickle models with)
    from masst.analyses.stability import LoopAssessment, loop_figures

    pilots = {"a": lag_pilot(0.1), "b": lag_pilot(0.2)}
    st = population_study(plant, pilots, [0.5, 2.0], library=False, acceleration="az")
    row = LoopAssessment("bounce", "theta_0", "az", st, plant, pilots)
    for rows in ([row], pickle.loads(pickle.dumps([row]))):
        figs = loop_figures(rows)
        assert [alt.split(" ", 2)[:2] for _, alt in figs] == [["Nyquist", "plot"],
                                                               ["Root", "locus"]]
        assert all(png[:8] == b"\x89PNG\r\n\x1a\n" for png, _ in figs)
    assert not pickle.loads(pickle.dumps(st)).has_loops


def test_prefetched_loop_figures_are_the_same_and_let_the_blas_limit_go(plant):
    """The report starts the loop figures' data on a background thread (prefetch) while
    it draws the other sections: the same figures byte for byte, and the one-thread BLAS
    limit it holds meanwhile is released once they are collected."""
    import os

    from threadpoolctl import threadpool_info

    from masst.analyses import stability as analysis

    def blas_threads():
        return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]

    pilots = {"a": lag_pilot(0.1), "b": lag_pilot(0.2)}
    st = population_study(plant, pilots, [0.5, 2.0], library=False, acceleration="az")
    row = analysis.LoopAssessment("bounce", "theta_0", "az", st, plant, pilots)
    direct = analysis.loop_figures([row])
    before = blas_threads()
    analysis.prefetch([row])
    assert row in analysis._PREFETCHED or (os.cpu_count() or 1) < 2
    assert analysis.loop_figures([row]) == direct
    assert row not in analysis._PREFETCHED and blas_threads() == before


def _counting_eigvals(monkeypatch):
    """Count the closed-loop eigenvalue problems of the critical-gain checks."""
    import sys

    gs = sys.modules["masst.stability.gain_study"]   # the package exports a function so named
    calls = []
    real = gs.closed_loop_eigvals

    def counted(mp, k=1.0, owner="loop"):
        calls.append(float(k))
        return real(mp, k, owner)

    monkeypatch.setattr(gs, "closed_loop_eigvals", counted)
    return calls


def test_a_table_gear_ratio_beyond_every_candidate_stands_for_that_end(plant, monkeypatch):
    """Between two candidate gains (gain margins) no closed-loop pole meets the imaginary
    axis, so a table gear ratio below the first candidate (above the last) tells the
    stability at the low (high) end of the range: the same critical gear ratio and
    boundaries as the eigenvalues at the ends give, one eigenvalue problem fewer, the
    checks at G_crit (1 -/+ 1e-6) kept."""
    calls = _counting_eigvals(monkeypatch)
    pilot = lag_pilot(0.1)   # critical gear ratio 8 (closed form)
    below = population_study(plant, {"a": pilot}, [0.5, 2.0], library=False)
    at_below = list(calls)
    calls.clear()
    above = population_study(plant, {"a": pilot}, [9.0, 20.0], library=False)
    at_above = list(calls)
    calls.clear()
    direct = critical_gains(pilot_vehicle_loop(plant, pilot, 1.0).loop, (1e-3, 1e3))
    assert len(at_below) == len(at_above) == len(calls) - 1
    # the end's eigenvalues only where no table gear ratio stands for it
    assert {1e-3, 1e3} <= set(calls)
    assert 1e-3 not in at_below and 1e3 in at_below
    assert 1e-3 in at_above and 1e3 not in at_above
    k = direct.boundaries[0].gain
    for ks in (at_below, at_above):   # the checks beside the critical gear ratio stay
        assert k * (1 - 1e-6) in ks and k * (1 + 1e-6) in ks
    for st in (below, above):
        c = st.critical[0].gains
        assert c.critical_gain == direct.critical_gain
        assert c.stable_at_low_end and direct.stable_at_low_end
        assert [(b.gain, b.becomes, b.pole) for b in c.boundaries] == \
            [(b.gain, b.becomes, b.pole) for b in direct.boundaries]
    assert all(r.margins.stable for r in below.rows)
    assert not any(r.margins.stable for r in above.rows)


def test_pilots_on_threads_give_the_serial_study_bit_for_bit(plant, monkeypatch):
    """Pilots studied on two threads (serial numba kernels, LAPACK without the GIL) give
    the numbers of the serial loop exactly, in pilot order."""
    import masst.stability.population as population

    pilots = {f"p{i}": lag_pilot(0.05 * (i + 1)) for i in range(4)}
    monkeypatch.setattr(population, "_MAX_THREADS", 1)
    serial = population_study(plant, pilots, [0.5, 2.0], library=False)
    monkeypatch.setattr(population, "_MAX_THREADS", 2)
    threaded = population_study(plant, pilots, [0.5, 2.0], library=False)
    assert threaded.pilots == tuple(pilots)
    assert repr(threaded.records()) == repr(serial.records())
    for a, b in zip(threaded.rows, serial.rows, strict=True):
        assert a.margins.crossings == b.margins.crossings
        assert np.array_equal(a.margins.closed_loop_poles, b.margins.closed_loop_poles)
    assert [c.gains for c in threaded.critical] == [c.gains for c in serial.critical]
