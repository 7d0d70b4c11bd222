"""The ``dem-worker`` command: connect mode over loopback tcp, the secret rule (env or 0600 file, never argv)."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import pytest

from cosim.errors import DemWorkerError
from cosim.models.dem.auth import new_secret, write_token_file
from cosim.models.dem.client import DemClient

pytestmark = pytest.mark.liggghts


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _worker(tmp_path, bind, *extra, secret=None):
    cmd = [sys.executable, "-m", "cosim.models.dem.cli", "--bind", bind, "--log", str(tmp_path / "w.log"), *extra]
    env = {k: v for k, v in os.environ.items() if k != "COSIM_DEM_TOKEN"}
    if secret:
        env["COSIM_DEM_TOKEN"] = secret
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)


def test_connect_mode_to_a_separately_started_worker(tmp_path, monkeypatch):
    addr, secret = f"tcp://127.0.0.1:{_free_port()}", new_secret()
    proc = _worker(tmp_path, addr, secret=secret)
    monkeypatch.setenv("COSIM_DEM_TOKEN", secret)  # connect mode reads the same variable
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


@pytest.mark.parametrize("bind", ["tcp://127.0.0.1:{port}", "tcp://0.0.0.0:{port}", "ipc://{tmp}/w.sock"])
def test_bind_without_secret_is_refused(tmp_path, bind):
    proc = _worker(tmp_path, bind.format(port=_free_port(), tmp=tmp_path))
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 2 and "COSIM_DEM_TOKEN" in err and "--token-file" in err


def test_token_on_the_command_line_is_refused(tmp_path):
    proc = _worker(tmp_path, f"tcp://127.0.0.1:{_free_port()}", "--token", new_secret())
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 2 and "--token is refused" in err and "--token-file" in err


def test_token_file_worker_rejects_clients_without_the_secret(tmp_path):
    port, secret = _free_port(), new_secret()
    tok = write_token_file(tmp_path / "dem.token", secret)
    proc = _worker(tmp_path, f"tcp://0.0.0.0:{port}", "--token-file", str(tok))
    try:
        bad = DemClient(tmp_path, connect=f"tcp://127.0.0.1:{port}", token=new_secret(), timeout_s=2)
        with pytest.raises(DemWorkerError, match="no reply"):
            bad.request("hello")
        good = DemClient(tmp_path, connect=f"tcp://127.0.0.1:{port}", token_file=tok, timeout_s=30)
        assert good.request("hello")[0]["protocol"] == 2
        good.close()
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()


def test_token_file_readable_by_others_is_refused(tmp_path):
    tok = write_token_file(tmp_path / "dem.token", new_secret())
    tok.chmod(0o640)
    proc = _worker(tmp_path, f"tcp://127.0.0.1:{_free_port()}", "--token-file", str(tok))
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 2 and "mode 0600" in err


def test_spawned_worker_exits_when_its_master_dies(tmp_path):
    """A master killed without cleanup must not leave an orphan worker (parent-death signal)."""
    code = ("import sys, time; from cosim.models.dem.client import DemClient; "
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
