"""What configs/paper.yaml costs: engine core-hours per mu and in total, the longest
run's wall time, the engine jobs planned, disk per run, and the dynamics analysis's
time and memory, from the measured throughput and MPI speed-up, the measured
analysis rate (workflow/lib/shear_workflow/job_resources.py) and the measured bytes
per output (docs/cost.md; the disk model is shear_workflow.cost's). Prints the tables
of docs/cluster.md.

Feeds: the tables of docs/cluster.md (core-hours, jobs, disk and analysis of
    configs/paper.yaml).

Run:  .venv/bin/python benchmarks/paper_cost.py [--config configs/paper.yaml]
      [--speedup2 1.85]
"""

import argparse
from collections import defaultdict

from shear_workflow import configuration
from shear_workflow import job_resources as jr
from shear_workflow.cost import run_disk


def sweep(cfg) -> dict:
    """Per mu: runs, cycles, one-rank engine hours, disk bytes kept, largest run's bytes."""
    rows = defaultdict(lambda: defaultdict(float))
    for run in configuration.expand_runs(cfg):
        spec = configuration.run_spec(cfg, run)
        atoms = jr.spec_atoms(spec)
        steps = jr.prepare_steps(spec) + spec.cycles * spec.steps.per_cycle
        disk = run_disk(spec, atoms, cfg["sampling"])
        row = rows[run.mu_label]
        row["runs"] += 1
        row["cycles"] += run.cycles
        row["hours"] += jr.engine_hours(atoms, steps, 1)
        row["longest"] = max(row["longest"], jr.engine_hours(atoms, steps, 1))
        wall = jr.engine_hours(atoms, steps, spec.ranks)
        row["core_hours"] += wall * spec.ranks
        row["longest_wall"] = max(row["longest_wall"], wall)
        row["jobs"] += len(jr.run_jobs(spec, cfg["execution"]["time_limit_minutes"]))
        row["disk"] += disk["dumps"] + disk["netcdf"] + disk["contacts_nc"]
        row["temporary"] = max(row["temporary"], disk["temporary"])
    return rows


def analysis_cost(cfg, threads: int = 8) -> None:
    """The stores of traj.nc and the dynamics analyses: the longest run's hours on one
    core and with ``threads`` (the SLURM profile's), the sweep's core-hours, and what
    a dynamics job asks in memory."""
    specs = [configuration.run_spec(cfg, run) for run in configuration.expand_runs(cfg)]
    limit = 10 ** 9     # the expected time itself: no cap
    period = cfg["sampling"]["traj_period"]
    hours = [(jr.dynamics_minutes(s, limit, 1, period) - jr.STARTUP_MINUTES) / jr.SAFETY / 60
             for s in specs]
    parallel = [(jr.dynamics_minutes(s, limit, threads, period) - jr.STARTUP_MINUTES)
                / jr.SAFETY / 60
                for s in specs]
    stores = [(jr.store_traj_minutes(s, period, limit, t) - jr.STARTUP_MINUTES) / jr.SAFETY
              / 60 for t in (1, jr.store_traj_threads(period)) for s in specs]
    store_threads = jr.store_traj_threads(period)
    print(f"traj.nc stores: longest run {max(stores[:len(specs)]):.1f} h on one core, "
          f"{max(stores[len(specs):]):.1f} h with {store_threads} threads; the sweep "
          f"{sum(stores[len(specs):]) * store_threads:,.0f} core-hours at {store_threads}")
    memory_gb = cfg["analysis"]["memory_gb"]
    print(f"dynamics analyses (banded grid beyond {memory_gb:g} GB): longest run "
          f"{max(hours):.0f} h on one core, {max(parallel):.0f} h with {threads} threads; "
          f"the sweep {sum(parallel) * threads:,.0f} core-hours at {threads} threads "
          f"({sum(hours):,.0f} on one core each); a job asks "
          f"{jr.dynamics_mem_mb(memory_gb, threads) / 1000:.1f} GB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="configs/paper.yaml")
    parser.add_argument("--speedup2", type=float, default=1.85,
                        help="measured two-rank speed-up (core-hours at 2 ranks)")
    args = parser.parse_args()
    cfg, _ = configuration.load(args.config)
    rows = sweep(cfg)
    factor = 2 / args.speedup2
    print("| mu | runs | cycles | core-h, 1 rank | core-h, 2 ranks | disk, GB |")
    print("|---|---|---|---|---|---|")
    for mu, r in rows.items():
        print(f"| {mu} | {r['runs']:.0f} | {r['cycles']:.3g} | {r['hours']:,.0f} | "
              f"{r['hours'] * factor:,.0f} | {r['disk'] / 1e9:.1f} |")
    total = {k: sum(r[k] for r in rows.values()) for k in ("runs", "cycles", "hours", "disk")}
    print(f"| **all** | {total['runs']:.0f} | {total['cycles']:.3g} | "
          f"{total['hours']:,.0f} | {total['hours'] * factor:,.0f} | "
          f"{total['disk'] / 1e9:,.0f} |")
    longest = max(r["longest"] for r in rows.values())
    print(f"\nlongest run: {longest / 24:,.0f} days on one rank, "
          f"{longest / 24 / args.speedup2:,.0f} days on two (its chunks run one after another)")
    ranks = configuration.run_spec(cfg, configuration.expand_runs(cfg)[0]).ranks
    print(f"as configured ({ranks} ranks a run, parallel efficiency "
          f"{jr.MPI_EFFICIENCY if ranks > 1 else 1:g} assumed): "
          f"{sum(r['core_hours'] for r in rows.values()):,.0f} core-hours, longest run "
          f"{max(r['longest_wall'] for r in rows.values()) / 24:,.0f} days, "
          f"{sum(r['jobs'] for r in rows.values()):,.0f} engine jobs under "
          f"{cfg['execution']['time_limit_minutes']} min")
    print(f"temporary contact-sample dumps: up to "
          f"{max(r['temporary'] for r in rows.values()) / 1e9:.0f} GB per run until its analyses")
    analysis_cost(cfg)
    runs = configuration.expand_runs(cfg)
    for run in (runs[0], max(runs, key=lambda r: r.cycles)):
        spec = configuration.run_spec(cfg, run)
        disk = run_disk(spec, jr.spec_atoms(spec), cfg["sampling"])
        print(f"a run of {run.cycles} cycles: "
              + ", ".join(f"{k} {v / 1e9:.1f} GB" for k, v in disk.items()))


if __name__ == "__main__":
    main()
