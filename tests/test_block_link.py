"""Eq. (4) block coupling between DEM particle groups and the neighbouring lumped blocks (no LIGGGHTS)."""

import numpy as np

from cosim.block_link import BlockLink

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
    assert not out["boundary_force_N"][:, :2].any()  # no normal/lateral component (Zhai has none)


def test_damping_carries_beta_3s():
    link, c0 = _link()
    v = np.zeros((17, 3))
    v[:, 2] = -0.01
    link.set_inputs({"group_velocity_m_s": v})
    total = link.get_outputs()["boundary_force_N"][:, 2].sum()
    assert np.isclose(total, 4 * 1.18 * CW * 0.01, rtol=1e-12)
