"""One right-handed frame: a rotated model gives rotated responses, a mirrored one flips
the rotations (pseudo-vectors)."""

import error_bounds as eb
import numpy as np

from masst.parts.beam_fe import BeamSection, beam_model

SEC = BeamSection(E=7e10, G=2.7e10, A=1e-3, Iy=2e-6, Iz=5e-6, J=3e-6, mass_per_length=2.7)


def _rot(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    Kx = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * Kx + (1 - np.cos(angle)) * Kx @ Kx


def test_rotated_model_rotates_responses_and_mirror_flips_rotations():
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.2, 0.1], [2.0, 0.1, 0.4], [2.6, -0.3, 0.5]])
    load = np.array([120.0, -40.0, 300.0, 15.0, -20.0, 8.0])  # force and moment at the tip
    u, du = _static_oriented(pts, load, np.array([0.3, 0.2, 1.0]))
    R = _rot([0.2, -0.5, 1.0], 0.7)  # a proper rotation (det +1)
    # the orientation vector is rotated with the model so the sections are the same
    nodes = pts @ R.T
    fe_load = np.concatenate([R @ load[:3], R @ load[3:]])
    ur, dur = _static_oriented(nodes, fe_load, R @ np.array([0.3, 0.2, 1.0]))
    # each side within its solve's componentwise bound (the rotated geometry and loads are
    # rounded copies: part of the entries' gamma), the original's carried by |R|, plus the
    # product R u
    for sl in (slice(0, 3), slice(3, 6)):
        eb.assert_within(ur[sl], R @ u[sl], dur[sl] + np.abs(R) @ du[sl]
                         + eb.gamma(3) * np.abs(R) @ np.abs(u[sl]), "rotated")
    # mirror y -> -y (a left-handed reading of right-handed data): translations mirror,
    # rotations and moments, being pseudo-vectors, mirror with a sign flip
    S = np.diag([1.0, -1.0, 1.0])
    um, dum = _static_oriented(pts @ S, np.concatenate([S @ load[:3], -S @ load[3:]]),
                               S @ np.array([0.3, 0.2, 1.0]))
    # a mirror changes signs only (exact), so only the two solves' bounds remain
    eb.assert_within(um[:3], S @ u[:3], dum[:3] + du[:3], "mirrored translations")
    eb.assert_within(um[3:], -S @ u[3:], dum[3:] + du[3:], "mirrored rotations")
    # reading it without the flip (treating y-right data as y-left) gets the signs wrong
    assert np.abs(um[3:] - S @ u[3:]).max() > 1e-3 * np.abs(u[3:]).max()


def _static_oriented(points, load, orientation):
    nodes = {f"n{i}": tuple(p) for i, p in enumerate(points)}
    fe = beam_model(nodes, [(f"n{i}", f"n{i + 1}", SEC, tuple(orientation))
                            for i in range(len(points) - 1)])
    free = [i for i, d in enumerate(fe.dofs) if not d.startswith("n0.")]
    K = fe.K.toarray()[np.ix_(free, free)]
    tip = [fe.dofs.index(f"n{len(points) - 1}.{c}") for c in ("x", "y", "z", "rx", "ry", "rz")]
    f = np.zeros(fe.n_dof)
    f[tip] = load
    u = np.zeros(fe.n_dof)
    u[free] = np.linalg.solve(K, f[free])
    # componentwise (Skeel) bound of the LU solve plus the entries' rounding (element
    # rotation and assembly, gamma_64), and the loads' (a rotated copy, gamma_3):
    # |du| <= (c n eps + gamma_64) |K^-1| |K| |u| + gamma_3 |K^-1| |f|
    Ki = np.abs(np.linalg.inv(K))
    du = np.zeros(fe.n_dof)
    du[free] = ((eb.C_LAPACK * len(free) * eb.EPS + eb.gamma(64)) * Ki @ np.abs(K) @ np.abs(u[free])
                + eb.gamma(3) * Ki @ np.abs(f[free]))
    return u[tip], du[tip]
