"""Progress of a bed preparation: written by the worker, shown by the master.

The worker appends one JSON line per run chunk to ``<workdir>/prepare_progress.jsonl`` (stage, simulated
time, particle count, the fraction of the planned work done, wall time) and prints each new stage into the
LIGGGHTS log. The master's :class:`PrepareBar` tails that file in a thread while the ``prepare`` request
runs and shows a tqdm bar (stage, simulated time, particles, ETA); ``--quiet`` or a non-terminal shows none.
"""

from __future__ import annotations

import json
import sys
import threading
import time
from pathlib import Path

PROGRESS_FILE = "prepare_progress.jsonl"


class Progress:
    """Worker side: counts particle-steps against a planned total and appends progress lines.

    Parameters
    ----------
    path : Path or None
        The JSON-lines file (``None``: nothing is written, e.g. on ranks > 0).
    planned_particle_steps : float
        Estimated particle-steps of the whole preparation (for the fraction and the ETA).
    lmp : Lammps, optional
        Where each stage is also printed into the LIGGGHTS log.
    """

    def __init__(self, path: Path | None, planned_particle_steps: float, lmp=None):
        self.path, self.total, self.lmp = path, max(float(planned_particle_steps), 1.0), lmp
        self.done, self.t_sim_s, self.name, self.t0 = 0.0, 0.0, "start", time.perf_counter()
        self.dt_s = 0.0
        if path is not None:
            Path(path).write_text("")

    def stage(self, name: str) -> None:
        """Begin stage ``name``."""
        self.name = name
        if self.lmp is not None:
            self.lmp.command(f'print "cosim bed preparation: {name}"')
        self._write(None)

    def advance(self, n_steps: int, natoms: int) -> None:
        """``n_steps`` DEM steps of ``natoms`` particles were run."""
        if self.lmp is not None:
            self.dt_s = self.lmp.extract_global_float("dt")
        self.done += n_steps * natoms
        self.t_sim_s += n_steps * self.dt_s
        self._write(natoms)

    def _write(self, natoms) -> None:
        if self.path is None:
            return
        line = {"stage": self.name, "t_sim_s": self.t_sim_s, "natoms": natoms,
                "fraction": min(self.done / self.total, 0.999), "wall_s": time.perf_counter() - self.t0}
        with open(self.path, "a") as fh:
            fh.write(json.dumps(line) + "\n")


class PrepareBar:
    """Master side: a thread that tails the progress file and drives a tqdm bar (a context manager)."""

    def __init__(self, path: Path, enabled: bool = True, poll_s: float = 0.5):
        self.path, self.poll_s = Path(path), poll_s
        self.enabled = enabled and sys.stderr.isatty()
        self._stop = threading.Event()
        self._thread = None
        self.last: dict = {}

    def __enter__(self):
        if self.enabled:
            self._thread = threading.Thread(target=self._loop, daemon=True)
            self._thread.start()
        return self

    def _read_last(self) -> dict:
        try:
            lines = self.path.read_text().splitlines()
        except OSError:
            return {}
        for raw in reversed(lines):
            try:
                return json.loads(raw)
            except ValueError:
                continue
        return {}

    def _loop(self) -> None:
        from tqdm import tqdm

        bar = None
        while not self._stop.wait(self.poll_s):
            last = self._read_last()
            if not last:
                continue
            if bar is None:
                bar = tqdm(total=1000, desc="DEM bed", unit="", delay=0.0, dynamic_ncols=True,
                           bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}] {postfix}")
            self.last = last
            bar.n = int(1000 * last["fraction"])
            n = last.get("natoms")
            bar.set_postfix_str(f"{last['stage']}, t={last['t_sim_s']:.3f} s"
                                + (f", {n} particles" if n else ""), refresh=True)
        if bar is not None:
            bar.close()

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        return False
