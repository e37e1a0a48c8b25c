"""Named-signal continuous-time state space.

Glossary
--------
n, m, p
    Numbers of states, inputs and outputs.
A, B, C, D
    ``x' = A x + B u``, ``y = C x + D u``; shapes (n, n), (n, m), (p, n), (p, m).
inputs, outputs, states
    Unique names of the signals and states, in matrix order.
input_units, output_units
    One unit string per signal (SI, e.g. ``"m/s^2"``; ``""`` unspecified).
"""

from __future__ import annotations

import copy
import types
import warnings
from collections.abc import Mapping, Sequence

import numpy as np
import scipy.linalg

from ..errors import DimensionError, NonFiniteError, ValidationError, unknown_name
from ._checks import as_names, as_real_matrix, as_units, check_finite

__all__ = ["System", "unstable_warning", "owned_metadata"]


class _Metadata(dict):
    """A model's own copy of its metadata (shown read-only): models derived from it
    (:meth:`System.replace`, :meth:`System.select` ...) share it instead of copying."""

    __slots__ = ()


def _freeze_metadata(metadata: Mapping | None) -> _Metadata:
    if type(metadata) is _Metadata:
        return metadata
    return _Metadata(_copy_data(dict(metadata or {})))


_PLAIN = (str, int, float, bool, type(None))


def _copy_data(value, path=()):
    """``copy.deepcopy`` of metadata, with plain containers and scalars copied directly
    (deepcopy's bookkeeping cost more than the copy); anything else, and a container
    that contains itself, goes through ``copy.deepcopy``."""
    kind = type(value)
    if kind in _PLAIN:
        return value
    if kind in (dict, list, tuple, _Metadata):
        if any(value is seen for seen in path):
            raise _Cycle
        inner = path + (value,)
        try:
            if kind is list:
                return [_copy_data(v, inner) for v in value]
            if kind is tuple:
                return tuple(_copy_data(v, inner) for v in value)
            return {k if type(k) in _PLAIN else copy.deepcopy(k): _copy_data(v, inner)
                    for k, v in value.items()}
        except _Cycle:
            if path:
                raise
            return copy.deepcopy(value)
    return copy.deepcopy(value)


class _Cycle(Exception):
    """A container met again inside itself (deepcopy keeps such references)."""


def _check_name(name) -> None:
    if not isinstance(name, str) or not name or "." in name:
        raise ValidationError(f"system name must be a non-empty string without dots, found {name!r}")


def owned_metadata(metadata: dict) -> _Metadata:
    """``metadata`` handed to a new model without the deep copy :class:`System` makes.

    For code that has just made the dictionary for the model (a model build): its
    values are then the model's, or shared with the models they came from, and are
    never changed afterwards (metadata is read-only provenance).
    """
    return metadata if type(metadata) is _Metadata else _Metadata(metadata)


class System:
    """Continuous-time LTI system with named inputs, outputs and states.

    ``x' = A x + B u``, ``y = C x + D u``. Instances are immutable: the matrices
    are read-only copies and every method returns a new system.

    Parameters
    ----------
    A, B, C, D : array_like
        State-space matrices, shapes (n, n), (n, m), (p, n), (p, m). ``n = 0``
        (a static gain) is allowed; give ``A`` as ``np.zeros((0, 0))``.
    inputs, outputs : sequence of str
        Unique signal names, ``m`` and ``p`` of them.
    states : sequence of str, optional
        Unique state names (default ``x0, x1, ...``).
    input_units, output_units : sequence of str or str, optional
        Units per signal (a single string applies to all). Default unspecified.
    name : str, optional
        Block name used by :func:`masst.interconnect` (``"name.signal"``).
        Must not contain a dot.
    metadata : mapping, optional
        Free-form provenance (deep-copied; JSON-compatible values survive
        :func:`masst.save`).

    Raises
    ------
    DimensionError
        Shapes that do not agree, or name counts that do not match.
    NonFiniteError
        NaN or inf in a matrix.
    DuplicateNameError
        A repeated input, output or state name.

    Examples
    --------
    A 1-DOF oscillator, state ``[q, q']``, force in, acceleration out:

    >>> import numpy as np
    >>> from masst import System
    >>> k, c, m = 100.0, 2.0, 1.0
    >>> sys = System([[0, 1], [-k / m, -c / m]], [[0], [1 / m]], [[-k / m, -c / m]], [[1 / m]],
    ...              inputs=["f"], outputs=["acc"], input_units=["N"], output_units=["m/s^2"],
    ...              name="osc")
    >>> sys.n_states, sys.n_inputs, sys.n_outputs
    (2, 1, 1)
    >>> np.round(np.abs(sys.poles()), 6)
    array([10., 10.])
    """

    __slots__ = ("_A", "_B", "_C", "_D", "_inputs", "_outputs", "_states",
                 "_input_units", "_output_units", "_name", "_metadata")

    def __init__(self, A, B, C, D, *, inputs: Sequence[str] | None = None,
                 outputs: Sequence[str] | None = None, states: Sequence[str] | None = None,
                 input_units: Sequence[str] | str | None = None,
                 output_units: Sequence[str] | str | None = None,
                 name: str = "sys", metadata: Mapping | None = None):
        _check_name(name)
        owner = f"system {name!r}"
        A = as_real_matrix(A, "A", (None, None), owner)
        n = A.shape[0]
        if A.shape[1] != n:
            raise DimensionError(f"{owner}: matrix A has shape {A.shape} but should be square")
        D = as_real_matrix(D, "D", (None, None), owner)
        p, m = D.shape
        B = as_real_matrix(np.zeros((n, m)) if np.size(B) == 0 else B, "B", (n, m), owner)
        C = as_real_matrix(np.zeros((p, n)) if np.size(C) == 0 else C, "C", (p, n), owner)
        object.__setattr__(self, "_A", A)
        object.__setattr__(self, "_B", B)
        object.__setattr__(self, "_C", C)
        object.__setattr__(self, "_D", D)
        object.__setattr__(self, "_inputs", as_names(inputs, m, "input", owner, "u"))
        object.__setattr__(self, "_outputs", as_names(outputs, p, "output", owner, "y"))
        object.__setattr__(self, "_states", as_names(states, n, "state", owner, "x"))
        object.__setattr__(self, "_input_units", as_units(input_units, m, "input", owner))
        object.__setattr__(self, "_output_units", as_units(output_units, p, "output", owner))
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_metadata", _freeze_metadata(metadata))

    def __setattr__(self, key, value):
        raise AttributeError("System is immutable; use replace() to derive a new one")

    # -- read-only attributes -------------------------------------------------
    A = property(lambda self: self._A, doc="State matrix, shape (n, n).")
    B = property(lambda self: self._B, doc="Input matrix, shape (n, m).")
    C = property(lambda self: self._C, doc="Output matrix, shape (p, n).")
    D = property(lambda self: self._D, doc="Feedthrough matrix, shape (p, m).")
    inputs = property(lambda self: self._inputs, doc="Input names (tuple of m str).")
    outputs = property(lambda self: self._outputs, doc="Output names (tuple of p str).")
    states = property(lambda self: self._states, doc="State names (tuple of n str).")
    input_units = property(lambda self: self._input_units, doc="Input units (tuple of str).")
    output_units = property(lambda self: self._output_units, doc="Output units (tuple of str).")
    name = property(lambda self: self._name, doc="Block name.")
    metadata = property(lambda self: types.MappingProxyType(self._metadata),
                        doc="Read-only provenance mapping (shared with derived models).")

    @property
    def n_states(self) -> int:
        """Number of states ``n``."""
        return self._A.shape[0]

    @property
    def n_inputs(self) -> int:
        """Number of inputs ``m``."""
        return self._D.shape[1]

    @property
    def n_outputs(self) -> int:
        """Number of outputs ``p``."""
        return self._D.shape[0]

    # -- construction helpers --------------------------------------------------
    def replace(self, **changes) -> System:
        """Return a copy with some constructor arguments changed.

        Examples
        --------
        >>> from masst import System
        >>> g = System.gain([[2.0]], inputs=["u"], outputs=["y"])
        >>> g.replace(name="gear").name
        'gear'
        """
        args = dict(A=self._A, B=self._B, C=self._C, D=self._D, inputs=self._inputs,
                    outputs=self._outputs, states=self._states, input_units=self._input_units,
                    output_units=self._output_units, name=self._name, metadata=self._metadata)
        unknown = set(changes) - set(args)
        if unknown:
            raise ValidationError(f"replace() got unknown fields {sorted(unknown)}")
        if changes.keys() <= {"name", "metadata"}:
            # the matrices and signals were checked by this system's constructor: only
            # the name is checked again (a model build renames and annotates its result)
            name = changes.get("name", self._name)
            _check_name(name)
            new = self._derived()
            object.__setattr__(new, "_name", name)
            if "metadata" in changes:
                object.__setattr__(new, "_metadata", _freeze_metadata(changes["metadata"]))
            return new
        args.update(changes)
        A, B, C, D = args.pop("A"), args.pop("B"), args.pop("C"), args.pop("D")
        return System(A, B, C, D, **args)

    def _derived(self) -> System:
        """A copy sharing every (read-only, checked) attribute of this system."""
        new = object.__new__(System)
        for slot in System.__slots__:
            object.__setattr__(new, slot, getattr(self, slot))
        return new

    @classmethod
    def gain(cls, K, *, inputs=None, outputs=None, input_units=None, output_units=None,
             name: str = "gain", metadata=None) -> System:
        """Static gain ``y = K u`` (no states).

        Examples
        --------
        >>> from masst import System
        >>> System.gain(0.9, inputs=["stick"], outputs=["theta_0"]).D
        array([[0.9]])
        """
        K = np.atleast_2d(np.asarray(K, dtype=float))
        p, m = K.shape
        return cls(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((p, 0)), K, inputs=inputs,
                   outputs=outputs, input_units=input_units, output_units=output_units,
                   name=name, metadata=metadata)

    @classmethod
    def from_transfer_function(cls, num, den, *, inputs=None, outputs=None, input_units=None,
                               output_units=None, name: str = "tf", metadata=None) -> System:
        """SISO system from polynomial coefficients (highest power first).

        Realised in controllable canonical form through :func:`scipy.signal.tf2ss`
        (balanced by :func:`scipy.linalg.matrix_balance` is not applied: low-order
        blocks only, where the canonical form is accurate).

        Examples
        --------
        >>> from masst import System
        >>> h = System.from_transfer_function([4.02, 555.4], [1, 13.31, 555.4],
        ...                                   inputs=["a_seat"], outputs=["a_hand"])
        >>> float(h.dc_gain()[0, 0])
        1.0
        """
        import scipy.signal

        num = np.atleast_1d(np.asarray(num, dtype=float))
        den = np.atleast_1d(np.asarray(den, dtype=float))
        if num.ndim != 1 or den.ndim != 1:
            raise DimensionError("from_transfer_function: num and den must be 1-D coefficient arrays")
        for label, coeffs in (("num", num), ("den", den)):
            check_finite(coeffs, label, f"from_transfer_function ({name!r})", kind="coefficients")
        if den.size == 0 or den[0] == 0:
            raise ValidationError("from_transfer_function: leading denominator coefficient must be non-zero")
        if np.trim_zeros(num, "f").size > den.size:
            raise ValidationError("from_transfer_function: improper transfer function (deg num > deg den)")
        A, B, C, D = scipy.signal.tf2ss(num, den)
        if A.size == 0:
            A = np.zeros((0, 0))
            B = np.zeros((0, 1))
            C = np.zeros((1, 0))
        return cls(A, B, C, D, inputs=inputs, outputs=outputs, input_units=input_units,
                   output_units=output_units, name=name, metadata=metadata)

    @classmethod
    def from_zpk(cls, zeros, poles, gain, *, inputs=None, outputs=None, input_units=None,
                 output_units=None, name: str = "zpk", metadata=None) -> System:
        """SISO system ``k prod(s - z) / prod(s - p)`` realised as a cascade of
        real first- and second-order sections (no polynomial expansion).

        Complex zeros and poles must come in conjugate pairs.

        Examples
        --------
        >>> import numpy as np
        >>> from masst import System
        >>> h = System.from_zpk([], [-1.0, -2.0], 2.0, inputs=["u"], outputs=["y"])
        >>> float(h.dc_gain()[0, 0])
        1.0
        """
        from ._zpk import zpk_realization

        A, B, C, D = zpk_realization(zeros, poles, gain)
        return cls(A, B, C, D, inputs=inputs, outputs=outputs, input_units=input_units,
                   output_units=output_units, name=name, metadata=metadata)

    # -- python-control --------------------------------------------------------
    @classmethod
    def from_control(cls, ss, *, name: str | None = None, input_units=None, output_units=None,
                     metadata=None) -> System:
        """Convert a python-control ``StateSpace`` (names kept).

        Raises
        ------
        ValidationError
            For a discrete-time system.
        """
        import control

        if not isinstance(ss, control.StateSpace):
            try:
                ss = control.ss(ss)
            except Exception as exc:  # python-control raises several types here
                raise ValidationError(f"cannot convert {type(ss).__name__} to a state space: {exc}") from None
        if ss.dt not in (0, None):
            raise ValidationError(f"only continuous-time systems are supported, found dt={ss.dt}")
        nm = name if name is not None else str(ss.name)
        if "." in nm or not nm:
            nm = nm.replace(".", "_") or "sys"
        return cls(ss.A, ss.B, ss.C, ss.D, inputs=list(ss.input_labels),
                   outputs=list(ss.output_labels), states=list(ss.state_labels),
                   input_units=input_units, output_units=output_units, name=nm,
                   metadata=metadata)

    def to_control(self):
        """Return a python-control ``StateSpace`` with the same names.

        Units and metadata have no place in python-control and are not carried.
        """
        import control

        return control.ss(np.array(self._A), np.array(self._B), np.array(self._C),
                          np.array(self._D), inputs=list(self._inputs),
                          outputs=list(self._outputs), states=list(self._states),
                          name=self._name)

    # -- selection -------------------------------------------------------------
    def input_index(self, names: str | int | Sequence[str | int]) -> list[int]:
        """Indices of the named inputs (ints pass through)."""
        return _indices(names, self._inputs, "input", self._name)

    def output_index(self, names: str | int | Sequence[str | int]) -> list[int]:
        """Indices of the named outputs (ints pass through)."""
        return _indices(names, self._outputs, "output", self._name)

    def select(self, outputs=None, inputs=None) -> System:
        """Subsystem with the given outputs and inputs (names or indices, in that order).

        ``None`` keeps all. States are kept unchanged (no minimal realisation).

        Examples
        --------
        >>> from masst import System
        >>> g = System.gain([[1.0, 2.0], [3.0, 4.0]], inputs=["a", "b"], outputs=["y", "z"])
        >>> g.select(outputs=["z"], inputs=["b", "a"]).D
        array([[4., 3.]])
        """
        oi = list(range(self.n_outputs)) if outputs is None else self.output_index(outputs)
        ii = list(range(self.n_inputs)) if inputs is None else self.input_index(inputs)
        if len(set(oi)) == len(oi) and len(set(ii)) == len(ii):
            # a part of this (checked) system: finite, unique names, units canonical. The
            # copies are those the constructor would make of the same selections
            new = self._derived()
            for slot, value in (("_B", self._B[:, ii]), ("_C", self._C[oi, :]),
                                ("_D", self._D[np.ix_(oi, ii)])):
                value = np.array(value, dtype=float, copy=True)
                value.setflags(write=False)
                object.__setattr__(new, slot, value)
            for slot, names, idx in (("_inputs", self._inputs, ii),
                                     ("_outputs", self._outputs, oi),
                                     ("_input_units", self._input_units, ii),
                                     ("_output_units", self._output_units, oi)):
                object.__setattr__(new, slot, tuple(names[i] for i in idx))
            return new
        return self.replace(
            B=self._B[:, ii], C=self._C[oi, :], D=self._D[np.ix_(oi, ii)],
            inputs=[self._inputs[i] for i in ii], outputs=[self._outputs[i] for i in oi],
            input_units=[self._input_units[i] for i in ii],
            output_units=[self._output_units[i] for i in oi])

    def __getitem__(self, key) -> System:
        """``sys[outputs, inputs]`` selects by names, indices or slices."""
        if not isinstance(key, tuple) or len(key) != 2:
            raise ValidationError("index a System as sys[outputs, inputs]")
        out, inp = key
        out = None if isinstance(out, slice) and out == slice(None) else out
        inp = None if isinstance(inp, slice) and inp == slice(None) else inp
        if isinstance(out, slice):
            out = list(range(self.n_outputs))[out]
        if isinstance(inp, slice):
            inp = list(range(self.n_inputs))[inp]
        return self.select(outputs=out, inputs=inp)

    def rename(self, *, inputs: Mapping[str, str] | None = None,
               outputs: Mapping[str, str] | None = None, name: str | None = None) -> System:
        """Rename signals with ``{old: new}`` mappings (unknown old names raise)."""
        new_in = list(self._inputs)
        for old, new in (inputs or {}).items():
            new_in[self.input_index(old)[0]] = new
        new_out = list(self._outputs)
        for old, new in (outputs or {}).items():
            new_out[self.output_index(old)[0]] = new
        return self.replace(inputs=new_in, outputs=new_out,
                            name=self._name if name is None else name)

    # -- state coordinates -----------------------------------------------------
    def permute_states(self, order: Sequence[str | int]) -> System:
        """Reorder the states: ``order`` lists every state (name or index) once."""
        idx = _indices(order, self._states, "state", self._name)
        if sorted(idx) != list(range(self.n_states)):
            raise ValidationError(f"system {self._name!r}: permute_states needs each of the "
                                  f"{self.n_states} states exactly once")
        return self.replace(A=self._A[np.ix_(idx, idx)], B=self._B[idx, :], C=self._C[:, idx],
                            states=[self._states[i] for i in idx])

    def transform(self, T, states: Sequence[str] | None = None) -> System:
        """Similarity transform ``x = T z``: ``A' = T^-1 A T``, ``B' = T^-1 B``, ``C' = C T``.

        ``T^-1`` is applied through an LU solve, not formed. New state names
        default to ``z0, z1, ...``.
        """
        T = as_real_matrix(T, "T", (self.n_states, self.n_states), f"system {self._name!r}")
        lu = _lu_or_none(T, rtol=np.finfo(float).eps * self.n_states)
        if lu is None:
            raise ValidationError(f"system {self._name!r}: transformation matrix is singular")
        A = scipy.linalg.lu_solve(lu, self._A @ T)
        B = scipy.linalg.lu_solve(lu, self._B)
        return self.replace(A=A, B=B, C=self._C @ T,
                            states=states if states is not None else
                            [f"z{i}" for i in range(self.n_states)])

    # -- analysis ----------------------------------------------------------------
    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A`` (rad/s), complex array of length n (computed on one BLAS
        thread: the same digits for every thread count, and two OpenBLAS threads made
        the eigenvalues of a 131-state model 30-50 times slower on a loaded machine)."""
        if self.n_states == 0:
            return np.zeros(0, dtype=complex)
        from .blas import single_blas_thread

        with single_blas_thread():
            return scipy.linalg.eigvals(self._A)

    def is_stable(self, tol: float = 0.0, rtol: float = 1e-9) -> bool:
        """True when every pole has ``Re p < -tol - rtol max(1, |p|)`` (strictly stable).

        The relative margin ``rtol`` keeps round-off from deciding: the poles of an
        undamped mode or a rigid-body mode come out of the eigensolver with real
        parts of about ``-1e-16 |p|``, and such a system is not strictly stable.
        Rigid-body modes and integrators (poles at 0) make a system not strictly
        stable; :meth:`unstable_poles` separates those from growing modes.

        Examples
        --------
        >>> from masst import System
        >>> System([[0, 1], [-4.0, 0.0]], [[0], [1]], [[1, 0]], [[0]]).is_stable()  # undamped
        False
        >>> System([[0, 1], [-4.0, -0.4]], [[0], [1]], [[1, 0]], [[0]]).is_stable()
        True
        """
        p = self.poles()
        return bool(np.all(p.real < -tol - rtol * np.maximum(1.0, np.abs(p))))

    def unstable_poles(self, rtol: float = 1e-9) -> np.ndarray:
        """Poles of growing modes: ``Re(p) > rtol * max(1, |p|)`` (rad/s), largest real part first.

        Unstable components are allowed (a rotor in ground resonance, negative
        damping): :meth:`masst.Assembly.build` records them in the
        model's metadata and ``masst validate`` lists them. Poles at 0 (rigid-body
        modes, integrators) and round-off around them are not counted: also a pole
        whose rounding bound holds the origin (:mod:`masst.core.eigen_bounds`).

        Examples
        --------
        >>> from masst import System
        >>> neg = System([[0, 1], [-4.0, 0.2]], [[0], [1]], [[1, 0]], [[0]])   # damping -0.05
        >>> neg.unstable_poles().real.round(3)
        array([0.1, 0.1])
        >>> System([[0.0]], [[1.0]], [[1.0]], [[0.0]]).unstable_poles().size   # an integrator
        0
        """
        p = self.poles()
        p = p[p.real > rtol * np.maximum(1.0, np.abs(p))]
        if p.size:   # a rigid-body pair split by rounding around 0 is not growing
            from .eigen_bounds import at_origin

            p = p[~at_origin(self._A, p)]
        return p[np.argsort(-p.real, kind="stable")]

    def dc_gain(self) -> np.ndarray:
        """Static gain ``D - C A^-1 B`` (p, m), real; all ``inf`` where ``A`` is singular.

        Where ``A`` is singular (rigid-body modes, integrators) every entry is
        ``inf``, as python-control's ``dcgain`` gives; use
        :func:`masst.frequency_response` at a small frequency for the finite limits
        (an acceleration per force of a free mass, say).
        """
        if self.n_states == 0:
            return np.array(self._D)
        A, B, C = self._balanced()
        lu = _lu_or_none(A)
        if lu is not None:
            return self._D - C @ scipy.linalg.lu_solve(lu, B)
        return np.full((self.n_outputs, self.n_inputs), np.inf)

    def _balanced(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``D^-1 A D, D^-1 B, C D`` with the diagonal balancing of ``A`` (same transfer
        function, better scaled: singularity tests then do not depend on state units)."""
        _, (scale, _) = scipy.linalg.matrix_balance(self._A, permute=False, separate=True)
        return (self._A * scale[None, :] / scale[:, None], self._B / scale[:, None],
                self._C * scale[None, :])

    def evaluate(self, s: complex, singular: str = "raise") -> np.ndarray:
        """Transfer matrix ``C (sI - A)^-1 B + D`` at one complex ``s`` (rad/s), (p, m).

        A dense complex solve: the reference evaluation used in tests. Use
        :func:`masst.frequency_response` for sweeps.

        Parameters
        ----------
        s : complex
            Laplace variable.
        singular : {"raise", "inf"}
            What to do when ``s`` is a pole: raise ``ValidationError`` or
            return inf entries.
        """
        if singular not in ("raise", "inf"):
            raise ValidationError(f"system {self._name!r}: singular must be 'raise' or 'inf', "
                                  f"found {singular!r}")
        if not np.isfinite(complex(s)):
            raise NonFiniteError(f"system {self._name!r}: evaluate needs a finite s, found {s}")
        n = self.n_states
        if n == 0:
            return self._D.astype(complex)
        A, B, C = self._balanced()
        lu = _lu_or_none(s * np.eye(n) - A)
        if lu is None:
            if singular == "inf":
                out = np.full((self.n_outputs, self.n_inputs), np.inf, dtype=complex)
                return out
            raise ValidationError(f"system {self._name!r}: s = {s} is a pole")
        X = scipy.linalg.lu_solve(lu, B.astype(complex))
        return C @ X + self._D

    # -- display -----------------------------------------------------------------
    def __repr__(self) -> str:
        def short(names):
            names = list(names)
            return repr(names if len(names) <= 6 else names[:5] + ["..."])
        return (f"System(name={self._name!r}, n_states={self.n_states}, "
                f"inputs={short(self._inputs)}, outputs={short(self._outputs)})")

    def __eq__(self, other) -> bool:
        if not isinstance(other, System):
            return NotImplemented
        return (self._name == other._name and self._inputs == other._inputs
                and self._outputs == other._outputs and self._states == other._states
                and self._input_units == other._input_units
                and self._output_units == other._output_units
                and all(np.array_equal(a, b) for a, b in zip(
                    (self._A, self._B, self._C, self._D),
                    (other._A, other._B, other._C, other._D), strict=True))
                and dict(self._metadata) == dict(other._metadata))

    __hash__ = None  # type: ignore[assignment]


def _lu_or_none(M: np.ndarray, rtol: float = 1e-14):
    """LU factors of ``M``, or None when ``M`` is numerically singular.

    Singular means a reciprocal condition number (LAPACK ``gecon``, 1-norm)
    below ``rtol``: a scale-free test, so badly scaled but regular matrices
    (states in Pa next to states in m) are not mistaken for singular ones.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
        lu = scipy.linalg.lu_factor(M, check_finite=False)
    if not np.all(np.isfinite(lu[0])) or np.any(np.diag(lu[0]) == 0):
        return None
    (gecon,) = scipy.linalg.lapack.get_lapack_funcs(("gecon",), (lu[0],))
    anorm = np.abs(M).sum(axis=0).max()
    rcond, info = gecon(lu[0], anorm, norm="1")
    if info != 0 or rcond < rtol:
        return None
    return lu


def _indices(names, known: tuple[str, ...], kind: str, owner: str) -> list[int]:
    if isinstance(names, (str, int, np.integer)):
        names = [names]
    lookup = {nm: i for i, nm in enumerate(known)}
    out = []
    for nm in names:
        if isinstance(nm, (int, np.integer)):
            if not -len(known) <= nm < len(known):
                raise DimensionError(f"system {owner!r}: {kind} index {nm} out of range "
                                     f"(there are {len(known)} {kind}s)")
            out.append(int(nm) % len(known))
        elif nm in lookup:
            out.append(lookup[nm])
        else:
            raise unknown_name(kind, nm, known, where=f"system {owner!r}")
    return out


def unstable_warning(model: System) -> str | None:
    """One sentence saying that ``model`` is unstable (and why it matters); None if stable.

    Examples
    --------
    >>> print(unstable_warning(System.from_transfer_function([1.0], [1.0, -2.0])))
    the assembled model is unstable: 1 pole with positive real part, up to +2 rad/s; ...
    >>> unstable_warning(System.from_transfer_function([1.0], [1.0, 2.0])) is None
    True
    """
    growing = model.unstable_poles()
    if not growing.size:
        return None
    comps = sorted(model.metadata.get("unstable_components", {}) or {})
    where = f" (unstable components: {', '.join(comps)})" if comps else ""
    return (f"the assembled model is unstable: {growing.size} pole{'s' if growing.size > 1 else ''}"
            f" with positive real part, up to {growing.real.max():+.4g} rad/s{where}; its "
            f"frequency responses and indices are not the steady state of a vibration (an "
            f"unstable model's response grows without bound in time)")
