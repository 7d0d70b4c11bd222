"""The ``dem-worker`` command: connect mode over loopback tcp and the non-loopback token rule."""

from __future__ import annotations

import socket
import subprocess
import sys
import time

import pytest

from cosim.dem.client import DemClient
from cosim.errors import DemWorkerError

pytestmark = pytest.mark.liggghts


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _worker(tmp_path, bind, *extra):
    cmd = [sys.executable, "-m", "cosim.dem.cli", "--bind", bind, "--log", str(tmp_path / "w.log"), *extra]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def test_connect_mode_to_a_separately_started_worker(tmp_path):
    addr = f"tcp://127.0.0.1:{_free_port()}"
    proc = _worker(tmp_path, addr)
    try:
        c = DemClient(tmp_path, connect=addr, log_path=tmp_path / "w.log", timeout_s=30)
        hello, _ = c.request("hello")
        assert hello["pid"] == proc.pid and "LIGGGHTS-PUBLIC 3.8" in hello["liggghts_version"]
        assert not c.spawned and c.proc is None
        c.close()
        assert proc.wait(10) == 0  # the shutdown request ends the worker cleanly
    finally:
        if proc.poll() is None:
            proc.kill()


def test_non_loopback_bind_without_token_is_refused(tmp_path):
    proc = _worker(tmp_path, f"tcp://0.0.0.0:{_free_port()}")
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 2 and "token" in err


def test_non_loopback_bind_with_token_rejects_requests_without_it(tmp_path):
    port = _free_port()
    proc = _worker(tmp_path, f"tcp://0.0.0.0:{port}", "--token", "per-run-secret")
    try:
        bad = DemClient(tmp_path, connect=f"tcp://127.0.0.1:{port}", timeout_s=30)
        with pytest.raises(DemWorkerError, match="token"):
            bad.request("hello")
        good = DemClient(tmp_path, connect=f"tcp://127.0.0.1:{port}", token="per-run-secret", timeout_s=30)
        assert good.request("hello")[0]["protocol"] == 1
        good.close()
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()


def test_spawned_worker_exits_when_its_master_dies(tmp_path):
    """A master killed without cleanup must not leave an orphan worker (it polls its parent, 1 s)."""
    code = ("import sys, time; from cosim.dem.client import DemClient; "
            f"c = DemClient({str(tmp_path)!r}); print(c.request('hello')[0]['pid'], flush=True); time.sleep(60)")
    master = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    pid = int(master.stdout.readline())
    master.kill()
    master.wait()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and _alive(pid):
        time.sleep(0.1)
    assert not _alive(pid)


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except FileNotFoundError:
        return False
