"""Seed 001 preliminary stability assessment reproduced as a study.

Heave-coning hover model (domain spec 4.2) closed through each of the six seed 001 BDFT
sets (Table 3, unit-DC-gain reading of domain spec 6.4) and gear ratios 0.5, 0.7, 0.9, 1.1.
The paper's Table 5 is withheld; what it says in words: the critical gear ratio is near 1
for both pilots, and the margins are negative for G > 1.
"""

import control as ct
import error_bounds as eb
import numpy as np
import pytest

import masst.library
from masst import System, interconnect
from masst.parts.rotor import heave_coning_system
from masst.stability import margins, pilot_vehicle_loop, population_study

GEARS = (0.5, 0.7, 0.9, 1.1)
RUNS = {  # seed 001 Table 3 (domain spec 6.4): mu deg/g, Tz s, xi, w0 Hz
    "NP-01/run1": (-10.95, 0.34, 0.29, 2.42), "NP-01/run2": (-24.41, 0.17, 0.28, 2.65),
    "NP-01/run3": (-21.70, 0.15, 0.34, 2.56), "PP-02/run1": (-11.44, 0.54, 0.47, 2.32),
    "PP-02/run2": (-2.18, 2.59, 0.40, 2.44), "PP-02/run3": (-15.76, 0.29, 0.32, 2.72),
}
F = np.geomspace(0.1, 20.0, 60)


def plant_from_spec(delta3_deg=None):
    """domain spec 4.2, written out here independently of masst.parts.rotor."""
    mh, nb, R, om, gam, Sb, Ib, nu = 4000.0, 5, 6.0, 330 * 2 * np.pi / 60, 8.3, 120.0, 480.0, 1.04
    M = np.array([[mh, nb * Sb], [nb * Sb, nb * Ib]])
    C = nb * gam * om * Ib / (24 * R**2) * np.array([[6, 4 * R], [4 * R, 3 * R**2]])
    K = nb * om**2 * Ib * np.array([[0, 0], [0, nu**2]])
    Fv = nb * om**2 * gam * Ib / (24 * R) * np.array([4, 3 * R])
    if delta3_deg is not None:
        K = K + np.outer(Fv, [0, np.tan(np.radians(delta3_deg))])
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ K, -Mi @ C]])
    B = np.r_[0, 0, Mi @ Fv][:, None]
    Cz = np.r_[-(Mi @ K)[0], -(Mi @ C)[0]][None, :]
    return ct.ss(A, B, Cz, [[(Mi @ Fv)[0]]])


def bdft_from_spec(mu, tz, xi, f0):
    w0 = 2 * np.pi * f0
    k = mu * np.pi / 180 / 9.80665           # deg/g -> rad/(m/s^2)
    return ct.tf([k * tz * w0**2, k * w0**2], [1, 2 * xi * w0, w0**2, 0])


@pytest.fixture(scope="module")
def study():
    return population_study(heave_coning_system(), library="bdft/seed001/")


@pytest.fixture(scope="module")
def study_delta3():
    return population_study(heave_coning_system(delta3_deg=15.0), library="bdft/seed001/")


def _ss_bound(sys, s):
    """Solve bound of a python-control state space evaluated at ``s``, doubled for forming
    its matrices from the spec (a 2x2 inverse and products: far fewer roundings per entry
    than the solve's c n eps backward error)."""
    return 2 * eb.transfer_bound(sys.A, sys.B, sys.C, s, sys.D)


def _tf_bound(tf, s):
    """Horner bound of a python-control transfer function ``num / den`` at ``s``, with each
    coefficient's own rounding (products of mu, pi, tz, w0: gamma(8) relative)."""
    num, den = tf.num[0][0], tf.den[0][0]
    h = np.polyval(num, s) / np.polyval(den, s)
    d_num = eb.polynomial_eval_bound(num, s) + eb.gamma(8) * np.polyval(np.abs(num), abs(s))
    d_den = eb.polynomial_eval_bound(den, s) + eb.gamma(8) * np.polyval(np.abs(den), abs(s))
    return (d_num + abs(h) * d_den) / abs(np.polyval(den, s)) + eb.EPS * abs(h)


def test_models_match_the_spec():
    plant = heave_coning_system()
    ref = plant_from_spec()
    s = 2j * np.pi * F
    # both realizations' solve bounds (each formed from the spec in a few roundings)
    eb.assert_within([plant.evaluate(x)[0, 0] for x in s], ref(s).ravel(),
                     2 * eb.evaluate_bound(plant, s) + _ss_bound(ref, s), "heave-coning plant")
    for key, row in RUNS.items():
        h = masst.library.get(f"bdft/seed001/{key}")
        ref_h = bdft_from_spec(*row)
        eb.assert_within([h.evaluate(x)[0, 0] for x in s], ref_h(s).ravel(),
                         2 * eb.evaluate_bound(h, s) + [_tf_bound(ref_h, x) for x in s], key)


def test_study_table_shape(study):
    assert study.pilots == tuple(f"bdft/seed001/{k}" for k in RUNS)
    assert study.gear_ratios == GEARS
    assert len(study.rows) == 6 * 4
    assert "G_crit" in study.table().splitlines()[0]


@pytest.mark.parametrize("key", list(RUNS))
def test_critical_gear_ratio_per_run(study, key):
    name = f"bdft/seed001/{key}"
    crit = next(c for c in study.critical if c.pilot == name)
    # independent reference: python-control's stability_margins on the unit-gear loop
    # L = -H_ztheta H_BDFT built from the spec (5 states after cancellation: small, accurate)
    L1 = -plant_from_spec() * bdft_from_spec(*RUNS[key])
    gm, _, _, wpc, _, _ = ct.stability_margins(ct.minreal(ct.tf(L1), verbose=False))
    # empirical tolerance: python-control's route (state space -> polynomials by slycot's
    # tb04ad, minreal's root cancellation, np.roots) has no stated error bound; measured
    # 2e-13 relative. The bounded check against the spec follows.
    assert crit.critical_gear_ratio == pytest.approx(gm, rel=1e-7)
    assert crit.freq_hz == pytest.approx(wpc / (2 * np.pi), rel=1e-7)
    # bounded: at the critical gear ratio G and the crossing pole's frequency w the spec's
    # loop satisfies G L1(jw) = -1, to G's bound (either route critical_gains takes), the
    # pole's bound d_w carried by |dL1/ds|, and the spec's own evaluation error
    loop = pilot_vehicle_loop(heave_coning_system(), masst.library.get(name), 1.0).loop
    d_g, pole, d_pole = max((eb.critical_gain_routes_bound(loop.A, loop.B, loop.C,
                                                           crit.critical_gear_ratio, loop.D,
                                                           route=r_) for r_ in
                             ("crossing", "abscissa")), key=lambda b: b[0])
    w = 2 * np.pi * crit.freq_hz
    P, H = plant_from_spec(), bdft_from_spec(*RUNS[key])
    p, dp = eb.transfer_and_derivative(P.A, P.B, P.C, 1j * w, P.D)
    num, den = H.num[0][0], H.den[0][0]
    h = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
    dh = (np.polyval(np.polyder(num), 1j * w) - h * np.polyval(np.polyder(den), 1j * w)) \
        / np.polyval(den, 1j * w)
    L, dL = -p * h, -(dp * h + p * dh)
    d_L = abs(h) * float(_ss_bound(P, 1j * w)[0]) + abs(p) * _tf_bound(H, 1j * w) + 2 * eb.EPS * abs(L)
    G = crit.critical_gear_ratio
    eb.assert_within(G * L, -1.0, abs(L) * d_g + G * abs(dL) * d_pole + G * d_L + 4 * eb.EPS,
                     "G L1(jw) = -1")
    rows = [r for r in study.rows if r.pilot == name]
    for r in rows:
        m = r.margins
        # stable exactly below the critical gear ratio
        assert m.stable == (r.gear_ratio < crit.critical_gear_ratio)
        # invariant of the linear loop: GM(G) = GM(1) / G, to the gain margin's bound at G
        # and the critical gear ratio's, in dB (20 / ln 10 per relative error)
        lg = pilot_vehicle_loop(heave_coning_system(), masst.library.get(name),
                                r.gear_ratio).loop
        d_gm = eb.gain_margin_bound(lg.A, lg.B, lg.C, 2 * np.pi * m.phase_crossover_hz, lg.D)
        want = 20 * np.log10(crit.critical_gear_ratio / r.gear_ratio)
        eb.assert_within(m.gain_margin_db, want,
                         20 / np.log(10) * (d_gm / m.gain_margin + d_g / G)
                         + 8 * eb.EPS * abs(want), "GM(G) = GM(1) / G in dB")
    # the paper: critical G near 1, negative margins for G > 1 (here: below 1 for every run)
    assert 0.5 < crit.critical_gear_ratio < 1.0
    g11 = next(r for r in rows if r.gear_ratio == 1.1).margins
    assert g11.gain_margin_db < 0 and g11.phase_margin_deg < 0 and not g11.stable


def test_both_pilots_similar_on_average(study):
    crit = {c.pilot: c.critical_gear_ratio for c in study.critical}
    np_mean = np.mean([v for k, v in crit.items() if "NP-01" in k])
    pp_mean = np.mean([v for k, v in crit.items() if "PP-02" in k])
    # "on average the two pilots exhibit similar behaviour" (seed 001)
    assert abs(np_mean - pp_mean) < 0.1
    assert 0.7 < np_mean < 1.0 and 0.7 < pp_mean < 1.0


def test_pitch_flap_coupling_option(study, study_delta3):
    # delta3 = 15 deg (listed in seed 001 Table 4, absent from its equations) raises every
    # critical gear ratio; the per-pilot means then straddle 1
    base = {c.pilot: c.critical_gear_ratio for c in study.critical}
    d3 = {c.pilot: c.critical_gear_ratio for c in study_delta3.critical}
    for k in base:
        assert d3[k] > base[k]
    # reference for one run: python-control on the spec matrices with delta3
    L1 = -plant_from_spec(15.0) * bdft_from_spec(*RUNS["NP-01/run1"])
    gm = ct.stability_margins(ct.minreal(ct.tf(L1), verbose=False))[0]
    # empirical, as in test_critical_gear_ratio_per_run (python-control's polynomial route
    # has no stated bound; measured 1e-13)
    assert d3["bdft/seed001/NP-01/run1"] == pytest.approx(gm, rel=1e-7)
    means = [np.mean([v for k, v in d3.items() if p in k]) for p in ("NP-01", "PP-02")]
    assert all(0.95 < m_ < 1.2 for m_ in means)


def test_closed_loop_at_gear_ratio_is_interconnected_correctly():
    # H_CL = H_ztheta G / (1 - H_ztheta G H_BDFT) (seed 001 Eq. 12), pointwise
    pilot = masst.library.get("bdft/seed001/PP-02/run1")
    pvs = pilot_vehicle_loop(heave_coning_system(), pilot, 0.7)
    P, H = plant_from_spec(), bdft_from_spec(*RUNS["PP-02/run1"])
    for f in (0.3, 2.0, 3.6, 9.0):
        s = 2j * np.pi * f
        p, h = complex(P(s)), complex(H(s))
        ref = p * 0.7 / (1 - p * 0.7 * h)
        # ours: the closed loop's componentwise solve bound (its realization's entries a few
        # roundings each, gamma_16); the reference: P's solve bound and H's Horner
        # bound through a / (1 - a h), a = 0.7 p (first order), plus its few roundings
        dp, dh = float(_ss_bound(P, s)[0]), _tf_bound(H, s)
        q = 1 - 0.7 * p * h
        d_ref = (0.7 * dp / abs(q) + abs(0.7 * p) * 0.7 * (dp * abs(h) + abs(p) * dh) / abs(q) ** 2
                 + float(eb.formula_error(ref, 8)))
        eb.assert_within(pvs.closed_loop.evaluate(s)[0, 0], ref,
                         eb.componentwise_transfer_bound(pvs.closed_loop, s, eb.gamma(16))[0, 0]
                         + d_ref, "H_CL")
    m = margins(pvs.loop)
    assert m.stable and m.gain_margin > 1


def test_unit_reading_of_the_bdft_gain_matters():
    # the literal printed gain mu / w0^2 (a factor w0^4 smaller) gives no instability at all
    # below G = 1000: the reason domain spec 6.4 adopts the unit-DC-gain reading
    mu, tz, xi, f0 = RUNS["NP-01/run1"]
    w0 = 2 * np.pi * f0
    lit = masst.library.get("bdft/seed001/NP-01/run1")
    lit = lit.replace(C=np.asarray(lit.C) / w0**4, D=np.asarray(lit.D) / w0**4)
    st = population_study(heave_coning_system(), {"literal": lit}, [1.0], library=False)
    assert st.critical[0].critical_gear_ratio > 1e3 or not np.isfinite(
        st.critical[0].critical_gear_ratio)
    assert isinstance(lit, System)


#: Critical gear ratios of this study before the collective lever existed (pilot block
#: straight into the gear), recorded with the same code path; the lever must not change them.
BEFORE_THE_LEVER = {
    "NP-01/run1": 0.8348858037231291, "NP-01/run2": 0.5668490349059477,
    "NP-01/run3": 0.8743013893898968, "PP-02/run1": 0.8789336084117707,
    "PP-02/run2": 0.8257680968149835, "PP-02/run3": 0.6434558460111243,
}


def _through_the_lever(key):
    """Heave-coning plant with the pilot moving a collective lever hinged on the hub node:
    theta_0 -> lever rotation (rad) and grip acceleration, as one interconnected model."""
    from masst.parts.biodynamics.inceptor import collective_lever

    plant = heave_coning_system().replace(name="rotor")
    lever = collective_lever(feedthrough=masst.library.get(f"bdft/seed001/{key}"))
    conns = [("rotor.hub_az", "collective.support_az"), ("rotor.hub_az", "collective.a_drive")]
    return interconnect([plant, lever], conns, inputs=[("theta_0", ["rotor.theta_0"])],
                        outputs=[("rot", ["collective.collective_rot"]),
                                 ("grip_az", ["collective.grip_az"]),
                                 ("hub_az", ["rotor.hub_az"])])


@pytest.mark.parametrize("key", list(BEFORE_THE_LEVER))
def test_study_through_the_collective_lever_keeps_the_critical_gear_ratios(key):
    from masst.stability import critical_gains

    model = _through_the_lever(key)
    # loop broken at the gear: theta_0 = G rot, L = -rot/theta_0 (convention L = -H G H_BDFT)
    loop = model.select(outputs=["rot"], inputs=["theta_0"])
    loop = loop.replace(C=-np.asarray(loop.C), D=-np.asarray(loop.D))
    g = critical_gains(loop).critical_gain
    # the recorded value (the pilot block straight into the gear) and this one (through the
    # lever's interconnection) each lie within their loop's critical-gain bound (either
    # route critical_gains takes, brentq's 1e-13 relative included)
    before = pilot_vehicle_loop(heave_coning_system(), masst.library.get(f"bdft/seed001/{key}"),
                                1.0).loop
    d_k = sum(max(eb.critical_gain_routes_bound(lp.A, lp.B, lp.C, g, lp.D, route=r)[0]
                  for r in ("crossing", "abscissa")) for lp in (before, loop))
    eb.assert_within(g, BEFORE_THE_LEVER[key], d_k, "through the lever")
    assert d_k < 1e-6 * g         # the 1 -+ 1e-6 checks below are outside the bound
    # closed through the lever and a gain block: the oscillatory pole pair crosses the
    # imaginary axis at g (the two poles at 0, heave position and BDFT integrator, are
    # fixed modes of the loop)
    gain = System.gain([[1.0]], inputs=["u"], outputs=["y"], name="gear")
    for factor, stable in ((1 - 1e-6, True), (1 + 1e-6, False)):
        cl = interconnect([model.replace(name="pvs"), gain.replace(D=[[g * factor]])],
                          [("pvs.rot", "gear.u"), ("gear.y", "pvs.theta_0")],
                          inputs=[("d", ["pvs.theta_0"])], outputs=[("a", ["pvs.hub_az"])])
        p = cl.poles()
        moving = p[np.abs(p) > 1e-3]
        assert (moving.real.max() < 0) == stable
    # the lever adds kinematics: the grip moves with the hub plus L theta''
    s = 2j * np.pi * 2.5
    h = model.evaluate(s)
    # each entry within the model's componentwise solve bound (realization entries gamma_16),
    # carried through the kinematic relation
    d_h = eb.componentwise_transfer_bound(model, s, eb.gamma(16))[:, 0]
    want = h[2, 0] + 0.35 * s * s * h[0, 0]
    eb.assert_within(h[1, 0], want, d_h[1] + d_h[2] + 0.35 * abs(s) ** 2 * d_h[0]
                     + 4 * eb.EPS * (abs(h[2, 0]) + abs(0.35 * s * s * h[0, 0])), "grip = hub + L rot''")
