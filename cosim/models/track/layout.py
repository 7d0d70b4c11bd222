"""Geometry of the discretised track: rail nodes, rail seats and zones.

The rails run from the first to the last rail seat. Rail seat ``j`` (sleeper
``j``) sits at ``x = (j + 1/2) * spacing``; between seats there are
``elements_per_bay`` beam elements.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Layout:
    """Discretisation of the rails.

    Attributes
    ----------
    n_sleepers : int
    spacing_m : float
        Sleeper (rail seat) spacing.
    elements_per_bay : int
    """

    n_sleepers: int
    spacing_m: float
    elements_per_bay: int

    @property
    def length_m(self) -> float:
        """Track length n_sleepers * spacing, m."""
        return self.n_sleepers * self.spacing_m

    @property
    def element_length_m(self) -> float:
        return self.spacing_m / self.elements_per_bay

    @property
    def n_nodes(self) -> int:
        return (self.n_sleepers - 1) * self.elements_per_bay + 1

    @property
    def n_elements(self) -> int:
        return self.n_nodes - 1

    @property
    def x0_m(self) -> float:
        """Position of the first rail node (= first rail seat), m."""
        return 0.5 * self.spacing_m

    @property
    def node_x_m(self) -> np.ndarray:
        return self.x0_m + self.element_length_m * np.arange(self.n_nodes)

    @property
    def seat_x_m(self) -> np.ndarray:
        return self.x0_m + self.spacing_m * np.arange(self.n_sleepers)

    def seat_node(self, j) -> np.ndarray:
        """Rail node index of rail seat ``j``."""
        return np.asarray(j) * self.elements_per_bay

    def locate(self, x_m) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Element index and local coordinate of points along the rail.

        Returns
        -------
        element : ndarray of int
            Element containing each point (clipped to the rail).
        xi : ndarray
            Local coordinate in [0, 1].
        on_rail : ndarray of bool
            False for points beyond either rail end.
        """
        s = (np.asarray(x_m, dtype=float) - self.x0_m) * (1.0 / self.element_length_m)
        on_rail = (s >= 0.0) & (s <= self.n_elements)
        e = np.minimum(np.maximum(s.astype(int), 0), self.n_elements - 1)  # truncation = floor for s >= 0
        xi = np.minimum(np.maximum(s - e, 0.0), 1.0)
        return e, xi, on_rail

    def nearest_sleeper(self, x_m: float) -> int:
        """Index of the sleeper nearest to ``x_m``."""
        return int(np.clip(np.rint(x_m / self.spacing_m - 0.5), 0, self.n_sleepers - 1))
