"""Typed results of frequency sweeps.

Glossary
--------
nf
    Number of frequencies.
p, m
    Numbers of outputs and inputs.
response
    Complex transfer values ``G(j 2 pi f)``, axes (output, input, frequency),
    shape (p, m, nf); a batch adds a leading system axis.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence

import numpy as np

from ..errors import DimensionError, ValidationError, unknown_name

__all__ = ["FrequencyResponse", "FrequencyResponseBatch"]


def _frozen(a, dtype) -> np.ndarray:
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


def _index(names: str | Sequence[str] | None, known: tuple[str, ...], kind: str,
           where: str) -> list[int]:
    if names is None:
        return list(range(len(known)))
    if isinstance(names, str):
        names = [names]
    lookup = {nm: i for i, nm in enumerate(known)}
    out = []
    for nm in names:
        if nm not in lookup:
            raise unknown_name(kind, nm, known, where=where)
        out.append(lookup[nm])
    return out


@dataclasses.dataclass(frozen=True)
class FrequencyResponse:
    """Frequency response of a named-signal system.

    Attributes
    ----------
    freq_hz : ndarray, shape (nf,)
        Frequencies in Hz, in the order they were requested.
    response : ndarray of complex, shape (p, m, nf)
        ``G(j 2 pi f)`` with axes (output, input, frequency); units
        ``output_units[i] / input_units[j]``.
    inputs, outputs : tuple of str
        Signal names along the input and output axes.
    input_units, output_units : tuple of str
        One unit per signal (``""`` unspecified).
    method : str
        Which algorithm ran and why, e.g. ``"eig (eigenvector condition
        3.1e+02 <= 1e+06)"``.
    system_name : str
        Name of the swept system.
    at_pole : ndarray of bool, shape (nf,)
        True where the frequency is (numerically) a pole of the system; the
        response there holds ``inf`` where it is unbounded (see
        :func:`masst.sweep.frequency_response`).

    Examples
    --------
    >>> import numpy as np
    >>> from masst.sweep import FrequencyResponse
    >>> fr = FrequencyResponse(np.array([1.0, 2.0]), np.ones((1, 1, 2)) * 1j, ("f",), ("a",),
    ...                        ("N",), ("m/s^2",), "example", "osc")
    >>> fr.get("a", "f")
    array([0.+1.j, 0.+1.j])
    >>> fr.phase_deg[0, 0]
    array([90., 90.])
    """

    freq_hz: np.ndarray
    response: np.ndarray
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    input_units: tuple[str, ...]
    output_units: tuple[str, ...]
    method: str
    system_name: str
    at_pole: np.ndarray | None = None

    def __post_init__(self):
        f = _frozen(self.freq_hz, float)
        r = _frozen(self.response, complex)
        names = {k: tuple(str(x) for x in getattr(self, k))
                 for k in ("inputs", "outputs", "input_units", "output_units")}
        if f.ndim != 1:
            raise DimensionError(f"FrequencyResponse: freq_hz must be 1-D, found shape {f.shape}")
        shape = (len(names["outputs"]), len(names["inputs"]), f.size)
        if r.shape != shape:
            raise DimensionError(f"FrequencyResponse: response has shape {r.shape} but should be "
                                 f"{shape} (outputs, inputs, frequencies)")
        for k, ref in (("input_units", "inputs"), ("output_units", "outputs")):
            if len(names[k]) != len(names[ref]):
                raise DimensionError(f"FrequencyResponse: {len(names[k])} {k} for "
                                     f"{len(names[ref])} {ref}")
        pole = np.zeros(f.size, bool) if self.at_pole is None else self.at_pole
        pole = _frozen(pole, bool)
        if pole.shape != f.shape:
            raise DimensionError(f"FrequencyResponse: at_pole has shape {pole.shape} but should "
                                 f"be {f.shape}")
        for k, v in (("freq_hz", f), ("response", r), ("at_pole", pole), *names.items()):
            object.__setattr__(self, k, v)
        object.__setattr__(self, "method", str(self.method))
        object.__setattr__(self, "system_name", str(self.system_name))

    # -- shape ------------------------------------------------------------------
    @property
    def n_freq(self) -> int:
        """Number of frequencies ``nf``."""
        return self.freq_hz.size

    @property
    def omega(self) -> np.ndarray:
        """Angular frequencies ``2 pi f`` in rad/s, (nf,)."""
        return 2.0 * np.pi * self.freq_hz

    # -- selection --------------------------------------------------------------
    def select(self, outputs: str | Sequence[str] | None = None,
               inputs: str | Sequence[str] | None = None) -> FrequencyResponse:
        """Sub-response with the named outputs and inputs, in the order given.

        Raises
        ------
        NameLookupError
            For a name that is not a signal of this response.
        """
        where = f"frequency response of {self.system_name!r}"
        oi = _index(outputs, self.outputs, "output", where)
        ii = _index(inputs, self.inputs, "input", where)
        return dataclasses.replace(
            self, response=self.response[np.ix_(oi, ii)],
            inputs=tuple(self.inputs[i] for i in ii), outputs=tuple(self.outputs[i] for i in oi),
            input_units=tuple(self.input_units[i] for i in ii),
            output_units=tuple(self.output_units[i] for i in oi))

    def get(self, output: str, input: str) -> np.ndarray:
        """One channel ``G_output,input(j 2 pi f)``, complex (nf,)."""
        outs, ins = self._positions
        o = outs.get(output) if isinstance(output, str) else None
        i = ins.get(input) if isinstance(input, str) else None
        if o is None or i is None:   # not a signal name: as select() finds it, or the error
            where = f"frequency response of {self.system_name!r}"
            o = _index(output, self.outputs, "output", where)[0]
            i = _index(input, self.inputs, "input", where)[0]
        return self.response[o, i]

    @functools.cached_property
    def _positions(self) -> tuple[dict, dict]:
        # the position of each output and input name, made once (the indices look up
        # dozens of channels per response), as _index finds it
        return ({nm: k for k, nm in enumerate(self.outputs)},
                {nm: k for k, nm in enumerate(self.inputs)})

    # -- derived quantities -----------------------------------------------------
    @property
    def magnitude(self) -> np.ndarray:
        """``|G|``, (p, m, nf), in ``output_unit / input_unit``."""
        return np.abs(self.response)

    @property
    def phase_deg(self) -> np.ndarray:
        """Phase in degrees in (-180, 180], (p, m, nf); see :meth:`phase`."""
        return self.phase()

    def phase(self, unwrap: bool = False, deg: bool = True) -> np.ndarray:
        """Phase of ``G``, (p, m, nf), in degrees (``deg=True``) or rad.

        ``unwrap=True`` removes the 360-degree jumps along the frequency axis
        (:func:`numpy.unwrap`, in the order of ``freq_hz``).
        """
        ph = np.angle(self.response)
        if unwrap:
            ph = np.unwrap(ph, axis=-1)
        return np.degrees(ph) if deg else ph

    # -- export -----------------------------------------------------------------
    def _columns(self) -> list[tuple[str, str, int, int]]:
        return [(o, i, a, b) for a, o in enumerate(self.outputs)
                for b, i in enumerate(self.inputs)]

    def to_dataframe(self):
        """pandas ``DataFrame``: index ``freq_hz``, columns (output, input), complex.

        Requires pandas (an optional dependency).
        """
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - pandas is in the test extras
            raise ImportError("FrequencyResponse.to_dataframe needs pandas "
                              "(pip install pandas)") from exc
        cols = self._columns()
        data = {(o, i): self.response[a, b] for o, i, a, b in cols}
        df = pd.DataFrame(data, index=pd.Index(self.freq_hz, name="freq_hz"))
        df.columns = pd.MultiIndex.from_tuples([(o, i) for o, i, _, _ in cols],
                                               names=["output", "input"])
        return df


@dataclasses.dataclass(frozen=True)
class FrequencyResponseBatch:
    """Frequency responses of several systems with the same signals.

    Attributes
    ----------
    freq_hz : ndarray, shape (nf,)
        Frequencies in Hz.
    response : ndarray of complex, shape (n_systems, p, m, nf)
        Axes (system, output, input, frequency).
    inputs, outputs, input_units, output_units : tuple of str
        As in :class:`FrequencyResponse`, shared by all systems.
    methods : tuple of str
        The algorithm used for each system.
    system_names : tuple of str
        Name of each system.
    at_pole : ndarray of bool, shape (n_systems, nf)
        As in :class:`FrequencyResponse`.

    Indexing ``batch[k]`` returns system k's :class:`FrequencyResponse`.
    """

    freq_hz: np.ndarray
    response: np.ndarray
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    input_units: tuple[str, ...]
    output_units: tuple[str, ...]
    methods: tuple[str, ...]
    system_names: tuple[str, ...]
    at_pole: np.ndarray | None = None

    def __post_init__(self):
        f = _frozen(self.freq_hz, float)
        r = _frozen(self.response, complex)
        ns = len(self.methods)
        shape = (ns, len(self.outputs), len(self.inputs), f.size)
        if r.shape != shape or len(self.system_names) != ns:
            raise DimensionError(f"FrequencyResponseBatch: response has shape {r.shape} for "
                                 f"{len(self.system_names)} names; expected {shape}")
        pole = np.zeros((ns, f.size), bool) if self.at_pole is None else self.at_pole
        object.__setattr__(self, "freq_hz", f)
        object.__setattr__(self, "response", r)
        object.__setattr__(self, "at_pole", _frozen(pole, bool))
        for k in ("inputs", "outputs", "input_units", "output_units", "methods",
                  "system_names"):
            object.__setattr__(self, k, tuple(str(x) for x in getattr(self, k)))

    def __len__(self) -> int:
        return len(self.system_names)

    def __getitem__(self, k: int) -> FrequencyResponse:
        if not isinstance(k, (int, np.integer)):
            raise ValidationError(f"index a FrequencyResponseBatch with an int, found {k!r}")
        if not -len(self) <= k < len(self):
            raise DimensionError(f"system index {k} out of range for a batch of {len(self)}")
        return FrequencyResponse(self.freq_hz, self.response[k], self.inputs, self.outputs,
                                 self.input_units, self.output_units, self.methods[k],
                                 self.system_names[k], self.at_pole[k])

    @property
    def magnitude(self) -> np.ndarray:
        """``|G|``, (n_systems, p, m, nf)."""
        return np.abs(self.response)
