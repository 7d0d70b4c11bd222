"""Security of the DEM bridge against another local user and against a client without the run's secret.

A real LIGGGHTS worker is spawned through :class:`DemClient` as a run would. The "other user" is
``nobody`` (``setpriv --reuid=65534 --regid=65534 --clear-groups``; root only). The probe it runs tries
everything it can without the secret: reach the ipc socket, talk plain ZeroMQ or CURVE with a guessed
secret, send ``hello`` and a ``commands`` request with ``shell touch <marker>``, read the worker's
environment. Nothing may answer and the marker must not appear.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
import zmq

from cosim.errors import DemWorkerError
from cosim.models.dem import protocol as proto
from cosim.models.dem.client import DemClient
from cosim.models.dem.transport import Client
from helpers import liggghts_available

pytestmark = [pytest.mark.liggghts,
              pytest.mark.skipif(not liggghts_available(), reason="LIGGGHTS missing: apt-get install -y liggghts")]
NOBODY = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
AS_NOBODY = pytest.mark.skipif(os.geteuid() != 0 or shutil.which("setpriv") is None,
                               reason="needs root and setpriv to act as a second local user (nobody)")
BIG = 256 << 20  # the oversized frame: 256 MiB
WATCH_S = 8.0  # longer than such a frame takes to arrive when accepted (~5 s measured)

PROBE = r'''
import json, os, sys, zmq
sys.path.insert(0, sys.argv[4])
from cosim.models.dem import protocol as proto
from cosim.models.dem.auth import new_secret
from cosim.models.dem.transport import Client
address, marker, pid = sys.argv[1], sys.argv[2], int(sys.argv[3])
out = {"uid": os.getuid()}
if address.startswith("ipc://"):
    try:
        os.stat(address[6:])
        out["stat"] = "ok"
    except OSError as exc:
        out["stat"] = exc.strerror
try:
    open(f"/proc/{pid}/environ", "rb").read()
    out["environ"] = "read"
except OSError as exc:
    out["environ"] = exc.strerror
shell = ["shell touch " + marker]
guess = new_secret()
key = b"\0" * 32  # a guessed MAC key
attempts = {
    "plain_v1": [json.dumps({"v": 1, "id": 1, "step": 0, "cmd": "commands", "args": {"lines": shell},
                             "arrays": []}).encode()],
    "plain_v2": proto.request(1, 0, "commands", {"lines": shell}, key=key),
    "plain_hello": proto.request(1, 0, "hello", key=key),
}
for name, frames in attempts.items():
    s = zmq.Context.instance().socket(zmq.REQ)
    s.setsockopt(zmq.LINGER, 0)
    s.connect(address)
    s.send_multipart(frames)
    out[name] = "REPLY" if s.poll(1500) else "no reply"
    s.close(0)
c = Client(address, guess)
c.send(proto.request(1, 0, "commands", {"lines": shell}, key=c.keys.mac))
out["curve_guessed_secret"] = "REPLY" if c.poll(1.5) else "no reply"
c.close()
print(json.dumps(out))
'''


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def open_dir():
    """A world-traversable run dir (unlike pytest's 0700 tmp dirs): only the bridge itself may keep nobody out."""
    d = Path(tempfile.mkdtemp(prefix="cosim-sec-", dir="/tmp"))
    d.chmod(0o777)
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(params=["ipc", "tcp"])
def run(request, open_dir):
    address = None if request.param == "ipc" else f"tcp://127.0.0.1:{_free_port()}"
    c = DemClient(open_dir / "run", address=address, timeout_s=30)
    hello, _ = c.request("hello")
    yield c, hello["pid"]
    c.close()


def _probe(client, pid, marker) -> dict:
    script = marker.parent / "probe.py"
    script.write_text(PROBE)
    script.chmod(0o644)
    r = subprocess.run([*NOBODY, sys.executable, str(script), client.address, str(marker), str(pid),
                        str(Path(__file__).resolve().parents[1])], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@AS_NOBODY
def test_second_user_cannot_reach_the_worker(run, open_dir):
    client, pid = run
    marker = open_dir / "pwned"
    out = _probe(client, pid, marker)
    assert out["uid"] == 65534
    assert out["environ"] == "Permission denied"  # the secret travels in the worker's environment
    if client.address.startswith("ipc://"):
        assert out["stat"] == "Permission denied"  # the socket sits in a 0700 directory
    for attempt in ("plain_v1", "plain_v2", "plain_hello", "curve_guessed_secret"):
        assert out[attempt] == "no reply", attempt
    assert not marker.exists()
    assert client.request("hello")[0]["pid"] == pid  # the worker still serves its master


@AS_NOBODY
def test_ipc_socket_opened_up_still_needs_the_secret(open_dir):
    # Defence in depth: even with the directory and the socket made world-accessible, nothing gets through.
    c = DemClient(open_dir / "run", timeout_s=30)
    try:
        pid = c.request("hello")[0]["pid"]
        sock = Path(c.address[len("ipc://"):])
        sock.parent.chmod(0o755)
        sock.chmod(0o777)
        marker = open_dir / "pwned"
        out = _probe(c, pid, marker)
        assert out["stat"] == "ok"
        for attempt in ("plain_v1", "plain_v2", "plain_hello", "curve_guessed_secret"):
            assert out[attempt] == "no reply", attempt
        assert not marker.exists()
    finally:
        c.close()


@AS_NOBODY
def test_port_squatter_gets_nothing_and_the_master_refuses(open_dir):
    port = _free_port()
    squat = r'''
import sys, zmq
s = zmq.Context.instance().socket(zmq.REP)
s.bind(sys.argv[1])
print("bound", flush=True)
print("GOT A MESSAGE" if s.poll(8000) else "nothing", flush=True)
'''
    script = open_dir / "squat.py"
    script.write_text(squat)
    script.chmod(0o644)
    squatter = subprocess.Popen([*NOBODY, sys.executable, str(script), f"tcp://127.0.0.1:{port}"],
                                stdout=subprocess.PIPE, text=True)
    try:
        assert squatter.stdout.readline().strip() == "bound"
        c = DemClient(open_dir / "run", address=f"tcp://127.0.0.1:{port}", timeout_s=30)
        with pytest.raises(DemWorkerError, match="died") as exc:  # the worker cannot bind: never a fake hello
            c.request("hello")
        assert "cannot bind" in (exc.value.liggghts_error or "")
        c.close()
        assert squatter.stdout.readline().strip() == "nothing"  # the CURVE handshake never completed
    finally:
        squatter.kill()
        squatter.wait()


def test_token_not_on_the_command_line_and_socket_dir_private(tmp_path):
    c = DemClient(tmp_path, timeout_s=30)
    try:
        pid = c.request("hello")[0]["pid"]
        cmdline = Path(f"/proc/{pid}/cmdline").read_bytes()
        assert c.secret.encode() not in cmdline and b"--token" not in cmdline
        assert c.secret.encode() in Path(f"/proc/{pid}/environ").read_bytes()  # where it is meant to be
        sock = Path(c.address[len("ipc://"):])
        assert (sock.parent.stat().st_mode & 0o777) == 0o700 and (sock.stat().st_mode & 0o777) == 0o600
    finally:
        c.close()
    assert not sock.parent.exists()  # the private dir is removed with the run's worker


@pytest.fixture
def tcp_worker(tmp_path):
    c = DemClient(tmp_path, address=f"tcp://127.0.0.1:{_free_port()}", timeout_s=30)
    pid = c.request("hello")[0]["pid"]
    yield c, pid
    c.close()


class _PlainReq:
    """A REQ socket without CURVE (what a client without the secret can open)."""

    def __init__(self, address):
        self.sock = zmq.Context.instance().socket(zmq.REQ)
        self.sock.setsockopt(zmq.LINGER, 0)
        self.sock.connect(address)

    def send(self, frames):
        self.sock.send_multipart(frames, copy=False)

    def poll(self, timeout_s):
        return bool(self.sock.poll(int(timeout_s * 1000)))

    def close(self):
        self.sock.close(0)


def _rss_bytes(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise AssertionError("no VmRSS")


@pytest.mark.parametrize("who", ["no_secret", "right_secret"])
def test_oversized_frame_refused_before_allocation(tcp_worker, who):
    # Measured without the limit (COSIM_DEM_MAX_MESSAGE_BYTES=1 GiB): the 256 MiB frame arrived after ~5 s
    # (CURVE) and the worker's RSS peaked 480 MiB higher. With the 64 MiB default it must not move.
    client, pid = tcp_worker
    rss0 = _rss_bytes(pid)
    frames = [b"\0" * proto.MAC_BYTES, np.zeros(BIG // 8).tobytes()]
    # no secret: plain ZeroMQ; right secret: the right CURVE keys but a frame over MAXMSGSIZE (ZeroMQ drops
    # the peer on reading the frame's size field)
    raw = _PlainReq(client.address) if who == "no_secret" else Client(client.address, client.secret, BIG * 2)
    raw.send(frames)
    del frames
    peak, replied, t_end = 0, False, time.monotonic() + WATCH_S
    while time.monotonic() < t_end and not replied:
        replied = raw.poll(0.1)
        peak = max(peak, _rss_bytes(pid) - rss0)
    raw.close()
    print(f"worker RSS peak growth over {WATCH_S:g} s after a {BIG >> 20} MiB frame ({who}): {peak / 2**20:.1f} MiB")
    assert not replied and peak < 16 << 20
    assert client.request("hello")[0]["pid"] == pid  # still serving


@pytest.fixture(scope="module")
def shared_worker(tmp_path_factory):
    c = DemClient(tmp_path_factory.mktemp("allow"), timeout_s=30)
    yield c, c.request("hello")[0]["pid"]
    c.close()


@pytest.mark.parametrize("line, named", [
    ("shell touch {marker}", "'shell'"), ("include /etc/passwd", "'include'"), ("log {marker}", "'log'"),
    ("print hi file {marker}", "'print'"), ("write_restart {marker}", "'write_restart'"),
    ("dump d all atom 1 {marker}", "'dump'"), ("variable c string shell", "variable style 'string'"),
    ("variable e getenv HOME", "variable style 'getenv'"), ("${{c}} touch {marker}", "'$'"),
    ("run 10 every 5 shell", "'every' is refused"), ("fix p all print 1 hi file {marker}", "'file'"),
    ("fix a all ave/time 1 1 1 c_x", "fix style 'ave/time'"), ("jump SELF", "'jump'"), ("label x", "'label'"),
    ('region d block 0 1 0 1 0 1 "shell"', "'\"'"), ("region d block 0 1 0 1 0 1 & ", "'&'"),
])
def test_allow_list_refuses_with_the_right_secret(shared_worker, line, named, tmp_path):
    client, pid = shared_worker
    marker = tmp_path / "made_by_liggghts"
    with pytest.raises(DemWorkerError, match="refused 'commands'") as exc:
        client.request("commands", {"lines": ["units si", line.format(marker=marker)]})
    assert named in str(exc.value) and "CommandRefused" in str(exc.value)
    assert not marker.exists()
    assert client.request("hello")[0]["pid"] == pid  # a refused line runs nothing, the worker survives
