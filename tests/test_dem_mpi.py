"""``dem.ranks``: the DEM worker under mpirun with LIGGGHTS' own domain decomposition.

The LIGGGHTS tests need the Debian LIGGGHTS library and OpenMPI's mpirun; the smoke bed is the cached one
of ``configs/smoke.yaml`` (a restart written by one rank is read by two).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from cosim.errors import ConfigError, DemWorkerError
from cosim.models.dem.client import DemClient
from cosim.run import run
from cosim.scene.load import load_scene
from helpers import SOFT_SMOKE, liggghts_available

SMOKE = "configs/smoke.yaml"
NEEDS_LIGGGHTS = pytest.mark.skipif(not liggghts_available(), reason="LIGGGHTS missing: apt-get install -y liggghts")
NEEDS_MPIRUN = pytest.mark.skipif(shutil.which("mpirun") is None, reason="mpirun missing: apt-get install openmpi-bin")
#: Measured 1- vs 2-rank difference over this run: 4e-12 of the peak reaction, 1e-16 m of displacement.
#: Decomposition changes the order in which contact forces are summed (owned vs ghost particles, the
#: mesh force reduced over ranks), so results agree to round-off, not bit for bit; a granular bed
#: amplifies round-off with time, so the tolerance keeps a wide margin (1e-6 of the peak) while staying
#: far below anything physical (mN on kN, nm on mm).
RTOL_OF_PEAK = 1e-6


@pytest.fixture(scope="module")
def one_and_two_ranks(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ranks")
    out = {}
    for ranks in (1, 2):
        path = tmp / f"r{ranks}.h5"
        run(load_scene(SMOKE, [f"dem.ranks={ranks}", "duration_s=0.03", *SOFT_SMOKE]), path, progress=False)
        with h5py.File(path) as f:
            assert f.attrs["status"] == "complete"
            out[ranks] = {k: f[k][:] for k in ("dem/reaction_change_N", "dem/sleeper_displacement_m",
                                               "observe/rail_z_m", "micro/n_contacts", "micro/sliding_fraction",
                                               "micro/coordination_number")}
    return out


@pytest.mark.liggghts
@NEEDS_LIGGGHTS
@NEEDS_MPIRUN
@pytest.mark.parametrize("key", ["dem/reaction_change_N", "dem/sleeper_displacement_m", "observe/rail_z_m"])
def test_two_ranks_agree_with_one_rank(one_and_two_ranks, key):
    a, b = one_and_two_ranks[1][key], one_and_two_ranks[2][key]
    assert np.abs(a).max() > 0
    np.testing.assert_allclose(b, a, rtol=0, atol=RTOL_OF_PEAK * np.abs(a).max())


@pytest.mark.liggghts
@NEEDS_LIGGGHTS
@NEEDS_MPIRUN
def test_micro_measures_gathered_over_ranks(one_and_two_ranks):
    # Contact rows live on the rank that owns them; under ranks > 1 LIGGGHTS writes them (write_dump local,
    # gathered by rank 0). Same contacts as with one rank (measured: identical counts and fractions); the
    # sliding fraction may move by a few contacts sitting at the 0.9999 threshold (1e-3 = ~9 of ~8.9k).
    a, b = one_and_two_ranks[1], one_and_two_ranks[2]
    assert len(a["micro/n_contacts"]) == 3
    np.testing.assert_allclose(b["micro/n_contacts"], a["micro/n_contacts"], atol=2)
    np.testing.assert_allclose(b["micro/coordination_number"], a["micro/coordination_number"], atol=1e-3)
    np.testing.assert_allclose(b["micro/sliding_fraction"], a["micro/sliding_fraction"], atol=1e-3)


@pytest.mark.liggghts
@NEEDS_LIGGGHTS
@NEEDS_MPIRUN
def test_two_rank_worker_death_reports_liggghts_error_and_leaves_no_process(tmp_path):
    c = DemClient(tmp_path, timeout_s=60, ranks=2)
    assert c.request("hello")[0]["ranks"] == 2
    with pytest.raises(DemWorkerError) as exc:
        c.request("commands", {"lines": ["unfix no_such_fix"]})  # allowed, but a LIGGGHTS error on every rank
    assert "died" in str(exc.value) and "Could not find fix ID" in (exc.value.liggghts_error or "")
    c.close()
    assert c.proc.poll() is not None
    assert _worker_pids(tmp_path) == []


@pytest.mark.liggghts
@NEEDS_LIGGGHTS
@NEEDS_MPIRUN
def test_killed_rank_reported_with_mpirun_note(tmp_path):
    # SIGKILL of rank 1: mpirun ends the job; the next request reports the death with mpirun's own note
    # (no LIGGGHTS ERROR line exists), never a hang.
    c = DemClient(tmp_path, timeout_s=30, ranks=2)
    c.request("hello")
    os.kill(int(_worker_pids(tmp_path)[-1]), signal.SIGKILL)  # mpirun, rank 0, rank 1 (pids in start order)
    c.proc.wait(10)
    with pytest.raises(DemWorkerError, match="died") as exc:
        c.request("hello")
    assert "signal 9" in (exc.value.liggghts_error or "")
    c.close()


@pytest.mark.liggghts
@NEEDS_LIGGGHTS
@NEEDS_MPIRUN
def test_two_rank_worker_exits_when_its_master_dies(tmp_path):
    code = ("import time; from cosim.models.dem.client import DemClient; "
            f"c = DemClient({str(tmp_path)!r}, ranks=2); c.request('hello'); print('up', flush=True); time.sleep(60)")
    master = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert master.stdout.readline().strip() == "up"
    master.kill()
    master.wait()
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and _worker_pids(tmp_path):
        time.sleep(0.2)
    assert _worker_pids(tmp_path) == []


def _worker_pids(tmp_path) -> list[str]:
    return subprocess.run(["pgrep", "-f", f"cosim.models.dem.cli.*{tmp_path.name}"], capture_output=True,
                          text=True).stdout.split()


def test_missing_mpirun_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv("COSIM_MPIRUN", "no-such-mpirun")
    with pytest.raises(DemWorkerError, match="needs mpirun.*dem.ranks: 1"):
        DemClient(tmp_path, ranks=2)


@pytest.mark.parametrize("bad", [0, 65])
def test_bad_ranks_rejected_naming_the_key(bad):
    with pytest.raises(ConfigError) as exc:
        load_scene(SMOKE, [f"dem.ranks={bad}"])
    assert "dem.ranks" in str(exc.value)


@pytest.mark.liggghts
@NEEDS_LIGGGHTS
def test_worker_ranks_without_mpirun_refused(tmp_path):
    # --ranks 2 started without mpirun: MPI starts as a singleton of size 1; the worker says how to start it.
    r = subprocess.run([sys.executable, "-m", "cosim.models.dem.cli", "--bind", f"ipc://{tmp_path}/w.sock",
                        "--log", str(tmp_path / "w.log"), "--ranks", "2"], capture_output=True, text=True,
                       timeout=60, env={**os.environ, "COSIM_DEM_TOKEN": "x" * 64})
    assert r.returncode == 2 and "mpirun -np 2" in r.stderr
