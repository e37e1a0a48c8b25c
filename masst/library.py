"""The shipped library: one-way biodynamic pilot blocks by stable name, and the
reference airframe.

``get(name)`` returns a :class:`~masst.System` (SISO, SI units, provenance in its
metadata); ``names()`` lists every name. The names and what they hold are listed
in :mod:`masst.parts.biodynamics.catalog` and ``docs/pilot.md``:
``bdft/mayo/mesomorphic``, ``bdft/mayo/ectomorphic`` (and ``/relative``,
``/rotation``), ``bdft/seed000/pilot1-10pct`` ... ``bdft/seed000/pilot2-90pct``,
``bdft/seed001/NP-01/run1`` ... ``bdft/seed001/PP-02/run3``, ``eye/compliant``,
``eye/rigid``.

Examples
--------
>>> import masst.library
>>> h = masst.library.get("bdft/mayo/mesomorphic")
>>> h.inputs, h.outputs, h.metadata["library_name"]
(('a_seat',), ('a_hand',), 'bdft/mayo/mesomorphic')
>>> len(masst.library.names())
20

:func:`reference_airframe` reads the shipped reference airframe's modal table (the
component models read no files; this is the reading side, above them).
"""

from __future__ import annotations

from .core.structure import Structure
from .core.system import System
from .parts.biodynamics.catalog import block, block_names

__all__ = ["get", "names", "reference_airframe"]


def get(name: str) -> System:
    """The library block called ``name`` (built fresh on each call).

    Raises
    ------
    NameLookupError
        Unknown name; the message suggests the closest ones.
    """
    return block(name)


def names(prefix: str = "") -> list[str]:
    """Sorted names of the library blocks, optionally only those starting with ``prefix``.

    >>> names("bdft/seed000/")[:2]
    ['bdft/seed000/pilot1-10pct', 'bdft/seed000/pilot1-50pct']
    """
    return [n for n in block_names() if n.startswith(prefix)]


def reference_airframe(n_modes: int | None = None, damping: float = 0.015, *,
                       freq_range_hz=None, name: str = "airframe") -> Structure:
    """The embedded reference airframe: free-free modes of a medium helicopter.

    6 rigid-body modes and the elastic modes up to about 35 Hz of the beam
    (stick) model built by ``components/airframe/build_reference_airframe.py``,
    read from ``components/airframe/reference_airframe.npz`` (the table the type
    ``airframe/reference`` of an assembly file builds from).

    Parameters
    ----------
    n_modes : int, optional
        Keep the first ``n_modes`` (rigid ones included); default all.
    damping : float
        Modal damping ratio of the elastic modes (default 1.5%).
    freq_range_hz : (float, float), optional
        Keep only modes in this band.
    name : str
        Component name.

    Returns
    -------
    Structure
        DOFs ``node.x ... node.rz`` of every node; named nodes in
        :data:`masst.parts.modal.REFERENCE_AIRFRAME_NODES` (``hub``, ``seat``,
        ``pedal``, ``collective``, ``cyclic``, ``tail_rotor``, ...).

    Examples
    --------
    >>> af = reference_airframe(n_modes=8)
    >>> af.n_coords, "hub.z" in af.dofs, "seat.z" in af.dofs
    (8, True, True)
    """
    from .io.modal_tables import load_modal_table
    from .parts.modal import REFERENCE_AIRFRAME_FILE

    md = load_modal_table(REFERENCE_AIRFRAME_FILE)
    return md.to_structure(name=name, damping=damping, n_modes=n_modes,
                           freq_range_hz=freq_range_hz)
