"""Checkpoints of the whole coupled state, and resuming from them.

Every ``outputs.checkpoint_every_steps`` master steps the runner flushes the
results and writes ``<results>.ckpt/``: ``state.pkl`` (every participant's
``save_state()``, the step, the length of every results dataset) and, for a
DEM scene, ``dem.restart`` (the worker's LIGGGHTS restart file). The pickle is
a local file of this run, never sent over the wire. ``cosim run --resume
RESULTS`` rebuilds the scene from the file's recorded config, restores every
participant, truncates the datasets to the checkpoint and continues.
"""

from __future__ import annotations

import os
import pickle
import shutil
from pathlib import Path

import h5py

from .errors import CosimError


def checkpoint_dir(out_path) -> Path:
    """Folder holding the checkpoint of results file ``out_path``."""
    return Path(str(out_path) + ".ckpt")


def _dataset_lengths(f: h5py.File) -> dict[str, int]:
    out = {}
    f.visititems(lambda n, o: out.__setitem__(n, o.shape[0])
                 if isinstance(o, h5py.Dataset) and o.maxshape and o.maxshape[0] is None else None)
    return out


def write_checkpoint(sim, rec, step: int, micro_done: int) -> None:
    """Write the coupled state after master step ``step`` (atomically: a crash keeps the previous one)."""
    rec.flush()
    d = checkpoint_dir(rec.path)
    d.mkdir(parents=True, exist_ok=True)
    states = {}
    for p in sim.participants:
        state = p.save_state()
        if p is sim.dem:
            t, n, inner = state
            shutil.copyfile(inner["path"], d / "dem.restart.tmp")
            os.replace(d / "dem.restart.tmp", d / "dem.restart")
            state = (t, n, {**inner, "path": str((d / "dem.restart").resolve())})
        states[p.name] = state
    payload = {"step": step, "lengths": _dataset_lengths(rec.file), "states": states, "micro_done": micro_done,
               "scheme_steps": sim.scheme.steps}
    with open(d / "state.pkl.tmp", "wb") as fh:
        pickle.dump(payload, fh, protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(d / "state.pkl.tmp", d / "state.pkl")


def read_checkpoint(out_path) -> dict:
    """The last checkpoint of a results file; :class:`CosimError` if there is none."""
    path = checkpoint_dir(out_path) / "state.pkl"
    if not path.is_file():
        raise CosimError(f"{out_path}: no checkpoint to resume from ({path} is missing; set "
                         "outputs.checkpoint_every_steps to write them)")
    with open(path, "rb") as fh:
        return pickle.load(fh)


def restore(sim, ckpt: dict) -> None:
    """Put every participant back into its checkpointed state."""
    for p in sim.participants:
        p.restore_state(ckpt["states"][p.name])
    sim.scheme.steps = ckpt["scheme_steps"]
