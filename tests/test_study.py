"""Tests of batch study files: axes, cases, ids, per-case assemblies, located problems."""

import hashlib
import itertools
import json
from pathlib import Path

import error_bounds as eb
import numpy as np
import pytest

import masst
from masst.batch.study import REFERENCE, _assembly_path, case_id, load_study
from masst.errors import NameLookupError
from masst.loader.assembly_file import SpecError, load_assembly

DATA = Path(__file__).parent / "data" / "batch"
SMALL = DATA / "small.yaml"


def _study(tmp_path, body: str, name="s.yaml") -> Path:
    f = tmp_path / name
    f.write_text(f"masst_study: 1\nassembly: {SMALL}\n" + body)
    return f


def _problems(path):
    with pytest.raises(SpecError) as info:
        load_study(path)
    return info.value


def test_factorial_study_cases_units_and_order():
    study = load_study(DATA / "study100.yaml")
    assert len(study.cases) == 100 and study.design == "factorial"
    # full factorial, last axis fastest (itertools.product order)
    expected = list(itertools.product(range(5), range(5), range(2), range(2)))
    axes = study.axes
    for case, combo in zip(study.cases, expected, strict=True):
        assert [case.labels[a.name] for a in axes] == [a.labels[k] for a, k in
                                                       zip(axes, combo, strict=True)]
    # kN/m -> N/m; log range = numpy geomspace in N*s/m (both SI here)
    assert study.axes[0].values == (20e3, 30e3, 37.7e3, 50e3, 65e3)
    np.testing.assert_array_equal(study.axes[1].values, np.geomspace(300, 1500, 5))
    # back to kN/m by pint (one factor, a couple of roundings)
    want = np.array([20, 30, 37.7, 50, 65])
    eb.assert_within(study.axes[0].numeric(), want, eb.gamma(4) * want, "axis in kN/m")
    assert study.axes[2].numeric() is None  # categorical
    c = study.cases[7]
    assert c.parameters == {"cushion_k": 20e3, "seat_c": study.axes[1].values[1]}
    assert c.types == {"arm_col": "bdft/mayo/ectomorphic"} and c.weights["cC"] == 0.7


def test_case_ids_are_hashes_of_the_settings(tmp_path):
    study = load_study(DATA / "study100.yaml")
    ids = [c.id for c in study.cases]
    assert len(set(ids)) == 100
    c = study.cases[0]
    # independent reference: SHA-256 of the canonical JSON written out by hand
    settings = {"parameters": {"cushion_k": repr(20000.0), "seat_c": repr(300.0)},
                "trim": {}, "types": {"arm_col": "bdft/mayo/mesomorphic"},
                "weights": {k: repr(v) for k, v in sorted(
                    {"cC": 0.25, "cH": 0.25, "cV": 0.25, "cF": 0.25, "c_col": 0.5,
                     "c_cyc": 0.5}.items())}}
    text = json.dumps(settings, sort_keys=True, separators=(",", ":"))
    assert c.id == hashlib.sha256(text.encode()).hexdigest()[:16] == case_id(c.settings())
    # same settings written differently (other axis names and order, plain numbers in the
    # parameter's declared unit, a list design) give the same ids: resume matches cases by
    # their settings only
    f = _study(tmp_path, """
design: list
axes:
  w: {weights: {eq: {cC: 0.25, cH: 0.25, cV: 0.25, cF: 0.25}}}
  arm: {component: arm_col}
  k: {parameter: cushion_k}
  c: {parameter: seat_c}
cases:
  - {w: eq, arm: bdft/mayo/mesomorphic, k: 20, c: 300 N*s/m}
  - {k: 20 kN/m}
""")
    other = load_study(f)
    assert other.cases[0].id == c.id
    assert other.cases[1].labels == {"w": "(assembly)", "arm": "(assembly)", "k": "20 kN/m",
                                     "c": "(assembly)"}
    assert other.cases[1].weights is None and other.cases[1].types == {}
    assert load_study(DATA / "study100.yaml").cases[42].id == ids[42]  # deterministic


def test_case_assembly_swaps_pilot_and_weights(tmp_path):
    study = load_study(DATA / "study100.yaml")
    case = next(c for c in study.cases if c.types["arm_col"].endswith("ectomorphic")
                and c.labels["weights"] == "seat")
    asm = study.case_assembly(case)
    g = asm.analysis.gvi
    assert dict(g.weights) == {"cC": 0.7, "cH": 0.1, "cV": 0.1, "cF": 0.1}
    assert (g.c_col, g.c_cyc) == (0.5, 0.5)
    # independent reference: the same assembly written with the ectomorphic type in the file
    text = SMALL.read_text().replace("type: bdft/mayo/mesomorphic", "type: bdft/mayo/ectomorphic")
    (tmp_path / "ecto.yaml").write_text(text)
    ref = load_assembly(tmp_path / "ecto.yaml").build(**case.parameters)
    got = asm.build(**case.parameters)
    for M in "ABCD":
        np.testing.assert_array_equal(getattr(got, M), getattr(ref, M))
    assert study.assembly.analysis.gvi.weights["cC"] == 0.25  # the study's assembly unchanged


def test_nb_rev_follows_the_rotor_speed_parameter(tmp_path):
    study = load_study(_study(tmp_path, "axes:\n  rpm: {parameter: rotor_speed, values: "
                                        "[300 rpm, 330 rpm]}\n"))
    asm = study.case_assembly(study.cases[0])
    # 300 rpm = 10 pi rad/s; N_b/rev = 5 * 300 / 60 = 25 Hz
    # rpm -> rad/s by pint (300 x 2 pi / 60, a few roundings) against 10 pi (one); then
    # N_b Omega / (2 pi), three more
    eb.assert_within(asm.analysis.nb_rev.rotor_speed_rad_s, 10 * np.pi,
                     eb.gamma(6) * 10 * np.pi, "300 rpm")
    eb.assert_within(asm.analysis.nb_rev.frequency_hz, 25.0, eb.gamma(10) * 25.0, "25 Hz")
    eb.assert_within(study.case_assembly(study.cases[1]).analysis.nb_rev.frequency_hz, 27.5,
                     eb.gamma(10) * 27.5, "27.5 Hz")


def test_plain_numbers_are_in_the_parameters_declared_unit(tmp_path):
    """A bare number means the same on an axis, in a case, under 'parameters' and after
    ``-p`` (cushion_k is declared in kN/m, frame_c in kN*s/m)."""
    study = load_study(_study(tmp_path, "parameters: {frame_c: 5}\ndesign: list\naxes:\n"
                                        "  k: {parameter: cushion_k, values: [20]}\n"
                                        "cases:\n  - {k: 25}\n"))
    assert study.axes[0].number_unit == "kN/m"
    assert study.cases[0].parameters == {"cushion_k": 25e3, "frame_c": 5e3}
    cli = study.assembly.resolve_parameters(cushion_k="25", frame_c="5")   # what -p passes
    assert (cli["cushion_k"], cli["frame_c"]) == (25e3, 5e3)
    # an axis unit still rules its plain numbers
    other = load_study(_study(tmp_path, "axes:\n  k: {parameter: cushion_k, values: [2.5e4], "
                                        "unit: N/m}\n", name="t.yaml"))
    assert other.cases[0].parameters == {"cushion_k": 25e3}


def test_option_axis_sweeps_a_component_option(tmp_path):
    """The seat's damping list as an option axis: each case's seat is the component built
    from the file with that option written in (independent reference), the model outside
    the seat is unchanged, ids hash the options, and labels show the values."""
    f = _study(tmp_path, "axes:\n  k: {parameter: cushion_k, values: [30, 40]}\n"
                         "  damp:\n    component: seat\n    option: damping\n"
                         "    values: [[$seat_c, 159], [$seat_c, 300 N*s/m]]\n")
    study = load_study(f)
    assert len(study.cases) == 4 and study.axes[1].kind == "option"
    c = study.cases[1]
    assert c.options == {"seat": {"damping": ["$seat_c", "300 N*s/m"]}}
    assert c.labels["damp"] == '["$seat_c", "300 N*s/m"]'
    assert "options" in c.settings() and c.id != study.cases[0].id
    asm = study.case_assembly(c)
    text = SMALL.read_text().replace("damping: [$seat_c, 159]", "damping: [$seat_c, 300 N*s/m]")
    assert text != SMALL.read_text()
    (tmp_path / "ref.yaml").write_text(text)
    ref = load_assembly(tmp_path / "ref.yaml").build(**c.parameters)
    got = asm.build(**c.parameters)
    for M in "ABCD":
        np.testing.assert_array_equal(getattr(got, M), getattr(ref, M))
    assert study.assembly.component_spec("seat")["options"]["damping"] == ["$seat_c", 159]
    # studies without option axes keep their ids: the settings have no "options" key
    assert "options" not in load_study(DATA / "study100.yaml").cases[0].settings()


def test_option_axis_on_the_inceptor_feedthrough(tmp_path):
    """The reference helicopter's pilot is an option of its collective inceptor: the axis
    reaches it, and a misspelt pilot kind is located in the study file."""
    f = tmp_path / "r.yaml"
    f.write_text("masst_study: 1\nassembly: reference\naxes:\n  pilot:\n"
                 "    component: collective\n    option: feedthrough\n"
                 "    values: [mayo/mesomorphic, mayo/ectomorphic]\n")
    study = load_study(f)
    assert [c.labels["pilot"] for c in study.cases] == ["mayo/mesomorphic", "mayo/ectomorphic"]
    spec = study.case_assembly(study.cases[1]).component_spec("collective")
    assert spec["options"]["feedthrough"] == "mayo/ectomorphic" and spec["options"]["length"]
    f.write_text(f.read_text().replace("mayo/ectomorphic]", "mayo/ectomorfic]"))
    err = _problems(f)
    assert err.problems[0].line == 7 and "did you mean 'ectomorphic'" in str(err)


def test_trim_axis_interpolates_a_component(tmp_path):
    from masst.trim import ModelFamily, save_family

    gain = lambda k: masst.System.gain(k, inputs=["a"], outputs=["cyc"], input_units="m/s^2",
                                       output_units="m/s^2")
    fam = ModelFamily.from_grid([("airspeed", "m/s")], [[0.0, 20.0]], [gain(0.5), gain(1.1)],
                                name="hands_fam")
    save_family(fam, tmp_path / "fam.h5")
    (tmp_path / "asm.yaml").write_text(SMALL.read_text().replace(
        "  rotor_speed: 330 rpm", "  rotor_speed: 330 rpm\n  airspeed: 0 m/s"))
    f = tmp_path / "s.yaml"
    f.write_text("""masst_study: 1
assembly: asm.yaml
axes:
  speed: {family: fam.h5, component: hands, points: [{airspeed: 36 km/h}, {airspeed: 20}]}
""")
    study = load_study(f)
    c = study.cases[0]
    # 36 km/h = 10 m/s, halfway: gain 0.8 (linear interpolation, closed form)
    assert c.trim["hands"][2] == (("airspeed", 10.0),)
    assert c.parameters["airspeed"] == 10.0  # the same-named assembly parameter follows
    model = study.case_assembly(c).build(**c.parameters)
    a_in = model.evaluate(2j * np.pi * 3.0)
    i_cyc, i_seat = model.outputs.index("hand_cyc_az"), model.outputs.index("seat_az")
    # both rows read the same solve X = (sI - A)^-1 B, and the hands row is the gain times
    # the seat row (C and D), so the solve's error cancels: the products' rounding, plus the
    # interpolated gain's own (a few roundings)
    s3 = 2j * np.pi * 3.0
    eb.assert_within(a_in[i_cyc, 0], 0.8 * a_in[i_seat, 0],
                     eb.shared_solve_bound(model, s3, i_cyc, i_seat, 0.8)
                     + eb.gamma(6) * abs(0.8 * a_in[i_seat, 0]), "hands gain 0.8")
    # the trim points themselves (10.0 asserted exactly above, and 20)
    np.testing.assert_array_equal(study.axes[0].numeric(), [10.0, 20.0])
    everything = _study(tmp_path, "axes:\n  v: {family: fam.h5, component: hands, points: all}\n",
                        name="all.yaml")
    assert [c.labels["v"] for c in load_study(everything).cases] == ["airspeed=0", "airspeed=20"]


def test_with_component_type_hook():
    asm = load_assembly(SMALL)
    with pytest.raises(NameLookupError, match="did you mean 'arm_col'"):
        asm.with_component_type("arm_cl", "bdft/mayo/ectomorphic")
    with pytest.raises(SpecError, match="unknown component type 'bdft/mayo/ectomorfic'"):
        asm.with_component_type("arm_col", "bdft/mayo/ectomorfic")
    # a builder type keeps the options, checked against the new type
    same = asm.with_component_type("frame", "lumped/chain").build()
    np.testing.assert_array_equal(same.A, asm.build().A)
    with pytest.raises(SpecError, match="unknown option 'masses' of 'pilot/seat'"):
        asm.with_component_type("frame", "pilot/seat")
    # a library block takes none: the options are dropped, the build then checks the graph
    with pytest.raises(SpecError, match="component 'frame' is a signal block"):
        asm.with_component_type("frame", "eye/rigid").build()
    with pytest.raises(SpecError, match="component 'eye' has no input 'a'"):
        asm.with_component_type("eye", "eye/rigid").build()
    with pytest.raises(masst.errors.ValidationError, match="needs a masst.System or Structure"):
        asm.with_component_model("hands", np.eye(2))
    with pytest.raises(NameLookupError, match="no component|unknown component"):
        asm.with_component_model("hand", masst.System.gain(1.0, inputs=["a"], outputs=["cyc"]))


def test_reference_names_the_builtin_assembly():
    assert _assembly_path(Path("/x/s.yaml"), REFERENCE) == \
        masst.assemblies_dir() / "reference_helicopter.yaml"
    assert _assembly_path(Path("/x/s.yaml"), "a.yaml") == Path("/x/a.yaml")
    assert _assembly_path(Path("/x/s.yaml"), "seed001_heave_coning") == \
        masst.assemblies_dir() / "seed001_heave_coning.yaml"  # any shipped name


BAD = {
    "unknown_key": ("axes:\n  k: {parameter: cushion_k, valeus: [1]}\n",
                    4, "unknown key 'valeus'; did you mean 'values'?"),
    "unknown_parameter": ("axes:\n  k: {parameter: cushion_kk, values: [1]}\n",
                          4, "no parameter 'cushion_kk'; did you mean 'cushion_k'?"),
    "wrong_unit": ("axes:\n  k:\n    parameter: cushion_k\n    values: [20 kN/m, 3 kg]\n",
                   6, "cannot convert 'kg'"),
    "out_of_range": ("axes:\n  k: {parameter: cushion_k, values: [0.5]}\n",
                     4, "'cushion_k' = 0.5 kN/m is below its minimum 1 kN/m"),
    "not_finite": ("axes:\n  k: {parameter: cushion_k, values: [.nan]}\n",
                   4, "expected a finite number, found nan"),
    "boolean": ("axes:\n  k: {parameter: cushion_k, values: [true]}\n",
                4, "expected a number, '330 rpm' or {value, unit}, found True"),
    "unknown_component": ("axes:\n  p: {component: arm_cl, types: [bdft/mayo/ectomorphic]}\n",
                          4, "no component 'arm_cl'; did you mean 'arm_col'?"),
    "unknown_type": ("axes:\n  p:\n    component: arm_col\n    types: [bdft/mayo/ectomorfic]\n",
                     6, "unknown component type 'bdft/mayo/ectomorfic'; did you mean "
                        "'bdft/mayo/ectomorphic'"),
    "weights_sum": ("axes:\n  w: {weights: {a: {cC: 0.5, cH: 0.4}}}\n",
                    4, "weights must be non-negative and sum to 1"),
    "unknown_option": ("axes:\n  o: {component: frame, option: masess, values: [[1, 2]]}\n",
                       4, "component 'frame' (type 'lumped/chain') has no option 'masess'; "
                          "did you mean 'masses'"),
    "option_of_a_library_block": ("axes:\n  o:\n    component: arm_col\n    option: gain\n"
                                  "    values: [1]\n", 5, "a library block: it takes no options"),
    "option_without_component": ("axes:\n  o: {option: masses, values: [[1, 2]]}\n",
                                 4, "an option axis needs 'component'"),
    "option_value_the_builder_refuses": (
        "axes:\n  o:\n    component: seat\n    option: damping\n    values:\n"
        "      - [100, 159]\n      - [100, 1 kg]\n", 9, "cannot convert"),
    "two_kinds": ("axes:\n  x: {parameter: cushion_k, weights: {a: {cC: 1}}}\n",
                  4, "exactly one of 'parameter', 'component'"),
    "no_values": ("axes:\n  k: {parameter: cushion_k}\n",
                  4, "a parameter axis of a factorial study needs 'values' or 'range'"),
    "wrong_key_for_kind": ("axes:\n  p: {component: arm_col, types: [eye/rigid], unit: m}\n",
                           4, "'unit' does not belong to a component axis"),
    "repeated_case": ("design: list\naxes:\n  k: {parameter: cushion_k}\ncases:\n"
                      "  - {k: 20 kN/m}\n  - {k: 20}\n", 8, "case 1 repeats case 0"),
    "unknown_axis_in_case": ("design: list\naxes:\n  k: {parameter: cushion_k}\ncases:\n"
                             "  - {kk: 20 kN/m}\n", 7, "unknown axis 'kk'; did you mean 'k'?"),
    "unknown_weight_set": ("design: list\naxes:\n  w: {weights: {a: {cC: 1}}}\ncases:\n"
                           "  - {w: b}\n", 7, "unknown weight set 'b' of axis 'w'"),
    "list_without_cases": ("design: list\naxes:\n  k: {parameter: cushion_k}\n",
                           3, "design 'list' needs a 'cases' list"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_located_problems(tmp_path, name):
    body, line, fragment = BAD[name]
    err = _problems(_study(tmp_path, body))
    first = err.problems[0]
    assert fragment in first.message, str(err)
    assert first.line == line, str(err)
    assert f"s.yaml:{line}:" in str(err)


def test_every_problem_at_once_and_assembly_problems(tmp_path):
    err = _problems(_study(tmp_path, "axes:\n  k: {parameter: nope, values: [1]}\n"
                                     "  p: {component: nobody, types: [eye/rigid]}\n"))
    assert [p.line for p in err.problems] == [4, 5]
    (tmp_path / "broken.yaml").write_text("masst_assembly: 1\nname: b\ncomponents:\n"
                                          "  x: {type: lumped/chian}\n")
    f = tmp_path / "b.yaml"
    f.write_text("masst_study: 1\nassembly: broken.yaml\naxes:\n  w: {weights: {a: {cC: 1}}}\n")
    err = _problems(f)
    assert "the assembly 'broken.yaml' does not load" in err.problems[0].message
    assert any("did you mean 'lumped/chain'" in p.message and p.file.endswith("broken.yaml")
               for p in err.problems)
    f.write_text(f"masst_study: 1\nassembly: {masst.assemblies_dir() / 'minimal.yaml'}\n"
                 "axes:\n  w: {weights: {a: {cC: 1}}}\n")
    assert "configures no GVI analysis" in _problems(f).problems[0].message
    f.write_text("masst_study: 1\nassembly: nowhere.yaml\naxes: {}\n")
    msgs = [p.message for p in _problems(f).problems]
    assert any("should be non-empty" in m or "does not have enough properties" in m for m in msgs)
