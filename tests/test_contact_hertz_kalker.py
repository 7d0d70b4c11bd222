"""Hertz normal contact, Hertz ellipse + Kalker coefficients, Shen-Hedrick-Elkins saturation."""

import numpy as np
import pytest

from cosim.models.vehicle.contact import (
    hertz_compression,
    hertz_ellipse,
    hertz_force,
    hertz_g_conical,
    hertz_g_worn,
    kalker_c,
    kalker_coefficients,
    shen_hedrick_elkins,
)


def test_hertz_force_and_liftoff():
    g = 4.253e-8
    p = np.array([1e3, 65e3, 2e5])
    d = hertz_compression(p, g)
    # closed form delta = G P^(2/3); exact up to round-off
    np.testing.assert_allclose(d, g * p ** (2 / 3), rtol=1e-12)
    np.testing.assert_allclose(hertz_force(d, g), p, rtol=1e-12)
    # loss of contact: negative compression gives zero force, not a tensile one
    np.testing.assert_array_equal(hertz_force([-1e-5, 0.0], g), [0.0, 0.0])
    # static compression at the reference wheel load: delta = G P^(2/3) = 6.876e-5 m (hand-computed)
    assert hertz_compression(65000.0, g) == pytest.approx(6.876e-5, rel=1e-3)


def test_ellipse_and_kalker_match_reference_values():
    # reference kalker_creep.typical_values_CRH380A (quoted to 3 significant digits -> 1 %)
    a, b = hertz_ellipse(65000.0, 0.43, np.inf, 0.3, 2.06e11, 0.3)
    assert (a, b) == pytest.approx((6.04e-3, 4.76e-3), rel=1e-2)
    c = kalker_c(a, b, 0.25)
    assert [c["C11"], c["C22"], c["C23"], c["C33"]] == pytest.approx([4.38, 4.02, 1.78, 1.03], rel=1e-2)
    f = kalker_coefficients(65000.0, a, b, 2.06e11 / 2.6, 0.25)
    assert f == pytest.approx([9.98e6, 9.15e6, 2.17e4, 67.4], rel=1e-2)


def test_kalker_table_circle_limits():
    # circular contact: the two tables meet at g = 1 and C11 = C22 for nu = 0 (Kalker)
    c = kalker_c(1.0, 1.0, 0.0)
    assert c["C11"] == pytest.approx(c["C22"]) and c["C11"] == pytest.approx(3.40)


def test_ellipse_scaling_with_load():
    # Hertz: semi-axes grow as N^(1/3) for fixed curvatures (exact)
    a1, b1 = hertz_ellipse(1e4, 0.43, np.inf, 0.3, 2.06e11, 0.3)
    a2, b2 = hertz_ellipse(8e4, 0.43, np.inf, 0.3, 2.06e11, 0.3)
    assert a2 / a1 == pytest.approx(2.0, rel=1e-12) and b2 / b1 == pytest.approx(2.0, rel=1e-12)


def test_shen_hedrick_elkins():
    n, mu = 65000.0, 0.3
    # small creep forces stay linear (ratio 1 - x/3 -> 1 within 1e-4 for x = 3e-4)
    fx, fy, mz = shen_hedrick_elkins(np.array([3.0]), np.array([4.0]), np.array([1.0]), np.array([n]), mu)
    assert fx[0] == pytest.approx(3.0, rel=1e-4) and fy[0] == pytest.approx(4.0, rel=1e-4)
    # large ones saturate at mu N, direction kept
    fx, fy, _ = shen_hedrick_elkins(np.array([3e6]), np.array([4e6]), np.array([0.0]), np.array([n]), mu)
    assert np.hypot(fx, fy)[0] == pytest.approx(mu * n, rel=1e-12)
    assert fy[0] / fx[0] == pytest.approx(4 / 3)
    # continuous at x = 3 and monotonic below
    f = np.linspace(1.0, 4 * mu * n, 2001)
    sat = np.hypot(*shen_hedrick_elkins(f, 0 * f, 0 * f, n + 0 * f, mu)[:2])
    assert np.all(np.diff(sat) >= -1e-9)
    assert sat[-1] == pytest.approx(mu * n)
    # no contact, no creep force
    assert shen_hedrick_elkins(np.array([5.0]), np.array([1.0]), np.array([1.0]), np.array([0.0]), mu)[0][0] == 0


def test_zhai_hertz_constants():
    # reference wheel_rail_contact.hertz_G_*: values at R = 0.43 and 0.46 m, quoted to 4 digits
    assert hertz_g_worn(0.43) == pytest.approx(4.253e-8, rel=5e-4)
    assert hertz_g_worn(0.46) == pytest.approx(4.221e-8, rel=5e-4)
    assert hertz_g_conical(0.43) == pytest.approx(5.182e-8, rel=5e-4)
    assert hertz_g_conical(0.46) == pytest.approx(5.131e-8, rel=5e-4)


def test_gravitational_stiffness_and_spin_creep_of_wheelset():
    # conical model with a contact-angle slope kappa and no radius change (lambda = 0): the tangent
    # lateral stiffness of a wheelset gains 2 N cos(d0) kappa from the tilted normal forces
    # (gravitational stiffness) and loses 2 f23 kappa cos(d0) / r0 from the spin-creep lateral forces.
    # Other terms (normal force change with cos(delta)) are < 0.1 %; 0.5 % tolerance.
    from cosim.models.vehicle import dynamics as dyn
    from cosim.models.vehicle import load_vehicle_file
    from cosim.models.vehicle.model import VehicleModel

    base = load_vehicle_file("crh380a").replace(conicity=0.0, flange_stiffness_N_m=0.0)
    kyy = []
    for kappa in (0.0, 2.0):
        model = VehicleModel(base.replace(contact_angle_slope_rad_m=kappa), 80.0, saturation=False)
        q = dyn.static_equilibrium(model)
        kt, _ = dyn.linearise(model, q, eps_v=None)
        _, c = model.forces(q, np.zeros(38), 0.0, dyn.ZERO_RAIL)
        kyy.append(kt[18, 18])
    n, d0, r0 = float(c["normal"][0]), base.contact_angle_rad, base.wheel_radius_m
    f23 = model.kalker0[2]
    expected = 2 * kappa * np.cos(d0) * (n - f23 / r0)
    assert kyy[1] - kyy[0] == pytest.approx(expected, rel=5e-3)
