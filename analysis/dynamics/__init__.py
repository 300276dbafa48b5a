"""The dynamics stage: MSD, self-overlap and persistence functions with their
relaxation times (``correlations``), Voronoi neighbour sets, D2min."""
