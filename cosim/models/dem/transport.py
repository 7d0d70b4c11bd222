"""ZeroMQ REQ/REP transport of the DEM bridge and its address policy.

Every bind needs the run's secret (:mod:`cosim.models.dem.auth`), loopback and ipc included: both sockets use
ZeroMQ's CURVE mechanism with key pairs derived from it, and the worker's ZAP handler admits only the
master's public key, so a peer without the secret never gets a message through (the handshake fails
before any frame is accepted). ``MAXMSGSIZE`` (default 64 MiB, ``COSIM_DEM_MAX_MESSAGE_BYTES``) makes
ZeroMQ drop a peer that announces a larger frame before allocating it.

Default address: ``ipc://<private dir>/dem.sock``, the directory made by :func:`private_socket_dir`
(``mkdtemp``: unpredictable name, mode 0700) inside the run dir, or in the temp dir when the run path is
too long for a Unix socket. ``tcp://127.0.0.1:PORT`` optional; non-loopback addresses are allowed too
(same secret rule).
"""

from __future__ import annotations

import hmac
import ipaddress
import os
import tempfile
from pathlib import Path

import zmq
from zmq.auth.thread import ThreadAuthenticator

from ...errors import ConfigError, Problem
from .auth import curve_keys

LOOPBACK_NAMES = ("localhost",)
IPC_PATH_MAX = 100  # Unix socket paths are limited to ~107 bytes
SOCKET_NAME = "dem.sock"
MAX_MESSAGE_ENV = "COSIM_DEM_MAX_MESSAGE_BYTES"
DEFAULT_MAX_MESSAGE_BYTES = 64 << 20


def max_message_bytes(env: dict | None = None) -> int:
    """Largest frame either end accepts: ``$COSIM_DEM_MAX_MESSAGE_BYTES`` or 64 MiB."""
    raw = (env if env is not None else os.environ).get(MAX_MESSAGE_ENV)
    try:
        value = int(raw) if raw else DEFAULT_MAX_MESSAGE_BYTES
    except ValueError:
        value = 0
    if value < 1024:
        raise ConfigError([Problem(MAX_MESSAGE_ENV, raw, "an integer number of bytes >= 1024")])
    return value


def private_socket_dir(run_dir: str | Path) -> Path:
    """A new mode-0700 directory of unpredictable name for the ipc socket (in the run dir if short enough)."""
    run = Path(run_dir).resolve()
    probe = run / "cosim-dem-XXXXXXXX" / SOCKET_NAME
    base = run if len(str(probe).encode()) <= IPC_PATH_MAX else Path(tempfile.gettempdir())
    return Path(tempfile.mkdtemp(prefix="cosim-dem-", dir=base))


def ipc_address(sock_dir: str | Path) -> str:
    """``ipc://<sock_dir>/dem.sock``."""
    return f"ipc://{Path(sock_dir) / SOCKET_NAME}"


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


def check_bind(address: str, secret: str | None) -> None:
    """Refuse a bind address that is not ipc/tcp, and any bind without a secret.

    Raises
    ------
    ConfigError
        With every problem found.
    """
    problems = []
    if not address.startswith(("ipc://", "tcp://")):
        problems.append(Problem("dem.address", address, "ipc://PATH or tcp://HOST:PORT"))
    if not secret:
        problems.append(Problem("dem.token", None, f"a per-run secret for binding {address}: set $COSIM_DEM_TOKEN "
                                "or pass a mode-0600 --token-file (every bind needs one, loopback included)"))
    if problems:
        raise ConfigError(problems)


class _OneClientKey:
    """ZAP credentials provider admitting exactly one CURVE public key."""

    def __init__(self, key: bytes):
        self.key = key

    def callback(self, domain: str, key: bytes) -> bool:
        return hmac.compare_digest(key, self.key)


class Server:
    """REP socket of the worker: CURVE server, one admitted client key, ``MAXMSGSIZE``."""

    def __init__(self, address: str, secret: str | None, max_bytes: int | None = None):
        check_bind(address, secret)
        self.keys = curve_keys(secret)
        self.max_bytes = max_bytes or max_message_bytes()
        self.ctx = zmq.Context()
        self.auth = ThreadAuthenticator(self.ctx)
        self.auth.start()
        self.auth.configure_curve_callback("*", _OneClientKey(self.keys.client_public))
        self.sock = self.ctx.socket(zmq.REP)
        self.sock.setsockopt(zmq.LINGER, 0)
        self.sock.setsockopt(zmq.MAXMSGSIZE, self.max_bytes)
        self.sock.curve_server = True
        self.sock.curve_secretkey = self.keys.server_secret
        self.sock.curve_publickey = self.keys.server_public
        self.sock.bind(address)
        if address.startswith("ipc://"):
            os.chmod(address[len("ipc://"):], 0o600)
        self.address = address

    def recv(self) -> list[bytes]:
        """Wait for the next request (frames of an authenticated peer)."""
        return self.sock.recv_multipart(copy=True)

    def send(self, frames: list[bytes]) -> None:
        """Send the reply of the last request."""
        self.sock.send_multipart(frames, copy=False)

    def close(self) -> None:
        """Close the socket and stop the ZAP handler."""
        self.sock.close(0)
        self.auth.stop()
        self.ctx.term()


class Client:
    """REQ socket of the master (CURVE client); a request is never re-sent (see :class:`~.client.DemClient`)."""

    def __init__(self, address: str, secret: str, max_bytes: int | None = None):
        self.keys = curve_keys(secret)
        self.max_bytes = max_bytes or max_message_bytes()
        self.ctx = zmq.Context.instance()
        self.sock = self.ctx.socket(zmq.REQ)
        self.sock.setsockopt(zmq.LINGER, 0)
        self.sock.setsockopt(zmq.MAXMSGSIZE, self.max_bytes)
        self.sock.curve_serverkey = self.keys.server_public
        self.sock.curve_publickey = self.keys.client_public
        self.sock.curve_secretkey = self.keys.client_secret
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
        """Close the socket at once (linger 0; a REQ socket cannot be reused after a lost reply)."""
        self.sock.close(0)
