"""Modes of the assembled model, each with the component that dominates it.

The report lists the modes up to 1.2 times the sweep's upper frequency.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.blas import single_blas_thread
from ..core.system import System, unstable_warning

__all__ = ["ModeRow", "modes_table", "pole_vectors", "run", "lines", "write_csv", "write_h5", "html",
           "unstable_warning"]



@dataclass(frozen=True)
class ModeRow:
    """One mode of an assembled model (a pole of the upper half plane, or a real pole).

    Attributes
    ----------
    freq_hz : float
        ``|p| / 2 pi`` (Hz).
    damping_ratio : float
        ``-Re p / |p|`` (1 for a stable real pole).
    pole : complex
    dominant : str
        Component with the largest participation.
    share : float
        Its share of the participation (0..1).
    multiplicity : int
        Number of equal poles merged in this row (identical one-way blocks
        give repeated poles whose eigenvectors are arbitrary within their
        eigenspace: their participation is summed).
    oscillatory : bool
        False for real poles.
    motion : str
        Kind of motion by participation (:mod:`masst.mode_labels`): collective,
        cyclic (progressive/regressive) or differential rotor coordinates, airframe
        modes with their labels, rigid-body motion.
    """

    freq_hz: float
    damping_ratio: float
    pole: complex
    dominant: str
    share: float
    multiplicity: int = 1
    oscillatory: bool = True
    motion: str = ""


def modes_table(model: System, f_max_hz: float | None = None, *,
                bands=None) -> list[ModeRow]:
    """Modes of the assembled model with the component that dominates each.

    Dominance is measured by participation factors ``p_ki = |w_ik v_ki|`` (left
    and right eigenvectors, ``w_k^T v_k = 1``), which do not depend on the
    units or scaling of the states, summed over each component's states. State
    names are ``block.state``; the mechanical block's are ``mech.component.coord``.
    One row per complex-conjugate pair (the upper one) and per real pole.

    ``bands``, a sequence of ``(lo, hi)`` in Hz, keeps only the rows whose
    frequency lies in one of the closed intervals, and works out the eigenvectors of
    those rows only: the eigenvalues from the real Schur form of the balanced ``A``
    (:func:`masst.sweep.plan.schur_poles`: left behind by the model's sweep, else
    computed), then each kept pole's right and left vectors by inverse iteration on one
    LU of ``A - p I``. Those rows equal the
    whole table's to the accuracy of the eigenproblem (both are backward stable: the
    poles agree within their condition times ``n eps ||A||``, the shares within the
    vectors' sensitivity). A repeated pole kept, or a vector that does not converge,
    takes the whole eigenproblem instead.
    """
    import scipy.linalg

    if model.n_states == 0:
        return []
    # one BLAS thread: on a busy machine the eigenvectors of ~130 states took 0.5 s on
    # two contending OpenBLAS threads against ~25 ms on one, and the table's bits then
    # do not depend on the thread count (as the build and the sweep)
    if bands is not None:
        from ..sweep.plan import schur_poles

        rows = _rows(model, schur_poles(model.A), None, None, f_max_hz, bands)
        if rows is not None:
            return rows
    with single_blas_thread():
        lam, W, V = scipy.linalg.eig(model.A, left=True, right=True)
    return _rows(model, lam, W, V, f_max_hz, bands)


def _rows(model: System, lam, W, V, f_max_hz, bands) -> list[ModeRow] | None:
    """The table's rows from the poles ``lam`` and their left and right vectors ``W, V``
    (columns; None: the kept rows' vectors by inverse iteration, and None returned
    when that does not apply)."""
    owners = []
    for st in model.states:
        parts = st.split(".")
        owners.append(parts[1] if parts[0] == "mech" and len(parts) > 2 else parts[0])
    owner_names = sorted(set(owners))
    index = np.array([owner_names.index(o) for o in owners])
    keep = [k for k, p in enumerate(lam) if p.imag >= -1e-9 * max(1.0, abs(p))
            and (f_max_hz is None or abs(p) / (2 * np.pi) <= f_max_hz)]
    # group repeated poles (relative distance 1e-7) and sum their participation
    groups: list[list[int]] = []
    for k in sorted(keep, key=lambda k: (abs(lam[k]), lam[k].imag)):
        if groups and abs(lam[k] - lam[groups[-1][0]]) <= 1e-7 * max(1.0, abs(lam[k])):
            groups[-1].append(k)
        else:
            groups.append([k])
    if bands is not None:   # the rows' freq_hz, as below
        groups = [g for g in groups
                  if any(lo <= float(abs(lam[g[0]]) / (2 * np.pi)) <= hi for lo, hi in bands)]
    if V is None:
        if any(len(g) > 1 for g in groups):
            return None   # a repeated pole: its eigenspace needs the whole problem
        vectors = {}
        for g in groups:
            pair = pole_vectors(model.A, lam[g[0]])
            if pair is None:
                return None
            vectors[g[0]] = pair
    from ..mode_labels import motion_label, state_kinds

    comp_meta = dict(model.metadata.get("components") or {})
    kinds = state_kinds(model.states, comp_meta)
    flight = any("aero_ref_point" in (m or {}) for m in comp_meta.values())
    rows = []
    for g in groups:
        p = lam[g[0]]
        if V is None:
            w, v = vectors[g[0]]
            part, right = np.abs(np.conj(w) * v), v
        else:
            part, right = sum(np.abs(np.conj(W[:, k]) * V[:, k]) for k in g), V[:, g[0]]
        motion = motion_label(kinds, model.states, part, right, flight_dynamics=flight)
        share = np.bincount(index, weights=part, minlength=len(owner_names))
        total = share.sum()
        share = share / total if total > 0 else share
        j = int(np.argmax(share))
        zeta = -p.real / abs(p) if abs(p) > 0 else 0.0
        osc = bool(p.imag > 1e-9 * max(1.0, abs(p)))
        rows.append(ModeRow(float(abs(p) / (2 * np.pi)), float(zeta), complex(p), owner_names[j],
                            float(share[j]), len(g), osc, motion))
    rows.sort(key=lambda r: r.freq_hz)
    return rows


def pole_vectors(A: np.ndarray, pole: complex, steps: int = 3):
    """Right and left eigenvectors ``(w, v)`` of ``A`` at the computed eigenvalue ``pole``
    by inverse iteration (unit 2-norm), or None when they do not converge.

    One LU of ``A - pole I`` (partial pivoting) serves both: ``v`` solves it, ``w`` its
    conjugate transpose. Converged means the backward-error bound of a computed
    eigenpair: ``||A x - pole x|| <= n eps ||A||_1`` for both vectors (then each is
    an exact eigenvector of a matrix within that distance of ``A``, as LAPACK's).

    Examples
    --------
    >>> A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    >>> lam = np.linalg.eigvals(A)
    >>> w, v = pole_vectors(A, lam[0])
    >>> bool(np.allclose(A @ v, lam[0] * v) and np.allclose(w.conj() @ A, lam[0] * w.conj()))
    True
    """
    import scipy.linalg

    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    anorm = float(np.abs(A).sum(axis=0).max(initial=0.0))
    tol = n * np.finfo(float).eps * max(anorm, np.finfo(float).tiny)
    M = A.astype(complex)
    M[np.diag_indices(n)] -= pole
    getrf, getrs = scipy.linalg.lapack.zgetrf, scipy.linalg.lapack.zgetrs
    with single_blas_thread(), np.errstate(all="ignore"):
        lu, piv, info = getrf(M)
        if info < 0:                               # pragma: no cover - LAPACK argument error
            raise RuntimeError(f"zgetrf failed with info={info}")
        # an exactly zero pivot: the pole moved off by the bound (it stays an eigenvalue
        # of a matrix that close to A)
        diag = np.diag_indices(n)
        lu[diag] = np.where(lu[diag] == 0, tol, lu[diag])
        out = []
        for trans in (0, 2):
            x = np.ones(n, dtype=complex)
            for _ in range(steps):
                x, info = getrs(lu, piv, x, trans=trans)
                norm = np.linalg.norm(x)
                if info != 0 or not np.isfinite(norm) or norm == 0:
                    return None
                x = x / norm
                r = (A @ x - pole * x) if trans == 0 else (A.T @ x - np.conj(pole) * x)
                if np.linalg.norm(r) <= tol:
                    break
            else:
                return None
            out.append(x)
    v, w = out
    return w, v


def run(asm, model: System, parameters=None) -> tuple[ModeRow, ...]:
    """The modes up to 1.2 times the sweep's upper frequency."""
    return tuple(modes_table(model, f_max_hz=1.2 * asm.analysis.sweep.f_max_hz))


def _kind(m: ModeRow) -> str:
    return ("oscillatory" if m.oscillatory else "real") + (f" x{m.multiplicity}"
                                                          if m.multiplicity > 1 else "")


def lines(modes, asm) -> list[str]:
    """One line per mode: frequency, damping, kind, dominant component and its share."""
    out = [f"{'#':>3s} {'f (Hz)':>10s} {'damping %':>10s}  {'kind':14s} dominant (share)"]
    for i, m in enumerate(modes):
        out.append(f"{i + 1:3d} {m.freq_hz:10.3f} {100 * m.damping_ratio:10.2f}  {_kind(m):14s} "
                   f"{m.dominant} ({m.share:.2f}) {m.motion}")
    return out


def write_csv(modes, folder) -> list[str]:
    """``modes.csv``."""
    from ..io.tables import save_table_csv

    save_table_csv([
        ("freq_hz", np.array([m.freq_hz for m in modes])),
        ("damping_ratio", np.array([m.damping_ratio for m in modes])),
        ("dominant_component", np.array([m.dominant for m in modes])),
        ("share", np.array([m.share for m in modes])),
        ("multiplicity", np.array([m.multiplicity for m in modes])),
        ("oscillatory", np.array([m.oscillatory for m in modes])),
        ("motion", np.array([m.motion for m in modes]))],
        folder / "modes.csv", ["modes of the assembled model"], kind="modes")
    return ["modes.csv"]


def write_h5(modes, group) -> None:
    """``modes/{freq_hz,damping_ratio,dominant}``."""
    group["modes/freq_hz"] = np.array([m.freq_hz for m in modes])
    group["modes/damping_ratio"] = np.array([m.damping_ratio for m in modes])
    group["modes/dominant"] = np.array([m.dominant for m in modes], dtype="S")


def html(modes, asm) -> str:
    """The section: one table row per mode."""
    from ..report.html import table

    return "\n".join([
        "<h2>Modes of the assembled model</h2>",
        "<p>Dominant component by participation factors (share of the mode), and the kind "
        "of motion: rotor collective, cyclic (whirl direction) or differential coordinates, "
        "airframe modes with their labels.</p>",
        table(["#", "frequency (Hz)", "damping (%)", "kind", "dominant component", "share",
               "motion (participation)"], [
            (i + 1, f"{m.freq_hz:.3f}", f"{100 * m.damping_ratio:.2f}", _kind(m), m.dominant,
             f"{m.share:.2f}", m.motion) for i, m in enumerate(modes)])])
