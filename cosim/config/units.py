"""The unit a name carries in its suffix (``kz_N_m`` -> ``N/m``): the project's one rule for it."""

from __future__ import annotations

#: name suffix -> unit, longest suffixes first (``_N_m`` before ``_m``)
SUFFIX_UNITS = (("_kg_m2", "kg m^2"), ("_kg", "kg"), ("_N_s_m", "N s/m"), ("_N_m_rad", "N m/rad"),
                ("_N_m", "N/m"), ("_m_N23", "m/N^(2/3)"), ("_rad_m", "rad/m"), ("_rad", "rad"), ("_Pa", "Pa"),
                ("_Nm", "N m"), ("_N", "N"), ("_m", "m"))


def unit_of(name: str, default: str = "-") -> str:
    """The unit of a quantity named with its unit as suffix; ``default`` if the name carries none.

    Examples
    --------
    >>> unit_of("kpz_N_m"), unit_of("reaction_torque_change_Nm"), unit_of("conicity")
    ('N/m', 'N m', '-')
    """
    return next((unit for suffix, unit in SUFFIX_UNITS if name.endswith(suffix)), default)
