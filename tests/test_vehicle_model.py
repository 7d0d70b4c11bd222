"""38-DOF coach: matrices, static equilibrium, natural frequencies, symmetry, participant API."""

import numpy as np
import pytest

from cosim.errors import ConfigError
from cosim.models.irregularity import Irregularity
from cosim.models.vehicle import VehicleParticipant, dof_labels, load_vehicle_file
from cosim.models.vehicle import dynamics as dyn
from cosim.models.vehicle.assembly import assemble
from cosim.models.vehicle.builder import build_vehicle
from cosim.models.vehicle.contact import hertz_compression
from cosim.models.vehicle.model import VehicleModel
from cosim.models.vehicle.schema import validate_vehicle_section

P = load_vehicle_file("crh380a")
G = 9.81


def test_matrices_symmetric_and_dof_table():
    m, k, c = assemble(P)
    assert len(dof_labels()) == 38 and m.shape == k.shape == c.shape == (38, 38)
    np.testing.assert_allclose(k, k.T, atol=1e-6)
    # suspension alone: positive semi-definite; the rigid-body modes of the free vehicle
    # (translations y, z, rotations roll, pitch, yaw, plus 4 spin angles) have zero stiffness
    w = np.linalg.eigvalsh(k)
    assert w.min() > -1e-6 * w.max()
    freqs, _ = dyn.natural_modes(np.diag(m), k)
    assert np.sum(freqs < 1e-3) == 9


def test_static_wheel_load_and_compression():
    veh = VehicleParticipant(P, 300.0)
    veh.initialize()
    out = veh.get_outputs()
    weight = P.total_mass_kg * G
    # equilibrium solved to 1e-6 N: every wheel carries weight / 8 to 1e-8 relative
    np.testing.assert_allclose(out["wheel_load_N"], weight / 8, rtol=1e-8)
    np.testing.assert_allclose(veh.static_wheel_loads_N(), weight / 8, rtol=1e-12)
    assert out["contact_force_N"][:, 2].sum() == pytest.approx(-weight, rel=1e-8)
    # Hertz compression along the normal equals G N^(2/3) (N = normal force), to round-off
    model, q = veh.model, veh.q
    _, c = model.forces(q, veh.v, 0.0, dyn.ZERO_RAIL)
    w = q[18:].reshape(4, 5)
    z_wheel = (w[:, 1:2] + np.array([1.0, -1.0]) * P.half_contact_distance_m * w[:, 2:3]).ravel()
    dz = -(z_wheel - c["dr"])
    np.testing.assert_allclose(dz * np.cos(c["delta"]), hertz_compression(c["normal"], P.hertz_G_m_N23),
                               rtol=1e-12)


def test_no_transient_from_static_start_on_deflected_rail():
    veh = VehicleParticipant(P, 300.0)
    sag = -1e-3 - 2e-4 * (np.arange(8) % 3)  # a non-uniform static rail deflection, m
    veh.set_inputs({"rail_z_m": sag})
    veh.initialize()
    p0 = veh.get_outputs()["wheel_load_N"]
    for _ in range(500):
        veh.advance(1e-4)
    p1 = veh.get_outputs()["wheel_load_N"]
    # equilibrium start: after 0.05 s the loads have moved by < 1 N out of 65 kN (no drop-on transient)
    assert np.max(np.abs(p1 - p0)) < 1.0
    # the static loads still sum to the weight
    assert p0.sum() == pytest.approx(P.total_mass_kg * G, rel=1e-8)


def _vertical_model(speed_m_s=80.0, **changes):
    return VehicleModel(P.replace(**changes), speed_m_s)


def test_natural_frequencies_eigen_vs_time_response():
    model = _vertical_model(cpz_N_s_m=0.0, csz_N_s_m=0.0)
    q = dyn.static_equilibrium(model)
    kt, _ = dyn.linearise(model, q)
    freqs, modes = dyn.natural_modes(model.mass, 0.5 * (kt + kt.T))
    lab = dof_labels()

    def mode_freq(label):
        i = lab.index(label)
        share = np.abs(modes[i]) * np.sqrt(model.mass[i]) / np.linalg.norm(modes * np.sqrt(model.mass)[:, None],
                                                                           axis=0)
        return freqs[np.argmax(share)]

    f_bounce, f_pitch = mode_freq("carbody.z"), mode_freq("carbody.pitch")
    f_bogie = [mode_freq("bogie0.z"), mode_freq("bogie0.roll")]
    # published order of magnitude: car-body bounce and pitch near 1 Hz, bogie modes 6-10 Hz
    # (bogie pitch is ~12 Hz with this set's small pitch inertia 1249 kg m^2; not asserted)
    assert 0.6 < f_bounce < 1.5 and 0.6 < f_pitch < 1.5
    assert all(6.0 < f < 10.0 for f in f_bogie)
    # time response of the undamped coach after a car-body drop of 5 mm: the zero crossings
    # give the bounce frequency; 1 % covers the 0.1 ms sampling and the Zhai-method period error
    veh = VehicleParticipant(P.replace(cpz_N_s_m=0.0, csz_N_s_m=0.0), 80 * 3.6)
    veh.initialize()
    z0 = veh.q[2]
    veh.q[2] += 5e-3
    veh._cache = None
    zs = []
    for _ in range(4000):
        veh.advance(1e-3)
        zs.append(veh.q[2] - z0)
    zs = np.array(zs)
    cross = np.nonzero(np.diff(np.sign(zs)) > 0)[0]
    f_sim = (cross.size - 1) / ((cross[-1] - cross[0]) * 1e-3)
    assert f_sim == pytest.approx(f_bounce, rel=0.01)


def test_symmetric_vehicle_straight_track_zero_lateral():
    irr = Irregularity.harmonic("vertical", 3e-3, 10.0, x_start_m=5.0, n_waves=2)
    veh = VehicleParticipant(P, 300.0, irr, x_lead0_m=0.0)
    veh.initialize()
    lat = [1, 3, 5] + [i + d for i in (6, 12) for d in (1, 3, 5)] + [i + d for i in (18, 23, 28, 33)
                                                                         for d in (0, 2, 4)]
    fz = []
    for _ in range(3000):
        veh.advance(1e-4)
        out = veh.get_outputs()
        fz.append(out["wheel_load_N"][0])
    # the vertical excitation is real (loads change by kN) ...
    assert np.ptp(fz) > 1e3
    # ... but nothing lateral happens: exact symmetry, round-off level only
    assert np.max(np.abs(veh.q[lat])) < 1e-12
    assert np.max(np.abs(out["wheelset_y_m"])) < 1e-12
    assert np.max(np.abs(out["lateral_force_N"][0::2] + out["lateral_force_N"][1::2])) < 1e-6


def test_outputs_shapes_and_save_restore():
    veh = VehicleParticipant(P, 350.0, Irregularity.from_spectrum("german_low", 500, 2, 80, seed=2), 40.0)
    veh.initialize()
    out = veh.get_outputs()
    shapes = {"contact_x_m": (8,), "contact_force_N": (8, 3), "wheel_load_N": (8,), "lateral_force_N": (8,),
              "creep_force_N": (8, 2), "carbody_acc_m_s2": (3, 2), "wheelset_y_m": (4,),
              "contact_stiffness_N_m": (8,), "contact_reference_z_m": (8,), "contact_lateral_stiffness_N_m": (8,),
              "contact_lateral_damping_Ns_m": (8,), "contact_reference_y_m": (8,), "contact_reference_vy_m_s": (8,),
              "contact_interpenetration_m": (8,), "contact_hertz_N_m1_5": (8,)}
    # the lateral tangent is computed on first access (not among the items before)
    assert {k: np.shape(out[k]) for k in veh.output_names} == shapes
    assert set(out) | {"contact_lateral_stiffness_N_m", "contact_lateral_damping_Ns_m"} == set(shapes)
    assert out["contact_x_m"][0] == 40.0 and out["contact_x_m"][-1] == pytest.approx(40.0 - 20.0)
    s = veh.save_state()
    for _ in range(20):
        veh.advance(1e-4)
    a = veh.get_outputs()["contact_force_N"]
    veh.restore_state(s)
    for _ in range(20):
        veh.advance(1e-4)
    np.testing.assert_array_equal(veh.get_outputs()["contact_force_N"], a)
    assert veh.get_outputs()["contact_x_m"][0] == pytest.approx(40.0 + 350 / 3.6 * 20e-4)


def test_contact_stiffness_is_the_tangent_of_the_wheel_load():
    # The interface Jacobian handed to the track: d wheel_load / d rail_z by central differences (0.1 um, where
    # the Hertz curve's relative curvature error is ~1e-6; the creep forces' share of fz, neglected in the
    # tangent, is ~ sin(delta) f2 / N ~ 1e-3 of it), bound 1 %; the reference is the rail deflection used.
    veh = VehicleParticipant(P, 350.0, Irregularity.from_spectrum("german_low", 500, 2, 80, seed=2), 40.0)
    z0 = np.full(8, -1e-3)
    veh.set_inputs({"rail_z_m": z0})
    veh.initialize()
    for _ in range(30):
        veh.advance(1e-4)
    out = veh.get_outputs()
    np.testing.assert_array_equal(out["contact_reference_z_m"], z0)
    dz = 1e-7
    veh.set_inputs({"rail_z_m": z0 + dz})
    up = veh.get_outputs()["wheel_load_N"]
    veh.set_inputs({"rail_z_m": z0 - dz})
    down = veh.get_outputs()["wheel_load_N"]
    np.testing.assert_allclose(out["contact_stiffness_N_m"], (up - down) / (2 * dz), rtol=1e-2)
    # the rigid irregular rail lifts some wheels off: no load, no stiffness; the others ~1e9 N/m (Hertz)
    k = out["contact_stiffness_N_m"]
    np.testing.assert_array_equal(k == 0, out["wheel_load_N"] == 0)
    assert k.max() > 1e9


def test_critical_dt_without_subcycling():
    from cosim.errors import StabilityError

    veh = VehicleParticipant(P, 350.0, subcycle=False)
    veh.initialize()
    h = veh.critical_dt
    # Hertz wheelset modes near 200-250 Hz and creep damping set the limit: 1e-4 .. 1e-2 s
    assert 1e-4 < h < 1e-2
    veh.advance(0.9 * h)
    with pytest.raises(StabilityError):
        veh.advance(1.5 * h)
    assert VehicleParticipant(P, 350.0).critical_dt == float("inf")


def test_bad_input_collects_all_problems(tmp_path):
    bad = {"x_lead0_m": "front", "parameters": {"carbody_mass_kg": -1.0, "kpz_N_m": 0.0},
           "irregularity": {"spectrum": "china", "wavelength_min_m": 1.0, "wavelength_max_m": 120.0}}
    problems = validate_vehicle_section(bad, track_length_m=20.0)
    keys = {p.key for p in problems}
    assert {"vehicle.x_lead0_m", "vehicle.parameters.carbody_mass_kg", "vehicle.parameters.kpz_N_m",
            "vehicle.irregularity.wavelength_min_m/max_m", "vehicle.parameters.vehicle_length_m"} <= keys
    with pytest.raises(ConfigError) as exc:
        build_vehicle({"parameters_file": str(tmp_path / "none.yaml"),
                       "irregularity": {"spectrum": "martian"}}, 300.0)
    keys = {p.key for p in exc.value.problems}
    assert keys == {"vehicle.parameters_file", "vehicle.irregularity.spectrum"}
    veh = build_vehicle({"irregularity": {"source": "none"}}, 250.0)
    assert veh.model.speed_m_s == pytest.approx(250 / 3.6) and veh.vehicle_length_m == 25.0


@pytest.mark.parametrize("name", ["crh380a", "crh3_ice3"])
def test_shipped_vehicle_files(name):
    p = load_vehicle_file(name)
    veh = VehicleParticipant(p, 350.0)
    veh.initialize()
    # every shipped set starts in equilibrium with weight / 8 per wheel (1e-8 relative) ...
    np.testing.assert_allclose(veh.get_outputs()["wheel_load_N"], p.total_mass_kg * G / 8, rtol=1e-8)
    # ... and is linearly stable at the paper's top speed of 350 km/h (no hunting in the default scenes)
    assert dyn.max_growth_rate(lambda v: VehicleModel(p, v), 350 / 3.6) < 0.0


def test_contact_law_outputs_reproduce_the_hertz_force_and_its_tangent():
    # The contact law handed to the track (issue 14): N_z = A e^1.5 with e the signed vertical interpenetration is
    # the Hertz share of the wheel load (wheel load - s f2 sin(delta), the creep share; exact, round-off bound
    # 1e-9 relative), and the Jacobian already handed over is its derivative, k = 1.5 A sqrt(e) (same formula).
    veh = VehicleParticipant(P, 350.0, Irregularity.from_spectrum("german_low", 500, 2, 80, seed=2), 40.0)
    veh.initialize()
    out = veh.get_outputs()
    e, area = out["contact_interpenetration_m"], out["contact_hertz_N_m1_5"]
    assert (e > 0).all()
    _, c = veh.model.forces(veh.q, veh.v, veh.t_s, veh._rail)
    creep_z = np.tile([1.0, -1.0], 4) * c["f_lat"] * np.sin(c["delta"])
    np.testing.assert_allclose(area * e**1.5, out["wheel_load_N"] - creep_z, rtol=1e-9)
    np.testing.assert_allclose(1.5 * area * np.sqrt(e), out["contact_stiffness_N_m"], rtol=1e-9)
