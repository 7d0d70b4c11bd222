"""The DEM bed's base on the subgrade (cosim.links.bed_base.BedBase) against the closed forms of a damped oscillator."""

import numpy as np
import pytest

from cosim.links.bed_base import BedBase


def _run(base, load_N, n):
    z = []
    for _ in range(n):
        base.set_inputs({"base_load_N": [load_N]})
        base.advance(base.dt)
        z.append(base.get_outputs()["base_z_m"][0])
    return np.array(z)


def test_static_settlement_is_load_over_stiffness():
    """A constant 20 kN settles a heavily damped base by -F/k (tolerance 1e-9: the implicit step is exact at rest)."""
    k = 1.3e8
    base = BedBase(1, 340.0, k, 2 * np.sqrt(k * 340.0) * 5, 1e-4)
    base.initialize()
    z = _run(base, 2.0e4, 4000)
    assert z[-1] == pytest.approx(-2.0e4 / k, rel=1e-9)


def test_free_vibration_frequency_and_decay():
    """Undamped: the period is 2 pi sqrt(m/k) within 0.5 % at 100 steps per period (Newmark's period error
    is (w dt)^2 / 12 = 0.3 %); damped: the log decrement is 2 pi zeta / sqrt(1 - zeta^2) within 2 %."""
    m, k = 340.0, 1.3e8
    period = 2 * np.pi * np.sqrt(m / k)
    dt = period / 100
    base = BedBase(1, m, k, 0.0, dt)
    base.initialize()
    _run(base, 1.0e4, 1)  # an impulse-like start: one step of load, then free
    z = _run(base, 0.0, 1000)
    up = np.flatnonzero((z[:-1] < 0) & (z[1:] >= 0))
    assert np.diff(up).mean() * dt == pytest.approx(period, rel=5e-3)
    zeta = 0.05
    base = BedBase(1, m, k, 2 * zeta * np.sqrt(k * m), dt)
    base.initialize()
    _run(base, 1.0e4, 1)
    z = _run(base, 0.0, 1000)
    peaks = [z[i] for i in range(1, len(z) - 1) if z[i] > z[i - 1] and z[i] > z[i + 1]]
    delta = np.log(peaks[1] / peaks[2])
    assert delta == pytest.approx(2 * np.pi * zeta / np.sqrt(1 - zeta**2), rel=2e-2)


def test_state_round_trip():
    base = BedBase(1, 340.0, 1.3e8, 6.2e4, 1e-4)
    base.initialize()
    _run(base, 1.0e4, 5)
    s = base.save_state()
    a = _run(base, 2.0e4, 5)
    base.restore_state(s)
    b = _run(base, 2.0e4, 5)
    np.testing.assert_array_equal(a, b)


def test_base_on_an_fdm_subgrade_is_refused_with_the_key():
    """The base rests on the lumped subgrade springs: a DEM zone over an FDM subgrade must say dem.base: fixed."""
    from cosim.errors import ConfigError
    from cosim.scene.load import load_scene

    with pytest.raises(ConfigError) as e:
        load_scene("configs/smoke.yaml", ["track.zones[1].subgrade=fdm"])
    assert any(p.key == "track.zones[1].subgrade" and "dem.base: fixed" in p.allowed for p in e.value.problems)
