"""End-to-end runs: HDF5 layout, units, provenance, reproducibility, killed runs keep data."""

import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import yaml

from cosim.run import run
from cosim.scene.load import load_scene

SHORT = ["track.zones[0].sleepers=30", "track.zones[1].sleepers=10", "track.zones[2].sleepers=20",
         "track.length_m=36", "loads.start_x_m=21", "run_length_m=2", "outputs.observe[0].x_m=22",
         "outputs.observe[1].x_m=22.3", "outputs.snapshot_every_steps=50"]


def _run(tmp_path, name="r.h5", extra=()):
    scene = load_scene("configs/moving_load.yaml", SHORT + list(extra))
    out = tmp_path / name
    run(scene, out, progress=False)
    return out


def test_results_layout_units_and_provenance(tmp_path):
    out = _run(tmp_path)
    with h5py.File(out) as f:
        assert f.attrs["status"] == "complete"
        cfg = yaml.safe_load(f.attrs["config_yaml"])
        assert cfg["track"]["zones"][0]["sleepers"] == 30
        assert f.attrs["cosim_version"] and f.attrs["git_commit"]
        missing = []
        f.visititems(lambda n, o: missing.append(n) if isinstance(o, h5py.Dataset) and "units" not in o.attrs
                     else None)
        assert not missing
        n = f["time_s"].shape[0]
        assert f["observe/rail_z_m"].shape == (n, 2) and f["load/x_m"].shape == (n, 8)
        assert f["snapshots/rail_z_m"].shape[1:] == (2, 119)
        # the load moves at the configured speed
        x = f["load/x_m"][:, 0]
        assert np.allclose(np.diff(x), 300 / 3.6 * 1e-4)
        # physical plausibility: the loaded rail deflects down by about a millimetre
        assert -2e-3 < f["observe/rail_z_m"][:].min() < -3e-4


def test_same_config_same_results(tmp_path):
    a, b = _run(tmp_path, "a.h5"), _run(tmp_path, "b.h5")
    with h5py.File(a) as fa, h5py.File(b) as fb:
        for k in ("observe/rail_z_m", "observe/fastener_compression_N", "load/x_m"):
            assert np.array_equal(fa[k][:], fb[k][:])


def test_only_requested_outputs(tmp_path):
    out = _run(tmp_path, extra=["outputs.histories=[rail_displacement]", "outputs.snapshot_every_steps=0"])
    with h5py.File(out) as f:
        assert set(f["observe"]) == {"rail_z_m"}  # vertical loads only: no lateral subsystem, no rail_y_m
        assert "snapshots" not in f and "coupling" not in f


def test_killed_run_keeps_flushed_rows(tmp_path):
    out = tmp_path / "killed.h5"
    cmd = [sys.executable, "-m", "cosim.cli", "run", "configs/moving_load.yaml", "--out", str(out), "--quiet",
           "--set", "outputs.flush_every_steps=50", "--set", "duration_s=0.3", "--set", "run_length_m=25"]
    p = subprocess.Popen(cmd, start_new_session=True)
    deadline = time.time() + 60
    rows = 0
    while time.time() < deadline and rows < 200:
        time.sleep(0.3)
        try:
            with h5py.File(out, "r", locking=False) as f:
                rows = f["time_s"].shape[0]
        except (OSError, KeyError):
            pass
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    with h5py.File(out, "r", locking=False) as f:
        assert f.attrs["status"] == "running"  # never closed
        n = f["time_s"].shape[0]
        assert n >= 200 and n % 50 == 0
        assert np.isfinite(f["observe/rail_z_m"][:n]).all()


def test_skip_complete_reruns_only_what_is_missing(tmp_path):
    # what `make sweep` relies on: a complete file of the same resolved scene is left alone; a different scene
    # (another speed) or an unfinished file (status 'running', e.g. a killed run) is run again.
    from click.testing import CliRunner

    from cosim.cli import main

    out = str(tmp_path / "s.h5")
    args = ["run", "configs/moving_load.yaml", "--out", out, *[a for s in SHORT for a in ("--set", s)]]
    cli = CliRunner()
    assert cli.invoke(main, [*args, "--quiet"]).exit_code == 0
    stamp = os.stat(out).st_mtime_ns
    r = cli.invoke(main, [*args, "--skip-complete"])
    assert r.exit_code == 0 and "skipped" in r.output and os.stat(out).st_mtime_ns == stamp
    r = cli.invoke(main, [*args, "--set", "speed_kmh=250", "--skip-complete", "--quiet"])
    assert r.exit_code == 0 and os.stat(out).st_mtime_ns != stamp
    with h5py.File(out, "a") as f:
        f.attrs["status"] = "running"
    r = cli.invoke(main, [*args, "--set", "speed_kmh=250", "--skip-complete"])
    assert r.exit_code == 0 and "skipped" not in r.output
    with h5py.File(out) as f:
        assert f.attrs["status"] == "complete"
