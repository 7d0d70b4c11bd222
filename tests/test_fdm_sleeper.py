"""FDM sleeper: free-free bending frequencies against Timoshenko beam theory, load transfer."""

import functools

import numpy as np
import pytest
from scipy.linalg import eigh

import fdm

L, W, H, E, NU, RHO = 2.6, 0.3, 0.2, 3.6e10, 0.2, 2500.0


@functools.cache
def timoshenko_free_free_Hz(n_el=200, n_modes=2):
    """Independent reference: Timoshenko beam FE (exact static element stiffness,
    consistent translational + rotary mass), Cowper shear factor; 200 elements
    converge the first modes to < 1e-4."""
    A, Iy, G = W * H, W * H**3 / 12, E / (2 * (1 + NU))
    kap = 10 * (1 + NU) / (12 + 11 * NU)
    le = L / n_el
    phi = 12 * E * Iy / (kap * G * A * le**2)
    k = E * Iy / ((1 + phi) * le**3) * np.array([
        [12, 6 * le, -12, 6 * le], [6 * le, (4 + phi) * le**2, -6 * le, (2 - phi) * le**2],
        [-12, -6 * le, 12, -6 * le], [6 * le, (2 - phi) * le**2, -6 * le, (4 + phi) * le**2]])
    mt = RHO * A * le / 420 * np.array([
        [156, 22 * le, 54, -13 * le], [22 * le, 4 * le**2, 13 * le, -3 * le**2],
        [54, 13 * le, 156, -22 * le], [-13 * le, -3 * le**2, -22 * le, 4 * le**2]])
    mr = RHO * Iy / (30 * le) * np.array([
        [36, 3 * le, -36, 3 * le], [3 * le, 4 * le**2, -3 * le, -le**2],
        [-36, -3 * le, 36, -3 * le], [3 * le, -le**2, -3 * le, 4 * le**2]])
    nd = 2 * (n_el + 1)
    K, M = np.zeros((nd, nd)), np.zeros((nd, nd))
    for e in range(n_el):
        i = slice(2 * e, 2 * e + 4)
        K[i, i] += k
        M[i, i] += mt + mr
    w2 = eigh(K, M, eigvals_only=True)
    return np.sqrt(np.abs(w2[2:2 + n_modes])) / (2 * np.pi)  # skip the two rigid-body modes


def euler_bernoulli_mode(y, mode):
    """Free-free Euler-Bernoulli mode shape along y in [-L/2, L/2]."""
    bl = (4.730040745, 7.853204624)[mode]
    x, b = y + L / 2, bl / L
    s = (np.cosh(bl) - np.cos(bl)) / (np.sinh(bl) - np.sin(bl))
    return np.cosh(b * x) + np.cos(b * x) - s * (np.sinh(b * x) + np.sin(b * x))


def fdm_frequency_Hz(spacing_m, mode, duration_s=0.025):
    """Start from a beam-mode velocity field, track the modal amplitude, count zero crossings."""
    body = fdm.SleeperBody(L, W, H, spacing_m, E, NU, RHO)
    s = body.solver
    phi = euler_bernoulli_mode(body.grid.cell_centres(1), mode)
    s.v[2][...] = phi[None, :, None]
    dt = s.stable_dt
    n = int(duration_s / dt)
    sig = np.empty(n)
    for i in range(n):
        s.step(dt)
        sig[i] = np.sum(s.v[2][:, :, 1] * phi[None, :])
    t = (np.arange(n) + 0.5) * dt
    i = np.flatnonzero(np.sign(sig[:-1]) != np.sign(sig[1:]))
    tz = t[i] - sig[i] * dt / (sig[i + 1] - sig[i])
    return 0.5 / np.mean(np.diff(tz))


@pytest.fixture(scope="module")
def frequencies():
    return {h: [fdm_frequency_Hz(h, m) for m in (0, 1)] for h in (0.05, 1 / 30)}


@pytest.mark.parametrize("mode", [0, 1])
def test_free_free_bending_frequencies(frequencies, mode):
    ref = timoshenko_free_free_Hz()[mode]
    # Issue: "within a few per cent". At 6 cells over the height the grid
    # error is ~ -1.3 % (2nd order, so -3 % at 4 cells); 3 % tolerance.
    f_fine = frequencies[1 / 30][mode]
    assert f_fine == pytest.approx(ref, rel=0.03)
    # Richardson extrapolation of the two grids (order 2) removes the grid
    # error; what remains is 3D-vs-beam modelling error, expected < 1 %.
    f_coarse = frequencies[0.05][mode]
    r = 0.05 * 30
    f_extrap = f_fine + (f_fine - f_coarse) / (r**2 - 1)
    assert f_extrap == pytest.approx(ref, rel=0.01)
    # Timoshenko is below Euler-Bernoulli (shear, rotary inertia): check the reference is sane.
    ei, ra = E * W * H**3 / 12, RHO * W * H
    f_eb = (4.730040745, 7.853204624)[mode] ** 2 / (2 * np.pi * L**2) * np.sqrt(ei / ra)
    assert 0.85 * f_eb < ref < f_eb


def test_rail_seat_forces_accelerate_the_free_sleeper_as_newton_says():
    # Free sleeper under rail-seat and bottom forces: the momentum of the body
    # must be sum(F) t (momentum balance of the scheme; exact to round-off
    # because tractions enter the boundary nodes with their own areas).
    body = fdm.SleeperBody(spacing_m=0.05)
    F = np.array([[0.0, 1e3, -5e4], [0.0, -1e3, -5e4]])
    body.set_forces("rail_seats", F)
    # bottom strips cover the whole face, so their tangential loads reach the
    # rims shared with the free side faces: nothing may be lost there either
    Fb = np.array([[3e3, -2e3, 1e4 * (k + 1)] for k in range(5)])
    body.set_forces("bottom", Fb)
    F = np.vstack([F, Fb])
    body.advance(2e-3)
    s, vol = body.solver, body.grid.cell_volume_m3
    mom = []
    for a in range(3):
        w = np.ones(body.grid.shape[a] + 1)
        w[[0, -1]] = 0.5
        shape = [1, 1, 1]
        shape[a] = -1
        mom.append(np.sum(s._rho_face[a] * w.reshape(shape) * s.v[a]) * vol)
    np.testing.assert_allclose(mom, F.sum(axis=0) * s.time_s, rtol=1e-9, atol=1e-9)
    assert body.mass_kg == pytest.approx(RHO * L * W * H)
    # the bottom pushes up hardest under the right end (strip 4, -y): seat1 rises above seat0
    d = body.mean_displacement("rail_seats")
    assert d[1, 2] > d[0, 2]


def test_winkler_bottom_carries_the_static_load():
    # Sleeper on a uniform Winkler bed k (Pa/m, normal and tangential),
    # rail-seat loads 2F down and a longitudinal ballast drag Fx on the bottom
    # strips. Static equilibrium: the area-weighted mean settlement is
    # 2F/(k L W) whatever the bending, and the bottom slides 5 Fx/(k L W)
    # (load on the spring face: no shear through the body). 1 % covers the
    # residual motion after damping. With beta L = (k W / 4 EI)^(1/4) L ~ 2.6
    # the sleeper bends visibly (rail seats and ends lower than the centre,
    # measured ~9 % spread): check the shape.
    k = 1e8
    body = fdm.SleeperBody(spacing_m=0.05, bottom_kn_Pa_m=k, bottom_kt_Pa_m=k, alpha_damping_1_s=900.0)
    F, Fx = 5e4, 2e3
    body.set_forces("rail_seats", [[0, 0, -F], [0, 0, -F]])
    strips = np.array([body.solver.patches[n].area_m2 for n in body.groups["bottom"]])
    body.set_forces("bottom", np.outer(strips / strips.sum() * 5 * Fx, [1.0, 0.0, 0.0]))
    body.advance(0.08)
    uz = body.mean_displacement("bottom")[:, 2]
    assert np.sum(uz * strips) / strips.sum() == pytest.approx(-2 * F / (k * L * W), rel=0.01)
    assert uz[2] > uz[1] > uz[0] and uz[2] > uz[3] > uz[4]
    assert np.ptp(uz) < 0.2 * abs(uz.mean())
    ux = body.mean_displacement("bottom")[:, 0]
    assert np.sum(ux * strips) / strips.sum() == pytest.approx(5 * Fx / (k * L * W), rel=0.01)


def test_sleepers_sharing_a_grid_behave_as_separate_bodies():
    # Three sleepers in one grid (void gaps) with different loads against three
    # single-sleeper runs: the vacuum formulation makes a solid/void interface
    # the same discrete free surface, so results agree to round-off.
    loads = [np.array([[0.0, 2e3, -4e4], [1e3, 0.0, -6e4]]) * (k + 1) for k in range(3)]
    bottom = [np.tile([0.0, 0.0, 2e4 * k], (5, 1)) for k in range(3)]
    arr = fdm.SleeperBody(spacing_m=0.05, n_sleepers=3, alpha_damping_1_s=50.0)
    arr.set_forces("rail_seats", np.concatenate(loads))
    arr.set_forces("bottom", np.concatenate(bottom))
    arr.advance(1e-3)
    for k in range(3):
        one = fdm.SleeperBody(spacing_m=0.05, alpha_damping_1_s=50.0)
        one.set_forces("rail_seats", loads[k])
        one.set_forces("bottom", bottom[k])
        one.advance(1e-3)
        np.testing.assert_allclose(arr.mean_velocity("rail_seats")[2 * k: 2 * k + 2],
                                   one.mean_velocity("rail_seats"), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(arr.mean_displacement("bottom")[5 * k: 5 * k + 5],
                                   one.mean_displacement("bottom"), rtol=1e-12, atol=1e-15)
    assert arr.mass_kg == pytest.approx(one.mass_kg)
