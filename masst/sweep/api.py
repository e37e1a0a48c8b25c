"""Public sweep functions: one system, a batch of systems.

Glossary
--------
freq_hz
    Frequencies in Hz, (nf,); ``s = j 2 pi f``.
response
    ``C (sI - A)^-1 B + D``, axes (output, input, frequency).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.structure import Structure
from ..core.system import System
from ..errors import DimensionError, ValidationError
from .plan import check_freq, prepare
from .result import FrequencyResponse, FrequencyResponseBatch

__all__ = ["frequency_response", "frequency_response_batch"]


def frequency_response(system: System | Structure, freq_hz, inputs: Sequence[str] | None = None,
                       outputs=None, method: str = "auto",
                       at_pole: str = "inf") -> FrequencyResponse:
    """Frequency response ``G(j 2 pi f) = C (j 2 pi f I - A)^-1 B + D``.

    Parameters
    ----------
    system : System or Structure
        The model. A :class:`masst.Structure` is swept on its ``M, C, K`` by
        :func:`masst.sweep.frequency_response_structure` (signal names as in
        :meth:`Structure.to_system`).
    freq_hz : array_like, shape (nf,)
        Finite, non-negative frequencies in Hz, any order.
    inputs, outputs : sequence of str, optional
        Signals to keep, in this order (default all).
    method : {"auto", "eig", "schur", "hessenberg", "modal2", "direct"}
        Algorithm; ``"auto"`` chooses per model (see :func:`masst.sweep.prepare`;
        it may also pick ``"eig+schur"``) and the result's ``method`` says which
        ran and why. ``"direct"``: an LU of ``sI - A`` per frequency (one to three
        frequencies).
    at_pole : {"inf", "raise"}
        Behaviour at a frequency where ``sI - A`` is singular (0 Hz with
        rigid-body modes or integrators): ``inf`` entries flagged in
        ``at_pole``, or a ``ValidationError``.

    Returns
    -------
    FrequencyResponse
        ``response`` complex (p, m, nf), axes (output, input, frequency).

    Raises
    ------
    NonFiniteError
        Non-finite frequencies.
    ValidationError
        Negative frequencies, unknown method, a pole hit with ``at_pole="raise"``.
    NameLookupError
        Unknown signal names (with suggestions).

    Notes
    -----
    The paths, their costs per frequency and the accuracy they keep are in
    ``docs/sweep.md``. In short: a pole-residue sum ``sum_k R_k / (s - lambda_k)``
    (O(n p m)) when the eigenvectors are well conditioned, the same with
    clustered eigenvalues (rigid-body modes) split off into a small Schur
    block, a real Schur back substitution (O(n^2 m)) otherwise, a Hessenberg
    LU (O(n^2 min(p, m))) when
    there are few frequencies, and decoupled second-order modes when the
    model keeps the structure of ``M q'' + C q' + K q`` with modal damping.
    Kernels are compiled with numba and run in parallel over frequencies.

    Examples
    --------
    A 1-DOF oscillator (k = 400 N/m, c = 2 N s/m, m = 1 kg), displacement per force:

    >>> import numpy as np
    >>> from masst import System
    >>> from masst.sweep import frequency_response
    >>> osc = System([[0, 1], [-400.0, -2.0]], [[0], [1]], [[1, 0], [-400, -2]], [[0], [1]],
    ...              inputs=["f"], outputs=["x", "acc"], name="osc")
    >>> fr = frequency_response(osc, [0.0, 10 / np.pi], outputs=["x"])
    >>> fr.response.shape
    (1, 1, 2)
    >>> g = fr.get("x", "f") * 400          # 1 at 0 Hz, 1 / (2j * 0.05) at resonance
    >>> [complex(round(v.real, 9), round(v.imag, 9)) for v in g]
    [(1+0j), -10j]
    """
    if isinstance(system, Structure):
        from .structure import frequency_response_structure

        return frequency_response_structure(system, freq_hz, inputs=inputs, outputs=outputs,
                                            method=method, at_pole=at_pole)
    if not isinstance(system, System):
        raise ValidationError(f"frequency_response needs a masst.System or Structure, found "
                              f"{type(system).__name__}")
    f = check_freq(freq_hz, system.name)
    plan = prepare(system, method, inputs=inputs, outputs=outputs, n_freq=f.size)
    return plan.evaluate(f, at_pole=at_pole)


def frequency_response_batch(systems: Sequence[System], freq_hz, inputs=None, outputs=None,
                             method: str = "auto", at_pole: str = "inf") -> FrequencyResponseBatch:
    """Frequency responses of many systems with the same signals (trim points, variants).

    Each system is decomposed and swept on its own (the algorithm is chosen
    per system); the results are stacked along a leading axis.

    Parameters
    ----------
    systems : sequence of System
        At least one; after selecting ``inputs``/``outputs`` all must have the
        same input and output names (the state counts may differ).
    freq_hz, inputs, outputs, method, at_pole
        As for :func:`frequency_response`.

    Returns
    -------
    FrequencyResponseBatch
        ``response`` complex (n_systems, p, m, nf).

    Raises
    ------
    ValidationError
        An empty sequence, or systems whose signal names differ.

    Examples
    --------
    >>> from masst import System
    >>> from masst.sweep import frequency_response_batch
    >>> lags = [System([[-a]], [[a]], [[1.0]], [[0.0]], inputs=["u"], outputs=["y"],
    ...                name=f"lag{i}") for i, a in enumerate([1.0, 2.0])]
    >>> b = frequency_response_batch(lags, [0.0, 1.0])
    >>> b.response.shape, b.system_names
    ((2, 1, 1, 2), ('lag0', 'lag1'))
    """
    systems = list(systems)
    if not systems:
        raise ValidationError("frequency_response_batch: no systems given")
    for k, sys in enumerate(systems):
        if not isinstance(sys, System):
            raise ValidationError(f"frequency_response_batch: item {k} is a "
                                  f"{type(sys).__name__}, not a masst.System")
    f = check_freq(freq_hz, systems[0].name)
    results = []
    for k, sys in enumerate(systems):
        fr = frequency_response(sys, f, inputs=inputs, outputs=outputs, method=method,
                                at_pole=at_pole)
        if results and (fr.inputs != results[0].inputs or fr.outputs != results[0].outputs):
            raise DimensionError(
                f"frequency_response_batch: system {k} ({sys.name!r}) has inputs {fr.inputs} "
                f"and outputs {fr.outputs}; system 0 has {results[0].inputs} and "
                f"{results[0].outputs}")
        results.append(fr)
    first = results[0]
    return FrequencyResponseBatch(
        f, np.stack([r.response for r in results]), first.inputs, first.outputs,
        first.input_units, first.output_units, tuple(r.method for r in results),
        tuple(r.system_name for r in results), np.stack([r.at_pole for r in results]))
