"""Signal interconnection of named blocks, with exact solution of feedthrough loops.

Glossary
--------
blocks
    The systems being connected, stacked block-diagonally:
    ``x' = A x + B u``, ``y = C x + D u`` with ``u`` all block inputs and ``y``
    all block outputs.
E, F
    Connection matrices: ``u = E y + F w`` (``w`` the external inputs).
S
    Selection of external outputs: ``z = S_y y + S_u u``.

With feedthrough (acceleration outputs, pilot blocks driven by accelerations)
the connections form algebraic loops. They are solved in closed form:
``(I - D E) y = C x + D F w`` has a unique solution when ``I - D E`` is
nonsingular, giving

``A_cl = A + B E Q C``, ``B_cl = B F + B E Q D F``, with ``Q = (I - D E)^-1``.

When ``I - D E`` is singular the loop is ill-posed and the signals of the
singular direction are named in the :class:`~masst.errors.AlgebraicLoopError`.
"""

from __future__ import annotations

import threading
import warnings
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import (
    AlgebraicLoopError,
    ConnectionSpecError,
    DuplicateNameError,
    UnitError,
    ValidationError,
    unknown_name,
)
from ._blocks import block_diag
from .structure import Structure
from .system import System, owned_metadata

__all__ = ["interconnect", "append", "series", "feedback", "InterconnectReport"]


@dataclass(frozen=True)
class InterconnectReport:
    """What :func:`interconnect` left open (also stored in the result's metadata).

    Attributes
    ----------
    unconnected_inputs : tuple of str
        Block inputs driven by neither a connection nor an external input
        (held at zero).
    unused_outputs : tuple of str
        Block outputs that feed no connection and are no external output.
    loop_condition : float
        Condition number (1-norm, LAPACK estimate) of ``I - D E`` on the block
        outputs that feed block inputs (the loop equations); 1 when there is no
        feedthrough loop.
    """

    unconnected_inputs: tuple[str, ...]
    unused_outputs: tuple[str, ...]
    loop_condition: float


def _as_system(block) -> System:
    if isinstance(block, System):
        return block
    if isinstance(block, Structure):
        ins, outs = block.signal_names()
        return block.to_system(inputs=ins, outputs=outs)
    raise ValidationError(f"interconnect: blocks must be System or Structure, found "
                          f"{type(block).__name__}")


def _parse_signal(spec: str, what: str) -> tuple[float, str]:
    if not isinstance(spec, str) or not spec.strip():
        raise ConnectionSpecError(f"interconnect: {what} must be a non-empty string, found {spec!r}")
    spec = spec.strip()
    sign = 1.0
    if spec[0] in "+-":
        sign = -1.0 if spec[0] == "-" else 1.0
        spec = spec[1:].strip()
    if "." not in spec:
        raise ConnectionSpecError(f"interconnect: {what} {spec!r} must be 'block.signal'")
    return sign, spec


def interconnect(systems: Sequence[System | Structure], connections: Sequence[Sequence[str]] = (),
                 inputs: Sequence[str | Sequence] = (), outputs: Sequence[str | Sequence] = (),
                 *, name: str = "assembly", unconnected: str = "report",
                 check_units: bool = True, return_report: bool = False):
    """Connect named blocks by signal name into one :class:`System`.

    Parameters
    ----------
    systems : sequence of System or Structure
        Blocks with unique names. A :class:`Structure` enters with every force
        input and every motion output (see :meth:`Structure.signal_names`).
    connections : sequence of (source, destination)
        ``("P.y", "K.u")`` feeds output ``y`` of block ``P`` into input ``u`` of
        ``K``; a leading ``-`` on the source changes the sign. Several sources
        into one destination are summed.
    inputs : sequence
        External inputs: ``"K.r"`` (named ``r``, the signal name) or
        ``(name, "K.r")`` or ``(name, ["K.r", "-P.d"])`` to drive several block
        inputs (signs allowed) from one external input.
    outputs : sequence
        External outputs: ``"P.y"`` (named ``y``) or ``(name, "P.y")`` or
        ``(name, ["P.y", "-Q.y"])`` (a sum). Block *inputs* may also be named
        here (their value ``u`` after the connections).
    name : str
        Name of the result.
    unconnected : {"report", "raise"}
        Whether undriven block inputs are only reported (metadata and report)
        or raise :class:`~masst.errors.ConnectionSpecError`.
    check_units : bool
        Raise :class:`~masst.errors.UnitError` when a connection joins signals
        whose (non-empty) units differ.
    return_report : bool
        Also return the :class:`InterconnectReport`.

    Returns
    -------
    System or (System, InterconnectReport)
        States are the blocks' states, named ``block.state``, in block order.

    Raises
    ------
    NameLookupError
        Unknown block or signal (closest names suggested).
    DuplicateNameError
        Two blocks with one name, or two external signals with one name.
    UnitError
        Incompatible units across a connection.
    AlgebraicLoopError
        A singular feedthrough loop, naming the signals in it.

    Examples
    --------
    Unity negative feedback around a static gain (an algebraic loop that
    python-control refuses, solved exactly here): ``y = 4 (r - y)``, so
    ``y = 0.8 r``.

    >>> from masst import System, interconnect
    >>> P = System.gain(4.0, inputs=["e"], outputs=["y"], name="P")
    >>> cl = interconnect([P], [("-P.y", "P.e")], inputs=[("r", "P.e")], outputs=["P.y"])
    >>> cl.D
    array([[0.8]])
    """
    if unconnected not in ("report", "raise"):
        raise ValidationError(f"interconnect: unconnected must be 'report' or 'raise', "
                              f"found {unconnected!r}")
    blocks = [_as_system(s) for s in systems]
    if not blocks:
        raise ValidationError("interconnect: no systems given")
    names = [b.name for b in blocks]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise DuplicateNameError(f"interconnect: duplicate block names {dup}; give each "
                                 f"system a unique name")
    plan = _plan(blocks, connections, inputs, outputs, unconnected, check_units)
    ns, ni, no = plan.ns, plan.ni, plan.no
    F, Su, J, E_J, K, Sy_K = plan.F, plan.Su, plan.J, plan.E_J, plan.K, plan.Sy_K
    # stacked block matrices
    A = block_diag([b.A for b in blocks], ns, ns)
    B = block_diag([b.B for b in blocks], ns, ni)
    C = block_diag([b.C for b in blocks], no, ns)
    D = block_diag([b.D for b in blocks], no, ni)

    # solve the feedthrough loop (I - D E) y = C x + D F w on the outputs that feed
    # block inputs (J, the columns of E in use): the other outputs are read only by the
    # external outputs and follow from u. Products and solves are then of the size of
    # the connections, not of every signal the blocks offer.
    D_J = D[J]
    N = D_J @ E_J
    loop_cond = 1.0
    chain = _feedforward_inverse(N) if np.any(N) else None
    if chain is not None:
        # feedthrough chains without an algebraic loop (N nilpotent: a pass-through block
        # fed by an acceleration output): (I - N)^-1 = I + N + ... + N^k exactly, by
        # products alone (no factorization, whose rounding depends on the BLAS threads)
        Q_C = chain @ C[J]
        Q_DF = chain @ (D_J @ F)
    elif np.any(N):
        # LU with a LAPACK condition estimate (gecon): an SVD per build cost more than
        # the rest of the interconnection on the reference helicopter
        L = np.eye(J.size) - N
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
            lu, piv = scipy.linalg.lu_factor(L)
        (gecon,) = scipy.linalg.lapack.get_lapack_funcs(("gecon",), (lu,))
        rcond, info = gecon(lu, np.abs(L).sum(axis=0).max(), norm="1")
        loop_cond = float(1.0 / rcond) if rcond > 0 else np.inf
        if info != 0 or not np.isfinite(loop_cond) or loop_cond > 1e12:
            _raise_loop(L, [plan.out_names[j] for j in J])
        Q_C = scipy.linalg.lu_solve((lu, piv), C[J])
        Q_DF = scipy.linalg.lu_solve((lu, piv), D_J @ F)
    else:
        Q_C, Q_DF = C[J], D_J @ F
    # y_J = Q_C x + Q_DF w ; u = E y + F w ; the outputs read outside (K): y_K = C_K x + D_K u
    U_x = E_J @ Q_C
    U_w = E_J @ Q_DF + F
    A_cl = A + B @ U_x
    B_cl = B @ U_w
    C_cl = Sy_K @ (C[K] + D[K] @ U_x) + Su @ U_x
    D_cl = Sy_K @ (D[K] @ U_w) + Su @ U_w
    report = InterconnectReport(plan.unconnected_inputs, plan.unused_outputs, loop_cond)
    meta = {
        "source": "masst.interconnect",
        "blocks": list(plan.names),
        "unconnected_inputs": list(plan.unconnected_inputs),
        "unused_outputs": list(plan.unused_outputs),
        "block_metadata": {b.name: jsonable_metadata(b) for b in blocks},
    }
    result = System(A_cl, B_cl, C_cl, D_cl, inputs=list(plan.ext_in_names),
                    outputs=list(plan.ext_out_names), states=list(plan.states),
                    input_units=list(plan.ext_in_units), output_units=list(plan.ext_out_units),
                    name=name, metadata=owned_metadata(meta))   # made here: no copy needed
    return (result, report) if return_report else result


@dataclass(frozen=True)
class _Plan:
    """The connection topology of an interconnection: index maps and selection matrices
    (read-only), the external signals and what is left open."""

    names: tuple
    ni: int
    no: int
    ns: int
    out_names: tuple
    E: np.ndarray
    F: np.ndarray
    Su: np.ndarray
    J: np.ndarray        # block outputs that feed block inputs
    E_J: np.ndarray
    K: np.ndarray        # block outputs the external outputs read
    Sy_K: np.ndarray
    ext_in_names: tuple
    ext_in_units: tuple
    ext_out_names: tuple
    ext_out_units: tuple
    unconnected_inputs: tuple
    unused_outputs: tuple
    states: tuple


_PLANS: OrderedDict = OrderedDict()
_PLANS_LOCK = threading.Lock()


def _hashable(specs):
    """A connection or external-signal list as nested tuples (None if it has no such form)."""
    try:
        out = tuple(x if isinstance(x, str) else
                    tuple(y if isinstance(y, str) else tuple(y) for y in x) for x in specs)
        hash(out)
        return out
    except TypeError:
        return None


def _plan(blocks, connections, inputs, outputs, unconnected, check_units) -> _Plan:
    """:func:`_make_plan`, reused for blocks with the same signals and the same
    connections (a model build connects the same topology for every parameter set)."""
    specs = tuple(_hashable(x) for x in (connections, inputs, outputs))
    if None in specs:
        return _make_plan(blocks, connections, inputs, outputs, unconnected, check_units)
    key = (tuple((b.name, b.inputs, b.outputs, b.input_units, b.output_units, b.states)
                 for b in blocks), specs, unconnected, check_units)
    with _PLANS_LOCK:
        plan = _PLANS.get(key)
        if plan is not None:
            _PLANS.move_to_end(key)
            return plan
    plan = _make_plan(blocks, connections, inputs, outputs, unconnected, check_units)
    with _PLANS_LOCK:
        _PLANS[key] = plan
        while len(_PLANS) > 16:
            _PLANS.popitem(last=False)
    return plan


def _make_plan(blocks: list[System], connections, inputs, outputs, unconnected: str,
               check_units: bool) -> _Plan:
    """Everything :func:`interconnect` derives from the signal names alone."""
    names = tuple(b.name for b in blocks)
    by_name = {b.name: b for b in blocks}

    # global signal indices
    in_off, out_off, st_off = {}, {}, {}
    ni = no = ns = 0
    for b in blocks:
        in_off[b.name], out_off[b.name], st_off[b.name] = ni, no, ns
        ni += b.n_inputs
        no += b.n_outputs
        ns += b.n_states
    in_names = [f"{b.name}.{s}" for b in blocks for s in b.inputs]
    out_names = [f"{b.name}.{s}" for b in blocks for s in b.outputs]
    in_units = [u for b in blocks for u in b.input_units]
    out_units = [u for b in blocks for u in b.output_units]

    def locate(qual: str, kind: str) -> tuple[str, int]:
        """Return ('in'|'out', global index) of a qualified name."""
        blk, _, sig = qual.partition(".")
        if blk not in by_name:
            raise unknown_name("block", blk, by_name, where=f"signal {qual!r}")
        b = by_name[blk]
        if kind in ("out", "any") and sig in b.outputs:
            return "out", out_off[blk] + b.outputs.index(sig)
        if kind in ("in", "any") and sig in b.inputs:
            return "in", in_off[blk] + b.inputs.index(sig)
        pool = {"out": b.outputs, "in": b.inputs, "any": b.outputs + b.inputs}[kind]
        label = {"out": "output", "in": "input", "any": "signal"}[kind]
        raise unknown_name(label, sig, pool, where=f"block {blk!r}")

    E = np.zeros((ni, no))
    seen_pairs = set()
    for conn in connections:
        if isinstance(conn, str) or len(conn) != 2:
            raise ConnectionSpecError(f"interconnect: a connection must be a (source, destination) "
                                      f"pair, found {conn!r}")
        sign, src = _parse_signal(conn[0], "connection source")
        dsign, dst = _parse_signal(conn[1], "connection destination")
        _, j = locate(src, "out")
        _, i = locate(dst, "in")
        if (i, j) in seen_pairs:
            raise ConnectionSpecError(f"interconnect: connection {src!r} -> {dst!r} given twice")
        seen_pairs.add((i, j))
        if check_units and in_units[i] and out_units[j] and in_units[i] != out_units[j]:
            raise UnitError(f"interconnect: {src!r} [{out_units[j]}] cannot drive {dst!r} "
                            f"[{in_units[i]}]")
        E[i, j] += sign * dsign

    # external inputs
    ext_in_names, F_cols, ext_in_units = [], [], []
    for spec in inputs:
        ext_name, targets = _external(spec, "input")
        col = np.zeros(ni)
        unit = ""
        for t in targets:
            sgn, qual = _parse_signal(t, "external input target")
            _, i = locate(qual, "in")
            col[i] += sgn
            if check_units and unit and in_units[i] and in_units[i] != unit:
                raise UnitError(f"interconnect: external input {ext_name!r} drives signals of "
                                f"units {unit!r} and {in_units[i]!r}")
            unit = unit or in_units[i]
        ext_in_names.append(ext_name)
        F_cols.append(col)
        ext_in_units.append(unit)
    _check_external_names(ext_in_names, "input")
    F = np.column_stack(F_cols) if F_cols else np.zeros((ni, 0))

    # external outputs: rows over y (Sy) and u (Su)
    ext_out_names, Sy_rows, Su_rows, ext_out_units = [], [], [], []
    for spec in outputs:
        ext_name, sources = _external(spec, "output")
        ry, ru = np.zeros(no), np.zeros(ni)
        unit = ""
        for s in sources:
            sgn, qual = _parse_signal(s, "external output source")
            kind, k = locate(qual, "any")
            (ry if kind == "out" else ru)[k] += sgn
            u = out_units[k] if kind == "out" else in_units[k]
            if check_units and unit and u and u != unit:
                raise UnitError(f"interconnect: external output {ext_name!r} sums signals of "
                                f"units {unit!r} and {u!r}")
            unit = unit or u
        ext_out_names.append(ext_name)
        Sy_rows.append(ry)
        Su_rows.append(ru)
        ext_out_units.append(unit)
    _check_external_names(ext_out_names, "output")
    Sy = np.vstack(Sy_rows) if Sy_rows else np.zeros((0, no))
    Su = np.vstack(Su_rows) if Su_rows else np.zeros((0, ni))

    # reports
    driven = (np.abs(E).sum(axis=1) + np.abs(F).sum(axis=1)) > 0
    unconnected_inputs = tuple(n for n, d in zip(in_names, driven, strict=True) if not d)
    used = (np.abs(E).sum(axis=0) + np.abs(Sy).sum(axis=0)) > 0
    unused_outputs = tuple(n for n, u in zip(out_names, used, strict=True) if not u)
    if unconnected == "raise" and unconnected_inputs:
        raise ConnectionSpecError(f"interconnect: unconnected block inputs {list(unconnected_inputs)}")

    J = np.nonzero(np.any(E != 0, axis=0))[0]
    K = np.nonzero(np.any(Sy != 0, axis=0))[0]
    states = [f"{b.name}.{s}" for b in blocks for s in b.states]
    plan = _Plan(names, ni, no, ns, out_names, E, F, Su, J, E[:, J], K, Sy[:, K],
                 tuple(ext_in_names), tuple(ext_in_units), tuple(ext_out_names),
                 tuple(ext_out_units), unconnected_inputs, unused_outputs, tuple(states))
    for value in (E, F, Su, J, plan.E_J, K, plan.Sy_K):
        value.setflags(write=False)
    return plan


def _external(spec, kind: str) -> tuple[str, list[str]]:
    """(name, signals) of an external input/output given as ``"B.s"`` or ``(name, signals)``."""
    if isinstance(spec, str):
        _, qual = _parse_signal(spec, f"external {kind}")
        return qual.partition(".")[2], [spec]
    if len(spec) != 2:
        raise ConnectionSpecError(f"interconnect: external {kind} {spec!r} must be a name or "
                                  f"(name, signals)")
    name, signals = spec
    return name, [signals] if isinstance(signals, str) else list(signals)


_JSON: OrderedDict = OrderedDict()   # id(model) -> (model, its metadata as plain data)
_JSON_LOCK = threading.Lock()


def jsonable_metadata(model: System | Structure) -> dict:
    """``model``'s metadata as plain data (:func:`_jsonable`), made once per model object
    (models are immutable; a prepared assembly hands the same components to every build).
    The result is shared: read it, do not change it."""
    with _JSON_LOCK:
        hit = _JSON.get(id(model))
        if hit is not None and hit[0] is model:
            _JSON.move_to_end(id(model))
            return hit[1]
    value = _jsonable(dict(model.metadata))
    with _JSON_LOCK:
        _JSON[id(model)] = (model, value)   # the model held: its id stays unique
        while len(_JSON) > 64:
            _JSON.popitem(last=False)
    return value


def _jsonable(value):
    """Keep metadata that is plain data (drop anything exotic)."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return repr(value)


def _check_external_names(names: list[str], kind: str) -> None:
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise DuplicateNameError(f"interconnect: external {kind} names {dup} are used twice; "
                                 f"name them explicitly with (name, signal)")


def _feedforward_inverse(N: np.ndarray):
    """``(I - N)^-1 = I + N + ... + N^k`` when the signal graph of ``N`` has no cycle
    (feedthrough paths that never close on themselves; ``k`` its longest path), else None.

    Acyclic means ``N`` is nilpotent, ``N^(k+1) = 0`` exactly: every term of its entries is
    a product with a structural zero. The graph is checked on the nonzero pattern
    (Kahn's algorithm), so an assembly with a real algebraic loop costs no products.
    """
    n = N.shape[0]
    dep_rows, dep_cols = np.nonzero(N)          # y_i depends on y_j where N[i, j] != 0
    users: list[list[int]] = [[] for _ in range(n)]
    for i, j in zip(dep_rows.tolist(), dep_cols.tolist(), strict=True):
        users[j].append(i)
    indeg = np.bincount(dep_rows, minlength=n)
    level = np.zeros(n, dtype=int)
    ready = [k for k in range(n) if indeg[k] == 0]
    seen = 0
    while ready:
        j = ready.pop()
        seen += 1
        for i in users[j]:
            level[i] = max(level[i], level[j] + 1)
            indeg[i] -= 1
            if indeg[i] == 0:
                ready.append(i)
    if seen < n:
        return None                             # a cycle: an algebraic loop
    total = np.eye(n) + N
    power = N
    for _ in range(int(level.max()) - 1):
        power = power @ N
        total = total + power
    return total


def _raise_loop(L: np.ndarray, out_names: list[str]) -> None:
    # the left singular vector picks the loop equations themselves; the right one
    # would also list every signal downstream of the loop
    u, s, _ = np.linalg.svd(L)
    v = u[:, -1]
    involved = [n for n, x in zip(out_names, v, strict=True) if abs(x) > 1e-6 * np.abs(v).max()]
    exc = AlgebraicLoopError(
        f"interconnect: singular algebraic loop (I - D E has smallest singular value "
        f"{s[-1]:.3g}) through the signals {involved}")
    exc.signals = tuple(involved)
    raise exc


def append(*systems: System, name: str = "append") -> System:
    """Block-diagonal union of systems; signals named ``block.signal``.

    Examples
    --------
    >>> from masst import System
    >>> from masst.core.interconnect import append
    >>> a = System.gain(1.0, inputs=["u"], outputs=["y"], name="a")
    >>> b = System.gain(2.0, inputs=["u"], outputs=["y"], name="b")
    >>> append(a, b).inputs
    ('a.u', 'b.u')
    """
    inputs = [(f"{s.name}.{i}", f"{s.name}.{i}") for s in systems for i in s.inputs]
    outputs = [(f"{s.name}.{o}", f"{s.name}.{o}") for s in systems for o in s.outputs]
    return interconnect(systems, [], inputs, outputs, name=name)


def series(first: System, second: System, connections: Sequence[Sequence[str]] | None = None,
           *, name: str = "series") -> System:
    """``second`` after ``first``: by default output i of ``first`` feeds input i of ``second``.

    External inputs are those of ``first``, outputs those of ``second``.
    """
    if connections is None:
        if first.n_outputs != second.n_inputs:
            raise ValidationError(f"series: {first.name!r} has {first.n_outputs} outputs but "
                                  f"{second.name!r} has {second.n_inputs} inputs")
        connections = [(f"{first.name}.{o}", f"{second.name}.{i}")
                       for o, i in zip(first.outputs, second.inputs, strict=True)]
    return interconnect([first, second], connections,
                        [f"{first.name}.{i}" for i in first.inputs],
                        [f"{second.name}.{o}" for o in second.outputs], name=name,
                        check_units=False)


def feedback(plant: System, controller: System, sign: float = -1.0, *,
             name: str = "feedback") -> System:
    """Closed loop ``u = r + sign * controller(y)`` around ``plant`` (square, by position).

    With ``sign=-1`` this is python-control's ``feedback(plant, controller)``.
    Inputs ``r`` take the plant's input names, outputs the plant's.
    """
    if controller.n_inputs != plant.n_outputs or controller.n_outputs != plant.n_inputs:
        raise ValidationError(f"feedback: controller {controller.name!r} must be "
                              f"{plant.n_inputs}x{plant.n_outputs}, found "
                              f"{controller.n_outputs}x{controller.n_inputs}")
    if plant.name == controller.name:
        controller = controller.replace(name=controller.name + "_fb")
    p, k = plant.name, controller.name
    pre = "-" if sign < 0 else ""
    conns = [(f"{p}.{o}", f"{k}.{i}") for o, i in zip(plant.outputs, controller.inputs, strict=True)]
    conns += [(f"{pre}{k}.{o}", f"{p}.{i}") for o, i in zip(controller.outputs, plant.inputs,
                                                            strict=True)]
    if abs(abs(sign) - 1.0) > 0:
        raise ValidationError("feedback: sign must be +1 or -1")
    return interconnect([plant, controller], conns, [f"{p}.{i}" for i in plant.inputs],
                        [f"{p}.{o}" for o in plant.outputs], name=name, check_units=False)
