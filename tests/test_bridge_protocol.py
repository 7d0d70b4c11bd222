"""Wire protocol, address policy and client fault handling against a FAKE server (no LIGGGHTS)."""

from __future__ import annotations

import subprocess
import sys
import threading

import numpy as np
import pytest
import zmq

from cosim.dem import protocol as proto
from cosim.dem.client import DemClient
from cosim.dem.transport import Server, check_bind, ipc_address, is_loopback, token_ok
from cosim.errors import ConfigError, DemWorkerError


class FakeDemServer(threading.Thread):
    """A FAKE worker: answers with a scripted behaviour, never runs LIGGGHTS."""

    def __init__(self, address, behaviour="echo", token=None):
        super().__init__(daemon=True)
        self.server = Server(address, token)
        self.behaviour = behaviour
        self.seen = []

    def run(self):
        while True:
            try:
                frames = self.server.recv()
            except zmq.ZMQError:
                return
            head, arrays = proto.decode(frames)
            self.seen.append(head)
            if self.behaviour == "silent":
                continue
            if not token_ok(self.server.token, head.get("token")):
                self.server.send(proto.reply_error(head["id"], head["step"], "bad or missing token"))
            elif self.behaviour == "error":
                self.server.send(proto.reply_error(head["id"], head["step"], "remote says no"))
            else:
                doubled = {k: 2 * v for k, v in arrays.items()}
                self.server.send(proto.reply_ok(head["id"], head["step"], {"cmd": head["cmd"]}, doubled))
            if head["cmd"] == "shutdown":
                self.server.close()
                return


def test_roundtrip_keeps_arrays_bit_exact():
    a = {"v": np.array([1.0, -2.5, 3e-300]), "f": np.arange(12.0).reshape(4, 3)}
    head, out = proto.decode(proto.request(7, 3, "step", {"n_steps": 5}, a))
    assert head["cmd"] == "step" and head["id"] == 7 and head["step"] == 3 and head["args"] == {"n_steps": 5}
    for k in a:
        assert out[k].shape == a[k].shape and np.array_equal(out[k], a[k])


@pytest.mark.parametrize("mangle", ["version", "frames", "size", "dtype", "json"])
def test_bad_messages_are_rejected(mangle):
    frames = proto.request(1, 0, "step", arrays={"v": np.zeros(3)})
    if mangle == "version":
        frames[0] = frames[0].replace(b'"v":1', b'"v":99')
    elif mangle == "frames":
        frames = frames[:1]
    elif mangle == "size":
        frames[1] = frames[1][:8]
    elif mangle == "dtype":
        frames[0] = frames[0].replace(b"<f8", b"<f4")
    else:
        frames[0] = b"{not json"
    with pytest.raises(proto.ProtocolError):
        proto.decode(frames)


def test_header_is_json_not_pickle():
    frames = proto.request(1, 0, "hello")
    assert frames[0].startswith(b"{") and b"pickle" not in frames[0]


def test_address_policy():
    assert is_loopback("ipc:///tmp/x.sock") and is_loopback("tcp://127.0.0.1:5555")
    assert is_loopback("tcp://localhost:1") and not is_loopback("tcp://0.0.0.0:5555")
    check_bind("tcp://127.0.0.1:5555", None)
    check_bind("tcp://0.0.0.0:5555", "secret")
    with pytest.raises(ConfigError) as exc:
        check_bind("tcp://0.0.0.0:5555", None)
    assert "token" in str(exc.value)
    with pytest.raises(ConfigError):
        check_bind("udp://127.0.0.1:1", None)


def test_ipc_address_in_run_dir_or_short_fallback(tmp_path):
    assert ipc_address(tmp_path) == f"ipc://{tmp_path.resolve()}/dem.sock"
    long_dir = tmp_path / ("x" * 120)
    addr = ipc_address(long_dir)
    assert addr.startswith("ipc://") and len(addr) < 107 and addr == ipc_address(long_dir)


def _client(tmp_path, address, **kw):
    return DemClient(tmp_path, connect=address, timeout_s=kw.pop("timeout_s", 5.0), **kw)


def test_request_reply_through_fake_server(tmp_path):
    addr = f"ipc://{tmp_path}/fake.sock"
    srv = FakeDemServer(addr)
    srv.start()
    c = _client(tmp_path, addr)
    res, out = c.request("step", {"n_steps": 3}, {"f": np.ones((17, 3))}, step=4, time_s=0.1)
    assert res == {"cmd": "step"} and np.array_equal(out["f"], 2 * np.ones((17, 3)))
    assert srv.seen[0]["step"] == 4
    c.close()


def test_token_is_sent_and_checked(tmp_path):
    addr = f"ipc://{tmp_path}/fake.sock"
    srv = FakeDemServer(addr, token="s3cret")
    srv.start()
    with pytest.raises(DemWorkerError, match="token"):
        _client(tmp_path, addr).request("hello")
    c = _client(tmp_path / "b", addr, token="s3cret")
    assert c.request("hello")[0] == {"cmd": "hello"}
    c.close()


def test_error_reply_becomes_dem_worker_error(tmp_path):
    addr = f"ipc://{tmp_path}/fake.sock"
    FakeDemServer(addr, "error").start()
    with pytest.raises(DemWorkerError, match="remote says no"):
        _client(tmp_path, addr).request("step", step=2, time_s=0.5)


def test_hang_hits_timeout_and_is_not_resent(tmp_path):
    addr = f"ipc://{tmp_path}/fake.sock"
    srv = FakeDemServer(addr, "silent")
    srv.start()
    c = _client(tmp_path, addr, timeout_s=0.5)
    (tmp_path / "liggghts.log").write_text("run 10\nERROR: Lost atoms: original 10 current 9\n")
    with pytest.raises(DemWorkerError) as exc:
        c.request("step", step=11, time_s=0.011)
    msg = str(exc.value)
    assert "within 0.5 s" in msg and "step 11" in msg and exc.value.liggghts_error.startswith("ERROR: Lost")
    with pytest.raises(DemWorkerError, match="unusable"):
        c.request("step")
    assert len(srv.seen) == 1  # the step request was sent exactly once


def test_dead_process_is_detected_with_log_error(tmp_path):
    addr = f"ipc://{tmp_path}/fake.sock"
    FakeDemServer(addr, "silent").start()
    c = _client(tmp_path, addr, timeout_s=30.0)
    (tmp_path / "liggghts.log").write_text("ERROR: Invalid fix style (./src/modify.cpp:1)\n")
    c.proc = subprocess.Popen([sys.executable, "-c", "import sys; sys.exit(1)"])  # stands in for a worker
    with pytest.raises(DemWorkerError) as exc:
        c.request("step", step=5, time_s=0.005)
    assert "died (exit code 1)" in str(exc.value) and "Invalid fix style" in exc.value.liggghts_error
