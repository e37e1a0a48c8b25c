"""Throughput of ``masst batch`` on the reference helicopter, as a ratio to its bare sweep.

The study: the built-in reference helicopter (``assemblies/reference_helicopter.yaml``)
over cushion stiffness x seat damping x pilot (``--cases`` of them, taken from a
4 x 3 x 2 factorial, repeated with finer grids if more are asked for). The pilot is the
``feedthrough`` option of the collective inceptor (Mayo mesomorphic or ectomorphic), swept
by an option axis. No stability, no reports (as the issue's figure). Each case is the GVI
analysis as ``masst gvi`` runs it: the 603-frequency sweep, the indices, N_b/rev, the hub
loads and the 7-speed operating band (a rebuild at each rotor speed).

Printed, all measured in the same run:

- the sweeps of the reference model on its GVI grid, one input: ``masst.frequency_response``
  (the unit; the goal is a per-case wall time of at most 3 times it), python-control's
  ``StateSpace.__call__`` (slycot TB05AD) and a per-frequency ``scipy.linalg.solve``;
- per configuration (threads with 1 and 2 workers; processes with 2 with ``--processes``):
  wall time, cases per minute, per-case wall time (wall / cases), its ratio to each sweep,
  the process CPU time per case, and the chunking (cases per Dask task);
- the share of the wall time that Dask's scheduling takes: the same number of tasks,
  doing nothing, through the same scheduler, over the study's wall time (the goal: under
  5 %);
- the load average before and after (the machine this was written on is shared: 2 cores,
  several jobs; quote the ratios, and repeat with ``--rounds``).

Every configuration writes the same numbers (the tests check this bit for bit); only the
time differs.

Run: ``python benchmarks/batch_throughput.py [--cases 24] [--repeat 5] [--rounds 1]
[--processes]``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

import masst
from masst.analyses import gvi_sweep
from masst.batch.runner import LOG, run_study
from masst.batch.study import load_study

STUDY = """masst_study: 1
name: reference_throughput
assembly: reference
design: list
stability: false
case_reports: false
axes:
  k: {{parameter: cushion_stiffness, unit: kN/m}}
  c: {{parameter: seat_damping, unit: N*s/m}}
  pilot: {{component: collective, option: feedthrough}}
cases:
{cases}
"""


def _cases(n: int) -> str:
    cs = np.linspace(400.0, 1200.0, 3)
    pilots = ["mayo/mesomorphic", "mayo/ectomorphic"]
    rows, refine = [], 1
    while len(rows) < n:
        for k in np.linspace(20.0, 60.0, 4 * refine):
            for c in cs:
                for p in pilots:
                    rows.append(f"  - {{k: {float(k)!r}, c: {float(c)!r}, pilot: {p}}}")
        rows = list(dict.fromkeys(rows))
        refine += 1
    return "\n".join(rows[:n])


def _sweeps(repeat: int) -> dict[str, float]:
    """Median wall times of the reference model's GVI sweep: masst and its peers."""
    import control
    import scipy.linalg

    asm = masst.load_assembly("reference")
    model = asm.build()
    freq, inp = gvi_sweep(asm)
    one = model.select(inputs=[inp])
    A, B, C, D = one.A, one.B, one.C, one.D
    ss = control.ss(A, B, C, D)
    s = 2j * np.pi * freq
    eye = np.eye(A.shape[0])

    def scipy_solve():
        return [C @ scipy.linalg.solve(x * eye - A, B) + D for x in s]

    runs = {"masst.frequency_response": lambda: masst.frequency_response(model, freq,
                                                                         inputs=[inp]),
            "python-control (slycot)": lambda: ss(s),
            "scipy.linalg.solve per frequency": scipy_solve}
    out = {}
    from threadpoolctl import threadpool_limits

    for name, run in runs.items():
        # the peers on one BLAS thread too (as masst's sweep and the batch workers run):
        # spinning OpenBLAS threads made the per-frequency solves 100x slower under load
        with threadpool_limits(1, user_api="blas"):
            run()   # numba caches loaded, slycot imported
            times = []
            for _ in range(repeat if name.startswith("masst") else max(1, repeat // 3)):
                t0 = time.perf_counter()
                run()
                times.append(time.perf_counter() - t0)
        out[name] = statistics.median(times)
    return out


def _scheduling_seconds(n_tasks: int, workers: int, processes: bool) -> float:
    """Wall time of ``n_tasks`` tasks doing nothing through the study's scheduler."""
    import dask

    tasks = [dask.delayed(_nothing, pure=False)(i) for i in range(n_tasks)]
    if processes:
        dask.compute(*tasks[:workers], scheduler="processes", num_workers=workers)  # warm
        t0 = time.perf_counter()
        dask.compute(*tasks, scheduler="processes", num_workers=workers)
        return time.perf_counter() - t0
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(workers) as pool:
        t0 = time.perf_counter()
        dask.compute(*tasks, scheduler="threads", pool=pool)
        return time.perf_counter() - t0


def _nothing(i):
    return [(str(i), "done")]


def _log_seconds(out: Path) -> float:
    """Time from the first case's start to the last case's end (the attempt log)."""
    times = [float(line.split()[0]) for line in (out / LOG).read_text().splitlines()]
    return max(times) - min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=24)
    ap.add_argument("--repeat", type=int, default=5, help="repeats of the bare sweep")
    ap.add_argument("--rounds", type=int, default=1, help="repeats of every configuration")
    ap.add_argument("--processes", action="store_true", help="also local processes x 2")
    args = ap.parse_args()
    print(f"{platform.node()}: {os.cpu_count()} CPUs, load average "
          f"{os.getloadavg()[0]:.1f}; {args.cases} cases of the reference helicopter")
    sweeps = _sweeps(args.repeat)
    unit = sweeps["masst.frequency_response"]
    for name, sec in sweeps.items():
        print(f"  sweep of the reference model, 603 frequencies, {name}: {1e3 * sec:.1f} ms"
              + (" (the unit)" if sec is unit else f" ({sec / unit:.1f}x the unit)"))
    configs = [("threads", 1, False), ("threads", 2, False)]
    if args.processes:
        configs.append(("processes", 2, True))
    peers = [n for n in sweeps if not n.startswith("masst")]
    print(f"{'configuration':14s} {'workers':>7s} {'cases/task':>10s} {'wall s':>8s} "
          f"{'cases/min':>10s} {'ms/case':>9s} {'x sweep':>8s} "
          + " ".join(f"{'x ' + n.split()[0]:>16s}" for n in peers)
          + f" {'CPU ms/case':>11s} {'scheduling':>11s}")
    tmp = Path(tempfile.mkdtemp(prefix="masst-batch-bench-"))
    try:
        for rnd in range(args.rounds):
            for name, workers, processes in configs:
                f = tmp / f"{name}-{workers}-{rnd}.yaml"
                f.write_text(STUDY.format(cases=_cases(args.cases)))
                study = load_study(f)
                out = tmp / f"{name}-{workers}-{rnd}"
                size = min(16, max(1, math.ceil(len(study.cases) / (4 * workers))))  # default
                t0, c0 = time.perf_counter(), time.process_time()
                res = run_study(study, out, workers=workers, processes=processes,
                                report=False)
                wall, cpu = time.perf_counter() - t0, time.process_time() - c0
                assert not res.failed, res.failed
                n = len(res.computed)
                n_tasks = math.ceil(n / size)
                share = _scheduling_seconds(n_tasks, workers, processes) / wall
                per_case = wall / n
                cpu_note = f"{1e3 * cpu / n:11.1f}" if not processes else f"{'(workers)':>11s}"
                print(f"{name:14s} {workers:7d} {size:10d} {wall:8.2f} {60 * n / wall:10.1f} "
                      f"{1e3 * per_case:9.1f} {per_case / unit:8.2f} "
                      + " ".join(f"{per_case / sweeps[p]:16.2f}" for p in peers)
                      + f" {cpu_note} {100 * share:10.2f}%")
                print(f"{'':14s} (cases computed for {_log_seconds(out):.2f} s of the wall "
                      f"time)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"load average at the end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
