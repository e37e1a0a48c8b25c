"""The command-line conventions of docs/cli.md: one tree, global options anywhere, '-'."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import masst
from masst.cli import SUBCOMMANDS, build_parser, main

ROOT = Path(__file__).parents[1]
MINIMAL = masst.assemblies_dir() / "minimal.yaml"


def _masst(*args, stdin=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "masst.cli", *args], env=env, input=stdin,
                          capture_output=True, text=True, timeout=300)


def test_one_tree_with_every_subcommand():
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert {"validate", "build", "sweep", "gvi", "stability", "report", "components", "ports",
            "params", "identify", "batch", "simulate", "measure"} <= set(sub.choices)
    assert len(SUBCOMMANDS) >= 12
    # identify and batch options are parsed by the tree itself (no argv rewriting)
    args = build_parser().parse_args(["identify", "r.csv", "--input", "a", "--output", "b",
                                      "-o", "d", "-q"])
    assert args.quiet and args.data == ["r.csv"] and args.out == "d"
    args = build_parser().parse_args(["--debug", "batch", "s.yaml", "-o", "d", "--resume"])
    assert args.debug and args.resume and not args.quiet


@pytest.mark.parametrize("argv", [["-q", "validate", str(MINIMAL)],
                                  ["validate", str(MINIMAL), "-q"],
                                  ["validate", "-q", str(MINIMAL)]])
def test_global_options_before_or_after_the_command(argv, capsys):
    assert main(argv) == 0
    assert capsys.readouterr().out == ""


def test_version_and_exit_status_2_for_a_bad_command_line():
    res = _masst("--version")
    assert res.returncode == 0 and res.stdout.startswith(f"masst (MASST-py) {masst.__version__}")
    res = _masst("report", "reference", "-o", "d", "--no-such-option")
    assert res.returncode == 2 and "unrecognized arguments" in res.stderr


def test_dash_is_standard_output_where_it_makes_sense(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = _masst("sweep", str(MINIMAL), "-o", "-")
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("freq_hz,Re mass_az / force [m/s^2/N]")
    for argv in (["build", str(MINIMAL), "-o", "-"], ["report", str(MINIMAL), "-o", "-"]):
        res = _masst(*argv)
        assert res.returncode == 1
        assert "'-' (standard output) is not possible here" in res.stderr
    assert sorted(os.listdir(tmp_path)) == []  # no file named '-'


def test_gvi_csv_on_standard_output(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = _masst("gvi", str(ROOT / "tests" / "data" / "batch" / "small.yaml"), "-o", "-")
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("# MASST-py ") and "# GVI result" in res.stdout
    assert "peak" not in res.stdout
    assert sorted(os.listdir(tmp_path)) == []


def test_dash_reads_the_assembly_from_standard_input(tmp_path):
    res = _masst("-q", "build", "-", "-o", str(tmp_path / "m.h5"), stdin=MINIMAL.read_text())
    assert res.returncode == 0, res.stderr
    assert masst.load(tmp_path / "m.h5").n_states == 2
    res = _masst("validate", "-", stdin="masst_assembly: 1\nname: x\ncomponents: {}\nfoo: 1\n")
    assert res.returncode == 1 and "<stdin>:4: foo: unknown key" in res.stderr, res.stderr


def test_simulate_reads_the_assembly_from_standard_input(tmp_path):
    opts = ["--step", "force=100@0.1", "--duration", "0.5", "--fs", "256", "--channel",
            "mass_az=z:seat"]
    res = _masst("-q", "simulate", "-", *opts, "-o", str(tmp_path / "stdin"),
                 stdin=MINIMAL.read_text())
    assert res.returncode == 0, res.stderr
    assert main(["-q", "simulate", str(MINIMAL), *opts, "-o", str(tmp_path / "file")]) == 0
    from masst.timedomain import load_simulation

    a, b = (load_simulation(tmp_path / d / "time_histories.h5") for d in ("stdin", "file"))
    assert a.outputs == b.outputs and np.array_equal(a.get("mass_az"), b.get("mass_az"))
    assert np.ptp(a.get("mass_az")) > 0   # the step did move the mass


def test_batch_exit_statuses_are_distinct():
    # 0 done, 1 error, 2 bad command line (argparse), 3 some cases failed, 130 interrupted
    from masst.commands import CASES_FAILED

    assert CASES_FAILED not in (0, 1, 2, 130)
    with pytest.raises(SystemExit) as info:
        main(["batch", "--no-such-option"])
    assert info.value.code == 2
    text = (ROOT / "docs" / "cli.md").read_text()
    assert f"**{CASES_FAILED}**" in text


def test_ports_and_params(capsys):
    assert main(["ports", str(MINIMAL), "--json"]) == 0
    ports = json.loads(capsys.readouterr().out)
    assert ports["components"]["body"]["inputs"] == [{"name": "mass.z:force", "unit": "N"}]
    assert ports["unconnected_inputs"] == []
    assert main(["params", "reference", "--json"]) == 0
    params = json.loads(capsys.readouterr().out)["parameters"]
    assert params["rotor_speed"]["unit"] == "rpm" and params["rotor_speed"]["default"] == 330
    assert "rotor" in params["rotor_speed"]["used_by"]
    assert main(["validate", "reference"]) == 0
    out = capsys.readouterr().out
    # grouped by component and DOF set, not ~200 names on one line
    assert "  inputs held at zero (unconnected): 198 in 6 components\n" in out
    assert "    airframe (168): {x,y,z,rx,ry,rz}:force at nose, fus_1, " in out
    assert "    servos (3): theta_0_load, theta_1c_load, theta_1s_load\n" in out
    assert max(len(line) for line in out.splitlines()[1:]) <= 100
    # --json keeps every name
    assert main(["ports", "reference", "--json"]) == 0
    names = json.loads(capsys.readouterr().out)["unconnected_inputs"]
    assert len(names) == 198 and "airframe.nose.x:force" in names


def test_progress_bars_only_on_a_terminal(tmp_path):
    res = _masst("report", str(MINIMAL), "-o", str(tmp_path / "r"))
    assert res.returncode == 0, res.stderr
    assert "\r" not in res.stderr and res.stderr == ""
