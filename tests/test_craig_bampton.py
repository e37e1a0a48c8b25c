"""Tests of masst.parts.craig_bampton (Craig-Bampton reduction and its import)."""

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse
from error_bounds import EPS, assert_within

import masst
from masst.errors import DimensionError, MatrixPropertyError, NameLookupError, ValidationError
from masst.parts.beam_fe import BeamSection, beam_model
from masst.parts.craig_bampton import CraigBamptonModel, craig_bampton

E, RHO, A, IY = 7.0e10, 2700.0, 1e-3, 1e-6
SEC = BeamSection(E=E, G=2.6e10, A=A, Iy=IY, Iz=4 * IY, J=2e-6, mass_per_length=RHO * A)
LENGTH = 2.0
# free-free Euler-Bernoulli roots (Blevins table 8-1)
BETA_L = np.array([4.730040745, 7.853204624, 10.995607838])
COMPS = ("x", "y", "z", "rx", "ry", "rz")


def beam(lo, hi, n_total):
    nodes = {f"n{i}": (LENGTH * i / n_total, 0.0, 0.0) for i in range(lo, hi + 1)}
    return beam_model(nodes, [(f"n{i}", f"n{i + 1}", SEC) for i in range(lo, hi)])


def lateral_modes(f, V, dofs, count=3):
    """Indices of the first elastic modes bending in the Iy plane (global y motion)."""
    amp = {c: np.abs(V[[i for i, d in enumerate(dofs) if d.endswith("." + c)]]).max(axis=0)
           for c in ("x", "y", "z", "rx")}
    return [j for j in range(len(f)) if f[j] > 1.0
            and amp["y"][j] > 10 * max(amp["x"][j], amp["z"][j], amp["rx"][j])][:count]


def coupled_halves(n_total, n_modes):
    mid = n_total // 2
    bnd = [f"n{mid}.{c}" for c in COMPS]
    parts = []
    for nm, (lo, hi) in (("left", (0, mid)), ("right", (mid, n_total))):
        fe = beam(lo, hi, n_total)
        cb = craig_bampton(fe.M, fe.K, bnd, n_modes, dofs=fe.dofs, nodes=fe.nodes)
        parts.append(cb.to_structure(nm, outputs=[d for d in fe.dofs if d not in bnd]))
    return masst.couple(parts, [(f"left.{d}", f"right.{d}") for d in bnd])


def test_split_free_free_beam_matches_full_model_and_analytic():
    n = 20
    full = beam(0, n, n).to_structure()
    f_full, V_full = full.undamped_modes()
    c = coupled_halves(n, 30)
    f_cb, V_cb = c.undamped_modes()
    # reference 1: the full FE model, first three elastic modes (all kinds)
    rel = np.abs(f_cb[6:9] / f_full[6:9] - 1)
    assert rel.max() < 1e-4, rel          # measured 2.2e-6 with 30 modes per half
    # reference 2: Euler-Bernoulli; discretization error bounded by the h^4 convergence
    # of the full model (f_n - f_exact <= f_n/2 - f_n for a monotone h^4 sequence)
    exact = BETA_L**2 / (2 * np.pi * LENGTH**2) * np.sqrt(E * IY / (RHO * A))
    coarse = beam(0, n // 2, n // 2).to_structure()
    f_c, V_c = coarse.undamped_modes()
    lat_full = f_full[lateral_modes(f_full, V_full, full.dofs)]
    lat_coarse = f_c[lateral_modes(f_c, V_c, coarse.dofs)]
    bound = lat_coarse - lat_full
    Phi = c.Phi
    lat_cb = f_cb[lateral_modes(f_cb, Phi @ V_cb, c.dofs)]
    assert np.all(lat_full >= exact) and np.all(lat_full - exact <= bound)
    assert np.all(np.abs(lat_cb - exact) <= bound + 1e-4 * lat_full)


def test_cantilever_with_all_interior_modes_is_exact():
    n = 8
    fe = beam(0, n, n)
    root = [f"n0.{c}" for c in COMPS]
    ni = fe.n_dof - 6
    cb = craig_bampton(fe.M.toarray(), fe.K.toarray(), root, ni, dofs=fe.dofs)
    # T is square and invertible: clamped (eta block) and free-free spectra are exact
    # tolerances: residual bounds (eigenvalue_error_bounds) of each side's eigenpairs in
    # the FE pencil itself; the CB pairs are mapped back by T, so the rounding of forming
    # T^T K T is inside their residuals (simple, well separated modes: paired by order)
    K, M = fe.K.toarray(), fe.M.toarray()
    w_clamped, V_c = scipy.linalg.eigh(K[6:, 6:], M[6:, 6:])
    lam_cb = (2 * np.pi * cb.freq_hz) ** 2
    Phi = cb.T[6:, 6:]                      # the fixed-interface modes on the interior DOFs
    d_clamped = (eigenvalue_error_bounds(K[6:, 6:], M[6:, 6:], V_c, w_clamped)
                 + eigenvalue_error_bounds(K[6:, 6:], M[6:, 6:], Phi, lam_cb))
    assert_within(lam_cb, w_clamped, d_clamped + 4 * EPS * lam_cb, "clamped eigenvalues")
    w_full, V_f = scipy.linalg.eigh(K, M)
    w_cb, V_cb = scipy.linalg.eigh(cb.K, cb.M)
    d_cb = (eigenvalue_error_bounds(K, M, V_f, w_full)
            + eigenvalue_error_bounds(K, M, cb.T @ V_cb, w_cb))
    assert_within(w_cb[6:], w_full[6:], d_cb[6:], "CB vs full eigenvalues")
    # the full-order transformation reproduces the FE matrices: T^-T M_cb T^-1 = M, to the
    # rounding of the products and the inverse (c n eps cond(T)^2 |M|)
    Ti = np.linalg.inv(cb.T)
    d_m = 10 * fe.n_dof * EPS * np.linalg.cond(cb.T) ** 2 * np.linalg.norm(M, 2)
    assert_within(Ti.T @ cb.M @ Ti, M, d_m, "T^-T M_cb T^-1")


def test_truncation_error_decreases_monotonically():
    # cantilever on a base spring-mass; Rayleigh-Ritz on nested subspaces: each
    # frequency error is non-increasing as fixed-interface modes are added
    n = 12
    fe = beam(0, n, n)
    root = [f"n0.{c}" for c in COMPS]
    base = masst.Structure(np.eye(6) * 5.0, np.zeros((6, 6)), np.eye(6) * 2e6, dofs=root,
                           name="base")
    Kf = fe.K.toarray()
    Mf = fe.M.toarray()
    Kf[:6, :6] += np.eye(6) * 2e6
    Mf[:6, :6] += np.eye(6) * 5.0
    w_exact = scipy.linalg.eigh(Kf, Mf, eigvals_only=True)[:6]
    errors = []
    for k in (2, 4, 8, 16, 32, 72):
        cb = craig_bampton(fe.M, fe.K, root, k, dofs=fe.dofs).to_structure("beam")
        s = masst.couple([base, cb], [(f"base.{d}", f"beam.{d}") for d in root])
        w = scipy.linalg.eigh(s.K, s.M, eigvals_only=True)[:6]
        errors.append(w / w_exact - 1)
    errors = np.array(errors)
    assert np.all(errors >= -1e-8)                      # upper bounds (round-off 2e-10)
    assert np.all(np.diff(errors, axis=0) <= 1e-8)      # monotone
    assert np.abs(errors[-1]).max() < 1e-8              # k = all 72 interior modes: exact
    assert errors[0].max() > 1e-3                       # and truncation did matter


def eigenvalue_error_bounds(K, M, phi, lam):
    """Rigorous bounds on |lambda_true - lam| for approximate eigenpairs of (K, M).

    For an approximate pair of the symmetric-definite pencil, some eigenvalue lies
    within ``||K x - lam M x||_{M^-1} / ||x||_M`` of ``lam`` (residual bound; Parlett,
    *The Symmetric Eigenvalue Problem*, SIAM 1998, ch. 15). The residual is formed in
    floating point: its rounding is bounded elementwise by ``gamma_m (|K||x| + lam
    |M||x|)`` (Higham, *Accuracy and Stability of Numerical Algorithms*, 2002, 3.5),
    ``m`` the most non-zeros in a row, taken to the M^-1 norm with ``lambda_min(M)``.
    """
    eps = np.finfo(float).eps
    R = K @ phi - (M @ phi) * lam
    cho = scipy.linalg.cho_factor(M)
    r_norm = np.sqrt(np.einsum("ij,ij->j", R, scipy.linalg.cho_solve(cho, R)))
    x_norm = np.sqrt(np.einsum("ij,ij->j", phi, M @ phi))
    m = max(int((K != 0).sum(axis=1).max()), int((M != 0).sum(axis=1).max()))
    gamma = m * eps / (1 - m * eps)
    rounding = gamma * (np.abs(K) @ np.abs(phi) + lam * (np.abs(M) @ np.abs(phi)))
    floor = np.linalg.norm(rounding, axis=0) / np.sqrt(scipy.linalg.eigvalsh(M).min())
    return (r_norm + floor) / x_norm


def test_sparse_and_dense_paths_agree():
    n = 20
    fe = beam(0, n, n)
    bnd = [f"n0.{c}" for c in COMPS] + [f"n{n}.{c}" for c in COMPS]
    sp = craig_bampton(fe.M, fe.K, bnd, 12, dofs=fe.dofs)
    de = craig_bampton(fe.M.toarray(), fe.K.toarray(), bnd, 12, dofs=fe.dofs)
    assert sp.metadata["path"] == "sparse" and de.metadata["path"] == "dense"
    # ARPACK (shift-invert) and LAPACK agree within the sum of their eigenvalue error
    # bounds (the modes are simple and well separated, so the pairing is by order);
    # a machine-printed rtol was 1e-10, and LAPACK alone is ~2e-10 off on some CPUs
    K, M = fe.K.toarray(), fe.M.toarray()
    inner = [k for k, d in enumerate(fe.dofs) if d not in bnd]
    Kii, Mii = K[np.ix_(inner, inner)], M[np.ix_(inner, inner)]
    lam_sp, lam_de = (2 * np.pi * sp.freq_hz) ** 2, (2 * np.pi * de.freq_hz) ** 2
    tol = eigenvalue_error_bounds(Kii, Mii, sp.T[inner, 12:], lam_sp) + \
        eigenvalue_error_bounds(Kii, Mii, de.T[inner, 12:], lam_de)
    assert np.all(np.abs(lam_sp - lam_de) <= tol), (np.abs(lam_sp - lam_de), tol)
    assert np.all(tol < 1e-8 * lam_de)  # the bounds themselves are tight: a real check
    np.testing.assert_allclose(sp.T, de.T, rtol=0, atol=1e-8 * np.abs(de.T).max())
    np.testing.assert_allclose(sp.M, de.M, rtol=0, atol=1e-9 * np.abs(de.M).max())
    np.testing.assert_allclose(sp.K, de.K, rtol=0, atol=1e-9 * np.abs(de.K).max())
    # the CB form itself: unit modal mass, diagonal modal stiffness
    nb = 12
    np.testing.assert_allclose(sp.M[nb:, nb:], np.eye(12), atol=1e-10)
    np.testing.assert_allclose(sp.K[nb:, nb:], np.diag((2 * np.pi * sp.freq_hz) ** 2),
                               atol=1e-7 * sp.K[nb:, nb:].max())


def test_damping_and_structure_view():
    fe = beam(0, 6, 6)
    root = [f"n0.{c}" for c in COMPS]
    cb = craig_bampton(fe.M, fe.K, root, 3, dofs=fe.dofs, damping=0.02, nodes=fe.nodes)
    w = 2 * np.pi * cb.freq_hz
    np.testing.assert_allclose(np.diag(cb.C)[6:], 2 * 0.02 * w, rtol=4 * EPS)   # 2 zeta w
    assert np.all(cb.C[:6] == 0)
    s = cb.to_structure("beam", outputs=["n6.z"])
    assert s.dofs == tuple(root) + ("n6.z",)
    assert s.coords == tuple(root) + ("eta1", "eta2", "eta3")
    np.testing.assert_array_equal(s.Phi[:6], np.eye(9)[:6])
    np.testing.assert_array_equal(s.Phi[6], cb.T[fe.dofs.index("n6.z")])
    assert set(s.nodes) == {"n0", "n6"}


def test_recovered_response_matches_full_model():
    # all interior modes: the driving-point and transfer FRFs equal the full model's
    # (independent reference: direct dense solve of the full FE model)
    fe = beam(0, 4, 4)
    bnd = [f"n0.{c}" for c in COMPS]
    cb = craig_bampton(fe.M, fe.K, bnd, fe.n_dof - 6, dofs=fe.dofs)
    s = cb.to_structure("beam", outputs=["n4.z"])
    omega = 2 * np.pi * 37.0
    H_cb = np.linalg.solve(s.K - omega**2 * s.M, s.Phi.T[:, [6]])   # unit force at n4.z
    u_cb = (s.Phi @ H_cb)[[2, 6], 0]                                  # n0.z and n4.z
    Kd = fe.K.toarray() - omega**2 * fe.M.toarray()
    f = np.zeros(fe.n_dof)
    f[fe.dofs.index("n4.z")] = 1.0
    u = np.linalg.solve(Kd, f)
    # two backward-stable solves: c n eps cond |u| each (the CB one in T's coordinates,
    # whose forming adds |T|^2 times the FE matrices' rounding)
    Kc = s.K - omega**2 * s.M
    t2 = np.linalg.norm(cb.T, 2) ** 2
    d_full = 10 * fe.n_dof * EPS * np.linalg.cond(Kd) * np.linalg.norm(u)
    d_cb = (10 * fe.n_dof * EPS * np.linalg.cond(Kc) * t2 * np.linalg.norm(H_cb)
            * np.linalg.norm(s.Phi, 2))
    assert_within(u_cb, u[[fe.dofs.index("n0.z"), fe.dofs.index("n4.z")]], d_full + d_cb,
                  "recovered response")


def test_import_reduced_model_in_any_order():
    fe = beam(0, 6, 6)
    bnd = [f"n0.{c}" for c in COMPS]
    cb = craig_bampton(fe.M, fe.K, bnd, 5, dofs=fe.dofs, nodes=fe.nodes)
    perm = np.r_[6:11, 0:6]  # modes first, as another code might store them
    imp = CraigBamptonModel.from_matrices(cb.M[np.ix_(perm, perm)], cb.K[np.ix_(perm, perm)],
                                          bnd, boundary_index=range(5, 11), damping=0.01,
                                          nodes=fe.nodes, metadata={"code": "test"})
    np.testing.assert_array_equal(imp.M, cb.M)
    np.testing.assert_array_equal(imp.K, cb.K)
    # reference: the reduction's own fixed-interface frequencies
    # the imported fixed-interface frequencies read the reduced interior block (T^T K T,
    # diagonal to rounding): its unit vectors' residual bound there, and the reduction's
    # modes' residual bound in the FE interior pencil
    K, M = fe.K.toarray(), fe.M.toarray()
    inner = [k for k, d in enumerate(fe.dofs) if d not in bnd]
    lam_imp, lam_cb = (2 * np.pi * imp.freq_hz) ** 2, (2 * np.pi * cb.freq_hz) ** 2
    d_lam = (eigenvalue_error_bounds(cb.K[6:, 6:], cb.M[6:, 6:], np.eye(5), lam_imp)
             + eigenvalue_error_bounds(K[np.ix_(inner, inner)], M[np.ix_(inner, inner)],
                                       cb.T[inner, 6:], lam_cb))
    rel = d_lam / lam_cb / 2 + 4 * EPS           # f = sqrt(lam) / 2 pi halves the relative error
    assert_within(imp.freq_hz, cb.freq_hz, rel * cb.freq_hz, "imported frequencies")
    assert_within(np.diag(imp.C)[6:], 2 * 0.01 * 2 * np.pi * cb.freq_hz,
                  (rel + 8 * EPS) * 2 * 0.01 * 2 * np.pi * cb.freq_hz, "imported damping")
    assert imp.T is None and imp.metadata["code"] == "test"
    with pytest.raises(ValidationError, match="has no T"):
        imp.to_structure("x", outputs=["n3.z"])


def test_errors():
    fe = beam(0, 4, 4)
    M, K = fe.M.toarray(), fe.K.toarray()
    with pytest.raises(ValidationError, match="boundary set is empty"):
        craig_bampton(M, K, [], 2, dofs=fe.dofs)
    with pytest.raises(NameLookupError, match="unknown DOF 'n0.w'"):
        craig_bampton(M, K, ["n0.w"], 2, dofs=fe.dofs)
    with pytest.raises(ValidationError, match="needs dofs="):
        craig_bampton(M, K, ["n0.z"], 2)
    with pytest.raises(ValidationError, match="repeated"):
        craig_bampton(M, K, [0, 0], 2)
    with pytest.raises(ValidationError, match="indices must lie in"):
        craig_bampton(M, K, [99], 2)
    with pytest.raises(ValidationError, match="n_modes must be an integer in 0..24"):
        craig_bampton(M, K, [f"n0.{c}" for c in COMPS], 25, dofs=fe.dofs)
    with pytest.raises(ValidationError, match="damping must be"):
        craig_bampton(M, K, [f"n0.{c}" for c in COMPS], 2, dofs=fe.dofs, damping=[0.1])
    with pytest.raises(DimensionError, match="3 DOF labels for 30"):
        craig_bampton(M, K, [0], 2, dofs=["a.x", "b.x", "c.x"])
    with pytest.raises(DimensionError, match="must be square"):
        craig_bampton(M[:, :4], K, [0], 2)
    # a single boundary DOF leaves the free beam's interior with rigid modes
    for mats in ((M, K), (fe.M, fe.K)):
        with pytest.raises(MatrixPropertyError, match="does not restrain every rigid-body"):
            craig_bampton(*mats, ["n0.z"], 2, dofs=fe.dofs)
    cb = craig_bampton(M, K, [f"n0.{c}" for c in COMPS], 2, dofs=fe.dofs)
    with pytest.raises(NameLookupError, match="unknown DOF 'n9.z'"):
        cb.to_structure("b", outputs=["n9.z"])
    with pytest.raises(ValidationError, match="boundary_index must be"):
        CraigBamptonModel.from_matrices(cb.M, cb.K, ["n0.x"], boundary_index=[20])
    with pytest.raises(DimensionError, match="must be square"):
        CraigBamptonModel.from_matrices(cb.M[:3], cb.K, ["n0.x"])
    with pytest.raises(DimensionError, match="fixed-interface modes but"):
        CraigBamptonModel(M=cb.M, K=cb.K, C=cb.C, boundary=cb.boundary, freq_hz=[1.0],
                          damping_ratio=[0.0])


def test_modal_body_coupled_with_cb_component_equals_full_model():
    # attachment coupling: a free-free modal body (complete modal basis of beam n0..n6) carries a
    # CB component (beam n6..n10, all interior modes) at n6; reference: the full FE beam
    from masst.parts.modal import ModalData

    n = 10
    body_fe, tail_fe = beam(0, 6, n), beam(6, n, n)
    f, V = body_fe.to_structure().undamped_modes()
    body = ModalData(np.where(f < 1e-3, 0.0, f), V, body_fe.dofs, nodes=body_fe.nodes)
    body = body.to_structure("body", damping=0.0)
    att = [f"n6.{c}" for c in COMPS]
    tail = craig_bampton(tail_fe.M, tail_fe.K, att, tail_fe.n_dof - 6, dofs=tail_fe.dofs)
    s = masst.couple([body, tail.to_structure("tail")], [(f"body.{d}", f"tail.{d}") for d in att])
    w = scipy.linalg.eigh(s.K, s.M, eigvals_only=True)
    full = beam(0, n, n)
    w_full = scipy.linalg.eigh(full.K.toarray(), full.M.toarray(), eigvals_only=True)
    np.testing.assert_allclose(w[6:], w_full[6:], rtol=1e-8)
    assert s.n_coords == full.n_dof
