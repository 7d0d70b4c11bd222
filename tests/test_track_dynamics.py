"""Dynamic verification: moving load (Fryba), absorbing ends, energy, static start."""

import numpy as np

from cosim.models.track.beam import BeamSection
from cosim.models.track.interp import RailPoints
from cosim.models.track.layout import Layout
from cosim.models.track.participant import TrackParticipant
from cosim.numerics.integrators import make_integrator
from helpers import scene
from reference.winkler import WinklerBeam, moving_load_steady_state

EI, M_RAIL, K_F = 2.059e11 * 3.217e-5, 60.64, 1.0e8
UNDAMPED = ["track.fastener.cz_Ns_m=0", "track.ballast.cz_Ns_m=0", "track.ballast.shear_c_Ns_m=0",
            "track.subgrade.cz_Ns_m=0", "track.sleeper.lateral_c_Ns_m=0", "track.fastener.cy_Ns_m=0"]


def _fe_moving_load(alpha, zeta, h_el=0.15, L=150.0):
    """Peak deflection under a load crossing a damped Winkler beam at alpha * v_cr (Newmark, FE)."""
    v_cr = (4 * K_F * EI / M_RAIL**2) ** 0.25
    v = alpha * v_cr
    c = zeta * 2 * np.sqrt(K_F * M_RAIL)
    n_el = int(L / h_el)
    beam = WinklerBeam(BeamSection(EI, M_RAIL), K_F, c, n_el, h_el, sponge_m=20.0, sponge_alpha_1_s=1500.0)
    M, C, K = beam.matrices()
    dt = h_el / v / 4
    integ = make_integrator("newmark", M, C, K, dt)
    lay = Layout(n_el + 1, h_el, 1)  # one element per "bay": nodes at the element ends
    x0 = 30.0 + lay.x0_m
    integ.initialize(np.zeros(M.shape[0]), np.zeros(M.shape[0]), np.zeros(M.shape[0]))
    peak = 0.0
    n = int(80.0 / (v * dt))
    for i in range(1, n + 1):
        x = x0 + v * i * dt
        pts = RailPoints(lay, beam.rail_dofs, 0.0, [x], [0])
        F = np.zeros(M.shape[0])
        pts.add_forces(F, np.array([-1e5]))
        integ.step(F)
        if i > n // 2:  # steady state: the start transient has decayed/left
            peak = max(peak, -np.min(integ.u[0::2]))
    return peak


def test_fryba_dynamic_amplification_vs_speed():
    # Steady-state peak deflection ratio (dynamic / static) for a constant moving load on a damped Winkler beam,
    # against the closed-form Fourier solution, at 0.5, 0.9, 1.0 and 1.2 of the critical speed with 10 % of
    # critical foundation damping. Tolerance 3 %: FE dispersion (0.15 m cubic elements, ~14 per wavelength at
    # v_cr) and the finite beam; the amplification itself spans 1.15 to 2.6, so the test discriminates.
    xi = np.linspace(-6, 6, 481)
    w_static = moving_load_steady_state([0.0], 1e5, EI, M_RAIL, K_F, 0.0, 1e-3)[0]
    for alpha in (0.5, 0.9, 1.0, 1.2):
        c = 0.1 * 2 * np.sqrt(K_F * M_RAIL)
        ref = moving_load_steady_state(xi, 1e5, EI, M_RAIL, K_F, c, alpha * (4 * K_F * EI / M_RAIL**2) ** 0.25)
        fe = _fe_moving_load(alpha, 0.1)
        assert abs(fe / w_static - ref.max() / w_static) < 0.03 * ref.max() / w_static, alpha


def _pulse_response(n_sleepers, ends, x_pulse, overrides=(), T=0.05, dt=5e-5):
    s = scene(sleepers=(n_sleepers,), overrides=[f"track.ends.type={ends}", *UNDAMPED, *overrides])
    tr = TrackParticipant(s.cfg.track, ["lumped"] * n_sleepers, [0], dt, s.cfg.integrator)
    tr.set_inputs({"contact_x_m": [x_pulse], "contact_force_N": [[0, 0, 0]]})
    tr.initialize()
    out = []
    for i in range(int(T / dt)):
        t = i * dt
        f = -1e5 * np.sin(np.pi * t / 5e-4) ** 2 if t < 5e-4 else 0.0
        tr.set_inputs({"contact_force_N": [[0, 0, f]]})
        tr.advance(dt)
        out.append(tr.get_outputs()["rail_z_m"][0])
    return np.array(out)


def test_absorbing_rail_end_reflection():
    # A 0.5 ms hammer pulse 3 m in front of the absorbing zone of an UNDAMPED track (so only the end can absorb).
    # Reference: the same point on a track so long that nothing returns within 50 ms. Reflected energy
    # = |short - reference|^2 / |reference|^2. The free end reflects ~3 %; the absorbing end must stay below
    # 0.1 % (measured 0.024 %) and at least 20x below the free end.
    ref = _pulse_response(400, "free", 120.0)
    xp = 0.3 + 12 * 0.6 + 3.0
    absorbing = _pulse_response(54, "absorbing", xp)
    free = _pulse_response(54, "free", xp)
    r_abs = np.sum((absorbing - ref) ** 2) / np.sum(ref**2)
    r_free = np.sum((free - ref) ** 2) / np.sum(ref**2)
    assert r_abs < 1e-3
    assert r_free > 20 * r_abs


def test_energy_undamped_conserved_damped_decays():
    # Newmark average acceleration on the undamped track with free ends: energy after release is constant to
    # 1e-9 relative (round-off of 2600 DOFs). With the default damping the energy only decreases.
    for overrides, conserve in ((UNDAMPED, True), ((), False)):
        s = scene(sleepers=(40,), overrides=["track.ends.type=free", "integrator.method=newmark", *overrides])
        tr = TrackParticipant(s.cfg.track, ["lumped"] * 40, [0], 1e-4, s.cfg.integrator)
        tr.set_inputs({"contact_x_m": [12.0], "contact_force_N": [[0, 0, -1e5]]})
        tr.initialize()  # static deflection under the load ...
        tr.set_inputs({"contact_force_N": [[0, 0, 0.0]]})  # ... then released: free vibration
        tr.advance(1e-4)
        e = []
        for _ in range(400):
            tr.advance(1e-4)
            e.append(tr.energy_J())
        e = np.array(e)
        if conserve:
            assert np.abs(e / e[0] - 1).max() < 1e-9
        else:
            assert np.all(np.diff(e) <= 1e-9 * e[0]) and e[-1] < 0.2 * e[0]


def test_start_from_static_equilibrium():
    # Initialised with the static solution under the loads at t=0: the first steps carry no drop-on
    # transient. Rail acceleration at the load stays below 0.5 m/s^2 over the first 20 steps at 1 km/h
    # (quasi-static), whereas releasing the same load from an undeflected rail gives > 50 m/s^2.
    s = scene(sleepers=(60,), speed_kmh=1.0)
    tr = TrackParticipant(s.cfg.track, ["lumped"] * 60, [0], 1e-4, s.cfg.integrator)
    tr.set_inputs({"contact_x_m": [18.0], "contact_force_N": [[0, 0, -7e4]]})
    tr.initialize()
    acc = []
    V = tr.integrators["vertical"]
    pts = RailPoints(tr.layout, tr.vertical.rail_dofs, tr.vertical.phi, [18.0], [0])
    for _ in range(20):
        tr.advance(1e-4)
        acc.append(abs(pts.bending(V.a)[0]))
    assert max(acc) < 0.5
    V.initialize(np.zeros_like(V.u), np.zeros_like(V.u), V.F)  # the same load on an undeflected track
    assert abs(pts.bending(V.a)[0]) > 50.0
