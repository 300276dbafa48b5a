"""A run's scalars in one record (summary.json) and a scene's runs in one table
(summary.csv), with the names and order of outputs.md."""


import pandas as pd

from analysis.common.statistics import EVERY_RUN_FLAGS
from analysis.constraints import outputs as constraints
from analysis.common import engine_cost
from analysis.common.declarations import Quantity, by_name
from analysis.dynamics import outputs as dynamics
from analysis.report.tables import per_mu
from analysis.store import outputs as store

# The declarations in the order outputs.md lists their scalars.
_STAGES = (dynamics, constraints, store, engine_cost)
# outputs.md, "Scalars", in its order: summary.csv's columns after RUN_KEYS.
SCALARS = tuple(q.name for stage in _STAGES for q in stage.SCALARS)
# Every scalar a stage declares for summary.json, the extensions included.
QUANTITIES = by_name(q for stage in _STAGES for q in (*stage.SCALARS, *stage.EXTRA_SCALARS))
# The run's keys: summary.csv's first columns.
RUN_COLUMNS = (
    Quantity("mu", "1", "friction coefficient"),
    Quantity("seed", "1", "the run's seed (scene, preparation)"),
    Quantity("cycles", "cycle", "shear cycles simulated after the preparation"),
)
RUN_KEYS = tuple(q.name for q in RUN_COLUMNS)

# The committed column dictionary (docs/summary-columns.md) begins with this.
HEADER = """# summary.csv: the columns

One row per run. Made from the declarations (`analysis/<stage>/outputs.py` and the
engine's cost, `analysis/common/engine_cost.py`) by
`python -m analysis.report.summary > docs/summary-columns.md` (this table and
summary_by_mu.csv's below); a test checks that it is current. Undefined values are
empty (`null` in summary.json). Units are CF (UDUNITS) strings, cgs; time in shear
cycles; "1" is a number without units, a count or a flag.

"""


def run_summary(run: dict, parts: list[dict]) -> dict:
    """summary.json of one run: ``run`` (mu, seed, cycles) and the scalar dicts
    ``parts`` of the analyses and of the store (its wall pressure and the engine's cost,
    which ``analysis.store.outputs`` and ``analysis.common.engine_cost`` declare).

    Raises ValueError when two parts define the same scalar (a silent overwrite
    would hide a bug) or when a scalar of outputs.md is missing.
    """
    record = {key: run[key] for key in RUN_KEYS}
    for part in parts:
        clash = set(part) & set(record)
        if clash:
            raise ValueError(f"scalars defined twice: {sorted(clash)}")
        record.update(part)
    missing = [name for name in SCALARS if name not in record]
    if missing:
        raise ValueError(f"summary lacks the scalars {missing}")
    return record


def scene_table(records: list[dict]) -> pd.DataFrame:
    """summary.csv: one row per run, mu, seed, cycles, then every scalar in outputs.md
    order, then any extra scalar the analyses added (alphabetically)."""
    table = pd.DataFrame.from_records(records)
    extra = sorted(set(table.columns) - set(RUN_KEYS) - set(SCALARS))
    return table[[*RUN_KEYS, *SCALARS, *extra]].sort_values(["mu", "seed"], kind="stable")


def column_dictionary() -> str:
    """summary.csv's columns as a Markdown table (column, units, meaning) in the
    table's order: the run's keys, outputs.md's scalars, then the extensions."""
    extras = sorted(set(QUANTITIES) - set(SCALARS))
    rows = [*RUN_COLUMNS, *(QUANTITIES[name] for name in (*SCALARS, *extras))]
    lines = ["| column | units | meaning |", "|---|---|---|"]
    lines += [f"| `{q.name}` | {q.units} | {q.long_name} |" for q in rows]
    return "\n".join(lines) + "\n"


BY_MU_HEADER = """
# summary_by_mu.csv: the columns

One row per mu: the runs of summary.csv averaged (`analysis.common.statistics.aggregate_by_mu`),
each column's units those of the column it is made from, and the count of its caged
runs (`analysis.report.tables.per_mu`).

"""


def _by_mu_meaning(column: str, quantities: dict, with_ci: set) -> tuple[str, str]:
    """(units, meaning) of a summary_by_mu.csv column."""
    if column == "n_runs":
        return "1", "runs of this mu averaged"
    if column == "n_caged":
        return "1", ("runs of this mu caged on their own (analysis.report.tables.caged); "
                     "the mu is in the glass zone when every run is")
    if column == "mu":
        return "1", "friction coefficient: one row each"
    for suffix, words in (("_lo_seeds", "lower end of the bare Student t interval over "
                                        "runs (95%) of the mean of"),
                          ("_hi_seeds", "upper end of the bare Student t interval over "
                                        "runs (95%) of the mean of"),
                          ("_lo", "lower end of the 95% interval of the mean (the runs' own "
                                  "intervals and their spread: statistics.seed_interval) of"),
                          ("_hi", "upper end of the 95% interval of the mean (the runs' own "
                                  "intervals and their spread: statistics.seed_interval) of"),
                          ("_std", "sample standard deviation over runs of")):
        base = column.removesuffix(suffix)
        if column.endswith(suffix) and base in quantities and (
                suffix == "_std" or base in with_ci):
            return quantities[base].units, f"{words} {base}"
    q = quantities[column]
    if column in EVERY_RUN_FLAGS:
        return q.units, f"True if True in every run, False if False in one: {q.long_name}"
    if column.endswith("_censored"):
        return q.units, f"True if True in any run (the mean is then a lower bound): {q.long_name}"
    if q.long_name.startswith("True"):
        return q.units, f"True if True in any run: {q.long_name}"
    return q.units, f"mean over runs: {q.long_name}"


def by_mu_columns() -> list[str]:
    """summary_by_mu.csv's columns, in order (those of ``by_mu_dictionary``)."""
    return [line.split(" | ")[0].strip("| `") for line in by_mu_dictionary().splitlines()[2:]]


def by_mu_dictionary() -> str:
    """summary_by_mu.csv's columns as a Markdown table, in the file's order: made by
    averaging a two-run table of every summary.csv column."""
    extras = sorted(set(QUANTITIES) - set(SCALARS))
    quantities = {**by_name(RUN_COLUMNS), **QUANTITIES}
    names = [*RUN_KEYS, *SCALARS, *extras]
    # a flag's declared meaning says when it is True (steady, *_censored, *_zero)
    runs = pd.DataFrame({name: ([True, False] if quantities[name].long_name.startswith("True")
                                else [1.0, 2.0]) for name in names})
    runs["mu"], runs["seed"] = 0.1, [1, 2]
    with_ci = {n for n in names if f"{n}_lo" in names and f"{n}_hi" in names}
    lines = ["| column | units | meaning |", "|---|---|---|"]
    for column in per_mu(runs).columns:
        units, meaning = _by_mu_meaning(column, quantities, with_ci)
        lines.append(f"| `{column}` | {units} | {meaning} |")
    return "\n".join(lines) + "\n"


def dictionaries() -> str:
    """docs/summary-columns.md: both tables' columns."""
    return HEADER + column_dictionary() + BY_MU_HEADER + by_mu_dictionary()


if __name__ == "__main__":  # python -m analysis.report.summary > docs/summary-columns.md
    print(dictionaries(), end="")
