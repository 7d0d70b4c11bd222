"""Test double: lumped ballast under one sleeper as a separate participant.

It has the DEM proxy's interface (sleeper kinematics in, ballast reaction
out), so a test can swap the DEM for its lumped equivalent, and the coupling
schemes can be verified against the monolithic lumped track: Zhai's two
ballast blocks (sleeper–ballast and subgrade spring-dampers) under each
sleeper side, without the shear springs to neighbouring blocks.

Inputs: ``sleeper_displacement_m``, ``sleeper_velocity_m_s``,
``sleeper_rotation_rad``, ``sleeper_omega_rad_s`` (n, 3) at the end of the
step. Outputs: ``reaction_force_N`` and ``reaction_torque_Nm`` (n, 3) exerted
ON the sleepers at the end of the step.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from cosim.core.participant import Participant
from cosim.numerics.integrators import Newmark


class LumpedBallastParticipant(Participant):
    """Ballast blocks under ``n`` sleepers, integrated with Newmark average acceleration.

    Parameters
    ----------
    ballast, subgrade, sleeper : frozen config
        The scene's ``track.ballast``, ``track.subgrade`` and ``track.sleeper`` sections.
    n_sleepers : int
    dt_s : float
    """

    input_names = ("sleeper_displacement_m", "sleeper_velocity_m_s", "sleeper_rotation_rad",
                   "sleeper_omega_rad_s")
    output_names = ("reaction_force_N", "reaction_torque_Nm")

    def __init__(self, ballast, subgrade, sleeper, n_sleepers: int, dt_s: float, name: str = "ballast"):
        super().__init__(name)
        self.n = n_sleepers
        self.y = np.array([1.0, -1.0]) * sleeper.support_half_distance_m
        self.kb, self.cb = ballast.kz_N_m, ballast.cz_Ns_m
        m = np.full(2 * n_sleepers, ballast.block_mass_kg)
        k = np.full(2 * n_sleepers, ballast.kz_N_m + subgrade.kz_N_m)
        c = np.full(2 * n_sleepers, ballast.cz_Ns_m + subgrade.cz_Ns_m)
        self.integ = Newmark(sp.diags(m), sp.diags(c), sp.diags(k), dt_s)
        z = np.zeros((n_sleepers, 3))
        self._in = {name: z.copy() for name in self.input_names}

    def _set_inputs(self, inputs):
        for k, v in inputs.items():
            self._in[k] = np.array(v, dtype=float).reshape(self.n, 3)

    def _drive(self):
        """Sleeper-side vertical displacement and velocity at the two supports, (n, 2)."""
        d, v = self._in["sleeper_displacement_m"][:, 2:3], self._in["sleeper_velocity_m_s"][:, 2:3]
        rot, om = self._in["sleeper_rotation_rad"][:, 0:1], self._in["sleeper_omega_rad_s"][:, 0:1]
        return d + self.y * rot, v + self.y * om

    def _initialize(self):
        zs, vs = self._drive()
        F = (self.kb * zs + self.cb * vs).ravel()
        u0 = F / self.integ.K.diagonal()
        self.integ.initialize(u0, np.zeros_like(u0), F)

    def _advance(self, dt_s):
        zs, vs = self._drive()
        self.integ.step((self.kb * zs + self.cb * vs).ravel())

    def _get_outputs(self):
        zs, vs = self._drive()
        zb, vb = self.integ.u.reshape(self.n, 2), self.integ.v.reshape(self.n, 2)
        f_side = -(self.kb * (zs - zb) + self.cb * (vs - vb))  # force on the sleeper at each support
        force = np.zeros((self.n, 3))
        torque = np.zeros((self.n, 3))
        force[:, 2] = f_side.sum(axis=1)
        torque[:, 0] = (f_side * self.y).sum(axis=1)
        return {"reaction_force_N": force, "reaction_torque_Nm": torque}

    def _save_state(self):
        return self.integ.get_state(), {k: v.copy() for k, v in self._in.items()}

    def _restore_state(self, state):
        s, inputs = state
        self.integ.set_state(s)
        self._in = {k: v.copy() for k, v in inputs.items()}

    def _state_arrays(self):
        return (self.integ.u, self.integ.v)
