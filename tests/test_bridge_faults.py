"""Faults of the real DEM worker: LIGGGHTS ERROR exit, kill, segfault, hang, missing library."""

from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest

from cosim.errors import DemWorkerError
from cosim.models.dem import DemParticipant, DemProxyParams
from cosim.models.dem.client import DemClient

pytestmark = pytest.mark.liggghts

BOX = ["atom_style granular", "atom_modify map array", "units si", "newton off",
       "communicate single vel yes", "region d block 0 1 0 1 0 1 units box", "create_box 1 d",
       "fix m1 all property/global youngsModulus peratomtype 1e7",
       "fix m2 all property/global poissonsRatio peratomtype 0.3",
       "fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5",
       "fix m4 all property/global coefficientFriction peratomtypepair 1 0.5",
       "pair_style gran model hertz tangential history", "pair_coeff * *", "timestep 1e-6",
       "create_atoms 1 single 0.5 0.5 0.5 units box", "fix integr all nve/sphere"]


@pytest.fixture
def worker(tmp_path):
    c = DemClient(tmp_path, timeout_s=30)
    c.request("hello")
    yield c
    c.close()


def test_liggghts_error_exit_names_the_error_line(worker):
    t0 = time.monotonic()
    with pytest.raises(DemWorkerError) as exc:
        worker.request("commands", {"lines": BOX + ["unfix no_such_fix"]}, step=3, time_s=0.003)
    assert time.monotonic() - t0 < 5.0  # "within seconds" (detection polls every 50 ms)
    assert "died (exit code 1)" in str(exc.value) and "step 3" in str(exc.value)
    assert exc.value.liggghts_error.startswith("ERROR") and "Could not find fix ID" in exc.value.liggghts_error


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGSEGV])
def test_killed_or_crashed_worker_mid_run(worker, sig):
    pid = worker.request("hello")[0]["pid"]
    worker.request("commands", {"lines": BOX})
    threading.Timer(0.5, os.kill, (pid, sig)).start()
    with pytest.raises(DemWorkerError, match=f"killed by {sig.name}"):
        worker.request("commands", {"lines": ["run 100000000"]}, step=7, time_s=0.007)


def test_hang_hits_the_timeout(worker):
    worker.request("commands", {"lines": BOX})
    with pytest.raises(DemWorkerError, match="within 1 s .* alive"):
        worker.request("commands", {"lines": ["run 100000000"]}, timeout_s=1.0)


def test_python_side_error_is_a_remote_error_reply(worker):
    with pytest.raises(DemWorkerError, match="refused 'step'"):
        worker.request("step", {"n_steps": 1})
    assert worker.request("hello")[0]["protocol"] == 2  # the worker survives


def test_missing_library_says_how_to_install(tmp_path, monkeypatch):
    monkeypatch.setenv("COSIM_LIGGGHTS_LIB", str(tmp_path / "libliggghts.so.3"))
    c = DemClient(tmp_path, timeout_s=30)
    with pytest.raises(DemWorkerError) as exc:
        c.request("hello")
    assert "apt-get install -y liggghts libliggghts-dev" in exc.value.liggghts_error
    c.close()


def test_participant_reports_worker_death_with_step_and_time(request, tmp_path):
    from test_dem_sleeper import SMALL_BED

    params = DemProxyParams(bed=SMALL_BED, run_dir=str(tmp_path), n_groups=5, timeout_s=30,
                            cache_dir=str(request.config.cache.mkdir("cosim_dem_beds")))
    p = DemParticipant("dem", params)
    p.initialize()
    for _ in range(3):
        p.advance(1e-3)
    os.kill(p.handshake["pid"], signal.SIGKILL)
    with pytest.raises(DemWorkerError, match=r"at step 3 \(t = 0.003 s\)"):
        p.advance(1e-3)
    assert p.status == "failed"
    p.finalize()
    assert np.isfinite(p.get_outputs()["reaction_force_N"]).all()
