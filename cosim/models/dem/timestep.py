"""DEM time-step limits: Rayleigh wave time and Hertz contact duration."""

from __future__ import annotations

import math


def rayleigh_time_s(radius_m: float, density_kg_m3: float, youngs_Pa: float, poisson: float) -> float:
    """Rayleigh time ``pi r sqrt(rho/G) / (0.1631 nu + 0.8766)`` of the smallest sphere."""
    shear = youngs_Pa / (2.0 * (1.0 + poisson))
    return math.pi * radius_m * math.sqrt(density_kg_m3 / shear) / (0.1631 * poisson + 0.8766)


def hertz_time_s(
    radius_m: float, density_kg_m3: float, youngs_Pa: float, poisson: float, impact_speed_m_s: float
) -> float:
    """Hertz contact duration of two equal spheres colliding at ``impact_speed_m_s``.

    ``t = 2.87 (m*^2 / (R* E*^2 v))^(1/5)`` with ``m* = m/2``, ``R* = r/2`` and
    ``E* = E / (2 (1 - nu^2))`` (Johnson, Contact Mechanics, eq. 11.24).
    """
    mass = density_kg_m3 * 4.0 / 3.0 * math.pi * radius_m**3
    m_eff, r_eff = mass / 2.0, radius_m / 2.0
    e_eff = youngs_Pa / (2.0 * (1.0 - poisson**2))
    return 2.87 * (m_eff**2 / (r_eff * e_eff**2 * impact_speed_m_s)) ** 0.2


def dem_step_limit_s(
    radius_m: float,
    density_kg_m3: float,
    youngs_Pa: float,
    poisson: float,
    impact_speed_m_s: float,
    rayleigh_fraction: float = 0.2,
    steps_per_contact: int = 20,
) -> float:
    """Largest allowed DEM step: ``min(rayleigh_fraction * t_R, t_H / steps_per_contact)``.

    Evaluated for the smallest sphere (shortest times). Common DEM practice takes
    10-30 % of the Rayleigh time and resolves a collision by >= 10-20 steps.
    """
    t_r = rayleigh_time_s(radius_m, density_kg_m3, youngs_Pa, poisson)
    t_h = hertz_time_s(radius_m, density_kg_m3, youngs_Pa, poisson, impact_speed_m_s)
    return min(rayleigh_fraction * t_r, t_h / steps_per_contact)
