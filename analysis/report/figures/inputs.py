"""What a figure is drawn from (``FigureInputs``): the scene's summary and the runs'
files by kind, each file opened lazily on first use, so that a map figure reads only
the runs it shows."""

import contextlib
from collections.abc import Mapping, Sequence

import pandas as pd
import xarray as xr

from analysis.report.figures.snapshot import map_snapshot
from analysis.store.netcdf import open_run_file


class FigureInputs(contextlib.AbstractContextManager):
    """``summary``: summary.csv (or None where the figure does not read it);
    ``files``: kind (``traj``, ``dynamics``, ...) -> one entry per run, aligned with
    ``mus``: an opened Dataset or a path to open lazily. Files opened here are closed
    on leaving the ``with`` block."""

    def __init__(self, summary: pd.DataFrame | None = None,
                 files: Mapping[str, Sequence] | None = None, mus: Sequence[float] = ()):
        self.summary = summary
        self.mus = [float(mu) for mu in mus]
        self._files = dict(files or {})
        self._opened = {}
        self._stack = contextlib.ExitStack()

    def __exit__(self, *exc):
        self._stack.close()

    def dataset(self, kind: str, run: int) -> xr.Dataset | None:
        """The ``kind`` file of run number ``run``; None when that kind is not given."""
        if kind not in self._files:
            return None
        if (kind, run) not in self._opened:
            item = self._files[kind][run]
            if not isinstance(item, xr.Dataset):
                item = self._stack.enter_context(open_run_file(item))
            self._opened[kind, run] = item
        return self._opened[kind, run]

    def by_mu(self, kind: str) -> dict[float, list[xr.Dataset]]:
        """{mu: [the ``kind`` Dataset of each of its runs]}."""
        if kind not in self._files:
            raise KeyError(f"no {kind} files given to this figure")
        out = {}
        for run, mu in enumerate(self.mus):
            out.setdefault(mu, []).append(self.dataset(kind, run))
        return out

    def snapshots(self, chosen) -> dict[float, xr.Dataset]:
        """{mu: ``map_snapshot`` of the first run of mu} for the ``chosen`` mu that
        have runs; the kinds of file not given are left out of the snapshot."""
        first = {}
        for run, mu in enumerate(self.mus):
            first.setdefault(mu, run)
        return {mu: self._snapshot(first[mu]) for mu in chosen if mu in first}

    def _snapshot(self, run: int) -> xr.Dataset:
        return map_snapshot(
            self.dataset("traj", run), constraints=self.dataset("constraints", run),
            d2min=self.dataset("d2min", run), cycle_contacts=self.dataset("cycle_contacts", run),
            traj_quarter=self.dataset("traj_quarter", run),
            contact_samples=self.dataset("contacts", run))
