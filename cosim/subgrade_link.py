"""The DEM bed's base on the lumped subgrade (paper §2.1-2.2: the sleeper's forces reach the subgrade).

The base of the LIGGGHTS bed is a mesh plane. It rests on the subgrade under the DEM sleeper: Zhai's
subgrade spring-dampers of the two rail seats, in parallel (``k = 2 k_f``, ``c = 2 c_f``), with no mass
of their own (the ballast mass is in the DEM). The base's contact force loads them; they move the base.

Per step, with the load ``P`` (the change of the particles' push on the base from the seated state,
compression positive) held over the step, ``c z' + k z = -P`` is integrated exactly:
``z(t + dt) = z_eq + (z - z_eq) exp(-k dt / c)`` with ``z_eq = -P / k``. The base's velocity over the
next DEM interval is ``(z(t + dt) - z(t)) / dt``: explicit, one master step behind the load, as the
paper's Fig. 2 exchange. The exponential keeps it stable for any step.
"""

from __future__ import annotations

import math

import numpy as np

from .participant import Participant


class SubgradeBase(Participant):
    """Massless Kelvin subgrade node under the DEM bed's base.

    Parameters
    ----------
    k_N_m, c_Ns_m : float
        Stiffness and damping under the whole bed (both rail seats' subgrade springs).
    dt_s : float
        Master step (the node follows the load over one step).
    """

    input_names = ("base_load_change_N",)
    output_names = ("base_velocity_m_s", "base_z_m", "subgrade_force_N")

    def __init__(self, k_N_m: float, c_Ns_m: float, dt_s: float, name: str = "subgrade_base"):
        super().__init__(name)
        self.k, self.c, self.dt = float(k_N_m), float(c_Ns_m), float(dt_s)
        self.z = 0.0
        self.v = 0.0
        self.load_N = 0.0

    def _set_inputs(self, inputs):
        if "base_load_change_N" in inputs:
            self.load_N = float(np.asarray(inputs["base_load_change_N"], float).reshape(-1)[0])

    def _advance(self, dt_s):
        z_eq = -self.load_N / self.k
        decay = math.exp(-self.k * dt_s / self.c) if self.c > 0 else 0.0
        z_new = z_eq + (self.z - z_eq) * decay
        self.v = (z_new - self.z) / dt_s
        self.z = z_new

    def _get_outputs(self):
        return {"base_velocity_m_s": np.array([self.v]), "base_z_m": np.array([self.z]),
                "subgrade_force_N": np.array([-(self.k * self.z + self.c * self.v)])}

    def _save_state(self):
        return {"z": self.z, "v": self.v, "load_N": self.load_N}

    def _restore_state(self, state):
        self.z, self.v, self.load_N = float(state["z"]), float(state["v"]), float(state["load_N"])
