"""The assembly as a domain model: components, connections, parameters, analyses.

An :class:`Assembly` is what an assembly file says, checked: the component
entries, the mechanical and signal connections, the external inputs and
outputs, the parameters (SI defaults, units, ranges) and the configured
analyses. :meth:`Assembly.build` builds every component (the types of
:mod:`masst.parts.component_types`, library blocks, saved models,
sub-assemblies, inline blocks), couples the mechanical ones with
:func:`~masst.core.couple.couple` into one block and connects it to the others
with :func:`~masst.core.interconnect.interconnect`. In connections a mechanical signal
is written ``component.node.dof:acc`` (``:disp``, ``:vel``, ``:force``) as if
the component stood alone.

Reading and checking the file is :mod:`masst.loader.assembly_file`'s job
(:func:`masst.load_assembly`); it hands over the two things that need files:
``component_checker`` and ``file_loader``.
"""

from __future__ import annotations

import contextvars
import dataclasses
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..core.blas import single_blas_thread
from ..core.couple import couple
from ..core.interconnect import interconnect, jsonable_metadata
from ..core.structure import Structure
from ..core.system import System, owned_metadata
from ..errors import (
    AlgebraicLoopError,
    MasstError,
    MatrixPropertyError,
    OutOfRangeError,
    ValidationError,
    did_you_mean,
    unknown_name,
)
from ..io import units as _units
from ..io.units import number_and_unit
from ..io.yaml_source import Located, SpecError
from ..parts.component_types import PILOT_KIT, get_type

if TYPE_CHECKING:
    from ..analyses.registry import AnalysisSpec

__all__ = ["Assembly", "Parameter", "option_value", "MECH_BLOCK"]

#: Name of the block holding every coupled mechanical component.
MECH_BLOCK = "mech"
_MECH_BLOCK = MECH_BLOCK
# the sub-assembly files being built, outermost first, with where each was named ("file:line")
_SUB_CHAIN: contextvars.ContextVar[tuple] = contextvars.ContextVar("sub_assembly_chain",
                                                                   default=())


@dataclass(frozen=True)
class Parameter:
    """An assembly parameter: its SI default, the unit it was given in, its range."""

    name: str
    value: float
    unit: str = ""
    description: str = ""
    min: float | None = None
    max: float | None = None

    def in_file_unit(self, si_value: float) -> str:
        """``si_value`` written in the parameter's unit, e.g. ``'0.5 kN/m'``."""
        if not self.unit:
            return f"{si_value:g}"
        return f"{_units.convert(si_value, _units.si_unit(self.unit), self.unit):g} {self.unit}"

    def range_problem(self, si_value: float) -> str | None:
        """Why ``si_value`` is outside ``[min, max]``, in the parameter's unit; None if inside.

        Examples
        --------
        >>> Parameter("k", 4e4, "kN/m", min=1e3).range_problem(500.0)
        "parameter 'k' = 0.5 kN/m is below its minimum 1 kN/m"
        """
        if self.min is not None and si_value < self.min:
            return (f"parameter {self.name!r} = {self.in_file_unit(si_value)} is below its "
                    f"minimum {self.in_file_unit(self.min)}")
        if self.max is not None and si_value > self.max:
            return (f"parameter {self.name!r} = {self.in_file_unit(si_value)} is above its "
                    f"maximum {self.in_file_unit(self.max)}")
        return None


@dataclass(frozen=True)
class Assembly:
    """A validated assembly file, ready to build.

    Attributes
    ----------
    name, description : str
    file : pathlib.Path
    parameters : mapping of str to Parameter
        Defaults (SI values).
    analysis : AnalysisSpec
        The configured analyses (sweep grid, N_b/rev, GVI, stability loops).
    component_specs : mapping of str to dict
        Each component as the file gives it (``type``/``file``/``inline``,
        ``options``, ``rename``), with ``base_dir``: the folder its ``file``
        is relative to.
    mechanical_links, signal_links : tuple of ((str, str), key path)
        The file's ``mechanical`` and ``signals`` connections with where they are.
    input_map, output_map : mapping of str to list of str
        External inputs (the component inputs each drives) and outputs (the
        signals summed into each).
    source : Located
        The parsed file, for located error messages (``source.problem(path, text)``).
    component_checker : callable
        ``(source, name, spec, parameters) -> problems``: the loader's checks of one
        component entry (used when a component is swapped).
    file_loader : callable
        ``(path) -> Assembly | System | Structure``: reads a ``file:`` component.
    """

    name: str
    description: str
    file: Path
    parameters: Mapping[str, Parameter]
    analysis: AnalysisSpec
    component_specs: Mapping[str, dict] = field(repr=False)
    mechanical_links: tuple = field(repr=False)
    signal_links: tuple = field(repr=False)
    input_map: Mapping[str, list] = field(repr=False)
    output_map: Mapping[str, list] = field(repr=False)
    source: Located = field(repr=False)
    component_checker: Callable = field(repr=False, compare=False, default=None)
    file_loader: Callable = field(repr=False, compare=False, default=None)

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the external outputs."""
        return tuple(self.output_map)

    @property
    def input_names(self) -> tuple[str, ...]:
        """Names of the external inputs."""
        return tuple(self.input_map)

    def resolve_parameters(self, **overrides) -> dict[str, float]:
        """SI values of every parameter, defaults updated with ``overrides``.

        Override values are numbers (SI) or strings with units (``"300 rpm"``).

        Raises
        ------
        NameLookupError
            An unknown parameter name (closest names suggested).
        OutOfRangeError
            A value outside the parameter's ``[min, max]``.
        """
        values = {name: p.value for name, p in self.parameters.items()}
        for name, value in overrides.items():
            if name not in self.parameters:
                raise unknown_name("parameter", name, self.parameters, where=f"assembly {self.name!r}")
            p = self.parameters[name]
            if isinstance(value, str):
                number, unit = _units.parse_quantity(value)
                value = _units.convert(number, unit or p.unit, _units.si_unit(p.unit)) if unit or p.unit \
                    else number
            values[name] = float(value)
        for name, value in values.items():
            why = self.parameters[name].range_problem(value)
            if why is not None:
                raise OutOfRangeError(f"assembly {self.name!r}: {why}")
        return values

    def with_parameters(self, **parameters) -> Assembly:
        """This assembly with its analyses following the parameter values.

        N_b/rev moves with the rotor-speed parameter its ``rotor_speed`` names;
        the same object when nothing changes.
        """
        nb = self.analysis.nb_rev
        if nb is None or nb.parameter is None or nb.parameter not in parameters:
            return self
        omega = self.resolve_parameters(**parameters)[nb.parameter]
        analysis = dataclasses.replace(self.analysis, nb_rev=dataclasses.replace(
            nb, rotor_speed_rad_s=float(omega)))
        return dataclasses.replace(self, analysis=analysis)

    def components(self, **overrides) -> dict[str, System | Structure]:
        """Build every component (parameters resolved) without assembling them."""
        params = self.resolve_parameters(**overrides)
        return {name: _build_component(name, spec, params, self) for name, spec in
                self.component_specs.items()}

    def build(self, **overrides) -> System:
        """Assemble the model with the given parameter values.

        Returns
        -------
        System
            External inputs and outputs as named in the file; metadata holds
            the file, the parameter values (SI) and each component's provenance.

        Raises
        ------
        SpecError
            A connection naming a signal or DOF the built components do not
            have (with the line of the connection in the file).
        """
        params = self.resolve_parameters(**overrides)
        return self._assemble(params, lambda name, spec: _build_component(name, spec, params,
                                                                          self))

    def _assemble(self, params: Mapping[str, float], part_of, growing=None,
                  coupled=None) -> System:
        """:meth:`build` with resolved ``params`` and components from ``part_of(name, spec)``
        (prepared assemblies hand back the components whose parameters did not change,
        with ``growing`` what :func:`growing_poles` said of them and with ``coupled``
        the mechanical block of structures already coupled:
        ``coupled(structures, links, make)``, ``make`` being :meth:`_mechanical_block`)."""
        # one BLAS thread: a product shared between OpenBLAS threads rounds differently
        # with their number (masst.core.blas), and a model's bits must not depend on it
        with single_blas_thread():
            return self._assemble_parts(params, part_of, growing, coupled)

    def _mechanical_block(self, structures: list, links: list) -> System:
        """The coupled structures in first-order form: every force in, every motion out."""
        mech = couple(structures, links, name=_MECH_BLOCK)
        ins, outs = mech.signal_names()
        try:
            return mech.to_system(inputs=ins, outputs=outs)
        except MatrixPropertyError:
            raise self._massless_problem(mech) from None

    def _assemble_parts(self, params: Mapping[str, float], part_of, growing=None,
                        coupled=None) -> System:
        kits = {n: spec for n, spec in self.component_specs.items() if spec.get("type") == PILOT_KIT}
        parts = {name: part_of(name, spec)
                 for name, spec in self.component_specs.items() if name not in kits}
        self._check_references(parts)
        structures = [p for p in parts.values() if isinstance(p, Structure)]
        blocks = [p for p in parts.values() if isinstance(p, System)]
        mechanical = [tuple(c) for c, _ in self.mechanical_links]
        mech_names = {p.name for p in structures}

        def qual(sig: str) -> str:
            sign = ""
            if sig[:1] in "+-":
                sign, sig = sig[0], sig[1:]
            comp = sig.partition(".")[0]
            return sign + (f"{_MECH_BLOCK}.{sig}" if comp in mech_names else sig)

        signals = [(qual(a), qual(b)) for (a, b), _ in self.signal_links]
        outputs = [(n, [qual(t) for t in sources]) for n, sources in self.output_map.items()]
        for kit_name, spec in kits.items():
            kit_parts = _kit_parts(kit_name, spec, params, self, parts)
            structures += kit_parts[0]
            mechanical += kit_parts[1]
            blocks += kit_parts[2]
            signals += kit_parts[3]
            taken = {n for n, _ in outputs}
            for name, terms in kit_parts[4]:
                if name in taken:
                    raise SpecError([self.source.problem(("outputs", name), f"output {name!r} is "
                                                          f"also made by the pilot kit {kit_name!r}")])
                outputs.append((name, terms))
        if structures:
            blocks.insert(0, self._mechanical_block(structures, mechanical) if coupled is None
                          else coupled(structures, mechanical, self._mechanical_block))
        try:
            system = interconnect(
                blocks, signals,
                inputs=[(n, [qual(t) for t in targets]) for n, targets in self.input_map.items()],
                outputs=outputs, name=self.name)
        except AlgebraicLoopError as exc:
            raise self._loop_problem(exc, qual) from None
        meta = dict(system.metadata)
        meta.update({"assembly_file": str(self.file), "parameters_si": params,
                     "components": {n: jsonable_metadata(p) for n, p in parts.items()},
                     "unstable_components": _unstable_components(parts, growing)})
        return system.replace(metadata=owned_metadata(meta))   # made here: no copy needed

    def _massless_problem(self, mech: Structure) -> SpecError:
        """The coupled structures have a singular mass matrix: name the massless DOFs."""
        w, V = np.linalg.eigh(mech.M)
        null = V[:, w <= 1e-12 * max(float(w.max(initial=0.0)), np.finfo(float).tiny)]
        moving = np.abs(mech.Phi @ null).max(axis=1) if null.size else np.zeros(len(mech.dofs))
        dofs = [d for d, x in zip(mech.dofs, moving, strict=True)
                if x > 1e-9 * max(moving.max(initial=0.0), np.finfo(float).tiny)]
        shown = ", ".join(dofs[:8]) + (f" and {len(dofs) - 8} more" if len(dofs) > 8 else "")
        owner = dofs[0].partition(".")[0] if dofs else ""
        path = ("components", owner) if owner in self.component_specs else ("components",)
        return SpecError([self.source.problem(path, (
            f"the coupled structures have no mass on the DOFs {shown}: connect them to a "
            f"structure with mass in 'mechanical:' (a massless boundary DOF must be coupled), "
            f"or give them mass"))])

    def _loop_problem(self, exc: AlgebraicLoopError, qual) -> SpecError:
        """A singular algebraic loop: the connections that close it, each with its line."""
        involved = set(getattr(exc, "signals", ()))
        base = str(exc).replace("interconnect: ", "", 1).replace(f"'{_MECH_BLOCK}.", "'")
        problems = [self.source.problem(path, f"signal connection {a} -> {b} closes a {base}")
                    for (a, b), path in self.signal_links if qual(a).lstrip("+-") in involved]
        return SpecError(problems or [self.source.problem(("signals",), base)])

    def with_component_type(self, name: str, type: str) -> Assembly:
        """A copy whose component ``name`` is built from another type.

        Batch studies swap pilots and body models this way (e.g.
        ``bdft/mayo/ectomorphic`` for ``bdft/mayo/mesomorphic``). The component
        keeps its ``rename``; its options are kept when both the old and the new
        type are builder types (and are checked against the new one), and
        dropped when the new type is a library block (those take no options).

        Raises
        ------
        NameLookupError
            No component ``name`` (closest names suggested).
        SpecError
            Unknown type, or options the new type does not take (located at
            the component in the file).

        Examples
        --------
        >>> import masst
        >>> asm = masst.load_assembly(masst.assemblies_dir() / "minimal.yaml")
        >>> asm.with_component_type("body", "lumped/chain").build().outputs
        ('mass_az',)
        """
        old = self._component_spec(name)
        spec = {"type": type, "base_dir": old["base_dir"]}
        if old.get("rename"):
            spec["rename"] = old["rename"]
        if old.get("options") and get_type(type) is not None and "type" in old \
                and get_type(old["type"]) is not None:
            spec["options"] = old["options"]
        problems = self.component_checker(self.source, name, spec, self.parameters)
        if problems:
            raise SpecError(problems)
        return dataclasses.replace(self, component_specs={**self.component_specs, name: spec})

    def with_component_model(self, name: str, model: System | Structure) -> Assembly:
        """A copy whose component ``name`` is the given model (e.g. a trim-family point).

        The model is renamed to ``name``; the component keeps its ``rename``.

        Raises
        ------
        NameLookupError
            No component ``name``.
        ValidationError
            ``model`` is neither a System nor a Structure.
        """
        old = self._component_spec(name)
        if not isinstance(model, (System, Structure)):
            raise ValidationError(f"assembly {self.name!r}: component {name!r} needs a "
                                  f"masst.System or Structure, found {type(model).__name__}")
        spec = {"model": model, "base_dir": old["base_dir"]}
        if old.get("rename"):
            spec["rename"] = old["rename"]
        return dataclasses.replace(self, component_specs={**self.component_specs, name: spec})

    def component_spec(self, name: str) -> dict:
        """The entry of component ``name`` (see ``component_specs``).

        Raises
        ------
        NameLookupError
            No component ``name`` (closest names suggested).
        """
        return self._component_spec(name)

    def component_files(self) -> list[Path]:
        """The files the components read (saved models, sub-assemblies), resolved."""
        return [Path(spec["base_dir"]) / spec["file"] for spec in self.component_specs.values()
                if "file" in spec]

    def _component_spec(self, name: str) -> dict:
        if name not in self.component_specs:
            raise unknown_name("component", name, self.component_specs, where=f"assembly {self.name!r}")
        return self.component_specs[name]

    def _check_references(self, parts: Mapping[str, System | Structure]) -> None:
        """Located errors for connection ends the built components do not have.

        The outcome depends only on the connections and on each component's kind and
        signal names: a set of components with the names of one already found complete
        (a rebuild at other parameter values) is not checked again.
        """
        links = (self.source, self.mechanical_links, self.signal_links, self.input_map,
                 self.output_map)
        key = (tuple(map(id, links)), tuple(
            (name, True, p.dofs, p.inputs) if isinstance(p, Structure) else
            (name, False, p.inputs, p.outputs) for name, p in parts.items()))
        with _CHECKED_LOCK:
            if key in _CHECKED:
                return
        self._find_missing_references(parts)
        with _CHECKED_LOCK:
            _CHECKED[key] = links   # the objects held: their ids stay unique
            while len(_CHECKED) > 64:
                _CHECKED.pop(next(iter(_CHECKED)))

    def _find_missing_references(self, parts: Mapping[str, System | Structure]) -> None:
        src = self.source
        problems = []

        names: dict[str, tuple] = {}

        def signals(comp: str) -> tuple[list[str], list[str], set[str], set[str]]:
            # each component's names listed once per build (a check per connection end)
            if comp not in names:
                part = parts[comp]
                ins, outs = part.signal_names() if isinstance(part, Structure) else \
                    (list(part.inputs), list(part.outputs))
                names[comp] = (ins, outs, set(ins), set(outs))
            return names[comp]

        def check(sig: str, want: str, path: tuple) -> None:
            sig = sig.lstrip("+-")
            comp, _, rest = sig.partition(".")
            if comp not in parts:
                return  # reported by the static checks
            ins, outs, in_set, out_set = signals(comp)
            if not (rest in in_set and want != "out" or rest in out_set and want != "in"):
                known = {"in": ins, "out": outs, "any": ins + outs}[want]
                kind = {"in": "input", "out": "output", "any": "signal"}[want]
                hint = did_you_mean(rest, known, prefix=comp + ".")
                problems.append(src.problem(path, f"component {comp!r} has no {kind} {rest!r}{hint}"))

        for (a, b), path in self.mechanical_links:
            for end, sub in ((a, 0), (b, 1)):
                comp, _, dof = end.partition(".")
                part = parts.get(comp)
                if part is None:
                    continue
                if not isinstance(part, Structure):
                    problems.append(src.problem(path + (sub,), f"component {comp!r} is a signal "
                                                f"block, not a mechanical component"))
                elif dof not in part.dofs:
                    hint = did_you_mean(dof, part.dofs)
                    problems.append(src.problem(path + (sub,), f"component {comp!r} has no DOF "
                                                f"{dof!r}{hint}"))
        for (a, b), path in self.signal_links:
            check(a, "out", path + (0,))
            check(b, "in", path + (1,))
        for name, targets in self.input_map.items():
            for i, t in enumerate(targets):
                check(t, "in", ("inputs", name, i) if len(targets) > 1 else ("inputs", name))
        for name, sources in self.output_map.items():
            for i, t in enumerate(sources):
                check(t, "any", ("outputs", name, i) if len(sources) > 1 else ("outputs", name))
        if problems:
            raise SpecError(problems)


# (ids of an assembly's connections, its components' kinds and names) -> the connections:
# sets of components found to have every connection end
_CHECKED: dict = {}
_CHECKED_LOCK = threading.Lock()


def _unstable_components(parts: Mapping[str, System | Structure],
                         growing=None) -> dict[str, dict]:
    """Components with growing modes (allowed: flagged in the model's metadata).

    ``{name: {"n_poles": k, "max_real_rad_s": largest real part}}`` for every
    component with poles ``Re p > 1e-9 max(1, |p|)`` (see
    :meth:`masst.System.unstable_poles`); massless structures are skipped.
    ``growing(part)`` gives one component's entry (default :func:`growing_poles`;
    prepared assemblies remember it for the components they reuse).
    """
    growing = growing or growing_poles
    out = {}
    for name, part in parts.items():
        entry = growing(part)
        if entry is not None:
            out[name] = dict(entry)
    return out


def growing_poles(part: System | Structure) -> dict | None:
    """One component's entry of :func:`_unstable_components` (None: no growing mode)."""
    if isinstance(part, Structure):
        if part.n_coords == 0 or not part.mass_is_definite():
            return None
        part = part.to_system(inputs=[], outputs=[])
    p = part.unstable_poles()
    if p.size:
        return {"n_poles": int(p.size), "max_real_rad_s": float(p.real.max())}
    return None


def option_value(raw, unit: str | None, parameters: Mapping, opt: str):
    """The value an option passes to its builder, in the builder's unit.

    ``raw`` as written in the file: a number, a quantity (``"330 rpm"``), a list of
    them, or ``$parameter`` (its SI default converted to ``unit``); ``unit`` None
    passes non-numeric values through.

    >>> option_value("330 rpm", "rad/s", {}, "rotor_speed")  # doctest: +ELLIPSIS
    34.55...
    """
    if isinstance(raw, str) and raw.startswith("$"):
        pname = raw[1:].strip("{}")
        if pname not in parameters:
            raise unknown_name("parameter", pname, parameters, where=f"option {opt!r}")
        p = parameters[pname]
        if unit is None:
            return p.value
        # parameter values are SI; convert SI -> the builder's unit
        return _units.convert(p.value, _units.si_unit(p.unit), unit) if p.unit and unit else p.value
    if unit is None:
        return raw
    if isinstance(raw, (list, tuple)):
        return [option_value(v, unit, parameters, opt) for v in raw]
    number, given = number_and_unit(raw)
    if given and not unit:
        return _pure_number(number, given)
    return _units.convert(number, given, unit) if given else number


def _pure_number(number: float, given: str, what: str = "this value") -> float:
    """A value without dimension: ``%`` converts, a unit with a dimension is refused."""
    from ..errors import UnitError

    try:
        return _units.convert(number, given, "dimensionless")
    except UnitError:
        raise UnitError(f"{what} is a pure number (no unit), found '{number:g} {given}'") \
            from None


def _gain_value(raw, spec: Mapping) -> float:
    """An inline gain: a unit must match output/input units (a pure number without them)."""
    from ..errors import UnitError

    number, given = number_and_unit(raw)
    if not given:
        return number
    ins, outs = spec.get("input_units") or [], spec.get("output_units") or []
    if len(ins) == 1 and len(outs) == 1 and (ins[0] or outs[0]):
        target = f"({outs[0] or 1}) / ({ins[0] or 1})"
        try:
            return _units.convert(number, given, target)
        except UnitError:
            raise UnitError(f"the gain '{raw}' does not have the unit of output/input "
                            f"({outs[0] or '-'})/({ins[0] or '-'})") from None
    return _pure_number(number, given, "the gain (its block declares no units)")


def _resolved_value(raw, unit, params: Mapping[str, float], parameters, opt):
    """Like :func:`option_value` but with the parameter values of this build."""
    if isinstance(raw, (list, tuple)) and unit is not None:
        return [_resolved_value(v, unit, params, parameters, opt) for v in raw]
    if isinstance(raw, str) and raw.startswith("$"):
        pname = raw[1:].strip("{}")
        p = parameters[pname]
        value = params[pname]
        if unit and p.unit:
            return _units.convert(value, _units.si_unit(p.unit), unit)
        return value
    return option_value(raw, unit, parameters, opt)


def _build_component(name: str, spec: dict, params: Mapping[str, float], asm: Assembly):
    options = spec.get("options", {}) or {}
    if "type" in spec:
        ctype = get_type(spec["type"])
        if ctype is None:
            from .. import library

            part = library.get(spec["type"]).replace(name=name)
        else:
            kwargs = {ctype.options[o].kwarg: _resolved_value(v, ctype.options[o].unit, params,
                                                                asm.parameters, o)
                      for o, v in options.items()}
            try:
                _read_files(ctype, kwargs)
                part = ctype.builder()(name=name, **kwargs)
            except MasstError as exc:
                raise SpecError([asm.source.problem(("components", name), str(exc))]) from None
            except (TypeError, ValueError, KeyError, IndexError, OverflowError) as exc:
                # non-numeric options (unit None) reach the builder as written in the file
                raise SpecError([asm.source.problem(
                    ("components", name, "options"), f"the options of {spec['type']!r} could "
                    f"not be used ({type(exc).__name__}: {exc}); see 'masst components'")]) \
                    from None
    elif "model" in spec:  # set by Assembly.with_component_model
        part = spec["model"].replace(name=name)
    elif "file" in spec:
        fpath = Path(spec["base_dir"]) / spec["file"]
        if fpath.suffix in (".yaml", ".yml"):
            token = _enter_sub_assembly(fpath, name, asm)
            try:
                sub = asm.file_loader(fpath)
                sub_params = {k: _resolved_value(v, None, params, asm.parameters, k)
                              for k, v in (spec.get("parameters") or {}).items()}
                part = sub.build(**sub_params).replace(name=name)
            finally:
                _SUB_CHAIN.reset(token)
        else:
            part = asm.file_loader(fpath).replace(name=name)
    else:
        part = _inline(name, spec["inline"], asm.source, ("components", name, "inline"))
    rename = spec.get("rename") or {}
    if rename and isinstance(part, System):
        part = part.rename(inputs=rename.get("inputs"), outputs=rename.get("outputs"))
    return part


def _read_files(ctype, kwargs: dict) -> None:
    """Replace, in ``kwargs``, the paths of ``ctype``'s file options by the files' content,
    and add its shipped files: the builders read no files (:mod:`masst.parts.component_type`)."""
    for opt, spec in ctype.options.items():
        if spec.reads:
            if spec.kwarg not in kwargs:
                raise ValidationError(f"{ctype.name!r} needs the option {opt!r} ({spec.description})")
            kwargs[spec.kwarg] = _read_file(spec.reads, kwargs[spec.kwarg])
    if ctype.shipped:
        from ..data_paths import components_dir

        for kwarg, (kind, inside) in ctype.shipped.items():
            kwargs[kwarg] = _read_file(kind, components_dir() / inside)


def _read_file(kind: str, path):
    """The content of a component type's file of ``kind`` (the readers of :mod:`masst.io`)."""
    if kind == "modal_table":
        from ..io.modal_tables import load_modal_table

        return load_modal_table(path)
    raise ValidationError(f"component types: no reader for files of kind {kind!r}")


def _enter_sub_assembly(fpath: Path, name: str, asm: Assembly):
    """Push ``fpath`` on the chain of sub-assemblies being built; refuse a cycle."""
    path = ("components", name, "file")
    line = asm.source.line(path)
    where = f"{asm.source.file}:{line}" if line else asm.source.file
    chain = _SUB_CHAIN.get() or ((Path(asm.source.file).resolve(), None),)
    target = fpath.resolve()
    if any(f == target for f, _ in chain):
        steps = [f"{w} includes {str(f)!r}" for f, w in chain[1:]] + \
            [f"{where} includes {str(target)!r}"]
        raise SpecError([asm.source.problem(path, "sub-assembly cycle: " + "; ".join(steps))])
    return _SUB_CHAIN.set(chain + ((target, where),))


def _inline(name: str, spec: Mapping, src: Located, path: tuple):
    kind = spec["kind"]
    common = {k: spec[k] for k in ("inputs", "outputs", "input_units", "output_units") if k in spec}
    try:
        if kind == "tf":
            return System.from_transfer_function(spec["num"], spec["den"], name=name, **common)
        if kind == "zpk":
            zeros = [complex(str(z).replace(" ", "").replace("i", "j")) for z in spec.get("zeros", [])]
            poles = [complex(str(p).replace(" ", "").replace("i", "j")) for p in spec["poles"]]
            gain = _gain_value(spec.get("gain", 1.0), spec)
            return System.from_zpk(zeros, poles, gain, name=name, **common)
        if kind == "gain":
            raw = spec.get("gain", 1.0)
            gain = np.asarray(raw, dtype=float) if isinstance(raw, list) else \
                _gain_value(raw, spec)
            return System.gain(gain, name=name, **common)
        if kind == "ss":
            return System(spec["A"], spec["B"], spec["C"], spec["D"], name=name, **common)
        if kind == "lumped":
            M = np.asarray(spec["M"], dtype=float)
            M = np.diag(M) if M.ndim == 1 else M
            K = np.asarray(spec["K"], dtype=float)
            C = np.asarray(spec.get("damping", np.zeros_like(K)), dtype=float)
            return Structure(M, C, K, dofs=spec["dofs"], name=name,
                             allow_singular_mass=bool(spec.get("massless")))
    except KeyError as exc:
        raise SpecError([src.problem(path, f"inline {kind!r} block needs {exc.args[0]!r}")]) from None
    except (MasstError, ValueError, TypeError) as exc:
        raise SpecError([src.problem(path, str(exc))]) from None
    raise SpecError([src.problem(path, f"unknown inline kind {kind!r}")])


def _kit_parts(kit_name: str, spec: dict, params, asm: Assembly, parts: Mapping):
    """Structures, couplings, blocks, connections and outputs of a ``pilot/kit`` entry.

    The kit's one-way blocks are renamed ``<kit>_<block>`` so that they cannot
    clash with the file's components; its signals on the coupled structure
    (``mech.<key>`` in :class:`~masst.parts.biodynamics.PilotParts`) are
    translated to the coupled block's own signal names.
    """
    from ..parts.biodynamics import PilotKit, pilot_parts

    options = dict(spec.get("options") or {})
    host = options.pop("host", "airframe")
    path = ("components", kit_name)
    if host not in parts or not isinstance(parts[host], Structure):
        raise SpecError([asm.source.problem(path + ("options", "host"), f"pilot kit host {host!r} "
                                             f"is not a mechanical component")])
    options.setdefault("name", kit_name)
    try:
        kit = PilotKit.from_mapping(options, where=f"pilot kit {kit_name!r}")
        pp = pilot_parts(kit, parts[host].dofs, host=host)
    except MasstError as exc:
        raise SpecError([asm.source.problem(path, str(exc))]) from None
    rename = {b.name: f"{kit_name}_{b.name}" for b in pp.blocks}
    blocks = [b.replace(name=rename[b.name]) for b in pp.blocks]

    def tr(term: str) -> str:
        sign = term[0] if term[:1] in "+-" else ""
        term = term.lstrip("+-")
        blk, _, sig = term.partition(".")
        if blk == _MECH_BLOCK:
            return f"{sign}{_MECH_BLOCK}.{pp.mechanical_outputs.get(sig, sig)}"
        return f"{sign}{rename.get(blk, blk)}.{sig}"

    return (list(pp.structures), [tuple(c) for c in pp.couplings], blocks,
            [(tr(a), tr(b)) for a, b in pp.connections],
            [(name, [tr(t) for t in terms]) for name, terms in pp.outputs])
