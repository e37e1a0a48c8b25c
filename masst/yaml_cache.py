"""Parsed YAML files kept while they do not change (no public API).

Component tables and assembly files are read again on every build; parsing them
with PyYAML's pure-Python scanner costs more than the rest of a build. Files are
parsed once per (resolved path, modification time, size) with libyaml's C
parser where PyYAML was built with it, and callers get a deep copy (they may
change what they get). Errors are never cached: a file that fails to parse is
read again by the caller's own (pure-Python) path, so messages and line
numbers stay those of that path.
"""

from __future__ import annotations

import copy
import threading
from pathlib import Path

import yaml

__all__ = ["SafeLoader", "cached", "file_key"]

#: libyaml's parser with PyYAML's safe constructor, or the pure-Python one
SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_CACHE: dict = {}
_LOCK = threading.Lock()
_MAX_ENTRIES = 256


def file_key(path: str | Path) -> tuple | None:
    """``(resolved path, mtime_ns, size)`` of a file, None when it cannot be stat'ed."""
    try:
        p = Path(path).resolve()
        st = p.stat()
    except OSError:
        return None
    return (str(p), st.st_mtime_ns, st.st_size)


def cached(kind: str, path: str | Path, parse):
    """``parse(path)`` once per file version; a deep copy of the result each call.

    ``kind`` separates the parsers that read the same file. Exceptions of
    ``parse`` propagate and nothing is stored.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "a.yaml"
    >>> _ = f.write_text("x: [1, 2]\\n")
    >>> first = cached("doc", f, lambda p: yaml.load(p.read_text(), Loader=SafeLoader))
    >>> first["x"].append(3)          # the caller's copy
    >>> cached("doc", f, lambda p: None)
    {'x': [1, 2]}
    """
    key = file_key(path)
    if key is None:
        return parse(Path(path))
    full = (kind, *key)
    with _LOCK:
        hit = _CACHE.get(full, _CACHE)
    if hit is not _CACHE:
        return copy.deepcopy(hit)
    value = parse(Path(path))
    if file_key(path) == key:   # unchanged while read
        with _LOCK:
            if len(_CACHE) >= _MAX_ENTRIES:
                _CACHE.pop(next(iter(_CACHE)))
            _CACHE[full] = copy.deepcopy(value)
    return value
