"""Batch design studies on Dask (``masst batch STUDY -o DIR`` calls :func:`run_study`).

Each Dask task computes a chunk of cases and writes every case's results as
soon as they exist (``DIR/cases/<id>.h5``, atomically; a failure goes to
``DIR/cases/<id>.error.json`` and does not stop the study). A case whose file
is present and valid is done: ``--resume`` computes only the others, so a
killed study goes on where it stopped. The summary (``summary.h5``,
``summary.csv``, ``failures.csv``, ``index.html`` with the best and worst
cases' full reports) is rebuilt from the case files at the end of every run (those this
run wrote as their writer read them back from the files' images).

Folder layout
-------------
``study.json``
    The cases (ids, labels, settings), the study file and fingerprint.
``cases/``
    One HDF5 per finished case (:mod:`masst.batch.case_store`), one JSON
    per failed case.
``attempts.log``
    ``start``/``done``/``fail`` lines per case with host:pid and seconds.
``.lock``, ``.case-locks``
    The run's lock (one ``masst batch`` per folder) and per-case locks.

Schedulers: the local threaded scheduler (default), local processes
(``processes=True``) or an existing ``dask.distributed`` scheduler
(``scheduler="tcp://host:8786"``; the workers must see ``DIR`` at the same
path). Results do not depend on the scheduler, the number of workers or the
chunking: each case's model is built and swept on its own.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import math
import os
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import MasstError, ValidationError
from ..io.outputs import OutputExistsError
from ..io.store import atomic_path
from . import case_store as cs
from . import transfer  # noqa: F401  (models of the results handed back by worker processes)
from .study import Study

__all__ = ["BatchResult", "run_study", "run_chunk", "stability_rows", "StudyAbandoned", "LOG"]

LOG = "attempts.log"
_LOCK = ".lock"
# set on Ctrl-C: the threads of this process stop before their next case
_STOP = threading.Event()
_CASE_LOCKS = ".case-locks"


@dataclass(frozen=True)
class BatchResult:
    """What one run of a study did.

    Attributes
    ----------
    out_dir : pathlib.Path
    n_cases : int
        Cases in the study.
    computed, skipped, failed : tuple of str
        Case ids computed by this run, found already done, failed (in this
        run; earlier failures are retried by every run).
    seconds : float
        Wall time of the run.
    scheduler : str
        ``threads``, ``processes`` or the distributed scheduler's address.
    index : pathlib.Path or None
        ``DIR/index.html`` when the summary report was written.
    """

    out_dir: Path
    n_cases: int
    computed: tuple[str, ...]
    skipped: tuple[str, ...]
    failed: tuple[str, ...]
    seconds: float
    scheduler: str
    index: Path | None

    @property
    def cases_per_minute(self) -> float:
        """Throughput of this run (computed and failed cases)."""
        n = len(self.computed) + len(self.failed)
        return 60.0 * n / self.seconds if self.seconds > 0 else math.inf


@dataclass(frozen=True, eq=False)
class _Job:
    """What every task needs (pickled to the workers)."""

    study: Study
    out_dir: str
    mode: str
    client_pid: int
    threads: int
    stability: bool
    #: keep the best and worst case of each task for the summary's full reports
    keep: bool = False


def run_study(study: Study, out_dir, *, resume: bool = False, scheduler: str | None = None,
              workers: int | None = None, processes: bool = False,
              chunk_size: int | None = None, threads_per_worker: int = 1, report: bool = True,
              stability: bool = True,
              progress: Callable[[int, int], None] | None = None,
              force: bool = False) -> BatchResult:
    """Run every case of ``study`` not yet done in ``out_dir``, then the summary.

    Parameters
    ----------
    study : Study
        From :func:`masst.batch.study.load_study`.
    out_dir : path-like
        Created if missing. Without ``resume`` it must not hold a study yet.
    resume : bool
        Go on with the study in ``out_dir``: valid case files are kept, every
        other case (missing, partial, corrupted, failed) is computed.
    scheduler : str, optional
        Address of a running ``dask.distributed`` scheduler.
    workers : int, optional
        Local threads or processes (default: the CPU count); ignored with
        ``scheduler``.
    processes : bool
        Local processes instead of threads.
    chunk_size : int, optional
        Cases per task (default: about four tasks per worker, at most 16).
    threads_per_worker : int
        BLAS and numba threads per local worker (parallelism comes from the
        workers: on a small machine several threads per worker only contend).
    report : bool
        Write ``index.html`` (and the best/worst full reports when the study
        asks for them).
    stability : bool
        Compute the stability margins of the loops the assembly configures.
    progress : callable, optional
        ``progress(done, total)`` after each task, on the client.
    force : bool
        Write the study into a non-empty folder that holds no study (only the
        study's own files are written; the others are left alone).

    Returns
    -------
    BatchResult

    Raises
    ------
    ValidationError
        ``out_dir`` holds a study and ``resume`` is false, or holds other files.
    MasstError
        Another ``masst batch`` runs on ``out_dir``; Dask is not installed.
    """
    out = Path(out_dir)
    _prepare_folder(out, resume, force)
    t0 = time.perf_counter()
    workers = max(1, int(workers or os.cpu_count() or 1))
    mode = "distributed" if scheduler else "processes" if processes else "threads"
    with _study_lock(out):
        _write_manifest(out, study)
        cases_dir = out / "cases"
        pending = [c for c in study.cases
                   if not cs.case_valid(cases_dir / f"{c.id}.h5", c.id, study.fingerprint)]
        pending_ids = {c.id for c in pending}
        skipped = tuple(c.id for c in study.cases if c.id not in pending_ids)
        job = _Job(study, str(out.resolve()), mode, os.getpid(), max(1, int(threads_per_worker)),
                   stability and study.stability, keep=report and study.case_reports)
        size = chunk_size or min(16, max(1, math.ceil(len(pending) / (4 * workers))))
        chunks = _chunks(pending, size)
        done = _execute(job, chunks, scheduler, workers, progress) if chunks else []
        statuses = [st for res in done for st in res.statuses]
        kept = _Kept(study.rank_by)   # the best and worst over every task, whatever ran it
        for res in done:
            for k in res.kept:
                kept.offer(k)
        computed = tuple(cid for cid, st in statuses if st == "done")
        failed = tuple(cid for cid, st in statuses if st == "failed")
        for cid, st in statuses:
            if st == "skipped":
                skipped += (cid,)
        from .summary import collect, write_index, write_tables

        # the case files this run wrote, as write_case read them back from their images
        records = {cid: rec for res in done for cid, rec in res.records.items()}
        summary = collect(study, out, records)
        write_tables(summary, out)
        index = write_index(study, summary, out, kept=kept.get) if report else None
    return BatchResult(out, len(study.cases), computed, skipped, failed,
                       time.perf_counter() - t0, scheduler or mode, index)


def _chunks(cases, size: int) -> list[list[str]]:
    # cases sharing a model (they differ only in GVI weights) go together: built once
    order: dict[str, list] = {}
    for c in cases:
        order.setdefault(c.model_key, []).append(c.id)
    flat = [cid for ids in order.values() for cid in ids]
    return [flat[i:i + size] for i in range(0, len(flat), size)]


def _execute(job: _Job, chunks, scheduler, workers, progress) -> list[ChunkResult]:
    try:
        import dask
    except ImportError:
        raise MasstError("masst batch needs Dask, in the 'batch' extra: pip install "
                         "'masst-py[batch]'") from None
    from threadpoolctl import threadpool_limits

    total = sum(len(c) for c in chunks)
    done = [0]

    def tick(res: ChunkResult):
        done[0] += len(res.statuses)
        if progress is not None:
            progress(done[0], total)

    # BLAS pools are per process: limit them here for the threads in this process (the
    # local threaded scheduler, an in-process cluster); worker processes limit their own
    limits = threadpool_limits(job.threads) if job.mode != "processes" else contextlib.nullcontext()
    _STOP.clear()
    with limits:
        if job.mode == "distributed":
            return _execute_distributed(job, chunks, scheduler, tick)
        from concurrent.futures import ThreadPoolExecutor

        from dask.callbacks import Callback

        # the job is one graph node (not traversed: it holds the whole study), shared by all
        job_node = dask.delayed(job, traverse=False)
        tasks = [dask.delayed(run_chunk, pure=False)(job_node, ids) for ids in chunks]
        # our own pool: on Ctrl-C its queued tasks are cancelled and its threads awaited
        pool = ThreadPoolExecutor(workers) if job.mode == "threads" else None
        kwargs = {"pool": pool} if pool is not None else {"num_workers": workers}
        try:
            # posttask also sees the job node: count only the chunks' results
            with Callback(posttask=lambda key, result, *a: tick(result)
                          if isinstance(result, ChunkResult) else None):
                results = dask.compute(*tasks, scheduler=job.mode, **kwargs)
        except KeyboardInterrupt:
            if pool is not None:
                _stop_threads(pool)
            raise
        finally:
            if pool is not None:
                pool.shutdown(wait=False)
    return list(results)


class StudyAbandoned(KeyboardInterrupt):
    """A second Ctrl-C while the cases being computed finish: the process must end now."""


def _stop_threads(pool) -> None:
    """After Ctrl-C: no new case starts; wait for the cases being computed (each is atomic)."""
    _STOP.set()
    print("\nmasst batch: interrupted; finishing the cases being computed (press Ctrl-C again "
          "to stop at once and lose them)", file=sys.stderr, flush=True)
    try:
        pool.shutdown(wait=True, cancel_futures=True)
    except KeyboardInterrupt:
        raise StudyAbandoned from None


def _execute_distributed(job: _Job, chunks, scheduler, tick) -> list[ChunkResult]:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise MasstError("--scheduler needs dask.distributed, in the 'batch' extra: pip install "
                         "'masst-py[batch]'") \
            from None
    out = []
    with Client(scheduler, set_as_default=False) as client:
        futures = {client.submit(run_chunk, job, ids, pure=False): ids for ids in chunks}
        for fut in as_completed(futures, loop=client.loop):
            try:
                res = fut.result()
            except Exception as exc:  # a worker died: record, go on with the others
                res = ChunkResult(_record_lost(job, futures[fut], exc))
            out.append(res)
            tick(res)
    return out


def _record_lost(job: _Job, ids, exc) -> list[tuple[str, str]]:
    out = Path(job.out_dir)
    statuses = []
    for cid in ids:
        if cs.case_valid(out / "cases" / f"{cid}.h5", cid, job.study.fingerprint):
            statuses.append((cid, "done"))
        else:
            cs.write_error(out / "cases" / f"{cid}.error.json", job.study.case(cid), exc)
            statuses.append((cid, "failed"))
    return statuses


@dataclass(frozen=True, eq=False)
class ChunkResult:
    """What a task hands back to the client.

    Attributes
    ----------
    statuses : list of (str, str)
        ``(case_id, status)`` with status ``done``, ``skipped`` (a valid file was
        there), ``failed`` (error recorded), ``orphaned`` (the study's process is
        gone: nothing computed) or ``cancelled`` (interrupted before the case began).
    kept : tuple of KeptCase
        The best and the worst case the task computed (when the study writes their
        reports): the summary renders them from these results, in whichever thread,
        process or machine computed them, without building or sweeping them again.
    records : dict
        Case id -> :class:`~masst.batch.case_store.CaseRecord` of each case file the
        task wrote (the summary's numbers, as read from the file's image).
    """

    statuses: list[tuple[str, str]]
    kept: tuple = ()
    records: dict = field(default_factory=dict)


def run_chunk(job: _Job, case_ids: Sequence[str]) -> ChunkResult:
    """Compute the cases not yet done among ``case_ids`` and write their files.

    Runs on a worker; see :class:`ChunkResult`.
    """
    if job.mode == "processes" and os.getppid() != job.client_pid:
        return ChunkResult([(cid, "orphaned") for cid in case_ids])  # the study was killed
    out = Path(job.out_dir)
    cases_dir = out / "cases"
    study = job.study
    status: dict[str, str] = {}
    records: dict = {}
    kept = _Kept(study.rank_by) if job.keep else None
    with _thread_limits(job), cs.case_locks(out / _CASE_LOCKS, case_ids):
        todo = []
        cs.remove_stale(cases_dir, case_ids)
        for cid in case_ids:
            if cs.case_valid(cases_dir / f"{cid}.h5", cid, study.fingerprint):
                status[cid] = "skipped"  # finished meanwhile (e.g. by a killed run's worker)
            else:
                todo.append(study.case(cid))
        _compute(job, todo, status, kept, records)
    return ChunkResult([(cid, status.get(cid, "cancelled")) for cid in case_ids],
                       kept.cases() if kept is not None else (), records)


@contextlib.contextmanager
def _thread_limits(job: _Job):
    # several workers on few cores: one BLAS/numba thread each (no oversubscription);
    # the kernels' results do not depend on their thread counts
    import numba

    previous = numba.get_num_threads()
    numba.set_num_threads(max(1, min(job.threads, numba.config.NUMBA_NUM_THREADS)))
    if job.mode == "processes":
        from threadpoolctl import threadpool_limits

        limits = threadpool_limits(job.threads)
    else:
        limits = contextlib.nullcontext()
    from ..core.blas import single_blas_thread

    try:
        # held for the whole chunk with one thread a worker: the builds and sweeps that
        # enter it again only count (setting the limit costs 0.1-1 ms each time)
        with limits, single_blas_thread(job.threads == 1):
            yield
    finally:
        numba.set_num_threads(previous)


def _compute(job: _Job, cases, status: dict, kept: _Kept | None = None,
             records: dict | None = None) -> None:
    from ..analyses import gvi_sweep
    from ..analyses.registry import run_analyses

    out = Path(job.out_dir)
    study = job.study
    log = out / LOG
    t_start = {}

    def fail(case, exc):
        cs.write_error(out / "cases" / f"{case.id}.error.json", case, exc)
        cs.log_event(log, "fail", case.id, error=type(exc).__name__)
        status[case.id] = "failed"

    names = ("gvi", "stability") if job.stability else ("gvi",)
    groups: dict[str, list] = {}
    for c in cases:
        groups.setdefault(c.model_key, []).append(c)
    built = []
    for group in groups.values():
        if _STOP.is_set():
            break  # interrupted: the remaining cases stay to do
        for c in group:
            t_start[c.id] = time.perf_counter()
            cs.log_event(log, "start", c.id)
        try:
            asms = [study.case_assembly(c) for c in group]
            model = _prepared(study).build(asms[0], **group[0].parameters)
            grid, inp = gvi_sweep(asms[0])
        except Exception as exc:  # recorded per case; the study goes on
            for c in group:
                fail(c, exc)
            continue
        built.append((group, asms, model, grid, inp))
    sweeps: dict[tuple, list] = {}
    for item in built:
        _, _, model, grid, inp = item
        sweeps.setdefault((grid.tobytes(), inp, model.n_states), []).append(item)
    for items in sweeps.values():
        if _STOP.is_set():
            break
        responses = _sweep([it[2] for it in items], items[0][3], items[0][4])
        for (group, asms, model, _, _), resp in zip(items, responses, strict=True):
            for c, asm in zip(group, asms, strict=True):
                if _STOP.is_set():
                    break
                try:
                    if isinstance(resp, Exception):
                        raise resp
                    # the registry's analyses, as the CLI and the report run them; the
                    # sweep is the one of the batch of models
                    results = run_analyses(asm, c.parameters, model=model, names=names,
                                           responses={"gvi": resp})
                    run = results["gvi"]
                    loops = results.results.get("stability")
                    rows, note = stability_rows(asm, model, loops) if job.stability \
                        else ((), "disabled")
                    if kept is not None and kept.offer(KeptCase(
                            c.id, (case_metric(run, kept.rank_by), c.index), asm, model,
                            dict(results.results))):
                        # the task's best or worst so far: the only cases that can be the
                        # study's; kept on disk for the summary of a resumed study
                        cs.save_kept(cs.kept_path(out / "cases", c.id), study=study, case=c,
                                     model=model, results=results.results)
                    record = cs.write_case(out / "cases" / f"{c.id}.h5", study=study, case=c,
                                           run=run, stability_rows=rows, stability_note=note)
                except Exception as exc:  # recorded per case; the study goes on
                    fail(c, exc)
                    continue
                with contextlib.suppress(FileNotFoundError):
                    (out / "cases" / f"{c.id}.error.json").unlink()
                cs.log_event(log, "done", c.id,
                             seconds=f"{time.perf_counter() - t_start[c.id]:.4f}")
                status[c.id] = "done"
                if records is not None:
                    records[c.id] = record


def _prepared(study):
    """The study's assembly prepared once per process: cases rebuild only the components
    their parameters or types change (the same model, bit for bit). It is the prepared
    assembly the analyses share (the N_b/rev band's rebuilds at other rotor speeds reuse
    the case's components and coupled structures)."""
    from ..assembly.prepared import shared_prepared

    return shared_prepared(study.assembly)


def _sweep(models, grid, inp) -> list:
    """Responses of same-size models on one grid with the batched sweep; per model on error."""
    from ..sweep import frequency_response, frequency_response_batch

    try:
        batch = frequency_response_batch(models, grid, inputs=[inp])
        return [batch[k] for k in range(len(models))]
    except Exception:  # find which model fails; the others are still swept
        out = []
        for m in models:
            try:
                out.append(frequency_response(m, grid, inputs=[inp]))
            except Exception as exc:
                out.append(exc)
        return out


@dataclass(frozen=True, eq=False)
class KeptCase:
    """What a case computed, kept for the summary's full report of that case.

    Attributes
    ----------
    case_id : str
    key : tuple
        ``(metric, case index)``: the ranking of the summary.
    assembly : Assembly
        The case's assembly.
    model : System
    given : dict
        Analysis name -> result (``gvi``, and ``stability`` when computed).
    """

    case_id: str
    key: tuple
    assembly: object
    model: object
    given: dict


class _Kept:
    """The best and worst case among those offered (thread-safe)."""

    def __init__(self, rank_by: str):
        self.rank_by = rank_by
        self.best: KeptCase | None = None
        self.worst: KeptCase | None = None
        self.lock = threading.Lock()

    def offer(self, kept: KeptCase) -> bool:
        """Keep ``kept`` if it is the best or the worst so far; whether it is."""
        if not np.isfinite(kept.key[0]):
            return False
        with self.lock:
            taken = False
            if self.best is None or kept.key < self.best.key:
                self.best, taken = kept, True
            if self.worst is None or kept.key > self.worst.key:
                self.worst, taken = kept, True
            return taken

    def get(self, case_id: str) -> KeptCase | None:
        for k in (self.best, self.worst):
            if k is not None and k.case_id == case_id:
                return k
        return None

    def cases(self) -> tuple[KeptCase, ...]:
        """The best and the worst (once when they are the same case)."""
        out = tuple(k for k in (self.best, self.worst) if k is not None)
        return out[:1] if len(out) == 2 and out[0] is out[1] else out


def case_metric(run, name: str) -> float:
    """Index ``name`` at N_b/rev, or its peak over the sweep without N_b/rev (the summary's metric)."""
    if run.nb_rev is not None:
        values = dict(zip(run.nb_rev.names, np.asarray(run.nb_rev.value, dtype=float), strict=True))
    else:
        peaks = run.gvi.peaks()
        values = dict(zip(peaks.names, np.asarray(peaks.value, dtype=float), strict=True))
    return float(values.get(name, np.nan))


def stability_rows(asm, model, loops=None) -> tuple[tuple, str]:
    """The loops' margins per pilot and gear ratio, and a note on what was (not) computed.

    Each row is a :class:`~masst.batch.case_store.StabilityRow` from
    :func:`masst.analyses.stability_of_model` (the numbers ``masst stability``
    prints): margins of ``L = -H G H_BDFT`` at the gear ratio and the pilot's
    critical gear ratio (``inf`` when none up to 1e3). ``loops``: the loops'
    assessments already computed on ``model``.
    """
    if not asm.analysis.loops:
        return (), "no loops configured"
    from ..analyses import stability_of_model

    rows = []
    for loop in loops if loops is not None else stability_of_model(asm, model):
        crit = {c.pilot: c.critical_gear_ratio for c in loop.study.critical}
        for r in loop.study.rows:
            m = r.margins
            rows.append(cs.StabilityRow(loop.name, r.pilot, float(r.gear_ratio),
                                        float(m.gain_margin_db), float(m.phase_margin_deg),
                                        float(m.stability_margin), bool(m.stable),
                                        float(crit[r.pilot])))
    return tuple(rows), "computed"


def _prepare_folder(out: Path, resume: bool, force: bool = False) -> None:
    if out.exists() and not out.is_dir():
        raise OutputExistsError(f"output {str(out)!r} is an existing file, not a folder: give a "
                                f"folder name")
    if out.is_dir() and any(out.iterdir()):
        if not (out / "study.json").exists():
            if force:  # the study's own names only; the folder's other files stay
                (out / "cases").mkdir(exist_ok=True)
                return
            raise OutputExistsError(f"output folder {str(out)!r} is not empty and holds no "
                                    f"study (no study.json): choose a new or empty folder, or "
                                    f"pass --force to write the study into it (its other files "
                                    f"are left alone)")
        if not resume:
            raise ValidationError(f"output folder {str(out)!r} already holds a study: pass "
                                  f"--resume to continue it, or choose another folder")
    (out / "cases").mkdir(parents=True, exist_ok=True)


@contextlib.contextmanager
def _study_lock(out: Path):
    fd = os.open(out / _LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise MasstError(f"another 'masst batch' is running on {str(out)!r}") from None
        yield
    finally:
        os.close(fd)


def _write_manifest(out: Path, study: Study) -> None:
    doc = {"format": "masst-batch-study", "format_version": 1, "study": study.name,
           "study_file": str(study.file), "assembly": str(study.assembly.file),
           "fingerprint": study.fingerprint, "design": study.design,
           "axes": [{"name": a.name, "kind": a.kind, "target": a.target, "labels": list(a.labels)}
                    for a in study.axes],
           "cases": [{"id": c.id, "index": c.index, "labels": dict(c.labels),
                      "settings": c.settings()} for c in study.cases]}
    with atomic_path(out / "study.json") as tmp:
        Path(tmp).write_text(json.dumps(doc, indent=1), encoding="utf-8")
