"""Vehicle dynamics on a rigid track: hunting stability, quasi-static response, wheel lift-off."""

import numpy as np
import pytest

from cosim.models.irregularity import Irregularity
from cosim.models.vehicle import VehicleParticipant, load_vehicle_file
from cosim.models.vehicle import dynamics as dyn
from cosim.models.vehicle.model import VehicleModel

# a worn-wheel conicity brings the linear critical speed into a range that is quick to simulate
P = load_vehicle_file("crh380a").replace(conicity=0.2)


@pytest.fixture(scope="module")
def v_crit():
    return dyn.hunting_critical_speed(lambda v: VehicleModel(P, v), 20.0, 200.0, tol_m_s=1.0)


def _lateral_history(speed_m_s, t_end_s=3.0):
    veh = VehicleParticipant(P, speed_m_s * 3.6, saturation=True)
    veh.initialize()
    veh.q[18] += 1e-3  # leading wheelset pushed 1 mm to the left
    veh._cache = None
    ys = []
    for _ in range(int(t_end_s / 1e-3)):
        veh.advance(1e-3)
        ys.append(veh.q[[18, 23, 28, 33]].copy())
    return np.abs(np.array(ys)).max(axis=1)


def test_hunting_decays_below_and_grows_above_critical_speed(v_crit):
    assert 40.0 < v_crit < 150.0
    below = _lateral_history(0.8 * v_crit)
    above = _lateral_history(1.2 * v_crit)
    # linear analysis: below, every mode is damped -> the envelope of the last second is well
    # below the 1 mm kick; above, an unstable mode grows (rate ~ several 1/s) past the kick
    assert below[-1000:].max() < 0.5e-3
    assert above[-1000:].max() > 2e-3


def test_quasi_static_response_to_long_harmonic():
    # a 1 mm, 60 m cosine bump at 10 m/s (0.17 Hz, far below the 0.8 Hz car-body bounce)
    amp, lam, speed = 1e-3, 60.0, 10.0
    irr = Irregularity.harmonic("vertical", amp, lam, x_start_m=25.0, n_waves=1)
    veh = VehicleParticipant(P, speed * 3.6, irr, x_lead0_m=24.0)
    veh.initialize()
    z0 = veh.q[2]
    loads, zc, zref = [], [], []
    dt = 2e-3
    for _ in range(int(6.0 / dt)):
        veh.advance(dt)
        out = veh.get_outputs()
        loads.append(out["wheel_load_N"])
        zc.append(veh.q[2] - z0)
        zref.append(irr.components_at(out["contact_x_m"][::2])[:, 0].mean())
    loads = np.array(loads)
    p0 = P.static_wheel_load_N
    # quasi-static: the vehicle's inertia forces are M V^2 z'' ~ 53 t x 100 x 1.1e-5 / 8 = 7 N per
    # wheel plus small suspension dynamics; 0.5 % of the static load bounds them
    assert np.max(np.abs(loads - p0)) < 5e-3 * p0
    # the car body follows the mean rail height under its wheelsets within 5 % of the amplitude
    assert np.max(np.abs(np.array(zc) - np.array(zref))) < 0.05 * amp


@pytest.mark.parametrize("speed_m_s,lifts", [(20.0, False), (90.0, True)])
def test_wheel_lift_off_when_dip_demands_it(speed_m_s, lifts):
    # a 2 mm deep, 1 m long cosine dip: the rail falls away with peak acceleration
    # a (2 pi V / L)^2 / 2 = 32 m/s^2 at 20 m/s (the wheel can follow: its load pushes it down
    # at ~ P0 / (Mw / 2) = 68 m/s^2) and 640 m/s^2 at 90 m/s (it cannot: the wheel must lift off)
    irr = Irregularity.harmonic("vertical", -2e-3, 1.0, x_start_m=2.0, n_waves=1, dx_m=0.01)
    veh = VehicleParticipant(P, speed_m_s * 3.6, irr, x_lead0_m=0.5)
    veh.initialize()
    dt = 5e-5
    loads = []
    for _ in range(int(3.0 / speed_m_s / dt)):
        veh.advance(dt)
        loads.append(veh.get_outputs()["wheel_load_N"][:2])
    pmin = np.min(loads)
    if lifts:
        assert pmin == 0.0
        # ... and lands again (P > 0 after the first lift-off), with an impact above the static load
        first = int(np.nonzero(np.asarray(loads)[:, 0] == 0.0)[0][0])
        assert np.max(np.asarray(loads)[first:, 0]) > P.static_wheel_load_N
    else:
        assert pmin > 0.2 * P.static_wheel_load_N
