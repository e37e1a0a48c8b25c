"""GVI from time histories against the frequency-domain GVI (Parseval)."""

from __future__ import annotations

import error_bounds as eb
import numpy as np
import pytest

import masst
from masst.errors import NameLookupError, ValidationError
from masst.indices import GVISignals, gvi, gvi_from_time
from masst.timedomain import harmonic_initial_state, harmonic_load, hub_load_harmonics


@pytest.fixture(scope="module")
def reference():
    asm = masst.load_assembly(masst.assemblies_dir() / "reference_helicopter.yaml")
    return asm, asm.build()


def _steady_tone(model, f, F, fs, n):
    """Simulated steady response to f(t) = Re(F e^{j 2 pi f t}) on hub_fz, started from the
    particular solution x0 = Re((j w I - A)^-1 B F)."""
    t = np.arange(n) / fs
    x0 = harmonic_initial_state(model, f, [1], {"hub_fz": [F]})
    return masst.simulate(model, t, {"hub_fz": harmonic_load(t, f, [1], [F])}, x0=x0)


def test_tonal_nbrev_response_gives_the_frequency_domain_gvi(reference):
    asm, model = reference
    rotor_hz, harmonics, loads = hub_load_harmonics(asm)
    f = 5 * rotor_hz                                      # N_b/rev, 27.5 Hz
    F = 2000.0 * np.exp(0.4j)
    fs = 4096 * f                                         # whole cycles, (pi f/fs)^2/3 = 2e-7
    rec = _steady_tone(model, f, F, fs, 4 * 4096)
    spec = asm.analysis.gvi
    weights = (0.25, 0.25, 0.25, 0.25)
    fr = masst.frequency_response(model, [f], inputs=["hub_fz"])
    sig = GVISignals()

    def ph(names):
        rows = [fr.get(n, "hub_fz") * F for n in names]
        return rows[0] if len(rows) == 1 else np.vstack(rows)

    ref = gvi([f], seat_z=ph(sig.seat_z), hand_col=ph(sig.hand_col), hand_cyc=ph(sig.hand_cyc),
              eye_z=ph(sig.eye_z), foot=ph(sig.foot), weights=weights, c_col=spec.c_col)
    for route in ("fft", "time"):
        got = gvi_from_time(rec, signals=sig, weights=weights, c_col=spec.c_col, route=route,
                            initial="periodic")
        # empirical 1e-6 (not derived): the simulated record's first-order-hold and the time
        # route's discretisation, (pi f / fs)^2 / 3 = 2e-7, plus the start-up transient
        np.testing.assert_allclose(got.subindices[:, 0], ref.subindices[:, 0], rtol=1e-6)
        assert got.gvi[0] == pytest.approx(ref.gvi[0], rel=1e-6)
    rms = gvi_from_time(rec, signals=sig, weights=weights, convention="rms", route="fft",
                        initial="periodic")
    assert rms.gvi[0] == pytest.approx(ref.gvi[0] / np.sqrt(2), rel=1e-6)


def _fft_route_bound(x, fs, sample_error, names=("Wk", "Wh", "Weye")):
    """Relative bound of a_w by the FFT route on whole cycles of tones (Parseval, no leakage):
    the filter's rounding over sqrt(n) (Higham 2002, Thm 24.2) and the samples' own rounding,
    both carried by the largest |W| of the weightings used, over the smallest a_w; the mean
    square's sum; a sub-index's few products and roots (32 eps)."""
    from masst.indices import weighted_rms, weighting

    n = x.size
    h_max = max(float(np.abs(weighting(w, np.fft.rfftfreq(n, 1.0 / fs))).max()) for w in names)
    a_min = min(weighted_rms(x, fs, w, route="fft", initial="periodic") for w in names)
    return ((eb.fft_filter_bound(x, h_max) / np.sqrt(n) + h_max * sample_error) / a_min
            + eb.sum_bound(n) + 32 * eb.EPS)


def test_two_harmonics_match_the_harmonic_gvi_rss():
    # CVI, VVI, FVI of a two-tone record: the RSS over harmonics (tones orthogonal)
    from masst.indices import harmonic_gvi

    rotor_hz, fs = 5.0, 5.0 * 512
    t = np.arange(512 * 4) / fs
    a5, a10 = 1.5 * np.exp(0.2j), 0.4 * np.exp(-1.1j)
    x = harmonic_load(t, rotor_hz, [5, 10], [a5, a10])
    rec = {n: x for n in ("seat_az", "hand_col_az", "hand_cyc_az", "eye_az", "foot_az")}
    sig = GVISignals(hand_col="hand_col_az", hand_cyc="hand_cyc_az", foot="foot_az")
    got = gvi_from_time(rec, fs, sig, route="fft", initial="periodic")
    ph = np.array([a5, a10])
    ref = harmonic_gvi(rotor_hz, [5, 10], seat_z=ph, hand_col=ph, hand_cyc=ph, eye_z=ph,
                       foot=ph).combined
    # the tones' samples: phase 2 pi k f t to (8 eps |2 pi f t| + 8 eps) each (harmonic_load)
    sample_error = sum(abs(a) * 8 * eb.EPS * (1 + 2 * np.pi * k * rotor_hz * t[-1])
                       for k, a in ((5, a5), (10, a10)))
    rel = _fft_route_bound(x, fs, sample_error)
    eb.assert_within(got.subindices[:, 0], ref.subindices[:, 0],
                     rel * np.abs(ref.subindices[:, 0]), "two-tone sub-indices")


def test_gvi_from_time_errors():
    rec = {"seat_az": np.zeros(64)}
    with pytest.raises(ValidationError, match="give fs"):
        gvi_from_time(rec)
    with pytest.raises(NameLookupError, match="hand_col_ax"):
        gvi_from_time(rec, 1024.0, route="fft")
    with pytest.raises(ValidationError, match="sum to 1"):
        gvi_from_time(rec, 1024.0, c_col=0.7, c_cyc=0.7)


def test_relative_vvi_and_foot_factors_follow_the_frequency_domain_forms():
    from masst.indices.subindices import FEET_DIRECTION_FACTORS

    fs, f = 2048.0, 16.0
    t = np.arange(4096) / fs

    def tone(a):
        return (a * np.exp(2j * np.pi * f * t)).real

    ph = {"seat_az": 1.0, "hand_col_az": 0.5, "hand_cyc_az": 0.2, "eye_az": 1.0 + 0.5j,
          "display_az": 0.3, "foot_ax": 0.4, "foot_ay": 0.1j, "foot_az": 1.2}
    rec = {n: tone(a) for n, a in ph.items()}
    sig = GVISignals(hand_col="hand_col_az", hand_cyc="hand_cyc_az", display_z="display_az")
    got = gvi_from_time(rec, fs, sig, route="fft", initial="periodic",
                        foot_factors=FEET_DIRECTION_FACTORS)
    ref = gvi([f], seat_z=[ph["seat_az"]], hand_col=[ph["hand_col_az"]],
              hand_cyc=[ph["hand_cyc_az"]], eye_z=[ph["eye_az"] - ph["display_az"]],
              foot=[[ph["foot_ax"]], [ph["foot_ay"]], [ph["foot_az"]]],
              foot_factors=FEET_DIRECTION_FACTORS)
    # each channel a tone of its own amplitude: the relative bound of the smallest one
    # (the sample phase 2 pi f t to 8 eps (1 + 2 pi f t_max))
    sample_error = 8 * eb.EPS * (1 + 2 * np.pi * f * t[-1])
    rel = max(_fft_route_bound(x, fs, abs(ph[n]) * sample_error) for n, x in rec.items())
    eb.assert_within(got.subindices[:, 0], ref.subindices[:, 0],
                     rel * np.abs(ref.subindices[:, 0]), "relative VVI and feet factors")
    with pytest.raises(ValidationError, match="three foot components"):
        gvi_from_time(rec, fs, GVISignals(hand_col="hand_col_az", hand_cyc="hand_cyc_az",
                                          foot="foot_az"),
                      route="fft", foot_factors=FEET_DIRECTION_FACTORS)
