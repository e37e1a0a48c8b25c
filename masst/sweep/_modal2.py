"""Decoupled second-order modes: factors, evaluation and exact values at roots.

Glossary
--------
nq
    Number of modes (half the state count).
w2, g
    Modal stiffness ``omega_k^2`` (rad^2/s^2) and damping ``2 zeta_k omega_k``
    (1/s): denominators ``d_k(s) = s^2 + g_k s + w2_k``.
alpha, beta
    Output and input sides of mode k's numerator, polynomials in ``s``:
    ``alpha_k(s) = a0 + a1 s + a2 s^2`` (p-vectors), ``beta_k(s) = b0 + b1 s``
    (m-vectors); ``G(s) = D' + sum_k alpha_k(s) beta_k(s)^T / d_k(s)``.
"""

from __future__ import annotations

import numpy as np

from . import _factors
from ._factors import EPS, _c, freq_chunk

#: Coefficients below this fraction of the largest of their kind (same output or
#: input, over the modes) count as zero when deciding whether a term stays finite
#: at a root: round-off of rigid-body modes is ~1e-14 of the flexible ones.
SNAP = 1e-9


class Numerator:
    """Factored modal numerators ``alpha`` (3, nq, p), ``beta`` (2, nq, m) and ``D'``."""

    def __init__(self, alpha, beta, D):
        self.alpha = np.asarray(alpha, dtype=float)
        self.beta = np.asarray(beta, dtype=float)
        self.D = np.asarray(D, dtype=float)
        if np.any(self.alpha[2]) and np.any(self.beta[1]):
            raise ValueError("numerator of degree 3 is not supported")

    def products(self):
        """``N0, N1, N2`` (nq, p, m) with ``alpha beta^T = N0 + N1 s + N2 s^2``."""
        a0, a1, a2 = (x[:, :, None] for x in self.alpha)
        b0, b1 = (x[:, None, :] for x in self.beta)
        return a0 * b0, a1 * b0 + a0 * b1, a2 * b0 + a1 * b1


class Modal2Factors:
    """Modes ``(s^2 + g_k s + w2_k) eta_k = beta_k(s)^T u``, ``y = sum alpha_k eta_k + D' u``.

    For ``A = [[0, I], [-X, -Y]]``: ``X = Psi diag(w2) Psi^-1`` and
    ``Psi^-1 Y Psi = diag(g)``; with ``B = [B1; B2]``, ``C = [C1, C2]``:
    ``alpha = C1 psi + s C2 psi``, ``beta = Psi^-1 ((s + g) B1 + B2)``,
    ``D' = D - C2 B1``.
    """

    kind = "modal2"

    def __init__(self, w2, g, Psi=None, solve=None, pole_tol: float = 1e3 * EPS,
                 numerator: Numerator | None = None):
        self.w2 = _c(w2, float)
        self.g = _c(g, float)
        self.Psi = Psi
        self.solve = solve
        self.nq = self.w2.size
        self.pole_tol = float(pole_tol)
        self.wscale = max(float(np.abs(self.w2).max(initial=0.0)), 1.0)
        self.gscale = max(float(np.abs(self.g).max(initial=0.0)), 1.0)
        self.fixed = numerator

    def numerator(self, B, C, D) -> Numerator:
        if self.fixed is not None:
            return self.fixed
        nq = self.nq
        B1, B2 = B[:nq], B[nq:]
        C1, C2 = C[:, :nq], C[:, nq:]
        b1 = self.solve(B1)
        b2 = self.solve(B2)
        alpha = np.stack([(C1 @ self.Psi).T, (C2 @ self.Psi).T, np.zeros((nq, C.shape[0]))])
        beta = np.stack([self.g[:, None] * b1 + b2, b1])
        return Numerator(alpha, beta, D - C2 @ B1)

    def evaluate(self, B, C, D, s):
        num = self.numerator(B, C, np.asarray(D, dtype=float))
        N0, N1, N2 = num.products()
        nq, p, m = N0.shape
        out = np.empty((p * m, s.size), dtype=complex)
        flat = [_c(N.reshape(nq, p * m)) for N in (N0, N1, N2)]
        _factors.kernel("modal2_sweep")(self.w2, self.g, *flat, _c(num.D, float).reshape(-1),
                              _c(s.real), _c(s.imag), freq_chunk(16 * p * m), out)
        out = out.reshape(p, m, s.size)
        mask = np.zeros(s.size, bool)
        for f in np.flatnonzero(self._root_hits(s)):
            out[:, :, f], mask[f] = self._limit(num, s[f])
        return out, mask

    # -- roots of the denominators on the grid ------------------------------------
    def _hits(self, s0: complex) -> np.ndarray:
        """Modes whose denominator vanishes at ``s0`` to working precision.

        At ``s0 = 0``: ``|w2_k| <= tol max|w2|`` (rigid-body modes); elsewhere
        ``|d_k(s0)| <= tol (|s0|^2 + |g_k s0| + |w2_k|)``.
        """
        if s0 == 0:
            return np.abs(self.w2) <= self.pole_tol * self.wscale
        d = s0 ** 2 + self.g * s0 + self.w2
        size = abs(s0) ** 2 + np.abs(self.g * s0) + np.abs(self.w2)
        return np.abs(d) <= self.pole_tol * size

    def _root_hits(self, s: np.ndarray) -> np.ndarray:
        hits = np.zeros(s.size, bool)
        zero = s == 0
        if np.any(zero):
            hits[zero] = bool(np.any(self._hits(0j)))
        for lo in range(0, s.size, 256):
            x = s[lo:lo + 256, None]
            d = x * x + self.g * x + self.w2
            size = np.abs(x) ** 2 + np.abs(self.g * x) + np.abs(self.w2)
            hits[lo:lo + 256] |= np.any(np.abs(d) <= self.pole_tol * size, axis=1) & (x[:, 0] != 0)
        return hits

    def _limit(self, num: Numerator, s0: complex):
        """Exact value at ``s0``, a root of some ``d_k``; ``inf`` where unbounded.

        A term ``alpha_i beta_j / d_k`` stays finite when the zeros of
        ``alpha_i`` and ``beta_j`` at ``s0`` (coefficients snapped with
        :data:`SNAP`) cancel the root's multiplicity; its value is then the
        next Taylor coefficient (l'Hopital).
        """
        alpha = _snap(num.alpha)
        beta = _snap(num.beta)
        hit = self._hits(s0)
        total = np.array(num.D, dtype=complex)
        keep = ~hit
        if np.any(keep):
            N0, N1, N2 = Numerator(num.alpha[:, keep], num.beta[:, keep], num.D).products()
            d = s0 ** 2 + self.g[keep] * s0 + self.w2[keep]
            total = total + ((N2 * s0 ** 2 + N1 * s0 + N0) / d[:, None, None]).sum(axis=0)
        unbounded = np.zeros(total.shape, bool)
        for k in np.flatnonzero(hit):
            a0, a1, a2 = alpha[:, k]
            b0, b1 = beta[:, k]
            if s0 == 0:
                P0 = np.outer(a0, b0)
                P1 = np.outer(a1, b0) + np.outer(a0, b1)
                P2 = np.outer(a2, b0) + np.outer(a1, b1)
                if abs(self.g[k]) <= self.pole_tol * self.gscale:     # d = s^2
                    ok = (P0 == 0) & (P1 == 0)
                    val = P2
                else:                                                  # d = s (s + g)
                    ok = P0 == 0
                    val = P1 / self.g[k]
            else:                                                      # simple root
                s1 = -self.g[k] - s0
                al = a0 + a1 * s0 + a2 * s0 ** 2
                be = b0 + b1 * s0
                al_zero = np.abs(al) <= SNAP * (np.abs(a0) + np.abs(a1 * s0) + np.abs(a2 * s0 ** 2))
                be_zero = np.abs(be) <= SNAP * (np.abs(b0) + np.abs(b1 * s0))
                al = np.where(al_zero, 0, al)
                be = np.where(be_zero, 0, be)
                dal = a1 + 2 * a2 * s0
                ok = al_zero[:, None] | be_zero[None, :]
                val = (np.outer(dal, be) + np.outer(al, b1)) / (s0 - s1)
            total = total + np.where(ok, val, 0.0)
            unbounded |= ~ok
        total[unbounded] = np.inf
        return total, bool(np.any(unbounded))


def _snap(coef: np.ndarray) -> np.ndarray:
    """Zero the coefficients below ``SNAP`` times the largest of their row over the modes.

    ``coef`` is (degree, nq, n_signals); each (degree, signal) is scaled on its own.
    """
    big = np.abs(coef).max(axis=1, keepdims=True)
    return np.where(np.abs(coef) <= SNAP * big, 0.0, coef)
