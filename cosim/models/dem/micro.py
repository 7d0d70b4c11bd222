"""Microscopic ballast measures (paper §3.3-3.4) from particle and contact arrays.

Pair contacts come from ``compute pair/gran/local id force_normal force_tangential``
(columns: id1, id2, periodic flag, fn xyz, ft xyz); sleeper contacts from
``compute wall/gran/local pos id force`` (columns: particle pos xyz, wall pos xyz,
mesh id, triangle id, particle id, force xyz), keeping the sleeper mesh's rows.
"""

from __future__ import annotations

import numpy as np

#: Bin edges of the sliding-ratio histogram |ft| / (mu |fn|); the single threshold of
#: Eq. (5) (0.9999) is fragile, so the whole distribution is reported.
SLIDING_BINS = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.99, 0.999, 0.9999, 1.0001, np.inf])
SLIDING_THRESHOLD = 0.9999


def speed_stats(v: np.ndarray) -> dict[str, float]:
    """Mean and maximum particle speed and their ratio."""
    s = np.sqrt((v * v).sum(axis=1))
    mean = float(s.mean()) if len(s) else 0.0
    mx = float(s.max()) if len(s) else 0.0
    return {"speed_mean_m_s": mean, "speed_max_m_s": mx, "speed_max_over_mean": mx / mean if mean > 0 else 0.0}


def sliding(pairs: np.ndarray, friction: float) -> dict:
    """Histogram of |ft| / (mu |fn|) and the fraction above 0.9999 (Eq. 5)."""
    fn = np.linalg.norm(pairs[:, 3:6], axis=1)
    ft = np.linalg.norm(pairs[:, 6:9], axis=1)
    ok = fn > 0
    ratio = ft[ok] / (friction * fn[ok])
    hist = np.histogram(ratio, bins=SLIDING_BINS)[0]
    n = max(len(ratio), 1)
    return {"sliding_fraction": float((ratio > SLIDING_THRESHOLD).sum() / n),
            "sliding_hist": hist.astype(float), "sliding_bins": SLIDING_BINS}


def force_chains(pairs: np.ndarray, wall_rows: np.ndarray) -> dict[str, float]:
    """Strong chains (contacts with |fn| above the mean) and the share of the sleeper load they carry.

    A sleeper contact counts as carried by a chain when its particle has at least
    one strong contact. The share is of the vertical sleeper-contact force.
    """
    if len(pairs) == 0:
        return {"strong_contact_fraction": 0.0, "sleeper_load_share_strong": 0.0}
    fn = np.linalg.norm(pairs[:, 3:6], axis=1)
    strong = fn > fn.mean()
    ids = np.unique(pairs[strong, :2].astype(np.int64))
    fz = np.abs(wall_rows[:, 11]) if len(wall_rows) else np.zeros(0)
    in_chain = np.isin(wall_rows[:, 8].astype(np.int64), ids) if len(wall_rows) else np.zeros(0, bool)
    total = fz.sum()
    return {"strong_contact_fraction": float(strong.mean()),
            "sleeper_load_share_strong": float(fz[in_chain].sum() / total) if total > 0 else 0.0}


def coordination(n_pairs: int, n_particles: int) -> float:
    """Mean number of particle-particle contacts per particle, 2 Nc / Np."""
    return 2.0 * n_pairs / n_particles if n_particles else 0.0


def write_contacts_vtk(path, x: np.ndarray, pairs: np.ndarray) -> int:
    """Write the contact force network as a legacy-VTK polydata file for ParaView; returns the line count.

    Points are the particle centres (``x`` ordered by atom ID, so atom ``i`` is row ``i - 1``); one line per
    pair contact (periodic-image pairs are left out: they would cross the domain), with cell data
    ``force_normal_N`` (|fn|), ``force_tangential_N`` (|ft|) and ``force_normal_vector_N``.
    """
    keep = pairs[:, 2] == 0 if len(pairs) else np.zeros(0, bool)
    p = pairs[keep]
    i, j = p[:, 0].astype(int) - 1, p[:, 1].astype(int) - 1
    fn, ft = np.linalg.norm(p[:, 3:6], axis=1), np.linalg.norm(p[:, 6:9], axis=1)
    n = len(p)
    with open(path, "w") as fh:
        fh.write(f"# vtk DataFile Version 3.0\ncosim ballast contact network\nASCII\nDATASET POLYDATA\n"
                 f"POINTS {len(x)} double\n")
        np.savetxt(fh, x, fmt="%.9g")
        fh.write(f"LINES {n} {3 * n}\n")
        np.savetxt(fh, np.column_stack([np.full(n, 2), i, j]), fmt="%d")
        fh.write(f"CELL_DATA {n}\n")
        for name, a in (("force_normal_N", fn), ("force_tangential_N", ft)):
            fh.write(f"SCALARS {name} double 1\nLOOKUP_TABLE default\n")
            np.savetxt(fh, a, fmt="%.9g")
        fh.write("VECTORS force_normal_vector_N double\n")
        np.savetxt(fh, p[:, 3:6], fmt="%.9g")
    return n
