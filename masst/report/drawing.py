"""Drawing the report's figures: in this process, or in one worker process meanwhile.

A :class:`FigureJob` is one figure: a drawing function of :mod:`masst.report.plots`
(or :mod:`masst.report.loop_plots`) and the plain values it draws (arrays, numbers,
strings), so that another process can draw it without importing the package's
numerical modules. A drawer takes jobs and gives :class:`concurrent.futures.Future`
objects of their PNG bytes:

- :class:`SerialDrawer` draws each job when it is given;
- :class:`WorkerDrawer` starts one Python process at once, which imports matplotlib
  while this one builds the model, and draws the jobs in the order given while this
  process runs the other analyses (``masst report`` on two or more CPUs).

The worker writes no file: the PNG bytes come back and the report's own atomic
writer puts them in the page. A job that fails in the worker raises its exception
here (with the worker's traceback as a note); a worker that stops raises
:class:`FigureWorkerError` for every figure not yet drawn. The worker is a separate
process group (Ctrl-C reaches only this process, which stops it), and it exits by
itself when this process goes away (end of its input), so none is left behind.

Examples
--------
>>> from masst.report import plots
>>> job = FigureJob(plots.critical_gear_ratio_figure, ("bounce", ["a"], [2.0], [1.0]),
...                 "critical gear ratio")
>>> with figure_drawer(parallel=False) as drawer:
...     png = drawer.submit(job).result()
>>> png == job.png() and png[:8] == b"\\x89PNG\\r\\n\\x1a\\n"
True
"""

from __future__ import annotations

import contextlib
import os
import pickle
import queue
import struct
import subprocess
import sys
import threading
import traceback
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import MasstError

__all__ = ["FigureJob", "FigureWorkerError", "SerialDrawer", "WorkerDrawer", "figure_drawer",
           "serve"]

#: Modules the worker imports before its first job (what every figure needs).
_WARM = ("matplotlib.figure", "matplotlib.backends.backend_agg", "masst.report.plots")
#: A message between the processes: job number (``_PRELOAD``: modules to import, no
#: answer), size of the pickle that follows
_HEAD = struct.Struct("<qQ")
_PRELOAD = -1


class FigureWorkerError(MasstError, RuntimeError):
    """The figure worker process could not start or stopped before drawing a figure."""


@dataclass(frozen=True)
class FigureJob:
    """One figure of the report: ``draw(*args)`` returns its PNG bytes.

    Attributes
    ----------
    draw : callable
        A module-level function (so that it can be named to another process).
    args : tuple
        Plain values: arrays, numbers, strings, containers of them.
    alt : str
        The figure's caption (the ``alt`` text of its image).
    """

    draw: Callable[..., bytes]
    args: tuple = field(default=())
    alt: str = ""

    def png(self) -> bytes:
        """Draw the figure here."""
        return self.draw(*self.args)


class SerialDrawer:
    """Draws every job in this process, when it is given."""

    parallel = False

    def __init__(self):
        self._figures = {}

    def submit(self, job: FigureJob) -> Future:
        """A future already holding ``job``'s PNG (or its exception)."""
        future = Future()
        try:
            future.set_result(job.png())
        except Exception as exc:  # noqa: BLE001 - raised where the result is asked for
            future.set_exception(exc)
        return future

    def figures(self, analysis, result, asm) -> list[tuple[Future, str]]:
        """The figures of ``analysis`` on ``result`` (its :meth:`figures
        <masst.analyses.registry.Analysis.figures>`), submitted once: ``(future, alt)``."""
        key = (analysis.name, id(result))
        hit = self._figures.get(key)
        if hit is None or hit[0] is not result:
            hit = (result, [(self.submit(job), job.alt) for job in analysis.figures(result, asm)])
            self._figures[key] = hit
        return hit[1]

    def start(self, analysis, result, asm) -> None:
        """Submit the figures of ``analysis`` on ``result`` (a hook for
        :func:`masst.analyses.run_analyses`: ``on_result=drawer.start``)."""
        self.figures(analysis, result, asm)

    def preload(self, *modules: str) -> None:
        """Nothing to do here (the modules load when a figure needs them)."""

    def close(self, abort: bool = False) -> None:
        """Forget the figures."""
        self._figures.clear()


class WorkerDrawer(SerialDrawer):
    """Draws the jobs in one worker process, in the order given.

    The worker starts at once and imports matplotlib; :meth:`preload` names more
    modules for it to import while it waits for its first job. Two threads of this
    process carry the jobs to the worker and the PNG bytes back, so that
    :meth:`submit` never waits for the worker.

    Raises
    ------
    FigureWorkerError
        The process cannot be started.
    """

    parallel = True

    def __init__(self):
        super().__init__()
        root = str(Path(__file__).resolve().parents[2])   # the folder holding this package
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-c", "import sys; sys.path.insert(0, sys.argv[1]); "
                 "from masst.report.drawing import serve; serve()", root],
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, process_group=0)
        except OSError as exc:
            raise FigureWorkerError(f"cannot start the figure worker process: {exc}") from exc
        self._lock = threading.Lock()
        self._pending: dict[int, tuple[Future, str]] = {}
        self._next = 0
        self._stopped: str | None = None
        self._outbox: queue.SimpleQueue = queue.SimpleQueue()
        self._writer = threading.Thread(target=self._write, name="masst-figures-out",
                                        daemon=True)
        self._reader = threading.Thread(target=self._read, name="masst-figures-in", daemon=True)
        self._writer.start()
        self._reader.start()

    def preload(self, *modules: str) -> None:
        """Have the worker import ``modules`` now (before the figures that need them)."""
        if modules:
            self._outbox.put((_PRELOAD, pickle.dumps((_import_modules, (modules,)))))

    def submit(self, job: FigureJob) -> Future:
        """A future of ``job``'s PNG, drawn by the worker."""
        future = Future()
        payload = pickle.dumps((job.draw, job.args), protocol=pickle.HIGHEST_PROTOCOL)
        with self._lock:
            if self._stopped is not None:
                future.set_exception(FigureWorkerError(f"{self._stopped}: the figure "
                                                       f"'{job.alt}' was not drawn"))
                return future
            key = self._next
            self._next += 1
            self._pending[key] = (future, job.alt)
        self._outbox.put((key, payload))
        return future

    def _write(self) -> None:
        stdin = self._proc.stdin
        try:
            while (item := self._outbox.get()) is not None:
                key, payload = item
                stdin.write(_HEAD.pack(key, len(payload)) + payload)
                stdin.flush()
        except (OSError, ValueError):
            pass   # the worker stopped: its reader side reports it
        finally:
            with contextlib.suppress(OSError, ValueError):
                stdin.close()

    def _read(self) -> None:
        out = self._proc.stdout
        try:
            while True:
                head = out.read(_HEAD.size)
                if len(head) < _HEAD.size:
                    break
                key, size = _HEAD.unpack(head)
                ok, value = pickle.loads(out.read(size))
                with self._lock:
                    future, alt = self._pending.pop(key)
                if ok:
                    future.set_result(value)
                else:
                    future.set_exception(value)
        except Exception as exc:  # noqa: BLE001 - an unreadable answer stops the worker
            reason = f"the figure worker process sent an unreadable answer ({exc})"
        else:
            code = self._proc.wait()
            reason = f"the figure worker process stopped (exit status {code})"
        with self._lock:
            self._stopped = reason
            pending, self._pending = self._pending, {}
        for future, alt in pending.values():
            future.set_exception(FigureWorkerError(f"{reason}: the figure '{alt}' was not "
                                                   f"drawn (masst report --serial draws the "
                                                   f"figures in one process)"))

    def close(self, abort: bool = False) -> None:
        """Stop the worker: after its last job, or at once (``abort``: an error or Ctrl-C
        here); wait for it either way."""
        super().close()
        self._outbox.put(None)
        if abort:
            with contextlib.suppress(OSError):
                self._proc.kill()
        try:
            self._proc.wait(timeout=None if not abort else 10)
        finally:
            self._writer.join(timeout=10)
            self._reader.join(timeout=10)
            with contextlib.suppress(OSError):
                self._proc.stdout.close()


@contextlib.contextmanager
def figure_drawer(parallel: bool = True):
    """A :class:`WorkerDrawer` (``parallel`` and at least two CPUs; a
    :class:`SerialDrawer` where the worker cannot start) or a :class:`SerialDrawer`,
    closed on exit (the worker stopped at once on an exception)."""
    drawer = SerialDrawer()
    if parallel and (os.cpu_count() or 1) >= 2:
        with contextlib.suppress(FigureWorkerError):
            drawer = WorkerDrawer()
    try:
        yield drawer
    except BaseException:
        drawer.close(abort=True)
        raise
    drawer.close()


def _import_modules(modules) -> None:
    import importlib

    for name in modules:
        importlib.import_module(name)


def _imported(*modules: str) -> list[bool]:
    """Whether each of ``modules`` is imported in this process (a job for the tests)."""
    return [name in sys.modules for name in modules]


def serve() -> None:
    """The worker process: draw the jobs read from standard input, in order, and write
    each one's PNG bytes (or its exception) to standard output; stop at the end of the
    input. Anything else printed goes to standard error."""
    channel_in = os.fdopen(os.dup(0), "rb")
    channel_out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)   # stray prints must not corrupt the answers
    _import_modules(_WARM)
    while len(head := channel_in.read(_HEAD.size)) == _HEAD.size:
        key, size = _HEAD.unpack(head)
        data = channel_in.read(size)
        try:
            draw, args = pickle.loads(data)
            value, ok = draw(*args), True
        except Exception as exc:  # noqa: BLE001 - every failure goes back to the caller
            exc.add_note("(in the figure worker process)\n" + "".join(
                traceback.format_exception(exc)).rstrip())
            value, ok = exc, False
        if key == _PRELOAD:   # no answer; the job needing a module that failed says why
            if not ok:
                print(f"masst figure worker: preloading failed: {type(value).__name__}: "
                      f"{value}", file=sys.stderr, flush=True)
            continue
        try:
            answer = pickle.dumps((ok, value), protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:  # noqa: BLE001 - an exception that does not pickle
            answer = pickle.dumps((False, FigureWorkerError(
                f"{type(value).__name__}: {value} (in the figure worker process; it could "
                f"not be sent back: {exc})")))
        try:
            channel_out.write(_HEAD.pack(key, len(answer)) + answer)
            channel_out.flush()
        except OSError:
            return   # the caller went away
