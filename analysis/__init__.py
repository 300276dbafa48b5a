"""Analysis library of the frictional-disk cyclic-shear workflow, one subpackage per
stage of the workflow (``workflow/rules/<stage>.smk``), data flowing one way:

- ``simulate``: the protocol's arithmetic, the scene, the engine adapters that render
  inputs and run LAMMPS or LIGGGHTS (side effects: processes and engine files), and
  the progress record of a running chunk.
- ``store``: the engines' dumps and contact records read, and written into the
  netCDF store (side effects: files, each written atomically with its digest).
- ``dynamics``: the observables (MSD, self-overlap, persistence), one class each, and
  the passes over a run's frames that make them; Voronoi neighbours, D2min.
- ``constraints``: the streaming constraint reduction, percolation, rattlers.
- ``report``: the summary table, the claims, the speed-against-error table, the
  figures and the report's pages.

Stages import one way: report -> dynamics, constraints -> store; simulate and store
import no other stage; what two stages share is ``common`` (declarations, statistics,
the atomic writer, the dump formats, atom types, contact states, packing fraction),
which imports no stage (tests/test_layers.py checks it, lazy imports included).

Each stage states what it outputs once, in ``<stage>/outputs.py`` (``common.declarations``:
the variables of its netCDF files with units and long names, the scalars it adds to
summary.json); the builders, the summary table, the report and the tests read them.
Outside ``simulate.engines`` and ``store``, functions take numpy arrays or xarray
Datasets (plus explicit parameters) and return Datasets, tables or figures; nothing
reads a config file, knows a results path or imports snakemake.

``open_scene(results/<scene>, kind)`` (``store.scene``) opens a scene's runs as one
Dataset stacked on (mu, seed): the way in for a user's own analysis; ``open_traj(path)``
(``store.netcdf``) one traj file in the analysis's units (cm, cycles).
"""

from analysis.store.netcdf import open_traj
from analysis.store.scene import open_scene

__all__ = ["open_scene", "open_traj"]
