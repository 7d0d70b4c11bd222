"""Contact-geometry table from wheel and rail profiles."""

from pathlib import Path

import numpy as np
import pytest

from cosim.models.vehicle import VehicleParticipant, load_vehicle_file
from cosim.models.vehicle.builder import build_vehicle
from cosim.models.vehicle.profiles import chn60_rail_mm, contact_table, read_profile, s1002_depth_mm, s1002_wheel_mm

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
                         "wheel_profile": str(REF / "lma_wheel_mm.txt")}, 300.0)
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


def test_s1002_nominal_dimensions():
    # EN 13715 S1002: flange height 28 mm (F at the flange tip), flange thickness 32.5 mm (measured 10 mm below
    # the taping line from the back face at s = -70 mm), F(0) = 0 at the taping line; the eight sections join
    # continuously (the standard's coefficients are given to ~1e-9: joints agree to 1e-3 mm)
    from scipy.optimize import brentq

    assert s1002_depth_mm(0.0) == pytest.approx(0.0, abs=1e-12)
    y, z = s1002_wheel_mm()
    assert -z.min() == pytest.approx(28.0, abs=1e-3) and y[np.argmin(z)] == pytest.approx(-55.0, abs=0.1)
    s10 = brentq(lambda s: s1002_depth_mm(s) - 10.0, -40.0, -26.0)
    assert s10 + 70.0 == pytest.approx(32.5, abs=0.01)
    joints = np.array([32.15796, -26.0, -35.0, -38.426669071, -39.764473993, -49.662510381, -62.764705882])
    np.testing.assert_allclose(s1002_depth_mm(joints - 1e-9), s1002_depth_mm(joints + 1e-9), atol=1e-3)
    inner = y > -68.0  # section H ends in a vertical tangent at the back face (s = -70 mm)
    assert np.all(np.abs(np.diff(z[inner])) < 0.2)  # no jumps on the 0.05 mm grid


def test_s1002_on_chn60_conicity():
    # S1002 on a 1:40 rail at 1435 mm gauge with UIC wheelsets (1360 mm back-to-back) is known for an
    # equivalent conicity of ~0.15-0.2 at 3 mm amplitude (new profiles, nominal gauge). Our rail is CHN60 (the
    # same R300/R80/R13 head family as UIC60) and the harmonic linearisation here is not EN 15302's full
    # benchmark procedure (no wheelset roll): a band 0.12-0.25 is what this check can claim. The
    # centred contact sits near the taping line (|y - 70 mm from the back face| < 10 mm) on the rail crown.
    t = contact_table(s1002_wheel_mm(), chn60_rail_mm(), 0.46, back_to_back_mm=1360.0)
    assert 0.12 < t.geometry.equivalent_conicity(3e-3) < 0.25
    taping_line_y_mm = 1360.0 / 2 + 70.0
    assert abs(1e3 * t.half_contact_distance_m - taping_line_y_mm) < 10.0
    assert 1e3 * t.rolling_radius_centred_m == pytest.approx(460.0, abs=1.0)


def test_vehicle_runs_on_builtin_s1002_table():
    # no files needed: the default wheel profile is the built-in S1002; symmetric static equilibrium on it
    veh = build_vehicle({"contact_geometry": "table", "irregularity": {"source": "none"}}, 300.0)
    veh.initialize()
    w = load_vehicle_file("crh380a").static_wheel_load_N
    np.testing.assert_allclose(veh.get_outputs()["wheel_load_N"], w, rtol=1e-8)


def test_wheel_lift_continuous_where_contact_jumps():
    # The wheel centre's rise follows the minimum wheel-rail gap, which is continuous in the shift even where the
    # contact point jumps (two-point contact) and the rolling radius jumps with it. S1002 on CHN60 1:40 with
    # 1360 mm back-to-back jumps right at the centred position (contact 754 -> 742 mm from the track centre,
    # rolling radius +0.5 mm within 0.05 mm of shift). The lift must not jump (< 0.02 mm per 0.05 mm step: the
    # profile slopes are < 0.4 there) and, on a pure cone, equals the rolling-radius change.
    t = contact_table(s1002_wheel_mm(), chn60_rail_mm(), 0.46, back_to_back_mm=1360.0, shift_max_mm=4.0)
    g = t.geometry
    assert np.max(np.abs(np.diff(g.dr_m))) > 3e-4
    assert np.max(np.abs(np.diff(g.lift))) < 2e-5
    assert g.lift_m(np.array(0.0)) == pytest.approx(0.0, abs=1e-12)


def test_cone_lift_equals_radius_change(tmp_path):
    table = contact_table(read_profile(_cone_wheel(tmp_path)), chn60_rail_mm(), 0.43, shift_max_mm=5.0)
    np.testing.assert_allclose(table.geometry.lift, table.geometry.dr_m, atol=2e-7)


def test_static_equilibrium_on_s1002_table_with_irregularities():
    # the default German low irregularities on the piecewise-linear S1002 table: the static solver falls back to
    # the vertical equilibrium with lateral/yaw DOFs on the rails' line. The wheel loads differ (cross-level and
    # vertical profile) but carry the weight exactly (vertical force balance, 1e-9 relative).
    veh = build_vehicle({"contact_geometry": "table"}, 300.0, track_length_m=131.4)
    veh.initialize()
    w = veh.get_outputs()["wheel_load_N"]
    total = 8 * load_vehicle_file("crh380a").static_wheel_load_N
    assert w.sum() == pytest.approx(total, rel=1e-9)
    assert w.max() - w.min() > 1e3  # the irregularity is really there
