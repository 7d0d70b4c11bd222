"""Master-side client of the DEM worker: spawn or connect, requests with death/hang detection.

Spawn mode generates the run's secret and gives it to the worker in ``$COSIM_DEM_TOKEN`` (never on the
command line), binds it to a private ipc socket (:func:`~.transport.private_socket_dir`) unless an address is
given, and checks the ``hello`` reply: the HMAC of a fresh nonce (the worker knows the secret) and the pid
(the spawned process, or a child of the spawned ``mpirun``). Connect mode takes the secret from ``token``,
``token_file`` or ``$COSIM_DEM_TOKEN``.
"""

from __future__ import annotations

import hmac
import itertools
import os
import secrets
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import zmq

from ...errors import ConfigError, DemWorkerError, Problem
from . import protocol as proto
from .auth import ENV_VAR, curve_keys, find_secret, hello_proof, new_secret
from .lammps import last_error_line
from .liveness import children, parent_of, pdeathsig_prefix, sample
from .transport import Client, check_bind, ipc_address, private_socket_dir

POLL_SLICE_S = 0.05
MPIRUN_TERM_WAIT_S = 3.0
#: a worker stopped (state T) this long is reported; a pending request with no CPU progress this long too
STOPPED_S, STALLED_S = 1.0, 30.0
#: ``step`` requests: hung after max(HANG_MIN_S, HANG_FACTOR x the mean step round trip) (capped by timeout_s)
HANG_MIN_S, HANG_FACTOR, HANG_SAMPLES = 10.0, 20.0, 3


class DemClient:
    """One connection to a DEM worker.

    Parameters
    ----------
    run_dir : str or Path
        Run folder: the worker's LIGGGHTS log and its STL files go there (and the private ipc socket dir).
    address : str, optional
        Address for a spawned worker (default ``ipc://<private dir>/dem.sock``).
    connect : str, optional
        Address of an already running worker (connect mode: nothing is spawned).
    token : str, optional
        The run's secret (spawn mode: generated when not given; connect mode: else ``token_file`` or
        ``$COSIM_DEM_TOKEN``).
    token_file : str or Path, optional
        Connect mode: a mode-0600 file holding the worker's secret.
    log_path : str or Path, optional
        Worker's LIGGGHTS log (connect mode: where to look for ``ERROR:`` lines).
    timeout_s : float
        Longest wait for a reply before the worker is declared hung (``step`` requests: at most
        max(10 s, 20 x their mean round trip) once 3 have been timed).
    ranks : int
        MPI ranks of a spawned worker; > 1 runs it under ``mpirun -np ranks`` (see :func:`mpirun_prefix`).
    """

    def __init__(self, run_dir, address: str | None = None, connect: str | None = None,
                 token: str | None = None, log_path=None, timeout_s: float = 120.0, ranks: int = 1,
                 token_file=None):
        self.run_dir = Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.spawned = connect is None
        self.sock_dir = private_socket_dir(self.run_dir) if self.spawned and not address else None
        self.address = connect or address or ipc_address(self.sock_dir)
        self.secret = token or (new_secret() if self.spawned else find_secret(token_file))
        if not self.secret:
            raise ConfigError([Problem("dem.token_file", None, f"connect mode needs the worker's secret: "
                                       f"set ${ENV_VAR} or dem.token_file (a mode-0600 file)")])
        self.keys = curve_keys(self.secret)
        self.log_path = Path(log_path) if log_path else self.run_dir / "liggghts.log"
        self.timeout_s = float(timeout_s)
        self.proc: subprocess.Popen | None = None
        self._ids = itertools.count(1)
        self.broken: str | None = None
        self.last_latency_s = 0.0
        self.step_latencies: list[float] = []
        self.ranks = int(ranks)
        try:
            if self.spawned:
                self._spawn()
            self.sock = Client(self.address, self.secret)
        except BaseException:
            self._remove_sock_dir()
            raise

    def _spawn(self) -> None:
        check_bind(self.address, self.secret)
        cmd = [sys.executable, "-m", "cosim.models.dem.cli", "--bind", self.address, "--log", str(self.log_path),
               "--workdir", str(self.run_dir / "dem_work"), "--parent-pid", str(os.getpid())]
        env = {**os.environ, ENV_VAR: self.secret}
        if self.ranks > 1:
            cmd = [*pdeathsig_prefix(sys.executable), *mpirun_prefix(self.ranks, env), *cmd, "--ranks", str(self.ranks)]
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
            Worker died (with LIGGGHTS' last ``ERROR:`` line), is stopped, hung past the timeout, replied
            with an error, or failed the ``hello`` proof.
        KeyboardInterrupt
            Re-raised after the worker was killed and the socket closed (no request is left half-done).
        """
        if self.broken:
            raise DemWorkerError(f"DEM worker unusable: {self.broken}", last_error_line(self.log_path))
        msg_id = next(self._ids)
        nonce = secrets.token_hex(16) if cmd == "hello" else None
        if nonce:
            args = {**(args or {}), "nonce": nonce}
        frames = proto.request(msg_id, step, cmd, args, arrays, key=self.keys.mac)
        if proto.size(frames) > self.sock.max_bytes:
            raise DemWorkerError(f"{cmd!r} request of {proto.size(frames)} bytes exceeds the bridge's maximum "
                                 f"message size {self.sock.max_bytes} (COSIM_DEM_MAX_MESSAGE_BYTES)")
        t0 = time.perf_counter()
        try:
            self.sock.send(frames)
            self._wait(cmd, step, time_s, self._timeout(cmd, timeout_s))
            head, out = proto.decode(self.sock.recv(), key=self.keys.mac, kind=proto.REPLY)
        except KeyboardInterrupt:
            self.abandon(f"interrupted during {cmd!r}")
            raise
        except (zmq.ZMQError, proto.ProtocolError) as exc:
            self._fail(f"bad exchange for {cmd!r} at step {step} (t = {time_s:.6g} s): {exc}")
        self.last_latency_s = time.perf_counter() - t0
        if cmd == "step":
            self.step_latencies.append(self.last_latency_s)
        if head.get("id") != msg_id:
            raise DemWorkerError(f"reply id {head.get('id')} does not match request {msg_id}")
        if head.get("status") != "ok":
            raise DemWorkerError(f"DEM worker refused {cmd!r} at step {step} (t = {time_s:.6g} s): "
                                 f"{head.get('message')}", last_error_line(self.log_path))
        result = head.get("result", {})
        if nonce:
            self._check_hello(result, nonce)
        return result, out

    def _timeout(self, cmd: str, timeout_s: float | None) -> float:
        if timeout_s is not None:
            return timeout_s
        lat = self.step_latencies
        if cmd == "step" and len(lat) >= HANG_SAMPLES:
            return min(self.timeout_s, max(HANG_MIN_S, HANG_FACTOR * sum(lat) / len(lat)))
        return self.timeout_s

    def _check_hello(self, result: dict, nonce: str) -> None:
        """The worker proves the secret; a spawned worker's pid is ours (or a child of our mpirun)."""
        if not hmac.compare_digest(str(result.get("proof", "")), hello_proof(self.keys, nonce)):
            self._fail(f"the process answering on {self.address} does not know the run's secret")
        if self.proc is not None and Path("/proc").is_dir():
            pid = int(result.get("pid", -1))
            ok = pid == self.proc.pid if self.ranks == 1 else parent_of(pid) == self.proc.pid
            if not ok:
                self._fail(f"the process answering on {self.address} (pid {pid}) is not the spawned worker "
                           f"(pid {self.proc.pid})")

    def worker_pids(self) -> list[int]:
        """Pids doing the work: the spawned process, or the ranks under the spawned ``mpirun``."""
        if self.proc is None:
            return []
        return children(self.proc.pid) if self.ranks > 1 else [self.proc.pid]

    def _wait(self, cmd: str, step: int, time_s: float, timeout_s: float) -> None:
        where = f"{cmd!r} at step {step} (t = {time_s:.6g} s)"
        now = time.monotonic()
        deadline, stopped_since, cpu, cpu_since = now + timeout_s, None, -1.0, now
        while not self.sock.poll(POLL_SLICE_S):
            now = time.monotonic()
            rc = self.proc.poll() if self.proc is not None else None
            if rc is not None:
                self._fail(f"DEM worker died ({_describe_rc(rc)}) during {where}")
            if self.proc is not None:
                s = sample(self.worker_pids())
                stopped_since = (stopped_since or now) if s.stopped() else None
                if stopped_since is not None and now - stopped_since >= STOPPED_S:
                    self._fail(f"DEM worker is stopped (pid {', '.join(map(str, s.stopped()))} in state T: "
                               f"SIGSTOP or a debugger) during {where}")
                if s.cpu_s != cpu:
                    cpu, cpu_since = s.cpu_s, now
                elif s.states and now - cpu_since >= STALLED_S:
                    self._fail(f"DEM worker used no CPU for {STALLED_S:g} s during {where}; it is alive (hung?)")
            if now > deadline:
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
    def abandon(self, reason: str) -> None:
        """Give up on the worker at once: close the socket (linger 0) and kill a spawned worker."""
        self.broken = reason
        self.sock.close()
        if self.proc is not None and self.proc.poll() is None:
            self._kill()
            try:
                self.proc.wait(MPIRUN_TERM_WAIT_S)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        self._remove_sock_dir()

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
        self._remove_sock_dir()

    def _remove_sock_dir(self) -> None:
        if self.sock_dir is not None:
            shutil.rmtree(self.sock_dir, ignore_errors=True)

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
