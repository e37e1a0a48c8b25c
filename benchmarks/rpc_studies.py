"""Pilot-vehicle stability studies behind docs/stability.md (seeds 000, 001, 004).

Run from the repository root::

    python benchmarks/rpc_studies.py [OUT_DIR]

It prints the tables quoted in ``docs/stability.md``; with ``OUT_DIR`` it also
writes the figures (PNG) and the seed 001 table (CSV) there.

1. Seed 001 preliminary stability assessment: heave-coning hover model, six BDFT
   sets, gear ratios 0.5, 0.7, 0.9, 1.1; critical gear ratio per run (pitch-flap
   coupling off, as the paper's equations, and delta3 = 15 deg, listed in its data).
2. Seed 000 Table 2 pilots on the same model: root loci versus pilot gain, which
   pole goes unstable (100 % collective = 20 deg of theta_0, an assumption).
3. Margins of an 84-state lightly damped loop: masst versus python-control.
4. Seed 004-style vehicle stability limits of a BO105-like hover model (collective-heave,
   lateral cyclic-sway, longitudinal cyclic-surge) with the collective pilots overlaid.
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

import control as ct
import numpy as np

import masst.library
from masst import System, interconnect
from masst.io import atomic_path
from masst.parts.rotor import articulated_rotor, heave_coning_system
from masst.parts.rotor.blade import Blade
from masst.stability import (
    collective_percent_to_rad,
    critical_gains,
    margins,
    pilot_exceedance,
    pilot_vehicle_loop,
    population_study,
    root_locus,
    save_population,
    stability_limits,
)
from masst.stability.plots import plot_nyquist, plot_root_locus, plot_stability_limits

COLLECTIVE_RANGE_DEG = 20.0   # assumed: 100 % collective travel = 20 deg of theta_0


def save(fig, out: Path | None, name: str) -> None:
    if out is not None:
        with atomic_path(out / name, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=120)


def seed001(out: Path | None) -> None:
    print("== seed 001: heave-coning + seed 001 BDFTs ==")
    for d3 in (None, 15.0):
        plant = heave_coning_system(delta3_deg=d3)
        st = population_study(plant, library="bdft/seed001/")
        print(f"-- delta3 = {d3} deg")
        print(st.table())
        for p in ("NP-01", "PP-02"):
            gc = [c.critical_gear_ratio for c in st.critical if p in c.pilot]
            print(f"   {p}: mean critical gear ratio {np.mean(gc):.3f}")
        if out is not None:
            save_population(st, out / f"seed001_delta3_{d3 or 0:g}.csv")
    plant = heave_coning_system()
    pilot = masst.library.get("bdft/seed001/NP-01/run1")
    loops = {f"G = {g}": pilot_vehicle_loop(plant, pilot, g).loop for g in (0.5, 0.7, 0.9, 1.1)}
    save(plot_nyquist(loops, limits=(-2.5, 1.0)), out, "seed001_nyquist_NP01_run1.png")


def seed000(out: Path | None) -> None:
    print(f"== seed 000 Table 2 pilots, 100 % collective = {COLLECTIVE_RANGE_DEG} deg ==")
    plant = heave_coning_system()
    for name in masst.library.names("bdft/seed000/"):
        pilot = collective_percent_to_rad(masst.library.get(name), COLLECTIVE_RANGE_DEG)
        loop = pilot_vehicle_loop(plant, pilot, 1.0).loop
        cg = critical_gains(loop, (1e-3, 1e3))
        k = cg.critical_gain
        rl = root_locus(loop, 2 * k, include_gains=[1.0, k], groups={"plant": "vehicle"})
        moving = np.where(rl.fixed, -np.inf, rl.at(k).real)
        b = int(np.argmax(moving))
        start = rl.poles[b, 0]
        print(f"{name}: critical pilot gain x{k:.3f} at {cg.boundaries[0].freq_hz:.2f} Hz; "
              f"branch from {rl.groups[b]} pole {start.real:.2f}{start.imag:+.2f}j "
              f"({abs(start.imag) / (2 * np.pi):.2f} Hz)")
        if name.endswith("pilot1-10pct"):
            save(plot_root_locus(rl, mark_gains=[1.0, k], freq_limit_hz=9.0,
                                 title=f"{name} (x1 and critical marked)"), out,
                 "seed000_root_locus_pilot1_10pct.png")


def modal_loop(n_modes: int = 42, seed: int = 7) -> System:
    rng = np.random.default_rng(seed)
    w = 2 * np.pi * np.geomspace(0.5, 60.0, n_modes)
    z = rng.uniform(0.005, 0.02, n_modes)
    r = 0.3 * rng.standard_normal(n_modes) * rng.standard_normal(n_modes) * w**2
    n = 2 * n_modes
    A, B, C = np.zeros((n, n)), np.zeros((n, 1)), np.zeros((1, n))
    for i in range(n_modes):
        A[2 * i:2 * i + 2, 2 * i:2 * i + 2] = [[0, 1], [-w[i] ** 2, -2 * z[i] * w[i]]]
        B[2 * i + 1, 0] = 1.0
        C[0, 2 * i] = r[i]
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return System(Q.T @ A @ Q, Q.T @ B, C @ Q, [[0.0]], inputs=["e"], outputs=["y"])


def large_loop() -> None:
    print("== margins of lightly damped modal loops: masst vs python-control ==")
    for nm in (5, 10, 20, 30, 42):
        L = modal_loop(nm, 3)
        t = time.perf_counter()
        m = margins(L)
        dt = time.perf_counter() - t
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                gm, pm = ct.stability_margins(L.to_control())[:2]
                ref = f"GM {gm:.9g}, PM {pm:.9g}"
            except Exception as exc:   # report whatever python-control raises
                ref = f"fails: {type(exc).__name__}: {exc}"
        print(f"{2 * nm:3d} states: masst GM {m.gain_margin:.9g}, PM {m.phase_margin_deg:.9g} "
              f"({len(m.crossings)} crossings, {dt * 1e3:.0f} ms) | python-control {ref}")


def bo105_like() -> System:
    """BO105-like hover model (seed 004 Table 1, choices in docs/stability.md)."""
    R, nb, om, lock, sigma = 4.9, 4, 424 * 2 * np.pi / 60, 4.31, 0.0702
    chord = sigma * np.pi * R / nb
    inertia = 1.225 * 2 * np.pi * chord * R**4 / lock         # I = rho a c R^4 / gamma
    mass = 3 * inertia / R**2                                   # uniform blade
    b0 = Blade.uniform(mass=mass, radius=R)
    blade = Blade.uniform(mass=mass, radius=R, k_flap=(1.1**2 - 1) * b0.inertia * om**2,
                          k_lag=0.68**2 * b0.inertia * om**2,
                          c_lag=2 * 0.01 * 0.68 * om * b0.inertia)
    rotor = articulated_rotor(blade, n_blades=nb, omega=om, lock=lock,
                              hub_dofs=("x", "y", "z", "rx", "ry"), hub_mass=2055.0 - nb * mass,
                              hub_inertia=(1433.0, 4973.0, 4099.0), name="bo105")
    hub = rotor.to_system(inputs=["theta_0", "theta_1c", "theta_1s"],
                          outputs={f"a_{c}": f"hub.{c}:acc" for c in ("x", "y", "z", "rx", "ry")},
                          name="rotor")
    # rigid airframe: seat at r = (0.5, 0.4, -1.5) m from the hub, a_seat = a_hub + alpha x r
    rx, ry, rz = 0.5, 0.4, -1.5
    T = np.array([[1, 0, 0, 0, rz], [0, 1, 0, -rz, 0], [0, 0, 1, ry, -rx]], dtype=float)
    seat = System.gain(T, inputs=["a_x", "a_y", "a_z", "a_rx", "a_ry"],
                       outputs=["seat_ax", "seat_ay", "seat_az"],
                       input_units=["m/s^2"] * 3 + ["rad/s^2"] * 2, output_units="m/s^2",
                       name="seat")
    return interconnect([hub, seat], [(f"rotor.{n}", f"seat.{n}") for n in seat.inputs],
                        inputs=[f"rotor.{c}" for c in hub.inputs],
                        outputs=[f"seat.{o}" for o in seat.outputs], name="bo105")


def robust(out: Path | None) -> None:
    print("== BO105-like stability limits, collective pilots overlaid (feedthrough) ==")
    plant = bo105_like()
    f = np.geomspace(0.5, 10.0, 800)
    lims = stability_limits(plant, {"collective-heave": ("theta_0", "seat_az"),
                                    "lateral cyclic-sway": ("theta_1c", "seat_ay"),
                                    "longitudinal cyclic-surge": ("theta_1s", "seat_ax")}, f)
    pilots = {n.split("/", 1)[1]: masst.library.get(n) for n in
              ("bdft/mayo/mesomorphic/rotation", "bdft/mayo/ectomorphic/rotation",
               "bdft/seed001/NP-01/run2")}
    for lim in lims:
        i = int(np.argmin(lim.magnitude))
        print(f"{lim.channel}: lowest limit {lim.magnitude[i]:.3g} {lim.unit} at "
              f"{lim.freq_hz[i]:.2f} Hz")
    heave = lims[0]
    for label, p in pilots.items():
        ex = pilot_exceedance(heave, p, convention="feedthrough")
        bands = ", ".join(f"{a:.2f}-{b:.2f}" for a, b in ex.bands_hz) or "none"
        matches = ", ".join(f"{m.freq_hz:.2f} Hz (|G H| = {m.magnitude_ratio:.2f})"
                            for m in ex.phase_matches) or "none"
        print(f"  {label}: exceeds within 30 deg of the critical direction at {bands} Hz; "
              f"phase coincidences {matches}")
    save(plot_stability_limits(lims, pilots, convention="feedthrough"), out,
         "bo105_stability_limits.png")


def main(argv: list[str]) -> int:
    out = Path(argv[0]) if argv else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    seed001(out)
    seed000(out)
    large_loop()
    robust(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
