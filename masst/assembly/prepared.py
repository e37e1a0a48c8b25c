"""Prepared assemblies: rebuild only the components a parameter set changes.

An assembly file is parsed, validated and resolved once (:func:`masst.load_assembly`);
building it then turns every component into a model and couples them. Between the
cases of a study most components do not change: a component depends only on the
parameters its options name (``$cushion_stiffness``), on its own specification (a
study swaps a pilot by giving one component another type) and, for file components,
on the file. A :class:`PreparedAssembly` keeps each built component under that key
and builds again only those whose key changed; coupling and interconnection are
then redone on the components as they are. The result is the same model, bit for
bit, as a fresh :meth:`Assembly.build <masst.assembly.model.Assembly.build>`
(the same functions on the same inputs).

Examples
--------
>>> import masst
>>> from masst.assembly.prepared import PreparedAssembly
>>> asm = masst.load_assembly(masst.assemblies_dir() / "minimal.yaml")
>>> prep = PreparedAssembly(asm)
>>> a = prep.build()
>>> built = prep.stats["built"]
>>> b = prep.build()                 # nothing rebuilt
>>> bool((b.A == asm.build().A).all()), prep.stats["built"] == built
(True, True)
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Mapping
from pathlib import Path

__all__ = ["PreparedAssembly", "parameters_used", "shared_prepared"]

_MAX_PARTS = 256   # built components kept (a study's pilots x parameter values)
_MAX_SHARED = 8    # assembly files with a shared prepared assembly
_MAX_MECHANICAL = 32   # coupled mechanical blocks kept (a few MB each)
_SHARED: OrderedDict = OrderedDict()
_SHARED_LOCK = threading.Lock()


def parameters_used(spec: Mapping) -> frozenset[str] | None:
    """Names of the parameters a component specification refers to (``$name``).

    None when the component may depend on anything (a sub-assembly's own
    parameters are passed explicitly, so they are covered too).

    Examples
    --------
    >>> sorted(parameters_used({"type": "lumped/chain", "options": {"k": "$stiff",
    ...                         "m": [1.0, "${mass}"]}}))
    ['mass', 'stiff']
    """
    found: set[str] = set()

    def walk(value) -> None:
        if isinstance(value, str):
            if value.startswith("$"):
                found.add(value[1:].strip("{}"))
        elif isinstance(value, Mapping):
            for v in value.values():
                walk(v)
        elif isinstance(value, (list, tuple)):
            for v in value:
                walk(v)

    for key in ("options", "parameters", "inline"):
        walk(spec.get(key))
    return frozenset(found)


_SPECS: dict = {}   # id(spec) -> (spec, its parameters sorted or None, repr(spec))
_SPECS_LOCK = threading.Lock()


def _spec_summary(spec: Mapping) -> tuple:
    """``(sorted parameters_used(spec) or None, repr(spec))``, once per specification
    object: an assembly's component specifications are read-only (a swapped type or an
    option study's value is a new dict), and a build asks for every component's."""
    with _SPECS_LOCK:
        hit = _SPECS.get(id(spec))
    if hit is not None and hit[0] is spec:
        return hit[1], hit[2]
    used = parameters_used(spec)
    summary = (None if used is None else tuple(sorted(used)),
               None if "model" in spec else repr(spec))
    with _SPECS_LOCK:
        _SPECS[id(spec)] = (spec, *summary)   # the spec held: its id stays unique
        while len(_SPECS) > 4 * _MAX_PARTS:
            _SPECS.pop(next(iter(_SPECS)))
    return summary


def shared_prepared(assembly) -> PreparedAssembly:
    """The prepared assembly this process shares for ``assembly``'s file.

    Analyses that rebuild a model at other parameter values (the operating rotor-speed
    band of :func:`masst.analyses.gvi_of_model`, :func:`masst.analyses.run_gvi`) build
    through it, so that the components those values do not reach are built once per
    process, and a rotor built at a band speed is reused by the next analysis of the same
    assembly. Variants of the assembly (:meth:`Assembly.with_parameters`,
    :meth:`Assembly.with_component_type`) share it: pass them as ``assembly`` to
    :meth:`PreparedAssembly.build`. Components are keyed by their specification, the
    parameter values they use and their file's version, so sharing never hands back a
    stale component. The last few assembly files are kept.

    Examples
    --------
    >>> import masst
    >>> asm = masst.load_assembly(masst.assemblies_dir() / "minimal.yaml")
    >>> shared_prepared(asm) is shared_prepared(asm.with_parameters())
    True
    """
    key = str(assembly.file)
    with _SHARED_LOCK:
        prep = _SHARED.get(key)
        if prep is None:
            prep = _SHARED[key] = PreparedAssembly(assembly)
            while len(_SHARED) > _MAX_SHARED:
                _SHARED.popitem(last=False)
        _SHARED.move_to_end(key)
    return prep


class PreparedAssembly:
    """An assembly that rebuilds, on a new parameter set, only what the parameters reach.

    Parameters
    ----------
    assembly : Assembly
        From :func:`masst.load_assembly`.

    Attributes
    ----------
    stats : dict
        ``built`` and ``reused`` component counts since creation, and
        ``coupled_reused``: builds that found their structures already coupled.

    Notes
    -----
    Thread-safe: the cache is guarded by a lock (components are built outside it).
    """

    def __init__(self, assembly):
        self.assembly = assembly
        self._parts: OrderedDict = OrderedDict()
        self._growing: OrderedDict = OrderedDict()   # id(part) -> (part, growing poles)
        # ids of the structures and the links -> (the structures, their mechanical block)
        self._mechanical: OrderedDict = OrderedDict()
        self._lock = threading.Lock()
        self.stats = {"built": 0, "reused": 0, "coupled_reused": 0}

    def components_reached(self, parameter: str, assembly=None) -> list[str]:
        """The components whose model depends on ``parameter``."""
        asm = assembly or self.assembly
        return [n for n, spec in asm.component_specs.items()
                if (used := parameters_used(spec)) is None or parameter in used]

    def build(self, assembly=None, **overrides):
        """The model at these parameter values, as :meth:`Assembly.build` gives it.

        Parameters
        ----------
        assembly : Assembly, optional
            A variant of the prepared assembly (e.g. from
            :meth:`Assembly.with_component_type`); components whose
            specification it shares are reused too.
        **overrides
            Parameter values, as for :meth:`Assembly.build`.
        """
        from .model import _build_component

        asm = assembly or self.assembly
        params = asm.resolve_parameters(**overrides)

        def part_of(name: str, spec: Mapping):
            key = self._key(asm, name, spec, params)
            if key is None:
                return _build_component(name, spec, params, asm)
            with self._lock:
                hit = self._parts.get(key)
                if hit is not None:
                    self._parts.move_to_end(key)
                    self.stats["reused"] += 1
                    return hit[1]
            part = _build_component(name, spec, params, asm)
            with self._lock:
                self._parts[key] = (spec, part)   # the spec held: a model's id stays unique
                self.stats["built"] += 1
                while len(self._parts) > _MAX_PARTS:
                    self._parts.popitem(last=False)
            return part

        return asm._assemble(params, part_of, self._growing_poles, self._coupled)

    def _coupled(self, structures: list, links: list, make):
        """The mechanical block of these structure objects, coupled once: cases that
        differ only in signal blocks (a pilot's feedthrough) or in parameters no
        structure uses share it (``make(structures, links)`` builds it)."""
        try:
            key = (tuple(id(s) for s in structures), tuple(tuple(link) for link in links))
            hash(key)
        except TypeError:
            return make(structures, links)
        with self._lock:
            hit = self._mechanical.get(key)
            if hit is not None:
                self._mechanical.move_to_end(key)
                self.stats["coupled_reused"] += 1
                return hit[1]
        block = make(structures, links)
        with self._lock:   # the structures held: their ids stay unique
            self._mechanical[key] = (tuple(structures), block)
            while len(self._mechanical) > _MAX_MECHANICAL:
                self._mechanical.popitem(last=False)
        return block

    def _growing_poles(self, part):
        """:func:`~masst.assembly.model.growing_poles`, once per component object."""
        from .model import growing_poles

        with self._lock:
            hit = self._growing.get(id(part))
            if hit is not None and hit[0] is part:
                return hit[1]
        entry = growing_poles(part)
        with self._lock:
            self._growing[id(part)] = (part, entry)   # the part held: its id stays unique
            while len(self._growing) > _MAX_PARTS:
                self._growing.popitem(last=False)
        return entry

    @staticmethod
    def _key(asm, name: str, spec: Mapping, params: Mapping[str, float]):
        used, plain = _spec_summary(spec)
        if used is None:
            return None
        values = tuple((p, params[p]) for p in used if p in params)
        if len(values) != len(used):
            return None   # a name that is not a parameter: let the builder report it
        file_part = None
        if "file" in spec:
            from ..yaml_cache import file_key

            file_part = file_key(Path(spec["_base"]) / spec["file"])
            if file_part is None:
                return None
        if "model" in spec:   # a model object given in code (held by the cache entry)
            fingerprint = ("model", id(spec["model"]), repr(spec.get("rename")))
        else:                 # plain data from the file (a swapped type gives a new dict)
            fingerprint = plain
        return (str(asm.file), name, fingerprint, values, file_part)
