"""Second-order structural models with labelled physical DOFs.

Glossary
--------
q
    Generalized coordinates (nq of them): modal amplitudes, lumped-mass
    displacements, Craig-Bampton boundary DOFs and fixed-interface modes...
M, C, K
    Mass, damping and stiffness, (nq, nq): ``M q'' + C q' + K q = Bf f + Phi^T F``.
dofs
    Physical DOF labels ``node.component`` with component in ``x y z rx ry rz``.
Phi
    Observation matrix (n_dof, nq): physical motion ``u = Phi q``. Forces ``F``
    applied at physical DOFs enter as ``Phi^T F`` (virtual work).
Bf, inputs
    Extra generalized inputs (controls such as ``theta_0``), (nq, n_extra).
"""

from __future__ import annotations

import math
import threading
import types
from collections import OrderedDict
from collections.abc import Mapping, Sequence

import numpy as np
import scipy.linalg

from ..errors import DimensionError, MatrixPropertyError, ValidationError, unknown_name
from ._checks import as_names, as_real_matrix, as_units, check_unique
from .system import System, _freeze_metadata, owned_metadata

__all__ = ["Structure", "DOF_COMPONENTS", "MOTION_KINDS", "MASS_COND_MAX"]

#: Components of a physical DOF label, NASTRAN 1..6.
DOF_COMPONENTS = ("x", "y", "z", "rx", "ry", "rz")
#: Motion output kinds of :meth:`Structure.to_system` with their SI units
#: (translation, rotation).
MOTION_KINDS = {"disp": ("m", "rad"), "vel": ("m/s", "rad/s"), "acc": ("m/s^2", "rad/s^2")}
_LOAD_UNITS = ("N", "N*m")
#: Largest condition number of a mass matrix accepted as positive definite: beyond
#: it, ``M^-1 K`` loses all digits of the small masses (eps * cond > 1e-2).
MASS_COND_MAX = 1e14


def split_dof(label: str, owner: str = "") -> tuple[str, str]:
    """Split ``node.component`` into its node and component (validated).

    >>> split_dof("seat_node.z")
    ('seat_node', 'z')
    """
    if not isinstance(label, str) or "." not in label:
        raise ValidationError(f"{owner}: DOF label {label!r} must be 'node.component' with "
                              f"component in {DOF_COMPONENTS}")
    node, comp = label.rsplit(".", 1)
    if comp not in DOF_COMPONENTS or not node:
        raise ValidationError(f"{owner}: DOF label {label!r} has component {comp!r}; expected "
                              f"one of {DOF_COMPONENTS}")
    return node, comp


def _is_rotation(label: str) -> bool:
    return label.rsplit(".", 1)[1].startswith("r")


class Structure:
    """Linear second-order structure ``M q'' + C q' + K q = Bf f + Phi^T F``.

    Parameters
    ----------
    M, C, K : array_like, shape (nq, nq)
        Mass, damping and stiffness matrices (SI). ``M`` must be symmetric
        positive definite. With ``symmetric=True`` (default) ``C`` and ``K``
        must be symmetric and ``K`` positive semidefinite.
    dofs : sequence of str
        Physical DOF labels ``node.component`` (rows of ``Phi``).
    Phi : array_like, shape (n_dof, nq), optional
        Physical motion per generalized coordinate. Default: identity, which
        requires ``len(dofs) == nq`` (each coordinate is a physical DOF).
    coords : sequence of str, optional
        Names of the generalized coordinates (default ``q0, q1, ...``).
    Bf : array_like, shape (nq, n_extra), optional
        Extra generalized inputs, named by ``inputs`` with ``input_units``.
    nodes : mapping of str to 3 floats, optional
        Node coordinates in m (global frame), travelling with the model.
    symmetric : bool
        False for gyroscopic/aeroelastic components (rotors in multiblade
        coordinates, aerodynamic derivatives): ``C`` and ``K`` are then general.
    allow_singular_mass : bool
        Accept a symmetric positive *semi*definite ``M``: for components meant
        to be coupled whose boundary DOFs carry no mass of their own (a lumped
        seat spring attached to the floor). :meth:`to_system` still requires a
        positive definite ``M``, which the coupled model normally has.
    name : str
        Component name (no dots); errors and assembled labels use it.
    metadata : mapping, optional
        Free-form provenance.

    Raises
    ------
    DimensionError, NonFiniteError, DuplicateNameError
        As for :class:`System`.
    MatrixPropertyError
        ``M`` not symmetric positive definite; ``K`` or ``C`` not symmetric,
        or ``K`` indefinite, when ``symmetric=True``.

    Examples
    --------
    Two masses on springs, ground -k1- m1 -k2- m2:

    >>> from masst import Structure
    >>> s = Structure([[1.0, 0], [0, 2.0]], [[0.0, 0], [0, 0]], [[300.0, -100], [-100, 100]],
    ...               dofs=["m1.z", "m2.z"], name="chain")
    >>> sys = s.to_system(outputs=["m2.z:acc"], inputs=["m1.z:force"])
    >>> sys.inputs, sys.outputs
    (('m1.z:force',), ('m2.z:acc',))
    """

    __slots__ = ("_M", "_C", "_K", "_Phi", "_Bf", "_dofs", "_coords", "_inputs",
                 "_input_units", "_nodes", "_symmetric", "_singular_ok", "_name", "_metadata",
                 "_definite")

    def __init__(self, M, C, K, *, dofs: Sequence[str], Phi=None,
                 coords: Sequence[str] | None = None, Bf=None,
                 inputs: Sequence[str] | None = None, input_units=None,
                 nodes: Mapping[str, Sequence[float]] | None = None, symmetric: bool = True,
                 allow_singular_mass: bool = False, name: str = "structure",
                 metadata: Mapping | None = None):
        if not isinstance(name, str) or not name or "." in name:
            raise ValidationError(f"structure name must be a non-empty string without dots, "
                                  f"found {name!r}")
        owner = f"component {name!r}"
        M = as_real_matrix(M, "M", (None, None), owner)
        nq = M.shape[0]
        if M.shape[1] != nq:
            raise DimensionError(f"{owner}: matrix M has shape {M.shape} but should be square")
        C = as_real_matrix(C, "C", (nq, nq), owner)
        K = as_real_matrix(K, "K", (nq, nq), owner)
        dofs = tuple(dofs)
        for d in dofs:
            split_dof(d, owner)
        check_unique(dofs, "DOF", owner)
        if Phi is None:
            if len(dofs) != nq:
                raise DimensionError(f"{owner}: without Phi the {len(dofs)} DOFs must equal the "
                                     f"{nq} coordinates")
            Phi = np.eye(nq)
        Phi = as_real_matrix(Phi, "Phi", (len(dofs), nq), owner)
        if Bf is None:
            Bf = np.zeros((nq, 0))
        Bf = as_real_matrix(Bf, "Bf", (nq, None), owner)
        self._set("_M", M)
        self._set("_C", C)
        self._set("_K", K)
        self._set("_Phi", Phi)
        self._set("_Bf", Bf)
        self._set("_dofs", dofs)
        self._set("_coords", as_names(coords, nq, "coordinate", owner, "q"))
        self._set("_inputs", as_names(inputs, Bf.shape[1], "input", owner, "f"))
        self._set("_input_units", as_units(input_units, Bf.shape[1], "input", owner))
        self._set("_symmetric", bool(symmetric))
        self._set("_singular_ok", bool(allow_singular_mass))
        self._set("_name", name)
        self._set("_metadata", _freeze_metadata(metadata))
        self._set("_nodes", types.MappingProxyType(_check_nodes(nodes, owner)))
        clash = set(self._inputs) & {f"{d}:force" for d in dofs}
        if clash:
            raise ValidationError(f"{owner}: input names {sorted(clash)} clash with DOF forces")
        self._check_properties()

    def _set(self, key, value):
        object.__setattr__(self, key, value)

    def __setattr__(self, key, value):
        raise AttributeError("Structure is immutable; use replace() to derive a new one")

    def mass_is_definite(self) -> bool:
        """True when ``M`` is (numerically) positive definite: Cholesky succeeds and
        its condition number is below :data:`MASS_COND_MAX`."""
        try:   # decided once: the structure is immutable (a model build asks repeatedly)
            return self._definite
        except AttributeError:
            pass
        self._set("_definite", self._mass_is_definite())
        return self._definite

    def _mass_is_definite(self) -> bool:
        try:
            np.linalg.cholesky(self._M)
        except np.linalg.LinAlgError:
            return False
        scale = max(np.abs(self._M).max(initial=0.0), np.finfo(float).tiny)
        return bool(_cond(self._M) < MASS_COND_MAX) if scale > 0 else False

    def _check_properties(self) -> None:
        owner = f"component {self._name!r}"
        M, C, K = self._M, self._C, self._K
        scale = max(np.abs(M).max(initial=0.0), np.finfo(float).tiny)
        if np.abs(M - M.T).max(initial=0.0) > 1e-10 * scale:
            raise MatrixPropertyError(f"{owner}: mass matrix M is not symmetric "
                                      f"(max |M - M^T| = {np.abs(M - M.T).max():.3g})")
        if M.shape[0] and not self.mass_is_definite():
            w = np.linalg.eigvalsh(M)
            if not self._singular_ok:
                if w[0] > 0:
                    raise MatrixPropertyError(
                        f"{owner}: mass matrix M is nearly singular (condition number "
                        f"{_cond(M):.3g} > {MASS_COND_MAX:.0e}; eigenvalues from {w[0]:.3g} to "
                        f"{w[-1]:.3g}); pass allow_singular_mass=True for massless boundary DOFs")
                raise MatrixPropertyError(f"{owner}: mass matrix M is not positive definite "
                                          f"(smallest eigenvalue {w[0]:.3g}, largest {w[-1]:.3g})")
            if w[0] < -1e-9 * scale:
                raise MatrixPropertyError(f"{owner}: mass matrix M is indefinite "
                                          f"(smallest eigenvalue {w[0]:.3g})")
        if not self._symmetric:
            return
        for label, X in (("damping matrix C", C), ("stiffness matrix K", K)):
            xs = max(np.abs(X).max(initial=0.0), np.finfo(float).tiny)
            if np.abs(X - X.T).max(initial=0.0) > 1e-10 * xs:
                raise MatrixPropertyError(
                    f"{owner}: {label} is not symmetric (max asymmetry "
                    f"{np.abs(X - X.T).max():.3g}); pass symmetric=False for gyroscopic or "
                    f"aeroelastic components")
        if K.shape[0]:
            w = np.linalg.eigvalsh(0.5 * (K + K.T))
            ks = max(np.abs(w).max(), np.finfo(float).tiny)
            if w[0] < -1e-9 * ks:
                raise MatrixPropertyError(f"{owner}: stiffness matrix K is not positive "
                                          f"semidefinite (smallest eigenvalue {w[0]:.3g})")

    # -- read-only attributes -------------------------------------------------
    M = property(lambda self: self._M, doc="Mass matrix (nq, nq).")
    C = property(lambda self: self._C, doc="Damping matrix (nq, nq).")
    K = property(lambda self: self._K, doc="Stiffness matrix (nq, nq).")
    Phi = property(lambda self: self._Phi, doc="Observation matrix (n_dof, nq).")
    Bf = property(lambda self: self._Bf, doc="Extra-input matrix (nq, n_extra).")
    dofs = property(lambda self: self._dofs, doc="Physical DOF labels (rows of Phi).")
    coords = property(lambda self: self._coords, doc="Generalized coordinate names.")
    inputs = property(lambda self: self._inputs, doc="Extra input names (columns of Bf).")
    input_units = property(lambda self: self._input_units, doc="Units of the extra inputs.")
    nodes = property(lambda self: self._nodes, doc="Node coordinates (m), read-only mapping.")
    symmetric = property(lambda self: self._symmetric, doc="Whether C and K are symmetric.")
    allow_singular_mass = property(lambda self: self._singular_ok,
                                   doc="Whether a semidefinite M was accepted.")
    name = property(lambda self: self._name, doc="Component name.")
    metadata = property(lambda self: types.MappingProxyType(self._metadata),
                        doc="Read-only provenance mapping (shared with derived models).")

    @property
    def n_coords(self) -> int:
        """Number of generalized coordinates ``nq``."""
        return self._M.shape[0]

    def replace(self, **changes) -> Structure:
        """Return a copy with some constructor arguments changed."""
        args = dict(M=self._M, C=self._C, K=self._K, dofs=self._dofs, Phi=self._Phi,
                    coords=self._coords, Bf=self._Bf, inputs=self._inputs,
                    input_units=self._input_units, nodes=self._nodes,
                    symmetric=self._symmetric, allow_singular_mass=self._singular_ok,
                    name=self._name, metadata=self._metadata)
        unknown = set(changes) - set(args)
        if unknown:
            raise ValidationError(f"replace() got unknown fields {sorted(unknown)}")
        args.update(changes)
        M, C, K = args.pop("M"), args.pop("C"), args.pop("K")
        return Structure(M, C, K, **args)

    def dof_index(self, dofs: str | Sequence[str]) -> list[int]:
        """Row indices of physical DOFs in ``Phi`` (unknown labels raise)."""
        if isinstance(dofs, str):
            dofs = [dofs]
        lookup = {d: i for i, d in enumerate(self._dofs)}
        out = []
        for d in dofs:
            if d not in lookup:
                raise unknown_name("DOF", d, self._dofs, where=f"component {self._name!r}")
            out.append(lookup[d])
        return out

    # -- first-order form ------------------------------------------------------
    def signal_names(self) -> tuple[list[str], list[str]]:
        """All input and output names :meth:`to_system` can produce.

        Inputs: the extra inputs, then ``"<dof>:force"`` per DOF (a moment for
        rotational DOFs). Outputs: ``"<dof>:disp"``, ``"<dof>:vel"``,
        ``"<dof>:acc"`` per DOF.
        """
        ins = list(self._inputs) + [f"{d}:force" for d in self._dofs]
        outs = [f"{d}:{kind}" for kind in MOTION_KINDS for d in self._dofs]
        return ins, outs

    def to_system(self, inputs: Sequence[str] | None = None,
                  outputs: Sequence[str] | Mapping[str, str] | None = None,
                  name: str | None = None) -> System:
        """First-order state-space form with ``x = [q; q']``.

        ``A = [[0, I], [-M^-1 K, -M^-1 C]]``, ``B = [[0], [M^-1 [Bf, Phi^T]]]``;
        acceleration outputs ``Phi M^-1 (Bf f + Phi^T F - C q' - K q)`` carry the
        feedthrough ``D``. ``M^-1`` is never formed: one Cholesky factorisation
        is applied to ``[K, C, Bf, Phi^T]`` at once.

        Parameters
        ----------
        inputs : sequence of str, optional
            Names from :meth:`signal_names` (default: all of them).
        outputs : sequence of str or mapping, optional
            Names from :meth:`signal_names`; a mapping ``{new_name: name}``
            renames them (e.g. ``{"seat_az": "cushion.z:acc"}``). Default: every
            DOF's acceleration.
        name : str, optional
            Name of the returned system (default the structure's name).

        Returns
        -------
        System
            States named ``<coord>`` and ``<coord>_dot``; SI units on every signal.
        """
        all_in, all_out = self.signal_names()
        if inputs is None:
            inputs = all_in
        if outputs is None:
            outputs = [f"{d}:acc" for d in self._dofs]
        if isinstance(outputs, Mapping):
            out_names, out_specs = list(outputs.keys()), list(outputs.values())
        else:
            out_names = out_specs = list(outputs)
        nq = self.n_coords
        plan = _signal_plan(self, tuple(inputs), tuple(out_specs), all_in, all_out)
        in_cols, in_units, rows, disp, vel, acc, out_units = plan
        # input matrix in coordinates: extra inputs and DOF forces
        cols = [self._Bf[:, i] if extra else self._Phi[i, :] for extra, i in in_cols]
        Bq = np.column_stack(cols) if cols else np.zeros((nq, 0))
        m = Bq.shape[1]
        if nq and not self.mass_is_definite():
            raise MatrixPropertyError(
                f"component {self._name!r}: mass matrix M is singular; couple the component's "
                f"massless boundary DOFs to a structure before converting it to a System")
        if nq:
            cho = scipy.linalg.cho_factor(self._M)
            sol = scipy.linalg.cho_solve(cho, np.hstack([self._K, self._C, Bq]))
            MinvK, MinvC, MinvB = sol[:, :nq], sol[:, nq:2 * nq], sol[:, 2 * nq:]
        else:
            MinvK = MinvC = np.zeros((0, 0))
            MinvB = np.zeros((0, m))
        A = np.block([[np.zeros((nq, nq)), np.eye(nq)], [-MinvK, -MinvC]])
        B = np.vstack([np.zeros((nq, m)), MinvB])
        if rows is None:
            raise unknown_name("output", disp, all_out, where=f"component {self._name!r}")
        p = len(out_specs)
        Cm, Dm = np.zeros((p, 2 * nq)), np.zeros((p, m))
        phi = self._Phi[rows]
        Cm[disp, :nq] = phi[disp]
        Cm[vel, nq:] = phi[vel]
        if acc.size:
            # one vector-matrix product per row (a stacked matmul of row vectors: the same
            # BLAS call as ``-phi @ MinvK`` row by row, whose rounding a matrix product of
            # all rows at once would not keep)
            pa = phi[acc][:, None, :]
            Cm[acc, :nq] = np.matmul(-pa, MinvK)[:, 0, :]
            Cm[acc, nq:] = np.matmul(-pa, MinvC)[:, 0, :]
            Dm[acc] = np.matmul(pa, MinvB)[:, 0, :]
        states = list(self._coords) + [f"{c}_dot" for c in self._coords]
        meta = dict(self._metadata)
        meta.setdefault("source", f"Structure {self._name!r} in first-order form")
        meta = owned_metadata(meta)   # values shared with this structure's (read-only) copy
        return System(A, B, Cm, Dm, inputs=list(inputs), outputs=out_names,
                      states=states, input_units=list(in_units), output_units=list(out_units),
                      name=name or self._name, metadata=meta)

    # -- modal analysis -----------------------------------------------------------
    def undamped_modes(self) -> tuple[np.ndarray, np.ndarray]:
        """Natural frequencies (Hz, ascending) and mass-normalised shapes of ``(K, M)``.

        Uses the symmetric part of ``K`` (the whole of it when ``symmetric``).
        Negative round-off eigenvalues of rigid-body modes are reported as 0.
        """
        Ks = 0.5 * (self._K + self._K.T)
        w2, V = scipy.linalg.eigh(Ks, self._M)
        w2 = np.where(np.abs(w2) < 1e-9 * max(1.0, np.abs(w2).max(initial=0.0)), 0.0, w2)
        return np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi), V

    def __repr__(self) -> str:
        return (f"Structure(name={self._name!r}, n_coords={self.n_coords}, "
                f"n_dofs={len(self._dofs)}, inputs={list(self._inputs)!r})")


_PLANS: OrderedDict = OrderedDict()   # (dofs, extra inputs, requested signals) -> plan
_PLANS_LOCK = threading.Lock()


def _signal_plan(s: Structure, inputs: tuple, out_specs: tuple, all_in, all_out) -> tuple:
    """Where :meth:`Structure.to_system`'s inputs and outputs come from (a model build
    converts structures with the same DOFs and signals again and again).

    ``(in_cols, in_units, rows, disp, vel, acc, out_units)``: per input ``(True, i)`` for
    extra input ``i`` or ``(False, r)`` for the force on DOF ``r``; per output the DOF
    row, and the output positions of each motion kind. An unknown output gives ``rows``
    None and its name in place of ``disp`` (not kept).
    """
    key = (s.dofs, s.inputs, s.input_units, inputs, out_specs)
    with _PLANS_LOCK:
        plan = _PLANS.get(key)
        if plan is not None:
            _PLANS.move_to_end(key)
            return plan
    extra = {nm: i for i, nm in enumerate(s.inputs)}
    dof_row = {d: i for i, d in enumerate(s.dofs)}
    in_cols, in_units = [], []
    for nm in inputs:
        if nm in extra:
            in_cols.append((True, extra[nm]))
            in_units.append(s.input_units[extra[nm]])
        elif nm.endswith(":force") and nm[:-6] in dof_row:
            in_cols.append((False, dof_row[nm[:-6]]))
            in_units.append(_LOAD_UNITS[_is_rotation(nm[:-6])])
        else:
            raise unknown_name("input", nm, all_in, where=f"component {s.name!r}")
    rows, kinds, out_units = [], [], []
    for spec in out_specs:
        dof, _, kind = spec.rpartition(":")
        if kind not in MOTION_KINDS or dof not in dof_row:
            # raised by to_system where an unknown output always was: after the mass check
            return tuple(in_cols), tuple(in_units), None, spec, None, None, None
        rows.append(dof_row[dof])
        kinds.append(kind)
        out_units.append(MOTION_KINDS[kind][_is_rotation(dof)])
    rows = np.array(rows, dtype=int).reshape(-1)
    disp, vel, acc = (np.array([i for i, k in enumerate(kinds) if k == want], dtype=int)
                      for want in ("disp", "vel", "acc"))
    for a in (rows, disp, vel, acc):
        a.setflags(write=False)
    plan = (tuple(in_cols), tuple(in_units), rows, disp, vel, acc, tuple(out_units))
    with _PLANS_LOCK:
        _PLANS[key] = plan
        while len(_PLANS) > 32:
            _PLANS.popitem(last=False)
    return plan


def _cond(M: np.ndarray) -> float:
    # 2-norm condition number; inf for an exactly singular M (no divide warning)
    w = np.abs(np.linalg.eigvalsh(0.5 * (M + M.T)))
    return float(w.max() / w.min()) if w.min() > 0 else float("inf")


def _check_nodes(nodes, owner: str) -> dict[str, tuple[float, float, float]]:
    out = {}
    for node, xyz in (nodes or {}).items():
        if type(xyz) is tuple and len(xyz) == 3 and all(type(v) is float for v in xyz) \
                and all(map(math.isfinite, xyz)):
            out[str(node)] = xyz   # already checked (a coupled structure's components')
            continue
        arr = np.asarray(xyz, dtype=float)
        if arr.shape != (3,) or not np.all(np.isfinite(arr)):
            raise ValidationError(f"{owner}: node {node!r} needs 3 finite coordinates, found {xyz!r}")
        out[str(node)] = tuple(float(v) for v in arr)
    return out
