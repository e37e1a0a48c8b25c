"""Implementations of the ``masst`` subcommands (argument parsing is in :mod:`masst.cli`)."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from .errors import MasstError, ValidationError

__all__ = ["run", "batch_parser", "batch_main", "load_file_argument", "CASES_FAILED"]

#: Exit status of ``masst batch`` when some cases failed and the others are done (2 is
#: argparse's bad command line)
CASES_FAILED = 3


def run(args, out, assembly_path, parse_params) -> int:
    """Dispatch one parsed command; returns the exit status."""
    handler = _HANDLERS[args.command]
    return handler(args, out, assembly_path, parse_params)


def load_file_argument(args, assembly_path):
    """The assembly named by the FILE argument: a path, ``reference``, or ``-`` (stdin)."""
    from .loader.assembly_file import load_assembly

    if args.file == "-":
        return load_assembly(Path("<stdin>"), text=_read_stdin())
    return load_assembly(assembly_path(args.file))


_load = load_file_argument


def _read_stdin() -> str:
    """The assembly document on standard input (relative file names: the current folder)."""
    import sys

    from .io.yaml_source import MAX_BYTES, Problem, SpecError

    data = sys.stdin.buffer.read(MAX_BYTES + 1)
    if len(data) > MAX_BYTES:
        raise SpecError([Problem("<stdin>", None, (), f"the document has more than {MAX_BYTES} "
                                 f"bytes; assembly files are limited to {MAX_BYTES}")])
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError([Problem("<stdin>", None, (), f"not UTF-8 text: {exc}")]) from None


def _to_stdout(write, suffix: str) -> None:
    """Write a text output through ``write(path)`` to a private temporary, then to stdout."""
    import sys
    import tempfile

    with tempfile.TemporaryDirectory(prefix="masst-") as d:
        path = Path(d) / f"out{suffix}"
        write(path)
        sys.stdout.write(path.read_text(encoding="utf-8"))
        sys.stdout.flush()


def _no_stdout(args, what: str) -> None:
    """'-o -' where the output is binary or a folder: refused, the same way everywhere."""
    if getattr(args, "output", None) == "-":
        raise ValidationError(f"masst {args.command} writes {what}: '-' (standard output) is "
                              f"not possible here; give a file or folder name")


def _warning(text: str) -> None:
    """A warning on stderr (shown with -q too: it concerns the validity of the results)."""
    import sys

    print(f"masst: warning: {text}", file=sys.stderr)


def _warn_unstable(model) -> None:
    from .analyses.modes import unstable_warning

    text = unstable_warning(model)
    if text:
        _warning(text)


def _output_file(args, suffixes) -> Path:
    """``-o`` checked before any computation: its suffix, and the output rule."""
    from .io.outputs import check_output_file

    if args.output == "-":
        return Path("-")
    path = Path(args.output)
    if path.suffix not in suffixes:
        raise ValidationError(f"output {str(path)!r}: use a file name ending in "
                              f"{' or '.join(suffixes)}")
    check_output_file(path, force=args.force)
    return path


def _validate(args, out, assembly_path, parse_params) -> int:
    asm = _load(args, assembly_path)
    if not args.no_build:
        model = asm.build()
        out(f"{asm.file}: valid; {model.n_states} states, {model.n_inputs} inputs, "
            f"{model.n_outputs} outputs")
        unconnected = [n.removeprefix("mech.") for n in
                       model.metadata.get("unconnected_inputs", [])]
        if unconnected:
            from .describe import unconnected_text

            for line in unconnected_text(unconnected, indent="  "):
                out(line)
        for name, info in model.metadata.get("unstable_components", {}).items():
            out(f"  unstable component (allowed): {name}, {info['n_poles']} poles with positive "
                f"real part, up to {info['max_real_rad_s']:+.4g} rad/s")
        growing = model.unstable_poles()
        if growing.size:
            out(f"  the assembled model is unstable: {growing.size} poles with positive real "
                f"part, up to {growing.real.max():+.4g} rad/s")
    else:
        out(f"{asm.file}: valid (static checks)")
    return 0


def _build(args, out, assembly_path, parse_params) -> int:
    from .io.store import save_mat, save_model

    _no_stdout(args, "a binary model file (.h5 or .mat)")
    path = _output_file(args, (".h5", ".hdf5", ".mat"))
    asm = _load(args, assembly_path)
    model = asm.build(**parse_params(args.param))
    _warn_unstable(model)
    if path.suffix == ".mat":
        save_mat(model, path, force=args.force)
    else:
        save_model(model, path, force=args.force)
    out(f"wrote {path} ({model.n_states} states, {model.n_inputs} inputs, {model.n_outputs} outputs)")
    return 0


def _components(args, out, assembly_path, parse_params) -> int:
    from .parts.component_types import component_types

    out("Component types (use as 'type:' in an assembly file):")
    for name, ctype in sorted(component_types().items()):
        out(f"  {name:28s} {ctype.description}")
        for opt, spec in ctype.options.items():
            unit = f" [{spec.unit}]" if spec.unit else ""
            out(f"      {opt}{unit}: {spec.description}")
    from . import library

    out("Library blocks (use as 'type:', no options):")
    for name in library.names():
        out(f"  {name}")
    return 0


def _sweep(args, out, assembly_path, parse_params) -> int:
    from .analyses import sweep, with_parameters

    path = _output_file(args, (".h5", ".hdf5", ".csv"))
    asm = _load(args, assembly_path)
    params = parse_params(args.param)
    asm = with_parameters(asm, **params)
    model = asm.build(**params)
    _warn_unstable(model)
    result = sweep.run(asm, model, params)
    if str(path) == "-":
        _to_stdout(lambda p: sweep.write(result, p), ".csv")
        return 0
    sweep.write(result, path, force=args.force)
    out(f"wrote {path} ({len(result.freq_hz)} frequencies, {len(result.outputs)} outputs; "
        f"{method_text(result.method)})")
    return 0


def method_text(method: str) -> str:
    """The sweep route in words: which factorization, and why it was chosen.

    Examples
    --------
    >>> print(method_text("schur (eigenvector condition inf > 1e+05)"))
    solved in Schur form (the eigenvectors are ill-conditioned here, eigenvector condition inf ...
    """
    name, _, why = method.partition(" (")
    why = why.rstrip(")")
    if name == "schur":
        return (f"solved in Schur form (the eigenvectors are ill-conditioned here, {why}, so "
                f"the robust route was used)" if why else "solved in Schur form")
    if name == "eig":
        return (f"solved by modal decomposition ({why}: well conditioned)" if why else
                "solved by modal decomposition")
    return f"method {method}"


def _show(asm, params, names, out, tables: bool = True) -> dict:
    """Run the analyses ``names`` (those configured) on one build; print their tables."""
    from .analyses import run_analyses

    results = run_analyses(asm, params, names=names)
    _warn_unstable(results.model)
    if tables:
        for a, result in results.items():
            for line in a.lines(result, results.assembly):
                out(line)
    return results.results


def _gvi(args, out, assembly_path, parse_params) -> int:
    from .analyses import gvi_sweep
    from .indices import save_gvi

    if args.output:
        _output_file(args, (".csv",))
    asm = _load(args, assembly_path)
    gvi_sweep(asm)  # no GVI configured: fail before building
    res = _show(asm, parse_params(args.param), ("gvi",), out, tables=args.output != "-")["gvi"]
    if args.output == "-":  # the CSV is the output: no table mixed into it
        _to_stdout(lambda p: save_gvi(res.gvi, p), ".csv")
        return 0
    if args.output:
        save_gvi(res.gvi, args.output, force=args.force)
        out(f"wrote {args.output}")
    return 0


def _stability(args, out, assembly_path, parse_params) -> int:
    asm = _load(args, assembly_path)
    if not asm.analysis.loops and asm.analysis.modes_sweep is None:
        raise MasstError(f"{asm.file}: no stability analysis configured "
                         f"(analysis.stability.loops or analysis.modes_sweep)")
    _show(asm, parse_params(args.param), ("stability", "modes_sweep"), out)
    return 0


def _report(args, out, assembly_path, parse_params) -> int:
    import sys

    from .analyses import run_analyses
    from .io.outputs import check_output_folder
    from .report.drawing import figure_drawer
    from .report.html import write_report

    _no_stdout(args, "a report folder")
    check_output_folder(args.output, force=args.force, what="report")  # before computing
    # the figure worker imports matplotlib while this process builds the model, and
    # draws each analysis' figures while the next one runs
    with figure_drawer(parallel=not args.serial) as drawer:
        asm = _load(args, assembly_path)
        if asm.analysis.loops:
            drawer.preload("masst.report.loop_plots", "masst.stability.plots")
        results = run_analyses(asm, parse_params(args.param), on_result=drawer.start)
        index = write_report(results, Path(args.output), progress=not args.quiet and
                             sys.stderr.isatty(), force=args.force, warn=_warning,
                             drawer=drawer)
    out(f"wrote {index}")
    return 0


def _identify(args, out, assembly_path, parse_params) -> int:
    from .identify.cli import run_args

    if args.out == "-":
        raise ValidationError("masst identify writes a report folder: '-' (standard output) "
                              "is not possible here; give a file or folder name")
    return run_args(args)


def _batch(args, out, assembly_path, parse_params) -> int:
    _no_stdout(args, "a study folder")
    return batch_run_args(args)


def _ports(args, out, assembly_path, parse_params) -> int:
    import json

    from .describe import ports_of, ports_text

    ports = ports_of(_load(args, assembly_path))
    for line in ([json.dumps(ports, indent=1)] if args.json else ports_text(ports)):
        out(line)
    return 0


def _params(args, out, assembly_path, parse_params) -> int:
    import json

    from .describe import params_of, params_text

    params = params_of(_load(args, assembly_path))
    for line in ([json.dumps(params, indent=1)] if args.json else params_text(params)):
        out(line)
    return 0


def _simulate(args, out, assembly_path, parse_params) -> int:
    from .time_cli import run_simulate

    _no_stdout(args, "a report folder")
    return run_simulate(args, out, assembly_path, parse_params,
                        assembly=load_file_argument(args, assembly_path))


def _measure(args, out, assembly_path, parse_params) -> int:
    from .time_cli import run_measure

    _no_stdout(args, "a report folder")
    return run_measure(args, out, assembly_path, parse_params)


_HANDLERS = {"validate": _validate, "build": _build, "components": _components,
             "sweep": _sweep, "gvi": _gvi, "stability": _stability, "report": _report,
             "identify": _identify, "batch": _batch,
             "simulate": _simulate, "measure": _measure, "ports": _ports, "params": _params}


def batch_parser() -> argparse.ArgumentParser:
    """The arguments of ``masst batch``."""
    p = argparse.ArgumentParser(
        prog="masst batch", description="Run a batch design study (YAML study file) on Dask; "
        "each case's results are written as it completes, so an interrupted study resumes "
        "with --resume.")
    batch_arguments(p)
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("--debug", action="store_true", help="show full tracebacks on errors")
    return p


def batch_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``masst batch`` (its subcommand parser in :mod:`masst.cli`)."""
    p.add_argument("study", help="study file (masst_study: 1)")
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.add_argument("--resume", action="store_true",
                   help="continue the study in the output folder (finished cases are kept)")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty folder that holds no study (other files are "
                        "left alone)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running dask.distributed scheduler (workers must see the folder)")
    p.add_argument("--workers", type=int, metavar="N", help="local workers (default: CPU count)")
    p.add_argument("--processes", action="store_true", help="local processes instead of threads")
    p.add_argument("--chunk-size", type=int, metavar="K", help="cases per Dask task")
    p.add_argument("--threads-per-worker", type=int, default=1, metavar="T",
                   help="BLAS/numba threads per local worker (default 1)")
    p.add_argument("--no-report", action="store_true", help="skip index.html and case reports")
    p.add_argument("--no-stability", action="store_true", help="skip the stability margins")
    p.add_argument("--list", action="store_true", help="print the cases and their ids, run nothing")


def batch_main(argv: Sequence[str] | None = None) -> int:
    """``masst batch`` run alone: returns the exit status (0 done, 1 error, 2 bad command
    line, 3 some cases failed, 130 interrupted)."""
    return batch_run_args(batch_parser().parse_args(list(sys.argv[1:] if argv is None else argv)))


def batch_run_args(args) -> int:
    """``masst batch`` with parsed arguments; returns the exit status."""
    import signal
    import traceback

    from .batch.runner import StudyAbandoned

    out = (lambda *a: None) if args.quiet else print

    def on_term(signum, frame):
        raise KeyboardInterrupt

    import threading

    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, on_term) if main else None  # SIGTERM: as Ctrl-C
    try:
        if args.workers is not None and args.workers < 1:
            raise ValidationError(f"--workers must be at least 1, found {args.workers}")
        for opt in ("chunk_size", "threads_per_worker"):
            value = getattr(args, opt)
            if value is not None and value < 1:
                raise ValidationError(f"--{opt.replace('_', '-')} must be at least 1, found {value}")
        from .batch import load_study, run_study

        study = load_study(args.study)
        if args.list:
            for c in study.cases:
                out(f"{c.id}  " + ", ".join(f"{k}={v}" for k, v in c.labels.items()))
            return 0

        tty = not args.quiet and sys.stderr.isatty()

        def progress(done, total):
            if tty:  # a counter rewritten in place: only on a terminal
                print(f"\r{done}/{total} cases", end="", file=sys.stderr, flush=True)

        res = run_study(study, args.output, resume=args.resume, scheduler=args.scheduler,
                        workers=args.workers, processes=args.processes,
                        chunk_size=args.chunk_size, threads_per_worker=args.threads_per_worker,
                        report=not args.no_report,
                        stability=not args.no_stability, progress=progress,
                        force=args.force)
        if tty:
            print(file=sys.stderr)
        out(f"{res.n_cases} cases: {len(res.computed)} computed, {len(res.skipped)} already done, "
            f"{len(res.failed)} failed; {res.seconds:.1f} s ({res.cases_per_minute:.0f} cases/min, "
            f"{res.scheduler})")
        out(f"wrote {res.index or res.out_dir / 'summary.csv'}")
        if res.failed:
            out(f"failures: {res.out_dir / 'failures.csv'}")
        return CASES_FAILED if res.failed else 0
    except StudyAbandoned:
        # threads still compute: end the process now, without waiting for them at exit (each
        # case file is written atomically: a case cut short leaves no partial file)
        print(f"masst batch: stopped; finished cases are kept: resume with "
              f"'masst batch {args.study} -o {args.output} --resume'", file=sys.stderr,
              flush=True)
        with contextlib.suppress(Exception):
            sys.stdout.flush()
        os._exit(130)
    except KeyboardInterrupt:
        print(f"\nmasst batch: interrupted; finished cases are kept: resume with "
              f"'masst batch {args.study} -o {args.output} --resume'", file=sys.stderr)
        return 130
    except (MasstError, OSError) as exc:
        if args.debug:
            traceback.print_exc()
        print(f"masst batch: error: {exc}", file=sys.stderr)
        return 1
    finally:
        if main:
            signal.signal(signal.SIGTERM, previous)
