"""The coach coupled to the track through the runner (staggered explicit coupling)."""

import h5py
import numpy as np
import pytest

from cosim.config.scene import load_scene
from cosim.errors import ConfigError
from cosim.runner import Simulation, run

SHORT = ["vehicle.irregularity.source=none", "duration_s=0.06"]


def test_static_start_and_symmetric_straight_track(tmp_path):
    # Perfect straight track: the coupled start is static equilibrium (loads = weight/8 to 0.1 %); the loads
    # then vary only through the discrete support (sleeper passing at 139 Hz: the rail's static deflection
    # differs by ~7 % between seat and mid-bay; measured +-3.9 %), bound 6 %; a symmetric coach has no lateral
    # response (1e-9 m).
    scene = load_scene("configs/vehicle_track.yaml", SHORT)
    out = tmp_path / "v.h5"
    summary = run(scene, out, progress=False)
    with h5py.File(out) as f:
        P = f["load/wheel_load_N"][:]
        y = f["vehicle/wheelset_y_m"][:]
        assert "measures/wheel_load_reduction_max" in f and f["measures"].attrs["summary_table"]
    P0 = Simulation(scene).source.static_wheel_loads_N()
    assert np.abs(P[0] / P0 - 1).max() < 1e-3
    assert np.abs(P / P0 - 1).max() < 0.06
    assert np.abs(y).max() < 1e-9
    assert "Sperling" in summary.measures["table"]


def test_step_above_coupling_limit_refused():
    with pytest.raises(ConfigError, match="dt_s"):
        Simulation(load_scene("configs/vehicle_track.yaml", ["dt_s=1e-4", *SHORT]))


def test_vehicle_and_loads_exclusive():
    with pytest.raises(ConfigError, match="either moving loads or a vehicle"):
        load_scene("configs/vehicle_track.yaml", ["loads.wheels=[{vertical_N: 1000}]"])
