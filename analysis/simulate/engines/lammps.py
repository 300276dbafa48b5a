"""LAMMPS adapter: the inputs the templates need, and how to run the Debian ``lmp``
binary so that its errors reach the caller (the scene's data file, which both engines
read, is ``analysis.common.data_file``)."""

import math
import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import asdict
from pathlib import Path
from types import SimpleNamespace

import jinja2
import numpy as np

from analysis.common.data_file import write_data
from analysis.common.dumps import RECORD_COLUMNS, RECORD_DTYPE, RECORD_HEADER, RECORD_MAGIC
from analysis.simulate.engines import EngineError, shared  # noqa: F401 (EngineError: adapter API)
from analysis.simulate.protocol import RunSpec, chunk_bounds, disk_mass, window_outputs
from analysis.simulate.scene import box_width

# The executable: Debian's `lmp` unless SHEAR_LAMMPS names another (a cluster's module).
BINARY = os.environ.get("SHEAR_LAMMPS", "lmp")
# What the templates use: gran/hertz/history, fix rigid, the force-time sampler.
REQUIRED_PACKAGES = ("GRANULAR", "RIGID", "PYTHON")
TESTED_VERSION = "29 Sep 2021"


def _common(spec: RunSpec, scene_width: float) -> dict:
    p = asdict(spec)
    p.update(
        steps=spec.steps, period=spec.period, width=scene_width, skin=0.3 * spec.d_small,
        thermo_every=spec.steps.per_cycle // 4, ke_limit=f"{spec.ke_limit:.6g}",
        halt_every=100,
        bottom_y=0.0,
        # Between the two disk masses: the drive's springs go by size.
        split_mass=f"{disk_mass(0.5 * (spec.d_small + spec.d_big), spec.density):.12g}",
    )
    return p


def prepare_params(spec: RunSpec, scene_width: float, files: dict) -> SimpleNamespace:
    """Parameters of the preparation. The top wall falls onto the loose pack at most
    at 0.3 sqrt(P / rho), the pressure's own velocity scale (94 cm/s at the paper's
    parameters), which keeps the impact's overlaps within the contact law's range."""
    p = _common(spec, scene_width)
    p.update(compaction_speed=f"{0.3 * np.sqrt(spec.pressure / spec.density):.4g}",
             compaction_steps=spec.seconds_to_steps(spec.compaction_time),
             settle_steps=spec.seconds_to_steps(spec.settle_time), files=files)
    return SimpleNamespace(**p)


def chunk_params(spec: RunSpec, scene_width: float, chunk: int, geometry: dict,
                 files: dict, bare: bool = False) -> SimpleNamespace:
    """Parameters of shear chunk ``chunk`` (0-based), with its window outputs.
    ``bare`` renders the same physics without any output, the benchmark's reference
    for output cost."""
    c0, c1 = chunk_bounds(spec.cycles, spec.chunk_cycles)[chunk]
    steps = spec.steps
    samples, quarter = window_outputs((c0, c1), spec.window, steps)
    end = c1 * steps.per_cycle
    wall_every = max(d for d in range(1, 11) if steps.per_sample % d == 0)
    p = _common(spec, scene_width)
    p.update(chunk=chunk, first_cycle=c0, last_cycle=c1, start_step=c0 * steps.per_cycle,
             end_step=end, samples=samples, quarter=quarter,
             pivot=f"{geometry['pivot']:.12g}", wall_every=wall_every,
             wall_repeat=steps.per_sample // wall_every, files=files, bare=bare,
             sampler_every=steps.per_sample if samples else steps.per_cycle)
    return SimpleNamespace(**p)


def sampler_params(chunk: SimpleNamespace) -> SimpleNamespace:
    """Parameters of the chunk's force-time contact sampler
    (templates/lammps/contact_sampler.py.j2): the record format and the record files
    it writes, each with its steps: the contacts at every cycle start of the chunk
    (steps c0 P + P .. c1 P) and the window's samples."""
    P = chunk.steps.per_cycle
    streams = [SimpleNamespace(file=chunk.files["cycle_contacts"], first=chunk.start_step + P,
                               last=chunk.end_step, every=P)]
    if chunk.samples:
        streams.append(SimpleNamespace(file=chunk.files["samples"], first=chunk.samples.first,
                                       last=chunk.samples.last, every=chunk.steps.per_sample))
    return SimpleNamespace(magic=repr(RECORD_MAGIC), record_dtype=repr(RECORD_DTYPE.descr),
                           header_dtype=repr(RECORD_HEADER.descr), streams=streams)


def end_of_step_reading(every: int, first: int, contacts: str, atoms: str | None = None) -> str:
    """Input commands that read the contacts the way the templates did before the
    force-time sampler, for cross-checks of it (tests, benchmarks): a ``dump local``
    of pair/local (ids, normal force, tangential force vector and magnitude) every
    ``every`` steps from step ``first``, evaluated at the end of the step, and
    optionally the per-atom state an independent reconstruction needs. %.17g text."""
    lines = [
        "compute         eos_ids all property/local patom1 patom2 cutoff radius",
        "compute         eos_forces all pair/local force p1 p2 p4 cutoff radius",
        f"dump            eos all local {every} {contacts} c_eos_ids[1] c_eos_ids[2] "
        "c_eos_forces[1] c_eos_forces[2] c_eos_forces[3] c_eos_forces[4]",
        f"dump_modify     eos delay {first} format float %.17g"]
    if atoms:
        lines += [f"dump            eos_atoms all custom {every} {atoms} id mass radius x y "
                  "vx vy omegaz fx fy tqz",
                  f"dump_modify     eos_atoms delay {first} sort id format float %.17g"]
    return "\n".join(lines) + "\n"


# The columns of end_of_step_reading's contact dump, as the store reads them.
END_OF_STEP_COLUMNS = {"id1": "c_eos_ids[1]", "id2": "c_eos_ids[2]",
                       "fn": "c_eos_forces[1]", "ft": "c_eos_forces[4]"}

CHUNK_OUTPUTS = ("restart", "strobe", "cycle_contacts", "quarter", "samples", "wall", "drive")
# The chunk outputs that hold contact records, joined from the MPI ranks' files.
RECORD_OUTPUTS = ("cycle_contacts", "samples")
CONTACT_READING = (
    "at force time: compute pair/local evaluated by a fix python/invoke post_force "
    "callback, with the half-step velocities and the updated contact history the force "
    "computation used (the force the engine applied, sliding contacts on the Coulomb "
    "cap to round-off); exact float64")


def run_preparation(workdir, spec: RunSpec, template_dir, names: dict) -> dict:
    """Generate the run's scene, render and run the preparation in ``workdir``.

    ``names`` gives the file names (in ``workdir``) of data, input, log, atoms,
    geometry and restart. Returns the geometry the preparation measured
    (pivot height, bottom-wall position, final kinetic energy per disk).
    """
    return shared.prepare(workdir, spec, template_dir, names, write_data=write_data,
                          params=prepare_params, render=render, run=run)


def run_chunk(workdir, spec: RunSpec, template_dir, chunk: int, geometry: dict, names: dict,
              *, bare: bool = False, on_step=None) -> None:
    """Render and run shear chunk ``chunk`` in ``workdir``; ``names`` gives input, log,
    previous_restart and every one of CHUNK_OUTPUTS."""
    workdir = Path(workdir)
    names = dict(names, sampler=Path(names["input"]).stem + ".sampler.py")
    params = chunk_params(spec, box_width(spec.n_mobile), chunk, geometry, names, bare=bare)
    (workdir / names["input"]).write_text(render(template_dir, "chunk.in.j2", params))
    if not bare:
        (workdir / names["sampler"]).write_text(
            render(template_dir, "contact_sampler.py.j2", sampler_params(params)))
        for key in RECORD_OUTPUTS:  # a redone chunk must not append to a killed one's files
            for rank in range(spec.ranks):
                shared.rank_record_path(workdir / names[key], rank).unlink(missing_ok=True)
    run(names["input"], names["log"], ranks=spec.ranks, cwd=workdir, on_step=on_step)
    if not bare:
        for key in RECORD_OUTPUTS:
            shared.merge_rank_records(workdir / names[key], spec.ranks)


def render(template_dir, name: str, params: SimpleNamespace) -> str:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(template_dir)),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True)
    return env.get_template(name).render(p=params)


def command(input_file, log_file, ranks: int) -> list[str]:
    """The command line; under MPI only when more than one rank is asked for."""
    lmp = [BINARY, "-in", str(input_file), "-log", str(log_file), "-screen", "none",
           "-nocite"]
    return shared.mpi_launcher(ranks) + lmp


_ERROR = re.compile(r"^(ERROR.*|.*Fix halt condition.*)$", re.M)
_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms")
_LOOP_CPU = re.compile(r"Loop time of ([0-9.eE+-]+) on .*\n(?:.*\n){0,3}?\s*([0-9.]+)% CPU use")
last_step = shared.last_step


def run(input_file, log_file, ranks: int = 1, cwd=None, on_step=None,
        poll_seconds: float = 5.0) -> None:
    """Run LAMMPS; raise EngineError with the engine's own error lines on failure.

    ``on_step(step)`` is called every ``poll_seconds`` with the latest thermo step,
    so a caller can report progress during a long chunk.
    """
    shared.run_process(command(input_file, log_file, ranks), "LAMMPS", _ERROR, input_file,
                       log_file, cwd=cwd, on_step=on_step, poll_seconds=poll_seconds,
                       ranks=ranks)

# What the templates dump, as {common name: LAMMPS column}. The store reads dumps
# through these maps, so after it nothing knows which engine wrote them.
STATIC_COLUMNS = {"id": "id", "type": "type", "radius": "radius", "mass": "mass",
                  "x": "xu", "y": "yu", "ncontacts": "c_ncontact"}
STROBE_COLUMNS = {"id": "id", "x": "xu", "y": "yu", "ncontacts": "c_ncontact",
                  "omega_mean": "f_omega_cycle"}
QUARTER_COLUMNS = {"id": "id", "x": "xu", "y": "yu", "ncontacts": "c_ncontact",
                   "omega_mean": "f_omega_quarter"}
# The contact record files' fields (analysis.common.dumps.RECORD_DTYPE): fn is the normal
# force with damping (signed: negative while a damped contact opens); ft the magnitude
# of the tangential force.
CYCLE_CONTACT_COLUMNS = RECORD_COLUMNS  # the per-cycle contacts are records too


def check_installation() -> list[str]:
    """Refuse a LAMMPS that cannot run the templates, before any job starts: raise
    EngineError naming the executable and what it lacks; return warnings (a version
    other than the one the workflow was measured with)."""
    path = shutil.which(BINARY)
    if path is None:
        raise EngineError(f"LAMMPS: no executable {BINARY!r} on PATH (install Debian's "
                          "lammps, or set SHEAR_LAMMPS to the LAMMPS to use)")
    help_text = subprocess.run([path, "-h"], capture_output=True, text=True,
                               env=shared.engine_env()).stdout
    packages = (help_text.split("Installed packages:")[1].split("List of")[0].split()
                if "Installed packages:" in help_text else [])
    missing = [p for p in REQUIRED_PACKAGES if p not in packages]
    if missing:
        raise EngineError(f"LAMMPS {path} lacks the package(s) {', '.join(missing)} that "
                          f"the templates use (it has: {' '.join(packages) or 'none'}); "
                          "install Debian's lammps or set SHEAR_LAMMPS to a build with "
                          f"{', '.join(REQUIRED_PACKAGES)}")
    _check_embedded_python(path)
    version = re.search(r"Simulator - (.*)", help_text)
    if version is None or TESTED_VERSION not in version.group(1):
        found = version.group(1).strip() if version else "an unknown version"
        return [f"LAMMPS {path} is {found}; the workflow was measured with "
                f"{TESTED_VERSION} (engine-notes): check its contact law and outputs"]
    return []


def _check_embedded_python(path) -> None:
    """The force-time sampler runs in LAMMPS's embedded Python, which must import
    numpy and the lammps module (Debian: python3-numpy, python3-lammps)."""
    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "check.py").write_text("import lammps, numpy\n\n\ndef check():\n    pass\n")
        Path(tmp, "check.in").write_text("python check source check.py\n")
        proc = subprocess.run([path, "-in", "check.in", "-log", "none", "-nocite"], cwd=tmp,
                              capture_output=True, text=True, env=shared.engine_env())
    if proc.returncode != 0:
        why = [line for line in (proc.stdout + proc.stderr).splitlines() if "Error" in line]
        raise EngineError(f"LAMMPS {path}: its embedded Python cannot import numpy and "
                          f"the lammps module, which the contact sampler needs ("
                          f"{why[-1] if why else 'exit code ' + str(proc.returncode)}); "
                          "install Debian's python3-lammps and python3-numpy")


def engine_version(log_text: str) -> str:
    """The version banner on the first line of a LAMMPS log, e.g.
    'LAMMPS (29 Sep 2021 - Update 2)'."""
    return shared.version_banner(log_text, "LAMMPS")


def probe_params(mode: str, mu: float, files: dict, *, d1=1.0, d2=1.0, density=1.0,
                 kn=2e8, gamma_n=11900.0, timestep=4e-5, speed=10.0, overlap=0.01,
                 steps=100) -> SimpleNamespace:
    """Parameters of the two-disk probe (templates/lammps/probe.in.j2).

    ``collision`` starts disk 2 just out of contact, on the x axis, moving at -speed;
    ``slide`` and ``spin`` start it at overlap ``overlap`` and carry it round disk 1
    at constant distance with tangential speed ``speed``.
    """
    contact = 0.5 * (d1 + d2)
    start_x = contact + 1e-3 if mode == "collision" else contact - overlap
    return SimpleNamespace(
        mode=mode, mu=mu, files=files, d1=d1, d2=d2, density=density, kn=kn,
        gamma_n=gamma_n, timestep=timestep, speed=speed, overlap=overlap, steps=steps,
        start_x=start_x, start_y=0.0, orbit_period=2 * np.pi * start_x / speed)


def loop_times(log_text: str) -> tuple[float, int]:
    """(seconds, atom-steps) summed over every ``run`` of a log: the engine's own
    timing of its time-stepping loops, without start-up and file set-up."""
    loops = _LOOP.findall(log_text)
    return (sum(float(t) for t, _, _ in loops),
            sum(int(steps) * int(atoms) for _, steps, atoms in loops))


def cpu_seconds(log_text: str) -> float:
    """CPU seconds of the same loops: loop time times the engine's own "% CPU use".
    On a shared machine this is the cost that does not depend on the load."""
    loops = _LOOP_CPU.findall(log_text)
    if len(loops) != len(_LOOP.findall(log_text)):
        return math.nan  # a loop without its CPU line: no honest total
    return sum(float(t) * float(cpu) / 100 for t, cpu in loops)
