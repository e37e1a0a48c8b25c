"""MASST-py: linear aeroservoelastic models of helicopters with their pilots.

The package mirrors the data flow: components (``masst.parts``, ``masst.library``)
are coupled (``masst.couple``, ``masst.interconnect``) into one named-signal
state-space :class:`System`, which is swept in frequency (``masst.sweep``) and
turned into vibration indices (``masst.indices``) and pilot-vehicle stability
figures (``masst.stability``); model families over trim live in ``masst.trim``
and pilot identification in ``masst.identify``. File formats, reports and the
command line sit at the edges (``masst.io``, ``masst.report``, ``masst.cli``).
Nothing is imported before it is used.
"""

from ._version import __version__

# Every name loads on first use: ``masst --help`` and ``masst validate`` import only
# what they run (numba, scipy.signal and the index tables cost seconds together).
_NAMES = {
    "couple": "core.couple", "interconnect": "core.interconnect", "Assembly": "assembly.model",
    "System": "core", "Structure": "core",
    "assemblies_dir": "data_paths", "components_dir": "data_paths",
    "GVIResult": "indices", "GVIWeights": "indices", "gvi": "indices",
    "gvi_from_response": "indices", "weighting": "indices", "weighting_system": "indices",
    "load_assembly": "loader.assembly_file", "load": "io.store:load_model",
    "save": "io.store:save_model",
    "save_mat": "io.store", "PilotKit": "parts.biodynamics", "mount_pilot": "parts.biodynamics",
    "reference_airframe": "library", "cbcheck": "parts.cbcheck",
    "CraigBamptonModel": "parts.craig_bampton", "craig_bampton": "parts.craig_bampton",
    "ModalData": "parts.modal", "modal_structure": "parts.modal",
    "FrequencyResponse": "sweep", "frequency_response": "sweep",
    "frequency_response_batch": "sweep", "TimeResponse": "timedomain",
    "simulate": "timedomain", "ModelFamily": "trim", "TrimParameter": "trim",
}
_MODULES = {"analyses", "errors", "identify", "indices", "library", "stability", "sweep",
            "timedomain", "trim"}


def __getattr__(name):
    import importlib

    if name in _NAMES:
        module, _, attr = _NAMES[name].partition(":")
        value = getattr(importlib.import_module(f".{module}", __name__), attr or name)
    elif name in _MODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'masst' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_NAMES) | _MODULES)


__all__ = [
    "System", "Structure", "Assembly", "couple", "interconnect",
    "save", "load", "save_mat", "load_assembly", "assemblies_dir", "components_dir",
    "frequency_response", "frequency_response_batch", "FrequencyResponse",
    "simulate", "TimeResponse", "timedomain",
    "weighting", "weighting_system", "gvi", "gvi_from_response", "GVIResult", "GVIWeights",
    "craig_bampton", "CraigBamptonModel", "cbcheck", "ModalData", "modal_structure",
    "reference_airframe", "PilotKit", "mount_pilot", "ModelFamily", "TrimParameter",
    "errors", "identify", "indices", "library", "stability", "sweep", "trim",
    "__version__",
]
