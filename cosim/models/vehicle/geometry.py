"""Wheel-rail contact geometry of ONE wheel (the left one) against its lateral offset.

A geometry object maps ``y`` = lateral displacement of the wheel relative to its
rail (m, positive = toward the LEFT, i.e. the left wheel moves toward its flange
contact) to

``dr_m``
    rolling-radius increase over the nominal radius, m;
``delta_rad``
    contact angle (positive for a normal tread contact: the contact normal on the
    left wheel leans toward the track centre);
``flange_N``
    an extra lateral force on the wheel, N (only the conical model's flange spring);
``lift_m`` (method :meth:`lift_m`)
    how far the wheel centre must rise to keep touching the rail, m. Equal to
    ``dr`` for a cone on a flat rail top; for real profiles it is the change of
    the minimum wheel-rail gap, which stays continuous where the contact point
    jumps (two-point contact) while ``dr`` jumps.

The right wheel uses the mirror image: its functions are evaluated at ``-y_right``.
"""

from __future__ import annotations

import numpy as np


class ConicalGeometry:
    """Equivalent-conicity tread: ``dr = lambda y``, ``delta = delta0 + kappa y``, flange spring.

    Parameters
    ----------
    conicity : float
        Equivalent conicity lambda (-).
    contact_angle_rad : float
        Contact angle with the wheelset centred, rad.
    contact_angle_slope_rad_m : float
        ``d delta / dy`` (rad/m); 0 for a pure cone.
    flange_gap_m, flange_stiffness_N_m : float
        Flange clearance and linear flange-contact stiffness.
    """

    def __init__(self, conicity: float, contact_angle_rad: float, contact_angle_slope_rad_m: float = 0.0,
                 flange_gap_m: float = 0.008, flange_stiffness_N_m: float = 1.0e7):
        self.conicity = conicity
        self.delta0 = contact_angle_rad
        self.kappa = contact_angle_slope_rad_m
        self.gap = flange_gap_m
        self.k_flange = flange_stiffness_N_m

    def evaluate(self, y_m: np.ndarray):
        """Return ``(dr_m, delta_rad, flange_N)`` at offsets ``y_m`` (any shape)."""
        dr = self.conicity * y_m
        delta = self.delta0 + self.kappa * y_m
        flange = -self.k_flange * np.maximum(y_m - self.gap, 0.0)
        return dr, delta, flange

    def lift_m(self, y_m: np.ndarray) -> np.ndarray:
        """Wheel-centre rise at offsets ``y_m``: ``lambda y`` (the cone's radius change)."""
        return self.conicity * np.asarray(y_m, float)


class TableGeometry:
    """Tabulated geometry (from :mod:`cosim.models.vehicle.profiles`), linearly interpolated.

    Parameters
    ----------
    y_m, dr_m, delta_rad : ndarray
        Increasing offsets and the left wheel's radius increase and contact angle.
    lift_m : ndarray, optional
        Wheel-centre rise (from the minimum gap); ``dr_m`` if not given.
    """

    def __init__(self, y_m, dr_m, delta_rad, lift_m=None):
        self.y_m = np.asarray(y_m, float)
        self.dr_m = np.asarray(dr_m, float)
        self.delta_rad = np.asarray(delta_rad, float)
        self.lift = self.dr_m if lift_m is None else np.asarray(lift_m, float)

    def evaluate(self, y_m: np.ndarray):
        """Return ``(dr_m, delta_rad, flange_N)`` at offsets ``y_m`` (flange force is 0)."""
        y = np.asarray(y_m, float)
        flat = y.ravel()
        dr = np.interp(flat, self.y_m, self.dr_m).reshape(y.shape)
        delta = np.interp(flat, self.y_m, self.delta_rad).reshape(y.shape)
        return dr, delta, np.zeros_like(y)

    def lift_m(self, y_m: np.ndarray) -> np.ndarray:
        """Wheel-centre rise at offsets ``y_m``, interpolated."""
        y = np.asarray(y_m, float)
        return np.interp(y.ravel(), self.y_m, self.lift).reshape(y.shape)

    def equivalent_conicity(self, amplitude_m: float) -> float:
        """Harmonic linearisation of ``dr_L - dr_R`` at wheelset amplitude ``amplitude_m``."""
        t = np.linspace(0, 2 * np.pi, 721)[:-1]
        y = amplitude_m * np.sin(t)
        d_left = np.interp(y, self.y_m, self.dr_m)
        d_right = np.interp(-y, self.y_m, self.dr_m)
        return float(np.mean((d_left - d_right) * np.sin(t)) / amplitude_m)
