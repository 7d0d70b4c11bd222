"""Regular cell grid of a staggered finite-difference body.

Cells are boxes of size ``spacing_m`` (one spacing per axis). Axis names are
``("x", "z")`` in 2D plane strain and ``("x", "y", "z")`` in 3D; the last
axis is vertical, positive up. Faces are named ``"x-"``, ``"x+"``, ... .
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import FdmInputError

AXIS_NAMES = {2: ("x", "z"), 3: ("x", "y", "z")}


@dataclass
class Grid:
    """Cell grid.

    Parameters
    ----------
    shape : tuple of int
        Number of cells per axis (2 or 3 axes).
    spacing_m : float or tuple of float
        Cell size per axis, m.
    origin_m : tuple of float, optional
        Coordinates of the lower corner, m (default zeros).
    """

    shape: tuple
    spacing_m: tuple
    origin_m: tuple = field(default=None)

    def __post_init__(self):
        problems = []
        shape = tuple(int(n) for n in np.atleast_1d(self.shape))
        if len(shape) not in (2, 3):
            problems.append(("shape", self.shape, "2 or 3 cell counts"))
        elif any(n < 2 for n in shape):
            problems.append(("shape", self.shape, "at least 2 cells per axis"))
        h = np.broadcast_to(np.asarray(self.spacing_m, float), (len(shape),))
        if not np.all(np.isfinite(h)) or np.any(h <= 0):
            problems.append(("spacing_m", self.spacing_m, "finite and > 0 per axis"))
        origin = np.zeros(len(shape)) if self.origin_m is None else np.asarray(self.origin_m, float)
        if origin.shape != (len(shape),):
            problems.append(("origin_m", self.origin_m, f"{len(shape)} coordinates"))
        if problems:
            raise FdmInputError(problems)
        self.shape = shape
        self.spacing_m = tuple(float(x) for x in h)
        self.origin_m = tuple(float(x) for x in origin)

    @property
    def ndim(self) -> int:
        """Number of space dimensions (2 or 3)."""
        return len(self.shape)

    @property
    def axis_names(self) -> tuple:
        """``("x", "z")`` or ``("x", "y", "z")``."""
        return AXIS_NAMES[self.ndim]

    @property
    def extent_m(self) -> tuple:
        """Size of the domain per axis, m."""
        return tuple(n * h for n, h in zip(self.shape, self.spacing_m, strict=True))

    @property
    def cell_volume_m3(self) -> float:
        """Cell volume (m^3 in 3D, m^2 per metre thickness in 2D)."""
        return float(np.prod(self.spacing_m))

    @property
    def faces(self) -> tuple:
        """All face names, e.g. ``("x-", "x+", "z-", "z+")``."""
        return tuple(f"{a}{s}" for a in self.axis_names for s in "-+")

    def face_axis_side(self, face: str) -> tuple:
        """``(axis index, side)`` of a face name, side 0 for ``-`` and 1 for ``+``."""
        if len(face) != 2 or face[0] not in self.axis_names or face[1] not in "-+":
            raise FdmInputError([("face", face, f"one of {self.faces}")])
        return self.axis_names.index(face[0]), int(face[1] == "+")

    def cell_centres(self, axis: int) -> np.ndarray:
        """Cell-centre coordinates along one axis, m."""
        return self.origin_m[axis] + (np.arange(self.shape[axis]) + 0.5) * self.spacing_m[axis]

    def nodes(self, axis: int) -> np.ndarray:
        """Cell-boundary (node) coordinates along one axis, m."""
        return self.origin_m[axis] + np.arange(self.shape[axis] + 1) * self.spacing_m[axis]

    def cell_index(self, axis: int, coord_m: float) -> int:
        """Index of the cell containing ``coord_m`` (clipped to the grid)."""
        i = int(np.floor((coord_m - self.origin_m[axis]) / self.spacing_m[axis]))
        return min(max(i, 0), self.shape[axis] - 1)
