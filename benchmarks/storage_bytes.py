"""Bytes per disk per cycle of every file a finished scene keeps, by kind, measured on
its runs, and what they come to for a paper run (10^4 disks, 6e4 and 9e5 cycles) and
the paper's sweep: the baseline of issue 16 item 2 (a 6e4-cycle run in 8 GB, a 9e5 one
in 60 GB, the sweep in 1.5 TB).

Feeds: the bytes-per-output constants of shear_workflow/cost.py; docs/cost.md's disk
    table and docs/cluster.md.

    .venv/bin/python benchmarks/storage_bytes.py [--results results/default]
        [--config configs/paper.yaml]

Per run: the per-run netCDF files divided by atoms x their frames (traj.nc and
traj_quarter.nc rewritten in the encoding of --config's sampling.traj_format and
traj_bits; traj.nc and
cycle_contacts.nc by the kept frames, traj_quarter.nc and contacts.nc by the window's
cycles), and the engine directory's per-chunk files by kind: strobe frames and cycle
contact records per disk and cycle, quarter frames per disk and window cycle,
restarts per disk and chunk, logs, inputs and records per cycle. The medians over the
runs are printed, then scaled to the paper's scene by its atom count and each run's
cycles (from --config, with its keep_contact_samples, keep_cycle_dumps and
cycle_forces; a run that keeps no cycle dumps keeps two restarts; with
sampling.traj_period P > 1, traj.nc keeps the frames of its period grid only, as the
store would for each run (analysis.store.run_files.frames_kept), and beside them its
per-cycle series, the pairs' sums and held frames, measured by writing them for each
run from its frames, every cycle, at P = 256): what
each kind would take if it scaled as the disks and cycles do (contacts do: about 2 a
disk). The totals with the other keep_cycle_dumps setting follow.
Prints figures, asserts nothing.
"""

import argparse
import functools
import re
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

import netCDF4
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis.store import netcdf  # noqa: E402
from shear_workflow import configuration  # noqa: E402
from shear_workflow import job_resources as jr  # noqa: E402
from analysis.dynamics.grid_store import frames_held  # noqa: E402
from analysis.store.netcdf import open_traj
from analysis.store import one_copy  # noqa: E402
from analysis.store.run_files import frames_kept  # noqa: E402

# engine files by kind, from their names (engine/chunkNNNN.<kind>...), and what
# each is counted per: disk and cycle, disk and window cycle, disk and chunk, cycle
ENGINE_KINDS = (("strobe frames", r"\.strobe\.dump\.gz$", "cycle"),
                ("cycle contact records", r"\.cycle\.contacts$", "cycle"),
                ("quarter frames", r"\.quarter\.dump\.gz$", "window"),
                ("restarts", r"\.restart$", "chunk"),
                ("logs, inputs, records", r".", "cycle, not per disk"))
PER_FRAME = ("traj.nc", "cycle_contacts.nc")
SERIES = "traj.nc: per-cycle series"  # stored with sampling.traj_period > 1 only
HELD = "traj.nc: pair sums, held frames"  # on a period grid too, about 170 frames a run
SERIES_PERIOD = 256  # the grid its bytes are measured at (the sums and held frames)
CONTACT_FORCES = "cycle_contacts.nc: fn, ft"  # counted apart: cycle_forces may drop them
PER_WINDOW_CYCLE = ("traj_quarter.nc", "contacts.nc")
# what sampling.keep_cycle_dumps false does not keep once the run is stored
CYCLE_DUMPS = ("engine: strobe frames", "engine: cycle contact records")
UNIT = {**{f"engine: {k}": unit for k, _, unit in ENGINE_KINDS},
        **{k: "frame" for k in PER_FRAME}, **{k: "window" for k in PER_WINDOW_CYCLE},
        CONTACT_FORCES: "force frame", "traj.nc": "stored frame", SERIES: "frame",
        HELD: "held frame"}


def pair_bytes(path: Path, scratch: Path) -> int:
    """The bytes of a cycle_contacts.nc without its forces: the file rewritten as the
    store writes it with fn and ft NaN at every record (sampling.cycle_forces window
    leaves them so after the window)."""
    out = scratch / path.name
    with netCDF4.Dataset(path) as src, netCDF4.Dataset(out, "w", format=netcdf.RECORD_FORMAT) as ds:
        src.set_auto_maskandscale(False)
        ds.createDimension("record", None)
        for name, var in src.variables.items():
            values = var[:]
            if name in ("fn", "ft"):
                values = np.full_like(values, np.nan)
            ds.createVariable(name, var.dtype, ("record",), chunksizes=(netcdf.RECORD_CHUNK,),
                              **netcdf.RECORD_COMPRESSION)[:] = values
    size = out.stat().st_size
    out.unlink()
    return size


def encoded_bytes(path: Path, encoding, scratch: Path) -> int:
    """The bytes of a traj file rewritten in ``encoding`` (netcdf.TrajEncoding)."""
    out = scratch / path.name
    with netCDF4.Dataset(path) as src, netCDF4.Dataset(out, "w", format=encoding.format) as ds:
        src.set_auto_maskandscale(False)
        netcdf._traj_layout(ds, src.dimensions["atom"].size, float(src.period), encoding)
        netcdf._FrameWriter(ds, src.dimensions["atom"].size, 1).copy(
            src, src.dimensions["frame"].size)
    size = out.stat().st_size
    out.unlink()
    return size


def grid_bytes(path: Path, scratch: Path, period: int = SERIES_PERIOD) -> tuple[int, int, int]:
    """(bytes of the per-cycle series, of the pairs' sums and held frames, the held
    frames) that traj.nc on a period grid stores beside its frames, computed from its
    frames as the store computes them (grid_store.GridReader at ``period``) and
    written as it writes them: the differences between the files written with all,
    with the series alone and with neither."""
    from analysis.dynamics import correlations, grid_store
    with netCDF4.Dataset(path) as src:
        xy = np.asarray(src["coordinates"][:, :, :2], dtype=np.float64)
        rotation = np.asarray(src["rotation"][:], dtype=np.float64)
        radius, wall = np.asarray(src["radius"][:]), np.asarray(src["wall"][:]) == 1
    reader = functools.partial(grid_store.GridReader, period=period,
                               overlap_a=correlations.OVERLAP_A)
    sizes = {}
    for written in ("all", "series", "neither"):
        out = scratch / f"grid-{written}.nc"
        with netCDF4.Dataset(out, "w", format=netcdf.RECORD_FORMAT) as ds:
            ds.createDimension("atom", xy.shape[1])
            netcdf._series_layout(ds, xy.shape[0], xy.shape[1])
            if written != "neither":
                every = netcdf.SparseTraj(np.ones(len(xy), bool), reader, period)
                writer = netcdf._SeriesWriter(ds, every, radius, wall, 0.0, netcdf.AMBER)
                for _, readings in writer.series.readings([slice(None)], lambda b: xy[b],
                                                          lambda b: rotation[b]):
                    for reading in readings:
                        writer.add(reading)
                held = writer.series.variables()[0]["held_cycle"][1].size
                if written == "series":
                    writer.series.variables = lambda: ({}, {})
                writer.close()
        sizes[written] = out.stat().st_size
        out.unlink()
    return sizes["series"] - sizes["neither"], sizes["all"] - sizes["series"], held


def run_bytes(run: Path, scratch: Path, encoding) -> dict:
    """{kind: bytes per disk per frame, window cycle, cycle or chunk (UNIT)} of one run."""
    with open_traj(run / "traj.nc") as traj:
        atoms, frames = traj.sizes["atom"], traj.sizes["frame"]
        cycles = int(round(float(traj["time"].values[-1])))
    with open_traj(run / "traj_quarter.nc") as quarter:
        window = quarter.sizes["frame"]
    out = {}
    for name in PER_FRAME:
        out[name] = (run / name).stat().st_size / (atoms * frames)
    out["traj.nc"] = encoded_bytes(run / "traj.nc", encoding, scratch) / (atoms * frames)
    series, held, held_frames = grid_bytes(run / "traj.nc", scratch)
    out[SERIES] = series / (atoms * frames)
    out[HELD] = held / (atoms * held_frames)
    pairs = pair_bytes(run / "cycle_contacts.nc", scratch) / (atoms * frames)
    out[CONTACT_FORCES] = out["cycle_contacts.nc"] - pairs
    out["cycle_contacts.nc"] = pairs
    for name in PER_WINDOW_CYCLE:
        if (run / name).exists():
            out[name] = (run / name).stat().st_size / (atoms * window)
    out["traj_quarter.nc"] = encoded_bytes(run / "traj_quarter.nc", encoding,
                                           scratch) / (atoms * window)
    engine = defaultdict(int)
    for path in (run / "engine").iterdir():
        # stored.*.nc: a run that keeps one copy links its store files here
        if path.is_file() and not (path.name.startswith("stored.") and path.suffix == ".nc"):
            kind = next(k for k, pattern, _ in ENGINE_KINDS if re.search(pattern, path.name))
            engine[kind] += path.stat().st_size
    chunks = len(list((run / "engine").glob("chunk*.restart")))
    per = {"cycle": atoms * cycles, "window": atoms * window, "chunk": atoms * chunks,
           "cycle, not per disk": cycles}
    for kind, total in engine.items():
        out[f"engine: {kind}"] = total / per[UNIT[f"engine: {kind}"]]
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=ROOT / "results" / "default")
    parser.add_argument("--config", default=str(ROOT / "configs" / "paper.yaml"))
    opts = parser.parse_args()
    runs = sorted(p.parent for p in opts.results.glob("runs/*/*/traj.nc"))
    if not runs:
        raise SystemExit(f"no runs with a traj.nc under {opts.results}/runs")
    cfg, _ = configuration.load(opts.config)
    sampling = cfg["sampling"]
    encoding = netcdf.TrajEncoding(compressed=sampling["traj_format"] == "compressed",
                                   significant_bits=sampling.get("traj_bits"))
    with tempfile.TemporaryDirectory() as scratch:
        per_run = [run_bytes(r, Path(scratch), encoding) for r in runs]
    kinds = sorted({k for r in per_run for k in r})
    median = {k: float(np.median([r[k] for r in per_run if k in r])) for k in kinds}
    specs = [configuration.run_spec(cfg, run) for run in configuration.expand_runs(cfg)]
    atoms = jr.spec_atoms(specs[0])

    keep_samples = cfg["sampling"]["keep_contact_samples"]
    keep_dumps = cfg["sampling"]["keep_cycle_dumps"]

    traj_period = cfg["sampling"]["traj_period"]

    def scaled(spec, keep_cycle_dumps=keep_dumps, period=traj_period) -> dict:
        frames = spec.cycles - spec.transient_cycles + 1
        sparse = None if period == 1 else frames_kept(spec.cycles, spec.transient_cycles,
                                                       spec.window, period)
        stored_frames = frames if sparse is None else int(sparse.sum())
        force_frames = frames if cfg["sampling"]["cycle_forces"] == "all" else min(
            frames, spec.window_cycles + 1)
        counts = {"frame": atoms * frames, "force frame": atoms * force_frames,
                  "stored frame": atoms * stored_frames,
                  "held frame": atoms * (frames_held(frames, period) if period > 1 else 0),
                  "window": atoms * spec.window_cycles, "cycle": atoms * spec.cycles,
                  "chunk": atoms * min(-(-spec.cycles // spec.chunk_cycles),
                                       10**9 if keep_cycle_dumps else one_copy.KEPT_RESTARTS),
                  "cycle, not per disk": spec.cycles}
        return {k: v * counts[UNIT[k]] for k, v in median.items()
                if (keep_samples or k != "contacts.nc")
                and (keep_cycle_dumps or k not in CYCLE_DUMPS)
                and (period > 1 or k not in (SERIES, HELD))}

    print(f"bytes per disk per frame, window cycle, cycle or chunk, medians over the "
          f"{len(runs)} runs of {opts.results}; scaled to {opts.config}"
          + ("" if keep_samples else " (which keeps no contacts.nc)")
          + ("" if keep_dumps else " (nor the per-cycle dumps once stored)")
          + f"; traj files rewritten as {encoding}, traj_period {traj_period}")
    six = next(s for s in specs if s.cycles == 60_000)
    nine = max(specs, key=lambda s: s.cycles)
    big = {label: scaled(s) for label, s in (("6e4", six), ("9e5", nine))}
    print(f"  {'file':32s} {'bytes':>8} {'per':20s} {'6e4-cycle run':>14} {'9e5-cycle run':>14}")
    for k in kinds:
        six_, nine_ = (f"{big[n][k] / 1e9:11.1f} GB" if k in big[n] else f"{'-':>14}"
                       for n in ("6e4", "9e5"))
        print(f"  {k:32s} {median[k]:8.2f} {UNIT[k]:20s} {six_} {nine_}")
    totals = {label: sum(v.values()) for label, v in big.items()}
    sweep = sum(sum(scaled(s).values()) for s in specs)
    print(f"  {'all':32s} {'':8s} {'':20s} {totals['6e4'] / 1e9:11.1f} GB "
          f"{totals['9e5'] / 1e9:11.1f} GB")
    print(f"the sweep ({len(specs)} runs, {atoms} atoms): {sweep / 1e12:.1f} TB; targets "
          f"8 GB, 60 GB and 1.5 TB")
    for period in (1, 64, 128, 256, 1024):
        print(f"with sampling.traj_period {period}: "
              f"{sum(scaled(six, period=period).values()) / 1e9:.1f} GB, "
              f"{sum(scaled(nine, period=period).values()) / 1e9:.1f} GB, the sweep "
              f"{sum(sum(scaled(s, period=period).values()) for s in specs) / 1e12:.2f} TB")
    other = not keep_dumps
    print(f"with sampling.keep_cycle_dumps {str(other).lower()} instead: "
          f"{sum(scaled(six, other).values()) / 1e9:.1f} GB, "
          f"{sum(scaled(nine, other).values()) / 1e9:.1f} GB, the sweep "
          f"{sum(sum(scaled(s, other).values()) for s in specs) / 1e12:.1f} TB")


if __name__ == "__main__":
    main()
