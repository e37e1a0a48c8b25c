"""Malformed-input generators and the outcome check shared by the reader fuzz tests.

Used by ``tests/test_fuzz_readers.py`` (hypothesis draws the random generator, a
few hundred inputs in CI) and by ``benchmarks/fuzz_readers.py`` (many more, with
the outcome table of ``docs/guarantees.md``). Not a test module itself.

Glossary
--------
seed file
    A valid file written by MASST-py's own writer (or the format's library);
    every malformed input is one seed file mutated by a :class:`random.Random`.
outcome
    ``"loaded"`` (the reader returned) or ``"documented"`` (it raised a
    :class:`masst.errors.MasstError` or ``FileNotFoundError``). Anything else
    -- another exception, or more than :data:`TIME_LIMIT_S` -- raises
    :class:`Undocumented`.
"""

from __future__ import annotations

import contextlib
import io
import math
import random
import shutil
import signal
import tempfile
from pathlib import Path

import numpy as np

from masst.errors import MasstError

__all__ = ["DOCUMENTED", "TIME_LIMIT_S", "Undocumented", "classify", "time_limit",
           "mutate_bytes", "mutate_lines", "mutate_yaml", "mutate_h5", "READERS",
           "write_seeds"]

#: Exceptions a reader may raise on a malformed input.
DOCUMENTED = (MasstError, FileNotFoundError)
#: CPU seconds one read may take before it counts as a hang (see :func:`time_limit`).
TIME_LIMIT_S = 20.0

# values that break naive parsers: non-finite, huge, empty, non-ASCII, wrong kind
NASTY_TOKENS = ["nan", "NaN", ".nan", "inf", "-inf", ".inf", "1e999", "-1e999", "1e-400",
                "9" * 400, "", " ", "abc", "0x1F", "1,5", "µ∑😀", "\u202e", "null", "~", "true",
                "-0", "1e308", "[]", "{}", "'", '"', "&a", "*a", "!!python/object:os.system",
                "$nope", "1 furlong", "3 rpm rpm"]


class Undocumented(AssertionError):
    """A reader raised an exception outside :data:`DOCUMENTED`, or hung."""


class _Hang(BaseException):
    # BaseException: a reader's ``except Exception`` must not swallow the timeout
    pass


#: wall-clock backstop, in multiples of the CPU limit: catches a hang that sleeps or
#: waits (no CPU used) without failing a busy machine's slow but finite answer
WALL_FACTOR = 20.0


@contextlib.contextmanager
def time_limit(seconds: float):
    """Raise :class:`Undocumented` if the block uses more than ``seconds`` of CPU time
    (SIGPROF) or runs ``WALL_FACTOR * seconds`` of wall time (SIGALRM).

    CPU time, not wall time: on a loaded machine (other processes on the cores) a reader
    that answers in 2 s of CPU can take 15 s of wall time, and a wall-time limit called it
    a hang; a looping reader uses CPU and is caught either way.
    """
    def on_alarm(signum, frame):
        raise _Hang()

    old = {sig: signal.signal(sig, on_alarm) for sig in (signal.SIGPROF, signal.SIGALRM)}
    signal.setitimer(signal.ITIMER_PROF, seconds)
    signal.setitimer(signal.ITIMER_REAL, WALL_FACTOR * seconds)
    try:
        yield
    except _Hang:
        raise Undocumented(f"no answer within {seconds:g} s of CPU time or "
                           f"{WALL_FACTOR * seconds:g} s of wall time (a hang)") from None
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.setitimer(signal.ITIMER_REAL, 0)
        for sig, handler in old.items():
            signal.signal(sig, handler)


def classify(fn, *args, limit_s: float = TIME_LIMIT_S) -> str:
    """Run ``fn(*args)``: ``"loaded"`` or ``"documented"``; else raise :class:`Undocumented`."""
    try:
        with time_limit(limit_s):
            fn(*args)
    except Undocumented:
        raise
    except DOCUMENTED as exc:
        if not str(exc):
            raise Undocumented(f"{type(exc).__name__} without a message") from exc
        return "documented"
    except Exception as exc:
        raise Undocumented(f"{type(exc).__name__}: {exc}") from exc
    return "loaded"


# -- byte and text mutations ---------------------------------------------------------
def _position(n: int, rnd: random.Random) -> int:
    # half the hits in the first 4 KiB and the last 1 KiB: headers and metadata live there
    if n <= 1:
        return 0
    r = rnd.random()
    if r < 0.35:
        return rnd.randrange(min(n, 4096))
    if r < 0.5:
        return rnd.randrange(max(0, n - 1024), n)
    return rnd.randrange(n)


def mutate_bytes(data: bytes, rnd: random.Random) -> bytes:
    """One to three of: truncate, flip bits, overwrite/zero/delete/duplicate a block, insert."""
    b = bytearray(data)
    for _ in range(rnd.randint(1, 3)):
        op = rnd.choice(("truncate", "flip", "byte", "zero", "delete", "duplicate", "insert",
                         "tail"))
        n = len(b)
        if n == 0:
            b += rnd.randbytes(rnd.randint(1, 64))
            continue
        p = _position(n, rnd)
        size = rnd.choice((1, 4, 8, 64, 512, 4096))
        if op == "truncate":
            del b[p:]
        elif op == "flip":
            for _ in range(rnd.randint(1, 16)):
                q = _position(n, rnd)
                b[q] ^= 1 << rnd.randrange(8)
        elif op == "byte":
            b[p] = rnd.choice((0, 0xFF, 0x7F, 0x80, rnd.randrange(256)))
        elif op == "zero":
            b[p:p + size] = bytes(len(b[p:p + size]))
        elif op == "delete":
            del b[p:p + size]
        elif op == "duplicate":
            b[p:p] = b[p:p + size]
        elif op == "insert":
            b[p:p] = rnd.randbytes(size)
        else:  # garbage appended
            b += rnd.randbytes(size)
    return bytes(b)


def mutate_lines(text: str, rnd: random.Random) -> bytes:
    """Line and token level damage to a text file (CSV, YAML), as UTF-8 bytes (or not)."""
    lines = text.splitlines(keepends=True) or [""]
    for _ in range(rnd.randint(1, 3)):
        op = rnd.choice(("delete", "duplicate", "swap", "token", "token", "cut", "blank",
                         "long", "bytes"))
        i = rnd.randrange(len(lines))
        if op == "delete" and len(lines) > 1:
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = rnd.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "token":
            lines[i] = _replace_token(lines[i], rnd)
        elif op == "cut":
            lines[i] = lines[i][:rnd.randrange(len(lines[i]) + 1)]
        elif op == "blank":
            lines[i] = "\n"
        elif op == "long":
            lines.insert(i, rnd.choice(("1", "a", ",", " ")) * rnd.choice((10_000, 200_000)) + "\n")
        else:
            raw = mutate_bytes("".join(lines).encode("utf-8"), rnd)
            return raw
    return "".join(lines).encode("utf-8")


_TOKEN_SPLIT = (",", ":", " ")


def _replace_token(line: str, rnd: random.Random) -> str:
    sep = rnd.choice(_TOKEN_SPLIT)
    parts = line.rstrip("\n").split(sep)
    k = rnd.randrange(len(parts))
    parts[k] = rnd.choice(NASTY_TOKENS) if rnd.random() < 0.8 else parts[k] * 3
    return sep.join(parts) + "\n"


# -- YAML -----------------------------------------------------------------------------
def _paths(data, prefix=()):
    yield prefix
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _paths(v, prefix + (i,))


def _random_value(rnd: random.Random):
    kind = rnd.randrange(16)
    if kind == 0:
        return None
    if kind == 1:
        return rnd.choice((True, False))
    if kind == 2:
        return rnd.choice((0, -1, 1, 10 ** 400, -(10 ** 30), 2 ** 63))
    if kind == 3:
        return rnd.choice((math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -0.0))
    if kind == 4:
        return rnd.choice(NASTY_TOKENS)
    if kind == 5:
        return []
    if kind == 6:
        return {}
    if kind == 7:
        return [rnd.choice(NASTY_TOKENS), 1, None]
    if kind == 8:
        return {rnd.choice(("type", "options", "value", "unit", "x")): rnd.choice(NASTY_TOKENS)}
    if kind == 9:
        depth = rnd.choice((5, 50))
        v: object = 1
        for _ in range(depth):
            v = [v]
        return v
    if kind == 10:
        return "".join(chr(rnd.choice((0x41, 0xB5, 0x3A9, 0x4E2D, 0x1F600, 0x202E, 0x7F)))
                       for _ in range(rnd.randint(1, 12)))
    if kind == 11:
        return f"{rnd.choice(('1e999', 'nan', '-5', '1e308'))} {rnd.choice(('rpm', 'Hz', 'kg', 'm', 'bogus'))}"
    if kind == 12:
        return f"${rnd.choice(('rotor_speed', 'nope', '', '$'))}"
    if kind == 13:
        return rnd.choice(("mech.x", "a.b.c", ".", "-", "--x.y", "airframe.hub.z:acc"))
    if kind == 14:
        return rnd.uniform(-1e6, 1e6)
    return rnd.choice(("minimal", "pilot/kit", "bdft/mayo/mesomorphic", "airframe/reference",
                       "file:nope.h5"))


def _set_path(data, path, value, delete=False):
    node = data
    for k in path[:-1]:
        node = node[k]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value


def _deep_nesting(rnd: random.Random) -> str:
    n = rnd.choice((200, 1000, 5000, 20000))
    if rnd.random() < 0.5:
        return "masst_assembly: 1\nname: deep\ncomponents: " + "[" * n + "]" * n + "\n"
    return "masst_assembly: 1\nname: deep\ncomponents:\n" + "".join(
        " " * (2 * i + 2) + f"k{i}:\n" for i in range(min(n, 3000)))


def _alias_bomb(rnd: random.Random) -> str:
    levels = rnd.choice((4, 7, 9))
    out = ["masst_assembly: 1", "name: bomb", 'l0: &l0 ["lol","lol","lol","lol","lol","lol","lol",'
           '"lol","lol"]']
    for k in range(1, levels + 1):
        out.append(f"l{k}: &l{k} [" + ",".join([f"*l{k - 1}"] * 9) + "]")
    out.append(f"components: {{a: {{type: pilot/eye, options: {{x: *l{levels}}}}}}}")
    return "\n".join(out) + "\n"


def mutate_yaml(text: str, rnd: random.Random) -> bytes:
    """A damaged assembly file: text damage, wrong types at random key paths, nesting, aliases."""
    import yaml

    r = rnd.random()
    if r < 0.3:
        return mutate_lines(text, rnd)
    if r < 0.36:
        return _deep_nesting(rnd).encode()
    if r < 0.40:
        return _alias_bomb(rnd).encode()
    if r < 0.44:
        return mutate_bytes(text.encode(), rnd)
    data = yaml.safe_load(text)
    for _ in range(rnd.randint(1, 3)):
        paths = [p for p in _paths(data) if p]
        if not paths:
            break
        path = rnd.choice(paths)
        op = rnd.random()
        if op < 0.15:
            _set_path(data, path, None, delete=True)
        elif op < 0.25 and isinstance(path[-1], str):
            node = data
            for k in path[:-1]:
                node = node[k]
            node[rnd.choice(("", "µ", "type", "options", "x.y", path[-1] + "_"))] = node.pop(path[-1])
        else:
            _set_path(data, path, _random_value(rnd))
    return yaml.safe_dump(data, allow_unicode=True, sort_keys=False, width=10 ** 6).encode()


# -- HDF5 -----------------------------------------------------------------------------
def _wrong_data(rnd: random.Random, old):
    shape = getattr(old, "shape", ())
    kind = rnd.randrange(12)
    if kind == 0:
        return np.array([b"\xff\xfe", b"abc"], dtype=object)  # invalid UTF-8 strings
    if kind == 1:
        return np.array(["x", "µ", ""], dtype=object)
    if kind == 2:
        return np.arange(7, dtype=np.int32)
    if kind == 3:
        return np.full(shape, np.nan) if shape else np.nan
    if kind == 4:
        return np.zeros((0,) + tuple(shape[1:]))
    if kind == 5:
        return np.ones(tuple(shape) + (2,))
    if kind == 6:
        return np.float64(3.0)
    if kind == 7:
        return np.ones(tuple(reversed(shape)) + (1,)) * 1e308
    if kind == 8:
        return np.ones(shape, dtype=complex) * (1 + 2j) if shape else 1j
    if kind == 9:
        return np.array([True, False])
    if kind == 10:
        return np.full(shape, np.inf) if shape else -np.inf
    return np.zeros((3, 3, 3), dtype=np.uint8)


def _wrong_attr(rnd: random.Random):
    return rnd.choice([np.int64(-3), np.float64(np.nan), "µ garbage", b"\xff\xfe",
                       np.arange(3), "", "{not json", "masst-system", np.int64(99), 1e308,
                       "[1, 2", '{"a": NaN}'])


def _strip_seal(data: bytes) -> bytes:
    # an unsealed file, as another program would write it: the probe path of guard_h5
    from masst.io.h5safe import USERBLOCK_SIZE

    return bytes(USERBLOCK_SIZE) + data[USERBLOCK_SIZE:]


def mutate_h5(src: Path, dst: Path, rnd: random.Random) -> None:
    """Copy ``src`` (a sealed MASST-py file) to ``dst`` and damage it.

    A third of the inputs are byte damage of the sealed file (the seal must catch
    it), a sixth byte damage of the same file unsealed (libhdf5 parses it, probed in
    a child process); the rest are structural edits through h5py -- deleted,
    retyped, reshaped objects and attributes -- re-sealed (a well-formed file with
    wrong contents, as a buggy writer would make it) or left unsealed.
    """
    import h5py

    from masst.io.h5safe import seal_h5

    r = rnd.random()
    if r < 0.5:
        data = src.read_bytes()
        dst.write_bytes(mutate_bytes(data if r < 0.33 else _strip_seal(data), rnd))
        return
    shutil.copyfile(src, dst)
    try:
        _edit_h5(dst, rnd, h5py)
    except (OSError, ValueError, TypeError, KeyError, RuntimeError):
        # h5py refused this edit (e.g. an attribute that cannot be re-encoded): the file
        # is still changed by the edits made so far, which is what the fuzzing needs
        pass
    if rnd.random() < 0.7:
        seal_h5(dst)
    else:
        dst.write_bytes(_strip_seal(dst.read_bytes()))


def _edit_h5(dst: Path, rnd: random.Random, h5py) -> None:
    with h5py.File(dst, "r+") as f:
        for _ in range(rnd.randint(1, 3)):
            objs = [""]
            f.visit(objs.append)
            name = rnd.choice(objs)
            obj = f[name] if name else f
            op = rnd.random()
            if op < 0.25 and name:
                del f[name]
            elif op < 0.5 and len(obj.attrs):
                key = rnd.choice(list(obj.attrs))
                if rnd.random() < 0.5:
                    del obj.attrs[key]
                else:
                    obj.attrs[key] = _wrong_attr(rnd)
            elif op < 0.85 and name and isinstance(obj, h5py.Dataset):
                old = obj[()]
                attrs = dict(obj.attrs)
                del f[name]
                new = _wrong_data(rnd, old)
                if isinstance(new, np.ndarray) and new.dtype == object:
                    f.create_dataset(name, data=new, dtype=h5py.string_dtype())
                else:
                    f.create_dataset(name, data=new)
                f[name].attrs.update(attrs)
            elif name:
                f.move(name, name + "_moved")
            else:
                f.attrs[rnd.choice(("format_version", "format", "kind", "layout"))] = \
                    _wrong_attr(rnd)


# -- seed files -----------------------------------------------------------------------
def _modal_data():
    from masst.parts.modal import ModalData

    rng = np.random.default_rng(7)
    names = ["seat", "hub", "tail"]
    comps = ("x", "y", "z", "rx", "ry", "rz")
    return ModalData(freq_hz=[0.0, 6.25, 11.5], shapes=rng.standard_normal((18, 3)),
                     dofs=[f"{n}.{c}" for n in names for c in comps],
                     generalized_mass=[1.0, 2.5, 0.75],
                     nodes={n: tuple(rng.standard_normal(3)) for n in names},
                     mode_ids=[1, 2, 3], metadata={"source": "fuzz seed"})


def write_op2(path: Path, modes, grids=(101, 205, 307), with_lama: bool = True):
    """SOL 103-like OP2 written by pyNastran 1.3.4's own writer (two writer bugs avoided).

    ``grids`` are the grid ids of ``modes``' nodes, in order. Returns the
    eigenvector table and the writer (tests inspect them).
    """
    grids = np.asarray(grids)
    nm = modes.n_modes
    return write_modes_op2(
        path, point_ids=grids, point_kinds=np.ones(grids.size, int),
        data=modes.shapes.T.reshape(nm, grids.size, 6), freq_hz=modes.freq_hz,
        generalized_mass=modes.generalized_mass if with_lama else None, mode_ids=modes.mode_ids,
        grids=[(int(g), 0, modes.nodes[n], 0)
               for g, n in zip(grids, modes.node_names(), strict=True)])


def write_modes_op2(path: Path, *, point_ids, point_kinds, data, freq_hz, generalized_mass,
                    mode_ids, grids=(), coords=(), spoints=(), table_name: str = "OUGV1"):
    """SOL 103 OP2 by pyNastran 1.3.4's writer: eigenvectors, LAMA, GEOM1 (GRID, CORD2x, SPOINT).

    ``data`` (n_modes, n_points, 6) at ``point_ids`` of ``point_kinds`` (1 grid,
    2 scalar point); ``generalized_mass`` None writes no LAMA; ``grids`` are
    ``(id, cp, xyz, cd)``, ``coords`` ``(card, cid, rid, origin, zaxis, xzplane)``
    with card ``"CORD2R"``, ``"CORD2C"`` or ``"CORD2S"``; empty ``grids`` and
    ``coords`` write no geometry (``PARAM,OGEOM,NO``). Returns the eigenvector
    table and the writer.
    """
    from masst.io.nastran import import_pynastran_op2

    import_pynastran_op2()
    from pyNastran.op2.op2_geom import OP2Geom
    from pyNastran.op2.tables.lama_eigenvalues.lama_objects import RealEigenvalues
    from pyNastran.op2.tables.oug.oug_eigenvectors import RealEigenvectorArray

    class Writer(OP2Geom):
        # pyNastran 1.3.4 lists LAMA twice and then rejects it; write it once
        def get_table_types(self):
            return [t for t in super().get_table_types() if t != "eigenvalues"]

    point_ids = np.asarray(point_ids)
    freq_hz = np.asarray(freq_hz, dtype=float)
    gridtype = np.column_stack([point_ids, np.asarray(point_kinds)]).astype("int32")
    eig = (2 * np.pi * freq_hz) ** 2
    ids = np.asarray(mode_ids).astype("int32")  # the writer wants numpy int32 mode numbers
    op2 = Writer(debug=False)
    vec = RealEigenvectorArray.add_modal_case("OUGV1", gridtype,
                                              np.asarray(data).astype("float32"), 1, ids, eig,
                                              freq_hz, is_sort1=True)
    vec.table_code = 7  # eigenvector (the helper sets 1, displacement)
    op2.eigenvectors[1] = vec
    if generalized_mass is not None:
        mu = np.asarray(generalized_mass, dtype=float)
        lama = RealEigenvalues("MODES", "LAMA", ids.size)
        lama.mode[:] = ids
        lama.extraction_order[:] = ids
        lama.eigenvalues[:] = eig
        lama.radians[:] = np.sqrt(eig)
        lama.cycles[:] = freq_hz
        lama.generalized_mass[:] = mu
        lama.generalized_stiffness[:] = mu * eig
        op2.eigenvalues["MODES"] = lama
    add_geometry(op2, grids, coords, spoints)
    with contextlib.redirect_stdout(io.StringIO()):  # the writer prints table headers
        op2.write_op2(str(path))
    if table_name != "OUGV1":  # the writer knows OUGV1 only; BOPHIG has the same layout
        raw = Path(path).read_bytes()
        Path(path).write_bytes(raw.replace(b"OUGV1   ", table_name.ljust(8).encode()))
    return vec, op2


def add_geometry(model, grids=(), coords=(), spoints=()) -> None:
    """GRID, CORD2x and SPOINT cards on a pyNastran BDF/OP2Geom model (see write_modes_op2)."""
    for card, cid, rid, origin, zaxis, xzplane in coords:
        add = {"CORD2R": model.add_cord2r, "CORD2C": model.add_cord2c,
               "CORD2S": model.add_cord2s}[card]
        add(cid, list(origin), list(zaxis), list(xzplane), rid=rid)
    for gid, cp, xyz, cd in grids:
        model.add_grid(int(gid), [float(v) for v in xyz], cp=int(cp), cd=int(cd))
    if len(spoints):
        model.add_spoint([int(s) for s in spoints])


def write_bdf(path: Path, grids=(), coords=(), spoints=()) -> None:
    """Bulk data file with the cards of :func:`add_geometry` (pyNastran's BDF writer)."""
    from masst.io.nastran import import_pynastran_op2

    import_pynastran_op2()
    from pyNastran.bdf.bdf import BDF

    model = BDF(debug=False)
    add_geometry(model, grids, coords, spoints)
    with contextlib.redirect_stdout(io.StringIO()):
        model.write_bdf(str(path))


def uff_2414_sets(node_nums, xyz, freq_hz, modal_mass, shapes) -> list[dict]:
    """pyuff datasets 2411 (nodes) and one 2414 normal mode per frequency (6 values per node).

    pyuff 2.5's writer reads the record fields and ``data_at_node``, not what its
    ``prepare_2414`` sets from ``frequency``/``mode_number``/``d``: they are set here.
    """
    import pyuff

    xyz = np.asarray(xyz, dtype=float)
    n = len(node_nums)
    out = [pyuff.prepare_2411(node_nums=[int(v) for v in node_nums], def_cs=[0] * n,
                              disp_cs=[0] * n, color=[1] * n, x=xyz[:, 0].tolist(),
                              y=xyz[:, 1].tolist(), z=xyz[:, 2].tolist(), return_full_dict=True)]
    for k, f in enumerate(freq_hz):
        dset = pyuff.prepare_2414(
            analysis_dataset_label=1, analysis_dataset_name="modes", dataset_location=1,
            id1="test", id2="NONE", id3="NONE", id4="NONE", id5="NONE", model_type=1,
            analysis_type=2, data_characteristic=3, result_type=8, data_type=2,
            number_of_data_values_for_the_data_component=6, node_nums=np.asarray(node_nums),
            return_full_dict=True)
        rec10 = [1, 0, 1, 0, 0, k + 1, 0, 0]
        rec12 = [0.0, float(f), (2 * np.pi * f) ** 2, float(modal_mass[k]), 0.0, 0.0]
        dset.update({f"record10_field{i + 1}": v for i, v in enumerate(rec10)})
        dset.update({f"record11_field{i + 1}": 0 for i in range(8)})
        dset.update({f"record12_field{i + 1}": v for i, v in enumerate(rec12)})
        dset.update({f"record13_field{i + 1}": 0.0 for i in range(6)})
        dset["data_at_node"] = np.asarray(shapes[k], dtype=float)
        out.append(dset)
    return out


def write_seeds(folder: Path) -> dict[str, list[Path]]:
    """Write one or more valid seed files per reader into ``folder``; {reader: paths}."""
    import masst
    from masst import Structure, System
    from masst.io.modal_tables import save_modal_table
    from masst.io.timeseries import TimeSeries, save_timeseries
    from masst.io.uff import write_uff_frf, write_uff_modes
    from masst.sweep.result import FrequencyResponse
    from masst.trim import ModelFamily, save_family

    folder = Path(folder)
    seeds: dict[str, list[Path]] = {}
    seeds["load_assembly"] = sorted(masst.assemblies_dir().glob("*.yaml"))
    osc = System([[0, 1], [-400.0, -2.0]], [[0], [1]], [[1, 0], [-400, -2]], [[0], [1]],
                 inputs=["f"], outputs=["x", "acc"], input_units=["N"],
                 output_units=["m", "m/s^2"], name="osc", metadata={"source": "fuzz"})
    chain = Structure([[1.0, 0], [0, 2.0]], [[0.5, 0], [0, 0.1]], [[300.0, -100], [-100, 100]],
                      dofs=["m1.z", "m2.z"], nodes={"m1": (0, 0, 0), "m2": (1, 0, 0)},
                      name="chain")
    seeds["masst.load"] = [masst.save(osc, folder / "sys.h5"), masst.save(chain, folder / "st.h5")]
    fam = ModelFamily.from_grid([("V", "m/s")], [[0.0, 10.0, 20.0]],
                                [osc.replace(D=[[k], [1.0]]) for k in (0.0, 1.0, 2.0)], name="f")
    sfam = ModelFamily.from_grid([("V", "m/s")], [[0.0, 10.0]],
                                 [chain, chain.replace(K=chain.K * 2)], name="s")
    seeds["load_family"] = [save_family(fam, folder / "fam.h5"),
                            save_family(sfam, folder / "sfam.h5")]
    md = _modal_data()
    seeds["modal_table"] = []
    for ext in (".h5", ".csv", ".npz"):
        save_modal_table(md, folder / f"modal{ext}")
        seeds["modal_table"].append(folder / f"modal{ext}")
    rng = np.random.default_rng(3)
    ts = TimeSeries(200.0, ["seat_az", "collective"], rng.standard_normal((64, 2)),
                    ["m/s^2", "rad"], source_units=["g", "deg"], run="run1",
                    metadata={"comments": ["fuzz seed"]})
    save_timeseries(ts, folder / "ts.csv", units="source")
    save_timeseries([ts, TimeSeries(100.0, ["a"], rng.standard_normal(16), ["m"], run="run2")],
               folder / "ts.h5", units="source")
    seeds["timeseries_csv"] = [folder / "ts.csv"]
    seeds["timeseries_h5"] = [folder / "ts.h5"]
    write_op2(folder / "modes.op2", md)
    # grids placed and output in a cylindrical system (defined in a rotated rectangular
    # one) and a spherical one, plus scalar points
    coords = [("CORD2R", 5, 0, (1.0, 2.0, 3.0), (1.5, 2.0, 4.0), (2.0, 3.0, 3.0)),
              ("CORD2C", 6, 5, (0.5, 0.0, 0.0), (0.5, 0.25, 1.0), (1.5, 0.0, 0.0)),
              ("CORD2S", 7, 0, (-1.0, 0.5, 2.0), (-1.0, 1.5, 2.5), (0.0, 0.5, 2.0))]
    grids = [(1, 0, (0.25, -0.5, 1.0), 6), (2, 6, (0.75, 30.0, 0.125), 7),
             (3, 7, (1.25, 60.0, -45.0), 6)]
    write_modes_op2(folder / "frames.op2", point_ids=[1, 2, 3, 900], point_kinds=[1, 1, 1, 2],
                    data=rng.standard_normal((2, 4, 6)), freq_hz=[1.5, 4.0],
                    generalized_mass=[1.0, 2.0], mode_ids=[1, 2], grids=grids, coords=coords,
                    spoints=[900])
    seeds["op2"] = [folder / "modes.op2", folder / "frames.op2"]
    write_uff_modes(md, folder / "modes.uff")
    fr = FrequencyResponse(np.array([1.0, 2.0, 3.0]), rng.standard_normal((1, 1, 3)) + 0j,
                           ("hub.z:force",), ("seat.z:acc",), ("N",), ("m/s^2",), "test", "t")
    write_uff_frf(fr, folder / "frf.uff")
    import pyuff

    units = pyuff.prepare_164(units_code=9, units_description="mm newton", temp_mode=1,
                              length=1000.0, force=1.0, temp=1.0, temp_offset=273.15,
                              return_full_dict=True)
    pyuff.UFF(str(folder / "modes2414.uff")).write_sets(
        [units] + uff_2414_sets([3, 8], [[0.0, 125.0, -50.0], [1000.0, 0.0, 250.0]],
                                [4.25, 11.0], [2.5, 0.75], rng.standard_normal((2, 2, 6))),
        mode="overwrite")
    seeds["uff"] = [folder / "modes.uff", folder / "frf.uff", folder / "modes2414.uff"]
    freq = np.linspace(1.0, 30.0, 8)
    res = masst.indices.gvi_from_subindices(freq, *(np.abs(rng.standard_normal((4, 8)))))
    from masst.indices import save_gvi

    seeds["gvi_h5"] = [save_gvi(res, folder / "gvi.h5")]
    return seeds


# -- readers --------------------------------------------------------------------------
def _read_assembly(path: Path):
    import masst

    masst.load_assembly(path)
    if path.stat().st_size < 2000:  # small assemblies build in milliseconds: build them too
        build_outcome(path)


def build_outcome(path: Path) -> None:
    """``masst build`` of a (damaged) assembly: a complete model file or none, no temp files.

    Returns when the model was written; raises a documented error when the CLI
    reported one (exit status 1); anything the CLI does not handle propagates.
    """
    from masst import load
    from masst.cli import main

    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        with contextlib.redirect_stderr(io.StringIO()) as err:
            rc = main(["-q", "build", str(path), "-o", str(out / "model.h5")])
        left = sorted(p.name for p in out.iterdir())
        if rc == 0 and left == ["model.h5"]:
            load(out / "model.h5")
    if rc == 0:
        if left != ["model.h5"]:
            raise Undocumented(f"masst build succeeded but left {left}")
        return
    if rc != 1 or left:
        raise Undocumented(f"masst build returned {rc} and left {left}")
    text = err.getvalue()
    if not text.startswith("masst: error: "):
        raise Undocumented(f"masst build failed without a 'masst: error:' line: {text[:200]!r}")
    raise MasstError(text)


def _read_family(path: Path):
    from masst.trim import load_family

    fam = load_family(path)
    fam.model(0)
    fam.model(len(fam) - 1)


def _read_uff(path: Path):
    from masst.io.uff import read_uff_frf, read_uff_modes

    # the file kind is unknown after damage: read it both ways; each must load or raise a
    # documented error, and the input counts as loaded when either reader accepts it
    errors = []
    for fn in (read_uff_modes, read_uff_frf):
        try:
            fn(path)
        except DOCUMENTED as exc:
            errors.append(exc)
    if len(errors) == 2:
        raise errors[0]


def _read_ts_csv(path: Path):
    from masst.io.timeseries import load_timeseries

    load_timeseries(path)


def _read_ts_h5(path: Path):
    from masst.io.timeseries import load_timeseries

    load_timeseries(path)


def _read_modal(path: Path):
    from masst.io.modal_tables import load_modal_table

    load_modal_table(path)


def _read_model(path: Path):
    import masst

    masst.load(path)


def _read_gvi(path: Path):
    from masst.indices import load_gvi

    load_gvi(path)


def _read_op2(path: Path):
    from masst.io.nastran import read_op2_modes

    read_op2_modes(path)


#: reader name -> (function of a path, mutation kind: "yaml" | "h5" | "text" | "bytes")
READERS = {
    "load_assembly": (_read_assembly, "yaml"),
    "masst.load": (_read_model, "h5"),
    "load_family": (_read_family, "h5"),
    "modal_table": (_read_modal, "auto"),
    "timeseries_h5": (_read_ts_h5, "h5"),
    "timeseries_csv": (_read_ts_csv, "text"),
    "op2": (_read_op2, "bytes"),
    "uff": (_read_uff, "text"),
    "gvi_h5": (_read_gvi, "h5"),
}


def make_input(seed: Path, kind: str, out: Path, rnd: random.Random) -> Path:
    """Write one malformed input derived from ``seed`` to ``out`` (same suffix)."""
    if kind == "auto":
        kind = "h5" if seed.suffix == ".h5" else "text" if seed.suffix == ".csv" else "bytes"
    if kind == "h5":
        mutate_h5(seed, out, rnd)
    elif kind == "yaml":
        out.write_bytes(mutate_yaml(seed.read_text(encoding="utf-8"), rnd))
    elif kind == "text":
        out.write_bytes(mutate_lines(seed.read_text(encoding="utf-8"), rnd))
    else:
        out.write_bytes(mutate_bytes(seed.read_bytes(), rnd))
    return out


def global_heap_loop(path: Path) -> None:
    """Damage an unsealed HDF5 file so that libhdf5 2.0 loops forever reading its strings.

    The size of the last object of the first global heap collection is enlarged so
    that the next object header falls into the zeroed free space: an object 0 of
    size 0, after which libhdf5's heap loader never advances (the damage the fuzzer
    first found with a one-byte flip).
    """
    import struct

    b = bytearray(Path(path).read_bytes())
    g = b.find(b"GCOL")
    if g < 0:
        raise ValueError(f"{path} has no global heap collection")
    end = g + struct.unpack("<Q", b[g + 8:g + 16])[0]
    p, objs = g + 16, []
    while p < end - 16:
        idx = struct.unpack("<H", b[p:p + 2])[0]
        size = struct.unpack("<Q", b[p + 8:p + 16])[0]
        objs.append((p, idx, size))
        if idx == 0:
            break
        p += 16 + (size + 7) // 8 * 8
    (last, _, size), (free, _, _) = [o for o in objs if o[1]][-1], objs[-1]
    b[last + 8:last + 16] = struct.pack("<Q", free + 32 - last - 16)
    Path(path).write_bytes(bytes(b))
