"""LIGGGHTS adapter: the same scene, protocol and outputs as the LAMMPS adapter, on the
Debian ``liggghts`` binary (LIGGGHTS-PUBLIC 3.8.0, built on a 2013 LAMMPS).

What is engine-neutral (data file, run parameters, rendering, log readers) comes from
the LAMMPS adapter; what differs is here and in templates/liggghts/:
- the contact law is given per type pair (``fix property/global``), with tangential
  damping off at mu = 0;
- per-contact forces come as vectors (``compute pair/gran/local``), so the contact
  column maps name the x and y components of fn and ft (the store takes the norm);
- there is no ``fix halt``: the kinetic-energy guard is checked here, on the thermo
  output, after the run;
- errors raised through MPI_Abort never reach a redirected stdout unless the binary
  runs unbuffered (``stdbuf -o0 -e0``).
Two differences of the physics stay (README, LAMMPS and LIGGGHTS): the Coulomb cap acts
on the spring part only, and the torque arm of a contact force is R - delta/2, not R.
"""

import re
from pathlib import Path
from types import SimpleNamespace

from analysis.engines import EngineError, lammps, shared
from analysis.engines.lammps import (  # noqa: F401 (the adapter API: engine-neutral)
    ATOM_TYPES, CHUNK_OUTPUTS, atom_count, atom_types, cpu_seconds, loop_times, render,
    write_data)
from analysis.protocol import RunSpec
from analysis.scene import box_width

BINARY = "liggghts"
CONTACT_READING = ("at the end of the step: a dump local of compute pair/gran/local")
last_step = shared.last_step


def _model(p: SimpleNamespace, n_types: int = ATOM_TYPES) -> SimpleNamespace:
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


def chunk_params(spec: RunSpec, scene_width: float, chunk: int, geometry: dict,
                 files: dict, bare: bool = False) -> SimpleNamespace:
    """The LAMMPS chunk's parameters plus the contact law's tables."""
    return _model(lammps.chunk_params(spec, scene_width, chunk, geometry, files, bare=bare))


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
                       log_file, cwd=cwd, on_step=on_step, poll_seconds=poll_seconds)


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
CONTACT_COLUMNS = {"id1": "c_pairs[1]", "id2": "c_pairs[2]",
                   "fn": "c_pairs[4]", "fn_y": "c_pairs[5]",
                   "ft": "c_pairs[7]", "ft_y": "c_pairs[8]"}


def engine_version(log_text: str) -> str:
    """The version banner on the first line of a LIGGGHTS log, e.g.
    'LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled ...)'."""
    for line in log_text.splitlines():
        if line.startswith("LIGGGHTS ("):
            return line.strip()
    raise ValueError("no 'LIGGGHTS (...)' version line in the log")
