"""ASCII STL generation for the sleeper, the bed slopes and the compaction plate."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _write(path: Path, name: str, tris: np.ndarray) -> Path:
    """Write triangles ``(n, 3, 3)``; normals from the right-hand vertex order."""
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    lines = [f"solid {name}"]
    for t, nn in zip(tris, n, strict=False):
        lines.append(f"facet normal {nn[0]:.9e} {nn[1]:.9e} {nn[2]:.9e}\n outer loop")
        lines.extend(f"  vertex {v[0]:.9e} {v[1]:.9e} {v[2]:.9e}" for v in t)
        lines.append(" endloop\nendfacet")
    lines.append(f"endsolid {name}")
    path = Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path


def _quad(a, b, c, d) -> list[np.ndarray]:
    """Two triangles of the planar quad a-b-c-d (counter-clockwise seen from the normal)."""
    return [np.array([a, b, c]), np.array([a, c, d])]


def box_triangles(center_m, size_m) -> np.ndarray:
    """Triangles of an axis-aligned box (outward normals)."""
    c, h = np.asarray(center_m, float), np.asarray(size_m, float) / 2.0
    v = np.array([[sx, sy, sz] for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)]) * h + c
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tris = []
    for f in faces:
        tris += _quad(*(v[i] for i in f))
    return np.array(tris)


def write_box(path, center_m, size_m, name: str = "sleeper") -> Path:
    """Write a box STL (the sleeper: ``size_m`` = (width x, length y, height z))."""
    return _write(Path(path), name, box_triangles(center_m, size_m))


def write_rectangle_z(path, x_m: tuple[float, float], y_m: tuple[float, float], z_m: float,
                      name: str = "plate", up: bool = False, panel_m: float | None = None) -> Path:
    """Write a horizontal rectangle (normal -z: a plate pressing down; ``up``: +z, a base carrying the bed).

    ``panel_m`` splits it into panels of at most that size: LIGGGHTS misses contacts on triangles much
    larger than its neighbour bins (measured: spheres sank up to half a radius into a two-triangle base).
    """
    (x0, x1), (y0, y1) = x_m, y_m
    nx = 1 if panel_m is None else max(1, int(np.ceil((x1 - x0) / panel_m)))
    ny = 1 if panel_m is None else max(1, int(np.ceil((y1 - y0) / panel_m)))
    xs, ys = np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1)
    tris = []
    for i in range(nx):
        for j in range(ny):
            c = [[xs[i], ys[j], z_m], [xs[i], ys[j + 1], z_m], [xs[i + 1], ys[j + 1], z_m], [xs[i + 1], ys[j], z_m]]
            tris += _quad(*(c[::-1] if up else c))
    return _write(Path(path), name, np.array(tris))


def _panels(a, b, c, d, panel_m: float | None) -> list[np.ndarray]:
    """Triangles of the planar quad a-b-c-d split into panels of at most ``panel_m`` (bilinear grid)."""
    a, b, c, d = (np.asarray(p, float) for p in (a, b, c, d))
    if panel_m is None:
        return _quad(a, b, c, d)
    nu = max(1, int(np.ceil(np.linalg.norm(b - a) / panel_m)))
    nv = max(1, int(np.ceil(np.linalg.norm(d - a) / panel_m)))
    def at(u, v):
        return (1 - u) * (1 - v) * a + u * (1 - v) * b + u * v * c + (1 - u) * v * d
    tris = []
    for i in range(nu):
        for j in range(nv):
            u0, u1, v0, v1 = i / nu, (i + 1) / nu, j / nv, (j + 1) / nv
            tris += _quad(at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1))
    return tris


def write_slopes(path, x_m: tuple[float, float], top_half_width_m: float, bottom_half_width_m: float,
                 depth_m: float, top_z_m: float, name: str = "slopes", panel_m: float | None = None) -> Path:
    """Write both bed side walls, normals pointing into the bed.

    Each side is the slope plane from (|y| = bottom, z = 0) to (|y| = top, z = depth)
    and above it a vertical wall at |y| = top up to ``top_z_m`` that holds the
    loosely inserted particles (and any heap above the bed top). ``panel_m`` splits the walls into
    panels (see :func:`write_rectangle_z`).
    """
    x0, x1 = x_m
    wt, wb, h = top_half_width_m, bottom_half_width_m, depth_m
    tris = []
    for s in (1.0, -1.0):
        for (ya, za), (yb, zb) in (((wb, 0.0), (wt, h)), ((wt, h), (wt, top_z_m))):
            a, b = [x0, s * ya, za], [x1, s * ya, za]
            c, d = [x1, s * yb, zb], [x0, s * yb, zb]
            tris += _panels(a, b, c, d, panel_m) if s > 0 else _panels(a, d, c, b, panel_m)
    return _write(Path(path), name, np.array(tris))
