"""Pilot-vehicle loops built by signal name (domain spec 8.1).

Glossary
--------
H_ztheta
    Plant: from a control (e.g. collective pitch ``theta_0``, rad) to the
    pilot-seat acceleration (m/s^2).
H_BDFT
    Pilot biodynamic feedthrough: from the seat acceleration (m/s^2) to the
    involuntary inceptor rotation (rad), *added* to the control-motivated
    rotation ``delta_cm``: ``delta_0 = delta_cm + H_BDFT a``.
G
    Gear ratio, ``theta_0 = G delta_0``, both angles in rad.
L
    Loop transfer function ``L(s) = -H_ztheta G H_BDFT``. The physical loop is
    the *negative unity feedback* closure of ``L`` (``u = -y``), so the
    critical point is -1 and :func:`masst.stability.margins` applies to ``L``
    directly.
H_CL
    Closed loop from ``delta_cm`` to the acceleration,
    ``H_ztheta G / (1 - H_ztheta G H_BDFT)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.interconnect import interconnect
from ..core.system import System
from ..errors import DimensionError, ValidationError, unknown_name

__all__ = ["PilotVehicleLoop", "pilot_vehicle_loop", "loop_only", "collective_percent_to_rad",
           "scaled_loop"]


@dataclass(frozen=True, eq=False)
class PilotVehicleLoop:
    """A plant, a pilot BDFT and a gear ratio, as loop and closed-loop systems.

    Attributes
    ----------
    loop : System
        ``L(s) = -H_ztheta G H_BDFT``; input ``"a_pilot"`` (the acceleration
        entering the pilot, m/s^2), output ``"a_loop"`` (minus the plant's
        acceleration). States are named ``pilot.*`` and ``plant.*``.
    closed_loop : System
        Input ``"delta_cm"`` (control-motivated inceptor rotation, rad);
        outputs the plant acceleration (its own name), ``"delta_0"`` (total
        inceptor rotation, rad) and ``"theta_0"`` (control, rad; named after
        the plant's control input).
    gear_ratio : float
        ``G`` (rad of control per rad of inceptor).
    control, acceleration : str
        Plant input and output used.
    pilot_input, pilot_output : str
        Pilot signals used.
    """

    loop: System
    closed_loop: System
    gear_ratio: float
    control: str
    acceleration: str
    pilot_input: str
    pilot_output: str


def _pick(system: System, name: str | None, kind: str, role: str) -> str:
    names = system.inputs if kind == "input" else system.outputs
    if name is None:
        if len(names) != 1:
            raise ValidationError(f"pilot_vehicle_loop: {role} {system.name!r} has {len(names)} "
                                  f"{kind}s {list(names)}; name the one to use")
        return names[0]
    if name not in names:
        raise unknown_name(kind, name, names, where=f"{role} {system.name!r}")
    return name


def pilot_vehicle_loop(plant: System, pilot: System, gear_ratio: float = 1.0, *,
                       control: str = "theta_0", acceleration: str | None = None,
                       pilot_input: str | None = None, pilot_output: str | None = None,
                       name: str = "pvs") -> PilotVehicleLoop:
    """Close a plant through a pilot BDFT and a gear ratio (by signal names).

    Parameters
    ----------
    plant : System
        Vehicle model with input ``control`` (rad) and output ``acceleration``
        (m/s^2). A :class:`~masst.Structure` must be converted first with
        ``Structure.to_system(outputs=...)``.
    pilot : System
        BDFT from seat acceleration (m/s^2) to inceptor rotation (rad). Data in
        % of collective travel: convert with :func:`collective_percent_to_rad`.
    gear_ratio : float
        ``G`` in ``theta_0 = G delta_0`` (rad/rad).
    control : str
        Plant input driven through the gear.
    acceleration : str, optional
        Plant output fed to the pilot (default: the only output).
    pilot_input, pilot_output : str, optional
        Pilot signals (default: the only ones).
    name : str
        Name prefix of the resulting systems.

    Returns
    -------
    PilotVehicleLoop

    Raises
    ------
    NameLookupError
        Unknown signal name (closest names suggested).
    ValidationError
        Ambiguous signal (several candidates), non-finite gear ratio.
    UnitError
        Units that do not chain (e.g. a pilot output in % driving the gear).

    Examples
    --------
    A static plant ``a = 10 theta_0`` and a static pilot ``delta = -0.05 a``:
    ``L = -10 * 2 * (-0.05) = 1``.

    >>> from masst import System
    >>> from masst.stability import pilot_vehicle_loop
    >>> plant = System.gain(10.0, inputs=["theta_0"], outputs=["az"], input_units="rad",
    ...                     output_units="m/s^2")
    >>> pilot = System.gain(-0.05, inputs=["az"], outputs=["delta_0"], input_units="m/s^2",
    ...                     output_units="rad")
    >>> pvs = pilot_vehicle_loop(plant, pilot, 2.0)
    >>> float(pvs.loop.D[0, 0]), float(pvs.closed_loop.D[0, 0])
    (1.0, 10.0)
    """
    parts = _loop_parts(plant, pilot, gear_ratio, control, acceleration, pilot_input,
                        pilot_output)
    H, gear, P, chain, meta, (pilot_input, pilot_output) = parts
    control, acceleration = meta["control"], meta["acceleration"]
    loop = _loop_of(parts, name)
    cl = interconnect([H, gear, P], chain + [(f"plant.{acceleration}", f"pilot.{pilot_input}")],
                      inputs=[("delta_cm", "gear.delta_0")],
                      outputs=[(acceleration, f"plant.{acceleration}"), ("delta_0", "gear.delta_0"),
                               (control, f"gear.{control}")], name=f"{name}_closed")
    cl = cl.replace(metadata={**dict(cl.metadata), **meta})
    return PilotVehicleLoop(loop, cl, float(gear_ratio), control, acceleration, pilot_input,
                            pilot_output)


def loop_only(plant: System, pilot: System, gear_ratio: float = 1.0, *,
              control: str = "theta_0", acceleration: str | None = None,
              pilot_input: str | None = None, pilot_output: str | None = None,
              name: str = "pvs") -> System:
    """``pilot_vehicle_loop(...).loop`` without building the closed loop (the same System).

    Examples
    --------
    >>> from masst import System
    >>> plant = System.gain(10.0, inputs=["theta_0"], outputs=["az"], input_units="rad",
    ...                     output_units="m/s^2")
    >>> pilot = System.gain(-0.05, inputs=["az"], outputs=["delta_0"], input_units="m/s^2",
    ...                     output_units="rad")
    >>> float(loop_only(plant, pilot, 2.0).D[0, 0])
    1.0
    """
    return _loop_of(_loop_parts(plant, pilot, gear_ratio, control, acceleration, pilot_input,
                                pilot_output), name)


def _loop_parts(plant, pilot, gear_ratio, control, acceleration, pilot_input, pilot_output):
    """The checked blocks (pilot, gear, plant), the chain between them, the metadata and
    the pilot's signals."""
    for obj, role in ((plant, "plant"), (pilot, "pilot")):
        if not isinstance(obj, System):
            hint = " (use Structure.to_system first)" if type(obj).__name__ == "Structure" else ""
            raise ValidationError(f"pilot_vehicle_loop: {role} must be a masst.System{hint}, "
                                  f"found {type(obj).__name__}")
    if not np.isfinite(gear_ratio):
        raise ValidationError(f"pilot_vehicle_loop: gear_ratio must be finite, found {gear_ratio}")
    control = _pick(plant, control, "input", "plant")
    acceleration = _pick(plant, acceleration, "output", "plant")
    pilot_input = _pick(pilot, pilot_input, "input", "pilot")
    pilot_output = _pick(pilot, pilot_output, "output", "pilot")
    ctrl_unit = plant.input_units[plant.inputs.index(control)] or "rad"
    P = plant.select(outputs=[acceleration], inputs=[control]).replace(name="plant")
    H = pilot.select(outputs=[pilot_output], inputs=[pilot_input]).replace(name="pilot")
    gear = System.gain(float(gear_ratio), inputs=["delta_0"], outputs=[control],
                       input_units="rad", output_units=ctrl_unit, name="gear",
                       metadata={"gear_ratio": float(gear_ratio)})
    chain = [(f"pilot.{pilot_output}", "gear.delta_0"), (f"gear.{control}", f"plant.{control}")]
    meta = {"plant": plant.name, "pilot": pilot.name, "gear_ratio": float(gear_ratio),
            "control": control, "acceleration": acceleration,
            "convention": "L = -H_ztheta G H_BDFT, closed by negative unity feedback"}
    return H, gear, P, chain, meta, (pilot_input, pilot_output)


def _loop_of(parts, name: str) -> System:
    H, gear, P, chain, meta, (pilot_input, _) = parts
    loop = interconnect([H, gear, P], chain, inputs=[("a_pilot", f"pilot.{pilot_input}")],
                        outputs=[("a_loop", f"-plant.{meta['acceleration']}")],
                        name=f"{name}_loop")
    return loop.replace(metadata={**dict(loop.metadata), **meta})


def collective_percent_to_rad(pilot: System, collective_range_deg: float, *,
                              output: str | None = None) -> System:
    """Convert a BDFT in % of collective travel to rad of inceptor rotation.

    ``delta [rad] = (collective_range_deg * pi / 180 / 100) * delta [%]``.

    Parameters
    ----------
    pilot : System
        BDFT whose output is in % of the full collective travel.
    collective_range_deg : float
        Angle (deg) that 100 % of the travel represents, an assumption the
        caller states (see ``docs/stability.md``).
    output : str, optional
        Output to convert (default: every output).

    Examples
    --------
    >>> from masst import System
    >>> h = System.gain(-10.0, inputs=["az"], outputs=["delta_0"], output_units="%")
    >>> g = collective_percent_to_rad(h, 18.0)
    >>> round(float(g.D[0, 0]), 6), g.output_units
    (-0.031416, ('rad',))
    """
    if not isinstance(pilot, System):
        raise ValidationError(f"collective_percent_to_rad: pilot must be a masst.System, found "
                              f"{type(pilot).__name__}")
    if not np.isfinite(collective_range_deg) or collective_range_deg <= 0:
        raise ValidationError(f"collective_percent_to_rad: collective_range_deg must be positive, "
                              f"found {collective_range_deg}")
    rows = list(range(pilot.n_outputs)) if output is None else pilot.output_index(output)
    factor = np.deg2rad(collective_range_deg) / 100.0
    C, D = np.array(pilot.C), np.array(pilot.D)
    C[rows] *= factor
    D[rows] *= factor
    units = list(pilot.output_units)
    for r in rows:
        units[r] = "rad"
    meta = {**dict(pilot.metadata), "collective_range_deg": float(collective_range_deg),
            "converted": "output % of collective travel -> rad"}
    return pilot.replace(C=C, D=D, output_units=units, metadata=meta)


def scaled_loop(loop: System, gain: float) -> System:
    """The loop multiplied by ``gain`` (``C`` and ``D`` scaled; poles unchanged).

    Examples
    --------
    >>> from masst import System
    >>> L = System.gain(0.5, inputs=["e"], outputs=["y"])
    >>> float(scaled_loop(L, 4.0).D[0, 0])
    2.0
    """
    if not isinstance(loop, System):
        raise ValidationError(f"scaled_loop: loop must be a masst.System, found {type(loop).__name__}")
    if loop.n_outputs != 1:
        raise DimensionError(f"scaled_loop: loop {loop.name!r} must have one output, found "
                             f"{loop.n_outputs}")
    if not np.isfinite(gain):
        raise ValidationError(f"scaled_loop: gain must be finite, found {gain}")
    return loop.replace(C=gain * np.asarray(loop.C), D=gain * np.asarray(loop.D))
