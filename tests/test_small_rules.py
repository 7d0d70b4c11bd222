"""Rules written once: the sub-cycle count and the unit a name carries."""

from __future__ import annotations

import pytest

from cosim.config.units import unit_of
from cosim.numerics.substeps import n_substeps


@pytest.mark.parametrize(("dt", "limit", "n"), [(1e-4, 3e-5, 4), (1e-4, 2.5e-5, 4), (1e-4, 1.0, 1),
                                                (1e-4, 1e-4 * (1 - 1e-12), 1), (1e-4, 0.999e-4, 2)])
def test_substeps(dt, limit, n):
    assert n_substeps(dt, limit) == n
    assert dt / n <= limit * (1 + 1e-9)


@pytest.mark.parametrize(("name", "unit"), [("kpz_N_m", "N/m"), ("cpz_N_s_m", "N s/m"), ("krx_N_m_rad", "N m/rad"),
                                            ("carbody_Ixx_kg_m2", "kg m^2"), ("reaction_torque_change_Nm", "N m"),
                                            ("wheel_load_max_N", "N"), ("x_m", "m"), ("conicity", "-")])
def test_unit_of(name, unit):
    assert unit_of(name) == unit
