"""The DEM bed's base on the lumped subgrade (cosim.subgrade_link): a massless Kelvin node, no LIGGGHTS."""

import numpy as np

from cosim.subgrade_link import SubgradeBase

K, C = 1.3e8, 6.2e4


def test_step_load_follows_the_kelvin_closed_form():
    # Under a load P held from t = 0 the node creeps to -P/k as z(t) = -P/k (1 - exp(-k t / c)): exact at every
    # step (the step integrates it exactly), for a fine and for a coarse step alike.
    for dt in (1e-5, 1e-3):
        node = SubgradeBase(K, C, dt)
        node.initialize(0.0)
        node.set_inputs({"base_load_change_N": [5.0e4]})
        for n in range(1, 40):
            node.advance(dt)
            z = node.get_outputs()["base_z_m"][0]
            assert np.isclose(z, -5.0e4 / K * (1 - np.exp(-K * n * dt / C)), rtol=1e-12, atol=1e-18)


def test_velocity_reaches_the_next_position_and_force_balances_the_load():
    node = SubgradeBase(K, C, 1e-4)
    node.initialize(0.0)
    node.set_inputs({"base_load_change_N": [2.0e4]})
    z0 = node.get_outputs()["base_z_m"][0]
    node.advance(1e-4)
    out = node.get_outputs()
    assert np.isclose(z0 + out["base_velocity_m_s"][0] * 1e-4, out["base_z_m"][0], rtol=1e-14)
    for _ in range(2000):
        node.advance(1e-4)
    assert np.isclose(node.get_outputs()["subgrade_force_N"][0], 2.0e4, rtol=1e-9)


def test_state_round_trip():
    node = SubgradeBase(K, C, 1e-4)
    node.initialize(0.0)
    node.set_inputs({"base_load_change_N": [1.0e4]})
    node.advance(1e-4)
    s = node.save_state()
    node.advance(1e-4)
    a = node.get_outputs()["base_z_m"][0]
    node.restore_state(s)
    node.advance(1e-4)
    assert node.get_outputs()["base_z_m"][0] == a
