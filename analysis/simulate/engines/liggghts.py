"""LIGGGHTS adapter: the same scene, protocol and outputs as the LAMMPS adapter, on the
Debian ``liggghts`` binary (LIGGGHTS-PUBLIC 3.8.0, built on a 2013 LAMMPS).

What is engine-neutral (run parameters, rendering, log readers) comes from the LAMMPS
adapter, the data file from ``analysis.common.data_file``; what differs is here and in
templates/liggghts/:
- the contact law is given per type pair (``fix property/global``), with tangential
  damping off at mu = 0;
- per-contact forces come as vectors (``compute pair/gran/local``), so the per-cycle
  contact dumps' column map names the x and y components of fn and ft (the store
  takes the norm);
- there is no ``fix halt``: the kinetic-energy guard is checked here, on the thermo
  output, after the run;
- errors raised through MPI_Abort never reach a redirected stdout unless the binary
  runs unbuffered (``stdbuf -o0 -e0``).
Two differences of the physics stay (docs/engines.md): the Coulomb cap acts
on the spring part only, and the torque arm of a contact force is R - delta/2, not R.

Contact samples are not what ``compute pair/gran/local`` reports: a dump evaluates it
at the end of the step (PairGran::compute_pgl re-runs the contact kernel with the
full-step velocities and spins, without updating the history), so its normal force
and its tangential force (damping, and the cap re-applied against the full-step
normal force) are not the ones that were applied. The chunk template dumps, at each
sample step, the raw pairs with their shear history and the per-atom state, and
``exact_samples`` rebuilds from them the forces applied at force time and writes
them as contact records, the format the LAMMPS sampler writes (LIGGGHTS_NOTES.md).
"""

import os
import re
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from analysis.simulate.engines import EngineError, lammps, shared
from analysis.common.atom_types import ATOM_TYPE_NAMES
from analysis.common.contact_states import EPS
from analysis.common.data_file import write_data
from analysis.common.dumps import read_sequence, write_record_frame, write_record_magic
from analysis.simulate.protocol import RunSpec, chunk_bounds, window_outputs
from analysis.simulate.scene import box_width

# The executable: Debian's `liggghts` unless SHEAR_LIGGGHTS names another.
BINARY = os.environ.get("SHEAR_LIGGGHTS", "liggghts")
# The same on both engines: the chunk's outputs, the log readers, the renderer.
CHUNK_OUTPUTS, render = lammps.CHUNK_OUTPUTS, lammps.render
loop_times, cpu_seconds = lammps.loop_times, lammps.cpu_seconds


def check_installation() -> list[str]:
    """Refuse a missing LIGGGHTS before any job starts (its help lists no packages)."""
    if shutil.which(BINARY) is None:
        raise EngineError(f"LIGGGHTS: no executable {BINARY!r} on PATH (install Debian's "
                          "liggghts, or set SHEAR_LIGGGHTS to the LIGGGHTS to use)")
    return []
last_step = shared.last_step


def _model(p: SimpleNamespace, n_types: int = len(ATOM_TYPE_NAMES)) -> SimpleNamespace:
    """Add the contact law's per-type-pair tables: kt = 2/7 kn and gamma_t = gamma_n / 2,
    as LAMMPS derives them (2.0 / 7.0 * kn, 0.5 * gamma_n: the same doubles)."""
    pairs = n_types**2

    def table(value):
        return " ".join([repr(float(value))] * pairs)
    p.n_types = n_types
    p.kn_pairs, p.kt_pairs = table(p.kn), table(2.0 / 7.0 * p.kn)
    p.gamma_n_pairs, p.gamma_t_pairs = table(p.gamma_n), table(0.5 * p.gamma_n)
    return p


def prepare_params(spec: RunSpec, scene_width: float, files: dict) -> SimpleNamespace:
    """The LAMMPS preparation's parameters plus the contact law's tables."""
    return _model(lammps.prepare_params(spec, scene_width, files))


def raw_sample_files(files: dict) -> dict:
    """The engine's own sample dumps, from which ``exact_samples`` writes
    files["samples"]: the pairs with their history, and the per-atom state."""
    return {"samples_pairs": files["samples"] + ".pairs",
            "samples_atoms": files["samples"] + ".atoms"}


def chunk_params(spec: RunSpec, scene_width: float, chunk: int, geometry: dict,
                 files: dict, bare: bool = False) -> SimpleNamespace:
    """The LAMMPS chunk's parameters plus the contact law's tables, the raw sample
    dumps' names and the run segments after which finished window dumps are closed
    (LIGGGHTS has no way to point a dump past the chunk's end)."""
    files = {**files, **raw_sample_files(files)} if "samples" in files else files
    p = _model(lammps.chunk_params(spec, scene_width, chunk, geometry, files, bare=bare))
    stops = {p.end_step: []}
    for name, rng in (("samples", p.samples), ("quarter", p.quarter)):
        if rng is not None and rng.last < p.end_step and not bare:
            stops.setdefault(rng.last, []).append(name)
    p.segments = [SimpleNamespace(until=s, undump=stops[s]) for s in sorted(stops)]
    return p


def probe_params(mode: str, mu: float, files: dict, **kw) -> SimpleNamespace:
    """The two-disk probe of lammps.probe_params, for templates/liggghts/probe.in.j2."""
    return _model(lammps.probe_params(mode, mu, files, **kw), n_types=1)


def run_preparation(workdir, spec: RunSpec, template_dir, names: dict) -> dict:
    """As lammps.run_preparation; also refuse a preparation that blew up."""
    geometry = shared.prepare(workdir, spec, template_dir, names, write_data=write_data,
                              params=prepare_params, render=render, run=run)
    check_kinetic_energy(Path(workdir) / names["log"], spec)
    return geometry


def run_chunk(workdir, spec: RunSpec, template_dir, chunk: int, geometry: dict, names: dict,
              *, bare: bool = False, on_step=None) -> None:
    """As lammps.run_chunk; also refuse a chunk that blew up."""
    workdir = Path(workdir)
    params = chunk_params(spec, box_width(spec.n_mobile), chunk, geometry, names, bare=bare)
    (workdir / names["input"]).write_text(render(template_dir, "chunk.in.j2", params))
    run(names["input"], names["log"], ranks=spec.ranks, cwd=workdir, on_step=on_step)
    if not bare:
        check_kinetic_energy(workdir / names["log"], spec)
        samples, _ = window_outputs(chunk_bounds(spec.cycles, spec.chunk_cycles)[chunk],
                                    spec.window, spec.steps)
        if samples is not None:
            raw = {k: workdir / v for k, v in raw_sample_files(names).items()}
            stats = exact_samples(raw["samples_pairs"], raw["samples_atoms"],
                                  workdir / names["samples"], spec,
                                  range(samples.first, samples.last + 1,
                                        spec.steps.per_sample))
            with open(workdir / names["log"], "a") as log:
                log.write(reading_report(stats, spec.mu) + "\n")
            for path in raw.values():
                path.unlink()


def command(input_file, log_file, ranks: int) -> list[str]:
    """The command line, unbuffered so that errors raised through MPI_Abort reach the
    log and the caller; under MPI only when more than one rank is asked for (the
    templates then split the box along x only: the default grid was 6.5x slower)."""
    engine = ["stdbuf", "-o0", "-e0", BINARY, "-in", str(input_file), "-log",
              str(log_file), "-screen", "none", "-nocite"]
    return shared.mpi_launcher(ranks) + engine


_ERROR = re.compile(r"^(ERROR.*)$", re.M)


def run(input_file, log_file, ranks: int = 1, cwd=None, on_step=None,
        poll_seconds: float = 5.0) -> None:
    """Run LIGGGHTS; raise EngineError with the engine's own error lines on failure."""
    shared.run_process(command(input_file, log_file, ranks), "LIGGGHTS", _ERROR, input_file,
                       log_file, cwd=cwd, on_step=on_step, poll_seconds=poll_seconds,
                       ranks=ranks)


# Thermo rows of the templates: step time ke y_top wall_pressure ke_per_atom.
_THERMO = re.compile(r"^\s*(\d+)\s+(?:[-0-9.eE+]+\s+){4}([-0-9.eE+naif]+)\s*$", re.M)


def check_kinetic_energy(log_path, spec: RunSpec) -> None:
    """Raise EngineError when a thermo row's kinetic energy per disk exceeds the
    stability limit: what LAMMPS's ``fix halt`` does during the run, which LIGGGHTS
    3.8 lacks. The check sees every thermo row (a quarter cycle apart), so an unstable
    run is refused at the end of its job, not within 100 steps."""
    limit = spec.ke_limit
    for step, ke in _THERMO.findall(Path(log_path).read_text(errors="replace")):
        if not float(ke) <= limit:
            raise EngineError(f"LIGGGHTS run {log_path} is unstable: kinetic energy "
                              f"{float(ke):.3g} erg per disk at step {step}, above the "
                              f"limit {limit:.3g} (timestep too large?)")


# What the templates dump, as {common name: LIGGGHTS column}. pair/gran/local gives
# ids in columns 1-2, the normal force vector (with damping) in 4-6 and the
# tangential one in 7-9; in 2D the z components vanish, so fn / fn_y and ft / ft_y
# name the x and y components, whose norm the store takes.
STATIC_COLUMNS = lammps.STATIC_COLUMNS
STROBE_COLUMNS = lammps.STROBE_COLUMNS
QUARTER_COLUMNS = lammps.QUARTER_COLUMNS
# The per-cycle contact dumps (the samples are contact records: exact_samples).
CYCLE_CONTACT_COLUMNS = {"id1": "c_pairs[1]", "id2": "c_pairs[2]",
                         "fn": "c_pairs[4]", "fn_y": "c_pairs[5]",
                         "ft": "c_pairs[7]", "ft_y": "c_pairs[8]"}

CONTACT_READING = (
    "LIGGGHTS contact samples are rebuilt at force time from the engine's per-pair shear "
    "history and per-atom state at the sample step (half-step velocities v - dt/2 f/m "
    "and spins): fn is the normal force applied, ft the tangential spring force kt s "
    "applied after the Coulomb cap (so |ft| = mu |fn| exactly when the spring part "
    "reached the cap, the sliding state); the per-cycle contact dumps are the engine's "
    "end-of-step re-evaluation, unclipped to force time.")


# ------------------------------------------------------------ exact contact samples
# The raw dumps of the chunk template (templates/liggghts/chunk.in.j2).
_PAIR_COLUMNS = {"id1": "c_pairs[1]", "id2": "c_pairs[2]", "fn": "c_pairs[4]",
                 "fn_y": "c_pairs[5]", "ft": "c_pairs[7]", "ft_y": "c_pairs[8]",
                 "sx": "c_pairs[10]", "sy": "c_pairs[11]"}
_ATOM_COLUMNS = {k: k for k in ("id", "type", "radius", "mass", "x", "y", "vx", "vy",
                                "omegaz", "fx", "fy", "tqz")}
MOBILE_TYPES, TOP_TYPE, DRIVEN_TYPES = (1, 2), 4, (3, 5)


def half_step_state(a: dict, dt: float,
                    wall_drive: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vx, vy, omegaz) at force time and the effective masses, per atom (index =
    id - 1), from the end-of-step state: fix nve/sphere's final half kick undone on
    the mobile disks (I = m r^2 / 2 in 2D), fix rigid's on the top wall (its body
    force is the sum of its atoms' forces, its mass their sum; the contact damping
    sees the body mass), fix nve's on the driven walls when they are oscillators
    (their force is their spring's); walls driven by fix move keep their velocities."""
    mobile = np.isin(a["type"], MOBILE_TYPES)
    top = a["type"] == TOP_TYPE
    kicked = mobile | np.isin(a["type"], DRIVEN_TYPES) if wall_drive == "oscillator" else mobile
    v = np.column_stack([a["vx"], a["vy"]])
    w = a["omegaz"].copy()
    m = a["mass"]
    v[kicked] -= 0.5 * dt * np.column_stack([a["fx"], a["fy"]])[kicked] / m[kicked, None]
    w[mobile] -= dt * a["tqz"][mobile] / (a["radius"][mobile] ** 2 * m[mobile])
    m_eff = m.copy()
    if top.any():
        v[top, 1] -= 0.5 * dt * a["fy"][top].sum() / m[top].sum()
        m_eff[top] = m[top].sum()
    return v, w, m_eff


def force_time_forces(pairs: dict, atoms: dict, spec, dt: float) -> dict:
    """The contact forces LIGGGHTS applied at a sample step, per pair record (force on
    the first atom): the same arithmetic as its hertz/stiffness + tangential history
    kernel, fed with the force-time velocities and the post-cap shear history that
    the dump reports (the end-of-step re-evaluation leaves the history alone)."""
    order = np.argsort(atoms["id"])
    a = {k: v[order] for k, v in atoms.items()}
    v, w, m_eff = half_step_state(a, dt, spec.wall_drive)
    i = pairs["id1"].astype(np.int64) - 1
    j = pairs["id2"].astype(np.int64) - 1
    x = np.column_stack([a["x"], a["y"]])
    d = x[i] - x[j]
    r = np.hypot(d[:, 0], d[:, 1])
    en = d / r[:, None]
    ri, rj = a["radius"][i], a["radius"][j]
    deltan = ri + rj - r
    poly = np.sqrt(ri * rj / (ri + rj) * deltan)
    meff = m_eff[i] * m_eff[j] / (m_eff[i] + m_eff[j])
    kt = poly * (2.0 / 7.0 * spec.kn)
    gamma_t = 0.0 if spec.mu == 0 else poly * meff * 0.5 * spec.gamma_n
    vr = v[i] - v[j]
    vn = np.einsum("ij,ij->i", vr, en)
    vt = vr - vn[:, None] * en
    cri, crj = ri - 0.5 * deltan, rj - 0.5 * deltan
    wr = (cri * w[i] + crj * w[j]) / r
    vtr = np.column_stack([vt[:, 0] + d[:, 1] * wr, vt[:, 1] - d[:, 0] * wr])
    fn = poly * spec.kn * deltan - poly * meff * spec.gamma_n * vn
    spring = -kt[:, None] * np.column_stack([pairs["sx"], pairs["sy"]])
    capped = np.hypot(spring[:, 0], spring[:, 1]) >= spec.mu * (1 - EPS) * np.abs(fn)
    applied = spring - np.where(capped, 0.0, gamma_t)[:, None] * vtr
    return dict(i=i, j=j, en=en, fn=fn, spring=spring, applied=applied, capped=capped,
                cri=cri, crj=crj)


def atom_force_residual(f: dict, atoms: dict) -> float:
    """max |sum of the rebuilt contact forces and torques on a mobile disk - the
    force and torque the engine applied to it|, relative to the largest applied one:
    the independent check that the rebuilt forces are the applied ones."""
    order = np.argsort(atoms["id"])
    a = {k: v[order] for k, v in atoms.items()}
    n = a["id"].size
    force = f["fn"][:, None] * f["en"] + f["applied"]
    fx = np.bincount(f["i"], force[:, 0], n) - np.bincount(f["j"], force[:, 0], n)
    fy = np.bincount(f["i"], force[:, 1], n) - np.bincount(f["j"], force[:, 1], n)
    tor = f["en"][:, 0] * f["applied"][:, 1] - f["en"][:, 1] * f["applied"][:, 0]
    tq = -np.bincount(f["i"], f["cri"] * tor, n) - np.bincount(f["j"], f["crj"] * tor, n)
    mobile = np.isin(a["type"], MOBILE_TYPES)
    df = np.hypot(fx - a["fx"], fy - a["fy"])[mobile].max()
    dt = np.abs(tq - a["tqz"])[mobile].max()
    return float(max(df / np.hypot(a["fx"], a["fy"])[mobile].max(),
                     dt / max(np.abs(a["tqz"][mobile]).max(), 1e-300)))




def _frames(blocks):
    """(step, box, columns) of each frame of a read_sequence stream, one at a time."""
    for block in blocks:
        o = block.offsets
        for k in range(len(block)):
            yield (int(block.steps[k]), block.boxes[k],
                   {c: v[o[k]:o[k + 1]] for c, v in block.columns.items()})


def exact_samples(pairs_dump, atoms_dump, out, spec, steps) -> dict:
    """Write the contact record file ``out`` (``analysis.common.dumps``: each pair's
    ids and the magnitudes of its normal and tangential force) with the forces applied
    at force time, from the raw pair and per-atom dumps at ``steps``; return the
    reading's statistics over the records: how the engine's own end-of-step values
    would have classified them against the force-time state, and the force check's
    largest residual."""
    dt = spec.timestep
    stats = dict(records=0, sliding=0, read_sliding=0, slide_read_locked=0,
                 lock_read_sliding=0, over_cap=0, residual=0.0)
    pair_frames = _frames(read_sequence([pairs_dump], _PAIR_COLUMNS, "local", steps))
    atom_frames = _frames(read_sequence([atoms_dump], _ATOM_COLUMNS, "atom", steps))
    with open(out, "wb") as fh:
        write_record_magic(fh)
        for (step, _, pairs), (_, _, atoms) in zip(pair_frames, atom_frames):
            f = force_time_forces(pairs, atoms, spec, dt)
            # The norms of the vectors the text dump held, as the store took them.
            fn_vec = f["fn"][:, None] * f["en"]
            write_record_frame(fh, step, pairs["id1"], pairs["id2"],
                               np.hypot(fn_vec[:, 0], fn_vec[:, 1]),
                               np.hypot(f["spring"][:, 0], f["spring"][:, 1]))
            stats["residual"] = max(stats["residual"], atom_force_residual(f, atoms))
            if spec.mu > 0:
                cap = spec.mu * np.abs(f["fn"])
                read = (np.hypot(pairs["ft"], pairs["ft_y"])
                        >= spec.mu * (1 - EPS) * np.hypot(pairs["fn"], pairs["fn_y"]))
                over = np.hypot(f["applied"][:, 0], f["applied"][:, 1]) > cap * (1 + EPS)
                stats["records"] += f["fn"].size
                stats["sliding"] += int(f["capped"].sum())
                stats["read_sliding"] += int(read.sum())
                stats["slide_read_locked"] += int((f["capped"] & ~read).sum())
                stats["lock_read_sliding"] += int((~f["capped"] & read).sum())
                stats["over_cap"] += int((~f["capped"] & over).sum())
    return stats


def reading_report(stats: dict, mu: float) -> str:
    """The one log line that says how far the engine's own reading was from the
    force-time states of this chunk's samples."""
    n = stats["records"]
    if mu == 0 or n == 0:
        return (f"# contact samples rebuilt at force time (mu = {mu:g}: every touching "
                f"contact slides); force check residual {stats['residual']:.2e}")
    misread = stats["slide_read_locked"] + stats["lock_read_sliding"]
    return (f"# contact samples rebuilt at force time, mu = {mu:g}: {n} records, "
            f"{stats['sliding'] / n:.4f} sliding; the end-of-step dump would misread "
            f"{misread / n:.4f} of them ({stats['slide_read_locked']} sliding as locked, "
            f"{stats['lock_read_sliding']} locked as sliding); locked with the applied "
            f"|Ft| over mu |Fn| (damping on top of the spring): "
            f"{stats['over_cap'] / n:.4f}; force check residual {stats['residual']:.2e}")


def engine_version(log_text: str) -> str:
    """The version banner on the first line of a LIGGGHTS log, e.g.
    'LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled ...)'."""
    return shared.version_banner(log_text, "LIGGGHTS")
