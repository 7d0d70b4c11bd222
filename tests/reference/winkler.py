"""Reference solution: a rail on a continuous (Winkler) viscoelastic foundation, from the same beam elements.

Used as the smeared counterpart of the discretely supported track, and to
verify the beam elements and integrators against closed-form solutions
(Hetényi's static beam on elastic foundation, Frýba's moving load).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from cosim.models.track.beam import BeamSection, element_matrices
from cosim.models.track.builder import SparseBuilder


@dataclass
class WinklerBeam:
    """Uniform beam on a continuous foundation ``k`` (N/m^2) with damping ``c`` (N s/m^2).

    Nodes are ``x = x0_m + i * element_m``; DOFs are ``(w_i, rotation_i)``.
    Ends get graded mass-proportional damping over ``sponge_m`` (0 = none).
    """

    section: BeamSection
    k_N_m2: float
    c_Ns_m2: float
    n_elements: int
    element_m: float
    x0_m: float = 0.0
    sponge_m: float = 0.0
    sponge_alpha_1_s: float = 0.0

    def matrices(self) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix]:
        """Consistent M, C, K (foundation terms consistent as well)."""
        n = 2 * (self.n_elements + 1)
        b = SparseBuilder(n)
        Kb, Mb = element_matrices(self.section, self.element_m)
        found = BeamSection(self.section.EI_Nm2, 1.0, 0.0, self.section.kGA_N)
        _, Nf = element_matrices(found, self.element_m)  # int N^T N dx
        e = np.arange(self.n_elements)
        dofs = np.column_stack([2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3])
        b.add("K", dofs, Kb + self.k_N_m2 * Nf)
        b.add("M", dofs, Mb)
        b.add("C", dofs, self.c_Ns_m2 * Nf)
        if self.sponge_m > 0:
            x = self.x0_m + self.element_m * np.arange(self.n_elements + 1)
            d = np.minimum(x - x[0], x[-1] - x)
            alpha = self.sponge_alpha_1_s * np.clip(1 - d / self.sponge_m, 0, 1) ** 2
            b.diagonal("C", 2 * np.arange(self.n_elements + 1), alpha * self.section.mass_kg_m * self.element_m)
        return b.build("M"), b.build("C"), b.build("K")

    @property
    def rail_dofs(self) -> np.ndarray:
        """DOF indices shaped (1, n_nodes, 2) like a track subsystem's rail_dofs."""
        i = np.arange(self.n_elements + 1)
        return np.column_stack([2 * i, 2 * i + 1])[None]


def hetenyi_deflection(x_m, P_N: float, EI_Nm2: float, k_N_m2: float) -> np.ndarray:
    """Static deflection (positive in the load direction) of an infinite Winkler beam."""
    beta = (k_N_m2 / (4 * EI_Nm2)) ** 0.25
    bx = beta * np.abs(np.asarray(x_m, dtype=float))
    return P_N * beta / (2 * k_N_m2) * np.exp(-bx) * (np.cos(bx) + np.sin(bx))


def hetenyi_moment(x_m, P_N: float, EI_Nm2: float, k_N_m2: float) -> np.ndarray:
    """Static bending moment of an infinite Winkler beam (sagging +)."""
    beta = (k_N_m2 / (4 * EI_Nm2)) ** 0.25
    bx = beta * np.abs(np.asarray(x_m, dtype=float))
    return P_N / (4 * beta) * np.exp(-bx) * (np.cos(bx) - np.sin(bx))


def moving_load_steady_state(xi_m, P_N, EI_Nm2, m_kg_m, k_N_m2, c_Ns_m2, v_m_s, n_k: int = 2**18):
    """Steady-state deflection under a constant load moving at ``v`` (Frýba), in the moving frame.

    Evaluated by direct numerical inverse Fourier transform of
    ``P / (EI q^4 - m v^2 q^2 + i c v q + k)`` (deflection positive in the load
    direction; ``xi`` > 0 ahead of the load).
    """
    beta = (k_N_m2 / (4 * EI_Nm2)) ** 0.25
    q = np.linspace(-60 * beta, 60 * beta, n_k)
    dq = q[1] - q[0]
    H = P_N / (EI_Nm2 * q**4 - m_kg_m * v_m_s**2 * q**2 - 1j * c_Ns_m2 * v_m_s * q + k_N_m2)
    xi = np.atleast_1d(np.asarray(xi_m, dtype=float))
    w = np.array([np.sum(H * np.exp(1j * q * x)).real * dq / (2 * np.pi) for x in xi])
    return w
