"""Tests of YAML assembly files: loading, validation messages with lines, building."""

import os
import subprocess
import sys
from pathlib import Path

import error_bounds as eb
import numpy as np
import pytest

import masst
from masst.errors import NameLookupError, OutOfRangeError, UnitError
from masst.io.units import convert, parse_quantity
from masst.loader.assembly_file import SpecError, load_assembly

BAD = Path(__file__).parent / "data" / "bad_assemblies"

# file -> (expected line, message fragment) of the first problem
CORPUS = {
    "syntax_error.yaml": (5, "YAML syntax error"),
    "unknown_key.yaml": (6, "unknown key 'optoins'; did you mean 'options'?"),
    "wrong_unit.yaml": (8, "cannot convert 'kg' to 'N/m'"),
    "unknown_component.yaml": (5, "unknown component type 'lumped/chian'; did you mean 'lumped/chain'"),
    "dangling_connection.yaml": (11, "component 'body' has no output 'm2.z:acc'; did you mean 'body.m1.z:acc'"),
    "duplicate_name.yaml": (7, "duplicate key 'body' (first on line 4)"),
    "missing_output.yaml": (14, "GVI signal 'seat_az' (given for seat_z) not among the assembly's outputs"),
    "self_include.yaml": (8, "sub-assembly cycle: {BAD}/self_include.yaml:8 includes "
                             "'{BAD}/self_include.yaml'"),
    "algebraic_loop.yaml": (12, "signal connection a.y -> b.u closes a singular algebraic loop "
                                "(I - D E has smallest singular value 0) through the signals "
                                "['a.y', 'b.y']"),
    "param_below_min.yaml": (4, "the default 0.5 kN/m is below its minimum 1 kN/m"),
    "gain_unit.yaml": (8, "the gain (its block declares no units) is a pure number (no unit), "
                          "found '0.9 kg'"),
    "yaml_tag.yaml": (3, "the YAML tag '!!python/object/apply:os.system' is refused"),
    "empty_signals.yaml": (16, "no signals given for foot: give 1 to 3 output names, or set the "
                               "FVI weight cF to 0"),
    "missing_coupling.yaml": (13, "the coupled structures have no mass on the DOFs "
                                  "seat.floor.z: connect them"),
    # the cycle closes in the included file: its line, and the whole chain
    "cycle_a.yaml": (8, "sub-assembly cycle: {BAD}/cycle_a.yaml:8 includes '{BAD}/cycle_b.yaml'; "
                        "{BAD}/cycle_b.yaml:8 includes '{BAD}/cycle_a.yaml'", "cycle_b.yaml"),
}


@pytest.mark.parametrize("fname", sorted(CORPUS))
def test_malformed_corpus(fname):
    line, fragment, *where = CORPUS[fname]
    where = where[0] if where else fname
    with pytest.raises(SpecError) as info:
        load_assembly(BAD / fname).build()
    first = info.value.problems[0]
    assert first.line == line, str(info.value)
    assert fragment.format(BAD=BAD) in first.message, str(info.value)
    assert first.file.endswith(where)
    assert f"{where}:{line}:" in str(info.value)


def test_every_problem_reported_at_once():
    with pytest.raises(SpecError) as info:
        load_assembly(BAD / "many_problems.yaml")
    msgs = [(p.line, p.message) for p in info.value.problems]
    assert [m[0] for m in msgs] == [4, 8, 9, 10, 12]
    assert "unknown unit 'blargs'" in msgs[0][1]
    assert "did you mean 'stiffness'" in msgs[1][1]
    assert "exactly one of 'type', 'file' or 'inline'" in msgs[2][1]
    assert "did you mean 'type'" in msgs[3][1]
    assert "unknown component 'nowhere'" in msgs[4][1]


def test_minimal_builds_with_parameters_and_units():
    asm = load_assembly(masst.assemblies_dir() / "minimal.yaml")
    assert asm.parameters["stiffness"].value == 40e3  # 40 kN/m converted to N/m
    sys_ = asm.build()
    # mass on spring: poles of 100 s^2 + 200 s + 40e3
    # closed form -1 +- j sqrt(399) (a few roundings), against each pole's Wilkinson bound
    lam, bound = eb.eigenvalues_and_bounds(sys_.A)
    order = np.argsort(lam.imag)
    want = np.array([-1 - 1j * np.sqrt(399.0), -1 + 1j * np.sqrt(399.0)])
    eb.assert_within(np.sort_complex(sys_.poles()), want,
                     bound[order] + eb.gamma(4) * np.abs(want), "minimal poles")
    soft = asm.build(stiffness="20 kN/m")
    lam, bound = eb.eigenvalues_and_bounds(soft.A)
    eb.assert_within(np.abs(soft.poles()), np.sqrt(20e3 / 100.0),
                     bound.max() + eb.gamma(3) * np.sqrt(200.0), "|soft poles|")
    assert sys_.metadata["parameters_si"]["mass"] == 100.0
    with pytest.raises(NameLookupError, match="did you mean 'stiffness'"):
        asm.build(stifness=1.0)
    with pytest.raises(OutOfRangeError, match="'stiffness' = 0.01 kN/m is below its minimum 1 kN/m"):
        asm.build(stiffness=10.0)
    with pytest.raises(UnitError, match="dimensions differ"):
        asm.build(stiffness="3 kg")


def test_inline_blocks_and_signal_graph(tmp_path):
    f = tmp_path / "graph.yaml"
    f.write_text("""
masst_assembly: 1
name: graph
components:
  body:
    type: lumped/chain
    options: {masses: [2.0], stiffness: [800.0], damping: [4.0], nodes: [m]}
  pilot:
    inline: {kind: gain, gain: 3.0, inputs: [a], outputs: [f], input_units: [m/s^2], output_units: [N]}
signals:
  - [body.m.z:acc, pilot.a]
  - [-pilot.f, body.m.z:force]
inputs:
  r: body.m.z:force
outputs:
  x: body.m.z:disp
""")
    sys_ = load_assembly(f).build()
    # (m + g) s^2 + c s + k, exactly as the closed form of the acceleration loop
    s = 2j * np.pi * 1.7
    want = 1 / (5.0 * s**2 + 4.0 * s + 800.0)
    eb.assert_within(sys_.evaluate(s)[0, 0], want,
                     eb.evaluate_bound(sys_, s) + eb.formula_error(want, 8), "acceleration loop")


def test_include_and_sub_assembly_and_saved_model(tmp_path):
    (tmp_path / "lib.yaml").write_text("""
masst_library: 1
parameters:
  k: 5 kN/m
components:
  spring_mass:
    type: lumped/chain
    options: {masses: [1.0], stiffness: [$k], nodes: [m]}
""")
    masst.save(masst.System.gain(2.0, inputs=["u"], outputs=["y"], name="g"), tmp_path / "g.h5")
    (tmp_path / "sub.yaml").write_text("""
masst_assembly: 1
name: sub
components:
  g: {inline: {kind: gain, gain: 10.0, inputs: [u], outputs: [y]}}
inputs: {u: g.u}
outputs: {y: g.y}
""")
    (tmp_path / "main.yaml").write_text("""
masst_assembly: 1
name: main
include: [lib.yaml]
components:
  saved: {file: g.h5}
  sub: {file: sub.yaml}
signals:
  - [saved.y, sub.u]
inputs: {u: [saved.u, spring_mass.m.z:force]}
outputs: {y: sub.y, a: spring_mass.m.z:disp}
""")
    asm = load_assembly(tmp_path / "main.yaml")
    sys_ = asm.build(k="10 kN/m")
    # D - C A^-1 B of the balanced realization: the solve bound at s = 0, per output
    want = np.array([[20.0], [1 / 10e3]])
    eb.assert_within(sys_.dc_gain(), want, eb.evaluate_bound(sys_, [0.0])[0]
                     + eb.gamma(2) * np.abs(want), "static gains")


def test_units_helpers():
    assert parse_quantity("330 rpm") == (330.0, "rpm")
    # pint's factors: pi / 180 and 1 / 9.80665 applied, a few roundings each
    eb.assert_within(convert(1.0, "deg", "rad"), np.pi / 180, eb.gamma(4) * np.pi / 180, "deg")
    eb.assert_within(convert(9.80665, "m/s^2", "g_0"), 1.0, eb.gamma(4), "g_0")
    with pytest.raises(UnitError, match="not a number followed by a unit"):
        parse_quantity("fast")
    with pytest.raises(UnitError, match="unknown unit"):
        convert(1.0, "blargs", "m")


def _run_cli(*args, cwd=None):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-m", "masst.cli", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=300)


def test_cli_validate_and_build(tmp_path):
    ok = _run_cli("validate", str(masst.assemblies_dir() / "minimal.yaml"))
    assert ok.returncode == 0 and "valid" in ok.stdout
    bad = _run_cli("validate", str(BAD / "unknown_key.yaml"))
    assert bad.returncode == 1
    assert "unknown_key.yaml:6" in bad.stderr and "Traceback" not in bad.stderr
    out = tmp_path / "m.h5"
    built = _run_cli("build", str(masst.assemblies_dir() / "minimal.yaml"), "-p",
                     "stiffness=30 kN/m", "-o", str(out))
    assert built.returncode == 0, built.stderr
    model = masst.load(out)
    lam, bound = eb.eigenvalues_and_bounds(model.A)
    eb.assert_within(np.abs(model.poles()), np.sqrt(30e3 / 100.0),
                     bound.max() + eb.gamma(3) * np.sqrt(300.0), "|poles| from the CLI")
    mat = _run_cli("build", str(masst.assemblies_dir() / "minimal.yaml"), "-o", str(tmp_path / "m.mat"))
    assert mat.returncode == 0 and (tmp_path / "m.mat").exists()


def test_cli_failure_leaves_no_output(tmp_path):
    out = tmp_path / "never.h5"
    res = _run_cli("build", str(BAD / "dangling_connection.yaml"), "-o", str(out))
    assert res.returncode == 1 and "dangling_connection.yaml:11" in res.stderr
    assert list(tmp_path.iterdir()) == []
    res = _run_cli("build", str(masst.assemblies_dir() / "minimal.yaml"), "-p", "nope=1",
                   "-o", str(out))
    assert res.returncode == 1 and res.stderr.count("\n") == 1  # one line
    assert list(tmp_path.iterdir()) == []


def _mutated_documents(n: int, seed: int):
    """Shipped assemblies with one or two entries retyped or renamed: the values and
    keys where two validators could differ (numbers as keys, integral floats, booleans,
    NaN, strings ending in a newline, quantities as mappings)."""
    import copy
    import random

    from masst.io.yaml_source import load_located

    docs = [load_located(f).data for f in sorted(masst.assemblies_dir().glob("*.yaml"))]
    values = [1, 1.0, 0, -1, 2.5, True, None, "5", "", "a\n", "10 kN/m", float("nan"),
              float("inf"), 10 ** 30, [], {}, {5: 1}, {"Fx": 1}, {"value": 1, "unit": "m"},
              [1, 2], {"5": 1}, {True: 1}, {None: 1}]
    keys = [5, "5", True, None, 1.5, "x\n", "Fx", "type", -1]

    def paths(d, p=()):
        yield p
        items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else ()
        for k, v in items:
            yield from paths(v, p + (k,))

    rnd = random.Random(seed)
    for _ in range(n):
        d = copy.deepcopy(rnd.choice(docs))
        for _ in range(rnd.randint(1, 2)):
            path = rnd.choice([p for p in paths(d) if p])
            parent = d
            for k in path[:-1]:
                parent = parent[k]
            if isinstance(parent, dict) and rnd.random() < 0.4:
                parent[rnd.choice(keys)] = parent.pop(path[-1])
            else:
                parent[path[-1]] = copy.deepcopy(rnd.choice(values))
        yield d


def test_a_document_the_compiled_check_accepts_is_valid_for_jsonschema():
    # valid documents skip the jsonschema package (its messages are only needed for
    # problems): the compiled check must never accept what jsonschema rejects
    import jsonschema

    from masst.loader import assembly_file

    schema = assembly_file._schema()
    reference = jsonschema.Draft202012Validator(schema)
    seen = {True: 0, False: 0}
    for data in _mutated_documents(600, seed=3):
        fast = assembly_file._valid_at_once(data, schema)
        seen[fast] += 1
        if fast:
            assert reference.is_valid(data)
    assert min(seen.values()) > 50   # both outcomes were exercised
    # the shipped files (the reference helicopter's hub-load harmonics are numeric keys)
    for f in sorted(masst.assemblies_dir().glob("*.yaml")):
        from masst.io.yaml_source import load_located

        assert assembly_file._valid_at_once(load_located(f).data, schema), f


def test_keys_are_checked_as_strings_and_odd_keys_go_to_jsonschema():
    # what makes the str of a numeric key safe: no property is named like one, and no
    # pattern matches a number (an additional property stays additional)
    import json
    import re
    from importlib import resources

    from masst.loader.assembly_file import _string_keys

    def walk(node, names, patterns):
        if isinstance(node, dict):
            names.update(node.get("properties", {}))
            patterns.update(node.get("patternProperties", {}))
            if isinstance(node.get("pattern"), str):
                patterns.add(node["pattern"])
            for v in node.values():
                walk(v, names, patterns)
        elif isinstance(node, list):
            for v in node:
                walk(v, names, patterns)

    for name in ("assembly-v1.json", "study-v1.json"):
        names, patterns = set(), set()
        walk(json.loads(resources.files("masst").joinpath("schema", name).read_text()),
             names, patterns)
        numbers = ("5", "-1", "1.5", "1e+30", "-2.5e-07")
        assert names and not names & set(numbers)
        assert patterns and not [(p, k) for p in patterns for k in numbers if re.search(p, k)]

    assert _string_keys({5: [{-1: 1, 1.5: 3}], "a": "b"}) == {"5": [{"-1": 1, "1.5": 3}], "a": "b"}
    with pytest.raises(TypeError, match="twice"):
        _string_keys({5: 1, "5": 2})
    for odd in ((1, 2), True, None, float("nan"), float("inf")):
        with pytest.raises(TypeError, match="mapping key"):
            _string_keys({"x": [{odd: 1}]})


def test_validate_reads_a_valid_file_without_jsonschema_or_h5py():
    # a fresh process: a valid assembly is checked by the compiled validator alone, and
    # the shipped airframe table is NPZ
    code = ("import contextlib, io, sys\n"
            "from masst.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    assert main(['validate', 'reference']) == 0\n"
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'jsonschema', 'h5py'}))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


def test_without_jsonschema_rs_every_file_goes_to_jsonschema(monkeypatch):
    # the compiled check is an optimisation: without it the same problems are found
    from masst.loader import assembly_file

    monkeypatch.setitem(sys.modules, "jsonschema_rs", None)   # import fails
    from masst.io.yaml_source import load_located

    valid = load_located(masst.assemblies_dir() / "minimal.yaml").data
    assert not assembly_file._valid_at_once(valid, assembly_file._schema())
    assert load_assembly("reference").name == "reference_helicopter"
    with pytest.raises(SpecError, match="unknown key 'optoins'"):
        load_assembly(BAD / "unknown_key.yaml")
