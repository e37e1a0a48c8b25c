"""Fault injection on outputs: a failed write leaves the previous output intact, no
temporary behind, and a clear error (docs/guarantees.md, section 4).

Faults:

- disk full: a real ``EFBIG`` from the kernel in the middle of the write (the soft
  ``RLIMIT_FSIZE`` of this process lowered around the write, ``SIGXFSZ`` ignored),
  and ``ENOSPC`` at the flush to disk (``fsync``, where delayed allocation reports a
  full disk);
- permission denied: a read-only folder where the tests do not run as root; as root
  (CI), where ``chmod`` does not stop writes, ``tempfile.mkstemp``/``mkdtemp`` and
  ``os.replace`` raise ``PermissionError`` instead;
- interrupted writes: ``KeyboardInterrupt`` in the middle of writing, and ``SIGKILL``
  of a forked child process writing a report or a model file.

Writers: every ``save_<kind>`` of the persistence layer (models and their MATLAB export,
frequency responses, simulations, measured runs, modal tables, model families, in each
of their layouts; the index and stability results: GVI, N_b/rev, harmonics, hub loads,
population studies, the operating band; the CSV table writers themselves), ``write_report``
and the CLI ``build`` and ``report``.
"""

import contextlib
import csv
import dataclasses
import errno
import gc
import os
import resource
import signal
import time
from pathlib import Path

import numpy as np
import pytest

import masst
import masst.io.atomic
from masst import System
from masst.analyses import run_analyses
from masst.cli import main
from masst.io.outputs import written_by_masst
from masst.report.html import write_report

MINIMAL = masst.assemblies_dir() / "minimal.yaml"
ROOT = os.geteuid() == 0


@pytest.fixture(scope="module")
def outputs():
    """Small and larger versions of each kind of output (computed before any fault)."""
    rng = np.random.default_rng(11)
    n = 40
    big = System(rng.standard_normal((n, n)) - 8 * np.eye(n), rng.standard_normal((n, 3)),
                 rng.standard_normal((4, n)), np.zeros((4, 3)), name="big")
    small = System.gain(1.0, inputs=["u"], outputs=["y"], name="small")
    fr_big = masst.frequency_response(big, np.linspace(0.0, 20.0, 400))
    fr_small = masst.frequency_response(small, [1.0])
    f = np.linspace(1.0, 30.0, 400)
    g_big = masst.indices.gvi_from_subindices(f, *np.abs(rng.standard_normal((4, f.size))))
    g_small = masst.indices.gvi_from_subindices([1.0], [0.1], [0.2], [0.3], [0.4])
    from masst.indices import (
        save_gvi,
        save_harmonics,
        save_hub_loads,
        save_nbrev,
        save_operating_band,
    )
    from masst.io import (
        save_frequency_response,
        save_modal_table,
        save_model,
        save_records_csv,
        save_table_csv,
        save_timeseries,
    )
    from masst.stability import save_population
    from masst.timedomain import save_simulation
    from masst.trim import ModelFamily, save_family

    sim_big = masst.simulate(big, np.arange(200) / 100.0, np.ones((3, 200)))
    sim_small = masst.simulate(small, [0.0, 0.1], [1.0, 1.0])
    ts_big = masst.identify.TimeSeries(100.0, ["a", "b", "c"], rng.standard_normal((400, 3)),
                                       ["m/s^2", "rad", "N"], run="big")
    ts_small = masst.identify.TimeSeries(100.0, ["a"], [0.0, 1.0], ["m/s^2"], run="small")
    md_big = masst.ModalData(np.linspace(0.0, 30.0, 20), rng.standard_normal((40, 20)),
                             [f"n{k}.z" for k in range(40)])
    md_small = masst.ModalData([0.0], [[1.0]], ["n.z"])
    fam_big = ModelFamily.from_grid([("V", "m/s")], [[0.0, 10.0]], [big, big])
    fam_small = ModelFamily.from_grid([("V", "m/s")], [[0.0, 10.0]], [small, small])

    nb_small = masst.indices.nbrev(g_big, 5, 3.0, band=0.0)
    names = tuple(f"q{k}" for k in range(120))  # a long summary: past the 4 kB limit below
    nb_big = dataclasses.replace(nb_small, names=names,
                                 **{k: rng.standard_normal(120)
                                    for k in ("value", "band_min", "band_max", "band_mean")})
    ph = lambda *shape: rng.standard_normal(shape) + 1j * rng.standard_normal(shape)  # noqa: E731

    def harmonics(nh):
        return masst.indices.harmonic_gvi(4.0, np.arange(1, nh + 1), seat_z=ph(nh),
                                          hand_col=ph(3, nh), hand_cyc=ph(3, nh), eye_z=ph(nh),
                                          foot=ph(3, nh))

    loads_small = masst.indices.HubLoadSet([5], ph(6, 1))
    loads_big = masst.indices.HubLoadSet(np.arange(1, 41), ph(6, 40))
    plant = System.from_zpk([], [-1.0, -1.0], 10.0, inputs=["theta_0"], outputs=["az"],
                            input_units="rad", output_units="m/s^2")
    pilots = {n: System.from_zpk([], [-1.0], -k, inputs=["a"], outputs=["d"],
                                 input_units="m/s^2", output_units="rad") for n, k in
              (("a", 0.1), ("b", 0.2))}
    pop_small = masst.stability.population_study(plant, {"a": pilots["a"]}, [1.0],
                                                 library=False)
    pop_big = masst.stability.population_study(plant, pilots,
                                               np.linspace(0.5, 5.0, 16), library=False)
    from masst.analyses.operating_band import OperatingBand

    def band(ns):
        pct = np.linspace(97.0, 103.0, ns)
        return OperatingBand(pct, 30.0 * pct / 100, ("cvi", "hvi", "vvi", "fvi", "gvi"),
                             rng.random((ns, 5)), rng.random((ns, 5)), rng.random(5),
                             rng.random(5), [], True, 4)

    def table(n):
        return [("x", rng.standard_normal(n)), ("name", np.array([f"r{k}" for k in range(n)]))]

    def records(n):
        return [{"case": f"c{k}", "value": float(v)} for k, v in
                enumerate(rng.standard_normal(n))]

    def pair(save, a, b, ext):
        return lambda p: save(a, p), lambda p: save(b, p), ext

    def csv_pair(save, a, b):
        return (lambda p: save(a, p, kind="example"), lambda p: save(b, p, kind="example"),
                ".csv")

    return {
        "save": pair(save_model, small, big, ".h5"),
        "save_mat": pair(masst.save_mat, small, big, ".mat"),
        "fr_csv": pair(save_frequency_response, fr_small, fr_big, ".csv"),
        "fr_hdf5": pair(save_frequency_response, fr_small, fr_big, ".h5"),
        "gvi_csv": pair(save_gvi, g_small, g_big, ".csv"),
        "gvi_hdf5": pair(save_gvi, g_small, g_big, ".h5"),
        "nbrev_csv": pair(save_nbrev, nb_small, nb_big, ".csv"),
        "nbrev_hdf5": pair(save_nbrev, nb_small, nb_big, ".h5"),
        "harmonics_csv": pair(save_harmonics, harmonics(1), harmonics(30), ".csv"),
        "harmonics_hdf5": pair(save_harmonics, harmonics(1), harmonics(30), ".h5"),
        "hub_loads_csv": pair(save_hub_loads, loads_small, loads_big, ".csv"),
        "hub_loads_hdf5": pair(save_hub_loads, loads_small, loads_big, ".h5"),
        "population_csv": pair(save_population, pop_small, pop_big, ".csv"),
        "population_hdf5": pair(save_population, pop_small, pop_big, ".h5"),
        "band_csv": pair(save_operating_band, band(2), band(60), ".csv"),
        "table_csv": csv_pair(save_table_csv, table(1), table(400)),
        "records_csv": csv_pair(save_records_csv, records(1), records(400)),
        "sim_csv": pair(save_simulation, sim_small, sim_big, ".csv"),
        "sim_hdf5": pair(save_simulation, sim_small, sim_big, ".h5"),
        "ts_csv": pair(save_timeseries, ts_small, ts_big, ".csv"),
        "ts_hdf5": pair(save_timeseries, ts_small, ts_big, ".h5"),
        "modal_csv": pair(save_modal_table, md_small, md_big, ".csv"),
        "modal_npz": pair(save_modal_table, md_small, md_big, ".npz"),
        "modal_hdf5": pair(save_modal_table, md_small, md_big, ".h5"),
        "family": pair(save_family, fam_small, fam_big, ".h5"),
    }


#: every kind of file output above
FILE_KINDS = ["save", "save_mat", "fr_csv", "fr_hdf5", "gvi_csv", "gvi_hdf5", "nbrev_csv",
              "nbrev_hdf5", "harmonics_csv", "harmonics_hdf5", "hub_loads_csv", "hub_loads_hdf5",
              "population_csv", "population_hdf5", "band_csv", "table_csv", "records_csv",
              "sim_csv", "sim_hdf5", "ts_csv", "ts_hdf5", "modal_csv", "modal_npz", "modal_hdf5",
              "family"]
#: the HDF5 writers that create datasets, and the writers of CSV rows through csv.writer
HDF5_KINDS = [k for k in FILE_KINDS if k.endswith("hdf5")] + ["save", "family"]
CSV_ROW_KINDS = ["fr_csv", "gvi_csv", "nbrev_csv", "harmonics_csv", "hub_loads_csv",
                 "population_csv", "band_csv", "table_csv", "records_csv"]


def prepare(tmp_path, outputs, kind):
    write_small, write_big, ext = outputs[kind]
    path = tmp_path / f"out{ext}"
    write_small(path)
    return path, path.read_bytes(), write_big


def assert_intact(path, before):
    """The previous file is byte for byte what it was, and nothing else is in the folder."""
    assert path.read_bytes() == before
    assert sorted(p.name for p in path.parent.iterdir()) == [path.name]


@contextlib.contextmanager
def file_size_limit(n_bytes):
    """Writes beyond ``n_bytes`` into any file fail with EFBIG, as on a full disk."""
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    old = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (n_bytes, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        signal.signal(signal.SIGXFSZ, old)


def enospc(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def eacces(*args, **kwargs):
    raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))


def _quiet_child():
    """In a forked child: no fault-handler dump or messages on the test's stderr."""
    import faulthandler

    faulthandler.disable()
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 2)
    os.close(null)


# -- disk full ----------------------------------------------------------------------------
# the fr_hdf5 disk-full case also runs in a child process below, where a crash of libhdf5
# after a failed flush would not take the test run with it
@pytest.mark.parametrize("kind", [k for k in FILE_KINDS if k != "fr_hdf5"])
def test_disk_full_in_the_middle_of_a_write(tmp_path, outputs, kind):
    path, before, write_big = prepare(tmp_path, outputs, kind)
    with pytest.raises(OSError, match=rf"cannot write '{path}': File too large") as info:
        with file_size_limit(4096):
            write_big(path)
    assert info.value.errno == errno.EFBIG
    assert_intact(path, before)


def test_disk_full_while_libhdf5_writes_is_survived_in_a_child_process(tmp_path, outputs):
    # run the fault in a fork, collect garbage there (libhdf5 retried failed flushes then,
    # when it wrote to disk itself) and check the outcome
    path, before, write_big = prepare(tmp_path, outputs, "fr_hdf5")
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - child
        message = b"returned"
        _quiet_child()
        try:
            with file_size_limit(4096):
                try:
                    write_big(path)
                except BaseException as exc:
                    message = f"{type(exc).__name__}: {exc}".encode()[:2000]
                gc.collect()
            os.write(w, message)
        finally:
            os._exit(0)
    os.close(w)
    _, status = os.waitpid(pid, 0)
    with os.fdopen(r, "rb") as fh:
        message = fh.read().decode()
    assert os.waitstatus_to_exitcode(status) == 0, "the writing process crashed"
    assert message != "returned", "a failed write must raise"
    assert "File too large" in message
    assert_intact(path, before)


@pytest.mark.parametrize("kind", FILE_KINDS)
def test_disk_full_at_the_flush_to_disk(tmp_path, outputs, kind, monkeypatch):
    path, before, write_big = prepare(tmp_path, outputs, kind)
    monkeypatch.setattr(masst.io.atomic, "_fsync", enospc)
    with pytest.raises(OSError, match=rf"cannot write '{path}': No space left on device"):
        write_big(path)
    assert_intact(path, before)


# -- permission denied --------------------------------------------------------------------
@pytest.mark.parametrize("kind", FILE_KINDS)
def test_permission_denied_leaves_the_previous_file(tmp_path, outputs, kind, monkeypatch):
    path, before, write_big = prepare(tmp_path, outputs, kind)
    if ROOT:  # chmod does not stop root: refuse the temporary file and the rename instead
        with monkeypatch.context() as m:
            m.setattr("tempfile.mkstemp", eacces)
            with pytest.raises(PermissionError, match=rf"cannot write '{path}': Permission"):
                write_big(path)
        assert_intact(path, before)
        with monkeypatch.context() as m:
            m.setattr(os, "replace", eacces)
            with pytest.raises(PermissionError, match=rf"cannot write '{path}': Permission"):
                write_big(path)
    else:  # pragma: no cover - depends on the user running the tests
        os.chmod(tmp_path, 0o555)
        try:
            with pytest.raises(PermissionError, match=rf"cannot write '{path}'"):
                write_big(path)
        finally:
            os.chmod(tmp_path, 0o755)
    assert_intact(path, before)


# -- interrupted writes -------------------------------------------------------------------
def _interrupt_after(calls):
    state = {"n": 0}

    def hit():
        state["n"] += 1
        if state["n"] > calls:
            raise KeyboardInterrupt
    return hit


@pytest.mark.parametrize("kind", HDF5_KINDS)
def test_interrupt_while_writing_datasets(tmp_path, outputs, kind, monkeypatch):
    import h5py

    path, before, write_big = prepare(tmp_path, outputs, kind)
    # a result record may be one dataset (its JSON text, every array small): interrupted there
    record = kind.split("_hdf5")[0] in ("gvi", "nbrev", "harmonics", "hub_loads", "population")
    hit = _interrupt_after(0 if record else 1)
    original = h5py.Group.create_dataset

    def create_dataset(self, *args, **kwargs):
        hit()
        return original(self, *args, **kwargs)

    monkeypatch.setattr(h5py.Group, "create_dataset", create_dataset)
    with pytest.raises(KeyboardInterrupt):
        write_big(path)
    assert_intact(path, before)


@pytest.mark.parametrize("kind", CSV_ROW_KINDS)
def test_interrupt_while_writing_csv_rows(tmp_path, outputs, kind, monkeypatch):
    path, before, write_big = prepare(tmp_path, outputs, kind)
    hit = _interrupt_after(5)
    original = csv.writer

    class Writer:
        def __init__(self, fh, *args, **kwargs):
            self._w = original(fh, *args, **kwargs)

        def writerow(self, row):
            hit()
            return self._w.writerow(row)

    monkeypatch.setattr(csv, "writer", Writer)
    with pytest.raises(KeyboardInterrupt):
        write_big(path)
    assert_intact(path, before)


def test_interrupt_while_writing_a_mat_file(tmp_path, outputs, monkeypatch):
    import scipy.io

    path, before, write_big = prepare(tmp_path, outputs, "save_mat")

    def half_then_interrupt(file_name, mdict, **kwargs):
        Path(file_name).write_bytes(b"MATLAB 5.0 MAT-file, half written")
        raise KeyboardInterrupt

    monkeypatch.setattr(scipy.io, "savemat", half_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        write_big(path)
    assert_intact(path, before)


# -- reports and the command line ---------------------------------------------------------
@pytest.fixture(scope="module")
def minimal():
    return masst.load_assembly(MINIMAL)


def report_snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(Path(folder).iterdir())}


@pytest.fixture
def previous_report(tmp_path, minimal):
    out = tmp_path / "report"
    write_report(run_analyses(minimal), out)
    return out, report_snapshot(out)


def assert_report_intact(out, snapshot):
    assert report_snapshot(out) == snapshot
    assert sorted(p.name for p in out.parent.iterdir()) == [out.name]


def test_report_interrupted_in_the_middle(previous_report, minimal, monkeypatch):
    out, snap = previous_report
    import masst.analyses.modes

    def boom(*args, **kwargs):
        raise KeyboardInterrupt  # after responses.csv, before modes.csv and index.html

    results = run_analyses(minimal)
    monkeypatch.setattr(masst.analyses.modes, "write_csv", boom)
    with pytest.raises(KeyboardInterrupt):
        write_report(results, out)
    assert_report_intact(out, snap)


def test_report_disk_full_and_permission_denied(previous_report, minimal, monkeypatch):
    out, snap = previous_report
    with monkeypatch.context() as m:
        m.setattr(masst.io.atomic, "_fsync", enospc)
        with pytest.raises(OSError, match="No space left on device"):
            write_report(run_analyses(minimal), out)
    assert_report_intact(out, snap)
    with monkeypatch.context() as m:
        m.setattr("tempfile.mkdtemp", eacces)
        with pytest.raises(PermissionError, match=f"cannot write '{out}'"):
            write_report(run_analyses(minimal), out)
    assert_report_intact(out, snap)


def test_cli_build_and_report_give_one_clear_line(tmp_path, previous_report, monkeypatch,
                                                  capsys):
    model = tmp_path / "model.h5"
    assert main(["-q", "build", str(MINIMAL), "-o", str(model)]) == 0
    before = model.read_bytes()
    out, snap = previous_report
    for fault, code, text in ((enospc, errno.ENOSPC, "No space left on device"),
                              (eacces, errno.EACCES, "Permission denied")):
        with monkeypatch.context() as m:
            m.setattr(masst.io.atomic, "_fsync", fault)
            assert main(["-q", "build", str(MINIMAL), "-o", str(model)]) == 1
            assert main(["-q", "report", str(MINIMAL), "-o", str(out)]) == 1
        err = capsys.readouterr().err.splitlines()
        assert err == [f"masst: error: [Errno {code}] cannot write '{model}': {text}",
                       f"masst: error: [Errno {code}] cannot write '{out / 'responses.csv'}': "
                       f"{text}"]
        assert model.read_bytes() == before and report_snapshot(out) == snap
        assert sorted(p.name for p in tmp_path.iterdir()) == ["model.h5", "report"]


def _killed_while_writing(write, pause_at, monkeypatch):
    """Fork; the child runs ``write`` and stops at ``pause_at`` (module, name); SIGKILL it there."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - child
        _quiet_child()
        try:
            module, name = pause_at
            original = getattr(module, name)

            def pause(*args, **kwargs):
                result = original(*args, **kwargs)
                os.write(w, b"x")  # the output is half written: kill me now
                time.sleep(60)
                return result

            setattr(module, name, pause)
            write()
        finally:
            os._exit(3)
    os.close(w)
    try:
        assert os.read(r, 1) == b"x", "the child did not reach the write"
    finally:
        os.kill(pid, signal.SIGKILL)
        _, status = os.waitpid(pid, 0)
        os.close(r)
    assert os.waitstatus_to_exitcode(status) == -signal.SIGKILL


KILLED_REPORT = """
import os, sys, time
import masst.analyses.responses as responses
from masst.cli import main
original = responses.write_csv
def pause(*args, **kwargs):
    original(*args, **kwargs)
    print("writing", flush=True)  # responses.csv is in the temporary folder: kill me now
    time.sleep(60)
responses.write_csv = pause
main(["-q", "report", sys.argv[1], "-o", sys.argv[2]])
"""


def test_sigkill_while_writing_a_report(previous_report, minimal):
    # a real subprocess: numba's OpenMP layer forbids parallel kernels in a forked child
    import subprocess
    import sys

    out, snap = previous_report
    env = dict(os.environ, PYTHONPATH=str(Path(masst.__file__).parents[1]))
    proc = subprocess.Popen([sys.executable, "-c", KILLED_REPORT, str(MINIMAL), str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    try:
        line = proc.stdout.readline()
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
        proc.stdout.close()
        err = proc.stderr.read().decode()
        proc.stderr.close()
    assert line == b"writing\n", err
    assert proc.returncode == -signal.SIGKILL
    # an existing report is written in a hidden temporary inside it, then its files moved in
    left = [p.name for p in out.iterdir() if p.name not in snap]
    assert len(left) == 1 and left[0].startswith(".masst-tmp.")  # hidden, and only that
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == snap  # untouched
    assert sorted(p.name for p in out.parent.iterdir()) == ["report"]
    # the next write of the same report removes the dead writer's temporary
    write_report(run_analyses(minimal), out)
    assert sorted(p.name for p in out.parent.iterdir()) == ["report"]
    assert report_snapshot(out).keys() == snap.keys()


def test_sigkill_while_saving_a_model(tmp_path, outputs, monkeypatch):
    path, before, write_big = prepare(tmp_path, outputs, "save")
    # killed after the temporary file is complete and flushed, before the rename
    _killed_while_writing(lambda: write_big(path), (masst.io.atomic, "_fsync"), monkeypatch)
    assert path.read_bytes() == before
    left = [p.name for p in tmp_path.iterdir() if p.name != path.name]
    assert len(left) == 1 and left[0].startswith(".out.h5.")
    masst.save(System.gain(2.0), path)  # the next save cleans up
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.h5"]
    assert masst.load(path).D[0, 0] == 2.0


# -- files MASST-py did not write ----------------------------------------------------------
@pytest.mark.parametrize("kind", FILE_KINDS)
def test_a_file_masst_did_not_write_is_never_replaced(tmp_path, outputs, kind):
    from masst.io.outputs import OutputExistsError

    write_small, write_big, ext = outputs[kind]
    foreign = tmp_path / f"notes{ext}"
    foreign.write_bytes(b"someone else's data\n")
    with pytest.raises(OutputExistsError, match=f"notes{ext}"):
        write_big(foreign)
    assert_intact(foreign, b"someone else's data\n")
    own = tmp_path / f"own{ext}"
    write_small(own)
    write_big(own)          # a file MASST-py wrote is replaced
    assert own.read_bytes() != b"" and written_by_masst(own)
