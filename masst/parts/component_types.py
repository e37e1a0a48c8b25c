"""The component types an assembly file can name, beside their builders (:mod:`.builders`).

Besides these, every :mod:`masst.library` block name is a type (no options),
and ``pilot/kit`` mounts a whole pilot (seat, body, legs, arms, eyes) on a
host component in one entry: its options are the fields of
:class:`~masst.parts.biodynamics.PilotKit` (:data:`PILOT_KIT_OPTIONS`).

Examples
--------
>>> get_type("lumped/chain").options["masses"].unit
'kg'
>>> get_type("no/such") is None
True
>>> "legs" in PILOT_KIT_OPTIONS and "host" in PILOT_KIT_OPTIONS
True
"""

from __future__ import annotations

from ..data_paths import REFERENCE_AIRFRAME_TABLE
from .biodynamics.kit import YAML_OPTIONS
from .component_type import ComponentType, OptionSpec

__all__ = ["BUILTIN_TYPES", "PILOT_KIT", "PILOT_KIT_OPTIONS", "component_types", "get_type"]

O = OptionSpec
_B = "masst.parts.builders"

BUILTIN_TYPES: tuple[ComponentType, ...] = (
    ComponentType(
        "lumped/chain", "masst.parts.lumped:spring_mass_chain",
        "Chain of masses joined by springs and dashpots (one direction).",
        {"masses": O("masses_kg", "kg", "masses from the base outwards"),
         "stiffness": O("stiffness_n_m", "N/m", "one per link"),
         "damping": O("damping_n_s_m", "N*s/m", "one per link"),
         "nodes": O("nodes", None, "node names of the masses"),
         "base": O("base", None, "massless base node (omit: grounded)"),
         "direction": O("direction", None, "DOF component, default z")}),
    ComponentType(
        "airframe/reference", f"{_B}:airframe_modes",
        "Reference medium helicopter airframe, free-free modes (components/airframe).",
        {"n_modes": O("n_modes", None, "keep the first n modes (rigid included)"),
         "damping": O("damping", "", "modal damping ratio of the elastic modes"),
         "f_max": O("f_max_hz", "Hz", "keep the modes up to this frequency")},
        shipped={"modes": ("modal_table", REFERENCE_AIRFRAME_TABLE)}),
    ComponentType(
        "airframe/modal_file", f"{_B}:airframe_modes",
        "Airframe modes from a modal table file (HDF5/NPZ/CSV, docs/structures.md).",
        {"path": O("modes", None, "the modal table file", reads="modal_table"),
         "n_modes": O("n_modes", None, "keep the first n modes"),
         "damping": O("damping", "", "modal damping ratio of the elastic modes"),
         "f_max": O("f_max_hz", "Hz", "keep the modes up to this frequency")}),
    ComponentType(
        "rotor/articulated", f"{_B}:rotor_articulated",
        "Articulated flap/lag rotor in hover, multiblade coordinates, on a 6-DOF hub node.",
        {"n_blades": O("n_blades", None, "number of blades"),
         "rotor_speed": O("rotor_speed_rpm", "rpm", "rotor speed"),
         "blade_mass": O("blade_mass_kg", "kg", "mass of one (uniform) blade"),
         "radius": O("radius_m", "m", "rotor radius"),
         "hinge_offset": O("hinge_offset_m", "m", "flap and lag hinge offset"),
         "lock": O("lock", "", "Lock number"),
         "lag_damper": O("lag_damper_nms_rad", "N*m*s/rad", "lag damper per blade"),
         "flap_spring": O("flap_spring_nm_rad", "N*m/rad", "flap hinge spring"),
         "delta3": O("delta3_deg", "deg", "pitch-flap coupling angle"),
         "lag": O("lag", None, "model the lag motion (true/false)"),
         "hub_dofs": O("hub_dofs", None, "hub DOF components kept"),
         "hub_node": O("hub_node", None, "hub node name"),
         "flap_bending_modes": O("flap_bending_modes", None,
                                 "elastic flap bending modes per blade (0: rigid blade)"),
         "flap_stiffness": O("flap_stiffness_nm2", "N*m^2", "blade flap bending stiffness EI"),
         "torsion_frequency": O("torsion_per_rev", "", "rotating first torsion frequency "
                                "(per rev; absent: no torsion mode)"),
         "cg_offset": O("cg_offset_m", "m", "blade centre of mass aft of the elastic axis"),
         "blade_damping": O("blade_damping", "", "structural damping ratio of blade modes")}),
    ComponentType(
        "rotor/heave_coning", f"{_B}:rotor_heave_coning",
        "Heave and collective flapping in hover (seed 001 data).",
        {"hub_mass": O("hub_mass_kg", "kg", "mass in heave"),
         "n_blades": O("n_blades", None, "number of blades"),
         "radius": O("radius_m", "m", "rotor radius"),
         "rotor_speed": O("rotor_speed_rpm", "rpm", "rotor speed"),
         "S_b": O("S_b", "kg*m", "blade first moment"),
         "I_b": O("I_b", "kg*m^2", "blade flap inertia"),
         "lock": O("lock", "", "Lock number"),
         "nu_b": O("nu_b", "", "flap frequency (per rev)"),
         "delta3": O("delta3_deg", "deg", "pitch-flap coupling (off when absent)")}),
    ComponentType(
        "rotor/ground_resonance", f"{_B}:rotor_ground_resonance",
        "Hammond (1974) 4-blade lag rotor on a hub with springs and dampers (ground resonance).",
        {"rotor_speed": O("rotor_speed_rpm", "rpm", "rotor speed"),
         "lag_damping": O("lag_damping", "", "factor on the nominal lag damper (0: none)"),
         "hub_damping": O("hub_damping", None, "keep the hub dampers (true/false)")}),
    ComponentType(
        "actuator/second_order", f"{_B}:actuator_second_order",
        "Servo actuator command model w^2/(s^2 + 2 zeta w s + w^2).",
        {"bandwidth": O("bandwidth_hz", "Hz", "natural frequency"),
         "damping": O("damping", "", "damping ratio"),
         "unit": O("unit", None, "unit of command and output")}),
    ComponentType(
        "actuator/swashplate", f"{_B}:swashplate",
        "Three main-rotor actuators between swashplate commands and rotor controls.",
        {"kind": O("kind", None, "second_order or hydraulic"),
         "bandwidth": O("bandwidth_hz", "Hz", "second_order: natural frequency"),
         "damping": O("damping", "", "second_order: damping ratio"),
         "lever": O("lever_m_rad", "m/rad", "actuator travel per rad of pitch")}),
    ComponentType(
        "pilot/seat", f"{_B}:pilot_seat",
        "Seat and cushion (seed 003 Table 3), DOFs floor.z, seat.z, cushion.z.",
        {"seat_mass": O("seat_mass_kg", "kg", ""), "seat_stiffness": O("seat_stiffness_n_m", "N/m", ""),
         "seat_damping": O("seat_damping_n_s_m", "N*s/m", ""),
         "cushion_mass": O("cushion_mass_kg", "kg", ""),
         "cushion_stiffness": O("cushion_stiffness_n_m", "N/m", ""),
         "cushion_damping": O("cushion_damping_n_s_m", "N*s/m", ""),
         "horizontal": O("horizontal", None, "add floor.x, floor.y with the seat mass (true/false)")}),
    ComponentType(
        "pilot/legs", f"{_B}:pilot_legs",
        "Lower limbs between pedal.z and cushion.z (seed 003 Table 2 or physiological damping).",
        {"feet": O("feet", None, "pedal (feet on the pedals) or rigid"),
         "data": O("data", None, "published (seed 003 Table 2) or physiological"),
         "horizontal": O("horizontal", None,
                         "add pedal.x/y and cushion.x/y with the leg masses (true/false)")}),
    ComponentType(
        "pilot/body", f"{_B}:pilot_body",
        "Seated body, Boileau & Rakheja 4-DOF chain on cushion.z.",
        {"horizontal": O("horizontal", None, "add cushion.x, cushion.y with the body mass "
                                             "(true/false)")}),
    ComponentType(
        "pilot/collective", f"{_B}:pilot_collective",
        "Collective lever hinged at an airframe node: grip = support + alpha x r + L theta''.",
        {"length": O("length_m", "m", "hinge to grip"),
         "direction": O("direction", None, "lever direction, hinge to grip [x, y, z]"),
         "axis": O("axis", None, "rotation axis [x, y, z]; grip moves along axis x r"),
         "offset": O("offset_m", None, "hinge relative to the driving node [x, y, z] m"),
         "feedthrough": O("feedthrough", None, "mayo/<kind> (for this length), a library "
                                               "rotation block, or none")}),
    ComponentType(
        "pilot/cyclic", f"{_B}:pilot_cyclic",
        "Cyclic stick hinged at an airframe node, longitudinal and lateral rotations.",
        {"length": O("length_m", "m", "pivot to grip"),
         "direction": O("direction", None, "stick direction, pivot to grip [x, y, z]"),
         "lon_axis": O("lon_axis", None, "longitudinal rotation axis [x, y, z]"),
         "lat_axis": O("lat_axis", None, "lateral rotation axis [x, y, z]"),
         "offset": O("offset_m", None, "pivot relative to the driving node [x, y, z] m"),
         "lon_feedthrough": O("lon_feedthrough", None, "mayo/<kind>, a library block or none"),
         "lat_feedthrough": O("lat_feedthrough", None, "mayo/<kind>, a library block or none")}),
    ComponentType(
        "pilot/eye", f"{_B}:pilot_eye",
        "Head-to-eye block (a_head -> a_eye).",
        {"peak": O("peak_hz", "Hz", "frequency of the eye amplification peak"),
         "damping": O("damping", "", "damping ratio"),
         "rigid": O("rigid", None, "rigid eye (eye = head)")}),
)

#: The type name of the one-entry pilot kit.
PILOT_KIT = "pilot/kit"
#: Options of the pilot kit: the host component, then the YAML fields of PilotKit.
PILOT_KIT_OPTIONS = ("host", *YAML_OPTIONS)


def component_types() -> dict[str, ComponentType]:
    """All built-in types by name (a fresh dict; the table itself is constant)."""
    return {t.name: t for t in BUILTIN_TYPES}


def get_type(name: str) -> ComponentType | None:
    """The built-in type ``name``, or None."""
    return component_types().get(name)
