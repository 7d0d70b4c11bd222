"""Wheel-rail contact mechanics: Hertz normal force, Kalker linear creep, Shen-Hedrick-Elkins.

Reference values (shared vehicle3d.json, ``kalker_creep``): the Hertz ellipse
semi-axes ``a`` (rolling direction) and ``b`` from the m(theta), n(theta)
table, Kalker's (1967) C_ij table against the semi-axis ratio and Poisson's
ratio, ``f11 = G ab C11``, ``f22 = G ab C22``, ``f23 = G (ab)^1.5 C23``,
``f33 = G (ab)^2 C33``.
"""

from __future__ import annotations

import numpy as np

_THETA_DEG = np.array([10, 20, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80, 85, 90], float)
_M = np.array([6.612, 3.778, 2.731, 2.397, 2.13, 1.926, 1.754, 1.611, 1.486, 1.378, 1.284, 1.202, 1.128,
               1.061, 1.0])
_N = np.array([0.319, 0.408, 0.493, 0.53, 0.567, 0.604, 0.641, 0.678, 0.717, 0.759, 0.802, 0.846, 0.893,
               0.944, 1.0])

# Kalker C_ij as a function of g = a/b (a <= b), then g = b/a (b < a); columns nu = 0, 0.25, 0.5
_NU = np.array([0.0, 0.25, 0.5])
_G1 = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0])
_T1 = {
    "C11": [[2.51, 2.59, 2.68, 2.78, 2.88, 2.98, 3.09, 3.19, 3.29, 3.40],
            [3.31, 3.37, 3.44, 3.53, 3.62, 3.72, 3.81, 3.91, 4.01, 4.12],
            [4.85, 4.81, 4.80, 4.82, 4.83, 4.91, 4.97, 5.05, 5.12, 5.20]],
    "C22": [[2.51, 2.59, 2.68, 2.78, 2.88, 2.98, 3.09, 3.19, 3.29, 3.40],
            [2.52, 2.63, 2.75, 2.88, 3.01, 3.14, 3.28, 3.41, 3.54, 3.67],
            [2.53, 2.66, 2.81, 2.98, 3.14, 3.31, 3.48, 3.65, 3.82, 3.98]],
    "C23": [[0.334, 0.483, 0.607, 0.720, 0.827, 0.930, 1.03, 1.13, 1.23, 1.33],
            [0.473, 0.603, 0.715, 0.823, 0.929, 1.03, 1.14, 1.25, 1.36, 1.47],
            [0.731, 0.809, 0.889, 0.977, 1.07, 1.18, 1.29, 1.40, 1.51, 1.63]],
    "C33": [[6.42, 3.46, 2.49, 2.02, 1.74, 1.56, 1.43, 1.34, 1.27, 1.21],
            [8.28, 4.27, 2.96, 2.32, 1.93, 1.68, 1.50, 1.37, 1.27, 1.19],
            [11.7, 5.66, 3.72, 2.77, 2.22, 1.86, 1.60, 1.42, 1.27, 1.16]],
}
_G2 = np.array([0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1])
_T2 = {
    "C11": [[3.51, 3.65, 3.82, 4.06, 4.37, 4.84, 5.57, 6.96, 10.7],
            [4.22, 4.36, 4.54, 4.78, 5.10, 5.57, 6.34, 7.78, 11.7],
            [5.30, 5.42, 5.58, 5.80, 6.11, 6.57, 7.34, 8.82, 12.9]],
    "C22": [[3.51, 3.65, 3.82, 4.06, 4.37, 4.84, 5.57, 6.96, 10.7],
            [3.81, 3.99, 4.21, 4.50, 4.90, 5.48, 6.40, 8.14, 12.8],
            [4.16, 4.39, 4.67, 5.04, 5.56, 6.31, 7.51, 9.79, 16.0]],
    "C23": [[1.44, 1.58, 1.76, 2.01, 2.35, 2.88, 3.79, 5.72, 12.2],
            [1.59, 1.75, 1.95, 2.23, 2.62, 3.24, 4.32, 6.63, 14.6],
            [1.77, 1.94, 2.18, 2.50, 2.96, 3.70, 5.01, 7.89, 18.0]],
    "C33": [[1.16, 1.10, 1.05, 1.01, 0.958, 0.912, 0.868, 0.828, 0.795],
            [1.11, 1.04, 0.965, 0.892, 0.819, 0.747, 0.674, 0.601, 0.526],
            [1.06, 0.954, 0.852, 0.751, 0.650, 0.549, 0.446, 0.341, 0.228]],
}


def hertz_g_worn(radius_m: float) -> float:
    """Zhai's Hertz constant for a worn-type (LM/LMA) tread, ``G = 3.86e-8 R^-0.115``, m/N^(2/3)."""
    return 3.86e-8 * radius_m**-0.115


def hertz_g_conical(radius_m: float) -> float:
    """Zhai's Hertz constant for a conical tread, ``G = 4.57e-8 R^-0.149``, m/N^(2/3)."""
    return 4.57e-8 * radius_m**-0.149


def hertz_force(compression_m, g_m_n23: float) -> np.ndarray:
    """Hertz normal force ``P = (delta / G)^1.5`` for ``delta > 0``, else 0 (lift-off), N."""
    d = np.maximum(np.asarray(compression_m, float), 0.0)
    return (d / g_m_n23) ** 1.5


def hertz_compression(force_n, g_m_n23: float) -> np.ndarray:
    """Inverse of :func:`hertz_force`: ``delta = G P^(2/3)``, m."""
    return g_m_n23 * np.maximum(np.asarray(force_n, float), 0.0) ** (2.0 / 3.0)


def hertz_ellipse(normal_n: float, wheel_radius_m: float, wheel_transverse_radius_m: float,
                  rail_crown_radius_m: float, young_pa: float, poisson: float) -> tuple[float, float]:
    """Semi-axes ``(a, b)`` of the Hertz contact ellipse, m (``a`` along the rolling direction)."""
    big_a = 0.5 / wheel_radius_m  # rail straight along x
    big_b = 0.5 * (1.0 / wheel_transverse_radius_m + 1.0 / rail_crown_radius_m)
    theta = np.degrees(np.arccos(abs(big_b - big_a) / (big_a + big_b)))
    if theta < _THETA_DEG[0]:
        raise ValueError(f"Hertz angle {theta:.3g} deg below the m/n table (>= 10 deg)")
    m = np.interp(theta, _THETA_DEG, _M)
    n = np.interp(theta, _THETA_DEG, _N)
    c = (1.5 * normal_n * (1 - poisson**2) / (young_pa * (big_a + big_b))) ** (1.0 / 3.0)
    # the major axis lies along the direction of the smaller relative curvature
    return (m * c, n * c) if big_a < big_b else (n * c, m * c)


def kalker_c(a_m: float, b_m: float, poisson: float) -> dict[str, float]:
    """Kalker's C11, C22, C23, C33 for semi-axes ``a`` (rolling) and ``b`` (lateral)."""
    out = {}
    for name in ("C11", "C22", "C23", "C33"):
        if a_m <= b_m:
            g, tab, grid = a_m / b_m, np.asarray(_T1[name]), _G1
        else:  # b < a: table 2 reversed, closed at g = 1 by table 1's circle column
            g = b_m / a_m
            tab = np.column_stack([np.asarray(_T2[name])[:, ::-1], np.asarray(_T1[name])[:, -1]])
            grid = np.append(_G2[::-1], 1.0)
        if g < 0.1:
            raise ValueError(f"ellipse ratio {g:.3g} < 0.1 is outside Kalker's table")
        col = np.array([np.interp(g, grid, row) for row in tab])
        out[name] = float(np.interp(poisson, _NU, col))
    return out


def kalker_coefficients(normal_n: float, a_m: float, b_m: float, shear_modulus_pa: float,
                        poisson: float) -> np.ndarray:
    """``[f11, f22, f23, f33]`` (N, N, N m, N m^2) of Kalker's linear theory."""
    c = kalker_c(a_m, b_m, poisson)
    ab = a_m * b_m
    g = shear_modulus_pa
    return np.array([g * ab * c["C11"], g * ab * c["C22"], g * ab**1.5 * c["C23"], g * ab**2 * c["C33"]])


def shen_hedrick_elkins(fx, fy, mz, normal_n, mu: float):
    """Saturate linear creep forces (Shen, Hedrick & Elkins 1983); arrays of equal shape.

    ``F = sqrt(fx^2 + fy^2)``, ``x = F / (mu N)``; the resultant becomes
    ``mu N (x - x^2/3 + x^3/27)`` for ``x <= 3`` and ``mu N`` above; all three
    components are scaled by the same factor.  Returns ``(fx, fy, mz)``.
    """
    f = np.sqrt(fx * fx + fy * fy)
    x = f / np.maximum(mu * normal_n, 1e-30)
    # (x - x^2/3 + x^3/27) / x for x < 3, (mu N) / F = 1 / x above; N = 0 gives x huge -> 0
    ratio = np.where(x < 3.0, 1.0 - x / 3.0 + x * x / 27.0, 1.0 / np.maximum(x, 3.0)) * (normal_n > 0)
    return fx * ratio, fy * ratio, mz * ratio
