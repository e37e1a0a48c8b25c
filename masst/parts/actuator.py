"""Servo actuators: second-order command model and hydraulic actuator with compliance.

Glossary
--------
w_a, zeta_a
    Natural frequency (rad/s) and damping ratio of the command model
    ``H_act(s) = w_a^2 / (s^2 + 2 zeta_a w_a s + w_a^2)``.
beta, A, V_t, M_t
    Effective bulk modulus (Pa), piston area (m^2), total trapped volume
    (m^3), moving mass (kg).
K_ce, K_v
    Total flow-pressure coefficient (m^5/(N s)) and velocity (loop) gain (1/s).
w_h, zeta_h
    Hydraulic natural frequency ``sqrt(4 beta A^2 / (V_t M_t))`` (rad/s) and
    damping ratio ``(K_ce / A) sqrt(beta M_t / V_t)`` (+ ``B_p``
    term), Merritt (1967).
x, delta, F
    Piston position (m), position command (m), load force (N, positive when
    it pushes the piston back, i.e. compresses the actuator).

Valve-controlled actuator (Merritt 1967 standard form):
``x = H_d(s) delta + H_c(s) F``, ``H_d = K_v / D(s)``,
``H_c = -(K_ce / A^2) (1 + V_t s / (4 beta K_ce)) / D(s)``,
``D(s) = s^3 / w_h^2 + 2 zeta_h s^2 / w_h + s + K_v``.
It is realized from the physical equations (states ``x, x', p_L``)::

    M_t x''          = A p_L - B_p x' - F
    V_t / (4 beta) p_L' = A K_v (delta - x) - K_ce p_L - A x'

which give exactly the transfer functions above (with ``B_p = 0``); the state
``A p_L`` (N) replaces the pressure to keep the matrix entries well scaled.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..core.interconnect import interconnect
from ..core.system import System
from ..errors import ValidationError

__all__ = ["second_order_actuator", "HydraulicActuatorData", "ILLUSTRATIVE_ACTUATOR",
           "DEFAULT_ACTUATOR",
           "hydraulic_actuator", "hydraulic_transfer", "bandwidth_hz", "swashplate_actuators"]


def second_order_actuator(omega_a: float, zeta_a: float, *, unit: str = "m",
                          name: str = "actuator", command: str = "command",
                          output: str = "position") -> System:
    """Command model ``w_a^2 / (s^2 + 2 zeta_a w_a s + w_a^2)`` (unit static gain).

    Parameters
    ----------
    omega_a : float
        Natural frequency (rad/s).
    zeta_a : float
        Damping ratio (> 0).
    unit : str
        Unit of command and output (``"m"`` for a piston, ``"rad"`` for pitch).

    Examples
    --------
    >>> import numpy as np
    >>> act = second_order_actuator(2 * np.pi * 10, 0.7)
    >>> float(act.dc_gain()[0, 0])
    1.0
    """
    if not np.isfinite(omega_a) or omega_a <= 0:
        raise ValidationError(f"second_order_actuator {name!r}: omega_a must be positive "
                              f"(rad/s), found {omega_a!r}")
    if not np.isfinite(zeta_a) or zeta_a <= 0:
        raise ValidationError(f"second_order_actuator {name!r}: zeta_a must be positive, "
                              f"found {zeta_a!r}")
    w = float(omega_a)
    # physical states: position and rate
    A = [[0.0, 1.0], [-w * w, -2 * zeta_a * w]]
    return System(A, [[0.0], [w * w]], [[1.0, 0.0]], [[0.0]], inputs=[command],
                  outputs=[output], states=[f"{output}", f"{output}_dot"], input_units=[unit],
                  output_units=[unit], name=name,
                  metadata={"model": "second-order actuator", "omega_a_rad_s": w,
                            "zeta_a": float(zeta_a)})


@dataclass(frozen=True)
class HydraulicActuatorData:
    """Parameters of a valve-controlled hydraulic actuator (SI units).

    Attributes
    ----------
    beta : float
        Effective bulk modulus (Pa).
    area : float
        Piston area ``A`` (m^2).
    volume : float
        Total trapped volume ``V_t`` (m^3).
    mass : float
        Moving mass ``M_t`` (kg).
    kce : float
        Flow-pressure coefficient ``K_ce`` (m^5/(N s)).
    kv : float
        Velocity gain ``K_v`` (1/s).
    bp : float
        Viscous piston damping ``B_p`` (N s/m), 0 in the standard form.
    source : str
    """

    beta: float
    area: float
    volume: float
    mass: float
    kce: float
    kv: float
    bp: float = 0.0
    source: str = ""

    def __post_init__(self):
        for k in ("beta", "area", "volume", "mass", "kce", "kv"):
            v = getattr(self, k)
            if not np.isfinite(v) or v <= 0:
                raise ValidationError(f"HydraulicActuatorData: {k} must be positive, found {v!r}")
        if not np.isfinite(self.bp) or self.bp < 0:
            raise ValidationError(f"HydraulicActuatorData: bp must be >= 0, found {self.bp!r}")

    @property
    def omega_h(self) -> float:
        """Hydraulic natural frequency ``sqrt(4 beta A^2 / (V_t M_t))`` (rad/s)."""
        return float(np.sqrt(4 * self.beta * self.area ** 2 / (self.volume * self.mass)))

    @property
    def zeta_h(self) -> float:
        """Hydraulic damping ratio (Merritt 1967):
        ``(K_ce / A) sqrt(beta M_t / V_t) + (B_p / (4 A)) sqrt(V_t / (beta M_t))``."""
        return float(self.kce / self.area * np.sqrt(self.beta * self.mass / self.volume)
                     + self.bp / (4 * self.area) * np.sqrt(self.volume / (self.beta * self.mass)))

    @property
    def routh_margin(self) -> float:
        """``a2 a1 / (a3 a0) - 1`` of the cubic ``D(s)``: > 0 stable, 0 on the boundary.

        Without ``B_p`` this is ``2 zeta_h omega_h / K_v - 1 = 4 beta K_ce / (V_t K_v) - 1``.
        """
        a3, a2, a1, a0 = self._cubic()
        return float(a2 * a1 / (a3 * a0) - 1.0)

    def _cubic(self) -> tuple[float, float, float, float]:
        """Coefficients of ``D(s)`` (s^3 .. s^0), exact for the physical model."""
        wh, zh = self.omega_h, self.zeta_h
        return (1 / wh ** 2, 2 * zh / wh, 1 + self.kce * self.bp / self.area ** 2, self.kv)

    @property
    def static_compliance(self) -> float:
        """``|H_c(0)| = K_ce / (A^2 K_v)`` (m/N)."""
        return float(self.kce / (self.area ** 2 * self.kv))

    @property
    def static_stiffness(self) -> float:
        """``A^2 K_v / K_ce`` (N/m), the inverse of the static compliance."""
        return 1.0 / self.static_compliance


#: Illustrative actuator (not a specific helicopter), converted
#: to SI where read: beta 1 GPa, A 15 cm^2, V_t 200 cm^3, M_t 50 kg,
#: K_ce 5e-12 m^5/(N s), K_v 100 1/s.
ILLUSTRATIVE_ACTUATOR = HydraulicActuatorData(
    beta=1.0e9, area=15.0 * 1e-4, volume=200.0 * 1e-6, mass=50.0, kce=5e-12, kv=100.0,
    source="illustrative values (cm^2 -> 1e-4 m^2, cm^3 -> 1e-6 m^3)")


#: Default actuator of the builders: the illustrative values plus a piston damping
#: ``B_p = 4750 N s/m``. With ``B_p = 0`` the illustrative data satisfy
#: ``4 beta K_ce / V_t = K_v`` exactly, which puts the hydraulic resonance on the
#: Routh-Hurwitz stability boundary (undamped at 151 Hz); ``B_p`` gives it about 5 %
#: damping and leaves the static stiffness and the bandwidth unchanged.
DEFAULT_ACTUATOR = HydraulicActuatorData(
    beta=1.0e9, area=15.0 * 1e-4, volume=200.0 * 1e-6, mass=50.0, kce=5e-12, kv=100.0,
    bp=4750.0, source="illustrative values + B_p 4750 N s/m (masst choice)")


def hydraulic_transfer(data: HydraulicActuatorData, s) -> tuple[np.ndarray, np.ndarray]:
    """``(H_d(s), H_c(s))`` of the Merritt standard form at complex ``s`` (rad/s).

    Uses ``zeta_h`` of :attr:`HydraulicActuatorData.zeta_h`; with ``B_p > 0`` the
    ``s`` coefficient of ``D`` is ``1 + K_ce B_p / A^2`` (exact for the physical
    model; the standard form drops this tiny term).
    """
    s = np.asarray(s, dtype=complex)
    a3, a2, a1, a0 = data._cubic()
    D = a3 * s ** 3 + a2 * s ** 2 + a1 * s + a0
    Hd = data.kv / D
    Hc = -(data.kce / data.area ** 2) * (1 + data.volume * s / (4 * data.beta * data.kce)) / D
    return Hd, Hc


def hydraulic_actuator(data: HydraulicActuatorData = DEFAULT_ACTUATOR, *,
                       name: str = "actuator", command: str = "command",
                       load: str = "load_force", output: str = "position",
                       rates: bool = True) -> System:
    """Hydraulic actuator as a two-input block ``(command, load force) -> position``.

    Parameters
    ----------
    data : HydraulicActuatorData
        Default :data:`DEFAULT_ACTUATOR` (stable); :data:`ILLUSTRATIVE_ACTUATOR`
        is marginally stable (see there).
    name, command, load, output : str
        Block and signal names.
    rates : bool
        Also output ``<output>_rate`` (m/s) and ``<output>_acc`` (m/s^2); the
        acceleration has a feedthrough from the load force.

    Returns
    -------
    System
        States ``x`` (m), ``x_dot`` (m/s) and the piston force ``A p_L`` (N).

    Examples
    --------
    >>> act = hydraulic_actuator()
    >>> act.inputs, act.outputs[0]
    (('command', 'load_force'), 'position')
    >>> round(ILLUSTRATIVE_ACTUATOR.omega_h / (2 * 3.141592653589793), 1)
    151.0
    """
    d = data
    cap = d.volume / (4 * d.beta)  # hydraulic capacitance (m^5/N)
    # third state: piston force A p_L (N) rather than the pressure, for scaling
    k_h = d.area ** 2 / cap       # hydraulic stiffness 4 beta A^2 / V_t (N/m)
    A = np.array([[0.0, 1.0, 0.0],
                  [0.0, -d.bp / d.mass, 1.0 / d.mass],
                  [-k_h * d.kv, -k_h, -d.kce / cap]])
    B = np.array([[0.0, 0.0], [0.0, -1.0 / d.mass], [k_h * d.kv, 0.0]])
    C = [[1.0, 0.0, 0.0]]
    D = [[0.0, 0.0]]
    outputs, units = [output], ["m"]
    if rates:
        C = C + [[0.0, 1.0, 0.0], list(A[1])]
        D = D + [[0.0, 0.0], list(B[1])]
        outputs += [f"{output}_rate", f"{output}_acc"]
        units += ["m/s", "m/s^2"]
    return System(A, B, C, D, inputs=[command, load], outputs=outputs,
                  states=["x", "x_dot", "piston_force"], input_units=["m", "N"], output_units=units,
                  name=name, metadata={"model": "hydraulic actuator (Merritt 1967)",
                                       "omega_h_rad_s": d.omega_h, "zeta_h": d.zeta_h,
                                       "static_stiffness_N_per_m": d.static_stiffness,
                                       "source": d.source})


def bandwidth_hz(system: System, input: str | int = 0, output: str | int = 0,
                 level_db: float = -10 * np.log10(2.0), f_max_hz: float = 1e4) -> float:
    """First frequency (Hz) where ``|H|`` falls ``level_db`` below its static gain.

    The default level is the half-power point, ``|H| = |H(0)| / sqrt(2)``
    (-3.01 dB).

    Scans a log grid then refines the crossing with Brent's method on the
    exact ``|H(j omega)|``.

    Raises
    ------
    ValidationError
        No crossing below ``f_max_hz`` or a zero/infinite static gain.
    """
    sub = system.select(outputs=[output], inputs=[input])
    A, b, c, d = sub.A, sub.B[:, 0], sub.C[0], complex(sub.D[0, 0])

    def gain(s):
        if A.shape[0] == 0:
            return abs(d)
        with np.errstate(all="ignore"):
            try:
                x = np.linalg.solve(s * np.eye(A.shape[0]) - A, b.astype(complex))
            except np.linalg.LinAlgError:
                return np.inf
        return abs(c @ x + d)

    g0 = gain(0.0)
    if not np.isfinite(g0) or g0 == 0:
        raise ValidationError(f"bandwidth_hz: system {system.name!r} has static gain {g0}")
    target = g0 * 10 ** (level_db / 20)

    def gap(f):
        return gain(2j * np.pi * f) - target

    grid = np.geomspace(1e-4, f_max_hz, 400)
    vals = np.array([gap(f) for f in grid])
    idx = np.flatnonzero(vals < 0)
    if idx.size == 0:
        raise ValidationError(f"bandwidth_hz: |H| of {system.name!r} stays above "
                              f"{level_db} dB up to {f_max_hz} Hz")
    i = int(idx[0])
    if i == 0:
        return float(grid[0])
    import scipy.optimize  # on first use: building a model does not need it

    return float(scipy.optimize.brentq(gap, grid[i - 1], grid[i], xtol=1e-12, rtol=1e-12))


def swashplate_actuators(actuators: Sequence[System] | System | None = None, *,
                         azimuths_deg: Sequence[float] = (0.0, 120.0, 240.0),
                         lever: float = 0.2,
                         controls: Sequence[str] = ("theta_0", "theta_1c", "theta_1s"),
                         name: str = "swashplate") -> System:
    """Actuators between swashplate commands and rotor controls, with the load path.

    Actuator ``j`` at azimuth ``phi_j`` on the swashplate moves by
    ``h_j = lever (theta_0 + theta_1c cos phi_j + theta_1s sin phi_j)``, i.e.
    ``h = lever G theta``; a hinge moment vector ``Q`` (N m, conjugate to the
    controls, positive when it resists the control) loads actuator ``j`` with
    ``F = (lever G)^-T Q`` (virtual work). One actuator and one control for a
    tail rotor (``azimuths_deg=[0]``, ``controls=["theta_0TR"]``).

    Parameters
    ----------
    actuators : System or sequence of System, optional
        Two-input blocks (command m, load force N -> position m, with
        ``position_rate`` and ``position_acc`` outputs when the rates are
        wanted), one per azimuth; default :func:`hydraulic_actuator` copies.
    azimuths_deg : sequence of float
        Actuator azimuths (deg), 1 or 3 of them, giving an invertible ``G``.
    lever : float
        Actuator travel per rad of blade pitch (m/rad), pitch-horn arm.
    controls : sequence of str
        Control names (rad).
    name : str

    Returns
    -------
    System
        Inputs ``<c>_cmd`` (rad) and ``<c>_load`` (N m) per control; outputs
        ``<c>`` (rad) and, when every actuator has them, ``<c>_rate``
        (rad/s) and ``<c>_acc`` (rad/s^2). Connect ``<c>`` to the rotor's
        control inputs and a hinge-moment block back into ``<c>_load`` to
        close the load loop (:func:`masst.interconnect`).

    Examples
    --------
    >>> sw = swashplate_actuators()
    >>> sw.inputs[:3], sw.outputs[:3]
    (('theta_0_cmd', 'theta_1c_cmd', 'theta_1s_cmd'), ('theta_0', 'theta_1c', 'theta_1s'))
    """
    phi = np.deg2rad(np.asarray(azimuths_deg, dtype=float).ravel())
    n = phi.size
    controls = [controls] if isinstance(controls, str) else list(controls)
    if n not in (1, 3) or len(controls) != n:
        raise ValidationError(f"swashplate_actuators: need 1 or 3 azimuths and as many "
                              f"controls, found {n} azimuths and {len(controls)} controls")
    if not np.isfinite(lever) or lever <= 0:
        raise ValidationError(f"swashplate_actuators: lever must be positive (m/rad), "
                              f"found {lever!r}")
    G = np.column_stack([np.ones(n), np.cos(phi), np.sin(phi)])[:, :n]
    if np.linalg.cond(G) > 1e8:
        raise ValidationError(f"swashplate_actuators: actuator azimuths {azimuths_deg} do not "
                              f"determine the three controls (mixing matrix singular)")
    if actuators is None:
        actuators = [hydraulic_actuator(name=f"act{j}") for j in range(n)]
    elif isinstance(actuators, System):
        actuators = [actuators.replace(name=f"act{j}") for j in range(n)]
    else:
        actuators = [a.replace(name=f"act{j}") for j, a in enumerate(actuators)]
    if len(actuators) != n:
        raise ValidationError(f"swashplate_actuators: {len(actuators)} actuators for {n} "
                              f"azimuths")
    for a in actuators:
        if a.n_inputs != 2 or a.outputs[0] != "position" and "position" not in a.outputs:
            raise ValidationError(f"swashplate_actuators: actuator {a.name!r} must have inputs "
                                  f"(command, load force) and an output 'position'")
    LG = lever * G
    LGinv = np.linalg.inv(LG)
    cmd = [f"{c}_cmd" for c in controls]
    kinds = [("position", "", "rad")]
    if all("position_rate" in a.outputs and "position_acc" in a.outputs for a in actuators):
        kinds += [("position_rate", "_rate", "rad/s"), ("position_acc", "_acc", "rad/s^2")]
    blocks = [System.gain(LG, inputs=[f"in_{c}" for c in controls],
                          outputs=[f"h{j}" for j in range(n)], input_units="rad",
                          output_units="m", name="mix"),
              System.gain(LGinv.T, inputs=[f"Q_{c}" for c in controls],
                          outputs=[f"F{j}" for j in range(n)], input_units="N*m",
                          output_units="N", name="loads")]
    for _, suffix, unit in kinds:
        lin = {"rad": "m", "rad/s": "m/s", "rad/s^2": "m/s^2"}[unit]
        blocks.append(System.gain(LGinv, inputs=[f"x{j}" for j in range(n)],
                                  outputs=[f"{c}{suffix}" for c in controls], input_units=lin,
                                  output_units=unit, name=f"unmix{suffix or '_pos'}"))
    blocks += actuators
    conns = []
    for j, a in enumerate(actuators):
        conns += [(f"mix.h{j}", f"{a.name}.{a.inputs[0]}"), (f"loads.F{j}", f"{a.name}.{a.inputs[1]}")]
        for sig, suffix, _ in kinds:
            conns.append((f"{a.name}.{sig}", f"unmix{suffix or '_pos'}.x{j}"))
    ins = [(cmd[i], f"mix.in_{c}") for i, c in enumerate(controls)]
    ins += [(f"{c}_load", f"loads.Q_{c}") for c in controls]
    outs = [(f"{c}{suffix}", f"unmix{suffix or '_pos'}.{c}{suffix}")
            for _, suffix, _ in kinds for c in controls]
    sys = interconnect(blocks, conns, ins, outs, name=name, unconnected="raise")
    meta = dict(sys.metadata)
    meta.update(model="swashplate with servo actuators", lever_m_per_rad=float(lever),
                azimuths_deg=[float(v) for v in np.rad2deg(phi)])
    return sys.replace(metadata=meta)
