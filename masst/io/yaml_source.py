"""Safe YAML loading that keeps the line of every key, and located problems.

Glossary
--------
path
    The key path of a value inside a document, a tuple of keys and list
    indices, e.g. ``("components", "seat", "options", "k_s")``.
Locations
    ``{path: line}`` with 1-based line numbers of the YAML source.
Problem
    One validation finding with its file, line and key path; a
    :class:`SpecError` carries every problem found, so a user fixes them all
    in one pass.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import yaml

from ..errors import ValidationError

__all__ = ["Problem", "SpecError", "Located", "load_located", "MAX_BYTES", "MAX_CHARS",
           "MAX_DEPTH", "MAX_VALUES"]

#: Limits of a specification file: size (checked before reading: the largest shipped file
#: is a few kB, and parsing a megabyte already takes seconds), nesting depth, values after
#: alias expansion.
MAX_BYTES = 1_000_000
MAX_CHARS = MAX_BYTES
MAX_DEPTH = 64
MAX_VALUES = 200_000
_ALIAS = re.compile(r"(^|[\s\[{,:-])\*[^\s,\]}]")


@dataclass(frozen=True)
class Problem:
    """One problem in a specification file."""

    file: str
    line: int | None
    path: tuple
    message: str

    def __str__(self) -> str:
        where = self.file + (f":{self.line}" if self.line else "")
        key = ".".join(str(p) for p in self.path)
        return f"{where}: {key + ': ' if key else ''}{self.message}"


class SpecError(ValidationError):
    """An invalid YAML assembly or study file; :attr:`problems` lists every finding."""

    def __init__(self, problems: Iterable[Problem]):
        self.problems = tuple(sorted(problems, key=lambda p: (p.file, p.line or 0)))
        n = len(self.problems)
        head = f"{n} problem{'s' if n != 1 else ''} found"
        super().__init__(head + ":\n" + "\n".join(f"  {p}" for p in self.problems))


@dataclass(frozen=True)
class Located:
    """A parsed YAML document with the line of each key path."""

    data: object
    lines: dict
    file: str

    def line(self, path: tuple) -> int | None:
        """Line of ``path``, or of its closest located parent."""
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), None)

    def problem(self, path: tuple, message: str) -> Problem:
        """A :class:`Problem` located at ``path``."""
        return Problem(self.file, self.line(path), tuple(path), message)


def load_located(path: str | Path, text: str | None = None) -> Located:
    """Parse a YAML file safely (no arbitrary objects) keeping key lines.

    A file is parsed once per version (path, modification time, size): sub-assembly
    files are read on every build. Errors are not kept (each call reports them anew).

    ``text``, when given, is the document (read from standard input, say) and
    ``path`` only names it in messages.

    Raises
    ------
    SpecError
        Unreadable file, YAML syntax error (with its line), duplicate keys
        (each one listed), or a document that is not a mapping.
    """
    if text is not None:  # a document not in a file: nothing to cache
        return _parse_located(path, text)
    from ..yaml_cache import cached

    return cached("located", path, _parse_located)


def _parse_located(path: Path, text: str | None = None) -> Located:
    path = Path(path)
    fname = str(path)
    try:
        size = path.stat().st_size if text is None else len(text.encode("utf-8"))
        if size > MAX_BYTES and (text is not None or path.is_file()):
            raise SpecError([Problem(fname, None, (), f"the file has {size} bytes; assembly and "
                                     f"study files are limited to {MAX_BYTES} (large tables "
                                     f"belong in .h5 or .csv files the YAML names)")])
        if text is None:
            text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecError([Problem(fname, None, (), "file not found")]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError([Problem(fname, None, (), f"cannot read the file: {exc}")]) from None
    if len(text) > MAX_CHARS:  # a file that grew while read
        raise SpecError([Problem(fname, None, (), f"the file has {len(text)} characters; "
                                 f"assembly and study files are limited to {MAX_CHARS}")])
    aliases = _ALIAS.search(text) is not None
    loader = None
    try:
        # the constructor already scans the text for characters YAML forbids (ReaderError)
        loader = yaml.SafeLoader(text)
        node = loader.get_single_node()
        if node is None:
            raise SpecError([Problem(fname, 1, (), "the file is empty")])
        lines: dict = {}
        problems: list[Problem] = []
        data = _convert(loader, node, (), lines, problems, fname, [0, aliases])
    except RecursionError:
        # PyYAML's composer recurses once per nesting level
        raise SpecError([Problem(fname, None, (), f"the document is nested too deeply (more "
                                 f"than {MAX_DEPTH} levels)")]) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        msg = " ".join(str(x) for x in (exc.context, exc.problem) if x)
        if exc.context_mark is not None and exc.problem_mark is not None \
                and exc.context_mark.line != exc.problem_mark.line:
            msg += f" (the construct began on line {exc.context_mark.line + 1})"
        raise SpecError([Problem(fname, line, (), f"YAML syntax error: {msg}")]) from None
    except yaml.YAMLError as exc:
        raise SpecError([Problem(fname, None, (), f"YAML error: {exc}")]) from None
    finally:
        if loader is not None:
            loader.dispose()
    if problems:
        raise SpecError(problems)
    if not isinstance(data, dict):
        raise SpecError([Problem(fname, 1, (), "the document must be a mapping of keys")])
    return Located(data, lines, fname)


def _convert(loader, node, path, lines, problems, fname, count):
    # aliases are expanded here: bound the depth and the number of values, so that a
    # 'billion laughs' document (nested aliases) is rejected instead of exhausting memory
    count[0] += 1
    if count[0] > MAX_VALUES:
        how = ("expands (through its YAML aliases) to" if count[1] else "has")
        raise SpecError([Problem(fname, node.start_mark.line + 1, path, f"the document {how} "
                                 f"more than {MAX_VALUES} values")])
    if len(path) > MAX_DEPTH:
        raise SpecError([Problem(fname, node.start_mark.line + 1, path[:MAX_DEPTH],
                                 f"the document is nested too deeply (more than {MAX_DEPTH} "
                                 f"levels)")])
    lines.setdefault(path, node.start_mark.line + 1)
    if node.tag not in loader.yaml_constructors:
        # the safe loader builds no Python objects; say so rather than let the value fail
        # a type check later (a tag on a list or mapping would otherwise be ignored)
        tag = node.tag.replace("tag:yaml.org,2002:", "!!")
        problems.append(Problem(fname, node.start_mark.line + 1, path, f"the YAML tag {tag!r} "
                                f"is refused: only plain YAML values are read (no tags that "
                                f"construct objects)"))
        return None
    if isinstance(node, yaml.MappingNode):
        loader.flatten_mapping(node)
        out = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                problems.append(Problem(fname, key_node.start_mark.line + 1, path,
                                        "mapping keys must be plain scalars"))
                continue
            key = loader.construct_object(key_node)
            if not isinstance(key, (str, int, float, bool)) or key is None:
                key = str(key)
            sub = path + (key,)
            if key in out:
                problems.append(Problem(fname, key_node.start_mark.line + 1, sub,
                                        f"duplicate key {key!r} (first on line {lines[sub]})"))
                continue
            lines[sub] = key_node.start_mark.line + 1
            out[key] = _convert(loader, value_node, sub, lines, problems, fname, count)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_convert(loader, item, path + (i,), lines, problems, fname, count)
                for i, item in enumerate(node.value)]
    return loader.construct_object(node, deep=True)
