"""The engine's cost of a run, which summary.json carries beside the analyses' scalars:
the simulate stage measures it (its adapter reads the engine's logs), the report
stage tabulates it."""

from analysis.common.declarations import Quantity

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
