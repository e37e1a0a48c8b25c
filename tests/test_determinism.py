"""Determinism: the same inputs give bit-identical files across runs and thread counts.

The command line builds, sweeps and reports in two fresh processes, one with numba
and OpenBLAS limited to 1 thread and one with 2 (``NUMBA_NUM_THREADS``,
``OPENBLAS_NUM_THREADS``, ``OMP_NUM_THREADS``), and once more in this test process.
Every output file must be byte for byte the same: CSV numbers are written with
``repr`` (17 significant digits), and MASST-py's HDF5 files hold no time stamps
(``masst.io.h5safe.write_h5`` builds them in memory; the seal is a digest of the
contents). The documented exceptions (docs/guarantees.md, section 5): the time stamp
of a report's ``index.html`` (to the minute) and the ``file_id``/``created_utc``
attributes of model-family files, which identify one write on purpose.
"""

import contextlib
import os
import re
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

import masst
from masst.cli import main

REPO = Path(masst.__file__).resolve().parents[1]
GROUND = str(masst.assemblies_dir() / "ground_resonance.yaml")
COMMANDS = [
    ["build", "reference", "-o", "model.h5"],
    ["build", "reference", "-o", "model.mat"],
    ["sweep", "reference", "-o", "sweep.csv"],
    ["sweep", "reference", "-o", "sweep.h5"],
    ["gvi", "reference", "-o", "gvi.csv"],
    ["report", GROUND, "-o", "report"],
]
OUTPUTS = ["model.h5", "model.mat", "sweep.csv", "sweep.h5", "gvi.csv", "report/index.html",
           "report/modes.csv", "report/modes_sweep.csv", "report/report.h5",
           "report/responses.csv"]
DRIVER = f"""
import sys
from masst.cli import main
for argv in {COMMANDS!r}:
    if main(["-q"] + argv):
        sys.exit(f"masst {{argv}} failed")
"""
STAMP = re.compile(rb"\d{4}-\d\d-\d\d \d\d:\d\d UTC")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    for threads in ("1", "2"):
        d = tmp_path_factory.mktemp(f"threads{threads}")
        env = dict(os.environ, PYTHONPATH=str(REPO), NUMBA_NUM_THREADS=threads,
                   OPENBLAS_NUM_THREADS=threads, OMP_NUM_THREADS=threads,
                   MKL_NUM_THREADS=threads)
        done = subprocess.run([sys.executable, "-c", DRIVER], cwd=d, env=env,
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-2000:]
        out[f"threads={threads}"] = d
    d = tmp_path_factory.mktemp("in_process")
    with contextlib.chdir(d):
        for argv in COMMANDS:
            assert main(["-q"] + argv) == 0
    out["this process"] = d
    return out


def _bytes(path: Path) -> bytes:
    data = path.read_bytes()
    # documented exception: the report's time stamp
    return STAMP.sub(b"<time>", data) if path.name == "index.html" else data


def _exact(value):
    """A comparable image of an HDF5 value: raw bytes of numbers, the strings themselves."""
    value = np.asarray(value)
    if value.dtype.kind == "O":
        return repr(value.tolist())
    return (value.dtype.str, value.shape, value.tobytes())


def _h5_contents(path: Path) -> dict:
    items = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            items[name + "@attrs"] = {k: _exact(v) for k, v in obj.attrs.items()}
            if isinstance(obj, h5py.Dataset):
                items[name] = _exact(obj[()])
        items["@attrs"] = {k: _exact(v) for k, v in f.attrs.items()}
        f.visititems(visit)
    return items


@pytest.mark.parametrize("name", OUTPUTS)
def test_outputs_are_bit_identical_across_thread_counts_and_runs(runs, name):
    ref_label, ref_dir = next(iter(runs.items()))
    ref = ref_dir / name
    if name.endswith(".h5"):  # contents first: a clearer failure than a byte offset
        want = _h5_contents(ref)
        for label, d in runs.items():
            assert _h5_contents(d / name) == want, f"{name}: {label} differs from {ref_label}"
    for label, d in runs.items():
        assert _bytes(d / name) == _bytes(ref), f"{name}: {label} differs from {ref_label}"


def test_csv_numbers_round_trip_exactly(runs):
    # the numbers written are the numbers computed: repr() of a float reads back exactly
    d = runs["this process"]
    rows = np.loadtxt(d / "sweep.csv", delimiter=",", skiprows=1)
    with h5py.File(d / "sweep.h5", "r") as f:
        np.testing.assert_array_equal(rows[:, 0], f["freq_hz"][()])
        stored = f["response"][()]
    np.testing.assert_array_equal(rows[:, 1::2].T, stored.reshape(-1, rows.shape[0]).real)
    np.testing.assert_array_equal(rows[:, 2::2].T, stored.reshape(-1, rows.shape[0]).imag)


def test_family_files_differ_only_in_their_write_identity(tmp_path):
    from masst import System
    from masst.trim import ModelFamily, save_family

    g = [System.gain(k, inputs=["u"], outputs=["y"]) for k in (1.0, 2.0)]
    fam = ModelFamily.from_grid([("V", "m/s")], [[0.0, 10.0]], g, name="g")
    a, b = save_family(fam, tmp_path / "a.h5"), save_family(fam, tmp_path / "b.h5")
    ca, cb = _h5_contents(a), _h5_contents(b)
    for c in (ca, cb):
        for key in ("file_id", "created_utc"):  # documented: one value per write
            c["@attrs"].pop(key)
    assert ca == cb
    assert a.read_bytes() != b.read_bytes()


def _blas_threads() -> set[int]:
    from threadpoolctl import threadpool_info

    return {lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}


def test_the_build_runs_blas_on_one_thread(monkeypatch):
    # an OpenBLAS product shared between threads rounds with their number (under the
    # Nehalem kernels the reference helicopter's output matrix differed in 4 entries
    # between 1 and 2 threads): the build must compute on one thread whatever was set
    import importlib

    from threadpoolctl import threadpool_limits

    model = importlib.import_module("masst.assembly.model")
    seen = []
    real = model.interconnect

    def spy(*args, **kwargs):
        seen.append(_blas_threads())
        return real(*args, **kwargs)

    monkeypatch.setattr(model, "interconnect", spy)
    with threadpool_limits(limits=2, user_api="blas"):
        masst.load_assembly(GROUND).build()
        assert _blas_threads() == {2}   # restored
    assert seen == [{1}]


def test_the_origin_check_of_unstable_poles_runs_blas_on_one_thread(monkeypatch):
    # the eigenvectors of at_origin (called for every growing-looking pole near 0 of
    # every built model): two contending OpenBLAS threads took ~1 s for 131 states on
    # a busy machine, and the mask must not depend on the thread count
    import scipy.linalg
    from threadpoolctl import threadpool_limits

    seen = []
    real = scipy.linalg.eig

    def spy(*args, **kwargs):
        seen.append(_blas_threads())
        return real(*args, **kwargs)

    monkeypatch.setattr(scipy.linalg, "eig", spy)
    # a rigid-body Jordan pair at 0 split by a 1e-14 stiffness, beside a stiff mode
    A = np.zeros((4, 4))
    A[0, 1], A[1, 0], A[1, 1], A[2, 3], A[3, 2] = 1.0, -1e6, -10.0, 1.0, 1e-14
    system = masst.System(A, np.ones((4, 1)), np.ones((1, 4)), np.zeros((1, 1)))
    with threadpool_limits(limits=2, user_api="blas"):
        assert system.unstable_poles().size == 0   # the split pair is neutral
        assert _blas_threads() == {2}   # restored
    assert seen == [{1}]


def test_single_blas_thread_holds_until_the_last_of_several_threads_leaves(monkeypatch):
    # the limit is process-wide: a save/restore per entry would let one thread's exit
    # restore the threads under another thread still computing. A recording controller
    # stands for threadpoolctl's (OpenBLAS itself ignores a limit set from a thread
    # other than the main one once the main thread has set one, so its counts cannot
    # show the logic from a worker thread)
    import threading

    from masst.core import blas

    calls = []

    class Limiter:
        def restore_original_limits(self):
            calls.append("restore")

    class Controller:
        def limit(self, limits, user_api):
            calls.append(("limit", limits, user_api))
            return Limiter()

    monkeypatch.setattr(blas, "_controller", lambda: Controller())
    entered, release_first, first_left = threading.Event(), threading.Event(), threading.Event()

    def first():
        with blas.single_blas_thread():
            entered.set()
            release_first.wait(10)
        first_left.set()

    worker = threading.Thread(target=first)
    worker.start()
    assert entered.wait(10)
    with blas.single_blas_thread():
        release_first.set()
        assert first_left.wait(10)
        with blas.single_blas_thread():
            pass
        assert calls == [("limit", 1, "blas")]   # nothing restored while one is inside
    worker.join(10)
    assert calls == [("limit", 1, "blas"), "restore"]
    with blas.single_blas_thread(active=False):
        pass
    with pytest.raises(KeyError), blas.single_blas_thread():
        raise KeyError("restored on an exception too")
    assert calls[2:] == [("limit", 1, "blas"), "restore"]
