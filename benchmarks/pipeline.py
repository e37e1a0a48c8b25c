"""End-to-end pipeline timings on the reference helicopter, as ratios to its GVI sweep.

Steps (the built-in reference helicopter, ``assemblies/reference_helicopter.yaml``):

- ``load``: parse and validate the assembly file;
- ``build (first)``: the first ``asm.build()`` of the process; ``build (later)``: a later
  one (every component rebuilt);
- ``prepare + first build``, ``rebuild (cushion stiffness)``, ``rebuild (rotor speed)``:
  a prepared assembly built, then rebuilt with one new parameter value (only the
  components it reaches; only where the tree has prepared assemblies);
- ``gvi (nominal point)``: GVI sweep and indices of the built model at its nominal rotor
  speed, without the operating band (the unit of the ratios);
- ``frequency_response (bare sweep)``: the sweep alone on the 603 frequencies;
- ``run_gvi with band (first)``, ``(later)``: what ``masst gvi`` computes (build, GVI,
  hub loads, the 97-103 % rotor-speed band), first in the process and again;
  ``gvi_of_model with band``: the built model's GVI with the band, and ``operating band
  alone`` its difference to the nominal point;
- ``stability``: the collective-bounce study (6 pilots x 4 gear ratios + 6 critical
  gear ratios), best of two, and its ``[CPU]`` time (all threads of the process);
- ``batch``: cushion stiffness x seat damping x cushion damping cases, threads, 2
  workers, no stability (cases per minute, and the per-case wall time as a ratio to the
  bare sweep; the reference helicopter's pilot BDFT is now an option of its collective
  inceptor, not a component a study axis can swap);
- ``report page (write_report)``: what ``masst report`` adds to the analyses it runs
  (the page with its figures, the CSV and HDF5 files), on results already computed, and
  its ``[CPU]`` time;
- whole processes: ``masst --help``, ``validate reference``, ``gvi reference``,
  ``stability reference``, ``report reference -o DIR`` (its figures drawn by a worker
  process while the analyses run) and, where the tree has that worker, ``report
  reference -o DIR --serial`` (the figures drawn afterwards in the one process): wall
  time, and the processes' CPU time (user + system, the worker's included; ``[CPU]``
  rows), which a loaded machine stretches less.

With ``--baseline REV`` the same measurements run on the source tree of git revision
``REV`` (extracted to a temporary folder), interleaved with the current tree, so that
both are measured on the same machine at the same load: quote the ratios. The machine
this was written on is shared (2 cores, several jobs), so absolute figures move. Both
trees are byte-compiled first (as an installed package is), so the first-time rows and
the whole processes do not include compiling the package's sources.

Run: ``python benchmarks/pipeline.py [--baseline REV] [--repeat 5] [--cases 48]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_CLI = "import sys; from masst.cli import main; sys.exit(main(sys.argv[1:]))"

STUDY = """masst_study: 1
name: pipeline_benchmark
assembly: reference
design: list
stability: false
case_reports: false
axes:
  k: {{parameter: cushion_stiffness, unit: kN/m}}
  c: {{parameter: seat_damping, unit: N*s/m}}
  cc: {{parameter: cushion_damping, unit: N*s/m}}
cases:
{cases}
"""


def _cases(n: int) -> str:
    import numpy as np

    pilots = [300.0, 600.0]   # cushion damping (N s/m)
    rows = []
    refine = 1
    while len(rows) < n:
        for k in np.linspace(20.0, 60.0, 4 * refine):
            for c in np.linspace(400.0, 1200.0, 3):
                for p in pilots:
                    rows.append(f"  - {{k: {float(k)!r}, c: {float(c)!r}, cc: {p!r}}}")
        rows = list(dict.fromkeys(rows))
        refine += 1
    return "\n".join(rows[:n])


def _median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _timed(fn) -> tuple[float, float]:
    """(wall, CPU) seconds of one call; the CPU time of every thread of this process."""
    t0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - t0, time.process_time() - c0


def _run_study_fn():
    import masst

    if (Path(masst.__file__).parent / "batch").is_dir():
        from masst.batch import load_study, run_study
    else:   # trees before the batch package
        from masst.report.batch import run_study
        from masst.report.study import load_study
    return load_study, run_study


def _nominal_point(asm):
    """The assembly without its operating rotor-speed band (None when it has none)."""
    import dataclasses

    nb = asm.analysis.nb_rev
    if nb is None or getattr(nb, "speed_range_pct", None) is None:
        return None
    analysis = dataclasses.replace(asm.analysis,
                                   nb_rev=dataclasses.replace(nb, speed_range_pct=None))
    return dataclasses.replace(asm, analysis=analysis)


def measure(repeat: int, cases: int) -> dict:
    """In-process step timings of the importable ``masst`` (run in a child process)."""
    import masst

    # the tree's own modules only (an editable install elsewhere could supply the rest)
    if (Path(masst.__file__).parent / "analyses").is_dir():
        from masst import analyses as analysis
    else:   # trees before the analyses package
        from masst import analysis

    path = masst.assemblies_dir() / "reference_helicopter.yaml"
    out = {}
    t0 = time.perf_counter()
    asm = masst.load_assembly(path)
    out["load"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    model = asm.build()
    out["build (first)"] = time.perf_counter() - t0
    out["build (later)"] = _median_time(asm.build, repeat)
    prepare = None
    if (Path(masst.__file__).parent / "assembly" / "prepared.py").is_file():
        from masst.assembly.prepared import PreparedAssembly as prepare
    if prepare is not None:
        t0 = time.perf_counter()
        prep = prepare(asm)
        prep.build()
        out["prepare + first build"] = time.perf_counter() - t0
        values = iter([20e3 + 1e3 * i for i in range(1000)])
        out["rebuild (cushion stiffness)"] = _median_time(
            lambda: prep.build(cushion_stiffness=next(values)), repeat)
        omega = asm.parameters["rotor_speed"].value
        speeds = iter([omega * (0.95 + 1e-3 * i) for i in range(1000)])
        out["rebuild (rotor speed)"] = _median_time(
            lambda: prep.build(rotor_speed=next(speeds)), repeat)
    nominal = _nominal_point(asm)
    unit_asm = nominal if nominal is not None else asm
    analysis.gvi_of_model(unit_asm, model)   # numba caches loaded
    # the unit of the ratios: the GVI sweep and indices of the built model at its point
    out["gvi (nominal point)"] = _median_time(lambda: analysis.gvi_of_model(unit_asm, model),
                                              repeat)
    freq, gvi_input = analysis.gvi_sweep(asm)
    out["frequency_response (bare sweep)"] = _median_time(
        lambda: masst.frequency_response(model, freq, inputs=[gvi_input]), repeat)
    if nominal is not None:
        # end to end as the CLI runs it, first in the process (every component built,
        # then the band's speeds) and again (what a later analysis of the assembly costs)
        t0 = time.perf_counter()
        analysis.run_gvi(asm)
        out["run_gvi with band (first)"] = time.perf_counter() - t0
        out["run_gvi with band (later)"] = _median_time(lambda: analysis.run_gvi(asm),
                                                        max(1, min(repeat, 3)))
        out["gvi_of_model with band"] = _median_time(lambda: analysis.gvi_of_model(asm, model),
                                                     max(1, min(repeat, 3)))
        out["operating band alone"] = out["gvi_of_model with band"] - \
            out["gvi (nominal point)"]
    runs = [_timed(lambda: analysis.stability_of_model(asm, model))
            for _ in range(max(1, min(repeat, 2)))]
    out["stability"] = min(w for w, _ in runs)
    # the process's CPU time (all threads: the pilots run on two), less stretched by load
    out["stability [CPU]"] = min(c for _, c in runs)
    if hasattr(analysis, "run_analyses"):
        # what masst report adds to the analyses: the page, its figures, CSV and HDF5
        from masst.report.html import write_report

        results = analysis.run_analyses(asm, model=model)
        tmp = Path(tempfile.mkdtemp(prefix="masst-pipeline-report-"))
        try:
            folders = iter(range(1000))
            runs = [_timed(lambda: write_report(results, tmp / f"r{next(folders)}"))
                    for _ in range(max(1, min(repeat, 3)))]
            out["report page (write_report)"] = statistics.median(w for w, _ in runs)
            out["report page [CPU]"] = statistics.median(c for _, c in runs)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    if cases:
        load_study, run_study = _run_study_fn()
        tmp = Path(tempfile.mkdtemp(prefix="masst-pipeline-"))
        try:
            f = tmp / "study.yaml"
            f.write_text(STUDY.format(cases=_cases(cases)))
            study = load_study(f)
            t0 = time.perf_counter()
            res = run_study(study, tmp / "out", workers=2, processes=False, report=False,
                            stability=False)
            wall = time.perf_counter() - t0
            if res.failed:
                raise RuntimeError(f"batch cases failed: {res.failed}")
            out["batch wall"] = wall
            out["batch cases"] = len(res.computed)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    return out


def _cli_times(tree: Path, repeat: int, workdir: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    commands = {"masst --help": ["--help"], "masst validate reference": ["validate", "reference"],
                "masst gvi reference": ["gvi", "reference"],
                "masst stability reference": ["stability", "reference"],
                "masst report reference": ["report", "reference", "-o", "REPORT"]}
    if (tree / "masst" / "report" / "drawing.py").is_file():   # figures in a worker process
        commands["masst report reference --serial"] = ["report", "reference", "-o", "REPORT",
                                                       "--serial"]
    out = {}
    for label, args in commands.items():
        times, cpu = [], []
        for i in range(repeat):
            report = workdir / f"report-{tree.name}-{i}"
            argv = [str(report) if a == "REPORT" else a for a in args]
            c0 = _children_cpu()
            t0 = time.perf_counter()
            proc = subprocess.run([sys.executable, "-c", _CLI, *argv], env=env, cwd=workdir,
                                  capture_output=True, text=True)
            times.append(time.perf_counter() - t0)
            cpu.append(_children_cpu() - c0)
            if proc.returncode != 0:
                raise RuntimeError(f"{label} failed on {tree}: {proc.stderr[-2000:]}")
            shutil.rmtree(report, ignore_errors=True)
        out[label] = statistics.median(times)
        out[label + " [CPU]"] = statistics.median(cpu)
    return out


def _children_cpu() -> float:
    """User + system CPU seconds of the finished child processes (less sensitive to the
    machine's load than wall time: a loaded machine stretches the wall time only)."""
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _child(tree: Path, repeat: int, cases: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    script = str(Path(__file__).resolve())
    proc = subprocess.run([sys.executable, script, "--measure", "--repeat", str(repeat),
                           "--cases", str(cases)], env=env, capture_output=True, text=True,
                          cwd=tree)
    if proc.returncode != 0:
        raise RuntimeError(f"measurement failed on {tree}:\n{proc.stderr[-4000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _extract(rev: str, dest: Path) -> Path:
    tree = dest / f"tree-{rev[:12]}"
    tree.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True,
                             capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive, check=True)
    return tree


def _unit(res: dict) -> float:
    """The unit of the ratios: the nominal-point GVI (a result file of an older version of
    this script has ``gvi_of_model``)."""
    return res.get("gvi (nominal point)", res.get("gvi_of_model"))


def _print(trees: dict[str, dict]) -> None:
    labels = list(trees)
    keys = []
    for r in trees.values():
        keys += [k for k in r if k not in keys and not k.startswith("batch")]
    head = f"{'step':34s}" + "".join(f"{lab + ' s':>16s}{'x GVI':>9s}" for lab in labels)
    if len(labels) == 2:
        head += f"{'new/base':>10s}"
    print(head)
    for k in keys:
        row = f"{k:34s}"
        vals = []
        for lab in labels:
            r = trees[lab]
            if k in r:
                row += f"{r[k]:16.4f}{r[k] / _unit(r):9.2f}"
                vals.append(r[k])
            else:
                row += f"{'-':>16s}{'-':>9s}"
                vals.append(None)
        if len(labels) == 2 and None not in vals:
            row += f"{vals[1] / vals[0]:10.3f}"
        print(row)
    for lab in labels:
        r = trees[lab]
        if "batch wall" in r:
            per_case = r["batch wall"] / r["batch cases"]
            print(f"batch [{lab}]: {r['batch cases']} cases in {r['batch wall']:.2f} s = "
                  f"{60 / per_case:.0f} cases/min; per case {1e3 * per_case:.1f} ms = "
                  f"{per_case / r['frequency_response (bare sweep)']:.1f} x the bare sweep")
        if "masst gvi reference" in r:
            g = r["masst gvi reference"]
            print(f"whole processes [{lab}]: stability/gvi = "
                  f"{r['masst stability reference'] / g:.2f}, report/gvi = "
                  f"{r['masst report reference'] / g:.2f}")
        if "masst gvi reference [CPU]" in r:
            g = r["masst gvi reference [CPU]"]
            print(f"whole processes, CPU time [{lab}]: stability/gvi = "
                  f"{r['masst stability reference [CPU]'] / g:.2f}, report/gvi = "
                  f"{r['masst report reference [CPU]'] / g:.2f}")
        if "masst report reference --serial" in r:
            serial = "masst report reference --serial"
            print(f"report, figures in a worker / --serial [{lab}]: wall "
                  f"{r['masst report reference'] / r[serial]:.2f}, CPU "
                  f"{r['masst report reference [CPU]'] / r[serial + ' [CPU]']:.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", metavar="REV", help="also measure the tree of git revision REV")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cases", type=int, default=48, help="batch cases (0: no batch)")
    ap.add_argument("--no-cli", action="store_true", help="skip the whole-process timings")
    ap.add_argument("--measure", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.measure:
        print(json.dumps(measure(args.repeat, args.cases)))
        return
    tmp = Path(tempfile.mkdtemp(prefix="masst-pipeline-bench-"))
    try:
        trees = {}
        if args.baseline:
            trees["base"] = _extract(args.baseline, tmp)
        trees["new"] = ROOT
        for tree in trees.values():
            # bytecode for both trees, as an installed package has it (pip compiles on
            # install): with PYTHONDONTWRITEBYTECODE set every process would compile the
            # modules it imports, a cost of the development set-up, not of the package
            subprocess.run([sys.executable, "-m", "compileall", "-q", str(tree / "masst")],
                           check=True, capture_output=True)
        print(f"{platform.node()}: {os.cpu_count()} CPUs, load average "
              f"{os.getloadavg()[0]:.1f}; reference helicopter; "
              f"baseline {args.baseline or '-'}")
        results = {lab: {} for lab in trees}
        for lab, tree in trees.items():   # in turn, so drifting load hits both alike
            results[lab].update(_child(tree, args.repeat, args.cases))
        if not args.no_cli:
            cli_repeat = max(1, min(args.repeat, 3))
            for _ in range(cli_repeat):
                for lab, tree in trees.items():
                    r = _cli_times(tree, 1, tmp)
                    for k, v in r.items():
                        results[lab].setdefault(k + " (runs)", []).append(v)
            for lab in trees:
                for k in [k for k in results[lab] if k.endswith(" (runs)")]:
                    results[lab][k[:-len(" (runs)")]] = statistics.median(results[lab].pop(k))
        _print(results)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
