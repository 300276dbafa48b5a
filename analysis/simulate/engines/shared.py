"""What the engine adapters share: running an engine binary so that its errors reach
the caller, and the steps of a preparation (generate the scene, render the template, run).
Each adapter passes its own data writer, parameter builder, renderer and runner."""

import itertools
import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np

from analysis.common.dumps import RECORD_HEADER, RECORD_MAGIC, iter_record_frames
from analysis.simulate.engines import EngineError
from analysis.simulate.scene import build_scene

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


def version_banner(log_text: str, engine: str) -> str:
    """The log's version line, which begins with the engine's name and "(", e.g.
    'LAMMPS (29 Sep 2021 - Update 2)'; ValueError if the log has none."""
    for line in log_text.splitlines():
        if line.startswith(f"{engine} ("):
            return line.strip()
    raise ValueError(f"no '{engine} (...)' version line in the log")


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


# What makes an MPI-built engine take itself for a rank of a parallel launch: inside
# an srun step (a SLURM group job's analysis runs in one) a plain `lmp` started with
# these tries to join the step's PMI, fails and prints nothing.
LAUNCH_VARIABLES = ("SLURM_", "PMIX_", "PMI_", "OMPI_")


def engine_env(ranks: int = 1) -> dict:
    """The environment an engine runs in: one OpenMP thread per rank, and no
    PYTHONPATH or PYTHONHOME, so that the engine's embedded Python (the LAMMPS contact
    sampler) finds Debian's numpy and lammps modules, not the caller's. One rank runs
    as an MPI singleton, without the launch variables of an enclosing srun step;
    several keep them, since their launcher (srun in an allocation) needs them."""
    dropped = ("PYTHONPATH", "PYTHONHOME")
    env = {k: v for k, v in os.environ.items() if k not in dropped
           and (ranks > 1 or not k.startswith(LAUNCH_VARIABLES))}
    env["OMP_NUM_THREADS"] = "1"
    return env


def run_process(cmd: list[str], engine: str, errors: re.Pattern, input_file, log_file,
                cwd=None, on_step=None, poll_seconds: float = 5.0, ranks: int = 1) -> str:
    """Run the engine command ``cmd``; return its log text, or raise EngineError with
    the lines of the log and output that match ``errors`` (those starting with ERROR
    fail the run, as does a non-zero exit code).

    ``on_step(step)`` is called every ``poll_seconds`` with the latest thermo step,
    so a caller can report progress during a long chunk.
    """
    log = Path(cwd or ".", log_file)
    with subprocess.Popen(cmd, cwd=cwd, env=engine_env(ranks), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True) as proc:
        try:
            while True:
                try:
                    stdout, stderr = proc.communicate(timeout=poll_seconds)
                    break
                except subprocess.TimeoutExpired:
                    step = last_step(log)
                    if on_step is not None and step is not None:
                        on_step(step)
        except BaseException:  # stopped (SIGTERM) or interrupted: the engine goes too
            proc.kill()
            raise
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
                        spec.small_fraction, spec.strain_amplitude, spec.spin)
    write_data(scene, workdir / names["data"])
    p = params(spec, scene.width, names)
    p.data_file = names["data"]
    (workdir / names["input"]).write_text(render(template_dir, "prepare.in.j2", p))
    run(names["input"], names["log"], ranks=spec.ranks, cwd=workdir)
    return json.loads((workdir / names["geometry"]).read_text())


def rank_record_path(path, rank: int) -> Path:
    """Where MPI rank ``rank`` writes its share of the record file ``path``."""
    path = Path(path)
    return path.with_name(f"{path.name}.rank{rank}")


def merge_rank_records(path, ranks: int) -> None:
    """Join the record files that ``ranks`` MPI ranks wrote for ``path`` (each its own
    pairs, frame by frame at the same steps) into the record file ``path``.

    Each frame's records come out with id1 < id2, sorted by (id1, id2), so the file
    is the same whatever the number of ranks. Raises EngineError when the ranks'
    frames disagree or a pair comes from two ranks. No rank file at all (nothing was
    due in the chunk) gives a file without frames. The rank files are removed once
    the joined file is in place."""
    path = Path(path)
    parts = [rank_record_path(path, r) for r in range(ranks)]
    present = [p.exists() for p in parts]
    if any(present) and not all(present):
        raise EngineError(f"{path}: rank file(s) missing: "
                          f"{[str(p) for p, ok in zip(parts, present) if not ok]}")
    tmp = path.with_name(f".{path.name}.part")
    try:
        with open(tmp, "wb") as out:
            out.write(RECORD_MAGIC)
            streams = [iter_record_frames(p) for p in parts] if all(present) else []
            for frames in itertools.zip_longest(*streams):
                out.write(_joined_frame(path, frames))
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    for part in parts:
        part.unlink(missing_ok=True)


def _joined_frame(path, frames) -> bytes:
    """One frame of the joined file from the ranks' frames [(step, records)]."""
    if any(f is None for f in frames):
        raise EngineError(f"{path}: the ranks wrote different numbers of frames")
    steps = {step for step, _ in frames}
    if len(steps) != 1:
        raise EngineError(f"{path}: the ranks wrote frames of different steps "
                          f"{sorted(steps)}")
    records = _sorted_pairs(path, np.concatenate([r for _, r in frames]))
    return np.array([(steps.pop(), records.size)], RECORD_HEADER).tobytes() + records.tobytes()


def _sorted_pairs(path, records: np.ndarray) -> np.ndarray:
    """``records`` with id1 < id2, sorted by (id1, id2); each pair at most once."""
    records = records.copy()
    low = np.minimum(records["id1"], records["id2"])
    records["id2"] = np.maximum(records["id1"], records["id2"])
    records["id1"] = low
    records = records[np.lexsort((records["id2"], records["id1"]))]
    same = (np.diff(records["id1"]) == 0) & (np.diff(records["id2"]) == 0)
    if same.any():
        k = int(np.flatnonzero(same)[0])
        raise EngineError(f"{path}: the pair ({records['id1'][k]}, {records['id2'][k]}) "
                          "was sampled twice in one frame (by two MPI ranks)")
    return records
