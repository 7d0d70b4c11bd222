"""MPI for the DEM worker through ctypes (OpenMPI's ``libmpi.so.40``; no mpi4py).

Used only by a worker started under ``mpirun -np N`` with N > 1 (``dem.ranks``). Rank 0 owns the bridge
socket; it broadcasts every request's raw frames with :meth:`MpiComm.bcast_frames` so that all ranks
issue the same LIGGGHTS commands. OpenMPI's predefined handles (``MPI_COMM_WORLD``, ``MPI_BYTE``,
``MPI_INT``) are the addresses of the exported symbols ``ompi_mpi_comm_world``, ``ompi_mpi_byte`` and
``ompi_mpi_int``. A serial worker uses :class:`SerialComm`, which has the same interface.
"""

from __future__ import annotations

import ctypes
import os

import numpy as np

from ...errors import DemWorkerError

LIBMPI_NAMES = ("libmpi.so.40", "libmpi.so")
STOP = -1  # frame count broadcast by rank 0 to end the worker loop on every rank


class SerialComm:
    """One rank: broadcasts are the identity."""

    rank, size = 0, 1
    handle = None

    def bcast_frames(self, frames: list[bytes] | None) -> list[bytes] | None:
        """Return ``frames`` (``None`` stops the worker)."""
        return frames

    def bcast_flag(self, flag: bool) -> bool:
        """Return ``flag``."""
        return bool(flag)

    def finalize(self) -> None:
        """Nothing to do."""


def load_first(names, hint: str, what: str) -> ctypes.CDLL:
    """The first of ``names`` that loads, with ``RTLD_GLOBAL``; :class:`DemWorkerError` naming ``what`` and
    ``hint`` (how to install it) if none does. Empty names are skipped."""
    errors = []
    for name in names:
        if not name:
            continue
        try:
            return ctypes.CDLL(name, mode=ctypes.RTLD_GLOBAL)
        except OSError as exc:
            errors.append(str(exc))
    raise DemWorkerError(f"{what} library not found ({'; '.join(errors)}); {hint}")


def load_libmpi(names: tuple[str, ...] = LIBMPI_NAMES) -> ctypes.CDLL:
    """Load libmpi with ``RTLD_GLOBAL`` (OpenMPI's plugins and libliggghts resolve against it).

    Raises
    ------
    DemWorkerError
        If no MPI library can be loaded.
    """
    lib = load_first((os.environ.get("COSIM_MPI_LIB") or "",) + names,
                     "dem.ranks > 1 needs OpenMPI (apt-get install -y openmpi-bin)", "MPI")
    vp, ip = ctypes.c_void_p, ctypes.POINTER(ctypes.c_int)
    lib.MPI_Init.argtypes = [vp, vp]
    lib.MPI_Initialized.argtypes = [ip]
    lib.MPI_Comm_rank.argtypes = [vp, ip]
    lib.MPI_Comm_size.argtypes = [vp, ip]
    lib.MPI_Bcast.argtypes = [vp, ctypes.c_int, vp, ctypes.c_int, vp]
    lib.MPI_Finalize.argtypes = []
    return lib


def _handle(lib: ctypes.CDLL, symbol: str) -> ctypes.c_void_p:
    """OpenMPI predefined handle = address of its exported object."""
    return ctypes.c_void_p(ctypes.addressof(ctypes.c_char.in_dll(lib, symbol)))


class MpiComm:
    """``MPI_COMM_WORLD`` of a worker under ``mpirun``: rank, size, broadcasts from rank 0.

    Initialises MPI (once per process) on construction; load it before ``libliggghts``.
    """

    def __init__(self):
        self.lib = load_libmpi()
        done = ctypes.c_int(0)
        self.lib.MPI_Initialized(ctypes.byref(done))
        if not done.value:
            self._check(self.lib.MPI_Init(None, None), "MPI_Init")
        self.handle = _handle(self.lib, "ompi_mpi_comm_world")
        self._byte, self._int = _handle(self.lib, "ompi_mpi_byte"), _handle(self.lib, "ompi_mpi_int")
        r, s = ctypes.c_int(), ctypes.c_int()
        self._check(self.lib.MPI_Comm_rank(self.handle, ctypes.byref(r)), "MPI_Comm_rank")
        self._check(self.lib.MPI_Comm_size(self.handle, ctypes.byref(s)), "MPI_Comm_size")
        self.rank, self.size = r.value, s.value

    @staticmethod
    def _check(rc: int, what: str) -> None:
        if rc != 0:
            raise DemWorkerError(f"{what} failed with MPI error code {rc}")

    def _bcast(self, buf: np.ndarray, dtype) -> None:
        """In-place broadcast of a contiguous numpy buffer from rank 0."""
        self._check(self.lib.MPI_Bcast(buf.ctypes.data, buf.size, dtype, 0, self.handle), "MPI_Bcast")

    def bcast_ints(self, values) -> np.ndarray:
        """Broadcast int32 values from rank 0 (``values`` is the length on the other ranks)."""
        buf = np.ascontiguousarray(values, dtype=np.int32) if self.rank == 0 else np.zeros(values, np.int32)
        self._bcast(buf, self._int)
        return buf

    def bcast_frames(self, frames: list[bytes] | None) -> list[bytes] | None:
        """Rank 0's request frames on every rank: count, lengths, then the concatenated bytes.

        ``frames`` is read on rank 0 only; ``None`` there means stop (``None`` is returned on all ranks).
        """
        root = self.rank == 0
        count = int(self.bcast_ints([STOP if frames is None else len(frames)] if root else 1)[0])
        if count == STOP:
            return None
        lengths = self.bcast_ints([len(f) for f in frames] if root else count).astype(np.int64)
        if root:
            payload = np.frombuffer(b"".join(bytes(f) for f in frames), np.uint8).copy()
        else:
            payload = np.zeros(int(lengths.sum()), np.uint8)
        if payload.size:
            self._bcast(payload, self._byte)
        ends = np.cumsum(lengths)
        data = payload.tobytes()
        return [data[e - n:e] for e, n in zip(ends, lengths, strict=True)]

    def bcast_flag(self, flag: bool) -> bool:
        """Rank 0's boolean on every rank (e.g. a file-exists check that must agree)."""
        return bool(self.bcast_ints([int(bool(flag))] if self.rank == 0 else 1)[0])

    def finalize(self) -> None:
        """``MPI_Finalize`` (after ``lammps_close``); safe to call twice."""
        if self.lib is not None:
            self.lib.MPI_Finalize()
            self.lib = None


def make_comm(ranks: int) -> SerialComm | MpiComm:
    """The communicator of a worker expected to run on ``ranks`` ranks.

    Raises
    ------
    DemWorkerError
        If MPI reports a different size (e.g. ``--ranks 2`` without ``mpirun -np 2``).
    """
    if ranks <= 1:
        return SerialComm()
    comm = MpiComm()
    if comm.size != ranks:
        size = comm.size
        comm.finalize()
        raise DemWorkerError(f"dem-worker --ranks {ranks} runs on {size} MPI rank(s): start it as "
                             f"mpirun -np {ranks} ... dem-worker --ranks {ranks}")
    return comm
