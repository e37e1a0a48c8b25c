"""Tests of masst.indices.harmonics (indices for a load spectrum at rotor harmonics)."""

import numpy as np
import pytest
from error_bounds import EPS, sum_bound

from masst.errors import DimensionError, NonFiniteError, ValidationError
from masst.indices import (
    WeightBounds,
    apply_load_spectrum,
    gvi,
    harmonic_gvi,
    load_harmonics,
    save_harmonics,
    weighting,
)
from masst.io.tables import csv_mark

RNG = np.random.default_rng(5)
ROTOR_HZ = 5.0
H = np.array([1, 5, 10])


def ph(*shape):
    return RNG.normal(size=shape) + 1j * RNG.normal(size=shape)


SIG = dict(seat_z=ph(3), hand_col=ph(3, 3), hand_cyc=ph(3, 3), eye_z=ph(3), foot=ph(2, 3))


def test_apply_load_spectrum_equals_explicit_sum():
    resp, loads = ph(4, 2, 3), ph(2, 3)
    ref = np.array([[sum(resp[o, j, k] * loads[j, k] for j in range(2)) for k in range(3)]
                    for o in range(4)])
    # (two complex products and a sum: 4 eps of the sum of the terms' moduli)
    scale = np.einsum("ojk,jk->ok", np.abs(resp), np.abs(loads))
    np.testing.assert_array_less(np.abs(apply_load_spectrum(resp, loads) - ref),
                                 4 * EPS * scale + 1e-300)
    with pytest.raises(DimensionError, match=r"\(n_outputs, n_inputs, nh\)"):
        apply_load_spectrum(resp, ph(3, 3))
    with pytest.raises(NonFiniteError, match="non-finite"):
        apply_load_spectrum(resp, np.full((2, 3), np.nan))


def test_per_harmonic_equals_gvi_at_harmonic_frequencies():
    r = harmonic_gvi(ROTOR_HZ, H, **SIG)
    ref = gvi(H * ROTOR_HZ, **SIG)
    np.testing.assert_array_equal(r.per_harmonic.freq_hz, [5.0, 25.0, 50.0])
    np.testing.assert_array_equal(r.per_harmonic.gvi, ref.gvi)
    np.testing.assert_array_equal(r.harmonics, H)


def test_combination_is_rss_of_subindices():
    b = WeightBounds.around(0.25, 0.1)
    r = harmonic_gvi(ROTOR_HZ, H, **SIG, bounds=b)
    per, c = r.per_harmonic, r.combined
    # definition in the module notes: RSS per sub-index, then the GVI of those
    rss = np.sqrt(np.sum(per.subindices ** 2, axis=1))
    # (root of 3 squares and a 4-term mean: 8 eps)
    np.testing.assert_allclose(c.subindices[:, 0], rss, rtol=8 * EPS)
    assert c.gvi[0] == pytest.approx(rss.mean(), rel=8 * EPS)
    assert c.gvi_max[0] == rss.max() and c.max_by[0] == ["cvi", "hvi", "vvi", "fvi"][
        int(np.argmax(rss))]
    assert c.gvi_min[0] <= c.bounded.lower[0] <= c.bounded.upper[0] <= c.gvi_max[0]
    # Minkowski: the combined GVI is never below the RSS of the per-harmonic GVI
    assert c.gvi[0] >= np.sqrt(np.sum(per.gvi ** 2)) * (1 - 16 * EPS)
    assert np.isnan(c.freq_hz[0])
    # one harmonic: combining changes nothing
    one = harmonic_gvi(ROTOR_HZ, [5], **{k: np.asarray(v)[..., 1:2] for k, v in SIG.items()})
    np.testing.assert_allclose(one.combined.subindices, one.per_harmonic.subindices,
                               rtol=2 * EPS)   # sqrt(x^2) = |x| to two roundings


def test_rms_combination_equals_time_domain_rms():
    # reference: the weighted multi-tone seat signal sampled over one rotor revolution;
    # its RMS is the combined CVI in the rms convention (Parseval for orthogonal tones)
    az = SIG["seat_z"]
    r = harmonic_gvi(ROTOR_HZ, H, **SIG, weights=(1, 0, 0, 0), convention="rms")
    t = np.arange(4096) / 4096 / ROTOR_HZ
    w = weighting("Wk", H * ROTOR_HZ)
    signal = sum(np.real(w[k] * az[k] * np.exp(2j * np.pi * H[k] * ROTOR_HZ * t))
                 for k in range(H.size))
    # (Parseval is exact for these tones on 4096 samples per revolution; rounding: the
    # samples' few eps and numpy's pairwise mean of 4096 squares)
    assert r.combined.cvi[0] == pytest.approx(np.sqrt(np.mean(signal ** 2)),
                                              rel=sum_bound(4096) + 32 * EPS)
    assert r.combined.gvi[0] == r.combined.cvi[0]


def test_csv_export(tmp_path):
    r = harmonic_gvi(ROTOR_HZ, H, **SIG, bounds=WeightBounds.around(0.25, 0.1))
    lines = save_harmonics(r, tmp_path / "harm.csv").read_text().splitlines()
    assert lines[0] == csv_mark("harmonics")
    assert lines[1].startswith("# GVI at rotor harmonics")
    assert lines[-1].startswith("rss,nan,")
    assert sum(1 for ln in lines if not ln.startswith("#")) == 1 + H.size + 1


def test_hdf5_round_trip_is_exact(tmp_path):
    r = harmonic_gvi(ROTOR_HZ, H, **SIG, bounds=WeightBounds.around(0.25, 0.1))
    back = load_harmonics(save_harmonics(r, tmp_path / "harm.h5"))
    assert back.rotor_hz == r.rotor_hz and back.harmonics.tolist() == r.harmonics.tolist()
    for part in ("per_harmonic", "combined"):
        a, b = getattr(back, part), getattr(r, part)
        for name in b.quantity_names():
            assert a.get(name).tobytes() == b.get(name).tobytes(), (part, name)
        assert a.freq_hz.tobytes() == b.freq_hz.tobytes()  # NaN of the combined entry kept
        assert (a.weights, a.bounded.bounds, a.max_by.tolist()) == \
            (b.weights, b.bounded.bounds, b.max_by.tolist())


@pytest.mark.parametrize("harmonics, match", [
    ([1.5, 2], "must be integers"),
    ([0, 1], "distinct positive"),
    ([2, 2], "distinct positive"),
    ([], "non-empty"),
])
def test_harmonic_errors(harmonics, match):
    with pytest.raises((ValidationError, DimensionError), match=match):
        harmonic_gvi(ROTOR_HZ, harmonics, **SIG)


def test_rotor_speed_error():
    with pytest.raises(ValidationError, match="rotor speed in rev/s"):
        harmonic_gvi(0.0, H, **SIG)
