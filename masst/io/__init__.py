"""File formats: the persistence layer of MASST-py and the importers of other programs' files.

One verb pair per kind of object MASST-py stores, always ``save_<kind>(obj, path)``
and ``load_<kind>(path)``: every write is atomic (:mod:`.atomic`, HDF5 sealed by
:mod:`.h5safe`) and never replaces a file MASST-py did not write unless ``force=True``
(:func:`.outputs.check_output_file`); every read names the file in its errors.

- models (``System``, ``Structure``): ``save_model`` / ``load_model`` in :mod:`.store`,
  with the MATLAB export ``save_mat``;
- frequency responses: ``save_frequency_response`` / ``load_frequency_response`` in
  :mod:`.frequency_response`;
- measured runs (``TimeSeries``): ``save_timeseries`` / ``load_timeseries`` in
  :mod:`.timeseries`;
- modal tables (``ModalData``): ``save_modal_table`` / ``load_modal_table`` in
  :mod:`.modal_tables`;
- the CSV table writers every table goes through, ``save_table_csv`` and
  ``save_records_csv`` in :mod:`.tables` (first line ``# MASST-py <version> <kind>``),
  and the typed-record layout of results in HDF5 (:mod:`.records`).

Kinds whose classes are built on this package keep their pair beside the class:
``masst.timedomain.save_simulation``/``load_simulation``,
``masst.trim.save_family``/``load_family``, ``masst.identify.save_block``/``load_block``,
the index results (``masst.indices.save_gvi``/``load_gvi``, ``save_nbrev``, ``save_harmonics``,
``save_hub_loads``, ``save_operating_band``) and population studies
(``masst.stability.save_population``/``load_population``).
Other programs' formats are read and written by ``read_<format>_<kind>`` /
``write_<format>_<kind>`` (:mod:`.nastran`, :mod:`.uff`), and a comprehensive code's
rotor matrices by ``read_rotor_matrices`` / ``write_rotor_matrices``
(:mod:`.rotor_matrices`). Names load on first use, so importing one module of this
package does not import the others.
"""

_NAMES = {
    "save_model": "store", "load_model": "store", "save_mat": "store",
    "save_frequency_response": "frequency_response",
    "load_frequency_response": "frequency_response",
    "save_timeseries": "timeseries", "load_timeseries": "timeseries",
    "save_modal_table": "modal_tables", "load_modal_table": "modal_tables",
    "save_table_csv": "tables", "save_records_csv": "tables", "atomic_path": "atomic",
    "read_rotor_matrices": "rotor_matrices", "write_rotor_matrices": "rotor_matrices",
}

__all__ = sorted(_NAMES)


def __getattr__(name):
    import importlib

    if name not in _NAMES:
        raise AttributeError(f"module 'masst.io' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_NAMES[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_NAMES))
