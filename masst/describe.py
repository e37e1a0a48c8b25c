"""What an assembly file offers: its components' ports and its parameters (``masst ports/params``).

Both return plain JSON-able dictionaries (``--json``) and have a text form.

Glossary
--------
port
    A DOF of a structural component, or a signal (input or output) of a block,
    with its unit: what ``mechanical:``, ``signals:``, ``inputs:`` and
    ``outputs:`` can name (``component.signal``).
unconnected input
    An input of a component that no connection or external input drives: it is
    held at zero in the assembled model.
"""

from __future__ import annotations

import re
import textwrap

from .core.structure import Structure

__all__ = ["ports_of", "params_of", "ports_text", "params_text", "unconnected_text"]

_MOTION = {"disp": ("m", "rad"), "vel": ("m/s", "rad/s"), "acc": ("m/s^2", "rad/s^2"),
           "force": ("N", "N*m")}


def _structure_unit(signal: str, extra: dict[str, str]) -> str:
    if signal in extra:
        return extra[signal]
    dof, _, kind = signal.rpartition(":")
    rotation = dof.rsplit(".", 1)[-1].startswith("r")
    return _MOTION.get(kind, ("", ""))[rotation]


def ports_of(asm) -> dict:
    """Every component's DOFs and signals with units, the assembly's inputs and outputs,
    and the inputs left unconnected (the model is built with the default parameters).

    Examples
    --------
    >>> import masst
    >>> p = ports_of(masst.load_assembly(masst.assemblies_dir() / "minimal.yaml"))
    >>> p["components"]["body"]["dofs"]
    ['mass.z']
    >>> p["outputs"]
    [{'name': 'mass_az', 'unit': 'm/s^2'}]
    """
    model = asm.build()
    comps = {}
    for name, part in asm.components().items():
        if isinstance(part, Structure):
            ins, outs = part.signal_names()
            extra = dict(zip(part.inputs, part.input_units, strict=True))
            comps[name] = {"kind": "structure", "dofs": list(part.dofs),
                           "inputs": [{"name": s, "unit": _structure_unit(s, extra)} for s in ins],
                           "outputs": [{"name": s, "unit": _structure_unit(s, {})} for s in outs]}
        else:
            comps[name] = {"kind": "block", "dofs": [],
                           "inputs": [{"name": s, "unit": u} for s, u in
                                      zip(part.inputs, part.input_units, strict=True)],
                           "outputs": [{"name": s, "unit": u} for s, u in
                                       zip(part.outputs, part.output_units, strict=True)]}
    unconnected = [n.removeprefix("mech.") for n in model.metadata.get("unconnected_inputs", [])]
    return {"file": str(asm.file), "components": comps,
            "inputs": [{"name": s, "unit": u} for s, u in
                       zip(model.inputs, model.input_units, strict=True)],
            "outputs": [{"name": s, "unit": u} for s, u in
                        zip(model.outputs, model.output_units, strict=True)],
            "unconnected_inputs": unconnected}


def ports_text(ports: dict) -> list[str]:
    """Text lines of :func:`ports_of`."""
    lines = [f"{ports['file']}:"]
    for name, c in ports["components"].items():
        lines.append(f"  {name} ({c['kind']})")
        if c["dofs"]:
            lines.append(f"    DOFs: {', '.join(c['dofs'])}")
        for key in ("inputs", "outputs"):
            items = [f"{p['name']} [{p['unit'] or '-'}]" for p in c[key]]
            lines.append(f"    {key}: {', '.join(items) if items else 'none'}")
    for key in ("inputs", "outputs"):
        items = [f"{p['name']} [{p['unit'] or '-'}]" for p in ports[key]]
        lines.append(f"assembly {key}: {', '.join(items) if items else 'none'}")
    lines.extend(unconnected_text(ports["unconnected_inputs"]))
    return lines


_DOF_SIGNAL = re.compile(r"^(?P<node>.+)\.(?P<dof>\w+):(?P<kind>\w+)$")


def unconnected_text(names, indent: str = "", width: int = 100) -> list[str]:
    """Text lines naming the unconnected inputs, grouped by component.

    A structure's inputs are grouped further by the DOF set they share: 96 airframe
    forces read ``airframe (96): {x,y,z,rx,ry,rz}:force at nose, fus_1, ... (16 nodes)``
    instead of 96 names on one line (``masst ports FILE --json`` lists every name).

    Examples
    --------
    >>> for line in unconnected_text(["af.nose.x:force", "af.nose.z:force",
    ...                               "af.tail.x:force", "af.tail.z:force", "pilot.u"]):
    ...     print(line)
    inputs held at zero (unconnected): 5 in 2 components
      af (4): {x,z}:force at nose, tail (2 nodes)
      pilot (1): u
    """
    names = list(names)
    if not names:
        return [f"{indent}inputs held at zero (unconnected): 0"]
    by_comp: dict[str, list[str]] = {}
    for n in names:
        comp, _, rest = n.partition(".")
        by_comp.setdefault(comp, []).append(rest or n)
    lines = [f"{indent}inputs held at zero (unconnected): {len(names)} in {len(by_comp)} "
             f"component{'s' if len(by_comp) != 1 else ''}"]
    for comp, rests in by_comp.items():
        nodes: dict[tuple[str, str], list[str]] = {}   # (node, kind) -> DOFs, in order
        plain = []
        for r in rests:
            m = _DOF_SIGNAL.match(r)
            if m:
                nodes.setdefault((m["node"], m["kind"]), []).append(m["dof"])
            else:
                plain.append(r)
        groups: dict[str, list[str]] = {}   # "{x,y,z}:force" -> nodes sharing it
        for (node, kind), dofs in nodes.items():
            key = (f"{{{','.join(dofs)}}}" if len(dofs) > 1 else dofs[0]) + f":{kind}"
            groups.setdefault(key, []).append(node)
        parts = [f"{key} at {', '.join(ns)}" + (f" ({len(ns)} nodes)" if len(ns) > 1 else "")
                 for key, ns in groups.items()] + ([", ".join(plain)] if plain else [])
        lines.extend(textwrap.wrap(f"{comp} ({len(rests)}): {'; '.join(parts)}", width=width,
                                   initial_indent=indent + "  ",
                                   subsequent_indent=indent + "      ",
                                   break_on_hyphens=False))
    return lines


def _references(value, found: set[str]) -> None:
    if isinstance(value, str):
        found.update(m.group(1) for m in re.finditer(r"\$\{?(\w+)\}?", value))
    elif isinstance(value, dict):
        for v in value.values():
            _references(v, found)
    elif isinstance(value, (list, tuple)):
        for v in value:
            _references(v, found)


def params_of(asm) -> dict:
    """The parameters: unit, default and range (in that unit), description, and the
    components whose options (or sub-assembly parameters) name them.

    Examples
    --------
    >>> import masst
    >>> p = params_of(masst.load_assembly(masst.assemblies_dir() / "minimal.yaml"))
    >>> k = p["parameters"]["stiffness"]
    >>> k["unit"], k["default"], k["min"], k["used_by"]
    ('kN/m', 40.0, 1.0, ['body'])
    """
    from .io.units import convert, si_unit

    used: dict[str, list[str]] = {n: [] for n in asm.parameters}
    for comp, spec in asm.component_specs.items():
        found: set[str] = set()
        _references({k: v for k, v in spec.items() if not k.startswith("_")}, found)
        for n in sorted(found):
            if n in used:
                used[n].append(comp)
    out = {}
    for name, p in asm.parameters.items():
        def shown(v, p=p):
            if v is None:
                return None
            return convert(v, si_unit(p.unit), p.unit) if p.unit else float(v)

        out[name] = {"unit": p.unit, "default": shown(p.value), "min": shown(p.min),
                     "max": shown(p.max), "description": p.description, "used_by": used[name]}
    return {"file": str(asm.file), "parameters": out}


def params_text(params: dict) -> list[str]:
    """Text lines of :func:`params_of`."""
    rows = params["parameters"]
    if not rows:
        return [f"{params['file']}: no parameters"]
    lines = [f"{params['file']}:", f"  {'name':24s} {'default':>14s}  {'range':24s} used by"]
    for name, p in rows.items():
        unit = f" {p['unit']}" if p["unit"] else ""
        lo = "-inf" if p["min"] is None else f"{p['min']:g}"
        hi = "inf" if p["max"] is None else f"{p['max']:g}"
        rng = f"[{lo}, {hi}]{unit}" if p["min"] is not None or p["max"] is not None else "any"
        lines.append(f"  {name:24s} {p['default']:>14g}{unit:8s} {rng:24s} "
                     f"{', '.join(p['used_by']) or '(analysis only or unused)'}")
        if p["description"]:
            lines.append(f"  {'':24s} {p['description']}")
    return lines
