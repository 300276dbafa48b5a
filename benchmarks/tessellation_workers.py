"""Wall time of the streamed dynamics analysis against the number of processes that
tessellate ahead of its pass (``streaming.streamed_dynamics_dataset(workers=...)``),
side by side on one synthetic run (benchmarks/analysis_memory.py's writer).

Feeds: job_resources.DYNAMICS_SECONDS_PER_ATOM_FRAME and TESSELLATION_SHARE; docs/long-
    runs.md.

    .venv/bin/python benchmarks/tessellation_workers.py [--atoms 10000] [--frames 200]
        [--workers 0 1] [--repeat 3] [--dir D]

The counts are alternated ``--repeat`` times (the machine is shared); printed: each
count's median wall time and CPU time of the main process, and the ratio of the
medians to ``workers = 0``. On a machine of c cores at most c - 1 workers help.
Prints figures, asserts nothing.
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from analysis.dynamics import streaming  # noqa: E402
from analysis_memory import write_run  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--atoms", type=int, default=10_000, help="mobile disks")
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--workers", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--dir", type=Path, default=None)
    opts = parser.parse_args()
    with tempfile.TemporaryDirectory(dir=opts.dir or ROOT.parent) as tmp:
        d = Path(tmp)
        write_run(d, opts.atoms, opts.frames, 1)
        wall = {w: [] for w in opts.workers}
        cpu = {w: [] for w in opts.workers}
        for _ in range(opts.repeat):
            for w in opts.workers:
                t, c = time.perf_counter(), time.process_time()
                streaming.streamed_dynamics_dataset(d / "traj.nc", d / "cycle_contacts.nc",
                                                    workers=w)
                wall[w].append(time.perf_counter() - t)
                cpu[w].append(time.process_time() - c)
    base = np.median(wall[opts.workers[0]])
    print(f"streamed dynamics, {opts.atoms} mobile disks, {opts.frames} frames, "
          f"{os.cpu_count()} cores, medians of {opts.repeat} alternated runs")
    for w in opts.workers:
        print(f"  workers {w}: wall {np.median(wall[w]):7.1f} s, main-process CPU "
              f"{np.median(cpu[w]):7.1f} s, wall ratio {np.median(wall[w]) / base:.2f}")


if __name__ == "__main__":
    main()
