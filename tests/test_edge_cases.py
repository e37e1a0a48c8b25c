"""Numerical edge cases with explicit, documented behaviour (docs/guarantees.md, section 3).

Rigid-body modes, repeated and defective eigenvalues, ill-conditioned eigenvectors,
zero and negative damping, unstable components, nearly singular mass matrices,
mm-versus-m data, frequencies exactly at a pole, NaN/inf in the inputs of the public
constructors and functions. Every expected value is a closed form stated beside it.
"""

import numpy as np
import pytest
from error_bounds import EPS, assert_within, eigenvalues_and_bounds, evaluate_bound, sweep_bound

import masst
from masst import Structure, System, frequency_response
from masst.errors import MatrixPropertyError, NonFiniteError, UnitError, ValidationError
from masst.io.timeseries import TimeSeries, load_timeseries
from masst.io.units import convert
from masst.loader.assembly_file import SpecError

TWO_PI = 2 * np.pi


def chain2(m1=1.0, m2=2.0, k=300.0, c=0.0, grounded=False):
    """m1 -k- m2 (free-free unless grounded through a spring k at m1)."""
    K = np.array([[k, -k], [-k, k]]) + (np.diag([k, 0.0]) if grounded else 0.0)
    C = c / k * K
    return Structure(np.diag([m1, m2]), C, K, dofs=["m1.z", "m2.z"], name="chain")


def osc(k=400.0, m=1.0, c=2.0, name="osc"):
    """1-DOF oscillator, force in, displacement and acceleration out."""
    return Structure([[m]], [[c]], [[k]], dofs=["m.z"], name=name).to_system(
        inputs=["m.z:force"], outputs=["m.z:disp", "m.z:acc"])


# -- rigid-body modes ----------------------------------------------------------------
def test_rigid_body_modes_give_zero_frequency_poles_at_zero_and_inf_at_0_hz():
    s = chain2()
    f_hz, _ = s.undamped_modes()
    # closed form: 0 and sqrt(k (m1 + m2) / (m1 m2)) / 2 pi; the symmetric pencil's bound
    # c n eps (|K| + lam |M|) |M^-1| (Golub and Van Loan section 8.7) on lam, halved for f
    lam = 300.0 * 3.0 / 2.0
    rel = 10 * 2 * EPS * (600.0 + lam * 2.0) * 1.0 / lam / 2 + 4 * EPS
    np.testing.assert_allclose(f_hz, [0.0, np.sqrt(lam) / TWO_PI], rtol=rel, atol=0.0)
    sys = s.to_system(inputs=["m1.z:force"], outputs=["m1.z:disp", "m2.z:acc"])
    assert not sys.is_stable()            # poles at 0: not strictly stable ...
    assert sys.unstable_poles().size == 0  # ... but no growing mode either
    assert np.all(np.isinf(sys.dc_gain()))
    fr = frequency_response(sys, [0.0, 1.0])
    assert fr.at_pole.tolist() == [True, False] and "at a pole set to inf" in fr.method
    assert np.isinf(fr.get("m1.z:disp", "m1.z:force")[0])
    # reference at 1 Hz: the dense solve of System.evaluate (both bounds)
    assert_within(fr.response[:, :, 1], sys.evaluate(TWO_PI * 1j),
                  sweep_bound(sys, 1.0, fr.method)[0] + evaluate_bound(sys, TWO_PI * 1j)[0],
                  "rigid-body sweep at 1 Hz")
    with pytest.raises(ValidationError, match="frequencies 0 Hz are poles"):
        frequency_response(sys, [0.0, 1.0], at_pole="raise")


# -- repeated, defective and ill-conditioned eigenvalues ------------------------------------
def test_repeated_eigenvalues_of_identical_oscillators():
    # two identical uncoupled oscillators: each pole twice, eigenvectors complete
    a = osc()
    A = np.kron(np.eye(2), a.A)
    sys = System(A, np.vstack([a.B, a.B]), np.hstack([a.C[:1], a.C[:1]]), [[0.0]],
                 inputs=["f"], outputs=["x"], name="twins")
    p = np.sort_complex(sys.poles())
    _, bound = eigenvalues_and_bounds(A)      # a semisimple double pole: finite conditions
    assert_within(p[::2], p[1::2], 2 * bound.max(), "repeated poles")
    f = np.linspace(0.1, 10.0, 300)
    fr = frequency_response(sys, f)
    # closed form: 2 / (k - m w^2 + j c w), to its rounding (k - m w^2 cancels near w_n)
    w = TWO_PI * f
    ref = 2.0 / (400.0 - w ** 2 + 2j * w)
    d_ref = 8 * EPS * (400.0 + w ** 2 + 2 * w) * np.abs(ref) ** 2 / 2
    assert_within(fr.get("x", "f"), ref, sweep_bound(sys, f, fr.method) + d_ref, "twins")
    # repeated undamped frequencies of a Structure (a symmetric two-mass system on two springs):
    # Weyl, c n eps |K| on lam = 100, halved for f
    twin = Structure(np.eye(2), np.zeros((2, 2)), 100.0 * np.eye(2), dofs=["a.z", "b.z"])
    np.testing.assert_allclose(twin.undamped_modes()[0], [10 / TWO_PI] * 2,
                               rtol=10 * 2 * EPS / 2 + 4 * EPS)


def test_defective_eigenvalue_falls_back_from_the_pole_residue_sum_and_says_so():
    # Jordan block: A has one eigenvector for the double pole -1; G = 1 / (s + 1)^2
    sys = System([[-1.0, 1.0], [0.0, -1.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]],
                 inputs=["u"], outputs=["y"], name="jordan")
    f = np.linspace(0.0, 5.0, 400)  # enough frequencies that a decomposition pays
    fr = masst.frequency_response(sys, f)
    assert fr.method.startswith("schur") and "eigenvector condition" in fr.method
    s = TWO_PI * 1j * f
    ref = 1.0 / (s + 1.0) ** 2
    assert_within(fr.get("y", "u"), ref, sweep_bound(sys, f, fr.method) + 4 * EPS * np.abs(ref),
                  "Jordan block")


def test_ill_conditioned_eigenvectors_fall_back_and_keep_accuracy():
    # nearly defective: poles -1 and -1 - 1e-9; cond(V) ~ 1e9 > EIG_COND_MAX = 1e5
    eps = 1e-9
    sys = System([[-1.0, 1.0], [0.0, -1.0 - eps]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]],
                 inputs=["u"], outputs=["y"], name="nearly")
    f = np.linspace(0.0, 5.0, 400)
    fr = masst.frequency_response(sys, f)
    cond = float(fr.method.split("eigenvector condition ")[1].split(" ")[0])
    assert fr.method.startswith("schur") and cond > 1e5
    s = TWO_PI * 1j * f
    # closed form 1 / ((s + 1)(s + 1 + eps)); the Schur path loses nothing to cond(V): its
    # solve bound, not the pole-residue one (which cond(V) = 1e9 would inflate)
    ref = 1.0 / ((s + 1.0) * (s + 1.0 + eps))
    assert_within(fr.get("y", "u"), ref, sweep_bound(sys, f, fr.method) + 4 * EPS * np.abs(ref),
                  "nearly defective")


# -- damping: zero, negative; unstable components ----------------------------------------
def test_zero_damping_is_marginal_and_the_natural_frequency_is_a_pole():
    sys = osc(c=0.0)
    assert not sys.is_stable() and sys.unstable_poles().size == 0
    fn = np.sqrt(400.0) / TWO_PI
    fr = frequency_response(sys, [1.0, fn])
    w = TWO_PI
    ref = 1 / (400.0 - w ** 2)                # closed form 1 / (k - m w^2)
    assert_within(fr.get("m.z:disp", "m.z:force")[0], ref,
                  sweep_bound(sys, 1.0, fr.method)[0] + 4 * EPS * (400.0 + w ** 2) * ref ** 2,
                  "undamped receptance")
    assert fr.at_pole.tolist() == [False, True]
    assert np.isinf(fr.get("m.z:disp", "m.z:force")[1])
    with pytest.raises(ValidationError, match="are poles"):
        frequency_response(sys, [fn], at_pole="raise")


def test_negative_damping_is_allowed_and_flagged():
    m, k, c = 2.0, 800.0, -4.0
    sys = osc(k=k, m=m, c=c)
    growing = sys.unstable_poles()
    # closed form: Re p = -c / (2 m) = +1 rad/s, |Im p| = sqrt(k/m - (c/2m)^2), each within
    # the poles' Wilkinson bound
    d = eigenvalues_and_bounds(sys.A)[1].max() + 4 * EPS * np.sqrt(k / m)
    assert_within(growing.real, [1.0, 1.0], d, "growth rate")
    assert_within(np.abs(growing.imag), np.sqrt(k / m - 1.0), d, "frequency")
    assert not sys.is_stable()
    # the frequency response of an unstable system is still defined: 1 / (k - m w^2 + j c w)
    f = np.array([0.5, 3.0])
    w = TWO_PI * f
    fr = frequency_response(sys, f)
    ref = 1 / (k - m * w ** 2 + 1j * c * w)
    d_ref = 8 * EPS * (k + m * w ** 2 + abs(c) * w) * np.abs(ref) ** 2
    assert_within(fr.get("m.z:disp", "m.z:force"), ref, sweep_bound(sys, f, fr.method) + d_ref,
                  "negative damping")


def test_unstable_component_in_an_assembly_is_flagged_in_metadata_and_by_validate(tmp_path,
                                                                                  capsys):
    # a mass on a spring with a negative dashpot (inline lumped block: the lumped/chain
    # builder itself refuses negative damping)
    path = tmp_path / "negative.yaml"
    path.write_text("masst_assembly: 1\nname: negative\ncomponents:\n  body:\n    inline: "
                    "{kind: lumped, M: [100.0], K: [[40000.0]], damping: [[-200.0]], "
                    "dofs: [mass.z]}\ninputs:\n  force: body.mass.z:force\noutputs:\n"
                    "  mass_az: body.mass.z:acc\n")
    model = masst.load_assembly(path).build()
    info = model.metadata["unstable_components"]["body"]
    # closed form: Re p = -c / (2 m) = 200 / 200 = 1 rad/s
    assert info["n_poles"] == 2 and info["max_real_rad_s"] == pytest.approx(1.0, rel=1e-12)
    assert masst.load_assembly(masst.assemblies_dir() / "minimal.yaml").build() \
        .metadata["unstable_components"] == {}
    from masst.cli import main

    assert main(["validate", str(path)]) == 0
    out = capsys.readouterr().out
    assert "unstable component (allowed): body, 2 poles" in out
    assert "the assembled model is unstable" in out


# -- mass matrices -------------------------------------------------------------------------
def test_nearly_singular_mass_matrix_is_rejected_with_component_and_condition_number():
    with pytest.raises(MatrixPropertyError, match=r"component 'seat': mass matrix M is nearly "
                                                  r"singular \(condition number 1e\+15 > 1e\+14"):
        Structure(np.diag([1.0, 1e-15]), np.zeros((2, 2)), np.eye(2), dofs=["a.z", "b.z"],
                  name="seat")
    with pytest.raises(MatrixPropertyError, match="component 'seat': mass matrix M is not "
                                                  "positive definite"):
        Structure(np.diag([1.0, -1e-3]), np.zeros((2, 2)), np.eye(2), dofs=["a.z", "b.z"],
                  name="seat")
    # allowed for massless boundary DOFs, refused at the conversion to first order
    s = Structure(np.diag([1.0, 0.0]), np.zeros((2, 2)), np.eye(2), dofs=["a.z", "b.z"],
                  name="seat", allow_singular_mass=True)
    with pytest.raises(MatrixPropertyError, match="component 'seat': mass matrix M is singular"):
        s.to_system()
    # a condition number of 1e12 is still accepted (limit 1e14)
    Structure(np.diag([1.0, 1e-12]), np.zeros((2, 2)), np.eye(2), dofs=["a.z", "b.z"])


# -- units: mm versus m data ------------------------------------------------------------
def test_same_oscillator_in_mm_tonne_and_in_si_units_agrees_after_conversion():
    # mm-t-s (NASTRAN habit): m in t, k in N/mm, c in N s/mm; displacement per force in mm/N
    m_t, k_nmm, c_nsmm = 0.002, 0.8, 0.004
    mm = Structure([[m_t]], [[c_nsmm]], [[k_nmm]], dofs=["m.z"], name="mm").to_system(
        inputs=["m.z:force"], outputs=["m.z:disp"])
    si = Structure([[convert(m_t, "t", "kg")]], [[convert(c_nsmm, "N*s/mm", "N*s/m")]],
                   [[convert(k_nmm, "N/mm", "N/m")]], dofs=["m.z"], name="si").to_system(
        inputs=["m.z:force"], outputs=["m.z:disp"])
    f = np.geomspace(0.1, 100.0, 50)
    x_mm = frequency_response(mm, f).response[0, 0]
    x_m = frequency_response(si, f).response[0, 0]
    # the two must agree to rounding after the conversion mm -> m (no other scaling)
    np.testing.assert_allclose(x_mm * 1e-3, x_m, rtol=1e-12)
    # and both with the closed form 1 / (k - m w^2 + j c w) in SI
    w = TWO_PI * f
    np.testing.assert_allclose(x_m, 1 / (800.0 - 2.0 * w ** 2 + 4j * w), rtol=1e-12)


@pytest.mark.parametrize("unit_text", ["40 kN/m", "40 N/mm", "40000 N/m", "4e7 N/km"])
def test_parameter_units_give_the_same_model(tmp_path, unit_text):
    text = (masst.assemblies_dir() / "minimal.yaml").read_text()
    path = tmp_path / "units.yaml"
    path.write_text(text.replace("{value: 40, unit: kN/m, description: spring stiffness, min: 1}",
                                 f"'{unit_text}'"))
    model = masst.load_assembly(path).build()
    ref = masst.load_assembly(masst.assemblies_dir() / "minimal.yaml").build()
    # reference: the shipped file (40 kN/m); pint's conversion factors are exact to rounding
    np.testing.assert_allclose(model.A, ref.A, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(model.B, ref.B)


def test_huge_and_small_state_scales_give_the_same_response():
    # a similarity transform by diag(1e-6, 1e6) (micrometres and megapascals, say) leaves
    # the transfer function unchanged; the sweep must not lose digits to the scaling
    a = osc().select(outputs=["m.z:disp"])
    scaled = a.transform(np.diag([1e-6, 1e6]))
    f = np.linspace(0.1, 10.0, 200)
    np.testing.assert_allclose(frequency_response(scaled, f).response,
                               frequency_response(a, f).response, rtol=1e-10)


def test_time_series_in_mm_per_s2_and_g_read_as_the_same_si_values(tmp_path):
    acc = np.array([0.0, 1.5, -2.25, 0.75])
    (tmp_path / "mm.csv").write_text("time [s],a [mm/s^2]\n" + "\n".join(
        f"{0.01 * i!r},{float(v) * 1e3!r}" for i, v in enumerate(acc)) + "\n")
    (tmp_path / "g.csv").write_text("time [ms],a [g]\n" + "\n".join(
        f"{10.0 * i!r},{float(v) / 9.80665!r}" for i, v in enumerate(acc)) + "\n")
    a_mm, a_g = load_timeseries(tmp_path / "mm.csv")[0], load_timeseries(tmp_path / "g.csv")[0]
    # reference: the SI values themselves; one rounding per conversion
    np.testing.assert_allclose(a_mm["a"], acc, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(a_g["a"], acc, rtol=1e-15, atol=1e-15)
    assert a_mm.fs_hz == pytest.approx(100.0, rel=1e-12) == a_g.fs_hz


# -- exactly at a pole --------------------------------------------------------------------
def test_evaluate_exactly_at_a_pole_raises_or_gives_inf():
    integ = System([[0.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["u"], outputs=["y"], name="int")
    with pytest.raises(ValidationError, match="system 'int': s = 0j is a pole"):
        integ.evaluate(0j)
    assert np.isinf(integ.evaluate(0j, singular="inf")).all()
    with pytest.raises(ValidationError, match="singular must be 'raise' or 'inf'"):
        integ.evaluate(1j, singular="nan")
    fr = frequency_response(integ, [0.0, 1.0])
    assert fr.at_pole.tolist() == [True, False]
    np.testing.assert_allclose(fr.response[0, 0, 1], 1 / (TWO_PI * 1j), rtol=1e-14)  # 1/s


# -- NaN and inf anywhere -------------------------------------------------------------------
NAN = float("nan")
INF = float("inf")
GOOD = dict(A=[[-1.0]], B=[[1.0]], C=[[1.0]], D=[[0.0]])


def _system(**bad):
    return System(**{**GOOD, **bad}, inputs=["u"], outputs=["y"], name="plant")


def _structure(**bad):
    args = dict(M=[[1.0]], C=[[0.0]], K=[[1.0]], Phi=[[1.0]], Bf=[[0.0]])
    args.update(bad)
    return Structure(args.pop("M"), args.pop("C"), args.pop("K"), dofs=["n.z"], inputs=["u"],
                     name="part", **args)


def _fr(freq):
    return frequency_response(_system(), freq)


NON_FINITE_CASES = [
    (lambda: _system(A=[[NAN]]), NonFiniteError, r"system 'plant': matrix A .* index \(0, 0\)"),
    (lambda: _system(B=[[INF]]), NonFiniteError, r"system 'plant': matrix B"),
    (lambda: _system(C=[[-INF]]), NonFiniteError, r"system 'plant': matrix C"),
    (lambda: _system(D=[[NAN]]), NonFiniteError, r"system 'plant': matrix D"),
    (lambda: _system(A=[[1j]]), ValidationError, r"matrix A is complex"),
    (lambda: System.gain([[1.0, NAN]], name="g"), NonFiniteError, r"matrix D .* index \(0, 1\)"),
    (lambda: System.from_transfer_function([1.0, NAN], [1.0, 1.0], name="h"), NonFiniteError,
     r"from_transfer_function \('h'\): coefficients num .* index \(1,\)"),
    (lambda: System.from_transfer_function([1.0], [1.0, INF]), NonFiniteError,
     r"coefficients den .* index \(1,\)"),
    (lambda: System.from_zpk([NAN], [-1.0], 1.0), NonFiniteError, r"zeros must be finite"),
    (lambda: System.from_zpk([], [-1.0, INF], 1.0), NonFiniteError, r"poles must be .* index 1"),
    (lambda: System.from_zpk([], [-1.0], INF), NonFiniteError, r"gain must be finite"),
    (lambda: _structure(M=[[NAN]]), NonFiniteError, r"component 'part': matrix M"),
    (lambda: _structure(C=[[INF]]), NonFiniteError, r"component 'part': matrix C"),
    (lambda: _structure(K=[[NAN]]), NonFiniteError, r"component 'part': matrix K"),
    (lambda: _structure(Phi=[[INF]]), NonFiniteError, r"component 'part': matrix Phi"),
    (lambda: _structure(Bf=[[NAN]]), NonFiniteError, r"component 'part': matrix Bf"),
    (lambda: _structure(nodes={"n": (0.0, NAN, 0.0)}), ValidationError,
     r"component 'part': node 'n' needs 3 finite coordinates"),
    (lambda: _fr([1.0, NAN]), NonFiniteError, r"system 'plant': freq_hz has 1 non-finite"),
    (lambda: _fr([INF]), NonFiniteError, r"freq_hz"),
    (lambda: _system().evaluate(complex(NAN, 1.0)), NonFiniteError, r"needs a finite s"),
    (lambda: _system().transform([[INF]]), NonFiniteError, r"matrix T"),
    (lambda: TimeSeries(100.0, ["a"], [0.0, NAN], ["m"]), NonFiniteError,
     r"channel 'a' has 1 non-finite samples, the first at sample 1"),
    (lambda: TimeSeries(INF, ["a"], [0.0, 1.0], ["m"]), ValidationError, r"fs_hz must be"),
    (lambda: masst.weighting("Wk", [1.0, NAN]), NonFiniteError, r"weighting 'Wk': freq_hz"),
    (lambda: masst.indices.gvi_from_subindices([1.0, 2.0], [1.0, NAN], [1, 1], [1, 1], [1, 1]),
     ValidationError, r"sub-index cvi must be finite"),
    (lambda: convert(NAN, "mm", "m"), UnitError, r"nan is not a finite number"),
    (lambda: convert(1e308, "km", "mm"), UnitError, r"is not a finite number in mm"),
]


@pytest.mark.parametrize("make, exc, match", NON_FINITE_CASES,
                         ids=[f"case{i}" for i in range(len(NON_FINITE_CASES))])
def test_non_finite_inputs_are_rejected_with_their_location(make, exc, match):
    with pytest.raises(exc, match=match):
        make()


@pytest.mark.parametrize("value, match", [
    (".nan", "is not a finite number"), (".inf", "is not a finite number"),
    ("'1e999 kN/m'", "is not a finite number"), ("1" + "0" * 400, "too large"),
])
def test_non_finite_numbers_in_an_assembly_file_are_located(tmp_path, value, match):
    text = (masst.assemblies_dir() / "minimal.yaml").read_text()
    path = tmp_path / "nan.yaml"
    path.write_text(text.replace("mass: 100 kg", f"mass: {value}"))
    with pytest.raises(SpecError, match=rf"nan.yaml:\d+: parameters.mass: .*{match}"):
        masst.load_assembly(path)
