"""The rotor sampled at every azimuth at once is the per-azimuth rotor, bit for bit."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import masst
from masst.errors import NonFiniteError, ValidationError
from masst.parts.rotor import Blade, articulated_rotor
from masst.parts.rotor import articulated as art
from masst.parts.rotor.elastic_blade import ElasticBlade, hinged_blade_modes, torsion_mode

OMEGA = 34.5


def _bitwise(a, b):
    for label in ("M", "C", "K", "B"):
        x, y = getattr(a, label), getattr(b, label)
        assert x.shape == y.shape and x.tobytes() == y.tobytes(), label
    for label in ("M", "C", "K", "B"):
        x, y = getattr(a.residual, label), getattr(b.residual, label)
        assert x.tobytes() == y.tobytes(), f"residual {label}"


def _elastic(torsion: bool, omega: float = OMEGA) -> ElasticBlade:
    blade = Blade.uniform(mass=40.0, radius=6.0, hinge_offset=0.25, c_lag=2000.0)
    m_l = 40.0 / 5.75
    modes = hinged_blade_modes(radius=6.0, hinge_offset=0.25, mass_per_length=m_l,
                               flap_stiffness=5e4, omega=omega, n_modes=3, damping=0.01)
    if torsion:
        modes.append(torsion_mode(radius=6.0, hinge_offset=0.25,
                                  freq_hz=4.5 * omega / (2 * np.pi),
                                  torsion_inertia_per_length=m_l * 0.01, damping=0.01))
    return ElasticBlade(blade, tuple(modes), m_l, omega, cg_offset=-0.01,
                        torsion_inertia_per_length=m_l * 0.01)


def _both(blade, **kw):
    return art._averaged_samples(blade, **kw), art._averaged_per_azimuth(blade, **kw)


@pytest.mark.parametrize("n_blades, lock, cd0, delta3, flap, lag, n_controls, n_psi", [
    (5, 8.3, 0.0, None, True, True, 3, None),
    (4, 8.3, 0.01, 20.0, True, True, 3, None),
    (3, 0.0, 0.0, None, True, False, 1, 24),
    (2, 6.0, 0.01, -15.0, False, True, 3, None),
    (2, 8.3, 0.0, 30.0, True, True, 1, 40),
])
def test_rigid_blades(n_blades, lock, cd0, delta3, flap, lag, n_controls, n_psi):
    blade = Blade.uniform(mass=40.0, radius=6.0, hinge_offset=0.25, c_lag=2000.0, k_flap=100.0)
    _bitwise(*_both(blade, n_blades=n_blades, omega=OMEGA, lock=lock, cd0=cd0,
                    lift_slope=2 * np.pi, delta3_deg=delta3, flap=flap, lag=lag,
                    n_controls=n_controls, per_blade=int(flap) + int(lag), n_psi=n_psi))


@pytest.mark.parametrize("n_blades, lock, cd0, delta3, lag, torsion", [
    (n, lock, cd0, d3, lag, t) for (n, lock, cd0, d3), (lag, t) in itertools.product(
        [(5, 8.3, 0.0, None), (3, 8.3, 0.01, 15.0), (2, 0.0, 0.0, None)],
        [(True, True), (False, False)])])
def test_elastic_blades(n_blades, lock, cd0, delta3, lag, torsion):
    eb = _elastic(torsion)
    _bitwise(*_both(eb, n_blades=n_blades, omega=OMEGA, lock=lock, cd0=cd0,
                    lift_slope=2 * np.pi, delta3_deg=delta3, flap=True, lag=lag, n_controls=3,
                    per_blade=len(eb.modes) + int(lag), n_psi=None))


def test_reference_helicopter_matches_the_per_azimuth_rotor(monkeypatch):
    """The built reference model, A B C D bitwise, with the rotor averaged per azimuth."""
    asm = masst.load_assembly(masst.assemblies_dir() / "reference_helicopter.yaml")
    fast = asm.build(rotor_speed="320 rpm")
    monkeypatch.setattr(art, "_averaged_samples", art._averaged_per_azimuth)
    slow = asm.build(rotor_speed="320 rpm")
    for label in "ABCD":
        assert getattr(fast, label).tobytes() == getattr(slow, label).tobytes(), label
    assert (fast.inputs, fast.outputs, fast.states) == (slow.inputs, slow.outputs, slow.states)


def test_errors_are_those_of_the_per_azimuth_rotor():
    blade = Blade.uniform(mass=40.0, radius=6.0, hinge_offset=0.25)
    with pytest.raises(ValidationError, match="at least one of flap and lag"):
        articulated_rotor(blade, n_blades=3, omega=OMEGA, flap=False, lag=False)
    with pytest.raises(ValidationError, match="n_psi must be an integer >= 4"):
        articulated_rotor(blade, n_blades=3, omega=OMEGA, n_psi=3)
    # a non-finite rotating-frame entry is named at its first azimuth, as per azimuth
    from masst.parts.rotor.azimuth_samples import multiblade_samples

    psis = 2 * np.pi * np.arange(8) / 8
    M = np.broadcast_to(np.eye(9), (8, 9, 9)).copy()
    M[3, 0, 0] = np.nan
    with pytest.raises(NonFiniteError, match="M has non-finite entries at psi = 2.35619 rad"):
        multiblade_samples(M, M, M, np.zeros((8, 9, 1)), n_blades=3, omega=OMEGA, psis=psis,
                           n_per_blade=1, n_fixed=6)


def _beam_element(L, EI, m, x_a, tension):
    """One Hermite flap element from ``x_a`` written out (the library builds the stack at
    once): bending, consistent mass, geometric stiffness of ``tension(x)`` (4-point Gauss)."""
    k = EI / L ** 3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L],
                                [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]])
    mm = m * L / 420 * np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L * L, 13 * L, -3 * L * L],
                                 [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L * L, -22 * L, 4 * L * L]])
    g, wq = np.polynomial.legendre.leggauss(4)
    kg = np.zeros((4, 4))
    for gi, wi in zip(g, wq, strict=True):
        s = 0.5 * (gi + 1)
        T = tension(x_a + s * L)
        dN = np.array([(-6 * s + 6 * s * s) / L, 1 - 4 * s + 3 * s * s,
                       (6 * s - 6 * s * s) / L, -2 * s + 3 * s * s])
        kg += 0.5 * wi * L * T * np.outer(dN, dN)
    return k + kg, mm


@pytest.mark.parametrize("hinge, radius, n_elements", [(0.25, 6.0, 24), (0.0, 7.3, 24),
                                                       (0.3, 5.1, 7)])
def test_beam_elements_at_once_are_the_element_one_at_a_time(hinge, radius, n_elements):
    from masst.parts.rotor.elastic_blade import _beam_elements

    m, EI, omega = 40.0 / (radius - hinge), 5e4, OMEGA
    xs = np.linspace(hinge, radius, n_elements + 1)

    def tension(x):
        return 0.5 * m * omega ** 2 * (radius ** 2 - x ** 2)

    k, mm = _beam_elements(xs, EI, m, tension)
    for i in range(n_elements):
        ke, me = _beam_element(xs[i + 1] - xs[i], EI, m, xs[i], tension)
        assert k[i].tobytes() == ke.tobytes() and mm[i].tobytes() == me.tobytes(), i


def test_speed_independent_samples_are_shared_and_read_only():
    from masst.parts.rotor.azimuth_samples import _transforms

    psis = art._psi_samples(5, None)
    a = art._swashplate_samples(5, psis.size, 3)
    assert a is art._swashplate_samples(5, psis.size, 3) and not a.flags.writeable
    for psi, row in zip(psis, a, strict=True):
        assert row.tobytes() == art.swashplate_matrix(5, psi, 3).tobytes()
    T = _transforms(5, psis, 5, 6)
    assert T is _transforms(5, psis.copy(), 5, 6) and not any(X.flags.writeable for X in T)
    # the rotor at two speeds from the shared pieces equals each speed built first
    blade = Blade.uniform(mass=40.0, radius=6.0, hinge_offset=0.25, c_lag=2000.0)
    first = articulated_rotor(blade, n_blades=5, omega=30.0, lock=8.3)
    articulated_rotor(blade, n_blades=5, omega=36.0, lock=8.3)
    again = articulated_rotor(blade, n_blades=5, omega=30.0, lock=8.3)
    assert all(getattr(first, X).tobytes() == getattr(again, X).tobytes() for X in "MCK")


@pytest.mark.parametrize("n_blades", [2, 3, 4, 5, 7])
def test_default_azimuth_count_averages_as_many_samples_do(n_blades):
    # the hover integrands hold harmonics up to N + 1: max(16, 4 N) samples give the
    # exact mean, as 64 (the former default) and 96 do, up to each mean's rounding
    from error_bounds import mbc_average_bound

    eb = _elastic(torsion=True)
    default = articulated_rotor(eb, n_blades=n_blades, omega=OMEGA, lock=8.3)
    for n_psi in (64, 96):
        many = articulated_rotor(eb, n_blades=n_blades, omega=OMEGA, lock=8.3, n_psi=n_psi)
        bound = mbc_average_bound(n_blades, max(16, 4 * n_blades)) + \
            mbc_average_bound(n_blades, n_psi)
        for label in ("M", "C", "K", "Bf"):
            a, b = getattr(default, label), getattr(many, label)
            assert np.abs(a - b).max() <= bound * np.abs(b).max(), (label, n_psi)
        # the periodic terms of two blades are seen alike (time invariant otherwise)
        r, r_many = default.metadata["mbc_residual"], many.metadata["mbc_residual"]
        if n_blades == 2:
            assert abs(r - r_many) <= bound * r_many
        else:
            assert max(r, r_many) <= mbc_average_bound(n_blades, n_psi)
