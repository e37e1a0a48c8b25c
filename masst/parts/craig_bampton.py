"""Craig-Bampton reduction of finite-element substructures.

Glossary
--------
b, i
    Boundary (interface) and interior partitions of the FE DOFs.
Psi_ib
    Constraint modes ``-K_ii^-1 K_ib``: interior motion for unit boundary motion.
Phi_ik
    Fixed-interface modes: the ``k`` lowest eigenvectors of ``(K_ii, M_ii)``,
    mass-normalized (``Phi^T M_ii Phi = I``), frequencies ``freq_hz``.
T
    Transformation ``u = T [u_b; eta]``, ``T = [[I, 0], [Psi_ib, Phi_ik]]`` (rows
    in the FE DOF order).
M_cb, K_cb
    ``T^T M T`` and ``T^T K T``; ``K_cb = blockdiag(K_bb - K_bi K_ii^-1 K_ib,
    diag(omega_k^2))`` and ``M_cb[eta, eta] = I`` up to round-off.

The reduced coordinates are ``[u_b; eta]``: the boundary coordinates *are*
physical DOFs, so :func:`masst.couple` eliminates them exactly (Boolean
localization) when the component is attached by its boundary.
"""

from __future__ import annotations

import sys
import types
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..core.structure import Structure, split_dof
from ..errors import DimensionError, MatrixPropertyError, ValidationError, unknown_name

__all__ = ["CraigBamptonModel", "craig_bampton"]


def _readonly(a) -> np.ndarray:
    arr = np.array(a, dtype=float, copy=True)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class CraigBamptonModel:
    """A Craig-Bampton reduced substructure (immutable).

    Attributes
    ----------
    M, K, C : ndarray, shape (nb + k, nb + k)
        Reduced mass, stiffness and damping in coordinates ``[u_b; eta]``
        (boundary first). ``C`` holds the modal damping of the fixed-interface
        modes, ``diag(2 zeta_k omega_k)``, and zeros elsewhere.
    boundary : tuple of str
        ``node.component`` labels of the ``nb`` boundary coordinates.
    freq_hz : ndarray, shape (k,)
        Fixed-interface natural frequencies (Hz, ascending).
    damping_ratio : ndarray, shape (k,)
        Modal damping ratio of each fixed-interface mode.
    T : ndarray, shape (n_dof, nb + k) or None
        Transformation to the FE DOFs (None for an imported reduced model).
    dofs : tuple of str
        Labels of the rows of ``T`` (empty when ``T`` is None).
    nodes : mapping of str to (3,) tuple
        Node coordinates (m) of the substructure, used by the checks and
        carried to :meth:`to_structure`.
    metadata : mapping
        Provenance (solver path, sizes).
    """

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    boundary: tuple[str, ...]
    freq_hz: np.ndarray
    damping_ratio: np.ndarray
    T: np.ndarray | None = None
    dofs: tuple[str, ...] = ()
    nodes: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    metadata: Mapping = field(default_factory=dict)

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)
        for key in ("M", "K", "C", "freq_hz", "damping_ratio"):
            set_(key, _readonly(getattr(self, key)))
        n = self.M.shape[0]
        nb = len(self.boundary)
        for key in ("M", "K", "C"):
            if getattr(self, key).shape != (n, n):
                raise DimensionError(f"CraigBamptonModel: {key} has shape "
                                     f"{getattr(self, key).shape}, expected {(n, n)}")
        if self.freq_hz.shape != (n - nb,) or self.damping_ratio.shape != (n - nb,):
            raise DimensionError(f"CraigBamptonModel: {n - nb} fixed-interface modes but "
                                 f"freq_hz has shape {self.freq_hz.shape} and damping_ratio "
                                 f"{self.damping_ratio.shape}")
        set_("boundary", tuple(self.boundary))
        for d in self.boundary:
            split_dof(d, "CraigBamptonModel boundary")
        set_("dofs", tuple(self.dofs))
        if self.T is not None:
            set_("T", _readonly(self.T))
            if self.T.shape != (len(self.dofs), n):
                raise DimensionError(f"CraigBamptonModel: T has shape {self.T.shape}, expected "
                                     f"({len(self.dofs)}, {n})")
        set_("nodes", types.MappingProxyType({k: tuple(float(x) for x in v)
                                              for k, v in dict(self.nodes).items()}))
        set_("metadata", types.MappingProxyType(dict(self.metadata)))

    @property
    def n_boundary(self) -> int:
        """Number of boundary coordinates ``nb``."""
        return len(self.boundary)

    @property
    def n_modes(self) -> int:
        """Number of fixed-interface modes ``k``."""
        return self.M.shape[0] - self.n_boundary

    @property
    def coords(self) -> tuple[str, ...]:
        """Coordinate names: the boundary labels, then ``eta1 ... etak``."""
        return self.boundary + tuple(f"eta{j + 1}" for j in range(self.n_modes))

    @classmethod
    def from_matrices(cls, M, K, boundary: Sequence[str], *, boundary_index=None,
                      damping=None, nodes=None, metadata=None) -> CraigBamptonModel:
        """Import an already reduced Craig-Bampton model.

        Parameters
        ----------
        M, K : array_like, shape (n, n)
            Reduced matrices (from another code).
        boundary : sequence of str
            ``node.component`` labels of the boundary coordinates.
        boundary_index : sequence of int, optional
            Positions of the boundary coordinates in ``M``/``K`` (default: the
            first ``len(boundary)``); the model is reordered boundary first.
        damping : float or array_like, optional
            Modal damping ratio of the fixed-interface modes.
        nodes, metadata : mapping, optional
            Node coordinates (m) and provenance.

        Returns
        -------
        CraigBamptonModel
            ``freq_hz`` from the eigenvalues of the modal partition ``(K_ee,
            M_ee)``; ``T`` is None. Run :func:`masst.parts.cbcheck.cbcheck` on it.
        """
        M = np.asarray(M, dtype=float)
        K = np.asarray(K, dtype=float)
        n = M.shape[0] if M.ndim == 2 else -1
        if M.shape != (n, n) or K.shape != (n, n):
            raise DimensionError(f"CraigBamptonModel.from_matrices: M {M.shape} and K {K.shape} "
                                 f"must be square and of equal size")
        nb = len(boundary)
        bidx = np.arange(nb) if boundary_index is None else np.asarray(boundary_index, dtype=int)
        if bidx.shape != (nb,) or len(set(bidx.tolist())) != nb or nb > n or \
                (nb and (bidx.min() < 0 or bidx.max() >= n)):
            raise ValidationError(f"CraigBamptonModel.from_matrices: boundary_index must be "
                                  f"{nb} distinct positions in 0..{n - 1}, found {bidx.tolist()}")
        order = np.concatenate([bidx, np.setdiff1d(np.arange(n), bidx)])
        M, K = M[np.ix_(order, order)], K[np.ix_(order, order)]
        w2 = scipy.linalg.eigh(K[nb:, nb:], M[nb:, nb:], eigvals_only=True) if n > nb \
            else np.zeros(0)
        freq = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
        zeta = _damping_ratios(damping, n - nb)
        C = np.zeros((n, n))
        # modal damping in the given modal basis (diagonal when it is the CB basis)
        C[nb:, nb:] = np.diag(2 * zeta * np.sqrt(np.maximum(np.diag(K)[nb:], 0.0)
                                                 * np.diag(M)[nb:]))
        meta = {"source": "imported reduced Craig-Bampton model"}
        meta.update(dict(metadata or {}))
        return cls(M=M, K=K, C=C, boundary=tuple(boundary), freq_hz=freq, damping_ratio=zeta,
                   nodes=nodes or {}, metadata=meta)

    def to_structure(self, name: str = "cb", outputs: Sequence[str] = ()) -> Structure:
        """The reduced model as a :class:`masst.Structure`.

        Parameters
        ----------
        name : str
            Component name.
        outputs : sequence of str
            Interior FE DOFs to observe (and load), recovered through rows of
            ``T``; boundary DOFs are always present, with unit ``Phi`` rows.

        Returns
        -------
        Structure
            Coordinates ``[boundary labels, eta1..etak]``, DOFs the boundary
            labels then ``outputs``.
        """
        n = self.M.shape[0]
        rows = [np.eye(n)[j] for j in range(self.n_boundary)]
        extra = [d for d in outputs if d not in self.boundary]
        if extra:
            if self.T is None:
                raise ValidationError(f"component {name!r}: an imported CB model has no T, so "
                                      f"interior DOFs {extra[:3]} cannot be recovered")
            lookup = {d: i for i, d in enumerate(self.dofs)}
            for d in extra:
                if d not in lookup:
                    raise unknown_name("DOF", d, self.dofs, where=f"component {name!r}")
                rows.append(self.T[lookup[d]])
        Phi = np.vstack(rows) if rows else np.zeros((0, n))
        dofs = list(self.boundary) + extra
        used = {d.rsplit(".", 1)[0] for d in dofs}
        nodes = {k: v for k, v in self.nodes.items() if k in used}
        meta = dict(self.metadata)
        meta["fixed_interface_freq_hz"] = [float(f) for f in self.freq_hz]
        return Structure(self.M, self.C, self.K, dofs=dofs, Phi=Phi, coords=list(self.coords),
                         nodes=nodes, name=name, metadata=meta)


def _damping_ratios(damping, k: int) -> np.ndarray:
    if damping is None:
        return np.zeros(k)
    z = np.asarray(damping, dtype=float)
    z = np.full(k, float(z)) if z.ndim == 0 else z
    if z.shape != (k,) or not np.all(np.isfinite(z)) or np.any(z < 0):
        raise ValidationError(f"craig_bampton: damping must be a ratio >= 0 or {k} of them, "
                              f"found {damping!r}")
    return z


def _boundary_indices(boundary, dofs, n: int) -> tuple[np.ndarray, tuple[str, ...]]:
    items = list(boundary)
    if not items:
        raise ValidationError("craig_bampton: the boundary set is empty")
    if all(isinstance(b, str) for b in items):
        if dofs is None:
            raise ValidationError("craig_bampton: boundary given by label needs dofs=")
        lookup = {d: i for i, d in enumerate(dofs)}
        idx = []
        for b in items:
            if b not in lookup:
                raise unknown_name("DOF", b, dofs, where="craig_bampton boundary")
            idx.append(lookup[b])
    else:
        idx = [int(b) for b in items]
        if min(idx) < 0 or max(idx) >= n:
            raise ValidationError(f"craig_bampton: boundary indices must lie in 0..{n - 1}, "
                                  f"found {items}")
    if len(set(idx)) != len(idx):
        raise ValidationError(f"craig_bampton: boundary set has repeated DOFs {items}")
    labels = tuple(dofs[i] for i in idx) if dofs is not None else tuple(f"p{i}.x" for i in idx)
    return np.asarray(idx), labels


def _fix_signs(V: np.ndarray) -> np.ndarray:
    """Sign of each column: its first entry above 1e-3 of the column's largest is positive.

    Deterministic for both solver paths, also for (anti)symmetric shapes whose
    largest entries tie in magnitude.
    """
    if V.size == 0:
        return V
    big = np.abs(V) >= 1e-3 * np.abs(V).max(axis=0)
    j = np.argmax(big, axis=0)
    s = np.sign(V[j, np.arange(V.shape[1])])
    return V * np.where(s == 0, 1.0, s)


def craig_bampton(M, K, boundary: Sequence[str] | Sequence[int], n_modes: int, *,
                  dofs: Sequence[str] | None = None, damping=None,
                  nodes: Mapping[str, Sequence[float]] | None = None,
                  sparse: bool | None = None) -> CraigBamptonModel:
    """Craig-Bampton reduction of FE matrices.

    Parameters
    ----------
    M, K : array_like or scipy.sparse matrix, shape (n_dof, n_dof)
        Symmetric mass (positive definite on the interior) and stiffness.
    boundary : sequence of str or int
        Boundary DOFs: labels from ``dofs`` or integer indices.
    n_modes : int
        Number ``k`` of fixed-interface modes kept, ``0 <= k <= n_interior``.
    dofs : sequence of str, optional
        ``node.component`` labels of the FE DOFs (needed for labels).
    damping : float or array_like (k,), optional
        Modal damping ratio of the fixed-interface modes (default 0).
    nodes : mapping of str to 3 floats, optional
        Node coordinates (m), carried to the result for the checks.
    sparse : bool, optional
        Force the sparse (True) or dense (False) path; default: sparse when
        ``M`` or ``K`` is a scipy.sparse matrix.

    Returns
    -------
    CraigBamptonModel

    Raises
    ------
    ValidationError
        Bad boundary set, ``n_modes`` out of range, bad damping.
    MatrixPropertyError
        ``K_ii`` singular: the boundary does not restrain every rigid-body motion
        of the interior (the fixed-interface problem has zero frequencies).

    Notes
    -----
    Dense path: Cholesky of ``K_ii`` for the constraint modes and
    ``scipy.linalg.eigh(K_ii, M_ii, subset_by_index=...)`` for the modes.
    Sparse path: one sparse LU (``splu``, symmetric mode) of ``K_ii``, reused both for the
    constraint modes and as the shift-invert operator (shift 0) of
    ``scipy.sparse.linalg.eigsh``, which returns the ``k`` eigenvalues nearest
    zero, i.e. the lowest. ``T`` is dense (``n_dof x (nb + k)``) and the
    reduced matrices are the exact projections ``T^T M T``, ``T^T K T`` (made
    symmetric). Mode signs are fixed (largest entry positive) so that both
    paths return the same model.

    Examples
    --------
    A 3-mass chain, boundary at its first mass, one fixed-interface mode:

    >>> import numpy as np
    >>> K = np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 2]]) * 100
    >>> cb = craig_bampton(np.eye(3), K, ["a.z"], 1, dofs=["a.z", "b.z", "c.z"])
    >>> cb.coords, np.round(cb.freq_hz, 4)
    (('a.z', 'eta1'), array([1.5915]))
    """
    use_sparse = (_issparse(M) or _issparse(K)) if sparse is None else bool(sparse)
    if use_sparse:
        import scipy.sparse

        M = scipy.sparse.csc_matrix(M, dtype=float)
        K = scipy.sparse.csc_matrix(K, dtype=float)
    else:
        M = M.toarray() if _issparse(M) else np.asarray(M, dtype=float)
        K = K.toarray() if _issparse(K) else np.asarray(K, dtype=float)
    n = M.shape[0]
    if M.shape != (n, n) or K.shape != (n, n):
        raise DimensionError(f"craig_bampton: M {M.shape} and K {K.shape} must be square and "
                             f"of equal size")
    if dofs is not None:
        dofs = tuple(dofs)
        if len(dofs) != n:
            raise DimensionError(f"craig_bampton: {len(dofs)} DOF labels for {n} DOFs")
    b, labels = _boundary_indices(boundary, dofs, n)
    i = np.setdiff1d(np.arange(n), b)
    ni = i.size
    if not isinstance(n_modes, (int, np.integer)) or not 0 <= n_modes <= ni:
        raise ValidationError(f"craig_bampton: n_modes must be an integer in 0..{ni} (the "
                              f"interior size), found {n_modes!r}")
    k = int(n_modes)
    zeta = _damping_ratios(damping, k)
    if use_sparse:
        Psi, Phi, w2 = _sparse_parts(M, K, b, i, k)
    else:
        Psi, Phi, w2 = _dense_parts(M, K, b, i, k)
    nb = b.size
    T = np.zeros((n, nb + k))
    T[b, np.arange(nb)] = 1.0
    T[np.ix_(i, np.arange(nb))] = Psi
    T[np.ix_(i, nb + np.arange(k))] = Phi
    Mr = T.T @ (M @ T)
    Kr = T.T @ (K @ T)
    Mr, Kr = 0.5 * (Mr + Mr.T), 0.5 * (Kr + Kr.T)
    omega = np.sqrt(np.maximum(w2, 0.0))
    C = np.zeros_like(Mr)
    C[nb:, nb:] = np.diag(2 * zeta * omega)
    meta = {"source": "masst.craig_bampton", "path": "sparse" if use_sparse else "dense",
            "n_dof": n, "n_boundary": nb, "n_modes": k}
    return CraigBamptonModel(M=Mr, K=Kr, C=C, boundary=labels, freq_hz=omega / (2 * np.pi),
                             damping_ratio=zeta, T=T,
                             dofs=dofs if dofs is not None else tuple(f"p{j}.x" for j in range(n)),
                             nodes=nodes or {}, metadata=meta)


def _singular_interior(detail: str) -> MatrixPropertyError:
    return MatrixPropertyError(
        f"craig_bampton: the interior stiffness K_ii is singular ({detail}): the boundary set "
        f"does not restrain every rigid-body motion, so the fixed-interface problem is not "
        f"defined; add boundary DOFs")


def _dense_parts(M, K, b, i, k):
    Kii = K[np.ix_(i, i)]
    try:
        cho = scipy.linalg.cho_factor(Kii)
    except np.linalg.LinAlgError:
        raise _singular_interior("Cholesky failed") from None
    if np.linalg.cond(Kii) > 1e14:
        raise _singular_interior(f"condition number {np.linalg.cond(Kii):.2g}")
    Psi = -scipy.linalg.cho_solve(cho, K[np.ix_(i, b)])
    if k:
        w2, Phi = scipy.linalg.eigh(Kii, M[np.ix_(i, i)], subset_by_index=[0, k - 1])
    else:
        w2, Phi = np.zeros(0), np.zeros((i.size, 0))
    return Psi, _fix_signs(Phi), w2


def _issparse(X) -> bool:
    """Whether ``X`` is a scipy.sparse matrix or array, without importing scipy.sparse
    (60-100 ms, and a model build reads no sparse matrix): a sparse object exists only
    once its module has been imported."""
    sparse = sys.modules.get("scipy.sparse")
    return sparse is not None and sparse.issparse(X)


def _sparse_parts(M, K, b, i, k):
    import scipy.sparse.linalg

    Kii = K[i][:, i].tocsc()
    Mii = M[i][:, i].tocsc()
    try:
        # K_ii is symmetric positive definite: symmetric ordering, no pivoting (half the
        # fill-in of the default COLAMD + partial pivoting); the residual check below
        # catches a singular or indefinite K_ii
        lu = scipy.sparse.linalg.splu(Kii, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                      options={"SymmetricMode": True})
    except RuntimeError as exc:
        raise _singular_interior(str(exc)) from None
    Kib = K[i][:, b].toarray()
    Psi = -lu.solve(Kib)
    # a nearly singular K_ii shows as a huge constraint-mode residual
    res = np.abs(Kii @ Psi + Kib).max(initial=0.0)
    if not np.all(np.isfinite(Psi)) or res > 1e-6 * max(np.abs(Kib).max(initial=0.0), 1e-300):
        raise _singular_interior(f"constraint-mode residual {res:.2g}")
    ni = i.size
    if k == 0:
        return Psi, np.zeros((ni, 0)), np.zeros(0)
    if k >= ni - 1 or ni <= 50:
        # eigsh needs k < n - 1; small problems are cheaper dense anyway
        w2, Phi = scipy.linalg.eigh(Kii.toarray(), Mii.toarray(), subset_by_index=[0, k - 1])
    else:
        op = scipy.sparse.linalg.LinearOperator((ni, ni), matvec=lu.solve, dtype=float)
        rng = np.random.default_rng(0)  # fixed start vector: reproducible
        w2, Phi = scipy.sparse.linalg.eigsh(Kii, k=k, M=Mii, sigma=0.0, which="LM", OPinv=op,
                                            v0=rng.standard_normal(ni))
        order = np.argsort(w2)
        w2, Phi = w2[order], Phi[:, order]
        # eigsh vectors are M-orthonormal; renormalize against round-off
        Phi = Phi / np.sqrt(np.einsum("ij,ij->j", Phi, Mii @ Phi))
    return Psi, _fix_signs(Phi), w2
