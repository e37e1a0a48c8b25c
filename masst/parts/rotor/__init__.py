"""Rotor models: multiblade coordinates, analytic rotors, ground resonance, Floquet analysis.

- :mod:`~masst.parts.rotor.mbc`: N-blade multiblade transformation of
  second-order systems and azimuth averaging with a periodicity report.
- :mod:`~masst.parts.rotor.blade`: rigid hinged blades on a moving hub
  (rotating frame).
- :mod:`~masst.parts.rotor.heave_coning`: heave and coning in hover.
- :mod:`~masst.parts.rotor.articulated`: flap/lag rotor in multiblade
  coordinates on a 6-DOF hub node; rotor as a hub-load block.
- :mod:`~masst.parts.rotor.ground_resonance`: Hammond (1974) lag rotor on a hub.
- :mod:`~masst.parts.rotor.floquet`: monodromy and Floquet exponents.

Rotor matrices from comprehensive codes are read and written by
:mod:`masst.io.rotor_matrices` (a file format, with the other formats).
"""

# heave_coning is imported now: the function and its module share the name, and a
# submodule import would otherwise leave the module where the function is expected.
from .heave_coning import (
    SEED001_HOVER,
    HeaveConingData,
    heave_coning,
    heave_coning_matrices,
    heave_coning_system,
    rpm_to_rad_s,
)

# The other names load on first use: a model build needs the articulated rotor, not the
# ground-resonance and Floquet modules (about 7 ms of imports).
_NAMES = {
    "articulated_rotor": "articulated", "hub_axes_transform": "articulated",
    "hub_load_system": "articulated", "swashplate_matrix": "articulated",
    "HUB_DOFS": "blade", "Blade": "blade", "blade_matrices": "blade",
    "rotor_rotating_frame": "blade",
    "floquet_exponents": "floquet", "monodromy": "floquet",
    "HAMMOND_1974": "ground_resonance", "Coincidence": "ground_resonance",
    "GroundResonanceData": "ground_resonance", "GroundResonanceSweep": "ground_resonance",
    "coincidence_speeds": "ground_resonance", "ground_resonance_model": "ground_resonance",
    "ground_resonance_rotating": "ground_resonance", "stability_sweep": "ground_resonance",
    "MultibladeModel": "mbc", "PeriodicityReport": "mbc", "average_multiblade": "mbc",
    "blade_transform": "mbc", "mbc_inverse": "mbc", "mbc_labels": "mbc",
    "mbc_matrix": "mbc", "multiblade_names": "mbc", "outputs_to_multiblade": "mbc",
    "to_multiblade": "mbc",
}


def __getattr__(name):
    import importlib

    if name not in _NAMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_NAMES[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_NAMES))


__all__ = [
    "mbc_labels", "multiblade_names", "mbc_matrix", "mbc_inverse", "blade_transform",
    "to_multiblade", "outputs_to_multiblade", "average_multiblade", "MultibladeModel",
    "PeriodicityReport",
    "Blade", "HUB_DOFS", "blade_matrices", "rotor_rotating_frame",
    "heave_coning", "heave_coning_matrices", "heave_coning_system", "rpm_to_rad_s",
    "SEED001_HOVER", "HeaveConingData",
    "articulated_rotor", "hub_load_system", "swashplate_matrix", "hub_axes_transform",
    "GroundResonanceData", "HAMMOND_1974", "ground_resonance_model", "ground_resonance_rotating",
    "stability_sweep", "GroundResonanceSweep", "coincidence_speeds", "Coincidence",
    "monodromy", "floquet_exponents",
]
