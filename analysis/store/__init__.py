"""The store stage: the engines' dumps and contact records (read through
``analysis.common.dumps``) converted into the netCDF store (``netcdf``), every file
written atomically with its digest (``analysis.common.atomic``, ``analysis.common.digests``);
a run's store files from its chunks (``run_files``), and the one copy of its per-cycle
data (``one_copy``).

``__all__`` is what the workflow's library (workflow/lib) takes from it, each name
loaded on first use (``analysis.common.facade``)."""

from analysis.common.facade import lazy_names

_PUBLIC = {"TrajEncoding": "netcdf", "frames_kept": "run_files", "one_copy": "one_copy"}
__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = lazy_names(__name__, _PUBLIC)
