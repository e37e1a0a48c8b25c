"""Vibration indices: ISO frequency weightings, the GVI and its sub-indices.

Data flow: complex acceleration responses (per unit input, or under a given load
spectrum) -> weighted sub-indices (CVI, HVI, VVI, FVI) -> GVI with contribution weights,
robust envelope, N_b/rev tables, harmonic load spectra. Time histories (measured or
simulated) -> weighted signals -> ISO 2631-1 / ISO 5349-1 measures (weighted RMS, running
RMS, MTVV, VDV, MSDV, total values, daily exposures) and the GVI from time histories.
Arrays are the primary API; :func:`gvi_from_response` reads any frequency-response object by signal name.
See ``docs/indices.md``.
"""

from .caution_zone import CAUTION_ZONE_8H, CAUTION_ZONE_VDV, caution_zone, caution_zone_figure
from .contributions import GVIWeights, WeightBounds
from .envelope import Envelope, bounded_envelope, simplex_envelope
from .files import (
    load_gvi,
    load_harmonics,
    load_hub_loads,
    load_nbrev,
    save_gvi,
    save_harmonics,
    save_hub_loads,
    save_nbrev,
    save_operating_band,
)
from .gvi import GVIResult, IndexPeaks, gvi, gvi_from_subindices
from .gvi_time import gvi_from_time
from .harmonics import HarmonicGVIResult, apply_load_spectrum, harmonic_gvi
from .hub_loads import HUB_LOAD_COMPONENTS, HUB_LOAD_UNITS, HubLoadSet, force_at_offset, load_set_response
from .measures import (
    SITES,
    DailyExposure,
    crest_factor,
    daily_exposure,
    msdv,
    mtvv,
    running_rms,
    vdv,
    vibration_total_value,
    weighted_rms,
)
from .nbrev import NbRevSummary, nbrev, nbrev_frequency, with_nbrev
from .response import GVISignals, gvi_from_response, harmonic_gvi_from_response
from .subindices import DIRECTION_FACTORS, SUBINDEX_NAMES, IndexWeightings, cvi, fvi, hvi, vvi
from .time_weighting import RATE_FACTOR, upper_band_limit, weighted_signal
from .weightings import (
    ISO_WEIGHTINGS,
    WEYE,
    TabulatedWeighting,
    WeightingParameters,
    weighting,
    weighting_names,
    weighting_parameters,
    weighting_system,
)

__all__ = [
    "weighting", "weighting_system", "weighting_parameters", "weighting_names",
    "WeightingParameters", "TabulatedWeighting", "ISO_WEIGHTINGS", "WEYE",
    "cvi", "hvi", "vvi", "fvi", "IndexWeightings", "SUBINDEX_NAMES", "DIRECTION_FACTORS",
    "save_gvi", "load_gvi", "save_nbrev", "load_nbrev", "save_harmonics", "load_harmonics",
    "save_hub_loads", "load_hub_loads", "save_operating_band",
    "gvi", "gvi_from_subindices", "GVIResult", "IndexPeaks", "GVIWeights", "WeightBounds",
    "Envelope", "simplex_envelope", "bounded_envelope",
    "nbrev", "nbrev_frequency", "with_nbrev", "NbRevSummary",
    "harmonic_gvi", "apply_load_spectrum", "HarmonicGVIResult",
    "HubLoadSet", "HUB_LOAD_COMPONENTS", "HUB_LOAD_UNITS", "force_at_offset", "load_set_response",
    "GVISignals", "gvi_from_response", "harmonic_gvi_from_response",
    "weighted_signal", "weighted_rms", "running_rms", "mtvv", "vdv", "crest_factor", "msdv",
    "vibration_total_value", "daily_exposure", "DailyExposure", "SITES", "RATE_FACTOR",
    "upper_band_limit", "caution_zone", "caution_zone_figure", "CAUTION_ZONE_8H",
    "CAUTION_ZONE_VDV", "gvi_from_time",
]
