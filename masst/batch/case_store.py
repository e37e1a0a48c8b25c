"""One HDF5 file per study case, its validity check, case locks and the attempt log.

A case file ``DIR/cases/<id>.h5`` (format ``masst-batch-case``, version 3) is
built in memory, sealed and written to a temporary name, renamed once complete
(:func:`masst.io.h5safe.write_h5`); it counts as done only if its seal matches its
bytes (nothing truncated or changed since), and it carries the case's id, the
study's fingerprint and the mark of a complete write. Few, large datasets and few
attributes: each costs its writer and its reader about as much as 100 kB of data
(version 2 had 16 datasets and 20 attributes, version 3 has 7 and 6). Files of an
earlier version count as not done (computed again).

Layout
------
attributes
    ``format format_version case_id fingerprint complete`` (what the validity check
    reads) and ``case``: JSON text of ``study assembly masst_version``, ``settings``
    and ``labels``, ``gvi_input units convention``, ``weights`` (cC cH cV cF),
    ``c_col c_cyc`` (null when not set), ``names`` (the rows of the datasets below:
    ``indices peaks nbrev harmonic outputs``), ``nbrev`` (``freq_hz band_hz
    max_by``, when configured) and ``stability`` (``note``: ``computed`` or why not;
    ``loop`` and ``pilot`` of each row).
``freq_hz`` (nf,)
    The GVI sweep grid, Hz.
``indices/values`` (n_indices, nf), ``indices/max_by`` (nf,)
    ``cvi hvi vvi fvi gvi gvi_max gvi_min`` [``bounded_max bounded_min``] in
    ``units`` (:func:`read_indices`); the sub-index setting the envelope.
``responses/values`` complex (n_outputs, nf)
    Every output per unit ``gvi_input``.
``nbrev/values`` (4, n)
    Indices at N_b/rev and over its band: rows ``value band_min band_max band_mean``
    (when configured; :func:`read_nbrev`).
``peaks/values`` (2, n)
    Largest value of each index over the grid (row 0) and where (row 1, Hz).
``harmonic/values`` (n,)
    Indices under the hub-load spectrum (RSS over harmonics), if configured.
``stability/values`` (6, n_rows)
    One column per loop, pilot and gear ratio: rows ``gear_ratio gain_margin_db
    phase_margin_deg stability_margin critical_gear_ratio stable`` (1 or 0; none
    without rows).

Kept results
------------
A case that was, when computed, the best or the worst of its task (the only
cases that can end up best or worst of the study) also gets
``DIR/cases/<id>.kept.h5`` (format ``masst-batch-kept``, version 1, sealed,
written before the case file): what its full report needs, typed
(:mod:`masst.io.records`), so the summary of a resumed study renders the best
and worst reports of cases an earlier run computed without building or
sweeping them again (:func:`save_kept` / :func:`load_kept`). Attributes
``case_id fingerprint masst_version``; groups ``model`` (the built model,
:func:`masst.io.store.model_to_group`), ``gvi`` (the
:class:`~masst.analyses.GVIRun` without its model and load set, which come
from the model and the case's assembly) and ``stability/<i>`` (each
:class:`~masst.analyses.LoopAssessment` without its plant and pilots, which
come from the model and the library). The summary removes the kept results of
every case but the study's best and worst.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import socket
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._version import __version__
from ..io.store import atomic_path

__all__ = ["FORMAT", "FORMAT_VERSION", "StabilityRow", "CaseRecord", "KeptResults", "write_case",
           "case_valid", "read_case", "read_valid_case", "read_indices", "read_nbrev",
           "kept_path",
           "save_kept", "load_kept", "prune_kept", "write_error", "read_error", "case_locks",
           "log_event", "remove_stale"]

FORMAT = "masst-batch-case"
FORMAT_VERSION = 3
KEPT_FORMAT = "masst-batch-kept"
_KEPT_SUFFIX = ".kept.h5"
_STAB_FIELDS = ("gear_ratio", "gain_margin_db", "phase_margin_deg", "stability_margin",
                "critical_gear_ratio")
_NBREV_ROWS = ("value", "band_min", "band_max", "band_mean")


@dataclass(frozen=True)
class StabilityRow:
    """Margins of one pilot-vehicle loop with one pilot at one gear ratio.

    ``critical_gear_ratio`` is the smallest gear ratio at which the loop loses
    stability (inf when none up to 1e3).
    """

    loop: str
    pilot: str
    gear_ratio: float
    gain_margin_db: float
    phase_margin_deg: float
    stability_margin: float
    stable: bool
    critical_gear_ratio: float


@dataclass(frozen=True, eq=False)
class CaseRecord:
    """What the summary reads back from a case file.

    Attributes
    ----------
    case_id : str
    labels : dict
        Axis name -> label.
    metric : dict of str to float
        Each index at N_b/rev (or its peak when N_b/rev is not configured).
    peaks : dict of str to float
    stability : tuple of StabilityRow
    stability_note : str
        ``computed`` or why not.
    units : str
    """

    case_id: str
    labels: dict
    metric: dict
    peaks: dict
    stability: tuple
    stability_note: str
    units: str


def _str(values) -> np.ndarray:
    import h5py

    return np.array([str(v) for v in values], dtype=h5py.string_dtype("utf-8"))


def write_case(path: Path, *, study, case, run, stability_rows=(),
               stability_note="") -> CaseRecord:
    """Write one case's results atomically, sealed (see the module's layout).

    Returns what :func:`read_case` will read from the file (read from the image
    before it is written: the summary of this run need not open the file again).
    """
    from ..io.h5safe import write_h5

    res, nb = run.gvi, run.nb_rev
    fr = run.response
    names = res.quantity_names()
    peaks = res.peaks()
    meta = {"study": study.name, "assembly": study.assembly.name,
            "masst_version": __version__, "settings": case.settings(),
            "labels": dict(case.labels), "gvi_input": fr.inputs[0], "units": res.units,
            "convention": res.convention,
            "weights": [float(w) for w in res.weights.as_array()],
            "c_col": None if res.c_col is None else float(res.c_col),
            "c_cyc": None if res.c_cyc is None else float(res.c_cyc),
            "names": {"indices": list(names), "peaks": list(peaks.names),
                      "outputs": list(fr.outputs)},
            "stability": {"note": stability_note,
                          "loop": [r.loop for r in stability_rows],
                          "pilot": [r.pilot for r in stability_rows]}}
    # built in memory and sealed: a full disk fails the write, never libhdf5's flush;
    # the task cleaned its cases' stale temporaries once (remove_stale)
    with write_h5(path, clean_stale=False) as f:
        f["freq_hz"] = res.freq_hz
        f["indices/values"] = np.vstack([res.get(name) for name in names])
        f["indices/max_by"] = _str(res.max_by)
        f["responses/values"] = fr.response[:, 0, :]
        f["peaks/values"] = np.array([np.asarray(peaks.value, dtype=float),
                                      np.asarray(peaks.freq_hz, dtype=float)])
        if nb is not None:
            meta["names"]["nbrev"] = list(nb.names)
            meta["nbrev"] = {"freq_hz": float(nb.freq_hz),
                             "band_hz": [float(x) for x in nb.band_hz],
                             "max_by": str(nb.max_by)}
            f["nbrev/values"] = np.array([np.asarray(getattr(nb, key), dtype=float)
                                          for key in _NBREV_ROWS])
        if run.harmonic is not None:
            c = run.harmonic.combined
            hnames = ["cvi", "hvi", "vvi", "fvi", "gvi", "gvi_max", "gvi_min"]
            meta["names"]["harmonic"] = hnames
            f["harmonic/values"] = np.array([float(np.ravel(c.get(n))[0]) for n in hnames])
        if stability_rows:
            f["stability/values"] = np.array(
                [[float(getattr(r, key)) for r in stability_rows] for key in _STAB_FIELDS]
                + [[1.0 if r.stable else 0.0 for r in stability_rows]])
        a = f.attrs
        a["format"], a["format_version"] = FORMAT, FORMAT_VERSION
        a["case_id"], a["fingerprint"] = case.id, study.fingerprint
        a["case"] = json.dumps(meta, sort_keys=True)
        a["complete"] = True  # last: a file without it was not written by this function
        record = _record(f)
    return record


def case_valid(path: Path, case_id: str, fingerprint: str) -> bool:
    """True when ``path`` is a complete case file of ``case_id`` under ``fingerprint``.

    Anything else (missing, truncated, changed, foreign, another case, stale
    fingerprint or format) is False: the case is computed again.
    """
    return _open_valid(path, case_id, fingerprint, lambda f: True) is not None


def read_valid_case(path: Path, case_id: str, fingerprint: str) -> CaseRecord | None:
    """:func:`read_case` of a file :func:`case_valid` accepts, else None (one opening)."""
    return _open_valid(path, case_id, fingerprint, _record)


def _open_valid(path: Path, case_id: str, fingerprint: str, read):
    import h5py

    from ..io.h5safe import seal_state

    try:
        # the seal first: libhdf5 never parses a truncated or changed file (it can hang)
        if seal_state(path) != "sealed":
            return None
        with h5py.File(path, "r") as f:
            a = f.attrs
            ok = (a.get("format") == FORMAT and a.get("format_version") == FORMAT_VERSION
                  and a.get("case_id") == case_id and a.get("fingerprint") == fingerprint
                  and bool(a.get("complete", False)))
            return read(f) if ok else None
    except (OSError, KeyError, ValueError, TypeError):
        return None


def read_case(path: Path) -> CaseRecord:
    """The summary numbers of a valid case file."""
    import h5py

    with h5py.File(path, "r") as f:
        return _record(f)


def _record(f) -> CaseRecord:
    meta = json.loads(f.attrs["case"])
    names = meta["names"]
    peaks = dict(zip(names["peaks"], f["peaks/values"][0].tolist(), strict=True))
    if "nbrev" in f:
        metric = dict(zip(names["nbrev"], f["nbrev/values"][0].tolist(), strict=True))
    else:
        metric = dict(peaks)
    stab = meta["stability"]
    rows = ()
    if "stability" in f:
        cols = f["stability/values"][()]
        rows = tuple(StabilityRow(lp, pl, *(float(x) for x in cols[:4, i]), bool(cols[5, i]),
                                  float(cols[4, i]))
                     for i, (lp, pl) in enumerate(zip(stab["loop"], stab["pilot"], strict=True)))
    return CaseRecord(str(f.attrs["case_id"]), meta["labels"], metric, peaks, rows,
                      str(stab["note"]), str(meta["units"]))


def read_indices(path: Path) -> dict[str, np.ndarray]:
    """The index curves of a case file: name -> values on ``freq_hz``.

    Examples
    --------
    >>> import json, pathlib, tempfile
    >>> from masst.io.h5safe import write_h5
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "case.h5"
    >>> with write_h5(p) as f:     # the layout's dataset and its row names, by hand
    ...     f["indices/values"] = [[1.0, 2.0], [3.0, 4.0]]
    ...     f.attrs["case"] = json.dumps({"names": {"indices": ["cvi", "gvi"]}})
    >>> {k: v.tolist() for k, v in read_indices(p).items()}
    {'cvi': [1.0, 2.0], 'gvi': [3.0, 4.0]}
    """
    import h5py

    with h5py.File(path, "r") as f:
        names = json.loads(f.attrs["case"])["names"]["indices"]
        return dict(zip(names, f["indices/values"][()], strict=True))


def read_nbrev(path: Path) -> dict[str, np.ndarray] | None:
    """The N_b/rev table of a case file: ``names`` and ``value band_min band_max
    band_mean`` (one entry per name), or None when N_b/rev is not configured."""
    import h5py

    with h5py.File(path, "r") as f:
        if "nbrev" not in f:
            return None
        values = f["nbrev/values"][()]
        out = {"names": tuple(json.loads(f.attrs["case"])["names"]["nbrev"])}
        out.update(zip(_NBREV_ROWS, values, strict=True))
        return out


@dataclass(frozen=True, eq=False)
class KeptResults:
    """What a case's full report needs, read back from its kept results.

    Attributes
    ----------
    case_id : str
    assembly : Assembly
        The case's assembly (:meth:`Study.case_assembly`, nothing built).
    model : System
    given : dict
        Analysis name -> result (``gvi``, and ``stability`` when computed), for
        :func:`masst.analyses.run_analyses`.
    """

    case_id: str
    assembly: object
    model: object
    given: dict


def kept_path(cases_dir: Path, case_id: str) -> Path:
    """``cases_dir/<case_id>.kept.h5``."""
    return Path(cases_dir) / f"{case_id}{_KEPT_SUFFIX}"


def _kept_types():
    from ..analyses import GVIRun, LoopAssessment, ModeRow
    from ..analyses.operating_band import OperatingBand
    from ..indices import HarmonicGVIResult, NbRevSummary
    from ..indices.files import GVI_TYPES
    from ..stability.files import POPULATION_TYPES
    from ..sweep import FrequencyResponse

    return (GVIRun, LoopAssessment, FrequencyResponse, NbRevSummary, HarmonicGVIResult,
            OperatingBand, ModeRow, *GVI_TYPES, *POPULATION_TYPES)


def save_kept(path: Path, *, study, case, model, results: dict) -> Path:
    """Write the kept results of ``case`` (see the module's layout), sealed and atomically.

    ``results``: analysis name -> result, as :func:`masst.analyses.run_analyses` gave them
    on ``model``; ``gvi`` and ``stability`` are kept (the others are computed from the
    model without a build or a sweep).
    """
    import dataclasses

    from ..io.h5safe import write_h5
    from ..io.records import write_record
    from ..io.store import model_to_group

    with write_h5(path) as f:
        a = f.attrs
        a["format"], a["format_version"] = KEPT_FORMAT, 1
        a["case_id"], a["fingerprint"], a["masst_version"] = case.id, study.fingerprint, \
            __version__
        model_to_group(model, f.create_group("model"))
        if "gvi" in results:
            write_record(dataclasses.replace(results["gvi"], model=None, hub_loads=None),
                         f.create_group("gvi"))
        if "stability" in results:
            g = f.create_group("stability")
            g.attrs["n"] = len(results["stability"])
            for i, loop in enumerate(results["stability"]):
                write_record(dataclasses.replace(loop, plant=None, pilots=None),
                             g.create_group(str(i)))
    return Path(path)


def load_kept(path: Path, study, case) -> KeptResults | None:
    """The kept results of ``case`` under the study's fingerprint, or None.

    None when the file is missing, damaged, of another case or of another
    fingerprint: the summary then computes the case's report again.
    """
    import dataclasses

    from ..analyses.stability import loop_blocks
    from ..errors import FileFormatError
    from ..io.h5safe import read_h5
    from ..io.records import read_record
    from ..io.store import model_from_group

    path = Path(path)
    if not path.is_file():
        return None
    asm = study.case_assembly(case)
    try:
        with read_h5(path, KEPT_FORMAT, "kept case results") as f:
            if f.attrs["case_id"] != case.id or f.attrs["fingerprint"] != study.fingerprint:
                return None
            types = _kept_types()
            model = model_from_group(f["model"], repr(str(path)))
            given = {}
            if "gvi" in f:
                spec = asm.analysis.gvi
                given["gvi"] = dataclasses.replace(read_record(f["gvi"], types), model=model,
                                                   hub_loads=spec.hub_loads if spec else None)
            if "stability" in f:
                g = f["stability"]
                loops = []
                for i, spec in zip(range(int(g.attrs["n"])), asm.analysis.loops, strict=True):
                    plant, pilots = loop_blocks(model, spec)
                    loops.append(dataclasses.replace(read_record(g[str(i)], types), plant=plant,
                                                     pilots=pilots))
                given["stability"] = loops
    except (FileFormatError, FileNotFoundError, ValueError):
        return None
    return KeptResults(case.id, asm, model, given)


def prune_kept(cases_dir: Path, keep: set[str]) -> None:
    """Remove the kept results of every case not in ``keep`` (the study's best and worst:
    no other case can become either as the study goes on). A file of that name that
    MASST-py did not write is left alone."""
    from ..io.outputs import written_by_masst

    for p in Path(cases_dir).glob(f"*{_KEPT_SUFFIX}"):
        if p.name[:-len(_KEPT_SUFFIX)] not in keep and written_by_masst(p):
            with contextlib.suppress(OSError):
                p.unlink()


def write_error(path: Path, case, exc: BaseException) -> None:
    """Record a failed case (JSON: id, labels, error type, message, traceback)."""
    record = {"case_id": case.id, "labels": dict(case.labels), "error": type(exc).__name__,
              "message": str(exc), "traceback": "".join(traceback.format_exception(exc))}
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(record, indent=1), encoding="utf-8")


def read_error(path: Path) -> dict | None:
    """The record of :func:`write_error`, or None if unreadable."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


@contextlib.contextmanager
def case_locks(lock_file: Path, case_ids):
    """Hold an exclusive POSIX byte-range lock per case id (blocking, sorted order).

    Guards a case against another *process* computing it at the same time: a
    worker left running after its study was killed, or a second run. POSIX
    locks belong to processes; threads of one run never share a case.
    """
    offsets = sorted({int(cid, 16) & 0x7FFF_FFFF_FFFF for cid in case_ids})
    fd = os.open(lock_file, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        for off in offsets:
            fcntl.lockf(fd, fcntl.LOCK_EX, 1, off, os.SEEK_SET)
        yield
    finally:
        os.close(fd)  # releases every lock of this descriptor


def log_event(log_file: Path, event: str, case_id: str, **info) -> None:
    """Append one line ``time event case_id host:pid key=value...`` (one write, O_APPEND)."""
    extra = " ".join(f"{k}={v}" for k, v in info.items())
    line = f"{time.time():.6f} {event} {case_id} {socket.gethostname()}:{os.getpid()} {extra}\n"
    fd = os.open(log_file, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line.encode())
    finally:
        os.close(fd)


def remove_stale(cases_dir: Path, case_ids) -> None:
    """Delete temporary files killed writers left for ``case_ids`` (hold their locks).

    One listing of the folder for all of them (a study's folder holds a file per case).
    """
    leads = tuple(f".{cid}." for cid in ([case_ids] if isinstance(case_ids, str) else case_ids))
    try:
        entries = [e.path for e in os.scandir(cases_dir) if e.name.startswith(leads)]
    except OSError:
        return
    for path in entries:
        with contextlib.suppress(OSError):
            os.unlink(path)
