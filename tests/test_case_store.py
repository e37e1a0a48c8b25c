"""Tests of masst.batch.case_store's kept results: what a case's full report needs, exactly."""

import dataclasses
import types
from pathlib import Path

import numpy as np
import pytest

import masst
from masst.analyses import run_analyses
from masst.batch import case_store as cs

SMALL = Path(__file__).parent / "data" / "batch" / "small.yaml"


@pytest.fixture(scope="module")
def computed():
    asm = masst.load_assembly(SMALL)
    res = run_analyses(asm, {"cushion_k": 30e3}, names=("gvi", "stability"))
    study = types.SimpleNamespace(fingerprint="ab" * 32, case_assembly=lambda case: asm)
    return study, types.SimpleNamespace(id="0123abcd"), res


def same(a, b, where=""):
    """Equal values: arrays bit for bit with their dtype, floats by repr (NaN equal)."""
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes(), where
    elif dataclasses.is_dataclass(a):
        assert type(a) is type(b), where
        for f in dataclasses.fields(a):
            if not f.name.startswith("_"):  # a process's caches are not stored
                same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, (tuple, list)):
        assert type(a) is type(b) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            same(x, y, f"{where}[{i}]")
    elif isinstance(a, dict):
        assert list(a) == list(b), where
        for k in a:
            same(a[k], b[k], f"{where}[{k!r}]")
    else:
        assert type(a) is type(b) and repr(a) == repr(b), where


def test_kept_results_round_trip_exactly(computed, tmp_path):
    study, case, res = computed
    path = cs.save_kept(cs.kept_path(tmp_path, case.id), study=study, case=case,
                        model=res.model, results=res.results)
    assert path.name == f"{case.id}.kept.h5"
    back = cs.load_kept(path, study, case)
    assert back.case_id == case.id and back.assembly is study.case_assembly(case)
    for key in ("A", "B", "C", "D"):
        same(getattr(back.model, key), getattr(res.model, key), key)
    assert back.model == res.model and back.model.metadata == res.model.metadata
    run, ref = back.given["gvi"], res["gvi"]
    assert run.model is back.model and run.hub_loads is ref.hub_loads  # from the model, asm
    for key in ("response", "gvi", "nb_rev", "harmonic", "parameters", "shown", "band"):
        same(getattr(run, key), getattr(ref, key), key)
    loops, ref_loops = back.given["stability"], res["stability"]
    for a, b in zip(loops, ref_loops, strict=True):
        same(a.study, b.study, a.name)  # every margin, crossing and closed-loop pole
        assert b.study.has_loops and not a.study.has_loops  # the cache stays in its process
        assert (a.name, a.control, a.measurement) == (b.name, b.control, b.measurement)
        assert a.plant == b.plant and a.pilots.keys() == b.pilots.keys()


def test_kept_results_of_another_case_or_study_or_damaged_are_none(computed, tmp_path):
    study, case, res = computed
    path = cs.save_kept(cs.kept_path(tmp_path, case.id), study=study, case=case,
                        model=res.model, results=res.results)
    other = types.SimpleNamespace(fingerprint="cd" * 32, case_assembly=study.case_assembly)
    assert cs.load_kept(path, other, case) is None
    assert cs.load_kept(path, study, types.SimpleNamespace(id="ffff0000")) is None
    assert cs.load_kept(tmp_path / "missing.kept.h5", study, case) is None
    damaged = tmp_path / "damaged.kept.h5"
    data = bytearray(path.read_bytes())
    data[-100] ^= 0xFF
    damaged.write_bytes(bytes(data))
    assert cs.load_kept(damaged, study, case) is None
    foreign = tmp_path / "notes.kept.h5"   # not a MASST-py file: never removed
    foreign.write_bytes(b"the user's")
    cs.prune_kept(tmp_path, {case.id})
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([path.name, foreign.name])
    cs.prune_kept(tmp_path, set())
    assert list(tmp_path.iterdir()) == [foreign] and foreign.read_bytes() == b"the user's"
