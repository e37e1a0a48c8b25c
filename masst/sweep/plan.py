"""Prepared sweeps: pick the algorithm, decompose once, evaluate many times.

Glossary
--------
n, m, p, N
    States, inputs, outputs, frequencies.
method
    ``"eig"`` (pole-residue sum, O(n p m) per frequency), ``"schur"``
    (real Schur back substitution, O(n^2 m)), ``"eig+schur"`` (a small
    clustered Schur block plus the pole-residue sum), ``"hessenberg"``
    (Hessenberg LU, O(n^2 min(p, m))), ``"modal2"`` (decoupled second-order
    modes of ``A = [[0, I], [-X, -Y]]``, O(n p m)), ``"direct"`` (one LU of
    ``sI - A`` per frequency, O(n^3)), ``"static"`` (no states).
"""

from __future__ import annotations

import contextlib
import threading
import weakref

import numpy as np
import scipy.linalg

from ..core.blas import single_blas_thread
from ..core.frequency_grid import frequency_grid
from ..core.system import System
from ..errors import DimensionError, NonFiniteError, ValidationError
from . import _factors, _modal2, _split
from .result import FrequencyResponse

__all__ = ["SweepPlan", "prepare", "schur_poles", "METHODS", "EIG_COND_MAX"]

#: Methods accepted by :func:`prepare` and :func:`masst.sweep.frequency_response`.
METHODS = ("auto", "eig", "schur", "hessenberg", "modal2", "direct")
#: Largest eigenvector condition number for which ``"auto"`` uses the
#: pole-residue sum; its error grows like ``eps * cond(V)``.
EIG_COND_MAX = 1e5
#: Relative size of ``Psi^-1 Y Psi`` off its diagonal below which damping is
#: taken as modal (about a hundred round-offs of the transformation).
MODAL_COUPLING_TOL = 1e-12
AT_POLE = ("inf", "raise")
_PARALLEL_WORK = 1e7
# BLAS runs on one thread (single_blas_thread) during the kernels: they run on numba
# threads, and spinning idle OpenBLAS threads take cores from them (the real Schur
# decomposition of 800 states took 5-20 s multi-threaded on a shared 2-core machine,
# 0.3-0.9 s single-threaded); the result then does not depend on the BLAS threads

# cost model, seconds per unit measured on the 2-core AVX-512 machine (single BLAS thread,
# numba on 2 threads, n = 100..800); only the ratios matter
_COST_SCHUR = 9e-10        # * n^3: real Schur form and the triangular eigenvectors
_COST_HESS = 3.5e-10       # * n^3: Hessenberg reduction with Q
_COST_HESS_FREQ = 9e-10    # * n^2 (1 + min(p, m)) / 2 per frequency
_COST_SCHUR_FREQ = 3e-10   # * n^2 m per frequency (Schur back substitution)
_COST_EIG_FREQ = 8e-10     # * n p m per frequency (pole-residue sum)


class SweepPlan:
    """A system decomposed once for repeated frequency sweeps.

    Build it with :func:`prepare`. :meth:`evaluate` reuses the decomposition
    of ``A``; ``B``, ``C`` and ``D`` may be replaced per call (design variants,
    other outputs) at the cost of O(n^2 (m + p)) projections.

    Attributes
    ----------
    system : System
        The (selected) system the plan was made for.
    method : str
        Path used: ``"eig"``, ``"eig+schur"``, ``"schur"``, ``"hessenberg"``,
        ``"modal2"``, ``"direct"``, ``"structure-modal"`` or ``"static"``.
    reason : str
        Why this path was chosen (the figures that decided it).
    """

    __slots__ = ("_system", "_factors", "_method", "_reason")

    def __init__(self, system: System, factors, method: str, reason: str):
        self._system = system
        self._factors = factors
        self._method = method
        self._reason = reason

    system = property(lambda self: self._system, doc="The system of the plan.")
    method = property(lambda self: self._method, doc="Algorithm used by evaluate().")
    reason = property(lambda self: self._reason, doc="Why the algorithm was chosen.")

    @property
    def description(self) -> str:
        """``"<method> (<reason>)"``, as stored in ``FrequencyResponse.method``."""
        return f"{self._method} ({self._reason})" if self._reason else self._method

    def __repr__(self) -> str:
        return f"SweepPlan(system={self._system.name!r}, method={self.description!r})"

    def evaluate(self, freq_hz, *, B=None, C=None, D=None, at_pole: str = "inf",
                 system_name: str | None = None) -> FrequencyResponse:
        """Frequency response at ``freq_hz``, optionally with other ``B, C, D``.

        Parameters
        ----------
        freq_hz : array_like, shape (nf,)
            Finite, non-negative frequencies in Hz (any order).
        B, C, D : array_like, optional
            Replacements of shapes (n, m), (p, n), (p, m) in the system's own
            state coordinates; the signal names and units stay those of the plan.
        at_pole : {"inf", "raise"}
            At a frequency where ``sI - A`` is singular (omega = 0 with
            rigid-body modes or integrators, an undamped mode hit exactly):
            ``"inf"`` puts ``inf`` in the unbounded entries and marks the
            frequency in ``at_pole``; ``"raise"`` raises ``ValidationError``.
        system_name : str, optional
            Name recorded in the result (default the plan's system name).

        Returns
        -------
        FrequencyResponse

        Raises
        ------
        ValidationError, NonFiniteError, DimensionError
            For invalid frequencies or matrices, or a pole hit with
            ``at_pole="raise"``.
        """
        sys = self._system
        name = sys.name if system_name is None else system_name
        f = check_freq(freq_hz, name)
        if at_pole not in AT_POLE:
            raise ValidationError(f"at_pole must be one of {AT_POLE}, found {at_pole!r}")
        n, m, p = sys.n_states, sys.n_inputs, sys.n_outputs
        B = sys.B if B is None else _matrix(B, "B", (n, m), name)
        C = sys.C if C is None else _matrix(C, "C", (p, n), name)
        D = sys.D if D is None else _matrix(D, "D", (p, m), name)
        s = 2j * np.pi * f
        work = f.size * n * (p * m + n)
        # one BLAS thread for every evaluation: a few frequencies are mostly the
        # projections C Q and Q^T B, far too small to share (spinning OpenBLAS threads made
        # them 30 ms instead of 0.1 ms on a busy machine), and their rounding then does not
        # depend on the thread count
        with single_blas_thread(), kernel_threads(work):
            resp, mask = self._factors.evaluate(B, C, D, s)
        if np.any(mask):
            hits = f[mask]
            if at_pole == "raise":
                shown = ", ".join(f"{x:g}" for x in hits[:5]) + (", ..." if hits.size > 5 else "")
                raise ValidationError(
                    f"system {name!r}: frequencies {shown} Hz are poles (sI - A singular: "
                    f"rigid-body modes or integrators at 0 Hz, or an undamped mode hit "
                    f"exactly); pass at_pole='inf' to get inf there")
            if self._factors.kind != "modal2":
                resp[:, :, mask] = np.inf
        desc = self.description
        if np.any(mask):
            desc += f"; {int(mask.sum())} frequencies at a pole set to inf"
        return FrequencyResponse(f, resp, sys.inputs, sys.outputs, sys.input_units,
                                 sys.output_units, desc, name, mask)


@contextlib.contextmanager
def kernel_threads(work: float):
    """Run the numba kernels on one thread when ``work`` is too small to share.

    Waking the thread pool costs more than ~1e7 multiply-adds save, and far
    more when the cores are busy (2.7-12 ms instead of 1 ms for 50 states).
    ``numba.set_num_threads`` is per calling thread and restored on exit.
    """
    if work >= _PARALLEL_WORK:
        yield
        return
    import numba

    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(old)


def check_freq(freq_hz, owner: str) -> np.ndarray:
    """Validated 1-D float copy of ``freq_hz`` (:func:`masst.core.frequency_grid.frequency_grid`)."""
    return frequency_grid(freq_hz, f"system {owner!r}")


def _matrix(X, label: str, shape: tuple[int, int], owner: str) -> np.ndarray:
    try:
        X = np.array(X, dtype=float)
    except (TypeError, ValueError):
        raise ValidationError(f"system {owner!r}: {label} must be a real matrix") from None
    if X.shape != shape:
        raise DimensionError(f"system {owner!r}: {label} has shape {X.shape} but should be "
                             f"{shape}")
    if not np.all(np.isfinite(X)):
        raise NonFiniteError(f"system {owner!r}: {label} has non-finite entries")
    return X


def prepare(system: System, method: str = "auto", *, inputs=None, outputs=None,
            n_freq: int | None = None) -> SweepPlan:
    """Decompose ``system.A`` for fast sweeps and choose the algorithm.

    Parameters
    ----------
    system : System
        The model.
    method : {"auto", "eig", "schur", "hessenberg", "modal2", "direct"}
        ``"auto"`` picks, in this order: ``"modal2"`` when ``A`` has the exact
        first-order form of a structure, ``[[0, I], [-X, -Y]]``, and ``Y`` is
        diagonal in the modes of ``X``; ``"hessenberg"`` when the cost model
        says that few frequencies (``n_freq``) do not repay a Schur
        decomposition; otherwise the real Schur form, followed by
        ``"eig+schur"`` when clustered eigenvalues (rigid-body modes, Jordan
        blocks, repeated modes) split off into a small Schur block and the rest
        has eigenvector condition ``<= EIG_COND_MAX``, by ``"eig"`` when there
        is no cluster and the condition holds for the whole, and by ``"schur"``
        otherwise. A named method is used as asked (``"modal2"`` raises when
        not applicable); ``"direct"`` (an LU of ``sI - A`` per frequency, no
        decomposition of ``A``) is never picked by ``"auto"``: it pays for one to
        three frequencies, as at the N_b/rev points of a rotor-speed band.
    inputs, outputs : sequence of str, optional
        Signals to keep (default all), see :meth:`System.select`.
    n_freq : int, optional
        Expected number of frequencies per sweep, for the cost model
        (default: many, which rules out ``"hessenberg"``).

    Returns
    -------
    SweepPlan

    Raises
    ------
    ValidationError
        Unknown method; ``"modal2"`` for a system without that structure.
    NameLookupError
        Unknown signal names.

    Examples
    --------
    >>> import numpy as np
    >>> from masst import System
    >>> from masst.sweep import prepare
    >>> osc = System([[0, 1], [-400.0, -2.0]], [[0], [1]], [[1, 0]], [[0]],
    ...              inputs=["f"], outputs=["x"], name="osc")
    >>> plan = prepare(osc)
    >>> plan.method
    'modal2'
    >>> fr = plan.evaluate([0.0], C=[[2.0, 0.0]])
    >>> round(float(fr.response[0, 0, 0].real), 12)
    0.005
    """
    if not isinstance(system, System):
        raise ValidationError(f"prepare needs a masst.System, found {type(system).__name__}")
    if method not in METHODS:
        raise ValidationError(f"system {system.name!r}: method must be one of {METHODS}, found "
                              f"{method!r}")
    A = system.A   # the model's own A: a selection of its signals has the same one
    if inputs is not None or outputs is not None:
        system = system.select(outputs=outputs, inputs=inputs)
    n, m, p = system.n_states, system.n_inputs, system.n_outputs
    if n == 0:
        return SweepPlan(system, _factors.StaticFactors(m, p), "static", "no states")
    with single_blas_thread(n >= 64), kernel_threads(n ** 3 / 6):
        return _choose(system, method, n_freq, A)


_HESSENBERG: dict = {}   # id(A) -> (weak reference to A, its HessenbergFactors)
_HESSENBERG_LOCK = threading.Lock()
_HESSENBERG_KEPT = 16
_HESSENBERG_MAX_STATES = 256   # at most ~2 MB a form


def _hessenberg_factors(A: np.ndarray) -> _factors.HessenbergFactors:
    """The balanced Hessenberg form of the (read-only) state matrix ``A``, made once.

    A few-frequency evaluation is mostly this decomposition, and several come to the
    same model: the N_b/rev evaluations per unit input and under the hub loads at
    each rotor speed of the operating band select other inputs of one model. The form
    is kept while ``A`` lives (the last few matrices of up to a few hundred states); it
    is the same computation on the same matrix, so the responses are those of a fresh
    decomposition, bit for bit.
    """
    key = id(A)
    with _HESSENBERG_LOCK:
        hit = _HESSENBERG.pop(key, None)
        if hit is not None and hit[0]() is A:
            _HESSENBERG[key] = hit   # the most recent last
            return hit[1]
    fac = _factors.HessenbergFactors(_factors.Balanced(np.asarray(A)))
    if A.flags.writeable or A.shape[0] > _HESSENBERG_MAX_STATES:
        return fac   # a matrix that may still change, or a large one, is not kept

    def forget(ref, key=key):
        with _HESSENBERG_LOCK:
            if _HESSENBERG.get(key, (None,))[0] is ref:
                del _HESSENBERG[key]

    with _HESSENBERG_LOCK:
        _HESSENBERG[key] = (weakref.ref(A, forget), fac)
        while len(_HESSENBERG) > _HESSENBERG_KEPT:
            del _HESSENBERG[next(iter(_HESSENBERG))]
    return fac


_POLES: dict = {}   # id(A) -> (weak reference to A, its eigenvalues from the Schur form)
_POLES_LOCK = threading.Lock()
# a few kB each: more than the models a batch task sweeps before it computes their indices
_POLES_KEPT = 256


def schur_poles(A: np.ndarray) -> np.ndarray:
    """Eigenvalues of the state matrix ``A`` from the real Schur form of its balanced
    matrix (LAPACK dgebal then dgees), as the sweep's Schur paths compute them.

    A sweep that took one of those paths on this (read-only) ``A`` left them behind: the
    same computation on the same matrix, so the numbers are those of a fresh one, bit
    for bit, and after the sweep of a model its poles cost nothing (the mode table of
    the operating band asks for them). Kept while ``A`` lives (the last 256 matrices).

    Examples
    --------
    >>> A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    >>> np.sort_complex(schur_poles(A)).round(6).tolist()
    [(-0.2-1.989975j), (-0.2+1.989975j)]
    """
    A = np.asarray(A)
    with _POLES_LOCK:
        hit = _POLES.get(id(A))
        if hit is not None and hit[0]() is A:
            return hit[1].copy()
    with single_blas_thread(A.shape[0] >= 64):   # as prepare
        T, _ = _factors.real_schur(_factors.Balanced(A))
    lam = _factors.schur_eigenvalues(T)
    _remember_poles(A, lam)
    return lam.copy()


def _remember_poles(A: np.ndarray, lam: np.ndarray) -> None:
    if A.flags.writeable:
        return   # a matrix that may still change is not kept
    key = id(A)

    def forget(ref, key=key):
        with _POLES_LOCK:
            if _POLES.get(key, (None,))[0] is ref:
                del _POLES[key]

    with _POLES_LOCK:
        _POLES.pop(key, None)
        _POLES[key] = (weakref.ref(A, forget), np.array(lam))
        while len(_POLES) > _POLES_KEPT:
            del _POLES[next(iter(_POLES))]


def _choose(system: System, method: str, n_freq: int | None, A_own=None) -> SweepPlan:
    n, m, p = system.n_states, system.n_inputs, system.n_outputs
    A = np.asarray(system.A)
    if method in ("auto", "modal2"):
        fac, why = second_order_factors(A)
        if fac is not None:
            return SweepPlan(system, fac, "modal2", why)
        if method == "modal2":
            raise ValidationError(f"system {system.name!r}: method 'modal2' not applicable: {why}")
    own = A if A_own is None else A_own
    if method == "hessenberg":
        return SweepPlan(system, _hessenberg_factors(own), "hessenberg", "requested")
    if method == "direct":
        return SweepPlan(system, _factors.DirectFactors(_factors.Balanced(A)), "direct",
                         "requested")
    if method == "auto" and n_freq is not None:
        nf = int(n_freq)
        q = min(p, m)
        cost_h = _COST_HESS * n ** 3 + nf * _COST_HESS_FREQ * n * n * (1 + q) / 2
        cost_s = _COST_SCHUR * n ** 3 + nf * min(_COST_SCHUR_FREQ * n * n * m,
                                                 _COST_EIG_FREQ * n * p * m)
        if cost_h < cost_s:
            return SweepPlan(system, _hessenberg_factors(own), "hessenberg",
                             f"cost model: {nf} frequencies for {n} states, "
                             f"{cost_h:.2g} < {cost_s:.2g}")
    bal = _factors.Balanced(A)
    T, Z = _factors.real_schur(bal)
    _remember_poles(own, _factors.schur_eigenvalues(T))   # the mode table's (schur_poles)

    def whole(part, kind):
        return _factors.FirstOrderFactors(bal, [part], kind)

    if method == "schur":
        return SweepPlan(system, whole(_factors.SchurPart(T, Z, Z.T), "schur"), "schur",
                         "requested")
    sel = _split.clustered(T, bal.anorm) if method == "auto" else np.zeros(n, bool)
    if np.any(sel) and sel.sum() < n:
        parts = _split.split(T, Z, sel)
        if parts is not None:
            Tc, Rc, Lc, Tr, Rr, Lr, ymax = parts
            eig = _factors.EigPart(Tr, Rr, Lr)
            if eig.cond <= EIG_COND_MAX:
                k = Tc.shape[0]
                fac = _factors.FirstOrderFactors(bal, [_factors.SchurPart(Tc, Rc, Lc), eig],
                                                 "eig+schur")
                return SweepPlan(system, fac, "eig+schur", (
                    f"{k} clustered eigenvalues (rigid-body, repeated) by Schur, {n - k} by "
                    f"eig: eigenvector condition {eig.cond:.2g} <= {EIG_COND_MAX:.0e}, "
                    f"decoupling |Y| {ymax:.2g}"))
    eig = _factors.EigPart(T, Z, Z.T)
    if method == "eig":
        return SweepPlan(system, whole(eig, "eig"), "eig",
                         f"requested, eigenvector condition {eig.cond:.2g}")
    if eig.cond <= EIG_COND_MAX:
        return SweepPlan(system, whole(eig, "eig"), "eig",
                         f"eigenvector condition {eig.cond:.2g} <= {EIG_COND_MAX:.0e}")
    return SweepPlan(system, whole(_factors.SchurPart(T, Z, Z.T), "schur"), "schur",
                     f"eigenvector condition {eig.cond:.2g} > {EIG_COND_MAX:.0e}")


def second_order_factors(A: np.ndarray):
    """``Modal2Factors`` for ``A = [[0, I], [-X, -Y]]`` with modal ``Y``, else ``(None, why)``."""
    n = A.shape[0]
    h = n // 2
    if n % 2 or not (np.all(A[:h, :h] == 0) and np.array_equal(A[:h, h:], np.eye(h))):
        return None, "A is not of the form [[0, I], [-X, -Y]]"
    X = -A[h:, :h]
    Y = -A[h:, h:]
    w, V = scipy.linalg.eig(X, check_finite=False)
    wmax = max(np.abs(w).max(), 1.0)
    if np.abs(w.imag).max() > 1e-9 * wmax or np.abs(V.imag).max() > 0:
        return None, "X has complex eigenvalues (not a symmetric-definite structure)"
    w2 = w.real
    V = np.ascontiguousarray(V.real)
    lu = scipy.linalg.lu_factor(V, check_finite=False)
    rcond = scipy.linalg.lapack.dgecon(lu[0], np.abs(V).sum(axis=0).max(), norm="1")[0]
    if rcond < 1e-8:
        return None, f"mode shapes of X ill-conditioned (condition {1 / max(rcond, 1e-300):.2g})"
    G = scipy.linalg.lu_solve(lu, Y @ V, check_finite=False)
    g = np.diag(G).copy()
    off = np.abs(G - np.diag(g)).max(initial=0.0)
    gscale = max(np.abs(G).max(initial=0.0), np.finfo(float).tiny)
    if off > MODAL_COUPLING_TOL * gscale:
        return None, f"damping couples the modes (off-diagonal {off / gscale:.2g} relative)"
    fac = _modal2.Modal2Factors(w2, g, V, lambda X_: scipy.linalg.lu_solve(lu, X_),
                                pole_tol=h * _factors.EPS / rcond)
    return fac, (f"A = [[0, I], [-X, -Y]], Y diagonal in the {h} modes of X "
                 f"(coupling {off / gscale:.1g}, mode-shape condition {1 / rcond:.2g})")
