"""The engine's cost of a run, which summary.json carries beside the analyses' scalars:
the engine's adapter reads it from its logs, the store keeps it (scalars/store.json),
the report tabulates it."""

import math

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


def cost_scalars(loop_seconds: float, atom_steps: int, cpu_seconds: float) -> dict:
    """The declared scalars of a run's engine loops: their time ``loop_seconds``, the
    ``atom_steps`` advanced in it and their CPU time (NaN: not measured)."""
    return dict(wall_seconds=loop_seconds, cpu_seconds=cpu_seconds,
                atom_steps_per_second=atom_steps / loop_seconds if loop_seconds else math.nan)
