"""Absorbing, free and fixed boundaries; energy conservation; CFL refusal; state snapshots."""

import numpy as np
import pytest

import fdm

RHO, NU, E = 2000.0, 0.25, 1e8


def ricker(x, x0, lam):
    a = (np.pi * (x - x0) / lam) ** 2
    return (1 - 2 * a) * np.exp(-a)


def reflected_fraction(ppw, wave="P", bottom="absorbing"):
    """Energy left after both halves of a split pulse met the ends, over the energy sent to them.

    Top absorbing, bottom ``bottom``; the column is quasi-1D (roller or
    tangentially fixed sides), so incidence is normal.
    """
    lam, length = 1.0, 6.0
    h = lam / ppw
    g = fdm.Grid((2, int(round(length / h))), h)
    m = fdm.material_from_E_nu(g.shape, E, NU, RHO)
    side = "roller" if wave == "P" else ("free", "fixed")
    s = fdm.ElasticSolver(g, m, {"x-": side, "x+": side, "z-": bottom, "z+": "absorbing"})
    c = float(m.vp_m_s.max() if wave == "P" else m.vs_m_s.max())
    if wave == "P":
        s.v[1][...] = ricker(g.nodes(1), length / 2, lam)[None, :]
    else:
        s.v[0][...] = ricker(g.cell_centres(1), length / 2, lam)[None, :]
    e0 = s.energy()["total_J"]
    s.advance(1.2 * length / c)  # a pulse reflected at the bottom is still inside
    e1 = s.energy()["total_J"]
    if bottom == "absorbing":
        return e1 / e0  # both halves hit an absorbing end
    return e1 / (0.5 * e0)  # the bottom half came back


@pytest.mark.parametrize("wave", ["P", "S"])
def test_lysmer_kuhlemeyer_reflection_small_and_decreasing(wave):
    ppws = np.array([10, 20, 40])
    r = np.array([reflected_fraction(p, wave) for p in ppws])
    # Issue: < 2 % of the energy reflected at 20 points per wavelength (measured
    # 3e-5 for P, 6e-5 for S), and decreasing with refinement.
    assert r[1] < 0.02
    assert np.all(np.diff(r) < 0)
    order = np.polyfit(np.log(1.0 / ppws), np.log(r), 1)[0]
    # Reflection is a grid effect, so it must vanish at least like h^1.5 (fit
    # gives ~4 for both semi-implicit dashpots).
    assert order > 1.5, (order, r)


@pytest.mark.parametrize("bottom", ["free", "fixed"])
@pytest.mark.parametrize("wave", ["P", "S"])
def test_free_and_fixed_ends_reflect_everything(bottom, wave):
    # Lossless ends: the returning half keeps its energy. 1 % covers the small
    # reflection of the absorbing top at 20 points per wavelength.
    assert reflected_fraction(20, wave, bottom) == pytest.approx(1.0, abs=0.01)


@pytest.mark.parametrize("ndim", [2, 3])
@pytest.mark.parametrize("bc", ["free", "fixed", "roller", "mixed"])
def test_undamped_closed_domain_conserves_energy(ndim, bc):
    rng = np.random.default_rng(7)
    shape = (12, 10, 8)[:ndim]
    g = fdm.Grid(shape, (0.1, 0.12, 0.09)[:ndim])
    m = fdm.material_from_E_nu(shape, E * (1 + rng.random(shape)), 0.3, RHO * (1 + rng.random(shape)))
    if bc == "mixed":
        bc = {"x-": "roller", "x+": ("free", "fixed"), "z-": "fixed", "z+": "free"}
    s = fdm.ElasticSolver(g, m, bc)
    for v in s.v:
        v[...] = rng.standard_normal(v.shape)  # rough field: every grid mode excited
    dt = 0.95 * s.critical_dt
    s.step(dt)
    e0 = s.energy()["total_J"]
    for _ in range(300):
        s.step(dt)
    # The leapfrog energy (1/2 m v(n-1/2).v(n+1/2) + strain energy) is an exact
    # invariant of the undamped scheme; 1e-10 is round-off over 300 steps.
    assert s.energy()["total_J"] == pytest.approx(e0, rel=1e-10)
    assert s.energy()["kinetic_J"] > 0.1 * e0  # the state did evolve


def test_damping_removes_energy_at_the_documented_rate():
    # Mass-proportional damping: a rigid-body translation (free box) decays as
    # exp(-alpha t) exactly in the continuum; the semi-implicit update is
    # 2nd-order accurate, 1e-4 relative at alpha dt ~ 1e-3.
    g = fdm.Grid((6, 6), 0.1)
    s = fdm.ElasticSolver(g, fdm.material_from_E_nu(g.shape, E, NU, RHO), "free", alpha_damping_1_s=20.0)
    s.v[0][...] = 1.0
    s.advance(0.05)
    assert s.v[0].mean() == pytest.approx(np.exp(-20.0 * 0.05), rel=1e-4)


def test_step_above_cfl_limit_is_refused_with_the_limit_in_the_message():
    g = fdm.Grid((10, 10), 0.1)
    s = fdm.ElasticSolver(g, fdm.material_from_E_nu(g.shape, E, NU, RHO))
    crit = s.critical_dt
    vp = np.sqrt(E * (1 - NU) / ((1 + NU) * (1 - 2 * NU) * RHO))
    assert crit == pytest.approx(0.1 / (vp * np.sqrt(2)), rel=1e-12)
    with pytest.raises(fdm.FdmStabilityError, match=f"{crit:.6g}"):
        s.step(1.01 * crit)
    # advance() sub-cycles instead: 10 limits long -> ceil(10/0.9) = 12 sub-steps
    assert s.advance(10 * crit) == 12
    assert s.time_s == pytest.approx(10 * crit)


def test_save_restore_reproduces_the_run():
    g = fdm.Grid((8, 6, 5), 0.1)
    s = fdm.ElasticSolver(g, fdm.material_from_E_nu(g.shape, E, NU, RHO), {"z-": "absorbing"})
    s.add_patch("p", "z+", [0.2, 0.2], [0.5, 0.4])
    s.set_patch_force("p", [0.0, 0.0, -1e3])
    s.advance(1e-3)
    snap = s.save_state()
    s.advance(1e-3)
    ref = (s.patch_mean_displacement("p"), s.cell_stress())
    s.restore_state(snap)
    s.set_patch_force("p", [0.0, 0.0, 5e3])  # a trial input, then back
    s.restore_state(snap)
    s.advance(1e-3)
    np.testing.assert_array_equal(s.patch_mean_displacement("p"), ref[0])
    np.testing.assert_array_equal(s.cell_stress(), ref[1])


def test_displacement_outputs_integrate_velocity():
    # Free box in uniform translation (no stress, no force): every displacement
    # output must be v t exactly (to round-off).
    g = fdm.Grid((5, 4, 3), 0.1)
    s = fdm.ElasticSolver(g, fdm.material_from_E_nu(g.shape, E, NU, RHO), track_displacement=True)
    s.add_patch("top", "z+", [0.0, 0.0], [0.5, 0.4])
    s.add_point("p", (0.22, 0.13, 0.05))
    vel = np.array([0.3, -0.2, 0.1])
    for a in range(3):
        s.v[a][...] = vel[a]
    s.advance(1e-3)
    np.testing.assert_allclose(s.patch_mean_displacement("top"), vel * s.time_s, rtol=1e-12)
    np.testing.assert_allclose(s.point_displacement("p"), vel * s.time_s, rtol=1e-12)
    np.testing.assert_allclose(s.point_velocity("p"), vel, rtol=1e-12)
    np.testing.assert_allclose(s.cell_displacement()[:, 2, 1, 0], vel * s.time_s, rtol=1e-12)
    np.testing.assert_allclose(s.plane(2, 0.05)["displacement_m"][1], -0.2 * s.time_s, rtol=1e-12)
    assert np.abs(s.point_stress((0.22, 0.13, 0.05))).max() == 0.0


def spring_column(kind, where, nx):
    """Column ``nx`` cells wide (v_z = 0 on the sides), base on tangential springs, shear load."""
    h, n, kt, tau = 0.1, 10, 1e8, 1e4
    g = fdm.Grid((nx, n), h)
    m = fdm.material_from_E_nu(g.shape, E, NU, RHO)
    side = ("free", "fixed")
    s = fdm.ElasticSolver(g, m, {"x-": side, "x+": side, "z-": fdm.FaceCondition(kind, kind, 0.0, kt)},
                          alpha_damping_1_s=200.0)
    s.add_patch("top", "z+", [0.0], [nx * h])
    s.add_patch("bot", "z-", [0.0], [nx * h])
    s.set_patch_traction("top" if where == "top" else "bot", [tau, 0.0])
    s.advance(0.4)
    G = E / (2 * (1 + NU))
    shear = tau / G if where == "top" else 0.0
    # patch tangential displacements are taken half a cell inside the face
    expect = (tau / kt + shear * h / 2, tau / kt + shear * (n - 0.5) * h)
    got = (s.patch_mean_displacement("bot")[0], s.patch_mean_displacement("top")[0])
    return np.array(got), np.array(expect)


@pytest.mark.parametrize("kind", ["free", "absorbing"])
def test_tangential_boundary_spring_carries_a_load_on_its_own_face(kind):
    # Shear traction on the sprung base itself: the column slides tau/kt as a
    # rigid body, no stress inside. Exact (1e-6: damped transient).
    got, expect = spring_column(kind, "bottom", 2)
    np.testing.assert_allclose(got, expect, rtol=1e-6)


@pytest.mark.parametrize("kind", ["free", "absorbing"])
def test_tangential_boundary_spring_static_shear(kind):
    # Shear traction tau on top, base on tangential springs kt: the base slides
    # tau/kt and the column shears by tau/G. The two rim cells next to the
    # (v_z = 0) side walls keep the walls' own shear (rims are split for
    # stability), a local O(1/nx) error: ~2 % at 2 cells, must shrink with
    # width and be < 1 % at 8 cells.
    errs = []
    for nx in (2, 8):
        got, expect = spring_column(kind, "top", nx)
        errs.append(np.max(np.abs(got / expect - 1)))
    assert errs[1] < 0.01 and errs[1] < errs[0] / 3, errs
