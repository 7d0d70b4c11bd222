"""Master-side client of the DEM worker: spawn or connect, requests with death/hang detection."""

from __future__ import annotations

import itertools
import os
import secrets
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from ..errors import DemWorkerError
from . import protocol as proto
from .lammps import last_error_line
from .transport import Client, check_bind, ipc_address

POLL_SLICE_S = 0.05
MPIRUN_TERM_WAIT_S = 3.0


class DemClient:
    """One connection to a DEM worker.

    Parameters
    ----------
    run_dir : str or Path
        Run folder: the ipc socket, the worker's LIGGGHTS log and its STL files go there.
    address : str, optional
        Address for a spawned worker (default ``ipc://<run_dir>/dem.sock``).
    connect : str, optional
        Address of an already running worker (connect mode: nothing is spawned).
    token : str, optional
        Per-run token; generated for spawned non-loopback workers.
    log_path : str or Path, optional
        Worker's LIGGGHTS log (connect mode: where to look for ``ERROR:`` lines).
    timeout_s : float
        Longest wait for a reply before the worker is declared hung.
    ranks : int
        MPI ranks of a spawned worker; > 1 runs it under ``mpirun -np ranks`` (see :func:`mpirun_prefix`).
    """

    def __init__(self, run_dir, address: str | None = None, connect: str | None = None,
                 token: str | None = None, log_path=None, timeout_s: float = 120.0, ranks: int = 1):
        self.run_dir = Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.address = connect or address or ipc_address(self.run_dir)
        self.token = token
        self.log_path = Path(log_path) if log_path else self.run_dir / "liggghts.log"
        self.timeout_s = float(timeout_s)
        self.proc: subprocess.Popen | None = None
        self.spawned = connect is None
        self._ids = itertools.count(1)
        self.broken: str | None = None
        self.last_latency_s = 0.0
        self.ranks = int(ranks)
        if self.spawned:
            self._spawn()
        self.sock = Client(self.address)

    def _spawn(self) -> None:
        try:
            check_bind(self.address, self.token)
        except Exception:
            if self.token is None:
                self.token = secrets.token_hex(16)
            check_bind(self.address, self.token)
        cmd = [sys.executable, "-m", "cosim.dem.cli", "--bind", self.address, "--log", str(self.log_path),
               "--workdir", str(self.run_dir / "dem_work"), "--parent-pid", str(os.getpid())]
        env = dict(os.environ)
        if self.ranks > 1:
            cmd = [*mpirun_prefix(self.ranks, env), *cmd, "--ranks", str(self.ranks)]
        if self.token:
            env["COSIM_DEM_TOKEN"] = self.token
        self.stderr_path = self.run_dir / "dem_worker.stderr"
        with open(self.run_dir / "dem_worker.stdout", "wb") as out, open(self.stderr_path, "wb") as err:
            self.proc = subprocess.Popen(cmd, stdout=out, stderr=err, env=env, start_new_session=True)

    # ------------------------------------------------------------ requests
    def request(self, cmd: str, args: dict | None = None, arrays=None, step: int = -1,
                time_s: float = float("nan"), timeout_s: float | None = None):
        """Send one request and wait for its reply; never re-sent.

        Returns
        -------
        result : dict
        arrays : dict of numpy arrays

        Raises
        ------
        DemWorkerError
            Worker died (with LIGGGHTS' last ``ERROR:`` line), hung past the timeout,
            or replied with an error.
        """
        if self.broken:
            raise DemWorkerError(f"DEM worker unusable: {self.broken}", last_error_line(self.log_path))
        msg_id = next(self._ids)
        t0 = time.perf_counter()
        self.sock.send(proto.request(msg_id, step, cmd, args, arrays, self.token))
        self._wait(cmd, step, time_s, self.timeout_s if timeout_s is None else timeout_s)
        head, out = proto.decode(self.sock.recv())
        self.last_latency_s = time.perf_counter() - t0
        if head.get("id") != msg_id:
            raise DemWorkerError(f"reply id {head.get('id')} does not match request {msg_id}")
        if head.get("status") != "ok":
            raise DemWorkerError(f"DEM worker refused {cmd!r} at step {step} (t = {time_s:.6g} s): "
                                 f"{head.get('message')}", last_error_line(self.log_path))
        return head.get("result", {}), out

    def _wait(self, cmd: str, step: int, time_s: float, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while not self.sock.poll(POLL_SLICE_S):
            rc = self.proc.poll() if self.proc is not None else None
            if rc is not None:
                self._fail(f"DEM worker died ({_describe_rc(rc)}) during {cmd!r} at step {step} "
                           f"(t = {time_s:.6g} s)")
            if time.monotonic() > deadline:
                self._fail(f"DEM worker gave no reply to {cmd!r} within {timeout_s:g} s at step {step} "
                           f"(t = {time_s:.6g} s); it is {'alive (hung?)' if rc is None else 'dead'}")

    def _fail(self, message: str) -> None:
        self.broken = message
        self.sock.close()
        err = last_error_line(self.log_path) or self._stderr_tail()
        raise DemWorkerError(message, err)

    def _stderr_tail(self) -> str | None:
        path = getattr(self, "stderr_path", None)
        try:
            text = Path(path).read_text(errors="replace")
            lines = [ln for ln in text.splitlines() if ln.strip().strip("-")]  # mpirun frames its notes in ----
        except (OSError, TypeError):
            return None
        return lines[-1] if lines else None

    # ------------------------------------------------------------ shutdown
    def close(self, timeout_s: float = 5.0) -> None:
        """Ask the worker to stop, then make sure a spawned worker is gone."""
        if not self.broken:
            try:
                self.request("shutdown", timeout_s=timeout_s)
            except DemWorkerError:
                pass
            self.sock.close()
            self.broken = "closed"
        if self.proc is not None and self.proc.poll() is None:
            if self.broken != "closed":  # died or hung: do not wait for it
                self._kill()
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self._kill()
                self.proc.wait()

    def _kill(self) -> None:
        """SIGKILL the worker; under mpirun SIGTERM first (mpirun forwards it and reaps its ranks)."""
        if self.ranks > 1:
            self.proc.terminate()
            try:
                self.proc.wait(MPIRUN_TERM_WAIT_S)
                return
            except subprocess.TimeoutExpired:
                pass
        self.proc.kill()


def mpirun_prefix(ranks: int, env: dict) -> list[str]:
    """``mpirun -np ranks ...`` for a spawned worker; sets the OpenMPI root variables in ``env`` as root.

    ``--oversubscribe`` allows more ranks than cores; ``--bind-to none`` lets the ranks share the cores
    with the master; ``mpi_yield_when_idle`` makes ranks waiting in ``MPI_Bcast`` yield the CPU.

    Raises
    ------
    DemWorkerError
        If ``mpirun`` is not on ``PATH``.
    """
    exe = shutil.which(env.get("COSIM_MPIRUN", "mpirun"), path=env.get("PATH"))
    if exe is None:
        raise DemWorkerError(f"dem.ranks = {ranks} needs mpirun (OpenMPI), which is not on PATH: install it "
                             "with apt-get install -y openmpi-bin, or set dem.ranks: 1")
    if os.geteuid() == 0:
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return [exe, "-np", str(ranks), "--oversubscribe", "--bind-to", "none", "--mca", "mpi_yield_when_idle", "1"]


def _describe_rc(rc: int) -> str:
    if rc < 0:
        try:
            return f"killed by {signal.Signals(-rc).name}"
        except ValueError:
            return f"signal {-rc}"
    return f"exit code {rc}" + (" (segmentation fault)" if rc == 139 else "")
