"""The ballast particle-mass block coupling module (paper §2.3, Fig. 4, Eq. 4).

Zhai's shear spring-dampers between adjacent ballast blocks now join the
lumped blocks next to the DEM sleeper to the DEM bed. The bed is cut into
equal-mass particle groups across the track; each group belongs to the side
(left/right rail) its centroid lies on and shares that side's two shear
springs (to the previous and the next block) with the other groups of the side.
Per group, Eq. (4) turns the relative vertical (shear) motion between the
group centroid and each neighbouring block into a force on the group's
boundary particles: ``F_s = -(beta_3s c_w u_s' + k_w u_s) / n_side`` summed over
the two neighbours (``D_b^2 K_s = k_w / n_side``). The blocks receive the
opposite forces (Newton's third law).

The normal part of Eq. (4) acts along the track (x, the normal of the
faces toward the neighbouring blocks). Zhai's blocks have no longitudinal
degree of freedom, so it holds each group's centroid to its seated x
through the viscoelastic artificial boundary of the ballast continuum
(Deeks & Randolph; Liu & Lu): per unit area ``K_n = alpha_n G / R``,
``C_n = rho c_p``, over the group's share ``A_g`` of the bed's cross-section
(``D_b^2 K_n = alpha_n G A_g / R``). The reaction goes to the ground (the
blocks have no x DOF to take it).

Explicit: forces computed from the state at the end of a step act during the
next step, as in the paper's Fig. 4.
"""

from __future__ import annotations

import numpy as np

from ..core.participant import Participant
from ..models.dem.boundary import BETA_3P, BETA_3S, eq4_group_force


class BlockLink(Participant):
    """Stateless force law between DEM particle groups and the neighbouring lumped blocks.

    Parameters
    ----------
    n_groups : int
        Number of particle groups.
    shear_k_N_m, shear_c_Ns_m : float
        Zhai's block-to-block shear stiffness and damping (``track.ballast``).
    d_b_m : float
        Boundary particle size ``D_b`` of Eq. (4).
    beta_3s : float
        Damping correction of Eq. (4) (paper: 1.18).
    normal_k_N_m, normal_c_Ns_m : float
        Normal (longitudinal) boundary stiffness and damping per group, ``D_b^2 K_n`` and ``D_b^2 C_n``
        (0: no normal part).
    beta_3p : float
        Normal damping correction of Eq. (4) (paper: 1.14).
    """

    input_names = ("group_centroid_m", "group_velocity_m_s", "block_z_m", "block_vz_m_s", "group_displacement_m")
    output_names = ("boundary_force_N", "block_force_N")

    def __init__(self, n_groups: int, shear_k_N_m: float, shear_c_Ns_m: float, d_b_m: float,
                 beta_3s: float = BETA_3S, name: str = "blocks", normal_k_N_m: float = 0.0,
                 normal_c_Ns_m: float = 0.0, beta_3p: float = BETA_3P):
        super().__init__(name)
        self.n_groups = n_groups
        self.kw, self.cw, self.d_b, self.beta = shear_k_N_m, shear_c_Ns_m, d_b_m, beta_3s
        self.kn, self.cn, self.beta_p = normal_k_N_m, normal_c_Ns_m, beta_3p
        self._in: dict[str, np.ndarray] = {}
        self._c0 = None
        self._zb0 = None

    def _set_inputs(self, inputs):
        for k, v in inputs.items():
            self._in[k] = np.array(v, dtype=float)
        if self._c0 is None and "group_centroid_m" in inputs:
            self._c0 = self._in["group_centroid_m"].copy()  # the seated bed: zero relative displacement
        if self._zb0 is None and "block_z_m" in inputs:
            self._zb0 = self._in["block_z_m"].copy()  # the blocks' static deflection: also zero

    def _advance(self, dt_s):
        pass  # forces follow from the inputs

    def _get_outputs(self):
        if self._c0 is None:
            return {"boundary_force_N": np.zeros((self.n_groups, 3)), "block_force_N": np.zeros((1, 2, 2))}
        c, v = self._in["group_centroid_m"], self._in["group_velocity_m_s"]
        zb = np.asarray(self._in["block_z_m"] - self._zb0).reshape(2, 2)  # (side, previous/next), from static
        vb = np.asarray(self._in["block_vz_m_s"]).reshape(2, 2)
        side = np.where(c[:, 1] >= 0.0, 0, 1)  # left rail side: y > 0
        n_side = np.bincount(side, minlength=2).clip(min=1)
        ks = self.kw / (n_side[side] * self.d_b**2)  # per group, so that D_b^2 K_s = k_w / n_side
        cs = self.cw / (n_side[side] * self.d_b**2)
        # the groups' own displacement (regrouping-proof, from the DEM) if given, else the centroid's
        u = self._in["group_displacement_m"] if "group_displacement_m" in self._in else c - self._c0
        dz = u[:, 2]
        group_f = np.zeros((len(c), 3))
        d2 = self.d_b**2
        group_f[:, 0] = eq4_group_force(u[:, 0], 0.0, v[:, 0], 0.0, self.kn / d2, 0.0,
                                        self.cn / d2, 0.0, self.d_b, beta_3p=self.beta_p)[:, 0]
        block_f = np.zeros((2, 2))
        for k in range(2):  # previous and next neighbour block
            f = eq4_group_force(0.0, dz - zb[side, k], 0.0, v[:, 2] - vb[side, k], 0.0, ks, 0.0, cs, self.d_b,
                                beta_3s=self.beta)[:, 1]
            group_f[:, 2] += f
            np.add.at(block_f[:, k], side, -f)
        return {"boundary_force_N": group_f, "block_force_N": block_f[None]}

    def _save_state(self):
        if self._c0 is None:
            return None
        return {"c0": self._c0.copy(), "zb0": self._zb0.copy()}  # the references (a resumed run keeps them)

    def _restore_state(self, state):
        if state is not None:
            self._c0, self._zb0 = np.asarray(state["c0"], float).copy(), np.asarray(state["zb0"], float).copy()


def artificial_boundary(shear_modulus_Pa: float, poisson: float, density_kg_m3: float, area_m2: float,
                        distance_m: float, alpha_n: float = 1.33) -> tuple[float, float]:
    """Normal spring and dashpot of a viscoelastic artificial boundary over ``area_m2``: (N/m, N s/m).

    ``k = alpha_n G A / R`` and ``c = rho c_p A`` with the P-wave speed of the continuum.
    """
    lam_2g = 2.0 * shear_modulus_Pa * (1.0 - poisson) / (1.0 - 2.0 * poisson)
    c_p = (lam_2g / density_kg_m3) ** 0.5
    return alpha_n * shear_modulus_Pa * area_m2 / distance_m, density_kg_m3 * c_p * area_m2
