"""Wave speeds and spatial convergence of the fdm staggered-grid solver."""

import numpy as np
import pytest
from scipy.optimize import brentq

import fdm

RHO, NU, VS = 2000.0, 0.25, 100.0
E = 2 * (1 + NU) * RHO * VS**2


def ricker(x, x0, lam):
    """Spatial Ricker wavelet with peak wavelength ``lam``."""
    a = (np.pi * (x - x0) / lam) ** 2
    return (1 - 2 * a) * np.exp(-a)


def column(nz, h, sides, bottom="fixed", top="free"):
    """Quasi-1D column along z: two cells wide, side faces make plane waves exact."""
    g = fdm.Grid((2, nz), h)
    m = fdm.material_from_E_nu(g.shape, E, NU, RHO)
    return fdm.ElasticSolver(g, m, {"x-": sides, "x+": sides, "z-": bottom, "z+": top}), g, m


def standing_mode_speed(wave, ppw=20, n_steps=4000):
    """Phase speed omega/k of a standing mode of wavelength ``ppw`` cells in a fixed-fixed column."""
    h, lam = 1.0 / ppw, 1.0
    sides = "roller" if wave == "P" else ("free", "fixed")
    s, g, m = column(2 * ppw, h, sides, bottom="fixed", top="fixed")
    comp, z = (1, g.nodes(1)) if wave == "P" else (0, g.cell_centres(1))
    c = float(m.vp_m_s.max() if wave == "P" else m.vs_m_s.max())
    k = 2 * np.pi / lam
    s.v[comp][...] = np.sin(k * z)[None, :]
    dt, sig = s.stable_dt, np.empty(n_steps)
    for i in range(n_steps):
        s.step(dt)
        sig[i] = s.v[comp][1, ppw // 4]  # an antinode
    t = (np.arange(n_steps) + 0.5) * dt
    i = np.flatnonzero(np.sign(sig[:-1]) != np.sign(sig[1:]))
    tz = t[i] - sig[i] * dt / (sig[i + 1] - sig[i])
    omega = np.pi / np.mean(np.diff(tz))
    courant = c * dt / h
    omega_discrete = 2 / dt * np.arcsin(courant * np.sin(k * h / 2))  # von Neumann relation of the scheme
    return omega / k, c, omega_discrete / k


@pytest.mark.parametrize("wave", ["P", "S"])
def test_plane_wave_speed(wave):
    # 20 points per wavelength: the 2nd-order staggered grid's phase error is
    # ~(k h)^2 (1 - C^2)/24 ~ 0.3 %; 2 % is the tolerance.
    c_num, c_theory, c_discrete = standing_mode_speed(wave, 20)
    assert c_num == pytest.approx(c_theory, rel=0.02)
    # The solver must follow its own discrete dispersion relation; 1e-4 covers
    # the linear interpolation of the zero crossings.
    assert c_num == pytest.approx(c_discrete, rel=1e-4)


def test_pulse_travels_at_group_speed():
    # A Ricker pulse (peak wavelength 30 cells) in a long column: its energy
    # centroid moves at the group speed, whose grid error is ~3x the phase
    # error (~0.5 % here); tolerance 2 %.
    ppw, z0 = 30, 4.0
    s, g, m = column(12 * ppw, 1.0 / ppw, "roller")
    c, z = float(m.vp_m_s.max()), g.nodes(1)
    s.v[1][...] = ricker(z, z0, 1.0)[None, :]
    s.advance(3.0 / c)
    v, right = s.v[1][1], z > z0
    zc = np.sum(z[right] * v[right] ** 2) / np.sum(v[right] ** 2)
    assert (zc - z0) / s.time_s == pytest.approx(c, rel=0.02)


def rayleigh_ratio(nu):
    """c_R/Vs from the Rayleigh equation."""
    q = (1 - 2 * nu) / (2 * (1 - nu))
    return brentq(lambda k: (2 - k**2) ** 2 - 4 * np.sqrt(1 - k**2 * q) * np.sqrt(1 - k**2), 0.5, 0.9999)


def test_rayleigh_wave_speed():
    # Line load pulse (Ricker in time) on a 2D half-space; the lag of the
    # cross-correlation of the vertical surface velocity at 100 m and 200 m
    # gives c_R. 30 points per Rayleigh wavelength: the free-surface treatment
    # is first order in the boundary half cell, measured -0.6 % here, -1.4 % at
    # 20 ppw; tolerance 2 % (issue).
    h, ppw = 1.0, 30
    c_r = rayleigh_ratio(NU) * VS
    f0 = c_r / (ppw * h)
    g = fdm.Grid((300, 80), h, origin_m=(0.0, -80.0))
    m = fdm.material_from_E_nu(g.shape, E, NU, RHO)
    s = fdm.ElasticSolver(g, m, {"x-": "absorbing", "x+": "absorbing", "z-": "absorbing", "z+": "free"})
    s.add_patch("src", "z+", [20.0], [21.0])
    rec = [g.cell_index(0, 20.5 + d) for d in (100.0, 200.0)]
    t0, dt = 1.5 / f0, s.stable_dt
    n = int((240.0 / c_r + 3 * t0) / dt)
    sig = np.zeros((2, n))
    for k in range(n):
        a = (np.pi * f0 * (s.time_s - t0)) ** 2
        s.set_patch_traction("src", [0.0, -(1 - 2 * a) * np.exp(-a)])
        s.step(dt)
        sig[:, k] = s.v[1][rec, -1]
    xc = np.correlate(sig[1], sig[0], "full")
    k = int(np.argmax(xc))
    y0, y1, y2 = xc[k - 1: k + 2]
    lag = (k - (n - 1) + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)) * dt
    dx = g.cell_centres(0)[rec[1]] - g.cell_centres(0)[rec[0]]
    assert dx / lag == pytest.approx(c_r, rel=0.02)
    assert rayleigh_ratio(NU) == pytest.approx(0.9194, abs=1e-4)  # textbook value for nu = 1/4


def dalembert_error(ppw):
    """L2 error of a Gaussian P pulse against d'Alembert's solution."""
    h, sig = 1.0 / ppw, 0.25
    s, g, m = column(8 * ppw, h, "roller")
    c = float(m.vp_m_s.max())
    z = g.nodes(1)
    dt = 0.5 * s.critical_dt
    gauss = lambda t: 0.5 * (np.exp(-((z - 4 - c * t) / sig) ** 2) + np.exp(-((z - 4 + c * t) / sig) ** 2))  # noqa: E731
    s.v[1][...] = gauss(-dt / 2)[None, :]  # leapfrog: velocity lives at t = -dt/2, stress 0 at t = 0
    n = int(round(2.0 / c / dt))
    for _ in range(n):
        s.step(dt)
    exact = gauss((n - 0.5) * dt)
    return float(np.sqrt(np.mean((s.v[1][0] - exact) ** 2)))


def test_spatial_convergence_order():
    # Fixed Courant number 0.5, so space and time are refined together; the
    # scheme is 2nd order in both. np.polyfit of log(error) vs log(h); 1.8..2.2
    # allows the pre-asymptotic bend at 8 points per pulse width.
    ppws = np.array([8, 16, 32])
    errs = np.array([dalembert_error(p) for p in ppws])
    order = np.polyfit(np.log(1.0 / ppws), np.log(errs), 1)[0]
    assert 1.8 < order < 2.2, (order, errs)
