"""Scene validation: every problem reported at once, with key path, value and what is allowed."""

import subprocess
import sys

import pytest
import yaml

from cosim.errors import ConfigError
from cosim.scene.load import load_scene, scene_from_dict
from helpers import scene


def problems_of(raw, overrides=()):
    with pytest.raises(ConfigError) as exc:
        scene_from_dict(raw, list(overrides))
    return {p.key: p for p in exc.value.problems}


BASE = {"track": {"zones": [{"sleepers": 50}, {"sleepers": 20}, {"sleepers": 150}]},
        "loads": {"wheels": [{"vertical_N": 7e4}]}}


def test_defaults_resolve_and_freeze():
    s = scene_from_dict(BASE)
    assert s.n_sleepers == 220
    assert s.cfg.track.fastener.kz_N_m == 6.0e7
    with pytest.raises(AttributeError):  # frozen dataclasses
        s.cfg.track.fastener.kz_N_m = 1.0


def test_all_problems_at_once():
    raw = yaml.safe_load(yaml.safe_dump(BASE))
    raw["speed_kmh"] = -5
    raw["track"]["fastner"] = {}
    raw["track"]["length_m"] = 100.0
    raw["track"]["zones"][0]["sleepers"] = "many"
    raw["integrator"] = {"method": "rk4"}
    raw["outputs"] = {"observe": [{"name": "p", "x_m": 500.0}]}
    p = problems_of(raw)
    assert set(p) >= {"speed_kmh", "track.fastner", "track.zones[0].sleepers", "integrator.method"}
    assert "did you mean 'fastener'" in p["track.fastner"].allowed
    assert "> 0" in p["speed_kmh"].allowed and p["speed_kmh"].value == -5
    assert "wilson" in p["integrator.method"].allowed


def test_observation_point_off_the_rails():
    p = problems_of(dict(BASE, outputs={"observe": [{"name": "p", "x_m": 500.0}, {"name": "q", "x_m": 30.0}]}))
    assert "outputs.observe[0].x_m" in p and "outputs.observe[1].x_m" not in p
    assert "0.3 to 131.7 m" in p["outputs.observe[0].x_m"].allowed


def test_zones_must_add_up_to_length():
    raw = dict(BASE, track=dict(BASE["track"], length_m=130.0))
    p = problems_of(raw)
    assert "132" in p["track.length_m"].allowed


def test_overrides_by_dotted_path():
    s = scene_from_dict(BASE, ["speed_kmh=350", "dt_s=5e-5", "track.zones[1].sleepers=20",
                               "track.fastener.kz_N_m=7e7"])
    assert s.cfg.speed_kmh == 350 and s.cfg.dt_s == 5e-5 and s.cfg.track.fastener.kz_N_m == 7e7
    p = problems_of(BASE, ["track.zones[7].sleepers=3", "speed_kmh"])
    assert "track.zones[7].sleepers" in p and "--set" in p


def test_run_off_the_rails_and_wheels_behind_start():
    p = problems_of(dict(BASE, run_length_m=500.0))
    assert "run_length_m" in p
    raw = dict(BASE, loads={"start_x_m": 5.0, "wheels": [{"offset_m": 0.0, "vertical_N": 1e4},
                                                         {"offset_m": 19.9, "vertical_N": 1e4}]})
    assert "loads.wheels" in problems_of(raw)


def test_explicit_step_above_limit_refused_with_limit():
    from cosim.scene.simulation import Simulation

    s = scene(integrator={"method": "zhai"})
    with pytest.raises(ConfigError) as exc:
        Simulation(s)
    msg = str(exc.value)
    assert "dt_s" in msg and "stability limit" in msg


def test_cli_bad_config_exit_2_no_output(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump(dict(BASE, speed_kmh=0, seeed=3)))
    out = tmp_path / "out.h5"
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "run", str(cfg), "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert "speed_kmh" in r.stderr and "seeed" in r.stderr
    assert not out.exists()


def test_cli_schema_lists_units_and_defaults():
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "schema"], capture_output=True, text=True, check=True)
    assert "track.fastener.kz_N_m" in r.stdout and "[N/m]" in r.stdout and "60000000.0" in r.stdout


def test_shipped_configs_validate():
    from pathlib import Path

    for path in sorted(Path(__file__).parent.parent.glob("configs/*.yaml")):
        load_scene(path)
