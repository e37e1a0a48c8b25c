"""Pilot kit: seat + cushion, body, legs, arms (BDFT) and eyes mounted on an airframe in one call.

Glossary
--------
host
    The structure the pilot is mounted on (an airframe, or an airframe already coupled
    to a rotor), with vertical DOFs at the seat node (and pedal / inceptor nodes).
mechanical parts
    Seat and cushion, seated body and lower limbs: :class:`~masst.Structure` components
    coupled to the host with :func:`masst.couple` (they load the airframe).
one-way blocks
    Arm feedthrough (hand accelerations, inceptor rotations) and eyes:
    :class:`~masst.System` blocks driven by accelerations of the coupled model,
    joined with :func:`masst.interconnect` (they do not load the structure).

Outputs (m/s^2 unless said): ``seat_az`` (cushion surface), ``hand_col_a{x,y,z}``,
``hand_cyc_a{x,y,z}`` (the hands on the grips), ``eye_az``, ``foot_a{x,y,z}``,
``collective_rot``, ``cyclic_lon_rot``, ``cyclic_lat_rot`` (rad, lever rotations
relative to the airframe), then ``seat_frame_az``, ``head_az``, ``upper_torso_az``,
``pelvis_az``, ``floor_a{x,y,z}`` (airframe seat node). Components the host cannot
provide are omitted and listed, with the reason, in ``metadata["omitted_outputs"]``.

Modelling choices (docs/pilot.md): the seat, body and legs are vertical models, so
horizontally the seat moves with the floor and the feet with the pedals. The hands
hold the grips of two rigid levers (:mod:`.inceptor`) hinged at the collective and
cyclic nodes (the seat node when none is given): ``a_grip = a_node + alpha x r +
L theta''``, the lever rotations ``theta`` being the BDFT blocks driven by the
``arm_drive`` acceleration (default the seat structure, i.e. the floor under the
seat, where seed 001 measured it): vertical for the collective, fore-aft and lateral
for the cyclic.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields

from ...core.couple import couple
from ...core.interconnect import interconnect
from ...core.structure import Structure
from ...core.system import System
from ...errors import DuplicateNameError, UnitError, ValidationError, unknown_name
from .catalog import block
from .inceptor import SUPPORT_INPUTS, LeverRotation, inceptor, rotation_block
from .legs import FEET_OPTIONS, LEG_DATA, leg_chain, lower_limbs
from .lumped import Chain
from .seat import seat_cushion
from .torso import SeatedBody, boileau_rakheja

__all__ = ["ARM_DRIVES", "PilotKit", "PilotParts", "pilot_parts", "mount_pilot", "GVI_OUTPUTS",
           "KIT_OUTPUTS", "YAML_OPTIONS"]

#: Acceleration that drives the arm BDFT vertically: the floor under the seat (default:
#: the seat structure, where seed 001 measured it), the seat frame above the suspension,
#: the cushion surface, or the upper torso (shoulders).
ARM_DRIVES = ("floor", "seat", "cushion", "upper_torso")
#: The output names the GVI needs, in order (absent ones are omitted).
GVI_OUTPUTS = ("seat_az", "hand_col_ax", "hand_col_ay", "hand_col_az", "hand_cyc_ax",
               "hand_cyc_ay", "hand_cyc_az", "eye_az", "foot_ax", "foot_ay", "foot_az")
#: Accelerations of the body and the floor a kit adds after the GVI outputs and rotations.
BODY_OUTPUTS = ("seat_frame_az", "head_az", "upper_torso_az", "pelvis_az", "floor_ax", "floor_ay",
                "floor_az")
#: Every output a kit can add to an assembly (those its host allows are made).
KIT_OUTPUTS = GVI_OUTPUTS + ("collective_rot", "cyclic_lon_rot", "cyclic_lat_rot") + BODY_OUTPUTS
_AXES = ("x", "y", "z")
_MECH = "mech"


@dataclass(frozen=True)
class PilotKit:
    """What to mount and where; every field has a default (one YAML entry each).

    Attributes
    ----------
    seat_node : str
        Host node under the seat (its ``.z`` DOF is required; ``.x``, ``.y`` optional).
    pedal_node : str or None
        Host node of the pedals (``.z`` required when legs are mounted); ``None``:
        no legs, no foot outputs.
    collective_node, cyclic_node : str or None
        Host nodes of the inceptor hinges; ``None``: hinged at the seat node.
    collective_length, cyclic_length : float
        Lever lengths, hinge to grip (m): 0.35 (seed 001 Table 1) and 0.6.
    seat : Chain or None
        Seat and cushion parameters (default seed 003 Table 3).
    body : SeatedBody or None
        Seated body (default Boileau & Rakheja); a user's reduced CMS body goes here.
    legs : Chain, bool or str
        ``True`` or ``"published"``: seed 003 Table 2; ``"physiological"``: its masses and
        stiffnesses with damping ratio 0.3 (``lower_limbs_physiological.yaml``); a
        :class:`Chain` for other values; ``False``: no leg model (the feet then follow
        the pedal node).
    feet : {"pedal", "rigid"}
        Feet resting on the pedals through the foot link, or rigid to the pedal node.
    collective_rotation : str, System or None
        Collective lever rotation per vertical drive acceleration (rad per m/s^2):
        ``"mayo/<kind>"`` (Mayo's rotation form for the lever's length, default
        mesomorphic), a :mod:`masst.library` name, a System, or None (lever fixed).
    cyclic_lon_rotation, cyclic_lat_rotation : str, System or None
        Cyclic rotations per fore-aft / lateral drive acceleration (default Mayo
        mesomorphic for the stick's length: no cyclic BDFT is published in the sources).
    arm_drive : {"floor", "seat", "cushion", "upper_torso"}
        Acceleration driving the BDFT blocks vertically.
    eyes : str or System
        Head-to-eye block (``"eye/compliant"``, ``"eye/rigid"`` or a System).
    name : str
        Prefix of the pilot's component names (``<name>_seat``...), no dots.
    """

    seat_node: str = "seat"
    pedal_node: str | None = "pedal"
    collective_node: str | None = None
    cyclic_node: str | None = None
    collective_length: float = 0.35
    cyclic_length: float = 0.6
    seat: Chain | None = None
    body: SeatedBody | None = None
    legs: Chain | bool | str = True
    feet: str = "pedal"
    collective_rotation: str | System | None = "mayo/mesomorphic"
    cyclic_lon_rotation: str | System | None = "mayo/mesomorphic"
    cyclic_lat_rotation: str | System | None = "mayo/mesomorphic"
    arm_drive: str = "floor"
    eyes: str | System = "eye/compliant"
    name: str = "pilot"

    def __post_init__(self):
        where = "pilot kit"
        for label in ("seat_node", "pedal_node", "collective_node", "cyclic_node"):
            v = getattr(self, label)
            if v is not None and (not isinstance(v, str) or not v):
                raise ValidationError(f"{where}: {label} must be a node name or None, found {v!r}")
        if not isinstance(self.seat_node, str):
            raise ValidationError(f"{where}: seat_node is required")
        if not isinstance(self.name, str) or not self.name or "." in self.name:
            raise ValidationError(f"{where}: name must be a non-empty string without dots, "
                                  f"found {self.name!r}")
        if self.feet not in FEET_OPTIONS:
            raise ValidationError(f"{where}: feet must be one of {FEET_OPTIONS}, found "
                                  f"{self.feet!r}")
        if self.arm_drive not in ARM_DRIVES:
            raise ValidationError(f"{where}: arm_drive must be one of {ARM_DRIVES}, found "
                                  f"{self.arm_drive!r}")
        if self.seat is not None and not isinstance(self.seat, Chain):
            raise ValidationError(f"{where}: seat must be a Chain or None, found "
                                  f"{type(self.seat).__name__}")
        if self.body is not None and not isinstance(self.body, SeatedBody):
            raise ValidationError(f"{where}: body must be a SeatedBody or None, found "
                                  f"{type(self.body).__name__}")
        if not isinstance(self.legs, (bool, Chain)) and self.legs not in LEG_DATA:
            raise ValidationError(f"{where}: legs must be True, False, a Chain or one of "
                                  f"{tuple(LEG_DATA)}, found {self.legs!r}")
        if not isinstance(self.eyes, (str, System)):
            raise ValidationError(f"{where}: eyes must be a library name or a System")
        for label in ("collective_length", "cyclic_length"):
            v = getattr(self, label)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 \
                    or v == float("inf"):
                raise ValidationError(f"{where}: {label} must be a length > 0 in m, found {v!r}")
        for label in ("collective_rotation", "cyclic_lon_rotation", "cyclic_lat_rotation"):
            v = getattr(self, label)
            if v is not None and not isinstance(v, (str, System)):
                raise ValidationError(f"{where}: {label} must be a library name, a System or "
                                      f"None")

    @classmethod
    def from_mapping(cls, mapping: Mapping, where: str = "pilot kit") -> PilotKit:
        """Kit from a plain mapping (one YAML entry); unknown keys raise with suggestions.

        >>> PilotKit.from_mapping({"seat_node": "cockpit_floor", "feet": "rigid"}).feet
        'rigid'
        """
        if not isinstance(mapping, Mapping):
            raise ValidationError(f"{where}: expected a mapping, found {type(mapping).__name__}")
        known = [f.name for f in fields(cls)]
        for key in mapping:
            if key not in known:
                raise unknown_name("pilot kit key", str(key), known, where=where)
        return cls(**dict(mapping))

    def describe(self) -> dict:
        """Plain-data summary for metadata."""
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, System):
                out[f.name] = f"System {v.name!r}"
            elif isinstance(v, SeatedBody):
                out[f.name] = f"SeatedBody {v.structure.name!r}"
            elif isinstance(v, Chain):
                out[f.name] = f"Chain ({v.source})"
            else:
                out[f.name] = v
        return out


#: The PilotKit fields an assembly file sets (``seat`` and ``body`` take objects, not YAML).
YAML_OPTIONS = tuple(f.name for f in fields(PilotKit) if f.name not in ("seat", "body"))


@dataclass(frozen=True)
class PilotParts:
    """The pilot as parts, for assemblies that do their own coupling and interconnection.

    Attributes
    ----------
    structures : tuple of Structure
        Seat, body and (optionally) legs, named ``<kit.name>_seat`` etc.
    couplings : tuple of (str, str)
        :func:`masst.couple` connections to the host, whose ends are ``<host>.<node>.z``.
    mechanical_outputs : mapping of str to str
        Signals to take from the coupled structure's :meth:`~masst.Structure.to_system`
        (``{"seat_az": "pilot_seat.cushion.z:acc", ...}``), for a block named ``mech``.
    blocks : tuple of System
        One-way blocks (hands, rotations, eye) with unique names.
    connections : tuple of (str, str)
        :func:`masst.interconnect` connections from ``mech.<signal>`` to the blocks.
    outputs : tuple of (str, list of str)
        External outputs of the interconnection, in order.
    omitted : mapping of str to str
        Output names that could not be made, with the reason.
    """

    structures: tuple[Structure, ...]
    couplings: tuple[tuple[str, str], ...]
    mechanical_outputs: Mapping[str, str]
    blocks: tuple[System, ...]
    connections: tuple[tuple[str, str], ...]
    outputs: tuple[tuple[str, list[str]], ...]
    omitted: Mapping[str, str]


def _resolve(spec, label: str) -> System:
    sys = block(spec) if isinstance(spec, str) else spec
    if sys.n_inputs != 1 or sys.n_outputs != 1:
        raise ValidationError(f"pilot kit: {label} must be a SISO block, found "
                              f"{sys.n_outputs}x{sys.n_inputs} ({sys.name!r})")
    if sys.input_units[0] not in ("", "m/s^2"):
        raise UnitError(f"pilot kit: {label} ({sys.name!r}) must be driven by an acceleration "
                        f"[m/s^2], its input is in {sys.input_units[0]!r}")
    return sys


def _node_dof(host_dofs, node: str, axis: str) -> bool:
    return f"{node}.{axis}" in host_dofs


def pilot_parts(kit: PilotKit, host_dofs: Sequence[str], *, host: str = "airframe") -> PilotParts:
    """The pilot's components, couplings, blocks and connections for a host.

    Parameters
    ----------
    kit : PilotKit
        What to mount.
    host_dofs : sequence of str
        DOF labels of the host structure (node names relative to the host).
    host : str
        The host's component name in the coupling (coupling ends ``<host>.<node>.z``).

    Raises
    ------
    NameLookupError
        A kit node whose vertical DOF the host lacks.
    UnitError, ValidationError
        Blocks of the wrong kind (not SISO, not driven by an acceleration, a hand
        block whose output is not an acceleration, a rotation not in rad or %).
    """
    host_dofs = list(host_dofs)
    structures, couplings, mech, omitted = _mechanical_parts(kit, host_dofs, host)
    blocks, conns, outs = _one_way_blocks(kit, host_dofs, host, mech, omitted)
    order = list(GVI_OUTPUTS) + [k for k in outs if k not in GVI_OUTPUTS]
    outputs = tuple((k, outs[k]) for k in order if k in outs)
    return PilotParts(structures=tuple(structures), couplings=tuple(couplings),
                      mechanical_outputs=dict(mech), blocks=tuple(blocks),
                      connections=tuple(conns), outputs=outputs, omitted=dict(omitted))


def _mechanical_parts(kit: PilotKit, host_dofs: list[str], host: str):
    """Seat, body, legs, their couplings to the host, and the signals taken from them."""
    for label in ("seat_node", "pedal_node", "collective_node", "cyclic_node"):
        node = getattr(kit, label)
        if node is None or (label == "pedal_node" and kit.legs is False):
            continue
        if not _node_dof(host_dofs, node, "z"):
            raise unknown_name("DOF", f"{node}.z", host_dofs, where=f"host {host!r} ({label})")
    p = kit.name
    S, B, L = f"{p}_seat", f"{p}_body", f"{p}_legs"
    seat = seat_cushion(kit.seat, name=S)
    body = kit.body or boileau_rakheja()
    body_s = body.structure.replace(name=B)
    structures = [seat, body_s]
    couplings = [(f"{host}.{kit.seat_node}.z", f"{S}.floor.z"),
                 (f"{S}.cushion.z", f"{B}.{body.interface}")]
    mech = {"seat_az": f"{S}.cushion.z:acc", "seat_frame_az": f"{S}.seat.z:acc",
            "head_az": f"{B}.{body.head}:acc", "upper_torso_az": f"{B}.{body.upper_torso}:acc"}
    if body.pelvis is not None:
        mech["pelvis_az"] = f"{B}.{body.pelvis}:acc"
    omitted: dict[str, str] = {}
    if body.pelvis is None:
        omitted["pelvis_az"] = "the body model has no pelvis DOF"
    for axis in _AXES:
        if _node_dof(host_dofs, kit.seat_node, axis):
            mech[f"floor_a{axis}"] = f"{host}.{kit.seat_node}.{axis}:acc"
    # feet
    if kit.pedal_node is not None and kit.legs is not False:
        chain = (kit.legs if isinstance(kit.legs, Chain) else
                 leg_chain(data=kit.legs) if isinstance(kit.legs, str) else None)
        legs = lower_limbs(chain, feet=kit.feet, name=L)
        structures.append(legs)
        couplings += [(f"{host}.{kit.pedal_node}.z", f"{L}.pedal.z"),
                      (f"{S}.cushion.z", f"{L}.cushion.z")]
        mech["foot_az"] = f"{L}.foot.z:acc"
    elif kit.pedal_node is not None:
        mech["foot_az"] = f"{host}.{kit.pedal_node}.z:acc"
    if kit.pedal_node is None:
        for axis in _AXES:
            omitted[f"foot_a{axis}"] = "no pedal node given"
    else:
        for axis in ("x", "y"):
            if _node_dof(host_dofs, kit.pedal_node, axis):
                # the leg model is vertical: horizontally the feet follow the pedals
                mech[f"foot_a{axis}"] = f"{host}.{kit.pedal_node}.{axis}:acc"
            else:
                omitted[f"foot_a{axis}"] = (f"host has no DOF '{kit.pedal_node}.{axis}' and the "
                                            f"leg model is vertical only")
    return structures, couplings, mech, omitted


def _one_way_blocks(kit: PilotKit, host_dofs: list[str], host: str, mech: dict, omitted: dict):
    """Hand, rotation and eye blocks, their input connections and the external outputs.

    Adds the inceptor-node signals it needs to ``mech`` and what it cannot form to
    ``omitted``.
    """
    drive = {}
    z = {"seat": "seat_frame_az", "cushion": "seat_az", "floor": "floor_az",
         "upper_torso": "upper_torso_az"}[kit.arm_drive]
    if z in mech:
        drive["z"] = z
    for axis in ("x", "y"):
        if f"floor_a{axis}" in mech:
            drive[axis] = f"floor_a{axis}"
    blocks: list[System] = []
    conns: list[tuple[str, str]] = []
    outs: dict[str, list[str]] = {"seat_az": [f"{_MECH}.seat_az"]}
    eye = _resolve(kit.eyes, "eyes").replace(name="eye")
    blocks.append(eye)
    conns.append((f"{_MECH}.head_az", f"eye.{eye.inputs[0]}"))
    outs["eye_az"] = [f"eye.{eye.outputs[0]}"]
    for axis in _AXES:
        if f"foot_a{axis}" in mech:
            outs[f"foot_a{axis}"] = [f"{_MECH}.foot_a{axis}"]
    for grip, node, length, rots in (
            ("col", kit.collective_node, kit.collective_length,
             (("collective_rotation", kit.collective_rotation, "z", "collective"),)),
            ("cyc", kit.cyclic_node, kit.cyclic_length,
             (("cyclic_lon_rotation", kit.cyclic_lon_rotation, "x", "cyclic_lon"),
              ("cyclic_lat_rotation", kit.cyclic_lat_rotation, "y", "cyclic_lat")))):
        lever, drives = _lever(grip, length, rots, drive, omitted)
        node = node or kit.seat_node
        support = []
        for comp, inp in zip(("x", "y", "z", "rx", "ry", "rz"), SUPPORT_INPUTS, strict=True):
            if _node_dof(host_dofs, node, comp):
                mech[f"{grip}_support_{comp}"] = f"{host}.{node}.{comp}:acc"
                conns.append((f"{_MECH}.{grip}_support_{comp}", f"{lever.name}.{inp}"))
                support.append(inp)
        # the host's missing support DOFs do not move: their inputs are dropped
        lever = lever.select(inputs=support + [d for d, _ in drives])
        blocks.append(lever)
        for inp, sig in drives:
            conns.append((f"{_MECH}.{sig}", f"{lever.name}.{inp}"))
        for axis in _AXES:
            out = f"hand_{grip}_a{axis}"
            if _node_dof(host_dofs, node, axis):
                outs[out] = [f"{lever.name}.grip_a{axis}"]
            else:
                omitted[out] = (f"host has no DOF '{node}.{axis}': the grip's {axis} motion "
                                f"cannot be formed")
        for *_, stem in rots:
            if f"{stem}_rot" in lever.outputs and f"{stem}_rot" not in omitted:
                outs[f"{stem}_rot"] = [f"{lever.name}.{stem}_rot"]
    for extra in BODY_OUTPUTS:
        if extra in mech:
            outs[extra] = [f"{_MECH}.{extra}"]
    return blocks, conns, outs


def _lever(grip: str, length: float, rots, drive: dict, omitted: dict):
    """The grip's lever and its drive connections ``[(lever input, mech signal)]``."""
    rotations, driven = [], []
    axes = {"collective": (0.0, -1.0, 0.0), "cyclic_lon": (0.0, 1.0, 0.0),
            "cyclic_lat": (-1.0, 0.0, 0.0)}
    for label, spec, axis, stem in rots:
        block = rotation_block(spec, length, f"{stem}") if spec is not None else None
        if block is not None:
            block = _resolve(block, label)
            if block.output_units[0] != "rad":
                raise UnitError(f"pilot kit: {label} ({block.name!r}) must give a rotation in "
                                f"'rad' (the lever needs its angle), its output is in "
                                f"{block.output_units[0]!r}")
            if axis not in drive:
                omitted[f"{stem}_rot"] = (f"no drive acceleration along {axis} on the host: "
                                          f"the lever does not rotate")
                block = None
        elif spec is None:
            omitted[f"{stem}_rot"] = f"{label}=None (the lever does not rotate)"
        rotations.append(LeverRotation(f"{stem}_rot", axes[stem], block))
        if block is not None:
            driven.append((stem, axis))
    direction = (1.0, 0.0, 0.0) if grip == "col" else (0.0, 0.0, 1.0)
    lever = inceptor(length, direction, rotations, name=f"{grip}_lever")
    ins = [i for i in lever.inputs if i.startswith("a_drive")]
    return lever, [(i, drive[axis]) for i, (_, axis) in zip(ins, driven, strict=True)]


def mount_pilot(airframe: Structure, kit: PilotKit | None = None, *,
                inputs: Sequence[str] | Mapping[str, str] | None = None,
                outputs: Mapping[str, str] | None = None,
                name: str = "piloted") -> System:
    """Mount a pilot on an airframe: one :class:`~masst.System` with the GVI outputs.

    Parameters
    ----------
    airframe : Structure
        The host (modal airframe, coupled airframe + rotor, or a single mass for a
        rigid floor) with the kit's nodes, e.g. ``seat``, ``pedal``, ``hub``.
    kit : PilotKit, optional
        What to mount and where (default :class:`PilotKit()`).
    inputs : sequence or mapping of str, optional
        Host inputs to expose, by their host names (``"hub.z:force"``, an extra input
        such as ``"theta_0"``); a mapping ``{new_name: host_name}`` renames. Default:
        every host input (extra inputs and DOF forces), under its host name.
    outputs : mapping of str to str, optional
        Extra host outputs ``{name: "hub.z:acc"}`` to pass through.
    name : str
        Name of the result.

    Returns
    -------
    System
        Outputs as listed in the module notes; ``metadata["omitted_outputs"]`` says
        which are absent and why; ``metadata["pilot_kit"]`` records the kit.

    Raises
    ------
    ValidationError
        ``airframe`` not a Structure.
    NameLookupError
        Unknown node, input or output name (suggestions given).
    DuplicateNameError
        A host component named like a pilot part (``pilot_seat``...), or a pass-through
        output named like a pilot output.

    Examples
    --------
    The pilot on a rigid 500 kg floor driven by a vertical force:

    >>> import numpy as np
    >>> from masst import Structure
    >>> floor = Structure([[500.0]], [[0.0]], [[0.0]], dofs=["seat.z", "pedal.z"],
    ...                   Phi=np.ones((2, 1)), name="floor")
    >>> sys = mount_pilot(floor, inputs={"F": "seat.z:force"})
    >>> sys.outputs[:3], sys.metadata["omitted_outputs"]["hand_col_ax"][:21]
    (('seat_az', 'hand_col_az', 'hand_cyc_az'), "host has no DOF 'seat")
    """
    if not isinstance(airframe, Structure):
        raise ValidationError(f"mount_pilot: airframe must be a Structure, found "
                              f"{type(airframe).__name__}")
    kit = PilotKit() if kit is None else kit
    if not isinstance(kit, PilotKit):
        raise ValidationError(f"mount_pilot: kit must be a PilotKit, found {type(kit).__name__}")
    host = airframe.name
    parts = pilot_parts(kit, airframe.dofs, host=host)
    coupled = couple([airframe, *parts.structures], parts.couplings, name=f"{name}_structure")
    host_in, host_out = airframe.signal_names()
    if inputs is None:
        inputs = {n: n for n in host_in}
    elif not isinstance(inputs, Mapping):
        inputs = {n: n for n in inputs}
    for n in inputs.values():
        if n not in host_in:
            raise unknown_name("host input", n, host_in, where=f"airframe {host!r}")
    outputs = dict(outputs or {})
    for spec in outputs.values():
        if spec not in host_out:
            raise unknown_name("host output", spec, host_out, where=f"airframe {host!r}")
    mech_out = dict(parts.mechanical_outputs)
    clash = sorted(set(outputs) & ({o for o, _ in parts.outputs} | set(mech_out)))
    if clash:
        raise DuplicateNameError(f"mount_pilot: pass-through outputs {clash} clash with the "
                                 f"pilot kit's signal names")
    mech_out.update({f"pass_{k}": f"{host}.{v}" for k, v in outputs.items()})
    mech = coupled.to_system(inputs=[f"{host}.{n}" for n in inputs.values()], outputs=mech_out,
                             name=_MECH)
    ext_in = [(ext, f"{_MECH}.{host}.{n}") for ext, n in inputs.items()]
    ext_out = list(parts.outputs) + [(k, [f"{_MECH}.pass_{k}"]) for k in outputs]
    sys = interconnect([mech, *parts.blocks], parts.connections, ext_in, ext_out, name=name)
    meta = dict(sys.metadata)
    meta.update({"pilot_kit": kit.describe(), "omitted_outputs": dict(parts.omitted),
                 "host": host, "model": "pilot kit mounted with masst.couple + interconnect",
                 "parts_provenance": {s.name: dict(s.metadata) for s in parts.structures}})
    return sys.replace(metadata=meta)
