"""Atomic outputs: a file or a folder appears complete, or not at all.

Every MASST-py writer goes through :func:`atomic_path` (files) or
:func:`atomic_folder` (report folders): the output is written under a hidden
temporary name beside the target, flushed to disk, and renamed over the target
only when complete. On an exception -- disk full, permission denied, a bug, a
``KeyboardInterrupt`` -- the temporary is removed and a previous target is left
as it was. A process killed outright (``SIGKILL``, power loss) cannot clean up:
its temporary stays, hidden, and the next write of the same target on the same
machine removes it (the temporary's name carries the writer's host and process
id, and only temporaries of processes that no longer exist are removed).

Glossary
--------
temporary name
    ``.<target name>.<host tag>-<pid>.<random><suffix>`` in the target's folder.
exchange
    Linux ``renameat2(RENAME_EXCHANGE)``: two paths swap in one step, so a
    folder is replaced with no moment where neither old nor new exists. Where
    it is unavailable the old folder is first renamed aside (a short window in
    which a killed process leaves the old report under its temporary name; the
    next write puts it back).
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import functools
import os
import shutil
import socket
import tempfile
import zlib
from pathlib import Path

__all__ = ["atomic_path", "atomic_folder", "remove_stale_temporaries", "default_mode"]

_HOST = format(zlib.crc32(socket.gethostname().encode()), "08x")


@functools.lru_cache(maxsize=1)
def _umask() -> int:
    # os.umask can only be read by setting it; do it once per process
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def default_mode(directory: bool = False) -> int:
    """Permissions a newly created file (or folder) would get under the umask."""
    return (0o777 if directory else 0o666) & ~_umask()


def _prefix(name: str) -> str:
    return f".{name}.{_HOST}-{os.getpid()}."


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_stale_temporaries(folder: str | os.PathLike, name: str) -> list[str]:
    """Remove temporaries of ``folder/name`` left by killed writers on this host.

    A folder target missing because its writer was killed between the two
    renames of the fallback swap is restored from its saved copy first.
    Returns the names removed (or restored).
    """
    folder = Path(folder)
    lead = f".{name}.{_HOST}-"
    done = []
    try:
        entries = [e for e in os.scandir(folder) if e.name.startswith(lead)]
    except OSError:
        return done
    for entry in entries:
        pid = entry.name[len(lead):].split(".", 1)[0]
        if not pid.isdigit() or int(pid) == os.getpid() or _alive(int(pid)):
            continue
        with contextlib.suppress(OSError):
            if entry.name.endswith(".old") and not (folder / name).exists():
                os.replace(entry.path, folder / name)  # the previous report, put back
            elif entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path)
            else:
                os.unlink(entry.path)
            done.append(entry.name)
    return done


def _folder_of(path: Path) -> Path:
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise FileNotFoundError(f"output folder {str(folder)!r} does not exist")
    return folder


def _fsync(path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _with_target(exc: OSError, path: Path, tmp: Path | None = None) -> OSError:
    """The same error, its message naming the output (h5py and numpy name the temporary)."""
    text = exc.strerror if exc.errno is not None and exc.strerror else str(exc)
    if tmp is not None and str(tmp) in text:
        # an error inside a temporary folder: name the file of the target folder
        text = text.replace(str(tmp), str(path))
    elif str(path) in str(exc):
        return exc
    else:
        text = f"cannot write {str(path)!r}: {text}"
    return type(exc)(exc.errno, text) if exc.errno is not None else type(exc)(text)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = "", *, clean_stale: bool = True):
    """Yield a temporary path beside ``path``; rename it to ``path`` on success.

    Temporaries of ``path`` left by killed writers are removed first
    (:func:`remove_stale_temporaries`, one listing of the folder) unless
    ``clean_stale`` is False: a writer of many files into one folder (a batch
    study's case files) cleans them once for all its files, since a listing
    per file would make the study's writes quadratic in its size.

    On any exception the temporary file is removed and ``path`` is untouched;
    an ``OSError`` is re-raised (same class and errno) with a message naming
    ``path``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(d / "out.txt") as tmp:
    ...     _ = pathlib.Path(tmp).write_text("done")
    >>> (d / "out.txt").read_text()
    'done'
    """
    path = Path(path)
    if path.is_dir():  # checked first: no temporary is created for an impossible rename
        raise IsADirectoryError(errno.EISDIR, f"cannot write {str(path)!r}: it is an existing "
                                f"folder; give a file name")
    folder = _folder_of(path)
    if clean_stale:
        remove_stale_temporaries(folder, path.name)
    try:
        fd, tmp = tempfile.mkstemp(prefix=_prefix(path.name), suffix=suffix or ".tmp",
                                   dir=folder)
    except OSError as exc:
        raise _with_target(exc, path) from None
    os.close(fd)
    try:
        yield tmp
        # mkstemp makes the file private (0600); give it the usual permissions
        os.chmod(tmp, default_mode())
        _fsync(tmp)  # the data must be on disk before the rename makes it the file
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        new = _with_target(exc, path)
        if new is exc:
            raise
        raise new from exc
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2); False where unsupported."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EXDEV):
        return False  # filesystem or kernel without RENAME_EXCHANGE
    raise OSError(err, os.strerror(err), str(b))


@contextlib.contextmanager
def atomic_folder(target: str | os.PathLike):
    """Yield a temporary folder that replaces ``target`` when the block succeeds.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_folder(d / "report") as tmp:
    ...     _ = (tmp / "index.html").write_text("<p>done</p>")
    >>> sorted(p.name for p in d.iterdir())
    ['report']
    """
    target = Path(target)
    if (target.exists() or target.is_symlink()) and not target.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, f"cannot write folder {str(target)!r}: it is an "
                                 f"existing file")
    if not target.name or target.resolve() == Path.cwd().resolve():
        raise OSError(errno.EBUSY, f"cannot replace folder {str(target)!r} as a whole (the "
                      f"current folder); write into it with masst.io.outputs.owned_folder")
    parent = _folder_of(target)
    remove_stale_temporaries(parent, target.name)
    try:
        tmp = Path(tempfile.mkdtemp(prefix=_prefix(target.name), dir=parent))
    except OSError as exc:
        raise _with_target(exc, target) from None
    try:
        yield tmp
        os.chmod(tmp, default_mode(directory=True))
        if target.exists() and _exchange(tmp, target):
            shutil.rmtree(tmp, ignore_errors=True)  # tmp now holds the previous folder
            return
        aside = None
        if target.exists():
            aside = Path(f"{tmp}.old")
            os.replace(target, aside)
        os.replace(tmp, target)
        if aside is not None:
            shutil.rmtree(aside, ignore_errors=True)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        aside = Path(f"{tmp}.old")
        if aside.exists() and not target.exists():
            os.replace(aside, target)  # the second rename failed: the previous folder stays
        new = _with_target(exc, target, tmp)
        if new is exc:
            raise
        raise new from exc
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
