"""Tests of masst.indices.response (GVI from a frequency-response object)."""

import numpy as np
import pytest
from error_bounds import EPS

from masst import Structure
from masst.errors import (
    DimensionError,
    NameLookupError,
    OutOfRangeError,
    UnitError,
    ValidationError,
)
from masst.indices import (
    GVISignals,
    apply_load_spectrum,
    gvi,
    gvi_from_response,
    harmonic_gvi,
    harmonic_gvi_from_response,
)

Z_ONLY = GVISignals(hand_col="hand_col_az", hand_cyc="hand_cyc_az", foot="foot_az")


def cockpit_system():
    """Six-DOF vertical chain: floor on a spring, seat, cushion, head, hand, foot (SI)."""
    dofs = ["floor.z", "seat.z", "cushion.z", "head.z", "hand.z", "foot.z"]
    m = np.array([800.0, 13.5, 1.0, 6.0, 2.0, 1.0])
    links = [(None, 0, 4e6, 2e3), (0, 1, 22.6e3, 750.0), (1, 2, 37.7e3, 159.0),
             (2, 3, 8e4, 600.0), (3, 4, 3e4, 150.0), (0, 5, 5.14e4, 400.0)]
    K, C = np.zeros((6, 6)), np.zeros((6, 6))
    for i, j, k, c in links:
        for X, v in ((K, k), (C, c)):
            X[j, j] += v
            if i is not None:
                X[i, i] += v
                X[i, j] -= v
                X[j, i] -= v
    st = Structure(np.diag(m), C, K, dofs=dofs, name="cockpit")
    outputs = {"seat_az": "cushion.z:acc", "eye_az": "head.z:acc", "hand_col_az": "hand.z:acc",
               "hand_cyc_az": "seat.z:acc", "foot_az": "foot.z:acc"}
    return st.to_system(inputs=["floor.z:force"], outputs=outputs).rename(
        inputs={"floor.z:force": "hub_fz"})


class LoopResponse:
    """Frequency response by a loop of dense solves (System.evaluate), the reference."""

    def __init__(self, system, freq_hz):
        self.freq_hz = np.asarray(freq_hz, dtype=float)
        self.outputs, self.inputs = system.outputs, system.inputs
        self.output_units, self.input_units = system.output_units, system.input_units
        self.response = np.stack([system.evaluate(2j * np.pi * f) for f in self.freq_hz],
                                 axis=-1)


class GetOnly:
    """Duck type with only freq_hz and get(output, input)."""

    def __init__(self, fr):
        self._fr, self.freq_hz = fr, fr.freq_hz

    def get(self, output, input):
        return self._fr.response[self._fr.outputs.index(output), self._fr.inputs.index(input)]


SYS = cockpit_system()
F = np.linspace(1.0, 30.0, 30)
FR = LoopResponse(SYS, F)


def arrays(fr, names=("seat_az", "hand_col_az", "hand_cyc_az", "eye_az", "foot_az")):
    return [fr.response[fr.outputs.index(n), 0] for n in names]


def test_matches_array_api_for_both_duck_types():
    sz, hc, hy, ez, ft = arrays(FR)
    ref = gvi(F, seat_z=sz, hand_col=hc, hand_cyc=hy, eye_z=ez, foot=ft)
    for fr in (FR, GetOnly(FR)):
        r = gvi_from_response(fr, Z_ONLY)
        np.testing.assert_array_equal(r.subindices, ref.subindices)
    r = gvi_from_response(FR, Z_ONLY)
    assert r.units == "m/s^2/N"                     # output unit per input unit
    assert gvi_from_response(GetOnly(FR), Z_ONLY).units == ""   # no units carried


def test_plausible_physics_of_the_chain():
    r = gvi_from_response(FR, Z_ONLY)
    # the 4e6 N/m floor spring under the 824.5 kg total makes an 11.1 Hz airframe-like mode
    # (closed form sqrt(k/m)); the CVI peaks there. At resonance the floor acceleration per
    # newton is about w/c = 69.7/2000 = 0.035 m/s^2/N; the seat, above its own ~6 Hz
    # resonance, transmits less, and |Wk| < 1 at 11 Hz: so 1e-3 < CVI < 0.035
    fn = np.sqrt(4e6 / 824.5) / (2 * np.pi)
    assert abs(r.freq_hz[np.argmax(r.cvi)] - fn) <= 0.5
    assert 1e-3 < r.cvi.max() < 0.035


def test_multi_axis_signals_and_names():
    sig = GVISignals.multi_axis(hand_col="hand_col_az", hand_cyc="hand_cyc_az",
                                foot="foot_az", seat_x="eye_az", seat_y="foot_az")
    r = gvi_from_response(FR, sig)
    assert r.multi_axis_cvi
    assert sig.outputs()[0] == "seat_az" and len(sig.outputs()) == 7


def test_harmonic_loads_from_response_equal_manual_phasor_sum():
    rotor = 5.0
    grid = np.array([4.0, 5.0, 10.0, 25.0, 27.0])
    two_in = SYS.replace(B=np.hstack([SYS.B, 0.5 * SYS.B]), D=np.hstack([SYS.D, 0.5 * SYS.D]),
                         inputs=["hub_fz", "hub_fz2"], input_units=["N", "N"])
    fr = LoopResponse(two_in, grid)
    loads = {"hub_fz": [100.0, 20j, 5.0], "hub_fz2": [50.0, 10.0, -10.0]}
    r = harmonic_gvi_from_response(fr, rotor, loads, [1, 2, 5], Z_ONLY)
    # reference: pick k Omega columns and sum the inputs' phasors by hand
    cols = [1, 2, 3]
    resp = fr.response[:, :, cols]
    acc = apply_load_spectrum(resp, np.array([loads["hub_fz"], loads["hub_fz2"]]))
    o = list(fr.outputs).index
    ref = harmonic_gvi(rotor, [1, 2, 5], seat_z=acc[o("seat_az")], hand_col=acc[o("hand_col_az")],
                       hand_cyc=acc[o("hand_cyc_az")], eye_z=acc[o("eye_az")],
                       foot=acc[o("foot_az")])
    # (the same phasor sums, possibly in another order: norms of 3 terms and 4-term means)
    np.testing.assert_allclose(r.per_harmonic.subindices, ref.per_harmonic.subindices,
                               rtol=16 * EPS)
    np.testing.assert_allclose(r.combined.gvi, ref.combined.gvi, rtol=32 * EPS)
    assert r.per_harmonic.units == "m/s^2"
    with pytest.raises(OutOfRangeError, match="harmonic 3"):
        harmonic_gvi_from_response(fr, rotor, loads, [1, 3, 5], Z_ONLY)
    with pytest.raises(DimensionError, match="one amplitude per harmonic"):
        harmonic_gvi_from_response(fr, rotor, {"hub_fz": [1.0, 2.0]}, [1, 2, 5], Z_ONLY)
    with pytest.raises(ValidationError, match="non-empty mapping"):
        harmonic_gvi_from_response(fr, rotor, {}, [1, 2, 5], Z_ONLY)
    with pytest.raises(NameLookupError, match="did you mean 'hub_fz'"):
        harmonic_gvi_from_response(fr, rotor, {"hub_f": [1, 1, 1]}, [1, 2, 5], Z_ONLY)


def test_real_sweep_when_available():
    sweep = pytest.importorskip("masst.sweep")
    if not hasattr(sweep, "frequency_response"):
        pytest.skip("masst.sweep.frequency_response not written yet")
    fr = sweep.frequency_response(SYS, F)
    np.testing.assert_allclose(gvi_from_response(fr, Z_ONLY).gvi,
                               gvi_from_response(FR, Z_ONLY).gvi, rtol=1e-9)


def test_errors():
    with pytest.raises(NameLookupError, match="did you mean 'seat_az'"):
        gvi_from_response(FR, GVISignals(seat_z="seat_ax", hand_col="hand_col_az",
                                         hand_cyc="hand_cyc_az", foot="foot_az"))
    with pytest.raises(NameLookupError, match="unknown input 'hub_fx'"):
        gvi_from_response(FR, Z_ONLY, input="hub_fx")
    mixed = LoopResponse(SYS.replace(output_units=["g", "m/s^2", "m/s^2", "m/s^2", "m/s^2"]), F)
    with pytest.raises(UnitError, match="different units"):
        gvi_from_response(mixed, Z_ONLY)
    with pytest.raises(ValidationError, match="neither get"):
        gvi_from_response(type("X", (), {"freq_hz": F, "outputs": SYS.outputs,
                                         "inputs": SYS.inputs})(), Z_ONLY)
    with pytest.raises(ValidationError, match="must be a GVISignals"):
        gvi_from_response(FR, {"seat_z": "seat_az"})
    with pytest.raises(ValidationError, match="both seat_x and seat_y"):
        GVISignals(seat_x="seat_ax")
    with pytest.raises(ValidationError, match="expected one output name"):
        GVISignals(seat_z=("a", "b"))
    with pytest.raises(ValidationError, match="at most 3"):
        GVISignals(foot=("a", "b", "c", "d"))
    assert GVISignals(eye_z=None).eye_z is None  # allowed; gvi() then needs cV = 0
    with pytest.raises(ValidationError, match="expected output names"):
        GVISignals(hand_col=("a", 3))
