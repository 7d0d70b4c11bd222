"""Contact-geometry table from wheel and rail profiles."""

from pathlib import Path

import numpy as np
import pytest

from cosim.vehicle import VehicleParticipant, load_vehicle_file
from cosim.vehicle.profiles import chn60_rail_mm, contact_table, read_profile
from cosim.vehicle.schema import build_vehicle

REF = Path("/work/shared/reference/profiles")
needs_ref = pytest.mark.skipif(not (REF / "lma_wheel_mm.txt").is_file(), reason="reference profiles absent")


def _cone_wheel(tmp_path):
    y = np.linspace(-30.0, 60.0, 901)
    path = tmp_path / "cone.txt"
    np.savetxt(path, np.column_stack([y, y / 40.0]), header="1:40 cone, y z in mm")
    return path


def test_pure_cone_on_canted_rail(tmp_path):
    # a 1:40 cone on a 1:40 canted rail: the contact point on the rail does not move, so
    # dr = y / 40 exactly on each wheel and the equivalent conicity is 1/40 (grid error < 1e-4)
    table = contact_table(read_profile(_cone_wheel(tmp_path)), chn60_rail_mm(), 0.43, shift_max_mm=5.0)
    g = table.geometry
    assert g.equivalent_conicity(3e-3) == pytest.approx(0.025, abs=1e-4)
    np.testing.assert_allclose(g.delta_rad, np.arctan(1 / 40), atol=1e-6)
    # radius at the contact point: r0 - (contact y - taping-line y) / 40, taping line at 676.5 + 70 mm
    offset_m = table.half_contact_distance_m - 0.7465
    assert table.rolling_radius_centred_m == pytest.approx(0.43 - offset_m / 40, abs=1e-7)


def test_builtin_chn60_head_width_and_arcs():
    y, z = chn60_rail_mm()
    assert z.max() == 0.0 and y[np.argmax(z)] == pytest.approx(0.0, abs=1e-9)
    # R300 crown: z = -y^2 / 600 near the centre (closed form, small-angle error < 1e-4 mm)
    assert np.interp(5.0, y, z) == pytest.approx(-25 / 600, abs=1e-4)


@needs_ref
def test_builtin_chn60_matches_reference_points():
    # cross-check only: the arc-built head follows the reference point list within 0.05 mm
    # over the running surface and gauge corner (|y| <= 34 mm)
    ry, rz = read_profile(REF / "chn60_rail_mm.txt")
    y, z = chn60_rail_mm()
    s = np.linspace(-34, 34, 137)
    assert np.max(np.abs(np.interp(s, y, z) - np.interp(s, ry, rz))) < 0.05


@needs_ref
def test_lma_chn60_table_matches_reference_readme():
    # reference README (computed by others from the same profile pair, with wheelset roll):
    # contact distance 1505.2 mm, rolling radius 429.83 mm, contact angle 0.0249 rad,
    # equivalent conicity ~0.033 at 3 mm. Tolerances: 0.2 mm, 0.01 mm, 1 %, 0.003 (we neglect
    # the wheelset roll in the table and use a 0.05 mm shift grid)
    wheel = read_profile(REF / "lma_wheel_mm.txt")
    for rail in (chn60_rail_mm(), read_profile(REF / "chn60_rail_mm.txt")):
        t = contact_table(wheel, rail, 0.43)
        assert 2e3 * t.half_contact_distance_m == pytest.approx(1505.2, abs=0.2)
        assert 1e3 * t.rolling_radius_centred_m == pytest.approx(429.83, abs=0.01)
        assert t.contact_angle_centred_rad == pytest.approx(0.0249, rel=0.01)
        assert t.geometry.equivalent_conicity(3e-3) == pytest.approx(0.033, abs=0.003)


@needs_ref
def test_vehicle_runs_on_table_geometry():
    veh = build_vehicle({"contact_geometry": "table", "irregularity": {"source": "none"},
                         "wheel_profile_file": str(REF / "lma_wheel_mm.txt")}, 300.0)
    assert isinstance(veh, VehicleParticipant)
    veh.initialize()
    w = load_vehicle_file("crh380a").static_wheel_load_N
    # symmetric equilibrium on the table geometry: every wheel carries weight / 8 (to 1e-8)
    np.testing.assert_allclose(veh.get_outputs()["wheel_load_N"], w, rtol=1e-8)
    veh.q[18] += 2e-3
    veh._cache = None
    for _ in range(200):
        veh.advance(1e-3)
    # well below the critical speed of the new-profile table (conicity ~0.03): the kick decays
    assert abs(veh.q[18]) < 2e-3
