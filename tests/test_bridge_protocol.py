"""Wire protocol, address policy and client fault handling against a FAKE server (no LIGGGHTS)."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import zmq

from cosim.errors import ConfigError, DemWorkerError
from cosim.models.dem import protocol as proto
from cosim.models.dem.auth import curve_keys, hello_proof, new_secret, read_token_file, write_token_file
from cosim.models.dem.client import DemClient
from cosim.models.dem.transport import Server, check_bind, ipc_address, is_loopback, private_socket_dir

SECRET = new_secret()
KEY = curve_keys(SECRET).mac


class FakeDemServer(threading.Thread):
    """A FAKE worker: answers with a scripted behaviour, never runs LIGGGHTS."""

    def __init__(self, address, behaviour="echo", secret=SECRET):
        super().__init__(daemon=True)
        self.server = Server(address, secret)
        self.key = self.server.keys.mac
        self.behaviour = behaviour
        self.seen = []

    def run(self):
        while True:
            try:
                frames = self.server.recv()
            except zmq.ZMQError:
                return
            head, arrays = proto.decode(frames, key=self.key, kind=proto.REQUEST)
            self.seen.append(head)
            if self.behaviour == "silent" or (self.behaviour == "silent_after_3" and len(self.seen) > 3):
                continue
            if self.behaviour == "error":
                self.server.send(proto.reply_error(head["id"], head["step"], "remote says no", key=self.key))
            else:
                doubled = {k: 2 * v for k, v in arrays.items()}
                res = {"cmd": head["cmd"]}
                if head["cmd"] == "hello":
                    nonce = head["args"]["nonce"]
                    res["proof"] = "0" * 64 if self.behaviour == "impostor" else hello_proof(self.server.keys, nonce)
                self.server.send(proto.reply_ok(head["id"], head["step"], res, doubled, key=self.key))
            if head["cmd"] == "shutdown":
                self.server.close()
                return


def test_roundtrip_keeps_arrays_bit_exact():
    a = {"v": np.array([1.0, -2.5, 3e-300]), "f": np.arange(12.0).reshape(4, 3)}
    head, out = proto.decode(proto.request(7, 3, "step", {"n_steps": 5}, a, key=KEY), key=KEY, kind=proto.REQUEST)
    assert head["cmd"] == "step" and head["id"] == 7 and head["step"] == 3 and head["args"] == {"n_steps": 5}
    assert head["v"] == proto.PROTOCOL_VERSION == 2
    for k in a:
        assert out[k].shape == a[k].shape and np.array_equal(out[k], a[k])


def _remac(frames):
    return [proto.mac(KEY, proto.REQUEST, frames[1:]), *frames[1:]]


@pytest.mark.parametrize("mangle", ["version", "frames", "size", "dtype", "json", "header_size"])
def test_bad_messages_are_rejected(mangle):
    frames = proto.request(1, 0, "step", arrays={"v": np.zeros(3)}, key=KEY)
    if mangle == "version":
        frames[1] = frames[1].replace(b'"v":2', b'"v":1')
    elif mangle == "frames":
        frames = frames[:2]
    elif mangle == "size":
        frames[2] = frames[2][:8]
    elif mangle == "dtype":
        frames[1] = frames[1].replace(b"<f8", b"<f4")
    elif mangle == "header_size":
        frames[1] = b" " * (proto.MAX_HEADER_BYTES + 1)
    else:
        frames[1] = b"{not json"
    with pytest.raises(proto.ProtocolError) as exc:
        proto.decode(_remac(frames), key=KEY, kind=proto.REQUEST)  # a valid MAC: the later checks still bite
    assert not isinstance(exc.value, proto.AuthError)


@pytest.mark.parametrize("mangle", ["no_mac", "short_mac", "wrong_key", "tampered", "reply_as_request"])
def test_mac_is_checked_before_anything_else(mangle):
    frames = proto.request(1, 0, "step", arrays={"v": np.zeros(3)}, key=KEY)
    if mangle == "no_mac":
        frames = frames[1:]
    elif mangle == "short_mac":
        frames[0] = frames[0][:31]
    elif mangle == "wrong_key":
        frames = proto.request(1, 0, "step", arrays={"v": np.zeros(3)}, key=curve_keys(new_secret()).mac)
    elif mangle == "tampered":
        frames[2] = np.ones(3).tobytes()
    else:
        frames = proto.reply_ok(1, 0, {}, key=KEY)
    frames_bad_json = [frames[0], b"{not json", *frames[2:]] if mangle == "tampered" else frames
    for f in (frames, frames_bad_json):
        with pytest.raises(proto.AuthError, match="^unauthorised$"):
            proto.decode(f, key=KEY, kind=proto.REQUEST)


def test_header_is_json_not_pickle():
    frames = proto.request(1, 0, "hello", key=KEY)
    assert len(frames[0]) == proto.MAC_BYTES and frames[1].startswith(b"{") and b"pickle" not in frames[1]


def test_address_policy():
    assert is_loopback("ipc:///tmp/x.sock") and is_loopback("tcp://127.0.0.1:5555")
    assert is_loopback("tcp://localhost:1") and not is_loopback("tcp://0.0.0.0:5555")
    check_bind("tcp://127.0.0.1:5555", SECRET)
    check_bind("tcp://0.0.0.0:5555", SECRET)
    for addr in ("tcp://127.0.0.1:5555", "ipc:///tmp/x.sock", "tcp://0.0.0.0:5555"):  # every bind needs a secret
        with pytest.raises(ConfigError) as exc:
            check_bind(addr, None)
        assert "COSIM_DEM_TOKEN" in str(exc.value)
    with pytest.raises(ConfigError):
        check_bind("udp://127.0.0.1:1", SECRET)
    with pytest.raises(ConfigError, match="at least 32"):
        curve_keys("short")


def test_ipc_socket_dir_is_private_and_unpredictable(tmp_path):
    a, b = private_socket_dir(tmp_path), private_socket_dir(tmp_path)
    assert a != b and a.parent == tmp_path.resolve() and (a.stat().st_mode & 0o777) == 0o700
    long_dir = tmp_path / ("x" * 120)
    c = private_socket_dir(long_dir)
    addr = ipc_address(c)
    assert addr.startswith("ipc://") and len(addr) < 107 and (c.stat().st_mode & 0o777) == 0o700
    c.rmdir()  # in the shared temp dir: do not leave it behind
    assert c.name.startswith("cosim-dem-") and c.name != "cosim-dem-" and c.parent != long_dir


def test_token_file_must_be_private(tmp_path):
    f = write_token_file(tmp_path / "tok", SECRET)
    assert (f.stat().st_mode & 0o777) == 0o600 and read_token_file(f) == SECRET
    f.chmod(0o644)
    with pytest.raises(ConfigError, match="mode 0600"):
        read_token_file(f)
    (tmp_path / "link").symlink_to(f)
    with pytest.raises(ConfigError):
        read_token_file(tmp_path / "link")


def _client(tmp_path, address, **kw):
    kw.setdefault("token", SECRET)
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


def test_wrong_secret_gets_no_reply_right_secret_does(tmp_path):
    addr = f"ipc://{tmp_path}/fake.sock"
    srv = FakeDemServer(addr)
    srv.start()
    with pytest.raises(DemWorkerError, match="no reply"):  # the CURVE handshake fails: nothing is delivered
        _client(tmp_path, addr, token=new_secret(), timeout_s=1.0).request("hello")
    assert srv.seen == []
    c = _client(tmp_path / "b", addr)
    assert c.request("hello")[0]["cmd"] == "hello"
    c.close()


def test_connect_mode_without_a_secret_is_refused(tmp_path, monkeypatch):
    monkeypatch.delenv("COSIM_DEM_TOKEN", raising=False)
    with pytest.raises(ConfigError, match="COSIM_DEM_TOKEN"):
        DemClient(tmp_path, connect="tcp://127.0.0.1:1")


def test_hello_without_the_proof_is_refused(tmp_path):
    addr = f"ipc://{tmp_path}/fake.sock"
    FakeDemServer(addr, "impostor").start()
    c = _client(tmp_path, addr)
    with pytest.raises(DemWorkerError, match="does not know the run's secret"):
        c.request("hello")
    with pytest.raises(DemWorkerError, match="unusable"):
        c.request("step")


def test_oversized_request_is_refused_before_sending(tmp_path, monkeypatch):
    monkeypatch.setenv("COSIM_DEM_MAX_MESSAGE_BYTES", "4096")
    addr = f"ipc://{tmp_path}/fake.sock"
    srv = FakeDemServer(addr)
    srv.start()
    c = _client(tmp_path, addr)
    with pytest.raises(DemWorkerError, match="exceeds the bridge's maximum message size 4096"):
        c.request("step", arrays={"f": np.zeros(1000)})
    assert c.request("step", arrays={"f": np.zeros(10)})[1]["f"].shape == (10,)
    assert len(srv.seen) == 1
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


def test_step_hang_timeout_follows_the_measured_step_cost(tmp_path, monkeypatch):
    # After 3 timed steps a silent worker is reported after max(HANG_MIN_S, 20 x mean step), not timeout_s.
    import cosim.models.dem.client as client_mod

    monkeypatch.setattr(client_mod, "HANG_MIN_S", 0.5)
    addr = f"ipc://{tmp_path}/fake.sock"
    FakeDemServer(addr, "silent_after_3").start()
    c = _client(tmp_path, addr, timeout_s=60.0)
    for k in range(3):
        c.request("step", {"n_steps": 1}, step=k)
    assert len(c.step_latencies) == 3 and max(c.step_latencies) < 0.02
    t0 = time.monotonic()
    with pytest.raises(DemWorkerError, match=r"no reply to 'step' within 0.5 s at step 3"):
        c.request("step", {"n_steps": 1}, step=3)
    assert time.monotonic() - t0 < 2.0
