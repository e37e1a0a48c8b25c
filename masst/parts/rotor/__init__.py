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

from .articulated import articulated_rotor, hub_axes_transform, hub_load_system, swashplate_matrix
from .blade import HUB_DOFS, Blade, blade_matrices, rotor_rotating_frame
from .floquet import floquet_exponents, monodromy
from .ground_resonance import (
    HAMMOND_1974,
    Coincidence,
    GroundResonanceData,
    GroundResonanceSweep,
    coincidence_speeds,
    ground_resonance_model,
    ground_resonance_rotating,
    stability_sweep,
)
from .heave_coning import (
    SEED001_HOVER,
    HeaveConingData,
    heave_coning,
    heave_coning_matrices,
    heave_coning_system,
    rpm_to_rad_s,
)
from .mbc import (
    MultibladeModel,
    PeriodicityReport,
    average_multiblade,
    blade_transform,
    mbc_inverse,
    mbc_labels,
    mbc_matrix,
    multiblade_names,
    outputs_to_multiblade,
    to_multiblade,
)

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
