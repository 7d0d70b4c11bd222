"""Checkpoints and cosim run --resume after the master is killed."""

import json
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from helpers import SOFT_SMOKE, cli_sets, liggghts_available

ML = ["configs/moving_load.yaml", "--set", "duration_s=0.3", "--set", "run_length_m=25",
      "--set", "outputs.checkpoint_every_steps=500", "--set", "outputs.flush_every_steps=100"]
SMOKE = ["configs/smoke.yaml", "--set", "outputs.checkpoint_every_steps=100", "--set", "outputs.flush_every_steps=50",
         *cli_sets(SOFT_SMOKE)]


def _cosim(*args, **kw):
    return subprocess.run([sys.executable, "-m", "cosim.cli", "run", *args, "--quiet"], capture_output=True,
                          text=True, **kw)


def _kill_after_checkpoint(args, out, min_step):
    p = subprocess.Popen([sys.executable, "-m", "cosim.cli", "run", *args, "--out", str(out), "--quiet"],
                         start_new_session=True)
    ck = out.parent / (out.name + ".ckpt") / "state.json"
    deadline = time.time() + 300
    while time.time() < deadline:
        try:
            if json.loads(ck.read_text())["__dict__"]["step"] >= min_step:
                break
        except (OSError, ValueError, KeyError):  # not written yet, or being renamed into place
            pass
        time.sleep(0.2)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()


def _compare(a, b, key):
    with h5py.File(a) as fa, h5py.File(b) as fb:
        assert fb.attrs["status"] == "complete"
        assert fa[key].shape == fb[key].shape
        return fa[key][:], fb[key][:]


def test_master_killed_and_resumed_matches_exactly(tmp_path):
    # Lumped scene: every participant's state is restored exactly, so the resumed run is bit-identical.
    ref, out = tmp_path / "ref.h5", tmp_path / "cut.h5"
    assert _cosim(*ML, "--out", str(ref)).returncode == 0
    _kill_after_checkpoint(ML, out, 1000)
    r = _cosim("--resume", str(out))
    assert r.returncode == 0, r.stderr
    a, b = _compare(ref, out, "observe/rail_z_m")
    assert np.array_equal(a, b)


@pytest.mark.liggghts
@pytest.mark.skipif(not liggghts_available(), reason="LIGGGHTS missing: apt-get install -y liggghts")
def test_dem_run_killed_and_resumed(tmp_path):
    # DEM scene: master state exact at the checkpoint; the LIGGGHTS restart round trip is bit-exact in state, but
    # re-issued set-up lets the runs drift apart by round-off (the notes measured 7e-7 m after 1000 DEM steps).
    # Rail displacements must agree within 1e-3 of their peak; rows before the checkpoint are identical.
    ref, out = tmp_path / "ref.h5", tmp_path / "cut.h5"
    assert _cosim(*SMOKE, "--out", str(ref)).returncode == 0
    _kill_after_checkpoint(SMOKE, out, 300)
    r = _cosim("--resume", str(out))
    assert r.returncode == 0, r.stderr
    a, b = _compare(ref, out, "observe/rail_z_m")
    assert np.array_equal(a[:300], b[:300])
    assert np.abs(a - b).max() < 1e-3 * np.abs(a).max()
