"""Wheel and rail profiles and the precomputed contact-geometry table.

Profile convention (point lists, mm):

* rail: lateral ``y`` from the head centre line, vertical ``z`` up with 0 at the crown;
* wheel: lateral ``y`` from the taping line, POSITIVE OUTWARD (away from the flange;
  the flange is at negative ``y``), ``z`` up, 0 at the taping line, so the rolling
  radius at ``y`` is ``r0 - z(y)``.

Files: two columns ``y z`` in mm (whitespace or comma separated; ``#`` comments).
The built-in CHN60 head (:func:`chn60_rail_mm`) is built from its published arcs
R300 / R80 / R13 (GB 2585) and a 1:20 side face; see that function for the
assumed transition abscissae.

The table is computed for the LEFT wheel/rail pair (right = mirror image): the
rail is canted inward by ``cant`` and placed so that the gauge point (``gauge_depth``
below the rail top) is at ``gauge / 2`` from the track centre; the wheel's taping
line sits at ``back_to_back / 2 + taping_offset``.  For each wheelset shift
``y`` (to the left) the rigid contact point is the minimum vertical gap.
Wheelset roll is neglected in the table (it shifts the contact point by
< 0.01 mm for |y| < 6 mm on new profiles).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .geometry import TableGeometry


def read_profile(path) -> tuple[np.ndarray, np.ndarray]:
    """Read a two-column (y, z) mm profile file; returns arrays sorted by increasing ``y``."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"profile file {str(path)!r} not found")
    text = path.read_text().replace(",", " ")
    data = np.loadtxt(text.splitlines(), comments="#", ndmin=2)
    if data.shape[1] < 2 or data.shape[0] < 10:
        raise ValueError(f"{path}: expected >= 10 rows of 'y_mm z_mm'")
    order = np.argsort(data[:, 0])
    y, z = data[order, 0], data[order, 1]
    if np.any(np.diff(y) <= 0):
        raise ValueError(f"{path}: the profile must be single-valued in y (strictly increasing y)")
    return y, z


def chn60_rail_mm(n: int = 4001, crown_half_width_mm: float = 10.0, corner_start_mm: float = 25.35,
                  side_slope: float = 1 / 20, depth_mm: float = 30.0):
    """CHN60 rail head from arcs R300 (crown), R80 and R13 (gauge corner) and a 1:20 side face.

    The arcs are tangent to each other; R300 ends at ``crown_half_width_mm``, R80 at
    ``corner_start_mm`` (abscissae recalled from the GB 2585 drawing, not verified against
    the standard's text);
    R13 runs until its tangent has the side inclination.  Returns ``(y, z)`` in mm,
    symmetric, ``z = 0`` at the crown, down to ``-depth_mm``.
    """
    r1, r2, r3 = 300.0, 80.0, 13.0
    t1 = np.arcsin(crown_half_width_mm / r1)
    c2 = np.array([(r1 - r2) * np.sin(t1), -r1 + (r1 - r2) * np.cos(t1)])
    t2 = np.arcsin((corner_start_mm - c2[0]) / r2)
    c3 = c2 + (r2 - r3) * np.array([np.sin(t2), np.cos(t2)])
    t3 = np.arctan(1.0 / side_slope)  # tangent angle of the side face from horizontal
    p3 = c3 + r3 * np.array([np.sin(t3), np.cos(t3)])  # end of R13
    y_end = p3[0] + side_slope * (depth_mm + p3[1])
    s = np.linspace(0.0, y_end, n)
    z = -r1 + np.sqrt(np.maximum(r1**2 - s**2, 0.0))
    on2 = s > crown_half_width_mm
    z = np.where(on2, c2[1] + np.sqrt(np.maximum(r2**2 - (s - c2[0]) ** 2, 0.0)), z)
    on3 = s > corner_start_mm
    z = np.where(on3, c3[1] + np.sqrt(np.maximum(r3**2 - (s - c3[0]) ** 2, 0.0)), z)
    z = np.where(s > p3[0], p3[1] - (s - p3[0]) / side_slope, z)
    return np.concatenate([-s[:0:-1], s]), np.concatenate([z[:0:-1], z])


#: S1002 wheel profile (EN 13715 / UIC 510-2), standard coordinates: ``s`` in mm from the taping line, POSITIVE
#: OUTWARD (field side), ``F(s)`` in mm DOWNWARD from the taping line (the flange tip is at F = 28 mm).
#: Sections from the field side inward: (s_low, s_high, kind, coefficients); polynomials give
#: ``F = sum c_i s^i``; arcs ``(a, r, c, sign)`` give ``F = a + sign * sqrt(r^2 - (s + c)^2)``.
_S1002_SECTIONS = (
    (32.15796, 60.0, "poly", (1.364323640, -0.066666667)),
    (-26.0, 32.15796, "poly", (0.0, -3.358537058e-02, 1.565681624e-03, -2.810427944e-05, 5.844240864e-08,
                               -1.562379023e-08, 5.309217349e-15, -5.957839843e-12, 2.646656573e-13)),
    (-35.0, -26.0, "poly", (-4.320221063e+03, -1.038384026e+03, -1.065501873e+02, -6.051367875,
                            -2.054332446e-01, -4.169739389e-03, -4.687195829e-05, -2.252755540e-07)),
    (-38.426669071, -35.0, "arc", (16.446, 13.0, 26.210665, -1.0)),
    (-39.764473993, -38.426669071, "poly", (-93.576667419, -2.747477419)),
    (-49.662510381, -39.764473993, "arc", (8.834924130, 20.0, 58.558326413, 1.0)),
    (-62.764705882, -49.662510381, "arc", (16.0, 12.0, 55.0, 1.0)),
    (-70.0, -62.764705882, "arc", (9.519259302, 20.5, 49.5, 1.0)),
)


def s1002_depth_mm(s_mm) -> np.ndarray:
    """Depth ``F(s)`` of the S1002 wheel profile below its taping line, mm (EN 13715 sections A-H).

    ``s_mm`` from the taping line, positive outward, within [-70, 60] mm (NaN outside).
    """
    s = np.asarray(s_mm, dtype=float)
    out = np.full(s.shape, np.nan)
    for lo, hi, kind, c in _S1002_SECTIONS:
        on = (s >= lo) & (s <= hi) & np.isnan(out)
        if kind == "poly":
            out[on] = np.polynomial.polynomial.polyval(s[on], c)
        else:
            a, r, cc, sign = c
            out[on] = a + sign * np.sqrt(np.maximum(r**2 - (s[on] + cc) ** 2, 0.0))
    return out


def s1002_wheel_mm(n: int = 2601) -> tuple[np.ndarray, np.ndarray]:
    """The S1002 wheel in this module's convention: ``(y, z)`` mm, ``y`` outward, ``z = -F`` up."""
    y = np.linspace(-70.0, 60.0, n)
    return y, -s1002_depth_mm(y)


def wheel_profile_mm(name_or_file: str) -> tuple[np.ndarray, np.ndarray]:
    """A built-in wheel profile by name (``'s1002'``) or a profile file."""
    return s1002_wheel_mm() if name_or_file == "s1002" else read_profile(name_or_file)


@dataclass(frozen=True)
class ProfileTable:
    """Contact-geometry table and the centred contact quantities.

    Attributes
    ----------
    geometry : TableGeometry
        ``dr`` (relative to the centred rolling radius) and contact angle vs shift, m / rad.
    rolling_radius_centred_m, half_contact_distance_m, contact_angle_centred_rad : float
    contact_y_m : ndarray
        Lateral contact position on the left rail (from the track centre) vs shift, m.
    """

    geometry: TableGeometry
    rolling_radius_centred_m: float
    half_contact_distance_m: float
    contact_angle_centred_rad: float
    contact_y_m: np.ndarray


def contact_table(wheel_mm, rail_mm, wheel_radius_m: float, gauge_mm: float = 1435.0,
                  back_to_back_mm: float = 1353.0, taping_offset_mm: float = 70.0, cant: float = 1 / 40,
                  gauge_depth_mm: float = 16.0, shift_max_mm: float = 12.0, dshift_mm: float = 0.05,
                  grid_mm: float = 0.01) -> ProfileTable:
    """Precompute rolling radius, contact angle and contact position against the wheelset shift."""
    wy, wz = (np.asarray(a, float) for a in wheel_mm)
    ry, rz = _placed_rail(np.asarray(rail_mm[0], float), np.asarray(rail_mm[1], float), gauge_mm, cant,
                          gauge_depth_mm)
    y_tape = 0.5 * back_to_back_mm + taping_offset_mm
    shifts = np.arange(-shift_max_mm, shift_max_mm + 0.5 * dshift_mm, dshift_mm)
    grid = np.arange(ry.min(), ry.max(), grid_mm)
    z_rail = np.interp(grid, ry, rz)
    slope = np.gradient(wz, wy)
    yc, zw_c, dl, g_min = (np.empty(shifts.size) for _ in range(4))
    for k, s in enumerate(shifts):
        local = grid - y_tape - s
        inside = (local >= wy[0]) & (local <= wy[-1])
        gap = np.where(inside, np.interp(local, wy, wz) - z_rail, np.inf)
        i = int(np.argmin(gap))
        yc[k], zw_c[k], g_min[k] = grid[i], np.interp(local[i], wy, wz), gap[i]
        dl[k] = np.arctan(np.interp(local[i], wy, slope))
    r = wheel_radius_m - zw_c * 1e-3
    i0 = int(np.argmin(np.abs(shifts)))
    geom = TableGeometry(shifts * 1e-3, r - r[i0], dl, lift_m=-(g_min - g_min[i0]) * 1e-3)
    return ProfileTable(geom, float(r[i0]), float(yc[i0] * 1e-3), float(dl[i0]), yc * 1e-3)


def _placed_rail(y, z, gauge_mm, cant, gauge_depth_mm, depth_keep_mm=25.0):
    """Cant the LEFT rail inward and place its gauge point at ``gauge / 2``; top at z = 0."""
    a = np.arctan(cant)
    yr = y * np.cos(a) - z * np.sin(a)
    zr = y * np.sin(a) + z * np.cos(a)
    zr = zr - zr.max()
    inner = yr < yr[np.argmax(zr)]
    yi, zi = yr[inner], zr[inner]
    order = np.argsort(zi)
    y_gauge = np.interp(-gauge_depth_mm, zi[order], yi[order])
    keep = zr >= -depth_keep_mm
    yr, zr = yr[keep] - y_gauge + 0.5 * gauge_mm, zr[keep]
    order = np.argsort(yr)
    return yr[order], zr[order]
