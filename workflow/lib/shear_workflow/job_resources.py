"""What an engine job asks a scheduler for, and how many chunks it runs: wall
minutes and memory, from the run's scene and this project's measured engine
throughput (docs/cost.md).

An engine job runs consecutive chunks, writing a restart after each, so a job killed
at its time limit loses only the chunk it was running; its retry goes on from there.
So a job is filled to the limit at the expected rate with a modest margin
(JOB_MARGIN), while one chunk alone is asked for pessimistically (SAFETY): losing a
one-chunk job loses all of it, asking too much only waits a little longer in the queue.
"""

import functools
import math

from analysis.simulate import RunSpec, build_scene, chunk_span, engine_jobs
from analysis.store import frames_kept

# One rank, atom-steps per second of the bare engine loop (benchmarks/bench_engine.py
# --big), by atom count (mobile disks and walls): N = 1000 and N = 10^4. Measured with
# the fix move drive (1.0e7 and 8.1e6) and scaled by the oscillator drive's paired
# gain (benchmarks/bench_fixes.py: 1.105x fewer instructions at N = 1000, the loop
# 1.076x faster at N = 10^4; docs/cost.md, "The walls' drive").
MEASURED_RATE = ((1208, 1.1e7), (10604, 8.7e6))
# The rendered chunk's outputs and controls over the bare loop: +7 % and +14 % at
# N = 10^4 (+11 % to +35 % at N = 1000, with the machine's load); the benchmark's
# outputs are 10x denser than a scene's.
OUTPUT_COST = 1.15
# Parallel efficiency per rank: 2 ranks measured 1.85-1.97x (0.93-0.98); more ranks
# are not measured here, so assume less.
MPI_EFFICIENCY = 0.85
SAFETY = 2.0
JOB_MARGIN = 1.25
STARTUP_MINUTES = 5  # Python, the restart file, the gzip of the dumps
RANK_MB = 300  # one lmp process (measured ~100 MB resident with the job's Python)
ATOM_KB = 10  # LAMMPS's per-atom arrays, neighbour lists and contact history, generous
# The dynamics analysis on the banded grid at N = 10^4: wall seconds per atom and frame
# on one core, one tessellation and about 48 pair evaluations a frame
# (benchmarks/tessellation_workers.py: 7.6e-6 on the quiet machine; a loaded one took
# up to 1.3x longer), of which the tessellation, which the job's other threads take on,
# is 0.68 (the main process kept 0.32 of the serial time with one process beside it);
# and the interpreter's and libraries' resident set besides its budget
# (analysis.memory_gb), and that of each tessellating process.
DYNAMICS_SECONDS_PER_ATOM_FRAME = 1.0e-5
# The store of traj.nc, wall seconds per atom and kept cycle on one core: the dumps
# read and the frames written (1.1-1.3e-6 on the default and relaxation scenes). On a
# period grid (sampling.traj_period) every frame is tessellated and its short-lag pairs
# summed besides (benchmarks/store_period.py --periods 16 256 --workers 0 1, the
# relaxation scene's 12 runs, medians): 6.92x the every-frame store on one core, 4.39x
# with one process tessellating ahead. The tessellation alone took 4.10x (the store
# before it summed pairs, 5.46x, less 1.36x with it in a process of its own), so the
# store's own process keeps 6.92 - 4.10 = 2.82x (the dumps, the frames written, phi,
# the series and the pairs): a frame takes the longer of that and the processes'.
STORE_SECONDS_PER_ATOM_FRAME = 1.3e-6
GRID_STORE_SERIAL = 6.92
GRID_STORE_MAIN = 2.82
GRID_STORE_TESSELLATION = 4.39
TESSELLATION_SHARE = 0.68
# The pass over a store on a period grid: a kept cycle whose frame is not stored (its
# contacts read, their runs and "present again" pairs, the stored series) costs this
# share of a frame of the pass over every frame, on one core (store_period.py: the pass
# took 0.13x its time over every frame with 4.6 % of the frames at P = 256, so
# (0.13 - 0.046) / 0.954).
GRID_DYNAMICS_CYCLE = 0.088
ANALYSIS_BASE_MB = 1024
WORKER_MB = 300
# The stores stream their dumps in slabs: memory does not follow the run's length.
STORE_MB = 4000
# Threads of a store on a period grid: as the cluster profile gives the dynamics pass.
STORE_GRID_THREADS = 8


@functools.lru_cache(maxsize=None)
def atom_count(n_mobile: int, d_small: float, d_big: float, small_fraction: float,
               strain_amplitude: float) -> int:
    """Mobile disks plus wall disks of the scene (the walls do not depend on the seed's
    packing enough to matter: seed 1 stands for all)."""
    return build_scene(n_mobile, 1, d_small, d_big, small_fraction, strain_amplitude).n_atoms


def spec_atoms(spec: RunSpec) -> int:
    return atom_count(spec.n_mobile, spec.d_small, spec.d_big, spec.small_fraction,
                      spec.strain_amplitude)


def atom_steps_per_second(atoms: int, ranks: int) -> float:
    """Engine throughput of a scene chunk: the measured one-rank rate, interpolated in
    log(atoms) and held constant outside the measured range, times the MPI speed-up."""
    (a0, r0), (a1, r1) = MEASURED_RATE
    x = min(max((math.log(atoms) - math.log(a0)) / (math.log(a1) - math.log(a0)), 0.0), 1.0)
    one_rank = math.exp(math.log(r0) + x * (math.log(r1) - math.log(r0))) / OUTPUT_COST
    return one_rank * (1.0 if ranks == 1 else MPI_EFFICIENCY * ranks)


def engine_hours(atoms: int, steps: int, ranks: int) -> float:
    """Expected wall hours of ``steps`` timesteps (no safety factor): the cost figure."""
    return atoms * steps / atom_steps_per_second(atoms, ranks) / 3600


def runtime_minutes(atoms: int, steps: int, ranks: int) -> int:
    """Wall minutes to ask for: the expected time times SAFETY, plus start-up."""
    return math.ceil(STARTUP_MINUTES + SAFETY * 60 * engine_hours(atoms, steps, ranks))


def mem_mb(atoms: int, ranks: int) -> int:
    return math.ceil(SAFETY * (RANK_MB * ranks + atoms * ATOM_KB / 1024))


def prepare_steps(spec: RunSpec) -> int:
    return spec.seconds_to_steps(spec.compaction_time) + spec.seconds_to_steps(spec.settle_time)


def chunk_steps(spec: RunSpec, chunk: int) -> int:
    c0, c1 = chunk_span(spec.cycles, spec.chunk_cycles, chunk)
    return (c1 - c0) * spec.steps.per_cycle


def prepare_minutes(spec: RunSpec) -> int:
    return runtime_minutes(spec_atoms(spec), prepare_steps(spec), spec.ranks)


def chunks_per_job(spec: RunSpec, limit_minutes: int) -> int:
    """Full chunks of ``spec`` that one engine job runs: as many as fit the time limit
    at the expected rate, times JOB_MARGIN, after start-up (at least one)."""
    full = spec.chunk_cycles * spec.steps.per_cycle
    minutes = 60 * engine_hours(spec_atoms(spec), full, spec.ranks)
    return max(1, math.floor((limit_minutes - STARTUP_MINUTES) / (JOB_MARGIN * minutes)))


def run_jobs(spec: RunSpec, limit_minutes: int) -> list[tuple[int, int]]:
    """The chunk ranges [first, last] of the run's engine jobs (protocol.engine_jobs)."""
    return engine_jobs(spec.cycles, spec.chunk_cycles, spec.window,
                       chunks_per_job(spec, limit_minutes))


def job_minutes(spec: RunSpec, first: int, last: int, attempt: int,
                limit_minutes: int) -> int:
    """The time request of the engine job of chunks first..last: its chunks at the
    expected rate times JOB_MARGIN, and never less than one chunk asked for with
    SAFETY. A retry (a node lost, a slow node) asks for more, never over the limit."""
    atoms = spec_atoms(spec)
    steps = [chunk_steps(spec, k) for k in range(first, last + 1)]
    expected = 60 * engine_hours(atoms, sum(steps), spec.ranks)
    asked = max(math.ceil(STARTUP_MINUTES + JOB_MARGIN * expected),
                runtime_minutes(atoms, max(steps), spec.ranks))
    return min(limit_minutes, attempt * asked)


def spec_mem_mb(spec: RunSpec) -> int:
    return mem_mb(spec_atoms(spec), spec.ranks)


def check_chunk_fits(spec: RunSpec, limit_minutes: int) -> None:
    """Raise ValueError, naming the keys to change, when a full chunk of ``spec`` would
    ask for more than the scheduler's time limit (it would be killed every time)."""
    full = spec.chunk_cycles * spec.steps.per_cycle
    asked = runtime_minutes(spec_atoms(spec), full, spec.ranks)
    if asked > limit_minutes:
        per_cycle = (asked - STARTUP_MINUTES) / spec.chunk_cycles
        fits = max(1, math.floor((limit_minutes - STARTUP_MINUTES) / per_cycle))
        raise ValueError(
            f"a chunk of {spec.chunk_cycles} cycles at {spec.ranks} rank(s) asks for "
            f"{asked} min, over execution.time_limit_minutes = {limit_minutes}: set "
            f"execution.chunk_cycles to {fits} or less, or raise execution.ranks")


def dynamics_minutes(spec: RunSpec, limit: int, threads: int = 1, traj_period: int = 1) -> int:
    """Wall minutes the dynamics analysis of a run asks for: its stored frames (every
    kept cycle's, or on a period grid those ``stored_frames`` counts) and, on a period
    grid, the other kept cycles (GRID_DYNAMICS_CYCLE of a frame each) times atoms at
    the measured rate, times SAFETY, within ``limit``. With more than one thread the
    tessellation of the stored frames runs beside the rest, in threads - 1 processes:
    a frame takes the longer of the two."""
    frames = stored_frames(spec, traj_period)
    without = spec.cycles - spec.transient_cycles + 1 - frames
    share = 1.0 if threads <= 1 else max(TESSELLATION_SHARE / (threads - 1),
                                         1.0 - TESSELLATION_SHARE)
    seconds = (DYNAMICS_SECONDS_PER_ATOM_FRAME * spec_atoms(spec)
               * (share * frames + GRID_DYNAMICS_CYCLE * without))
    return min(limit, math.ceil(STARTUP_MINUTES + SAFETY * seconds / 60))


def stored_frames(spec: RunSpec, traj_period: int) -> int:
    """The frames of a run's traj.nc: one a kept cycle, or on a period grid
    (``traj_period`` > 1) those the store keeps."""
    if traj_period == 1:
        return spec.cycles - spec.transient_cycles + 1
    return _grid_frames(spec.cycles, spec.transient_cycles, spec.window, traj_period)


@functools.lru_cache(maxsize=None)
def _grid_frames(cycles: int, transient: int, window: tuple[int, int], period: int) -> int:
    # here, not at the top: only a sweep on a period grid needs the store's modules
    return int(frames_kept(cycles, transient, window, period).sum())


def store_traj_minutes(spec: RunSpec, traj_period: int, limit: int, threads: int = 1) -> int:
    """Wall minutes the store of a run's traj.nc asks for: its kept cycles times atoms
    at the measured rates, times SAFETY, within ``limit``; a store on a period grid
    (``traj_period`` > 1) tessellates every frame and sums its short-lag pairs as
    well, with more than one thread tessellating in threads - 1 processes beside the
    rest: a frame takes the longer of the two."""
    frames = spec.cycles - spec.transient_cycles + 1
    factor = 1.0
    if traj_period > 1:
        factor = (GRID_STORE_SERIAL if threads <= 1
                  else max(GRID_STORE_MAIN, GRID_STORE_TESSELLATION / (threads - 1)))
    seconds = STORE_SECONDS_PER_ATOM_FRAME * factor * spec_atoms(spec) * frames
    return min(limit, math.ceil(STARTUP_MINUTES + SAFETY * seconds / 60))


def store_traj_threads(traj_period: int) -> int:
    """One thread, or on a period grid (``traj_period`` > 1, which tessellates every
    frame) STORE_GRID_THREADS: the store and the tessellating processes."""
    return 1 if traj_period == 1 else STORE_GRID_THREADS


def store_traj_mem_mb(threads: int = 1) -> int:
    """Memory the store of traj.nc asks for: STORE_MB and its tessellating processes."""
    return STORE_MB + WORKER_MB * (threads - 1)


def dynamics_mem_mb(memory_gb: float, threads: int = 1) -> int:
    """Memory the dynamics analysis asks for: its budget, which lag_grid auto keeps
    (analysis.dynamics.streaming), plus the interpreter and libraries, and the
    tessellating processes."""
    return math.ceil(memory_gb * 1000 + ANALYSIS_BASE_MB + WORKER_MB * (threads - 1))
