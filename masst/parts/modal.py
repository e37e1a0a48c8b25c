"""Free-free airframe normal modes as a structural component.

Glossary
--------
freq_hz, omega
    Natural frequencies (Hz) and ``omega = 2 pi freq_hz`` (rad/s); rigid-body
    modes have 0 (frequencies under ``rigid_cutoff_hz`` count as rigid).
shapes
    Mode shapes ``phi`` (n_dof, n_modes) at labelled DOFs ``node.component``
    (6 per node for a full airframe table): m (or rad) per unit modal
    coordinate.
mu
    Generalized masses ``phi^T M phi`` (kg, or kg m^2 for rotational modes);
    1 for mass-normalized shapes.
zeta
    Modal damping ratios; default 1.5% on the elastic modes, 0 on rigid modes.

Generalized equations ``mu_i (q_i'' + 2 zeta_i omega_i q_i' + omega_i^2 q_i) =
phi_i^T F``. Optional rigid-body aerodynamic derivatives add stiffness and
damping on the rigid-body coordinates (:class:`RigidBodyAero`).
"""

from __future__ import annotations

import types
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..core.structure import Structure, split_dof
from ..data_paths import REFERENCE_AIRFRAME_TABLE, components_dir
from ..errors import DimensionError, ValidationError, unknown_name
from .cbcheck import rigid_body_modes

__all__ = ["ModalData", "RigidBodyAero", "modal_structure",
           "REFERENCE_AIRFRAME_FILE", "REFERENCE_AIRFRAME_NODES"]

#: Shipped reference airframe modal table (built by
#: ``components/airframe/build_reference_airframe.py``).
REFERENCE_AIRFRAME_FILE = components_dir() / REFERENCE_AIRFRAME_TABLE

#: Named nodes of the reference airframe, with what attaches there.
REFERENCE_AIRFRAME_NODES = {
    "hub": "main-rotor hub on top of the mast (rotor vertical force input)",
    "mast_base": "mast foot on the main transmission deck",
    "seat": "pilot seat attachment on the cockpit floor",
    "pedal": "pedal attachment on the cockpit floor",
    "collective": "collective lever base (left of the seat)",
    "cyclic": "cyclic stick base (ahead of the seat)",
    "tail_rotor": "tail-rotor hub at the top of the fin",
    "nose": "fuselage nose",
    "cg": "fuselage reference point near the centre of gravity",
}


def _ro(a, dtype=float) -> np.ndarray:
    arr = np.array(a, dtype=dtype, copy=True)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class RigidBodyAero:
    """Rigid-body aerodynamic derivatives as added stiffness and damping.

    The aerodynamic load on the body (forces N, moments N m, at ``ref_point``,
    global axes) is ``F = -(damping @ v + stiffness @ x)`` with ``x`` the
    rigid-body displacement ``[x, y, z, rx, ry, rz]`` and ``v`` its rate at
    ``ref_point``. Flight-mechanics derivatives enter with a sign change and
    dimensional scaling: e.g. ``damping[2, 2] = -m Z_w`` (N s/m) for a heave
    damping derivative ``Z_w`` (1/s) of a body of mass ``m``.

    Attributes
    ----------
    damping : ndarray, shape (6, 6)
        N s/m, N s, N m s/rad blocks.
    stiffness : ndarray, shape (6, 6)
        N/m, N, N m/rad blocks.
    ref_point : ndarray, shape (3,)
        Point (m) where the derivatives are given.
    """

    damping: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)))
    stiffness: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)))
    ref_point: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        for key, shape in (("damping", (6, 6)), ("stiffness", (6, 6)), ("ref_point", (3,))):
            arr = _ro(getattr(self, key))
            if arr.shape != shape or not np.all(np.isfinite(arr)):
                raise ValidationError(f"RigidBodyAero: {key} must be finite with shape {shape}, "
                                      f"found shape {arr.shape}")
            object.__setattr__(self, key, arr)


@dataclass(frozen=True)
class ModalData:
    """Normal modes at labelled DOFs, as read from a FE result or a table.

    Attributes
    ----------
    freq_hz : ndarray, shape (n_modes,)
        Natural frequencies (Hz), ascending, rigid-body modes 0 (or ~0).
    shapes : ndarray, shape (n_dof, n_modes)
        Mode shapes at ``dofs`` (m or rad per unit modal coordinate).
    dofs : tuple of str
        ``node.component`` labels of the rows of ``shapes``.
    generalized_mass : ndarray, shape (n_modes,)
        ``phi^T M phi`` (1 for mass-normalized shapes).
    nodes : mapping of str to (3,) tuple
        Node coordinates (m, global frame).
    mode_ids : ndarray of int, shape (n_modes,)
        Mode numbers from the source (1-based).
    metadata : mapping
        Provenance: source file, solver, units as published, notes.
    """

    freq_hz: np.ndarray
    shapes: np.ndarray
    dofs: tuple[str, ...]
    generalized_mass: np.ndarray | None = None
    nodes: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    mode_ids: np.ndarray | None = None
    metadata: Mapping = field(default_factory=dict)

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)
        f = _ro(self.freq_hz)
        if f.ndim != 1 or not np.all(np.isfinite(f)) or np.any(f < 0):
            raise ValidationError(f"ModalData: freq_hz must be a 1-D array of finite values >= 0, "
                                  f"found {self.freq_hz!r}")
        nm = f.size
        phi = _ro(self.shapes)
        dofs = tuple(self.dofs)
        if phi.shape != (len(dofs), nm):
            raise DimensionError(f"ModalData: shapes has shape {phi.shape}, expected "
                                 f"({len(dofs)} DOFs, {nm} modes)")
        if not np.all(np.isfinite(phi)):
            raise ValidationError("ModalData: shapes contain non-finite values")
        for d in dofs:
            split_dof(d, "ModalData")
        if len(set(dofs)) != len(dofs):
            raise ValidationError("ModalData: repeated DOF labels")
        mu = np.ones(nm) if self.generalized_mass is None else _ro(self.generalized_mass)
        if mu.shape != (nm,) or not np.all(np.isfinite(mu)) or np.any(mu <= 0):
            raise ValidationError(f"ModalData: generalized_mass must be {nm} positive values, "
                                  f"found {self.generalized_mass!r}")
        ids = np.arange(1, nm + 1) if self.mode_ids is None else _ro(self.mode_ids, int)
        if ids.shape != (nm,):
            raise DimensionError(f"ModalData: mode_ids has shape {ids.shape}, expected ({nm},)")
        nodes = {}
        for k, v in dict(self.nodes).items():
            xyz = np.asarray(v, dtype=float)
            if xyz.shape != (3,) or not np.all(np.isfinite(xyz)):
                raise ValidationError(f"ModalData: node {k!r} needs 3 finite coordinates, found {v!r}")
            nodes[str(k)] = tuple(float(x) for x in xyz)
        for key, val in (("freq_hz", f), ("shapes", phi), ("generalized_mass", _ro(mu)),
                         ("mode_ids", _ro(ids, int)), ("dofs", dofs),
                         ("nodes", types.MappingProxyType(nodes)),
                         ("metadata", types.MappingProxyType(dict(self.metadata)))):
            set_(key, val)

    @property
    def n_modes(self) -> int:
        """Number of modes."""
        return self.freq_hz.size

    def node_names(self) -> list[str]:
        """Nodes that carry DOFs, in first-appearance order."""
        return list(dict.fromkeys(d.rsplit(".", 1)[0] for d in self.dofs))

    def select(self, n_modes: int | None = None,
               freq_range_hz: tuple[float, float] | None = None) -> ModalData:
        """Keep modes in ``freq_range_hz`` (inclusive, Hz), then the first ``n_modes``."""
        keep = np.arange(self.n_modes)
        if freq_range_hz is not None:
            lo, hi = (float(v) for v in freq_range_hz)
            if not lo <= hi:
                raise ValidationError(f"ModalData.select: freq_range_hz must be (low, high), "
                                      f"found {freq_range_hz!r}")
            keep = keep[(self.freq_hz[keep] >= lo) & (self.freq_hz[keep] <= hi)]
        if n_modes is not None:
            if not isinstance(n_modes, (int, np.integer)) or not 0 < n_modes <= keep.size:
                raise ValidationError(f"ModalData.select: n_modes must be in 1..{keep.size}, "
                                      f"found {n_modes!r}")
            keep = keep[:n_modes]
        if keep.size == 0:
            raise ValidationError(f"ModalData.select: no mode in {freq_range_hz} Hz (modes span "
                                  f"{self.freq_hz.min():.4g}..{self.freq_hz.max():.4g} Hz)")
        return ModalData(self.freq_hz[keep], self.shapes[:, keep], self.dofs,
                         self.generalized_mass[keep], self.nodes, self.mode_ids[keep],
                         self.metadata)

    def at_dofs(self, dofs: Sequence[str]) -> ModalData:
        """Keep only the given DOF rows (sensor/load points)."""
        lookup = {d: i for i, d in enumerate(self.dofs)}
        rows = []
        for d in dofs:
            if d not in lookup:
                raise unknown_name("DOF", d, self.dofs, where="modal data")
            rows.append(lookup[d])
        used = {d.rsplit(".", 1)[0] for d in dofs}
        return ModalData(self.freq_hz, self.shapes[rows], tuple(dofs), self.generalized_mass,
                         {k: v for k, v in self.nodes.items() if k in used}, self.mode_ids,
                         self.metadata)

    def mass_normalized(self) -> ModalData:
        """Shapes scaled by ``1/sqrt(mu)`` so that the generalized masses are 1."""
        s = 1.0 / np.sqrt(self.generalized_mass)
        return ModalData(self.freq_hz, self.shapes * s, self.dofs, np.ones(self.n_modes),
                         self.nodes, self.mode_ids, self.metadata)

    def rigid_body_mass(self, ref=(0.0, 0.0, 0.0), rigid_cutoff_hz: float = 0.01) -> np.ndarray:
        """Rigid-body mass matrix (6, 6) about ``ref`` implied by the rigid modes.

        The rigid shapes are rigid motions ``Phi_r = R A`` (``R`` from the node
        geometry, :func:`~masst.parts.cbcheck.rigid_body_modes`), with
        ``Phi_r^T M Phi_r = diag(mu_r)``, hence ``M_rb = A^-T diag(mu_r) A^-1``:
        total mass, centre of gravity and inertia follow with
        :func:`~masst.parts.cbcheck.mass_properties`. Needs the 6 rigid modes.
        """
        rigid = self.freq_hz < rigid_cutoff_hz
        if rigid.sum() != 6:
            raise ValidationError(f"ModalData.rigid_body_mass: needs 6 rigid modes, found "
                                  f"{int(rigid.sum())} under {rigid_cutoff_hz} Hz")
        G = _rigid_participation(self, rigid, ref, "modal data")[:, rigid]   # A, (6, 6)
        Ginv = np.linalg.inv(G)
        return Ginv.T @ np.diag(self.generalized_mass[rigid]) @ Ginv

    def to_structure(self, name: str = "airframe", *, damping=0.015,
                     n_modes: int | None = None, freq_range_hz=None,
                     rigid_cutoff_hz: float = 0.01, aero: RigidBodyAero | None = None,
                     metadata: Mapping | None = None) -> Structure:
        """Modal :class:`masst.Structure`; see :func:`modal_structure`."""
        return modal_structure(self, name=name, damping=damping, n_modes=n_modes,
                               freq_range_hz=freq_range_hz, rigid_cutoff_hz=rigid_cutoff_hz,
                               aero=aero, metadata=metadata)


def modal_structure(modes: ModalData, *, name: str = "airframe", damping=0.015,
                    n_modes: int | None = None, freq_range_hz=None,
                    rigid_cutoff_hz: float = 0.01, aero: RigidBodyAero | None = None,
                    metadata: Mapping | None = None) -> Structure:
    """Build the modal component ``M = diag(mu)``, ``K = diag(mu omega^2)``.

    Parameters
    ----------
    modes : ModalData
        Frequencies, shapes, generalized masses and node geometry.
    name : str
        Component name.
    damping : float or array_like
        Modal damping ratio of the elastic modes (default 0.015), or one ratio
        per selected mode (rigid modes get 0 regardless).
    n_modes, freq_range_hz
        Mode selection, as :meth:`ModalData.select`.
    rigid_cutoff_hz : float
        Modes below this frequency are rigid-body modes: ``omega = 0``.
    aero : RigidBodyAero, optional
        Rigid-body aerodynamic derivatives, projected on the rigid-body
        modes: ``C += G^T D G``, ``K += G^T K_a G`` where ``G`` (6, n_modes) is
        the rigid-body motion at ``aero.ref_point`` per modal coordinate (a
        least-squares rigid fit of each rigid mode shape; 0 for elastic modes).
        The result is ``symmetric=False`` unless the added terms are symmetric.
    metadata : mapping, optional
        Extra provenance.

    Returns
    -------
    Structure
        Coordinates ``mode<id>``, DOFs ``modes.dofs``, nodes travel along.

    Raises
    ------
    ValidationError
        Bad damping; a rigid mode shape that is not a rigid motion when
        ``aero`` is given (the fit residual is named).

    Examples
    --------
    One rigid heave mode and one elastic mode of a 2-node model:

    >>> import numpy as np
    >>> md = ModalData([0.0, 5.0], [[0.5, 1.0], [0.5, -1.0]], ["nose.z", "tail.z"],
    ...                generalized_mass=[4.0, 2.0])
    >>> s = modal_structure(md)
    >>> s.coords, np.round(np.diag(s.K), 3), np.round(np.diag(s.C), 4)
    (('mode1', 'mode2'), array([   0.   , 1973.921]), array([0.   , 1.885]))
    """
    if not isinstance(modes, ModalData):
        raise ValidationError(f"modal_structure: expected ModalData, found {type(modes).__name__}")
    md = modes if n_modes is None and freq_range_hz is None else \
        modes.select(n_modes=n_modes, freq_range_hz=freq_range_hz)
    nm = md.n_modes
    rigid = md.freq_hz < rigid_cutoff_hz
    omega = np.where(rigid, 0.0, 2 * np.pi * md.freq_hz)
    z = np.asarray(damping, dtype=float)
    z = np.full(nm, float(z)) if z.ndim == 0 else z
    if z.shape != (nm,) or not np.all(np.isfinite(z)) or np.any(z < 0):
        raise ValidationError(f"component {name!r}: damping must be a ratio >= 0 or {nm} of "
                              f"them, found {damping!r}")
    z = np.where(rigid, 0.0, z)
    mu = md.generalized_mass
    M = np.diag(mu)
    K = np.diag(mu * omega**2)
    C = np.diag(2 * z * omega * mu)
    symmetric = True
    meta = dict(md.metadata)
    meta.update({"damping_ratio": z.tolist(), "rigid_modes": int(rigid.sum()),
                 "freq_hz": md.freq_hz.tolist()})
    if aero is not None:
        G = _rigid_participation(md, rigid, aero.ref_point, name)
        Ca, Ka = G.T @ aero.damping @ G, G.T @ aero.stiffness @ G
        C, K = C + Ca, K + Ka
        symmetric = bool(np.allclose(Ca, Ca.T, rtol=0, atol=1e-12 * max(np.abs(Ca).max(), 1e-300))
                         and np.allclose(Ka, Ka.T, rtol=0,
                                         atol=1e-12 * max(np.abs(Ka).max(), 1e-300))
                         and np.linalg.eigvalsh(0.5 * (K + K.T))[0] >= 0)
        if symmetric:
            C, K = 0.5 * (C + C.T), 0.5 * (K + K.T)
        meta["aero_ref_point"] = aero.ref_point.tolist()
    meta.update(dict(metadata or {}))
    return Structure(M, C, K, dofs=md.dofs, Phi=md.shapes,
                     coords=[f"mode{i}" for i in md.mode_ids], nodes=md.nodes,
                     symmetric=symmetric, name=name, metadata=meta)


def _rigid_participation(md: ModalData, rigid: np.ndarray, ref, name: str) -> np.ndarray:
    """Rigid-body motion at ``ref`` (6, n_modes) of each rigid mode; 0 for elastic ones."""
    R = rigid_body_modes(md.dofs, md.nodes, ref)
    G = np.zeros((6, md.n_modes))
    if not rigid.any():
        return G
    Phr = md.shapes[:, rigid]
    sol, *_ = np.linalg.lstsq(R, Phr, rcond=None)
    res = np.linalg.norm(R @ sol - Phr, axis=0) / np.maximum(np.linalg.norm(Phr, axis=0), 1e-300)
    if np.any(res > 1e-6):
        bad = md.mode_ids[rigid][np.argmax(res)]
        raise ValidationError(f"component {name!r}: rigid mode {bad} is not a rigid-body motion "
                              f"of the node geometry (fit residual {res.max():.3g}); check the "
                              f"node coordinates or rigid_cutoff_hz")
    G[:, rigid] = sol
    return G
