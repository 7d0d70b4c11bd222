"""Equal-mass particle groups of the ballast-particle / mass-block coupling (paper §2.3).

The bed is cut across the track (along y) into ``n_groups`` slices of equal mass
at set-up; the slice edges stay fixed, so a particle that crosses an edge is
regrouped at the next exchange. Boundary particles of a group are those within
``layer_m`` of the bay's lengthwise faces (x = x_lo, x = x_hi), where the
neighbouring lumped ballast blocks act.
"""

from __future__ import annotations

import numpy as np

IMGMASK, IMGMAX = 1023, 512


def equal_mass_edges(y: np.ndarray, mass: np.ndarray, n_groups: int) -> np.ndarray:
    """Interior edges (n_groups - 1) splitting the mass into equal slices along y."""
    order = np.argsort(y)
    cum = np.cumsum(mass[order])
    targets = cum[-1] * np.arange(1, n_groups) / n_groups
    idx = np.searchsorted(cum, targets)
    return y[order][np.minimum(idx, len(y) - 1)]


def assign(y: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Group index (0 .. n_groups-1) of every particle."""
    return np.searchsorted(edges, y)


def unwrapped_x(x: np.ndarray, image: np.ndarray, length_m: float) -> np.ndarray:
    """Unwrapped x of periodic particles from LIGGGHTS image flags."""
    ix = (image & IMGMASK) - IMGMAX
    return x[:, 0] + ix * length_m


def boundary_mask(x: np.ndarray, xlo_m: float, xhi_m: float, layer_m: float) -> np.ndarray:
    """Particles within ``layer_m`` of the lengthwise faces."""
    return (x[:, 0] - xlo_m < layer_m) | (xhi_m - x[:, 0] < layer_m)


def per_atom_forces(group: np.ndarray, boundary: np.ndarray, totals_N: np.ndarray) -> np.ndarray:
    """Per-particle force spreading each group's total equally over its boundary particles.

    A group without boundary particles gets no force (its total is dropped).
    """
    n_groups = totals_N.shape[0]
    count = np.bincount(group[boundary], minlength=n_groups).astype(float)
    share = np.divide(totals_N, count[:, None], out=np.zeros_like(totals_N), where=count[:, None] > 0)
    out = np.zeros((len(group), 3))
    out[boundary] = share[group[boundary]]
    return out


def weighted_mean(group, n_groups, weights, a) -> np.ndarray:
    """Per-group weighted mean of the (n, 3) array ``a`` (zero for a group of zero weight)."""
    w = np.bincount(group, weights=weights, minlength=n_groups)
    safe = np.where(w > 0, w, 1.0)
    return np.stack([np.bincount(group, weights=weights * a[:, k], minlength=n_groups) for k in range(3)], 1) \
        / safe[:, None]


def group_stats(group, n_groups, mass, x, v, f) -> dict[str, np.ndarray]:
    """Mass, centroid, velocity and acceleration (sum f / M) of each group."""
    m = np.bincount(group, weights=mass, minlength=n_groups)
    safe = np.where(m > 0, m, 1.0)

    def wmean(a):
        return weighted_mean(group, n_groups, mass, a)

    ftot = np.stack([np.bincount(group, weights=f[:, k], minlength=n_groups) for k in range(3)], 1)
    return {"group_mass_kg": m, "group_centroid_m": wmean(x), "group_velocity_m_s": wmean(v),
            "group_acceleration_m_s2": ftot / safe[:, None]}
