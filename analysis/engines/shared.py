"""What the engine adapters share: running an engine binary so that its errors reach
the caller, and the steps of a preparation (generate the scene, render the template, run).
Each adapter passes its own data writer, parameter builder, renderer and runner."""

import json
import os
import re
import subprocess
from pathlib import Path

from analysis.engines import EngineError
from analysis.scene import build_scene

_THERMO_STEP = re.compile(rb"^\s*(\d+)\s+[-0-9.eE+]+\s", re.M)


def last_step(log_path) -> int | None:
    """The latest timestep in the thermo output of a running log (reads its tail)."""
    try:
        with open(log_path, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            fh.seek(max(0, fh.tell() - 8192))
            steps = _THERMO_STEP.findall(fh.read())
    except FileNotFoundError:
        return None
    return int(steps[-1]) if steps else None


def mpi_launcher(ranks: int) -> list[str]:
    """The command prefix that starts ``ranks`` MPI ranks: none for one rank; inside a
    SLURM allocation ``srun`` (PMIx, which Debian's Open MPI speaks), since the SLURM
    executor hands a job only its allocation's id, not the node list ``mpirun`` needs,
    and srun places the ranks on the job's own cores; ``mpirun`` elsewhere."""
    if ranks <= 1:
        return []
    if "SLURM_JOB_ID" in os.environ:
        return ["srun", "--mpi=pmix", "--ntasks", str(ranks)]
    return ["mpirun", "-np", str(ranks), "--oversubscribe", "--allow-run-as-root",
            "--bind-to", "none"]


def run_process(cmd: list[str], engine: str, errors: re.Pattern, input_file, log_file,
                cwd=None, on_step=None, poll_seconds: float = 5.0) -> str:
    """Run the engine command ``cmd``; return its log text, or raise EngineError with
    the lines of the log and output that match ``errors`` (those starting with ERROR
    fail the run, as does a non-zero exit code).

    ``on_step(step)`` is called every ``poll_seconds`` with the latest thermo step,
    so a caller can report progress during a long chunk.
    """
    env = dict(os.environ, OMP_NUM_THREADS="1")
    log = Path(cwd or ".", log_file)
    with subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True) as proc:
        while True:
            try:
                stdout, stderr = proc.communicate(timeout=poll_seconds)
                break
            except subprocess.TimeoutExpired:
                step = last_step(log)
                if on_step is not None and step is not None:
                    on_step(step)
    text = log.read_text(errors="replace") if log.exists() else ""
    found = errors.findall(text + stdout + stderr)
    if proc.returncode != 0 or any(e.startswith("ERROR") for e in found):
        detail = "\n".join(dict.fromkeys(found)) or (stderr.strip()[-2000:] or
                                                     f"exit code {proc.returncode}")
        raise EngineError(f"{engine} failed on {input_file} (log {log}):\n{detail}")
    return text


def prepare(workdir, spec, template_dir, names: dict, *, write_data, params, render,
            run) -> dict:
    """Generate the run's scene, render and run the preparation in ``workdir``
    (``names``: file names of data, input, log, atoms, geometry and restart); return
    the geometry the preparation measured (pivot height, bottom-wall position, final
    kinetic energy per disk)."""
    workdir = Path(workdir)
    scene = build_scene(spec.n_mobile, spec.seed, spec.d_small, spec.d_big,
                        spec.small_fraction, spec.strain_amplitude)
    write_data(scene, workdir / names["data"])
    p = params(spec, scene.width, names)
    p.data_file = names["data"]
    (workdir / names["input"]).write_text(render(template_dir, "prepare.in.j2", p))
    run(names["input"], names["log"], ranks=spec.ranks, cwd=workdir)
    return json.loads((workdir / names["geometry"]).read_text())

