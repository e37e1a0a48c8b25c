"""Tests of batch studies on Dask: identical results on every scheduler and one by one,
resume after SIGKILL/SIGTERM with every case computed once, failures recorded, summary."""

import collections
import csv
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numba
import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from masst.analyses import run_gvi
from masst.batch import case_store
from masst.batch.runner import LOG, run_study
from masst.batch.study import load_study
from masst.commands import CASES_FAILED, batch_main
from masst.errors import MasstError, ValidationError

DATA = Path(__file__).parent / "data" / "batch"
ROOT = Path(__file__).resolve().parents[1]


def _numbers(path: Path) -> dict[str, np.ndarray]:
    """Every dataset of an HDF5 file (numbers and strings)."""
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda k, v: out.__setitem__(k, v[()]) if isinstance(v, h5py.Dataset)
                     else None)
    return out


def _same_bits(a: dict, b: dict) -> bool:
    """Same datasets, numbers equal bit for bit (strings compared as strings)."""
    def same(x, y):
        x, y = np.asarray(x), np.asarray(y)
        if x.dtype == object or y.dtype == object:
            return x.tolist() == y.tolist()
        return x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()

    return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)


def _done_counts(out: Path) -> collections.Counter:
    lines = (out / LOG).read_text().splitlines()
    return collections.Counter(ln.split()[2] for ln in lines if ln.split()[1] == "done")


@pytest.fixture(scope="module")
def study100():
    return load_study(DATA / "study100.yaml")


@pytest.fixture(scope="module")
def threads_run(study100, tmp_path_factory):
    """The uninterrupted reference run: local threads, 2 workers, default chunks."""
    out = tmp_path_factory.mktemp("threads") / "study"
    res = run_study(study100, out, workers=2)
    return out, res


def test_threads_cluster_and_one_by_one_are_identical(study100, threads_run, tmp_path):
    from distributed import LocalCluster

    out_a, res = threads_run
    assert len(res.computed) == 100 and not res.failed and not res.skipped
    # a dask.distributed LocalCluster started here (in-process workers: no process start-up
    # cost; the scheduler, graph and transport are those of any cluster), other chunking
    out_b = tmp_path / "cluster"
    # the scheduler's HTTP server on a free port: with dashboard_address=None it takes
    # 8787, and a dashboard already there (another cluster, a notebook) fails the start
    # ("Port 8787 is already in use", a warning the suite turns into an error)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=":0") as cluster:
        res_b = run_study(study100, out_b, scheduler=cluster.scheduler_address, chunk_size=3)
    assert len(res_b.computed) == 100 and res_b.scheduler.startswith("inproc://")
    for c in study100.cases:
        a, b = out_a / "cases" / f"{c.id}.h5", out_b / "cases" / f"{c.id}.h5"
        assert _same_bits(_numbers(a), _numbers(b)), c.id
    # one by one with the public API: the same numbers bit for bit. All 100 with the
    # workers' thread settings (1 BLAS and 1 numba thread), 4 more with numba's default
    # thread count (the kernels chunk frequencies independently of it)
    previous = numba.get_num_threads()
    try:
        with threadpool_limits(1):
            numba.set_num_threads(1)
            runs = {c.id: run_gvi(study100.case_assembly(c), **c.parameters)
                    for c in study100.cases}
    finally:
        numba.set_num_threads(previous)
    for c in study100.cases[::25]:
        again = run_gvi(study100.case_assembly(c), **c.parameters)
        assert again.gvi.gvi.tobytes() == runs[c.id].gvi.gvi.tobytes()
    for c in study100.cases:
        run, saved = runs[c.id], _numbers(out_a / "cases" / f"{c.id}.h5")
        assert saved["freq_hz"].tobytes() == run.gvi.freq_hz.tobytes()
        curves = case_store.read_indices(out_a / "cases" / f"{c.id}.h5")
        assert list(curves) == list(run.gvi.quantity_names())
        for name in run.gvi.quantity_names():
            assert curves[name].tobytes() == run.gvi.get(name).tobytes(), name
        assert saved["responses/values"].tobytes() == run.response.response[:, 0, :].tobytes()
        assert saved["nbrev/values"][0].tobytes() == np.asarray(run.nb_rev.value).tobytes()
        nbrev = case_store.read_nbrev(out_a / "cases" / f"{c.id}.h5")
        assert nbrev["names"] == tuple(run.nb_rev.names)
        assert nbrev["band_max"].tobytes() == np.asarray(run.nb_rev.band_max).tobytes()
    # the summary ranks by GVI at N_b/rev, lowest first; the summary store agrees
    with h5py.File(out_a / "summary.h5") as f:
        metric, ids = f["metric"][()], f["case_id"].asstr()[()]
    gvi_nb = {c.id: float(runs[c.id].nb_rev.get("gvi")[0]) for c in study100.cases}
    np.testing.assert_array_equal(metric[:, 0], [gvi_nb[i] for i in ids])
    assert (out_a / "failures.csv").read_text().count("\n") == 2  # the mark and the header
    html = (out_a / "index.html").read_text()
    best = min(gvi_nb, key=gvi_nb.get)
    assert "Ranking by GVI at N_b/rev" in html and html.index(best) < html.index(max(gvi_nb,
                                                                               key=gvi_nb.get))
    assert html.count("<img") == 4  # one sensitivity figure per axis


def _sigint_default():
    # a child of a shell's background job inherits SIGINT ignored, and Python then raises
    # no KeyboardInterrupt (the Unix convention, which masst keeps): the tests' Ctrl-C must
    # reach the study whoever started pytest
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _launch(study: Path, out: Path, *extra) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "masst.cli", "batch", str(study), "-o",
                             str(out), "--workers", "1", "--chunk-size", "1", "--no-report",
                             *extra], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=_sigint_default)


def _case_files(cases_dir: Path) -> list[Path]:
    """The finished case files: ``<id>.h5``, not the case store's hidden temporaries
    (``.<id>.h5.<tag>.h5``: pathlib's glob matches names that start with a dot) nor
    kept results (``<id>.kept.h5``)."""
    return [p for p in cases_dir.glob("*.h5")
            if not p.name.startswith(".") and not p.name.endswith(".kept.h5")]


def _wait_for_cases(proc, cases_dir: Path, n: int, timeout=120.0) -> None:
    t0 = time.monotonic()
    while len(_case_files(cases_dir)) < n:
        assert proc.poll() is None, f"the study ended before it was killed: {proc.stderr.read()}"
        assert time.monotonic() - t0 < timeout, "no case files appeared"
        time.sleep(0.01)


def _count_builds_and_sweeps(monkeypatch) -> dict:
    """Count, from now on in this process, the model builds and the frequency sweeps
    (the returned dict's "build" and "sweep" entries); ``monkeypatch.undo()`` stops it."""
    import masst.assembly.model
    import masst.assembly.prepared
    import masst.sweep

    counts = {"build": 0, "sweep": 0}

    def counted(name, func):
        def wrapper(*args, **kwargs):
            counts[name] += 1
            return func(*args, **kwargs)
        return wrapper

    for owner, attr, name in ((masst.assembly.model.Assembly, "build", "build"),
                              (masst.assembly.prepared.PreparedAssembly, "build", "build"),
                              (masst.sweep, "frequency_response", "sweep"),
                              (masst.sweep, "frequency_response_batch", "sweep")):
        monkeypatch.setattr(owner, attr, counted(name, getattr(owner, attr)))
    return counts


def test_kill_and_resume_computes_every_case_once(study100, threads_run, tmp_path):
    # 40 of the 100 cases (two cushion stiffnesses): the same settings, so the same ids
    study_file = tmp_path / "study40.yaml"
    study_file.write_text((DATA / "study100.yaml").read_text().replace(
        "values: [20, 30, 37.7, 50, 65]", "values: [20, 30]").replace(
        "assembly: small.yaml", f"assembly: {DATA / 'small.yaml'}"))
    study = load_study(study_file)
    assert {c.id for c in study.cases} < {c.id for c in study100.cases}
    out = tmp_path / "killed"
    cases = out / "cases"
    proc = _launch(study_file, out)
    _wait_for_cases(proc, cases, 3)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    first = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in _case_files(cases)}
    assert 3 <= len(first) < 40, "the kill came too late to test anything"
    # what a SIGKILL leaves is either a complete case file or a temporary one, never a
    # partial file under a case's name
    for name in first:
        assert case_store.case_valid(cases / name, name[:-3], study.fingerprint), name
    proc = _launch(study_file, out, "--resume")  # resumed, then stopped by SIGTERM
    _wait_for_cases(proc, cases, len(first) + 3)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "--resume" in err, err
    second = {p.name for p in _case_files(cases)}
    assert len(second) < 40, "the SIGTERM came too late to test anything"
    # the last resume through the same command line, in this process
    assert batch_main([str(study_file), "-o", str(out), "--resume", "-q", "--no-report"]) == 0
    # every case computed exactly once over the three runs; files finished before the kill
    # were not rewritten; no temporary files left; results identical to the uninterrupted run
    counts = _done_counts(out)
    # a SIGKILL between a case file's rename and its "done" line leaves a complete file
    # with no line: such a case was computed once (before the kill) and then skipped
    unlogged = {c.id for c in study.cases} - set(counts)
    assert unlogged <= {name[:-3] for name in first}, unlogged
    assert set(counts.values()) == {1}
    for name, stamp in first.items():
        st = (cases / name).stat()
        assert (st.st_ino, st.st_mtime_ns) == stamp
    assert sorted(p.name for p in cases.iterdir()) == sorted(f"{c.id}.h5" for c in study.cases)
    ref = threads_run[0] / "cases"
    for c in study.cases:
        assert _same_bits(_numbers(cases / f"{c.id}.h5"), _numbers(ref / f"{c.id}.h5")), c.id


SMALL_STUDY = """masst_study: 1
name: small
assembly: {assembly}
design: list
rank_by: hvi
axes:
  k: {{parameter: cushion_k, unit: kN/m}}
  pilot: {{component: arm_col}}
cases:
  - {{k: 30, pilot: bdft/mayo/mesomorphic}}
  - {{k: 45, pilot: bdft/mayo/ectomorphic}}
  - {{k: 30, pilot: eye/rigid}}
"""


def test_failures_recorded_stability_and_case_reports(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(SMALL_STUDY.format(assembly=DATA / "small.yaml"))
    study = load_study(f)
    out = tmp_path / "out"
    rc = batch_main([str(f), "-o", str(out), "-q", "--workers", "2"])
    assert rc == CASES_FAILED == 3  # some cases failed, the others are done (2: argparse)
    bad = study.cases[2]
    err = case_store.read_error(out / "cases" / f"{bad.id}.error.json")
    # eye/rigid has the input a_head, not the a_seat the file connects
    assert err["error"] == "SpecError" and "has no input 'a_seat'" in err["message"]
    with open(out / "failures.csv", newline="") as fh:
        fails = list(csv.reader(ln for ln in fh if not ln.startswith("#")))
    assert len(fails) == 2 and fails[1][:4] == [bad.id, "30 kN/m", "eye/rigid", "SpecError"]
    assert fails[1][4] == err["message"]
    # stability of the configured loop for each done case, one row per pilot and gear ratio;
    # reference: masst.stability.margins on the loop built by hand
    from masst import library
    from masst.stability import margins, pilot_vehicle_loop

    good = study.cases[0]
    rec = case_store.read_case(out / "cases" / f"{good.id}.h5")
    assert rec.stability_note == "computed"
    assert [(r.loop, r.pilot, r.gear_ratio) for r in rec.stability] == [
        ("bounce", "bdft/seed001/NP-01/run1", 0.5), ("bounce", "bdft/seed001/NP-01/run1", 1.0)]
    model = study.case_assembly(good).build(**good.parameters)
    m = margins(pilot_vehicle_loop(model, library.get("bdft/seed001/NP-01/run1"), 1.0,
                                   control="theta_0", acceleration="seat_az").loop)
    assert rec.stability[1].gain_margin_db == m.gain_margin_db
    assert rec.stability[1].stable == m.stable
    html = (out / "index.html").read_text()
    assert "Pilot-vehicle stability" in html and "bdft/seed001/NP-01/run1" in html
    assert "Failed cases" in html and "Ranking by HVI" in html
    assert (out / "best" / "index.html").exists() and (out / "worst" / "index.html").exists()
    # a resume retries the failure (and only it), which fails again
    res = run_study(study, out, resume=True, report=False)
    assert res.failed == (bad.id,) and sorted(res.skipped) == sorted(c.id for c in study.cases[:2])


def test_write_case_returns_what_its_file_reads(tmp_path):
    # the summary of a run takes these records instead of opening the files it wrote
    import dataclasses

    from masst.analyses import run_analyses
    from masst.batch.runner import stability_rows

    f = tmp_path / "s.yaml"
    f.write_text(SMALL_STUDY.format(assembly=DATA / "small.yaml"))
    study = load_study(f)
    case = study.cases[0]
    asm = study.case_assembly(case)
    results = run_analyses(asm, dict(case.parameters))
    rows, note = stability_rows(asm, results.model, results["stability"])
    assert rows and note == "computed"
    path = tmp_path / f"{case.id}.h5"
    rec = case_store.write_case(path, study=study, case=case, run=results["gvi"],
                                stability_rows=rows, stability_note=note)
    back = case_store.read_valid_case(path, case.id, study.fingerprint)
    assert repr(dataclasses.asdict(rec)) == repr(dataclasses.asdict(back))
    assert rec.stability == rows and rec.labels == dict(case.labels)


def test_case_files_of_an_earlier_format_version_are_computed_again(tmp_path, monkeypatch):
    # a version change of the case layout: the earlier files count as not done
    f = tmp_path / "s.yaml"
    f.write_text(SMALL_STUDY.format(assembly=DATA / "small.yaml")
                 + "stability: false\ncase_reports: false\n")
    study = load_study(f)
    out = tmp_path / "out"
    with monkeypatch.context() as m:
        m.setattr(case_store, "FORMAT_VERSION", case_store.FORMAT_VERSION - 1)
        ids = run_study(study, out, report=False).computed
        older = {cid: (out / "cases" / f"{cid}.h5").read_bytes() for cid in ids}
    assert len(ids) == 2   # (the eye/rigid case does not build, by design: not counted)
    for cid in ids:
        assert not case_store.case_valid(out / "cases" / f"{cid}.h5", cid, study.fingerprint)
    res = run_study(study, out, resume=True, report=False)
    assert sorted(res.computed) == sorted(ids) and not res.skipped
    for cid in ids:
        path = out / "cases" / f"{cid}.h5"
        assert case_store.case_valid(path, cid, study.fingerprint)
        assert path.read_bytes() != older[cid]


def test_resume_recomputes_corrupted_and_stale_files_only(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(SMALL_STUDY.format(assembly=DATA / "small.yaml").replace(
        "  - {k: 30, pilot: eye/rigid}\n", "  - {k: 60, pilot: bdft/mayo/mesomorphic}\n"
        "  - {k: 20}\n") + "stability: false\ncase_reports: false\n")
    study = load_study(f)
    out = tmp_path / "out"
    calls = []
    run_study(study, out, report=False, chunk_size=2, progress=lambda *a: calls.append(a))
    assert calls == [(2, 4), (4, 4)]  # after each task: cases done, cases to do
    saved = {c.id: _numbers(out / "cases" / f"{c.id}.h5") for c in study.cases}
    ids = [c.id for c in study.cases]
    truncated, garbage, foreign = (out / "cases" / f"{i}.h5" for i in ids[:3])
    truncated.write_bytes(truncated.read_bytes()[:1000])
    garbage.write_bytes(b"not an HDF5 file")
    shutil.copy(out / "cases" / f"{ids[3]}.h5", foreign)  # a valid file of another case
    for p in (truncated, garbage, foreign):
        assert not case_store.case_valid(p, p.stem, study.fingerprint)
    res = run_study(study, out, resume=True, report=False)
    assert sorted(res.computed) == sorted(ids[:3]) and sorted(res.skipped) == sorted(ids[3:])
    for c in study.cases:
        assert _same_bits(_numbers(out / "cases" / f"{c.id}.h5"), saved[c.id])
    # a changed assembly (another fingerprint) makes every case stale
    (tmp_path / "asm.yaml").write_text((DATA / "small.yaml").read_text() + "# edited\n")
    f.write_text(f.read_text().replace(str(DATA / "small.yaml"), "asm.yaml"))
    res = run_study(load_study(f), out, resume=True, report=False)
    assert len(res.computed) == len(ids)


def test_processes_match_threads(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(SMALL_STUDY.format(assembly=DATA / "small.yaml").replace(
        "eye/rigid", "bdft/mayo/ectomorphic") + "stability: false\ncase_reports: false\n")
    study = load_study(f)
    a = run_study(study, tmp_path / "threads", report=False)
    b = run_study(study, tmp_path / "procs", processes=True, workers=2, chunk_size=1,
                  report=False)
    assert len(a.computed) == len(b.computed) == 3 and b.scheduler == "processes"
    for c in study.cases:
        assert _same_bits(_numbers(tmp_path / "threads" / "cases" / f"{c.id}.h5"),
                          _numbers(tmp_path / "procs" / "cases" / f"{c.id}.h5"))
    pids = {ln.split()[3] for ln in (tmp_path / "procs" / LOG).read_text().splitlines()}
    assert f"{os.uname().nodename}:{os.getpid()}" not in pids  # computed in the workers


def test_reports_of_cases_computed_in_worker_processes_build_nothing(tmp_path, monkeypatch):
    """The best and worst cases' full reports are rendered from what the worker processes
    computed (handed back with their tasks): the study's own process builds and sweeps
    nothing, not even for the reports. The best report's GVI table is that of the case
    computed on its own."""
    from masst.analyses import run_analyses
    from masst.analyses.registry import analysis

    f = tmp_path / "s.yaml"
    f.write_text(SMALL_STUDY.format(assembly=DATA / "small.yaml").replace(
        "eye/rigid", "bdft/mayo/ectomorphic") + "stability: false\n")
    study = load_study(f)
    counts = _count_builds_and_sweeps(monkeypatch)
    res = run_study(study, tmp_path / "procs", processes=True, workers=2, chunk_size=1)
    assert len(res.computed) == 3
    assert counts == {"build": 0, "sweep": 0}
    monkeypatch.undo()
    index = (tmp_path / "procs" / "index.html").read_text()
    best_id = index.split("best case ")[1].split("<")[0]
    assert (tmp_path / "procs" / "worst" / "gvi.csv").exists()
    case = study.case(best_id)
    alone = run_analyses(study.case_assembly(case), dict(case.parameters), names=("gvi",))
    (tmp_path / "alone").mkdir()
    analysis("gvi").write_csv(alone["gvi"], tmp_path / "alone")
    assert (tmp_path / "procs" / "best" / "gvi.csv").read_text() == \
        (tmp_path / "alone" / "gvi.csv").read_text()


def test_resumed_summary_reports_earlier_cases_from_kept_results(tmp_path, monkeypatch):
    """A study whose summary was never written (the run stopped after its cases): the resumed
    run renders the best and worst reports from the cases' kept results, building and
    sweeping nothing; the reports equal those of the case computed on its own."""
    from masst.analyses import run_analyses

    f = tmp_path / "s.yaml"
    f.write_text(SMALL_STUDY.format(assembly=DATA / "small.yaml").replace(
        "eye/rigid", "bdft/mayo/ectomorphic"))
    study = load_study(f)
    out = tmp_path / "out"
    # one case per task: each is its task's best and worst, so each keeps its results
    monkeypatch.setattr("masst.batch.summary.write_index", lambda *a, **k: None)
    first = run_study(study, out, workers=1, chunk_size=1)
    monkeypatch.undo()
    assert len(first.computed) == 3 and not (out / "index.html").exists()
    assert all(case_store.kept_path(out / "cases", c.id).exists() for c in study.cases)
    counts = _count_builds_and_sweeps(monkeypatch)
    res = run_study(study, out, resume=True, workers=1)
    assert sorted(res.skipped) == sorted(c.id for c in study.cases) and not res.computed
    assert counts == {"build": 0, "sweep": 0}
    monkeypatch.undo()
    index = (out / "index.html").read_text()
    best_id = index.split("best case ")[1].split("<")[0]
    worst_id = index.split("worst case ")[1].split("<")[0]
    # only the study's best and worst keep their results
    assert sorted(p.name for p in (out / "cases").glob("*.kept.h5")) == sorted(
        case_store.kept_path(out / "cases", i).name for i in {best_id, worst_id})
    for sub, cid in (("best", best_id), ("worst", worst_id)):
        case = study.case(cid)
        alone = run_analyses(study.case_assembly(case), dict(case.parameters))
        ref = tmp_path / f"alone_{sub}"
        ref.mkdir()
        for a, result in alone.items():
            a.write_csv(result, ref)
        for name in sorted(os.listdir(ref)):  # gvi, nbrev, responses, modes, stability
            assert (out / sub / name).read_text() == (ref / name).read_text(), (sub, name)
        page = (out / sub / "index.html").read_text()
        assert page.count("<img") == html_images(alone) and "Pilot-vehicle stability" in page


def html_images(results) -> int:
    """Figures of the report page of ``results`` (each analysis's section: its text and the
    figures drawn after it)."""
    asm = results.assembly
    return sum(a.html(r, asm).count("<img") + len(a.figures(r, asm)) for a, r in results.items())


def test_output_folder_rules_and_cli_errors(tmp_path, capsys):
    f = tmp_path / "s.yaml"
    f.write_text(SMALL_STUDY.format(assembly=DATA / "small.yaml").replace(
        "  - {k: 45, pilot: bdft/mayo/ectomorphic}\n  - {k: 30, pilot: eye/rigid}\n", "")
        + "stability: false\ncase_reports: false\n")
    study = load_study(f)
    out = tmp_path / "out"
    run_study(study, out, report=False)
    with pytest.raises(ValidationError, match="already holds a study: pass --resume"):
        run_study(study, out)
    other = tmp_path / "other"
    other.mkdir()
    (other / "x.txt").write_text("x")
    with pytest.raises(ValidationError, match="not empty and holds no study.*--force"):
        run_study(study, other)
    assert sorted(os.listdir(other)) == ["x.txt"]
    run_study(study, other, report=False, force=True)  # the study's own files only
    assert (other / "x.txt").read_text() == "x" and (other / "study.json").exists()
    import fcntl

    fd = os.open(out / ".lock", os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(MasstError, match="another 'masst batch' is running"):
            run_study(study, out, resume=True)
    finally:
        os.close(fd)
    assert batch_main([str(f), "-o", str(out)]) == 1
    assert "already holds a study" in capsys.readouterr().err
    assert batch_main([str(f), "-o", str(out), "--workers", "0"]) == 1
    assert "--workers must be at least 1, found 0" in capsys.readouterr().err
    assert batch_main([str(tmp_path / "none.yaml"), "-o", str(out)]) == 1
    assert "none.yaml: file not found" in capsys.readouterr().err
    assert batch_main([str(f), "-o", str(out), "--list"]) == 0
    assert f"{study.cases[0].id}  k=30 kN/m, pilot=bdft/mayo/mesomorphic" in \
        capsys.readouterr().out


def test_orphaned_worker_process_computes_nothing(tmp_path):
    # a local worker process whose study process died (its parent pid changed) stops
    import dataclasses

    from masst.batch.runner import _Job, run_chunk

    f = tmp_path / "s.yaml"
    f.write_text(SMALL_STUDY.format(assembly=DATA / "small.yaml") + "stability: false\n")
    study = load_study(f)
    (tmp_path / "out" / "cases").mkdir(parents=True)
    job = _Job(study, str(tmp_path / "out"), "processes", os.getppid() + 10**6, 1, False)
    ids = [c.id for c in study.cases]
    assert run_chunk(job, ids).statuses == [(cid, "orphaned") for cid in ids]
    assert list((tmp_path / "out" / "cases").iterdir()) == []
    alive = dataclasses.replace(job, mode="threads")
    assert [st for _, st in run_chunk(alive, ids[:1]).statuses] == ["done"]


def test_stability_rows_without_loops():
    import dataclasses

    from masst.batch.runner import stability_rows
    from masst.loader.assembly_file import load_assembly

    asm = load_assembly(DATA / "small.yaml")
    model = asm.build()
    no_loops = dataclasses.replace(asm, analysis=dataclasses.replace(asm.analysis, loops=()))
    assert stability_rows(no_loops, model) == ((), "no loops configured")


def _study40(tmp_path) -> Path:
    study_file = tmp_path / "study40.yaml"
    study_file.write_text((DATA / "study100.yaml").read_text().replace(
        "values: [20, 30, 37.7, 50, 65]", "values: [20, 30]").replace(
        "small.yaml", str(DATA / "small.yaml")))
    return study_file


def _launch_chunked(study_file, out) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "masst.cli", "batch", str(study_file), "-o",
                             str(out), "--workers", "2", "--chunk-size", "10", "--no-report",
                             "-q"], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=_sigint_default)


def test_ctrl_c_stops_after_the_cases_being_computed(tmp_path):
    out = tmp_path / "out"
    proc = _launch_chunked(_study40(tmp_path), out)
    _wait_for_cases(proc, out / "cases", 2)
    at_interrupt = len(_case_files(out / "cases"))
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    done = len(_case_files(out / "cases"))
    # each of the 2 workers finishes the case it was computing, not its chunk of 10
    assert done <= at_interrupt + 2 + 1, (at_interrupt, done)  # +1: a case done meanwhile
    assert done < 40
    stop, kept = err.find("finishing the cases being computed"), err.find("finished cases are kept")
    assert 0 <= stop < kept, err  # 'kept' is said once it is true
    assert "Traceback" not in err and "Exception ignored" not in err, err


def test_a_second_ctrl_c_ends_at_once_without_tracebacks(tmp_path):
    out = tmp_path / "out"
    proc = _launch_chunked(_study40(tmp_path), out)
    _wait_for_cases(proc, out / "cases", 1)
    proc.send_signal(signal.SIGINT)
    lines = []
    for line in proc.stderr:  # wait for the first interrupt to be seen
        lines.append(line)
        if "finishing the cases" in line:
            break
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    err = "".join(lines) + err
    assert proc.returncode == 130, err
    assert "--resume" in err and "Traceback" not in err and "Exception ignored" not in err, err
    for f in _case_files(out / "cases"):  # what was kept is complete
        assert case_store.case_valid(f, f.stem, load_study(_study40(tmp_path)).fingerprint)
