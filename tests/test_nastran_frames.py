"""NASTRAN import of production-model features, checked against independent transforms.

The files are written by pyNastran's own OP2/BDF/F06 writers: grids placed (CP) and
output (CD) in rectangular, cylindrical and spherical systems (one defined in
another), scalar points, OGEOM=NO with the bulk data beside it, model units mm-t-s
and in-lbf-s, a declared model frame. The references are computed here, without
pyNastran or the reader's code: coordinate frames from the three CORD2x points,
positions from the textbook cylindrical/spherical formulas, and the output
directions as the normalized columns of the position map's Jacobian (central
differences) -- not from rotation-matrix formulas.

Card values are multiples of 1/8 and whole degrees, exact in float32 (OP2) and in
8-character bulk data fields, so both geometry routes carry the same numbers.
"""

import warnings

import error_bounds as eb
import fuzz_harness as fh
import numpy as np
import pytest

import masst.io.nastran as nastran
from masst.errors import ComplexModesError, FileFormatError, IncompleteDataWarning
from masst.io.nastran import read_f06_modes, read_op2_modes
from masst.io.source_units import source_units

EPS32 = float(np.finfo(np.float32).eps)

# (card, cid, rid, origin, z-axis point, xz-plane point), points in the RID system
COORDS = [("CORD2R", 5, 0, (1.0, 2.0, 3.0), (1.5, 2.0, 4.0), (2.0, 3.0, 3.0)),
          ("CORD2C", 6, 5, (0.5, 0.0, 0.0), (0.5, 0.25, 1.0), (1.5, 0.0, 0.0)),
          ("CORD2S", 7, 0, (-1.0, 0.5, 2.0), (-1.0, 1.5, 2.5), (0.0, 0.5, 2.0))]
# (grid, CP, coordinates in CP, CD)
GRIDS = [(1, 0, (0.25, -0.5, 1.0), 6), (2, 6, (0.75, 30.0, 0.125), 7),
         (3, 7, (1.25, 60.0, -45.0), 6), (4, 5, (0.5, 0.25, -0.75), 5),
         (5, 0, (2.0, 1.0, 0.5), 0), (6, 7, (0.5, 120.0, 200.0), 7)]
SPOINTS = [900, 901]


# -- independent geometry ---------------------------------------------------------
def _frame(card_origin, zpt, xzpt):
    o, z, c = (np.asarray(v, float) for v in (card_origin, zpt, xzpt))
    k = (z - o) / np.linalg.norm(z - o)
    j = np.cross(k, c - o)
    j /= np.linalg.norm(j)
    return o, np.array([np.cross(j, k), j, k])  # origin, rows i j k


def frames():
    """cid -> (kind, origin in basic, rows i j k in basic), RID chains resolved here."""
    out = {0: ("R", np.zeros(3), np.eye(3))}
    for card, cid, rid, o, z, c in COORDS:
        _, ro, rrows = out[rid]            # every RID here is rectangular
        to_basic = [ro + rrows.T @ np.asarray(p, float) for p in (o, z, c)]
        out[cid] = (card[-1], *_frame(*to_basic))
    return out


def local_to_rect(kind, q):
    q = np.asarray(q, float)
    if kind == "C":
        r, t = q[0], np.radians(q[1])
        return np.array([r * np.cos(t), r * np.sin(t), q[2]])
    if kind == "S":
        r, t, p = q[0], np.radians(q[1]), np.radians(q[2])
        return r * np.array([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)])
    return q


def to_basic(cid, q, fr):
    kind, o, rows = fr[cid]
    return o + rows.T @ local_to_rect(kind, q)


def rect_to_local(kind, x):
    if kind == "C":
        return np.array([np.hypot(x[0], x[1]), np.degrees(np.arctan2(x[1], x[0])), x[2]])
    if kind == "S":
        r = np.linalg.norm(x)
        return np.array([r, np.degrees(np.arccos(x[2] / r)), np.degrees(np.arctan2(x[1], x[0]))])
    return x


def cd_matrix(cid, p_basic, fr, h=1e-5):
    """v_basic = T v_cd: unit columns d(position)/d(coordinate) at the point (central differences)."""
    kind, o, rows = fr[cid]
    q = rect_to_local(kind, rows @ (p_basic - o))
    steps = [h, np.degrees(h), np.degrees(h)] if kind != "R" else [h, h, h]
    if kind == "C":
        steps[2] = h
    cols = []
    for a in range(3):
        dq = np.zeros(3)
        dq[a] = steps[a]
        d = to_basic(cid, q + dq, fr) - to_basic(cid, q - dq, fr)
        cols.append(d / np.linalg.norm(d))
    return np.column_stack(cols)


@pytest.fixture(scope="module")
def model():
    """Random basic-system shapes (3 modes) and what NASTRAN would print in CD components."""
    fr = frames()
    rng = np.random.default_rng(2024)
    pos = np.array([to_basic(cp, q, fr) for _, cp, q, _ in GRIDS])
    n_g, n_s, nm = len(GRIDS), len(SPOINTS), 3
    basic = rng.standard_normal((nm, n_g + n_s, 6))
    basic[:, n_g:, 1:] = 0.0                          # scalar points: one value
    cd_data = basic.copy()
    for k, (_, _, _, cd) in enumerate(GRIDS):
        T = cd_matrix(cd, pos[k], fr)
        cd_data[:, k, :3] = basic[:, k, :3] @ T        # v_cd = T^T v_basic
        cd_data[:, k, 3:] = basic[:, k, 3:] @ T
    return {"pos": pos, "basic": basic, "cd_data": cd_data.astype("float32"),
            "ids": [g[0] for g in GRIDS] + SPOINTS, "kinds": [1] * n_g + [2] * n_s,
            "freq": np.array([0.0, 3.5, 12.25]), "mu": np.array([1.0, 2.0, 0.5])}


def write(path, m, *, geometry=True, table="OUGV1", data=None, mu="lama"):
    return fh.write_modes_op2(path, point_ids=m["ids"], point_kinds=m["kinds"],
                              data=m["cd_data"] if data is None else data,
                              freq_hz=m["freq"], generalized_mass=m["mu"] if mu else None,
                              mode_ids=[1, 2, 3], grids=GRIDS if geometry else (),
                              coords=COORDS if geometry else (),
                              spoints=SPOINTS if geometry else (), table_name=table)


def expected_shapes(m):
    n_g = len(GRIDS)
    rows = [m["basic"][:, k, :] for k in range(n_g)] + [m["basic"][:, k, :1]
                                                        for k in range(n_g, n_g + len(SPOINTS))]
    return np.concatenate(rows, axis=1).T


def mixed_magnitudes(m):
    """``|T| |v_cd|`` per shape entry (the layout of :func:`expected_shapes`): what a
    relative error of each stored CD component becomes after the rotation to basic."""
    mags = np.abs(m["cd_data"]).astype(float)
    for k, (_, _, _, cd) in enumerate(GRIDS):
        T = np.abs(cd_matrix(cd, m["pos"][k], frames()))
        mags[:, k, :3] = mags[:, k, :3] @ T.T
        mags[:, k, 3:] = mags[:, k, 3:] @ T.T
    return expected_shapes({"basic": mags})


def position_scale(cp, q):
    """Magnitude a position's rounding scales with: the frame origins along the CP chain plus
    the local radius times (1 + the angles in radians: the trig arguments' rounding)."""
    fr = frames()
    origins = {c[1]: (c[2], np.linalg.norm(fr[c[1]][1])) for c in COORDS}
    scale, cid = 0.0, cp
    while cid:
        rid, o = origins[cid]
        scale, cid = scale + o, rid
    q = np.asarray(q, float)
    kind = fr[cp][0]
    angles = np.radians(np.abs(q[1:])) if kind == "S" else np.radians(abs(q[1])) if kind == "C" else 0.0
    return scale + np.linalg.norm(local_to_rect(kind, q)) * (1 + np.sum(angles))


def test_shapes_and_positions_from_local_systems_to_basic(tmp_path, model):
    write(tmp_path / "m.op2", model)
    md = read_op2_modes(tmp_path / "m.op2")
    ref = expected_shapes(model)
    # float32 storage of the CD components (relative 2^-24 each), mixed by the rotation: per
    # entry u32 |T| |v_cd|, plus the double rounding of both T (frames, trig: gamma(64)) and
    # the central-difference directions of cd_matrix (h^2 ~ 1e-10, rounding eps/h ~ 1e-11)
    u32 = EPS32 / 2
    eb.assert_within(md.shapes, ref, (u32 + eb.gamma(64) + 1e-9) * mixed_magnitudes(model),
                     "basic shapes")
    # positions: the reader's frames and trig against this file's formulas, each a few dozen
    # roundings of the chain's origins and the local radius (card values exact in float32)
    for (g, cp, q, _), p in zip(GRIDS, model["pos"], strict=True):
        eb.assert_within(md.nodes[f"g{g}"], p, 2 * eb.gamma(64) * position_scale(cp, q),
                         f"position g{g}")
    assert md.dofs[-2:] == ("s900.x", "s901.x") and "s900" not in md.nodes
    assert md.metadata["output_systems"] == "5 grids rotated from CD=[5, 6, 7] to basic"
    assert md.metadata["scalar_point_ids"] == SPOINTS


def test_ogeom_no_takes_the_bulk_data_file(tmp_path, model):
    write(tmp_path / "geom.op2", model)
    write(tmp_path / "nogeom.op2", model, geometry=False)
    fh.write_bdf(tmp_path / "model.bdf", GRIDS, COORDS, SPOINTS)
    with pytest.raises(FileFormatError, match=r"grids \[1, 2, 3, 4, 5, 6\] is unknown.*"
                                              r"OGEOM,NO.*bdf=.*grids="):
        read_op2_modes(tmp_path / "nogeom.op2")
    a = read_op2_modes(tmp_path / "geom.op2")
    b = read_op2_modes(tmp_path / "nogeom.op2", bdf=tmp_path / "model.bdf")
    np.testing.assert_array_equal(b.shapes, a.shapes)
    assert dict(b.nodes) == dict(a.nodes) and b.metadata["geometry"].startswith("bulk data")
    # declared basic output and positions by hand: the CD=0 grid alone
    c = read_op2_modes(tmp_path / "nogeom.op2", grids=[5], nodes={5: (2.0, 1.0, 0.5)},
                       output_in_basic=True)
    np.testing.assert_array_equal(c.shapes, a.at_dofs(c.dofs).shapes)
    assert c.nodes["g5"] == (2.0, 1.0, 0.5)
    with pytest.warns(IncompleteDataWarning, match=r"no position for grids \[5\].*bdf="):
        read_op2_modes(tmp_path / "nogeom.op2", grids=[5], output_in_basic=True)


def test_basic_system_table_needs_no_output_systems(tmp_path, model):
    # BOPHIG holds basic-system components: no CD rotation, geometry only for positions
    n_g = len(GRIDS)
    write(tmp_path / "b.op2", model, geometry=False, table="BOPHIG",
          data=model["basic"].astype("float32"))
    with pytest.warns(IncompleteDataWarning, match=r"grids \[1, 2, 3, 4, 5, 6\]"):
        md = read_op2_modes(tmp_path / "b.op2")
    np.testing.assert_array_equal(md.shapes[:6 * n_g], expected_shapes(model)[:6 * n_g]
                                  .astype("float32"))
    assert md.metadata["output_systems"].startswith("basic")


def test_undefined_output_system_lists_the_grids(tmp_path, model):
    grids = [(g, cp, q, 99 if g in (2, 4) else cd) for g, cp, q, cd in GRIDS]
    fh.write_modes_op2(tmp_path / "u.op2", point_ids=model["ids"], point_kinds=model["kinds"],
                       data=model["cd_data"], freq_hz=model["freq"], generalized_mass=None,
                       mode_ids=[1, 2, 3], grids=grids, coords=COORDS, spoints=SPOINTS)
    # pyNastran's geometry step refuses the OP2; the bulk data route names the grids
    with pytest.raises(FileFormatError, match=r"grids \[1, 2, 3, 4, 5, 6\] is unknown.*cid=99"):
        read_op2_modes(tmp_path / "u.op2")
    fh.write_bdf(tmp_path / "u.bdf", grids, COORDS, SPOINTS)
    with pytest.raises(FileFormatError, match=r"CD=\[99\] of grids \[2, 4\].*grids="):
        read_op2_modes(tmp_path / "u.op2", bdf=tmp_path / "u.bdf")
    md = read_op2_modes(tmp_path / "u.op2", bdf=tmp_path / "u.bdf", grids=[1, 3, 900])
    assert md.shapes.shape == (13, 3) and md.metadata["generalized_mass"].startswith("assumed")


def test_scalar_points_and_subcase_keys(tmp_path, model, monkeypatch):
    write(tmp_path / "s.op2", model)
    whole = read_op2_modes(tmp_path / "s.op2")
    plain = read_op2_modes(tmp_path / "s.op2", grids=[900, 5])
    assert plain.dofs[0] == "s900.x" and len(plain.dofs) == 7
    np.testing.assert_array_equal(plain.shapes[0], model["cd_data"][:, 6, 0])
    # pyNastran keys the results of some files by a tuple (subcase, analysis code, sort,
    # count, ogs, superelement adaptivity index, pval step), as in a real MSC file
    key = (1, 2, 1, 0, 0, "", "")
    real_read = nastran.read_op2_quietly

    def tuple_keyed(path, geometry=True):
        op2, note = real_read(path, geometry=geometry)
        op2.eigenvectors = {key: op2.eigenvectors[1]}
        return op2, note

    monkeypatch.setattr(nastran, "read_op2_quietly", tuple_keyed)
    for sub in (None, 1, key):
        md = read_op2_modes(tmp_path / "s.op2", subcase=sub)
        np.testing.assert_array_equal(md.shapes, whole.shapes)
        assert md.metadata["subcase"] == 1 and md.metadata["result_key"] == list(key)
    with pytest.raises(FileFormatError, match=r"no eigenvectors for subcase 2; found "
                                              r"\[\(1, 2, 1, 0, 0, '', ''\)\]"):
        read_op2_modes(tmp_path / "s.op2", subcase=2)


# -- units and model frame -----------------------------------------------------------
# one source unit in SI, independently of pint: inch, pound-force (exact definitions)
IN, LBF = 0.0254, 0.45359237 * 9.80665
UNIT_SETS = {"mm-t-s": (1e-3, 1e3), "in-lbf-s": (IN, LBF / IN)}   # length, mass


def point_mass_rigid_modes():
    """6 mass-normalized rigid modes (SI) of 4 point masses, and their rigid-body mass."""
    p = np.array([[0.5, 0.25, -0.5], [-1.0, 0.75, 0.25], [0.25, -1.25, 1.0], [1.5, 0.5, 0.75]])
    m = np.array([2.0, 3.0, 5.0, 7.0])
    R = np.zeros((24, 6))                             # rigid motion (t, theta) at the nodes
    for k, pk in enumerate(p):
        R[6 * k:6 * k + 3, :3] = np.eye(3)
        R[6 * k:6 * k + 3, 3:] = -np.array([[0, -pk[2], pk[1]], [pk[2], 0, -pk[0]],
                                            [-pk[1], pk[0], 0]])   # theta x p = -[p]x theta
        R[6 * k + 3:6 * k + 6, 3:] = np.eye(3)
    M = np.diag(np.concatenate([[mk] * 3 + [0.0] * 3 for mk in m]))
    M_rb = R.T @ M @ R
    A = np.linalg.inv(np.linalg.cholesky(M_rb)).T     # (R A)^T M (R A) = I
    return p, R @ A, M_rb


@pytest.mark.parametrize("units", ["mm-t-s", "in-lbf-s"])
def test_declared_units_convert_to_si(tmp_path, units):
    length, mass = UNIT_SETS[units]
    p, phi, M_rb = point_mass_rigid_modes()
    rot = np.tile([False] * 3 + [True] * 3, 4)
    phi_src = np.where(rot[:, None], phi, phi / length)    # translations in source lengths
    mu_src = np.ones(6) / (mass * length ** 2)             # phi^T M phi = 1 kg m^2 in SI
    grids = [(10 + k, 0, pk / length, 0) for k, pk in enumerate(p)]
    fh.write_modes_op2(tmp_path / "u.op2", point_ids=[10, 11, 12, 13], point_kinds=[1] * 4,
                       data=phi_src.T.reshape(6, 4, 6), freq_hz=np.zeros(6),
                       generalized_mass=mu_src, mode_ids=range(1, 7), grids=grids)
    md = read_op2_modes(tmp_path / "u.op2", units=units)
    # float32 values (relative u32 = 2^-24) of source-unit numbers made here in a few
    # roundings, times the reader's SI factors (pint's definition chains: gamma(16))
    u32, conv = EPS32 / 2, eb.gamma(16)
    rel = u32 + 2 * conv
    eb.assert_within(md.shapes, phi, rel * np.abs(phi), "shapes in SI")
    eb.assert_within(md.generalized_mass, 1.0, rel, "generalized mass in SI")
    for k, pk in enumerate(p):
        eb.assert_within(md.nodes[f"g{10 + k}"], pk, rel * np.abs(pk), f"node g{10 + k}")
    # rigid-body mass A^-T diag(mu) A^-1 with A = R^+ Phi fitted from the stored shapes and
    # positions: dA = R^+ (dPhi - dR A), |A^-1 dA| <= e, so |dM| <= 2 e |M| + |A^-1|^2 |dmu|
    # (first order; (1 + e)^2 ~ 1 + 2.01 e covers the rest)
    R = phi @ np.linalg.cholesky(M_rb).T              # R A = phi, A^-1 = chol(M_rb)^T
    A_inv = np.linalg.cholesky(M_rb).T
    e = (np.linalg.norm(A_inv, 2) * np.linalg.norm(np.linalg.pinv(R), 2) * rel
         * (np.linalg.norm(phi) + np.linalg.norm(R) * np.linalg.norm(np.linalg.inv(A_inv), 2)))
    d_m = 2.01 * e * np.linalg.norm(M_rb, 2) + np.linalg.norm(A_inv, 2) ** 2 * rel
    eb.assert_within(md.rigid_body_mass(), M_rb, d_m + eb.gamma(64) * np.abs(M_rb).max(),
                     "rigid-body mass")
    meta = md.metadata["source_units"]
    assert meta["name"] == units
    # pint's definition chains against the exact SI definitions written here
    eb.assert_within(meta["length_m"], length, conv * length, "length factor")
    eb.assert_within(meta["mass_kg"], mass, conv * mass, "mass factor")
    # an undeclared inch model is 1/0.0254 m too large: the mass is not the point masses'
    raw = read_op2_modes(tmp_path / "u.op2")
    assert raw.metadata["source_units"]["name"] == "m-kg-s"
    assert abs(np.trace(raw.rigid_body_mass()[:3, :3]) / 3 - M_rb[0, 0]) > 0.5 * M_rb[0, 0]


def test_declared_model_frame_rotates_positions_and_shapes(tmp_path, model):
    write(tmp_path / "m.op2", model)
    base = read_op2_modes(tmp_path / "m.op2")
    md = read_op2_modes(tmp_path / "m.op2", model_frame="-x -y z")   # x aft, y right, z up
    flip = np.array([-1.0, -1.0, 1.0])
    for name, xyz in base.nodes.items():
        np.testing.assert_array_equal(md.nodes[name], np.asarray(xyz) * flip)
    n6 = 6 * len(GRIDS)
    np.testing.assert_array_equal(md.shapes[:n6], base.shapes[:n6] * np.tile(np.r_[flip, flip],
                                                                             len(GRIDS))[:, None])
    np.testing.assert_array_equal(md.shapes[n6:], base.shapes[n6:])   # scalar points
    assert md.metadata["frame"]["declared"] == "-x -y z"
    with pytest.raises(ValueError, match="reflection"):
        read_op2_modes(tmp_path / "m.op2", model_frame="x -y z")


def test_source_unit_declarations():
    u = source_units({"length": "in", "force": "lbf", "time": "s"})
    # pint's chains (pound = 7000 grain, grain = 64.79891 mg, g_0, inch = yard / 36 ...)
    # against two products here: a rounding count
    eb.assert_within(u.mass_kg, LBF / IN, eb.gamma(16) * LBF / IN, "lbf s^2/in")
    with pytest.raises(ValueError, match="not consistent"):
        source_units({"length": "mm", "mass": "kg", "time": "s", "force": "N"})
    with pytest.raises(ValueError, match="named sets are"):
        source_units("mm-kg-fortnight")
    K = np.ones((2, 2))
    want = np.array([[LBF / IN, LBF], [LBF, LBF * IN]])
    eb.assert_within(source_units("in-lbf-s").to_si_matrix(K, ["a.x", "a.rx"], "stiffness"),
                     want, eb.gamma(20) * want, "stiffness factors")


# -- F06 ---------------------------------------------------------------------------
def test_f06_stops_at_the_spc_forces_and_matches_the_op2(tmp_path, model):
    vec, op2 = write(tmp_path / "m.op2", model)
    path = tmp_path / "m.f06"
    with open(path, "w") as f:    # pyNastran's F06 writers, then an SPC-force table
        op2.eigenvalues["MODES"].write_f06(f, header=[], page_stamp="PAGE %s\n", page_num=1)
        vec.write_f06(f, header=[], page_stamp="PAGE %s\n", page_num=2)
    text = path.read_text()
    last = text[text.rindex("R E A L   E I G E N V E C T O R"):]
    spc = last.replace("R E A L   E I G E N V E C T O R   N O .          3",
                       "F O R C E S   O F   S I N G L E - P O I N T   C O N S T R A I N T")
    spc = spc.replace("E-", "E+0")           # large reaction forces, same row layout
    with open(path, "a") as f:
        f.write("1    MSC.NASTRAN JOB                            PAGE 9\n0  SUBCASE 1\n"
                "      EIGENVALUE =  6.045764E+03\n" + spc)
    fh.write_bdf(tmp_path / "model.bdf", GRIDS, COORDS, SPOINTS)
    f06 = read_f06_modes(path, bdf=tmp_path / "model.bdf")
    ref = read_op2_modes(tmp_path / "m.op2")
    # F06 prints 7 significant digits (d.dddddd E+xx): half a unit of the last is at most
    # 5e-7 of each printed value, mixed by the rotation to basic as the float32 data are
    eb.assert_within(f06.shapes, ref.shapes,
                     (5e-7 * (1 + EPS32) + eb.gamma(64)) * mixed_magnitudes(model), "F06 vs OP2")
    assert f06.dofs == ref.dofs and f06.nodes == ref.nodes


def test_complex_modes_error_is_specific(tmp_path, model, monkeypatch):
    write(tmp_path / "m.op2", model)
    real_read = nastran.read_op2_quietly

    def as_complex(path, geometry=True):   # what pyNastran returns for SOL 107/110 files
        op2, note = real_read(path, geometry=geometry)
        op2.eigenvectors[1].data = op2.eigenvectors[1].data.astype("complex64")
        return op2, note

    monkeypatch.setattr(nastran, "read_op2_quietly", as_complex)
    with pytest.raises(ComplexModesError, match="holds complex modes.*read_op2"):
        read_op2_modes(tmp_path / "m.op2")
    assert issubclass(ComplexModesError, FileFormatError)


def test_no_warning_when_positions_are_complete(tmp_path, model):
    write(tmp_path / "m.op2", model)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_op2_modes(tmp_path / "m.op2")


def test_realdata_check_skips_without_the_folder(tmp_path, capsys):
    import importlib.util
    from pathlib import Path

    spec = importlib.util.spec_from_file_location(
        "realdata_check", Path(__file__).resolve().parents[1] / "benchmarks" / "realdata.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--folder", str(tmp_path / "absent")]) == 0
    assert capsys.readouterr().out.startswith("skipped: no real-data folder")


def test_positions_from_gpdt_when_geom1_is_missing(tmp_path, model, monkeypatch):
    # what pyNastran returns for a superelement OP2: no GEOM1, but GPDT (internal order,
    # coordinates in CP) and EQEXIN (external id -> internal DOF number)
    import types

    write(tmp_path / "se.op2", model, geometry=False, table="BOPHIG",
          data=model["basic"].astype("float32"))
    ext = [g[0] for g in GRIDS] + SPOINTS                     # 1..6, 900, 901
    internal = [6, 900, 2, 4, 901, 1, 5, 3]                  # a resequenced internal order
    dof, n = {}, 1
    for pid in internal:
        dof[pid] = n
        n += 1 if pid in SPOINTS else 6
    by_id = {g: (cp, q, cd) for g, cp, q, cd in GRIDS}
    ccp = [[k + 1, *((by_id[p][0], by_id[p][2]) if p in by_id else (-1, 0)), 0]
           for k, p in enumerate(internal)]
    xyz = [list(by_id[p][1]) if p in by_id else [0.0, 0.0, 0.0] for p in internal]
    real_read = nastran.read_op2_quietly

    def with_gpdt(path, geometry=True):
        op2, note = real_read(path, geometry=geometry)
        op2.op2_results.gpdt = types.SimpleNamespace(nid_cp_cd_ps=np.array(ccp),
                                                     xyz=np.array(xyz))
        op2.op2_results.eqexin = types.SimpleNamespace(
            nid=np.array(ext), dof=np.array([dof[p] for p in ext]),
            doftype=np.array([2 if p in SPOINTS else 1 for p in ext]))
        return op2, note

    monkeypatch.setattr(nastran, "read_op2_quietly", with_gpdt)
    with pytest.warns(IncompleteDataWarning, match=r"no position for grids \[2, 3, 4, 6\]"):
        md = read_op2_modes(tmp_path / "se.op2")
    assert md.metadata["geometry"].startswith("GPDT/EQEXIN")
    assert sorted(md.nodes) == ["g1", "g5"]                   # CP = 0 grids only
    np.testing.assert_array_equal(md.nodes["g1"], by_id[1][1])
    np.testing.assert_array_equal(md.nodes["g5"], by_id[5][1])
    # an OUGV1 table needs the output systems, which GPDT does not define
    write(tmp_path / "se_cd.op2", model, geometry=False)
    with pytest.raises(FileFormatError, match=r"CD=\[5, 6, 7\] of grids \[1, 2, 3, 4, 6\] are "
                                              r"not defined in the OP2's GPDT.*grids="):
        read_op2_modes(tmp_path / "se_cd.op2")
    np.testing.assert_array_equal(read_op2_modes(tmp_path / "se_cd.op2", grids=[5]).shapes,
                                  model["cd_data"][:, 4, :].T)
