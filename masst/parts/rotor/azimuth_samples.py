"""The hover rotor at every azimuth sample at once (the arithmetic of the per-azimuth code).

:func:`~masst.parts.rotor.articulated.articulated_rotor` averages the multiblade
equations over ``n_psi`` azimuth samples of the rotating-frame matrices of ``N``
blades (:func:`~masst.parts.rotor.mbc.average_multiblade`). Stated one azimuth at a
time (:func:`~masst.parts.rotor.blade.blade_matrices`,
:func:`~masst.parts.rotor.elastic_blade.elastic_blade_matrices`,
:func:`~masst.parts.rotor.mbc.to_multiblade`) that is ``n_psi N`` small blade
builds, each mostly Python overhead. Here every blade azimuth ``psi_j + 2 pi k / N``
is one row of a stack and each step is one array operation over the stack:

- what does not depend on the azimuth (inertia, centrifugal stiffness, the mode
  integrals, the aerodynamic weights and the columns of the strip-theory velocity
  matrices that do not involve the hub tilts or in-plane motion) is evaluated once;
- the entries that do (``cos psi``, ``sin psi`` times those terms) are evaluated per
  sample with the same operations in the same order as the per-azimuth code, and
  the matrix products run per sample through the same BLAS calls (a stacked
  ``matmul`` calls the same kernel on every slice).

So the samples, and the averaged model, are the per-azimuth code's bit for bit
(``tests/test_rotor_samples.py`` compares them bitwise over the rotor options).
Hover only: the per-blade matrices depend on the azimuth through ``cos psi`` and
``sin psi`` of the hub couplings alone.
"""

from __future__ import annotations

import functools

import numpy as np

from ...errors import NonFiniteError
from .mbc import _harmonics

__all__ = ["rigid_blade_samples", "elastic_blade_samples", "rotor_samples",
           "multiblade_samples", "blade_azimuths"]


def blade_azimuths(psis: np.ndarray, n_blades: int) -> np.ndarray:
    """Azimuth of blade ``k`` at rotor azimuth ``psi_j``, (n_psi, N): ``psi_j + 2 pi k / N``
    (the offsets evaluated as the per-azimuth assembly evaluates them)."""
    offsets = np.array([2 * np.pi * k / n_blades for k in range(n_blades)])
    return np.ascontiguousarray(psis[:, None] + offsets[None, :])


def _rigid_inertia(blade, omega: float, s: np.ndarray, c: np.ndarray):
    """Stacked 8x8 ``M, C, K`` of :func:`~masst.parts.rotor.blade._full_blade` without
    aerodynamics (its first half, operation for operation)."""
    n = s.shape[0]
    m, S, I, e = blade.mass, blade.first_moment, blade.inertia, blade.hinge_offset
    J1, J2, H = S + e * m, I + 2 * e * S + e * e * m, I + e * S
    W = omega
    M = np.zeros((n, 8, 8))
    M[:, 0, 0] = M[:, 1, 1] = I
    M[:, 0, 4] = S
    M[:, 0, 5], M[:, 0, 6] = H * s, -H * c
    M[:, 1, 2], M[:, 1, 3], M[:, 1, 7] = S * s, -S * c, -H
    M[:, 2, 2] = M[:, 3, 3] = M[:, 4, 4] = m
    M[:, 2, 7], M[:, 3, 7] = -J1 * s, J1 * c
    M[:, 4, 5], M[:, 4, 6] = J1 * s, -J1 * c
    M[:, 5, 5], M[:, 5, 6], M[:, 6, 6], M[:, 7, 7] = J2 * s * s, -J2 * s * c, J2 * c * c, J2
    M = np.triu(M) + np.swapaxes(np.triu(M, 1), 1, 2)
    C = np.zeros((n, 8, 8))
    C[:, 0, 5], C[:, 0, 6] = 2 * W * H * c, 2 * W * H * s
    C[:, 2, 1], C[:, 2, 7] = 2 * W * S * c, -2 * W * J1 * c
    C[:, 3, 1], C[:, 3, 7] = 2 * W * S * s, -2 * W * J1 * s
    C[:, 4, 5], C[:, 4, 6] = 2 * W * J1 * c, 2 * W * J1 * s
    C[:, 5, 5], C[:, 5, 6] = 2 * W * J2 * s * c, 2 * W * J2 * s * s
    C[:, 6, 5], C[:, 6, 6] = -2 * W * J2 * c * c, -2 * W * J2 * s * c
    C[:, 0, 0] += blade.c_flap
    C[:, 1, 1] += blade.c_lag
    W2 = W * W
    K = np.zeros((n, 8, 8))
    K[:, 0, 0] = W2 * H + blade.k_flap
    K[:, 1, 1] = W2 * S * e + blade.k_lag
    K[:, 2, 1], K[:, 2, 7] = -W2 * S * s, W2 * J1 * s
    K[:, 3, 1], K[:, 3, 7] = W2 * S * c, -W2 * J1 * c
    K[:, 4, 5], K[:, 4, 6] = -W2 * J1 * s, W2 * J1 * c
    K[:, 5, 0], K[:, 6, 0] = W2 * H * s, -W2 * H * c
    return M, C, K


def _strip_products(gn, gt, wn, wt):
    """``(gn^T wn) gn + (gt^T wt) gt`` per sample: the per-azimuth code's two products,
    each sample's operands laid out as there (a transposed view times the weights)."""
    an = np.swapaxes(gn, 1, 2) * wn
    at = np.swapaxes(gt, 1, 2) * wt
    return np.matmul(an, gn) + np.matmul(at, gt)


def rigid_blade_samples(blade, *, omega: float, psi: np.ndarray, lock: float, cd0: float,
                        lift_slope: float, tan_d3: float, idx):
    """:func:`~masst.parts.rotor.blade.blade_matrices` at every azimuth of ``psi`` (1-D).

    Returns stacks ``M, C, K`` (k, d, d) and ``b`` (k, d) on the DOFs ``idx`` of
    ``beta, zeta, x, y, z, rx, ry, rz``.
    """
    s, c = np.sin(psi), np.cos(psi)
    M, C, K = _rigid_inertia(blade, omega, s, c)
    n = psi.shape[0]
    bpitch = np.zeros((n, 8))
    if lock > 0:
        e, I = blade.hinge_offset, blade.inertia
        from .blade import _GAUSS

        L = blade.radius - e
        x, w = _GAUSS
        r = 0.5 * L * (x + 1)
        w = 0.5 * L * w
        rho_ac = lock * I / blade.radius ** 4
        rho_cd = rho_ac * cd0 / lift_slope
        rr = e + r
        U = omega * rr
        ng = r.size
        gn = np.zeros((n, ng, 8))
        gt = np.zeros((n, ng, 8))
        gn[:, :, 0], gn[:, :, 4] = r, 1.0
        gn[:, :, 5] = rr * s[:, None]
        gn[:, :, 6] = -rr * c[:, None]
        one = np.ones_like(r)
        gt[:, :, 1] = -r
        gt[:, :, 2] = -s[:, None] * one
        gt[:, :, 3] = c[:, None] * one
        gt[:, :, 7] = rr
        C += _strip_products(gn, gt, w * 0.5 * rho_ac * U, w * rho_cd * U)
        bpitch = np.matmul(np.swapaxes(gn, 1, 2), w * 0.5 * rho_ac * U * U)
        K[:, :, 0] += tan_d3 * bpitch
    ix = np.ix_(range(n), idx, idx)
    return M[ix], C[ix], K[ix], bpitch[:, idx]


def elastic_blade_samples(eb, *, omega: float, psi: np.ndarray, lock: float, cd0: float,
                          lift_slope: float, delta3_deg, lag: bool):
    """:func:`~masst.parts.rotor.elastic_blade.elastic_blade_matrices` at every azimuth of
    ``psi`` (1-D): stacks ``M, C, K`` (k, d, d) and ``b`` (k, d)."""
    b = eb.blade
    tan_d3 = np.tan(np.deg2rad(delta3_deg)) if delta3_deg else 0.0
    s, c = np.sin(psi), np.cos(psi)
    M8, C8, K8 = _rigid_inertia(b, omega, s, c)
    n = psi.shape[0]
    keep = ([1] if lag else []) + list(range(2, 8))
    nm = len(eb.modes)
    d = nm + len(keep)
    M, C, K = np.zeros((n, d, d)), np.zeros((n, d, d)), np.zeros((n, d, d))
    rigid = np.ix_(range(n), keep, keep)
    M[:, nm:, nm:], C[:, nm:, nm:], K[:, nm:, nm:] = M8[rigid], C8[rigid], K8[rigid]
    I = eb.integrals()
    W = omega
    hz = nm + (1 if lag else 0) + 2
    rx, ry = hz + 1, hz + 2
    M[:, :nm, :nm] = I["M"]
    for j, md in enumerate(eb.modes):
        Sj, Hj, mu = I["S"][j], I["H"][j], I["M"][j, j]
        wj = 2 * np.pi * md.freq_hz
        K[:, j, j] = mu * wj * wj
        C[:, j, j] = 2 * md.damping * wj * mu
        M[:, j, hz] = M[:, hz, j] = Sj
        M[:, j, rx] = M[:, rx, j] = Hj * s
        M[:, j, ry] = M[:, ry, j] = -Hj * c
        C[:, j, rx], C[:, j, ry] = 2 * W * Hj * c, 2 * W * Hj * s
        K[:, rx, j], K[:, ry, j] = W * W * Hj * s, -W * W * Hj * c
    bp = np.zeros((n, d))
    if lock > 0:
        e = b.hinge_offset
        x, wq = I["x"], I["wq"]
        rho_ac = lock * b.inertia / b.radius ** 4
        rho_cd = rho_ac * cd0 / lift_slope
        U = W * x
        one = np.ones_like(x)
        ng = x.size
        gn = np.zeros((n, ng, d))
        gt = np.zeros((n, ng, d))
        gn[:, :, :nm] = I["W"].T
        gn[:, :, hz] = one
        gn[:, :, rx] = x * s[:, None]
        gn[:, :, ry] = -x * c[:, None]
        if lag:
            gt[:, :, nm] = -(x - e)
        gt[:, :, hz - 2] = -s[:, None] * one
        gt[:, :, hz - 1] = c[:, None] * one
        gt[:, :, d - 1] = x
        C += _strip_products(gn, gt, wq * 0.5 * rho_ac * U, wq * rho_cd * U)
        lift_pitch = wq * 0.5 * rho_ac * U * U
        gnT = np.swapaxes(gn, 1, 2)
        bp = np.matmul(gnT, lift_pitch)
        for j, md in enumerate(eb.modes):
            K[:, :, j] -= np.matmul(gnT, lift_pitch * I["TH"][j])
            if tan_d3:
                K[:, :, j] += tan_d3 * md.hinge_slope * bp
    return M, C, K, bp


def rotor_samples(blades, *, n_blades: int, per_blade: int, n_hub: int):
    """:func:`~masst.parts.rotor.blade.assemble_blades` at every rotor azimuth.

    ``blades`` are the stacks ``M, C, K`` (n_psi N, d, d) and ``b`` (n_psi N, d) of
    the blades at :func:`blade_azimuths` (row ``j N + k``: blade ``k`` at sample
    ``j``). Returns ``M, C, K`` (n_psi, n, n) and ``B`` (n_psi, n, N); the blades'
    shares of the hub rows are summed in blade order, as there.
    """
    Mb, Cb, Kb, bb = blades
    d = Mb.shape[-1]
    n_psi = Mb.shape[0] // n_blades
    Mb, Cb, Kb = (X.reshape(n_psi, n_blades, d, d) for X in (Mb, Cb, Kb))
    bb = bb.reshape(n_psi, n_blades, d)
    p = per_blade
    n = n_blades * p + n_hub
    M, C, K = np.zeros((n_psi, n, n)), np.zeros((n_psi, n, n)), np.zeros((n_psi, n, n))
    B = np.zeros((n_psi, n, n_blades))
    hub = slice(n_blades * p, n)
    for k in range(n_blades):
        # blade k's own rows and the hub rows, as slices (each entry gets the same
        # additions in the same blade order as an indexed add over those rows)
        own = slice(k * p, (k + 1) * p)
        for X, Xb in ((M, Mb), (C, Cb), (K, Kb)):
            X[:, own, own] += Xb[:, k, :p, :p]
            X[:, own, hub] += Xb[:, k, :p, p:]
            X[:, hub, own] += Xb[:, k, p:, :p]
            X[:, hub, hub] += Xb[:, k, p:, p:]
        B[:, own, k] += bb[:, k, :p]
        B[:, hub, k] += bb[:, k, p:]
    return M, C, K, B


def _mbc_matrices(n_blades: int, psis: np.ndarray, derivative: int) -> np.ndarray:
    """:func:`~masst.parts.rotor.mbc.mbc_matrix` at every azimuth, (n_psi, N, N)."""
    psi_k = psis[:, None] + (2.0 * np.pi * np.arange(n_blades) / n_blades)[None, :]
    sign = (-1.0) ** np.arange(1, n_blades + 1)
    n_psi = psis.shape[0]
    cols = []
    for n, kind in _harmonics(n_blades):
        if kind == "0":
            cols.append(np.full((n_psi, n_blades), 1.0 if derivative == 0 else 0.0))
        elif kind == "d":
            cols.append(np.broadcast_to(sign if derivative == 0 else np.zeros(n_blades),
                                        (n_psi, n_blades)))
        else:
            f = np.cos if kind == "c" else np.sin
            arg = np.ascontiguousarray(n * psi_k)
            if derivative == 0:
                cols.append(f(arg))
            elif derivative == 1:
                cols.append(-n * np.sin(arg) if kind == "c" else n * np.cos(arg))
            else:
                cols.append(-(n ** 2) * f(arg))
    return np.stack(cols, axis=-1)


def _blade_transforms(n_blades: int, psis: np.ndarray, p: int, f: int, derivative: int):
    """:func:`~masst.parts.rotor.mbc.blade_transform` at every azimuth, (n_psi, n, n)."""
    core = _mbc_matrices(n_blades, psis, derivative)
    n = n_blades
    out = np.zeros((psis.shape[0], n * p + f, n * p + f))
    for j in range(p):
        out[:, j:n * p:p, j * n:(j + 1) * n] = core
    if f and derivative == 0:
        out[:, n * p:, n * p:] = np.eye(f)
    return out


def _transforms(n_blades: int, psis: np.ndarray, p: int, f: int):
    """:func:`_blade_transforms` and its first and second derivatives in ``psi`` at
    ``psis``, read-only; kept per sizes and azimuths (they do not depend on the rotor
    speed, so a rotor-speed rebuild reuses them)."""
    psis = np.ascontiguousarray(psis, dtype=float)
    return _transforms_at(n_blades, psis.tobytes(), p, f)


@functools.lru_cache(maxsize=16)
def _transforms_at(n_blades: int, psi_bytes: bytes, p: int, f: int):
    psis = np.frombuffer(psi_bytes, dtype=float)   # the azimuths, hashable as bytes
    out = tuple(_blade_transforms(n_blades, psis, p, f, d) for d in (0, 1, 2))
    for X in out:
        X.setflags(write=False)
    return out


def multiblade_samples(M, C, K, B, *, n_blades: int, omega: float, psis: np.ndarray,
                       n_per_blade: int, n_fixed: int):
    """:func:`~masst.parts.rotor.mbc.to_multiblade` (Galerkin, fixed-frame inputs) of
    stacks of rotating-frame matrices at the azimuths ``psis``; stacks of ``M, C, K, B``.

    Raises
    ------
    NonFiniteError
        A non-finite entry, naming the first azimuth where it occurs.
    """
    for label, X in (("M", M), ("C", C), ("K", K), ("B", B)):
        bad = ~np.isfinite(X).reshape(X.shape[0], -1).all(axis=1)
        if bad.any():
            raise NonFiniteError(f"average_multiblade: {label} has non-finite entries at "
                                 f"psi = {psis[int(np.argmax(bad))]:.6g} rad")
    T, dT, ddT = _transforms(n_blades, psis, n_per_blade, n_fixed)
    Td = omega * dT
    Tdd = omega ** 2 * ddT
    # the per-azimuth code premultiplies with a transposed view of T
    P = np.swapaxes(T, 1, 2)
    mm = np.matmul
    Mm = mm(mm(P, M), T)
    Cm = mm(P, mm(C, T) + mm(2.0 * M, Td))
    Km = mm(P, mm(K, T) + mm(C, Td) + mm(M, Tdd))
    Bm = mm(mm(P, B), np.eye(B.shape[-1]))
    return Mm, Cm, Km, Bm
