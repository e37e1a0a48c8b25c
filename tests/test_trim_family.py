"""Tests of masst.trim.family (ModelFamily, TrimParameter) and masst.trim.continuity."""

import numpy as np
import pytest
from error_bounds import EPS, assert_within, eigenvalues_and_bounds, pencil_eigenvalues_and_bounds

from masst import Structure, System
from masst.errors import (
    DimensionError,
    DuplicateNameError,
    NameLookupError,
    NonFiniteError,
    ValidationError,
)
from masst.trim import ModelFamily, TrimParameter, eigenvalue_continuity
from masst.trim.continuity import match_eigenvalues, model_eigenvalues

V = TrimParameter("airspeed", "m/s")
MASS = TrimParameter("mass", "kg")


def osc211(w, zeta=0.05, name="osc"):
    """1-DOF oscillator, 2 states, 1 output, 1 input (poles -zeta w +- j w sqrt(1-zeta^2))."""
    return System([[0, 1], [-w * w, -2 * zeta * w]], [[0], [1]], [[1, 0]], [[0]],
                  inputs=["u"], outputs=["y"], states=["q", "qd"], input_units=["N"],
                  output_units=["m"], name=name)


def grid_family(n=5):
    axis = np.linspace(0.0, 40.0, n)
    return ModelFamily.from_grid([V], [axis], [osc211(10 + 0.1 * v) for v in axis], name="fam")


# -- parameters ------------------------------------------------------------------
@pytest.mark.parametrize("name, unit, match", [
    ("air speed", "m/s", "identifier"),
    ("1V", "m/s", "identifier"),
    ("", "m/s", "identifier"),
    ("V", 3, "unit must be a string"),
])
def test_trim_parameter_rejects_bad_names(name, unit, match):
    with pytest.raises(ValidationError, match=match):
        TrimParameter(name, unit)


def test_trim_parameter_pairs_and_duplicates():
    fam = ModelFamily([("V", "m/s")], [0.0, 1.0], [osc211(1.0), osc211(2.0)])
    assert fam.params == (TrimParameter("V", "m/s"),)
    with pytest.raises(DuplicateNameError, match="duplicate parameter names"):
        ModelFamily([V, V], [[0, 0]], [osc211(1.0)])
    with pytest.raises(ValidationError, match="TrimParameter or a"):
        ModelFamily([42], [0.0], [osc211(1.0)])
    with pytest.raises(ValidationError, match="at least one trim parameter"):
        ModelFamily([], np.zeros((1, 0)), [osc211(1.0)])


# -- construction ------------------------------------------------------------------
def test_from_grid_orders_points_c_style():
    g = lambda k: System.gain(k, inputs=["u"], outputs=["y"])
    models = [[g(10 * i + j) for j in range(3)] for i in range(2)]
    fam = ModelFamily.from_grid([V, MASS], [[0.0, 50.0], [3e3, 4e3, 5e3]], models, name="g")
    # C order: the last parameter varies fastest (numpy meshgrid(indexing="ij").reshape)
    assert fam.points.tolist() == [[0, 3e3], [0, 4e3], [0, 5e3], [50, 3e3], [50, 4e3], [50, 5e3]]
    assert fam.grid_shape == (2, 3) and fam.is_grid and fam.n_points == 6 and len(fam) == 6
    assert fam.model((1, 2)).D[0, 0] == 12.0 and fam.model(4).D[0, 0] == 11.0
    assert fam.model(-1).D[0, 0] == 12.0
    assert fam.param_names == ("airspeed", "mass") and fam.param_units == ("m/s", "kg")
    assert fam.describe_point(5) == "airspeed=50 m/s, mass=5000 kg"
    assert fam.index_of({"airspeed": 50.0, "mass": 4e3}) == 4
    assert [m.D[0, 0] for m in fam] == [0, 1, 2, 10, 11, 12]
    assert "grid (2, 3)" in repr(fam)
    # an object array of the grid's shape is accepted too
    arr = np.empty((2, 3), dtype=object)
    for i in range(2):
        for j in range(3):
            arr[i, j] = models[i][j]
    assert ModelFamily.from_grid([V, MASS], [[0.0, 50.0], [3e3, 4e3, 5e3]], arr).n_points == 6


def test_points_are_read_only():
    fam = grid_family()
    with pytest.raises(ValueError, match="read-only"):
        fam.points[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        fam.axes[0][0] = 1.0


@pytest.mark.parametrize("axes, models, err, match", [
    ([[0.0, 1.0]], [osc211(1.0)], DimensionError, "sequence of 2 along axis 0, found 1"),
    ([[0.0, 1.0], [0.0, 1.0]], [osc211(1.0), osc211(2.0)], DimensionError, r"models\[0\]"),
    ([[1.0, 0.0]], [osc211(1.0), osc211(2.0)], ValidationError, "strictly increasing"),
    ([[0.0]], [osc211(1.0)], DimensionError, "at least 2 values"),
    ([[0.0, np.nan]], [osc211(1.0), osc211(2.0)], NonFiniteError, "non-finite"),
    ([["a", "b"]], [osc211(1.0), osc211(2.0)], ValidationError, "not numeric"),
])
def test_from_grid_errors(axes, models, err, match):
    params = [V] if len(axes) == 1 else [V, MASS]
    with pytest.raises(err, match=match):
        ModelFamily.from_grid(params, axes, models)


def test_from_grid_axes_count_and_array_shape():
    with pytest.raises(DimensionError, match="2 axes for 1 parameters"):
        ModelFamily.from_grid([V], [[0, 1], [0, 1]], [osc211(1), osc211(2)])
    with pytest.raises(DimensionError, match=r"models array has shape \(3,\)"):
        ModelFamily.from_grid([V], [[0, 1]], np.array([osc211(1), osc211(2), osc211(3)]))


@pytest.mark.parametrize("points, models, err, match", [
    ([[0.0], [1.0]], [osc211(1.0)], DimensionError, r"should be \(1, 1\)"),
    ([np.inf], [osc211(1.0)], NonFiniteError, "non-finite"),
    ([0.0, 1.0, 0.0], [osc211(1), osc211(2), osc211(3)], ValidationError,
     r"points \[0, 2\] coincide"),
    ([0.0], [], ValidationError, "no models"),
    ([0.0, 1.0], [osc211(1.0), Structure([[1.0]], [[0.0]], [[1.0]], dofs=["a.z"])],
     ValidationError, "mix neither"),
    ([0.0], ["not a model"], ValidationError, "expected System or Structure"),
    ([["x"]], [osc211(1.0)], ValidationError, "not numeric"),
])
def test_constructor_errors(points, models, err, match):
    with pytest.raises(err, match=match):
        ModelFamily([V], points, models, name="fam")


def test_constructor_rejects_bad_name_and_wrong_grid_points():
    with pytest.raises(ValidationError, match="without dots"):
        ModelFamily([V], [0.0], [osc211(1.0)], name="a.b")
    with pytest.raises(ValidationError, match="C-ordered points"):
        ModelFamily([V], [1.0, 0.0], [osc211(1.0), osc211(2.0)], axes=[[0.0, 1.0]])
    with pytest.raises(DimensionError, match="2 grid axes for 1 parameters"):
        ModelFamily([V], [0.0, 1.0], [osc211(1.0), osc211(2.0)], axes=[[0, 1], [0, 1]])


# -- look-ups and queries --------------------------------------------------------
def test_bad_parameter_names_suggest_the_closest():
    fam = ModelFamily.from_grid([V, MASS], [[0, 1], [0, 1]],
                                [[osc211(1), osc211(2)], [osc211(3), osc211(4)]], name="fam")
    with pytest.raises(NameLookupError, match="unknown trim parameter 'airsped' in family 'fam'; "
                                              "did you mean 'airspeed'") as info:
        fam.query({"airsped": 1.0, "mass": 0.0})
    assert info.value.suggestions == ("airspeed",)
    with pytest.raises(NameLookupError, match="unknown trim parameter 'weight'"):
        fam.param_index("weight")
    with pytest.raises(ValidationError, match=r"no value for parameter\(s\) \['mass'\]"):
        fam.query({"airspeed": 1.0})


def test_query_forms():
    fam2 = ModelFamily.from_grid([V, MASS], [[0, 1], [0, 1]],
                                 [[osc211(1), osc211(2)], [osc211(3), osc211(4)]])
    q, single = fam2.query({"airspeed": 0.5, "mass": 0.25})
    assert q.tolist() == [[0.5, 0.25]] and single
    q, single = fam2.query({"airspeed": [0.1, 0.2], "mass": 0.3})       # broadcast
    assert q.tolist() == [[0.1, 0.3], [0.2, 0.3]] and not single
    q, single = fam2.query([0.5, 0.25])
    assert q.shape == (1, 2) and single
    fam1 = grid_family()
    assert fam1.query(3.0)[0].tolist() == [[3.0]] and fam1.query(3.0)[1]
    assert fam1.query([1.0, 2.0])[0].shape == (2, 1)
    with pytest.raises(DimensionError, match=r"should be \(n, 2\)"):
        fam2.query([1.0, 2.0, 3.0])
    with pytest.raises(DimensionError, match="do not broadcast"):
        fam2.query({"airspeed": [0.1, 0.2], "mass": [0.1, 0.2, 0.3]})
    with pytest.raises(NonFiniteError, match="non-finite"):
        fam1.query(np.nan)
    with pytest.raises(ValidationError, match="not numeric"):
        fam1.query("fast")


def test_model_and_index_errors():
    fam = grid_family()
    with pytest.raises(DimensionError, match=r"point index 5 out of range \(there are 5"):
        fam.model(5)
    with pytest.raises(DimensionError, match="grid index"):
        fam.model((1, 2))
    with pytest.raises(DimensionError, match="out of range for grid shape"):
        fam.model((7,))
    with pytest.raises(ValidationError, match="no point at airspeed=3 m/s"):
        fam.index_of(3.0)
    with pytest.raises(DimensionError, match="index_of takes one point"):
        fam.index_of([0.0, 10.0])


# -- consistency ------------------------------------------------------------------
def test_consistent_family_has_no_problems_and_stacks():
    fam = grid_family()
    assert fam.problems() == ()
    A = fam.stack("A")
    assert A.shape == (5, 2, 2) and not A.flags.writeable
    # reference: the stored models' matrices
    assert np.array_equal(A[3], fam.model(3).A)
    with pytest.raises(NameLookupError, match="unknown matrix 'M'"):
        fam.stack("M")


def test_inconsistent_family_lists_every_problem():
    other_units = osc211(11.0).replace(output_units=["mm"])
    renamed = osc211(12.0).rename(outputs={"y": "z"})
    bigger = System(np.eye(3) * -1, np.ones((3, 1)), np.ones((1, 3)), [[0]], inputs=["u"],
                    outputs=["y"], input_units=["N"], output_units=["m"])
    fam = ModelFamily([V], [0.0, 1.0, 2.0, 3.0], [osc211(10.0), other_units, renamed, bigger],
                      name="bad")
    found = fam.problems()
    assert any("point 1 (airspeed=1 m/s): output_units differ from point 0: 'mm' vs 'm'" in p
               for p in found)
    assert any("point 2 (airspeed=2 m/s): outputs differ from point 0: 'z' vs 'y'" in p
               for p in found)
    assert any("point 3 (airspeed=3 m/s): 3 states, point 0 has 2" in p for p in found)
    with pytest.raises(ValidationError, match=r"family 'bad' is inconsistent \(3 problems\)"):
        fam.require_consistent()
    with pytest.raises(ValidationError, match="inconsistent"):
        fam.stack("A")


def test_structure_consistency_checks_dofs_nodes_and_flags():
    s0 = Structure([[1.0]], [[0.0]], [[4.0]], dofs=["a.z"], nodes={"a": (0, 0, 0)}, name="s")
    moved = s0.replace(nodes={"a": (0, 0, 1)})
    asym = s0.replace(symmetric=False)
    fam = ModelFamily([V], [0.0, 1.0, 2.0], [s0, moved, asym])
    text = "\n".join(fam.problems())
    assert "point 1 (airspeed=1 m/s): nodes is" in text
    assert "point 2 (airspeed=2 m/s): symmetric is False, point 0 has True" in text


def test_with_models_keeps_points_and_grid():
    fam = grid_family()
    other = fam.with_models([osc211(20.0 + i) for i in range(5)], name="other")
    assert other.name == "other" and other.is_grid and np.array_equal(other.points, fam.points)
    assert other.model(2).A[1, 0] == -(22.0 ** 2)


# -- neighbours ------------------------------------------------------------------------
def test_grid_neighbours():
    g = lambda k: System.gain(k, inputs=["u"], outputs=["y"])
    fam = ModelFamily.from_grid([V, MASS], [[0, 1, 2], [0, 1]], [[g(0), g(1)], [g(2), g(3)],
                                                                 [g(4), g(5)]])
    edges, axis = fam.neighbours()
    # 3 x 2 grid: (3-1)*2 edges along airspeed, 3*(2-1) along mass
    assert sorted(map(tuple, edges[axis == 0].tolist())) == [(0, 2), (1, 3), (2, 4), (3, 5)]
    assert sorted(map(tuple, edges[axis == 1].tolist())) == [(0, 1), (2, 3), (4, 5)]


def test_scattered_neighbours():
    g = lambda k: System.gain(k, inputs=["u"], outputs=["y"])
    fam1 = ModelFamily([V], [2.0, 0.0, 1.0], [g(0), g(1), g(2)])
    edges, axis = fam1.neighbours()
    assert edges.tolist() == [[1, 2], [2, 0]] and axis.tolist() == [0, 0]
    # square with its centre: Delaunay gives the 4 sides and the 4 spokes
    pts = [[0, 0], [1, 0], [0, 1], [1, 1], [0.5, 0.5]]
    fam2 = ModelFamily([V, MASS], pts, [g(i) for i in range(5)])
    edges, axis = fam2.neighbours()
    assert sorted(map(tuple, edges.tolist())) == [(0, 1), (0, 2), (0, 4), (1, 3), (1, 4), (2, 3),
                                                   (2, 4), (3, 4)]
    assert set(axis.tolist()) == {-1}
    line = ModelFamily([V, MASS], [[0, 0], [1, 1], [2, 2]], [g(0), g(1), g(2)], name="line")
    with pytest.raises(ValidationError, match="family 'line': the scattered points cannot be "
                                              "triangulated"):
        line.neighbours()


# -- eigenvalue continuity ------------------------------------------------------------
def test_model_eigenvalues_of_structure_match_first_order_poles():
    s = Structure([[2.0, 0.1], [0.1, 1.0]], [[0.3, 0.0], [0.0, 0.2]], [[50.0, -10], [-10, 20]],
                  dofs=["a.z", "b.z"])
    # reference: eigenvalues of the first-order A of Structure.to_system
    got, ref = model_eigenvalues(s), s.to_system().poles()
    dist = np.abs(got[:, None] - ref[None, :])
    # each within its own bound: QZ on the pencil, Wilkinson on A = [[0, I], [-M^-1 K, ...]]
    I, Z = np.eye(2), np.zeros((2, 2))
    _, b_qz = pencil_eigenvalues_and_bounds(np.block([[Z, I], [-s.K, -s.C]]),
                                            np.block([[I, Z], [Z, s.M]]))
    _, b_a = eigenvalues_and_bounds(s.to_system().A)
    tol = b_qz.max() + b_a.max()
    assert len(got) == 4 and dist.min(axis=0).max() <= tol and dist.min(axis=1).max() <= tol


def test_match_eigenvalues_follows_a_crossing():
    a = np.array([-1 + 5j, -1 - 5j, -0.5 + 6j, -0.5 - 6j])
    b = np.array([-0.5 + 5.4j, -0.5 - 5.4j, -1 + 5.6j, -1 - 5.6j])   # imaginary parts crossed
    ia, ib = match_eigenvalues(a, b)
    # reference: by hand, the closest pairing is 0-2, 1-3, 2-0, 3-1 (|d| = 0.6 each)
    assert dict(zip(ia.tolist(), ib.tolist(), strict=True)) == {0: 2, 1: 3, 2: 0, 3: 1}


def test_smooth_family_is_continuous():
    fam = grid_family(9)
    rep = fam.continuity()
    assert rep.ok and rep.messages == () and "0 flagged" in str(rep)
    # reference: d|lambda|/dV = 0.1 rad/s per m/s for w = 10 + 0.1 V, uniform grid: every ratio 1;
    # a jump is a difference of two eigenvalues, each within its Wilkinson bound d
    d = max(eigenvalues_and_bounds(fam.model(i).A)[1].max() for i in range(9))
    jump = 0.1 * 5.0
    assert_within(rep.max_jump, jump, 2 * d + 4 * EPS * jump, "max jump")
    assert_within(rep.jump_ratio, 1.0, 2 * (2 * d + 4 * EPS * jump) / jump, "jump ratio")
    assert np.all(np.isnan(rep.coord_mac_min))


def test_planted_discontinuity_is_flagged_on_both_edges():
    w = [10.0, 10.5, 11.0, 11.5, 30.0, 12.5, 13.0, 13.5]
    fam = ModelFamily.from_grid([V], [np.arange(8.0) * 5], [osc211(x) for x in w], name="jump")
    rep = eigenvalue_continuity(fam)
    assert rep.edges[rep.flagged].tolist() == [[3, 4], [4, 5]]
    # reference: |d lambda| = |w_4 - w_3| = 18.5 rad/s (same damping ratio), median 0.5 rad/s;
    # tolerances from the eigenvalues' Wilkinson bounds (two per jump)
    d = 2 * max(eigenvalues_and_bounds(fam.model(i).A)[1].max() for i in range(8)) + 64 * EPS
    assert_within(rep.max_jump[3], 18.5, d, "planted jump")
    assert_within(rep.jump_ratio[3], 18.5 / 0.5, (d + 37 * d) / 0.5, "planted jump ratio")
    assert "point 3 (airspeed=15 m/s) -> point 4 (airspeed=20 m/s)" in rep.messages[0]
    assert "along 'airspeed'" in rep.messages[0]


def test_constant_family_never_flags():
    fam = ModelFamily.from_grid([V], [[0.0, 1.0, 2.0]], [osc211(3.0)] * 3)
    rep = fam.continuity()
    assert rep.ok and np.all(rep.max_jump == 0)


def test_swapped_coordinates_show_in_coordinate_mac():
    phi = np.array([[1.0, 1.0], [1.0, -1.0]]) / np.sqrt(2)

    def modal(w1, w2, swap):
        o = [1, 0] if swap else [0, 1]
        K = np.diag([w1 * w1, w2 * w2])[np.ix_(o, o)]
        return Structure(np.eye(2), np.zeros((2, 2)), K, dofs=["a.z", "b.z"], Phi=phi[:, o])

    fam = ModelFamily.from_grid([V], [[0.0, 1.0, 2.0, 3.0]],
                                [modal(5, 9, False), modal(5.1, 9, False), modal(5.2, 9, True),
                                 modal(5.3, 9, True)])
    rep = fam.continuity()
    # reference: MAC of orthogonal shapes is 0 on the swapped edge, 1 elsewhere
    # (MAC |a.b|^2 / (|a|^2 |b|^2) of 2-vectors: rounding ~ 8 eps)
    assert rep.coord_mac_min.tolist() == pytest.approx([1.0, 0.0, 1.0], abs=16 * EPS)
    assert rep.edges[rep.flagged].tolist() == [[1, 2]]
    assert "track_modes" in rep.messages[0]
