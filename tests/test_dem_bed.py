"""Bed preparation with real LIGGGHTS: grading, geometry, cache, lengthwise walls and CDT rolling."""

from __future__ import annotations

from dataclasses import asdict, replace

import numpy as np
import pytest
from test_dem_sleeper import SMALL_BED

from cosim.models.dem.client import DemClient
from cosim.models.dem.params import MaterialParams

pytestmark = pytest.mark.liggghts

WALLED = replace(SMALL_BED, lengthwise="walls", n_bays=2, sleeper_spacing_m=0.3, seed=3,
                 material=MaterialParams(rolling_model="cdt", youngs_modulus_Pa=5.0e8))


@pytest.fixture(scope="module")
def prepared(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bed")
    c = DemClient(tmp / "run", timeout_s=300)
    meta, _ = c.request("prepare", {"bed": asdict(WALLED), "cache_dir": str(tmp / "cache")})
    _, atoms = c.request("atoms")
    again, _ = c.request("prepare", {"bed": asdict(WALLED), "cache_dir": str(tmp / "cache")})
    c.close()
    return meta, atoms, again


def test_cache_is_hit_the_second_time(prepared):
    meta, _, again = prepared
    assert meta["cached"] is False and again["cached"] is True and again["key"] == meta["key"]


def test_particles_stay_in_the_walled_trapezoid(prepared):
    meta, a, _ = prepared
    x, r = a["x"], a["radius"]
    assert meta["natoms"] == len(x) > 100
    b = WALLED
    assert (x[:, 0] - r > -1e-3).all() and (x[:, 0] + r < b.length_m + 1e-3).all()
    assert (x[:, 2] - r > -1e-3).all()  # on the bottom plane
    # inside the slopes |y| <= bottom - slope * z (1 mm for contact overlaps)
    assert (np.abs(x[:, 1]) + r <= b.bottom_half_width_m - b.slope_h_per_v * (x[:, 2] - r) + 1e-3).all()


def test_grading_by_mass_matches_the_request(prepared):
    _, a, _ = prepared
    classes = WALLED.size_classes()
    d = np.array([c[0] for c in classes])
    want = np.array([c[1] for c in classes])
    idx = np.argmin(np.abs(2 * a["radius"][:, None] - d[None, :]), axis=1)
    got = np.bincount(idx, weights=a["rmass"], minlength=len(d)) / a["rmass"].sum()
    # a few hundred particles of four sizes: the largest class holds ~15 spheres of 1.3 kg,
    # so one sphere more or less is ~1.5 % of the mass; tolerance 5 % absolute per class.
    np.testing.assert_allclose(got, want, atol=0.05)


def test_sleeper_is_seated_on_the_bed(prepared):
    meta, _, _ = prepared
    c = meta["sleeper_center_m"]
    assert c[0] == pytest.approx(1.5 * WALLED.sleeper_spacing_m) and c[1] == 0.0  # bay n_bays // 2
    bottom = c[2] - WALLED.sleeper_height_m / 2
    # the bed top below the sleeper is where the seating stopped: within one particle radius
    assert abs(bottom - meta["bed_top_z_m"]) < WALLED.max_radius_m
