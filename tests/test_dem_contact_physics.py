"""Contact law of the Debian LIGGGHTS build, driven through the real DEM worker.

A sphere dropped on a plane (restitution, Hertz contact duration) and a
non-rotating sphere on a tilted-gravity plane (Coulomb stick/slide).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.models.dem.client import DemClient

pytestmark = pytest.mark.liggghts

E_PA, NU, RHO, R_M = 5.0e7, 0.25, 2600.0, 0.02


def _box(friction, restitution, rolling="off", dt=1e-6):
    return [
        "atom_style granular", "atom_modify map array", "boundary p p f", "newton off",
        "communicate single vel yes", "units si",
        "region domain block -0.5 0.5 -0.5 0.5 -0.05 0.5 units box", "create_box 2 domain",
        "neighbor 0.002 bin", "neigh_modify delay 0",
        f"fix m1 all property/global youngsModulus peratomtype {E_PA} {E_PA}",
        f"fix m2 all property/global poissonsRatio peratomtype {NU} {NU}",
        "fix m3 all property/global coefficientRestitution peratomtypepair 2 " + f"{restitution} " * 4,
        "fix m4 all property/global coefficientFriction peratomtypepair 2 " + f"{friction} " * 4,
        "fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0 0 0 0",
        f"pair_style gran model hertz tangential history rolling_friction {rolling}", "pair_coeff * *",
        f"timestep {dt}",
        f"fix wall all wall/gran model hertz tangential history rolling_friction {rolling} "
        "primitive type 2 zplane 0.0",
        f"create_atoms 1 single 0 0 {R_M * 1.0005} units box",
        f"set atom 1 diameter {2 * R_M} density {RHO}",
    ]


@pytest.fixture
def worker(tmp_path):
    c = DemClient(tmp_path, timeout_s=60)
    yield c
    c.close()


@pytest.mark.parametrize("e, rel_duration", [(0.7, 0.08), (0.99, 0.015)])
def test_drop_restitution_and_hertz_duration(worker, e, rel_duration):
    v0 = 0.5
    worker.request("commands", {"lines": _box(0.5, e) + ["fix integr all nve/sphere",
                                                          f"velocity all set 0 0 {-v0} units box"]})
    z, vz, t, dt, chunk = [], [], [], 1e-6, 10
    for k in range(400):
        _, a = worker.request("atoms")
        z.append(a["x"][0, 2])
        vz.append(a["v"][0, 2])
        t.append(k * chunk * dt)
        worker.request("commands", {"lines": [f"run {chunk} pre {'yes' if k == 0 else 'no'} post no"]})
    z, vz, t = map(np.array, (z, vz, t))
    contact = z < R_M
    idx = np.flatnonzero(contact)
    assert len(idx) > 5 and idx[-1] < len(z) - 1, "the sphere must touch and leave within the window"
    # contact duration vs Hertz's elastic value 2.87 (m^2 / (R E*^2 v))^(1/5) for sphere-on-plane.
    # Tolerance: 8 % at e = 0.7, where viscous damping lengthens the contact by a few percent
    # (Antypov & Elliott 2011); 1.5 % at e = 0.99 (nearly elastic). Sampling: 1e-5 s of ~3e-3 s.
    m = RHO * 4 / 3 * math.pi * R_M**3
    e_star = E_PA / (2 * (1 - NU**2))
    t_hertz = 2.87 * (m**2 / (R_M * e_star**2 * v0)) ** 0.2
    t_contact = (idx[-1] - idx[0] + 1) * chunk * dt
    assert t_contact == pytest.approx(t_hertz, rel=rel_duration)
    # restitution: rebound / impact speed (no gravity, so both are exact contact quantities).
    # Tolerance 1 %: the velocity is sampled up to 10 steps after separation (no force there).
    v_out = vz[idx[-1] + 1]
    assert v_out / v0 == pytest.approx(e, rel=0.01)


@pytest.mark.parametrize("angle_deg", [20.0, 35.0])
def test_non_rotating_sphere_on_incline_follows_coulomb(worker, angle_deg):
    """A sphere integrated by ``fix nve`` (no rotation: a sliding block) under tilted gravity."""
    mu, g, dt = 0.5, 9.81, 5e-6
    th = math.radians(angle_deg)
    lines = _box(mu, 0.3, dt=dt) + [
        f"fix gravi all gravity {g} vector {math.sin(th)} 0 {-math.cos(th)}",
        "fix integr all nve",
    ]
    worker.request("commands", {"lines": lines + ["run 20000 pre yes post no"]})  # settle the normal overlap
    _, a0 = worker.request("atoms")
    t_run = 0.2
    worker.request("commands", {"lines": [f"run {round(t_run / dt)} pre no post no"]})
    _, a1 = worker.request("atoms")
    dx = a1["x"][0, 0] - a0["x"][0, 0]
    if math.tan(th) < mu:
        # sticking: only the elastic tangential spring creeps; < 0.1 mm against 30 mm if it slid
        assert abs(dx) < 1e-4
    else:
        # sliding: a = g (sin - mu cos). Velocity Verlet is exact for a constant acceleration;
        # tolerance 1e-3 allows for the tangential spring's transient at the slip onset.
        a = g * (math.sin(th) - mu * math.cos(th))
        v_start = a0["v"][0, 0]
        assert dx == pytest.approx(v_start * t_run + 0.5 * a * t_run**2, rel=1e-3)
        assert a1["v"][0, 0] - v_start == pytest.approx(a * t_run, rel=1e-3)
