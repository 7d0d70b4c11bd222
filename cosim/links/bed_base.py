"""The DEM bed's base on the subgrade (paper §2.2: the sleeper's load reaches the subgrade through the ballast).

Under a lumped sleeper, Zhai's ballast block rests on the subgrade spring-damper. Under the DEM sleeper the
particles are the ballast, and their base plate (with the bed's slopes) rests on the same subgrade:
``m z'' + c z' + k z = -F`` with ``F`` the change of the bed's load on its base from the seated state (down
positive, the mean over the last master step) and ``z`` the base's displacement (up positive). ``k`` and
``c`` are the subgrade springs of both sides (``2 track.subgrade.kz_N_m``, ``2 track.subgrade.cz_Ns_m``).

The mass ``m`` is the subgrade layer that moves with the base. Zhai's model has none (its block mass is the
ballast, here the particles), but the exchange is explicit: the base moves over a master step, the bed
answers with a force, and a massless base on the bed's stiff contacts (about 1e10 N/m) would be unstable at
any master step (``k dt / c`` >> 1). A mass ``m`` keeps it stable while ``m > K dt^2 / 4`` for the bed's
contact stiffness ``K`` on its base; the default (a 0.1 m layer of soil under one bay) is about ten times that.
The base is integrated with the project's average-acceleration Newmark (unconditionally stable on its own).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..core.participant import Channel, Participant
from ..numerics.integrators import make_integrator


class BedBase(Participant):
    """One mass-spring-damper per DEM sleeper: the subgrade top under its bed.

    Parameters
    ----------
    n : int
        DEM sleepers.
    mass_kg, k_N_m, c_Ns_m : float
        Moving subgrade mass under one bed, and the subgrade stiffness and damping under it.
    dt_s : float
        Master step.

    Inputs: ``base_load_N`` (n,), the change of the bed's load on the base (down +). Outputs: ``base_z_m``,
    ``base_vz_m_s`` (n,), the base's displacement and velocity at the end of the step (up +).
    """

    input_names = ("base_load_N",)
    output_names = ("base_z_m", "base_vz_m_s")

    def __init__(self, n: int, mass_kg: float, k_N_m: float, c_Ns_m: float, dt_s: float, name: str = "base"):
        super().__init__(name)
        self.dt = float(dt_s)
        eye = sp.identity(n, format="csr")
        self.integrator = make_integrator("newmark", mass_kg * eye, c_Ns_m * eye, k_N_m * eye, self.dt)
        self.load = np.zeros(n)

    @property
    def z(self) -> np.ndarray:
        """Displacement of each base (m, up +)."""
        return self.integrator.u

    def _set_inputs(self, inputs):
        if "base_load_N" in inputs:
            self.load = np.asarray(inputs["base_load_N"], dtype=float).reshape(self.load.shape).copy()

    def _advance(self, dt_s):
        self.integrator.step(-self.load)

    def _get_outputs(self):
        return {"base_z_m": self.integrator.u.copy(), "base_vz_m_s": self.integrator.v.copy()}

    def record_channels(self) -> list[Channel]:
        """The base's displacement, every recorded step."""
        return [Channel("dem/base_z_m", (), "m", "displacement of the bed's base (the subgrade top under it, up +)")]

    def record_row(self) -> dict:
        """This step's row of ``dem/base_z_m``."""
        return {"dem/base_z_m": float(self.z[0])}

    def _save_state(self):
        return {"integrator": self.integrator.get_state(), "load": self.load.copy()}

    def _restore_state(self, state):
        self.integrator.set_state(state["integrator"])
        self.load = np.asarray(state["load"], float).copy()

    def _state_arrays(self):
        return self.integrator.u, self.integrator.v, self.integrator.a
