"""Tests of masst.parts.interface_reduction (interface modes of coupled CB models)."""

import numpy as np
import pytest
import scipy.linalg
from error_bounds import C_LAPACK, EPS, gamma

import masst
from masst.errors import NameLookupError, ValidationError
from masst.parts.beam_fe import BeamSection, beam_model
from masst.parts.craig_bampton import craig_bampton
from masst.parts.interface_reduction import interface_modes, reduce_interface

SEC = BeamSection(E=7e10, G=2.6e10, A=1e-3, Iy=1e-6, Iz=4e-6, J=2e-6, mass_per_length=2.7)
COMPS = ("x", "y", "z", "rx", "ry", "rz")


def three_segment_beam():
    """A free beam in three CB segments; the two joints are the interface (12 coords)."""
    n = 12
    cuts = (0, 4, 8, 12)
    parts = []
    for s, (lo, hi) in enumerate(zip(cuts[:-1], cuts[1:], strict=True)):
        nodes = {f"n{i}": (0.25 * i, 0.0, 0.0) for i in range(lo, hi + 1)}
        fe = beam_model(nodes, [(f"n{i}", f"n{i + 1}", SEC) for i in range(lo, hi)])
        bnd = [f"n{j}.{c}" for j in (lo, hi) if j not in (0, n) for c in COMPS]
        parts.append(craig_bampton(fe.M, fe.K, bnd, 8, dofs=fe.dofs).to_structure(f"s{s}"))
    conns = [(f"s0.n4.{c}", f"s1.n4.{c}") for c in COMPS] + \
        [(f"s1.n8.{c}", f"s2.n8.{c}") for c in COMPS]
    coupled = masst.couple(parts, conns)
    iface = [f"s0.n4.{c}" for c in COMPS] + [f"s1.n8.{c}" for c in COMPS]
    return coupled, iface


def basis(s, iface, r, n_modes):
    """The reduction's T (interface modes at the interface, identity elsewhere)."""
    _, V = interface_modes(s, iface)
    T = np.zeros((len(s.coords), len(r.coords)))
    T[np.ix_([s.coords.index(c) for c in iface], range(n_modes))] = V[:, :n_modes]
    T[[s.coords.index(c) for c in r.coords[n_modes:]], n_modes + np.arange(T.shape[1] - n_modes)] = 1
    return T


def eigh_and_bounds(K, M, K_abs=None, M_abs=None):
    """Eigenvalues of the definite pencil (K, M) and first-order bounds, dlam = x^T (dK -
    lam dM) x with x^T M x = 1: c n eps (|K| + |lam| |M|) |x|^2 (backward-stable eigh),
    plus gamma_n (| |T|^T |K| |T| | + |lam| ...) |x|^2 where K = T^T K0 T was formed."""
    n = K.shape[0]
    w, X = scipy.linalg.eigh(K, M)
    x2 = np.sum(X**2, axis=0)
    b = C_LAPACK * n * EPS * (np.linalg.norm(K, 2) + np.abs(w) * np.linalg.norm(M, 2)) * x2
    if K_abs is not None:
        b += gamma(K_abs.shape[0]) * (np.linalg.norm(K_abs, 2)
                                      + np.abs(w) * np.linalg.norm(M_abs, 2)) * x2
    return w, b


def reduced_eigh_and_bounds(s, iface, r, n_modes):
    T = np.abs(basis(s, iface, r, n_modes))
    return eigh_and_bounds(r.K, r.M, T.T @ np.abs(s.K) @ T, T.T @ np.abs(s.M) @ T)


def test_all_interface_modes_is_exact_and_truncation_bounds_from_above():
    s, iface = three_segment_beam()
    w_ref, b_ref = eigh_and_bounds(s.K, s.M)
    f_if, _ = interface_modes(s, iface)
    assert np.count_nonzero(f_if == 0.0) == 6      # free assembly: 6 rigid interface modes
    full = reduce_interface(s, iface, len(iface))
    # an exact congruence: only the two eigensolves and forming T^T K T, T^T M T differ
    w_full, b_full = reduced_eigh_and_bounds(s, iface, full, len(iface))
    assert np.all(np.abs(w_full[6:] - w_ref[6:]) <= b_full[6:] + b_ref[6:])
    # Rayleigh-Ritz on nested subspaces: frequencies only rise, errors shrink as modes are added
    # (exact values: errs >= 0 and non-increasing; computed ones within the bounds)
    errs, tol = [], []
    for k in (6, 8, 10, 12):
        r = reduce_interface(s, iface, k)
        w, b = reduced_eigh_and_bounds(s, iface, r, k)
        errs.append(w[6:10] / w_ref[6:10] - 1)
        tol.append((b[6:10] + b_ref[6:10]) / w_ref[6:10] + gamma(2))
    errs, tol = np.array(errs), np.array(tol)
    assert np.all(errs >= -tol) and np.all(np.diff(errs, axis=0) <= tol[1:] + tol[:-1])
    assert errs[0].max() > 1e-4 and np.all(np.abs(errs[-1]) <= tol[-1])


def test_reduced_model_keeps_dofs_and_transforms_phi():
    s, iface = three_segment_beam()
    r = reduce_interface(s, iface, 12, name="beam3")
    assert r.name == "beam3" and r.dofs == s.dofs
    assert r.coords[:2] == ("iface1", "iface2") and r.coords[12:] == tuple(
        c for c in s.coords if c not in iface)
    # same static physical response to a load at a joint (all modes: exact change of basis)
    omega = 2 * np.pi * 50.0
    f = s.Phi[s.dof_index("s1.n4.z")[0]]
    u = s.Phi @ np.linalg.solve(s.K - omega**2 * s.M, f)
    fr = r.Phi[r.dof_index("s1.n4.z")[0]]
    ur = r.Phi @ np.linalg.solve(r.K - omega**2 * r.M, fr)
    # both solves: c n eps cond(Z) |z| (plus forming T^T Z T for the reduced one), read
    # out through |Phi| and |Phi T|
    Z, Zr = s.K - omega**2 * s.M, r.K - omega**2 * r.M
    T = np.abs(basis(s, iface, r, 12))
    n = Z.shape[0]
    z, zr = np.linalg.solve(Z, f), np.linalg.solve(Zr, fr)
    dz = C_LAPACK * n * EPS * np.linalg.cond(Z) * np.linalg.norm(z)
    dzr = ((C_LAPACK * n * EPS + gamma(n) * np.linalg.norm(T.T @ np.abs(Z) @ T, 2)
            / np.linalg.norm(Zr, 2)) * np.linalg.cond(Zr) * np.linalg.norm(zr))
    bound = (np.linalg.norm(s.Phi, 2) * dz + np.linalg.norm(r.Phi, 2) * dzr
             + gamma(n) * (np.abs(s.Phi) @ np.abs(z) + np.abs(r.Phi) @ np.abs(zr)))
    assert np.all(np.abs(ur - u) <= bound)
    assert r.metadata["interface_freq_hz"][:6] == [0.0] * 6


def test_errors():
    s, iface = three_segment_beam()
    with pytest.raises(NameLookupError, match="unknown coordinate 's0.n4.w'"):
        reduce_interface(s, ["s0.n4.w"], 1)
    with pytest.raises(ValidationError, match="n_modes must be in 1..12"):
        reduce_interface(s, iface, 13)
    with pytest.raises(ValidationError, match="distinct and non-empty"):
        reduce_interface(s, [iface[0], iface[0]], 1)
    with pytest.raises(ValidationError, match="expected a Structure"):
        reduce_interface("s", iface, 1)
