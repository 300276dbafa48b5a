"""A run's scalars in one record (summary.json) and a scene's runs in one table
(summary.csv), with the names and order of outputs.md."""

import math

import pandas as pd

_TAUS = ("tau_cont", "tau_vor", "tau_qs", "tau_tmsd")
_CLASSES = ("le1", "mid", "gt199")

# outputs.md, "Scalars", in its order.
SCALARS = (
    ["tmsd_slope", "tmsd_slope_lo", "tmsd_slope_hi", "rmsd_slope", "rmsd_slope_lo",
     "rmsd_slope_hi", "tmsd_1", "rmsd_1"]
    + [f"{tau}{suffix}" for tau in _TAUS for suffix in ("", "_lo", "_hi", "_censored")]
    + ["zbar", "z_gamma0", "z_gammamax", "cbar", "cbar_gamma0", "cbar_gammamax", "cpp",
       "cprime", "phi", "rattler_fraction", "eta_break", "eta_slide", "eta_lock",
       "eta_break_any"]
    + [f"cluster_{what}_{cls}" for cls in _CLASSES
       for what in ("fraction", "xextent", "dimension")]
    + ["wall_pressure", "wall_seconds", "atom_steps_per_second"]
)
RUN_KEYS = ("mu", "seed", "cycles")


def run_summary(run: dict, parts: list[dict], *, wall_pressure: float,
                engine_seconds: float, atom_steps: int, cpu_seconds: float = math.nan) -> dict:
    """summary.json of one run: ``run`` (mu, seed, cycles), the analyses' scalar
    dicts ``parts``, and the engine figures. ``wall_seconds`` is the engine's own
    loop time summed over the preparation and every chunk (start-up excluded);
    ``cpu_seconds`` (an extension) the CPU time of the same loops, the cost that
    does not grow when a shared machine is loaded.

    Raises ValueError when two parts define the same scalar (a silent overwrite
    would hide a bug) or when a scalar of outputs.md is missing.
    """
    record = {key: run[key] for key in RUN_KEYS}
    for part in parts:
        clash = set(part) & set(record)
        if clash:
            raise ValueError(f"scalars defined twice: {sorted(clash)}")
        record.update(part)
    record.update(wall_pressure=wall_pressure, wall_seconds=engine_seconds,
                  cpu_seconds=cpu_seconds,
                  atom_steps_per_second=atom_steps / engine_seconds if engine_seconds else math.nan)
    missing = [name for name in SCALARS if name not in record]
    if missing:
        raise ValueError(f"summary lacks the scalars {missing}")
    return record


def scene_table(records: list[dict]) -> pd.DataFrame:
    """summary.csv: one row per run, mu, seed, cycles, then every scalar in outputs.md
    order, then any extra scalar the analyses added (alphabetically)."""
    table = pd.DataFrame.from_records(records)
    extra = sorted(set(table.columns) - set(RUN_KEYS) - set(SCALARS))
    return table[list(RUN_KEYS) + SCALARS + extra].sort_values(["mu", "seed"],
                                                                 kind="stable")
