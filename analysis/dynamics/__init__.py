"""The dynamics stage: MSD, self-overlap and persistence functions with their
relaxation times (``correlations``), Voronoi neighbour sets, D2min.

``__all__`` is what the workflow's library (workflow/lib) takes from it, each name
loaded on first use (``analysis.common.facade``)."""

from analysis.common.facade import lazy_names

_PUBLIC = {"frames_held": "grid_store", "TAUS": "outputs"}
__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = lazy_names(__name__, _PUBLIC)
