"""The engine's cost, the scalars the simulate stage adds to summary.json."""

from analysis.declarations import Quantity

# outputs.md, "Scalars", in its order.
SCALARS = (
    Quantity("wall_seconds", "second", "the engine's loop time, summed over the "
             "preparation and every chunk (start-up excluded)"),
    Quantity("atom_steps_per_second", "second^-1", "atoms times steps advanced per second "
             "of the engine's loop time"),
)
# Beside the contract: the cost that does not grow when a shared machine is loaded.
EXTRA_SCALARS = (
    Quantity("cpu_seconds", "second", "CPU time of the engine's loops, summed like "
             "wall_seconds"),
)
