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
- tables of results: ``save_table_csv``, ``save_records_csv``, ``save_table_h5`` /
  ``load_table_h5`` in :mod:`.tables` (the index results' ``to_csv``/``to_hdf5`` go
  through them).

Kinds whose classes are built on this package keep their pair beside the class:
``masst.timedomain.save_simulation``/``load_simulation``,
``masst.trim.save_family``/``load_family``, ``masst.identify.save_block``/``load_block``.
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
    "save_table_csv": "tables", "save_records_csv": "tables", "save_table_h5": "tables",
    "load_table_h5": "tables", "atomic_path": "atomic",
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
