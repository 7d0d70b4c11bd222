"""Convergence measures of an implicit coupling: one per coupled quantity, in that quantity's units.

As preCICE's ``addConvergenceMeasure`` attaches one measure per data: a force is tested against a tolerance in
N, a torque against one in N m, never one number for both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AbsoluteMeasure:
    """Converged when ``max|x_tilde - x| <= tolerance``.

    Parameters
    ----------
    tolerance : float
        In the quantity's units (> 0).
    unit : str
        The quantity's unit, for messages and records.
    """

    tolerance: float
    unit: str = ""

    def __post_init__(self):
        if not self.tolerance > 0:
            raise ValueError(f"a convergence tolerance must be > 0, got {self.tolerance!r}")

    def residual(self, r: np.ndarray) -> float:
        """The measured size of the residual ``r`` (the quantity's units)."""
        return float(np.abs(r).max()) if r.size else 0.0

    def converged(self, residual: float) -> bool:
        """Whether ``residual`` (from :meth:`residual`) is small enough."""
        return residual <= self.tolerance
