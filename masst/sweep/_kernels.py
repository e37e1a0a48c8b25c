"""Numba kernels of the frequency sweep (``@njit`` code only).

The Python wrappers in :mod:`masst.sweep.plan` validate, convert dtypes and
memory order, allocate the outputs and call these kernels; the kernels trust
their inputs. Complex quantities are carried as separate real and imaginary
arrays inside the loops so that the innermost loops are plain real arithmetic
over contiguous memory (SIMD). No kernel calls BLAS (no BLAS inside ``prange``).
Each parallel kernel has a ``*_serial`` twin doing the same work items in turn
on the calling thread with the GIL released: with one numba thread (the batch
workers) the threads of a process then sweep at the same time.

Glossary
--------
n, m, p, N
    States, inputs, outputs, frequencies.
sr, si
    Real and imaginary parts of the Laplace variable ``s = sigma + j omega``
    at each frequency, (N,).
chunk
    Frequencies per parallel work item; each chunk owns its workspaces.
out
    Preallocated complex output, axes (output, input, frequency).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

_BIG = 1e100


@njit(cache=True, parallel=True)
def eig_sweep(lr, li, Rr, Ri, D, sr, si, chunk, out):  # pragma: no cover - compiled
    """Pole-residue sum ``out[:, f] = sum_k R_k / (s_f - lambda_k) + D``.

    lr, li : (n,) eigenvalues; Rr, Ri : (n, pm) residues flattened over
    (output, input); D : (pm,) real; out : (pm, N) complex.
    Cost O(n p m) per frequency.
    """
    nfreq = sr.shape[0]
    nchunks = (nfreq + chunk - 1) // chunk
    for c in prange(nchunks):
        _eig_sweep_chunk(lr, li, Rr, Ri, D, sr, si, chunk, out, c)


@njit(cache=True, nogil=True, error_model="numpy")
def eig_sweep_serial(lr, li, Rr, Ri, D, sr, si, chunk, out):  # pragma: no cover - compiled
    """:func:`eig_sweep` on the calling thread, without the GIL (the chunks in turn,
    the same arithmetic): threads of one process sweep at the same time."""
    nfreq = sr.shape[0]
    nchunks = (nfreq + chunk - 1) // chunk
    for c in range(nchunks):
        _eig_sweep_chunk(lr, li, Rr, Ri, D, sr, si, chunk, out, c)


@njit(cache=True, error_model="numpy")
def _eig_sweep_chunk(lr, li, Rr, Ri, D, sr, si, chunk, out, c):  # pragma: no cover - compiled
    """Chunk ``c`` of :func:`eig_sweep` (its frequencies ``c * chunk`` on)."""
    n = lr.shape[0]
    pm = Rr.shape[1]
    nfreq = sr.shape[0]
    f0 = c * chunk
    nf = min(chunk, nfreq - f0)
    accr = np.zeros((pm, nf))
    acci = np.zeros((pm, nf))
    dr = np.empty(nf)
    di = np.empty(nf)
    for k in range(n):
        for f in range(nf):
            a = sr[f0 + f] - lr[k]
            b = si[f0 + f] - li[k]
            den = a * a + b * b
            dr[f] = a / den
            di[f] = -b / den
        for ij in range(pm):
            rr = Rr[k, ij]
            ri = Ri[k, ij]
            ar = accr[ij]
            ai = acci[ij]
            for f in range(nf):
                ar[f] += rr * dr[f] - ri * di[f]
                ai[f] += rr * di[f] + ri * dr[f]
    for ij in range(pm):
        for f in range(nf):
            out[ij, f0 + f] = complex(accr[ij, f] + D[ij], acci[ij, f])


@njit(cache=True, parallel=True)
def modal2_sweep(w2, g, N0, N1, N2, D, sr, si, chunk, out):  # pragma: no cover - compiled
    """Second-order modal sum ``sum_k (N2 s^2 + N1 s + N0) / (s^2 + g_k s + w2_k) + D``.

    w2, g : (nq,) real; N0, N1, N2 : (nq, pm) real; D : (pm,) real;
    out : (pm, N) complex. Cost O(nq p m) per frequency, real coefficients.
    """
    nfreq = sr.shape[0]
    nchunks = (nfreq + chunk - 1) // chunk
    for c in prange(nchunks):
        _modal2_sweep_chunk(w2, g, N0, N1, N2, D, sr, si, chunk, out, c)


@njit(cache=True, nogil=True, error_model="numpy")
def modal2_sweep_serial(w2, g, N0, N1, N2, D, sr, si, chunk, out):  # pragma: no cover - compiled
    """:func:`modal2_sweep` on the calling thread, without the GIL (the chunks in turn,
    the same arithmetic): threads of one process sweep at the same time."""
    nfreq = sr.shape[0]
    nchunks = (nfreq + chunk - 1) // chunk
    for c in range(nchunks):
        _modal2_sweep_chunk(w2, g, N0, N1, N2, D, sr, si, chunk, out, c)


@njit(cache=True, error_model="numpy")
def _modal2_sweep_chunk(w2, g, N0, N1, N2, D, sr, si, chunk, out, c):  # pragma: no cover - compiled
    """Chunk ``c`` of :func:`modal2_sweep` (its frequencies ``c * chunk`` on)."""
    nq = w2.shape[0]
    pm = N0.shape[1]
    nfreq = sr.shape[0]
    f0 = c * chunk
    nf = min(chunk, nfreq - f0)
    accr = np.zeros((pm, nf))
    acci = np.zeros((pm, nf))
    a0r = np.empty(nf)
    a0i = np.empty(nf)
    a1r = np.empty(nf)
    a1i = np.empty(nf)
    a2r = np.empty(nf)
    a2i = np.empty(nf)
    for k in range(nq):
        for f in range(nf):
            x = sr[f0 + f]
            y = si[f0 + f]
            s2r = x * x - y * y
            s2i = 2.0 * x * y
            dre = s2r + g[k] * x + w2[k]
            dim = s2i + g[k] * y
            den = dre * dre + dim * dim
            # 1/d, s/d, s^2/d
            a0r[f] = dre / den
            a0i[f] = -dim / den
            a1r[f] = x * a0r[f] - y * a0i[f]
            a1i[f] = x * a0i[f] + y * a0r[f]
            a2r[f] = s2r * a0r[f] - s2i * a0i[f]
            a2i[f] = s2r * a0i[f] + s2i * a0r[f]
        for ij in range(pm):
            n0 = N0[k, ij]
            n1 = N1[k, ij]
            n2 = N2[k, ij]
            ar = accr[ij]
            ai = acci[ij]
            for f in range(nf):
                ar[f] += n0 * a0r[f] + n1 * a1r[f] + n2 * a2r[f]
                ai[f] += n0 * a0i[f] + n1 * a1i[f] + n2 * a2i[f]
    for ij in range(pm):
        for f in range(nf):
            out[ij, f0 + f] = complex(accr[ij, f] + D[ij], acci[ij, f])


@njit(cache=True, parallel=True)
def schur_sweep(T, blk, Bz, Cz, D, sr, si, chunk, out):  # pragma: no cover - compiled
    """``out = Cz (sI - T)^-1 Bz + D`` with ``T`` real quasi-upper-triangular.

    T : (n, n) real Schur form; blk : (n,) int, 2 on the second row of each
    2x2 diagonal block, else 0; Bz : (n, m); Cz : (p, n); D : (p, m);
    out : (p, m, N) complex. Back substitution for a chunk of frequencies at
    once, the frequencies (times inputs) in the innermost loop. Cost
    O(n^2 m) per frequency.
    """
    nfreq = sr.shape[0]
    nchunks = (nfreq + chunk - 1) // chunk
    for c in prange(nchunks):
        _schur_sweep_chunk(T, blk, Bz, Cz, D, sr, si, chunk, out, c)


@njit(cache=True, nogil=True, error_model="numpy")
def schur_sweep_serial(T, blk, Bz, Cz, D, sr, si, chunk, out):  # pragma: no cover - compiled
    """:func:`schur_sweep` on the calling thread, without the GIL (the chunks in turn,
    the same arithmetic): threads of one process sweep at the same time."""
    nfreq = sr.shape[0]
    nchunks = (nfreq + chunk - 1) // chunk
    for c in range(nchunks):
        _schur_sweep_chunk(T, blk, Bz, Cz, D, sr, si, chunk, out, c)


@njit(cache=True, error_model="numpy")
def _schur_sweep_chunk(T, blk, Bz, Cz, D, sr, si, chunk, out, c):  # pragma: no cover - compiled
    """Chunk ``c`` of :func:`schur_sweep` (its frequencies ``c * chunk`` on)."""
    n = T.shape[0]
    m = Bz.shape[1]
    p = Cz.shape[0]
    nfreq = sr.shape[0]
    f0 = c * chunk
    nf = min(chunk, nfreq - f0)
    nc = m * nf
    Xr = np.empty((n, nc))
    Xi = np.empty((n, nc))
    cr = np.empty(nc)
    ci = np.empty(nc)
    r0r = np.empty(nc)
    r0i = np.empty(nc)
    r1r = np.empty(nc)
    r1i = np.empty(nc)
    for i in range(m):
        for f in range(nf):
            cr[i * nf + f] = sr[f0 + f]
            ci[i * nf + f] = si[f0 + f]
    k = n - 1
    while k >= 0:
        two = blk[k] == 2
        top = k - 1 if two else k
        # right-hand sides of rows top..k plus T[row, j>k] x_j (sI - T has -T off the diagonal)
        for i in range(m):
            for f in range(nf):
                r1r[i * nf + f] = Bz[k, i]
                r1i[i * nf + f] = 0.0
                r0r[i * nf + f] = Bz[top, i]
                r0i[i * nf + f] = 0.0
        rowk = T[k, k + 1:]
        for jj in range(rowk.shape[0]):
            t = rowk[jj]
            xr = Xr[k + 1 + jj]
            xi = Xi[k + 1 + jj]
            for col in range(nc):
                r1r[col] += t * xr[col]
                r1i[col] += t * xi[col]
        if two:
            rowt = T[top, k + 1:]
            for jj in range(rowt.shape[0]):
                t = rowt[jj]
                xr = Xr[k + 1 + jj]
                xi = Xi[k + 1 + jj]
                for col in range(nc):
                    r0r[col] += t * xr[col]
                    r0i[col] += t * xi[col]
            a = T[top, top]
            b = T[top, k]
            cc = T[k, top]
            d = T[k, k]
            mu = 0.5 * (a + d)
            disc = 0.25 * (a - d) * (a - d) + b * cc
            nu = np.sqrt(-disc) if disc < 0.0 else 0.0
            xrow0r = Xr[top]
            xrow0i = Xi[top]
            xrow1r = Xr[k]
            xrow1i = Xi[k]
            for col in range(nc):
                # det = (s - mu - j nu)(s - mu + j nu), each factor accurate
                e1r = cr[col] - mu
                e1i = ci[col] - nu
                e2i = ci[col] + nu
                detr = e1r * e1r - e1i * e2i
                deti = e1r * (e1i + e2i)
                den = detr * detr + deti * deti
                ivr = detr / den
                ivi = -deti / den
                # x0 = ((s - d) r0 + b r1) / det, x1 = (c r0 + (s - a) r1) / det
                n0r = (cr[col] - d) * r0r[col] - ci[col] * r0i[col] + b * r1r[col]
                n0i = (cr[col] - d) * r0i[col] + ci[col] * r0r[col] + b * r1i[col]
                n1r = cc * r0r[col] + (cr[col] - a) * r1r[col] - ci[col] * r1i[col]
                n1i = cc * r0i[col] + (cr[col] - a) * r1i[col] + ci[col] * r1r[col]
                xrow0r[col] = n0r * ivr - n0i * ivi
                xrow0i[col] = n0r * ivi + n0i * ivr
                xrow1r[col] = n1r * ivr - n1i * ivi
                xrow1i[col] = n1r * ivi + n1i * ivr
        else:
            tkk = T[k, k]
            xrowr = Xr[k]
            xrowi = Xi[k]
            for col in range(nc):
                er = cr[col] - tkk
                ei = ci[col]
                den = er * er + ei * ei
                xrowr[col] = (r1r[col] * er + r1i[col] * ei) / den
                xrowi[col] = (r1i[col] * er - r1r[col] * ei) / den
        k = top - 1
    yr = np.empty(nf)
    yi = np.empty(nf)
    for o in range(p):
        for i in range(m):
            for f in range(nf):
                yr[f] = D[o, i]
                yi[f] = 0.0
            for kk in range(n):
                cz = Cz[o, kk]
                xr = Xr[kk, i * nf:(i + 1) * nf]
                xi = Xi[kk, i * nf:(i + 1) * nf]
                for f in range(nf):
                    yr[f] += cz * xr[f]
                    yi[f] += cz * xi[f]
            for f in range(nf):
                out[o, i, f0 + f] = complex(yr[f], yi[f])


@njit(cache=True, parallel=True)
def hessenberg_sweep(H, L, R, D, sr, si, chunk, out, pivmin):  # pragma: no cover - compiled
    """``out = L (sI - H)^-1 R + D`` with ``H`` real upper Hessenberg.

    H : (n, n); L : (q, n); R : (n, r); D : (q, r); out : (q, r, N) complex;
    pivmin : (N,) receives the smallest ``|u_kk|`` of each frequency's LU.

    Gaussian elimination with partial pivoting (adjacent rows only) streamed
    row by row: ``w = L^-1 P^T R`` is carried along, and ``z^T U = L`` is
    solved column by column through the accumulator ``acc = z^T U`` of the
    rows already eliminated, so ``U`` is never stored and the workspace is
    O(n q). Then ``out = z^T w``. Cost ~ n^2 (1 + q) / 2 complex
    multiply-adds per frequency.
    """
    nfreq = sr.shape[0]
    nchunks = (nfreq + chunk - 1) // chunk
    for c in prange(nchunks):
        f0 = c * chunk
        f1 = min(nfreq, f0 + chunk)
        _hessenberg_block(H, L, R, D, sr, si, f0, f1, out, pivmin)


@njit(cache=True, error_model="numpy", nogil=True)
def hessenberg_points(H, L, R, D, sr, si, out, pivmin):  # pragma: no cover - compiled
    """:func:`hessenberg_sweep` on one thread: a few points, no thread start-up."""
    _hessenberg_block(H, L, R, D, sr, si, 0, sr.shape[0], out, pivmin)


@njit(cache=True, error_model="numpy")
def _hessenberg_block(H, L, R, D, sr, si, f0, f1, out, pivmin):  # pragma: no cover - compiled
    """Frequencies ``f0:f1`` of :func:`hessenberg_sweep` (a zero pivot gives inf/nan, as
    numpy does, rather than an exception)."""
    n = H.shape[0]
    q = L.shape[0]
    r = R.shape[1]
    cr = np.empty(n)
    ci = np.empty(n)
    ur = np.empty(n)
    ui = np.empty(n)
    ar = np.empty((q, n))
    ai = np.empty((q, n))
    wr = np.empty(r)
    wi = np.empty(r)
    pr = np.empty(r)
    pi = np.empty(r)
    yr = np.empty((q, r))
    yi = np.empty((q, r))
    for f in range(f0, f1):
        sre = sr[f]
        sim = si[f]
        for j in range(n):
            cr[j] = -H[0, j]
            ci[j] = 0.0
        cr[0] += sre
        ci[0] = sim
        for t in range(r):
            wr[t] = R[0, t]
            wi[t] = 0.0
        ar[:, :] = 0.0
        ai[:, :] = 0.0
        yr[:, :] = 0.0
        yi[:, :] = 0.0
        umin = np.inf
        for k in range(n):
            len1 = n - k - 1
            if k < n - 1:
                h = -H[k + 1, k]
                ckr = cr[k]
                cki = ci[k]
                hrow = H[k + 1, k + 1:]
                if abs(h) > np.sqrt(ckr * ckr + cki * cki):
                    # pivot row is row k+1 of sI - H: real but for its diagonal
                    ur[k] = h
                    ui[k] = 0.0
                    urk = ur[k + 1:]
                    uik = ui[k + 1:]
                    for jj in range(len1):
                        urk[jj] = -hrow[jj]
                        uik[jj] = 0.0
                    urk[0] += sre
                    uik[0] = sim
                    lr = ckr / h
                    li = cki / h
                    crk = cr[k + 1:]
                    cik = ci[k + 1:]
                    for jj in range(len1):
                        crk[jj] -= lr * urk[jj] - li * uik[jj]
                        cik[jj] -= lr * uik[jj] + li * urk[jj]
                    for t in range(r):
                        pr[t] = R[k + 1, t]
                        pi[t] = 0.0
                        wr[t] -= lr * pr[t]
                        wi[t] -= li * pr[t]
                else:
                    for jj in range(len1 + 1):
                        ur[k + jj] = cr[k + jj]
                        ui[k + jj] = ci[k + jj]
                    den = ckr * ckr + cki * cki
                    lr = h * ckr / den
                    li = -h * cki / den
                    crk = cr[k + 1:]
                    cik = ci[k + 1:]
                    urk = ur[k + 1:]
                    uik = ui[k + 1:]
                    for jj in range(len1):
                        crk[jj] = -hrow[jj] - (lr * urk[jj] - li * uik[jj])
                        cik[jj] = -(lr * uik[jj] + li * urk[jj])
                    crk[0] += sre
                    cik[0] += sim
                    for t in range(r):
                        pr[t] = wr[t]
                        pi[t] = wi[t]
                        wr[t] = R[k + 1, t] - (lr * pr[t] - li * pi[t])
                        wi[t] = -(lr * pi[t] + li * pr[t])
            else:
                ur[k] = cr[k]
                ui[k] = ci[k]
                for t in range(r):
                    pr[t] = wr[t]
                    pi[t] = wi[t]
            dkr = ur[k]
            dki = ui[k]
            den = dkr * dkr + dki * dki
            umin = min(umin, np.sqrt(den))
            urk = ur[k + 1:]
            uik = ui[k + 1:]
            for cq in range(q):
                # z = (L[c, k] - acc[c, k]) / u_kk
                er = L[cq, k] - ar[cq, k]
                ei = -ai[cq, k]
                zr = (er * dkr + ei * dki) / den
                zi = (ei * dkr - er * dki) / den
                ark = ar[cq, k + 1:]
                aik = ai[cq, k + 1:]
                for jj in range(len1):
                    ark[jj] += zr * urk[jj] - zi * uik[jj]
                    aik[jj] += zr * uik[jj] + zi * urk[jj]
                for t in range(r):
                    yr[cq, t] += zr * pr[t] - zi * pi[t]
                    yi[cq, t] += zr * pi[t] + zi * pr[t]
        pivmin[f] = umin
        for cq in range(q):
            for t in range(r):
                out[cq, t, f] = complex(yr[cq, t] + D[cq, t], yi[cq, t])


@njit(cache=True, nogil=True)
def real_to_complex_schur(T, Tr, Ti, rot):  # pragma: no cover - compiled
    """Complex triangular Schur form ``Tc = G^H T G`` of a real (standardised) one.

    T : (n, n) real quasi-triangular. Outputs: ``Tr``, ``Ti`` (n, n) real and
    imaginary parts of ``Tc``; ``rot`` (n, 2) complex, for each 2x2 block at
    rows (k, k+1) the first column ``(x1, x2)`` of its unitary rotation
    ``G_k = [[x1, -conj(x2)], [x2, conj(x1)]]`` (``(1, 0)`` elsewhere).
    O(n^2): one rotation of two rows and two columns per block.
    """
    n = T.shape[0]
    for i in range(n):
        rot[i, 0] = 1.0
        rot[i, 1] = 0.0
        for j in range(n):
            Tr[i, j] = T[i, j]
            Ti[i, j] = 0.0
    k = 0
    while k < n - 1:
        if T[k + 1, k] == 0.0:
            k += 1
            continue
        a = T[k, k]
        b = T[k, k + 1]
        cc = T[k + 1, k]
        d = T[k + 1, k + 1]
        disc = 0.25 * (a - d) * (a - d) + b * cc
        lam = complex(0.5 * (a + d), np.sqrt(max(-disc, 0.0)))
        # eigenvector [b, lam - a] of the block, normalised: first column of G
        x1 = complex(b, 0.0)
        x2 = lam - a
        nrm = np.sqrt(abs(x1) ** 2 + abs(x2) ** 2)
        x1 = x1 / nrm
        x2 = x2 / nrm
        rot[k, 0] = x1
        rot[k, 1] = x2
        # rows k, k+1 (columns j >= k): G^H [r0; r1]
        for j in range(k, n):
            r0 = complex(Tr[k, j], Ti[k, j])
            r1 = complex(Tr[k + 1, j], Ti[k + 1, j])
            u0 = np.conj(x1) * r0 + np.conj(x2) * r1
            u1 = -x2 * r0 + x1 * r1
            Tr[k, j] = u0.real
            Ti[k, j] = u0.imag
            Tr[k + 1, j] = u1.real
            Ti[k + 1, j] = u1.imag
        # columns k, k+1 (rows i <= k+1): [c0, c1] G
        for i in range(k + 2):
            c0 = complex(Tr[i, k], Ti[i, k])
            c1 = complex(Tr[i, k + 1], Ti[i, k + 1])
            u0 = c0 * x1 + c1 * x2
            u1 = -c0 * np.conj(x2) + c1 * np.conj(x1)
            Tr[i, k] = u0.real
            Ti[i, k] = u0.imag
            Tr[i, k + 1] = u1.real
            Ti[i, k + 1] = u1.imag
        Tr[k + 1, k] = 0.0
        Ti[k + 1, k] = 0.0
        k += 2


#: Eigenvectors computed together: each row of T is read once per block, and the
#: block's 16 complex partial sums stay in registers.
_EIG_BLOCK = 16


@njit(cache=True, parallel=True)
def triangular_eigenvectors(Tr, Ti, Wt, ks):  # pragma: no cover - compiled
    """Unit-norm eigenvectors of a complex upper triangular ``T = Tr + j Ti``.

    Wt : (n, n) complex output, row k the eigenvector of ``T[k, k]`` (entries
    k+1.. zero), i.e. ``W = Wt^T``, for the rows ``ks`` (int (nk,), increasing);
    other rows are left untouched (the caller fills conjugate partners).
    Row-oriented back substitution ``x_j = -sum_{i>j} T_ji x_i / (T_jj - lambda)``
    for blocks of :data:`_EIG_BLOCK` eigenvectors at once (the block index in
    the SIMD loop), with LAPACK-style guards: tiny pivots are raised to
    ``smin`` and a vector is rescaled before it can overflow. Cost
    ~ nk n^2 / 2 multiply-adds; the threads get equal shares (block t is
    paired with block nblk - 1 - t).
    """
    nk = ks.shape[0]
    nblk = (nk + _EIG_BLOCK - 1) // _EIG_BLOCK
    for t in prange((nblk + 1) // 2):
        _eigenvector_block(Tr, Ti, Wt, ks, t)
        if nblk - 1 - t != t:
            _eigenvector_block(Tr, Ti, Wt, ks, nblk - 1 - t)


@njit(cache=True, nogil=True)
def triangular_eigenvectors_serial(Tr, Ti, Wt, ks):  # pragma: no cover - compiled
    """:func:`triangular_eigenvectors` on the calling thread, without the GIL."""
    nk = ks.shape[0]
    nblk = (nk + _EIG_BLOCK - 1) // _EIG_BLOCK
    for t in range(nblk):
        _eigenvector_block(Tr, Ti, Wt, ks, t)


@njit(cache=True)
def _eigenvector_block(Tr, Ti, Wt, ks, blk):  # pragma: no cover - compiled
    """Eigenvectors ``ks[blk * _EIG_BLOCK:(blk + 1) * _EIG_BLOCK]`` (see above)."""
    n = Tr.shape[0]
    nbk = _EIG_BLOCK
    b0 = blk * nbk
    nb = min(ks.shape[0], b0 + nbk) - b0
    k1 = ks[b0 + nb - 1] + 1
    eps = 2.220446049250313e-16
    tiny = 1e-290
    Xr = np.zeros((k1, nbk))
    Xi = np.zeros((k1, nbk))
    kb = np.full(nbk, -1)
    lr = np.zeros(nbk)
    li = np.zeros(nbk)
    smin = np.ones(nbk)
    for b in range(nb):
        k = ks[b0 + b]
        kb[b] = k
        lr[b] = Tr[k, k]
        li[b] = Ti[k, k]
        smin[b] = max(eps * np.sqrt(lr[b] * lr[b] + li[b] * li[b]), tiny)
        Xr[k, b] = 1.0
    accr = np.empty(nbk)
    acci = np.empty(nbk)
    for j in range(k1 - 2, -1, -1):
        for b in range(nbk):
            accr[b] = 0.0
            acci[b] = 0.0
        rowr = Tr[j]
        rowi = Ti[j]
        for i in range(j + 1, k1):
            tr = rowr[i]
            ti = rowi[i]
            xr = Xr[i]
            xi = Xi[i]
            for b in range(nbk):
                accr[b] += tr * xr[b] - ti * xi[b]
                acci[b] += tr * xi[b] + ti * xr[b]
        for b in range(nb):
            if j >= kb[b]:
                continue                        # at or below the vector's own row: 1 or 0
            dr = Tr[j, j] - lr[b]
            di = Ti[j, j] - li[b]
            dd = np.sqrt(dr * dr + di * di)
            if dd < smin[b]:
                dr = smin[b]
                di = 0.0
                dd = smin[b]
            den = dd * dd
            vr = -(accr[b] * dr + acci[b] * di) / den
            vi = -(acci[b] * dr - accr[b] * di) / den
            av = np.sqrt(vr * vr + vi * vi)
            if av > _BIG:
                sc = 1.0 / av
                for i in range(j + 1, k1):
                    Xr[i, b] *= sc
                    Xi[i, b] *= sc
                vr *= sc
                vi *= sc
            Xr[j, b] = vr
            Xi[j, b] = vi
    for b in range(nb):
        k = kb[b]
        nrm = 0.0
        for i in range(k + 1):
            nrm += Xr[i, b] * Xr[i, b] + Xi[i, b] * Xi[i, b]
        nrm = 1.0 / np.sqrt(nrm)
        row = Wt[k]
        for i in range(k + 1):
            row[i] = complex(Xr[i, b] * nrm, Xi[i, b] * nrm)
        for i in range(k + 1, n):
            row[i] = 0.0


@njit(cache=True, nogil=True)
def conjugate_partners(Wt, rot, pairs):  # pragma: no cover - compiled
    """Fill row ``k+1`` of ``Wt`` from row ``k`` for each 2x2 block ``k`` in ``pairs``.

    ``A`` is real, so the eigenvector of ``conj(lambda)`` is the conjugate of
    that of ``lambda``; with ``V = R G W`` and ``R`` real this reads
    ``w_{k+1} = G^H conj(G) conj(w_k)``, ``G`` the block rotations ``rot``
    (unitary: the unit norm is kept). O(n) per pair.
    """
    n = Wt.shape[0]
    npair = pairs.shape[0]
    m00 = np.empty(npair, dtype=np.complex128)
    m01 = np.empty(npair, dtype=np.complex128)
    m10 = np.empty(npair, dtype=np.complex128)
    m11 = np.empty(npair, dtype=np.complex128)
    for q in range(npair):
        x1 = rot[pairs[q], 0]
        x2 = rot[pairs[q], 1]
        m00[q] = np.conj(x1) ** 2 + np.conj(x2) ** 2
        m01[q] = -np.conj(x1) * x2 + np.conj(x2) * x1
        m10[q] = -x2 * np.conj(x1) + x1 * np.conj(x2)
        m11[q] = x2 ** 2 + x1 ** 2
    for p in range(npair):
        k = pairs[p]
        src = Wt[k]
        dst = Wt[k + 1]
        for i in range(n):
            dst[i] = np.conj(src[i])
        for q in range(npair):
            kq = pairs[q]
            if kq > k:
                break
            c0 = dst[kq]
            c1 = dst[kq + 1]
            dst[kq] = c0 * m00[q] + c1 * m01[q]
            dst[kq + 1] = c0 * m10[q] + c1 * m11[q]
