"""Checks of a results path before anything is written (``cosim run --out``).

A results path is refused (as a :class:`~cosim.errors.Problem` under
``--out``) if it is the scene file, a folder, an existing file that is not a
cosim results file, or if its folder cannot be created or written (a
read-only file system, ``/proc``, a path through a regular file). Missing
folders are created by the run.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..errors import Problem


def is_results_file(path) -> bool:
    """True if ``path`` is an HDF5 file written by cosim (it has the ``config_yaml`` root attribute)."""
    import h5py

    try:
        if not h5py.is_hdf5(path):
            return False
        with h5py.File(path, "r") as f:
            return "config_yaml" in f.attrs
    except OSError:
        return False


def recorded_scene(path) -> tuple[object, str, str | None]:
    """What a results file recorded of its run: ``(config_yaml, config_source, status)``.

    Raises
    ------
    OSError
        If ``path`` is not a readable HDF5 file.
    KeyError
        If it has no recorded config.
    """
    import h5py

    with h5py.File(path, "r") as f:
        return f.attrs["config_yaml"], str(f.attrs.get("config_source", path)), f.attrs.get("status")


def out_problems(out, scene_file=None) -> list[Problem]:
    """Why ``out`` cannot receive the results of a new run (``[]`` if it can)."""
    out = Path(out)
    if out.exists():
        if scene_file is not None and Path(scene_file).exists() and os.path.samefile(out, scene_file):
            return [Problem("--out", str(out), "a results path other than the scene file (it would be overwritten)")]
        if out.is_dir():
            return [Problem("--out", str(out), "a file path, not a folder (e.g. runs/scene.h5)")]
        if not is_results_file(out):
            return [Problem("--out", str(out), "a new file or an existing cosim results file (this file is not one; "
                                               "cosim does not overwrite it)")]
    return _folder_problems(out.absolute().parent)


def _folder_problems(folder: Path) -> list[Problem]:
    existing = folder
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        return [Problem("--out", str(folder), f"a folder that exists or can be created ({existing} is a file)")]
    try:
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".cosim-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        return [Problem("--out", str(folder), f"a writable folder ({existing}: {exc.strerror or exc})")]
    return []
