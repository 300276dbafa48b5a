"""Engine jobs' scheduler requests (workflow/lib/job_resources.py) against the measured
throughput they are derived from."""

import dataclasses

import pytest

import configuration
import job_resources as jr
from conftest import ROOT


@pytest.fixture(scope="module")
def paper_spec():
    cfg, _ = configuration.load(ROOT / "configs" / "paper.yaml")
    return configuration.run_spec(cfg, configuration.expand_runs(cfg)[0])


def test_rate_is_the_measured_one_at_the_measured_sizes():
    for atoms, rate in jr.MEASURED_RATE:
        assert jr.atom_steps_per_second(atoms, 1) == pytest.approx(rate / jr.OUTPUT_COST)


def test_rate_between_and_beyond_the_measurements():
    (a0, r0), (a1, r1) = jr.MEASURED_RATE
    middle = jr.atom_steps_per_second(3000, 1) * jr.OUTPUT_COST
    assert r1 < middle < r0
    assert jr.atom_steps_per_second(10, 1) == jr.atom_steps_per_second(a0, 1)
    assert jr.atom_steps_per_second(10**6, 1) == jr.atom_steps_per_second(a1, 1)


def test_more_ranks_are_faster_but_not_perfectly():
    one, two, four = (jr.atom_steps_per_second(10604, r) for r in (1, 2, 4))
    assert one < two < 2 * one and two < four < 4 * one


def test_runtime_has_the_safety_factor_and_start_up():
    # 100 paper cycles on one rank: 5e6 steps of 10604 atoms, 1.8 h at the bare
    # measured rate, about 2.2 h with outputs; asked for twice that plus start-up.
    minutes = jr.runtime_minutes(10604, 5_000_000, 1)
    expected = 10604 * 5e6 / 8.1e6 * jr.OUTPUT_COST / 60
    assert minutes == pytest.approx(jr.STARTUP_MINUTES + jr.SAFETY * expected, abs=1)
    assert 200 < minutes < 400


def test_paper_chunk_request(paper_spec):
    assert jr.spec_atoms(paper_spec) == 10604
    assert jr.chunk_steps(paper_spec, 0) == 100 * 50_000
    one = jr.chunk_minutes(paper_spec, 0, attempt=1, limit_minutes=1440)
    assert jr.chunk_minutes(paper_spec, 0, attempt=2, limit_minutes=1440) == 2 * one
    assert jr.chunk_minutes(paper_spec, 0, attempt=9, limit_minutes=1440) == 1440
    assert 500 < jr.spec_mem_mb(paper_spec) < 4000


def test_a_chunk_over_the_time_limit_names_what_fits(paper_spec):
    jr.check_chunk_fits(paper_spec, 1440)
    long = dataclasses.replace(paper_spec, chunk_cycles=2000)
    with pytest.raises(ValueError, match="execution.chunk_cycles to") as err:
        jr.check_chunk_fits(long, 1440)
    fits = int(str(err.value).split("chunk_cycles to ")[1].split()[0])
    jr.check_chunk_fits(dataclasses.replace(paper_spec, chunk_cycles=fits), 1440)
    with pytest.raises(ValueError):
        jr.check_chunk_fits(dataclasses.replace(paper_spec, chunk_cycles=fits + 1), 1440)


def test_memory_grows_with_ranks_and_atoms():
    assert jr.mem_mb(1000, 1) < jr.mem_mb(10**5, 1) < jr.mem_mb(10**5, 4)
