"""Irregularity spectra and samples: variance, Welch PSD, published sigmas, reproducibility."""

import numpy as np
import pytest
from scipy.signal import welch

from cosim.models.irregularity import COMPONENTS, Irregularity, band_variance, get_spectrum

# Published RMS values (parameters.json, independent of our formulas' coding), mm.
# Cross-level of the German spectra is published as an angle in mrad (height / 1.5 m).
PUBLISHED = [
    ("german_low", "vertical", 1, 80, 2.074), ("german_high", "vertical", 2, 120, 4.2048),
    ("german_low", "alignment", 2, 120, 1.8625), ("german_high", "alignment", 1, 80, 2.5562),
    ("german_low", "crosslevel", 1, 80, 1.1725 * 1.5), ("german_high", "gauge", 2, 120, 0.45796),
    ("china", "vertical", 2, 200, 1.2203), ("china", "alignment", 2, 120, 0.53361),
    ("china", "crosslevel", 2, 200, 0.52354), ("china", "gauge", 2, 200, 0.34371),
    ("fra6", "vertical", 1.524, 304.8, 6.28657),
]


@pytest.mark.parametrize("name,comp,lmin,lmax,sigma_mm", PUBLISHED)
def test_band_sigma_matches_published(name, comp, lmin, lmax, sigma_mm):
    # published values are given to 4-5 digits; 0.1 % covers rounding and quadrature
    sigma = band_variance(get_spectrum(name), comp, lmin, lmax) ** 0.5 * 1e3
    assert sigma == pytest.approx(sigma_mm, rel=1e-3)


def test_spot_values():
    # spot values from parameters.json (German low vertical, FRA 6, TB/T 3352 in mm^2/(1/m))
    g = get_spectrum("german_low").psd("vertical", [0.1, 1.0, 5.0])
    assert g == pytest.approx([3.8118e-05, 1.63126e-07, 4.27037e-10], rel=1e-4)
    f = get_spectrum("fra6").psd("crosslevel", [0.5, 2.0]) * 1e4
    assert f == pytest.approx([0.0560948, 0.00117476], rel=1e-4)
    c = get_spectrum("china").psd("gauge", 2 * np.pi * np.array([0.01, 0.3])) * 2 * np.pi * 1e6
    assert c == pytest.approx([2.49223, 0.047443], rel=1e-4)


@pytest.mark.parametrize("name", ["german_low", "china", "fra4"])
def test_sample_variance_and_welch(name):
    spec = get_spectrum(name)
    lmin, lmax = (2.0, 100.0) if name != "german_low" else (1.0, 80.0)
    irr = Irregularity.from_spectrum(name, 40000.0, lmin, lmax, seed=7, dx_m=0.1)
    for j, comp in enumerate(COMPONENTS):
        v = irr.values_m[:, j]
        target = band_variance(spec, comp, lmin, lmax)
        # deterministic amplitudes: the sample variance equals the Riemann sum of S d omega
        # on the 2 pi / L grid; 2 % covers the band-edge bins
        assert v.var() == pytest.approx(target, rel=0.02), comp
        f, p = welch(v, fs=1 / 0.1, nperseg=8192)  # one-sided, per (1/m)
        w = 2 * np.pi * f
        s_w = p / (2 * np.pi)
        sel = (w > 2 * np.pi / lmax * 1.3) & (w < 2 * np.pi / lmin * 0.8)
        ratio = s_w[sel] / spec.psd(comp, w[sel])
        # Welch with 8192-point Hann segments on 40 km: ~19 segments -> ~25 % scatter per bin;
        # the band mean is within 10 %, the median bin within 15 %
        assert np.mean(ratio) == pytest.approx(1.0, abs=0.10), comp
        assert np.median(ratio) == pytest.approx(1.0, abs=0.15), comp


def test_seed_reproducible_and_different():
    a = Irregularity.from_spectrum("german_low", 500.0, 1.0, 80.0, seed=3)
    b = Irregularity.from_spectrum("german_low", 500.0, 1.0, 80.0, seed=3)
    c = Irregularity.from_spectrum("german_low", 500.0, 1.0, 80.0, seed=4)
    np.testing.assert_array_equal(a.values_m, b.values_m)
    assert not np.allclose(a.values_m, c.values_m)


def test_band_outside_validity_refused():
    with pytest.raises(ValueError, match="wavelength band"):
        Irregularity.from_spectrum("china", 500.0, 1.0, 120.0, seed=1)
    with pytest.raises(ValueError, match="unknown spectrum"):
        Irregularity.from_spectrum("nope", 500.0, 2.0, 120.0, seed=1)


def test_rails_split_and_csv_roundtrip(tmp_path):
    x = np.arange(0.0, 50.0, 0.25)
    vals = np.column_stack([np.sin(x / 3), np.cos(x / 5), 0.01 * np.sin(x / 7), 0.002 * np.cos(x / 4)]) * 1e-3
    p = tmp_path / "m.csv"
    with p.open("w") as fh:
        fh.write("distance_m,vertical_m,alignment_m,crosslevel_rad,gauge_m\n")
        for row in zip(x, vals[:, 0], vals[:, 1], vals[:, 2] / 1.5, vals[:, 3], strict=True):
            fh.write(",".join(f"{r:.12e}" for r in row) + "\n")
    irr = Irregularity.from_csv(p)
    xs = np.array([10.0, 20.5])
    z, y = irr.rails_at(xs)
    c = irr.components_at(xs)
    # spline of samples of smooth functions: 1e-9 m is far below the 1e-3 m amplitude
    np.testing.assert_allclose(z[:, 0] - z[:, 1], c[:, 2], atol=1e-15)
    np.testing.assert_allclose(0.5 * (y[:, 0] + y[:, 1]), np.cos(xs / 5) * 1e-3, atol=1e-9)
    np.testing.assert_allclose(y[:, 0] - y[:, 1], 0.002e-3 * np.cos(xs / 4), atol=1e-9)
    np.testing.assert_allclose(c[:, 2], 0.01e-3 * np.sin(xs / 7), atol=1e-9)
    with pytest.raises(FileNotFoundError):
        Irregularity.from_csv(tmp_path / "missing.csv")
