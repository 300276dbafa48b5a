"""Engine jobs' scheduler requests (workflow/lib/shear_workflow/job_resources.py) against facts found
without its formula: the measured throughput and wall times (docs/cost.md), the
figures docs/cluster.md quotes for the paper's scene, values worked out by hand, and
how a request must move with atoms, steps and ranks."""

import dataclasses

import pytest

from shear_workflow import configuration
from shear_workflow import job_resources as jr
from conftest import ROOT

# Measured (docs/cost.md; benchmarks/bench_engine.py --big, scaled by the oscillator
# drive's gain, benchmarks/bench_fixes.py): one rank, atom-steps per second of the bare
# loop and the rendered chunk's extra cost.
BARE_RATE = {1208: 1.1e7, 10604: 8.7e6}  # N = 1000 and N = 10^4 mobile disks, with walls
OUTPUT_COST = {1208: 0.107, 10604: 0.074}  # +10.7 % and +7.4 % on a quiet machine
SLOWEST_TWO_RANK_SPEEDUP = 2 * 0.87  # 0.87-0.98 per rank measured at two ranks
# The default scene (config.yaml: 1000 disks, 180 cycles of 5000 steps): its engine loops
# took 111-177 s of wall time, one rank each.
DEFAULT_ATOMS, DEFAULT_STEPS, DEFAULT_LOOP_SECONDS = 1208, 180 * 5000, (111, 177)


def spec_of(path):
    cfg, _ = configuration.load(path)
    return configuration.run_spec(cfg, configuration.expand_runs(cfg)[0])


@pytest.fixture(scope="module")
def paper_spec():
    """The paper's scene on one rank (the figures docs/cluster.md gives per rank)."""
    return dataclasses.replace(spec_of(ROOT / "configs" / "paper.yaml"), ranks=1)


def test_scene_atom_counts_are_the_measured_ones(paper_spec):
    assert jr.spec_atoms(spec_of(ROOT / "config.yaml")) == DEFAULT_ATOMS
    assert jr.spec_atoms(paper_spec) == 10604


@pytest.mark.parametrize("atoms", sorted(BARE_RATE))
def test_rate_at_the_measured_sizes_is_a_little_below_the_measured_one(atoms):
    # pessimistic (a job killed at its limit loses its running chunk), but by less than 10 %
    measured = BARE_RATE[atoms] / (1 + OUTPUT_COST[atoms])
    assert 0.9 * measured < jr.atom_steps_per_second(atoms, 1) <= measured


def test_rate_between_and_beyond_the_measured_sizes():
    small, big = (jr.atom_steps_per_second(a, 1) for a in sorted(BARE_RATE))
    assert big < jr.atom_steps_per_second(3000, 1) < small  # bigger scenes are slower
    assert jr.atom_steps_per_second(10, 1) == small  # no extrapolation past the data
    assert jr.atom_steps_per_second(10**6, 1) == big


def test_the_default_scenes_loop_time_is_predicted_within_the_measured_range():
    # 1208 x 9e5 atom-steps at 1.1e7 / 1.15 a second: 113.7 s
    seconds = 3600 * jr.engine_hours(DEFAULT_ATOMS, DEFAULT_STEPS, 1)
    assert seconds == pytest.approx(113.7, abs=0.5)
    low, high = DEFAULT_LOOP_SECONDS
    assert low <= seconds <= high


def test_the_default_scenes_request_covers_its_slowest_measured_loop():
    # 5 min start-up + 2 x 113.7 s = 8.8 min, asked in whole minutes
    minutes = jr.runtime_minutes(DEFAULT_ATOMS, DEFAULT_STEPS, 1)
    assert minutes == 9
    assert 60 * minutes > 2 * DEFAULT_LOOP_SECONDS[1]


def test_ranks_speed_up_less_than_measured_and_never_past_linear():
    atoms = 10604
    one, two, four, eight = (jr.atom_steps_per_second(atoms, r) for r in (1, 2, 4, 8))
    assert one < two <= SLOWEST_TWO_RANK_SPEEDUP * one
    assert two < four < 4 * one and four < eight < 8 * one


def test_paper_chunk_is_the_readmes_1_9_hours_asked_as_4_0(paper_spec):
    # 100 cycles of 50,000 steps of 10604 atoms: 5.30e10 atom-steps at 8.7e6 a second is
    # 1.69 h bare, 1.95 h with the outputs (x 1.15); 5 min + 2 x 116.8 min = 239 min.
    assert jr.chunk_steps(paper_spec, 0) == 100 * 50_000
    assert jr.engine_hours(10604, 5_000_000, 1) == pytest.approx(1.95, abs=0.01)
    one = jr.job_minutes(paper_spec, 0, 0, attempt=1, limit_minutes=1440)
    assert one == 239
    assert one / 60 == pytest.approx(4.0, abs=0.05)


def test_a_paper_job_fills_24_hours_with_as_many_chunks_as_fit(paper_spec):
    # 1435 minutes after start-up over 1.25 x 116.8 min a chunk: 9.8, so 9 chunks,
    # asked as 5 + 1.25 x 9 x 116.8 = 1320 min; the lone chunk asks for 2 x its time.
    assert jr.chunks_per_job(paper_spec, 1440) == 9
    assert jr.job_minutes(paper_spec, 1, 9, attempt=1, limit_minutes=1440) == 1320
    # at two ranks (0.85 x 2 faster): 1435 / (1.25 x 68.7) = 16.7
    assert jr.chunks_per_job(dataclasses.replace(paper_spec, ranks=2), 1440) == 16
    # a limit below one chunk's expected time still runs one chunk a job
    assert jr.chunks_per_job(paper_spec, 60) == 1


def test_a_retry_asks_for_more_but_never_over_the_limit(paper_spec):
    one = jr.job_minutes(paper_spec, 0, 0, attempt=1, limit_minutes=1440)
    assert jr.job_minutes(paper_spec, 0, 0, attempt=2, limit_minutes=1440) == 2 * one
    assert jr.job_minutes(paper_spec, 0, 0, attempt=9, limit_minutes=1440) == 1440
    assert jr.job_minutes(paper_spec, 0, 0, attempt=1, limit_minutes=100) == 100
    assert jr.job_minutes(paper_spec, 1, 9, attempt=2, limit_minutes=1440) == 1440


def test_the_paper_runs_jobs_are_the_window_alone_and_the_rest_nine_chunks_each(paper_spec):
    # 60000 cycles in 600 chunks of 100; the window, the last 700 cycles (59300 to
    # 60000), is written by chunks 592 (its first sample, at cycle 59300) to 599, each
    # a job of its own.
    jobs = jr.run_jobs(paper_spec, 1440)
    assert jobs[:3] == [(0, 8), (9, 17), (18, 26)]
    assert jobs[64:] == [(576, 584), (585, 591), *((k, k) for k in range(592, 600))]
    # 592 chunks before the window in 66 jobs (the last of 7), 8 window jobs
    assert len(jobs) == 66 + 8


def test_request_grows_with_steps_and_atoms_and_starts_at_the_start_up():
    assert jr.runtime_minutes(10604, 0, 1) == jr.STARTUP_MINUTES  # a run of no steps
    by_steps = [jr.runtime_minutes(10604, s, 1) for s in (10**3, 10**5, 10**6, 10**7)]
    by_atoms = [jr.runtime_minutes(a, 10**6, 1) for a in (300, 1208, 5000, 10604, 10**5)]
    by_ranks = [jr.runtime_minutes(10604, 10**7, r) for r in (1, 2, 4, 8)]
    assert by_steps == sorted(by_steps) and by_steps[0] < by_steps[-1]
    assert by_atoms == sorted(by_atoms) and by_atoms[0] < by_atoms[-1]
    assert by_ranks == sorted(by_ranks, reverse=True) and by_ranks[0] > by_ranks[-1]
    # the loop part is proportional to the steps: ten times the steps, about ten times
    big, bigger = (jr.runtime_minutes(10604, s, 1) - jr.STARTUP_MINUTES for s in (10**7, 10**8))
    assert bigger == pytest.approx(10 * big, rel=0.01)


@pytest.mark.parametrize("ranks, fits", [(1, 614), (2, 1044), (4, 2088), (8, 4176)])
def test_the_largest_chunk_under_24_hours_is_the_readmes(paper_spec, ranks, fits):
    spec = dataclasses.replace(paper_spec, ranks=ranks)
    with pytest.raises(ValueError, match=f"execution.chunk_cycles to {fits} or less"):
        jr.check_chunk_fits(dataclasses.replace(spec, chunk_cycles=10 * fits), 1440)
    jr.check_chunk_fits(dataclasses.replace(spec, chunk_cycles=fits), 1440)
    with pytest.raises(ValueError):
        jr.check_chunk_fits(dataclasses.replace(spec, chunk_cycles=fits + 1), 1440)


def test_paper_memory_is_the_readmes_and_covers_each_processes_measured_size(paper_spec):
    # docs/cluster.md: 0.8 GB at one rank and 0.6 GB more per rank; an lmp process with the job's
    # Python was measured at ~100 MB resident.
    assert jr.spec_mem_mb(paper_spec) == pytest.approx(800, rel=0.05)
    by_ranks = [jr.mem_mb(10604, r) for r in range(1, 9)]
    assert [b - a for a, b in zip(by_ranks, by_ranks[1:])] == [600] * 7
    assert all(mb > 100 * r for r, mb in enumerate(by_ranks, 1))


def test_memory_grows_with_atoms():
    by_atoms = [jr.mem_mb(a, 1) for a in (300, 1208, 10604, 10**5, 10**6)]
    assert by_atoms == sorted(by_atoms) and by_atoms[0] < by_atoms[-1]


def test_dynamics_requests_by_hand():
    """The paper's 6e4-cycle run (the 1e4-cycle transient kept out): 50,001 frames of
    10,604 atoms at 1e-5 s an atom a frame take 88.4 min; twice that plus the 5-min
    start-up is 181.7, asked as 182 min. The default scene's 141 frames of 1208 atoms
    take 2 s: the start-up and a minute. Memory: the 4 GB budget and 1 GB of
    interpreter."""
    paper = spec_of(ROOT / "configs" / "paper.yaml")
    assert (paper.cycles, paper.transient_cycles) == (60_000, 10_000)
    assert jr.dynamics_minutes(paper, 1440) == 182
    assert jr.dynamics_minutes(paper, 100) == 100
    assert jr.dynamics_minutes(spec_of(ROOT / "config.yaml"), 1440) == 6
    assert jr.dynamics_mem_mb(4) == 5024
    assert jr.dynamics_mem_mb(0.5) == 1524


def test_store_traj_requests_time_by_its_frames_and_grid():
    """The 6e4-cycle paper run (50,001 kept cycles of 10,604 atoms, 5.30e8 atom frames):
    689 s of dumps read and written at 1.3e-6 s each, asked as 5 + 23 = 28 min; on a
    period grid, with the tessellation and the short-lag pairs, 6.92x that on one
    thread, 4,770 s: 5 + 159.0 = 164 min. A 9e5-cycle run on the grid on one thread
    (9.44e9 atom frames, 23.6 h) would ask 2,836 min, over a day: it gets the limit."""
    paper = spec_of(ROOT / "configs" / "paper.yaml")
    assert jr.store_traj_minutes(paper, 1, 1440) == 28
    assert jr.store_traj_minutes(paper, 256, 1440) == 164
    longest = dataclasses.replace(paper, cycles=900_000)
    assert jr.store_traj_minutes(longest, 256, 10**6) == 2836
    assert jr.store_traj_minutes(longest, 256, 1440) == 1440


def test_a_store_on_a_period_grid_requests_its_tessellating_processes():
    """Eight threads on a period grid, seven processes tessellating (4.39x the
    every-frame store's time, 0.63x each, less than the 2.82x the store's own process
    keeps): a frame takes 2.82x, so the 6e4-cycle run asks for 5 + 64.8 = 70 min and
    the 9e5-cycle run (9.6 h) for 5 + 1153.3 = 1159 min, within a day; two threads,
    one process, take the tessellation's 4.39x: 5 + 100.9 = 106 min. Memory: 4,000 MB
    and 300 a process."""
    paper = spec_of(ROOT / "configs" / "paper.yaml")
    assert jr.store_traj_threads(1) == 1 and jr.store_traj_threads(256) == 8
    assert jr.store_traj_minutes(paper, 256, 1440, threads=8) == 70
    assert jr.store_traj_minutes(paper, 256, 1440, threads=2) == 106
    assert jr.store_traj_minutes(paper, 1, 1440, threads=8) == 28
    longest = dataclasses.replace(paper, cycles=900_000)
    assert jr.store_traj_minutes(longest, 256, 1440, threads=8) == 1159
    assert (jr.store_traj_mem_mb(1), jr.store_traj_mem_mb(8)) == (4000, 6100)


def test_on_a_period_grid_the_dynamics_requests_its_stored_frames():
    """The 6e4-cycle paper run at P = 256 stores the frames of the multiples of 256
    among its 50,001 kept cycles, 196 (0 .. 49,920), and the window's 701 (kept cycles
    49,300-50,000, the last among them) less the 3 of them on the grid: 894. A frame costs 1e-5 s an
    atom, a kept cycle without one 0.088 of that: (895 + 0.088 x 49,106) x 0.106 s =
    553 s, asked as 5 + 18.4 = 24 min on one thread; on eight the stored frames'
    tessellation runs beside (0.32 of them): 489 s, 5 + 16.3 = 22. The 9e5-cycle run:
    4,176 frames, 885,825 cycles without, 296 and 286 min."""
    paper = spec_of(ROOT / "configs" / "paper.yaml")
    assert jr.stored_frames(paper, 1) == 50_001
    assert jr.stored_frames(paper, 256) == 894
    assert jr.dynamics_minutes(paper, 1440, 1, traj_period=256) == 24
    assert jr.dynamics_minutes(paper, 1440, 8, traj_period=256) == 22
    longest = dataclasses.replace(paper, cycles=900_000)
    assert jr.stored_frames(longest, 256) == 4176
    assert jr.dynamics_minutes(longest, 1440, 1, 256) == 296
    assert jr.dynamics_minutes(longest, 1440, 8, 256) == 286


def test_dynamics_requests_with_tessellating_processes():
    """Eight threads: seven processes tessellate (0.68 of a frame's time, 0.097 each),
    so a frame takes the rest, 0.32: 28.3 min for the 6e4-cycle paper run, asked as
    5 + 56.6 = 62. A 9e5-cycle run then takes 8.4 h and asks 1012 min, within a day
    (on one thread it would ask 3151). Two threads: one process tessellates, 0.68 of
    the time. Memory: 300 MB a process."""
    paper = spec_of(ROOT / "configs" / "paper.yaml")
    longest = dataclasses.replace(paper, cycles=900_000)
    assert jr.dynamics_minutes(paper, 1440, threads=8) == 62
    assert jr.dynamics_minutes(longest, 1440, 8) == 1012
    assert jr.dynamics_minutes(longest, 10**6, 1) == 3151
    one, two = jr.dynamics_minutes(paper, 10**6, 1), jr.dynamics_minutes(paper, 10**6, 2)
    assert (two - 5) / (one - 5) == pytest.approx(0.68, abs=0.01)
    assert jr.dynamics_mem_mb(4, threads=8) == 7124
