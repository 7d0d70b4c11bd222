"""A small typed ctypes layer over the LIGGGHTS (LAMMPS) C library.

Only the DEM worker process loads this module's library: LIGGGHTS errors call
``exit()``, so it must never live inside the master process.

Traps of the Debian build handled here (see ``docs/dem.md``): ``-screen none``
segfaults, so the screen goes to ``/dev/null``; LIGGGHTS errors are written to
the log only, so :func:`last_error_line` reads them back from the log file.
"""

from __future__ import annotations

import ctypes
import os
import re
from pathlib import Path

import numpy as np

from .mpi import SerialComm, load_first

LIB_NAMES = ("libliggghts.so.3", "libliggghts.so")
INSTALL_HINT = "install it with: apt-get install -y liggghts libliggghts-dev"

_dp = ctypes.POINTER(ctypes.c_double)
_dpp = ctypes.POINTER(_dp)


def load_library(names: tuple[str, ...] = LIB_NAMES) -> ctypes.CDLL:
    """Load ``libliggghts`` (or ``$COSIM_LIGGGHTS_LIB``) and declare the C prototypes.

    Raises
    ------
    DemWorkerError
        If no LIGGGHTS library can be loaded; the message says how to install it.
    """
    env = os.environ.get("COSIM_LIGGGHTS_LIB")
    lib = load_first((env,) if env else names, INSTALL_HINT, "LIGGGHTS")
    vp, cp = ctypes.c_void_p, ctypes.c_char_p
    lib.lammps_open_no_mpi.argtypes = [ctypes.c_int, ctypes.POINTER(cp), ctypes.POINTER(vp)]
    lib.lammps_open_no_mpi.restype = None
    lib.lammps_open.argtypes = [ctypes.c_int, ctypes.POINTER(cp), vp, ctypes.POINTER(vp)]
    lib.lammps_open.restype = None
    lib.lammps_close.argtypes = [vp]
    lib.lammps_file.argtypes = [vp, cp]
    lib.lammps_command.argtypes = [vp, cp]
    lib.lammps_command.restype = cp
    lib.lammps_free.argtypes = [vp]
    lib.lammps_extract_global.argtypes = [vp, cp]
    lib.lammps_extract_global.restype = vp
    lib.lammps_extract_atom.argtypes = [vp, cp]
    lib.lammps_extract_atom.restype = vp
    lib.lammps_extract_compute.argtypes = [vp, cp, ctypes.c_int, ctypes.c_int]
    lib.lammps_extract_compute.restype = vp
    lib.lammps_extract_fix.argtypes = [vp, cp, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int]
    lib.lammps_extract_fix.restype = vp
    lib.lammps_get_natoms.argtypes = [vp]
    lib.lammps_get_natoms.restype = ctypes.c_int
    for fn in (lib.lammps_gather_atoms, lib.lammps_scatter_atoms):
        fn.argtypes = [vp, cp, ctypes.c_int, ctypes.c_int, vp]
        fn.restype = None
    return lib


def last_error_line(log_path: str | Path | None) -> str | None:
    """Return the last line containing ``ERROR`` in a LIGGGHTS log, or ``None``."""
    if log_path is None:
        return None
    try:
        text = Path(log_path).read_text(errors="replace")
    except OSError:
        return None
    hits = [ln.strip() for ln in text.splitlines() if "ERROR" in ln]
    return hits[-1] if hits else None


class Lammps:
    """One LIGGGHTS instance opened through the C API.

    Parameters
    ----------
    log_path : str or Path
        LIGGGHTS log file (errors are written there only; under MPI by rank 0).
    comm : SerialComm or MpiComm, optional
        With an MPI communicator (``comm.handle`` set, MPI already initialised) the instance is opened
        with ``lammps_open`` on it and LIGGGHTS decomposes the domain over its ranks; otherwise
        ``lammps_open_no_mpi``.

    Notes
    -----
    Under decomposition every rank must call the collective methods (commands, ``gather_atoms``,
    :meth:`all_atoms`) in the same order; :meth:`atom_array` and :meth:`fix_atom_array` are views of the
    rank's own atoms only.
    """

    def __init__(self, log_path: str | Path, comm=None):
        self.lib = load_library()
        self.log_path = Path(log_path)
        self.comm = comm if comm is not None else SerialComm()
        self.rank, self.nprocs = self.comm.rank, self.comm.size
        args = [b"liggghts", b"-screen", b"/dev/null", b"-log", str(self.log_path).encode(), b"-nocite"]
        argv = (ctypes.c_char_p * len(args))(*args)
        self._h = ctypes.c_void_p()
        if self.comm.handle is not None:
            self.lib.lammps_open(len(args), argv, comm.handle, ctypes.byref(self._h))
        else:
            self.lib.lammps_open_no_mpi(len(args), argv, ctypes.byref(self._h))
        self._version: str | None = None

    @property
    def version(self) -> str:
        """LIGGGHTS version string from the log header (read once the log is flushed)."""
        if self._version is None:
            self.command(f"log {self.log_path} append")  # re-opening flushes the header
            self._version = self._read_version()
        return self._version

    def _read_version(self) -> str:
        try:
            head = self.log_path.read_text(errors="replace")[:400]
        except OSError:
            return "unknown"
        m = re.search(r"LIGGGHTS \(Version ([^)]*)\)", head)
        return m.group(1).strip() if m else head.splitlines()[0] if head else "unknown"

    # ------------------------------------------------------------ commands
    def command(self, line: str) -> None:
        """Execute one input line (a LIGGGHTS error exits the process)."""
        self.lib.lammps_command(self._h, line.encode())

    def commands(self, lines) -> None:
        """Execute several input lines; blank lines and ``#`` comments are skipped."""
        for line in lines:
            s = line.strip()
            if s and not s.startswith("#"):
                self.command(s)

    def file(self, path: str | Path) -> None:
        """Execute an input file."""
        self.lib.lammps_file(self._h, str(path).encode())

    # ------------------------------------------------------------ extract
    def extract_global_int(self, name: str) -> int:
        """Integer global (``natoms``, ``nlocal``, ``ntimestep``)."""
        p = self.lib.lammps_extract_global(self._h, name.encode())
        if not p:
            raise KeyError(name)
        ctype = ctypes.c_int64 if name in ("natoms", "ntimestep") else ctypes.c_int
        return int(ctypes.cast(p, ctypes.POINTER(ctype))[0])

    def extract_global_float(self, name: str) -> float:
        """Double global (``dt``, ``boxxlo`` ...)."""
        p = self.lib.lammps_extract_global(self._h, name.encode())
        if not p:
            raise KeyError(name)
        return float(ctypes.cast(p, _dp)[0])

    def _copy_free_double(self, p) -> float:
        if not p:
            raise KeyError("extract returned NULL")
        value = float(ctypes.cast(p, _dp)[0])
        self.lib.lammps_free(p)
        return value

    def extract_fix_scalar(self, fix_id: str) -> float:
        """Global scalar of a fix (the returned malloc'd double is freed)."""
        return self._copy_free_double(self.lib.lammps_extract_fix(self._h, fix_id.encode(), 0, 0, 0, 0))

    def extract_fix_vector(self, fix_id: str, n: int) -> np.ndarray:
        """First ``n`` entries of a fix's global vector (each returned double freed)."""
        f = self.lib.lammps_extract_fix
        return np.array([self._copy_free_double(f(self._h, fix_id.encode(), 0, 1, i, 0)) for i in range(n)])

    def extract_compute_scalar(self, compute_id: str) -> float:
        """Global scalar of a compute (pointer into LIGGGHTS, not freed)."""
        p = self.lib.lammps_extract_compute(self._h, compute_id.encode(), 0, 0)
        if not p:
            raise KeyError(compute_id)
        return float(ctypes.cast(p, _dp)[0])

    def extract_compute_local_array(self, compute_id: str, nrows: int, ncols: int) -> np.ndarray:
        """Copy of a local-array compute (a ``double**`` whose rows are one block)."""
        p = self.lib.lammps_extract_compute(self._h, compute_id.encode(), 2, 2)
        if not p or nrows == 0:
            return np.zeros((0, ncols))
        rows = ctypes.cast(p, _dpp)
        return np.ctypeslib.as_array(rows[0], shape=(nrows, ncols)).copy()

    def atom_array(self, name: str, ncols: int, dtype=np.float64) -> np.ndarray:
        """Zero-copy view of a per-atom array of the local atoms (serial: all atoms).

        ``name`` is e.g. ``x``, ``v``, ``f``, ``omega`` (``ncols=3``, ``double**``) or
        ``radius``, ``rmass`` (``ncols=1``, ``double*``) or ``id`` (``int*``).
        """
        n = self.extract_global_int("nlocal")
        p = self.lib.lammps_extract_atom(self._h, name.encode())
        if not p or n == 0:
            return np.zeros((n, ncols) if ncols > 1 else n, dtype=dtype)
        if ncols > 1:
            first = ctypes.cast(p, _dpp)[0]
            return np.ctypeslib.as_array(first, shape=(n, ncols))
        ctype = ctypes.c_int if dtype == np.int32 else ctypes.c_double
        return np.ctypeslib.as_array(ctypes.cast(p, ctypes.POINTER(ctype)), shape=(n,))

    def fix_atom_array(self, fix_id: str, ncols: int) -> np.ndarray:
        """Zero-copy view of a per-atom array of a fix (e.g. ``property/atom``)."""
        n = self.extract_global_int("nlocal")
        p = self.lib.lammps_extract_fix(self._h, fix_id.encode(), 1, 2, 0, 0)
        if not p or n == 0:
            return np.zeros((n, ncols))
        return np.ctypeslib.as_array(ctypes.cast(p, _dpp)[0], shape=(n, ncols))

    def get_natoms(self) -> int:
        """Global number of atoms."""
        return int(self.lib.lammps_get_natoms(self._h))

    def gather_atoms(self, name: str, count: int, dtype=np.float64) -> np.ndarray:
        """Gather a per-atom quantity ordered by atom ID, shape (natoms, count) (collective).

        ``dtype`` ``np.int32`` gathers an ``int`` quantity (``id``, ``image``, ``type``).
        """
        n = self.get_natoms()
        kind = 0 if dtype == np.int32 else 1
        unset = np.iinfo(np.int32).min if kind == 0 else np.nan  # the library leaves the buffer alone on failure
        out = np.full(n * count, unset, dtype=dtype)
        self.lib.lammps_gather_atoms(self._h, name.encode(), kind, count, out.ctypes.data)
        if (out == unset).all() if kind == 0 else np.isnan(out).any():
            raise RuntimeError(f"lammps_gather_atoms({name!r}) failed: the atom IDs are not 1..{n} (atoms lost?)")
        return out.reshape(n, count)

    def all_atoms(self, name: str, ncols: int, dtype=np.float64) -> np.ndarray:
        """Per-atom array of ALL atoms, same shapes as :meth:`atom_array` (collective under MPI).

        Serial: the zero-copy view of the local atoms (LIGGGHTS' local order). Decomposed: gathered by
        atom ID on every rank. Arrays from this method share one atom order within a mode; use
        :meth:`set_fix_atom_array` to write values given in that order.
        """
        if self.nprocs == 1:
            return self.atom_array(name, ncols, dtype)
        out = self.gather_atoms(name, ncols, dtype)
        return out if ncols > 1 else out[:, 0]

    def set_fix_atom_array(self, fix_id: str, values: np.ndarray) -> None:
        """Write a per-atom fix array from ``values`` in :meth:`all_atoms` order (each rank its own atoms)."""
        dest = self.fix_atom_array(fix_id, values.shape[1])
        if self.nprocs == 1:
            dest[:] = values
        elif len(dest):
            dest[:] = values[self.atom_array("id", 1, np.int32) - 1]  # gathered order is by ID (1-based)

    def scatter_atoms(self, name: str, values: np.ndarray) -> None:
        """Scatter a per-atom double quantity ordered by atom ID, shape (natoms, count)."""
        arr = np.ascontiguousarray(values, dtype=np.float64)
        count = arr.shape[1] if arr.ndim == 2 else 1
        self.lib.lammps_scatter_atoms(self._h, name.encode(), 1, count, arr.ctypes.data)

    def close(self) -> None:
        """Close the instance (safe to call twice)."""
        if self._h:
            self.lib.lammps_close(self._h)
            self._h = ctypes.c_void_p()
