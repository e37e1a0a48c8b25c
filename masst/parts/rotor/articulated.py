"""Articulated (hinge-offset) rotor in multiblade coordinates on a 6-DOF hub node.

Glossary
--------
N, Omega
    Number of blades and rotor speed (rad/s).
beta_0, beta_1c, beta_1s, ..., beta_d
    Multiblade flap coordinates (rad); ``zeta_*`` the lag ones (rad).
hub.x .. hub.rz
    Hub node DOFs (m, rad): physical DOFs of the component, so that
    :func:`masst.couple` attaches the rotor to an airframe hub node.
theta_0, theta_1c, theta_1s
    Swashplate controls (rad): blade ``k`` pitch is
    ``theta_0 + theta_1c cos psi_k + theta_1s sin psi_k``.

The rotating-frame equations of :mod:`masst.parts.rotor.blade` are transformed
with :func:`masst.parts.rotor.mbc.average_multiblade` (Galerkin projection,
``T^T``). For ``N >= 3`` identical blades the result is exactly time invariant;
for ``N = 2`` the periodic terms are averaged and their size is kept in
``metadata["mbc_residual"]``.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from ...core.structure import Structure
from ...core.system import System
from ...errors import DimensionError, ValidationError, unknown_name
from .blade import HUB_DOFS, Blade, rotor_rotating_frame
from .mbc import average_multiblade, multiblade_names

__all__ = ["articulated_rotor", "hub_load_system", "swashplate_matrix", "hub_axes_transform"]

def swashplate_matrix(n_blades: int, psi: float, n_controls: int = 3) -> np.ndarray:
    """Blade pitch per swashplate control at azimuth ``psi``, (N, n_controls).

    Rows ``[1, cos psi_k, sin psi_k]`` (collective only when ``n_controls == 1``).

    Examples
    --------
    >>> import numpy as np
    >>> swashplate_matrix(4, 0.0).round(12) + 0.0
    array([[ 1.,  1.,  0.],
           [ 1.,  0.,  1.],
           [ 1., -1.,  0.],
           [ 1.,  0., -1.]])
    """
    if n_controls not in (1, 3):
        raise ValidationError(f"swashplate_matrix: n_controls must be 1 or 3, found {n_controls}")
    psi_k = psi + 2 * np.pi * np.arange(n_blades) / n_blades
    cols = [np.ones(n_blades), np.cos(psi_k), np.sin(psi_k)]
    return np.column_stack(cols[:n_controls])


def hub_axes_transform(hub_axes) -> np.ndarray:
    """Map hub DOFs of the component frame to the shaft frame, (6, 6).

    ``hub_axes`` (3, 3) holds the shaft axes (columns) in the component frame
    and must be orthonormal. Translations map by ``R^T``; small rotations,
    being pseudo-vectors, by ``det(R) R^T``, so that a mirror (``det = -1``)
    describes a rotor turning clockwise seen from above.
    """
    R = np.asarray(hub_axes, dtype=float)
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise DimensionError(f"hub_axes must be a finite (3, 3) matrix, found shape {R.shape}")
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-9:
        raise ValidationError("hub_axes must be orthonormal (columns: shaft axes in the "
                              "component frame); found R^T R != I")
    d = np.sign(np.linalg.det(R))
    T = np.zeros((6, 6))
    T[:3, :3] = R.T
    T[3:, 3:] = d * R.T
    return T


def articulated_rotor(blade: Blade, *, n_blades: int, omega: float, lock: float = 0.0,
                      cd0: float = 0.0, lift_slope: float = 2 * np.pi,
                      delta3_deg: float | None = None, flap: bool = True, lag: bool = True,
                      hub_dofs: Sequence[str] = HUB_DOFS, hub_node: str = "hub",
                      hub_mass: float = 0.0, hub_inertia: Sequence[float] = (0.0, 0.0, 0.0),
                      controls: Sequence[str] = ("theta_0", "theta_1c", "theta_1s"),
                      hub_axes=None, n_psi: int | None = None, name: str = "rotor"
                      ) -> Structure:
    """Flap/lag rotor in hover in multiblade coordinates, attached to a hub node.

    Parameters
    ----------
    blade : Blade or ElasticBlade
        Blade mass and hinge data (all blades identical); an
        :class:`~masst.parts.rotor.elastic_blade.ElasticBlade` brings rotating-frame
        flap bending and torsion modes in place of the rigid flap (coordinates
        ``<mode>_0 .. <mode>_d`` per mode).
    n_blades : int
        Number of blades ``N >= 2``.
    omega : float
        Rotor speed (rad/s); ``rpm * 2 pi / 60``.
    lock : float
        Lock number ``rho a c R^4 / I`` (0: in vacuum).
    cd0, lift_slope : float
        Profile drag coefficient and lift-curve slope (1/rad) for the
        in-plane aerodynamic damping (``cd0 = 0``: none).
    delta3_deg : float, optional
        Pitch-flap coupling angle (deg), ``theta = theta_c - tan(delta3) beta``.
    flap, lag : bool
        Which blade motions to model.
    hub_dofs : sequence of str
        Hub DOF components kept (the others are clamped), subset of
        ``x y z rx ry rz`` in the component frame.
    hub_node : str
        Node name of the hub DOFs (``"hub"`` gives ``hub.x`` ... ``hub.rz``).
    hub_mass : float
        Extra hub mass (kg) added on the translations.
    hub_inertia : 3 floats
        Extra hub inertias about x, y, z (kg m^2).
    controls : sequence of str
        One name (collective only, e.g. a tail rotor ``["theta_0TR"]``) or three
        (collective, cosine and sine cyclic), in rad.
    hub_axes : (3, 3) array_like, optional
        Shaft axes in the component frame (see :func:`hub_axes_transform`);
        default identity: ``x`` towards ``psi = 0``, ``z`` up the shaft,
        rotation anticlockwise seen from above.
    n_psi : int, optional
        Azimuth samples for the averaging; default ``max(16, 4 N)``. The hover
        integrands ``T^T X T`` hold harmonics of the azimuth up to ``N + 1`` (``T``'s up
        to ``(N - 1) / 2``, the blade matrices' up to 2), so this mean is exact to
        rounding and the periodicity report sees every harmonic present unaliased.
    name : str
        Component name.

    Returns
    -------
    Structure
        Coordinates ``beta_0 .. beta_d``, ``zeta_0 .. zeta_d`` (rad), then the
        kept hub DOFs ``<hub_node>.<c>`` (physical, identity rows of ``Phi``);
        extra inputs ``controls`` (rad); ``symmetric=False`` (gyroscopic and
        rotating-frame terms). ``metadata`` records the data and the MBC
        residual.

    Raises
    ------
    ValidationError
        Invalid data or options.

    Examples
    --------
    Five-blade rotor of the seed 001 hover model clamped except for heave:

    >>> import numpy as np
    >>> from masst.parts.rotor import Blade, articulated_rotor
    >>> b = Blade.uniform(mass=40.0, radius=6.0)
    >>> r = articulated_rotor(b, n_blades=5, omega=34.56, lock=8.3, lag=False, hub_dofs=["z"])
    >>> r.coords
    ('beta_0', 'beta_1c', 'beta_1s', 'beta_2c', 'beta_2s', 'hub.z')
    """
    from .elastic_blade import ElasticBlade

    elastic = isinstance(blade, ElasticBlade)
    if not isinstance(blade, Blade) and not elastic:
        raise ValidationError(f"articulated_rotor: blade must be a Blade or an ElasticBlade, "
                              f"found {type(blade).__name__}")
    if elastic and not flap:
        raise ValidationError("articulated_rotor: an ElasticBlade always has its modes (flap=True)")
    if not np.isfinite(omega) or omega <= 0:
        raise ValidationError(f"articulated_rotor: omega must be positive (rad/s), found {omega!r}")
    if not np.isfinite(lock) or lock < 0:
        raise ValidationError(f"articulated_rotor: lock number must be >= 0, found {lock!r}")
    controls = [controls] if isinstance(controls, str) else list(controls)
    if len(controls) not in (1, 3):
        raise ValidationError(f"articulated_rotor: controls needs 1 (collective) or 3 names, "
                              f"found {controls!r}")
    hub_dofs = list(hub_dofs)
    for h in hub_dofs:
        if h not in HUB_DOFS:
            raise unknown_name("hub DOF", h, HUB_DOFS, where=f"component {name!r}")
    hub_inertia = np.asarray(hub_inertia, dtype=float)
    if hub_inertia.shape != (3,) or np.any(hub_inertia < 0) or hub_mass < 0:
        raise ValidationError("articulated_rotor: hub_mass >= 0 and three hub_inertia >= 0 needed")
    n_c = len(controls)
    blade_q = [q for q, keep in (("beta", flap), ("zeta", lag)) if keep]
    if elastic:
        blade_q = [m.name for m in blade.modes] + (["zeta"] if lag else [])

    model = _averaged_samples(blade, n_blades=n_blades, omega=omega, lock=lock, cd0=cd0,
                              lift_slope=lift_slope, delta3_deg=delta3_deg, flap=flap, lag=lag,
                              n_controls=n_c, per_blade=len(blade_q), n_psi=n_psi)
    M, C, K, B = model.M, model.C, model.K, model.B
    nb = n_blades * len(blade_q)
    # hub inertia of the non-rotating parts, then the component frame and clamping
    M = M.copy()
    M[nb:nb + 3, nb:nb + 3] += hub_mass * np.eye(3)
    M[nb + 3:, nb + 3:] += np.diag(hub_inertia)
    if hub_axes is not None:
        T = np.eye(nb + 6)
        T[nb:, nb:] = hub_axes_transform(hub_axes)
        M, C, K, B = T.T @ M @ T, T.T @ C @ T, T.T @ K @ T, T.T @ B
    keep = list(range(nb)) + [nb + HUB_DOFS.index(h) for h in HUB_DOFS if h in hub_dofs]
    ix = np.ix_(keep, keep)
    M, C, K, B = 0.5 * (M[ix] + M[ix].T), C[ix], K[ix], B[keep]
    # entries below round-off of the averaging are exact zeros of the model
    for X in (M, C, K, B):
        X[np.abs(X) < 1e-13 * max(np.abs(X).max(initial=0.0), 1.0)] = 0.0
    rigid = blade.blade if elastic else blade
    if M.shape[0] and np.linalg.eigvalsh(M)[0] <= 1e-12 * np.abs(M).max():
        raise ValidationError(
            f"articulated_rotor {name!r}: the mass matrix is singular. With hinge offset "
            f"e = {rigid.hinge_offset} m a hinged blade does not follow the hub rotations "
            f"it pivots about; give hub_inertia > 0 for the kept rotations or clamp them")
    kept_hub = [h for h in HUB_DOFS if h in hub_dofs]
    dofs = [f"{hub_node}.{h}" for h in kept_hub]
    coords = list(multiblade_names(n_blades, blade_q)) + dofs
    Phi = np.zeros((len(dofs), len(coords)))
    Phi[np.arange(len(dofs)), nb + np.arange(len(dofs))] = 1.0
    meta = {
        "model": "articulated rotor in hover, multiblade coordinates (masst.parts.rotor)",
        "n_blades": int(n_blades), "omega_rad_s": float(omega), "lock_number": float(lock),
        "cd0": float(cd0), "lift_slope_per_rad": float(lift_slope),
        "delta3_deg": None if delta3_deg is None else float(delta3_deg),
        "blade": {k: float(getattr(rigid, k)) for k in rigid.__dataclass_fields__},
        "blade_modes": [{"name": m.name, "kind": m.kind, "freq_hz": m.freq_hz,
                         "per_rev": 2 * np.pi * m.freq_hz / omega, "damping": m.damping}
                        for m in blade.modes] if elastic else None,
        "mbc_residual": model.residual.max_relative,
        "frame": "shaft frame x to psi=0, z up, rotation about +z" if hub_axes is None
                 else "component frame via hub_axes",
    }
    return Structure(M, C, K, dofs=dofs, Phi=Phi, coords=coords, Bf=B, inputs=controls,
                     input_units=["rad"] * n_c, symmetric=False, name=name, metadata=meta)


def hub_load_system(rotor: Structure, hub_node: str = "hub", name: str | None = None) -> System:
    """Rotor as a signal block: controls and prescribed hub motion in, hub loads out.

    The hub DOFs of ``rotor`` become inputs ``<dof>:disp``, ``<dof>:vel`` and
    ``<dof>:acc`` (every kept DOF), after the extra inputs (controls);
    outputs ``<dof>:force`` are the loads the rotor exerts on the hub
    (N, N m), ``F = Bf_h u - (M_hr r'' + C_hr r' + K_hr r + M_hh h'' + C_hh h' + K_hh h)``
    with the rotor coordinates ``r`` as states. This is the operator a
    comprehensive code samples (``H_x(jw)``, ``H_delta(jw)``).

    Raises
    ------
    ValidationError
        When ``rotor`` has no DOFs on ``hub_node`` or they are not lumped
        coordinates.
    """
    if not isinstance(rotor, Structure):
        raise ValidationError(f"hub_load_system: rotor must be a Structure, found "
                              f"{type(rotor).__name__}")
    hub = [i for i, d in enumerate(rotor.dofs) if d.rsplit(".", 1)[0] == hub_node]
    if not hub:
        raise unknown_name("hub node", hub_node, sorted({d.rsplit('.', 1)[0] for d in rotor.dofs}),
                           where=f"component {rotor.name!r}")
    h_idx = []
    for i in hub:
        row = rotor.Phi[i]
        nz = np.flatnonzero(row)
        if nz.size != 1 or row[nz[0]] != 1.0:
            raise ValidationError(f"hub_load_system: DOF {rotor.dofs[i]!r} of {rotor.name!r} "
                                  f"is not a lumped coordinate")
        h_idx.append(int(nz[0]))
    r_idx = [j for j in range(rotor.n_coords) if j not in h_idx]
    M, C, K, Bf = rotor.M, rotor.C, rotor.K, rotor.Bf
    rr, rh, hr, hh = (np.ix_(a, b) for a, b in ((r_idx, r_idx), (r_idx, h_idx),
                                                 (h_idx, r_idx), (h_idx, h_idx)))
    nr, nh, nc = len(r_idx), len(h_idx), Bf.shape[1]
    # rotor: M_rr r'' = -K_rr r - C_rr r' + [Bf_r, -K_rh, -C_rh, -M_rh] [u; h; h'; h'']
    G = np.hstack([Bf[r_idx], -K[rh], -C[rh], -M[rh]])
    sol = np.linalg.solve(M[rr], np.hstack([K[rr], C[rr], G]))
    MiK, MiC, MiG = sol[:, :nr], sol[:, nr:2 * nr], sol[:, 2 * nr:]
    A = np.block([[np.zeros((nr, nr)), np.eye(nr)], [-MiK, -MiC]])
    Bs = np.vstack([np.zeros((nr, MiG.shape[1])), MiG])
    # hub load: Bf_h u - M_hr r'' - C_hr r' - K_hr r - M_hh h'' - C_hh h' - K_hh h
    Cs = np.hstack([-K[hr] + M[hr] @ MiK, -C[hr] + M[hr] @ MiC])
    Ds = np.hstack([Bf[h_idx], -K[hh], -C[hh], -M[hh]]) - M[hr] @ MiG
    dof_names = [rotor.dofs[i] for i in hub]
    is_rot = [d.rsplit(".", 1)[1].startswith("r") for d in dof_names]
    inputs = list(rotor.inputs)
    units = list(rotor.input_units)
    for kind, (ut, ur) in (("disp", ("m", "rad")), ("vel", ("m/s", "rad/s")),
                           ("acc", ("m/s^2", "rad/s^2"))):
        inputs += [f"{d}:{kind}" for d in dof_names]
        units += [ur if r else ut for r in is_rot]
    states = [rotor.coords[j] for j in r_idx] + [f"{rotor.coords[j]}_dot" for j in r_idx]
    return System(A, Bs, Cs, Ds, inputs=inputs, outputs=[f"{d}:force" for d in dof_names],
                  states=states, input_units=units,
                  output_units=["N*m" if r else "N" for r in is_rot],
                  name=name or f"{rotor.name}_hub_loads",
                  metadata={"source": f"hub_load_system of {rotor.name!r}", "n_controls": nc,
                            "n_hub_dofs": nh})



def _psi_samples(n_blades: int, n_psi: int | None) -> np.ndarray:
    """The azimuths the rotor is averaged over: ``n_psi`` of them, default ``max(16, 4 N)``."""
    if n_psi is None:
        # exact for the hover integrands (harmonics <= N + 1) with the report unaliased
        # (n_psi > 2 (N + 1)); more samples only repeat the same mean at more cost
        n_psi = max(16, 4 * n_blades)
    if isinstance(n_psi, bool) or not isinstance(n_psi, (int, np.integer)) or n_psi < 4:
        raise ValidationError(f"average_multiblade: n_psi must be an integer >= 4, found {n_psi!r}")
    return 2.0 * np.pi * np.arange(n_psi) / n_psi


@functools.lru_cache(maxsize=32)
def _swashplate_samples(n_blades: int, n_psi: int, n_controls: int) -> np.ndarray:
    """:func:`swashplate_matrix` at the :func:`_psi_samples` azimuths, (n_psi, N, n_controls):
    the same for every build with these sizes (a rotor-speed rebuild reuses it); read-only."""
    psis = _psi_samples(n_blades, n_psi)
    swash = np.array([swashplate_matrix(n_blades, psi, n_controls) for psi in psis])
    swash.setflags(write=False)
    return swash


def _averaged_samples(blade, *, n_blades, omega, lock, cd0, lift_slope, delta3_deg, flap, lag,
                      n_controls, per_blade, n_psi):
    """The multiblade model averaged over the azimuth, every sample at once
    (:mod:`~masst.parts.rotor.azimuth_samples`); :func:`_averaged_per_azimuth` bit for bit."""
    from . import azimuth_samples as az
    from .blade import _ALL
    from .elastic_blade import ElasticBlade
    from .mbc import average_stacks

    psis = _psi_samples(n_blades, n_psi)
    psi_k = az.blade_azimuths(psis, n_blades).reshape(-1)
    if isinstance(blade, ElasticBlade):
        parts = az.elastic_blade_samples(blade, omega=omega, psi=psi_k, lock=lock, cd0=cd0,
                                         lift_slope=lift_slope, delta3_deg=delta3_deg, lag=lag)
    else:
        blade_dofs = [d for d, keep in (("beta", flap), ("zeta", lag)) if keep]
        if not blade_dofs:
            raise ValidationError("rotor: at least one of flap and lag must be modelled")
        dofs = blade_dofs + list(HUB_DOFS)
        tan_d3 = np.tan(np.deg2rad(delta3_deg)) if delta3_deg else 0.0
        parts = az.rigid_blade_samples(blade, omega=omega, psi=psi_k, lock=lock, cd0=cd0,
                                       lift_slope=lift_slope, tan_d3=tan_d3,
                                       idx=[_ALL.index(d) for d in dofs])
    M, C, K, B = az.rotor_samples(parts, n_blades=n_blades, per_blade=per_blade, n_hub=6)
    # per-blade pitch from the swashplate: fixed-frame inputs, periodic for N = 2
    B = np.matmul(B, _swashplate_samples(n_blades, psis.size, n_controls))
    stacks = az.multiblade_samples(M, C, K, B, n_blades=n_blades, omega=omega, psis=psis,
                                   n_per_blade=per_blade, n_fixed=6)
    return average_stacks(stacks, n_blades=n_blades, omega=omega)


def _averaged_per_azimuth(blade, *, n_blades, omega, lock, cd0, lift_slope, delta3_deg, flap,
                          lag, n_controls, per_blade, n_psi):
    """The multiblade model averaged over the azimuth, one azimuth at a time through the
    per-blade equations as stated (the reference :func:`_averaged_samples` reproduces)."""
    from .elastic_blade import ElasticBlade, elastic_rotor_rotating_frame

    def mats(psi):
        if isinstance(blade, ElasticBlade):
            M, C, K, B = elastic_rotor_rotating_frame(
                blade, n_blades=n_blades, omega=omega, psi=psi, lock=lock, cd0=cd0,
                lift_slope=lift_slope, delta3_deg=delta3_deg, lag=lag)
        else:
            M, C, K, B = rotor_rotating_frame(blade, n_blades=n_blades, omega=omega, psi=psi,
                                              lock=lock, cd0=cd0, lift_slope=lift_slope,
                                              delta3_deg=delta3_deg, flap=flap, lag=lag)
        return M, C, K, B @ swashplate_matrix(n_blades, psi, n_controls)

    cache: dict[float, tuple] = {}

    def part(i):
        def f(psi):
            if psi not in cache:
                cache[psi] = mats(psi)
            return cache[psi][i]
        return f

    return average_multiblade(part(0), part(1), part(2), n_blades=n_blades, omega=omega,
                              n_per_blade=per_blade, n_fixed=6, B=part(3), inputs_per_blade=0,
                              n_psi=_psi_samples(n_blades, n_psi).size)
