"""Pilot-vehicle (RPC) stability: loops, margins, gain studies, robust limits.

Conventions (domain spec 8.1): the loop transfer function of a pilot-vehicle
system is ``L = -H_ztheta G H_BDFT`` and is closed by negative unity feedback,
so every function here takes a loop whose critical point is -1.
"""

from .files import load_population, save_population
from .gain_study import (
    CriticalGains,
    GainBoundary,
    GainStudy,
    RootLocus,
    critical_gains,
    gain_study,
    pole_groups,
    root_locus,
)
from .loops import PilotVehicleLoop, collective_percent_to_rad, pilot_vehicle_loop, scaled_loop
from .margins import Crossing, Margins, closed_loop_poles, damping_ratio, margins
from .population import PilotCritical, PopulationRow, PopulationStudy, population_study
from .robust import (
    Eigenloci,
    Exceedance,
    NyquistResult,
    PhaseMatch,
    StabilityLimit,
    eigenloci,
    generalized_nyquist,
    pilot_exceedance,
    stability_limits,
)

__all__ = [
    "save_population", "load_population",
    "PilotVehicleLoop", "pilot_vehicle_loop", "collective_percent_to_rad", "scaled_loop",
    "Crossing", "Margins", "margins", "closed_loop_poles", "damping_ratio",
    "GainBoundary", "CriticalGains", "critical_gains", "GainStudy", "gain_study",
    "RootLocus", "root_locus", "pole_groups",
    "Eigenloci", "eigenloci", "NyquistResult", "generalized_nyquist", "StabilityLimit",
    "stability_limits", "PhaseMatch", "Exceedance", "pilot_exceedance",
    "PopulationRow", "PilotCritical", "PopulationStudy", "population_study",
]
