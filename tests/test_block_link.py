"""Eq. (4) block coupling between DEM particle groups and the neighbouring lumped blocks (no LIGGGHTS)."""

import numpy as np

from cosim.links.particle_block import BlockLink

KW, CW, DB = 7.8e7, 8.0e4, 0.09


def _link(n=17):
    link = BlockLink(n, KW, CW, DB, beta_3s=1.18)
    y = np.linspace(-2.0, 2.0, n)
    c0 = np.column_stack([np.zeros(n), y, np.full(n, 0.2)])
    link.set_inputs({"group_centroid_m": c0, "group_velocity_m_s": np.zeros((n, 3)),
                     "block_z_m": np.zeros((1, 2, 2)), "block_vz_m_s": np.zeros((1, 2, 2))})
    return link, c0


def test_seated_state_has_no_force():
    link, _ = _link()
    out = link.get_outputs()
    assert not out["boundary_force_N"].any() and not out["block_force_N"].any()


def test_shear_spring_totals_and_third_law():
    # Every group moved down by dz with the blocks still: each side has two shear springs k_w (previous and next
    # block), shared by its groups, so the groups feel +4 k_w dz in total (restoring, upwards) and the four
    # blocks -4 k_w dz; action = reaction to round-off.
    link, c0 = _link()
    dz = -1e-4
    link.set_inputs({"group_centroid_m": c0 + [0, 0, dz]})
    out = link.get_outputs()
    total_groups = out["boundary_force_N"][:, 2].sum()
    assert np.isclose(total_groups, -4 * KW * dz, rtol=1e-12)
    assert np.isclose(out["block_force_N"].sum(), -total_groups, rtol=1e-12)
    assert not out["boundary_force_N"][:, :2].any()  # no normal part configured here, no lateral one


def test_damping_carries_beta_3s():
    link, c0 = _link()
    v = np.zeros((17, 3))
    v[:, 2] = -0.01
    link.set_inputs({"group_velocity_m_s": v})
    total = link.get_outputs()["boundary_force_N"][:, 2].sum()
    assert np.isclose(total, 4 * 1.18 * CW * 0.01, rtol=1e-12)


def test_normal_part_is_a_viscoelastic_boundary_along_the_track():
    # Eq. (4)'s normal part: F_n = -(beta_3p c_n u_n' + k_n u_n) per group along x, with k_n = alpha G A / R and
    # c_n = rho c_p A of the artificial boundary (closed forms); shear (z) untouched by an x motion.
    from cosim.links.particle_block import artificial_boundary

    kn, cn = artificial_boundary(7.7e7, 0.3, 1900.0, 0.13, 0.6)
    c_p = (2 * 7.7e7 * 0.7 / 0.4 / 1900.0) ** 0.5
    assert np.isclose(kn, 1.33 * 7.7e7 * 0.13 / 0.6) and np.isclose(cn, 1900.0 * c_p * 0.13)
    n = 17
    link = BlockLink(n, KW, CW, DB, beta_3s=1.18, normal_k_N_m=kn, normal_c_Ns_m=cn, beta_3p=1.14)
    c0 = np.column_stack([np.zeros(n), np.linspace(-2, 2, n), np.full(n, 0.2)])
    zero = {"block_z_m": np.zeros((1, 2, 2)), "block_vz_m_s": np.zeros((1, 2, 2))}
    link.set_inputs({"group_centroid_m": c0, "group_velocity_m_s": np.zeros((n, 3)), **zero})
    v = np.zeros((n, 3))
    v[:, 0] = 0.02
    link.set_inputs({"group_centroid_m": c0 + [1e-4, 0, 0], "group_velocity_m_s": v})
    f = link.get_outputs()["boundary_force_N"]
    assert np.allclose(f[:, 0], -(1.14 * cn * 0.02 + kn * 1e-4), rtol=1e-12)
    assert not f[:, 2].any() and not link.get_outputs()["block_force_N"].any()


def test_group_displacement_input_replaces_the_centroid():
    # With the DEM's own group displacement given, a centroid jump (a stone changing groups moves a 117 kg
    # group's centroid by ~0.5 mm) makes no force; the same displacement gives the spring totals of the
    # centroid test, and the third law holds to round-off.
    link, c0 = _link()
    jump = c0.copy()
    jump[3, 2] += 5e-4
    link.set_inputs({"group_centroid_m": jump, "group_displacement_m": np.zeros((17, 3))})
    out = link.get_outputs()
    assert not out["boundary_force_N"].any()
    dz = -1e-4
    u = np.zeros((17, 3))
    u[:, 2] = dz
    link.set_inputs({"group_displacement_m": u})
    out = link.get_outputs()
    total = out["boundary_force_N"][:, 2].sum()
    assert np.isclose(total, -4 * KW * dz, rtol=1e-12)
    assert np.isclose(total + out["block_force_N"].sum(), 0.0, atol=1e-9 * abs(total))


def test_blocks_are_measured_from_their_static_deflection():
    # The first block input is the blocks' static deflection (the vehicle's static load): zero force.
    link = BlockLink(17, KW, CW, 0.05)
    c0 = np.column_stack([np.zeros(17), np.linspace(-1.5, 1.5, 17), np.full(17, 0.2)])
    zb0 = np.full(4, -3e-4)
    link.set_inputs({"group_centroid_m": c0, "group_velocity_m_s": np.zeros((17, 3)),
                     "block_z_m": zb0, "block_vz_m_s": np.zeros(4)})
    assert not link.get_outputs()["boundary_force_N"].any()
    link.set_inputs({"block_z_m": zb0 - 1e-4})
    assert np.isclose(link.get_outputs()["boundary_force_N"][:, 2].sum(), -4 * KW * 1e-4, rtol=1e-12)
