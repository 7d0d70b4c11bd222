"""Two-node beam elements for rail bending: Euler–Bernoulli and Timoshenko.

One formulation serves both. The interdependent interpolation of Friedman &
Kosmatka (Comput. Struct. 47, 1993) with shear parameter
``phi = 12 EI / (kappa G A L^2)`` is exact for a static Timoshenko beam and
reduces to the Hermite cubic (Euler–Bernoulli) for ``phi = 0``. Element DOFs
are ``(w1, t1, w2, t2)``: deflection and cross-section rotation (equal to the
slope ``dw/dx`` when ``phi = 0``). Mass and stiffness matrices are integrated
with 4-point Gauss quadrature, which is exact for these polynomial orders.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)
_XI = 0.5 * (_GAUSS_X + 1.0)  # points on [0, 1]
_WXI = 0.5 * _GAUSS_W


@dataclass(frozen=True)
class BeamSection:
    """Bending properties of one rail in one plane.

    Attributes
    ----------
    EI_Nm2 : float
        Bending stiffness.
    mass_kg_m : float
        Mass per unit length.
    rho_I_kg_m : float
        Rotary inertia per unit length (rho * I); 0 for Euler–Bernoulli.
    kGA_N : float
        Shear stiffness kappa*G*A; ``inf`` gives Euler–Bernoulli.
    """

    EI_Nm2: float
    mass_kg_m: float
    rho_I_kg_m: float = 0.0
    kGA_N: float = float("inf")

    def phi(self, length_m: float) -> float:
        """Shear parameter 12 EI / (kGA L^2) of an element of this length."""
        return 0.0 if np.isinf(self.kGA_N) else 12.0 * self.EI_Nm2 / (self.kGA_N * length_m**2)


def shape_w(xi: np.ndarray, length_m: float, phi: float) -> np.ndarray:
    """Deflection shape functions at local coordinates ``xi`` in [0, 1].

    Returns
    -------
    ndarray, shape (len(xi), 4)
    """
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    powers = np.power.outer(xi, np.arange(4.0))  # 1, xi, xi^2, xi^3
    return powers @ _w_coefficients(length_m, phi)


def _w_coefficients(L: float, phi: float) -> np.ndarray:
    """Polynomial coefficients (rows: 1, xi, xi^2, xi^3) of the four deflection shape functions."""
    c = 1.0 / (1.0 + phi)
    return c * np.array([
        [1 + phi, 0.0, 0.0, 0.0],
        [-phi, L * (1 + phi / 2), phi, -L * phi / 2],
        [-3.0, -L * (2 + phi / 2), 3.0, -L * (1 - phi / 2)],
        [2.0, L, -2.0, L],
    ])


def _shape_w_dx(xi, L, phi):
    c = 1.0 / (1.0 + phi)
    x2 = xi**2
    return (c / L) * np.stack(
        [
            6 * x2 - 6 * xi - phi,
            L * (3 * x2 - (4 + phi) * xi + 1 + phi / 2),
            -(6 * x2 - 6 * xi - phi),
            L * (3 * x2 - (2 - phi) * xi - phi / 2),
        ],
        axis=-1,
    )


def _shape_t(xi, L, phi):
    c = 1.0 / (1.0 + phi)
    return c * np.stack(
        [
            6 / L * (xi**2 - xi),
            3 * xi**2 - (4 + phi) * xi + 1 + phi,
            -6 / L * (xi**2 - xi),
            3 * xi**2 - (2 - phi) * xi,
        ],
        axis=-1,
    )


def _shape_t_dx(xi, L, phi):
    c = 1.0 / (1.0 + phi)
    return (c / L) * np.stack(
        [6 / L * (2 * xi - 1), 6 * xi - (4 + phi), -6 / L * (2 * xi - 1), 6 * xi - (2 - phi)], axis=-1
    )


def element_matrices(section: BeamSection, length_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Consistent stiffness and mass matrices (4x4) of one element.

    Returns
    -------
    K, M : ndarray
        Stiffness (N/m, N, N m per DOF pair) and mass matrices.
    """
    L, phi = length_m, section.phi(length_m)
    Nw, Nt = shape_w(_XI, L, phi), _shape_t(_XI, L, phi)
    dNt = _shape_t_dx(_XI, L, phi)
    gamma = _shape_w_dx(_XI, L, phi) - Nt  # shear strain operator
    wq = _WXI * L
    K = np.einsum("q,qi,qj->ij", wq * section.EI_Nm2, dNt, dNt)
    if phi > 0:
        K += np.einsum("q,qi,qj->ij", wq * section.kGA_N, gamma, gamma)
    M = np.einsum("q,qi,qj->ij", wq * section.mass_kg_m, Nw, Nw)
    M += np.einsum("q,qi,qj->ij", wq * section.rho_I_kg_m, Nt, Nt)
    return K, M


def lumped_mass(section: BeamSection, length_m: float) -> np.ndarray:
    """HRZ-lumped diagonal mass of one element (for explicit integration)."""
    _, M = element_matrices(section, length_m)
    d = np.diag(M).copy()
    total = section.mass_kg_m * length_m
    scale = total / (d[0] + d[2])
    return np.diag(d * scale)


def bar_matrices(stiffness_N: float, inertia_per_m: float, length_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Linear two-node element for axial or torsional motion.

    Parameters
    ----------
    stiffness_N : float
        EA (N) for axial or GJ (N m^2) for torsion.
    inertia_per_m : float
        Mass per length (kg/m) or torsional inertia per length (kg m).
    length_m : float
        Element length.
    """
    k = stiffness_N / length_m * np.array([[1.0, -1.0], [-1.0, 1.0]])
    m = inertia_per_m * length_m / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    return k, m
