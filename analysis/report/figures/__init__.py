"""The paper's figures, redrawn from a sweep's own data with matplotlib.

One function per figure; each takes explicit data and returns a
``matplotlib.figure.Figure`` (no pyplot, no global state, no file paths), and
``style.save(fig, stem)`` writes stem.png and stem.pdf atomically. By family:

- ``paper``: Figs. 1, 2 and 4 (against mu, and Fig. 2c's PDF);
- ``maps``: Fig. 3, Fig. 4b and the Extended Data force networks, each panel one
  ``snapshot.map_snapshot`` (the few arrays a map needs, read lazily from a run);
- ``extended``: the other Extended Data figures (curves against the lag, structure);
- ``pareto``: the speed-against-error figure;
- ``style``, ``axes``, ``series``, ``curves``: what they share (sizes, palette,
  the mu axis, series with error bars and bounds, curves averaged over runs).

``registry.FIGURES`` lists the report's figures, what each reads and how it is
drawn from an ``inputs.FigureInputs``; the workflow's rules and script are built
from it.

Inputs. ``summary`` is summary.csv (one row per run) or its
``statistics.aggregate_by_mu``; runs of one mu are averaged there (slopes and taus
with their 95% interval, everything else with the standard deviation over runs,
NaN for one run, then no bar is drawn). ``dynamics`` and ``constraints`` map mu to
a dynamics.nc / constraints.nc Dataset or a sequence of them (one per seed).
``snapshots`` map mu to ``map_snapshot`` Datasets. Each module's docstring states
the choices made where the paper is silent.
"""
