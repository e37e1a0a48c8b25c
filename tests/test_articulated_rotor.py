"""Tests of masst.parts.rotor.articulated and .blade (rotor in multiblade coordinates)."""

import numpy as np
import pytest
from error_bounds import (
    C_LAPACK,
    EPS,
    assert_within,
    eigenvalues_and_bounds,
    evaluate_bound,
    formula_error,
    mbc_average_bound,
)

from masst import Structure, couple, interconnect
from masst.errors import DimensionError, NameLookupError, ValidationError
from masst.parts.rotor import (
    HUB_DOFS,
    Blade,
    articulated_rotor,
    heave_coning_matrices,
    hub_load_system,
    swashplate_matrix,
)

OMEGA = 30.0


def blade_sec42():
    """The blade of the seed 001 hover model with the flap spring that gives nu_b = 1.04 at e = 0."""
    omega = 330 * 2 * np.pi / 60
    return Blade(mass=40.0, first_moment=120.0, inertia=480.0, hinge_offset=0.0, radius=6.0,
                 k_flap=(1.04 ** 2 - 1) * 480.0 * omega ** 2), omega


def test_reduces_to_the_heave_coning_model():
    # reference: the seed 001 hover model (collective flap + heave, e = 0, quasi-steady hover aero)
    blade, omega = blade_sec42()
    r = articulated_rotor(blade, n_blades=5, omega=omega, lock=8.3, lag=False, hub_dofs=["z"],
                          hub_mass=4000.0 - 5 * 40.0)
    M, C, K, F = heave_coning_matrices()
    idx = [r.coords.index("hub.z"), r.coords.index("beta_0")]
    ix = np.ix_(idx, idx)
    # the averaging's rounding (mbc_average_bound) + the closed form's few operations
    # (was rtol 1e-12: 20x looser)
    for got, want in ((r.M[ix], M), (r.C[ix], C), (r.K[ix], K), (r.Bf[idx, 0], F)):
        assert_within(got, want, mbc_average_bound(5) * np.abs(want).max() + formula_error(want))
    # cyclic flap does not move the hub vertically and collective pitch no cyclic flap
    cyc = [r.coords.index(c) for c in ("beta_1c", "beta_1s", "beta_2c", "beta_2s")]
    assert np.all(r.M[np.ix_(cyc, idx)] == 0) and np.all(r.Bf[cyc, 0] == 0)


def test_hover_cyclic_flapping_follows_the_swashplate():
    # reference: hover, e = 0, nu = 1: beta_1c = -theta_1s, beta_1s = theta_1c and
    # beta_0 = gamma theta_0 / 8 (Johnson, Helicopter Theory, hover flapping)
    b = Blade(mass=40.0, first_moment=120.0, inertia=480.0, hinge_offset=0.0, radius=6.0)
    r = articulated_rotor(b, n_blades=4, omega=OMEGA, lock=8.0, lag=False, hub_dofs=[])
    steady = np.linalg.solve(r.K, r.Bf)
    expected = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0], [0, 0, 0]])
    # K and Bf carry the averaging's rounding, the solve c n eps: times cond(K) (was 1e-12)
    bound = np.linalg.cond(r.K) * (2 * mbc_average_bound(4) + C_LAPACK * 4 * EPS)
    assert_within(steady, expected, bound * np.abs(expected).max(), "steady flapping")


@pytest.mark.parametrize("n_blades", [3, 4, 5, 7])
def test_rigid_rotor_hub_inertia_and_gyroscopic_terms(n_blades):
    # reference: a spinning rigid disc, polar inertia N J2, diametral N J2 / 2,
    # gyroscopic coupling C[rx, ry] = -C[ry, rx] = H = N J2 Omega, translations N m
    b = Blade.uniform(mass=50.0, radius=5.0, hinge_offset=0.25)
    r = articulated_rotor(b, n_blades=n_blades, omega=OMEGA, hub_mass=30.0,
                          hub_inertia=(4.0, 5.0, 6.0))
    J2 = b.inertia + 2 * b.hinge_offset * b.first_moment + b.hinge_offset ** 2 * b.mass
    h = [r.coords.index(f"hub.{c}") for c in HUB_DOFS]
    Mhh, Chh = r.M[np.ix_(h, h)], r.C[np.ix_(h, h)]
    Nm = n_blades * b.mass + 30.0
    expected = np.diag([Nm, Nm, Nm, n_blades * J2 / 2 + 4, n_blades * J2 / 2 + 5,
                        n_blades * J2 + 6])
    # averaging rounding + the closed forms' few operations (was rtol 1e-12, atol 1e-9)
    rel = mbc_average_bound(n_blades)
    assert_within(Mhh, expected, rel * np.abs(expected).max() + formula_error(expected, 8))
    H = n_blades * J2 * OMEGA
    assert_within([Chh[3, 4], Chh[4, 3]], [H, -H], rel * np.abs(r.C).max() + 8 * EPS * H)
    assert r.metadata["mbc_residual"] <= rel and not r.symmetric    # time invariant: rounding


def test_lag_frequency_and_profile_drag_damping():
    # reference: rotating lag frequency nu^2 = e S / I; lag collective damping from
    # drag N int rho c cd0 Omega (e + r) r^2 dr = N rho c cd0 Omega (e L^3/3 + L^4/4)
    b = Blade.uniform(mass=60.0, radius=6.0, hinge_offset=0.4)
    lock, cd0, a = 6.0, 0.01, 5.7
    r = articulated_rotor(b, n_blades=4, omega=OMEGA, lock=lock, cd0=cd0, lift_slope=a,
                          flap=False, hub_dofs=[])
    i0 = r.coords.index("zeta_0")
    rel = mbc_average_bound(4)
    want = b.lag_frequency_ratio(OMEGA) ** 2 * OMEGA ** 2
    assert_within(r.K[i0, i0] / r.M[i0, i0], want, (2 * rel + 16 * EPS) * want)
    L = b.radius - b.hinge_offset
    rho_c_cd0 = lock * b.inertia / b.radius ** 4 * cd0 / a
    expected = 4 * rho_c_cd0 * OMEGA * (b.hinge_offset * L ** 3 / 3 + L ** 4 / 4)
    assert_within(r.C[i0, i0], expected, rel * np.abs(r.C).max() + 16 * EPS * expected)


def test_delta3_stiffens_collective_flap():
    b, omega = blade_sec42()
    base = articulated_rotor(b, n_blades=5, omega=omega, lock=8.3, lag=False, hub_dofs=[])
    d3 = articulated_rotor(b, n_blades=5, omega=omega, lock=8.3, lag=False, hub_dofs=[],
                           delta3_deg=15.0)
    # reference: theta = theta_0 - tan(delta3) beta adds tan(delta3) F to the flap stiffness
    i = base.coords.index("beta_0")
    # both stiffnesses carry the averaging's rounding (relative to |K|, not to the difference)
    want = np.tan(np.deg2rad(15.0)) * base.Bf[i, 0]
    bound = (mbc_average_bound(5) * (np.abs(d3.K).max() + np.abs(base.K).max())
             + mbc_average_bound(5) * abs(want) + 8 * EPS * abs(want))
    assert_within(d3.K[i, i] - base.K[i, i], want, bound, "delta3")


def test_two_bladed_rotor_reports_its_periodicity():
    b = Blade.uniform(mass=40.0, radius=6.0, hinge_offset=0.3)
    r = articulated_rotor(b, n_blades=2, omega=OMEGA, lock=8.0)
    assert r.metadata["mbc_residual"] > 0.1
    assert r.coords[:2] == ("beta_0", "beta_d")


def test_tail_rotor_collective_only():
    b = Blade.uniform(mass=5.0, radius=1.2, hinge_offset=0.05)
    full = articulated_rotor(b, n_blades=4, omega=100.0, lock=4.0)
    tail = articulated_rotor(b, n_blades=4, omega=100.0, lock=4.0, controls=["theta_0TR"],
                             name="tail_rotor")
    assert tail.inputs == ("theta_0TR",)
    # the same column, but the products have 1 vs 3 columns (gemv vs gemm): rounding only
    assert_within(tail.Bf[:, 0], full.Bf[:, 0], 2 * mbc_average_bound(4) * np.abs(full.Bf).max())


def airframe_node():
    m = [2500.0, 2500.0, 2500.0, 3000.0, 8000.0, 7000.0]
    k = [2e6, 2.5e6, 3e6, 4e6, 5e6, 6e6]
    c = [2e3, 2e3, 3e3, 4e3, 5e3, 6e3]
    return Structure(np.diag(m), np.diag(c), np.diag(k), dofs=[f"hub.{d}" for d in HUB_DOFS],
                     name="airframe")


def test_couple_to_airframe_equals_hub_load_block_in_a_loop():
    # two independent assemblies of the same physics: mechanical coupling of the
    # rotor structure at the hub node, and the rotor as a load block in a signal loop
    rotor = articulated_rotor(Blade.uniform(40.0, 6.0, 0.3, c_lag=3000.0), n_blades=4,
                              omega=OMEGA, lock=8.0, cd0=0.01, hub_mass=50.0)
    air = airframe_node()
    mech = couple([air, rotor], [(f"airframe.hub.{c}", f"rotor.hub.{c}") for c in HUB_DOFS])
    mech_sys = mech.to_system(inputs=["rotor.theta_0"], outputs=["airframe.hub.z:acc"])
    p_mech, d_mech = eigenvalues_and_bounds(mech_sys.A)
    loads = hub_load_system(rotor, name="loads")
    kinds = ("disp", "vel", "acc")
    plant = air.to_system(inputs=[f"hub.{c}:force" for c in HUB_DOFS],
                          outputs=[f"hub.{c}:{k}" for k in kinds for c in HUB_DOFS])
    conns = [(f"airframe.hub.{c}:{k}", f"loads.hub.{c}:{k}") for k in kinds for c in HUB_DOFS]
    conns += [(f"loads.hub.{c}:force", f"airframe.hub.{c}:force") for c in HUB_DOFS]
    loop = interconnect([plant, loads], conns, inputs=["loads.theta_0"],
                        outputs=["airframe.hub.z:acc"])
    p_sig, d_sig = eigenvalues_and_bounds(loop.A)
    assert len(p_mech) == len(p_sig)
    # the same poles to both realizations' Wilkinson bounds (was 1e-7 |p|max: 400x looser)
    near = np.abs(p_mech[:, None] - p_sig[None, :]).argmin(axis=1)
    assert_within(p_mech, p_sig[near], d_mech + d_sig[near], "coupled vs signal-loop poles")
    # and the collective-to-heave FRF agrees to both solves' bounds (was 1e-9 relative)
    s = 2j * np.pi * np.array([1.0, 5.0, 20.0])
    assert_within([loop.evaluate(x)[0, 0] for x in s], [mech_sys.evaluate(x)[0, 0] for x in s],
                  evaluate_bound(mech_sys, s) + evaluate_bound(loop, s), "FRF")


def test_hub_axes_rotation_and_mirror():
    b = Blade.uniform(40.0, 6.0, 0.3)
    base = articulated_rotor(b, n_blades=4, omega=OMEGA, lock=8.0, hub_mass=100.0,
                             hub_inertia=(300.0, 300.0, 500.0))
    c, s = np.cos(0.6), np.sin(0.6)
    turned = articulated_rotor(b, n_blades=4, omega=OMEGA, lock=8.0, hub_mass=100.0,
                               hub_inertia=(300.0, 300.0, 500.0),
                               hub_axes=[[c, -s, 0], [s, c, 0], [0, 0, 1]])
    # a rotation about the shaft leaves an isotropic rotor's dynamics unchanged
    p0, p1 = base.to_system().poles(), turned.to_system().poles()
    gap = np.abs(p0[:, None] - p1[None, :])
    assert max(gap.min(axis=0).max(), gap.min(axis=1).max()) < 1e-7 * np.abs(p0).max()
    mirror = articulated_rotor(b, n_blades=4, omega=OMEGA, hub_axes=np.diag([1.0, -1.0, 1.0]))
    plain = articulated_rotor(b, n_blades=4, omega=OMEGA)
    i, j = mirror.coords.index("hub.rx"), mirror.coords.index("hub.ry")
    # a mirrored rotor turns clockwise: the gyroscopic coupling changes sign
    # the mirror's products are with +-1 and 0 (exact), the sums the same: bit for bit
    assert mirror.C[i, j] == -plain.C[i, j]


def test_blade_validation():
    with pytest.raises(ValidationError, match="no mass distribution"):
        Blade(mass=1.0, first_moment=10.0, inertia=10.0, hinge_offset=0.0, radius=5.0)
    with pytest.raises(ValidationError, match="hinge_offset 6.0 m must be smaller"):
        Blade(mass=1.0, first_moment=1.0, inertia=1.0, hinge_offset=6.0, radius=5.0)
    with pytest.raises(ValidationError, match="mass must be positive"):
        Blade(mass=0.0, first_moment=1.0, inertia=1.0, hinge_offset=0.0, radius=5.0)


def test_rotor_errors():
    b = Blade.uniform(40.0, 6.0, 0.3)
    with pytest.raises(ValidationError, match="mass matrix is singular"):
        articulated_rotor(Blade.uniform(40.0, 6.0), n_blades=4, omega=OMEGA)
    with pytest.raises(NameLookupError, match="unknown hub DOF 'w'"):
        articulated_rotor(b, n_blades=4, omega=OMEGA, hub_dofs=["z", "w"])
    with pytest.raises(ValidationError, match="controls needs 1"):
        articulated_rotor(b, n_blades=4, omega=OMEGA, controls=["a", "b"])
    with pytest.raises(ValidationError, match="omega must be positive"):
        articulated_rotor(b, n_blades=4, omega=0.0)
    with pytest.raises(ValidationError, match="at least one of flap and lag"):
        articulated_rotor(b, n_blades=4, omega=OMEGA, flap=False, lag=False)
    with pytest.raises(ValidationError, match="blade must be a Blade"):
        articulated_rotor("blade", n_blades=4, omega=OMEGA)
    with pytest.raises(ValidationError, match="hub_axes must be orthonormal"):
        articulated_rotor(b, n_blades=4, omega=OMEGA, hub_axes=np.ones((3, 3)))
    with pytest.raises(DimensionError, match="hub_axes must be a finite"):
        articulated_rotor(b, n_blades=4, omega=OMEGA, hub_axes=np.eye(2))
    with pytest.raises(ValidationError, match="n_controls must be 1 or 3"):
        swashplate_matrix(4, 0.0, 2)
    with pytest.raises(NameLookupError, match="unknown hub node 'mast'"):
        hub_load_system(articulated_rotor(b, n_blades=4, omega=OMEGA), hub_node="mast")
