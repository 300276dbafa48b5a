"""The shear protocol in numbers: everything the templates need that follows from a
scene's physical parameters (periods in steps, sampling intervals, stability limits).

All quantities in cgs. The functions are pure; config validation calls them to refuse
a scene the engine cannot run faithfully, and the engine adapters to render inputs.
"""

import math
from dataclasses import dataclass

# The engines lose or blow up atoms above about t_c / 3 (engine-notes.md: stable to
# 1.6e-4 s; benchmarks/stability.py: lost atoms at t_c / 3.6 at mu = 0 and 10);
# refusing beyond t_c / 4 keeps a margin. The speed-against-error study (docs/speed-vs-error.md)
# found no observable moved beyond its noise up to t_c / 6.4 and the first
# significant shifts (phi +0.9%, C-bar +0.35%) at t_c / 5.1 and t_c / 4.1: we warn
# above t_c / 6.
DT_REFUSE_FRACTION = 1 / 4
DT_WARN_FRACTION = 1 / 6


def disk_mass(diameter: float, density: float) -> float:
    """Mass of a disk of areal density ``density`` (g cm^-2): rho * pi * r^2."""
    return density * math.pi * diameter**2 / 4


def hertz_contact_time(pressure, kn, density, d_small) -> float:
    """Estimated duration of a Hertzian contact in the pack at ``pressure``.

    The law is F = kn sqrt(R*) delta^{3/2}. A contact in a 2D pack at pressure P
    carries a force of order P d; linearising the law about the overlap delta that
    this force produces gives the stiffness k = 3/2 kn sqrt(R*) delta^{1/2}, and the
    contact lasts half an oscillation of the reduced mass: t_c = pi sqrt(m_eff / k).
    The smallest pair (two small disks) is the stiffest per mass and sets the limit.
    At the paper's parameters this gives 5.0e-4 s; engine-notes.md measured a median
    of 6e-4 s and a shortest of 4e-4 s.
    """
    r_eff = d_small / 4  # R* = R R / (R + R)
    m_eff = disk_mass(d_small, density) / 2
    force = pressure * d_small
    stiffness_law = kn * math.sqrt(r_eff)
    overlap = (force / stiffness_law) ** (2 / 3)
    k_lin = 1.5 * stiffness_law * math.sqrt(overlap)
    return math.pi * math.sqrt(m_eff / k_lin)


def cycle_period(strain_amplitude: float, strain_rate: float) -> float:
    """Period T of the sinusoidal drive whose *mean* absolute strain rate is
    ``strain_rate``: a cycle sweeps four amplitudes, T = 4 gamma0 / rate (the
    paper's 2 s at gamma0 = 0.05 and 0.1 s^-1)."""
    return 4 * strain_amplitude / strain_rate


def inertial_number(strain_rate, d_mean, pressure, density) -> float:
    """I = rate * d_mean / sqrt(P / rho); quasi-static below about 1e-3."""
    return strain_rate * d_mean / math.sqrt(pressure / density)


@dataclass(frozen=True)
class Steps:
    """The protocol's clock in integer timesteps."""

    per_cycle: int
    per_sample: int
    per_quarter: int


def protocol_steps(period: float, timestep: float, samples_per_cycle: int) -> Steps:
    """Steps per cycle, per contact sample and per quarter cycle.

    Raises ValueError naming the offending numbers when the period is not an integer
    number of steps divisible by 4 and by the number of samples per cycle: the
    stroboscopic frames, the quarter-cycle frames and the samples must all fall on
    exact timesteps, or the sampling drifts through the cycle.
    """
    exact = period / timestep
    per_cycle = round(exact)
    if abs(exact - per_cycle) > 1e-6 * exact:
        raise ValueError(
            f"the cycle period {period:g} s is {exact:.6g} timesteps of {timestep:g} s, "
            "not an integer: choose timestep, strain_rate and strain_amplitude so that "
            "4 * strain_amplitude / strain_rate / timestep is an integer")
    for divisor, what in ((4, "4 (quarter-cycle frames)"),
                          (samples_per_cycle, "samples_per_cycle")):
        if per_cycle % divisor:
            raise ValueError(
                f"a cycle is {per_cycle} timesteps, not divisible by {what} = {divisor}")
    return Steps(per_cycle, per_cycle // samples_per_cycle, per_cycle // 4)


@dataclass(frozen=True)
class StepRange:
    """Inclusive range of timesteps on which one kind of output is written."""

    first: int
    last: int


def chunk_bounds(cycles: int, chunk_cycles: int) -> list[tuple[int, int]]:
    """Cycle ranges [c0, c1) of the chunks of a run of ``cycles`` cycles.

    Chunk boundaries are multiples of ``chunk_cycles`` counted from the start, so a
    run extended to more cycles keeps every chunk it had except the last one, which
    may grow; a finished full chunk is never re-planned.
    """
    return [chunk_span(cycles, chunk_cycles, k) for k in range(-(-cycles // chunk_cycles))]


def chunk_span(cycles: int, chunk_cycles: int, k: int) -> tuple[int, int]:
    """Cycle range [c0, c1) of chunk ``k`` (chunk_bounds(...)[k], without the list: a
    planner asks for one chunk of a run of thousands)."""
    c0 = k * chunk_cycles
    return c0, min(c0 + chunk_cycles, cycles)


def place_window(at, transient: int, window: int, cycles: int) -> int:
    """The first cycle of a run's measurement window for ``sampling.window_at``:
    ``"start"``, right after the transient; ``"end"``, the last ``window`` cycles of the
    run's ``cycles`` (its shortest length: a self-extending run's window stays where it
    was when the run goes on); an integer, that cycle. The window must lie in the
    kept cycles: ValueError names what does not fit."""
    start = {"start": transient, "end": cycles - window}.get(at, at)
    if isinstance(start, bool) or not isinstance(start, int):
        raise ValueError(f"window_at must be start, end or a cycle, not {at!r}")
    if start < transient or start + window > cycles:
        raise ValueError(f"a window of {window} cycles from cycle {start} does not lie in "
                         f"the kept cycles {transient}..{cycles}")
    return start


def writes_window(chunk: tuple[int, int], window: tuple[int, int]) -> bool:
    """Whether a chunk [c0, c1) writes window outputs (contact samples, quarter frames):
    the chunk that ends where the window starts writes its first sample (see
    window_outputs)."""
    (c0, c1), (w0, w1) = chunk, window
    return c1 >= w0 and c0 < w1


def engine_jobs(cycles: int, chunk_cycles: int, window: tuple[int, int],
                chunks_per_job: int) -> list[tuple[int, int]]:
    """Chunk ranges [first, last] (inclusive) of a run's engine jobs, in order.

    Each chunk that writes window outputs is a job of its own: its contact samples
    are the job's (temporary) output, so a window job is never re-run for a later
    chunk's sake. The chunks before and after the window are grouped
    ``chunks_per_job`` at a time, counted from the first chunk of their stretch, so
    that a run extended to more cycles keeps every job it had but the last (which
    grows) and the chunks it had, as chunk_bounds does.
    """
    bounds = chunk_bounds(cycles, chunk_cycles)
    jobs, k = [], 0
    while k < len(bounds):
        if writes_window(bounds[k], window):
            jobs.append((k, k))
            k += 1
            continue
        end = k
        while end < len(bounds) and not writes_window(bounds[end], window):
            end += 1
        jobs += [(first, min(first + chunks_per_job, end) - 1)
                 for first in range(k, end, chunks_per_job)]
        k = end
    return jobs


def window_outputs(chunk: tuple[int, int], window: tuple[int, int], steps: Steps):
    """Which window outputs a chunk writes: (samples, quarter_frames), each a
    StepRange or None.

    A chunk covers steps (c0 P, c1 P]; its setup step c0 P belongs to the previous
    chunk (or the preparation), where it was the last step. Contact samples run from
    the window's first step to its last, closing sample included; quarter frames sit
    at k P + P/4 for every window cycle k.
    """
    (c0, c1), (w0, w1) = chunk, window
    P = steps.per_cycle
    first = max(c0 * P + steps.per_sample, w0 * P)
    last = min(c1 * P, w1 * P)
    samples = StepRange(first, last) if first <= last else None
    k0, k1 = max(c0, w0), min(c1, w1)
    quarter = (StepRange(k0 * P + steps.per_quarter, (k1 - 1) * P + steps.per_quarter)
               if k0 < k1 else None)
    return samples, quarter


@dataclass(frozen=True)
class RunSpec:
    """Every physical and protocol number of one run, in cgs (see config.yaml)."""

    mu: float
    seed: int
    cycles: int
    n_mobile: int
    d_small: float
    d_big: float
    small_fraction: float
    density: float
    kn: float
    gamma_n: float
    pressure: float
    strain_amplitude: float
    strain_rate: float
    timestep: float
    compaction_time: float
    settle_time: float
    compaction_mu: float
    spin: float
    transient_cycles: int
    window_cycles: int
    samples_per_cycle: int
    chunk_cycles: int
    ranks: int = 1
    window_start: int | None = None  # first window cycle; None: right after the transient
    # How the engine moves the bottom and side walls along the drive (chunk.in.j2,
    # docs/model-choices.md "The walls' drive"): "oscillator", each wall disk an undamped
    # oscillator on the drive's orbit; "move", fix move with formulas of t, the drive of
    # runs made before it, kept so that they can be extended and compared.
    wall_drive: str = "oscillator"

    @property
    def period(self) -> float:
        return cycle_period(self.strain_amplitude, self.strain_rate)

    @property
    def steps(self) -> Steps:
        return protocol_steps(self.period, self.timestep, self.samples_per_cycle)

    @property
    def window(self) -> tuple[int, int]:
        """Measurement window [w0, w1) in cycles, from ``window_start`` (config
        ``sampling.window_at``, resolved by ``place_window``), right after the
        discarded transient when that is unset."""
        w0 = self.transient_cycles if self.window_start is None else self.window_start
        return w0, w0 + self.window_cycles

    @property
    def d_mean(self) -> float:
        return self.small_fraction * self.d_small + (1 - self.small_fraction) * self.d_big

    @property
    def inertial_number(self) -> float:
        return inertial_number(self.strain_rate, self.d_mean, self.pressure, self.density)

    @property
    def ke_limit(self) -> float:
        """Kinetic energy per mobile atom (erg) that no stable run reaches: a big disk
        at ten times the pressure velocity scale sqrt(P / rho)."""
        speed = 10 * math.sqrt(self.pressure / self.density)
        return 0.5 * disk_mass(self.d_big, self.density) * speed**2

    @property
    def settled_ke_limit(self) -> float:
        """Kinetic energy per mobile disk (erg) below which the prepared pack is at
        rest: a small disk at 2 % of sqrt(P / rho) (6 cm/s at the paper's pressure;
        a settled pack is two orders of magnitude below, a pack still compacting
        one above)."""
        speed = 0.02 * math.sqrt(self.pressure / self.density)
        return 0.5 * disk_mass(self.d_small, self.density) * speed**2

    def check_settled(self, ke_per_atom: float) -> None:
        """Raise ValueError, naming the config keys, if the pack still moves at the end
        of the preparation (the shear would start from a pack not yet compacted)."""
        if not ke_per_atom <= self.settled_ke_limit:
            raise ValueError(
                f"the pack is still moving at the end of the preparation (kinetic energy "
                f"{ke_per_atom:.3g} erg per disk, at rest below {self.settled_ke_limit:.3g}):"
                f" raise protocol.compaction_time (now {self.compaction_time:g} s) or "
                f"protocol.settle_time (now {self.settle_time:g} s)")

    def seconds_to_steps(self, seconds: float) -> int:
        return max(1, round(seconds / self.timestep))
