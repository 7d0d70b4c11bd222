"""Safety and ride measures against closed-form values."""

import numpy as np
import pytest

from cosim.models.vehicle.measures import (
    derailment_coefficient,
    peak_statistics,
    run_measures,
    sperling_index,
    sperling_weight,
    summary_table,
    wheel_load_reduction,
    wheelset_lateral_force,
)


@pytest.mark.parametrize("f_hz,direction", [(2.0, "vertical"), (10.0, "vertical"), (3.0, "lateral"),
                                            (30.0, "lateral")])
def test_sperling_single_sine(f_hz, direction):
    # one spectral line of amplitude A (cm/s^2): W = 0.896 (A^3 F(f) / f)^0.1 exactly
    dt, n = 1e-3, 20000  # 20 s: f falls on a bin, no leakage
    t = np.arange(n) * dt
    amp = 0.3  # m/s^2
    w = sperling_index(amp * np.sin(2 * np.pi * f_hz * t), dt, direction)
    expected = 0.896 * ((amp * 100) ** 3 * sperling_weight(f_hz, direction) / f_hz) ** 0.1
    assert w == pytest.approx(float(expected), rel=1e-9)


def test_sperling_weights_continuity():
    # the published weightings are (nearly) continuous at their break frequencies
    assert 0.325 * 5.9**2 == pytest.approx(400 / 5.9**2, rel=0.02)
    assert sperling_weight(0.4, "vertical") == 0.0 and sperling_weight(30.0, "lateral") == 1.0


def test_load_reduction_derailment_lateral_peaks():
    p0 = 65e3
    t = np.linspace(0, 1, 1001)
    loads = p0 + 20e3 * np.sin(2 * np.pi * 5 * t)[:, None] * np.ones(8)
    lat = 10e3 * np.cos(2 * np.pi * 5 * t)[:, None] * np.array([1, 0.5] * 4)
    beta = wheel_load_reduction(loads, p0)
    np.testing.assert_allclose(beta, 20e3 / p0, rtol=1e-6)
    qp = derailment_coefficient(lat, loads)
    assert qp[0] == pytest.approx(np.max(10e3 * np.abs(np.cos(2 * np.pi * 5 * t)) / loads[:, 0]))
    np.testing.assert_allclose(wheelset_lateral_force(lat), 15e3, rtol=1e-9)
    pk = peak_statistics(loads[:, 0], p0)
    assert pk["upper_count"] == 5 and pk["lower_count"] == 5
    assert pk["upper_max_N"] == pytest.approx(p0 + 20e3, rel=1e-4)
    # a sampled sine's peaks all equal its amplitude (to the sampling error, 1e-4 relative)
    np.testing.assert_allclose(pk["lower_quartiles_N"], p0 - 20e3, rtol=1e-4)
    acc = np.zeros((t.size, 3, 2))
    acc[:, :, 0] = 0.1 * np.sin(2 * np.pi * 3 * t)[:, None]
    m = run_measures(loads, lat, acc, t[1] - t[0], np.full(8, p0))
    table = summary_table(m)
    assert "Sperling vertical" in table and f"{m['wheel_load_reduction_max']:.3f}" in table
