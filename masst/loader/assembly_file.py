"""YAML assembly files: reading and validation with locations; produces an :class:`Assembly`.

The schema (``masst/schema/assembly-v1.json``, documented in
``docs/assembly-files.md``) is checked with :mod:`jsonschema`; the semantic
checks (known component types and options, units, references between
components, connections, analysis signals) follow, and every problem is
reported at once with file, line and key path (:class:`SpecError`).

The domain model and its building live in :mod:`masst.assembly.model`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

from ..assembly.model import Assembly, Parameter, option_value
from ..errors import (
    MasstError,
    NameLookupError,
    UnitError,
    ValidationError,
    did_you_mean,
)
from ..io import units as _units
from ..io.units import number_and_unit
from ..io.yaml_source import Located, Problem, SpecError, load_located
from ..parts.biodynamics.kit import KIT_OUTPUTS
from ..parts.component_types import PILOT_KIT, PILOT_KIT_OPTIONS, component_types, get_type
from .analysis_spec import parse_analysis

__all__ = ["load_assembly", "SpecError", "schema_problems"]

_MECH_BLOCK = "mech"


# --------------------------------------------------------------------------------------
# loading and static validation


def _schema() -> dict:
    text = resources.files("masst").joinpath("schema/assembly-v1.json").read_text("utf-8")
    return json.loads(text)


def _schema_problems(src: Located, data, schema) -> list[Problem]:
    if _valid_at_once(data, schema):
        return []
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema)
    problems = []
    for err in sorted(validator.iter_errors(data), key=lambda e: list(map(str, e.absolute_path))):
        path = tuple(err.absolute_path)
        if err.validator == "additionalProperties":
            allowed = list(err.schema.get("properties", {}))
            extra = [k for k in err.instance if k not in allowed]
            for key in extra:
                hint = did_you_mean(str(key), allowed,
                                    otherwise=f"; valid keys: {', '.join(allowed)}")
                problems.append(src.problem(path + (key,), f"unknown key {key!r}{hint}"))
        elif err.validator == "oneOf" and len(path) == 2 and path[0] == "components":
            found = err.instance if isinstance(err.instance, Mapping) else {}
            keys = [k for k in ("type", "file", "inline") if k in found]
            problems.append(src.problem(path, "a component needs exactly one of 'type', 'file' or "
                                        f"'inline' (found {keys or 'none'})"))
        elif err.validator in ("oneOf", "anyOf") and isinstance(err.instance, Mapping) and any(
                sub.validator == "additionalProperties" for sub in err.context):
            # a mapping where a quantity is expected: say which keys are wrong
            sub = next(e for e in err.context if e.validator == "additionalProperties")
            allowed = list(sub.schema.get("properties", {}))
            for key in (k for k in err.instance if k not in allowed):
                hint = did_you_mean(str(key), allowed,
                                    otherwise=f"; valid keys: {', '.join(allowed)}")
                problems.append(src.problem(path + (key,), f"unknown key {key!r}{hint}"))
        elif err.validator == "oneOf":
            problems.append(src.problem(path, f"{err.instance!r} is not valid here: expected a "
                                        f"number, a string like '330 rpm' or {{value, unit}}"))
        elif err.validator == "required":
            problems.append(src.problem(path, err.message.replace("property", "key")))
        else:
            problems.append(src.problem(path, err.message))
    return problems


schema_problems = _schema_problems  # public: the study-file loader validates with it too

#: jsonschema-rs validators by schema text (a schema is compiled once per process)
_FAST_VALIDATORS: dict[str, object] = {}


def _valid_at_once(data, schema) -> bool:
    """Whether jsonschema-rs (compiled, Draft 2020-12) finds ``data`` valid.

    A valid document, the usual case, is then accepted without importing the
    ``jsonschema`` package (with its metaschema registry and format checkers, about
    70 ms of every command that reads an assembly file) and without its pure-Python
    validation (about 20 ms for the reference helicopter). Anything else -- an invalid
    document, a value jsonschema-rs cannot represent, no jsonschema-rs -- goes to
    ``jsonschema``, which reports every problem with its key path: the messages never
    come from here. YAML mapping keys that are not strings (the harmonic numbers of a
    hub-load spectrum) are checked as their ``str``: no property of the schemas is named
    like a number and no pattern matches one, so a key that ``jsonschema`` counts as an
    additional property is one here too
    (``tests/test_assembly_file.py`` checks both, and that a document valid here is valid
    for ``jsonschema``, on mutated files).
    """
    try:
        import jsonschema_rs
    except ImportError:
        return False
    text = json.dumps(schema, sort_keys=True)
    validator = _FAST_VALIDATORS.get(text)
    if validator is None:
        validator = _FAST_VALIDATORS[text] = jsonschema_rs.validator_for(schema)
    try:
        return bool(validator.is_valid(_string_keys(data)))
    except (ValueError, TypeError, OverflowError, RecursionError):
        return False


def _string_keys(value):
    """``value`` with the keys of its mappings as strings (finite numbers by ``str``); a
    mapping key of another type (a boolean, null, a sequence) raises ``TypeError``."""
    if isinstance(value, Mapping):
        out = {}
        for key, item in value.items():
            if not isinstance(key, str):
                if isinstance(key, bool) or not isinstance(key, (int, float)) or \
                        not math.isfinite(key):
                    raise TypeError(f"mapping key {key!r}")
                key = str(key)   # starts with a digit or "-"
            if key in out:   # 5 and "5" in one mapping
                raise TypeError(f"mapping key {key!r} twice")
            out[key] = _string_keys(item)
        return out
    if isinstance(value, list):
        return [_string_keys(item) for item in value]
    return value


def _parse_parameters(src: Located, raw: Mapping, problems: list) -> dict[str, Parameter]:
    out = {}
    for name, spec in (raw or {}).items():
        path = ("parameters", name)
        try:
            number, unit = number_and_unit(spec)
            if unit:
                _units.convert(1.0, unit, _units.si_unit(unit))
            si = _units.convert(number, unit, _units.si_unit(unit)) if unit else number
            desc = spec.get("description", "") if isinstance(spec, Mapping) else ""
            lo = spec.get("min") if isinstance(spec, Mapping) else None
            hi = spec.get("max") if isinstance(spec, Mapping) else None
            conv = (lambda v, u=unit: _units.convert(v, u, _units.si_unit(u)) if u
                    else _units.finite_number(v))
            out[name] = Parameter(name, si, unit, desc, None if lo is None else conv(lo),
                                  None if hi is None else conv(hi))
            why = out[name].range_problem(si)
            if why is not None:
                problems.append(src.problem(path, why.replace(f"parameter {name!r} = ",
                                                              "the default ", 1)))
        except (UnitError, ValueError, KeyError, TypeError) as exc:
            problems.append(src.problem(path, str(exc)))
    return out


def load_assembly(path: str | Path, text: str | None = None) -> Assembly:
    """Read and validate an assembly file.

    Parameters
    ----------
    path : path-like or str
        The YAML file (schema ``masst_assembly: 1``), or the name of a shipped
        assembly (``"reference"``, ``"seed001_heave_coning"``, ...; see
        :func:`masst.data_paths.shipped_assemblies`).
    text : str, optional
        The document itself (e.g. from standard input); ``path`` then names it in
        messages and its folder is where relative file names are looked up.

    Returns
    -------
    Assembly
        With ``.build(**parameters) -> System`` and ``.analysis``.

    Raises
    ------
    SpecError
        Every problem found (syntax, unknown keys with the closest valid key,
        wrong units, unknown component types or options, dangling references,
        duplicate names, analysis signals that are not outputs), each with
        file, line and key path.

    Examples
    --------
    >>> import masst
    >>> asm = masst.load_assembly(masst.assemblies_dir() / "minimal.yaml")
    >>> sys = asm.build()
    >>> sys.outputs
    ('mass_az',)
    >>> masst.load_assembly("reference").name
    'reference_helicopter'
    """
    from ..data_paths import assembly_path

    path = assembly_path(path) if text is None else Path(path)
    src = load_located(path, text)
    schema = _schema()
    problems = _schema_problems(src, src.data, schema)
    bad = {p.path for p in problems}
    if any(len(p) < 2 for p in bad):
        raise SpecError(problems)  # top-level trouble: nothing below can be trusted
    # go on with the sections the schema accepted, so every problem is reported at once
    # a section (other than components and parameters, filtered entry by entry below) with
    # any schema problem is left out: the checks below trust the types the schema guarantees
    data = {k: v for k, v in src.data.items() if k in ("components", "parameters")
            or not any(p[:1] == (k,) for p in bad)}
    data["components"] = {n: c for n, c in src.data["components"].items()
                          if not any(p[:2] == ("components", n) for p in bad)}
    data["parameters"] = {n: v for n, v in src.data.get("parameters", {}).items()
                          if not any(p[:2] == ("parameters", n) for p in bad)}
    bad_components = {p[1] for p in bad if p[0] == "components" and len(p) > 1}
    components: dict[str, dict] = {}
    params_raw: dict = {}
    sources: dict[str, Located] = {}
    for i, inc in enumerate(data.get("include", [])):
        inc_path = (path.parent / inc).resolve()
        try:
            lib = load_located(inc_path)
        except SpecError as exc:
            problems.append(src.problem(("include", i), f"cannot include {inc!r}: "
                                        f"{exc.problems[0].message}"))
            continue
        lib_problems = _library_problems(lib, schema)
        problems.extend(lib_problems)
        if lib_problems:
            continue
        for name, spec in lib.data.get("components", {}).items():
            if name in components:
                problems.append(lib.problem(("components", name), f"duplicate component name "
                                            f"{name!r} (also in an earlier include)"))
            components[name] = dict(spec, base_dir=str(inc_path.parent))
            sources[name] = lib
        params_raw.update(lib.data.get("parameters", {}))
    for name, spec in data["components"].items():
        if name in components:
            problems.append(src.problem(("components", name), f"duplicate component name {name!r} "
                                        f"(already defined in an included file)"))
        components[name] = dict(spec, base_dir=str(path.parent))
        sources[name] = src
    params_raw.update(data.get("parameters", {}))
    parameters = _parse_parameters(src, params_raw, problems)

    for name, spec in components.items():
        problems.extend(_component_problems(sources[name], name, spec, parameters))

    mechanical = tuple((tuple(pair), ("mechanical", i)) for i, pair in
                       enumerate(data.get("mechanical", [])))
    signals = tuple((tuple(pair), ("signals", i)) for i, pair in enumerate(data.get("signals", [])))
    inputs = {n: [t] if isinstance(t, str) else list(t) for n, t in data.get("inputs", {}).items()}
    outputs = {n: [t] if isinstance(t, str) else list(t) for n, t in data.get("outputs", {}).items()}

    def check_ref(sig: str, path: tuple) -> None:
        comp = sig.lstrip("+-").partition(".")[0]
        if comp in bad_components:
            return
        if "." not in sig:
            problems.append(src.problem(path, f"{sig!r} must be 'component.signal'"))
        elif comp not in components:
            hint = did_you_mean(comp, components)
            problems.append(src.problem(path, f"unknown component {comp!r}{hint}"))

    seen_pairs = {}
    for pair, where in mechanical + signals:
        for k, end in enumerate(pair):
            check_ref(end, where + (k,))
        key = (where[0], frozenset(pair) if where[0] == "mechanical" else pair)
        if key in seen_pairs:
            problems.append(src.problem(where, f"connection {list(pair)} repeats "
                                        f"{where[0]}[{seen_pairs[key]}]"))
        seen_pairs.setdefault(key, where[1])
    for section, table in (("inputs", inputs), ("outputs", outputs)):
        for n, sigs in table.items():
            for i, s in enumerate(sigs):
                check_ref(s, (section, n, i) if len(sigs) > 1 else (section, n))
    clash = sorted(set(inputs) & set(outputs))
    for n in clash:
        problems.append(src.problem(("outputs", n), f"{n!r} is both an input and an output name"))

    out_names = tuple(outputs)
    if any(spec.get("type") == PILOT_KIT for spec in components.values()):
        out_names += tuple(n for n in KIT_OUTPUTS if n not in outputs)
    analysis = None
    try:
        analysis = parse_analysis(data.get("analysis", {}), src, parameters, out_names,
                                  tuple(inputs), problems)
    except MasstError as exc:
        problems.append(src.problem(("analysis",), str(exc)))
    if problems:
        raise SpecError(problems)
    return Assembly(name=data["name"], description=data.get("description", ""), file=path,
                    parameters=parameters, analysis=analysis, component_specs=components,
                    mechanical_links=mechanical, signal_links=signals, input_map=inputs,
                    output_map=outputs, source=src, component_checker=_component_problems,
                    file_loader=_load_component_file)


def _load_component_file(path: Path):
    """A ``file:`` component: a sub-assembly (.yaml) or a saved model (.h5)."""
    if path.suffix in (".yaml", ".yml"):
        return load_assembly(path)
    from ..io.store import load_model

    return load_model(path)


def _library_problems(lib: Located, schema: dict) -> list[Problem]:
    data = lib.data
    problems = []
    allowed = {"masst_library", "description", "components", "parameters"}
    for key in data:
        if key not in allowed:
            hint = did_you_mean(str(key), sorted(allowed))
            problems.append(lib.problem((key,), f"unknown key {key!r} in a component library{hint}"))
    if data.get("masst_library") != 1:
        problems.append(lib.problem(("masst_library",), "a component library file needs "
                                    "'masst_library: 1'"))
    sub = {"type": "object", "$defs": schema["$defs"], "properties": {
        "components": schema["properties"]["components"],
        "parameters": schema["properties"]["parameters"]}}
    problems.extend(_schema_problems(lib, {k: v for k, v in data.items()
                                           if k in ("components", "parameters")}, sub))
    return problems


def _component_problems(src: Located, name: str, spec: dict, parameters) -> list[Problem]:
    path = ("components", name)
    problems = []
    options = spec.get("options", {}) or {}
    if spec.get("type") == PILOT_KIT:
        for opt in options:
            if opt not in PILOT_KIT_OPTIONS:
                hint = did_you_mean(opt, PILOT_KIT_OPTIONS,
                                    otherwise=f"; valid options: {', '.join(PILOT_KIT_OPTIONS)}")
                problems.append(src.problem(path + ("options", opt), f"unknown option {opt!r} of "
                                            f"'pilot/kit'{hint}"))
        return problems
    if "type" in spec:
        ctype = get_type(spec["type"])
        if ctype is None:
            from .. import library

            if spec["type"] in library.names():
                if options:
                    problems.append(src.problem(path + ("options",), f"library block "
                                                f"{spec['type']!r} takes no options"))
                return problems
            known = list(_all_type_names())
            hint = did_you_mean(spec["type"], known, otherwise="; run 'masst components' for the list")
            problems.append(src.problem(path + ("type",), f"unknown component type "
                                        f"{spec['type']!r}{hint}"))
            return problems
        for opt, raw in options.items():
            opath = path + ("options", opt)
            if opt not in ctype.options:
                hint = did_you_mean(opt, ctype.options,
                                    otherwise=f"; valid options: {', '.join(ctype.options) or 'none'}")
                problems.append(src.problem(opath, f"unknown option {opt!r} of {ctype.name!r}{hint}"))
                continue
            try:
                option_value(raw, ctype.options[opt].unit, parameters, opt)
            except (UnitError, NameLookupError, ValidationError) as exc:
                problems.append(src.problem(opath, str(exc)))
    elif "file" in spec:
        fpath = Path(spec["base_dir"]) / spec["file"]
        if not fpath.exists():
            problems.append(src.problem(path + ("file",), f"file {spec['file']!r} not found "
                                        f"(looked in {str(fpath.parent)!r})"))
        elif fpath.suffix not in (".h5", ".hdf5", ".yaml", ".yml"):
            problems.append(src.problem(path + ("file",), f"file {spec['file']!r}: expected a saved "
                                        f"model (.h5) or a sub-assembly (.yaml)"))
    return problems


def _all_type_names() -> list[str]:
    from .. import library

    return list(component_types()) + list(library.names())


