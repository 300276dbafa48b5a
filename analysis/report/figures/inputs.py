"""What a figure is drawn from (``FigureInputs``): the scene's summary and the runs'
files by kind, each file opened lazily on first use, so that a map figure reads only
the runs it shows. Which mu a run is comes from its files, which carry their run's
identity (``analysis.store.identity``), not from the config."""

import contextlib
from collections.abc import Mapping, Sequence

import pandas as pd
import xarray as xr

from analysis.report.figures.snapshot import map_snapshot
from analysis.store.identity import read_identity
from analysis.store.netcdf import open_run_file


def run_mu(item) -> float:
    """The friction coefficient of the run a file (path or opened Dataset) belongs to,
    from its identity attributes; of a path, its header alone is read."""
    identity = item.attrs if isinstance(item, xr.Dataset) else read_identity(item)
    return float(identity["mu"])


class FigureInputs(contextlib.AbstractContextManager):
    """``summary``: summary.csv (or None where the figure does not read it);
    ``files``: kind (``traj``, ``dynamics``, ...) -> one entry per run, in the same run
    order for every kind: an opened Dataset or a path to open lazily. Files opened here
    are closed on leaving the ``with`` block."""

    def __init__(self, summary: pd.DataFrame | None = None,
                 files: Mapping[str, Sequence] | None = None):
        self.summary = summary
        self._files = dict(files or {})
        if len({len(runs) for runs in self._files.values()}) > 1:
            raise ValueError("every kind of file needs one entry per run: got "
                             + ", ".join(f"{len(v)} {k}" for k, v in self._files.items()))
        self._mus = None
        self._opened = {}
        self._stack = contextlib.ExitStack()

    @property
    def mus(self) -> list[float]:
        """Each run's mu, from its first file (of whichever kind is given first)."""
        if self._mus is None:
            self._mus = [run_mu(item) for item in next(iter(self._files.values()), [])]
        return self._mus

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
