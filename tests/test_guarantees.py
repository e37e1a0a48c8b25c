"""One test per guarantee of docs/guarantees.md (the focused files hold the rest:
test_fuzz_readers, test_edge_cases, test_fault_injection, test_determinism).

Each test is named after its guarantee; the docs page lists them by number.
"""

import inspect
import os
from pathlib import Path

import fuzz_harness as fh
import numpy as np
import pytest

import masst
import masst.errors as errors
import masst.io.h5safe as h5safe
from masst import Structure, System, interconnect
from masst.cli import main
from masst.io.atomic import atomic_folder, atomic_path
from masst.loader.assembly_file import SpecError


# -- G1 errors -----------------------------------------------------------------------------
def test_g1_every_documented_error_is_a_masst_error_and_value_errors_are_value_errors():
    classes = [getattr(errors, n) for n in errors.__all__ if inspect.isclass(getattr(errors, n))]
    assert len(classes) >= 12
    for cls in classes:
        assert issubclass(cls, errors.MasstError), cls
    for cls in (errors.ValidationError, errors.FileFormatError, errors.AlgebraicLoopError):
        assert issubclass(cls, ValueError)  # 'except ValueError' keeps working in user code
    assert issubclass(SpecError, errors.ValidationError)
    err = errors.unknown_name("output", "seat_ax", ["seat_az", "eye_az"], where="system 'h'")
    assert err.suggestions == ("seat_az",) and "did you mean 'seat_az'?" in str(err)


# -- G2 validation at construction ---------------------------------------------------------
@pytest.mark.parametrize("make, exc, match", [
    (lambda: System([[1.0, 0.0]], [[1.0]], [[1.0]], [[0.0]], name="p"), errors.DimensionError,
     r"system 'p': matrix A has shape \(1, 2\) but should be square"),
    (lambda: System([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["u", "u"], name="p"),
     errors.DimensionError, "2 input names given but there are 1 inputs"),
    (lambda: System.gain(np.eye(2), inputs=["u", "u"], name="p"), errors.DuplicateNameError,
     r"duplicate input names \['u'\]"),
    (lambda: System.gain(1.0, name="a.b"), errors.ValidationError, "without dots"),
    (lambda: System.gain(1.0, inputs=["u"], outputs=["y"]).select(outputs=["z"]),
     errors.NameLookupError, "unknown output 'z'"),
    (lambda: Structure([[1.0]], [[0.0]], [[-1.0]], dofs=["n.z"], name="s"),
     errors.MatrixPropertyError, "component 's': stiffness matrix K is not positive semidefinite"),
    (lambda: Structure([[1.0, 0.1], [0.0, 1.0]], np.zeros((2, 2)), np.eye(2), dofs=["a.z", "b.z"],
                       name="s"), errors.MatrixPropertyError, "mass matrix M is not symmetric"),
    (lambda: Structure([[1.0]], [[0.0]], [[1.0]], dofs=["n.q"], name="s"), errors.ValidationError,
     "DOF label 'n.q' has component 'q'"),
    (lambda: System([[1j]], [[1.0]], [[1.0]], [[0.0]], name="p"), errors.ValidationError,
     "matrix A is complex"),
])
def test_g2_constructors_validate_shapes_names_values_and_properties(make, exc, match):
    with pytest.raises(exc, match=match):
        make()


# -- G3 immutability -----------------------------------------------------------------------
def test_g3_models_and_results_are_immutable():
    sys = System([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["u"], outputs=["y"])
    with pytest.raises(AttributeError, match="immutable"):
        sys.A = np.zeros((1, 1))
    with pytest.raises(ValueError, match="read-only"):
        sys.A[0, 0] = 2.0
    fr = masst.frequency_response(sys, [1.0])
    with pytest.raises(ValueError, match="read-only"):
        fr.response[0, 0, 0] = 0.0
    meta = System.gain(1.0, metadata={"k": [1]}).metadata
    with pytest.raises(TypeError):
        meta["k"] = 2


# -- G4 assembly files -----------------------------------------------------------------------
def test_g4_assembly_problems_are_all_reported_with_file_line_and_key(tmp_path):
    text = (masst.assemblies_dir() / "minimal.yaml").read_text()
    bad = (text.replace("type: lumped/chain", "type: lumped/chian")
               .replace("f_max: 30 Hz", "f_max: 30 furlongs"))
    path = tmp_path / "two.yaml"
    path.write_text(bad)
    with pytest.raises(SpecError) as info:
        masst.load_assembly(path)
    probs = info.value.problems
    assert len(probs) == 2 and all(p.file == str(path) and p.line for p in probs)
    keys = sorted(".".join(map(str, p.path)) for p in probs)
    assert keys == ["analysis.sweep", "components.body.type"]
    assert "did you mean 'lumped/chain'?" in str(info.value)


@pytest.mark.parametrize("text, match", [
    ("masst_assembly: 1\nname: d\ncomponents: " + "[" * 3000 + "]" * 3000, "nested too deeply"),
    ("masst_assembly: 1\nname: b\na: &a [x, x, x, x, x, x, x, x, x, x]\n"
     + "".join(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}" if k > 1 else "*a"] * 10) + "]\n"
               for k in range(1, 7)), "expands .through its YAML aliases. to more than 200000 values"),
    ("masst_assembly: 1\nname: \x00\n", "YAML"),
    ("", "the file is empty"),
])
def test_g4_hostile_yaml_is_refused_with_bounded_work(tmp_path, monkeypatch, text, match):
    # the work is counted, not timed: every value the loader builds passes through
    # _convert, so its calls bound the work whatever the machine's speed
    from masst.io import yaml_source

    calls = [0]
    real = yaml_source._convert

    def counting(*args, **kwargs):
        calls[0] += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(yaml_source, "_convert", counting)
    path = tmp_path / "hostile.yaml"
    path.write_text(text)
    with pytest.raises(SpecError, match=match):
        masst.load_assembly(path)
    # the billion-laughs document expands to 10^7 values: it is given up at the limit
    assert calls[0] <= yaml_source.MAX_VALUES + 1


# -- G5 connections ----------------------------------------------------------------------------
def test_g5_connections_check_units_names_and_algebraic_loops():
    a = System.gain(1.0, inputs=["u"], outputs=["y"], input_units=["m"], output_units=["m"],
                    name="a")
    b = System.gain(1.0, inputs=["u"], outputs=["y"], input_units=["rad"], name="b")
    with pytest.raises(errors.UnitError, match=r"'a.y' \[m\] cannot drive 'b.u' \[rad\]"):
        interconnect([a, b], [("a.y", "b.u")], inputs=["a.u"], outputs=["b.y"])
    with pytest.raises(errors.AlgebraicLoopError, match="singular algebraic loop"):
        interconnect([a, a.replace(name="c")], [("a.y", "c.u"), ("c.y", "a.u")], inputs=[],
                     outputs=["a.y"])
    with pytest.raises(errors.NameLookupError, match="did you mean 'y'"):
        interconnect([a], [], inputs=["a.u"], outputs=["a.yy"])


# -- G6 readers --------------------------------------------------------------------------------
def test_g6_readers_name_the_file_in_every_error(tmp_path):
    # the fuzzing (test_fuzz_readers) checks the exception types; here: the message names the file
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(100))
    from masst.identify import load_block
    from masst.indices import load_gvi, load_harmonics, load_hub_loads, load_nbrev
    from masst.io import load_frequency_response, load_modal_table, load_timeseries
    from masst.stability import load_population
    from masst.timedomain import load_simulation
    from masst.trim import load_family

    # every load_<kind> of the persistence layer
    for reader in (masst.load, load_family, load_modal_table, load_timeseries, load_simulation,
                   load_frequency_response, load_block, load_gvi, load_nbrev, load_harmonics,
                   load_hub_loads, load_population):
        with pytest.raises(errors.FileFormatError, match="junk.h5"):
            reader(junk)
    with pytest.raises(FileNotFoundError, match="nothing.h5"):
        masst.load(tmp_path / "nothing.h5")


# -- G7 sealed HDF5 ------------------------------------------------------------------------------
def test_g7_a_sealed_file_changed_after_writing_is_rejected(tmp_path):
    p = masst.save(System.gain(np.arange(6.0).reshape(2, 3)), tmp_path / "m.h5")
    assert h5safe.seal_state(p) == "sealed"
    data = bytearray(p.read_bytes())
    k = data.find(np.float64(5.0).tobytes())  # one matrix entry, 5.0 -> 5.000000000000001
    data[k] ^= 1
    p.write_bytes(bytes(data))
    with pytest.raises(errors.FileFormatError, match="m.h5' is damaged: its contents changed"):
        masst.load(p)
    h5safe.seal_h5(p)  # a deliberate edit, re-sealed: loads, with the edited value
    assert masst.load(p).D[1, 2] == np.nextafter(5.0, 6.0)


def test_g7_an_unsealed_file_that_hangs_libhdf5_is_refused(tmp_path, monkeypatch):
    import h5py

    p = tmp_path / "foreign.h5"
    with h5py.File(p, "w") as f:  # written by another program: no seal
        f.attrs["format"] = "masst-system"
        f.create_dataset("inputs", data=np.array(["a", "bb", "ccc"], dtype=object),
                         dtype=h5py.string_dtype())
    fh.global_heap_loop(p)  # libhdf5 2.0 loops forever reading these strings
    monkeypatch.setattr(h5safe, "PROBE_TIME_S", 1.0)
    # the probe gave up at the limit set (a probe without one would hang this test)
    with pytest.raises(errors.FileFormatError, match="libhdf5 did not finish reading it within 1 s"):
        masst.load(p)


# -- G8 atomic outputs ----------------------------------------------------------------------------
def test_g8_outputs_appear_complete_or_not_at_all(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("previous")
    with pytest.raises(RuntimeError, match="half way"):
        with atomic_path(target) as tmp:
            Path(tmp).write_text("partial")
            raise RuntimeError("half way")
    assert target.read_text() == "previous" and os.listdir(tmp_path) == ["out.csv"]
    with pytest.raises(FileNotFoundError, match="output folder"):
        with atomic_path(tmp_path / "missing" / "x.csv"):
            pass
    with atomic_folder(tmp_path / "report") as tmp:
        (tmp / "a.txt").write_text("new")
    assert (tmp_path / "report" / "a.txt").read_text() == "new"
    mode = os.stat(target).st_mode & 0o777
    with atomic_path(target) as tmp:
        Path(tmp).write_text("new")
    assert os.stat(target).st_mode & 0o777 == mode  # umask permissions, not mkstemp's 0600


def _dead_pid() -> int:
    """The process id of a writer that has exited (a child that exits at once)."""
    dead = os.fork()
    if dead == 0:  # pragma: no cover - a writer that exits at once
        os._exit(0)
    os.waitpid(dead, 0)
    return dead


def test_g8_temporaries_of_killed_writers_are_removed_by_the_next_write(tmp_path):
    from masst.io import atomic

    dead = _dead_pid()
    stale = tmp_path / f".out.h5.{atomic._HOST}-{dead}.abc123.h5"
    stale.write_bytes(b"half")
    other_host = tmp_path / f".out.h5.00000000-{dead}.abc123.h5"  # not ours to judge
    other_host.write_bytes(b"half")
    masst.save(System.gain(1.0), tmp_path / "out.h5")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["out.h5", other_host.name])


def test_g8_a_writer_of_many_files_may_clean_once_instead_of_per_file(tmp_path):
    # a batch study cleans its cases' temporaries once per task: its per-file writes skip
    # the listing (which would make a study's writes quadratic in its number of cases)
    from masst.io import atomic
    from masst.io.h5safe import write_h5

    dead = _dead_pid()
    stale = tmp_path / f".out.h5.{atomic._HOST}-{dead}.abc123.h5"
    stale.write_bytes(b"half")
    with write_h5(tmp_path / "out.h5", clean_stale=False) as f:
        f["x"] = [1.0]
    assert stale.exists()
    with write_h5(tmp_path / "out.h5") as f:
        f["x"] = [2.0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.h5"]


# -- G9 determinism ----------------------------------------------------------------------------
def test_g9_repeated_calls_give_bitwise_identical_results():
    rng = np.random.default_rng(5)
    n = 30
    sys = System(rng.standard_normal((n, n)) - 6 * np.eye(n), rng.standard_normal((n, 2)),
                 rng.standard_normal((3, n)), np.zeros((3, 2)))
    f = np.linspace(0.0, 10.0, 500)
    first = masst.frequency_response(sys, f).response
    masst.frequency_response(sys, f[::7], method="schur")  # other work in between
    assert np.array_equal(masst.frequency_response(sys, f).response, first)
    assert masst.frequency_response(sys, f).response.tobytes() == first.tobytes()


# -- G10 numerical behaviour is reported -----------------------------------------------------------
def test_g10_the_sweep_says_which_algorithm_ran_and_flags_poles():
    sys = System([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]],
                 inputs=["f"], outputs=["x"], name="free_mass")
    fr = masst.frequency_response(sys, [0.0, 1.0])
    assert fr.at_pole.tolist() == [True, False]
    assert "1 frequencies at a pole set to inf" in fr.method
    assert fr.method.split(" ")[0] in ("eig", "schur", "hessenberg", "modal2")


# -- G11 units -------------------------------------------------------------------------------------
def test_g11_units_are_converted_where_read_and_unknown_units_are_refused():
    from masst.io.timeseries import to_si
    from masst.io.units import convert

    assert convert(330.0, "rpm", "rad/s") == pytest.approx(330 * 2 * np.pi / 60, rel=1e-15)
    np.testing.assert_array_equal(to_si([1.0], "mm/s^2")[0], [1e-3])
    with pytest.raises(errors.UnitError, match="cannot convert 'kg' to 'm'"):
        convert(1.0, "kg", "m")
    with pytest.raises(errors.UnitError, match="unknown unit 'parsec'"):
        to_si([1.0], "parsec", where="file x.csv")


# -- G12 command line ----------------------------------------------------------------------------
def test_g12_the_cli_reports_errors_in_one_line_and_exit_status_1(tmp_path, capsys):
    assert main(["build", str(tmp_path / "none.yaml"), "-o", str(tmp_path / "m.h5")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("masst: error: ") and err.count("\n") == 2  # head + one problem
    assert "Traceback" not in err and not (tmp_path / "m.h5").exists()
    assert main(["build", str(masst.assemblies_dir() / "minimal.yaml"), "-o",
                 str(tmp_path / "m.txt")]) == 1
    assert "use a file name ending in .h5 or .hdf5 or .mat" in capsys.readouterr().err
    assert main(["--debug", "validate", str(tmp_path / "none.yaml")]) == 1
    assert "Traceback" in capsys.readouterr().err  # --debug shows it


def test_g12_ctrl_c_exits_with_status_130(monkeypatch, capsys):
    import masst.commands

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(masst.commands, "run", interrupted)
    assert main(["components"]) == 130
    assert capsys.readouterr().err == "masst: interrupted\n"
