"""Static verification of the rail elements and the discretely supported track."""

import numpy as np
import scipy.sparse.linalg as spla

from cosim.models.track.assembly import build_vertical, rail_sections
from cosim.models.track.beam import BeamSection, element_matrices
from cosim.models.track.interp import RailPoints
from cosim.models.track.layout import Layout
from helpers import scene
from reference.winkler import WinklerBeam, hetenyi_deflection, hetenyi_moment

EI, M_RAIL = 2.059e11 * 3.217e-5, 60.64


def test_timoshenko_cantilever_tip_is_exact():
    # The interdependent interpolation is exact for a static Timoshenko beam: one element must give
    # P L^3 / 3EI + P L / kGA to round-off (tolerance 1e-9 relative).
    sec = BeamSection(EI, M_RAIL, 0.0, kGA_N=0.5329 * 7.9e10 * 7.745e-3)
    L, P = 0.5, 1e4
    K, _ = element_matrices(sec, L)
    u = np.linalg.solve(K[2:, 2:], [P, 0.0])
    exact = P * L**3 / (3 * EI) + P * L / sec.kGA_N
    assert abs(u[0] - exact) < 1e-9 * exact


def _winkler_static(k, n_el=400, h=0.15, P=1e5):
    beam = WinklerBeam(BeamSection(EI, M_RAIL), k, 0.0, n_el, h)
    _, _, K = beam.matrices()
    F = np.zeros(K.shape[0])
    mid = n_el // 2
    F[2 * mid] = P
    u = spla.spsolve(K.tocsc(), F)
    x = h * (np.arange(n_el + 1) - mid)
    return beam, u, x


def test_hetenyi_deflection_and_moment():
    # 60 m beam (beta*L ~ 80): the ends do not matter. FE with 0.15 m cubic elements: deflection within 0.1 %,
    # moment (from element curvature, one order lower) within 1 % of Hetenyi's closed form.
    k, P = 1.0e8, 1e5
    beam, u, x = _winkler_static(k, P=P)
    w = u[0::2]
    near = np.abs(x) < 4.0
    ref = hetenyi_deflection(x[near], P, EI, k)
    assert np.max(np.abs(w[near] - ref)) < 1e-3 * ref.max()
    # bending moment under the load = end moment of the element left of it, from element equilibrium
    # (beam plus its share of foundation): [V1, M1, V2, M2] = (K_beam + k int N^T N) u_e; hogging sign.
    mid = len(x) // 2
    K, _ = element_matrices(beam.section, 0.15)
    _, Nf = element_matrices(BeamSection(EI, 1.0), 0.15)
    ue = u[2 * (mid - 1):2 * (mid - 1) + 4]
    M_fe = -((K + k * Nf) @ ue)[3]
    M_ref = hetenyi_moment(0.0, P, EI, k)
    assert abs(M_fe - M_ref) < 0.01 * M_ref


def test_discrete_support_vs_smeared_equivalent():
    # Track with near-rigid sleepers/ballast/subgrade so the pad is the only compliance: discrete
    # springs kz every a = 0.6 m against a Winkler beam with k = kz / a. For beta*a = 0.84 discrete support
    # theory gives a few % difference under a load over a sleeper (stiffer) and mid-bay (softer); the
    # deflection under the load must agree within 5 %, and the ordering seat < smeared < mid-bay must hold.
    stiff = ["track.ballast.kz_N_m=1e13", "track.subgrade.kz_N_m=1e13", "track.sleeper.lateral_k_N_m=1e13"]
    s = scene(sleepers=(200,), overrides=stiff)
    lay = Layout(200, 0.6, 4)
    V = build_vertical(lay, s.cfg.track, ["lumped"] * 200)
    kz = s.cfg.track.fastener.kz_N_m
    w_smeared = hetenyi_deflection(0.0, 1e5, EI, kz / 0.6)
    out = {}
    for name, x in (("seat", lay.seat_x_m[100]), ("mid", lay.seat_x_m[100] + 0.3)):
        pts = RailPoints(lay, V.rail_dofs, V.phi, [x], [0])
        F = np.zeros(V.n_dofs)
        pts.add_forces(F, np.array([-1e5]))
        u = spla.spsolve(V.K.tocsc(), F)
        out[name] = -pts.bending(u)[0]
    assert abs(out["seat"] - w_smeared) < 0.05 * w_smeared
    assert abs(out["mid"] - w_smeared) < 0.05 * w_smeared
    assert out["seat"] < w_smeared < out["mid"]


def test_rail_sections_switch_theory():
    s = scene(overrides=["track.rail.model=timoshenko"])
    v, lat = rail_sections(s.cfg.track.rail)
    assert np.isfinite(v.kGA_N) and v.rho_I_kg_m > 0
    assert v.EI_Nm2 == s.cfg.track.rail.E_Pa * s.cfg.track.rail.Iy_m4
    assert lat.EI_Nm2 == s.cfg.track.rail.E_Pa * s.cfg.track.rail.Iz_m4
