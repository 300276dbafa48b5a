"""The speed-against-error table: what each knob saves in engine time and what it
costs in accuracy, against a reference run at the paper's parameters.

For every variant (knob, value), mu and observable, ``error_table`` gives

- ``reference``, ``value_obs``: means over the seeds of the reference and the variant;
- ``rel_error``: (value_obs - reference) / |reference|, signed (the bias a knob
  introduces); 0 when both are 0, NaN when only the reference is;
- ``noise``: the reference's seed-to-seed standard error, sd / sqrt(n) / |reference|:
  the statistical error of the reference itself;
- ``noise_value``: the same for the variant, and ``significant``: whether
  |rel_error| > 2 sqrt(noise^2 + noise_value^2), i.e. the knob's effect is told from
  the noise of two independent means at about 95%;
- ``wall_seconds``: the engine's loop time per run (mean over the variant's runs),
  ``atom_steps_per_second``: its throughput (total atom-steps over total time);
  ``cpu_seconds``: the CPU time of the same loops per run. On a shared machine the
  wall time of a variant depends on what else ran beside it; the CPU time much
  less, so the ranking and the Pareto figure use it (wall time where a log has no
  CPU figure).

The columns of the issue come first, in its order; ``mu``, ``inertial_number``,
``seeds``, ``noise_value``, ``significant`` and ``cpu_seconds`` extend them.
"""

import math

import numpy as np
import pandas as pd

OBSERVABLES = ("zbar", "cbar", "cpp", "eta_lock", "phi", "tmsd_1")
COLUMNS = ["knob", "value", "wall_seconds", "atom_steps_per_second", "observable",
           "reference", "value_obs", "rel_error", "noise", "mu", "inertial_number",
           "seeds", "noise_value", "significant", "cpu_seconds"]
SIGNIFICANCE = 2.0  # standard errors


def relative_error(value: float, reference: float) -> float:
    if reference == 0:
        return 0.0 if value == 0 else math.nan
    return (value - reference) / abs(reference)


def _mean_and_sem(values: pd.Series) -> tuple[float, float, int]:
    values = values.dropna()
    n = len(values)
    mean = float(values.mean()) if n else math.nan
    sem = float(values.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    return mean, sem, n


def _relative(sem: float, reference: float) -> float:
    return sem / abs(reference) if reference else math.nan


def _cost(runs: pd.DataFrame) -> tuple[float, float, float]:
    """(wall s per run, atom-steps per wall s, CPU s per run) of a variant's runs."""
    seconds = runs["wall_seconds"].to_numpy(float)
    steps = seconds * runs["atom_steps_per_second"].to_numpy(float)
    cpu = runs["cpu_seconds"].to_numpy(float) if "cpu_seconds" in runs else np.nan
    return float(seconds.mean()), float(steps.sum() / seconds.sum()), float(np.mean(cpu))


def cost(table: pd.DataFrame) -> pd.Series:
    """Seconds per run to rank by: CPU time, wall time where there is none."""
    if "cpu_seconds" not in table:
        return table["wall_seconds"]
    return table["cpu_seconds"].fillna(table["wall_seconds"])


def error_table(records: pd.DataFrame, variants: list[dict]) -> pd.DataFrame:
    """The table from per-run records (columns scene, mu, seed, wall_seconds,
    atom_steps_per_second and the OBSERVABLES) and the study's variants (dicts with
    knob, value, scene, inertial_number; the first is the reference)."""
    reference = variants[0]
    rows = []
    for mu in sorted(records["mu"].unique()):
        at_mu = records[records["mu"] == mu]
        ref_runs = at_mu[at_mu["scene"] == reference["scene"]]
        for variant in variants:
            runs = at_mu[at_mu["scene"] == variant["scene"]]
            if runs.empty:
                raise ValueError(f"no runs of {variant['scene']} at mu = {mu}")
            wall, throughput, cpu = _cost(runs)
            for name in OBSERVABLES:
                ref, ref_sem, _ = _mean_and_sem(ref_runs[name])
                value, sem, n = _mean_and_sem(runs[name])
                error = relative_error(value, ref)
                noise, noise_value = _relative(ref_sem, ref), _relative(sem, ref)
                rows.append(dict(
                    knob=variant["knob"], value=variant["value"], wall_seconds=wall,
                    atom_steps_per_second=throughput, observable=name, reference=ref,
                    value_obs=value, rel_error=error, noise=noise, mu=mu,
                    inertial_number=variant["inertial_number"], seeds=n,
                    noise_value=noise_value,
                    significant=bool(abs(error) > SIGNIFICANCE * math.hypot(
                        np.nan_to_num(noise), np.nan_to_num(noise_value))),
                    cpu_seconds=cpu))
    return pd.DataFrame(rows, columns=COLUMNS)


def speedups(table: pd.DataFrame) -> pd.DataFrame:
    """Per variant (knob, value, mu): speed-up over the reference (its ``cost`` over
    the variant's), the largest |rel_error| over the observables, how many of them
    moved significantly; sorted by those, fewest shifts first, then by error."""
    table = table.assign(seconds=cost(table), abs_error=table["rel_error"].abs())
    ref_seconds = table[table["knob"] == "reference"].groupby("mu")["seconds"].first()
    grouped = table.groupby(["knob", "value", "mu"], sort=False)
    out = grouped.agg(seconds=("seconds", "first"),
                      max_abs_error=("abs_error", "max"),
                      significant=("significant", "sum")).reset_index()
    out["speedup"] = out["mu"].map(ref_seconds) / out["seconds"]
    out = out[out["knob"] != "reference"]
    return out.sort_values(["significant", "max_abs_error", "speedup"],
                           ascending=[True, True, False], kind="stable").reset_index(drop=True)


def best_knob(table: pd.DataFrame, min_speedup: float = 1.5) -> dict | None:
    """The one-knob variant that buys at least ``min_speedup`` with the fewest
    significant shifts and then the smallest error: what to change first."""
    ranked = speedups(table)
    ranked = ranked[(ranked["knob"] != "scene") & (ranked["speedup"] >= min_speedup)]
    return None if ranked.empty else ranked.iloc[0].to_dict()


def scene_rows(table: pd.DataFrame, scene: str) -> pd.DataFrame:
    """The rows knob = scene of ``scene``: its own error, per mu and observable."""
    rows = table[(table["knob"] == "scene") & (table["value"].astype(str) == scene)]
    return rows[["mu", "observable", "reference", "value_obs", "rel_error", "noise",
                 "significant", "wall_seconds", "cpu_seconds"]].reset_index(drop=True)
