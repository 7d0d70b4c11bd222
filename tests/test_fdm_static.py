"""Static response under a strip load on an elastic half-space (Flamant), by dynamic relaxation."""

import numpy as np
import pytest

import fdm

E, NU, RHO, P = 1e8, 0.3, 2000.0, 1e5
B = 1.0  # strip half-width, m


@pytest.fixture(scope="module")
def relaxed():
    """Half model (symmetry plane x=0 as roller) of a 16b x 16b block, b = 6 cells.

    Mass-proportional damping alpha = 2 omega_1 (omega_1 ~ 2 pi Vs/(4 H), the
    lowest shear mode) brings the block to rest in ~2 periods.
    """
    h, size = B / 6, 16 * B
    g = fdm.Grid((int(size / h), int(size / h)), h, origin_m=(0.0, -size))
    m = fdm.material_from_E_nu(g.shape, E, NU, RHO)
    omega1 = 2 * np.pi * float(m.vs_m_s.max()) / (4 * size)
    s = fdm.ElasticSolver(g, m, {"x-": "roller", "x+": "roller", "z-": "fixed", "z+": "free"},
                          alpha_damping_1_s=2 * omega1)
    s.add_patch("load", "z+", [0.0], [B])
    s.add_patch("centre", "z+", [0.0], [h])
    for k in (2, 3):
        s.add_patch(f"x{k}b", "z+", [k * B], [k * B + h])
    s.set_patch_traction("load", [0.0, -P])
    s.advance(2 * 2 * np.pi / omega1)
    return s, g, h


def test_reached_static_state(relaxed):
    s, _, _ = relaxed
    assert s.energy()["kinetic_J"] < 1e-8 * s.energy()["strain_J"]


@pytest.mark.parametrize("depth_b", [0.5, 1.0, 2.0, 4.0])
def test_vertical_stress_under_centre(relaxed, depth_b):
    # Flamant strip load: sigma_z = -(p/pi)(alpha + sin alpha), alpha = 2 atan(b/z).
    # 5 % (issue) covers the finite block (16 b, rough base) and the cell-centre
    # offset h/2 from the axis; measured < 1 %.
    s, g, _ = relaxed
    col = s.cell_stress()[1][0]  # sigma_zz in the column next to the axis
    depth = -g.cell_centres(1)
    j = int(np.argmin(abs(depth - depth_b * B)))
    alpha = 2 * np.arctan(B / depth[j])
    assert col[j] == pytest.approx(-P / np.pi * (alpha + np.sin(alpha)), rel=0.05)


def flamant_w(x):
    """Vertical surface displacement (up) of a strip load, up to a constant."""
    f = lambda s: s * np.log(abs(s)) if s != 0 else 0.0  # noqa: E731
    return 2 * P * (1 - NU**2) / (np.pi * E) * (f(x + B) - f(x - B))


@pytest.mark.parametrize("k", [2, 3])
def test_relative_settlement(relaxed, k):
    # In 2D the absolute settlement depends on the domain (log divergence), the
    # settlement difference between centre and x = k b does not (to O(b/size)).
    # 5 % as in the issue; measured ~0.3 %.
    s, _, h = relaxed
    dw = s.patch_mean_displacement("centre")[1] - s.patch_mean_displacement(f"x{k}b")[1]
    assert dw == pytest.approx(flamant_w(h / 2) - flamant_w(k * B + h / 2), rel=0.05)


def test_total_reaction_balances_the_load(relaxed):
    # Static equilibrium: the resultant vertical stress across any horizontal
    # plane equals the applied force p b (half model); 1e-3 allows the residual motion.
    s, g, h = relaxed
    plane = s.plane(1, -4.0 * B)
    assert np.sum(plane["stress_Pa"][1]) * h == pytest.approx(-P * B, rel=1e-3)


def holl_corner_factor(lx, ly, z):
    """Boussinesq influence factor under the corner of a uniformly loaded lx x ly rectangle."""
    r1, r2, r3 = np.hypot(lx, z), np.hypot(ly, z), np.sqrt(lx**2 + ly**2 + z**2)
    return (np.arctan(lx * ly / (z * r3)) + lx * ly * z / r3 * (1 / r1**2 + 1 / r2**2)) / (2 * np.pi)


def test_3d_square_load_stress_under_centre():
    # 3D quarter model (roller symmetry planes x=0, y=0) of a 2a x 2a square
    # load, a = 4 cells, block 8a deep and wide with a fixed base, relaxed by
    # mass damping. Boussinesq/Holl: sigma_z = -4 p I_corner(a, a, z). 5 %
    # (issue) covers the finite block, which stiffens the response with depth
    # (measured +0.3 %, +1.8 % at z = a, 2a; 8a is the cheapest block that stays
    # well inside 5 % there).
    a, size, p = 1.0, 8.0, 1e5
    n = int(size * 4)
    g = fdm.Grid((n, n, n), a / 4, origin_m=(0.0, 0.0, -size))
    m = fdm.material_from_E_nu(g.shape, E, NU, RHO)
    omega1 = 2 * np.pi * float(m.vs_m_s.max()) / (4 * size)
    bc = {"x-": "roller", "y-": "roller", "x+": "roller", "y+": "roller", "z-": "fixed"}
    s = fdm.ElasticSolver(g, m, bc, alpha_damping_1_s=2 * omega1)
    s.add_patch("load", "z+", [0.0, 0.0], [a, a])
    s.set_patch_traction("load", [0.0, 0.0, -p])
    s.advance(2 * 2 * np.pi / omega1)
    col, depth = s.cell_stress()[2][0, 0], -g.cell_centres(2)
    for z in (0.5 * a, a, 2 * a):
        j = int(np.argmin(abs(depth - z)))
        assert col[j] == pytest.approx(-4 * p * holl_corner_factor(a, a, depth[j]), rel=0.05)
