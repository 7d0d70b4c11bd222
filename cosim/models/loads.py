"""Moving constant point loads: the simplest "vehicle" participant.

Outputs the same names as the vehicle, so the track cannot tell them apart:
``contact_x_m`` (n,) and ``contact_force_N`` (n, 3), the force ON the rail
(z up, so a wheel load is negative).
"""

from __future__ import annotations

import numpy as np

from ..core.participant import Channel, Participant


class MovingLoads(Participant):
    """Constant loads moving at constant speed in +x.

    Parameters
    ----------
    loads : frozen config
        The scene's ``loads`` section.
    speed_m_s : float
        Running speed.
    """

    output_names = ("contact_x_m", "contact_force_N", "wheel_load_N")

    def __init__(self, loads, speed_m_s: float, name: str = "loads"):
        super().__init__(name)
        offsets, rails, fz, fy = [], [], [], []
        for w in loads.wheels:
            for r in {"both": (0, 1), "left": (0,), "right": (1,)}[w.rail]:
                offsets.append(w.offset_m)
                rails.append(r)
                fz.append(w.vertical_N)
                fy.append(w.lateral_N)
        self.offsets_m = np.array(offsets)
        self.contact_rails = np.array(rails, dtype=int)
        self.force_N = np.column_stack([np.zeros(len(fz)), fy, -np.array(fz)])
        self.x_start_m = loads.start_x_m
        self.speed_m_s = speed_m_s
        self.lateral = bool(np.any(self.force_N[:, 1]))

    def position_m(self) -> np.ndarray:
        """Current contact positions."""
        return self.x_start_m + self.speed_m_s * self.t_s - self.offsets_m

    def record_channels(self) -> list[Channel]:
        """The loads' offsets (a constant)."""
        return [Channel("load/offset_m", (), "m", "distance behind the leading load", value=self.offsets_m)]

    def _advance(self, dt_s):
        pass  # position follows from t_s, which the base class advances

    def _get_outputs(self):
        return {"contact_x_m": self.position_m(), "contact_force_N": self.force_N.copy(),
                "wheel_load_N": -self.force_N[:, 2]}

    def _save_state(self):
        return None

    def _restore_state(self, state):
        pass
