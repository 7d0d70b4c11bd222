"""The vehicle against a simple elastic track that feeds the rail inputs (staggered coupling)."""

import numpy as np

from cosim.models.irregularity import Irregularity
from cosim.models.vehicle import VehicleParticipant, load_vehicle_file

P = load_vehicle_file("crh380a")
K_N_M, C_N_S_M, M_KG = 5e7, 5e4, 300.0  # one rail mass on a spring/damper under each wheel


def _run(veh, t_end_s, dt=1e-4, elastic=True):
    z = np.full(8, -P.static_wheel_load_N / K_N_M) if elastic else np.zeros(8)
    vz = np.zeros(8)
    veh.set_inputs({"rail_z_m": z})
    veh.initialize()
    loads = []
    for _ in range(int(round(t_end_s / dt))):
        # both sides advance from the same time level (forces of the current vehicle and rail states)
        out = veh.get_outputs()
        loads.append(out["wheel_load_N"])
        veh.advance(dt)
        if elastic:  # semi-implicit Euler of the rail masses, then feed the vehicle
            vz += dt * (out["contact_force_N"][:, 2] - K_N_M * z - C_N_S_M * vz) / M_KG
            z = z + dt * vz
            veh.set_inputs({"rail_z_m": z, "rail_vz_m_s": vz})
    return np.array(loads)


def test_static_start_on_elastic_track_has_no_transient():
    loads = _run(VehicleParticipant(P, 300.0), 0.05)
    # the rail masses start in equilibrium under P0 = weight / 8 and the vehicle on the deflected
    # rails: nothing moves, so loads stay at P0 to 1e-6 relative
    np.testing.assert_allclose(loads, P.static_wheel_load_N, rtol=1e-6)


def test_elastic_track_softens_dynamic_loads():
    irr = Irregularity.from_spectrum("german_low", 600.0, 1.0, 80.0, seed=5)
    rigid = _run(VehicleParticipant(P, 300.0, irr, x_lead0_m=30.0), 0.3, elastic=False)
    elastic = _run(VehicleParticipant(P, 300.0, irr, x_lead0_m=30.0), 0.3)
    # the 50 MN/m support in series with the Hertz spring (1.4 GN/m) puts the wheel-on-track
    # resonance at ~32 Hz, below the 1-3 m wavelengths' 28-83 Hz excitation, instead of the rigid
    # track's ~194 Hz wheelset-on-Hertz mode; the dynamic load scatter drops (measured ratio ~0.7,
    # bound 0.85)
    assert np.std(elastic - P.static_wheel_load_N) < 0.85 * np.std(rigid - P.static_wheel_load_N)
    assert np.all(np.isfinite(elastic)) and elastic.min() > 0.0


def test_lateral_tangent_predicts_the_lateral_force():
    # The lateral interface Jacobian (contact_lateral_stiffness / damping, central differences of the contact
    # model) predicts the change of the lateral force on the rail for a finite rail shift (2 um) and rail
    # velocity (2 mm/s) to 1 % (the remainder is the second-order term; the loads change by ~1 % only). Without
    # saturation the creep term is linear in the rail velocity: the damping is f22 (N/N0)^(2/3) cos^2(delta)/V
    # exactly (1e-6 relative: rounding of the differences).
    irr = Irregularity.from_spectrum("german_low", 600.0, 1.0, 80.0, seed=5)
    for saturation in (True, False):
        veh = VehicleParticipant(P, 300.0, irr, x_lead0_m=30.0, saturation=saturation)
        veh.initialize()
        for _ in range(200):
            veh.advance(1e-4)
        out = veh.get_outputs()
        k, c = out["contact_lateral_stiffness_N_m"], out["contact_lateral_damping_Ns_m"]
        for name, step, tangent in (("rail_y_m", 2e-6, k), ("rail_vy_m_s", 2e-3, c)):
            veh.set_inputs({name: np.full(8, step)})
            change = veh.get_outputs()["lateral_force_N"] - out["lateral_force_N"]
            veh.set_inputs({name: np.zeros(8)})
            np.testing.assert_allclose(change, -tangent * step, rtol=0.01, atol=0.01 * np.abs(tangent * step).max())
        if not saturation:
            m = veh.model
            cont = m.forces(veh.q, veh.v, veh.t_s, veh._rail)[1]
            f22 = m.kalker0[1] * np.cbrt(cont["normal"] / m.n0) ** 2
            np.testing.assert_allclose(c, f22 * np.cos(cont["delta"]) ** 2 / m.speed_m_s, rtol=1e-6)
