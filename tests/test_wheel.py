"""The wheel ships the package with its data: installed in a fresh virtual environment,
every shipped assembly runs from an unrelated folder.

The wheel is built from a copy of the source tree and installed without the
network (``--no-deps --no-index``) into a venv that sees the test environment's
packages (numpy, scipy, ...) but not the source tree: ``PYTHONPATH`` is
dropped, the commands run in another folder, and the test checks that the
``masst`` imported is the venv's.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
KEEP_OUT = shutil.ignore_patterns(".git", "build", "dist", "*.egg-info", "__pycache__", ".*cache",
                                  "tests", "notebooks", "benchmarks", "docs", "tools")


def _run(cmd, cwd, env, timeout=900):
    res = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True,
                         timeout=timeout)
    assert res.returncode == 0, f"{' '.join(map(str, cmd))}\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    return res


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    base = tmp_path_factory.mktemp("wheel")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["PIP_NO_INDEX"] = "1"  # nothing from the network
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    src = base / "src"
    shutil.copytree(REPO, src, ignore=KEEP_OUT)
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-w",
          base / "dist", src], cwd=base, env=env)
    wheels = list((base / "dist").glob("masst_py-*.whl"))
    assert len(wheels) == 1
    _run([sys.executable, "-m", "venv", "--system-site-packages", base / "venv"], cwd=base, env=env)
    bindir = base / "venv" / "bin"
    _run([bindir / "python", "-m", "pip", "install", "--no-deps", "--no-index", wheels[0]],
         cwd=base, env=env)
    elsewhere = base / "elsewhere"
    elsewhere.mkdir()
    return bindir, elsewhere, env, wheels[0]


@pytest.mark.slow
def test_the_wheel_holds_the_shipped_data(venv):
    import zipfile

    names = zipfile.ZipFile(venv[3]).namelist()
    for expected in ("masst/components/airframe/reference_airframe.npz",
                     "masst/components/rotor_family/rotor_family.h5",
                     "masst/components/pilot/bdft_mayo.yaml",
                     "masst/assemblies/reference_helicopter.yaml",
                     "masst/schema/assembly-v1.json",
                     "masst/parts/rotor/forward_flight.py"):
        assert expected in names


@pytest.mark.slow
def test_the_installed_package_is_the_wheels(venv):
    bindir, elsewhere, env, _ = venv
    res = _run([bindir / "python", "-c", "import masst; print(masst.__file__)"], elsewhere, env)
    assert Path(res.stdout.strip()).is_relative_to(bindir.parent), res.stdout
    res = _run([bindir / "python", "-c", "import masst; masst.load_assembly('reference').build(); "
                "print(masst.components_dir())"], elsewhere, env)
    assert Path(res.stdout.strip()).is_relative_to(bindir.parent), res.stdout


@pytest.mark.slow
def test_the_installed_command_runs_every_shipped_assembly(venv):
    bindir, elsewhere, env, _ = venv
    masst = bindir / "masst"
    names = _run([bindir / "python", "-c", "from masst.data_paths import shipped_assemblies; "
                  "print(' '.join(shipped_assemblies()))"], elsewhere, env).stdout.split()
    assert {"reference", "minimal", "seed001_heave_coning", "ground_resonance"} <= set(names)
    for name in names:
        res = _run([masst, "validate", name], elsewhere, env)
        assert "valid" in res.stdout
    res = _run([masst, "stability", "seed001_heave_coning"], elsewhere, env)
    assert "loop" in res.stdout or "stable" in res.stdout
    _run([masst, "-q", "report", "reference", "-o", "r"], elsewhere, env)
    page = (elsewhere / "r" / "index.html").read_text(encoding="utf-8")
    assert "GVI report" in page and "N<sub>b</sub>/rev" in page
