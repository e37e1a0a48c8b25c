"""Tests of masst.trim.tracking (MAC, mode matching, tracking, projection onto a basis)."""

import numpy as np
import pytest
import scipy.linalg
from error_bounds import EPS

from masst import Structure, System
from masst.errors import DimensionError, ModeTrackingError, ValidationError
from masst.trim import ModelFamily, TrimParameter, mac, match_modes, project_modes, track_modes

P = TrimParameter("p", "")
Q = TrimParameter("q", "kg")
ZETA = 0.02


def chain_matrices(p, q=0.0, n=6):
    """Lumped chain ground-k1-m1-k2-...-mn, stiffnesses varying smoothly with p and q."""
    masses = 1.0 + 0.2 * np.arange(n) + 0.05 * q
    k = 1e4 * (1.0 + 0.3 * np.arange(n)) * (1.0 + 0.15 * p * np.linspace(1.0, -0.5, n))
    K = np.diag(k + np.append(k[1:], 0.0)) - np.diag(k[1:], 1) - np.diag(k[1:], -1)
    return np.diag(masses), K


def modal(w, phi, dofs, name="modal"):
    """Mass-normalised modal Structure: M = I, K = diag(w^2), C = diag(2 zeta w), force at dof 0."""
    return Structure(np.eye(len(w)), np.diag(2 * ZETA * w), np.diag(w * w), dofs=dofs, Phi=phi,
                     Bf=phi[:1].T, inputs=["f"], input_units=["N"],
                     coords=[f"mode{i}" for i in range(len(w))], name=name)


def eig_modes(M, K, n_modes):
    """Modes as a solver returns them: ascending frequency, arbitrary signs."""
    w2, V = scipy.linalg.eigh(K, M)
    return np.sqrt(w2[:n_modes]), V[:, :n_modes]


def aligned_chain_family(values, n_modes=4, q_values=None):
    """Truth: chain modes at each point with the sign of each shape continued from the
    previous point (no frequency crossings in a chain: the order is fixed)."""
    dofs = [f"n{i}.z" for i in range(6)]
    models, prev = [], None
    pts = values if q_values is None else [(p, q) for p in values for q in q_values]
    for pt in pts:
        p, q = (pt, 0.0) if q_values is None else pt
        w, V = eig_modes(*chain_matrices(p, q), n_modes)
        if prev is not None:
            V = V * np.where(np.sum(V * prev, axis=0) < 0, -1.0, 1.0)
        prev = V
        models.append(modal(w, V, dofs))
    if q_values is None:
        return ModelFamily.from_grid([P], [values], models, name="chain")
    grid = [models[i * len(q_values):(i + 1) * len(q_values)] for i in range(len(values))]
    return ModelFamily.from_grid([P, Q], [values, q_values], grid, name="chain")


def shuffle(family, seed, keep=(0,)):
    """Permute and sign-flip the modal coordinates of every point but ``keep`` (as an
    eigensolver would: the names ``mode0, mode1, ...`` stay in place)."""
    rng = np.random.default_rng(seed)
    out, perms, flips = [], [], []
    for i, m in enumerate(family):
        n = m.n_coords
        perm = np.arange(n) if i in keep else rng.permutation(n)
        sign = np.ones(n) if i in keep else rng.choice([-1.0, 1.0], n)
        ss = np.outer(sign, sign)
        out.append(m.replace(M=m.M[np.ix_(perm, perm)] * ss, C=m.C[np.ix_(perm, perm)] * ss,
                             K=m.K[np.ix_(perm, perm)] * ss, Phi=m.Phi[:, perm] * sign,
                             Bf=m.Bf[perm] * sign[:, None]))   # names stay positional
        perms.append(perm)
        flips.append(sign)
    return family.with_models(out), perms, flips


def assert_same_models(fam_a, fam_b):
    for a, b in zip(fam_a, fam_b, strict=True):
        for k in ("M", "C", "K", "Phi", "Bf"):
            assert np.array_equal(getattr(a, k), getattr(b, k)), k
        assert a.coords == b.coords


# -- MAC ----------------------------------------------------------------------------------
def test_mac_closed_forms():
    a = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    b = np.array([[2.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    # reference: MAC(e1, 2 e1) = 1, MAC(e1, e1 + e2) = 1/2, zero shapes give 0
    # (dot products of 3-vectors and one division: 4 eps)
    assert np.allclose(mac(a, b), [[1.0, 0.5, 0.0], [0.0, 0.5, 0.0]], rtol=0, atol=4 * EPS)
    with pytest.raises(DimensionError, match="same n_dof"):
        mac(a, np.ones((2, 2)))


def test_mass_weighted_mac_of_mass_normalised_modes_is_identity():
    M = np.array([[2.0, 0.5, 0.0], [0.5, 1.0, 0.2], [0.0, 0.2, 1.5]])
    K = np.array([[300.0, -100, 0], [-100, 200, -100], [0, -100, 100]])
    _, V = scipy.linalg.eigh(K, M)
    # reference: eigh returns M-orthonormal vectors, V' M V = I, so the M-weighted MAC is I
    # the diagonal is 1 to the MAC's rounding; off the diagonal the square of eigh's
    # M-orthogonality error, c n eps cond(M)
    orth = 10 * 3 * EPS * np.linalg.cond(M)
    assert np.allclose(mac(V, V, weight=M), np.eye(3), rtol=0, atol=8 * EPS + orth ** 2)
    assert np.abs(mac(V, V) - np.eye(3)).max() > 1e-3           # the plain MAC is not
    with pytest.raises(DimensionError, match=r"weight has shape \(2, 2\) but should be \(3, 3\)"):
        mac(V, V, weight=np.eye(2))
    with pytest.raises(ValidationError, match="finite symmetric"):
        mac(V, V, weight=np.triu(np.ones((3, 3))))


def test_match_modes_restores_a_signed_permutation():
    _, V = eig_modes(*chain_matrices(0.3), 5)
    perm, sign = np.array([3, 0, 4, 1, 2]), np.array([1.0, -1.0, -1.0, 1.0, -1.0])
    order, signs, m = match_modes(V, V[:, perm] * sign)
    # reference: the applied permutation: shuffled column j holds original mode perm[j]
    assert order.tolist() == np.argsort(perm).tolist()
    assert signs.tolist() == sign[np.argsort(perm)].tolist()
    assert m.shape == (5, 5)
    with pytest.raises(DimensionError, match="2 shapes cannot match 5"):
        match_modes(V, V[:, :2])


# -- tracking --------------------------------------------------------------------------------
@pytest.mark.parametrize("along", ["reference", "neighbours"])
def test_shuffled_and_sign_flipped_family_is_restored(along):
    truth = aligned_chain_family(np.linspace(0.0, 1.0, 6))
    shuffled, perms, flips = shuffle(truth, seed=11)
    res = track_modes(shuffled, along=along)
    # reference: the truth family (same shapes, order and signs as point 0); signed
    # permutations are exact, so the comparison is bitwise
    assert_same_models(res.family, truth)
    for p in range(truth.n_points):
        assert res.order[p].tolist() == np.argsort(perms[p]).tolist()
        assert res.signs[p].tolist() == flips[p][np.argsort(perms[p])].tolist()
    assert res.ok and res.failures == () and len(res.crossings) == 0
    assert np.all(res.matched_mac > 0.9)
    if along == "reference":
        assert res.matched_to.tolist() == [-1, 0, 0, 0, 0, 0]
    else:
        assert res.matched_to.tolist() == [-1, 0, 1, 2, 3, 4]
    # the untracked family shows swapped coordinates; the tracked one is clean
    assert not shuffled.continuity().ok and res.family.continuity().ok


def test_tracking_on_a_grid_from_another_reference():
    truth = aligned_chain_family(np.linspace(0.0, 1.0, 4), q_values=np.array([0.0, 1.0, 2.0]))
    ref = 5
    shuffled, perms, flips = shuffle(truth, seed=3, keep=(ref,))
    res = track_modes(shuffled, reference=ref, along="neighbours")
    # reference: the truth family, whose signs at the reference agree with the other points
    assert_same_models(res.family, truth)
    assert res.matched_to[ref] == -1
    # breadth-first over grid neighbours: every parent is a grid neighbour of its child
    edges = {tuple(sorted(e)) for e in truth.neighbours()[0].tolist()}
    for child, parent in enumerate(res.matched_to):
        if parent >= 0:
            assert tuple(sorted((child, int(parent)))) in edges
    path = [ref] + [i for i in range(truth.n_points) if i != ref]
    assert_same_models(track_modes(shuffled, reference=ref, along="neighbours", path=path).family,
                       truth)


def test_planted_crossing_is_reported_and_followed():
    dofs = ["a1.z", "a2.z", "b1.z", "b2.z"]
    Ka = np.array([[2.0, -1.0], [-1.0, 1.0]]) * 400.0
    Kb = np.array([[2.0, -1.0], [-1.0, 1.0]]) * 100.0
    scales = np.linspace(1.0, 6.5, 6)                        # chain b stiffens with p
    models = []
    for s in scales:
        K = scipy.linalg.block_diag(Ka, s * Kb)
        w, V = eig_modes(np.eye(4), K, 4)                    # sorted: the order changes
        models.append(modal(w, V, dofs))
    fam = ModelFamily.from_grid([P], [scales], models, name="two")
    res = track_modes(fam, along="neighbours")
    # reference: chains a and b are uncoupled, their shapes do not change: MAC = 1
    # (1 - cos^2 of the shapes' rounding angle is second order; the MAC's own rounding is
    # a few eps)
    assert res.ok and np.allclose(res.matched_mac, 1.0, atol=16 * EPS)
    # reference: closed form, chain eigenvalues w^2 = k (3 -+ sqrt 5) / 2; at point 0
    # (scale 1) the sorted order is b1 (6.18), a1 (12.36), b2 (16.18), a2 (32.36) rad/s
    lam = np.array([(3 - np.sqrt(5)) / 2, (3 + np.sqrt(5)) / 2])
    f = res.frequency_hz * 2 * np.pi
    expected = np.column_stack([np.sqrt(100 * scales * lam[0]), np.full(6, np.sqrt(400 * lam[0])),
                                np.sqrt(100 * scales * lam[1]), np.full(6, np.sqrt(400 * lam[1]))])
    # Weyl: each lam = w^2 within c n eps |K| (|K| the largest lam of the point), and
    # w = sqrt(lam) halves that relative error
    rel = 10 * 4 * EPS * (expected.max(axis=1, keepdims=True) / expected) ** 2 / 2 + 4 * EPS
    assert np.all(np.abs(f - expected) <= rel * expected)
    # b_i / a_i = sqrt(scale) / 2: both pairs cross at scale 4, between points 2 and 3
    assert res.crossings.tolist() == [[2, 3, 0, 1], [2, 3, 2, 3]]
    assert any("modes 0 ('mode0') and 1 ('mode1') cross in frequency between point 2 (p=3.2) "
               "and point 3 (p=4.3)" in m for m in res.messages)
    # the frequency-sorted input family has swapped coordinates, the tracked one does not
    assert not fam.continuity().ok and res.family.continuity().ok


def rotated_family(angles_deg):
    dofs = ["a.z", "b.z"]
    models = []
    for th in np.radians(angles_deg):
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        models.append(Structure(np.eye(2), np.zeros((2, 2)), np.diag([4.0, 9.0]), dofs=dofs,
                                Phi=R, name="mix"))
    return ModelFamily.from_grid([P], [np.arange(len(angles_deg), dtype=float)], models,
                                 name="mix")


def test_mixing_modes_fail_beyond_the_threshold():
    fam = rotated_family([0.0, 2.0, 4.0, 49.0, 51.0])
    with pytest.raises(ModeTrackingError, match=r"family 'mix': 2 modes could not be tracked:\n"
                                                r"  point 3 \(p=3\): mode 0 \('q0'\) best match "
                                                r"MAC 0.500 < 0.8 against point 2") as info:
        track_modes(fam, along="neighbours")
    report = info.value.report
    # reference: MAC of shapes rotated by 45 degrees is cos^2(45 deg) = 1/2
    # (cos and sin rounded, then the MAC's products: 8 eps)
    assert report.matched_mac[3] == pytest.approx([0.5, 0.5], abs=8 * EPS)
    assert report.matched_mac[4] == pytest.approx([np.cos(np.radians(2)) ** 2] * 2, abs=8 * EPS)
    res = track_modes(fam, along="reference", on_failure="report")
    assert not res.ok and len(res.failures) == 4 and "4 failed matches" in str(res)


def test_extra_coordinates_are_dropped_and_reported():
    truth = aligned_chain_family(np.linspace(0.0, 1.0, 3), n_modes=3)
    w, V = eig_modes(*chain_matrices(1.0), 5)
    richer = modal(w, V, truth.model(0).dofs)
    fam = truth.with_models([truth.model(0), truth.model(1), richer])
    res = track_modes(fam)
    assert res.family.model(2).n_coords == 3 and res.family.problems() == ()
    # reference: the truth point 2 (the 3 lowest modes, signs continued from point 1)
    for k in ("M", "K", "Phi"):
        assert np.allclose(getattr(res.family.model(2), k), getattr(truth.model(2), k),
                           rtol=0, atol=1e-12)
    assert any("coordinates [3, 4] match no reference mode" in m for m in res.messages)


def test_tracking_errors():
    fam = aligned_chain_family(np.linspace(0.0, 1.0, 3))
    sysfam = ModelFamily([P], [0.0, 1.0], [System.gain(1.0), System.gain(2.0)], name="g")
    with pytest.raises(ValidationError, match="family 'g' holds Systems"):
        track_modes(sysfam)
    with pytest.raises(ValidationError, match="expected a ModelFamily"):
        track_modes([fam.model(0)])
    with pytest.raises(DimensionError, match=r"reference 7 is not a point index \(0..2\)"):
        track_modes(fam, reference=7)
    with pytest.raises(ValidationError, match="along must be 'reference' or 'neighbours'"):
        track_modes(fam, along="path")
    with pytest.raises(ValidationError, match="path is used with along='neighbours' only"):
        track_modes(fam, path=[0, 1, 2])
    with pytest.raises(ValidationError, match="path must list each of the 3 points once"):
        track_modes(fam, along="neighbours", path=[0, 2])
    with pytest.raises(ValidationError, match="on_failure must be"):
        track_modes(fam, on_failure="ignore")
    with pytest.raises(DimensionError, match="weight has shape"):
        track_modes(fam, weight=np.eye(3))
    small = fam.with_models([fam.model(0), fam.model(1).replace(
        M=np.eye(2), C=np.eye(2), K=np.eye(2), Phi=fam.model(1).Phi[:, :2], Bf=np.zeros((2, 1)),
        coords=["a", "b"]), fam.model(2)])
    with pytest.raises(DimensionError, match=r"points \[1\] have fewer coordinates than the 4"):
        track_modes(small)
    other = fam.model(1).replace(dofs=[f"m{i}.z" for i in range(6)])
    with pytest.raises(ValidationError, match=r"point 1 \(p=0.5\) has physical DOFs that differ"):
        track_modes(fam.with_models([fam.model(0), other, fam.model(2)]))


# -- projection onto a common basis ---------------------------------------------------------
def test_projection_of_mixed_bases_spanning_one_subspace_is_exact():
    dofs = [f"n{i}.z" for i in range(6)]
    M, K = chain_matrices(0.4)
    w, V = eig_modes(M, K, 3)
    truth = modal(w, V, dofs)
    rng = np.random.default_rng(2)
    models = [truth]
    cond_t = 1.0
    for _ in range(3):     # the same 3 modes in another (non-orthogonal) basis at each point
        T = rng.normal(size=(3, 3)) + 3 * np.eye(3)
        Ti = np.linalg.inv(T)
        cond_t = max(cond_t, np.linalg.cond(T))
        models.append(truth.replace(M=Ti.T @ truth.M @ Ti, C=Ti.T @ truth.C @ Ti,
                                    K=Ti.T @ truth.K @ Ti, Phi=truth.Phi @ Ti,
                                    Bf=Ti.T @ truth.Bf, coords=["x0", "x1", "x2"]))
    fam = ModelFamily([P], [0.0, 1.0, 2.0, 3.0], models, name="mixed")
    res = project_modes(fam)
    # reference: the point-0 model (a change of coordinates within one subspace is exact);
    # tolerance: the rounding of forming T^-T X T^-1 and of undoing it by the projection's
    # least squares, c n eps cond(T)^2 |X| (each side's products and solves)
    tol = 10 * 6 * EPS * cond_t ** 2
    for m in res.family:
        assert m.coords == truth.coords
        for k in ("M", "C", "K", "Phi", "Bf"):
            assert np.allclose(getattr(m, k), getattr(truth, k), rtol=0,
                               atol=tol * np.abs(getattr(truth, k)).max()), k
    assert np.all(res.residual <= tol) and len(res.transforms) == 4
    weighted = project_modes(fam, weight=M)
    assert np.all(weighted.residual <= tol * np.linalg.cond(M))


def test_projection_residual_measures_the_lost_subspace():
    th = np.radians(30.0)
    s0 = Structure([[1.0]], [[0.0]], [[4.0]], dofs=["a.z", "b.z"], Phi=[[1.0], [0.0]])
    s1 = s0.replace(Phi=[[np.cos(th)], [np.sin(th)]])
    res = project_modes(ModelFamily([P], [0.0, 1.0], [s0, s1]))
    # reference: fitting e1 with t (cos, sin): t = cos(th), residual |sin(th)| (closed form)
    # (a 2-vector least-squares fit and its residual: a few roundings, 4-8 eps)
    assert res.transforms[1][0, 0] == pytest.approx(np.cos(th), rel=4 * EPS)
    assert res.residual[1] == pytest.approx(np.sin(th), rel=8 * EPS)
    assert res.family.model(1).K[0, 0] == pytest.approx(4.0 * np.cos(th) ** 2, rel=8 * EPS)
    s2 = s0.replace(Phi=[[np.cos(2 * th)], [np.sin(2 * th)]])
    basis = project_modes(ModelFamily([P], [0.0, 1.0], [s1, s2]), basis=[[0.0], [1.0]])
    # reference: fitting e2 with t (cos, sin) leaves |cos| (closed form)
    assert basis.residual.tolist() == pytest.approx([np.cos(th), abs(np.cos(2 * th))], rel=8 * EPS)
    assert basis.family.model(0).coords == ("b0",)
    with pytest.raises(ValidationError, match=r"shapes of point 0 \(p=0\) cannot represent the "
                                              r"whole basis"):
        project_modes(ModelFamily([P], [0.0, 1.0], [s0, s1]), basis=[[0.0], [1.0]])


def test_projection_errors():
    s0 = Structure(np.eye(2), np.zeros((2, 2)), np.eye(2), dofs=["a.z", "b.z"])
    flat = s0.replace(Phi=[[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(ValidationError, match=r"shapes of point 1 \(p=1\) are linearly dependent"):
        project_modes(ModelFamily([P], [0.0, 1.0], [s0, flat]))
    with pytest.raises(DimensionError, match=r"basis has shape \(3, 1\) but should be \(2, "):
        project_modes(ModelFamily([P], [0.0, 1.0], [s0, s0]), basis=np.ones((3, 1)))
    with pytest.raises(DimensionError, match="reference -1 is not a point index"):
        project_modes(ModelFamily([P], [0.0, 1.0], [s0, s0]), reference=-1)
    with pytest.raises(ValidationError, match="holds Systems"):
        project_modes(ModelFamily([P], [0.0], [System.gain(1.0)]))
