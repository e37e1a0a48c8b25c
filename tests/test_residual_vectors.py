"""Residual vectors: a truncated cantilever converges to the full FE model."""

import numpy as np
import pytest
import scipy.linalg
from error_bounds import C_LAPACK, EPS, gamma

from masst.parts.beam_fe import BeamSection, beam_model
from masst.parts.residual import convergence_study, residual_vectors


@pytest.fixture(scope="module")
def cantilever():
    sec = BeamSection(E=7e10, G=2.7e10, A=1e-3, Iy=2e-6, Iz=5e-6, J=3e-6, mass_per_length=2.7)
    nodes = {f"n{i}": (0.25 * i, 0.0, 0.0) for i in range(17)}
    fe = beam_model(nodes, [(f"n{i}", f"n{i + 1}", sec) for i in range(16)],
                    point_masses={"n16": (1.5, 1e-3, 1e-3, 1e-3)})
    free = [i for i, d in enumerate(fe.dofs) if not d.startswith("n0.")]
    M = fe.M.toarray()[np.ix_(free, free)]
    K = fe.K.toarray()[np.ix_(free, free)]
    return M, K, [fe.dofs[i] for i in free]


LOADS = ["n16.z", "n8.y", "n12.rx"]
RESP = ["n16.z", "n16.y", "n4.z"]


def test_static_and_2x_last_mode_converge(cantilever):
    M, K, dofs = cantilever
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
    f_star = 2 * np.sqrt(w2[3]) / (2 * np.pi)  # twice the last mode of the 4-mode set
    sizes = [4, 6, 8, 16, 24]
    st = convergence_study(M, K, dofs, LOADS, RESP, [0.0, f_star], sizes, damping=0.02)
    assert st.n_residual.tolist() == [5] * len(sizes)  # distinct load/response DOFs
    # the error falls with the number of modes, with or without residual vectors
    for err in (st.error[:, 0], st.error[:, 1], st.error_residual[1:, 1]):
        assert all(b <= a for a, b in zip(err, err[1:], strict=False)) and err[-1] < 0.01 * err[0]
    # with residual vectors the static response is exact to the solve's round-off
    # (condition number of K times eps); without them it is not
    bound = 10 * np.linalg.cond(K) * np.finfo(float).eps
    assert st.error_residual[:, 0].max() < bound
    assert st.error[:, 0].min() > 1e3 * max(st.error_residual[:, 0].max(), 1e-16)
    # above the kept modes the residual vectors help once no residual "mode" (their
    # frequencies are not physical) sits next to f_star: from 6 kept modes on
    assert all(r < 0.05 * e for r, e in zip(st.error_residual[1:, 1], st.error[1:, 1],
                                            strict=True))
    from masst.report.plots import convergence_figure

    # the figure of the study: one modes-only and one residual line per frequency
    assert convergence_figure(st, ["static", "2 x f4"])[:8] == b"\x89PNG\r\n\x1a\n"


def test_residual_modes_are_orthogonal_and_static_exact(cantilever):
    M, K, dofs = cantilever
    w2, V = scipy.linalg.eigh(K, M)
    P, f = V[:, :5], np.sqrt(w2[:5]) / (2 * np.pi)
    psi, fr = residual_vectors(M, K, P, f, LOADS, dofs)
    A = np.hstack([P, psi])
    n = len(dofs)
    # backward-stable eigensolves and orthogonalisation: A is exact for X + dX with
    # |dX|_2 <= c n eps |X|_2, seen through columns a_i, a_j; the product adds gamma_n
    norms = np.linalg.norm(A, axis=0)
    for X, target in ((M, np.eye(A.shape[1])), (K, None)):
        XA = A.T @ X @ A
        target = np.diag(np.diag(XA)) if target is None else target
        bound = (C_LAPACK * n * EPS * np.linalg.norm(X, 2) * np.outer(norms, norms)
                 + gamma(n) * (np.abs(A).T @ np.abs(X) @ np.abs(A)))
        assert np.all(np.abs(XA - target) <= bound)
    assert np.all(fr > f[-1])  # residual modes sit above the kept ones
    # static response to a tip load from the augmented set = K^-1 F
    j = dofs.index("n16.z")
    Fz = np.zeros(len(dofs))
    Fz[j] = 1.0
    x = np.linalg.solve(K, Fz)
    xa = A @ ((A.T @ Fz) / np.concatenate([(2 * np.pi * f) ** 2, (2 * np.pi * fr) ** 2]))
    # two solves with K (x here, K^-1 F inside psi): c eps cond(K) |x| each; the modal
    # sum adds gamma_n of its absolute terms
    lam = np.concatenate([(2 * np.pi * f) ** 2, (2 * np.pi * fr) ** 2])
    bound = (2 * C_LAPACK * np.linalg.cond(K) * EPS * np.linalg.norm(x)
             + gamma(len(dofs) + 2) * (np.abs(A) @ (np.abs(A.T @ Fz) / lam)))
    assert np.all(np.abs(xa - x) <= bound)


def test_free_free_inertia_relief():
    # free-free beam: residuals with inertia relief, static elastic response exact
    sec = BeamSection(E=7e10, G=2.7e10, A=1e-3, Iy=2e-6, Iz=5e-6, J=3e-6, mass_per_length=2.7)
    nodes = {f"n{i}": (0.5 * i, 0.0, 0.0) for i in range(9)}
    fe = beam_model(nodes, [(f"n{i}", f"n{i + 1}", sec) for i in range(8)])
    st = convergence_study(fe.M, fe.K, fe.dofs, ["n4.z", "n0.y"], ["n8.z", "n8.y"], [0.0],
                           [8, 10, 14])
    # static elastic response through the inertia-relief projection: a backward-stable
    # solve on the elastic part, c n eps times its condition (lambda_max / lambda_7 of K)
    ev = np.linalg.eigvalsh(fe.K.toarray())
    assert st.error_residual[:, 0].max() < C_LAPACK * len(fe.dofs) * EPS * ev[-1] / ev[6]
    assert st.error[:, 0].min() > 1e-3
