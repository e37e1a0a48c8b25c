"""Seated body (masst.parts.biodynamics.torso): Boileau & Rakheja 4-DOF, user CMS body."""

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from error_bounds import C_LAPACK, EPS, assert_within, evaluate_bound, formula_error

from masst import Structure, couple
from masst.errors import NameLookupError, ValidationError
from masst.parts.biodynamics import SeatedBody, base_excitation, boileau_rakheja
from masst.parts.biodynamics.torso import body_chain

# the recalled table, from the seat surface up
MASS = [12.78, 8.62, 28.49, 5.31]
STIFF = [90000.0, 162800.0, 183000.0, 310000.0]
DAMP = [2064.0, 4585.0, 4750.0, 400.0]
FREQ = np.geomspace(0.3, 30.0, 40)


def recursion(w):
    """Impedance recursion from the free head down (no matrices): motion of each mass per
    seat-surface motion, and the apparent mass F / a at the seat surface."""
    z = [k + 1j * w * c for k, c in zip(STIFF, DAMP, strict=True)]
    D = [0j] * 4
    D[3] = -w ** 2 * MASS[3]
    for i in (2, 1, 0):
        D[i] = -w ** 2 * MASS[i] + z[i + 1] * D[i + 1] / (z[i + 1] + D[i + 1])
    t, out = 1.0, []
    for i in range(4):
        t = t * z[i] / (z[i] + D[i])
        out.append(t)
    return np.array(out), z[0] * D[0] / (z[0] + D[0]) / (-w ** 2)


def interior_impedance(w):
    """``K - w^2 M + i w C`` of the four body masses on a fixed seat surface (by hand)."""
    K = np.diag(np.add(STIFF, STIFF[1:] + [0.0])) - np.diag(STIFF[1:], 1) - np.diag(STIFF[1:], -1)
    C = np.diag(np.add(DAMP, DAMP[1:] + [0.0])) - np.diag(DAMP[1:], 1) - np.diag(DAMP[1:], -1)
    return K - w * w * np.diag(MASS) + 1j * w * C, K, C


def solve_rtol(w):
    """Relative bound of the partitioned base-excitation solve (LU, cond(Z) c n eps) plus
    the recursion's few dozen roundings, 64 eps (measured 17 eps over FREQ)."""
    Z = interior_impedance(w)[0]
    return np.linalg.cond(Z) * C_LAPACK * 4 * EPS + 64 * EPS


def peak(fun, lo=2.0, hi=8.0):
    """Frequency (Hz) and value of the maximum of |fun| on [lo, hi] (grid + bounded search)."""
    grid = np.linspace(lo, hi, 601)
    k = int(np.argmax([abs(fun(f)) for f in grid]))
    res = scipy.optimize.minimize_scalar(lambda f: -abs(fun(f)), bounds=(grid[k - 1], grid[k + 1]),
                                         method="bounded", options={"xatol": 1e-9})
    return res.x, -res.fun


def test_layout_and_data():
    body = boileau_rakheja()
    s = body.structure
    assert s.dofs == ("cushion.z", "pelvis.z", "lower_torso.z", "upper_torso.z", "head.z")
    np.testing.assert_array_equal(s.M, np.diag([0.0] + MASS))
    assert s.metadata["provenance"]["status"] == "recalled"
    # four table values summed (3 roundings) against the literal: 4 eps of the total
    assert sum(seg.mass for seg in body_chain().segments) == pytest.approx(55.2, rel=4 * EPS,
                                                                           abs=0)


def test_transmissibility_equals_independent_evaluation():
    r = base_excitation(boileau_rakheja().structure, "cushion.z", FREQ)
    for k, f in enumerate(FREQ):
        ref, am = recursion(2 * np.pi * f)
        got = [r.of(d)[k] for d in ("pelvis.z", "lower_torso.z", "upper_torso.z", "head.z")]
        rtol = solve_rtol(2 * np.pi * f)
        assert_within(got, ref, rtol * np.abs(ref).max(), f"{f:.3g} Hz")
        assert r.apparent_mass[k] == pytest.approx(am, rel=rtol, abs=0)


def test_coupled_to_a_floor_mass():
    # through couple() and the first-order System, as in an assembly
    floor = Structure([[2000.0]], [[0.0]], [[0.0]], dofs=["n.z"], name="floor")
    s = couple([floor, boileau_rakheja().structure], [("floor.n.z", "body.cushion.z")])
    sys = s.to_system(inputs=["floor.n.z:force"],
                      outputs=["floor.n.z:acc", "body.pelvis.z:acc", "body.upper_torso.z:acc",
                               "body.head.z:acc"])
    h_bound = evaluate_bound(sys, 2j * np.pi * FREQ[::4])
    for k, f in enumerate(FREQ[::4]):
        h = sys.evaluate(2j * np.pi * f)[:, 0]
        ref = recursion(2 * np.pi * f)[0][[0, 2, 3]]
        # the solve bound carried into h_i / h_0 (3e-11 ... 1e-8 relative; the old 1e-10
        # sat below it under 5 Hz) plus the recursion's rounding
        ratio = h_bound[k] * (1 + np.abs(h[1:]).max() / abs(h[0])) / abs(h[0])
        assert_within(h[1:] / h[0], ref, ratio + formula_error(ref, 64), f"{f:.3g} Hz")


def test_peaks_plausible_and_equal_to_reference():
    body = boileau_rakheja().structure

    def head(f):
        return base_excitation(body, "cushion.z", [f]).of("head.z")[0]

    def am(f):
        return base_excitation(body, "cushion.z", [f]).apparent_mass[0]

    f_head, t_head = peak(head)
    f_am, m_am = peak(am)
    # same peaks from the matrix-free recursion
    f_ref, t_ref = peak(lambda f: recursion(2 * np.pi * f)[0][3])
    f_amr, m_amr = peak(lambda f: recursion(2 * np.pi * f)[1])
    # a value error delta moves a maximum of curvature g''/g by sqrt(2 delta / |g''/g|)
    # (delta: solve_rtol, both sides; curvature by a 3-point difference), plus bounded
    # Brent's stopping tolerance sqrt(eps) |f| + xatol / 3; the values agree to 2 delta
    # plus the curvature times that shift squared (frequencies 1.6e-7, values 5e-14)
    for fun, f_pk, f_r, v, v_r in ((head, f_head, f_ref, t_head, t_ref),
                                   (am, f_am, f_amr, m_am, m_amr)):
        delta = 2 * solve_rtol(2 * np.pi * f_pk)
        g = [abs(fun(f_pk + x)) for x in (-1e-3, 0.0, 1e-3)]
        curv = abs(g[0] - 2 * g[1] + g[2]) / 1e-6 / g[1]
        d_f = 2 * (np.sqrt(2 * delta / curv) + np.sqrt(EPS) * f_pk + 1e-9 / 3)
        assert f_pk == pytest.approx(f_r, rel=0, abs=d_f)
        assert v == pytest.approx(v_r, rel=delta + curv * d_f ** 2, abs=0)
    # plausibility: principal resonance 4-6 Hz (ISO 5982 ranges); the recalled
    # self-check quotes ~1.78 at ~4.7 Hz and ~90 kg at ~4.6 Hz: found 1.7807 at 4.675 Hz,
    # 90.48 kg at 4.57 Hz
    assert 4.0 < f_head < 6.0 and 4.0 < f_am < 6.0
    # the self-check's quoted digits ("~1.78", "~4.7"): two half-units of the last digit
    assert t_head == pytest.approx(1.78, abs=0.01) and f_head == pytest.approx(4.7, abs=0.05)
    assert m_am == pytest.approx(90.0, abs=1.0) and f_am == pytest.approx(4.6, abs=0.05)
    # static apparent mass: the total supported mass (invariant)
    # a physical limit, not rounding: the O(w^2 m / k) term at 1e-3 Hz
    assert abs(am(1e-3)) == pytest.approx(sum(MASS), rel=1e-6)


def craig_bampton_body():
    """The same body as a user's reduced model: Craig-Bampton with the interface kept and
    the four fixed-interface modes (all kept, hence exact), physical outputs through Phi."""
    s = boileau_rakheja().structure
    M, C, K = s.M, s.C, s.K
    i = [1, 2, 3, 4]
    psi = -np.linalg.solve(K[np.ix_(i, i)], K[i, 0])       # static constraint mode
    w2, phi = scipy.linalg.eigh(K[np.ix_(i, i)], M[np.ix_(i, i)])
    T = np.zeros((5, 5))
    T[0, 0] = 1.0
    T[1:, 0] = psi
    T[1:, 1:] = phi
    return Structure(T.T @ M @ T, T.T @ C @ T, T.T @ K @ T, dofs=s.dofs, Phi=T,
                     coords=["cushion_z", "eta1", "eta2", "eta3", "eta4"], name="cms_body",
                     allow_singular_mass=True)  # the seat-surface DOF has no mass


def test_user_reduced_body():
    cms = SeatedBody(craig_bampton_body())
    r_cms = base_excitation(cms.structure, "cushion.z", FREQ)
    r_ref = base_excitation(boileau_rakheja().structure, "cushion.z", FREQ)
    # eigh and the congruence T^T (M, C, K) T perturb the model by c n eps |T|^2 (|K| +
    # w^2 |M| + w |C|) (backward stable); carried by |Z^-1|, plus either side's solve
    # (1e-12 ... 7e-12 relative; was 1e-9)
    T = craig_bampton_body().Phi
    for k, f in enumerate(FREQ):
        w = 2 * np.pi * f
        Z, K, C = interior_impedance(w)
        model = (np.linalg.norm(np.linalg.inv(Z), 2) * C_LAPACK * 5 * EPS
                 * np.linalg.norm(T, 2) ** 2
                 * (np.linalg.norm(K, 2) + w * w * max(MASS) + w * np.linalg.norm(C, 2)))
        rtol = model + 2 * solve_rtol(w)
        assert_within(r_cms.transmissibility[:, k], r_ref.transmissibility[:, k],
                      rtol * np.abs(r_ref.transmissibility[:, k]), f"{f:.3g} Hz")
        assert r_cms.apparent_mass[k] == pytest.approx(r_ref.apparent_mass[k], rel=rtol, abs=0)


def test_errors():
    s = boileau_rakheja().structure
    with pytest.raises(NameLookupError, match="unknown head DOF 'skull.z'"):
        SeatedBody(s, head="skull.z")
    with pytest.raises(ValidationError, match="must be a Structure"):
        SeatedBody("body")
    assert SeatedBody(s, pelvis=None).pelvis is None
    with pytest.raises(ValidationError, match="cushion -> pelvis"):
        boileau_rakheja(body_chain().__class__("seat", body_chain().segments))
    with pytest.raises(ValidationError, match="not a coordinate of its own"):
        base_excitation(craig_bampton_body(), "head.z", [1.0])
