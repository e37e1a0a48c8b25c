"""Six-component harmonic hub loads: superposition with phases, force at an offset, YAML."""

import numpy as np
import pytest
import scipy.linalg
from error_bounds import EPS

from masst.errors import NameLookupError, ValidationError
from masst.indices import (
    HUB_LOAD_COMPONENTS,
    HubLoadSet,
    force_at_offset,
    load_hub_loads,
    load_set_response,
    save_hub_loads,
)
from masst.io.tables import csv_mark
from masst.parts.beam_fe import BeamSection, beam_model
from masst.parts.cbcheck import rigid_body_modes
from masst.parts.modal import ModalData
from masst.sweep import frequency_response

HUB = (0.0, 0.0, 0.0)
TOP = np.array([0.3, -0.2, 1.1])  # rotor-head point, rigidly tied to the hub node


def _beam():
    """Free-free beam along x (a fuselage stick) with a heavy hub node in the middle."""
    sec = BeamSection(E=7e10, G=2.7e10, A=2e-3, Iy=4e-6, Iz=6e-6, J=5e-6,
                      mass_per_length=20.0, polar_inertia_per_length=0.2)
    xs = (-2.0, -1.0, 0.0, 1.0, 2.0)
    names = ["a", "b", "hub", "c", "d"]
    nodes = {n: (x, 0.0, 0.0) for n, x in zip(names, xs, strict=True)}
    elements = [(names[i], names[i + 1], sec) for i in range(4)]
    fe = beam_model(nodes, elements, point_masses={"hub": (80.0, 6.0, 5.0, 9.0)})
    return fe, nodes


def _modal(fe, nodes):
    M, K = fe.M.toarray(), fe.K.toarray()
    w2, V = scipy.linalg.eigh(K, M)
    f = np.sqrt(np.abs(w2)) / (2 * np.pi)
    f[:6] = 0.0
    # rigid hub: the rotor-head point moves with the hub node's six DOFs
    hub_rows = [fe.dofs.index(f"hub.{c}") for c in ("x", "y", "z", "rx", "ry", "rz")]
    top_dofs = [f"top.{c}" for c in ("x", "y", "z")]
    T = rigid_body_modes(top_dofs, {"top": tuple(TOP)}, ref=HUB)  # (3, 6)
    shapes = np.vstack([V, T @ V[hub_rows]])
    md = ModalData(f, shapes, tuple(fe.dofs) + tuple(top_dofs),
                   nodes={**nodes, "top": tuple(TOP)})
    return md, M, K, V, w2


@pytest.fixture(scope="module")
def beam():
    fe, nodes = _beam()
    md, M, K, V, w2 = _modal(fe, nodes)
    zeta = 0.02
    st = md.to_structure("beam", damping=zeta)
    hub_in = [f"hub.{c}:force" for c in ("x", "y", "z", "rx", "ry", "rz")]
    top_in = [f"top.{c}:force" for c in ("x", "y", "z")]
    outs = ["a.z:acc", "d.y:acc", "c.rx:acc", "hub.x:acc"]
    sys_ = st.to_system(inputs=hub_in + top_in, outputs=outs)
    # damping of the modal model in FE coordinates: C = M V diag(2 zeta w) V^T M
    w = np.sqrt(np.abs(w2))
    w[:6] = 0.0
    C = M @ V @ np.diag(2 * zeta * w) @ V.T @ M
    return dict(fe=fe, M=M, K=K, C=C, sys=sys_, hub_in=hub_in, top_in=top_in, outs=outs)


LOADS = HubLoadSet.from_mapping({
    5: {"Fx": (1200.0, 40.0), "Fy": (1000.0, -70.0), "Fz": 2000.0, "Mx": (1500.0, 110.0),
        "My": (2000.0, -30.0), "Mz": (300.0, 5.0)},
    10: {"Fx": (300.0, 20.0), "Fz": (500.0, 180.0), "My": (500.0, 160.0)}})


def test_six_component_load_is_superposition_of_unit_responses(beam):
    rotor_hz = 5.3
    freqs = LOADS.harmonics * rotor_hz
    fr = frequency_response(beam["sys"], freqs, inputs=beam["hub_in"])
    H = np.stack([np.stack([fr.get(o, i) for i in beam["hub_in"]]) for o in beam["outs"]])
    a = load_set_response(H, LOADS)
    # independent: the FE equations solved at once with all six components applied
    fe, M, K, C = beam["fe"], beam["M"], beam["K"], beam["C"]
    rows = [fe.dofs.index(f"hub.{c}") for c in ("x", "y", "z", "rx", "ry", "rz")]
    obs = [fe.dofs.index(o.split(":")[0]) for o in beam["outs"]]
    ref = np.zeros_like(a)
    for k, f in enumerate(freqs):
        w = 2 * np.pi * f
        load = np.zeros(fe.n_dof, complex)
        load[rows] = LOADS.loads[:, k]
        u = np.linalg.solve(K - w * w * M + 1j * w * C, load)
        ref[:, k] = -w * w * u[obs]
    # empirical, not derived: the normwise solve bounds of either side (2e-6 and 2e-7 of
    # |ref|, the stiff bending modes dominate |K|) are far above the measured 2.9e-11; a
    # componentwise (modal) bound would be needed
    np.testing.assert_allclose(a, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    # and the phases matter: amplitudes alone give a different answer
    wrong = load_set_response(np.abs(H) + 0j, HubLoadSet(LOADS.harmonics, np.abs(LOADS.loads)))
    assert np.abs(np.abs(wrong) - np.abs(a)).max() > 1e-3 * np.abs(a).max()


def test_force_at_offset_equals_force_plus_moment(beam):
    freqs = np.array([7.0, 27.5, 55.0])
    fr = frequency_response(beam["sys"], freqs)
    F = np.array([300.0 - 100j, -250.0 + 40j, 900.0 + 200j])
    at_top = sum(F[i] * np.stack([fr.get(o, beam["top_in"][i]) for o in beam["outs"]])
                 for i in range(3))
    six = force_at_offset(F, TOP - np.array(HUB))
    at_hub = sum(six[i] * np.stack([fr.get(o, beam["hub_in"][i]) for o in beam["outs"]])
                 for i in range(6))
    # empirical, not derived: sweep_bound (normwise, 1.5e-5) is far above the measured
    # 1.5e-14; the two sides share the modal poles, so a bound of the residue products alone
    # would be needed
    np.testing.assert_allclose(at_top, at_hub, rtol=0, atol=1e-12 * np.abs(at_hub).max())
    # the same through the load set
    s = HubLoadSet([1], F.reshape(3, 1).tolist() + [[0], [0], [0]], node="top")
    # the same force_at_offset of the same force and arm (elementwise, no BLAS): bit-equal
    np.testing.assert_array_equal(s.at_offset(TOP).loads[:, 0], six)


def test_force_at_offset_right_handed():
    # a lateral force (+y, to the left) above the hub rolls the aircraft right wing down:
    # moment about +x is r x F = (0, 0, h) x (0, F, 0) = (-h F, 0, 0)
    assert force_at_offset([0.0, 10.0, 0.0], [0.0, 0.0, 2.0]).tolist() == \
        [0.0, 10.0, 0.0, -20.0, 0.0, 0.0]
    assert force_at_offset(np.ones((3, 2)), [1.0, 0.0, 0.0]).shape == (6, 2)


def test_load_set_validation(tmp_path):
    with pytest.raises(NameLookupError, match="Fw"):
        HubLoadSet.from_mapping({5: {"Fw": 1.0}})
    with pytest.raises(ValidationError, match="distinct positive"):
        HubLoadSet([5, 5], np.zeros((6, 2)))
    with pytest.raises(ValidationError, match=r"\(6, 1\)"):
        HubLoadSet([5], np.zeros((3, 1)))
    # polar -> phasor -> polar: the amplitude 4 roundings (cos/sin, product, hypot); the
    # phase 4 eps rad from atan2 and the products, 4 eps relative from the degree conversions
    amp, phase = LOADS.amplitude_phase("Mx", 5)
    assert amp == pytest.approx(1500.0, rel=4 * EPS, abs=0)
    assert phase == pytest.approx(110.0, rel=4 * EPS, abs=4 * EPS * 180 / np.pi)
    np.testing.assert_array_equal(LOADS.component("Mx"), LOADS.loads[3])
    with pytest.raises(NameLookupError, match="'Mw'.*Mx"):
        LOADS.component("Mw")
    save_hub_loads(LOADS, tmp_path / "loads.csv")
    text = (tmp_path / "loads.csv").read_text()
    assert text.startswith(csv_mark("hub_loads") + "\n")
    assert "y left" in text and ",N*m," in text and ",N," in text
    # the real and imaginary columns are the phasors, exactly (repr precision)
    re_im = np.loadtxt(tmp_path / "loads.csv", delimiter=",", comments="#", skiprows=4,
                       usecols=(5, 6))
    np.testing.assert_array_equal(re_im[:, 0] + 1j * re_im[:, 1], LOADS.loads.T.ravel())
    back = load_hub_loads(save_hub_loads(LOADS, tmp_path / "loads.h5"))
    assert back.loads.tobytes() == LOADS.loads.tobytes()
    assert back.harmonics.tolist() == LOADS.harmonics.tolist()
    assert (back.node, back.description) == (LOADS.node, LOADS.description)
    assert len(HUB_LOAD_COMPONENTS) == 6


def test_yaml_hub_loads_parsed_with_units(tmp_path):
    import masst

    asm = masst.load_assembly(masst.assemblies_dir() / "reference_helicopter.yaml")
    hl = asm.analysis.gvi.hub_loads
    assert hl.inputs["My"] == "hub_my"
    amp, phase = hl.loads.amplitude_phase("My", 5)
    # the same round trip as test_load_set_validation's
    assert amp == pytest.approx(2000.0, rel=4 * EPS, abs=0)
    assert phase == pytest.approx(-30.0, rel=4 * EPS, abs=4 * EPS * 180 / np.pi)
    text = (masst.assemblies_dir() / "reference_helicopter.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("Fy: hub_fy,", "Fy: hub_fyy,"))
    from masst.io.yaml_source import SpecError

    with pytest.raises(SpecError, match="hub_fyy"):
        masst.load_assembly(bad)
