"""Component builders with scalar, unit-carrying options, for assembly files.

Each function takes plain numbers (the units are in the parameter names and
docstrings; the YAML layer converts to them) and returns a
:class:`~masst.Structure` or :class:`~masst.System` named ``name``. They are
thin: the models themselves live in :mod:`masst.parts.modal`,
:mod:`masst.parts.rotor`, :mod:`masst.parts.actuator` and
:mod:`masst.parts.biodynamics`. Builders read no files: what a type's files hold
is read by the assembly layer and passed in (:mod:`masst.parts.component_type`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..core.structure import Structure
from ..core.system import System

if TYPE_CHECKING:
    from .modal import ModalData

__all__ = ["airframe_modes", "rotor_articulated",
           "rotor_heave_coning",
           "swashplate", "actuator_second_order", "pilot_seat", "pilot_legs", "pilot_body",
           "pilot_eye", "pilot_collective", "pilot_cyclic", "rotor_ground_resonance",
           "REFERENCE_ROTOR"]

#: Main rotor of the reference helicopter (seed 001 blade data, articulated
#: with a small hinge offset and a lag damper; values and reasons in docs/reference-helicopter.md).
REFERENCE_ROTOR = {"n_blades": 5, "rotor_speed_rpm": 330.0, "blade_mass_kg": 40.0,
                   "radius_m": 6.0, "hinge_offset_m": 0.25, "lock": 8.3,
                   "lag_damper_nms_rad": 2.0e3, "flap_spring_nm_rad": 0.0}


def airframe_modes(*, modes: ModalData, n_modes: int | None = None, damping: float = 0.015,
                   f_max_hz: float | None = None, name: str = "airframe") -> Structure:
    """An airframe from its free-free modes, optionally truncated.

    The types ``airframe/reference`` (the shipped reference airframe) and
    ``airframe/modal_file`` (a modal table file) build with it; the assembly layer
    reads the table and passes its content in (:mod:`masst.parts.component_type`).

    Parameters
    ----------
    modes : ModalData
        The modal table.
    n_modes : int, optional
        Keep the first ``n_modes`` (rigid ones included); default all.
    damping : float
        Modal damping ratio of the elastic modes (default 1.5%).
    f_max_hz : float, optional
        Keep the modes up to this frequency (rigid-body modes always).
    name : str
        Component name.

    Examples
    --------
    >>> from masst.parts.modal import ModalData
    >>> md = ModalData(freq_hz=[2.0, 5.0], shapes=[[1.0, 0.5]], dofs=["tip.z"])
    >>> s = airframe_modes(modes=md, f_max_hz=3.0)  # the 2 Hz mode: K = (2 pi 2 Hz)^2 mu
    >>> s.coords, round(float(s.K[0, 0]), 3)
    (('mode1',), 157.914)
    """
    band = None if f_max_hz is None else (0.0, float(f_max_hz))
    return modes.to_structure(name=name, damping=damping, n_modes=n_modes, freq_range_hz=band)


def rotor_articulated(*, n_blades: int = 5, rotor_speed_rpm: float = 330.0,
                      blade_mass_kg: float = 40.0, radius_m: float = 6.0,
                      hinge_offset_m: float = 0.25, lock: float = 8.3,
                      lag_damper_nms_rad: float = 2.0e3, flap_spring_nm_rad: float = 0.0,
                      delta3_deg: float | None = None, lag: bool = True,
                      hub_dofs: Sequence[str] = ("x", "y", "z", "rx", "ry", "rz"),
                      hub_node: str = "hub", flap_bending_modes: int = 0,
                      flap_stiffness_nm2: float = 5.0e4, torsion_per_rev: float | None = None,
                      cg_offset_m: float = 0.0, blade_damping: float = 0.01,
                      name: str = "rotor") -> Structure:
    """Articulated rotor in hover, multiblade coordinates, uniform blades, on a hub node.

    Uniform blade: ``S = m R / 2``, ``I = m R^2 / 3`` about the shaft axis for a
    hinge at the centre (the :class:`~masst.parts.rotor.Blade` helper computes
    them about the hinge). With ``flap_bending_modes > 0`` the blade is elastic: the
    rigid flap and that many flap bending modes of the rotating hinged beam
    (:func:`~masst.parts.rotor.elastic_blade.hinged_blade_modes`, ``EI`` =
    ``flap_stiffness_nm2``), plus a torsion mode at ``torsion_per_rev`` when given
    (radius of gyration 0.1 m about the elastic axis).
    """
    from .rotor import Blade, articulated_rotor

    blade = Blade.uniform(mass=blade_mass_kg, radius=radius_m, hinge_offset=hinge_offset_m,
                          k_flap=flap_spring_nm_rad, c_lag=lag_damper_nms_rad)
    omega = rotor_speed_rpm * 2 * np.pi / 60.0
    if flap_bending_modes or torsion_per_rev:
        from .rotor.elastic_blade import ElasticBlade, hinged_blade_modes, torsion_mode

        if flap_spring_nm_rad:
            from ..errors import ValidationError

            raise ValidationError(f"component {name!r}: flap_spring applies to the rigid blade; "
                                  f"an elastic blade takes its flap stiffness from EI")
        m_l = blade_mass_kg / (radius_m - hinge_offset_m)
        modes = hinged_blade_modes(radius=radius_m, hinge_offset=hinge_offset_m,
                                   mass_per_length=m_l, flap_stiffness=flap_stiffness_nm2,
                                   omega=omega, n_modes=1 + int(flap_bending_modes),
                                   damping=blade_damping)
        modes[0] = dataclasses.replace(modes[0], damping=0.0)  # the hinge flap: no structure
        i_theta = m_l * 0.1 ** 2
        if torsion_per_rev:
            modes.append(torsion_mode(radius=radius_m, hinge_offset=hinge_offset_m,
                                      freq_hz=torsion_per_rev * omega / (2 * np.pi),
                                      torsion_inertia_per_length=i_theta,
                                      damping=blade_damping))
        blade = ElasticBlade(blade, tuple(modes), m_l, omega, cg_offset=cg_offset_m,
                             torsion_inertia_per_length=i_theta)
    return articulated_rotor(blade, n_blades=int(n_blades), omega=omega, lock=lock,
                             delta3_deg=delta3_deg, lag=bool(lag), hub_dofs=tuple(hub_dofs),
                             hub_node=hub_node, name=name)


def rotor_heave_coning(*, hub_mass_kg: float = 4000.0, n_blades: int = 5, radius_m: float = 6.0,
                       rotor_speed_rpm: float = 330.0, S_b: float = 120.0, I_b: float = 480.0,
                       lock: float = 8.3, nu_b: float = 1.04, delta3_deg: float | None = None,
                       name: str = "rotor") -> Structure:
    """Heave + collective flapping in hover (seed 001 data)."""
    from .rotor import heave_coning

    return heave_coning(m_h=hub_mass_kg, n_blades=int(n_blades), R=radius_m,
                        omega_rpm=rotor_speed_rpm, S_b=S_b, I_b=I_b, lock=lock, nu_b=nu_b,
                        delta3_deg=delta3_deg, name=name)


def actuator_second_order(*, bandwidth_hz: float = 12.0, damping: float = 0.7,
                          unit: str = "rad", name: str = "actuator") -> System:
    """Second-order command model ``w^2 / (s^2 + 2 zeta w s + w^2)``, w = 2 pi bandwidth_hz."""
    from .actuator import second_order_actuator

    return second_order_actuator(2 * np.pi * bandwidth_hz, damping, unit=unit, name=name)


def swashplate(*, kind: str = "second_order", bandwidth_hz: float = 12.0, damping: float = 0.7,
               lever_m_rad: float = 0.2, name: str = "swashplate") -> System:
    """Three main-rotor actuators between swashplate commands and rotor controls.

    ``kind="second_order"``: each actuator is the command model (its load input
    has no effect); ``kind="hydraulic"``: the Merritt model with dynamic
    compliance of the illustrative actuator (its default adds piston damping, see docs/actuators.md).
    """
    from .actuator import hydraulic_actuator, second_order_actuator, swashplate_actuators

    if kind == "hydraulic":
        acts = [hydraulic_actuator(name=f"act{j}") for j in range(3)]
    elif kind == "second_order":
        acts = []
        for j in range(3):
            a = second_order_actuator(2 * np.pi * bandwidth_hz, damping, unit="m", name=f"act{j}")
            # the command model is stiff to load: a load input with no effect keeps the
            # (command, load force) interface of swashplate_actuators
            acts.append(System(a.A, np.hstack([a.B, np.zeros((a.n_states, 1))]), a.C,
                               np.hstack([a.D, np.zeros((1, 1))]),
                               inputs=["command", "load_force"], outputs=a.outputs,
                               states=a.states, input_units=["m", "N"],
                               output_units=a.output_units, name=a.name, metadata=a.metadata))
    else:
        from ..errors import ValidationError

        raise ValidationError(f"swashplate {name!r}: kind must be 'second_order' or 'hydraulic', "
                              f"found {kind!r}")
    return swashplate_actuators(acts, lever=lever_m_rad, name=name)


def pilot_seat(*, seat_mass_kg: float | None = None, seat_stiffness_n_m: float | None = None,
               seat_damping_n_s_m: float | None = None, cushion_mass_kg: float | None = None,
               cushion_stiffness_n_m: float | None = None,
               cushion_damping_n_s_m: float | None = None, horizontal: bool = False,
               name: str = "seat") -> Structure:
    """Seat and cushion (seed 003 Table 3), any value overridable; DOFs floor/seat/cushion.

    ``horizontal`` adds ``floor.x`` and ``floor.y`` carrying the seat and cushion masses
    rigidly (the seat model is vertical: horizontally it moves with the floor).
    """
    from .biodynamics.seat import seat_chain, seat_cushion

    chain = seat_chain()
    for seg, m, k, c in (("seat", seat_mass_kg, seat_stiffness_n_m, seat_damping_n_s_m),
                         ("cushion", cushion_mass_kg, cushion_stiffness_n_m,
                          cushion_damping_n_s_m)):
        changes = {key: v for key, v in (("mass", m), ("stiffness", k), ("damping", c))
                   if v is not None}
        if changes:
            chain = chain.with_segment(seg, **changes)
    s = seat_cushion(chain, name=name)
    if horizontal:
        from .biodynamics.lumped import add_rigid_masses

        total = float(np.trace(s.M))
        s = add_rigid_masses(s, {"floor.x": total, "floor.y": total},
                             note="seat and cushion masses rigid to the floor horizontally")
    return s


def pilot_legs(*, feet: str = "pedal", data: str = "published", horizontal: bool = False,
               name: str = "legs") -> Structure:
    """Lower limbs between the pedal and the cushion: seed 003 Table 2 (``data="published"``)
    or the physiological damping variant (``"physiological"``); ``horizontal`` adds the
    leg masses rigidly in x and y (feet and calves at the pedal, thighs on the cushion)."""
    from .biodynamics.legs import leg_chain, lower_limbs

    return lower_limbs(leg_chain(data=data), feet=feet, horizontal=bool(horizontal), name=name)


def pilot_body(*, horizontal: bool = False, name: str = "body") -> Structure:
    """Seated body, Boileau & Rakheja 4-DOF chain on the cushion;
    ``horizontal`` adds its mass rigidly to ``cushion.x`` and ``cushion.y``."""
    from .biodynamics.lumped import add_rigid_masses
    from .biodynamics.torso import boileau_rakheja

    s = boileau_rakheja().structure.replace(name=name)
    if horizontal:
        total = float(np.trace(s.M))
        s = add_rigid_masses(s, {"cushion.x": total, "cushion.y": total},
                             note="body mass rigid to the cushion horizontally")
    return s


def pilot_collective(*, length_m: float | None = None, direction=None, axis=None, offset_m=None,
                     feedthrough: str = "mayo/mesomorphic", name: str = "collective") -> System:
    """Collective lever hinged on an airframe node (masst.parts.biodynamics.inceptor)."""
    from .biodynamics.inceptor import COLLECTIVE_LENGTH_M, collective_lever

    kw = {k: tuple(float(x) for x in v) for k, v in
          (("direction", direction), ("axis", axis), ("offset_m", offset_m)) if v is not None}
    return collective_lever(length_m=COLLECTIVE_LENGTH_M if length_m is None else length_m,
                            feedthrough=feedthrough, name=name, **kw)


def pilot_cyclic(*, length_m: float | None = None, direction=None, lon_axis=None, lat_axis=None,
                 offset_m=None, lon_feedthrough: str = "mayo/mesomorphic",
                 lat_feedthrough: str = "mayo/mesomorphic", name: str = "cyclic") -> System:
    """Cyclic stick hinged on an airframe node (masst.parts.biodynamics.inceptor)."""
    from .biodynamics.inceptor import CYCLIC_LENGTH_M, cyclic_stick

    kw = {k: tuple(float(x) for x in v) for k, v in
          (("direction", direction), ("lon_axis", lon_axis), ("lat_axis", lat_axis),
           ("offset_m", offset_m)) if v is not None}
    return cyclic_stick(length_m=CYCLIC_LENGTH_M if length_m is None else length_m,
                        lon_feedthrough=lon_feedthrough, lat_feedthrough=lat_feedthrough,
                        name=name, **kw)


def pilot_eye(*, peak_hz: float | None = None, damping: float | None = None, rigid: bool = False,
              name: str = "eye") -> System:
    """Head-to-eye block (absolute eye acceleration per head acceleration)."""
    from .biodynamics.eyes import eye_block

    return eye_block(peak_hz, damping, rigid=rigid, name=name)


def rotor_ground_resonance(*, rotor_speed_rpm: float = 200.0, lag_damping: float = 1.0,
                           hub_damping: bool = True, name: str = "rotor") -> Structure:
    """Hammond (1974) lag rotor on a hub with springs and dampers.

    ``lag_damping`` scales the nominal lag damper (0 removes it); DOFs ``hub.x``, ``hub.y``.
    """
    from .rotor import ground_resonance_model

    return ground_resonance_model(omega=rotor_speed_rpm * 2 * np.pi / 60.0,
                                  lag_damping=lag_damping, hub_damping=bool(hub_damping),
                                  name=name)
