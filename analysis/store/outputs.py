"""The scalar the store stage adds to summary.json (outputs.md). The variables of its
files are declared where ``netcdf`` writes them."""

from analysis.common.declarations import Quantity

SCALARS = (
    Quantity("wall_pressure", "gram / second^2", "time-averaged pressure the pack exerts on "
             "the top wall over the kept cycles"),
)
EXTRA_SCALARS = ()
