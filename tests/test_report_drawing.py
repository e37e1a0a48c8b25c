"""The report's figures drawn in a worker process: the same page as drawn here, failures
raised here, nothing half written and no worker left behind."""

from __future__ import annotations

import operator
import os
import re
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import masst
from masst.analyses import run_analyses
from masst.report.drawing import FigureJob, FigureWorkerError, SerialDrawer, WorkerDrawer, figure_drawer
from masst.report.html import write_report

REFERENCE = masst.assemblies_dir() / "reference_helicopter.yaml"


def _page(folder) -> str:
    """index.html without its time stamp (to the minute)."""
    return re.sub(r"\d{4}-\d\d-\d\d \d\d:\d\d UTC", "T", (folder / "index.html").read_text())


def _files(folder) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.name != "index.html"}


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (exited, not yet reaped by its parent) is gone for our purpose
    with open(f"/proc/{pid}/stat") as fh:
        return fh.read().rsplit(")", 1)[1].split()[0] != "Z"


def _wait_gone(pid: int, within_s: float = 60.0) -> bool:
    end = time.monotonic() + within_s
    while time.monotonic() < end:
        if not _alive(pid):
            return True
        time.sleep(0.05)
    return False


@pytest.fixture(autouse=True)
def two_cpus(monkeypatch):
    """The worker is used on two or more CPUs: have two, whatever this machine has."""
    monkeypatch.setattr(os, "cpu_count", lambda: 2)


@pytest.fixture(scope="module")
def results():
    return run_analyses(masst.load_assembly(REFERENCE))


def test_worker_and_serial_pages_are_identical(results, tmp_path):
    """Every figure of the reference report (GVI, Bode, critical gear ratios, Nyquist,
    root locus) drawn by the worker, its figures started as each analysis finishes (as
    ``masst report`` does), gives the page drawn here byte for byte, and the same CSV
    and HDF5 files."""
    serial, worker = tmp_path / "serial", tmp_path / "worker"
    write_report(results, serial)
    with figure_drawer() as drawer:
        assert isinstance(drawer, WorkerDrawer)
        drawer.preload("masst.report.loop_plots", "masst.stability.plots")
        for a, result in results.items():   # what run_analyses(on_result=...) calls
            drawer.start(a, result, results.assembly)
        write_report(results, worker, drawer=drawer)
    page = _page(worker)
    assert page == _page(serial) and page.count("data:image/png;base64,") == 7
    assert _files(worker).keys() == _files(serial).keys()
    for name in ("gvi.csv", "stability.csv", "responses.csv"):
        assert _files(worker)[name] == _files(serial)[name], name
    assert drawer._proc.returncode == 0


def test_a_figure_failing_in_the_worker_raises_here_and_writes_nothing(results, tmp_path,
                                                                       monkeypatch):
    """The worker's exception comes back with its type, message and the worker's
    traceback; the previous report stays as it was and no temporary is left."""
    out = tmp_path / "report"
    write_report(results, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    import masst.analyses.gvi as gvi

    real = gvi.figure_jobs
    monkeypatch.setattr(gvi, "figure_jobs", lambda run, asm=None: real(run, asm) + [
        FigureJob(operator.truediv, (1.0, 0.0), "a figure that fails")])
    with figure_drawer() as drawer:
        with pytest.raises(ZeroDivisionError, match="float division by zero") as info:
            write_report(results, out, drawer=drawer)
    assert any("in the figure worker process" in n for n in info.value.__notes__)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]
    assert drawer._proc.returncode is not None


def test_a_worker_that_stops_fails_every_figure_not_drawn_and_none_hangs():
    """The worker process exits in the middle of the jobs (here one job ends it): that
    figure and every later one raise FigureWorkerError naming them; the figures drawn
    before are kept; new jobs fail at once."""
    job = FigureJob(masst.report.plots.critical_gear_ratio_figure, ("loop", ["a"], [2.0], [1.0]),
                    "bars")
    with pytest.raises(FigureWorkerError, match="stopped"):
        with figure_drawer() as drawer:
            first = drawer.submit(job)
            dies = drawer.submit(FigureJob(os._exit, (3,), "the last figure"))
            after = drawer.submit(job)
            assert first.result(timeout=120) == job.png()
            with pytest.raises(FigureWorkerError, match=r"exit status 3.*'the last figure'"):
                dies.result(timeout=120)
            with pytest.raises(FigureWorkerError, match="'bars' was not drawn"):
                after.result(timeout=120)
            drawer.submit(job).result(timeout=120)
    assert drawer._proc.returncode == 3


def test_an_interrupt_here_stops_the_worker_at_once(tmp_path):
    """Ctrl-C (or any exception) while the worker draws: the worker is stopped and
    reaped before the exception goes on."""
    with pytest.raises(KeyboardInterrupt):
        with figure_drawer() as drawer:
            drawer.submit(FigureJob(time.sleep, (60,), "a long figure"))
            raise KeyboardInterrupt
    assert drawer._proc.returncode == -signal.SIGKILL


def test_the_worker_exits_when_its_parent_is_killed(tmp_path):
    """A parent killed outright (SIGKILL: no clean-up runs) leaves no worker behind: the
    worker sees the end of its input and exits."""
    script = textwrap.dedent("""
        import os, signal, sys
        from masst.report.drawing import WorkerDrawer
        drawer = WorkerDrawer()
        print(drawer._proc.pid, flush=True)
        sys.stdin.read(1)
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    parent = subprocess.Popen([sys.executable, "-c", script], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True)
    worker = int(parent.stdout.readline())
    assert _alive(worker)
    parent.communicate("x", timeout=120)
    assert parent.returncode == -signal.SIGKILL
    assert _wait_gone(worker), "the worker outlived its parent"


def test_the_worker_preloads_the_modules_named_and_says_when_it_cannot(capfd):
    """``preload`` imports the modules in the worker before the next job (the root-locus
    figure's masst.stability while the worker would wait); a module that cannot be
    imported is reported on standard error and the worker goes on."""
    from masst.report import drawing

    names = ("masst.report.loop_plots", "masst.stability.plots")
    with figure_drawer() as drawer:
        assert drawer.submit(FigureJob(drawing._imported, names)).result(timeout=120) == \
            [False, False]
        drawer.preload(*names)
        drawer.preload("masst.no_such_module")
        assert drawer.submit(FigureJob(drawing._imported, names)).result(timeout=120) == \
            [True, True]
    assert "preloading failed: ModuleNotFoundError: No module named 'masst.no_such_module'" \
        in capfd.readouterr().err


def test_serial_drawer_raises_where_the_figure_is_asked_for():
    drawer = SerialDrawer()
    future = drawer.submit(FigureJob(operator.truediv, (1.0, 0.0), "fails"))
    with pytest.raises(ZeroDivisionError):
        future.result()


def test_cli_report_serial_and_in_a_worker_give_the_same_page(tmp_path):
    """``masst report`` (figures in a worker) and ``masst report --serial`` on an assembly
    with a modes sweep and a Bode plot (no GVI)."""
    from masst.cli import main

    ground = masst.assemblies_dir() / "ground_resonance.yaml"
    assert main(["-q", "report", str(ground), "-o", str(tmp_path / "w")]) == 0
    assert main(["-q", "report", str(ground), "-o", str(tmp_path / "s"), "--serial"]) == 0
    assert _page(tmp_path / "w") == _page(tmp_path / "s")
    assert _page(tmp_path / "w").count("data:image/png;base64,") >= 2
