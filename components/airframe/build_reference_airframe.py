"""Build the reference airframe: a beam (stick) model of a medium helicopter.

Run from the repository root::

    python components/airframe/build_reference_airframe.py

It assembles the finite-element model below (3-D Euler-Bernoulli beams,
``masst.parts.beam_fe``), computes its free-free normal modes (6 rigid + the
elastic modes up to ``F_MAX_HZ``), and writes them, at every node with 6 DOF,
with node coordinates (m), units and provenance, to
``components/airframe/reference_airframe.npz`` in the ``masst-modal`` layout
(the layout the NASTRAN/UFF importers produce; NPZ, which numpy reads, so that a
build of the reference helicopter does not import h5py). The data are fully reproducible
from this script: ``tests/test_reference_airframe.py`` rebuilds them in memory
and compares with the shipped file.

Model (global axes, right-handed: x forward, y left, z up, the basicentric axes
of ISO 2631-1; origin on the main-rotor shaft axis at cabin-floor level).
Representative of a ~5 t twin-engine helicopter (AW139-like class); section
properties are equivalent beam properties chosen so that the modes fall in the
ranges reported for this class (first tail-boom / fuselage vertical and lateral
bending 5-12 Hz, further modes to 30 Hz).
Values are engineering estimates, not data of a real aircraft.

- Fuselage centreline z = 0.6 m from the nose (x = 5.0 m) to the tail-boom
  junction (x = -3.0 m), 1 m elements.
- Tail boom from x = -3.0 m to -10.5 m (rising to z = 1.0 m), fin up to the
  tail-rotor hub at (-11.0, 0, 2.6) m.
- Transmission deck node ``mast_base`` at (0, 0, 1.6) m on a frame above the
  ``cg`` fuselage node; mast to the main-rotor ``hub`` at (0, 0, 2.9) m;
  engines node on the deck behind the mast.
- Cockpit floor at z = 0 below fuselage nodes x = 3.0 m and 2.0 m with the
  pilot (right-hand seat, so y < 0) side beams at y = -0.55 m: ``seat``
  (2.6, -0.55, 0), ``pedal`` (3.7, -0.55, 0.1), ``cyclic`` (3.1, -0.55, 0.05) and
  ``collective`` (2.6, -0.2, 0.05, at the pilot's left hand) attachment nodes.
- Lumped masses: transmission, engines, rotor hub (blades excluded: they
  belong to the rotor component), co-pilot, payload, fuel, avionics, landing
  gear, tail gearbox and tail-rotor hub. The pilot and the pilot's seat are
  excluded too: they are coupled components of the assembly.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import scipy.linalg

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
if str(ROOT) not in sys.path:  # run as a script from anywhere
    sys.path.insert(0, str(ROOT))

from masst.parts.beam_fe import BeamSection, FEModel, beam_model  # noqa: E402
from masst.parts.cbcheck import mass_properties, rigid_body_modes  # noqa: E402
from masst.parts.modal import ModalData  # noqa: E402

OUTPUT = HERE / "reference_airframe.npz"
#: Normal modes kept: all up to 60 Hz, above the highest harmonic the airframe is loaded at
#: (10/rev = 55 Hz at 330 rpm) but not twice it, so residual vectors (static correction)
#: are appended for unit loads at the six hub DOFs (where the rotor and its loads act):
#: the airframe's seat response per hub load then matches the all-modes model to 1e-3 at
#: N_b/rev and about 4 % at 2 N_b/rev (docs/structures.md, convergence study). Residuals
#: at the cockpit-floor nodes too would add local floor modes at 1-5 kHz for a further 10x
#: at N_b/rev, not worth the stiffness they add to every analysis.
F_MAX_HZ = 60.0
RESIDUAL_DOFS = tuple(f"hub.{c}" for c in ("x", "y", "z", "rx", "ry", "rz"))
E_AL, G_AL = 7.1e10, 2.7e10  # Pa, aluminium alloy


def section(ei_vert: float, ei_lat: float, gj: float, ea: float, m_per_l: float,
            rot_per_l: float | None = None) -> BeamSection:
    """Section from equivalent rigidities (N m^2, N) for a beam whose orientation
    vector is global z (vertical) or, for vertical members, global y.

    With the orientation vector ``v``, the local ``e2`` lies along ``v`` and
    ``Iz`` resists deflection along ``e2`` (NASTRAN plane 1): ``Iz`` is the
    vertical bending inertia of a horizontal beam.
    """
    return BeamSection(E=E_AL, G=G_AL, A=ea / E_AL, Iy=ei_lat / E_AL, Iz=ei_vert / E_AL,
                       J=gj / G_AL, mass_per_length=m_per_l, polar_inertia_per_length=rot_per_l)


def airframe_fe() -> FEModel:
    """The finite-element stick model (sparse M, K; 6 DOF per node)."""
    nodes = {
        "nose": (5.0, 0.0, 0.6), "fus_1": (4.0, 0.0, 0.6), "fus_2": (3.0, 0.0, 0.6),
        "fus_3": (2.0, 0.0, 0.6), "fus_4": (1.0, 0.0, 0.6), "cg": (0.0, 0.0, 0.6),
        "fus_6": (-1.0, 0.0, 0.6), "fus_7": (-2.0, 0.0, 0.6), "boom_root": (-3.0, 0.0, 0.7),
        "boom_1": (-4.25, 0.0, 0.75), "boom_2": (-5.5, 0.0, 0.8), "boom_3": (-6.75, 0.0, 0.85),
        "boom_4": (-8.0, 0.0, 0.9), "boom_5": (-9.25, 0.0, 0.95), "boom_end": (-10.5, 0.0, 1.0),
        "fin_mid": (-10.75, 0.0, 1.8), "tail_rotor": (-11.0, 0.0, 2.6),
        "mast_base": (0.0, 0.0, 1.6), "mast_mid": (0.0, 0.0, 2.25), "hub": (0.0, 0.0, 2.9),
        "engines": (-1.5, 0.0, 1.7),
        "floor_2": (3.0, 0.0, 0.0), "floor_2r": (3.0, -0.55, 0.0), "floor_3": (2.0, 0.0, 0.0),
        "floor_3r": (2.0, -0.55, 0.0), "seat": (2.6, -0.55, 0.0), "pedal": (3.7, -0.55, 0.1),
        "cyclic": (3.1, -0.55, 0.05), "collective": (2.6, -0.2, 0.05),
    }
    # equivalent sections: (EI vertical, EI lateral, GJ, EA, kg/m, kg m)
    cabin = section(2.5e8, 3.5e8, 1.2e8, 2.0e9, 140.0, 60.0)
    nose = section(1.5e8, 2.0e8, 1.0e8, 1.0e9, 90.0, 25.0)
    transition = section(9.0e7, 1.1e8, 6.0e7, 8.0e8, 60.0, 8.0)
    boom = section(2.3e7, 3.0e7, 8.0e6, 4.0e8, 20.0, 1.8)
    fin = section(7.0e6, 5.0e6, 3.0e6, 2.0e8, 15.0, 0.5)
    frame = section(2.0e8, 2.0e8, 1.0e8, 3.0e9, 30.0, 3.0)  # floor posts
    deck = section(4.0e6, 4.0e6, 3.0e6, 1.5e8, 30.0, 3.0)  # transmission deck frames, engine mounts
    mast = section(5.0e6, 5.0e6, 4.0e6, 2.0e9, 40.0, 1.0)
    floor = section(1.5e7, 2.5e7, 6.0e6, 1.0e9, 12.0, 0.5)
    elements = [
        ("nose", "fus_1", nose), ("fus_1", "fus_2", cabin), ("fus_2", "fus_3", cabin),
        ("fus_3", "fus_4", cabin), ("fus_4", "cg", cabin), ("cg", "fus_6", cabin),
        ("fus_6", "fus_7", cabin), ("fus_7", "boom_root", transition),
        ("boom_root", "boom_1", boom), ("boom_1", "boom_2", boom), ("boom_2", "boom_3", boom),
        ("boom_3", "boom_4", boom), ("boom_4", "boom_5", boom), ("boom_5", "boom_end", boom),
        ("boom_end", "fin_mid", fin, (1.0, 0.0, 0.0)),
        ("fin_mid", "tail_rotor", fin, (1.0, 0.0, 0.0)),
        ("cg", "mast_base", deck), ("fus_6", "mast_base", deck), ("fus_4", "mast_base", deck),
        ("mast_base", "mast_mid", mast), ("mast_mid", "hub", mast),
        ("mast_base", "engines", deck), ("fus_7", "engines", deck),
        ("fus_2", "floor_2", frame), ("fus_3", "floor_3", frame),
        ("floor_2", "floor_2r", floor), ("floor_3", "floor_3r", floor),
        ("floor_2", "floor_3", floor), ("floor_2r", "seat", floor), ("seat", "floor_3r", floor),
        ("floor_2r", "pedal", floor), ("floor_2r", "cyclic", floor),
        ("floor_3", "collective", floor),
    ]
    # lumped masses: kg, or (kg, Ixx, Iyy, Izz in kg m^2)
    point_masses = {
        "mast_base": (550.0, 60.0, 80.0, 50.0),   # main gearbox
        "engines": (360.0, 40.0, 60.0, 60.0),     # two turboshafts and accessories
        "hub": (250.0, 60.0, 60.0, 110.0),        # hub and swashplate, blades excluded
        "nose": 150.0,                            # avionics
        "fus_1": 120.0,                           # instrument panel, windshield
        "fus_2": 90.0,                            # co-pilot (the pilot: see below)
        "fus_3": 80.0,
        "fus_4": (250.0, 60.0, 10.0, 60.0),       # cabin payload, forward
        "cg": (300.0, 70.0, 10.0, 70.0),          # cabin payload, landing gear
        "fus_6": (450.0, 80.0, 20.0, 80.0),       # fuel, forward tank group
        "fus_7": (400.0, 80.0, 20.0, 80.0),       # fuel, aft tank group, gear
        "boom_root": 60.0,
        "boom_3": 25.0,                           # horizontal stabilizer
        "boom_end": 45.0,                         # tail gearbox
        "tail_rotor": (45.0, 4.0, 6.0, 4.0),      # tail-rotor hub and blades
    }
    # The pilot, the pilot's seat and cushion are not lumped here: they are coupled
    # components of the assembly (pilot/seat, pilot/body, pilot/legs), so their masses
    # load the floor through the seat and pedal nodes (docs/reference-helicopter.md,
    # mass budget).
    return beam_model(nodes, elements, point_masses=point_masses,
                      metadata={"model": "MASST-py reference airframe stick model",
                                "script": "components/airframe/build_reference_airframe.py"})


def _rigid_basis(fe: FEModel, M: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Mass-normalized rigid modes: translations, then rotations about the principal
    axes through the centre of gravity (deterministic, unlike a zero-eigenvalue block)."""
    R0 = rigid_body_modes(fe.dofs, fe.nodes)
    m, cg, J = mass_properties(R0.T @ M @ R0)
    R = rigid_body_modes(fe.dofs, fe.nodes, ref=cg)
    _, axes = np.linalg.eigh(J)
    axes = axes * np.sign(axes[np.argmax(np.abs(axes), axis=0), range(3)])
    basis = np.hstack([R[:, :3], R[:, 3:] @ axes])
    basis /= np.sqrt(np.einsum("ij,ij->j", basis, M @ basis))
    names = ["rigid translation x", "rigid translation y", "rigid translation z"]
    for k in range(3):
        axis = int(np.argmax(np.abs(axes[:, k])))
        names.append(f"rigid {('roll', 'pitch', 'yaw')[axis]} (principal axis "
                     f"{np.round(axes[:, k], 3).tolist()})")
    return basis, cg, names


def _classify(fe: FEModel, M: np.ndarray, phi: np.ndarray) -> str:
    """Short label of a mode from where its kinetic energy sits and in which direction."""
    e = phi * (M @ phi)
    regions = {"nose/cabin": ("nose", "fus_", "cg"), "tail boom": ("boom",),
               "fin": ("fin", "tail_rotor"), "mast/hub": ("mast_mid", "hub"),
               "transmission/engines": ("mast_base", "engines"),
               "cockpit floor": ("floor", "seat", "pedal", "cyclic", "collective")}
    share = {}
    for reg, prefixes in regions.items():
        rows = [i for i, d in enumerate(fe.dofs) if d.startswith(prefixes)]
        share[reg] = e[rows].sum()
    direction = {c: e[[i for i, d in enumerate(fe.dofs) if d.endswith("." + c)]].sum()
                 for c in ("x", "y", "z", "rx", "ry", "rz")}
    where = sorted(share, key=share.get, reverse=True)[:2]
    # rotations: about x is fuselage/boom torsion, about z mast torsion (yaw of the hub)
    kind = {"x": "fore-aft", "y": "lateral", "z": "vertical", "rx": "torsion about x",
            "ry": "pitch rotation", "rz": "torsion about z"}[max(direction, key=direction.get)]
    return f"{kind}, {where[0]} ({share[where[0]]:.0%}) + {where[1]} ({share[where[1]]:.0%})"


def build(f_max_hz: float = F_MAX_HZ, residual_dofs=RESIDUAL_DOFS) -> ModalData:
    """Free-free modes of the stick model, 0..``f_max_hz``, at every node (6 DOF), then the
    residual modes for unit loads at ``residual_dofs`` (none: ``()``)."""
    from masst.parts.residual import residual_vectors

    fe = airframe_fe()
    M, K = fe.M.toarray(), fe.K.toarray()
    w2, V = scipy.linalg.eigh(K, M)
    freq = np.sqrt(np.abs(w2)) / (2 * np.pi)
    if not (np.all(freq[:6] < 1e-2) and freq[6] > 1.0):
        raise RuntimeError(f"expected 6 rigid modes, found frequencies {freq[:8]}")
    rigid, cg, labels = _rigid_basis(fe, M)
    n_el = int(np.sum(freq[6:] <= f_max_hz))
    elastic = V[:, 6:6 + n_el]
    # eigh's rigid subspace carries round-off (1e-3 Hz "rigid" frequencies); make the
    # elastic modes exactly M-orthogonal to the geometric rigid basis, then renormalize
    elastic = elastic - rigid @ (rigid.T @ (M @ elastic))
    elastic = elastic / np.sqrt(np.einsum("ij,ij->j", elastic, M @ elastic))
    elastic = elastic * np.sign(elastic[np.argmax(np.abs(elastic), axis=0), range(n_el)])
    shapes = np.hstack([rigid, elastic])
    freq_hz = np.concatenate([np.zeros(6), freq[6:6 + n_el]])
    labels += [_classify(fe, M, elastic[:, j]) for j in range(n_el)]
    n_res = 0
    if residual_dofs:
        psi, f_res = residual_vectors(M, K, shapes, freq_hz, list(residual_dofs), fe.dofs)
        psi = psi * np.sign(psi[np.argmax(np.abs(psi), axis=0), range(psi.shape[1])])
        n_res = psi.shape[1]
        shapes = np.hstack([shapes, psi])
        freq_hz = np.concatenate([freq_hz, f_res])
        labels += [f"residual mode (static correction), {_classify(fe, M, psi[:, j])}"
                   for j in range(n_res)]
    mass = float(rigid_body_modes(fe.dofs, fe.nodes)[:, 0] @ M
                 @ rigid_body_modes(fe.dofs, fe.nodes)[:, 0])
    meta = {
        "source": "components/airframe/build_reference_airframe.py (beam stick model, "
                  "masst.parts.beam_fe), free-free normal modes by scipy.linalg.eigh",
        "description": "MASST-py reference airframe, medium (~5 t) helicopter, "
                       "representative not a real aircraft",
        "units": {"freq_hz": "Hz", "shapes": "m or rad per unit modal coordinate",
                  "generalized_mass": "1 (mass-normalized shapes)", "node_xyz": "m"},
        "axes": "right-handed, x forward, y left, z up (ISO 2631-1 basicentric); origin on "
                "the rotor shaft axis at floor level",
        "shape_normalization": "mass",
        "total_mass_kg": round(mass, 6),
        "cg_m": [round(float(c), 6) for c in cg],
        "n_fe_dofs": fe.n_dof,
        "f_max_hz": f_max_hz,
        "modal_set": (f"normal modes to {f_max_hz:g} Hz (6 rigid + {n_el} elastic) and "
                      f"{n_res} residual modes (static correction for unit loads at "
                      f"{', '.join(residual_dofs)})") if n_res else
                     f"normal modes to {f_max_hz:g} Hz (6 rigid + {n_el} elastic), no residuals",
        "n_normal_modes": 6 + n_el,
        "residual_dofs": list(residual_dofs) if n_res else [],
        "mode_labels": labels,
        "rigid_modes": "translations x, y, z through the CG, then rotations about the "
                       "principal axes of inertia at the CG",
    }
    return ModalData(freq_hz=freq_hz, shapes=shapes, dofs=fe.dofs, nodes=fe.nodes,
                     metadata=meta)


def main() -> int:
    from masst.io.modal_tables import save_modal_table

    modes = build()
    save_modal_table(modes, OUTPUT)
    print(f"wrote {OUTPUT} ({modes.n_modes} modes, mass {modes.metadata['total_mass_kg']:.1f} kg)")
    for f, lab in zip(modes.freq_hz, modes.metadata["mode_labels"], strict=False):
        print(f"  {f:7.3f} Hz  {lab}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
