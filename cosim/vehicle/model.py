"""Equations of motion of the 38-DOF coach: suspension + gravity + wheel-rail contact forces.

Wheel arrays have shape (4, 2): wheelset (0 = leading) x side (0 = left, 1 = right).
Rail quantities are the rail's displacement at the contact point (from the track)
PLUS the irregularity there.  Contact on wheel ``(j, s)`` with side sign
``s = +1`` (left) / ``-1`` (right), relative offset ``y_rel = y_w - y_rail`` and
``yl = s y_rel`` (toward the wheel's own flange):

* rolling radius ``r = r0 + dr(yl)``, contact angle ``delta(yl)`` (geometry object);
* vertical interpenetration ``dz = z_rail - (z_w + s a phi_w - dr)``, normal
  compression ``dz cos(delta)``, Hertz ``N = (compression / G)^1.5`` (0 if < 0);
* normal on the wheel ``n = (0, -s sin delta, cos delta)``, lateral tangent
  ``t = (0, cos delta, s sin delta)``;
* creepages ``xi_x = [V (1 - r / r0) - s a psi_w' - r beta_w'] / V``,
  ``xi_y = (y_w' + r phi_w' - V psi_w - y_rail') cos(delta) / V``,
  ``xi_sp = (psi_w' cos(delta) - s (V / r0) sin(delta)) / V``;
* Kalker: ``F1 = -f11 xi_x``, ``F2 = -f22 xi_y - f23 xi_sp``, ``Mz = f23 xi_y - f33 xi_sp``
  with coefficients scaled from the static load as ``(N/N0)^(2/3, 2/3, 1, 4/3)``,
  then Shen-Hedrick-Elkins saturation.
"""

from __future__ import annotations

import numpy as np

from . import assembly as asm
from .contact import hertz_compression, hertz_ellipse, kalker_coefficients, shen_hedrick_elkins
from .geometry import ConicalGeometry
from .params import GRAVITY_M_S2, VehicleParams

SIDE = np.array([1.0, -1.0])


class VehicleModel:
    """Force model of the coach (no time integration; see :mod:`cosim.vehicle.dynamics`).

    Parameters
    ----------
    params : VehicleParams
    speed_m_s : float
        Constant running speed, m/s (> 0).
    irregularity : cosim.irregularity.Irregularity or None
        Track irregularity; ``None`` = perfect track.
    geometry : ConicalGeometry or TableGeometry, optional
        Contact geometry; default the conical model from ``params``.
    saturation : bool
        Apply Shen-Hedrick-Elkins saturation (default True).
    x_lead0_m : float
        Track position of the leading wheelset at ``t = 0``, m.
    """

    def __init__(self, params: VehicleParams, speed_m_s: float, irregularity=None, geometry=None,
                 saturation: bool = True, x_lead0_m: float = 0.0):
        if not speed_m_s > 0:
            raise ValueError(f"speed_m_s = {speed_m_s}: expected > 0")
        p = self.p = params
        self.speed_m_s = float(speed_m_s)
        self.irregularity = irregularity
        self.geometry = geometry or ConicalGeometry(p.conicity, p.contact_angle_rad, p.contact_angle_slope_rad_m,
                                                    p.flange_gap_m, p.flange_stiffness_N_m)
        self.saturation = saturation
        self.x_lead0_m = float(x_lead0_m)
        m, self.K, self.C = asm.assemble(p)
        self.mass = np.diag(m).copy()
        self.minv = 1.0 / self.mass
        self.f_static = asm.gravity_vector(p, GRAVITY_M_S2) + self._preload()
        self.ry = SIDE * p.half_contact_distance_m
        self.n0 = p.static_wheel_load_N
        a, b = hertz_ellipse(self.n0, p.wheel_radius_m, p.wheel_transverse_radius_m, p.rail_crown_radius_m,
                             p.young_modulus_Pa, p.poisson_ratio)
        self.ellipse_m = (a, b)
        g_shear = p.young_modulus_Pa / (2 * (1 + p.poisson_ratio))
        self.kalker0 = kalker_coefficients(self.n0, a, b, g_shear, p.kalker_poisson_ratio)
        self.x_offsets_m = asm.wheelset_x_m(p) - asm.wheelset_x_m(p)[0]
        self.ws_idx = np.array(asm.WHEELSETS)
        self.rail_scale = 1.0  #: factor on rail position + irregularity (continuation in statics)

    # ------------------------------------------------------------- statics
    def _preload(self) -> np.ndarray:
        """Generalised forces of the static spring preloads (weight carried by the springs)."""
        p = self.p
        g = GRAVITY_M_S2
        f = np.zeros(asm.N_DOF)
        sec = p.carbody_mass_kg * g / 4
        pri = (p.carbody_mass_kg + 2 * p.bogie_mass_kg) * g / 8
        for label, row, _, _ in asm.suspension_elements(p):
            if label.startswith("secondary") and label.endswith("z"):
                f += sec * row      # pushes the car body (A) up, the bogie down
            elif label.startswith("primary") and label.endswith("z"):
                f -= pri * row      # pushes the wheelset (A) down, the bogie up
        return f

    def nominal_state(self) -> np.ndarray:
        """State with every body lowered by the static Hertz compression (equilibrium on a rigid, perfect track)."""
        q = np.zeros(asm.N_DOF)
        cos0 = np.cos(self.p.contact_angle_rad)
        d0 = float(hertz_compression(self.n0 / cos0, self.p.hertz_G_m_N23)) / cos0
        q[[2, 8, 14]] = -d0
        q[self.ws_idx + 1] = -d0
        return q

    # ---------------------------------------------------------- kinematics
    def contact_x_m(self, t_s: float) -> np.ndarray:
        """Track position of each wheelset's contact points at time ``t_s``, shape (4,)."""
        return self.x_lead0_m + self.speed_m_s * t_s + self.x_offsets_m

    def rail_state(self, t_s: float, rail: dict):
        """Rail vertical, lateral position and lateral velocity incl. irregularity, each (4, 2)."""
        zr = rail["rail_z_m"].reshape(4, 2)
        yr = rail["rail_y_m"].reshape(4, 2)
        vyr = rail["rail_vy_m_s"].reshape(4, 2)
        if self.irregularity is not None:
            zi, yi, _, dyi = self.irregularity.rails_at_wheels(self.contact_x_m(t_s))
            zr, yr, vyr = zr + zi, yr + yi, vyr + self.speed_m_s * dyi
        if self.rail_scale != 1.0:
            zr, yr = zr * self.rail_scale, yr * self.rail_scale
        return zr, yr, vyr

    # --------------------------------------------------------------- forces
    def forces(self, q: np.ndarray, v: np.ndarray, t_s: float, rail: dict):
        """Generalised forces (38,) and a dict of per-wheel contact quantities."""
        p = self.p
        gen = self.f_static - self.K @ q - self.C @ v
        zr, yr, vyr = self.rail_state(t_s, rail)
        c = self.contact(q[18:].reshape(4, 5), v[18:].reshape(4, 5), zr, yr, vyr)
        fx, fy, fz, mz = c["fx"], c["fy"], c["fz"], c["mz"]
        r = p.wheel_radius_m + c["dr"]
        ws = np.stack([fy.sum(1), fz.sum(1), (self.ry * fz + r * fy).sum(1), (-r * fx).sum(1),
                       (-self.ry * fx + mz).sum(1)], axis=1)
        gen[18:] += ws.ravel()
        return gen, c

    def contact(self, w, wd, zr, yr, vyr) -> dict:
        """Contact forces on the wheels (global axes) from wheelset states ``w``, ``wd`` (4, 5)."""
        p, vel, s = self.p, self.speed_m_s, SIDE
        y_rel = w[:, :1] - yr
        dr, delta, flange = self.geometry.evaluate(s * y_rel)
        cd, sd = np.cos(delta), np.sin(delta)
        r = p.wheel_radius_m + dr
        dz = zr - (w[:, 1:2] + self.ry * w[:, 2:3] - dr)
        comp = np.maximum(dz * cd, 0.0)
        nrm = (comp / p.hertz_G_m_N23) ** 1.5
        xi_x = (vel * (1 - r / p.wheel_radius_m) - self.ry * wd[:, 4:5] - r * wd[:, 3:4]) / vel
        xi_y = (wd[:, :1] + r * wd[:, 2:3] - vel * w[:, 4:5] - vyr) * cd / vel
        xi_sp = (wd[:, 4:5] * cd - s * (vel / p.wheel_radius_m) * sd) / vel
        ratio = nrm / self.n0
        r23 = np.cbrt(ratio) ** 2
        f11, f22, f23, f33 = self.kalker0
        f1 = -f11 * r23 * xi_x
        f2 = -f22 * r23 * xi_y - f23 * ratio * xi_sp
        mz = f23 * ratio * xi_y - f33 * ratio * r23 * xi_sp
        if self.saturation:
            f1, f2, mz = shen_hedrick_elkins(f1, f2, mz, nrm, p.friction_coefficient)
        fy = -s * nrm * sd + f2 * cd + s * flange
        fz = nrm * cd + s * f2 * sd
        return {"normal": nrm, "fx": f1, "fy": fy, "fz": fz, "mz": mz * cd, "f_lat": f2, "dr": dr,
                "delta": delta, "y_rel": y_rel}
