"""HDF5 results, written incrementally.

Every dataset is chunked and extendable along its first (time) axis and
carries a ``units`` attribute. Rows are buffered in memory and flushed every
``flush_every`` rows, so a killed run keeps all but the last few rows. The
root attribute ``status`` is ``running`` until :meth:`Recorder.close` sets it
to ``complete`` (or ``failed``); ``make sweep`` skips complete files.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np


class Recorder:
    """Owns one HDF5 results file.

    Parameters
    ----------
    path : path-like
        Output file (its folder is created).
    meta : dict
        Root attributes (resolved config as YAML text, versions, git commit...).
    flush_every : int
        Rows buffered before writing to disk.
    """

    def __init__(self, path, meta: dict, flush_every: int = 500):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.file = h5py.File(self.path, "w")
        for k, v in meta.items():
            self.file.attrs[k] = v if isinstance(v, (str, int, float)) else json.dumps(v)
        self.file.attrs["status"] = "running"
        self.flush_every = int(flush_every)
        self._channels: dict[str, tuple[h5py.Dataset, list]] = {}
        self.rows = 0

    @classmethod
    def reopen(cls, path, lengths: dict, flush_every: int = 500) -> Recorder:
        """Open an existing results file to continue it, truncating each history to ``lengths``."""
        self = cls.__new__(cls)
        self.path = Path(path)
        self.file = h5py.File(self.path, "a")
        self.file.attrs["status"] = "running"
        self.flush_every = int(flush_every)
        self._channels = {}
        for name, n in lengths.items():
            ds = self.file[name]
            ds.resize(n, axis=0)
            self._channels[name] = (ds, [])
        self.rows = lengths.get("time_s", 0)
        return self

    def channel(self, name: str, shape: tuple, units: str, description: str = "", dtype=float) -> None:
        """Declare a time-history dataset ``name`` with per-row ``shape``."""
        ds = self.file.create_dataset(name, shape=(0,) + tuple(shape), maxshape=(None,) + tuple(shape),
                                      dtype=dtype, chunks=(max(1, min(self.flush_every, 1024)),) + tuple(shape))
        ds.attrs["units"] = units
        if description:
            ds.attrs["description"] = description
        self._channels[name] = (ds, [])

    def has(self, name: str) -> bool:
        return name in self._channels

    def record(self, values: dict, count: bool = True) -> None:
        """Buffer one row of the channels in ``values`` (names to arrays).

        ``count=False`` for sparse channels (snapshots) that do not advance
        the flush counter.
        """
        for name, v in values.items():
            self._channels[name][1].append(np.asarray(v))
        if count:
            self.rows += 1
            if self.rows % self.flush_every == 0:
                self.flush()

    def flush(self) -> None:
        """Write buffered rows and flush the file to disk."""
        for ds, buf in self._channels.values():
            if buf:
                n = ds.shape[0]
                ds.resize(n + len(buf), axis=0)
                ds[n:] = np.stack(buf)
                buf.clear()
        self.file.flush()

    def write(self, name: str, data, units: str, description: str = "", **attrs) -> None:
        """Write a static dataset (e.g. positions, summary measures)."""
        ds = self.file.create_dataset(name, data=np.asarray(data))
        ds.attrs["units"] = units
        if description:
            ds.attrs["description"] = description
        for k, v in attrs.items():
            ds.attrs[k] = v

    def set_attrs(self, group: str, attrs: dict) -> None:
        """Set attributes on a group (created if missing)."""
        g = self.file.require_group(group)
        for k, v in attrs.items():
            g.attrs[k] = v

    def close(self, status: str = "complete") -> None:
        """Flush, set the final ``status`` attribute and close. Safe to call twice."""
        if not self.file.id.valid:
            return
        self.flush()
        self.file.attrs["status"] = status
        self.file.close()
