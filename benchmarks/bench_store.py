"""Throughput and peak memory of the trajectory store's dump conversion, against the
time ``pandas.read_csv`` (C engine) alone takes to parse the same file.

Feeds: docs/long-runs.md (the store's conversion rate);
    job_resources.STORE_SECONDS_PER_ATOM_FRAME's bound.

Inputs are synthetic dumps in the engine's exact text format (``format float %.12g``,
local lines ending with a space), written once into a scratch directory:
- contacts: a local dump of 2000 contacts a sample (the pair ids, signed normal force,
  tangential force of the templates' samples dump) over 201 samples (1x, ~15 MB) and
  2001 samples (10x), converted by ``netcdf.write_contacts`` into contacts.nc;
- atoms: a per-atom strobe dump of 10^4 atoms (id xu yu c_ncontact f_omega_cycle),
  20 frames (1x, ~12 MB) and 200 frames (10x), converted by ``netcdf.write_traj``.

Baseline: ``pandas.read_csv(path, sep=" ", header=None, names=..., comment="I")``,
which parses every numeric line of the file into a DataFrame and skips the ``ITEM:``
lines: the bare parse the target (conversion <= 2x of it) refers to. Times are the
best of ``--repeat`` interleaved runs (the machine is shared); "read" is the reader's
checked parse alone, the conversion minus the netCDF writing. Peak memory is measured in a fresh
subprocess per conversion: the peak resident set (VmHWM; interpreter and libraries
included) and the tracemalloc peak of the conversion alone (numpy and
pandas buffers are traced). Target: flat within 20% from 1x to 10x.

Run:  .venv/bin/python benchmarks/bench_store.py [--scales 1 10] [--repeat 5] [--dir D]
Prints figures, asserts nothing.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import netCDF4  # noqa: E402

from analysis.common import digests

from analysis.common import dumps

from analysis.store import netcdf  # noqa: E402
from analysis.simulate.engines import lammps  # noqa: E402

P, S = 2500, 20  # steps per cycle, samples per cycle
CONTACTS, CYCLES_1X = 2000, 10  # a window of 10 cycles: 201 samples at 1x
ATOMS, FRAMES_1X = 10_000, 20
BOX = ("ITEM: BOX BOUNDS ff ff pp\n"
       "-7.8907050448999998e+00 2.8675314735800001e+01\n"
       "-2.7999999999999998e+00 4.1872216016000003e+01\n"
       "-5.0000000000000000e-01 5.0000000000000000e-01\n")
ATTRS = dict(mu=0.3, seed=1, scene="bench", engine="lammps", engine_version="LAMMPS",
             config_sha256="0" * 64, git_commit="bench", pressure=98100.0,
             strain_amplitude=0.05, strain_rate=0.1, timestep=4e-5, n_mobile=ATOMS)
VARIANTS = 8  # distinct frame bodies, cycled through (keeps generation fast)

# The text dump local of contacts (LIGGGHTS's form; LAMMPS now writes record files).
TEXT_CONTACTS = {"id1": "c_pair_ids[1]", "id2": "c_pair_ids[2]",
                 "fn": "c_pair_forces[1]", "ft": "c_pair_forces[2]"}

def contact_bodies(rng):
    bodies = []
    for _ in range(VARIANTS):
        a = rng.integers(1, ATOMS + 1, CONTACTS)
        b = (a + rng.integers(0, ATOMS - 1, CONTACTS)) % ATOMS + 1
        fn, ft = rng.normal(1e5, 5e4, CONTACTS), rng.uniform(0, 2e4, CONTACTS)
        bodies.append("".join(f"{x} {y} {u:.12g} {v:.12g} \n"
                              for x, y, u, v in zip(a, b, fn, ft)))
    return bodies


def atom_bodies(rng):
    bodies = []
    for _ in range(VARIANTS):
        x, y = rng.uniform(-5, 120, ATOMS), rng.uniform(0, 100, ATOMS)
        c, w = rng.integers(0, 7, ATOMS), rng.normal(0, 0.1, ATOMS)
        bodies.append("".join(f"{i + 1} {u:.12g} {v:.12g} {n} {o:.12g}\n"
                              for i, (u, v, n, o) in enumerate(zip(x, y, c, w))))
    return bodies


def write_contacts_dump(path, samples, bodies):
    """The samples dump of a window starting at cycle 1 (steps P, P + P/S, ...)."""
    head = ("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ENTRIES\n" + f"{CONTACTS}\n{BOX}"
            "ITEM: ENTRIES c_pair_ids[1] c_pair_ids[2] c_pair_forces[1] c_pair_forces[2] \n")
    with open(path, "w") as fh:
        for k in range(samples):
            fh.write(head.format(P + k * (P // S)) + bodies[k % VARIANTS])


def write_atoms_dump(path, frames, bodies):
    """Strobe frames at steps P, 2P, ..."""
    head = ("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n" + f"{ATOMS}\n{BOX}"
            "ITEM: ATOMS id xu yu c_ncontact f_omega_cycle\n")
    with open(path, "w") as fh:
        for k in range(frames):
            fh.write(head.format((k + 1) * P) + bodies[k % VARIANTS])


def write_initial(path):
    r = np.where(np.arange(ATOMS) % 3 == 0, 0.7, 0.5)
    rows = "".join(f"{i + 1} {1 + (i % 3 == 0)} {r[i]:.12g} {np.pi * r[i]**2:.12g} "
                   f"{i * 0.01:.12g} {i * 0.02:.12g} 3\n" for i in range(ATOMS))
    path.write_text(f"ITEM: TIMESTEP\n8750\nITEM: NUMBER OF ATOMS\n{ATOMS}\n{BOX}"
                    f"ITEM: ATOMS id type radius mass xu yu c_ncontact\n{rows}")


def convert(kind, dump, scale, out):
    """The conversion under test; returns the number of rows converted."""
    if kind == "contacts":
        cycles = CYCLES_1X * scale
        netcdf.write_contacts(out, [dump], columns=TEXT_CONTACTS, steps_per_cycle=P,
                             samples_per_cycle=S, window=(1, 1 + cycles), gamma0=0.05,
                             n_atoms=ATOMS, attrs=ATTRS)
        return CONTACTS * (cycles * S + 1)
    frames = FRAMES_1X * scale
    netcdf.write_traj(out, dump.with_name("initial_atoms.dump"), [dump],
                     static_columns=lammps.STATIC_COLUMNS, strobe_columns=lammps.STROBE_COLUMNS,
                     steps_per_cycle=P, transient=1, cycles=frames, period=2.0, attrs=ATTRS)
    return ATOMS * frames


def baseline(dump):
    """The bare parse: every numeric line into a DataFrame, ``ITEM:`` lines skipped
    as comments. Both dumps have 5 fields a line (contacts: 4 values and the empty
    field after the trailing space)."""
    return pd.read_csv(dump, sep=" ", header=None, names=range(5), comment="I", engine="c")


def read_only(kind, dump, scale):
    """The checked read alone (what the conversion does before writing)."""
    if kind == "contacts":
        blocks = netcdf.iter_contact_samples(
            [dump], columns=TEXT_CONTACTS, steps_per_cycle=P, samples_per_cycle=S,
            window=(1, 1 + CYCLES_1X * scale), n_atoms=ATOMS)
    else:
        blocks = dumps.read_sequence([dump], lammps.STROBE_COLUMNS, "atom",
                                     range(P, FRAMES_1X * scale * P + 1, P), rows=ATOMS)
    for _ in blocks:
        pass


def best_of(repeat, *fns):
    """The best time of each function, run in turn ``repeat`` times (interleaved, so
    that a slow spell of the shared machine hits them alike)."""
    times = [[] for _ in fns]
    for _ in range(repeat):
        for fn, t in zip(fns, times):
            start = time.perf_counter()
            fn()
            t.append(time.perf_counter() - start)
    return [min(t) for t in times]


def memory(kind, dump, scale, out):
    """Peak memory of one conversion in a fresh interpreter: the peak resident set
    (VmHWM, which unlike ru_maxrss does not inherit the parent's peak across fork and
    exec) before and after converting, and the tracemalloc peak of a second run."""
    code = f"""
import json, sys, tracemalloc
sys.path.insert(0, {str(Path(__file__).parent)!r})
import bench_store as b
from pathlib import Path
def hwm():
    status = open("/proc/self/status").read()
    return int(status.split("VmHWM:")[1].split()[0])
before = hwm()
b.convert({kind!r}, Path({str(dump)!r}), {scale}, Path({str(out)!r}))
after = hwm()
tracemalloc.start()
b.convert({kind!r}, Path({str(dump)!r}), {scale}, Path({str(out)!r}))
peak = tracemalloc.get_traced_memory()[1]
print(json.dumps(dict(before=before, after=after, traced=peak)))
"""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    return json.loads(result.stdout)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scales", type=int, nargs="+", default=[1, 10])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--dir", type=Path, default=None,
                        help="scratch directory for the dumps (default: a temporary one)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(dir=args.dir) as tmp:
        tmp = Path(tmp)
        rng = np.random.default_rng(0)
        bodies = {"contacts": contact_bodies(rng), "atoms": atom_bodies(rng)}
        write_initial(tmp / "initial_atoms.dump")
        print(f"numpy {np.__version__}, pandas {pd.__version__}, netCDF4 "
              f"{netCDF4.__version__}, read blocks of {dumps.DEFAULT_BLOCK_BYTES >> 10} KiB")
        print(f"{'dump':>8} {'scale':>5} {'MB':>7} {'rows':>10} {'read_csv s':>10} "
              f"{'read s':>7} {'convert s':>9} {'ratio':>5} {'MB/s':>6} {'rows/s':>9} "
              f"{'peak RSS MiB':>12} {'traced MiB':>10} {'output MB':>9} {'digest':>8}")
        for kind in ("contacts", "atoms"):
            for scale in args.scales:
                dump = tmp / f"{kind}{scale}.dump"
                if kind == "contacts":
                    write_contacts_dump(dump, CYCLES_1X * scale * S + 1, bodies[kind])
                else:
                    write_atoms_dump(dump, FRAMES_1X * scale, bodies[kind])
                out = tmp / f"{kind}{scale}.nc"
                mb = dump.stat().st_size / 1e6
                rows = convert(kind, dump, scale, out)
                t_parse, t_read, t_convert, t_digest = best_of(
                    args.repeat, lambda: baseline(dump),
                    lambda: read_only(kind, dump, scale),
                    lambda: convert(kind, dump, scale, out),
                    lambda: digests.digest(out))
                mem = memory(kind, dump, scale, out)
                print(f"{kind:>8} {scale:>5} {mb:>7.1f} {rows:>10.3e} {t_parse:>10.3f} "
                      f"{t_read:>7.3f} {t_convert:>9.3f} {t_convert / t_parse:>5.2f} "
                      f"{mb / t_convert:>6.0f} {rows / t_convert:>9.3e} "
                      f"{mem['after'] / 1024:>12.1f} "
                      f"{mem['traced'] / 2**20:>10.1f} {out.stat().st_size / 1e6:>9.1f} "
                      f"{t_digest / t_convert:>8.1%}")
                dump.unlink()
        print("read: the reader's checked parse alone; ratio: conversion time / read_csv "
              "time on the same file (target <= 2); "
              "rows: contact records or atom rows; peak RSS: of a fresh process doing one "
              "conversion (imports included: about "
              f"{mem['before'] / 1024:.0f} MiB before converting); traced: tracemalloc "
              "peak of the conversion alone (target: flat within 20% from 1x to 10x); "
              "digest: the time to digest the output (analysis.common.digests), which the "
              "conversion does once, over the conversion's time (target < 2%).")


if __name__ == "__main__":
    main()
