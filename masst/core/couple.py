"""Mechanical coupling of structures at shared interface DOFs (primal assembly).

Glossary
--------
q_all
    All coordinates of all components stacked, ``[q^(1); q^(2); ...]``.
G
    Constraint matrix, one row per connection ``a.dof <-> b.dof``:
    ``Phi_a[dof] q_a - Phi_b[dof] q_b = 0``.
T
    Basis of the retained coordinates, ``q_all = T r``, ``G T = 0``.

Each constraint eliminates one coordinate. The one eliminated is preferably a
coordinate of the second-named component that is itself the connected DOF
(a lumped mass, a Craig-Bampton boundary DOF): then ``T`` is a Boolean
localization matrix and the assembly reproduces the hand-assembled matrices
exactly, ``M = T^T blockdiag(M_s) T``. For a modal body, the boundary DOFs of
the attached component are replaced by ``Phi_att q``.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Sequence

import numpy as np

from ..errors import ConnectionSpecError, DuplicateNameError, ValidationError, unknown_name
from ._blocks import block_diag
from .structure import Structure, split_dof

__all__ = ["couple"]


def _parse_dof(spec, by_name) -> tuple[str, str]:
    if not isinstance(spec, str) or "." not in spec:
        raise ConnectionSpecError(f"couple: connection end {spec!r} must be 'component.node.dof'")
    comp, _, dof = spec.partition(".")
    if comp not in by_name:
        raise unknown_name("component", comp, by_name, where=f"connection end {spec!r}")
    split_dof(dof, f"connection end {spec!r}")
    if dof not in by_name[comp].dofs:
        raise unknown_name("DOF", dof, by_name[comp].dofs, where=f"component {comp!r}")
    return comp, dof


def couple(structures: Sequence[Structure], connections: Sequence[Sequence[str]], *,
           name: str = "coupled", tol: float = 1e-10) -> Structure:
    """Couple structures at interface DOFs into one :class:`Structure`.

    Parameters
    ----------
    structures : sequence of Structure
        Components with unique names.
    connections : sequence of (str, str)
        Pairs ``("airframe.seat_node.z", "seat.floor.z")`` whose motions are
        made equal. The coordinate eliminated is taken from the second end when
        it can be (see the module notes).
    name : str
        Name of the coupled structure.
    tol : float
        Relative tolerance under which a reduced constraint row counts as zero
        (a redundant connection).

    Returns
    -------
    Structure
        Coordinates ``component.coord`` retained, in component order; DOFs
        ``component.node.dof`` of every component (a DOF shared by a connection
        appears once per component, with identical rows of ``Phi``); extra
        inputs ``component.input``; ``symmetric`` only when every component is;
        ``allow_singular_mass`` when any component has it (a massless boundary
        DOF left unconnected keeps ``M`` singular, and ``to_system`` says so).
        ``metadata["T"]`` is not stored; :func:`coupling_basis` returns it.

    Raises
    ------
    DuplicateNameError
        Two components with the same name.
    NameLookupError
        Unknown component or DOF in a connection.
    ConnectionSpecError
        A connection given twice, a DOF connected to itself, or a redundant set
        of connections (a DOF connected twice through a loop).

    Examples
    --------
    Two one-mass oscillators joined at their masses give one mass:

    >>> from masst import Structure, couple
    >>> a = Structure([[1.0]], [[0.0]], [[10.0]], dofs=["n.z"], name="a")
    >>> b = Structure([[2.0]], [[0.0]], [[20.0]], dofs=["n.z"], name="b")
    >>> s = couple([a, b], [("a.n.z", "b.n.z")])
    >>> s.M, s.K
    (array([[3.]]), array([[30.]]))
    """
    T, kept, parts = _basis(structures, connections, tol)
    M = _project(T, block_diag([s.M for s in parts]))
    C = _project(T, block_diag([s.C for s in parts]))
    K = _project(T, block_diag([s.K for s in parts]))
    Phi_all = block_diag([s.Phi for s in parts])
    Bf_all = block_diag([s.Bf for s in parts]) if any(s.Bf.shape[1] for s in parts) \
        else np.zeros((T.shape[0], 0))
    coords_all = [f"{s.name}.{c}" for s in parts for c in s.coords]
    dofs = [f"{s.name}.{d}" for s in parts for d in s.dofs]
    inputs = [f"{s.name}.{i}" for s in parts for i in s.inputs]
    units = [u for s in parts for u in s.input_units]
    nodes = {f"{s.name}.{n}": xyz for s in parts for n, xyz in s.nodes.items()}
    symmetric = all(s.symmetric for s in parts)
    if symmetric:
        # remove round-off asymmetry of T^T X T
        M, C, K = (0.5 * (X + X.T) for X in (M, C, K))
    singular_ok = any(s.allow_singular_mass for s in parts)
    meta = {"source": "masst.couple", "components": [s.name for s in parts],
            "connections": [list(c) for c in connections]}
    return Structure(M, C, K, dofs=dofs, Phi=Phi_all @ T, coords=[coords_all[k] for k in kept],
                     Bf=T.T @ Bf_all, inputs=inputs, input_units=units, nodes=nodes,
                     symmetric=symmetric, allow_singular_mass=singular_ok, name=name,
                     metadata=meta)


def _project(T: np.ndarray, X: np.ndarray) -> np.ndarray:
    return T.T @ X @ T


_BASES: OrderedDict = OrderedDict()   # signature -> (T read-only, kept)
_BASES_LOCK = threading.Lock()


def _basis(structures, connections, tol: float):
    """:func:`coupling_basis`, reused while the structures' DOFs, observation matrices and
    the connections are those of an earlier call (the topology of an assembly does not
    change between its parameter sets; ``T`` depends on nothing else)."""
    parts = list(structures)
    if not all(isinstance(s, Structure) for s in parts):
        return coupling_basis(parts, connections, tol=tol)
    try:
        links = tuple((a, b) for a, b in connections)
    except (TypeError, ValueError):
        return coupling_basis(parts, connections, tol=tol)
    key = (tuple((s.name, s.dofs, s.Phi.shape, s.Phi.tobytes()) for s in parts), links, tol)
    with _BASES_LOCK:
        hit = _BASES.get(key)
        if hit is not None:
            _BASES.move_to_end(key)
            return hit[0], hit[1], parts
    T, kept, parts = coupling_basis(parts, connections, tol=tol)
    T.setflags(write=False)
    with _BASES_LOCK:
        _BASES[key] = (T, kept)
        while len(_BASES) > 16:
            _BASES.popitem(last=False)
    return T, kept, parts


def coupling_basis(structures: Sequence[Structure], connections: Sequence[Sequence[str]],
                   *, tol: float = 1e-10) -> tuple[np.ndarray, list[int], list[Structure]]:
    """Retained-coordinate basis ``T`` (q_all = T r) for the given connections.

    Returns ``T`` (n_all, n_kept), the indices in ``q_all`` of the retained
    coordinates and the structures (validated).
    """
    parts = list(structures)
    for s in parts:
        if not isinstance(s, Structure):
            raise ValidationError(f"couple: components must be Structure, found {type(s).__name__}")
    names = [s.name for s in parts]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise DuplicateNameError(f"couple: duplicate component names {dup}")
    by_name = {s.name: s for s in parts}
    offset, n_all = {}, 0
    for s in parts:
        offset[s.name] = n_all
        n_all += s.n_coords

    rows, owners, seen = [], [], set()
    for conn in connections:
        if isinstance(conn, str) or len(conn) != 2:
            raise ConnectionSpecError(f"couple: a connection must be a pair of DOFs, found {conn!r}")
        a, b = (_parse_dof(end, by_name) for end in conn)
        key = frozenset([a, b])
        if a == b:
            raise ConnectionSpecError(f"couple: DOF {conn[0]!r} connected to itself")
        if key in seen:
            raise ConnectionSpecError(f"couple: DOFs {conn[0]!r} and {conn[1]!r} connected twice")
        seen.add(key)
        g = np.zeros(n_all)
        for (comp, dof), sgn in ((a, 1.0), (b, -1.0)):
            s = by_name[comp]
            o = offset[comp]
            g[o:o + s.n_coords] += sgn * s.Phi[s.dofs.index(dof)]
        rows.append(g)
        owners.append((a[0], b[0], f"{conn[0]} <-> {conn[1]}"))

    # Gauss-Jordan elimination, one pivot per constraint row
    G = np.array(rows) if rows else np.zeros((0, n_all))
    pivots: list[int] = []
    R = G.copy()
    for k in range(R.shape[0]):
        row = R[k]
        for j, p in enumerate(pivots):
            if row[p] != 0.0:
                row -= row[p] * R[j]
        scale = max(np.abs(G[k]).max(), np.finfo(float).tiny)
        free = np.abs(row) > tol * scale
        free[pivots] = False
        if not free.any():
            raise ConnectionSpecError(
                f"couple: connection {owners[k][2]} is redundant: its constraint already "
                f"follows from the connections before it (a DOF connected twice)")
        p = _choose_pivot(row, free, owners[k], offset, by_name)
        row /= row[p]
        for j in range(k):
            if R[j, p] != 0.0:
                R[j] -= R[j, p] * row
        pivots.append(p)
        R[k] = row
    kept = [i for i in range(n_all) if i not in set(pivots)]
    T = np.zeros((n_all, len(kept)))
    T[kept, np.arange(len(kept))] = 1.0
    # q_p = -sum_{kept} R[k, kept] q_kept
    for k, p in enumerate(pivots):
        T[p, :] = -R[k, kept]
    T[np.abs(T) < 1e-15] = 0.0
    return T, kept, parts


def _choose_pivot(row, free, owner, offset, by_name) -> int:
    """Prefer a coordinate of the second component, then of the first, then any."""
    a, b, _ = owner
    big = np.abs(row[free]).max()
    for comp in (b, a):
        o = offset[comp]
        n = by_name[comp].n_coords
        # only well-sized pivots, so that the elimination stays well conditioned
        cand = np.flatnonzero(free[o:o + n] & (np.abs(row[o:o + n]) >= 1e-3 * big))
        if cand.size:
            mags = np.abs(row[o:o + n][cand])
            # a lumped DOF has a single +-1 entry: take the largest magnitude
            return int(o + cand[int(np.argmax(mags))])
    return int(np.flatnonzero(free)[np.argmax(np.abs(row[free]))])
