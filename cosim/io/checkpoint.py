"""Checkpoints of the whole coupled state, and resuming from them.

Every ``outputs.checkpoint_every_steps`` master steps the runner flushes the
results and writes ``<results>.ckpt/``: ``state.json`` + ``state.npz`` (every
participant's ``save_state()``, the step, the objects and lengths of the
results file; see :mod:`cosim.io.statefile`: JSON and raw arrays, no pickle) and
whatever files a participant's state names, which it copies in itself
(:meth:`~cosim.core.participant.Participant.export_state`: the DEM proxy's
``dem.restart``, the worker's LIGGGHTS restart file).

A checkpoint is one unit: it is written to ``<results>.ckpt.new/`` and renamed
into place, so a crash keeps the previous checkpoint whole. Paths inside are
relative to the checkpoint folder, so a moved results folder still resumes.
``cosim run --resume RESULTS`` rebuilds the scene from the file's recorded
config, restores every participant, removes what the file gained after the
checkpoint and continues.
"""

from __future__ import annotations

import errno
import os
import shutil
from pathlib import Path

import h5py

from ..errors import ConfigError, CosimError, DiskFullError, Problem
from .statefile import load_tree, save_tree

FORMAT = 1


def checkpoint_dir(out_path) -> Path:
    """Folder holding the checkpoint of results file ``out_path``."""
    return Path(str(out_path) + ".ckpt")


def _sibling(d: Path, tag: str) -> Path:
    return d.with_name(d.name + tag)


def _objects(f: h5py.File) -> tuple[dict[str, int], list[str]]:
    """Lengths of the extendable datasets and the names of every group and dataset."""
    lengths, names = {}, []

    def visit(name, obj):
        names.append(name)
        if isinstance(obj, h5py.Dataset) and obj.maxshape and obj.maxshape[0] is None:
            lengths[name] = obj.shape[0]

    f.visititems(visit)
    return lengths, names


def write_checkpoint(participants, rec, step: int, extra: dict) -> None:
    """Write the coupled state after master step ``step`` as one unit (a crash keeps the previous one).

    Parameters
    ----------
    participants : list of Participant
        Each exports its own state into the checkpoint folder.
    rec : Recorder
        The results file (flushed; its datasets' lengths are recorded).
    step : int
    extra : dict
        Plain values the runner keeps with the checkpoint (``scheme_steps``, ``micro_done``).

    Raises
    ------
    DiskFullError
        If the disk fills while writing (the partial checkpoint is removed, the previous one kept).
    """
    rec.flush()
    final = checkpoint_dir(rec.path)
    new = _sibling(final, ".new")
    shutil.rmtree(new, ignore_errors=True)
    try:
        new.mkdir(parents=True)
        states = {p.name: p.export_state(p.save_state(), new) for p in participants}
        lengths, names = _objects(rec.file)
        caches = {p.name: p.cache_state() for p in participants}
        save_tree({**extra, "format": FORMAT, "step": step, "lengths": lengths, "objects": names, "states": states,
                   "caches": caches}, new / "state")
        _swap(new, final)
    except OSError as exc:
        shutil.rmtree(new, ignore_errors=True)
        if exc.errno == errno.ENOSPC:
            raise DiskFullError(rec.path, step, f"writing the checkpoint {final}") from None
        raise CosimError(f"cannot write the checkpoint {final} at step {step}: {exc}") from None


def _swap(new: Path, final: Path) -> None:
    old = _sibling(final, ".old")
    shutil.rmtree(old, ignore_errors=True)
    if final.exists():
        os.replace(final, old)
    os.replace(new, final)  # between the two renames the reader falls back to .old
    shutil.rmtree(old, ignore_errors=True)


def clear_checkpoint(out_path) -> None:
    """Remove the checkpoint of ``out_path`` (a new run into the same file)."""
    d = checkpoint_dir(out_path)
    for folder in (d, _sibling(d, ".new"), _sibling(d, ".old")):
        shutil.rmtree(folder, ignore_errors=True)


def _current(out_path) -> Path | None:
    d = checkpoint_dir(out_path)
    return next((x for x in (d, _sibling(d, ".old")) if (x / "state.json").is_file()), None)


def resume_problems(out_path) -> list[Problem]:
    """Why the results file ``out_path`` cannot be resumed (``[]`` if it can)."""
    try:
        with h5py.File(out_path, "r") as f:
            status = f.attrs.get("status")
    except OSError as exc:
        return [Problem("--resume", str(out_path), f"a readable cosim results file ({exc})")]
    if status == "complete":
        return [Problem("--resume", str(out_path), "the results of an unfinished run: this run is complete "
                                                   "(status complete), there is nothing to resume")]
    if _current(out_path) is None:
        old = (checkpoint_dir(out_path) / "state.pkl").is_file()
        why = ("its checkpoint is in the old pickle format, which cosim no longer reads (it can execute code)"
               if old else f"{checkpoint_dir(out_path)} holds no checkpoint; set outputs.checkpoint_every_steps")
        return [Problem("--resume", str(out_path), f"a results file with a checkpoint ({why})")]
    return []


def read_checkpoint(out_path) -> dict:
    """The last checkpoint of a results file (``folder``: where it was read from).

    Raises
    ------
    ConfigError
        Under ``--resume`` if there is no checkpoint or it cannot be read.
    """
    problems = resume_problems(out_path)
    if problems:
        raise ConfigError(problems)
    d = _current(out_path)
    try:
        ckpt = load_tree(d / "state")
        if ckpt.get("format") != FORMAT:
            raise ValueError(f"format {ckpt.get('format')!r}, expected {FORMAT}")
        ckpt["folder"] = str(d)
    except (OSError, ValueError, KeyError, TypeError, IndexError) as exc:
        raise ConfigError([Problem("--resume", str(d), f"a readable cosim checkpoint ({exc})")]) from None
    return ckpt


def restore(participants, ckpt: dict) -> None:
    """Put every participant back into its checkpointed state (each imports what it exported)."""
    for p in participants:
        p.restore_state(p.import_state(ckpt["states"][p.name], Path(ckpt["folder"])))
        p.restore_cache(ckpt["caches"][p.name])
