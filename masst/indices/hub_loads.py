"""Six-component harmonic hub loads: complex phasors per rotor harmonic, and their responses.

Glossary
--------
components
    ``Fx Fy Fz`` (N) and ``Mx My Mz`` (N m) at the hub node, in the global frame
    (right-handed: x forward, y left, z up), moments about the hub node.
phasor
    ``F_jk`` (complex) of component ``j`` at harmonic ``k``:
    ``f_j(t) = Re(F_jk exp(i k Omega t))``, amplitude ``|F_jk|``, phase ``angle(F_jk)``.
blocked loads
    The loads the rotor exerts on a hub held fixed (what a comprehensive code
    computes with the hub clamped). The rotor's own impedance is part of the
    assembled model (the rotor component on the hub DOFs), so the blocked loads are
    applied as external forces at the hub node: the coupled hub load is then
    ``F_blocked - Z_rotor u_hub``, as in a Norton equivalent. Loads computed with
    the hub free to move (already containing the rotor's reaction) would count the
    rotor impedance twice.

The response to a load set is the superposition of the unit responses with the
phasors, ``a_ik = sum_j H_ij(k Omega) F_jk`` (:func:`masst.indices.apply_load_spectrum`),
before any weighting: the indices of a load set are those of its summed
accelerations, not a sum of per-component indices.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from ..errors import DimensionError, NonFiniteError, ValidationError, unknown_name
from .harmonics import apply_load_spectrum, as_harmonics

__all__ = ["HUB_LOAD_COMPONENTS", "HUB_LOAD_UNITS", "HubLoadSet", "force_at_offset",
           "load_set_response"]

#: Component names in order and their SI units.
HUB_LOAD_COMPONENTS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
HUB_LOAD_UNITS = ("N", "N", "N", "N*m", "N*m", "N*m")


def force_at_offset(force, offset) -> np.ndarray:
    """The six-component load at a reference point of a force applied at an offset.

    A force ``F`` applied at ``r`` from the reference point is the same force plus
    the moment ``M = r x F`` about the reference point (right-handed cross product).

    Parameters
    ----------
    force : array_like, shape (3,) or (3, nh), real or complex
        Force (N), phasors allowed.
    offset : array_like, shape (3,)
        Position of the point of application relative to the reference point (m).

    Returns
    -------
    ndarray, shape (6,) or (6, nh)
        ``[Fx, Fy, Fz, Mx, My, Mz]``.

    Examples
    --------
    An upward force 1 m forward of the hub pitches the nose up: the moment about
    ``+y`` (to the left) is ``-x Fz``:

    >>> force_at_offset([0.0, 0.0, 100.0], [1.0, 0.0, 0.0]).tolist()
    [0.0, 0.0, 100.0, 0.0, -100.0, 0.0]
    """
    F = np.asarray(force)
    r = np.asarray(offset, dtype=float)
    if F.shape[:1] != (3,) or F.ndim > 2 or r.shape != (3,):
        raise DimensionError(f"force_at_offset: force must be (3,) or (3, nh) and offset (3,), "
                             f"found {F.shape} and {r.shape}")
    M = np.cross(r, F, axisb=0, axisc=0) if F.ndim == 2 else np.cross(r, F)
    return np.concatenate([F, M], axis=0)


@dataclasses.dataclass(frozen=True, eq=False)
class HubLoadSet:
    """Blocked hub loads at the rotor harmonics, six complex components each.

    Attributes
    ----------
    harmonics : ndarray of int, shape (nh,)
        Harmonic numbers ``k`` (load at ``k Omega``).
    loads : ndarray of complex, shape (6, nh)
        Phasors of ``Fx Fy Fz`` (N) and ``Mx My Mz`` (N m) per harmonic.
    node : str
        Hub node the loads act on (moments about it).
    description : str
        Provenance of the loads.

    Examples
    --------
    >>> from masst.indices import HubLoadSet
    >>> s = HubLoadSet.from_mapping({5: {"Fz": 2000.0, "Fx": (500.0, 90.0)}})
    >>> s.loads[:, 0].round(9).tolist()[:3]
    [500j, 0j, (2000+0j)]
    >>> s.amplitude_phase("Fx", 5)
    (500.0, 90.0)
    """

    harmonics: np.ndarray
    loads: np.ndarray
    node: str = "hub"
    description: str = ""

    def __post_init__(self):
        h = as_harmonics(self.harmonics)
        F = np.array(self.loads, dtype=complex)
        if F.shape != (6, h.size):
            raise DimensionError(f"HubLoadSet: loads must be (6, {h.size}) (Fx..Mz per "
                                 f"harmonic), found {F.shape}")
        if not np.all(np.isfinite(F)):
            raise NonFiniteError("HubLoadSet: non-finite load phasors")
        order = np.argsort(h)
        h, F = h[order], F[:, order]
        h.flags.writeable = False
        F.flags.writeable = False
        object.__setattr__(self, "harmonics", h)
        object.__setattr__(self, "loads", F)

    @classmethod
    def from_mapping(cls, data: Mapping, node: str = "hub", description: str = "") -> HubLoadSet:
        """From ``{harmonic: {component: value}}``; a value is a real amplitude (N or
        N m), a complex phasor, or ``(amplitude, phase_deg)``; absent components are 0."""
        harmonics = sorted(int(k) for k in data)
        F = np.zeros((6, len(harmonics)), dtype=complex)
        for j, k in enumerate(harmonics):
            comp = data[k] if k in data else data[str(k)]
            for name, value in comp.items():
                if name not in HUB_LOAD_COMPONENTS:
                    raise unknown_name("hub load component", name, HUB_LOAD_COMPONENTS,
                                       where=f"harmonic {k}")
                if isinstance(value, (tuple, list)):
                    if len(value) != 2:
                        raise ValidationError(f"hub load {name} at harmonic {k}: expected "
                                              f"(amplitude, phase_deg), found {value!r}")
                    amp, ph = float(value[0]), float(value[1])
                    value = amp * np.exp(1j * np.deg2rad(ph))
                F[HUB_LOAD_COMPONENTS.index(name), j] = complex(value)
        return cls(np.array(harmonics), F, node=node, description=description)

    def component(self, name: str) -> np.ndarray:
        """Phasors of one component (``"Fx"`` ... ``"Mz"``) at :attr:`harmonics`, shape (nh,).

        Raises
        ------
        NameLookupError
            An unknown component (the closest names suggested).
        """
        if name not in HUB_LOAD_COMPONENTS:
            raise unknown_name("hub load component", name, HUB_LOAD_COMPONENTS)
        return self.loads[HUB_LOAD_COMPONENTS.index(name)]

    def amplitude_phase(self, component: str, harmonic: int) -> tuple[float, float]:
        """Amplitude (N or N m) and phase (deg) of one component at one harmonic."""
        if component not in HUB_LOAD_COMPONENTS:
            raise unknown_name("hub load component", component, HUB_LOAD_COMPONENTS)
        hits = np.flatnonzero(self.harmonics == int(harmonic))
        if hits.size == 0:
            raise ValidationError(f"HubLoadSet: no harmonic {harmonic} (has "
                                  f"{self.harmonics.tolist()})")
        v = self.loads[HUB_LOAD_COMPONENTS.index(component), hits[0]]
        return float(abs(v)), float(np.degrees(np.angle(v)))

    def at_offset(self, offset) -> HubLoadSet:
        """The same loads moved to a point ``-offset`` away: forces unchanged, moments
        ``M + r x F`` with ``r = offset`` (position of this set's node relative to the
        new reference point, m)."""
        F = self.loads[:3]
        M = self.loads[3:] + force_at_offset(F, offset)[3:]
        return HubLoadSet(self.harmonics, np.vstack([F, M]), node=self.node,
                          description=self.description)



def load_set_response(response, loads: HubLoadSet) -> np.ndarray:
    """Responses to a load set: ``sum_j H_ij(k Omega) F_jk`` per output and harmonic.

    Parameters
    ----------
    response : array_like of complex, shape (n_outputs, 6, nh)
        Responses per unit component (input order ``Fx .. Mz``) at the load set's
        harmonic frequencies.
    loads : HubLoadSet

    Returns
    -------
    ndarray of complex, shape (n_outputs, nh)

    Examples
    --------
    >>> import numpy as np
    >>> H = np.zeros((1, 6, 1), complex); H[0, 2, 0] = 1e-3; H[0, 4, 0] = 2e-3j
    >>> s = HubLoadSet.from_mapping({5: {"Fz": 1000.0, "My": 100.0}})
    >>> load_set_response(H, s).round(12).tolist()
    [[(1+0.2j)]]
    """
    if not isinstance(loads, HubLoadSet):
        raise ValidationError(f"load_set_response: loads must be a HubLoadSet, found "
                              f"{type(loads).__name__}")
    return apply_load_spectrum(response, loads.loads)
