"""ZeroMQ REQ/REP transport of the DEM bridge and its address policy.

Default address ``ipc://<run dir>/dem.sock``; ``tcp://127.0.0.1:PORT`` optional.
Binding any non-loopback address requires an explicit token (refused otherwise);
the server then rejects every request whose header does not carry that token.
"""

from __future__ import annotations

import hashlib
import hmac
import ipaddress
import os
import tempfile
from pathlib import Path

import zmq

from ..errors import ConfigError, Problem

LOOPBACK_NAMES = ("localhost",)


IPC_PATH_MAX = 100  # Unix socket paths are limited to ~107 bytes


def ipc_address(run_dir: str | Path) -> str:
    """Default address: ``ipc://<run dir>/dem.sock``, or a hashed ``/tmp`` path if that is too long."""
    path = str(Path(run_dir).resolve() / "dem.sock")
    if len(path.encode()) > IPC_PATH_MAX:
        digest = hashlib.sha256(path.encode()).hexdigest()[:16]
        path = str(Path(tempfile.gettempdir()) / f"cosim-dem-{digest}.sock")
    return f"ipc://{path}"


def is_loopback(address: str) -> bool:
    """True for ``ipc://`` and for ``tcp://`` on a loopback host."""
    if address.startswith("ipc://"):
        return True
    if not address.startswith("tcp://"):
        return False
    host = address[len("tcp://"):].rsplit(":", 1)[0].strip("[]")
    if host in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_bind(address: str, token: str | None) -> None:
    """Refuse a bind address that is not ipc/tcp, or non-loopback without a token.

    Raises
    ------
    ConfigError
        With every problem found.
    """
    problems = []
    if not address.startswith(("ipc://", "tcp://")):
        problems.append(Problem("dem.address", address, "ipc://PATH or tcp://HOST:PORT"))
    elif not is_loopback(address) and not token:
        problems.append(Problem("dem.token", token, f"a secret token: binding {address} is not loopback"))
    if problems:
        raise ConfigError(problems)


def token_ok(expected: str | None, got: str | None) -> bool:
    """Constant-time token comparison (any request passes when no token is set)."""
    if not expected:
        return True
    return got is not None and hmac.compare_digest(str(expected), str(got))


class Server:
    """REP socket of the worker."""

    def __init__(self, address: str, token: str | None = None):
        check_bind(address, token)
        self.ctx = zmq.Context.instance()
        self.sock = self.ctx.socket(zmq.REP)
        self.sock.setsockopt(zmq.LINGER, 0)
        self.sock.bind(address)
        self.address = address
        self.token = token

    def recv(self, parent_pid: int | None = None, poll_s: float = 1.0, mpirun: bool = False) -> list[bytes] | None:
        """Wait for a request; ``None`` once the process ``parent_pid`` is gone.

        ``parent_pid`` is the parent, or with ``mpirun`` the parent of ``mpirun`` (then the worker also
        stops when ``mpirun`` itself is gone, i.e. when it is re-parented).
        """
        ppid0 = os.getppid()
        while parent_pid is not None and not self.sock.poll(int(poll_s * 1000)):
            if os.getppid() != (ppid0 if mpirun else parent_pid) or (mpirun and not _alive(parent_pid)):
                return None
        return self.sock.recv_multipart(copy=True)

    def send(self, frames: list[bytes]) -> None:
        """Send the reply of the last request."""
        self.sock.send_multipart(frames, copy=False)

    def close(self) -> None:
        """Close the socket."""
        self.sock.close(0)


def _alive(pid: int) -> bool:
    """True if process ``pid`` exists."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class Client:
    """REQ socket of the master; a request is never re-sent (see :class:`~.client.DemClient`)."""

    def __init__(self, address: str):
        self.ctx = zmq.Context.instance()
        self.sock = self.ctx.socket(zmq.REQ)
        self.sock.setsockopt(zmq.LINGER, 0)
        self.sock.connect(address)
        self.address = address

    def send(self, frames: list[bytes]) -> None:
        """Send one request."""
        self.sock.send_multipart(frames, copy=False)

    def poll(self, timeout_s: float) -> bool:
        """True when a reply is waiting within ``timeout_s``."""
        return bool(self.sock.poll(int(timeout_s * 1000), zmq.POLLIN))

    def recv(self) -> list[bytes]:
        """Receive the waiting reply."""
        return self.sock.recv_multipart(copy=True)

    def close(self) -> None:
        """Close the socket (a REQ socket cannot be reused after a lost reply)."""
        self.sock.close(0)
