"""Error bounds that the numerical tests' tolerances come from (no test of its own).

Each bound is a first-order normwise bound of the kind LAPACK documents for its
drivers: a backward-stable computation returns the exact result of data perturbed by
``c n eps`` times its norm, and the forward error is that perturbation times the
problem's condition. ``c = 10`` allows for the small constants LAPACK's error analyses
leave unspecified (``p(n)``); the errors measured in the sweep-kernel tests are 200-330 times
below these bounds, and a kernel or thread count that rounds differently stays inside
them.
"""

from __future__ import annotations

import numpy as np

EPS = np.finfo(float).eps
#: allowance for the unspecified modest constants of LAPACK's backward-error bounds
C_LAPACK = 10.0


def transfer_bound(A, B, C, s, D=None) -> np.ndarray:
    """Bound on the error of ``C (s I - A)^-1 B + D`` by a backward-stable solve, per point.

    The solve returns ``X`` exact for ``s I - A + E`` with
    ``|E| <= c n eps (|A| + |s|)`` (Schur, Hessenberg, LU with partial pivoting), so
    ``dX = -M^-1 E X`` and ``|C dX| <= |C M^-1| |E| |X|``; the product ``C X`` adds
    ``n eps |C| |X|`` and adding ``D`` adds ``eps (|D| + |G|)``. (``|C M^-1| |X|`` rather
    than ``|C| |M^-1|^2 |B|``: the bound does not grow with a poor scaling of the states.)
    Returns one bound per point (2-norms over the whole ``p x m`` block), shape (len(s),).
    """
    A, B, C = (np.asarray(x, dtype=float) for x in (A, B, C))
    n = A.shape[0]
    norm_a, norm_c = (np.linalg.norm(x, 2) for x in (A, C))
    norm_d = 0.0 if D is None else np.linalg.norm(np.asarray(D, dtype=float), 2)
    out = []
    for x in np.atleast_1d(s):
        M = x * np.eye(n) - A
        X = np.linalg.solve(M, B)
        CM = np.linalg.solve(M.T, C.T).T
        norm_x = np.linalg.norm(X, 2)
        e = C_LAPACK * n * EPS * (norm_a + abs(x))
        g = np.linalg.norm(C @ X, 2)
        out.append(np.linalg.norm(CM, 2) * e * norm_x + n * EPS * norm_c * norm_x
                   + EPS * (norm_d + g))
    return np.array(out)


def eig_transfer_bound(A, B, C, s, D=None) -> np.ndarray:
    """Bound on the error of the pole-residue sum ``sum_i C v_i w_i^T B / (s - lam_i)``.

    Each eigenvalue is within ``kappa_i c n eps |A|`` of the exact one and the
    eigenvector matrix ``V`` is applied with its condition ``kappa(V)``: the sum errs by
    at most ``kappa(V) |C| |B| max_i (c n eps |A| kappa_i / |s - lam_i|^2 + n eps / |s - lam_i|)``
    (plus ``eps |D|`` for adding ``D``).
    """
    A, B, C = (np.asarray(x, dtype=float) for x in (A, B, C))
    n = A.shape[0]
    lam, V = np.linalg.eig(A)
    W = np.linalg.inv(V)
    kappa = np.linalg.norm(W, axis=1) * np.linalg.norm(V, axis=0)
    cond_v = np.linalg.cond(V)
    norm_a, norm_b, norm_c = (np.linalg.norm(x, 2) for x in (A, B, C))
    out = []
    for x in np.atleast_1d(s):
        d = np.abs(x - lam)
        per = C_LAPACK * n * EPS * norm_a * kappa / d ** 2 + n * EPS / d
        norm_d = 0.0 if D is None else np.linalg.norm(np.asarray(D, dtype=float), 2)
        out.append(cond_v * norm_c * norm_b * float(per.max()) + EPS * norm_d)
    return np.array(out)


def assert_within(actual, desired, bound, what: str = "") -> None:
    """``|actual - desired| <= bound`` entrywise (``bound`` broadcast on the last axis)."""
    err, bound = np.broadcast_arrays(np.abs(np.asarray(actual) - np.asarray(desired)),
                                     np.asarray(bound, dtype=float))
    ok = err <= bound
    assert ok.all(), (f"{what}: error {err[~ok].max():.3g} exceeds its bound "
                      f"{bound[~ok].min():.3g}")


def eig_residual_bound(A) -> float:
    """Bound on ``|A v - lam v|`` for a computed eigenpair with ``|v| = 1``.

    The pair is exact for ``A + E`` with ``|E|_2 <= c n eps |A|_2`` (backward-stable
    Schur or triangular solves), so the residual is ``|E v| <= c n eps |A|_2``; the
    product ``A v`` itself adds ``n eps |A|_2``.
    """
    A = np.asarray(A)
    return (C_LAPACK + 1.0) * A.shape[0] * EPS * float(np.linalg.norm(A, 2))


def eigenvalues_and_bounds(A, data_error: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of ``A`` (``np.linalg.eig``) and a bound on each one's error from a
    backward-stable solver: ``kappa_i (c n eps |A|_2 + data_error)`` (Wilkinson),
    ``kappa_i = |w_i| |v_i| / |w_i^H v_i|``; ``data_error`` bounds ``|dA|_2`` of the
    rounding in forming ``A`` (or of entries a solver drops)."""
    A = np.asarray(A)
    lam, V = np.linalg.eig(A)
    W = np.linalg.inv(V)
    kappa = np.linalg.norm(W, axis=1) * np.linalg.norm(V, axis=0)
    return lam, kappa * (C_LAPACK * A.shape[0] * EPS * float(np.linalg.norm(A, 2)) + data_error)


def jordan_eigenvalue_bound(cond_x: float, perturbation: float, m: int) -> float:
    """Bound on how far an eigenvalue of ``A + E`` lies from one of ``A = X J X^-1`` whose
    largest Jordan block has size ``m``: ``d^m / (1 + d)^(m-1) <= kappa(X) |E|_2``
    (Kahan, Parlett and Jiang, "Residual bounds on approximate eigensystems of nonnormal
    matrices", SIAM J. Numer. Anal. 19, 1982; Bauer-Fike for ``m = 1``), solved for ``d``
    by bisection. A Jordan pair at rounding ``delta`` splits by about ``sqrt(delta)``.
    """
    t = cond_x * perturbation
    lo, hi = 0.0, max(1.0, 2 * t)
    while hi ** m / (1 + hi) ** (m - 1) < t:
        hi *= 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid ** m / (1 + mid) ** (m - 1) < t:
            lo = mid
        else:
            hi = mid
    return hi


def transfer_and_derivative(A, B, C, s, D=None) -> tuple[complex, complex]:
    """``G(s) = C (sI - A)^-1 B + D`` and ``dG/ds = -C (sI - A)^-2 B`` of a SISO system."""
    A, B, C = (np.asarray(x, dtype=float) for x in (A, B, C))
    x = np.linalg.solve(s * np.eye(A.shape[0]) - A, B)
    g = complex((C @ x)[0, 0]) + (0.0 if D is None else float(np.asarray(D).ravel()[0]))
    dg = -complex((C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, x))[0, 0])
    return g, dg


def crossing_bound(value_error: float, rate: float, xtol: float = 0.0) -> float:
    """Bound on the error of a simple root ``w*`` of ``f(w)`` located to ``xtol``.

    An evaluation of ``f`` that errs by at most ``value_error`` moves the computed sign
    change by at most ``value_error / |f'(w*)|`` (first order); the root-finder adds its own
    stopping tolerance ``xtol``.
    """
    return xtol + value_error / abs(rate)


def polynomial_eval_bound(coeffs, x) -> float:
    """Bound on the rounding error of Horner's rule ``p(x)`` (``np.polyval``):
    ``gamma_2n sum_k |c_k| |x|^k`` (Higham, Accuracy and Stability of Numerical Algorithms,
    2nd ed., SIAM 2002, eq. 5.3)."""
    c = np.abs(np.asarray(coeffs, dtype=complex))
    n = max(c.size - 1, 1)
    return 2 * n * EPS * float(np.polyval(c, abs(x)))


def polynomial_root_bound(coeffs, root, coeff_scale=None) -> float:
    """Bound on the error of a simple root computed by ``np.roots`` (companion eigenvalues).

    ``np.roots`` balances the companion matrix before its QR iteration; the balanced
    algorithm returns the exact roots of coefficients perturbed normwise by
    ``c n eps max_k |c_k|`` (Edelman and Murakami, "Polynomial roots from companion matrix
    eigenvalues", Math. Comp. 64, 1995, whose worst case without balancing is
    ``|c|^2``). Forming the coefficients (products and differences of polynomials) errs by
    ``2 n eps coeff_scale_k`` (pass ``polymul(|a|, |b|) + ...``; default ``|c_k|``). A
    perturbation ``dc`` moves a simple root by ``sum_k |dc_k| |r|^k / |p'(r)|``.
    """
    c = np.asarray(coeffs, dtype=float)
    scale = np.abs(c) if coeff_scale is None else np.asarray(coeff_scale, dtype=float)
    n = c.size - 1
    pert = C_LAPACK * n * EPS * np.abs(c).max() + 2 * n * EPS * scale
    powers = np.abs(root) ** np.arange(n, -1, -1)
    return float(pert @ powers) / abs(np.polyval(np.polyder(c), root))


def margin_crossing_bounds(A, B, C, s_omega, kind: str, D=None):
    """Bounds of a crossing that :func:`masst.stability.margins` locates at ``omega``.

    ``margins`` refines each sign change of ``ln|L(jw)|`` (``kind="gain"``) or of
    ``Im L / |L|`` (``"phase"``) by brentq with ``xtol = 1e-14 w`` and ``rtol = 4 eps``; its
    evaluation of ``L`` is a backward-stable solve (:func:`transfer_bound`). Returns
    ``(d_omega, d_value, rate)``: the bound on the crossing frequency, on ``L`` there, and
    ``d ln L(jw) / dw`` (its real part the rate of ``ln|L|``, its imaginary part that of
    ``arg L``) to carry a frequency error into a margin.
    """
    omega = float(s_omega)
    g, dg = transfer_and_derivative(A, B, C, 1j * omega, D)
    rate = 1j * dg / g
    d_value = float(transfer_bound(A, B, C, 1j * omega, D)[0])
    slope = rate.real if kind == "gain" else rate.imag
    xtol = 1e-14 * omega + 4 * EPS * omega
    return crossing_bound(d_value / abs(g), slope, xtol), d_value, rate


def gain_margin_bound(A, B, C, omega, D=None) -> float:
    """Bound on the gain margin ``1 / |L(j w_pc)|`` that ``margins`` reports at the phase
    crossing ``omega`` (the value's relative error plus the frequency error times the rate
    of ``ln|L|``), as an absolute error."""
    d_omega, d_value, rate = margin_crossing_bounds(A, B, C, omega, "phase", D)
    g, _ = transfer_and_derivative(A, B, C, 1j * omega, D)
    return (d_value / abs(g) + d_omega * abs(rate)) / abs(g)


def critical_gain_bound(A, B, C, k, D=None, root_rtol=1e-13):
    """Bound on a critical gain ``k`` of ``k L`` (a closed-loop pole on the imaginary axis).

    The closed loop ``A - k B C / (1 + k D)`` has, at the computed ``k``, the pole nearest
    the axis among those that move with ``k``: it is known to its Wilkinson bound
    ``kappa c n eps |A_cl|``, and it moves at ``dlam/dk = -w B C v / (1 + k D)^2`` (``w v =
    1``), so ``k`` is determined to that bound over ``|Re dlam/dk|``, plus the root finder's
    ``root_rtol k`` (gain_study's brentq). Returns ``(d_k, pole, d_pole)``.
    """
    A, B, C = (np.asarray(x, dtype=float) for x in (A, B, C))
    d = 0.0 if D is None else float(np.asarray(D).ravel()[0])
    A_cl = A - k * (B @ C) / (1 + k * d)
    lam, V = np.linalg.eig(A_cl)
    W = np.linalg.inv(V)
    kappa = np.linalg.norm(W, axis=1) * np.linalg.norm(V, axis=0)
    rate = -(W @ B)[:, 0] * (C @ V)[0, :] / (1 + k * d) ** 2
    bound = kappa * C_LAPACK * A.shape[0] * EPS * float(np.linalg.norm(A_cl, 2))
    moving = np.abs(rate.real) > np.sqrt(EPS) * np.abs(rate).max()
    i = np.flatnonzero(moving)[np.argmin(np.abs(lam.real[moving]))]
    d_k = float(bound[i] / abs(rate[i].real)) + root_rtol * abs(k)
    return d_k, complex(lam[i]), float(bound[i] + abs(rate[i]) * d_k)


def critical_gain_routes_bound(A, B, C, k, D=None, omega=None, route="crossing"):
    """Bound on a critical gain as ``critical_gains`` finds it, with its crossing pole.

    ``route="crossing"``: the gain margin ``1 / |L(j w_pc)|`` of a phase crossing
    (:func:`gain_margin_bound` at ``omega``, default the crossing pole's frequency), the
    route ``critical_gains`` takes whenever its eigenvalue checks close the account;
    ``"abscissa"``: root finding on the spectral abscissa (:func:`critical_gain_bound`).
    Returns ``(d_k, pole, d_pole)`` (the pole and its bound from the closed loop at ``k``).
    """
    d_k, pole, d_pole = critical_gain_bound(A, B, C, k, D)
    if route == "abscissa":
        return d_k, pole, d_pole
    if omega is None:
        omega = abs(pole.imag)
    return gain_margin_bound(A, B, C, omega, D), pole, d_pole


def pencil_eigenvalues_and_bounds(a, b) -> tuple[np.ndarray, np.ndarray]:
    """Finite eigenvalues of the pencil ``(a, b)`` (QZ) and a bound on each one's error:
    QZ is backward stable for both matrices (``|da|, |db| <= c n eps |a|, |b|``), so a simple
    eigenvalue moves by ``kappa_i c n eps (|a| + |lam_i| |b|)`` with
    ``kappa_i = |y_i| |x_i| / |y_i^H b x_i|`` (first order)."""
    import scipy.linalg

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    lam, yl, xr = scipy.linalg.eig(a, b, left=True, right=True)
    keep = np.isfinite(lam)
    yl, xr, lam = yl[:, keep], xr[:, keep], lam[keep]
    kappa = (np.linalg.norm(yl, axis=0) * np.linalg.norm(xr, axis=0)
             / np.abs(np.einsum("ij,ik,kj->j", yl.conj(), b, xr)))
    scale = np.linalg.norm(a, 2) + np.abs(lam) * np.linalg.norm(b, 2)
    return lam, kappa * C_LAPACK * a.shape[0] * EPS * scale


def fit_parameter_bound(result, data_error, x_rtol: float = 1e-13) -> np.ndarray:
    """Bound on the parameters of a converged ``masst.identify.fit`` of noise-free data.

    The fit minimises ``|sqrt(w) (H(p) - H_data)|``; data (and model evaluations) that err by
    ``delta_i`` at frequency ``i`` move the minimiser by ``J^+ sqrt(w) delta`` to first order,
    so ``|dp_k| <= |row_k(J^+)| |sqrt(w) delta|`` with ``J`` the weighted Jacobian (real and
    imaginary parts stacked). ``x_rtol |p|`` allows for Levenberg-Marquardt stopping at
    ``xtol = 1e-14`` on its scaled step (ten times that). Returns one bound per parameter.
    """
    p = np.asarray(result.params)
    s = 2j * np.pi * np.asarray(result.freq_hz)
    sq = np.sqrt(np.asarray(result.weights))
    Jc = sq[:, None] * result.model.jacobian(p, s)
    J = np.concatenate([Jc.real, Jc.imag])
    pinv = np.linalg.pinv(J)
    delta = np.linalg.norm(sq * np.broadcast_to(data_error, sq.shape))
    return np.linalg.norm(pinv, axis=1) * delta + x_rtol * np.abs(p)


def formula_error(H, n_ops: int = 16) -> np.ndarray:
    """Rounding bound of a closed-form rational response evaluated in a few dozen
    operations: ``n_ops eps |H|`` (each operation errs by at most eps relative; the
    denominators of these low-order forms are far from cancellation in their bands)."""
    return n_ops * EPS * np.abs(H)


def welch_bounds(x, y, fs: float, nperseg: int, noverlap: int,
                 window) -> tuple[np.ndarray, np.ndarray]:
    """Rounding bounds on Welch's one-sided ``S_xx`` and ``S_xy`` of ``x``, ``y``, per bin.

    A radix-2/mixed-radix FFT of a record ``r`` errs normwise by at most
    ``c log2(N) eps |r|_2`` (Higham 2002, Theorem 24.2, ``c = 10`` for its constants and
    the window and mean removal), and that bounds every bin. A product ``conj(X) Y`` then
    errs by ``|X| dY + |Y| dX + dX dY``; the average and the density scale add a few eps.
    ``window`` is the (nperseg,) window array. Returns ``(dSxx, dSxy)`` on ``rfftfreq``.
    """
    x, y, window = (np.asarray(v, dtype=float) for v in (x, y, window))
    step = nperseg - noverlap
    starts = range(0, x.size - nperseg + 1, step)
    c = C_LAPACK * np.log2(nperseg) * EPS
    dxx, dxy = 0.0, 0.0
    for i in starts:
        rx = window * (x[i:i + nperseg] - x[i:i + nperseg].mean())
        ry = window * (y[i:i + nperseg] - y[i:i + nperseg].mean())
        X, Y = np.fft.rfft(rx), np.fft.rfft(ry)
        ex, ey = c * np.linalg.norm(rx) * np.sqrt(nperseg), c * np.linalg.norm(ry) * np.sqrt(nperseg)
        dxx = dxx + 2 * np.abs(X) * ex + ex * ex
        dxy = dxy + np.abs(X) * ey + np.abs(Y) * ex + ex * ey
    scale = 2.0 / (fs * len(starts) * np.sum(window ** 2))
    return dxx * scale * (1 + 8 * EPS), dxy * scale * (1 + 8 * EPS)


def recursion_bound(Ad, B_u, n_steps: int, x_max: float, c_out: float = 1.0) -> np.ndarray:
    """Bound on the accumulated rounding of ``x_{k+1} = Ad x_k + b_k`` after each step.

    Each step errs by ``d = c n eps (|Ad| x_max + max_k |b_k|)`` (a matrix-vector product
    and a sum), and an error made ``j`` steps earlier is carried by ``Ad^j``: after ``k``
    steps the error is at most ``sum_{j<k} |Ad^j|_2 d`` (the powers' norms, which holds for a
    non-normal ``Ad`` too). ``c_out`` multiplies by an output map's norm. Returns (n_steps,).
    """
    Ad = np.asarray(Ad, dtype=float)
    n = Ad.shape[0]
    b_max = float(np.max(np.linalg.norm(np.atleast_2d(B_u), axis=-1)))
    d = C_LAPACK * n * EPS * (np.linalg.norm(Ad, 2) * x_max + b_max)
    norms, P = [], np.eye(n)
    for _ in range(n_steps):
        norms.append(np.linalg.norm(P, 2))
        P = Ad @ P
    return c_out * d * np.concatenate([[0.0], np.cumsum(norms)[:-1]])


def gamma(k: int) -> float:
    """Relative error of ``k`` correctly rounded operations in a row (products, quotients,
    a rounded constant counts as one): ``gamma_k = k u / (1 - k u)``, ``u = eps / 2``
    (Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., SIAM 2002, Lemma 3.1).
    Elementwise IEEE arithmetic, so it holds on every machine and BLAS."""
    u = EPS / 2
    return k * u / (1 - k * u)


def sum_bound(n: int) -> float:
    """Relative rounding bound of numpy's pairwise sum of ``n`` non-negative terms: the
    leaves of up to 128 terms are summed in order, then pairwise (``(128 + log2 n) eps``)."""
    return (128 + np.log2(max(n, 2))) * EPS


def evaluate_bound(system, s) -> np.ndarray:
    """Solve bound of ``System.evaluate(s)``: it balances ``A`` by powers of two
    (:func:`scipy.linalg.matrix_balance`, exact) before the solve, so the bound is
    :func:`transfer_bound` of the balanced realization. Shape (len(s),)."""
    import scipy.linalg

    A = np.asarray(system.A, dtype=float)
    if A.size == 0:
        return EPS * np.abs(np.asarray(system.D)).max(initial=0.0) * np.ones(np.size(s))
    _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    Ab = A * scale[None, :] / scale[:, None]
    Bb = np.asarray(system.B) / scale[:, None]
    Cb = np.asarray(system.C) * scale[None, :]
    return transfer_bound(Ab, Bb, Cb, s, system.D)



def sweep_bound(system, freq_hz, method: str) -> np.ndarray:
    """Bound on ``masst.frequency_response(system, freq_hz)`` (the whole block, per
    frequency) for the ``method`` it reports: a pole-residue sum where the method starts
    with ``eig`` (the larger of that bound and the solve bound, for the clustered part),
    a Schur/Hessenberg solve otherwise."""
    s = 2j * np.pi * np.atleast_1d(np.asarray(freq_hz, dtype=float))
    A, B, C, D = system.A, system.B, system.C, system.D
    solve = transfer_bound(A, B, C, s, D)
    if method.startswith("eig"):
        return np.maximum(solve, eig_transfer_bound(A, B, C, s, D))
    return solve



def discrete_simulation_bound(A, B, C, D, h: float, X, U, T, exp_factor: float = 1.0):
    """Rounding bound of two exact first-order-hold recursions ``x_{k+1} = Phi x_k + G0 u_k +
    G1 u_{k+1}``, ``y = C x + D u`` (uniform step ``h``) against each other, per sample.

    One runs in coordinates ``z = T^-1 x`` (modal or Schur: masst), the other in ``x``
    (python-control). Each step errs by ``c n eps`` times the norms of its products:
    ``|Phi_z| |z_k| + |G_z| |u|`` in ``z``, ``exp_factor (|Phi| |x_k| + |G| |u|)`` in ``x``
    (``exp_factor`` allows for the rounding of ``Phi`` itself by ``expm``), mapped to ``z``
    by ``|T^-1|``; an error made ``j`` steps earlier is carried by ``Phi_z^j`` (the powers'
    norms, as :func:`recursion_bound`: near 1 in modal coordinates however poorly the states
    are scaled) and read out by ``|C T|``. ``X`` (n, N), ``U`` (m, N): the states and inputs.
    Returns (N,).
    """
    import scipy.linalg

    A, B, C, D, X, U, T = (np.atleast_2d(np.asarray(v, dtype=float))
                           for v in (A, B, C, D, X, U, T))
    n, m = B.shape
    Ti = np.linalg.inv(T)
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n], M[:n, n:n + m], M[n:n + m, n + m:] = A * h, B * h, np.eye(m)
    E = scipy.linalg.expm(M)
    Phi, G = E[:n, :n], E[:n, n:]
    Phi_z, G_z = Ti @ Phi @ T, Ti @ G
    N = X.shape[1]
    x_norm = np.linalg.norm(X, axis=0)
    z_norm = np.linalg.norm(Ti @ X, axis=0)
    u_pair = np.linalg.norm(U, axis=0)
    u_pair = u_pair + np.roll(u_pair, -1)
    norm2 = np.linalg.norm
    d = C_LAPACK * n * EPS * (norm2(Phi_z, 2) * z_norm + norm2(G_z, 2) * u_pair
                              + exp_factor * norm2(Ti, 2) * (norm2(Phi, 2) * x_norm
                                                              + norm2(G, 2) * u_pair))
    norms, P = [], np.eye(n)
    for _ in range(N):
        norms.append(norm2(P, 2))
        P = Phi_z @ P
    e = np.concatenate([[0.0], np.convolve(norms, d[:-1])[:N - 1]])
    p = C.shape[0]
    return (norm2(C @ T, 2) * e
            + C_LAPACK * p * EPS * (norm2(C, 2) * x_norm + norm2(D, 2) * np.linalg.norm(U, axis=0)))



def mbc_average_bound(n_blades: int, n_psi: int | None = None) -> float:
    """Relative rounding bound (to the largest entry) of a Galerkin-averaged multiblade
    matrix, ``masst.parts.rotor.mbc.average_multiblade``.

    Each azimuth sample is ``T^-1 X T``: sums of up to ``2 N`` products of the blade matrix
    with the transform's entries (``1``, ``cos k psi``, ``sin k psi``, ``2/N``, magnitudes
    ``<= 2``), ``c 2 N eps`` relative; the mean over ``n_psi`` samples is the FFT's zero bin,
    ``c log2(n_psi) eps`` (Higham 2002, Theorem 24.2). The same bound holds for the
    harmonic amplitudes a time-invariant model leaves (``mbc_residual``), which are
    nothing but that rounding. ``n_psi`` defaults to the library's ``max(64, 8 N)``.
    """
    n_psi = max(64, 8 * n_blades) if n_psi is None else n_psi
    return C_LAPACK * (2 * n_blades + np.log2(n_psi)) * EPS


def fft_filter_bound(x, h_max: float, n_fft: int | None = None) -> float:
    """Bound on ``|dy|_2`` of a filter applied by FFT, ``y = irfft(H rfft(x, L), L)``.

    numpy's forward FFT is unnormalised (``|X|_2 = sqrt(L) |x|_2``) and errs normwise by
    ``c log2(L) eps |X|_2`` (Higham 2002, Theorem 24.2); the product with ``H`` adds
    ``eps |H| |X|`` and the inverse (``1/L``) another ``c log2(L) eps``, so
    ``|dy|_2 <= (2 c log2 L + 1) eps |H|_max |x|_2`` (``H`` itself taken as exact: the
    tests' references evaluate the same ``W(f)``). ``x`` is one record, ``h_max`` the
    largest ``|H|`` on the FFT's bins, ``n_fft`` the length ``L`` (default ``len(x)``).
    """
    x = np.asarray(x, dtype=float)
    L = x.size if n_fft is None else n_fft
    return (2 * C_LAPACK * np.log2(L) + 1) * EPS * h_max * float(np.linalg.norm(x))


def definite_pencil_eigenvalue_bound(K, M, lam) -> np.ndarray:
    """Bound on eigenvalues ``lam`` of ``K x = lam M x`` (symmetric, ``M`` positive definite)
    from LAPACK's Cholesky-reduced drivers (``dsygv``, ``dsygvd``, ``dsygvx``: ``M = L L^T``,
    ``C = L^-1 K L^-T``, then a symmetric eigensolver).

    The factor errs by ``c n eps |M|`` (``lam kappa(M)`` once divided by ``M``), forming ``C``
    and its eigenvalues each by ``c n eps |K| |M^-1|`` (Davies, Higham and Tisseur,
    "Analysis of the Cholesky method with iterative refinement for solving the symmetric
    definite generalized eigenproblem", SIAM J. Matrix Anal. Appl. 23, 2001):
    ``|d lam| <= c n eps (2 |K| |M^-1| + |lam| kappa(M))``. A stiff, finely meshed beam makes
    ``|K| |M^-1|`` (~ ``lam_max``) many decades above its lowest modes.
    """
    K, M = np.asarray(K, dtype=float), np.asarray(M, dtype=float)
    n = K.shape[0]
    norm_k = np.linalg.norm(K, 2)
    mu = np.linalg.eigvalsh(M)
    return C_LAPACK * n * EPS * (2 * norm_k / mu[0] + np.abs(np.asarray(lam)) * mu[-1] / mu[0])


def shared_solve_bound(system, s, row_a: int, row_b: int, weight: float = 1.0,
                       col: int = 0) -> float:
    """Bound on ``|G_a(s) - weight G_b(s)|`` of one ``System.evaluate`` where output row
    ``a`` is ``weight`` times row ``b`` in ``C`` and ``D`` (a copy of a signal, a gain):
    both read the same solve ``X = (sI - A)^-1 B``, so its error cancels and only the
    products ``C X + D`` differ, each a dot product of ``n`` terms (``gamma_(n+2)`` of
    ``|C_row| |X| + |D|``; a BLAS kernel may sum two equal rows differently), plus the
    weight's own rounding. ``|X|`` is taken from a solve here (a magnitude only, 1e-6 spare).
    """
    A, B = np.asarray(system.A, dtype=float), np.asarray(system.B, dtype=float)
    C, D = np.abs(np.asarray(system.C, dtype=float)), np.abs(np.asarray(system.D, dtype=float))
    n = A.shape[0]
    X = np.abs(np.linalg.solve(s * np.eye(n) - A, B[:, col])) if n else np.zeros(0)
    mag = C[row_a] @ X + D[row_a, col] + abs(weight) * (C[row_b] @ X + D[row_b, col])
    return gamma(n + 3) * mag * (1 + 1e-6)


def componentwise_transfer_bound(system, s, data_rel: float = 0.0) -> np.ndarray:
    """Entrywise bound on ``System.evaluate(s)``: the balanced ``M = sI - A`` factored by
    LU with partial pivoting (``lu_factor``), ``X = M^-1 B`` by ``lu_solve``, ``C X + D``.

    The computed ``X`` solves ``(M + dM) X = B`` exactly with ``|dM| <= gamma_3n |L| |U|``
    (Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., SIAM 2002, Thm 9.4;
    constants doubled for complex arithmetic, section 3.6), plus the rounding of forming
    ``sI - A`` (eps ``|M|``), so ``|C dX| <= |C M^-1| |dM| |X|``; the product ``C X`` adds
    ``gamma_2n |C| |X|`` and ``D`` an eps of the sum. Unlike :func:`transfer_bound` no norm
    of ``A`` enters: stiff states far from the path to the output cost nothing. The same
    factorization is formed here (same matrix, same LAPACK routine); ``|C M^-1|`` comes from
    a solve (a magnitude: 1 % spare). ``data_rel`` bounds the relative rounding of each
    entry of ``A, B, C, D`` themselves (forming the realization), carried the same way.
    Returns (p, m).
    """
    import scipy.linalg

    A = np.asarray(system.A, dtype=float)
    n = A.shape[0]
    D = np.asarray(system.D, dtype=float)
    if n == 0:
        return np.zeros(D.shape)
    _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    Ab = A * scale[None, :] / scale[:, None]
    Bb = np.asarray(system.B, dtype=float) / scale[:, None]
    Cb = np.asarray(system.C, dtype=float) * scale[None, :]
    M = s * np.eye(n) - Ab
    lu, piv = scipy.linalg.lu_factor(M, check_finite=False)
    L = np.tril(lu, -1) + np.eye(n)
    U = np.triu(lu)
    perm = np.arange(n)
    for i, p in enumerate(piv):          # row interchanges: M[perm] = L U
        perm[i], perm[p] = perm[p], perm[i]
    LU_abs = np.empty((n, n))
    LU_abs[perm] = np.abs(L) @ np.abs(U)
    dM = gamma(6 * n) * LU_abs + EPS * np.abs(M) + data_rel * np.abs(Ab)
    X = scipy.linalg.lu_solve((lu, piv), Bb.astype(complex))
    CM = np.abs(np.linalg.solve(M.T, Cb.T).T)
    G = Cb @ X + D
    return (1.01 * (CM @ dM @ np.abs(X) + (gamma(4 * n) + data_rel) * np.abs(Cb) @ np.abs(X)
                    + data_rel * CM @ np.abs(Bb)) + data_rel * np.abs(D) + EPS * np.abs(G))
