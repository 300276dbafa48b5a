"""What a scene will cost before it runs: engine CPU-hours, wall time on the cores
given, memory and disk, from the resource model the scheduler requests come from
(job_resources: the measured engine rate) and the measured bytes per output
(docs/cost.md), counting only what is left to run.

Calibrated on the default scene (docs/cost.md): the model gives 11.6 min of wall time
on 2 cores where the scene took 11 min 47 s from scratch; the engine part is each
run's atoms x steps at the measured rate, the analysis jobs a fixed start-up each
(JOB_SECONDS: Python, xarray, netCDF) plus the store and dynamics rates.
"""

import math
from dataclasses import dataclass

import numpy as np

from analysis.dynamics import frames_held
from analysis.simulate import chunk_bounds
from analysis.store import frames_kept
from shear_workflow import configuration
from shear_workflow import job_resources as jr

CONTACTS_PER_MOBILE = 2.0  # measured on the default scene: C is about 2 N
# Bytes per atom (A) or contact (C) and per cycle, frame or chunk, measured on the
# default scene (benchmarks/storage_bytes.py, medians of its 8 runs; 2000 contacts
# among 1208 atoms, docs/cost.md): gzipped strobe frames 24 A, LAMMPS's force-time
# contact records 25 C, gzipped quarter frames 24 A, a restart 373 A; a traj frame 36 A
# in netCDF-3 (TRAJ_AMBER) and, compressed, by the coordinates' bits (TRAJ_COMPRESSED,
# 52: lossless), and on a period grid (sampling.traj_period) the per-cycle series 0.19 A
# a kept cycle and the pairs' sums and held frames 17 A a held frame (the relaxation
# scene's 12 runs: 0.10 and 17.2); in cycle_contacts.nc the pairs 0.6 C and the forces
# 11 C, contacts.nc 15 C a record.
STROBE_GZ, CYCLE_CONTACTS, QUARTER_GZ, RESTART = 24, 25, 24, 373
TRAJ_AMBER, TRAJ_COMPRESSED = 36, {16: 9, 23: 11, 30: 12, 52: 16}
PAIRS_NC, FORCES_NC, CONTACTS_NC = 0.6, 11, 15
TRAJ_SERIES, TRAJ_HELD = 0.19, 17
SAMPLE_RECORDS = 24  # contact-sample records, temporary: per contact and sample
KEPT_RESTARTS = 2  # a run that keeps one copy of its per-cycle data (analysis.store.one_copy)
# Wall seconds of one analysis job beyond its own work (the interpreter, xarray and
# netCDF imports, Snakemake's bookkeeping), and the analysis jobs of a run and of a
# scene: calibrated so that the default scene's 119 jobs take what they took.
JOB_SECONDS = 3.5
RUN_JOBS, SCENE_JOBS = 9, 16


def traj_frame_bytes(sampling: dict) -> float:
    """Bytes per atom of a traj frame in the config's encoding (between the measured
    bit counts, interpolated)."""
    if sampling["traj_format"] == "amber":
        return TRAJ_AMBER
    bits = sorted(TRAJ_COMPRESSED)
    return float(np.interp(sampling.get("traj_bits", 52), bits,
                           [TRAJ_COMPRESSED[b] for b in bits]))


def run_disk(spec, atoms: int, sampling: dict) -> dict:
    """Bytes a run leaves on disk, by kind, and the temporary sample dumps."""
    contacts = CONTACTS_PER_MOBILE * spec.n_mobile
    kept = spec.cycles - spec.transient_cycles
    window = min(spec.window_cycles, max(kept, 0))
    samples = contacts * spec.samples_per_cycle * window
    one_copy = not sampling["keep_cycle_dumps"]
    chunks = len(chunk_bounds(spec.cycles, spec.chunk_cycles))
    force_frames = window + 1 if sampling["cycle_forces"] == "window" else kept + 1
    period = sampling["traj_period"]
    traj_frames = kept + 1 if period == 1 else int(frames_kept(
        spec.cycles, spec.transient_cycles, spec.window, period).sum())
    series = 0 if period == 1 else atoms * (TRAJ_SERIES * (kept + 1)
                                            + TRAJ_HELD * frames_held(kept + 1, period))
    return {
        "dumps": (0 if one_copy else (STROBE_GZ * atoms + CYCLE_CONTACTS * contacts) * spec.cycles)
        + QUARTER_GZ * atoms * window
        + RESTART * atoms * (min(chunks, KEPT_RESTARTS) if one_copy else chunks),
        "netcdf": traj_frame_bytes(sampling) * atoms * (traj_frames + window) + series
        + PAIRS_NC * contacts * (kept + 1) + FORCES_NC * contacts * force_frames,
        "contacts_nc": CONTACTS_NC * samples if sampling["keep_contact_samples"] else 0,
        "temporary": SAMPLE_RECORDS * samples,
    }


@dataclass(frozen=True)
class RunCost:
    engine_hours: float  # wall hours of its engine jobs at its ranks
    ranks: int
    analysis_hours: float  # one core
    memory_mb: float  # its largest job, expected (no safety factor)
    disk_bytes: float  # what it keeps
    temporary_bytes: float


def run_cost(cfg: dict, run) -> RunCost:
    spec = configuration.run_spec(cfg, run)
    atoms = jr.spec_atoms(spec)
    steps = jr.prepare_steps(spec) + spec.cycles * spec.steps.per_cycle
    period = cfg["sampling"]["traj_period"]
    frames = jr.stored_frames(spec, period)
    analysis_seconds = RUN_JOBS * JOB_SECONDS + atoms * frames * (
        jr.STORE_SECONDS_PER_ATOM_FRAME + jr.DYNAMICS_SECONDS_PER_ATOM_FRAME)
    disk = run_disk(spec, atoms, cfg["sampling"])
    engine_mb = (jr.RANK_MB * spec.ranks + atoms * jr.ATOM_KB / 1024)
    return RunCost(
        engine_hours=jr.engine_hours(atoms, steps, spec.ranks), ranks=spec.ranks,
        analysis_hours=analysis_seconds / 3600,
        memory_mb=max(engine_mb, jr.ANALYSIS_BASE_MB),
        disk_bytes=disk["dumps"] + disk["netcdf"] + disk["contacts_nc"],
        temporary_bytes=disk["temporary"])


@dataclass(frozen=True)
class SceneCost:
    runs: int
    runs_left: int
    cpu_hours: float  # engine core-hours and analysis, of the runs left
    wall_hours: float  # on ``cores``
    cores: int
    memory_mb: float  # the most at once: ``cores`` of the largest jobs side by side
    disk_bytes: float  # of the runs left

    def line(self, scene: str) -> str:
        if not self.runs_left:
            return f"scene {scene}: all {self.runs} runs finished, nothing to simulate"
        return (f"scene {scene}: {self.runs_left} of {self.runs} runs to simulate, about "
                f"{self.cpu_hours:.3g} CPU-hours, {_hours(self.wall_hours)} on "
                f"{self.cores} core(s), {_gb(self.memory_mb * 1e6)} of memory at most, "
                f"{_gb(self.disk_bytes)} of disk (estimate: "
                "workflow/lib/shear_workflow/cost.py, docs/cost.md)")


def _gb(size: float) -> str:
    return f"{size / 1e9:.0f} GB" if size >= 1e10 else f"{size / 1e9:.2g} GB"


def _hours(hours: float) -> str:
    if hours < 1:
        return f"{hours * 60:.0f} min"
    return f"{hours:.1f} h" if hours < 48 else f"{hours / 24:.0f} days"


def scene_cost(cfg: dict, cores: int, finished=lambda run: False) -> SceneCost:
    """The cost of the scene's runs not ``finished`` on ``cores`` cores: runs side by
    side as the cores allow (each takes its ranks), none faster than its own engine
    chain, and the scene's own jobs after them."""
    runs = configuration.expand_runs(cfg)
    left = [run_cost(cfg, run) for run in runs if not finished(run)]
    cores = max(1, int(cores))
    if not left:
        return SceneCost(len(runs), 0, 0.0, 0.0, cores, 0.0, 0.0)
    core_hours = sum(c.engine_hours * c.ranks + c.analysis_hours for c in left)
    scene_hours = SCENE_JOBS * JOB_SECONDS / 3600
    longest = max(c.engine_hours + c.analysis_hours for c in left)
    wall = max(core_hours / cores, longest) + scene_hours
    side_by_side = max(1, min(len(left), cores // max(c.ranks for c in left)))
    memory = side_by_side * max(c.memory_mb for c in left)
    return SceneCost(len(runs), len(left), core_hours + scene_hours, wall, cores,
                     memory, sum(c.disk_bytes for c in left))


def check_budget(cost: SceneCost, max_hours: float, scene: str) -> None:
    """ValueError when what is left would take longer than ``max_hours`` of wall time
    (config execution.max_hours): a scene that large must be asked for."""
    if cost.wall_hours > max_hours:
        raise ValueError(
            f"scene {scene} would take about {_hours(cost.wall_hours)} on {cost.cores} "
            f"core(s) ({cost.runs_left} runs, {cost.cpu_hours:.3g} CPU-hours), more than "
            f"execution.max_hours = {max_hours:g}. To run it, raise the budget "
            f"(--config 'execution={{max_hours: {math.ceil(cost.wall_hours * 1.2)}}}' or "
            "in the config), give more cores, or make the scene smaller (model.n_mobile, "
            "sweep.cycles, protocol.strain_rate and timestep)")
