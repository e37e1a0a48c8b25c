"""Prepared assemblies give the model of a fresh build, bit for bit."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import masst
from masst.assembly.prepared import PreparedAssembly, parameters_used


def _same(a, b):
    for x in "ABCD":
        assert np.array_equal(getattr(a, x), getattr(b, x)), x
    assert (a.inputs, a.outputs, a.states) == (b.inputs, b.outputs, b.states)
    assert (a.input_units, a.output_units) == (b.input_units, b.output_units)
    assert dict(a.metadata)["parameters_si"] == dict(b.metadata)["parameters_si"]


@pytest.fixture(scope="module")
def reference():
    return masst.load_assembly(masst.assemblies_dir() / "reference_helicopter.yaml")


def test_parameter_sets_match_fresh_builds(reference):
    prep = PreparedAssembly(reference)
    _same(prep.build(), reference.build())
    names = list(reference.parameters)
    rng = np.random.default_rng(3)
    for _ in range(3):
        name = names[int(rng.integers(len(names)))]
        p = reference.parameters[name]
        lo = p.min if p.min is not None else 0.5 * p.value
        hi = p.max if p.max is not None else 1.5 * p.value
        value = float(lo + (hi - lo) * rng.uniform(0.2, 0.8))
        _same(prep.build(**{name: value}), reference.build(**{name: value}))
    assert prep.stats["reused"] > 0
    # back to the defaults: every component from the cache
    built = prep.stats["built"]
    _same(prep.build(), reference.build())
    assert prep.stats["built"] == built


def test_only_the_components_a_parameter_reaches_are_rebuilt(reference):
    prep = PreparedAssembly(reference)
    prep.build()
    reached = prep.components_reached("cushion_stiffness")
    assert reached and len(reached) < len(reference.component_specs)
    built = prep.stats["built"]
    prep.build(cushion_stiffness=1.1 * reference.parameters["cushion_stiffness"].value)
    assert prep.stats["built"] - built == len(reached)


def test_variant_with_another_component_type():
    asm = masst.load_assembly(masst.assemblies_dir() / "minimal.yaml")
    prep = PreparedAssembly(asm)
    prep.build()
    variant = asm.with_component_type("body", "lumped/chain")
    _same(prep.build(variant), variant.build())
    _same(prep.build(), asm.build())


def test_parameters_used_walks_nested_options():
    spec = {"type": "x", "options": {"a": "$p", "b": ["${q}", 1.0], "c": {"d": "$r"}}}
    assert parameters_used(spec) == {"p", "q", "r"}
    assert parameters_used({"type": "bdft/mayo/mesomorphic"}) == frozenset()


def test_rotor_speed_and_several_parameters_match_fresh_builds(reference):
    """The operating band's rebuilds: rotor speed alone and with other parameters."""
    prep = PreparedAssembly(reference)
    prep.build()
    omega = reference.parameters["rotor_speed"].value
    for params in ({"rotor_speed": 0.97 * omega}, {"rotor_speed": 1.03 * omega},
                   {"rotor_speed": 0.99 * omega, "cushion_stiffness": 25e3,
                    "airframe_damping": 0.03, "actuator_bandwidth": 20.0},
                   {"seat_damping": 900.0, "cushion_damping": 300.0}):
        _same(prep.build(**params), reference.build(**params))
    assert prep.components_reached("rotor_speed") == ["rotor"]


def test_shared_prepared_assembly_serves_the_variants_of_one_file(reference):
    from masst.assembly.prepared import shared_prepared

    omega = reference.parameters["rotor_speed"].value
    variant = reference.with_parameters(rotor_speed=1.01 * omega)
    assert variant is not reference and shared_prepared(variant) is shared_prepared(reference)
    _same(shared_prepared(reference).build(variant, rotor_speed=1.01 * omega),
          variant.build(rotor_speed=1.01 * omega))


def test_cases_differing_in_a_signal_block_share_the_coupled_structures(reference):
    """A pilot swapped (a signal block): the structures are coupled once, and both
    models are those of fresh builds, bit for bit."""
    prep = PreparedAssembly(reference)
    omega = reference.parameters["rotor_speed"].value
    ecto = reference.with_component_type("collective", "pilot/collective")
    spec = dict(ecto.component_specs["collective"])
    spec["options"] = {**spec["options"], "feedthrough": "mayo/ectomorphic"}
    ecto = dataclasses.replace(ecto, component_specs={**ecto.component_specs,
                                                      "collective": spec})
    for params in ({}, {"rotor_speed": 1.02 * omega, "cushion_stiffness": 30e3}):
        before = prep.stats["coupled_reused"]
        meso_model = prep.build(**params)
        ecto_model = prep.build(ecto, **params)
        assert prep.stats["coupled_reused"] == before + 1
        _same(meso_model, reference.build(**params))
        _same(ecto_model, ecto.build(**params))
        assert not np.array_equal(meso_model.A, ecto_model.A)
