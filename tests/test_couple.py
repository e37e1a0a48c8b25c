"""Tests of masst.couple (primal mechanical assembly)."""

import numpy as np
import pytest
import scipy.linalg

from masst import Structure, couple
from masst.core.couple import coupling_basis
from masst.errors import (
    ConnectionSpecError,
    DuplicateNameError,
    NameLookupError,
    ValidationError,
)


def chain(name, masses, springs, grounded=False, dampers=None):
    """Spring-mass chain; with ``grounded`` the first spring goes to ground."""
    n = len(masses)
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    dampers = dampers if dampers is not None else [0.0] * len(springs)
    links = [(i, i + 1) for i in range(n - 1)]
    if grounded:
        K[0, 0] += springs[0]
        C[0, 0] += dampers[0]
        springs, dampers = springs[1:], dampers[1:]
    for (i, j), k, c in zip(links, springs, dampers, strict=True):
        for X, v in ((K, k), (C, c)):
            X[i, i] += v
            X[j, j] += v
            X[i, j] -= v
            X[j, i] -= v
    return Structure(np.diag(masses), C, K, dofs=[f"n{i + 1}.z" for i in range(n)], name=name)


def test_two_chains_equal_hand_assembly_exactly():
    a = chain("a", [3.0, 1.25], [4.0e4, 2.5e4], grounded=True, dampers=[10.0, 7.0])
    b = chain("b", [0.75, 2.0], [1.5e4], dampers=[3.0])
    s = couple([a, b], [("a.n2.z", "b.n1.z")], name="ab")
    # by hand: coordinates [a.n1, a.n2 = b.n1, b.n2]
    M = np.diag([3.0, 1.25 + 0.75, 2.0])
    K = np.array([[4.0e4 + 2.5e4, -2.5e4, 0], [-2.5e4, 2.5e4 + 1.5e4, -1.5e4],
                  [0, -1.5e4, 1.5e4]])
    C = np.array([[17.0, -7.0, 0], [-7.0, 10.0, -3.0], [0, -3.0, 3.0]])
    np.testing.assert_array_equal(s.M, M)
    np.testing.assert_array_equal(s.K, K)
    np.testing.assert_array_equal(s.C, C)
    assert s.coords == ("a.q0", "a.q1", "b.q1")
    # both labels of the shared DOF observe the same coordinate
    rows = s.Phi[s.dof_index(["a.n2.z", "b.n1.z"])]
    np.testing.assert_array_equal(rows[0], rows[1])
    assert s.dofs == ("a.n1.z", "a.n2.z", "b.n1.z", "b.n2.z")


def test_modal_body_with_lumped_component_matches_full_model():
    # free-free 4-mass chain as a modal body (all modes kept: exact), plus an
    # oscillator (massless boundary + 0.8 kg on a spring) attached at node 3
    masses, springs = [2.0, 1.0, 1.5, 1.2], [3.0e3, 2.0e3, 4.0e3]
    full_free = chain("free", masses, springs)
    w2, V = scipy.linalg.eigh(full_free.K, full_free.M)
    w2[0] = 0.0  # rigid-body mode
    modal = Structure(np.eye(4), np.zeros((4, 4)), np.diag(w2), dofs=full_free.dofs, Phi=V,
                      name="airframe")
    ka, ma = 900.0, 0.8
    osc = Structure(np.diag([0.0, ma]), np.zeros((2, 2)), ka * np.array([[1, -1], [-1, 1.0]]),
                    dofs=["base.z", "m.z"], allow_singular_mass=True, name="osc")
    s = couple([modal, osc], [("airframe.n3.z", "osc.base.z")])
    assert s.mass_is_definite()
    # full-DOF reference: 5 masses, oscillator spring between n3 and the new mass
    Mf = np.diag(masses + [ma])
    Kf = np.zeros((5, 5))
    Kf[:4, :4] = full_free.K
    Kf[np.ix_([2, 4], [2, 4])] += ka * np.array([[1, -1], [-1, 1.0]])
    ref = np.sort(scipy.linalg.eigvalsh(Kf, Mf))
    got = np.sort(scipy.linalg.eigvalsh(s.K, s.M))
    np.testing.assert_allclose(got[1:], ref[1:], rtol=1e-12)
    assert abs(got[0]) < 1e-9 * ref[-1] and abs(ref[0]) < 1e-9 * ref[-1]
    # the oscillator's boundary DOF follows the airframe: u_b = Phi_att q
    np.testing.assert_allclose(s.Phi[s.dof_index("osc.base.z")],
                               s.Phi[s.dof_index("airframe.n3.z")], rtol=0, atol=0)


def test_three_components_at_one_node_and_extra_inputs():
    a = Structure([[1.0]], [[0.0]], [[100.0]], dofs=["n.z"], Bf=[[2.0]], inputs=["u"],
                  input_units=["rad"], name="a")
    b = Structure([[2.0]], [[0.0]], [[0.0]], dofs=["n.z"], name="b")
    c = Structure([[3.0]], [[0.0]], [[50.0]], dofs=["n.z"], name="c")
    s = couple([a, b, c], [("a.n.z", "b.n.z"), ("b.n.z", "c.n.z")])
    np.testing.assert_array_equal(s.M, [[6.0]])
    np.testing.assert_array_equal(s.K, [[150.0]])
    np.testing.assert_array_equal(s.Bf, [[2.0]])
    assert s.inputs == ("a.u",) and s.input_units == ("rad",)


def test_coupled_structure_to_system():
    a = chain("a", [1.0, 1.0], [100.0, 100.0], grounded=True)
    b = chain("b", [1.0, 1.0], [100.0])
    s = couple([a, b], [("a.n2.z", "b.n1.z")]).to_system(inputs=["b.n2.z:force"],
                                                         outputs=["a.n1.z:disp"])
    # static deflection of ground-k-m-k-(m)-k-m under a tip force F: the first mass moves F/k
    np.testing.assert_allclose(s.dc_gain(), [[1 / 100.0]], rtol=1e-12)


def test_symmetric_flag_propagates():
    a = Structure(np.eye(2), [[0, 1.0], [-1.0, 0]], np.eye(2), dofs=["h.z", "h.x"],
                  symmetric=False, name="rotor")
    b = Structure([[5.0]], [[0.0]], [[10.0]], dofs=["h.z"], name="hub")
    s = couple([b, a], [("hub.h.z", "rotor.h.z")])
    assert not s.symmetric


@pytest.mark.parametrize("connections, exc, match", [
    ([("a.n1.z", "c.n1.z")], NameLookupError, "unknown component 'c'.*known components: 'a', 'b'"),
    ([("a.n1.z", "b.n9.z")], NameLookupError, "unknown DOF 'n9.z' in component 'b'"),
    ([("a.n1.z", "a.n1.z")], ConnectionSpecError, "connected to itself"),
    ([("a.n1.z", "b.n1.z"), ("b.n1.z", "a.n1.z")], ConnectionSpecError, "connected twice"),
    ([("a.n1.z", "b.n1.z"), ("a.n1.z", "b.n2.z"), ("b.n1.z", "b.n2.z")], ConnectionSpecError,
     "b.n1.z <-> b.n2.z is redundant"),
    ([("a.n1", "b.n1.z")], ValidationError, "DOF label 'n1' must be 'node.component'"),
    (["a.n1.z"], ConnectionSpecError, "must be a pair"),
    ([("an1z", "b.n1.z")], ConnectionSpecError, "must be 'component.node.dof'"),
])
def test_connection_errors(connections, exc, match):
    a = chain("a", [1.0, 1.0], [10.0])
    b = chain("b", [1.0, 1.0], [10.0])
    with pytest.raises(exc, match=match):
        couple([a, b], connections)


def test_component_errors():
    a = chain("a", [1.0], [])
    with pytest.raises(DuplicateNameError, match=r"duplicate component names \['a'\]"):
        couple([a, a], [])
    with pytest.raises(ValidationError, match="must be Structure"):
        couple([a, "b"], [])


def test_basis_is_boolean_for_lumped_parts():
    a = chain("a", [1.0, 2.0], [10.0], grounded=False)
    b = chain("b", [1.0, 2.0], [10.0])
    T, kept, _ = coupling_basis([a, b], [("a.n2.z", "b.n1.z")])
    assert set(np.unique(T)) <= {0.0, 1.0}
    assert kept == [0, 1, 3]
