"""Sealed HDF5 writes and guarded HDF5 reads.

libhdf5 trusts the internal structure of a file. One damaged byte in a global
heap (where variable-length strings live) made HDF5 2.0.0 (h5py 3.16) loop
forever in ``f.attrs["format"]`` -- found by ``tests/test_fuzz_readers.py``; other
damage can crash the process. A Python-level timeout cannot interrupt it. Two
defences, used by every MASST-py HDF5 writer and reader:

seal
    A file written through :func:`write_h5` starts with a 512-byte HDF5 *user
    block* (skipped by every HDF5 reader: h5py, h5dump, MATLAB) that holds the
    SHA-256 and the size of the rest of the file, written once the file is
    complete. :func:`guard_h5` checks it before libhdf5 parses anything; a
    reader that parsed a file whose seal does not match raises
    :class:`~masst.errors.FileFormatError` (:func:`require_intact`) instead of
    returning flipped numbers. A deliberate edit with another tool must be
    re-sealed with :func:`seal_h5`.
probe
    A file without a matching seal (written by another program, or damaged) is
    first opened and read completely in a forked child process with a time
    limit; a hang or a crash of libhdf5 then costs the child, and the caller
    gets ``FileFormatError``. A sealed, intact file skips the probe. Where
    ``os.fork`` is unavailable (Windows) files are parsed directly.

Glossary
--------
user block
    Bytes before the HDF5 superblock, reserved for applications
    (``h5py.File(..., userblock_size=512)``).
seal
    ``b"MASST-PY HDF5 SEAL 1\\n"``, ``sha256=<64 hex>\\n``, ``size=<bytes>\\n``,
    zero padding to 512 bytes; the digest covers bytes 512 to the end.
"""

from __future__ import annotations

import contextlib
import faulthandler
import hashlib
import os
import signal
import time
import warnings
from pathlib import Path

from ..errors import FileFormatError, MasstError
from .atomic import atomic_path

__all__ = ["write_h5", "read_h5", "seal_h5", "seal_state", "guard_h5", "require_intact",
           "USERBLOCK_SIZE", "PROBE_TIME_S"]

#: Size of the user block holding the seal (a power of two >= 512, as HDF5 requires).
USERBLOCK_SIZE = 512
#: Seconds a probe may take for a small file; 1 s more per 20 MB.
PROBE_TIME_S = 10.0
_MAGIC = b"MASST-PY HDF5 SEAL 1\n"
_CHUNK = 1 << 20


def _digest(path: Path) -> tuple[str, int]:
    h = hashlib.sha256()
    size = 0
    with open(path, "rb") as fh:
        fh.seek(USERBLOCK_SIZE)
        while chunk := fh.read(_CHUNK):
            h.update(chunk)
            size += len(chunk)
    return h.hexdigest(), size


def seal_h5(path: str | os.PathLike) -> None:
    """Write the seal of ``path`` (an HDF5 file with a 512-byte user block).

    Call it after a deliberate edit of a MASST-py file with another tool
    (h5py, HDFView), which :func:`guard_h5` would otherwise reject.

    Raises
    ------
    FileFormatError
        The file has no (empty) user block for the seal.
    """
    path = Path(path)
    with open(path, "rb") as fh:
        head = fh.read(USERBLOCK_SIZE)
        fh.seek(USERBLOCK_SIZE)
        superblock = fh.read(8)
    if superblock != b"\x89HDF\r\n\x1a\n" or (head.strip(b"\0") and not head.startswith(_MAGIC)):
        raise FileFormatError(f"{str(path)!r} has no {USERBLOCK_SIZE}-byte user block for a seal "
                              f"(write it with masst.io.h5safe.write_h5)")
    digest, size = _digest(path)
    block = _MAGIC + f"sha256={digest}\nsize={size}\n".encode()
    with open(path, "r+b") as fh:
        fh.write(block.ljust(USERBLOCK_SIZE, b"\0"))
        fh.flush()
        os.fsync(fh.fileno())


def seal_state(path: str | os.PathLike) -> str:
    """``"sealed"`` (seal matches), ``"unsealed"`` (no seal) or ``"damaged"`` (mismatch).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.h5"
    >>> with write_h5(p) as f:
    ...     f["x"] = [1.0, 2.0]
    >>> seal_state(p)
    'sealed'
    >>> with open(p, "r+b") as fh:            # flip one byte of the data
    ...     _ = fh.seek(-1, 2); _ = fh.write(b"!")
    >>> seal_state(p)
    'damaged'
    """
    path = Path(path)
    with open(path, "rb") as fh:
        head = fh.read(USERBLOCK_SIZE)
    if not head.startswith(_MAGIC):
        return "unsealed"
    fields = dict(line.split("=", 1) for line in
                  head[len(_MAGIC):].rstrip(b"\0").decode("ascii", "replace").splitlines()
                  if "=" in line)
    digest, size = _digest(path)
    ok = fields.get("sha256") == digest and fields.get("size") == str(size)
    return "sealed" if ok else "damaged"


def _seal_block(image) -> bytes:
    body = memoryview(image)[USERBLOCK_SIZE:]
    block = _MAGIC + f"sha256={hashlib.sha256(body).hexdigest()}\nsize={len(body)}\n".encode()
    return block.ljust(USERBLOCK_SIZE, b"\0")


@contextlib.contextmanager
def write_h5(path: str | os.PathLike, suffix: str = ".h5", *, clean_stale: bool = True):
    """Yield an ``h5py.File`` to fill; on success it is sealed and written to ``path``.

    The file is built in memory (HDF5 "core" driver) and written with one plain
    write through :func:`masst.io.atomic_path`: on any error -- disk full,
    permission denied, an exception in the block -- the temporary file is
    removed and a previous ``path`` stays as it was. libhdf5 itself never meets
    a disk error: after a failed flush it keeps the file open, retries at every
    garbage collection and crashed the interpreter at exit (h5py 3.16).
    Memory use is the size of the file. ``clean_stale`` is
    :func:`~masst.io.atomic.atomic_path`'s.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.h5"
    >>> with write_h5(p) as f:
    ...     f["x"] = [1.0, 2.0]
    >>> seal_state(p)
    'sealed'
    """
    import h5py

    f = h5py.File(f"masst-{os.getpid()}-{id(path)}-{time.monotonic_ns()}.h5", "w",
                  driver="core", backing_store=False)
    try:
        yield f
        f.flush()
        # the image starts at the superblock; libhdf5 finds it again after the user block
        # (at 512, a place it searches) as h5jam would put it
        image = bytearray(USERBLOCK_SIZE) + f.id.get_file_image()
    finally:
        f.close()
    image[:USERBLOCK_SIZE] = _seal_block(image)
    with atomic_path(path, suffix, clean_stale=clean_stale) as tmp, open(tmp, "wb") as fh:
        fh.write(image)


def _read_all(path: Path) -> None:
    import h5py

    def visit(name, obj):
        for key in obj.attrs:
            obj.attrs[key]
        if isinstance(obj, h5py.Dataset):
            obj[()]

    with h5py.File(path, "r") as f:
        for key in f.attrs:
            f.attrs[key]
        f.visititems(visit)


def _probe(path: Path) -> str | None:
    """Read ``path`` in a forked child; the reason it is unreadable, or None."""
    limit = PROBE_TIME_S + path.stat().st_size / 20e6
    with warnings.catch_warnings():
        # Python 3.12+ warns that fork() with threads running may deadlock the child;
        # the child only runs libhdf5 and ends with os._exit
        warnings.simplefilter("ignore", DeprecationWarning)
        pid = os.fork()
    if pid == 0:  # pragma: no cover - the child process
        code = 0
        try:
            # a crash here is an expected outcome: no fault-handler dump on the caller's stderr
            faulthandler.disable()
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, 2)
            _read_all(path)
        except BaseException:
            code = 1  # an exception is no hang: the caller's own read reports it
        os._exit(code)
    deadline = time.monotonic() + limit
    pause = 0.001
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.monotonic() > deadline:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            return f"libhdf5 did not finish reading it within {limit:.0f} s"
        time.sleep(pause)
        pause = min(2 * pause, 0.05)
    code = os.waitstatus_to_exitcode(status)
    if code < 0:
        return f"libhdf5 crashed reading it (signal {signal.Signals(-code).name})"
    return None


def guard_h5(path: str | os.PathLike, where: str) -> str:
    """Check ``path`` before it is opened with h5py; return its :func:`seal_state`.

    A file that is not sealed, or whose seal does not match, is read in a
    forked child first (hang and crash protection). The caller then parses it
    as usual -- so that structural problems get the reader's own specific
    message -- and calls :func:`require_intact` once it has read the file.

    Parameters
    ----------
    path : path-like
        An existing file.
    where : str
        What the file is, for messages (e.g. ``"modal table 'm.h5'"``).

    Raises
    ------
    FileNotFoundError
        No such file.
    FileFormatError
        libhdf5 hangs or crashes on the file (in the child process).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{where}: no such file {str(path)!r}")
    try:
        state = seal_state(path)
    except OSError as exc:
        raise FileFormatError(f"{where}: cannot be read: {exc}") from None
    if state != "sealed" and hasattr(os, "fork"):
        reason = _probe(path)
        if reason:
            raise FileFormatError(f"{where}: {reason}; the file is damaged or not HDF5")
    return state


def require_intact(state: str, path: str | os.PathLike) -> None:
    """Raise unless ``state`` (from :func:`guard_h5`) is ``"sealed"`` or ``"unsealed"``.

    Raises
    ------
    FileFormatError
        The file was sealed by MASST-py and its bytes changed since: damaged, or
        edited by another tool (re-seal it with :func:`seal_h5` if on purpose).
    """
    if state == "damaged":
        raise FileFormatError(
            f"{str(path)!r} is damaged: its contents changed after MASST-py wrote it (the "
            f"SHA-256 of the file differs from its seal); if it was edited on purpose, "
            f"re-seal it with masst.io.h5safe.seal_h5")


#: What h5py and numpy raise on missing, mistyped or damaged objects of a file.
_READ_ERRORS = (KeyError, IndexError, TypeError, ValueError, OSError, RuntimeError,
                AttributeError, OverflowError, UnicodeDecodeError)


def _text(value):
    return value.decode("utf-8", "replace") if isinstance(value, bytes) else value


@contextlib.contextmanager
def read_h5(path: str | os.PathLike, formats, what: str, *, version: int = 1, oldest: int = 1,
            keep: tuple[type[BaseException], ...] = ()):
    """Yield an ``h5py.File`` of a MASST-py layout, checked; every read error names the file.

    The one read preamble of the MASST-py HDF5 readers: :func:`guard_h5` (hang
    and crash protection), open, check the ``format`` attribute (one of
    ``formats``) and ``format_version`` (an integer from ``oldest`` to ``version``), map
    what h5py raises inside the block to :class:`~masst.errors.FileFormatError`,
    and :func:`require_intact` once the block has read the file.

    Parameters
    ----------
    path : path-like
    formats : str or tuple of str
        The layouts accepted (the ``format`` attribute).
    what : str
        What the file holds, for messages (``"frequency response"``).
    version, oldest : int
        The newest and the oldest ``format_version`` this reader knows.
    keep : tuple of exception types
        MASST-py errors raised in the block that pass unchanged (e.g. ``UnitError``
        naming a channel); any other :class:`~masst.errors.MasstError` is re-raised as
        ``FileFormatError`` with the path.

    Raises
    ------
    FileNotFoundError
        No such file.
    FileFormatError
        Not HDF5, another layout, a newer version, damaged (the seal or the
        structure), or data the block could not read.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.h5"
    >>> with write_h5(p) as f:
    ...     f.attrs["format"], f.attrs["format_version"] = "masst-example", 1
    ...     f["x"] = [1.0, 2.0]
    >>> with read_h5(p, "masst-example", "example") as f:
    ...     f["x"][()].tolist()
    [1.0, 2.0]
    >>> with read_h5(p, "masst-other", "other") as f:
    ...     pass
    Traceback (most recent call last):
    ...
    masst.errors.FileFormatError: '...x.h5' has format 'masst-example', expected 'masst-other'
    """
    import h5py
    from numpy.exceptions import ComplexWarning

    path = Path(path)
    formats = (formats,) if isinstance(formats, str) else tuple(formats)
    if not path.exists():
        raise FileNotFoundError(f"no such file: {str(path)!r}")
    state = guard_h5(path, f"{what} file {str(path)!r}")
    try:
        f = h5py.File(path, "r")
    except (OSError, RuntimeError, ValueError) as exc:
        raise FileFormatError(f"{str(path)!r} is not a readable HDF5 file: {exc}") from None
    expected = " or ".join(repr(x) for x in formats)
    try:
        # complex data where the class wants real numbers: an error, not a silent cast
        with f, warnings.catch_warnings():
            warnings.simplefilter("error", ComplexWarning)
            found = _text(f.attrs.get("format"))
            if found not in formats:
                raise FileFormatError(f"{str(path)!r} has format {found!r}, expected {expected}")
            found_version = f.attrs.get("format_version")
            found_version = found_version.item() if hasattr(found_version, "item") \
                else found_version
            if isinstance(found_version, bool) or not isinstance(found_version, int) \
                    or not oldest <= found_version <= version:
                known = f"version {version}" if oldest == version else \
                    f"versions {oldest} to {version}"
                raise FileFormatError(f"{str(path)!r} has format version {found_version!r}; this "
                                      f"MASST-py reads {known} of {found!r}")
            yield f
    except FileFormatError:
        raise
    except keep:
        raise
    except MasstError as exc:  # a constructor's check on arrays of the file
        raise FileFormatError(f"{str(path)!r}: {exc}") from None
    except (*_READ_ERRORS, ComplexWarning) as exc:
        raise FileFormatError(f"{str(path)!r} is damaged or not a complete {expected} file "
                              f"({type(exc).__name__}: {exc})") from None
    require_intact(state, path)
