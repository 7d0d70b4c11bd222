"""Accelerations of an implicit coupling: how the next iterate follows from the last one and its residual.

Siblings under :class:`Acceleration`, as in preCICE: a scheme calls :meth:`~Acceleration.start` at the beginning
of each step and :meth:`~Acceleration.update` with the iterate ``x`` and its residual ``r = x_tilde - x``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class Acceleration(ABC):
    """The relaxation protocol.

    Parameters
    ----------
    omega : float
        (Initial) relaxation factor ``mu`` of Eq. (3), ``0 < omega <= 1``.
    """

    def __init__(self, omega: float):
        if not 0.0 < omega <= 1.0:
            raise ValueError(f"relaxation factor omega must be in (0, 1], got {omega!r}")
        self.omega = float(omega)
        self.scale = None

    def set_scale(self, scale: np.ndarray | None) -> None:
        """Per-entry weights of the iterate (each quantity's entries divided by its tolerance); ``None``: 1."""
        self.scale = None if scale is None else np.asarray(scale, dtype=float)

    def start(self) -> None:
        """A new time step begins (its first iterate follows)."""

    @abstractmethod
    def update(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        """The next iterate from the iterate ``x`` and its residual ``r`` (the data's units)."""


class ConstantRelaxation(Acceleration):
    """``x + omega r`` with a fixed ``omega``."""

    def update(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        return x + self.omega * r


class AitkenRelaxation(Acceleration):
    """Aitken's dynamic relaxation (Küttler & Wall 2008), restarted each step at ``omega``.

    ``omega_k = -omega_{k-1} (r_{k-1} . (r_k - r_{k-1})) / |r_k - r_{k-1}|^2``. With more than one quantity the
    dot products are taken on the scaled residual (:meth:`Acceleration.set_scale`), so that newtons and newton
    metres do not mix (preCICE's preconditioner).
    """

    def start(self) -> None:
        self._r_prev, self._w = None, self.omega

    def update(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        rs = r if self.scale is None else r * self.scale
        if self._r_prev is not None:
            dr = rs - self._r_prev
            denom = float(dr @ dr)
            if denom > 0:
                self._w = -self._w * float(self._r_prev @ dr) / denom
        self._r_prev = rs.copy()
        return x + self._w * r


#: ``coupling.relaxation`` -> class
ACCELERATIONS = {"constant": ConstantRelaxation, "aitken": AitkenRelaxation}
