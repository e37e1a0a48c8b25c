"""The shipped reference airframe: reproducible from its script, plausible, loadable."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from masst.io.modal_tables import load_modal_table
from masst.library import reference_airframe
from masst.parts.cbcheck import mass_properties
from masst.parts.modal import REFERENCE_AIRFRAME_FILE, REFERENCE_AIRFRAME_NODES

SCRIPT = Path(__file__).resolve().parents[1] / "components" / "airframe" / \
    "build_reference_airframe.py"


@pytest.fixture(scope="module")
def builder():
    spec = importlib.util.spec_from_file_location("build_reference_airframe", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def shipped():
    return load_modal_table(REFERENCE_AIRFRAME_FILE)


def test_shipped_file_is_reproduced_by_the_script(builder, shipped):
    import scipy.linalg

    fresh = builder.build()
    assert fresh.dofs == shipped.dofs and fresh.mode_ids.tolist() == shipped.mode_ids.tolist()
    # rounding differs with the BLAS kernel and thread count the file was built with: the
    # symmetric-definite eigenvalue error bound is ~ eps * lambda_max / lambda per mode (and
    # ~ eps * lambda_max / gap for the shapes): lambda_max ~ 1.7e13 (rad/s)^2 makes it
    # 1e-6 for the first mode; observed differences between BLAS thread counts: 5e-8
    fe = builder.airframe_fe()
    lam_max = scipy.linalg.eigh(fe.K.toarray() if hasattr(fe.K, "toarray") else fe.K,
                                fe.M.toarray() if hasattr(fe.M, "toarray") else fe.M,
                                eigvals_only=True)[-1]
    eps = np.finfo(float).eps
    w2 = (2 * np.pi * shipped.freq_hz) ** 2
    elastic = w2 > 0
    np.testing.assert_array_equal(fresh.freq_hz[~elastic], 0.0)
    f_tol = eps * lam_max / w2[elastic] / 2  # relative error of f = sqrt(lambda) / 2 pi
    # residual modes come from static solves: their error is ~ cond(K_elastic) eps,
    # cond = lambda_max / lambda_first_elastic (the bound of the first elastic mode)
    n_normal = shipped.metadata["n_normal_modes"]
    f_tol[n_normal - 6:] = eps * lam_max / w2[6] / 2
    assert np.all(np.abs(fresh.freq_hz[elastic] / shipped.freq_hz[elastic] - 1) <= f_tol)
    gap = np.min(np.diff(w2[elastic]))
    np.testing.assert_allclose(fresh.shapes[:, elastic], shipped.shapes[:, elastic], rtol=0,
                               atol=eps * lam_max / gap * np.abs(shipped.shapes).max())
    assert dict(fresh.nodes) == dict(shipped.nodes)
    assert fresh.metadata["mode_labels"] == shipped.metadata["mode_labels"]


def test_modes_are_mass_orthonormal_for_the_fe_model(builder, shipped):
    # invariant: Phi^T M Phi = I and Phi^T K Phi = diag(omega^2) on the FE matrices
    fe = builder.airframe_fe()
    Phi = shipped.shapes
    np.testing.assert_allclose(Phi.T @ (fe.M @ Phi), np.eye(shipped.n_modes), atol=1e-8)
    w2 = (2 * np.pi * shipped.freq_hz) ** 2
    np.testing.assert_allclose(Phi.T @ (fe.K @ Phi), np.diag(w2), atol=1e-6 * w2.max())


def test_plausible_medium_helicopter(shipped):
    meta = shipped.metadata
    # mass and CG from the rigid modes agree with the FE totals stored at build time
    m, cg, inertia = mass_properties(shipped.rigid_body_mass())
    assert 4000.0 <= m <= 6000.0
    assert m == pytest.approx(meta["total_mass_kg"], rel=1e-6)
    np.testing.assert_allclose(cg, meta["cg_m"], atol=1e-5)
    assert abs(cg[0]) < 0.5  # CG close to the rotor shaft
    assert np.all(np.linalg.eigvalsh(inertia) > 0)
    f = shipped.freq_hz
    assert np.all(f[:6] == 0.0) and np.all(np.diff(f[6:]) > 0)
    # expected: first vertical and lateral bending 5-12 Hz, more modes to 30 Hz
    labels = meta["mode_labels"]
    assert labels[6].startswith("vertical") and 5.0 <= f[6] <= 12.0
    assert labels[7].startswith("lateral") and 5.0 <= f[7] <= 12.0
    assert np.count_nonzero((f > 12.0) & (f <= 30.0)) >= 4
    n = meta["n_normal_modes"]
    assert f[n - 1] <= meta["f_max_hz"] < f[n]  # residual modes above the normal ones
    # twice the highest loaded harmonic (10/rev) is not covered: residuals, and it says so
    assert "residual" in meta["modal_set"] and len(meta["residual_dofs"]) == n_res(meta)


def n_res(meta):
    return sum(lab.startswith("residual") for lab in meta["mode_labels"])


def test_frame_is_right_handed_with_pilot_on_the_right(shipped):
    # x forward, y left, z up: the pilot's (right-hand) seat is at y < 0, the collective
    # at his left hand is at larger y, the tail at x < 0, the hub above the floor
    nodes = shipped.nodes
    assert nodes["seat"][1] < 0 and nodes["pedal"][1] < 0 and nodes["cyclic"][1] < 0
    assert nodes["seat"][1] < nodes["collective"][1] < 0
    assert nodes["tail_rotor"][0] < 0 < nodes["nose"][0] and nodes["hub"][2] > 2.0
    assert "y left" in shipped.metadata["axes"]


def test_delivered_modal_set_matches_all_modes_at_nb_rev(builder, tmp_path):
    """The reference helicopter's seat response at N_b/rev with the delivered modal set is
    within 5 % of the model with every FE mode (all 168 elastic modes)."""
    import masst
    from masst.io.modal_tables import save_modal_table
    from masst.sweep import frequency_response

    full = builder.build(f_max_hz=1e9, residual_dofs=())
    save_modal_table(full, tmp_path / "all_modes.h5")
    ref = masst.assemblies_dir() / "reference_helicopter.yaml"
    text = ref.read_text()
    opts = "options: {damping: $airframe_damping}"
    assert "type: airframe/reference" in text and opts in text
    text = text.replace("type: airframe/reference", "type: airframe/modal_file", 1).replace(
        opts, f"options: {{path: {tmp_path / 'all_modes.h5'}, damping: $airframe_damping}}", 1)
    (tmp_path / "all.yaml").write_text(text)
    nb = 5 * 330 / 60
    outs = ["seat_az", "seat_ax", "seat_ay"]
    ins = ["hub_fz", "hub_fx", "hub_fy", "hub_mx", "hub_my"]
    H = {}
    for key, path in (("delivered", ref), ("all", tmp_path / "all.yaml")):
        fr = frequency_response(masst.load_assembly(path).build(), [nb], inputs=ins,
                                outputs=outs)
        H[key] = np.array([[fr.get(o, i)[0] for i in ins] for o in outs])
    rel = np.abs(H["delivered"] - H["all"]) / np.abs(H["all"])
    assert rel[0].max() < 0.05  # seat vertical per each hub load component
    assert np.abs(H["delivered"] - H["all"]).max() < 0.05 * np.abs(H["all"]).max()


def test_loader_and_named_nodes():
    af = reference_airframe()
    for node in REFERENCE_AIRFRAME_NODES:
        assert node in af.nodes and f"{node}.z" in af.dofs
    assert af.nodes["hub"][2] > af.nodes["mast_base"][2] > af.nodes["seat"][2]
    # 1.5% modal damping on elastic modes: C = 2 zeta omega (unit modal masses)
    md = load_modal_table(REFERENCE_AIRFRAME_FILE)
    w = 2 * np.pi * md.freq_hz
    np.testing.assert_allclose(np.diag(af.C), 2 * 0.015 * w, rtol=1e-14)
    small = reference_airframe(n_modes=8, damping=0.03)
    assert small.n_coords == 8 and small.C[7, 7] == pytest.approx(2 * 0.03 * w[7])
    band = reference_airframe(freq_range_hz=(5.0, 12.0))
    assert band.n_coords == 2
    sys = small.to_system(inputs=["hub.z:force"], outputs={"seat_az": "seat.z:acc"})
    assert sys.outputs == ("seat_az",) and sys.output_units == ("m/s^2",)


AIRFRAME_ONLY = """masst_assembly: 1
name: airframe_only
components:
  airframe:
    type: {type}
    options: {options}
"""


def test_airframe_types_build_from_the_table_the_assembly_layer_reads(tmp_path):
    """Both airframe types build the table the assembly layer read for them, the same
    Structure (exact: same table, same builder) as reading the file by hand."""
    import masst
    from masst.io.modal_tables import save_modal_table

    small = load_modal_table(REFERENCE_AIRFRAME_FILE).select(n_modes=9)
    save_modal_table(small, tmp_path / "nine.h5")
    for kind, opts, table in (
            ("airframe/reference", "{f_max: 12 Hz}", load_modal_table(REFERENCE_AIRFRAME_FILE)),
            ("airframe/modal_file", f"{{path: {tmp_path / 'nine.h5'}, damping: 0.02}}", small)):
        (tmp_path / "a.yaml").write_text(AIRFRAME_ONLY.format(type=kind, options=opts))
        built = masst.load_assembly(tmp_path / "a.yaml").components()["airframe"]
        by_hand = table.to_structure(name="airframe", damping=0.02 if "path" in opts else 0.015,
                                     freq_range_hz=None if "path" in opts else (0.0, 12.0))
        for X, Y in ((built.M, by_hand.M), (built.K, by_hand.K), (built.Phi, by_hand.Phi)):
            np.testing.assert_array_equal(X, Y)


def test_a_modal_file_type_without_its_file_is_refused_with_the_option_named(tmp_path):
    import masst
    from masst.loader.assembly_file import SpecError

    (tmp_path / "a.yaml").write_text(AIRFRAME_ONLY.format(type="airframe/modal_file",
                                                          options="{damping: 0.02}"))
    with pytest.raises(SpecError, match=r"a.yaml:\d+: .*'airframe/modal_file' needs the option "
                                        r"'path' \(the modal table file\)"):
        masst.load_assembly(tmp_path / "a.yaml").components()


def test_validating_the_reference_helicopter_does_not_import_h5py():
    # the shipped table is NPZ (numpy reads it): validate, a first build and the
    # commands that write no HDF5 need no h5py (a fresh process sees what is imported)
    import subprocess
    import sys
    import textwrap

    code = textwrap.dedent("""
        import contextlib, io, sys
        from masst.cli import main
        with contextlib.redirect_stdout(io.StringIO()):
            assert main(["validate", "reference"]) == 0
        print(sorted(m for m in sys.modules if m.split(".")[0] == "h5py"))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"
    assert REFERENCE_AIRFRAME_FILE.suffix == ".npz"
