"""Subgrade block (layers, viscoelastic boundaries), 3D absorption, and the cosim participants."""

import numpy as np
import pytest

import fdm
from cosim.errors import NonFiniteError
from cosim.models.fdm_bodies.participant import FdmSleeperParticipant, FdmSubgradeParticipant

LAYERS = [{"thickness_m": 2.0, "E_Pa": 1.5e8, "nu": 0.3, "rho_kg_m3": 1950.0},
          {"thickness_m": 1.0, "E_Pa": 6.0e7, "nu": 0.35, "rho_kg_m3": 1800.0}]


def small_block(**kw):
    return fdm.SubgradeBlock(x_range_m=(-4.0, 4.0), width_m=6.0, depth_m=5.0, spacing_m=0.5, layers=LAYERS,
                             sleeper_x_m=(-0.6, 0.0, 0.6), patch_size_m=(0.5, 3.0), **kw)


def test_layers_follow_the_given_thicknesses():
    b = small_block()
    zc, mu = b.grid.cell_centres(2), b.solver.material.mu_Pa[0, 0, :]
    expect = np.where(zc > -2.0, 1.5e8 / 2.6, 6.0e7 / 2.7)  # G = E / (2 (1 + nu))
    np.testing.assert_allclose(mu, expect, rtol=1e-12)


def settlement_history(spring_distance_m):
    b = small_block(spring_distance_m=spring_distance_m)
    b.set_forces("sleepers", np.tile([0.0, 0.0, -1e5], (3, 1)))
    out = []
    for _ in range(8):
        b.advance(0.1)
        out.append(b.mean_displacement("sleepers")[1, 2])
    return np.array(out)


def test_viscoelastic_boundary_carries_a_static_load_and_pure_dashpots_do_not():
    # A constant load on a block bounded by dashpots alone has no static
    # equilibrium: it keeps sinking (the dashpots carry F at velocity F/sum(c)).
    # With the springs 1.33 G/R, 0.67 G/R it settles: the last 0.3 s change
    # < 1 % of the settlement (the block's transit time is ~0.03 s).
    elastic = settlement_history("depth")
    assert elastic[-1] < 0
    assert abs(elastic[-1] - elastic[-4]) < 0.01 * abs(elastic[-1])
    dashpot = settlement_history(None)
    assert dashpot[-1] - dashpot[-4] < -0.1 * abs(elastic[-1])


def test_3d_absorbing_box_lets_a_pulse_out():
    # Gaussian velocity blob in the middle of an all-absorbing box, waves hit
    # the faces at all angles (LK dashpots are exact only at normal incidence).
    # After 3 transit times < 1 % of the energy is left (measured 0.07 %).
    g = fdm.Grid((24, 24, 24), 0.25, origin_m=(-3.0, -3.0, -3.0))
    m = fdm.material_from_E_nu(g.shape, 1e8, 0.3, 2000.0)
    s = fdm.ElasticSolver(g, m, "absorbing")
    x = g.nodes(2)[None, None, :]
    xc = g.cell_centres(0)[:, None, None]
    s.v[2][...] = np.exp(-(xc**2 + g.cell_centres(1)[None, :, None] ** 2 + x**2) / 0.5**2)
    e0 = s.energy()["total_J"]
    s.advance(3 * 3.0 / float(m.vs_m_s.max()))
    assert s.energy()["total_J"] < 0.01 * e0


def test_block_that_does_not_fit_is_refused():
    with pytest.raises(fdm.FdmInputError) as err:
        fdm.SubgradeBlock(x_range_m=(0.0, 3.0), sleeper_x_m=(0.6, 2.9), patch_size_m=(0.6, 20.0), width_m=8.0)
    assert err.value.keys == ["patch_size_m", "sleeper_x_m[1]"]


def test_subgrade_participant_protocol():
    p = FdmSubgradeParticipant(body=small_block())
    assert p.critical_dt == float("inf") and 0 < p.fdm_critical_dt_s < 1e-3
    p.initialize()
    p.set_inputs({"patch_force_N": np.tile([0.0, 0.0, -1e5], (3, 1))})
    snap = p.save_state()
    p.advance(5e-3)
    out = p.get_outputs()
    assert out["patch_displacement_m"].shape == (3, 3) and out["patch_velocity_m_s"].shape == (3, 3)
    assert out["patch_displacement_m"][1, 2] < 0
    p.restore_state(snap)
    assert np.all(p.get_outputs()["patch_displacement_m"] == 0)
    p.advance(5e-3)
    np.testing.assert_array_equal(p.get_outputs()["patch_displacement_m"], out["patch_displacement_m"])
    with pytest.raises(ValueError, match=r"shape \(3, 3\)"):
        p.set_inputs({"patch_force_N": np.zeros((2, 3))})


def test_sleeper_participant_reports_nan():
    p = FdmSleeperParticipant(spacing_m=0.05)
    p.initialize()
    out = p.get_outputs()
    assert set(out) == set(p.output_names)
    assert out["rail_seat_velocity_m_s"].shape == (2, 3) and out["bottom_velocity_m_s"].shape == (5, 3)
    p.body.solver.v[2][0, 0, 0] = np.nan
    with pytest.raises(NonFiniteError):
        p.advance(1e-4)
