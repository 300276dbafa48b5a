"""Both engine adapters satisfy the typed contract, and the check names what a module
that does not is missing."""

import types

import pytest

from analysis.simulate import engines
from analysis.simulate.engines import contract
from shear_workflow import configuration


@pytest.mark.parametrize("engine", engines.ENGINES)
def test_every_adapter_satisfies_the_contract(engine):
    module = engines.adapter(engine)
    assert contract.conformance_problems(module) == []
    assert module is engines.adapter(engine)  # checked once, then cached


def _conforming_fake() -> types.ModuleType:
    fake = types.ModuleType("fake")
    for name in contract.EngineAdapter.__annotations__:
        setattr(fake, name, getattr(engines.adapter("lammps"), name))
    for name in ("check_installation", "run_preparation", "run_chunk", "engine_version",
                 "loop_times", "cpu_seconds", "probe_params", "render", "run"):
        setattr(fake, name, getattr(engines.adapter("lammps"), name))
    return fake


def test_a_module_short_of_the_contract_is_named_for_what_it_lacks():
    fake = _conforming_fake()
    assert contract.conformance_problems(fake) == []
    del fake.CYCLE_CONTACT_COLUMNS
    fake.loop_times = lambda text, atoms: (0.0, 0)  # requires more than it is given
    fake.run_chunk = lambda workdir, spec, template_dir, chunk, geometry, names: None
    assert contract.conformance_problems(fake) == [
        "no CYCLE_CONTACT_COLUMNS",
        "run_chunk takes no parameter 'bare'",
        "run_chunk takes no parameter 'on_step'",
        "loop_times takes no parameter 'log_text'",
        "loop_times requires 'text', which the contract does not give",
        "loop_times requires 'atoms', which the contract does not give",
    ]


def test_extra_keywords_may_take_the_optional_parameters():
    fake = _conforming_fake()
    fake.probe_params = lambda mode, mu, files, **kw: None  # as the LIGGGHTS adapter's
    fake.run = lambda input_file, log_file, **kw: None
    assert contract.conformance_problems(fake) == []


def test_the_config_offers_exactly_the_engines_that_have_adapters():
    assert tuple(configuration.load_schema()["properties"]["engine"]["enum"]) == engines.ENGINES
