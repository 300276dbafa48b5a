"""The declaration of one output quantity, so that what a stage writes is stated once.

Every stage lists its outputs in its ``outputs`` module (``analysis/<stage>/outputs.py``):
the variables of the netCDF files it writes and the scalars it adds to summary.json.
The dataset builders take units, long names and dimensions from there; the summary
table, the report and the tests read the same lists instead of spelling the names
again.
"""

from collections.abc import Mapping
from dataclasses import dataclass, replace


@dataclass(frozen=True)
class Quantity:
    """A named output: a netCDF variable over ``dims`` or a summary scalar (no dims).

    ``units`` is a CF (UDUNITS) string, "1" for a dimensionless number, a count or a
    flag, None for a label without units (a string coordinate). ``long_name`` may
    hold ``{placeholders}`` for the parameters a builder chooses at run time (the
    self-overlap threshold, a PDF's range), filled by ``filled``.
    """

    name: str
    units: str | None
    long_name: str
    dims: tuple[str, ...] = ()

    def filled(self, **parameters) -> "Quantity":
        """The quantity with its long_name's placeholders replaced by ``parameters``
        (names a long_name does not use are ignored)."""
        return replace(self, long_name=self.long_name.format(**parameters))

    @property
    def attrs(self) -> dict:
        """The CF attributes every variable carries."""
        units = {} if self.units is None else {"units": self.units}
        return {"long_name": self.long_name, **units}

    def variable(self, data, **attrs) -> tuple:
        """``(dims, data, attrs)`` for an xarray Dataset: the declared attributes plus
        the builder's own ``attrs`` (a threshold, a bin width)."""
        return (self.dims, data, {**self.attrs, **attrs})


def by_name(quantities) -> dict[str, Quantity]:
    """``{name: quantity}``; raises ValueError when a name is declared twice."""
    table = {}
    for quantity in quantities:
        if quantity.name in table:
            raise ValueError(f"{quantity.name!r} is declared twice")
        table[quantity.name] = quantity
    return table


def variables(declared, values: Mapping, extra_attrs: Mapping[str, dict] | None = None,
              **parameters) -> dict[str, tuple]:
    """``{name: (dims, data, attrs)}`` for an xarray Dataset from ``values`` (``{name:
    data}``): dims, units and long_name from the ``declared`` quantities, their
    long_names filled with ``parameters``, plus ``extra_attrs[name]``. Raises KeyError
    for a name that is not declared."""
    table = by_name(declared)
    extra_attrs = extra_attrs or {}
    return {name: table[name].filled(**parameters).variable(data, **extra_attrs.get(name, {}))
            for name, data in values.items()}


def differences(dataset, declared, **parameters) -> list[str]:
    """How ``dataset``'s variables (coordinates included) differ from ``declared``:
    undeclared or missing variables, other dims, units or long_name (filled with
    ``parameters``). Empty when the Dataset is what its stage declares."""
    table = by_name(declared)
    found = set(dataset.variables)
    problems = [f"{name}: not declared" for name in sorted(found - set(table))]
    problems += [f"{name}: declared, missing" for name in table if name not in found]
    for name in table.keys() & found:
        want, var = table[name].filled(**parameters), dataset[name]
        if var.dims != want.dims:
            problems.append(f"{name}: dims {var.dims}, declared {want.dims}")
        for key in ("units", "long_name"):
            if var.attrs.get(key) != getattr(want, key):
                problems.append(f"{name}: {key} {var.attrs.get(key)!r}, declared "
                                f"{getattr(want, key)!r}")
    return problems
